#include "gads/daemon/daemon.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <list>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include "gads/core/check.h"
#include "gads/core/validate.h"
#include "gads/daemon/lcm_convert.h"
#include "gads/daemon/mailbox.h"
#include "gads/plan_t.hpp"

#ifndef GADS_VERSION
#define GADS_VERSION "unknown"
#endif

namespace gads {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0, Clock::time_point t1 = Clock::now()) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// What the second sight of a request needs from its overview.
struct Session {
  ApproachDirection direction;
  Pose X_WV = Pose::Identity();
  PlanOptions options;
};

// Overview plans remembered for their second sight, least recently used
// evicted first.
class SessionStore {
 public:
  explicit SessionStore(int capacity) : capacity_(static_cast<size_t>(capacity)) {}

  void Put(const std::string& key, const Session& session) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(key);
    if (it != index_.end()) {
      lru_.erase(it->second);
      index_.erase(it);
    }
    lru_.emplace_front(key, session);
    index_[key] = lru_.begin();
    while (lru_.size() > capacity_) {
      index_.erase(lru_.back().first);
      lru_.pop_back();
    }
  }

  std::optional<Session> Get(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(key);
    if (it == index_.end()) return std::nullopt;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->second;
  }

 private:
  const size_t capacity_;
  std::mutex mutex_;
  std::list<std::pair<std::string, Session>> lru_;
  std::unordered_map<std::string, std::list<std::pair<std::string, Session>>::iterator> index_;
};

// Which counter an answer increments.
enum class Outcome {
  kOk, kPlannerStatus, kDropped, kInvalid, kTooLarge, kUnknownRequest, kTooManyRobots,
  kFailed, kAborted,
};

// One frame on its way through the daemon.
struct Job {
  std::string prefix;         // channel prefix of the robot
  std::string key;            // mailbox key: prefix + robot
  depth_frame_t frame;        // decoded; header validated once queued
  Clock::time_point received;
  std::optional<Session> session;  // SECOND_SIGHT: its overview
  std::atomic<bool> answered{false};
};
using JobPtr = std::shared_ptr<Job>;

constexpr size_t kMaxRobotsSeen = 1024;

}  // namespace

const char* DaemonVersion() { return GADS_VERSION; }

struct Daemon::Impl {
  Impl(const GadsdConfig& c, ::lcm::LCM* bus, std::unique_ptr<QualityModel> model)
      : config(c),
        lcm(bus),
        limits(c.daemon.limits()),
        digest(ConfigDigest(c)),
        mailbox(c.daemon.max_robots),
        sessions(c.daemon.session_capacity) {
    GADS_THROW_UNLESS(lcm != nullptr, "daemon: lcm must not be null");
    GADS_THROW_UNLESS(lcm->good(), "daemon: the LCM instance is not usable (bad URL or no network)");
    planner = std::make_unique<Planner>(config.planner, std::move(model));
    latencies.reserve(static_cast<size_t>(config.daemon.latency_window));
  }

  // ------------------------------------------------------------ publishing

  void PublishPlan(const std::string& channel, const plan_t& plan) {
    std::lock_guard<std::mutex> lock(publish_mutex);
    if (lcm->publish(channel, &plan) != 0) {
      spdlog::warn("gadsd: publishing on {} failed", channel);
    }
  }

  void PublishStatus() {
    const status_t status = MakeStatus();
    std::lock_guard<std::mutex> lock(publish_mutex);
    if (lcm->publish(config.daemon.status_channel, &status) != 0) {
      spdlog::warn("gadsd: publishing on {} failed", config.daemon.status_channel);
    }
  }

  // A plan message carrying only a status (no planner result).
  plan_t StatusPlan(std::int8_t status, const std::string& message) const {
    PlanResult empty;
    empty.method = config.planner.method;
    empty.k = config.planner.k;
    empty.seed = config.planner.seed;
    plan_t plan = PlanResultToLcm(empty);
    plan.status = status;
    plan.message = message;
    plan.has_grasp = false;
    return plan;
  }

  void Count(Outcome outcome) {
    switch (outcome) {
      case Outcome::kOk: ++frames_ok; ++frames_planned; break;
      case Outcome::kPlannerStatus: ++frames_planned; break;
      case Outcome::kDropped: ++frames_dropped; break;
      case Outcome::kInvalid: ++rejected_invalid; break;
      case Outcome::kTooLarge: ++rejected_too_large; break;
      case Outcome::kUnknownRequest: ++rejected_unknown_request; break;
      case Outcome::kTooManyRobots: ++rejected_too_many_robots; break;
      case Outcome::kFailed: ++frames_failed; break;
      case Outcome::kAborted: ++frames_aborted; break;
    }
  }

