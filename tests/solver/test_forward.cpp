#include "ik6r/forward.hpp"

#include <gtest/gtest.h>

#include "ik6r/paper/protocol.hpp"

namespace ik6r {
namespace {

// Denavit-Hartenberg chain of the paper's Table 1 (eq. 5), independent of our Figure 5 frames.
Pose<double> dhForward(const Joints<double>& phi) {
  const double pi = kPi<double>;
  const double theta[6] = {phi[0], phi[1] - pi, phi[2] - pi / 2, phi[3], phi[4], phi[5]};
  const double d[6] = {0.081, 0, 0, 0.409, 0, 0.180};
  const double a[6] = {0.077, 0.520, 0.066, 0, 0, 0};
  const double alpha[6] = {-pi / 2, pi, pi / 2, -pi / 2, pi / 2, 0};
  Pose<double> t;
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(theta[i]), st = std::sin(theta[i]), ca = std::cos(alpha[i]), sa = std::sin(alpha[i]);
    const Pose<double> A{Mat3<double>{{{ct, -st * ca, st * sa}, {st, ct * ca, -ct * sa}, {0, sa, ca}}},
                         {a[i] * ct, a[i] * st, d[i]}};
    t = t * A;
  }
  return t;
}

TEST(Forward, MatchesTheDenavitHartenbergTableUpToAConstantToolRotation) {
  const Arm arm = paperArm<double>();
  paper::Rng rng(3);
  Mat3<double> first{};
  for (int n = 0; n < 2000; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    const Pose<double> ours = forward(arm, q);
    const Pose<double> dh = dhForward(q);
    EXPECT_NEAR(ours.p.x, dh.p.x, 1e-14);
    EXPECT_NEAR(ours.p.y, dh.p.y, 1e-14);
    EXPECT_NEAR(ours.p.z, dh.p.z, 1e-14);
    // Frame 6 of the DH convention and of Figure 5 differ by one fixed rotation.
    const Mat3<double> c = transpose(ours.R) * dh.R;
    if (n == 0) first = c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(c.m[i][j], first.m[i][j], 1e-13);
  }
}

TEST(Forward, ZeroPoseIsTheFoldedArmOfFigure5) {
  const Arm arm = paperArm<double>();
  const JointFrames<double> f = forwardFrames(arm, Joints<double>{});
  // Shoulder at (a1, 0, d1); upper arm back by a2; forearm forward by d4, up by a3; tool by d6.
  EXPECT_NEAR(f.frame[2].p.x, 0.077, 1e-15);
  EXPECT_NEAR(f.frame[3].p.x, 0.077 - 0.520, 1e-15);
  EXPECT_NEAR(f.frame[5].p.x, 0.077 - 0.520 + 0.409, 1e-15);
  EXPECT_NEAR(f.frame[5].p.z, 0.081 + 0.066, 1e-15);
  EXPECT_NEAR(f.frame[6].p.x, 0.077 - 0.520 + 0.409 + 0.180, 1e-15);
}

TEST(Forward, FramesEndAtTheClosedFormFlange) {
  const Arm arm = abbIrb2400<double>();
  paper::Rng rng(5);
  for (int n = 0; n < 500; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    const PoseError<double> e = poseError(forwardFrames(arm, q).frame[6], forward(arm, q));
    EXPECT_LT(e.position, 1e-14);
    EXPECT_LT(e.rotation, 1e-14);
    // The wrist point does not move with joints 4..6.
    Joints<double> q2 = q;
    q2[3] += 0.5;
    q2[4] -= 0.3;
    q2[5] += 1.0;
    const Vec3<double> w1 = wristPoint(arm, forward(arm, q)), w2 = wristPoint(arm, forward(arm, q2));
    EXPECT_NEAR(w1.x, w2.x, 1e-14);
    EXPECT_NEAR(w1.z, w2.z, 1e-14);
  }
}

TEST(Forward, FloatAgreesWithDouble) {
  const Arm arm = paperArm<double>();
  const BasicArm<float> armf = arm.cast<float>();
  paper::Rng rng(8);
  for (int n = 0; n < 500; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    Joints<float> qf{};
    for (std::size_t i = 0; i < 6; ++i) qf[i] = static_cast<float>(q[i]);
    const Pose<double> pd = forward(arm, q);
    const Pose<float> pf = forward(armf, qf);
    EXPECT_NEAR(pf.p.x, pd.p.x, 2e-6);
    EXPECT_NEAR(pf.p.y, pd.p.y, 2e-6);
    EXPECT_NEAR(pf.p.z, pd.p.z, 2e-6);
  }
}

}  // namespace
}  // namespace ik6r
