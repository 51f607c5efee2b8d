#include "gads/daemon/daemon_config.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "gads/core/validate.h"

namespace gads {
namespace {

bool IsChannelName(const std::string& s) {
  if (s.empty() || s.size() > 128) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

bool DaemonConfig::IsValid(std::string* error) const {
  std::ostringstream e;
  std::string limits_error;
  if (lcm_url.empty()) {
    e << "lcm_url: must not be empty";
  } else if (!IsChannelName(depth_channel)) {
    e << "depth_channel = '" << depth_channel << "': expected 1 to 128 of [A-Za-z0-9_]";
  } else if (!IsChannelName(plan_channel)) {
    e << "plan_channel = '" << plan_channel << "': expected 1 to 128 of [A-Za-z0-9_]";
  } else if (!IsChannelName(status_channel)) {
    e << "status_channel = '" << status_channel << "': expected 1 to 128 of [A-Za-z0-9_]";
  } else if (depth_channel == plan_channel || depth_channel == status_channel ||
             plan_channel == status_channel) {
    e << "depth_channel, plan_channel and status_channel must differ";
  } else if (!(std::isfinite(heartbeat_period) && heartbeat_period >= 0.01 &&
               heartbeat_period <= 3600)) {
    e << "heartbeat_period = " << heartbeat_period << ": must be in [0.01, 3600] s";
  } else if (planning_threads < 1 || planning_threads > 64) {
    e << "planning_threads = " << planning_threads << ": must be in [1, 64]";
  } else if (max_robots < 1 || max_robots > 1024) {
    e << "max_robots = " << max_robots << ": must be in [1, 1024]";
  } else if (!limits().IsValid(&limits_error)) {
    e << limits_error;
  } else if (session_capacity < 1 || session_capacity > 1000000) {
    e << "session_capacity = " << session_capacity << ": must be in [1, 1000000]";
  } else if (!(std::isfinite(shutdown_grace) && shutdown_grace >= 0 && shutdown_grace <= 0.9)) {
    e << "shutdown_grace = " << shutdown_grace << ": must be in [0, 0.9] s";
  } else if (latency_window < 1 || latency_window > 1000000) {
    e << "latency_window = " << latency_window << ": must be in [1, 1000000]";
  } else if (log_level != "trace" && log_level != "debug" && log_level != "info" &&
             log_level != "warn" && log_level != "error" && log_level != "off") {
    e << "log_level = '" << log_level << "': expected trace, debug, info, warn, error or off";
  } else {
    return true;
  }
  if (error) *error = e.str();
  return false;
}

bool GadsdConfig::IsValid(std::string* error) const {
  std::string inner;
  if (!planner.IsValid(&inner)) {
    if (error) *error = "planner." + inner;
    return false;
  }
  if (!daemon.IsValid(&inner)) {
    if (error) *error = "daemon." + inner;
    return false;
  }
  return true;
}

namespace yaml {

GadsdConfig GadsdConfigFromNode(const YAML::Node& node, const std::string& path) {
  GadsdConfig config;
  try {
    LoadFromNode(node, "", &config);
    ThrowIfInvalid(config, "invalid config");
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return config;
}

GadsdConfig ReadGadsdConfigFile(const std::string& path) {
  return GadsdConfigFromNode(LoadFile(path), path);
}

std::string DumpGadsdConfig(const GadsdConfig& config) {
  return gads::yaml::Dump(SaveToNode(config));
}

}  // namespace yaml

std::string ConfigDigest(const GadsdConfig& config) {
  const std::string text = yaml::DumpGadsdConfig(config);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace gads
