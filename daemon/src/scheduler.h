#pragma once
/// @file
/// Mailbox and scheduling: valid frames wait in a per-robot latest-frame
/// mailbox (a superseded frame is answered DROPPED) until a planning thread
/// takes them; the frames being planned are tracked so that Shutdown() can
/// give them a grace period and answer the rest. Internal to gads::daemon.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <set>

#include "gads/daemon/mailbox.h"
#include "job.h"
#include "publisher.h"

namespace gads::gadsd {

/// The mailbox plus the set of frames in flight. Thread-safe.
class Scheduler {
 public:
  /// `max_robots` >= 1: robots with a frame waiting at once. `publisher`
  /// (borrowed, not null, must outlive the scheduler) answers the frames
  /// the scheduler turns away.
  Scheduler(int max_robots, Publisher* publisher);

  /// Queues `job` as its robot's waiting frame. Answers (and counts) the
  /// frame it supersedes DROPPED, or `job` itself DROPPED when max_robots
  /// other robots have frames waiting, or SHUTTING_DOWN after Shutdown().
  void Submit(const JobPtr& job);

  /// Blocks until a frame is waiting (returns it, now in flight) or the
  /// scheduler shuts down (returns nullopt).
  std::optional<JobPtr> Take();

  /// `job`, taken by Take(), is answered and no longer in flight.
  void Finish(const JobPtr& job);

  /// Closes the mailbox and answers the waiting frames SHUTTING_DOWN, waits
  /// until `deadline` for the frames in flight to finish and answers the
  /// rest SHUTTING_DOWN (naming `grace_s`). Returns how many were
  /// abandoned (their plans still run; their late answers are not sent).
  int Shutdown(Clock::time_point deadline, double grace_s);

  /// Robots with a frame waiting.
  int queue_depth() const { return mailbox_.size(); }
  /// Frames being planned.
  int in_flight() const;

 private:
  const int max_robots_;
  Publisher* const publisher_;
  LatestMailbox<JobPtr> mailbox_;
  mutable std::mutex flight_mutex_;
  std::condition_variable flight_cv_;
  std::set<JobPtr> in_flight_;
};

}  // namespace gads::gadsd
