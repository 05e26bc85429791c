// The supervisor's commands: arming, disarming, the e-stop latch, motor reboots, and the targets
// (streamed, one-shot, stopped) with the jump guard, the limits and the dead-man enable.
#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "helpers.hpp"

namespace ik6r::server {
using namespace motion_detail;

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::disarmed: return "disarmed";
    case Mode::armed: return "armed";
    case Mode::holding: return "holding";
    case Mode::estop: return "estop";
  }
  return "unknown";
}

const char* to_string(Refusal r) noexcept {
  switch (r) {
    case Refusal::ok: return "ok";
    case Refusal::not_controller: return "not_controller";
    case Refusal::estopped: return "estopped";
    case Refusal::disarmed: return "disarmed";
    case Refusal::jump: return "jump";
    case Refusal::limits: return "limits";
    case Refusal::no_link: return "no_link";
    case Refusal::driver_error: return "driver_error";
    case Refusal::armed: return "armed";
    case Refusal::deadman: return "deadman";
  }
  return "unknown";
}

Supervisor::Supervisor(const ArmDescription& arm, motion::ArmPort* driver, SupervisorConfig config)
    : arm_(arm), driver_(driver), config_(config) {
  for (std::size_t i = 0; i < 6; ++i) {
    vmax_[i] = arm.max_velocity[i] > 0 ? arm.max_velocity[i] : config.default_velocity;
    amax_[i] = arm.max_acceleration[i] > 0 ? arm.max_acceleration[i] : config.default_acceleration;
  }
  if (driver_ != nullptr) commanded_ = presentPositions(driver_->state());
  target_ = commanded_;
  clocked_ = driver_ != nullptr && driver_->setMotionClock(this);
}

Supervisor::~Supervisor() {
  // After this returns the driver's cycle no longer calls in (and no call is in flight).
  if (clocked_) driver_->setMotionClock(nullptr);
}

void Supervisor::emitLocked(std::string code, std::string message, std::optional<double> value,
                            std::optional<int> joint) {
  // Bounded: if nobody drains the events, the oldest go (the state message still has the mode).
  if (events_.size() >= kMaxPendingEvents) events_.erase(events_.begin());
  events_.push_back({std::move(code), std::move(message), value, joint});
}

void Supervisor::holdLocked(const char* code, const std::string& message) {
  armed_ = false;
  kind_ = TargetKind::none;
  stale_ = false;
  velocity_ = {};
  if (driver_ != nullptr) {
    driver_->hold();
    commanded_ = presentPositions(driver_->state());
  }
  target_ = commanded_;
  if (code != nullptr) emitLocked(code, message);
}

Verdict Supervisor::arm(const std::string& client) {
  {
    std::lock_guard lock(mutex_);
    if (Verdict v = holderOpLocked(client); !v.ok()) return v;
    if (estop_) return {Refusal::estopped, "e-stop is latched: reset it first"};
    if (driver_ == nullptr) return {Refusal::no_link, "no serial link (server started with --serial none)"};
    const motion::ArmState s = driver_->state();
    if (s.link != motion::LinkState::connected) return {Refusal::no_link, std::string("link is ") + motion::reasonCode(s.link)};
    if (s.fault) return {Refusal::no_link, "a motor reports a fault: " + s.message};
    if (armed_) return {};
  }
  // Outside the lock: torque enable is a bus transaction.
  const motion::PortStatus enabled = driver_->enableTorque();
  std::lock_guard lock(mutex_);
  if (!enabled.ok()) return {Refusal::driver_error, enabled.message.empty() ? "torque enable failed" : enabled.message};
  if (estop_ || shut_down_ || !controller_ || *controller_ != client) {
    driver_->hold();
    return {estop_ ? Refusal::estopped : Refusal::not_controller, "state changed while arming"};
  }
  armed_ = true;
  fault_hold_ = false;
  fault_reason_.clear();
  stale_ = false;
  move_timed_out_ = false;
  deadman_ = config_.require_deadman;
  enable_held_ = false;
  disarm_reason_.clear();
  kind_ = TargetKind::none;
  velocity_ = {};
  commanded_ = presentPositions(driver_->state());  // goal := present (docs/safety.md section 1)
  target_ = commanded_;
  return {};
}

