"""Playback of gltf-bake's outputs, checked by clients gltf-bake did not write (issue 10).

Every curve mode x output (linear, step, cubicspline) x quantize (none, 16, 8) is baked on the
generator's playback/ assets: rotation keys that flip hemisphere, spins of 150-200 degrees per
key, closed loops that turn a whole turn (--loop auto and on), open tracks looped by
--loop-period, and trims (--range). Each written file (baked without --report, as a user gets it)
is then played two ways, at its frames and between them:
  - by tests/cli/gltf_eval.py, the glTF 2.0 rules (Appendix C) written here from the spec;
  - by three.js (tools/threejs/play.mjs: GLTFLoader + AnimationMixer, npm three pinned).
Both are compared with `gltf-bake sample SRC` under the same curve flags (the chosen curve):
at frames to float rounding (plus the quantization step when quantized), between frames within
the report's max_deviation for that channel, and, independently of the report, within the curve's
own spread between the two frames. Every rotation output must be hemisphere-continuous (each key's
dot with the one before >= 0). OUT must be byte-identical with --report, -v and --depfile. The
shared Khronos assets (../shared/assets) get the same treatment for a few option sets, when they
are there. ImageReferences: gltf-bake reads its own output and images keep their bytes.
Evaluator: gltf_eval against the generator's manifest.

Everything is baked and played once per run (Matrix.get), then each test method checks one
property over all of it, so a known bug fails its own method and leaves the rest to pass. Run by
hand: GLTF_BAKE=build/gltf-bake GB_TESTDATA=build/testdata python3 tests/cli/test_playback.py
"""
import concurrent.futures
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
import gltf_eval as ge  # noqa: E402

THREE_DIR = os.path.join(gbtest.SOURCE, "tools", "threejs")
PLAY = os.path.join(THREE_DIR, "play.mjs")
FPS = "10"
PROBES = (0.25, 0.5, 0.75)  # fractions of each frame interval played between frames
EDGE = 1e-6  # seconds: float rounding of a frame time (t < 8 s: 4.8e-7 s)
MAX_INTERVALS = 100  # frame intervals checked per channel (spread over the clip when there are more)

# Float rounding: written floats (6e-8 relative) and float32 frame times (a frame time is rounded
# by up to 1.2e-7 s; the fastest generated spin turns 500 deg/s, i.e. 6e-5 deg).
EPS_DEG = 1e-3
EPS_UNITS = 2e-5
# A CUBICSPLINE frame pair may overshoot the straight blend a little (the Hermite with the
# curve's derivative as tangents); the spread check allows it this factor.
SPREAD_SLACK = 1.5
# The report probes 9 points per interval; a maximum between two of them can be a little higher.
PROBE_SLACK = 1.02

MODES = [
    ("auto", []),
    ("step", ["--interp", "step"]),
    ("linear", ["--interp", "linear"]),
    ("finite-difference", ["--interp", "finite-difference"]),
    ("cardinal", ["--interp", "cardinal", "--tension", "0.4"]),
    ("catmull-rom", ["--interp", "catmull-rom"]),
    ("kochanek-bartels", ["--interp", "kochanek-bartels", "--tension", "0.2", "--continuity", "0.3", "--bias", "-0.2"]),
    ("bezier-sphere", ["--interp", "catmull-rom", "--rotation", "bezier-sphere"]),
    ("euler", ["--interp", "catmull-rom", "--rotation", "euler", "--euler-curve", "catmull-rom"]),
]
CUBIC_MODES = [
    ("auto", []),
    ("cubicspline", ["--interp", "cubicspline"]),
    ("catmull-rom", ["--interp", "catmull-rom"]),
]
# (name, asset, flags the curve depends on (given to sample too), flags only the bake gets)
SCENARIOS = [
    ("open", "playback/flips.gltf", MODES, [], []),
    # Trim cuts off every key time, so no STEP edge sits on a shifted frame (where float rounding
    # of the frame time would pick either side of it).
    ("range", "playback/flips.gltf", MODES, [], ["--range", "0.43:1.93"]),
    ("loop-auto", "playback/flips_closed.gltf", MODES, [], []),
    ("loop-on", "playback/flips_closed.gltf", MODES, ["--loop", "on"], []),
    ("loop-period", "playback/flips.gltf", MODES, ["--loop-period", "3"], []),
    ("cubic-open", "playback/flips_cubic.gltf", CUBIC_MODES, [], []),
    ("cubic-range", "playback/flips_cubic.gltf", CUBIC_MODES, [], ["--range", "0.3:1.7", "--keep-times"]),
    ("cubic-loop-period", "playback/flips_cubic.gltf", CUBIC_MODES, ["--loop-period", "2.5"], []),
]
OUTPUTS = ["linear", "step", "cubicspline"]
QUANTIZE = [None, "16", "8"]
# The shared assets: the faithful bake, plus the outputs the issue saw misplay (on assets of at
# most SHARED_SMALL channels: AnimatedTriangle, AnimatedCube, BoxAnimated and the like).
SHARED_SMALL = 12
SHARED_OPTIONS = [
    ("faithful", ["--fps", "30"]),
    ("cubicspline", ["--fps", "30", "--output-interpolation", "cubicspline"]),
    ("quantize16", ["--fps", "30", "--quantize", "16"]),
    ("quantize8", ["--fps", "30", "--quantize", "8"]),
]


