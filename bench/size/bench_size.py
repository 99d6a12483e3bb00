#!/usr/bin/env python3
"""Animation bytes, side by side (issue 11): for each shared asset (and, with --bench, the
generator's benchmark GLB), the bytes of animation data in the source and in the output of

  bake --fps 30 | bake --fps 30 --max-error 0.01% | the same with --compress meshopt |
  gltfpack -af 30 | gltfpack -af 30 -cc

"Animation bytes" are what the animation samplers' accessors take in the file: for an
uncompressed bufferView, each distinct accessor's count x element size; for an
EXT_meshopt_compression view, its compressed byteLength. A tool that is missing or fails on an
asset gets "-"; one that writes no animation where the source has some (gltfpack drops
KHR_animation_pointer channels) gets "0*". Totals are over the assets every tool handled. Prints
figures only; asserts nothing.

  bench/size/bench_size.py --build build [--assets ../shared/assets] [--bench] [--keep] [--split]

--split adds, per asset, where the bytes of the `--max-error 0.01%` output go: key times, and
values per target path (T, R, S, W, pointer P), uncompressed.
"""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

EXT = "EXT_meshopt_compression"
SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def read_json(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        length = struct.unpack_from("<I", data, 12)[0]
        return json.loads(data[20:20 + length])
    return json.loads(data)


def animation_bytes(path):
    doc = read_json(path)
    accessors = set()
    for a in doc.get("animations", []):
        for s in a.get("samplers", []):
            accessors.update((s["input"], s["output"]))
    by_view, loose = {}, 0
    for i in accessors:
        acc = doc["accessors"][i]
        size = acc["count"] * WIDTH[acc["type"]] * SIZES[acc["componentType"]]
        if "bufferView" in acc:
            by_view.setdefault(acc["bufferView"], []).append(size)
        else:
            loose += size
    total = loose
    for v, sizes in by_view.items():
        ext = doc["bufferViews"][v].get("extensions", {}).get(EXT)
        total += ext["byteLength"] if ext else sum(sizes)
    return total


def animation_split(path):
    """Uncompressed bytes of the distinct animation accessors: key times, and values by target path."""
    doc = read_json(path)
    out, seen = {}, set()
    for a in doc.get("animations", []):
        for ch in a["channels"]:
            s = a["samplers"][ch["sampler"]]
            for key, i in (("times", s["input"]), (ch["target"].get("path", "?")[:1].upper(), s["output"])):
                if i in seen:
                    continue
                seen.add(i)
                acc = doc["accessors"][i]
                out[key] = out.get(key, 0) + acc["count"] * WIDTH[acc["type"]] * SIZES[acc["componentType"]]
    return out


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, timeout=1800)
    return p.returncode == 0, p.stderr.decode("utf-8", "replace").strip().splitlines()[-1:] if p.returncode else []


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build directory holding gltf-bake and gltf-bake-gen")
    ap.add_argument("--assets", default=os.environ.get("GB_SHARED_ASSETS", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "assets")))
    ap.add_argument("--bench", action="store_true", help="also the generator's ~45 MiB benchmark GLB (slow)")
    ap.add_argument("--gltfpack", default=shutil.which("gltfpack"))
    ap.add_argument("--keep", action="store_true", help="keep the outputs")
    ap.add_argument("--split", action="store_true", help="per asset, times and values per path of the --max-error output")
    args = ap.parse_args()

    bake = os.path.join(args.build, "gltf-bake")
    work = tempfile.mkdtemp(prefix="gb_size_")
    sources = []
    if os.path.isdir(args.assets):
        for root, _, files in sorted(os.walk(args.assets)):
            for name in sorted(files):
                if name.endswith((".gltf", ".glb")) and "glTF-Draco" not in root:  # Draco variants: same animation
                    sources.append(os.path.join(root, name))
    if args.bench:
        src = os.path.join(work, "bench.glb")
        subprocess.run([os.path.join(args.build, "gltf-bake-gen"), "--bench", src], check=True)
        sources.append(src)
    if not sources:
        sys.exit("no assets (--assets folder %s is absent)" % args.assets)

    columns = [("source", None),
               ("bake --fps 30", [bake, "bake", "{src}", "-o", "{out}", "-q", "--fps", "30"]),
               ("--max-error 0.01%", [bake, "bake", "{src}", "-o", "{out}", "-q", "--fps", "30", "--max-error", "0.01%"]),
               ("... --compress meshopt", [bake, "bake", "{src}", "-o", "{out}", "-q", "--fps", "30", "--max-error", "0.01%",
                                           "--compress", "meshopt"]),
               ("--quantize 16 --compress meshopt", [bake, "bake", "{src}", "-o", "{out}", "-q", "--fps", "30", "--max-error",
                                                     "0.01%", "--quantize", "16", "--compress", "meshopt"])]
    if args.gltfpack:
        columns += [("gltfpack -af 30", [args.gltfpack, "-i", "{src}", "-o", "{out}", "-af", "30"]),
                    ("gltfpack -af 30 -cc", [args.gltfpack, "-i", "{src}", "-o", "{out}", "-af", "30", "-cc"])]
    rows, failures, splits = [], [], []
    for i, src in enumerate(sources):
        row = []
        for c, (label, cmd) in enumerate(columns):
            if cmd is None:
                row.append(animation_bytes(src))
                continue
            out = os.path.join(work, "%d_%d.glb" % (i, c))
            ok, why = run([a.format(src=src, out=out) for a in cmd])
            row.append(animation_bytes(out) if ok else None)
            if ok and args.split and label == "--max-error 0.01%":
                splits.append((src, animation_split(out)))
            if ok and row[-1] == 0 and row[0] > 0:
                row[-1] = "0*"
            if not ok:
                failures.append("%s: %s: %s" % (os.path.relpath(src, args.assets) if src.startswith(args.assets) else src, label,
                                                 " ".join(why)))
        rows.append((os.path.relpath(src, args.assets) if src.startswith(args.assets) else "benchmark GLB (gltf-bake-gen --bench)", row))

    widths = [max(len(label), 9) for label, _ in columns]
    name_width = max(len(n) for n, _ in rows)
    print("| %-*s | %s |" % (name_width, "asset", " | ".join("%*s" % (w, l) for w, (l, _) in zip(widths, columns))))
    print("| %s | %s |" % ("-" * name_width, " | ".join("-" * (w - 1) + ":" for w in widths)))
    for name, row in rows:
        print("| %-*s | %s |" % (name_width, name, " | ".join("%*s" % (w, "-" if v is None else v) for w, v in zip(widths, row))))
    complete = [row for _, row in rows if all(isinstance(v, int) for v in row)]
    totals = [sum(r[c] for r in complete) for c in range(len(columns))]
    print("| %-*s | %s |" % (name_width, "total (%d assets all handle)" % len(complete),
                             " | ".join("%*d" % (w, t) for w, t in zip(widths, totals))))
    print("| %-*s | %s |" % (name_width, "ratio to bake --fps 30", " | ".join("%*.2f" % (w, t / totals[1]) for w, t in zip(widths, totals))))
    print("0*: the tool wrote no animation data where the source has some (left out of the totals)")
    if not args.gltfpack:
        print("gltfpack: not installed (no gltfpack columns)")
    for f in failures:
        print("failed:", f)
    for src, split in splits:
        name = os.path.relpath(src, args.assets) if src.startswith(args.assets) else src
        print("split %s: %s" % (name, ", ".join("%s %d" % kv for kv in sorted(split.items()))))
    if args.keep:
        print("outputs kept in", work)
    else:
        shutil.rmtree(work, True)


if __name__ == "__main__":
    main()
