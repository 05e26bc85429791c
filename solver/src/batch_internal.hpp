#pragma once
// What batch.cpp (the dispatcher, baseline code) hands the per-instruction-set kernels
// (batch_avx2.cpp, batch_avx512.cpp, each compiled for its own ISA): one chunk of poses and
// where its results go. A kernel solves every pose it can in lanes and lists the others; the
// dispatcher sends those through the single call, in baseline code.
#include <cstddef>
#include <cstdint>

#include "ik6r/batch.hpp"

namespace ik6r::detail {

// Poses per chunk: the fallback list lives on the stack, and a chunk's inputs and outputs
// stay in the first-level cache while it is solved.
constexpr std::size_t kBatchChunk = 256;

enum class BatchSink : std::uint8_t { solutions, arrays, nearest };

template <class S>
struct BatchJob {
  const BasicArm<S>* arm;
  const Options<S>* options;
  const Pose<S>* poses;    // n poses
  const Joints<S>* seeds;  // n seeds, or null for zero joints
  std::size_t n;           // at most kBatchChunk
  BatchSink sink;
  Solutions<S>* solutions;  // sink solutions: n
  SlotArrays<S> arrays;     // sink arrays: n x 8 (x 6)
  Nearest<S>* nearest;      // sink nearest: n
  // prepareGoal's tool removal, done once by the dispatcher (baseline code).
  bool plain_tool;
  Pose<S> tool_inverse;
};

// Each returns how many poses it left to the single call and writes their indices (into the
// chunk) to `fallback`; the outputs of those poses are unspecified until the caller writes
// them. Defined only where the build has that kernel (IK6R_SOLVER_BATCH_AVX2 / _AVX512).
std::size_t batchAvx2(const BatchJob<double>& job, std::uint16_t* fallback) noexcept;
std::size_t batchAvx2(const BatchJob<float>& job, std::uint16_t* fallback) noexcept;
std::size_t batchAvx512(const BatchJob<double>& job, std::uint16_t* fallback) noexcept;
std::size_t batchAvx512(const BatchJob<float>& job, std::uint16_t* fallback) noexcept;

}  // namespace ik6r::detail
