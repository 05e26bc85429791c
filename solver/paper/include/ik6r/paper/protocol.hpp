#pragma once
// The paper's evaluation protocol (sections 6.1 and 6.6) without heap or I/O, shared by the
// host CLI (`ik6r paper-table`) and the Cortex-M7 firmware so their tables cannot drift
// (library ik6r::paper, solver/paper/; not part of the solver's algorithm or its install):
// N joint vectors uniform in [-pi, pi] from a seeded generator, limits ignored; FK; all 8
// IK solutions; the one nearest to the generating joints (eq. 49); its joint errors (eq. 65,
// 67) and its pose residual.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"

namespace ik6r::paper {

// splitmix64: tiny, fast and bit-identical on every platform.
class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed) noexcept : state_(seed) {}
  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi) with 53 random bits.
  constexpr double uniform(double lo, double hi) noexcept {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0));
  }

 private:
  std::uint64_t state_;
};

inline Joints<double> randomJoints(Rng& rng) noexcept {
  Joints<double> q{};
  for (double& v : q) v = rng.uniform(-kPi<double>, kPi<double>);
  return q;
}

// The tables run every variant, in the enum's order (ik6r/inverse.hpp owns the list).
using ::ik6r::kVariants;

// Section 6.6: singularity detection off (thresholds zero), limits and workspace checks off,
// the paper's equations as written. robust_wrist (on unless --strict-paper) takes phi6 from
// phi4 where |sin phi5| < 1e-3, which keeps the pose residual at rounding level there; the
// joint errors stay those of the equations (they are the problem's conditioning).
template <class S>
Options<S> protocolOptions(Variant v, bool robust_wrist = true) noexcept {
  Options<S> o;
  o.variant = v;
  o.shoulder_threshold = S(0);
  o.wrist_threshold = S(0);
  o.check_limits = false;
  o.fold_limit = false;
  o.robust_wrist = robust_wrist;
  return o;
}

template <class S>
struct Sample {
  S max_error = S(0);          // eq. 65
  S sum_error = S(0);          // sum over the 6 joints (for eq. 67)
  S position_residual = S(0);  // m, FK(chosen) vs the pose
  S rotation_residual = S(0);  // rad
  bool solved = false;         // an exact slot was found
  bool finite = true;          // no NaN or Inf anywhere in the chosen solution
};

template <class S>
Sample<S> evaluate(const BasicArm<S>& arm, const Joints<S>& q, const Options<S>& options) noexcept {
  Sample<S> r;
  const Pose<S> pose = forward(arm, q);
  const Solutions<S> all = inverse(arm, pose, q, options);
  const Nearest<S> best = nearestOf(all, q);
  r.solved = best.index >= 0 && best.status == Status::ok;
  for (int i = 0; i < 6; ++i) {
    const S v = best.solution.q[static_cast<std::size_t>(i)];
    if (!std::isfinite(v)) r.finite = false;
    const S e = std::fabs(wrapToPi(v - q[static_cast<std::size_t>(i)]));
    r.sum_error += e;
    r.max_error = std::max(r.max_error, e);
  }
  const PoseError<S> pe = poseError(forward(arm, best.solution.q), pose);
  r.position_residual = pe.position;
  r.rotation_residual = pe.rotation;
  return r;
}

// Running figures for one variant; the max errors go into a caller-owned buffer so the
// percentiles can be taken at the end.
template <class S>
struct Summary {
  S* max_errors = nullptr;
  std::size_t capacity = 0;
  std::size_t count = 0;
  double sum_error = 0;  // double even for float, so the mean is not the accumulator's error
  S worst_position = S(0);
  S worst_rotation = S(0);
  std::size_t unsolved = 0;
  std::size_t non_finite = 0;

  void add(const Sample<S>& s) noexcept {
    if (count < capacity) max_errors[count] = s.max_error;
    ++count;
    sum_error += static_cast<double>(s.sum_error);
    worst_position = std::max(worst_position, s.position_residual);
    worst_rotation = std::max(worst_rotation, s.rotation_residual);
    if (!s.solved) ++unsolved;
    if (!s.finite) ++non_finite;
  }
  double meanError() const noexcept { return count ? sum_error / (6.0 * static_cast<double>(count)) : 0.0; }
};

