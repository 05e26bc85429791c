"""Bad input raises ValueError naming the argument (and the row, in a batch)."""
from __future__ import annotations

import numpy as np
import pytest

import ik6r


@pytest.fixture
def pose(paper):
    return paper.fk([0.1, 1.2, 1.5, 0.3, 0.4, 0.5])


@pytest.mark.parametrize("shape", [(4,), (3, 3), (4, 3), (5, 4), (2, 4, 4)])
def test_pose_shape(paper, shape):
    with pytest.raises(ValueError, match=r"^pose: expected a \(4, 4\) or \(3, 4\) array, got shape"):
        paper.ik(np.zeros(shape))
    with pytest.raises(ValueError, match=r"^pose: "):
        paper.nearest(np.zeros(shape), np.zeros(6))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_pose_not_finite(paper, pose, bad):
    for idx in [(0, 0), (1, 3), (2, 2)]:
        p = pose.copy()
        p[idx] = bad
        with pytest.raises(ValueError, match="^pose: contains NaN or infinity"):
            paper.ik(p)
        with pytest.raises(ValueError, match="^pose: contains NaN or infinity"):
            paper.nearest(p, np.zeros(6))
        with pytest.raises(ValueError, match="^pose: contains NaN or infinity"):
            paper.ik(p.astype(np.float32))


def test_not_a_rotation(paper, pose):
    for R in (2 * np.eye(3), np.diag([1.0, 1.0, -1.0]), np.array([[1, 0.1, 0], [0, 1, 0], [0, 0, 1.0]])):
        p = pose.copy()
        p[:3, :3] = R
        with pytest.raises(ValueError, match=r"^pose: the rotation is not orthonormal and right-handed"):
            paper.ik(p)
    p = pose.copy()
    p[0, 1] += 1e-4  # over float64's 1e-6, under float32's 1e-3
    with pytest.raises(ValueError, match="^pose: the rotation"):
        paper.ik(p)
    paper.ik(p.astype(np.float32))


def test_last_row(paper, pose):
    p = pose.copy()
    p[3, 0] = 0.5
    with pytest.raises(ValueError, match=r"^pose: the last row of a 4x4 pose must be \[0, 0, 0, 1\]"):
        paper.ik(p)
    with pytest.raises(ValueError, match=r"^poses\[1\]: the last row"):
        paper.ik_batch(np.stack([pose, p]))


def test_far_position(paper, pose):
    p = pose.copy()
    p[0, 3] = 1e7
    with pytest.raises(ValueError, match="^pose: the position is more than 1e6 m"):
        paper.ik(p)


def test_not_numbers(paper):
    with pytest.raises(ValueError, match="^pose: expected an array of numbers, got str"):
        paper.ik("identity")
    with pytest.raises(ValueError, match="^poses: expected an array of numbers"):
        paper.ik_batch([["x"]])


def test_seed(paper, pose):
    with pytest.raises(ValueError, match=r"^seed: expected a \(6,\) array, got shape \(5,\)"):
        paper.ik(pose, seed=np.zeros(5))
    with pytest.raises(ValueError, match="^seed: contains NaN or infinity"):
        paper.ik(pose, seed=[0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="^seed: contains NaN"):
        paper.nearest(pose, [0, 0, 0, 0, 0, np.inf])
    with pytest.raises(ValueError, match="^q: contains NaN"):
        paper.fk([0, 0, 0, 0, 0, np.nan])
    with pytest.raises(ValueError, match=r"^q: expected a \(6,\) array"):
        paper.fk(np.zeros((2, 6)))


def test_batch_errors_name_the_row(paper, pose):
    poses = np.stack([pose] * 5)
    with pytest.raises(ValueError, match=r"^poses: expected an \(N, 4, 4\) or \(N, 3, 4\) array, got shape \(4, 4\)"):
        paper.ik_batch(pose)
    bad = poses.copy()
    bad[3, 0, 0] = np.nan
    bad[4, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"^poses\[3\]: contains NaN"):
        paper.ik_batch(bad)
    with pytest.raises(ValueError, match=r"^poses\[3\]: contains NaN"):
        paper.nearest_batch(bad, np.zeros(6), threads=2)
    bad = poses.copy()
    bad[2, :3, :3] *= 1.01
    with pytest.raises(ValueError, match=r"^poses\[2\]: the rotation"):
        paper.ik_batch(bad)
    seeds = np.zeros((5, 6))
    seeds[4, 1] = np.nan
    with pytest.raises(ValueError, match=r"^seeds\[4\]: contains NaN"):
        paper.ik_batch(poses, seeds)
    with pytest.raises(ValueError, match=r"^seeds: contains NaN"):
        paper.nearest_batch(poses, seeds[4])
    with pytest.raises(ValueError, match=r"^seeds: expected a \(5, 6\) or \(6,\) array, got shape \(4, 6\)"):
        paper.ik_batch(poses, np.zeros((4, 6)))
    with pytest.raises(ValueError, match=r"^seeds: required"):
        paper.nearest_batch(poses, None)
    with pytest.raises(ValueError, match=r"^threads: must be >= 0"):
        paper.ik_batch(poses, threads=-1)
    with pytest.raises(ValueError, match=r"^q\[1\]: contains NaN"):
        paper.fk_batch(np.array([[0.0] * 6, [np.nan] * 6]))


def test_arms(tmp_path):
    with pytest.raises(ValueError, match="^name: unknown arm preset 'ur5'"):
        ik6r.Arm.preset("ur5")
    with pytest.raises(FileNotFoundError):
        ik6r.Arm.from_file(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"geometry": {"d1": "x"}}')
    with pytest.raises(ValueError, match=r"bad\.json: geometry\.d1"):
        ik6r.Arm.from_file(tmp_path / "bad.json")