class Case:
    def __init__(self, name, src, curve, bake_only, output=None, quantize=None, shared=False):
        self.name, self.src, self.curve, self.bake_only = name, src, curve, bake_only
        self.output, self.quantize, self.shared = output, quantize, shared

    def bake_flags(self):
        flags = list(self.curve) + list(self.bake_only)
        if not self.shared:
            flags = ["--fps", FPS] + flags
        if self.output:
            flags += ["--output-interpolation", self.output]
        if self.quantize:
            flags += ["--quantize", self.quantize]
        return flags

    def __str__(self):
        return "%s [%s]" % (os.path.relpath(self.src, gbtest.TESTDATA) if not self.shared else os.path.relpath(self.src, gbtest.SHARED),
                            " ".join(self.bake_flags()))


def generated_cases():
    cases = []
    for scenario, asset, modes, loop, bake_only in SCENARIOS:
        for mode, flags in modes:
            for output in OUTPUTS:
                for q in QUANTIZE:
                    cases.append(Case("%s/%s/%s/%s" % (scenario, mode, output, q or "float"),
                                      os.path.join(gbtest.TESTDATA, asset), flags + loop, bake_only, output, q))
    return cases


# Option sets the issue names on one asset each: (asset, name, curve flags, bake-only flags).
SHARED_SPECIAL = [
    ("BoxAnimated/BoxAnimated.glb", "loop-period-cubicspline", ["--loop-period", "4"], ["--fps", "30", "--output-interpolation", "cubicspline"]),
    ("BoxAnimated/BoxAnimated.glb", "loop-period-linear", ["--loop-period", "4"], ["--fps", "30"]),
]


def shared_cases():
    """The faithful bake of every shared asset; the other option sets on the small ones (at most
    SHARED_SMALL channels, Draco copies left out: their animation is their sibling's)."""
    cases = []
    for src in gbtest.shared_assets():
        small = "glTF-Draco" not in src and sum(
            len(a["channels"]) for a in gbtest.read_gltf_json(src).get("animations", [])) <= SHARED_SMALL
        for name, flags in SHARED_OPTIONS if small else SHARED_OPTIONS[:1]:
            cases.append(Case("shared/%s/%s" % (os.path.relpath(src, gbtest.SHARED), name), src, [], flags, shared=True))
        for rel, name, curve, flags in SHARED_SPECIAL:
            if os.path.relpath(src, gbtest.SHARED) == rel:
                cases.append(Case("shared/%s/%s" % (rel, name), src, curve, flags, shared=True))
    return cases


def three_available():
    return shutil.which("node") is not None and os.path.isdir(os.path.join(THREE_DIR, "node_modules", "three"))


def quant_allowance(path, component_type):
    """How far quantizing a key can move it. A unit quaternion whose components each move by at
    most d (half a code) moves by |e| <= 2d on the 4-sphere, so its rotation by at most
    2 asin(2d) (8 bit: 0.90 deg, 16 bit: 0.0035 deg); a weight by d."""
    d = ge.quantization_step(component_type)
    if not d:
        return 0.0
    return math.degrees(2 * math.asin(2 * d)) if path == "rotation" else d


def eps(path, value):
    if path == "rotation":
        return EPS_DEG
    return EPS_UNITS * max(1.0, max((abs(c) for c in value), default=0.0))


def sample_source(case, times):
    """gltf-bake sample SRC at source times, under the case's curve flags: [{node: pose dict}]."""
    arg = ",".join(repr(t) for t in times)
    rc, out, err = gbtest.run("sample", case.src, "--times", arg, "--format", "json", *case.curve)
    if rc != 0:
        raise AssertionError("gltf-bake sample %s: exit %d: %s" % (case.src, rc, err.strip()))
    data = json.loads(out)
    per_anim = []
    for a in data["animations"]:
        samples = a["samples"]
        if len(samples) != len(times):
            raise AssertionError("sample gave %d rows for %d times" % (len(samples), len(times)))
        per_anim.append([{n["index"]: n for n in s["nodes"]} for s in samples])
    return per_anim


class Result:
    """One case baked and played: the figures per channel and what broke."""

    def __init__(self, case):
        self.case = case
        self.rc, self.err = None, ""
        self.out = self.report = None
        self.channels = []  # dicts: node, path, interp, component, max_dev, worst_frame, worst_between, ...
        self.problems = {}  # category -> [message]

    def problem(self, category, message):
        self.problems.setdefault(category, []).append("%s: %s" % (self.case, message))


