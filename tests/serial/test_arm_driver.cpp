// The arm driver against the real ik6r-mockboard process over a real pty. Every "nothing was
// sent" claim is checked on the frames the mock recorded, not on the driver's own word.
#include "ik6r/dxl/arm_driver.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <thread>

#include "ik6r/arm_description.hpp"
#include "ik6r/dxl/bus.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "mockboard_process.hpp"

namespace ik6r::dxl {
namespace {

using test::jsonField;
using test::jsonNumbers;
using test::MockBoardProcess;
using test::waitUntil;
using Joints6 = std::array<double, 6>;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kPulseH54 = 3.14159265358979323846 / 250961;
const Joints6 kMockStart = {0, 90 * kDeg, 90 * kDeg, 0, 45 * kDeg, 0};  // mock default pose

DriverConfig configFor(const MockBoardProcess& mock) {
  DriverConfig c;
  c.port = mock.port();
  c.arm = ik6r::paperArmDescription();
  c.cycle_hz = 100;
  // Generous on a loaded 2-core CI machine, so only the tests that cut the link see it lost;
  // a closed port is still seen at once (EOF), and the silent-board test tightens these.
  c.reply_margin_s = 0.1;
  c.lost_after_failed_cycles = 5;
  c.max_step_rad = 0.02;
  return c;
}

struct GoalFrame {
  double t = 0;
  std::vector<double> goal_rad;  // per ID present in the frame, in ID order
};

std::vector<GoalFrame> goalFrames(const std::vector<std::string>& lines, std::size_t from = 0) {
  std::vector<GoalFrame> frames;
  for (std::size_t k = from; k < lines.size(); ++k) {
    if (lines[k].find("\"goal\":true") == std::string::npos) continue;
    frames.push_back({std::stod(jsonField(lines[k], "t")), jsonNumbers(jsonField(lines[k], "goal_rad"))});
  }
  return frames;
}

void expectNear(const std::vector<double>& got, const Joints6& want, double tol, const char* what) {
  ASSERT_EQ(got.size(), 6u) << what;
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(got[i], want[i], tol) << what << " joint " << i + 1;
}

void expectNear(const Joints6& got, const Joints6& want, double tol, const char* what) {
  expectNear(std::vector<double>(got.begin(), got.end()), want, tol, what);
}

std::string describe(const ArmState& s) {
  return std::string("link=") + to_string(s.link) + " torque_on=" + std::to_string(s.torque_on) +
         " needs_rearm=" + std::to_string(s.needs_rearm) + " fault=" + std::to_string(s.fault) +
         " cycles=" + std::to_string(s.cycles) + " reconnects=" + std::to_string(s.reconnects) +
         " q1=" + std::to_string(s.motor[0].position) + " goal1=" + std::to_string(s.goal[0]) +
         " quality=" + std::to_string(s.link_quality) + " message='" + s.message + "'";
}

Joints6 presentOf(const ArmState& s) {
  Joints6 q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = s.motor[i].position;
  return q;
}

bool startArmed(ArmDriver& driver) {
  PortStatus result;
  if (!(result = driver.start()).ok()) {
    ADD_FAILURE() << result;
    return false;
  }
  if (!(result = driver.enableTorque()).ok()) {
    ADD_FAILURE() << result;
    return false;
  }
  return true;
}

TEST(ArmDriver, StartUpConfiguresWithoutMovingAnything) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  PortStatus result;
  ASSERT_TRUE((result = driver->start()).ok()) << result;
  ArmState s = driver->state();
  EXPECT_EQ(s.link, LinkState::connected);
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_FALSE(s.torque_on);
  EXPECT_FALSE(s.fault);
  expectNear(presentOf(s), kMockStart, 1e-5, "present");
  expectNear(s.goal, kMockStart, 1e-5, "goal := present");
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 20; })) << describe(driver->state());
  const std::string stats = mock.control("stats");
  for (double rd : jsonNumbers(jsonField(stats, "return_delay"))) EXPECT_EQ(rd, 0);
  const auto min = jsonNumbers(jsonField(stats, "min_limit_pulse"));
  const auto max = jsonNumbers(jsonField(stats, "max_limit_pulse"));
  ASSERT_EQ(min.size(), 6u);
  EXPECT_EQ(min[0], -125481);  // J1 +-90 deg
  EXPECT_EQ(max[0], 125481);
  EXPECT_EQ(min[1], 0);        // J2 0..180 deg
  EXPECT_EQ(max[1], 250961);
  EXPECT_EQ(min[5], -151875);  // J6 continuous: the H42's full range
  for (double t : jsonNumbers(jsonField(stats, "torque"))) EXPECT_EQ(t, 0);
  EXPECT_TRUE(goalFrames(mock.recordLines()).empty()) << "a goal was sent while disarmed";
  EXPECT_GT(driver->state().link_quality, 0.99);
  driver->stop();
  EXPECT_EQ(driver->state().link, LinkState::stopped);
}

TEST(ArmDriver, CommandsAreIgnoredWhileDisarmed) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  PortStatus result;
  ASSERT_TRUE((result = driver->start()).ok()) << result;
  Joints6 q = kMockStart;
  q[0] = 0.3;
  for (int k = 0; k < 5; ++k) driver->command(q);
  driver->hold();
  EXPECT_EQ(driver->state().ignored_commands, 5u);
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 20; })) << describe(driver->state());
  EXPECT_TRUE(goalFrames(mock.recordLines()).empty());
  EXPECT_EQ(jsonField(mock.control("stats"), "goal_writes"), "0");
}

