// Bus transactions against the real ik6r-mockboard process over a pty.
#include "ik6r/dxl/bus.hpp"

#include <gtest/gtest.h>

#include "ik6r/dxl/control_table.hpp"
#include "mockboard_process.hpp"

namespace ik6r::dxl {
namespace {

using test::MockBoardProcess;

struct Connected {
  MockBoardProcess mock;
  std::unique_ptr<Transport> transport;
  std::unique_ptr<Bus> bus;
  explicit Connected(std::vector<std::string> extra = {}, std::chrono::milliseconds margin = std::chrono::milliseconds(300))
      : mock(std::move(extra)) {
    const PortStatus opened = openTransport(mock.endpoint(), 1000000, transport);
    if (!opened.ok()) throw std::runtime_error(opened.message);  // a fixture's set-up
    bus = std::make_unique<Bus>(*transport, margin);
  }
};

TEST(Bus, ReadWriteRoundTrip) {
  Connected c;
  Reply r = c.bus->write(4, pro::kReturnDelayTime, {0});
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(r.error, 0);
  r = c.bus->read(4, pro::kReturnDelayTime, 1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.data, std::vector<std::uint8_t>{0});
  r = c.bus->read(1, pro::kModelNumber, 2);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(readLe16(r.data.data()), 53768);
}

TEST(Bus, MotorSideErrorsComeBackInTheErrorByte) {
  Connected c;
  ASSERT_TRUE(c.bus->write(1, pro::kTorqueEnable, {1}).ok());
  // Beyond the Max Position Limit: Data Limit Error (vector V18 of test_packet.cpp), nothing moves.
  Reply r = c.bus->write(1, pro::kGoalPosition, le32(250962));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.error, static_cast<std::uint8_t>(ErrorNumber::data_limit));
  // EEPROM with torque on: Access Error.
  r = c.bus->write(1, pro::kMaxPositionLimit, le32(1000));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.error, static_cast<std::uint8_t>(ErrorNumber::access));
}

TEST(Bus, BroadcastWriteWaitsForNoReply) {
  // With a 5 s reply margin, waiting for a (never coming) reply would take 5 s.
  Connected c({}, std::chrono::milliseconds(5000));
  const auto t0 = std::chrono::steady_clock::now();
  const Reply r = c.bus->write(kBroadcastId, pro::kTorqueEnable, {1});  // V7
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_TRUE(r.ok());
  EXPECT_LT(took, std::chrono::milliseconds(2500));
  ASSERT_TRUE(test::waitUntil([&] { return test::jsonField(c.mock.control("stats"), "torque").find("false") == std::string::npos; }));
  // And the mock really sent nothing: the next read gets its own reply, not a stray one.
  EXPECT_EQ(c.bus->counters().foreign, 0u);
  EXPECT_TRUE(c.bus->read(1, pro::kTorqueEnable, 1).ok());
  EXPECT_EQ(c.bus->counters().foreign, 0u);
}

TEST(Bus, SyncReadReturnsEveryMotorInOrder) {
  Connected c;
  std::vector<Reply> replies;
  ASSERT_EQ(c.bus->syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, {1, 2, 3, 4, 5, 6}, replies), TxStatus::ok);
  ASSERT_EQ(replies.size(), 6u);
  for (const Reply& r : replies) {
    EXPECT_TRUE(r.ok());
    EXPECT_EQ(r.data.size(), 12u);
  }
  // J2 starts at 90 deg = 125481 pulses.
  EXPECT_EQ(static_cast<std::int32_t>(readLe32(replies[1].data.data())), 125481);
}

TEST(Bus, CorruptAndDroppedRepliesAreReportedNotTrusted) {
  Connected c({}, std::chrono::milliseconds(100));
  ASSERT_EQ(c.mock.control("corrupt 1"), "ok");
  Reply r = c.bus->read(1, pro::kPresentPosition, 4);
  EXPECT_EQ(r.status, TxStatus::corrupt);
  EXPECT_EQ(c.bus->counters().bad_crc, 1u);
  ASSERT_EQ(c.mock.control("drop 1"), "ok");
  r = c.bus->read(1, pro::kPresentPosition, 4);
  EXPECT_EQ(r.status, TxStatus::timeout);
  std::vector<Reply> replies;
  ASSERT_EQ(c.mock.control("drop 1"), "ok");
  ASSERT_EQ(c.bus->syncRead(pro::kPresentPosition, 4, {1, 2, 3}, replies), TxStatus::ok);
  EXPECT_EQ(replies[0].status, TxStatus::timeout);
  EXPECT_TRUE(replies[1].ok());
  EXPECT_TRUE(replies[2].ok());
  EXPECT_TRUE(c.bus->read(1, pro::kPresentPosition, 4).ok());  // and the bus recovers
}

