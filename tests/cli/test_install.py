"""cmake --install and cpack -G DEB: what lands under the prefix and in the .deb, checked against the
program itself (its --help and --version), the source tree's docs, and the libraries the binary
links. The man page and the completions are generated from --help at build time; these tests read
--help on their own (the option lines' first word) and check that nothing it lists is missing."""
import contextlib
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from gbtest import BIN, SOURCE

BUILD = os.path.dirname(os.path.abspath(BIN))
SAMPLE = os.path.join(SOURCE, "data", "samples", "swing.glb")


def sh(*args, **kw):
    return subprocess.run(list(args), capture_output=True, text=True, timeout=120, **kw)


def help_text(*cmd):
    p = sh(os.path.abspath(BIN), *cmd, "--help")
    assert p.returncode == 0, p.stderr
    return p.stdout


def commands():
    """The subcommands --help lists: the first word of each entry under 'Subcommands:'."""
    text = help_text().split("Subcommands:\n", 1)[1]
    return [m[1] for m in re.finditer(r"^  (\S+)", text, re.M)]


def flags(*cmd):
    """Every option name --help lists: the option lines start '  -'; names are comma-separated."""
    return [n for m in re.finditer(r"^  (-\S+)", help_text(*cmd), re.M) for n in m[1].split(",")]


def version():
    return sh(os.path.abspath(BIN), "--version").stdout.strip()


@contextlib.contextmanager
def manifest_kept():
    """cmake --install and cpack (re)write the build folder's install_manifest.txt; keep it as it
    was, since it lists what a real install put where (for uninstalling)."""
    manifest = os.path.join(BUILD, "install_manifest.txt")
    kept = open(manifest, "rb").read() if os.path.exists(manifest) else None
    try:
        yield
    finally:
        if kept is None:
            if os.path.exists(manifest):
                os.remove(manifest)
        else:
            with open(manifest, "wb") as f:
                f.write(kept)


def install(prefix):
    with manifest_kept():
        p = sh("cmake", "--install", BUILD, "--prefix", prefix)
    assert p.returncode == 0, p.stdout + p.stderr


IMAGES = (".png", ".svg", ".jpg", ".gif")


def source_docs():
    """Paths under share/doc/gltf-bake that the source tree says must be there: README, the pages
    and the pictures (not the scripts and scenes that make the pictures)."""
    docs = os.path.join(SOURCE, "docs")
    want = ["README.md"] + [os.path.join("docs", f) for f in os.listdir(docs) if f.endswith((".md",) + IMAGES)]
    want += [os.path.join("docs", "images", f) for f in os.listdir(os.path.join(docs, "images")) if f.endswith(IMAGES)]
    return sorted(want)


