// The single-precision-FPU path (ik6r/sp_fpu.hpp) against inverse<double> and nearest<double>:
// the same statuses, flags and limit masks, joints equal to rounding, the same chosen slot, on
// every preset and variant, inside and outside the workspace, with and without limits; the
// paper protocol's accuracy; and the fixed-point kernels of solver/src/soft_double.hpp
// against extended precision.
#include "ik6r/sp_fpu.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../../solver/src/inverse_common.hpp"
#include "ik6r/batch.hpp"
#include "../../solver/src/soft_double.hpp"
#include "solver_test_util.hpp"

namespace ik6r {
namespace {

namespace sd = detail::soft;

double ulpOf(long double v) {
  const double d = static_cast<double>(fabsl(v));
  return std::nextafter(d, std::numeric_limits<double>::infinity()) - d;
}

// ---- kernels -----------------------------------------------------------------------------

TEST(SoftDouble, Atan2IsFaithfulWithTinyAbsoluteError) {
  paper::Rng rng(3);
  double worst_ulp = 0, worst_abs = 0;
  for (int i = 0; i < 2000000; ++i) {
    double y = rng.uniform(-1, 1), x = rng.uniform(-1, 1);
    switch (i % 5) {
      case 1: y *= 1e-6; break;
      case 2: x = std::ldexp(x, -static_cast<int>(rng.next() % 70)); break;
      case 3: y = x * (1 + 1e-9 * rng.uniform(-1, 1)); break;  // the octant boundary
      case 4: y = std::ldexp(y, 400 - static_cast<int>(rng.next() % 800)); x = std::ldexp(x, 400 - static_cast<int>(rng.next() % 800)); break;
      default: break;
    }
    const long double ref = atan2l(static_cast<long double>(y), static_cast<long double>(x));
    const double r = sd::atan2(y, x);
    const long double err = fabsl(static_cast<long double>(r) - ref);
    worst_abs = std::max(worst_abs, static_cast<double>(err));
    if (fabsl(ref) >= 0.25L) worst_ulp = std::max(worst_ulp, static_cast<double>(err / ulpOf(ref)));
    ASSERT_LE(err, 2.5e-16L) << "atan2(" << y << ", " << x << ")";
  }
  EXPECT_LT(worst_ulp, 1.0);  // faithful where the result is not tiny
  EXPECT_LT(worst_abs, 2.5e-16);
  // Zeros and infinities go to the library, with its signs.
  for (double y : {0.0, -0.0, 1.0, -1.0, double(INFINITY)})
    for (double x : {0.0, -0.0, 2.0, -2.0, -double(INFINITY)}) {
      if (y == 1.0 && x == 2.0) continue;
      EXPECT_EQ(std::signbit(sd::atan2(y, x)), std::signbit(std::atan2(y, x)));
      EXPECT_NEAR(sd::atan2(y, x), std::atan2(y, x), 1e-15);
    }
  EXPECT_TRUE(std::isnan(sd::atan2(NAN, 1.0)));
}

TEST(SoftDouble, SqrtAndReciprocalAreFaithful) {
  paper::Rng rng(5);
  double worst_sqrt = 0, worst_recip = 0;
  for (int i = 0; i < 2000000; ++i) {
    const double a = std::ldexp(rng.uniform(1, 2), static_cast<int>(rng.next() % 2000) - 1000);
    const double s = sd::sqrt(a), r = sd::reciprocal(i % 2 ? a : -a);
    const long double sref = sqrtl(static_cast<long double>(a)), rref = 1.0L / static_cast<long double>(i % 2 ? a : -a);
    worst_sqrt = std::max(worst_sqrt, static_cast<double>(fabsl(s - sref) / ulpOf(sref)));
    worst_recip = std::max(worst_recip, static_cast<double>(fabsl(r - rref) / ulpOf(rref)));
  }
  EXPECT_LT(worst_sqrt, 0.55);
  EXPECT_LT(worst_recip, 0.55);
  EXPECT_EQ(sd::sqrt(4.0), 2.0);
  EXPECT_EQ(sd::sqrt(0.0), 0.0);
  EXPECT_TRUE(std::isnan(sd::sqrt(-1.0)));
  EXPECT_EQ(sd::reciprocal(0.25), 4.0);
  EXPECT_EQ(sd::reciprocal(-0.0), -INFINITY);
}

// ---- the solver --------------------------------------------------------------------------

// Joint values differ by rounding only, and sit in the same turn, unless the value is within
// rounding of a turn boundary (+-pi, or the current value +-pi for a continuous joint: the
// flip of the generating solution sits exactly there), where either side is the answer.
void expectSlotsAgree(const Slot<double>& r, const Slot<double>& d, const Joints<double>& current, int n, int k) {
  ASSERT_EQ(r.status, d.status) << "sample " << n << " slot " << k;
  ASSERT_EQ(r.flags, d.flags) << "sample " << n << " slot " << k;
  ASSERT_EQ(r.limit_mask, d.limit_mask) << "sample " << n << " slot " << k;
  // phi4 and phi6 alone lose digits as 1/|sin phi5| near the wrist singularity.
  const double wrist = 1e-9 + 1e-15 / std::max(d.distance.wrist, 1e-300);
  for (std::size_t j = 0; j < 6; ++j) {
    const double tol = j == 3 || j == 5 ? wrist : 1e-9;
    const double gap = std::fabs(r.q[j] - d.q[j]);
    if (gap <= tol) continue;
    const bool at_boundary = std::fabs(std::fabs(d.q[j] - current[j]) - kPi<double>) < tol ||
                             std::fabs(std::fabs(d.q[j]) - kPi<double>) < tol;
    ASSERT_TRUE(at_boundary && std::fabs(gap - 2 * kPi<double>) <= tol)
        << "sample " << n << " slot " << k << " joint " << j + 1 << ": " << r.q[j] << " vs " << d.q[j];
  }
  ASSERT_NEAR(r.distance.shoulder, d.distance.shoulder, 1e-14);
  ASSERT_NEAR(r.distance.elbow, d.distance.elbow, 1e-14);
  ASSERT_NEAR(r.distance.wrist, d.distance.wrist, 1e-12);
}

struct Case {
  bool limits;
  int seed_mode;  // 0: generating joints, 1: random joints, 2: joint 6 two turns away
  double scale;   // of the position: 1 inside, 1.3 mostly stretched, 0.2 mostly folded
  bool fold;
};
const Case kCases[] = {{false, 0, 1.0, true}, {true, 0, 1.0, true}, {true, 1, 1.0, true}, {true, 2, 1.0, true},
                       {false, 2, 1.0, false}, {true, 1, 1.3, true}, {true, 1, 0.2, true}, {false, 0, 0.2, false}};

void compareOn(const Arm& arm, Variant variant, const Case& c, int samples) {
  Options<double> plain;
  plain.variant = variant;
  plain.check_limits = c.limits;
  plain.fold_limit = c.fold;
  Options<double> sp = plain;
  sp.sp_fpu = true;
  paper::Rng rng(17);
  SCOPED_TRACE(std::string(to_string(variant)) + (c.limits ? " limits" : " no-limits") + " seed mode " +
               std::to_string(c.seed_mode) + " scale " + std::to_string(c.scale) + (c.fold ? " fold" : ""));
  for (int n = 0; n < samples; ++n) {
    Joints<double> q = paper::randomJoints(rng), seed = paper::randomJoints(rng);
    if (c.seed_mode != 1) seed = q;
    if (c.seed_mode == 2) seed[5] += 4 * kPi<double> + 0.3;
    Pose<double> pose = forward(arm, q);
    pose.p = c.scale * pose.p;
    const Solutions<double> r = inverse(arm, pose, seed, sp), d = inverse(arm, pose, seed, plain);
    ASSERT_EQ(r.status, d.status) << "sample " << n;
    ASSERT_NEAR(r.workspace_margin, d.workspace_margin, 1e-14);
    for (int k = 0; k < 8; ++k) expectSlotsAgree(r.slot[static_cast<std::size_t>(k)], d.slot[static_cast<std::size_t>(k)], seed, n, k);
    const Nearest<double> nr = nearest(arm, pose, seed, sp), nd = nearest(arm, pose, seed, plain);
    ASSERT_EQ(nr.status, nd.status) << "sample " << n;
    ASSERT_EQ(nr.index, nd.index) << "sample " << n;
    if (nr.index >= 0) expectSlotsAgree(nr.solution, nd.solution, seed, n, nr.index);
  }
}

class SpFpuAgrees : public ::testing::TestWithParam<int> {};

TEST_P(SpFpuAgrees, WithThePlainDoubleSolve) {
  const Arm arm = test::preset(GetParam());
  const int samples = static_cast<int>(test::sampleCount() / 50);
  for (Variant v : paper::kVariants)
    for (const Case& c : kCases) compareOn(arm, v, c, samples);
}

INSTANTIATE_TEST_SUITE_P(Presets, SpFpuAgrees, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) { return test::presetTestName(i.param); });

// Near each singularity, sp or handed to the plain solve, the caller sees the same slots.
TEST(SpFpuAgrees, NearSingularities) {
  const Arm arm = paperArm<double>();
  Options<double> sp;
  sp.sp_fpu = true;
  const Joints<double> wrist{0.3, 1.2, 1.9, 0.5, 0.0, -0.7}, stretched{0.3, 1.2, 0.0, 0.5, 0.6, -0.7},
      folded{0.3, 1.2, kPi<double>, 0.5, 0.6, -0.7};
  // A stretched or folded elbow with a singular wrist as well (inverse.cpp's settleCombined).
  const Joints<double> stretched_wrist{0.3, 1.2, 0.0, 0.0, 0.0, -0.7}, folded_wrist{0.3, 1.2, kPi<double>, kPi<double>, 0.0, -0.7};
  int n = 0;
  for (double off : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 2e-3}) {
    for (Joints<double> q : {wrist, stretched, folded, stretched_wrist, folded_wrist}) {
      q[q == wrist || q == stretched_wrist || q == folded_wrist ? 4 : 2] += off;
      const Pose<double> pose = forward(arm, q);
      const Solutions<double> a = inverse(arm, pose, q, sp), b = inverse(arm, pose, q);
      for (int k = 0; k < 8; ++k) expectSlotsAgree(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], q, n, k);
      const Nearest<double> na = nearest(arm, pose, q, sp), nb = nearest(arm, pose, q);
      EXPECT_EQ(na.index, nb.index);
      EXPECT_EQ(na.status, nb.status);
      ++n;
    }
  }
  // The wrist point on axis 1: a held shoulder (phi1 := current), and a held wrist (phi5 = 0
  // exactly with the default threshold: phi4 := current), with and without limits.
  Pose<double> on_axis = forward(arm, Joints<double>{0.3, 1.2, 1.9, 0.5, 0.6, -0.7});
  detail::Goal<double> g;
  ASSERT_TRUE(detail::prepareGoal(arm, on_axis, g));
  on_axis.p = on_axis.p - Vec3<double>{g.p05.x, g.p05.y, 0.0};
  const Joints<double> cur{0.1, 1.0, 1.0, 0.2, 0.3, 0.4};
  const Pose<double> held[2] = {on_axis, forward(arm, wrist)};
  for (const Pose<double>& p : held)
    for (bool limits : {false, true}) {
      Options<double> plain;
      plain.check_limits = limits;
      Options<double> o = plain;
      o.sp_fpu = true;
      const Solutions<double> a = inverse(arm, p, cur, o), b = inverse(arm, p, cur, plain);
      int held_slots = 0;
      for (int k = 0; k < 8; ++k) {
        expectSlotsAgree(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], cur, n, k);
        held_slots += (b.slot[static_cast<std::size_t>(k)].flags & (kShoulderSingular | kWristSingular)) != 0;
      }
      EXPECT_GE(held_slots, 2);  // all 8 on axis 1; the generating pair's two at phi5 = 0
      const Nearest<double> na = nearest(arm, p, cur, o), nb = nearest(arm, p, cur, plain);
      EXPECT_EQ(na.index, nb.index);
      EXPECT_EQ(na.status, nb.status);
      ++n;
    }
}

