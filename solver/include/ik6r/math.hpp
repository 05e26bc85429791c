#pragma once
// Small fixed-size linear algebra for the solver: no heap, no exceptions, constexpr where it
// helps. Row-major 3x3 matrices, because the paper writes its equations on matrix entries.
#include <array>
#include <cmath>
#include <cstdint>

namespace ik6r {

template <class S>
inline constexpr S kPi = S(3.141592653589793238462643383279502884L);

template <class S>
using Joints = std::array<S, 6>;

template <class S>
struct Vec3 {
  S x{}, y{}, z{};
};

template <class S>
struct Mat3 {
  S m[3][3]{};  // m[row][col]

  static constexpr Mat3 identity() noexcept { return Mat3{{{S(1), S(0), S(0)}, {S(0), S(1), S(0)}, {S(0), S(0), S(1)}}}; }
  constexpr S operator()(int r, int c) const noexcept { return m[r][c]; }
  constexpr Vec3<S> col(int c) const noexcept { return {m[0][c], m[1][c], m[2][c]}; }
};

template <class S>
constexpr Vec3<S> operator+(Vec3<S> a, Vec3<S> b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class S>
constexpr Vec3<S> operator-(Vec3<S> a, Vec3<S> b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class S>
constexpr Vec3<S> operator*(S s, Vec3<S> a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
template <class S>
constexpr S dot(Vec3<S> a, Vec3<S> b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class S>
constexpr Vec3<S> cross(Vec3<S> a, Vec3<S> b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class S>
constexpr Mat3<S> operator*(const Mat3<S>& a, const Mat3<S>& b) noexcept {
  Mat3<S> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}
template <class S>
constexpr Vec3<S> operator*(const Mat3<S>& a, Vec3<S> v) noexcept {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
template <class S>
constexpr Mat3<S> transpose(const Mat3<S>& a) noexcept {
  Mat3<S> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  return r;
}

// Elementary rotations (right-handed, active).
template <class S>
inline Mat3<S> rotX(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  return Mat3<S>{{{S(1), S(0), S(0)}, {S(0), c, -s}, {S(0), s, c}}};
}
template <class S>
inline Mat3<S> rotY(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  return Mat3<S>{{{c, S(0), s}, {S(0), S(1), S(0)}, {-s, S(0), c}}};
}
template <class S>
inline Mat3<S> rotZ(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  return Mat3<S>{{{c, -s, S(0)}, {s, c, S(0)}, {S(0), S(0), S(1)}}};
}

// Paper eq. 50: multiturn angle -> single turn range given by the included angle `in`
// and the excluded angle `ex` (in = pi, ex = -pi gives (-pi, pi]).
template <class S>
inline S wrap(S phi, S in, S ex) noexcept {
  const S span = ex - in;
  return phi - std::floor((phi - in) / span) * span;
}
// Paper eq. 51: single turn angle -> the multiturn angle nearest to `ref`.
template <class S>
inline S unwrap(S wrapped, S ref, S in, S ex) noexcept {
  return ref + wrap(wrapped - ref, in, ex);
}
// The common case: (-pi, pi].
template <class S>
inline S wrapToPi(S phi) noexcept {
  return wrap(phi, kPi<S>, -kPi<S>);
}
// Multiturn angle equal to `wrapped` (mod 2 pi) that is nearest to `ref`.
template <class S>
inline S unwrapNear(S wrapped, S ref) noexcept {
  return unwrap(wrapped, ref, kPi<S>, -kPi<S>);
}

}  // namespace ik6r
