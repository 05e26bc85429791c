// Inverse kinematics of the paper (sections 5 and 6), split into the three subgroups of
// section 5.1. Each subgroup first does its algebra, collecting the arguments of every atan2
// it needs; the atan2s then run as one batch (SIMD on the host, a loop on a microcontroller).
// inverse() evaluates all subgroups; nearest() only the branches its choice needs (6.2).
// On a host with AVX2, explicit-2 goes to the 4-lane path of inverse_lanes.cpp instead, which
// gives the same bits.
#include "ik6r/inverse.hpp"

#include <algorithm>
#include <limits>
#include <type_traits>

#include "atan2_batch.hpp"
#include "ik6r/sp_fpu.hpp"
#include "inverse_common.hpp"
#include "inverse_lanes.hpp"
#include "sp_fpu_internal.hpp"

namespace ik6r {
namespace {

using namespace detail;

// Arguments of the atan2s of one stage, evaluated together. 12 lanes hold the largest stage
// (the 4 wrists' phi4, phi5, phi6); one batch is reused stage after stage to keep the stack
// small on a microcontroller.
template <class S>
struct Atan2Batch {
  static constexpr int kCapacity = 12;
  S y[kCapacity], x[kCapacity];  // after run(), y holds the angles
  int n = 0;
  std::int8_t push(S yy, S xx) noexcept {
    y[n] = yy;
    x[n] = xx;
    return static_cast<std::int8_t>(n++);
  }
  void run() noexcept { detail::atan2Batch(y, x, y, n); }
  S operator[](int i) const noexcept { return y[i]; }
  void clear() noexcept { n = 0; }
};

// ---- subgroup 1 (eq. 14): phi1 towards the wrist point; the back branch is turned by pi ----

template <class S>
struct Shoulder {
  S c1[2], s1[2];
  S phi1[2];
  bool singular;
};

// Section 6.4.1: phi1 is undefined on axis 1; keep the current one (rare: out of line, and on
// a microcontroller compiled for size, as are the other singular branches below).
template <class S>
__attribute__((noinline, cold)) void holdShoulder(const BasicArm<S>& arm, S current1, Shoulder<S>& sh, S& c, S& s) noexcept {
  sh.singular = true;
  sh.phi1[0] = arm.toModel(0, current1);
  c = std::cos(sh.phi1[0]);
  s = std::sin(sh.phi1[0]);
}

// Algebra only; phi1 itself comes from the batch (index returned), or is held. Out of line:
// inverse() and nearest() share one copy.
template <class S>
__attribute__((noinline)) int shoulderAlgebra(const BasicArm<S>& arm, const Goal<S>& g, const Joints<S>& current,
                                              const Options<S>& opt, Shoulder<S>& sh, Atan2Batch<S>& batch) noexcept {
  S c, s;
  int index = -1;
  if (g.shoulder_distance <= opt.shoulder_threshold) {
    holdShoulder(arm, current[0], sh, c, s);
  } else {
    sh.singular = false;
    c = g.p05.x / g.shoulder_distance;
    s = g.p05.y / g.shoulder_distance;
    index = batch.push(g.p05.y, g.p05.x);
  }
  sh.c1[0] = c;
  sh.s1[0] = s;
  sh.c1[1] = -c;
  sh.s1[1] = -s;
  return index;
}

template <class S>
void shoulderAngles(Shoulder<S>& sh, int index, const Atan2Batch<S>& batch) noexcept {
  if (index >= 0) sh.phi1[0] = batch[index];
  sh.phi1[1] = sh.phi1[0] + kPi<S>;
}

// ---- subgroup 2 (eq. 19-33) for one shoulder branch; outside the workspace eq. 63-64 ----

enum class Reach : std::uint8_t { exact, stretched, folded_eq64, folded_triangle };

template <class S>
struct Elbow {
  Reach reach;
  bool singular;   // at a bound: up == down
  bool past_fold;  // between the triangle bound and the fold limit of eq. 62
  S distance;      // to the nearer reach bound, < 0 outside
  // Lanes of the atan2 batch (at most 12): bytes, to keep the stack small on a microcontroller.
  std::int8_t i_beta2 = -1, i_alpha2 = -1, i_beta3 = -1, i_phi23[2] = {-1, -1};
  S phi2[2], phi3[2];  // [up, down]
  S c23[2], s23[2];    // cos, sin of phi2 - phi3
  bool reachable() const noexcept { return reach == Reach::exact; }
};

// Outside the workspace, eq. 63-64: phi2 - phi3 is beta3 - beta2 (stretched; folded by eq. 64
// with its own beta3) or pi - beta2 + beta3 (folded onto the triangle), so its cos and sin
// follow from those of beta2 and beta3 without waiting for any atan2.
template <class S>
__attribute__((noinline, cold)) void approximateElbow(const BasicArm<S>& arm, S x1, S z1, S l13, S l35, S l_fold, Elbow<S>& e,
                                                      Atan2Batch<S>& batch) noexcept {
  const S a2 = arm.a2;
  const S inv13 = l13 > S(0) ? S(1) / l13 : S(0);
  const S cb2 = l13 > S(0) ? x1 * inv13 : S(1);  // cos, sin of beta2
  const S sb2 = z1 * inv13;
  const bool eq64 = e.reach == Reach::folded_eq64;
  const S l3 = eq64 ? l_fold : l35;
  const S cb3 = l3 > S(0) ? (eq64 ? arm.d4 - a2 : arm.d4) / l3 : S(1), sb3 = l3 > S(0) ? arm.a3 / l3 : S(0);
  const S sign = e.reach == Reach::folded_triangle ? S(-1) : S(1);
  e.c23[0] = e.c23[1] = sign * (cb3 * cb2 + sb3 * sb2);
  e.s23[0] = e.s23[1] = sign * (sb3 * cb2 - cb3 * sb2);
  e.i_beta3 = eq64 ? batch.push(arm.a3, arm.d4 - a2) : batch.push(arm.a3, arm.d4);  // eq. 31
}

template <class S>
void elbowAlgebra(const BasicArm<S>& arm, const Goal<S>& g, const Shoulder<S>& sh, int branch, const Options<S>& opt,
                  Elbow<S>& e, Atan2Batch<S>& batch) noexcept {
  const S a2 = arm.a2;
  const S c1 = sh.c1[branch], s1 = sh.s1[branch];
  // eq. 26. Unless phi1 is held, the arm plane contains the wrist point: its radial distance
  // is the shoulder distance itself (x1 waits for no division by it) and y1 is 0.
  const S radial = branch == 0 ? g.shoulder_distance : -g.shoulder_distance;
  const S x1 = sh.singular ? g.p05.x * c1 + g.p05.y * s1 - arm.a1 : radial - arm.a1;
  const S y1 = sh.singular ? g.p05.y * c1 - g.p05.x * s1 : S(0);
  const S z1 = g.p05.z - arm.d1;                         // eq. 27
  const S l25_sq = x1 * x1 + y1 * y1 + z1 * z1;
  const S l25 = std::sqrt(l25_sq);                       // eq. 22
  const S l35_sq = arm.d4 * arm.d4 + arm.a3 * arm.a3;
  const S l35 = std::sqrt(l35_sq);                                                  // eq. 24
  const S l_max = a2 + l35;                                                         // eq. 60
  const S l_tri = std::fabs(a2 - l35);                                              // eq. 61
  const S l_fold = std::sqrt((a2 - arm.d4) * (a2 - arm.d4) + arm.a3 * arm.a3);      // eq. 62
  const S l_min = opt.fold_limit ? std::max(l_tri, l_fold) : l_tri;
  e.distance = std::min(l_max - l25, l25 - l_min);
  e.past_fold = opt.fold_limit && l25 < l_fold && l25 >= l_tri - opt.reach_tolerance;
  e.i_beta2 = batch.push(z1, x1);  // eq. 28
  if (l25 > l_max + opt.reach_tolerance) {
    e.reach = Reach::stretched;
  } else if (l25 < l_tri - opt.reach_tolerance) {
    e.reach = opt.fold_limit ? Reach::folded_eq64 : Reach::folded_triangle;
  } else {
    e.reach = Reach::exact;
  }
  e.singular = e.reachable() && e.distance <= opt.reach_tolerance &&
               (l25 >= l_max - opt.reach_tolerance || l25 <= l_tri + opt.reach_tolerance);
  const S l13 = sh.singular ? std::sqrt(x1 * x1 + z1 * z1) : l25;
  if (!e.reachable()) {
    approximateElbow(arm, x1, z1, l13, l35, l_fold, e, batch);
    return;
  }
  // eq. 29 in half-angle form (tan(a/2) from the triangle's side differences): the same
  // angle, but the small difference near a stretched or folded arm is formed once, exactly,
  // instead of inside an arccos argument. atan2(sqrt k2n, sqrt k2d) is taken as
  // atan2(sqrt(k2n k2d), k2d) (k2d is 0 only on the fold bound of an arm with a2 < l35, where
  // the half angle is pi/2).
  const S k2n_raw = (l35 - a2 + l25) * (l35 + a2 - l25), k2d_raw = (a2 + l25 - l35) * (a2 + l25 + l35);
  const S k2n = std::max(S(0), k2n_raw);
  const S k2d = std::max(S(0), k2d_raw);
  // The square roots and divisions are what this subgroup waits for (one unit runs them all),
  // so the chain to the forearm holds as few as the geometry allows: with
  // 2 a2 l25 (cos, sin alpha2) = (a2^2 + l25^2 - l35^2, sqrt(k2n k2d)) and
  // l13 (cos, sin beta2) = (x1, z1), the upper arm's direction takes one division, by
  // 2 a2 l25 l13 (2 a2 l25^2 unless phi1 is held), which need not wait for l25's root.
  // (Heron's (l_max^2 - l25^2)(l25^2 - l_tri^2) for k2n k2d would not wait either, but it
  // loses accuracy: the paper protocol's median max joint error went from 4.4e-16 to 6.7e-16.)
  const S root = std::sqrt(k2n * k2d);
  e.i_alpha2 = k2d > S(0) ? batch.push(root, k2d) : batch.push(S(1), S(0));
  const S cos_part = (a2 * a2 - l35_sq) + l25_sq;
  const S l25_l13 = sh.singular ? l25 * l13 : l25_sq;
  const S q = l25_l13 > S(0) ? S(1) / (S(2) * a2 * l25_l13) : S(0);
  // Joint 3 from the forearm that joint 2 actually leaves, p35 = p25 - p23 (frame 1), rather
  // than from an independent alpha3 (eq. 32-33, the same angle in exact arithmetic): near a
  // stretched or folded arm alpha2 and alpha3 are both ill-conditioned, and taking them apart
  // would let the elbow miss the wrist point. cos/sin of phi2 - phi3 fall out for eq. 36.
  // |(c, s)| below is l35 |p35|, and |p35| = l35 while alpha2 closes the triangle: one constant
  // normalises both elbows. On a reach bound (within reach_tolerance) a clamped k2n or k2d
  // leaves |p35| off l35: there the actual norm is taken.
  const bool clamped = !(k2n_raw > S(0) && k2d_raw > S(0));
  const S inv_l35sq = S(1) / l35_sq;
  for (int k = 0; k < 2; ++k) {
    const S sr = k == 0 ? root : -root;  // elbow down mirrors alpha2
    // cos, sin(pi -+ alpha2 - beta2); at the shoulder itself (only on an arm with a2 = l35)
    // the arm folds back along x1.
    const S c2 = l25_l13 > S(0) ? -(cos_part * x1 - sr * z1) * q : S(-1);
    const S s2 = (sr * x1 + cos_part * z1) * q;
    const S fx = x1 + a2 * c2, fz = z1 - a2 * s2;
    const S c = arm.d4 * fx + arm.a3 * fz, s = arm.a3 * fx - arm.d4 * fz;
    const S nrm2 = c * c + s * s;
    const S inv = !clamped ? inv_l35sq : nrm2 > S(0) ? S(1) / std::sqrt(nrm2) : S(0);
    e.c23[k] = nrm2 > S(0) ? c * inv : S(1);
    e.s23[k] = s * inv;
    e.i_phi23[k] = batch.push(e.s23[k], e.c23[k]);
  }
}

template <class S>
__attribute__((noinline, cold)) void approximateElbowAngles(Elbow<S>& e, S beta2, const Atan2Batch<S>& batch) noexcept {
  switch (e.reach) {
    case Reach::exact:
      return;
    case Reach::stretched:  // eq. 63: stretched towards the wrist point
      e.phi2[0] = e.phi2[1] = kPi<S> - beta2;
      e.phi3[0] = e.phi3[1] = kPi<S> - batch[e.i_beta3];
      break;
    case Reach::folded_eq64:  // eq. 64, with atan2 so it also holds for d4 > a2
      e.phi2[0] = e.phi2[1] = batch[e.i_beta3] - beta2;
      e.phi3[0] = e.phi3[1] = S(0);
      break;
    case Reach::folded_triangle:  // folded onto the triangle's lower bound (no fold limit)
      e.phi2[0] = e.phi2[1] = kPi<S> - beta2;
      e.phi3[0] = e.phi3[1] = -batch[e.i_beta3];
      break;
  }
}

template <class S>
void elbowAngles(Elbow<S>& e, const Atan2Batch<S>& batch) noexcept {
  const S beta2 = batch[e.i_beta2];
  if (e.reach != Reach::exact) return approximateElbowAngles(e, beta2, batch);
  const S alpha2 = S(2) * batch[e.i_alpha2];
  e.phi2[0] = kPi<S> - alpha2 - beta2;  // eq. 30
  e.phi2[1] = kPi<S> + alpha2 - beta2;
  for (int k = 0; k < 2; ++k) e.phi3[k] = e.phi2[k] - batch[e.i_phi23[k]];
}

// ---- subgroup 3 (eq. 34-48, 57-59) for one shoulder/elbow pair --------------------------
// The flipped wrist follows from Rot(x,phi4+pi) Rot(y,phi5) Rot(x,phi6+pi) = Rot(x,phi4) Rot(y,-phi5) Rot(x,phi6).

template <class S>
struct Wrist {
  S m6x, m6y, m6z, n6x, n6y, n6z, o6x;
  S sin5;  // |sin phi5|
  bool singular;
  S phi4, phi5, phi6;  // noflip (solveWrists sets all three)
  std::int8_t i_phi4 = -1, i_phi5 = -1, i_phi6 = -1;  // batch lanes
};

constexpr bool isImplicit(Variant v) noexcept {
  return v == Variant::implicit_1 || v == Variant::implicit_2 || v == Variant::implicit_3;
}
constexpr int variantNumber(Variant v) noexcept {
  return v == Variant::implicit_1 || v == Variant::explicit_1 ? 1 : v == Variant::implicit_2 || v == Variant::explicit_2 ? 2 : 3;
}

// 3R6 by eq. 34-35, as matrix products: the implicit variants, which a microcontroller build
// compiles for size (they are the paper's slower variants; the explicit ones are the default).
template <class S>
IK6R_COMPACT_FN void implicitWristMatrix(const Goal<S>& g, const Shoulder<S>& sh, int s, const Elbow<S>& el, int e,
                                         Wrist<S>& w) noexcept {
  const Mat3<S> r03 = product(product(rotZ(sh.phi1[s]), rotY(el.phi2[e])), rotY(-el.phi3[e]));
  const Mat3<S> r36 = product(transpose(r03), g.R());
  w.m6x = r36.m[0][0]; w.m6y = r36.m[1][0]; w.m6z = r36.m[2][0];
  w.n6x = r36.m[0][1]; w.n6y = r36.m[1][1]; w.n6z = r36.m[2][1];
  w.o6x = r36.m[0][2];
  w.sin5 = std::sqrt(w.m6y * w.m6y + w.m6z * w.m6z);  // eq. 39
}

// 3R6 of shoulder branch s and elbow e (their angles, cos and sin as the subgroups left them).
template <class S>
void wristMatrix(const Goal<S>& g, const Shoulder<S>& sh, int s, const Elbow<S>& el, int e, const Options<S>& opt,
                 Wrist<S>& w) noexcept {
  if (isImplicit(opt.variant)) return implicitWristMatrix(g, sh, s, el, e, w);
  const S c1 = sh.c1[s], s1 = sh.s1[s], c23 = el.c23[e], s23 = el.s23[e];
  {
    // eq. 36 (+ eq. 57 and the matching z entry of the n column).
    const S um = g.m.x * c1 + g.m.y * s1;
    const S un = g.n.x * c1 + g.n.y * s1;
    const S uo = g.o.x * c1 + g.o.y * s1;
    w.m6x = um * c23 - g.m.z * s23;
    w.m6y = g.m.y * c1 - g.m.x * s1;
    w.m6z = um * s23 + g.m.z * c23;
    w.n6x = un * c23 - g.n.z * s23;
    w.n6y = g.n.y * c1 - g.n.x * s1;
    w.n6z = un * s23 + g.n.z * c23;
    w.o6x = uo * c23 - g.o.z * s23;
  }
  w.sin5 = std::sqrt(w.m6y * w.m6y + w.m6z * w.m6z);  // eq. 39
}

// |sin phi5| < 1e-3, tested on its square (eq. 39's sum) so it need not wait for the root.
template <class S>
bool nearWrist(const Wrist<S>& w) noexcept {
  return w.m6y * w.m6y + w.m6z * w.m6z < S(1e-6);
}

// A combined elbow and wrist singularity. At a stretched or folded elbow the bend and phi5
// turn the forearm about one axis (that of joints 2 and 3, which axis 5 is parallel to at
// phi4 = 0 or pi), so the elbow's rounding, up to about sqrt(2 l slack / (a2 l35)) where slack
// is what the reach may be off by at the bound l, reaches the wrist as a phi5 of that size
// (1e-8 rad at rounding alone on the paper arm): enough to miss the wrist threshold, so phi4
// was not held. Where the rest of the wrist is singular (|m6y| within the threshold) the bend
// takes that part back: the forearm turns by the angle that zeroes m6z, joint 2 follows the
// upper arm the turned forearm leaves (the wrist point stays at the bound, within the reach
// tolerance), and the wrist, now singular, holds phi4 (eq. 59). inverse_lanes.cpp and the
// batch kernel leave such a pose to this path.
template <class S>
__attribute__((noinline, cold)) void settleCombinedAt(const BasicArm<S>& arm, const Goal<S>& g, const Shoulder<S>& sh, int s,
                                                      Elbow<S>& el, int e, const Options<S>& opt, Wrist<S>& w) noexcept {
  // m6 turned by Rot(y, -d) loses its z component.
  const bool front = w.m6x >= S(0);
  const S d = std::atan2(front ? -w.m6z : w.m6z, front ? w.m6x : -w.m6x);
  const S l35 = std::sqrt(arm.d4 * arm.d4 + arm.a3 * arm.a3), l_max = arm.a2 + l35;
  const S slack = opt.reach_tolerance + S(8) * std::numeric_limits<S>::epsilon() * l_max;
  if (!(std::fabs(d) <= S(2) * std::sqrt(S(2) * l_max * slack / (arm.a2 * l35)))) return;  // a real phi5
  const S cd = std::cos(d), sd = std::sin(d);
  const S c23 = el.c23[e] * cd - el.s23[e] * sd, s23 = el.s23[e] * cd + el.c23[e] * sd;
  // The forearm p35 for that phi2 - phi3 (elbowAlgebra's (c, s) = l35^2 (c23, s23) inverted),
  // and joint 2 towards the elbow it leaves: (cos, sin phi2) = (fx - x1, z1 - fz) / a2.
  const S fx = arm.d4 * c23 + arm.a3 * s23, fz = arm.a3 * c23 - arm.d4 * s23;
  const S x1 = (s == 0 ? g.shoulder_distance : -g.shoulder_distance) - arm.a1, z1 = g.p05.z - arm.d1;
  const S phi23 = el.phi2[e] - el.phi3[e] + d;
  const S phi2 = std::atan2(z1 - fz, fx - x1);
  el.phi2[e] = phi2;
  el.phi3[e] = phi2 - phi23;
  el.c23[e] = c23;
  el.s23[e] = s23;
  wristMatrix(g, sh, s, el, e, opt, w);
}
// The test, before the rare settling itself (out of line and on a microcontroller compiled for size).
template <class S>
__attribute__((noinline)) void settleCombined(const BasicArm<S>& arm, const Goal<S>& g, const Shoulder<S>& sh, int s, Elbow<S>& el,
                                              int e, const Options<S>& opt, Wrist<S>& w) noexcept {
  if (!el.singular || sh.singular || w.sin5 <= opt.wrist_threshold ||
      !(w.m6y * w.m6y <= opt.wrist_threshold * opt.wrist_threshold))
    return;
  settleCombinedAt(arm, g, sh, s, el, e, opt, w);
}

// phi6 that completes a given phi4, phi5 exactly: Rot(x,phi6) = Rot(y,phi5) Rot(x,-phi4) 3R6.
template <class S>
std::int8_t pushPhi6For(const Wrist<S>& w, S c4, S s4, S c5, S sn5, Atan2Batch<S>& batch) noexcept {
  return batch.push(-sn5 * w.n6x + c5 * (c4 * w.n6z - s4 * w.n6y), c4 * w.n6y + s4 * w.n6z);
}

// Section 6.4.3: axes 4 and 6 coincide; hold phi4, phi6 takes the rest (eq. 59).
template <class S>
__attribute__((noinline, cold)) void holdWrist(S phi4_current, Wrist<S>& w, Atan2Batch<S>& batch) noexcept {
  w.singular = true;
  w.phi4 = phi4_current;
  const bool up = w.m6x >= S(0);
  w.phi5 = up ? S(0) : kPi<S>;
  w.i_phi6 = pushPhi6For(w, std::cos(phi4_current), std::sin(phi4_current), up ? S(1) : S(-1), S(0), batch);
}

// Near the singularity phi4 and phi6 are each ill-conditioned but their sum is not: take phi6
// from phi4 so the pair reproduces the orientation to rounding (|sin phi5| < 1e-3: rare).
template <class S>
__attribute__((noinline, cold)) std::int8_t pushNearPhi6(const Wrist<S>& w, Atan2Batch<S>& batch) noexcept {
  return pushPhi6For(w, w.m6z / w.sin5, -w.m6y / w.sin5, w.m6x, w.sin5, batch);
}

// First wrist pass: everything that needs no angle of this subgroup. Variant 1 needs phi5
// before phi4 and phi6 (it divides by sin phi5), so it takes a second pass.
template <class S>
void wristAlgebra(S phi4_current, const Options<S>& opt, Wrist<S>& w, Atan2Batch<S>& batch) noexcept {
  if (w.sin5 <= opt.wrist_threshold) {
    holdWrist(phi4_current, w, batch);
    return;
  }
  w.singular = false;
  const int variant = variantNumber(opt.variant);
  if (variant == 1) {
    w.i_phi5 = batch.push(w.sin5, w.m6x);  // eq. 42; eq. 43-44 follow in wristAlgebra1
    return;
  }
  w.i_phi4 = batch.push(-w.m6y, w.m6z);  // eq. 45
  if (variant == 2)
    w.i_phi5 = batch.push(w.sin5, w.m6x);  // eq. 46
  else
    w.phi5 = std::acos(std::clamp(w.m6x, S(-1), S(1)));  // eq. 48
  if (opt.robust_wrist && nearWrist(w))
    w.i_phi6 = pushNearPhi6(w, batch);
  else
    w.i_phi6 = batch.push(-w.n6x, -w.o6x);  // eq. 47
}

// Variant 1, second pass: eq. 43-44 with sin phi5 from the angle of eq. 42. A held wrist has
// all its angles now: its phi6 is in this first batch, whose places the second pass reuses.
template <class S>
void takePhi5(Wrist<S>& w, const Atan2Batch<S>& first) noexcept {
  if (w.singular) {
    w.phi6 = first[w.i_phi6];
    w.i_phi6 = -1;
    return;
  }
  w.phi5 = first[w.i_phi5];
  w.i_phi5 = -1;
}

template <class S>
void wristAlgebra1(const Options<S>& opt, Wrist<S>& w, Atan2Batch<S>& batch) noexcept {
  if (w.singular) return;
  const S sn5 = std::sin(w.phi5);
  w.i_phi4 = batch.push(-w.m6y / sn5, w.m6z / sn5);
  if (opt.robust_wrist && nearWrist(w))
    w.i_phi6 = pushNearPhi6(w, batch);
  else
    w.i_phi6 = batch.push(-w.n6x / sn5, -w.o6x / sn5);
}

template <class S>
void wristAngles(Wrist<S>& w, const Atan2Batch<S>& batch) noexcept {
  if (w.i_phi4 >= 0) w.phi4 = batch[w.i_phi4];
  if (w.i_phi5 >= 0) w.phi5 = batch[w.i_phi5];
  if (w.i_phi6 >= 0) w.phi6 = batch[w.i_phi6];
}

// Angles of n wrists whose matrices are set, in one batch (two for variant 1, which needs
// phi5 before phi4 and phi6). The batch is cleared first: its earlier results must be taken.
template <class S>
void solveWrists(Wrist<S>* w, int n, S phi4_current, const Options<S>& opt, Atan2Batch<S>& batch) noexcept {
  batch.clear();
  for (int i = 0; i < n; ++i) wristAlgebra(phi4_current, opt, w[i], batch);
  batch.run();
  if (variantNumber(opt.variant) == 1) {
    for (int i = 0; i < n; ++i) takePhi5(w[i], batch);
    batch.clear();
    for (int i = 0; i < n; ++i) wristAlgebra1(opt, w[i], batch);
    batch.run();
  }
  for (int i = 0; i < n; ++i) wristAngles(w[i], batch);
}

// ---- slots ------------------------------------------------------------------------------

// Both wrist slots (noflip, flip) of one shoulder/elbow pair; they share joints 1-3, which
// the search has picked (q13, their limit bits in `shared`).
template <class S>
void fillPair(const BasicArm<S>& arm, const Joints<S>& current, const Options<S>& opt, const Goal<S>& g,
              const Shoulder<S>& sh, const Elbow<S>& el, const Wrist<S>& wr, const S (&q13)[3], unsigned shared,
              Slot<S> (&slot)[2]) noexcept {
  const S phi[3] = {wr.phi4, wr.phi5, wr.phi6}, phi_flip[3] = {wr.phi4 + kPi<S>, -wr.phi5, wr.phi6 + kPi<S>};
  const std::uint16_t flags =
      pairFlags(opt, g.shoulder_distance, el.distance, wr.sin5, sh.singular, el.singular, wr.singular, el.reachable(), el.past_fold);
  unsigned outside[2] = {shared, shared};
  for (std::size_t k = 0; k < 3; ++k) {
    const unsigned o =
        pickJointPair(arm, static_cast<int>(k + 3), phi[k], phi_flip[k], current[k + 3], opt, slot[0].q[k + 3], slot[1].q[k + 3]);
    outside[0] |= (o & 1u) << (k + 3);
    outside[1] |= (o >> 1) << (k + 3);
  }
  for (int f = 0; f < 2; ++f) {
    Slot<S>& out = slot[f];
    const unsigned mask = outside[f];
    for (std::size_t k = 0; k < 3; ++k) out.q[k] = q13[k];
    out.limit_mask = static_cast<std::uint8_t>(mask);
    out.flags = flags;
    out.distance = SingularityDistance<S>{g.shoulder_distance, el.distance, wr.sin5};
    out.status = slotStatus(opt, el.reachable(), mask);
  }
}

// ref + (dir * (phi - off) - ref) wrapped to (-pi, pi], for 8 lanes; false when a lane is more
// than a turn and a half away (then the caller takes the general wrap). Where the target has
// SIMD, float and double run as GCC vectors of one register (selects: branches here are
// unpredictable); elsewhere, and for other types, a scalar loop.
template <class V, class S>
bool wrapVector(const S* phi, S dir, S off, S ref, S* q) noexcept {
  constexpr int kWidth = sizeof(V) / sizeof(S);  // one SSE register
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  bool near = true;
  for (int c = 0; c < 8; c += kWidth) {
    V a;
    for (int k = 0; k < kWidth; ++k) a[k] = phi[c + k];
    a = dir * (a - off) - ref;
    const auto far = (a > S(3) * pi) | (a < S(-3) * pi);
    a = a > pi ? a - two_pi : a;
    a = a <= -pi ? a + two_pi : a;
    a = ref + a;
    for (int k = 0; k < kWidth; ++k) {
      near = near && far[k] == 0;
      q[c + k] = a[k];
    }
  }
  return near;
}
template <class S>
bool wrapLanes(const S* phi, S dir, S off, S ref, S* q) noexcept {
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  for (int k = 0; k < 8; ++k) {
    S a = dir * (phi[k] - off) - ref;
    const S magnitude = std::fabs(a);
    if (magnitude > S(3) * pi) return false;
    // a > pi: a - 2 pi; a <= -pi: a + 2 pi, which is a - (-2 pi): the same roundings.
    if (magnitude > pi || a == -pi) a -= std::copysign(two_pi, a);
    q[k] = ref + a;
  }
  return true;
}
#if defined(__SSE2__) || defined(__ARM_NEON)  // without SIMD the vector is lowered, and costs more
typedef float FloatLanes8 __attribute__((vector_size(16)));
typedef double DoubleLanes8 __attribute__((vector_size(16)));
template <>
bool wrapLanes(const float* phi, float dir, float off, float ref, float* q) noexcept {
  return wrapVector<FloatLanes8>(phi, dir, off, ref, q);
}
template <>
bool wrapLanes(const double* phi, double dir, double off, double ref, double* q) noexcept {
  return wrapVector<DoubleLanes8>(phi, dir, off, ref, q);
}
#endif

// All 8 slots at once, joint by joint: the 8 angles of one joint wrap and convert together
// (wrapLanes); only angles outside a narrow joint range take pickJoint's search.
template <class S>
void fillAll(const BasicArm<S>& arm, const Joints<S>& current, const Options<S>& opt, const Goal<S>& g,
             const Shoulder<S>& sh, const Elbow<S> (&el)[2], const Wrist<S> (&wr)[4], Solutions<S>& out) noexcept {
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  std::uint8_t mask[8] = {};  // limit bits of the 8 slots (bytes: zeroed by two stores, not a memset call)
  for (int j = 0; j < 6; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    // The 8 model angles of joint j, in slot order (flip: phi4 + pi, -phi5, phi6 + pi).
    S phi[8];
    for (int s = 0; s < 2; ++s)
      for (int e = 0; e < 2; ++e) {
        const int k = slotIndex(s, e, 0);
        const Wrist<S>& w = wr[2 * s + e];
        switch (j) {
          case 0: phi[k] = phi[k + 1] = sh.phi1[s]; break;
          case 1: phi[k] = phi[k + 1] = el[s].phi2[e]; break;
          case 2: phi[k] = phi[k + 1] = el[s].phi3[e]; break;
          case 3: phi[k] = w.phi4; phi[k + 1] = w.phi4 + pi; break;
          case 4: phi[k] = w.phi5; phi[k + 1] = -w.phi5; break;
          default: phi[k] = w.phi6; phi[k + 1] = w.phi6 + pi; break;
        }
      }
    const S dir = arm.direction[jj], off = arm.offset[jj], cur = current[jj];
    const bool continuous = arm.continuous[jj];
    const S ref = continuous ? cur : S(0);  // continuous joints unwrap around the current angle (eq. 51)
    S wrapped[8];
    if (!wrapLanes(phi, dir, off, ref, wrapped))  // more than a turn and a half away: the general wrap
      for (int k = 0; k < 8; ++k) wrapped[k] = ref + wrapToPi(dir * (phi[k] - off) - ref);
    for (int k = 0; k < 8; ++k) out.slot[static_cast<std::size_t>(k)].q[jj] = wrapped[k];
    if (opt.check_limits && !continuous) {
      const S lo = arm.lower[jj] - Tolerances<S>::limit, hi = arm.upper[jj] + Tolerances<S>::limit;
      const bool narrow = hi - lo < two_pi;
#ifdef IK6R_SOLVER_COMPACT
      // Two slots (a wrist and its flip) at a time, pickJoint's choice for those not settled:
      // a microcontroller then holds one conversion, the one nearest() uses.
      for (int k = 0; k < 8; k += 2) {
        S& qa = out.slot[static_cast<std::size_t>(k)].q[jj];
        S& qb = out.slot[static_cast<std::size_t>(k + 1)].q[jj];
        const bool settled_a = narrow && qa >= lo && qa <= hi, settled_b = narrow && qb >= lo && qb <= hi;
        if (settled_a && settled_b) continue;
        S a, b;
        const unsigned outside = pickJointPair(arm, j, phi[k], phi[k + 1], cur, opt, a, b);
        if (!settled_a) {
          qa = a;
          mask[k] = static_cast<std::uint8_t>(mask[k] | (outside & 1u) << j);
        }
        if (!settled_b) {
          qb = b;
          mask[k + 1] = static_cast<std::uint8_t>(mask[k + 1] | (outside >> 1) << j);
        }
      }
#else
      for (int k = 0; k < 8; ++k) {
        S& q = out.slot[static_cast<std::size_t>(k)].q[jj];
        if (narrow && q >= lo && q <= hi) continue;
        if (!pickJoint(arm, j, phi[k], cur, opt, q)) mask[k] = static_cast<std::uint8_t>(mask[k] | 1u << j);
      }
#endif
    }
  }
  for (int s = 0; s < 2; ++s)
    for (int e = 0; e < 2; ++e) {
      const std::uint16_t flags = pairFlags(opt, g.shoulder_distance, el[s].distance, wr[2 * s + e].sin5, sh.singular, el[s].singular,
                                                wr[2 * s + e].singular, el[s].reachable(), el[s].past_fold);
      for (int w = 0; w < 2; ++w) {
        const int k = slotIndex(s, e, w);
        Slot<S>& slot = out.slot[static_cast<std::size_t>(k)];
        slot.limit_mask = mask[k];
        slot.flags = flags;
        slot.distance = SingularityDistance<S>{g.shoulder_distance, el[s].distance, wr[2 * s + e].sin5};
        slot.status = slotStatus(opt, el[s].reachable(), slot.limit_mask);
      }
    }
}

// The best slot seen so far: exact before approximate before joint-limited, then the least
// joint motion (eq. 49). It becomes the Nearest only at the end, so none is zeroed first.
template <class S>
struct BestSoFar {
  const Joints<S>& current;
  Slot<S> solution{Unfilled{}};  // meaningful once index >= 0
  int index = -1;
  int rank_ = 4;
  S distance = std::numeric_limits<S>::infinity();

