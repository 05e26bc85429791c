// The Dynamixel arm driver as the arm port sees it: configuration, start and stop, the
// published state, commands, and the requests (torque, reboot) run on the cycle thread.
#include "driver_impl.hpp"

namespace ik6r::dxl {
namespace detail {

PortStatus DxlArmDriver::validateConfig() const {
  const char* error = nullptr;
  if (!(config_.cycle_hz > 0 && config_.cycle_hz <= 2000)) error = "cycle_hz must be in (0, 2000]";
  else if (config_.lost_after_failed_cycles < 1) error = "lost_after_failed_cycles must be at least 1";
  else if (!(config_.max_step_rad > 0) || !std::isfinite(config_.max_step_rad)) error = "max_step_rad must be > 0";
  else if (config_.retries < 0 || config_.retries > 10) error = "retries must be in 0..10";
  else if (!(config_.reply_margin_s > 0 && config_.reply_margin_s <= 5)) error = "reply_margin_s must be in (0, 5]";
  else if (!(config_.reconnect_initial_s > 0) || config_.reconnect_max_s < config_.reconnect_initial_s)
    error = "reconnect backoff must be positive and max >= initial";
  else if (config_.status_every_cycles < 1) error = "status_every_cycles must be at least 1";
  else if (config_.goal_repeat_cycles < 0) error = "goal_repeat_cycles must be >= 0";
  else return {};
  return PortStatus::fail(PortCode::bad_config, error);
}

PortStatus DxlArmDriver::start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_) return PortStatus::fail(PortCode::wrong_state, "driver already started");
  }
  work_ = ArmState{};
  status_ = {};
  resetCycleRate();
  // A failed start leaves the state saying why (link stopped, message), for status pages.
  const auto fail = [&](PortStatus failure) {
    bus_.reset();
    transport_.reset();
    std::lock_guard<std::mutex> lock(mutex_);
    published_ = ArmState{};
    published_.link = LinkState::stopped;
    published_.message = failure.message;
    return failure;
  };
  if (PortStatus s = validateConfig(); !s.ok()) return fail(std::move(s));
  if (PortStatus s = mapJoints(config_.arm, joints_); !s.ok()) return fail(std::move(s));
  ids_.clear();
  for (const JointMotor& j : joints_) ids_.push_back(j.id);
  identity_.reset();  // a start is a new session: whatever answers now is this driver's bus
  if (PortStatus s = open(); !s.ok()) return fail(std::move(s));
  if (PortStatus s = handshake(); !s.ok()) return fail(std::move(s));
  work_.link = LinkState::connected;
  work_.needs_rearm = true;
  work_.torque_on = std::all_of(work_.motor.begin(), work_.motor.end(), [](const MotorState& m) { return m.torque_on; });
  work_.fault = anyFault();
  last_good_ = Clock::now();
  quality_.add(cycle_requests_, cycle_good_);
  cycle_requests_ = cycle_good_ = 0;
  publish();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = true;
  }
  if (config_.cycle_thread) thread_ = std::thread([this] { loop(); });
  return {};
}

void DxlArmDriver::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_) return;
    running_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::deque<std::shared_ptr<Request>> left;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    left.swap(requests_);
    published_.link = LinkState::stopped;
  }
  for (auto& r : left) r->done.set_value(PortStatus::fail(PortCode::wrong_state, "driver stopped"));
  bus_.reset();
  transport_.reset();
}

ArmState DxlArmDriver::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ArmState s = published_;
  s.ignored_commands = ignored_commands_;
  if (s.stamp_ns != 0) {
    const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
    s.cycle_age_s = double(std::uint64_t(now_ns) - s.stamp_ns) * 1e-9;
  }
  return s;
}

void DxlArmDriver::command(const Joints6& goal) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool finite = std::all_of(goal.begin(), goal.end(), [](double v) { return std::isfinite(v); });
  const ArmState& s = published_;
  if (!finite || !running_ || s.link != LinkState::connected || !s.torque_on || s.needs_rearm || s.fault) {
    ++ignored_commands_;
    return;
  }
  command_ = goal;  // latest wins
}

void DxlArmDriver::hold() {
  std::lock_guard<std::mutex> lock(mutex_);
  hold_requested_ = true;
  command_.reset();
}

PortStatus DxlArmDriver::request(std::function<PortStatus()> run) {
  const PortStatus not_running = PortStatus::fail(PortCode::wrong_state, "driver not running");
  if (!config_.cycle_thread) {  // the caller's thread is the cycle's
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!running_) return not_running;
    }
    PortStatus result = run();
    publish();
    return result;
  }
  auto r = std::make_shared<Request>();
  r->run = std::move(run);
  auto done = r->done.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_) return not_running;
    requests_.push_back(r);
  }
  wake_.notify_all();
  // Generous: a request waits for the current cycle and a few transactions of its own.
  const auto limit = std::chrono::milliseconds(2000) + std::chrono::milliseconds(long(40 * config_.reply_margin_s * 1000));
  if (done.wait_for(limit) != std::future_status::ready)
    return PortStatus::fail(PortCode::no_answer, "driver did not answer in time");
  return done.get();
}

