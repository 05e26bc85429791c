#pragma once
// The safety supervisor (docs/safety.md section 1): the only path from a target to the arm driver.
// It owns control (one client at a time), arming, the e-stop latch, the stale-command hold,
// the jump guard, and the per-cycle step bound (joint speed and acceleration, TCP speed).
// Thread-safe: the server's I/O threads call the command side, the control loop calls tick().
#include <array>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/motion/arm_port.hpp"

namespace ik6r::server {

struct SupervisorConfig {
  double control_hz = 100.0;           // tick rate of the step bound
  double stale_timeout_s = 0.15;       // streamed targets older than this: hold
  double tcp_speed_max = 0.25;         // m/s, flange point
  double jump_threshold_rad = 0.5;     // a target further than this from the previous one is refused
  // A one-shot move (REST /move) is refused when any joint is further than jump_threshold_rad
  // from the commanded joints (the same guard as a stream's step), and it is followed for at
  // most this long after it was received: a move not reached by then holds (MOVE_TIMEOUT), so
  // a silent REST client can never leave the arm going for longer. Re-posting renews it.
  double move_timeout_s = 3.0;
  // Dead-man (docs/safety.md, row W8): once a controller sends an enable (WebSocket `enable`), or
  // always with require_deadman, streamed targets move the arm only while the enable is held
  // and refreshed at least every deadman_timeout_s; a release holds at once.
  bool require_deadman = false;
  double deadman_timeout_s = 0.5;  // a page that stops running; the stale hold (0.15 s) covers a silent stream
  // Near a singularity only the joints whose rates blow up there are slowed (wrist: joints 4
  // and 6 with |sin phi5|; elbow: joints 2 and 3 with the distance from stretched or folded;
  // shoulder: joint 1 with the wrist point's distance from axis 1). Their speed limit scales
  // linearly from 1 at the `slow` distance down to singular_speed_floor at the `stop` distance
  // (never 0: a hold at a singularity would trap the arm there), and only while the step
  // approaches the singularity; a step that moves away gets the full limit.
  double wrist_slow = 0.1, wrist_stop = 0.01;        // |sin phi5|
  double elbow_slow = 0.02, elbow_stop = 0.002;      // m
  double shoulder_slow = 0.05, shoulder_stop = 0.005; // m
  double singular_speed_floor = 0.1;
  // A handover request (another client asks the holder for control) waits this long for the
  // holder's answer. Unanswered, control passes to the asker only if the holder is disarmed
  // (nothing moves, and the new holder must arm deliberately); an armed holder is never
  // displaced without consent: the request expires.
  double handover_timeout_s = 10.0;
  double branch_flip_threshold_rad = 0.1;  // a branch change with a step above this is refused
  double default_velocity = 1.0;       // rad/s where the description gives none
  double default_acceleration = 4.0;   // rad/s^2 where the description gives none
};

enum class Mode : std::uint8_t { disarmed, armed, holding, estop };
const char* to_string(Mode m) noexcept;

// Why a command was not executed. `ok` means accepted.
enum class Refusal : std::uint8_t {
  ok,
  not_controller,  // 409
  estopped,        // 423
  disarmed,        // the arm is not armed (preview only)
  jump,            // the jump guard refused the target
  limits,          // a joint target outside the joint limits, or not finite
  no_link,         // no driver, link not connected, or a motor fault
  driver_error,    // the driver refused (message says why)
  armed,           // the op needs the arm disarmed first (a motor reboot)
  deadman,         // dead-man mode: the enable is not held (or not refreshed)
};
const char* to_string(Refusal r) noexcept;

struct Verdict {
  Refusal refusal = Refusal::ok;
  std::string message;
  bool ok() const noexcept { return refusal == Refusal::ok; }
};

struct SupervisorEvent {
  std::string code;     // protocol.md Warning codes
  std::string message;
  std::optional<double> value;
  std::optional<int> joint;
};

struct SupervisorSnapshot {
  Mode mode = Mode::disarmed;
  std::vector<std::string> reasons;
  bool estop = false;
  bool armed = false;
  bool live = false;                   // a target is being followed
  std::optional<std::string> controller;
  Joints<double> commanded{};
  Joints<double> target{};
  bool has_target = false;
  std::optional<int> target_branch;
  motion::ArmState driver;                // link.state == stopped without a driver
  bool has_driver = false;
  std::uint64_t refused_jumps = 0;
  std::uint64_t stale_holds = 0;
  std::uint64_t move_timeouts = 0;
  bool deadman = false;                // dead-man mode is engaged for the controller
  bool enabled = false;                // ... and its enable is held and fresh
  Joints<double> speed_scale{1, 1, 1, 1, 1, 1};  // the last step's per-joint singularity scale
  std::string controller_name;         // the holder's display name ("" when none given)
  std::optional<std::string> handover_from;  // a pending handover request: who asks
  std::string handover_name;
  double handover_left_s = 0;          // until it is decided by the timeout rule
};

// One clock: with a driver that runs its own bus cycle, the supervisor is that driver's motion
// clock (motion::MotionClock): every frame sent to the motors asks it for exactly one bounded step,
// with the frame's own dt, so a late or missed cycle never doubles a step and no frame repeats
// a goal the arm should have moved past. tick() then only runs the watchdogs. With a driver
// that has no cycle (a test double), tick() also steps, at the nominal 1 / control_hz.
class Supervisor : public motion::MotionClock {
 public:
  using Clock = std::chrono::steady_clock;

