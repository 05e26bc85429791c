// The batch kernel for AVX-512F (+DQ): 8 double or 16 float lanes. Compiled with -mavx512f
// -mavx512dq -ffp-contract=off: no fused multiply-add, the single call's rounding. The atan2 is
// SLEEF's AVX-512F kernel of the same algorithm and accuracy as the single call's AVX2 one
// (the same source, both with FMA, element by element); tests/solver/test_batch.cpp compares
// the two kernels directly and this path against the single call wherever the CPU has it.
// Without SLEEF, libm's atan2 lane by lane, as the single call's.
// GCC 12 warns of _mm512_undefined_pd() inside its own intrinsics (a false positive).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#ifdef IK6R_SOLVER_SLEEF
#include <sleef.h>
#endif

#include <cmath>

#include "batch_internal.hpp"

#define IK6R_BATCH_NS avx512

namespace ik6r::detail::IK6R_BATCH_NS {
namespace {

template <class S>
struct Isa;

template <>
struct Isa<double> {
  static constexpr int W = 8;
  typedef double V __attribute__((vector_size(64)));
  using M = decltype(V{} < V{});
  __attribute__((always_inline)) static V sqrt(V v) noexcept { return (V)_mm512_sqrt_pd((__m512d)v); }
  __attribute__((always_inline)) static V atan2(V y, V x) noexcept {
#ifdef IK6R_SOLVER_SLEEF
    return (V)Sleef_atan2d8_u35avx512f((__m512d)y, (__m512d)x);
#else
    V r;
    for (int k = 0; k < W; ++k) r[k] = std::atan2(y[k], x[k]);
    return r;
#endif
  }
  __attribute__((always_inline)) static unsigned bits(M m) noexcept {
    return static_cast<unsigned>(_mm512_movepi64_mask((__m512i)m));
  }
  static constexpr bool kTransposes = false;
};

template <>
struct Isa<float> {
  static constexpr int W = 16;
  typedef float V __attribute__((vector_size(64)));
  using M = decltype(V{} < V{});
  __attribute__((always_inline)) static V sqrt(V v) noexcept { return (V)_mm512_sqrt_ps((__m512)v); }
  __attribute__((always_inline)) static V atan2(V y, V x) noexcept {
#ifdef IK6R_SOLVER_SLEEF
    return (V)Sleef_atan2f16_u35avx512f((__m512)y, (__m512)x);
#else
    V r;
    for (int k = 0; k < W; ++k) r[k] = std::atan2(y[k], x[k]);
    return r;
#endif
  }
  __attribute__((always_inline)) static unsigned bits(M m) noexcept {
    return static_cast<unsigned>(_mm512_movepi32_mask((__m512i)m));
  }
  static constexpr bool kTransposes = false;
};

}  // namespace
}  // namespace ik6r::detail::IK6R_BATCH_NS

#include "batch_kernel.hpp"

namespace ik6r::detail {

std::size_t batchAvx512(const BatchJob<double>& job, std::uint16_t* fallback) noexcept { return avx512::run(job, fallback); }
std::size_t batchAvx512(const BatchJob<float>& job, std::uint16_t* fallback) noexcept { return avx512::run(job, fallback); }

}  // namespace ik6r::detail
