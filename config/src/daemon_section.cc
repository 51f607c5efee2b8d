// SPDX-License-Identifier: BSD-3-Clause
#include "gads/config/daemon_section.h"

#include <cmath>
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

bool DaemonSection::IsValid(std::string* error) const {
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
  // The frame limits (FrameLimits::IsValid of gads::lcm_client, the same
  // bounds and messages; formatted here: Checker prints doubles).
  Expect(&c, max_frame_bytes >= 1024 && max_frame_bytes <= (1LL << 30),
         "max_frame_bytes = " + std::to_string(max_frame_bytes) + ": must be in [1024, " +
             std::to_string(1LL << 30) + "]");
  c.InRange("max_width", max_width, 1, 65535);
  c.InRange("max_height", max_height, 1, 65535);
  ExpectIntRange(&c, "session_capacity", session_capacity, 1, 1000000);
  c.Require(std::isfinite(session_timeout) && session_timeout >= 0.05 && session_timeout <= 86400,
            "session_timeout", session_timeout, "must be in [0.05, 86400] s");
  c.Require(std::isfinite(shutdown_grace) && shutdown_grace >= 0 && shutdown_grace <= 0.9,
            "shutdown_grace", shutdown_grace, "must be in [0, 0.9] s");
  ExpectIntRange(&c, "latency_window", latency_window, 1, 1000000);
  c.OneOf("log_level", log_level, {"trace", "debug", "info", "warn", "error", "off"});
  return c.ok();
}

}  // namespace gads
