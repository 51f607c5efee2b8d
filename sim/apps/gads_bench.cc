// gads-bench: the simulation benchmark (paper Section V-A, Table I) run in
// process. See docs/simulation.md and docs/results.md.
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "gads/core/check.h"
#include "gads/sim/bench.h"
#include "gads/sim/sim_yaml.h"

namespace {

std::vector<std::string> SplitList(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) {
    std::stringstream s(item);
    std::string word;
    while (std::getline(s, word, ','))
      if (!word.empty()) out.push_back(word);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gads-bench: MuJoCo clutter benchmark of the GADS planner (in process)"};
  gads::sim::BenchOptions options;
  std::vector<std::string> methods, variants;
  std::string config_path, objects_dir;
  int workers = -1;
  app.add_option("--protocol", options.protocol, "paper | clutter-removal")->capture_default_str();
  app.add_option("--methods", methods,
                 "comma-separated methods (default: all: gads, cem-random, smoothed-normals, "
                 "normal-histogram, random, top-down)");
  app.add_option("--variants", variants, "comma-separated: k10, k1, no-second-sight (default k10)");
  app.add_option("--scenes", options.scenes, "scenes per condition (rounds for clutter-removal)")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "base seed of scenes and plans")->capture_default_str();
  app.add_option("--objects", objects_dir, "folder of OBJ/STL meshes to use instead of the built-in set");
  app.add_option("--jobs", options.jobs, "scenes simulated in parallel")->capture_default_str();
  app.add_option("--planner-workers", workers, "planner worker threads (default: config)");
  app.add_option("--pictures", options.pictures, "scenes per condition with pictures")
      ->capture_default_str();
  app.add_option("--config", config_path, "YAML file with planner: and sim: keys");
  app.add_option("--out", options.out_dir, "results folder")->required();
  app.add_flag("!--no-progress", options.progress, "no progress bar");
  CLI11_PARSE(app, argc, argv);
  std::string command = "gads-bench";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  try {
    gads::sim::SimFileConfig config;
    if (!config_path.empty()) config = gads::sim::ReadSimConfigFile(config_path);
    if (workers >= 0) config.planner.num_workers = workers;
    if (!methods.empty()) {
      options.methods.clear();
      for (const auto& m : SplitList(methods)) options.methods.push_back(gads::ParseMethod(m));
    }
    if (!variants.empty()) {
      options.variants.clear();
      for (const auto& v : SplitList(variants)) options.variants.push_back(gads::sim::ParseVariant(v));
    }
    std::vector<gads::sim::ObjectSpec> objects;
    if (!objects_dir.empty())
      objects = gads::sim::LoadMeshObjects(objects_dir, config.sim.object_size,
                                           config.sim.object_density);
    const auto result =
        gads::sim::RunBench(config.planner, config.sim, objects, options, command);
    std::cout << "gads-bench: " << result.attempts.size() << " attempts in " << result.wall_s
              << " s; results in " << options.out_dir << "/results.md\n";
    for (const auto& c : result.cells)
      std::cout << "  " << gads::ToString(c.method) << " " << c.variant << " " << c.condition
                << ": " << c.successes << "/" << c.attempts << " = " << 100.0 * c.rate() << " %"
                << ", selection " << c.mean_selection_s << " s\n";
    return 0;
  } catch (const gads::InputError& e) {
    std::cerr << "gads-bench: " << e.what() << "\n";
    return 2;
  }
}
