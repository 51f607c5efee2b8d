#include "publisher.h"

#include <utility>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include "gads/core/check.h"
#include "gads/daemon/daemon.h"
#include "gads/lcm_client/lcm_convert.h"

namespace gads::gadsd {

plan_t MakeStatusPlan(const PlannerConfig& planner, std::int8_t status,
                      const std::string& message) {
  PlanResult empty;
  empty.method = planner.method;
  empty.k = planner.k;
  empty.seed = planner.seed;
  plan_t plan = PlanResultToLcm(empty);
  plan.status = status;
  plan.message = message;
  plan.has_grasp = false;
  return plan;
}

Publisher::Publisher(::lcm::LCM* lcm, const PlannerConfig* planner, std::string plan_channel,
                     std::string status_channel, DaemonStats* stats)
    : lcm_(lcm),
      planner_(planner),
      plan_channel_(std::move(plan_channel)),
      status_channel_(std::move(status_channel)),
      stats_(stats) {
  GADS_INVARIANT(lcm_ != nullptr && planner_ != nullptr && stats_ != nullptr,
                 "Publisher: lcm, planner and stats must not be null");
}

bool Publisher::Answer(Job& job, plan_t plan, Outcome outcome) {
  if (job.answered.exchange(true)) return false;
  plan.request_id = job.frame.request_id;
  plan.frame_utime = job.frame.utime;
  plan.robot = job.frame.robot;
  plan.camera = job.frame.camera;
  plan.stage = job.frame.stage;
  plan.daemon_version = DaemonVersion();
  plan.timing.daemon_ms = MsSince(job.received);
  plan.utime = NowUtime();
  stats_->Count(outcome);
  if (outcome == Outcome::kOk || outcome == Outcome::kPlannerStatus) {
    stats_->RecordLatency(plan.timing.daemon_ms);
  }
  PublishPlan(job.prefix + plan_channel_, plan);
  spdlog::debug("gadsd: {}{} request {} ({}) -> {} in {:.1f} ms: {}", job.prefix,
                job.frame.robot, job.frame.request_id, StageName(job.frame.stage),
                LcmStatusName(plan.status), plan.timing.daemon_ms, plan.message);
  return true;
}

void Publisher::PublishPlan(const std::string& channel, const plan_t& plan) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (lcm_->publish(channel, &plan) != 0) {
    spdlog::warn("gadsd: publishing on {} failed", channel);
  }
}

void Publisher::PublishStatus(const status_t& status) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (lcm_->publish(status_channel_, &status) != 0) {
    spdlog::warn("gadsd: publishing on {} failed", status_channel_);
  }
}

}  // namespace gads::gadsd
