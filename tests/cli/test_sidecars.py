"""OUT and its sidecars (--report, --depfile) as a build system needs them (issue 13), and every way
the write can fail (issue 15's fault injection): a path is written by what it names (devices,
FIFOs, sockets and /dev/fd/N in place, symlinks followed, files replaced atomically); everything a
command was asked to write appears or none of it does; depfiles carry gcc -MP's empty rules; and
a file-size limit, a read-only or vanished folder, a full device or a kill in the middle leaves
one line, exit 1, every output as it was and no temporary (or one the next run removes)."""
import fcntl
import json
import os
import re
import resource
import shutil
import signal
import socket
import stat
import subprocess
import tempfile
import termios
import threading
import time
import unittest

from gbtest import BIN, SOURCE, TESTDATA, read_gltf_json

SWING = os.path.join(SOURCE, "data", "samples", "swing.glb")
BINARY = os.path.abspath(BIN) if os.sep in BIN else shutil.which(BIN)


def gb(*args, cwd=None, **kw):
    kw.setdefault("capture_output", True)
    p = subprocess.run([BINARY, *map(str, args)], cwd=cwd, timeout=120, **kw)
    return p.returncode, p.stdout, p.stderr.decode()


def temporaries(*folders):
    return sorted(n for d in folders if os.path.isdir(d) for n in os.listdir(d) if ".tmp-" in n)


def read(path):
    with open(path, "rb") as f:
        return f.read()


class Base(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        self.reference = self.path("reference.glb")
        code, _, err = gb("bake", SWING, "-o", self.reference, "-q")
        assert code == 0, err

    def tearDown(self):
        subprocess.run(["chmod", "-R", "u+w", self.tmp])
        shutil.rmtree(self.tmp)

    def path(self, *parts):
        return os.path.join(self.tmp, *parts)

    def write(self, path, data=b"old\n"):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)
        os.utime(path, (1e9, 1e9))  # 2001: any rewrite shows
        return path

    def assert_untouched(self, *paths):
        for p in paths:
            self.assertEqual((read(p), os.stat(p).st_mtime), (b"old\n", 1e9), p)

    def assert_one_line(self, err, *words):
        self.assertTrue(err.endswith("\n") and err.count("\n") == 1, repr(err))
        for w in words:
            self.assertIn(w, err)


class InPlace(Base):
    """Devices, FIFOs, sockets and descriptors get the bytes; nothing replaces them."""

    def test_dev_stdout_and_descriptors(self):
        was_link = os.path.islink("/dev/stdout")
        code, out, err = gb("bake", SWING, "-o", self.path("o.glb"), "--report", "/dev/stdout", "-q")
        self.assertEqual((code, err), (0, ""))
        self.assertEqual(json.loads(out)["output"], self.path("o.glb"))
        self.assertEqual(os.path.islink("/dev/stdout"), was_link)
        for form in ("/dev/fd/{}", "/proc/self/fd/{}"):
            with self.subTest(form):
                r, w = os.pipe()
                p = subprocess.Popen([BINARY, "bake", SWING, "-o", self.path("p.glb"), "--report", form.format(w), "-q"],
                                     pass_fds=[w], stderr=subprocess.PIPE)
                os.close(w)
                with os.fdopen(r, "rb") as f:
                    data = f.read()
                self.assertEqual(p.wait(timeout=60), 0, p.stderr.read())
                p.stderr.close()
                self.assertEqual(json.loads(data)["output"], self.path("p.glb"))
        code, _, err = gb("bake", SWING, "-o", self.path("q.glb"), "--report", "/dev/fd/97")
        self.assertEqual(code, 1)
        self.assert_one_line(err, "descriptor 97 is not open")
        self.assertFalse(os.path.exists(self.path("q.glb")))

    def fifo_bake(self, fifo, *flags):
        os.mkfifo(fifo)
        got = []
        t = threading.Thread(target=lambda: got.append(read(fifo)))
        t.start()
        code, _, err = gb("bake", SWING, *flags, "-q")
        t.join(60)
        self.assertEqual((code, err), (0, ""))
        self.assertTrue(stat.S_ISFIFO(os.lstat(fifo).st_mode))
        return got[0]

    def test_fifo_for_a_sidecar_and_for_out(self):
        report = self.fifo_bake(self.path("r.fifo"), "-o", self.path("o.glb"), "--report", self.path("r.fifo"))
        self.assertEqual(json.loads(report)["input"], SWING)
        self.assertEqual(self.fifo_bake(self.path("pipe.glb"), "-o", self.path("pipe.glb")), read(self.reference))

    def test_unix_socket(self):
        where = self.path("s.sock")
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        server.bind(where)
        server.listen(1)
        got = []

        def accept():
            conn, _ = server.accept()
            chunks = []
            while True:
                b = conn.recv(65536)
                if not b:
                    break
                chunks.append(b)
            conn.close()
            got.append(b"".join(chunks))
        t = threading.Thread(target=accept)
        t.start()
        code, _, err = gb("bake", SWING, "-o", self.path("o.glb"), "--report", where, "-q")
        t.join(60)
        server.close()
        self.assertEqual((code, err), (0, ""))
        self.assertEqual(json.loads(got[0])["output"], self.path("o.glb"))
        self.assertTrue(stat.S_ISSOCK(os.lstat(where).st_mode))

    def test_dev_null_stays_a_device(self):
        code, _, err = gb("bake", SWING, "-o", "/dev/null", "--report", "/dev/null", "-q")
        self.assertEqual((code, err), (0, ""))
        self.assertTrue(stat.S_ISCHR(os.lstat("/dev/null").st_mode))


