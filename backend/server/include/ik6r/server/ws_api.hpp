#pragma once
// The WebSocket ops of docs/protocol.md as a pure function of (session state, text, receive
// time) -> frames, beside RestApi: no sockets, so every op and every refusal is unit-testable
// and the API fuzzer reaches op dispatch. The Beast session (backend/server/src/ws_session.cpp) only moves bytes: it
// queues the events in order, keeps the latest-wins slots, and coalesces targets.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ik6r/wire/api.hpp"
#include "ik6r/motion/supervisor.hpp"

namespace ik6r::server {

// What one WebSocket session remembers between messages.
struct WsSessionState {
  std::string id;                                // the control identity ("ws-...")
  std::optional<std::int64_t> last_seq;          // of `target`
  std::optional<std::int64_t> last_jog_seq;      // of `jog`
  std::optional<JogAnchor> jog_anchor;           // the Cartesian jog stream being followed
  std::optional<Joints<double>> last_solution;   // the seed of a preview target without one
  std::uint64_t stale_seq = 0;                   // targets ignored for an old seq
};

// The frames one message produces.
struct WsReply {
  std::vector<std::string> events;  // in order: acks, errors, pongs, control replies
  std::string ik;                   // the `ik` latest-wins slot ("": unchanged)
  std::string motion;               // the `joints`/`jog` latest-wins slot ("": unchanged)
  std::optional<Json> target;       // a `target` to coalesce, then solve with solveTarget()
  bool control_changed = false;     // every session should hear the control owner again
};

class WsApi {
 public:
  using Clock = std::chrono::steady_clock;
  // control(client): the `control` message as `client` sees it; stamp(): the server clock (s).
  WsApi(const ArmDescription& arm, Supervisor& supervisor, std::function<Json(const std::string&)> control,
        std::function<double()> stamp);

  // The `hello` the server speaks first.
  std::string hello(const WsSessionState& s, const Json& robot, double state_rate_hz) const;
  // One text frame: every answer, a client's mistakes included, is in the reply. Only what is
  // no client's fault (an allocation failure, a bug) throws, into the session's net.
  WsReply handle(WsSessionState& s, std::string_view text, Clock::time_point received) const;
  // A coalesced `target` (from WsReply::target), solved when the session gets to it.
  WsReply solveTarget(WsSessionState& s, const Json& msg, Clock::time_point received) const;
  // The error frame for a message that is not text (a binary frame).
  static std::string binaryFrameError();

 private:
  void dispatch(WsSessionState& s, WsReply& out, Json msg, Clock::time_point received) const;
  // The ops with a reply of their own: it goes into `out`, or the error it returns is sent.
  Parsed<void> joints(WsSessionState& s, WsReply& out, const Json& msg, const Json& id, Clock::time_point received) const;
  Parsed<void> jog(WsSessionState& s, WsReply& out, const Json& msg, const Json& id, Clock::time_point received) const;
  Parsed<void> target(WsSessionState& s, WsReply& out, const Json& msg, const Json& id, Clock::time_point received) const;

  const ArmDescription& arm_;
  Supervisor& supervisor_;
  std::function<Json(const std::string&)> control_;
  std::function<double()> stamp_;
};

}  // namespace ik6r::server