  // Publishes the one answer of `job` unless it was answered already.
  bool Answer(Job& job, plan_t plan, Outcome outcome) {
    if (job.answered.exchange(true)) return false;
    plan.request_id = job.frame.request_id;
    plan.frame_utime = job.frame.utime;
    plan.robot = job.frame.robot;
    plan.camera = job.frame.camera;
    plan.stage = job.frame.stage;
    plan.daemon_version = DaemonVersion();
    plan.timing.daemon_ms = MsSince(job.received);
    plan.utime = NowUtime();
    Count(outcome);
    if (outcome == Outcome::kOk || outcome == Outcome::kPlannerStatus) {
      RecordLatency(plan.timing.daemon_ms);
    }
    PublishPlan(job.prefix + config.daemon.plan_channel, plan);
    spdlog::debug("gadsd: {}{} request {} ({}) -> {} in {:.1f} ms: {}", job.prefix,
                  job.frame.robot, job.frame.request_id, StageName(job.frame.stage),
                  LcmStatusName(plan.status), plan.timing.daemon_ms, plan.message);
    return true;
  }

  void RecordLatency(double ms) {
    std::lock_guard<std::mutex> lock(latency_mutex);
    const size_t window = static_cast<size_t>(config.daemon.latency_window);
    if (latencies.size() < window) {
      latencies.push_back(ms);
    } else {
      latencies[latency_next] = ms;
    }
    latency_next = (latency_next + 1) % window;
  }

  // --------------------------------------------------------------- receive

  void OnDepth(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    // Nothing may escape into LCM's dispatch: stash and report instead.
    try {
      HandleDepth(rbuf->data, rbuf->data_size, channel);
    } catch (const std::exception& e) {
      Stash(std::string("depth callback: ") + e.what());
    } catch (...) {
      Stash("depth callback: unknown exception");
    }
  }

  void Stash(const std::string& error) {
    ++frames_failed;
    std::lock_guard<std::mutex> lock(error_mutex);
    if (stashed_errors.size() < 100) stashed_errors.push_back(error);
  }