Verdict Supervisor::rebootMotors(const std::string& client) {
  {
    std::lock_guard lock(mutex_);
    if (Verdict v = holderOpLocked(client); !v.ok()) return v;
    if (armed_) return {Refusal::armed, "disarm first: motors are rebooted with torque off"};
    if (driver_ == nullptr) return {Refusal::no_link, "no serial link (server started with --serial none)"};
  }
  // Outside the lock: reboots are bus transactions (each waits for its status packet).
  const motion::PortStatus rebooted = driver_->rebootFaulted();
  std::lock_guard lock(mutex_);
  if (!rebooted.ok()) return {Refusal::driver_error, rebooted.message.empty() ? "reboot failed" : rebooted.message};
  armed_ = false;
  kind_ = TargetKind::none;
  velocity_ = {};
  commanded_ = presentPositions(driver_->state());  // goal := present (docs/safety.md section 1)
  target_ = commanded_;
  if (fault_hold_) fault_reason_ = "MOTOR_REBOOTED";  // the fault is gone; the hold lasts until armed
  else disarm_reason_ = "MOTOR_REBOOTED";
  emitLocked("MOTOR_REBOOTED", "motors rebooted by " + client + ": torque off, arm again to move");
  return {};
}

Verdict Supervisor::disarm(const std::string&) {
  // Anyone may make the arm safer.
  std::lock_guard lock(mutex_);
  if (armed_) {
    holdLocked(nullptr, "");
    disarm_reason_ = "DISARMED";
  }
  return {};
}

void Supervisor::estop(const std::string& client, const std::string& why) {
  std::lock_guard lock(mutex_);
  const bool was = estop_;
  if (armed_) disarm_reason_ = "ESTOP";  // after the reset the arm stays disarmed, and says why
  estop_ = true;
  holdLocked(nullptr, "");
  if (!was) emitLocked("ESTOP", "e-stop by " + client + (why.empty() ? "" : ": " + why));
}

Verdict Supervisor::resetEstop(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (!controller_ || *controller_ != client) return {Refusal::not_controller, "request control first"};
  estop_ = false;  // still disarmed: arming again is a separate, deliberate step
  return {};
}

Verdict Supervisor::checkCommandLocked(const std::string& client) const {
  if (shut_down_) return {Refusal::no_link, "server is shutting down"};
  if (!controller_ || *controller_ != client)
    return {Refusal::not_controller, controller_ ? "another client (" + *controller_ + ") holds control"
                                                 : "request control first"};
  if (estop_) return {Refusal::estopped, "e-stop is latched"};
  if (!armed_) return {Refusal::disarmed, fault_hold_ ? "holding after " + fault_reason_ + ": arm again"
                                                      : "the arm is disarmed"};
  return {};
}

Verdict Supervisor::mayCommand(const std::string& client) const {
  std::lock_guard lock(mutex_);
  return checkCommandLocked(client);
}

namespace {
Verdict checkLimits(const ArmDescription& arm, const Joints<double>& q) {
  for (std::size_t i = 0; i < 6; ++i) {
    if (!std::isfinite(q[i])) return {Refusal::limits, arm.joint_names[i] + " is not finite"};
    if (!arm.arm.continuous[i] && (q[i] < arm.arm.lower[i] || q[i] > arm.arm.upper[i]))
      return {Refusal::limits, arm.joint_names[i] + " target is outside its limits"};
  }
  return {};
}
}  // namespace

