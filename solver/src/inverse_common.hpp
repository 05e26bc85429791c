#pragma once
// Pieces of the inverse kinematics that both of its paths use: the portable subgroup-by-subgroup
// solver (inverse.cpp) and the host's 4-lane one (inverse_lanes.cpp). One definition each, so
// the two paths agree to the last bit wherever both apply.
#include <algorithm>
#include <limits>

#include "ik6r/inverse.hpp"

namespace ik6r::detail {

// The pose and limit checks' tolerances are ik6r/tolerance.hpp's.
template <class S>
using Tolerances = Tolerance<S>;

// The goal after the tool is removed: columns m, n, o of 0R6 (eq. 9) and the wrist point (eq. 13).
template <class S>
struct Goal {
  Vec3<S> m, n, o, p05;
  Mat3<S> R;
  S shoulder_distance;
};

template <class S>
bool prepareGoal(const BasicArm<S>& arm, const Pose<S>& pose, Goal<S>& g) noexcept {
  // Beyond this the squares of eq. 22 overflow; no arm of this class is a kilometre long.
  // Written so that NaN and infinity fail too; isRotation rejects them in the matrix.
  const S far = S(1e6);
  if (!(std::fabs(pose.p.x) <= far && std::fabs(pose.p.y) <= far && std::fabs(pose.p.z) <= far)) return false;
  if (!isRotation(pose.R, Tolerances<S>::rotation)) return false;
  const bool plain_tool = arm.tool.p.x == S(0) && arm.tool.p.y == S(0) && arm.tool.p.z == S(0) &&
                          arm.tool.R.m[0][0] == S(1) && arm.tool.R.m[1][1] == S(1) && arm.tool.R.m[2][2] == S(1);
  const Pose<S> t06 = plain_tool ? pose : pose * inverse(arm.tool);
  g.R = t06.R;
  g.m = t06.R.col(0);
  g.n = t06.R.col(1);
  g.o = t06.R.col(2);
  g.p05 = t06.p - arm.d6 * g.m;
  g.shoulder_distance = std::sqrt(g.p05.x * g.p05.x + g.p05.y * g.p05.y);
  return true;
}

// (-pi, pi] like wrapToPi, without a division for the usual case of at most a turn or two.
template <class S>
S wrapFast(S a) noexcept {
  const S two_pi = S(2) * kPi<S>;
  if (a > S(3) * kPi<S> || a < S(-3) * kPi<S>) return wrapToPi(a);
  // Selects, not branches: random angles make these tests unpredictable. x86 compiles them to
  // a blend, the Cortex-M7 to an IT block.
  a = a > kPi<S> ? a - two_pi : a;
  a = a <= -kPi<S> ? a + two_pi : a;
  return a;
}

// Model angle -> robot joint value in the turn that suits `current` and the limits.
template <class S>
bool pickJoint(const BasicArm<S>& arm, int i, S phi, S current, const Options<S>& opt, S& q_out) noexcept {
  const std::size_t k = static_cast<std::size_t>(i);
  const S raw = arm.toJoint(i, phi);
  if (arm.continuous[k]) {
    q_out = current + wrapFast(raw - current);  // eq. 51 with the current angle as reference
    return true;
  }
  const S q = wrapFast(raw);
  q_out = q;
  if (!opt.check_limits) return true;
  const S lo = arm.lower[k] - Tolerances<S>::limit;
  const S hi = arm.upper[k] + Tolerances<S>::limit;
  const S two_pi = S(2) * kPi<S>;
  // A range shorter than a turn holds at most one turn of the angle: nothing to choose.
  if (q >= lo && q <= hi && hi - lo < two_pi) return true;
  const S candidates[3] = {q, q - two_pi, q + two_pi};
  S best_d = std::numeric_limits<S>::infinity();
  for (S c : candidates) {
    if (c < lo || c > hi) continue;
    const S d = std::fabs(c - current);
    if (d < best_d) {
      best_d = d;
      q_out = c;
    }
  }
  return best_d != std::numeric_limits<S>::infinity();
}

// Flags shared by the two wrist slots of a shoulder/elbow pair.
template <class S>
std::uint16_t pairFlags(const Options<S>& opt, S shoulder_distance, S elbow_distance, S sin5, bool shoulder_singular,
                        bool elbow_singular, bool wrist_singular, bool reachable, bool past_fold) noexcept {
  std::uint16_t f = 0;
  if (shoulder_distance < opt.near_shoulder) f |= kNearShoulderSingularity;
  if (elbow_distance < opt.near_elbow) f |= kNearElbowSingularity;
  if (sin5 < opt.near_wrist) f |= kNearWristSingularity;
  if (shoulder_singular) f |= kShoulderSingular;
  if (elbow_singular) f |= kElbowSingular;
  if (wrist_singular) f |= kWristSingular;
  if (!reachable) f |= kApproximate;
  if (past_fold) f |= kOutsideFoldLimit;
  return f;
}

template <class S>
Status slotStatus(const Options<S>& opt, bool reachable, unsigned limit_mask) noexcept {
  if (!reachable) return opt.approximate ? Status::approximate : Status::unreachable;
  return limit_mask != 0 ? Status::joint_limit : Status::ok;
}

// Ranking of outcomes when no exact solution exists.
inline int rank(Status s) noexcept {
  switch (s) {
    case Status::ok: return 0;
    case Status::approximate: return 1;
    case Status::joint_limit: return 2;
    default: return 3;
  }
}

}  // namespace ik6r::detail
