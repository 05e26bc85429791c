#pragma once
// The geometric Jacobian of the arm at joints q: how the flange (tool) point and frame move per
// unit of each joint's speed, in the base frame, from the joint frames of forward.hpp. Header
// only and allocation free; the caller's compiler instantiates it for its scalar.
#include <cstddef>

#include "ik6r/forward.hpp"

namespace ik6r {

template <class S>
struct Jacobian {
  // m[row][joint]: rows 0-2 the flange point's linear velocity (m per rad), rows 3-5 the
  // frame's angular velocity (rad per rad).
  S m[6][6]{};

  constexpr Vec3<S> linear(int joint) const noexcept { return {m[0][joint], m[1][joint], m[2][joint]}; }
  constexpr Vec3<S> angular(int joint) const noexcept { return {m[3][joint], m[4][joint], m[5][joint]}; }
};

template <class S>
Jacobian<S> jacobian(const BasicArm<S>& arm, const Joints<S>& q) noexcept {
  // Each joint is one elementary rotation about an axis of its own frame (kJointAxes,
  // forward.hpp), which the rotation leaves in place: in the base frame it is that column of the
  // frame before the joint. Joints 4, 5 and 6 pass through the wrist point. A joint's direction
  // in the arm description scales its column.
  const JointFrames<S> f = forwardFrames(arm, q);
  const Vec3<S> tip = f.frame[6].p;
  Vec3<S> axes[6];
  for (int i = 0; i < 6; ++i) {
    const FrameAxis& a = kJointAxes[static_cast<std::size_t>(i)];
    axes[i] = S(a.sign) * f.frame[i].R.col(a.column);
  }
  const Vec3<S> origins[6] = {f.frame[1].p, f.frame[2].p, f.frame[3].p, f.frame[5].p, f.frame[5].p, f.frame[5].p};
  Jacobian<S> j;
  for (int i = 0; i < 6; ++i) {
    const Vec3<S> z = arm.direction[static_cast<std::size_t>(i)] * axes[i];
    const Vec3<S> v = cross(z, tip - origins[i]);
    const S column[6] = {v.x, v.y, v.z, z.x, z.y, z.z};
    for (int r = 0; r < 6; ++r) j.m[r][i] = column[r];
  }
  return j;
}

}  // namespace ik6r
