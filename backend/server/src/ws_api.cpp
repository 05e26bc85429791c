#include "ik6r/server/ws_api.hpp"

namespace ik6r::server {
namespace {

// An error frame holds strings and the message's id (a string or an integer): nothing that can
// fail allFinite.
void sendError(WsReply& out, const Json* id, const ApiError& error) {
  Json e = errorJson(error);
  e["op"] = "error";
  e["id"] = id ? *id : Json(nullptr);
  out.events.push_back(toWire(e));
}
// Every other event of a message `id`: one with a number that is not finite goes out as the
// error frame naming "reply" instead.
void send(WsReply& out, const Json& id, const Json& j) {
  if (!allFinite(j)) return sendError(out, &id, nonFiniteReply());
  out.events.push_back(toWire(j));
}
void ack(WsReply& out, const Json& id, const char* of, Json extra = Json::object()) {
  extra["op"] = "ack";
  extra["id"] = id;
  extra["of"] = of;
  send(out, id, extra);
}
void refusal(WsReply& out, const Json& id, const char* of, const Verdict& v) {
  Json e = errorJson("op", v.message);
  e["op"] = "error";
  e["id"] = id;
  e["of"] = of;
  e["error"]["code"] = to_string(v.refusal);
  send(out, id, e);
}
// Ack or refusal, as a verdict says.
void answer(WsReply& out, const Json& id, const char* of, const Verdict& v, Json extra = Json::object()) {
  if (v.ok()) ack(out, id, of, std::move(extra));
  else refusal(out, id, of, v);
}

// Each op's keys (docs/protocol.md); anything else is an error naming it (docs/safety.md, row V6),
// checked before the op acts. The ops that stop (estop, jog_stop, disarm) are not checked: they
// act whatever else their message holds. An unknown op is left to its own error.
Parsed<void> allowOpFields(const Json& msg, const std::string& op) {
  if (op == "target") return allowOnly(msg, "", {"op", "id", "seq", "pose", "seed", "branch", "options", "live"});
  if (op == "joints") return allowOnly(msg, "", {"op", "id", "joint_state", "live"});
  if (op == "jog") return allowOnly(msg, "", {"op", "id", "seq", "joint_delta", "cartesian", "frame", "live"});
  if (op == "ping") return allowOnly(msg, "", {"op", "id", "t0"});
  if (op == "enable") return allowOnly(msg, "", {"op", "id", "held"});
  if (op == "identify") return allowOnly(msg, "", {"op", "id", "name"});
  if (op == "handover") return allowOnly(msg, "", {"op", "id", "accept"});
  if (op == "request_handover") return allowOnly(msg, "", {"op", "id"});
  if (op == "estop_reset" || op == "arm" || op == "reboot" || op == "request_control" || op == "release_control")
    return allowOnly(msg, "", {"op", "id"});
  return {};
}

Parsed<bool> liveFlag(const Json& msg) {
  const auto live = msg.find("live");
  if (live == msg.end() || live->is_null()) return false;
  if (!live->is_boolean()) return ApiError{"live", "must be true or false"};
  return live->get<bool>();
}

Parsed<bool> boolMember(const Json& msg, const char* key) {
  const auto v = msg.find(key);
  if (v == msg.end() || !v->is_boolean()) return ApiError{key, "must be true or false"};
  return v->get<bool>();
}

// `identify`'s name: 1 to 40 bytes, no control characters.
Parsed<std::string> clientName(const Json& msg) {
  const auto n = msg.find("name");
  if (n == msg.end() || !n->is_string()) return ApiError{"name", "must be a string"};
  const std::string& name = n->get_ref<const std::string&>();
  if (name.empty() || name.size() > 40) return ApiError{"name", "must be 1 to 40 bytes"};
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) return ApiError{"name", "must not hold control characters"};
  return name;
}

// A `seq` newer than the last one (then remembered by the caller), or none. One that is not
// newer is an error, counted in `stale` where the caller keeps a count.
Parsed<std::optional<std::int64_t>> newerSeq(const Json& msg, const std::optional<std::int64_t>& last,
                                             std::uint64_t* stale = nullptr) {
  const auto s = msg.find("seq");
  if (s == msg.end() || s->is_null()) return std::optional<std::int64_t>();
  const Parsed<std::int64_t> seq = parseInteger(*s, "seq", 0, kMaxSeq);
  if (!seq) return seq.error();
  if (last && *seq <= *last) {
    if (stale) ++*stale;
    return ApiError{"seq", "not newer than " + std::to_string(*last) + ": ignored"};
  }
  return std::optional<std::int64_t>(*seq);
}

Json refusalJson(const Verdict& v) { return {{"code", to_string(v.refusal)}, {"message", v.message}}; }

}  // namespace

