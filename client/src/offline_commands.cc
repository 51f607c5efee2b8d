// Offline subcommands of `gads`: synth, view, seeds, plan, config.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>  // flag constants only (the library is loaded lazily)


#include "command.h"
#include "gads/config/cli_flags.h"
#include "gads/config/file_config.h"
#include "gads/core/camera_preset.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/core/hemisphere.h"
#include "gads/core/image_codecs.h"
#include "gads/core/planner.h"
#include "gads/core/reprojection.h"
#include "gads/core/scene.h"
#include "gads/core/seeds.h"
#include "gads/core/synthetic_scene.h"
#include "gads/core/validate.h"
#include "gads/yaml/config_yaml.h"
#include "gads/plan_json/plan_json.h"
#include "target_mask.h"
#include "visualize.h"

namespace gads::cli {
namespace {

namespace fs = std::filesystem;

// "primesense, kinect-v1, ...": the camera presets' names.
std::string CameraPresetNames() {
  std::string names;
  for (const CameraPreset& p : CameraPresets()) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

/// Input flags shared by view, seeds and plan.
struct InputFlags {
  std::string depth;
  std::string intrinsics;
  std::string camera_pose;
  std::string config;
  std::string camera;
  double png_scale = 0.001;
  double depth_scale = 0.0;  // 0: each format's default

  void Add(CLI::App* app) {
    app->add_option("--depth", depth, "depth map: .png (16-bit), .tif/.exr (float m) or .npy")
        ->required();
    app->add_option("--intrinsics", intrinsics,
                    "intrinsics: JSON, Berkeley .intr, ROS camera_info .yaml or CameraInfo JSON, "
                    "K-matrix JSON (docs/formats.md)")
        ->required();
    app->add_option("--camera-pose", camera_pose,
                    "camera pose X_WC: JSON {position, quaternion_wxyz [w,x,y,z]} (a plan's "
                    "viewpoint), {matrix} or Berkeley .tf");
    app->add_option("--config", config,
                    "GADS config file (uses planner:, checks daemon: and sim:; gads config --print-config)");
    app->add_option("--camera", camera,
                    "camera preset: its depth range and noise (scene.camera; replaces the config "
                    "file's): " + CameraPresetNames());
    app->add_option("--png-scale", png_scale, "metres per unit of a 16-bit PNG")
        ->capture_default_str();
    app->add_option("--depth-scale", depth_scale,
                    "metres per unit of the depth file, any format (default: 0.001 for 16-bit "
                    "PNG and uint16 .npy, 1 for float files; 0.001 reads float millimetres)")
        ->check(CLI::PositiveNumber);
  }

  PlannerConfig LoadConfig() const {
    if (config.empty()) return config::ConfigFromNode(YAML::Node(), "--camera", camera).planner;
    return config::ReadConfigFile(config, camera).planner;
  }

  DepthImage LoadImage(const PlannerConfig& planner) const {
    DepthReadOptions options;
    options.png_scale = png_scale;
    if (depth_scale > 0) {
      options.png_scale = options.npy_uint16_scale = options.float_scale = depth_scale;
    }
    options.range = planner.scene.range;
    return ReadDepthImage(depth, intrinsics, options);
  }

  std::optional<Pose> LoadPose() const {
    if (camera_pose.empty()) return std::nullopt;
    return ReadPose(camera_pose);
  }
};

void CheckExtension(const std::string& path, const std::vector<std::string>& allowed,
                    const std::string& flag) {
  const std::string ext = fs::path(path).extension().string();
  for (const auto& a : allowed) {
    if (ext == a) return;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  GADS_THROW(flag << " " << path << ": extension '" << ext << "' not supported; expected " << list);
}

void WritePng(const std::string& path, const cv::Mat& image) {
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
  GADS_THROW_UNLESS(WriteImageFile(path, image), path << ": cannot write PNG");
}

/// "S", plus " (message)" when the message says more than S (a leading
/// "S: " of the message is not repeated): "ok", not "ok (ok)".
std::string StatusText(const std::string& status, const std::string& message) {
  std::string detail = message;
  if (detail.rfind(status + ": ", 0) == 0) detail = detail.substr(status.size() + 2);
  if (detail.empty() || detail == status) return status;
  return status + " (" + detail + ")";
}

// Checks the camera pose from `pose_path` against the table found with it
// (CheckCameraPoseAgainstTable): throws on the x,y,z,w quaternion mistake,
// prints a warning when the table faces down otherwise.
void CheckPoseAgainstTable(const std::string& pose_path, const Pose& X_WC, const Pose& X_CT,
                           const std::string& program) {
  if (pose_path.empty()) return;
  const std::string warning = CheckCameraPoseAgainstTable(X_WC, X_CT, pose_path);
  if (!warning.empty()) std::cerr << program << ": " << warning << "\n";
}

Scene AnalyzeOrExplain(const DepthImage& image, const std::optional<Pose>& X_WC,
                       const PlannerConfig& config, const InputFlags& in, const std::string& program) {
  const Scene scene = AnalyzeScene(image, X_WC ? &*X_WC : nullptr, config.scene);
  if (X_WC && scene.status != SceneStatus::kNoTable) {
    CheckPoseAgainstTable(in.camera_pose, *X_WC, scene.X_CT, program);
  }
  return scene;
}

// ------------------------------------------------------------------ synth --
Command AddSynth(CLI::App* app) {
  auto* sub = app->add_subcommand("synth", "render a synthetic clutter scene (depth, intrinsics, pose)");
  auto out = std::make_shared<std::string>();
  auto objects = std::make_shared<int>(8);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto height = std::make_shared<double>(0.65);
  auto tilt = std::make_shared<double>(0.0);
  sub->add_option("--out", *out, "output folder")->required();
  sub->add_option("--num-objects", *objects, "number of objects")->capture_default_str()->check(CLI::Range(0, 40));
  AddDeprecatedOption(sub, "--objects", "--num-objects", objects.get())->check(CLI::Range(0, 40));
  sub->add_option("--seed", *seed, "scene seed")->capture_default_str();
  sub->add_option("--height", *height, "camera height above the table [m]")->capture_default_str()
      ->check(CLI::Range(0.2, 3.0));
  sub->add_option("--tilt", *tilt, "camera tilt from straight down [rad]")->capture_default_str()
      ->check(CLI::Range(0.0, 1.2));
  return {sub, [=] {
            fs::create_directories(*out);
            const SyntheticScene scene = MakeClutterScene(*objects, 0.13, *seed);
            const CameraIntrinsics k = DefaultSyntheticIntrinsics();
            const Pose X_WC = *tilt > 0
                                  ? LookAtCamera(Eigen::Vector3d(0, -*height * std::sin(*tilt), *height * std::cos(*tilt)),
                                                 Eigen::Vector3d::Zero())
                                  : StraightDownCamera(*height);
            const SyntheticRender render = RenderSyntheticScene(scene, k, X_WC);
            const std::string base = (fs::path(*out)).string() + "/";
            WriteDepthMap(base + "depth.npy", render.depth);
            WriteDepthMap(base + "depth.png", render.depth);
            // 16-bit mm PNGs look black in viewers: a colour picture beside
            // them (as `gads view` writes; gads-driver --folder skips it).
            WritePng(ColorPreviewPath(base + "depth.png"), RenderDepthPreview(render.depth));
            WriteIntrinsics(base + "intrinsics.json", k);
            WritePose(base + "camera_pose.json", X_WC);
            cv::Mat ids;
            render.object_id.convertTo(ids, CV_8UC1, 255.0 / std::max(1, *objects));
            WritePng(base + "object_ids.png", ids);
            std::cout << "wrote " << base << "depth.npy, depth.png (16-bit mm), depth.color.png, intrinsics.json, "
                      << "camera_pose.json, object_ids.png (" << scene.objects.size() << " objects)\n";
            return kExitOk;
          }};
}

// ------------------------------------------------------------------- view --
Command AddView(CLI::App* app) {
  auto* sub = app->add_subcommand("view", "write the virtual depth map seen from direction (theta, phi)");
  auto in = std::make_shared<InputFlags>();
  auto theta = std::make_shared<double>(0.0);
  auto phi = std::make_shared<double>(0.0);
  auto size = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  in->Add(sub);
  sub->add_option("--theta", *theta, "azimuth [rad]")->required();
  sub->add_option("--phi", *phi, "inclination [rad], 0 <= phi < pi/2")->required()
      ->check(CLI::Range(0.0, M_PI / 2 - 1e-6));
  sub->add_option("--size", *size, "output size WxH (default: the input's size)");
  sub->add_option("--out", *out, "output .npy (float32 m) or .png (16-bit mm)")->required();
  return {sub, [=] {
            CheckExtension(*out, {".npy", ".png"}, "--out");
            const PlannerConfig config = in->LoadConfig();
            const DepthImage image = in->LoadImage(config);
            const Scene scene = AnalyzeOrExplain(image, in->LoadPose(), config, *in, "gads view");
            if (scene.status == SceneStatus::kNoTable) {
              std::cerr << "gads view: " << in->depth << ": no table plane found (" << scene.message << ")\n";
              return kExitFailure;
            }
            ReprojectionConfig rc = config.reprojection;
            rc.width = 0;
            rc.height = 0;
            if (!size->empty()) {
              int w = 0, h = 0;
              char x = 0;
              std::istringstream s(*size);
              GADS_THROW_UNLESS((s >> w >> x >> h) && x == 'x' && w > 0 && h > 0 && w <= 8192 && h <= 8192,
                                "--size '" << *size << "': expected WxH with 1 <= W, H <= 8192, e.g. 256x256");
              rc.width = w;
              rc.height = h;
            }
            const Reprojector reprojector(scene, rc);
            const Hemisphere hemisphere(scene.X_TC(), config.hemisphere);
            ReprojectionScratch scratch;
            cv::Mat view;
            reprojector.Render(hemisphere.CameraPose({WrapTwoPi(*theta), *phi}), &scratch, &view);
            if (fs::path(*out).has_parent_path()) fs::create_directories(fs::path(*out).parent_path());
            // Beside the depth map (16-bit mm PNGs look black in viewers):
            // a colour picture with its metre range; both or neither.
            const cv::Mat preview = RenderDepthPreview(view);
            const std::string preview_path = ColorPreviewPath(*out);
            WriteDepthMap(*out, view);
            try {
              WritePng(preview_path, preview);
            } catch (...) {
              std::remove(out->c_str());
              throw;
            }
            std::cout << "wrote " << *out << " (" << view.cols << "x" << view.rows << ", theta=" << *theta
                      << ", phi=" << *phi << ", scene: " << ToString(scene.status) << ") and "
                      << preview_path << " (8-bit colour preview)\n";
            return kExitOk;
          }};
}

// ------------------------------------------------------------------ seeds --
Command AddSeeds(CLI::App* app) {
  auto* sub = app->add_subcommand("seeds", "candidate approach directions from surface normals");
  auto in = std::make_shared<InputFlags>();
  auto method = std::make_shared<std::string>("smoothed-normals");
  auto m = std::make_shared<int>(12);
  auto seed = std::make_shared<std::uint64_t>(0);
  auto json = std::make_shared<std::string>();
  auto vis = std::make_shared<std::string>();
  in->Add(sub);
  sub->add_option("--method", *method, "smoothed-normals | normal-histogram")->capture_default_str()
      ->check(CLI::IsMember({"smoothed-normals", "normal-histogram"}));
  sub->add_option("--m", *m, "number of seeds")->capture_default_str()->check(CLI::Range(1, 1000));
  sub->add_option("--seed", *seed, "random seed")->capture_default_str();
  sub->add_option("--json", *json, "write JSON to FILE, or - for stdout");
  sub->add_option("--vis", *vis, "write a PNG of the seeds over the depth image");
  return {sub, [=] {
            if (!vis->empty()) CheckExtension(*vis, {".png"}, "--vis");
            const PlannerConfig config = in->LoadConfig();
            const DepthImage image = in->LoadImage(config);
            const Scene scene = AnalyzeOrExplain(image, in->LoadPose(), config, *in, "gads seeds");
            nlohmann::ordered_json j;  // status first (docs/plan-json.md)
            j["status"] = ToString(scene.status);
            j["message"] = scene.message;
            j["method"] = *method;
            j["seeds"] = nlohmann::json::array();
            std::vector<DirectionSeed> seeds;
            if (scene.status == SceneStatus::kOk) {
              if (*method == "smoothed-normals") {
                SmoothedNormalsConfig c = config.smoothed_normals;
                c.m = *m;
                c.phi_max = config.phi_max;
                seeds = SampleSmoothedNormals(scene, c, *seed);
              } else {
                NormalHistogramConfig c = config.normal_histogram;
                c.m = *m;
                c.phi_max = config.phi_max;
                seeds = NormalHistogramSeeds(scene, c);
              }
            }
            for (const auto& s : seeds) {
              nlohmann::ordered_json e = {{"theta", s.direction.theta}, {"phi", s.direction.phi},
                                  {"support", s.support},
                                  {"normal_table", {s.n_T.x(), s.n_T.y(), s.n_T.z()}}};
              if (s.pixel_index >= 0) {
                e["pixel"] = {s.pixel_index % scene.intrinsics.width, s.pixel_index / scene.intrinsics.width};
                e["point_table"] = {s.p_T.x(), s.p_T.y(), s.p_T.z()};
              }
              j["seeds"].push_back(e);
            }
            ShortenFloats(&j);
            if (!json->empty()) WriteJson(j, *json);
            if (*json != "-") {
              std::cout << "scene: " << StatusText(ToString(scene.status), scene.message) << "; "
                        << seeds.size() << " " << *method << " seeds\n";
              for (size_t i = 0; i < seeds.size(); ++i) {
                const auto& s = seeds[i];
                std::printf("  %2zu theta=%.3f phi=%.3f", i, s.direction.theta, s.direction.phi);
                if (s.pixel_index >= 0) {
                  std::printf("  from pixel (%d, %d), point_T (%.3f, %.3f, %.3f)", s.pixel_index % scene.intrinsics.width,
                              s.pixel_index / scene.intrinsics.width, s.p_T.x(), s.p_T.y(), s.p_T.z());
                }
                std::printf("  support %d\n", s.support);
              }
            }
            if (!vis->empty() && scene.status != SceneStatus::kNoTable) {
              WritePng(*vis, RenderSeedsFigure(scene, seeds, config.phi_max));
              if (*json != "-") std::cout << "wrote " << *vis << "\n";
            }
            return kExitOk;
          }};
}

// ------------------------------------------------------------------- plan --
Command AddPlan(CLI::App* app) {
  auto* sub = app->add_subcommand("plan", "plan a 6-DoF grasp on a depth frame");
  auto in = std::make_shared<InputFlags>();
  auto method = std::make_shared<std::string>();
  auto k = std::make_shared<int>(0);
  auto seed = std::make_shared<std::optional<std::uint64_t>>();
  auto json = std::make_shared<std::string>();
  auto vis = std::make_shared<std::string>();
  auto workers = std::make_shared<int>(-1);
  auto mask = std::make_shared<std::string>();
  auto roi = std::make_shared<std::string>();
  in->Add(sub);
  sub->add_option("--mask", *mask,
                  "target object(s): PNG of the depth map's size, non-zero on the target "
                  "(gqcnn segmask convention); grasps only on it, every point still an obstacle");
  sub->add_option("--roi", *roi,
                  "target rectangle X,Y,W,H of the depth map [px]; with --mask: their intersection");
  sub->add_option("--method", *method,
                  "gads | cem-random | smoothed-normals | normal-histogram | random | top-down");
  sub->add_option("--k", *k, "top-k for direction quality")->check(CLI::Range(1, 1000000));
  sub->add_option("--seed", *seed, "random seed");
  sub->add_option("--planner-workers", *workers,
                  "planner worker threads (default: config; 0 = hardware threads)")
      ->check(CLI::Range(0, 256));
  AddDeprecatedOption(sub, "--workers", "--planner-workers", workers.get())->check(CLI::Range(0, 256));
  sub->add_option("--json", *json, "write the plan JSON to FILE, or - for stdout");
  sub->add_option("--vis", *vis, "write a PNG figure of the plan");
  return {sub, [=] {
            if (!vis->empty()) CheckExtension(*vis, {".png"}, "--vis");
            PlannerConfig config = in->LoadConfig();
            if (*workers >= 0) config.num_workers = *workers;
            PlanOptions options;
            if (!method->empty()) options.method = ParseMethod(*method);
            if (*k > 0) options.k = *k;
            if (seed->has_value()) options.seed = **seed;
            const DepthImage image = in->LoadImage(config);
            if (auto target = TargetMaskOf(*mask, *roi, image.depth.size())) options.target_mask = *target;
            const std::optional<Pose> X_WC = in->LoadPose();
            const Planner planner(config);
            const PlanResult result = planner.Plan(image, X_WC ? &*X_WC : nullptr, options);
            if (X_WC && result.status != PlanStatus::kNoTable) {
              CheckPoseAgainstTable(in->camera_pose, *X_WC, X_WC->inverse(Eigen::Isometry) * result.X_WT,
                                    "gads plan");
            }
            // Both outputs or neither: the figure is drawn before anything
            // is written, and the JSON removed again if the PNG fails.
            cv::Mat figure;
            if (!vis->empty()) {
              // The scene analysis once more, for the figure's overlay of what it found.
              const Scene scene = AnalyzeScene(image, X_WC ? &*X_WC : nullptr, config.scene);
              figure = RenderPlanFigure(result, image, result.X_WC, config, &scene);
            }
            if (!json->empty()) WriteJson(PlanResultToJson(result), *json);
            if (*json != "-") {
              std::printf("%s\nmethod: %s, k=%d, seed=%llu, %zu directions evaluated\n",
                          ("status: " + StatusText(ToString(result.status), result.message)).c_str(),
                          ToString(result.method), result.k,
                          static_cast<unsigned long long>(result.seed), result.directions.size());
              if (result.grasp) {
                const auto& g = *result.grasp;
                const Eigen::Vector3d p = g.X_WG.translation();
                std::printf("approach: theta=%.3f phi=%.3f quality=%.3f\n", result.direction.theta,
                            result.direction.phi, result.direction_quality);
                std::printf("grasp: position_world (%.4f, %.4f, %.4f) m, width %.4f m, quality %.3f, "
                            "input pixel (%.1f, %.1f)\n",
                            p.x(), p.y(), p.z(), g.width, g.quality, g.input_pixel.x(), g.input_pixel.y());
              }
              for (size_t i = 0; i < result.alternatives.size(); ++i) {
                const Grasp6& g = result.alternatives[i].grasp;
                const Eigen::Vector3d p = g.X_WG.translation();
                std::printf("alternative %zu: theta=%.3f phi=%.3f, position_world (%.4f, %.4f, %.4f) m, "
                            "quality %.3f\n",
                            i + 1, g.direction.theta, g.direction.phi, p.x(), p.y(), p.z(), g.quality);
              }
              std::printf("timing: selection %.1f ms, total %.1f ms\n", result.timing_ms.selection,
                          result.timing_ms.total);
            }
            if (!vis->empty()) {
              try {
                WritePng(*vis, figure);
              } catch (...) {
                if (!json->empty() && *json != "-") std::remove(json->c_str());
                throw;
              }
              if (*json != "-") std::cout << "wrote " << *vis << "\n";
            }
            if (!json->empty() && *json != "-") std::cout << "wrote " << *json << "\n";
            return kExitOk;
          }};
}

// ----------------------------------------------------------------- config --
Command AddConfig(CLI::App* app) {
  auto* sub = app->add_subcommand("config", "print or check the configuration file");
  auto dump = std::make_shared<bool>(false);
  auto file = std::make_shared<std::string>();
  sub->add_flag("--print-config", *dump,
                "print the whole config file (all sections) as YAML (defaults, or --config applied)");
  AddDeprecatedFlag(sub, "--dump", "--print-config", dump.get());
  sub->add_option("--config", *file, "GADS config file to check (every section) and apply");
  return {sub, [=] {
            const config::FileConfig config = file->empty() ? config::FileConfig{} : config::ReadConfigFile(*file);
            // Every section's values too: valid here means every program
            // accepts the file.
            if (!file->empty()) ThrowIfInvalid(config, *file + ": invalid config");
            if (*dump || file->empty()) {
              std::cout << config::DumpConfig(config);
            } else {
              std::cout << *file << ": valid\n";
            }
            return kExitOk;
          }};
}

}  // namespace

void RegisterOfflineCommands(CLI::App* app, std::vector<Command>* commands) {
  commands->push_back(AddSynth(app));
  commands->push_back(AddView(app));
  commands->push_back(AddSeeds(app));
  commands->push_back(AddPlan(app));
  commands->push_back(AddConfig(app));
}

}  // namespace gads::cli