TEST(ArmDriver, RefusesAnotherModelWithAClearMessage) {
  MockBoardProcess mock({"--model-number", "3=53769"});  // a PRO(A): other control table
  auto driver = makeArmDriver(configFor(mock));
  PortStatus result;
  EXPECT_FALSE((result = driver->start()).ok());
  EXPECT_EQ(driver->state().link, LinkState::stopped);
  EXPECT_EQ(result.code, PortCode::wrong_motor) << result;
  EXPECT_EQ(driver->state().message, result.message);
  EXPECT_NE(result.message.find("joint 3 (ID 3)"), std::string::npos) << result;
  EXPECT_NE(result.message.find("53769"), std::string::npos) << result;
  EXPECT_NE(result.message.find("54024"), std::string::npos) << result;
  EXPECT_TRUE(goalFrames(mock.recordLines()).empty());
}

TEST(ArmDriver, RefusesAModelThatDiffersFromTheDescription) {
  MockBoardProcess mock;
  DriverConfig config = configFor(mock);
  config.arm.motors[4].model = "H54-100-S500-R";  // the bus has an H42 there
  auto driver = makeArmDriver(config);
  PortStatus result;
  EXPECT_FALSE((result = driver->start()).ok());
  EXPECT_NE(result.message.find("joint 5 (ID 5)"), std::string::npos) << result;
  EXPECT_NE(result.message.find("H42-20-S300-R"), std::string::npos) << result;
}

TEST(ArmDriver, RefusesAMissingMotorAndTwelveHundredBaud) {
  MockBoardProcess mock;
  DriverConfig config = configFor(mock);
  config.arm.motors[5].id = 17;
  PortStatus result;
  EXPECT_FALSE((result = makeArmDriver(config)->start()).ok());
  EXPECT_EQ(result.code, PortCode::no_answer) << result;
  EXPECT_NE(result.message.find("ID 17"), std::string::npos) << result;
  EXPECT_NE(result.message.find("no answer"), std::string::npos) << result;
  config = configFor(mock);
  config.baud = 1200;
  EXPECT_FALSE((result = makeArmDriver(config)->start()).ok());
  EXPECT_EQ(result.code, PortCode::bad_config) << result;
  EXPECT_NE(result.message.find("1200"), std::string::npos) << result;
}

TEST(ArmDriver, ArmMoveAndReadBackWithBoundedSteps) {
  MockBoardProcess mock;
  DriverConfig config = configFor(mock);
  auto driver = makeArmDriver(config);
  ASSERT_TRUE(startArmed(*driver));
  ArmState s = driver->state();
  EXPECT_TRUE(s.torque_on);
  EXPECT_FALSE(s.needs_rearm);
  Joints6 target = kMockStart;
  target[0] = 0.4;
  target[3] = -0.3;
  target[5] = 1.0;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] {
    const ArmState st = driver->state();
    return std::fabs(st.motor[0].position - 0.4) < 1e-4 && std::fabs(st.motor[5].position - 1.0) < 1e-4 &&
           std::fabs(st.motor[3].position + 0.3) < 1e-4;
  })) << describe(driver->state()) << " q4=" << driver->state().motor[3].position
       << " q6=" << driver->state().motor[5].position << " goal6=" << driver->state().goal[5];
  const auto frames = goalFrames(mock.recordLines());
  ASSERT_GE(frames.size(), 20u);  // 1.0 rad in 0.02 rad steps
  // The first goal ever sent is the present position; every later one is a bounded step.
  expectNear(frames[0].goal_rad, kMockStart, 1e-5, "first goal");
  for (std::size_t k = 1; k < frames.size(); ++k)
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_LE(std::fabs(frames[k].goal_rad[i] - frames[k - 1].goal_rad[i]), config.max_step_rad + 2 * kPulseH54)
          << "frame " << k << " joint " << i + 1;
  const auto present = jsonNumbers(jsonField(mock.control("stats"), "present_rad"));
  EXPECT_NEAR(present[0], 0.4, 1e-4);
  EXPECT_GT(driver->state().limited_steps, 0u);
  // Once there, the driver goes quiet: a few repeats, then no frames while the goal is unchanged.
  const std::size_t settled = goalFrames(mock.recordLines()).size();
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 20; })) << describe(driver->state());
  EXPECT_LE(goalFrames(mock.recordLines()).size(), settled + std::size_t(config.goal_repeat_cycles));
}

TEST(ArmDriver, GoalsBeyondTheJointLimitsAreClamped) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 target = kMockStart;
  target[1] = -1.0;  // J2 lower limit is 0
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return std::fabs(driver->state().motor[1].position) < 1e-5; }, std::chrono::seconds(20))) << describe(driver->state());
  for (const GoalFrame& f : goalFrames(mock.recordLines())) EXPECT_GE(f.goal_rad[1], -1e-9);
  const auto present = jsonNumbers(jsonField(mock.control("stats"), "present_rad"));
  EXPECT_NEAR(present[1], 0, 1e-5);
}