TEST(SpFpuAgrees, RefusalsAndTools) {
  const Arm arm = paperArm<double>();
  Options<double> sp;
  sp.sp_fpu = true;
  const Joints<double> q{0.3, 1.2, 1.9, 0.5, 0.6, -0.7};
  Pose<double> pose = forward(arm, q);
  Joints<double> bad = q;
  bad[2] = NAN;
  EXPECT_EQ(inverse(arm, pose, bad, sp).status, Status::invalid_seed);
  EXPECT_EQ(nearest(arm, pose, bad, sp).status, Status::invalid_seed);
  for (double garbage : {1e-5, double(NAN), double(INFINITY)}) {
    Pose<double> p = pose;
    p.R.m[0][1] += garbage;
    EXPECT_EQ(inverse(arm, p, q, sp).status, inverse(arm, p, q).status);
    EXPECT_EQ(nearest(arm, p, q, sp).status, nearest(arm, p, q).status);
  }
  // Rotations within float rounding of the 1e-6 tolerance: decided in double.
  for (double e : {0.9e-6, 1.0e-6, 1.1e-6, 1.45e-6, 2e-6}) {
    Pose<double> p = pose;
    p.R.m[0][0] += e;
    EXPECT_EQ(inverse(arm, p, q, sp).status, inverse(arm, p, q).status) << e;
  }
  Pose<double> far = pose;
  far.p.x = 2e6;
  EXPECT_EQ(inverse(arm, far, q, sp).status, Status::invalid_pose);
  // A tool: the same slots as the plain solve.
  Arm tooled = arm;
  tooled.tool.p = {0.01, -0.02, 0.05};
  tooled.tool.R = rotX(0.3) * rotY(-0.2);
  const Pose<double> tp = forward(tooled, q);
  const Solutions<double> a = inverse(tooled, tp, q, sp), b = inverse(tooled, tp, q);
  for (int k = 0; k < 8; ++k) expectSlotsAgree(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], q, 0, k);
}

