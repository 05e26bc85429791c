// The geometric Jacobian (ik6r/jacobian.hpp) against central differences of forward(): each
// column is the flange point's velocity and the frame's angular velocity for that joint, on
// three arms (the paper's with a tool offset, two with reversed joint directions and a tool
// rotation); float's is double's to float rounding.
#include "ik6r/jacobian.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "solver_test_util.hpp"

namespace ik6r {
namespace {

// Column `joint` by central differences: the point's velocity, and the angular velocity from the
// rotation R(q - h)^T R(q + h) (in the frame at q - h), turned into the base frame at q.
void differenceColumn(const Arm& arm, const Joints<double>& q, std::size_t joint, double out[6]) {
  const double h = 1e-6;
  Joints<double> qp = q, qm = q;
  qp[joint] += h;
  qm[joint] -= h;
  const Pose<double> a = forward(arm, qp), b = forward(arm, qm);
  const Vec3<double> v = (1.0 / (2 * h)) * (a.p - b.p);
  const Mat3<double> d = transpose(b.R) * a.R;
  const Vec3<double> w_local{(d.m[2][1] - d.m[1][2]) / (4 * h), (d.m[0][2] - d.m[2][0]) / (4 * h),
                             (d.m[1][0] - d.m[0][1]) / (4 * h)};
  const Vec3<double> w = forward(arm, q).R * w_local;
  const double column[6] = {v.x, v.y, v.z, w.x, w.y, w.z};
  for (int r = 0; r < 6; ++r) out[r] = column[r];
}

TEST(Jacobian, EachColumnIsTheFlangesMotionForItsJoint) {
  for (int a = 0; a < 3; ++a) {
    Arm arm = test::preset(a);
    if (a == 0) arm.tool.p = {0.01, 0.02, 0.1};  // the point the linear rows are taken at
    paper::Rng rng(31);
    for (int n = 0; n < 300; ++n) {
      const Joints<double> q = paper::randomJoints(rng);
      const Jacobian<double> j = jacobian(arm, q);
      for (std::size_t c = 0; c < 6; ++c) {
        double want[6];
        differenceColumn(arm, q, c, want);
        for (int r = 0; r < 6; ++r)
          EXPECT_NEAR(j.m[r][c], want[r], 1e-8) << test::presetLabel(a) << " sample " << n << " row " << r << " joint " << c;
      }
      for (int c = 0; c < 6; ++c) {
        EXPECT_NEAR(std::sqrt(dot(j.angular(c), j.angular(c))), 1.0, 1e-12);  // a unit axis per joint
        EXPECT_EQ(j.linear(c).x, j.m[0][c]);
        EXPECT_EQ(j.angular(c).z, j.m[5][c]);
      }
    }
  }
}

TEST(Jacobian, FloatIsDoubleToFloatRounding) {
  const Arm arm = kukaKr6R700<double>();
  const BasicArm<float> arm_f = arm.cast<float>();
  paper::Rng rng(32);
  for (int n = 0; n < 300; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    Joints<float> qf{};
    Joints<double> qd{};
    for (std::size_t k = 0; k < 6; ++k) {
      qf[k] = static_cast<float>(q[k]);
      qd[k] = static_cast<double>(qf[k]);
    }
    const Jacobian<float> jf = jacobian(arm_f, qf);
    const Jacobian<double> jd = jacobian(arm, qd);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) EXPECT_NEAR(jf.m[r][c], jd.m[r][c], 1e-5) << "sample " << n;
  }
}

}  // namespace
}  // namespace ik6r
