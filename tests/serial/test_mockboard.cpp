// The command-line contract of ik6r-mockboard (the server and the backend tests rely on it).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cmath>

#include "ik6r/dxl/bus.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/transport.hpp"
#include "mockboard_process.hpp"

namespace ik6r::dxl {
namespace {

using test::jsonField;
using test::jsonNumbers;
using test::MockBoardProcess;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(MockBoardCli, HelpExitsZero) {
  const auto r = test::runToEnd({"--help"}, std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--pty"), std::string::npos);
  EXPECT_NE(r.out.find("--control"), std::string::npos);
  EXPECT_NE(r.out.find("--wire-baud N"), std::string::npos);
}

TEST(MockBoardCli, BadFlagsExitTwoWithALine) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--bogus"}, {"--initial-deg", "1,2,3"}, {"--initial-deg", "a,b,c,d,e,f"},
        {"--pty", "--listen", "tcp://127.0.0.1:0"}, {"--arm", "no-such-arm"}, {"--seed", "-4"}, {"--fault", "9"}, {"--model-number", "1"},
        {"--listen"}, {"--wire-baud", "1200"}, {"--wire-baud", "fast"}}) {
    const auto r = test::runToEnd(args, std::chrono::seconds(20));
    EXPECT_EQ(r.exit_code, 2) << args[0];
    EXPECT_FALSE(r.err.empty()) << args[0];
  }
}

TEST(MockBoardCli, PtyPrintsTheSlavePathFirstAndServesTheBus) {
  MockBoardProcess mock;
  EXPECT_EQ(mock.endpoint().rfind("/dev/pts/", 0), 0u) << mock.endpoint();
  struct stat st {};
  EXPECT_EQ(::lstat(mock.link().c_str(), &st), 0);
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  for (std::uint8_t id = 1; id <= 6; ++id) {
    const Reply r = bus.ping(id);
    ASSERT_TRUE(r.ok()) << int(id) << " " << to_string(r.status);
  }
  EXPECT_EQ(readLe16(bus.ping(2).data.data()), 54024);
  EXPECT_EQ(readLe16(bus.ping(6).data.data()), 51200);
  EXPECT_FALSE(bus.ping(7).ok());
}

