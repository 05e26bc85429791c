#pragma once
// Everything the rest of the system knows about one arm: the kinematic model the solver uses,
// joint names and speed limits for the supervisor, and which motor drives each joint for the
// serial bridge. Loaded from JSON at start-up; the only part of the solver that allocates or
// throws (the configuration edge: docs/architecture.md).
#include <array>
#include <string>

#include "ik6r/arm.hpp"

namespace ik6r {

struct MotorConfig {
  int id = 0;             // Dynamixel ID, 1..252
  std::string model;      // "H54-100-S500-R", "H54-200-S500-R" or "H42-20-S300-R"
  int direction = 1;      // motor angle = direction * (q - zero_offset)
  double zero_offset = 0; // rad of q at the motor's zero position
};

struct ArmDescription {
  std::string name;                      // preset key or file's "name"
  std::string title;                     // human readable
  std::array<std::string, 6> joint_names;
  Arm arm;
  Joints<double> max_velocity{};         // rad/s, supervisor limits
  Joints<double> max_acceleration{};     // rad/s^2
  std::array<MotorConfig, 6> motors;
};

// Built-in presets: "paper" (default), "kuka-kr6-r700", "abb-irb2400".
ArmDescription paperArmDescription();
ArmDescription presetArmDescription(const std::string& name);  // throws std::invalid_argument
const std::array<const char*, 3>& presetNames() noexcept;

// JSON (see solver/arms/*.json for the format). Throws std::runtime_error whose message
// names the offending field.
ArmDescription parseArmDescription(const std::string& json_text);
ArmDescription loadArmDescription(const std::string& path_or_preset);  // a preset name works too
std::string toJson(const ArmDescription& description);

}  // namespace ik6r
