"""bake --max-error (issue 11): the fewest keys whose playback keeps every node's world-space
virtual points within the bound of the chosen curve, at every time.

Everything is checked against an independent evaluation: gltf_eval plays each channel as glTF
Appendix C says, and this module composes the hierarchy itself (its own affine math), computes the
scene size and the virtual points from the issue's definitions, and probes densely (8 points per
frame interval, every source key time, just before every STEP key). Nothing here reuses gltf-bake's
code or trusts its figures: the report's figures are compared with the measured ones.

Definitions (issue 11): scene size = diagonal of the world-space box of every mesh's POSITION
min/max corners, transformed by the rest world matrix of each node that instantiates the mesh (no
mesh bounds: the box of the node origins); L = 1 % of it; a node's virtual points are its origin and
the three points along its local axes at world distance L from it at rest; the error at time t is
the largest distance between a virtual point under the source's playback and under the output's.
Morph weights have their own absolute bound.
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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gbtest  # noqa: E402
import gltf_eval as ge  # noqa: E402

VALIDATOR = os.environ.get("GB_VALIDATOR", os.path.join(gbtest.SOURCE, "tools", "validator", "validate.mjs"))
PROBES = 8            # probes per frame interval
FPS = 30
REL, ABS = 1e-6, 1e-9  # float slack on the bound: D (1 + REL) + ABS
AGREE = 0.05          # the report's figure and the measured one agree within 5 %


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def f32s(values):
    return struct.pack("<%df" % len(values), *values)


# ------------------------------------------------------------------------------------------------
# Affine 3x4 matrices as 12-tuples, row-major (r00 r01 r02 tx r10 ... tz): M = T * R * S.

IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def trs(t, r, s):
    x, y, z, w = r
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n > 0:
        x, y, z, w = x / n, y / n, z / n, w / n
    sx, sy, sz = s
    return ((1 - 2 * (y * y + z * z)) * sx, 2 * (x * y - z * w) * sy, 2 * (x * z + y * w) * sz, t[0],
            2 * (x * y + z * w) * sx, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z - x * w) * sz, t[1],
            2 * (x * z - y * w) * sx, 2 * (y * z + x * w) * sy, (1 - 2 * (x * x + y * y)) * sz, t[2])


def from_column_major(m):
    return (m[0], m[4], m[8], m[12], m[1], m[5], m[9], m[13], m[2], m[6], m[10], m[14])


def compose(a, b):
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = b
    return (a0 * b0 + a1 * b4 + a2 * b8, a0 * b1 + a1 * b5 + a2 * b9, a0 * b2 + a1 * b6 + a2 * b10, a0 * b3 + a1 * b7 + a2 * b11 + a3,
            a4 * b0 + a5 * b4 + a6 * b8, a4 * b1 + a5 * b5 + a6 * b9, a4 * b2 + a5 * b6 + a6 * b10, a4 * b3 + a5 * b7 + a6 * b11 + a7,
            a8 * b0 + a9 * b4 + a10 * b8, a8 * b1 + a9 * b5 + a10 * b9, a8 * b2 + a9 * b6 + a10 * b10, a8 * b3 + a9 * b7 + a10 * b11 + a11)


def transform(m, p):
    return (m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
            m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
            m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11])


# ------------------------------------------------------------------------------------------------
# Playing one animation of a document and composing its hierarchy.

class Player:
    """World matrices and morph weights of every node of `doc` while animation `index` plays (None:
    the rest pose). Channels play through gltf_eval (Appendix C); composition is this module's."""

    def __init__(self, doc, index=None):
        self.doc = doc
        nodes = doc.json.get("nodes", [])
        parents = doc.parents()
        self.parent = [parents.get(i, -1) for i in range(len(nodes))]
        self.order, seen = [], set()

        def visit(i):
            if i in seen:
                return
            seen.add(i)
            if self.parent[i] >= 0:
                visit(self.parent[i])
            self.order.append(i)

        for i in range(len(nodes)):
            visit(i)
        self.rest, self.rest_local, self.rest_weights = [], [], []
        for i, n in enumerate(nodes):
            p = doc.rest_pose(i)
            self.rest.append(p)
            matrix = "matrix" in n and not any(k in n for k in ("translation", "rotation", "scale"))
            self.rest_local.append(from_column_major(n["matrix"]) if matrix else trs(p.translation, p.rotation, p.scale))
            self.rest_weights.append(p.weights)
        self.tracks = {}  # node -> {path: channel}
        self.channels = []
        if index is not None:
            for c in doc.animation(index).channels:
                if c.node is not None and c.path in ("translation", "rotation", "scale", "weights"):
                    self.tracks.setdefault(c.node, {})[c.path] = c
                    self.channels.append(c)
        # Only nodes at or under an animated one move; the others keep their rest world matrix.
        self.rest_world = [None] * len(nodes)
        for i in self.order:
            p = self.parent[i]
            self.rest_world[i] = compose(self.rest_world[p], self.rest_local[i]) if p >= 0 else self.rest_local[i]
        moved = {n for n, tr in self.tracks.items() if any(k in tr for k in ("translation", "rotation", "scale"))}
        self.moving = []
        for i in self.order:
            if i in moved or (self.parent[i] >= 0 and self.parent[i] in moved):
                moved.add(i)
                self.moving.append(i)

    def worlds(self, t):
        out = list(self.rest_world)
        for i in self.moving:
            local = self.rest_local[i]
            tr = self.tracks.get(i)
            if tr and any(p in tr for p in ("translation", "rotation", "scale")):
                r = self.rest[i]
                local = trs(tr["translation"].sample(t) if "translation" in tr else r.translation,
                            tr["rotation"].sample(t) if "rotation" in tr else r.rotation,
                            tr["scale"].sample(t) if "scale" in tr else r.scale)
            p = self.parent[i]
            out[i] = compose(out[p], local) if p >= 0 else local
        return out

    def weights(self, node, t):
        tr = self.tracks.get(node, {})
        return tr["weights"].sample(t) if "weights" in tr else list(self.rest_weights[node])