class Matrix:
    """Bakes every case once, samples the sources, plays every output with gltf_eval and three.js."""
    _instance = None

    @classmethod
    def get(cls):
        if cls._instance is None:
            gbtest.manifest()  # skips without generated data
            cls._instance = Matrix()
        return cls._instance

    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="gb_playback_")
        self.cases = generated_cases() + shared_cases()
        self.results = [Result(c) for c in self.cases]
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            list(pool.map(self.bake, enumerate(self.results)))
        groups = {}
        for r in self.results:
            if r.rc == 0:
                groups.setdefault((r.case.src, tuple(r.case.curve)), []).append(r)
        # (path, storage) -> [three.js vs the spec's playback, where]; storage float, 16 or 8 bit.
        self.three_figures = {}
        self.three_norm = {}  # storage -> largest | |q| - 1 | of a rotation three.js played
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            list(pool.map(self.check_group, groups.values()))
        self.three_ran = False
        if three_available():
            self.play_three()

    def cleanup(self):
        shutil.rmtree(self.dir, True)

    # -- bake -----------------------------------------------------------------------------------

    def bake(self, item):
        """OUT as a user gets it (no --report, -v or --depfile), then once with each of those: the
        bytes must not change (issue 10). The report comes from the --report run."""
        i, r = item
        base = os.path.join(self.dir, "o%d" % i)
        r.out = base + ".glb"
        r.rc, _, r.err = gbtest.run("bake", r.case.src, "-o", r.out, *r.case.bake_flags())
        if r.rc != 0:
            r.problem("bake", "exit %d: %s" % (r.rc, r.err.strip()[:300]))
            return
        with open(r.out, "rb") as f:
            plain = f.read()
        for label, extra in (("--report FILE", ["--report", base + ".json", "-q"]), ("-v", ["-v"]),
                             ("--depfile FILE", ["--depfile", base + ".d", "-q"])):
            other = base + ".variant.glb"
            rc, _, err = gbtest.run("bake", r.case.src, "-o", other, *extra, *r.case.bake_flags())
            if rc != 0:
                r.problem("invariance", "with %s: exit %d (without: 0): %s" % (label, rc, err.strip()[:300]))
                continue
            with open(other, "rb") as f:
                if f.read() != plain:
                    r.problem("invariance", "OUT differs with %s: %s" % (label, describe_difference(r.out, other)))
        if os.path.exists(base + ".json"):
            with open(base + ".json") as f:
                r.report = json.load(f)
        else:
            r.rc = -1

    # -- the spec's playback (gltf_eval) against the chosen curve -------------------------------

    @staticmethod
    def times_of(channel):
        """Frames (the channel's own key times) and the probes between them, in output time. Long
        channels (the shared assets' clips of 30 s) are checked on MAX_INTERVALS intervals spread
        evenly over the clip, first and last included."""
        ts = channel.times
        n = len(ts) - 1
        if n <= MAX_INTERVALS:
            picked = range(n)
        else:
            picked = sorted({round(i * (n - 1) / (MAX_INTERVALS - 1)) for i in range(MAX_INTERVALS)})
        frames = sorted({ts[k] for k in picked} | {ts[k + 1] for k in picked}) if n else list(ts)
        between = [ts[k] + (ts[k + 1] - ts[k]) * f for k in picked for f in PROBES]
        return frames, between

    def check_group(self, results):
        """All outputs of one source under one curve: one `sample` call for all their times."""
        plans = []
        wanted = set()
        for r in results:
            doc = ge.Document(r.out)
            anims = doc.animations()
            for a, anim in enumerate(anims):
                shift = r.report["animations"][a].get("time_shift", 0.0)
                for ch in anim.channels:
                    if ch.node is None or ch.pointer is not None:
                        continue
                    frames, between = self.times_of(ch)
                    wanted.update(t + shift for t in frames + between)
                    wanted.update(t + shift + e for t in frames for e in (-EDGE, EDGE))
                    plans.append((r, a, shift, ch, frames, between))
        if not plans:
            return  # nothing a node pose shows (e.g. only KHR_animation_pointer channels)
        times = sorted(wanted)
        index = {t: i for i, t in enumerate(times)}
        try:
            curve = sample_source(results[0].case, times)
        except AssertionError as e:
            for r in results:
                r.problem("bake", str(e))
            return
        for r, a, shift, ch, frames, between in plans:
            self.check_channel(r, a, shift, ch, frames, between, curve[a], index)

    def check_channel(self, r, a, shift, ch, frames, between, curve, index):
        rep = [c for c in r.report["animations"][a]["channels"] if c.get("node") == ch.node and c["path"] == ch.path]
        if len(rep) != 1:
            r.problem("report", "animation %d node %d %s: %d report entries" % (a, ch.node, ch.path, len(rep)))
            return
        max_dev = rep[0].get("max_deviation")
        if max_dev is None or max_dev < 0:
            r.problem("report", "node %d %s: no max_deviation" % (ch.node, ch.path))
            return
        # The chosen curve at each output time (t + shift on the source timeline).
        want = {t: curve[index[t + shift]][ch.node][ch.path] for t in frames + between}
        # At a frame, the curve just before and after too: a STEP edge on a frame may fall on either
        # side of a float-rounded frame time.
        near = {t: [curve[index[t + shift + e]][ch.node][ch.path] for e in (-EDGE, 0, EDGE)] for t in frames}
        info = {"animation": a, "channel": ch, "max_dev": max_dev, "curve": want, "near": near, "frames": frames,
                "between": between, "frame_set": set(frames), "worst_frame": 0.0, "worst_between": 0.0}
        r.channels.append(info)
        qa = quant_allowance(ch.path, ch.output_component_type)
        label = "node %d %s (%s)" % (ch.node, ch.path, ch.interpolation)
        for t in frames:
            played = ch.sample(t)
            d = ge.distance(ch.path, played, want[t])
            e = eps(ch.path, want[t])
            if d > max_dev + e:
                d = min(ge.distance(ch.path, played, v) for v in near[t])
            info["worst_frame"] = max(info["worst_frame"], d)
            if d > max_dev * PROBE_SLACK + e + qa:
                r.problem("frames", "%s at frame t=%.6g: %.6g from the curve, report max_deviation %.6g%s"
                          % (label, t, d, max_dev, " + quantization %.4g" % qa if qa else ""))
            if d > max_dev + e:
                r.problem("report_keys", "%s at frame t=%.6g: the written key is %.6g from the curve, above the "
                          "report's max_deviation %.6g" % (label, t, d, max_dev))
        for t in between:
            d = ge.distance(ch.path, ch.sample(t), want[t])
            info["worst_between"] = max(info["worst_between"], d)
            e = eps(ch.path, want[t])
            if d > max_dev * PROBE_SLACK + e:
                r.problem("between", "%s between frames at t=%.6g: %.6g from the curve, report max_deviation %.6g"
                          % (label, t, d, max_dev))
            # Independent of the report: a player blending two frames stays about as close to the
            # curve as the curve stays to those frames (the curve's own spread within the interval).
            k = ch.key_index(t)
            spread = max(ge.distance(ch.path, want[t], want[ch.times[k]]),
                         ge.distance(ch.path, want[t], want[ch.times[k + 1]]))
            if d > spread * SPREAD_SLACK + e + qa:
                # Keys on opposite hemispheres explain it (the continuity tests name them); else not.
                flip = ch.rotation and ge.dot(ch.values[k], ch.values[k + 1]) < 0
                r.problem("spread_flip" if flip else "spread", "%s between frames at t=%.6g: %.6g from the curve, which is only %.6g from "
                          "the frames either side (t=%.6g, %.6g)" % (label, t, d, spread, ch.times[k], ch.times[k + 1]))
        if ch.rotation:
            for k, d in enumerate(ch.key_dots()):
                if d < 0:
                    q0, q1 = ch.values[k], ch.values[k + 1]
                    step = ge.rotation_degrees(q0, q1)
                    r.problem("continuity_" + ch.interpolation.lower(),
                              "%s keys %d -> %d (t=%.6g -> %.6g) dot %.4f: %s then %s, a %.2f deg step that a "
                              "component-wise player turns %.2f deg the long way" % (
                                  label, k, k + 1, ch.times[k], ch.times[k + 1], d, fmt(q0), fmt(q1), step, 360 - step))

    # -- three.js ---------------------------------------------------------------------------------

    def play_three(self):
        jobs, plans = [], []
        for r in self.results:
            if r.rc != 0 or not r.channels:
                continue
            times = set()
            for info in r.channels:
                frames, between = self.times_of(info["channel"])
                times.update(frames + between)
            jobs.append({"file": r.out, "times": sorted(times)})
            plans.append(r)
        path = os.path.join(self.dir, "jobs.json")
        with open(path, "w") as f:
            json.dump(jobs, f)
        p = subprocess.run(["node", PLAY, "--jobs", path], capture_output=True, timeout=600)
        if p.returncode != 0:
            raise AssertionError("play.mjs: exit %d: %s" % (p.returncode, p.stderr.decode()[-2000:]))
        lines = p.stdout.decode().splitlines()
        if len(lines) != len(jobs):
            raise AssertionError("play.mjs answered %d of %d jobs" % (len(lines), len(jobs)))
        for r, job, line in zip(plans, jobs, lines):
            self.check_three(r, job["times"], json.loads(line))
        self.three_ran = True

    def check_three(self, r, times, answer):
        if "error" in answer:
            r.problem("three", "three.js could not play it: " + answer["error"])
            return
        index = {t: i for i, t in enumerate(times)}
        clips = {c["index"]: c for c in answer["clips"]}
        for info in r.channels:
            ch = info["channel"]
            samples = clips[info["animation"]]["samples"]
            qa = quant_allowance(ch.path, ch.output_component_type)
            kind = storage(ch.output_component_type)
            label = "three.js node %d %s (%s)" % (ch.node, ch.path, ch.interpolation)
            fig = self.three_figures.setdefault((ch.path, kind), [0.0, ""])
            for t in info["frames"] + info["between"]:
                node = nodes_at(samples[index[t]]).get(ch.node)
                if not node or node.get("missing"):
                    r.problem("three", "node %d is not in three.js's scene" % ch.node)
                    break
                got = node[ch.path]
                # three against the spec's playback of the same file (THREE_VS_SPEC bounds it).
                d_spec = ge.distance(ch.path, got, ch.sample(t))
                if d_spec > fig[0]:
                    fig[0], fig[1] = d_spec, "%s node %d %s t=%.6g" % (r.case, ch.node, ch.path, t)
                if d_spec > three_vs_spec(ch.path, kind) + eps(ch.path, got):
                    r.problem("three_spec", "%s t=%.6g: %.6g from the spec's playback of the same file (%s storage "
                              "allows %.4g)" % (label, t, d_spec, kind, three_vs_spec(ch.path, kind)))
                if ch.rotation:
                    self.three_norm[kind] = max(self.three_norm.get(kind, 0.0), abs(math.sqrt(ge.dot(got, got)) - 1))
                want = info["curve"][t]
                e = eps(ch.path, want) + three_vs_spec(ch.path, kind)
                d = ge.distance(ch.path, got, want)
                if t in info["frame_set"]:
                    if d > e + qa:
                        d = min(ge.distance(ch.path, got, v) for v in info["near"][t])
                    if d > e + qa:
                        r.problem("three_frames", "%s at frame t=%.6g: %.6g from gltf-bake sample of the source%s"
                                  % (label, t, d, " (quantization allows %.4g)" % qa if qa else ""))
                elif d > info["max_dev"] * PROBE_SLACK + e:
                    r.problem("three_between", "%s between frames at t=%.6g: %.6g from the curve, report "
                              "max_deviation %.6g" % (label, t, d, info["max_dev"]))


