#pragma once
// The kinematic description of an arm of the paper's class: ortho-parallel base, spherical
// wrist, no lateral offset. Geometry follows the paper's Figure 5 frames (section 4), whose
// chain forward.hpp holds (kJointAxes, jointOrigins); flange = 0T6 * tool. phi are the
// paper's ("model") angles; q are the robot's joint values, with
//   phi_i = direction_i * q_i + offset_i.
// An immutable value: algorithms take it by const reference and keep no state in it.
#include "ik6r/math.hpp"
#include "ik6r/pose.hpp"

namespace ik6r {

template <class S>
struct BasicArm {
  S d1{}, a1{}, a2{}, a3{}, d4{}, d6{};     // metres, paper Table 1 / eq. 18-21
  Joints<S> direction{1, 1, 1, 1, 1, 1};   // +1 or -1
  Joints<S> offset{};                      // rad
  Joints<S> lower{};                       // rad, in q
  Joints<S> upper{};                       // rad, in q
  std::array<bool, 6> continuous{};        // no limits; unwrapped near the current turn
  Pose<S> tool{};                          // flange (or TCP) relative to the paper's frame 6

  template <class T>
  BasicArm<T> cast() const noexcept {
    BasicArm<T> r;
    r.d1 = T(d1); r.a1 = T(a1); r.a2 = T(a2); r.a3 = T(a3); r.d4 = T(d4); r.d6 = T(d6);
    for (int i = 0; i < 6; ++i) {
      r.direction[i] = T(direction[i]); r.offset[i] = T(offset[i]);
      r.lower[i] = T(lower[i]); r.upper[i] = T(upper[i]); r.continuous[i] = continuous[i];
    }
    r.tool = tool.template cast<T>();
    return r;
  }

  constexpr S toModel(int i, S q) const noexcept { return direction[i] * q + offset[i]; }
  constexpr S toJoint(int i, S phi) const noexcept { return direction[i] * (phi - offset[i]); }
};

using Arm = BasicArm<double>;

// The arm of the paper (Table 1; ranges of Table 1; joint 6 continuous).
template <class S = double>
BasicArm<S> paperArm() noexcept {
  BasicArm<S> a;
  a.d1 = S(0.081); a.a1 = S(0.077); a.a2 = S(0.520); a.a3 = S(0.066); a.d4 = S(0.409); a.d6 = S(0.180);
  const S d = kPi<S> / S(180);
  a.lower = {S(-90) * d, S(0), S(0), S(-180) * d, S(-90) * d, -kPi<S>};
  a.upper = {S(90) * d, S(180) * d, S(180) * d, S(180) * d, S(90) * d, kPi<S>};
  a.continuous = {false, false, false, false, false, true};
  return a;
}

// An arm given by the OPW parameters of Brandstoetter et al. (a1, a2, b = 0, c1..c4), with
// joint values in the opw_kinematics convention theta_opw = sign_i * q_i - opw_offset_i.
// The flange frame is OPW's (z along the tool axis). The mapping onto the paper's frames:
//   d1 = c1, a1 = a1, a2 = c2, a3 = -a2_opw, d4 = c3, d6 = c4
//   phi1 = t1, phi2 = t2 + pi/2, phi3 = pi - t3, phi4 = t4, phi5 = -t5, phi6 = t6
//   flange = frame6 * Rot(y, pi/2)
// (tests/solver/test_arm.cpp checks it against OPW's own forward kinematics).
template <class S = double>
BasicArm<S> armFromOpw(S a1, S a2, S c1, S c2, S c3, S c4, const Joints<S>& sign,
                       const Joints<S>& opw_offset) noexcept {
  BasicArm<S> a;
  a.d1 = c1; a.a1 = a1; a.a2 = c2; a.a3 = -a2; a.d4 = c3; a.d6 = c4;
  const Joints<S> model_dir{S(1), S(1), S(-1), S(1), S(-1), S(1)};
  const Joints<S> model_off{S(0), kPi<S> / S(2), kPi<S>, S(0), S(0), S(0)};
  for (int i = 0; i < 6; ++i) {
    // phi = md * (sign * q - off) + mo
    a.direction[i] = model_dir[i] * sign[i];
    a.offset[i] = model_off[i] - model_dir[i] * opw_offset[i];
  }
  a.tool.R = Mat3<S>{{{S(0), S(0), S(1)}, {S(0), S(1), S(0)}, {S(-1), S(0), S(0)}}};  // Rot(y, pi/2), exact
  return a;
}

// KUKA KR6 R700 sixx (opw_kinematics parameters; limits from the data sheet, A1..A6).
template <class S = double>
BasicArm<S> kukaKr6R700() noexcept {
  BasicArm<S> a = armFromOpw<S>(S(0.025), S(-0.035), S(0.400), S(0.315), S(0.365), S(0.080),
                                {S(-1), S(1), S(1), S(-1), S(1), S(-1)}, {S(0), -kPi<S> / S(2), S(0), S(0), S(0), S(0)});
  const S d = kPi<S> / S(180);
  a.lower = {S(-170) * d, S(-190) * d, S(-120) * d, S(-185) * d, S(-120) * d, S(-350) * d};
  a.upper = {S(170) * d, S(45) * d, S(156) * d, S(185) * d, S(120) * d, S(350) * d};
  return a;
}

// ABB IRB 2400/10 (opw_kinematics parameters; limits from the data sheet, axes 1..6).
template <class S = double>
BasicArm<S> abbIrb2400() noexcept {
  BasicArm<S> a = armFromOpw<S>(S(0.100), S(-0.135), S(0.615), S(0.705), S(0.755), S(0.085),
                                {S(1), S(1), S(1), S(1), S(1), S(1)}, {S(0), S(0), -kPi<S> / S(2), S(0), S(0), S(0)});
  const S d = kPi<S> / S(180);
  a.lower = {S(-180) * d, S(-100) * d, S(-60) * d, S(-200) * d, S(-120) * d, S(-400) * d};
  a.upper = {S(180) * d, S(110) * d, S(65) * d, S(200) * d, S(120) * d, S(400) * d};
  return a;
}

}  // namespace ik6r
