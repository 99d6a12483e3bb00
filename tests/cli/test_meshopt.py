"""EXT_meshopt_compression in and out (issue 11).

Out: `bake --compress meshopt` against the same bake uncompressed. The compressed views are
decoded here by a decoder written from the extension's spec (Appendix A, mode 0 attributes;
Appendix B, the quaternion and exponential filters), independently of gltf-bake and of
libmeshoptimizer, and must give the uncompressed bake's bytes exactly (float keys), or its keys
within the error the quaternion filter's K bits imply (--quantize 16). Then gltf-bake reads its own
output back: `sample` must equal the uncompressed bake's `sample` exactly, or within that bound for
rotations. The validator must add no warning, and the file must be smaller.

In: files made by gltfpack (skipped when it is not installed): `-c` is a lossless layer over the
same quantized data, so its `sample` equals that of gltfpack's uncompressed output exactly; `-cc`
adds filters, within their bounds. Malformed streams and huge claims: one line, exit 1, no large
allocation.
"""
import csv
import io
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
import test_reduce  # noqa: E402  (its independent player checks: Measure, Checks.check_output)

VALIDATOR = os.environ.get("GB_VALIDATOR", os.path.join(gbtest.SOURCE, "tools", "validator", "validate.mjs"))
GLTFPACK = shutil.which("gltfpack")
EXT = "EXT_meshopt_compression"

# Generated assets (gltf-bake-gen) with animation of every kind: hierarchy, skin, morph weights,
# STEP edges, closed loops, sign flips, the reduction cases.
GENERATED = ["hierarchy.glb", "skinned_arm.glb", "morph_grows.glb", "step_edges.gltf", "loop_closed.gltf",
             "red_box_moves_right.glb", "playback/flips.gltf", "reduce/chain.gltf", "reduce/features.gltf"]


# ------------------------------------------------------------------------------------------------
# The extension's decoder, from the spec text.

def unzigzag(v):
    return (~(v >> 1)) & 0xFF if v & 1 else v >> 1