class Symlinks(Base):
    def test_out_behind_links_is_replaced_and_the_links_stay(self):
        real = self.path("real", "t.glb")
        self.write(real)
        os.symlink("real/t.glb", self.path("hop.glb"))          # relative, from its own folder
        os.makedirs(self.path("elsewhere"))
        os.symlink("../hop.glb", self.path("elsewhere", "link.glb"))  # a chain of two
        code, _, err = gb("bake", SWING, "-o", self.path("elsewhere", "link.glb"), "--depfile", "{}.d", "-q")
        self.assertEqual((code, err), (0, ""))
        self.assertTrue(os.path.islink(self.path("elsewhere", "link.glb")) and os.path.islink(self.path("hop.glb")))
        self.assertEqual(read(real), read(self.reference))
        self.assertEqual(temporaries(self.path("real"), self.path("elsewhere"), self.tmp), [])
        # The depfile names OUT as given: make's target.
        self.assertTrue(read(self.path("elsewhere", "link.glb.d")).startswith(self.path("elsewhere", "link.glb").encode() + b":"))

    def test_dangling_link_creates_its_target(self):
        os.makedirs(self.path("real"))
        os.symlink("real/new.glb", self.path("link.glb"))
        self.assertEqual(gb("bake", SWING, "-o", self.path("link.glb"), "-q")[0], 0)
        self.assertEqual(read(self.path("real", "new.glb")), read(self.reference))
        self.assertTrue(os.path.islink(self.path("link.glb")))

    def test_gltf_behind_a_link_gets_its_bin_beside_the_target(self):
        os.makedirs(self.path("real"))
        os.symlink("real/t.gltf", self.path("link.gltf"))
        self.assertEqual(gb("bake", SWING, "-o", self.path("link.gltf"), "-q")[0], 0)
        doc = read_gltf_json(self.path("real", "t.gltf"))
        self.assertEqual(doc["buffers"][0]["uri"], "t.bin")
        self.assertTrue(os.path.exists(self.path("real", "t.bin")))
        self.assertFalse(os.path.exists(self.path("link.bin")))

    def test_sidecar_link_and_permissions(self):
        target = self.write(self.path("real", "r.json"))
        os.chmod(target, 0o640)
        os.symlink("real/r.json", self.path("r.json"))
        out = self.write(self.path("o.glb"))
        os.chmod(out, 0o604)
        self.assertEqual(gb("bake", SWING, "-o", out, "--report", self.path("r.json"), "-q")[0], 0)
        self.assertTrue(os.path.islink(self.path("r.json")))
        self.assertEqual(json.loads(read(target))["output"], out)
        self.assertEqual((stat.S_IMODE(os.stat(target).st_mode), stat.S_IMODE(os.stat(out).st_mode)), (0o640, 0o604))

    def test_a_folder_is_refused(self):
        os.makedirs(self.path("d.glb"))
        code, _, err = gb("bake", SWING, "-o", self.path("d.glb"))
        self.assertEqual(code, 1)
        self.assert_one_line(err, "is a directory")


