"""Fuzz findings and memory bounds, checked against the normal (GCC) binary.

Regressions: every tests/fuzz/regressions/<target>/<name>.json holds the command lines a fuzz target
ran on <name>.gltf or <name>.glb when it crashed (tests/fuzz/README.md). Each is replayed here: a
documented exit code (0, 1, 2; for diff 1 means "they differ"), never a signal, and a failure
explained by gltf-bake's own one-line message, never an internal error.

Memory: inputs that claim far more than they hold (2^31 keys, 2^31 vertices, a 4 GiB buffer, JSON
nested or widened past reason, thousands of accessors over the same bytes) are made here, and every
command must answer within the project's bound: peak resident memory at most 64 MiB plus 8 times
the input's size (ru_maxrss from wait4), and a clear line."""
import base64
import json
import os
import shutil
import signal
import struct
import subprocess
import tempfile
import unittest

from gbtest import BIN, SOURCE

FUZZ = os.path.join(SOURCE, "tests", "fuzz")
TIME = shutil.which("time", path="/usr/bin:/bin") or "/usr/bin/time"  # GNU time (scripts/setup.sh)
MIB = 1 << 20
# render's bound sits on top of what OSMesa and llvmpipe take themselves: 85 MiB peak for a 1 KiB
# file and a 64x70 sheet here (tests/fuzz/ref.gltf), so render may take this much more.
MESA = 128 * MIB


def run_measured(args, timeout=120):
    """Runs gltf-bake under GNU time; returns (exit code or -signal, stderr text, peak RSS in bytes).
    Not os.wait4 from here: Linux keeps a child's high-water mark from before its exec, which would
    be this Python's own size; time's is a few hundred KiB."""
    with tempfile.TemporaryDirectory() as d:
        peak_file = os.path.join(d, "peak")
        with open(os.path.join(d, "err"), "w+b") as err:
            # Its own process group, so that a timeout ends gltf-bake too, not only time.
            p = subprocess.Popen([TIME, "-f", "%M", "-o", peak_file, BIN, *args], stdin=subprocess.DEVNULL,
                                 stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
            try:
                p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
                raise
            err.seek(0)
            text = err.read().decode("utf-8", "replace")
        with open(peak_file) as f:
            lines = f.read().split()
    # GNU time writes "Command terminated by signal N" before the figure when the child was killed.
    rc = p.returncode
    if "signal" in lines:
        rc = -int(lines[lines.index("signal") + 1])
    return rc, text, int(lines[-1]) * 1024


def internal_error(err, path):
    """cli prints an internal error as "gltf-bake: [FILE: ]internal error...": the words anywhere
    else may be the input's own, quoted by a message (a JSON syntax error shows where it stopped)."""
    for l in err.splitlines():
        if not l.startswith("gltf-bake: "):
            continue
        l = l[len("gltf-bake: "):]
        if l.startswith(path + ": "):
            l = l[len(path) + 2:]
        if l.startswith("internal error"):
            return True
    return False


def check_outcome(test, args, rc, err, path=""):
    line = " ".join(args)
    test.assertGreaterEqual(rc, 0, f"gltf-bake {line}: killed by signal {-rc}\n{err}")
    test.assertIn(rc, (0, 1, 2), f"gltf-bake {line}: exit {rc}\n{err}")
    test.assertFalse(internal_error(err, path), f"gltf-bake {line}: {err}")
    if rc == 0 or (args[0] == "diff" and rc == 1):
        return
    lines = [l for l in err.strip().splitlines() if not l.startswith("gltf-bake: warning:")]
    test.assertEqual(len(lines), 1, f"gltf-bake {line}: want one line on stderr\n{err}")
    test.assertTrue(lines[0].startswith("gltf-bake: "), f"gltf-bake {line}: {lines[0]}")


def regressions():
    root = os.path.join(FUZZ, "regressions")
    found = []
    for target in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        folder = os.path.join(root, target)
        for name in sorted(os.listdir(folder)):
            if name.endswith(".json"):
                found.append((target, os.path.join(folder, name)))
    return found


class Regressions(unittest.TestCase):
    def test_every_regression_replays_cleanly(self):
        cases = regressions()
        for target, spec_path in cases:
            with open(spec_path) as f:
                spec = json.load(f)
            stem = spec_path[:-len(".json")]
            src = stem + os.path.splitext(spec["input"])[1]
            with self.subTest(case=os.path.relpath(stem, FUZZ)), tempfile.TemporaryDirectory() as d:
                shutil.copy(src, os.path.join(d, spec["input"]))
                shutil.copy(os.path.join(FUZZ, "ref.gltf"), os.path.join(d, "ref.gltf"))
                paths = {"{in}": os.path.join(d, spec["input"]), "{dir}": d, "{ref}": os.path.join(d, "ref.gltf")}
                for command in spec["commands"]:
                    args = []
                    for a in command:
                        for k, v in paths.items():
                            a = a.replace(k, v)
                        args.append(a)
                    rc, err, peak = run_measured(args)
                    check_outcome(self, args, rc, err, paths["{in}"])
                    size = os.path.getsize(paths["{in}"])
                    bound = 64 * MIB + 8 * size + (MESA if command[0] == "render" else 0)
                    self.assertLessEqual(peak, bound, f"gltf-bake {' '.join(args)}: {peak >> 20} MiB")


# ----------------------------------------------------------------------------------------------
# Inputs that claim more than they hold, written here byte by byte so that what they claim is plain.

def data_uri(raw):
    return "data:application/octet-stream;base64," + base64.b64encode(raw).decode()


def animated(accessors, views, raw, channels=None, samplers=None, extra=None):
    """A one-node document with one animation over the given accessors (0: times, 1: values)."""
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "n"}],
        "buffers": [{"byteLength": len(raw), "uri": data_uri(raw)}],
        "bufferViews": views,
        "accessors": accessors,
        "animations": [{
            "samplers": samplers or [{"input": 0, "output": 1, "interpolation": "LINEAR"}],
            "channels": channels or [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
        }],
    }
    doc.update(extra or {})
    return json.dumps(doc).encode()


