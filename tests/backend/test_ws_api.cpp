#include "ik6r/server/ws_api.hpp"

#include <algorithm>

#include <gtest/gtest.h>

#include "fake_arm_driver.hpp"
#include "ik6r/forward.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

constexpr const char* kPose = R"({"position":{"x":0.6,"y":0.1,"z":0.4},"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}})";
constexpr Joints<double> kStart{0, 1.2, 1.5, 0, 0.4, 0};

// Every op of docs/protocol.md and every refusal, without a socket: WsApi is a function of
// (session state, text, receive time).
class WsApiTest : public ::testing::Test {
 protected:
  WsApiTest()
      : arm(paperArmDescription()),
        sup(arm, &driver, {}),
        api(arm, sup, [this](const std::string& c) { return Json{{"op", "control"}, {"owner", sup.controller() ? Json(*sup.controller()) : Json(nullptr)}, {"you", sup.controller() == c}}; },
            [] { return 12.5; }) {
    driver.setPresent(kStart);
    a.id = "ws-a";
    b.id = "ws-b";
  }
  // The one event a message produced, parsed.
  Json one(WsSessionState& s, const std::string& text) {
    const WsReply r = api.handle(s, text, Supervisor::Clock::now());
    EXPECT_EQ(r.events.size(), 1u) << text;
    return r.events.empty() ? Json() : Json::parse(r.events.front());
  }
  std::string errorField(WsSessionState& s, const std::string& text) {
    const Json e = one(s, text);
    EXPECT_EQ(e["op"], "error") << e;
    return e["error"]["field"];
  }
  std::string refusalCode(WsSessionState& s, const std::string& text) {
    const Json e = one(s, text);
    EXPECT_EQ(e["op"], "error") << e;
    return e["error"].value("code", "");
  }
  void takeAndArm(WsSessionState& s) {
    ASSERT_TRUE(one(s, R"({"op":"request_control","id":1})")["you"]);
    ASSERT_EQ(one(s, R"({"op":"arm","id":2})")["armed"], true);
  }
  ArmDescription arm;
  test::FakeArmDriver driver;
  Supervisor sup;
  WsApi api;
  WsSessionState a, b;
};

TEST_F(WsApiTest, HelloNamesTheSessionAndTheOps) {
  const Json h = Json::parse(api.hello(a, Json{{"name", "paper"}}, 50));
  EXPECT_EQ(h["op"], "hello");
  EXPECT_EQ(h["session"], "ws-a");
  EXPECT_EQ(h["state_rate_hz"], 50.0);
  for (const char* op : {"target", "jog", "estop", "enable", "reboot", "identify", "handover"})
    EXPECT_NE(std::find(h["capabilities"].begin(), h["capabilities"].end(), op), h["capabilities"].end()) << op;
  EXPECT_EQ(Json::parse(WsApi::binaryFrameError())["error"]["field"], "frame");
}

TEST_F(WsApiTest, HelloGivesTheJogBoundsParseJogHolds) {
  const Json bounds = Json::parse(api.hello(a, Json{{"name", "paper"}}, 50))["jog_bounds"];
  EXPECT_EQ(bounds, (Json{{"linear_m", kJogMaxLinear}, {"angular_rad", kJogMaxAngular}, {"joint_rad", kJogMaxJointStep}}));
  // A step of exactly the bound is taken; one just over it is refused.
  const double linear = bounds["linear_m"], joint = bounds["joint_rad"];
  EXPECT_TRUE(parseJog(Json{{"cartesian", {{"linear", {{"x", linear}, {"y", 0}, {"z", 0}}}}}}, arm));
  const Parsed<JogRequest> over_linear = parseJog(Json{{"cartesian", {{"linear", {{"x", linear * 1.01}, {"y", 0}, {"z", 0}}}}}}, arm);
  ASSERT_FALSE(over_linear);
  EXPECT_EQ(over_linear.error().field, "cartesian.linear");
  EXPECT_TRUE(parseJog(Json{{"joint_delta", {{"position", {joint, 0, 0, 0, 0, 0}}}}}, arm));
  const Parsed<JogRequest> over_joint = parseJog(Json{{"joint_delta", {{"position", {joint * 1.01, 0, 0, 0, 0, 0}}}}}, arm);
  ASSERT_FALSE(over_joint);
  EXPECT_EQ(over_joint.error().field, "joint_delta.position[0]");
}

