// Batch rows (ik6r/batch.hpp): the same data set and options as the single-call rows of
// bench_solver.cpp, in chunks of kChunk poses a call (the chunk's results stay in the cache,
// as a streaming caller's do), reported per pose beside the single call of the same run.
// The atan2 floor row is what the batch cannot go under: the 21 atan2 lanes a pose needs
// (beta2, alpha2 for two shoulders, phi1, and phi2-phi3, phi4, phi5, phi6 for four pairs),
// through the same SLEEF kernel, and nothing else.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "ik6r/batch.hpp"
#include "ik6r/batch_pool.hpp"
#include "../../solver/src/atan2_batch.hpp"

namespace ik6r::bench {

constexpr std::size_t kChunk = 256;

namespace {

template <class S>
struct Buffers {
  std::vector<Solutions<S>> all = std::vector<Solutions<S>>(kChunk);
  std::vector<Nearest<S>> near = std::vector<Nearest<S>>(kChunk);
  std::vector<S> q = std::vector<S>(48 * kChunk);
  std::vector<Status> status = std::vector<Status>(8 * kChunk);
};

enum class Sink { solutions, arrays, nearest };

template <class S, Sink sink, bool limits = false, bool within_limits = false, BatchPath path = BatchPath::automatic>
void BM_Batch(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S, within_limits>();
  Options<S> opt;
  opt.check_limits = limits;
  Buffers<S> b;
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose<S>* p = d.poses.data() + i;
    const Joints<S>* s = d.joints.data() + i;
    switch (sink) {
      case Sink::solutions: inverseBatch(d.arm, p, s, kChunk, b.all.data(), opt, path); break;
      case Sink::arrays: inverseBatch(d.arm, p, s, kChunk, SlotArrays<S>{b.q.data(), b.status.data()}, opt, path); break;
      case Sink::nearest: nearestBatch(d.arm, p, s, kChunk, b.near.data(), opt, path); break;
    }
    benchmark::ClobberMemory();
    i = (i + kChunk) % kPoses;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kChunk));
  state.SetLabel(to_string(path == BatchPath::automatic ? batchPath() : path));
}

// Threads: the pool's workers split each call; one call is the whole data set (4096 poses, so
// that a share is worth waking a thread for), reported per pose like the rows above.
template <class S>
void BM_BatchThreads(benchmark::State& state) {
  const DataSet<S>& d = dataSet<S>();
  Options<S> opt;
  opt.check_limits = false;
  const unsigned threads = static_cast<unsigned>(state.range(0));
  BatchPool pool(threads);
  std::vector<Solutions<S>> all(kPoses);
  for (auto _ : state) {
    inverseBatch(pool, d.arm, d.poses.data(), d.joints.data(), kPoses, all.data(), opt);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPoses));
  state.counters["threads"] = static_cast<double>(pool.threads());
}

// The floor: 21 atan2 lanes a pose through detail::atan2Batch (the single call's function).
template <class S>
void BM_Atan2Floor(benchmark::State& state) {
  constexpr int kLanes = 21 * static_cast<int>(kChunk);
  std::vector<S> y(kLanes), x(kLanes), out(kLanes);
  paper::Rng rng(3);
  for (int k = 0; k < kLanes; ++k) {
    y[static_cast<std::size_t>(k)] = static_cast<S>(rng.uniform(-1, 1));
    x[static_cast<std::size_t>(k)] = static_cast<S>(rng.uniform(-1, 1));
  }
  for (auto _ : state) {
    detail::atan2Batch(y.data(), x.data(), out.data(), kLanes);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kChunk));
  state.SetLabel(detail::atan2BatchBackend());
}

BENCHMARK(BM_Batch<double, Sink::solutions>)->Name("batch_all/double");
BENCHMARK(BM_Batch<float, Sink::solutions>)->Name("batch_all/float");
BENCHMARK(BM_Batch<double, Sink::arrays>)->Name("batch_all_arrays/double");
BENCHMARK(BM_Batch<float, Sink::arrays>)->Name("batch_all_arrays/float");
BENCHMARK(BM_Batch<double, Sink::nearest>)->Name("batch_nearest/double");
BENCHMARK(BM_Batch<float, Sink::nearest>)->Name("batch_nearest/float");
BENCHMARK(BM_Batch<double, Sink::solutions, true>)->Name("batch_all_limits/double");
BENCHMARK(BM_Batch<double, Sink::nearest, true, true>)->Name("batch_nearest_limits_inside/double");
BENCHMARK(BM_Batch<double, Sink::solutions, false, false, BatchPath::portable>)->Name("batch_all_portable/double");
BENCHMARK(BM_Atan2Floor<double>)->Name("batch_atan2_floor/double");
BENCHMARK(BM_Atan2Floor<float>)->Name("batch_atan2_floor/float");
BENCHMARK(BM_BatchThreads<double>)->Name("batch_all_threads/double")->Arg(1)->Arg(2)->UseRealTime();

}  // namespace

// Per pose, against the single call of the same run (bench_solver.cpp's rows).
void reportBatch(const std::map<std::string, double>& ns) {
  const struct {
    const char* batch;
    const char* single;
    double poses;
  } rows[] = {
      {"batch_all/double", "inverse_all/double", kChunk},
      {"batch_all/float", "inverse_all/float", kChunk},
      {"batch_all_arrays/double", "inverse_all/double", kChunk},
      {"batch_all_arrays/float", "inverse_all/float", kChunk},
      {"batch_nearest/double", "nearest/double", kChunk},
      {"batch_nearest/float", "nearest/float", kChunk},
      {"batch_all_limits/double", "inverse_all/double", kChunk},
      {"batch_nearest_limits_inside/double", "nearest_limits_inside/double", kChunk},
      {"batch_all_portable/double", "inverse_all/double", kChunk},
      {"batch_atan2_floor/double", "inverse_all/double", kChunk},
      {"batch_atan2_floor/float", "inverse_all/float", kChunk},
  };
  bool header = false;
  for (const auto& r : rows) {
    const auto b = ns.find(r.batch);
    if (b == ns.end()) continue;
    if (!header) {
      std::printf("\nBatch (%s), per pose (CPU time of a call / poses in it) against the single call of this run:\n",
                  to_string(batchPath()));
      header = true;
    }
    const double per_pose = b->second / r.poses;
    const auto s = ns.find(r.single);
    if (s != ns.end())
      std::printf("  %-36s %7.1f ns/pose = %5.2f x %s (%.1f ns)\n", r.batch, per_pose, per_pose / s->second, r.single, s->second);
    else
      std::printf("  %-36s %7.1f ns/pose\n", r.batch, per_pose);
  }
  const auto one = ns.find("batch_all_threads/double/1/real_time"), two = ns.find("batch_all_threads/double/2/real_time");
  if (one != ns.end() && two != ns.end())
    std::printf("  batch_all_threads/double: 1 thread %.1f ns/pose, 2 threads %.1f ns/pose: %.2fx (wall time)\n",
                one->second / kPoses, two->second / kPoses, one->second / two->second);
}

}  // namespace ik6r::bench