void DxlArmDriver::processRequests() {
  for (;;) {
    std::shared_ptr<Request> r;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (requests_.empty()) return;
      r = requests_.front();
      requests_.pop_front();
    }
    PortStatus result = r->run();
    publish();  // before the caller sees the result: a command() right after enable is accepted
    r->done.set_value(std::move(result));
  }
}

PortStatus DxlArmDriver::writeTorqueAll(std::uint8_t value) {
  Bus::Entries entries;
  for (std::uint8_t id : ids_) entries.push_back({id, {value}});
  for (int attempt = 0; attempt <= std::max(config_.retries, 2); ++attempt) {
    if (bus_->syncWrite(pro::kTorqueEnable, 1, entries) == TxStatus::link_down) {
      tx_link_down_ = true;
      return PortStatus::fail(PortCode::link_down, "link lost while writing Torque Enable");
    }
    if (pollStatus()) {
      bool all = true;
      for (const MotorState& m : work_.motor) all = all && m.torque_on == (value != 0);
      if (all) return {};
    }
    if (tx_link_down_) break;
  }
  for (std::size_t i = 0; i < 6; ++i)
    if (work_.motor[i].torque_on != (value != 0))
      return PortStatus::fail(PortCode::bus_error,
                              jointName(i, joints_[i]) + ": Torque Enable did not become " + std::to_string(value));
  return PortStatus::fail(PortCode::bus_error, "cannot confirm Torque Enable on every motor");
}

PortStatus DxlArmDriver::linkNotConnected() const {
  return PortStatus::fail(PortCode::link_down, std::string("link is ") + to_string(work_.link));
}

PortStatus DxlArmDriver::doEnable() {
  if (work_.link != LinkState::connected) return linkNotConnected();
  for (std::size_t i = 0; i < 6; ++i) {
    if (status_[i].faulted())
      return PortStatus::fail(PortCode::motor_fault, jointName(i, joints_[i]) + " reports a hardware error (" +
                                                         hardwareErrorText(status_[i].hardware_error) +
                                                         "): reboot it first");
  }
  std::array<bool, 6> ok{};
  bool feedback_ok = false;
  for (int a = 0; a < 1 + std::max(config_.retries, 2) && !feedback_ok && !tx_link_down_; ++a)
    feedback_ok = readFeedback(true, ok);
  if (!feedback_ok) return PortStatus::fail(PortCode::bus_error, "cannot read the present positions before enabling torque");
  goalFromPresent();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command_.reset();
    hold_requested_ = false;
  }
  if (!sendGoals(goal_))  // goal := present, then torque: nothing can jump
    return PortStatus::fail(PortCode::link_down, "link lost while writing goals");
  if (PortStatus s = writeTorqueAll(1); !s.ok()) return s;
  work_.torque_on = true;
  work_.needs_rearm = false;
  work_.fault = false;
  work_.message.clear();
  return {};
}

PortStatus DxlArmDriver::doDisable() {
  if (work_.link != LinkState::connected) return linkNotConnected();
  PortStatus result = writeTorqueAll(0);
  work_.torque_on = false;
  work_.needs_rearm = true;
  goalFromPresent();
  return result;
}

PortStatus DxlArmDriver::doReboot() {
  if (work_.link != LinkState::connected) return linkNotConnected();
  bool any = false;
  for (std::size_t i = 0; i < 6; ++i) {
    if (!status_[i].faulted()) continue;
    any = true;
    const Reply r = bus_->reboot(joints_[i].id);
    noteTransaction(i, r.ok());
    if (r.status == TxStatus::link_down) tx_link_down_ = true;
    if (!r.ok())
      return PortStatus::fail(r.status == TxStatus::link_down ? PortCode::link_down : PortCode::bus_error,
                              jointName(i, joints_[i]) + ": reboot not acknowledged (" + to_string(r.status) + ")");
  }
  if (!any) return PortStatus::fail(PortCode::wrong_state, "no motor reports a hardware error");
  work_.needs_rearm = true;
  work_.torque_on = false;
  pollStatus();
  work_.fault = anyFault();
  goalFromPresent();
  return {};
}

void DxlArmDriver::publish() {
  std::lock_guard<std::mutex> lock(mutex_);
  work_.goal = goal_;
  work_.link_quality = quality_.quality();
  work_.stamp_ns = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(last_good_.time_since_epoch()).count());
  const std::uint64_t ignored = ignored_commands_;
  published_ = work_;
  published_.ignored_commands = ignored;
}

}  // namespace detail

std::unique_ptr<ArmDriver> makeArmDriver(const DriverConfig& config) { return std::make_unique<detail::DxlArmDriver>(config); }

}  // namespace ik6r::dxl
