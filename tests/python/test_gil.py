"""The batch calls release the GIL: another Python thread runs while one is inside a batch.

The proof needs no timing threshold. With the switch interval set to an hour, the interpreter
never takes the GIL from a thread that is running Python; a waiting thread gets it only when
the running one blocks or releases it itself. The main thread waits on an Event that the
worker sets just before it calls the batch. If the batch holds the GIL, the main thread can
only wake after the worker has left the batch and set `done` (the worker then runs on until it
ends); if the batch releases it, the main thread wakes while the worker is still inside, and
sees `done` unset. The batch is long (a second or so) against the microseconds the wake takes.
"""
from __future__ import annotations

import sys
import threading
import time

import numpy as np
import pytest

from conftest import random_joints


def inside_batch_while_main_runs(call) -> tuple[bool, int]:
    started = threading.Event()
    done = []

    def worker():
        started.set()  # does not release the GIL
        call()
        done.append(True)

    old = sys.getswitchinterval()
    sys.setswitchinterval(3600.0)
    try:
        t = threading.Thread(target=worker)
        t.start()
        started.wait()  # blocks: the worker runs, and calls the batch
        # Here only when the worker gave the GIL up: inside the batch, or after it ended.
        still_inside = not done
        work = sum(range(10000))  # Python work done meanwhile (bounded: never spin on `done`)
        t.join()
    finally:
        sys.setswitchinterval(old)
    assert done
    return still_inside, work


@pytest.fixture(scope="module")
def big(request):
    import ik6r

    arm = ik6r.Arm.preset("paper")
    q = random_joints(arm, 200_000, seed=4)
    poses = arm.fk_batch(q)
    return arm, q, np.concatenate([poses] * 5)  # 1e6 poses


@pytest.mark.parametrize("which", ["ik_batch", "nearest_batch", "fk_batch"])
def test_main_thread_runs_during_batch(big, which):
    arm, q, poses = big
    seeds = np.zeros(6)
    calls = {
        "ik_batch": lambda: arm.ik_batch(poses),
        "nearest_batch": lambda: arm.nearest_batch(poses, seeds),
        "fk_batch": lambda: arm.fk_batch(np.concatenate([q] * 10)),
    }
    still_inside, work = inside_batch_while_main_runs(calls[which])
    assert still_inside, f"{which} held the GIL: the main thread ran only after it returned"
    assert work == sum(range(10000))


def test_the_check_catches_a_held_gil():
    """The same check on a call that keeps the GIL (a pure-Python loop of the same length) says so."""

    def busy():
        end = time.perf_counter() + 0.3
        while time.perf_counter() < end:
            pass

    still_inside, _ = inside_batch_while_main_runs(busy)
    assert not still_inside


def test_two_threads_in_batches_at_once(big):
    """Two Python threads in batches at the same time get their own right answers, and the
    wall time of the pair against one thread doing both is printed (pytest -s) for a look: it
    is near 0.5 on two idle cores, not asserted, as a shared machine makes it anything."""
    arm, _, poses = big
    half = poses[:200_000]
    ref = arm.ik_batch(half)
    out = [None, None]

    def run(i):
        out[i] = arm.ik_batch(half)

    t0 = time.perf_counter()
    run(0)
    run(1)
    serial = time.perf_counter() - t0
    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    parallel = time.perf_counter() - t0
    for r in out:
        assert np.array_equal(r.joints, ref.joints) and np.array_equal(r.status, ref.status)
    print(f"two threads: {parallel:.3f} s, one thread both batches: {serial:.3f} s, ratio {parallel / serial:.2f}")
