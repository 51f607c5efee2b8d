#pragma once
/// @file
/// Configuration of the planner daemon gadsd. gadsd reads the one GADS
/// config file (gads/config/file_config.h, docs/configuration.md): it uses
/// `planner:` (PlannerConfig, including its gripper and quality model) and
/// `daemon:` (DaemonConfig below), and checks but ignores `sim:`. Missing
/// keys keep their defaults; unknown keys (in any section), type errors and
/// violated bounds are InputErrors naming file and key.

#include <cstdint>
#include <string>

#include "gads/config/daemon_section.h"
#include "gads/config/file_config.h"
#include "gads/core/planner.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/yaml/config_yaml.h"

namespace gads {

/// Settings of the daemon itself: the `daemon:` section of the config file
/// (DaemonSection, gads/config/daemon_section.h, which validates it), with
/// the frame limits it implies.
struct DaemonConfig : DaemonSection {
  DaemonConfig() = default;
  /// The settings of a file's `daemon:` section.
  explicit DaemonConfig(const DaemonSection& section) : DaemonSection(section) {}

  /// The frame limits these settings imply.
  FrameLimits limits() const { return {max_frame_bytes, max_width, max_height}; }
  // IsValid: DaemonSection's (gads::config), every field.
};

/// Everything gadsd runs with.
struct GadsdConfig {
  PlannerConfig planner;  ///< the planner (method, sizes, gripper, model, ...)
  DaemonConfig daemon;    ///< the daemon

  /// planner.IsValid and daemon.IsValid, with the prefix of the failing part.
  bool IsValid(std::string* error) const;
};

/// The keys of `daemon:` (DaemonSection's).
template <class A> void Serialize(A* a, DaemonConfig* c) {
  Serialize(a, static_cast<DaemonSection*>(c));
}

template <class A> void Serialize(A* a, GadsdConfig* c) {
  a->Visit("planner", &c->planner);
  a->Visit("daemon", &c->daemon);
}

namespace yaml {

/// gadsd's part of a config file: its planner and daemon sections.
GadsdConfig GadsdConfigOf(const config::FileConfig& file);

/// gadsd's part of a config file read from `path`, validated: the planner
/// and daemon sections' bounds. Throws InputError "<path>: invalid config:
/// daemon.session_timeout = 0: ..." (docs/protocol.md: file and key).
GadsdConfig ValidGadsdConfigOf(const config::FileConfig& file, const std::string& path);

/// The effective planner and daemon config as YAML text (what gadsd logs at
/// start; ConfigDigest hashes it). `--print-config` prints the whole file
/// instead (config::DumpConfig).
std::string DumpGadsdConfig(const GadsdConfig& config);

}  // namespace yaml

/// FNV-1a 64 of DumpGadsdConfig(config), as 16 hex digits (status_t's
/// config_digest): equal digests mean equal effective configs.
std::string ConfigDigest(const GadsdConfig& config);

}  // namespace gads
