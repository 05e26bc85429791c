#include "ik6r/server/rest_api.hpp"

#include "ik6r/server/access.hpp"
#include "ik6r/wire/openapi.hpp"
#include "ik6r/urdf/urdf_arm.hpp"

#include <cstdio>
#include <random>

namespace ik6r::server {
namespace {

constexpr std::string_view kPrefix = "/api/v1";

RestReply bad(const ApiError& e) { return {400, errorJson(e), "", ""}; }

RestReply methodNotAllowed(const char* allow) {
  return {405, errorJson("method", std::string("use ") + allow), allow, ""};
}

// 128 random bits as hex: a lease is a secret among local processes, not a password.
std::string newLease() {
  static std::mutex m;
  static std::random_device device;
  static std::mt19937_64 rng(((std::uint64_t{device()} << 32) ^ device()));
  std::lock_guard lock(m);
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(rng()),
                static_cast<unsigned long long>(rng()));
  return buf;
}

// GET /robot's "meshes": each on the frame it rides (robot.frames' index), its pose there as
// a position and a row-major rotation, its URL and scale.
Json withMeshes(Json robot, const std::vector<urdf::MeshVisual>& meshes) {
  Json list = Json::array();
  for (const auto& m : meshes) {
    const auto& R = m.pose.R.m;
    list.push_back({{"frame", m.frame},
                    {"position", {m.pose.p.x, m.pose.p.y, m.pose.p.z}},
                    {"rotation", {R[0][0], R[0][1], R[0][2], R[1][0], R[1][1], R[1][2], R[2][0], R[2][1], R[2][2]}},
                    {"url", m.uri},
                    {"scale", {m.scale.x, m.scale.y, m.scale.z}}});
  }
  robot["meshes"] = std::move(list);
  return robot;
}

Parsed<Json> parseBody(std::string_view body) {
  if (body.empty()) return ApiError{"body", "missing (a JSON object is required)"};
  return parseRequest(body);
}

}  // namespace

RestApi::RestApi(const ArmDescription& arm, Supervisor& supervisor, Json info,
                 std::function<StateContext()> state_context, const std::vector<urdf::MeshVisual>& meshes,
                 std::function<TextAnswer()> reachability)
    : arm_(arm),
      supervisor_(supervisor),
      info_(std::move(info)),
      robot_(withMeshes(robotJson(arm), meshes)),
      robot_urdf_(urdf::exportUrdf(arm)),
      reachability_(std::move(reachability)),
      openapi_(openApiDocument(arm, info_.value("version", ""))),
      state_context_(std::move(state_context)) {}

bool RestApi::isApiPath(std::string_view path) noexcept {
  return path == "/ik" || path == "/fk" || path == kPrefix ||
         (path.size() > kPrefix.size() && path.substr(0, kPrefix.size()) == kPrefix && path[kPrefix.size()] == '/');
}

bool RestApi::isPublicPath(std::string_view path) noexcept { return path == "/api/v1/openapi.json"; }

Json RestApi::controlJson(const std::string& client) const {
  const auto owner = supervisor_.controller();
  return {{"owner", owner ? Json(*owner) : Json(nullptr)}, {"you", owner && *owner == client}};
}

std::string RestApi::actingClient(const RestRequest& r) const {
  const auto owner = supervisor_.controller();
  if (!owner || *owner != r.client) return r.client;  // not the holder either way
  std::lock_guard lock(lease_mutex_);
  if (lease_holder_ == r.client && !lease_.empty() && sameSecret(r.lease, lease_)) return r.client;
  return r.client + " (without its lease)";
}

bool RestApi::actsAsHolder(const RestRequest& r) const {
  const auto owner = supervisor_.controller();
  return owner && *owner == r.client && actingClient(r) == r.client;
}

RestReply RestApi::requestControl(const RestRequest& r) const {
  const auto owner = supervisor_.controller();
  if (owner && *owner == r.client && actingClient(r) != r.client) {
    Json body = controlJson("");
    body["error_code"] = errorCodeJson(kControlFailed, r.client + " holds control under a lease this request does not carry "
                                                                  "(X-Ik6r-Lease); name yourself with X-Ik6r-Client");
    return {409, std::move(body), "", ""};
  }
  if (!supervisor_.requestControl(r.client)) return {409, controlJson(r.client), "", ""};
  Json body = controlJson(r.client);
  std::lock_guard lock(lease_mutex_);
  if (!(lease_holder_ == r.client && sameSecret(r.lease, lease_))) {
    lease_holder_ = r.client;
    lease_ = newLease();
  }
  body["lease"] = lease_;
  return {200, std::move(body), "", ""};
}

RestReply RestApi::refusal(const Verdict& v) const {
  switch (v.refusal) {
    case Refusal::ok: return {200, Json::object(), "", ""};
    case Refusal::not_controller:
      return {409, {{"error_code", errorCodeJson(kControlFailed, v.message)}, {"control", controlJson("")}}, "", ""};
    case Refusal::estopped: return {423, {{"error_code", errorCodeJson(kPreempted, v.message)}}, "", ""};
    case Refusal::disarmed:
    case Refusal::armed:
    case Refusal::no_link:
    case Refusal::driver_error: return {409, {{"error_code", errorCodeJson(kControlFailed, v.message)}}, "", ""};
    case Refusal::deadman:
    case Refusal::jump:
    case Refusal::limits: return {422, {{"error_code", errorCodeJson(kInvalidMotionPlan, v.message)}}, "", ""};
  }
  return {500, errorJson("", "unknown refusal"), "", ""};
}

