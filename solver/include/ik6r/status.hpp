#pragma once
// Outcome of a solver call or of one IK slot. No exceptions in the solver: every failure is
// one of these.
#include <cstdint>

namespace ik6r {

enum class Status : std::uint8_t {
  ok = 0,          // exact solution
  approximate,     // pose outside the workspace: the joints of eq. 63-64 approximate it
  joint_limit,     // exact solution, but a joint is outside its limits (see limit_mask)
  unreachable,     // no solution in this slot (and approximation switched off)
  singular,        // the slot degenerates (e.g. elbow up == down at full stretch) and
                   // duplicates another slot
  invalid_pose,    // NaN/Inf, or a rotation that is not orthonormal and right handed
  invalid_seed,    // NaN/Inf in the current joints
};

constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::approximate: return "approximate";
    case Status::joint_limit: return "joint_limit";
    case Status::unreachable: return "unreachable";
    case Status::singular: return "singular";
    case Status::invalid_pose: return "invalid_pose";
    case Status::invalid_seed: return "invalid_seed";
  }
  return "unknown";
}

}  // namespace ik6r
