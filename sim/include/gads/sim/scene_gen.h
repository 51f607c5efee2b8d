#pragma once
/// @file
/// Clutter scenes: objects drawn from a catalogue, dropped with random poses
/// over the table and settled. Every scene is a pure function of
/// (protocol, clutter, index, seed) and can be saved to and reloaded from a
/// YAML file (docs/simulation.md).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gads/core/gripper.h"
#include "gads/core/pose.h"
#include "gads/sim/objects.h"
#include "gads/sim/sim_config.h"
#include "gads/sim/world.h"

namespace gads::sim {

/// Scene kinds: the paper's light (10) and dense (20) clutter, and the
/// clutter-removal protocol's pile of 5.
enum class Clutter { kLight, kDense, kPile };
/// "light", "dense", "pile".
const char* ToString(Clutter clutter);
/// Parses a clutter name; throws InputError listing the choices.
Clutter ParseClutter(const std::string& name);

/// What identifies a scene.
struct SceneRequest {
  std::string protocol = "paper";   ///< protocol name (mixed into the seed)
  Clutter clutter = Clutter::kLight;  ///< kind
  int index = 0;                    ///< scene number, >= 0
  std::uint64_t seed = 0;           ///< base seed
  int num_objects = 0;              ///< 0: the kind's default (10, 20, 5)
};

/// Where an object rests: its free-joint coordinates exactly (so a saved
/// scene reloads bit-identically).
struct Placement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< p_WO [m]
  Eigen::Vector4d quaternion_wxyz{1, 0, 0, 0};         ///< R_WO as (w, x, y, z)
};

/// A settled scene: the object names (catalogue entries) and their poses
/// after settling; objects that fell off the table while settling have no
/// pose and stay in the drop zone.
struct SceneSpec {
  SceneRequest request;                   ///< how it was made
  std::vector<std::string> objects;       ///< catalogue names, scene order
  std::vector<std::optional<Placement>> poses;  ///< settled poses (nullopt: fell off)
  double settle_time = 0.0;               ///< simulated settling time [s]
};

/// Seed of scene `request` (SplitMix64 of seed, protocol, clutter, index).
std::uint64_t SceneSeed(const SceneRequest& request);

/// SplitMix64 finaliser: mixes seeds into well-spread, independent streams.
std::uint64_t SplitMix64(std::uint64_t x);

/// Generates and settles a scene: picks the objects (with replacement) from
/// `catalogue`, builds the world and drops them one by one. Returns the
/// world in the settled state; `spec` receives the scene.
std::unique_ptr<World> GenerateScene(const SimConfig& config, const GripperConfig& gripper,
                                     const std::vector<ObjectSpec>& catalogue,
                                     const SceneRequest& request, SceneSpec* spec);

/// Builds the world of a saved scene (objects looked up by name in
/// `catalogue`; throws InputError naming a missing one) in its settled state.
std::unique_ptr<World> LoadScene(const SimConfig& config, const GripperConfig& gripper,
                                 const std::vector<ObjectSpec>& catalogue, const SceneSpec& spec);

/// Puts `world` (built for `spec`) back into the settled state of `spec`.
void ResetScene(const SceneSpec& spec, World* world);

/// Writes `spec` as YAML (poses with 17 significant digits).
void SaveSceneFile(const SceneSpec& spec, const std::string& path);
/// Reads a scene written by SaveSceneFile; throws InputError naming the file.
SceneSpec LoadSceneFile(const std::string& path);

}  // namespace gads::sim
