#include "raster/thread_pool.hpp"

#include <chrono>

namespace onyx {
namespace {

// Spin (yielding) for up to this long before blocking on a condition variable.
constexpr auto kSpin = std::chrono::microseconds(200);

template <typename Pred>
bool spin_until(Pred&& done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
    std::this_thread::yield();
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::drain() {
  for (;;) {
    const int task = next_.fetch_add(1, std::memory_order_relaxed);
    if (task >= count_) return;
    (*fn_)(task);
    if (finished_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_all();
    }
  }
}

void ThreadPool::run(int count, const std::function<void(int)>& fn) {
  if (count <= 0) return;
  if (workers_.empty() || count == 1) {
    for (int i = 0; i < count; ++i) fn(i);
    return;
  }
  {
    // A worker still inside the last batch's drain() (it found no task, or is about to) reads
    // count_: the new batch's state is written only when none is.
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return draining_ == 0; });
    fn_ = &fn;
    count_ = count;
    next_.store(0, std::memory_order_relaxed);
    finished_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  drain();
  auto all_done = [this, count] { return finished_.load(std::memory_order_acquire) == count; };
  if (!spin_until(all_done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, all_done);
  }
}

void ThreadPool::worker_loop() {
  uint64_t seen = 0;
  for (;;) {
    if (!spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      seen = generation_.load(std::memory_order_relaxed);
      ++draining_;
    }
    drain();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --draining_;
    }
    done_.notify_all();
  }
}

}  // namespace onyx
