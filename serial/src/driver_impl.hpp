#pragma once
// The Dynamixel arm driver's class and its helpers (private to serial/src): arm_driver.cpp
// (the port: start, stop, state, commands, requests), driver_link.cpp (open, handshake, bus
// identity, loss and reconnect), driver_cycle.cpp (the bus cycle: goal, feedback, status).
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

namespace ik6r::dxl::detail {

using Clock = std::chrono::steady_clock;
using Joints6 = std::array<double, 6>;

inline std::string jointName(std::size_t i, const JointMotor& j) {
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
inline void formatBaud(int baud, char* out, std::size_t size) {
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

  PortStatus start() override;
  void stop() override;
  ArmState state() const override;
  PortStatus enableTorque() override { return request([this] { return doEnable(); }); }
  PortStatus disableTorque() override { return request([this] { return doDisable(); }); }
  PortStatus rebootFaulted() override { return request([this] { return doReboot(); }); }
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
    std::function<PortStatus()> run;
    std::promise<PortStatus> done;
  };

  // --- configuration and connection (cycle thread, or the caller before the thread starts)
  PortStatus validateConfig() const;
  PortStatus open();
  PortStatus handshake();
  PortStatus checkIdentity(const BusIdentity& found, bool with_information);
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
  PortStatus request(std::function<PortStatus()> run);
  PortStatus doEnable();
  PortStatus doDisable();
  PortStatus doReboot();
  PortStatus writeTorqueAll(std::uint8_t value);
  PortStatus linkNotConnected() const;  // link_down, "link is <state>"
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

}  // namespace ik6r::dxl::detail
