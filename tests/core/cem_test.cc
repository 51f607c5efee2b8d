#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "gads/core/cem.h"
#include "gads/core/check.h"

namespace gads {
namespace {

// A multi-modal objective on the hemisphere with its global maximum at
// `peak` (disk coordinates) and a lower mode elsewhere.
double Bump(const ApproachDirection& v, const Eigen::Vector2d& centre, double height, double width) {
  const double d2 = (DirectionToDisk(v) - centre).squaredNorm();
  return height * std::exp(-d2 / (2 * width * width));
}

BatchObjective MakeObjective(const Eigen::Vector2d& global, const Eigen::Vector2d& local, int* calls) {
  return [=](const std::vector<ApproachDirection>& dirs, std::vector<double>* q) {
    for (size_t i = 0; i < dirs.size(); ++i) {
      (*q)[i] = Bump(dirs[i], global, 1.0, 0.1) + Bump(dirs[i], local, 0.5, 0.1);
      if (calls) ++*calls;
    }
  };
}

std::vector<ApproachDirection> UniformSeeds(int m, double phi_max, std::mt19937_64* rng) {
  std::vector<ApproachDirection> seeds;
  for (int i = 0; i < m; ++i) seeds.push_back(SampleUniformDirection(phi_max, rng));
  return seeds;
}

double BestQuality(const std::vector<ScoredDirection>& all, ApproachDirection* best) {
  double q = -1;
  for (const auto& s : all) {
    if (s.quality > q) {
      q = s.quality;
      *best = s.direction;
    }
  }
  return q;
}

TEST(GaussianMixture, RecoversTwoClusters) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 50; ++i) points.push_back({0.2 + noise(rng), 0.1 + noise(rng)});
  for (int i = 0; i < 50; ++i) points.push_back({-0.2 + noise(rng), -0.1 + noise(rng)});
  const auto gmm = FitGaussianMixture(points, {2, 50, 1e-6}, &rng);
  ASSERT_EQ(gmm.means.size(), 2u);
  const bool first_is_a = gmm.means[0].x() > 0;
  const Eigen::Vector2d a = first_is_a ? gmm.means[0] : gmm.means[1];
  const Eigen::Vector2d b = first_is_a ? gmm.means[1] : gmm.means[0];
  EXPECT_LT((a - Eigen::Vector2d(0.2, 0.1)).norm(), 0.01);
  EXPECT_LT((b - Eigen::Vector2d(-0.2, -0.1)).norm(), 0.01);
  EXPECT_NEAR(gmm.weights[0], 0.5, 0.05);
}

TEST(GaussianMixture, FewerPointsThanComponents) {
  std::mt19937_64 rng(1);
  const auto gmm = FitGaussianMixture({{0.1, 0.1}}, {3, 10, 1e-3}, &rng);
  ASSERT_EQ(gmm.means.size(), 1u);
  EXPECT_GT(gmm.covariances[0].determinant(), 0);
}

TEST(CrossEntropy, FindsTheGlobalMaximumOfAMultiModalFunction) {
  const double phi_max = M_PI / 7;
  const ApproachDirection peak{2.0, 0.3};
  const Eigen::Vector2d global = DirectionToDisk(peak);
  const Eigen::Vector2d local = DirectionToDisk({5.0, 0.25});
  int found = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    CemConfig config{24, 12, 3, 3, 0.25};
    const auto all = RunCrossEntropy(UniformSeeds(24, phi_max, &rng), config, phi_max,
                                     MakeObjective(global, local, nullptr), &rng);
    ApproachDirection best;
    BestQuality(all, &best);
    if ((DirectionToDisk(best) - global).norm() < 0.05) ++found;
  }
  // Deterministic for these seeds; CEM is stochastic, so a few runs may
  // settle on the lower mode (0.5 high) when no seed falls near the peak.
  EXPECT_GE(found, 17);
}

