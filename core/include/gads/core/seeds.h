#pragma once
/// @file
/// Initial approach-direction candidates from surface normals: Algorithm 2
/// of the paper (SampleSmoothedNormals) and its Surface Normal Histogram
/// baseline.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gads/core/direction.h"
#include "gads/core/limits.h"
#include "gads/core/scene.h"

namespace gads {

/// Parameters of SampleSmoothedNormals (paper defaults).
struct SmoothedNormalsConfig {
  int m = 12;                 ///< number of seeds, >= 1
  double epsilon = 0.015;     ///< neighbourhood radius [m], > 0
  /// pi / 7 [rad], (0, pi/2]. Within a PlannerConfig: left at this default
  /// or equal to PlannerConfig::phi_max (which the planner passes here).
  double phi_max = 0.448798950512827605;
  int max_tries = 50;         ///< draws per seed before giving up, >= 1

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// Parameters of the Surface Normal Histogram baseline.
struct NormalHistogramConfig {
  int m = 12;                          ///< number of top bins returned, >= 1
  int theta_bins = 16;                 ///< bins over [0, 2 pi), in [1, kMaxThetaBins]
  /// 0.02 pi [rad], > 0, at most kMaxPhiBins bins up to phi_max.
  double phi_bin_width = 0.0628318530717958648;
  /// pi / 7 [rad], (0, pi/2]. Within a PlannerConfig: left at this default
  /// or equal to PlannerConfig::phi_max (which the planner passes here).
  double phi_max = 0.448798950512827605;

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// One candidate direction and where it came from.
struct DirectionSeed {
  ApproachDirection direction;  ///< (theta, phi) in T
  int pixel_index = -1;         ///< source pixel v * width + u (-1: a bin)
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();  ///< source point in T [m]
  Eigen::Vector3d n_T = Eigen::Vector3d::UnitZ(); ///< smoothed normal in T
  int support = 0;              ///< normals in the ball / in the bin
};

/// Algorithm 2: draws m object points uniformly, averages the normals of
/// their epsilon-ball by the first eigenvector of M = sum n n^T (sign toward
/// the camera), converts to (theta, phi) in T and redraws while phi > phi_max
/// (at most max_tries draws per seed; fewer than m seeds come back when the
/// tries run out). Deterministic for a given seed. Requires status kOk.
std::vector<DirectionSeed> SampleSmoothedNormals(
    const Scene& scene, const SmoothedNormalsConfig& config,
    std::uint64_t seed);

/// Surface Normal Histogram: all object normals as (theta, phi), binned;
/// returns the centres of the m fullest bins with phi <= phi_max, fullest
/// first (ties by bin index). Requires status kOk.
std::vector<DirectionSeed> NormalHistogramSeeds(
    const Scene& scene, const NormalHistogramConfig& config);

}  // namespace gads
