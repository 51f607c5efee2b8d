// Front-end benchmarks (issue 2): cloud + table + normals on a 640 x 480
// frame, one re-projection to 256 x 256, and the whole front end of one plan
// (scene, smoothed-normal seeds and 28 re-projections).
#include <filesystem>

#include <benchmark/benchmark.h>

#include "gads/core/containers.h"
#include "gads/core/depth_io.h"
#include "gads/core/hemisphere.h"
#include "gads/core/reprojection.h"
#include "gads/core/scene.h"
#include "gads/core/seeds.h"
#include "gads/core/synthetic_scene.h"
#include "bench_scenes.h"
#include "gads/core/thread_pool.h"

namespace gads {
namespace {

using bench::ClutterFrame;

void BM_CloudTableNormals(benchmark::State& state) {
  const DepthImage& image = ClutterFrame();
  SceneScratch scene_scratch;  // warm, as the planner's
  for (auto _ : state) {
    Scene scene = AnalyzeScene(image, nullptr, SceneConfig{}, &scene_scratch);
    benchmark::DoNotOptimize(scene.object_indices.data());
  }
}
BENCHMARK(BM_CloudTableNormals)->Unit(benchmark::kMillisecond)->UseRealTime();

// Scene analysis of a real PrimeSense frame (640x480, from ../shared; the
// case reports an error and is skipped when the data is absent).
// Reads the first real PrimeSense clutter frame from ../shared into `image`
// and `X_WC`; false (the case skipped with an error) when it is absent.
bool LoadRealFrame(benchmark::State& state, DepthImage* image, Pose* X_WC) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(GADS_SOURCE_DIR) / ".." / "shared" / "data" / "real-depth" /
                       "clutter-primesense";
  if (!fs::exists(dir / "depth_0.npy")) {
    state.SkipWithError("../shared/data/real-depth absent: real-frame case skipped");
    return false;
  }
  image->depth = ReadDepthMap((dir / "depth_0.npy").string(), DepthReadOptions{});
  image->intrinsics = ReadIntrinsics((dir / "primesense.intr").string());
  *X_WC = ReadPose((dir / "primesense.tf").string());
  return true;
}

void BM_CloudTableNormalsRealFrame(benchmark::State& state) {
  DepthImage image;
  Pose X_WC;
  if (!LoadRealFrame(state, &image, &X_WC)) return;
  SceneScratch scene_scratch;
  for (auto _ : state) {
    const Scene scene = AnalyzeScene(image, &X_WC, SceneConfig{}, &scene_scratch);
    benchmark::DoNotOptimize(scene.object_indices.data());
  }
}
BENCHMARK(BM_CloudTableNormalsRealFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// The container test alone (RemoveContainers) on the real frame's object
// points: arg 0 the floor rule only (walls_without_floor and thin_rim off),
// 1 the floor rule and the walls rule (the height map's ridges, their
// straight runs and the corner test) without thin_rim, 2 the defaults (both
// rules, thin_rim on).
void BM_ContainerTestRealFrame(benchmark::State& state) {
  DepthImage image;
  Pose X_WC;
  if (!LoadRealFrame(state, &image, &X_WC)) return;
  SceneConfig off;
  off.containers.enabled = false;
  SceneScratch scene_scratch;
  const Scene scene = AnalyzeScene(image, &X_WC, off, &scene_scratch, SceneStages::kObjects);
  ContainerConfig config;
  config.walls_without_floor = state.range(0) >= 1;
  config.thin_rim = state.range(0) == 2;
  ContainerScratch scratch;
  for (auto _ : state) {
    std::vector<int> indices = scene.object_indices;
    cv::Mat mask = scene.object_mask.clone();
    const ContainerResult r = RemoveContainers(scene.cloud.points_C, scene.cloud.width, scene.cloud.height,
                                               scene.X_TC(), config, &indices, &mask, &scratch);
    benchmark::DoNotOptimize(r.container_points);
  }
  state.counters["object_points"] = static_cast<double>(scene.object_indices.size());
}
BENCHMARK(BM_ContainerTestRealFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Reprojection256(benchmark::State& state) {
  const Scene scene = AnalyzeScene(ClutterFrame(), nullptr, SceneConfig{});
  const Reprojector reprojector(scene, ReprojectionConfig{});
  const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
  ReprojectionScratch scratch;
  cv::Mat out;
  int i = 0;
  for (auto _ : state) {
    reprojector.Render(hemisphere.CameraPose({0.3 * (i++ % 20), 0.4}), &scratch, &out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["points"] = reprojector.num_points();
}
BENCHMARK(BM_Reprojection256)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrontEndWith28Reprojections(benchmark::State& state) {
  const DepthImage& image = ClutterFrame();
  SceneScratch scene_scratch;
  ReprojectionScratch scratch;
  cv::Mat out;
  for (auto _ : state) {
    const Scene scene = AnalyzeScene(image, nullptr, SceneConfig{}, &scene_scratch);
    const auto seeds = SampleSmoothedNormals(scene, SmoothedNormalsConfig{}, 1);
    const Reprojector reprojector(scene, ReprojectionConfig{});
    const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
    for (int v = 0; v < 28; ++v) {
      reprojector.Render(hemisphere.CameraPose({0.2 * v, 0.3}), &scratch, &out);
    }
    benchmark::DoNotOptimize(seeds.data());
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_FrontEndWith28Reprojections)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same front end with the 28 re-projections spread over the worker pool
// (hardware threads), as the planner runs them.
void BM_FrontEndWith28ReprojectionsOnPool(benchmark::State& state) {
  const DepthImage& image = ClutterFrame();
  ThreadPool pool(0);
  std::vector<ReprojectionScratch> scratch(pool.size());
  std::vector<cv::Mat> out(pool.size());
  SceneScratch scene_scratch;
  for (auto _ : state) {
    const Scene scene = AnalyzeScene(image, nullptr, SceneConfig{}, &scene_scratch);
    const auto seeds = SampleSmoothedNormals(scene, SmoothedNormalsConfig{}, 1);
    const Reprojector reprojector(scene, ReprojectionConfig{});
    const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
    pool.ParallelFor(28, [&](int v, int worker) {
      reprojector.Render(hemisphere.CameraPose({0.2 * v, 0.3}), &scratch[worker], &out[worker]);
    });
    benchmark::DoNotOptimize(seeds.data());
  }
  state.counters["workers"] = pool.size();
}
BENCHMARK(BM_FrontEndWith28ReprojectionsOnPool)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace gads

BENCHMARK_MAIN();