def scene_size(doc):
    """Diagonal of the rest world box of every mesh's POSITION min/max (each instancing node's rest
    world matrix), else of the node origins. Returns (size, whether meshes gave it)."""
    worlds = Player(doc).worlds(0.0)
    pts = []
    for i, n in enumerate(doc.json.get("nodes", [])):
        if "mesh" not in n:
            continue
        for prim in doc.json["meshes"][n["mesh"]].get("primitives", []):
            acc = doc.json["accessors"][prim["attributes"]["POSITION"]] if "POSITION" in prim.get("attributes", {}) else {}
            lo, hi = acc.get("min"), acc.get("max")
            if not lo or not hi:
                continue
            for c in range(8):
                pts.append(transform(worlds[i], (hi[0] if c & 1 else lo[0], hi[1] if c & 2 else lo[1], hi[2] if c & 4 else lo[2])))
    meshes = bool(pts)
    if not pts:
        pts = [(m[3], m[7], m[11]) for m in worlds]
    if not pts:
        return 0.0, False
    return math.dist([min(p[k] for p in pts) for k in range(3)], [max(p[k] for p in pts) for k in range(3)]), meshes


def virtual_points(doc, L):
    """Per node: its origin and the local points along its axes at world distance L at rest."""
    out = []
    for m in Player(doc).worlds(0.0):
        pts = [(0.0, 0.0, 0.0)]
        for j in range(3):
            length = math.sqrt(m[j] ** 2 + m[4 + j] ** 2 + m[8 + j] ** 2)
            e = [0.0, 0.0, 0.0]
            e[j] = L / length if length > 1e-12 else L
            pts.append(tuple(e))
        out.append(pts)
    return out


def frame_times(start, end, fps=FPS):
    """The frame grid on the source timeline: start + k / fps before the end, then the end; as
    written (float32) times they must increase, so a frame that rounds onto the end gives way."""
    out, k = [start], 1
    while start + k / fps < end - 1e-9 * max(1.0, abs(end)):
        out.append(start + k / fps)
        k += 1
    while len(out) > 1 and f32(out[-1]) >= f32(end):
        out.pop()
    if end > start:
        out.append(end)
    return out


def probe_times(anim, start, end, fps=FPS, intervals=None):
    """PROBES points per frame interval (all intervals, or `intervals` of them spread over the
    clip), every source key time in [start, end] and the time just before every STEP key."""
    frames = frame_times(start, end, fps)
    chosen = range(len(frames) - 1)
    if intervals is not None and len(frames) - 1 > intervals:
        step = (len(frames) - 1) / intervals
        chosen = sorted({int(i * step) for i in range(intervals)})
    ts = {frames[0], frames[-1]}
    for i in chosen:
        a, b = frames[i], frames[i + 1]
        ts.update(a + (b - a) * k / PROBES for k in range(PROBES + 1))
    for c in anim.channels:
        for t in c.times:
            if start <= t <= end:
                ts.add(t)
                if c.interpolation == "STEP" and t > start:
                    ts.add(math.nextafter(t, -math.inf))
    return sorted(ts)


class Measure:
    """The source side of one document, computed once: scene size, L, virtual points, and per
    animation the truth's world points and weights at the probe times."""

    def __init__(self, path, intervals=None):
        self.path = path
        self.doc = ge.Document(path)
        self.size, self.meshes = scene_size(self.doc)
        self.L = 0.01 * self.size if self.size > 0 else 0.01
        self.points = virtual_points(self.doc, self.L)
        self.intervals = intervals
        self.cache = {}

    def truth(self, index):
        if index not in self.cache:
            anim = self.doc.animation(index)
            player = Player(self.doc, index)
            times = probe_times(anim, anim.start, anim.end, intervals=self.intervals)
            worlds = [player.worlds(t) for t in times]
            morph = sorted(n for n, tr in player.tracks.items() if "weights" in tr)
            weights = {n: [player.weights(n, t) for t in times] for n in morph}
            self.cache[index] = (anim, times, worlds, weights)
        return self.cache[index]

    def errors(self, out_doc, index):
        """Per node the largest virtual-point distance between source and output playback, and per
        morphed node the largest weight difference, over the probe times."""
        anim, times, worlds, weights = self.truth(index)
        player = Player(out_doc, index)
        node_err = [0.0] * len(self.points)
        weight_err = {n: 0.0 for n in weights}
        where = [0.0] * len(self.points)
        # Nodes that move in neither playback are compared once.
        moving = sorted(set(Player(self.doc, index).moving) | set(player.moving))
        for k, t in enumerate(times):
            played = player.worlds(t)
            for n in (moving if k else range(len(self.points))):
                a, b = worlds[k][n], played[n]
                d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11 = [x - y for x, y in zip(a, b)]
                e = 0.0
                for p0, p1, p2 in self.points[n]:
                    dx = d0 * p0 + d1 * p1 + d2 * p2 + d3
                    dy = d4 * p0 + d5 * p1 + d6 * p2 + d7
                    dz = d8 * p0 + d9 * p1 + d10 * p2 + d11
                    e = max(e, dx * dx + dy * dy + dz * dz)
                e = math.sqrt(e)
                if e > node_err[n]:
                    node_err[n], where[n] = e, t
            for n in weights:
                w = player.weights(n, t)
                weight_err[n] = max([weight_err[n]] + [abs(x - y) for x, y in zip(weights[n][k], w)])
        return node_err, weight_err, where


