// The bus cycle: the motion clock's goal, the goal frame, the feedback read, the status poll,
// faults and torque losses, the measured rate; and the cycle thread. Nothing here allocates
// per cycle (tests/backend/test_motion_no_allocation.cpp).
#include "driver_impl.hpp"

namespace ik6r::dxl {
namespace detail {

void DxlArmDriver::noteTransaction(std::size_t joint, bool good) {
  ++cycle_requests_;
  if (good) ++cycle_good_;
  else ++work_.motor[joint].errors;
}

void DxlArmDriver::resetCycleRate() {
  meter_.reset();
  work_.cycle_rate_hz = 0;
  work_.cycle_busy_s = 0;
  work_.cycle_wire_s = 0;
  work_.bus_saturated = false;
  work_.bus_warning.clear();
}

// docs/safety.md row S10: the measured rate, and whether the bus is what holds it below cycle_hz.
// Saturated below 90 % of the rate asked while a cycle's own transactions take 90 % of the
// period or more and at least half of that is wire time at `baud` (cycles made long by a loaded
// host are not a saturated bus); cleared at 95 % of the rate, or once cycles take under 75 % of
// the period or the wire under 40 % of them (hysteresis: no flicker near a threshold).
void DxlArmDriver::noteCycle(Clock::time_point started, Clock::time_point ended, double wire_s) {
  meter_.add(started, ended - started, wire_s);
  const double period_s = 1.0 / config_.cycle_hz;
  if (std::chrono::duration<double>(ended - started).count() > period_s) ++work_.overruns;
  work_.cycle_rate_hz = meter_.rateHz();
  work_.cycle_busy_s = meter_.busySeconds();
  work_.cycle_wire_s = meter_.wireSeconds();
  if (!meter_.ready()) return;
  const double rate = work_.cycle_rate_hz;
  const double busy = work_.cycle_busy_s;
  const double wire = work_.cycle_wire_s;
  const bool was = work_.bus_saturated;
  work_.bus_saturated = was ? !(rate >= 0.95 * config_.cycle_hz || busy < 0.75 * period_s || wire < 0.4 * busy)
                            : rate < 0.9 * config_.cycle_hz && busy >= 0.9 * period_s && wire >= 0.5 * busy;
  if (!work_.bus_saturated) {
    work_.bus_warning.clear();
    return;
  }
  if (was && ended - warning_written_ < std::chrono::seconds(1)) return;  // calm text, no log spam
  warning_written_ = ended;
  char baud[24];
  formatBaud(config_.baud, baud, sizeof baud);
  char text[128];
  const int n = std::snprintf(text, sizeof text, "bus saturated: %.0f Hz of %g Hz asked (%s baud, %.0f ms a cycle on the wire)",
                              rate, config_.cycle_hz, baud, wire * 1e3);
  if (n > 0) work_.bus_warning.assign(std::string_view(text, std::min(std::size_t(n), sizeof text - 1)));
}

// Sync read of position, velocity and current; missing motors are asked again `retries` times.
// Fixed arrays throughout: this runs every cycle.
bool DxlArmDriver::readFeedback(bool retry, std::array<bool, 6>& ok) {
  ok.fill(false);
  const int rounds = 1 + (retry ? config_.retries : 0);
  for (int round = 0; round < rounds; ++round) {
    IdList ask;
    std::array<std::size_t, 6> which{};
    std::size_t asked = 0;
    for (std::size_t i = 0; i < 6; ++i)
      if (!ok[i]) {
        ask.push_back(joints_[i].id);
        which[asked++] = i;
      }
    if (ask.empty()) break;
    if (bus_->syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, ask, replies_) == TxStatus::link_down) {
      tx_link_down_ = true;
      return false;
    }
    const Replies& replies = replies_;
    for (std::size_t k = 0; k < asked; ++k) {
      const std::size_t i = which[k];
      const Reply& r = replies[k];
      noteTransaction(i, r.ok());
      if (!r.ok()) continue;
      ok[i] = true;
      const JointMotor& j = joints_[i];
      MotorState& m = work_.motor[i];
      const auto pulses = static_cast<std::int32_t>(readLe32(r.data.data()));
      const auto velocity = static_cast<std::int32_t>(readLe32(r.data.data() + 4));
      const auto current = static_cast<std::int16_t>(readLe16(r.data.data() + 10));
      m.position = j.toJoint(pulses);
      m.velocity = double(j.direction) * velocityUnitsToRadPerSecond(*j.model, velocity);
      m.current = double(j.direction) * currentUnitsToAmpere(*j.model, current);
      status_[i].alert = (r.error & kErrorAlert) != 0;
      noteFault(i);
    }
  }
  return std::all_of(ok.begin(), ok.end(), [](bool b) { return b; });
}

// Torque Enable and Hardware Error Status of every motor; false if any did not answer.
// A status packet names no address, so a reply that arrives after its transaction timed out
// can pass for the answer to the next read of the same ID and length: a late Torque Enable = 1
// once read as Hardware Error Status = 1 ("input voltage") on a loaded machine. Torque Enable is
// therefore read as two bytes (with LED Red behind it), a length no other read of the cycle uses.
bool DxlArmDriver::pollStatus() {
  Replies& torque = replies_;
  Replies& hw = status_replies_;
  if (bus_->syncRead(pro::kTorqueEnable, 2, ids_, torque) == TxStatus::link_down ||
      bus_->syncRead(pro::kHardwareErrorStatus, 1, ids_, hw) == TxStatus::link_down) {
    tx_link_down_ = true;
    return false;
  }
  bool all = true;
  for (std::size_t i = 0; i < 6; ++i) {
    noteTransaction(i, torque[i].ok());
    noteTransaction(i, hw[i].ok());
    if (torque[i].ok()) work_.motor[i].torque_on = torque[i].data[0] != 0;
    if (hw[i].ok()) {
      status_[i].hardware_error = hw[i].data[0];
      status_[i].alert = (hw[i].error & kErrorAlert) != 0 || hw[i].data[0] != 0;
      noteFault(i);
    }
    all = all && torque[i].ok() && hw[i].ok();
  }
  return all;
}

// The port's MotorFault from the Dynamixel status; its text is built only when the fault changes.
void DxlArmDriver::noteFault(std::size_t joint) {
  const DxlMotorStatus& d = status_[joint];
  MotorFault& f = work_.motor[joint].fault;
  if (f.active == d.faulted() && f.code == d.hardware_error) return;
  f.active = d.faulted();
  f.code = d.hardware_error;
  if (!f.active) f.text.clear();
  else if (d.hardware_error != 0) f.text = hardwareErrorText(d.hardware_error);
  else f.text = "alert (Hardware Error Status not read yet)";
}

bool DxlArmDriver::anyFault() const noexcept {
  return std::any_of(status_.begin(), status_.end(), [](const DxlMotorStatus& d) { return d.faulted(); });
}

void DxlArmDriver::goalFromPresent() {
  for (std::size_t i = 0; i < 6; ++i) goal_[i] = work_.motor[i].position;
  target_ = goal_;
  repeats_left_ = 0;
  work_.goal = goal_;
}

bool DxlArmDriver::sendGoals(const Joints6& q) {
  Bus::Entries entries;
  for (std::size_t i = 0; i < 6; ++i) entries.push_back(syncEntry32(joints_[i].id, joints_[i].toPulses(q[i])));
  ++work_.goal_frames;
  if (bus_->syncWrite(pro::kGoalPosition, 4, entries) == TxStatus::link_down) {
    tx_link_down_ = true;
    return false;
  }
  return true;
}

void DxlArmDriver::runCycle() {
  ++cycle_index_;
  // One clock: the motion clock's step for this frame, with the time since the last frame (a
  // saturated bus's 35 ms, or a late cycle's, rather than the nominal period), becomes the
  // command this cycle sends.
  {
    std::lock_guard<std::mutex> lock(clock_mutex_);
    if (clock_ != nullptr) {
      const auto now = Clock::now();
      const double dt = last_clock_call_ == Clock::time_point{} ? 1.0 / config_.cycle_hz
                                                               : std::chrono::duration<double>(now - last_clock_call_).count();
      last_clock_call_ = now;
      Joints6 goal{};
      if (clock_->nextGoal(now, dt, goal)) command(goal);
    }
  }
  std::optional<Joints6> command;
  bool hold = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command.swap(command_);
    hold = hold_requested_;
    hold_requested_ = false;
  }
  const bool armed = work_.torque_on && !work_.needs_rearm && !work_.fault;
  if (hold) {
    for (std::size_t i = 0; i < 6; ++i) target_[i] = work_.motor[i].position;
  } else if (command && armed) {
    target_ = *command;
  }
  if (armed) {
    Joints6 next = goal_;
    bool changed = false;
    for (std::size_t i = 0; i < 6; ++i) {
      const double step = std::clamp(target_[i] - goal_[i], -config_.max_step_rad, config_.max_step_rad);
      double q = goal_[i] + step;
      // Snap to what the motor can represent inside its limits (the value actually sent).
      const std::int32_t pulses = joints_[i].toPulses(q);
      const double sent = joints_[i].toJoint(pulses);
      if (step != target_[i] - goal_[i] || std::fabs(sent - q) > joints_[i].pulseToRadians()) ++work_.limited_steps;
      q = sent;
      if (pulses != joints_[i].toPulses(goal_[i])) changed = true;
      next[i] = q;
    }
    if (changed) repeats_left_ = config_.goal_repeat_cycles;
    if (changed || repeats_left_ > 0) {
      if (!changed) --repeats_left_;
      goal_ = next;
      sendGoals(goal_);
    }
  }
  std::array<bool, 6> ok{};
  bool good = !tx_link_down_ && readFeedback(true, ok);
  const bool poll = (cycle_index_ % std::uint64_t(config_.status_every_cycles)) == 0 ||
                    std::any_of(status_.begin(), status_.end(), [](const DxlMotorStatus& d) { return d.alert; });
  if (good && poll) good = pollStatus();
  quality_.add(cycle_requests_, cycle_good_);
  cycle_requests_ = cycle_good_ = 0;
  if (tx_link_down_) {
    onLinkDown("the port reported end of file or an I/O error");
    return;
  }
  if (!good) {
    ++failed_cycles_;
    if (failed_cycles_ >= config_.lost_after_failed_cycles) {
      onLinkDown(std::to_string(failed_cycles_) + " cycles without a reply from every motor");
      return;
    }
  } else {
    failed_cycles_ = 0;
    ++work_.cycles;
    last_good_ = Clock::now();
  }
  // Faults and torque losses: hold where the arm is, and require a deliberate re-arm.
  for (std::size_t i = 0; i < 6; ++i) {
    const MotorState& m = work_.motor[i];
    const bool faulted = status_[i].faulted();
    if (faulted && !work_.fault) {
      work_.fault = true;
      work_.needs_rearm = true;
      work_.message = jointName(i, joints_[i]) + ": hardware error (" + hardwareErrorText(status_[i].hardware_error) + ")";
      goalFromPresent();
    }
    if (work_.torque_on && poll && !m.torque_on) {
      work_.torque_on = false;
      work_.needs_rearm = true;
      if (!faulted) work_.message = jointName(i, joints_[i]) + ": torque went off (motor rebooted or shut down)";
      goalFromPresent();
    }
  }
  if (work_.fault && !anyFault()) work_.fault = false;  // cleared by a reboot; needs_rearm stays
  if (!work_.torque_on || work_.needs_rearm) {
    std::lock_guard<std::mutex> lock(mutex_);
    command_.reset();
  }
}

