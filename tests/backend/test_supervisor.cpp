#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "fake_arm_driver.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/paper/protocol.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "ik6r/wire/state_message.hpp"

using namespace ik6r;
using namespace ik6r::server;
using Clock = Supervisor::Clock;

namespace {

constexpr Joints<double> kStart{0.0, 1.2, 1.5, 0.0, 0.4, 0.0};
constexpr auto kTick = std::chrono::milliseconds(10);

class SupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    arm = paperArmDescription();
    driver.setPresent(kStart);
    sup = std::make_unique<Supervisor>(arm, &driver, config);
  }
  void armFor(const std::string& client) {
    ASSERT_TRUE(sup->requestControl(client));
    ASSERT_TRUE(sup->arm(client).ok());
  }
  // Ticks n cycles of 10 ms from `t`, advancing it.
  void run(int n) {
    for (int i = 0; i < n; ++i) {
      t += kTick;
      sup->tick(t);
    }
  }
  Joints<double> offset(double d, std::size_t joint = 0) const {
    Joints<double> q = kStart;
    q[joint] += d;
    return q;
  }

  ArmDescription arm;
  SupervisorConfig config;
  test::FakeArmDriver driver;
  std::unique_ptr<Supervisor> sup;
  Clock::time_point t = Clock::now();
};

TEST_F(SupervisorTest, DisarmedByDefaultSendsNothing) {
  ASSERT_TRUE(sup->requestControl("a"));
  EXPECT_EQ(sup->snapshot().mode, Mode::disarmed);
  const Verdict v = sup->streamTarget("a", offset(0.1), -1, t);
  EXPECT_EQ(v.refusal, Refusal::disarmed);
  EXPECT_EQ(sup->moveTarget("a", offset(0.1), t).refusal, Refusal::disarmed);
  run(20);
  EXPECT_EQ(driver.goalCount(), 0u);
}

TEST_F(SupervisorTest, DisarmedCommandedFollowsThePresentPosition) {
  driver.setPresent(offset(0.2));  // moved by hand, torque off
  run(1);
  EXPECT_EQ(sup->commanded(), offset(0.2));
  EXPECT_EQ(driver.goalCount(), 0u);
}

TEST_F(SupervisorTest, ArmingNeedsControlNoEstopAndALink) {
  EXPECT_EQ(sup->arm("a").refusal, Refusal::not_controller);
  ASSERT_TRUE(sup->requestControl("a"));
  EXPECT_FALSE(sup->requestControl("b"));
  sup->estop("b", "test");
  EXPECT_EQ(sup->arm("a").refusal, Refusal::estopped);
  EXPECT_EQ(sup->resetEstop("b").refusal, Refusal::not_controller);
  EXPECT_TRUE(sup->resetEstop("a").ok());
  driver.setLink(motion::LinkState::lost);
  EXPECT_EQ(sup->arm("a").refusal, Refusal::no_link);
  driver.setLink(motion::LinkState::connected);
  driver.refuse_torque = true;
  EXPECT_EQ(sup->arm("a").refusal, Refusal::driver_error);
  driver.refuse_torque = false;
  EXPECT_TRUE(sup->arm("a").ok());
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);
}

TEST_F(SupervisorTest, NoDriverMeansNoArming) {
  Supervisor alone(arm, nullptr, config);
  ASSERT_TRUE(alone.requestControl("a"));
  EXPECT_EQ(alone.arm("a").refusal, Refusal::no_link);
  const auto s = alone.snapshot();
  EXPECT_EQ(s.mode, Mode::disarmed);
  ASSERT_FALSE(s.reasons.empty());
  EXPECT_EQ(s.reasons.back(), "NO_SERIAL_LINK");
}

