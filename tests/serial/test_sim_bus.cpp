#include "ik6r/dxl/sim_bus.hpp"

#include <gtest/gtest.h>

#include "dxl_test_util.hpp"
#include "ik6r/dxl/packet_parser.hpp"

namespace ik6r::dxl {
namespace {

std::vector<SimMotorSetup> sixMotors() {
  const char* models[6] = {"H54-100-S500-R", "H54-200-S500-R", "H54-200-S500-R",
                           "H54-100-S500-R", "H42-20-S300-R", "H42-20-S300-R"};
  std::vector<SimMotorSetup> motors;
  for (int i = 0; i < 6; ++i) motors.push_back({std::uint8_t(i + 1), findModel(models[i]), 1000 * i});
  return motors;
}

std::vector<Packet> decodeAll(const std::vector<SimReply>& replies) {
  std::vector<Packet> out;
  for (const SimReply& r : replies) {
    Packet p;
    if (decodeFrame(r.bytes, p) == ParseResult::packet) out.push_back(p);
  }
  return out;
}

TEST(SimBus, PingAnswersWithTheModelNumber) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(pingPacket(1), replies);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(test::toHex(replies[0].bytes), "FF FF FD 00 01 07 00 55 00 08 D2 00 65 A9");  // V1
  EXPECT_NEAR(replies[0].delay_s, 500e-6, 1e-12);  // factory Return Delay Time 250
  replies.clear();
  bus.handle(pingPacket(kBroadcastId), replies);
  const auto packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(packets[i].id, i + 1);
}

TEST(SimBus, SyncReadAnswersInParameterOrder) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(syncReadPacket(pro::kPresentPosition, 4, {3, 1, 2}), replies);
  const auto packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].id, 3);
  EXPECT_EQ(packets[1].id, 1);
  EXPECT_EQ(static_cast<std::int32_t>(readLe32(packets[0].params.data())), 2000);
}

TEST(SimBus, BroadcastWritesGetNoReply) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(kBroadcastId, pro::kTorqueEnable, {1}), replies);  // V7
  EXPECT_TRUE(replies.empty());
  EXPECT_TRUE(bus.motor(4)->torqueOn());
  bus.handle(syncWritePacket(pro::kGoalPosition, 4, {{1, le32(5000)}}).value(), replies);
  EXPECT_TRUE(replies.empty());
  EXPECT_EQ(bus.motor(1)->goalPulses(), 5000);
}

TEST(SimBus, GoalsAreIgnoredWhileTorqueIsOff) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(2, pro::kGoalPosition, le32(90000)), replies);
  ASSERT_EQ(decodeAll(replies).at(0).error, 0);
  EXPECT_EQ(bus.motor(2)->goalPulses(), 1000);
  bus.advance(1.0);
  EXPECT_EQ(bus.motor(2)->presentPulses(), 1000);
}

TEST(SimBus, GoalBeyondTheLimitIsADataLimitError) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(1, pro::kMaxPositionLimit, [] {
               auto v = le32(20000);
               auto w = le32(-20000);
               v.insert(v.end(), w.begin(), w.end());
               return v;
             }()),
             replies);
  ASSERT_EQ(decodeAll(replies).at(0).error, 0);
  bus.handle(writePacket(1, pro::kTorqueEnable, {1}), replies);
  replies.clear();
  bus.handle(writePacket(1, pro::kGoalPosition, le32(20001)), replies);
  EXPECT_EQ(decodeAll(replies).at(0).error, static_cast<std::uint8_t>(ErrorNumber::data_limit));
  EXPECT_EQ(bus.motor(1)->goalPulses(), 0);
}

TEST(SimBus, EepromIsLockedWhileTorqueIsOn) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(3, pro::kTorqueEnable, {1}), replies);
  replies.clear();
  bus.handle(writePacket(3, pro::kReturnDelayTime, {0}), replies);
  EXPECT_EQ(test::toHex(replies.at(0).bytes), "FF FF FD 00 03 04 00 55 07 43 0C");  // V20
  EXPECT_EQ(bus.motor(3)->returnDelay(), 250);
}

TEST(SimBus, WritesMustCoverWholeWritableItems) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(1, pro::kPresentPosition, le32(5)), replies);
  bus.handle(writePacket(1, pro::kGoalPosition, {1, 2}), replies);
  bus.handle(writePacket(1, 597, le32(5)), replies);
  const auto packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].error, static_cast<std::uint8_t>(ErrorNumber::access));
  EXPECT_EQ(packets[1].error, static_cast<std::uint8_t>(ErrorNumber::data_length));
  EXPECT_EQ(packets[2].error, static_cast<std::uint8_t>(ErrorNumber::access));
}

TEST(SimBus, MotionIsVelocityLimited) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(1, pro::kTorqueEnable, {1}), replies);
  bus.handle(writePacket(1, pro::kGoalVelocity, le32(600)), replies);  // 600 rpm motor = 10000 pulses/s
  bus.handle(writePacket(1, pro::kGoalPosition, le32(20000)), replies);
  bus.advance(0.5);
  EXPECT_EQ(bus.motor(1)->presentPulses(), 5000);
  bus.advance(10);
  EXPECT_EQ(bus.motor(1)->presentPulses(), 20000);
}