RestReply RestApi::ik(const RestRequest& r) const {
  const Parsed<Json> body = parseBody(r.body);
  if (!body) return bad(body.error());
  const Parsed<IkRequest> req = parseIkRequest(*body, arm_);
  if (!req) return bad(req.error());
  const Joints<double> seed = req->seed ? *req->seed : supervisor_.commanded();
  std::optional<std::string> text = ikReplyText(arm_, solveIk(arm_, req->pose, seed, req->options));
  if (!text) return {500, errorJson(nonFiniteReply()), "", ""};
  return {200, Json(), "", std::move(*text)};
}

RestReply RestApi::fk(const RestRequest& r) const {
  const Parsed<Json> body = parseBody(r.body);
  if (!body) return bad(body.error());
  if (const Parsed<void> known = allowOnly(*body, "", {"joint_state"}); !known) return bad(known.error());
  const auto js = body->find("joint_state");
  if (js == body->end()) return bad({"joint_state", "missing"});
  const Parsed<Joints<double>> q = parseJointState(*js, "joint_state", arm_);
  if (!q) return bad(q.error());
  return {200, fkReplyJson(arm_, *q), "", ""};
}

RestReply RestApi::move(const RestRequest& r) const {
  const Parsed<Json> body = parseBody(r.body);
  if (!body) return bad(body.error());
  const std::string client = actingClient(r);
  // Refuse early (409/423) before parsing further: the caller learns the real obstacle.
  if (Verdict v = supervisor_.mayCommand(client); !v.ok()) return refusal(v);
  const bool has_joints = body->contains("joint_state"), has_pose = body->contains("pose");
  if (has_joints == has_pose) return bad({"body", "give exactly one of joint_state, pose"});
  Joints<double> target{};
  if (has_joints) {
    if (const Parsed<void> known = allowOnly(*body, "", {"joint_state"}); !known) return bad(known.error());
    const Parsed<Joints<double>> q = parseJointState((*body)["joint_state"], "joint_state", arm_);
    if (!q) return bad(q.error());
    target = *q;
  } else {
    const Parsed<IkRequest> req = parseIkRequest(*body, arm_);
    if (!req) return bad(req.error());
    const Joints<double> seed = req->seed ? *req->seed : supervisor_.commanded();
    const IkAnswer a = solveIk(arm_, req->pose, seed, req->options);
    if (!usable(a)) {
      Json reply = ikReplyJson(arm_, a);
      return {422, {{"error_code", reply["error_code"]}, {"ik", std::move(reply)}}, "", ""};
    }
    target = a.best.solution.q;
  }
  if (Verdict v = supervisor_.moveTarget(client, target, r.received); !v.ok()) return refusal(v);
  return {202, {{"accepted", true}, {"target", jointStateJson(arm_, target)}}, "", ""};
}

RestReply RestApi::handle(const RestRequest& r) const {
  if (!isApiPath(r.path)) return {404, errorJson("path", "no such route"), "", ""};
  const RestRoute* known = nullptr;
  for (const RestRoute& k : kRestRoutes)
    if (k.path == r.path) known = &k;
  if (known == nullptr) return {404, errorJson("path", "no such route"), "", ""};
  const std::string_view method = r.method == "HEAD" ? std::string_view("GET") : r.method;
  if (method != known->method) return methodNotAllowed(known->method == "GET" ? "GET" : "POST");
  std::string_view path = r.path;
  if (path == "/ik") path = "/api/v1/ik";
  if (path == "/fk") path = "/api/v1/fk";
  const std::string_view route = path.substr(kPrefix.size());
  if (route == "/info") return {200, info_, "", ""};
  if (route == "/robot") return {200, robot_, "", ""};
  if (route == "/robot.urdf") return {200, {}, "", robot_urdf_, "application/xml"};
  if (route == "/reachability") {
    if (!reachability_) return {404, errorJson("path", "no reachability map in this server"), "", ""};
    TextAnswer a = reachability_();
    return {a.status, {}, "", std::move(a.body)};
  }
  if (route == "/openapi.json") return {200, openapi_, "", ""};
  if (route == "/state") return {200, stateJson(arm_, supervisor_.snapshot(), state_context_(), actingClient(r)), "", ""};
  if (route == "/ik") return ik(r);
  if (route == "/fk") return fk(r);
  if (route == "/move") return move(r);
  if (route == "/estop") {
    supervisor_.estop(r.client, "REST /estop");
    return {200, {{"estop", true}}, "", ""};
  }
  if (route == "/estop/reset") {
    if (Verdict v = supervisor_.resetEstop(actingClient(r)); !v.ok()) return refusal(v);
    return {200, {{"estop", false}}, "", ""};
  }
  if (route == "/arm") {
    if (Verdict v = supervisor_.arm(actingClient(r)); !v.ok()) return refusal(v);
    return {200, {{"armed", true}}, "", ""};
  }
  if (route == "/reboot") {
    if (!r.body.empty()) {
      const Parsed<Json> body = parseBody(r.body);
      if (!body) return bad(body.error());
      if (const Parsed<void> empty = allowOnly(*body, "", {}); !empty) return bad(empty.error());
    }
    if (Verdict v = supervisor_.rebootMotors(actingClient(r)); !v.ok()) return refusal(v);
    return {200, {{"rebooted", true}}, "", ""};
  }
  if (route == "/disarm") {
    supervisor_.disarm(r.client);
    return {200, {{"armed", false}}, "", ""};
  }
  if (route == "/control/request") return requestControl(r);
  if (route == "/control/release") {
    const std::string client = actingClient(r);
    supervisor_.releaseControl(client);
    return {200, controlJson(client), "", ""};
  }
  return {404, errorJson("path", "no such route"), "", ""};
}

}  // namespace ik6r::server
