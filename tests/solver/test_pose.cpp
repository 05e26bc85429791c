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

// The one set of rotation conversions (quaternion, roll-pitch-yaw) every interface uses.
TEST(Pose, QuaternionAndRpyRoundTripAnyRotation) {
  for (double a = -3.0; a <= 3.0; a += 0.37) {
    const Mat3<double> R = rotZ(a) * rotY(0.7 * a + 0.2) * rotX(-1.3 * a);
    const Quaternion<double> q = quaternionOf(R);
    EXPECT_GE(q.w, 0.0);
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-15);
    EXPECT_LT(poseError(Pose<double>{R, {}}, Pose<double>{rotationOf(q), {}}).rotation, 1e-15);
    EXPECT_LT(poseError(Pose<double>{R, {}}, Pose<double>{rotationOf(rpyOf(R)), {}}).rotation, 1e-15);
  }
  // Each of Shepperd's four branches: the identity and a half turn about each axis.
  for (const Mat3<double>& R : {Mat3<double>::identity(), rotX(kPi<double>), rotY(kPi<double>), rotZ(kPi<double>)})
    EXPECT_LT(poseError(Pose<double>{R, {}}, Pose<double>{rotationOf(quaternionOf(R)), {}}).rotation, 1e-15);
  // A quaternion given to 6 decimals is normalised; REP 103's order: yaw about z last.
  EXPECT_LT(poseError(Pose<double>{rotZ(0.5), {}}, Pose<double>{rotationOf(Quaternion<double>{0, 0, 0.247404, 0.968912}), {}}).rotation, 1e-6);
  EXPECT_LT(poseError(Pose<double>{rotZ(0.3) * rotY(0.2) * rotX(0.1), {}},
                      Pose<double>{rotationOf(Rpy<double>{0.1, 0.2, 0.3}), {}}).rotation, 1e-15);
  // Gimbal lock: pitch +-pi/2 still reproduces the matrix.
  const Mat3<double> lock = rotZ(0.4) * rotY(kPi<double> / 2) * rotX(0.1);
  EXPECT_LT(poseError(Pose<double>{lock, {}}, Pose<double>{rotationOf(rpyOf(lock)), {}}).rotation, 1e-12);
}

}  // namespace
}  // namespace ik6r
