#include "atan2_batch.hpp"

#include <cmath>

#ifdef IK6R_SOLVER_ATAN2F_POLY
#include "atan2f_poly.hpp"  // the firmware's single-precision FPU (firmware/target/CMakeLists.txt)
#endif

namespace ik6r::detail {

#ifdef IK6R_SOLVER_SLEEF
// In atan2_batch_sleef.cpp, compiled for AVX2 + FMA; used only where the CPU has both.
void atan2BatchSleefAvx2(const double* y, const double* x, double* out, int n) noexcept;
void atan2BatchSleefAvx2(const float* y, const float* x, float* out, int n) noexcept;
namespace {
const bool kHaveAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

void atan2Batch(const double* y, const double* x, double* out, int n) noexcept {
#ifdef IK6R_SOLVER_SLEEF
  if (kHaveAvx2) return atan2BatchSleefAvx2(y, x, out, n);
#endif
  for (int i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}

void atan2Batch(const float* y, const float* x, float* out, int n) noexcept {
#ifdef IK6R_SOLVER_SLEEF
  if (kHaveAvx2) return atan2BatchSleefAvx2(y, x, out, n);
#endif
#ifdef IK6R_SOLVER_ATAN2F_POLY
  for (int i = 0; i < n; ++i) out[i] = atan2fPoly(y[i], x[i]);
#else
  for (int i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
#endif
}

#ifdef IK6R_SOLVER_EXTENDED
void atan2Batch(const long double* y, const long double* x, long double* out, int n) noexcept {
  for (int i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}
#endif

const char* atan2BatchBackend() noexcept {
#ifdef IK6R_SOLVER_SLEEF
  if (kHaveAvx2) return "sleef-avx2";
#endif
  return "libm";
}

}  // namespace ik6r::detail
