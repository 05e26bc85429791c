#include "ik6r/dxl/arm_driver.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <thread>

#include "ik6r/dxl/bus.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/joint_mapping.hpp"
#include "ik6r/dxl/transport.hpp"

namespace ik6r::dxl {

namespace {

using Clock = std::chrono::steady_clock;
using Joints6 = std::array<double, 6>;

std::string jointName(std::size_t i, const JointMotor& j) {
  return "joint " + std::to_string(i + 1) + " (ID " + std::to_string(j.id) + ")";
}

// What the bus answered with at the first connect; every reconnect must find the same before
// anything is written. Model Number and Firmware Version come with the ping; Model Information
// (address 2, read-only) is where ik6r-mockboard keeps its per-session nonce.
struct MotorIdentity {
  std::uint16_t model_number = 0;
  std::uint8_t firmware = 0;
  std::uint32_t model_information = 0;
};
using BusIdentity = std::array<MotorIdentity, 6>;

// Link quality over the last kWindow cycles: good replies / requests.
class QualityWindow {
 public:
  void add(std::uint32_t requests, std::uint32_t good) {
    total_requests_ -= ring_[next_].first;  // the oldest entry leaves (zero until the ring fills)
    total_good_ -= ring_[next_].second;
    ring_[next_] = {requests, good};
    total_requests_ += requests;
    total_good_ += good;
    next_ = (next_ + 1) % kWindow;
  }
  double quality() const {
    return total_requests_ == 0 ? 0.0 : double(total_good_) / double(total_requests_);
  }

 private:
  static constexpr std::size_t kWindow = 100;
  std::array<std::pair<std::uint32_t, std::uint32_t>, kWindow> ring_{};
  std::size_t next_ = 0;
  std::uint64_t total_requests_ = 0;
  std::uint64_t total_good_ = 0;
};

// Start times and durations of the last kWindow cycles, in fixed storage (the cycle path
// allocates nothing for it): the measured rate and how long a cycle keeps the bus busy.
class CycleMeter {
 public:
  static constexpr std::size_t kWindow = 32;
  static constexpr std::size_t kMinCycles = 8;  // fewer: no figure yet (0)

  void reset() {
    count_ = next_ = 0;
    busy_total_ = Clock::duration::zero();
  }
  void add(Clock::time_point start, Clock::duration busy, double wire_s) {
    if (count_ == kWindow) {
      busy_total_ -= busy_[next_];
      wire_total_ -= wire_[next_];
    } else {
      ++count_;
    }
    starts_[next_] = start;
    busy_[next_] = busy;
    wire_[next_] = wire_s;
    busy_total_ += busy;
    wire_total_ += wire_s;
    next_ = (next_ + 1) % kWindow;
  }
  bool ready() const { return count_ >= kMinCycles; }
  double rateHz() const {
    if (!ready()) return 0;
    const Clock::time_point newest = starts_[(next_ + kWindow - 1) % kWindow];
    const Clock::time_point oldest = starts_[count_ == kWindow ? next_ : 0];
    const double span = std::chrono::duration<double>(newest - oldest).count();
    return span > 0 ? double(count_ - 1) / span : 0;
  }
  double busySeconds() const {
    return count_ == 0 ? 0 : std::chrono::duration<double>(busy_total_).count() / double(count_);
  }
  double wireSeconds() const { return count_ == 0 ? 0 : std::max(0.0, wire_total_) / double(count_); }

