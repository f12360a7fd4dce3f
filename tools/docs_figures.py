#!/usr/bin/env python3
"""Keeps the tables of docs/benchmarks.md true to the commands that make them.

    python3 tools/docs_figures.py [--check] [--only TEXT] [FILE...]

Each generated table sits between two marker lines:

    <!-- figures: COMMAND -->
    | the table, as COMMAND prints it |
    <!-- end figures -->

`<!-- figures 2: COMMAND -->` takes the second table COMMAND prints (a command that prints
several tables is run once for all of its blocks). COMMAND is run by the shell from the
repository's root, and its markdown table replaces the block's lines. A table that no
command makes (a figure read off a profiler, a table of facts) is preceded by one line
`<!-- figures by hand: WHY -->` instead, so that it is a choice, not an oversight.

Without `--check` the script reruns every block's command (or those whose command contains
`--only`'s text) and rewrites the file: the figures are measurements, so run it on a quiet
host after `cargo build --release --workspace`. With `--check` it runs nothing: it checks
that every table has a marker, that every block is closed, and that each command's program
exists (a script in the tree, a binary of the workspace, or a program on PATH), which is
cheap enough for CI.

FILE defaults to docs/benchmarks.md. Exit status: 0 when all is well, 1 on a problem found
(each printed as FILE:LINE: message), 2 on a command that failed.
"""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

BEGIN = re.compile(r"^<!-- figures(?: (\d+))?: (.+?) -->$")
BY_HAND = re.compile(r"^<!-- figures by hand: .+ -->$")
END = "<!-- end figures -->"
# Interpreters whose first argument is the program that has to exist.
INTERPRETERS = {"python3", "python", "bash", "sh"}


class Block:
    """A generated block: the lines strictly between its markers are `start..end`."""

    def __init__(self, line, index, command):
        self.line = line  # 0-based line of the opening marker
        self.index = index  # which table of the command's output, from 1
        self.command = command
        self.end = None  # 0-based line of the closing marker


def is_table(line):
    return line.startswith("|")


def parse(path, lines):
    """The blocks of `lines` and the problems of their markers, as (line, message)."""
    blocks, problems = [], []
    open_block = None
    by_hand = False
    in_fence = False
    for i, raw in enumerate(lines):
        line = raw.rstrip("\n")
        if line.startswith("```"):
            in_fence = not in_fence
        if in_fence:
            continue
        m = BEGIN.match(line)
        if m:
            if open_block:
                problems.append((i, "a figures block opens inside another"))
            open_block = Block(i, int(m.group(1) or 1), m.group(2))
            blocks.append(open_block)
            continue
        if line == END:
            if not open_block:
                problems.append((i, "an end of figures without a block"))
            else:
                open_block.end = i
                open_block = None
            continue
        if BY_HAND.match(line):
            by_hand = True
            continue
        # The first line of a table needs a block around it or a by-hand marker before it.
        if is_table(line) and (i == 0 or not is_table(lines[i - 1])):
            if not open_block and not by_hand:
                problems.append((i, "a table without a figures marker"))
        if line.strip() and not is_table(line):
            by_hand = False
    if open_block:
        problems.append((open_block.line, "a figures block that is never closed"))
    return blocks, problems


def workspace_binaries():
    """The names of the binaries the workspace builds (its packages' and [[bin]] names)."""
    names = set()
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = [d for d in dirnames if d not in ("target", ".git", "node_modules")]
        if "Cargo.toml" in filenames:
            with open(os.path.join(dirpath, "Cargo.toml")) as f:
                section = None
                for line in f:
                    line = line.strip()
                    if line.startswith("["):
                        section = line
                    m = re.match(r'^name\s*=\s*"([^"]+)"', line)
                    if m and section in ("[package]", "[[bin]]"):
                        names.add(m.group(1))
    return names


def program_problem(command, binaries):
    """Why `command`'s program does not exist, or None."""
    try:
        words = shlex.split(command)
    except ValueError as e:
        return f"the command does not parse: {e}"
    # Skip the environment assignments (`LIMIT=120 tools/x.sh`).
    while words and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[0]):
        words.pop(0)
    if not words:
        return "an empty command"
    program = words[0]
    if program in INTERPRETERS and len(words) > 1:
        program = words[1]
    if "/" not in program:
        return None if shutil.which(program) else f"{program} is not on PATH"
    parts = os.path.normpath(program).split(os.sep)
    if parts[:2] in (["target", "release"], ["target", "debug"]):
        name = parts[-1]
        return None if name in binaries else f"{name} is not a binary of the workspace"
    if not os.path.isfile(os.path.join(ROOT, program)):
        return f"{program} does not exist"
    return None


def tables(text):
    """The markdown tables in `text`, each as its list of lines."""
    found, current = [], []
    for line in text.splitlines():
        if is_table(line):
            current.append(line)
        elif current:
            found.append(current)
            current = []
    if current:
        found.append(current)
    return found


def regenerate(path, lines, blocks, only):
    """Reruns the blocks' commands and returns the new lines."""
    outputs = {}
    new = list(lines)
    # From the last block up, so that the earlier blocks' line numbers stay valid.
    for b in sorted(blocks, key=lambda b: b.line, reverse=True):
        if only and only not in b.command:
            continue
        if b.command not in outputs:
            print(f"{path}:{b.line + 1}: running {b.command}", file=sys.stderr)
            r = subprocess.run(b.command, shell=True, cwd=ROOT, stdout=subprocess.PIPE,
                               text=True)
            if r.returncode != 0:
                print(f"{path}:{b.line + 1}: {b.command} failed ({r.returncode})",
                      file=sys.stderr)
                sys.exit(2)
            outputs[b.command] = tables(r.stdout)
        found = outputs[b.command]
        if len(found) < b.index:
            print(f"{path}:{b.line + 1}: {b.command} printed {len(found)} tables, "
                  f"not {b.index}", file=sys.stderr)
            sys.exit(2)
        new[b.line + 1:b.end] = [t + "\n" for t in found[b.index - 1]]
    return new


def write_atomic(path, lines):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".figures-")
    with os.fdopen(fd, "w") as f:
        f.writelines(lines)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="run nothing; check the markers and the commands' programs")
    ap.add_argument("--only", help="rerun only the blocks whose command contains this")
    ap.add_argument("files", nargs="*", default=[os.path.join(ROOT, "docs", "benchmarks.md")])
    args = ap.parse_args()
    binaries = workspace_binaries() if args.check else set()
    status = 0
    for path in args.files:
        with open(path) as f:
            lines = f.readlines()
        blocks, problems = parse(path, lines)
        if args.check:
            for b in blocks:
                why = program_problem(b.command, binaries)
                if why:
                    problems.append((b.line, why))
        for line, message in sorted(problems):
            print(f"{path}:{line + 1}: {message}", file=sys.stderr)
            status = 1
        if problems or args.check:
            continue
        new = regenerate(path, lines, blocks, args.only)
        if new != lines:
            write_atomic(path, new)
            print(f"{path}: rewritten", file=sys.stderr)
    if args.check and status == 0:
        print(f"figures: markers and commands in order in {len(args.files)} file(s)",
              file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
