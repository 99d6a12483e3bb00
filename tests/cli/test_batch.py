"""Batch mode (issue 13): many inputs in one process on worker threads. The independent expectation
is the single-file command: a batch writes byte for byte what separate runs write (outputs,
.bin files, copied images, reports, depfiles) and prints what they print, in input order, at any
-j; a failing input is named and leaves nothing behind while the others are written."""
import json
import os
import re
import shutil
import struct
import subprocess
import tempfile
import unittest
import zlib

from gbtest import BIN, SOURCE, TESTDATA

SWING = os.path.join(SOURCE, "data", "samples", "swing.glb")
GOOD = ["accessors.glb", "hierarchy.glb", "morph_grows.glb", "skinned_arm.glb", "accessors.gltf",
        "accessors_embedded.gltf", "loop_closed.gltf", "pointer.gltf", "step_edges.gltf", "strided.gltf"]


def bake(cwd, *args):
    p = subprocess.run([os.path.abspath(BIN), "bake", *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def tree(folder):
    """{relative path: bytes} of every file under folder."""
    out = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                out[os.path.relpath(path, folder)] = f.read()
    return out


def png(rgb):
    """A 2x2 PNG of one colour, written here with zlib (no gltf-bake code involved)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + bytes(rgb) * 2 for _ in range(2))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


class Batch(unittest.TestCase):
    def setUp(self):
        if not TESTDATA or not os.path.exists(os.path.join(TESTDATA, "manifest.json")):
            self.skipTest("generated test data missing (run through ctest)")
        self.tmp = tempfile.mkdtemp()
        self.inputs = [SWING] + [os.path.join(TESTDATA, n) for n in GOOD]

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def folder(self, name):
        path = os.path.join(self.tmp, name)
        os.makedirs(path, exist_ok=True)
        return path

    def singles(self, name, inputs, *flags):
        """Each input in its own process, written where the batch writes it (cwd/out/NAME)."""
        cwd = self.folder(name)
        os.makedirs(os.path.join(cwd, "out"), exist_ok=True)
        err = ""
        for path in inputs:
            code, _, e = bake(cwd, path, "-o", os.path.join("out", os.path.basename(path)), *flags)
            self.assertEqual(code, 0, e)
            err += e
        return cwd, err

    def test_a_batch_writes_and_prints_what_separate_runs_do_at_any_j(self):
        flags = ["--report", "{}.json", "--depfile", "{}.d", "--interp", "catmull-rom", "--fps", "24"]
        one, err_one = self.singles("single", self.inputs, *flags)
        expected = tree(os.path.join(one, "out"))
        self.assertEqual(len([k for k in expected if k.endswith(".d")]), len(self.inputs))
        for jobs in ("1", "3"):
            with self.subTest(jobs=jobs):
                cwd = self.folder("batch" + jobs)
                code, out, err = bake(cwd, *self.inputs, "--out-dir", "out", "-j", jobs, *flags)
                self.assertEqual(code, 0, err)
                self.assertEqual(out, "")
                self.assertEqual(tree(os.path.join(cwd, "out")), expected)
                lines = err.splitlines()
                self.assertEqual("\n".join(lines[:-1]) + "\n", err_one)
                written = sum(len(v) for k, v in expected.items() if not k.endswith((".json", ".d")))
                self.assertRegex(lines[-1], rf"^gltf-bake: {len(self.inputs)} files: {len(self.inputs)} baked; .+ -> "
                                            rf"{re.escape(self.size_text(written))}$")

    @staticmethod
    def size_text(n):
        v, units, u = n / 1024, ["KiB", "MiB"], 0
        while v >= 1024 and u < 1:
            v, u = v / 1024, u + 1
        return ("%.0f" if v >= 100 else "%.1f" if v >= 10 else "%.2f") % v + " " + units[u]

    def test_failures_are_named_and_leave_nothing_while_the_rest_is_written(self):
        bad = os.path.join(TESTDATA, "bad", "bad_json.gltf")
        inputs = [SWING, "missing.glb", bad, os.path.join(TESTDATA, "hierarchy.glb")]
        cwd = self.folder("run")
        code, _, err = bake(cwd, *inputs, "--out-dir", "out", "-j", "2", "--depfile", "{}.d")
        self.assertEqual(code, 1)
        # Warnings (hierarchy.glb's grid cuts its corners) are their own lines; the rest is the story.
        lines = [line for line in err.splitlines() if not line.startswith("gltf-bake: warning: ")]
        self.assertEqual(len(lines), 5, err)
        self.assertTrue(lines[0].startswith(f"{SWING} ("))
        self.assertEqual(lines[1], "gltf-bake: missing.glb: No such file or directory")
        self.assertTrue(lines[2].startswith(f"gltf-bake: {bad}: "), lines[2])
        self.assertTrue(lines[3].startswith(f"{inputs[3]} ("))
        self.assertEqual(lines[4].split(";")[0], f"gltf-bake: 4 files: 2 baked, 2 failed (missing.glb, {bad})")
        self.assertEqual(sorted(os.listdir(os.path.join(cwd, "out"))),
                         ["hierarchy.glb", "hierarchy.glb.d", "swing.glb", "swing.glb.d"])
        # A file that does not fit the options (no animation named so) is a usage error: exit 2.
        code, _, err = bake(cwd, SWING, os.path.join(TESTDATA, "hierarchy.glb"), "--out-dir", "out2", "--animation", "swing")
        self.assertEqual(code, 2, err)
        self.assertIn("--animation swing: no animation has that name", err)
        self.assertEqual(os.listdir(os.path.join(cwd, "out2")), ["swing.glb"])

    def test_naming_mistakes_are_usage_errors_before_anything_is_read(self):
        cwd = self.folder("run")
        os.makedirs(os.path.join(cwd, "a"))
        os.makedirs(os.path.join(cwd, "b"))
        for d in ("a", "b"):
            shutil.copy(SWING, os.path.join(cwd, d, "x.glb"))
        cases = [
            ([SWING, SWING, "-o", "o.glb"], "2 inputs need --out-dir DIR"),
            ([SWING, "a/x.glb", "--out-dir", "out", "--report", "r.json"], "put {} (the output's path) in it"),
            ([SWING, "a/x.glb", "--out-dir", "out", "--depfile", "-"], "--depfile - with several inputs"),
            (["a/x.glb", "b/x.glb", "--out-dir", "out"], "a/x.glb and b/x.glb would both write out/x.glb"),
            (["a/x.glb", "--out-dir", "a"], "would replace the input a/x.glb"),
            ([SWING, "-", "--out-dir", "out"], "standard input needs -o OUT"),
            ([SWING, "--out-dir", "out", "-j", "-1"], "-j -1: give 1 to 1024 worker threads"),
            ([SWING, "--out-dir", "out", "--out-ext", "fbx"], "--out-ext fbx: choose glb or gltf"),
            ([SWING, "-o", "o.glb", "--out-dir", "out"], "-o and --out-dir exclude each other"),
        ]
        for args, message in cases:
            with self.subTest(args=args):
                code, _, err = bake(cwd, *args)
                self.assertEqual(code, 2, err)
                self.assertEqual(err.count("\n"), 1, err)
                self.assertIn(message, err)
        self.assertEqual(sorted(os.listdir(cwd)), ["a", "b"])
        self.assertEqual(os.listdir(os.path.join(cwd, "a")), ["x.glb"])

    def test_gltf_outputs_sharing_a_folder_name_their_images_the_same_at_any_j(self):
        src = self.folder("src")
        with open(os.path.join(TESTDATA, "loop_closed.gltf")) as f:
            doc = json.load(f)
        doc["images"] = [{"uri": "tex.png"}]
        names = []
        for i, colour in enumerate([(255, 0, 0), (0, 0, 255), (255, 0, 0), (0, 255, 0)]):
            d = os.path.join(src, f"s{i}")
            os.makedirs(d)
            shutil.copy(os.path.join(TESTDATA, "loop_closed.bin"), d)
            with open(os.path.join(d, "tex.png"), "wb") as f:
                f.write(png(colour))
            with open(os.path.join(d, f"anim{i}.gltf"), "w") as f:
                json.dump(doc, f)
            names.append(os.path.join(d, f"anim{i}.gltf"))
        one, _ = self.singles("single", names, "-q")
        expected = tree(os.path.join(one, "out"))
        # Each output names an image with its own source's bytes; equal bytes share one file.
        for i, path in enumerate(names):
            out = json.loads(expected[f"anim{i}.gltf"])
            with open(os.path.join(os.path.dirname(path), "tex.png"), "rb") as f:
                self.assertEqual(expected[out["images"][0]["uri"]], f.read())
        self.assertEqual(len([k for k in expected if k.endswith(".png")]), 3)
        for rounds in range(3):
            for jobs in ("1", "4"):
                cwd = self.folder(f"batch{rounds}{jobs}")
                code, _, err = bake(cwd, *names, "--out-dir", "out", "-j", jobs, "-q")
                self.assertEqual(code, 0, err)
                self.assertEqual(tree(os.path.join(cwd, "out")), expected, f"-j {jobs}, round {rounds}")

    def test_inspect_several_files(self):
        files = [SWING, "missing.glb", os.path.join(TESTDATA, "loop_closed.gltf")]
        code, out, err = self._run("inspect", *files, "--json", "-j", "2")
        self.assertEqual(code, 1)
        doc = json.loads(out)
        self.assertEqual([d["file"] for d in doc], files)
        for i in (0, 2):
            self.assertEqual(doc[i], json.loads(self._run("inspect", files[i], "--json")[1]))
        self.assertEqual(doc[1], {"file": "missing.glb", "error": "missing.glb: No such file or directory"})
        code, out, err = self._run("inspect", files[0], files[2], "-j", "2")
        self.assertEqual(code, 0, err)
        self.assertEqual(out, self._run("inspect", files[0])[1] + "\n" + self._run("inspect", files[2])[1])

    def test_render_several_files(self):
        files = [SWING, os.path.join(TESTDATA, "hierarchy.glb")]
        flags = ["--frames", "2", "--tile", "40x32"]
        code, _, err = self._run("render", *files, "--out-dir", os.path.join(self.tmp, "sheets"), *flags)
        self.assertEqual(code, 0, err)
        self.assertIn("gltf-bake: 2 files: 2 rendered", err)
        for path in files:
            one = os.path.join(self.tmp, "one.png")
            self.assertEqual(self._run("render", path, "-o", one, *flags, "-q")[0], 0)
            name = os.path.splitext(os.path.basename(path))[0] + ".png"
            with open(one, "rb") as a, open(os.path.join(self.tmp, "sheets", name), "rb") as b:
                self.assertEqual(a.read(), b.read())

    def _run(self, *args):
        p = subprocess.run([os.path.abspath(BIN), *args], cwd=self.tmp, capture_output=True, text=True, timeout=300)
        return p.returncode, p.stdout, p.stderr


if __name__ == "__main__":
    unittest.main()
