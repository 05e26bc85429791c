#include "ik6r/dxl/sim_bus.hpp"

#include <algorithm>
#include <cmath>

namespace ik6r::dxl {
namespace {

struct Item {
  std::uint16_t address;
  std::uint8_t size;
  bool writable;
};

// The control-table items the bridge uses (control_table.hpp; Indirect Address/Data and
// External Port are not simulated: writing them is an Access Error, reading gives zeros).
constexpr Item kItems[] = {
    {pro::kModelNumber, 2, false},      {pro::kModelInformation, 4, false},
    {pro::kFirmwareVersion, 1, false},  {pro::kId, 1, true},
    {pro::kBaudRate, 1, true},          {pro::kReturnDelayTime, 1, true},
    {pro::kOperatingMode, 1, true},     {pro::kHomingOffset, 4, true},
    {pro::kMovingThreshold, 4, true},   {pro::kTemperatureLimit, 1, true},
    {pro::kMaxVoltageLimit, 2, true},   {pro::kMinVoltageLimit, 2, true},
    {pro::kAccelerationLimit, 4, true}, {pro::kTorqueLimit, 2, true},
    {pro::kVelocityLimit, 4, true},     {pro::kMaxPositionLimit, 4, true},
    {pro::kMinPositionLimit, 4, true},  {pro::kShutdown, 1, true},
    {pro::kTorqueEnable, 1, true},      {pro::kLedRed, 1, true},
    {564, 1, true},                     {565, 1, true},  // LED green, blue
    {586, 2, true},                     {588, 2, true},  // velocity I, P gain
    {594, 2, true},                                      // position P gain
    {pro::kGoalPosition, 4, true},      {pro::kGoalVelocity, 4, true},
    {pro::kGoalTorque, 2, true},        {pro::kGoalAcceleration, 4, true},
    {pro::kMoving, 1, false},           {pro::kPresentPosition, 4, false},
    {pro::kPresentVelocity, 4, false},  {pro::kPresentCurrent, 2, false},
    {pro::kPresentInputVoltage, 2, false}, {pro::kPresentTemperature, 1, false},
    {pro::kRegisteredInstruction, 1, false}, {pro::kStatusReturnLevel, 1, true},
    {pro::kHardwareErrorStatus, 1, false},
};

const Item* itemAt(std::uint16_t address) noexcept {
  for (const Item& item : kItems)
    if (item.address == address) return &item;
  return nullptr;
}

constexpr std::uint8_t kResultOk = 0;
constexpr auto kDataRange = static_cast<std::uint8_t>(ErrorNumber::data_range);
constexpr auto kDataLength = static_cast<std::uint8_t>(ErrorNumber::data_length);
constexpr auto kDataLimit = static_cast<std::uint8_t>(ErrorNumber::data_limit);
constexpr auto kAccess = static_cast<std::uint8_t>(ErrorNumber::access);
constexpr auto kInstructionError = static_cast<std::uint8_t>(ErrorNumber::instruction);

// Velocity units are motor rpm: 1000/60 pulses/s; acceleration units 58000 rev/min^2 at the
// motor: 58000/3600 * 1000 pulses/s^2 (the PRO table's units).
constexpr double kPulsesPerSecondPerVelocityUnit = 1000.0 / 60.0;
constexpr double kPulsesPerSecond2PerAccelUnit = 58000.0 / 3600.0 * 1000.0;
constexpr std::int32_t kFactoryVelocityLimit = 17000;  // H54-200 page; used for all three here

}  // namespace

bool touchesGoalPosition(std::uint16_t address, std::size_t length) noexcept {
  const std::size_t end = std::size_t(address) + length;
  return address < pro::kGoalPosition + 4 && end > pro::kGoalPosition;
}

SimMotor::SimMotor(const SimMotorSetup& setup) : id_(setup.id), model_(setup.model) {
  set16(pro::kModelNumber, static_cast<std::int16_t>(setup.model_number != 0 ? setup.model_number : model_->number));
  set32(pro::kModelInformation, static_cast<std::int32_t>(setup.model_information));
  table_[pro::kFirmwareVersion] = 0;
  table_[pro::kId] = id_;
  table_[pro::kBaudRate] = 3;
  table_[pro::kReturnDelayTime] = 250;
  table_[pro::kOperatingMode] = 3;
  set32(pro::kMovingThreshold, 50);
  table_[pro::kTemperatureLimit] = 80;
  set16(pro::kMaxVoltageLimit, 400);
  set16(pro::kMinVoltageLimit, 150);
  set32(pro::kAccelerationLimit, 2147483647);
  set16(pro::kTorqueLimit, 620);
  set32(pro::kVelocityLimit, kFactoryVelocityLimit);
  set32(pro::kMaxPositionLimit, model_->max_pulse);
  set32(pro::kMinPositionLimit, -model_->max_pulse);
  table_[pro::kShutdown] = 0x3A;
  table_[pro::kStatusReturnLevel] = 2;
  set16(pro::kPresentInputVoltage, 240);
  table_[pro::kPresentTemperature] = 30;
  position_ = std::clamp(double(setup.initial_pulses), -double(model_->max_pulse), double(model_->max_pulse));
  resetRam();
}

std::int32_t SimMotor::value32(std::uint16_t a) const noexcept {
  return static_cast<std::int32_t>(readLe32(&table_[a]));
}

void SimMotor::set32(std::uint16_t a, std::int32_t value) noexcept {
  const auto v = static_cast<std::uint32_t>(value);
  for (int k = 0; k < 4; ++k) table_[std::size_t(a) + std::size_t(k)] = static_cast<std::uint8_t>((v >> (8 * k)) & 0xFFu);
}

void SimMotor::set16(std::uint16_t a, std::int16_t value) noexcept {
  const auto v = static_cast<std::uint16_t>(value);
  table_[a] = static_cast<std::uint8_t>(v & 0xFFu);
  table_[std::size_t(a) + 1] = static_cast<std::uint8_t>(v >> 8);
}

void SimMotor::resetRam() {
  for (std::size_t a = pro::kTorqueEnable; a < pro::kMoving; ++a) table_[a] = 0;
  velocity_ = 0;
  publishMotion();
  set32(pro::kGoalPosition, presentPulses());
}

void SimMotor::publishMotion() {
  set32(pro::kPresentPosition, static_cast<std::int32_t>(std::lround(position_)));
  set32(pro::kPresentVelocity, static_cast<std::int32_t>(std::lround(velocity_ / kPulsesPerSecondPerVelocityUnit)));
  // Current: a crude model (proportional to speed) so the field is alive, never a claim of physics.
  set16(pro::kPresentCurrent, static_cast<std::int16_t>(std::lround(velocity_ / kPulsesPerSecondPerVelocityUnit / 200.0)));
  table_[pro::kMoving] = std::fabs(velocity_) > 0 ? 1 : 0;
}

void SimMotor::advance(double dt) {
  if (dt <= 0) return;
  if (!torqueOn()) {
    velocity_ = 0;
    publishMotion();
    return;
  }
  const double goal = double(goalPulses());
  const double distance = goal - position_;
  const std::int32_t goal_velocity = value32(pro::kGoalVelocity);
  const std::int32_t goal_accel = value32(pro::kGoalAcceleration);
  const double vmax = kPulsesPerSecondPerVelocityUnit *
                      double(goal_velocity != 0 ? std::abs(goal_velocity) : value32(pro::kVelocityLimit));
  if (std::fabs(distance) < 0.5) {
    position_ = goal;
    velocity_ = 0;
  } else if (goal_velocity != 0 && goal_accel != 0) {
    // Trapezoid: accelerate toward the goal, brake so as to stop on it.
    const double amax = kPulsesPerSecond2PerAccelUnit * double(goal_accel);
    const double dir = distance > 0 ? 1.0 : -1.0;
    const double brake_speed = std::sqrt(2.0 * amax * std::fabs(distance));
    const double target = dir * std::min(vmax, brake_speed);
    const double dv = std::clamp(target - velocity_, -amax * dt, amax * dt);
    velocity_ += dv;
    double step = velocity_ * dt;
    if (std::fabs(step) >= std::fabs(distance)) {
      step = distance;
      velocity_ = 0;
    }
    position_ += step;
  } else {
    const double step = std::clamp(distance, -vmax * dt, vmax * dt);
    position_ += step;
    velocity_ = step / dt;
    if (position_ == goal) velocity_ = 0;
  }
  publishMotion();
}

std::uint8_t SimMotor::read(std::uint16_t address, std::uint16_t length, std::vector<std::uint8_t>& out) const {
  out.clear();
  if (length == 0 || std::size_t(address) + length > table_.size()) return kAccess;
  out.assign(table_.begin() + address, table_.begin() + address + length);
  return kResultOk;
}

std::uint8_t SimMotor::write(std::uint16_t address, const std::vector<std::uint8_t>& data) {
  if (data.empty()) return kDataLength;
  // Validate every item first: a rejected write changes nothing.
  std::size_t offset = 0;
  while (offset < data.size()) {
    const Item* item = itemAt(static_cast<std::uint16_t>(address + offset));
    if (item == nullptr || !item->writable) return kAccess;
    if (offset + item->size > data.size()) return kDataLength;
    if (item->address < pro::kEepromEnd && torqueOn()) return kAccess;
    const std::uint8_t* v = data.data() + offset;
    const auto v32 = [v] { return static_cast<std::int32_t>(readLe32(v)); };
    switch (item->address) {
      case pro::kTorqueEnable:
        if (v[0] > 1) return kDataRange;
        if (hardwareError() != 0 && v[0] == 1) return kAccess;  // latched until reboot
        break;
      case pro::kReturnDelayTime:
        if (v[0] > 254) return kDataRange;
        break;
      case pro::kStatusReturnLevel:
        if (v[0] > 2) return kDataRange;
        break;
      case pro::kMaxPositionLimit:
      case pro::kMinPositionLimit:
        if (std::abs(v32()) > model_->max_pulse) return kDataRange;
        break;
      case pro::kGoalPosition:
        if (v32() < minLimit() || v32() > maxLimit()) return kDataLimit;
        break;
      case pro::kGoalVelocity:
        if (std::abs(v32()) > value32(pro::kVelocityLimit)) return kDataLimit;
        break;
      default:
        break;
    }
    offset += item->size;
  }
  offset = 0;
  while (offset < data.size()) {
    const Item* item = itemAt(static_cast<std::uint16_t>(address + offset));
    const std::uint8_t* v = data.data() + offset;
    if (item->address == pro::kGoalPosition && !torqueOn()) {
      // Goals are ignored while torque is off (the motor would jump on the next enable).
    } else if (item->address == pro::kTorqueEnable) {
      const bool was_on = torqueOn();
      table_[pro::kTorqueEnable] = v[0];
      if (v[0] == 1 && !was_on) set32(pro::kGoalPosition, presentPulses());  // enable holds where it is
      if (v[0] == 0) velocity_ = 0;
    } else {
      std::copy(v, v + item->size, table_.begin() + item->address);
    }
    offset += item->size;
  }
  publishMotion();
  return kResultOk;
}

void SimMotor::raiseHardwareError(std::uint8_t bits) {
  table_[pro::kHardwareErrorStatus] = static_cast<std::uint8_t>(table_[pro::kHardwareErrorStatus] | bits);
  table_[pro::kTorqueEnable] = 0;
  velocity_ = 0;
  publishMotion();
}

void SimMotor::reboot() {
  table_[pro::kHardwareErrorStatus] = 0;
  resetRam();
}

SimBus::SimBus(const std::vector<SimMotorSetup>& motors, std::uint64_t seed) : rng_(seed) {
  std::vector<SimMotorSetup> sorted = motors;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (const SimMotorSetup& s : sorted) motors_.emplace_back(s);
}

void SimBus::advance(double dt) {
  for (SimMotor& m : motors_) m.advance(dt);
}

SimMotor* SimBus::motor(std::uint8_t id) noexcept {
  for (SimMotor& m : motors_)
    if (m.id() == id) return &m;
  return nullptr;
}

void SimBus::reply(const SimMotor& m, std::uint8_t error, std::vector<std::uint8_t> data, bool is_ping,
                   bool is_read, std::vector<SimReply>& replies) {
  const std::uint8_t level = m.statusReturnLevel();
  if (!is_ping && (level == 0 || (level == 1 && !is_read))) return;
  ++counters_.replies;
  if (faults_.drop_replies > 0) {
    --faults_.drop_replies;
    ++counters_.dropped;
    return;
  }
  SimReply r;
  r.delay_s = 2e-6 * m.returnDelay();
  r.bytes = encode(statusPacket(m.id(), static_cast<std::uint8_t>(error | m.alertByte()), std::move(data)));
  if (r.bytes.empty())  // the data would not fit in one frame (a read of ~1000 bytes)
    r.bytes = encode(statusPacket(m.id(), static_cast<std::uint8_t>(kDataRange | m.alertByte())));
  if (faults_.corrupt_replies > 0) {
    --faults_.corrupt_replies;
    ++counters_.corrupted;
    r.bytes[r.bytes.size() - 1] ^= 0x5A;
  }
  if (faults_.truncate_replies > 0) {
    --faults_.truncate_replies;
    ++counters_.truncated;
    r.bytes.resize(r.bytes.size() / 2);
  }
  if (faults_.junk_replies > 0) {
    --faults_.junk_replies;
    ++counters_.junked;
    std::vector<std::uint8_t> noise(1 + rng_() % 16);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng_());
    noise.insert(noise.end(), {0xFF, 0xFF, 0xFD});  // a false header start
    r.bytes.insert(r.bytes.begin(), noise.begin(), noise.end());
  }
  replies.push_back(std::move(r));
}

