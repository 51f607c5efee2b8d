#include "gads/core/thread_pool.h"

#include <exception>

#include "gads/core/check.h"

namespace gads {

struct ThreadPool::Job {
  const std::function<void(int, int)>* fn = nullptr;
  int remaining = 0;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable done;
};

ThreadPool::ThreadPool(int num_workers) {
  GADS_THROW_UNLESS(num_workers >= 0, "num_workers = " << num_workers << ": must be >= 0");
  if (num_workers == 0) {
    num_workers = static_cast<int>(std::thread::hardware_concurrency());
    if (num_workers <= 0) num_workers = 1;
  }
  workers_.reserve(num_workers);
  for (int i = 0; i < num_workers; ++i) {
    workers_.emplace_back([this, i] { WorkerLoop(i); });
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_available_.notify_all();
  for (auto& worker : workers_) worker.join();
}

void ThreadPool::ParallelFor(int count, const std::function<void(int, int)>& fn) {
  if (count <= 0) return;
  Job job;
  job.fn = &fn;
  job.remaining = count;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int task = 0; task < count; ++task) queue_.emplace_back(&job, task);
  }
  work_available_.notify_all();
  std::unique_lock<std::mutex> lock(job.mutex);
  job.done.wait(lock, [&job] { return job.remaining == 0; });
  if (job.error) std::rethrow_exception(job.error);
}

void ThreadPool::WorkerLoop(int worker) {
  for (;;) {
    std::pair<Job*, int> item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_available_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      item = queue_.front();
      queue_.pop_front();
    }
    Job* job = item.first;
    std::exception_ptr error;
    try {
      (*job->fn)(item.second, worker);
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(job->mutex);
    if (error && !job->error) job->error = error;
    if (--job->remaining == 0) job->done.notify_all();
  }
}

}  // namespace gads
