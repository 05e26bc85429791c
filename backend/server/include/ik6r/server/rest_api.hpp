#pragma once
// The REST routes of protocol.md as a function of (method, path, body, client): no sockets,
// so the routes are unit-testable and the HTTP session only moves bytes.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <functional>
#include <string>
#include <string_view>

#include "ik6r/wire/api.hpp"
#include "ik6r/wire/state_message.hpp"
#include "ik6r/motion/supervisor.hpp"
#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::server {

// A route RestApi::handle answers: its method (HEAD is answered as GET) and its path.
struct RestRoute {
  std::string_view method;
  std::string_view path;
};
// Every route, in one place: handle() answers 404 for a path not here and 405 for another
// method, and the OpenAPI document lists exactly these (tests/backend/test_openapi.cpp).
inline constexpr RestRoute kRestRoutes[] = {
    {"GET", "/api/v1/info"},           {"GET", "/api/v1/robot"},          {"GET", "/api/v1/robot.urdf"},
    {"GET", "/api/v1/reachability"},   {"GET", "/api/v1/openapi.json"},   {"GET", "/api/v1/state"},
    {"POST", "/api/v1/ik"},            {"POST", "/api/v1/fk"},            {"POST", "/ik"},
    {"POST", "/fk"},                   {"POST", "/api/v1/move"},          {"POST", "/api/v1/estop"},
    {"POST", "/api/v1/estop/reset"},   {"POST", "/api/v1/arm"},           {"POST", "/api/v1/reboot"},
    {"POST", "/api/v1/disarm"},        {"POST", "/api/v1/control/request"}, {"POST", "/api/v1/control/release"},
};

struct RestRequest {
  std::string_view method;  // "GET", "POST", ...
  std::string_view path;    // without the query
  std::string_view body;
  std::string client = "rest";  // control identity ("rest" or "rest:<X-Ik6r-Client>")
  std::string lease;            // the X-Ik6r-Lease header: the secret control/request handed out
  std::chrono::steady_clock::time_point received = std::chrono::steady_clock::now();
};

struct RestReply {
  unsigned status = 200;
  Json body;
  std::string allow;  // for 405
  std::string text;   // when not empty: the body, already serialised (the /ik hot path)
  std::string content_type = "application/json";  // of `text` (GET /robot.urdf: application/xml)
};

class RestApi {
 public:
  // `state_context` supplies the WebSocket-side counters for GET /state.
  // `meshes`: the URDF's link meshes, listed in GET /robot for the page to draw.
  // `reachability`: GET /reachability's status and JSON body (ReachabilityCache::get); without
  // it the route answers 404.
  struct TextAnswer {
    unsigned status;
    std::string body;
  };
  RestApi(const ArmDescription& arm, Supervisor& supervisor, Json info, std::function<StateContext()> state_context,
          const std::vector<urdf::MeshVisual>& meshes = {}, std::function<TextAnswer()> reachability = {});

  // True for the routes this class answers (under /api/v1, plus /ik and /fk).
  static bool isApiPath(std::string_view path) noexcept;
  // Routes that need no token (the OpenAPI document).
  static bool isPublicPath(std::string_view path) noexcept;

  RestReply handle(const RestRequest& request) const;
  // True when the request acts as the control holder (its lease is the valid one).
  bool actsAsHolder(const RestRequest& request) const;

 private:
  RestReply ik(const RestRequest& r) const;
  RestReply fk(const RestRequest& r) const;
  RestReply move(const RestRequest& r) const;
  RestReply refusal(const Verdict& v) const;
  Json controlJson(const std::string& client) const;
  RestReply requestControl(const RestRequest& r) const;
  // REST control is a lease: control/request hands the holder a secret, and only a request
  // that carries it (X-Ik6r-Lease) acts as the holder. Any other request under the same name
  // acts as an identity that never holds control, so one local script cannot move, arm or
  // release under another's control. Requests that make the arm safer (estop, disarm) need none.
  std::string actingClient(const RestRequest& r) const;

  const ArmDescription& arm_;
  Supervisor& supervisor_;
  const Json info_;
  const Json robot_;
  const std::string robot_urdf_;
  const std::function<TextAnswer()> reachability_;  // the arm as a URDF (urdf::exportUrdf), served at /robot.urdf
  const Json openapi_;
  std::function<StateContext()> state_context_;
  mutable std::mutex lease_mutex_;
  mutable std::string lease_holder_;  // the identity the lease was handed to
  mutable std::string lease_;
};

}  // namespace ik6r::server