WsApi::WsApi(const ArmDescription& arm, Supervisor& supervisor, std::function<Json(const std::string&)> control,
             std::function<double()> stamp)
    : arm_(arm), supervisor_(supervisor), control_(std::move(control)), stamp_(std::move(stamp)) {}

std::string WsApi::hello(const WsSessionState& s, const Json& robot, double state_rate_hz) const {
  const Json hello = {{"op", "hello"},
                      {"version", PROJECT_VERSION_STRING},
                      {"session", s.id},
                      {"robot", robot},
                      {"capabilities", {"ik", "fk", "target", "joints", "jog", "jog_stop", "estop", "control", "arm",
                                        "reboot", "enable", "identify", "handover", "ping"}},
                      {"state_rate_hz", state_rate_hz},
                      {"stale_timeout_s", supervisor_.config().stale_timeout_s},
                      // The most one jog message may ask (parseJog refuses more), so that the
                      // page sizes its steps from the server's bounds instead of restating them.
                      {"jog_bounds", {{"linear_m", kJogMaxLinear}, {"angular_rad", kJogMaxAngular},
                                      {"joint_rad", kJogMaxJointStep}}}};
  return toWire(hello);
}

std::string WsApi::binaryFrameError() {
  return toWire(Json{{"op", "error"}, {"id", nullptr},
                     {"error", {{"field", "frame"}, {"message", "binary frames are not accepted: send JSON text"}}}});
}

WsReply WsApi::handle(WsSessionState& s, std::string_view text, Clock::time_point received) const {
  WsReply out;
  Parsed<Json> msg = parseRequest(text);
  if (!msg) {
    sendError(out, nullptr, msg.error());
    return out;
  }
  dispatch(s, out, std::move(msg).value(), received);
  return out;
}

void WsApi::dispatch(WsSessionState& s, WsReply& out, Json msg, Clock::time_point received) const {
  const Json id = msg.contains("id") ? msg["id"] : Json(nullptr);
  if (!id.is_null() && !id.is_string() && !id.is_number_integer())
    return sendError(out, nullptr, {"id", "must be a string or an integer"});
  const auto op_it = msg.find("op");
  if (op_it == msg.end() || !op_it->is_string()) return sendError(out, &id, {"op", "missing or not a string"});
  const std::string op = op_it->get<std::string>();
  const std::string& me = s.id;
  auto controlReply = [&] {
    Json c = control_(me);
    c["id"] = id;
    send(out, id, c);
    out.control_changed = true;
  };
  auto reportError = [&](const Parsed<void>& done) {
    if (!done) sendError(out, &id, done.error());
  };
  if (const Parsed<void> known = allowOpFields(msg, op); !known) return sendError(out, &id, known.error());
  if (op == "target") {
    out.target = std::move(msg);  // coalesced by the session: only the newest is solved
    return;
  }
  if (op == "joints") return reportError(joints(s, out, msg, id, received));
  if (op == "jog") return reportError(jog(s, out, msg, id, received));
  if (op == "jog_stop") {
    s.jog_anchor.reset();
    return answer(out, id, "jog_stop", supervisor_.stopStream(me));
  }
  if (op == "estop") {
    supervisor_.estop(me, "WebSocket estop");
    return ack(out, id, "estop", {{"estop", true}});
  }
  if (op == "estop_reset") return answer(out, id, "estop_reset", supervisor_.resetEstop(me), {{"estop", false}});
  if (op == "arm") return answer(out, id, "arm", supervisor_.arm(me), {{"armed", true}});
  if (op == "enable") {
    const Parsed<bool> held = boolMember(msg, "held");
    if (!held) return sendError(out, &id, held.error());
    return answer(out, id, "enable", supervisor_.enable(me, *held, received), {{"held", *held}});
  }
  if (op == "reboot") return answer(out, id, "reboot", supervisor_.rebootMotors(me), {{"rebooted", true}});
  if (op == "disarm") {
    supervisor_.disarm(me);
    return ack(out, id, "disarm", {{"armed", false}});
  }
  if (op == "request_control") {
    supervisor_.requestControl(me);
    return controlReply();
  }
  if (op == "release_control") {
    supervisor_.releaseControl(me);
    return controlReply();
  }
  if (op == "identify") {
    const Parsed<std::string> name = clientName(msg);
    if (!name) return sendError(out, &id, name.error());
    supervisor_.nameClient(me, *name);
    ack(out, id, "identify", {{"name", *name}});
    out.control_changed = true;
    return;
  }
  if (op == "request_handover") {
    const Verdict v = supervisor_.requestHandover(me, received);
    if (v.ok()) return controlReply();
    const SupervisorSnapshot snap = supervisor_.snapshot();
    if (snap.handover_from && *snap.handover_from == me)
      return ack(out, id, "request_handover", {{"pending", true}, {"message", v.message}, {"expires_in_s", snap.handover_left_s}});
    return refusal(out, id, "request_handover", v);
  }
  if (op == "handover") {
    const Parsed<bool> accept = boolMember(msg, "accept");
    if (!accept) return sendError(out, &id, accept.error());
    const Verdict v = supervisor_.answerHandover(me, *accept);
    if (!v.ok()) return refusal(out, id, "handover", v);
    ack(out, id, "handover", {{"accept", *accept}});
    out.control_changed = true;
    return;
  }
  if (op == "ping") {
    Json pong = {{"op", "pong"}, {"id", id}, {"t0", nullptr}, {"t_server", stamp_()}};
    if (const auto t0 = msg.find("t0"); t0 != msg.end() && t0->is_number()) pong["t0"] = *t0;
    return send(out, id, pong);
  }
  return sendError(out, &id, {"op", "unknown op \"" + op + "\""});
}

