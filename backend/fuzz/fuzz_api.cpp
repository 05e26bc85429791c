// libFuzzer target for everything a client can send the server as text: the REST routes (with
// a supervisor over a fake driver, so /arm and /move reach a real goal path), the WebSocket ops
// through WsApi's dispatch (target, joints, jog, the safety and control ops), and the
// arm-description loader. Checked beyond "no crash and no sanitizer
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
#include "ik6r/wire/api.hpp"
#include "ik6r/server/rest_api.hpp"
#include "ik6r/motion/supervisor.hpp"
#include "ik6r/server/ws_api.hpp"

namespace {

using namespace ik6r;
using namespace ik6r::server;

struct World {
  ArmDescription arm = paperArmDescription();
  test::FakeArmDriver driver;
  Supervisor supervisor{arm, &driver, SupervisorConfig{}};
  RestApi api{arm, supervisor, Json{{"name", "fuzz"}}, [] { return StateContext{}; }};
  WsApi ws{arm, supervisor, [](const std::string& c) { return Json{{"op", "control"}, {"you", c == "ws-fuzz"}}; },
           [] { return 0.0; }};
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
  if (!allFinite(r.body)) fail("reply with a non-finite number");
  if (r.status == 400) {
    const auto e = r.body.find("error");
    if (e == r.body.end() || !e->contains("field") || !(*e)["field"].is_string() || (*e)["field"].get<std::string>().empty())
      fail("400 without the field it is about");
  }
}

// Every frame a WebSocket reply holds must parse (strictly serialised: toWire already ran, so
// a stray byte would show as U+FFFD, not as a failure; what is checked is that it is JSON).
void checkFrames(const WsReply& r) {
  for (const std::string& e : r.events) {
    const Json j = Json::parse(e, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op")) fail("a WebSocket event that is not an op object");
    if (j["op"] == "error" && (!j["error"].contains("field") || j["error"]["field"].get<std::string>().empty()))
      fail("an error frame without the field it is about");
    if (firstInvalidUtf8(e) != std::string_view::npos) fail("a WebSocket event that is not UTF-8");
  }
  for (const std::string* slot : {&r.ik, &r.motion})
    if (!slot->empty() && Json::parse(*slot, nullptr, false).is_discarded()) fail("a latest-wins frame that is not JSON");
}

// A WebSocket session's op dispatch, the coalesced target included, on the controller's session.
void throughWebSocket(World& w, WsSessionState& session, std::string_view text) {
  const auto now = Supervisor::Clock::now();
  WsReply r = w.ws.handle(session, text, now);
  checkFrames(r);
  if (r.target) checkFrames(w.ws.solveTarget(session, *r.target, now));
  // The ApiError path of the parsers, serialised strictly (nlohmann's default throws on a
  // byte that is not UTF-8): an error message that quotes a client's bytes is found here.
  if (const Parsed<Json> parsed = parseRequest(text); !parsed) {
    if (parsed.error().field.empty()) fail("ApiError without a field");
    Json reply = errorJson(parsed.error());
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
    static WsSessionState session = [] {
      WsSessionState s;
      s.id = "ws-fuzz";
      return s;
    }();
    throughWebSocket(w, session, body);
    for (int i = 0; i < 2; ++i) w.supervisor.tick(Supervisor::Clock::now());
    for (const auto& goal : w.driver.goals)
      for (double q : goal)
        if (!std::isfinite(q)) fail("a non-finite goal reached the driver");
    w.driver.goals.clear();
  } else {
    try {
      (void)parseArmDescription(std::string(body));
    } catch (const std::exception&) {  // the configuration edge reports by throwing
    }
  }
  return 0;
}
