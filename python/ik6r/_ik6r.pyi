"""Typing stub of ik6r._ik6r, the compiled part of the ik6r package (python/src/module.cpp).

Units: metres and radians. Arrays are numpy arrays; wherever an array is taken, any array-like
works (lists, other dtypes: converted to float64). A float32 pose (or q) runs the solver in
float and returns float32; everything else runs in float64. Status codes are ik6r.Status
values, flag bits ik6r.Flag values.
"""
from __future__ import annotations

import os
from typing import Any, NamedTuple, Optional, Union

import numpy as np
import numpy.typing as npt

from . import Status

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[Union[np.float64, np.float32]]
Path = Union[str, "os.PathLike[str]"]

class IkBatch(NamedTuple):
    """arm.ik_batch's result."""

    joints: FloatArray
    """(N, 8, 6) joint values of each pose's 8 slots, rad, in the poses' dtype."""
    status: npt.NDArray[np.uint8]
    """(N, 8) Status code of each slot."""

class NearestBatch(NamedTuple):
    """arm.nearest_batch's result."""

    joints: FloatArray
    """(N, 6) the chosen solution of each pose, rad, in the poses' dtype."""
    status: npt.NDArray[np.uint8]
    """(N,) Status code of each chosen solution."""
    index: npt.NDArray[np.int8]  # type: ignore[assignment]  # the field, not tuple.index
    """(N,) its slot in arm.ik's order, -1 if none."""

class Solutions:
    """All 8 slots of one pose (arm.ik). Slot index = 4*shoulder + 2*elbow + wrist: shoulder 0
    front (towards the wrist point), 1 back; elbow 0 up, 1 down; wrist 0 no flip (phi5 >= 0),
    1 flip. Each property builds its array when read."""

    @property
    def joints(self) -> FloatArray:
        """(8, 6) joint values of each slot, rad (the pose's dtype)."""
    @property
    def status(self) -> npt.NDArray[np.uint8]:
        """(8,) Status code of each slot."""
    @property
    def flags(self) -> npt.NDArray[np.uint16]:
        """(8,) Flag bits of each slot."""
    @property
    def limit_mask(self) -> npt.NDArray[np.uint8]:
        """(8,) bit i set when joint i+1 is outside its limits."""
    @property
    def distance(self) -> FloatArray:
        """(8, 3) singularity distances: shoulder (m, wrist point to axis 1), elbow (m, from the
        stretched or folded bound, < 0 outside), wrist (|sin phi5|)."""
    @property
    def valid(self) -> npt.NDArray[np.bool_]:
        """(8,) True where the slot is exact and within the limits (Status.OK)."""
    @property
    def overall(self) -> Status:
        """ik6r.Status of the pose: OK if any slot is OK, else the best reason."""
    @property
    def workspace_margin(self) -> float:
        """m; < 0 outside the workspace."""
    @property
    def best(self) -> int:
        """The slot nearest the seed (least joint motion, paper eq. 49, in the solver's
        subgroup order: what arm.nearest returns), -1 if none."""
    @property
    def best_joints(self) -> Optional[FloatArray]:
        """(6,) joints of the best slot, rad; None if there is none."""
    def __len__(self) -> int: ...

class Nearest:
    """The solution with the least joint motion from the seed (arm.nearest)."""

    @property
    def joints(self) -> FloatArray:
        """(6,) joint values, rad (the pose's dtype)."""
    @property
    def status(self) -> Status:
        """ik6r.Status of the chosen solution: OK (exact, within the limits), JOINT_LIMIT
        (limits=True and no slot inside them), APPROXIMATE (outside the workspace)."""
    @property
    def index(self) -> int:
        """Its slot in arm.ik's order, -1 if none."""
    @property
    def flags(self) -> int:
        """ik6r.Flag bits."""
    @property
    def limit_mask(self) -> int:
        """Bit i set when joint i+1 is outside its limits."""
    @property
    def distance(self) -> FloatArray:
        """(3,) singularity distances: shoulder (m), elbow (m), wrist (|sin phi5|)."""

