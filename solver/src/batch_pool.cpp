// BatchPool: see ik6r/batch_pool.hpp. A job lives on the caller's stack; the workers find it
// through job_ when the generation changes, take chunks from its atomic counter until none
// is left, and the caller, having taken chunks too, waits until no worker is inside it.
#include "ik6r/batch_pool.hpp"

#include <atomic>

namespace ik6r {

struct BatchPool::Job {
  std::size_t n, grain;
  Body body;
  void* context;
  std::atomic<std::size_t> next{0};
};

BatchPool::BatchPool(unsigned threads) {
  if (threads == 0) threads = std::thread::hardware_concurrency();
  if (threads == 0) threads = 1;
  workers_.reserve(threads - 1);
  for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this] { loop(); });
}

BatchPool::~BatchPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void BatchPool::work(Job& job) noexcept {
  for (;;) {
    const std::size_t begin = job.next.fetch_add(job.grain, std::memory_order_relaxed);
    if (begin >= job.n) return;
    const std::size_t end = job.n - begin < job.grain ? job.n : begin + job.grain;
    job.body(job.context, begin, end);
  }
}

void BatchPool::loop() noexcept {
  unsigned long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    Job* job = job_;
    if (job == nullptr) continue;
    ++busy_;
    lock.unlock();
    work(*job);
    lock.lock();
    if (--busy_ == 0) done_.notify_all();
  }
}

void BatchPool::run(std::size_t n, std::size_t grain, Body body, void* context) noexcept {
  if (grain == 0) grain = 1;
  Job job{n, grain, body, context};
  if (workers_.empty() || n <= grain) {
    work(job);
    return;
  }
  std::lock_guard<std::mutex> one_call(call_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    ++generation_;
  }
  wake_.notify_all();
  work(job);
  std::unique_lock<std::mutex> lock(mutex_);
  job_ = nullptr;  // a worker that wakes late finds nothing to do
  done_.wait(lock, [&] { return busy_ == 0; });
}

namespace {

// Chunks of the dispatcher's own size: each is a batch call of its own.
constexpr std::size_t kGrain = 256;

template <class S, class Out>
struct Call {
  const BasicArm<S>* arm;
  const Pose<S>* poses;
  const Joints<S>* seeds;
  Out out;
  const Options<S>* options;
  BatchPath path;
};

template <class S>
void solutionsBody(void* c, std::size_t begin, std::size_t end) noexcept {
  const auto& k = *static_cast<const Call<S, Solutions<S>*>*>(c);
  inverseBatch(*k.arm, k.poses + begin, k.seeds ? k.seeds + begin : nullptr, end - begin, k.out + begin, *k.options, k.path);
}
template <class S>
void arraysBody(void* c, std::size_t begin, std::size_t end) noexcept {
  const auto& k = *static_cast<const Call<S, SlotArrays<S>>*>(c);
  const SlotArrays<S> out{k.out.q + 48 * begin, k.out.status ? k.out.status + 8 * begin : nullptr};
  inverseBatch(*k.arm, k.poses + begin, k.seeds ? k.seeds + begin : nullptr, end - begin, out, *k.options, k.path);
}
template <class S>
void nearestBody(void* c, std::size_t begin, std::size_t end) noexcept {
  const auto& k = *static_cast<const Call<S, Nearest<S>*>*>(c);
  nearestBatch(*k.arm, k.poses + begin, k.seeds ? k.seeds + begin : nullptr, end - begin, k.out + begin, *k.options, k.path);
}

}  // namespace

template <class S>
void inverseBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Solutions<S>* out, const Options<S>& options, BatchPath path) noexcept {
  Call<S, Solutions<S>*> c{&arm, poses, seeds, out, &options, path};
  pool.run(n, kGrain, &solutionsBody<S>, &c);
}
template <class S>
void inverseBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  SlotArrays<S> out, const Options<S>& options, BatchPath path) noexcept {
  Call<S, SlotArrays<S>> c{&arm, poses, seeds, out, &options, path};
  pool.run(n, kGrain, &arraysBody<S>, &c);
}
template <class S>
void nearestBatch(BatchPool& pool, const BasicArm<S>& arm, const Pose<S>* poses, const Joints<S>* seeds, std::size_t n,
                  Nearest<S>* out, const Options<S>& options, BatchPath path) noexcept {
  Call<S, Nearest<S>*> c{&arm, poses, seeds, out, &options, path};
  pool.run(n, kGrain, &nearestBody<S>, &c);
}

template void inverseBatch(BatchPool&, const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           Solutions<float>*, const Options<float>&, BatchPath) noexcept;
template void inverseBatch(BatchPool&, const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           Solutions<double>*, const Options<double>&, BatchPath) noexcept;
template void inverseBatch(BatchPool&, const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           SlotArrays<float>, const Options<float>&, BatchPath) noexcept;
template void inverseBatch(BatchPool&, const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           SlotArrays<double>, const Options<double>&, BatchPath) noexcept;
template void nearestBatch(BatchPool&, const BasicArm<float>&, const Pose<float>*, const Joints<float>*, std::size_t,
                           Nearest<float>*, const Options<float>&, BatchPath) noexcept;
template void nearestBatch(BatchPool&, const BasicArm<double>&, const Pose<double>*, const Joints<double>*, std::size_t,
                           Nearest<double>*, const Options<double>&, BatchPath) noexcept;

}  // namespace ik6r
