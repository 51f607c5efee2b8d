// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file
/// The `daemon:` section of a GADS config file (docs/configuration.md): the
/// plain settings of the planner daemon gadsd, without LCM. gads::config
/// reads and validates it in every program (so that a typo or a value out of
/// range in it is an error everywhere, `gads config` included); gads::daemon's
/// DaemonConfig adds the frame limits.

#include <cstdint>
#include <string>

namespace gads {

/// Settings of the daemon itself (`daemon:`). The channel defaults equal
/// lcm_client's kDepthChannel, kPlanChannel and kStatusChannel (a daemon
/// test checks it).
struct DaemonSection {
  /// LCM URL to serve on (`--lcm-url` overrides it).
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string depth_channel = "GADS_DEPTH";    ///< frames arrive on <prefix><this>
  std::string plan_channel = "GADS_PLAN";      ///< answers go to <prefix><this>
  std::string status_channel = "GADS_STATUS";  ///< heartbeats (no prefix)
  double heartbeat_period = 1.0;   ///< seconds between heartbeats, [0.01, 3600]
  int planning_threads = 1;        ///< frames planned at once, [1, 64]; each
                                   ///< plan also uses the planner's worker pool
  int max_robots = 16;             ///< robots with a frame waiting, [1, 1024]
  std::int64_t max_frame_bytes = 64LL << 20;  ///< pixel bytes of one frame, [1 KiB, 1 GiB]
  int max_width = 8192;            ///< [px], [1, 65535]
  int max_height = 8192;           ///< [px], [1, 65535]
  int session_capacity = 256;      ///< overview plans remembered for their
                                   ///< second sight (LRU), [1, 1000000]
  double session_timeout = 60.0;   ///< seconds an overview plan is remembered
                                   ///< after it was planned or last used by a
                                   ///< second sight, [0.05, 86400]
  double shutdown_grace = 0.5;     ///< seconds a plan in flight may still take
                                   ///< at SIGINT/SIGTERM, [0, 0.9]
  int latency_window = 1000;       ///< answers behind latency mean / p95, [1, 1000000]
  std::string log_level = "info";  ///< trace, debug, info, warn, error, off (gadsd's
                                   ///< main() sets spdlog's process-wide level
                                   ///< with SetDaemonLogLevel; the Daemon does not)
  /// Checks every field against the bounds above (channel names: 1 to 128 of
  /// [A-Za-z0-9_], all three different); names the violated one, e.g.
  /// "session_timeout = 0: must be in [0.05, 86400] s".
  bool IsValid(std::string* error) const;
};

/// The keys of `daemon:` (gads/yaml/yaml_io.h).
template <class A> void Serialize(A* a, DaemonSection* c) {
  a->Visit("lcm_url", &c->lcm_url);
  a->Visit("depth_channel", &c->depth_channel);
  a->Visit("plan_channel", &c->plan_channel);
  a->Visit("status_channel", &c->status_channel);
  a->Visit("heartbeat_period", &c->heartbeat_period);
  a->Visit("planning_threads", &c->planning_threads);
  a->Visit("max_robots", &c->max_robots);
  a->Visit("max_frame_bytes", &c->max_frame_bytes);
  a->Visit("max_width", &c->max_width);
  a->Visit("max_height", &c->max_height);
  a->Visit("session_capacity", &c->session_capacity);
  a->Visit("session_timeout", &c->session_timeout);
  a->Visit("shutdown_grace", &c->shutdown_grace);
  a->Visit("latency_window", &c->latency_window);
  a->Visit("log_level", &c->log_level);
}

}  // namespace gads
