#include "gads/core/cem.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "gads/core/check.h"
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

GaussianMixture2 FitGaussianMixture(const std::vector<Eigen::Vector2d>& points,
                                    const GmmFitConfig& config, std::mt19937_64* rng) {
  GADS_THROW_UNLESS(!points.empty(), "FitGaussianMixture: no points");
  GADS_THROW_UNLESS(config.components >= 1, "components = " << config.components << ": must be >= 1");
  GADS_THROW_UNLESS(config.regularization > 0,
                    "regularization = " << config.regularization << ": must be > 0");
  const int n = static_cast<int>(points.size());
  const int k = std::min(config.components, n);
  const Eigen::Matrix2d reg = config.regularization * Eigen::Matrix2d::Identity();

  // k-means++ seeding of the means.
  GaussianMixture2 gmm;
  gmm.means.push_back(points[static_cast<size_t>(Uniform01(rng) * n) % n]);
  while (static_cast<int>(gmm.means.size()) < k) {
    std::vector<double> d2(n);
    for (int i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : gmm.means) best = std::min(best, (points[i] - m).squaredNorm());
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
    gmm.means.push_back(points[pick]);
  }
  // Shared initial covariance: the data's, regularised.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= n;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  cov = cov / n + reg;
  gmm.covariances.assign(k, cov);
  gmm.weights.assign(k, 1.0 / k);

  std::vector<double> resp(static_cast<size_t>(n) * k);
  for (int iter = 0; iter < config.iterations; ++iter) {
    // E-step.
    for (int i = 0; i < n; ++i) {
      double sum = 0;
      for (int j = 0; j < k; ++j) {
        const double r = gmm.weights[j] * GaussianDensity(points[i], gmm.means[j], gmm.covariances[j]);
        resp[i * k + j] = r;
        sum += r;
      }
      for (int j = 0; j < k; ++j) resp[i * k + j] = sum > 0 ? resp[i * k + j] / sum : 1.0 / k;
    }
    // M-step.
    for (int j = 0; j < k; ++j) {
      double nj = 0;
      Eigen::Vector2d mj = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i) {
        nj += resp[i * k + j];
        mj += resp[i * k + j] * points[i];
      }
      if (nj < 1e-12) continue;  // empty component keeps its parameters
      mj /= nj;
      Eigen::Matrix2d cj = Eigen::Matrix2d::Zero();
      for (int i = 0; i < n; ++i) cj += resp[i * k + j] * (points[i] - mj) * (points[i] - mj).transpose();
      gmm.means[j] = mj;
      gmm.covariances[j] = cj / nj + reg;
      gmm.weights[j] = nj / n;
    }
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
  std::ostringstream why;
  if (m < 1) {
    why << "m = " << m << ": must be >= 1";
  } else if (c < 1) {
    why << "c = " << c << ": must be >= 1";
  } else if (r < 0) {
    why << "r = " << r << ": must be >= 0";
  } else if (n < 1) {
    why << "n = " << n << ": must be >= 1";
  } else if (!(p > 0 && p <= 1)) {
    why << "p = " << p << ": must be in (0, 1]";
  } else if (!(phi_max > 0 && phi_max <= M_PI / 2)) {
    why << "phi_max = " << phi_max << ": must be in (0, pi/2]";
  } else if (!(regularization > 0 && std::isfinite(regularization))) {
    why << "regularization = " << regularization << ": must be finite and > 0";
  } else {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

ApproachDirection SampleUniformDirection(double phi_max, std::mt19937_64* rng) {
  ApproachDirection v;
  v.theta = Uniform01(rng) * 2 * M_PI;
  v.phi = Uniform01(rng) * phi_max;
  return v;
}

std::vector<ScoredDirection> RunCrossEntropy(const std::vector<ApproachDirection>& initial,
                                             const CemConfig& config,
                                             const BatchObjective& objective,
                                             std::mt19937_64* rng) {
  ThrowIfInvalid(config, "cem");
  GADS_THROW_UNLESS(!initial.empty(), "RunCrossEntropy: no initial directions");
  std::vector<ScoredDirection> all;
  std::vector<ApproachDirection> batch = initial;
  std::vector<double> qualities;
  for (int iteration = 0;; ++iteration) {
    qualities.assign(batch.size(), 0.0);
    objective(batch, &qualities);
    const size_t first = all.size();
    for (size_t i = 0; i < batch.size(); ++i) all.push_back({batch[i], qualities[i], iteration});
    if (iteration == config.r) break;

    // Elite: the best ceil(p * |batch|) of the latest batch (ties by order).
    std::vector<size_t> order(batch.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return all[first + a].quality > all[first + b].quality; });
    const size_t elite = std::max<size_t>(1, static_cast<size_t>(std::ceil(config.p * batch.size() - 1e-9)));
    std::vector<Eigen::Vector2d> elite_points;
    for (size_t i = 0; i < elite; ++i) elite_points.push_back(DirectionToDisk(batch[order[i]]));
    const GaussianMixture2 gmm =
        FitGaussianMixture(elite_points, {config.n, 30, config.regularization}, rng);
    batch.clear();
    for (int i = 0; i < config.c; ++i) {
      Eigen::Vector2d x = SampleGaussianMixture(gmm, rng);
      if (x.norm() > config.phi_max) x *= config.phi_max / x.norm();  // clamp onto the rim
      batch.push_back(DiskToDirection(x));
    }
  }
  return all;
}

}  // namespace gads
