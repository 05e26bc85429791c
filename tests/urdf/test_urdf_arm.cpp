#include "ik6r/urdf/urdf_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ik6r/forward.hpp"

namespace ik6r::urdf {
namespace {

const std::string kFixtures = IK6R_URDF_FIXTURES;

double angleGap(double a, double b) { return std::fabs(std::remainder(a - b, 2 * kPi<double>)); }

void expectSameArm(const ArmDescription& want, const ArmDescription& got) {
  const Arm& w = want.arm;
  const Arm& g = got.arm;
  const double tol = 1e-12;
  EXPECT_NEAR(g.d1, w.d1, tol);
  EXPECT_NEAR(g.a1, w.a1, tol);
  EXPECT_NEAR(g.a2, w.a2, tol);
  EXPECT_NEAR(g.a3, w.a3, tol);
  EXPECT_NEAR(g.d4, w.d4, tol);
  EXPECT_NEAR(g.d6, w.d6, tol);
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    EXPECT_EQ(g.direction[i], w.direction[i]);
    EXPECT_LE(angleGap(g.offset[i], w.offset[i]), tol);
    EXPECT_EQ(g.continuous[i], w.continuous[i]);
    if (!w.continuous[i]) {
      EXPECT_NEAR(g.lower[i], w.lower[i], tol);
      EXPECT_NEAR(g.upper[i], w.upper[i], tol);
    }
    EXPECT_NEAR(got.max_velocity[i], want.max_velocity[i], tol);
    EXPECT_EQ(got.joint_names[i], want.joint_names[i]);
  }
  const PoseError<double> e = poseError(w.tool, g.tool);
  EXPECT_LE(e.position, tol);
  EXPECT_LE(e.rotation, tol);
}

// The solver's FK of two arms agrees at random joint vectors (within the first's limits).
void expectSameFk(const Arm& a, const Arm& b, double tol) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 1000; ++n) {
    Joints<double> q{};
    for (std::size_t i = 0; i < 6; ++i) q[i] = std::uniform_real_distribution<double>(a.lower[i], a.upper[i])(rng);
    const PoseError<double> e = poseError(forward(a, q), forward(b, q));
    ASSERT_LE(e.position, tol) << "sample " << n;
    ASSERT_LE(e.rotation, tol) << "sample " << n;
  }
}

TEST(UrdfArm, EveryPresetExportsAndImportsBackToTheSameParameters) {
  for (const char* name : presetNames()) {
    SCOPED_TRACE(name);
    const ArmDescription preset = presetArmDescription(name);
    const ArmDescription back = importUrdf(exportUrdf(preset));
    EXPECT_EQ(back.name, preset.name);
    expectSameArm(preset, back);
    expectSameFk(preset.arm, back.arm, 1e-12);
  }
}

// Hand-written files in the ROS-Industrial manner (each joint's origin in its parent link's
// frame, axes along the link frame's own axes with their signs, a flange and a tool0 link
// after joint 6): the imported arm has the preset's kinematics, joint for joint.
TEST(UrdfArm, HandWrittenUrdfsOfThePresetsHaveThePresetsKinematics) {
  for (const char* name : presetNames()) {
    SCOPED_TRACE(name);
    const ArmDescription preset = presetArmDescription(name);
    const ArmDescription got = loadUrdfFile(kFixtures + "/" + name + ".urdf");
    expectSameFk(preset.arm, got.arm, 1e-12);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_NEAR(got.arm.lower[i], preset.arm.lower[i], 1e-9) << "joint " << i + 1;
      EXPECT_NEAR(got.arm.upper[i], preset.arm.upper[i], 1e-9) << "joint " << i + 1;
    }
  }
}

TEST(UrdfArm, TheTipAndTheBaseCanBeNamed) {
  const std::string path = kFixtures + "/kuka-kr6-r700.urdf";
  const ArmDescription to_flange = loadUrdfFile(path, {"base_link", "flange"});
  const ArmDescription to_tool0 = loadUrdfFile(path, {"", "tool0"});
  // flange -> tool0 is a pure rotation in that file: same point, another frame.
  Joints<double> q{0.1, -1.2, 0.7, 0.3, 0.5, -0.2};
  const Pose<double> f = forward(to_flange.arm, q), t = forward(to_tool0.arm, q);
  EXPECT_LE(poseError(f, t).position, 1e-12);
  EXPECT_GT(poseError(f, t).rotation, 1.0);
}