// Table 3's percentiles (0, 5, 25, 50, 75, 95, 99, 100), linear between order statistics
// (MATLAB's prctile). Sorts the buffer in place.
constexpr double kPercentiles[8] = {0, 5, 25, 50, 75, 95, 99, 100};
template <class S>
void percentiles(S* values, std::size_t n, double out[8]) noexcept {
  if (n == 0) {
    for (int i = 0; i < 8; ++i) out[i] = 0;
    return;
  }
  std::sort(values, values + n);
  for (int i = 0; i < 8; ++i) {
    const double pos = kPercentiles[i] / 100.0 * static_cast<double>(n - 1);
    const std::size_t lo = static_cast<std::size_t>(pos);
    const std::size_t hi = lo + 1 < n ? lo + 1 : lo;
    const double t = pos - static_cast<double>(lo);
    out[i] = static_cast<double>(values[lo]) * (1 - t) + static_cast<double>(values[hi]) * t;
  }
}

// The paper's PC figures for comparison: Table 3 (1e-16 rad) and Table 4 (1e-15 rad).
struct PaperFigures {
  double percentile[8];
  double mean;
};
inline const PaperFigures& paperPcFigures(Variant v) noexcept {
  static const PaperFigures f[6] = {
      {{0.0, 2.2, 4.4, 8.9, 17.8, 125.4, 770.5, 107642.8}, 2.86},
      {{0.0, 2.2, 4.4, 8.9, 17.8, 125.5, 770.5, 107642.8}, 2.86},
      {{0.0, 2.2, 4.4, 8.9, 17.8, 127.4, 783.3, 107642.8}, 2.93},
      {{0.0, 2.2, 4.4, 7.8, 13.3, 102.1, 532.8, 309219.3}, 3.16},
      {{0.0, 2.2, 4.4, 8.3, 13.3, 102.1, 532.8, 309219.3}, 3.16},
      {{0.0, 2.2, 4.4, 8.9, 15.5, 106.6, 537.3, 309219.3}, 3.24},
  };
  return f[static_cast<int>(v)];
}

// One printed block per variant, the same on host and target. `cost` is whatever the
// platform measures per IK call (host: ns; target: instructions) and `cost_unit` names it.
// Returns the number of characters written (snprintf semantics).
inline int formatVariant(char* buf, std::size_t size, const char* scalar, Variant v, const double pct[8],
                         double mean_error, double worst_position, double worst_rotation, std::size_t samples,
                         std::size_t unsolved, std::size_t non_finite, double cost, const char* cost_unit) noexcept {
  const PaperFigures& p = paperPcFigures(v);
  return std::snprintf(
      buf, size,
      "%-6s %-10s T3[1e-16 rad] %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %11.1f %13.1f\n"
      "%-6s %-10s paper PC      %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %11.1f %13.1f\n"
      "%-6s %-10s T4 mean %.3e rad (paper PC %.2e)  residual pos %.2e m rot %.2e rad  %.1f %s/call"
      "  samples %zu unsolved %zu nan %zu\n"
      "RESULT scalar=%s variant=%s samples=%zu mean=%.17g p0=%.17g p5=%.17g p25=%.17g p50=%.17g p75=%.17g"
      " p95=%.17g p99=%.17g p100=%.17g pos=%.17g rot=%.17g unsolved=%zu nan=%zu cost=%.6g unit=%s\n",
      scalar, to_string(v), pct[0] * 1e16, pct[1] * 1e16, pct[2] * 1e16, pct[3] * 1e16, pct[4] * 1e16,
      pct[5] * 1e16, pct[6] * 1e16, pct[7] * 1e16, scalar, to_string(v), p.percentile[0], p.percentile[1],
      p.percentile[2], p.percentile[3], p.percentile[4], p.percentile[5], p.percentile[6], p.percentile[7], scalar,
      to_string(v), mean_error, p.mean * 1e-15, worst_position, worst_rotation, cost, cost_unit, samples, unsolved,
      non_finite, scalar, to_string(v), samples, mean_error, pct[0], pct[1], pct[2], pct[3], pct[4], pct[5], pct[6],
      pct[7], worst_position, worst_rotation, unsolved, non_finite, cost, cost_unit);
}

inline int formatHeader(char* buf, std::size_t size, std::size_t samples, std::uint64_t seed) noexcept {
  return std::snprintf(buf, size,
                       "Paper protocol (sections 6.1, 6.6): %zu samples, seed %llu, joints uniform in [-pi, pi],"
                       " limits ignored, nearest of 8 by eq. 49\n"
                       "scalar variant     percentile:      0th       5th      25th      50th      75th      95th"
                       "        99th         100th\n",
                       samples, static_cast<unsigned long long>(seed));
}

}  // namespace ik6r::paper