// Joint values at the decisions' edges: a turn boundary (+-pi) and a limit, within float
// rounding, decided in double as inverse<double> decides them.
TEST(SpFpuAgrees, AtTurnAndLimitBoundaries) {
  Arm arm = kukaKr6R700<double>();
  Options<double> sp;
  sp.sp_fpu = true;
  Options<double> plain;
  paper::Rng rng(23);
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    Joints<double> q = test::randomWithinLimits(arm, rng);
    const int j = static_cast<int>(rng.next() % 6);
    const double edges[4] = {arm.lower[static_cast<std::size_t>(j)], arm.upper[static_cast<std::size_t>(j)], kPi<double>, -kPi<double>};
    const double edge = edges[rng.next() % 4];
    q[static_cast<std::size_t>(j)] = edge + rng.uniform(-1e-5, 1e-5) * (i % 3 == 0 ? 1e-4 : 1.0);
    const Pose<double> pose = forward(arm, q);
    const Joints<double> seed = i % 2 ? q : test::randomWithinLimits(arm, rng);
    const Solutions<double> a = inverse(arm, pose, seed, sp), b = inverse(arm, pose, seed, plain);
    for (int k = 0; k < 8; ++k) expectSlotsAgree(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], seed, n, k);
    const Nearest<double> na = nearest(arm, pose, seed, sp), nb = nearest(arm, pose, seed, plain);
    EXPECT_EQ(na.index, nb.index) << i;
    EXPECT_EQ(na.status, nb.status) << i;
    ++n;
  }
}

