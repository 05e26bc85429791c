// The hot path must not touch the heap: a counting global operator new proves it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "ik6r/batch.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/paper/protocol.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ik6r {
namespace {

template <class S>
void exercise(const BasicArm<S>& arm) {
  paper::Rng rng(3);
  volatile S sink = S(0);
  for (int i = 0; i < 2000; ++i) {
    Joints<S> q{};
    const Joints<double> qd = paper::randomJoints(rng);
    for (std::size_t k = 0; k < 6; ++k) q[k] = static_cast<S>(qd[k]);
    const Pose<S> pose = forward(arm, q);
    for (Variant v : paper::kVariants) {
      Options<S> o;
      o.variant = v;
      const Solutions<S> all = inverse(arm, pose, q, o);
      const Nearest<S> best = nearest(arm, pose, q, o);
      sink = sink + all.slot[3].q[2] + best.solution.q[1] + nearestOf(all, q).solution.q[0] + nearest(all, q, o).solution.q[3];
    }
    sink = sink + forwardFrames(arm, q).frame[4].p.x;
  }
}

TEST(NoAllocation, ForwardInverseAndNearestNeverAllocate) {
  const Arm arm = paperArm<double>();
  const BasicArm<float> armf = paperArm<float>();
  const BasicArm<double> kuka = kukaKr6R700<double>();
  const long before = g_allocations.load();
  exercise(arm);
  exercise(armf);
  exercise(kuka);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

// The batch API on every path this machine has, every sink, a held singularity and an invalid
// pose among the poses (they go through the single call): the buffers are the caller's.
template <class S>
void exerciseBatch(const BasicArm<S>& arm, Pose<S>* poses, Joints<S>* seeds, std::size_t n, Solutions<S>* all,
                   Nearest<S>* best, S* q, Status* status) {
  for (BatchPath path : {BatchPath::automatic, BatchPath::portable, BatchPath::avx2, BatchPath::avx512}) {
    for (bool limits : {false, true}) {
      Options<S> o;
      o.check_limits = limits;
      inverseBatch(arm, poses, seeds, n, all, o, path);
      inverseBatch(arm, poses, seeds, n, SlotArrays<S>{q, status}, o, path);
      nearestBatch(arm, poses, seeds, n, best, o, path);
      nearestBatch(arm, poses, static_cast<const Joints<S>*>(nullptr), n, best, o, path);
    }
  }
}

template <class S>
void batchWithoutAllocation() {
  constexpr std::size_t n = 600;  // more than two chunks
  static Pose<S> poses[n];
  static Joints<S> seeds[n];
  static Solutions<S> all[n];
  static Nearest<S> best[n];
  static S q[48 * n];
  static Status status[8 * n];
  const BasicArm<S> arm = paperArm<double>().cast<S>();
  paper::Rng rng(9);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> qd = paper::randomJoints(rng);
    for (std::size_t k = 0; k < 6; ++k) seeds[i][k] = static_cast<S>(qd[k]);
    if (i % 7 == 3) seeds[i][4] = S(0);  // wrist singular
    poses[i] = forward(arm, seeds[i]);
  }
  poses[5].R.m[0][0] = S(3);  // invalid
  const long before = g_allocations.load();
  exerciseBatch(arm, poses, seeds, n, all, best, q, status);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(NoAllocation, BatchNeverAllocates) {
  batchWithoutAllocation<double>();
  batchWithoutAllocation<float>();
}

TEST(NoAllocation, TheCounterCounts) {
  const long before = g_allocations.load();
  int* p = new int(3);
  EXPECT_EQ(g_allocations.load() - before, 1);
  delete p;
}

}  // namespace
}  // namespace ik6r
