#include "ik6r/dxl/joint_mapping.hpp"

#include <algorithm>
#include <cmath>

namespace ik6r::dxl {

std::int32_t JointMotor::toPulses(double q) const noexcept {
  if (!std::isfinite(q) || model == nullptr) return std::clamp<std::int32_t>(0, min_pulse, max_pulse);
  const std::int32_t p = radiansToPulses(*model, double(direction) * (q - zero_offset));
  return std::clamp(p, min_pulse, max_pulse);
}

double JointMotor::toJoint(std::int32_t pulses) const noexcept {
  if (model == nullptr) return 0;
  return double(direction) * pulsesToRadians(*model, pulses) + zero_offset;
}

double JointMotor::pulseToRadians() const noexcept {
  return model == nullptr ? 0 : pulsesToRadians(*model, 1);
}

PortStatus mapJoints(const ik6r::ArmDescription& arm, JointMotors& out) {
  const auto bad = [](std::string message) { return PortStatus::fail(PortCode::bad_config, std::move(message)); };
  for (std::size_t i = 0; i < 6; ++i) {
    const ik6r::MotorConfig& m = arm.motors[i];
    const std::string joint = "joint " + std::to_string(i + 1);
    const ModelSpec* model = findModel(m.model);
    if (model == nullptr)
      return bad(joint + ": motor model '" + m.model + "' is not a legacy Dynamixel PRO this bridge drives (" +
              supportedModelsText() + ")");
    if (m.id < 1 || m.id > 252)
      return bad(joint + ": motor id " + std::to_string(m.id) + " outside 1..252");
    for (std::size_t k = 0; k < i; ++k) {
      if (arm.motors[k].id == m.id)
        return bad(joint + ": motor id " + std::to_string(m.id) + " already used by joint " + std::to_string(k + 1));
    }
    if (m.direction != 1 && m.direction != -1)
      return bad(joint + ": motor direction must be +1 or -1");
    if (!std::isfinite(m.zero_offset))
      return bad(joint + ": motor zero offset is not finite");
    JointMotor& jm = out[i];
    jm.id = static_cast<std::uint8_t>(m.id);
    jm.model = model;
    jm.direction = m.direction;
    jm.zero_offset = m.zero_offset;
    jm.min_pulse = -model->max_pulse;
    jm.max_pulse = model->max_pulse;
    if (!arm.arm.continuous[i]) {
      const double lo = arm.arm.lower[i];
      const double hi = arm.arm.upper[i];
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
        return bad(joint + ": joint limits are not a finite interval");
      const std::int32_t a = radiansToPulses(*model, double(m.direction) * (lo - m.zero_offset));
      const std::int32_t b = radiansToPulses(*model, double(m.direction) * (hi - m.zero_offset));
      jm.min_pulse = std::min(a, b);
      jm.max_pulse = std::max(a, b);
    }
  }
  return {};
}

}  // namespace ik6r::dxl
