#include "ik6r/forward.hpp"

namespace ik6r {

namespace detail {
// a * b, for forward()'s tool and for the inverse's tool and implicit variants
// (inverse_common.hpp). A microcontroller build (IK6R_SOLVER_COMPACT) keeps them out of line:
// one copy of each product. (forward()'s own 0R3 3R6 stays inline: out of line, the M7's
// compiler fuses its multiply-adds otherwise, and the float poses the firmware measures on
// would round differently.)
#ifdef IK6R_SOLVER_COMPACT
#define IK6R_PRODUCT_FN __attribute__((noinline))
#else
#define IK6R_PRODUCT_FN
#endif
template <class S>
IK6R_PRODUCT_FN Mat3<S> mulMat3(const Mat3<S>& a, const Mat3<S>& b) noexcept {
  return a * b;
}
template <class S>
IK6R_PRODUCT_FN Pose<S> composePoses(const Pose<S>& a, const Pose<S>& b) noexcept {
  return {mulMat3(a.R, b.R), a.R * b.p + a.p};  // operator*(Pose, Pose)
}
template Mat3<float> mulMat3(const Mat3<float>&, const Mat3<float>&) noexcept;
template Mat3<double> mulMat3(const Mat3<double>&, const Mat3<double>&) noexcept;
template Pose<float> composePoses(const Pose<float>&, const Pose<float>&) noexcept;
template Pose<double> composePoses(const Pose<double>&, const Pose<double>&) noexcept;
#ifdef IK6R_SOLVER_EXTENDED
template Mat3<long double> mulMat3(const Mat3<long double>&, const Mat3<long double>&) noexcept;
template Pose<long double> composePoses(const Pose<long double>&, const Pose<long double>&) noexcept;
#endif
}  // namespace detail

namespace {

// The elementary rotation about a frame's own axis (kJointAxes): against the axis is the
// rotation by -phi about it.
template <class S>
Mat3<S> rotAbout(FrameAxis axis, S phi) noexcept {
  const S a = axis.sign < 0 ? -phi : phi;
  return axis.column == 0 ? rotX(a) : axis.column == 1 ? rotY(a) : rotZ(a);
}

}  // namespace

template <class S>
JointFrames<S> forwardFrames(const BasicArm<S>& arm, const Joints<S>& q) noexcept {
  const std::array<Vec3<S>, 6> origins = jointOrigins(arm);
  JointFrames<S> f;
  f.frame[0] = Pose<S>{};
  for (int i = 0; i < 6; ++i) {
    const Pose<S>& before = f.frame[i];
    f.frame[i + 1] = {before.R * rotAbout(kJointAxes[i], arm.toModel(i, q[i])), before.p + before.R * origins[i]};
  }
  f.frame[6] = f.frame[6] * arm.tool;
  return f;
}

// Closed form of the same chain: the two y rotations merge into one (phi2 - phi3) and 3R6 is
// eq. 37, so the flange carries fewer roundings than the frame-by-frame product above.
template <class S>
Pose<S> forward(const BasicArm<S>& arm, const Joints<S>& q) noexcept {
  Joints<S> phi;
  for (int i = 0; i < 6; ++i) phi[i] = arm.toModel(i, q[i]);
  const S c1 = std::cos(phi[0]), s1 = std::sin(phi[0]);
  const S c2 = std::cos(phi[1]), s2 = std::sin(phi[1]);
  const S c23 = std::cos(phi[1] - phi[2]), s23 = std::sin(phi[1] - phi[2]);
  const S c4 = std::cos(phi[3]), s4 = std::sin(phi[3]);
  const S c5 = std::cos(phi[4]), s5 = std::sin(phi[4]);
  const S c6 = std::cos(phi[5]), s6 = std::sin(phi[5]);
  const Mat3<S> r03{{{c1 * c23, -s1, c1 * s23}, {s1 * c23, c1, s1 * s23}, {-s23, S(0), c23}}};
  const Mat3<S> r36{{{c5, -s5 * s6, -s5 * c6},
                     {-s4 * s5, c4 * c6 - s4 * c5 * s6, -c4 * s6 - s4 * c5 * c6},
                     {c4 * s5, s4 * c6 + c4 * c5 * s6, -s4 * s6 + c4 * c5 * c6}}};
  const S rho = arm.a1 - arm.a2 * c2 + arm.d4 * c23 + arm.a3 * s23;  // wrist point's distance from axis 1
  const Vec3<S> p05{c1 * rho, s1 * rho, arm.d1 + arm.a2 * s2 - arm.d4 * s23 + arm.a3 * c23};
  Pose<S> t06;
  t06.R = r03 * r36;
  t06.p = p05 + arm.d6 * t06.R.col(0);
  return detail::composePoses(t06, arm.tool);
}

template <class S>
Vec3<S> wristPoint(const BasicArm<S>& arm, const Pose<S>& flange) noexcept {
  const Pose<S> t06 = flange * inverse(arm.tool);
  return t06.p - arm.d6 * t06.R.col(0);
}

template Pose<float> forward(const BasicArm<float>&, const Joints<float>&) noexcept;
template Pose<double> forward(const BasicArm<double>&, const Joints<double>&) noexcept;
template JointFrames<float> forwardFrames(const BasicArm<float>&, const Joints<float>&) noexcept;
template JointFrames<double> forwardFrames(const BasicArm<double>&, const Joints<double>&) noexcept;
template Vec3<float> wristPoint(const BasicArm<float>&, const Pose<float>&) noexcept;
template Vec3<double> wristPoint(const BasicArm<double>&, const Pose<double>&) noexcept;
#ifdef IK6R_SOLVER_EXTENDED
template Pose<long double> forward(const BasicArm<long double>&, const Joints<long double>&) noexcept;
#endif

}  // namespace ik6r
