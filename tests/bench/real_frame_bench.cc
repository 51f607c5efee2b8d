// Real-frame benchmarks (issue 11): the shared PrimeSense frames
// (../shared/data/real-depth; every case is skipped with a message when they
// are absent), planned warm with deploy/primesense.yaml, stage by stage. Each
// case cycles through the frames of its set and reports the p50 and p95 of
// its per-iteration wall times as counters (p50_ms, p95_ms), besides Google
// Benchmark's mean. The one-shot CLI is measured separately by
// tests/bench/oneshot_plan_bench.py.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "gads/core/depth_io.h"
#include "gads/core/hemisphere.h"
#include "gads/core/planner.h"
#include "gads/core/reprojection.h"
#include "gads/core/scene.h"
#include "gads/core/seeds.h"
#include "gads/yaml/config_yaml.h"
#include "bench_scenes.h"

namespace gads {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using bench::Samples;

// The frames of one shared set, their pose and the planner config they are used with.
struct RealSet {
  std::vector<DepthImage> frames;
  Pose X_WC = Pose::Identity();
  PlannerConfig config;
};

fs::path SharedDir(const std::string& set) {
  return fs::path(GADS_SOURCE_DIR) / ".." / "shared" / "data" / "real-depth" / set;
}

// Reads every depth_N.npy of `set` (empty when ../shared is absent).
RealSet LoadSet(const std::string& set) {
  RealSet out;
  const fs::path dir = SharedDir(set);
  if (!fs::exists(dir / "depth_0.npy")) return out;
  const CameraIntrinsics k = ReadIntrinsics((dir / "primesense.intr").string());
  for (int i = 0; fs::exists(dir / ("depth_" + std::to_string(i) + ".npy")); ++i) {
    DepthImage image;
    image.depth = ReadDepthMap((dir / ("depth_" + std::to_string(i) + ".npy")).string(), {});
    image.intrinsics = k;
    out.frames.push_back(std::move(image));
  }
  out.X_WC = ReadPose((dir / "primesense.tf").string());
  out.config = yaml::ReadPlannerConfigFile(std::string(GADS_SOURCE_DIR) + "/deploy/primesense.yaml");
  return out;
}

const RealSet& Set(int which) {
  static const RealSet clutter = LoadSet("clutter-primesense");
  static const RealSet single = LoadSet("single_object-primesense");
  return which == 0 ? clutter : single;
}

const char* SetName(int which) { return which == 0 ? "clutter" : "single_object"; }

// Skips the case (with the reason) when the shared frames are absent.
bool Usable(const RealSet& set, benchmark::State& state) {
  if (!set.frames.empty()) return true;
  state.SkipWithError("../shared/data/real-depth absent: real-frame case skipped");
  return false;
}

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Scene analysis (sanitize + cloud, RANSAC table, object mask, normals), warm scratch.
void BM_RealScene(benchmark::State& state) {
  const RealSet& set = Set(static_cast<int>(state.range(0)));
  if (!Usable(set, state)) return;
  SceneScratch scratch;
  Samples total, table, objects, normals, sanitize, filter;
  size_t i = 0;
  for (auto _ : state) {
    const Scene scene = AnalyzeScene(set.frames[i++ % set.frames.size()], &set.X_WC,
                                     set.config.scene, &scratch);
    benchmark::DoNotOptimize(scene.object_indices.data());
    total.Add(scene.timing_ms.total);
    sanitize.Add(scene.timing_ms.sanitize);
    filter.Add(scene.timing_ms.filter);
    table.Add(scene.timing_ms.table);
    objects.Add(scene.timing_ms.objects);
    normals.Add(scene.timing_ms.normals);
  }
  total.Report(state);
  state.counters["sanitize_p50_ms"] = sanitize.Percentile(0.5);
  state.counters["filter_p50_ms"] = filter.Percentile(0.5);
  state.counters["table_p50_ms"] = table.Percentile(0.5);
  state.counters["objects_p50_ms"] = objects.Percentile(0.5);
  state.counters["normals_p50_ms"] = normals.Percentile(0.5);
  state.SetLabel(SetName(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_RealScene)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The analysis of an earlier frame for the fused collision check of the
// second sight: up to the table only (SceneStages::kTable).
void BM_RealSceneTable(benchmark::State& state) {
  const RealSet& set = Set(0);
  if (!Usable(set, state)) return;
  SceneScratch scratch;
  Samples total;
  size_t i = 0;
  for (auto _ : state) {
    const Scene scene = AnalyzeScene(set.frames[i++ % set.frames.size()], &set.X_WC,
                                     set.config.scene, &scratch, SceneStages::kTable);
    benchmark::DoNotOptimize(scene.plane_C.data());
    total.Add(scene.timing_ms.total);
  }
  total.Report(state);
}
BENCHMARK(BM_RealSceneTable)->Unit(benchmark::kMillisecond)->UseRealTime();

// Analysed scenes of a set (for the per-view cases).
std::vector<Scene> Scenes(const RealSet& set) {
  std::vector<Scene> scenes;
  for (const auto& frame : set.frames) scenes.push_back(AnalyzeScene(frame, &set.X_WC, set.config.scene));
  return scenes;
}

// Algorithm 2: the smoothed-normal seeds of GADS.
void BM_RealSeeds(benchmark::State& state) {
  const RealSet& set = Set(0);
  if (!Usable(set, state)) return;
  const std::vector<Scene> scenes = Scenes(set);
  Samples ms;
  size_t i = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    const auto seeds = SampleSmoothedNormals(scenes[i++ % scenes.size()], set.config.smoothed_normals, 7);
    ms.Add(MsSince(start));
    benchmark::DoNotOptimize(seeds.data());
  }
  ms.Report(state);
}
BENCHMARK(BM_RealSeeds)->Unit(benchmark::kMillisecond)->UseRealTime();

// One virtual view (256 x 256) of a real scene, from a hemisphere direction; and the
// analytic model on it (range 1), with the planner's object-centre mask left out.
void BM_RealView(benchmark::State& state) {
  const RealSet& set = Set(0);
  if (!Usable(set, state)) return;
  const bool quality = state.range(0) == 1;
  const std::vector<Scene> scenes = Scenes(set);
  std::vector<Reprojector> reprojectors;
  std::vector<Hemisphere> hemispheres;
  for (const auto& scene : scenes) {
    reprojectors.emplace_back(scene, set.config.reprojection);
    hemispheres.emplace_back(scene.X_TC(), set.config.hemisphere);
  }
  const AnalyticQualityModel model(set.config.gripper, set.config.model);
  auto model_scratch = model.MakeScratch();
  ReprojectionScratch scratch;
  QualityTensor tensor;
  cv::Mat view;
  Samples ms;
  size_t i = 0;
  for (auto _ : state) {
    const size_t s = i % scenes.size();
    const ApproachDirection v{0.7 * static_cast<double>(i), 0.35 * static_cast<double>(i % 3) / 2.0};
    ++i;
    const Pose X_TV = hemispheres[s].CameraPose(v);
    if (!quality) {
      const auto start = Clock::now();
      reprojectors[s].Render(X_TV, &scratch, &view);
      ms.Add(MsSince(start));
      continue;
    }
    state.PauseTiming();
    reprojectors[s].Render(X_TV, &scratch, &view);
    state.ResumeTiming();
    const auto start = Clock::now();
    model.Evaluate(view, reprojectors[s].intrinsics(), model_scratch.get(), &tensor);
    ms.Add(MsSince(start));
    benchmark::DoNotOptimize(tensor.quality.data());
  }
  ms.Report(state);
  state.SetLabel(quality ? "quality (unmasked)" : "reprojection");
}
BENCHMARK(BM_RealView)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The long-lived planner of a set's config (one per process and alternatives
// setting, built on first use, never freed); `alternatives` false:
// alternatives.count = 0, the plan before alternatives across directions.
const Planner& RealPlanner(const RealSet& set, bool alternatives) {
  static Planner* planners[2] = {nullptr, nullptr};
  Planner*& planner = planners[alternatives ? 1 : 0];
  if (planner == nullptr) {
    PlannerConfig config = set.config;
    if (!alternatives) config.alternatives.count = 0;
    planner = new Planner(config);
  }
  return *planner;
}

// A whole warm plan (one long-lived planner, as in gadsd) on each frame of a set: total
// p50/p95 and the planner's own stage times (PlanTiming) as p50 counters. Third
// argument: 1 with the config's alternatives across directions, 0 without.
void BM_RealPlan(benchmark::State& state) {
  const RealSet& set = Set(static_cast<int>(state.range(0)));
  if (!Usable(set, state)) return;
  const Method method = state.range(1) == 0 ? Method::kGads : Method::kTopDown;
  const Planner* planner = &RealPlanner(set, state.range(2) != 0);
  PlanOptions options;
  options.method = method;
  Samples total, scene, seeds, selection, grasps, ranking, alternatives;
  double reprojection = 0, quality = 0, views = 0, found = 0;
  size_t i = 0;
  for (auto _ : state) {
    const PlanResult r = planner->Plan(set.frames[i++ % set.frames.size()], &set.X_WC, options);
    benchmark::DoNotOptimize(r.direction_quality);
    total.Add(r.timing_ms.total);
    scene.Add(r.timing_ms.scene);
    seeds.Add(r.timing_ms.seeds);
    selection.Add(r.timing_ms.selection);
    grasps.Add(r.timing_ms.grasps);
    ranking.Add(r.timing_ms.ranking);
    alternatives.Add(r.timing_ms.alternatives);
    found += static_cast<double>(r.alternatives.size());
    reprojection += r.timing_ms.reprojection;
    quality += r.timing_ms.quality;
    views += r.evaluated_views;
  }
  total.Report(state);
  state.counters["scene_p50_ms"] = scene.Percentile(0.5);
  state.counters["seeds_p50_ms"] = seeds.Percentile(0.5);
  state.counters["selection_p50_ms"] = selection.Percentile(0.5);
  state.counters["grasps_p50_ms"] = grasps.Percentile(0.5);
  state.counters["ranking_p50_ms"] = ranking.Percentile(0.5);
  state.counters["alternatives_p50_ms"] = alternatives.Percentile(0.5);
  state.counters["alternatives"] = found / static_cast<double>(state.iterations());
  state.counters["views"] = views / static_cast<double>(state.iterations());
  state.counters["reproj_ms_per_view"] = views > 0 ? reprojection / views : 0.0;
  state.counters["quality_ms_per_view"] = views > 0 ? quality / views : 0.0;
  state.SetLabel(std::string(SetName(static_cast<int>(state.range(0)))) + " " + ToString(method));
}
BENCHMARK(BM_RealPlan)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The shared 640 x 480 frame as a 1280 x 720 camera would see it (each pixel repeated 2 x 2,
// the middle 720 rows): the native resolution of the most common RealSense mode.
DepthImage As1280x720(const DepthImage& vga) {
  DepthImage out;
  cv::Mat doubled;
  cv::resize(vga.depth, doubled, cv::Size(), 2.0, 2.0, cv::INTER_NEAREST);
  const int top = (doubled.rows - 720) / 2;
  out.depth = doubled.rowRange(top, top + 720).clone();
  out.intrinsics = vga.intrinsics;
  out.intrinsics.width = 1280;
  out.intrinsics.height = 720;
  out.intrinsics.fx *= 2;
  out.intrinsics.fy *= 2;
  out.intrinsics.cx = 2 * vga.intrinsics.cx + 0.5;
  out.intrinsics.cy = 2 * vga.intrinsics.cy + 0.5 - top;
  return out;
}

// A warm plan with the default config, no workspace box and no self mask (what a new user
// runs), on the clutter frames at their own 640 x 480 (arg 0) and as 1280 x 720 frames
// (arg 1): total p50/p95 and the stage p50s of the scene analysis.
void BM_RealPlanDefaultConfig(benchmark::State& state) {
  const RealSet& set = Set(0);
  if (!Usable(set, state)) return;
  static const Planner* planner = new Planner(PlannerConfig{});
  std::vector<DepthImage> frames;
  for (const DepthImage& f : set.frames) frames.push_back(state.range(0) == 1 ? As1280x720(f) : f);
  Samples total, scene, selection, grasps, filter, objects;
  size_t i = 0;
  for (auto _ : state) {
    const PlanResult r = planner->Plan(frames[i++ % frames.size()], &set.X_WC);
    benchmark::DoNotOptimize(r.direction_quality);
    total.Add(r.timing_ms.total);
    scene.Add(r.timing_ms.scene);
    selection.Add(r.timing_ms.selection);
    grasps.Add(r.timing_ms.grasps);
    filter.Add(r.timing_ms.scene_stages.filter);
    objects.Add(r.timing_ms.scene_stages.objects);
  }
  total.Report(state);
  state.counters["scene_p50_ms"] = scene.Percentile(0.5);
  state.counters["scene_p95_ms"] = scene.Percentile(0.95);
  state.counters["filter_p50_ms"] = filter.Percentile(0.5);
  state.counters["objects_p50_ms"] = objects.Percentile(0.5);
  state.counters["selection_p50_ms"] = selection.Percentile(0.5);
  state.counters["grasps_p50_ms"] = grasps.Percentile(0.5);
  state.SetLabel(state.range(0) == 1 ? "clutter 1280x720" : "clutter 640x480");
}
BENCHMARK(BM_RealPlanDefaultConfig)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The second sight: planning on the frame seen from the chosen viewpoint (here the
// overview plan's own virtual view of it, as a 256 x 256 depth image).
void BM_RealSecondSight(benchmark::State& state) {
  const RealSet& set = Set(0);
  if (!Usable(set, state)) return;
  const Planner planner(set.config);
  struct Sight {
    DepthImage image;
    Pose X_WV;
    ApproachDirection direction;
    PlanOptions options;
  };
  // state.range(0) == 1: the overview frame is fused into the collision
  // check (collision.fuse_frames, as gads-sim and the driver send it).
  const bool fused = state.range(0) == 1;
  std::vector<Sight> sights;
  for (const auto& frame : set.frames) {
    const PlanResult r = planner.Plan(frame, &set.X_WC);
    if (r.status != PlanStatus::kOk) continue;
    PlanOptions options;
    if (fused) options.earlier_frames.push_back({frame, set.X_WC});
    sights.push_back({{r.view_depth, r.view_intrinsics}, r.X_WV, r.direction, options});
  }
  if (sights.empty()) {
    state.SkipWithError("no overview plan succeeded");
    return;
  }
  Samples total;
  size_t i = 0;
  for (auto _ : state) {
    const Sight& s = sights[i++ % sights.size()];
    const PlanResult r = planner.PlanSecondSight(s.image, s.X_WV, s.direction, s.options);
    total.Add(r.timing_ms.total);
    benchmark::DoNotOptimize(r.direction_quality);
  }
  total.Report(state);
}
BENCHMARK(BM_RealSecondSight)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace gads

BENCHMARK_MAIN();
