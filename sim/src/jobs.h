#pragma once
/// @file
/// Parallel jobs of the simulator's batch programs (gads-bench, gads-datagen;
/// internal to gads::sim): one planner per job and a loop that hands out
/// work items to the jobs' threads.

#include <atomic>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "gads/core/planner.h"

namespace gads::sim {

/// One planner per job, each with its own worker pool: planner_config's
/// num_workers, or when it is 0 (auto) the hardware threads split between
/// the jobs (at least 1 each). The caller owns the planners.
std::vector<std::unique_ptr<Planner>> MakeJobPlanners(const PlannerConfig& planner_config,
                                                      int jobs);

/// Runs body(state, n) once for every item n in [0, count) on `jobs` threads
/// (the calling thread is job 0); each job first makes its own state with
/// make_state(job) and claims items in increasing order. The first
/// exception stops every job from claiming more and is rethrown here after
/// all threads have joined.
template <class MakeState, class Body>
void RunJobs(int jobs, std::size_t count, MakeState make_state, Body body) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&](int job) {
    try {
      auto state = make_state(job);
      for (std::size_t n = next++; n < count; n = next++) body(state, n);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = count;
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker, j);
  worker(0);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace gads::sim
