#pragma once
/// @file
/// Planning: turns a queued frame into its plan (the overview, or the
/// second sight from its remembered overview), and the planning threads
/// that take frames from the scheduler, plan and answer them. Internal to
/// gads::daemon.

#include <memory>
#include <thread>
#include <vector>

#include "gads/core/planner.h"
#include "gads/core/quality_model.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/plan_t.hpp"
#include "job.h"
#include "publisher.h"
#include "scheduler.h"
#include "session_store.h"

namespace gads::gadsd {

/// The daemon's planner and what it does with one frame.
class JobPlanner {
 public:
  /// Builds the planner from `config` (copied) with `model` (owned from now
  /// on; nullptr = analytic). `sessions` (borrowed, not null, must outlive
  /// this) remembers overviews for their second sight.
  JobPlanner(const PlannerConfig& config, std::unique_ptr<QualityModel> model,
             const FrameLimits& limits, SessionStore* sessions);

  /// Plans `job` and sets `*outcome` (not null). Never throws: an
  /// InputError becomes INVALID_FRAME, an InvariantError (a bug) and any
  /// other exception INTERNAL_ERROR (logged).
  plan_t Plan(Job& job, Outcome* outcome);

  /// The planner (owned).
  const Planner& planner() const { return *planner_; }

 private:
  PlanResult PlanOverview(const Job& job, const DecodedFrame& frame);
  PlanResult PlanSecondSight(const Job& job, const DecodedFrame& frame);
  /// A frame with a pose whose table faces down in W: throws InputError
  /// (an invalid frame) when its quaternion reads as x,y,z,w (the ROS order
  /// mistake), else appends the warning to the result's message and logs it.
  static void CheckFramePose(const Job& job, const DecodedFrame& frame, PlanResult* result);

  const PlannerConfig config_;
  const FrameLimits limits_;
  SessionStore* const sessions_;
  std::unique_ptr<Planner> planner_;
};

/// The `daemon.planning_threads` threads: each takes a frame from the
/// scheduler, plans it and publishes the answer, until the scheduler shuts
/// down.
class PlanningThreads {
 public:
  /// All borrowed, not null, must outlive the threads (Join()).
  PlanningThreads(Scheduler* scheduler, JobPlanner* planner, Publisher* publisher);
  /// Joins the threads (they end once the scheduler shut down).
  ~PlanningThreads() { Join(); }
  PlanningThreads(const PlanningThreads&) = delete;
  PlanningThreads& operator=(const PlanningThreads&) = delete;

  /// Starts `count` threads.
  void Start(int count);
  /// Waits for every thread to end (after Scheduler::Shutdown()).
  void Join();

 private:
  void Loop();
  void PlanAndAnswer(const JobPtr& job);

  Scheduler* const scheduler_;
  JobPlanner* const planner_;
  Publisher* const publisher_;
  std::vector<std::thread> threads_;
};

}  // namespace gads::gadsd
