"""Shared fixtures of the ik6r Python tests. ctest runs them with Debian's python3 and
PYTHONPATH set to the build's python/ folder (tests/python/CMakeLists.txt)."""
from __future__ import annotations

import numpy as np
import pytest

import ik6r

PRESETS = ("paper", "kuka-kr6-r700", "abb-irb2400")


def random_joints(arm: ik6r.Arm, n: int, seed: int = 1, margin: float = 0.05) -> np.ndarray:
    """n joint rows inside the limits (a continuous joint: within one turn), kept `margin` rad
    off each limit."""
    rng = np.random.default_rng(seed)
    lo = np.where(arm.continuous, -np.pi, arm.lower) + margin
    hi = np.where(arm.continuous, np.pi, arm.upper) - margin
    return rng.uniform(lo, hi, size=(n, 6))


@pytest.fixture(params=PRESETS)
def arm(request) -> ik6r.Arm:
    return ik6r.Arm.preset(request.param)


@pytest.fixture
def paper() -> ik6r.Arm:
    return ik6r.Arm.preset("paper")
