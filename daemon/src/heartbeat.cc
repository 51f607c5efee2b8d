#include "heartbeat.h"

#include <exception>
#include <utility>

#include <spdlog/spdlog.h>

#include "gads/core/check.h"
#include "gads/daemon/daemon.h"
#include "gads/lcm_client/lcm_convert.h"

namespace gads::gadsd {

Heartbeat::Heartbeat(Info info, const DaemonStats* stats, const Scheduler* scheduler,
                     const SessionStore* sessions, Publisher* publisher)
    : info_(std::move(info)),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(info_.period_s))),
      stats_(stats),
      scheduler_(scheduler),
      sessions_(sessions),
      publisher_(publisher) {
  GADS_INVARIANT(stats_ != nullptr && scheduler_ != nullptr && sessions_ != nullptr &&
                     publisher_ != nullptr,
                 "Heartbeat: stats, scheduler, sessions and publisher must not be null");
}

void Heartbeat::Start(Clock::time_point now) {
  start_time_ = now;
  start_utime_ = NowUtime();
  next_ = now;
}

status_t Heartbeat::MakeStatus() const {
  status_t s{};
  s.utime = NowUtime();
  s.daemon_version = DaemonVersion();
  s.uptime_s = std::chrono::duration<double>(Clock::now() - start_time_).count();
  s.start_utime = start_utime_;
  stats_->Fill(&s);
  s.sessions_active = sessions_->size();
  s.sessions_expired = sessions_->expired();
  s.sessions_evicted = sessions_->evicted();
  s.queue_depth = scheduler_->queue_depth();
  s.in_flight = scheduler_->in_flight();
  s.num_workers = info_.num_workers;
  s.planning_threads = info_.planning_threads;
  s.config_digest = info_.config_digest;
  return s;
}

void Heartbeat::PublishIfDue(Clock::time_point now) {
  if (now < next_) return;
  PublishNow();
  next_ += period_;
  if (next_ < now) next_ = now + period_;
}

void Heartbeat::PublishNow(const char* what) {
  try {
    publisher_->PublishStatus(MakeStatus());
  } catch (const std::exception& e) {
    spdlog::error("gadsd: {}: {}", what, e.what());
  }
}

}  // namespace gads::gadsd
