#include "ik6r/dxl/joint_mapping.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ik6r::dxl {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(JointMapping, PaperArmMapsToItsMotors) {
  JointMotors joints;
  const PortStatus mapped = mapJoints(ik6r::paperArmDescription(), joints);
  ASSERT_TRUE(mapped.ok()) << mapped;
  const char* models[6] = {"H54-100-S500-R", "H54-200-S500-R", "H54-200-S500-R",
                           "H54-100-S500-R", "H42-20-S300-R", "H42-20-S300-R"};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(joints[i].id, i + 1);
    EXPECT_STREQ(joints[i].model->name, models[i]);
  }
  // J1 +-90 deg, J2/J3 0..180 deg, J6 continuous: the model's full range.
  EXPECT_EQ(joints[0].min_pulse, -125481);
  EXPECT_EQ(joints[0].max_pulse, 125481);
  EXPECT_EQ(joints[1].min_pulse, 0);
  EXPECT_EQ(joints[1].max_pulse, 250961);
  EXPECT_EQ(joints[5].min_pulse, -151875);
  EXPECT_EQ(joints[5].max_pulse, 151875);
}

TEST(JointMapping, DirectionAndZeroOffset) {
  ik6r::ArmDescription arm = ik6r::paperArmDescription();
  arm.motors[3].direction = -1;
  arm.motors[3].zero_offset = 0.5;
  JointMotors joints;
  const PortStatus mapped = mapJoints(arm, joints);
  ASSERT_TRUE(mapped.ok()) << mapped;
  const JointMotor& j = joints[3];
  // motor = -(q - 0.5): q = 0.5 is the motor's zero, q = 0.5 + pi/2 is -pi/2 at the motor.
  EXPECT_EQ(j.toPulses(0.5), 0);
  EXPECT_EQ(j.toPulses(0.5 + kPi / 2), -125481);
  EXPECT_NEAR(j.toJoint(-125481), 0.5 + kPi / 2, 1e-5);
  // Limits follow the mapping (J4 is +-180 deg: q = pi is -(pi - 0.5) at the motor) and are
  // clamped to the motor's range (q = -pi would be pi + 0.5).
  EXPECT_EQ(j.min_pulse, -211019);
  EXPECT_EQ(j.max_pulse, 250961);
}

TEST(JointMapping, GoalsAreClampedIntoTheLimits) {
  JointMotors joints;
  const PortStatus mapped = mapJoints(ik6r::paperArmDescription(), joints);
  ASSERT_TRUE(mapped.ok()) << mapped;
  EXPECT_EQ(joints[1].toPulses(-0.3), 0);         // J2 lower limit 0
  EXPECT_EQ(joints[0].toPulses(3.0), 125481);     // J1 upper limit 90 deg
  EXPECT_EQ(joints[0].toPulses(std::nan("")), 0);  // never a NaN on the wire
}

TEST(JointMapping, RefusesWhatTheBusCannotDrive) {
  JointMotors joints;
  ik6r::ArmDescription arm = ik6r::paperArmDescription();
  arm.motors[2].model = "XM430-W350";
  PortStatus mapped = mapJoints(arm, joints);
  EXPECT_EQ(mapped.code, PortCode::bad_config) << mapped;
  EXPECT_NE(mapped.message.find("joint 3"), std::string::npos) << mapped;
  EXPECT_NE(mapped.message.find("XM430-W350"), std::string::npos) << mapped;

  arm = ik6r::paperArmDescription();
  arm.motors[4].id = 2;
  mapped = mapJoints(arm, joints);
  EXPECT_EQ(mapped.code, PortCode::bad_config) << mapped;
  EXPECT_NE(mapped.message.find("already used"), std::string::npos) << mapped;

  arm = ik6r::paperArmDescription();
  arm.motors[0].id = 253;
  EXPECT_EQ(mapJoints(arm, joints).code, PortCode::bad_config);

  arm = ik6r::paperArmDescription();
  arm.motors[0].direction = 2;
  EXPECT_EQ(mapJoints(arm, joints).code, PortCode::bad_config);
}

}  // namespace
}  // namespace ik6r::dxl
