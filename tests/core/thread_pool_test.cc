#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/thread_pool.h"

namespace gads {
namespace {

TEST(ThreadPool, RunsEveryTaskOnceWithAValidWorkerIndex) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  std::vector<std::atomic<int>> hits(1000);
  std::atomic<bool> bad_worker{false};
  pool.ParallelFor(1000, [&](int task, int worker) {
    if (worker < 0 || worker >= 3) bad_worker = true;
    hits[task]++;
  });
  EXPECT_FALSE(bad_worker);
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(ThreadPool, DefaultsToHardwareThreads) {
  ThreadPool pool(0);
  EXPECT_GE(pool.size(), 1);
}

TEST(ThreadPool, RethrowsTheFirstTaskException) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.ParallelFor(10,
                                [&](int task, int) {
                                  ran++;
                                  if (task == 3) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 10);  // the other tasks still ran
  // The pool is still usable afterwards.
  std::atomic<int> after{0};
  pool.ParallelFor(5, [&](int, int) { after++; });
  EXPECT_EQ(after.load(), 5);
}

TEST(ThreadPool, SeveralCallersShareOnePool) {
  ThreadPool pool(2);
  std::atomic<int> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&] {
      for (int i = 0; i < 20; ++i) pool.ParallelFor(7, [&](int, int) { total++; });
    });
  }
  for (auto& t : callers) t.join();
  EXPECT_EQ(total.load(), 4 * 20 * 7);
}

TEST(ThreadPool, ZeroTasksReturnsImmediately) {
  ThreadPool pool(1);
  bool called = false;
  pool.ParallelFor(0, [&](int, int) { called = true; });
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace gads
