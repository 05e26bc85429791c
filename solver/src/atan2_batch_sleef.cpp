// Built with -mavx2 -mfma; called only after a run-time check for both.
#include <immintrin.h>
#include <sleef.h>

namespace ik6r::detail {

void atan2BatchSleefAvx2(const double* y, const double* x, double* out, int n) noexcept {
  for (int i = 0; i < n; i += 4)
    _mm256_storeu_pd(out + i, Sleef_atan2d4_u10avx2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
}

void atan2BatchSleefAvx2(const float* y, const float* x, float* out, int n) noexcept {
  int i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i, Sleef_atan2f8_u10avx2(_mm256_loadu_ps(y + i), _mm256_loadu_ps(x + i)));
  for (; i < n; i += 4)
    _mm_storeu_ps(out + i, Sleef_atan2f4_u10avx2128(_mm_loadu_ps(y + i), _mm_loadu_ps(x + i)));
}

}  // namespace ik6r::detail
