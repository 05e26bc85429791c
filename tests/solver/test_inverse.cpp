#include "ik6r/inverse.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "ik6r/forward.hpp"
#include "solver_test_util.hpp"

namespace ik6r {
namespace {

using test::residual;

constexpr double kResidual = 1e-9;  // no valid slot, anywhere, may miss the pose by more

Options<double> noLimits() {
  Options<double> o;
  o.check_limits = false;
  return o;
}

// Every ok slot reproduces the pose; returns how many there were.
int expectValidSlotsExact(const Arm& arm, const Pose<double>& pose, const Solutions<double>& s) {
  int ok = 0;
  for (int i = 0; i < 8; ++i) {
    const Slot<double>& slot = s.slot[static_cast<std::size_t>(i)];
    if (!slot.valid()) continue;
    ++ok;
    const PoseError<double> e = residual(arm, slot.q, pose);
    EXPECT_LE(e.position, kResidual) << "slot " << i;
    EXPECT_LE(e.rotation, kResidual) << "slot " << i;
    for (double v : slot.q) EXPECT_TRUE(std::isfinite(v));
  }
  return ok;
}

class RoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(RoundTrip, RandomJointsWithinLimitsComeBack) {
  const Arm arm = test::preset(GetParam());
  const std::size_t n = test::sampleCount();
  paper::Rng rng(1000 + static_cast<std::uint64_t>(GetParam()));
  std::size_t exact_back = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Joints<double> q = test::randomWithinLimits(arm, rng);
    const Pose<double> pose = forward(arm, q);
    const Solutions<double> all = inverse(arm, pose, q);
    ASSERT_EQ(all.status, Status::ok) << "sample " << k;
    // Checking all 8 slots of every sample is slow; a tenth of them is plenty.
    if (k % 10 == 0) expectValidSlotsExact(arm, pose, all);
    const Nearest<double> best = nearest(arm, pose, q);
    ASSERT_EQ(best.status, Status::ok) << "sample " << k;
    const PoseError<double> e = residual(arm, best.solution.q, pose);
    ASSERT_LE(e.position, kResidual) << "sample " << k;
    ASSERT_LE(e.rotation, kResidual) << "sample " << k;
    double worst = 0;
    for (std::size_t i = 0; i < 6; ++i) worst = std::max(worst, std::fabs(best.solution.q[i] - q[i]));
    if (worst < 1e-6) ++exact_back;
  }
  // The generating joints are a candidate with zero motion: nearest must find them except
  // where a singularity makes several joint vectors equally near.
  EXPECT_GE(static_cast<double>(exact_back), 0.999 * static_cast<double>(n));
}

INSTANTIATE_TEST_SUITE_P(Presets, RoundTrip, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) { return test::presetTestName(i.param); });

TEST(Inverse, SlotsFollowTheDocumentedBranchOrder) {
  const Arm arm = paperArm<double>();
  const Joints<double> q{0.2, 1.3, 1.7, 0.4, 0.6, -0.3};
  const Solutions<double> all = inverse(arm, forward(arm, q), q, noLimits());
  EXPECT_EQ(all.validCount(), 8);
  for (int i = 0; i < 8; ++i) {
    const Slot<double>& s = all.slot[static_cast<std::size_t>(i)];
    const Slot<double>& front = all.slot[static_cast<std::size_t>(slotIndex(0, slotElbow(i), slotWrist(i)))];
    if (slotShoulder(i) == 1) {
      EXPECT_NEAR(std::fabs(wrapToPi(s.q[0] - front.q[0])), kPi<double>, 1e-12);
    }
    if (slotWrist(i) == 0) {
      EXPECT_GE(s.q[4], 0.0);  // noflip: phi5 >= 0
    }
    if (slotWrist(i) == 1) {
      EXPECT_LE(s.q[4], 0.0);
    }
  }
  // The generating joints are front / up / noflip here.
  for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(all.slot[0].q[k], q[k], 1e-12);
}