 private:
  std::array<Clock::time_point, kWindow> starts_{};
  std::array<Clock::duration, kWindow> busy_{};
  std::array<double, kWindow> wire_{};
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  Clock::duration busy_total_{};
  double wire_total_ = 0;
};

// 57600 -> "57,600", into `out` (no allocation).
void formatBaud(int baud, char* out, std::size_t size) {
  char digits[16];
  const int n = std::snprintf(digits, sizeof digits, "%d", baud);
  std::size_t o = 0;
  for (int k = 0; k < n && o + 2 < size; ++k) {
    if (k > 0 && (n - k) % 3 == 0 && digits[0] != '-') out[o++] = ',';
    out[o++] = digits[k];
  }
  out[o] = '\0';
}

// What a motor's status packets and Hardware Error Status say, before the port's MotorFault.
struct DxlMotorStatus {
  std::uint8_t hardware_error = 0;
  bool alert = false;  // alert bit of the status packet error byte
  bool faulted() const noexcept { return alert || hardware_error != 0; }
};

class DxlArmDriver final : public ArmDriver {
 public:
  explicit DxlArmDriver(const DriverConfig& config) : config_(config) {}
  ~DxlArmDriver() override { stop(); }

  bool start(std::string& error) override;
  void stop() override;
  ArmState state() const override;
  bool enableTorque(std::string& error) override { return request([this](std::string& e) { return doEnable(e); }, error); }
  bool disableTorque(std::string& error) override { return request([this](std::string& e) { return doDisable(e); }, error); }
  bool rebootFaulted(std::string& error) override { return request([this](std::string& e) { return doReboot(e); }, error); }
  bool setMotionClock(MotionClock* clock) override {
    std::lock_guard<std::mutex> lock(clock_mutex_);  // waits for a call in flight
    clock_ = clock;
    last_clock_call_ = {};
    return true;
  }
  void command(const Joints6& goal) override;
  void hold() override;
  void cycleOnce() override;

 private:
  struct Request {
    std::function<bool(std::string&)> run;
    std::promise<std::pair<bool, std::string>> done;
  };

  // --- configuration and connection (cycle thread, or the caller before the thread starts)
  bool validateConfig(std::string& error) const;
  bool open(std::string& error);
  bool handshake(std::string& error);
  bool checkIdentity(const BusIdentity& found, bool with_information, std::string& error);
  bool readFeedback(bool retry, std::array<bool, 6>& ok);
  bool pollStatus();
  void goalFromPresent();
  void noteFault(std::size_t joint);
  bool anyFault() const noexcept;

  // --- cycle thread
  void loop();
  void runCycle();
  void onLinkDown(const std::string& why);
  void tryReconnect();
  void processRequests();
  bool request(std::function<bool(std::string&)> run, std::string& error);
  bool doEnable(std::string& error);
  bool doDisable(std::string& error);
  bool doReboot(std::string& error);
  bool writeTorqueAll(std::uint8_t value, std::string& error);
  bool sendGoals(const Joints6& q);
  void publish();
  void noteTransaction(std::size_t joint, bool good);
  void noteCycle(Clock::time_point started, Clock::time_point ended, double wire_s);
  void resetCycleRate();

  const DriverConfig config_;
  JointMotors joints_{};
  IdList ids_;
  std::unique_ptr<Transport> transport_;
  std::unique_ptr<Bus> bus_;
  std::optional<BusIdentity> identity_;  // learned by start(), checked on every reconnect

  // Owned by the cycle thread (or start() before it exists).
  ArmState work_;
  std::array<DxlMotorStatus, 6> status_{};
  Replies replies_;         // the cycle's sync reads (fixed arrays, kept here off the stack)
  Replies status_replies_;
  Joints6 goal_{};    // last goal sent (or present after a reset)
  Joints6 target_{};  // where the goal is stepping to
  int repeats_left_ = 0;
  int failed_cycles_ = 0;
  bool tx_link_down_ = false;
  std::uint32_t cycle_requests_ = 0;
  std::uint32_t cycle_good_ = 0;
  QualityWindow quality_;
  Clock::time_point next_reconnect_{};
  double backoff_s_ = 0;
  std::uint64_t cycle_index_ = 0;
  Clock::time_point last_good_{};
  CycleMeter meter_;
  Clock::time_point warning_written_{};  // bus_warning's figures are renewed at most once a second

