// Built with -mavx2 -mfma; called only after a run-time check for both.
#include <immintrin.h>
#include <sleef.h>

namespace ik6r::detail {

// Double uses SLEEF's 3.5-ulp kernel: here it has twice the throughput of the 1-ulp one (7.9 vs
// 18 ns per 4 lanes, independent calls), and the paper protocol cannot tell them apart (10^5
// samples, explicit-2: p99 3.9e-14 with both, median 4.4e-16 vs 5.6e-16, pose residual 1.1e-15
// vs 1.0e-15 m), since the joint error is set by the conditioning of the pose, not by the last
// ulp of an atan2. The same holds for float: its 3.5-ulp kernels take the float IK from 157 to
// 124 ns, and the float means of 10^5 samples (seeds 1, 42, 2024) move by at most 0.2 %
// (8.677e-7 -> 8.689e-7 at seed 2024); max and p99 are unchanged.
// A last partial vector is loaded under a mask and padded with atan2(0, 1), which costs
// nothing here.
void atan2BatchSleefAvx2(const double* y, const double* x, double* out, int n) noexcept {
  int i = 0;
  for (; i + 4 <= n; i += 4)
    _mm256_storeu_pd(out + i, Sleef_atan2d4_u35avx2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
  const int left = n - i;
  if (left == 0) return;
  const __m256i mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(left), _mm256_set_epi64x(3, 2, 1, 0));
  const __m256d yy = _mm256_maskload_pd(y + i, mask);  // masked lanes read as 0
  const __m256d xx = _mm256_blendv_pd(_mm256_set1_pd(1.0), _mm256_maskload_pd(x + i, mask), _mm256_castsi256_pd(mask));
  _mm256_maskstore_pd(out + i, mask, Sleef_atan2d4_u35avx2(yy, xx));
}

void atan2BatchSleefAvx2(const float* y, const float* x, float* out, int n) noexcept {
  int i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i, Sleef_atan2f8_u35avx2(_mm256_loadu_ps(y + i), _mm256_loadu_ps(x + i)));
  for (; i + 4 <= n; i += 4)
    _mm_storeu_ps(out + i, Sleef_atan2f4_u35avx2128(_mm_loadu_ps(y + i), _mm_loadu_ps(x + i)));
  if (i == n) return;
  alignas(16) float ty[4] = {0, 0, 0, 0}, tx[4] = {1, 1, 1, 1};
  for (int k = 0; i + k < n; ++k) {
    ty[k] = y[i + k];
    tx[k] = x[i + k];
  }
  _mm_store_ps(ty, Sleef_atan2f4_u35avx2128(_mm_load_ps(ty), _mm_load_ps(tx)));
  for (int k = 0; i + k < n; ++k) out[i + k] = ty[k];
}

}  // namespace ik6r::detail