TEST(Inverse, AllVariantsAgree) {
  const Arm arm = paperArm<double>();
  paper::Rng rng(77);
  for (int n = 0; n < 2000; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    const Pose<double> pose = forward(arm, q);
    Options<double> o = noLimits();
    const Solutions<double> ref = inverse(arm, pose, q, o);
    for (Variant v : paper::kVariants) {
      o.variant = v;
      const Solutions<double> s = inverse(arm, pose, q, o);
      for (int i = 0; i < 8; ++i) {
        const auto& a = s.slot[static_cast<std::size_t>(i)];
        const auto& b = ref.slot[static_cast<std::size_t>(i)];
        ASSERT_EQ(a.status, b.status);
        if (b.distance.wrist < 1e-3 || b.distance.elbow < 1e-6) continue;  // ill-conditioned there
        for (std::size_t k = 0; k < 6; ++k) ASSERT_NEAR(wrapToPi(a.q[k] - b.q[k]), 0.0, 1e-9) << to_string(v);
      }
    }
  }
}

// ---- singularities, exact and at offsets 1e-12 .. 1e-4, alone and combined ----------------

constexpr double kOffsets[] = {0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4};

// Joints whose wrist point lies on axis 1 (shoulder singularity) for a given phi2 (paper arm,
// direction 1, offset 0: q = phi).
Joints<double> shoulderSingular(const Arm& a, double q2, double q4, double q5, double q6) {
  const double l35 = std::sqrt(a.d4 * a.d4 + a.a3 * a.a3);
  const double beta3 = std::atan2(a.a3, a.d4);
  const double phi23 = beta3 - std::acos(-(a.a1 - a.a2 * std::cos(q2)) / l35);
  return {0.0, q2, q2 - phi23, q4, q5, q6};
}

Joints<double> stretched(const Arm& a, double q2, double q4, double q5, double q6) {
  return {0.4, q2, kPi<double> - std::atan2(a.a3, a.d4), q4, q5, q6};
}

void expectSolvedAt(const Arm& arm, const Joints<double>& q, const Joints<double>& seed, std::uint16_t flag_if_exact,
                    bool exact) {
  const Pose<double> pose = forward(arm, q);
  const Solutions<double> all = inverse(arm, pose, seed, noLimits());
  EXPECT_GE(expectValidSlotsExact(arm, pose, all), 1);
  const Nearest<double> best = nearest(arm, pose, seed, noLimits());
  ASSERT_EQ(best.status, Status::ok);
  const PoseError<double> e = residual(arm, best.solution.q, pose);
  EXPECT_LE(e.position, kResidual);
  EXPECT_LE(e.rotation, kResidual);
  if (exact) {
    EXPECT_TRUE(best.solution.flags & flag_if_exact) << "flags " << best.solution.flags;
  }
}

TEST(Singular, WristExactAndNearby) {
  const Arm arm = paperArm<double>();
  for (double d : kOffsets) {
    const Joints<double> q{0.3, 1.4, 1.2, 0.7, d, -0.5};
    Joints<double> seed = q;
    seed[3] = -0.9;  // the held phi4 must come from the seed at the exact singularity
    expectSolvedAt(arm, q, seed, kWristSingular, d == 0.0);
    if (d == 0.0) {
      const Nearest<double> best = nearest(arm, forward(arm, q), seed, noLimits());
      EXPECT_NEAR(best.solution.q[3], -0.9, 1e-12);                      // eq. 59: phi4 held
      EXPECT_NEAR(wrapToPi(best.solution.q[3] + best.solution.q[5]), wrapToPi(0.7 - 0.5), 1e-12);  // sum kept
    }
  }
}

// Every variant holds the wrist the same way: variant 1 solves its wrists in two batches, and
// a held wrist's phi6, pushed into the first, must be taken before the second reuses its place.
// On both double paths (sp_fpu: the one for a single-precision FPU).
TEST(Singular, HeldWristInEveryVariantReproducesThePose) {
  const Arm arm = paperArm<double>();
  for (const bool sp_fpu : {false, true})
    for (const Variant v : kVariants)
      for (const double q5 : {0.0, kPi<double>})
        for (const double q4 : {0.7, -2.1}) {
          const Joints<double> q{0.3, 1.4, 1.2, q4, q5, -0.5};
          Options<double> o = noLimits();
          o.variant = v;
          o.sp_fpu = sp_fpu;
          const Pose<double> pose = forward(arm, q);
          SCOPED_TRACE(std::string(to_string(v)) + (sp_fpu ? " sp_fpu" : "") + " q4 " + std::to_string(q4) +
                       " q5 " + std::to_string(q5));
          EXPECT_EQ(expectValidSlotsExact(arm, pose, inverse(arm, pose, q, o)), 8);
          const Nearest<double> best = nearest(arm, pose, q, o);
          ASSERT_EQ(best.status, Status::ok);
          EXPECT_LE(residual(arm, best.solution.q, pose).rotation, kResidual);
        }
}

