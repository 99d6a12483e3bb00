"""bake's clip tools (issue 16): --split, --split-file, --keep-source, --loop-blend, --root-motion.

Expectations come from outside the tool: the generated take's moves are formulas (clips/take.gltf,
data/gen/clips.cpp), outputs are played by tests/cli/gltf_eval.py (an independent glTF player
with its own hierarchy composition), and the loop-blend and root-motion checks are properties
(a seam equal bit for bit, matching slopes, a window's change bounded by the gap, a constant
horizontal world position) or figures derived from the walk's formulas.
"""
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import gbtest  # noqa: E402
import gltf_eval as ge  # noqa: E402

VALIDATOR = os.environ.get("GB_VALIDATOR", os.path.join(gbtest.SOURCE, "tools", "validator", "validate.mjs"))


def validator_available():
    return bool(shutil.which("node")) and os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules", "gltf-validator"))


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def rot_y(angle):
    return [0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]


# The take's three moves (data/gen/clips.cpp), each on its own clock tau from 0.
MOVES = {
    "rise": (0.0, 1.0, lambda tau: ([0.0, 3 * tau ** 2 - 2 * tau ** 3, 0.0], [0.0, 0.0, 0.0, 1.0])),
    "turn": (1.0, 2.5, lambda tau: ([0.0, 1.0, 0.0], rot_y(math.pi / 2 * tau / 1.5))),
    "hop": (2.5, 4.0, lambda tau: ([0.0, 1 + 2 * (tau / 1.5) * (1 - tau / 1.5), 0.0], rot_y(math.pi / 2))),
}

# The walk (data/gen/clips.cpp): the hips' translation and yaw in local units, world = armature.
WALK_DRIFT = 1.6 * 2.0     # local units along -Y over the 2 s take
WALK_TURN = 15 * 2.0       # degrees about the world up axis over the take
ARMATURE_SCALE = 0.5


class Env(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="gb_clips_")
        self.outputs = []

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def asset(self, name):
        gbtest.manifest()  # skips when the generated data is missing
        path = os.path.join(gbtest.TESTDATA, name)
        self.assertTrue(os.path.exists(path), path)
        return path

    def bake(self, src, name, *flags, ext=".glb"):
        """Bakes src with a report; returns (output path, report)."""
        out, rep = os.path.join(self.tmp, name + ext), os.path.join(self.tmp, name + ".json")
        rc, _, err = gbtest.run("bake", src, "-o", out, "--report", rep, "-q", *flags)
        self.assertEqual(rc, 0, "gltf-bake bake %s %s: exit %d\n%s" % (src, " ".join(map(str, flags)), rc, err))
        with open(rep) as f:
            report = json.load(f)
        self.outputs.append((src, out))
        return out, report

    def usage_error(self, src, *flags):
        rc, _, err = gbtest.run("bake", src, "-o", os.path.join(self.tmp, "never.glb"), *flags)
        self.assertEqual(rc, 2, err)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "never.glb")))
        self.assertEqual(len(err.strip().splitlines()), 1, err)
        return err

    def validate_outputs(self):
        if not validator_available():
            return
        for src, out in self.outputs:
            p = subprocess.run(["node", VALIDATOR, "--baseline", src, out], capture_output=True, timeout=600)
            self.assertEqual(p.returncode, 0, p.stdout.decode()[-3000:] + p.stderr.decode()[-3000:])
        self.outputs = []


def channel(anim, node, path):
    return anim.by_target()[(node, path)]


