#include "ik6r/math.hpp"

#include <gtest/gtest.h>

namespace ik6r {
namespace {

TEST(Math, WrapFollowsEquation50) {
  // in = pi, ex = -pi: (-pi, pi], pi included, -pi excluded.
  EXPECT_DOUBLE_EQ(wrapToPi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapToPi(kPi<double>), kPi<double>);
  EXPECT_DOUBLE_EQ(wrapToPi(-kPi<double>), kPi<double>);
  EXPECT_NEAR(wrapToPi(3 * kPi<double> + 0.25), -kPi<double> + 0.25, 1e-12);
  EXPECT_NEAR(wrapToPi(-7.0), -7.0 + 2 * kPi<double>, 1e-12);
  // A range [0, 2 pi): in = 0, ex = 2 pi.
  EXPECT_NEAR(wrap(-0.5, 0.0, 2 * kPi<double>), 2 * kPi<double> - 0.5, 1e-12);
}

TEST(Math, UnwrapStaysWithinHalfATurnOfTheReference) {
  for (double ref : {-20.0, -3.0, 0.0, 2.5, 13.0})
    for (double a = -kPi<double>; a < kPi<double>; a += 0.37) {
      const double u = unwrapNear(a, ref);
      EXPECT_LE(std::fabs(u - ref), kPi<double> + 1e-12);
      EXPECT_NEAR(wrapToPi(u), wrapToPi(a), 1e-12);
    }
}

TEST(Math, ElementaryRotationsAreOrthonormalAndCompose) {
  const Mat3<double> r = rotZ(0.3) * rotY(-1.1) * rotX(2.0);
  const Mat3<double> g = transpose(r) * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(g.m[i][j], i == j ? 1.0 : 0.0, 1e-15);
  const Mat3<double> a = rotY(0.4) * rotY(0.5), b = rotY(0.9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a.m[i][j], b.m[i][j], 1e-15);
}

TEST(Math, FloatWrapWorks) {
  EXPECT_NEAR(wrapToPi(7.0f), 7.0f - 2 * kPi<float>, 1e-6f);
}

}  // namespace
}  // namespace ik6r
