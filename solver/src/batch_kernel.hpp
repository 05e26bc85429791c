// The batch kernel: explicit variant 2 for W poses at once, one pose per SIMD lane. Included
// by one translation unit per instruction set (batch_avx2.cpp, batch_avx512.cpp), each
// compiled for that set, after it defines
//   IK6R_BATCH_NS  the namespace of this copy, so no symbol of one copy can stand in for
//                  another's (a per-ISA unit must never lend AVX code to baseline callers)
//   Isa<S>         V (W lanes of S), M (its comparison mask), W, sqrt(V), atan2(V, V),
//                  bits(M) (lane k as bit k)
// Every expression below is inverse_lanes.cpp's solveLanes (itself the portable path's
// elbowAlgebra, wristMatrix, wristAlgebra and fillAll), with each per-pose scalar turned into
// a vector over poses and each per-pair lane into one of four vectors: the same operations in
// the same order, no fused multiply-add (-ffp-contract=off), so the same bits. Change one only
// together with the others; tests/solver/test_batch.cpp holds them to it.
//
// This header has no include guard on purpose: each unit includes it once, inside its own
// namespace. It calls no inline function of the solver's headers (an out-of-line copy of one,
// compiled here for AVX-512, could be the one the linker keeps for everyone).
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <type_traits>

#include "batch_internal.hpp"
// For Tolerances only (its functions are not called here: see above).
#include "inverse_common.hpp"

#ifndef IK6R_BATCH_NS
#error "define IK6R_BATCH_NS before including batch_kernel.hpp"
#endif