  // The motion clock, asked once per cycle; its own lock, so that it may call into this driver.
  std::mutex clock_mutex_;
  MotionClock* clock_ = nullptr;
  Clock::time_point last_clock_call_{};

  // Shared with callers.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  ArmState published_;
  std::optional<Joints6> command_;
  bool hold_requested_ = false;
  std::uint64_t ignored_commands_ = 0;
  std::deque<std::shared_ptr<Request>> requests_;
  bool running_ = false;
  std::thread thread_;
};

bool DxlArmDriver::validateConfig(std::string& error) const {
  if (!(config_.cycle_hz > 0 && config_.cycle_hz <= 2000)) error = "cycle_hz must be in (0, 2000]";
  else if (config_.lost_after_failed_cycles < 1) error = "lost_after_failed_cycles must be at least 1";
  else if (!(config_.max_step_rad > 0) || !std::isfinite(config_.max_step_rad)) error = "max_step_rad must be > 0";
  else if (config_.retries < 0 || config_.retries > 10) error = "retries must be in 0..10";
  else if (!(config_.reply_margin_s > 0 && config_.reply_margin_s <= 5)) error = "reply_margin_s must be in (0, 5]";
  else if (!(config_.reconnect_initial_s > 0) || config_.reconnect_max_s < config_.reconnect_initial_s)
    error = "reconnect backoff must be positive and max >= initial";
  else if (config_.status_every_cycles < 1) error = "status_every_cycles must be at least 1";
  else if (config_.goal_repeat_cycles < 0) error = "goal_repeat_cycles must be >= 0";
  else return true;
  return false;
}

bool DxlArmDriver::open(std::string& error) {
  bus_.reset();
  transport_.reset();  // our own lock first: the port is opened exclusively
  transport_ = config_.open_transport ? config_.open_transport(error) : openTransport(config_.port, config_.baud, error);
  if (!transport_) return false;
  bus_ = std::make_unique<Bus>(*transport_, std::chrono::microseconds(long(config_.reply_margin_s * 1e6)));
  tx_link_down_ = false;
  return true;
}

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

// On a reconnect: the bus must be the one start() found (a reopened device name may lead to
// another board: a reused pty number, a swapped adapter, another server's mock board).
// `with_information`: Model Information has been read too (the ping alone gives the rest).
bool DxlArmDriver::checkIdentity(const BusIdentity& found, bool with_information, std::string& error) {
  if (!identity_) {
    if (with_information) identity_ = found;
    return true;
  }
  std::string first;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const MotorIdentity& was = (*identity_)[i];
    const MotorIdentity& now = found[i];
    std::string what;
    if (now.model_number != was.model_number)
      what = "Model Number " + std::to_string(now.model_number) + ", was " + std::to_string(was.model_number);
    else if (now.firmware != was.firmware)
      what = "Firmware Version " + std::to_string(now.firmware) + ", was " + std::to_string(was.firmware);
    else if (with_information && now.model_information != was.model_information)
      what = "Model Information " + std::to_string(now.model_information) + ", was " + std::to_string(was.model_information);
    else
      continue;
    if (changed++ == 0) first = jointName(i, joints_[i]) + ": " + what;
  }
  if (changed == 0) return true;
  error = "bus identity changed on " + transport_->describe() + ": " + first +
          (changed > 1 ? " (and " + std::to_string(changed - 1) + (changed > 2 ? " more motors)" : " more motor)") : "") +
          "; not the board this driver started on, nothing written";
  return false;
}

// Pings every ID, checks the bus identity (on a reconnect) and the models, reads torque,
// hardware error and present position, and (when every motor's torque is off, so EEPROM is
// writable) sets Return Delay Time 0 and the position limits. Nothing is ever written that
// could move the arm, and nothing at all before the identity and the models are checked.
bool DxlArmDriver::handshake(std::string& error) {
  const int attempts = 1 + std::max(config_.retries, 2);
  BusIdentity identity{};
  for (std::size_t i = 0; i < 6; ++i) {
    const JointMotor& j = joints_[i];
    Reply r;
    for (int a = 0; a < attempts && !r.ok(); ++a) {
      r = bus_->ping(j.id);
      if (r.status == TxStatus::link_down) break;
    }
    if (!r.ok()) {
      error = jointName(i, j) + ": no answer to ping on " + transport_->describe() + " (" + to_string(r.status) + ")";
      return false;
    }
    identity[i].model_number = readLe16(r.data.data());
    identity[i].firmware = r.data.size() > 2 ? r.data[2] : 0;
  }
  if (!checkIdentity(identity, false, error)) return false;
  for (std::size_t i = 0; i < 6; ++i) {
    const JointMotor& j = joints_[i];
    const std::uint16_t number = identity[i].model_number;
    const ModelSpec* found = findModelByNumber(number);
    if (found == nullptr) {
      error = jointName(i, j) + ": model number " + std::to_string(number) +
              " is not a legacy Dynamixel PRO this bridge drives (supported: " + supportedModelsText() +
              "; PRO(A) and PRO+ use another control table)";
      return false;
    }
    if (found != j.model) {
      error = jointName(i, j) + ": found " + found->name + " (" + std::to_string(found->number) +
              ") but the arm description says " + j.model->name + " (" + std::to_string(j.model->number) + ")";
      return false;
    }
  }
  Replies info;
  bool info_ok = false;
  for (int a = 0; a < attempts && !info_ok; ++a) {
    if (bus_->syncRead(pro::kModelInformation, 4, ids_, info) == TxStatus::link_down) {
      tx_link_down_ = true;
      break;
    }
    info_ok = std::all_of(info.begin(), info.end(), [](const Reply& r) { return r.ok(); });
  }
  if (!info_ok) {
    error = "cannot read Model Information of every motor on " + transport_->describe();
    return false;
  }
  for (std::size_t i = 0; i < 6; ++i) identity[i].model_information = readLe32(info[i].data.data());
  if (!checkIdentity(identity, true, error)) return false;
  bool status_ok = false;
  for (int a = 0; a < attempts && !status_ok && !tx_link_down_; ++a) status_ok = pollStatus();
  if (!status_ok) {
    error = "cannot read Torque Enable / Hardware Error Status of every motor";
    return false;
  }
  bool any_torque = false;
  for (const MotorState& m : work_.motor) any_torque = any_torque || m.torque_on;
  if (!any_torque) {
    for (std::size_t i = 0; i < 6; ++i) {
      const JointMotor& j = joints_[i];
      std::vector<std::uint8_t> limits = le32(j.max_pulse);
      const std::vector<std::uint8_t> min = le32(j.min_pulse);
      limits.insert(limits.end(), min.begin(), min.end());  // Max(36) then Min(40): one write
      Reply r;
      for (int a = 0; a < attempts && !r.ok(); ++a) r = bus_->write(j.id, pro::kReturnDelayTime, {0});
      if (r.ok() && (r.error & kErrorNumberMask) == 0) {
        r = Reply{};
        for (int a = 0; a < attempts && !r.ok(); ++a) r = bus_->write(j.id, pro::kMaxPositionLimit, limits);
      }
      if (!r.ok() || (r.error & kErrorNumberMask) != 0) {
        error = jointName(i, j) + ": cannot write Return Delay Time / position limits (" +
                (r.ok() ? errorNumberName(r.error) : to_string(r.status)) + ")";
        return false;
      }
    }
  } else {
    work_.message = "torque already on at connect: EEPROM (return delay, position limits) left as it is";
  }
  std::array<bool, 6> ok{};
  bool feedback_ok = false;
  for (int a = 0; a < attempts && !feedback_ok && !tx_link_down_; ++a) feedback_ok = readFeedback(true, ok);
  if (!feedback_ok) {
    error = "cannot read the present positions of every motor";
    return false;
  }
  goalFromPresent();
  return true;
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

bool DxlArmDriver::start(std::string& error) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_) {
      error = "driver already started";
      return false;
    }
  }
  work_ = ArmState{};
  status_ = {};
  resetCycleRate();
  // A failed start leaves the state saying why (link stopped, message), for status pages.
  const auto fail = [&] {
    bus_.reset();
    transport_.reset();
    std::lock_guard<std::mutex> lock(mutex_);
    published_ = ArmState{};
    published_.link = LinkState::stopped;
    published_.message = error;
    return false;
  };
  if (!validateConfig(error) || !mapJoints(config_.arm, joints_, error)) return fail();
  ids_.clear();
  for (const JointMotor& j : joints_) ids_.push_back(j.id);
  identity_.reset();  // a start is a new session: whatever answers now is this driver's bus
  if (!open(error) || !handshake(error)) return fail();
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
  return true;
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
  for (auto& r : left) r->done.set_value({false, "driver stopped"});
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

