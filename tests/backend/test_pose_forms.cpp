#include "ik6r/wire/pose_forms.hpp"

#include <cmath>

#include <gtest/gtest.h>

using namespace ik6r;
using namespace ik6r::server;

namespace {

PoseForms at(double x) {
  PoseForms f;
  f.position = {x, 0.1, 0.4};
  return f;
}

TEST(PoseFromForms, EachRotationFormGivesTheSameRotation) {
  PoseForms q = at(0.6), r = at(0.6), m = at(0.6);
  q.quaternion = server::Quaternion{0, std::sqrt(0.5), 0, std::sqrt(0.5)};
  r.rpy = server::Rpy{0, kPi<double> / 2, 0};
  m.matrix = Mat3<double>{{{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}}};
  const PoseResult a = poseFromForms(q, kWirePoseFormNames), b = poseFromForms(r, kWirePoseFormNames),
                   c = poseFromForms(m, kWirePoseFormNames);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.message << b.message << c.message;
  EXPECT_EQ(a.pose.p.x, 0.6);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.pose.R.m[i][j], c.pose.R.m[i][j], 1e-12);
      EXPECT_NEAR(b.pose.R.m[i][j], c.pose.R.m[i][j], 1e-12);
    }
}

TEST(PoseFromForms, SaysWhichInputIsWrongInTheCallersWords) {
  PoseForms none = at(0.6);
  PoseResult r = poseFromForms(none, kWirePoseFormNames);
  EXPECT_EQ(r.input, PoseInput::quaternion);
  EXPECT_EQ(r.message, "missing (or give rpy or matrix)");
  EXPECT_EQ(poseFromForms(none, kCliPoseFormNames).message, "missing (or give --rpy or --matrix)");

  PoseForms two = at(0.6);
  two.quaternion = server::Quaternion{0, 0, 0, 1};
  two.rpy = server::Rpy{0, 0, 0};
  r = poseFromForms(two, kWirePoseFormNames);
  EXPECT_EQ(r.input, PoseInput::pose);
  EXPECT_EQ(r.message, "give exactly one of orientation, rpy, matrix");
  EXPECT_EQ(poseFromForms(two, kCliPoseFormNames).message, "give exactly one of --quaternion, --rpy, --matrix");

  PoseForms bad_q = at(0.6);
  bad_q.quaternion = server::Quaternion{0, 0, 0, 2};
  r = poseFromForms(bad_q, kWirePoseFormNames);
  EXPECT_EQ(r.input, PoseInput::quaternion);
  EXPECT_EQ(r.message.rfind("quaternion norm 2 is not 1", 0), 0u) << r.message;

  PoseForms mirror = at(0.6);
  mirror.matrix = Mat3<double>{{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
  r = poseFromForms(mirror, kWirePoseFormNames);
  EXPECT_EQ(r.input, PoseInput::matrix);
  EXPECT_NE(r.message.find("reflection"), std::string::npos);

  PoseForms far = at(1e300);
  far.quaternion = server::Quaternion{0, 0, 0, 1};
  r = poseFromForms(far, kWirePoseFormNames);
  EXPECT_EQ(r.input, PoseInput::position);
  EXPECT_EQ(r.message, "coordinate 1e+300 m is outside any workspace (limit 1000.0 m)");

  PoseForms nan_rpy = at(0.6);
  nan_rpy.rpy = server::Rpy{0, std::nan(""), 0};
  EXPECT_EQ(poseFromForms(nan_rpy, kWirePoseFormNames).input, PoseInput::rpy);
}

TEST(PoseFromForms, ANearlyOrthonormalMatrixIsTakenAsItsNearestRotation) {
  PoseForms f = at(0.6);
  f.matrix = Mat3<double>{{{1, 2e-6, 0}, {0, 1, 0}, {0, 0, 1}}};
  const PoseResult r = poseFromForms(f, kWirePoseFormNames);
  ASSERT_TRUE(r.ok()) << r.message;
  const Mat3<double>& R = r.pose.R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += R.m[k][i] * R.m[k][j];
      EXPECT_NEAR(d, i == j ? 1.0 : 0.0, 1e-14);
    }
}

}  // namespace
