// The batch API's dispatcher (baseline code): chooses the kernel for this CPU once, feeds it
// chunks of kBatchChunk poses, and sends the poses a kernel leaves (held singularities,
// invalid input) through the single call. See ik6r/batch.hpp.
#include "ik6r/batch.hpp"

#include "batch_internal.hpp"

namespace ik6r {
namespace {

using detail::BatchJob;
using detail::BatchSink;
using detail::kBatchChunk;

struct Cpu {
  bool avx2 = false;
  bool avx512 = false;
};

// The AVX2 kernel needs what the single call's AVX2 path and its SLEEF atan2 need (AVX2 and
// FMA: the atan2 must be the same function); the AVX-512 one needs F and DQ besides.
Cpu detectCpu() noexcept {
  Cpu c;
#if defined(__x86_64__) || defined(_M_X64)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#ifdef IK6R_SOLVER_BATCH_AVX2
  c.avx2 = avx2;
#endif
#ifdef IK6R_SOLVER_BATCH_AVX512
  c.avx512 = avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#endif
#endif
  return c;
}

const Cpu& cpu() noexcept {
  static const Cpu c = detectCpu();
  return c;
}

BatchPath resolve(BatchPath p) noexcept {
  const Cpu& c = cpu();
  if (p == BatchPath::automatic) p = BatchPath::avx512;
  if (p == BatchPath::avx512 && !c.avx512) p = BatchPath::avx2;
  if (p == BatchPath::avx2 && !c.avx2) p = BatchPath::portable;
  return p;
}

template <class S>
void single(const BatchJob<S>& job, std::size_t i) noexcept {
  const Joints<S> seed = job.seeds ? job.seeds[i] : Joints<S>{};
  switch (job.sink) {
    case BatchSink::solutions: job.solutions[i] = inverse(*job.arm, job.poses[i], seed, *job.options); break;
    case BatchSink::arrays: {
      const Solutions<S> s = inverse(*job.arm, job.poses[i], seed, *job.options);
      for (std::size_t k = 0; k < 8; ++k) {
        for (std::size_t j = 0; j < 6; ++j) job.arrays.q[(8 * i + k) * 6 + j] = s.slot[k].q[j];
        if (job.arrays.status) job.arrays.status[8 * i + k] = s.slot[k].status;
      }
      break;
    }
    case BatchSink::nearest: job.nearest[i] = nearest(*job.arm, job.poses[i], seed, *job.options); break;
  }
}

template <class S>
std::size_t kernel(BatchPath path, const BatchJob<S>& job, std::uint16_t* fallback) noexcept {
  switch (path) {
#ifdef IK6R_SOLVER_BATCH_AVX512
    case BatchPath::avx512: return detail::batchAvx512(job, fallback);
#endif
#ifdef IK6R_SOLVER_BATCH_AVX2
    case BatchPath::avx2: return detail::batchAvx2(job, fallback);
#endif
    default: break;
  }
  for (std::size_t i = 0; i < job.n; ++i) fallback[i] = static_cast<std::uint16_t>(i);
  return job.n;
}

template <class S>
void run(BatchJob<S> job, BatchPath requested) noexcept {
  const std::size_t n = job.n;
  BatchPath path = resolve(requested);
  // The lanes are explicit-2's; simd = false asks for the portable path, as in a single call, and
  // so does sp_fpu (the single call's path for a single-precision FPU, ik6r/sp_fpu.hpp).
  if (job.options->variant != Variant::explicit_2 || !job.options->simd || job.options->sp_fpu) path = BatchPath::portable;
  const Pose<S>& tool = job.arm->tool;
  job.plain_tool = tool.p.x == S(0) && tool.p.y == S(0) && tool.p.z == S(0) && tool.R.m[0][0] == S(1) &&
                   tool.R.m[1][1] == S(1) && tool.R.m[2][2] == S(1);  // as prepareGoal
  job.tool_inverse = inverse(tool);
  if (path == BatchPath::portable) {
    for (std::size_t i = 0; i < n; ++i) single(job, i);
    return;
  }
  std::uint16_t fallback[kBatchChunk];
  for (std::size_t base = 0; base < n; base += kBatchChunk) {
    BatchJob<S> chunk = job;
    chunk.n = n - base < kBatchChunk ? n - base : kBatchChunk;
    chunk.poses = job.poses + base;
    chunk.seeds = job.seeds ? job.seeds + base : nullptr;
    if (chunk.solutions) chunk.solutions += base;
    if (chunk.nearest) chunk.nearest += base;
    if (chunk.arrays.q) chunk.arrays.q += 48 * base;
    if (chunk.arrays.status) chunk.arrays.status += 8 * base;
    const std::size_t left = kernel(path, chunk, fallback);
    for (std::size_t k = 0; k < left; ++k) single(chunk, fallback[k]);
  }
}

template <class S>
BatchJob<S> makeJob(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                    const Options<S>& options, BatchSink sink) noexcept {
  BatchJob<S> j{};
  j.arm = &arm;
  j.options = &options;
  j.poses = poses;
  j.seeds = seeds;
  j.n = n;
  j.sink = sink;
  return j;
}

}  // namespace

BatchPath batchPath() noexcept { return resolve(BatchPath::automatic); }

bool batchPathAvailable(BatchPath path) noexcept {
  return path == BatchPath::automatic || resolve(path) == path;
}

template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Solutions<S>* out, const Options<S>& options, BatchPath path) noexcept {
  BatchJob<S> job = makeJob(arm, poses, seeds, n, options, BatchSink::solutions);
  job.solutions = out;
  run(job, path);
}

template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  SlotArrays<S> out, const Options<S>& options, BatchPath path) noexcept {
  BatchJob<S> job = makeJob(arm, poses, seeds, n, options, BatchSink::arrays);
  job.arrays = out;
  run(job, path);
}

template <class S>
void nearestBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Nearest<S>* out, const Options<S>& options, BatchPath path) noexcept {
  BatchJob<S> job = makeJob(arm, poses, seeds, n, options, BatchSink::nearest);
  job.nearest = out;
  run(job, path);
}

template void inverseBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           Solutions<float>*, const Options<float>&, BatchPath) noexcept;
template void inverseBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           Solutions<double>*, const Options<double>&, BatchPath) noexcept;
template void inverseBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           SlotArrays<float>, const Options<float>&, BatchPath) noexcept;
template void inverseBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           SlotArrays<double>, const Options<double>&, BatchPath) noexcept;
template void nearestBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           Nearest<float>*, const Options<float>&, BatchPath) noexcept;
template void nearestBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           Nearest<double>*, const Options<double>&, BatchPath) noexcept;

}  // namespace ik6r
