#!/usr/bin/env python3
"""ik6r from Python against the C++ path, and the per-call overhead of arm.ik().

    bench/python/bench_batch.py [--n 1e6] [--repeat 5] [--arm paper]

Table 1, per pose at N poses (random joints within the limits, through fk), all in this process
on the same poses (ik6r._ik6r._bench.time_cpp: the poses copied into the solver's own types
first, untimed): the C++ single-call loop (inverse() or nearest() pose by pose into a vector),
the C++ batch (one inverseBatch() into SlotArrays or nearestBatch() into Nearest[n], buffers
touched beforehand: what `ik6r batch` does), and arm.ik_batch / arm.nearest_batch on the numpy
array, once into fresh result arrays and once into arrays passed with out= (reused, as a loop
over chunks does). The ratios are against the C++ batch; target: within 10 %.
Table 2, one pose per call: arm.ik(pose) against what it runs in C++ (inverse() and the best
slot), the difference being the overhead of the call from Python. Target: <= 2 us.
Then threads: one batch on threads=2 against threads=1, and two Python threads each with half.

Measurements are interleaved and the best of --repeat is kept, since a shared machine adds
noise to each run; the figures are medians of nothing and come with the machine's load.
"""
from __future__ import annotations

import argparse
import os
import threading
import time
import timeit
from typing import Any, Callable

import numpy as np

import ik6r
from ik6r import _ik6r


def count(text: str) -> int:
    return int(float(text))


def best_of(repeat: int, fns: dict) -> dict:
    """Each function run once per round, rounds interleaved; the best wall time of each."""
    best = {k: float("inf") for k in fns}
    for _ in range(repeat):
        for k, f in fns.items():
            t = f()
            best[k] = min(best[k], t)
    return best


def timed(f):
    def run():
        t0 = time.perf_counter()
        f()
        return time.perf_counter() - t0
    return run


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=count, default=10**6, help="poses per batch (default 1e6)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--arm", default="paper")
    ap.add_argument("--calls", type=count, default=200_000, help="single calls timed per round")
    args = ap.parse_args()

    arm = ik6r.Arm.preset(args.arm)
    rng = np.random.default_rng(1)
    lo = np.where(arm.continuous, -np.pi, arm.lower)
    hi = np.where(arm.continuous, np.pi, arm.upper)
    q = rng.uniform(lo, hi, size=(args.n, 6))
    poses64 = arm.fk_batch(q)
    n = args.n
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"ik6r {ik6r.__version__}, arm {arm.name}, N = {n:,}, limits on, one thread, best of {args.repeat}; "
          f"{os.cpu_count()} cores, load average {load:.2f}")
    print()
    print("Table 1: ns per pose")
    print(f"batch kernel: {_ik6r._bench.batch_path()}")
    print(f"{'call':<18}{'dtype':<9}{'C++ loop':>10}{'C++ batch':>11}{'Python':>10}{'ratio':>8}"
          f"{'Python out=':>13}{'ratio':>8}")
    rows = []
    for dtype in (np.float64, np.float32):
        poses = poses64.astype(dtype)
        seeds = q.astype(dtype)
        for nearest in (False, True):
            out: Any
            py: Callable[[], object]
            py_out: Callable[[], object]
            if nearest:
                out = (np.empty((n, 6), dtype), np.empty(n, np.uint8), np.empty(n, np.int8))
                py = lambda: arm.nearest_batch(poses, seeds)  # noqa: E731
                py_out = lambda: arm.nearest_batch(poses, seeds, out=out)  # noqa: E731
            else:
                out = (np.empty((n, 8, 6), dtype), np.empty((n, 8), np.uint8))
                py = lambda: arm.ik_batch(poses, seeds)  # noqa: E731
                py_out = lambda: arm.ik_batch(poses, seeds, out=out)  # noqa: E731
            py_out()  # the out= arrays touched once, as a reused buffer is
            fns = {
                "loop": lambda: _ik6r._bench.time_cpp(arm, poses, seeds, nearest=nearest, repeat=1) * n * 1e-9,
                "cpp": lambda: _ik6r._bench.time_cpp(arm, poses, seeds, nearest=nearest, batch=True, repeat=1) * n * 1e-9,
                "py": timed(py),
                "out": timed(py_out),
            }
            b = {k: v / n * 1e9 for k, v in best_of(args.repeat, fns).items()}
            name = "nearest_batch" if nearest else "ik_batch (all 8)"
            dt = np.dtype(dtype).name
            rows.append((name, dt, b))
            print(f"{name:<18}{dt:<9}{b['loop']:>10.1f}{b['cpp']:>11.1f}{b['py']:>10.1f}{b['py'] / b['cpp']:>8.3f}"
                  f"{b['out']:>13.1f}{b['out'] / b['cpp']:>8.3f}")

    print()
    print("Table 2: one pose per call, ns")
    pose = poses64[0]
    seed = q[0]
    reps = max(1, args.calls)
    t_ik = min(timeit.repeat(lambda: arm.ik(pose), number=reps, repeat=args.repeat)) / reps * 1e9
    t_ik_seed = min(timeit.repeat(lambda: arm.ik(pose, seed), number=reps, repeat=args.repeat)) / reps * 1e9
    t_near = min(timeit.repeat(lambda: arm.nearest(pose, seed), number=reps, repeat=args.repeat)) / reps * 1e9
    t_fk = min(timeit.repeat(lambda: arm.fk(seed), number=reps, repeat=args.repeat)) / reps * 1e9
    t_cpp = min(_ik6r._bench.time_cpp_single(arm, pose, calls=reps * 5) for _ in range(args.repeat))
    print(f"{'arm.ik(pose)':<28}{t_ik:>8.0f}   C++ inverse() + best slot {t_cpp:>6.0f}   overhead {t_ik - t_cpp:>6.0f}"
          f"   (target <= 2000)")
    print(f"{'arm.ik(pose, seed)':<28}{t_ik_seed:>8.0f}   overhead {t_ik_seed - t_cpp:>6.0f}")
    print(f"{'arm.nearest(pose, seed)':<28}{t_near:>8.0f}")
    print(f"{'arm.fk(q)':<28}{t_fk:>8.0f}")

    print()
    print("Threads (ik_batch, float64, wall time ratios; 2 idle cores give about 0.5)")
    half = poses64[: n // 2]
    one = timed(lambda: arm.ik_batch(poses64))
    two = timed(lambda: arm.ik_batch(poses64, threads=2))

    def two_python_threads():
        ts = [threading.Thread(target=arm.ik_batch, args=(half,)), threading.Thread(target=arm.ik_batch, args=(half,))]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    b = best_of(args.repeat, {"one": one, "two": two, "py2": timed(two_python_threads)})
    print(f"threads=2 / threads=1: {b['two'] / b['one']:.2f}; two Python threads with half each / one call: "
          f"{b['py2'] / b['one']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
