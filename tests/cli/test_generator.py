"""The generator is the source of every test asset and of the committed samples: it must be
deterministic, and data/samples/ must be exactly what it makes."""
import filecmp
import os
import subprocess
import tempfile
import unittest

from gbtest import SOURCE

GEN = os.environ.get("GB_GEN", "")


def files_under(root):
    out = []
    for d, _, names in os.walk(root):
        for n in names:
            out.append(os.path.relpath(os.path.join(d, n), root))
    return sorted(out)


class Generator(unittest.TestCase):
    def setUp(self):
        if not GEN or not os.path.exists(GEN):
            self.skipTest("gltf-bake-gen not built")

    def test_committed_samples_are_what_the_generator_makes(self):
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([GEN, "--samples", tmp], check=True, capture_output=True)
            committed = os.path.join(SOURCE, "data", "samples")
            made = files_under(tmp)
            self.assertTrue(made)
            self.assertEqual(made, [f for f in files_under(committed) if f in made])
            for f in made:
                self.assertTrue(filecmp.cmp(os.path.join(tmp, f), os.path.join(committed, f), shallow=False), f)

    def test_two_runs_give_the_same_bytes(self):
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            subprocess.run([GEN, "--out", a], check=True, capture_output=True)
            subprocess.run([GEN, "--out", b], check=True, capture_output=True)
            fa, fb = files_under(a), files_under(b)
            self.assertEqual(fa, fb)
            self.assertGreater(len(fa), 40)
            for f in fa:
                pa, pb = os.path.join(a, f), os.path.join(b, f)
                if os.path.islink(pa):
                    continue
                with open(pa, "rb") as x, open(pb, "rb") as y:
                    da, db = x.read(), y.read()
                # The manifest and the absolute-URI case name the folder they were written to.
                da, db = da.replace(a.encode(), b"DIR"), db.replace(b.encode(), b"DIR")
                self.assertEqual(da, db, f)


if __name__ == "__main__":
    unittest.main()