class Arm:
    """A 6R arm with a spherical wrist: kinematic model, joint limits, names. Immutable, safe to
    share between threads, picklable (Dask sends it to its workers)."""

    @staticmethod
    def preset(name: str) -> Arm:
        """A built-in arm: "paper", "kuka-kr6-r700" or "abb-irb2400". ValueError otherwise."""
    @staticmethod
    def from_file(path: Path) -> Arm:
        """An arm description file (JSON, the format of solver/arms/*.json). OSError when it
        cannot be read; ValueError naming the offending field when it is not a valid arm."""
    @staticmethod
    def presets() -> list[str]:
        """The names Arm.preset accepts."""
    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def joint_names(self) -> tuple[str, ...]: ...
    @property
    def lower(self) -> npt.NDArray[np.float64]:
        """(6,) lower joint limits, rad."""
    @property
    def upper(self) -> npt.NDArray[np.float64]:
        """(6,) upper joint limits, rad."""
    @property
    def continuous(self) -> tuple[bool, ...]:
        """Per joint: True when it turns without limits."""
    @property
    def max_velocity(self) -> npt.NDArray[np.float64]:
        """(6,) rad/s (the server's supervisor limits)."""
    @property
    def max_acceleration(self) -> npt.NDArray[np.float64]:
        """(6,) rad/s^2."""
    @property
    def geometry(self) -> dict[str, float]:
        """The paper's lengths d1, a1, a2, a3, d4, d6, m."""
    def to_json(self) -> str:
        """The description as an arm file."""
    def fk(self, q: ArrayLike) -> FloatArray:
        """Flange pose (4, 4) for joint values q (6,), rad. ValueError for a wrong shape or NaN."""
    def fk_batch(self, q: ArrayLike, *, threads: int = 1) -> FloatArray:
        """Flange poses (N, 4, 4) for joint rows q (N, 6), rad. Releases the GIL."""
    def ik(self, pose: ArrayLike, seed: Optional[ArrayLike] = None, limits: bool = True) -> Solutions:
        """All 8 solutions for a flange pose (4, 4) or (3, 4), m.

        seed (6,), rad, default zeros: the joint values the arm is at. It holds joint 1 at a
        shoulder singularity and joint 4 at a wrist singularity, picks the turn of continuous
        joints, and is what `best` is nearest to. limits=False: slots outside the joint limits
        count as OK. ValueError ("pose: ..." / "seed: ...") for a wrong shape, NaN or
        infinity, a (4, 4) whose last row is not [0, 0, 0, 1], or a rotation part that is not
        orthonormal and right-handed (tolerance 1e-6 in float64, 1e-3 in float32). Holds the
        GIL: a single call is shorter than releasing it would cost."""
    def nearest(self, pose: ArrayLike, seed: ArrayLike, limits: bool = True) -> Nearest:
        """The solution with the least joint motion from seed (6,), rad, computing only the
        branches the choice needs. Same errors as ik."""
    def ik_batch(
        self,
        poses: ArrayLike,
        seeds: Optional[ArrayLike] = None,
        *,
        limits: bool = True,
        threads: int = 1,
        out: Optional[tuple[FloatArray, npt.NDArray[np.uint8]]] = None,
    ) -> IkBatch:
        """All 8 slots of each pose of an (N, 4, 4) or (N, 3, 4) float64 or float32 array:
        IkBatch(joints (N, 8, 6), status (N, 8) uint8), bit for bit what ik gives pose by pose.

        Runs on the solver's batch kernel (the poses in the SIMD lanes). float64 or float32
        poses are read through their strides in any layout, never as a converted copy of the
        whole array (they reach the kernel in chunks of 256). seeds: None (zeros), (6,) for every pose, or (N, 6). threads:
        1 (default), n, or 0 for one per core, on the solver's thread pool (one per count,
        started on first use and kept). out=(joints, status): arrays to write into and
        return (C-contiguous, writeable, exactly the result's dtype and shape), e.g. reused
        chunk after chunk: fresh result arrays cost the kernel a first touch of every page. The
        GIL is released while it solves, so other Python threads run meanwhile. ValueError
        naming the first bad row ("poses[17]: ...", "seeds[3]: ...") after the batch ran."""
    def nearest_batch(
        self,
        poses: ArrayLike,
        seeds: ArrayLike,
        *,
        limits: bool = True,
        threads: int = 1,
        out: Optional[tuple[FloatArray, npt.NDArray[np.uint8], npt.NDArray[np.int8]]] = None,
    ) -> NearestBatch:
        """The nearest solution of each pose: NearestBatch(joints (N, 6), status (N,), index
        (N,)) for poses (N, 4, 4) or (N, 3, 4) and seeds (N, 6) or (6,); out=(joints, status,
        index). As ik_batch otherwise."""
    def __getstate__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: tuple[Any, ...]) -> None: ...

_status_names: list[str]
_flag_values: dict[str, int]

def _set_status_enum(cls: type) -> None: ...

class _bench:
    """The C++ path timed from Python, for bench/python (a submodule, typed here as a class)."""

    @staticmethod
    def time_cpp(
        arm: Arm,
        poses: ArrayLike,
        seeds: Optional[ArrayLike] = None,
        limits: bool = True,
        nearest: bool = False,
        batch: bool = False,
        repeat: int = 3,
    ) -> float:
        """ns per pose of a plain C++ loop over inverse() (or nearest()) on these poses, or with
        batch=True of one inverseBatch() (nearestBatch()) call, best of `repeat`."""
    @staticmethod
    def time_cpp_single(arm: Arm, pose: ArrayLike, limits: bool = True, calls: int = 100000) -> float:
        """ns per call of what arm.ik(pose) runs in C++ (inverse() and the best slot)."""
    @staticmethod
    def batch_path() -> str:
        """The instruction set the batch kernel runs on here: avx512, avx2 or portable."""
    @staticmethod
    def batch_paths() -> list[str]:
        """The batch kernels that can run here (the _path= of ik_batch and nearest_batch)."""