TEST(SimBus, AccelerationProfileReachesTheGoalWithoutOvershoot) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(2, pro::kTorqueEnable, {1}), replies);
  bus.handle(writePacket(2, pro::kGoalVelocity, le32(3000)), replies);
  bus.handle(writePacket(2, pro::kGoalAcceleration, le32(3)), replies);
  bus.handle(writePacket(2, pro::kGoalPosition, le32(60000)), replies);
  std::int32_t last = bus.motor(2)->presentPulses();
  for (int k = 0; k < 2000; ++k) {
    bus.advance(0.005);
    const std::int32_t now = bus.motor(2)->presentPulses();
    EXPECT_GE(now, last);
    EXPECT_LE(now, 60000);
    last = now;
  }
  EXPECT_EQ(last, 60000);
}

TEST(SimBus, FaultLatchesUntilReboot) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(writePacket(5, pro::kTorqueEnable, {1}), replies);
  bus.motor(5)->raiseHardwareError(pro::kErrorOverload);
  EXPECT_FALSE(bus.motor(5)->torqueOn());
  replies.clear();
  bus.handle(writePacket(5, pro::kTorqueEnable, {1}), replies);
  auto packets = decodeAll(replies);
  EXPECT_EQ(packets.at(0).error & kErrorAlert, kErrorAlert);
  EXPECT_FALSE(bus.motor(5)->torqueOn());
  replies.clear();
  bus.handle(rebootPacket(5), replies);
  EXPECT_EQ(bus.motor(5)->hardwareError(), 0);
  replies.clear();
  bus.handle(pingPacket(5), replies);
  EXPECT_EQ(decodeAll(replies).at(0).error, 0);
}

TEST(SimBus, ModelInformationIsReadOnlyAndSurvivesAReboot) {
  std::vector<SimMotorSetup> motors = sixMotors();
  for (SimMotorSetup& m : motors) m.model_information = 0xA1B2C3D4u;
  SimBus bus(motors, 1);
  std::vector<SimReply> replies;
  bus.handle(syncReadPacket(pro::kModelInformation, 4, {1, 6}), replies);
  auto packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 2u);
  for (const Packet& p : packets) EXPECT_EQ(readLe32(p.params.data()), 0xA1B2C3D4u) << int(p.id);
  replies.clear();
  bus.handle(writePacket(2, pro::kModelInformation, le32(1)), replies);
  EXPECT_EQ(decodeAll(replies).at(0).error, static_cast<std::uint8_t>(ErrorNumber::access));
  replies.clear();
  bus.handle(rebootPacket(2), replies);
  replies.clear();
  bus.handle(readPacket(2, pro::kModelInformation, 4), replies);
  packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_EQ(readLe32(packets[0].params.data()), 0xA1B2C3D4u);
  // Without a value (the default) it reads zero, as on a table nobody filled in.
  SimBus plain(sixMotors(), 1);
  replies.clear();
  plain.handle(readPacket(1, pro::kModelInformation, 4), replies);
  EXPECT_EQ(readLe32(decodeAll(replies).at(0).params.data()), 0u);
}

TEST(SimBus, InjectedFaultsApplyToTheNextReplies) {
  SimBus bus(sixMotors(), 1);
  bus.faults().drop_replies = 1;
  bus.faults().corrupt_replies = 1;
  std::vector<SimReply> replies;
  bus.handle(syncReadPacket(pro::kPresentPosition, 4, {1, 2, 3}), replies);
  ASSERT_EQ(replies.size(), 2u);  // the first was dropped
  Packet p;
  EXPECT_EQ(decodeFrame(replies[0].bytes, p), ParseResult::bad_crc);
  EXPECT_EQ(decodeFrame(replies[1].bytes, p), ParseResult::packet);
  EXPECT_EQ(bus.counters().dropped, 1u);
  EXPECT_EQ(bus.counters().corrupted, 1u);
}

TEST(SimBus, UnknownIdsAndStatusPacketsAreIgnored) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(pingPacket(9), replies);
  bus.handle(statusPacket(1, 0), replies);
  EXPECT_TRUE(replies.empty());
  bus.handle(Packet{1, Instruction::action, 0, {}}, replies);
  EXPECT_EQ(decodeAll(replies).at(0).error, static_cast<std::uint8_t>(ErrorNumber::instruction));
}

}  // namespace
}  // namespace ik6r::dxl

namespace ik6r::dxl {
namespace {

TEST(SimBus, WholeTableReadsAndReadsPastItsEnd) {
  SimBus bus(sixMotors(), 1);
  std::vector<SimReply> replies;
  bus.handle(readPacket(1, 0, pro::kTableSize), replies);
  bus.handle(readPacket(1, 800, 94), replies);
  bus.handle(readPacket(1, 10, 0), replies);
  const auto packets = decodeAll(replies);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].params.size(), pro::kTableSize);
  EXPECT_EQ(packets[1].error, static_cast<std::uint8_t>(ErrorNumber::access));
  EXPECT_TRUE(packets[1].params.empty());
  EXPECT_EQ(packets[2].error, static_cast<std::uint8_t>(ErrorNumber::access));
}

}  // namespace
}  // namespace ik6r::dxl