TEST_F(SupervisorTest, EveryStepRespectsSpeedAccelerationAndTcpLimits) {
  // A long move, to see the whole profile: past the REST step bound and deadline.
  config.jump_threshold_rad = 2.0;
  config.move_timeout_s = 10.0;
  sup = std::make_unique<Supervisor>(arm, &driver, config);
  armFor("a");
  Joints<double> target = kStart;
  target[0] += 0.4;
  target[1] += 0.3;
  target[3] -= 0.45;
  ASSERT_TRUE(sup->moveTarget("a", target, t).ok());
  run(300);
  ASSERT_GT(driver.goals.size(), 10u);
  const double dt = 0.01;
  Joints<double> prev = kStart, prev_v{};
  std::size_t capped_steps = 0;
  for (const auto& g : driver.goals) {
    const Vec3<double> d = forward(arm.arm, g).p - forward(arm.arm, prev).p;
    const double tcp = std::sqrt(dot(d, d));
    EXPECT_LE(tcp, config.tcp_speed_max * dt * 1.001);
    // Where the TCP cap binds it wins over the acceleration bound (it may have to slow joints
    // faster than a_max as the arm's geometry changes); everywhere else both bounds hold.
    const bool capped = tcp >= config.tcp_speed_max * dt * 0.99;
    if (capped) ++capped_steps;
    for (std::size_t i = 0; i < 6; ++i) {
      const double v = (g[i] - prev[i]) / dt;
      EXPECT_LE(std::fabs(v), arm.max_velocity[i] * 1.0001) << "joint " << i;
      // The arrival step lands exactly on the target (within a_max*dt^2 of it), so it may
      // brake a little harder than a_max; the next cycle is at rest.
      const bool arrival = g[i] == target[i] && prev[i] != target[i];
      if (!capped && !arrival) {
        EXPECT_LE(std::fabs(v - prev_v[i]), arm.max_acceleration[i] * dt * 1.0001 + 1e-9) << "joint " << i;
      }
      prev_v[i] = v;
    }
    prev = g;
  }
  EXPECT_GT(capped_steps, 0u);  // the move is fast enough for the TCP cap to matter
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(driver.goals.back()[i], target[i], 1e-9);
}

// Joints with small and large errors move together: every goal lies on the straight joint-space
// line from the start to the target, so no joint arrives early and bends the flange's path.
TEST_F(SupervisorTest, MovesOnTheStraightJointSpaceLineToTheTarget) {
  // A long move, to see the whole profile: past the REST step bound and deadline.
  config.jump_threshold_rad = 2.0;
  config.move_timeout_s = 10.0;
  sup = std::make_unique<Supervisor>(arm, &driver, config);
  armFor("a");
  Joints<double> target = kStart;
  target[0] += 0.5;
  target[1] -= 0.05;
  target[2] += 0.2;
  target[5] += 1.0;
  ASSERT_TRUE(sup->moveTarget("a", target, t).ok());
  run(400);
  ASSERT_GT(driver.goals.size(), 10u);
  double len = 0;
  for (std::size_t i = 0; i < 6; ++i) len += (target[i] - kStart[i]) * (target[i] - kStart[i]);
  len = std::sqrt(len);
  for (const auto& g : driver.goals) {
    // Distance of g from the line: |(g - s) - ((g - s).u) u| with u the unit direction.
    double along = 0;
    for (std::size_t i = 0; i < 6; ++i) along += (g[i] - kStart[i]) * (target[i] - kStart[i]) / len;
    double off = 0;
    for (std::size_t i = 0; i < 6; ++i) {
      const double d = (g[i] - kStart[i]) - along * (target[i] - kStart[i]) / len;
      off += d * d;
    }
    EXPECT_LT(std::sqrt(off), 1e-9);
    EXPECT_GE(along, -1e-12);
    EXPECT_LE(along, len + 1e-12);
  }
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(driver.goals.back()[i], target[i], 1e-9);
}

TEST_F(SupervisorTest, StopStreamHoldsAtOnceWithoutAStaleWarning) {
  armFor("a");
  ASSERT_TRUE(sup->streamTarget("a", offset(0.3), -1, t).ok());
  run(5);
  ASSERT_GT(driver.goalCount(), 0u);
  EXPECT_EQ(sup->stopStream("b").refusal, Refusal::not_controller);
  ASSERT_TRUE(sup->stopStream("a").ok());
  const Joints<double> held = sup->commanded();
  const std::size_t goals = driver.goalCount();
  run(30);  // past the stale timeout
  EXPECT_EQ(driver.goalCount(), goals);
  EXPECT_EQ(sup->commanded(), held);
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);
  for (const auto& e : sup->takeEvents()) EXPECT_NE(e.code, "STALE_COMMAND");
  ASSERT_TRUE(sup->streamTarget("a", offset(0.1), -1, t).ok());  // a new stream may start
  run(5);
  EXPECT_GT(driver.goalCount(), goals);
}

TEST_F(SupervisorTest, StaleStreamHoldsWithinTimeoutPlusOneCycle) {
  armFor("a");
  Clock::time_point last{};
  for (int k = 1; k <= 20; ++k) {
    t += kTick;
    last = t;
    ASSERT_TRUE(sup->streamTarget("a", offset(0.004 * k), -1, t).ok());
    sup->tick(t);
  }
  const std::size_t before = driver.goalCount();
  ASSERT_GT(before, 0u);
  // The target keeps the arm moving for a while; after the timeout nothing new is sent.
  std::size_t at_deadline = 0;
  for (int k = 0; k < 50; ++k) {
    t += kTick;
    sup->tick(t);
    if (t - last <= std::chrono::duration<double>(config.stale_timeout_s) + kTick) at_deadline = driver.goalCount();
  }
  EXPECT_EQ(driver.goalCount(), at_deadline);
  const auto s = sup->snapshot();
  EXPECT_EQ(s.mode, Mode::holding);
  EXPECT_EQ(s.reasons.front(), "STALE_COMMAND");
  EXPECT_EQ(s.stale_holds, 1u);
  // A fresh target from the controller resumes streaming.
  ASSERT_TRUE(sup->streamTarget("a", offset(0.09), -1, t).ok());
  run(1);
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);
}

