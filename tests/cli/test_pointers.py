"""KHR_animation_pointer through bake, sample, inspect and diff, checked against the independent
player in gltf_eval.py (glTF Appendix C) and against the properties' legal ranges (the glTF
Object Model and the extensions' schemas, restated here), never against gltf-bake's own output."""
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import unittest

import gbtest
import gltf_eval
from gbtest import run, SHARED, TESTDATA

VALIDATOR = os.environ.get("GB_VALIDATOR", os.path.join(gbtest.SOURCE, "tools", "validator", "validate.mjs"))

# The legal range of each property the generated files animate (lo, hi, lo exclusive).
RANGES = {
    "/materials/0/pbrMetallicRoughness/baseColorFactor": (0, 1, False),
    "/materials/0/emissiveFactor": (0, 1, False),
    "/cameras/0/perspective/yfov": (0, math.inf, True),
    "/extensions/KHR_lights_punctual/lights/0/color": (0, 1, False),
    "/extensions/KHR_lights_punctual/lights/0/intensity": (0, math.inf, False),
}
TYPES = {
    "/nodes/0/translation": "float3", "/nodes/0/rotation": "float4", "/nodes/0/scale": "float3",
    "/nodes/1/weights": "float[]", "/materials/0/pbrMetallicRoughness/baseColorFactor": "float4",
    "/materials/0/emissiveFactor": "float3",
    "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/offset": "float2",
    "/cameras/0/perspective/yfov": "float", "/extensions/KHR_lights_punctual/lights/0/color": "float3",
    "/extensions/KHR_lights_punctual/lights/0/intensity": "float", "/meshes/1/weights": "float[]",
}


def validator_available():
    return bool(shutil.which("node")) and os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules", "gltf-validator"))


def pointers(anim):
    """{pointer: channel} of an evaluated animation."""
    return {c.pointer: c for c in anim.channels if c.pointer}


def close(a, b, tol=1e-5):
    return all(abs(x - y) <= tol * max(1.0, abs(y)) for x, y in zip(a, b)) and len(a) == len(b)


