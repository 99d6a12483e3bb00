"""The command line of gltf-bake as data, read from the built program's --help (CLI11's layout), so
that the man page and the shell completions made from it (gen_man.py, gen_completions.py) follow
every new or renamed flag without anyone editing them.

    python3 -B dist/cli_help.py build/gltf-bake     prints the model as JSON (for a look at it)

The reader is strict: a help line it cannot place stops the build with the line quoted, rather
than leaving a flag out of the man page or the completions."""
import dataclasses
import json
import re
import subprocess
import sys

INDENT = "  "  # CLI11 indents every entry by two spaces; deeper lines continue a description


@dataclasses.dataclass
class Option:
    names: list          # ["-o", "--out"]; a positional has its one name, e.g. ["IN"]
    desc: str = ""
    value: str = ""      # what CLI11 printed after the names, as printed ("" for a flag)
    takes_value: bool = False
    placeholder: str = ""  # "MODE", "TEXT", "auto|on|off"
    check: str = ""      # CLI11's validator text after ':' ("{on,off}", "INT in [1 - 4096]", "POSITIVE")
    default: str = ""
    choices: list = dataclasses.field(default_factory=list)
    multi: str = ""      # "..." (several values, or repeatable) or "x N" (exactly N values)
    required: bool = False
    env: str = ""        # the environment variable that sets it
    needs: list = dataclasses.field(default_factory=list)
    excludes: list = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Group:
    title: str           # "Options", "Curves", ...
    options: list


@dataclasses.dataclass
class Command:
    name: str            # "" for the program itself
    description: str
    usage: str
    positionals: list
    groups: list
    subcommands: list    # [(name, description)]
    footer: list         # the lines after the last group, as printed (examples, exit codes)


