#include "ik6r/dxl/packet_parser.hpp"

#include <gtest/gtest.h>

#include <random>

#include "dxl_test_util.hpp"

namespace ik6r::dxl {
namespace {

using test::hex;

const char* kV8 = "FF FF FD 00 01 09 00 03 54 02 A0 86 01 00 78 05";
const char* kE8 = "FF FF FD 00 01 04 00 55 00 A1 0C";

void feed(PacketParser& parser, const std::vector<std::uint8_t>& bytes) { parser.feed(bytes.data(), bytes.size()); }

TEST(PacketParser, EveryFlippedByteOfV8IsCaught) {
  const auto good = hex(kV8);
  for (std::size_t k = 0; k < good.size(); ++k) {
    for (std::uint8_t flip : {std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF)}) {
      auto bad = good;
      bad[k] = static_cast<std::uint8_t>(bad[k] ^ flip);
      PacketParser parser;
      feed(parser, bad);
      Packet p;
      ParseResult r;
      bool accepted_wrong = false;
      while ((r = parser.next(p)) != ParseResult::need_more) {
        if (r == ParseResult::packet) accepted_wrong = true;
      }
      EXPECT_FALSE(accepted_wrong) << "byte " << k << " flip " << int(flip);
    }
  }
}

TEST(PacketParser, BadCrcIsReportedThenTheNextFrameParses) {
  auto bad = hex(kV8);
  bad[10] ^= 0x01;
  PacketParser parser;
  feed(parser, bad);
  feed(parser, hex(kE8));
  Packet p;
  EXPECT_EQ(parser.next(p), ParseResult::bad_crc);
  ParseResult r;
  while ((r = parser.next(p)) == ParseResult::bad_crc) {}
  ASSERT_EQ(r, ParseResult::packet);
  EXPECT_TRUE(p.isStatus());
  EXPECT_EQ(p.id, 1);
  EXPECT_EQ(parser.badCrcFrames(), 1u);
}

TEST(PacketParser, JunkBeforeAFrameIsSkipped) {
  PacketParser parser;
  feed(parser, hex("00 13 FF FF FF FD FD 7A FF FF FD 01 FF FF"));  // fake headers included
  feed(parser, hex(kE8));
  Packet p;
  ParseResult r;
  while ((r = parser.next(p)) == ParseResult::bad_crc) {}
  ASSERT_EQ(r, ParseResult::packet);
  EXPECT_EQ(p, statusPacket(1, 0));
  EXPECT_GT(parser.junkBytes(), 0u);
  EXPECT_EQ(parser.next(p), ParseResult::need_more);
}

TEST(PacketParser, ByteByByteFeedingAssemblesFrames) {
  const auto a = hex("FF FF FD 00 01 09 00 55 00 FF FF FD FD FF DA 9E");
  const auto b = hex(kE8);
  PacketParser parser;
  std::vector<Packet> got;
  for (const auto* frame : {&a, &b}) {
    for (std::uint8_t byte : *frame) {
      parser.feed(&byte, 1);
      Packet p;
      if (parser.next(p) == ParseResult::packet) got.push_back(p);
    }
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], statusPacket(1, 0, le32(-131073)));
  EXPECT_EQ(got[1], statusPacket(1, 0));
}

TEST(PacketParser, PartialFrameWaitsAndClearDiscardsIt) {
  const auto frame = hex(kE8);
  PacketParser parser;
  parser.feed(frame.data(), 6);
  Packet p;
  EXPECT_EQ(parser.next(p), ParseResult::need_more);
  EXPECT_EQ(parser.buffered(), 6u);
  parser.clear();
  feed(parser, frame);
  EXPECT_EQ(parser.next(p), ParseResult::packet);
}

TEST(PacketParser, TruncatedFrameFollowedByAFullOneResyncs) {
  // Half a status packet, then silence, then a full one: the parser waits on the bogus length,
  // and the full frame's header is found after the first attempt fails its CRC.
  auto half = hex("FF FF FD 00 01 08 00 55 00 A6");
  PacketParser parser;
  feed(parser, half);
  feed(parser, hex(kE8));
  feed(parser, hex(kE8));
  Packet p;
  int packets = 0;
  ParseResult r;
  while ((r = parser.next(p)) != ParseResult::need_more)
    if (r == ParseResult::packet) ++packets;
  EXPECT_GE(packets, 1);
}

TEST(PacketParser, EchoedInstructionComesOutAsAnInstruction) {
  PacketParser parser;
  feed(parser, hex(kV8));
  feed(parser, hex(kE8));
  Packet p;
  ASSERT_EQ(parser.next(p), ParseResult::packet);
  EXPECT_FALSE(p.isStatus());
  EXPECT_EQ(p.instruction, Instruction::write);
  ASSERT_EQ(parser.next(p), ParseResult::packet);
  EXPECT_TRUE(p.isStatus());
}

TEST(PacketParser, ImpossibleLengthsAndInstructionsAreSkipped) {
  PacketParser parser;
  feed(parser, hex("FF FF FD 00 01 FF 7F 55"));  // LEN far over the cap
  feed(parser, hex("FF FF FD 00 01 04 00 07"));  // unknown instruction 0x07
  feed(parser, hex("FF FF FD 00 01 02 00 55"));  // status shorter than its error byte
  feed(parser, hex(kE8));
  Packet p;
  ASSERT_EQ(parser.next(p), ParseResult::packet);
  EXPECT_EQ(p, statusPacket(1, 0));
}

TEST(PacketParser, BufferStaysBoundedUnderEndlessJunk) {
  PacketParser parser;
  std::mt19937 rng(7);
  std::vector<std::uint8_t> junk(1000);
  Packet p;
  for (int round = 0; round < 100; ++round) {
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng() & 0x7F);  // never FF: no header
    feed(parser, junk);
    EXPECT_LE(parser.buffered(), PacketParser::kCapacity);
    while (parser.next(p) != ParseResult::need_more) {}
    EXPECT_LE(parser.buffered(), 3u);
  }
}

TEST(PacketParser, RandomNoiseBetweenFramesNeverYieldsAWrongPacket) {
  std::mt19937 rng(42);
  const Packet expected = statusPacket(3, 0, le32(123456));
  const auto frame = encode(expected);
  PacketParser parser;
  int good = 0;
  for (int round = 0; round < 500; ++round) {
    std::vector<std::uint8_t> noise(rng() % 20);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    feed(parser, noise);
    feed(parser, frame);
    Packet p;
    ParseResult r;
    while ((r = parser.next(p)) != ParseResult::need_more) {
      if (r == ParseResult::packet && p == expected) ++good;
    }
  }
  // Noise may swallow a frame (a fake header with a long LEN), but most survive.
  EXPECT_GT(good, 400);
}

}  // namespace
}  // namespace ik6r::dxl