// The lane types never cross a translation unit; everything that passes one is inlined.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wpsabi"
#else
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace ik6r::detail::IK6R_BATCH_NS {
namespace {

#define IK6R_BATCH_INLINE __attribute__((always_inline)) inline

// One block's results, in lanes: what the sinks take apart.
template <class S>
struct Block {
  using V = typename Isa<S>::V;
  using M = typename Isa<S>::M;
  V q[8][6];    // slot k, joint j
  M mask[8];    // limit_mask bits
  M status[8];  // Status values
  M flags[4];   // per shoulder/elbow pair
  V dist[2];    // elbow distance per shoulder
  V sin5[4];    // |sin phi5| per pair
  V sd;         // shoulder distance
  M fallback;   // lanes left to the single call
};

template <class S>
struct Constants {
  S l35_sq, l35, l_max, l_tri, l_fold, l_min;
  S cb3_plain, sb3_plain, cb3_fold, sb3_fold;
  S beta3, beta3_fold;
  S inv_l35sq;
};

// v in every lane: ones times v (exact, -0 included), which compiles to one broadcast.
template <class S>
IK6R_BATCH_INLINE typename Isa<S>::V splatV(S v) noexcept {
  return (typename Isa<S>::V{} + S(1)) * v;
}

template <class S>
Constants<S> constants(const BasicArm<S>& arm, const Options<S>& opt) noexcept {
  using V = typename Isa<S>::V;
  Constants<S> c;
  const S a2 = arm.a2;
  c.l35_sq = arm.d4 * arm.d4 + arm.a3 * arm.a3;
  c.l35 = std::sqrt(c.l35_sq);
  c.l_max = a2 + c.l35;
  c.l_tri = std::fabs(a2 - c.l35);
  c.l_fold = std::sqrt((a2 - arm.d4) * (a2 - arm.d4) + arm.a3 * arm.a3);
  c.l_min = opt.fold_limit ? (c.l_tri < c.l_fold ? c.l_fold : c.l_tri) : c.l_tri;  // std::max
  c.cb3_plain = c.l35 > S(0) ? arm.d4 / c.l35 : S(1);
  c.sb3_plain = c.l35 > S(0) ? arm.a3 / c.l35 : S(0);
  c.cb3_fold = c.l_fold > S(0) ? (arm.d4 - a2) / c.l_fold : S(1);
  c.sb3_fold = c.l_fold > S(0) ? arm.a3 / c.l_fold : S(0);
  c.inv_l35sq = S(1) / c.l35_sq;
  // eq. 31's two constant angles, through the same atan2 as the poses' (lane by lane, so the
  // lane a value sits in does not matter).
  V y = splatV<S>(arm.a3), x = splatV<S>(arm.d4);
  x[1] = arm.d4 - a2;
  const V b = Isa<S>::atan2(y, x);
  c.beta3 = b[0];
  c.beta3_fold = b[1];
  return c;
}

// pickLanes of inverse_lanes.cpp with the current value per lane. A candidate no lane can
// take (use_* false: outside the limits in every lane) is left out: it changes nothing.
template <class S, class V, class M>
IK6R_BATCH_INLINE V pickBatch(V q, S lo, S hi, V cur, M& fail, bool use_q, bool use_minus, bool use_plus) noexcept {
  const S two_pi = S(2) * kPi<S>;
  const V none = splatV<S>(std::numeric_limits<S>::infinity());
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

// wrapToPi (math.hpp), restated so that no copy of it is compiled for this unit's ISA.
template <class S>
IK6R_BATCH_INLINE S wrapGeneral(S phi) noexcept {
  const S in = kPi<S>, ex = -kPi<S>;
  const S span = ex - in;
  return phi - std::floor((phi - in) / span) * span;
}

// fillJoint of inverse_lanes.cpp for joint j of all 8 slots (model angles phi, slot order).
// A pose any of whose 8 angles is more than a turn and a half away takes the general wrap for
// all 8, as the single call does. kStep: slots k .. k + kStep - 1 share one angle (joint 1:
// 4, one per shoulder; joints 2-3: 2, the wrists share them), computed once.
// Every shortcut below leaves the bits as they are: x - 0 and 1 * x are x (-0 included), and
// a step that changes no lane of the block is skipped.
template <class S, int kStep>
IK6R_BATCH_INLINE void fillJointBatch(const BasicArm<S>& arm, const Options<S>& opt, int j, const typename Isa<S>::V (&phi)[8],
                                      typename Isa<S>::V cur, Block<S>& out) noexcept {
  using V = typename Isa<S>::V;
  using M = typename Isa<S>::M;
  constexpr int W = Isa<S>::W;
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  const std::size_t jj = static_cast<std::size_t>(j);
  const S dir = arm.direction[jj], off = arm.offset[jj];
  const bool continuous = arm.continuous[jj];
  const bool plain = dir == S(1) && off == S(0) && !__builtin_signbit(off);  // +0 only: x - (-0) is not x at -0
  const V ref = continuous ? cur : V{};
  V a[8];
  for (int k = 0; k < 8; k += kStep) {
    a[k] = plain ? phi[k] : dir * (phi[k] - off);
    if (continuous) a[k] = a[k] - ref;
  }
  // The block's range of angles: whether any is far, and whether any needs a wrap at all
  // (comparisons of NaN are false either way; a lane with one is left to the single call).
  V lo_a = a[0], hi_a = a[0];
  for (int k = kStep; k < 8; k += kStep) {
    lo_a = a[k] < lo_a ? a[k] : lo_a;
    hi_a = a[k] > hi_a ? a[k] : hi_a;
  }
  const M far = (hi_a > S(3) * pi) | (lo_a < S(-3) * pi);
  if (Isa<S>::bits((hi_a > pi) | (lo_a <= -pi)) != 0) {
    for (int k = 0; k < 8; k += kStep) {
      a[k] = a[k] > pi ? a[k] - two_pi : a[k];
      a[k] = a[k] <= -pi ? a[k] + two_pi : a[k];
    }
  }
  if (Isa<S>::bits(far) != 0) {
    for (int l = 0; l < W; ++l) {
      if (far[l] == 0) continue;
      for (int k = 0; k < 8; k += kStep) a[k][l] = wrapGeneral<S>(dir * (phi[k][l] - off) - ref[l]);
    }
  }
  V q[8];
  for (int k = 0; k < 8; k += kStep) q[k] = ref + a[k];
  if (opt.check_limits && !continuous) {
    const S lo = arm.lower[jj] - Tolerances<S>::limit, hi = arm.upper[jj] + Tolerances<S>::limit;
    const bool narrow = hi - lo < two_pi;
    M inside[8];
    M all_inside = ~M{};
    for (int k = 0; k < 8; k += kStep) {
      inside[k] = narrow ? (q[k] >= lo) & (q[k] <= hi) : M{};
      all_inside &= inside[k];
    }
    if (Isa<S>::bits(~all_inside) != 0) {
      const M bit = M{} + (1 << j);
      // Which of pickJoint's candidates q, q - 2 pi, q + 2 pi any lane can take: where a
      // narrow range does not hold q, q is outside it; q - 2 pi is inside somewhere only if
      // it is for the largest q (rounding is monotonic), q + 2 pi only if for the smallest.
      lo_a = a[0];
      hi_a = a[0];
      for (int k = kStep; k < 8; k += kStep) {
        lo_a = a[k] < lo_a ? a[k] : lo_a;
        hi_a = a[k] > hi_a ? a[k] : hi_a;
      }
      const bool use_minus = Isa<S>::bits(hi_a - two_pi >= lo) != 0;
      const bool use_plus = Isa<S>::bits(lo_a + two_pi <= hi) != 0;
      for (int k = 0; k < 8; k += kStep) {
        M fail;
        const V pick = pickBatch<S>(a[k], lo, hi, cur, fail, !narrow, use_minus, use_plus);
        q[k] = inside[k] ? q[k] : pick;
        const M bad = ~inside[k] & fail & bit;
        for (int d = 0; d < kStep; ++d) out.mask[k + d] |= bad;
      }
    }
  }
  for (int k = 0; k < 8; k += kStep)
    for (int d = 0; d < kStep; ++d) out.q[k + d][jj] = q[k];
}

template <class S>
struct BlockIn {
  typename Isa<S>::V R[3][3], p[3], cur[6];
};

// prepareGoal (inverse_common.hpp) and solveLanes on W poses.
template <class S>
IK6R_BATCH_INLINE void solveBlock(const BasicArm<S>& arm, const Options<S>& opt, const Constants<S>& k,
                                  const BatchJob<S>& job, const BlockIn<S>& in, Block<S>& out) noexcept {
  using V = typename Isa<S>::V;
  using M = typename Isa<S>::M;
  const S pi = kPi<S>;
  const V zero{}, one = splatV<S>(S(1));

  // Seeds: finite (as finiteJoints); poses: as prepareGoal and isRotation.
  const S big = std::numeric_limits<S>::max();
  M fine = ~M{};
  for (int j = 0; j < 6; ++j) fine &= (in.cur[j] <= big) & (in.cur[j] >= -big);
  const S far = S(1e6);
  for (int i = 0; i < 3; ++i) fine &= (in.p[i] <= far) & (in.p[i] >= -far);
  {
    // dot(a, b) = a.x * b.x + a.y * b.y + a.z * b.z on the columns of R.
    const auto& R = in.R;
    const S tol = Tolerances<S>::rotation;
    const V e[6] = {R[0][0] * R[0][0] + R[1][0] * R[1][0] + R[2][0] * R[2][0] - S(1),
                    R[0][1] * R[0][1] + R[1][1] * R[1][1] + R[2][1] * R[2][1] - S(1),
                    R[0][2] * R[0][2] + R[1][2] * R[1][2] + R[2][2] * R[2][2] - S(1),
                    R[0][0] * R[0][1] + R[1][0] * R[1][1] + R[2][0] * R[2][1],
                    R[0][0] * R[0][2] + R[1][0] * R[1][2] + R[2][0] * R[2][2],
                    R[0][1] * R[0][2] + R[1][1] * R[1][2] + R[2][1] * R[2][2]};
    for (const V v : e) fine &= (v <= tol) & (v >= -tol);
    // cross(c1, c2) = {c1.y c2.z - c1.z c2.y, c1.z c2.x - c1.x c2.z, c1.x c2.y - c1.y c2.x}
    const V cx = R[1][1] * R[2][2] - R[2][1] * R[1][2];
    const V cy = R[2][1] * R[0][2] - R[0][1] * R[2][2];
    const V cz = R[0][1] * R[1][2] - R[1][1] * R[0][2];
    fine &= R[0][0] * cx + R[1][0] * cy + R[2][0] * cz > S(0);
  }
  // The flange without the tool: t06 = pose * inverse(tool) = {R Rt, R pt + p}.
  V R06[3][3], p06[3];
  if (job.plain_tool) {
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c) R06[i][c] = in.R[i][c];
      p06[i] = in.p[i];
    }
  } else {
    const Pose<S>& t = job.tool_inverse;
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c)
        R06[i][c] = in.R[i][0] * t.R.m[0][c] + in.R[i][1] * t.R.m[1][c] + in.R[i][2] * t.R.m[2][c];
    }
    const S tp[3] = {t.p.x, t.p.y, t.p.z};
    for (int i = 0; i < 3; ++i) p06[i] = in.R[i][0] * tp[0] + in.R[i][1] * tp[1] + in.R[i][2] * tp[2] + in.p[i];
  }
  // Columns m, n, o and the wrist point (eq. 13).
  const V mx = R06[0][0], my = R06[1][0], mz = R06[2][0];
  const V nx = R06[0][1], ny = R06[1][1], nz = R06[2][1];
  const V ox = R06[0][2], oy = R06[1][2], oz = R06[2][2];
  const V p05x = p06[0] - arm.d6 * mx, p05y = p06[1] - arm.d6 * my, p05z = p06[2] - arm.d6 * mz;
  const V sd = Isa<S>::sqrt(p05x * p05x + p05y * p05y);
  out.sd = sd;
  fine &= ~(sd <= opt.shoulder_threshold);  // phi1 held: the single call's case

  // Subgroup 1 (eq. 14): the back shoulder is the front one turned by pi.
  const V c = p05x / sd, s = p05y / sd;
  const V c1[2] = {c, -c}, s1[2] = {s, -s};

  // Subgroup 2 (eq. 19-33, 60-64), one vector per shoulder.
  const S a2 = arm.a2, tol = opt.reach_tolerance;
  const S l35_sq = k.l35_sq, l35 = k.l35, l_max = k.l_max, l_tri = k.l_tri, l_fold = k.l_fold, l_min = k.l_min;
  const V z1 = p05z - arm.d1;
  V x1[2], l25_sq[2], l25[2], root[2], alpha_y[2], alpha_x[2], cos_part[2], qd[2];
  M exact[2], singular[2], past_fold[2], eq64[2], triangle[2], clamped[2];
  for (int sh = 0; sh < 2; ++sh) {
    x1[sh] = (sh == 0 ? sd : -sd) - arm.a1;  // y1 = 0: phi1 is not held here
    l25_sq[sh] = x1[sh] * x1[sh] + z1 * z1;
    l25[sh] = Isa<S>::sqrt(l25_sq[sh]);
    const V to_max = l_max - l25[sh], to_min = l25[sh] - l_min;
    out.dist[sh] = to_min < to_max ? to_min : to_max;
    const M stretched = l25[sh] > l_max + tol;
    const M folded = l25[sh] < l_tri - tol;
    exact[sh] = ~(stretched | folded);
    singular[sh] = exact[sh] & (out.dist[sh] <= tol) & ((l25[sh] >= l_max - tol) | (l25[sh] <= l_tri + tol));
    past_fold[sh] = opt.fold_limit ? (l25[sh] < l_fold) & (l25[sh] >= l_tri - tol) : M{};
    eq64[sh] = opt.fold_limit ? folded : M{};
    triangle[sh] = opt.fold_limit ? M{} : folded;
    const V k2n_raw = (l35 - a2 + l25[sh]) * (l35 + a2 - l25[sh]), k2d_raw = (a2 + l25[sh] - l35) * (a2 + l25[sh] + l35);
    const V k2n = zero < k2n_raw ? k2n_raw : zero;
    const V k2d = zero < k2d_raw ? k2d_raw : zero;
    root[sh] = Isa<S>::sqrt(k2n * k2d);
    alpha_y[sh] = k2d > zero ? root[sh] : one;
    alpha_x[sh] = k2d > zero ? k2d : zero;
    cos_part[sh] = (a2 * a2 - l35_sq) + l25_sq[sh];
    qd[sh] = l25_sq[sh] > zero ? one / (S(2) * a2 * l25_sq[sh]) : zero;  // l13 = l25
    clamped[sh] = ~((k2n_raw > zero) & (k2d_raw > zero));
  }

  // Per shoulder/elbow pair p = 2 shoulder + elbow: phi2 - phi3, then the wrist (eq. 36, 39).
  V c23_exact[4], s23_exact[4], m6x[4], m6y[2], m6z[4], y6[4], x6[4];
  for (int p = 0; p < 4; ++p) {
    const int sh = p >> 1;
    const V sr = (p & 1) == 0 ? root[sh] : -root[sh];  // elbow down mirrors alpha2
    const V c2 = l25_sq[sh] > zero ? -(cos_part[sh] * x1[sh] - sr * z1) * qd[sh] : -one;
    const V s2 = (sr * x1[sh] + cos_part[sh] * z1) * qd[sh];
    const V fx = x1[sh] + a2 * c2, fz = z1 - a2 * s2;
    const V cc = arm.d4 * fx + arm.a3 * fz, ss = arm.a3 * fx - arm.d4 * fz;
    const V nrm2 = cc * cc + ss * ss;
    V inv = splatV<S>(k.inv_l35sq);  // |p35| = l35
    if (Isa<S>::bits(clamped[sh]) != 0) {
      const V actual = nrm2 > zero ? one / Isa<S>::sqrt(nrm2) : zero;
      inv = clamped[sh] ? actual : inv;
    }
    c23_exact[p] = nrm2 > zero ? cc * inv : one;
    s23_exact[p] = ss * inv;
    V c23 = c23_exact[p], s23 = s23_exact[p];
    if (Isa<S>::bits(~exact[sh]) != 0) {  // eq. 63-64: beta3 - beta2 or pi - beta2 + beta3
      const V inv25 = l25[sh] > zero ? one / l25[sh] : zero;
      const V cb2 = l25[sh] > zero ? x1[sh] * inv25 : one;
      const V sb2 = z1 * inv25;
      const V cb3 = eq64[sh] ? splatV<S>(k.cb3_fold) : splatV<S>(k.cb3_plain);
      const V sb3 = eq64[sh] ? splatV<S>(k.sb3_fold) : splatV<S>(k.sb3_plain);
      const V sign = triangle[sh] ? -one : one;
      c23 = exact[sh] ? c23 : sign * (cb3 * cb2 + sb3 * sb2);
      s23 = exact[sh] ? s23 : sign * (sb3 * cb2 - cb3 * sb2);
    }
    const V um = mx * c1[sh] + my * s1[sh];
    const V un = nx * c1[sh] + ny * s1[sh];
    const V uo = ox * c1[sh] + oy * s1[sh];
    m6x[p] = um * c23 - mz * s23;
    if ((p & 1) == 0) m6y[sh] = my * c1[sh] - mx * s1[sh];
    m6z[p] = um * s23 + mz * c23;
    const V n6x = un * c23 - nz * s23;
    const V n6y = ny * c1[sh] - nx * s1[sh];
    const V n6z = un * s23 + nz * c23;
    const V o6x = uo * c23 - oz * s23;
    const V sin5_squared = m6y[sh] * m6y[sh] + m6z[p] * m6z[p];
    out.sin5[p] = Isa<S>::sqrt(sin5_squared);
    fine &= ~(out.sin5[p] <= opt.wrist_threshold);  // phi4 held: the single call's case
    // A combined elbow and wrist singularity: the single call settles it (settleCombined).
    fine &= ~(singular[sh] & (m6y[sh] * m6y[sh] <= opt.wrist_threshold * opt.wrist_threshold));
    y6[p] = -n6x;  // eq. 47
    x6[p] = -o6x;
    const M robust = opt.robust_wrist ? sin5_squared < S(1e-6) : M{};  // as nearWrist
    if (Isa<S>::bits(robust) != 0) {  // as pushPhi6For: phi6 from phi4 near the singularity
      const V sin5 = out.sin5[p];
      const V c4 = m6z[p] / sin5, s4 = -m6y[sh] / sin5;
      y6[p] = robust ? -sin5 * n6x + m6x[p] * (c4 * n6z - s4 * n6y) : y6[p];
      x6[p] = robust ? c4 * n6y + s4 * n6z : x6[p];
    }
  }
  out.fallback = ~fine;

  // Flags per pair (pairFlags: no held shoulder or wrist in the lanes).
  for (int p = 0; p < 4; ++p) {
    const int sh = p >> 1;
    const M one_bit = M{} + 1;
    M f = (sd < opt.near_shoulder) & one_bit;                          // kNearShoulderSingularity
    f |= (out.dist[sh] < opt.near_elbow) & (one_bit << 1);             // kNearElbowSingularity
    f |= (out.sin5[p] < opt.near_wrist) & (one_bit << 2);              // kNearWristSingularity
    f |= singular[sh] & (one_bit << 4);                                // kElbowSingular
    f |= ~exact[sh] & (one_bit << 6);                                  // kApproximate
    f |= past_fold[sh] & (one_bit << 7);                               // kOutsideFoldLimit
    out.flags[p] = f;
  }

  // The atan2s: beta2 and alpha2/2 by shoulder, phi1; by pair phi2 - phi3, phi4 (eq. 45),
  // phi6, phi5 (eq. 46). Their arguments go to memory first and the calls run back to back:
  // a call clobbers every vector register, so calls among live values would spill them all.
  alignas(64) V ay[21], ax[21], ang[21];
  for (int sh = 0; sh < 2; ++sh) {
    ay[2 * sh] = z1;
    ax[2 * sh] = x1[sh];
    ay[2 * sh + 1] = alpha_y[sh];
    ax[2 * sh + 1] = alpha_x[sh];
  }
  ay[4] = p05y;
  ax[4] = p05x;
  for (int p = 0; p < 4; ++p) {
    const int sh = p >> 1;
    ay[5 + 4 * p] = s23_exact[p];
    ax[5 + 4 * p] = c23_exact[p];
    ay[6 + 4 * p] = -m6y[sh];
    ax[6 + 4 * p] = m6z[p];
    ay[7 + 4 * p] = y6[p];
    ax[7 + 4 * p] = x6[p];
    ay[8 + 4 * p] = out.sin5[p];
    ax[8 + 4 * p] = m6x[p];
  }