  // driver may be null (no serial link: solve and show only).
  Supervisor(const ArmDescription& arm, motion::ArmPort* driver, SupervisorConfig config = {});
  ~Supervisor() override;
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  // The longest dt one frame's step is computed for (also never more than 1.5 periods of the
  // cycle the bus runs): after a stall the arm resumes at speed from where it is commanded, it
  // does not jump by the time it lost.
  static constexpr double kMaxFrameDt = 0.05;  // s

  // Control ownership. A client is a WebSocket session id or "rest" (or an X-Ik6r-Client name).
  bool requestControl(const std::string& client);
  void releaseControl(const std::string& client);  // also disarms: nobody steers
  void clientGone(const std::string& client);      // as release, with a warning
  std::optional<std::string> controller() const;

  Verdict arm(const std::string& client);
  Verdict disarm(const std::string& client);
  void estop(const std::string& client, const std::string& why);  // anyone; latches
  Verdict resetEstop(const std::string& client);

  // A streamed target (WebSocket `target`/`joints` with live:true): stale after
  // stale_timeout_s without a successor. `branch` is the IK slot (-1 for joint targets).
  Verdict streamTarget(const std::string& client, const Joints<double>& q, int branch, Clock::time_point received);
  // A one-shot target (REST /move): the jump guard against the commanded joints, then followed
  // until reached or until move_timeout_s after `received`, whichever comes first.
  Verdict moveTarget(const std::string& client, const Joints<double>& q, Clock::time_point received);
  // The controller ends its stream on purpose (a jog key released): hold at the commanded
  // joints now, without waiting for the stale timeout and without a STALE_COMMAND warning.
  Verdict stopStream(const std::string& client);
  // Reboots the motors that report a fault (ArmPort::rebootFaulted; on Dynamixel PRO the only
  // way to clear a shutdown): the controller only, disarmed, link up. Torque stays off and the goal becomes
  // the present position, so arming again moves nothing; arming is a separate, deliberate step.
  Verdict rebootMotors(const std::string& client);
  // The dead-man enable of the controller (WebSocket `enable`): held = true engages dead-man
  // mode for this arming and must be refreshed within deadman_timeout_s; held = false holds the
  // arm at once (the stream stops as with stopStream) and refuses targets until held again.
  Verdict enable(const std::string& client, bool held, Clock::time_point received);
  // Display names (WebSocket `identify`, REST X-Ik6r-Client): shown instead of session ids.
  void nameClient(const std::string& client, std::string name);
  std::string nameOf(const std::string& client) const;
  // Another client asks the holder for control: granted at once when nobody holds it, else
  // pending until the holder answers (answerHandover) or handover_timeout_s passes (see there).
  Verdict requestHandover(const std::string& requester, Clock::time_point now);
  // The holder's answer to the pending request: accept hands control over (the arm holds and
  // disarms first, reason HANDED_OVER); decline drops the request.
  Verdict answerHandover(const std::string& holder, bool accept);
  // Checks that a target would be accepted now, without changing anything (for 409/423 first).
  Verdict mayCommand(const std::string& client) const;

