"""Small hand-written files for the edge cases a review found: each one is built here from its
own bytes, so the expected outcome is known without running gltf-bake."""
import base64
import json
import os
import shutil
import struct
import tempfile
import unittest

from gbtest import run


def gltf(times, values, path="translation", width=3, node_extra=None, extra=None, channels=None, nodes=2):
    """A document with one animated channel on node 0 (child 1), its buffer as a data URI."""
    b = struct.pack(f"<{len(times)}f", *times) + struct.pack(f"<{len(values)}f", *values)
    doc = {
        "asset": {"version": "2.0"},
        "nodes": [dict({"name": "root", "children": [1]}, **(node_extra or {}))] + [{"name": f"n{i}"} for i in range(1, nodes)],
        "buffers": [{"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}],
        "bufferViews": [{"buffer": 0, "byteLength": 4 * len(times)},
                        {"buffer": 0, "byteOffset": 4 * len(times), "byteLength": 4 * len(values)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(times), "type": "SCALAR",
                       "min": [min(times)], "max": [max(times)]},
                      {"bufferView": 1, "componentType": 5126, "count": len(values) // width,
                       "type": {1: "SCALAR", 3: "VEC3", 4: "VEC4"}[width]}],
        "animations": [{"name": "a", "samplers": [{"input": 0, "output": 1}],
                        "channels": channels or [{"sampler": 0, "target": {"node": 0, "path": path}}]}],
    }
    for k, v in (extra or {}).items():
        doc[k] = v
    return doc


class EdgeCases(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def write(self, name, doc):
        p = os.path.join(self.tmp, name)
        with open(p, "w") as f:
            json.dump(doc, f)
        return p

    def test_huge_indices_are_out_of_range_not_wrapped(self):
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["animations"][0]["channels"][0]["target"]["node"] = 4294967296
        code, _, err = run("inspect", self.write("node.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("target node 4294967296 is out of range", err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["animations"][0]["samplers"][0]["input"] = 4294967296
        code, _, err = run("inspect", self.write("input.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("names accessor 4294967296 of 2", err)

    def test_a_huge_key_time_is_refused_not_sampled(self):
        p = self.write("long.gltf", gltf([0, 0.5, 1e30], [0] * 9))
        self.assertEqual(run("inspect", p)[0], 0)  # the file is valid glTF
        for args, code in ((["sample", p], 1), (["diff", p, p], 2), (["bake", p, "-o", os.path.join(self.tmp, "o.glb")], 1)):
            rc, _, err = run(*args)
            self.assertEqual(rc, code, err)
            self.assertIn("frames, more than", err)

    def test_sampler_types_are_checked(self):
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["accessors"][0]["componentType"] = 5121
        d["accessors"][0]["normalized"] = True
        code, _, err = run("inspect", self.write("u8in.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("input accessor 0 is not FLOAT", err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["accessors"][1]["normalized"] = "yes"
        code, _, err = run("inspect", self.write("norm.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("accessors[1].normalized: must be true or false", err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["animations"][0]["samplers"][0]["interpolation"] = 5
        code, _, err = run("inspect", self.write("interp.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("interpolation is not a string", err)

    def test_pointer_channels_follow_the_rules_of_their_target(self):
        ptr = lambda p: {"sampler": 0, "target": {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": p}}}}
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1], channels=[ptr("/nodes/0/translation"), {"sampler": 0, "target": {"node": 0, "path": "translation"}}])
        code, _, err = run("inspect", self.write("dup.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("a second channel on node 0 translation", err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1, 1, 1], width=4, channels=[ptr("/nodes/0/translation")])
        code, _, err = run("inspect", self.write("width.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("has 4 values per key, translation needs 3", err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1], channels=[ptr("/nodes/7/translation")])
        code, _, err = run("inspect", self.write("range.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("target node 7 is out of range", err)

    def test_diff_matches_pointer_and_plain_forms_and_compares_material_pointers(self):
        ptr = lambda p: {"sampler": 0, "target": {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": p}}}}
        plain = self.write("plain.gltf", gltf([0, 1], [0, 0, 0, 1, 2, 3]))
        pointer = self.write("pointer.gltf", gltf([0, 1], [0, 0, 0, 1, 2, 3], channels=[ptr("/nodes/0/translation")]))
        code, out, err = run("diff", plain, pointer, "--json")
        self.assertEqual(code, 0, out + err)
        self.assertEqual(len(json.loads(out)["animations"][0]["channels"]), 1)
        mat = {"materials": [{"emissiveFactor": [0, 0, 0]}]}
        a = self.write("ma.gltf", gltf([0, 1], [0, 0, 0, 1, 1, 1], channels=[ptr("/materials/0/emissiveFactor")], extra=mat))
        b = self.write("mb.gltf", gltf([0, 1], [0, 0, 0, 1, 0.5, 1], channels=[ptr("/materials/0/emissiveFactor")], extra=mat))
        code, out, err = run("diff", a, b, "--json")
        self.assertEqual(code, 1, err)
        ch = json.loads(out)["animations"][0]["channels"]
        self.assertEqual(len(ch), 1)
        self.assertAlmostEqual(ch[0]["max"], 0.5, places=6)

    def test_sample_prints_a_matrix_node_as_its_matrix(self):
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["nodes"][1]["matrix"] = [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 5, 6, 7, 1]
        code, out, err = run("sample", self.write("m.gltf", d), "--nodes", "n1", "--times", "0")
        self.assertEqual(code, 0, err)
        row = out.splitlines()[1].split(",")
        self.assertEqual([float(x) for x in row[4:7]], [5, 6, 7])
        self.assertEqual([float(x) for x in row[11:14]], [2, 2, 2])

    def test_inspect_reports_hierarchy_errors(self):
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["nodes"][1]["children"] = [0]  # a cycle
        code, out, err = run("inspect", self.write("cycle.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("nodes[", err)

    def test_inspect_names_the_place_of_mesh_accessor_errors(self):
        # inspect also builds meshes through tinygltf, whose messages name no place: ours come first.
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["accessors"].append({"componentType": 5126, "count": "3", "type": "VEC3"})
        code, _, err = run("inspect", self.write("count.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("accessors[2].count: must be a non-negative integer", err)

    def test_sample_names_that_match_nothing_are_usage_errors(self):
        p = self.write("ok.gltf", gltf([0, 1], [0, 0, 0, 1, 1, 1]))
        self.assertEqual(run("sample", p, "--animation", "7")[0], 2)
        self.assertEqual(run("sample", p, "--nodes", "nope")[0], 2)

    def test_malformed_json_numbers_and_data_uris_name_the_place(self):
        p = os.path.join(self.tmp, "big.gltf")
        with open(p, "w") as f:
            f.write('{"asset":{"version":"2.0"},"x":1e999999}')
        code, _, err = run("inspect", p)
        self.assertEqual(code, 1)
        self.assertTrue(err.startswith(f"gltf-bake: {p}: JSON"), err)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1])
        d["buffers"][0]["uri"] = "data:,"
        code, _, err = run("inspect", self.write("datauri.gltf", d))
        self.assertEqual(code, 1)
        self.assertIn("buffers[0].uri: data URI is not base64", err)
        code, _, err = run("diff", p, p)
        self.assertEqual(code, 2)

    def test_unknown_required_extensions_warn_and_meshopt_is_read(self):
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1], extra={"extensionsUsed": ["KHR_bogus"], "extensionsRequired": ["KHR_bogus"]})
        code, out, err = run("inspect", self.write("bogus.gltf", d))
        self.assertEqual(code, 0, err)
        self.assertIn("KHR_bogus is not interpreted by gltf-bake", out)
        d = gltf([0, 1], [0, 0, 0, 1, 1, 1], extra={"extensionsUsed": ["EXT_meshopt_compression"],
                                                    "extensionsRequired": ["EXT_meshopt_compression"]})
        code, _, err = run("inspect", self.write("meshopt.gltf", d))
        self.assertEqual(code, 0, err)  # declared, no view compressed: nothing to decode

    def test_tight_strides_on_kept_animation_views_are_dropped_and_others_kept(self):
        """The spec forbids byteStride on animation sampler views (exporters write it anyway). A
        stride equal to the element size (4 for times, 12 for VEC3) goes, with the bytes as they
        were; an interleaved one (24 over VEC3) cannot go without moving bytes and stays."""
        d = gltf([0, 1], [0, 0, 0, 1, 2, 3])
        d["bufferViews"][0]["byteStride"] = 4
        d["bufferViews"][1]["byteStride"] = 12
        d["animations"].append({"name": "b", "samplers": [{"input": 0, "output": 1}],
                                "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]})
        out = os.path.join(self.tmp, "out.gltf")
        code, _, err = run("bake", self.write("strided.gltf", d), "-o", out, "--animation", "b", "--embed")
        self.assertEqual(code, 0, err)
        self.assertIn("byteStride 4 dropped", err)
        self.assertIn("byteStride 12 dropped", err)
        with open(out) as f:
            o = json.load(f)
        kept = o["animations"][0]
        self.assertEqual(kept["name"], "a")
        data = base64.b64decode(o["buffers"][0]["uri"].split(",", 1)[1])
        for acc, want in ((kept["samplers"][0]["input"], [0, 1]), (kept["samplers"][0]["output"], [0, 0, 0, 1, 2, 3])):
            view = o["bufferViews"][o["accessors"][acc]["bufferView"]]
            self.assertNotIn("byteStride", view)
            at = view.get("byteOffset", 0) + o["accessors"][acc].get("byteOffset", 0)
            self.assertEqual(list(struct.unpack_from(f"<{len(want)}f", data, at)), want)
        # Interleaved: times and values share one view of stride 24 (VEC3 at 0, a float at 12).
        b = struct.pack("<3f3f", 0, 0, 0, 1, 2, 3) + struct.pack("<2f", 0, 1)
        d = gltf([0, 1], [0, 0, 0, 1, 2, 3])
        d["buffers"][0] = {"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}
        d["bufferViews"] = [{"buffer": 0, "byteOffset": 24, "byteLength": 8}, {"buffer": 0, "byteLength": 24, "byteStride": 24}]
        d["accessors"][1]["count"] = 1
        d["accessors"][0]["count"] = 1
        d["accessors"][0]["min"], d["accessors"][0]["max"] = [0], [0]
        d["animations"].append({"name": "b", "samplers": [{"input": 0, "output": 1}],
                                "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]})
        code, _, err = run("bake", self.write("interleaved.gltf", d), "-o", out, "--animation", "b", "--embed")
        self.assertEqual(code, 0, err)
        self.assertNotIn("byteStride 24 dropped", err)


if __name__ == "__main__":
    unittest.main()