class Splits(Env):
    SPLITS = ["--split", "rise=0:1", "--split", "turn=1:2.5", "--split", "hop=2.5:4"]

    def test_three_moves_equal_their_formulas(self):
        src = self.asset("clips/take.gltf")
        for flags, tol_mid in ((["--fps", "30"], 1e-3), (["--fps", "10", "--output-interpolation", "cubicspline"], 2e-5)):
            out, report = self.bake(src, "moves" + flags[1], *self.SPLITS, *flags)
            doc = ge.Document(out)
            anims = doc.animations()
            self.assertEqual([a.name for a in anims], ["rise", "turn", "hop"])  # the source is gone
            self.assertEqual([a["split_of"] for a in report["animations"]], ["take"] * 3)
            for anim in anims:
                start, end, move = MOVES[anim.name]
                t_ch, r_ch = channel(anim, 0, "translation"), channel(anim, 0, "rotation")
                self.assertEqual(anim.start, 0.0)
                self.assertEqual(anim.end, f32(end - start))
                # Written keys are the curve's values at their times, the cuts exact.
                for ch in (t_ch, r_ch):
                    for t, v in zip(ch.times, ch.values):
                        want = move(t)[0 if ch is t_ch else 1]
                        if ch is t_ch:
                            self.assertLess(math.dist(v, want), 2e-6, (anim.name, t))
                        else:
                            self.assertLess(ge.rotation_degrees(v, want), 1e-3, (anim.name, t))
                for ch in (t_ch, r_ch):
                    self.assertEqual(ch.values[0], [f32(c) for c in ch.values[0]])
                # Between keys, what a player shows stays on the formula (LINEAR: within the chord).
                for k in range(len(t_ch.times) - 1):
                    t = (t_ch.times[k] + t_ch.times[k + 1]) / 2
                    pose = doc.pose(anim, t)[0]
                    self.assertLess(math.dist(pose.translation, move(t)[0]), tol_mid, (anim.name, t))
                    self.assertLess(ge.rotation_degrees(pose.rotation, move(t)[1]), 0.01, (anim.name, t))
        self.validate_outputs()

    def test_the_closed_move_loops_under_auto(self):
        src = self.asset("clips/take.gltf")
        out, report = self.bake(src, "hop", "--split", "hop=2.5:4", "--output-interpolation", "cubicspline")
        anim = ge.Document(out).animation(0)
        for ch in anim.channels:
            self.assertEqual(struct.pack("<%df" % ch.width, *ch.values[0]), struct.pack("<%df" % ch.width, *ch.values[-1]))
        self.assertTrue(all(c["loop_closed"] for c in report["animations"][0]["channels"]))
        # The open moves do not close.
        _, report = self.bake(src, "rise", "--split", "rise=0:1")
        self.assertFalse(report["animations"][0]["channels"][0]["loop_closed"])

    def test_frames_files_and_flags_give_the_same_bytes(self):
        src = self.asset("clips/take.gltf")
        a, _ = self.bake(src, "flags", *self.SPLITS)
        b, _ = self.bake(src, "frames", "--split", "rise=0-30f", "--split", "turn=30-75f", "--split", "hop=75-120f")
        csv = os.path.join(self.tmp, "clips.csv")
        with open(csv, "w") as f:
            f.write("name,start,end\n# the three moves\nrise,0,1\nturn, 30f, 75f\n\nhop,2.5,4\n")
        c, _ = self.bake(src, "csv", "--split-file", csv)
        js = os.path.join(self.tmp, "clips.json")
        with open(js, "w") as f:
            json.dump({"clips": [{"name": "rise", "start": 0, "end": 1}, {"name": "turn", "start": "30f", "end": 2.5},
                                 {"name": "hop", "start": 2.5, "end": "120f"}]}, f)
        d, _ = self.bake(src, "json", "--split-file", js)
        again, _ = self.bake(src, "again", *self.SPLITS)
        data = []
        for p in (a, b, c, d, again):
            with open(p, "rb") as f:
                data.append(f.read())
        for other in data[1:]:
            self.assertEqual(data[0], other)

    def test_keep_source_and_overlaps(self):
        src = self.asset("clips/take.gltf")
        out, report = self.bake(src, "keep", "--split", "first=0:2.5", "--split", "middle=0.5:3", "--keep-source")
        doc = ge.Document(out)
        self.assertEqual([a.name for a in doc.animations()], ["take", "first", "middle"])
        take, middle = doc.animation(0), doc.animation(2)
        self.assertEqual(take.end, 4.0)
        self.assertEqual(middle.end, f32(2.5))
        # The overlapping split plays the source from 0.5 s on.
        for tau in (0.0, 0.3, 1.25, 2.5):
            self.assertLess(math.dist(doc.pose(middle, tau)[0].translation, doc.pose(take, tau + 0.5)[0].translation), 2e-3)
        self.assertEqual(report["animations"][2]["start"], 0.5)
        self.validate_outputs()

    def test_compose_with_modes_rates_reduction_and_output(self):
        src = self.asset("clips/take.gltf")
        for name, flags in (("cr", ["--interp", "catmull-rom", "--fps", "24"]),
                            ("red", ["--max-error", "0.0001", "--fps", "60"]),
                            ("cs", ["--output-interpolation", "cubicspline", "--fps", "12", "--rotation", "bezier-sphere"]),
                            ("step", ["--output-interpolation", "step", "--quantize", "16"]),
                            ("keys", ["--keep-keys"])):
            out, report = self.bake(src, name, *self.SPLITS, *flags)
            doc = ge.Document(out)
            for anim in doc.animations():
                start, end, move = MOVES[anim.name]
                self.assertEqual(anim.end, f32(end - start), name)
                for tau in (0.0, end - start):
                    pose = doc.pose(anim, tau)[0]
                    self.assertLess(math.dist(pose.translation, move(tau)[0]), 1e-4, (name, anim.name, tau))
                    self.assertLess(ge.rotation_degrees(pose.rotation, move(tau)[1]), 0.02, (name, anim.name, tau))
        self.validate_outputs()

    def test_usage_errors_name_the_split(self):
        src = self.asset("clips/take.gltf")
        self.assertIn("--split hop=3:5", self.usage_error(src, "--split", "hop=3:5"))
        self.assertIn("past the end", self.usage_error(src, "--split", "hop=3:5"))
        self.assertIn("given twice", self.usage_error(src, "--split", "a=0:1", "--split", "a=1:2"))
        self.assertIn("empty", self.usage_error(src, "--split", "=0:1"))
        self.assertIn("control character", self.usage_error(src, "--split", "a\tb=0:1"))
        self.assertIn("END must be after START", self.usage_error(src, "--split", "a=2:1"))
        self.assertIn("expected NAME=START:END", self.usage_error(src, "--split", "a=0..1"))
        self.assertIn("taken by", self.usage_error(src, "--split", "take=0:1", "--keep-source"))
        self.assertIn("exclude", self.usage_error(src, "--split", "a=0:1", "--range", "0:1"))
        self.assertIn("--keep-source goes with --split", self.usage_error(src, "--keep-source"))
        bad = os.path.join(self.tmp, "bad.csv")
        with open(bad, "w") as f:
            f.write("rise,0,1\nturn,one,2\n")
        self.assertIn("bad.csv:2", self.usage_error(src, "--split-file", bad))
        self.assertIn("cannot read", self.usage_error(src, "--split-file", os.path.join(self.tmp, "none.csv")))
        # Several animations selected: the split needs one named.
        two = self.asset("reduce/features.gltf")
        self.assertIn("--animation", self.usage_error(two, "--split", "a=0:0.5"))