TEST_F(SupervisorTest, JumpGuardRefusesLargeStepsAndBranchFlips) {
  armFor("a");
  const Verdict far = sup->streamTarget("a", offset(0.6), 0, t);
  EXPECT_EQ(far.refusal, Refusal::jump);
  ASSERT_TRUE(sup->streamTarget("a", offset(0.05), 0, t).ok());
  EXPECT_EQ(sup->streamTarget("a", offset(0.2), 1, t).refusal, Refusal::jump);  // branch change, 0.15 rad
  EXPECT_TRUE(sup->streamTarget("a", offset(0.06), 1, t).ok());                  // branch change, tiny step
  EXPECT_EQ(sup->snapshot().refused_jumps, 2u);
  const auto events = sup->takeEvents();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].code, "JUMP_REFUSED");
}

TEST_F(SupervisorTest, TargetsOutsideLimitsAreRefused) {
  armFor("a");
  Joints<double> q = kStart;
  q[1] = -0.01;  // joint2 lower limit is 0
  EXPECT_EQ(sup->moveTarget("a", q, t).refusal, Refusal::limits);
  q[1] = std::nan("");
  EXPECT_EQ(sup->streamTarget("a", q, -1, t).refusal, Refusal::limits);
}

TEST_F(SupervisorTest, EstopFromAnObserverLatches) {
  armFor("a");
  ASSERT_TRUE(sup->moveTarget("a", offset(0.3), t).ok());
  run(5);
  const std::size_t before = driver.goalCount();
  sup->estop("observer", "test");
  EXPECT_GE(driver.holds, 1);
  run(20);
  EXPECT_EQ(driver.goalCount(), before);
  EXPECT_EQ(sup->snapshot().mode, Mode::estop);
  EXPECT_EQ(sup->moveTarget("a", offset(0.3), t).refusal, Refusal::estopped);
  EXPECT_EQ(sup->resetEstop("observer").refusal, Refusal::not_controller);
  ASSERT_TRUE(sup->resetEstop("a").ok());
  EXPECT_EQ(sup->snapshot().mode, Mode::disarmed);  // never resumes by itself
  run(20);
  EXPECT_EQ(driver.goalCount(), before);
}

TEST_F(SupervisorTest, LinkLossHoldsAndNeedsARearm) {
  armFor("a");
  ASSERT_TRUE(sup->moveTarget("a", offset(0.3), t).ok());
  run(5);
  driver.setLink(motion::LinkState::lost);
  run(1);
  const std::size_t before = driver.goalCount();
  auto s = sup->snapshot();
  EXPECT_EQ(s.mode, Mode::holding);
  EXPECT_FALSE(s.armed);
  driver.setLink(motion::LinkState::connected);
  run(20);
  EXPECT_EQ(driver.goalCount(), before);
  s = sup->snapshot();
  EXPECT_EQ(s.mode, Mode::holding);
  EXPECT_EQ(s.reasons.front(), "LINK_LOST");
  EXPECT_TRUE(sup->arm("a").ok());
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);
}

TEST_F(SupervisorTest, MotorFaultHolds) {
  armFor("a");
  ASSERT_TRUE(sup->moveTarget("a", offset(0.3), t).ok());
  run(3);
  driver.setFault(true);
  run(1);
  const std::size_t before = driver.goalCount();
  run(10);
  EXPECT_EQ(driver.goalCount(), before);
  EXPECT_EQ(sup->snapshot().mode, Mode::holding);
  EXPECT_EQ(sup->arm("a").refusal, Refusal::no_link);
}

