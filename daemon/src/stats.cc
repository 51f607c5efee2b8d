#include "stats.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

namespace gads::gadsd {

DaemonStats::DaemonStats(int latency_window)
    : latency_window_(static_cast<std::size_t>(latency_window)) {
  latencies_.reserve(latency_window_);
}

void DaemonStats::Count(Outcome outcome) {
  switch (outcome) {
    case Outcome::kOk: ++frames_ok_; ++frames_planned_; break;
    case Outcome::kPlannerStatus: ++frames_planned_; break;
    case Outcome::kDropped: ++frames_dropped_; break;
    case Outcome::kInvalid: ++rejected_invalid_; break;
    case Outcome::kTooLarge: ++rejected_too_large_; break;
    case Outcome::kUnknownRequest: ++rejected_unknown_request_; break;
    case Outcome::kTooManyRobots: ++rejected_too_many_robots_; break;
    case Outcome::kFailed: ++frames_failed_; break;
    case Outcome::kAborted: ++frames_aborted_; break;
  }
}

void DaemonStats::RecordLatency(double ms) {
  std::lock_guard<std::mutex> lock(latency_mutex_);
  if (latencies_.size() < latency_window_) {
    latencies_.push_back(ms);
  } else {
    latencies_[latency_next_] = ms;
  }
  latency_next_ = (latency_next_ + 1) % latency_window_;
}

void DaemonStats::NoteRobot(const std::string& key) {
  std::lock_guard<std::mutex> lock(robots_mutex_);
  if (robots_seen_.size() < kMaxRobotsSeen) robots_seen_.insert(key);
}

void DaemonStats::Stash(const std::string& error) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (stashed_errors_.size() < 100) stashed_errors_.push_back(error);
}

void DaemonStats::ReportStashedErrors() {
  std::vector<std::string> errors;
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    errors.swap(stashed_errors_);
  }
  for (const auto& e : errors) spdlog::error("gadsd: {}", e);
}

void DaemonStats::Fill(status_t* s) const {
  s->frames_received = frames_received_.load();
  s->frames_planned = frames_planned_.load();
  s->frames_ok = frames_ok_.load();
  s->frames_dropped = frames_dropped_.load();
  s->frames_failed = frames_failed_.load();
  s->frames_aborted = frames_aborted_.load();
  s->rejected_decode = rejected_decode_.load();
  s->rejected_invalid = rejected_invalid_.load();
  s->rejected_too_large = rejected_too_large_.load();
  s->rejected_unknown_request = rejected_unknown_request_.load();
  s->rejected_too_many_robots = rejected_too_many_robots_.load();
  s->frames_rejected = s->rejected_decode + s->rejected_invalid + s->rejected_too_large +
                       s->rejected_unknown_request + s->rejected_too_many_robots;
  s->decode_failures = decode_failures_.load();
  {
    std::lock_guard<std::mutex> lock(robots_mutex_);
    s->num_robots = static_cast<std::int32_t>(robots_seen_.size());
  }
  std::vector<double> window;
  {
    std::lock_guard<std::mutex> lock(latency_mutex_);
    window = latencies_;
  }
  s->latency_mean_ms = 0;
  s->latency_p95_ms = 0;
  if (!window.empty()) {
    double sum = 0;
    for (double v : window) sum += v;
    s->latency_mean_ms = sum / window.size();
    const std::size_t idx = static_cast<std::size_t>(std::ceil(0.95 * window.size())) - 1;
    std::nth_element(window.begin(), window.begin() + idx, window.end());
    s->latency_p95_ms = window[idx];
  }
}

}  // namespace gads::gadsd