def describe_difference(a, b):
    """Where two outputs differ, in glTF terms: the first channel key that decodes differently, else
    the JSON keys that differ, else the first differing byte."""
    da, db = ge.Document(a), ge.Document(b)
    for anim_a, anim_b in zip(da.animations(), db.animations()):
        for ca, cb in zip(anim_a.channels, anim_b.channels):
            if (ca.node, ca.path) != (cb.node, cb.path):
                return "animation %d: channel %d targets node %s %s vs node %s %s" % (
                    anim_a.index, ca.index, ca.node, ca.path, cb.node, cb.path)
            if ca.times != cb.times:
                return "animation %d node %s %s: key times differ" % (anim_a.index, ca.node, ca.path)
            for k, (va, vb) in enumerate(zip(ca.values, cb.values)):
                if va != vb:
                    return "animation %d node %s %s key %d (t=%.6g): (%s) without, (%s) with" % (
                        anim_a.index, ca.node, ca.path, k, ca.times[k], ", ".join("%.9g" % c for c in va),
                        ", ".join("%.9g" % c for c in vb))
            if ca.output_component_type != cb.output_component_type or ca.interpolation != cb.interpolation:
                return "animation %d node %s %s: stored as %s %s vs %s %s" % (
                    anim_a.index, ca.node, ca.path, ca.interpolation, ca.output_component_type,
                    cb.interpolation, cb.output_component_type)
    keys = sorted(k for k in set(da.json) | set(db.json) if da.json.get(k) != db.json.get(k))
    if keys:
        return "JSON differs in " + ", ".join(keys)
    with open(a, "rb") as fa, open(b, "rb") as fb:
        x, y = fa.read(), fb.read()
    at = next((i for i, (p, q) in enumerate(zip(x, y)) if p != q), min(len(x), len(y)))
    return "byte %d of %d / %d" % (at, len(x), len(y))