TEST(ArmDriver, LatestCommandWinsAndHoldStops) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 a = kMockStart, b = kMockStart;
  a[0] = -0.5;
  b[0] = 0.25;
  driver->command(a);
  driver->command(b);  // before the next cycle: only b counts
  ASSERT_TRUE(waitUntil([&] { return std::fabs(driver->state().motor[0].position - 0.25) < 1e-4; })) << describe(driver->state());
  for (const GoalFrame& f : goalFrames(mock.recordLines())) EXPECT_GE(f.goal_rad[0], -1e-9);
  // A long move, then hold: the goal stops within a step of where the arm was.
  Joints6 far = kMockStart;
  far[0] = -1.2;
  driver->command(far);
  ASSERT_TRUE(waitUntil([&] { return driver->state().motor[0].position < 0.0; })) << describe(driver->state());
  driver->hold();
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 20; })) << describe(driver->state());
  const ArmState s = driver->state();
  EXPECT_GT(s.goal[0], -1.0);
  EXPECT_NEAR(s.goal[0], s.motor[0].position, 1e-4);
}

TEST(ArmDriver, CorruptedRepliesAreRetriedCountedAndSurvived) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 10; })) << describe(driver->state());
  ASSERT_EQ(mock.control("corrupt 4"), "ok");
  ASSERT_TRUE(waitUntil([&] { return jsonField(mock.control("stats"), "corrupted") == "4"; }));
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 10; })) << describe(driver->state());
  const ArmState s = driver->state();
  EXPECT_EQ(s.link, LinkState::connected);
  EXPECT_FALSE(s.needs_rearm);  // retried within the cycle: the arm stays armed
  EXPECT_LT(s.link_quality, 1.0);
  EXPECT_GT(s.link_quality, 0.5);
  std::uint32_t errors = 0;
  for (const MotorState& m : s.motor) errors += m.errors;
  EXPECT_GE(errors, 4u);  // every corrupted reply counted (a loaded machine may add a timeout)
  expectNear(presentOf(s), kMockStart, 1e-5, "no corrupt value used");
}

TEST(ArmDriver, SilentBoardIsLostWithinThreeCycles) {
  MockBoardProcess mock;
  DriverConfig config = configFor(mock);
  config.reply_margin_s = 0.02;
  config.lost_after_failed_cycles = 3;
  auto driver = makeArmDriver(config);
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 5; })) << describe(driver->state());
  ASSERT_EQ(mock.control("drop 100000"), "ok");  // the board stays open but answers nothing
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().link != LinkState::connected; })) << describe(driver->state());
  const ArmState s = driver->state();
  // At most one cycle may have completed between the command and the first dropped reply.
  EXPECT_LE(s.cycles, c0 + 1);
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_NE(s.message.find("3 cycles"), std::string::npos) << s.message;
}

TEST(ArmDriver, KilledBoardIsLostThenReconnectsWithoutMoving) {
  const test::ScopedTempDir scoped;  // shared by both mock processes, removed at the end
  const std::string& dir = scoped.path;
  // One --nonce for both processes: the second is the same board power-cycled, not another one
  // (ReconnectToAnotherBoardIsRefusedAndWritesNothing covers that).
  auto mock = std::make_unique<MockBoardProcess>(std::vector<std::string>{"--nonce", "7"}, false, dir);
  auto driver = makeArmDriver(configFor(*mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 target = kMockStart;
  target[0] = 0.8;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return driver->state().motor[0].position > 0.2; })) << describe(driver->state());
  const std::uint64_t cycles_at_kill = driver->state().cycles;
  mock->kill(SIGKILL);  // mid-motion
  ::unlink(mock->link().c_str());  // what udev does when the adapter vanishes
  ASSERT_TRUE(waitUntil([&] { return driver->state().link != LinkState::connected; })) << describe(driver->state());
  ArmState s = driver->state();
  EXPECT_LE(s.cycles, cycles_at_kill + 3);  // lost within 3 cycles (a closed pty is seen at once)
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_NE(s.message.find("link lost"), std::string::npos) << s.message;
  driver->command(target);  // refused while the link is down
  EXPECT_GT(driver->state().ignored_commands, 0u);
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::reconnecting; })) << describe(driver->state());

  // The board comes back (a fresh process behind the same link), somewhere else.
  const std::size_t before = mock->recordLines().size();
  auto back = std::make_unique<MockBoardProcess>(std::vector<std::string>{"--nonce", "7", "--initial-deg", "10,80,70,5,40,-5"}, false, dir);
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::connected; }, std::chrono::seconds(20))) << describe(driver->state());
  s = driver->state();
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_EQ(s.reconnects, 1u);
  const Joints6 now_at = {10 * kDeg, 80 * kDeg, 70 * kDeg, 5 * kDeg, 40 * kDeg, -5 * kDeg};
  expectNear(s.goal, now_at, 1e-5, "goal := present after reconnect");
  driver->command(target);  // still refused: re-arm first
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 20; })) << describe(driver->state());
  EXPECT_TRUE(goalFrames(back->recordLines(), before).empty()) << "a goal was sent before re-arming";
  PortStatus result;
  ASSERT_TRUE((result = driver->enableTorque()).ok()) << result;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return goalFrames(back->recordLines(), before).size() >= 2; }));
  const auto frames = goalFrames(back->recordLines(), before);
  expectNear(frames[0].goal_rad, now_at, 1e-5, "first goal after reconnect");
}

