#include "ik6r/arm.hpp"

#include <gtest/gtest.h>

#include "ik6r/forward.hpp"
#include "ik6r/paper/protocol.hpp"

namespace ik6r {
namespace {

// Forward kinematics of Brandstoetter, Angerer, Hofbaur (2014), written from the paper's
// equations and nothing of ours, in opw_kinematics' joint convention
// theta = sign * q - offset. Returns the flange (z along the tool axis).
struct Opw {
  double a1, a2, b, c1, c2, c3, c4;
  Joints<double> sign, offset;
};

Pose<double> opwForward(const Opw& p, const Joints<double>& q) {
  double t[6];
  for (int i = 0; i < 6; ++i) t[i] = p.sign[static_cast<std::size_t>(i)] * q[static_cast<std::size_t>(i)] - p.offset[static_cast<std::size_t>(i)];
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::sqrt(p.a2 * p.a2 + p.c3 * p.c3);
  const double cx1 = p.c2 * std::sin(t[1]) + k * std::sin(t[1] + t[2] + psi3) + p.a1;
  const double cy1 = p.b;
  const double cz1 = p.c2 * std::cos(t[1]) + k * std::cos(t[1] + t[2] + psi3);
  const Vec3<double> c0{cx1 * std::cos(t[0]) - cy1 * std::sin(t[0]), cx1 * std::sin(t[0]) + cy1 * std::cos(t[0]), cz1 + p.c1};
  const Mat3<double> r0c = rotZ(t[0]) * rotY(t[1] + t[2]);
  const Mat3<double> rce = rotZ(t[3]) * rotY(t[4]) * rotZ(t[5]);
  const Mat3<double> r = r0c * rce;
  return {r, c0 + p.c4 * r.col(2)};
}

const Opw kKuka{0.025, -0.035, 0, 0.400, 0.315, 0.365, 0.080, {-1, 1, 1, -1, 1, -1}, {0, -kPi<double> / 2, 0, 0, 0, 0}};
const Opw kAbb{0.100, -0.135, 0, 0.615, 0.705, 0.755, 0.085, {1, 1, 1, 1, 1, 1}, {0, 0, -kPi<double> / 2, 0, 0, 0}};

void expectSamePose(const Pose<double>& a, const Pose<double>& b) {
  const PoseError<double> e = poseError(a, b);
  EXPECT_LT(e.position, 1e-14);
  EXPECT_LT(e.rotation, 1e-14);
}

TEST(Arm, KukaPresetMatchesOpwForwardKinematics) {
  const Arm arm = kukaKr6R700<double>();
  paper::Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    expectSamePose(forward(arm, q), opwForward(kKuka, q));
  }
}

TEST(Arm, AbbPresetMatchesOpwForwardKinematics) {
  const Arm arm = abbIrb2400<double>();
  paper::Rng rng(12);
  for (int i = 0; i < 2000; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    expectSamePose(forward(arm, q), opwForward(kAbb, q));
  }
}

TEST(Arm, KukaHomeWristCentreIsWhereTheRobotHasIt) {
  // KR6 R700 sixx home A2 = -90, A3 = +90: wrist centre 0.025 + 0.365 m out, 0.400 + 0.315 + 0.035 m up.
  const Arm arm = kukaKr6R700<double>();
  const Joints<double> home{0, -kPi<double> / 2, kPi<double> / 2, 0, 0, 0};
  const Vec3<double> w = wristPoint(arm, forward(arm, home));
  EXPECT_NEAR(w.x, 0.390, 1e-12);
  EXPECT_NEAR(w.y, 0.0, 1e-12);
  EXPECT_NEAR(w.z, 0.750, 1e-12);
}

TEST(Arm, PaperArmHasTable1GeometryAndRanges) {
  const Arm a = paperArm<double>();
  EXPECT_DOUBLE_EQ(a.d1, 0.081);
  EXPECT_DOUBLE_EQ(a.a1, 0.077);
  EXPECT_DOUBLE_EQ(a.a2, 0.520);
  EXPECT_DOUBLE_EQ(a.a3, 0.066);
  EXPECT_DOUBLE_EQ(a.d4, 0.409);
  EXPECT_DOUBLE_EQ(a.d6, 0.180);
  EXPECT_NEAR(a.lower[0], -kPi<double> / 2, 1e-15);
  EXPECT_NEAR(a.upper[1], kPi<double>, 1e-15);
  EXPECT_DOUBLE_EQ(a.lower[2], 0.0);
  EXPECT_TRUE(a.continuous[5]);
  EXPECT_FALSE(a.continuous[4]);
}

TEST(Arm, FloatCastKeepsGeometry) {
  const Arm d = kukaKr6R700<double>();
  const BasicArm<float> f = d.cast<float>();
  EXPECT_FLOAT_EQ(f.d1, 0.400f);
  EXPECT_FLOAT_EQ(f.a3, 0.035f);
  const Joints<double> q{0.3, -1.2, 0.9, 0.4, -0.7, 2.0};
  Joints<float> qf{};
  for (std::size_t i = 0; i < 6; ++i) qf[i] = static_cast<float>(q[i]);
  const Pose<double> pd = forward(d, q);
  const Pose<float> pf = forward(f, qf);
  EXPECT_NEAR(pf.p.x, pd.p.x, 1e-5);
  EXPECT_NEAR(pf.p.z, pd.p.z, 1e-5);
}

}  // namespace
}  // namespace ik6r
