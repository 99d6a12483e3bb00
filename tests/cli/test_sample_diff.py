"""gltf-bake sample and diff against poses computed here from the generator's manifest keys
(interpolated and composed by this test's own code), and diff's exit codes."""
import csv
import io
import json
import math
import os
import shutil
import struct
import tempfile
import unittest

from gbtest import run, manifest, TESTDATA, read_gltf_json


def find(entries, name):
    for e in entries:
        if e["file"] == name:
            return e
    raise unittest.SkipTest(f"{name} not in the manifest")


# --- independent reference math (plain Python) ---------------------------------------------

def lerp_key(times, values, width, t):
    """glTF LINEAR for vectors: clamp outside, lerp inside."""
    if t <= times[0]:
        return values[:width]
    if t >= times[-1]:
        return values[-width:]
    for k in range(len(times) - 1):
        if times[k] <= t <= times[k + 1]:
            s = (t - times[k]) / (times[k + 1] - times[k])
            a, b = values[k * width:(k + 1) * width], values[(k + 1) * width:(k + 2) * width]
            return [x + s * (y - x) for x, y in zip(a, b)]


def slerp_key(times, values, t):
    """glTF LINEAR for rotations: shortest-path slerp (glTF 2.0 Appendix C)."""
    if t <= times[0]:
        return values[:4]
    if t >= times[-1]:
        return values[-4:]
    for k in range(len(times) - 1):
        if times[k] <= t <= times[k + 1]:
            s = (t - times[k]) / (times[k + 1] - times[k])
            a, b = values[k * 4:k * 4 + 4], values[k * 4 + 4:k * 4 + 8]
            d = sum(x * y for x, y in zip(a, b))
            if d < 0:
                b, d = [-x for x in b], -d
            if d > 0.9999999:
                q = [x + s * (y - x) for x, y in zip(a, b)]
            else:
                th = math.acos(d)
                wa, wb = math.sin((1 - s) * th) / math.sin(th), math.sin(s * th) / math.sin(th)
                q = [wa * x + wb * y for x, y in zip(a, b)]
            n = math.sqrt(sum(x * x for x in q))
            return [x / n for x in q]


