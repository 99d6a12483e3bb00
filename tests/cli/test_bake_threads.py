"""A plain bake measures grid misses on a second thread when the process may use two processors
(bake/grid.h MissQueue). Outputs and messages must be the same bytes on one processor (taskset
-c 0) as on two: the generated assets and a small benchmark GLB whose 30 fps grid cuts the
corners of its 120 fps keys (so the measured figures are in the warning)."""
import os
import shutil
import subprocess
import tempfile
import unittest

import gbtest

GEN = os.environ.get("GB_GEN", "gltf-bake-gen")


def bake(src, out, fps, one_cpu):
    cmd = [gbtest.BIN, "bake", src, "-o", out, "--fps", str(fps)]
    if one_cpu:
        cmd = ["taskset", "-c", str(min(os.sched_getaffinity(0))), *cmd]
    p = subprocess.run(cmd, capture_output=True, timeout=300)
    data = open(out, "rb").read() if os.path.exists(out) else b""
    # The summary names the output file; both runs write to the same name.
    return p.returncode, data, p.stderr


@unittest.skipUnless(shutil.which("taskset") and len(os.sched_getaffinity(0)) > 1,
                     "needs taskset and two processors")
class OneOrTwoProcessors(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_threads_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def same(self, src, fps):
        out = os.path.join(self.dir, "out.glb")
        two = bake(src, out, fps, False)
        one = bake(src, out, fps, True)
        self.assertEqual(two[0], one[0], src)
        self.assertEqual(two[2], one[2], "%s at %g fps: messages differ" % (src, fps))
        self.assertTrue(two[1] == one[1], "%s at %g fps: outputs differ" % (src, fps))
        return two

    def test_benchmark_scene_with_its_grid_warning(self):
        src = os.path.join(self.dir, "bench.glb")
        subprocess.run([GEN, "--bench", src, "--nodes", "20", "--keys", "1200"], check=True, capture_output=True)
        code, data, err = self.same(src, 30)
        self.assertEqual(code, 0)
        self.assertIn(b"grid cuts the source's corners", err)
        self.assertGreater(len(data), 0)

    def test_generated_assets(self):
        for entry in gbtest.manifest():
            if not entry.get("loads") or entry["file"].startswith("bad/"):
                continue
            with self.subTest(asset=entry["file"]):
                self.same(os.path.join(gbtest.TESTDATA, entry["file"]), 17)


if __name__ == "__main__":
    unittest.main()
