#pragma once
// The reachability map of an arm: for each voxel of its workspace box, the fraction of a fixed
// set of orientations with an exact IK solution within the joint limits (Status::ok), and the
// best manipulability |det J| among those solutions. Computed with the batch API on a pool
// (ik6r/batch_pool.hpp); host only (library ik6r::solver_threads).
//
// The orientations: the first n points of a super-Fibonacci spiral on the unit quaternions
// (M. Alexa, "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", CVPR 2022):
// sample i = (r sin a, r cos a, R sin b, R cos b) with s = i + 1/2, r = sqrt(s / n),
// R = sqrt(1 - s / n), a = 2 pi s / sqrt(2), b = 2 pi s / psi, psi^4 = psi + 4 (1.5337...):
// near-uniform in SO(3) for any n, the same on every machine.
//
// The box: centred on axis 1, half-width a1 + a2 + l35 + d6 + |tool| in x and y, and
// d1 -+ (a2 + l35 + d6 + |tool|) in z; voxel centres from the box's corner in steps of `voxel`.
// A voxel's pose is its centre as the flange (tool) point with each orientation.
#include <cstddef>
#include <functional>
#include <vector>

#include "ik6r/arm.hpp"

namespace ik6r {

class BatchPool;

struct ReachabilityOptions {
  double voxel = 0.05;       // m, edge of a voxel
  int orientations = 200;    // the super-Fibonacci set's size
  bool check_limits = true;  // exact and within the limits (false: exact)
};

struct ReachabilityMap {
  double voxel = 0;
  int orientations = 0;
  int nx = 0, ny = 0, nz = 0;
  Vec3<double> origin;               // centre of voxel (0, 0, 0)
  std::vector<float> fraction;       // [(ix * ny + iy) * nz + iz], 0..1
  std::vector<float> manipulability; // the best |det J| there, 0 where none
  std::size_t solved = 0;            // poses that went to the solver (the rest were out of reach)

  std::size_t size() const noexcept { return fraction.size(); }
  Vec3<double> centre(std::size_t index) const noexcept;
};

// The orientation set above, as rotation matrices.
std::vector<Mat3<double>> uniformOrientations(int n);

// |det J| of the geometric Jacobian (what sqrt(det(J J^T)) is for a 6 x 6 J; it does not depend
// on the point or frame J is taken in) for this arm class at joints q: with the wrist point's
// distance rho from axis 1, the elbow triangle's area A (sides a2, l35 and |p25|) and phi5,
// |det J| = rho * 2 A * |sin phi5| (the shoulder block's determinant times the wrist's).
double manipulability(const Arm& arm, const Joints<double>& q) noexcept;

// `progress` (may be empty) is called with the voxels done so far, from the calling thread.
ReachabilityMap reachabilityMap(const Arm& arm, const ReachabilityOptions& options, BatchPool& pool,
                                const std::function<void(std::size_t done, std::size_t total)>& progress = {});

}  // namespace ik6r
