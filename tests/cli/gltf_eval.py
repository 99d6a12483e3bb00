"""An independent glTF 2.0 animation evaluator (Python stdlib only), written from the spec, sharing
no code with gltf-bake: tests use it to play a written file the way the spec says a client must.

What it reads: GLB (header, JSON and BIN chunks) and .gltf (buffers as data URIs or percent-encoded
files beside it); accessors with byteOffset, byteStride, sparse substitution (with or without a
base bufferView) and normalized integers (glTF 2.0 3.11 and KHR_mesh_quantization: signed
max(c / 127, -1), max(c / 32767, -1); unsigned c / 255, c / 65535); images (bufferView or URI).

How it plays (glTF 2.0 Appendix C): STEP holds key k on [t_k, t_k+1); LINEAR lerps, rotations by
shortest-path slerp; CUBICSPLINE is the Hermite with tangents scaled by the segment duration,
component-wise; rotation results are normalized (keys of LINEAR/STEP too, as players do with
quantized keys); outside the key range the end value holds. Node poses compose M = T * R * S down
the hierarchy (node.matrix where there is no TRS). KHR_animation_pointer channels on
/nodes/N/translation|rotation|scale|weights play as the node channels do; other pointers are
sampled (Channel.sample) but do not change a pose.

Main entry points:
    doc = Document(path)
    anim = doc.animation(0)                      # Animation: channels, start, end
    ch.sample(t)                                 # one channel's value at t
    poses = doc.pose(anim, t)                    # {node: Pose(t, r, s, w)} for every node
    worlds = doc.world_matrices(poses)           # [4x4 row-major lists] per node
    doc.world_points(anim, t, distance=1.0)      # {node: [origin, +x, +y, +z points]} in world space
"""
import base64
import bisect
import json
import math
import operator
import os
import struct
import urllib.parse

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FORMATS = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
GLB_MAGIC, GLB_JSON, GLB_BIN = b"glTF", 0x4E4F534A, 0x004E4942
PATH_WIDTH = {"translation": 3, "rotation": 4, "scale": 3}


class GltfError(Exception):
    pass


def decode_normalized(component_type, c):
    """glTF 2.0 3.11 / KHR_mesh_quantization: the float a normalized integer stands for."""
    if component_type == 5120:
        return max(c / 127.0, -1.0)
    if component_type == 5121:
        return c / 255.0
    if component_type == 5122:
        return max(c / 32767.0, -1.0)
    if component_type == 5123:
        return c / 65535.0
    raise GltfError("componentType %d cannot be normalized" % component_type)


def quantization_step(component_type):
    """Half the spacing of a normalized integer's decoded values: the most rounding can move one
    component (0 for float)."""
    return {5120: 0.5 / 127, 5121: 0.5 / 255, 5122: 0.5 / 32767, 5123: 0.5 / 65535}.get(component_type, 0.0)


# ------------------------------------------------------------------------------------------------
# Small math: quaternions (x, y, z, w) as glTF stores them, 4x4 matrices as row-major nested lists.

def dot(a, b):
    return sum(map(operator.mul, a, b))


def normalize(q):
    n = math.sqrt(sum(map(operator.mul, q, q)))
    return [c / n for c in q] if n > 0 else list(q)


def slerp(a, b, s):
    """Appendix C: d = a.b; angle = acos(|d|); shortest path by the sign of d; lerp when the keys
    (nearly) coincide, where the slerp weights are 0/0."""
    d = dot(a, b)
    sign = -1.0 if d < 0 else 1.0
    ad = min(1.0, abs(d))
    if ad > 1 - 1e-12:
        return normalize([(1 - s) * x + s * sign * y for x, y in zip(a, b)])
    w = math.acos(ad)
    sw = math.sin(w)
    ka, kb = math.sin((1 - s) * w) / sw, sign * math.sin(s * w) / sw
    return normalize([ka * x + kb * y for x, y in zip(a, b)])