void SimBus::handleSyncWrite(const Packet& p, bool& wrote_goal) {
  if (p.params.size() < 4) return;
  const std::uint16_t address = readLe16(p.params.data());
  const std::uint16_t length = readLe16(p.params.data() + 2);
  if (length == 0) return;
  for (std::size_t k = 4; k + 1 + length <= p.params.size(); k += 1u + length) {
    SimMotor* m = motor(p.params[k]);
    if (m == nullptr) continue;
    const std::vector<std::uint8_t> data(p.params.begin() + static_cast<std::ptrdiff_t>(k + 1),
                                         p.params.begin() + static_cast<std::ptrdiff_t>(k + 1 + length));
    m->write(address, data);
    if (touchesGoalPosition(address, length)) wrote_goal = true;
  }
}

void SimBus::handleBulkWrite(const Packet& p, bool& wrote_goal) {
  std::size_t k = 0;
  while (k + 5 <= p.params.size()) {
    const std::uint8_t id = p.params[k];
    const std::uint16_t address = readLe16(p.params.data() + k + 1);
    const std::uint16_t length = readLe16(p.params.data() + k + 3);
    k += 5;
    if (k + length > p.params.size()) return;
    const std::vector<std::uint8_t> data(p.params.begin() + static_cast<std::ptrdiff_t>(k),
                                         p.params.begin() + static_cast<std::ptrdiff_t>(k + length));
    k += length;
    if (SimMotor* m = motor(id)) {
      m->write(address, data);
      if (touchesGoalPosition(address, length)) wrote_goal = true;
    }
  }
}

