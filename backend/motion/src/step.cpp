// The motion clock: the watchdogs and one bounded step per frame (joint speed and acceleration,
// the singularity slow-down, the TCP speed cap).
#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/wire/pose_convert.hpp"

#include "helpers.hpp"

namespace ik6r::server {
using namespace motion_detail;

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
  const motion::ArmState s = driver_->state();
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
    const motion::ArmState s = driver_->state();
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

bool Supervisor::watchLocked(Clock::time_point now, const motion::ArmState& s) {
  if (armed_ && (s.link != motion::LinkState::connected || s.fault || s.needs_rearm)) {
    fault_hold_ = true;
    fault_reason_ = s.link != motion::LinkState::connected ? "LINK_LOST" : s.fault ? "MOTOR_FAULT" : "MOTOR_REBOOTED";
    holdLocked(s.link != motion::LinkState::connected ? "LINK_LOST" : "MOTOR_FAULT",
               fault_reason_ + (s.message.empty() ? "" : ": " + s.message) + "; holding, arm again to continue");
    return false;
  }
  if (!armed_) {
    // Disarmed, nothing is commanded: the reference for IK seeds and for the next arming is
    // where the motors are (they may be moved by hand with torque off).
    if (s.link == motion::LinkState::connected) target_ = commanded_ = presentPositions(s);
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

}  // namespace ik6r::server
