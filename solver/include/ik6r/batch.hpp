#pragma once
// Batch IK across poses: inverse() and nearest() for n poses in one call, with the poses in the
// SIMD lanes (one lane, one pose) instead of the four shoulder/elbow pairs of a single call.
// A single call is held to its latency (the chain of square roots, divisions and atan2s of
// one pose); a batch is held to arithmetic throughput, since the lanes are independent poses.
//
// Results are the single call's to the last bit: slot for slot, field for field, what
// inverse(arm, poses[i], seeds[i], options) and nearest(...) return (tests/solver/test_batch.cpp
// holds every path to that over the paper's data set). Poses the lanes do not take (a held
// shoulder or wrist singularity, an invalid pose or seed, a variant other than explicit-2) go
// through the single call itself.
//
// Memory layout. At the interface, arrays of structures: Pose<S>[n] in (what a caller, a .npy
// file of N x 3 x 4 or N x 4 x 4 rows, or the single call has), Solutions<S>[n], Nearest<S>[n]
// or the compact SlotArrays (n x 8 x 6 joints, n x 8 status) out. Inside, structure-of-arrays
// blocks of one register width (4 poses for double on AVX2, 8 on AVX-512; twice that for
// float): a block is transposed into lanes once (12 values and 6 seed joints a pose), solved
// entirely in registers, and transposed out. An SoA interface would save those transposes
// (about 40 instructions a pose against the solve's ~600) but would force every caller to
// reshape its data; and an AoS solve (lanes = pairs, as the single call) leaves half of an
// AVX-512 register empty and pays the single call's shuffles and scalar glue for every pose.
//
// No heap and no exceptions inside; the work goes in fixed chunks on the stack. On x86-64 the
// instruction set is chosen at run time (AVX-512F, else AVX2 + FMA, else the portable loop);
// BatchPath forces one for tests and benchmarks. Elsewhere (and on the Cortex-M7 firmware,
// which does not define IK6R_SOLVER_BATCH_DISPATCH) the batch is the single call in a loop.
// Threads: ik6r/batch_pool.hpp.
#include <cstddef>
#include <cstdint>

#include "ik6r/inverse.hpp"

namespace ik6r {

enum class BatchPath : std::uint8_t {
  automatic,  // the fastest available here
  portable,   // the single call in a loop (always available)
  avx2,       // 4 double or 8 float lanes (AVX2, with SLEEF's AVX2 atan2)
  avx512,     // 8 double or 16 float lanes (AVX-512F)
};

constexpr const char* to_string(BatchPath p) noexcept {
  switch (p) {
    case BatchPath::automatic: return "automatic";
    case BatchPath::portable: return "portable";
    case BatchPath::avx2: return "avx2";
    case BatchPath::avx512: return "avx512";
  }
  return "unknown";
}

// The path `automatic` takes on this machine, and whether a given path can run here (a path
// that cannot falls back to the next one down: avx512 -> avx2 -> portable).
BatchPath batchPath() noexcept;
bool batchPathAvailable(BatchPath path) noexcept;

// The compact form of all 8 slots: what `ik6r batch` writes (.npy N x 8 x 6 and N x 8).
template <class S>
struct SlotArrays {
  S* q = nullptr;                 // q[(8 * i + k) * 6 + j]: pose i, slot k, joint j
  Status* status = nullptr;       // status[8 * i + k]; may be null
};

// All 8 slots for each pose: out[i] = inverse(arm, poses[i], seeds ? seeds[i] : Joints{}, options).
template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Solutions<S>* out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;
template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  SlotArrays<S> out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;

// The nearest solution for each pose: out[i] = nearest(arm, poses[i], seeds[i], options)
// (seeds null: zero joints).
template <class S>
void nearestBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Nearest<S>* out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;

#ifdef IK6R_SOLVER_BATCH_DISPATCH
extern template void inverseBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                                  Solutions<float>*, const Options<float>&, BatchPath) noexcept;
extern template void inverseBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                                  Solutions<double>*, const Options<double>&, BatchPath) noexcept;
extern template void inverseBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                                  SlotArrays<float>, const Options<float>&, BatchPath) noexcept;
extern template void inverseBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                                  SlotArrays<double>, const Options<double>&, BatchPath) noexcept;
extern template void nearestBatch(const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                                  Nearest<float>*, const Options<float>&, BatchPath) noexcept;
extern template void nearestBatch(const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                                  Nearest<double>*, const Options<double>&, BatchPath) noexcept;
#else
// The portable build (the firmware's): the single call in a loop, inline, so a target that
// never calls it carries none of it.
inline BatchPath batchPath() noexcept { return BatchPath::portable; }
inline bool batchPathAvailable(BatchPath path) noexcept {
  return path == BatchPath::portable || path == BatchPath::automatic;
}
template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Solutions<S>* out, const Options<S>& options, BatchPath) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = inverse(arm, poses[i], seeds ? seeds[i] : Joints<S>{}, options);
}
template <class S>
void inverseBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  SlotArrays<S> out, const Options<S>& options, BatchPath) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    const Solutions<S> s = inverse(arm, poses[i], seeds ? seeds[i] : Joints<S>{}, options);
    for (std::size_t k = 0; k < 8; ++k) {
      for (std::size_t j = 0; j < 6; ++j) out.q[(8 * i + k) * 6 + j] = s.slot[k].q[j];
      if (out.status) out.status[8 * i + k] = s.slot[k].status;
    }
  }
}
template <class S>
void nearestBatch(const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Nearest<S>* out, const Options<S>& options, BatchPath) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = nearest(arm, poses[i], seeds ? seeds[i] : Joints<S>{}, options);
}
#endif

}  // namespace ik6r
