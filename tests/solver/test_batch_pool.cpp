// BatchPool (ik6r/batch_pool.hpp): a pool's batch gives the single-threaded batch's results
// bit for bit, for any number of threads and any size (smaller than a chunk, not a multiple
// of one), call after call, with calls from several threads at once, and without allocating.
#include "ik6r/batch_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <thread>
#include <vector>

#include "solver_test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ik6r {
namespace {

struct Data {
  Arm arm = paperArm<double>();
  std::vector<Pose<double>> poses;
  std::vector<Joints<double>> seeds;
  explicit Data(std::size_t n) {
    paper::Rng rng(17);
    for (std::size_t i = 0; i < n; ++i) {
      Joints<double> q = paper::randomJoints(rng);
      if (i % 11 == 4) q[4] = 0.0;  // a wrist singularity: the single call inside a chunk
      poses.push_back(forward(arm, q));
      seeds.push_back(q);
    }
  }
};

bool sameBytes(const Solutions<double>& a, const Solutions<double>& b) {
  for (std::size_t k = 0; k < 8; ++k) {
    if (std::memcmp(a.slot[k].q.data(), b.slot[k].q.data(), sizeof(a.slot[k].q)) != 0) return false;
    if (a.slot[k].status != b.slot[k].status || a.slot[k].flags != b.slot[k].flags) return false;
  }
  return a.status == b.status;
}

TEST(BatchPool, SameResultsForAnyThreadCountAndSize) {
  const Data d(3000);
  Options<double> opt;
  std::vector<Solutions<double>> ref(d.poses.size()), got(d.poses.size());
  std::vector<Nearest<double>> ref_near(d.poses.size()), got_near(d.poses.size());
  inverseBatch(d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), ref.data(), opt);
  nearestBatch(d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), ref_near.data(), opt);
  for (unsigned threads : {1u, 2u, 3u, 8u}) {
    BatchPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(100), std::size_t(257), std::size_t(3000)}) {
      for (int repeat = 0; repeat < 3; ++repeat) {
        std::fill(got.begin(), got.end(), Solutions<double>{});
        inverseBatch(pool, d.arm, d.poses.data(), d.seeds.data(), n, got.data(), opt);
        for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(sameBytes(got[i], ref[i])) << threads << " threads, pose " << i;
        nearestBatch(pool, d.arm, d.poses.data(), d.seeds.data(), n, got_near.data(), opt);
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(got_near[i].index, ref_near[i].index);
      }
    }
    std::vector<double> q(48 * d.poses.size());
    inverseBatch(pool, d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), SlotArrays<double>{q.data(), nullptr}, opt);
    for (std::size_t i = 0; i < d.poses.size(); ++i)
      ASSERT_EQ(std::memcmp(&q[48 * i + 6 * 5], ref[i].slot[5].q.data(), sizeof(double) * 6), 0) << i;
  }
}

TEST(BatchPool, DefaultIsEveryCore) {
  const BatchPool pool;
  const unsigned cores = std::thread::hardware_concurrency();
  EXPECT_EQ(pool.threads(), cores == 0 ? 1u : cores);
}

TEST(BatchPool, CallsFromSeveralThreadsTakeTurns) {
  const Data d(2000);
  const Options<double> opt;
  std::vector<Solutions<double>> ref(d.poses.size());
  inverseBatch(d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), ref.data(), opt);
  BatchPool pool(3);
  std::vector<std::vector<Solutions<double>>> out(4, std::vector<Solutions<double>>(d.poses.size()));
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      for (int r = 0; r < 5; ++r) inverseBatch(pool, d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), out[static_cast<std::size_t>(c)].data(), opt);
    });
  for (auto& t : callers) t.join();
  for (const auto& o : out)
    for (std::size_t i = 0; i < d.poses.size(); ++i) ASSERT_TRUE(sameBytes(o[i], ref[i]));
}

TEST(BatchPool, ACallNeverAllocates) {
  const Data d(1500);
  const Options<double> opt;
  std::vector<Solutions<double>> out(d.poses.size());
  std::vector<Nearest<double>> near(d.poses.size());
  BatchPool pool(2);
  inverseBatch(pool, d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), out.data(), opt);  // warm
  const long before = g_allocations.load();
  for (int r = 0; r < 10; ++r) {
    inverseBatch(pool, d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), out.data(), opt);
    nearestBatch(pool, d.arm, d.poses.data(), d.seeds.data(), d.poses.size(), near.data(), opt);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace ik6r
