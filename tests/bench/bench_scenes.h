#pragma once
/// @file
/// The frame every benchmark plans on: 10 objects of synthetic clutter seen
/// from a slightly tilted 640 x 480 camera 0.62 m above the table.

#include <algorithm>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "gads/core/depth_image.h"
#include "gads/core/synthetic_scene.h"

namespace gads::bench {

/// The shared benchmark frame (rendered once).
inline const DepthImage& ClutterFrame() {
  static const DepthImage image = [] {
    const SyntheticScene scene = MakeClutterScene(10, 0.13, 3);
    const Pose X_WC = LookAtCamera({0.0, -0.15, 0.62}, {0, 0, 0});
    DepthImage d;
    d.intrinsics = DefaultSyntheticIntrinsics();
    d.depth = RenderSyntheticScene(scene, d.intrinsics, X_WC).depth;
    return d;
  }();
  return image;
}

/// Per-iteration wall times [ms] of a benchmark case, reported as p50/p95
/// counters (Google Benchmark itself reports means).
class Samples {
 public:
  /// Records one iteration's time [ms].
  void Add(double ms) { ms_.push_back(ms); }
  /// The p-quantile (nearest rank) of the samples, 0 when there are none.
  double Percentile(double p) {
    if (ms_.empty()) return 0.0;
    std::sort(ms_.begin(), ms_.end());
    const size_t i = std::min(ms_.size() - 1, static_cast<size_t>(p * (ms_.size() - 1) + 0.5));
    return ms_[i];
  }
  /// Sets the counters <prefix>p50_ms and <prefix>p95_ms of `state`.
  void Report(benchmark::State& state, const std::string& prefix = "") {
    state.counters[prefix + "p50_ms"] = Percentile(0.50);
    state.counters[prefix + "p95_ms"] = Percentile(0.95);
  }

 private:
  std::vector<double> ms_;
};

}  // namespace gads::bench
