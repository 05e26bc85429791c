#pragma once
// Single-precision atan2 for a microcontroller's FPU: the C library's atan2f calls atanf and
// takes about 100 instructions on the Cortex-M7; this one about 35. Octant reduction, then
// atan(t) = pi/4 + atan((t - 1)/(t + 1)) above tan(pi/8), so that the one division leaves
// |t| <= tan(pi/8), where atan(t) = t + t z p(z), z = t^2, with p of degree 4 (a Chebyshev fit,
// relative error 3e-9: far below float rounding). Error within 2.5 ulp of the result; zeros,
// infinities and NaN go to the library. Only the firmware build uses it (atan2_batch.cpp,
// IK6R_SOLVER_ATAN2F_POLY); the host keeps its own atan2f.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace ik6r::detail {

inline float atan2fPoly(float y, float x) noexcept {
  const float ax = std::fabs(x), ay = std::fabs(y);
  // Both zero, an infinity or a NaN (tested on the bits of |x| + |y|: one comparison).
  const float sum = ax + ay;
  std::uint32_t bits;
  std::memcpy(&bits, &sum, sizeof bits);
  if (bits - 1u >= 0x7f7fffffu) return std::atan2(y, x);
  const float a = std::fmax(ax, ay), b = std::fmin(ax, ay);  // VMAXNM, VMINNM on the M7
  // Selects, not branches: one copy of the polynomial (code size), and no unpredictable jumps.
  const bool above = b > 0.414213562f * a;  // above tan(pi/8): atan(b/a) = pi/4 + atan((b-a)/(b+a))
  const float t = (b - (above ? a : 0.0f)) / (a + (above ? b : 0.0f));  // - 0 and + 0 are exact
  const float z = t * t;
  const float p = (((-0.0645192821f * z + 0.107437315f) * z - 0.142639556f) * z + 0.199995405f) * z - 0.333333318f;
  float r = (t + t * (z * p)) + (above ? 0.785398163f : 0.0f);  // + pi/4
  if (ay > ax) r = 1.57079633f - r;          // pi/2
  if (std::signbit(x)) r = 3.14159265f - r;  // pi
  return std::signbit(y) ? -r : r;           // r >= 0: copysign(r, y)
}

}  // namespace ik6r::detail