// The state message prints the port's fault as the port gives it (code and text), and decodes
// nothing: the code is passed through, the text is the warning's message.
TEST_F(SupervisorTest, StateMessageCarriesThePortsMotorFault) {
  driver.setMotorFault(2, 32, "overload");
  const SupervisorSnapshot snap = sup->snapshot();
  const Json st = stateJson(arm, snap, StateContext{}, "");
  const Json& m = st["motors"][2];
  EXPECT_EQ(m["error"], 32);
  EXPECT_EQ(m["alert"], true);
  EXPECT_EQ(m["fault"], "overload");
  EXPECT_EQ(st["motors"][1]["error"], 0);
  EXPECT_EQ(st["motors"][1]["alert"], false);
  EXPECT_EQ(st["motors"][1]["fault"], "");
  int faults = 0;
  for (const auto& w : activeWarnings(snap))
    if (w["code"] == "MOTOR_FAULT") {
      ++faults;
      EXPECT_EQ(w["message"], "overload");
      EXPECT_EQ(w["value"], 32.0);
      EXPECT_EQ(w["joint"], 3);
    }
  EXPECT_EQ(faults, 1);
  // A fault known before its code is read: reported, with code 0.
  driver.setMotorFault(2, 0, "alert (Hardware Error Status not read yet)");
  const Json st2 = stateJson(arm, sup->snapshot(), StateContext{}, "");
  EXPECT_EQ(st2["motors"][2]["error"], 0);
  EXPECT_EQ(st2["motors"][2]["alert"], true);
}

// Fault matrix S3: a motor (or the board) reboots by itself while armed: torque is off, the
// driver asks for a re-arm. The arm holds with the reason, and nothing resumes by itself.
TEST_F(SupervisorTest, ASpontaneousRebootHoldsUntilArmedAgain) {
  armFor("a");
  ASSERT_TRUE(sup->moveTarget("a", offset(0.3), t).ok());
  run(3);
  driver.setNeedsRearm(true);
  run(1);
  const std::size_t before = driver.goalCount();
  run(20);
  EXPECT_EQ(driver.goalCount(), before);
  const SupervisorSnapshot s = sup->snapshot();
  EXPECT_EQ(s.mode, Mode::holding);
  EXPECT_EQ(s.reasons, std::vector<std::string>{"MOTOR_REBOOTED"});
  EXPECT_FALSE(s.armed);
  EXPECT_EQ(sup->moveTarget("a", offset(0.3), t).refusal, Refusal::disarmed);
  ASSERT_TRUE(sup->arm("a").ok());  // the deliberate re-arm: goal := present
  EXPECT_EQ(sup->commanded(), sup->snapshot().commanded);
}

// A motor fault needs a reboot: the controller's, disarmed; then goal := present, torque off,
// and only a deliberate arm moves again (nothing is sent by the reboot itself).
TEST_F(SupervisorTest, RebootClearsAFaultWithoutMoving) {
  EXPECT_EQ(sup->rebootMotors("a").refusal, Refusal::not_controller);
  armFor("a");
  EXPECT_EQ(sup->rebootMotors("a").refusal, Refusal::armed);
  driver.setFault(true);
  run(1);
  EXPECT_EQ(sup->snapshot().mode, Mode::holding);
  EXPECT_EQ(sup->rebootMotors("b").refusal, Refusal::not_controller);
  driver.setPresent(offset(0.05));  // where the motor stopped
  const std::size_t before = driver.goalCount();
  ASSERT_TRUE(sup->rebootMotors("a").ok());
  EXPECT_EQ(driver.reboots, 1);
  EXPECT_EQ(sup->commanded(), offset(0.05));
  run(10);
  EXPECT_EQ(driver.goalCount(), before);
  EXPECT_EQ(sup->rebootMotors("a").refusal, Refusal::driver_error);  // nothing faulted any more
  ASSERT_TRUE(sup->arm("a").ok());
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);
}

TEST_F(SupervisorTest, ControllerLeavingDisarms) {
  armFor("a");
  ASSERT_TRUE(sup->streamTarget("a", offset(0.1), -1, t).ok());
  sup->clientGone("b");  // not the controller: nothing happens
  EXPECT_TRUE(sup->snapshot().armed);
  sup->clientGone("a");
  const auto s = sup->snapshot();
  EXPECT_FALSE(s.armed);
  EXPECT_FALSE(s.controller.has_value());
  EXPECT_TRUE(sup->requestControl("b"));
}

TEST_F(SupervisorTest, ShutdownHoldsAndRefusesEverything) {
  armFor("a");
  sup->shutdownHold();
  EXPECT_FALSE(sup->snapshot().armed);
  EXPECT_EQ(sup->snapshot().mode, Mode::holding);
  EXPECT_FALSE(sup->moveTarget("a", offset(0.1), t).ok());
  EXPECT_FALSE(sup->requestControl("b"));
}

TEST_F(SupervisorTest, EventsAreBounded) {
  armFor("a");
  for (int i = 0; i < 500; ++i) (void)sup->streamTarget("a", offset(0.9), -1, t);
  EXPECT_LE(sup->takeEvents().size(), 64u);
}

