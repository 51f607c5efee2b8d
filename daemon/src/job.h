#pragma once
/// @file
/// What the daemon's parts (receiver, scheduler, planning, publisher,
/// heartbeat) pass between them: one frame on its way through the daemon,
/// and which counter its answer increments. Internal to gads::daemon.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "gads/core/planner.h"
#include "gads/core/pose.h"
#include "gads/depth_frame_t.hpp"

namespace gads::gadsd {

/// The daemon's clock (monotonic).
using Clock = std::chrono::steady_clock;

/// Milliseconds from `t0` to `t1`.
inline double MsSince(Clock::time_point t0, Clock::time_point t1 = Clock::now()) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

/// What the second sight of a request needs from its overview.
struct Session {
  ApproachDirection direction;   ///< the overview's chosen direction
  Pose X_WV = Pose::Identity();  ///< the overview's viewpoint
  PlanOptions options;           ///< method, k, seed the overview used
};

/// Which status_t counter an answer increments (docs/protocol.md).
enum class Outcome {
  kOk,              ///< frames_ok + frames_planned
  kPlannerStatus,   ///< frames_planned (NO_TABLE, NO_OBJECTS, NO_GRASP)
  kDropped,         ///< frames_dropped
  kInvalid,         ///< rejected_invalid
  kTooLarge,        ///< rejected_too_large
  kUnknownRequest,  ///< rejected_unknown_request
  kTooManyRobots,   ///< rejected_too_many_robots
  kFailed,          ///< frames_failed (INTERNAL_ERROR)
  kAborted,         ///< frames_aborted (SHUTTING_DOWN)
};

/// One frame on its way through the daemon. Shared (JobPtr) between the
/// receive thread, the mailbox, a planning thread and Stop(); `answered`
/// makes sure it is answered exactly once.
struct Job {
  std::string prefix;              ///< channel prefix of the robot
  std::string key;                 ///< mailbox key: prefix + robot
  depth_frame_t frame;             ///< decoded; header validated once queued
  Clock::time_point received;      ///< when the receive thread got it
  std::optional<Session> session;  ///< SECOND_SIGHT: its overview
  std::atomic<bool> answered{false};  ///< set by the one Answer()
};
/// Jobs are shared between threads.
using JobPtr = std::shared_ptr<Job>;

}  // namespace gads::gadsd