class Pointers(unittest.TestCase):
    def setUp(self):
        if not TESTDATA or not os.path.exists(os.path.join(TESTDATA, "pointers", "kinds.gltf")):
            self.skipTest("generated test data missing (run through ctest)")
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def data(self, name):
        return os.path.join(TESTDATA, "pointers", name)

    def bake(self, src, name, *flags):
        out = os.path.join(self.tmp, name)
        code, stdout, err = run("bake", src, "-o", out, "--report", "-", *flags)
        self.assertEqual(code, 0, err)
        if validator_available():
            p = subprocess.run(["node", VALIDATOR, "--baseline", src, out], capture_output=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout.decode() + p.stderr.decode())
        return out, json.loads(stdout), err

    def test_every_kind_bakes_onto_the_grid_as_the_source_plays(self):
        src = self.data("kinds.gltf")
        out, report, _ = self.bake(src, "k.glb", "--fps", "30")
        s, o = gltf_eval.Document(src), gltf_eval.Document(out)
        self.assertIn("KHR_animation_pointer", o.json["extensionsUsed"])
        sp, op = pointers(s.animation(0)), pointers(o.animation(0))
        self.assertEqual(set(sp), set(op))  # every channel keeps its pointer target
        for c in o.json["animations"][0]["channels"]:
            self.assertEqual(c["target"]["path"], "pointer")
            self.assertNotIn("node", c["target"])
        for p, ch in op.items():
            with self.subTest(pointer=p):
                if p == "/nodes/0/scale":  # STEP: its own keys, exact edges
                    self.assertEqual(ch.interpolation, "STEP")
                    self.assertEqual(ch.times, sp[p].times)
                    self.assertEqual(ch.values, sp[p].values)
                    continue
                self.assertEqual(ch.interpolation, "LINEAR")
                self.assertEqual(len(ch.times), 61)
                for k, t in enumerate(ch.times):
                    self.assertAlmostEqual(t * 30, round(t * 30), places=3)
                    self.assertTrue(close(ch.values[k], sp[p].sample(t)), (t, ch.values[k], sp[p].sample(t)))
        baked = [c for c in report["animations"][0]["channels"] if not c["kept"]]
        self.assertEqual(len(baked), 10)
        self.assertEqual({c["pointer"]: c["pointer_type"] for c in baked}, {p: TYPES[p] for p in sp})
        # The morph-weights array of a mesh: one SCALAR weight per element, two per key.
        mw = o.json["animations"][1]["samplers"][0]
        acc = o.json["accessors"][mw["output"]]
        self.assertEqual(acc["type"], "SCALAR")
        self.assertEqual(acc["count"], 2 * o.json["accessors"][mw["input"]]["count"])

    def test_smooth_modes_stay_inside_each_property_range(self):
        src = self.data("kinds.gltf")
        s = gltf_eval.Document(src)
        base = pointers(s.animation(0))["/materials/0/pbrMetallicRoughness/baseColorFactor"]
        # Independently: Catmull-Rom through the green keys 0, 0.5, 1, 1 overshoots 1 on the last
        # segment (tangent (1 - 0.5) / (2 - 0.37) at t = 1.1, zero-slope end), so an unclamped bake would too.
        t, g = base.times, [v[1] for v in base.values]
        m1 = (g[3] - g[1]) / (t[3] - t[1])
        h = t[3] - t[2]
        peak = max(g[2] * (2 * x ** 3 - 3 * x ** 2 + 1) + h * m1 * (x ** 3 - 2 * x ** 2 + x) + g[3] * (3 * x ** 2 - 2 * x ** 3)
                   for x in [i / 100 for i in range(101)])
        self.assertGreater(peak, 1.01)
        for flags in (["--fps", "10", "--interp", "catmull-rom", "--output", "cubicspline"],
                      ["--fps", "24", "--interp", "catmull-rom"],
                      ["--keep-keys", "--interp", "catmull-rom"]):
            with self.subTest(flags=flags):
                out, report, err = self.bake(src, "s.glb", *flags)
                self.assertIn("clamped", err)
                clamped = {c["pointer"]: c.get("clamped", 0) for c in report["animations"][0]["channels"]}
                self.assertGreater(clamped["/materials/0/pbrMetallicRoughness/baseColorFactor"], 0)
                op = pointers(gltf_eval.Document(out).animation(0))
                for p, (lo, hi, open_lo) in RANGES.items():
                    ch = op[p]
                    end = ch.times[-1]
                    for i in range(2001):
                        for x in ch.sample(end * i / 2000):
                            self.assertTrue(x > lo if open_lo else x >= lo - 1e-7, (p, x))
                            self.assertLessEqual(x, hi + 1e-7, p)
                if "--keep-keys" in flags:  # a key of the source stays exactly where it was
                    for p in RANGES:
                        sc = pointers(s.animation(0))[p]
                        for k, tk in enumerate(sc.times):
                            self.assertTrue(close(op[p].sample(tk), sc.values[k], 1e-6), (p, tk))

    def test_range_animation_and_max_error_apply(self):
        src = self.data("kinds.gltf")
        out, report, _ = self.bake(src, "r.glb", "--range", "0.2:1.5", "--fps", "20", "--animation", "every_kind")
        s, o = gltf_eval.Document(src), gltf_eval.Document(out)
        sp, op = pointers(s.animation(0)), pointers(o.animation(0))
        for p in RANGES:
            ch = op[p]
            self.assertAlmostEqual(ch.times[0], 0, places=6)
            self.assertAlmostEqual(ch.times[-1], 1.3, places=5)
            for k, tk in enumerate(ch.times):
                self.assertTrue(close(ch.values[k], sp[p].sample(tk + 0.2)), (p, tk))
        self.assertFalse(report["animations"][1]["baked"])  # not selected: written as it was
        out, report, _ = self.bake(src, "m.glb", "--max-error", "0.01%", "--max-error-weights", "1e-4")
        op = pointers(gltf_eval.Document(out).animation(0))
        for c in report["animations"][0]["channels"]:
            p = c["pointer"]
            if p not in RANGES:
                continue
            src_ch, out_ch = sp[p], op[p]
            if src_ch.interpolation == "LINEAR":
                # Piecewise linear: the fewest keys are the source's own (the corners), played within the bound.
                self.assertIn("reduced within", c["note"])
                self.assertEqual(len(out_ch.times), len(src_ch.times))
                for i in range(401):
                    t = src_ch.times[-1] * i / 400
                    self.assertTrue(close(out_ch.sample(t), src_ch.sample(t), 1e-4), (p, t))
            else:  # the CUBICSPLINE emissive between 30 fps frames misses 1e-4: said, every candidate kept
                self.assertIn("not held", c["note"])
                self.assertEqual(c["output_keys"], c["candidates"])

    def test_node_pointers_follow_their_path_flags(self):
        src = self.data("kinds.gltf")
        _, report, _ = self.bake(src, "n.glb", "--rotation", "bezier-sphere", "--translation", "catmull-rom", "--interp", "linear")
        modes = {c["pointer"]: c["mode"] for c in report["animations"][0]["channels"]}
        self.assertEqual(modes["/nodes/0/rotation"], "bezier-sphere")
        self.assertEqual(modes["/nodes/0/translation"], "catmull-rom")
        self.assertEqual(modes["/materials/0/emissiveFactor"], "linear")

    def test_visibility_is_step_only_and_stays_bytes(self):
        src = self.data("visibility.gltf")
        out, report, _ = self.bake(src, "v.glb", "--interp", "catmull-rom", "--output", "cubicspline")
        s, o = gltf_eval.Document(src), gltf_eval.Document(out)
        ptr = "/nodes/4/extensions/KHR_node_visibility/visible"
        sc, oc = pointers(s.animation(0))[ptr], pointers(o.animation(0))[ptr]
        self.assertEqual(oc.interpolation, "STEP")
        self.assertEqual(oc.times, sc.times)
        self.assertEqual([v[0] for v in oc.values], [1, 0, 1, 0])
        acc = o.json["accessors"][o.json["animations"][0]["samplers"][o.json["animations"][0]["channels"][0]["sampler"]]["output"]]
        self.assertEqual(acc["componentType"], 5121)
        self.assertFalse(acc.get("normalized", False))
        self.assertNotIn("KHR_mesh_quantization", o.json.get("extensionsUsed", []))
        note = report["animations"][0]["channels"][0]["note"]
        self.assertIn("STEP only", note)
        colour = pointers(o.animation(0))["/materials/0/pbrMetallicRoughness/baseColorFactor"]
        self.assertEqual(colour.interpolation, "CUBICSPLINE")

    def test_unresolved_pointers_are_kept_with_a_warning(self):
        src = self.data("lenient.gltf")
        out, report, err = self.bake(src, "l.glb", "--fps", "10", "--interp", "catmull-rom")
        chans = report["animations"][0]["channels"]
        self.assertEqual([c["kept"] for c in chans], [False, True, True, True, True, True])
        for i in range(1, 6):
            self.assertIn("channels[%d]: pointer" % i, err)
        s, o = gltf_eval.Document(src), gltf_eval.Document(out)
        for i in range(1, 6):
            self.assertEqual(o.animation(0).channels[i].times, s.animation(0).channels[i].times)
            self.assertEqual(o.animation(0).channels[i].values, s.animation(0).channels[i].values)
        # A malformed pointer (RFC 6901 "~2") and one past every material: warnings, never a crash.
        with open(src) as f:
            d = json.load(f)
        d["animations"][0]["channels"][0]["target"]["extensions"]["KHR_animation_pointer"]["pointer"] = "/materials/0~2/x"
        d["animations"][0]["channels"][1]["target"]["extensions"]["KHR_animation_pointer"]["pointer"] = "/materials/99999999999/emissiveFactor"
        bad = os.path.join(self.tmp, "bad.gltf")
        shutil.copy(self.data("lenient.bin"), self.tmp)
        with open(bad, "w") as f:
            json.dump(d, f)
        code, _, err = run("bake", bad, "-o", os.path.join(self.tmp, "b.glb"))
        self.assertEqual(code, 0, err)
        self.assertIn("is not a JSON pointer", err)

    def test_sample_prints_pointer_values_as_the_source_plays(self):
        src = self.data("kinds.gltf")
        sp = pointers(gltf_eval.Document(src).animation(0))
        times = [0.1, 0.5, 1.7]
        code, out, err = run("sample", src, "--times", ",".join(map(str, times)), "--format", "json", "--animation", "0")
        self.assertEqual(code, 0, err)
        samples = json.loads(out)["animations"][0]["samples"]
        floats = [p for p in TYPES if p in sp and not p.startswith("/nodes/")]
        for smp, t in zip(samples, times):
            self.assertEqual(set(smp["pointers"]), set(floats))
            for p in floats:
                v = smp["pointers"][p]
                self.assertTrue(close(v if isinstance(v, list) else [v], sp[p].sample(t)), (p, t))
        code, out, _ = run("sample", src, "--times", "0.5", "--animation", "0")
        lines = out.splitlines()
        self.assertTrue(lines[0].endswith(",weights,pointer,value"))
        rows = [l.split(",") for l in lines[1:]]
        by_pointer = {r[-2]: [float(x) for x in r[-1].split()] for r in rows if r[-2]}
        for p in floats:
            self.assertTrue(close(by_pointer[p], sp[p].sample(0.5)), p)
        self.assertTrue(all(len(r) == len(lines[0].split(",")) for r in rows))
        code, out, _ = run("sample", self.data("visibility.gltf"), "--times", "0.2,0.5", "--format", "json")
        vis = [s["pointers"]["/nodes/4/extensions/KHR_node_visibility/visible"] for s in json.loads(out)["animations"][0]["samples"]]
        self.assertEqual(vis, [True, False])

    def test_inspect_names_each_pointer_target_and_type(self):
        code, out, err = run("inspect", "--json", self.data("kinds.gltf"))
        self.assertEqual(code, 0, err)
        for a in json.loads(out)["animations"]:
            for c in a["channels"]:
                pt = c["pointer_target"]
                self.assertTrue(pt["resolved"])
                self.assertEqual(pt["type"], TYPES[c["pointer"]])
        code, out, _ = run("inspect", "--json", self.data("lenient.gltf"))
        problems = [c["pointer_target"].get("problem") for c in json.loads(out)["animations"][0]["channels"]]
        self.assertIsNone(problems[0])
        self.assertTrue(all(problems[1:]))

    def test_diff_compares_pointer_values(self):
        src = self.data("kinds.gltf")
        keys, _, _ = self.bake(src, "kk.glb", "--keep-keys")
        code, out, err = run("diff", src, keys, "--json")
        self.assertEqual(code, 0, out + err)
        smooth, _, _ = self.bake(src, "cr.glb", "--interp", "catmull-rom", "--fps", "30")
        code, out, _ = run("diff", src, smooth, "--json")
        self.assertEqual(code, 1)
        over = [c for c in json.loads(out)["animations"][0]["channels"] if not c["within"]]
        self.assertIn("pointer /materials/0/emissiveFactor", [c["channel"] for c in over])


