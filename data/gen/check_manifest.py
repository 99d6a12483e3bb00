#!/usr/bin/env python3
"""Checks gltf-bake-gen's output against its own manifest with an independent, stdlib-only glTF
reader: every channel's accessors decode to the floats the manifest lists, the listed properties
hold (unit quaternions, closed loops, off-grid STEP times, CUBICSPLINE layout), and every bad file
exists with its one problem. Usage: check_manifest.py DIR (the folder `gltf-bake-gen --out` wrote).
Exit 0 when all checks pass; prints "N passed, M failed".
"""
import base64
import json
import math
import os
import struct
import sys
import urllib.parse

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
FORMATS = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
# glTF 2.0, 3.11: normalized integer decode, f = max(c / (2^(b-1) - 1), -1) or c / (2^b - 1).
NORMALIZED = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


class Doc:
    def __init__(self, path):
        self.path = path
        data = open(path, "rb").read()
        self.bin_chunk = None
        if data[:4] == b"glTF":
            magic, version, length = struct.unpack_from("<4sII", data, 0)
            assert version == 2 and length == len(data), "GLB header length"
            jlen, jtype = struct.unpack_from("<II", data, 12)
            assert jtype == 0x4E4F534A and jlen % 4 == 0, "JSON chunk"
            self.json = json.loads(data[20:20 + jlen])
            at = 20 + jlen
            if at < len(data):
                blen, btype = struct.unpack_from("<II", data, at)
                assert btype == 0x004E4942 and at + 8 + blen == len(data), "BIN chunk"
                self.bin_chunk = data[at + 8:at + 8 + blen]
        else:
            self.json = json.loads(data)
        self.buffers = []
        for i, b in enumerate(self.json.get("buffers", [])):
            uri = b.get("uri")
            if uri is None:
                raw = self.bin_chunk
            elif uri.startswith("data:"):
                raw = base64.b64decode(uri.split(",", 1)[1], validate=True)
            else:
                raw = open(os.path.join(os.path.dirname(path), urllib.parse.unquote(uri)), "rb").read()
            assert raw is not None and len(raw) >= b["byteLength"], "buffers[%d] too short" % i
            self.buffers.append(raw)

    def floats_raw(self, index):
        return self.floats(index, normalize=False)

    def floats(self, index, normalize=True):
        a = self.json["accessors"][index]
        n = COMPONENTS[a["type"]]
        ct = a["componentType"]
        fmt = "<" + FORMATS[ct]
        size = struct.calcsize(fmt)
        count = a["count"]
        raw = [0.0] * (count * n)
        if "bufferView" in a:
            view = self.json["bufferViews"][a["bufferView"]]
            data = self.buffers[view["buffer"]]
            stride = view.get("byteStride", size * n)
            start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
            end = view.get("byteOffset", 0) + view["byteLength"]
            assert end <= len(data) and end <= self.json["buffers"][view["buffer"]]["byteLength"], \
                "bufferViews[%d] past its buffer" % a["bufferView"]
            assert start + stride * (count - 1) + size * n <= end, "accessors[%d] past its view" % index
            for e in range(count):
                for c in range(n):
                    raw[e * n + c] = struct.unpack_from(fmt, data, start + e * stride + c * size)[0]
        sparse = a.get("sparse")
        if sparse:
            iv = self.json["bufferViews"][sparse["indices"]["bufferView"]]
            ifmt = "<" + FORMATS[sparse["indices"]["componentType"]]
            isize = struct.calcsize(ifmt)
            vv = self.json["bufferViews"][sparse["values"]["bufferView"]]
            previous = -1
            for s in range(sparse["count"]):
                k = struct.unpack_from(ifmt, self.buffers[iv["buffer"]], iv.get("byteOffset", 0) + s * isize)[0]
                assert previous < k < count, "sparse index order/range"
                previous = k
                for c in range(n):
                    raw[k * n + c] = struct.unpack_from(fmt, self.buffers[vv["buffer"]],
                                                        vv.get("byteOffset", 0) + (s * n + c) * size)[0]
        if ct == 5126 or not normalize:
            return raw
        assert a.get("normalized"), "integer animation accessor must be normalized"
        return [max(f32(c / NORMALIZED[ct]), -1.0) for c in raw]


class Checker:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
        else:
            self.failed += 1
            print("FAIL:", what)


