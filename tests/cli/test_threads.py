"""On two processors a bake measures grid misses and each channel's --report/-v deviation on a
second thread, and the plain bake prepares a few channels ahead (bake/queue.h FigureQueue,
bake.cpp bake_channels). Outputs, reports, the -v summary and messages must be the same bytes on
one processor (taskset -c 0) as on two: a small benchmark GLB whose 30 fps grid cuts the corners
of its 120 fps keys (so the measured figures are in the warning) plainly and in the curve modes
whose deviations differ most in cost, and the generated assets; the output the same bytes as a
bake without --report (measuring changes nothing that is written). A bake that fails must fail
with the serial bake's first error, here the memory bound passed by one channel of ten whose
frames' values each take the same share of it."""
import base64
import json
import math
import os
import struct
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
class OneOrTwoProcessors(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_threads_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def bake(self, src, args, one_cpu, report=True):
        """(exit code, {file: bytes}, stderr) of one bake (with report: -v and --report r.json),
        in a folder of its own under the same relative names, so the report and the messages name
        the same files."""
        work = tempfile.mkdtemp(dir=self.dir)
        cmd = [gbtest.BIN, "bake", src, "-o", "out" + os.path.splitext(src)[1], *args]
        if report:
            cmd += ["-v", "--report", "r.json"]
        if one_cpu:
            cmd = ["taskset", "-c", str(min(os.sched_getaffinity(0))), *cmd]
        p = subprocess.run(cmd, capture_output=True, timeout=300, cwd=work)
        files = {}
        for name in sorted(os.listdir(work)):
            with open(os.path.join(work, name), "rb") as f:
                files[name] = f.read()
        shutil.rmtree(work, True)
        return p.returncode, files, p.stderr

    def same(self, src, args, report=True):
        two = self.bake(src, args, False, report)
        one = self.bake(src, args, True, report)
        what = "%s %s" % (os.path.basename(src), " ".join(args))
        self.assertEqual(two[0], one[0], what)
        self.assertEqual(two[2], one[2], what + ": messages differ")
        self.assertEqual(sorted(two[1]), sorted(one[1]), what)
        for name in two[1]:
            self.assertTrue(two[1][name] == one[1][name], "%s: %s differs" % (what, name))
        return two

    def test_benchmark_scene_with_its_grid_warning(self):
        src = os.path.join(self.dir, "bench.glb")
        subprocess.run([GEN, "--bench", src, "--nodes", "20", "--keys", "1200"], check=True, capture_output=True)
        code, files, err = self.same(src, ["--fps", "30"], report=False)
        self.assertEqual(code, 0)
        self.assertIn(b"grid cuts the source's corners", err)
        self.assertGreater(len(files["out.glb"]), 0)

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
            src = os.path.join(gbtest.TESTDATA, entry["file"])
            with self.subTest(asset=entry["file"], mode="plain"):
                self.same(src, ["--fps", "17"], report=False)
            for args in (MODES[1], MODES[4]):
                with self.subTest(asset=entry["file"], mode=args):
                    self.same(src, ["--fps", "17", *args])

    def test_memory_bound_names_the_serial_channel(self):
        # Ten translation channels of two keys spanning T seconds: the plan spends 12 bytes per
        # frame (bake.cpp plan_animation), each channel 8 + 4 * 3 (prepare); the bound is 48 MiB
        # + 7 x the file's size. The first channel past it, counted in channel order, is named.
        T, fps, nodes = 13751.0, 30, 10
        buf = struct.pack("<2f", 0.0, T) + struct.pack("<6f", 0, 0, 0, 1, 2, 3)
        doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(nodes))}],
               "nodes": [{"name": "n%d" % i} for i in range(nodes)],
               "buffers": [{"byteLength": len(buf),
                            "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
               "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
                               {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
               "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
                              "min": [0], "max": [T]},
                             {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
               "animations": [{"samplers": [{"input": 0, "output": 1}],
                               "channels": [{"sampler": 0, "target": {"node": i, "path": "translation"}}
                                            for i in range(nodes)]}]}
        src = os.path.join(self.dir, "long.gltf")
        with open(src, "w") as f:
            json.dump(doc, f)
        frames = math.ceil(T * fps) + 1
        budget = (48 << 20) + 7 * os.path.getsize(src)
        first = next(k for k in range(nodes) if 12 * frames + 20 * frames * (k + 1) > budget)
        self.assertTrue(0 < first < nodes - 1)  # mid-way, with channels after it prepared ahead
        for _ in range(3):
            code, _, err = self.same(src, [])
            self.assertEqual(code, 1)
            self.assertIn(b"channels[%d]: its keys would need" % first, err)


if __name__ == "__main__":
    unittest.main()
