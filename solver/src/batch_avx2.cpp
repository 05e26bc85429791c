// The batch kernel for AVX2: 4 double or 8 float lanes, one 256-bit register each. Compiled
// with -mavx2 and without -mfma (nor contraction): the single call's rounding, operation for
// operation. The atan2 is the single call's on an AVX2 + FMA machine (SLEEF's AVX2 kernels,
// atan2_batch_sleef.cpp); without SLEEF, libm's, lane by lane, as there.
#include <immintrin.h>
#ifdef IK6R_SOLVER_SLEEF
#include <sleef.h>
#endif

#include <cmath>

#include "batch_internal.hpp"

#define IK6R_BATCH_NS avx2

namespace ik6r::detail::IK6R_BATCH_NS {
namespace {

template <class S>
struct Isa;

template <>
struct Isa<double> {
  static constexpr int W = 4;
  typedef double V __attribute__((vector_size(32)));
  using M = decltype(V{} < V{});
  __attribute__((always_inline)) static V sqrt(V v) noexcept { return (V)_mm256_sqrt_pd((__m256d)v); }
  __attribute__((always_inline)) static V atan2(V y, V x) noexcept {
#ifdef IK6R_SOLVER_SLEEF
    return (V)Sleef_atan2d4_u35avx2((__m256d)y, (__m256d)x);
#else
    V r;
    for (int k = 0; k < W; ++k) r[k] = std::atan2(y[k], x[k]);
    return r;
#endif
  }
  __attribute__((always_inline)) static unsigned bits(M m) noexcept {
    return static_cast<unsigned>(_mm256_movemask_pd((__m256d)m));
  }
  // Rows (one pose's consecutive values per lane) to columns (one value across the lanes) and
  // back: 4 x 4 and 2 x 4 transposes in registers, instead of one load and store a value.
  static constexpr bool kTransposes = true;
  __attribute__((always_inline)) static void transpose4(__m256d r0, __m256d r1, __m256d r2, __m256d r3, V (&o)[4]) noexcept {
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    o[0] = (V)_mm256_permute2f128_pd(t0, t2, 0x20);
    o[1] = (V)_mm256_permute2f128_pd(t1, t3, 0x20);
    o[2] = (V)_mm256_permute2f128_pd(t0, t2, 0x31);
    o[3] = (V)_mm256_permute2f128_pd(t1, t3, 0x31);
  }
  // o[c][l] = rows[l][c], c < 4 (load4) or c < 2 (load2).
  __attribute__((always_inline)) static void load4(const double* const (&rows)[W], V (&o)[4]) noexcept {
    transpose4(_mm256_loadu_pd(rows[0]), _mm256_loadu_pd(rows[1]), _mm256_loadu_pd(rows[2]), _mm256_loadu_pd(rows[3]), o);
  }
  __attribute__((always_inline)) static void load2(const double* const (&rows)[W], V (&o)[2]) noexcept {
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rows[0])), _mm_loadu_pd(rows[2]), 1);
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rows[1])), _mm_loadu_pd(rows[3]), 1);
    o[0] = (V)_mm256_unpacklo_pd(a, b);
    o[1] = (V)_mm256_unpackhi_pd(a, b);
  }
  // rows[l][c] = in[c][l] for the first `count` lanes (kFull: all of them, no tests).
  template <bool kFull>
  __attribute__((always_inline)) static void store4(V c0, V c1, V c2, V c3, double* const (&rows)[W], int count) noexcept {
    V r[4];
    transpose4((__m256d)c0, (__m256d)c1, (__m256d)c2, (__m256d)c3, r);
    for (int l = 0; l < W; ++l)
      if (kFull || l < count) _mm256_storeu_pd(rows[l], (__m256d)r[l]);
  }
  template <bool kFull>
  __attribute__((always_inline)) static void store2(V c0, V c1, double* const (&rows)[W], int count) noexcept {
    const __m256d lo = _mm256_unpacklo_pd((__m256d)c0, (__m256d)c1), hi = _mm256_unpackhi_pd((__m256d)c0, (__m256d)c1);
    _mm_storeu_pd(rows[0], _mm256_castpd256_pd128(lo));
    if (kFull || count > 1) _mm_storeu_pd(rows[1], _mm256_castpd256_pd128(hi));
    if (kFull || count > 2) _mm_storeu_pd(rows[2], _mm256_extractf128_pd(lo, 1));
    if (kFull || count > 3) _mm_storeu_pd(rows[3], _mm256_extractf128_pd(hi, 1));
  }
};

template <>
struct Isa<float> {
  static constexpr int W = 8;
  typedef float V __attribute__((vector_size(32)));
  using M = decltype(V{} < V{});
  __attribute__((always_inline)) static V sqrt(V v) noexcept { return (V)_mm256_sqrt_ps((__m256)v); }
  __attribute__((always_inline)) static V atan2(V y, V x) noexcept {
#ifdef IK6R_SOLVER_SLEEF
    return (V)Sleef_atan2f8_u35avx2((__m256)y, (__m256)x);
#else
    V r;
    for (int k = 0; k < W; ++k) r[k] = std::atan2(y[k], x[k]);
    return r;
#endif
  }
  __attribute__((always_inline)) static unsigned bits(M m) noexcept {
    return static_cast<unsigned>(_mm256_movemask_ps((__m256)m));
  }
  static constexpr bool kTransposes = false;
};

}  // namespace
}  // namespace ik6r::detail::IK6R_BATCH_NS

#include "batch_kernel.hpp"

namespace ik6r::detail {

std::size_t batchAvx2(const BatchJob<double>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }
std::size_t batchAvx2(const BatchJob<float>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }

}  // namespace ik6r::detail
