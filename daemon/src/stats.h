#pragma once
/// @file
/// The daemon's statistics: the status_t counters, the latency window, the
/// robots seen and the errors stashed by LCM callbacks for the receive
/// thread to log. Internal to gads::daemon.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "gads/status_t.hpp"
#include "job.h"

namespace gads::gadsd {

/// Counters and windows behind the heartbeat. Thread-safe.
class DaemonStats {
 public:
  /// `latency_window` >= 1: answers behind latency mean / p95.
  explicit DaemonStats(int latency_window);

  /// Counts one answer under `outcome`'s counters.
  void Count(Outcome outcome);
  /// A depth message arrived (decodable or not).
  void CountReceived() { ++frames_received_; }
  /// LCM decoding of a payload failed (answered or not).
  void CountDecodeFailure() { ++decode_failures_; }
  /// A payload so broken that its request_id is lost (no answer).
  void CountRejectedDecode() { ++rejected_decode_; }
  /// A failure that could not be answered (counted in frames_failed).
  void CountUnansweredFailure() { ++frames_failed_; }

  /// Adds a planned frame's received -> published time to the window.
  void RecordLatency(double ms);
  /// Remembers a robot (mailbox key); saturates at kMaxRobotsSeen.
  void NoteRobot(const std::string& key);

  /// Keeps `error` (at most 100 waiting) for ReportStashedErrors(): LCM
  /// callbacks must not log from inside the dispatch.
  void Stash(const std::string& error);
  /// Logs and forgets the stashed errors (spdlog error level).
  void ReportStashedErrors();

  /// Fills the counters, num_robots and the latency fields of `*status`
  /// (not null; the caller's).
  void Fill(status_t* status) const;

  /// Most robots num_robots counts.
  static constexpr std::size_t kMaxRobotsSeen = 1024;

 private:
  const std::size_t latency_window_;
  mutable std::mutex latency_mutex_;
  std::vector<double> latencies_;  // ring buffer of latency_window_ entries
  std::size_t latency_next_ = 0;

  mutable std::mutex robots_mutex_;
  std::set<std::string> robots_seen_;

  std::mutex error_mutex_;
  std::vector<std::string> stashed_errors_;

  std::atomic<std::int64_t> frames_received_{0}, frames_planned_{0}, frames_ok_{0},
      frames_dropped_{0}, frames_failed_{0}, frames_aborted_{0}, rejected_decode_{0},
      rejected_invalid_{0}, rejected_too_large_{0}, rejected_unknown_request_{0},
      rejected_too_many_robots_{0}, decode_failures_{0};
};

}  // namespace gads::gadsd
