#pragma once
// The bench's one data set: the paper's joint distribution, fixed seed, FK poses; shared by
// every row of bench_solver, whichever file registers it.
#include <cstddef>
#include <vector>

#include "ik6r/forward.hpp"
#include "ik6r/paper/protocol.hpp"

namespace ik6r::bench {

constexpr std::size_t kPoses = 4096;

template <class S>
struct DataSet {
  BasicArm<S> arm;
  std::vector<Joints<S>> joints;
  std::vector<Pose<S>> poses;
};

// within_limits = false: the paper's joints, uniform in [-pi, pi]; true: uniform within the
// arm's limits, as the server sees them (the seed is the pose's own joints either way).
template <class S, bool within_limits = false>
inline const DataSet<S>& dataSet() {
  static const DataSet<S> d = [] {
    DataSet<S> s;
    s.arm = paperArm<double>().cast<S>();
    const Arm arm = paperArm<double>();
    paper::Rng rng(2024);
    for (std::size_t i = 0; i < kPoses; ++i) {
      Joints<double> q = paper::randomJoints(rng);
      if (within_limits)
        for (std::size_t k = 0; k < 6; ++k)
          if (!arm.continuous[k]) q[k] = arm.lower[k] + (q[k] + kPi<double>) / (2 * kPi<double>) * (arm.upper[k] - arm.lower[k]);
      Joints<S> qs{};
      for (std::size_t k = 0; k < 6; ++k) qs[k] = static_cast<S>(q[k]);
      s.joints.push_back(qs);
      s.poses.push_back(forward(s.arm, qs));
    }
    return s;
  }();
  return d;
}

}  // namespace ik6r::bench
