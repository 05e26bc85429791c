#include "ik6r/server/rest_api.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "fake_arm_driver.hpp"
#include "ik6r/wire/openapi.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

class RestApiTest : public ::testing::Test {
 protected:
  RestApiTest()
      : arm(paperArmDescription()),
        sup(arm, &driver, {}),
        api(arm, sup, Json{{"version", "test"}}, [] { return StateContext{}; }) {
    driver.setPresent({0, 1.2, 1.5, 0, 0.4, 0});
  }
  RestReply call(const char* method, const char* path, const std::string& body = "", const std::string& client = "rest",
                 const std::string& lease = "") {
    RestRequest r;
    r.method = method;
    r.path = path;
    r.body = body;
    r.client = client;
    r.lease = lease;
    return api.handle(r);
  }
  ArmDescription arm;
  test::FakeArmDriver driver;
  Supervisor sup;
  RestApi api;
};

constexpr const char* kIk = R"({"pose":{"position":{"x":0.6,"y":0.1,"z":0.4},"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}}})";

TEST_F(RestApiTest, RoutesAndMethods) {
  EXPECT_EQ(call("GET", "/api/v1/info").status, 200u);
  EXPECT_EQ(call("GET", "/api/v1/robot").body["joint_names"].size(), 6u);
  EXPECT_EQ(call("GET", "/api/v1/state").body["mode"], "disarmed");
  EXPECT_EQ(call("POST", "/api/v1/ik", kIk).status, 200u);
  EXPECT_EQ(call("POST", "/ik", kIk).status, 200u);
  EXPECT_EQ(call("GET", "/api/v1/ik").status, 405u);
  EXPECT_EQ(call("GET", "/api/v1/ik").allow, "POST");
  EXPECT_EQ(call("GET", "/api/v1/nothing").status, 404u);
  EXPECT_EQ(call("POST", "/api/v1/fk", R"({"joint_state":{"position":[0,1,1,0,0,0]}})").status, 200u);
}

TEST_F(RestApiTest, BadInputIs400NamingTheField) {
  const RestReply r = call("POST", "/api/v1/fk", R"({"joint_state":{"position":[0,1,1,0,0]}})");
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.body["error"]["field"], "joint_state.position");
  EXPECT_EQ(call("POST", "/api/v1/ik", "").body["error"]["field"], "body");
  EXPECT_EQ(call("POST", "/api/v1/ik", "{}").body["error"]["field"], "pose");
  EXPECT_EQ(call("POST", "/api/v1/ik", "{\"pose\": NaN}").status, 400u);
  // A key the route does not know is a 400 naming it, not a default silently taken.
  const RestReply extra = call("POST", "/api/v1/fk", R"({"joint_state":{"position":[0,1,1,0,0,0]},"joints":[0,1,1,0,0,0]})");
  EXPECT_EQ(extra.status, 400u);
  EXPECT_EQ(extra.body["error"]["field"], "joints");
  EXPECT_NE(extra.body["error"]["message"].get<std::string>().find("known here: joint_state"), std::string::npos);
  EXPECT_EQ(call("POST", "/api/v1/ik", R"({"pose":{"position":{"x":0.4,"y":0,"z":0.8},"rpy":{"roll":0,"pitch":0,"yaw":0}},"seed_state":{}})")
                .body["error"]["field"],
            "seed_state");
}