  // True when the slot is an exact solution.
  bool consider(const Slot<S>& slot, int slot_index) noexcept {
    const int r = rank(slot.status);
    if (r >= 3) return false;
    const S d = jointDistance(slot.q, current);
    if (r < rank_ || (r == rank_ && d < distance)) {
      rank_ = r;
      distance = d;
      solution = slot;
      index = slot_index;
    }
    return r == 0;
  }
  // The chosen slot; with none, `none` is the status.
  Nearest<S> result(Status none) const noexcept {
    if (index < 0) {
      Nearest<S> n{};
      n.status = none;
      return n;
    }
    return Nearest<S>{solution, index, solution.status};
  }
};

template <class S>
S subgroupDistance(const Joints<S>& q, const Joints<S>& current, int first, int last) noexcept {
  S d = S(0);
  for (int i = first; i <= last; ++i) d += std::fabs(q[static_cast<std::size_t>(i)] - current[static_cast<std::size_t>(i)]);  // eq. 49
  return d;
}

// Section 6.2's order within a subgroup: the second candidate goes first when only it is within
// the limits, or when both are alike and it is nearer (eq. 49). The tests combine bitwise: on
// random poses each choice is a coin toss, and a select costs less than a mispredicted branch.
template <class S>
IK6R_COMPACT_CALL int secondFirst(bool first_in, bool second_in, S first_d, S second_d) noexcept {
#ifdef IK6R_SOLVER_COMPACT
  return second_in != first_in ? second_in : second_d < first_d;  // fewer instructions without SIMD selects
#else
  return (second_in & !first_in) | ((second_in == first_in) & (second_d < first_d));
#endif
}

// The wrist's order: the better status first, then the nearer over joints 4-6. (The statuses
// nearly always tie, so the branch is predictable; the distances are summed only then.)
template <class S>
int flipFirst(const Slot<S>& noflip, const Slot<S>& flip, const Joints<S>& current) noexcept {
  const int r_noflip = rank(noflip.status), r_flip = rank(flip.status);
  if (r_flip != r_noflip) return r_flip < r_noflip;
  return subgroupDistance(flip.q, current, 3, 5) < subgroupDistance(noflip.q, current, 3, 5);
}

// The lane path exists for float and double where the build has SIMD (never for the extended
// type); without it a stub keeps the calls below well-formed.
#ifdef IK6R_SOLVER_LANES
template <class S>
constexpr bool kLanes = std::is_same_v<S, double> || std::is_same_v<S, float>;
#else
template <class S>
constexpr bool kLanes = false;
template <class S>
bool inverseLanes(const BasicArm<S>&, const Goal<S>&, const Joints<S>&, const Options<S>&, Solutions<S>&) noexcept {
  return false;
}
#endif

// nearest()'s choice made from all 8 slots: the same shoulder, elbow and wrist order and the
// same stop at the first exact solution, so it returns what the pruned search returns.
template <class S>
Nearest<S> nearestInSubgroupOrder(const Solutions<S>& all, const Joints<S>& current, const Options<S>& opt) noexcept {
  auto at = [&](int s, int e, int w) -> const Slot<S>& { return all.slot[static_cast<std::size_t>(slotIndex(s, e, w))]; };
  const Slot<S>& front = at(0, 0, 0);
  const Slot<S>& back = at(1, 0, 0);
  const int back_first = secondFirst((front.limit_mask & 1u) == 0, (back.limit_mask & 1u) == 0,
                                     std::fabs(front.q[0] - current[0]), std::fabs(back.q[0] - current[0]));
  auto reachable = [&](int s) { return (at(s, 0, 0).flags & kApproximate) == 0; };
  auto down_first = [&](int s) -> int {  // an unreachable shoulder offers its approximation only
    const Slot<S>& up = at(s, 0, 0);
    const Slot<S>& down = at(s, 1, 0);
    return reachable(s) & secondFirst((up.limit_mask & 6u) == 0, (down.limit_mask & 6u) == 0, subgroupDistance(up.q, current, 1, 2),
                                      subgroupDistance(down.q, current, 1, 2));
  };
  auto flip_first = [&](int s, int e) { return flipFirst(at(s, e, 0), at(s, e, 1), current); };
  // The order's first candidate is the answer whenever it is exact, as it nearly always is.
  const int s0 = back_first, e0 = down_first(s0), w0 = flip_first(s0, e0);
  const Slot<S>& first = at(s0, e0, w0);
  if (first.status == Status::ok) return Nearest<S>{first, slotIndex(s0, e0, w0), Status::ok};

  BestSoFar<S> pick{current};
  for (int i = 0; i < 2; ++i) {
    const int s = i == 0 ? s0 : 1 - s0;
    const int e_first = i == 0 ? e0 : down_first(s);
    for (int k = 0; k < (reachable(s) ? 2 : 1); ++k) {
      const int e = k == 0 ? e_first : 1 - e_first;
      const int w = i == 0 && k == 0 ? w0 : flip_first(s, e);
      if (pick.consider(at(s, e, w), slotIndex(s, e, w))) return pick.result(Status::ok);
      if (pick.consider(at(s, e, 1 - w), slotIndex(s, e, 1 - w))) return pick.result(Status::ok);
    }
  }
  return pick.result(opt.approximate ? Status::approximate : Status::unreachable);
}

}  // namespace

namespace {

// A refused seed or pose: every slot carries the reason.
template <class S>
__attribute__((noinline, cold)) void rejectAll(Status why, Solutions<S>& out) noexcept {
  for (auto& s : out.slot) {
    s.q = Joints<S>{};
    s.status = why;
    s.flags = 0;
    s.limit_mask = 0;
    s.distance = SingularityDistance<S>{};
  }
  out.status = why;
  out.workspace_margin = S(0);
}
template <class S>
__attribute__((noinline, cold)) Nearest<S> rejected(Status why) noexcept {
  Nearest<S> n{};
  n.status = n.solution.status = why;
  return n;
}

// inverse() into `out`: both paths below write every field; the early returns write them here.
template <class S>
__attribute__((always_inline)) inline void inverseInto(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                                           const Options<S>& opt, Solutions<S>& out) noexcept {
  Status why;
  const Goal<S> g = goalFor(arm, pose, current, why);
  if (why != Status::ok) {
    rejectAll(why, out);
    return;
  }
  if constexpr (kLanes<S>)
    if (opt.simd && inverseLanes(arm, g, current, opt, out)) return;
  // Subgroups 1 and 2: one batch of atan2 for phi1, both shoulders' beta2, alpha2, phi2-phi3.
  Shoulder<S> sh;
  Elbow<S> el[2];
  Atan2Batch<S> b1;
  const int i_phi1 = shoulderAlgebra(arm, g, current, opt, sh, b1);
  for (int s = 0; s < 2; ++s) elbowAlgebra(arm, g, sh, s, opt, el[s], b1);
  b1.run();
  shoulderAngles(sh, i_phi1, b1);
  out.workspace_margin = std::max(el[0].distance, el[1].distance);
  for (auto& e : el) elbowAngles(e, b1);

  // Subgroup 3 for the four shoulder/elbow pairs, again as one batch.
  const S phi4_current = arm.toModel(3, current[3]);
  Wrist<S> wr[4];
  IK6R_COMPACT_LOOP
  for (int p = 0; p < 4; ++p) wristMatrix(g, sh, p >> 1, el[p >> 1], p & 1, opt, wr[p]);
  IK6R_COMPACT_LOOP
  for (int p = 0; p < 4; ++p) settleCombined(arm, g, sh, p >> 1, el[p >> 1], p & 1, opt, wr[p]);
  solveWrists(wr, 4, phi4_current, opt, b1);  // b1's results are all taken
  fillAll(arm, current, opt, g, sh, el, wr, out);
  out.status = Status::unreachable;
  for (const auto& s : out.slot)
    if (rank(s.status) < rank(out.status)) out.status = s.status;
}

// Not inlined into inverse<double>, so that the path for a single-precision FPU
// (Options::sp_fpu) does not carry this frame on a microcontroller's stack.
__attribute__((noinline)) void inverseIntoDouble(const BasicArm<double>& arm, const Pose<double>& pose,
                                                 const Joints<double>& current, const Options<double>& opt,
                                                 Solutions<double>& out) noexcept {
  inverseInto(arm, pose, current, opt, out);
}

}  // namespace

template <class S>
Solutions<S> inverse(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                     const Options<S>& opt) noexcept {
  // Written in place (a zeroed temporary would be 656 bytes of a microcontroller's stack).
  Solutions<S> out{Unfilled{}};
  if constexpr (std::is_same_v<S, double>) {
    if (opt.sp_fpu)
      detail::inverseSpFpuInto(arm, pose, current, opt, out);
    else
      inverseIntoDouble(arm, pose, current, opt, out);
  } else {
    inverseInto(arm, pose, current, opt, out);
  }
  return out;
}

void detail::inversePortable(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                             const Options<double>& opt, Solutions<double>& out) noexcept {
  inverseIntoDouble(arm, pose, current, opt, out);
}

template <class S>
Nearest<S> nearestOf(const Solutions<S>& solutions, const Joints<S>& current) noexcept {
  BestSoFar<S> pick{current};
  for (int i = 0; i < 8; ++i) pick.consider(solutions.slot[static_cast<std::size_t>(i)], i);
  return pick.result(solutions.status);
}

namespace {

// nearest() itself; not inlined into nearest<double> for the same reason as inverseIntoDouble.
template <class S>
__attribute__((always_inline)) inline Nearest<S> nearestPortable(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                                                     const Options<S>& opt) noexcept {
  Status why;
  const Goal<S> g = goalFor(arm, pose, current, why);
  if (why != Status::ok) return rejected<S>(why);
  if constexpr (kLanes<S>) {
    Solutions<S> all{Unfilled{}};
    if (opt.simd && inverseLanes(arm, g, current, opt, all)) return nearestInSubgroupOrder(all, current, opt);
  }
  // Section 6.2: decide subgroup by subgroup, nearer candidate first, computing only the chosen
  // branch; a later subgroup without a valid continuation sends the search to the next one.
  Shoulder<S> sh;
  Atan2Batch<S> batch;
  const int i_phi1 = shoulderAlgebra(arm, g, current, opt, sh, batch);
  batch.run();
  shoulderAngles(sh, i_phi1, batch);

  // Joint 1 of both shoulders: the shoulder order, and the slots' joint 1 and its limit bit.
  S q1[2];
  const unsigned outside1 = pickJointPair(arm, 0, sh.phi1[0], sh.phi1[1], current[0], opt, q1[0], q1[1]);
  const unsigned out1[2] = {outside1 & 1u, outside1 >> 1};
  const int back_first = secondFirst(out1[0] == 0, out1[1] == 0, std::fabs(q1[0] - current[0]), std::fabs(q1[1] - current[0]));
  const S phi4_current = arm.toModel(3, current[3]);
  BestSoFar<S> pick{current};

  for (int i = 0; i < 2; ++i) {
    const int s = i == 0 ? back_first : 1 - back_first;
    Elbow<S> e_s;
    batch.clear();
    elbowAlgebra(arm, g, sh, s, opt, e_s, batch);
    batch.run();
    elbowAngles(e_s, batch);
    if (e_s.singular)  // before the elbow order, which then sees the settled angles
      for (int e = 0; e < 2; ++e) {
        Wrist<S> w;
        wristMatrix(g, sh, s, e_s, e, opt, w);
        settleCombined(arm, g, sh, s, e_s, e, opt, w);
      }
    // Joints 1-3 of both elbows (an unreachable shoulder offers its approximation only): the
    // elbow order by eq. 49 over joints 2-3, within limits first, and the slots' joints 1-3.
    const int elbow_count = e_s.reachable() ? 2 : 1;
    S q13[2][3];
    const unsigned outside2 = pickJointPair(arm, 1, e_s.phi2[0], e_s.phi2[1], current[1], opt, q13[0][1], q13[1][1]);
    const unsigned outside3 = pickJointPair(arm, 2, e_s.phi3[0], e_s.phi3[1], current[2], opt, q13[0][2], q13[1][2]);
    unsigned out13[2];
    for (int e = 0; e < 2; ++e) {
      q13[e][0] = q1[s];
      out13[e] = out1[s] | ((outside2 >> e) & 1u) << 1 | ((outside3 >> e) & 1u) << 2;
    }
    const int down_first =
        e_s.reachable() && secondFirst((out13[0] & 6u) == 0, (out13[1] & 6u) == 0,
                                       std::fabs(q13[0][1] - current[1]) + std::fabs(q13[0][2] - current[2]),
                                       std::fabs(q13[1][1] - current[1]) + std::fabs(q13[1][2] - current[2]));
    for (int k = 0; k < elbow_count; ++k) {
      const int e = k == 0 ? down_first : 1 - down_first;
      Wrist<S> w;
      w.phi4 = phi4_current;  // solveWrists sets it on every path; GCC's flow analysis cannot see that
      wristMatrix(g, sh, s, e_s, e, opt, w);
      solveWrists(&w, 1, phi4_current, opt, batch);  // the elbow's results are taken
      Slot<S> slot[2] = {Slot<S>(Unfilled{}), Slot<S>(Unfilled{})};  // fillPair writes every field
      fillPair(arm, current, opt, g, sh, e_s, w, q13[e], out13[e], slot);
      const int w0 = flipFirst(slot[0], slot[1], current);
      for (int f = 0; f < 2; ++f) {
        const Slot<S>& candidate = slot[f == 0 ? w0 : 1 - w0];
        const int index = slotIndex(s, e, f == 0 ? w0 : 1 - w0);
        // The first exact slot ends the search, whatever its distance (BestSoFar would take it).
        if (candidate.status == Status::ok) return Nearest<S>{candidate, index, Status::ok};
        pick.consider(candidate, index);
      }
    }
  }
  return pick.result(opt.approximate ? Status::approximate : Status::unreachable);
}

__attribute__((noinline)) Nearest<double> nearestDouble(const BasicArm<double>& arm, const Pose<double>& pose,
                                                        const Joints<double>& current, const Options<double>& opt) noexcept {
  return nearestPortable(arm, pose, current, opt);
}

}  // namespace

template <class S>
Nearest<S> nearest(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                   const Options<S>& opt) noexcept {
  if constexpr (std::is_same_v<S, double>)
    return opt.sp_fpu ? nearestSpFpu(arm, pose, current, opt) : nearestDouble(arm, pose, current, opt);
  else
    return nearestPortable(arm, pose, current, opt);
}

Nearest<double> detail::nearestPortable(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                                        const Options<double>& opt) noexcept {
  return nearestDouble(arm, pose, current, opt);
}

template Solutions<float> inverse(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
template Solutions<double> inverse(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
template Nearest<float> nearest(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
template Nearest<double> nearest(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
template <class S>
Nearest<S> nearest(const Solutions<S>& solutions, const Joints<S>& current, const Options<S>& opt) noexcept {
  if (!finiteJoints(current)) return rejected<S>(Status::invalid_seed);
  // A pose inverse() refused: every slot carries the reason, as nearest() would return it.
  if (solutions.status == Status::invalid_pose || solutions.status == Status::invalid_seed)
    return rejected<S>(solutions.status);
  return nearestInSubgroupOrder(solutions, current, opt);
}

template Nearest<float> nearest(const Solutions<float>&, const Joints<float>&, const Options<float>&) noexcept;
template Nearest<double> nearest(const Solutions<double>&, const Joints<double>&, const Options<double>&) noexcept;
template Nearest<float> nearestOf(const Solutions<float>&, const Joints<float>&) noexcept;
template Nearest<double> nearestOf(const Solutions<double>&, const Joints<double>&) noexcept;
#ifdef IK6R_SOLVER_EXTENDED
// Host only, for reference: the same IK in x87 extended precision, so `ik6r paper-table
// --floor` can show how much of a double tail is the pose's own rounding.
template Solutions<long double> inverse(const BasicArm<long double>&, const Pose<long double>&,
                                        const Joints<long double>&, const Options<long double>&) noexcept;
template Nearest<long double> nearestOf(const Solutions<long double>&, const Joints<long double>&) noexcept;
#endif

}  // namespace ik6r