// REST /move is a point-to-point step from the commanded joints: past the jump threshold it is
// refused (nothing moves); within it, it is followed until reached or until its deadline.
TEST_F(SupervisorTest, AMoveGetsTheJumpGuardAndADeadline) {
  armFor("a");
  Joints<double> far = kStart;
  far[0] -= 1.37;
  far[3] += 2.0;
  const Verdict v = sup->moveTarget("a", far, t);
  EXPECT_EQ(v.refusal, Refusal::jump);
  EXPECT_NE(v.message.find("joint4"), std::string::npos) << v.message;
  run(50);
  EXPECT_EQ(driver.goalCount(), 0u);
  EXPECT_EQ(sup->snapshot().refused_jumps, 1u);

  // Reached well within the deadline: done, no timeout, and nothing more is sent.
  ASSERT_TRUE(sup->moveTarget("a", offset(0.2), t).ok());
  run(200);
  EXPECT_NEAR(driver.goals.back()[0], offset(0.2)[0], 1e-9);
  EXPECT_EQ(sup->snapshot().move_timeouts, 0u);
  EXPECT_FALSE(sup->snapshot().live);
  const std::size_t reached = driver.goalCount();
  run(400);
  EXPECT_EQ(driver.goalCount(), reached);
  EXPECT_EQ(sup->snapshot().mode, Mode::armed);

  // Not reached by the deadline (a slow arm): the arm holds where it is, with a reason.
  config.move_timeout_s = 0.1;
  sup = std::make_unique<Supervisor>(arm, &driver, config);
  driver.setPresent(kStart);
  armFor("a");
  ASSERT_TRUE(sup->moveTarget("a", offset(0.45), t).ok());
  run(30);
  const std::size_t at_deadline = driver.goalCount();
  EXPECT_GT(at_deadline, 3u);
  EXPECT_LT(driver.goals.back()[0], offset(0.45)[0] - 0.1);
  run(100);
  EXPECT_EQ(driver.goalCount(), at_deadline);
  const SupervisorSnapshot snap = sup->snapshot();
  EXPECT_EQ(snap.mode, Mode::holding);
  EXPECT_EQ(snap.reasons, std::vector<std::string>{"MOVE_TIMEOUT"});
  EXPECT_EQ(snap.move_timeouts, 1u);
  bool event = false;
  for (const auto& e : sup->takeEvents()) event = event || e.code == "MOVE_TIMEOUT";
  EXPECT_TRUE(event);
}

// Handover: the holder decides; unanswered, a disarmed holder's control passes on and an armed
// holder keeps it (an operator who is moving the arm is never displaced without consent).
TEST_F(SupervisorTest, HandoverIsTheHoldersToGiveAndTimesOutSafely) {
  sup->nameClient("b", "Bea");
  EXPECT_TRUE(sup->requestHandover("a", t).ok());  // nobody held it: granted at once
  EXPECT_EQ(sup->controller(), "a");
  EXPECT_EQ(sup->requestHandover("b", t).refusal, Refusal::not_controller);  // pending
  SupervisorSnapshot s = sup->snapshot();
  ASSERT_TRUE(s.handover_from.has_value());
  EXPECT_EQ((*s.handover_from + "/" + s.handover_name), "b/Bea");
  EXPECT_EQ(sup->requestHandover("c", t).refusal, Refusal::not_controller);
  EXPECT_EQ(sup->snapshot().handover_from, "b");  // one request at a time
  EXPECT_EQ(sup->answerHandover("b", true).refusal, Refusal::not_controller);  // only the holder answers
  ASSERT_TRUE(sup->answerHandover("a", false).ok());
  EXPECT_EQ(sup->controller(), "a");
  EXPECT_FALSE(sup->snapshot().handover_from.has_value());

  // Accepted while armed: the arm holds and disarms before control passes.
  ASSERT_TRUE(sup->arm("a").ok());
  (void)sup->requestHandover("b", t);
  ASSERT_TRUE(sup->answerHandover("a", true).ok());
  s = sup->snapshot();
  EXPECT_EQ(s.controller, "b");
  EXPECT_FALSE(s.armed);
  EXPECT_EQ(s.reasons, std::vector<std::string>{"HANDED_OVER"});
  EXPECT_EQ(s.controller_name, "Bea");

  // Unanswered: armed holder keeps control; disarmed holder's passes on at the timeout.
  ASSERT_TRUE(sup->arm("b").ok());
  (void)sup->requestHandover("a", t);
  run(static_cast<int>(config.handover_timeout_s * 100) + 5);
  EXPECT_EQ(sup->controller(), "b");
  EXPECT_FALSE(sup->snapshot().handover_from.has_value());
  (void)sup->disarm("b");
  (void)sup->requestHandover("a", t);
  run(static_cast<int>(config.handover_timeout_s * 100) - 5);
  EXPECT_EQ(sup->controller(), "b");
  run(10);
  EXPECT_EQ(sup->controller(), "a");

  // Released with a request pending: the asker is next.
  (void)sup->requestHandover("b", t);
  sup->releaseControl("a");
  EXPECT_EQ(sup->controller(), "b");
}

