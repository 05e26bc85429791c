#pragma once
// Joint radians (q, the solver's joint space) <-> motor pulses, per joint, from the arm
// description: motor angle = direction * (q - zero_offset); +-max_pulse of the model = +-pi.
// The position limits written to the motors (Min/Max Position Limit) are the joint limits
// mapped to pulses; a continuous joint, or a limit beyond the model's range, gets the model's
// full range.
#include <array>
#include <cstdint>
#include <string>

#include "ik6r/arm_description.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/status.hpp"

namespace ik6r::dxl {

struct JointMotor {
  std::uint8_t id = 0;
  const ModelSpec* model = nullptr;
  int direction = 1;
  double zero_offset = 0;
  std::int32_t min_pulse = 0;  // Min Position Limit written to the motor
  std::int32_t max_pulse = 0;  // Max Position Limit

  std::int32_t toPulses(double q) const noexcept;      // rounded, clamped to [min, max]
  double toJoint(std::int32_t pulses) const noexcept;  // rad
  double pulseToRadians() const noexcept;               // size of one pulse in rad
};

using JointMotors = std::array<JointMotor, 6>;

// Fails (bad_config, the message naming the joint) on an unknown model name, an ID outside
// 1..252, duplicate IDs, a direction other than +-1 or a non-finite offset or limit.
PortStatus mapJoints(const ik6r::ArmDescription& arm, JointMotors& out);

}  // namespace ik6r::dxl