bool DxlArmDriver::request(std::function<bool(std::string&)> run, std::string& error) {
  if (!config_.cycle_thread) {  // the caller's thread is the cycle's
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!running_) {
        error = "driver not running";
        return false;
      }
    }
    const bool ok = run(error);
    publish();
    return ok;
  }
  auto r = std::make_shared<Request>();
  r->run = std::move(run);
  auto done = r->done.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_) {
      error = "driver not running";
      return false;
    }
    requests_.push_back(r);
  }
  wake_.notify_all();
  // Generous: a request waits for the current cycle and a few transactions of its own.
  const auto limit = std::chrono::milliseconds(2000) + std::chrono::milliseconds(long(40 * config_.reply_margin_s * 1000));
  if (done.wait_for(limit) != std::future_status::ready) {
    error = "driver did not answer in time";
    return false;
  }
  auto [ok, message] = done.get();
  if (!ok) error = message;
  return ok;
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
    std::string error;
    const bool ok = r->run(error);
    publish();  // before the caller sees the result: a command() right after enable is accepted
    r->done.set_value({ok, error});
  }
}

bool DxlArmDriver::writeTorqueAll(std::uint8_t value, std::string& error) {
  Bus::Entries entries;
  for (std::uint8_t id : ids_) entries.push_back({id, {value}});
  for (int attempt = 0; attempt <= std::max(config_.retries, 2); ++attempt) {
    if (bus_->syncWrite(pro::kTorqueEnable, 1, entries) == TxStatus::link_down) {
      tx_link_down_ = true;
      error = "link lost while writing Torque Enable";
      return false;
    }
    if (pollStatus()) {
      bool all = true;
      for (const MotorState& m : work_.motor) all = all && m.torque_on == (value != 0);
      if (all) return true;
    }
    if (tx_link_down_) break;
  }
  for (std::size_t i = 0; i < 6; ++i)
    if (work_.motor[i].torque_on != (value != 0)) {
      error = jointName(i, joints_[i]) + ": Torque Enable did not become " + std::to_string(value);
      return false;
    }
  error = "cannot confirm Torque Enable on every motor";
  return false;
}