TEST(Singular, WristAtPhi5EqualsPiUsesTheDifference) {
  const Arm arm = paperArm<double>();
  const Joints<double> q{0.3, 1.4, 1.2, 0.7, kPi<double>, -0.5};
  const Pose<double> pose = forward(arm, q);
  const Solutions<double> all = inverse(arm, pose, q, noLimits());
  EXPECT_GE(expectValidSlotsExact(arm, pose, all), 1);
}

TEST(Singular, ShoulderExactAndNearby) {
  const Arm arm = paperArm<double>();
  for (double d : kOffsets) {
    Joints<double> q = shoulderSingular(arm, 1.0, 0.4, 0.8, 0.2);
    q[1] += d;  // moves the wrist point off axis 1 by about d * 0.5 m
    Joints<double> seed = q;
    seed[0] = 0.3;
    expectSolvedAt(arm, q, seed, kShoulderSingular, d == 0.0);
  }
}

TEST(Singular, ElbowStretchedExactAndNearby) {
  const Arm arm = paperArm<double>();
  for (double d : kOffsets) {
    Joints<double> q = stretched(arm, 1.2, 0.3, 0.9, 0.1);
    q[2] -= d;
    expectSolvedAt(arm, q, q, kElbowSingular, d == 0.0);
  }
}

TEST(Singular, Combinations) {
  const Arm arm = paperArm<double>();
  for (double d : kOffsets) {
    Joints<double> a = stretched(arm, 1.2, 0.3, d, 0.1);  // elbow + wrist
    expectSolvedAt(arm, a, a, kElbowSingular | kWristSingular, false);
    Joints<double> b = shoulderSingular(arm, 1.0, 0.4, d, 0.2);  // shoulder + wrist
    expectSolvedAt(arm, b, b, kShoulderSingular, false);
  }
  // All three at once: wrist point on axis 1 is incompatible with a stretched paper arm, so
  // take the shoulder and wrist exactly and check the residual only.
  const Joints<double> c = shoulderSingular(arm, 1.0, 0.0, 0.0, 0.0);
  expectSolvedAt(arm, c, c, kShoulderSingular | kWristSingular, true);
}

// A singular elbow (stretched, or folded onto the triangle with and without the fold limit)
// with a singular wrist (phi5 = 0 or pi), exactly and at offsets within both thresholds: the
// elbow's rounding reaches the wrist as a phi5 of about 1e-8, which used to miss the wrist
// threshold (1e-10), so joint 4 was not held at the seed. Every such case now holds it, flags
// both singularities, and still reaches the pose; inverse(), nearest() and the pick from the
// 8 slots agree.
TEST(Singular, CombinedElbowAndWristHoldJoint4) {
  const Arm arm = paperArm<double>();
  const double beta3 = std::atan2(arm.a3, arm.d4);
  int cases = 0;
  for (bool fold_limit : {false, true})
    for (int elbow = 0; elbow < 2; ++elbow)  // 0 stretched, 1 folded
      for (double phi5 : {0.0, kPi<double>})
        for (double de : {0.0, 1e-12, 1e-9, 1e-7})      // off the elbow bound (within its tolerance)
          for (double dw : {0.0, 1e-12, 3e-11})         // off the wrist singularity (within its threshold)
            for (double q2 : {1.2, 0.4, 2.6}) {
              const Joints<double> q{0.4, q2, (elbow == 0 ? kPi<double> - beta3 : -beta3) - de, 0.3, phi5 + dw, 0.1};
              Joints<double> seed = q;
              seed[3] = -0.9;  // the held joint 4 must come from the seed
              Options<double> o = noLimits();
              o.fold_limit = fold_limit;
              const Pose<double> pose = forward(arm, q);
              const Nearest<double> best = nearest(arm, pose, seed, o);
              SCOPED_TRACE(::testing::Message() << "fold_limit " << fold_limit << " elbow " << elbow << " phi5 " << phi5
                                                << " de " << de << " dw " << dw << " q2 " << q2);
              ASSERT_EQ(best.status, Status::ok);
              ASSERT_TRUE(best.solution.flags & kElbowSingular) << "flags " << best.solution.flags;
              ++cases;
              EXPECT_TRUE(best.solution.flags & kWristSingular) << "flags " << best.solution.flags;
              EXPECT_NEAR(best.solution.q[3], -0.9, 1e-12);  // eq. 59: phi4 held
              const PoseError<double> e = residual(arm, best.solution.q, pose);
              EXPECT_LE(e.position, kResidual);
              EXPECT_LE(e.rotation, kResidual);
              const Solutions<double> all = inverse(arm, pose, seed, o);
              const Nearest<double> picked = nearest(all, seed, o);
              EXPECT_EQ(picked.index, best.index);
              for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(picked.solution.q[j], best.solution.q[j]);
              // Every slot of a singular elbow and a singular wrist holds joint 4 (flip: + pi).
              for (int k = 0; k < 8; ++k) {
                const Slot<double>& slot = all.slot[static_cast<std::size_t>(k)];
                if (!(slot.flags & kElbowSingular) || !(slot.flags & kWristSingular)) continue;
                EXPECT_NEAR(wrapToPi(slot.q[3] - (slotWrist(k) ? -0.9 + kPi<double> : -0.9)), 0.0, 1e-12) << "slot " << k;
                const PoseError<double> es = residual(arm, slot.q, pose);
                EXPECT_LE(es.position, kResidual) << "slot " << k;
                EXPECT_LE(es.rotation, kResidual) << "slot " << k;
              }
            }
  EXPECT_EQ(cases, 2 * 2 * 2 * 4 * 3 * 3);
}

