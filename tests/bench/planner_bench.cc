// Planner benchmarks (issue 3): the quality tensor of one 256 x 256 view and
// a full `gads` selection (12 + 8 + 8 = 28 view evaluations) on 640 x 480.
#include <benchmark/benchmark.h>

#include "gads/core/check.h"
#include "gads/core/learned_quality_model.h"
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

// The learned model (issue 10) on the same view, one core: the analytic
// model's geometry plus the network (docs/learned-model.md). Run with
// OPENCV_FOR_THREADS_NUM=1 for the one-core figure.
void BM_LearnedQualityTensor256(benchmark::State& state) {
  PlannerConfig config;
  config.quality_model = QualityModelKind::kLearned;
  std::unique_ptr<QualityModel> model;
  try {
    model = MakeQualityModel(config);
  } catch (const InputError& e) {
    state.SkipWithError(e.what());
    return;
  }
  const SyntheticScene scene = MakeClutterScene(10, 0.13, 3);
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  const cv::Mat depth = RenderSyntheticScene(scene, k, StraightDownCamera(0.62)).depth;
  auto scratch = model->MakeScratch();
  QualityTensor tensor;
  for (auto _ : state) {
    model->Evaluate(depth, k, scratch.get(), &tensor);
    benchmark::DoNotOptimize(tensor.quality.data());
  }
  state.counters["entries"] = static_cast<double>(tensor.size());
}
BENCHMARK(BM_LearnedQualityTensor256)->Unit(benchmark::kMillisecond)->UseRealTime();

// The network alone on a 256 x 256 input (its share of the learned model's
// cost): /0 the whole network (all L*K channels of every cell), /1 up to its
// output head, which is what Evaluate() runs when the model has a sparse
// head (the head is then computed at the feasible bins only).
void BM_LearnedNetwork256(benchmark::State& state) {
  std::unique_ptr<LearnedQualityModel> model;
  try {
    model = std::make_unique<LearnedQualityModel>(ResolveModelFile(""), GripperConfig{},
                                                  AnalyticModelConfig{});
  } catch (const InputError& e) {
    state.SkipWithError(e.what());
    return;
  }
  const bool features = state.range(0) == 1;
  if (features && !model->has_sparse_head()) {
    state.SkipWithError("the shipped model has no sparse head");
    return;
  }
  const int shape[] = {1, 1, 256, 256};
  cv::Mat blob(4, shape, CV_32F, cv::Scalar(0.0f));
  auto scratch = model->MakeScratch();
  for (auto _ : state) {
    const cv::Mat out = features ? model->RunFeatures(blob, scratch.get())
                                 : model->RunNetwork(blob, scratch.get());
    benchmark::DoNotOptimize(out.data);
  }
  state.SetLabel(features ? "features" : "whole network");
}
BENCHMARK(BM_LearnedNetwork256)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// A `gads` plan with the analytic (0) and the learned (1) model.
void BM_PlanGadsByModel(benchmark::State& state) {
  PlannerConfig config;
  config.quality_model = state.range(0) == 1 ? QualityModelKind::kLearned : QualityModelKind::kAnalytic;
  std::unique_ptr<Planner> planner;
  try {
    planner = std::make_unique<Planner>(config);
  } catch (const InputError& e) {
    state.SkipWithError(e.what());
    return;
  }
  const DepthImage& image = ClutterFrame();
  bench::Samples total;
  for (auto _ : state) {
    const PlanResult r = planner->Plan(image, nullptr, PlanOptions{});
    total.Add(r.timing_ms.total);
    benchmark::DoNotOptimize(r.direction_quality);
  }
  total.Report(state);
  state.SetLabel(ToString(config.quality_model));
  state.counters["workers"] = planner->num_workers();
}
BENCHMARK(BM_PlanGadsByModel)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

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
