"""gltf-bake bake: CLI behaviour on the project's own assets, checked against an independent glTF
reader and evaluator written here from the spec (Appendix C), and the Khronos validator on every
output. test_bake_shared.py runs the same checks over ../shared/assets."""
import base64
import bisect
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gbtest  # noqa: E402

VALIDATOR = os.environ.get("GB_VALIDATOR", os.path.join(gbtest.SOURCE, "tools", "validator", "validate.mjs"))
GOLDEN = os.path.join(gbtest.SOURCE, "tests", "golden", "bake")

# ------------------------------------------------------------------------------------------------
# An independent glTF reader: JSON, buffers (GLB BIN, files, data URIs), accessors with strides,
# normalized integers (KHR_mesh_quantization decode rules) and sparse substitution.

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FORMATS = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}


def normalized(ctype, c):
    if ctype == 5120:
        return max(c / 127.0, -1.0)
    if ctype == 5121:
        return c / 255.0
    if ctype == 5122:
        return max(c / 32767.0, -1.0)
    if ctype == 5123:
        return c / 65535.0
    return float(c)


class Gltf:
    def __init__(self, path):
        self.path = path
        with open(path, "rb") as f:
            data = f.read()
        self.raw = data
        bin_chunk = None
        if data[:4] == b"glTF":
            jlen = struct.unpack_from("<I", data, 12)[0]
            self.json = json.loads(data[20:20 + jlen].decode("utf-8"))
            at = 20 + jlen
            if at + 8 <= len(data):
                blen = struct.unpack_from("<I", data, at)[0]
                bin_chunk = data[at + 8:at + 8 + blen]
        else:
            self.json = json.loads(data.decode("utf-8"))
        self.buffers = []
        base = os.path.dirname(os.path.abspath(path))
        for b in self.json.get("buffers", []):
            uri = b.get("uri")
            if uri is None:
                self.buffers.append(bin_chunk)
            elif uri.startswith("data:"):
                self.buffers.append(base64.b64decode(uri.split(",", 1)[1]))
            else:
                with open(os.path.join(base, urllib.parse.unquote(uri)), "rb") as f:
                    self.buffers.append(f.read())

    def view_bytes(self, index):
        v = self.json["bufferViews"][index]
        off = v.get("byteOffset", 0)
        return self.buffers[v["buffer"]][off:off + v["byteLength"]]

    def accessor(self, index):
        """Elements as lists of floats."""
        a = self.json["accessors"][index]
        n, comps = a["count"], COMPONENTS[a["type"]]
        fmt, size = FORMATS[a["componentType"]]
        norm = a.get("normalized", False)
        out = [[0.0] * comps for _ in range(n)]
        if "bufferView" in a:
            v = self.json["bufferViews"][a["bufferView"]]
            buf = self.buffers[v["buffer"]]
            stride = v.get("byteStride", comps * size)
            base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
            for i in range(n):
                vals = struct.unpack_from("<%d%s" % (comps, fmt), buf, base + i * stride)
                out[i] = [normalized(a["componentType"], c) if norm else float(c) for c in vals]
        sp = a.get("sparse")
        if sp:
            iv, vv = sp["indices"], sp["values"]
            ifmt, isize = FORMATS[iv["componentType"]]
            ib = self.view_bytes(iv["bufferView"])
            vb = self.view_bytes(vv["bufferView"])
            for k in range(sp["count"]):
                i = struct.unpack_from("<" + ifmt, ib, iv.get("byteOffset", 0) + k * isize)[0]
                vals = struct.unpack_from("<%d%s" % (comps, fmt), vb, vv.get("byteOffset", 0) + k * comps * size)
                out[i] = [normalized(a["componentType"], c) if norm else float(c) for c in vals]
        return out

    def morph_targets(self, node):
        mesh = self.json["nodes"][node].get("mesh")
        if mesh is None:
            return 0
        return max((len(p.get("targets", [])) for p in self.json["meshes"][mesh]["primitives"]), default=0)


