#include "ik6r/pose.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace ik6r {
namespace {

TEST(Pose, InverseComposesToIdentity) {
  Pose<double> a{rotZ(0.7) * rotX(-0.2), {0.1, -0.4, 0.9}};
  const Pose<double> id = a * inverse(a);
  const PoseError<double> e = poseError(id, Pose<double>{});
  EXPECT_LT(e.position, 1e-15);
  EXPECT_LT(e.rotation, 1e-15);
}

TEST(Pose, PoseErrorMeasuresSmallAnglesAccurately) {
  const Pose<double> a{}, b{rotX(1e-9), {0, 0, 0}};
  EXPECT_NEAR(poseError(a, b).rotation, 1e-9, 1e-20);
  const Pose<double> c{rotY(3.0), {0, 3, 4}};
  EXPECT_NEAR(poseError(a, c).rotation, 3.0, 1e-12);
  EXPECT_NEAR(poseError(a, c).position, 5.0, 1e-12);
}

TEST(Pose, IsRotationRejectsScaledMirroredAndNaN) {
  EXPECT_TRUE(isRotation(rotZ(1.0), 1e-12));
  Mat3<double> twice = Mat3<double>::identity();
  for (int i = 0; i < 3; ++i) twice.m[i][i] = 2;
  EXPECT_FALSE(isRotation(twice, 1e-6));
  Mat3<double> mirror = Mat3<double>::identity();
  mirror.m[2][2] = -1;
  EXPECT_FALSE(isRotation(mirror, 1e-6));
  Mat3<double> nan = Mat3<double>::identity();
  nan.m[1][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isRotation(nan, 1e-6));
}

}  // namespace
}  // namespace ik6r
