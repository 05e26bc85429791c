#pragma once
// A rigid transform: the top three rows of the paper's 4x4 matrix 0T6 (eq. 1, 9).
#include "ik6r/math.hpp"

namespace ik6r {

template <class S>
struct Pose {
  Mat3<S> R = Mat3<S>::identity();  // columns m, n, o of eq. 9
  Vec3<S> p{};

  template <class T>
  Pose<T> cast() const noexcept {
    Pose<T> r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.R.m[i][j] = static_cast<T>(R.m[i][j]);
    r.p = {static_cast<T>(p.x), static_cast<T>(p.y), static_cast<T>(p.z)};
    return r;
  }
};

template <class S>
constexpr Pose<S> operator*(const Pose<S>& a, const Pose<S>& b) noexcept {
  return {a.R * b.R, a.R * b.p + a.p};
}
template <class S>
constexpr Pose<S> inverse(const Pose<S>& a) noexcept {
  const Mat3<S> rt = transpose(a.R);
  const Vec3<S> p = rt * a.p;
  return {rt, {-p.x, -p.y, -p.z}};
}

// Distance between two poses: position (m) and rotation angle (rad) of a^-1 b.
template <class S>
struct PoseError {
  S position;
  S rotation;
};
template <class S>
inline PoseError<S> poseError(const Pose<S>& a, const Pose<S>& b) noexcept {
  const Vec3<S> d = a.p - b.p;
  const Mat3<S> r = transpose(a.R) * b.R;
  const S tr = r.m[0][0] + r.m[1][1] + r.m[2][2];
  // atan2 form: accurate for tiny angles, where acos((tr-1)/2) loses half the digits.
  const S sx = r.m[2][1] - r.m[1][2], sy = r.m[0][2] - r.m[2][0], sz = r.m[1][0] - r.m[0][1];
  const S s = std::sqrt(sx * sx + sy * sy + sz * sz);
  return {std::sqrt(dot(d, d)), std::atan2(s, tr - S(1))};
}

// Orthonormal and right handed within tol (max abs entry of R^T R - I, and det > 0).
template <class S>
inline bool isRotation(const Mat3<S>& R, S tol) noexcept {
  // R^T R is symmetric: its 6 distinct entries against the identity. A NaN or an infinity
  // anywhere makes some entry NaN or infinite, and the comparison false.
  const Vec3<S> c0 = R.col(0), c1 = R.col(1), c2 = R.col(2);
  return std::fabs(dot(c0, c0) - S(1)) <= tol && std::fabs(dot(c1, c1) - S(1)) <= tol && std::fabs(dot(c2, c2) - S(1)) <= tol &&
         std::fabs(dot(c0, c1)) <= tol && std::fabs(dot(c0, c2)) <= tol && std::fabs(dot(c1, c2)) <= tol &&
         dot(c0, cross(c1, c2)) > S(0);
}

// Rotation forms at the interfaces, one owner: a unit quaternion (x, y, z, w) and roll-pitch-yaw
// about fixed X, Y, Z (REP 103: R = Rz(yaw) Ry(pitch) Rx(roll)). The arm files, the wire, the
// CLI and the URDF import all convert through these.
template <class S>
struct Quaternion {
  S x{0}, y{0}, z{0}, w{1};
};
template <class S>
struct Rpy {
  S roll{0}, pitch{0}, yaw{0};  // rad
};

// How far from 1 a given quaternion's norm may be (6 decimals written by hand pass).
inline constexpr double kQuaternionNormTolerance = 1e-6;

// q need not be normalised exactly: it is here.
template <class S>
inline Mat3<S> rotationOf(Quaternion<S> q) noexcept {
  const S n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  const S x = q.x / n, y = q.y / n, z = q.z / n, w = q.w / n;
  return Mat3<S>{{{S(1) - S(2) * (y * y + z * z), S(2) * (x * y - z * w), S(2) * (x * z + y * w)},
                  {S(2) * (x * y + z * w), S(1) - S(2) * (x * x + z * z), S(2) * (y * z - x * w)},
                  {S(2) * (x * z - y * w), S(2) * (y * z + x * w), S(1) - S(2) * (x * x + y * y)}}};
}

// The unit quaternion of a rotation, w >= 0 (Shepperd: the largest of w, x, y, z first).
template <class S>
inline Quaternion<S> quaternionOf(const Mat3<S>& R) noexcept {
  const auto& m = R.m;
  const S tr = m[0][0] + m[1][1] + m[2][2];
  Quaternion<S> q;
  if (tr > S(0)) {
    const S s = std::sqrt(tr + S(1)) * S(2);
    q = {(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, s / S(4)};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const S s = std::sqrt(S(1) + m[0][0] - m[1][1] - m[2][2]) * S(2);
    q = {s / S(4), (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s};
  } else if (m[1][1] > m[2][2]) {
    const S s = std::sqrt(S(1) + m[1][1] - m[0][0] - m[2][2]) * S(2);
    q = {(m[0][1] + m[1][0]) / s, s / S(4), (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s};
  } else {
    const S s = std::sqrt(S(1) + m[2][2] - m[0][0] - m[1][1]) * S(2);
    q = {(m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / S(4), (m[1][0] - m[0][1]) / s};
  }
  const S n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) * (q.w < S(0) ? S(-1) : S(1));
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

template <class S>
inline Mat3<S> rotationOf(const Rpy<S>& r) noexcept {
  return rotZ(r.yaw) * rotY(r.pitch) * rotX(r.roll);
}

// Pitch in [-pi/2, pi/2]; at pitch = +-pi/2 (gimbal lock) roll is folded into yaw, which still
// reproduces R.
template <class S>
inline Rpy<S> rpyOf(const Mat3<S>& R) noexcept {
  const S sp = -R.m[2][0];
  const S pitch = std::atan2(sp, std::sqrt(R.m[0][0] * R.m[0][0] + R.m[1][0] * R.m[1][0]));
  if (std::fabs(sp) < S(1) - S(1e-12)) return {std::atan2(R.m[2][1], R.m[2][2]), pitch, std::atan2(R.m[1][0], R.m[0][0])};
  return {S(0), pitch, std::atan2(-R.m[0][1], R.m[1][1])};
}

}  // namespace ik6r
