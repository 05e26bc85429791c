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
#include "ik6r/paper/floor.hpp"
#include "ik6r/paper/protocol.hpp"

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

// The floor under the double or float tail (ik6r/paper/floor.hpp).
template <class S, class W>
void paperFloor(const ArmDescription& d, std::size_t n, std::uint64_t seed, const char* scalar, const char* wide,
                bool strict) {
  std::vector<double> max_errors(n);
  const paper::Floor f = paper::roundingFloor<S, W>(d.arm, n, seed, !strict, max_errors.data());
  char buf[512];
  paper::formatFloor(buf, sizeof buf, scalar, wide, f);
  std::fputs(buf, stdout);
}

}  // namespace

Result<int> runPaperTable(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  std::size_t n = 100000;
  std::uint64_t seed = 1;
  const auto samples = integerValue(args, "--samples", 1, 1e8, "must be an integer 1..1e8");
  if (!samples) return samples.failure();
  if (*samples) n = static_cast<std::size_t>(**samples);
  const auto seed_value = integerValue(args, "--seed", 0, 9e15, "must be a non-negative integer");
  if (!seed_value) return seed_value.failure();
  if (*seed_value) seed = static_cast<std::uint64_t>(**seed_value);
  const bool only_double = args.flag("--double-only");
  const bool strict = args.flag("--strict-paper");
  const bool floor = args.flag("--floor");
  if (const Result<> rest = args.noneLeft(); !rest) return rest.failure();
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
}

}  // namespace ik6r::cli