TEST(Singular, NearFlagsCarryDistances) {
  const Arm arm = paperArm<double>();
  const Joints<double> q{0.3, 1.4, 1.2, 0.7, 0.05, -0.5};
  const Solutions<double> all = inverse(arm, forward(arm, q), q, noLimits());
  EXPECT_TRUE(all.slot[0].flags & kNearWristSingularity);
  EXPECT_NEAR(all.slot[0].distance.wrist, std::sin(0.05), 1e-12);
  EXPECT_GT(all.slot[0].distance.shoulder, 0.0);
}

// ---- workspace, limits, joint turns ---------------------------------------------------------

TEST(Workspace, OutsideGivesTheApproximationOfEq63) {
  const Arm arm = paperArm<double>();
  Pose<double> pose;
  pose.R = rotY(kPi<double> / 2);
  pose.p = {1.6, 0.3, 0.5};
  const Solutions<double> all = inverse(arm, pose);
  EXPECT_EQ(all.status, Status::approximate);
  EXPECT_LT(all.workspace_margin, 0.0);
  for (const auto& s : all.slot) EXPECT_TRUE(s.status == Status::approximate && (s.flags & kApproximate));
  const Nearest<double> best = nearest(arm, pose, Joints<double>{});
  ASSERT_EQ(best.status, Status::approximate);
  // The stretched arm points from joint 2 at the target wrist point.
  const JointFrames<double> f = forwardFrames(arm, best.solution.q);
  const Vec3<double> target = wristPoint(arm, pose);
  const Vec3<double> a = f.frame[5].p - f.frame[2].p, b = target - f.frame[2].p;
  const Vec3<double> c = cross(a, b);
  EXPECT_LT(std::sqrt(dot(c, c)) / (std::sqrt(dot(a, a)) * std::sqrt(dot(b, b))), 1e-12);
  EXPECT_NEAR(std::sqrt(dot(a, a)), arm.a2 + std::sqrt(arm.d4 * arm.d4 + arm.a3 * arm.a3), 1e-12);
}

TEST(Workspace, TooCloseGivesTheFoldedApproximationOfEq64) {
  const Arm arm = paperArm<double>();
  // A wrist point right at joint 2.
  Pose<double> pose;
  pose.R = Mat3<double>::identity();
  pose.p = {arm.a1 + arm.d6 + 0.01, 0.0, arm.d1};
  const Nearest<double> best = nearest(arm, pose, Joints<double>{});
  EXPECT_EQ(best.status, Status::approximate);
  EXPECT_NEAR(best.solution.q[2], 0.0, 1e-12);
}

TEST(Workspace, ApproximationCanBeSwitchedOff) {
  const Arm arm = paperArm<double>();
  Pose<double> pose;
  pose.p = {3.0, 0.0, 0.0};
  Options<double> o;
  o.approximate = false;
  const Solutions<double> all = inverse(arm, pose, o);
  EXPECT_EQ(all.status, Status::unreachable);
  EXPECT_EQ(nearest(arm, pose, Joints<double>{}, o).index, -1);
}