TEST(ArmDriver, UnplugAndPlugGoThroughLostReconnectingConnected) {
  MockBoardProcess mock;
  DriverConfig config = configFor(mock);
  auto driver = makeArmDriver(config);
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 5; })) << describe(driver->state());
  ASSERT_EQ(mock.control("unplug"), "ok");
  ASSERT_TRUE(waitUntil([&] { return driver->state().link != LinkState::connected; })) << describe(driver->state());
  const std::size_t before = mock.recordLines().size();
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::reconnecting; })) << describe(driver->state());
  ASSERT_EQ(mock.control("plug"), "ok");
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::connected; }, std::chrono::seconds(20))) << describe(driver->state());
  EXPECT_TRUE(driver->state().needs_rearm);
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 10; })) << describe(driver->state());
  EXPECT_TRUE(goalFrames(mock.recordLines(), before).empty());
}

// Points `link` at `target` atomically, as the mock board does with its --link.
void pointAt(const std::string& link, const std::string& target) {
  const std::string tmp = link + ".tmp";
  ::unlink(tmp.c_str());
  ASSERT_EQ(::symlink(target.c_str(), tmp.c_str()), 0);
  ASSERT_EQ(::rename(tmp.c_str(), link.c_str()), 0);
}

// Instructions that read only; anything else (write, sync write, reboot, ...) changes a motor.
bool readOnly(const std::string& record_line) {
  for (const char* inst : {"\"inst\":\"ping\"", "\"inst\":\"read\"", "\"inst\":\"sync_read\""})
    if (record_line.find(inst) != std::string::npos) return true;
  return false;
}

std::size_t countOf(const std::vector<std::string>& lines, const std::string& needle) {
  std::size_t n = 0;
  for (const std::string& l : lines) n += l.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

struct OtherBoard {
  const char* what;
  std::vector<std::string> args;  // of the board the port leads to after the loss
  const char* says;               // in the refusal
};

void PrintTo(const OtherBoard& b, std::ostream* os) { *os << b.what; }

class ReconnectToAnotherBoard : public ::testing::TestWithParam<OtherBoard> {};

// The audit case: after a link loss the port name leads to another board (a reused pty number,
// a swapped cable). The driver must see that before it writes anything, keep refusing, and take
// its own board back when the name leads there again.
TEST_P(ReconnectToAnotherBoard, IsRefusedAndWritesNothing) {
  const OtherBoard& other = GetParam();
  const test::ScopedTempDir scoped;
  const std::string port = scoped.path + "/port";
  MockBoardProcess mine({"--nonce", "1"});
  MockBoardProcess foreign(other.args);
  pointAt(port, mine.link());
  DriverConfig config = configFor(mine);
  config.port = port;
  auto driver = makeArmDriver(config);
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 5; })) << describe(driver->state());

  pointAt(port, foreign.link());
  ASSERT_EQ(mine.control("unplug"), "ok");
  ASSERT_TRUE(waitUntil([&] { return driver->state().link != LinkState::connected; })) << describe(driver->state());
  ASSERT_TRUE(waitUntil([&] {
    const ArmState st = driver->state();
    return st.message.find("bus identity changed") != std::string::npos || st.reconnects > 0;
  }, std::chrono::seconds(20))) << describe(driver->state());
  // More than one try, each refused the same way.
  if (driver->state().link != LinkState::connected) {
    EXPECT_TRUE(waitUntil([&] { return countOf(foreign.recordLines(), "\"inst\":\"ping\",\"id\":1,") >= 2; },
                          std::chrono::seconds(20)));
  }
  ArmState s = driver->state();
  EXPECT_NE(s.message.find("bus identity changed"), std::string::npos) << describe(s);
  EXPECT_NE(s.link, LinkState::connected) << describe(s);
  EXPECT_EQ(s.reconnects, 0u);
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_NE(s.message.find(other.says), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("nothing written"), std::string::npos) << s.message;
  PortStatus result;
  EXPECT_FALSE((result = driver->enableTorque()).ok());
  driver->command(kMockStart);
  EXPECT_GT(driver->state().ignored_commands, 0u);
  // What reached the foreign bus: pings and reads, nothing else.
  const auto lines = foreign.recordLines();
  ASSERT_FALSE(lines.empty());
  std::size_t changing = 0;
  std::string first_change;
  for (const std::string& line : lines)
    if (!readOnly(line) && changing++ == 0) first_change = line;
  EXPECT_EQ(changing, 0u) << "instructions that change a motor reached the other board, the first: " << first_change;
  const std::string stats = foreign.control("stats");
  EXPECT_EQ(jsonField(stats, "goal_writes"), "0");
  for (double t : jsonNumbers(jsonField(stats, "torque"))) EXPECT_EQ(t, 0);
  for (double rd : jsonNumbers(jsonField(stats, "return_delay"))) EXPECT_EQ(rd, 250);  // EEPROM untouched

  // Its own board again: accepted, and still waiting for a deliberate re-arm.
  ASSERT_EQ(mine.control("plug"), "ok");
  pointAt(port, mine.link());
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::connected; }, std::chrono::seconds(20)))
      << describe(driver->state());
  s = driver->state();
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_TRUE(s.needs_rearm);
  for (const std::string& line : foreign.recordLines())
    if (!readOnly(line)) changing++;
  EXPECT_EQ(changing, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    ArmDriver, ReconnectToAnotherBoard,
    ::testing::Values(OtherBoard{"another_session", {"--nonce", "2"},
                                 "joint 1 (ID 1): Model Information 2, was 1 (and 5 more motors)"},
                      OtherBoard{"another_model", {"--nonce", "1", "--model-number", "5=53768"},
                                 "joint 5 (ID 5): Model Number 53768, was 51200;"}),
    [](const ::testing::TestParamInfo<OtherBoard>& p) { return std::string(p.param.what); });

