#!/usr/bin/env python3
"""Runs the Cortex-M7 firmware under qemu-system-arm (mps2-an500) and checks what it prints.

  --check accuracy      the paper protocol on target: float within its bounds, no NaN,
                        and double (both paths: the plain solve and dbl-sp, the single-precision-FPU
                        path) equal to the host twin (same seed) within 1e-15 mean error
  --check cost          instructions per IK call (QEMU -icount: deterministic), stack
                        high-water mark and solver code size against ceilings, the kernel costs and
                        Table 4 beside the paper's board
  --check bad-arguments a bad command line ends the firmware with status 2 and a message

Instruction counts are not cycle counts (see firmware/README.md).
"""
import argparse
import re
import subprocess
import sys

RESULT = re.compile(r"^RESULT (.*)$", re.M)
COST = re.compile(r"^COST (.*)$", re.M)
STACK = re.compile(r"^STACK (.*)$", re.M)
SOLUTION = re.compile(r"^SOLUTION (.*)$", re.M)
TABLE4 = re.compile(r"^TABLE4 (.*)$", re.M)
KERNEL = re.compile(r"^KERNEL (\S+ \S+)", re.M)
DOUBLE_PATHS = ("double", "dbl-sp")  # the scalars the host twin must match to 1e-15
SOLVER_TEXT_TARGET = 9316  # bytes of float solver text (FK, inverse, nearest), firmware/README.md


def fields(text):
    out = {}
    for item in text.split():
        key, _, value = item.partition("=")
        out[key] = value
    return out


