#pragma once
// The one reader of the pose forms a user writes (DESIGN.md section 4): a position and exactly
// one rotation form, a quaternion (xyzw), roll-pitch-yaw or a 3x3 matrix. The REST and
// WebSocket parsers (JSON) and the CLI (flags) fill PoseForms from their own syntax and call
// poseFromForms, so both check the same things and say the same words; each names the field
// in its own syntax (pose.orientation, --quaternion). No JSON, no throw.
#include <optional>
#include <string>
#include <string_view>

#include "ik6r/wire/pose_convert.hpp"

namespace ik6r::server {

struct PoseForms {
  Vec3<double> position{};
  std::optional<Quaternion> quaternion;
  std::optional<Rpy> rpy;
  std::optional<Mat3<double>> matrix;
};

// What a caller calls the rotation forms, for the messages that list them.
struct PoseFormNames {
  std::string_view quaternion, rpy, matrix;
};
inline constexpr PoseFormNames kWirePoseFormNames{"orientation", "rpy", "matrix"};
inline constexpr PoseFormNames kCliPoseFormNames{"--quaternion", "--rpy", "--matrix"};

// The pose conversion's result (pose_convert.hpp PoseCheck) with the pose when it is ok.
struct PoseResult : PoseCheck {
  Pose<double> pose;
};

// A position farther than kMaxPositionMagnitude on an axis is a typo, not a target.
inline constexpr double kMaxPositionMagnitude = 1000.0;  // m

// Checks the forms (one rotation form; a unit quaternion; a rotation matrix, then its nearest
// rotation; every coordinate within kMaxPositionMagnitude) and builds the pose.
PoseResult poseFromForms(const PoseForms& forms, const PoseFormNames& names);

}  // namespace ik6r::server
