"""ik6r: geometric inverse kinematics for 6R arms with a spherical wrist.

numpy in and out, SI units (metres, radians). A float32 input runs the solver in float and
gives float32 output; anything else runs in float64.

    import numpy as np, ik6r
    arm = ik6r.Arm.preset("paper")
    pose = arm.fk([0.1, 1.2, 1.5, 0.0, 0.4, 0.0])   # (4, 4) flange pose
    sol = arm.ik(pose)                               # all 8 slots
    q = sol.joints[sol.best]                         # the one nearest the seed (zeros)
    joints, status = arm.ik_batch(poses, threads=0)  # (N, 8, 6), (N, 8); GIL released

Bad input (a wrong shape, NaN, a matrix that is not a rotation) raises ValueError naming the
argument (``pose``, ``seed``, ``poses[17]``, ...).
"""
from __future__ import annotations

import enum as _enum

from . import _ik6r
from ._ik6r import Arm, IkBatch, Nearest, NearestBatch, Solutions

__all__ = ["Arm", "Flag", "IkBatch", "Nearest", "NearestBatch", "Solutions", "Status", "__version__"]
__version__: str = _ik6r.__version__


class Status(_enum.IntEnum):
    """Outcome of one slot or one pose (the codes in every status array; ``name.lower()`` is the
    string the C++ library and the REST API use)."""

    OK = 0            #: exact solution within the joint limits
    APPROXIMATE = 1   #: outside the workspace: the joints that come nearest (paper eq. 63-64)
    JOINT_LIMIT = 2   #: exact, but a joint is outside its limits (see limit_mask)
    UNREACHABLE = 3   #: no solution in this slot
    SINGULAR = 4      #: the slot degenerates and duplicates another one
    INVALID_POSE = 5  #: never returned: a bad pose raises ValueError
    INVALID_SEED = 6  #: never returned: a bad seed raises ValueError


class Flag(_enum.IntFlag):
    """Bits of Solutions.flags and Nearest.flags."""

    NEAR_SHOULDER_SINGULARITY = 1 << 0  #: wrist point within 0.05 m of axis 1
    NEAR_ELBOW_SINGULARITY = 1 << 1     #: within 0.02 m of stretched or folded
    NEAR_WRIST_SINGULARITY = 1 << 2     #: |sin phi5| < 0.1
    SHOULDER_SINGULAR = 1 << 3          #: wrist point on axis 1: joint 1 held at the seed
    ELBOW_SINGULAR = 1 << 4             #: stretched or folded
    WRIST_SINGULAR = 1 << 5             #: phi5 = 0: joint 4 held at the seed, joint 6 takes the sum
    APPROXIMATE = 1 << 6                #: outside the workspace
    OUTSIDE_FOLD_LIMIT = 1 << 7         #: past the fold limit (paper eq. 62)


# The enums restate the C++ ones; the compiled module lists those, so a drift fails at import.
if [s.name.lower() for s in Status] != list(_ik6r._status_names):
    raise ImportError(f"ik6r: Status is out of date with the compiled module ({_ik6r._status_names})")
if {(f.name or "").lower(): int(f) for f in Flag} != dict(_ik6r._flag_values):
    raise ImportError(f"ik6r: Flag is out of date with the compiled module ({_ik6r._flag_values})")
_ik6r._set_status_enum(Status)
