"""The batch forms give, bit for bit, what the single calls give pose by pose, in every dtype,
layout and thread count."""
from __future__ import annotations

import numpy as np
import pytest

import ik6r
from conftest import random_joints


def poses_of(arm, n, seed=5, dtype=np.float64):
    q = random_joints(arm, n, seed=seed, margin=-0.3)  # some beyond the limits, too
    poses = arm.fk_batch(q)
    # Some out of reach, to cover the approximate slots.
    poses[::17, :3, 3] *= 3.0
    return poses.astype(dtype), q.astype(dtype)


def single(arm, poses, seeds, limits=True):
    joints = np.stack([arm.ik(p, s, limits).joints for p, s in zip(poses, seeds)])
    status = np.stack([arm.ik(p, s, limits).status for p, s in zip(poses, seeds)])
    return joints, status


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_ik_batch_equals_single(arm, dtype):
    poses, q = poses_of(arm, 400, dtype=dtype)
    seeds = (q + 0.1).astype(dtype)
    res = arm.ik_batch(poses, seeds)
    assert isinstance(res, ik6r.IkBatch)
    joints, status = res
    assert joints.shape == (400, 8, 6) and joints.dtype == dtype
    assert status.shape == (400, 8) and status.dtype == np.uint8
    j1, s1 = single(arm, poses, seeds)
    assert np.array_equal(joints, j1) and np.array_equal(status, s1)
    assert set(np.unique(status)) >= {ik6r.Status.OK, ik6r.Status.APPROXIMATE, ik6r.Status.JOINT_LIMIT}
    # Without limits.
    j2, s2 = arm.ik_batch(poses, seeds, limits=False)
    j3, s3 = single(arm, poses, seeds, limits=False)
    assert np.array_equal(j2, j3) and np.array_equal(s2, s3)


def test_layouts_read_in_place(paper):
    """(N, 3, 4), Fortran order, strided views and a (6,) seed: the same bits."""
    poses, q = poses_of(paper, 300)
    ref = paper.ik_batch(poses, np.broadcast_to(q[0], q.shape).copy())
    views = [
        poses[:, :3, :],
        np.asfortranarray(poses),
        np.ascontiguousarray(poses.transpose(0, 2, 1)).transpose(0, 2, 1),
    ]
    for v in views:
        got = paper.ik_batch(v, q[0])
        assert np.array_equal(got.joints, ref.joints) and np.array_equal(got.status, ref.status)
    # Every other pose of a bigger array.
    big = np.repeat(poses, 2, axis=0)
    got = paper.ik_batch(big[::2], q[0])
    assert np.array_equal(got.joints, ref.joints)
    # Lists and other dtypes are converted to float64.
    got = paper.ik_batch(poses[:5].tolist(), q[0].tolist())
    assert np.array_equal(got.joints, ref.joints[:5])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_nearest_batch_equals_single(arm, dtype):
    poses, q = poses_of(arm, 400, seed=9, dtype=dtype)
    seeds = (q - 0.05).astype(dtype)
    joints, status, index = arm.nearest_batch(poses, seeds)
    assert joints.shape == (400, 6) and joints.dtype == dtype and status.shape == (400,) and index.dtype == np.int8
    for i in range(len(poses)):
        n = arm.nearest(poses[i], seeds[i])
        assert np.array_equal(joints[i], n.joints) and status[i] == n.status and index[i] == n.index


@pytest.mark.parametrize("threads", [0, 2, 3])
def test_threads_change_nothing(paper, threads):
    poses, q = poses_of(paper, 20000, seed=2)
    one = paper.ik_batch(poses, q)
    many = paper.ik_batch(poses, q, threads=threads)
    assert np.array_equal(one.joints, many.joints) and np.array_equal(one.status, many.status)
    n1 = paper.nearest_batch(poses, q)
    n2 = paper.nearest_batch(poses, q, threads=threads)
    assert all(np.array_equal(a, b) for a, b in zip(n1, n2))
    assert np.array_equal(paper.fk_batch(q), paper.fk_batch(q, threads=threads))


def test_empty_batch(paper):
    joints, status = paper.ik_batch(np.zeros((0, 4, 4)))
    assert joints.shape == (0, 8, 6) and status.shape == (0, 8)
    assert paper.nearest_batch(np.zeros((0, 3, 4), np.float32), np.zeros(6)).joints.dtype == np.float32


def test_fk_batch_equals_fk(arm):
    q = random_joints(arm, 200)
    poses = arm.fk_batch(q)
    for i in range(len(q)):
        assert np.array_equal(poses[i], arm.fk(q[i]))
    p32 = arm.fk_batch(q.astype(np.float32))
    assert p32.dtype == np.float32 and np.array_equal(p32[7], arm.fk(q[7].astype(np.float32)))


def test_out_arrays_are_filled_and_returned(paper):
    poses, q = poses_of(paper, 500)
    ref = paper.ik_batch(poses, q)
    out = (np.full((500, 8, 6), np.nan), np.full((500, 8), 255, np.uint8))
    got = paper.ik_batch(poses, q, out=out, threads=2)
    assert got.joints is out[0] and got.status is out[1]
    assert np.array_equal(out[0], ref.joints) and np.array_equal(out[1], ref.status)
    nref = paper.nearest_batch(poses, q)
    nout = (np.empty((500, 6)), np.empty(500, np.uint8), np.empty(500, np.int8))
    ngot = paper.nearest_batch(poses, q, out=nout)
    assert all(a is b for a, b in zip(ngot, nout))
    assert all(np.array_equal(a, b) for a, b in zip(nout, nref))