class Track:
    """One channel, flattened: times, per key a value list (and tangents for CUBICSPLINE)."""

    def __init__(self, g, anim, ch):
        s = anim["samplers"][ch["sampler"]]
        t = ch["target"]
        self.node = t.get("node")
        self.path = t["path"]
        if self.path == "pointer":
            self.pointer = t["extensions"]["KHR_animation_pointer"]["pointer"]
            # A node's TRS or weights through a pointer plays as that path (slerp for rotations).
            parts = self.pointer.split("/")
            if len(parts) == 4 and parts[1] == "nodes" and parts[3] in ("translation", "rotation", "scale", "weights"):
                self.node, self.path = int(parts[2]), parts[3]
        self.interp = s.get("interpolation", "LINEAR")
        self.times = [e[0] for e in g.accessor(s["input"])]
        flat = [c for e in g.accessor(s["output"]) for c in e]
        n = len(self.times)
        per = 3 if self.interp == "CUBICSPLINE" else 1
        w = len(flat) // (n * per)
        self.width = w
        rows = [flat[i * w:(i + 1) * w] for i in range(n * per)]
        if per == 3:
            self.a = rows[0::3]
            self.v = rows[1::3]
            self.b = rows[2::3]
        else:
            self.v = rows
        self.rotation = self.path == "rotation"
        if self.rotation and self.interp != "CUBICSPLINE":
            # Players normalize: quantized or sloppy keys are rotations of unit length.
            self.v = [normalize(q) for q in self.v]

    def sample(self, t):
        """glTF 2.0 Appendix C: clamp outside, STEP, LINEAR (slerp for rotations), CUBICSPLINE."""
        ts, v = self.times, self.v
        if t <= ts[0]:
            return list(v[0])
        if t >= ts[-1]:
            return list(v[-1])
        k = bisect.bisect_right(ts, t) - 1
        td = ts[k + 1] - ts[k]
        s = (t - ts[k]) / td
        if self.interp == "STEP":
            return list(v[k])
        if self.interp == "LINEAR":
            if self.rotation:
                return slerp(v[k], v[k + 1], s)
            return [(1 - s) * x + s * y for x, y in zip(v[k], v[k + 1])]
        s2, s3 = s * s, s * s * s
        out = [(2 * s3 - 3 * s2 + 1) * p0 + td * (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + td * (s3 - s2) * m1
               for p0, m0, p1, m1 in zip(v[k], self.b[k], v[k + 1], self.a[k + 1])]
        return normalize(out) if self.rotation else out


def normalize(q):
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q] if n > 0 else q


def slerp(a, b, s):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-c for c in b], -d
    if d > 1 - 1e-9:
        return normalize([(1 - s) * x + s * y for x, y in zip(a, b)])
    w = math.acos(min(1.0, d))
    sa, sb = math.sin((1 - s) * w) / math.sin(w), math.sin(s * w) / math.sin(w)
    return normalize([sa * x + sb * y for x, y in zip(a, b)])


def rotation_degrees(p, q):
    p, q = normalize(p), normalize(q)
    d = abs(sum(x * y for x, y in zip(p, q)))
    return math.degrees(2 * math.acos(min(1.0, d)))


def distance(track, p, q):
    if track.rotation:
        return rotation_degrees(p, q)
    return max(abs(x - y) for x, y in zip(p, q)) if p else 0.0


def tracks(g, anim_index):
    anim = g.json["animations"][anim_index]
    return [Track(g, anim, ch) for ch in anim["channels"]]


def by_target(g, anim_index):
    out = {}
    for t in tracks(g, anim_index):
        key = (t.node, t.path) if t.path != "pointer" else ("pointer", t.pointer)
        out[key] = t
    return out


def float_bits(values):
    return struct.pack("<%df" % len(values), *values)


# ------------------------------------------------------------------------------------------------
# Running and validating.

def assertClosesLoop(testcase, t, sign, msg=None):
    """The last key is the first bit for bit; a rotation may close on the other hemisphere (the
    exact negation, the same rotation) when continuity with the keys before it needs that, and
    then the report says loop_sign -1 (sign None: either is accepted)."""
    first, last = float_bits(t.v[0]), float_bits(t.v[-1])
    negated = float_bits([-x for x in t.v[0]])
    if t.rotation and (sign == -1 or (sign is None and last == negated)):
        testcase.assertEqual(negated, last, msg)
    else:
        testcase.assertEqual(first, last, msg)
    if t.rotation:
        for k in range(1, len(t.v)):
            testcase.assertGreaterEqual(sum(a * b for a, b in zip(t.v[k - 1], t.v[k])), 0, ("hemisphere", k, msg))


def validator_available():
    if not shutil.which("node"):
        return False
    return os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules", "gltf-validator"))


def validate(testcase, out, baseline=None):
    """The Khronos validator on an output: no errors, no warning the input did not have. Outputs
    are checked whenever the validator is installed (npm ci --prefix tools/validator)."""
    if not validator_available():
        return
    cmd = ["node", VALIDATOR]
    if baseline:
        cmd += ["--baseline", baseline]
    p = subprocess.run(cmd + [out], capture_output=True, timeout=300)
    testcase.assertEqual(p.returncode, 0, "validator on %s:\n%s" % (out, p.stderr.decode("utf-8", "replace")[-3000:]))


def bake(testcase, src, out, *flags, check=0):
    rc, stdout, stderr = gbtest.run("bake", src, "-o", out, *flags)
    testcase.assertEqual(rc, check, "gltf-bake bake %s -o %s %s: exit %d\n%s" % (src, out, " ".join(flags), rc, stderr))
    return stdout, stderr


