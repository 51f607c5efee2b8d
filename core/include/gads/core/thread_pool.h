#pragma once
/// @file
/// One long-lived pool of worker threads (as Ceres' Context). Work is
/// handed out as ParallelFor jobs; every task learns the index of the worker
/// running it, so callers keep per-worker scratch indexed by worker. Several
/// threads may call ParallelFor at once.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gads {

/// A fixed set of worker threads that run ParallelFor jobs.
class ThreadPool {
 public:
  /// Starts `num_workers` threads (0: std::thread::hardware_concurrency()).
  explicit ThreadPool(int num_workers);
  /// Joins all workers; pending tasks are run first.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Number of worker threads.
  int size() const { return static_cast<int>(workers_.size()); }

  /// Runs fn(task, worker) for task in [0, count) on the workers and waits.
  /// worker is in [0, size()). The first exception thrown by a task is
  /// rethrown here after all tasks have finished.
  void ParallelFor(int count, const std::function<void(int task, int worker)>& fn);

 private:
  struct Job;
  void WorkerLoop(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_available_;
  std::deque<std::pair<Job*, int>> queue_;  // (job, task); jobs owned by callers
  bool stopping_ = false;
};

}  // namespace gads