class Installed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not os.path.exists(os.path.join(BUILD, "cmake_install.cmake")):
            raise unittest.SkipTest(f"{BUILD} is not a CMake build folder")
        cls.tmp = tempfile.mkdtemp()
        cls.prefix = os.path.join(cls.tmp, "prefix")
        install(cls.prefix)
        cls.work = os.path.join(cls.tmp, "work")  # a folder of files for the file-type completions
        os.makedirs(os.path.join(cls.work, "sub"))
        for name in ("a.glb", "b.gltf", "C.GLB", "c.png", "d.txt", "e f.glb"):
            open(os.path.join(cls.work, name), "w").close()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def path(self, *parts):
        return os.path.join(self.prefix, *parts)

    def test_binary_runs_from_the_prefix(self):
        p = sh(self.path("bin", "gltf-bake"), "--version")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.strip(), version())

    def test_docs_are_the_source_trees_and_their_links_resolve(self):
        doc = self.path("share", "doc", "gltf-bake")
        for rel in source_docs():
            with self.subTest(rel), open(os.path.join(doc, rel), "rb") as a, open(os.path.join(SOURCE, rel), "rb") as b:
                self.assertEqual(a.read(), b.read())
        for rel in source_docs():
            if not rel.endswith(".md"):
                continue
            with open(os.path.join(doc, rel)) as f:
                for target in re.findall(r"\]\(([^)#\s]+)", f.read()):
                    if re.match(r"^[a-z]+:", target):
                        continue  # http:, mailto:
                    with self.subTest(rel, link=target):
                        self.assertTrue(os.path.exists(os.path.join(doc, os.path.dirname(rel), target)))

    # --- man page -----------------------------------------------------------------------------

    def man_text(self):
        page = self.path("share", "man", "man1", "gltf-bake.1.gz")
        self.assertTrue(os.path.exists(page))
        env = dict(os.environ, MANWIDTH="100", LC_ALL="C.UTF-8", MAN_KEEP_FORMATTING="")
        if shutil.which("man"):
            p = sh("man", "-l", page, env=env)
        elif shutil.which("groff"):
            p = subprocess.run(f"gzip -dc '{page}' | groff -man -Tascii -P-cbou", shell=True, capture_output=True, text=True, env=env)
        else:
            self.skipTest("neither man nor groff is installed")
        self.assertEqual(p.returncode, 0, p.stderr)
        return re.sub(r".\x08", "", p.stdout)

    def test_man_page_has_no_roff_warnings(self):
        if not shutil.which("groff"):
            self.skipTest("groff is not installed")
        page = self.path("share", "man", "man1", "gltf-bake.1.gz")
        p = subprocess.run(f"gzip -dc '{page}' | groff -man -ww -z", shell=True, capture_output=True, text=True)
        self.assertEqual((p.returncode, p.stderr), (0, ""))

    def test_man_page_has_a_section_per_command_with_every_flag(self):
        text = self.man_text()
        self.assertIn(version(), text)
        heads = [(m.start(), m[0]) for m in re.finditer(r"^\S.*$", text, re.M)]
        for cmd in commands():
            with self.subTest(cmd):
                title = f"GLTF-BAKE {cmd.upper()}"
                starts = [i for i, (_, h) in enumerate(heads) if h == title]
                self.assertEqual(len(starts), 1, f"no section {title}")
                i = starts[0]
                section = text[heads[i][0]:heads[i + 1][0] if i + 1 < len(heads) else len(text)]
                missing = [f for f in flags(cmd) if not re.search(rf"(?<![\w-]){re.escape(f)}(?![\w-])", section)]
                self.assertEqual(missing, [], f"flags of {cmd} --help missing from its man page section")
        top = text[:text.index("GLTF-BAKE " + commands()[0].upper())]
        self.assertEqual([f for f in flags() if not re.search(rf"(?<![\w-]){re.escape(f)}(?![\w-])", top)], [])

    # --- bash ---------------------------------------------------------------------------------

    def bash_complete(self, *words):
        """COMPREPLY of the installed bash completion for the command line words (the last one
        being the word under the cursor), run in a folder of a few files."""
        script = ('source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); '
                  'COMP_LINE="$*"; COMP_POINT=${#COMP_LINE}; _gltf_bake; printf "%s\\n" "${COMPREPLY[@]}"')
        comp = self.path("share", "bash-completion", "completions", "gltf-bake")
        p = sh("bash", "--norc", "--noprofile", "-c", script, "bash", comp, "gltf-bake", *words, cwd=self.work)
        self.assertEqual(p.returncode, 0, p.stderr)
        return sorted(line for line in p.stdout.split("\n") if line)

    def test_bash_completes_commands_and_every_flag(self):
        self.assertEqual(self.bash_complete("ba"), ["bake"])
        self.assertEqual(self.bash_complete(""), sorted(commands()))
        for cmd in commands():
            with self.subTest(cmd):
                self.assertEqual(self.bash_complete(cmd, "-"), sorted(set(flags(cmd))))
        self.assertEqual(self.bash_complete("bake", "--rot"), ["--rotation"])

    def test_bash_completes_modes_the_program_accepts(self):
        modes = self.bash_complete("bake", "--rotation", "")
        for m in ("bezier-sphere", "catmull-rom", "kochanek-bartels", "slerp", "euler", "linear"):
            self.assertIn(m, modes)
        # Each offered name gets past the command line: sample succeeds, or fails on the asset (a
        # message naming the file: cubicspline needs CUBICSPLINE keys), never on the name itself
        # as a name the program does not know does.
        def fails_on_the_flag(mode):
            p = sh(os.path.abspath(BIN), "sample", SAMPLE, "--rotation", mode, "--times", "0")
            return p.returncode != 0 and SAMPLE not in p.stderr
        self.assertTrue(fails_on_the_flag("bezier"))
        for m in modes:
            with self.subTest(m):
                self.assertFalse(fails_on_the_flag(m))
        self.assertEqual(self.bash_complete("bake", "--rotation", "cat"), ["catmull-rom"])
        # --rotation=cat, split at '=' by bash, and --loop's choices from its own help.
        self.assertEqual(self.bash_complete("render", "--rotation", "=", "cat"), ["catmull-rom"])
        self.assertEqual(self.bash_complete("bake", "--loop", ""), ["auto", "off", "on"])
        self.assertEqual(self.bash_complete("bake", "--fps", ""), [])

    def test_bash_completes_file_types(self):
        self.assertEqual(self.bash_complete("bake", ""), ["C.GLB", "a.glb", "b.gltf", "e f.glb", "sub"])
        self.assertEqual(self.bash_complete("bake", "in.glb", "-o", ""), ["C.GLB", "a.glb", "b.gltf", "e f.glb", "sub"])
        self.assertEqual(self.bash_complete("render", "in.glb", "-o", ""), ["c.png", "sub"])
        self.assertEqual(self.bash_complete("diff", "a.glb", "b"), ["b.gltf"])

    def test_bash_completion_loads_on_demand_from_the_prefix(self):
        loader = "/usr/share/bash-completion/bash_completion"
        if not os.path.exists(loader):
            self.skipTest("bash-completion is not installed")
        env = dict(os.environ, XDG_DATA_DIRS=self.path("share"))
        p = sh("bash", "--norc", "--noprofile", "-c", f"source {loader}; _completion_loader gltf-bake; complete -p gltf-bake", env=env)
        self.assertEqual(p.stdout.strip(), "complete -F _gltf_bake gltf-bake", p.stderr)

    # --- zsh ----------------------------------------------------------------------------------

    # Types a line into an interactive zsh on a pseudo-terminal, presses TAB, and prints every
    # match that completion offers (compadd wrapped to print them; the markers are spelt in two
    # pieces so that the echo of the typed definitions does not match them).
    ZSH_DRIVER = r"""
zmodload zsh/zpty
zpty z zsh -f -i
zpty -w z "PS1=''; fpath=($1 \$fpath); autoload -U compinit; compinit -u -D"
zpty -w z 'compadd() { local -a m; builtin compadd -O m "$@"; (( $#m )) && print -rl -- "<""m>"${^m}; builtin compadd "$@"; }'
zpty -w z 'gb_end() { print -r -- "<""end>"; exit }; comppostfuncs=(gb_end); bindkey "^I" complete-word'
zpty -w -n z "$2"$'\t'
local line out
while zpty -r z line; do out+=$line; [[ $line == *'<end>'* ]] && break; done
print -r -- ${out//$'\r'/}
"""

    def zsh_complete(self, line):
        folder = self.path("share", "zsh", "site-functions")
        p = sh("zsh", "-f", "-c", self.ZSH_DRIVER, "zsh", folder, line, cwd=self.work)
        self.assertEqual(p.returncode, 0, p.stderr)
        return sorted(set(re.findall(r"<m>([^\n<]*)", p.stdout)))

    def test_zsh_completion_parses_and_completes(self):
        if not shutil.which("zsh"):
            self.skipTest("zsh is not installed")
        comp = self.path("share", "zsh", "site-functions", "_gltf-bake")
        p = sh("zsh", "-n", comp)
        self.assertEqual((p.returncode, p.stderr), (0, ""))
        self.assertEqual(self.zsh_complete("gltf-bake ba"), ["bake"])
        self.assertIn("bezier-sphere", self.zsh_complete("gltf-bake bake --rotation "))
        self.assertEqual(self.zsh_complete("gltf-bake render in.glb -o "), ["c.png", "sub"])
        self.assertTrue(set(flags("sample")) - {"-h"} <= set(self.zsh_complete("gltf-bake sample -")))