def frame_checks(testcase, src_path, out_path, tol_frames=2e-5, tol_between=None, probes=3):
    """The baked clip against the source's own glTF evaluation: at every written key, and (with
    tol_between) at points between them. Returns the worst difference between frames relative to
    the channel's scale (degrees for rotations)."""
    src, out = Gltf(src_path), Gltf(out_path)
    worst = 0.0
    for a in range(len(src.json.get("animations", []))):
        s_tracks, o_tracks = by_target(src, a), by_target(out, a)
        testcase.assertEqual(set(s_tracks), set(o_tracks), "%s animation %d: channel targets differ" % (out_path, a))
        for key, st in s_tracks.items():
            ot = o_tracks[key]
            scale = 1.0
            if not st.rotation:
                flat = [c for v in st.v for c in v]
                scale = max(1.0, max(abs(c) for c in flat) if flat else 1.0)
            for t in ot.times:
                d = distance(st, st.sample(t), ot.sample(t))
                testcase.assertLessEqual(d, (tol_frames * 57.3 if st.rotation else tol_frames * scale),
                                         "%s %s at frame t=%g" % (out_path, key, t))
            if tol_between is None:
                continue
            for k in range(len(ot.times) - 1):
                t0, t1 = ot.times[k], ot.times[k + 1]
                s0, s1 = st.sample(t0), st.sample(t1)
                for j in range(1, probes + 1):
                    t = t0 + (t1 - t0) * j / (probes + 1)
                    here = st.sample(t)
                    d = distance(st, here, ot.sample(t))
                    worst = max(worst, d / (1 if st.rotation else scale))
                    # A LINEAR frame pair is a blend of the source at both frames, so it is never
                    # further from the source than the source moves away from those frames.
                    bound = max(distance(st, here, s0), distance(st, here, s1))
                    testcase.assertLessEqual(d, bound + (1e-3 if st.rotation else 1e-5 * scale),
                                             "%s %s between frames at t=%g: beyond the frames' own spread" % (out_path, key, t))
                    testcase.assertLessEqual(d, tol_between(st) * (1 if st.rotation else scale),
                                             "%s %s between frames at t=%g" % (out_path, key, t))
    return worst


def tol_30fps(track):
    """Between frames a 30 fps LINEAR bake cuts the corners of source keys that fall between its
    frames (Fox's 24 fps joints: up to 6.7 degrees mid-frame, inherent to any fixed grid); the
    spread bound in frame_checks is the tight check, this cap only catches gross errors."""
    return 10.0 if track.rotation else 0.1