def two_keys():
    raw = struct.pack("<2f", 0, 1) + struct.pack("<6f", 0, 0, 0, 1, 1, 1)
    views = [{"buffer": 0, "byteLength": 8}, {"buffer": 0, "byteOffset": 8, "byteLength": 24}]
    return raw, views


def claims_2_31_keys():
    raw, views = two_keys()
    acc = [{"bufferView": 0, "componentType": 5126, "count": 2**31 - 1, "type": "SCALAR", "min": [0], "max": [1]},
           {"bufferView": 1, "componentType": 5126, "count": 2**31 - 1, "type": "VEC3"}]
    return animated(acc, views, raw)


def claims_2_31_sparse_keys():
    # No bufferView: the values are zeros plus one sparse substitution, so no bytes back the count.
    raw, views = two_keys()
    sparse = {"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 1}}
    acc = [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
           {"componentType": 5126, "count": 2**31 - 1, "type": "VEC3", "sparse": sparse}]
    return animated(acc, views, raw)


def claims_2_31_vertices():
    raw, views = two_keys()
    sparse = {"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 1}}
    acc = [{"componentType": 5126, "count": 2**31 - 1, "type": "VEC3", "sparse": sparse, "min": [0, 0, 0], "max": [1, 1, 1]}]
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "buffers": [{"byteLength": len(raw), "uri": data_uri(raw)}], "bufferViews": views, "accessors": acc}
    return json.dumps(doc).encode()


def claims_4_gib_buffer():
    raw, views = two_keys()
    acc = [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
           {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}]
    doc = json.loads(animated(acc, views, raw))
    doc["buffers"][0]["byteLength"] = 2**32
    return json.dumps(doc).encode()


def glb_claims_4_gib_chunk():
    text = json.dumps({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 2**32 - 16}]}).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", 2**32 - 16, b"BIN\0") + bytes(16)
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def nested(depth):
    return b'{"asset":{"version":"2.0"},"extras":' + b"[" * depth + b"]" * depth + b"}"


def wide_object(keys):
    members = ",".join('"k%d":0' % i for i in range(keys))
    return ('{"asset":{"version":"2.0"},"extras":{%s}}' % members).encode()


def empty_arrays(count):
    return b'{"asset":{"version":"2.0"},"extras":[' + b",".join([b"[]"] * count) + b"]}"


def aliased_accessors(channels):
    # One 64 KiB run of keys, and `channels` channels whose accessors all cover the whole of it.
    keys = 4096
    raw = struct.pack("<%df" % keys, *[i / 30 for i in range(keys)]) + bytes(12 * keys)
    views = [{"buffer": 0, "byteLength": 4 * keys}, {"buffer": 0, "byteOffset": 4 * keys, "byteLength": 12 * keys}]
    acc = [{"bufferView": 0, "componentType": 5126, "count": keys, "type": "SCALAR", "min": [0], "max": [(keys - 1) / 30]},
           {"bufferView": 1, "componentType": 5126, "count": keys, "type": "VEC3"}]
    nodes = [{"name": "n%d" % i} for i in range(channels)]
    chans = [{"sampler": 0, "target": {"node": i, "path": "translation"}} for i in range(channels)]
    doc = json.loads(animated(acc, views, raw, channels=chans))
    doc["nodes"] = nodes
    doc["scenes"] = [{"nodes": list(range(channels))}]
    return json.dumps(doc).encode()