bool DxlArmDriver::doEnable(std::string& error) {
  if (work_.link != LinkState::connected) {
    error = std::string("link is ") + to_string(work_.link);
    return false;
  }
  for (std::size_t i = 0; i < 6; ++i) {
    if (status_[i].faulted()) {
      error = jointName(i, joints_[i]) + " reports a hardware error (" +
              hardwareErrorText(status_[i].hardware_error) + "): reboot it first";
      return false;
    }
  }
  std::array<bool, 6> ok{};
  bool feedback_ok = false;
  for (int a = 0; a < 1 + std::max(config_.retries, 2) && !feedback_ok && !tx_link_down_; ++a)
    feedback_ok = readFeedback(true, ok);
  if (!feedback_ok) {
    error = "cannot read the present positions before enabling torque";
    return false;
  }
  goalFromPresent();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command_.reset();
    hold_requested_ = false;
  }
  if (!sendGoals(goal_)) {  // goal := present, then torque: nothing can jump
    error = "link lost while writing goals";
    return false;
  }
  if (!writeTorqueAll(1, error)) return false;
  work_.torque_on = true;
  work_.needs_rearm = false;
  work_.fault = false;
  work_.message.clear();
  return true;
}

bool DxlArmDriver::doDisable(std::string& error) {
  if (work_.link != LinkState::connected) {
    error = std::string("link is ") + to_string(work_.link);
    return false;
  }
  const bool ok = writeTorqueAll(0, error);
  work_.torque_on = false;
  work_.needs_rearm = true;
  goalFromPresent();
  return ok;
}

