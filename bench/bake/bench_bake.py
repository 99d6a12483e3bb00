#!/usr/bin/env python3
"""End-to-end benchmark: gltf-bake bake --fps 30 against gltfpack -af 30 on the animation-heavy GLB
of the project's generator (about 100 nodes x T/R/S x 12,000 LINEAR keys at 120 fps, ~45 MiB).

Runs the two tools alternately (so machine noise hits both alike), reports the median wall time
of each, their ratio, and each one's peak resident memory (from wait4's rusage, like
/usr/bin/time -v's "Maximum resident set size"), plus the input size for the 1.5x memory goal.
Prints figures only; it asserts nothing.

  bench/bake/bench_bake.py --build build [--runs 7] [--file /tmp/gb_bench.glb] [--keep]
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def measure(cmd):
    """Wall seconds and peak RSS (KiB) of one run of cmd."""
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    err = p.stderr.read().decode("utf-8", "replace")
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), err))
    return wall, usage.ru_maxrss


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build directory holding gltf-bake and gltf-bake-gen")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--file", help="benchmark GLB (made with gltf-bake-gen --bench when missing)")
    ap.add_argument("--fps", default="30")
    ap.add_argument("--gltfpack", default=shutil.which("gltfpack") or "gltfpack")
    ap.add_argument("--keep", action="store_true", help="keep the outputs")
    args = ap.parse_args()

    bake = os.path.join(args.build, "gltf-bake")
    gen = os.path.join(args.build, "gltf-bake-gen")
    work = tempfile.mkdtemp(prefix="gb_bench_")
    src = args.file or os.path.join(work, "bench.glb")
    if not os.path.exists(src):
        subprocess.run([gen, "--bench", src], check=True)
    size = os.path.getsize(src)
    out_bake = os.path.join(work, "bake.glb")
    out_pack = os.path.join(work, "gltfpack.glb")
    have_pack = shutil.which(args.gltfpack) is not None

    bake_cmd = [bake, "bake", src, "-o", out_bake, "--fps", args.fps, "-q"]
    pack_cmd = [args.gltfpack, "-i", src, "-o", out_pack, "-af", args.fps]
    # One warm-up each: the input is in the page cache for every measured run.
    measure(bake_cmd)
    if have_pack:
        measure(pack_cmd)
    b_wall, b_rss, p_wall, p_rss = [], [], [], []
    for _ in range(args.runs):
        w, r = measure(bake_cmd)
        b_wall.append(w)
        b_rss.append(r)
        if have_pack:
            w, r = measure(pack_cmd)
            p_wall.append(w)
            p_rss.append(r)

    mib = 1024.0
    print("input            %s: %.1f MiB" % (src, size / 1048576.0))
    print("gltf-bake bake   median %.3f s (min %.3f)  peak RSS %.1f MiB = %.2fx input  output %.1f MiB"
          % (statistics.median(b_wall), min(b_wall), max(b_rss) / mib, max(b_rss) * 1024.0 / size,
             os.path.getsize(out_bake) / 1048576.0))
    if have_pack:
        print("gltfpack -af %s  median %.3f s (min %.3f)  peak RSS %.1f MiB = %.2fx input  output %.1f MiB"
              % (args.fps, statistics.median(p_wall), min(p_wall), max(p_rss) / mib, max(p_rss) * 1024.0 / size,
                 os.path.getsize(out_pack) / 1048576.0))
        print("ratio            gltf-bake / gltfpack wall = %.2f (goal <= 0.40), peak RSS goal <= 1.50x input"
              % (statistics.median(b_wall) / statistics.median(p_wall)))
    else:
        print("gltfpack not found: only gltf-bake measured")
    if args.keep:
        print("outputs kept in", work)
    else:
        shutil.rmtree(work, True)


if __name__ == "__main__":
    main()
