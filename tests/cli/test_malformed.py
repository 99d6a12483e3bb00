"""Every malformed asset the generator makes gets one clear line naming the file and the place,
exit code 1, and never a crash, from inspect and sample (diff's trouble code is 2)."""
import os
import unittest

from gbtest import run, manifest, TESTDATA

# What the message must say for each problem the generator records (its manifest "code").
EXPECTED = {
    "glb_truncated_header": ["GLB header", "truncated"],
    "glb_truncated_json_chunk_header": ["GLB header", "truncated"],
    "glb_truncated_json": ["GLB header", "truncated"],
    "glb_truncated_bin": ["GLB header", "truncated"],
    "glb_json_chunk_length": ["GLB JSON chunk", "runs past the end of the file"],
    "glb_bin_chunk_length": ["GLB chunk at byte", "runs past the end of the file"],
    "json_syntax": ["JSON line {line} column {column}", "syntax error"],
    "accessor_past_bufferview": ["accessors[{accessor}]", "bytes but the bufferView has"],
    "bufferview_past_buffer": ["bufferViews[{bufferView}]", "run past the end of buffer"],
    "sparse_index_out_of_range": ["accessors[{accessor}].sparse.indices", "out of range"],
    "sparse_indices_not_increasing": ["accessors[{accessor}].sparse.indices", "strictly increase"],
    "accessor_count_too_large": ["accessors[{accessor}]", "2147483647 elements need"],
    "accessor_component_type": ["accessors[{accessor}].componentType", "5130"],
    "times_not_increasing": ["animations[0]", "channels[{channel}]", "must strictly increase"],
    "time_negative": ["animations[0]", "channels[{channel}]", "negative"],
    "value_nan": ["animations[0]", "channels[{channel}]", "not finite"],
    "cubicspline_count": ["channels[{channel}]", "3 per key for CUBICSPLINE"],
    "weights_count": ["channels[{channel}]", "2 morph targets per key"],
    "channel_target_matrix": ["channels[{channel}]", "has a matrix"],
    "duplicate_channel_target": ["channels[{channel}]", "a second channel on node 0 translation"],
    "sampler_index_out_of_range": ["channels[{channel}]", "sampler index"],
    "node_index_out_of_range": ["channels[{channel}]", "node 42 is out of range"],
    "data_uri_base64": ["buffers[0].uri", "invalid base64"],
    "uri_outside_folder": ["buffers[0].uri", "leaves the asset's folder"],
    "uri_absolute": ["buffers[0].uri", "is an absolute path"],
    "uri_symlink_outside": ["buffers[0].uri", "leaves the asset's folder"],
    "draco_decode_failed": ["meshes[0].primitives[0]", "Draco decoding failed"],
}


class Malformed(unittest.TestCase):
    def setUp(self):
        self.bad = [e for e in manifest() if not e.get("loads", True)]
        self.assertGreater(len(self.bad), 20)

    def check(self, entry, args, code):
        path = os.path.join(TESTDATA, entry["file"])
        rc, out, err = run(*args(path))
        name = entry["problem"]["code"]
        self.assertEqual(rc, code, f"{entry['file']}: {err}")
        lines = err.strip().splitlines()
        self.assertEqual(len(lines), 1, f"{entry['file']}: {err}")
        self.assertTrue(lines[0].startswith(f"gltf-bake: {path}: "), lines[0])
        self.assertIn(name, EXPECTED, f"no expectation for problem {name}")
        for piece in EXPECTED[name]:
            self.assertIn(piece.format(**entry), lines[0])

    def test_inspect(self):
        for entry in self.bad:
            with self.subTest(file=entry["file"]):
                self.check(entry, lambda p: ["inspect", p], 1)
                self.check(entry, lambda p: ["inspect", "--json", p], 1)

    def test_sample(self):
        for entry in self.bad:
            with self.subTest(file=entry["file"]):
                self.check(entry, lambda p: ["sample", p], 1)

    def test_diff_exits_2(self):
        good = os.path.join(TESTDATA, "hierarchy.glb")
        for entry in self.bad:
            with self.subTest(file=entry["file"]):
                self.check(entry, lambda p: ["diff", good, p], 2)

    def test_external_uris_can_be_allowed(self):
        for entry in self.bad:
            if entry["problem"]["code"] in ("uri_outside_folder", "uri_absolute", "uri_symlink_outside"):
                path = os.path.join(TESTDATA, entry["file"])
                self.assertEqual(run("inspect", "--allow-external-uris", path)[0], 0, entry["file"])


class Warnings(unittest.TestCase):
    def test_non_unit_rotations_warn_and_load(self):
        entry = next(e for e in manifest() if e["file"] == "nonunit_rotation.gltf")
        rc, out, err = run("inspect", os.path.join(TESTDATA, entry["file"]))
        self.assertEqual(rc, 0, err)
        self.assertIn("warning:", out)
        self.assertIn("not unit length", out)
        self.assertIn("normalized", out)


if __name__ == "__main__":
    unittest.main()