def nodes_at(sample):
    """three's nodes of one sample by index (built once per sample)."""
    if "by_index" not in sample:
        sample["by_index"] = {n["index"]: n for n in sample["nodes"]}
    return sample["by_index"]


def fmt(q):
    return "(" + ", ".join("%.4f" % c for c in q) + ")"


def storage(component_type):
    return {5126: "float", 5122: "16", 5123: "16", 5120: "8", 5121: "8"}[component_type]


# Where three.js and the glTF spec part ways, and by how much three may differ from the spec's
# playback of the same file (gltf_eval), by output storage:
# - float outputs: float rounding only (measured 5.6e-5 deg, CesiumMan's faithful bake).
# - quantized rotations: glTF decodes c / 32767 or c / 127, which is not unit length (up to 0.3 %
#   for 8 bit); players normalize, and gltf_eval slerps the normalized keys. three's
#   QuaternionLinearInterpolant (Quaternion.slerpFlat) slerps the raw decoded keys instead: the
#   angle it computes from their dot is off, so the blend lands a little along the arc from the
#   spec's point, and the result is not unit (measured |q| up to 1 +- 0.0057 for 8 bit, which
#   three's compose() turns into a 1.1 % scale; 16 bit: 2.1e-5). Measured: 0.30 deg for 8 bit
#   (a 170-degree step of --interp step, played LINEAR between two frames), 0.0011 deg for 16 bit.
# - quantized weights: three decodes c / 255 and c / 65535 as the spec does: float rounding.
THREE_VS_SPEC = {("rotation", "8"): 0.5, ("rotation", "16"): 0.005}


