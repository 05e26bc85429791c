#pragma once
// The mock board process: a SimBus served on a pty master or a TCP socket, with a text control
// socket for fault injection and a JSON-lines record of every instruction received.
#include <cstdint>
#include <string>
#include <vector>

#include "ik6r/dxl/joint_mapping.hpp"
#include "ik6r/dxl/sim_bus.hpp"

namespace ik6r::mockboard {

struct Options {
  bool use_pty = true;
  std::string listen_url;      // tcp://host:port when !use_pty
  std::string link_path;       // pty only: a symlink kept pointing at the current slave
  std::string arm = "paper";
  std::vector<double> initial_deg;  // empty: the arm's default pose
  std::string control_path;
  std::string record_path;
  std::uint64_t seed = 1;
  std::uint32_t nonce = 0;     // this session's Model Information on every motor (never 0 once started)
  bool quiet = false;
  bool echo = false;           // echo every instruction back first (a half-duplex adapter)
  double latency_ms = 0;
  // Wire-time model (0: off, bytes pass as fast as the pty or socket takes them). At N baud
  // every byte on the half-duplex bus costs 10/N s, received and sent alike (8N1): a status
  // leaves once the request has fully arrived, the motor's Return Delay Time has passed and its
  // own bytes are out, one status after the other, so a cycle takes what it would on RS-485.
  int wire_baud = 0;
  int drop = 0;
  int corrupt = 0;
  std::vector<int> faulted_ids;  // motors in shutdown (overload) from the start
};

// --wire-baud and the control socket's `wire-baud`: 0 (off), or 9600 up to the PRO's 10.5 Mbps.
inline bool validWireBaud(long long baud) noexcept { return baud == 0 || (baud >= 9600 && baud <= 10500000); }

// Runs until SIGTERM/SIGINT. Returns the process exit code (0 clean, 1 on a start-up failure).
int runMockBoard(const Options& options, const ik6r::dxl::JointMotors& joints,
                 const std::vector<ik6r::dxl::SimMotorSetup>& motors);

}  // namespace ik6r::mockboard