TEST_F(RestApiTest, MoveNeedsControlArmingAndNoEstop) {
  const std::string move = R"({"joint_state":{"position":[0.1,1.2,1.5,0,0.4,0]}})";
  EXPECT_EQ(call("POST", "/api/v1/move", move).status, 409u);
  const RestReply granted = call("POST", "/api/v1/control/request");
  EXPECT_EQ(granted.body["you"], true);
  const std::string lease = granted.body["lease"];
  EXPECT_EQ(lease.size(), 32u);
  EXPECT_EQ(call("POST", "/api/v1/control/request", "", "rest:other").status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/control/request", "", "rest", lease).body["lease"], lease);  // same holder, same lease
  EXPECT_EQ(call("POST", "/api/v1/move", move, "rest", lease).status, 409u);  // disarmed
  EXPECT_EQ(call("POST", "/api/v1/arm").status, 409u);                        // no lease: not the holder
  const std::string wrong = (lease[0] == '0' ? "1" : "0") + lease.substr(1);
  EXPECT_EQ(call("POST", "/api/v1/arm", "", "rest", wrong).status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/arm", "", "rest", lease).body["armed"], true);
  EXPECT_EQ(call("POST", "/api/v1/move", move, "rest", lease).status, 202u);
  EXPECT_EQ(call("POST", "/api/v1/move", move).status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/move", move, "rest:other").status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/move", R"({"joint_state":{"position":[0.1,-1,1.5,0,0.4,0]}})", "rest", lease).status, 422u);
  EXPECT_EQ(call("POST", "/api/v1/move", R"({"pose":{"position":{"x":5,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}})", "rest", lease).status, 422u);
  // A jump (the audit's -1.37 rad on joint 1 and +2.0 rad on joint 4) is refused like a stream's.
  const RestReply jump = call("POST", "/api/v1/move", R"({"joint_state":{"position":[-1.37,1.2,1.5,2.0,0.4,0]}})", "rest", lease);
  EXPECT_EQ(jump.status, 422u);
  EXPECT_NE(jump.body["error_code"]["message"].get<std::string>().find("exceeds"), std::string::npos);
  EXPECT_EQ(call("POST", "/api/v1/control/release").body["owner"], "rest");  // without the lease: nothing released
  EXPECT_EQ(call("POST", "/api/v1/estop", "", "rest:other").body["estop"], true);
  EXPECT_EQ(call("POST", "/api/v1/move", move, "rest", lease).status, 423u);
  EXPECT_EQ(call("POST", "/api/v1/estop/reset", "", "rest:other").status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/estop/reset").status, 409u);
  EXPECT_EQ(call("POST", "/api/v1/estop/reset", "", "rest", lease).body["estop"], false);
  EXPECT_EQ(call("GET", "/api/v1/state").body["mode"], "disarmed");
  // A reboot: the holder's, disarmed; with no motor faulted the driver says so.
  EXPECT_EQ(call("POST", "/api/v1/reboot").status, 409u);
  driver.setFault(true);
  EXPECT_EQ(call("POST", "/api/v1/reboot", "", "rest", lease).body["rebooted"], true);
  EXPECT_EQ(driver.reboots, 1);
  EXPECT_EQ(call("POST", "/api/v1/reboot", R"({"joint":1})", "rest", lease).body["error"]["field"], "joint");
  EXPECT_EQ(call("POST", "/api/v1/control/release", "", "rest", lease).body["owner"], nullptr);
  // The old lease is gone with control; a new request gets a new one.
  EXPECT_NE(call("POST", "/api/v1/control/request").body["lease"], lease);
}

// Every client sees the measured arm's singularity warnings, whoever drove it there.
TEST_F(RestApiTest, StateWarnsAboutTheMeasuredArm) {
  EXPECT_EQ(call("GET", "/api/v1/state").body["measured_warnings"], Json::array());
  Joints<double> q{0, 1.2, 1.5, 0, 0.4, 0};
  q[4] = (0.05 - arm.arm.offset[4]) / arm.arm.direction[4];  // phi5 = 0.05: near the wrist singularity
  driver.setPresent(q);
  sup.tick(Supervisor::Clock::now());
  const Json w = call("GET", "/api/v1/state").body["measured_warnings"];
  ASSERT_EQ(w.size(), 1u) << w;
  EXPECT_EQ(w[0]["code"], "NEAR_WRIST_SINGULARITY");
  EXPECT_NEAR(w[0]["value"].get<double>(), std::sin(0.05), 1e-9);
  EXPECT_EQ(w[0]["message"].get<std::string>().rfind("measured arm: ", 0), 0u);
}

// Fault matrix S10: a bus that cannot carry the cycle rate (6 motors at 57,600 baud) is
// reported in state (rate, flag, a BUS_SATURATED warning) and as an event when it begins and ends.
TEST_F(RestApiTest, ASaturatedBusIsReported) {
  driver.setBusSaturated(true, 28.4);
  sup.tick(Supervisor::Clock::now());
  const Json st = call("GET", "/api/v1/state").body;
  EXPECT_EQ(st["link"]["saturated"], true);
  EXPECT_NEAR(st["link"]["cycle_rate_hz"].get<double>(), 28.4, 1e-12);
  bool warned = false;
  for (const auto& w : st["warnings"]) warned = warned || (w["code"] == "BUS_SATURATED" && w["message"].get<std::string>().find("57,600") != std::string::npos);
  EXPECT_TRUE(warned) << st["warnings"];
  driver.setBusSaturated(false, 100);
  sup.tick(Supervisor::Clock::now());
  EXPECT_EQ(call("GET", "/api/v1/state").body["link"]["saturated"], false);
  std::vector<std::string> codes;
  for (const auto& e : sup.takeEvents()) codes.push_back(e.code);
  EXPECT_EQ(codes, (std::vector<std::string>{"BUS_SATURATED", "BUS_RECOVERED"}));
}

// Every documented operation answers with one of its documented status codes.
TEST_F(RestApiTest, EveryOpenApiOperationAnswersAsDocumented) {
  const Json doc = openApiDocument(arm, "test");
  int operations = 0;
  for (const auto& [path, item] : doc["paths"].items()) {
    for (const auto& [method, op] : item.items()) {
      std::string body;
      if (op.contains("requestBody")) body = op["requestBody"]["content"]["application/json"]["example"].dump();
      std::string upper = method;
      for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      const RestReply r = call(upper.c_str(), path.c_str(), body);
      EXPECT_TRUE(op["responses"].contains(std::to_string(r.status))) << upper << " " << path << " -> " << r.status;
      ++operations;
    }
  }
  EXPECT_GE(operations, 15);
}

}  // namespace
