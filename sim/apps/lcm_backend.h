#pragma once
/// @file
/// gads-sim's LCM planner backend: a PlannerBackend on gads::lcm_client's
/// PlannerClient, which publishes depth frames on <prefix>GADS_DEPTH and
/// waits for the matching gads.plan_t from a running gadsd on
/// <prefix>GADS_PLAN (two-phase: overview, then second sight with the same
/// request id). docs/protocol.md, docs/simulation.md.

#include <cstdint>
#include <memory>
#include <string>

#include "gads/sim/attempt.h"

namespace gads::sim {

/// Options of the LCM backend.
struct LcmBackendOptions {
  std::string url;                ///< LCM URL (udpm://... inside a private netns)
  std::string robot = "gads_sim"; ///< robot name in the frames
  std::string prefix;             ///< channel prefix ("" or e.g. "ARM1_")
  double timeout_s = 30.0;        ///< wait for one plan, > 0
  std::int64_t first_request_id = 1;  ///< request ids count up from here
};

/// Creates the LCM backend; throws InputError when LCM cannot start on the
/// URL. The caller owns the backend; the backend owns its lcm::LCM instance
/// and the PlannerClient on it. Plan() and PlanSecondSight() throw
/// InputError when no answer arrives within options.timeout_s or the bus
/// fails; a non-planner answer (dropped, invalid, internal error) becomes a
/// NO_GRASP result naming the daemon's status.
std::unique_ptr<PlannerBackend> MakeLcmBackend(const LcmBackendOptions& options);

}  // namespace gads::sim
