"""The generator's own stdlib checker: every generated file holds what its manifest says."""
import os
import subprocess
import sys
import unittest

from gbtest import SOURCE, TESTDATA


class Manifest(unittest.TestCase):
    def test_generated_files_match_their_manifest(self):
        if not TESTDATA or not os.path.exists(os.path.join(TESTDATA, "manifest.json")):
            self.skipTest("generated test data missing")
        p = subprocess.run([sys.executable, os.path.join(SOURCE, "data", "gen", "check_manifest.py"), TESTDATA],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout[-4000:])


if __name__ == "__main__":
    unittest.main()
