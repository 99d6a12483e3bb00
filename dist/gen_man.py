"""Writes the man page gltf-bake(1) from the built program's --help and each command's --help: a
section per command, every option of every group with its value, default and limits, and the
command's own footer (examples, exit codes). Nothing in it is written by hand but the few lines of
SEE ALSO, so a flag added to the program appears here at the next build.

    python3 dist/gen_man.py build/gltf-bake build/dist/gltf-bake.1.gz   (.gz: gzip -9n, as Debian wants)"""
import gzip
import re
import subprocess
import sys

import cli_help


def esc(text):
    """Text as roff: backslashes and hyphens escaped (a '\\-' is an ASCII minus, so flags copy and
    paste and are never hyphenated), anything beyond ASCII as a named Unicode glyph."""
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return "".join(c if ord(c) < 128 else f"\\[u{ord(c):04X}]" for c in text)


def line(text):
    """One input line of text: a leading '.' or ' would be read as a request."""
    return "\\&" + text if text[:1] in (".", "'") else text


def usage(text):
    """'gltf-bake bake [OPTIONS] IN' with the program and command bold, the placeholders italic."""
    words = text.split()
    bold = 2 if len(words) > 1 and not words[1].startswith(("[", "-")) and not words[1].isupper() else 1
    rest = " ".join(words[bold:])
    rest = re.sub(r"\b([A-Z][A-Z0-9_]*)\b", r"\\fI\1\\fR", esc(rest))
    return f"\\fB{esc(' '.join(words[:bold]))}\\fR {rest}".rstrip()


CHECKS = {"POSITIVE": "positive", "NONNEGATIVE": "zero or more", "NUMBER": "a number", "FILE": "an existing file",
          "DIR": "an existing directory", "PATH(existing)": "an existing path",
          "PATH(non-existing)": "a path that does not exist yet", "IPV4": "an IPv4 address"}


def notes(opt):
    """What CLI11 printed beside the option's names, as sentences after its description."""
    out = []
    if opt.required:
        out.append("Required.")
    if opt.default:
        out.append(f"Default: \\fB{esc(opt.default)}\\fR.")
    if opt.check.startswith("{"):
        out.append("One of: " + ", ".join(f"\\fB{esc(c)}\\fR" for c in opt.choices) + ".")
    elif " in [" in opt.check:
        out.append(f"Range: {esc(opt.check.split(' in ', 1)[1])}.")
    elif opt.check:
        out.append(f"Must be {esc(CHECKS.get(opt.check, opt.check))}.")
    if opt.multi == "...":
        out.append("Takes several values; may be repeated.")
    elif opt.multi:
        out.append(f"Takes {esc(opt.multi[2:])} values.")
    if opt.env:
        out.append(f"Environment: \\fB{esc(opt.env)}\\fR.")
    if opt.needs:
        out.append("Needs " + ", ".join(f"\\fB{esc(n)}\\fR" for n in opt.needs) + ".")
    if opt.excludes:
        out.append("Not with " + ", ".join(f"\\fB{esc(n)}\\fR" for n in opt.excludes) + ".")
    return out


def sentence(text):
    return text if not text or text[-1] in ".!?:" else text + "."


def option_entry(opt):
    tag = ", ".join(f"\\fB{esc(n)}\\fR" for n in opt.names)
    if opt.takes_value:
        tag += f" \\fI{esc(opt.placeholder)}\\fR"
    body = " ".join(([esc(sentence(opt.desc))] if opt.desc else []) + notes(opt))
    return [".TP", line(tag), line(body)]


def positional_entry(opt):
    body = " ".join(([esc(sentence(opt.desc))] if opt.desc else []) + ([] if opt.required else ["Optional."]))
    return [".TP", f"\\fI{esc(opt.names[0])}\\fR" + (f" {esc(opt.multi)}" if opt.multi else ""), line(body)]


def footer(lines):
    """A command's footer: 'Title:' over indented lines (examples) becomes a subsection of
    command/comment pairs; 'Title: text' a subsection of text; anything else a paragraph."""
    out = []
    for text in lines:
        if not text.strip():
            continue
        if text.startswith(" "):
            cmd, _, comment = text.strip().partition("  ")
            out += [".TP", line(f"\\fB{esc(cmd)}\\fR")]
            out += [line(esc(comment.strip()))] if comment.strip() else []
        elif re.match(r"^[A-Z][\w ]{0,30}:$", text):
            out += [f'.SS "{esc(text[:-1])}"']
        elif re.match(r"^[A-Z][\w ]{0,30}: ", text):
            title, _, rest = text.partition(": ")
            out += [f'.SS "{esc(title)}"', line(esc(rest.strip()))]
        else:
            out += [".PP", line(esc(text.strip()))]
    return out


def command_section(cmd):
    out = [f'.SH "{esc(("gltf-bake " + cmd.name).upper())}"', line(usage(cmd.usage)), ".PP",
           line(esc(cmd.description))]
    if cmd.positionals:
        out.append(".SS Arguments")
        for p in cmd.positionals:
            out += positional_entry(p)
    for g in cmd.groups:
        out.append(f'.SS "{esc(g.title)}"')
        for o in g.options:
            out += option_entry(o)
    return out + footer(cmd.footer)


def page(binary):
    top, commands = cli_help.read_program(binary)
    version = subprocess.run([binary, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    summary = re.sub(r"^gltf-bake:\s*", "", top.description)
    out = [
        ".\\\" gltf-bake(1), generated by dist/gen_man.py from gltf-bake's --help: edit the program's help, not this.",
        f'.TH GLTF\\-BAKE 1 "" "{esc(version)}" "User Commands"',
        ".nh", ".ad l",
        ".SH NAME", f"gltf\\-bake \\- {esc(summary)}",
        ".SH SYNOPSIS", line(usage(top.usage))]
    for cmd in commands:
        out += [".br", line(usage(cmd.usage))]
    out += [".SH DESCRIPTION", line(esc(summary[:1].upper() + summary[1:]) + "."),
            "Each command has a section of its own below, with every option its \\fB\\-\\-help\\fR lists.", ".PP"]
    for name, desc in top.subcommands:
        out += [".TP", f"\\fB{esc(name)}\\fR", line(esc(desc))]
    out.append(".SH OPTIONS")
    for g in top.groups:
        for o in g.options:
            out += option_entry(o)
    out += footer(top.footer)
    for cmd in commands:
        out += command_section(cmd)
    out += [
        ".SH FILES",
        ".TP", "\\fIshare/bash\\-completion/completions/gltf\\-bake\\fR, \\fIshare/zsh/*/_gltf\\-bake\\fR",
        "Completions for bash and zsh: commands, options, mode names and file types, made from the same "
        "\\fB\\-\\-help\\fR as this page.",
        ".TP", "\\fIshare/doc/gltf\\-bake/\\fR",
        "README.md and docs/: a page per command (docs/cli\\-*.md), the interpolation modes, the conventions, "
        "installing (docs/install.md). Under /usr for the Debian package, else under the installation prefix.",
        ".SH SEE ALSO", "\\fBgltfpack\\fR(1), \\fBmake\\fR(1)"]
    return "\n".join(out) + "\n"


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: gen_man.py GLTF_BAKE OUT.1[.gz]")
    text = page(sys.argv[1]).encode("ascii")
    if sys.argv[2].endswith(".gz"):
        with open(sys.argv[2], "wb") as f, gzip.GzipFile(filename="", mode="wb", fileobj=f, compresslevel=9, mtime=0) as z:
            z.write(text)
    else:
        with open(sys.argv[2], "wb") as f:
            f.write(text)


if __name__ == "__main__":
    main()
