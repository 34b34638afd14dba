// The tile workers' pool: every task of a batch runs exactly once and is finished when run()
// returns, over thousands of back-to-back batches of every size (the syncs of a multipass frame),
// with tasks of uneven length, so late workers and the next batch's setup overlap.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "raster/thread_pool.hpp"

namespace onyx {
namespace {

TEST(ThreadPool, EveryTaskRunsOnceAndIsDoneWhenRunReturns) {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    std::vector<std::atomic<int>> runs(64);
    for (int batch = 0; batch < 1500; ++batch) {
      const int count = 1 + batch % 64;
      for (int i = 0; i < count; ++i) runs[static_cast<size_t>(i)].store(0);
      pool.run(count, [&](int task) {
        if (task % 7 == batch % 7) std::this_thread::sleep_for(std::chrono::microseconds(20));
        runs[static_cast<size_t>(task)].fetch_add(1);
      });
      for (int i = 0; i < count; ++i)
        ASSERT_EQ(runs[static_cast<size_t>(i)].load(), 1) << threads << " threads, batch " << batch << ", task " << i;
    }
  }
}

TEST(ThreadPool, AFunctionThatEndsWithItsBatchIsNotCalledAfterwards) {
  ThreadPool pool(3);
  std::atomic<int> total{0};
  for (int batch = 0; batch < 2000; ++batch) {
    // A new function object per batch, destroyed when run() returns: a worker that called it
    // late would read a dead object (the sanitizer build sees it).
    auto counter = std::make_unique<std::atomic<int>>(0);
    const std::function<void(int)> fn = [c = counter.get()](int) { c->fetch_add(1); };
    pool.run(5, fn);
    ASSERT_EQ(counter->load(), 5);
    total += counter->load();
  }
  EXPECT_EQ(total.load(), 10000);
}

}  // namespace
}  // namespace onyx
