#pragma once
// The arm port: the driver contract between the motion layer (the supervisor uses it) and
// whatever moves the motors (serial/ implements it for Dynamixel PRO; tests have doubles).
// Joint targets go in; measured joints, the link's state and motor faults (a code and a text)
// come out. No bus words: how a driver talks to its motors (packets, baud, reply margins,
// status polls) is its own configuration, never the backend's.
//
// Standard library only, and allocation-free to copy: ArmState is read on every bus frame, so
// its texts are of fixed capacity (longer ones are cut), never std::string.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>

#include "ik6r/motion/port_status.hpp"

namespace ik6r::motion {

// A text of at most N - 1 characters, stored in place: copying it never allocates. Assigning a
// longer text keeps its first N - 1 characters.
template <std::size_t N>
class FixedText {
 public:
  static_assert(N > 1, "room for at least one character");
  FixedText() noexcept = default;
  FixedText(std::string_view s) noexcept { assign(s); }  // NOLINT: implicit, as std::string
  FixedText(const char* s) noexcept { assign(s == nullptr ? std::string_view() : std::string_view(s)); }  // NOLINT
  FixedText& operator=(std::string_view s) noexcept { return assign(s); }
  FixedText& operator=(const char* s) noexcept { return assign(s == nullptr ? std::string_view() : std::string_view(s)); }
  FixedText& operator=(const std::string& s) noexcept { return assign(std::string_view(s)); }

  FixedText& assign(std::string_view s) noexcept {
    size_ = s.size() < N - 1 ? s.size() : N - 1;
    if (size_ > 0) std::memmove(chars_.data(), s.data(), size_);
    chars_[size_] = '\0';
    return *this;
  }
  void clear() noexcept { assign({}); }

  std::string_view view() const noexcept { return {chars_.data(), size_}; }
  operator std::string_view() const noexcept { return view(); }  // NOLINT: implicit by design
  std::string str() const { return std::string(view()); }
  operator std::string() const { return str(); }  // NOLINT: for code off the motion path
  const char* c_str() const noexcept { return chars_.data(); }
  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }
  static constexpr std::size_t capacity() noexcept { return N - 1; }
  std::size_t find(std::string_view s, std::size_t from = 0) const noexcept { return view().find(s, from); }
  std::size_t rfind(std::string_view s, std::size_t from = std::string_view::npos) const noexcept {
    return view().rfind(s, from);
  }

  friend bool operator==(const FixedText& a, std::string_view b) noexcept { return a.view() == b; }
  friend bool operator!=(const FixedText& a, std::string_view b) noexcept { return a.view() != b; }
  friend bool operator==(std::string_view a, const FixedText& b) noexcept { return a == b.view(); }
  friend bool operator!=(std::string_view a, const FixedText& b) noexcept { return a != b.view(); }
  friend std::string operator+(const std::string& a, const FixedText& b) { return a + b.str(); }
  friend std::string operator+(const FixedText& a, const std::string& b) { return a.str() + b; }
  friend std::string operator+(const char* a, const FixedText& b) { return std::string(a) + b.str(); }
  friend std::string operator+(const FixedText& a, const char* b) { return a.str() + b; }
  friend std::ostream& operator<<(std::ostream& os, const FixedText& t) { return os << t.view(); }

 private:
  std::array<char, N> chars_{};
  std::size_t size_ = 0;
};

enum class LinkState : std::uint8_t { connecting, connected, lost, reconnecting, stopped };

// The link's words, their one owner: its name (the state message's link.state, logs, errors)
// and the reason code that a hold or a refusal carries (web/js/status.js words those for
// people). Indexed by LinkState.
struct LinkStateWords {
  const char* name;
  const char* reason;
};
inline constexpr LinkStateWords kLinkStateWords[] = {
    {"connecting", "LINK_CONNECTING"}, {"connected", ""}, {"lost", "LINK_LOST"},
    {"reconnecting", "LINK_RECONNECTING"}, {"stopped", "LINK_STOPPED"}};

inline const LinkStateWords& wordsOf(LinkState s) noexcept {
  const auto i = static_cast<std::size_t>(s);
  const auto lost = static_cast<std::size_t>(LinkState::lost);  // what a value outside the enum reads as
  return kLinkStateWords[i < std::size(kLinkStateWords) ? i : lost];
}
inline const char* to_string(LinkState s) noexcept { return wordsOf(s).name; }
inline const char* reasonCode(LinkState s) noexcept { return wordsOf(s).reason; }