TEST(GaussianMixture, WeightsSumToOneWhenAComponentGetsNoPoints) {
  // Collinear points: every covariance is `regularization` across the line.
  // The component fitted to the isolated point alone collapses to
  // regularization * I, whose determinant (1e-400) underflows to 0: it has
  // no density anywhere and gets no points in the next E-step. It keeps its
  // parameters, and the weights are renormalised (they summed to 4/3).
  const std::vector<Eigen::Vector2d> points{{0, 0}, {1, 0}, {1.1, 0}};
  for (int iterations : {5, 30}) {
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      std::mt19937_64 rng(seed);
      const auto gmm = FitGaussianMixture(points, {2, iterations, 1e-200}, &rng);
      ASSERT_EQ(gmm.weights.size(), 2u);
      // The scenario did happen: one component sits on the isolated point.
      const int lone = std::abs(gmm.means[0].x()) < std::abs(gmm.means[1].x()) ? 0 : 1;
      ASSERT_EQ(gmm.means[lone].x(), 0.0) << "seed " << seed;
      EXPECT_NEAR(gmm.weights[0] + gmm.weights[1], 1.0, 1e-12)
          << "iterations " << iterations << " seed " << seed << ": weights " << gmm.weights[0]
          << ", " << gmm.weights[1];
      for (double w : gmm.weights) {
        EXPECT_GT(w, 0.0);
        EXPECT_LT(w, 1.0);
      }
    }
  }
}

TEST(GaussianMixture, InvalidFitConfigNamesTheField) {
  std::mt19937_64 rng(1);
  const std::vector<Eigen::Vector2d> points{{0, 0}, {1, 0}};
  EXPECT_THROW(FitGaussianMixture(points, {0, 30, 1e-3}, &rng), InputError);
  try {
    FitGaussianMixture(points, {2, 0, 1e-3}, &rng);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("iterations = 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FitGaussianMixture(points, {2, 30, 0.0}, &rng), InputError);
}

TEST(GaussianMixture, ClusterAcrossTheThetaSeamIsOneMode) {
  // Directions at theta = 0.1 and 2 pi - 0.1: neighbours on the hemisphere.
  // In (theta, phi) their mean would be theta = pi, the opposite side; on the
  // disk it is theta = 0.
  std::vector<Eigen::Vector2d> points;
  for (double theta : {0.1, 2 * M_PI - 0.1, 0.05, 2 * M_PI - 0.05}) points.push_back(DirectionToDisk({theta, 0.3}));
  std::mt19937_64 rng(2);
  const auto gmm = FitGaussianMixture(points, {1, 10, 1e-4}, &rng);
  const ApproachDirection mean = DiskToDirection(gmm.means[0]);
  EXPECT_LT(std::min(mean.theta, 2 * M_PI - mean.theta), 1e-9);
  EXPECT_NEAR(mean.phi, 0.3, 0.003);
  EXPECT_LT(std::sqrt(gmm.covariances[0](1, 1)), 0.04);  // tight across the seam
}

TEST(CrossEntropy, FindsAMaximumStraddlingTheThetaSeam) {
  const double phi_max = M_PI / 7;
  // Global peak at theta = 0 exactly: half of its mass has theta near 2 pi.
  const Eigen::Vector2d global = DirectionToDisk({0.0, 0.3});
  const Eigen::Vector2d local = DirectionToDisk({M_PI, 0.3});
  int found = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    // Seeds on both sides of the seam, as smoothed normals would give, and
    // one on the lower mode.
    std::vector<ApproachDirection> seeds{{0.3, 0.28}, {2 * M_PI - 0.3, 0.32}, {0.25, 0.38},
                                         {2 * M_PI - 0.25, 0.22}, {M_PI, 0.3}, {1.5, 0.2},
                                         {4.0, 0.1}, {2.5, 0.4}};
    CemConfig config{8, 12, 3, 2, 0.5};
    const auto all = RunCrossEntropy(seeds, config, phi_max, MakeObjective(global, local, nullptr), &rng);
    ApproachDirection best;
    const double q = BestQuality(all, &best);
    if ((DirectionToDisk(best) - global).norm() < 0.05 && q > 0.88) ++found;
  }
  EXPECT_GE(found, 18);
}

TEST(CrossEntropy, EvaluationCountsClampAndDeterminism) {
  const double phi_max = M_PI / 7;
  int calls = 0;
  std::mt19937_64 rng(5);
  CemConfig config{12, 8, 2, 2, 0.5};
  // An objective that pulls toward the rim: samples must still respect phi_max.
  BatchObjective toward_rim = [&](const std::vector<ApproachDirection>& d, std::vector<double>* q) {
    for (size_t i = 0; i < d.size(); ++i) {
      (*q)[i] = d[i].phi;
      ++calls;
    }
  };
  const auto seeds = UniformSeeds(12, phi_max, &rng);
  const auto all = RunCrossEntropy(seeds, config, phi_max, toward_rim, &rng);
  EXPECT_EQ(all.size(), 28u);  // 12 + 8 + 8, as in the paper
  EXPECT_EQ(calls, 28);
  for (const auto& s : all) EXPECT_LE(s.direction.phi, phi_max + 1e-12);
  EXPECT_EQ(all.back().iteration, 2);

  std::mt19937_64 rng_a(9), rng_b(9);
  const auto a = RunCrossEntropy(seeds, config, phi_max, toward_rim, &rng_a);
  const auto b = RunCrossEntropy(seeds, config, phi_max, toward_rim, &rng_b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].direction.theta, b[i].direction.theta);
    EXPECT_EQ(a[i].direction.phi, b[i].direction.phi);
  }
}