// The batch API with sp_fpu answers what the single calls do (it takes the portable path).
TEST(SpFpuAgrees, ThroughTheBatchApi) {
  const Arm arm = paperArm<double>();
  Options<double> sp;
  sp.sp_fpu = true;
  paper::Rng rng(29);
  std::vector<Pose<double>> poses(64);
  std::vector<Joints<double>> seeds(64);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    seeds[i] = paper::randomJoints(rng);
    poses[i] = forward(arm, paper::randomJoints(rng));
  }
  std::vector<Solutions<double>> all(poses.size());
  std::vector<Nearest<double>> near(poses.size());
  inverseBatch(arm, poses.data(), seeds.data(), poses.size(), all.data(), sp);
  nearestBatch(arm, poses.data(), seeds.data(), poses.size(), near.data(), sp);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Solutions<double> one = inverse(arm, poses[i], seeds[i], sp);
    for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(all[i].slot[k].q, one.slot[k].q) << i;
    const Nearest<double> n = nearest(arm, poses[i], seeds[i], sp);
    EXPECT_EQ(near[i].index, n.index) << i;
    EXPECT_EQ(near[i].solution.q, n.solution.q) << i;
  }
}

// The paper protocol (section 6.6, m = 10,000 joint vectors) through both double paths. The
// paper's own embedded figures (explicit-2) are mean 3.20e-15 rad and 99th percentile 5.33e-14;
// the single-precision-FPU path is held to mean <= 3e-15 and p99 <= 6e-14 there, and
// to the plain path's accuracy in every variant (the mean is its tail's: one pose near a
// singularity can move it, so within 5%).
TEST(SpFpuAccuracy, PaperProtocol) {
  const Arm arm = paperArm<double>();
  const std::size_t n = 10000;
  for (Variant v : paper::kVariants) {
    double mean[2], p99[2];
    for (int sp = 0; sp < 2; ++sp) {
      Options<double> opt = paper::protocolOptions<double>(v);
      opt.sp_fpu = sp == 1;
      paper::Rng rng(1);
      std::vector<double> max_errors(n);
      paper::Summary<double> s;
      s.max_errors = max_errors.data();
      s.capacity = n;
      for (std::size_t i = 0; i < n; ++i) s.add(paper::evaluate(arm, paper::randomJoints(rng), opt));
      double pct[8];
      paper::percentiles(max_errors.data(), n, pct);
      EXPECT_EQ(s.unsolved, 0u) << to_string(v);
      EXPECT_EQ(s.non_finite, 0u) << to_string(v);
      mean[sp] = s.meanError();
      p99[sp] = pct[6];
    }
    if (v == Variant::explicit_2) {
      EXPECT_LE(mean[1], 3e-15);
      EXPECT_LE(p99[1], 6e-14);
    }
    EXPECT_LE(mean[1], 1.05 * mean[0]) << to_string(v);
    EXPECT_LE(p99[1], 1.25 * p99[0]) << to_string(v);
  }
}

}  // namespace
}  // namespace ik6r