WsReply WsApi::solveTarget(WsSessionState& s, const Json& msg, Clock::time_point received) const {
  WsReply out;
  const Json id = msg.contains("id") ? msg["id"] : Json(nullptr);
  if (const Parsed<void> done = target(s, out, msg, id, received); !done) sendError(out, &id, done.error());
  return out;
}

Parsed<void> WsApi::target(WsSessionState& s, WsReply& out, const Json& msg, const Json& id,
                           Clock::time_point received) const {
  const auto t0 = Clock::now();
  const Parsed<std::optional<std::int64_t>> seq = newerSeq(msg, s.last_seq, &s.stale_seq);
  if (!seq) return seq.error();
  const auto pose_it = msg.find("pose");
  if (pose_it == msg.end()) return ApiError{"pose", "missing"};
  const Parsed<Pose<double>> pose = parsePose(*pose_it, "pose");
  if (!pose) return pose.error();
  const Parsed<bool> live = liveFlag(msg);
  if (!live) return live.error();
  int branch = -1;
  if (const auto b = msg.find("branch"); b != msg.end() && !b->is_null()) {
    const Parsed<std::int64_t> slot = parseInteger(*b, "branch", 0, 7);
    if (!slot) return slot.error();
    branch = static_cast<int>(*slot);
  }
  Joints<double> seed{};
  if (const auto sd = msg.find("seed"); sd != msg.end() && !sd->is_null()) {
    const Parsed<Joints<double>> given = parseJointState(*sd, "seed", arm_);
    if (!given) return given.error();
    seed = *given;
  } else {
    seed = *live || !s.last_solution ? supervisor_.commanded() : *s.last_solution;
  }
  const auto o = msg.find("options");
  const Parsed<Options<double>> options = parseIkOptions(o == msg.end() ? nullptr : &*o, "options");
  if (!options) return options.error();
  if (*seq) s.last_seq = *seq;

  IkAnswer answer = solveIk(arm_, *pose, seed, *options);
  if (branch >= 0) {
    const auto& slot = answer.solutions.slot[static_cast<std::size_t>(branch)];
    if (slot.valid()) {
      answer.best.index = branch;
      answer.best.solution = slot;
      answer.best.status = slot.status;
    }
  }
  Json extra = Json::object();
  bool accepted = false;
  if (*live) {
    Verdict v;
    if (!usable(answer)) v = {Refusal::jump, "no valid IK solution: not sent"};
    else v = supervisor_.streamTarget(s.id, answer.best.solution.q, answer.best.index, received);
    accepted = v.ok();
    if (!accepted) extra["refusal"] = refusalJson(v);
  }
  if (usable(answer)) s.last_solution = answer.best.solution.q;
  extra["op"] = "ik";
  extra["id"] = id;
  extra["seq"] = *seq ? Json(**seq) : Json(nullptr);
  extra["accepted"] = accepted;
  extra["solve_us"] = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  std::optional<std::string> reply = ikReplyText(arm_, answer, extra);
  if (!reply) return nonFiniteReply();
  out.ik = std::move(*reply);
  return {};
}