# ------------------------------------------------------------------------------------------------
# Running gltf-bake and the validator.

def validator_available():
    return bool(shutil.which("node")) and os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules", "gltf-validator"))


class Env(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="gb_reduce_")
        self.outputs = []  # (source, output) pairs to validate

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def asset(self, name):
        gbtest.manifest()  # skips when the generated data is missing
        path = os.path.join(gbtest.TESTDATA, name)
        self.assertTrue(os.path.exists(path), path)
        return path

    def bake(self, src, name, *flags):
        """Bakes src to a GLB with a report; returns (output path, report)."""
        out, rep = os.path.join(self.tmp, name + ".glb"), os.path.join(self.tmp, name + ".json")
        rc, _, err = gbtest.run("bake", src, "-o", out, "--fps", FPS, "--report", rep, "-q", *flags)
        self.assertEqual(rc, 0, "gltf-bake bake %s %s: exit %d\n%s" % (src, " ".join(map(str, flags)), rc, err))
        with open(rep) as f:
            report = json.load(f)
        self.outputs.append((src, out))
        return out, report

    def validate_outputs(self):
        """The Khronos validator over every output, grouped by source (its baseline): no error, no
        warning the source does not have."""
        if not validator_available():
            return
        by_source = {}
        for src, out in self.outputs:
            by_source.setdefault(src, []).append(out)
        for src, outs in by_source.items():
            p = subprocess.run(["node", VALIDATOR, "--baseline", src, *outs], capture_output=True, timeout=600)
            self.assertEqual(p.returncode, 0, "validator on outputs of %s:\n%s" % (src, p.stdout.decode()[-3000:] + p.stderr.decode()[-3000:]))
        self.outputs = []


def bound_of(measure, text):
    return float(text[:-1]) / 100 * measure.size if text.endswith("%") else float(text)


def within(value, bound):
    return value <= bound * (1 + REL) + ABS


def agree(a, b, floor):
    return abs(a - b) <= AGREE * max(a, b) + floor


class Checks:
    """Assertions shared by the tests: one output against its source and its report."""

    def check_output(self, m, out, report, bound_text, weights_bound=1e-4, label="", exact_candidates=True):
        """Returns the measured (max world error, worst node) per animation index."""
        D = bound_of(m, bound_text)
        od = ge.Document(out)
        src_anims = m.doc.json.get("animations", [])
        self.assertEqual(len(od.json.get("animations", [])), len(src_anims), label)
        measured = {}
        for ra in report["animations"]:
            if not ra.get("baked"):
                continue
            i = ra["index"]
            where = "%s animations[%d] %s" % (label, i, ra.get("name", ""))
            self.assertAlmostEqual(ra["max_error_bound"], D, delta=1e-5 * D + 1e-12, msg=where + ": the bound in scene units")
            node_err, weight_err, at = m.errors(od, i)
            worst = max(range(len(node_err)), key=lambda n: node_err[n]) if node_err else -1
            mine = node_err[worst] if node_err else 0.0
            measured[i] = (mine, worst)
            figures = "%s: measured %.6g at node %d (t = %.6g), report %.6g at node %s, bound %.6g, held %s" % (
                where, mine, worst, at[worst] if worst >= 0 else 0, ra["max_world_error"], ra["max_world_error_node"], D,
                ra["bound_held"])
            if ra["bound_held"]:
                self.assertTrue(within(mine, D), "bound not held: " + figures)
                for n, e in weight_err.items():
                    self.assertTrue(within(e, weights_bound), "%s: weights of node %d off by %.6g > %.6g" % (where, n, e, weights_bound))
            self.assertTrue(agree(mine, ra["max_world_error"], 1e-6 * m.size + 0.01 * D), "report disagrees: " + figures)
            if worst >= 0 and mine > 0.05 * D and ra["max_world_error_node"] != worst:
                self.assertTrue(agree(node_err[ra["max_world_error_node"]], mine, 1e-6 * m.size),
                                "the report's worst node is not the worst: " + figures)
            self.check_keys(m, od, i, ra, node_err, weight_err, where, exact_candidates)
        return measured

    def check_keys(self, m, od, i, ra, node_err, weight_err, where, exact_candidates):
        src = m.doc.animation(i)
        out = od.animation(i)
        by_src, by_out = src.by_target(), out.by_target()
        self.assertAlmostEqual(ra["start"], src.start, delta=1e-6 * max(1, src.end), msg=where)
        self.assertAlmostEqual(ra["end"], src.end, delta=1e-6 * max(1, src.end), msg=where)
        frames = [f32(t) for t in frame_times(src.start, src.end)]
        frame_set = set(frames)
        self.assertEqual(len(frames), ra["frames"], where + ": frame count")
        for rc in ra["channels"]:
            if rc.get("kept") or rc["path"] == "pointer":
                continue
            key = (rc["node"], rc["path"])
            sc = by_src[key]
            cw = "%s channels[%d] (node %d %s)" % (where, rc["channel"], rc["node"], rc["path"])
            if rc["output_keys"] == 0:
                self.assertNotIn(key, by_out, cw + ": reported dropped but written")
                continue
            oc = by_out[key]
            self.assertEqual(len(oc.times), rc["output_keys"], cw + ": output_keys")
            own = {f32(t) for t in sc.times}
            allowed = own | ({f32(ra["start"]), f32(ra["end"])} if sc.interpolation == "STEP" else frame_set)
            stray = [t for t in oc.times if t not in allowed]
            self.assertFalse(stray, cw + ": keys off the candidates (frames and the source's key times): %s" % stray[:5])
            if sc.interpolation != "STEP":
                self.assertEqual(oc.times[0], frames[0], cw + ": first frame kept")
                self.assertEqual(oc.times[-1], frames[-1], cw + ": last frame kept")
                if exact_candidates:
                    inside = {t for t in own if frames[0] < t < frames[-1]}
                    self.assertEqual(rc["candidates"], len(frame_set | inside), cw + ": candidates = frames + source key times")
            self.assertLessEqual(rc["output_keys"], rc["candidates"], cw)
            if rc["path"] == "weights":
                self.assertTrue(agree(weight_err[rc["node"]], rc["world_error"], 1e-7), "%s: weights error measured %.6g, report %.6g" % (
                    cw, weight_err[rc["node"]], rc["world_error"]))
            else:
                e = node_err[rc["node"]]
                self.assertTrue(agree(e, rc["world_error"], 1e-6 * m.size + 0.01 * ra["max_error_bound"]),
                                "%s: node error measured %.6g, report %.6g" % (cw, e, rc["world_error"]))