TEST(Limits, SlotOutsideLimitsSaysWhichJoint) {
  const Arm arm = paperArm<double>();
  const Joints<double> q{1.8, 1.4, 1.2, 0.7, 0.6, -0.5};  // q1 beyond +90 deg
  const Pose<double> pose = forward(arm, q);
  const Solutions<double> all = inverse(arm, pose, q);
  const Slot<double>& s = all.slot[0];
  EXPECT_EQ(s.status, Status::joint_limit);
  EXPECT_TRUE(s.limit_mask & 1u);
  const Nearest<double> best = nearest(arm, pose, q);
  if (best.status == Status::ok) {
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_GE(best.solution.q[i], arm.lower[i] - 1e-9);
      EXPECT_LE(best.solution.q[i], arm.upper[i] + 1e-9);
    }
  } else {
    EXPECT_EQ(best.status, Status::joint_limit);
  }
}

TEST(Limits, ContinuousJointStaysOnTheCurrentTurn) {
  const Arm arm = paperArm<double>();
  Joints<double> q{0.2, 1.3, 1.7, 0.4, 0.6, 10.0};
  const Pose<double> pose = forward(arm, q);
  const Nearest<double> best = nearest(arm, pose, q);
  ASSERT_EQ(best.status, Status::ok);
  EXPECT_NEAR(best.solution.q[5], 10.0, 1e-9);
}

TEST(Limits, JointRangeBeyondOneTurnPicksTheNearTurn) {
  const Arm arm = kukaKr6R700<double>();  // A6 +-350 deg
  const Joints<double> q{0.2, -1.3, 1.5, 0.4, 0.6, 5.5};
  Joints<double> seed = q;
  seed[5] = 5.0;
  const Nearest<double> best = nearest(arm, forward(arm, q), seed);
  ASSERT_EQ(best.status, Status::ok);
  EXPECT_NEAR(best.solution.q[5], 5.5, 1e-9);
}

TEST(Nearest, AgreesWithExhaustiveSearchOnRandomSeeds) {
  const Arm arm = paperArm<double>();
  paper::Rng rng(99);
  int same = 0, total = 0;
  for (int n = 0; n < 5000; ++n) {
    const Joints<double> q = test::randomWithinLimits(arm, rng);
    const Joints<double> seed = test::randomWithinLimits(arm, rng);
    const Pose<double> pose = forward(arm, q);
    const Nearest<double> pruned = nearest(arm, pose, seed);
    const Nearest<double> full = nearestOf(inverse(arm, pose, seed), seed);
    ASSERT_EQ(pruned.status, full.status);
    ++total;
    if (pruned.index == full.index) ++same;
    // Pruning never returns a worse-ranked answer, and never one that misses the pose.
    const PoseError<double> e = residual(arm, pruned.solution.q, pose);
    EXPECT_LE(e.position, kResidual);
    EXPECT_GE(jointDistance(pruned.solution.q, seed) + 1e-12, jointDistance(full.solution.q, seed));
  }
  // Section 6.2 assumes subgroup-wise minima give the overall minimum; it nearly always holds.
  EXPECT_GE(same, total * 9 / 10);
}

// ---- float ------------------------------------------------------------------------------

// nearest(solutions, current) picks from 8 slots already solved and returns what the pruned
// nearest(arm, pose, current) returns, bit for bit (joints, status, flags, index), on both
// paths (SIMD lanes and the portable one), limits on and off, at singular and unreachable
// poses too: a caller that needs all 8 slots and the chosen one solves once.
template <class S>
void expectNearestFromSlotsIsNearest(const Arm& arm_d) {
  const BasicArm<S> arm = arm_d.cast<S>();
  paper::Rng rng(7);
  int compared = 0;
  for (int n = 0; n < 4000; ++n) {
    Joints<S> q = test::randomWithinLimits(arm, rng);
    if (n % 7 == 1) q[4] = S(0);                       // wrist singular
    if (n % 7 == 2) q[4] = S(1e-7);                    // near it
    const Joints<S> seed = test::randomWithinLimits(arm, rng);
    Pose<S> pose = forward(arm, q);
    if (n % 7 == 3) pose.p = S(3) * pose.p;            // outside the workspace
    for (const bool simd : {true, false})
      for (const bool limits : {true, false}) {
        Options<S> o;
        o.simd = simd;
        o.check_limits = limits;
        const Nearest<S> pruned = nearest(arm, pose, seed, o);
        const Solutions<S> all = inverse(arm, pose, seed, o);
        const Nearest<S> picked = nearest(all, seed, o);
        ASSERT_EQ(picked.index, pruned.index) << n << " simd " << simd << " limits " << limits;
        ASSERT_EQ(picked.status, pruned.status) << n;
        ASSERT_EQ(picked.solution.flags, pruned.solution.flags) << n;
        for (std::size_t i = 0; i < 6; ++i) ASSERT_EQ(picked.solution.q[i], pruned.solution.q[i]) << n << " joint " << i;
        if (picked.index >= 0) {
          for (std::size_t i = 0; i < 6; ++i)
            ASSERT_EQ(all.slot[static_cast<std::size_t>(picked.index)].q[i], picked.solution.q[i]);
        }
        ++compared;
      }
  }
  EXPECT_EQ(compared, 16000);
}