class DebianPackage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        for tool in ("cpack", "dpkg-deb", "dpkg-shlibdeps"):
            if not shutil.which(tool):
                raise unittest.SkipTest(f"{tool} is not installed (Debian: dpkg-dev)")
        if not os.path.exists(os.path.join(BUILD, "CPackConfig.cmake")):
            raise unittest.SkipTest(f"no CPackConfig.cmake in {BUILD}")
        cls.tmp = tempfile.mkdtemp()
        with manifest_kept():
            p = sh("cpack", "-G", "DEB", "-B", cls.tmp, "--config", os.path.join(BUILD, "CPackConfig.cmake"), cwd=BUILD)
        if p.returncode != 0:
            shutil.rmtree(cls.tmp)
            raise AssertionError(p.stdout + p.stderr)
        debs = [f for f in os.listdir(cls.tmp) if f.endswith(".deb")]
        assert len(debs) == 1, debs
        cls.deb = os.path.join(cls.tmp, debs[0])
        cls.root = os.path.join(cls.tmp, "root")
        subprocess.run(["dpkg-deb", "-x", cls.deb, cls.root], check=True)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def field(self, name):
        return sh("dpkg-deb", "-f", self.deb, name).stdout.strip()

    def packages(self, name):
        """Package names of a Depends-style field, without versions or alternatives."""
        return sorted({re.match(r"\s*([\w.+-]+)", alt)[1] for part in self.field(name).split(",") if part.strip()
                       for alt in part.split("|")})

    def test_name_version_and_fields(self):
        v = version().split()[-1]
        arch = sh("dpkg", "--print-architecture").stdout.strip()
        self.assertEqual(os.path.basename(self.deb), f"gltf-bake_{v}_{arch}.deb")
        self.assertEqual(self.field("Package"), "gltf-bake")
        self.assertEqual(self.field("Version"), v)
        self.assertRegex(self.field("Maintainer"), r"^[^<>]+ <[^<>@\s]+@[^<>\s]+>$")
        # No Homepage unless the build was given one (GB_PACKAGE_HOMEPAGE): no made-up address.
        self.assertEqual(self.field("Homepage"), "")
        self.assertGreater(len(self.field("Description").splitlines()), 2)  # a summary and a long text
        info = sh("dpkg-deb", "-I", self.deb)
        self.assertEqual(info.returncode, 0, info.stderr)

    def test_depends_are_the_packages_of_the_linked_libraries(self):
        depends = self.packages("Depends")
        self.assertTrue(any(d.startswith("libdraco") for d in depends), depends)
        self.assertIn("libc6", depends)
        self.assertIn("libstdc++6", depends)
        self.assertFalse(any("osmesa" in d for d in depends), depends)
        self.assertIn("libosmesa6", self.packages("Recommends"))
        if not (shutil.which("readelf") and shutil.which("ldd")):
            return
        # Independently: the package owning each library the binary names in DT_NEEDED.
        needed = re.findall(r"\(NEEDED\).*\[(.+)\]", sh("readelf", "-d", os.path.abspath(BIN)).stdout)
        where = dict(re.findall(r"^\s*(\S+) => (\S+)", sh("ldd", os.path.abspath(BIN)).stdout, re.M))
        owners = set()
        for soname in needed:
            path = where[soname]
            alt = path[4:] if path.startswith("/usr/") else "/usr" + path  # merged /usr
            out = sh("dpkg", "-S", path).stdout or sh("dpkg", "-S", alt).stdout
            owners.add(out.split(":")[0])
        self.assertEqual(set(depends), owners)

    def test_files(self):
        root = self.root
        binary = os.path.join(root, "usr", "bin", "gltf-bake")
        self.assertEqual(sh(binary, "--version").stdout.strip(), version())
        for rel in ("usr/share/man/man1/gltf-bake.1.gz", "usr/share/bash-completion/completions/gltf-bake",
                    "usr/share/zsh/vendor-completions/_gltf-bake"):
            self.assertTrue(os.path.isfile(os.path.join(root, rel)), rel)
        for rel in source_docs():
            self.assertTrue(os.path.isfile(os.path.join(root, "usr", "share", "doc", "gltf-bake", rel)), rel)
        listing = sh("dpkg-deb", "-c", self.deb).stdout
        self.assertNotIn("/usr/local", listing)
        self.assertNotRegex(listing, r"(?m)^\S+ (?!root/root)")  # every file owned by root


if __name__ == "__main__":
    unittest.main()
