#pragma once
// Conversions at the system's boundary between the forms a user writes a rotation in
// (quaternion xyzw, roll-pitch-yaw about fixed X, Y, Z, a 3x3 matrix) and the solver's Pose,
// with the checks docs/protocol.md fixes. Pure functions; errors are values (PoseCheck), not
// throws.
#include <array>
#include <cstdint>
#include <string>

#include "ik6r/arm.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/pose.hpp"

namespace ik6r::server {

// The rotation forms and their conversions are the solver's (pose.hpp); kQuaternionNormTolerance too.
using Quaternion = ::ik6r::Quaternion<double>;
using Rpy = ::ik6r::Rpy<double>;  // rad, R = Rz(yaw) Ry(pitch) Rx(roll) (REP 103)
// max |R^T R - I| a given matrix may have. A rotation written with 6 decimals (entries off by
// up to 5e-7) is off by up to about 3e-6 there; 1e-5 takes it, while a shear or a scale that
// is a real mistake (2 I, a 1 % stretch) stays far outside.
inline constexpr double kRotationTolerance = 1e-5;
// Below this a matrix is taken exactly as given (it is a rotation to rounding; the solver then
// sees the caller's own bits); between this and kRotationTolerance it is replaced by the
// nearest rotation (nearestRotation).
inline constexpr double kRotationExact = 1e-12;

// The input a conversion's message is about: the whole pose (a count of rotation forms), the
// position or one rotation form.
enum class PoseInput : std::uint8_t { pose, position, quaternion, rpy, matrix };

// The pose conversion's one result shape: ok, or the input at fault (the code) and why, in
// words fit for a 400 reply or a CLI error line. poseFromForms (pose_forms.hpp) extends it with
// the pose.
struct PoseCheck {
  PoseInput input = PoseInput::pose;
  std::string message;  // empty: ok
  bool ok() const noexcept { return message.empty(); }
};

PoseCheck checkQuaternion(const Quaternion& q);  // on failure, input quaternion
PoseCheck checkRotation(const Mat3<double>& R);  // on failure, input matrix

// The rotation nearest to R in the Frobenius norm (the polar factor U V^T of R's SVD), for a
// matrix that passed checkRotation; R itself when it is orthonormal to kRotationExact.
Mat3<double> nearestRotation(const Mat3<double>& R) noexcept;

// q must pass checkQuaternion; it is normalised here.
Mat3<double> toRotation(const Quaternion& q) noexcept;
Mat3<double> toRotation(const Rpy& rpy) noexcept;
Quaternion toQuaternion(const Mat3<double>& R) noexcept;  // w >= 0
Rpy toRpy(const Mat3<double>& R) noexcept;

// Manipulability sqrt(det(J J^T)) of the geometric Jacobian at q (ik6r/jacobian.hpp), and the
// Jacobian's condition number (inf at a singularity).
struct Manipulability {
  double yoshikawa = 0;
  double condition = 0;
};
Manipulability manipulability(const BasicArm<double>& arm, const Joints<double>& q) noexcept;

// The IK slot (inverse.hpp, limits not checked) that reproduces q: its singularity flags and
// distances are one definition for the /fk reply, the measured arm's warnings and the
// supervisor's slow-down. Where no slot reproduces q, no flags and distances far (1e9).
Slot<double> slotOf(const BasicArm<double>& arm, const Joints<double>& q) noexcept;

}  // namespace ik6r::server