class LoopBlend(Env):
    def walk(self):
        return self.asset("clips/walk.gltf")

    def test_seam_is_exact_and_the_slope_carries_across(self):
        out, report = self.bake(self.walk(), "blend", "--loop-blend", "0.5", "--output-interpolation", "cubicspline")
        anim = ge.Document(out).animation(0)
        for ch in anim.channels:
            first, last = ch.values[0], ch.values[-1]
            sign = -1.0 if ch.rotation and ge.dot(first, last) < 0 else 1.0
            self.assertEqual(struct.pack("<%df" % ch.width, *first), struct.pack("<%df" % ch.width, *[sign * c for c in last]))
            # The incoming tangent at the end is the outgoing one at the start: no kink at the seam.
            for a, b in zip(ch.in_tangents[-1], ch.out_tangents[0]):
                self.assertAlmostEqual(a, sign * b, delta=1e-5 + 1e-5 * abs(b))
            # A player's slope just before the end and just after the start agree (second-order
            # one-sided differences: the window bends the curve hard near the seam).
            h, e = 1e-3, anim.end
            before = [(3 * x - 4 * y + z) / (2 * h) for x, y, z in zip(ch.sample(e), ch.sample(e - h), ch.sample(e - 2 * h))]
            after = [(-3 * x + 4 * y - z) / (2 * h) for x, y, z in zip(ch.sample(0.0), ch.sample(h), ch.sample(2 * h))]
            scale = max(1.0, max(map(abs, after)))
            for a, b in zip(before, after):
                self.assertAlmostEqual(a, sign * b, delta=2e-3 * scale)
        for c in report["animations"][0]["channels"]:
            self.assertTrue(c["loop_closed"] and c["looped"], c)
        hips_t = report["animations"][0]["channels"][0]
        hips_r = report["animations"][0]["channels"][1]
        self.assertAlmostEqual(hips_t["loop_blend_gap"], WALK_DRIFT, delta=1e-4)
        self.assertAlmostEqual(hips_r["loop_blend_gap"], WALK_TURN, delta=1e-3)
        self.assertEqual(hips_t["mode"], "linear")
        self.assertEqual(hips_t["source_keys"], 121)
        self.validate_outputs()

    def test_the_window_changes_the_take_by_no_more_than_the_gap(self):
        plain, _ = self.bake(self.walk(), "plain")
        out, report = self.bake(self.walk(), "blend", "--loop-blend", "0.5")
        a, b = ge.Document(plain).animation(0), ge.Document(out).animation(0)
        gaps = {c["channel"]: (c["loop_blend_gap"], c["loop_blend_slope_gap"]) for c in report["animations"][0]["channels"]}
        for pc, bc in zip(a.channels, b.channels):
            self.assertEqual(pc.times, bc.times)
            gap, slope_gap = gaps[pc.index]
            # D' is (nearly) zero for the walk: its periodic parts end with the slope they start with.
            bound = gap + 4 / 27 * 0.5 * slope_gap
            for t, p, q in zip(pc.times, pc.values, bc.values):
                change = ge.distance(pc.path, p, q)
                if t < 1.5 - 1e-6:
                    self.assertLess(change, 1e-5, (pc.path, t))  # before the window: the take as it was
                else:
                    self.assertLessEqual(change, bound * (1 + 1e-6) + 1e-6, (pc.path, t))
        # The hips' drift is the biggest gap and it is closed; their slopes match at the ends
        # already (sines, symmetric about the seam), so D' is rounding only.
        self.assertGreater(gaps[0][0], 3)
        self.assertLess(gaps[0][1], 1e-3)
        self.assertEqual(b.channels[0].values[0], b.channels[0].values[-1])

    def test_loops_under_loop_on_and_with_every_tool(self):
        walk = self.walk()
        rc, _, err = gbtest.run("bake", walk, "-o", os.path.join(self.tmp, "x.glb"), "--loop", "on")
        self.assertEqual(rc, 2, err)  # the take does not close by itself
        for name, flags in (("on", ["--loop", "on"]), ("cr", ["--interp", "catmull-rom", "--fps", "24"]),
                            ("red", ["--max-error", "0.01%"]), ("keys", ["--keep-keys"]),
                            ("split", ["--split", "second=1:2"]),
                            ("root", ["--root-motion", "in-place"])):
            out, report = self.bake(walk, name, "--loop-blend", "0.4", *flags)
            for ch in ge.Document(out).animation(0).channels:
                sign = -1.0 if ch.rotation and ge.dot(ch.values[0], ch.values[-1]) < 0 else 1.0
                self.assertEqual(ch.values[0], [sign * c for c in ch.values[-1]], (name, ch.path))
            self.assertTrue(all(c["loop_closed"] for c in report["animations"][0]["channels"]), name)
        self.validate_outputs()

    def test_usage(self):
        walk = self.walk()
        self.assertIn("--loop-blend", self.usage_error(walk, "--loop-blend", "-1"))
        self.assertIn("exclude", self.usage_error(walk, "--loop-blend", "0.5", "--loop-period", "2"))