#pragma GCC unroll 1
  for (int i = 0; i < 21; ++i) ang[i] = Isa<S>::atan2(ay[i], ax[i]);
  V beta2[2], alpha2[2];
  for (int sh = 0; sh < 2; ++sh) {
    beta2[sh] = ang[2 * sh];
    alpha2[sh] = S(2) * ang[2 * sh + 1];
  }
  const V phi1 = ang[4];
  V phi2[4], phi3[4], phi4[4], phi5[4], phi6[4];
  for (int p = 0; p < 4; ++p) {
    const int sh = p >> 1;
    const V phi23 = ang[5 + 4 * p];
    phi4[p] = ang[6 + 4 * p];
    phi6[p] = ang[7 + 4 * p];
    phi5[p] = ang[8 + 4 * p];
    // As elbowAngles: eq. 30, 63, 64.
    const V phi2_exact = (p & 1) == 0 ? pi - alpha2[sh] - beta2[sh] : pi + alpha2[sh] - beta2[sh];
    phi2[p] = exact[sh] ? phi2_exact : eq64[sh] ? k.beta3_fold - beta2[sh] : pi - beta2[sh];
    phi3[p] = exact[sh] ? phi2_exact - phi23 : eq64[sh] ? zero : triangle[sh] ? -splatV<S>(k.beta3) : splatV<S>(pi - k.beta3);
  }

  // As fillAll: the 8 slots (slot 2p noflip, 2p + 1 flip).
  for (int i = 0; i < 8; ++i) out.mask[i] = M{};
  const V phi1_back = phi1 + pi;
  {
    const V v[8] = {phi1, phi1, phi1, phi1, phi1_back, phi1_back, phi1_back, phi1_back};
    fillJointBatch<S, 4>(arm, opt, 0, v, in.cur[0], out);
  }
  {
    const V v[8] = {phi2[0], phi2[0], phi2[1], phi2[1], phi2[2], phi2[2], phi2[3], phi2[3]};
    fillJointBatch<S, 2>(arm, opt, 1, v, in.cur[1], out);
  }
  {
    const V v[8] = {phi3[0], phi3[0], phi3[1], phi3[1], phi3[2], phi3[2], phi3[3], phi3[3]};
    fillJointBatch<S, 2>(arm, opt, 2, v, in.cur[2], out);
  }
  {
    const V v[8] = {phi4[0], phi4[0] + pi, phi4[1], phi4[1] + pi, phi4[2], phi4[2] + pi, phi4[3], phi4[3] + pi};
    fillJointBatch<S, 1>(arm, opt, 3, v, in.cur[3], out);
  }
  {
    const V v[8] = {phi5[0], -phi5[0], phi5[1], -phi5[1], phi5[2], -phi5[2], phi5[3], -phi5[3]};
    fillJointBatch<S, 1>(arm, opt, 4, v, in.cur[4], out);
  }
  {
    const V v[8] = {phi6[0], phi6[0] + pi, phi6[1], phi6[1] + pi, phi6[2], phi6[2] + pi, phi6[3], phi6[3] + pi};
    fillJointBatch<S, 1>(arm, opt, 5, v, in.cur[5], out);
  }
  // slotStatus
  const M unreachable = M{} + static_cast<int>(opt.approximate ? Status::approximate : Status::unreachable);
  const M joint_limit = M{} + static_cast<int>(Status::joint_limit);
  for (int i = 0; i < 8; ++i) out.status[i] = exact[i >> 2] ? (out.mask[i] != M{} ? joint_limit : M{}) : unreachable;
}

