#!/usr/bin/env python3
"""Where the instructions of one IK call go, exactly: runs ik6r-solver-float.elf (or -double) in QEMU
with one instruction per translation block and an execution trace (-singlestep -d exec), then
counts, for each solver entry point called from firmware_main (forward, inverse, nearest),
the instructions it retired in total and per function (self).

  bench/firmware/profile.py --qemu qemu-system-arm --elf build/firmware/target/ik6r-solver-float.elf
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

TRACE = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S*)")


def demangle(names):
    done = subprocess.run(["c++filt"], input="\n".join(names), stdout=subprocess.PIPE, text=True)
    return dict(zip(names, done.stdout.splitlines())) if done.returncode == 0 else {n: n for n in names}


def short(name):
    name = name.replace("(anonymous namespace)::", "").replace("ik6r::", "")
    return re.sub(r"\(.*", "", name)  # drop the parameter list


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--qemu", default="qemu-system-arm")
    p.add_argument("--elf", required=True)
    p.add_argument("--top", type=int, default=12)
    p.add_argument("--nm", default="arm-none-eabi-nm")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "trace.log")
        command = [args.qemu, "-M", "mps2-an500", "-cpu", "cortex-m7", "-nographic", "-monitor", "none",
                   "-serial", "none", "-icount", "shift=0", "-semihosting-config", "enable=on,target=native",
                   "-singlestep", "-d", "exec,nochain", "-D", log, "-kernel", args.elf]
        done = subprocess.run(command, stdin=subprocess.DEVNULL, timeout=120)
        if done.returncode != 0:
            sys.exit(f"qemu exit status {done.returncode}")
        trace = [(int(m.group(1), 16), m.group(2)) for m in map(TRACE.match, open(log)) if m]
    symbols = [s for _, s in trace]
    # Function entry addresses (Thumb: bit 0 of the symbol value is the mode, not the address).
    entries = set()
    listing = subprocess.run([args.nm, args.elf], stdout=subprocess.PIPE, text=True).stdout
    for line in listing.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "tTwW":
            entries.add(int(parts[0], 16) & ~1)
    names = demangle(sorted(set(symbols)))
    calls = []  # (entry symbol, Counter of self counts, Counter of entries)
    current = None
    for pc, s in trace:
        if s == "firmware_main":
            current = None
            continue
        if current is None:
            if calls or s.startswith("_ZN4ik6r"):
                current = (s, collections.Counter(), collections.Counter())
                calls.append(current)
            else:
                continue
        current[1][s] += 1
        if pc in entries:
            current[2][s] += 1
    print("Instructions retired per call (QEMU, one instruction per block; not cycles):")
    for entry, counts, entered in calls:
        total = sum(counts.values())
        print(f"\n{short(names[entry])}: {total} instructions\n  instr  share  calls  function (self)")
        for sym, n in counts.most_common(args.top):
            print(f"  {n:6}  {100.0 * n / total:5.1f}%  {entered[sym]:4}  {short(names[sym])}")


if __name__ == "__main__":
    main()
