// All 8 slots of explicit variant 2 in 4 SIMD lanes, one lane per shoulder/elbow pair
// (lane 2*shoulder + elbow). Every expression below is the portable path's (inverse.cpp:
// elbowAlgebra, wristMatrix, wristAlgebra, fillAll) written on lanes, in the same order, so
// the results match it bit for bit; change one only together with the other.
#include "inverse_lanes.hpp"

#ifdef IK6R_SOLVER_LANES
#include <emmintrin.h>

#include <cstring>
#include <limits>

#include "atan2_batch.hpp"

// The lane types never cross a translation unit, and every function that passes one is
// inlined into the AVX2 body: the vector-ABI warning does not apply.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wpsabi"
#else
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace ik6r::detail {
namespace {

template <class S>
struct LaneTypes;
template <>
struct LaneTypes<double> {
  typedef double V __attribute__((vector_size(32)));
};
template <>
struct LaneTypes<float> {
  typedef float V __attribute__((vector_size(16)));
};

// Everything below that takes or returns a lane vector is always inlined: the AVX2 body must
// never call a baseline function with one (the two pass 32-byte vectors differently).

// Element by element, so the compiler emits one packed square root for the widest SIMD the
// calling function is compiled for.
template <class V>
__attribute__((always_inline)) inline V sqrtLanes(V v) noexcept {
  return V{__builtin_sqrt(v[0]), __builtin_sqrt(v[1]), __builtin_sqrt(v[2]), __builtin_sqrt(v[3])};
}
__attribute__((always_inline)) inline LaneTypes<float>::V sqrtLanes(LaneTypes<float>::V v) noexcept {
  return LaneTypes<float>::V{__builtin_sqrtf(v[0]), __builtin_sqrtf(v[1]), __builtin_sqrtf(v[2]), __builtin_sqrtf(v[3])};
}

template <class V, class S>
__attribute__((always_inline)) inline V splat(S v) noexcept {
  return V{v, v, v, v};
}

// Lane k of a comparison as bit k (the sign bits, as movemask reads them).
__attribute__((always_inline)) inline int laneBits(decltype(LaneTypes<double>::V{} < LaneTypes<double>::V{}) m) noexcept {
  __m128d h[2];
  std::memcpy(h, &m, sizeof m);
  return _mm_movemask_pd(h[0]) | _mm_movemask_pd(h[1]) << 2;
}
__attribute__((always_inline)) inline int laneBits(decltype(LaneTypes<float>::V{} < LaneTypes<float>::V{}) m) noexcept {
  __m128 h;
  std::memcpy(&h, &m, sizeof m);
  return _mm_movemask_ps(h);
}
template <class M>
__attribute__((always_inline)) inline bool any(M m) noexcept {
  return laneBits(m) != 0;
}

// pickJoint on four lanes of wrapped angles q: of q, q - 2 pi and q + 2 pi the one within the
// limits nearest to the current value (the first of equals), or q itself where none is
// (`fail`). The same choices in the same order, so the same bits. A candidate that no lane
// can take (use_* false) is left out: it would change nothing.
template <class S, class V, class M>
__attribute__((always_inline)) inline V pickLanes(V q, S lo, S hi, S cur, M& fail, bool use_q, bool use_minus,
                                                  bool use_plus) noexcept {
  const S two_pi = S(2) * kPi<S>;
  const V none = splat<V>(std::numeric_limits<S>::infinity());
  V best = q, best_d = none;
  auto consider = [&](V c) {
    const V e = c - cur;
    const V d = e < S(0) ? -e : e;
    const M take = (c >= lo) & (c <= hi) & (d < best_d);
    best = take ? c : best;
    best_d = take ? d : best_d;
  };
  if (use_q) consider(q);
  if (use_minus) consider(q - two_pi);
  if (use_plus) consider(q + two_pi);
  fail = best_d == none;
  return best;
}

// Bit k of a 4-bit lane mask to bit 16 k: the 8 slots' limit masks are kept as one 64-bit
// word, a byte a slot (noflip lanes in the even bytes, flip lanes in the odd ones).
constexpr std::uint64_t kSpread4[16] = {
    0x0000000000000000, 0x0000000000000001, 0x0000000000010000, 0x0000000000010001,
    0x0000000100000000, 0x0000000100000001, 0x0000000100010000, 0x0000000100010001,
    0x0001000000000000, 0x0001000000000001, 0x0001000000010000, 0x0001000000010001,
    0x0001000100000000, 0x0001000100000001, 0x0001000100010000, 0x0001000100010001};

// Joint j of all 8 slots, as fillAll: the noflip and flip lanes wrap to a turn (near the
// current value for a continuous joint) and, past a limit, take pickJoint's choice.
// With limits this is where their cost went (2,480 instructions a call against 1,962): every
// lane outside a narrow range, and every lane of a range of a full turn (joint 4 of the
// paper arm), ran all three of pickJoint's candidates, and the limit bits went slot by slot.
// Now a candidate is tried only where some lane can take it (q itself only where a range is
// a turn or more: in a narrower one a q outside it cannot be inside it; q - 2 pi only if the
// largest angle gets above the lower limit with it, q + 2 pi only if the smallest gets below
// the upper one: rounding is monotonic), and the bits go one word a joint.
template <class S, class V>
__attribute__((always_inline)) inline void fillJoint(const BasicArm<S>& arm, const Joints<S>& current, const Options<S>& opt,
                                                     int j, V noflip, V flip, std::uint64_t& mask, Solutions<S>& out) noexcept {
  using M = decltype(V{} < V{});
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  const std::size_t jj = static_cast<std::size_t>(j);
  const S dir = arm.direction[jj], off = arm.offset[jj], cur = current[jj];
  const bool continuous = arm.continuous[jj];
  const S ref = continuous ? cur : S(0);
  V an = dir * (noflip - off) - ref, af = dir * (flip - off) - ref;  // wrapped below, before ref is added
  if (any((an > S(3) * pi) | (an < S(-3) * pi) | (af > S(3) * pi) | (af < S(-3) * pi))) {
    alignas(32) S n[4], f[4];
    std::memcpy(n, &noflip, sizeof n);
    std::memcpy(f, &flip, sizeof f);
    for (int k = 0; k < 4; ++k) {
      n[k] = wrapToPi(dir * (n[k] - off) - ref);
      f[k] = wrapToPi(dir * (f[k] - off) - ref);
    }
    std::memcpy(&an, n, sizeof n);
    std::memcpy(&af, f, sizeof f);
  } else {
    an = an > pi ? an - two_pi : an;
    an = an <= -pi ? an + two_pi : an;
    af = af > pi ? af - two_pi : af;
    af = af <= -pi ? af + two_pi : af;
  }
  V qn = ref + an, qf = ref + af;
  if (opt.check_limits && !continuous) {
    const S lo = arm.lower[jj] - Tolerances<S>::limit, hi = arm.upper[jj] + Tolerances<S>::limit;
    // A range shorter than a turn that holds the angle leaves nothing to choose (fillAll).
    const bool narrow = hi - lo < two_pi;
    const M inside_n = narrow ? (qn >= lo) & (qn <= hi) : M{};
    const M inside_f = narrow ? (qf >= lo) & (qf <= hi) : M{};
    if (laneBits(inside_n & inside_f) != 15) {
      const V lo_a = an < af ? an : af, hi_a = an > af ? an : af;
      const V lo4 = __builtin_shufflevector(lo_a, lo_a, 1, 0, 3, 2), hi4 = __builtin_shufflevector(hi_a, hi_a, 1, 0, 3, 2);
      const V lo2 = lo_a < lo4 ? lo_a : lo4, hi2 = hi_a > hi4 ? hi_a : hi4;
      const S smallest = lo2[0] < lo2[2] ? lo2[0] : lo2[2], largest = hi2[0] > hi2[2] ? hi2[0] : hi2[2];
      const bool use_minus = largest - two_pi >= lo, use_plus = smallest + two_pi <= hi;
      M fail_n, fail_f;
      const V pick_n = pickLanes(an, lo, hi, cur, fail_n, !narrow, use_minus, use_plus);
      const V pick_f = pickLanes(af, lo, hi, cur, fail_f, !narrow, use_minus, use_plus);
      qn = inside_n ? qn : pick_n;
      qf = inside_f ? qf : pick_f;
      const int bad_n = laneBits(~inside_n & fail_n), bad_f = laneBits(~inside_f & fail_f);
      mask |= (kSpread4[bad_n] | kSpread4[bad_f] << 8) << j;
    }
  }
  for (int k = 0; k < 4; ++k) {
    out.slot[static_cast<std::size_t>(2 * k)].q[jj] = qn[k];
    out.slot[static_cast<std::size_t>(2 * k + 1)].q[jj] = qf[k];
  }
}

template <class S>
__attribute__((always_inline)) inline bool solveLanes(const BasicArm<S>& arm, const Goal<S>& g, const Joints<S>& current,
                                                      const Options<S>& opt, Solutions<S>& out) noexcept {
  using V = typename LaneTypes<S>::V;
  using M = decltype(V{} < V{});
  if (opt.variant != Variant::explicit_2 || g.shoulder_distance <= opt.shoulder_threshold) return false;
  const S pi = kPi<S>;
  const V zero = {}, one = {S(1), S(1), S(1), S(1)};
  const V elbow_sign = {S(1), S(-1), S(1), S(-1)};  // elbow down mirrors alpha2

  // Subgroup 1 (eq. 14): the back shoulder is the front one turned by pi.
  const S c = g.p05.x / g.shoulder_distance, s = g.p05.y / g.shoulder_distance;
  const V shoulder_sign = {S(1), S(1), S(-1), S(-1)};
  const V c1 = c * shoulder_sign, s1 = s * shoulder_sign;

  // Subgroup 2 (eq. 19-33, 60-64), as in elbowAlgebra.
  const S a2 = arm.a2, tol = opt.reach_tolerance;
  const V x1 = g.shoulder_distance * shoulder_sign - arm.a1;  // y1 = 0: phi1 is not held here
  const S z1s = g.p05.z - arm.d1;
  const V z1 = splat<V>(z1s);
  const V l25_sq = x1 * x1 + z1 * z1;
  const V l25 = sqrtLanes(l25_sq);
  const S l35_sq = arm.d4 * arm.d4 + arm.a3 * arm.a3;
  const S l35 = std::sqrt(l35_sq);
  const S l_max = a2 + l35;
  const S l_tri = std::fabs(a2 - l35);
  const S l_fold = std::sqrt((a2 - arm.d4) * (a2 - arm.d4) + arm.a3 * arm.a3);
  const S l_min = opt.fold_limit ? std::max(l_tri, l_fold) : l_tri;
  const V to_max = l_max - l25, to_min = l25 - l_min;
  const V distance = to_min < to_max ? to_min : to_max;
  const M stretched = l25 > l_max + tol;
  const M folded = l25 < l_tri - tol;
  const M exact = ~(stretched | folded);
  const M singular = exact & (distance <= tol) & ((l25 >= l_max - tol) | (l25 <= l_tri + tol));
  const M past_fold = opt.fold_limit ? (l25 < l_fold) & (l25 >= l_tri - tol) : M{};
  const M eq64 = opt.fold_limit ? folded : M{};
  const M triangle = opt.fold_limit ? M{} : folded;

  const V k2n_raw = (l35 - a2 + l25) * (l35 + a2 - l25), k2d_raw = (a2 + l25 - l35) * (a2 + l25 + l35);
  const V k2n = zero < k2n_raw ? k2n_raw : zero;
  const V k2d = zero < k2d_raw ? k2d_raw : zero;
  const V root = sqrtLanes(k2n * k2d);
  const V alpha_y = k2d > zero ? root : one, alpha_x = k2d > zero ? k2d : zero;
  const V cos_part = (a2 * a2 - l35_sq) + l25_sq;
  const V q = l25_sq > zero ? one / (S(2) * a2 * l25_sq) : zero;  // l13 = l25: phi1 is not held
  const M clamped = ~((k2n_raw > zero) & (k2d_raw > zero));
  const V sr = elbow_sign * root;  // elbow down mirrors alpha2
  const V c2 = l25_sq > zero ? -(cos_part * x1 - sr * z1) * q : -one;
  const V s2 = (sr * x1 + cos_part * z1) * q;
  const V fx = x1 + a2 * c2, fz = z1 - a2 * s2;
  const V cc = arm.d4 * fx + arm.a3 * fz, ss = arm.a3 * fx - arm.d4 * fz;
  const V nrm2 = cc * cc + ss * ss;
  V inv = splat<V>(S(1) / l35_sq);  // as elbowAlgebra: |p35| = l35
  if (any(clamped)) {
    const V actual = nrm2 > zero ? one / sqrtLanes(nrm2) : zero;
    inv = clamped ? actual : inv;
  }
  const V c23_exact = nrm2 > zero ? cc * inv : one;
  const V s23_exact = ss * inv;
  // Outside the workspace (eq. 63-64) phi2 - phi3 is beta3 - beta2 or pi - beta2 + beta3.
  V c23 = c23_exact, s23 = s23_exact;
  if (laneBits(exact) != 15) {
    const V inv25 = l25 > zero ? one / l25 : zero;  // |p13| = |p25| with y1 = 0
    const V cb2 = l25 > zero ? x1 * inv25 : one;
    const V sb2 = z1 * inv25;
    const S cb3_plain = l35 > S(0) ? arm.d4 / l35 : S(1), sb3_plain = l35 > S(0) ? arm.a3 / l35 : S(0);
    const S cb3_fold = l_fold > S(0) ? (arm.d4 - a2) / l_fold : S(1), sb3_fold = l_fold > S(0) ? arm.a3 / l_fold : S(0);
    const V cb3 = eq64 ? splat<V>(cb3_fold) : splat<V>(cb3_plain), sb3 = eq64 ? splat<V>(sb3_fold) : splat<V>(sb3_plain);
    const V sign = triangle ? -one : one;
    c23 = exact ? c23 : sign * (cb3 * cb2 + sb3 * sb2);
    s23 = exact ? s23 : sign * (sb3 * cb2 - cb3 * sb2);
  }

  // Subgroup 3 (eq. 36, 39), as in wristMatrix.
  const V um = g.m.x * c1 + g.m.y * s1;
  const V un = g.n.x * c1 + g.n.y * s1;
  const V uo = g.o.x * c1 + g.o.y * s1;
  const V m6x = um * c23 - g.m.z * s23;
  const V m6y = g.m.y * c1 - g.m.x * s1;
  const V m6z = um * s23 + g.m.z * c23;
  const V n6x = un * c23 - g.n.z * s23;
  const V n6y = g.n.y * c1 - g.n.x * s1;
  const V n6z = un * s23 + g.n.z * c23;
  const V o6x = uo * c23 - g.o.z * s23;
  const V sin5_squared = m6y * m6y + m6z * m6z;
  const V sin5 = sqrtLanes(sin5_squared);
  if (any(sin5 <= opt.wrist_threshold)) return false;  // phi4 held: the portable path's case
  // A singular elbow with a wrist singular but for the elbow's own rounding: the portable path
  // settles the two (inverse.cpp, settleCombined).
  if (any(singular & (m6y * m6y <= opt.wrist_threshold * opt.wrist_threshold))) return false;
  V y6 = -n6x, x6 = -o6x;                               // eq. 47
  const M robust = opt.robust_wrist ? sin5_squared < S(1e-6) : M{};  // as nearWrist
  if (any(robust)) {  // as pushPhi6For: phi6 from phi4 near the singularity
    const V c4 = m6z / sin5, s4 = -m6y / sin5;
    y6 = robust ? -sin5 * n6x + m6x * (c4 * n6z - s4 * n6y) : y6;
    x6 = robust ? c4 * n6y + s4 * n6z : x6;
  }

  // The flags and distances need no angle: written before the batch, they run while the
  // square roots above are still on their way.
  {
    alignas(32) S dist[4], sin5s[4];
    std::memcpy(dist, &distance, sizeof dist);
    std::memcpy(sin5s, &sin5, sizeof sin5s);
    const int exact_bits = laneBits(exact), singular_bits = laneBits(singular), past_fold_bits = laneBits(past_fold);
    for (int p = 0; p < 4; ++p) {
      const std::uint16_t flags = pairFlags(opt, g.shoulder_distance, dist[p], sin5s[p], false, (singular_bits >> p & 1) != 0,
                                            false, (exact_bits >> p & 1) != 0, (past_fold_bits >> p & 1) != 0);
      for (int w = 0; w < 2; ++w) {
        Slot<S>& slot = out.slot[static_cast<std::size_t>(2 * p + w)];
        slot.flags = flags;
        slot.distance = SingularityDistance<S>{g.shoulder_distance, dist[p], sin5s[p]};
      }
    }
    out.workspace_margin = std::max(dist[0], dist[2]);
  }

  // Every atan2 of the pose, one batch: beta2 and alpha2/2 by shoulder, phi1, beta3 (eq. 31)
  // for both fold cases; then by lane phi2 - phi3, phi4 (eq. 45), phi6, phi5 (eq. 46).
  // Ordered by when the arguments are ready: the batch's calls run in this order, so the
  // early ones overlap the square roots the later ones wait for.
  alignas(32) S y[24], x[24];
  const V ys[6] = {__builtin_shufflevector(z1, alpha_y, 0, 2, 4, 6), V{g.p05.y, arm.a3, arm.a3, S(0)}, s23_exact, -m6y, y6, sin5};
  const V xs[6] = {__builtin_shufflevector(x1, alpha_x, 0, 2, 4, 6), V{g.p05.x, arm.d4, arm.d4 - a2, S(1)}, c23_exact, m6z, x6, m6x};
  std::memcpy(y, ys, sizeof ys);
  std::memcpy(x, xs, sizeof xs);
  atan2Batch(y, x, y, 24);
  V angle[6];
  std::memcpy(angle, y, sizeof angle);
  const V beta2 = __builtin_shufflevector(angle[0], angle[0], 0, 0, 1, 1);
  const V alpha2 = S(2) * __builtin_shufflevector(angle[0], angle[0], 2, 2, 3, 3);
  const S phi1 = angle[1][0], beta3 = angle[1][1], beta3_fold = angle[1][2];
  const V phi23 = angle[2], phi4 = angle[3], phi6 = angle[4], phi5 = angle[5];

  // As elbowAngles.
  const V phi2_exact = pi - elbow_sign * alpha2 - beta2;  // eq. 30
  const V phi2 = exact ? phi2_exact : eq64 ? beta3_fold - beta2 : pi - beta2;
  const V phi3 = exact ? phi2_exact - phi23 : eq64 ? zero : triangle ? -splat<V>(beta3) : splat<V>(pi - beta3);
  const V phi1v = {phi1, phi1, phi1 + pi, phi1 + pi};

  // As fillAll, with the 8 slots as 4 noflip and 4 flip lanes.
  std::uint64_t mask = 0;  // byte k: slot k's limit_mask
  fillJoint(arm, current, opt, 0, phi1v, phi1v, mask, out);
  fillJoint(arm, current, opt, 1, phi2, phi2, mask, out);
  fillJoint(arm, current, opt, 2, phi3, phi3, mask, out);
  fillJoint(arm, current, opt, 3, phi4, phi4 + pi, mask, out);
  fillJoint(arm, current, opt, 4, phi5, -phi5, mask, out);
  fillJoint(arm, current, opt, 5, phi6, phi6 + pi, mask, out);

  const int exact_bits = laneBits(exact);
  out.status = Status::unreachable;
  for (int k = 0; k < 8; ++k) {
    Slot<S>& slot = out.slot[static_cast<std::size_t>(k)];
    slot.limit_mask = static_cast<std::uint8_t>(mask >> (8 * k));
    slot.status = slotStatus(opt, (exact_bits >> (k >> 1) & 1) != 0, slot.limit_mask);
    if (rank(slot.status) < rank(out.status)) out.status = slot.status;
  }
  return true;
}

// The body compiled for AVX2, where a double lane vector is one register; chosen once at
// run time. (Compiled for baseline SSE2 it needs two registers a vector and spills: slower
// than the portable path, which such a machine keeps.) AVX2 alone enables no fused
// multiply-add, so the portable path's rounding stays. Functions the body calls out of line
// keep the baseline encoding, so nothing AVX2 leaks into code a baseline machine runs.
template <class S>
__attribute__((target("avx2"))) bool solveLanesAvx2(const BasicArm<S>& arm, const Goal<S>& g, const Joints<S>& current,
                                                    const Options<S>& opt, Solutions<S>& out) noexcept {
  return solveLanes(arm, g, current, opt, out);
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2");

}  // namespace

template <>
bool inverseLanes(const BasicArm<double>& arm, const Goal<double>& g, const Joints<double>& current,
                  const Options<double>& opt, Solutions<double>& out) noexcept {
  return kHaveAvx2 && solveLanesAvx2(arm, g, current, opt, out);
}
template <>
bool inverseLanes(const BasicArm<float>& arm, const Goal<float>& g, const Joints<float>& current,
                  const Options<float>& opt, Solutions<float>& out) noexcept {
  // Four floats fill one SSE register: the baseline build is fast enough already.
  return kHaveAvx2 ? solveLanesAvx2(arm, g, current, opt, out) : solveLanes(arm, g, current, opt, out);
}

}  // namespace ik6r::detail

#endif  // IK6R_SOLVER_LANES
