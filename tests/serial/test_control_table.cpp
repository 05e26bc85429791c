#include "ik6r/dxl/control_table.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ik6r::dxl {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ControlTable, ModelsByNameAndNumber) {
  ASSERT_NE(findModel("H54-100-S500-R"), nullptr);
  EXPECT_EQ(findModel("H54-100-S500-R")->number, 53768);
  EXPECT_EQ(findModel("H54-200-S500-R")->number, 54024);
  EXPECT_EQ(findModel("H42-20-S300-R")->number, 51200);
  EXPECT_EQ(findModelByNumber(54024), findModel("H54-200-S500-R"));
  // PRO(A) and PRO+ share the hardware but not the control table: refused.
  EXPECT_EQ(findModelByNumber(53769), nullptr);
  EXPECT_EQ(findModelByNumber(2020), nullptr);
  EXPECT_EQ(findModel("H54-100-S500-R(A)"), nullptr);
}

TEST(ControlTable, PlusMinusPiIsTheFullPulseRange) {
  const ModelSpec& h54 = *findModel("H54-200-S500-R");
  const ModelSpec& h42 = *findModel("H42-20-S300-R");
  EXPECT_EQ(radiansToPulses(h54, kPi), 250961);
  EXPECT_EQ(radiansToPulses(h54, -kPi), -250961);
  EXPECT_EQ(radiansToPulses(h42, kPi), 151875);
  EXPECT_EQ(radiansToPulses(h54, kPi / 2), 125481);  // 125480.5 rounds away from zero
  EXPECT_DOUBLE_EQ(pulsesToRadians(h42, 151875), kPi);
  EXPECT_NEAR(pulsesToRadians(h54, radiansToPulses(h54, 0.1234)), 0.1234, kPi / 250961);
}

TEST(ControlTable, ConversionClampsAndRejectsNonFinite) {
  const ModelSpec& h54 = *findModel("H54-100-S500-R");
  EXPECT_EQ(radiansToPulses(h54, 10.0), 250961);
  EXPECT_EQ(radiansToPulses(h54, -1e300), -250961);
  EXPECT_EQ(radiansToPulses(h54, std::nan("")), 0);
  EXPECT_EQ(radiansToPulses(h54, INFINITY), 0);
}

TEST(ControlTable, VelocityAndCurrentUnits) {
  const ModelSpec& h54 = *findModel("H54-200-S500-R");
  const ModelSpec& h42 = *findModel("H42-20-S300-R");
  // 17000 raw = 33.87 rpm at the output = 3.547 rad/s (the PRO's velocity unit, 0.00199234 rpm).
  EXPECT_NEAR(velocityUnitsToRadPerSecond(h54, 17000), 17000 * 0.00199234 * 2 * kPi / 60, 1e-3);
  EXPECT_NEAR(velocityUnitsToRadPerSecond(h42, 1000), 1000 * 0.00329218 * 2 * kPi / 60, 1e-4);
  EXPECT_NEAR(currentUnitsToAmpere(h54, 2048), 33.0, 1e-9);
  EXPECT_NEAR(currentUnitsToAmpere(h42, -2048), -8.25, 1e-9);
}

TEST(ControlTable, AddressesOfTheFactSheet) {
  EXPECT_EQ(pro::kTorqueEnable, 562);
  EXPECT_EQ(pro::kGoalPosition, 596);
  EXPECT_EQ(pro::kPresentPosition, 611);
  EXPECT_EQ(pro::kPresentCurrent, 621);
  EXPECT_EQ(pro::kFeedbackBlock + pro::kFeedbackBlockLength, pro::kPresentCurrent + 2);
  EXPECT_EQ(pro::kHardwareErrorStatus, 892);
}

TEST(ControlTable, HardwareErrorWords) {
  EXPECT_EQ(hardwareErrorText(0), "none");
  EXPECT_EQ(hardwareErrorText(pro::kErrorOverload), "overload");
  EXPECT_EQ(hardwareErrorText(0x3A), "overload, electrical shock, motor encoder, motor hall sensor");
}

}  // namespace
}  // namespace ik6r::dxl
