#pragma once
// The Dynamixel PRO arm driver: implements the arm port (backend/motion/include/ik6r/motion/
// arm_port.hpp) over a Protocol 2.0 bus. It is the only code that talks to the motors; the
// backend sees joint radians, the link's state and motor faults as a code and a text, never
// Dynamixel bytes (docs/architecture.md, the data path). Its settings (baud, reply margins, status polls) are
// this side's own configuration.
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "ik6r/arm_description.hpp"
#include "ik6r/dxl/status.hpp"
#include "ik6r/motion/arm_port.hpp"

namespace ik6r::dxl {

class Transport;

// The port's types, as the driver's own code and tests name them.
using motion::ArmState;
using motion::LinkState;
using motion::MotionClock;
using motion::MotorFault;
using motion::MotorState;

struct DriverConfig {
  std::string port;               // "/dev/ttyACM0", a pty path, or "tcp://host:port"
  int baud = 1000000;             // ignored for tcp://; 1200 is refused (OpenCR bootloader)
  double cycle_hz = 100.0;        // sync write + sync read cycle
  int lost_after_failed_cycles = 3;
  double max_step_rad = 0.05;     // last line of defence: |goal_k - goal_{k-1}| per cycle
  int retries = 1;                // per transaction
  ik6r::ArmDescription arm;       // motor IDs, models, directions, zero offsets, limits
  // All optional; the defaults suit a U2D2/OpenCR at 1 Mbps and the mock:
  double reply_margin_s = 0.034;  // reply deadline = wire time of the bytes + this margin (the
                                  // SDK's 2 x 16 ms USB latency timer + 2 ms: a stock U2D2 works)
  double reconnect_initial_s = 0.1;  // reopen backoff, doubling up to reconnect_max_s
  double reconnect_max_s = 1.0;
  int status_every_cycles = 5;    // Torque Enable + Hardware Error Status poll (reboot detection)
  int goal_repeat_cycles = 2;     // a changed goal is sent, then repeated this many cycles, then
                                  // nothing until it changes again (no frames while idle)
  // Tests: the transport to use instead of opening `port` (an in-process bus), and no cycle
  // thread (the test runs each cycle with ArmDriver::cycleOnce()).
  std::function<PortStatus(std::unique_ptr<Transport>& out)> open_transport;
  bool cycle_thread = true;
};

// MotorState units: position rad and velocity rad/s in joint space (direction applied);
// current in A at the motor (Present Current x 16.11328 mA on H54, x 4.02832 mA on H42),
// sign as the joint direction. MotorFault: `code` is the Hardware Error Status byte (bit 0
// input voltage, 1 motor hall sensor, 2 overheating, 3 motor encoder, 4 electrical shock,
// 5 overload), `text` its bits in words ("overload"); active with code 0 while a status
// packet's alert bit is set before the byte has been read.

class ArmDriver : public motion::ArmPort {
 public:
  // Opens the port, pings every ID, checks model numbers, writes Return Delay Time 0 and the
  // position limits (torque off), reads present positions and sets goal := present, then
  // starts the cycle thread. A failed PortStatus on any failure (nothing moved); state() then
  // says link == stopped with that message, and start() may be called again.
  PortStatus start() override = 0;

  // Without a cycle thread (DriverConfig::cycle_thread false): requests run at once on the
  // caller's thread, and this runs one cycle now (the goal, the feedback, the status poll when
  // due). Does nothing while the driver is stopped or runs its own thread.
  virtual void cycleOnce() = 0;
};

// tty, pty or tcp:// from config.port.
std::unique_ptr<ArmDriver> makeArmDriver(const DriverConfig& config);

}  // namespace ik6r::dxl