TEST(Nearest, FromSolvedSlotsEqualsThePrunedSearch) {
  expectNearestFromSlotsIsNearest<double>(paperArm<double>());
  expectNearestFromSlotsIsNearest<double>(kukaKr6R700<double>());
  expectNearestFromSlotsIsNearest<float>(paperArm<double>());
  Joints<double> bad{};
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(nearest(inverse(paperArm<double>(), forward(paperArm<double>(), Joints<double>{}), Joints<double>{}), bad).status,
            Status::invalid_seed);
}

TEST(Float, RoundTripWithinFloatTolerances) {
  const BasicArm<float> arm = paperArm<float>();
  paper::Rng rng(5);
  double sum = 0;
  int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Joints<double> qd = test::randomWithinLimits(paperArm<double>(), rng);
    Joints<float> q{};
    for (std::size_t i = 0; i < 6; ++i) q[i] = static_cast<float>(qd[i]);
    const Pose<float> pose = forward(arm, q);
    const Nearest<float> best = nearest(arm, pose, q);
    ASSERT_TRUE(best.status == Status::ok || best.status == Status::joint_limit) << k;
    const PoseError<float> e = poseError(forward(arm, best.solution.q), pose);
    EXPECT_LE(e.position, 1e-4f);
    EXPECT_LE(e.rotation, 1e-3f);
    for (std::size_t i = 0; i < 6; ++i) sum += std::fabs(static_cast<double>(wrapToPi(best.solution.q[i] - q[i])));
  }
  EXPECT_LT(sum / (6.0 * n), 1e-5);
}

// ---- inverse() skips zeroing its result: every field must still be written ----------------

// The result built over storage filled with one byte pattern and then another: a field the
// solver leaves unwritten keeps the pattern, so the two differ there.
template <class T, class Solve>
void expectSameOverBothPatterns(Solve solve, const T*& a_out, const T*& b_out) {
  alignas(T) static unsigned char a[sizeof(T)], b[sizeof(T)];
  std::memset(a, 0xA5, sizeof a);
  std::memset(b, 0x5A, sizeof b);
  a_out = new (a) T(solve());  // C++17: the call's result is built in place
  b_out = new (b) T(solve());
}

template <class S>
void expectSlotFieldsEqual(const Slot<S>& a, const Slot<S>& b, const char* what) {
  EXPECT_EQ(std::memcmp(&a.q, &b.q, sizeof a.q), 0) << what;
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.flags, b.flags) << what;
  EXPECT_EQ(a.limit_mask, b.limit_mask) << what;
  EXPECT_EQ(std::memcmp(&a.distance, &b.distance, sizeof a.distance), 0) << what;
}

template <class S>
void expectEveryFieldWritten(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& seed, const Options<S>& opt) {
  const Solutions<S>* a = nullptr;
  const Solutions<S>* b = nullptr;
  expectSameOverBothPatterns<Solutions<S>>([&] { return inverse(arm, pose, seed, opt); }, a, b);
  for (int k = 0; k < 8; ++k) expectSlotFieldsEqual(a->slot[static_cast<std::size_t>(k)], b->slot[static_cast<std::size_t>(k)], "inverse");
  EXPECT_EQ(a->status, b->status);
  EXPECT_EQ(std::memcmp(&a->workspace_margin, &b->workspace_margin, sizeof(S)), 0);
  const Nearest<S>* na = nullptr;
  const Nearest<S>* nb = nullptr;
  expectSameOverBothPatterns<Nearest<S>>([&] { return nearest(arm, pose, seed, opt); }, na, nb);
  expectSlotFieldsEqual(na->solution, nb->solution, "nearest");
  EXPECT_EQ(na->index, nb->index);
  EXPECT_EQ(na->status, nb->status);
}

