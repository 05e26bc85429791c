#!/usr/bin/env python3
"""Runs an example against a process it starts first (the mock board or the server), for ctest.

    run_against.py --start "ik6r-mockboard --listen tcp://127.0.0.1:0" --ready 'tcp://\\S+' \\
                   -- dxl_ping {}

Starts the --start command in its own process group, waits (with a deadline) for a line of
its stdout matching --ready, runs the example with every `{}` replaced by the match (or the
match's first group), and stops the started process however the example ends. Exit code: the
example's, or 77 (ctest SKIP_RETURN_CODE) when the started program is not built, or 1 when it
never became ready.
"""
import argparse
import os
import re
import shlex
import signal
import subprocess
import sys
import threading
import time

SKIP = 77


def stop(proc):
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    except ProcessLookupError:
        pass


def wait_ready(proc, pattern, deadline_s):
    """The first match of `pattern` on the process's stdout, or None by the deadline."""
    found = {}
    done = threading.Event()

    def reader():
        for line in proc.stdout:
            sys.stderr.write("[started] " + line)
            m = pattern.search(line)
            if m and "value" not in found:
                found["value"] = m.group(1) if m.groups() else m.group(0)
                done.set()
        done.set()  # EOF: the process ended or closed stdout

    threading.Thread(target=reader, daemon=True).start()
    done.wait(deadline_s)
    return found.get("value")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", required=True, help="command line of the process to start first")
    parser.add_argument("--ready", required=True, help="regex on its stdout; the match is substituted for {}")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for --ready")
    parser.add_argument("example", nargs=argparse.REMAINDER, help="-- then the example's command line")
    args = parser.parse_args()
    example = args.example[1:] if args.example[:1] == ["--"] else args.example
    if not example:
        parser.error("no example command after --")

    start = shlex.split(args.start)
    if not (os.path.isfile(start[0]) and os.access(start[0], os.X_OK)):
        print(f"run_against: {start[0]} is not built; skipping", file=sys.stderr)
        return SKIP

    proc = subprocess.Popen(start, stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        value = wait_ready(proc, re.compile(args.ready), args.timeout)
        if value is None:
            print(f"run_against: {start[0]} printed no line matching {args.ready!r} "
                  f"within {args.timeout:.0f} s (exit code {proc.poll()})", file=sys.stderr)
            return 1
        command = [part.replace("{}", value) for part in example]
        print("run_against: " + shlex.join(command), file=sys.stderr)
        started = time.monotonic()
        rc = subprocess.call(command)
        print(f"run_against: example exited {rc} after {time.monotonic() - started:.1f} s", file=sys.stderr)
        return rc
    finally:
        stop(proc)


if __name__ == "__main__":
    sys.exit(main())
