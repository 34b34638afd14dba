// A fixed pool of worker threads that runs a batch of independent tasks (tiles). Which worker
// runs which tile does not matter: a tile's work touches only that tile's pixels and counters.
// Multipass rendering syncs often with little work per batch, so idle workers spin briefly
// (yielding) before they sleep, and the caller spins briefly before it sleeps on completion.
// A batch is done when its tasks are, not when every worker has seen it: on a loaded machine a
// worker the scheduler has not run yet would otherwise hold up every sync (the bathroom's
// thousand occlusion queries) for a time slice each, and two threads ran slower than one.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace onyx {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // threads >= 1; the calling thread is one of them
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs fn(task) for task in [0, count) and returns when all are done.
  void run(int count, const std::function<void(int)>& fn);

 private:
  void worker_loop();
  void drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* fn_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> finished_{0};  // tasks of the current batch done
  int draining_ = 0;              // workers inside drain() (guarded by mutex_)
  bool stop_ = false;
};

}  // namespace onyx