def three_vs_spec(path, kind):
    return THREE_VS_SPEC.get((path, kind), EPS_DEG if path == "rotation" else EPS_UNITS)


def tearDownModule():
    if Matrix._instance is not None:
        Matrix._instance.cleanup()


class Checks(unittest.TestCase):
    """Each method: one property over every case of one scope (generated assets or shared ones)."""

    scope = "generated"

    @classmethod
    def setUpClass(cls):
        cls.m = Matrix.get()

    def results(self):
        return [r for r in self.m.results if r.case.shared == (self.scope == "shared")]

    def assertNoProblems(self, *categories):
        found = [m for r in self.results() for c in categories for m in r.problems.get(c, [])]
        if not self.results():
            self.skipTest("no %s cases" % self.scope)
        if found:
            cases = {m.split(": ", 1)[0] for m in found}
            self.fail("%d problems in %d cases; the first 25:\n  %s" % (len(found), len(cases), "\n  ".join(found[:25])))

    def assertThree(self, *categories):
        if not three_available():
            self.skipTest("three.js not installed: npm ci --prefix tools/threejs")
        self.assertTrue(self.m.three_ran)
        self.assertNoProblems(*categories)


class Generated(Checks):
    """The generator's playback/ assets: every mode x output x quantize x loop/trim scenario."""
    scope = "generated"

    def test_matrix_is_complete(self):
        # Each scenario x mode x output x quantize is one case; the outputs hold every path.
        self.assertEqual(len(self.results()), sum(len(s[2]) for s in SCENARIOS) * len(OUTPUTS) * len(QUANTIZE))
        for r in self.results():
            if r.rc == 0:
                paths = {i["channel"].path for i in r.channels}
                self.assertLessEqual({"rotation", "translation", "weights"}, paths, str(r.case))
    def test_every_option_set_bakes(self):
        self.assertNoProblems("bake", "report", "three")
    def test_out_is_byte_identical_with_report_v_or_depfile(self):
        self.assertNoProblems("invariance")
    def test_rotation_outputs_are_hemisphere_continuous_step(self):
        self.assertNoProblems("continuity_step")
    def test_rotation_outputs_are_hemisphere_continuous_linear(self):
        self.assertNoProblems("continuity_linear")
    def test_rotation_outputs_are_hemisphere_continuous_cubicspline(self):
        self.assertNoProblems("continuity_cubicspline")

    def test_written_file_plays_the_chosen_curve_at_frames(self):
        self.assertNoProblems("frames")
    def test_written_file_plays_within_the_report_between_frames(self):
        self.assertNoProblems("between")
    def test_report_deviation_bounds_the_frames_too(self):
        self.assertNoProblems("report_keys")
    def test_written_file_stays_within_the_curves_spread_across_flips(self):
        self.assertNoProblems("spread_flip")
    def test_written_file_stays_within_the_curves_spread(self):
        self.assertNoProblems("spread")

    def test_three_agrees_with_the_spec_playback(self):
        self.assertThree("three_spec")

    def test_three_plays_the_source_at_frames(self):
        self.assertThree("three_frames")
    def test_three_plays_within_the_report_between_frames(self):
        self.assertThree("three_between")


class Shared(Checks):
    """The shared Khronos assets: faithful bakes, and the issue's option sets on the small ones."""
    scope = "shared"

    def setUp(self):
        if not gbtest.shared_assets():
            self.skipTest("shared assets absent (../shared/assets)")

    def test_matrix_is_complete(self):
        self.assertEqual(len(self.results()), len(shared_cases()))
        self.assertGreaterEqual(len(self.results()), len(gbtest.shared_assets()))
    def test_every_option_set_bakes(self):
        self.assertNoProblems("bake", "report", "three")
    def test_out_is_byte_identical_with_report_v_or_depfile(self):
        self.assertNoProblems("invariance")

    def test_rotation_outputs_are_hemisphere_continuous_step(self):
        self.assertNoProblems("continuity_step")
    def test_rotation_outputs_are_hemisphere_continuous_linear(self):
        self.assertNoProblems("continuity_linear")
    def test_rotation_outputs_are_hemisphere_continuous_cubicspline(self):
        self.assertNoProblems("continuity_cubicspline")

    def test_written_file_plays_the_chosen_curve_at_frames(self):
        self.assertNoProblems("frames")
    def test_written_file_plays_within_the_report_between_frames(self):
        self.assertNoProblems("between")
    def test_report_deviation_bounds_the_frames_too(self):
        self.assertNoProblems("report_keys")
    def test_written_file_stays_within_the_curves_spread_across_flips(self):
        self.assertNoProblems("spread_flip")
    def test_written_file_stays_within_the_curves_spread(self):
        self.assertNoProblems("spread")

    def test_three_agrees_with_the_spec_playback(self):
        self.assertThree("three_spec")

    def test_three_plays_the_source_at_frames(self):
        self.assertThree("three_frames")
    def test_three_plays_within_the_report_between_frames(self):
        self.assertThree("three_between")


