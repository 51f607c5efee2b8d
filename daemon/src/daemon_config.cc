#include "gads/daemon/daemon_config.h"

#include <cmath>
#include <cstdio>
#include <string>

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

// A constraint with its own message (Checker::Nested with no prefix).
void Expect(Checker* c, bool ok, const std::string& message) { c->Nested("", ok, message); }

void ExpectChannelName(Checker* c, const char* name, const std::string& value) {
  if (!c->ok()) return;
  Expect(c, IsChannelName(value),
         std::string(name) + " = '" + value + "': expected 1 to 128 of [A-Za-z0-9_]");
}

// Integer range with the bounds printed as integers.
void ExpectIntRange(Checker* c, const char* name, int value, int lo, int hi) {
  if (!c->ok()) return;
  Expect(c, value >= lo && value <= hi,
         std::string(name) + " = " + std::to_string(value) + ": must be in [" +
             std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

bool DaemonConfig::IsValid(std::string* error) const {
  Checker c(error);
  Expect(&c, !lcm_url.empty(), "lcm_url: must not be empty");
  ExpectChannelName(&c, "depth_channel", depth_channel);
  ExpectChannelName(&c, "plan_channel", plan_channel);
  ExpectChannelName(&c, "status_channel", status_channel);
  Expect(&c,
         depth_channel != plan_channel && depth_channel != status_channel &&
             plan_channel != status_channel,
         "depth_channel, plan_channel and status_channel must differ");
  c.Require(std::isfinite(heartbeat_period) && heartbeat_period >= 0.01 && heartbeat_period <= 3600,
            "heartbeat_period", heartbeat_period, "must be in [0.01, 3600] s");
  ExpectIntRange(&c, "planning_threads", planning_threads, 1, 64);
  ExpectIntRange(&c, "max_robots", max_robots, 1, 1024);
  c.Nested("", limits());
  ExpectIntRange(&c, "session_capacity", session_capacity, 1, 1000000);
  c.Require(std::isfinite(session_timeout) && session_timeout >= 0.05 && session_timeout <= 86400,
            "session_timeout", session_timeout, "must be in [0.05, 86400] s");
  c.Require(std::isfinite(shutdown_grace) && shutdown_grace >= 0 && shutdown_grace <= 0.9,
            "shutdown_grace", shutdown_grace, "must be in [0, 0.9] s");
  ExpectIntRange(&c, "latency_window", latency_window, 1, 1000000);
  c.OneOf("log_level", log_level, {"trace", "debug", "info", "warn", "error", "off"});
  return c.ok();
}

bool GadsdConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Nested("planner.", planner);
  c.Nested("daemon.", daemon);
  return c.ok();
}

namespace yaml {

GadsdConfig GadsdConfigOf(const config::FileConfig& file) {
  GadsdConfig config;
  config.planner = file.planner;
  config.daemon = DaemonConfig(file.daemon);
  return config;
}

GadsdConfig GadsdConfigFromNode(const YAML::Node& node, const std::string& path) {
  const GadsdConfig config = GadsdConfigOf(config::ConfigFromNode(node, path));
  try {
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
