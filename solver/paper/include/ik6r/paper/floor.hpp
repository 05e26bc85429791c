#pragma once
// The floor under a tail of Table 3: the protocol's poses, computed in S, solved in a wider
// type W (x87 long double for double, double for float) and nearest to the same joints. What
// this still misses no solver in S can recover: it is the conditioning of the pose after its
// rounding, not the solver's. Host only: ik6r::solver's host build instantiates the solver in
// long double for it (solver/CMakeLists.txt); the firmware never does.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "ik6r/paper/protocol.hpp"

namespace ik6r::paper {

struct Floor {
  std::size_t samples = 0;
  double mean_error = 0;     // eq. 67
  double percentile[8]{};    // of the max errors (eq. 65), at kPercentiles
};

// n samples from `seed` as the protocol draws them; `max_errors` is the caller's buffer of n
// entries (sorted in place). robust_wrist as in protocolOptions.
template <class S, class W>
Floor roundingFloor(const BasicArm<double>& arm, std::size_t n, std::uint64_t seed, bool robust_wrist,
                    double* max_errors) noexcept {
  const BasicArm<S> arm_s = arm.template cast<S>();
  const BasicArm<W> arm_w = arm.template cast<W>();
  Options<W> opt = protocolOptions<W>(Variant::explicit_2, robust_wrist);
  // The poses are only as exact as S: a stretched or folded arm may land outside by S's rounding.
  opt.reach_tolerance = static_cast<W>(protocolOptions<S>(Variant::explicit_2, robust_wrist).reach_tolerance);
  double sum = 0;
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> q = randomJoints(rng);
    Joints<S> qs{};
    Joints<W> qw{};
    for (std::size_t k = 0; k < 6; ++k) {
      qs[k] = static_cast<S>(q[k]);
      qw[k] = static_cast<W>(qs[k]);
    }
    const Pose<W> pose = forward(arm_s, qs).template cast<W>();
    const Nearest<W> best = nearestOf(inverse(arm_w, pose, qw, opt), qw);
    double worst = 0;
    for (std::size_t k = 0; k < 6; ++k) {
      const double e = static_cast<double>(std::fabs(wrapToPi(best.solution.q[k] - qw[k])));
      sum += e;
      worst = std::max(worst, e);
    }
    max_errors[i] = worst;
  }
  Floor f;
  f.samples = n;
  f.mean_error = n ? sum / (6.0 * static_cast<double>(n)) : 0.0;
  percentiles(max_errors, n, f.percentile);
  return f;
}

// The FLOOR line, snprintf semantics as formatVariant.
inline int formatFloor(char* buf, std::size_t size, const char* scalar, const char* wide, const Floor& f) noexcept {
  return std::snprintf(buf, size,
                       "FLOOR scalar=%s solved_in=%s variant=explicit-2 samples=%zu mean=%.3e p50=%.3e p99=%.3e"
                       " p100=%.3e  (the %s poses solved in %s: the part of the error that is the pose's rounding)\n",
                       scalar, wide, f.samples, f.mean_error, f.percentile[3], f.percentile[6], f.percentile[7], scalar,
                       wide);
}

}  // namespace ik6r::paper
