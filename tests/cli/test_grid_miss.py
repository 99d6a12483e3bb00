"""The plain grid's warning (issue 11): a LINEAR source baked on a frame grid that misses its keys
plays away from them between frames. The report's grid_miss and the warning are checked against an
independent figure: the generated corners24 animation alternates between two poses at every 1/24 s
key, so its playback is a zigzag whose corners a 30 fps grid cuts; this module plays source and
output as piecewise-linear functions of time (single-axis rotation: the angle is linear in time
under slerp) and takes the largest difference at every key and frame time, where a difference of
two polylines peaks."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import gbtest

FEATURES = os.path.join(gbtest.TESTDATA, "reduce", "features.gltf")


def polyline(times, values, t):
    if t <= times[0]:
        return values[0]
    for i in range(1, len(times)):
        if t <= times[i]:
            s = (t - times[i - 1]) / (times[i] - times[i - 1])
            return values[i - 1] + s * (values[i] - values[i - 1])
    return values[-1]


def zigzag_miss(amplitude, fps):
    """Source: +-amplitude alternating at k/24, k = 0..24 (starting at -amplitude). Output: the
    source sampled at j/fps, played linearly. Largest difference over every key and frame time."""
    keys = [k / 24 for k in range(25)]
    src = [amplitude if k % 2 else -amplitude for k in range(25)]
    frames = [min(j / fps, 1.0) for j in range(int(math.ceil(fps)) + 1)]
    out = [polyline(keys, src, t) for t in frames]
    return max(abs(polyline(keys, src, t) - polyline(frames, out, t)) for t in sorted(set(keys + frames)))


class GridMiss(unittest.TestCase):
    def setUp(self):
        gbtest.manifest()  # skips when the generated data is missing
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def bake(self, fps):
        out, report = os.path.join(self.dir.name, "out.glb"), os.path.join(self.dir.name, "r.json")
        p = subprocess.run([gbtest.BIN, "bake", FEATURES, "-o", out, "--animation", "corners24", "--fps", str(fps),
                            "--report", report], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(report) as f:
            anim = next(a for a in json.load(f)["animations"] if a["name"] == "corners24")
        return p.stderr, {c["path"]: c for c in anim["channels"]}

    def test_a_30_fps_grid_names_the_miss_and_the_rate_that_holds_the_keys(self):
        err, channels = self.bake(30)
        # translation y alternates +-0.2 (x moves linearly, which a grid holds); rotation +-0.15 rad about z.
        self.assertAlmostEqual(channels["translation"]["grid_miss"], zigzag_miss(0.2, 30), delta=1e-5)
        self.assertAlmostEqual(channels["rotation"]["grid_miss"], math.degrees(zigzag_miss(0.15, 30)), delta=1e-3)
        for c in channels.values():
            self.assertEqual(c["key_rate"], 24)
        warnings = [line for line in err.splitlines() if line.startswith("gltf-bake: warning: the 30 fps grid")]
        self.assertEqual(len(warnings), 1, err)
        self.assertIn("corners24", warnings[0])
        self.assertTrue(warnings[0].endswith("(--fps 24)"), warnings[0])

    def test_a_grid_that_holds_the_keys_plays_them_and_says_nothing(self):
        err, channels = self.bake(24)
        self.assertLess(zigzag_miss(0.2, 24), 1e-12)  # the independent figure agrees: no miss
        for c in channels.values():
            self.assertLess(c.get("grid_miss", 0), 1e-5)
        self.assertNotIn("grid cuts", err)

    def test_whether_the_miss_is_measured_changes_no_byte_of_out(self):
        # -q without --report skips the figure (nothing reads it); the warning, -v and --report
        # measure it. OUT is the same bytes either way, and only the quiet bake says nothing.
        outs, errs = [], {}
        for flags in (["-q"], [], ["-v"], ["-q", "--report", os.path.join(self.dir.name, "r.json")]):
            out = os.path.join(self.dir.name, "o%d.glb" % len(outs))
            p = subprocess.run([gbtest.BIN, "bake", FEATURES, "-o", out, "--animation", "corners24", "--fps", "30", *flags],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            errs[" ".join(flags[:2])] = p.stderr
            with open(out, "rb") as f:
                outs.append(f.read())
        self.assertTrue(all(o == outs[0] for o in outs))
        self.assertEqual(errs["-q"], "")
        self.assertIn("grid cuts", errs[""])
        self.assertIn("grid cuts", errs["-v"])


if __name__ == "__main__":
    unittest.main()