class DocsExamples(unittest.TestCase):
    def test_the_examples_of_docs_pointers_md_run(self):
        gen = os.environ.get("GB_GEN", "")
        if not gen or not os.path.exists(gen):
            self.skipTest("gltf-bake-gen not built")
        with open(os.path.join(gbtest.SOURCE, "docs", "pointers.md")) as f:
            script = re.search(r"```sh\n(.*?)```", f.read(), re.S).group(1)
        with tempfile.TemporaryDirectory() as tmp:
            bin_dir = os.path.join(tmp, "bin")
            os.makedirs(bin_dir)
            os.symlink(os.path.abspath(gbtest.BIN), os.path.join(bin_dir, "gltf-bake"))
            os.symlink(os.path.abspath(gen), os.path.join(bin_dir, "gltf-bake-gen"))
            env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
            p = subprocess.run(["bash", "-e", "-c", script], cwd=tmp, env=env, capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
            self.assertIn("catmull-rom moved the curves", p.stdout)
            self.assertIn("left as it was", p.stderr)


class SharedPointerAssets(unittest.TestCase):
    def setUp(self):
        self.files = [os.path.join(SHARED, "AnimateAllTheThings", "24_animation_pointer.gltf"),
                      os.path.join(SHARED, "WhackAMole", "WhackAMole.glb")]
        if not SHARED or not all(os.path.exists(f) for f in self.files):
            self.skipTest("../shared/assets is absent")
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_bake_validate_sample(self):
        for src in self.files:
            for flags in (["--fps", "30"], ["--fps", "15", "--interp", "catmull-rom", "--rotation", "bezier-sphere",
                                            "--output", "cubicspline"]):
                with self.subTest(src=os.path.basename(src), flags=flags):
                    out = os.path.join(self.tmp, "o.glb")
                    code, stdout, err = run("bake", src, "-o", out, "--report", "-", *flags)
                    self.assertEqual(code, 0, err)
                    report = json.loads(stdout)
                    baked = [c for a in report["animations"] for c in a["channels"] if not c["kept"]]
                    self.assertTrue(baked and all(c["pointer"] for c in baked))
                    if validator_available():
                        p = subprocess.run(["node", VALIDATOR, "--baseline", src, out], capture_output=True, timeout=300)
                        self.assertEqual(p.returncode, 0, p.stdout.decode() + p.stderr.decode())
                    o = gltf_eval.Document(out)
                    for a in o.animations():
                        for c in a.channels:
                            self.assertTrue(c.pointer)
            code, out, err = run("sample", src, "--times", "0.5", "--format", "json")
            self.assertEqual(code, 0, err)
        # AnimateAllTheThings: the pointers the Object Model does not resolve are the only ones kept.
        code, stdout, _ = run("bake", self.files[0], "-o", os.path.join(self.tmp, "a.glb"), "--report", "-", "-q")
        kept = [c["pointer"] for c in json.loads(stdout)["animations"][0]["channels"] if c["kept"]]
        self.assertEqual(kept, ["/materials/5/normalTexture/offset", "/materials/6/occlusionTexture/strength"])


if __name__ == "__main__":
    unittest.main()
