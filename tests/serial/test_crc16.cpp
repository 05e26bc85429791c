#include "ik6r/dxl/crc16.hpp"

#include <gtest/gtest.h>

#include <string>

#include "dxl_test_util.hpp"

namespace ik6r::dxl {
namespace {

TEST(Crc16, CheckValueOfTheCatalogue) {
  const std::string text = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), 0xFEE8);
}

TEST(Crc16, TableMatchesTheReferenceEntries) {
  // From a zero register, the CRC of the single byte i is the table entry T[i].
  const std::uint8_t one[] = {0x01}, two[] = {0x02}, three[] = {0x03};
  EXPECT_EQ(crc16(one, 1), 0x8005);
  EXPECT_EQ(crc16(two, 1), 0x800F);
  EXPECT_EQ(crc16(three, 1), 0x000A);
}

TEST(Crc16, PingFrameOfTheManual) {
  const auto frame = test::hex("FF FF FD 00 01 03 00 01 19 4E");
  EXPECT_EQ(crc16(frame.data(), frame.size() - 2), 0x4E19);
}

TEST(Crc16, IncrementalEqualsOneShot) {
  const auto frame = test::hex("FF FF FD 00 FE 0D 00 82 63 02 04 00 01 02 03 04 05 06");
  const std::uint16_t whole = crc16(frame.data(), frame.size());
  const std::uint16_t first = crc16(frame.data(), 5);
  EXPECT_EQ(crc16(frame.data() + 5, frame.size() - 5, first), whole);
  EXPECT_EQ(whole, 0xBA40);
}

}  // namespace
}  // namespace ik6r::dxl
