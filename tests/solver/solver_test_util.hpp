#pragma once
// Helpers shared by the solver tests: seeded random joints and poses, residuals, and the
// sample count (IK6R_ROUNDTRIP_SAMPLES, default 100000: ten times the paper's 10^4).
#include <cstdlib>
#include <string>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/paper/protocol.hpp"

namespace ik6r::test {

inline std::size_t sampleCount(std::size_t fallback = 100000) {
  if (const char* v = std::getenv("IK6R_ROUNDTRIP_SAMPLES")) {
    const long n = std::strtol(v, nullptr, 10);
    if (n > 0) return static_cast<std::size_t>(n);
  }
  return fallback;
}

// Joint vector uniform inside the arm's limits (continuous joints over one turn).
template <class S>
Joints<S> randomWithinLimits(const BasicArm<S>& arm, paper::Rng& rng) {
  Joints<S> q{};
  for (std::size_t i = 0; i < 6; ++i) {
    const double lo = arm.continuous[i] ? -kPi<double> : static_cast<double>(arm.lower[i]);
    const double hi = arm.continuous[i] ? kPi<double> : static_cast<double>(arm.upper[i]);
    q[i] = static_cast<S>(rng.uniform(lo, hi));
  }
  return q;
}

template <class S>
PoseError<S> residual(const BasicArm<S>& arm, const Joints<S>& q, const Pose<S>& pose) {
  return poseError(forward(arm, q), pose);
}

inline const char* presetLabel(int i) {
  static const char* names[] = {"paper", "kuka-kr6-r700", "abb-irb2400"};
  return names[i];
}
// The preset's label as a test name (gtest allows no '-').
inline std::string presetTestName(int i) {
  std::string s = presetLabel(i);
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}
inline Arm preset(int i) {
  switch (i) {
    case 1: return kukaKr6R700<double>();
    case 2: return abbIrb2400<double>();
    default: return paperArm<double>();
  }
}

}  // namespace ik6r::test
