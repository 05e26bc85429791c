#pragma once
// The paper's protocol as one table run, shared by the Cortex-M7 firmware and its host twin
// (firmware/host/) so the two run exactly the same steps: the same joint vectors (generated
// in double, rounded to the scalar), the same evaluation, percentiles and formatting from
// ik6r/paper/protocol.hpp (ik6r::paper). Neither allocates; the caller owns the scratch buffer.
#include <cstddef>
#include <cstdint>

#include "ik6r/paper/protocol.hpp"

namespace ik6r::firmware {

template <class S>
constexpr const char* scalarName() noexcept;
template <>
constexpr const char* scalarName<float>() noexcept { return "float"; }
template <>
constexpr const char* scalarName<double>() noexcept { return "double"; }

// The paths the tables print: float, double (the plain solve: libgcc soft-float and the C
// library's atan2/sqrt on a single-precision FPU) and dbl-sp (double through the path for a
// single-precision FPU, Options<double>::sp_fpu, ik6r/sp_fpu.hpp).
struct Path {
  const char* label;
  bool sp_fpu;
};
template <class S>
constexpr Path plainPath() noexcept {
  return Path{scalarName<S>(), false};
}
constexpr Path kSpFpuPath{"dbl-sp", true};

template <class S>
Options<S> pathOptions(Variant variant, const Path& path) noexcept {
  Options<S> o = paper::protocolOptions<S>(variant);
  o.sp_fpu = path.sp_fpu;
  return o;
}

template <class S>
Joints<S> toScalar(const Joints<double>& q) noexcept {
  Joints<S> r{};
  for (std::size_t i = 0; i < 6; ++i) r[i] = static_cast<S>(q[i]);
  return r;
}

struct VariantFigures {
  double percentile[8];
  double mean_error;
  double worst_position;
  double worst_rotation;
  std::size_t samples;
  std::size_t unsolved;
  std::size_t non_finite;
};

// `max_errors` must hold `samples` values.
template <class S>
VariantFigures runVariant(Variant variant, std::size_t samples, std::uint64_t seed, S* max_errors,
                          const Path& path = plainPath<S>()) noexcept {
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = pathOptions<S>(variant, path);
  paper::Rng rng(seed);
  paper::Summary<S> summary;
  summary.max_errors = max_errors;
  summary.capacity = samples;
  for (std::size_t j = 0; j < samples; ++j) summary.add(paper::evaluate(arm, toScalar<S>(paper::randomJoints(rng)), options));
  VariantFigures f{};
  paper::percentiles(max_errors, summary.count, f.percentile);
  f.mean_error = summary.meanError();
  f.worst_position = static_cast<double>(summary.worst_position);
  f.worst_rotation = static_cast<double>(summary.worst_rotation);
  f.samples = summary.count;
  f.unsolved = summary.unsolved;
  f.non_finite = summary.non_finite;
  return f;
}

// Prints the header and one block per variant for S. `write(const char*)` prints a line;
// `cost(variant)` is the platform's per-call figure in `cost_unit`.
template <class S, class Write, class Cost>
void writeTables(Write& write, Cost& cost, const char* cost_unit, std::size_t samples, std::uint64_t seed,
                 S* max_errors, const Path& path = plainPath<S>()) noexcept {
  char line[1024];
  for (const Variant v : paper::kVariants) {
    const VariantFigures f = runVariant<S>(v, samples, seed, max_errors, path);
    paper::formatVariant(line, sizeof line, path.label, v, f.percentile, f.mean_error, f.worst_position,
                         f.worst_rotation, f.samples, f.unsolved, f.non_finite, cost(v), cost_unit);
    write(line);
  }
}

// One line per sample with the chosen solution (the nearest of the 8 to the generating
// joints, as paper::evaluate picks it), printed with 17 significant digits so target and host
// can be compared joint by joint, not only through their error statistics.
template <class S, class Write>
void writeSolutions(Write& write, Variant variant, std::size_t samples, std::uint64_t seed,
                    const Path& path = plainPath<S>()) noexcept {
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = pathOptions<S>(variant, path);
  paper::Rng rng(seed);
  char line[320];
  for (std::size_t j = 0; j < samples; ++j) {
    const Joints<S> q = toScalar<S>(paper::randomJoints(rng));
    const Nearest<S> best = nearestOf(inverse(arm, forward(arm, q), q, options), q);
    const Joints<S>& r = best.solution.q;
    std::snprintf(line, sizeof line, "SOLUTION scalar=%s variant=%s sample=%zu index=%d q=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  path.label, to_string(variant), j, best.index, static_cast<double>(r[0]),
                  static_cast<double>(r[1]), static_cast<double>(r[2]), static_cast<double>(r[3]),
                  static_cast<double>(r[4]), static_cast<double>(r[5]));
    write(line);
  }
}

}  // namespace ik6r::firmware