def close(a, b, ulps):
    """Equal within `ulps` float32 units in the last place (0 = bit-exact as floats)."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if ulps == 0:
            if f32(x) != f32(y):
                return False
        elif abs(x - y) > ulps * max(abs(x), abs(y), 1e-30) * 2 ** -23 + 1e-45:
            return False
    return True


def check_channel(ck, doc, file, anim, ch):
    name = "%s animations[%d] channels[%d]" % (file, anim["index"], ch["channel"])
    ganim = doc.json["animations"][anim["index"]]
    gch = ganim["channels"][ch["channel"]]
    gs = ganim["samplers"][gch["sampler"]]
    ck.check(gch["sampler"] == ch["sampler"] and gs["input"] == ch["input_accessor"]
             and gs["output"] == ch["output_accessor"], name + ": accessor indices")
    ck.check(gs.get("interpolation", "LINEAR") == ch["interpolation"], name + ": interpolation")
    target = gch["target"]
    ck.check(target["path"] == ch["path"] and target.get("node") == ch["node"], name + ": target")
    times = doc.floats(ch["input_accessor"])
    ck.check(close(times, ch["times"], 0), name + ": times decode exactly")
    ck.check(len(times) == ch["keys"] and times[0] == ch["first_time"] and times[-1] == ch["last_time"],
             name + ": key count and first/last time")
    ck.check(all(b > a for a, b in zip(times, times[1:])) and times[0] >= 0, name + ": times increasing, >= 0")
    out = doc.floats(ch["output_accessor"])
    exact = ch["output"]["componentType"] == 5126
    ck.check(close(out, ch["output_floats"], 0 if exact else 1), name + ": output decodes to output_floats")
    w, n = ch["width"], ch["keys"]
    if ch["interpolation"] == "CUBICSPLINE":
        inter = []
        for k in range(n):
            for part in ("in_tangents", "values", "out_tangents"):
                inter += ch[part][k * w:(k + 1) * w]
        ck.check(inter == ch["output_floats"] and len(out) == 3 * n * w, name + ": cubic layout a, v, b per key")
        ck.check(all(x == 0 for x in ch["in_tangents"][:w] + ch["out_tangents"][-w:]),
                 name + ": first in-tangent and last out-tangent are zero")
    else:
        ck.check(ch["values"] == ch["output_floats"] and len(out) == n * w, name + ": output count = keys x width")
    if ch["path"] == "rotation":
        u, v = ch["unit_values"], ch["values"]
        ck.check(len(u) == len(v) and all(abs(math.sqrt(sum(x * x for x in u[i:i + 4])) - 1) < 1e-6
                                          for i in range(0, len(u), 4)), name + ": unit_values are unit length")
        for i in range(0, len(v), 4):
            length = math.sqrt(sum(x * x for x in v[i:i + 4]))
            expect = v[i:i + 4] if abs(length - 1) <= 1e-6 else [f32(x / length) for x in v[i:i + 4]]
            ck.check(close(u[i:i + 4], expect, 0), name + ": unit_values key %d = q / |q|" % (i // 4))
    if ch["path"] == "weights":
        mesh = doc.json["meshes"][doc.json["nodes"][ch["node"]]["mesh"]]
        ck.check(w == len(mesh["primitives"][0]["targets"]), name + ": width = morph target count")
    return out


def check_meshes(ck, doc, file):
    """Every plain (non-Draco) triangle faces outward: its geometric normal agrees with its vertex
    normals, so back-face culling and lighting see the outside; normals are unit length."""
    for m, mesh in enumerate(doc.json.get("meshes", [])):
        for p, prim in enumerate(mesh["primitives"]):
            if "extensions" in prim:
                continue
            pos = doc.floats(prim["attributes"]["POSITION"])
            nrm = doc.floats(prim["attributes"]["NORMAL"])
            acc = doc.json["accessors"][prim["attributes"]["POSITION"]]
            ck.check(close(acc["min"], [min(pos[c::3]) for c in range(3)], 0)
                     and close(acc["max"], [max(pos[c::3]) for c in range(3)], 0), "%s meshes[%d]: bounds" % (file, m))
            ck.check(all(abs(math.sqrt(sum(x * x for x in nrm[i:i + 3])) - 1) < 1e-6 for i in range(0, len(nrm), 3)),
                     "%s meshes[%d]: unit normals" % (file, m))
            idx = [int(i) for i in doc.floats_raw(prim["indices"])]
            inward = 0
            for t in range(0, len(idx), 3):
                a, b, c = (pos[3 * i:3 * i + 3] for i in idx[t:t + 3])
                e1 = [b[k] - a[k] for k in range(3)]
                e2 = [c[k] - a[k] for k in range(3)]
                cr = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
                n = [sum(nrm[3 * i + k] for i in idx[t:t + 3]) for k in range(3)]
                inward += sum(cr[k] * n[k] for k in range(3)) <= 0
            ck.check(inward == 0, "%s meshes[%d].primitives[%d]: %d triangles face inward" % (file, m, p, inward))


def unit_rotations(ch, tolerance):
    v = ch["values"]
    return all(abs(math.sqrt(sum(x * x for x in v[i:i + 4])) - 1) <= tolerance for i in range(0, len(v), 4))


def check_file(ck, root, e):
    file = e["file"]
    path = os.path.join(root, file)
    ck.check(os.path.exists(path), file + ": exists")
    for dep in e.get("dependencies", []):
        ck.check(os.path.exists(os.path.join(os.path.dirname(path), dep)), file + ": dependency " + dep)
    if not e["loads"] and "problem" in e and e["problem"]["stage"] != "meshes":
        check_bad(ck, root, e)
        return
    doc = Doc(path)
    check_meshes(ck, doc, file)
    ck.check(len(doc.json["animations"]) == len(e["animations"]), file + ": animation count")
    for anim in e["animations"]:
        ganim = doc.json["animations"][anim["index"]]
        ck.check(len(ganim["channels"]) == len(anim["channels"]), file + ": channel count")
        ck.check(anim["start"] == min(c["first_time"] for c in anim["channels"])
                 and anim["end"] == max(c["last_time"] for c in anim["channels"]), file + ": animation range")
        for ch in anim["channels"]:
            check_channel(ck, doc, file, anim, ch)
            if ch["path"] == "rotation" and file != "nonunit_rotation.gltf":
                # Byte codes keep |q| within 0.005 of 1, short codes within 1e-4, floats within 1e-6.
                tol = {5120: 5e-3, 5122: 1e-4}.get(ch["output"]["componentType"], 1e-6)
                ck.check(unit_rotations(ch, tol), "%s %s: unit quaternions" % (file, ch["formula"][:40]))
            if e.get("closed") is True:
                w = ch["width"]
                ck.check(ch["values"][:w] == ch["values"][-w:] and ch["last_time"] == e["period"],
                         file + ": closed loop, last key = first at t = period")
            if e.get("closed") is False:
                ck.check(ch["last_time"] < e["period"], file + ": open loop ends before the period")
            if file == "step_edges.gltf":
                ck.check(ch["interpolation"] == "STEP", file + ": STEP")
                for t in ch["times"][1:]:
                    ck.check(all(abs(t * f - round(t * f)) > 1e-3 for f in (24, 25, 30, 60, 120)),
                             file + ": time %g off the frame grids" % t)
    if file == "nonunit_rotation.gltf":
        v = e["animations"][0]["channels"][0]["values"]
        ck.check(all(abs(math.sqrt(sum(x * x for x in v[i:i + 4])) - 1.05) < 1e-6 for i in range(0, len(v), 4)),
                 file + ": keys have length 1.05")
    if file == "pointer.gltf":
        ch = [c for c in e["animations"][0]["channels"] if c["path"] == "pointer"][0]
        gch = doc.json["animations"][0]["channels"][ch["channel"]]
        ck.check(gch["target"]["extensions"]["KHR_animation_pointer"]["pointer"] == ch["pointer"]
                 and "KHR_animation_pointer" in doc.json["extensionsUsed"], file + ": pointer channel")
    if file == "accessors.gltf":
        forms = [(c["output"]["componentType"], c["output"]["normalized"], c["interpolation"], c["path"],
                  c["output"]["sparse"] is not None) for a in e["animations"] for c in a["channels"]]
        ck.check((5120, True, "LINEAR", "rotation", False) in forms and (5122, True, "STEP", "rotation", False) in forms
                 and (5121, True, "LINEAR", "weights", False) in forms and (5123, True, "STEP", "weights", False) in forms,
                 file + ": quantized rotation and weights forms")
        ck.check({c["interpolation"] for a in e["animations"] for c in a["channels"]} == {"STEP", "LINEAR", "CUBICSPLINE"},
                 file + ": all three interpolations")
        sparse = [c["output"]["sparse"] for a in e["animations"] for c in a["channels"] if c["output"]["sparse"]]
        ck.check({s["indices_component_type"] for s in sparse} == {5121, 5123, 5125}
                 and {s["has_buffer_view"] for s in sparse} == {True, False}, file + ": sparse forms")
        ck.check(any(c["input"].get("byteOffset", 0) > 0 and c["input"].get("bufferViewByteOffset", 0) > 0
                     for a in e["animations"] for c in a["channels"]), file + ": offset input accessor")
        ck.check(any(c["first_time"] > 0 for a in e["animations"] for c in a["channels"]), file + ": late start")
        ck.check("KHR_mesh_quantization" in doc.json["extensionsRequired"], file + ": quantization required")


def check_bad(ck, root, e):
    file = e["file"]
    path = os.path.join(root, file)
    code = e["problem"]["code"]
    size = os.path.getsize(path)
    if "truncated_at" in e:
        ck.check(size == e["truncated_at"] < e["original_size"], file + ": truncated size")
        return
    if code in ("glb_json_chunk_length", "glb_bin_chunk_length"):
        data = open(path, "rb").read()
        ck.check(struct.unpack_from("<I", data, 8)[0] == len(data), file + ": GLB header length is right")
        return
    if code == "json_syntax":
        try:
            json.loads(open(path, encoding="utf-8").read())
            ck.check(False, file + ": must not parse")
        except json.JSONDecodeError as x:
            ck.check(x.lineno == e["line"] and x.colno == e["column"], file + ": error at the listed line/column")
        return
    if code == "accessor_count_too_large":
        ck.check(size < 1024, file + ": under 1 KiB")
        return
    if code == "uri_symlink_outside":
        link = os.path.join(os.path.dirname(path), "link.bin")
        ck.check(os.path.islink(link) and os.path.exists(link), file + ": symlink resolves")
        ck.check(not os.path.realpath(link).startswith(os.path.realpath(os.path.dirname(path)) + os.sep),
                 file + ": symlink target is outside the folder")
        return
    doc_json = json.loads(open(path, encoding="utf-8").read())
    ck.check("buffers" in doc_json, file + ": parses as JSON")
    if code.startswith("uri_"):
        return
    if code == "data_uri_base64":
        uri = doc_json["buffers"][0]["uri"]
        try:
            base64.b64decode(uri.split(",", 1)[1], validate=True)
            ck.check(False, file + ": base64 must not decode")
        except ValueError:
            ck.check(True, file)
        return
    # Everything else: the document reads; the listed problem is what a strict reader must find.
    doc = Doc(path)
    anim = doc.json["animations"][0]
    if code == "times_not_increasing":
        t = doc.floats(anim["samplers"][0]["input"])
        ck.check(any(b <= a for a, b in zip(t, t[1:])), file + ": times really not increasing")
    elif code == "time_negative":
        ck.check(doc.floats(anim["samplers"][0]["input"])[0] < 0, file + ": first time negative")
    elif code == "value_nan":
        ck.check(any(math.isnan(x) for x in doc.floats(anim["samplers"][0]["output"])), file + ": holds a NaN")
    elif code == "sampler_index_out_of_range":
        ck.check(anim["channels"][0]["sampler"] >= len(anim["samplers"]), file + ": sampler index out of range")
    elif code == "node_index_out_of_range":
        ck.check(anim["channels"][0]["target"]["node"] >= len(doc.json["nodes"]), file + ": node index out of range")
    elif code == "duplicate_channel_target":
        t = [json.dumps(c["target"], sort_keys=True) for c in anim["channels"]]
        ck.check(len(set(t)) < len(t), file + ": duplicate target")
    elif code == "channel_target_matrix":
        ck.check("matrix" in doc.json["nodes"][anim["channels"][0]["target"]["node"]], file + ": node has a matrix")
    elif code == "accessor_component_type":
        ck.check(doc.json["accessors"][e["accessor"]]["componentType"] not in FORMATS, file + ": unknown type")
    elif code in ("accessor_past_bufferview", "bufferview_past_buffer", "sparse_index_out_of_range",
                  "sparse_indices_not_increasing"):
        try:
            doc.floats(e["accessor"])
            ck.check(False, file + ": reading the accessor must fail")
        except (AssertionError, struct.error):
            ck.check(True, file)
    elif code in ("cubicspline_count", "weights_count"):
        s = anim["samplers"][0]
        n = doc.json["accessors"][s["input"]]["count"]
        m = doc.json["accessors"][s["output"]]["count"]
        if code == "cubicspline_count":
            ck.check(s["interpolation"] == "CUBICSPLINE" and m != 3 * n, file + ": output count is not 3 x keys")
        else:
            node = doc.json["nodes"][anim["channels"][0]["target"]["node"]]
            targets = len(doc.json["meshes"][node["mesh"]]["primitives"][0]["targets"])
            ck.check(m != n * targets, file + ": output count is not keys x targets")
    else:
        ck.check(False, file + ": unknown problem code " + code)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    root = sys.argv[1]
    manifest = json.load(open(os.path.join(root, "manifest.json"), encoding="utf-8"))
    ck = Checker()
    files = [e["file"] for e in manifest]
    ck.check(len(files) == len(set(files)), "manifest names each file once")
    for e in manifest:
        try:
            check_file(ck, root, e)
        except Exception as x:  # a reader failure on a file that should read is a failed check
            ck.check(False, "%s: %s: %s" % (e["file"], type(x).__name__, x))
    print("%d passed, %d failed" % (ck.passed, ck.failed))
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
