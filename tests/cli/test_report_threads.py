"""A bake with --report or -v measures each channel's deviation on a second thread when the process
may use two processors (bake/queue.h FigureQueue), beside the grid misses. The report, the -v
summary and the output must be the same bytes on one processor (taskset -c 0) as on two, in the
curve modes whose deviations differ most in cost, and the output the same bytes as a bake without
--report (measuring changes nothing that is written)."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import gbtest

GEN = os.environ.get("GB_GEN", "gltf-bake-gen")

MODES = [[], ["--interp", "catmull-rom"], ["--rotation", "euler"], ["--rotation", "bezier-sphere"],
         ["--output", "cubicspline"], ["--loop", "on", "--loop-period", "10"]]


@unittest.skipUnless(shutil.which("taskset") and len(os.sched_getaffinity(0)) > 1,
                     "needs taskset and two processors")
class ReportOnOneOrTwoProcessors(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_report_threads_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def bake(self, src, args, one_cpu, report=True):
        """(exit code, {file: bytes}, stderr) of one bake, in a folder of its own under the same
        relative names, so the report and the messages name the same files."""
        work = tempfile.mkdtemp(dir=self.dir)
        cmd = [gbtest.BIN, "bake", src, "-o", "out" + os.path.splitext(src)[1], "-v", *args]
        if report:
            cmd += ["--report", "r.json"]
        if one_cpu:
            cmd = ["taskset", "-c", str(min(os.sched_getaffinity(0))), *cmd]
        p = subprocess.run(cmd, capture_output=True, timeout=300, cwd=work)
        files = {}
        for name in sorted(os.listdir(work)):
            with open(os.path.join(work, name), "rb") as f:
                files[name] = f.read()
        shutil.rmtree(work, True)
        return p.returncode, files, p.stderr

    def same(self, src, args):
        two = self.bake(src, args, False)
        one = self.bake(src, args, True)
        what = "%s %s" % (os.path.basename(src), " ".join(args))
        self.assertEqual(two[0], one[0], what)
        self.assertEqual(two[2], one[2], what + ": messages differ")
        self.assertEqual(sorted(two[1]), sorted(one[1]), what)
        for name in two[1]:
            self.assertTrue(two[1][name] == one[1][name], "%s: %s differs" % (what, name))
        return two

    def test_benchmark_scene_in_every_mode(self):
        src = os.path.join(self.dir, "bench.glb")
        subprocess.run([GEN, "--bench", src, "--nodes", "12", "--keys", "1200"], check=True, capture_output=True)
        for args in MODES:
            with self.subTest(mode=args):
                code, files, _ = self.same(src, args)
                self.assertEqual(code, 0)
                channels = [c for a in json.loads(files["r.json"])["animations"] for c in a["channels"]]
                self.assertEqual(len(channels), 36)
                self.assertTrue(all("max_deviation" in c for c in channels))
                if args:  # a curve other than the source's LINEAR one: the 30 fps frames miss it
                    self.assertTrue(any(c["max_deviation"] > 0 for c in channels), args)
                plain = self.bake(src, args, False, report=False)
                self.assertTrue(plain[1]["out.glb"] == files["out.glb"], "%s: --report changed the output" % args)

    def test_generated_assets(self):
        for entry in gbtest.manifest():
            if not entry.get("loads") or entry["file"].startswith("bad/"):
                continue
            for args in (MODES[1], MODES[4]):
                with self.subTest(asset=entry["file"], mode=args):
                    self.same(os.path.join(gbtest.TESTDATA, entry["file"]), ["--fps", "17", *args])


if __name__ == "__main__":
    unittest.main()
