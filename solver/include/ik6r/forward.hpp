#pragma once
// Forward kinematics (paper section 4, eq. 6, in the Figure 5 frames).
#include "ik6r/arm.hpp"

namespace ik6r {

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
