#pragma once
// Pieces of the inverse kinematics that both of its paths use: the portable subgroup-by-subgroup
// solver (inverse.cpp) and the host's 4-lane one (inverse_lanes.cpp). One definition each, so
// the two paths agree to the last bit wherever both apply.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>

#include "ik6r/inverse.hpp"

// A microcontroller build (IK6R_SOLVER_COMPACT, firmware/target/CMakeLists.txt) spends a few
// instructions for code size where the default variant (explicit-2) does not go: the implicit
// variants' matrix products out of line and compiled for size, short loops of calls kept as
// loops. Elsewhere these are ordinary functions and loops. The bits are the same either way.
#ifdef IK6R_SOLVER_COMPACT
#define IK6R_COMPACT_FN __attribute__((noinline, cold))
#define IK6R_COMPACT_LOOP _Pragma("GCC unroll 1")
#define IK6R_COMPACT_CALL __attribute__((noinline))
#else
#define IK6R_COMPACT_CALL
#define IK6R_COMPACT_FN __attribute__((noinline))
#define IK6R_COMPACT_LOOP
#endif

namespace ik6r::detail {

// The pose and limit checks' tolerances are ik6r/tolerance.hpp's.
template <class S>
using Tolerances = Tolerance<S>;

// The goal after the tool is removed: columns m, n, o of 0R6 (eq. 9) and the wrist point (eq. 13).
template <class S>
struct Goal {
  Vec3<S> m, n, o, p05;
  S shoulder_distance;
  Mat3<S> R() const noexcept { return Mat3<S>{{{m.x, n.x, o.x}, {m.y, n.y, o.y}, {m.z, n.z, o.z}}}; }  // 0R6
};

// The bits of a float or a double, as an unsigned integer of its size.
template <class S>
auto bitsOf(S v) noexcept {
  std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t> b;
  static_assert(sizeof b == sizeof v);
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// |v| <= limit (limit positive and finite), false for NaN: compared on the bits without the
// sign for float and double, where a NaN or an infinity is above every finite magnitude.
template <class S>
bool magnitudeAtMost(S v, S limit) noexcept {
  if constexpr (sizeof(S) == 4 || sizeof(S) == 8)
    return (bitsOf(v) << 1) <= (bitsOf(limit) << 1);
  else
    return std::fabs(v) <= limit;
}

// The pose's refusals: a position beyond 1e6 m (beyond it the squares of eq. 22 overflow; no
// arm of this class is a kilometre long), NaN or infinity, a matrix that is no rotation.
template <class S>
bool goalAccepted(const Pose<S>& pose) noexcept {
  // NaN and infinity fail too; isRotation rejects them in the matrix.
  const S far = S(1e6);
  if (!(magnitudeAtMost(pose.p.x, far) && magnitudeAtMost(pose.p.y, far) && magnitudeAtMost(pose.p.z, far))) return false;
  return isRotation(pose.R, Tolerances<S>::rotation);
}

// a * b out of line (forward.cpp): forward() multiplies with them too, so that a
// microcontroller holds one copy of each product.
template <class S>
Mat3<S> mulMat3(const Mat3<S>& a, const Mat3<S>& b) noexcept;
template <class S>
Pose<S> composePoses(const Pose<S>& a, const Pose<S>& b) noexcept;
// a * b, out of line on a microcontroller.
template <class S>
Mat3<S> product(const Mat3<S>& a, const Mat3<S>& b) noexcept {
#ifdef IK6R_SOLVER_COMPACT
  return mulMat3(a, b);
#else
  return a * b;
#endif
}

// The flange pose with the tool removed: out of line, as most arms have no tool.
template <class S>
__attribute__((noinline, cold)) Pose<S> withoutTool(const Pose<S>& pose, const Pose<S>& tool) noexcept {
#ifdef IK6R_SOLVER_COMPACT
  return composePoses(pose, inverse(tool));
#else
  return pose * inverse(tool);
#endif
}

// Every joint finite: x - x is 0 for a finite x and NaN for an infinity or a NaN, so one
// comparison tests the sum (which no finite input can overflow).
template <class S>
bool finiteJoints(const Joints<S>& q) noexcept {
  S sum = S(0);
  for (S v : q) sum += v - v;
  return sum == S(0);
}

// tool.p == 0 and the diagonal of tool.R == 1 (an identity tool, as the arms have by default),
// compared on the bits: x == 0 where the bits without the sign are 0, x == 1 where they are 1's.
template <class S>
bool plainTool(const Pose<S>& tool) noexcept {
  if constexpr (sizeof(S) == 4 || sizeof(S) == 8) {
    const auto one = bitsOf(S(1));
    return ((bitsOf(tool.p.x) | bitsOf(tool.p.y) | bitsOf(tool.p.z)) << 1) == 0 &&
           ((bitsOf(tool.R.m[0][0]) ^ one) | (bitsOf(tool.R.m[1][1]) ^ one) | (bitsOf(tool.R.m[2][2]) ^ one)) == 0;
  } else {
    return tool.p.x == S(0) && tool.p.y == S(0) && tool.p.z == S(0) && tool.R.m[0][0] == S(1) && tool.R.m[1][1] == S(1) &&
           tool.R.m[2][2] == S(1);
  }
}

// The seed's and the pose's refusals (why: invalid_seed, invalid_pose) and otherwise (why: ok)
// the goal; a refused pose's goal is whatever its numbers give, and no caller reads it. Returned
// as a whole, so that it is built in the caller's storage without the zeroing a
// default-constructed Goal would get first.
template <class S>
__attribute__((noinline)) Goal<S> goalFor(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                                          Status& why) noexcept {
  why = !finiteJoints(current) ? Status::invalid_seed : !goalAccepted(pose) ? Status::invalid_pose : Status::ok;
  // The flange pose itself unless there is a tool (the tooled pose is written only then).
  alignas(Pose<S>) unsigned char tooled[sizeof(Pose<S>)];
  const Pose<S>& t06 = plainTool(arm.tool) ? pose : *new (tooled) Pose<S>(withoutTool(pose, arm.tool));
  const Vec3<S> m = t06.R.col(0);
  const Vec3<S> p05 = t06.p - arm.d6 * m;
  return Goal<S>{m, t06.R.col(1), t06.R.col(2), p05, std::sqrt(p05.x * p05.x + p05.y * p05.y)};
}

// goalFor without a seed, for the tests and benches: false where the pose is refused.
template <class S>
bool prepareGoal(const BasicArm<S>& arm, const Pose<S>& pose, Goal<S>& g) noexcept {
  Status why;
  g = goalFor(arm, pose, Joints<S>{}, why);
  return why == Status::ok;
}

// wrapToPi, out of line: wrapFast's rare case.
template <class S>
__attribute__((noinline, cold)) S wrapFar(S a) noexcept {
  return wrapToPi(a);
}

// (-pi, pi] like wrapToPi, without a division for the usual case of at most a turn or two.
template <class S>
S wrapFast(S a) noexcept {
  const S two_pi = S(2) * kPi<S>;
  if (std::fabs(a) > S(3) * kPi<S>) return wrapFar(a);  // a > 3 pi or a < -3 pi (NaN: neither)
  // Selects, not branches: random angles make these tests unpredictable. x86 compiles them to
  // a blend, the Cortex-M7 to an IT block.
  a = a > kPi<S> ? a - two_pi : a;
  a = a <= -kPi<S> ? a + two_pi : a;
  return a;
}

// pickJoint past a limit, or in a range of a turn or more: of q, q - 2 pi and q + 2 pi the one
// within [lo, hi] nearest to `current` into q_out (which holds q), false if none is.
template <class S>
__attribute__((noinline)) bool pickTurn(S q, S current, S lo, S hi, S& q_out) noexcept {
  const S two_pi = S(2) * kPi<S>;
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

// Model angle -> robot joint value in the turn that suits `current` and the limits.
template <class S>
__attribute__((always_inline)) inline bool jointValue(const BasicArm<S>& arm, int i, S phi, S current, const Options<S>& opt,
                                                      S& q_out) noexcept {
  const std::size_t k = static_cast<std::size_t>(i);
#ifdef IK6R_SOLVER_COMPACT
  // One copy of the wrap for both kinds of joint: raw - 0 is raw, bit for bit.
  const bool continuous = arm.continuous[k];
  const S q = wrapFast(arm.toJoint(i, phi) - (continuous ? current : S(0)));
  if (continuous) {
    q_out = current + q;  // eq. 51 with the current angle as reference
    return true;
  }
#else
  const S raw = arm.toJoint(i, phi);
  if (arm.continuous[k]) {
    q_out = current + wrapFast(raw - current);  // eq. 51 with the current angle as reference
    return true;
  }
  const S q = wrapFast(raw);
#endif
  q_out = q;
  if (!opt.check_limits) return true;
  const S lo = arm.lower[k] - Tolerances<S>::limit;
  const S hi = arm.upper[k] + Tolerances<S>::limit;
  // A range shorter than a turn holds at most one turn of the angle: nothing to choose.
  if (q >= lo && q <= hi && hi - lo < S(2) * kPi<S>) return true;
  S chosen = q;
  const bool in = pickTurn(q, current, lo, hi, chosen);
  q_out = chosen;
  return in;
}
template <class S>
bool pickJoint(const BasicArm<S>& arm, int i, S phi, S current, const Options<S>& opt, S& q_out) noexcept {
  return jointValue(arm, i, phi, current, opt, q_out);
}
// pickJoint for two model angles of the same joint (two branches of a subgroup, or a wrist
// and its flip): bit 0 set where a is outside the limits, bit 1 where b is. One call, and the
// joint's constants loaded once, where a microcontroller would pay for two.
template <class S>
__attribute__((noinline)) unsigned pickJointPair(const BasicArm<S>& arm, int i, S phi_a, S phi_b, S current, const Options<S>& opt,
                                                 S& q_a, S& q_b) noexcept {
  S a, b;  // written out last, so that the second conversion need not reload the arm
  const bool in_a = jointValue(arm, i, phi_a, current, opt, a);
  const bool in_b = jointValue(arm, i, phi_b, current, opt, b);
  q_a = a;
  q_b = b;
  return (in_a ? 0u : 1u) | (in_b ? 0u : 2u);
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