def run_firmware(args, firmware_args):
    semihosting = ",".join(["enable=on", "target=native", "arg=ik6r-firmware"] + ["arg=" + a for a in firmware_args])
    command = [args.qemu, "-M", "mps2-an500", "-cpu", "cortex-m7", "-nographic", "-monitor", "none",
               "-serial", "none", "-icount", "shift=0", "-semihosting-config", semihosting,
               "-kernel", args.firmware]
    try:
        done = subprocess.run(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        sys.exit(f"FAIL: qemu did not finish within {args.timeout} s: {' '.join(command)}")
    return done


def firmware_output(args):
    done = run_firmware(args, [f"samples={args.samples}", f"seed={args.seed}"])
    sys.stdout.write("\n".join(l for l in done.stdout.splitlines() if not l.startswith("SOLUTION ")) + "\n")
    if done.returncode != 0 or "DONE" not in done.stdout:
        sys.exit(f"FAIL: firmware exit status {done.returncode}\n{done.stderr}")
    return done.stdout


def results(text):
    table = {}
    for line in RESULT.findall(text):
        f = fields(line)
        table[(f["scalar"], f["variant"])] = f
    return table


class Checker:
    def __init__(self):
        self.failures = []

    def expect(self, ok, message):
        print(("ok      " if ok else "FAILED  ") + message)
        if not ok:
            self.failures.append(message)

    def finish(self):
        sys.stdout.flush()
        if self.failures:
            sys.exit(f"FAIL: {len(self.failures)} check(s) failed")
        print("PASS")


def solutions(text):
    out = {}
    for line in SOLUTION.findall(text):
        f = fields(line)
        out[(f["scalar"], f["variant"], int(f["sample"]))] = (int(f["index"]), [float(v) for v in f["q"].split(",")])
    return out


def compare_solutions(target, host, args, check):
    """Joint by joint: the chosen double solutions of target and host for every sample (both paths)."""
    variants = sorted({k[1] for k in host})
    for scalar in DOUBLE_PATHS:
        print(f"\n{scalar}, chosen solution target vs host: mean |dq| over all joints and samples, max |dq|, other slot")
        for variant in variants:
            diffs, other_slot, missing = [], 0, 0
            for j in range(args.samples):
                t, h = target.get((scalar, variant, j)), host.get((scalar, variant, j))
                if t is None or h is None:
                    missing += 1
                    continue
                other_slot += t[0] != h[0]
                diffs.extend(abs(a - b) for a, b in zip(t[1], h[1]))
            mean = sum(diffs) / len(diffs) if diffs else float("inf")
            print(f"  {variant:10} mean {mean:.3e}  max {max(diffs, default=float('inf')):.3e}  other slot {other_slot}")
            check.expect(missing == 0, f"{scalar} {variant}: a solution line for each of {args.samples} samples ({missing} missing)")
            check.expect(mean <= 1e-15, f"{scalar} {variant}: target solutions equal the host's within 1e-15 mean ({mean:.2e})")


def check_accuracy(args, check):
    target_text = firmware_output(args)
    target = results(target_text)
    host_run = subprocess.run([args.host_twin, "--samples", str(args.samples), "--seed", str(args.seed)],
                              stdout=subprocess.PIPE, text=True, timeout=args.timeout)
    check.expect(host_run.returncode == 0, f"host twin exit status {host_run.returncode}")
    host = results(host_run.stdout)
    compare_solutions(solutions(target_text), solutions(host_run.stdout), args, check)
    check.expect(len(target) == 18, f"target printed 18 result rows (3 paths x 6 variants; got {len(target)})")
    check.expect(set(target) == set(host), "target and host printed the same (scalar, variant) rows")
    print("\nscalar variant      target mean     host mean       |diff|     target max      host max")
    for key in sorted(target):
        t, h = target[key], host.get(key)
        if h is None:
            continue
        tm, hm = float(t["mean"]), float(h["mean"])
        print(f"{key[0]:6} {key[1]:10} {tm:14.6e} {hm:14.6e} {abs(tm - hm):10.2e} {float(t['p100']):14.6e}"
              f" {float(h['p100']):14.6e}")
    print()
    for (scalar, variant), t in sorted(target.items()):
        name = f"{scalar} {variant}"
        check.expect(int(t["samples"]) == args.samples, f"{name}: {t['samples']} samples")
        check.expect(int(t["nan"]) == 0, f"{name}: no NaN on target ({t['nan']})")
        check.expect(int(t["unsolved"]) == 0, f"{name}: every sample solved on target ({t['unsolved']} unsolved)")
        if scalar in DOUBLE_PATHS:
            h = host.get((scalar, variant))
            if h is not None:
                diff = abs(float(t["mean"]) - float(h["mean"]))
                check.expect(diff <= 1e-15, f"{name}: target mean {t['mean']} equals host {h['mean']} within 1e-15"
                                            f" (|diff| {diff:.2e})")
        else:
            check.expect(float(t["mean"]) <= 1e-6, f"{name}: mean joint error {t['mean']} <= 1e-6 rad")
            check.expect(float(t["p100"]) <= 1e-3, f"{name}: max joint error {t['p100']} <= 1e-3 rad")


def solver_sizes(map_path):
    """Bytes the solver adds to an application, from a probe image's link map."""
    text = open(map_path).read()
    text = text[text.find("Linker script and memory map"):]
    sizes = {}
    pending = None
    for line in text.splitlines():
        m = re.match(r"^ (\.[^\s]+)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)", line)
        if m is None and pending is not None:
            m2 = re.match(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)", line)
            if m2:
                m = (pending, m2.group(1), m2.group(2), m2.group(3))
        elif m is not None:
            m = m.groups()
        pending = None
        if m is None:
            single = re.match(r"^ (\.[^\s]+)\s*$", line)
            pending = single.group(1) if single else None
            continue
        section, _, size, origin = m
        kind = ("text" if section.startswith((".text", ".rodata")) else "data" if section.startswith(".data")
                else "bss" if section.startswith(".bss") else None)
        if kind is None or int(size, 16) == 0:
            continue
        owner = ("solver" if "libik6r_solver_m7.a" in origin else "libc+libm" if re.search(r"lib[cm]\.a", origin)
                 else "libgcc" if "libgcc.a" in origin else "board+main")
        sizes[(owner, kind)] = sizes.get((owner, kind), 0) + int(size, 16)
    return sizes


def check_cost(args, check):
    out = firmware_output(args)
    cost = {}
    for line in COST.findall(out):
        f = fields(line)
        cost[(f["scalar"], f["variant"], f["call"])] = float(f["mean"])
    stack = {}
    for line in STACK.findall(out):
        f = fields(line)
        stack[(f["scalar"], f["call"])] = int(f["bytes"])
    # The targets (explicit-2, firmware/README.md): double on the single-precision FPU below the paper's 65,520
    # cycles even at one instruction per cycle, and float below its earlier figures.
    targets = ((("dbl-sp", "explicit-2", "inverse"), 50000), (("dbl-sp", "explicit-2", "nearest"), 25000),
               (("float", "explicit-2", "inverse"), 5000), (("float", "explicit-2", "nearest"), 2000))
    print("\nInstructions per call (QEMU -icount; NOT cycles) against the targets, explicit-2:")
    for key, target in targets:
        value = cost.get(key, float("nan"))
        print(f"  {' '.join(key):28} {value:9.1f} -> target {target}: {'MET' if value <= target else 'MISSED'}")
    for key, ceiling in ((("float", "explicit-2", "nearest"), args.max_float_nearest),
                         (("float", "explicit-2", "inverse"), args.max_float_inverse),
                         (("dbl-sp", "explicit-2", "nearest"), args.max_dblsp_nearest),
                         (("dbl-sp", "explicit-2", "inverse"), args.max_dblsp_inverse)):
        value = cost.get(key)
        check.expect(value is not None and value <= ceiling,
                     f"{' '.join(key)}: {value} instructions/call <= ceiling {ceiling}")
    check.expect(len(cost) == 36, f"36 cost rows (3 paths x 6 variants x 2 calls; got {len(cost)})")
    for key, used in sorted(stack.items()):
        check.expect(used <= args.max_stack, f"stack {' '.join(key)}: {used} bytes <= {args.max_stack}")
    check.expect(len(stack) == 6, f"6 stack rows (got {len(stack)})")
    kernels = {line.split()[0].partition("=")[2] for line in KERNEL.findall(out)}
    check.expect({"ddiv", "sqrt", "atan2", "soft-sqrt", "soft-atan2", "soft-reciprocal"} <= kernels,
                 f"kernel cost lines printed ({len(kernels)})")
    table4 = [fields(line) for line in TABLE4.findall(out)]
    check.expect(len(table4) == 18, f"Table 4: a row per variant and path (18; got {len(table4)})")
    for row in table4:
        insn = float(row["insn"])
        check.expect(abs(float(row["us_ipc1"]) - insn / 260) < 0.01 and abs(float(row["us_ipc2"]) - insn / 520) < 0.01,
                     f"Table 4 {row['variant']} {row['path']}: {insn:.0f} instructions = {row['us_ipc1']} us at 1/cycle,"
                     f" {row['us_ipc2']} us at 2/cycle (260 MHz)")

    objects = subprocess.run([args.size_tool, "-t", args.solver_library], stdout=subprocess.PIPE, text=True)
    print("\narm-none-eabi-size of the solver objects (float and double, all variants):")
    print(objects.stdout)
    for map_path in args.size_map:
        sizes = solver_sizes(map_path)
        image = re.sub(r"\.map$", ".elf", map_path.split("/")[-1])
        print(f"Linked into a one-scalar application ({image}: FK, inverse, nearest), bytes:")
        for owner in ("solver", "libc+libm", "libgcc", "board+main"):
            print(f"  {owner:11} text {sizes.get((owner, 'text'), 0):6}  data {sizes.get((owner, 'data'), 0):5}"
                  f"  bss {sizes.get((owner, 'bss'), 0):6}")
        solver_text = sizes.get(("solver", "text"), 0)
        if "float" in image:
            # The ceiling is the float build's, the one the M7's single-precision FPU runs; the
            # target (firmware/README.md) is the 9,316 bytes it had before dbl-sp and the polynomial.
            print(f"  float solver text {solver_text} bytes -> target {SOLVER_TEXT_TARGET}:"
                  f" {'MET' if solver_text <= SOLVER_TEXT_TARGET else 'MISSED'}")
            check.expect(0 < solver_text <= args.max_solver_text,
                         f"{image}: solver text {solver_text} bytes <= {args.max_solver_text}")
        else:
            print(f"info    {image}: solver text {solver_text} bytes (double is soft-float on this FPU;"
                  f" the {args.max_solver_text}-byte target applies to the float build)")
            check.expect(solver_text > 0, f"{image}: solver text present")
        check.expect(sizes.get(("solver", "data"), 0) + sizes.get(("solver", "bss"), 0) == 0,
                     f"{image}: solver has no static data (data + bss == 0)")


def check_bad_arguments(args, check):
    for bad in (["samples=0"], ["samples=abc"], ["samples=10001"], ["seed=-1x"], ["colour=blue"]):
        done = run_firmware(args, bad)
        check.expect(done.returncode == 2 and "error:" in done.stdout,
                     f"{' '.join(bad)}: exit status {done.returncode} (want 2) with an error message")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--qemu", required=True)
    p.add_argument("--firmware", required=True)
    p.add_argument("--check", choices=["accuracy", "cost", "bad-arguments"], required=True)
    p.add_argument("--samples", type=int, default=300)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--timeout", type=float, default=240)
    p.add_argument("--host-twin")
    p.add_argument("--size-tool")
    p.add_argument("--solver-library")
    p.add_argument("--size-map", action="append", help="link map of a probe image (repeatable)")
    p.add_argument("--max-float-nearest", type=float, default=3000)
    p.add_argument("--max-float-inverse", type=float, default=8000)
    p.add_argument("--max-dblsp-nearest", type=float, default=25000)
    p.add_argument("--max-dblsp-inverse", type=float, default=50000)
    p.add_argument("--max-stack", type=int, default=2048)
    p.add_argument("--max-solver-text", type=int, default=12 * 1024)
    args = p.parse_args()
    check = Checker()
    if args.check == "accuracy":
        if not args.host_twin:
            p.error("--check accuracy needs --host-twin")
        check_accuracy(args, check)
    elif args.check == "cost":
        if not (args.size_tool and args.solver_library and args.size_map):
            p.error("--check cost needs --size-tool, --solver-library and --size-map")
        check_cost(args, check)
    else:
        check_bad_arguments(args, check)
    check.finish()


if __name__ == "__main__":
    main()
