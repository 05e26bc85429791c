// Double precision for a single-precision FPU (ik6r/sp_fpu.hpp): inverse.cpp's equations in
// double with the fixed-point kernels of soft_double.hpp, comparisons on the bits, the
// decisions that need no double taken in float with a margin, and inverse<double> for what is
// left. Every formula below is inverse.cpp's, with the same grouping (its comments explain
// them); where a line differs it says why.
#include "ik6r/sp_fpu.hpp"

#include <cstring>

#include "inverse_common.hpp"
#include "soft_double.hpp"
#include "sp_fpu_internal.hpp"

namespace ik6r {
namespace {

using namespace detail;
namespace sd = detail::soft;

// ---- decisions on doubles without library calls --------------------------------------------
// Integers that order as the (finite) doubles do, -0 equal to +0. A comparison through libgcc
// costs 20 to 30 instructions on the M7; this one 4 to 6.
inline std::int64_t orderKey(double x) noexcept {
  const std::int64_t i = static_cast<std::int64_t>(sd::bitsOf(x));
  return i >= 0 ? i : -(i & 0x7fffffffffffffffll);
}
inline bool lt(double a, double b) noexcept { return orderKey(a) < orderKey(b); }
inline bool le(double a, double b) noexcept { return orderKey(a) <= orderKey(b); }
inline bool positive(double x) noexcept { return static_cast<std::int64_t>(sd::bitsOf(x)) > 0; }  // x > 0
inline bool isZero(double x) noexcept { return (sd::bitsOf(x) << 1) == 0; }
inline bool isFinite(double x) noexcept { return (sd::bitsOf(x) & 0x7ff0000000000000ull) != 0x7ff0000000000000ull; }
inline double neg(double x) noexcept { return sd::fromBits(sd::bitsOf(x) ^ sd::kSign); }
inline double absD(double x) noexcept { return sd::fromBits(sd::bitsOf(x) & ~sd::kSign); }
inline double minD(double a, double b) noexcept { return lt(b, a) ? b : a; }  // std::min
inline double maxD(double a, double b) noexcept { return lt(a, b) ? b : a; }  // std::max
inline bool isOne(double x) noexcept { return sd::bitsOf(x) == 0x3ff0000000000000ull; }
inline bool isMinusOne(double x) noexcept { return sd::bitsOf(x) == 0xbff0000000000000ull; }

// Double to float for a decision (rounded half up on the dropped bits; the library's
// conversion, 20 instructions on the M7, where the result would not be a normal float).
inline float toFloat(double x) noexcept {
  const std::uint64_t u = sd::bitsOf(x);
  const std::uint32_t hi = static_cast<std::uint32_t>(u >> 32), lo = static_cast<std::uint32_t>(u);
  const std::uint32_t e = (hi >> 20) & 0x7ffu;
  if (e - 897u >= 253u) return static_cast<float>(x);
  std::uint32_t f = (hi & 0x80000000u) | ((e - 896u) << 23) | ((hi & 0xfffffu) << 3) | (lo >> 29);
  f += (lo >> 28) & 1u;
  float r;
  std::memcpy(&r, &f, sizeof r);
  return r;
}

constexpr double kPiD = kPi<double>;
constexpr double kTwoPiD = 2.0 * kPi<double>;
constexpr float kPiF = kPi<float>;
constexpr float kTwoPiF = 2.0f * kPi<float>;
// Where a float decision could go the other way from the double one: values within this of a
// bound (rad or m) are decided in double. Float rounding of the values compared is below 2e-6.
constexpr float kMargin = 1e-4f;

// ---- the goal (prepareGoal's checks and results) ----------------------------------------------

// isRotation(R, 1e-6), decided in float where the float figures are clear of the tolerance.
bool rotationOk(const Mat3<double>& R) noexcept {
  float r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = toFloat(R.m[i][j]);
  auto dotc = [&](int a, int b) { return r[0][a] * r[0][b] + r[1][a] * r[1][b] + r[2][a] * r[2][b]; };
  const float e[6] = {dotc(0, 0) - 1.0f, dotc(1, 1) - 1.0f, dotc(2, 2) - 1.0f, dotc(0, 1), dotc(0, 2), dotc(1, 2)};
  // Float error of these: below 5e-7 for a near-orthonormal matrix.
  const float tol = static_cast<float>(Tolerances<double>::rotation);
  bool inside = true, outside = false;
  for (float v : e) {
    const float a = std::fabs(v);
    inside = inside && a <= tol - 5e-7f;
    outside = outside || !(a <= tol + 5e-7f);  // NaN too
  }
  const float det = r[0][0] * (r[1][1] * r[2][2] - r[2][1] * r[1][2]) - r[1][0] * (r[0][1] * r[2][2] - r[2][1] * r[0][2]) +
                    r[2][0] * (r[0][1] * r[1][2] - r[1][1] * r[0][2]);
  if (inside && det > 0.5f) return true;
  if (outside) return false;
  return isRotation(R, Tolerances<double>::rotation);
}

bool plainTool(const Pose<double>& tool) noexcept {
  return isZero(tool.p.x) && isZero(tool.p.y) && isZero(tool.p.z) && isOne(tool.R.m[0][0]) && isOne(tool.R.m[1][1]) &&
         isOne(tool.R.m[2][2]);
}

bool finiteJointsD(const Joints<double>& q) noexcept {
  for (double v : q)
    if (!isFinite(v)) return false;
  return true;
}

// prepareGoal's refusals: a position beyond 1e6 m (or NaN), a matrix that is no rotation.
bool poseAccepted(const Pose<double>& pose) noexcept {
  const double far = 1e6;
  if (!(le(absD(pose.p.x), far) && le(absD(pose.p.y), far) && le(absD(pose.p.z), far))) return false;  // NaN too
  return rotationOk(pose.R);
}

// prepareGoal for a pose that poseAccepted takes.
void prepareGoalSpFpu(const BasicArm<double>& arm, const Pose<double>& pose, Goal<double>& g) noexcept {
  const Pose<double> t06 = plainTool(arm.tool) ? pose : pose * inverse(arm.tool);
  g.m = t06.R.col(0);
  g.n = t06.R.col(1);
  g.o = t06.R.col(2);
  g.p05 = t06.p - arm.d6 * g.m;
  g.shoulder_distance = sd::sqrt(g.p05.x * g.p05.x + g.p05.y * g.p05.y);
}

// ---- per-call constants of the arm (inverse.cpp computes them in elbowAlgebra) ---------------
struct ArmTerms {
  double l35_sq, l35, l_max, l_tri, l_fold, l_min, inv_l35sq;
  double l35_minus_a2, l35_plus_a2, a2sq_minus_l35sq, two_a2;
  double l_max_plus_tol, l_max_minus_tol, l_tri_plus_tol, l_tri_minus_tol;  // reach_tolerance's bounds
};

void armTerms(const BasicArm<double>& arm, const Options<double>& opt, ArmTerms& k) noexcept {
  const double a2 = arm.a2;
  k.l35_sq = arm.d4 * arm.d4 + arm.a3 * arm.a3;
  k.l35 = sd::sqrt(k.l35_sq);
  k.l_max = a2 + k.l35;
  k.l_tri = absD(a2 - k.l35);
  k.l_fold = opt.fold_limit ? sd::sqrt((a2 - arm.d4) * (a2 - arm.d4) + arm.a3 * arm.a3) : 0.0;
  k.l_min = opt.fold_limit ? maxD(k.l_tri, k.l_fold) : k.l_tri;
  k.inv_l35sq = sd::reciprocal(k.l35_sq);
  k.l35_minus_a2 = k.l35 - a2;
  k.l35_plus_a2 = k.l35 + a2;
  k.a2sq_minus_l35sq = a2 * a2 - k.l35_sq;
  k.two_a2 = 2.0 * a2;
  const double tol = opt.reach_tolerance;
  k.l_max_plus_tol = k.l_max + tol;
  k.l_max_minus_tol = k.l_max - tol;
  k.l_tri_plus_tol = k.l_tri + tol;
  k.l_tri_minus_tol = k.l_tri - tol;
}

// ---- subgroup 1 -------------------------------------------------------------------------------
struct ShoulderD {
  double c1, s1;     // front; the back shoulder is (-c1, -s1)
  double phi1[2];
  bool singular;     // held: the wrist point on axis 1
};

void shoulderD(const BasicArm<double>& arm, const Goal<double>& g, const Joints<double>& current, const Options<double>& opt,
               ShoulderD& sh) noexcept {
  if (le(g.shoulder_distance, opt.shoulder_threshold)) {
    // Section 6.4.1: phi1 is undefined on axis 1; keep the current one (the library's cos and
    // sin, as inverse.cpp: a rare pose).
    sh.singular = true;
    sh.phi1[0] = arm.toModel(0, current[0]);
    sh.c1 = std::cos(sh.phi1[0]);
    sh.s1 = std::sin(sh.phi1[0]);
  } else {
    // inverse.cpp divides twice; one reciprocal and two products here (each within an ulp).
    sh.singular = false;
    const double inv = sd::reciprocal(g.shoulder_distance);
    sh.c1 = g.p05.x * inv;
    sh.s1 = g.p05.y * inv;
    sh.phi1[0] = sd::atan2(g.p05.y, g.p05.x);
  }
  sh.phi1[1] = sh.phi1[0] + kPiD;
}

// ---- subgroup 2 -------------------------------------------------------------------------------
enum class Reach : std::uint8_t { exact, stretched, folded_eq64, folded_triangle };

struct ElbowD {
  Reach reach;
  bool singular, past_fold;
  double distance;
  double phi2[2], phi3[2], c23[2], s23[2];
  double c2[2], s2[2];  // cos, sin of phi2 (the implicit variants' 0R3)
  bool reachable() const noexcept { return reach == Reach::exact; }
};

// elbowAlgebra + elbowAngles; `which` is the elbow (0 up, 1 down) or -1 for both.
void elbowD(const BasicArm<double>& arm, const ArmTerms& k, const Goal<double>& g, const ShoulderD& sh, int branch,
            const Options<double>& opt, int which, ElbowD& e) noexcept {
  const double a2 = arm.a2, tol = opt.reach_tolerance;
  double x1, y1 = 0.0;
  if (sh.singular) {
    const double c1 = branch == 0 ? sh.c1 : neg(sh.c1), s1 = branch == 0 ? sh.s1 : neg(sh.s1);
    x1 = g.p05.x * c1 + g.p05.y * s1 - arm.a1;
    y1 = g.p05.y * c1 - g.p05.x * s1;
  } else {
    x1 = (branch == 0 ? g.shoulder_distance : neg(g.shoulder_distance)) - arm.a1;
  }
  const double z1 = g.p05.z - arm.d1;
  // inverse.cpp adds y1 * y1 = 0 between unless the shoulder is held: the same bits.
  const double l25_sq = sh.singular ? x1 * x1 + y1 * y1 + z1 * z1 : x1 * x1 + z1 * z1;
  const double l25 = sd::sqrt(l25_sq);
  const double l13 = sh.singular ? sd::sqrt(x1 * x1 + z1 * z1) : l25;
  e.distance = minD(k.l_max - l25, l25 - k.l_min);
  e.past_fold = opt.fold_limit && lt(l25, k.l_fold) && le(k.l_tri_minus_tol, l25);
  const double beta2 = sd::atan2(z1, x1);
  if (lt(k.l_max_plus_tol, l25))
    e.reach = Reach::stretched;
  else if (lt(l25, k.l_tri_minus_tol))
    e.reach = opt.fold_limit ? Reach::folded_eq64 : Reach::folded_triangle;
  else
    e.reach = Reach::exact;
  e.singular = e.reachable() && le(e.distance, tol) && (le(k.l_max_minus_tol, l25) || le(l25, k.l_tri_plus_tol));
  if (!e.reachable()) {
    // eq. 63-64.
    const bool pos13 = positive(l13);
    const double inv13 = pos13 ? sd::reciprocal(l13) : 0.0;
    const double cb2 = pos13 ? x1 * inv13 : 1.0, sb2 = z1 * inv13;
    const bool eq64 = e.reach == Reach::folded_eq64;
    const double l3 = eq64 ? k.l_fold : k.l35;
    const double num3 = eq64 ? arm.d4 - a2 : arm.d4;
    double cb3 = 1.0, sb3 = 0.0;
    if (positive(l3)) {
      const double inv3 = sd::reciprocal(l3);
      cb3 = num3 * inv3;
      sb3 = arm.a3 * inv3;
    }
    double c = cb3 * cb2 + sb3 * sb2, s = sb3 * cb2 - cb3 * sb2;
    if (e.reach == Reach::folded_triangle) {
      c = neg(c);
      s = neg(s);
    }
    const double beta3 = sd::atan2(arm.a3, num3);
    for (int i = 0; i < 2; ++i) {
      e.c23[i] = c;
      e.s23[i] = s;
      switch (e.reach) {
        case Reach::stretched:
          e.phi2[i] = kPiD - beta2;
          e.phi3[i] = kPiD - beta3;
          e.c2[i] = neg(cb2);
          e.s2[i] = sb2;
          break;
        case Reach::folded_eq64:
          e.phi2[i] = beta3 - beta2;
          e.phi3[i] = 0.0;
          e.c2[i] = c;
          e.s2[i] = s;
          break;
        default:
          e.phi2[i] = kPiD - beta2;
          e.phi3[i] = neg(beta3);
          e.c2[i] = neg(cb2);
          e.s2[i] = sb2;
          break;
      }
    }
    return;
  }
  const double k2n_raw = (k.l35_minus_a2 + l25) * (k.l35_plus_a2 - l25);
  const double a2_l25 = a2 + l25;
  const double k2d_raw = (a2_l25 - k.l35) * (a2_l25 + k.l35);
  const double k2n = positive(k2n_raw) ? k2n_raw : 0.0;
  const double k2d = positive(k2d_raw) ? k2d_raw : 0.0;
  const double root = sd::sqrt(k2n * k2d);
  const double half_alpha2 = positive(k2d) ? sd::atan2(root, k2d) : 0.5 * kPiD;  // atan2(1, 0)
  const double cos_part = k.a2sq_minus_l35sq + l25_sq;
  const double l25_l13 = sh.singular ? l25 * l13 : l25_sq;
  const bool pos = positive(l25_l13);
  const double q = pos ? sd::reciprocal(k.two_a2 * l25_l13) : 0.0;
  const bool clamped = !(positive(k2n_raw) && positive(k2d_raw));
  // The products of cos_part and +-root with x1 and z1 serve both elbows (sign symmetric).
  const double px = cos_part * x1, rz = root * z1, rx = root * x1, pz = cos_part * z1;
  const double alpha2 = half_alpha2 + half_alpha2;
  const double pi_minus_a2 = kPiD - alpha2, pi_plus_a2 = kPiD + alpha2;
  for (int i = 0; i < 2; ++i) {
    if (which >= 0 && i != which) continue;
    const double c2 = pos ? neg((i == 0 ? px - rz : px + rz) * q) : -1.0;
    const double s2 = (i == 0 ? rx + pz : pz - rx) * q;
    const double fx = x1 + a2 * c2, fz = z1 - a2 * s2;
    const double c = arm.d4 * fx + arm.a3 * fz, s = arm.a3 * fx - arm.d4 * fz;
    const bool nonzero = !(isZero(c) && isZero(s));  // c^2 + s^2 > 0 (no arm is 1e-150 m long)
    double inv = k.inv_l35sq;
    if (clamped) {
      const double nrm2 = c * c + s * s;
      inv = positive(nrm2) ? sd::reciprocal(sd::sqrt(nrm2)) : 0.0;
    }
    e.c23[i] = nonzero ? c * inv : 1.0;
    e.s23[i] = s * inv;
    e.c2[i] = c2;
    e.s2[i] = s2;
    e.phi2[i] = (i == 0 ? pi_minus_a2 : pi_plus_a2) - beta2;
    e.phi3[i] = e.phi2[i] - sd::atan2(e.s23[i], e.c23[i]);
  }
}

// ---- subgroup 3 -------------------------------------------------------------------------------
constexpr bool isImplicit(Variant v) noexcept {
  return v == Variant::implicit_1 || v == Variant::implicit_2 || v == Variant::implicit_3;
}
constexpr int variantNumber(Variant v) noexcept {
  return v == Variant::implicit_1 || v == Variant::explicit_1 ? 1 : v == Variant::implicit_2 || v == Variant::explicit_2 ? 2 : 3;
}

// The explicit 3R6 entries of eq. 36 that depend on the shoulder only (front; the back is
// their negative, exactly, since (c1, s1) changes sign).
struct ShoulderRows {
  double um, un, uo, m6y;  // n6y = n.y c1 - n.x s1 only near the wrist singularity (wristAnglesD)
};
void shoulderRows(const Goal<double>& g, const ShoulderD& sh, ShoulderRows& r) noexcept {
  const double c1 = sh.c1, s1 = sh.s1;
  r.um = g.m.x * c1 + g.m.y * s1;
  r.un = g.n.x * c1 + g.n.y * s1;
  r.uo = g.o.x * c1 + g.o.y * s1;
  r.m6y = g.m.y * c1 - g.m.x * s1;
}

struct WristD {
  double m6x, m6y, m6z, n6x, n6y, n6z, o6x;  // n6y, n6z set only where held or near (below)
  double sum5, sin5;
  bool singular;  // held: |sin phi5| at or below wrist_threshold (section 6.4.3)
  bool near;      // nearWrist: |sin phi5| < 1e-3 and robust_wrist
  double phi4, phi5, phi6;
};

// sin5 and the two tests that need n6y, n6z.
inline bool wristTests(const Options<double>& opt, WristD& w) noexcept {
  w.sum5 = w.m6y * w.m6y + w.m6z * w.m6z;
  w.sin5 = sd::sqrt(w.sum5);  // eq. 39
  w.singular = le(w.sin5, opt.wrist_threshold);
  w.near = opt.robust_wrist && lt(w.sum5, 1e-6);
  return w.singular || w.near;
}

void wristMatrixD(const Goal<double>& g, const ShoulderD& sh, const ShoulderRows& rows, int s, const ElbowD& el, int e,
                  const Options<double>& opt, WristD& w) noexcept {
  const double c23 = el.c23[e], s23 = el.s23[e];
  if (isImplicit(opt.variant)) {
    // eq. 34-35: 0R3 = Rot(z, phi1) Rot(y, phi2) Rot(y, -phi3) and 3R6 = 0R3^T 0R6, as the
    // products (their zero and unit entries skipped: adding or multiplying them is exact).
    // inverse.cpp takes the cos and sin of the angles; here they are the subgroups' own.
    const double c1 = s == 0 ? sh.c1 : neg(sh.c1), s1 = s == 0 ? sh.s1 : neg(sh.s1);
    const double c2 = el.c2[e], s2 = el.s2[e];
    const double c3 = c2 * c23 + s2 * s23, s3 = s2 * c23 - c2 * s23;  // phi3 = phi2 - (phi2 - phi3)
    const double a[3][3] = {{c1 * c2, neg(s1), c1 * s2}, {s1 * c2, c1, s1 * s2}, {neg(s2), 0.0, c2}};
    double r03[3][3];
    for (int i = 0; i < 3; ++i) {
      r03[i][0] = a[i][0] * c3 + a[i][2] * s3;
      r03[i][1] = a[i][1];
      r03[i][2] = a[i][0] * neg(s3) + a[i][2] * c3;
    }
    const Mat3<double> r06 = g.R();
    auto r36 = [&](int i, int j) {
      return r03[0][i] * r06.m[0][j] + r03[1][i] * r06.m[1][j] + r03[2][i] * r06.m[2][j];
    };
    w.m6x = r36(0, 0);
    w.m6y = r36(1, 0);
    w.m6z = r36(2, 0);
    w.n6x = r36(0, 1);
    w.o6x = r36(0, 2);
    if (wristTests(opt, w)) {
      w.n6y = r36(1, 1);
      w.n6z = r36(2, 1);
    }
  } else {
    const double um = s == 0 ? rows.um : neg(rows.um);
    const double un = s == 0 ? rows.un : neg(rows.un);
    const double uo = s == 0 ? rows.uo : neg(rows.uo);
    w.m6x = um * c23 - g.m.z * s23;
    w.m6y = s == 0 ? rows.m6y : neg(rows.m6y);
    w.m6z = um * s23 + g.m.z * c23;
    w.n6x = un * c23 - g.n.z * s23;
    w.o6x = uo * c23 - g.o.z * s23;
    if (wristTests(opt, w)) {
      const double c1 = s == 0 ? sh.c1 : neg(sh.c1), s1 = s == 0 ? sh.s1 : neg(sh.s1);
      w.n6y = g.n.y * c1 - g.n.x * s1;
      w.n6z = un * s23 + g.n.z * c23;
    }
  }
}

// wristAlgebra + wristAngles (and the variant-1 pass); phi4_current is arm.toModel(3, current[3]).
void wristAnglesD(const Options<double>& opt, double phi4_current, WristD& w) noexcept {
  const bool near = w.near;
  const int variant = variantNumber(opt.variant);
  // phi6 completing phi4, phi5 (pushPhi6For), near the singularity.
  auto phi6For = [&](double c4, double s4, double c5, double sn5) {
    return sd::atan2(neg(sn5) * w.n6x + c5 * (c4 * w.n6z - s4 * w.n6y), c4 * w.n6y + s4 * w.n6z);
  };
  if (w.singular) {
    // Section 6.4.3: axes 4 and 6 coincide; hold phi4, phi6 takes the rest (eq. 59). The
    // library's cos and sin of the current phi4, as inverse.cpp.
    w.phi4 = phi4_current;
    const bool up = le(0.0, w.m6x);
    w.phi5 = up ? 0.0 : kPiD;
    w.phi6 = phi6For(std::cos(phi4_current), std::sin(phi4_current), up ? 1.0 : -1.0, 0.0);
    return;
  }
  const double inv5 = near || variant == 1 ? sd::reciprocal(w.sin5) : 0.0;
  w.phi5 = sd::atan2(w.sin5, w.m6x);  // eq. 42, 46
  if (variant == 1) {
    // eq. 43-44 divide by sin(phi5); for the orthonormal 3R6 that is |sin phi5| itself.
    w.phi4 = sd::atan2(neg(w.m6y) * inv5, w.m6z * inv5);
    w.phi6 = near ? phi6For(w.m6z * inv5, neg(w.m6y) * inv5, w.m6x, w.sin5)
                  : sd::atan2(neg(w.n6x) * inv5, neg(w.o6x) * inv5);
    return;
  }
  w.phi4 = sd::atan2(neg(w.m6y), w.m6z);  // eq. 45
  if (variant == 3) {
    // eq. 48: acos(m6x) = atan2(sqrt((1 - m6x)(1 + m6x)), m6x), m6x clamped to [-1, 1].
    const double m = lt(w.m6x, -1.0) ? -1.0 : lt(1.0, w.m6x) ? 1.0 : w.m6x;
    w.phi5 = sd::atan2(sd::sqrt((1.0 - m) * (1.0 + m)), m);
  }
  w.phi6 = near ? phi6For(w.m6z * inv5, neg(w.m6y) * inv5, w.m6x, w.sin5) : sd::atan2(neg(w.n6x), neg(w.o6x));  // eq. 47
}

// inverse.cpp's settleCombined: a stretched or folded elbow whose wrist is singular but for the
// elbow's rounding. Such a pose goes to inverse<double> (as inverse_lanes.cpp and the batch
// kernel leave it to the portable path).
bool settles(const ShoulderD& sh, const ElbowD& el, const WristD& w, const Options<double>& opt) noexcept {
  return el.singular && !sh.singular && !w.singular &&
         le(w.m6y * w.m6y, opt.wrist_threshold * opt.wrist_threshold);
}

// ---- joint values (pickJoint<double>, its decisions in float where they are clear) -----------
struct JointTerms {
  double off, dir;
  bool zero_off, unit_dir, minus_dir;
  bool continuous, check;  // check: limits apply
  bool narrow, narrow_clear;
  float lower, upper, current;
  bool current_clear;  // |current| small enough for float decisions around it
};

void jointTerms(const BasicArm<double>& arm, const Joints<double>& current, const Options<double>& opt, JointTerms (&t)[6]) noexcept {
  for (int j = 0; j < 6; ++j) {
    const std::size_t k = static_cast<std::size_t>(j);
    JointTerms& x = t[j];
    x.off = arm.offset[k];
    x.dir = arm.direction[k];
    x.zero_off = isZero(x.off);
    x.unit_dir = isOne(x.dir);
    x.minus_dir = isMinusOne(x.dir);
    x.continuous = arm.continuous[k];
    x.check = opt.check_limits && !x.continuous;
    x.lower = toFloat(arm.lower[k]);
    x.upper = toFloat(arm.upper[k]);
    x.current = toFloat(current[k]);
    x.current_clear = std::fabs(x.current) < 1000.0f;
    const float span = x.upper - x.lower;  // hi - lo < 2 pi, with a margin
    x.narrow = span < kTwoPiF;
    x.narrow_clear = std::fabs(span - kTwoPiF) > kMargin;
  }
}

inline double toJointD(const JointTerms& t, double phi) noexcept {
  const double a = t.zero_off ? phi : phi - t.off;
  return t.unit_dir ? a : t.minus_dir ? neg(a) : t.dir * a;
}

// raw + turn * 2 pi (turn * 2 pi is what inverse.cpp adds: the same double).
inline double addTurns(double raw, int turns) noexcept {
  return turns == 0 ? raw : raw + static_cast<double>(turns) * kTwoPiD;
}

// wrapFast's turn for a (float), or false where it is not clear.
inline bool wrapTurn(float a, int& turn) noexcept {
  const float aa = std::fabs(a);
  if (aa > 3.0f * kPiF - kMargin || std::fabs(aa - kPiF) < kMargin) return false;
  turn = a > kPiF ? -1 : a < -kPiF ? 1 : 0;
  return true;
}

// The robot value of joint j at model angle phi, as pickJoint<double> returns it; true when
// inside the limits.
bool jointValue(const BasicArm<double>& arm, int j, const JointTerms& t, double phi, const Joints<double>& current,
                const Options<double>& opt, double& q) noexcept {
  const double raw = toJointD(t, phi);
  const float rf = toFloat(raw);
  int turn = 0;
  if (t.continuous) {
    if (!t.current_clear || !wrapTurn(rf - t.current, turn)) return pickJoint(arm, j, phi, current[static_cast<std::size_t>(j)], opt, q);
    q = addTurns(raw, turn);  // current + wrapFast(raw - current)
    return true;
  }
  if (!wrapTurn(rf, turn)) return pickJoint(arm, j, phi, current[static_cast<std::size_t>(j)], opt, q);
  if (!t.check) {
    q = addTurns(raw, turn);
    return true;
  }
  if (!t.narrow_clear || !t.current_clear) return pickJoint(arm, j, phi, current[static_cast<std::size_t>(j)], opt, q);
  const float qf = rf + static_cast<float>(turn) * kTwoPiF;
  if (t.narrow && qf >= t.lower + kMargin && qf <= t.upper - kMargin) {
    q = addTurns(raw, turn);
    return true;
  }
  // The candidates q, q - 2 pi, q + 2 pi inside the limits, nearest to the current value.
  int best = 2;  // none
  float best_d = 0.0f;
  for (int c = 0; c < 3; ++c) {
    const int shift = c == 0 ? 0 : c == 1 ? -1 : 1;
    const float v = qf + static_cast<float>(shift) * kTwoPiF;
    if (v < t.lower - kMargin || v > t.upper + kMargin) continue;
    if (v < t.lower + kMargin || v > t.upper - kMargin) return pickJoint(arm, j, phi, current[static_cast<std::size_t>(j)], opt, q);
    const float d = std::fabs(v - t.current);
    if (best != 2 && std::fabs(d - best_d) < kMargin) return pickJoint(arm, j, phi, current[static_cast<std::size_t>(j)], opt, q);
    if (best == 2 || d < best_d) {
      best = shift;
      best_d = d;
    }
  }
  if (best == 2) {
    q = addTurns(raw, turn);  // the wrapped value, outside the limits
    return false;
  }
  q = addTurns(raw, turn + best);
  return true;
}

// pairFlags with the comparisons on the bits.
std::uint16_t pairFlagsD(const Options<double>& opt, double shoulder_distance, const ShoulderD& sh, const ElbowD& el,
                         const WristD& w) noexcept {
  std::uint16_t f = 0;
  if (lt(shoulder_distance, opt.near_shoulder)) f |= kNearShoulderSingularity;
  if (lt(el.distance, opt.near_elbow)) f |= kNearElbowSingularity;
  if (lt(w.sin5, opt.near_wrist)) f |= kNearWristSingularity;
  if (sh.singular) f |= kShoulderSingular;
  if (el.singular) f |= kElbowSingular;
  if (w.singular) f |= kWristSingular;
  if (!el.reachable()) f |= kApproximate;
  if (el.past_fold) f |= kOutsideFoldLimit;
  return f;
}

// Joints 1-3 of a shoulder/elbow pair (shared by its two wrists), then joints 4-6 of each wrist.
struct PairJoints {
  double q[3];
  unsigned mask;
};
void pairJoints(const BasicArm<double>& arm, const JointTerms (&t)[6], const Joints<double>& current, const Options<double>& opt,
                double phi1, double phi2, double phi3, PairJoints& p) noexcept {
  const double phi[3] = {phi1, phi2, phi3};
  p.mask = 0;
  for (int i = 0; i < 3; ++i)
    if (!jointValue(arm, i, t[i], phi[i], current, opt, p.q[i])) p.mask |= 1u << i;
}
void fillSlot(const BasicArm<double>& arm, const JointTerms (&t)[6], const Joints<double>& current, const Options<double>& opt,
              const PairJoints& p, const WristD& w, int flip, double shoulder_distance, const ShoulderD& sh, const ElbowD& el,
              Slot<double>& slot) noexcept {
  const double phi[3] = {flip ? w.phi4 + kPiD : w.phi4, flip ? neg(w.phi5) : w.phi5, flip ? w.phi6 + kPiD : w.phi6};
  unsigned mask = p.mask;
  for (int i = 0; i < 3; ++i) {
    slot.q[static_cast<std::size_t>(i)] = p.q[i];
    if (!jointValue(arm, i + 3, t[i + 3], phi[i], current, opt, slot.q[static_cast<std::size_t>(i + 3)])) mask |= 1u << (i + 3);
  }
  slot.limit_mask = static_cast<std::uint8_t>(mask);
  slot.flags = pairFlagsD(opt, shoulder_distance, sh, el, w);
  slot.distance = SingularityDistance<double>{shoulder_distance, el.distance, w.sin5};
  slot.status = slotStatus(opt, el.reachable(), mask);
}

// nearestInSubgroupOrder's tests (inverse.cpp): the second candidate first when only it is
// inside the limits, or both are alike and it is nearer (eq. 49).
int secondFirstD(bool first_in, bool second_in, double first_d, double second_d) noexcept {
  return (second_in & !first_in) | ((second_in == first_in) & lt(second_d, first_d));
}
// subgroupDistance (inverse.cpp) over joints 4-6; its leading 0 + is exact and left out.
double distance456(const Joints<double>& q, const Joints<double>& current) noexcept {
  return (absD(q[3] - current[3]) + absD(q[4] - current[4])) + absD(q[5] - current[5]);
}
int flipFirstD(const Slot<double>& noflip, const Slot<double>& flip, const Joints<double>& current) noexcept {
  const int r_noflip = rank(noflip.status), r_flip = rank(flip.status);
  return (r_flip < r_noflip) |
         ((r_flip == r_noflip) & lt(distance456(flip.q, current), distance456(noflip.q, current)));
}

// The model angle of joint 4 that a held wrist keeps (inverse.cpp's phi4_current).
double phi4Current(const BasicArm<double>& arm, const Joints<double>& current) noexcept {
  return arm.toModel(3, current[3]);
}

// inverse() for a pose that poseAccepted takes, into `out`; false (with `out` partly written)
// where inverse<double> is to answer (settles). Shoulder by shoulder and pair by pair, so that
// one elbow and one wrist are live at a time (a microcontroller's stack).
__attribute__((noinline)) bool inverseRegular(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                                              const Options<double>& opt, Solutions<double>& out) noexcept {
  Goal<double> g;
  prepareGoalSpFpu(arm, pose, g);
  ShoulderD sh;
  shoulderD(arm, g, current, opt, sh);
  ArmTerms k;
  armTerms(arm, opt, k);
  ShoulderRows rows{};
  if (!isImplicit(opt.variant)) shoulderRows(g, sh, rows);
  JointTerms t[6];
  jointTerms(arm, current, opt, t);
  const double phi4_current = phi4Current(arm, current);
  Status best = Status::unreachable;
  double margin = 0.0;
  for (int s = 0; s < 2; ++s) {
    ElbowD el;
    elbowD(arm, k, g, sh, s, opt, -1, el);
    margin = s == 0 ? el.distance : maxD(margin, el.distance);
    for (int e = 0; e < 2; ++e) {
      WristD w;
      wristMatrixD(g, sh, rows, s, el, e, opt, w);
      if (settles(sh, el, w, opt)) return false;
      wristAnglesD(opt, phi4_current, w);
      PairJoints p;
      pairJoints(arm, t, current, opt, sh.phi1[s], el.phi2[e], el.phi3[e], p);
      for (int f = 0; f < 2; ++f) {
        Slot<double>& slot = out.slot[static_cast<std::size_t>(slotIndex(s, e, f))];
        fillSlot(arm, t, current, opt, p, w, f, g.shoulder_distance, sh, el, slot);
        if (rank(slot.status) < rank(best)) best = slot.status;
      }
    }
  }
  out.workspace_margin = margin;
  out.status = best;
  return true;
}

// BestSoFar (inverse.cpp): exact before approximate before joint-limited, then the least joint
// motion (eq. 49).
struct BestD {
  const Joints<double>& current;
  Nearest<double>& out;
  int rank_ = 4;
  double distance = 0.0;
  bool consider(const Slot<double>& slot, int index) noexcept {
    const int r = rank(slot.status);
    if (r >= 3) return false;
    if (r == 0) {  // exact: the search ends here, whatever the distance
      out.solution = slot;
      out.index = index;
      out.status = slot.status;
      return true;
    }
    const Joints<double>& q = slot.q;  // jointDistance: 0 + |dq1| + ... (the leading 0 + is exact)
    double d = absD(q[0] - current[0]);
    for (std::size_t i = 1; i < 6; ++i) d += absD(q[i] - current[i]);
    if (r < rank_ || (r == rank_ && lt(d, distance))) {
      rank_ = r;
      distance = d;
      out.solution = slot;
      out.index = index;
      out.status = slot.status;
    }
    return false;
  }
};

// nearest() (inverse.cpp) for a pose that poseAccepted takes, into `out`: section 6.2's search,
// shoulder by joint 1, elbow by joints 2-3, wrist by status and joints 4-6, the first exact slot
// ending it. False where inverse<double> is to answer (settles).
__attribute__((noinline)) bool nearestSearch(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                                             const Options<double>& opt, Nearest<double>& out) noexcept {
  Goal<double> g;
  prepareGoalSpFpu(arm, pose, g);
  ShoulderD sh;
  shoulderD(arm, g, current, opt, sh);
  JointTerms t[6];
  jointTerms(arm, current, opt, t);
  double q1[2];
  bool in1[2];
  for (int s = 0; s < 2; ++s) in1[s] = jointValue(arm, 0, t[0], sh.phi1[s], current, opt, q1[s]);
  const int back_first = secondFirstD(in1[0], in1[1], absD(q1[0] - current[0]), absD(q1[1] - current[0]));
  ArmTerms k;
  armTerms(arm, opt, k);
  ShoulderRows rows{};
  if (!isImplicit(opt.variant)) shoulderRows(g, sh, rows);
  const double phi4_current = phi4Current(arm, current);
  out.index = -1;
  BestD pick{current, out};
  for (int i = 0; i < 2; ++i) {
    const int s = i == 0 ? back_first : 1 - back_first;
    ElbowD el;
    elbowD(arm, k, g, sh, s, opt, -1, el);
    PairJoints p[2];
    for (int e = 0; e < 2; ++e) {
      pairJoints(arm, t, current, opt, sh.phi1[s], el.phi2[e], el.phi3[e], p[e]);
      if (!el.reachable()) break;  // one approximation: the elbow's two are the same
    }
    int down_first = 0;
    if (el.reachable()) {
      // subgroupDistance's 0 + |a| + |b| (adding zero first is exact).
      const double d_up = absD(p[0].q[1] - current[1]) + absD(p[0].q[2] - current[2]);
      const double d_down = absD(p[1].q[1] - current[1]) + absD(p[1].q[2] - current[2]);
      down_first = secondFirstD((p[0].mask & 6u) == 0, (p[1].mask & 6u) == 0, d_up, d_down);
    }
    for (int n = 0; n < (el.reachable() ? 2 : 1); ++n) {
      const int e = n == 0 ? down_first : 1 - down_first;
      WristD w;
      wristMatrixD(g, sh, rows, s, el, e, opt, w);
      if (settles(sh, el, w, opt)) return false;
      wristAnglesD(opt, phi4_current, w);
      Slot<double> slot[2] = {Slot<double>(Unfilled{}), Slot<double>(Unfilled{})};
      for (int f = 0; f < 2; ++f) fillSlot(arm, t, current, opt, p[e], w, f, g.shoulder_distance, sh, el, slot[f]);
      const int w0 = flipFirstD(slot[0], slot[1], current);
      if (pick.consider(slot[w0], slotIndex(s, e, w0))) return true;
      if (pick.consider(slot[1 - w0], slotIndex(s, e, 1 - w0))) return true;
    }
  }
  if (out.index < 0) {
    out = Nearest<double>{};
    out.status = opt.approximate ? Status::approximate : Status::unreachable;
  }
  return true;
}

}  // namespace

void detail::inverseSpFpuInto(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                              const Options<double>& opt, Solutions<double>& out) noexcept {
  // Refused poses and seeds, and the rare pose inverse<double> settles: its answer, written
  // over whatever was begun (after inverseRegular's frame is released).
  if (!finiteJointsD(current) || !poseAccepted(pose) || !inverseRegular(arm, pose, current, opt, out))
    detail::inversePortable(arm, pose, current, opt, out);
}

Solutions<double> inverseSpFpu(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                               const Options<double>& opt) noexcept {
  Solutions<double> out{Unfilled{}};
  detail::inverseSpFpuInto(arm, pose, current, opt, out);
  return out;
}

Nearest<double> nearestSpFpu(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                             const Options<double>& opt) noexcept {
  // Refusals first, before any large frame: then nearest<double> answers with its own stack.
  if (!finiteJointsD(current) || !poseAccepted(pose)) return detail::nearestPortable(arm, pose, current, opt);
  Nearest<double> out;
  if (nearestSearch(arm, pose, current, opt, out)) return out;
  return detail::nearestPortable(arm, pose, current, opt);  // settles (rare): after nearestSearch's frame
}

}  // namespace ik6r
