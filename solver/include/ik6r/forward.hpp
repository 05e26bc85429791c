#pragma once
// Forward kinematics (paper section 4, eq. 6, in the Figure 5 frames).
#include "ik6r/arm.hpp"

namespace ik6r {

// The paper's frame chain (Figure 5), its one owner: joint i moves its frame by
// jointOrigins(arm)[i] (in the frame before it), then turns it about kJointAxes[i], one of the
// frame's own axes: frame_i = frame_{i-1} * Trans(origin_i) * Rot(axis_i, phi_i), with
// phi_i = direction_i * q_i + offset_i (arm.hpp). Frame 4 sits where the forearm leaves the
// elbow offset a3, so origins 3 -> 4 -> 5 trace the real links; the flange is frame_6 * tool.
// forwardFrames composes it, jacobian.hpp differentiates it, and GET /robot sends it to the
// page as "chain", which draws from it.
struct FrameAxis {
  int column;  // 0, 1, 2: the frame's x, y or z axis
  int sign;    // +1 or -1: the joint turns about it or against it
};
inline constexpr std::array<FrameAxis, 6> kJointAxes{{{2, 1}, {1, 1}, {1, -1}, {0, 1}, {1, -1}, {0, 1}}};

template <class S>
constexpr std::array<Vec3<S>, 6> jointOrigins(const BasicArm<S>& a) noexcept {
  return {{{S(0), S(0), a.d1}, {a.a1, S(0), S(0)}, {-a.a2, S(0), S(0)}, {S(0), S(0), a.a3}, {a.d4, S(0), S(0)}, {a.d6, S(0), S(0)}}};
}

// The frames the page draws and the Jacobian uses: origin and rotation of each joint frame
// 1..5 (the wrist point is frame 5), then the flange.
template <class S>
struct JointFrames {
  std::array<Pose<S>, 7> frame;  // [0] base, [1] after joint 1 ... [5] wrist point, [6] flange
};

// Pose of the flange for the robot joints q. Does not check limits; q must be finite.
template <class S>
Pose<S> forward(const BasicArm<S>& arm, const Joints<S>& q) noexcept;

template <class S>
JointFrames<S> forwardFrames(const BasicArm<S>& arm, const Joints<S>& q) noexcept;

// Wrist point (frame 5 origin) for the flange pose: eq. 12-13 after removing the tool.
template <class S>
Vec3<S> wristPoint(const BasicArm<S>& arm, const Pose<S>& flange) noexcept;

extern template Pose<float> forward(const BasicArm<float>&, const Joints<float>&) noexcept;
extern template Pose<double> forward(const BasicArm<double>&, const Joints<double>&) noexcept;
extern template JointFrames<float> forwardFrames(const BasicArm<float>&, const Joints<float>&) noexcept;
extern template JointFrames<double> forwardFrames(const BasicArm<double>&, const Joints<double>&) noexcept;
extern template Vec3<float> wristPoint(const BasicArm<float>&, const Pose<float>&) noexcept;
extern template Vec3<double> wristPoint(const BasicArm<double>&, const Pose<double>&) noexcept;

}  // namespace ik6r