class RootMotion(Env):
    HIPS, FOOT_L, FOOT_R = 2, 0, 1

    def world(self, doc, anim, t):
        return doc.world_matrices(doc.pose(anim, t))

    def test_in_place_keeps_the_root_still_on_the_ground_plane(self):
        walk = self.asset("clips/walk.gltf")
        sidecar = os.path.join(self.tmp, "walk.root.json")
        out, report = self.bake(walk, "inplace", "--root-motion", "in-place", "--root-motion-out", sidecar, "--fps", "60")
        doc = ge.Document(out)
        anim = doc.animation(0)
        w0 = self.world(doc, anim, 0.0)
        h0 = ge.transform_point(w0[self.HIPS], (0, 0, 0))
        heights, feet = set(), []
        for k in range(41):
            t = 2.0 * k / 40
            w = self.world(doc, anim, t)
            h = ge.transform_point(w[self.HIPS], (0, 0, 0))
            self.assertAlmostEqual(h[0], h0[0], delta=1e-5, msg=t)
            self.assertAlmostEqual(h[2], h0[2], delta=1e-5, msg=t)
            heights.add(h[1])
            foot = ge.transform_point(w[self.FOOT_L], (0, 0, 0))
            feet.append([f - g for f, g in zip(foot, h)])
        self.assertAlmostEqual(max(heights) - min(heights), 0.1, delta=0.01)  # the bob stays: 0.05 world units each way
        # The feet still stride relative to the hips: 0.6 local units each way, 0.3 in the world.
        along = [f[2] for f in feet]
        self.assertGreater(max(along) - min(along), 0.55)
        # The removed motion, against the walk's formulas: world x = 0.15 sin 2 pi t, z = 0.8 t.
        rm = report["animations"][0]["root_motion"]
        self.assertEqual(rm["node"], self.HIPS)
        self.assertAlmostEqual(rm["displacement"][2], WALK_DRIFT * ARMATURE_SCALE, delta=1e-5)
        self.assertAlmostEqual(rm["average_velocity"][2], WALK_DRIFT * ARMATURE_SCALE / 2, delta=1e-5)
        self.assertAlmostEqual(rm["displacement"][0], 0.0, delta=1e-5)
        n = 20000
        length = sum(math.hypot(0.15 * 2 * math.pi * math.cos(2 * math.pi * (i + 0.5) * 2 / n), 0.8) * 2 / n for i in range(n))
        self.assertAlmostEqual(rm["distance"], length, delta=0.002 * length)
        with open(sidecar) as f:
            side = json.load(f)
        s = side["animations"][0]
        self.assertEqual((s["animation"], s["node"]), ("walk", self.HIPS))
        self.assertEqual(len(s["times"]), len(s["translation"]))
        self.assertEqual(len(s["times"]), 121)
        for t, r in zip(s["times"], s["translation"]):
            self.assertAlmostEqual(r[0], 0.15 * math.sin(2 * math.pi * t), delta=2e-4)
            self.assertAlmostEqual(r[2], 0.8 * t, delta=2e-5)
            self.assertEqual(r[1], 0.0)
        self.validate_outputs()

    def test_in_place_yaw_keeps_the_heading(self):
        walk = self.asset("clips/walk.gltf")
        out, report = self.bake(walk, "yaw", "--root-motion", "in-place-yaw", "--loop-blend", "0.3")
        doc = ge.Document(out)
        anim = doc.animation(0)

        def heading(t):
            m = self.world(doc, anim, t)[self.HIPS]
            x = [m[0][0], m[1][0], m[2][0]]  # the hips' local x axis in the world
            return math.atan2(x[2], x[0])

        h0 = heading(0.0)
        for k in range(21):
            self.assertAlmostEqual(heading(2.0 * k / 20), h0, delta=1e-4)
        rm = report["animations"][0]["root_motion"]
        self.assertAlmostEqual(rm["yaw_degrees"], WALK_TURN, delta=1e-3)
        self.validate_outputs()

    def test_root_choice_and_sidecar_rules(self):
        walk = self.asset("clips/walk.gltf")
        _, report = self.bake(walk, "foot", "--root-motion", "in-place", "--root", "foot_l")
        self.assertEqual(report["animations"][0]["root_motion"]["node"], self.FOOT_L)
        _, report = self.bake(walk, "byindex", "--root-motion", "in-place", "--root", "1")
        self.assertEqual(report["animations"][0]["root_motion"]["node"], self.FOOT_R)
        self.assertIn("--root nosuch", self.usage_error(walk, "--root-motion", "in-place", "--root", "nosuch"))
        self.assertIn("--root goes with", self.usage_error(walk, "--root", "hips"))
        self.assertIn("--root-motion-out goes with", self.usage_error(walk, "--root-motion-out", "x.json"))
        self.assertIn("--root-motion", self.usage_error(walk, "--root-motion", "sideways"))
        # The sidecar is all or nothing with OUT: a folder that is not there fails before anything is written.
        out = os.path.join(self.tmp, "none.glb")
        rc, _, err = gbtest.run("bake", walk, "-o", out, "--root-motion", "in-place",
                                "--root-motion-out", os.path.join(self.tmp, "missing", "r.json"))
        self.assertEqual(rc, 1, err)
        self.assertFalse(os.path.exists(out))
        # Default root of a skinned asset: the least deep joint of its first skin that the
        # animation moves (translation or rotation), else its top joint; found here from the JSON.
        arm = self.asset("skinned_arm.glb")
        j = gbtest.read_gltf_json(arm)
        joints = j["skins"][0]["joints"]
        parent = {c: i for i, n in enumerate(j["nodes"]) for c in n.get("children", [])}

        def depth(n):
            return 0 if n not in parent else 1 + depth(parent[n])

        moved = sorted({c["target"]["node"] for c in j["animations"][0]["channels"]
                        if c["target"].get("path") in ("translation", "rotation") and c["target"].get("node") in joints},
                       key=lambda n: (depth(n), n))
        root = moved[0] if moved else next(n for n in joints if parent.get(n) not in joints)
        _, report = self.bake(arm, "arm", "--root-motion", "in-place-yaw")
        rm = report["animations"][0].get("root_motion")
        if moved:
            self.assertEqual(rm["node"], root)
        else:
            self.assertIsNone(rm)  # a root that no channel moves: nothing removed

    def test_a_closed_loop_stays_closed(self):
        src = self.asset("reduce/loop.gltf")  # every track's last key is a bit copy of its first
        out, report = self.bake(src, "loop", "--root-motion", "in-place-yaw", "--interp", "catmull-rom")
        self.assertTrue(all(c["loop_closed"] and c["looped"] for c in report["animations"][0]["channels"]))
        for ch in ge.Document(out).animation(0).channels:
            sign = -1.0 if ch.rotation and ge.dot(ch.values[0], ch.values[-1]) < 0 else 1.0
            self.assertEqual(ch.values[0], [sign * c for c in ch.values[-1]], ch.path)

    def test_a_real_skinned_walk(self):
        fox = os.path.join(gbtest.SHARED, "Fox", "glTF", "Fox.gltf") if gbtest.SHARED else ""
        if not os.path.exists(fox):
            fox = os.path.join(gbtest.SHARED, "Fox", "Fox.gltf") if gbtest.SHARED else ""
        if not os.path.exists(fox):
            self.skipTest("shared assets (Fox) absent")
        out, report = self.bake(fox, "fox", "--animation", "Walk", "--root-motion", "in-place")
        walk = next(a for a in report["animations"] if a["name"] == "Walk")
        root = walk["root_motion"]["node"]
        doc = ge.Document(out)
        anim = next(a for a in doc.animations() if a.name == "Walk")
        p0 = ge.transform_point(self.world(doc, anim, anim.start)[root], (0, 0, 0))
        for k in range(9):
            t = anim.start + (anim.end - anim.start) * k / 8
            p = ge.transform_point(self.world(doc, anim, t)[root], (0, 0, 0))
            self.assertAlmostEqual(p[0], p0[0], delta=1e-3, msg=t)
            self.assertAlmostEqual(p[2], p0[2], delta=1e-3, msg=t)
        self.assertGreater(walk["root_motion"]["distance"], 0)

    def test_outputs_are_byte_identical_run_to_run(self):
        walk = self.asset("clips/walk.gltf")
        flags = ["--root-motion", "in-place-yaw", "--loop-blend", "0.5", "--split", "a=0:1.5", "--split", "b=0.5:2"]
        a, _ = self.bake(walk, "one", *flags)
        b, _ = self.bake(walk, "two", *flags)
        with open(a, "rb") as fa, open(b, "rb") as fb:
            self.assertEqual(fa.read(), fb.read())


