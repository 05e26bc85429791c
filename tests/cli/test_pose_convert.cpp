#include "ik6r/wire/pose_convert.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ik6r/forward.hpp"
#include "ik6r/jacobian.hpp"
#include "ik6r/paper/protocol.hpp"

namespace ik6r::server {
namespace {

void expectSameRotation(const Mat3<double>& a, const Mat3<double>& b, double tol = 1e-12) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a.m[i][j], b.m[i][j], tol);
}

TEST(PoseConvert, QuaternionRoundTripAndConvention) {
  // 90 degrees about y, xyzw: (0, sin 45, 0, cos 45).
  const Mat3<double> r = toRotation(Quaternion{0, std::sqrt(0.5), 0, std::sqrt(0.5)});
  expectSameRotation(r, rotY(kPi<double> / 2));
  paper::Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Mat3<double> m = rotZ(rng.uniform(-3, 3)) * rotY(rng.uniform(-3, 3)) * rotX(rng.uniform(-3, 3));
    const Quaternion q = toQuaternion(m);
    EXPECT_GE(q.w, 0.0);
    expectSameRotation(toRotation(q), m);
  }
}

TEST(PoseConvert, RpyIsFixedAxesXYZ) {
  const Rpy rpy{0.3, -0.4, 1.1};
  expectSameRotation(toRotation(rpy), rotZ(1.1) * rotY(-0.4) * rotX(0.3));
  const Rpy back = toRpy(toRotation(rpy));
  EXPECT_NEAR(back.roll, 0.3, 1e-12);
  EXPECT_NEAR(back.pitch, -0.4, 1e-12);
  EXPECT_NEAR(back.yaw, 1.1, 1e-12);
  // Gimbal lock still reproduces the rotation.
  const Mat3<double> lock = toRotation(Rpy{0.2, kPi<double> / 2, 0.5});
  expectSameRotation(toRotation(toRpy(lock)), lock, 1e-9);
}

TEST(PoseConvert, ChecksNameTheProblem) {
  EXPECT_TRUE(checkQuaternion({0, 0, 0, 1}).ok());
  EXPECT_NE(checkQuaternion({0, 0, 0, 2}).message.find("norm 2"), std::string::npos);
  EXPECT_NE(checkQuaternion({0, 0, 0, 0}).message.find("norm 0"), std::string::npos);
  EXPECT_NE(checkQuaternion({std::numeric_limits<double>::quiet_NaN(), 0, 0, 1}).message.find("finite"), std::string::npos);
  EXPECT_TRUE(checkQuaternion({0, 0, 0, 1 + 5e-7}).ok());
  EXPECT_TRUE(checkRotation(rotX(0.4)).ok());
  Mat3<double> mirror = Mat3<double>::identity();
  mirror.m[2][2] = -1;
  EXPECT_NE(checkRotation(mirror).message.find("reflection"), std::string::npos);
  Mat3<double> scaled = Mat3<double>::identity();
  scaled.m[0][0] = 2;
  EXPECT_NE(checkRotation(scaled).message.find("not orthonormal"), std::string::npos);
  Mat3<double> stretched = rotZ(0.2);
  stretched.m[0][1] *= 1.01;  // a 1 % error is a mistake, not rounding
  EXPECT_NE(checkRotation(stretched).message.find("not orthonormal"), std::string::npos);
}

// A rotation written with 6 decimals (as a spreadsheet or a ROS log prints it) is taken, and
// the solver gets the nearest true rotation; an exact rotation is passed on bit for bit.
TEST(PoseConvert, NearRotationsAreReOrthonormalised) {
  const Mat3<double> exact = rotZ(0.2) * rotX(-1.1);
  Mat3<double> printed = exact;
  for (auto& row : printed.m)
    for (auto& v : row) v = std::round(v * 1e6) / 1e6;
  EXPECT_TRUE(checkRotation(printed).ok());
  const Mat3<double> fixed = nearestRotation(printed);
  double ortho = 0, moved = 0;
  const Mat3<double> rtr = transpose(fixed) * fixed;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      ortho = std::max(ortho, std::fabs(rtr.m[i][j] - (i == j ? 1.0 : 0.0)));
      moved = std::max(moved, std::fabs(fixed.m[i][j] - exact.m[i][j]));
    }
  EXPECT_LT(ortho, 1e-14);  // a rotation to rounding
  EXPECT_LT(moved, 1e-6);  // within the rounding of what was written
  const Mat3<double> same = nearestRotation(exact);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(same.m[i][j], exact.m[i][j]);
}

// The product of the singular values is |det J| of the solver's Jacobian (ik6r/jacobian.hpp,
// checked against finite differences of forward() in tests/solver/test_jacobian.cpp).
TEST(PoseConvert, ManipulabilityIsTheJacobiansDeterminant) {
  paper::Rng rng(21);
  for (const Arm& arm : {paperArm<double>(), kukaKr6R700<double>()}) {
    for (int n = 0; n < 50; ++n) {
      const Joints<double> q = paper::randomJoints(rng);
      const Jacobian<double> jac = jacobian(arm, q);
      Eigen::Matrix<double, 6, 6> J;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) J(r, c) = jac.m[r][c];
      const double det = std::fabs(J.determinant());
      const Manipulability m = manipulability(arm, q);
      EXPECT_NEAR(m.yoshikawa, det, 1e-12 + 1e-9 * det);
    }
  }
}

TEST(PoseConvert, ManipulabilityVanishesAtTheWristSingularity) {
  const Arm arm = paperArm<double>();
  Joints<double> q{0.3, 1.2, 1.4, 0.5, 0.7, -0.2};
  EXPECT_GT(manipulability(arm, q).yoshikawa, 1e-4);
  EXPECT_TRUE(std::isfinite(manipulability(arm, q).condition));
  q[4] = 0;  // axes 4 and 6 line up
  EXPECT_LT(manipulability(arm, q).yoshikawa, 1e-12);
  EXPECT_GT(manipulability(arm, q).condition, 1e10);
}

}  // namespace
}  // namespace ik6r::server
