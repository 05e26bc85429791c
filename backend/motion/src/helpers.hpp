#pragma once
// What the supervisor's files share (private to backend/motion/src).
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "ik6r/motion/supervisor.hpp"

namespace ik6r::server::motion_detail {

inline constexpr std::size_t kMaxPendingEvents = 64;

inline double maxAbsDiff(const Joints<double>& a, const Joints<double>& b) noexcept {
  double m = 0;
  for (std::size_t i = 0; i < 6; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

inline Joints<double> presentPositions(const motion::ArmState& s) noexcept {
  Joints<double> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = s.motor[i].position;
  return q;
}


}  // namespace ik6r::server::motion_detail