def help_text(binary, *args):
    p = subprocess.run([binary, *args, "--help"], capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        sys.exit(f"{binary} {' '.join(args)} --help: exit {p.returncode}\n{p.stderr}")
    return p.stdout


# CLI11's Formatter::make_option_opts: TYPE[:CHECK][=DEFAULT][ ...| x N][ REQUIRED][ (Env:E)]
# [ Needs: -a -b][ Excludes: -c]. The check may hold spaces ("INT in [1 - 4096]").
VALUE_RE = re.compile(
    r"^(?P<type>[^\s:=]+)(?::(?P<check>\{[^}]*\}|[^\s=]+(?: in \[[^\]]*\])?))?"
    r"(?:=(?P<default>\S*))?(?P<multi> \.\.\.| x \d+)?(?P<required> REQUIRED)?"
    r"(?: \(Env:(?P<env>[^)]*)\))?(?P<links>(?: (?:Needs|Excludes):(?: -{1,2}[\w-]+)+)*)$")
LINKS_ONLY_RE = re.compile(r"^(?P<links>(?: ?(?:Needs|Excludes):(?: -{1,2}[\w-]+)+)*)$")
CLI11_CHECKS = ("POSITIVE", "NONNEGATIVE", "NUMBER", "FILE", "DIR", "PATH(existing)", "PATH(non-existing)", "IPV4")
WORD_CHOICES_RE = re.compile(r"^[a-z0-9][a-z0-9-]*(?:\|[a-z0-9][a-z0-9-]*)+$")


def parse_links(text, opt):
    for kind, names in re.findall(r"(Needs|Excludes):((?: -{1,2}[\w-]+)+)", text):
        (opt.needs if kind == "Needs" else opt.excludes).extend(names.split())


def parse_value(value, opt, line):
    """Fills opt from the text CLI11 printed after an option's names."""
    opt.value = value
    m = LINKS_ONLY_RE.match(value)
    if m:  # a flag, perhaps with Needs:/Excludes:
        parse_links(value, opt)
        return
    m = VALUE_RE.match(value)
    if not m:
        sys.exit(f"cli_help.py: cannot read the value part {value!r} of help line:\n{line}")
    opt.takes_value = True
    opt.placeholder = m["type"]
    opt.check = m["check"] or ""
    opt.default = m["default"] or ""
    opt.multi = (m["multi"] or "").strip()
    opt.required = bool(m["required"])
    opt.env = m["env"] or ""
    parse_links(m["links"], opt)
    if opt.check and not (opt.check.startswith("{") or " in [" in opt.check or opt.check in CLI11_CHECKS):
        opt.placeholder, opt.check = f"{opt.placeholder}:{opt.check}", ""  # a name such as START:END
    if opt.check.startswith("{"):
        opt.choices = [c for c in opt.check[1:-1].split(",") if c]
    elif WORD_CHOICES_RE.match(opt.placeholder):
        opt.choices = opt.placeholder.split("|")


def split_entry(line, next_line, column):
    """'  -o,--out OUT REQUIRED   Output file' -> ('-o,--out OUT REQUIRED', 'Output file'). CLI11
    pads the names to the description column, or, when they reach it, puts the description on the
    next line; names just short of the column leave a single space before the description."""
    text = line.strip()
    if "  " in text:
        head, _, desc = text.partition("  ")
        return head.strip(), desc.strip()
    if next_line.startswith(INDENT + " ") or len(line) <= column or line[column - 1] != " ":
        return text, ""
    return line[:column].strip(), line[column:].strip()


def parse_option(head, desc, line):
    names, _, value = head.partition(" ")
    opt = Option(names=names.split(","), desc=desc)
    if not all(re.match(r"^-{1,2}[A-Za-z0-9][\w-]*$", n) for n in opt.names):
        sys.exit(f"cli_help.py: not an option name in help line:\n{line}")
    parse_value(value.strip(), opt, line)
    return opt


def parse_positional(head, desc, line):
    name, _, value = head.partition(" ")
    opt = Option(names=[name], desc=desc)
    if value:
        parse_value(value.strip(), opt, line)
    return opt


def blocks(lines):
    """Splits CLI11's help into the text before 'Usage:', the usage line, and headed blocks of
    indented entries ([title, [entry lines]]), the footer being everything after the last block."""
    i = 0
    desc = []
    while i < len(lines) and not lines[i].startswith("Usage:"):
        desc.append(lines[i])
        i += 1
    if i == len(lines):
        sys.exit("cli_help.py: no 'Usage:' line in the help text")
    usage = lines[i][len("Usage:"):].strip()
    i += 1
    heads = []
    footer = []
    while i < len(lines):
        line = lines[i]
        i += 1
        if not line.strip():
            continue
        title = line[:-1] if re.match(r"^\S[^:]*:$", line) else None
        entries = []
        while title is not None and i < len(lines) and (lines[i].startswith(INDENT) or not lines[i].strip()):
            entries.append(lines[i])
            i += 1
        first = next((e for e in entries if e.strip()), "")
        is_group = title in ("Positionals", "Subcommands") or first.startswith(INDENT + "-")
        if title is None or not is_group:
            footer = lines[i - 1 - len(entries):]
            break
        heads.append([title, [e for e in entries if e.strip()]])
    while footer and not footer[-1].strip():
        footer.pop()
    return " ".join(d.strip() for d in desc if d.strip()), usage, heads, footer


def entries_of(lines):
    """Joins each entry with its continuation lines (deeper indent): [(head, desc, first line)]."""
    deeper = [len(l) - len(l.lstrip()) for l in lines if l.startswith(INDENT + " ")]
    column = min(deeper) if deeper else 30  # CLI11's default column width
    out = []
    for i, line in enumerate(lines):
        if line.startswith(INDENT) and not line.startswith(INDENT + " "):
            head, desc = split_entry(line, lines[i + 1] if i + 1 < len(lines) else "", column)
            out.append([head, desc, line])
        elif out:
            out[-1][1] = (out[-1][1] + " " + line.strip()).strip()
        else:
            sys.exit(f"cli_help.py: a continuation line without an entry:\n{line}")
    return out


def parse_help(name, text):
    desc, usage, heads, footer = blocks(text.splitlines())
    cmd = Command(name=name, description=desc, usage=usage, positionals=[], groups=[],
                  subcommands=[], footer=footer)
    for title, lines in heads:
        entries = entries_of(lines)
        if title == "Positionals":
            cmd.positionals = [parse_positional(h, d, l) for h, d, l in entries]
        elif title == "Subcommands":
            cmd.subcommands = [(h, d) for h, d, _ in entries]
        else:
            cmd.groups.append(Group(title, [parse_option(h, d, l) for h, d, l in entries]))
    return cmd


def read_program(binary):
    """The program's own help and each subcommand's, as Command values: (top, [commands])."""
    top = parse_help("", help_text(binary))
    if not top.subcommands:
        sys.exit(f"cli_help.py: {binary} --help lists no subcommands")
    return top, [parse_help(n, help_text(binary, n)) for n, _ in top.subcommands]


def options(cmd):
    return [o for g in cmd.groups for o in g.options]


# A run of three or more lower-case words in a description, "a, b, c" or "a, b or c", ending the
# sentence or clause: the names a MODE-like placeholder stands for ("auto, step, linear, ...").
WORD = r"[a-z][a-z0-9]*(?:-[a-z0-9]+)*"
LIST_RE = re.compile(rf"(?:^|(?<=: )|(?<=\()|(?<=, ))({WORD}(?:, {WORD})+(?:,? or {WORD})?)(?=[.;:)]|$)")


def listed_words(desc):
    for m in LIST_RE.finditer(desc):
        words = re.split(r",? or |, ", m[1])
        if len(words) >= 3:
            return words
    return []


def placeholder_words(commands):
    """{placeholder: names}, from each option whose description lists what its placeholder stands
    for: --interp MODE 'Curve for every path: auto, step, ...' gives MODE to --rotation MODE too."""
    found = {}
    for cmd in commands:
        for o in options(cmd) + cmd.positionals:
            if o.takes_value and not o.choices and o.placeholder.isupper() and o.placeholder not in CLI11_TYPES:
                words = listed_words(o.desc)
                if words and len(words) > len(found.get(o.placeholder, [])):
                    found[o.placeholder] = words
    return found


FILE_TYPES = ("gltf", "glb", "png", "json")  # the file types the commands read and write
CLI11_TYPES = ("TEXT", "INT", "UINT", "FLOAT", "NUMBER", "BOOLEAN", "ENUM", "CHAR")  # a type, not a name


def value_kind(opt, words, commands=()):
    """What a shell should offer for an option's value or a positional:
    ('words', [...]), ('files', [extensions]) ([] = any file), ('dirs', []), ('commands', [...])
    or ('none', []) for numbers and free text."""
    ph, desc, check = opt.placeholder, opt.desc, opt.check
    positional = not opt.names[0].startswith("-")
    if positional and ph in ("", "TEXT"):
        ph = opt.names[0]  # "IN TEXT REQUIRED": the name says more than CLI11's type
    if opt.choices:
        return "words", opt.choices
    if ph in words:
        return "words", words[ph]
    own = listed_words(desc)
    if own:
        return "words", own
    text = f"{ph} {desc}"
    exts = [e for e in FILE_TYPES
            if re.search(rf"(?<![\w-])\.{e}\b", text, re.I) or re.search(rf"\b{e.upper()}\b", text)]
    if exts:
        return "files", exts
    if ph in ("DIR", "DIRECTORY") or check.startswith("DIR") or re.search(r"\bdirectory\b", desc, re.I):
        return "dirs", []
    if ph in ("FILE", "PATH", "IN", "OUT") or check.startswith(("FILE", "PATH")) or re.search(r"\bfile\b", text, re.I):
        return "files", []
    if commands and (ph in ("COMMAND", "SUBCOMMAND") or re.search(r"\bcommand\b", desc, re.I)):
        return "commands", list(commands)
    if positional:
        return "files", []  # a path is what a positional most often is
    return "none", []


def main():
    top, commands = read_program(sys.argv[1])
    print(json.dumps({"top": dataclasses.asdict(top), "commands": [dataclasses.asdict(c) for c in commands],
                      "placeholder_words": placeholder_words(commands)}, indent=1))


if __name__ == "__main__":
    main()
