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
  const S e[6] = {dot(c0, c0) - S(1), dot(c1, c1) - S(1), dot(c2, c2) - S(1), dot(c0, c1), dot(c0, c2), dot(c1, c2)};
  bool ok = true;
  for (S v : e) ok = ok && std::fabs(v) <= tol;
  return ok && dot(c0, cross(c1, c2)) > S(0);
}

}  // namespace ik6r
