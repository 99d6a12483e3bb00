#!/usr/bin/env python3
"""Seed corpus for the fuzz targets, made from the project's own generator output
(gltf-bake-gen --out DIR): every .glb as it is, every .gltf made self-contained (external buffers
and images become data URIs, since a fuzz input is one file), valid and malformed alike.

  make_corpus.py GEN_OUT_DIR CORPUS_DIR

writes CORPUS_DIR/<target>/<name> for inspect and render (the file itself), bake (4 option bytes
first, see fuzz_bake.cpp) and sample (2 option bytes first, see fuzz_sample.cpp). Each file gets the
default options and two more sets picked from a hash of its name, so runs are repeatable. Files
larger than MAX_SIZE are left out: the fuzzer's time goes to many small inputs. load (the fast
in-process loader target) gets the files up to LOAD_MAX_SIZE, its -max_len; interp gets curves
written here, every mode it takes on vectors and rotations, with and without tangents and loops (the
layout of fuzz_interp.cpp)."""
import base64
import hashlib
import json
import os
import sys

MAX_SIZE = 96 * 1024
LOAD_MAX_SIZE = 16 * 1024
MODES = 8  # the modes of fuzz_interp.cpp


def inline(path):
    """A .gltf's text with every external buffer and image as a data URI, or None when a file it
    names is missing (the malformed cases that point outside their folder)."""
    with open(path, "rb") as f:
        text = f.read()
    try:
        doc = json.loads(text)
    except ValueError:
        return text  # malformed JSON is a seed as it is
    if not isinstance(doc, dict):
        return text
    folder = os.path.dirname(path)
    for key, mime in (("buffers", "application/octet-stream"), ("images", None)):
        for item in doc.get(key, []) if isinstance(doc.get(key), list) else []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if not isinstance(uri, str) or uri.startswith("data:"):
                continue
            target = os.path.normpath(os.path.join(folder, uri))
            if not target.startswith(os.path.normpath(folder) + os.sep) or not os.path.isfile(target):
                continue  # a URI that leaves the folder stays as the malformed case it is
            with open(target, "rb") as f:
                data = f.read()
            kind = mime or item.get("mimeType") or ("image/png" if uri.endswith(".png") else "image/jpeg")
            item["uri"] = "data:%s;base64,%s" % (kind, base64.b64encode(data).decode())
    return json.dumps(doc, separators=(",", ":")).encode()


def option_sets(name, width):
    digest = hashlib.sha256(name.encode()).digest()
    return [bytes(width), digest[:width], digest[width:2 * width]]


def interp_seeds():
    """fuzz_interp inputs: 8 choice bytes, then keys of 1-byte time steps and 1-byte values."""
    seeds = {}
    for mode in range(MODES):
        for flags in (0b0000_0110, 0b0000_0001, 0b0001_0001, 0b1000_0001, 0b1000_0110, 0b0001_0000):
            rotation, tangents, width = flags & 1, flags & 16, 4 if flags & 1 else 1 + ((flags >> 1) & 7)
            choices = bytes([mode, flags, 128, 128, 128, 255, 0, 0])
            keys = b""
            for k in range(6):
                keys += bytes([16 if k == 0 else 63])
                # a unit quaternion turning about z for rotations (x y z w), a ramp for vectors
                vals = [128, 128, 128 + 8 * k, 128 + 32 - 8 * k] if rotation else [128 + 16 * k + 4 * i for i in range(width)]
                keys += bytes(vals)
                if tangents:
                    keys += bytes([128 + 4 * k] * width * 2)
            seeds["m%d_f%02x" % (mode, flags)] = choices + keys
    return seeds


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, out = sys.argv[1], sys.argv[2]
    files = []
    for root, _, names in os.walk(src):
        for n in sorted(names):
            p = os.path.join(root, n)
            if n.endswith(".glb"):
                with open(p, "rb") as f:
                    files.append((os.path.relpath(p, src), f.read()))
            elif n.endswith(".gltf"):
                data = inline(p)
                if data is not None:
                    files.append((os.path.relpath(p, src), data))
    files = [(n, d) for n, d in sorted(files) if len(d) <= MAX_SIZE]
    for target in ("inspect", "render", "bake", "sample", "load", "interp"):
        os.makedirs(os.path.join(out, target), exist_ok=True)
    for name, data in files:
        flat = name.replace(os.sep, "_")
        for target in ("inspect", "render") + (("load",) if len(data) <= LOAD_MAX_SIZE else ()):
            with open(os.path.join(out, target, flat), "wb") as f:
                f.write(data)
        for target, width in (("bake", 4), ("sample", 2)):
            for i, opts in enumerate(option_sets(flat, width)):
                with open(os.path.join(out, target, "%s.%d" % (flat, i)), "wb") as f:
                    f.write(opts + data)
    for name, data in interp_seeds().items():
        with open(os.path.join(out, "interp", name), "wb") as f:
            f.write(data)
    print("make_corpus: %d files from %s, %d inputs in %s" % (len(files), src, sum(len(fs) for _, _, fs in os.walk(out)), out))


if __name__ == "__main__":
    main()
