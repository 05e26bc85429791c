#pragma once
// The API layer: JSON on the wire (docs/protocol.md) <-> solver types. Parsing validates every
// field (DESIGN.md section 4) and throws ApiError naming the field; building replies checks
// that every number is finite, because nlohmann would silently write NaN as null.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ik6r/arm_description.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"

namespace ik6r::server {

using Json = nlohmann::json;

// A request the server refuses: HTTP 400 / WebSocket "error". `field` is a dotted path.
class ApiError : public std::runtime_error {
 public:
  ApiError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

Json errorJson(const std::string& field, const std::string& message);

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
// Any coordinate beyond this is refused before IK is called (a typo, not a target).
inline constexpr double kMaxPositionMagnitude = 1000.0;  // m
inline constexpr double kMaxJointMagnitude = 1000.0;     // rad

// Parses a request body or WebSocket text; throws ApiError("body", ...) on syntax errors,
// number overflow, depth over kMaxJsonDepth, or a top level that is not an object.
Json parseRequest(std::string_view text);

Pose<double> parsePose(const Json& j, const std::string& field);
Joints<double> parseJointState(const Json& j, const std::string& field, const ArmDescription& arm);
Options<double> parseIkOptions(const Json* j, const std::string& field);  // j may be null

struct IkRequest {
  Pose<double> pose;
  std::optional<Joints<double>> seed;
  Options<double> options;
};
// {"pose", "seed"?, "options"?}
IkRequest parseIkRequest(const Json& body, const ArmDescription& arm);

struct IkAnswer {
  Solutions<double> solutions;
  Nearest<double> best;
  Joints<double> seed{};
};
IkAnswer solveIk(const ArmDescription& arm, const Pose<double>& pose, const Joints<double>& seed,
                 const Options<double>& options) noexcept;

// True when every joint value of the chosen solution is finite and the status is ok.
bool usable(const IkAnswer& answer) noexcept;

Json poseJson(const Pose<double>& pose);
Json rpyJson(const Pose<double>& pose);
Json jointStateJson(const ArmDescription& arm, const Joints<double>& q);
Json ikReplyJson(const ArmDescription& arm, const IkAnswer& answer);
// The same reply serialised directly (the hot path), with the members of `extra` (an object,
// e.g. op, id, seq) appended. Throws std::logic_error on a non-finite number.
std::string ikReplyText(const ArmDescription& arm, const IkAnswer& answer, const Json& extra = Json());
Json fkReplyJson(const ArmDescription& arm, const Joints<double>& q);
Json limitsJson(const ArmDescription& arm);
Json robotJson(const ArmDescription& arm);

// Warnings (protocol.md "Warning").
Json warningJson(const std::string& code, const std::string& message, std::optional<double> value = {},
                 std::optional<int> joint = {});

// Throws std::logic_error when a number in `j` is not finite: the last check before a reply
// leaves the process.
void requireFinite(const Json& j);

}  // namespace ik6r::server