# ------------------------------------------------------------------------------------------------

class Bound(Env, Checks):
    """The bound on the generated cases, for each bound kind, output and quantization."""

    CASES = [("reduce/chain.gltf", []), ("reduce/features.gltf", []), ("reduce/loop.gltf", ["--loop", "on"])]
    BOUNDS = ["0.01%", "0.1%", "0.004"]
    OUTPUTS = [["--output", "linear"], ["--output", "cubicspline"]]
    QUANTIZE = [[], ["--quantize", "16"], ["--quantize", "float"]]  # []: the encodings --max-error picks
    # Known failures, each with its own test below (KnownBugs).
    KNOWN = {("reduce/loop.gltf", "0.01%", "cubicspline"), ("reduce/features.gltf", "0.004", "cubicspline")}

    def test_bound_holds_for_every_bound_output_and_quantization(self):
        held = 0
        for name, extra in self.CASES:
            m = Measure(self.asset(name))
            for bound in self.BOUNDS:
                for output in self.OUTPUTS:
                    for q in self.QUANTIZE:
                        if (name, bound, output[1]) in self.KNOWN:
                            continue
                        flags = ["--max-error", bound, *output, *q, *extra]
                        label = "%s %s" % (name, " ".join(flags))
                        with self.subTest(case=label):
                            out, rep = self.bake(m.path, "b%d" % len(self.outputs), *flags)
                            self.check_output(m, out, rep, bound, label=label)
                            held += sum(a["bound_held"] for a in rep["animations"])
                            if name == "reduce/loop.gltf":
                                self.check_loop_closes(out, rep, label)
        # Most cases hold the bound (quantized rotations may not at 0.01 %: the report says so).
        self.assertGreater(held, 30)
        self.validate_outputs()

    def check_loop_closes(self, out, rep, label):
        """The last key is the first bit for bit (as stored: float bits or integer codes), or its
        exact negation for a rotation the report marks loop_sign -1."""
        od = ge.Document(out)
        ja = od.json["animations"][0]
        for rc, ch in zip(rep["animations"][0]["channels"], ja["channels"]):
            smp = ja["samplers"][ch["sampler"]]
            acc = od.json["accessors"][smp["output"]]
            rows = od.accessor_raw(smp["output"])
            per = 3 if smp.get("interpolation") == "CUBICSPLINE" else 1
            first, last = rows[1 if per == 3 else 0], rows[-2 if per == 3 else -1]
            pack = f32s if acc["componentType"] == 5126 else list
            if rc.get("loop_sign", 1) == -1:
                self.assertEqual(rc["path"], "rotation", label)
                self.assertEqual(pack(last), pack([-x for x in first]), "%s %s: last key = -first" % (label, rc["path"]))
            else:
                self.assertEqual(pack(last), pack(first), "%s %s: last key = first bit for bit" % (label, rc["path"]))
            self.assertTrue(rc["loop_closed"], label)

    def test_deep_chain_tip_stays_within_the_bound(self):
        """A root rotation error of e radians moves the tip 11 e: the root must be held to D / 11,
        not to D / L."""
        m = Measure(self.asset("reduce/chain.gltf"))
        for output in ("linear", "cubicspline"):
            out, rep = self.bake(m.path, "chain_" + output, "--max-error", "0.01%", "--output", output)
            ra = rep["animations"][0]
            self.assertTrue(ra["bound_held"], output)
            node_err, _, _ = m.errors(ge.Document(out), 0)
            D = bound_of(m, "0.01%")
            self.assertTrue(within(node_err[11], D), "%s: tip off by %.6g > %.6g" % (output, node_err[11], D))
            # The root's own rotation error, measured as an angle, times the tip's distance.
            _, times, _, _ = m.truth(0)
            src_root, out_root = m.doc.animation(0).channels[0], ge.Document(out).animation(0).channels[0]
            angle = max(math.radians(ge.rotation_degrees(src_root.sample(t), out_root.sample(t))) for t in times)
            self.assertLessEqual(angle * 11, D * (1 + 1e-3) + 1e-7, "%s: root angle error %.3g rad moves the tip %.3g" % (output, angle, angle * 11))
        self.validate_outputs()

    def chain_keys(self):
        m = Measure(self.asset("reduce/chain.gltf"))
        out = {}
        for bound in ("0.01%", "0.1%"):
            for output in ("linear", "cubicspline"):
                _, rep = self.bake(m.path, "few_%s_%s" % (bound[:-1], output), "--max-error", bound, "--output", output)
                out[bound, output] = rep["animations"][0]
        return out

    def test_fewer_keys_than_the_grid_on_smooth_tracks(self):
        anims = self.chain_keys()
        keys = {}
        for (bound, output), ra in anims.items():
            chans = ra["channels"]
            total = keys[bound, output] = sum(c["output_keys"] for c in chans)
            self.assertLess(total, ra["frames"] * len(chans) // 2, "%s %s: %d keys for %d frames x %d channels" % (
                bound, output, total, ra["frames"], len(chans)))
        for output in ("linear", "cubicspline"):
            self.assertLessEqual(keys["0.1%", output], keys["0.01%", output], output)
        # Hermite keys with tangents fit the smooth root sway with a handful of keys.
        for bound in ("0.01%", "0.1%"):
            root = anims[bound, "cubicspline"]["channels"][0]
            self.assertLess(root["output_keys"], anims[bound, "cubicspline"]["frames"] // 4, (bound, root))
        self.assertLess(keys["0.01%", "cubicspline"], keys["0.01%", "linear"], keys)


class Cases(Env, Checks):
    """One behaviour each, on reduce/features.gltf (one animation per case)."""

    def features(self):
        return Measure(self.asset("reduce/features.gltf"))

    def anim(self, rep, name):
        return [a for a in rep["animations"] if a["name"] == name][0]

    def test_step_keeps_exactly_the_changes_plus_first_and_last(self):
        m = self.features()
        src = m.doc.animation(1)
        for output in ("linear", "cubicspline"):
            for bound in ("0.01%", "0"):
                # Float values: the keys are compared with the source's bit for bit.
                out, rep = self.bake(m.path, "step_%s_%s" % (output, bound[0]), "--max-error", bound, "--output", output,
                                     "--quantize", "float")
                oa = ge.Document(out).animation(1)
                for sc, oc in zip(src.channels, oa.channels):
                    self.assertEqual(oc.interpolation, "STEP")
                    want = [0] + [k for k in range(1, len(sc.times)) if f32s(sc.values[k]) != f32s(sc.values[k - 1])]
                    if want[-1] != len(sc.times) - 1:
                        want.append(len(sc.times) - 1)
                    self.assertEqual(oc.times, [sc.times[k] for k in want], "%s %s %s" % (output, bound, sc.path))
                    self.assertEqual([f32s(v) for v in oc.values], [f32s(sc.values[k]) for k in want], sc.path)
                if bound != "0":
                    self.check_output(m, out, rep, bound, label="step " + output)
        self.assertEqual(len(src.channels[0].times), 8)  # the asset: 8 keys, 3 changes
        self.validate_outputs()

    def test_a_24_fps_source_at_30_fps_holds_its_corners(self):
        m = self.features()
        D = bound_of(m, "0.01%")
        index = 4
        self.assertEqual(m.doc.json["animations"][index]["name"], "corners24")
        plain, _ = self.bake(m.path, "plain", "--animation", "corners24")
        plain_err, _, _ = m.errors(ge.Document(plain), index)
        self.assertGreater(max(plain_err), 100 * D, "the plain 30 fps grid should cut the 24 fps corners")
        for output in ("linear", "cubicspline"):
            out, rep = self.bake(m.path, "corners_" + output, "--max-error", "0.01%", "--output", output, "--animation", "corners24")
            ra = self.anim(rep, "corners24")
            self.assertTrue(ra["bound_held"], output)
            self.check_output(m, out, rep, "0.01%", label="corners24 " + output)
            oc = ge.Document(out).animation(index).channels[0]
            off_grid = [t for t in m.doc.animation(index).channels[0].times if abs(t * FPS - round(t * FPS)) > 1e-3]
            self.assertTrue(off_grid and set(map(f32, off_grid)) <= set(oc.times), "%s: the corners between frames are keys" % output)
        self.validate_outputs()

    def test_spin_with_sign_flips(self):
        m = self.features()
        for output in ("linear", "cubicspline"):
            for q in ([], ["--quantize", "16"]):
                out, rep = self.bake(m.path, "spin_%s_%d" % (output, len(q)), "--max-error", "0.01%", "--output", output,
                                     "--animation", "spin", *q)
                ra = self.anim(rep, "spin")
                measured = self.check_output(m, out, rep, "0.01%", label="spin %s %s" % (output, q))
                self.assertTrue(ra["bound_held"] or q, output)
                # The arm at 1.5 from the spinning node moves 1.5 * 2.6 rad per 0.1 s: any chord
                # the wrong way round would be off by metres.
                self.assertLess(measured[2][0], bound_of(m, "0.1%"))
        self.validate_outputs()

    def test_morph_weights_bound(self):
        m = self.features()
        keys = {}
        for w in ("1e-4", "0.01"):
            flags = ["--max-error", "0.01%", "--animation", "morph"] + ([] if w == "1e-4" else ["--max-error-weights", w])
            out, rep = self.bake(m.path, "morph_" + w, *flags)
            ra = self.anim(rep, "morph")
            self.assertTrue(ra["bound_held"])
            self.check_output(m, out, rep, "0.01%", weights_bound=float(w), label="morph W=" + w)
            keys[w] = ra["channels"][0]["output_keys"]
            _, werr, _ = m.errors(ge.Document(out), 3)
            self.assertTrue(within(werr[6], float(w)), "W %s: measured %.6g" % (w, werr[6]))
        # At 1e-4 the smooth weight needs every source key (31; the truth is linear between them),
        # at 0.01 only about every third, where the other weight has its 11 corners anyway.
        self.assertGreaterEqual(keys["1e-4"], 31, keys)
        self.assertGreaterEqual(keys["0.01"], 11, keys)
        self.assertLess(keys["0.01"], 20, keys)
        self.validate_outputs()

    def test_drop_constant(self):
        m = self.features()
        src = m.doc.animation(0)
        rest_targets = {(0, "translation"), (0, "rotation"), (0, "scale")}
        self.assertEqual(set(src.by_target()), rest_targets | {(1, "translation")})
        for drop in (False, True):
            flags = ["--max-error", "0.01%", "--animation", "constant", "--quantize", "float"] + (["--drop-constant"] if drop else [])
            out, rep = self.bake(m.path, "const_%d" % drop, *flags)
            targets = ge.Document(out).animation(0).by_target()
            if drop:
                self.assertEqual(set(targets), {(1, "translation")}, "only the channel at another value stays")
            else:
                self.assertEqual(set(targets), rest_targets | {(1, "translation")})
            for key, oc in targets.items():
                self.assertEqual(len(oc.times), 2, key)
                self.assertEqual(f32s(oc.values[0]), f32s(src.by_target()[key].values[0]), key)
            self.check_output(m, out, rep, "0.01%", label="constant drop=%s" % drop)
        rc, _, err = gbtest.run("bake", m.path, "-o", os.path.join(self.tmp, "x.glb"), "--drop-constant")
        self.assertEqual(rc, 2, err)
        self.validate_outputs()


def raw_sample(c, t):
    """Appendix C playback of a LINEAR or STEP channel without normalizing anything: lerp, and for
    rotations the slerp formula on the stored keys (shortest path by the sign of the dot)."""
    ts, v = c.times, c.values
    if t <= ts[0] or len(ts) == 1:
        return list(v[0])
    if t >= ts[-1]:
        return list(v[-1])
    k = c.key_index(t)
    s = (t - ts[k]) / (ts[k + 1] - ts[k])
    a, b = v[k], v[k + 1]
    if c.interpolation == "STEP":
        return list(a)
    if c.interpolation == "CUBICSPLINE":
        return c.sample(t)
    if not c.rotation:
        return [(1 - s) * x + s * y for x, y in zip(a, b)]
    d = ge.dot(a, b)
    sign, cosw = (-1.0 if d < 0 else 1.0), min(1.0, abs(d))
    wa, wb = 1 - s, s
    if cosw < 1 - 1e-12:
        w = math.acos(cosw)
        wa, wb = math.sin((1 - s) * w) / math.sin(w), math.sin(s * w) / math.sin(w)
    return [wa * x + sign * wb * y for x, y in zip(a, b)]


def played_bits(values):
    return f32s([x + 0.0 for x in values])  # -0 and +0 are one value


class Lossless(Env):
    """--max-error 0 against the unreduced bake (same flags, no --max-error), at every frame."""

    CASES = [("reduce/chain.gltf", []), ("reduce/features.gltf", []), ("reduce/loop.gltf", ["--loop", "on"]),
             ("hierarchy.glb", []), ("playback/flips.gltf", [])]

    def pairs(self, quantize):
        for name, extra in self.CASES:
            src = self.asset(name)
            for output in ("linear", "cubicspline"):
                flags = ["--output", output, *quantize, *extra]
                base, _ = self.bake(src, "plain%d" % len(self.outputs), *flags)
                red, rep = self.bake(src, "zero%d" % len(self.outputs), "--max-error", "0", *flags)
                yield "%s %s" % (name, " ".join(flags)), ge.Document(base), ge.Document(red), rep

    def frames(self, bd, rd, tag):
        """(animation, target, frame time, unreduced channel, reduced channel) at every frame."""
        for i in range(len(bd.json["animations"])):
            ba, oa = bd.animation(i).by_target(), rd.animation(i).by_target()
            self.assertEqual(set(ba), set(oa), tag)
            for key, bc in ba.items():
                self.assertLessEqual(len(oa[key].times), len(bc.times), (tag, key))
                for t in bc.times:
                    yield i, key, t, bc, oa[key]

    def test_playback_within_float_rounding_and_constant_channels_two_keys(self):
        removed = 0
        for tag, bd, rd, rep in self.pairs([]):
            for i, key, t, bc, oc in self.frames(bd, rd, tag):
                want, got = bc.sample(t), oc.sample(t)
                for x, y in zip(want, got):
                    self.assertLessEqual(abs(x - y), 3e-7 * max(1.0, abs(x)), "%s animations[%d] %s at t = %r: %s vs unreduced %s" % (
                        tag, i, key, t, got, want))
            for i in range(len(bd.json["animations"])):
                for key, bc in bd.animation(i).by_target().items():
                    oc = rd.animation(i).by_target()[key]
                    removed += len(bc.times) - len(oc.times)
                    if all(f32s(v) == f32s(bc.values[0]) for v in bc.values):
                        self.assertEqual(len(oc.times), 2, "%s %s: a channel whose frames are all equal is two keys" % (tag, key))
        self.assertGreater(removed, 100)  # constant and exactly linear runs go
        self.validate_outputs()

    def assert_bit_for_bit(self, quantize):
        worst = (0.0, None)
        for tag, bd, rd, _ in self.pairs(quantize):
            for i, key, t, bc, oc in self.frames(bd, rd, tag):
                want, got = raw_sample(bc, t), raw_sample(oc, t)
                if played_bits(want) != played_bits(got):
                    d = max(abs(x - y) for x, y in zip(want, got))
                    if d >= worst[0]:
                        worst = (d, "%s animations[%d] %s at t = %r: %s, unreduced %s" % (tag, i, key, t, got, want))
        self.assertIsNone(worst[1], "largest difference %.3g: %s" % worst)

    def test_playback_bit_for_bit(self):
        self.assert_bit_for_bit([])

    def test_playback_bit_for_bit_quantized(self):
        self.assert_bit_for_bit(["--quantize", "16"])


class Usage(Env):
    def test_usage_errors_exit_2(self):
        src = self.asset("hierarchy.glb")
        out = os.path.join(self.tmp, "u.glb")
        for flags in (["--keep-keys", "--max-error", "0.01%"], ["--drop-constant"], ["--max-error", "-1"],
                      ["--max-error", "x%"], ["--max-error", "abc"], ["--max-error", "-0.5%"], ["--max-error-weights", "0.1"],
                      ["--max-error", "0.01%", "--quantize", "12"], ["--quantize", "floats"]):
            with self.subTest(flags=flags):
                rc, _, err = gbtest.run("bake", src, "-o", out, *flags)
                self.assertEqual(rc, 2, "%s: exit %d\n%s" % (flags, rc, err))
                self.assertEqual(len(err.strip().splitlines()), 1, err)
                self.assertFalse(os.path.exists(out))


class EveryGeneratedAsset(Env, Checks):
    """--max-error 0.01 % on every valid generated asset with node animations."""

    def test_bound_holds_on_every_generated_asset(self):
        entries, seen = [], set()
        for e in gbtest.manifest():
            key = json.dumps(e.get("animations"), sort_keys=True)
            # One of each animation set (accessors.gltf comes in four containers).
            if e.get("valid") and e.get("loads") and e.get("animations") and not e["file"].startswith("reduce/") and key not in seen:
                seen.add(key)
                entries.append(e)
        self.assertGreater(len(entries), 5)
        for e in entries:
            m = Measure(self.asset(e["file"]))
            for output in ("linear", "cubicspline"):
                with self.subTest(asset=e["file"], output=output):
                    out, rep = self.bake(m.path, "g%d" % len(self.outputs), "--max-error", "0.01%", "--output", output)
                    self.check_output(m, out, rep, "0.01%", label="%s %s" % (e["file"], output))
        self.validate_outputs()


class SharedAssets(Env, Checks):
    """--max-error 0.01 % on each shared asset (skipped when absent): bakes, validates, holds."""

    def test_shared_assets_hold_the_bound(self):
        found = gbtest.shared_assets()
        if not found:
            self.skipTest("shared assets absent (GB_SHARED_ASSETS)")
        for src in found:
            name = os.path.relpath(src, gbtest.SHARED)
            with self.subTest(asset=name):
                m = Measure(src, intervals=40)
                out, rep = self.bake(src, "s%d" % len(self.outputs), "--max-error", "0.01%")
                self.check_output(m, out, rep, "0.01%", label=name, exact_candidates=False)
        self.validate_outputs()


def animation_value_bytes(doc):
    """Bytes of the animation samplers' distinct input and output accessors (uncompressed)."""
    size = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5126: 4}
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}
    used = {i for a in doc.get("animations", []) for smp in a["samplers"] for i in (smp["input"], smp["output"])}
    return sum(doc["accessors"][i]["count"] * width[doc["accessors"][i]["type"]] * size[doc["accessors"][i]["componentType"]]
               for i in used)