// ---- the block's poses in, its results out ---------------------------------------------------

template <class S>
IK6R_BATCH_INLINE void gather(const BatchJob<S>& job, std::size_t base, int count, BlockIn<S>& in) noexcept {
  constexpr int W = Isa<S>::W;
  if constexpr (Isa<S>::kTransposes && sizeof(Pose<S>) == 12 * sizeof(S) && sizeof(Joints<S>) == 6 * sizeof(S)) {
    // A pose is 12 values in a row (R by rows, then p), a seed 6: transposed into lanes in
    // registers (batch_avx2.cpp).
    static const Joints<S> zero{};
    const S* pose[W];
    const S* seed[W];
    for (int l = 0; l < W; ++l) {
      const std::size_t i = base + static_cast<std::size_t>(l < count ? l : count - 1);
      pose[l] = &job.poses[i].R.m[0][0];
      seed[l] = job.seeds ? job.seeds[i].data() : zero.data();
    }
    typename Isa<S>::V c[12];
    Isa<S>::loadRows12(pose, c);
    for (int v = 0; v < 9; ++v) in.R[v / 3][v % 3] = c[v];
    for (int v = 0; v < 3; ++v) in.p[v] = c[9 + v];
    Isa<S>::loadRows6(seed, in.cur);
    return;
  }
  // Lane by lane into scalars, then into vectors: the compiler turns the pair into inserts.
  alignas(64) S v[18][W];
  for (int l = 0; l < W; ++l) {
    const std::size_t i = base + static_cast<std::size_t>(l < count ? l : count - 1);
    const Pose<S>& pose = job.poses[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[3 * r + c][l] = pose.R.m[r][c];
    v[9][l] = pose.p.x;
    v[10][l] = pose.p.y;
    v[11][l] = pose.p.z;
    for (std::size_t j = 0; j < 6; ++j) v[12 + j][l] = job.seeds ? job.seeds[i][j] : S(0);
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) std::memcpy(&in.R[r][c], v[3 * r + c], sizeof(in.R[r][c]));
  for (int i = 0; i < 3; ++i) std::memcpy(&in.p[i], v[9 + i], sizeof(in.p[i]));
  for (int j = 0; j < 6; ++j) std::memcpy(&in.cur[j], v[12 + j], sizeof(in.cur[j]));
}

// rank() of inverse_common.hpp on Status values.
IK6R_BATCH_INLINE int rankOf(int status) noexcept {
  return status == static_cast<int>(Status::ok) ? 0
         : status == static_cast<int>(Status::approximate) ? 1
         : status == static_cast<int>(Status::joint_limit) ? 2
                                                             : 3;
}

// All lanes' Solutions of a block at once: a slot is ten 8-byte words (double: the joints,
// status/flags/limit_mask packed in one word with the padding as zero, the three distances)
// or eleven 4-byte ones (float: the joints, status/flags, limit_mask, the distances), written
// row by row from registers (batch_avx2.cpp's storeSlot).
template <class S>
constexpr bool kSlotWords =
    (std::is_same_v<S, double> && sizeof(Slot<S>) == 80 && offsetof(Slot<S>, status) == 48 && offsetof(Slot<S>, flags) == 50 &&
     offsetof(Slot<S>, limit_mask) == 52 && offsetof(Slot<S>, distance) == 56 && sizeof(SingularityDistance<S>) == 24) ||
    (std::is_same_v<S, float> && sizeof(Slot<S>) == 44 && offsetof(Slot<S>, status) == 24 && offsetof(Slot<S>, flags) == 26 &&
     offsetof(Slot<S>, limit_mask) == 28 && offsetof(Slot<S>, distance) == 32 && sizeof(SingularityDistance<S>) == 12 &&
     offsetof(Solutions<S>, status) == 8 * sizeof(Slot<S>));

template <class S, bool kFull>
IK6R_BATCH_INLINE void writeSolutionsBlock(const Block<S>& b, Solutions<S>* out, int count) noexcept {
  using V = typename Isa<S>::V;
  using M = typename Isa<S>::M;
  constexpr int W = Isa<S>::W;
  constexpr std::size_t kWords = sizeof(Slot<S>) / sizeof(S);
  S* lane[W];
  for (int l = 0; l < W; ++l) lane[l] = reinterpret_cast<S*>(&out[kFull || l < count ? l : 0].slot[0]);
  for (std::size_t k = 0; k < 8; ++k) {
    S* rows[W];
    for (int l = 0; l < W; ++l) rows[l] = lane[l] + kWords * k;
    if constexpr (std::is_same_v<S, double>) {
      const M word = b.status[k] | (b.flags[k >> 1] << 16) | (b.mask[k] << 32);
      Isa<S>::template storeSlot<kFull>(b.q[k][0], b.q[k][1], b.q[k][2], b.q[k][3], b.q[k][4], b.q[k][5], (V)word, b.sd,
                                        b.dist[k >> 2], b.sin5[k >> 1], rows, count);
    } else {
      const M word = b.status[k] | (b.flags[k >> 1] << 16);
      const V words[11] = {b.q[k][0], b.q[k][1], b.q[k][2], b.q[k][3], b.q[k][4],     b.q[k][5],
                           (V)word,   (V)b.mask[k], b.sd,   b.dist[k >> 2], b.sin5[k >> 1]};
      Isa<S>::template storeSlot<kFull>(words, rows, count);  // its 12th word lands on the next slot's (or the status), written after
    }
  }
  // The best status (rank is the value for the four a lane holds) and the larger margin.
  M best = b.status[0];
  for (int k = 1; k < 8; ++k) best = b.status[k] < best ? b.status[k] : best;
  const V margin = b.dist[0] < b.dist[1] ? b.dist[1] : b.dist[0];
  for (int l = 0; l < W; ++l) {
    if (!kFull && l >= count) break;
    out[l].status = static_cast<Status>(best[l]);
    out[l].workspace_margin = margin[l];
  }
}

// SlotArrays of a block: each slot's 6 joints a row (q[(8 i + k) * 6 + j]), from registers.
template <class S, bool kFull>
IK6R_BATCH_INLINE void writeArraysBlock(const Block<S>& b, SlotArrays<S> out, std::size_t base, int count) noexcept {
  constexpr int W = Isa<S>::W;
  for (std::size_t k = 0; k < 8; ++k) {
    S* rows[W];
    for (int l = 0; l < W; ++l) rows[l] = out.q + (8 * (base + static_cast<std::size_t>(kFull || l < count ? l : 0)) + k) * 6;
    Isa<S>::template storeRows6<kFull>(b.q[k], rows, count);
  }
  if (out.status)
    for (int l = 0; l < W; ++l) {
      if (!kFull && l >= count) break;
      for (std::size_t k = 0; k < 8; ++k) out.status[8 * (base + static_cast<std::size_t>(l)) + k] = static_cast<Status>(b.status[k][l]);
    }
}

template <class S>
IK6R_BATCH_INLINE void writeSolutions(const Block<S>& b, int l, Solutions<S>& o) noexcept {
  int best = static_cast<int>(Status::unreachable);
  for (std::size_t k = 0; k < 8; ++k) {
    Slot<S>& slot = o.slot[k];
    for (std::size_t j = 0; j < 6; ++j) slot.q[j] = b.q[k][j][l];
    const int st = static_cast<int>(b.status[k][l]);
    slot.status = static_cast<Status>(st);
    slot.flags = static_cast<std::uint16_t>(b.flags[k >> 1][l]);
    slot.limit_mask = static_cast<std::uint8_t>(b.mask[k][l]);
    slot.distance = SingularityDistance<S>{b.sd[l], b.dist[k >> 2][l], b.sin5[k >> 1][l]};
    if (rankOf(st) < rankOf(best)) best = st;
  }
  o.status = static_cast<Status>(best);
  const S d0 = b.dist[0][l], d1 = b.dist[1][l];
  o.workspace_margin = d0 < d1 ? d1 : d0;  // std::max
}

// nearestInSubgroupOrder (inverse.cpp) in lanes: the slot index nearest() returns for each
// pose, -1 for none. The walk's order (shoulder, then elbow, then wrist, each by section 6.2's
// rule) gives every visited slot a position 0..7; the walk returns the first exact slot in that
// order, or else the best rank, then the least joint motion (eq. 49), the earlier of equals.
template <class S>
IK6R_BATCH_INLINE typename Isa<S>::M pickNearest(const Block<S>& b, const BlockIn<S>& in) noexcept {
  using V = typename Isa<S>::V;
  using M = typename Isa<S>::M;
  const V* cur = in.cur;
  auto absV = [](V v) { return v < S(0) ? -v : v; };
  // secondFirst(first_in, second_in, first_d, second_d) with masks.
  auto secondFirst = [](M first_in, M second_in, V first_d, V second_d) -> M {
    return (second_in & ~first_in) | (~(second_in ^ first_in) & (second_d < first_d));
  };
  // subgroupDistance over joints first..last, summed from 0 as the scalar loop does.
  auto distance = [&](int slot, int first, int last) {
    V d{};
    for (int j = first; j <= last; ++j) d += absV(b.q[slot][j] - cur[j]);
    return d;
  };
  const M zero{}, one = M{} + 1;
  const M bit0 = M{} + 1, bits12 = M{} + 6;
  const M back_first = secondFirst((b.mask[0] & bit0) == zero, (b.mask[4] & bit0) == zero, absV(b.q[0][0] - cur[0]),
                                   absV(b.q[4][0] - cur[0]));
  M down_first[2], reachable[2];
  for (int s = 0; s < 2; ++s) {
    const int up = 4 * s, down = 4 * s + 2;
    reachable[s] = (b.flags[2 * s] & (M{} + static_cast<int>(kApproximate))) == zero;
    down_first[s] = reachable[s] & secondFirst((b.mask[up] & bits12) == zero, (b.mask[down] & bits12) == zero,
                                               distance(up, 1, 2), distance(down, 1, 2));
  }
  M flip_first[4];
  for (int p = 0; p < 4; ++p) {
    // rank() is the Status value itself for the four a lane can hold (ok 0, approximate 1,
    // joint_limit 2, unreachable 3).
    const M rn = b.status[2 * p], rf = b.status[2 * p + 1];
    flip_first[p] = (rf < rn) | ((rf == rn) & (distance(2 * p + 1, 3, 5) < distance(2 * p, 3, 5)));
  }
  // The first candidate is the answer whenever it is exact, as it nearly always is.
  const M e0 = back_first ? down_first[1] : down_first[0];
  const M pair = (back_first & (M{} + 2)) | (e0 & one);
  const M w0 = pair == M{} ? flip_first[0] : pair == M{} + 1 ? flip_first[1] : pair == M{} + 2 ? flip_first[2] : flip_first[3];
  const M first = (pair << 1) | (w0 & one);
  M st = b.status[0];
  for (int k = 1; k < 8; ++k) st = first == M{} + k ? b.status[k] : st;
  if (Isa<S>::bits(st == zero) == (1u << Isa<S>::W) - 1u) return first;

  // The whole walk: the best visited slot by (rank, then position if exact, else distance
  // and position).
  M best = M{} - 1, best_rank = M{} + 4, best_pos = M{} + 8;
  V best_d = splatV<S>(std::numeric_limits<S>::infinity());
  for (int k = 0; k < 8; ++k) {
    const int s = k >> 2, e = (k >> 1) & 1, w = k & 1, p = k >> 1;
    const M s_late = s == 0 ? back_first : ~back_first;
    const M e_late = e == 0 ? down_first[s] : ~down_first[s];
    const M w_late = w == 0 ? flip_first[p] : ~flip_first[p];
    const M pos = (s_late & (M{} + 4)) | (e_late & (M{} + 2)) | (w_late & one);
    const M visited = reachable[s] | ~e_late;  // an unreachable shoulder offers one elbow
    const M rank = b.status[k];
    const V d = distance(k, 0, 5);  // jointDistance
    const M better = visited & (rank < 3) &
                     ((rank < best_rank) | ((rank == best_rank) & (rank == zero ? pos < best_pos : (d < best_d) | ((d == best_d) & (pos < best_pos)))));
    best = better ? M{} + k : best;
    best_rank = better ? rank : best_rank;
    best_pos = better ? pos : best_pos;
    best_d = better ? d : best_d;
  }
  return best;
}

template <class S>
IK6R_BATCH_INLINE void writeNearest(const Block<S>& b, int l, int k, Status none, Nearest<S>& o) noexcept {
  if (k < 0) {  // no slot: pick.result(none)
    o = Nearest<S>{};
    o.status = none;
    return;
  }
  Slot<S>& slot = o.solution;
  for (std::size_t j = 0; j < 6; ++j) slot.q[j] = b.q[k][j][l];
  slot.status = static_cast<Status>(b.status[k][l]);
  slot.flags = static_cast<std::uint16_t>(b.flags[k >> 1][l]);
  slot.limit_mask = static_cast<std::uint8_t>(b.mask[k][l]);
  slot.distance = SingularityDistance<S>{b.sd[l], b.dist[k >> 2][l], b.sin5[k >> 1][l]};
  o.index = k;
  o.status = slot.status;
}

template <class S>
std::size_t run(const BatchJob<S>& job, std::uint16_t* fallback) noexcept {
  constexpr int W = Isa<S>::W;
  const BasicArm<S>& arm = *job.arm;
  const Options<S>& opt = *job.options;
  const Constants<S> k = constants(arm, opt);
  std::size_t left = 0;
  for (std::size_t base = 0; base < job.n; base += W) {
    const int count = job.n - base < static_cast<std::size_t>(W) ? static_cast<int>(job.n - base) : W;
    BlockIn<S> in;
    gather(job, base, count, in);
    Block<S> b;
    solveBlock(arm, opt, k, job, in, b);
    using M = typename Isa<S>::M;
    const M solved = ~b.fallback;
    M index{};
    if (job.sink == BatchSink::nearest) index = pickNearest(b, in);
    const unsigned solved_bits = Isa<S>::bits(solved);
    if constexpr (Isa<S>::kTransposes) {
      if ((job.sink == BatchSink::solutions && kSlotWords<S>) || job.sink == BatchSink::arrays) {
        // Every lane at once (a lane left to the single call is overwritten there).
        const bool full = count == Isa<S>::W;
        if (job.sink == BatchSink::solutions) {
          if constexpr (kSlotWords<S>) {
            if (full)
              writeSolutionsBlock<S, true>(b, job.solutions + base, count);
            else
              writeSolutionsBlock<S, false>(b, job.solutions + base, count);
          }
        } else if (full) {
          writeArraysBlock<S, true>(b, job.arrays, base, count);
        } else {
          writeArraysBlock<S, false>(b, job.arrays, base, count);
        }
        for (int l = 0; l < count; ++l)
          if (!(solved_bits >> l & 1u)) fallback[left++] = static_cast<std::uint16_t>(base + static_cast<std::size_t>(l));
        continue;
      }
    }
    for (int l = 0; l < count; ++l) {
      const std::size_t i = base + static_cast<std::size_t>(l);
      if (!(solved_bits >> l & 1u)) {
        fallback[left++] = static_cast<std::uint16_t>(i);
        continue;
      }
      switch (job.sink) {
        case BatchSink::solutions: writeSolutions(b, l, job.solutions[i]); break;
        case BatchSink::arrays: {
          S* q = job.arrays.q + 48 * i;
          for (int s = 0; s < 8; ++s)
            for (int j = 0; j < 6; ++j) q[6 * s + j] = b.q[s][j][l];
          if (job.arrays.status)
            for (int s = 0; s < 8; ++s) job.arrays.status[8 * i + static_cast<std::size_t>(s)] = static_cast<Status>(b.status[s][l]);
          break;
        }
        case BatchSink::nearest:
          writeNearest(b, l, static_cast<int>(index[l]), opt.approximate ? Status::approximate : Status::unreachable, job.nearest[i]);
          break;
      }
    }
  }
  return left;
}

#undef IK6R_BATCH_INLINE

}  // namespace
}  // namespace ik6r::detail::IK6R_BATCH_NS
