#pragma once
// The simulated bus of ik6r-mockboard: legacy PRO motors with their control tables, a motion
// model, and faults injected on demand. Pure logic driven by the caller's clock: feed it
// instruction packets and the time, get status frames back (each with the motor's Return
// Delay). No I/O, so it is unit-tested directly; the mock board process wraps it.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/packet.hpp"

namespace ik6r::dxl {

struct SimMotorSetup {
  std::uint8_t id = 1;
  const ModelSpec* model = nullptr;
  std::int32_t initial_pulses = 0;
  std::uint16_t model_number = 0;  // reported Model Number; 0: the model's own (tests fake others)
  // Model Information (address 2, 4 bytes, read-only; zero on a fresh table). ik6r-mockboard puts
  // its per-session nonce here, so a driver that reconnects can tell this board from another.
  std::uint32_t model_information = 0;
};

class SimMotor {
 public:
  explicit SimMotor(const SimMotorSetup& setup);

  std::uint8_t id() const noexcept { return id_; }
  const ModelSpec& model() const noexcept { return *model_; }
  // Motion toward Goal Position within the velocity limit (Goal Velocity, or Velocity Limit when
  // it is 0) and, when both Goal Velocity and Goal Acceleration are set, the acceleration.
  void advance(double dt);

  // Control-table access as the firmware enforces it; the result is the status error number
  // (0 on success). Writes check access, item boundaries, the EEPROM lock, ranges and limits.
  std::uint8_t read(std::uint16_t address, std::uint16_t length, std::vector<std::uint8_t>& out) const;
  std::uint8_t write(std::uint16_t address, const std::vector<std::uint8_t>& data);

  void raiseHardwareError(std::uint8_t bits);  // shutdown: torque off, alert bit set
  void reboot();                               // clears errors, torque off, RAM to defaults

  bool torqueOn() const noexcept { return table_[pro::kTorqueEnable] != 0; }
  std::uint8_t hardwareError() const noexcept { return table_[pro::kHardwareErrorStatus]; }
  std::uint8_t statusReturnLevel() const noexcept { return table_[pro::kStatusReturnLevel]; }
  std::uint8_t returnDelay() const noexcept { return table_[pro::kReturnDelayTime]; }
  std::int32_t presentPulses() const noexcept { return value32(pro::kPresentPosition); }
  std::int32_t goalPulses() const noexcept { return value32(pro::kGoalPosition); }
  std::int32_t minLimit() const noexcept { return value32(pro::kMinPositionLimit); }
  std::int32_t maxLimit() const noexcept { return value32(pro::kMaxPositionLimit); }
  std::uint8_t alertByte() const noexcept { return hardwareError() != 0 ? kErrorAlert : 0; }

 private:
  std::int32_t value32(std::uint16_t address) const noexcept;
  void set32(std::uint16_t address, std::int32_t value) noexcept;
  void set16(std::uint16_t address, std::int16_t value) noexcept;
  void resetRam();
  void publishMotion();

  std::uint8_t id_;
  const ModelSpec* model_;
  std::array<std::uint8_t, pro::kTableSize> table_{};
  double position_ = 0;  // pulses, continuous
  double velocity_ = 0;  // pulses/s
};

struct SimReply {
  std::vector<std::uint8_t> bytes;
  double delay_s = 0;  // Return Delay Time of the motor that answers
};

struct SimFaults {
  int drop_replies = 0;      // the next N replies are not sent
  int corrupt_replies = 0;   // the next N replies get a wrong CRC
  int truncate_replies = 0;  // the next N replies are cut in half
  int junk_replies = 0;      // the next N replies are preceded by noise bytes
};

struct SimCounters {
  std::uint64_t instructions = 0;
  std::uint64_t replies = 0;
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t truncated = 0;
  std::uint64_t junked = 0;
  std::uint64_t goal_writes = 0;  // instruction packets that write Goal Position of some motor
};

class SimBus {
 public:
  SimBus(const std::vector<SimMotorSetup>& motors, std::uint64_t seed);

  void advance(double dt);
  // Executes one instruction packet and appends the status frames it produces, in bus order.
  void handle(const Packet& instruction, std::vector<SimReply>& replies);

  SimMotor* motor(std::uint8_t id) noexcept;
  const std::vector<SimMotor>& motors() const noexcept { return motors_; }
  SimFaults& faults() noexcept { return faults_; }
  const SimCounters& counters() const noexcept { return counters_; }

 private:
  void reply(const SimMotor& m, std::uint8_t error, std::vector<std::uint8_t> data, bool is_ping,
             bool is_read, std::vector<SimReply>& replies);
  void handleSyncWrite(const Packet& p, bool& wrote_goal);
  void handleBulkWrite(const Packet& p, bool& wrote_goal);

  std::vector<SimMotor> motors_;  // in ID order
  SimFaults faults_;
  SimCounters counters_;
  std::mt19937_64 rng_;
};

// True if a write of `length` bytes at `address` touches Goal Position (596..599).
bool touchesGoalPosition(std::uint16_t address, std::size_t length) noexcept;

}  // namespace ik6r::dxl
