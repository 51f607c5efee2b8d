#pragma once
/// @file
/// The heartbeat: the status_t built from the statistics, the scheduler and
/// the planner, published every daemon.heartbeat_period by the receive
/// thread. Internal to gads::daemon.

#include <cstdint>
#include <string>

#include "gads/status_t.hpp"
#include "job.h"
#include "publisher.h"
#include "scheduler.h"
#include "session_store.h"
#include "stats.h"

namespace gads::gadsd {

/// Builds and publishes heartbeats.
class Heartbeat {
 public:
  /// What a heartbeat reports besides the statistics.
  struct Info {
    double period_s = 1.0;      ///< daemon.heartbeat_period
    int planning_threads = 1;   ///< daemon.planning_threads
    int num_workers = 1;        ///< the planner's worker threads
    std::string config_digest;  ///< ConfigDigest() of the config in use
  };

  /// `stats`, `scheduler`, `sessions` and `publisher` are borrowed (not
  /// null; must outlive the heartbeat).
  Heartbeat(Info info, const DaemonStats* stats, const Scheduler* scheduler,
            const SessionStore* sessions, Publisher* publisher);

  /// Uptime counts from `now` (start_utime: the wall clock now); the next
  /// heartbeat is due at once.
  void Start(Clock::time_point now);

  /// The heartbeat as it would be published now.
  status_t MakeStatus() const;

  /// Publishes a heartbeat when one is due at `now` (never throws: errors
  /// are logged).
  void PublishIfDue(Clock::time_point now);

  /// Publishes a heartbeat now (never throws: errors are logged under
  /// `what`, a literal).
  void PublishNow(const char* what = "heartbeat");

  /// ConfigDigest() of the config in use.
  const std::string& config_digest() const { return info_.config_digest; }

 private:
  const Info info_;
  const Clock::duration period_;
  const DaemonStats* const stats_;
  const Scheduler* const scheduler_;
  const SessionStore* const sessions_;
  Publisher* const publisher_;
  Clock::time_point start_time_ = Clock::now();
  std::int64_t start_utime_ = 0;
  Clock::time_point next_ = Clock::now();  // receive thread only
};

}  // namespace gads::gadsd
