#include "gads/core/cem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "gads/core/check.h"
#include "gads/core/limits.h"
#include "gads/core/validate.h"

namespace gads {
namespace {

double GaussianDensity(const Eigen::Vector2d& x, const Eigen::Vector2d& mean,
                       const Eigen::Matrix2d& cov) {
  const Eigen::Vector2d d = x - mean;
  const double det = cov.determinant();
  if (!(det > 0)) return 0.0;
  const double m = d.dot(cov.inverse() * d);
  return std::exp(-0.5 * m) / (2 * M_PI * std::sqrt(det));
}

// Uniform in [0, 1) from the engine, identical across standard libraries
// (std::uniform_real_distribution is not specified bit for bit).
double Uniform01(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * (1.0 / 9007199254740992.0);
}

// Standard normal by Box-Muller on Uniform01 (portable, deterministic).
double StandardNormal(std::mt19937_64* rng) {
  double u1 = Uniform01(rng);
  while (u1 <= 1e-300) u1 = Uniform01(rng);
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

}  // namespace

namespace {

// k-means++ seeding of k means: the first a uniformly drawn point, each
// further one a point drawn with probability proportional to its squared
// distance to the nearest mean so far (uniformly when all are covered).
std::vector<Eigen::Vector2d> SeedMeans(const std::vector<Eigen::Vector2d>& points, int k,
                                       std::mt19937_64* rng) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::Vector2d> means;
  means.push_back(points[static_cast<size_t>(Uniform01(rng) * n) % n]);
  while (static_cast<int>(means.size()) < k) {
    std::vector<double> d2(n);
    for (int i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : means) best = std::min(best, (points[i] - m).squaredNorm());
      d2[i] = best;
    }
    const double total = std::accumulate(d2.begin(), d2.end(), 0.0);
    int pick = 0;
    if (total > 0) {
      double target = Uniform01(rng) * total;
      for (pick = 0; pick < n - 1 && target >= d2[pick]; ++pick) target -= d2[pick];
    } else {
      pick = static_cast<int>(Uniform01(rng) * n) % n;
    }
    means.push_back(points[pick]);
  }
  return means;
}

// The covariance of `points` plus `regularization` on the diagonal.
Eigen::Matrix2d RegularizedCovariance(const std::vector<Eigen::Vector2d>& points,
                                      double regularization) {
  const int n = static_cast<int>(points.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= n;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  return cov / n + regularization * Eigen::Matrix2d::Identity();
}

// E-step: resp[i * k + j] = responsibility of component j for point i
// (1/k each where no component has density at the point).
void ComputeResponsibilities(const std::vector<Eigen::Vector2d>& points,
                             const GaussianMixture2& gmm, std::vector<double>* resp) {
  const int n = static_cast<int>(points.size());
  const int k = static_cast<int>(gmm.means.size());
  std::vector<double>& r = *resp;
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    for (int j = 0; j < k; ++j) {
      const double rij = gmm.weights[j] * GaussianDensity(points[i], gmm.means[j], gmm.covariances[j]);
      r[i * k + j] = rij;
      sum += rij;
    }
    for (int j = 0; j < k; ++j) r[i * k + j] = sum > 0 ? r[i * k + j] / sum : 1.0 / k;
  }
}

// M-step: refits the weight, mean and covariance of every component that got
// points. Returns false when some component got none (it keeps its
// parameters, so the weights no longer sum to 1).
bool RefitComponents(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& resp,
                     double regularization, GaussianMixture2* gmm) {
  const int n = static_cast<int>(points.size());
  const int k = static_cast<int>(gmm->means.size());
  const Eigen::Matrix2d reg = regularization * Eigen::Matrix2d::Identity();
  bool every_component_got_points = true;
  for (int j = 0; j < k; ++j) {
    double nj = 0;
    Eigen::Vector2d mj = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      nj += resp[i * k + j];
      mj += resp[i * k + j] * points[i];
    }
    if (nj < 1e-12) {
      every_component_got_points = false;
      continue;
    }
    mj /= nj;
    Eigen::Matrix2d cj = Eigen::Matrix2d::Zero();
    for (int i = 0; i < n; ++i) cj += resp[i * k + j] * (points[i] - mj) * (points[i] - mj).transpose();
    gmm->means[j] = mj;
    gmm->covariances[j] = cj / nj + reg;
    gmm->weights[j] = nj / n;
  }
  return every_component_got_points;
}

// Scales the weights to sum to 1.
void NormalizeWeights(std::vector<double>* weights) {
  const double total = std::accumulate(weights->begin(), weights->end(), 0.0);
  for (double& w : *weights) w /= total;
}

}  // namespace

bool GmmFitConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Require(components >= 1, "components", components, "must be >= 1");
  c.InRange("iterations", iterations, 1, kMaxEmIterations);
  c.Positive("regularization", regularization);
  return c.ok();
}

