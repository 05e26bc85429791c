#pragma once
// `ik6r reachability`: the arm's reachability map (ik6r/reachability.hpp) as a .npy of
// N x 5 float32 rows, one a voxel of the workspace box in C order (x slowest, z fastest):
//   x, y, z (m, the voxel's centre), fraction of the orientations with an exact solution within
//   the joint limits (0..1), the best manipulability |det J| there (0 where none).
#include <optional>
#include <string>

#include "ik6r/arm_description.hpp"
#include "result.hpp"

namespace ik6r::cli {

struct ReachabilityArgs {
  std::string output;
  double voxel = 0.05;
  int orientations = 200;
  unsigned threads = 0;
  bool check_limits = true;
};

// Returns the exit code, or the Failure of an output that cannot be written (exit code 1).
Result<int> runReachabilityWith(const ArmDescription& arm, const ReachabilityArgs& args);

}  // namespace ik6r::cli
