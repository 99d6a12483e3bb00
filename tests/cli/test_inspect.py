"""gltf-bake inspect: counts checked against the files' own JSON, errors and exit codes."""
import json
import os
import unittest

from gbtest import run, read_gltf_json, shared_assets, SHARED


class SharedAssets(unittest.TestCase):
    def setUp(self):
        self.assets = shared_assets()
        if not self.assets:
            self.skipTest("../shared/assets is absent")

    def test_counts_match_plain_json(self):
        for path in self.assets:
            with self.subTest(path=os.path.relpath(path, SHARED)):
                code, out, err = run("inspect", "--json", path)
                self.assertEqual(code, 0, err)
                report = json.loads(out)
                doc = read_gltf_json(path)
                anims = doc.get("animations", [])
                self.assertEqual(len(report["animations"]), len(anims))
                for a, ra in zip(anims, report["animations"]):
                    self.assertEqual(ra["channel_count"], len(a["channels"]))
                    # Every channel with a target node or a pointer reads.
                    expected = [i for i, c in enumerate(a["channels"])
                                if "node" in c["target"] or c["target"]["path"] == "pointer"]
                    self.assertEqual([c["index"] for c in ra["channels"]], expected)
                    for rc in ra["channels"]:
                        sampler = a["samplers"][a["channels"][rc["index"]]["sampler"]]
                        acc = doc["accessors"][sampler["input"]]
                        self.assertEqual(rc["keys"], acc["count"])
                        self.assertEqual(rc["interpolation"], sampler.get("interpolation", "LINEAR"))
                        if "min" in acc and "max" in acc:
                            self.assertAlmostEqual(rc["start"], acc["min"][0], places=4)
                            self.assertAlmostEqual(rc["end"], acc["max"][0], places=4)
                self.assertFalse([p for p in report["problems"] if p["severity"] == "error"])

    def test_draco_variants_decode(self):
        draco = [p for p in self.assets if "glTF-Draco" in p]
        self.assertTrue(draco)
        for path in draco:
            with self.subTest(path=path):
                code, out, err = run("inspect", "--json", path)
                self.assertEqual(code, 0, err)
                self.assertGreater(json.loads(out)["counts"]["draco_primitives"], 0)

    def test_table_names_every_animation(self):
        path = os.path.join(SHARED, "InterpolationTest", "InterpolationTest.gltf")
        code, out, err = run("inspect", path, check=0)
        for name in ["Step Scale", "Linear Rotation", "CubicSpline Translation"]:
            self.assertIn(f'"{name}"', out)
        self.assertIn("CUBICSPLINE", out)

    def test_standard_input(self):
        path = os.path.join(SHARED, "BoxAnimated", "BoxAnimated.glb")
        with open(path, "rb") as f:
            data = f.read()
        code, out, err = run("inspect", "--json", "-", stdin=data, check=0)
        self.assertEqual(json.loads(out)["format"], "glb")
        self.assertEqual(json.loads(out)["animations"][0]["channels"][1]["keys"], 4)


class Usage(unittest.TestCase):
    def test_usage_errors_exit_2(self):
        self.assertEqual(run()[0], 2)
        self.assertEqual(run("inspect")[0], 2)
        self.assertEqual(run("inspect", "--no-such-flag", "x.glb")[0], 2)
        self.assertEqual(run("no-such-command")[0], 2)

    def test_help_and_version_exit_0(self):
        code, out, _ = run("--help")
        self.assertEqual(code, 0)
        self.assertIn("inspect", out)
        code, out, _ = run("--version")
        self.assertEqual(code, 0)
        self.assertIn("gltf-bake", out)

    def test_missing_file_is_one_line(self):
        code, out, err = run("inspect", "/nonexistent/dir/x.glb")
        self.assertEqual(code, 1)
        self.assertEqual(len(err.strip().splitlines()), 1)
        self.assertIn("/nonexistent/dir/x.glb", err)


if __name__ == "__main__":
    unittest.main()