// Another process takes the pty number the board had before an unplug (ptys are numbered
// lowest-free-first, so the next one opened usually gets it). Through the --link the driver
// reaches its board on the new pty, and nothing reaches the old number's new owner.
TEST(ArmDriver, ReconnectGoesThroughTheLinkNotTheOldPtyNumber) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  const std::string old_slave = mock.endpoint();
  ASSERT_EQ(mock.control("unplug"), "ok");
  ASSERT_TRUE(waitUntil([&] { return driver->state().link != LinkState::connected; })) << describe(driver->state());
  std::vector<int> taken;  // kept open until the end
  int thief = -1;
  for (int k = 0; k < 8 && thief < 0; ++k) {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    ASSERT_GE(master, 0);
    ::grantpt(master);
    ::unlockpt(master);
    taken.push_back(master);
    if (std::string(::ptsname(master)) == old_slave) thief = master;
  }
  ASSERT_EQ(mock.control("plug"), "ok");
  const std::string new_slave = mock.readLine(std::chrono::seconds(10));
  ASSERT_TRUE(waitUntil([&] { return driver->state().link == LinkState::connected; }, std::chrono::seconds(20)))
      << describe(driver->state());
  EXPECT_EQ(driver->state().reconnects, 1u);
  EXPECT_TRUE(driver->state().needs_rearm);
  if (thief >= 0) {
    EXPECT_NE(new_slave, old_slave);
    std::uint8_t byte = 0;
    EXPECT_EQ(::read(thief, &byte, 1), -1) << "the driver wrote to the old pty number";
  }
  for (int fd : taken) ::close(fd);
}

TEST(ArmDriver, SecondDriverOnTheSameBusIsRefused) {
  MockBoardProcess mock;
  auto first = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*first));
  auto second = makeArmDriver(configFor(mock));
  PortStatus result;
  EXPECT_FALSE((result = second->start()).ok());
  EXPECT_EQ(result.code, PortCode::open_failed) << result;
  EXPECT_NE(result.message.find(mock.link() + " is in use by another process"), std::string::npos) << result;
  EXPECT_EQ(second->state().link, LinkState::stopped);
  EXPECT_EQ(first->state().link, LinkState::connected);
  first->stop();
  EXPECT_TRUE((result = second->start()).ok()) << result;  // released with the first driver
}

TEST(ArmDriver, MotorFaultIsReportedAndNothingResumesByItself) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 target = kMockStart;
  target[2] = 90 * kDeg + 0.6;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return driver->state().motor[2].position > 90 * kDeg + 0.1; })) << describe(driver->state());
  ASSERT_EQ(mock.control("fault 3"), "ok");
  ASSERT_TRUE(waitUntil([&] { return driver->state().fault; })) << describe(driver->state());
  ArmState s = driver->state();
  EXPECT_TRUE(s.needs_rearm);
  // The port's fault: the Hardware Error Status byte as the code, its bits in words.
  EXPECT_TRUE(s.motor[2].fault.active);
  EXPECT_EQ(s.motor[2].fault.code, 0x20u);
  EXPECT_EQ(s.motor[2].fault.text, "overload") << s.motor[2].fault.text;
  EXPECT_FALSE(s.motor[1].fault.active);
  EXPECT_NE(s.message.find("joint 3"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("overload"), std::string::npos) << s.message;
  EXPECT_NEAR(s.goal[2], s.motor[2].position, 1e-9);  // goal == present after a fault
  const std::size_t frames_at_fault = goalFrames(mock.recordLines()).size();
  driver->command(target);
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 20; })) << describe(driver->state());
  // At most the frames already in flight when the fault was seen; none after.
  EXPECT_LE(goalFrames(mock.recordLines()).size(), frames_at_fault + 1);
  PortStatus result;
  EXPECT_FALSE((result = driver->enableTorque()).ok());
  EXPECT_NE(result.message.find("reboot"), std::string::npos) << result;
  ASSERT_TRUE((result = driver->rebootFaulted()).ok()) << result;
  ASSERT_TRUE(waitUntil([&] { return !driver->state().fault; })) << describe(driver->state());
  EXPECT_TRUE(driver->state().needs_rearm);
  const std::size_t before_rearm = mock.recordLines().size();
  ASSERT_TRUE((result = driver->enableTorque()).ok()) << result;
  const Joints6 present = presentOf(driver->state());
  const auto frames = goalFrames(mock.recordLines(), before_rearm);
  ASSERT_FALSE(frames.empty());
  expectNear(frames[0].goal_rad, present, 1e-5, "first goal after the fault");
}

TEST(ArmDriver, MotorFaultedBeforeStartIsReportedAndRefusesArming) {
  MockBoardProcess mock({"--fault", "6"});
  auto driver = makeArmDriver(configFor(mock));
  PortStatus result;
  ASSERT_TRUE((result = driver->start()).ok()) << result;  // connected, so the fault can be seen and cleared
  const ArmState s = driver->state();
  EXPECT_TRUE(s.fault);
  EXPECT_TRUE(s.motor[5].fault.active);
  EXPECT_FALSE((result = driver->enableTorque()).ok());
  EXPECT_EQ(result.code, PortCode::motor_fault) << result;
  EXPECT_NE(result.message.find("joint 6"), std::string::npos) << result;
  EXPECT_TRUE(goalFrames(mock.recordLines()).empty());
}

