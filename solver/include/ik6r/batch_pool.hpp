#pragma once
// Threads for the batch API: a pool started once (no thread is started per call), whose
// workers and the calling thread split a batch into chunks taken in turn from a shared
// counter, so a busy core takes fewer of them. A call allocates nothing and throws nothing;
// the results are the single-threaded batch's (each pose is solved alone, wherever it runs).
// Host only (std::thread): library ik6r::solver_threads.
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

#include "ik6r/batch.hpp"

namespace ik6r {

class BatchPool {
 public:
  // threads: how many run a call, the caller included (0: every core,
  // std::thread::hardware_concurrency()); 1 runs everything on the caller.
  explicit BatchPool(unsigned threads = 0);
  ~BatchPool();
  BatchPool(const BatchPool&) = delete;
  BatchPool& operator=(const BatchPool&) = delete;

  unsigned threads() const noexcept { return static_cast<unsigned>(workers_.size()) + 1; }

  // body(context, begin, end) over [0, n) in chunks of `grain`, on the workers and the
  // caller; returns when every chunk is done. Calls from several threads take turns.
  using Body = void (*)(void* context, std::size_t begin, std::size_t end) noexcept;
  void run(std::size_t n, std::size_t grain, Body body, void* context) noexcept;

 private:
  struct Job;
  void work(Job& job) noexcept;
  void loop() noexcept;

  std::vector<std::thread> workers_;
  std::mutex call_;           // one run() at a time
  std::mutex mutex_;          // guards job_, generation_, busy_, stop_
  std::condition_variable wake_, done_;
  Job* job_ = nullptr;
  unsigned long generation_ = 0;
  unsigned busy_ = 0;         // workers inside the current job
  bool stop_ = false;
};

// The batch calls of ik6r/batch.hpp on a pool: the same results, split over its threads.
template <class S>
void inverseBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Solutions<S>* out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;
template <class S>
void inverseBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  SlotArrays<S> out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;
template <class S>
void nearestBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Nearest<S>* out, const Options<S>& options = {}, BatchPath path = BatchPath::automatic) noexcept;

}  // namespace ik6r