  void ReportStashedErrors() {
    std::vector<std::string> errors;
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      errors.swap(stashed_errors);
    }
    for (const auto& e : errors) spdlog::error("gadsd: {}", e);
  }

  void NoteRobot(const std::string& key) {
    std::lock_guard<std::mutex> lock(robots_mutex);
    if (robots_seen.size() < kMaxRobotsSeen) robots_seen.insert(key);
  }

  static std::string SessionKey(const std::string& mailbox_key, std::int64_t request_id) {
    return mailbox_key + '\x1f' + std::to_string(request_id);
  }

  void HandleDepth(const void* data, std::int64_t size, const std::string& channel) {
    ++frames_received;
    auto job = std::make_shared<Job>();
    job->received = Clock::now();
    job->prefix = ChannelPrefix(channel, config.daemon.depth_channel).value_or("");
    const DecodeResult decoded = DecodeDepthFrame(data, size, limits, &job->frame);
    if (decoded.kind != DecodeResult::Kind::kOk) {
      if (decoded.kind == DecodeResult::Kind::kMalformed) ++decode_failures;
      if (!decoded.peek.has_request_id) {
        ++rejected_decode;
        // Rate-limited: garbage on the bus must not flood the log.
        const auto now = Clock::now();
        if (now - last_decode_warning > std::chrono::seconds(1)) {
          spdlog::warn("gadsd: undecodable message on {} ({} bytes): {} ({} more since the last "
                       "warning)", channel, size, decoded.message, suppressed_decode_warnings);
          last_decode_warning = now;
          suppressed_decode_warnings = 0;
        } else {
          ++suppressed_decode_warnings;
        }
        return;
      }
      // Answer with what could be recovered.
      job->frame = depth_frame_t{};
      job->frame.request_id = decoded.peek.request_id;
      job->frame.utime = decoded.peek.utime;
      job->frame.robot = decoded.peek.has_robot ? decoded.peek.robot : "";
      job->frame.stage = decoded.peek.has_stage ? decoded.peek.stage : 0;
      Answer(*job, StatusPlan(plan_t::STATUS_INVALID_FRAME, decoded.message),
             decoded.kind == DecodeResult::Kind::kTooLarge ? Outcome::kTooLarge
                                                           : Outcome::kInvalid);
      return;
    }
    try {
      job->key = job->prefix + '\x1f' + job->frame.robot;
      const FrameCheck check = CheckDepthFrame(job->frame, limits);
      if (check.kind != FrameCheck::Kind::kOk) {
        Answer(*job, StatusPlan(plan_t::STATUS_INVALID_FRAME, check.message),
               check.kind == FrameCheck::Kind::kTooLarge ? Outcome::kTooLarge : Outcome::kInvalid);
        return;
      }
      NoteRobot(job->key);
      if (job->frame.stage == depth_frame_t::STAGE_SECOND_SIGHT) {
        job->session = sessions.Get(SessionKey(job->key, job->frame.request_id));
        if (!job->session) {
          Answer(*job,
                 StatusPlan(plan_t::STATUS_INVALID_FRAME,
                            "request_id = " + std::to_string(job->frame.request_id) +
                                ": no OVERVIEW plan of robot '" + job->frame.robot +
                                "' with this id is remembered (send the OVERVIEW frame first; "
                                "the daemon keeps the last daemon.session_capacity = " +
                                std::to_string(config.daemon.session_capacity) + ")"),
                 Outcome::kUnknownRequest);
          return;
        }
      }
      std::optional<JobPtr> other;
      switch (mailbox.Put(job->key, job, &other)) {
        case LatestMailbox<JobPtr>::PutResult::kQueued:
          break;
        case LatestMailbox<JobPtr>::PutResult::kSuperseded:
          Answer(**other,
                 StatusPlan(plan_t::STATUS_DROPPED,
                            "superseded by request " + std::to_string(job->frame.request_id) +
                                " of the same robot before planning started"),
                 Outcome::kDropped);
          break;
        case LatestMailbox<JobPtr>::PutResult::kFull:
          Answer(*job,
                 StatusPlan(plan_t::STATUS_DROPPED,
                            "daemon.max_robots = " + std::to_string(config.daemon.max_robots) +
                                " other robots have frames waiting"),
                 Outcome::kTooManyRobots);
          break;
        case LatestMailbox<JobPtr>::PutResult::kClosed:
          Answer(*job, StatusPlan(plan_t::STATUS_SHUTTING_DOWN, "daemon shutting down"),
                 Outcome::kAborted);
          break;
      }
    } catch (const std::exception& e) {
      Stash(std::string("frame handling: ") + e.what());
      --frames_failed;  // Answer() below counts it
      Answer(*job, StatusPlan(plan_t::STATUS_INTERNAL_ERROR, e.what()), Outcome::kFailed);
    }
  }

  void ReceiveLoop() {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config.daemon.heartbeat_period));
    auto next_heartbeat = Clock::now();
    bool warned = false;
    while (!stopping.load()) {
      const int rc = lcm->handleTimeout(20);
      if (rc < 0) {
        if (!warned) spdlog::error("gadsd: lcm handle failed; retrying");
        warned = true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const auto now = Clock::now();
      if (now >= next_heartbeat) {
        try {
          PublishStatus();
        } catch (const std::exception& e) {
          spdlog::error("gadsd: heartbeat: {}", e.what());
        }
        next_heartbeat += period;
        if (next_heartbeat < now) next_heartbeat = now + period;
      }
      ReportStashedErrors();
    }
  }

  // -------------------------------------------------------------- planning

  // Plans one job; never throws. Sets *outcome.
  plan_t PlanJob(Job& job, Outcome* outcome) {
    const auto t0 = Clock::now();
    try {
      const DecodedFrame frame = DepthFrameToImage(job.frame, limits);
      const double decode_ms = MsSince(t0);
      PlanResult result;
      if (frame.stage == depth_frame_t::STAGE_OVERVIEW) {
        result = planner->Plan(frame.image, frame.X_WC ? &*frame.X_WC : nullptr, frame.options);
        if (result.status == PlanStatus::kOk || result.status == PlanStatus::kNoGrasp) {
          Session session{result.direction, result.X_WV, frame.options};
          session.options.method = result.method;
          session.options.k = result.k;
          session.options.seed = result.seed;
          sessions.Put(SessionKey(job.key, job.frame.request_id), session);
        }
      } else {
        const Session& s = *job.session;
        PlanOptions options = s.options;
        if (frame.options.method) options.method = frame.options.method;
        if (frame.options.k) options.k = frame.options.k;
        if (frame.options.seed) options.seed = frame.options.seed;
        const Pose X_WV = frame.X_WC ? *frame.X_WC : s.X_WV;
        result = planner->PlanSecondSight(frame.image, X_WV, s.direction, options);
      }
      plan_t plan = PlanResultToLcm(result);
      plan.timing.queue_ms = std::chrono::duration<double, std::milli>(t0 - job.received).count();
      plan.timing.decode_ms = decode_ms;
      *outcome = result.status == PlanStatus::kOk ? Outcome::kOk : Outcome::kPlannerStatus;
      return plan;
    } catch (const InputError& e) {
      *outcome = Outcome::kInvalid;
      return StatusPlan(plan_t::STATUS_INVALID_FRAME, e.what());
    } catch (const std::exception& e) {
      *outcome = Outcome::kFailed;
      spdlog::error("gadsd: planning request {} of '{}' failed: {}", job.frame.request_id,
                    job.frame.robot, e.what());
      return StatusPlan(plan_t::STATUS_INTERNAL_ERROR, std::string("planner: ") + e.what());
    } catch (...) {
      *outcome = Outcome::kFailed;
      return StatusPlan(plan_t::STATUS_INTERNAL_ERROR, "planner: unknown exception");
    }
  }

  void PlanningLoop() {
    while (true) {
      std::optional<JobPtr> job = mailbox.Take([&](JobPtr& j) {
        std::lock_guard<std::mutex> lock(flight_mutex);
        in_flight.insert(j);
      });
      if (!job) return;
      Outcome outcome = Outcome::kFailed;
      plan_t plan = PlanJob(**job, &outcome);
      try {
        if (!Answer(**job, std::move(plan), outcome)) {
          spdlog::info("gadsd: plan of request {} finished after it was abandoned",
                       (*job)->frame.request_id);
        }
      } catch (const std::exception& e) {
        spdlog::error("gadsd: answering request {}: {}", (*job)->frame.request_id, e.what());
      }
      {
        std::lock_guard<std::mutex> lock(flight_mutex);
        in_flight.erase(*job);
      }
      flight_cv.notify_all();
    }
  }

  // ---------------------------------------------------------------- status

  status_t MakeStatus() const {
    status_t s{};
    s.utime = NowUtime();
    s.daemon_version = DaemonVersion();
    s.uptime_s = std::chrono::duration<double>(Clock::now() - start_time).count();
    s.frames_received = frames_received.load();
    s.frames_planned = frames_planned.load();
    s.frames_ok = frames_ok.load();
    s.frames_dropped = frames_dropped.load();
    s.frames_failed = frames_failed.load();
    s.frames_aborted = frames_aborted.load();
    s.rejected_decode = rejected_decode.load();
    s.rejected_invalid = rejected_invalid.load();
    s.rejected_too_large = rejected_too_large.load();
    s.rejected_unknown_request = rejected_unknown_request.load();
    s.rejected_too_many_robots = rejected_too_many_robots.load();
    s.frames_rejected = s.rejected_decode + s.rejected_invalid + s.rejected_too_large +
                        s.rejected_unknown_request + s.rejected_too_many_robots;
    s.decode_failures = decode_failures.load();
    s.queue_depth = mailbox.size();
    {
      std::lock_guard<std::mutex> lock(flight_mutex);
      s.in_flight = static_cast<std::int32_t>(in_flight.size());
    }
    {
      std::lock_guard<std::mutex> lock(robots_mutex);
      s.num_robots = static_cast<std::int32_t>(robots_seen.size());
    }
    std::vector<double> window;
    {
      std::lock_guard<std::mutex> lock(latency_mutex);
      window = latencies;
    }
    s.latency_mean_ms = 0;
    s.latency_p95_ms = 0;
    if (!window.empty()) {
      double sum = 0;
      for (double v : window) sum += v;
      s.latency_mean_ms = sum / window.size();
      const size_t idx = static_cast<size_t>(std::ceil(0.95 * window.size())) - 1;
      std::nth_element(window.begin(), window.begin() + idx, window.end());
      s.latency_p95_ms = window[idx];
    }
    s.num_workers = planner->num_workers();
    s.planning_threads = config.daemon.planning_threads;
    s.config_digest = digest;
    return s;
  }

  // ----------------------------------------------------------------- state

  GadsdConfig config;
  ::lcm::LCM* lcm;
  FrameLimits limits;
  std::string digest;
  std::unique_ptr<Planner> planner;
  LatestMailbox<JobPtr> mailbox;
  SessionStore sessions;

  std::mutex publish_mutex;
  ::lcm::Subscription* subscription = nullptr;
  std::thread receive_thread;
  std::vector<std::thread> planning_threads;
  std::atomic<bool> stopping{false};
  bool started = false;
  bool stopped = false;
  bool stop_result = true;
  Clock::time_point start_time = Clock::now();

  mutable std::mutex flight_mutex;
  std::condition_variable flight_cv;
  std::set<JobPtr> in_flight;

  mutable std::mutex robots_mutex;
  std::set<std::string> robots_seen;

  mutable std::mutex latency_mutex;
  std::vector<double> latencies;
  size_t latency_next = 0;

  std::mutex error_mutex;
  std::vector<std::string> stashed_errors;
  Clock::time_point last_decode_warning{};  // receive thread only
  std::int64_t suppressed_decode_warnings = 0;

  std::atomic<std::int64_t> frames_received{0}, frames_planned{0}, frames_ok{0},
      frames_dropped{0}, frames_failed{0}, frames_aborted{0}, rejected_decode{0},
      rejected_invalid{0}, rejected_too_large{0}, rejected_unknown_request{0},
      rejected_too_many_robots{0}, decode_failures{0};
};