TEST(ArmDriver, MotorRebootDropsTorqueAndRequiresRearm) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_EQ(mock.control("reboot 4"), "ok");
  ASSERT_TRUE(waitUntil([&] { return !driver->state().torque_on; })) << describe(driver->state());
  const ArmState s = driver->state();
  EXPECT_TRUE(s.needs_rearm);
  EXPECT_FALSE(s.fault);
  EXPECT_NE(s.message.find("joint 4"), std::string::npos) << s.message;
  const std::size_t before = goalFrames(mock.recordLines()).size();
  driver->command(kMockStart);
  const std::uint64_t c0 = driver->state().cycles;
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= c0 + 10; })) << describe(driver->state());
  EXPECT_EQ(goalFrames(mock.recordLines()).size(), before);
}

TEST(ArmDriver, TorqueAlreadyOnAtStartIsKeptAndEepromLeftAlone) {
  MockBoardProcess mock;
  {
    // A previous server left the arm holding: torque on, factory return delay.
    std::unique_ptr<Transport> transport;
    const PortStatus opened = openTransport(mock.endpoint(), 1000000, transport);
    ASSERT_TRUE(opened.ok()) << opened;
    Bus bus(*transport, std::chrono::milliseconds(200));
    ASSERT_TRUE(bus.write(kBroadcastId, pro::kTorqueEnable, {1}).ok());
    ASSERT_TRUE(waitUntil([&] { return jsonField(mock.control("stats"), "torque").find("false") == std::string::npos; }));
  }
  auto driver = makeArmDriver(configFor(mock));
  PortStatus result;
  ASSERT_TRUE((result = driver->start()).ok()) << result;
  const ArmState s = driver->state();
  EXPECT_TRUE(s.torque_on);
  EXPECT_TRUE(s.needs_rearm);  // holding, but nothing is commanded until re-armed
  EXPECT_NE(s.message.find("torque already on"), std::string::npos) << s.message;
  for (double rd : jsonNumbers(jsonField(mock.control("stats"), "return_delay"))) EXPECT_EQ(rd, 250);
  driver->command(kMockStart);
  EXPECT_EQ(driver->state().ignored_commands, 1u);
  ASSERT_TRUE((result = driver->enableTorque()).ok()) << result;
  EXPECT_FALSE(driver->state().needs_rearm);
}

TEST(ArmDriver, DisableTorqueGoesLimpAndRequiresRearm) {
  MockBoardProcess mock;
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  PortStatus result;
  ASSERT_TRUE((result = driver->disableTorque()).ok()) << result;
  EXPECT_FALSE(driver->state().torque_on);
  EXPECT_TRUE(driver->state().needs_rearm);
  for (double t : jsonNumbers(jsonField(mock.control("stats"), "torque"))) EXPECT_EQ(t, 0);
}

TEST(ArmDriver, WorksOverTcp) {
  MockBoardProcess mock({}, true);
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 target = kMockStart;
  target[4] = 30 * kDeg;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return std::fabs(driver->state().motor[4].position - 30 * kDeg) < 1e-4; })) << describe(driver->state());
}

TEST(ArmDriver, WorksThroughAnEchoingHalfDuplexAdapter) {
  MockBoardProcess mock({"--echo"});
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  Joints6 target = kMockStart;
  target[0] = -0.2;
  driver->command(target);
  ASSERT_TRUE(waitUntil([&] { return std::fabs(driver->state().motor[0].position + 0.2) < 1e-4; })) << describe(driver->state());
  EXPECT_GT(driver->state().link_quality, 0.99);
}

// --- Fault matrix S10 (docs/safety.md 3.3): link saturation ------------------------------

struct RateWindow {
  double rate_hz = 0;        // good cycles / seconds over the window
  double host_lag_ms = 0;    // how much this thread's 20 ms sleeps overslept, on average
  double host_late = 0;      // the share of them that overslept by 4 ms or more
  bool always_connected = true;
  bool always_saturated = true;
  bool ever_saturated = false;
  ArmState last;
};

// Samples the driver every 20 ms for `seconds`, calling `during` once at the start.
RateWindow watch(ArmDriver& driver, double seconds, const std::function<void()>& during = {}) {
  RateWindow w;
  const ArmState first = driver.state();
  const auto t0 = std::chrono::steady_clock::now();
  if (during) during();
  const auto end = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  double lag_s = 0;
  int samples = 0, late = 0;
  while (std::chrono::steady_clock::now() < end) {
    const ArmState s = driver.state();
    w.always_connected = w.always_connected && s.link == LinkState::connected;
    w.always_saturated = w.always_saturated && s.bus_saturated;
    w.ever_saturated = w.ever_saturated || s.bus_saturated;
    const auto before = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double over_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count() - 0.020;
    lag_s += over_s;
    late += over_s >= 0.004 ? 1 : 0;
    ++samples;
  }
  w.host_lag_ms = samples > 0 ? 1e3 * lag_s / samples : 0;
  w.host_late = samples > 0 ? double(late) / samples : 0;
  w.last = driver.state();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.rate_hz = double(w.last.cycles - first.cycles) / took;
  return w;
}

