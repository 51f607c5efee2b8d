#pragma once
/// @file
/// Training data for the learned quality model (issue 10, docs/learned-model.md):
/// seeded scenes, views from hemisphere viewpoints, grasps executed in the
/// simulator from the scene's settled state (restored after every grasp),
/// written as shards of labelled views. Format: sim/learn/README.md.

#include <cstdint>
#include <string>
#include <vector>

#include "gads/core/planner.h"
#include "gads/sim/bench.h"
#include "gads/sim/objects.h"
#include "gads/sim/scene_gen.h"
#include "gads/sim/sim_config.h"

namespace gads::sim {

/// Options of a data-generation run.
struct DatagenOptions {
  std::string out_dir;             ///< output folder (required)
  std::vector<Clutter> conditions{Clutter::kLight, Clutter::kDense};  ///< scene kinds
  int scenes = 10;                 ///< scenes per condition, >= 1
  std::uint64_t seed = 1000;       ///< base seed (scenes, viewpoints, grasps)
  /// States per scene, >= 1: the settled scene, then each state the
  /// planner's grasp of the previous state's first view leaves (as
  /// consecutive bench attempts leave the table).
  int states_per_scene = 2;
  /// Views per state, >= 1: the GADS plan's chosen viewpoint, its
  /// alternatives', the top-down one, then uniformly random directions.
  int views_per_scene = 4;
  /// Random grasps per view, >= 0: half uniform over the entries with
  /// analytic quality > 0, half over those >= half the view's best.
  int random_grasps = 8;
  int jobs = 1;                    ///< scenes in parallel, >= 1
  BenchShard shard;                ///< this run's share of the units
  std::string objects = "builtin"; ///< what the catalogue is (recorded)
  bool progress = true;            ///< a line per finished unit on stderr

  /// Checks the fields above; names the violated one.
  bool IsValid(std::string* error) const;
};

/// What a run did.
struct DatagenSummary {
  int units = 0;          ///< units of this shard
  int units_skipped = 0;  ///< already complete (resumed)
  int views = 0;          ///< views written by this run
  int views_without_grasp = 0;  ///< views with no feasible grasp (nothing executed)
  int labels = 0;         ///< grasps executed and labelled by this run
  int successes = 0;      ///< of which succeeded
  double wall_s = 0.0;    ///< wall time [s]
};

/// Runs the units (condition x scene) of `options.shard` not yet complete in
/// out_dir/units/ and writes them; writes out_dir/datagen.json (or checks
/// that an earlier run there used the same options, else InputError).
/// `objects`: the catalogue (empty: the built-in objects).
DatagenSummary RunDatagen(const PlannerConfig& planner_config, const SimConfig& sim_config,
                          const std::vector<ObjectSpec>& objects, const DatagenOptions& options);

/// Writes an .npy array (C order; header: gads::NpyPreamble), through a
/// temporary file renamed into place. `descr`: "<f4" or "|u1"; `data` holds
/// the product of `shape` elements of that type. Throws InputError naming
/// the file when it cannot be written.
void WriteNpyArray(const std::string& path, const std::string& descr,
                   const std::vector<int>& shape, const void* data, std::size_t bytes);

}  // namespace gads::sim
