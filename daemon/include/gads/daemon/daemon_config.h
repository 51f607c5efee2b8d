#pragma once
/// @file
/// Configuration of the planner daemon gadsd. A gadsd YAML file has two
/// top-level keys, both optional: `planner:` (PlannerConfig, including its
/// gripper and quality model; docs/configuration.md) and `daemon:`
/// (DaemonConfig below). Missing keys keep their defaults; unknown keys,
/// type errors and violated bounds are InputErrors naming file and key.

#include <cstdint>
#include <string>

#include "gads/core/planner.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/yaml/config_yaml.h"

namespace gads {

/// Settings of the daemon itself.
struct DaemonConfig {
  /// LCM URL to serve on (`--lcm-url` overrides it).
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string depth_channel = kDepthChannel;    ///< frames arrive on <prefix><this>
  std::string plan_channel = kPlanChannel;      ///< answers go to <prefix><this>
  std::string status_channel = kStatusChannel;  ///< heartbeats (no prefix)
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

  /// The frame limits these settings imply.
  FrameLimits limits() const { return {max_frame_bytes, max_width, max_height}; }

  /// Checks every field (channel names: [A-Za-z0-9_]+); names the violated one.
  bool IsValid(std::string* error) const;
};

/// Everything gadsd runs with.
struct GadsdConfig {
  PlannerConfig planner;  ///< the planner (method, sizes, gripper, model, ...)
  DaemonConfig daemon;    ///< the daemon

  /// planner.IsValid and daemon.IsValid, with the prefix of the failing part.
  bool IsValid(std::string* error) const;
};

template <class A> void Serialize(A* a, DaemonConfig* c) {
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

template <class A> void Serialize(A* a, GadsdConfig* c) {
  a->Visit("planner", &c->planner);
  a->Visit("daemon", &c->daemon);
}

namespace yaml {

/// Reads a gadsd config from a parsed YAML node (defaults for missing keys)
/// and validates it; `path` names the source in error messages.
GadsdConfig GadsdConfigFromNode(const YAML::Node& node, const std::string& path);

/// Reads and validates a gadsd YAML file.
GadsdConfig ReadGadsdConfigFile(const std::string& path);

/// The effective config as YAML text (what gadsd logs at start).
std::string DumpGadsdConfig(const GadsdConfig& config);

}  // namespace yaml

/// FNV-1a 64 of DumpGadsdConfig(config), as 16 hex digits (status_t's
/// config_digest): equal digests mean equal effective configs.
std::string ConfigDigest(const GadsdConfig& config);

}  // namespace gads