void DxlArmDriver::cycleOnce() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_ || config_.cycle_thread) return;
  }
  if (work_.link == LinkState::connected) {
    if (!tx_link_down_) {
      const Clock::time_point started = Clock::now();
      const double wire_before = bus_->counters().wire_s;
      runCycle();
      if (work_.link == LinkState::connected) noteCycle(started, Clock::now(), bus_->counters().wire_s - wire_before);
    } else {
      onLinkDown("the port reported end of file or an I/O error");
    }
  } else {
    tryReconnect();
  }
  publish();
}

void DxlArmDriver::loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config_.cycle_hz));
  auto next = Clock::now();
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_until(lock, next, [this] { return !running_ || !requests_.empty(); });
      if (!running_) return;
    }
    Clock::time_point started{};  // of the cycle run in this pass, if one ran
    if (work_.link == LinkState::connected) {
      processRequests();
      if (work_.link == LinkState::connected && !tx_link_down_ && Clock::now() >= next) {
        started = Clock::now();
        const double wire_before = bus_->counters().wire_s;
        runCycle();
        if (work_.link == LinkState::connected) noteCycle(started, Clock::now(), bus_->counters().wire_s - wire_before);
      } else if (tx_link_down_) {
        onLinkDown("the port reported end of file or an I/O error");
      }
    } else {
      processRequests();
      tryReconnect();
    }
    publish();
    const auto now = Clock::now();
    if (now >= next) {
      next += period;
      // Behind schedule: missed periods are dropped, never made up by a burst, and the goal sent
      // is always the latest command. A cycle that itself took longer than the period (a
      // saturated bus, docs/safety.md row S10) is followed at once, so the rate settles at what the
      // bus allows; one that only started late (this thread was not scheduled) is followed a
      // period after its start.
      if (next < now) next = std::max(now, started + period);
    }
  }
}

}  // namespace detail

}  // namespace ik6r::dxl
