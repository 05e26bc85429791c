#pragma once
// The URDF side's own frame arithmetic: a joint's origin and axis as the file gives them, and
// the chain's forward kinematics computed from those frames alone (the independent check on
// the parameters the import derives).
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/pose.hpp"

namespace ik6r::urdf {

struct ChainJoint {
  std::string name;
  std::string child;            // the link below the joint
  Pose<double> origin;          // parent link -> joint frame at q = 0
  bool movable = false;         // revolute or continuous; else fixed
  bool continuous = false;
  Vec3<double> axis{0, 0, 1};   // unit, in the joint frame
  double lower = 0, upper = 0;  // rad
  double velocity = 0;          // rad/s
};

inline Mat3<double> fromColumns(const Vec3<double>& x, const Vec3<double>& y, const Vec3<double>& z) {
  return Mat3<double>{{{x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z}}};
}


// Rotation by angle about the unit axis u (Rodrigues).
inline Mat3<double> aboutAxis(const Vec3<double>& u, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), v = 1 - c;
  return Mat3<double>{{{c + u.x * u.x * v, u.x * u.y * v - u.z * s, u.x * u.z * v + u.y * s},
                       {u.y * u.x * v + u.z * s, c + u.y * u.y * v, u.y * u.z * v - u.x * s},
                       {u.z * u.x * v - u.y * s, u.z * u.y * v + u.x * s, c + u.z * u.z * v}}};
}

// The tip of the chain at the joint values q (the six movable joints in chain order).
inline Pose<double> chainForward(const std::vector<ChainJoint>& chain, const Joints<double>& q) {
  Pose<double> t{};
  std::size_t k = 0;
  for (const auto& c : chain) {
    t = t * c.origin;
    if (c.movable) t.R = t.R * aboutAxis(c.axis, q[k++]);
  }
  return t;
}

}  // namespace ik6r::urdf
