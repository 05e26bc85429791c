#include "ik6r/wire/state_message.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "ik6r/forward.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

constexpr Joints<double> kCommanded{0, 1.2, 1.5, 0, 0.4, 0};

SupervisorSnapshot withoutDriver() {
  SupervisorSnapshot s;
  s.commanded = kCommanded;
  s.driver.link = motion::LinkState::stopped;
  return s;
}

SupervisorSnapshot withDriver() {
  SupervisorSnapshot s = withoutDriver();
  s.has_driver = true;
  s.driver.link = motion::LinkState::connected;
  s.driver.link_quality = 1;
  for (std::size_t i = 0; i < 6; ++i) s.driver.motor[i].position = kCommanded[i] + 0.01;
  return s;
}

std::vector<std::string> codes(const Json& warnings) {
  std::vector<std::string> c;
  for (const Json& w : warnings) c.push_back(w["code"]);
  return c;
}

class StateMessageTest : public ::testing::Test {
 protected:
  Json state(const SupervisorSnapshot& s, const StateContext& c = {}, const std::string& client = "ws-a") {
    Json j = stateJson(arm, s, c, client);
    EXPECT_TRUE(allFinite(j));
    return j;
  }
  ArmDescription arm = paperArmDescription();
};

TEST_F(StateMessageTest, WithoutADriverMeasuredIsCommandedAndTheLinkIsNone) {
  const Json j = state(withoutDriver());
  EXPECT_EQ(j["mode"], "disarmed");
  EXPECT_EQ(j["commanded"], jointStateJson(arm, kCommanded));
  EXPECT_EQ(j["measured"], j["commanded"]);
  EXPECT_EQ(j["tcp_pose"], poseJson(forward(arm.arm, kCommanded)));
  EXPECT_TRUE(j["target_pose"].is_null());
  EXPECT_TRUE(j["controller"].is_null());
  EXPECT_TRUE(j["handover"].is_null());
  EXPECT_EQ(j["link"]["state"], "none");
  EXPECT_EQ(j["link"]["message"], "no serial link (--serial none)");
  EXPECT_EQ(j["link"]["quality"], 0.0);
  ASSERT_EQ(j["motors"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(j["motors"][i]["id"], arm.motors[i].id);
    EXPECT_EQ(j["motors"][i]["torque"], false);
    EXPECT_EQ(j["motors"][i]["alert"], false);
  }
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(StateMessageTest, MeasuredIsTheDriversUnlessANumberIsNotFinite) {
  SupervisorSnapshot s = withDriver();
  Json j = state(s);
  EXPECT_EQ(j["link"]["state"], "connected");
  EXPECT_DOUBLE_EQ(j["measured"]["position"][1].get<double>(), kCommanded[1] + 0.01);
  Joints<double> measured{};
  for (std::size_t i = 0; i < 6; ++i) measured[i] = s.driver.motor[i].position;
  EXPECT_EQ(j["tcp_pose"], poseJson(forward(arm.arm, measured)));
  // A NaN from the port never reaches a client as null: the commanded joints stand in.
  s.driver.motor[4].position = std::nan("");
  s.driver.link_quality = std::nan("");
  j = state(s);
  EXPECT_EQ(j["measured"], j["commanded"]);
  EXPECT_EQ(j["link"]["quality"], 0.0);
  // A stopped driver has no link: "lost".
  s.driver.link = motion::LinkState::stopped;
  EXPECT_EQ(state(s)["link"]["state"], "lost");
}

TEST_F(StateMessageTest, YouControlAndObserversArePerClient) {
  SupervisorSnapshot s = withoutDriver();
  s.controller = "ws-a";
  s.controller_name = "alice";
  s.has_target = true;
  s.target = Joints<double>{0.1, 1.2, 1.5, 0, 0.4, 0};
  StateContext c;
  c.ws_clients = 3;
  c.seq = 42;
  c.dropped_state_frames = 7;
  const Json a = state(s, c, "ws-a"), b = state(s, c, "ws-b");
  EXPECT_TRUE(a["you_control"]);
  EXPECT_FALSE(b["you_control"]);
  EXPECT_EQ(a["observers"], 2);  // the controller is one of the 3 sessions
  EXPECT_EQ(a["controller_name"], "alice");
  EXPECT_EQ(a["seq"], 42u);
  EXPECT_EQ(a["counters"]["dropped_state_frames"], 7u);
  EXPECT_EQ(a["target_pose"], poseJson(forward(arm.arm, s.target)));
  // A REST controller is no WebSocket session: every session observes.
  s.controller = "rest";
  EXPECT_EQ(state(s, c)["observers"], 3);
  s.handover_from = "ws-b";
  s.handover_left_s = 4.5;
  const Json h = state(s, c)["handover"];
  EXPECT_EQ(h["from"], "ws-b");
  EXPECT_TRUE(h["name"].is_null());
  EXPECT_EQ(h["expires_in_s"], 4.5);
}

TEST_F(StateMessageTest, ActiveWarningsNameEachCondition) {
  SupervisorSnapshot s = withDriver();
  EXPECT_TRUE(activeWarnings(s).empty());
  s.estop = true;
  s.reasons = {"STALE_COMMAND"};
  s.driver.link = motion::LinkState::reconnecting;
  s.driver.message = "read timeout";
  s.driver.motor[2].fault = {true, 0x21, "overload"};
  s.driver.motor[4].fault = {true, 5, ""};
  s.speed_scale[1] = 0.5;
  s.speed_scale[4] = 0.25;
  s.driver.bus_saturated = true;
  s.driver.cycle_rate_hz = 40;
  s.deadman = true;
  const Json w = activeWarnings(s);
  EXPECT_EQ(codes(w), (std::vector<std::string>{"ESTOP", "STALE_COMMAND", "LINK_LOST", "SINGULARITY_SLOWDOWN",
                                                "BUS_SATURATED", "DEADMAN_RELEASED", "MOTOR_FAULT", "MOTOR_FAULT"}));
  EXPECT_EQ(w[2]["message"], "serial link reconnecting: read timeout");
  EXPECT_EQ(w[3]["message"], "joint2, joint5 slowed near a singularity (speed limit x0.25)");
  EXPECT_EQ(w[3]["value"], 0.25);
  EXPECT_EQ(w[4]["message"], "the serial bus cannot carry the cycle rate asked");
  EXPECT_EQ(w[4]["value"], 40.0);
  EXPECT_EQ(w[6]["message"], "overload");
  EXPECT_EQ(w[6]["value"], double(0x21));
  EXPECT_EQ(w[6]["joint"], 3);
  EXPECT_EQ(w[7]["message"], "fault 5");
  EXPECT_EQ(w[7]["joint"], 5);
  // The state carries them, and the motors say which one is at fault.
  const Json j = state(s);
  EXPECT_EQ(j["warnings"], w);
  EXPECT_EQ(j["motors"][2]["error"], 0x21);
  EXPECT_EQ(j["motors"][2]["alert"], true);
  EXPECT_EQ(j["motors"][2]["fault"], "overload");
  EXPECT_EQ(j["link"]["saturated"], true);
  EXPECT_EQ(j["deadman"], (Json{{"engaged", true}, {"held", false}}));
}

TEST_F(StateMessageTest, MeasuredArmWarningsAtAWristSingularity) {
  SupervisorSnapshot s = withDriver();
  for (auto& m : s.driver.motor) m.position = 0;
  s.driver.motor[1].position = 1.2;
  s.driver.motor[2].position = 1.5;  // q5 = 0: the wrist is singular
  const Json w = state(s)["measured_warnings"];
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w.back()["code"], "NEAR_WRIST_SINGULARITY");
  EXPECT_EQ(w.back()["message"].get<std::string>().rfind("measured arm: ", 0), 0u);
}

TEST(LinkStateWords, EveryStateHasItsNameAndReason) {
  using motion::LinkState;
  EXPECT_STREQ(to_string(LinkState::connecting), "connecting");
  EXPECT_STREQ(to_string(LinkState::connected), "connected");
  EXPECT_STREQ(to_string(LinkState::lost), "lost");
  EXPECT_STREQ(to_string(LinkState::reconnecting), "reconnecting");
  EXPECT_STREQ(to_string(LinkState::stopped), "stopped");
  EXPECT_STREQ(reasonCode(LinkState::connected), "");
  EXPECT_STREQ(reasonCode(LinkState::lost), "LINK_LOST");
  EXPECT_STREQ(reasonCode(LinkState::stopped), "LINK_STOPPED");
  // A value outside the enum (a corrupted snapshot) reads as a lost link, never past the table.
  EXPECT_STREQ(reasonCode(static_cast<LinkState>(200)), "LINK_LOST");
}

}  // namespace
