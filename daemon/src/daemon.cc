// The planner daemon: the public Daemon wires its parts together (each in
// its own file under daemon/src/):
//   receiver   receive and validate (the LCM callback, receive thread)
//   scheduler  the latest-frame mailbox and the frames in flight
//   planning   the planner and the planning threads
//   publisher  every answer and heartbeat on the bus
//   stats, heartbeat   counters, latency window, status_t
#include "gads/daemon/daemon.h"

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include "gads/config/version.h"
#include "gads/core/check.h"
#include "gads/core/validate.h"
#include "heartbeat.h"
#include "planning.h"
#include "publisher.h"
#include "receiver.h"
#include "scheduler.h"
#include "sd_notify.h"
#include "session_store.h"
#include "stats.h"

namespace gads {

const char* DaemonVersion() {
  static const std::string version = std::string(kGadsVersion) + " (git " + kGadsGitDescribe + ")";
  return version.c_str();
}

void SetDaemonLogLevel(const std::string& level) {
  DaemonConfig probe;
  probe.log_level = level;
  std::string error;
  GADS_THROW_UNLESS(probe.IsValid(&error), error);
  spdlog::set_level(spdlog::level::from_str(level));
}

using gadsd::Clock;

namespace {

// sd_notify(3) of `state` when $NOTIFY_SOCKET is set; a failure is logged,
// never fatal (the daemon serves either way).
void Notify(const std::string& state) {
  std::string error;
  if (gadsd::SdNotify(state, &error) == gadsd::NotifyResult::kFailed) {
    spdlog::warn("gadsd: systemd notification failed: {}", error);
  }
}

}  // namespace

// The parts, in construction order (each borrows only parts built before
// it); destroyed in reverse.
struct Daemon::Impl {
  Impl(const GadsdConfig& c, ::lcm::LCM* bus, std::unique_ptr<QualityModel> model)
      : config(c),
        lcm(bus),
        stats(config.daemon.latency_window),
        publisher(lcm, &config.planner, config.daemon.plan_channel, config.daemon.status_channel,
                  &stats),
        sessions(config.daemon.session_capacity,
                 std::chrono::duration_cast<Clock::duration>(
                     std::chrono::duration<double>(config.daemon.session_timeout))),
        planner(config.planner, std::move(model), config.daemon.limits(), &sessions),
        scheduler(config.daemon.max_robots, &publisher),
        heartbeat({config.daemon.heartbeat_period, config.daemon.planning_threads,
                   planner.planner().num_workers(), ConfigDigest(config)},
                  &stats, &scheduler, &sessions, &publisher),
        receiver(lcm, &config.daemon, &stats, &publisher, &scheduler, &sessions),
        planning_threads(&scheduler, &planner, &publisher) {}

  // The receive thread: the bus, session expiry, the heartbeat, the stashed
  // errors.
  void ReceiveLoop() {
    while (!stopping.load()) {
      receiver.HandleBus();
      const Clock::time_point now = Clock::now();
      sessions.Expire(now);
      heartbeat.PublishIfDue(now);
      stats.ReportStashedErrors();
    }
  }

  const GadsdConfig config;
  ::lcm::LCM* const lcm;  // borrowed
  gadsd::DaemonStats stats;
  gadsd::Publisher publisher;
  gadsd::SessionStore sessions;
  gadsd::JobPlanner planner;
  gadsd::Scheduler scheduler;
  gadsd::Heartbeat heartbeat;
  gadsd::Receiver receiver;
  gadsd::PlanningThreads planning_threads;

  std::thread receive_thread;
  std::atomic<bool> stopping{false};
  bool started = false;
  bool stopped = false;
  bool stop_result = true;
};

Daemon::Daemon(const GadsdConfig& config, ::lcm::LCM* lcm, std::unique_ptr<QualityModel> model) {
  ThrowIfInvalid(config, "gadsd config");
  GADS_INVARIANT(lcm != nullptr, "daemon: lcm must not be null");
  GADS_THROW_UNLESS(lcm->good(), "daemon: the LCM instance is not usable (bad URL or no network)");
  impl_ = std::make_unique<Impl>(config, lcm, std::move(model));
}

Daemon::~Daemon() {
  Stop();
  impl_->planning_threads.Join();
}

void Daemon::Start() {
  Impl& d = *impl_;
  GADS_INVARIANT(!d.started, "daemon: Start() called twice");
  d.started = true;
  d.heartbeat.Start(Clock::now());
  d.receiver.Subscribe();
  d.planning_threads.Start(d.config.daemon.planning_threads);
  d.receive_thread = std::thread([&d] { d.ReceiveLoop(); });
  spdlog::info("gadsd {}: serving {} (+ prefixes) with {} planning thread(s), {} workers",
               DaemonVersion(), d.config.daemon.depth_channel, d.config.daemon.planning_threads,
               d.planner.planner().num_workers());
  // Subscribed, workers and threads up: tell systemd (Type=notify), if it asked.
  Notify("READY=1\nSTATUS=serving " + d.config.daemon.depth_channel + " with " +
         std::to_string(d.planner.planner().num_workers()) + " workers");
}

bool Daemon::Stop() {
  Impl& d = *impl_;
  if (!d.started || d.stopped) return d.stop_result;
  d.stopped = true;
  Notify("STOPPING=1\nSTATUS=stopping: answering the plans in flight");
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(d.config.daemon.shutdown_grace));
  d.stopping = true;
  if (d.receive_thread.joinable()) d.receive_thread.join();
  d.receiver.Unsubscribe();
  const int abandoned = d.scheduler.Shutdown(deadline, d.config.daemon.shutdown_grace);
  d.heartbeat.PublishNow("final heartbeat");
  d.stats.ReportStashedErrors();
  d.stop_result = abandoned == 0;
  spdlog::info("gadsd: stopped ({} plan(s) abandoned)", abandoned);
  return d.stop_result;
}

status_t Daemon::Status() const { return impl_->heartbeat.MakeStatus(); }

const std::string& Daemon::config_digest() const { return impl_->heartbeat.config_digest(); }

const Planner& Daemon::planner() const { return impl_->planner.planner(); }

}  // namespace gads
