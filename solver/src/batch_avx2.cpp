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
  // The kernel's row interface (batch_kernel.hpp): 12 values a pose, 6 a seed, 10 words a slot,
  // 6 joints an arrays row.
  __attribute__((always_inline)) static void loadRows12(const double* const (&rows)[W], V (&o)[12]) noexcept {
    for (int part = 0; part < 3; ++part) {
      const double* r[W] = {rows[0] + 4 * part, rows[1] + 4 * part, rows[2] + 4 * part, rows[3] + 4 * part};
      V c[4];
      load4(r, c);
      for (int k = 0; k < 4; ++k) o[4 * part + k] = c[k];
    }
  }
  __attribute__((always_inline)) static void loadRows6(const double* const (&rows)[W], V (&o)[6]) noexcept {
    V c[4];
    load4(rows, c);
    for (int k = 0; k < 4; ++k) o[k] = c[k];
    const double* r[W] = {rows[0] + 4, rows[1] + 4, rows[2] + 4, rows[3] + 4};
    V c2[2];
    load2(r, c2);
    o[4] = c2[0];
    o[5] = c2[1];
  }
  template <bool kFull>
  __attribute__((always_inline)) static void storeSlot(V w0, V w1, V w2, V w3, V w4, V w5, V w6, V w7, V w8, V w9,
                                                       double* const (&rows)[W], int count) noexcept {
    double* const r4[W] = {rows[0] + 4, rows[1] + 4, rows[2] + 4, rows[3] + 4};
    double* const r8[W] = {rows[0] + 8, rows[1] + 8, rows[2] + 8, rows[3] + 8};
    store4<kFull>(w0, w1, w2, w3, rows, count);
    store4<kFull>(w4, w5, w6, w7, r4, count);
    store2<kFull>(w8, w9, r8, count);
  }
  template <bool kFull>
  __attribute__((always_inline)) static void storeRows6(const V (&q)[6], double* const (&rows)[W], int count) noexcept {
    double* const r4[W] = {rows[0] + 4, rows[1] + 4, rows[2] + 4, rows[3] + 4};
    store4<kFull>(q[0], q[1], q[2], q[3], rows, count);
    store2<kFull>(q[4], q[5], r4, count);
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
  // Rows to lanes and back, as for double: 8 x 8 and 8 x 4 transposes in registers.
  static constexpr bool kTransposes = true;
  __attribute__((always_inline)) static void transpose8(const __m256 (&r)[8], __m256 (&c)[8]) noexcept {
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xee);
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xee);
    const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xee);
    const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xee);
    c[0] = _mm256_permute2f128_ps(u0, u4, 0x20);
    c[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
    c[2] = _mm256_permute2f128_ps(u2, u6, 0x20);
    c[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
    c[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
    c[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
    c[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
    c[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
  }
  // Four values of each of 8 rows (a[l] = row l | row l + 4 by halves, l < 4) to 4 columns.
  __attribute__((always_inline)) static void transpose4x8(const __m256 (&a)[4], __m256 (&c)[4]) noexcept {
    const __m256 t0 = _mm256_unpacklo_ps(a[0], a[1]), t1 = _mm256_unpackhi_ps(a[0], a[1]);
    const __m256 t2 = _mm256_unpacklo_ps(a[2], a[3]), t3 = _mm256_unpackhi_ps(a[2], a[3]);
    c[0] = _mm256_shuffle_ps(t0, t2, 0x44);
    c[1] = _mm256_shuffle_ps(t0, t2, 0xee);
    c[2] = _mm256_shuffle_ps(t1, t3, 0x44);
    c[3] = _mm256_shuffle_ps(t1, t3, 0xee);
  }
  __attribute__((always_inline)) static void load4x8(const float* const (&rows)[W], int at, V* o) noexcept {
    __m256 a[4], c[4];
    for (int l = 0; l < 4; ++l) a[l] = _mm256_set_m128(_mm_loadu_ps(rows[l + 4] + at), _mm_loadu_ps(rows[l] + at));
    transpose4x8(a, c);
    for (int k = 0; k < 4; ++k) o[k] = (V)c[k];
  }
  __attribute__((always_inline)) static void loadRows12(const float* const (&rows)[W], V (&o)[12]) noexcept {
    __m256 r[8], c[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm256_loadu_ps(rows[l]);
    transpose8(r, c);
    for (int k = 0; k < 8; ++k) o[k] = (V)c[k];
    load4x8(rows, 8, o + 8);
  }
  __attribute__((always_inline)) static void loadRows6(const float* const (&rows)[W], V (&o)[6]) noexcept {
    load4x8(rows, 0, o);
    // Values 4 and 5 of each row: two 64-bit loads a 128-bit half.
    __m128 h[4];
    for (int k = 0; k < 4; ++k) {
      const __m128d lo = _mm_load_sd(reinterpret_cast<const double*>(rows[2 * k] + 4));
      h[k] = _mm_castpd_ps(_mm_loadh_pd(lo, reinterpret_cast<const double*>(rows[2 * k + 1] + 4)));  // r(2k) 4 5, r(2k+1) 4 5
    }
    const __m128 c4a = _mm_shuffle_ps(h[0], h[1], 0x88), c5a = _mm_shuffle_ps(h[0], h[1], 0xdd);  // lanes 0..3
    const __m128 c4b = _mm_shuffle_ps(h[2], h[3], 0x88), c5b = _mm_shuffle_ps(h[2], h[3], 0xdd);  // lanes 4..7
    o[4] = (V)_mm256_set_m128(c4b, c4a);
    o[5] = (V)_mm256_set_m128(c5b, c5a);
  }
  // 4 columns to rows of 4 (the first `count` lanes; kFull: all).
  template <bool kFull>
  __attribute__((always_inline)) static void store4x8(V c0, V c1, V c2, V c3, float* const (&rows)[W], int at, int count) noexcept {
    const __m256 a[4] = {(__m256)c0, (__m256)c1, (__m256)c2, (__m256)c3};
    __m256 r[4];
    transpose4x8(a, r);  // the same shuffle turns 4 columns into rows l | l + 4
    for (int l = 0; l < 4; ++l) {
      if (kFull || l < count) _mm_storeu_ps(rows[l] + at, _mm256_castps256_ps128(r[l]));
      if (kFull || l + 4 < count) _mm_storeu_ps(rows[l + 4] + at, _mm256_extractf128_ps(r[l], 1));
    }
  }
  // A slot of 11 words; the 4-float store of words 8..10 writes a 12th, which the caller
  // writes over afterwards (the next slot's first joint, or the Solutions' status).
  template <bool kFull>
  __attribute__((always_inline)) static void storeSlot(const V (&w)[11], float* const (&rows)[W], int count) noexcept {
    const __m256 r[8] = {(__m256)w[0], (__m256)w[1], (__m256)w[2], (__m256)w[3],
                         (__m256)w[4], (__m256)w[5], (__m256)w[6], (__m256)w[7]};
    __m256 c[8];
    transpose8(r, c);
    for (int l = 0; l < W; ++l)
      if (kFull || l < count) _mm256_storeu_ps(rows[l], c[l]);
    store4x8<kFull>(w[8], w[9], w[10], w[10], rows, 8, count);
  }
  template <bool kFull>
  __attribute__((always_inline)) static void storeRows6(const V (&q)[6], float* const (&rows)[W], int count) noexcept {
    const __m256 r[8] = {(__m256)q[0], (__m256)q[1], (__m256)q[2], (__m256)q[3], (__m256)q[4], (__m256)q[5], (__m256)q[5], (__m256)q[5]};
    __m256 c[8];
    transpose8(r, c);
    for (int l = 0; l < W; ++l) {
      if (!kFull && l >= count) continue;
      _mm_storeu_ps(rows[l], _mm256_castps256_ps128(c[l]));
      _mm_storel_pi(reinterpret_cast<__m64*>(rows[l] + 4), _mm256_extractf128_ps(c[l], 1));
    }
  }
};

}  // namespace
}  // namespace ik6r::detail::IK6R_BATCH_NS

#include "batch_kernel.hpp"

namespace ik6r::detail {

std::size_t batchAvx2(const BatchJob<double>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }
std::size_t batchAvx2(const BatchJob<float>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }

}  // namespace ik6r::detail