class AllOrNothing(Base):
    def setUp(self):
        super().setUp()
        self.out = self.write(self.path("out", "o.glb"))
        self.report = self.write(self.path("side", "o.json"))
        self.depfile = self.write(self.path("side", "o.d"))

    def test_a_sidecar_without_its_folder_leaves_everything(self):
        for flags in (["--report", self.path("nodir", "r.json")], ["--depfile", self.path("nodir", "o.d"), "--report", self.report]):
            with self.subTest(flags):
                code, _, err = gb("bake", SWING, "-o", self.out, *flags)
                self.assertEqual(code, 1)
                self.assert_one_line(err, "nodir", "no such folder")
                self.assert_untouched(self.out, self.report)
                self.assertEqual(temporaries(self.path("out"), self.path("side")), [])

    def test_a_full_device_as_sidecar_leaves_everything(self):
        code, _, err = gb("bake", SWING, "-o", self.out, "--report", self.report, "--depfile", "/dev/full")
        self.assertEqual(code, 1)
        self.assertEqual(err, "gltf-bake: /dev/full: write failed: No space left on device\n")
        self.assert_untouched(self.out, self.report)
        self.assertEqual(temporaries(self.path("out"), self.path("side")), [])
        self.assertTrue(stat.S_ISCHR(os.lstat("/dev/full").st_mode))

    def test_success_writes_all(self):
        code, _, err = gb("bake", SWING, "-o", self.out, "--report", self.report, "--depfile", self.depfile, "-q")
        self.assertEqual((code, err), (0, ""))
        self.assertEqual(read(self.out), read(self.reference))
        self.assertEqual(json.loads(read(self.report))["output"], self.out)
        self.assertTrue(read(self.depfile).startswith(self.out.encode() + b": " + SWING.encode()))


def rules(text):
    """A depfile as [(target, [prerequisites])], make's escapes undone."""
    out = []
    for line in text.replace("\\\n", " ").splitlines():
        if not line.strip():
            continue
        parts = re.split(r"(?<!\\) ", line.replace("$$", "$"))
        target = parts[0]
        assert target.endswith(":"), line
        out.append((target[:-1].replace("\\ ", " "), [p.replace("\\ ", " ").replace("\\#", "#") for p in parts[1:] if p]))
    return out


def can_trace():
    """strace installed and allowed to trace (a container may forbid ptrace)."""
    if not shutil.which("strace"):
        return False
    p = subprocess.run(["strace", "-qq", "-o", os.devnull, "true"], capture_output=True, timeout=60)
    return p.returncode == 0


class Durability(Base):
    """Each file replaced is synced (fdatasync) before its rename, so that after a power cut the name
    holds the old bytes or the new; --no-sync leaves the wait out and nothing else: the same bytes,
    still by a rename. Seen through strace (the syscalls themselves)."""

    def setUp(self):
        super().setUp()
        self.out = self.write(self.path("o.glb"))  # files there already: each run replaces them
        self.report = self.write(self.path("o.json"))

    def traced(self, *args):
        log = self.path("strace.log")
        p = subprocess.run(["strace", "-f", "-qq", "-o", log, "-e", "trace=fdatasync,fsync,rename,renameat,renameat2",
                            BINARY, *map(str, args)], capture_output=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr.decode())
        calls = [l.split(None, 1)[1] for l in read(log).decode().splitlines() if l.strip()]
        return [c.split("(", 1)[0] for c in calls]

    @unittest.skipUnless(can_trace(), "strace missing or not allowed to trace here")
    def test_sync_before_each_rename_unless_no_sync(self):
        for command in (("bake", SWING, "-o", self.out, "--report", self.report, "-q"),
                        ("render", SWING, "-o", self.path("sheet.png"), "--frames", "2", "--tile", "32x32", "-q")):
            with self.subTest(command=command[0]):
                calls = self.traced(*command)
                renames = [i for i, c in enumerate(calls) if c.startswith("rename")]
                self.assertEqual(len(renames), 2 if command[0] == "bake" else 1, calls)
                # every rename follows a sync of its own: as many syncs, all before the first rename
                syncs = [i for i, c in enumerate(calls) if c in ("fdatasync", "fsync")]
                self.assertEqual(len(syncs), len(renames), calls)
                self.assertLess(max(syncs), min(renames), calls)
                first = read(self.out) if command[0] == "bake" else read(self.path("sheet.png"))
                calls = self.traced(*command, "--no-sync")
                self.assertNotIn("fdatasync", calls)
                self.assertNotIn("fsync", calls)
                self.assertEqual(sum(c.startswith("rename") for c in calls), len(renames), calls)
                again = read(self.out) if command[0] == "bake" else read(self.path("sheet.png"))
                self.assertEqual(again, first)


