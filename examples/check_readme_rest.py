#!/usr/bin/env python3
"""Runs README.md's REST command blocks against a running server, for ctest.

    check_readme_rest.py http://127.0.0.1:PORT [--cli PATH/TO/ik6r]

Takes the curl block under '## REST from the shell and from Python' (and, with --cli, the
`ik6r remote` block under '## The command line: `ik6r`'), points it at the given server
instead of http://127.0.0.1:8080, runs it with bash -e, and checks that every command printed
one JSON object without an "error" member. So the README's commands keep working as the
server changes.
"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REST_SECTION = "## REST from the shell and from Python"
CLI_SECTION = "## The command line: `ik6r`"
README_CLI = "build/backend/cli/ik6r"


def readme_block(section_title, must_contain):
    """The first ```sh block of the section that contains `must_contain`."""
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = re.search(r"^" + re.escape(section_title) + r"\s*$(.*?)(?=^## |\Z)", text, re.M | re.S)
    if not section:
        raise ValueError(f"README.md has no section '{section_title}'")
    for block in re.findall(r"```sh\n(.*?)```", section.group(1), re.S):
        if must_contain in block:
            return block
    raise ValueError(f"README.md's section '{section_title}' has no ```sh block with '{must_contain}'")


def run_block(block, command_prefix, url, replacements=()):
    """Runs the block; the number of problems found (0 when every command answered JSON)."""
    calls = len(re.findall(r"^" + re.escape(command_prefix), block, re.M))
    if calls == 0:
        raise ValueError(f"the README block has no '{command_prefix}' command")
    script = block.replace("http://127.0.0.1:8080", url)
    for old, new in replacements:
        script = script.replace(old, new)
    result = subprocess.run(["bash", "-e", "-c", script], capture_output=True, text=True, timeout=120)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    if result.returncode != 0:
        print(f"check_readme_rest: the README's '{command_prefix}' block failed (exit {result.returncode})",
              file=sys.stderr)
        return 1
    docs = json_documents(result.stdout)
    bad = [d for d in docs if not isinstance(d, dict) or "error" in d]
    if len(docs) != calls or bad:
        print(f"check_readme_rest: {calls} '{command_prefix}' commands gave {len(docs)} JSON replies; "
              f"errors: {bad}", file=sys.stderr)
        return 1
    print(f"\ncheck_readme_rest: {calls} README '{command_prefix}' commands answered")
    return 0


def json_documents(text):
    decoder, docs, i = json.JSONDecoder(), [], 0
    while True:
        while i < len(text) and text[i].isspace():
            i += 1
        if i == len(text):
            return docs
        doc, i = decoder.raw_decode(text, i)
        docs.append(doc)


def main():
    args = sys.argv[1:]
    cli = None
    if len(args) == 3 and args[1] == "--cli":
        cli = args[2]
        args = args[:1]
    if len(args) != 1 or not args[0].startswith("http://"):
        print("usage: check_readme_rest.py http://HOST:PORT [--cli PATH/TO/ik6r]", file=sys.stderr)
        return 2
    if not shutil.which("curl"):
        print("check_readme_rest: curl is not installed; skipping", file=sys.stderr)
        return 77
    url = args[0].rstrip("/")
    problems = run_block(readme_block(REST_SECTION, "curl "), "curl ", url)
    if cli is not None:
        block = readme_block(CLI_SECTION, README_CLI + " remote")
        problems += run_block(block, README_CLI + " remote", url, [(README_CLI, shlex.quote(cli))])
    return 1 if problems else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (OSError, ValueError, subprocess.SubprocessError) as e:
        print(f"check_readme_rest: {e}", file=sys.stderr)
        sys.exit(1)
