"""A net for refactoring: `bake` of every shared asset under a fixed set of option sets gives the
committed output bytes (SHA-256) or the committed exit code. A change that is meant to alter outputs
updates tests/golden/bake/shared_hashes.json on purpose with `--update`, and says why in its commit.
Skips when ../shared/assets is absent."""
import hashlib
import json
import os
import shutil
import sys
import tempfile
import unittest

import gbtest

GOLDEN = os.path.join(gbtest.SOURCE, "tests", "golden", "bake", "shared_hashes.json")

OPTION_SETS = {
    "auto": [],
    "fps24": ["--fps", "24"],
    "smooth": ["--rotation", "bezier-sphere", "--interp", "catmull-rom"],
    "euler": ["--rotation", "euler", "--euler-order", "ZYX"],
    "cubic": ["--output", "cubicspline"],
    "kb-keys": ["--interp", "kochanek-bartels", "--tension", "0.3", "--keep-keys"],
    "q16": ["--quantize", "16"],
    "q8-step": ["--quantize", "8", "--output", "step"],
    "loop-on": ["--loop", "on", "--interp", "catmull-rom"],
    "range": ["--range", "0.25:0.75"],
    "report": ["--report", "REPORT"],
    "max-error": ["--max-error", "0.01%"],
    "max-error-meshopt": ["--max-error", "0.01%", "--compress", "meshopt"],
}


def outcome(asset, opts, work):
    out = os.path.join(os.path.dirname(asset), "out.glb")
    if os.path.exists(out):
        os.remove(out)
    args = [a if a != "REPORT" else os.path.join(work, "r.json") for a in opts]
    code, _, _ = gbtest.run("bake", asset, "-o", out, "-q", *args)
    if code != 0:
        return f"exit {code}"
    with open(out, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def compute():
    table = {}
    with tempfile.TemporaryDirectory() as work:
        # A copy, so the output sits beside its input and the bytes do not depend on where the
        # shared folder is (relative image URIs stay as they are).
        copy = os.path.join(work, "assets")
        shutil.copytree(gbtest.SHARED, copy)
        for asset in gbtest.shared_assets():
            name = os.path.relpath(asset, gbtest.SHARED)
            for key, opts in OPTION_SETS.items():
                table[f"{name} {key}"] = outcome(os.path.join(copy, name), opts, work)
    return table


class SharedHashes(unittest.TestCase):
    def test_outputs_unchanged(self):
        if not gbtest.shared_assets():
            self.skipTest("../shared/assets is absent")
        with open(GOLDEN) as f:
            want = json.load(f)
        got = compute()
        diffs = [f"{k}: {want.get(k)} -> {v}" for k, v in got.items() if want.get(k) != v]
        self.assertEqual(diffs, [], "outputs changed:\n" + "\n".join(diffs[:40]))


if __name__ == "__main__":
    if "--update" in sys.argv:
        table = compute()
        with open(GOLDEN, "w") as f:
            json.dump(table, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"wrote {len(table)} outcomes to {GOLDEN}")
    else:
        unittest.main()
