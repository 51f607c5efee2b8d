#pragma once
/// @file
/// The benchmark protocols of gads-bench (docs/simulation.md,
/// docs/results.md): the paper's Section V-A protocol (20 light scenes x 6
/// attempts, 20 dense x 8) and VGN's clutter removal (rounds of a 5-object
/// pile until clear or 2 consecutive failures), for every planner method and
/// the variants k = 10, k = 1 and no second sight.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gads/core/planner.h"
#include "gads/sim/attempt.h"
#include "gads/sim/objects.h"
#include "gads/sim/scene_gen.h"
#include "gads/sim/sim_config.h"

namespace gads::sim {

/// A planner variant of Table I.
struct Variant {
  std::string name;          ///< "k10", "k1", "no-second-sight"
  int k = 10;                ///< top-k of the direction quality
  bool second_sight = true;  ///< re-capture at the chosen viewpoint
};
/// Parses "k10", "k1" or "no-second-sight" (k = 10); throws InputError.
Variant ParseVariant(const std::string& name);

/// Options of a benchmark run.
struct BenchOptions {
  std::string protocol = "paper";          ///< "paper" or "clutter-removal"
  std::vector<Method> methods = AllMethods();  ///< methods to run
  std::vector<Variant> variants = {Variant{"k10", 10, true}};  ///< variants
  int scenes = 20;            ///< scenes per condition (rounds for clutter-removal), >= 1
  std::uint64_t seed = 0;     ///< base seed of scenes and plans
  int light_attempts = 6;     ///< attempt budget per light scene, >= 1
  int dense_attempts = 8;     ///< attempt budget per dense scene, >= 1
  int max_round_attempts = 15;  ///< clutter-removal: attempt cap per round, >= 1
  int jobs = 1;               ///< scenes simulated in parallel, >= 1
  int pictures = 2;           ///< scenes per condition with pictures, >= 0
  std::string out_dir;        ///< results folder (created), non-empty
  bool progress = true;       ///< progress bar and ETA on stderr
  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// One executed attempt of a benchmark.
struct BenchAttempt {
  std::string condition;  ///< "light", "dense" or "pile"
  int scene = 0;          ///< scene index
  Method method = Method::kGads;  ///< method
  std::string variant;    ///< variant name
  int attempt = 0;        ///< attempt number in the scene
  std::vector<std::string> held;    ///< names of the lifted objects
  std::vector<std::string> fallen;  ///< names of the objects that fell off
  std::string picture;    ///< picture file (relative to out_dir), "" when none
  AttemptRecord record;   ///< the attempt (picture released)
};

/// Success statistics of one method x variant x condition.
struct BenchCell {
  Method method = Method::kGads;  ///< method
  std::string variant;    ///< variant
  std::string condition;  ///< condition
  int attempts = 0;       ///< attempts executed
  int successes = 0;      ///< successful attempts
  int objects = 0;        ///< objects on the table at the start (clutter-removal)
  int cleared = 0;        ///< objects removed by grasps (clutter-removal)
  double mean_selection_s = 0.0;  ///< mean direction-selection time [s]
  double mean_plan_s = 0.0;       ///< mean first-plan time [s]
  double mean_attempt_s = 0.0;    ///< mean attempt wall time incl. plans [s]
  /// successes / attempts (0 when no attempts).
  double rate() const { return attempts ? double(successes) / attempts : 0.0; }
};

/// Everything a run produced.
struct BenchResult {
  std::vector<BenchAttempt> attempts;  ///< every attempt, in a fixed order
  std::vector<BenchCell> cells;        ///< aggregates
  double wall_s = 0.0;                 ///< wall time of the run [s]
};

/// Runs the protocol with a planner built from `planner_config` (in
/// process) on the built-in objects (or `objects` when non-empty) and writes
/// results.md, results.csv, results.json, scenes/*.yaml and pictures/*.png
/// into options.out_dir. `command` is recorded in the results. Throws
/// InputError on invalid options or configs.
BenchResult RunBench(const PlannerConfig& planner_config, const SimConfig& sim_config,
                     const std::vector<ObjectSpec>& objects, const BenchOptions& options,
                     const std::string& command);

/// The paper's Table I success rate [0, 1] for a method / variant /
/// condition, or a negative number when the paper has none.
double PaperSuccessRate(Method method, const std::string& variant, const std::string& condition);
/// The paper's average selection time [s] of a method (negative: none).
double PaperSelectionTime(Method method);

}  // namespace gads::sim
