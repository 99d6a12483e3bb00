"""The Makefile in docs/cli-sample-diff.md runs as documented: golden files made once, check passes,
and a change in the bake flags makes the check fail."""
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from gbtest import BIN, SOURCE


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


if __name__ == "__main__":
    unittest.main()