// The KUKA file's two meshes sit where the URDF puts their links, for any q: link_2 after
// joint_a2 (frame 2), link_6 after joint_a6 (frame 6, the flange).
TEST(UrdfArm, MeshesRideOnTheSolversFrames) {
  const RobotModel m = loadUrdfModelFile(kFixtures + "/kuka-kr6-r700.urdf");
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[0].frame, 2);
  EXPECT_EQ(m.meshes[0].uri, "package://kuka_kr6_support/meshes/kr6r700sixx/visual/link_2.stl");
  EXPECT_EQ(m.meshes[1].frame, 6);
  EXPECT_DOUBLE_EQ(m.meshes[1].scale.x, 0.001);
  const Joints<double> q{0.3, -1.1, 0.8, 0.4, 0.5, -0.6};
  const JointFrames<double> f = forwardFrames(m.arm.arm, q);
  // The URDF's own chain, by hand: joint_a1 about -z, a2 and a3 about y, a4 and a6 about -x, a5 about y.
  const auto T = [](double x, double y, double z) { return Pose<double>{Mat3<double>::identity(), {x, y, z}}; };
  const auto R = [](const Mat3<double>& r) { return Pose<double>{r, {0, 0, 0}}; };
  const Pose<double> link2 = T(0, 0, 0.4) * R(rotZ(-q[0])) * T(0.025, 0, 0) * R(rotY(q[1]));
  const Pose<double> link6 = link2 * T(0.315, 0, 0) * R(rotY(q[2])) * T(0, 0, 0.035) * R(rotX(-q[3])) * T(0.365, 0, 0) *
                             R(rotY(q[4])) * T(0.080, 0, 0) * R(rotX(-q[5]));
  const Pose<double> visual6 = link6 * T(0.01, 0, 0) * R(rotY(0.5));
  EXPECT_LE(poseError(f.frame[2] * m.meshes[0].pose, link2).position, 1e-12);
  EXPECT_LE(poseError(f.frame[2] * m.meshes[0].pose, link2).rotation, 1e-12);
  EXPECT_LE(poseError(f.frame[6] * m.meshes[1].pose, visual6).position, 1e-12);
  EXPECT_LE(poseError(f.frame[6] * m.meshes[1].pose, visual6).rotation, 1e-12);
  EXPECT_TRUE(loadRobotModel("paper").meshes.empty());
}

struct Refusal {
  const char* file;
  const char* message;  // a part of what the error says
};

class UrdfRefusal : public ::testing::TestWithParam<Refusal> {};

TEST_P(UrdfRefusal, NamesTheJointAndWhy) {
  const Refusal r = GetParam();
  try {
    (void)loadUrdfFile(kFixtures + "/" + r.file);
    FAIL() << r.file << " was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(r.message), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, UrdfRefusal,
    ::testing::Values(Refusal{"refuse-prismatic.urdf", "joint_3: prismatic: the arm's class has six revolute joints"},
                      Refusal{"refuse-lateral-wrist.urdf", "joint_4: offset 0.04 m along y: the wrist is not in the arm's plane"},
                      Refusal{"refuse-tilted-base.urdf", "joint_2: axis is 80 deg from joint 1's, not 90: the base is not ortho-parallel"},
                      Refusal{"refuse-missing-link.urdf", "not a valid URDF"},
                      Refusal{"refuse-broken.urdf", "not a valid URDF"},
                      Refusal{"refuse-offset-wrist.urdf", "joint_5: axis misses joint_4's by 0.02 m: the wrist is not spherical"},
                      Refusal{"refuse-five-joints.urdf", "has 5 revolute joints; the arm's class has six"},
                      Refusal{"no-such-file.urdf", "cannot read the file"}));

TEST(UrdfArm, LoadArmTakesPresetsJsonAndUrdf) {
  EXPECT_EQ(loadArm("abb-irb2400").name, "abb-irb2400");
  EXPECT_EQ(loadArm(kFixtures + "/paper.urdf").joint_names[0], "joint_1");
  EXPECT_THROW((void)loadArm(kFixtures + "/refuse-broken.urdf"), std::runtime_error);
}

}  // namespace
}  // namespace ik6r::urdf
