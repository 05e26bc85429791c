// Inverse kinematics of the paper (sections 5 and 6), split into the three subgroups of
// section 5.1 so that inverse() can run all of them and nearest() only what its choice needs.
#include "ik6r/inverse.hpp"

#include <algorithm>
#include <limits>

namespace ik6r {
namespace {

template <class S>
struct Tolerances;
template <>
struct Tolerances<double> {
  static constexpr double rotation = 1e-6;  // the boundary (server) checks 1e-9; this only rejects garbage
  static constexpr double limit = 1e-9;     // a joint this far past a limit still counts as inside
};
template <>
struct Tolerances<float> {
  static constexpr float rotation = 1e-3f;
  static constexpr float limit = 1e-5f;
};

// The goal after the tool is removed: columns m, n, o of 0R6 (eq. 9) and the wrist point (eq. 13).
template <class S>
struct Goal {
  Vec3<S> m, n, o, p05;
  Mat3<S> R;
  S shoulder_distance;
};

template <class S>
bool finite(S v) noexcept {
  return std::isfinite(v);
}

template <class S>
bool prepareGoal(const BasicArm<S>& arm, const Pose<S>& pose, Goal<S>& g) noexcept {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!finite(pose.R.m[i][j])) return false;
  if (!finite(pose.p.x) || !finite(pose.p.y) || !finite(pose.p.z)) return false;
  // Beyond this the squares of eq. 22 overflow; no arm of this class is a kilometre long.
  const S far = S(1e6);
  if (std::fabs(pose.p.x) > far || std::fabs(pose.p.y) > far || std::fabs(pose.p.z) > far) return false;
  if (!isRotation(pose.R, Tolerances<S>::rotation)) return false;
  const Pose<S> t06 = pose * inverse(arm.tool);
  g.R = t06.R;
  g.m = t06.R.col(0);
  g.n = t06.R.col(1);
  g.o = t06.R.col(2);
  g.p05 = t06.p - arm.d6 * g.m;
  g.shoulder_distance = std::sqrt(g.p05.x * g.p05.x + g.p05.y * g.p05.y);
  return true;
}

// Subgroup 1 (eq. 14). The back branch is the front one turned by pi.
template <class S>
struct ShoulderSolution {
  S phi1[2];
  S c1[2], s1[2];
  bool singular;
};

template <class S>
ShoulderSolution<S> solveShoulder(const BasicArm<S>& arm, const Goal<S>& g, const Joints<S>& current,
                                  const Options<S>& opt) noexcept {
  ShoulderSolution<S> r{};
  S phi, c, s;
  if (g.shoulder_distance <= opt.shoulder_threshold) {
    // Section 6.4.1: phi1 is undefined on axis 1; keep the current one.
    phi = arm.toModel(0, current[0]);
    c = std::cos(phi);
    s = std::sin(phi);
    r.singular = true;
  } else {
    phi = std::atan2(g.p05.y, g.p05.x);
    c = g.p05.x / g.shoulder_distance;
    s = g.p05.y / g.shoulder_distance;
    r.singular = false;
  }
  r.phi1[0] = phi;
  r.c1[0] = c;
  r.s1[0] = s;
  r.phi1[1] = phi + kPi<S>;
  r.c1[1] = -c;
  r.s1[1] = -s;
  return r;
}

// Subgroup 2 (eq. 19-33) for one shoulder branch; outside the workspace eq. 63-64.
template <class S>
struct ElbowSolution {
  S phi2[2], phi3[2];  // [up, down]
  S c23[2], s23[2];    // cos, sin of phi2 - phi3
  S distance;          // to the nearer reach bound, < 0 outside
  bool reachable;      // an exact solution exists (within reach_tolerance)
  bool singular;       // at a bound: up == down
  bool past_fold;      // between the triangle bound and the fold limit of eq. 62
};

template <class S>
ElbowSolution<S> solveElbow(const BasicArm<S>& arm, const Goal<S>& g, S c1, S s1, const Options<S>& opt) noexcept {
  ElbowSolution<S> e{};
  const S x1 = g.p05.x * c1 + g.p05.y * s1 - arm.a1;  // eq. 26
  const S y1 = g.p05.y * c1 - g.p05.x * s1;           // 0 unless phi1 was held
  const S z1 = g.p05.z - arm.d1;                      // eq. 27
  const S l25sq = x1 * x1 + y1 * y1 + z1 * z1;        // eq. 22
  const S l25 = std::sqrt(l25sq);
  const S l35sq = arm.d4 * arm.d4 + arm.a3 * arm.a3;  // eq. 24
  const S l35 = std::sqrt(l35sq);
  const S beta2 = std::atan2(z1, x1);                 // eq. 28
  const S beta3 = std::atan2(arm.a3, arm.d4);         // eq. 31
  const S l_max = arm.a2 + l35;                                                       // eq. 60
  const S l_tri = std::fabs(arm.a2 - l35);                                            // eq. 61
  const S l_fold = std::sqrt((arm.a2 - arm.d4) * (arm.a2 - arm.d4) + arm.a3 * arm.a3);  // eq. 62
  const S l_min = opt.fold_limit ? std::max(l_tri, l_fold) : l_tri;
  e.distance = std::min(l_max - l25, l25 - l_min);
  e.past_fold = opt.fold_limit && l25 < l_fold && l25 >= l_tri - opt.reach_tolerance;
  const bool outside = l25 > l_max + opt.reach_tolerance || l25 < l_tri - opt.reach_tolerance;
  if (outside) {
    e.reachable = false;
    if (l25 > l_max) {  // eq. 63: stretched towards the wrist point
      e.phi2[0] = e.phi2[1] = kPi<S> - beta2;
      e.phi3[0] = e.phi3[1] = kPi<S> - beta3;
    } else if (opt.fold_limit) {  // eq. 64, written with atan2 so it also holds for d4 > a2
      e.phi2[0] = e.phi2[1] = std::atan2(arm.a3, arm.d4 - arm.a2) - beta2;
      e.phi3[0] = e.phi3[1] = S(0);
    } else {  // folded onto the triangle's lower bound
      const S a2_side = arm.a2 >= l35 ? S(0) : kPi<S>;
      e.phi2[0] = e.phi2[1] = kPi<S> - a2_side - beta2;
      e.phi3[0] = e.phi3[1] = -beta3;
    }
    for (int k = 0; k < 2; ++k) {
      e.c23[k] = std::cos(e.phi2[k] - e.phi3[k]);
      e.s23[k] = std::sin(e.phi2[k] - e.phi3[k]);
    }
    return e;
  }
  e.reachable = true;
  e.singular = e.distance <= opt.reach_tolerance && (l25 >= l_max - opt.reach_tolerance || l25 <= l_tri + opt.reach_tolerance);
  // eq. 29 and 32 in half-angle form (tan(a/2) from the triangle's side differences): the
  // same angles, but the small difference near a stretched or folded arm is formed once,
  // exactly, instead of inside an arccos argument.
  const S a2 = arm.a2;
  const S k2n = std::max(S(0), (l35 - a2 + l25) * (l35 + a2 - l25));
  const S k2d = std::max(S(0), (a2 + l25 - l35) * (a2 + l25 + l35));
  const S alpha2 = S(2) * std::atan2(std::sqrt(k2n), std::sqrt(k2d));
  e.phi2[0] = kPi<S> - alpha2 - beta2;  // eq. 30
  e.phi2[1] = kPi<S> + alpha2 - beta2;
  // Joint 3 from the forearm that joint 2 actually leaves, p35 = p25 - p23 (frame 1), rather
  // than from an independent alpha3 (eq. 32-33, same angle in exact arithmetic): near a
  // stretched or folded arm alpha2 and alpha3 are both ill-conditioned, and computing them
  // apart would let the elbow miss the wrist point. cos/sin of phi2 - phi3 fall out for eq. 36.
  const S sum2 = k2d + k2n;
  const S ca2 = sum2 > S(0) ? (k2d - k2n) / sum2 : S(1);
  const S sa2 = sum2 > S(0) ? S(2) * std::sqrt(k2n * k2d) / sum2 : S(0);
  const S l13 = std::sqrt(x1 * x1 + z1 * z1);
  const S cb2 = l13 > S(0) ? x1 / l13 : S(1);
  const S sb2 = l13 > S(0) ? z1 / l13 : S(0);
  for (int k = 0; k < 2; ++k) {
    const S sa = k == 0 ? sa2 : -sa2;      // elbow down mirrors alpha2
    const S c2 = -(ca2 * cb2 - sa * sb2);  // cos(pi -+ alpha2 - beta2)
    const S s2 = sa * cb2 + ca2 * sb2;     // sin(pi -+ alpha2 - beta2)
    const S fx = x1 + a2 * c2, fz = z1 - a2 * s2;
    const S c = arm.d4 * fx + arm.a3 * fz, s = arm.a3 * fx - arm.d4 * fz;
    const S n = std::sqrt(c * c + s * s);
    e.c23[k] = n > S(0) ? c / n : S(1);
    e.s23[k] = n > S(0) ? s / n : S(0);
    e.phi3[k] = e.phi2[k] - std::atan2(e.s23[k], e.c23[k]);
  }
  return e;
}

// Subgroup 3 (eq. 34-48, 57-59) for one shoulder/elbow pair; the flipped wrist follows from
// Rot(x,phi4+pi) Rot(y,phi5) Rot(x,phi6+pi) = Rot(x,phi4) Rot(y,-phi5) Rot(x,phi6).
template <class S>
struct WristSolution {
  S phi4, phi5, phi6;  // noflip
  S sin5;              // |sin phi5|
  bool singular;
};

template <class S>
WristSolution<S> solveWrist(const Goal<S>& g, S phi1, S c1, S s1, S phi2, S phi3, S c23, S s23, S phi4_current,
                            const Options<S>& opt) noexcept {
  S m6x, m6y, m6z, n6x, n6y, n6z, o6x;
  const bool implicit = opt.variant == Variant::implicit_1 || opt.variant == Variant::implicit_2 ||
                        opt.variant == Variant::implicit_3;
  if (implicit) {
    // eq. 34-35 as matrix products.
    const Mat3<S> r03 = rotZ(phi1) * rotY(phi2) * rotY(-phi3);
    const Mat3<S> r36 = transpose(r03) * g.R;
    m6x = r36.m[0][0]; m6y = r36.m[1][0]; m6z = r36.m[2][0];
    n6x = r36.m[0][1]; n6y = r36.m[1][1]; n6z = r36.m[2][1];
    o6x = r36.m[0][2];
  } else {
    // eq. 36 (+ eq. 57 and the matching z entry of the n column).
    const S um = g.m.x * c1 + g.m.y * s1;
    const S un = g.n.x * c1 + g.n.y * s1;
    const S uo = g.o.x * c1 + g.o.y * s1;
    m6x = um * c23 - g.m.z * s23;
    m6y = g.m.y * c1 - g.m.x * s1;
    m6z = um * s23 + g.m.z * c23;
    n6x = un * c23 - g.n.z * s23;
    n6y = g.n.y * c1 - g.n.x * s1;
    n6z = un * s23 + g.n.z * c23;
    o6x = uo * c23 - g.o.z * s23;
  }
  WristSolution<S> w{};
  const S s5 = std::sqrt(m6y * m6y + m6z * m6z);  // eq. 39
  w.sin5 = s5;
  // phi6 that completes a given phi4, phi5 exactly: Rot(x,phi6) = Rot(y,phi5) Rot(x,-phi4) 3R6.
  auto phi6For = [&](S c4, S s4, S c5, S sn5) {
    return std::atan2(-sn5 * n6x + c5 * (c4 * n6z - s4 * n6y), c4 * n6y + s4 * n6z);
  };
  if (s5 <= opt.wrist_threshold) {
    // Section 6.4.3: axes 4 and 6 coincide; hold phi4, phi6 takes the rest (eq. 59).
    w.singular = true;
    w.phi4 = phi4_current;
    w.phi5 = m6x >= S(0) ? S(0) : kPi<S>;
    w.phi6 = phi6For(std::cos(w.phi4), std::sin(w.phi4), m6x >= S(0) ? S(1) : S(-1), S(0));
    return w;
  }
  w.singular = false;
  switch (opt.variant) {
    case Variant::implicit_1:
    case Variant::explicit_1: {  // eq. 42-44
      w.phi5 = std::atan2(s5, m6x);
      const S sn5 = std::sin(w.phi5);
      w.phi4 = std::atan2(-m6y / sn5, m6z / sn5);
      w.phi6 = std::atan2(-n6x / sn5, -o6x / sn5);
      break;
    }
    case Variant::implicit_2:
    case Variant::explicit_2:  // eq. 45-47
      w.phi4 = std::atan2(-m6y, m6z);
      w.phi5 = std::atan2(s5, m6x);
      w.phi6 = std::atan2(-n6x, -o6x);
      break;
    case Variant::implicit_3:
    case Variant::explicit_3:  // eq. 45, 47, 48
      w.phi4 = std::atan2(-m6y, m6z);
      w.phi5 = std::acos(std::clamp(m6x, S(-1), S(1)));
      w.phi6 = std::atan2(-n6x, -o6x);
      break;
  }
  if (opt.robust_wrist && s5 < S(1e-3)) {
    // Near the singularity phi4 and phi6 are each ill-conditioned but their sum is not:
    // take phi6 from phi4 so the pair reproduces the orientation to rounding.
    w.phi6 = phi6For(m6z / s5, -m6y / s5, m6x, s5);
  }
  return w;
}

// Model angle -> robot joint value in the turn that suits `current` and the limits.
template <class S>
struct JointPick {
  S q;
  bool in_limits;
};

template <class S>
JointPick<S> pickJoint(const BasicArm<S>& arm, int i, S phi, S current, const Options<S>& opt) noexcept {
  const S raw = arm.toJoint(i, phi);
  if (arm.continuous[i]) return {unwrapNear(raw, current), true};
  const S q = wrapToPi(raw);
  if (!opt.check_limits) return {q, true};
  const S lo = arm.lower[i] - Tolerances<S>::limit, hi = arm.upper[i] + Tolerances<S>::limit;
  const S two_pi = S(2) * kPi<S>;
  const S candidates[3] = {q, q - two_pi, q + two_pi};
  S best = q;
  S best_d = std::numeric_limits<S>::infinity();
  for (S c : candidates) {
    if (c < lo || c > hi) continue;
    const S d = std::fabs(c - current);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return {best, best_d != std::numeric_limits<S>::infinity()};
}

template <class S>
std::uint16_t nearFlags(S shoulder, S elbow, S wrist, const Options<S>& opt) noexcept {
  std::uint16_t f = 0;
  if (shoulder < opt.near_shoulder) f |= kNearShoulderSingularity;
  if (elbow < opt.near_elbow) f |= kNearElbowSingularity;
  if (wrist < opt.near_wrist) f |= kNearWristSingularity;
  return f;
}

// Fills one slot from its six model angles and what the stages found.
template <class S>
void fillSlot(const BasicArm<S>& arm, const Joints<S>& phi, const Joints<S>& current, const Options<S>& opt,
              const Goal<S>& g, const ShoulderSolution<S>& sh, const ElbowSolution<S>& el, const WristSolution<S>& wr,
              Slot<S>& slot) noexcept {
  slot.limit_mask = 0;
  for (int i = 0; i < 6; ++i) {
    const JointPick<S> p = pickJoint(arm, i, phi[i], current[i], opt);
    slot.q[i] = p.q;
    if (!p.in_limits) slot.limit_mask = static_cast<std::uint8_t>(slot.limit_mask | (1u << i));
  }
  slot.distance = {g.shoulder_distance, el.distance, wr.sin5};
  std::uint16_t f = nearFlags(g.shoulder_distance, el.distance, wr.sin5, opt);
  if (sh.singular) f |= kShoulderSingular;
  if (el.singular) f |= kElbowSingular;
  if (wr.singular) f |= kWristSingular;
  if (!el.reachable) f |= kApproximate;
  if (el.past_fold) f |= kOutsideFoldLimit;
  slot.flags = f;
  if (!el.reachable)
    slot.status = opt.approximate ? Status::approximate : Status::unreachable;
  else if (slot.limit_mask != 0)
    slot.status = Status::joint_limit;
  else
    slot.status = Status::ok;
}

template <class S>
bool finiteJoints(const Joints<S>& q) noexcept {
  for (S v : q)
    if (!finite(v)) return false;
  return true;
}

// Ranking of outcomes when no exact solution exists.
int rank(Status s) noexcept {
  switch (s) {
    case Status::ok: return 0;
    case Status::approximate: return 1;
    case Status::joint_limit: return 2;
    default: return 3;
  }
}

template <class S>
S subgroupDistance(const Joints<S>& q, const Joints<S>& current, int first, int last) noexcept {
  S d = S(0);
  for (int i = first; i <= last; ++i) d += std::fabs(q[i] - current[i]);  // eq. 49
  return d;
}

}  // namespace

template <class S>
Solutions<S> inverse(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                     const Options<S>& opt) noexcept {
  Solutions<S> out{};
  if (!finiteJoints(current)) {
    out.status = Status::invalid_seed;
    for (auto& s : out.slot) s.status = Status::invalid_seed;
    return out;
  }
  Goal<S> g;
  if (!prepareGoal(arm, pose, g)) {
    out.status = Status::invalid_pose;
    for (auto& s : out.slot) s.status = Status::invalid_pose;
    return out;
  }
  const ShoulderSolution<S> sh = solveShoulder(arm, g, current, opt);
  const S phi4_current = arm.toModel(3, current[3]);
  out.workspace_margin = -std::numeric_limits<S>::infinity();
  for (int s = 0; s < 2; ++s) {
    const ElbowSolution<S> el = solveElbow(arm, g, sh.c1[s], sh.s1[s], opt);
    out.workspace_margin = std::max(out.workspace_margin, el.distance);
    for (int e = 0; e < 2; ++e) {
      const WristSolution<S> wr = solveWrist(g, sh.phi1[s], sh.c1[s], sh.s1[s], el.phi2[e], el.phi3[e], el.c23[e], el.s23[e], phi4_current, opt);
      Joints<S> phi{sh.phi1[s], el.phi2[e], el.phi3[e], wr.phi4, wr.phi5, wr.phi6};
      fillSlot(arm, phi, current, opt, g, sh, el, wr, out.slot[static_cast<std::size_t>(slotIndex(s, e, 0))]);
      phi[3] += kPi<S>;
      phi[4] = -phi[4];
      phi[5] += kPi<S>;
      fillSlot(arm, phi, current, opt, g, sh, el, wr, out.slot[static_cast<std::size_t>(slotIndex(s, e, 1))]);
    }
  }
  out.status = Status::unreachable;
  for (const auto& s : out.slot)
    if (rank(s.status) < rank(out.status)) out.status = s.status;
  return out;
}

template <class S>
Nearest<S> nearestOf(const Solutions<S>& solutions, const Joints<S>& current) noexcept {
  Nearest<S> best{};
  best.status = solutions.status;
  S best_d = std::numeric_limits<S>::infinity();
  int best_rank = 4;
  for (int i = 0; i < 8; ++i) {
    const Slot<S>& s = solutions.slot[static_cast<std::size_t>(i)];
    const int r = rank(s.status);
    if (r >= 3) continue;
    const S d = jointDistance(s.q, current);
    if (r < best_rank || (r == best_rank && d < best_d)) {
      best_rank = r;
      best_d = d;
      best.index = i;
      best.solution = s;
      best.status = s.status;
    }
  }
  return best;
}

template <class S>
Nearest<S> nearest(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                   const Options<S>& opt) noexcept {
  Nearest<S> out{};
  if (!finiteJoints(current)) {
    out.status = out.solution.status = Status::invalid_seed;
    return out;
  }
  Goal<S> g;
  if (!prepareGoal(arm, pose, g)) {
    out.status = out.solution.status = Status::invalid_pose;
    return out;
  }
  const ShoulderSolution<S> sh = solveShoulder(arm, g, current, opt);
  const S phi4_current = arm.toModel(3, current[3]);

  // Section 6.2: decide subgroup by subgroup, nearer candidate first; a later subgroup that
  // has no valid continuation sends the search back to the next candidate.
  int shoulder_order[2] = {0, 1};
  {
    const JointPick<S> f = pickJoint(arm, 0, sh.phi1[0], current[0], opt);
    const JointPick<S> b = pickJoint(arm, 0, sh.phi1[1], current[0], opt);
    const bool back_first = (b.in_limits && !f.in_limits) ||
                            (b.in_limits == f.in_limits && std::fabs(b.q - current[0]) < std::fabs(f.q - current[0]));
    if (back_first) {
      shoulder_order[0] = 1;
      shoulder_order[1] = 0;
    }
  }
  int best_rank = 4;
  S best_d = std::numeric_limits<S>::infinity();
  auto consider = [&](const Slot<S>& slot, int index) {
    const int r = rank(slot.status);
    if (r >= 3) return false;
    const S d = jointDistance(slot.q, current);
    if (r < best_rank || (r == best_rank && d < best_d)) {
      best_rank = r;
      best_d = d;
      out.solution = slot;
      out.index = index;
      out.status = slot.status;
    }
    return r == 0;
  };

  for (int s : shoulder_order) {
    const ElbowSolution<S> el = solveElbow(arm, g, sh.c1[s], sh.s1[s], opt);
    // Elbow order by eq. 49 over joints 2-3 (limits first); an unreachable shoulder offers
    // only its approximation.
    int elbow_order[2] = {0, 1};
    const int elbow_count = el.reachable ? 2 : 1;
    if (el.reachable) {
      S d[2];
      bool in[2];
      for (int e = 0; e < 2; ++e) {
        const JointPick<S> p2 = pickJoint(arm, 1, el.phi2[e], current[1], opt);
        const JointPick<S> p3 = pickJoint(arm, 2, el.phi3[e], current[2], opt);
        d[e] = std::fabs(p2.q - current[1]) + std::fabs(p3.q - current[2]);
        in[e] = p2.in_limits && p3.in_limits;
      }
      if ((in[1] && !in[0]) || (in[1] == in[0] && d[1] < d[0])) {
        elbow_order[0] = 1;
        elbow_order[1] = 0;
      }
    }
    for (int k = 0; k < elbow_count; ++k) {
      const int e = elbow_order[k];
      const WristSolution<S> wr = solveWrist(g, sh.phi1[s], sh.c1[s], sh.s1[s], el.phi2[e], el.phi3[e], el.c23[e], el.s23[e], phi4_current, opt);
      Slot<S> slot[2];
      Joints<S> phi{sh.phi1[s], el.phi2[e], el.phi3[e], wr.phi4, wr.phi5, wr.phi6};
      fillSlot(arm, phi, current, opt, g, sh, el, wr, slot[0]);
      phi[3] += kPi<S>;
      phi[4] = -phi[4];
      phi[5] += kPi<S>;
      fillSlot(arm, phi, current, opt, g, sh, el, wr, slot[1]);
      const bool flip_first = rank(slot[1].status) < rank(slot[0].status) ||
                              (rank(slot[1].status) == rank(slot[0].status) &&
                               subgroupDistance(slot[1].q, current, 3, 5) < subgroupDistance(slot[0].q, current, 3, 5));
      const int w0 = flip_first ? 1 : 0;
      if (consider(slot[w0], slotIndex(s, e, w0))) return out;
      if (consider(slot[1 - w0], slotIndex(s, e, 1 - w0))) return out;
    }
  }
  if (out.index < 0) out.status = opt.approximate ? Status::approximate : Status::unreachable;
  return out;
}

template Solutions<float> inverse(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
template Solutions<double> inverse(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
template Nearest<float> nearest(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
template Nearest<double> nearest(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
template Nearest<float> nearestOf(const Solutions<float>&, const Joints<float>&) noexcept;
template Nearest<double> nearestOf(const Solutions<double>&, const Joints<double>&) noexcept;

}  // namespace ik6r
