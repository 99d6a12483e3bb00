#!/usr/bin/env python3
"""End-to-end benchmark of `gltf-bake bake --fps 30` on the generator's animation-heavy GLB (100
nodes x T/R/S x 12,000 LINEAR keys at 120 fps, ~45 MiB): every curve mode side by side in one run,
each with and without --report, against `cp` of the input (and gltfpack -af 30 when installed).

The commands run in alternation, N rounds (so machine noise hits all alike, each round in a
rotated order), after one warm-up each (the input sits in the page cache). Per row: the median
wall time, its ratio to the faithful bake (auto, no --report), the instructions the process
executes in user space (valgrind --tool=callgrind, deterministic; the kernel's share, page
faults, write and fsync, is not in it, and `cp` is mostly kernel), peak resident memory, and the
issue's target with PASS or MISS (a row "cp, then sync" shows what making the copy durable costs,
as the bake does with fsync before its rename; the row "faithful --no-sync" is the bake without
that wait, as cp):
  faithful               <= 1.0 x cp  (and so faithful --no-sync)
  every other mode       <= 2.0 x faithful
  any mode with --report <= 3.0 x faithful
The wall table is printed first; with instructions a second table follows (valgrind runs each
command once more, minutes per row on a busy machine). Prints figures and the load average;
asserts nothing.

  bench/bake/bench_bake.py --build build [--runs 9] [--file /tmp/gb_bench.glb] [--no-instructions]
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

MODES = [
    ("faithful (auto)", []),
    ("--rotation slerp", ["--rotation", "slerp"]),
    ("--interp catmull-rom", ["--interp", "catmull-rom"]),
    ("--rotation euler", ["--rotation", "euler"]),
    ("--rotation bezier-sphere", ["--rotation", "bezier-sphere"]),
]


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


def instructions(cmd, work):
    """User-space instructions of one run, from callgrind's total (None without valgrind)."""
    out = os.path.join(work, "callgrind.out")
    p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, *cmd],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    m = re.search(r"Collected\s*:\s*(\d+)", p.stderr)
    if p.returncode != 0 or not m:
        return None
    return int(m.group(1))


def fmt_count(n):
    return "-" if n is None else "%.0fM" % (n / 1e6)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build directory holding gltf-bake and gltf-bake-gen")
    ap.add_argument("--runs", type=int, default=9, help="rounds of alternating runs (the median is printed)")
    ap.add_argument("--file", help="benchmark GLB (made with gltf-bake-gen --bench when missing)")
    ap.add_argument("--fps", default="30")
    ap.add_argument("--modes", help="comma-separated row numbers of the modes to run (default all)")
    ap.add_argument("--no-report-rows", action="store_true", help="leave out the --report rows")
    ap.add_argument("--no-instructions", action="store_true", help="skip the callgrind counts")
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
    have_valgrind = not args.no_instructions and shutil.which("valgrind") is not None

    # (label, command, kind): kind "faithful", "mode", "report", "cp", "other"
    rows = []
    modes = MODES
    if args.modes:
        keep = {int(i) for i in args.modes.split(",")}
        modes = [m for i, m in enumerate(MODES) if i == 0 or i in keep]
    for i, (label, opts) in enumerate(modes):
        out = os.path.join(work, "out%d.glb" % i)
        cmd = [bake, "bake", src, "-o", out, "--fps", args.fps, "-q", *opts]
        rows.append((label, cmd, "faithful" if i == 0 else "mode"))
        if not args.no_report_rows:
            rep = os.path.join(work, "report%d.json" % i)
            rows.append((label + " --report", cmd + ["--report", rep], "report"))
    # The same bake without waiting for the disk before the rename: what cp does.
    rows.insert(1, (MODES[0][0] + " --no-sync", [bake, "bake", src, "-o", os.path.join(work, "nosync.glb"), "--fps", args.fps,
                                                 "-q", "--no-sync"], "faithful-nosync"))
    rows.append(("cp of the input", ["cp", src, os.path.join(work, "copy.glb")], "cp"))
    # The bake makes its output durable before renaming it into place (fsync); cp does not.
    synced = os.path.join(work, "copy-synced.glb")
    rows.append(("cp, then sync of the copy", ["sh", "-c", 'cp "$0" "$1" && sync "$1"', src, synced], "info"))
    if shutil.which(args.gltfpack):
        rows.append(("gltfpack -af " + args.fps, [args.gltfpack, "-i", src, "-o", os.path.join(work, "pack.glb"),
                                                  "-af", args.fps], "other"))

    for _, cmd, _ in rows:  # warm-up: page cache, dynamic loader
        measure(cmd)
    walls = [[] for _ in rows]
    rss = [0] * len(rows)
    for r in range(args.runs):
        order = list(range(len(rows)))
        order = order[r % len(order):] + order[:r % len(order)]
        for i in order:
            w, m = measure(rows[i][1])
            walls[i].append(w)
            rss[i] = max(rss[i], m)
    med = [statistics.median(w) for w in walls]
    print_table(rows, walls, med, rss, [None] * len(rows), src, size, args.runs)
    if have_valgrind:  # slow (minutes per row under valgrind): the wall figures come first
        counts = [instructions(cmd, work) if kind not in ("cp", "info") else None for _, cmd, kind in rows]
        print()
        print_table(rows, walls, med, rss, counts, src, size, args.runs)
    else:
        print("instructions: not counted (--no-instructions or no valgrind)")
    if args.keep:
        print("outputs kept in", work)
    else:
        shutil.rmtree(work, True)


def print_table(rows, walls, med, rss, counts, src, size, runs):
    faithful = med[0]
    cp = med[[k for _, _, k in rows].index("cp")]
    print("input %s: %.1f MiB; %d alternating rounds; load average %s" %
          (src, size / 1048576.0, runs, " ".join("%.2f" % x for x in os.getloadavg())))
    print("| mode | wall median | min | x faithful | instructions | x faithful | peak RSS | target | |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for i, (label, _, kind) in enumerate(rows):
        ratio = med[i] / faithful
        iratio = "-" if counts[i] is None or counts[0] is None else "%.2f" % (counts[i] / counts[0])
        if kind in ("faithful", "faithful-nosync"):
            target, ok = "<= 1.0 x cp (%.2f x)" % (med[i] / cp), med[i] <= cp
        elif kind == "mode":
            target, ok = "<= 2.0 x faithful", ratio <= 2.0
        elif kind == "report":
            target, ok = "<= 3.0 x faithful", ratio <= 3.0
        else:
            target, ok = "", None
        verdict = "" if ok is None else ("PASS" if ok else "MISS")
        print("| %s | %.3f s | %.3f s | %.2f | %s | %s | %.0f MiB | %s | %s |" %
              (label, med[i], min(walls[i]), ratio, fmt_count(counts[i]), iratio, rss[i] / 1024.0, target, verdict))
    print("faithful bake: peak RSS %.2f x input (goal <= 1.50 x)" % (rss[0] * 1024.0 / size))
    kinds = [k for _, _, k in rows]
    if "other" in kinds:
        print("gltf-bake / gltfpack wall = %.2f (goal <= 0.40)" % (faithful / med[kinds.index("other")]))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