TEST_F(WsApiTest, BadMessagesAreErrorsNamingTheField) {
  EXPECT_EQ(errorField(a, "\xc3\xa9"), "body");
  EXPECT_EQ(errorField(a, "[1]"), "body");
  EXPECT_EQ(errorField(a, R"({"id":1.5,"op":"ping"})"), "id");
  EXPECT_EQ(errorField(a, R"({"id":1})"), "op");
  EXPECT_EQ(errorField(a, R"({"op":"fly"})"), "op");
  EXPECT_EQ(errorField(a, R"({"op":"ping","t1":0})"), "t1");
  EXPECT_EQ(errorField(a, R"({"op":"enable","held":"yes"})"), "held");
  EXPECT_EQ(errorField(a, R"({"op":"handover","accept":1})"), "accept");
  EXPECT_EQ(errorField(a, R"({"op":"identify","name":""})"), "name");
  EXPECT_EQ(errorField(a, R"({"op":"joints","joint_state":{"position":[0,1]}})"), "joint_state.position");
  EXPECT_EQ(errorField(a, R"({"op":"jog","joint_delta":{"position":[0.2,0,0,0,0,0]}})"), "joint_delta.position[0]");
  // estop acts whatever else its message holds.
  EXPECT_EQ(one(a, R"({"op":"estop","id":"s","why":"test"})")["estop"], true);
}

TEST_F(WsApiTest, PingAnswersWithTheServerClock) {
  const Json p = one(a, R"({"op":"ping","id":7,"t0":3.25})");
  EXPECT_EQ(p["op"], "pong");
  EXPECT_EQ(p["id"], 7);
  EXPECT_EQ(p["t0"], 3.25);
  EXPECT_EQ(p["t_server"], 12.5);
}

TEST_F(WsApiTest, ATargetIsCoalescedThenSolvedWithItsSeq) {
  const WsReply r = api.handle(a, std::string(R"({"op":"target","id":"t","seq":3,"pose":)") + kPose + "}", Supervisor::Clock::now());
  ASSERT_TRUE(r.target.has_value());
  EXPECT_TRUE(r.events.empty());
  const WsReply solved = api.solveTarget(a, *r.target, Supervisor::Clock::now());
  const Json ik = Json::parse(solved.ik);
  EXPECT_EQ(ik["op"], "ik");
  EXPECT_EQ(ik["seq"], 3);
  EXPECT_EQ(ik["accepted"], false);  // a preview
  EXPECT_EQ(ik["solutions"].size(), 8u);
  EXPECT_EQ(a.last_seq, 3);
  // An old seq is ignored and counted; a branch out of range is an error.
  const WsReply old = api.solveTarget(a, Json::parse(std::string(R"({"op":"target","id":"o","seq":2,"pose":)") + kPose + "}"),
                                      Supervisor::Clock::now());
  ASSERT_EQ(old.events.size(), 1u);
  EXPECT_EQ(Json::parse(old.events[0])["error"]["field"], "seq");
  EXPECT_EQ(a.stale_seq, 1u);
  const WsReply branch = api.solveTarget(
      a, Json::parse(std::string(R"({"op":"target","seq":9,"branch":4294967299,"pose":)") + kPose + "}"), Supervisor::Clock::now());
  EXPECT_EQ(Json::parse(branch.events.at(0))["error"]["field"], "branch");
}

TEST_F(WsApiTest, LiveTargetsAreRefusedUntilControlledAndArmed) {
  // A pose a little away from where the arm is: its nearest solution is within the jump guard.
  Json live = {{"op", "target"}, {"live", true}, {"pose", poseJson(forward(arm.arm, Joints<double>{0.05, 1.2, 1.5, 0, 0.4, 0}))}};
  Json ik = Json::parse(api.solveTarget(a, live, Supervisor::Clock::now()).ik);
  EXPECT_EQ(ik["refusal"]["code"], "not_controller");
  takeAndArm(a);
  ik = Json::parse(api.solveTarget(a, live, Supervisor::Clock::now()).ik);
  EXPECT_EQ(ik["accepted"], true) << ik["refusal"];
  ik = Json::parse(api.solveTarget(b, live, Supervisor::Clock::now()).ik);
  EXPECT_EQ(ik["refusal"]["code"], "not_controller");
}

