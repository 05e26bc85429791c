"""The single calls: arms, forward kinematics, the 8 slots, nearest; round trips on every preset."""
from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest

import ik6r
from conftest import PRESETS, random_joints

ARMS_DIR = pathlib.Path(__file__).resolve().parents[2] / "solver" / "arms"


def test_presets_are_listed():
    assert ik6r.Arm.presets() == list(PRESETS)
    for name in PRESETS:
        arm = ik6r.Arm.preset(name)
        assert arm.name == name and repr(arm) == f"Arm('{name}')"
        assert len(arm.joint_names) == 6 and arm.lower.shape == (6,) and arm.upper.shape == (6,)
        assert set(arm.geometry) == {"d1", "a1", "a2", "a3", "d4", "d6"}


@pytest.mark.parametrize("name", PRESETS)
def test_from_file_matches_preset(name, tmp_path):
    """solver/arms/<preset>.json, and the preset written out with to_json, solve alike."""
    preset = ik6r.Arm.preset(name)
    from_file = ik6r.Arm.from_file(ARMS_DIR / f"{name}.json")
    (tmp_path / "arm.json").write_text(preset.to_json())
    written = ik6r.Arm.from_file(str(tmp_path / "arm.json"))
    q = random_joints(preset, 20)
    for other in (from_file, written):
        assert other.name == name
        np.testing.assert_allclose(other.lower, preset.lower, atol=1e-12)
        for row in q:
            np.testing.assert_allclose(other.fk(row), preset.fk(row), atol=1e-12)


def test_pickle_is_exact(arm):
    """Dask ships arms to its workers: the copy gives the same bits."""
    copy = pickle.loads(pickle.dumps(arm))
    assert copy.name == arm.name and copy.joint_names == arm.joint_names
    for row in random_joints(arm, 50):
        pose = arm.fk(row)
        assert np.array_equal(copy.fk(row), pose)
        assert np.array_equal(copy.ik(pose, row).joints, arm.ik(pose, row).joints)


def test_fk_shapes_and_dtypes(paper):
    q = [0.1, 1.2, 1.5, 0.0, 0.4, 0.0]
    pose = paper.fk(q)
    assert pose.shape == (4, 4) and pose.dtype == np.float64
    assert np.array_equal(pose[3], [0, 0, 0, 1])
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    pose32 = paper.fk(np.asarray(q, dtype=np.float32))
    assert pose32.dtype == np.float32
    np.testing.assert_allclose(pose32, pose, atol=1e-5)
    batch = paper.fk_batch(np.array([q, q]))
    assert batch.shape == (2, 4, 4) and np.array_equal(batch[1], pose)


def test_round_trip(arm):
    """fk then ik: some OK slot gives the joints back, and every OK slot reaches the pose."""
    for q in random_joints(arm, 300, seed=7):
        pose = arm.fk(q)
        sol = arm.ik(pose, seed=q)
        assert sol.joints.shape == (8, 6) and sol.status.shape == (8,)
        assert sol.overall == ik6r.Status.OK
        ok = np.flatnonzero(sol.status == ik6r.Status.OK)
        assert ok.size >= 1
        assert np.min(np.abs(sol.joints[ok] - q).max(axis=1)) < 1e-8
        for k in ok:
            np.testing.assert_allclose(arm.fk(sol.joints[k]), pose, atol=1e-9)
        assert sol.valid.tolist() == (sol.status == 0).tolist()
        # The seed is a solution: the best slot is the seed itself.
        assert sol.best in ok and np.abs(sol.best_joints - q).max() < 1e-8


def test_round_trip_float32(arm):
    for q in random_joints(arm, 100, seed=3).astype(np.float32):
        pose = arm.fk(q)
        sol = arm.ik(pose, seed=q)
        assert sol.joints.dtype == np.float32 and sol.distance.dtype == np.float32
        ok = np.flatnonzero(sol.status == ik6r.Status.OK)
        assert ok.size >= 1
        assert np.min(np.abs(sol.joints[ok] - q).max(axis=1)) < 2e-3


def test_three_by_four_and_lists(paper):
    q = [0.1, 1.2, 1.5, 0.3, 0.4, 0.5]
    pose = paper.fk(q)
    a = paper.ik(pose)
    for same in (pose[:3], pose.tolist(), np.asfortranarray(pose)):
        b = paper.ik(same)
        assert np.array_equal(a.joints, b.joints) and np.array_equal(a.status, b.status)


def test_slots_report_everything(paper):
    q = np.array([0.1, 1.2, 1.5, 0.3, 0.4, 0.5])
    sol = paper.ik(paper.fk(q), seed=q)
    assert sol.flags.shape == (8,) and sol.flags.dtype == np.uint16
    assert sol.limit_mask.shape == (8,) and sol.distance.shape == (8, 3)
    assert len(sol) == 8 and "ok" in repr(sol)
    assert sol.workspace_margin > 0
    # Without limits every slot of a reachable pose away from singularities is exact.
    free = paper.ik(paper.fk(q), seed=q, limits=False)
    assert (free.status == ik6r.Status.OK).all()
    assert ((sol.status == ik6r.Status.JOINT_LIMIT) == (sol.limit_mask != 0)).all()


def test_wrist_singularity_holds_joint4(paper):
    q = np.array([0.2, 1.0, 1.4, 0.0, 0.0, 0.3])
    seed = np.array([0.2, 1.0, 1.4, 0.7, 0.0, 0.3])
    sol = paper.ik(paper.fk(q), seed=seed)
    b = sol.best
    assert sol.flags[b] & ik6r.Flag.WRIST_SINGULAR
    assert sol.joints[b][3] == pytest.approx(0.7)
    np.testing.assert_allclose(paper.fk(sol.joints[b]), paper.fk(q), atol=1e-9)


def test_outside_workspace_is_approximate(paper):
    pose = np.eye(4)
    pose[:3, 3] = [3.0, 0.0, 0.5]
    sol = paper.ik(pose)
    assert sol.overall == ik6r.Status.APPROXIMATE and sol.workspace_margin < 0
    assert (sol.flags[sol.status == ik6r.Status.APPROXIMATE] & ik6r.Flag.APPROXIMATE).all()


def test_nearest_agrees_with_ik(arm):
    for q in random_joints(arm, 100, seed=11):
        seed = q + 0.05
        pose = arm.fk(q)
        n = arm.nearest(pose, seed)
        sol = arm.ik(pose, seed)
        assert n.index == sol.best
        assert np.array_equal(n.joints, sol.joints[sol.best])
        assert n.status == ik6r.Status.OK and isinstance(n.status, ik6r.Status)
        assert n.distance.shape == (3,) and "Nearest(" in repr(n)


def test_enums_match_the_library():
    assert [s.name.lower() for s in ik6r.Status] == ik6r._ik6r._status_names
    assert ik6r.Status.JOINT_LIMIT == 2 and ik6r.Flag.WRIST_SINGULAR == 32
    assert isinstance(ik6r.__version__, str) and ik6r.__version__.count(".") == 2