std::string describeRate(const ArmState& s) {
  std::uint32_t errors = 0;
  for (const MotorState& m : s.motor) errors += m.errors;
  return describe(s) + " cycle_rate_hz=" + std::to_string(s.cycle_rate_hz) +
         " cycle_busy_s=" + std::to_string(s.cycle_busy_s) + " cycle_wire_s=" + std::to_string(s.cycle_wire_s) + " overruns=" + std::to_string(s.overruns) +
         " saturated=" + std::to_string(s.bus_saturated) + " warning='" + s.bus_warning + "' errors=" +
         std::to_string(errors);
}

// A host this loaded cannot keep anyone's 100 Hz, and the rate bounds say nothing about the
// driver then: its threads oversleep a 20 ms sleep by 2 ms on average, or one sleep in 20 by
// 4 ms or more. An idle 2-core machine oversleeps by well under 1 ms, and rarely by 4.
bool hostOverloaded(const RateWindow& w) { return w.host_lag_ms > 2.0 || w.host_late > 0.05; }

// Checks a rate against behaviour bounds, unless the host was too loaded to judge it.
bool rateChecked(const RateWindow& w, double lo, double hi, const ArmState& s) {
  if (hostOverloaded(w) && (w.rate_hz < lo || w.rate_hz > hi)) return false;
  EXPECT_GE(w.rate_hz, lo) << "host lag " << w.host_lag_ms << " ms; " << describeRate(s);
  EXPECT_LE(w.rate_hz, hi) << "host lag " << w.host_lag_ms << " ms; " << describeRate(s);
  return true;
}

std::uint32_t failedTransactions(const ArmState& s) {
  std::uint32_t errors = 0;
  for (const MotorState& m : s.motor) errors += m.errors;
  return errors;
}

// The rate over a window, measured again once if it falls outside [lo, hi]: these are
// behaviour bounds, and a shared machine under load can stall both processes for a while. A
// driver that idles between saturated cycles, or a mock without its wire time, is out of
// bounds in every window; the second figure is reported.
RateWindow rateWithin(ArmDriver& driver, double lo, double hi, const std::function<void()>& during = {}) {
  RateWindow w = watch(driver, 2.0, during);
  if (w.rate_hz >= lo && w.rate_hz <= hi) return w;
  const RateWindow again = watch(driver, 2.0);
  std::printf("rate %.1f Hz outside [%.0f, %.0f] over the first 2 s window (host lag %.1f ms, %.0f %% late);"
              " again: %.1f Hz (%.1f ms, %.0f %%)\n",
              w.rate_hz, lo, hi, w.host_lag_ms, 100 * w.host_late, again.rate_hz, again.host_lag_ms, 100 * again.host_late);
  w.host_lag_ms = again.host_lag_ms;
  w.host_late = again.host_late;
  w.always_connected = w.always_connected && again.always_connected;
  w.always_saturated = w.always_saturated && again.always_saturated;
  w.ever_saturated = w.ever_saturated || again.ever_saturated;
  w.rate_hz = again.rate_hz;
  w.last = again.last;
  return w;
}

// Six motors at the default 57,600 baud cannot carry 100 Hz: the sync read of position,
// velocity and current alone is 158 bytes, 27.4 ms on the wire, the status poll of every 5th
// cycle 40 ms more, a goal frame 7.6 ms: ~35 ms a cycle, ~28 Hz. The rate settles there, the
// driver says so, the link stays up with nothing timing out, and a commanded move still
// arrives at once and whole.
TEST(ArmDriver, SaturatedBusSettlesAtWhatTheBaudAllowsAndSaysSo) {
  MockBoardProcess mock({"--wire-baud", "57600"});
  DriverConfig config = configFor(mock);
  config.baud = 57600;  // the reply deadlines follow it
  auto driver = makeArmDriver(config);
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().bus_saturated; })) << describeRate(driver->state());
  Joints6 target = kMockStart;
  target[0] = 0.1;  // 5 steps of max_step_rad
  const std::size_t frames_before = goalFrames(mock.recordLines()).size();
  double first_goal_s = -1;
  const RateWindow w = rateWithin(*driver, 25, 40, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    driver->command(target);
    // The first step is sent within a cycle or two (~35 ms each), not behind a queue.
    if (waitUntil([&] { return driver->state().goal[0] > 0.005; }, std::chrono::seconds(2)))
      first_goal_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  const ArmState& s = w.last;
  const bool rate_checked = rateChecked(w, 25, 40, s);
  // The driver's own figure (its last 32 cycles) tells the same.
  if (rate_checked) {
    EXPECT_NEAR(s.cycle_rate_hz, w.rate_hz, 0.25 * w.rate_hz) << describeRate(s);
  }
  EXPECT_GT(s.cycle_busy_s, 0.025) << describeRate(s);
  EXPECT_GT(s.cycle_wire_s, 0.030) << describeRate(s);  // the arithmetic above: 35.4 ms idle
  EXPECT_LT(s.cycle_wire_s, 0.045) << describeRate(s);
  EXPECT_GT(s.overruns, 0u);
  EXPECT_TRUE(w.always_saturated) << describeRate(s);
  EXPECT_NE(s.bus_warning.find("bus saturated: "), std::string::npos) << s.bus_warning;
  EXPECT_NE(s.bus_warning.find(" Hz of 100 Hz asked (57,600 baud"), std::string::npos) << s.bus_warning;
  EXPECT_TRUE(w.always_connected) << describeRate(s);
  EXPECT_EQ(s.reconnects, 0u);
  EXPECT_FALSE(s.needs_rearm);
  // Nothing timed out that the wire delivered. (One transaction is allowed for a host stall
  // past the 0.1 s reply margin on a loaded machine; deadlines that ignored the baud would fail
  // every cycle. Bus.DeadlinesFollowTheBaudAndWhatIsStillOnTheWire pins the rule itself.)
  const bool host_judged = !hostOverloaded(w);
  if (host_judged) {
    EXPECT_LE(failedTransactions(s), 6u) << describeRate(s);
    EXPECT_GT(s.link_quality, 0.97) << describeRate(s);
  }
  // The move arrived: promptly, whole, and with no more frames than it needs.
  EXPECT_GE(first_goal_s, 0) << "no goal was sent";
  EXPECT_LT(first_goal_s, 0.3);
  ASSERT_TRUE(waitUntil([&] { return jsonNumbers(jsonField(mock.control("stats"), "present_rad"))[0] > 0.1 - 1e-4; }))
      << mock.control("stats");
  const auto frames = goalFrames(mock.recordLines(), 0);
  ASSERT_GT(frames.size(), frames_before);
  EXPECT_NEAR(frames.back().goal_rad[0], 0.1, 1e-5);
  EXPECT_LE(frames.size() - frames_before, 5u + std::size_t(config.goal_repeat_cycles) + 1u);

  // The bus gets faster (the mock's wire at 1 Mbps): the rate recovers and the flag clears.
  ASSERT_EQ(mock.control("wire-baud 1000000"), "ok");
  ASSERT_TRUE(waitUntil([&] { return !driver->state().bus_saturated; }, std::chrono::seconds(5))) << describeRate(driver->state());
  EXPECT_EQ(driver->state().bus_warning, "");
  const RateWindow after = rateWithin(*driver, 80, 105);
  const bool recovery_checked = rateChecked(after, 80, 105, after.last);
  EXPECT_FALSE(after.ever_saturated) << describeRate(after.last);
  EXPECT_TRUE(after.always_connected);
  if (!rate_checked || !recovery_checked || !host_judged)
    GTEST_SKIP() << "rate bounds or timeouts not checked: host overloaded (its threads oversleep by " << w.host_lag_ms << " / "
                 << after.host_lag_ms << " ms; rates " << w.rate_hz << " / " << after.rate_hz << " Hz)";
}