def rotation_degrees(p, q):
    """Angle of the rotation taking p to q, in degrees, in [0, 180]; q and -q are one rotation.
    2 atan2(|v|, |w|) of conj(p) q stays accurate for tiny angles where acos cannot."""
    p, q = normalize(p), normalize(q)
    px, py, pz, pw = -p[0], -p[1], -p[2], p[3]
    qx, qy, qz, qw = q
    # Hamilton product conj(p) * q, (x, y, z, w) order.
    x = pw * qx + px * qw + py * qz - pz * qy
    y = pw * qy - px * qz + py * qw + pz * qx
    z = pw * qz + px * qy - py * qx + pz * qw
    w = pw * qw - px * qx - py * qy - pz * qz
    return math.degrees(2 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w)))


def quat_matrix3(q):
    x, y, z, w = normalize(q)
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def trs_matrix(t, r, s):
    """M = T * R * S (glTF 2.0, 3.5.3), row-major."""
    m3 = quat_matrix3(r)
    return [[m3[i][0] * s[0], m3[i][1] * s[1], m3[i][2] * s[2], t[i]] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]]


def column_major_matrix(m):
    """node.matrix (16 numbers, column-major) as row-major rows."""
    return [[m[c * 4 + r] for c in range(4)] for r in range(4)]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def transform_point(m, p):
    return [m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3] for i in range(3)]


def distance(path, p, q):
    """The measure gltf-bake's report uses: degrees for rotations, the largest component for weights,
    Euclidean otherwise."""
    if path == "rotation":
        return rotation_degrees(p, q)
    if not p:
        return 0.0
    if path == "weights":
        return max(abs(x - y) for x, y in zip(p, q))
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(p, q)))


# ------------------------------------------------------------------------------------------------

class Pose:
    __slots__ = ("translation", "rotation", "scale", "weights")

    def __init__(self, translation, rotation, scale, weights):
        self.translation, self.rotation, self.scale, self.weights = translation, rotation, scale, weights

    def matrix(self):
        return trs_matrix(self.translation, self.rotation, self.scale)


class Channel:
    """One animation channel with its sampler, keys decoded: times, values per key, and for
    CUBICSPLINE in_tangents / out_tangents per key (lists of `width` floats)."""

    def __init__(self, doc, anim_json, index):
        ch = anim_json["channels"][index]
        smp = anim_json["samplers"][ch["sampler"]]
        target = ch["target"]
        self.index = index
        self.sampler = ch["sampler"]
        self.node = target.get("node")
        self.path = target["path"]
        self.pointer = None
        if self.path == "pointer":
            self.pointer = target.get("extensions", {}).get("KHR_animation_pointer", {}).get("pointer")
            parts = (self.pointer or "").split("/")
            # /nodes/N/translation etc. play exactly like the node channel (KHR_animation_pointer).
            if len(parts) == 4 and parts[1] == "nodes" and parts[3] in ("translation", "rotation", "scale", "weights"):
                self.node, self.path = int(parts[2]), parts[3]
        self.interpolation = smp.get("interpolation", "LINEAR")
        self.input_accessor, self.output_accessor = smp["input"], smp["output"]
        self.output_component_type = doc.json["accessors"][smp["output"]]["componentType"]
        self.times = [e[0] for e in doc.accessor(smp["input"])]
        flat = [c for e in doc.accessor(smp["output"]) for c in e]
        n = len(self.times)
        per = 3 if self.interpolation == "CUBICSPLINE" else 1
        if n == 0 or len(flat) % (n * per):
            raise GltfError("%s: animation sampler %d: %d output floats for %d keys" % (doc.path, self.sampler, len(flat), n))
        self.width = len(flat) // (n * per)
        rows = [flat[i * self.width:(i + 1) * self.width] for i in range(n * per)]
        self.in_tangents = self.out_tangents = None
        if per == 3:
            self.in_tangents, self.values, self.out_tangents = rows[0::3], rows[1::3], rows[2::3]
        else:
            self.values = rows
        self.rotation = self.path == "rotation"

    def key_index(self, t):
        """k with t_k <= t < t_k+1 (t strictly inside the key range)."""
        return bisect.bisect_right(self.times, t) - 1

    def sample(self, t):
        ts, v = self.times, self.values
        if t <= ts[0] or len(ts) == 1:
            out = list(v[0])
        elif t >= ts[-1]:
            out = list(v[-1])
        else:
            k = self.key_index(t)
            h = ts[k + 1] - ts[k]
            s = (t - ts[k]) / h
            if self.interpolation == "STEP":
                out = list(v[k])
            elif self.interpolation == "LINEAR":
                if self.rotation:
                    return slerp(normalize(v[k]), normalize(v[k + 1]), s)
                out = [(1 - s) * a + s * b for a, b in zip(v[k], v[k + 1])]
            else:
                # Appendix C: (2s^3-3s^2+1) v_k + h (s^3-2s^2+s) b_k + (-2s^3+3s^2) v_k+1 + h (s^3-s^2) a_k+1
                s2, s3 = s * s, s * s * s
                h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, h * (s3 - 2 * s2 + s), -2 * s3 + 3 * s2, h * (s3 - s2)
                out = [h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
                       for p0, m0, p1, m1 in zip(v[k], self.out_tangents[k], v[k + 1], self.in_tangents[k + 1])]
        return normalize(out) if self.rotation else out

    def key_dots(self):
        """Dot products of consecutive rotation keys as stored (negative: the next key sits on the
        other hemisphere, so a component-wise player swings the long way round)."""
        return [dot(a, b) for a, b in zip(self.values, self.values[1:])]