bool DxlArmDriver::doReboot(std::string& error) {
  if (work_.link != LinkState::connected) {
    error = std::string("link is ") + to_string(work_.link);
    return false;
  }
  bool any = false;
  for (std::size_t i = 0; i < 6; ++i) {
    if (!status_[i].faulted()) continue;
    any = true;
    const Reply r = bus_->reboot(joints_[i].id);
    noteTransaction(i, r.ok());
    if (r.status == TxStatus::link_down) tx_link_down_ = true;
    if (!r.ok()) {
      error = jointName(i, joints_[i]) + ": reboot not acknowledged (" + to_string(r.status) + ")";
      return false;
    }
  }
  if (!any) {
    error = "no motor reports a hardware error";
    return false;
  }
  work_.needs_rearm = true;
  work_.torque_on = false;
  pollStatus();
  work_.fault = anyFault();
  goalFromPresent();
  return true;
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

void DxlArmDriver::publish() {
  std::lock_guard<std::mutex> lock(mutex_);
  work_.goal = goal_;
  work_.link_quality = quality_.quality();
  work_.stamp_ns = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(last_good_.time_since_epoch()).count());
  const std::uint64_t ignored = ignored_commands_;
  published_ = work_;
  published_.ignored_commands = ignored;
}

void DxlArmDriver::onLinkDown(const std::string& why) {
  bus_.reset();
  transport_.reset();
  work_.link = LinkState::lost;
  work_.needs_rearm = true;
  work_.message = "link lost: " + why;
  resetCycleRate();
  goalFromPresent();  // the last known present: nothing is sent until re-armed anyway
  failed_cycles_ = 0;
  backoff_s_ = config_.reconnect_initial_s;
  next_reconnect_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff_s_));
  std::lock_guard<std::mutex> lock(mutex_);
  command_.reset();
  hold_requested_ = false;
}

void DxlArmDriver::tryReconnect() {
  if (Clock::now() < next_reconnect_) return;
  work_.link = LinkState::reconnecting;
  std::string error;
  if (open(error) && handshake(error)) {
    work_.link = LinkState::connected;
    work_.needs_rearm = true;  // the transport came back; motion does not
    work_.torque_on = std::all_of(work_.motor.begin(), work_.motor.end(), [](const MotorState& m) { return m.torque_on; });
    work_.fault = anyFault();
    ++work_.reconnects;
    if (work_.message.rfind("torque already on", 0) != 0) work_.message = "reconnected: re-arm to move";
    last_good_ = Clock::now();
    failed_cycles_ = 0;
    resetCycleRate();
    return;
  }
  bus_.reset();
  transport_.reset();
  work_.message = "reconnecting: " + error;
  backoff_s_ = std::min(backoff_s_ * 2, config_.reconnect_max_s);
  next_reconnect_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff_s_));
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

}  // namespace

std::unique_ptr<ArmDriver> makeArmDriver(const DriverConfig& config) { return std::make_unique<DxlArmDriver>(config); }

}  // namespace ik6r::dxl