GaussianMixture2 FitGaussianMixture(const std::vector<Eigen::Vector2d>& points,
                                    const GmmFitConfig& config, std::mt19937_64* rng) {
  GADS_THROW_UNLESS(!points.empty(), "FitGaussianMixture: no points");
  ThrowIfInvalid(config, "FitGaussianMixture");
  const int k = std::min(config.components, static_cast<int>(points.size()));
  GaussianMixture2 gmm;
  gmm.means = SeedMeans(points, k, rng);
  gmm.covariances.assign(k, RegularizedCovariance(points, config.regularization));
  gmm.weights.assign(k, 1.0 / k);
  std::vector<double> resp(points.size() * k);
  for (int iteration = 0; iteration < config.iterations; ++iteration) {
    ComputeResponsibilities(points, gmm, &resp);
    if (!RefitComponents(points, resp, config.regularization, &gmm)) NormalizeWeights(&gmm.weights);
  }
  return gmm;
}

Eigen::Vector2d SampleGaussianMixture(const GaussianMixture2& gmm, std::mt19937_64* rng) {
  GADS_THROW_UNLESS(!gmm.means.empty(), "SampleGaussianMixture: empty mixture");
  double target = Uniform01(rng);
  size_t j = 0;
  for (; j + 1 < gmm.weights.size() && target >= gmm.weights[j]; ++j) target -= gmm.weights[j];
  const Eigen::Matrix2d L = gmm.covariances[j].llt().matrixL();
  const double z0 = StandardNormal(rng);
  const double z1 = StandardNormal(rng);
  return gmm.means[j] + L * Eigen::Vector2d(z0, z1);
}

bool CemConfig::IsValid(std::string* error) const {
  Checker check(error);
  check.Require(m >= 1, "m", m, "must be >= 1");
  check.Require(c >= 1, "c", c, "must be >= 1");
  check.Require(r >= 0, "r", r, "must be >= 0");
  check.Require(n >= 1, "n", n, "must be >= 1");
  check.Require(p > 0 && p <= 1, "p", p, "must be in (0, 1]");
  check.Positive("regularization", regularization);
  check.InRange("em_iterations", em_iterations, 1, kMaxEmIterations);
  return check.ok();
}

ApproachDirection SampleUniformDirection(double phi_max, std::mt19937_64* rng) {
  ApproachDirection v;
  v.theta = Uniform01(rng) * 2 * M_PI;
  v.phi = Uniform01(rng) * phi_max;
  return v;
}

namespace {

// The best ceil(p |batch|) (at least one) directions of a scored batch, ties
// by order, in disk coordinates.
std::vector<Eigen::Vector2d> EliteDiskPoints(const std::vector<ApproachDirection>& batch,
                                             const std::vector<double>& qualities, double p) {
  std::vector<size_t> order(batch.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return qualities[a] > qualities[b]; });
  const size_t elite = std::max<size_t>(1, static_cast<size_t>(std::ceil(p * batch.size() - 1e-9)));
  std::vector<Eigen::Vector2d> points;
  for (size_t i = 0; i < elite; ++i) points.push_back(DirectionToDisk(batch[order[i]]));
  return points;
}

// `count` directions drawn from `gmm` (disk coordinates), clamped onto the
// rim phi = phi_max where they fall beyond it.
std::vector<ApproachDirection> SampleWithinRim(const GaussianMixture2& gmm, int count,
                                               double phi_max, std::mt19937_64* rng) {
  std::vector<ApproachDirection> directions;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector2d x = SampleGaussianMixture(gmm, rng);
    if (x.norm() > phi_max) x *= phi_max / x.norm();
    directions.push_back(DiskToDirection(x));
  }
  return directions;
}

}  // namespace

std::vector<ScoredDirection> RunCrossEntropy(const std::vector<ApproachDirection>& initial,
                                             const CemConfig& config, double phi_max,
                                             const BatchObjective& objective,
                                             std::mt19937_64* rng) {
  ThrowIfInvalid(config, "cem");
  GADS_THROW_UNLESS(phi_max > 0 && phi_max <= M_PI / 2,
                    "RunCrossEntropy: phi_max = " << phi_max << ": must be in (0, pi/2]");
  GADS_THROW_UNLESS(initial.size() == static_cast<size_t>(config.m),
                    "RunCrossEntropy: " << initial.size() << " initial directions, but cem m = "
                                        << config.m << ": must be equal");
  const GmmFitConfig fit{config.n, config.em_iterations, config.regularization};
  std::vector<ScoredDirection> all;
  std::vector<ApproachDirection> batch = initial;
  std::vector<double> qualities;
  for (int iteration = 0;; ++iteration) {
    qualities.assign(batch.size(), 0.0);
    objective(batch, &qualities);
    for (size_t i = 0; i < batch.size(); ++i) all.push_back({batch[i], qualities[i], iteration});
    if (iteration == config.r) break;
    const GaussianMixture2 gmm = FitGaussianMixture(EliteDiskPoints(batch, qualities, config.p), fit, rng);
    batch = SampleWithinRim(gmm, config.c, phi_max, rng);
  }
  return all;
}

}  // namespace gads