class DocsExamples(Env):
    def test_the_examples_of_clips_md_run(self):
        gbtest.manifest()
        with open(os.path.join(gbtest.SOURCE, "docs", "clips.md")) as f:
            text = f.read()
        block = text.split("```sh\n", 1)[1].split("```", 1)[0]
        lines = [l for l in block.splitlines() if l.startswith("gltf-bake ")]
        self.assertGreaterEqual(len(lines), 6)
        shutil.copytree(os.path.join(gbtest.TESTDATA, "clips"), os.path.join(self.tmp, "clips"))
        binary = os.path.abspath(gbtest.BIN) if os.sep in gbtest.BIN else gbtest.BIN
        for line in lines:
            args = line.split()[1:]
            p = subprocess.run([binary, *args], cwd=self.tmp, capture_output=True, text=True, timeout=300)
            if args[0] == "render" and p.returncode == 1 and "GL" in p.stderr:
                continue  # no OSMesa here: the sheets are checked where render works
            self.assertEqual(p.returncode, 0, line + "\n" + p.stderr)
        with open(os.path.join(self.tmp, "walk-inplace.root.json")) as f:
            self.assertEqual(json.load(f)["animations"][0]["node"], RootMotion.HIPS)
        self.assertEqual([a.name for a in ge.Document(os.path.join(self.tmp, "frames.glb")).animations()], ["take", "rise", "hop"])


if __name__ == "__main__":
    unittest.main()