class UnsaturatedBus : public ::testing::TestWithParam<const char*> {};

// With the wire at 1 Mbps (a cycle ~1.7 ms on the wire) or no wire model at all, 100 Hz holds
// and nothing is flagged.
TEST_P(UnsaturatedBus, KeepsTheRateAskedAndFlagsNothing) {
  const std::string baud = GetParam();
  MockBoardProcess mock(baud == "off" ? std::vector<std::string>{} : std::vector<std::string>{"--wire-baud", baud});
  auto driver = makeArmDriver(configFor(mock));
  ASSERT_TRUE(startArmed(*driver));
  ASSERT_TRUE(waitUntil([&] { return driver->state().cycles >= 20; })) << describeRate(driver->state());
  Joints6 target = kMockStart;
  target[0] = 0.1;
  const RateWindow w = rateWithin(*driver, 80, 105, [&] { driver->command(target); });
  const ArmState& s = w.last;
  const bool rate_checked = rateChecked(w, 80, 105, s);
  if (rate_checked) {
    EXPECT_NEAR(s.cycle_rate_hz, w.rate_hz, 0.25 * w.rate_hz) << describeRate(s);
  }
  EXPECT_FALSE(w.ever_saturated) << describeRate(s);
  EXPECT_LT(s.cycle_wire_s, 0.003) << describeRate(s);  // 158 bytes a cycle, 230 every 5th, at 1 Mbps
  EXPECT_EQ(s.bus_warning, "");
  EXPECT_TRUE(w.always_connected);
  EXPECT_NEAR(s.motor[0].position, 0.1, 1e-4);
  if (!rate_checked)
    GTEST_SKIP() << "rate bounds not checked: host overloaded (its threads oversleep by " << w.host_lag_ms
                 << " ms; rate " << w.rate_hz << " Hz)";
}

INSTANTIATE_TEST_SUITE_P(ArmDriver, UnsaturatedBus, ::testing::Values("1000000", "off"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param) == "off" ? std::string("wire_model_off") : "wire_" + std::string(p.param);
                         });

TEST(ArmDriver, RejectsBadConfiguration) {
  DriverConfig config;
  config.port = "/dev/null";
  config.arm = ik6r::paperArmDescription();
  PortStatus result;
  config.cycle_hz = 0;
  EXPECT_FALSE((result = makeArmDriver(config)->start()).ok());
  EXPECT_EQ(result.code, PortCode::bad_config) << result;
  EXPECT_NE(result.message.find("cycle_hz"), std::string::npos);
  config.cycle_hz = 100;
  config.max_step_rad = std::nan("");
  EXPECT_FALSE((result = makeArmDriver(config)->start()).ok());
  config.max_step_rad = 0.05;
  config.arm.motors[0].model = "MX-28";
  EXPECT_FALSE((result = makeArmDriver(config)->start()).ok());
  EXPECT_NE(result.message.find("MX-28"), std::string::npos);
  EXPECT_STREQ(to_string(LinkState::reconnecting), "reconnecting");
}

}  // namespace
}  // namespace ik6r::dxl
