#include "ik6r/dxl/packet.hpp"

#include <gtest/gtest.h>

#include <string>

#include "dxl_test_util.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/packet_parser.hpp"

namespace ik6r::dxl {
namespace {

using test::hex;
using test::toHex;

struct Vector {
  const char* name;
  Packet packet;
  const char* bytes;
};

Packet raw(std::uint8_t id, Instruction inst, const std::string& params_hex) {
  return Packet{id, inst, 0, hex(params_hex)};
}

std::vector<Vector> vectors() {
  using I = Instruction;
  return {
      {"E1 ping ID1", pingPacket(1), "FF FF FD 00 01 03 00 01 19 4E"},
      {"E2 ping status ID1", statusPacket(1, 0, hex("06 04 26")), "FF FF FD 00 01 07 00 55 00 06 04 26 65 5D"},
      {"E3 ping broadcast", pingPacket(kBroadcastId), "FF FF FD 00 FE 03 00 01 31 42"},
      {"E4 ping status ID2", statusPacket(2, 0, hex("06 04 26")), "FF FF FD 00 02 07 00 55 00 06 04 26 6F 6D"},
      {"E5 read", readPacket(1, 0x0084, 4), "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15"},
      {"E6 read status", statusPacket(1, 0, hex("A6 00 00 00")), "FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0"},
      {"E7 write", writePacket(1, 0x0074, le32(512)), "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89"},
      {"E8 empty status", statusPacket(1, 0), "FF FF FD 00 01 04 00 55 00 A1 0C"},
      {"E9 reg write", raw(1, I::reg_write, "68 00 C8 00 00 00"), "FF FF FD 00 01 09 00 04 68 00 C8 00 00 00 AE 8E"},
      {"E10 action", raw(1, I::action, ""), "FF FF FD 00 01 03 00 05 02 CE"},
      {"E11 factory reset", raw(1, I::factory_reset, "01"), "FF FF FD 00 01 04 00 06 01 A1 E6"},
      {"E12 reboot", rebootPacket(1), "FF FF FD 00 01 03 00 08 2F 4E"},
      {"E13 clear", raw(1, I::clear, "01 44 58 4C 22"), "FF FF FD 00 01 08 00 10 01 44 58 4C 22 B1 DC"},
      {"E14 sync read", syncReadPacket(0x0084, 4, {1, 2}), "FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA"},
      {"E15 sync read reply", statusPacket(2, 0, hex("1F 08 00 00")), "FF FF FD 00 02 08 00 55 00 1F 08 00 00 BA BE"},
      {"E16 sync write", syncWritePacket(0x0074, 4, {{1, le32(150)}, {2, le32(170)}}).value(),
       "FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87"},
      {"E17 bulk read", bulkReadPacket({{1, 0x0090, 2}, {2, 0x0092, 1}}),
       "FF FF FD 00 FE 0D 00 92 01 90 00 02 00 02 92 00 01 00 1A 05"},
      {"E18 bulk read reply ID1", statusPacket(1, 0, hex("77 00")), "FF FF FD 00 01 06 00 55 00 77 00 C3 69"},
      {"E19 bulk read reply ID2", statusPacket(2, 0, hex("24")), "FF FF FD 00 02 05 00 55 00 24 8B A9"},
      {"E20 bulk write", raw(kBroadcastId, I::bulk_write, "01 20 00 02 00 A0 00 02 1F 00 01 00 50"),
       "FF FF FD 00 FE 10 00 93 01 20 00 02 00 A0 00 02 1F 00 01 00 50 B7 68"},
      {"V1 ping status H54-100", statusPacket(1, 0, hex("08 D2 00")), "FF FF FD 00 01 07 00 55 00 08 D2 00 65 A9"},
      {"V2 ping status H54-200", statusPacket(2, 0, hex("08 D3 00")), "FF FF FD 00 02 07 00 55 00 08 D3 00 6C 1F"},
      {"V3 ping status H42-20", statusPacket(5, 0, hex("00 C8 00")), "FF FF FD 00 05 07 00 55 00 00 C8 00 DD B5"},
      {"V4 read model number", readPacket(1, pro::kModelNumber, 2), "FF FF FD 00 01 07 00 02 00 00 02 00 21 51"},
      {"V5 read reply model", statusPacket(1, 0, le16(53768)), "FF FF FD 00 01 06 00 55 00 08 D2 29 69"},
      {"V6 torque on ID1", writePacket(1, pro::kTorqueEnable, {1}), "FF FF FD 00 01 06 00 03 32 02 01 30 EC"},
      {"V7 torque on broadcast", writePacket(kBroadcastId, pro::kTorqueEnable, {1}), "FF FF FD 00 FE 06 00 03 32 02 01 C0 1C"},
      {"V8 goal 100000", writePacket(1, pro::kGoalPosition, le32(100000)), "FF FF FD 00 01 09 00 03 54 02 A0 86 01 00 78 05"},
      {"V9 stuffed goal", writePacket(1, pro::kGoalPosition, le32(-131073)),
       "FF FF FD 00 01 0A 00 03 54 02 FF FF FD FD FF 23 37"},
      {"V10 read present", readPacket(1, pro::kPresentPosition, 4), "FF FF FD 00 01 07 00 02 63 02 04 00 1B F9"},
      {"V11 reply -250961", statusPacket(1, 0, le32(-250961)), "FF FF FD 00 01 08 00 55 00 AF 2B FC FF 9D FC"},
      {"V12 reply +250961", statusPacket(1, 0, le32(250961)), "FF FF FD 00 01 08 00 55 00 51 D4 03 00 B7 E8"},
      {"V13 sync read 611/4", syncReadPacket(pro::kPresentPosition, 4, {1, 2, 3, 4, 5, 6}),
       "FF FF FD 00 FE 0D 00 82 63 02 04 00 01 02 03 04 05 06 40 BA"},
      {"V14 sync read 611/12", syncReadPacket(pro::kFeedbackBlock, pro::kFeedbackBlockLength, {1, 2, 3, 4, 5, 6}),
       "FF FF FD 00 FE 0D 00 82 63 02 0C 00 01 02 03 04 05 06 70 3A"},
      {"V15 sync write goals",
       syncWritePacket(pro::kGoalPosition, 4,
                       {{1, le32(0)}, {2, le32(125000)}, {3, le32(-125000)}, {4, le32(250961)},
                        {5, le32(-151875)}, {6, le32(151875)}}).value(),
       "FF FF FD 00 FE 25 00 83 54 02 04 00 01 00 00 00 00 02 48 E8 01 00 03 B8 17 FE FF 04 51 D4 03 00 05 "
       "BD AE FD FF 06 43 51 02 00 D4 B4"},
      {"V16 sync write torque",
       syncWritePacket(pro::kTorqueEnable, 1, {{1, {1}}, {2, {1}}, {3, {1}}, {4, {1}}, {5, {1}}, {6, {1}}}).value(),
       "FF FF FD 00 FE 13 00 83 32 02 01 00 01 01 02 01 03 01 04 01 05 01 06 01 29 40"},
      {"V17 stuffed status", statusPacket(1, 0, le32(-131073)), "FF FF FD 00 01 09 00 55 00 FF FF FD FD FF DA 9E"},
      {"V18 data limit error", statusPacket(1, 0x06), "FF FF FD 00 01 04 00 55 06 B5 0C"},
      {"V19 crc error", statusPacket(1, 0x03), "FF FF FD 00 01 04 00 55 03 AB 0C"},
      {"V20 access error", statusPacket(3, 0x07), "FF FF FD 00 03 04 00 55 07 43 0C"},
      {"V21 alert", statusPacket(1, kErrorAlert), "FF FF FD 00 01 04 00 55 80 A2 8F"},
      {"V22 read hardware error", readPacket(1, pro::kHardwareErrorStatus, 1), "FF FF FD 00 01 07 00 02 7C 03 01 00 0A EB"},
      {"V23 reboot ID3", rebootPacket(3), "FF FF FD 00 03 03 00 08 2C E6"},
      {"V24 goal velocity", writePacket(1, pro::kGoalVelocity, le32(17000)), "FF FF FD 00 01 09 00 03 58 02 68 42 00 00 06 8C"},
  };
}

TEST(PacketVectors, EncodeIsByteExact) {
  for (const Vector& v : vectors()) {
    std::vector<std::uint8_t> out;
    ASSERT_EQ(encode(v.packet, out), EncodeStatus::ok) << v.name;
    EXPECT_EQ(toHex(out), toHex(hex(v.bytes))) << v.name;
  }
}

TEST(PacketVectors, DecodeGivesThePacketBack) {
  for (const Vector& v : vectors()) {
    Packet decoded;
    ASSERT_EQ(decodeFrame(hex(v.bytes), decoded), ParseResult::packet) << v.name;
    EXPECT_EQ(decoded, v.packet) << v.name;
  }
}

TEST(PacketVectors, StuffedStatusUnstuffsToTheOriginalValue) {
  Packet decoded;
  ASSERT_EQ(decodeFrame(hex("FF FF FD 00 01 09 00 55 00 FF FF FD FD FF DA 9E"), decoded), ParseResult::packet);
  ASSERT_EQ(decoded.params.size(), 4u);
  EXPECT_EQ(static_cast<std::int32_t>(readLe32(decoded.params.data())), -131073);
}

TEST(Stuffing, InsertsAfterEveryPatternAndRoundTrips) {
  const auto original = hex("FF FF FD FD FF FF FD FF FF FD");
  const auto stuffed = addStuffing(original.data(), original.size());
  EXPECT_EQ(toHex(stuffed), "FF FF FD FD FD FF FF FD FD FF FF FD FD");
  EXPECT_EQ(removeStuffing(stuffed.data(), stuffed.size()), original);
}

TEST(Stuffing, LeavesOtherBytesAlone) {
  const auto original = hex("FF FD FF FF 00 FD FD FF");
  EXPECT_EQ(addStuffing(original.data(), original.size()), original);
  EXPECT_EQ(removeStuffing(original.data(), original.size()), original);
}

TEST(Encode, RefusesReservedIds) {
  std::vector<std::uint8_t> out;
  EXPECT_EQ(encode(pingPacket(0xFD), out), EncodeStatus::invalid_id);
  EXPECT_EQ(encode(pingPacket(0xFF), out), EncodeStatus::invalid_id);
  EXPECT_TRUE(out.empty());
}

TEST(Encode, RefusesFramesOverTheCap) {
  std::vector<std::uint8_t> out;
  EXPECT_EQ(encode(writePacket(1, 0, std::vector<std::uint8_t>(1014, 0x11)), out), EncodeStatus::too_long);
  EXPECT_EQ(encode(writePacket(1, 0, std::vector<std::uint8_t>(1012, 0x11)), out), EncodeStatus::ok);
  EXPECT_EQ(out.size(), kMaxFrameBytes);
}

TEST(Encode, SyncWriteRejectsAnEntryOfTheWrongLength) {
  EXPECT_FALSE(syncWritePacket(pro::kGoalPosition, 4, {{1, le32(0)}, {2, {1, 2}}}).has_value());
  EXPECT_TRUE(syncWritePacket(pro::kGoalPosition, 4, {{1, le32(0)}, {2, le32(1)}}).has_value());
}

TEST(ErrorByte, NamesAndAlertBit) {
  EXPECT_STREQ(errorNumberName(0x06), "data limit error");
  EXPECT_STREQ(errorNumberName(0x80 | 0x03), "CRC error");
  EXPECT_STREQ(errorNumberName(0x80), "none");
  EXPECT_STREQ(errorNumberName(0x7F), "unknown error");
}

TEST(Instructions, KnownCodesOnly) {
  EXPECT_TRUE(isKnownInstruction(0x55));
  EXPECT_TRUE(isKnownInstruction(0x83));
  EXPECT_FALSE(isKnownInstruction(0x00));
  EXPECT_FALSE(isKnownInstruction(0x07));
  EXPECT_FALSE(isKnownInstruction(0xFF));
  EXPECT_STREQ(to_string(Instruction::sync_write), "sync_write");
}

}  // namespace
}  // namespace ik6r::dxl