Verdict Supervisor::streamTarget(const std::string& client, const Joints<double>& q, int branch,
                                 Clock::time_point received) {
  std::lock_guard lock(mutex_);
  if (Verdict v = checkCommandLocked(client); !v.ok()) return v;
  if (Verdict v = checkLimits(arm_, q); !v.ok()) return v;
  if (deadman_ && !(enable_held_ && received - enable_at_ <= std::chrono::duration<double>(config_.deadman_timeout_s)))
    return {Refusal::deadman, enable_held_ ? "dead-man enable not refreshed: hold it again" : "dead-man enable not held"};
  const bool streaming = kind_ == TargetKind::stream && !stale_;
  const Joints<double>& reference = streaming ? target_ : commanded_;
  const double step = maxAbsDiff(q, reference);
  if (Verdict v = jumpGuardLocked(q, reference, "joint step"); !v.ok()) return v;
  // docs/safety.md row W4: the step guard is per message, so a burst of steps just under it (after a
  // network stall) could walk the target far ahead of the arm. The target may lead the
  // commanded joints by at most the same threshold, however many messages it took.
  if (streaming)
    if (Verdict v = jumpGuardLocked(q, commanded_, "lead over the commanded joints of"); !v.ok()) return v;
  if (streaming && branch >= 0 && target_branch_ >= 0 && branch != target_branch_ &&
      step > config_.branch_flip_threshold_rad) {
    ++refused_jumps_;
    const std::string m = "branch change " + std::to_string(target_branch_) + " -> " + std::to_string(branch) +
                          " with a joint step of " + std::to_string(step) + " rad";
    emitLocked("JUMP_REFUSED", m, step);
    return {Refusal::jump, m};
  }
  target_ = q;
  target_branch_ = branch;
  kind_ = TargetKind::stream;
  last_receive_ = received;
  stale_ = false;
  move_timed_out_ = false;
  return {};
}

Verdict Supervisor::jumpGuardLocked(const Joints<double>& q, const Joints<double>& reference, const char* what) {
  double step = 0;
  std::size_t joint = 0;
  for (std::size_t i = 0; i < 6; ++i)
    if (std::fabs(q[i] - reference[i]) > step) step = std::fabs(q[i] - reference[i]), joint = i;
  if (!(step > config_.jump_threshold_rad)) return {};
  ++refused_jumps_;
  const std::string m = std::string(what) + " " + std::to_string(step) + " rad (" + arm_.joint_names[joint] +
                        ") exceeds " + std::to_string(config_.jump_threshold_rad) + " rad";
  emitLocked("JUMP_REFUSED", m, step, static_cast<int>(joint) + 1);
  return {Refusal::jump, m};
}

Verdict Supervisor::enable(const std::string& client, bool held, Clock::time_point received) {
  std::lock_guard lock(mutex_);
  if (Verdict v = checkCommandLocked(client); !v.ok()) return v;
  deadman_ = true;
  const bool was_held = enable_held_;
  enable_held_ = held;
  enable_at_ = received;
  if (!held && kind_ == TargetKind::stream) {
    kind_ = TargetKind::none;  // released: hold where the arm is commanded, this cycle
    target_ = commanded_;
    velocity_ = {};
  }
  if (!held && was_held) emitLocked("DEADMAN_RELEASED", "dead-man enable released: holding");
  return {};
}

Verdict Supervisor::moveTarget(const std::string& client, const Joints<double>& q, Clock::time_point received) {
  std::lock_guard lock(mutex_);
  if (Verdict v = checkCommandLocked(client); !v.ok()) return v;
  if (Verdict v = checkLimits(arm_, q); !v.ok()) return v;
  // Judged from where the arm is commanded now, whatever it was following: a move is a
  // point-to-point step, so it gets the stream's step bound (split longer moves).
  if (Verdict v = jumpGuardLocked(q, commanded_, "move of"); !v.ok()) return v;
  target_ = q;
  target_branch_ = -1;
  kind_ = TargetKind::move;
  last_receive_ = received;
  stale_ = false;
  move_timed_out_ = false;
  return {};
}

Verdict Supervisor::stopStream(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (Verdict v = checkCommandLocked(client); !v.ok()) return v;
  if (kind_ == TargetKind::stream) {
    kind_ = TargetKind::none;
    target_ = commanded_;
    velocity_ = {};
  }
  return {};
}

}  // namespace ik6r::server