// Every disarm says why, until the next arming.
TEST_F(SupervisorTest, EveryDisarmCarriesAReason) {
  EXPECT_TRUE(sup->snapshot().reasons.empty());  // never armed: nothing to explain
  armFor("a");
  sup->clientGone("a");
  EXPECT_EQ(sup->snapshot().reasons, std::vector<std::string>{"CONTROLLER_GONE"});
  armFor("a");
  EXPECT_TRUE(sup->snapshot().reasons.empty());
  sup->releaseControl("a");
  EXPECT_EQ(sup->snapshot().reasons, std::vector<std::string>{"CONTROL_RELEASED"});
  armFor("a");
  (void)sup->disarm("b");
  EXPECT_EQ(sup->snapshot().reasons, std::vector<std::string>{"DISARMED"});
  ASSERT_TRUE(sup->arm("a").ok());
  sup->estop("b", "test");
  ASSERT_TRUE(sup->resetEstop("a").ok());
  EXPECT_EQ(sup->snapshot().mode, Mode::disarmed);
  EXPECT_EQ(sup->snapshot().reasons, std::vector<std::string>{"ESTOP"});
}

// Fault matrix W4: after a stall, a burst of steps each under the jump threshold must not walk
// the target away from the arm: the target's lead over the commanded joints is bounded too.
TEST_F(SupervisorTest, ABurstOfSmallStepsCannotRunAwayFromTheArm) {
  armFor("a");
  ASSERT_TRUE(sup->streamTarget("a", offset(0.45), -1, t).ok());
  const Verdict second = sup->streamTarget("a", offset(0.9), -1, t);  // a 0.45 step, but 0.9 ahead
  EXPECT_EQ(second.refusal, Refusal::jump);
  EXPECT_NE(second.message.find("lead"), std::string::npos) << second.message;
  EXPECT_EQ(sup->streamTarget("a", offset(1.35), -1, t).refusal, Refusal::jump);
  run(1);
  for (const auto& g : driver.goals) EXPECT_LE(g[0] - kStart[0], 0.45 + 1e-12);
  // As the arm catches up, the stream may go on.
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(sup->streamTarget("a", offset(0.45), -1, t).ok());
    run(1);
  }
  EXPECT_TRUE(sup->streamTarget("a", offset(0.9), -1, t).ok());
}

// Fault matrix W8: with the dead-man engaged, live targets move the arm only while the enable
// is held and fresh; a release holds within the cycle, a missed refresh at its timeout.
TEST_F(SupervisorTest, DeadManHoldsOnReleaseAndOnAMissedRefresh) {
  armFor("a");
  EXPECT_EQ(sup->enable("b", true, t).refusal, Refusal::not_controller);
  ASSERT_TRUE(sup->enable("a", true, t).ok());
  ASSERT_TRUE(sup->streamTarget("a", offset(0.3), -1, t).ok());
  run(5);
  EXPECT_GT(driver.goalCount(), 0u);
  ASSERT_TRUE(sup->enable("a", false, t).ok());
  const std::size_t released = driver.goalCount();
  run(20);
  EXPECT_EQ(driver.goalCount(), released);  // not one more goal after the release
  EXPECT_EQ(sup->streamTarget("a", offset(0.3), -1, t).refusal, Refusal::deadman);
  const SupervisorSnapshot off = sup->snapshot();
  EXPECT_TRUE(off.deadman);
  EXPECT_FALSE(off.enabled);

  // Held again: moves; the stream goes on but the enable is not refreshed: holds at 0.5 s.
  ASSERT_TRUE(sup->enable("a", true, t).ok());
  const Clock::time_point enabled_at = t;
  for (int i = 0; i < 60; ++i) {
    (void)sup->streamTarget("a", offset(0.3), -1, t);
    run(1);
  }
  const std::size_t after = driver.goalCount();
  EXPECT_GT(after, released);
  run(20);
  EXPECT_EQ(driver.goalCount(), after);
  bool timeout_event = false;
  for (const auto& e : sup->takeEvents()) timeout_event = timeout_event || e.code == "DEADMAN_TIMEOUT";
  EXPECT_TRUE(timeout_event);
  EXPECT_EQ(sup->streamTarget("a", offset(0.3), -1, t).refusal, Refusal::deadman);
  EXPECT_GE(t - enabled_at, std::chrono::milliseconds(500));

  // Required by configuration: refused until the first enable.
  config.require_deadman = true;
  sup = std::make_unique<Supervisor>(arm, &driver, config);
  armFor("a");
  EXPECT_EQ(sup->streamTarget("a", offset(0.1), -1, t).refusal, Refusal::deadman);
  ASSERT_TRUE(sup->enable("a", true, t).ok());
  EXPECT_TRUE(sup->streamTarget("a", offset(0.1), -1, t).ok());
}

