"""Writes the bash and zsh completions of gltf-bake from the built program's --help and each
command's --help (through cli_help.py): the commands, every option of each command, and for each
value what to offer: the words its help lists (mode names such as catmull-rom, read from
"--interp MODE  Curve for every path: auto, step, ..."; choices such as {on,off} or auto|on|off),
files of the types its help names (.gltf/.glb, PNG), or nothing for numbers. The shell logic
is in the templates beside this script; only the tables come from here.

    python3 dist/gen_completions.py build/gltf-bake OUT.bash OUT.zsh"""
import os
import sys

import cli_help

HERE = os.path.dirname(os.path.abspath(__file__))
EXCLUSIVE = ("-h", "--help", "--help-all", "--version")  # CLI11's: each ends the command line


def kinds(top, commands):
    """{(command or '_', option name): kind}, {command: operand kind} and the kinds' inputs."""
    words = cli_help.placeholder_words(commands)
    names = [n for n, _ in top.subcommands]
    values, operands = {}, {}
    for cmd in [top] + commands:
        key = cmd.name or "_"
        for o in cli_help.options(cmd):
            if o.takes_value:
                for n in o.names:
                    values[(key, n)] = cli_help.value_kind(o, words, names)
        if cmd.positionals:
            operands[key] = cli_help.value_kind(cmd.positionals[0], words, names)
    return values, operands


def bash_kind(kind):
    what, args = kind
    return {"words": "w", "commands": "c", "files": "f", "dirs": "d", "none": "-"}[what] + ":" + " ".join(args)


def bash_quote(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("$", "\\$").replace("`", "\\`") + '"'


def bash_tables(top, commands):
    values, operands = kinds(top, commands)
    out = ["_gltf_bake_commands=" + bash_quote(" ".join(n for n, _ in top.subcommands)),
           "declare -gA _gltf_bake_options=("]
    for cmd in [top] + commands:
        flags = [n for o in cli_help.options(cmd) for n in o.names]
        out.append(f"  [{cmd.name or '_'}]=" + bash_quote(" ".join(flags)))
    out += [")", "declare -gA _gltf_bake_values=("]
    out += [f"  [{bash_quote(c + ' ' + n)}]={bash_quote(bash_kind(k))}" for (c, n), k in values.items()]
    out += [")", "declare -gA _gltf_bake_operands=("]
    out += [f"  [{c}]={bash_quote(bash_kind(k))}" for c, k in operands.items()]
    out.append(")")
    return "\n".join(out)


def zq(text):
    """A zsh single-quoted word."""
    return "'" + text.replace("'", "'\\''") + "'"


def zdesc(text):
    """Text inside an _arguments [explanation] or a message: brackets and colons escaped."""
    return text.replace("\\", "\\\\").replace("[", "\\[").replace("]", "\\]").replace(":", "\\:")


def zaction(kind):
    what, args = kind
    if what in ("words", "commands"):
        return "(" + " ".join(a.replace("(", "\\(").replace(")", "\\)") for a in args) + ")"
    if what == "files":
        if not args:
            return "_files"
        exts = "|".join(args + [a.upper() for a in args])
        return f'_files -g "*.({exts})(-.)"'
    if what == "dirs":
        return "_files -/"
    return " "  # a message, nothing to complete


def zsh_option(o, kind):
    """One _arguments spec (brace-expanded over the names when there are several)."""
    if set(o.names) & set(EXCLUSIVE):
        excl = "(- *)"
    else:
        excl = "(" + " ".join(o.names + o.excludes) + ")" if len(o.names) > 1 or o.excludes else ""
    count = int(o.multi[2:]) if o.multi.startswith("x ") else 1  # "x 2": two values each time
    if o.multi == "...":
        excl = "*"
    tail = f"[{zdesc(o.desc)}]"
    if o.takes_value:
        tail += f":{zdesc(o.placeholder)}:{zaction(kind)}" * count
    # -o+ and --out= : the value in the same word (-oX, --out=X) or the next, as CLI11 reads them.
    forms = [n + ("" if not o.takes_value else "=" if n.startswith("--") else "+") for n in o.names]
    if len(forms) == 1:
        return zq(excl + forms[0] + tail)
    return (zq(excl) if excl else "") + "{" + ",".join(forms) + "}" + zq(tail)


def zsh_text(top, commands):
    values, _ = kinds(top, commands)
    words = cli_help.placeholder_words(commands)
    names = [n for n, _ in top.subcommands]
    funcs = []
    for cmd in commands:
        specs = [zsh_option(o, values.get((cmd.name, o.names[0]))) for o in cli_help.options(cmd)]
        for i, p in enumerate(cmd.positionals):
            kind = cli_help.value_kind(p, words, names)
            pos = "*" if p.multi == "..." else str(i + 1)
            specs.append(zq(f"{pos}:{zdesc(p.names[0])}:{zaction(kind)}"))
        body = " \\\n    ".join(specs)
        funcs.append(f"_gltf_bake_{cmd.name}() {{\n  _arguments -s -S : \\\n    {body}\n}}\n")
    top_specs = "".join(f"    {zsh_option(o, values.get(('_', o.names[0])))} \\\n" for o in cli_help.options(top))
    cmds = "\n".join("        " + zq(zdesc(n) + ":" + d) for n, d in top.subcommands)
    with open(os.path.join(HERE, "_gltf-bake.zsh.in")) as f:
        text = f.read()
    return (text.replace("@FUNCTIONS@", "\n".join(funcs).rstrip() + "\n")
                .replace("@TOP_SPECS@\n", top_specs).replace("@COMMANDS@", cmds))


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: gen_completions.py GLTF_BAKE OUT.bash OUT.zsh")
    top, commands = cli_help.read_program(sys.argv[1])
    with open(os.path.join(HERE, "gltf-bake.bash.in")) as f:
        bash = f.read().replace("@TABLES@", bash_tables(top, commands))
    with open(sys.argv[2], "w") as f:
        f.write(bash)
    with open(sys.argv[3], "w") as f:
        f.write(zsh_text(top, commands))


if __name__ == "__main__":
    main()
