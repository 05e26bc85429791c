#!/usr/bin/env python3
"""A reachability map of an arm, saved as a PNG: for each point of a grid in the arm's x-z
plane (y = 0, through the base axis), the fraction of a fixed set of tool orientations that
have an exact solution within the joint limits. All grid points times all orientations are
solved in one batch call on every core (arm.ik_batch(..., threads=0)).

    examples/python/reachability_plot.py [--arm paper] [--step 0.025] [--orientations 100]
                                         [--output reachability.png]

The orientations are uniform over SO(3) (unit quaternions from a seeded normal distribution),
the same for every grid point.
"""
from __future__ import annotations

import argparse
import sys
import time

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ik6r  # noqa: E402


def uniform_rotations(n: int, seed: int = 0) -> np.ndarray:
    """n rotation matrices (n, 3, 3) uniform over SO(3)."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    x, y, z, w = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arm", default="paper", help="a preset name or an arm file")
    ap.add_argument("--step", type=float, default=0.025, help="grid spacing, m")
    ap.add_argument("--orientations", type=int, default=100)
    ap.add_argument("--output", default="reachability.png")
    args = ap.parse_args()

    arm = ik6r.Arm.preset(args.arm) if args.arm in ik6r.Arm.presets() else ik6r.Arm.from_file(args.arm)
    g = arm.geometry
    reach = g["a1"] + g["a2"] + np.hypot(g["a3"], g["d4"]) + g["d6"] + 0.05
    xs = np.arange(-reach, reach + 1e-9, args.step)
    zs = np.arange(g["d1"] - reach, g["d1"] + reach + 1e-9, args.step)
    X, Z = np.meshgrid(xs, zs)  # (nz, nx)
    R = uniform_rotations(args.orientations)

    # Every grid point with every orientation: (points * orientations, 3, 4), float64.
    points = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], axis=1)
    poses = np.empty((points.shape[0], len(R), 3, 4))
    poses[:, :, :, :3] = R[None]
    poses[:, :, :, 3] = points[:, None, :]
    poses = poses.reshape(-1, 3, 4)
    t0 = time.perf_counter()
    _, status = arm.ik_batch(poses, threads=0)
    seconds = time.perf_counter() - t0
    reachable = (status == ik6r.Status.OK).any(axis=1).reshape(X.size, len(R))
    fraction = reachable.mean(axis=1).reshape(X.shape)
    print(f"{arm.title}: {len(poses):,} poses ({X.size:,} points x {len(R)} orientations) "
          f"in {seconds:.2f} s, {len(poses) / seconds / 1e6:.2f} M poses/s")
    print(f"points reachable in some orientation: {(fraction > 0).mean():.1%}, "
          f"in every one of them: {(fraction == 1).sum()} points")

    fig, ax = plt.subplots(figsize=(6.4, 6.0), dpi=100)
    extent = (xs[0] - args.step / 2, xs[-1] + args.step / 2, zs[0] - args.step / 2, zs[-1] + args.step / 2)
    im = ax.imshow(np.ma.masked_equal(fraction, 0.0), origin="lower", extent=extent, cmap="viridis",
                   vmin=0.0, vmax=1.0, interpolation="nearest")
    ax.plot([0, 0], [-0.15, 0], color="0.4", lw=6, solid_capstyle="butt")  # a pedestal under the base
    ax.plot([0], [0], "o", color="tab:red", label="base frame origin")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{arm.name}: reachable orientations, y = 0 plane\n"
                 f"{len(R)} orientations, {args.step * 100:g} cm grid, joint limits on", fontsize=10)
    ax.set_aspect("equal")
    ax.legend(loc="lower right", fontsize=8)
    fig.colorbar(im, ax=ax, label="fraction of orientations with an exact solution", shrink=0.85)
    fig.tight_layout()
    fig.savefig(args.output)
    with open(args.output, "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            print(f"reachability_plot: {args.output} is not a PNG", file=sys.stderr)
            return 1
    print(f"wrote {args.output}")
    return 0 if (fraction > 0).any() else 1


if __name__ == "__main__":
    sys.exit(main())