TEST(CrossEntropy, TakesExactlyMInitialDirections) {
  const double phi_max = M_PI / 7;
  std::mt19937_64 rng(3);
  const CemConfig config{12, 8, 2, 2, 0.5};
  const BatchObjective flat = [](const std::vector<ApproachDirection>& d, std::vector<double>* q) {
    q->assign(d.size(), 0.5);
  };
  try {
    RunCrossEntropy(UniformSeeds(11, phi_max, &rng), config, phi_max, flat, &rng);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m = 12"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RunCrossEntropy(UniformSeeds(12, phi_max, &rng), config, 0.0, flat, &rng), InputError);
  EXPECT_EQ(RunCrossEntropy(UniformSeeds(12, phi_max, &rng), config, phi_max, flat, &rng).size(), 28u);
}

TEST(CrossEntropy, EmIterationsReachTheMixtureFit) {
  // The same run with 1 and with 30 EM iterations per fit samples different
  // directions after the seeds (the fit differs), identical seeds.
  const double phi_max = M_PI / 7;
  const Eigen::Vector2d global = DirectionToDisk({2.0, 0.3});
  const Eigen::Vector2d local = DirectionToDisk({5.0, 0.25});
  std::mt19937_64 seeds_rng(4);
  const auto seeds = UniformSeeds(24, phi_max, &seeds_rng);
  CemConfig one{24, 12, 2, 3, 0.25};
  one.em_iterations = 1;
  const CemConfig thirty{24, 12, 2, 3, 0.25};
  EXPECT_EQ(thirty.em_iterations, 30);
  std::mt19937_64 rng_a(8), rng_b(8);
  const auto a = RunCrossEntropy(seeds, one, phi_max, MakeObjective(global, local, nullptr), &rng_a);
  const auto b = RunCrossEntropy(seeds, thirty, phi_max, MakeObjective(global, local, nullptr), &rng_b);
  ASSERT_EQ(a.size(), b.size());
  int differ = 0;
  for (size_t i = 24; i < a.size(); ++i) differ += a[i].direction.theta != b[i].direction.theta;
  EXPECT_GT(differ, 0);
}

TEST(CemConfig, NamesTheViolatedField) {
  std::string error;
  CemConfig c;
  c.p = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("p = 0"), std::string::npos) << error;
  c = CemConfig{};
  c.n = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("n = 0"), std::string::npos) << error;
  c = CemConfig{};
  EXPECT_EQ(c.em_iterations, 30);
  c.em_iterations = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("em_iterations = 0"), std::string::npos) << error;
  c.em_iterations = kMaxEmIterations + 1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("em_iterations"), std::string::npos) << error;
}

}  // namespace
}  // namespace gads