def decode_attributes(data, count, stride):
    """Mode 0: header 0xa0, blocks of min((8192 / stride) & ~15, 256) elements, each a data block
    per byte of the element (2 header bits per group of 16, then the group's deltas), then the
    baseline element at the very end (padded in front to 32 bytes). Deltas are zigzag bytes."""
    if not data or data[0] != 0xA0:
        raise ValueError("header byte")
    tail = max(stride, 32)
    if len(data) < 1 + tail:
        raise ValueError("short")
    last = bytearray(data[len(data) - stride:])
    out = bytearray(count * stride)
    pos, end = 1, len(data) - tail
    block = min((8192 // stride) & ~15, 256)
    for start in range(0, count, block):
        n = min(block, count - start)
        groups = (n + 15) // 16
        for k in range(stride):
            header = data[pos:pos + (groups + 3) // 4]
            pos += (groups + 3) // 4
            deltas = []
            for g in range(groups):
                mode = (header[g // 4] >> (2 * (g % 4))) & 3
                if mode == 0:
                    deltas += [0] * 16
                elif mode == 3:
                    deltas += list(data[pos:pos + 16])
                    pos += 16
                else:
                    bits = 2 if mode == 1 else 4
                    packed = data[pos:pos + 2 * bits]
                    pos += 2 * bits
                    sentinel = (1 << bits) - 1
                    for b in packed:  # most significant bits first
                        for s in range(8 // bits):
                            v = (b >> (8 - bits * (s + 1))) & sentinel
                            if v == sentinel:
                                v = data[pos]
                                pos += 1
                            deltas.append(v)
            p = last[k]
            for i in range(n):
                p = (p + unzigzag(deltas[i])) & 0xFF
                out[(start + i) * stride + k] = p
            last[k] = p
        if pos > end:
            raise ValueError("truncated")
    if pos != end:
        raise ValueError("length")
    return bytes(out)


def quaternion_filter(raw):
    """Filter 2, as Appendix B writes it; returns the decoded shorts and each element's K."""
    out, ks = [], []
    for i in range(0, len(raw), 8):
        c = struct.unpack_from("<4h", raw, i)
        one = c[3] | 3
        ks.append(int(math.log2(one + 1)) + 1)
        r = 1.0 / math.sqrt(2.0)
        x, y, z = (c[0] / one * r, c[1] / one * r, c[2] / one * r)
        w = math.sqrt(max(0.0, 1.0 - x * x - y * y - z * z))
        m = c[3] & 3
        q = [0] * 4
        q[(m + 1) % 4], q[(m + 2) % 4], q[(m + 3) % 4], q[m] = (round(x * 32767), round(y * 32767), round(z * 32767),
                                                                  round(w * 32767))
        out += q
    return out, ks


def exponential_filter(raw):
    vals = []
    for (v,) in struct.iter_unpack("<i", raw):
        e, m = v >> 24, ((v << 8) & 0xFFFFFFFF)
        m = (m - (1 << 32) if m >> 31 else m) >> 8
        vals.append(math.ldexp(m, e))
    return vals


# ------------------------------------------------------------------------------------------------
# Files.

def read_glb(path):
    with open(path, "rb") as f:
        data = f.read()
    assert data[:4] == b"glTF", path
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    binary = b""
    if 20 + jlen < len(data):
        blen = struct.unpack_from("<I", data, 20 + jlen)[0]
        binary = data[28 + jlen:28 + jlen + blen]
    return doc, binary


def write_glb(path, doc, binary):
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary = binary + b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(text) + (8 + len(binary) if binary else 0)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total) + struct.pack("<II", len(text), 0x4E4F534A) + text)
        if binary:
            f.write(struct.pack("<II", len(binary), 0x004E4942) + binary)


def view_bytes(doc, binary, index):
    """(decoded bytes, the extension object or None) of bufferViews[index] of a GLB we wrote."""
    v = doc["bufferViews"][index]
    ext = v.get("extensions", {}).get(EXT)
    if not ext:
        o = v.get("byteOffset", 0)
        return binary[o:o + v["byteLength"]], None
    o = ext.get("byteOffset", 0)
    raw = decode_attributes(binary[o:o + ext["byteLength"]], ext["count"], ext["byteStride"])
    return raw, ext


SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def target_path(target):
    """The path a channel drives; a KHR_animation_pointer to a node's TRS or weights drives that
    path (so its rotations go through the quaternion filter like any other)."""
    pointer = target.get("extensions", {}).get("KHR_animation_pointer", {}).get("pointer", "")
    parts = pointer.split("/")
    if len(parts) == 4 and parts[1] == "nodes" and parts[3] in ("translation", "rotation", "scale", "weights"):
        return parts[3]
    return target.get("path")


def animation_data(path):
    """Per animation, per sampler: [(accessor, bytes, filter or None) of input, of output, path]."""
    doc, binary = read_glb(path)
    found = []
    for a in doc.get("animations", []):
        samplers = []
        paths = {c["sampler"]: target_path(c["target"]) for c in a["channels"]}
        for k, s in enumerate(a["samplers"]):
            parts = []
            for key in ("input", "output"):
                acc = doc["accessors"][s[key]]
                raw, ext = view_bytes(doc, binary, acc["bufferView"])
                o = acc.get("byteOffset", 0)
                raw = raw[o:o + acc["count"] * WIDTH[acc["type"]] * SIZES[acc["componentType"]]]
                parts.append((acc, raw, (ext or {}).get("filter", "NONE") if ext else None))
            samplers.append(parts + [paths.get(k)])
        found.append(samplers)
    return doc, found


def decompressed_copy(path, out):
    """Writes path's GLB with every compressed view decoded by this module (filters applied: the
    QUATERNION filter's output as normalized shorts, EXPONENTIAL's as floats) into buffer 0, as a
    plain file gltf_eval reads. Returns the filters met."""
    doc, binary = read_glb(path)
    filters = set()
    for i, v in enumerate(doc["bufferViews"]):
        raw, ext = view_bytes(doc, binary, i)
        if not ext:
            continue
        f = ext.get("filter", "NONE")
        filters.add(f)
        if f == "QUATERNION":
            raw = struct.pack("<%dh" % (len(raw) // 2), *quaternion_filter(raw)[0])
        elif f == "EXPONENTIAL":
            raw = struct.pack("<%df" % (len(raw) // 4), *exponential_filter(raw))
        binary += b"\0" * (-len(binary) % 4)
        doc["bufferViews"][i] = {"buffer": 0, "byteOffset": len(binary), "byteLength": len(raw)}
        binary += raw
    doc["buffers"][0]["byteLength"] = len(binary)
    keep = [b for b in range(len(doc["buffers"])) if any(v["buffer"] == b for v in doc["bufferViews"]) or b == 0]
    doc["buffers"] = [doc["buffers"][b] for b in keep]  # the fallback buffer, now unused, goes
    for v in doc["bufferViews"]:
        v["buffer"] = keep.index(v["buffer"])
    for key in ("extensionsUsed", "extensionsRequired"):
        if key in doc:
            doc[key] = [e for e in doc[key] if e != EXT]
            if not doc[key]:
                del doc[key]
    write_glb(out, doc, binary)
    return filters


def animation_bytes_on_disk(path):
    """Bytes the animation accessors' views take in the file (compressed size when compressed)."""
    doc, _ = read_glb(path)
    views = set()
    for a in doc.get("animations", []):
        for s in a["samplers"]:
            for key in ("input", "output"):
                views.add(doc["accessors"][s[key]]["bufferView"])
    total = 0
    for b in views:
        ext = doc["bufferViews"][b].get("extensions", {}).get(EXT)
        total += ext["byteLength"] if ext else doc["bufferViews"][b]["byteLength"]
    return total


def mesh_streams(path):
    """The compressed bytes (and extension JSON) of every view that no animation reads."""
    doc, binary = read_glb(path)
    animated = {doc["accessors"][s[k]]["bufferView"] for a in doc.get("animations", []) for s in a["samplers"] for k in ("input", "output")}
    found = set()
    for i, v in enumerate(doc["bufferViews"]):
        ext = v.get("extensions", {}).get(EXT)
        if ext and i not in animated:
            o = ext.get("byteOffset", 0)
            key = {k: x for k, x in ext.items() if k not in ("buffer", "byteOffset")}
            found.add((json.dumps(key, sort_keys=True), binary[o:o + ext["byteLength"]]))
    return found


def sample_rows(path, *flags):
    rc, out, err = gbtest.run("sample", path, "--fps", "30", *flags)
    if rc != 0:
        raise AssertionError("sample %s: exit %d: %s" % (path, rc, err))
    return out, list(csv.DictReader(io.StringIO(out)))


def quat_angle(p, q):
    """Angle in radians between the rotations of two (unnormalized) quaternions."""
    lp, lq = math.sqrt(sum(x * x for x in p)), math.sqrt(sum(x * x for x in q))
    p, q = [x / lp for x in p], [x / lq for x in q]
    d = math.sqrt(sum((a - b) ** 2 for a, b in zip(p, q)))
    s = math.sqrt(sum((a + b) ** 2 for a, b in zip(p, q)))
    return 4 * math.atan2(min(d, s), max(d, s))


def filter_bound(k):
    """Largest angle (radians) between a unit quaternion and what the QUATERNION filter at K bits
    decodes it to: the three smaller components are stored times sqrt 2 as K-bit integers (error
    at most half a step, 0.5 / (2^(K-1) - 1) / sqrt 2 each, so |dxyz| <= sqrt 3 of that); the
    largest, w = sqrt(1 - x^2 - y^2 - z^2), moves by at most |xyz| / w <= sqrt 3 times |dxyz|; the
    four outputs are rounded to 1/32767 (|d| <= 1 / 32767 together). The angle is at most twice
    the distance on the unit sphere."""
    dxyz = math.sqrt(3) * 0.5 / ((1 << (k - 1)) - 1) / math.sqrt(2)
    return 2 * ((1 + math.sqrt(3)) * dxyz + 1 / 32767) * 1.001


SHORT_BOUND = 2 * (1 / 32767) * 1.001  # plain normalized shorts: each component within 0.5 / 32767
SMALLEST_GAIN = 4096    # animation bytes from which compressed animation data must be smaller
SMALLEST_FILE = 16384   # and the whole file (each compressed view adds ~150 bytes of JSON)


def validate(testcase, out, baseline):
    if not shutil.which("node") or not os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules", "gltf-validator")):
        return
    p = subprocess.run(["node", VALIDATOR, "--baseline", baseline, out], capture_output=True, timeout=300)
    testcase.assertEqual(p.returncode, 0, "validator on %s:\n%s" % (out, p.stderr.decode("utf-8", "replace")[-2000:]))


def bake(testcase, src, out, *flags):
    rc, _, err = gbtest.run("bake", src, "-o", out, "-q", *flags)
    testcase.assertEqual(rc, 0, "bake %s %s: %s" % (src, " ".join(flags), err))


def generated_assets():
    if not gbtest.TESTDATA or not os.path.isdir(gbtest.TESTDATA):
        raise unittest.SkipTest("generated test data missing (run through ctest)")
    return [os.path.join(gbtest.TESTDATA, a) for a in GENERATED if os.path.exists(os.path.join(gbtest.TESTDATA, a))]


def shared_assets():
    # Draco and embedded variants hold the same animation as the file beside them.
    found = [p for p in gbtest.shared_assets() if "glTF-Draco" not in p and "glTF-Embedded" not in p]
    if not found:
        raise unittest.SkipTest("shared assets absent (GB_SHARED_ASSETS)")
    return found


class RoundTrip(unittest.TestCase, test_reduce.Checks):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_meshopt_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def pair(self, src, *flags):
        name = os.path.splitext(os.path.basename(src))[0]
        plain, packed = os.path.join(self.dir, name + ".glb"), os.path.join(self.dir, name + ".mo.glb")
        bake(self, src, plain, *flags)
        bake(self, src, packed, *flags, "--compress", "meshopt")
        return plain, packed

    def check_lossless(self, src, *flags, sizes=True):
        """Float keys: the compressed views decode (spec decoder) to the plain bake's bytes, and
        gltf-bake reads back the very same samples. Returns the number of compressed views."""
        plain, packed = self.pair(src, "--fps", "30", *flags)
        _, want = animation_data(plain)
        doc, got = animation_data(packed)
        self.assertEqual(len(got), len(want))
        compressed = 0
        for a, (ga, wa) in enumerate(zip(got, want)):
            for s, (gs, ws) in enumerate(zip(ga, wa)):
                for (gacc, graw, gfilter), (wacc, wraw, _) in zip(gs[:2], ws[:2]):
                    self.assertEqual(graw, wraw, "%s animation %d sampler %d" % (src, a, s))
                    compressed += gfilter is not None
        if not compressed:  # nothing new to write (e.g. only KHR_animation_pointer channels, kept)
            return 0
        self.assertIn(EXT, doc["extensionsRequired"])
        fallback = [b for b in doc["buffers"] if b.get("extensions", {}).get(EXT, {}).get("fallback")]
        self.assertEqual(len(fallback), 1)
        self.assertNotIn("uri", fallback[0])
        self.assertEqual(sample_rows(packed)[0], sample_rows(plain)[0], src)
        # A stream costs at least 33 bytes (header and padded baseline) and its view's JSON about
        # 150: a few keys come out larger, so size is checked where the keys are more than that.
        if sizes and animation_bytes_on_disk(plain) >= SMALLEST_GAIN:
            self.assertLess(animation_bytes_on_disk(packed), animation_bytes_on_disk(plain), src)
        if sizes and animation_bytes_on_disk(plain) >= SMALLEST_FILE:
            self.assertLess(os.path.getsize(packed), os.path.getsize(plain), src)
        validate(self, packed, src)
        return compressed

    def check_filtered(self, src, validated=False):
        """--quantize 16: rotations through the quaternion filter, within its K-bit bound of the
        float bake; everything else equal to the uncompressed --quantize 16 bake."""
        name = os.path.splitext(os.path.basename(src))[0]
        exact = os.path.join(self.dir, name + ".float.glb")
        bake(self, src, exact, "--fps", "30")
        plain, packed = self.pair(src, "--fps", "30", "--quantize", "16")
        _, ref = animation_data(exact)
        _, got = animation_data(packed)
        _, quant = animation_data(plain)
        worst_k, filtered = 16, 0
        for ga, ra, qa in zip(got, ref, quant):
            for gs, rs, qs in zip(ga, ra, qa):
                (_, gt, _), (gacc, graw, gfilter), path = gs
                self.assertEqual(gt, qs[0][1])  # key times: lossless
                if path != "rotation":
                    self.assertEqual(graw, qs[1][1], src)
                    continue
                floats = struct.unpack("<%df" % (len(rs[1][1]) // 4), rs[1][1])
                if gfilter == "QUATERNION":
                    filtered += 1
                    shorts, ks = quaternion_filter(graw)
                    bounds = [filter_bound(k) for k in ks]
                    worst_k = min(worst_k, min(ks))
                else:
                    # Where the filter's canonical signs would break continuity the bake writes
                    # plain shorts of the values the filter decodes to: both errors add up.
                    self.assertEqual(gacc["componentType"], 5122)
                    shorts = struct.unpack("<%dh" % (len(graw) // 2), graw)
                    bounds = [filter_bound(16) + SHORT_BOUND] * (len(shorts) // 4)
                for i in range(0, len(shorts), 4):
                    q = [max(c / 32767, -1.0) for c in shorts[i:i + 4]]
                    self.assertLessEqual(quat_angle(q, floats[i:i + 4]), bounds[i // 4], "%s key %d" % (src, i // 4))
        # gltf-bake's own reading of the file: rotations within the bound, the rest as the plain bake.
        text, rows = sample_rows(packed)
        _, qrows = sample_rows(plain)
        _, frows = sample_rows(exact)
        self.assertEqual(len(rows), len(frows))
        bound = filter_bound(worst_k) + SHORT_BOUND
        for r, q, f in zip(rows, qrows, frows):
            for c in ("tx", "ty", "tz", "sx", "sy", "sz", "weights"):
                self.assertEqual(r[c], q[c], (src, r["time"], r["node"], c))
            if r["qx"]:
                angle = quat_angle([float(r[c]) for c in ("qx", "qy", "qz", "qw")], [float(f[c]) for c in ("qx", "qy", "qz", "qw")])
                self.assertLessEqual(angle, bound, (src, r["time"], r["node"]))
        if not validated:
            validate(self, packed, src)
        return filtered

    def test_generated_assets_lossless(self):
        compressed = 0
        for src in generated_assets():
            with self.subTest(src=os.path.relpath(src, gbtest.TESTDATA)):
                compressed += self.check_lossless(src)
        self.assertGreater(compressed, 0)

    def test_generated_assets_quaternion_filter(self):
        filtered = 0
        for src in generated_assets():
            with self.subTest(src=os.path.relpath(src, gbtest.TESTDATA)):
                filtered += self.check_filtered(src)
        self.assertGreater(filtered, 0)

    def test_shared_assets(self):
        for src in shared_assets():
            with self.subTest(src=os.path.relpath(src, gbtest.SHARED)):
                self.check_lossless(src)
                self.check_filtered(src, validated=True)  # the layout is the lossless one's: one validator run

    def test_reduced_bakes_compress_losslessly(self):
        srcs = [os.path.join(gbtest.TESTDATA, "reduce", "chain.gltf")] + [p for p in gbtest.shared_assets() if p.endswith("Fox.gltf")]
        for src in srcs:
            if os.path.exists(src):
                with self.subTest(src=src):
                    # Sizes are not checked: reduced channels have few keys each, and a stream
                    # of a few keys is larger than the keys (see docs/reduction.md).
                    # Float values (--quantize float): with encodings chosen, 16-bit rotations would
                    # go through the quaternion filter (test_reduced_bakes_hold_the_bound_decoded).
                    self.check_lossless(src, "--max-error", "0.01%", "--quantize", "float", sizes=False)

    def test_reduced_bakes_hold_the_bound_decoded(self):
        """--max-error with --compress: the file as this module's spec decoder reads it (filters
        applied) holds the bound under gltf_eval, as an uncompressed one would."""
        srcs = [os.path.join(gbtest.TESTDATA, "reduce", "chain.gltf")] + [p for p in gbtest.shared_assets() if p.endswith("Fox.gltf")]
        filters = set()
        for src in srcs:
            if not os.path.exists(src):
                continue
            with self.subTest(src=src):
                m = test_reduce.Measure(src, intervals=40)
                for extra in ([], ["--quantize", "16"]):
                    out, report = os.path.join(self.dir, "bound.glb"), os.path.join(self.dir, "bound.json")
                    bake(self, src, out, "--fps", "30", "--max-error", "0.01%", "--compress", "meshopt", "--report", report, *extra)
                    plain = os.path.join(self.dir, "bound.plain.glb")
                    filters |= decompressed_copy(out, plain)
                    with open(report) as f:
                        rep = json.load(f)
                    self.check_output(m, plain, rep, "0.01%", label="%s %s" % (src, extra), exact_candidates=False)
        if filters:
            self.assertIn("QUATERNION", filters)

    def test_compressed_input_is_read_and_stays_compressed(self):
        """Our compressed output as input: a second bake reads it, plain or compressed again, and
        plays the same; inspect and diff read it."""
        src = os.path.join(gbtest.TESTDATA, "skinned_arm.glb")
        if not os.path.exists(src):
            self.skipTest("generated test data missing")
        _, packed = self.pair(src, "--fps", "30")
        again, again_packed = os.path.join(self.dir, "again.glb"), os.path.join(self.dir, "again.mo.glb")
        bake(self, packed, again, "--fps", "30")
        bake(self, packed, again_packed, "--fps", "30", "--compress", "meshopt")
        ref, _ = sample_rows(packed)
        for out in (again, again_packed):
            self.assertEqual(sample_rows(out)[0], ref)
            validate(self, out, src)
        for cmd in (["inspect", packed], ["inspect", packed, "--json"], ["diff", packed, again]):
            rc, _, err = gbtest.run(*cmd)
            self.assertEqual(rc, 0, (cmd, err))


@unittest.skipUnless(GLTFPACK, "gltfpack is not installed")
class GltfpackInput(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_meshopt_pack_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def pack(self, src, name, *flags):
        out = os.path.join(self.dir, name)
        p = subprocess.run([GLTFPACK, "-i", src, "-o", out, *flags], capture_output=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr.decode("utf-8", "replace"))
        return out

    def sources(self):
        found = [p for p in shared_assets() if os.path.basename(p) in ("CesiumMan.glb", "Fox.gltf", "BrainStem.glb", "AnimatedMorphCube.glb")]
        return found or generated_assets()[:3]

    def test_c_equals_uncompressed(self):
        """-c compresses the same quantized data losslessly (animation has no filter there)."""
        for src in self.sources():
            with self.subTest(src=src):
                plain, c = self.pack(src, "plain.glb"), self.pack(src, "c.glb", "-c")
                self.assertIn(EXT, read_glb(c)[0].get("extensionsRequired", []))
                self.assertEqual(sample_rows(c)[0], sample_rows(plain)[0])
                baked = os.path.join(self.dir, "b.glb")
                for cmd in (["inspect", c], ["bake", c, "-o", baked, "-q"]):
                    rc, _, err = gbtest.run(*cmd)
                    self.assertEqual(rc, 0, (cmd, err))
                validate(self, baked, c)
                # The meshes' compressed views are written as they came, compressed bytes and all.
                self.assertLessEqual(mesh_streams(c), mesh_streams(baked))
                self.assertGreater(len(mesh_streams(c)), 0)

    def test_cf_fallback_file_is_not_needed(self):
        """-cf writes the uncompressed data into a fallback .bin and leaves the extension
        optional: the compressed views are what is read, so the fallback file may be absent, and
        it is no dependency."""
        src = self.sources()[0]
        plain = self.pack(src, "plain.glb")
        os.makedirs(os.path.join(self.dir, "cf"))
        cf = self.pack(src, os.path.join("cf", "a.gltf"), "-cf")
        with open(cf) as f:
            doc = json.load(f)
        self.assertNotIn(EXT, doc.get("extensionsRequired", []))
        fallback = [b["uri"] for b in doc["buffers"] if b.get("extensions", {}).get(EXT, {}).get("fallback")]
        self.assertEqual(len(fallback), 1)
        want = sample_rows(plain)[0]
        self.assertEqual(sample_rows(cf)[0], want)
        os.remove(os.path.join(self.dir, "cf", fallback[0]))
        self.assertEqual(sample_rows(cf)[0], want)
        dep = os.path.join(self.dir, "b.d")
        rc, _, err = gbtest.run("bake", cf, "-o", os.path.join(self.dir, "b.glb"), "-q", "--depfile", dep)
        self.assertEqual(rc, 0, err)
        with open(dep) as f:
            self.assertNotIn(fallback[0], f.read())

    def test_render_reads_compressed_meshes(self):
        """render draws a -cc file (meshes through the octahedral filter, indices through the
        triangle codec), also with a fallback buffer that no view decodes into."""
        src = self.sources()[0]
        cc = self.pack(src, "cc.glb", "-cc")
        doc, binary = read_glb(cc)
        doc["buffers"].append({"byteLength": 100, "extensions": {EXT: {"fallback": True}}})
        extra = os.path.join(self.dir, "extra.glb")
        write_glb(extra, doc, binary)
        for f in (cc, extra):
            png = os.path.join(self.dir, "sheet.png")
            rc, _, err = gbtest.run("render", f, "-o", png, "-q", "--frames", "2")
            if rc != 0 and "OSMesa" in err:
                self.skipTest("no OSMesa: " + err.strip())
            self.assertEqual(rc, 0, (f, err))
            with open(png, "rb") as fh:
                self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")

    def test_cc_filters_within_their_bounds(self):
        """-cc adds the quaternion filter for rotations and the exponential one for translations
        and scales: within the quaternion bound of K (read from each key) and half a step of 2^e."""
        for src in self.sources():
            with self.subTest(src=src):
                plain, cc = self.pack(src, "plain.glb"), self.pack(src, "cc.glb", "-cc")
                doc, binary = read_glb(cc)
                worst_k = 16
                for v in doc["bufferViews"]:
                    ext = v.get("extensions", {}).get(EXT, {})
                    if ext.get("filter") == "QUATERNION":
                        raw = decode_attributes(binary[ext.get("byteOffset", 0):][:ext["byteLength"]], ext["count"], 8)
                        worst_k = min([worst_k] + quaternion_filter(raw)[1])
                _, rows = sample_rows(cc)
                _, ref = sample_rows(plain)
                self.assertEqual(len(rows), len(ref))
                for r, f in zip(rows, ref):
                    if r["qx"]:
                        a = quat_angle([float(r[c]) for c in ("qx", "qy", "qz", "qw")], [float(f[c]) for c in ("qx", "qy", "qz", "qw")])
                        self.assertLessEqual(a, filter_bound(worst_k) + SHORT_BOUND, (src, r["time"], r["node"]))
                    for v in ("t", "s"):
                        if r[v + "x"]:
                            # exponential filter, one exponent per vector: gltfpack keeps 16 bits
                            # of mantissa (-at/-as 16) for the largest component, so each
                            # component is within 2^-15 of the vector's largest
                            got = [float(r[v + c]) for c in "xyz"]
                            want = [float(f[v + c]) for c in "xyz"]
                            step = max(abs(x) for x in want) * 2 ** -15
                            for c, (g, w) in enumerate(zip(got, want)):
                                self.assertLessEqual(abs(g - w), step, (src, r["time"], r["node"], v + "xyz"[c]))
                rc, _, err = gbtest.run("bake", cc, "-o", os.path.join(self.dir, "b.glb"), "-q", "--compress", "meshopt")
                self.assertEqual(rc, 0, err)
                validate(self, os.path.join(self.dir, "b.glb"), cc)


# A fresh interpreter starts the command, so the peak resident size (ru_maxrss counts the forked
# child before exec) is that of a small process, not of this test's.
PEAK = """
import os, subprocess, sys
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
err = p.stderr.read()
_, status, usage = os.wait4(p.pid, 0)
p.returncode = os.waitstatus_to_exitcode(status)
sys.stderr.buffer.write(err)
print(p.returncode, usage.ru_maxrss)
"""


def peak_memory(cmd):
    """(exit code, stderr, peak resident KiB) of cmd."""
    p = subprocess.run([sys.executable, "-c", PEAK, *cmd], capture_output=True, timeout=300)
    rc, peak = p.stdout.split()
    return int(rc), p.stderr.decode("utf-8", "replace"), int(peak)


class Malformed(unittest.TestCase):
    """Edits of a compressed output: each gives one line naming the file and the bufferView, exit 1."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="gb_meshopt_bad_")
        src = os.path.join(gbtest.TESTDATA, "hierarchy.glb")
        if not gbtest.TESTDATA or not os.path.exists(src):
            raise unittest.SkipTest("generated test data missing")
        cls.good = os.path.join(cls.dir, "good.glb")
        rc, _, err = gbtest.run("bake", src, "-o", cls.good, "-q", "--fps", "30", "--quantize", "16", "--compress", "meshopt")
        assert rc == 0, err

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def compressed_views(self, doc, filt=None):
        return [i for i, v in enumerate(doc["bufferViews"])
                if EXT in v.get("extensions", {}) and (filt is None or v["extensions"][EXT].get("filter", "NONE") == filt)]

    def broken(self, name, edit, binary_edit=None):
        doc, binary = read_glb(self.good)
        index = edit(doc)
        if binary_edit:
            binary = binary_edit(doc, binary, index)
        path = os.path.join(self.dir, name + ".glb")
        write_glb(path, doc, binary)
        return path, index

    def expect(self, path, index, words):
        for cmd in (["inspect", path], ["sample", path], ["bake", path, "-o", os.path.join(self.dir, "o.glb")]):
            rc, out, err = gbtest.run(*cmd)
            self.assertEqual(rc, 1, (cmd, err))
            self.assertEqual(err.count("\n"), 1, err)
            self.assertTrue(err.startswith("gltf-bake: %s: bufferViews[%d]" % (path, index)), err)
            self.assertIn(words, err)

    def test_truncated_stream(self):
        def edit(doc):
            i = self.compressed_views(doc)[0]
            doc["bufferViews"][i]["extensions"][EXT]["byteLength"] -= 3
            return i
        self.expect(*self.broken("truncated", edit), "compressed")

    def test_wrong_count_and_stride(self):
        def count(doc):
            i = self.compressed_views(doc)[0]
            doc["bufferViews"][i]["extensions"][EXT]["count"] += 1
            return i
        self.expect(*self.broken("count", count), "are not the bufferView's byteLength")

        def count_both(doc):  # count and the plain view's length agree, the stream does not
            i = self.compressed_views(doc)[0]
            e = doc["bufferViews"][i]["extensions"][EXT]
            e["count"] += 32
            fallback = doc["buffers"][doc["bufferViews"][i]["buffer"]]
            doc["bufferViews"][i]["byteOffset"] = fallback["byteLength"]  # a place of its own
            doc["bufferViews"][i]["byteLength"] = e["count"] * e["byteStride"]
            fallback["byteLength"] += e["count"] * e["byteStride"]
            return i
        self.expect(*self.broken("count_both", count_both), "compressed data")

        def stride(doc):
            i = self.compressed_views(doc)[0]
            doc["bufferViews"][i]["byteStride"] = 8
            return i
        self.expect(*self.broken("stride", stride), "differs from the bufferView's byteStride")

    def test_bad_filters(self):
        def unknown(doc):
            i = self.compressed_views(doc, "QUATERNION")[0]
            doc["bufferViews"][i]["extensions"][EXT]["filter"] = "BOGUS"
            return i
        self.expect(*self.broken("unknown", unknown), "filter \"BOGUS\" is unknown")

        def wrong_stride(doc):
            i = self.compressed_views(doc, "NONE")[0]  # key times: 4 bytes
            doc["bufferViews"][i]["extensions"][EXT]["filter"] = "QUATERNION"
            return i
        self.expect(*self.broken("filter_stride", wrong_stride), "QUATERNION needs a byteStride of 8")

        def not_its_input(doc):  # quaternion data read as octahedral: no encoded 1.0 in place
            i = self.compressed_views(doc, "QUATERNION")[0]
            doc["bufferViews"][i]["extensions"][EXT]["filter"] = "OCTAHEDRAL"
            return i
        self.expect(*self.broken("filter_input", not_its_input), "is not OCTAHEDRAL filter input")

    def test_corrupt_header(self):
        def edit(doc):
            return self.compressed_views(doc)[0]

        def corrupt(doc, binary, i):
            at = doc["bufferViews"][i]["extensions"][EXT].get("byteOffset", 0)
            return binary[:at] + b"\x17" + binary[at + 1:]
        self.expect(*self.broken("header", edit, corrupt), "header byte 23")

    def test_huge_claims_stay_within_memory(self):
        """A 1.3 MiB stream of zeros that decodes to 80 MiB (the codec's best ratio, 64:1), and a
        claim of 2^40 elements in a few bytes: refused before allocating, in little memory."""
        count = 20 << 20
        block_headers = (count // 256) * 4 + (((count % 256) + 15) // 16 + 3) // 4
        stream = b"\xa0" + b"\0" * (4 * block_headers + 32)  # all groups "zero deltas", zero baseline
        for name, n, data in (("huge", count, stream), ("claim", 1 << 40, stream[:64])):
            doc = {"asset": {"version": "2.0"}, "extensionsUsed": [EXT], "extensionsRequired": [EXT],
                   "buffers": [{"byteLength": len(data)}, {"byteLength": n * 4, "extensions": {EXT: {"fallback": True}}}],
                   "bufferViews": [{"buffer": 1, "byteLength": n * 4,
                                    "extensions": {EXT: {"buffer": 0, "byteLength": len(data), "byteStride": 4, "count": n,
                                                         "mode": "ATTRIBUTES"}}}],
                   "accessors": [{"bufferView": 0, "componentType": 5126, "count": min(n, 1 << 30), "type": "SCALAR"}]}
            path = os.path.join(self.dir, name + ".glb")
            write_glb(path, doc, data)
            rc, err, peak = peak_memory([gbtest.BIN, "inspect", path])
            self.assertEqual(rc, 1, err)
            self.assertEqual(err.count("\n"), 1, err)
            self.assertIn("bufferViews[0].extensions.EXT_meshopt_compression", err)
            self.assertIn("memory" if name == "huge" else "cannot hold", err)
            self.assertLess(peak, 48 * 1024, "peak %d KiB" % peak)


class DocsExamples(unittest.TestCase):
    """Every gltf-bake line of docs/reduction.md's sh blocks runs as written (from a folder with
    data/samples/swing.glb), and prints what the page says it prints."""

    def test_examples_run(self):
        import re
        import shlex
        with open(os.path.join(gbtest.SOURCE, "docs", "reduction.md")) as f:
            text = f.read()
        lines = [l for block in re.findall(r"```sh\n(.*?)```", text, re.S) for l in block.splitlines() if l.startswith("gltf-bake ")]
        self.assertGreaterEqual(len(lines), 8)
        tmp = tempfile.mkdtemp(prefix="gb_meshopt_docs_")
        try:
            os.makedirs(os.path.join(tmp, "data", "samples"))
            shutil.copy(os.path.join(gbtest.SOURCE, "data", "samples", "swing.glb"), os.path.join(tmp, "data", "samples"))
            for line in lines:
                args = shlex.split(line)[1:]
                p = subprocess.run([os.path.abspath(gbtest.BIN) if os.sep in gbtest.BIN else gbtest.BIN, *args], cwd=tmp,
                                   capture_output=True, text=True, timeout=300)
                self.assertEqual(p.returncode, 0, (line, p.stderr))
                summary = p.stdout + p.stderr
                if "--report -" in line:
                    report = json.loads(p.stdout)
                    a = report["animations"][0]
                    self.assertTrue(a["bound_held"])
                    self.assertLessEqual(a["max_world_error"], a["max_error_bound"])
                    for key in ("max_world_error_node",):
                        self.assertIn(key, a)
                    for c in a["channels"]:
                        for key in ("candidates", "output_keys", "world_error"):
                            self.assertIn(key, c)
                    continue
                if "--fps 25" in line:
                    self.assertIn("cuts the source's corners", summary)
                elif "--max-error" in line:
                    self.assertIn("reduced from", summary)
                if "--compress meshopt" in line:
                    out = os.path.join(tmp, args[args.index("-o") + 1])
                    # Views whose stream would be larger than their bytes stay plain (a reduced swing.glb
                    # has 7 keys a channel): compressed animation data is never larger than plain.
                    plain_args = [a for a in args if a not in ("--compress", "meshopt")]
                    plain_args[plain_args.index("-o") + 1] = "plain.glb"
                    subprocess.run([os.path.abspath(gbtest.BIN) if os.sep in gbtest.BIN else gbtest.BIN, *plain_args], cwd=tmp,
                                   capture_output=True, timeout=300, check=True)
                    self.assertLessEqual(animation_bytes_on_disk(out), animation_bytes_on_disk(os.path.join(tmp, "plain.glb")), line)
                    if "--max-error" not in line:
                        self.assertIn(EXT, read_glb(out)[0]["extensionsRequired"])
                    rc, _, err = gbtest.run("sample", out)
                    self.assertEqual(rc, 0, err)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