def quat_matrix(q):
    """3x3 rotation (rows) of unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def axis_matrix(axis, a):
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == 1:
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    n = len(a)
    return [[sum(a[i][k] * b[k][j] for k in range(n)) for j in range(n)] for i in range(n)]


def trs_matrix(t, q, s):
    """4x4 rows of M = T * R * S."""
    r = quat_matrix(q)
    m = [[r[i][j] * s[j] for j in range(3)] + [t[i]] for i in range(3)]
    return m + [[0, 0, 0, 1]]


def column_major(m):
    return [m[r][c] for c in range(4) for r in range(4)]


def local_pose(entry, node, t):
    """The node's (t, q, s) at time t from the manifest's keys, glTF LINEAR."""
    pose = {"translation": [0, 0, 0], "rotation": [0, 0, 0, 1], "scale": [1, 1, 1]}
    for ch in entry["animations"][0]["channels"]:
        if ch["node"] != node:
            continue
        self_check = ch["interpolation"]
        assert self_check == "LINEAR", self_check
        if ch["path"] == "rotation":
            pose["rotation"] = slerp_key(ch["times"], ch["values"], t)
        else:
            pose[ch["path"]] = lerp_key(ch["times"], ch["values"], 3, t)
    return pose


def parse_csv(text):
    return list(csv.DictReader(io.StringIO(text)))


class Sample(unittest.TestCase):
    def setUp(self):
        self.entry = find(manifest(), "hierarchy.glb")
        self.path = os.path.join(TESTDATA, "hierarchy.glb")
        self.times = [0, 0.1, 0.5, 0.8, 1.3, 2.0, 2.5]

    def test_local_poses_match_hand_interpolation(self):
        code, out, err = run("sample", self.path, "--times", ",".join(map(str, self.times)), check=0)
        rows = parse_csv(out)
        self.assertEqual(len(rows), len(self.times) * 3)
        # Rows ordered by time, then node index.
        self.assertEqual([(float(r["time"]), int(r["node"])) for r in rows],
                         [(t, n) for t in self.times for n in range(3)])
        for r in rows:
            want = local_pose(self.entry, int(r["node"]), float(r["time"]))
            got_q = [float(r[k]) for k in ("qx", "qy", "qz", "qw")]
            if sum(a * b for a, b in zip(got_q, want["rotation"])) < 0:
                got_q = [-x for x in got_q]
            for a, b in zip([float(r[k]) for k in ("tx", "ty", "tz")], want["translation"]):
                self.assertAlmostEqual(a, b, places=6)
            for a, b in zip(got_q, want["rotation"]):
                self.assertAlmostEqual(a, b, places=6)
            for a, b in zip([float(r[k]) for k in ("sx", "sy", "sz")], want["scale"]):
                self.assertAlmostEqual(a, b, places=6)

    def test_world_space_composes_three_levels(self):
        parents = {h["node"]: h["parent"] for h in self.entry["hierarchy"]}
        code, out, err = run("sample", self.path, "--times", "0.3,1.7", "--space", "world",
                             "--rotation-format", "matrix", check=0)
        for r in parse_csv(out):
            t, n = float(r["time"]), int(r["node"])
            m = None
            chain = []
            while n is not None:
                chain.append(n)
                n = parents[n]
            for node in reversed(chain):  # root first: world = parent * local
                p = local_pose(self.entry, node, t)
                local = trs_matrix(p["translation"], p["rotation"], p["scale"])
                m = local if m is None else mul(m, local)
            for i, want in enumerate(column_major(m)):
                self.assertAlmostEqual(float(r[f"m{i}"]), want, places=5, msg=f"t={t} node={r['node']} m{i}")

    def test_euler_output_rebuilds_the_rotation(self):
        code, out, err = run("sample", self.path, "--times", "0.4,1.1", check=0)
        quats = {(r["time"], r["node"]): [float(r[k]) for k in ("qx", "qy", "qz", "qw")] for r in parse_csv(out)}
        for order in ["xyz", "XYZ", "zyx", "YXZ", "zxz", "XZX"]:
            axes = ["xyz".index(c.lower()) for c in order]
            code, out, err = run("sample", self.path, "--times", "0.4,1.1", "--rotation-format", f"euler:{order}", check=0)
            for r in parse_csv(out):
                a = [math.radians(float(r[k])) for k in ("e1_deg", "e2_deg", "e3_deg")]
                rs = [axis_matrix(axes[i], a[i]) for i in range(3)]
                # Extrinsic: R = R3 R2 R1 (world axes); intrinsic: R = R1 R2 R3 (local axes).
                m = mul(rs[2], mul(rs[1], rs[0])) if order.islower() else mul(rs[0], mul(rs[1], rs[2]))
                want = quat_matrix(quats[(r["time"], r["node"])])
                for i in range(3):
                    for j in range(3):
                        self.assertAlmostEqual(m[i][j], want[i][j], places=5, msg=f"{order} {r['time']} {r['node']}")

    def test_json_has_the_same_numbers(self):
        code, out, err = run("sample", self.path, "--times", "0.5", "--format", "json", check=0)
        doc = json.loads(out)
        nodes = doc["animations"][0]["samples"][0]["nodes"]
        self.assertEqual([n["name"] for n in nodes], ["root", "mid", "leaf"])
        code, csv_out, err = run("sample", self.path, "--times", "0.5", check=0)
        for n, r in zip(nodes, parse_csv(csv_out)):
            self.assertEqual(n["translation"], [float(r[k]) for k in ("tx", "ty", "tz")])

    def test_fps_grid_ends_on_the_last_key(self):
        code, out, err = run("sample", self.path, "--fps", "3", "--nodes", "leaf", check=0)
        times = [float(r["time"]) for r in parse_csv(out)]
        self.assertEqual(times[0], 0)
        self.assertEqual(times[-1], 2.0)
        self.assertEqual(len(times), 7)  # 0, 1/3, ..., 5/3, then the end 2.0

    def test_bad_flags_are_usage_errors(self):
        self.assertEqual(run("sample", self.path, "--rotation-format", "euler:xyy")[0], 2)
        self.assertEqual(run("sample", self.path, "--translation", "bezier-sphere")[0], 2)
        self.assertEqual(run("sample", self.path, "--times", "0,abc")[0], 2)
        code, _, err = run("sample", os.path.join(TESTDATA, "bad", "times_not_increasing.gltf"))
        self.assertEqual(code, 1)
        self.assertIn("strictly increase", err)


def move_one_key(src, dst, accessor_index, element, delta):
    """Copies a GLB, adding delta to one float of one accessor (this test's own GLB editing)."""
    with open(src, "rb") as f:
        data = bytearray(f.read())
    doc = read_gltf_json(src)
    json_len = struct.unpack_from("<I", data, 12)[0]
    bin_start = 20 + json_len + 8
    acc = doc["accessors"][accessor_index]
    view = doc["bufferViews"][acc["bufferView"]]
    at = bin_start + view.get("byteOffset", 0) + acc.get("byteOffset", 0) + 4 * element
    (v,) = struct.unpack_from("<f", data, at)
    struct.pack_into("<f", data, at, v + delta)
    with open(dst, "wb") as f:
        f.write(data)


class Diff(unittest.TestCase):
    def setUp(self):
        self.entry = find(manifest(), "hierarchy.glb")
        self.path = os.path.join(TESTDATA, "hierarchy.glb")
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_a_file_against_itself_is_zero(self):
        code, out, err = run("diff", self.path, self.path, "--json", "--space", "world")
        self.assertEqual(code, 0, err)
        report = json.loads(out)
        self.assertTrue(report["within"])
        chans = report["animations"][0]["channels"]
        self.assertEqual(len(chans), len(self.entry["animations"][0]["channels"]))
        self.assertTrue(all(c["max"] == 0 for c in chans))
        self.assertTrue(all(w["max"] == 0 for w in report["animations"][0]["world"]))

    def test_one_moved_key_is_named(self):
        ch = next(c for c in self.entry["animations"][0]["channels"] if c["node"] == 1 and c["path"] == "translation")
        moved = os.path.join(self.tmp, "moved.glb")
        move_one_key(self.path, moved, ch["output_accessor"], 3 * 4 + 1, 0.25)  # key 4, y += 0.25
        code, out, err = run("diff", self.path, moved, "--json")
        self.assertEqual(code, 1, err)
        report = json.loads(out)
        over = [c for c in report["animations"][0]["channels"] if not c["within"]]
        self.assertEqual([c["channel"] for c in over], ['node 1 "mid" translation'])
        self.assertAlmostEqual(over[0]["max"], 0.25, places=5)
        self.assertAlmostEqual(over[0]["at"], ch["times"][4], places=6)
        code, out, err = run("diff", self.path, moved)
        self.assertEqual(code, 1)
        self.assertIn('node 1 "mid" translation', out)
        self.assertIn("OVER", out)
        # World space: the moved parent drags its child along.
        code, out, err = run("diff", self.path, moved, "--json", "--space", "world")
        world = {w["name"]: w["max"] for w in json.loads(out)["animations"][0]["world"]}
        self.assertEqual(world["root"], 0)
        self.assertGreater(world["leaf"], 0.2)

    def test_own_bake_stays_within_its_report(self):
        baked = os.path.join(self.tmp, "baked.glb")
        report_path = os.path.join(self.tmp, "report.json")
        code, out, err = run("bake", self.path, "-o", baked, "--fps", "60", "--report", report_path, "-q")
        if code != 0:
            self.fail(f"bake failed: {err}")
        with open(report_path) as f:
            report = json.load(f)
        bound = {(c["node"], c["path"]): c["max_deviation"] for c in report["animations"][0]["channels"]}
        code, out, err = run("diff", self.path, baked, "--fps", "240", "--json",
                             "--tolerance-translation", "1", "--tolerance-rotation", "10", "--tolerance-scale", "1")
        self.assertEqual(code, 0, err)
        names = {h["name"]: h["node"] for h in self.entry["hierarchy"]}
        # Both measures see float32 rounding (about 1e-5 degrees, 1e-7 units) besides the bake error.
        noise = {"rotation": 1e-4, "translation": 1e-6, "scale": 1e-6}
        for c in json.loads(out)["animations"][0]["channels"]:
            name = c["channel"].split('"')[1]
            key = (names[name], c["path"])
            self.assertLessEqual(c["max"], bound[key] * 1.05 + noise[c["path"]], c)

    def test_report_bound_is_the_real_deviation(self):
        # A coarse bake of a smooth mode against a dense bake of the same mode (a stand-in for the
        # curve itself): diff's largest difference must be what the coarse bake's report claims.
        modes = ["--interp", "catmull-rom", "--rotation", "bezier-sphere"]
        coarse, dense = os.path.join(self.tmp, "coarse.glb"), os.path.join(self.tmp, "dense.glb")
        rc, rd = os.path.join(self.tmp, "coarse.json"), os.path.join(self.tmp, "dense.json")
        run("bake", self.path, "-o", coarse, "--fps", "8", "--report", rc, "-q", *modes, check=0)
        run("bake", self.path, "-o", dense, "--fps", "480", "--report", rd, "-q", *modes, check=0)
        with open(rc) as f:
            bound = {(c["node"], c["path"]): c["max_deviation"] for c in json.load(f)["animations"][0]["channels"]}
        with open(rd) as f:
            fine = {(c["node"], c["path"]): c["max_deviation"] for c in json.load(f)["animations"][0]["channels"]}
        code, out, err = run("diff", coarse, dense, "--fps", "480", "--json", "--tolerance-translation", "10",
                             "--tolerance-rotation", "180", "--tolerance-scale", "10")
        self.assertEqual(code, 0, err)
        names = {h["name"]: h["node"] for h in self.entry["hierarchy"]}
        checked = 0
        for c in json.loads(out)["animations"][0]["channels"]:
            key = (names[c["channel"].split('"')[1]], c["path"])
            slack = fine[key] + (1e-4 if c["path"] == "rotation" else 1e-6)
            # The report probes 9 points per frame interval, so it may read about 1 % low.
            self.assertLessEqual(c["max"], bound[key] * 1.02 + slack, c)
            if bound[key] > 1e-3:
                self.assertGreaterEqual(c["max"], bound[key] * 0.8 - slack, c)
                checked += 1
        self.assertGreater(checked, 3)

    def test_trouble_exits_2(self):
        code, out, err = run("diff", self.path, os.path.join(self.tmp, "missing.glb"))
        self.assertEqual(code, 2)
        self.assertEqual(len(err.strip().splitlines()), 1)
        self.assertIn("missing.glb", err)
        code, out, err = run("diff", self.path, os.path.join(TESTDATA, "bad", "value_nan.gltf"))
        self.assertEqual(code, 2)
        self.assertIn("not finite", err)
        self.assertEqual(run("diff", self.path)[0], 2)


if __name__ == "__main__":
    unittest.main()