void SimBus::handle(const Packet& p, std::vector<SimReply>& replies) {
  if (p.isStatus()) return;  // another master's reply, or our own echo: not an instruction
  ++counters_.instructions;
  const bool broadcast = p.id == kBroadcastId;
  SimMotor* target = broadcast ? nullptr : motor(p.id);
  if (!broadcast && target == nullptr) return;  // nobody with that ID on the bus
  bool wrote_goal = false;
  std::vector<std::uint8_t> data;
  switch (p.instruction) {
    case Instruction::ping:
      for (SimMotor& m : motors_) {
        if (!broadcast && &m != target) continue;
        std::vector<std::uint8_t> info;
        m.read(pro::kModelNumber, 2, info);
        info.push_back(0);  // firmware version
        reply(m, 0, std::move(info), true, false, replies);
      }
      break;
    case Instruction::read: {
      if (p.params.size() != 4) {
        if (target) reply(*target, kDataLength, {}, false, true, replies);
        break;
      }
      const std::uint16_t address = readLe16(p.params.data());
      const std::uint16_t length = readLe16(p.params.data() + 2);
      if (target) {
        const std::uint8_t e = target->read(address, length, data);
        reply(*target, e, data, false, true, replies);
      }
      break;
    }
    case Instruction::write: {
      if (p.params.size() < 3) {
        if (target) reply(*target, kDataLength, {}, false, false, replies);
        break;
      }
      const std::uint16_t address = readLe16(p.params.data());
      const std::vector<std::uint8_t> value(p.params.begin() + 2, p.params.end());
      for (SimMotor& m : motors_) {
        if (!broadcast && &m != target) continue;
        const std::uint8_t e = m.write(address, value);
        if (!broadcast) reply(m, e, {}, false, false, replies);
      }
      wrote_goal = touchesGoalPosition(address, value.size());
      break;
    }
    case Instruction::reboot:
      for (SimMotor& m : motors_) {
        if (!broadcast && &m != target) continue;
        if (!broadcast) reply(m, 0, {}, false, false, replies);  // answered, then it restarts
        m.reboot();
      }
      break;
    case Instruction::sync_read:
    case Instruction::bulk_read: {
      if (!broadcast) break;
      const bool sync = p.instruction == Instruction::sync_read;
      if (sync && p.params.size() < 5) break;
      const std::size_t first = sync ? 4 : 0;
      const std::size_t stride = sync ? 1 : 5;
      for (std::size_t k = first; k + stride <= p.params.size(); k += stride) {
        SimMotor* m = motor(p.params[k]);
        if (m == nullptr) continue;
        const std::uint16_t address = sync ? readLe16(p.params.data()) : readLe16(p.params.data() + k + 1);
        const std::uint16_t length = sync ? readLe16(p.params.data() + 2) : readLe16(p.params.data() + k + 3);
        const std::uint8_t e = m->read(address, length, data);
        reply(*m, e, data, false, true, replies);  // in parameter-list order, as the SDK expects
      }
      break;
    }
    case Instruction::sync_write:
      if (broadcast) handleSyncWrite(p, wrote_goal);
      break;
    case Instruction::bulk_write:
      if (broadcast) handleBulkWrite(p, wrote_goal);
      break;
    default:
      // Reg Write/Action/Factory Reset/Clear/fast reads are not supported on this bus.
      if (target) reply(*target, kInstructionError, {}, false, false, replies);
      break;
  }
  if (wrote_goal) ++counters_.goal_writes;
}

}  // namespace ik6r::dxl