CLAIMS = {
    "2^31 keys": claims_2_31_keys,
    "2^31 keys, sparse": claims_2_31_sparse_keys,
    "2^31 vertices": claims_2_31_vertices,
    "4 GiB buffer": claims_4_gib_buffer,
    "4 GiB GLB chunk": glb_claims_4_gib_chunk,
    "nested 100k": lambda: nested(100_000),
    "nested 1M": lambda: nested(1_000_000),
    "100k keys in one object": lambda: wide_object(100_000),
    "1M empty arrays": lambda: empty_arrays(1_000_000),
    "20k channels on one accessor pair": lambda: aliased_accessors(20_000),
}

# What each claim must end in: (exit code, pieces of which the message has one, the commands that
# read the claimed part); None: any clean outcome within the bound. diff's error exit is 2.
ALL = ("inspect", "sample", "bake", "diff")
EXPECT = {
    "2^31 keys": (1, ["elements need"], ALL),
    "2^31 keys, sparse": (1, ["implausibly large", "has 2147483647 elements"], ALL),
    "2^31 vertices": (1, ["implausibly large"], ("inspect",)),  # only inspect reads meshes
    "4 GiB buffer": (1, ["byteLength 4294967296 but only"], ALL),
    "4 GiB GLB chunk": (1, ["runs past the end of the file"], ALL),
    "nested 100k": (1, ["JSON: nests deeper than 512 levels"], ALL),
    "nested 1M": (1, ["JSON: nests deeper than 512 levels"], ALL),
    "100k keys in one object": None,
    "1M empty arrays": (1, ["JSON: the document would take more than"], ALL),
    "20k channels on one accessor pair": (1, ["its accessors read the same data over and over", "past the memory bound for a file"], ALL),
}


def commands(path, d):
    return [["inspect", path], ["inspect", "--json", path], ["sample", path, "--times", "0,1"],
            ["bake", path, "-o", os.path.join(d, "out.glb"), "-q"], ["diff", os.path.join(FUZZ, "ref.gltf"), path]]


class MemoryBounds(unittest.TestCase):
    def test_claims_stay_within_64_mib_plus_8x(self):
        for name, make in CLAIMS.items():
            data = make()
            ext = ".glb" if data[:4] == b"glTF" else ".gltf"
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "claim" + ext)
                with open(path, "wb") as f:
                    f.write(data)
                bound = 64 * MIB + 8 * len(data)
                for args in commands(path, d):
                    with self.subTest(claim=name, command=args[0] + (" --json" if "--json" in args else "")):
                        rc, err, peak = run_measured(args)
                        check_outcome(self, args, rc, err, path)
                        self.assertLessEqual(peak, bound, f"{name}: {' '.join(args)} peaked at {peak / MIB:.1f} MiB, "
                                                          f"bound {bound / MIB:.1f} MiB\n{err}")
                        want = EXPECT[name]
                        if want and args[0] in want[2]:
                            self.assertEqual(rc, 2 if args[0] == "diff" else want[0], err)
                            self.assertTrue(any(piece in err for piece in want[1]), err)
                            self.assertIn(path, err)


class InternalErrorLine(unittest.TestCase):
    """The check above tells cli's internal-error line from the same words quoted from an input."""

    def test_lines(self):
        self.assertTrue(internal_error("gltf-bake: internal error: vector::_M_range_check\n", "/t/in.gltf"))
        self.assertTrue(internal_error("gltf-bake: warning: x\ngltf-bake: /t/in.gltf: internal error: boom\n", "/t/in.gltf"))
        # bake's fuzzer found this: a JSON syntax error quoting the input's "internal error" text.
        quoted = ("gltf-bake: /t/in.gltf: JSON line 1 column 440: syntax error while parsing object separator - "
                  "invalid literal; last read: '\"tinternal error:0,\"p'; expected ':'\n")
        self.assertFalse(internal_error(quoted, "/t/in.gltf"))
        self.assertFalse(internal_error("gltf-bake: /t/in.gltf: animations[0] \"internal error\": no channels\n", "/t/in.gltf"))


if __name__ == "__main__":
    unittest.main()
