"""One command line: the rules every command shares (issue 13), checked command by command against
expectations written here: names with a nearest-match hint (an edit distance computed in this
file), `help COMMAND`, examples in every --help that parse, one --fps range and message, one
--animation message, -q/-v, snake_case JSON keys, sizes in summaries (from os.path.getsize and
the files' own JSON), a terminal refused for binary output, warnings for a --range past the clip,
and the deprecated --output."""
import json
import os
import pty
import re
import shutil
import subprocess
import tempfile
import unittest

from gbtest import BIN, SOURCE, TESTDATA, read_gltf_json, run

SWING = os.path.join(SOURCE, "data", "samples", "swing.glb")
COMMANDS = ["inspect", "bake", "render", "sample", "diff"]


def osa(a, b):
    """Optimal string alignment distance (insert, delete, substitute, swap two neighbours)."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1]))
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[len(a)][len(b)]


def size_text(n):
    """The size as the summaries print it: B below 1 KiB, then 3 significant figures of KiB, MiB."""
    if n < 1024:
        return f"{n} B"
    v, units = n / 1024, ["KiB", "MiB", "GiB"]
    u = 0
    while v >= 1024 and u < 2:
        v /= 1024
        u += 1
    return ("%.0f" if v >= 100 else "%.1f" if v >= 10 else "%.2f") % v + " " + units[u]


def help_text(*cmd):
    code, out, err = run(*cmd, "--help")
    assert code == 0, err
    return out


def long_options(cmd):
    return [n for m in re.finditer(r"^  (-\S+)", help_text(cmd), re.M) for n in m[1].split(",") if n.startswith("--")]


class Temp(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def path(self, *parts):
        return os.path.join(self.tmp, *parts)

    def one_line(self, err):
        self.assertTrue(err.endswith("\n") and err.count("\n") == 1, repr(err))


class Commands(Temp):
    def test_unknown_command_gets_the_nearest(self):
        for typo, want in [("bkae", "bake"), ("inspekt", "inspect"), ("rendr", "render"), ("smaple", "sample"), ("dif", "diff")]:
            with self.subTest(typo):
                code, out, err = run(typo, SWING)
                self.assertEqual((code, out), (2, ""))
                self.assertEqual(err, f"gltf-bake: unknown command '{typo}'; did you mean '{want}'?\n")
        code, _, err = run("zzzzzz")
        self.assertEqual(code, 2)
        self.assertNotIn("did you mean", err)
        self.assertIn("commands: inspect, bake, render, sample or diff", err)
        code, _, err = run()
        self.assertEqual(code, 2)
        self.one_line(err)

    def test_help_command_is_dash_dash_help(self):
        self.assertEqual(run("help")[:2], (0, help_text()))
        listed = re.findall(r"^  (\S+)", help_text().split("Subcommands:\n", 1)[1], re.M)
        self.assertEqual(sorted(listed), sorted(COMMANDS))
        for cmd in listed:
            with self.subTest(cmd):
                self.assertEqual(run("help", cmd)[:2], (0, help_text(cmd)))
        code, _, err = run("help", "bkae")
        self.assertEqual(code, 2)
        self.assertIn("did you mean 'bake'?", err)

    def test_every_help_has_examples_that_parse_and_no_source_path(self):
        for cmd in [""] + COMMANDS:
            text = help_text(*([cmd] if cmd else []))
            with self.subTest(cmd or "top"):
                self.assertIsNone(re.search(r"(?<![\w/])(src|tests|bench|data|docs)/|\.(cpp|h)\b", text), text)
                manual = re.search(r"Manual: (\S+\.md)", text)
                if cmd:
                    self.assertTrue(manual and os.path.exists(os.path.join(SOURCE, "docs", manual[1])), text)
                examples = re.findall(r"^    (gltf-bake .*)$", text.split("Examples:\n", 1)[1], re.M)
                self.assertGreaterEqual(len(examples), 2 if not cmd else 3)
                for line in examples:
                    # The command part (descriptions follow two or more spaces), before any pipe or
                    # redirection; run where none of its files exist: it must fail on a file.
                    words = re.split(r"\s{2,}", line)[0].split(" | ")[0].split(" > ")[0].split()[1:]
                    if words[0] == "help":
                        continue
                    code, out, err = self.run_in_tmp(words)
                    self.assertNotIn("unknown option", err, line)
                    self.assertNotIn("did you mean", err, line)
                    self.assertRegex(err, "No such file|no such folder", line)
                    self.assertNotEqual(code, 0, line)

    def run_in_tmp(self, words):
        p = subprocess.run([os.path.abspath(BIN), *words], cwd=self.tmp, capture_output=True, text=True, timeout=60)
        return p.returncode, p.stdout, p.stderr


class Nearest(Temp):
    def test_a_swapped_pair_in_any_flag_names_that_flag(self):
        for cmd in COMMANDS:
            names = long_options(cmd)
            for name in names:
                body = name[2:]
                if len(body) < 4:
                    continue
                i = len(body) // 2
                typo = "--" + body[:i - 1] + body[i] + body[i - 1] + body[i + 1:]
                if typo in names or any(osa(typo, o) <= 1 for o in names if o != name):
                    continue  # another flag is as near: no single right answer
                with self.subTest(cmd=cmd, typo=typo):
                    code, out, err = run(cmd, typo, "x")
                    self.assertEqual(code, 2)
                    self.assertEqual(err, f"gltf-bake: unknown option '{typo}' for '{cmd}'; did you mean '{name}'?\n")

    def test_far_flags_and_flags_before_the_command(self):
        code, _, err = run("bake", SWING, "-o", self.path("o.glb"), "--zzzzzzzz")
        self.assertEqual(code, 2)
        self.assertEqual(err, "gltf-bake: unknown option '--zzzzzzzz' for 'bake' (see gltf-bake bake --help)\n")
        code, _, err = run("--fps", "30", "bake", SWING)
        self.assertEqual(code, 2)
        self.assertIn("it belongs after a command", err)
        self.assertFalse(os.listdir(self.tmp))

    def test_value_names_get_the_nearest(self):
        out = self.path("o.glb")
        cases = [
            (["bake", SWING, "-o", out], "--interp", "catmul-rom", "catmull-rom"),
            (["bake", SWING, "-o", out], "--rotation", "bezier-sphre", "bezier-sphere"),
            (["bake", SWING, "-o", out], "--loop", "offf", "off"),
            (["bake", SWING, "-o", out], "--ends", "zero-slop", "zero-slope"),
            (["bake", SWING, "-o", out, "--rotation", "euler"], "--euler-curve", "catmulrom", "catmull-rom"),
            (["bake", SWING, "-o", out], "--output-interpolation", "cubicspine", "cubicspline"),
            (["bake", SWING, "--out-dir", self.path("d")], "--out-ext", "glbb", "glb"),
            (["sample", SWING], "--space", "wrold", "world"),
            (["sample", SWING], "--format", "jsno", "json"),
            (["sample", SWING], "--rotation-format", "matirx", "matrix"),
            (["sample", SWING], "--interp", "kochanek-bartel", "kochanek-bartels"),
            (["diff", SWING, SWING], "--space", "locla", "local"),
            (["render", SWING, "-o", self.path("o.png")], "--labels", "offf", "off"),
            (["render", SWING, "-o", self.path("o.png")], "--grid", "onn", "on"),
        ]
        for args, flag, typo, want in cases:
            with self.subTest(flag=flag, typo=typo):
                code, _, err = run(*args, flag, typo)
                self.assertEqual(code, 2, err)
                self.one_line(err)
                self.assertIn(f"{flag} {typo}: did you mean '{want}'?", err)
        self.assertFalse(os.listdir(self.tmp))
        # Axis orders are not names: no guess.
        code, _, err = run("bake", SWING, "-o", out, "--rotation", "euler", "--euler-order", "xxy")
        self.assertEqual(code, 2)
        self.assertNotIn("did you mean", err)


class SharedRules(Temp):
    def test_fps_range_and_message_are_one(self):
        args = {"bake": [SWING, "-o", self.path("o.glb")], "sample": [SWING], "diff": [SWING, SWING],
                "render": [SWING, "-o", self.path("o.png"), "--tile", "32x32"]}
        for cmd, rest in args.items():
            for bad in ["0", "-1", "1001", "nan", "1e300"]:
                with self.subTest(cmd=cmd, fps=bad):
                    code, out, err = run(cmd, *rest, "--fps", bad)
                    self.assertEqual(code, 2)
                    self.assertEqual(err, "gltf-bake: --fps must be a number in (0, 1000], got %.9g\n" % float(bad))
        self.assertFalse(os.listdir(self.tmp))
        self.assertEqual(run("bake", SWING, "-o", self.path("o.glb"), "--fps", "1000", "-q")[0], 0)
        self.assertEqual(run("sample", SWING, "--fps", "1000", "--range", "0:0.01")[0], 0)
        self.assertEqual(run("diff", SWING, SWING, "--fps", "1000")[0], 0)
        self.assertEqual(run("render", SWING, "-o", self.path("o.png"), "--fps", "1000", "--range", "0:0.004",
                             "--tile", "32x32", "-q")[0], 0)

    def test_unknown_animation_is_one_message_with_exit_2(self):
        args = {"bake": [SWING, "-o", self.path("o.glb")], "sample": [SWING], "diff": [SWING, SWING],
                "render": [SWING, "-o", self.path("o.png")]}
        names = [a.get("name", "") for a in read_gltf_json(SWING)["animations"]]
        listed = ", ".join(f'{i} "{n}"' for i, n in enumerate(names))
        for cmd, rest in args.items():
            with self.subTest(cmd):
                code, out, err = run(cmd, *rest, "--animation", "Nope")
                self.assertEqual(code, 2)
                self.assertEqual(err, f"gltf-bake: {SWING}: --animation Nope: no animation has that name or index "
                                      f"(the file has {listed})\n")
        self.assertFalse(os.listdir(self.tmp))

    def test_quiet_and_verbose_everywhere(self):
        for cmd in COMMANDS:
            text = help_text(cmd)
            with self.subTest(cmd):
                self.assertIn("-q,--quiet", text)
                self.assertIn("-v,--verbose", text)
        args = {"inspect": [SWING], "bake": [SWING, "-o", self.path("o.glb")], "sample": [SWING],
                "diff": [SWING, SWING], "render": [SWING, "-o", self.path("o.png"), "--tile", "32x32", "--frames", "2"]}
        for cmd, rest in args.items():
            with self.subTest(cmd):
                code, _, err = run(cmd, *rest, "-q", "-v")
                self.assertEqual((code, err), (2, "gltf-bake: -q and -v contradict each other\n"))
                code, _, err = run(cmd, *rest, "-q")
                self.assertEqual((code, err), (0, ""))
                code, _, quiet_not = run(cmd, *rest)
                code, _, verbose = run(cmd, *rest, "-v")
                self.assertEqual(code, 0)
                if cmd in ("sample", "diff", "inspect"):
                    self.assertEqual(quiet_not, "")  # their output is stdout
                if cmd != "inspect":
                    self.assertGreater(len(verbose.splitlines()), len(quiet_not.splitlines()), cmd)

    def test_render_prints_a_summary_line(self):
        png = self.path("sheet.png")
        code, _, err = run("render", SWING, "-o", png, "--tile", "48x40", "--frames", "3", "--columns", "2")
        self.assertEqual(code, 0, err)
        self.assertEqual(err, f"{SWING} -> {png} ({size_text(os.path.getsize(png))}): 3 tiles of 48x40 in 2 columns "
                              f"(" + re.search(r"\((\d+x\d+) px\)", err)[1] + " px), 0.000 .. 2.000 s, 3 frames\n")
        w, h = map(int, re.search(r"\((\d+)x(\d+) px\)", err).groups())
        with open(png, "rb") as f:
            head = f.read(24)
        self.assertEqual((int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")), (w, h))

    def test_json_keys_are_snake_case_but_gltf_names(self):
        gltf_names = {"extensionsUsed", "extensionsRequired"}
        snake = re.compile(r"^[a-z][a-z0-9_]*$")

        def keys(v, at="$"):
            if isinstance(v, dict):
                for k, x in v.items():
                    yield k, at
                    yield from keys(x, at + "." + k)
            elif isinstance(v, list):
                for x in v:
                    yield from keys(x, at + "[]")

        report = self.path("r.json")
        run("bake", SWING, "-o", self.path("o.glb"), "--report", report, "-q", check=0)
        with open(report) as f:
            outputs = {"bake --report": json.load(f)}
        outputs["inspect --json"] = json.loads(run("inspect", "--json", SWING, check=0)[1])
        outputs["sample --format json"] = json.loads(run("sample", SWING, "--format", "json", "--fps", "2", check=0)[1])
        outputs["diff --json"] = json.loads(run("diff", SWING, self.path("o.glb"), "--json", "--space", "world")[1])
        for name, doc in outputs.items():
            with self.subTest(name):
                bad = [(k, at) for k, at in keys(doc) if not snake.match(k) and k not in gltf_names]
                self.assertEqual(bad, [])

    def test_inspect_json_on_an_unreadable_file_is_json(self):
        junk = self.path("junk.glb")
        with open(junk, "wb") as f:
            f.write(b"glTF\x02\x00\x00\x00\xff\xff")
        for path in [self.path("missing.glb"), junk]:
            with self.subTest(path):
                code, out, err = run("inspect", "--json", path)
                self.assertEqual(code, 1)
                doc = json.loads(out)
                self.assertEqual(set(doc), {"file", "error"})
                self.assertEqual(doc["file"], path)
                self.assertTrue(doc["error"].startswith(path + ": "))
                self.assertEqual(err, "gltf-bake: " + doc["error"] + "\n")


def animation_data(doc):
    """Per animation and in all: count x components x component size of the accessors the
    samplers read, each accessor once."""
    comps = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
    size = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}

    def nbytes(i):
        a = doc["accessors"][i]
        return a["count"] * comps[a["type"]] * size[a["componentType"]]
    per, every = [], set()
    for anim in doc.get("animations", []):
        used = {s[k] for s in anim["samplers"] for k in ("input", "output")}
        per.append(sum(nbytes(i) for i in used))
        every |= used
    return per, sum(nbytes(i) for i in every)


class Sizes(Temp):
    def assets(self):
        found = [(SWING, [])]
        if TESTDATA and os.path.exists(os.path.join(TESTDATA, "accessors.gltf")):
            found.append((os.path.join(TESTDATA, "accessors.gltf"), [os.path.join(TESTDATA, "accessors.bin")]))
        return found

    def test_inspect_sizes(self):
        for path, extra in self.assets():
            with self.subTest(path):
                doc = read_gltf_json(path)
                per, total_anim = animation_data(doc)
                total = os.path.getsize(path) + sum(os.path.getsize(e) for e in extra)
                report = json.loads(run("inspect", "--json", path, check=0)[1])
                self.assertEqual(report["bytes"], {"total": total, "files": 1 + len(extra), "animation_data": total_anim})
                self.assertEqual([a["bytes"] for a in report["animations"]], per)
                table = run("inspect", path)[1]
                files = f" in {1 + len(extra)} files" if extra else ""
                self.assertIn(f"\nsize {size_text(total)}{files}, animation data {size_text(total_anim)}\n", table)
                for i, n in enumerate(per):
                    self.assertRegex(table, rf"\nanimation {i} .*, {re.escape(size_text(n))} of keys\n")

    def test_bake_summary_line(self):
        for path, extra in self.assets():
            for ext in (".glb", ".gltf"):
                with self.subTest(path=path, out=ext):
                    out = self.path("out" + ext)
                    code, _, err = run("bake", path, "-o", out)
                    self.assertEqual(code, 0, err)
                    written = [out] + ([self.path("out.bin")] if ext == ".gltf" else [])
                    src = read_gltf_json(path)
                    dst = read_gltf_json(out)
                    keys_in = sum(src["accessors"][a["samplers"][c["sampler"]]["input"]]["count"]
                                  for a in src["animations"] for c in a["channels"])
                    keys_out = sum(dst["accessors"][a["samplers"][c["sampler"]]["input"]]["count"]
                                   for a in dst["animations"] for c in a["channels"])
                    channels = sum(len(a["channels"]) for a in dst["animations"])
                    size_in = os.path.getsize(path) + sum(os.path.getsize(e) for e in extra)
                    size_out = sum(os.path.getsize(w) for w in written)
                    files_in = f" in {1 + len(extra)} files" if extra else ""
                    files_out = f" in {len(written)} files" if len(written) > 1 else ""
                    head = (f"{path} ({size_text(size_in)}{files_in}) -> {out} ({size_text(size_out)}{files_out}): "
                            f"{channels} channel{'s' if channels != 1 else ''} baked at 30 fps (LINEAR)")
                    line = [l for l in err.splitlines() if not l.startswith("gltf-bake: warning")][0]
                    self.assertTrue(line.startswith(head), (line, head))
                    self.assertIn(f"; {keys_in} keys in, {keys_out} out", line)


class Terminal(Temp):
    def test_binary_to_a_terminal_is_refused(self):
        for cmd, what in (("bake", "binary GLB"), ("render", "PNG bytes")):
            with self.subTest(cmd):
                master, slave = pty.openpty()
                try:
                    p = subprocess.run([BIN, cmd, SWING, "-o", "-"], stdout=slave, stderr=subprocess.PIPE, timeout=60)
                    os.set_blocking(master, False)
                    try:
                        shown = os.read(master, 65536)
                    except BlockingIOError:
                        shown = b""
                finally:
                    os.close(master)
                    os.close(slave)
                self.assertEqual(p.returncode, 2)
                self.assertIn(f"not writing {what} there", p.stderr.decode())
                self.assertNotIn(b"glTF", shown)
                self.assertNotIn(b"PNG", shown)


class Ranges(Temp):
    def test_a_range_past_the_clip_warns(self):
        out = self.path("o.glb")
        for rng, word in (("5:6", "lies outside"), ("1:3", "leaves"), ("0.5:1", None)):
            with self.subTest(rng):
                code, _, err = run("bake", SWING, "-o", out, "--range", rng)
                self.assertEqual(code, 0, err)
                warnings = [l for l in err.splitlines() if l.startswith("gltf-bake: warning")]
                if word is None:
                    self.assertEqual(warnings, [])
                else:
                    lo, hi = rng.split(":")
                    self.assertEqual(warnings, [f'gltf-bake: warning: {SWING}: animations[0] "swing": --range {lo}:{hi} {word} '
                                                "the clip's keys (0 .. 2 s); past them every channel holds its end value"])
        code, _, err = run("sample", SWING, "--range", "1:3")
        self.assertIn("leaves the clip's keys", err)
        code, _, err = run("render", SWING, "-o", self.path("o.png"), "--range", "1:3", "--frames", "2", "--tile", "32x32")
        self.assertIn("leaves the clip's keys", err)


class Renamed(Temp):
    def test_output_interpolation_and_its_old_name(self):
        new, old = self.path("new.glb"), self.path("old.glb")
        self.assertEqual(run("bake", SWING, "-o", new, "--output-interpolation", "step", "-q"), (0, "", ""))
        code, _, err = run("bake", SWING, "-o", old, "--output", "step")
        self.assertEqual(code, 0)
        self.assertIn("gltf-bake: warning: --output is deprecated", err)
        with open(new, "rb") as a, open(old, "rb") as b:
            self.assertEqual(a.read(), b.read())
        self.assertEqual(run("bake", SWING, "-o", old, "--output", "step", "-q"), (0, "", ""))
        code, _, err = run("bake", SWING, "-o", old, "--output", "step", "--output-interpolation", "cubicspline")
        self.assertEqual(code, 2)
        self.assertNotIn("--output ", help_text("bake").replace("--output-interpolation", ""))

    def test_render_out_and_its_old_name(self):
        png = self.path("a.png")
        code, _, err = run("render", SWING, "--output", png, "--frames", "1", "--tile", "32x32")
        self.assertEqual(code, 0, err)
        self.assertIn("render --output is deprecated", err)
        self.assertTrue(os.path.getsize(png) > 0)
        self.assertEqual(run("render", SWING, "--out", self.path("b.PNG"), "--frames", "1", "--tile", "32x32", "-q")[0], 0)
        self.assertEqual(run("render", SWING, "-o", self.path("c.png"), "--allow-external-uris", "--frames", "1",
                             "--tile", "32x32", "-q")[0], 0)
        code, _, err = run("render", SWING, "-o", self.path("x.jpg"))
        self.assertEqual(code, 2)
        self.assertIn("render writes PNG only", err)
        self.assertFalse(os.path.exists(self.path("x.jpg")))


if __name__ == "__main__":
    unittest.main()