Daemon::Daemon(const GadsdConfig& config, ::lcm::LCM* lcm, std::unique_ptr<QualityModel> model) {
  ThrowIfInvalid(config, "gadsd config");
  spdlog::set_level(spdlog::level::from_str(config.daemon.log_level));
  impl_ = std::make_unique<Impl>(config, lcm, std::move(model));
}

Daemon::~Daemon() {
  Stop();
  for (auto& t : impl_->planning_threads) {
    if (t.joinable()) t.join();
  }
}

void Daemon::Start() {
  Impl& d = *impl_;
  GADS_THROW_UNLESS(!d.started, "daemon: Start() called twice");
  d.started = true;
  d.start_time = Clock::now();
  // LCM anchors the regex: any prefix followed by the depth channel name.
  d.subscription = d.lcm->subscribe(".*" + d.config.daemon.depth_channel, &Impl::OnDepth, &d);
  GADS_THROW_UNLESS(d.subscription != nullptr, "daemon: subscribing to "
                                                   << d.config.daemon.depth_channel << " failed");
  for (int i = 0; i < d.config.daemon.planning_threads; ++i) {
    d.planning_threads.emplace_back([&d] { d.PlanningLoop(); });
  }
  d.receive_thread = std::thread([&d] { d.ReceiveLoop(); });
  spdlog::info("gadsd {}: serving {} (+ prefixes) with {} planning thread(s), {} workers",
               DaemonVersion(), d.config.daemon.depth_channel, d.config.daemon.planning_threads,
               d.planner->num_workers());
}