class Encodings(Env, Checks):
    """--max-error without --quantize: rotations and weights as 8- or 16-bit normalized integers where
    the bound holds (measured by gltf_eval on the file), core glTF (no KHR_mesh_quantization), and
    never a larger file than --quantize float."""

    TYPES = {"8-bit normalized": (5120, 5121), "16-bit normalized": (5122, 5123), "float": (5126,)}

    def check_encodings(self, src, label, intervals=None, exact_candidates=True):
        m = Measure(src, intervals=intervals)
        out, rep = self.bake(src, "e%d" % len(self.outputs), "--max-error", "0.01%")
        plain, _ = self.bake(src, "f%d" % len(self.outputs), "--max-error", "0.01%", "--quantize", "float")
        self.check_output(m, out, rep, "0.01%", label=label, exact_candidates=exact_candidates)
        doc = ge.Document(out).json
        if "KHR_mesh_quantization" not in m.doc.json.get("extensionsRequired", []):  # (the source's meshes may need it)
            self.assertNotIn("KHR_mesh_quantization", doc.get("extensionsRequired", []), label)
        chosen = {}
        for ra in rep["animations"]:
            if not ra.get("baked"):
                continue
            anim = doc["animations"][ra["index"]]
            by_target = {(c["target"].get("node"), c["target"]["path"]): anim["samplers"][c["sampler"]] for c in anim["channels"]}
            for rc in ra["channels"]:
                note = rc.get("note", "")
                if rc["path"] not in ("rotation", "weights") or rc["output_keys"] == 0 or "narrowest encoding" not in note:
                    continue
                what = note.split("values ", 1)[1].split(":", 1)[0]
                acc = doc["accessors"][by_target[(rc["node"], rc["path"])]["output"]]
                self.assertIn(acc["componentType"], self.TYPES[what], "%s node %d %s: %s" % (label, rc["node"], rc["path"], note))
                self.assertEqual(acc.get("normalized", False), what != "float", label)
                chosen[what] = chosen.get(what, 0) + 1
        self.assertLessEqual(animation_value_bytes(doc), animation_value_bytes(ge.Document(plain).json), label)
        return chosen, animation_value_bytes(doc), animation_value_bytes(ge.Document(plain).json)

    def test_generated_rotations_and_weights_get_integers(self):
        chosen, mine, plain = self.check_encodings(self.asset("reduce/features.gltf"), "features")
        self.assertTrue(chosen.get("16-bit normalized") or chosen.get("8-bit normalized"), chosen)
        self.assertLess(mine, plain)
        self.validate_outputs()

    def notes(self, rep):
        return [(rc["path"], rc.get("note", "")) for ra in rep["animations"] if ra.get("baked") for rc in ra["channels"]
                if rc["path"] in ("rotation", "weights") and rc["output_keys"]]

    def test_the_bound_decides_the_width(self):
        """8-bit rounding moves a unit quaternion by at most 2 asin(|dq| / 2), |dq| <= 2 * 0.5 / 127:
        0.016 rad, so under 1.6 % of the scene at any lever; a weight by 0.5 / 255. A bound of 10 %
        (weights 0.01) leaves room for 8 bits everywhere. At 1e-9 units nothing rounds: 16-bit
        rounding alone moves a generic rotation by ~1e-5 rad."""
        src = self.asset("reduce/features.gltf")
        _, rep = self.bake(src, "wide", "--max-error", "10%", "--max-error-weights", "0.01")
        notes = self.notes(rep)
        self.assertTrue(any(p == "weights" for p, _ in notes) and any(p == "rotation" for p, _ in notes), notes)
        for path, note in notes:
            if "narrowest" in note:
                self.assertIn("values 8-bit normalized", note, (path, notes))
        _, rep = self.bake(src, "tight", "--max-error", "1e-9")
        notes = [n for p, n in self.notes(rep) if p == "rotation" and "narrowest" in n]
        self.assertTrue(notes)
        self.assertFalse([n for n in notes if "8-bit" in n], notes)
        self.assertTrue([n for n in notes if "values float" in n], notes)
        self.validate_outputs()

    def test_shared_assets_hold_the_bound_with_chosen_encodings(self):
        found = gbtest.shared_assets()
        if not found:
            self.skipTest("shared assets absent (GB_SHARED_ASSETS)")
        for src in found:
            name = os.path.relpath(src, gbtest.SHARED)
            if "BrainStem" in name or "Fox" in name or "MorphStress" in name:
                with self.subTest(asset=name):
                    self.check_encodings(src, name, intervals=40, exact_candidates=False)
        self.validate_outputs()