TEST_F(WsApiTest, JointsAndJogGoThroughTheSupervisor) {
  const auto now = Supervisor::Clock::now();
  WsReply r = api.handle(a, R"({"op":"joints","id":1,"live":true,"joint_state":{"position":[0.1,1.2,1.5,0,0.4,0]}})", now);
  EXPECT_EQ(Json::parse(r.motion)["refusal"]["code"], "not_controller");
  takeAndArm(a);
  r = api.handle(a, R"({"op":"joints","id":1,"live":true,"joint_state":{"position":[0.1,1.2,1.5,0,0.4,0]}})", now);
  EXPECT_EQ(Json::parse(r.motion)["accepted"], true);
  r = api.handle(a, R"({"op":"joints","id":2,"live":true,"joint_state":{"position":[1.0,1.2,1.5,0,0.4,0]}})", now);
  EXPECT_EQ(Json::parse(r.motion)["refusal"]["code"], "jump");
  r = api.handle(a, R"({"op":"jog","id":3,"seq":1,"live":true,"cartesian":{"linear":{"x":0.005,"y":0,"z":0}}})", now);
  const Json jog = Json::parse(r.motion);
  EXPECT_EQ(jog["op"], "jog");
  EXPECT_EQ(jog["seq"], 1);
  EXPECT_TRUE(a.jog_anchor.has_value() || jog["accepted"] == false) << jog;
  r = api.handle(a, R"({"op":"jog","id":4,"seq":1,"joint_delta":{"position":[0.01,0,0,0,0,0]}})", now);
  EXPECT_EQ(Json::parse(r.events.at(0))["error"]["field"], "seq");
  EXPECT_EQ(one(a, R"({"op":"jog_stop","id":5})")["of"], "jog_stop");
  EXPECT_FALSE(a.jog_anchor.has_value());
  EXPECT_EQ(refusalCode(b, R"({"op":"jog_stop","id":6})"), "not_controller");
}

TEST_F(WsApiTest, SafetyOpsAndTheirRefusals) {
  const auto now = Supervisor::Clock::now();
  EXPECT_EQ(refusalCode(a, R"({"op":"arm"})"), "not_controller");
  EXPECT_EQ(refusalCode(a, R"({"op":"enable","held":true})"), "not_controller");
  EXPECT_EQ(refusalCode(a, R"({"op":"reboot"})"), "not_controller");
  const WsReply taken = api.handle(a, R"({"op":"request_control","id":"c"})", now);
  EXPECT_TRUE(taken.control_changed);
  EXPECT_TRUE(Json::parse(taken.events.at(0))["you"]);
  EXPECT_FALSE(one(b, R"({"op":"request_control"})")["you"]);
  EXPECT_EQ(one(a, R"({"op":"arm"})")["armed"], true);
  EXPECT_EQ(refusalCode(a, R"({"op":"reboot"})"), "armed");
  EXPECT_EQ(one(a, R"({"op":"enable","held":true})")["held"], true);
  EXPECT_EQ(one(b, R"({"op":"estop"})")["estop"], true);  // anyone
  EXPECT_EQ(refusalCode(b, R"({"op":"estop_reset"})"), "not_controller");
  EXPECT_EQ(refusalCode(a, R"({"op":"arm"})"), "estopped");
  EXPECT_EQ(one(a, R"({"op":"estop_reset"})")["estop"], false);
  EXPECT_EQ(one(b, R"({"op":"disarm"})")["armed"], false);  // anyone may make it safer
  EXPECT_EQ(refusalCode(a, R"({"op":"reboot"})"), "driver_error");  // nothing is faulted
  // Names and a handover.
  EXPECT_EQ(one(b, R"({"op":"identify","name":"Bea"})")["name"], "Bea");
  const Json pending = one(b, R"({"op":"request_handover","id":"h"})");
  EXPECT_EQ(pending["pending"], true);
  EXPECT_EQ(refusalCode(b, R"({"op":"handover","accept":true})"), "not_controller");
  EXPECT_EQ(one(a, R"({"op":"handover","accept":true})")["accept"], true);
  EXPECT_EQ(sup.controller(), "ws-b");
  EXPECT_EQ(refusalCode(a, R"({"op":"handover","accept":true})"), "not_controller");
  EXPECT_FALSE(one(b, R"({"op":"release_control"})")["you"]);
  EXPECT_FALSE(sup.controller().has_value());
}

}  // namespace
