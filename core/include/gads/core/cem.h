#pragma once
/// @file
/// Cross-entropy search over approach directions with a Gaussian mixture
/// (paper Algorithm 3). Directions are handled in disk coordinates
/// (phi cos theta, phi sin theta), so the theta = 0 / 2 pi seam is continuous.

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gads/core/direction.h"
#include "gads/core/limits.h"

namespace gads {

/// A 2-D Gaussian mixture.
struct GaussianMixture2 {
  std::vector<double> weights;              ///< sum to 1
  std::vector<Eigen::Vector2d> means;       ///< component means
  std::vector<Eigen::Matrix2d> covariances; ///< symmetric positive definite
};

/// EM fitting parameters.
struct GmmFitConfig {
  int components = 2;             ///< n, >= 1
  int iterations = 30;            ///< EM iterations, in [1, kMaxEmIterations]
  double regularization = 1e-3;   ///< added to covariance diagonals [rad^2], > 0

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// Fits a mixture of min(components, points) Gaussians to `points` by EM,
/// initialised deterministically (k-means++ style from `rng`). A component
/// that gets no points in an iteration keeps its mean, covariance and
/// weight, and the weights are renormalised to sum to 1. Throws InputError
/// for an invalid config or no points.
GaussianMixture2 FitGaussianMixture(const std::vector<Eigen::Vector2d>& points,
                                    const GmmFitConfig& config,
                                    std::mt19937_64* rng);

/// Draws one sample from `gmm`.
Eigen::Vector2d SampleGaussianMixture(const GaussianMixture2& gmm,
                                      std::mt19937_64* rng);

/// Cross-entropy parameters (names as in the paper). The inclination limit
/// is not a member: RunCrossEntropy takes it (the planner passes its
/// PlannerConfig::phi_max).
struct CemConfig {
  int m = 12;        ///< initial samples, >= 1: RunCrossEntropy takes exactly m
  int c = 8;         ///< samples per CEM iteration, >= 1
  int r = 2;         ///< CEM iterations, >= 0
  int n = 2;         ///< mixture components, >= 1
  double p = 0.5;    ///< elite proportion, (0, 1]
  double regularization = 2e-3;  ///< covariance regularisation [rad^2], > 0
  int em_iterations = 30;  ///< EM iterations per mixture fit, in [1, kMaxEmIterations]

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// One scored direction and the CEM iteration that produced it (0 = seeds).
struct ScoredDirection {
  ApproachDirection direction;  ///< (theta, phi)
  double quality = 0.0;         ///< objective value
  int iteration = 0;            ///< 0 for the initial samples
};

/// Scores a batch of directions: writes one quality per direction.
using BatchObjective = std::function<void(
    const std::vector<ApproachDirection>& directions, std::vector<double>* qualities)>;

/// Runs r CEM iterations from the m directions `initial` (scored first):
/// fit the mixture to the p-elite of the latest batch, draw c new directions
/// (clamped to phi <= phi_max [rad]), score them. Returns every scored
/// direction in order (m + r c). Throws InputError for an invalid config,
/// phi_max outside (0, pi/2] or initial.size() != m.
std::vector<ScoredDirection> RunCrossEntropy(
    const std::vector<ApproachDirection>& initial, const CemConfig& config,
    double phi_max, const BatchObjective& objective, std::mt19937_64* rng);

/// A direction drawn uniformly in theta in [0, 2 pi), phi in [0, phi_max]
/// (as the paper's random baselines).
ApproachDirection SampleUniformDirection(double phi_max, std::mt19937_64* rng);

}  // namespace gads
