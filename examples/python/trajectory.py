#!/usr/bin/env python3
"""Solve a Cartesian trajectory with ik6r: a straight-line move of the tool between two poses
while it turns (position interpolated linearly, orientation along the shortest rotation),
sampled at 250 Hz, solved step by step with arm.nearest seeded by the previous step, as a
controller does every cycle. Then the same poses in one batch call, to see which of the 8
branches stay available along the whole path.

    examples/python/trajectory.py [--arm paper] [--seconds 4] [--rate 250] [--csv out.csv]

Prints the path's worst pose error, its largest joint step, the peak joint velocities against
the arm's limits; exits 1 if a step has no exact solution within the joint limits, the path
jumps (a joint step over 0.05 rad) or leaves its branch.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

import ik6r


def axis_angle(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a rotation matrix away from angle pi."""
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / (2 * np.sin(angle)) * angle


def rotation(v: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation by |v| rad about v."""
    angle = np.linalg.norm(v)
    if angle < 1e-15:
        return np.eye(3)
    k = v / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def straight_line(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """n poses (n, 4, 4) from a to b with a smooth (cosine) time profile: at rest at both ends."""
    s = (1 - np.cos(np.linspace(0.0, np.pi, n))) / 2
    turn = axis_angle(a[:3, :3].T @ b[:3, :3])
    poses = np.tile(np.eye(4), (n, 1, 1))
    for i, si in enumerate(s):
        poses[i, :3, :3] = a[:3, :3] @ rotation(si * turn)
        poses[i, :3, 3] = (1 - si) * a[:3, 3] + si * b[:3, 3]
    return poses


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arm", default="paper", help="a preset name or an arm file")
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--rate", type=float, default=250.0, help="samples per second (Hz)")
    ap.add_argument("--csv", help="write t, q1..q6 to this file")
    args = ap.parse_args()

    arm = ik6r.Arm.preset(args.arm) if args.arm in ik6r.Arm.presets() else ik6r.Arm.from_file(args.arm)
    # Start and goal from two joint configurations well inside the limits, joint 5 on the same
    # side of 0 (a path through phi5 = 0 is the wrist singularity, where joint 4 spins).
    mid = np.where(arm.continuous, 0.0, (arm.lower + arm.upper) / 2)
    span = np.where(arm.continuous, 1.0, arm.upper - arm.lower)
    q_start = mid + np.array([-0.1, -0.05, 0.05, 0.05, 0.15, 0.0]) * span
    q_goal = mid + np.array([0.1, 0.03, -0.03, -0.05, 0.25, 0.5]) * span
    n = int(round(args.seconds * args.rate)) + 1
    poses = straight_line(arm.fk(q_start), arm.fk(q_goal), n)

    # Step by step: each step's seed is the previous step's solution.
    q = np.empty((n, 6))
    seed = q_start
    slots = set()
    for i, pose in enumerate(poses):
        step = arm.nearest(pose, seed)
        if step.status != ik6r.Status.OK:
            print(f"trajectory: step {i} (t = {i / args.rate:.3f} s): {step.status.name}", file=sys.stderr)
            return 1
        q[i] = seed = step.joints
        slots.add(step.index)

    error = max(np.abs(arm.fk_batch(q) - poses).max(axis=(1, 2)))
    dq = np.diff(q, axis=0)
    velocity = np.abs(dq).max(axis=0) * args.rate
    print(f"{arm.title}: {n} poses over {args.seconds:g} s at {args.rate:g} Hz, branch (slot) {sorted(slots)}")
    print(f"worst pose error {error:.2e} (m and rotation-matrix entries), largest joint step {np.abs(dq).max():.4f} rad")
    print("joint   peak rad/s   limit rad/s")
    for j in range(6):
        mark = "  over: slow the move down" if velocity[j] > arm.max_velocity[j] else ""
        print(f"  {j + 1}      {velocity[j]:8.3f}     {arm.max_velocity[j]:8.3f}{mark}")

    # The same poses in one call: all 8 branches of every step (the GIL is released meanwhile),
    # each seeded as its step was, so the step-by-step path is one branch of it to the bit.
    joints, status = arm.ik_batch(poses, np.vstack([q_start, q[:-1]]))
    whole_path = [k for k in range(8) if (status[:, k] == ik6r.Status.OK).all()]
    print(f"branches exact and within the limits along the whole path: {whole_path}")
    branch = min(slots)
    same = len(slots) == 1 and np.array_equal(joints[:, branch], q)
    print(f"the step-by-step path is branch {branch} of the batch, bit for bit: {same}")

    if args.csv:
        t = np.arange(n) / args.rate
        np.savetxt(args.csv, np.column_stack([t, q]), delimiter=",", header="t,q1,q2,q3,q4,q5,q6", comments="")
        print(f"wrote {args.csv}")
    ok = error < 1e-9 and np.abs(dq).max() < 0.05 and bool(whole_path) and same
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