TEST(MockBoardCli, DefaultAndGivenInitialPositions) {
  MockBoardProcess mock;
  const auto present = jsonNumbers(jsonField(mock.control("stats"), "present_rad"));
  ASSERT_EQ(present.size(), 6u);
  const double expected[6] = {0, 90, 90, 0, 45, 0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(present[std::size_t(i)], expected[i] * kDeg, 1e-4) << i;

  MockBoardProcess other({"--initial-deg", "10,20,30,-40,50,-60"});
  const auto given = jsonNumbers(jsonField(other.control("stats"), "present_rad"));
  const double want[6] = {10, 20, 30, -40, 50, -60};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(given[std::size_t(i)], want[i] * kDeg, 1e-4) << i;
}

TEST(MockBoardCli, ListenServesTcpAndANewClientReplacesTheOld) {
  MockBoardProcess mock({}, true);
  EXPECT_EQ(mock.endpoint().rfind("tcp://127.0.0.1:", 0), 0u) << mock.endpoint();
  PortStatus opened;
  std::unique_ptr<Transport> first;
  opened = openTransport(mock.endpoint(), 1000000, first);
  ASSERT_TRUE(opened.ok() && first) << opened;
  Bus bus1(*first, std::chrono::milliseconds(200));
  ASSERT_TRUE(bus1.ping(1).ok());
  std::unique_ptr<Transport> second;
  opened = openTransport(mock.endpoint(), 1000000, second);
  ASSERT_TRUE(opened.ok() && second) << opened;
  Bus bus2(*second, std::chrono::milliseconds(500));
  ASSERT_TRUE(test::waitUntil([&] { return bus2.ping(3).ok(); }));
  EXPECT_EQ(bus1.ping(1).status, TxStatus::link_down);  // the old connection was closed
}

TEST(MockBoardCli, ControlCommandsReplyOkOrError) {
  MockBoardProcess mock;
  EXPECT_EQ(mock.control("drop 0"), "ok");
  EXPECT_EQ(mock.control("corrupt 0"), "ok");
  EXPECT_EQ(mock.control("latency 0"), "ok");
  EXPECT_EQ(mock.control("fault 3"), "ok");
  EXPECT_EQ(mock.control("reboot 3"), "ok");
  EXPECT_EQ(mock.control("path"), mock.endpoint());
  EXPECT_EQ(mock.control("fault 99").rfind("error ", 0), 0u);
  EXPECT_EQ(mock.control("latency -1").rfind("error ", 0), 0u);
  EXPECT_EQ(mock.control("frobnicate").rfind("error ", 0), 0u);
  const std::string stats = mock.control("stats");
  for (const char* key : {"goal_writes", "torque", "present_rad", "goal_rad", "instructions"})
    EXPECT_FALSE(jsonField(stats, key).empty()) << key << " in " << stats;
}

TEST(MockBoardCli, FaultSetsAlertAndHardwareErrorUntilReboot) {
  MockBoardProcess mock;
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  ASSERT_EQ(mock.control("fault 2"), "ok");
  Reply r = bus.read(2, pro::kHardwareErrorStatus, 1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.error & kErrorAlert, kErrorAlert);
  ASSERT_EQ(r.data.size(), 1u);
  EXPECT_EQ(r.data[0], pro::kErrorOverload);
  ASSERT_EQ(mock.control("reboot 2"), "ok");
  r = bus.read(2, pro::kHardwareErrorStatus, 1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.error, 0);
  ASSERT_EQ(r.data.size(), 1u);
  EXPECT_EQ(r.data[0], 0);
}

TEST(MockBoardCli, UnplugClosesThePtyAndPlugMakesANewOneBehindTheLink) {
  MockBoardProcess mock;
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.link(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  ASSERT_TRUE(bus.ping(1).ok());
  ASSERT_EQ(mock.control("unplug"), "ok");
  EXPECT_EQ(bus.ping(1).status, TxStatus::link_down);
  EXPECT_EQ(jsonField(mock.control("stats"), "plugged"), "false");
  ASSERT_EQ(mock.control("plug"), "ok");
  EXPECT_FALSE(mock.readLine(std::chrono::seconds(10)).empty());  // the new slave path
  std::unique_ptr<Transport> again;
  opened = openTransport(mock.link(), 1000000, again);
  ASSERT_TRUE(opened.ok() && again) << opened;
  Bus bus2(*again, std::chrono::milliseconds(200));
  EXPECT_TRUE(bus2.ping(1).ok());
}

TEST(MockBoardCli, TcpUnplugRefusesClientsUntilPlugOnTheSamePort) {
  MockBoardProcess mock({}, true);
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  ASSERT_TRUE(bus.ping(1).ok());
  ASSERT_EQ(mock.control("unplug"), "ok");
  EXPECT_EQ(bus.ping(1).status, TxStatus::link_down);
  std::unique_ptr<Transport> none;
  EXPECT_EQ(openTransport(mock.endpoint(), 1000000, none).code, PortCode::open_failed);
  ASSERT_EQ(mock.control("plug"), "ok");
  EXPECT_EQ(mock.readLine(std::chrono::seconds(10)), mock.endpoint());
  std::unique_ptr<Transport> again;
  opened = openTransport(mock.endpoint(), 1000000, again);
  ASSERT_TRUE(opened.ok() && again) << opened;
  Bus bus2(*again, std::chrono::milliseconds(500));
  EXPECT_TRUE(test::waitUntil([&] { return bus2.ping(1).ok(); }));
}

TEST(MockBoardCli, RecordsEveryInstructionAsJsonLines) {
  MockBoardProcess mock;
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  ASSERT_TRUE(bus.ping(1).ok());
  ASSERT_EQ(bus.syncWrite(pro::kGoalPosition, 4, {{1, le32(1000)}, {2, le32(2000)}}), TxStatus::ok);
  std::vector<Reply> replies;
  ASSERT_EQ(bus.syncRead(pro::kPresentPosition, 4, {1, 2}, replies), TxStatus::ok);
  std::vector<std::string> lines;
  ASSERT_TRUE(test::waitUntil([&] {
    lines = mock.recordLines();
    return lines.size() >= 3;
  }));
  EXPECT_NE(lines[0].find("\"inst\":\"ping\""), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("\"goal\":false"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("\"inst\":\"sync_write\""), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("\"goal\":true"), std::string::npos) << lines[1];
  const auto goals = jsonNumbers(jsonField(lines[1], "goal_rad"));
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_NEAR(goals[0], 1000 * 3.14159265358979323846 / 250961, 1e-9);
  EXPECT_NE(lines[2].find("\"inst\":\"sync_read\""), std::string::npos) << lines[2];
  EXPECT_FALSE(jsonField(lines[2], "t").empty());
}

std::string readLink(const std::string& path) {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink(path.c_str(), buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, std::size_t(n)) : std::string();
}

std::uint32_t modelInformation(Bus& bus, std::uint8_t id) {
  const Reply r = bus.read(id, pro::kModelInformation, 4);
  EXPECT_TRUE(r.ok()) << int(id) << " " << to_string(r.status);
  return r.ok() && r.data.size() == 4 ? readLe32(r.data.data()) : 0;
}

// The stable name a driver reopens: always the current slave, gone while unplugged (as udev
// removes /dev/serial/by-id/... with the adapter) and at exit, never a stale /dev/pts/N.
TEST(MockBoardCli, LinkFollowsTheSlaveAcrossPlugAndGoesAtExit) {
  MockBoardProcess mock;
  EXPECT_EQ(readLink(mock.link()), mock.endpoint());
  ASSERT_EQ(mock.control("unplug"), "ok");
  struct stat st {};
  EXPECT_NE(::lstat(mock.link().c_str(), &st), 0);
  ASSERT_EQ(mock.control("plug"), "ok");
  const std::string slave = mock.readLine(std::chrono::seconds(10));
  ASSERT_EQ(slave.rfind("/dev/pts/", 0), 0u) << slave;
  EXPECT_EQ(readLink(mock.link()), slave);
  EXPECT_NE(::lstat((mock.link() + ".tmp").c_str(), &st), 0);  // renewed by rename, no leftover
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.link(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  EXPECT_TRUE(bus.ping(4).ok());
  transport.reset();
  mock.kill(SIGTERM);
  EXPECT_NE(::lstat(mock.link().c_str(), &st), 0);
  EXPECT_EQ(errno, ENOENT);
}

// Two boards given one --link (a misconfiguration): the later one owns it, and the earlier one
// leaving does not take it away.
TEST(MockBoardCli, ALinkReplacedByAnotherBoardIsLeftToIt) {
  const test::ScopedTempDir scoped;
  const std::string shared = scoped.path + "/bus";
  MockBoardProcess first({"--link", shared});
  EXPECT_EQ(readLink(shared), first.endpoint());
  MockBoardProcess second({"--link", shared});
  EXPECT_EQ(readLink(shared), second.endpoint());
  first.kill(SIGTERM);
  EXPECT_EQ(readLink(shared), second.endpoint());
  second.kill(SIGTERM);
  struct stat st {};
  EXPECT_NE(::lstat(shared.c_str(), &st), 0);
}

// The session nonce a reconnecting driver checks: in Model Information (address 2, 4 bytes,
// read-only), the same on every motor of one board, kept across unplug/plug.
TEST(MockBoardCli, ModelInformationCarriesTheSessionNonce) {
  MockBoardProcess mock({"--nonce", "305419896"});  // 0x12345678
  EXPECT_EQ(jsonField(mock.control("stats"), "nonce"), "305419896");
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.link(), 1000000, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  for (std::uint8_t id = 1; id <= 6; ++id) EXPECT_EQ(modelInformation(bus, id), 0x12345678u) << int(id);
  const Reply w = bus.write(1, pro::kModelInformation, le32(7));
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w.error, static_cast<std::uint8_t>(ErrorNumber::access));
  ASSERT_EQ(mock.control("unplug"), "ok");
  ASSERT_EQ(mock.control("plug"), "ok");
  std::unique_ptr<Transport> again;
  opened = openTransport(mock.link(), 1000000, again);
  ASSERT_TRUE(opened.ok() && again) << opened;
  Bus bus2(*again, std::chrono::milliseconds(200));
  EXPECT_EQ(modelInformation(bus2, 3), 0x12345678u);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--nonce"}, {"--nonce", "0"}, {"--nonce", "4294967296"}, {"--nonce", "x"}}) {
    const auto r = test::runToEnd(args, std::chrono::seconds(20));
    EXPECT_EQ(r.exit_code, 2) << args.back();
  }
}

TEST(MockBoardCli, EachBoardPicksItsOwnNonce) {
  MockBoardProcess a, b;
  PortStatus opened;
  std::unique_ptr<Transport> ta;
  opened = openTransport(a.link(), 1000000, ta);
  ASSERT_TRUE(opened.ok() && ta) << opened;
  std::unique_ptr<Transport> tb;
  opened = openTransport(b.link(), 1000000, tb);
  ASSERT_TRUE(opened.ok() && tb) << opened;
  Bus bus_a(*ta, std::chrono::milliseconds(200));
  Bus bus_b(*tb, std::chrono::milliseconds(200));
  const std::uint32_t na = modelInformation(bus_a, 1);
  const std::uint32_t nb = modelInformation(bus_b, 1);
  EXPECT_NE(na, 0u);
  EXPECT_NE(nb, 0u);
  EXPECT_NE(na, nb);
  EXPECT_EQ(jsonField(a.control("stats"), "nonce"), std::to_string(na));
}

TEST(MockBoardCli, SigtermExitsCleanly) {
  MockBoardProcess mock;
  mock.kill(SIGTERM);
  EXPECT_TRUE(WIFEXITED(mock.lastExitStatus()));
  EXPECT_EQ(WEXITSTATUS(mock.lastExitStatus()), 0);
}

// The wire-time model (--wire-baud): a status comes back only after the request, the Return
// Delay Time and its own bytes have been on the wire at 10 bits a byte. Lower bounds are the
// arithmetic; upper bounds are loose (a loaded machine only ever adds time).
TEST(MockBoardWire, RepliesTakeTheWireTimeOfTheBaud) {
  MockBoardProcess mock({"--wire-baud", "57600"});
  EXPECT_EQ(jsonField(mock.control("stats"), "wire_baud"), "57600");
  PortStatus opened;
  std::unique_ptr<Transport> transport;
  opened = openTransport(mock.endpoint(), 57600, transport);
  ASSERT_TRUE(opened.ok() && transport) << opened;
  Bus bus(*transport, std::chrono::milliseconds(200));
  const std::vector<std::uint8_t> ids{1, 2, 3, 4, 5, 6};
  std::vector<Reply> replies;
  const double byte_s = 10.0 / 57600;
  // V14 is 20 bytes out; each status of 12 data bytes is 23 bytes back.
  const double feedback_wire_s = (20 + 6 * 23) * byte_s;
  auto timedSyncRead = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(bus.syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, ids, replies), TxStatus::ok);
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const Reply& r : replies) EXPECT_TRUE(r.ok()) << to_string(r.status);
    return took;
  };
  // Factory Return Delay Time 250 = 500 us before each of the six statuses.
  double took = timedSyncRead();
  EXPECT_GE(took, feedback_wire_s + 6 * 500e-6 - 0.5e-3);
  EXPECT_LT(took, feedback_wire_s + 0.1);
  for (std::uint8_t id : ids) ASSERT_TRUE(bus.write(id, pro::kReturnDelayTime, {0}).ok());
  took = timedSyncRead();
  EXPECT_GE(took, feedback_wire_s - 0.5e-3);
  EXPECT_LT(took, feedback_wire_s + 0.1);
  // A sync write still on the wire (44 bytes, no reply) delays the read that follows it.
  Bus::Entries goals;
  for (std::uint8_t id : ids) goals.push_back({id, le32(0)});
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(bus.syncWrite(pro::kGoalPosition, 4, goals), TxStatus::ok);
  ASSERT_EQ(bus.syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, ids, replies), TxStatus::ok);
  took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const Reply& r : replies) EXPECT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_GE(took, (44 + 20 + 6 * 23) * byte_s - 0.5e-3);
  // Off again: the bytes pass as fast as the pty takes them.
  ASSERT_EQ(mock.control("wire-baud 0"), "ok");
  EXPECT_EQ(jsonField(mock.control("stats"), "wire_baud"), "0");
  EXPECT_LT(timedSyncRead(), feedback_wire_s);
  EXPECT_EQ(mock.control("wire-baud 1200").rfind("error ", 0), 0u);
}

}  // namespace
}  // namespace ik6r::dxl
