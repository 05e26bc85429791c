#pragma once
// The arm driver: the only code that talks to the motors. The backend sees joint radians,
// states and link status; it never sees Dynamixel bytes (DESIGN.md section 6).
//
// CONTRACT shared by serial/ (implements it) and backend/ (uses it). Change it only together.
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "ik6r/arm_description.hpp"

namespace ik6r::dxl {

enum class LinkState : std::uint8_t { connecting, connected, lost, reconnecting, stopped };
const char* to_string(LinkState s) noexcept;

struct DriverConfig {
  std::string port;               // "/dev/ttyACM0", a pty path, or "tcp://host:port"
  int baud = 1000000;             // ignored for tcp://; 1200 is refused (OpenCR bootloader)
  double cycle_hz = 100.0;        // sync write + sync read cycle
  int lost_after_failed_cycles = 3;
  double max_step_rad = 0.05;     // last line of defence: |goal_k - goal_{k-1}| per cycle
  int retries = 1;                // per transaction
  ik6r::ArmDescription arm;       // motor IDs, models, directions, zero offsets, limits
  // Added by serial/ (all optional; the defaults suit a U2D2/OpenCR at 1 Mbps and the mock):
  double reply_margin_s = 0.034;  // reply deadline = wire time of the bytes + this margin (the
                                  // SDK's 2 x 16 ms USB latency timer + 2 ms: a stock U2D2 works)
  double reconnect_initial_s = 0.1;  // reopen backoff, doubling up to reconnect_max_s
  double reconnect_max_s = 1.0;
  int status_every_cycles = 5;    // Torque Enable + Hardware Error Status poll (reboot detection)
  int goal_repeat_cycles = 2;     // a changed goal is sent, then repeated this many cycles, then
                                  // nothing until it changes again (no frames while idle)
};

struct MotorState {
  double position = 0;            // rad, in joint space q
  double velocity = 0;            // rad/s
  double current = 0;             // A (or raw units scaled; documented in the impl)
  std::uint8_t hardware_error = 0;
  bool alert = false;             // alert bit of the status packet error byte
  bool torque_on = false;
  std::uint32_t errors = 0;       // failed transactions with this motor
};
// MotorState units: position rad and velocity rad/s in joint space (direction applied);
// current in A at the motor (Present Current x 16.11328 mA on H54, x 4.02832 mA on H42),
// sign as the joint direction.

struct ArmState {
  LinkState link = LinkState::connecting;
  bool torque_on = false;         // all six torque enabled
  bool needs_rearm = true;        // set after start, any reconnect, reboot or fault
  bool fault = false;             // a motor reports alert / hardware error
  std::array<MotorState, 6> motor{};
  std::array<double, 6> goal{};   // rad: last goal actually sent (== present after a fault)
  double link_quality = 0;        // good replies / requests over a recent window, 0..1
  std::uint64_t cycles = 0;
  double cycle_age_s = 0;         // seconds since the last good cycle, at the time of the snapshot
  std::uint64_t stamp_ns = 0;     // steady clock of the last good read
  std::string message;            // last error in words ("" if none)
  // Added by serial/:
  std::uint64_t ignored_commands = 0;  // command() calls dropped (disarmed, link down, NaN, ...)
  std::uint64_t limited_steps = 0;     // goals shortened by max_step_rad or the joint limits
  std::uint64_t reconnects = 0;        // successful re-opens after a loss
  std::uint64_t goal_frames = 0;       // sync writes of Goal Position sent
  // Cycle rate (docs/safety.md, row S10). When a cycle's bus traffic takes longer than 1/cycle_hz (6
  // motors at 57,600 baud: ~35 ms), the next cycle starts as soon as it ends: the rate settles
  // at what the bus allows, with no burst of catch-up cycles and the latest goal only.
  double cycle_rate_hz = 0;            // measured over the last 32 cycles (0 until 8 have run)
  double cycle_busy_s = 0;             // mean time one cycle's transactions took, same window
  double cycle_wire_s = 0;             // of which the wire itself: bytes x 10 / baud, same window
  std::uint64_t overruns = 0;          // cycles that took longer than 1/cycle_hz
  bool bus_saturated = false;          // the bus cannot carry cycle_hz: below 90 % of it, cycles
                                       // as long as the period and mostly wire time (a slow host
                                       // is not a saturated bus); cleared at 95 %
  std::string bus_warning;             // while bus_saturated: "bus saturated: 28 Hz of 100 Hz
                                       // asked (57,600 baud, 35 ms a cycle on the wire)"; else ""
};

// The motion clock of an arm (the supervisor): when a driver has one, every cycle asks it for
// the goal of the frame about to be sent, with the time since the previous cycle, so that the
// arm takes exactly one bounded step per frame on the bus, on the bus's own clock. Called on
// the driver's cycle thread with none of the driver's locks held; it may call state(), hold()
// and command() (which is how a goal it returns is applied).
class MotionClock {
 public:
  virtual ~MotionClock() = default;
  // The goal for this frame, or false for none (the last goal stays).
  virtual bool nextGoal(std::chrono::steady_clock::time_point now, double dt_s, std::array<double, 6>& goal) = 0;
};

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;

  // Sets (or, with nullptr, removes) the motion clock; returns when no call of the previous
  // one is in flight. False: this driver has no cycle of its own (the caller then steps the
  // arm itself through command()).
  virtual bool setMotionClock(MotionClock* clock) {
    (void)clock;
    return false;
  }

  // Opens the port, pings every ID, checks model numbers, writes Return Delay Time 0 and the
  // position limits (torque off), reads present positions and sets goal := present, then
  // starts the cycle thread. Returns false with a message on any failure (nothing moved);
  // state() then says link == stopped with that message, and start() may be called again.
  virtual bool start(std::string& error) = 0;
  // Stops the cycle thread; torque is left as it is (the motors hold their last goal).
  virtual void stop() = 0;

  // Latest snapshot; never blocks on the bus.
  virtual ArmState state() const = 0;

  // Torque on all six: first goal := present, then Torque Enable. Clears needs_rearm.
  virtual bool enableTorque(std::string& error) = 0;
  // Torque off (the motors go limp): used by e-stop only if the operator asks; the server's
  // e-stop holds position instead.
  virtual bool disableTorque(std::string& error) = 0;

  // Latest-wins goal slot, joint radians. Ignored (and counted) while torque is off, the link
  // is not connected, or needs_rearm is set. The cycle sends at most max_step_rad from the
  // previous goal per joint.
  virtual void command(const std::array<double, 6>& goal) = 0;
  // goal := present position now; the next cycle sends it.
  virtual void hold() = 0;

  // Added by serial/: sends Reboot to every motor that reports a hardware error (the only way
  // to clear a PRO shutdown). Torque is off afterwards and needs_rearm stays set. A default so
  // test doubles of this interface need not implement it.
  virtual bool rebootFaulted(std::string& error) {
    error = "reboot not supported by this driver";
    return false;
  }
};

// tty, pty or tcp:// from config.port.
std::unique_ptr<ArmDriver> makeArmDriver(const DriverConfig& config);

}  // namespace ik6r::dxl