// What a motor reports as wrong with itself. `code` is the driver's own number for it, passed
// through to clients as is (0 when the driver has none, as for a fault it knows of but has not
// read the details of yet); `text` says it in words. A driver fills both; the backend never
// decodes them.
struct MotorFault {
  bool active = false;
  std::uint32_t code = 0;
  FixedText<64> text;
};

struct MotorState {
  double position = 0;            // rad, in joint space q (direction and zero offset applied)
  double velocity = 0;            // rad/s, same sign
  double current = 0;             // A at the motor, sign as the joint direction
  bool torque_on = false;
  MotorFault fault;
  std::uint32_t errors = 0;       // failed transactions with this motor
};

using LinkText = FixedText<256>;

struct ArmState {
  LinkState link = LinkState::connecting;
  bool torque_on = false;         // all six torque enabled
  bool needs_rearm = true;        // set after start, any reconnect, reboot or fault
  bool fault = false;             // a motor reports a fault (see MotorState::fault)
  std::array<MotorState, 6> motor{};
  std::array<double, 6> goal{};   // rad: last goal actually sent (== present after a fault)
  double link_quality = 0;        // good replies / requests over a recent window, 0..1
  std::uint64_t cycles = 0;
  double cycle_age_s = 0;         // seconds since the last good cycle, at the time of the snapshot
  std::uint64_t stamp_ns = 0;     // steady clock of the last good read
  LinkText message;               // last error in words ("" if none)
  std::uint64_t ignored_commands = 0;  // command() calls dropped (disarmed, link down, NaN, ...)
  std::uint64_t limited_steps = 0;     // goals shortened by the driver's own step bound or the joint limits
  std::uint64_t reconnects = 0;        // successful re-opens after a loss
  std::uint64_t goal_frames = 0;       // goal frames sent to the motors
  // The cycle rate the link carries (docs/safety.md, row S10): when a cycle's traffic takes
  // longer than the period asked, the next cycle starts as soon as it ends, so the rate settles
  // at what the link allows, with no burst of catch-up cycles and the latest goal only.
  double cycle_rate_hz = 0;            // measured over a recent window (0 until enough cycles ran)
  double cycle_busy_s = 0;             // mean time one cycle's traffic took, same window
  double cycle_wire_s = 0;             // of which the wire itself, same window
  std::uint64_t overruns = 0;          // cycles that took longer than the period asked
  bool bus_saturated = false;          // the link cannot carry the rate asked (the driver judges)
  FixedText<160> bus_warning;          // while bus_saturated: why, in words; else ""
};

// The motion clock of an arm (the supervisor): when a port has a cycle of its own, every cycle
// asks it for the goal of the frame about to be sent, with the time since the previous cycle,
// so that the arm takes exactly one bounded step per frame, on the link's own clock. Called on
// the port's cycle thread with none of the port's locks held; it may call state(), hold() and
// command() (which is how a goal it returns is applied).
class MotionClock {
 public:
  virtual ~MotionClock() = default;
  // The goal for this frame, or false for none (the last goal stays).
  virtual bool nextGoal(std::chrono::steady_clock::time_point now, double dt_s, std::array<double, 6>& goal) = 0;
};

class ArmPort {
 public:
  virtual ~ArmPort() = default;

  // Sets (or, with nullptr, removes) the motion clock; returns when no call of the previous
  // one is in flight. False: this port has no cycle of its own (the caller then steps the arm
  // itself through command()).
  virtual bool setMotionClock(MotionClock* clock) {
    (void)clock;
    return false;
  }

  // Connects and checks the motors without moving anything, and starts the cycle. A failed
  // PortStatus (port_status.hpp) on any failure; state() then says link == stopped with that
  // message, and start() may be called again.
  virtual PortStatus start() = 0;
  // Stops the cycle; torque is left as it is (the motors hold their last goal).
  virtual void stop() = 0;

  // Latest snapshot; never blocks on the link.
  virtual ArmState state() const = 0;

  // Torque on all six: first goal := present, then torque. Clears needs_rearm.
  virtual PortStatus enableTorque() = 0;
  // Torque off (the motors go limp).
  virtual PortStatus disableTorque() = 0;

  // Latest-wins goal slot, joint radians. Ignored (and counted) while torque is off, the link
  // is not connected, or needs_rearm is set.
  virtual void command(const std::array<double, 6>& goal) = 0;
  // goal := present position now; the next cycle sends it.
  virtual void hold() = 0;

  // Reboots every motor that reports a fault (on Dynamixel PRO the only way to clear a
  // shutdown). Torque is off afterwards and needs_rearm stays set. A default so test doubles
  // need not implement it.
  virtual PortStatus rebootFaulted() {
    return PortStatus::fail(PortCode::unsupported, "reboot not supported by this driver");
  }
};

}  // namespace ik6r::motion
