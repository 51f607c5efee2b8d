#pragma once
/// @file
/// The planner daemon (library form; gadsd is a thin main around it).
/// Threads: one receive thread dispatches the LCM bus and never blocks on
/// planning: it decodes and validates each frame, answers invalid ones at
/// once and puts valid ones into a per-robot latest-frame mailbox (a
/// superseded frame is answered DROPPED); `planning_threads` threads take
/// frames from the mailbox and plan them on the planner's worker pool. Every
/// frame gets exactly one plan_t answer (docs/protocol.md). Publishing is
/// serialised by a mutex. No exception escapes an LCM callback: errors are
/// answered INTERNAL_ERROR, counted and logged. An InputError while
/// planning (what the robot sent) is answered INVALID_FRAME; an
/// InvariantError (a bug) INTERNAL_ERROR, counted in frames_failed.
///
/// The daemon sets no process-wide state: the program's main() sets the
/// log level (SetDaemonLogLevel) and PCL's verbosity (QuietPclConsole).
///
/// Inside (daemon/src/): receiver (receive and validate), scheduler
/// (latest-frame mailbox, frames in flight), planning (planner and
/// planning threads), publisher (answers and heartbeats on the bus),
/// stats and heartbeat (counters, latency window, status_t).

#include <memory>
#include <string>

#include "gads/core/planner.h"
#include "gads/core/quality_model.h"
#include "gads/daemon/daemon_config.h"
#include "gads/status_t.hpp"

namespace lcm {
class LCM;
}  // namespace lcm

namespace gads {

/// The daemon's version string, "0.1.0 (git d2ada1d)" (kGadsVersion and
/// kGadsGitDescribe of gads/config/version.h), sent in every plan_t and
/// status_t.
const char* DaemonVersion();

/// Sets spdlog's process-wide level to `level` (one of DaemonConfig's
/// log_level values; throws InputError otherwise). Process-wide state: for
/// a program's main() (gadsd, benchmarks); the Daemon never calls it.
void SetDaemonLogLevel(const std::string& level);

/// The planner daemon.
class Daemon {
 public:
  /// Validates `config` (throws InputError naming the field) and builds the
  /// planner (`model`: its quality model, nullptr = analytic; the daemon
  /// takes ownership). `lcm`: the bus (borrowed, must outlive the daemon;
  /// null is an InvariantError, an unusable one an InputError).
  /// While the daemon runs, its receive thread is the only caller of
  /// lcm->handle(): subscriptions the caller adds on the same instance (as
  /// in-process memq:// tests do) are dispatched on that thread.
  /// config.daemon.lcm_url is not used (the caller made `lcm`).
  Daemon(const GadsdConfig& config, ::lcm::LCM* lcm,
         std::unique_ptr<QualityModel> model = nullptr);

  /// Stop() if running, then joins every thread (waits for abandoned plans).
  ~Daemon();

  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Subscribes and starts the receive and planning threads. Once only (a
  /// second call is an InvariantError).
  void Start();

  /// Stops receiving, answers the frames still waiting SHUTTING_DOWN, gives
  /// plans in flight config.daemon.shutdown_grace seconds to finish (their
  /// answers are sent normally) and answers the rest SHUTTING_DOWN. Returns
  /// true when no plan was abandoned; false when some still run (the
  /// destructor then waits for them; a process may _Exit instead). Returns
  /// within shutdown_grace plus a few milliseconds. Idempotent.
  bool Stop();

  /// The heartbeat as it would be published now (counters, queue, latency).
  status_t Status() const;

  /// ConfigDigest() of the config in use.
  const std::string& config_digest() const;

  /// The planner (owned by the daemon).
  const Planner& planner() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gads
