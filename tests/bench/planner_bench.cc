// Planner benchmarks (issue 3): the quality tensor of one 256 x 256 view and
// a full `gads` selection (12 + 8 + 8 = 28 view evaluations) on 640 x 480.
#include <benchmark/benchmark.h>

#include "gads/core/planner.h"
#include "gads/core/synthetic_scene.h"
#include "bench_scenes.h"

namespace gads {
namespace {

using bench::ClutterFrame;

void BM_QualityTensor256(benchmark::State& state) {
  const AnalyticQualityModel model(GripperConfig{}, AnalyticModelConfig{});
  const SyntheticScene scene = MakeClutterScene(10, 0.13, 3);
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  const cv::Mat depth = RenderSyntheticScene(scene, k, StraightDownCamera(0.62)).depth;
  auto scratch = model.MakeScratch();
  QualityTensor tensor;
  for (auto _ : state) {
    model.Evaluate(depth, k, scratch.get(), &tensor);
    benchmark::DoNotOptimize(tensor.quality.data());
  }
  state.counters["entries"] = static_cast<double>(tensor.size());
}
BENCHMARK(BM_QualityTensor256)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PlanMethod(benchmark::State& state) {
  const Method method = AllMethods()[state.range(0)];
  static Planner shared(PlannerConfig{});  // one long-lived planner and pool
  Planner* planner = &shared;
  const DepthImage& image = ClutterFrame();
  PlanOptions options;
  options.method = method;
  double reprojection = 0, quality = 0, views = 0;
  bench::Samples total, scene, selection;
  for (auto _ : state) {
    const PlanResult r = planner->Plan(image, nullptr, options);
    reprojection += r.timing_ms.reprojection;
    quality += r.timing_ms.quality;
    views += r.evaluated_views;
    total.Add(r.timing_ms.total);
    scene.Add(r.timing_ms.scene);
    selection.Add(r.timing_ms.selection);
    benchmark::DoNotOptimize(r.direction_quality);
  }
  total.Report(state);
  state.counters["scene_p50_ms"] = scene.Percentile(0.5);
  state.counters["selection_p50_ms"] = selection.Percentile(0.5);
  state.SetLabel(ToString(method));
  state.counters["views"] = views / state.iterations();
  state.counters["reproj_ms_per_view"] = reprojection / views;
  state.counters["quality_ms_per_view"] = quality / views;
  state.counters["workers"] = planner->num_workers();
}
BENCHMARK(BM_PlanMethod)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace gads

BENCHMARK_MAIN();