def test_out_arrays_are_checked(paper):
    poses, _ = poses_of(paper, 10)
    status = np.empty((10, 8), np.uint8)
    cases = [
        ((np.empty((10, 8, 6), np.float32), status), r"^out\[0\] \(joints\): expected a numpy array of dtype float64, got float32"),
        ((np.empty((10, 8, 5)), status), r"^out\[0\] \(joints\): expected shape \(10, 8, 6\), got \(10, 8, 5\)"),
        ((np.empty((10, 8, 6)), np.empty((10, 8), np.int64)), r"^out\[1\] \(status\): expected a numpy array of dtype uint8"),
        ((np.empty((10, 8, 6), order="F"), status), r"^out\[0\] \(joints\): must be C-contiguous"),
        ((np.empty((10, 8, 6)),), r"^out: expected a tuple of 2 arrays"),
        ([np.empty((10, 8, 6)), status], r"^out: expected a tuple of 2 arrays"),
    ]
    for out, message in cases:
        with pytest.raises(ValueError, match=message):
            paper.ik_batch(poses, out=out)
    ro = np.empty((10, 8, 6))
    ro.flags.writeable = False
    with pytest.raises(ValueError, match=r"^out\[0\] \(joints\): is read-only"):
        paper.ik_batch(poses, out=(ro, status))
    with pytest.raises(ValueError, match=r"^out\[2\] \(index\): expected shape \(10,\)"):
        paper.nearest_batch(poses, np.zeros(6), out=(np.empty((10, 6)), np.empty(10, np.uint8), np.empty(9, np.int8)))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_every_batch_kernel_gives_the_same_bits(arm, dtype):
    """The solver's batch kernels (portable, avx2, avx512 where the CPU has them) against the
    single call, through the module's chunking (sizes around the 256-pose chunk and the lanes)."""
    paths = ik6r._ik6r._bench.batch_paths()
    assert "portable" in paths and ik6r._ik6r._bench.batch_path() in paths
    poses, q = poses_of(arm, 531, seed=13, dtype=dtype)
    j1, s1 = single(arm, poses, q)
    near = [arm.nearest(p, s) for p, s in zip(poses, q)]
    for path in paths:
        for n in (1, 7, 256, 257, 531):
            got = arm.ik_batch(poses[:n], q[:n], _path=path, threads=2)
            assert np.array_equal(got.joints, j1[:n]) and np.array_equal(got.status, s1[:n]), (path, n)
        nb = arm.nearest_batch(poses, q, _path=path)
        assert np.array_equal(nb.joints, np.stack([r.joints for r in near])), path
        assert np.array_equal(nb.index, [r.index for r in near]), path
    with pytest.raises(ValueError, match="^_path: expected automatic, portable, avx2 or avx512"):
        arm.ik_batch(poses, _path="sse")


def _child_batch(conn, threads):
    """In a forked child: the parent's pool threads are gone; a threaded batch still runs."""
    arm = ik6r.Arm.preset("paper")
    poses, q = poses_of(arm, 5000, seed=21)
    ref = arm.ik_batch(poses, q)
    got = arm.ik_batch(poses, q, threads=threads)
    conn.send(bool(np.array_equal(ref.joints, got.joints) and np.array_equal(ref.status, got.status)))


def test_threads_after_fork(paper):
    """multiprocessing's fork (the Linux default before 3.14) while another thread is inside a
    threaded batch, holding the pool's locks: the child forgets the parent's pools (their
    threads are not in it, their locks may stay held for ever) and starts its own."""
    import multiprocessing
    import threading
    import time

    poses, q = poses_of(paper, 5000)
    big = np.concatenate([poses] * 200)  # 1e6 poses: a few tenths of a second at least
    busy = threading.Thread(target=lambda: paper.ik_batch(big, threads=2))
    busy.start()
    time.sleep(0.05)  # inside the batch by now (if not, the test is merely weaker)
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe()
    p = ctx.Process(target=_child_batch, args=(child, 2))
    p.start()
    ok = parent.poll(120) and parent.recv()
    p.join(10)
    if p.is_alive():
        p.kill()
    busy.join()
    assert ok and p.exitcode == 0


def test_pool_is_reused_and_calls_take_turns(paper):
    """Many threaded calls (no thread started per call), from two Python threads at once."""
    import threading

    poses, q = poses_of(paper, 4096, seed=3)
    ref = paper.ik_batch(poses, q)
    bad = []

    def run():
        for _ in range(20):
            got = paper.ik_batch(poses, q, threads=2)
            if not np.array_equal(got.joints, ref.joints):
                bad.append(1)

    ts = [threading.Thread(target=run) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not bad


def test_other_byte_orders_and_read_only_inputs(paper):
    poses, q = poses_of(paper, 50)
    ref = paper.ik_batch(poses, q)
    swapped = paper.ik_batch(poses.astype(">f8"), q.astype(">f8"))
    assert swapped.joints.dtype == np.float64 and np.array_equal(swapped.joints, ref.joints)
    poses.flags.writeable = False
    q.flags.writeable = False
    assert np.array_equal(paper.ik_batch(poses, q).joints, ref.joints)
    assert np.array_equal(paper.ik(poses[0].astype(">f8")).joints, paper.ik(poses[0]).joints)
