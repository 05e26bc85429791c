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
};

}  // namespace
}  // namespace ik6r::detail::IK6R_BATCH_NS

#include "batch_kernel.hpp"

namespace ik6r::detail {

std::size_t batchAvx2(const BatchJob<double>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }
std::size_t batchAvx2(const BatchJob<float>& job, std::uint16_t* fallback) noexcept { return avx2::run(job, fallback); }

}  // namespace ik6r::detail
