#!/usr/bin/env python3
"""Runs the curl block of README.md's REST section against a running server, for ctest.

    check_readme_rest.py http://127.0.0.1:PORT

Takes the first ```sh block under '## REST from the shell and from Python', points it at the
given server instead of http://127.0.0.1:8080, runs it with bash -e, and checks that every
curl printed one JSON object without an "error" member. So the README's commands keep
working as the server changes.
"""
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECTION = "## REST from the shell and from Python"


def readme_block():
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = re.search(r"^" + re.escape(SECTION) + r"\s*$(.*?)(?=^## |\Z)", text, re.M | re.S)
    if not section:
        raise ValueError(f"README.md has no section '{SECTION}'")
    block = re.search(r"```sh\n(.*?)```", section.group(1), re.S)
    if not block:
        raise ValueError(f"README.md's section '{SECTION}' has no ```sh block")
    return block.group(1)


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
    if len(sys.argv) != 2 or not sys.argv[1].startswith("http://"):
        print("usage: check_readme_rest.py http://HOST:PORT", file=sys.stderr)
        return 2
    if not shutil.which("curl"):
        print("check_readme_rest: curl is not installed; skipping", file=sys.stderr)
        return 77
    block = readme_block()
    calls = len(re.findall(r"^curl ", block, re.M))
    if calls == 0:
        raise ValueError("the README's REST block has no curl command")
    script = block.replace("http://127.0.0.1:8080", sys.argv[1].rstrip("/"))
    result = subprocess.run(["bash", "-e", "-c", script], capture_output=True, text=True, timeout=120)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    if result.returncode != 0:
        print(f"check_readme_rest: the README's REST block failed (exit {result.returncode})", file=sys.stderr)
        return 1
    docs = json_documents(result.stdout)
    bad = [d for d in docs if not isinstance(d, dict) or "error" in d]
    if len(docs) != calls or bad:
        print(f"check_readme_rest: {calls} curl commands gave {len(docs)} JSON replies; errors: {bad}", file=sys.stderr)
        return 1
    print(f"\ncheck_readme_rest: {calls} README curl commands answered")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (OSError, ValueError, subprocess.SubprocessError) as e:
        print(f"check_readme_rest: {e}", file=sys.stderr)
        sys.exit(1)