bool Daemon::Stop() {
  Impl& d = *impl_;
  if (!d.started || d.stopped) return d.stop_result;
  d.stopped = true;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(d.config.daemon.shutdown_grace));
  d.stopping = true;
  if (d.receive_thread.joinable()) d.receive_thread.join();
  if (d.subscription) {
    d.lcm->unsubscribe(d.subscription);
    d.subscription = nullptr;
  }
  for (auto& job : d.mailbox.CloseAndDrain()) {
    d.Answer(*job, d.StatusPlan(plan_t::STATUS_SHUTTING_DOWN,
                                "daemon shutting down: the frame was not planned"),
             Outcome::kAborted);
  }
  std::vector<JobPtr> abandoned;
  {
    std::unique_lock<std::mutex> lock(d.flight_mutex);
    d.flight_cv.wait_until(lock, deadline, [&] { return d.in_flight.empty(); });
    abandoned.assign(d.in_flight.begin(), d.in_flight.end());
  }
  for (auto& job : abandoned) {
    std::ostringstream message;
    message << "daemon shutting down: plan abandoned after daemon.shutdown_grace = "
            << d.config.daemon.shutdown_grace << " s";
    d.Answer(*job, d.StatusPlan(plan_t::STATUS_SHUTTING_DOWN, message.str()), Outcome::kAborted);
  }
  try {
    d.PublishStatus();
  } catch (const std::exception& e) {
    spdlog::error("gadsd: final heartbeat: {}", e.what());
  }
  d.ReportStashedErrors();
  d.stop_result = abandoned.empty();
  spdlog::info("gadsd: stopped ({} plan(s) abandoned)", abandoned.size());
  return d.stop_result;
}

status_t Daemon::Status() const { return impl_->MakeStatus(); }

const std::string& Daemon::config_digest() const { return impl_->digest; }

const Planner& Daemon::planner() const { return *impl_->planner; }

}  // namespace gads