Parsed<void> WsApi::joints(WsSessionState& s, WsReply& out, const Json& msg, const Json& id,
                           Clock::time_point received) const {
  const auto js = msg.find("joint_state");
  if (js == msg.end()) return ApiError{"joint_state", "missing"};
  const Parsed<Joints<double>> q = parseJointState(*js, "joint_state", arm_);
  if (!q) return q.error();
  const Parsed<bool> live = liveFlag(msg);
  if (!live) return live.error();
  Json reply = {{"op", "joints"}, {"id", id}, {"accepted", false}, {"joint_state", jointStateJson(arm_, *q)}};
  if (*live) {
    const Verdict v = supervisor_.streamTarget(s.id, *q, -1, received);
    reply["accepted"] = v.ok();
    if (!v.ok()) reply["refusal"] = refusalJson(v);
  }
  // Latest wins (a slot shared with `jog`, apart from `ik`): a client streaming at 1 kHz
  // that reads slowly gets the newest.
  if (!allFinite(reply)) return nonFiniteReply();
  out.motion = toWire(reply);
  return {};
}

// A bounded increment (docs/protocol.md `jog`): never a velocity, and the same path to the arm
// as `joints` (control, arming, e-stop, stale hold, jump guard and speed limits all apply). Not
// coalesced: each increment is solved as it arrives (one FK and at most one IK), and the reply
// is latest-wins in the slot it shares with `joints`.
Parsed<void> WsApi::jog(WsSessionState& s, WsReply& out, const Json& msg, const Json& id,
                        Clock::time_point received) const {
  const Parsed<std::optional<std::int64_t>> seq = newerSeq(msg, s.last_jog_seq);
  if (!seq) return seq.error();
  const Parsed<JogRequest> request = parseJog(msg, arm_);
  if (!request) return request.error();
  const Parsed<bool> live = liveFlag(msg);
  if (!live) return live.error();
  if (*seq) s.last_jog_seq = *seq;
  const SupervisorSnapshot snap = supervisor_.snapshot();
  // Cartesian increments add up from the previous jog's pose while the supervisor still
  // follows exactly that target for this session; anything else (stale, another target,
  // disarm, e-stop) starts again from the commanded joints.
  if (s.jog_anchor && !(snap.live && snap.controller == s.id && snap.target == s.jog_anchor->q)) s.jog_anchor.reset();
  const JogAnchor* anchor = request->cartesian && s.jog_anchor ? &*s.jog_anchor : nullptr;
  const JogResult r = applyJog(arm_, *request, snap.commanded, anchor);
  Json reply = {{"op", "jog"},
                {"id", id},
                {"seq", *seq ? Json(**seq) : Json(nullptr)},
                {"accepted", false},
                {"saturated", r.saturated},
                {"error_code", r.ok ? errorCodeJson(kSuccess) : errorCodeJson(kNoIkSolution, r.message)},
                {"best_index", r.branch},
                {"from", jointStateJson(arm_, anchor ? anchor->q : snap.commanded)},
                {"joint_state", jointStateJson(arm_, r.q)},
                {"pose", poseJson(r.pose)}};
  if (*live) {
    // A refusal for who is asking comes first (an observer hears not_controller, not limits).
    Verdict v = supervisor_.mayCommand(s.id);
    if (v.ok()) v = r.ok ? supervisor_.streamTarget(s.id, r.q, r.branch, received) : Verdict{Refusal::limits, r.message};
    reply["accepted"] = v.ok();
    if (!v.ok()) reply["refusal"] = refusalJson(v);
    if (v.ok() && request->cartesian) s.jog_anchor = JogAnchor{r.pose, r.q, r.branch};
    else s.jog_anchor.reset();
  }
  if (!allFinite(reply)) return nonFiniteReply();
  out.motion = toWire(reply);
  return {};
}

}  // namespace ik6r::server
