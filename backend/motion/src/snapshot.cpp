// What the supervisor reports (the snapshot, the events), the shutdown hold, and the control loop
// that ticks the watchdogs.
#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "helpers.hpp"

namespace ik6r::server {
using namespace motion_detail;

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
  else s.driver.link = motion::LinkState::stopped;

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
    if (s.driver.link != motion::LinkState::connected) s.reasons.push_back(motion::reasonCode(s.driver.link));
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