TEST(Bus, TruncatedAndNoisyRepliesResync) {
  Connected c({}, std::chrono::milliseconds(100));
  ASSERT_EQ(c.mock.control("truncate 1"), "ok");
  EXPECT_FALSE(c.bus->read(2, pro::kPresentPosition, 4).ok());
  EXPECT_TRUE(c.bus->read(2, pro::kPresentPosition, 4).ok());
  ASSERT_EQ(c.mock.control("junk 3"), "ok");
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(c.bus->read(2, pro::kPresentPosition, 4).ok()) << k;
}

TEST(Bus, EchoedInstructionsAreSkipped) {
  Connected c({"--echo"});
  const Reply r = c.bus->read(3, pro::kModelNumber, 2);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(readLe16(r.data.data()), 54024);
  EXPECT_GE(c.bus->counters().echoes, 1u);
}

TEST(Bus, LateReplyIsNeverCreditedToTheNextRequest) {
  Connected c({}, std::chrono::milliseconds(50));
  ASSERT_EQ(c.mock.control("latency 150"), "ok");
  EXPECT_EQ(c.bus->read(1, pro::kPresentPosition, 4).status, TxStatus::timeout);
  ASSERT_EQ(c.mock.control("latency 0"), "ok");
  Bus patient(*c.transport, std::chrono::milliseconds(1000));
  const Reply r = patient.read(1, pro::kTorqueEnable, 1);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(r.data.size(), 1u);
}

// Reply deadlines follow the baud (DynamixelSDK's rule): the wire time of the request and the
// statuses, each status's Return Delay Time, the margin, and counted from when requests written
// before (sync writes, which have no reply) have left the wire. Against the mock's wire-time
// model at 57,600 baud: 30 sync writes of six goals (1,320 bytes, 229 ms) and then a sync read
// of the feedback block (158 bytes, 27.4 ms) with a 100 ms margin. Counted from the read's own
// write() the reply would be 127 ms past a 130 ms deadline; counted from the end of the queue
// it has 103 ms to spare (margin and return delays, slack for a loaded machine).
TEST(Bus, DeadlinesFollowTheBaudAndWhatIsStillOnTheWire) {
  MockBoardProcess mock({"--wire-baud", "57600"});
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 57600, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(100));
  const std::vector<std::uint8_t> ids{1, 2, 3, 4, 5, 6};
  for (std::uint8_t id : ids) ASSERT_TRUE(bus.write(id, pro::kReturnDelayTime, {0}).ok());
  Bus::Entries goals;
  for (std::uint8_t id : ids) goals.push_back({id, le32(0)});  // torque off: the motors ignore them
  std::vector<Reply> replies;
  for (int k = 0; k < 3; ++k) {
    for (int w = 0; w < 30; ++w) ASSERT_EQ(bus.syncWrite(pro::kGoalPosition, 4, goals), TxStatus::ok);
    ASSERT_EQ(bus.syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, ids, replies), TxStatus::ok);
    for (const Reply& r : replies) EXPECT_TRUE(r.ok()) << "round " << k << ": " << to_string(r.status);
  }
  EXPECT_EQ(bus.counters().timeouts, 0u);
}

TEST(Bus, LinkDownWhenTheBoardGoesAway) {
  Connected c;
  ASSERT_TRUE(c.bus->ping(1).ok());
  c.mock.kill(SIGKILL);
  EXPECT_EQ(c.bus->ping(1).status, TxStatus::link_down);
  std::vector<Reply> replies;
  EXPECT_EQ(c.bus->syncRead(pro::kPresentPosition, 4, {1, 2}, replies), TxStatus::link_down);
}

}  // namespace
}  // namespace ik6r::dxl