// Fault matrix V13: near the wrist singularity only joints 4 and 6 are slowed, and only while
// the arm approaches it; joint 1 keeps its pace (a global scale would slow it too).
TEST_F(SupervisorTest, NearTheWristSingularityOnlyTheWristJointsSlow) {
  const auto q5At = [&](double phi5) { return (phi5 - arm.arm.offset[4]) / arm.arm.direction[4]; };
  Joints<double> start = kStart;
  start[4] = q5At(0.05);  // |sin phi5| = 0.05: inside the slow band (0.01 .. 0.1)
  auto peaks = [&](double phi5_target, bool slowdown) {
    SupervisorConfig c = config;
    if (!slowdown) c.wrist_slow = c.wrist_stop;  // no band: no scale
    test::FakeArmDriver d;
    d.setPresent(start);
    Supervisor s(arm, &d, c);
    EXPECT_TRUE(s.requestControl("a"));
    EXPECT_TRUE(s.arm("a").ok());
    Joints<double> target = start;
    target[0] += 0.2;
    target[3] += 0.45;
    target[4] = q5At(phi5_target);
    Clock::time_point now = t;
    Joints<double> peak{}, prev = start, scale_seen{1, 1, 1, 1, 1, 1};
    for (int i = 0; i < 80; ++i) {
      EXPECT_TRUE(s.streamTarget("a", target, -1, now).ok());
      now += kTick;
      s.tick(now);
      const SupervisorSnapshot snap = s.snapshot();
      for (std::size_t k = 0; k < 6; ++k) {
        peak[k] = std::max(peak[k], std::fabs(snap.commanded[k] - prev[k]) / 0.01);
        scale_seen[k] = std::min(scale_seen[k], snap.speed_scale[k]);
      }
      prev = snap.commanded;
    }
    return std::make_pair(peak, scale_seen);
  };
  const auto [free_peak, free_scale] = peaks(0.03, false);
  const auto [slow_peak, slow_scale] = peaks(0.03, true);  // towards phi5 = 0
  const auto [away_peak, away_scale] = peaks(0.09, true);  // away from it
  const auto [free_away_peak, free_away_scale] = peaks(0.09, false);
  EXPECT_LT(slow_scale[3], 0.6);
  EXPECT_EQ(slow_scale[0], 1.0);
  EXPECT_EQ(slow_scale[1], 1.0);
  EXPECT_LE(slow_peak[3], 0.5 * arm.max_velocity[3] * 1.0001);  // ramp(0.05) = 0.5 at most
  EXPECT_LT(slow_peak[3], 0.6 * free_peak[3]);
  // Joint 1 keeps its pace (within the acceleration bound's common scale: 5 % here), where a
  // global scale would have cut it by the wrist's factor.
  EXPECT_GT(slow_peak[0], 0.9 * free_peak[0]);
  EXPECT_EQ(away_scale[3], 1.0);
  EXPECT_NEAR(away_peak[3], free_away_peak[3], 1e-12);
}

// The elbow (arm stretched: joints 2 and 3) and the shoulder (wrist point on axis 1: joint 1)
// slow down their own joints only. The start poses are found by search with the solver's own
// distances (slotOf), inside each slow band, moving towards the singularity.
TEST_F(SupervisorTest, NearTheElbowAndShoulderSingularitiesTheirOwnJointsSlow) {
  struct Case {
    std::size_t joint;        // the joint scanned to reach the singularity
    double SingularityDistance<double>::*distance;
    double slow;
    std::vector<std::size_t> slowed;
  };
  const Case cases[] = {{2, &SingularityDistance<double>::elbow, config.elbow_slow, {1, 2}},
                        {1, &SingularityDistance<double>::shoulder, config.shoulder_slow, {0}}};
  for (const Case& c : cases) {
    // The value of the joint nearest the singularity, on a fine scan within its limits.
    Joints<double> q = kStart;
    double best = 1e9, at = q[c.joint];
    for (double v = arm.arm.lower[c.joint]; v <= arm.arm.upper[c.joint]; v += 1e-4) {
      q[c.joint] = v;
      const double d = std::fabs(slotOf(arm.arm, q).distance.*c.distance);
      if (d < best) best = d, at = v;
    }
    ASSERT_LT(best, 1e-3) << "joint " << c.joint + 1;
    // Start where the distance is half the slow band, and aim past the singularity.
    Joints<double> start = kStart;
    start[c.joint] = at;
    for (double step = 1e-4; std::fabs(slotOf(arm.arm, start).distance.*c.distance) < 0.5 * c.slow; step += 1e-4)
      start[c.joint] = at - step;
    const double towards = at - start[c.joint];
    test::FakeArmDriver d;
    d.setPresent(start);
    Supervisor s(arm, &d, config);
    ASSERT_TRUE(s.requestControl("a"));
    ASSERT_TRUE(s.arm("a").ok());
    Joints<double> target = start;
    target[c.joint] += 1.5 * towards;
    target[3] += 0.2;  // a wrist joint moving too, far from its own singularity
    Joints<double> scale_seen{1, 1, 1, 1, 1, 1};
    bool warned = false;
    Clock::time_point now = t;
    for (int i = 0; i < 30; ++i) {
      ASSERT_TRUE(s.streamTarget("a", target, -1, now).ok());
      now += kTick;
      s.tick(now);
      const SupervisorSnapshot snap = s.snapshot();
      for (std::size_t k = 0; k < 6; ++k) scale_seen[k] = std::min(scale_seen[k], snap.speed_scale[k]);
      for (const auto& w : activeWarnings(snap)) warned = warned || w["code"] == "SINGULARITY_SLOWDOWN";
    }
    for (std::size_t k = 0; k < 6; ++k) {
      const bool slowed = std::find(c.slowed.begin(), c.slowed.end(), k) != c.slowed.end();
      if (slowed) EXPECT_LT(scale_seen[k], 0.8) << "joint " << k + 1;
      else EXPECT_EQ(scale_seen[k], 1.0) << "joint " << k + 1;
    }
    EXPECT_TRUE(warned);
  }
}

