#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/wire/pose_convert.hpp"

namespace ik6r::server {
namespace {

constexpr std::size_t kMaxPendingEvents = 64;

double maxAbsDiff(const Joints<double>& a, const Joints<double>& b) noexcept {
  double m = 0;
  for (std::size_t i = 0; i < 6; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

Joints<double> presentPositions(const dxl::ArmState& s) noexcept {
  Joints<double> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = s.motor[i].position;
  return q;
}

const char* linkReason(dxl::LinkState s) noexcept {
  switch (s) {
    case dxl::LinkState::connecting: return "LINK_CONNECTING";
    case dxl::LinkState::connected: return "";
    case dxl::LinkState::lost: return "LINK_LOST";
    case dxl::LinkState::reconnecting: return "LINK_RECONNECTING";
    case dxl::LinkState::stopped: return "LINK_STOPPED";
  }
  return "LINK_LOST";
}

}  // namespace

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

Supervisor::Supervisor(const ArmDescription& arm, dxl::ArmDriver* driver, SupervisorConfig config)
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

bool Supervisor::requestControl(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (shut_down_) return false;
  if (controller_ && *controller_ != client) return false;
  controller_ = client;
  return true;
}

void Supervisor::releaseControl(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (!controller_ || *controller_ != client) return;
  controller_.reset();
  if (armed_) {
    holdLocked(nullptr, "");
    disarm_reason_ = "CONTROL_RELEASED";
  }
  if (handover_from_) handOverLocked(*handover_from_, "released by the holder");  // the asker is next
}

void Supervisor::clientGone(const std::string& client) {
  std::lock_guard lock(mutex_);
  names_.erase(client);
  if (handover_from_ && *handover_from_ == client) handover_from_.reset();
  if (!controller_ || *controller_ != client) return;
  controller_.reset();
  if (armed_) {
    holdLocked("CONTROLLER_GONE", "the controlling client left: holding, disarmed");
    disarm_reason_ = "CONTROLLER_GONE";
  }
}

void Supervisor::nameClient(const std::string& client, std::string name) {
  std::lock_guard lock(mutex_);
  if (names_.size() > 1024 && names_.find(client) == names_.end()) return;  // bounded: REST names are free-form
  names_[client] = std::move(name);
}

std::string Supervisor::nameOf(const std::string& client) const {
  std::lock_guard lock(mutex_);
  const auto it = names_.find(client);
  return it == names_.end() ? std::string() : it->second;
}

void Supervisor::handOverLocked(const std::string& to, const char* why) {
  const std::string from = controller_ ? *controller_ : std::string();
  if (armed_) {
    holdLocked(nullptr, "");
    disarm_reason_ = "HANDED_OVER";
  }
  controller_ = to;
  handover_from_.reset();
  const auto name = names_.find(to);
  emitLocked("CONTROL_HANDED_OVER", "control passed from " + from + " to " + to +
                                        (name == names_.end() || name->second.empty() ? "" : " (" + name->second + ")") +
                                        ": " + why);
}

void Supervisor::expireHandoverLocked(Clock::time_point now) {
  if (!handover_from_ || now - handover_at_ < std::chrono::duration<double>(config_.handover_timeout_s)) return;
  if (!controller_ || !armed_) return handOverLocked(*handover_from_, "the holder did not answer and was disarmed");
  emitLocked("HANDOVER_EXPIRED", *handover_from_ + " asked for control; the holder is armed and did not answer");
  handover_from_.reset();
}

Verdict Supervisor::requestHandover(const std::string& requester, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  if (shut_down_) return {Refusal::no_link, "server is shutting down"};
  if (!controller_) {
    controller_ = requester;
    return {};
  }
  if (*controller_ == requester) return {};
  if (handover_from_ && *handover_from_ != requester)
    return {Refusal::not_controller, "another handover request (" + *handover_from_ + ") is pending"};
  if (!handover_from_) {
    const auto name = names_.find(requester);
    emitLocked("HANDOVER_REQUESTED", requester + (name == names_.end() || name->second.empty() ? "" : " (" + name->second + ")") +
                                         " asks " + *controller_ + " for control");
  }
  handover_from_ = requester;
  handover_at_ = now;
  return {Refusal::not_controller, "asked " + *controller_ + " to hand over control (decided within " +
                                       std::to_string(static_cast<int>(config_.handover_timeout_s)) + " s)"};
}

Verdict Supervisor::answerHandover(const std::string& holder, bool accept) {
  std::lock_guard lock(mutex_);
  if (!controller_ || *controller_ != holder) return {Refusal::not_controller, "only the holder answers a handover request"};
  if (!handover_from_) return {Refusal::not_controller, "no handover request is pending"};
  if (accept) {
    handOverLocked(*handover_from_, "accepted by the holder");
  } else {
    emitLocked("HANDOVER_DECLINED", holder + " keeps control (" + *handover_from_ + " asked)");
    handover_from_.reset();
  }
  return {};
}

std::optional<std::string> Supervisor::controller() const {
  std::lock_guard lock(mutex_);
  return controller_;
}

Verdict Supervisor::holderOpLocked(const std::string& client) const {
  if (shut_down_) return {Refusal::no_link, "server is shutting down"};
  if (!controller_ || *controller_ != client) return {Refusal::not_controller, "request control first"};
  return {};
}

Verdict Supervisor::arm(const std::string& client) {
  {
    std::lock_guard lock(mutex_);
    if (Verdict v = holderOpLocked(client); !v.ok()) return v;
    if (estop_) return {Refusal::estopped, "e-stop is latched: reset it first"};
    if (driver_ == nullptr) return {Refusal::no_link, "no serial link (server started with --serial none)"};
    const dxl::ArmState s = driver_->state();
    if (s.link != dxl::LinkState::connected) return {Refusal::no_link, std::string("link is ") + linkReason(s.link)};
    if (s.fault) return {Refusal::no_link, "a motor reports a fault: " + s.message};
    if (armed_) return {};
  }
  // Outside the lock: torque enable is a bus transaction.
  std::string error;
  const bool enabled = driver_->enableTorque(error);
  std::lock_guard lock(mutex_);
  if (!enabled) return {Refusal::driver_error, error.empty() ? "torque enable failed" : error};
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
  commanded_ = presentPositions(driver_->state());  // goal := present (DESIGN.md section 5)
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
  std::string error;
  const bool ok = driver_->rebootFaulted(error);
  std::lock_guard lock(mutex_);
  if (!ok) return {Refusal::driver_error, error.empty() ? "reboot failed" : error};
  armed_ = false;
  kind_ = TargetKind::none;
  velocity_ = {};
  commanded_ = presentPositions(driver_->state());  // goal := present (DESIGN.md section 5)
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

Joints<double> Supervisor::boundedStepLocked(double dt) {
  const Vec3<double> p0 = forward(arm_.arm, commanded_).p;
  const double tcp_limit = config_.tcp_speed_max * dt;
  // Scales `step` so that the flange moves at most tcp_limit. The displacement is close to
  // linear in a small step; the second pass absorbs the curvature.
  auto capTcp = [&](Joints<double>& step) {
    for (int pass = 0; pass < 2; ++pass) {
      Joints<double> next = commanded_;
      for (std::size_t i = 0; i < 6; ++i) next[i] += step[i];
      const Vec3<double> d = forward(arm_.arm, next).p - p0;
      const double dist = std::sqrt(dot(d, d));
      if (!(dist > tcp_limit)) return;
      const double scale = tcp_limit / dist * 0.999;
      for (auto& s : step) s *= scale;
    }
  };
  // 1. The step the arm wants: each joint at most v_max, and slow enough to stop at the target
  //    with decelerations of a_max per cycle (n cycles of braking cover a*dt^2*n(n+1)/2). All
  //    joints take the same fraction of their error, the one the most limited joint allows, so
  //    the arm moves on the straight line in joint space towards the target (and a streamed
  //    Cartesian path stays near its line) instead of some joints arriving early.
  double fraction = 1.0;
  for (std::size_t i = 0; i < 6; ++i) {
    const double err = std::fabs(target_[i] - commanded_[i]);
    if (err == 0.0) continue;
    const double a_dt = amax_[i] * dt;
    const double n = 0.5 * (std::sqrt(1.0 + 8.0 * err / (a_dt * dt)) - 1.0);
    const double v = std::min({err / dt, vmax_[i], a_dt * n});
    fraction = std::min(fraction, v * dt / err);
  }
  Joints<double> step{};
  for (std::size_t i = 0; i < 6; ++i) step[i] = fraction * (target_[i] - commanded_[i]);
  // 1b. Near a singularity, only the joints whose rates blow up there are slowed.
  singularityScaleLocked(step, dt);
  // 2. The TCP cap on the wanted step, so that the acceleration bound below starts from it.
  capTcp(step);
  // 3. Acceleration bound against the previous cycle's velocity. Where one common scale of the
  //    step satisfies every joint's bound, it is used (the line is kept); where none does (the
  //    target changed direction, or the arrival brakes harder), each joint is clamped on its own.
  double lo = 0.0, hi = 1.0;
  for (std::size_t i = 0; i < 6; ++i) {
    const double a_dt = amax_[i] * dt;
    const double w = step[i] / dt, v_lo = velocity_[i] - a_dt, v_hi = velocity_[i] + a_dt;
    if (w > 0) {
      lo = std::max(lo, v_lo / w);
      hi = std::min(hi, v_hi / w);
    } else if (w < 0) {
      lo = std::max(lo, v_hi / w);
      hi = std::min(hi, v_lo / w);
    } else if (v_lo > 0 || v_hi < 0) {
      hi = -1.0;  // this joint must keep moving: no common scale
    }
  }
  if (lo <= hi) {
    for (auto& s : step) s *= hi;
  } else {
    for (std::size_t i = 0; i < 6; ++i) {
      const double err = target_[i] - commanded_[i];
      const double a_dt = amax_[i] * dt;
      double v = std::clamp(step[i] / dt, velocity_[i] - a_dt, velocity_[i] + a_dt);
      double s = v * dt;
      if ((err >= 0 && s > err) || (err < 0 && s < err)) s = err;
      step[i] = s;
    }
  }
  // 4. The TCP cap once more: it wins over the acceleration bound (safety first).
  capTcp(step);
  return step;
}

namespace {
SingularityDistance<double> distancesAt(const Arm& arm, const Joints<double>& q) noexcept { return slotOf(arm, q).distance; }
double ramp(double d, double stop, double slow, double floor) noexcept {
  if (!(slow > stop)) return 1.0;
  return floor + (1.0 - floor) * std::clamp((d - stop) / (slow - stop), 0.0, 1.0);
}
}  // namespace

void Supervisor::singularityScaleLocked(Joints<double>& step, double dt) {
  speed_scale_ = {1, 1, 1, 1, 1, 1};
  bool moving = false;
  for (double v : step) moving = moving || v != 0.0;
  if (!moving) return;
  Joints<double> next = commanded_;
  for (std::size_t i = 0; i < 6; ++i) next[i] += step[i];
  const SingularityDistance<double> now = distancesAt(arm_.arm, commanded_), then = distancesAt(arm_.arm, next);
  const double floor = config_.singular_speed_floor;
  // Moving away (the distance grows) is never slowed: that is the way out.
  auto scale = [&](double d_now, double d_then, double stop, double slow) {
    return d_then >= d_now ? 1.0 : ramp(std::min(d_now, d_then), stop, slow, floor);
  };
  const double wrist = scale(now.wrist, then.wrist, config_.wrist_stop, config_.wrist_slow);
  const double elbow = scale(std::fabs(now.elbow), std::fabs(then.elbow), config_.elbow_stop, config_.elbow_slow);
  const double shoulder = scale(now.shoulder, then.shoulder, config_.shoulder_stop, config_.shoulder_slow);
  speed_scale_ = {shoulder, elbow, elbow, wrist, 1.0, wrist};
  for (std::size_t i = 0; i < 6; ++i) {
    const double cap = speed_scale_[i] * vmax_[i] * dt;
    step[i] = std::clamp(step[i], -cap, cap);
  }
}

void Supervisor::tick(Clock::time_point now) {
  std::lock_guard lock(mutex_);
  expireHandoverLocked(now);
  if (shut_down_ || driver_ == nullptr) return;
  const dxl::ArmState s = driver_->state();
  if (s.bus_saturated != bus_saturated_) {
    bus_saturated_ = s.bus_saturated;
    if (s.bus_saturated) emitLocked("BUS_SATURATED", s.bus_warning, s.cycle_rate_hz);
    else emitLocked("BUS_RECOVERED", "the serial bus carries the cycle rate asked again", s.cycle_rate_hz);
  }
  if (!watchLocked(now, s) || clocked_) return;  // clocked: the driver's next frame steps
  if (stepLocked(1.0 / config_.control_hz)) driver_->command(commanded_);
}

bool Supervisor::nextGoal(Clock::time_point now, double dt_s, std::array<double, 6>& goal) {
  try {
    std::lock_guard lock(mutex_);
    if (shut_down_ || driver_ == nullptr) return false;
    const dxl::ArmState s = driver_->state();
    if (!watchLocked(now, s)) return false;
    // A frame's step is for its own dt, up to 1.5 periods of the cycle the bus really runs
    // (the measured rate when the bus is slower than asked): after a stall the arm resumes at
    // speed from where it is commanded, instead of taking the lost time in one step.
    const double period = s.cycle_rate_hz > 1 ? std::max(1.0 / config_.control_hz, 1.0 / s.cycle_rate_hz) : 1.0 / config_.control_hz;
    const double cap = std::min(kMaxFrameDt, 1.5 * period);
    const double dt = std::isfinite(dt_s) ? std::clamp(dt_s, 1e-4, cap) : 1.0 / config_.control_hz;
    if (!stepLocked(dt)) return false;
    goal = commanded_;
    return true;
  } catch (...) {
    return false;  // on the driver's thread: nothing may escape; the frame keeps its goal
  }
}

bool Supervisor::watchLocked(Clock::time_point now, const dxl::ArmState& s) {
  if (armed_ && (s.link != dxl::LinkState::connected || s.fault || s.needs_rearm)) {
    fault_hold_ = true;
    fault_reason_ = s.link != dxl::LinkState::connected ? "LINK_LOST" : s.fault ? "MOTOR_FAULT" : "MOTOR_REBOOTED";
    holdLocked(s.link != dxl::LinkState::connected ? "LINK_LOST" : "MOTOR_FAULT",
               fault_reason_ + (s.message.empty() ? "" : ": " + s.message) + "; holding, arm again to continue");
    return false;
  }
  if (!armed_) {
    // Disarmed, nothing is commanded: the reference for IK seeds and for the next arming is
    // where the motors are (they may be moved by hand with torque off).
    if (s.link == dxl::LinkState::connected) target_ = commanded_ = presentPositions(s);
    return false;
  }
  if (estop_ || kind_ == TargetKind::none || stale_) return false;
  if (kind_ == TargetKind::stream && deadman_ &&
      !(enable_held_ && now - enable_at_ <= std::chrono::duration<double>(config_.deadman_timeout_s))) {
    kind_ = TargetKind::none;
    target_ = commanded_;
    velocity_ = {};
    if (enable_held_) emitLocked("DEADMAN_TIMEOUT", "dead-man enable not refreshed within " +
                                                        std::to_string(config_.deadman_timeout_s) + " s: holding");
    enable_held_ = false;
    return false;
  }
  if (kind_ == TargetKind::stream && now - last_receive_ > std::chrono::duration<double>(config_.stale_timeout_s)) {
    stale_ = true;
    ++stale_holds_;
    target_ = commanded_;
    velocity_ = {};
    emitLocked("STALE_COMMAND", "no target for " + std::to_string(config_.stale_timeout_s) + " s: holding");
    return false;
  }
  // 1e-12 rad: a + (b - a) need not be b in floating point, so "reached" is to rounding.
  if (kind_ == TargetKind::move && maxAbsDiff(commanded_, target_) <= 1e-12) {
    kind_ = TargetKind::none;  // reached: the move is done, its deadline with it
    return false;
  }
  if (kind_ == TargetKind::move && now - last_receive_ > std::chrono::duration<double>(config_.move_timeout_s)) {
    kind_ = TargetKind::none;
    move_timed_out_ = true;
    ++move_timeouts_;
    target_ = commanded_;
    velocity_ = {};
    emitLocked("MOVE_TIMEOUT", "move not reached within " + std::to_string(config_.move_timeout_s) + " s: holding");
    return false;
  }
  return true;
}

bool Supervisor::stepLocked(double dt) {
  const Joints<double> step = boundedStepLocked(dt);
  bool moved = false;
  for (std::size_t i = 0; i < 6; ++i) {
    velocity_[i] = step[i] / dt;
    if (step[i] != 0.0) moved = true;
    commanded_[i] += step[i];
  }
  return moved;
}

void Supervisor::shutdownHold() {
  std::lock_guard lock(mutex_);
  holdLocked(nullptr, "");
  shut_down_ = true;
}

SupervisorSnapshot Supervisor::snapshot() const {
  std::lock_guard lock(mutex_);
  SupervisorSnapshot s;
  s.estop = estop_;
  s.armed = armed_;
  s.controller = controller_;
  s.commanded = commanded_;
  s.target = target_;
  s.has_target = kind_ != TargetKind::none;
  if (target_branch_ >= 0 && kind_ == TargetKind::stream) s.target_branch = target_branch_;
  s.live = armed_ && kind_ != TargetKind::none && !stale_;
  s.has_driver = driver_ != nullptr;
  s.refused_jumps = refused_jumps_;
  s.stale_holds = stale_holds_;
  s.move_timeouts = move_timeouts_;
  s.deadman = deadman_;
  s.enabled = deadman_ && enable_held_;
  s.speed_scale = speed_scale_;
  if (controller_)
    if (const auto n = names_.find(*controller_); n != names_.end()) s.controller_name = n->second;
  if (handover_from_) {
    s.handover_from = handover_from_;
    if (const auto n = names_.find(*handover_from_); n != names_.end()) s.handover_name = n->second;
    s.handover_left_s = std::max(0.0, config_.handover_timeout_s -
                                          std::chrono::duration<double>(Clock::now() - handover_at_).count());
  }
  if (driver_ != nullptr) s.driver = driver_->state();
  else s.driver.link = dxl::LinkState::stopped;

  if (shut_down_) {
    s.mode = Mode::holding;
    s.reasons.push_back("SHUTDOWN");
  } else if (estop_) {
    s.mode = Mode::estop;
    s.reasons.push_back("ESTOP");
  } else if (armed_) {
    s.mode = stale_ || move_timed_out_ ? Mode::holding : Mode::armed;
    if (stale_) s.reasons.push_back("STALE_COMMAND");
    if (move_timed_out_) s.reasons.push_back("MOVE_TIMEOUT");
  } else if (fault_hold_) {
    s.mode = Mode::holding;
    s.reasons.push_back(fault_reason_);
  } else {
    s.mode = Mode::disarmed;
    if (!disarm_reason_.empty()) s.reasons.push_back(disarm_reason_);
  }
  if (driver_ == nullptr) {
    s.reasons.push_back("NO_SERIAL_LINK");
  } else {
    if (s.driver.link != dxl::LinkState::connected) s.reasons.push_back(linkReason(s.driver.link));
    if (s.driver.fault) s.reasons.push_back("MOTOR_FAULT");
  }
  return s;
}

std::vector<SupervisorEvent> Supervisor::takeEvents() {
  std::lock_guard lock(mutex_);
  std::vector<SupervisorEvent> out;
  out.swap(events_);
  return out;
}

Joints<double> Supervisor::commanded() const {
  std::lock_guard lock(mutex_);
  return commanded_;
}

ControlLoop::ControlLoop(Supervisor& supervisor) : supervisor_(supervisor) {
  thread_ = std::thread([this] {
    const auto period = std::chrono::duration_cast<Supervisor::Clock::duration>(
        std::chrono::duration<double>(1.0 / supervisor_.config().control_hz));
    auto next = Supervisor::Clock::now();
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      lock.unlock();
      supervisor_.tick(Supervisor::Clock::now());
      lock.lock();
      next += period;
      const auto now = Supervisor::Clock::now();
      if (next < now) next = now;  // late (loaded machine): no burst of catch-up ticks
      wake_.wait_until(lock, next, [this] { return stopping_; });
    }
  });
}

ControlLoop::~ControlLoop() { stop(); }

void ControlLoop::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace ik6r::server
