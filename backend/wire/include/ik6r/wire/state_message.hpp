#pragma once
// The `state` message (protocol.md): the supervisor's snapshot and the driver's state as JSON,
// the same for every WebSocket client except `you_control`, and for GET /api/v1/state.
#include <cstdint>
#include <string>

#include "ik6r/wire/api.hpp"
#include "ik6r/motion/supervisor.hpp"

namespace ik6r::server {

struct StateContext {
  std::uint64_t seq = 0;
  double stamp_s = 0;        // server steady clock
  int ws_clients = 0;        // connected WebSocket sessions
  std::uint64_t dropped_state_frames = 0;
  std::uint64_t internal_errors = 0;  // handler faults caught by the session nets (should stay 0)
};

// Without "op"; add it for the WebSocket.
Json stateJson(const ArmDescription& arm, const SupervisorSnapshot& s, const StateContext& c, const std::string& client);

// Active conditions as Warning objects (ESTOP, STALE_COMMAND, LINK_LOST, MOTOR_FAULT).
Json activeWarnings(const SupervisorSnapshot& s);

}  // namespace ik6r::server