class Depfiles(Base):
    def textured(self):
        src = os.path.join(TESTDATA, "playback", "textured") if TESTDATA else ""
        if not os.path.exists(os.path.join(src, "textured.gltf")):
            self.skipTest("generated test data missing (run through ctest)")
        dst = self.path("src dir")
        shutil.copytree(src, dst)
        return os.path.join(dst, "textured.gltf")

    def test_every_prerequisite_gets_an_empty_rule(self):
        gltf = self.textured()
        d = self.path("o.glb.d")
        self.assertEqual(gb("bake", gltf, "-o", self.path("o.glb"), "--depfile", d, "-q")[0], 0)
        doc = read_gltf_json(gltf)
        folder = os.path.dirname(gltf)
        want = [gltf] + [os.path.join(folder, b["uri"]) for b in doc["buffers"]] + [os.path.join(folder, i["uri"]) for i in doc["images"]]
        got = rules(read(d).decode())
        self.assertEqual(got[0][0], self.path("o.glb"))
        self.assertEqual(sorted(got[0][1]), sorted(want))
        self.assertEqual(got[1:], [(p, []) for p in got[0][1]])

    def test_standard_input_is_no_prerequisite(self):
        d = self.path("o.glb.d")
        with open(SWING, "rb") as f:
            code, _, err = gb("bake", "-", "-o", self.path("o.glb"), "--depfile", d, "-q", stdin=f)
        self.assertEqual((code, err), (0, ""))
        self.assertEqual(rules(read(d).decode()), [(self.path("o.glb"), [])])

    def test_make_survives_a_renamed_texture(self):
        if not shutil.which("make"):
            self.skipTest("make is not installed")
        gltf = self.textured()
        shutil.move(os.path.dirname(gltf), self.path("src"))
        with open(self.path("Makefile"), "w") as f:
            f.write(f"out.glb: src/textured.gltf\n\t{BINARY} bake $< -o $@ --depfile $@.d -q\n-include out.glb.d\n")
        p = subprocess.run(["make", "-s"], cwd=self.tmp, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        doc = read_gltf_json(self.path("src", "textured.gltf"))
        old = doc["images"][0]["uri"]
        os.rename(self.path("src", old), self.path("src", "renamed.png"))
        doc["images"][0]["uri"] = "renamed.png"
        with open(self.path("src", "textured.gltf"), "w") as f:
            json.dump(doc, f)
        p = subprocess.run(["make", "-s"], cwd=self.tmp, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)  # without -MP: "No rule to make target"
        self.assertIn("renamed.png", read(self.path("out.glb.d")).decode())
        self.assertEqual(subprocess.run(["make", "-q"], cwd=self.tmp).returncode, 0)  # up to date


class Faults(Base):
    """Each fault: one line, exit 1, OUT and the sidecars as they were, no temporary left."""

    def setUp(self):
        super().setUp()
        self.out = self.write(self.path("out", "o.glb"))
        self.depfile = self.write(self.path("side", "o.d"))

    def check_failed(self, code, err, *words):
        self.assertEqual(code, 1, err)
        self.assert_one_line(err, *words)
        self.assert_untouched(self.out, self.depfile)
        self.assertEqual(temporaries(self.path("out"), self.path("side")), [])

    def test_file_size_limit_halfway(self):
        limit = os.path.getsize(self.reference) // 2

        def limited():
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        # subprocess restores SIGXFSZ to its default in the child: gltf-bake ignores it itself.
        code, _, err = gb("bake", SWING, "-o", self.out, "--depfile", self.depfile, preexec_fn=limited)
        self.check_failed(code, err, self.out, "write failed: File too large")

    def in_namespace(self, script):
        """Runs a shell script in a private mount namespace as root; skips when that is not allowed."""
        probe = subprocess.run(["unshare", "-m", "--propagation", "private", "sh", "-c",
                                f"mount -t tmpfs -o size=4k tmpfs '{self.path('side')}' && umount '{self.path('side')}'"],
                               capture_output=True)
        if probe.returncode != 0:
            self.skipTest("no private mount namespace here (unshare -m and mount need CAP_SYS_ADMIN): "
                          + probe.stderr.decode().strip())
        return subprocess.run(["unshare", "-m", "--propagation", "private", "sh", "-c", script], capture_output=True, text=True,
                              timeout=120)

    def test_read_only_folder(self):
        if os.geteuid() != 0:
            os.chmod(self.path("out"), 0o555)
            code, _, err = gb("bake", SWING, "-o", self.out, "--depfile", self.depfile)
        else:  # root writes through permission bits: a read-only bind mount instead
            d = self.path("out")
            p = self.in_namespace(f"mount --bind '{d}' '{d}' && mount -o remount,ro,bind '{d}' && "
                                  f"exec '{BINARY}' bake '{SWING}' -o '{self.out}' --depfile '{self.depfile}'")
            code, err = p.returncode, p.stderr
        self.check_failed(code, err, self.out)
        self.assertRegex(err, "Read-only file system|Permission denied")

    def test_full_device(self):
        d = self.path("out")
        p = self.in_namespace(f"cp -p '{self.out}' '{self.path('keep')}' && mount -t tmpfs -o size=12k tmpfs '{d}' && "
                              f"cp -p '{self.path('keep')}' '{self.out}' && "
                              f"'{BINARY}' bake '{SWING}' -o '{self.out}' --depfile '{self.depfile}'; rc=$?; "
                              f"ls -a '{d}' > '{self.path('listing')}'; cmp -s '{self.out}' '{self.path('keep')}' && "
                              f"echo same > '{self.path('same')}'; exit $rc")
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assert_one_line(p.stderr, self.out, "No space left on device")
        self.assertEqual(read(self.path("listing")).split(), [b".", b"..", b"o.glb"])
        self.assertTrue(os.path.exists(self.path("same")))
        self.assert_untouched(self.depfile)

    def paused(self, *extra):
        """A bake of a file whose report overfills a 4 KiB pipe: it blocks writing the report, after
        OUT's temporary is complete and before anything is renamed. Returns (process, read end)."""
        src = os.path.join(TESTDATA, "accessors.gltf") if TESTDATA else ""
        if not os.path.exists(src):
            self.skipTest("generated test data missing (run through ctest)")
        fifo = self.path("report.fifo")
        os.mkfifo(fifo)
        r = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        fcntl.fcntl(r, fcntl.F_SETPIPE_SZ, 4096)
        p = subprocess.Popen([BINARY, "bake", src, "-o", self.out, "--report", fifo, "--depfile", self.depfile, *extra],
                             stderr=subprocess.PIPE)
        buf = bytearray(4)
        deadline = time.time() + 60
        while time.time() < deadline:
            fcntl.ioctl(r, termios.FIONREAD, buf)
            if int.from_bytes(buf, "little") >= 4096 and temporaries(self.path("out")):
                return p, r
            time.sleep(0.01)
        p.kill()
        self.fail("the bake never filled the report pipe")

    def drain(self, r):
        os.set_blocking(r, True)
        while os.read(r, 65536):
            pass
        os.close(r)

    def test_folder_vanishing_before_the_rename(self):
        p, r = self.paused()
        shutil.rmtree(self.path("out"))  # OUT's temporary goes with it
        self.drain(r)
        err = p.stderr.read().decode()
        p.stderr.close()
        self.assertEqual(p.wait(timeout=60), 1)
        self.assert_one_line(err, "vanished", "nothing was replaced")
        self.assert_untouched(self.depfile)
        self.assertEqual(temporaries(self.path("side")), [])

    def test_kill_in_the_middle_then_the_next_run_cleans_up(self):
        p, r = self.paused()
        os.kill(p.pid, signal.SIGKILL)
        p.wait(timeout=60)
        p.stderr.close()
        os.close(r)
        self.assert_untouched(self.out, self.depfile)
        left = temporaries(self.path("out"), self.path("side"))
        self.assertEqual(len(left), 2, left)
        for name in left:
            self.assertRegex(name, rf"^\.o\.(glb|d)\.tmp-{p.pid}-\w+-\w+$")
        host = left[0].split("-")[2]
        # A temporary of a live writer (this test) and one of another host are left alone.
        live = self.write(self.path("out", f".o.glb.tmp-{os.getpid()}-{host}-abcdef01"))
        other = self.write(self.path("out", f".o.glb.tmp-{p.pid}-elsewhere-abcdef01"))
        code, _, err = gb("bake", SWING, "-o", self.out, "--depfile", self.depfile, "-q")
        self.assertEqual((code, err), (0, ""))
        self.assertEqual(read(self.out), read(self.reference))
        self.assertEqual(temporaries(self.path("out"), self.path("side")), sorted([os.path.basename(live), os.path.basename(other)]))


if __name__ == "__main__":
    unittest.main()