// One clock: with a driver that runs its own bus cycle, every frame asks the supervisor for
// one step with that frame's dt. Under jitter, late frames and skipped cycles, no frame moves a
// joint further than v_max * dt of that frame (capped at kMaxFrameDt after a stall), and the
// supervisor's own tick sends nothing. (1.5 periods of the 100 Hz cycle: the fake driver reports
// no measured rate.)
TEST(OneClock, EveryFrameStepsAtMostVmaxTimesItsOwnDt) {
  const ArmDescription arm = paperArmDescription();
  test::FakeArmDriver driver;
  driver.accept_clock = true;
  driver.setPresent(kStart);
  Supervisor sup(arm, &driver, {});
  ASSERT_TRUE(sup.clockedByDriver());
  ASSERT_EQ(driver.clock, &sup);
  ASSERT_TRUE(sup.requestControl("a"));
  ASSERT_TRUE(sup.arm("a").ok());
  paper::Rng rng(3);
  Clock::time_point now = Clock::now();
  Joints<double> prev = kStart, target = kStart;
  int frames = 0, skipped = 0;
  for (int k = 0; k < 600; ++k) {
    // Frames 4 to 16 ms apart, every 50th one 120 ms late (a stalled host or a busy bus).
    double dt = rng.uniform(0.004, 0.016);
    if (k % 50 == 49) {
      dt = 0.12;
      ++skipped;
    }
    now += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
    // A target that keeps running ahead at joint 6's full speed (as the audit's stream did),
    // within the lead bound, re-sent every frame so the stream is never stale.
    target[5] = std::min(target[5] + 1.5 * dt, sup.commanded()[5] + 0.4);
    target[0] = kStart[0] + 0.3 * std::sin(0.01 * k);
    ASSERT_TRUE(sup.streamTarget("a", target, -1, now).ok()) << k;
    sup.tick(now);  // the watchdogs only: no goal from here
    std::array<double, 6> goal{};
    if (!sup.nextGoal(now, dt, goal)) continue;
    ++frames;
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_LE(std::fabs(goal[i] - prev[i]), arm.max_velocity[i] * std::min(dt, 1.5 * 0.01) * (1 + 1e-9) + 1e-12)
          << "frame " << k << " joint " << i + 1 << " dt " << dt;
    prev = goal;
  }
  EXPECT_GT(frames, 500);
  EXPECT_EQ(skipped, 12);
  EXPECT_EQ(driver.goalCount(), 0u);  // nothing through command() from the supervisor's own tick
}

TEST(ControlLoop, TicksUntilStopped) {
  const ArmDescription arm = paperArmDescription();
  test::FakeArmDriver driver;
  driver.setPresent(kStart);
  Supervisor sup(arm, &driver, {});
  ASSERT_TRUE(sup.requestControl("a"));
  ASSERT_TRUE(sup.arm("a").ok());
  Joints<double> target = kStart;
  target[0] += 0.05;
  ASSERT_TRUE(sup.moveTarget("a", target, Clock::now()).ok());
  {
    ControlLoop loop(sup);
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (driver.goalCount() < 3 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(driver.goalCount(), 3u);
  const std::size_t after = driver.goalCount();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(driver.goalCount(), after);
}

}  // namespace