template <class S>
void everyFieldWrittenOver(const BasicArm<S>& arm) {
  paper::Rng rng(77);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (Variant v : paper::kVariants)
    for (int flags = 0; flags < 4; ++flags) {
      Options<S> opt;
      opt.variant = v;
      opt.simd = (flags & 1) != 0;
      opt.check_limits = (flags & 2) != 0;
      for (int i = 0; i < 300; ++i) {
        Joints<S> q{};
        for (std::size_t k = 0; k < 6; ++k) q[k] = static_cast<S>(rng.uniform(-kPi<double>, kPi<double>));
        if (i % 10 == 1) q[4] = S(0);                // wrist singular
        if (i % 10 == 2) q[1] = q[2] = S(0);         // the elbow near its fold or stretch
        Pose<S> pose = forward(arm, q);
        if (i % 10 == 3) pose.p = S(1.3) * pose.p;   // outside: the approximation
        if (i % 10 == 4) pose.p = S(0.2) * pose.p;   // folded
        if (i % 10 == 5) pose.p.x = pose.p.y = S(0);  // on axis 1: phi1 held
        if (i % 10 == 6) pose.p.z = nan;              // invalid pose
        Joints<S> seed = q;
        if (i % 10 == 7) seed[2] = nan;               // invalid seed
        if (i % 10 == 8) seed[5] += S(4) * kPi<S>;    // joint 6 two turns away
        expectEveryFieldWritten(arm, pose, seed, opt);
      }
    }
}

TEST(Inverse, WritesEveryFieldOfItsResult) {
  for (int p = 0; p < 3; ++p) {
    SCOPED_TRACE(test::presetLabel(p));
    everyFieldWrittenOver(test::preset(p));
    everyFieldWrittenOver(test::preset(p).cast<float>());
  }
}

// ---- bad input: a status, never a crash --------------------------------------------------

TEST(BadInput, NonFinitePoseOrSeed) {
  const Arm arm = paperArm<double>();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Pose<double> pose = forward(arm, Joints<double>{0.1, 1.0, 1.0, 0, 0.5, 0});
  Pose<double> p1 = pose;
  p1.p.x = nan;
  Pose<double> p2 = pose;
  p2.R.m[1][2] = inf;
  EXPECT_EQ(inverse(arm, p1).status, Status::invalid_pose);
  EXPECT_EQ(inverse(arm, p2).status, Status::invalid_pose);
  EXPECT_EQ(nearest(arm, p1, Joints<double>{}).status, Status::invalid_pose);
  Joints<double> seed{};
  seed[3] = nan;
  EXPECT_EQ(inverse(arm, pose, seed).status, Status::invalid_seed);
  EXPECT_EQ(nearest(arm, pose, seed).status, Status::invalid_seed);
  EXPECT_EQ(nearest(arm, pose, seed).index, -1);
}

TEST(BadInput, NonOrthonormalOrMirroredRotation) {
  const Arm arm = paperArm<double>();
  Pose<double> pose = forward(arm, Joints<double>{0.1, 1.0, 1.0, 0, 0.5, 0});
  Pose<double> scaled = pose;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scaled.R.m[i][j] *= 2;
  Pose<double> mirrored = pose;
  for (int i = 0; i < 3; ++i) mirrored.R.m[i][2] = -mirrored.R.m[i][2];
  Pose<double> sheared = pose;
  sheared.R.m[0][1] += 0.1;
  for (const Pose<double>* p : {&scaled, &mirrored, &sheared}) {
    EXPECT_EQ(inverse(arm, *p).status, Status::invalid_pose);
    EXPECT_EQ(nearest(arm, *p, Joints<double>{}).status, Status::invalid_pose);
  }
}

TEST(BadInput, HugePositions) {
  const Arm arm = paperArm<double>();
  Pose<double> pose;
  pose.p = {1e300, -1e300, 1e300};
  EXPECT_EQ(inverse(arm, pose).status, Status::invalid_pose);  // squares would overflow
  pose.p = {1e5, -1e5, 1e5};
  const Solutions<double> all = inverse(arm, pose);
  EXPECT_EQ(all.status, Status::approximate);
  for (const auto& s : all.slot)
    for (double v : s.q) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace ik6r
