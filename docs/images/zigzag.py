#!/usr/bin/env python3
"""Writes docs/images/zigzag.gltf: the asset of the interpolation-mode sheets. A box with two
colours (a face marker shows its turning) passes through five translation keys in the x-y plane at
uneven times and turns through five rotation keys (Euler angles listed below), both LINEAR, so each
mode's reinterpretation of the same keys shows in the trail and the tiles. Deterministic output."""
import base64
import json
import math
import os
import struct

TIMES = [0.0, 0.4, 1.0, 1.3, 2.0]
POSITIONS = [(-2.0, 0.0, 0.0), (-1.0, 1.5, 0.0), (0.3, -0.2, 0.0), (1.0, 1.2, 0.0), (2.2, 0.0, 0.0)]
EULER_DEG = [(0, 0, 0), (60, 0, 30), (90, 60, 0), (0, 120, 45), (0, 180, 0)]  # extrinsic x, y, z


def quat_xyz(ax, ay, az):
    """Extrinsic x then y then z: q = qz * qy * qx, returned as glTF (x, y, z, w)."""
    def axis(i, a):
        h = math.radians(a) / 2
        v = [0.0, 0.0, 0.0]
        v[i] = math.sin(h)
        return (math.cos(h), *v)

    def mul(p, q):
        w1, x1, y1, z1 = p
        w2, x2, y2, z2 = q
        return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
    w, x, y, z = mul(axis(2, az), mul(axis(1, ay), axis(0, ax)))
    return (x, y, z, w)


def box(h, colours):
    """24 vertices (4 per face) with normals and a colour per face; 36 indices."""
    pos, nrm, col, idx = [], [], [], []
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, 1)),
             ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (1, 0, 0))]
    for f, (n, u) in enumerate(faces):
        v = (n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0])
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(tuple(h * (n[i] + su * u[i] + sv * v[i]) for i in range(3)))
            nrm.append(n)
            col.append(colours[f])
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, col, idx


def main():
    grey, red, blue = (0.7, 0.7, 0.7, 1), (0.85, 0.15, 0.1, 1), (0.1, 0.35, 0.9, 1)
    pos, nrm, col, idx = box(0.3, [red, grey, grey, grey, blue, grey])  # +x red, +z blue
    rot = [quat_xyz(*e) for e in EULER_DEG]
    blobs, views, accessors = [], [], []

    def add(fmt, rows, type_, ctype=5126, target=None, bounds=False):
        data = b"".join(struct.pack("<" + fmt, *r) if isinstance(r, tuple) else struct.pack("<" + fmt, r) for r in rows)
        offset = sum(len(b) for b in blobs)
        blobs.append(data + b"\0" * (-len(data) % 4))
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target:
            view["target"] = target
        views.append(view)
        acc = {"bufferView": len(views) - 1, "componentType": ctype, "count": len(rows), "type": type_}
        if bounds:
            flat = [r if isinstance(r, tuple) else (r,) for r in rows]
            acc["min"] = [min(c) for c in zip(*flat)]
            acc["max"] = [max(c) for c in zip(*flat)]
        accessors.append(acc)
        return len(accessors) - 1

    a_pos = add("3f", pos, "VEC3", target=34962, bounds=True)
    a_nrm = add("3f", nrm, "VEC3", target=34962)
    a_col = add("4f", col, "VEC4", target=34962)
    a_idx = add("H", idx, "SCALAR", ctype=5123, target=34963)
    a_t = add("f", TIMES, "SCALAR", bounds=True)
    a_tr = add("3f", POSITIONS, "VEC3")
    a_r = add("4f", rot, "VEC4")
    buf = b"".join(blobs)
    doc = {
        "asset": {"version": "2.0", "generator": "docs/images/zigzag.py"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "box", "mesh": 0, "translation": list(POSITIONS[0])}],
        "meshes": [{"name": "box", "primitives": [{"attributes": {"POSITION": a_pos, "NORMAL": a_nrm, "COLOR_0": a_col},
                                                   "indices": a_idx}]}],
        "animations": [{"name": "zigzag", "samplers": [{"input": a_t, "output": a_tr, "interpolation": "LINEAR"},
                                                       {"input": a_t, "output": a_r, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                                     {"sampler": 1, "target": {"node": 0, "path": "rotation"}}]}],
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": len(buf),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
    }
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "zigzag.gltf")
    with open(out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
