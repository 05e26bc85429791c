// libFuzzer target for everything a client can send the server as text: the REST routes (with
// a supervisor over a fake driver, so /arm and /move reach a real goal path), the WebSocket
// message parsers, and the arm-description loader. Checked beyond "no crash and no sanitizer
// report": every reply (and every WebSocket error frame) serialises strictly to a JSON object
// with finite numbers, a 400 names its field, and no goal reaches the driver with a non-finite
// joint.
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fake_arm_driver.hpp"
#include "ik6r/arm_description.hpp"
#include "ik6r/server/api.hpp"
#include "ik6r/server/rest_api.hpp"
#include "ik6r/server/supervisor.hpp"

namespace {

using namespace ik6r;
using namespace ik6r::server;

struct World {
  ArmDescription arm = paperArmDescription();
  test::FakeArmDriver driver;
  Supervisor supervisor{arm, &driver, SupervisorConfig{}};
  RestApi api{arm, supervisor, Json{{"name", "fuzz"}}, [] { return StateContext{}; }};
};

struct Route {
  const char* method;
  const char* path;
};
constexpr Route kRoutes[] = {
    {"POST", "/api/v1/ik"},  {"POST", "/api/v1/fk"},    {"POST", "/ik"},
    {"POST", "/fk"},         {"POST", "/api/v1/move"},  {"POST", "/api/v1/arm"},
    {"POST", "/api/v1/control/request"}, {"POST", "/api/v1/estop/reset"}, {"GET", "/api/v1/state"},
};
constexpr std::size_t kRouteCount = sizeof kRoutes / sizeof kRoutes[0];

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_api: %s\n", what);
  std::abort();
}

// Serialised as strictly as possible (nlohmann's default throws on a byte that is not UTF-8;
// the server's toWire would mend it), so an error message that quotes a client's bytes is
// found here, not by a client.
std::string serialiseStrictly(const Json& j) {
  try {
    return j.dump();
  } catch (const std::exception&) {
    fail("a reply that does not serialise (text that is not UTF-8)");
  }
}

void checkReply(const RestReply& r) {
  if (r.status < 200 || r.status > 599) fail("status out of range");
  if (!r.text.empty()) {
    if (firstInvalidUtf8(r.text) != std::string_view::npos) fail("pre-serialised reply is not UTF-8");
    const Json j = Json::parse(r.text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) fail("pre-serialised reply is not a JSON object");
    return;
  }
  if (!r.body.is_object()) fail("reply is not a JSON object");
  (void)serialiseStrictly(r.body);
  try {
    requireFinite(r.body);
  } catch (const std::exception&) {
    fail("reply with a non-finite number");
  }
  if (r.status == 400) {
    const auto e = r.body.find("error");
    if (e == r.body.end() || !e->contains("field") || !(*e)["field"].is_string() || (*e)["field"].get<std::string>().empty())
      fail("400 without the field it is about");
  }
}

// What a WebSocket session does with a text frame before it reaches the supervisor.
void parseLikeWebSocket(const World& w, std::string_view text) {
  try {
    const Json msg = parseRequest(text);
    if (const auto p = msg.find("pose"); p != msg.end()) {
      const Pose<double> pose = parsePose(*p, "pose");
      const auto o = msg.find("options");
      const Options<double> options = parseIkOptions(o == msg.end() ? nullptr : &*o, "options");
      Joints<double> seed{};
      if (const auto s = msg.find("seed"); s != msg.end()) seed = parseJointState(*s, "seed", w.arm);
      const IkAnswer answer = solveIk(w.arm, pose, seed, options);
      const Json reply = Json::parse(ikReplyText(w.arm, answer), nullptr, false);
      if (reply.is_discarded()) fail("ik reply text is not JSON");
    }
    if (const auto js = msg.find("joint_state"); js != msg.end()) (void)parseJointState(*js, "joint_state", w.arm);
    if (msg.contains("joint_delta") || msg.contains("cartesian")) {
      const JogRequest jog = parseJog(msg, w.arm);
      const JogResult r = applyJog(w.arm, jog, w.supervisor.commanded(), nullptr);
      for (double q : r.q)
        if (!std::isfinite(q)) fail("jog result with a non-finite joint");
    }
  } catch (const ApiError& e) {
    if (e.field().empty()) fail("ApiError without a field");
    Json reply = errorJson(e.field(), e.what());  // the session's error frame
    reply["op"] = "error";
    (void)serialiseStrictly(reply);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static World w;
  // Control as a REST client takes it: the lease from control/request rides on every request.
  static const std::string lease = [] {
    RestRequest r;
    r.method = "POST";
    r.path = "/api/v1/control/request";
    const RestReply granted = w.api.handle(r);
    (void)w.supervisor.arm("rest");
    return granted.body.value("lease", std::string());
  }();
  if (size == 0) return 0;
  const std::string_view body(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::size_t pick = data[0] % (kRouteCount + 2);
  if (pick < kRouteCount) {
    RestRequest r;
    r.method = kRoutes[pick].method;
    r.path = kRoutes[pick].path;
    r.body = body;
    r.lease = lease;
    checkReply(w.api.handle(r));
    for (int i = 0; i < 2; ++i) w.supervisor.tick(Supervisor::Clock::now());  // let a /move reach the driver
    for (const auto& goal : w.driver.goals)
      for (double q : goal)
        if (!std::isfinite(q)) fail("a non-finite goal reached the driver");
    w.driver.goals.clear();
  } else if (pick == kRouteCount) {
    parseLikeWebSocket(w, body);
  } else {
    try {
      (void)parseArmDescription(std::string(body));
    } catch (const std::exception&) {  // the configuration edge reports by throwing
    }
  }
  return 0;
}