class Animation:
    def __init__(self, doc, index):
        a = doc.json["animations"][index]
        self.index = index
        self.name = a.get("name", "")
        self.channels = [Channel(doc, a, i) for i in range(len(a["channels"]))]
        self.start = min(c.times[0] for c in self.channels)
        self.end = max(c.times[-1] for c in self.channels)

    def by_target(self):
        """{(node, path) or ('pointer', pointer): channel}."""
        out = {}
        for c in self.channels:
            out[(c.node, c.path) if c.pointer is None or c.node is not None else ("pointer", c.pointer)] = c
        return out

    def times(self):
        """Every key time of every channel, sorted, once each."""
        return sorted({t for c in self.channels for t in c.times})


class Document:
    def __init__(self, path):
        self.path = path
        with open(path, "rb") as f:
            data = f.read()
        self.bin_chunk = None
        if data[:4] == GLB_MAGIC:
            if len(data) < 20:
                raise GltfError("%s: GLB shorter than its header" % path)
            version, length = struct.unpack_from("<II", data, 4)
            jlen, jtype = struct.unpack_from("<II", data, 12)
            if version != 2 or length != len(data) or jtype != GLB_JSON or 20 + jlen > len(data):
                raise GltfError("%s: GLB header or JSON chunk is wrong" % path)
            self.json = json.loads(data[20:20 + jlen].decode("utf-8"))
            at = 20 + jlen
            if at + 8 <= len(data):
                blen, btype = struct.unpack_from("<II", data, at)
                if btype != GLB_BIN or at + 8 + blen > len(data):
                    raise GltfError("%s: GLB BIN chunk is wrong" % path)
                self.bin_chunk = data[at + 8:at + 8 + blen]
        else:
            self.json = json.loads(data.decode("utf-8"))
        self.folder = os.path.dirname(os.path.abspath(path))
        self.buffers = [self._buffer(i, b) for i, b in enumerate(self.json.get("buffers", []))]
        self._parents = None

    def _uri_bytes(self, uri):
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        with open(os.path.join(self.folder, urllib.parse.unquote(uri)), "rb") as f:
            return f.read()

    def _buffer(self, i, b):
        if "uri" not in b:
            if i != 0 or self.bin_chunk is None:
                raise GltfError("%s: buffers[%d] has no uri and there is no GLB BIN chunk" % (self.path, i))
            return self.bin_chunk
        return self._uri_bytes(b["uri"])

    def view_bytes(self, index):
        v = self.json["bufferViews"][index]
        off = v.get("byteOffset", 0)
        return self.buffers[v["buffer"]][off:off + v["byteLength"]]

    def accessor_raw(self, index):
        """Elements as stored (ints for integer types), sparse substitution applied."""
        a = self.json["accessors"][index]
        n, comps = a["count"], COMPONENTS[a["type"]]
        fmt = "<%d%s" % (comps, FORMATS[a["componentType"]])
        size = struct.calcsize(fmt)
        out = [(0,) * comps] * n
        if "bufferView" in a:
            v = self.json["bufferViews"][a["bufferView"]]
            buf = self.buffers[v["buffer"]]
            stride = v.get("byteStride", size)
            base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
            out = [struct.unpack_from(fmt, buf, base + i * stride) for i in range(n)]
        sp = a.get("sparse")
        if sp:
            iv, vv = sp["indices"], sp["values"]
            ifmt = "<" + FORMATS[iv["componentType"]]
            isize = struct.calcsize(ifmt)
            ib, vb = self.view_bytes(iv["bufferView"]), self.view_bytes(vv["bufferView"])
            for k in range(sp["count"]):
                i = struct.unpack_from(ifmt, ib, iv.get("byteOffset", 0) + k * isize)[0]
                out[i] = struct.unpack_from(fmt, vb, vv.get("byteOffset", 0) + k * size)
        return out

    def accessor(self, index):
        """Elements as lists of floats (normalized integers decoded)."""
        a = self.json["accessors"][index]
        ct = a["componentType"]
        raw = self.accessor_raw(index)
        if a.get("normalized"):
            return [[decode_normalized(ct, c) for c in e] for e in raw]
        return [[float(c) for c in e] for e in raw]

    def image_bytes(self, index):
        """The bytes of images[index], from its bufferView or URI."""
        img = self.json["images"][index]
        if "bufferView" in img:
            return self.view_bytes(img["bufferView"])
        return self._uri_bytes(img["uri"])

    # -- animation and poses ----------------------------------------------------------------------

    def animation(self, index):
        return Animation(self, index)

    def animations(self):
        return [Animation(self, i) for i in range(len(self.json.get("animations", [])))]

    def rest_pose(self, node):
        n = self.json["nodes"][node]
        weights = list(n.get("weights", []))
        if not weights and "mesh" in n:
            m = self.json["meshes"][n["mesh"]]
            targets = max((len(p.get("targets", [])) for p in m.get("primitives", [])), default=0)
            weights = list(m.get("weights", [0.0] * targets))
        return Pose(list(n.get("translation", [0.0, 0.0, 0.0])), list(n.get("rotation", [0.0, 0.0, 0.0, 1.0])),
                    list(n.get("scale", [1.0, 1.0, 1.0])), weights)

    def pose(self, anim, t):
        """{node: Pose} for every node at time t of `anim` (an Animation or index)."""
        if not isinstance(anim, Animation):
            anim = self.animation(anim)
        poses = {i: self.rest_pose(i) for i in range(len(self.json.get("nodes", [])))}
        for c in anim.channels:
            if c.node is None or c.node not in poses or c.path not in ("translation", "rotation", "scale", "weights"):
                continue
            setattr(poses[c.node], c.path, c.sample(t))
        return poses

    def parents(self):
        if self._parents is None:
            self._parents = {}
            for i, n in enumerate(self.json.get("nodes", [])):
                for c in n.get("children", []):
                    self._parents[c] = i
        return self._parents

    def local_matrix(self, node, pose):
        n = self.json["nodes"][node]
        if "matrix" in n and not any(k in n for k in ("translation", "rotation", "scale")):
            return column_major_matrix(n["matrix"])
        return pose.matrix()

    def world_matrices(self, poses):
        """{node: world matrix}: parent world * local, from each root down."""
        parents, out = self.parents(), {}

        def world(i):
            if i not in out:
                local = self.local_matrix(i, poses[i])
                out[i] = mat_mul(world(parents[i]), local) if i in parents else local
            return out[i]

        for i in poses:
            world(i)
        return out

    def world_points(self, anim, t, distance=1.0, nodes=None):
        """{node: [origin, origin + distance * local x, ... y, ... z]} in world space at t: where a
        vertex `distance` from the joint along each local axis would be (the measure ozz and ACL
        use for key reduction)."""
        worlds = self.world_matrices(self.pose(anim, t))
        probes = [(0.0, 0.0, 0.0), (distance, 0.0, 0.0), (0.0, distance, 0.0), (0.0, 0.0, distance)]
        return {i: [transform_point(m, p) for p in probes] for i, m in worlds.items() if nodes is None or i in nodes}