class ImageReferences(unittest.TestCase):
    """gltf-bake must read its own output, and the images must be the source's bytes (issue 10).
    Whether a .gltf output copies images beside itself or keeps relative URIs is the writer's
    choice; either way `inspect` reads it (exit 0) and every image resolves to the same bytes."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gb_images_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def sources(self, with_shared):
        gbtest.manifest()  # skips without generated data
        found = [os.path.join(gbtest.TESTDATA, "playback", "textured", "textured.gltf")]
        if with_shared:
            for rel in ("AnimatedCube/AnimatedCube.gltf", "Fox/Fox.gltf", "CesiumMan/CesiumMan.glb"):
                path = os.path.join(gbtest.SHARED, rel)
                if gbtest.SHARED and os.path.exists(path):
                    found.append(path)
        return found

    def assertReadsBack(self, src, out):
        rc, _, err = gbtest.run("bake", src, "-o", out, "-q")
        self.assertEqual(rc, 0, err)
        rc, _, err = gbtest.run("inspect", out)
        self.assertEqual(rc, 0, "gltf-bake cannot read its own output %s: %s" % (out, err.strip()))
        s, o = ge.Document(src), ge.Document(out)
        images = s.json.get("images", [])
        self.assertEqual(len(o.json.get("images", [])), len(images))
        for i in range(len(images)):
            self.assertEqual(o.image_bytes(i), s.image_bytes(i), "%s images[%d]" % (out, i))
        return o
    def test_gltf_with_images_beside_it_baked_into_another_folder(self):
        for src in self.sources(with_shared=True):
            if not src.endswith(".gltf"):
                continue
            with self.subTest(src=src):
                out = os.path.join(self.dir, "elsewhere", "deeper", os.path.basename(src))
                os.makedirs(os.path.dirname(out), exist_ok=True)
                self.assertReadsBack(src, out)
    def test_glb_output_is_self_contained(self):
        for src in self.sources(with_shared=True):
            with self.subTest(src=src):
                out = os.path.join(self.dir, "elsewhere", os.path.basename(src) + ".glb")
                os.makedirs(os.path.dirname(out), exist_ok=True)
                o = self.assertReadsBack(src, out)
                uris = [x["uri"] for x in o.json.get("images", []) + o.json.get("buffers", [])
                        if "uri" in x and not x["uri"].startswith("data:")]
                self.assertEqual(uris, [], "%s refers to files outside itself" % out)
                # Moved away from everything, it still reads: nothing outside the GLB is needed.
                alone = os.path.join(self.dir, "alone", "moved.glb")
                os.makedirs(os.path.dirname(alone), exist_ok=True)
                os.replace(out, alone)
                rc, _, err = gbtest.run("inspect", alone)
                self.assertEqual(rc, 0, err)

    def test_glb_with_embedded_images_baked_to_gltf_elsewhere(self):
        path = os.path.join(gbtest.SHARED or "", "CesiumMan", "CesiumMan.glb")
        if not gbtest.SHARED or not os.path.exists(path):
            self.skipTest("shared assets absent (../shared/assets)")
        out = os.path.join(self.dir, "elsewhere", "deeper", "cesium.gltf")
        os.makedirs(os.path.dirname(out))
        self.assertReadsBack(path, out)

    def test_gltf_baked_beside_its_images(self):
        src = self.sources(with_shared=False)[0]
        folder = os.path.join(self.dir, "copy")
        shutil.copytree(os.path.dirname(src), folder)
        self.assertReadsBack(os.path.join(folder, os.path.basename(src)), os.path.join(folder, "baked.gltf"))


class Evaluator(unittest.TestCase):
    """gltf_eval itself, against what the generator says it wrote (the manifest's exact floats and
    formulas), so the oracle of the tests above is checked by something other than gltf-bake."""

    def entries(self):
        return [e for e in gbtest.manifest() if e.get("loads") and not e["file"].startswith("bad/") and e.get("animations")]

    def doc(self, entry):
        return ge.Document(os.path.join(gbtest.TESTDATA, entry["file"]))

    def test_accessors_decode_to_the_manifest_floats(self):
        # Every form the generator writes: GLB, data URIs, percent-encoded .bin names, byteStride,
        # byteOffset, sparse with and without a base view, normalized BYTE/SHORT/UBYTE/USHORT.
        checked = 0
        for e in self.entries():
            doc = self.doc(e)
            for a in e["animations"]:
                for c in a["channels"]:
                    with self.subTest(file=e["file"], animation=a["index"], channel=c["channel"]):
                        times = [x[0] for x in doc.accessor(c["input_accessor"])]
                        self.assertEqual(times, [f32(t) for t in c["times"]])
                        got = [v for x in doc.accessor(c["output_accessor"]) for v in x]
                        want = c["output_floats"]
                        self.assertEqual(len(got), len(want))
                        if c["output"]["componentType"] == 5126:
                            self.assertEqual(got, [f32(v) for v in want])
                        else:  # the manifest divides in float, gltf_eval in double: one float ulp
                            for x, y in zip(got, want):
                                self.assertLessEqual(abs(x - y), 1.2e-7 * max(1.0, abs(y)))
                        checked += 1
        self.assertGreater(checked, 40)

    def test_keys_play_back_at_their_own_times(self):
        for e in self.entries():
            for anim in self.doc(e).animations():
                for ch in anim.channels:
                    for k, t in enumerate(ch.times):
                        want = ge.normalize(ch.values[k]) if ch.rotation else ch.values[k]
                        got = ch.sample(t)
                        self.assertLess(max(abs(x - y) for x, y in zip(got, want)), 1e-12, (e["file"], ch.index, k))

    def test_linear_rotation_midpoints_are_equidistant_on_the_short_arc(self):
        # Shortest-path slerp: halfway between two keys the rotation is half the (short) angle from
        # each, whatever hemisphere the keys were stored on (flips.gltf's flipper and spinner).
        gbtest.manifest()
        doc = ge.Document(os.path.join(gbtest.TESTDATA, "playback", "flips.gltf"))
        seen_far = False
        for ch in doc.animation(0).channels:
            if not ch.rotation or ch.interpolation != "LINEAR":
                continue
            for k in range(len(ch.times) - 1):
                a, b = ch.values[k], ch.values[k + 1]
                mid = ch.sample((ch.times[k] + ch.times[k + 1]) / 2)
                step = ge.rotation_degrees(a, b)
                seen_far |= ge.dot(a, b) < 0 and step > 1
                self.assertAlmostEqual(ge.rotation_degrees(a, mid), step / 2, delta=1e-6)
                self.assertAlmostEqual(ge.rotation_degrees(mid, b), step / 2, delta=1e-6)
        self.assertTrue(seen_far, "no keys on opposite hemispheres: the test proves nothing")

    def test_step_holds_and_ends_clamp(self):
        gbtest.manifest()
        doc = ge.Document(os.path.join(gbtest.TESTDATA, "step_edges.gltf"))
        for ch in doc.animation(0).channels:
            for k in range(len(ch.times) - 1):
                inside = ch.times[k] + 0.999 * (ch.times[k + 1] - ch.times[k])
                self.assertEqual(ch.sample(inside), ge.normalize(ch.values[k]) if ch.rotation else ch.values[k])
            self.assertEqual(ch.sample(ch.times[0] - 1), ch.sample(ch.times[0]))
            self.assertEqual(ch.sample(ch.times[-1] + 1), ch.sample(ch.times[-1]))

    def test_cubicspline_follows_the_analytic_curve_its_tangents_came_from(self):
        # flips_cubic.gltf: keys and tangents of known functions. A Hermite with exact derivatives
        # is within h^4 / 384 * max|4th derivative| of the function: 0.5^4 / 384 * 16 = 0.0026
        # for sin 2t; the spin (h = 1/3 s, 270 deg/s) well within 0.05 deg. Tangents not scaled by
        # the segment duration miss by tenths.
        gbtest.manifest()
        doc = ge.Document(os.path.join(gbtest.TESTDATA, "playback", "flips_cubic.gltf"))
        chans = {(c.node, c.path): c for c in doc.animation(0).channels}
        mover, spin = chans[(0, "translation")], chans[(1, "rotation")]
        worst_t = worst_r = 0.0
        for i in range(1, 200):
            t = 2.0 * i / 200
            if 0.5 < t < 1.5:  # away from the zeroed end tangents
                p = mover.sample(t)
                worst_t = max(worst_t, math.dist(p, (math.sin(2 * t), 0.5 * t * t, math.cos(t))))
            if 1 / 3 < t < 5 / 3:
                h = math.radians(135) * t
                worst_r = max(worst_r, ge.rotation_degrees(spin.sample(t), (0, math.sin(h), 0, math.cos(h))))
        self.assertLess(worst_t, 0.003)
        self.assertLess(worst_r, 0.05)

    def test_world_points_of_the_skinned_arm(self):
        # skinned_arm.glb: the hand centre is 1 along the elbow's local x; the manifest lists it at
        # t = 0 and t = 1 (the elbow bends 90 degrees about z).
        e = next(x for x in gbtest.manifest() if x["file"] == "skinned_arm.glb")
        doc = self.doc(e)
        elbow = next(j["node"] for j in e["joints"] if j["name"] == "elbow")
        for t, key in ((0.0, "t0"), (1.0, "t1")):
            origin, plus_x, _, _ = doc.world_points(0, t, distance=1.0)[elbow]
            self.assertLess(math.dist(plus_x, e["hand_centre"][key]), 1e-6, (t, plus_x))
            self.assertLess(abs(math.dist(origin, plus_x) - 1.0), 1e-6)


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


if __name__ == "__main__":
    unittest.main()
