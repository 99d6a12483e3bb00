"""The build files in the docs run as documented: the Makefile of docs/cli-sample-diff.md (golden
files made once, check passes, a change in the bake flags makes the check fail) and the Ninja file
of docs/cli-bake.md (depfiles read with deps = gcc: a second run does nothing, touching a buffer
rebakes exactly the outputs that read it)."""
import os
import re
import time
import shutil
import subprocess
import tempfile
import unittest

from gbtest import BIN, SOURCE, TESTDATA


class DocsMakefile(unittest.TestCase):
    def setUp(self):
        if not shutil.which("make"):
            self.skipTest("make is not installed")
        with open(os.path.join(SOURCE, "docs", "cli-sample-diff.md")) as f:
            text = f.read()
        self.makefile = re.search(r"```make\n(.*?)```", text, re.S).group(1)
        self.tmp = tempfile.mkdtemp()
        shutil.copy(os.path.join(SOURCE, "data", "samples", "swing.glb"), self.tmp)
        with open(os.path.join(self.tmp, "Makefile"), "w") as f:
            f.write(self.makefile)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def make(self, *args):
        binary = os.path.abspath(BIN) if os.sep in BIN else BIN  # make runs in another folder
        return subprocess.run(["make", "-s", f"GLTF_BAKE={binary}", *args], cwd=self.tmp, capture_output=True, text=True)

    def test_golden_check_passes_then_catches_a_change(self):
        self.assertEqual(self.make("golden").returncode, 0)
        p = self.make("check")
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        # The depfile names the source, so touching it rebakes.
        with open(os.path.join(self.tmp, "swing-baked.glb.d")) as f:
            self.assertIn("swing.glb", f.read())
        p = self.make("-B", "check", "BAKE_FLAGS=--fps 60 --rotation bezier-sphere --translation kochanek-bartels --loop on --tension 0.5")
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("swing-baked.csv", p.stdout + p.stderr)



class DocsNinja(unittest.TestCase):
    def setUp(self):
        if not shutil.which("ninja"):
            self.skipTest("ninja is not installed")
        if not TESTDATA or not os.path.exists(os.path.join(TESTDATA, "loop_closed.gltf")):
            self.skipTest("generated test data missing (run through ctest)")
        with open(os.path.join(SOURCE, "docs", "cli-bake.md")) as f:
            text = f.read()
        ninja = re.search(r"```ninja\n(.*?)```", text, re.S).group(1)
        binary = os.path.abspath(BIN) if os.sep in BIN else BIN
        # The one line the docs ask a reader to set.
        self.assertIn("\ngltf_bake = gltf-bake\n", "\n" + ninja)
        ninja = ninja.replace("gltf_bake = gltf-bake\n", f"gltf_bake = {binary}\n", 1)
        self.tmp = tempfile.mkdtemp()
        os.makedirs(os.path.join(self.tmp, "src"))
        shutil.copy(os.path.join(SOURCE, "data", "samples", "swing.glb"), os.path.join(self.tmp, "src"))
        for name in ("loop_closed.gltf", "loop_closed.bin"):
            shutil.copy(os.path.join(TESTDATA, name), os.path.join(self.tmp, "src"))
        with open(os.path.join(self.tmp, "build.ninja"), "w") as f:
            f.write(ninja)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def ninja(self, *args):
        p = subprocess.run(["ninja", "-d", "explain", *args], cwd=self.tmp, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        return p.stdout + p.stderr

    def rebuilt(self, out):
        return sorted(set(re.findall(r"bake (baked/\S+)", out)))

    def test_depfiles_make_ninja_exact(self):
        outs = ["baked/loop.glb", "baked/loop.gltf", "baked/swing.glb"]
        self.assertEqual(self.rebuilt(self.ninja()), outs)
        for o in outs:
            self.assertTrue(os.path.getsize(os.path.join(self.tmp, o)) > 0)
        self.assertIn("no work to do", self.ninja())
        # Ninja kept what each depfile said (and removed the depfiles, deps = gcc).
        deps = subprocess.run(["ninja", "-t", "deps", "baked/loop.glb"], cwd=self.tmp, capture_output=True, text=True).stdout
        self.assertIn("src/loop_closed.bin", deps)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "baked", "loop.glb.d")))
        # The .bin is read by two outputs, neither of which names it in build.ninja: make it the
        # one file newer than the outputs (the rest moved back in time, no sleeping).
        now = time.time()
        for rel, age in [("src/swing.glb", 20), ("src/loop_closed.gltf", 20)] + [(o, 10) for o in outs + ["baked/loop.bin"]]:
            os.utime(os.path.join(self.tmp, rel), (now - age, now - age))
        os.utime(os.path.join(self.tmp, "src", "loop_closed.bin"), (now - 5, now - 5))
        self.assertEqual(self.rebuilt(self.ninja()), ["baked/loop.glb", "baked/loop.gltf"])
        self.assertIn("no work to do", self.ninja())
        # The same inputs and flags give the same bytes: a clean rebuild changes nothing.
        def read(rel):
            with open(os.path.join(self.tmp, rel), "rb") as f:
                return f.read()
        before = {o: read(o) for o in outs + ["baked/loop.bin"]}
        self.ninja("-t", "clean")
        self.ninja()
        for o, data in before.items():
            self.assertEqual(read(o), data, o)


if __name__ == "__main__":
    unittest.main()
