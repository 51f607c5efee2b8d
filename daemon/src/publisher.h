#pragma once
/// @file
/// Publishing the daemon's answers and heartbeats: every frame's one plan_t
/// (stamped, counted, timed) and the status_t. Internal to gads::daemon.

#include <cstdint>
#include <mutex>
#include <string>

#include "gads/core/planner.h"
#include "gads/plan_t.hpp"
#include "gads/status_t.hpp"
#include "job.h"
#include "stats.h"

namespace lcm {
class LCM;
}  // namespace lcm

namespace gads::gadsd {

/// A plan_t carrying only `status` and `message` (no planner result), with
/// the configured method, k and seed of `planner`.
plan_t MakeStatusPlan(const PlannerConfig& planner, std::int8_t status,
                      const std::string& message);

/// Publishes on the bus, one message at a time (serialised by a mutex).
class Publisher {
 public:
  /// `lcm` (the bus), `planner` (its defaults fill status-only plans) and
  /// `stats` (counts each answer) are borrowed and must outlive the
  /// publisher; none may be null. Answers go to <prefix> + `plan_channel`,
  /// heartbeats to `status_channel`.
  Publisher(::lcm::LCM* lcm, const PlannerConfig* planner, std::string plan_channel,
            std::string status_channel, DaemonStats* stats);

  /// Answers `job` with `plan` unless it was answered already (returns
  /// false then): stamps the frame's identity, version and times, counts
  /// `outcome` (planned frames also into the latency window), publishes.
  bool Answer(Job& job, plan_t plan, Outcome outcome);

  /// Answers `job` with a status-only plan (see Answer()).
  bool AnswerStatus(Job& job, std::int8_t status, const std::string& message, Outcome outcome) {
    return Answer(job, StatusPlan(status, message), outcome);
  }

  /// MakeStatusPlan() with this daemon's planner config.
  plan_t StatusPlan(std::int8_t status, const std::string& message) const {
    return MakeStatusPlan(*planner_, status, message);
  }

  /// Publishes a heartbeat on the status channel.
  void PublishStatus(const status_t& status);

 private:
  void PublishPlan(const std::string& channel, const plan_t& plan);

  ::lcm::LCM* const lcm_;
  const PlannerConfig* const planner_;
  const std::string plan_channel_;
  const std::string status_channel_;
  DaemonStats* const stats_;
  std::mutex publish_mutex_;
};

}  // namespace gads::gadsd
