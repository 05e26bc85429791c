#!/usr/bin/env python3
"""A large IK batch spread over a Dask cluster, reported in poses per second.

The poses are made where they are solved: each task draws its own chunk of random joint
values within the limits (a generator seeded by the run's seed and the chunk's number), turns
them into flange poses with arm.fk_batch, and solves all 8 slots of each with arm.ik_batch.
A task sends back counts only, so neither the client nor any worker ever holds more than one
chunk per worker thread: 10^8 poses need no more memory than 10^6 (about 0.6 GB per chunk of
10^6 in float64). Each worker thread solves into the same result arrays task after task (out=).

    examples/python/dask_batch.py                      # 10^8 poses on a LocalCluster of this machine
    examples/python/dask_batch.py --poses 1e6 --workers 2
    examples/python/dask_batch.py --scheduler tcp://10.0.0.5:8786   # an existing cluster

On a cluster of other machines every worker needs ik6r importable (scripts/setup there, or
PYTHONPATH pointing at a build's python/ folder); the arm travels to the workers pickled.
Uses Debian's python3-dask and python3-distributed.
"""
from __future__ import annotations

import argparse
import os
import sys
import threading
import time

import numpy as np


def count(text: str) -> int:
    value = float(text)
    if value < 1 or value != int(value):
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text}")
    return int(value)


def result_buffers(rows: int, dtype, nearest: bool) -> tuple:
    """The out= arrays of this worker thread, made once and reused by every task of the same
    size: fresh result arrays cost the kernel a first touch of each page (on a VM, often more
    than the solve itself)."""
    from distributed import get_worker

    worker = get_worker()
    cache = worker.__dict__.setdefault("_ik6r_buffers", {})
    key = (threading.get_ident(), rows, np.dtype(dtype).name, nearest)
    if key not in cache:
        if nearest:
            cache[key] = (np.empty((rows, 6), dtype), np.empty(rows, np.uint8), np.empty(rows, np.int8))
        else:
            cache[key] = (np.empty((rows, 8, 6), dtype), np.empty((rows, 8), np.uint8))
    return cache[key]


def solve_chunk(arm, chunk: int, rows: int, seed: int, float32: bool, nearest: bool) -> dict:
    """One task: make `rows` poses and solve them. Runs on a worker."""
    import ik6r  # noqa: F401  (the arm's class; imported here so a worker loads it once)

    rng = np.random.default_rng([seed, chunk])
    lo = np.where(arm.continuous, -np.pi, arm.lower)
    hi = np.where(arm.continuous, np.pi, arm.upper)
    q = rng.uniform(lo, hi, size=(rows, 6))
    if float32:
        q = q.astype(np.float32)
    poses = arm.fk_batch(q)[:, :3, :]  # (rows, 3, 4): read in place, no copy
    out = result_buffers(rows, q.dtype, nearest)
    t0 = time.perf_counter()
    if nearest:
        status = arm.nearest_batch(poses, q, out=out).status
        ok = int((status == 0).sum())
    else:
        status = arm.ik_batch(poses, q, out=out).status
        ok = int((status == 0).any(axis=1).sum())
    seconds = time.perf_counter() - t0
    return {"rows": rows, "ok": ok, "status": np.bincount(status.ravel(), minlength=7).tolist(), "seconds": seconds}


def warm() -> str:
    import ik6r

    return ik6r.__version__


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--poses", type=count, default=10**8, help="how many poses in all (default 1e8)")
    ap.add_argument("--chunk", type=count, default=10**6, help="poses per task (default 1e6)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler; default: a LocalCluster")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="LocalCluster worker processes")
    ap.add_argument("--arm", default="paper", help="a preset name or an arm file")
    ap.add_argument("--float32", action="store_true", help="solve in float32")
    ap.add_argument("--nearest", action="store_true", help="the nearest solution (seeded) instead of all 8")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--min-ok", type=float, default=0.0,
                    help="exit 1 unless at least this fraction of poses has an exact solution (a check for CI)")
    args = ap.parse_args()

    import ik6r
    from distributed import Client, LocalCluster, as_completed

    arm = ik6r.Arm.preset(args.arm) if args.arm in ik6r.Arm.presets() else ik6r.Arm.from_file(args.arm)
    if args.scheduler:
        cluster = None
        client = Client(args.scheduler)
    else:
        # Worker processes on this machine, listening on loopback only; no dashboard (bokeh).
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None)
        client = Client(cluster)
    try:
        versions = set(client.run(warm).values())  # every worker imports ik6r before the clock starts
        nworkers = len(client.scheduler_info()["workers"])
        print(f"dask_batch: {args.poses:,} poses of {arm.name} in chunks of {args.chunk:,} on {nworkers} workers "
              f"({'scheduler ' + args.scheduler if args.scheduler else 'LocalCluster'}; ik6r {', '.join(sorted(versions))})")
        arm_future = client.scatter(arm, broadcast=True)
        sizes = [min(args.chunk, args.poses - start) for start in range(0, args.poses, args.chunk)]
        t0 = time.perf_counter()
        futures = [client.submit(solve_chunk, arm_future, k, n, args.seed, args.float32, args.nearest, pure=False)
                   for k, n in enumerate(sizes)]
        rows, ok, seconds = 0, 0, 0.0
        by_status = np.zeros(7, dtype=np.int64)
        done = 0
        next_report = 0.1
        for fut in as_completed(futures):
            r = fut.result()
            fut.release()
            rows += r["rows"]
            ok += r["ok"]
            by_status += r["status"]
            seconds += r["seconds"]
            done += 1
            if done / len(sizes) >= next_report and done < len(sizes):
                elapsed = time.perf_counter() - t0
                print(f"  {rows:,} poses, {elapsed:.1f} s, {rows / elapsed:,.0f} poses/s")
                next_report += 0.1
        wall = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    names = [s.name.lower() for s in ik6r.Status]
    print(f"poses/s: {rows / wall:,.0f} ({rows:,} poses in {wall:.2f} s wall, made and solved)")
    print(f"solving alone: {rows / seconds:,.0f} poses/s per worker "
          f"({seconds / rows * 1e9:.0f} ns/pose inside arm.{'nearest' if args.nearest else 'ik'}_batch)")
    share = ok / rows if rows else 0.0
    print(f"poses with an exact solution within the limits: {share:.4%}")
    print("slots by status: " + ", ".join(f"{n} {c:,}" for n, c in zip(names, by_status.tolist()) if c))
    if rows != args.poses:
        print(f"dask_batch: {rows:,} poses came back of {args.poses:,}", file=sys.stderr)
        return 1
    return 0 if share >= args.min_ok else 1


if __name__ == "__main__":
    sys.exit(main())
