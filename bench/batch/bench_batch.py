#!/usr/bin/env python3
"""Batch baking: one `gltf-bake bake ... --out-dir DIR -j 2` call over 200 small files, against 200
separate processes one after another, and against `xargs -P2` starting one process per file.

    python3 bench/batch/bench_batch.py --build build [--files 200] [--rounds 3] [--assets DIR]

The inputs are the shared sample assets (GB_SHARED_ASSETS, default ../shared/assets) of at most
--max-kib each that gltf-bake bakes without error, copied round-robin to --files names (a .gltf
next to a copy of its own folder, so its buffers and images resolve). Every way writes GLB
(--out-ext glb), so no two outputs share an image file. The three ways run in alternation,
--rounds times, and the medians are printed with the load average; the outputs of the three
ways are compared byte for byte. It prints figures and asserts nothing."""
import argparse
import filecmp
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def sh(args, **kw):
    return subprocess.run(args, capture_output=True, **kw)


def pick_assets(binary, root, max_kib, scratch):
    found = []
    for folder, _, files in sorted(os.walk(root)):
        for name in sorted(files):
            path = os.path.join(folder, name)
            if not name.endswith((".glb", ".gltf")) or os.path.getsize(path) > max_kib * 1024:
                continue
            if sh([binary, "bake", path, "-o", os.path.join(scratch, "probe.glb"), "-q"]).returncode == 0:
                found.append(path)
    return found


def make_inputs(assets, count, where):
    """count names under where, cycling over assets; each asset's folder copied once beside its copies."""
    inputs = []
    for i in range(count):
        src = assets[i % len(assets)]
        folder = os.path.join(where, "%02d" % (i % len(assets)))
        if not os.path.isdir(folder):
            shutil.copytree(os.path.dirname(src), folder)
        dst = os.path.join(folder, "%03d-%s" % (i, os.path.basename(src)))
        shutil.copyfile(src, dst)
        inputs.append(dst)
    return inputs


def one_call(binary, inputs, out, jobs):
    return [binary, "bake", *inputs, "--out-dir", out, "--out-ext", "glb", "-j", str(jobs), "-q"]


def timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def same_tree(a, b):
    names = sorted(os.listdir(a))
    if names != sorted(os.listdir(b)):
        return False
    match, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
    return not mismatch and not errors


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--files", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--max-kib", type=int, default=600)
    ap.add_argument("--assets", default=os.environ.get(
        "GB_SHARED_ASSETS", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "assets")))
    a = ap.parse_args()
    binary = os.path.abspath(os.path.join(a.build, "gltf-bake"))
    if not os.path.isdir(a.assets):
        sys.exit(f"no shared assets at {a.assets}")
    tmp = tempfile.mkdtemp(prefix="bench_batch_")
    try:
        assets = pick_assets(binary, a.assets, a.max_kib, tmp)
        inputs = make_inputs(assets, a.files, os.path.join(tmp, "in"))
        total = sum(os.path.getsize(p) for p in inputs)
        print(f"{len(inputs)} inputs from {len(assets)} shared assets of at most {a.max_kib} KiB "
              f"({total / 1024:.0f} KiB in the .glb/.gltf files themselves)")

        def out(name):
            d = os.path.join(tmp, name)
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            return d

        def batch(jobs, name):
            d = out(name)
            p = sh(one_call(binary, inputs, d, jobs))
            assert p.returncode == 0, p.stderr.decode()

        def processes():
            d = out("separate")
            for path in inputs:
                name = os.path.splitext(os.path.basename(path))[0] + ".glb"
                p = sh([binary, "bake", path, "-o", os.path.join(d, name), "-q"])
                assert p.returncode == 0, p.stderr.decode()

        def xargs():
            d = out("xargs")
            p = subprocess.run(["xargs", "-0", "-P2", "-n1", binary, "bake", "-q", "--out-ext", "glb", "--out-dir", d],
                               input=b"\0".join(x.encode() for x in inputs), capture_output=True)
            assert p.returncode == 0, p.stderr.decode()

        ways = [("one call, -j 2", lambda: batch(2, "batch2")), ("one call, -j 1", lambda: batch(1, "batch1")),
                (f"{len(inputs)} processes, one after another", processes), (f"xargs -P2, {len(inputs)} processes", xargs)]
        times = {name: [] for name, _ in ways}
        for _ in range(a.rounds):
            for name, fn in ways:
                times[name].append(timed(fn))
        print(f"load average before the last round: {os.getloadavg()[0]:.1f} (cores {os.cpu_count()})")
        base = statistics.median(times[ways[0][0]])
        for name, _ in ways:
            m = statistics.median(times[name])
            print(f"  {name:40s} median {m:7.3f} s  ({m / len(inputs) * 1000:6.2f} ms per file, {m / base:5.2f}x the -j 2 call)"
                  f"  rounds: {', '.join('%.3f' % t for t in times[name])}")
        ref = os.path.join(tmp, "batch2")
        for name in ("batch1", "separate", "xargs"):
            print(f"  outputs of {name:8s} byte-identical to the -j 2 call's: {same_tree(ref, os.path.join(tmp, name))}")
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
