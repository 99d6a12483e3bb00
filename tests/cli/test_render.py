"""gltf-bake render: sheet geometry, exit codes, determinism, the interpolation flags reaching the
pixels, --compare, and every shared asset rendering. PNGs are decoded here with zlib alone."""
import math
import os
import struct
import subprocess
import tempfile
import unittest
import zlib

from gbtest import BIN, TESTDATA, run, shared_assets, SHARED


def decode_png(data):
    """(width, height, rows of RGBA bytes) for the 8-bit RGBA non-interlaced PNGs render writes."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, ctype, interlace) == (8, 6, 0)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * 4, [], bytearray(w * 4)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):  # PNG filter types 1..4 (RFC 2083, 6.3)
            a = line[x - 4] if x >= 4 else 0
            b, c = prev[x], (prev[x - 4] if x >= 4 else 0)
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, rows


def srgb_byte(c):
    """IEC 61966-2-1: linear 0..1 (clamped) to an sRGB byte."""
    c = min(max(c, 0.0), 1.0)
    return round(255 * (12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055))


def tile(png, col, row, tw, th, top=0):
    """The bytes of one tile, row by row, less its first row and column (where separators run)."""
    _, _, rows = png
    return b"".join(r[(col * tw + 1) * 4:(col + 1) * tw * 4] for r in rows[top + row * th + 1:top + (row + 1) * th])


class Base(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.box = os.path.join(TESTDATA, "red_box_moves_right.glb")
        if not TESTDATA or not os.path.exists(self.box):
            self.skipTest("generated test data missing (run through ctest)")

    def tearDown(self):
        self.tmp.cleanup()

    def out(self, name="s.png"):
        return os.path.join(self.tmp.name, name)

    def render(self, *args, env=None, path=None):
        out = self.out()
        if env is None:
            code, _, err = run("render", path or self.box, "-o", out, *args)
        else:
            p = subprocess.run([BIN, "render", path or self.box, "-o", out, *map(str, args)],
                               capture_output=True, env={**os.environ, **env}, timeout=300)
            code, err = p.returncode, p.stderr.decode()
        self.assertEqual(code, 0, err)
        with open(out, "rb") as f:
            return f.read()


class Geometry(Base):
    def test_size_follows_tiles_and_columns(self):
        w, h, _ = decode_png(self.render("--frames", 6, "--columns", 3, "--tile", "64x48", "--labels", "off"))
        self.assertEqual((w, h), (192, 96))

    def test_title_adds_height_with_labels(self):
        w, h, _ = decode_png(self.render("--frames", 4, "--tile", "64x64"))
        self.assertEqual(w, 256)
        self.assertGreater(h, 64)

    def test_fps_gives_one_tile_per_frame(self):
        # 1 s at 4 fps: frames at 0, 0.25, 0.5, 0.75, 1.
        w, h, _ = decode_png(self.render("--fps", 4, "--columns", 10, "--tile", "32x32", "--labels", "off"))
        self.assertEqual((w, h), (5 * 32, 32))

    def test_range_limits_the_span(self):
        # --range 0.25:0.75 at 4 fps: three frames.
        w, _, _ = decode_png(self.render("--range", "0.25:0.75", "--fps", 4, "--columns", 10, "--tile", "32x32",
                                         "--labels", "off"))
        self.assertEqual(w, 3 * 32)

    def test_compare_puts_a_row_beneath_with_the_same_view(self):
        png = decode_png(self.render("--frames", 3, "--tile", "48x48", "--labels", "off", "--compare", self.box))
        self.assertEqual(png[:2], (144, 96))
        for i in range(3):  # the same file at the same times through the same camera
            self.assertEqual(tile(png, i, 0, 48, 48), tile(png, i, 1, 48, 48), f"tile {i}")

    def test_standard_output(self):
        code = subprocess.run([BIN, "render", self.box, "-o", "-", "--frames", "2", "--tile", "32x32"],
                              capture_output=True, timeout=120)
        self.assertEqual(code.returncode, 0, code.stderr)
        self.assertEqual(code.stdout[:8], b"\x89PNG\r\n\x1a\n")


class Pixels(Base):
    def red_centroid(self, png, i, t):
        data = tile(png, i, 0, t, t)
        total = count = 0
        for k in range(0, len(data), 4):
            r, g, b = data[k], data[k + 1], data[k + 2]
            if r > g + 50 and r > b + 50:
                total += (k // 4) % (t - 1)
                count += 1
        self.assertGreater(count, 30)
        return total / count

    def test_box_moves_right(self):
        png = decode_png(self.render("--frames", 4, "--tile", "64x64", "--labels", "off", "--grid", "off"))
        c = [self.red_centroid(png, i, 64) for i in range(4)]
        self.assertEqual(c, sorted(c))
        self.assertGreater(c[-1] - c[0], 15)

    def test_step_holds_the_first_key(self):
        # Keys at t = 0 and 1: with --interp step the box stays put at 0.5 s, with linear it moves.
        args = ("--frames", 3, "--tile", "48x48", "--labels", "off", "--grid", "off")
        step = decode_png(self.render(*args, "--interp", "step"))
        self.assertEqual(tile(step, 0, 0, 48, 48), tile(step, 1, 0, 48, 48))
        self.assertNotEqual(tile(step, 1, 0, 48, 48), tile(step, 2, 0, 48, 48))
        lin = decode_png(self.render(*args))
        self.assertNotEqual(tile(lin, 0, 0, 48, 48), tile(lin, 1, 0, 48, 48))

    def test_trail_draws_a_path(self):
        args = ("--frames", 2, "--tile", "64x64", "--labels", "off", "--grid", "off")
        plain, trail = self.render(*args), self.render(*args, "--trail", "red_box")
        self.assertNotEqual(decode_png(plain)[2], decode_png(trail)[2])

    def test_background_colour(self):
        png = decode_png(self.render("--frames", 1, "--tile", "32x32", "--labels", "off", "--grid", "off",
                                     "--background", "#102030", "--range", "0:0"))
        self.assertEqual(png[2][0][:4], bytes([0x10, 0x20, 0x30, 255]))  # a corner the box does not reach

    def test_same_bytes_whatever_the_thread_count(self):
        args = ("--frames", 4, "--tile", "96x96")
        one = self.render(*args, env={"LP_NUM_THREADS": "1"})
        four = self.render(*args, env={"LP_NUM_THREADS": "4"})
        self.assertEqual(one, four)


class Errors(Base):
    def expect(self, code, *args, path=None, contains=None):
        out = self.out("e.png")
        c, _, err = run("render", path or self.box, "-o", out, *args)
        self.assertEqual(c, code, err)
        self.assertFalse(os.path.exists(out), "no sheet after an error")
        if contains:
            self.assertIn(contains, err)

    def test_usage(self):
        self.expect(2, "--frames", 4, "--fps", 10)
        self.expect(2, "--tile", "12")
        self.expect(2, "--tile", "8x8")
        self.expect(2, "--background", "nope")
        self.expect(2, "--camera", "10,100")
        self.expect(2, "--range", "2:1")
        self.expect(2, "--labels", "maybe")
        self.expect(2, "--camera", "red_box", contains="no camera")
        self.expect(2, "--trail", "nobody")
        self.expect(2, "--translation", "slerp")
        # An animation that does not exist is a usage error in every command (anim's one selector).
        self.expect(2, "--animation", "7")
        self.expect(2, "--animation", "no such clip", contains="move_right")

    def test_input(self):
        self.expect(1, path=os.path.join(self.tmp.name, "missing.glb"))

    def test_gallium_driver_that_would_crash_is_refused(self):
        out = self.out("e.png")
        p = subprocess.run([BIN, "render", self.box, "-o", out], capture_output=True, timeout=60,
                           env={**os.environ, "GALLIUM_DRIVER": "zink"})
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn(b"GALLIUM_DRIVER", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_softpipe_is_allowed(self):
        self.render("--frames", 1, "--tile", "32x32", env={"GALLIUM_DRIVER": "softpipe"})


class SharedAssets(unittest.TestCase):
    def test_every_asset_renders(self):
        assets = shared_assets()
        if not assets:
            self.skipTest("../shared/assets is absent")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "s.png")
            for path in assets:
                with self.subTest(path=os.path.relpath(path, SHARED)):
                    code, _, err = run("render", path, "-o", out, "--frames", 4, "--tile", "64x64")
                    self.assertEqual(code, 0, err)
                    with open(out, "rb") as f:
                        w, h, _ = decode_png(f.read())
                    self.assertEqual(w, 256)

    def test_camera_node(self):
        path = os.path.join(SHARED, "AnimateAllTheThings", "24_animation_pointer.gltf")
        if not SHARED or not os.path.exists(path):
            self.skipTest("../shared/assets is absent")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "s.png")
            run("render", path, "-o", out, "--frames", 2, "--tile", "64x36", "--camera", "CameraStatic", check=0)


class Pointers(Base):
    """pointers/tint.gltf: an unlit slab whose baseColorFactor goes (1,0,0) at 0 s to (0,0,1) at 2 s."""

    def setUp(self):
        super().setUp()
        self.tint = os.path.join(TESTDATA, "pointers", "tint.gltf")

    def centres(self, *args):
        png = decode_png(self.render("--tile", "48x48", "--labels", "off", "--grid", "off", "--camera", "0,0", *args,
                                     path=self.tint))
        return [tuple(png[2][24][(i * 48 + 24) * 4:(i * 48 + 24) * 4 + 3]) for i in range(png[0] // 48)]

    def test_interp_applies_to_material_pointers(self):
        # STEP holds the first key until the last: red at 0 and 1 s, blue at 2 s. LINEAR mixes at 1 s.
        red, mid, blue = self.centres("--frames", 3, "--interp", "step")
        self.assertEqual(red, mid)
        self.assertTrue(red[0] > 240 and red[2] < 15 and blue[2] > 240 and blue[0] < 15, (red, blue))
        _, mixed, _ = self.centres("--frames", 3)
        self.assertTrue(150 < mixed[0] < 220 and 150 < mixed[2] < 220 and mixed[1] < 15, mixed)

    def sheet(self, name, size, *args):
        return decode_png(self.render("--tile", "%dx%d" % (size, size), "--labels", "off", "--grid", "off", *args,
                                      path=os.path.join(TESTDATA, "pointers", name)))

    def test_emissive_strength_pointer_reaches_the_pixels(self):
        # glow.gltf: a black metal slab, emissive (0.1, 0.2, 0.3) x strength 1 at 0 s to 3 at 2 s.
        _, _, rows = self.sheet("glow.gltf", 48, "--animation", "strength", "--frames", 3, "--camera", "0,0")
        for i, t in enumerate((0, 1, 2)):
            got = rows[24][(i * 48 + 24) * 4:(i * 48 + 24) * 4 + 3]
            want = [srgb_byte(c * (1 + t)) for c in (0.1, 0.2, 0.3)]
            for g, e in zip(got, want):
                self.assertLessEqual(abs(g - e), 3, (t, tuple(got), want))

    def test_texture_offset_pointer_moves_the_texels(self):
        # uv.gltf through camera "front" (the slab fills the tile, u = (x + 0.5) / 48): the 2 x 1
        # red | blue texture's offset goes 0 to 1 over 2 s, so frac(u + t / 2) < 0.5 is red.
        _, _, rows = self.sheet("uv.gltf", 48, "--animation", "slide", "--frames", 5, "--columns", 5,
                                "--camera", "front")
        checked = 0
        for i, t in enumerate((0, 0.5, 1, 1.5, 2)):
            for x in range(2, 48, 4):
                f = ((x + 0.5) / 48 + t / 2) % 1
                if min(f, abs(f - 0.5), 1 - f) < 1.5 / 48:
                    continue
                r, _, b = rows[24][(i * 48 + x) * 4:(i * 48 + x) * 4 + 3]
                self.assertTrue((r > 230 and b < 25) if f < 0.5 else (b > 230 and r < 25), (t, x, r, b))
                checked += 1
        self.assertGreater(checked, 40)

    def test_camera_yfov_pointer_zooms_the_sheet(self):
        # uv.gltf through camera "lens": yfov 0.3 at 0 s to 0.9 at 2 s; the slab's face (half width
        # 0.5) is 4.98 away, so it covers 96 * (0.5 / 4.98) / tan(yfov / 2) pixels of the centre row.
        _, _, rows = self.sheet("uv.gltf", 96, "--animation", "zoom", "--frames", 3, "--camera", "lens")
        for i, t in enumerate((0, 1, 2)):
            row = rows[48][i * 96 * 4:(i + 1) * 96 * 4]
            covered = sum(1 for x in range(96) if min(row[x * 4:x * 4 + 3]) < 128)
            want = 96 * (0.5 / 4.98) / math.tan((0.3 + 0.3 * t) / 2)
            self.assertLessEqual(abs(covered - want), 2, (t, covered, want))

    def test_the_render_examples_of_docs_pointers_md_run(self):
        gen = os.environ.get("GB_GEN", "")
        if not gen or not os.path.exists(gen):
            self.skipTest("gltf-bake-gen not built")
        import gbtest
        with open(os.path.join(gbtest.SOURCE, "docs", "pointers.md")) as f:
            text = f.read()
        block = text[text.index("## What render draws"):]
        script = block[block.index("```sh\n") + 6:block.index("```", block.index("```sh\n") + 6)]
        bin_dir = os.path.join(self.tmp.name, "bin")
        os.makedirs(bin_dir)
        os.symlink(os.path.abspath(BIN), os.path.join(bin_dir, "gltf-bake"))
        os.symlink(os.path.abspath(gen), os.path.join(bin_dir, "gltf-bake-gen"))
        env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
        p = subprocess.run(["bash", "-e", "-c", script], cwd=self.tmp.name, env=env, capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
        for name in ("tint.png", "blink.png", "glow.png", "polish.png", "slide.png", "zoom.png"):
            self.assertTrue(os.path.exists(os.path.join(self.tmp.name, name)), name)


if __name__ == "__main__":
    unittest.main()