  // One control cycle at `now`: the watchdogs, then (without a motion-clocked driver) one
  // bounded step towards the target.
  void tick(Clock::time_point now);
  // motion::MotionClock, public for tests that play the driver's cycle: one bounded step for a
  // frame sent at `now`, dt_s after the previous one (capped at kMaxFrameDt).
  bool nextGoal(Clock::time_point now, double dt_s, std::array<double, 6>& goal) override;
  bool clockedByDriver() const noexcept { return clocked_; }
  // Shutdown: hold where the arm is and refuse everything afterwards.
  void shutdownHold();

  SupervisorSnapshot snapshot() const;
  std::vector<SupervisorEvent> takeEvents();
  // The commanded joints (the seed for IK when a request gives none).
  Joints<double> commanded() const;
  const SupervisorConfig& config() const noexcept { return config_; }

 private:
  void holdLocked(const char* code, const std::string& message);
  void emitLocked(std::string code, std::string message, std::optional<double> value = {},
                  std::optional<int> joint = {});
  Verdict checkCommandLocked(const std::string& client) const;
  // The opening checks of an op only the holder may do (arm, reboot): server up, caller holds control.
  Verdict holderOpLocked(const std::string& client) const;
  void syncFromDriverLocked();
  Joints<double> boundedStepLocked(double dt);

  const ArmDescription arm_;
  motion::ArmPort* const driver_;
  const SupervisorConfig config_;
  Joints<double> vmax_{}, amax_{};

  mutable std::mutex mutex_;
  std::optional<std::string> controller_;
  bool armed_ = false;
  bool estop_ = false;
  bool shut_down_ = false;
  bool fault_hold_ = false;        // link lost or motor fault since the last arm
  std::string fault_reason_;
  bool stale_ = false;
  enum class TargetKind : std::uint8_t { none, stream, move };
  TargetKind kind_ = TargetKind::none;
  Joints<double> target_{};
  int target_branch_ = -1;
  Clock::time_point last_receive_{};
  Joints<double> commanded_{};
  Joints<double> velocity_{};
  std::vector<SupervisorEvent> events_;
  std::uint64_t refused_jumps_ = 0;
  std::uint64_t stale_holds_ = 0;
  std::uint64_t move_timeouts_ = 0;
  bool move_timed_out_ = false;  // the last move hit its deadline (a reason in the snapshot until the next command)
  Verdict jumpGuardLocked(const Joints<double>& q, const Joints<double>& reference, const char* what);
  void singularityScaleLocked(Joints<double>& step, double dt);
  // The watchdogs at `now` (faults, dead-man, stale, move deadline); true when a step may follow.
  bool watchLocked(Clock::time_point now, const motion::ArmState& s);
  // One bounded step of dt; true when the commanded joints moved.
  bool stepLocked(double dt);
  bool clocked_ = false;  // the driver's cycle asks nextGoal() for every frame
  // Why the arm is disarmed when no fault holds it (CONTROLLER_GONE, CONTROL_RELEASED,
  // DISARMED, MOTOR_REBOOTED ...): a reason in the snapshot until the next arming, so that
  // every disarm says why; empty only before the first arming.
  std::string disarm_reason_;
  std::unordered_map<std::string, std::string> names_;
  std::optional<std::string> handover_from_;
  Clock::time_point handover_at_{};
  // A client as people read it: its name when it gave one, else its session id.
  std::string whoLocked(const std::string& client) const;
  void handOverLocked(const std::string& to, const char* why);
  void expireHandoverLocked(Clock::time_point now);
  bool deadman_ = false;        // engaged (by an enable, or required) for the current arming
  bool enable_held_ = false;
  Clock::time_point enable_at_{};
  Joints<double> speed_scale_{1, 1, 1, 1, 1, 1};
  bool bus_saturated_ = false;  // the driver's last word on it, to report each change once
};

// Calls Supervisor::tick at config.control_hz on its own thread until stopped.
class ControlLoop {
 public:
  explicit ControlLoop(Supervisor& supervisor);
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;
  void stop();

 private:
  Supervisor& supervisor_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace ik6r::server
