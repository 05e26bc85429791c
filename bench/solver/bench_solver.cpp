// Solver benchmark: the paper's joint distribution (uniform in [-pi, pi]), one fixed data set
// of poses for every solver, Google Benchmark timings, then a table of ratios against KDL's
// numerical solvers from the same run and the worst single pose.
//   build/bench/solver/bench_solver [--benchmark_repetitions=5] [--benchmark_min_time=0.5]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "bench_data.hpp"
#include "ik6r/paper/protocol.hpp"

#ifdef IK6R_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#endif

namespace ik6r::bench {
void reportBranchFloor(const std::map<std::string, double>& ns);  // branch_floor.cpp
void reportBatch(const std::map<std::string, double>& ns);        // bench_batch.cpp
}

namespace {

using namespace ik6r;
using bench::DataSet;
using bench::dataSet;
using bench::kPoses;

// simd = false: the portable subgroup-by-subgroup path (the one a microcontroller runs), for
// the ratio of the host's 4-lane path to it in the same run.
template <class S, bool simd = true, bool check_limits = false>
void BM_InverseAll(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S>();
  Options<S> opt;
  opt.simd = simd;
  opt.check_limits = check_limits;  // the paper's protocol ignores limits
  std::size_t i = 0;
  for (auto _ : state) {
    const Solutions<S> s = inverse(d.arm, d.poses[i], d.joints[i], opt);
    benchmark::DoNotOptimize(s);
    i = (i + 1) % kPoses;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// check_limits = true: the server's default options (limits checked, turns chosen near the
// current joints); false: the paper's protocol.
template <class S, bool check_limits = false, bool simd = true, bool within_limits = false>
void BM_Nearest(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S, within_limits>();
  Options<S> opt;
  opt.simd = simd;
  opt.check_limits = check_limits;
  std::size_t i = 0;
  for (auto _ : state) {
    const Nearest<S> n = nearest(d.arm, d.poses[i], d.joints[i], opt);
    benchmark::DoNotOptimize(n);
    i = (i + 1) % kPoses;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// What a reply with all 8 slots and the chosen one costs (the server's /ik and WebSocket
// `ik`): solve twice (inverse() then nearest(), which recomputes the slots) or once (inverse()
// then nearest(solutions), the pick from the slots just solved). Limits on, as the server runs.
template <class S, bool once>
void BM_ReplyAllAndNearest(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S, true>();
  Options<S> opt;
  std::size_t i = 0;
  for (auto _ : state) {
    const Solutions<S> all = inverse(d.arm, d.poses[i], d.joints[i], opt);
    const Nearest<S> n = once ? nearest(all, d.joints[i], opt) : nearest(d.arm, d.poses[i], d.joints[i], opt);
    benchmark::DoNotOptimize(all);
    benchmark::DoNotOptimize(n);
    i = (i + 1) % kPoses;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <class S>
void BM_Forward(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S>();
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose<S> p = forward(d.arm, d.joints[i]);
    benchmark::DoNotOptimize(p);
    i = (i + 1) % kPoses;
  }
}

BENCHMARK(BM_InverseAll<double>)->Name("inverse_all/double");
BENCHMARK(BM_Nearest<double>)->Name("nearest/double");
BENCHMARK(BM_InverseAll<float>)->Name("inverse_all/float");
BENCHMARK(BM_Nearest<float>)->Name("nearest/float");
BENCHMARK(BM_Nearest<double, true>)->Name("nearest_limits/double");
BENCHMARK(BM_Nearest<double, true, true, true>)->Name("nearest_limits_inside/double");
BENCHMARK(BM_InverseAll<double, false>)->Name("inverse_all_portable/double");
BENCHMARK(BM_InverseAll<double, true, true>)->Name("inverse_all_limits/double");  // the limits' own cost
BENCHMARK(BM_Nearest<double, false, false>)->Name("nearest_portable/double");
BENCHMARK(BM_Forward<double>)->Name("forward/double");
BENCHMARK(BM_ReplyAllAndNearest<double, false>)->Name("reply_all_and_nearest_twice/double");
BENCHMARK(BM_ReplyAllAndNearest<double, true>)->Name("reply_all_and_nearest_once/double");

#ifdef IK6R_HAVE_KDL
// The paper arm as a KDL chain from its Denavit-Hartenberg table (Table 1).
KDL::Chain paperChain() {
  const double pi = kPi<double>;
  const double a[6] = {0.077, 0.520, 0.066, 0, 0, 0};
  const double alpha[6] = {-pi / 2, pi, pi / 2, -pi / 2, pi / 2, 0};
  const double d[6] = {0.081, 0, 0, 0.409, 0, 0.180};
  const double offset[6] = {0, -pi, -pi / 2, 0, 0, 0};
  KDL::Chain c;
  for (int i = 0; i < 6; ++i)
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ, 1.0, offset[i]), KDL::Frame::DH(a[i], alpha[i], d[i], 0.0)));
  return c;
}

struct KdlData {
  KDL::Chain chain = paperChain();
  std::vector<KDL::Frame> targets;
  std::vector<KDL::JntArray> seeds;
  KdlData() {
    KDL::ChainFkSolverPos_recursive fk(chain);
    paper::Rng noise(7);
    const DataSet<double>& ds = dataSet<double>();
    for (std::size_t i = 0; i < kPoses; ++i) {
      KDL::JntArray q(6), seed(6);
      for (unsigned k = 0; k < 6; ++k) {
        q(k) = ds.joints[i][k];
        seed(k) = q(k) + noise.uniform(-0.1, 0.1);  // generating joints plus 0.1 rad noise
      }
      KDL::Frame f;
      fk.JntToCart(q, f);
      targets.push_back(f);
      seeds.push_back(seed);
    }
  }
};
const KdlData& kdlData() {
  static const KdlData d;
  return d;
}

// Times any KDL position solver over the data set and reports how often it converged.
template <class Solver>
void runKdl(benchmark::State& state, const KdlData& d, Solver& solver) {
  KDL::JntArray out(6);
  std::size_t i = 0, converged = 0, calls = 0;
  for (auto _ : state) {
    const int rc = solver.CartToJnt(d.seeds[i], d.targets[i], out);
    converged += rc >= 0 ? 1 : 0;
    ++calls;
    i = (i + 1) % kPoses;
  }
  state.counters["converged"] = static_cast<double>(converged) / static_cast<double>(calls);
}

void BM_KdlLma(benchmark::State& state) {
  const KdlData& d = kdlData();
  KDL::ChainIkSolverPos_LMA solver(d.chain, 1e-10, 500, 1e-15);
  runKdl(state, d, solver);
}

void BM_KdlNrJl(benchmark::State& state) {
  const KdlData& d = kdlData();
  KDL::JntArray lo(6), hi(6);
  for (unsigned k = 0; k < 6; ++k) {
    lo(k) = -kPi<double> - 0.2;
    hi(k) = kPi<double> + 0.2;
  }
  KDL::ChainFkSolverPos_recursive fk(d.chain);
  KDL::ChainIkSolverVel_pinv vel(d.chain);
  KDL::ChainIkSolverPos_NR_JL solver(d.chain, lo, hi, fk, vel, 500, 1e-10);
  runKdl(state, d, solver);
}

BENCHMARK(BM_KdlLma)->Name("kdl_lma/double");
BENCHMARK(BM_KdlNrJl)->Name("kdl_nr_jl/double");
#endif

// Keeps the console table and remembers each benchmark's time per iteration.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      const std::string name = r.run_name.str();  // a row with arguments: name/arg[/real_time]
      const bool wall = r.run_name.time_type == "real_time";  // rows with threads: wall time
      ns[name] = (wall ? r.GetAdjustedRealTime() : r.GetAdjustedCPUTime()) *
                 (r.time_unit == benchmark::kMicrosecond ? 1e3 : r.time_unit == benchmark::kMillisecond ? 1e6 : 1.0);
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

// Slowest single pose of the data set: min over trials of a pose's own time, max over poses.
template <class F>
double worstPoseNs(F&& call) {
  double worst = 0;
  for (std::size_t i = 0; i < kPoses; ++i) {
    double best = 1e300;
    for (int trial = 0; trial < 5; ++trial) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 16; ++k) call(i);
      const double t = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / 16;
      best = std::min(best, t);
    }
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\nRatios from this run (CPU time of the row / CPU time of the column; CPU time, because the machine is shared):\n");
  const char* ours[] = {"inverse_all/double", "nearest/double", "inverse_all/float", "nearest/float"};
  const char* theirs[] = {"kdl_lma/double", "kdl_nr_jl/double"};
  for (const char* t : theirs) {
    if (!reporter.ns.count(t)) continue;
    for (const char* o : ours)
      if (reporter.ns.count(o)) std::printf("  %-18s / %-20s = %8.0fx\n", t, o, reporter.ns[t] / reporter.ns[o]);
  }
  // The host's 4-lane path against the portable one (the same slots, bit for bit).
  const char* pairs[][2] = {{"inverse_all_portable/double", "inverse_all/double"}, {"nearest_portable/double", "nearest/double"}};
  for (const auto& p : pairs)
    if (reporter.ns.count(p[0]) && reporter.ns.count(p[1]))
      std::printf("  %-27s / %-20s = %8.2fx\n", p[0], p[1], reporter.ns[p[0]] / reporter.ns[p[1]]);
  const DataSet<double>& d = dataSet<double>();
  Options<double> opt;
  opt.check_limits = false;
  volatile double sink = 0;
  const double worst_all = worstPoseNs([&](std::size_t i) { sink = sink + inverse(d.arm, d.poses[i], d.joints[i], opt).slot[0].q[0]; });
  const double worst_near = worstPoseNs([&](std::size_t i) { sink = sink + nearest(d.arm, d.poses[i], d.joints[i], opt).solution.q[0]; });
  std::printf("\nWorst single pose of %zu (double): inverse_all %.0f ns, nearest %.0f ns\n", kPoses, worst_all, worst_near);
  bench::reportBranchFloor(reporter.ns);
  bench::reportBatch(reporter.ns);
  benchmark::Shutdown();
  return 0;
}
