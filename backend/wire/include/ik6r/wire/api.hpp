#pragma once
// The API layer: JSON on the wire (docs/protocol.md) <-> solver types. Parsing validates every
// field (docs/protocol.md, shared shapes) and returns the value or the ApiError naming the field
// (parsed.hpp); building replies checks that every number is finite, because nlohmann would
// silently write NaN as null. Nothing here throws for a client's input.
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ik6r/arm_description.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/wire/parsed.hpp"
#include "ik6r/wire/pose_forms.hpp"

namespace ik6r::server {

using Json = nlohmann::json;

// {"error": {"field", "message"}}: the body of a 400 (and of the other refusals that name a field).
Json errorJson(const std::string& field, const std::string& message);
Json errorJson(const ApiError& e);

// MoveIt's MoveItErrorCodes values (protocol.md "ErrorCode").
struct ErrorCode {
  int val;
  const char* name;
};
inline constexpr ErrorCode kSuccess{1, "SUCCESS"};
inline constexpr ErrorCode kFailure{99999, "FAILURE"};
inline constexpr ErrorCode kNoIkSolution{-31, "NO_IK_SOLUTION"};
inline constexpr ErrorCode kInvalidRobotState{-17, "INVALID_ROBOT_STATE"};
inline constexpr ErrorCode kInvalidMotionPlan{-2, "INVALID_MOTION_PLAN"};
inline constexpr ErrorCode kControlFailed{-4, "CONTROL_FAILED"};
inline constexpr ErrorCode kPreempted{-7, "PREEMPTED"};
Json errorCodeJson(ErrorCode code, const std::string& message = "");

// Nesting deeper than this is refused while parsing (nlohmann itself has no depth limit).
inline constexpr int kMaxJsonDepth = 32;
// Any coordinate beyond kMaxPositionMagnitude (pose_forms.hpp) is refused before IK is called.
inline constexpr double kMaxJointMagnitude = 1000.0;     // rad

// Parses a request body or WebSocket text; an ApiError("body", ...) for text that is not UTF-8,
// nested deeper than kMaxJsonDepth, a syntax error or a number overflow (anywhere in the text),
// then a key given twice in one object (named), then a top level that is not an object.
Parsed<Json> parseRequest(std::string_view text);

// The byte offset of the first byte that breaks UTF-8 (RFC 3629: no overlongs, no surrogates,
// nothing above U+10FFFF), or npos when all of `text` is UTF-8.
std::size_t firstInvalidUtf8(std::string_view text) noexcept;

// `text` with every byte outside printable ASCII written as \xNN: for quoting a client's bytes
// or a library's message (which may quote them) in an error reply.
std::string printable(std::string_view text);

// Serialises a reply for the wire. Never throws on text: a byte that is not UTF-8 becomes
// U+FFFD, so that no message (an error that quotes a client's bytes) can fail to serialise.
std::string toWire(const Json& j);

// docs/safety.md row V6: a key this object does not know is an ApiError naming it ("seed.positon",
// "unknown field; known here: ..."), so a typo reaches the client as an error and never as a
// default it did not ask for (a seed ignored, limits left on or off). `field` is the object's
// own path ("" for the top level).
Parsed<void> allowOnly(const Json& obj, const std::string& field, std::initializer_list<std::string_view> known);

// An integer in [lo, hi]; anything else (a float, a string, a value past int64 that nlohmann
// keeps as unsigned, a value out of the range) is an ApiError naming `field`, never a wrapped
// or truncated number (4294967299 read as an int is 3).
Parsed<std::int64_t> parseInteger(const Json& j, const std::string& field, std::int64_t lo, std::int64_t hi);
// Sequence numbers (`seq`): 0 .. 2^53 - 1, the integers a JavaScript number holds exactly.
inline constexpr std::int64_t kMaxSeq = (std::int64_t{1} << 53) - 1;

// A Pose in any of its forms (pose_forms.hpp: the checks and their words are poseFromForms's).
Parsed<Pose<double>> parsePose(const Json& j, const std::string& field);
// sensor_msgs/JointState: position (6), name (optional, the arm's names in any order); header,
// velocity and effort are accepted for ROS compatibility and ignored.
Parsed<Joints<double>> parseJointState(const Json& j, const std::string& field, const ArmDescription& arm);
Parsed<Options<double>> parseIkOptions(const Json* j, const std::string& field);  // j may be null

struct IkRequest {
  Pose<double> pose;
  std::optional<Joints<double>> seed;
  Options<double> options;
};
// {"pose", "seed"?, "options"?} and no other key (the body of /ik, and of /move by pose).
Parsed<IkRequest> parseIkRequest(const Json& body, const ArmDescription& arm);

struct IkAnswer {
  Solutions<double> solutions;
  Nearest<double> best;
  Joints<double> seed{};
};
IkAnswer solveIk(const ArmDescription& arm, const Pose<double>& pose, const Joints<double>& seed,
                 const Options<double>& options) noexcept;

// True when every joint value of the chosen solution is finite and the status is ok.
bool usable(const IkAnswer& answer) noexcept;

// The WebSocket `jog` op (docs/protocol.md): a bounded position increment, in joint space or
// in Cartesian space (base or tool frame). Never a velocity: the target leads the commanded
// joints by at most one increment (joint form) or kJogMaxLead* (Cartesian form), so a jog
// stream that stops leaves the arm at most that far from where it was commanded, and the
// stale hold stops it there.
inline constexpr double kJogMaxJointStep = 0.05;  // rad per message, each joint
inline constexpr double kJogMaxLinear = 0.01;     // m per message, length of the step
inline constexpr double kJogMaxAngular = 0.05;    // rad per message, rotation angle
inline constexpr double kJogMaxLeadLinear = 2 * kJogMaxLinear;    // m, Cartesian target ahead of the commanded pose
inline constexpr double kJogMaxLeadAngular = 2 * kJogMaxAngular;  // rad

enum class JogFrame : std::uint8_t { base, tool };

struct JogRequest {
  bool cartesian = false;
  Joints<double> joint_delta{};  // arm order (joint form)
  Vec3<double> linear{};         // m (Cartesian form)
  Vec3<double> angular{};        // rad, a rotation vector (axis times angle)
  JogFrame frame = JogFrame::base;
};
// The `joint_delta` / `cartesian` / `frame` members of a jog message, or the ApiError naming
// the field (both forms, neither, a bad number, an increment over the kJogMax* bounds).
Parsed<JogRequest> parseJog(const Json& msg, const ArmDescription& arm);

// The previous Cartesian jog of a stream the supervisor still follows: its pose and target.
struct JogAnchor {
  Pose<double> pose;
  Joints<double> q{};
  int branch = -1;
};

struct JogResult {
  Joints<double> q{};      // the jog target
  Pose<double> pose;       // its flange pose (Cartesian form: the jogged pose asked for)
  int branch = -1;         // the IK slot (Cartesian form), -1 for the joint form
  bool ok = true;          // false: no valid IK solution (Cartesian form)
  bool saturated = false;  // the arm is behind: the increment was not added (the anchor again)
  std::string message;     // why not ok
};
// Joint form: commanded + delta. Cartesian form: a base pose moved by `linear` and turned by
// `angular` about the flange point, both in the base frame (p + v, Rot(w) R) or in the tool
// frame (p + R v, R Rot(w)), then the IK solution nearest to the base pose's joints. The base
// pose is the anchor's where one is given (so that the increments add up exactly: FK of the
// commanded joints drifts, because the supervisor limits each joint on its own), else
// FK(commanded). With an anchor, a pose that would lead FK(commanded) by more than
// kJogMaxLead* is not taken: the result is the anchor itself, `saturated`. Limits are the
// supervisor's to judge (a live jog outside them is refused there).
JogResult applyJog(const ArmDescription& arm, const JogRequest& jog, const Joints<double>& commanded,
                   const JogAnchor* anchor = nullptr);

// The shapes as nlohmann trees; each is its writer in shape_writers.hpp, which the streamed
// replies call too.
Json poseJson(const Pose<double>& pose);
Json rpyJson(const Pose<double>& pose);
Json jointStateJson(const ArmDescription& arm, const Joints<double>& q);
Json ikReplyJson(const ArmDescription& arm, const IkAnswer& answer);
// The same reply serialised directly (the hot path), with the members of `extra` (an object,
// e.g. op, id, seq) appended; none when a number in it is not finite (answer nonFiniteReply).
std::optional<std::string> ikReplyText(const ArmDescription& arm, const IkAnswer& answer, const Json& extra = Json());
Json fkReplyJson(const ArmDescription& arm, const Joints<double>& q);
// NEAR_*_SINGULARITY warnings of the measured arm (messages start "measured arm: "), for the
// state every client gets: an observer sees a singularity another client drove the arm into.
Json measuredArmWarnings(const ArmDescription& arm, const Joints<double>& measured);
Json limitsJson(const ArmDescription& arm);
Json robotJson(const ArmDescription& arm);

// Warnings (protocol.md "Warning").
Json warningJson(const std::string& code, const std::string& message, std::optional<double> value = {},
                 std::optional<int> joint = {});

// True when every number in `j` is finite: the last check before a reply leaves the process.
bool allFinite(const Json& j) noexcept;
// What the server answers in place of a reply that failed that check (HTTP 500, or the
// WebSocket error frame): a server fault, named "reply", never a null sent as a number.
ApiError nonFiniteReply();

}  // namespace ik6r::server