class Env(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_bake_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def out(self, name):
        return os.path.join(self.dir, name)

    def data(self, name):
        gbtest.manifest()  # skips without generated data
        return os.path.join(gbtest.TESTDATA, name)


# ------------------------------------------------------------------------------------------------

class Help(unittest.TestCase):
    def test_help_names_every_flag_of_the_issue(self):
        rc, out, _ = gbtest.run("bake", "--help")
        self.assertEqual(rc, 0)
        for flag in ["IN", "-o", "--fps", "--interp", "--translation", "--rotation", "--scale", "--weights",
                     "--tension", "--continuity", "--bias", "--euler-order", "--loop", "--loop-period",
                     "--animation", "--range", "--output", "--keep-keys", "--report", "--depfile", "-q", "-v",
                     "--keep-times", "--quantize", "--embed", "--handle", "--ends", "--euler-curve"]:
            self.assertIn(flag, out, flag)

    def test_validator_is_installed(self):
        if not validator_available():
            self.skipTest("glTF-Validator not installed: npm ci --prefix tools/validator")


class Faithful(Env):
    def test_every_generated_asset_bakes_faithfully_and_validly(self):
        for entry in gbtest.manifest():
            if not entry.get("loads") or entry["file"].startswith("bad/"):
                continue
            src = os.path.join(gbtest.TESTDATA, entry["file"])
            with self.subTest(asset=entry["file"]):
                out = self.out(os.path.basename(entry["file"]) + ".glb")
                bake(self, src, out, "--fps", "30", "-q")
                validate(self, out, src if entry.get("valid") else None)
                frame_checks(self, src, out, tol_between=tol_30fps)

    def test_frames_on_keys_reproduce_them_bit_for_bit(self):
        # hierarchy.glb keys sit on a grid that 30 fps contains: each frame at a key is the key.
        src = self.data("hierarchy.glb")
        out = self.out("h.glb")
        bake(self, src, out, "--fps", "30", "-q")
        s, o = Gltf(src), Gltf(out)
        hits = 0
        for key, st in by_target(s, 0).items():
            ot = by_target(o, 0)[key]
            if st.interp == "STEP":
                continue
            for t, v in zip(st.times, st.v):
                t32 = struct.unpack("<f", struct.pack("<f", t))[0]
                if t32 in ot.times:
                    k = ot.times.index(t32)
                    self.assertEqual(float_bits(ot.v[k]), float_bits(v), "%s key at t=%g" % (key, t))
                    hits += 1
        self.assertGreater(hits, 0, "no key fell on a frame: the test proves nothing")

    def test_duration_is_kept_exactly(self):
        src = self.data("step_edges.gltf")
        out = self.out("s.glb")
        bake(self, src, out, "--fps", "24", "--interp", "linear", "-q")
        s, o = Gltf(src), Gltf(out)
        s_end = max(t.times[-1] for t in tracks(s, 0))
        for t in tracks(o, 0):
            self.assertEqual(struct.pack("<f", t.times[-1]), struct.pack("<f", s_end))
            self.assertEqual(t.times[0], min(x.times[0] for x in tracks(s, 0)))

    def test_step_tracks_stay_step_with_their_own_keys_under_auto(self):
        src = self.data("step_edges.gltf")
        out = self.out("step.glb")
        bake(self, src, out, "-q")
        s, o = by_target(Gltf(src), 0), by_target(Gltf(out), 0)
        for key, st in s.items():
            self.assertEqual(o[key].interp, "STEP")
            self.assertEqual(o[key].times, st.times, key)
            self.assertEqual(o[key].v, st.v, key)

    def test_explicit_mode_reinterprets_step_tracks(self):
        src = self.data("step_edges.gltf")
        out = self.out("lin.glb")
        bake(self, src, out, "--interp", "linear", "--fps", "30", "-q")
        validate(self, out, src)
        for t in tracks(Gltf(out), 0):
            self.assertEqual(t.interp, "LINEAR")

    def test_same_input_same_bytes(self):
        for name, ext in [("hierarchy.glb", ".glb"), ("loop_closed.gltf", ".gltf")]:
            src = self.data(name)
            a, b = self.out("a" + ext), self.out("b" + ext)
            bake(self, src, a, "--interp", "catmull-rom", "-q")
            bake(self, src, b, "--interp", "catmull-rom", "-q")
            with open(a, "rb") as fa, open(b, "rb") as fb:
                # A .gltf names its own .bin; everything else must match byte for byte.
                self.assertEqual(fa.read().replace(b'"b.bin"', b'"a.bin"'), fb.read().replace(b'"b.bin"', b'"a.bin"'), name)
            if ext == ".gltf":
                with open(self.out("a.bin"), "rb") as fa, open(self.out("b.bin"), "rb") as fb:
                    self.assertEqual(fa.read(), fb.read())

    def test_generator_names_gltf_bake_and_version(self):
        out = self.out("g.glb")
        bake(self, self.data("hierarchy.glb"), out, "-q")
        rc, version, _ = gbtest.run("--version")
        self.assertEqual(Gltf(out).json["asset"]["generator"], version.strip())
        self.assertTrue(version.startswith("gltf-bake "))


class Smooth(Env):
    MODES = [
        ["--interp", "catmull-rom"],
        ["--interp", "finite-difference"],
        ["--interp", "cardinal", "--tension", "0.5"],
        ["--interp", "kochanek-bartels", "--tension", "0.2", "--continuity", "-0.3", "--bias", "0.4"],
        ["--interp", "catmull-rom", "--rotation", "bezier-sphere"],
        ["--interp", "catmull-rom", "--rotation", "bezier-sphere", "--handle", "0.3333"],
        ["--rotation", "euler", "--euler-order", "YXZ"],
        ["--rotation", "euler", "--euler-curve", "catmull-rom"],
        ["--interp", "catmull-rom", "--output", "cubicspline"],
        ["--interp", "catmull-rom", "--keep-keys"],
        ["--interp", "kochanek-bartels", "--continuity", "0.5", "--keep-keys"],
        ["--interp", "catmull-rom", "--ends", "zero-slope", "--output", "step"],
        ["--interp", "catmull-rom", "--quantize", "16"],
        ["--interp", "linear", "--quantize", "8"],
    ]

    def test_each_mode_writes_a_valid_file(self):
        for name in ["hierarchy.glb", "loop_closed.gltf", "morph_grows.glb", "samples/swing.glb"]:
            src = self.data(name)
            for i, flags in enumerate(self.MODES):
                with self.subTest(asset=name, flags=flags):
                    out = self.out("m%d.glb" % i)
                    bake(self, src, out, "-q", *flags)
                    validate(self, out, src)
                    g = Gltf(out)
                    for t in tracks(g, 0):
                        if t.rotation:
                            for v in t.v:
                                self.assertAlmostEqual(math.sqrt(sum(c * c for c in v)), 1.0, delta=0.005 if "8" in flags else (1e-4 if "--quantize" in flags else 1e-5))

    def test_keep_keys_is_lossless_for_hermite_modes(self):
        # keep-keys writes CUBICSPLINE keys at the source times, no densification, and the written
        # curve passes through the source keys.
        src = self.data("hierarchy.glb")
        out = self.out("k.glb")
        stdout, _ = bake(self, src, out, "--interp", "catmull-rom", "--keep-keys", "--report", "-", "-q")
        report = json.loads(stdout)
        s, o = by_target(Gltf(src), 0), by_target(Gltf(out), 0)
        for key, st in s.items():
            ot = o[key]
            self.assertEqual(ot.interp, "CUBICSPLINE")
            self.assertEqual(len(ot.times), len(st.times), key)
            for t, v in zip(st.times, st.v):
                self.assertLessEqual(distance(st, ot.sample(t), v), 1e-4 if st.rotation else 1e-6, key)
        for ch in report["animations"][0]["channels"]:
            self.assertLess(ch["max_deviation"], 1e-3, ch)

    def test_cubicspline_output_tangents_are_the_derivative(self):
        # A catmull-rom translation written as CUBICSPLINE on the grid: the tangent at each frame is
        # the curve's slope, which central differences of the written values approximate.
        src = self.data("hierarchy.glb")
        out = self.out("c.glb")
        bake(self, src, out, "--interp", "catmull-rom", "--output", "cubicspline", "--fps", "120", "-q")
        validate(self, out, src)
        for t in tracks(Gltf(out), 0):
            if t.path != "translation":
                continue
            self.assertEqual(t.interp, "CUBICSPLINE")
            self.assertEqual(t.a[0], [0.0] * t.width)
            self.assertEqual(t.b[-1], [0.0] * t.width)
            for k in range(1, len(t.times) - 1):
                h = t.times[k + 1] - t.times[k - 1]
                for c in range(t.width):
                    slope = (t.v[k + 1][c] - t.v[k - 1][c]) / h
                    self.assertAlmostEqual(t.b[k][c], slope, delta=0.05 * max(1.0, abs(slope)))


class Loops(Env):
    def test_auto_closes_tracks_whose_last_key_is_the_first(self):
        src = self.data("loop_closed.gltf")
        out = self.out("l.glb")
        stdout, _ = bake(self, src, out, "--interp", "catmull-rom", "--report", "-", "-q")
        report = json.loads(stdout)
        sign = {}
        for ch in report["animations"][0]["channels"]:
            self.assertTrue(ch["looped"], ch)
            self.assertTrue(ch["loop_closed"], ch)
            sign[ch["channel"]] = ch.get("loop_sign", 1)
        for c, t in enumerate(tracks(Gltf(out), 0)):
            assertClosesLoop(self, t, sign[c])

    def test_loop_on_without_closing_key_needs_a_period(self):
        src = self.data("loop_open.gltf")
        out = self.out("o.glb")
        with open(out, "w") as f:
            f.write("old")
        _, err = bake(self, src, out, "--loop", "on", check=2)
        self.assertIn("--loop-period", err)
        with open(out) as f:
            self.assertEqual(f.read(), "old")

    def test_loop_period_closes_the_open_loop_seamlessly(self):
        src = self.data("loop_open.gltf")
        closed = self.data("loop_closed.gltf")
        out = self.out("p.glb")
        bake(self, src, out, "--interp", "catmull-rom", "--loop-period", "2", "-q")
        validate(self, out, src)
        o = by_target(Gltf(out), 0)
        for key, t in o.items():
            self.assertAlmostEqual(t.times[-1], 2.0, places=6)
            assertClosesLoop(self, t, None, key)
        # The same motion with its closing key, looped: the two bakes agree.
        out2 = self.out("c.glb")
        bake(self, closed, out2, "--interp", "catmull-rom", "--loop", "on", "-q")
        c = by_target(Gltf(out2), 0)
        for key, t in o.items():
            for k in range(0, len(t.times), 7):
                self.assertLessEqual(distance(t, t.v[k], c[key].sample(t.times[k])), 1e-4, key)


class Trim(Env):
    def test_range_starts_at_zero_and_is_exact_at_the_cuts(self):
        src = self.data("hierarchy.glb")
        out = self.out("r.glb")
        bake(self, src, out, "--range", "0.5:1.5", "-q")
        validate(self, out, src)
        s, o = by_target(Gltf(src), 0), by_target(Gltf(out), 0)
        for key, st in s.items():
            ot = o[key]
            self.assertEqual(ot.times[0], 0.0)
            self.assertAlmostEqual(ot.times[-1], 1.0, places=6)
            self.assertLessEqual(distance(st, ot.v[0], st.sample(0.5)), 1e-5, key)
            self.assertLessEqual(distance(st, ot.v[-1], st.sample(1.5)), 1e-5, key)

    def test_keep_times_keeps_the_source_timeline(self):
        src = self.data("hierarchy.glb")
        out = self.out("kt.glb")
        bake(self, src, out, "--range", "0.5:1.5", "--keep-times", "-q")
        for t in tracks(Gltf(out), 0):
            self.assertEqual(t.times[0], 0.5)
            self.assertEqual(t.times[-1], 1.5)

    def test_animation_selection_keeps_the_others_as_they_were(self):
        src = self.data("accessors.glb")
        g = Gltf(src)
        names = [a.get("name", "") for a in g.json["animations"]]
        out = self.out("sel.glb")
        stdout, _ = bake(self, src, out, "--animation", names[0], "--report", "-", "-q")
        report = json.loads(stdout)
        self.assertTrue(report["animations"][0]["baked"])
        self.assertTrue(all(not a["baked"] for a in report["animations"][1:]))
        o = Gltf(out)
        for a in range(1, len(names)):
            s_t, o_t = by_target(g, a), by_target(o, a)
            for key in s_t:
                self.assertEqual(o_t[key].times, s_t[key].times)
                self.assertEqual(o_t[key].v, s_t[key].v)
        bake(self, src, self.out("idx.glb"), "--animation", "1", "-q")
        _, err = bake(self, src, self.out("none.glb"), "--animation", "no such", check=2)
        self.assertIn("no animation", err)


class Writing(Env):
    def test_draco_bytes_stay_compressed_byte_for_byte(self):
        src = self.data("draco.gltf")
        out = self.out("d.glb")
        bake(self, src, out, "-q")
        validate(self, out, src)
        self.assertDracoKept(src, out)

    def assertDracoKept(self, src, out):
        s, o = Gltf(src), Gltf(out)
        found = 0
        for sm, om in zip(s.json["meshes"], o.json["meshes"]):
            for sp, op in zip(sm["primitives"], om["primitives"]):
                se = sp.get("extensions", {}).get("KHR_draco_mesh_compression")
                if not se:
                    continue
                oe = op["extensions"]["KHR_draco_mesh_compression"]
                self.assertEqual(s.view_bytes(se["bufferView"]), o.view_bytes(oe["bufferView"]))
                self.assertEqual(se["attributes"], oe["attributes"])
                found += 1
        self.assertGreater(found, 0)
        self.assertEqual(s.json.get("extensionsRequired"), o.json.get("extensionsRequired"))

    def test_everything_but_animations_is_kept(self):
        src = self.data("skinned_arm.glb")
        out = self.out("k.glb")
        bake(self, src, out, "--interp", "catmull-rom", "-q")
        s, o = Gltf(src), Gltf(out)
        for key in ["nodes", "meshes", "skins", "materials", "scenes", "scene", "extensionsUsed", "extras"]:
            self.assertEqual(s.json.get(key), o.json.get(key), key)
        for a in ["asset"]:
            self.assertEqual(s.json[a].get("version"), o.json[a].get("version"))
        # Mesh and skin accessors decode to the same numbers.
        for mesh_s, mesh_o in zip(s.json["meshes"], o.json["meshes"]):
            for ps, po in zip(mesh_s["primitives"], mesh_o["primitives"]):
                for name, acc in ps["attributes"].items():
                    self.assertEqual(s.accessor(acc), o.accessor(po["attributes"][name]))
        self.assertEqual(len(o.json["buffers"]), 1)

    def test_old_animation_data_is_removed(self):
        src = self.data("accessors.gltf")
        out = self.out("rm.glb")
        bake(self, src, out, "--fps", "2", "-q")
        s, o = Gltf(src), Gltf(out)
        used = set()
        for a in o.json["animations"]:
            for smp in a["samplers"]:
                used.update([smp["input"], smp["output"]])
        anim_accessors = len(used)
        self.assertLessEqual(len(o.json["accessors"]), len(s.json["accessors"]) - sum(
            1 for i in range(len(s.json["accessors"])) if i in {x for a in s.json["animations"] for smp in a["samplers"] for x in (smp["input"], smp["output"])}) + anim_accessors)

    def test_pointer_channels_are_baked_as_their_property(self):
        """pointer.gltf animates a material's baseColorFactor (vec4 in [0, 1]) through
        KHR_animation_pointer: --interp applies to it, the grid is the bake's, and Catmull-Rom's
        overshoot is clamped into the colour's range (docs/pointers.md)."""
        src = self.data("pointer.gltf")
        out = self.out("p.glb")
        stdout, _ = bake(self, src, out, "--interp", "catmull-rom", "--report", "-", "-q")
        validate(self, out, src)
        report = json.loads(stdout)
        channels = report["animations"][0]["channels"]
        self.assertFalse([c for c in channels if c["kept"]], channels)
        pointers = [c for c in channels if c.get("pointer", "").startswith("/materials/")]
        self.assertEqual(len(pointers), 1, channels)
        self.assertEqual(pointers[0]["mode"], "catmull-rom")
        self.assertEqual(pointers[0]["pointer_type"], "float4")
        o = by_target(Gltf(out), 0)
        pk = [k for k in o if k[0] == "pointer"][0]
        self.assertEqual(len(o[pk].times), report["animations"][0]["frames"])
        for v in o[pk].v:
            for c in v:
                self.assertTrue(0 <= c <= 1, v)

    def test_gltf_output_with_bin_or_embedded(self):
        src = self.data("hierarchy.glb")
        out = self.out("x.gltf")
        bake(self, src, out, "-q")
        self.assertTrue(os.path.exists(self.out("x.bin")))
        validate(self, out, src)
        emb = self.out("e.gltf")
        bake(self, src, emb, "--embed", "-q")
        self.assertFalse(os.path.exists(self.out("e.bin")))
        validate(self, emb, src)
        frame_checks(self, out, emb)

    def test_stdout_gets_a_glb(self):
        p = subprocess.run([gbtest.BIN, "bake", self.data("hierarchy.glb"), "-o", "-", "-q"], capture_output=True, timeout=60)
        self.assertEqual(p.returncode, 0)
        self.assertEqual(p.stdout[:4], b"glTF")
        self.assertEqual(struct.unpack_from("<I", p.stdout, 8)[0], len(p.stdout))

    def test_images_keep_their_bytes_and_relative_uris_still_resolve(self):
        if not gbtest.SHARED or not os.path.isdir(gbtest.SHARED):
            self.skipTest("shared assets absent")
        src = os.path.join(gbtest.SHARED, "AnimatedCube", "AnimatedCube.gltf")
        sub = os.path.join(self.dir, "deeper", "folder")
        os.makedirs(sub)
        out = os.path.join(sub, "cube.gltf")
        bake(self, src, out, "-q")
        s, o = Gltf(src), Gltf(out)
        for si, oi in zip(s.json["images"], o.json["images"]):
            with open(os.path.join(os.path.dirname(src), urllib.parse.unquote(si["uri"])), "rb") as a, \
                    open(os.path.join(sub, urllib.parse.unquote(oi["uri"])), "rb") as b:
                self.assertEqual(a.read(), b.read())
        validate(self, out, src)


class Errors(Env):
    def test_bad_inputs_fail_cleanly_and_leave_out_untouched(self):
        for entry in gbtest.manifest():
            if entry.get("loads", True):
                continue
            with self.subTest(asset=entry["file"]):
                out = self.out("out.glb")
                with open(out, "wb") as f:
                    f.write(b"previous")
                _, err = bake(self, os.path.join(gbtest.TESTDATA, entry["file"]), out, check=1)
                self.assertTrue(err.startswith("gltf-bake: "), err)
                self.assertEqual(len(err.strip().splitlines()), 1 if "\n  " not in err else len(err.strip().splitlines()))
                with open(out, "rb") as f:
                    self.assertEqual(f.read(), b"previous")
                self.assertEqual(sorted(os.listdir(self.dir)), ["out.glb"])

    def test_usage_errors_exit_2_before_reading(self):
        src = self.data("hierarchy.glb")
        cases = [
            ["--translation", "bezier-sphere"],
            ["--scale", "euler"],
            ["--interp", "slerp"],
            ["--interp", "wobbly"],
            ["--tension", "2", "--interp", "cardinal"],
            ["--fps", "0"],
            ["--range", "2:1"],
            ["--range", "abc"],
            ["--loop", "sometimes"],
            ["--loop", "off", "--loop-period", "2"],
            ["--euler-order", "xxz"],
            ["--output", "bezier"],
            ["--keep-times"],
            ["--quantize", "12"],
            ["--embed"],
        ]
        for flags in cases:
            with self.subTest(flags=flags):
                out = self.out("u.glb")
                _, err = bake(self, src, out, *flags, check=2)
                self.assertFalse(os.path.exists(out))
        _, err = bake(self, src, self.out("x.obj"), check=2)
        self.assertIn(".glb or .gltf", err)
        _, err = bake(self, os.path.join(self.dir, "missing.glb"), self.out("m.glb"), check=1)

    def test_cubicspline_mode_on_linear_keys_is_a_usage_error(self):
        _, err = bake(self, self.data("hierarchy.glb"), self.out("c.glb"), "--interp", "cubicspline", check=2)
        self.assertIn("cubicspline", err)


class Reporting(Env):
    def test_report_has_every_channel(self):
        src = self.data("hierarchy.glb")
        out, rep = self.out("r.glb"), self.out("r.json")
        bake(self, src, out, "--interp", "catmull-rom", "--report", rep, "-q")
        with open(rep) as f:
            report = json.load(f)
        s = Gltf(src)
        self.assertEqual(len(report["animations"]), len(s.json["animations"]))
        chans = report["animations"][0]["channels"]
        self.assertEqual(len(chans), len(s.json["animations"][0]["channels"]))
        for c in chans:
            for k in ["mode", "source_keys", "output_keys", "loop_closed", "max_deviation", "deviation_unit"]:
                self.assertIn(k, c)
            self.assertEqual(c["mode"], "catmull-rom")
            self.assertEqual(c["deviation_unit"], "degrees" if c["path"] == "rotation" else "units")
            self.assertGreaterEqual(c["max_deviation"], 0)

    def test_report_deviation_matches_an_independent_measure(self):
        # LINEAR source baked at 30 fps under auto, keys off the grid: the report's deviation is the
        # chord error the independent evaluator also sees between frames.
        src = self.data("step_edges.gltf")
        out = self.out("d.glb")
        stdout, _ = bake(self, src, out, "--interp", "linear", "--fps", "10", "--report", "-", "-q")
        report = json.loads(stdout)
        s, o = Gltf(src), Gltf(out)
        st, ot = tracks(s, 0), tracks(o, 0)
        for c, a, b in zip(report["animations"][0]["channels"], st, ot):
            a.interp = "LINEAR"  # the chosen curve: the keys joined linearly
            # Two piecewise-linear curves are furthest apart at a key of one of them: probing every
            # key of both gives the exact largest difference (rotations: to slerp's curvature).
            probes = sorted(set(b.times) | {t for t in a.times if b.times[0] <= t <= b.times[-1]})
            worst = 0.0
            for t in probes:
                p, q = a.sample(t), b.sample(t)
                worst = max(worst, rotation_degrees(p, q) if a.rotation else
                            (max(abs(x - y) for x, y in zip(p, q)) if a.path == "weights" else
                             math.sqrt(sum((x - y) ** 2 for x, y in zip(p, q)))))
            self.assertAlmostEqual(c["max_deviation"], worst, delta=1e-3 * max(worst, 1e-3) + 1e-5, msg=c)

    def test_summary_quiet_and_verbose(self):
        src = self.data("hierarchy.glb")
        _, err = bake(self, src, self.out("a.glb"))
        self.assertIn("baked", err)
        _, err = bake(self, src, self.out("b.glb"), "-q")
        self.assertEqual(err, "")
        _, err = bake(self, src, self.out("c.glb"), "-v")
        self.assertIn("channels[0]", err)
        self.assertIn("max deviation", err)

    def test_depfile_names_in_and_its_external_files(self):
        src = self.data("accessors_percent.gltf")
        out, dep = self.out("o.glb"), self.out("o.d")
        bake(self, src, out, "--depfile", dep, "-q")
        with open(dep) as f:
            rule = f.read()
        self.assertTrue(rule.startswith(out.replace(" ", "\\ ") + ":"), rule)
        self.assertIn(src, rule)
        self.assertIn("accessors\\ é.bin", rule)
        self.assertTrue(rule.endswith("\n"))


class Golden(Env):
    """Committed expectations for the project's own assets: sampled playback of the baked output,
    compared with a tolerance. Regenerate with GB_UPDATE_GOLDEN=1 (and review the diff)."""

    CASES = [
        ("hierarchy.glb", []),
        ("hierarchy.glb", ["--interp", "catmull-rom", "--fps", "24"]),
        ("loop_closed.gltf", ["--interp", "kochanek-bartels", "--tension", "0.3", "--loop", "on"]),
        ("step_edges.gltf", ["--fps", "60"]),
        ("samples/swing.glb", ["--rotation", "bezier-sphere", "--interp", "catmull-rom", "--output", "cubicspline"]),
        ("morph_grows.glb", ["--weights", "finite-difference", "--fps", "10"]),
        ("hierarchy.glb", ["--interp", "catmull-rom", "--keep-keys"]),
    ]

    @staticmethod
    def sampled(path):
        g = Gltf(path)
        out = []
        for a in range(len(g.json.get("animations", []))):
            for t in tracks(g, a):
                t0, t1 = t.times[0], t.times[-1]
                times = [t0 + (t1 - t0) * i / 40 for i in range(41)]
                out.append({"animation": a, "node": t.node, "path": t.path, "interpolation": t.interp,
                            "keys": len(t.times), "start": t0, "end": t1,
                            "values": [[round(c, 6) for c in t.sample(x)] for x in times]})
        return out

    def test_golden_outputs(self):
        update = os.environ.get("GB_UPDATE_GOLDEN") == "1"
        for i, (name, flags) in enumerate(self.CASES):
            with self.subTest(asset=name, flags=flags):
                src = self.data(name)
                out = self.out("g%d.glb" % i)
                bake(self, src, out, "-q", *flags)
                validate(self, out, src)
                got = self.sampled(out)
                tag = os.path.basename(name).split(".")[0] + ("_" + "_".join(f.strip("-") for f in flags) if flags else "_auto")
                path = os.path.join(GOLDEN, tag.replace(".", "p") + ".json")
                if update:
                    os.makedirs(GOLDEN, exist_ok=True)
                    with open(path, "w") as f:
                        json.dump({"asset": name, "flags": flags, "channels": got}, f, indent=1)
                        f.write("\n")
                    continue
                self.assertTrue(os.path.exists(path), "missing golden %s (GB_UPDATE_GOLDEN=1 makes it)" % path)
                with open(path) as f:
                    want = json.load(f)["channels"]
                self.assertEqual(len(got), len(want))
                for g, w in zip(got, want):
                    for k in ["animation", "node", "path", "interpolation", "keys"]:
                        self.assertEqual(g[k], w[k], (k, w["node"], w["path"]))
                    self.assertAlmostEqual(g["end"], w["end"], places=5)
                    for gv, wv in zip(g["values"], w["values"]):
                        if w["path"] == "rotation" and sum(a * b for a, b in zip(gv, wv)) < 0:
                            gv = [-a for a in gv]  # q and -q: the same rotation
                        for a, b in zip(gv, wv):
                            self.assertAlmostEqual(a, b, delta=1e-4, msg=(w["node"], w["path"]))
                # Byte identity across two runs.
                again = self.out("g%d_again.glb" % i)
                bake(self, src, again, "-q", *flags)
                with open(out, "rb") as fa, open(again, "rb") as fb:
                    self.assertEqual(fa.read(), fb.read())


if __name__ == "__main__":
    unittest.main()
