#pragma once
// atan2 over a small batch. The solver gathers every atan2 of a subgroup first and evaluates
// them together: on the host that is a few 4-wide SIMD calls (SLEEF, atan2_batch_sleef.cpp),
// on a microcontroller a plain loop over exactly n lanes (a padded lane would cost a whole
// atan2 there). `out` may alias `y`.
namespace ik6r::detail {

void atan2Batch(const double* y, const double* x, double* out, int n) noexcept;
void atan2Batch(const float* y, const float* x, float* out, int n) noexcept;
#ifdef IK6R_SOLVER_EXTENDED
void atan2Batch(const long double* y, const long double* x, long double* out, int n) noexcept;
#endif
// Which implementation atan2Batch(double) uses on this machine ("sleef-avx2" or "libm").
const char* atan2BatchBackend() noexcept;

}  // namespace ik6r::detail
