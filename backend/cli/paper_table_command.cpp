// ik6r paper-table: the paper's protocol (sections 6.1 and 6.6), its Tables 3 and 4 for every
// variant in double and float, and with --floor the same poses solved in a wider type.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "args.hpp"
#include "ik6r/batch.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/paper_protocol.hpp"

namespace ik6r::cli {

namespace {

constexpr std::size_t kPaperChunk = 1024;

template <class S>
void paperRun(const ArmDescription& d, std::size_t n, std::uint64_t seed, const char* scalar, bool strict) {
  const BasicArm<S> arm = d.arm.template cast<S>();
  std::vector<Joints<S>> joints(n);
  std::vector<Pose<S>> poses(n);
  paper::Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    for (std::size_t k = 0; k < 6; ++k) joints[i][k] = static_cast<S>(q[k]);
    poses[i] = forward(arm, joints[i]);
  }
  std::vector<S> max_errors(n);
  char buf[2048];
  for (Variant v : paper::kVariants) {
    const Options<S> opt = paper::protocolOptions<S>(v, !strict);
    paper::Summary<S> s;
    s.max_errors = max_errors.data();
    s.capacity = n;
    for (std::size_t i = 0; i < n; ++i) s.add(paper::evaluate(arm, joints[i], opt));
    // Time IK + selection alone, as the paper's Table 4 does: all 8 slots through the batch API
    // (the single call's bits, ik6r/batch.hpp), in chunks, on one core, then eq. 49's pick.
    volatile S sink = S(0);
    std::vector<Solutions<S>> all(kPaperChunk);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; i += kPaperChunk) {
      const std::size_t m = n - i < kPaperChunk ? n - i : kPaperChunk;
      inverseBatch(arm, poses.data() + i, joints.data() + i, m, all.data(), opt);
      for (std::size_t k = 0; k < m; ++k) sink = sink + nearestOf(all[k], joints[i + k]).solution.q[0];
    }
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(n);
    double pct[8];
    paper::percentiles(max_errors.data(), n, pct);
    paper::formatVariant(buf, sizeof buf, scalar, v, pct, s.meanError(), static_cast<double>(s.worst_position),
                         static_cast<double>(s.worst_rotation), s.count, s.unsolved, s.non_finite, ns, "ns");
    std::fputs(buf, stdout);
  }
}

// The floor under a tail: the same S poses solved in the wider type W (x87 long double for
// double, double for float), nearest to the same joints. What this still misses, no solver in S
// can recover: it is the conditioning of the pose after its rounding, not the solver's.
template <class S, class W>
void paperFloor(const ArmDescription& d, std::size_t n, std::uint64_t seed, const char* scalar, const char* wide,
                bool strict) {
  const BasicArm<S> arm = d.arm.template cast<S>();
  const BasicArm<W> wide_arm = d.arm.template cast<W>();
  Options<W> opt = paper::protocolOptions<W>(Variant::explicit_2, !strict);
  // The poses are only as exact as S: a stretched or folded arm may land outside by S's rounding.
  opt.reach_tolerance = static_cast<W>(paper::protocolOptions<S>(Variant::explicit_2, !strict).reach_tolerance);
  std::vector<double> max_errors(n);
  double sum = 0;
  paper::Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    Joints<S> qs{};
    Joints<W> qw{};
    for (std::size_t k = 0; k < 6; ++k) {
      qs[k] = static_cast<S>(q[k]);
      qw[k] = static_cast<W>(qs[k]);
    }
    const Pose<W> pose = forward(arm, qs).template cast<W>();
    const Nearest<W> best = nearestOf(inverse(wide_arm, pose, qw, opt), qw);
    double worst = 0;
    for (std::size_t k = 0; k < 6; ++k) {
      const double e = static_cast<double>(std::fabs(wrapToPi(best.solution.q[k] - qw[k])));
      sum += e;
      worst = std::max(worst, e);
    }
    max_errors[i] = worst;
  }
  double pct[8];
  paper::percentiles(max_errors.data(), n, pct);
  std::printf("FLOOR scalar=%s solved_in=%s variant=explicit-2 samples=%zu mean=%.3e p50=%.3e p99=%.3e p100=%.3e"
              "  (the %s poses solved in %s: the part of the error that is the pose's rounding)\n",
              scalar, wide, n, sum / (6.0 * static_cast<double>(n)), pct[3], pct[6], pct[7], scalar, wide);
}

}  // namespace

int runPaperTable(int argc, char** argv) {
  return guarded("paper-table", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    std::size_t n = 100000;
    std::uint64_t seed = 1;
    if (auto v = args.value("--samples")) {
      const double x = parseNumber(*v, "--samples");
      if (x < 1 || x > 1e8 || x != std::floor(x)) throw UsageError("--samples: must be an integer 1..1e8");
      n = static_cast<std::size_t>(x);
    }
    if (auto v = args.value("--seed")) {
      const double x = parseNumber(*v, "--seed");
      if (x < 0 || x != std::floor(x) || x > 9e15) throw UsageError("--seed: must be a non-negative integer");
      seed = static_cast<std::uint64_t>(x);
    }
    const bool only_double = args.flag("--double-only");
    const bool strict = args.flag("--strict-paper");
    const bool floor = args.flag("--floor");
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    char buf[512];
    paper::formatHeader(buf, sizeof buf, n, seed);
    std::fputs(buf, stdout);
    paperRun<double>(d, n, seed, "double", strict);
    if (floor) paperFloor<double, long double>(d, n, seed, "double", "long-double", strict);
    if (!only_double) {
      paperRun<float>(d, n, seed, "float", strict);
      if (floor) paperFloor<float, double>(d, n, seed, "float", "double", strict);
    }
    return kExitOk;
  });
}

}  // namespace ik6r::cli
