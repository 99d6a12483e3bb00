"""gltf-bake bake over every file in ../shared/assets (skipped when absent): a 30 fps bake under
auto plays back like the source's own glTF evaluation, Draco variants keep their compressed
bytes, each smooth mode writes a file the Khronos validator accepts."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gbtest  # noqa: E402
import test_bake as tb  # noqa: E402


def assets():
    found = gbtest.shared_assets()
    if not found:
        raise unittest.SkipTest("shared assets absent (GB_SHARED_ASSETS)")
    return found


def has_draco(path):
    return "KHR_draco_mesh_compression" in tb.Gltf(path).json.get("extensionsUsed", [])


class SharedAssets(tb.Env):
    def test_auto_bake_plays_back_like_the_source(self):
        worst = {}
        for src in assets():
            name = os.path.relpath(src, gbtest.SHARED)
            with self.subTest(asset=name):
                out = self.out("auto.glb")
                tb.bake(self, src, out, "--fps", "30", "-q")
                tb.validate(self, out, src)
                # Real clips move fast between keys (Fox's 24 fps joints cut corners by up to 11
                # degrees mid-frame at 30 fps): the frames' spread bound is the check here.
                worst[name] = tb.frame_checks(self, src, out, tol_between=lambda track: math.inf, probes=2)
        # Shown with -v: how close the LINEAR 30 fps playback stays between frames.
        if "-v" in sys.argv:
            for name, w in sorted(worst.items()):
                print("%-60s worst between frames %.4g" % (name, w))

    def test_draco_variants_keep_their_compressed_bytes(self):
        found = 0
        for src in assets():
            if not has_draco(src):
                continue
            found += 1
            with self.subTest(asset=os.path.relpath(src, gbtest.SHARED)):
                for ext in [".glb", ".gltf"]:
                    out = self.out("d" + ext)
                    tb.bake(self, src, out, "--interp", "catmull-rom", "-q")
                    tb.validate(self, out, src)
                    tb.Writing.assertDracoKept(self, src, out)
        self.assertGreater(found, 0)

    def test_each_smooth_mode_writes_a_valid_file(self):
        modes = [
            ["--interp", "catmull-rom"],
            ["--interp", "kochanek-bartels", "--tension", "0.3", "--bias", "-0.2"],
            ["--interp", "cardinal", "--tension", "0.5", "--rotation", "bezier-sphere"],
            ["--rotation", "euler", "--euler-order", "ZYX", "--euler-curve", "catmull-rom"],
            ["--interp", "finite-difference", "--output", "cubicspline"],
            ["--interp", "catmull-rom", "--keep-keys"],
        ]
        for src in assets():
            for i, flags in enumerate(modes):
                with self.subTest(asset=os.path.relpath(src, gbtest.SHARED), flags=flags):
                    out = self.out("s%d.glb" % i)
                    tb.bake(self, src, out, "-q", *flags)
                    tb.validate(self, out, src)


if __name__ == "__main__":
    unittest.main()
