// gads-sim: grasp attempts in the MuJoCo clutter world, planned in process
// or by a running gadsd over LCM (--lcm-url). Writes one picture per
// attempt and attempts.json. docs/simulation.md.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gads/core/check.h"
#include "gads/json/pose_json.h"
#include "gads/sim/attempt.h"
#include "gads/sim/renderer.h"
#include "gads/sim/scene_gen.h"
#include "gads/sim/sim_yaml.h"
#ifdef GADS_SIM_HAVE_LCM
#include "lcm_backend.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"gads-sim: grasp attempts in the MuJoCo clutter world"};
  std::string config_path, objects_dir, scene_file, out_dir = "gads-sim-out", clutter = "light",
              method, lcm_url, robot = "gads_sim", prefix;
  int scenes = 1, first_scene = 0, attempts = 0, k = 0;
  std::uint64_t seed = 0;
  bool no_second_sight = false, quiet = false, dump_config = false;
  double timeout = 60.0;
  app.add_option("--config", config_path, "YAML file with planner: and sim: keys");
  app.add_option("--clutter", clutter, "light | dense | pile")->capture_default_str();
  app.add_option("--scenes", scenes, "number of scenes")->capture_default_str();
  app.add_option("--first-scene", first_scene, "index of the first scene")->capture_default_str();
  app.add_option("--seed", seed, "base seed")->capture_default_str();
  app.add_option("--attempts", attempts, "attempts per scene (0: 6 light, 8 dense, 10 pile)");
  app.add_option("--method", method, "planner method override");
  app.add_option("--k", k, "top-k override (0: configured)");
  app.add_flag("--no-second-sight", no_second_sight, "execute the overview plan's grasp");
  app.add_option("--objects", objects_dir,
                 "object sets, comma-separated: 'builtin' and/or folders of meshes (default builtin)");
  app.add_option("--scene-file", scene_file, "load this saved scene instead of generating");
  app.add_option("--out", out_dir, "folder for pictures, scenes and attempts.json")
      ->capture_default_str();
  app.add_option("--lcm-url", lcm_url, "plan with a running gadsd over LCM at this URL");
  app.add_option("--robot", robot, "robot name in the LCM frames")->capture_default_str();
  app.add_option("--channel-prefix", prefix, "LCM channel prefix");
  app.add_option("--timeout", timeout, "seconds to wait for one plan (LCM)")->capture_default_str();
  app.add_flag("--quiet", quiet, "print only the summary");
  app.add_flag("--dump-config", dump_config, "print the effective planner: and sim: YAML and exit");
  CLI11_PARSE(app, argc, argv);
  gads::QuietPclConsole();  // process-wide: set here, never in the libraries
  try {
    namespace fs = std::filesystem;
    using namespace gads::sim;
    SimFileConfig config;
    if (!config_path.empty()) config = ReadSimConfigFile(config_path);
    if (dump_config) {
      std::cout << DumpSimConfig(config);
      return 0;
    }
    std::vector<ObjectSpec> objects = BuiltinObjects();
    if (!objects_dir.empty())
      objects = LoadObjectSets(objects_dir, {config.sim.object_density, config.sim.object_rescale_to});
    std::unique_ptr<gads::Planner> planner;
    std::unique_ptr<PlannerBackend> backend;
    if (lcm_url.empty()) {
      planner = std::make_unique<gads::Planner>(config.planner);
      backend = std::make_unique<InProcessBackend>(planner.get());
    } else {
#ifdef GADS_SIM_HAVE_LCM
      LcmBackendOptions lo;
      lo.url = lcm_url;
      lo.robot = robot;
      lo.prefix = prefix;
      lo.timeout_s = timeout;
      backend = MakeLcmBackend(lo);
#else
      GADS_THROW("--lcm-url: gads-sim was built without LCM (not found when configured)");
#endif
    }
    fs::create_directories(out_dir);
    nlohmann::json log = nlohmann::json::array();
    int total = 0, successes = 0;
    for (int s = 0; s < (scene_file.empty() ? scenes : 1); ++s) {
      SceneSpec spec;
      std::unique_ptr<World> world;
      if (!scene_file.empty()) {
        spec = LoadSceneFile(scene_file);
        world = LoadScene(config.sim, config.planner.gripper, objects, spec);
      } else {
        SceneRequest req;
        req.protocol = "gads-sim";
        req.clutter = ParseClutter(clutter);
        req.index = first_scene + s;
        req.seed = seed;
        world = GenerateScene(config.sim, config.planner.gripper, objects, req, &spec);
      }
      const std::string name =
          std::string(ToString(spec.request.clutter)) + "_" + std::to_string(spec.request.index);
      SaveSceneFile(spec, (fs::path(out_dir) / (name + ".yaml")).string());
      Renderer renderer(world.get());
      const int budget = attempts > 0 ? attempts
                         : spec.request.clutter == Clutter::kLight ? 6
                         : spec.request.clutter == Clutter::kDense ? 8 : 10;
      for (int a = 0; a < budget && !world->ObjectsOnTable().empty(); ++a) {
        AttemptOptions ao;
        if (!method.empty()) ao.plan.method = gads::ParseMethod(method);
        if (k > 0) ao.plan.k = k;
        ao.plan.seed = seed * 1000003ull + static_cast<std::uint64_t>(s * 100 + a);
        ao.second_sight = config.sim.attempt.second_sight && !no_second_sight;
        ao.noise_seed = *ao.plan.seed;
        ao.picture = true;
        AttemptRecord r = RunAttempt(world.get(), &renderer, backend.get(), ao);
        const std::string picture = name + "_attempt" + std::to_string(a) + ".png";
        cv::imwrite((fs::path(out_dir) / picture).string(), r.picture);
        ++total;
        if (r.outcome == Outcome::kSuccess) ++successes;
        nlohmann::json j = {{"scene", name}, {"attempt", a}, {"outcome", ToString(r.outcome)},
                            {"plan_status", r.plan_status}, {"plan_message", r.plan_message}, {"second_status", r.second_status},
                            {"theta", r.direction.theta}, {"phi", r.direction.phi},
                            {"approach_blocked", r.approach_blocked},
                            {"approach_depth", r.approach_depth},
                            {"closed_width", r.closed_width}, {"lifted_width", r.lifted_width},
                            {"plan_ms", r.plan_ms}, {"second_ms", r.second_ms},
                            {"sim_ms", r.sim_wall_ms}, {"picture", picture}};
        std::vector<std::string> held;
        for (int i : r.held) held.push_back(world->objects()[i].name);
        j["held"] = held;
        j["failure"] = ToString(r.failure);
        j["target"] = r.target >= 0 ? world->objects()[r.target].name : std::string();
        if (r.blocked)
          j["blocked"] = {{"part", r.blocked->part}, {"obstacle", r.blocked->obstacle},
                          {"object", r.blocked->object}, {"shortfall", r.blocked->shortfall}};
        j["slip"] = r.slip;
        j["phase_ms"] = {{"render", r.phase_ms.render}, {"plan", r.phase_ms.plan},
                         {"approach", r.phase_ms.approach}, {"close", r.phase_ms.close},
                         {"lift", r.phase_ms.lift}, {"settle", r.phase_ms.settle}};
        if (r.grasp) {
          const auto& X = r.grasp->X_WG;
          j["grasp_position"] = gads::Vector3ToJson(X.translation());
          j["grasp_approach"] = gads::Vector3ToJson(X.linear().col(2));  // z_G
          j["grasp_closing"] = gads::Vector3ToJson(X.linear().col(0));   // x_G
          j["width"] = r.grasp->width;
          j["quality"] = r.grasp_quality;
        }
        if (!quiet) std::cout << j.dump() << "\n";
        log.push_back(j);
      }
    }
    std::ofstream(fs::path(out_dir) / "attempts.json") << log.dump(1) << "\n";
    std::cout << "gads-sim: " << successes << "/" << total << " successful attempts ("
              << (lcm_url.empty() ? "in-process planner" : "gadsd over LCM") << "); pictures and "
              << "attempts.json in " << out_dir << "\n";
    return total > 0 ? 0 : 1;
  } catch (const gads::InvariantError& e) {
    std::cerr << "gads-sim: internal error (a bug): " << e.what() << "\n";
    return gads::kExitInternalError;
  } catch (const gads::InputError& e) {
    std::cerr << "gads-sim: " << e.what() << "\n";
    return gads::kExitBadInput;
  }
}
