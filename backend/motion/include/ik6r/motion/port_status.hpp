#pragma once
// The one result shape of the arm port and of the serial layer that implements it: a code that
// says what failed and a message that says it in words. Every call of the port that can fail
// (start, enableTorque, disableTorque, rebootFaulted) and every fallible function of serial/
// (openTransport, parseTcpUrl, mapJoints, the driver's own steps) returns a PortStatus; none
// throws. The message is what clients and logs show; the code is for callers that branch.
//
// Not to be confused with the codes on the wire: a Dynamixel status packet's error byte, the
// Hardware Error Status bits (serial/include/ik6r/dxl/control_table.hpp) and the transaction
// outcomes of the bus (TxStatus, IoResult in serial/) are the protocol's and the link's own
// words, one per packet or read; a PortStatus is the result of a whole operation.
//
// Standard library only, like arm_port.hpp: serial/ builds without the backend.
#include <cstdint>
#include <ostream>
#include <string>
#include <utility>

namespace ik6r::motion {

enum class PortCode : std::uint8_t {
  ok,
  bad_config,   // a setting, the arm's motor mapping, the baud or the port name is refused
  bad_url,      // a tcp:// address not of the form tcp://host:port
  open_failed,  // the port cannot be opened, locked, configured or connected (or is in use)
  no_answer,    // a motor did not answer its ping, or the driver did not answer in time
  wrong_motor,  // a motor answers with another model, or the bus's motors changed
  bus_error,    // a read or write on the bus failed (no reply, a bad reply, not confirmed)
  link_down,    // the link is lost or not connected
  motor_fault,  // a motor reports a hardware error
  wrong_state,  // not running, already started, or nothing to do (no fault to reboot)
  unsupported,  // this driver does not do that
};

inline const char* to_string(PortCode c) noexcept {
  switch (c) {
    case PortCode::ok: return "ok";
    case PortCode::bad_config: return "bad_config";
    case PortCode::bad_url: return "bad_url";
    case PortCode::open_failed: return "open_failed";
    case PortCode::no_answer: return "no_answer";
    case PortCode::wrong_motor: return "wrong_motor";
    case PortCode::bus_error: return "bus_error";
    case PortCode::link_down: return "link_down";
    case PortCode::motor_fault: return "motor_fault";
    case PortCode::wrong_state: return "wrong_state";
    case PortCode::unsupported: return "unsupported";
  }
  return "unknown";
}

struct PortStatus {
  PortCode code = PortCode::ok;
  std::string message;  // "" when ok

  bool ok() const noexcept { return code == PortCode::ok; }
  // A failure; `code` must not be ok.
  static PortStatus fail(PortCode code, std::string message) { return {code, std::move(message)}; }
  friend std::ostream& operator<<(std::ostream& os, const PortStatus& s) {
    return s.ok() ? os << "ok" : os << to_string(s.code) << ": " << s.message;
  }
};

}  // namespace ik6r::motion