class KnownBugs(Env, Checks):
    """Cases that fail today, one each, with the figures in the message."""

    def test_cubic_loop_holds_the_bound(self):
        m = Measure(self.asset("reduce/loop.gltf"))
        out, rep = self.bake(m.path, "loop_cubic", "--max-error", "0.01%", "--output", "cubicspline", "--loop", "on")
        self.check_output(m, out, rep, "0.01%", label="loop cubicspline")

    def test_report_finds_the_largest_spin_error(self):
        m = Measure(self.asset("reduce/features.gltf"))
        out, rep = self.bake(m.path, "spin_cubic", "--max-error", "0.004", "--output", "cubicspline", "--animation", "spin")
        self.check_output(m, out, rep, "0.004", label="spin cubicspline")

    def test_linear_output_reduces_the_smooth_root_sway(self):
        for bound in ("0.01%", "0.1%"):
            # Float values: with rounding chosen, the smallest file spends the root's budget on its chain's rounding.
            _, rep = self.bake(self.asset("reduce/chain.gltf"), "root_" + bound[:-1], "--max-error", bound, "--quantize", "float")
            ra = rep["animations"][0]
            root = ra["channels"][0]
            self.assertLess(root["output_keys"], ra["frames"] // 2, "%s: root %d keys of %d candidates, error %.3g of %.3g" % (
                bound, root["output_keys"], root["candidates"], ra["max_world_error"], ra["max_error_bound"]))


if __name__ == "__main__":
    unittest.main()
