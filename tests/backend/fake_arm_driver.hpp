#pragma once
// A scriptable ArmDriver for supervisor unit tests: records every goal it is given and lets
// the test set the link state, faults and present positions. Test-only by design.
#include <mutex>
#include <vector>

#include "ik6r/motion/arm_port.hpp"

namespace ik6r::test {

class FakeArmDriver : public motion::ArmPort {
 public:
  FakeArmDriver() {
    state_.link = motion::LinkState::connected;
    state_.needs_rearm = true;
  }
  motion::PortStatus start() override { return {}; }
  void stop() override {}
  motion::ArmState state() const override {
    std::lock_guard lock(mutex_);
    return state_;
  }
  motion::PortStatus enableTorque() override {
    std::lock_guard lock(mutex_);
    if (refuse_torque) return motion::PortStatus::fail(motion::PortCode::bus_error, "refused by the test");
    for (std::size_t i = 0; i < 6; ++i) state_.goal[i] = state_.motor[i].position;
    state_.torque_on = true;
    state_.needs_rearm = false;
    return {};
  }
  motion::PortStatus disableTorque() override {
    std::lock_guard lock(mutex_);
    state_.torque_on = false;
    return {};
  }
  void command(const std::array<double, 6>& goal) override {
    std::lock_guard lock(mutex_);
    goals.push_back(goal);
    state_.goal = goal;
  }
  // accept_clock: plays a driver with its own bus cycle (the test then calls the clock).
  bool setMotionClock(motion::MotionClock* c) override {
    clock = c;
    return accept_clock;
  }
  motion::PortStatus rebootFaulted() override {
    std::lock_guard lock(mutex_);
    if (!state_.fault) return motion::PortStatus::fail(motion::PortCode::wrong_state, "no motor reports a hardware error");
    ++reboots;
    state_.fault = false;
    state_.torque_on = false;
    state_.needs_rearm = true;
    for (std::size_t i = 0; i < 6; ++i) state_.goal[i] = state_.motor[i].position;
    return {};
  }
  void hold() override {
    std::lock_guard lock(mutex_);
    ++holds;
    for (std::size_t i = 0; i < 6; ++i) state_.goal[i] = state_.motor[i].position;
  }

  void setPresent(const std::array<double, 6>& q) {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < 6; ++i) state_.motor[i].position = q[i];
  }
  void setLink(motion::LinkState s) {
    std::lock_guard lock(mutex_);
    state_.link = s;
  }
  void setBusSaturated(bool on, double rate_hz) {
    std::lock_guard lock(mutex_);
    state_.bus_saturated = on;
    state_.cycle_rate_hz = rate_hz;
    state_.bus_warning = on ? "bus saturated: 28 Hz of 100 Hz asked (57,600 baud, 35 ms a cycle on the wire)" : "";
  }
  void setFault(bool f) {
    std::lock_guard lock(mutex_);
    state_.fault = f;
    state_.needs_rearm = f || state_.needs_rearm;
  }
  // A motor's fault as a port reports it (code 0 and no text: none).
  void setMotorFault(std::size_t joint, std::uint32_t code, const char* text) {
    std::lock_guard lock(mutex_);
    motion::MotorFault& f = state_.motor[joint].fault;
    f.active = code != 0 || text[0] != '\0';
    f.code = code;
    f.text = text;
    state_.fault = false;
    for (const auto& m : state_.motor) state_.fault = state_.fault || m.fault.active;
    state_.needs_rearm = state_.fault || state_.needs_rearm;
  }
  // A motor rebooted or shut down on its own (torque off): the driver asks for a re-arm.
  void setNeedsRearm(bool v) {
    std::lock_guard lock(mutex_);
    state_.needs_rearm = v;
  }
  std::size_t goalCount() const {
    std::lock_guard lock(mutex_);
    return goals.size();
  }

  std::vector<std::array<double, 6>> goals;
  int holds = 0;
  int reboots = 0;
  bool accept_clock = false;
  motion::MotionClock* clock = nullptr;
  bool refuse_torque = false;

 private:
  mutable std::mutex mutex_;
  motion::ArmState state_{};
};

}  // namespace ik6r::test
