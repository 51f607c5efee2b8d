// The statistics of gads-bench: Wilson score intervals, the seeded paired
// bootstrap over scenes, quantiles and medians.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/sim/stats.h"

namespace gads::sim {
namespace {

TEST(SimStats, WilsonIntervalMatchesTheClosedForm) {
  // 0/10: [0, z^2 / (n + z^2)]; 5/10 is symmetric about 0.5 (textbook values).
  const Interval zero = WilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(zero.lo, 0.0);
  EXPECT_NEAR(zero.hi, kZ95 * kZ95 / (10 + kZ95 * kZ95), 1e-12);
  const Interval half = WilsonInterval(5, 10);
  EXPECT_NEAR(half.lo, 0.2366, 1e-4);
  EXPECT_NEAR(half.hi, 0.7634, 1e-4);
  const Interval all = WilsonInterval(10, 10);
  EXPECT_NEAR(all.lo, 10 / (10 + kZ95 * kZ95), 1e-12);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  // 98/120 (GADS, light, docs/results.md): [73.8 %, 87.6 %].
  const Interval gads = WilsonInterval(98, 120);
  EXPECT_NEAR(gads.lo, 0.7380, 5e-4);
  EXPECT_NEAR(gads.hi, 0.8757, 5e-4);
  const Interval none = WilsonInterval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
  EXPECT_THROW(WilsonInterval(3, 2), InputError);
  EXPECT_THROW(WilsonInterval(-1, 2), InputError);
}

TEST(SimStats, QuantileAndMedianInterpolateLinearly) {
  const std::vector<double> x = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_THROW(Quantile(x, 1.5), InputError);
}

/// 20 scenes of 8 attempts whose difficulty varies a lot; A succeeds once
/// more than B in every scene where B did not already succeed every time.
std::vector<PairedCounts> OneBetterPerScene() {
  std::vector<PairedCounts> scenes;
  for (int i = 0; i < 20; ++i) {
    const int b = i % 8;
    scenes.push_back({b + 1, 8, b, 8});
  }
  return scenes;
}

TEST(SimStats, PairedBootstrapIsSeededAndPaired) {
  const auto scenes = OneBetterPerScene();
  const PairedDifference d = PairedBootstrap(scenes, 2000, 42);
  EXPECT_NEAR(d.difference, 20.0 / 160.0, 1e-12);
  EXPECT_EQ(d.scenes, 20);
  EXPECT_EQ(d.resamples, 2000);
  EXPECT_LE(d.interval.lo, d.difference);
  EXPECT_GE(d.interval.hi, d.difference);
  // Paired: the per-scene advantage is consistent, so it is significant...
  EXPECT_TRUE(d.significant()) << d.interval.lo << ", " << d.interval.hi;
  // ...although the pooled rates' own Wilson intervals overlap (B 62/160, A 82/160).
  EXPECT_GT(WilsonInterval(62, 160).hi, WilsonInterval(82, 160).lo);
  // The same seed gives the same interval.
  const PairedDifference again = PairedBootstrap(scenes, 2000, 42);
  EXPECT_EQ(again.interval.lo, d.interval.lo);
  EXPECT_EQ(again.interval.hi, d.interval.hi);
}

TEST(SimStats, PairedBootstrapOfEqualMethodsIsZero) {
  std::vector<PairedCounts> scenes;
  for (int i = 0; i < 10; ++i) scenes.push_back({i % 7, 6 + i % 3, i % 7, 6 + i % 3});
  const PairedDifference d = PairedBootstrap(scenes, 500, 1);
  EXPECT_EQ(d.difference, 0.0);
  EXPECT_EQ(d.interval.lo, 0.0);
  EXPECT_EQ(d.interval.hi, 0.0);
  EXPECT_FALSE(d.significant());
  // Always vs never: exactly +1 on every resample.
  const PairedDifference all = PairedBootstrap({{3, 3, 0, 3}, {2, 2, 0, 4}}, 100, 2);
  EXPECT_EQ(all.interval.lo, 1.0);
  EXPECT_EQ(all.interval.hi, 1.0);
  EXPECT_TRUE(all.significant());
  EXPECT_EQ(PairedBootstrap({}, 100, 0).scenes, 0);
  EXPECT_THROW(PairedBootstrap(scenes, 0, 0), InputError);
  EXPECT_THROW(PairedBootstrap({{4, 3, 0, 3}}, 10, 0), InputError);
}

TEST(SimStats, PairedBootstrapIntervalCoversANoisyDifference) {
  // No true difference, noisy scenes: the interval straddles 0.
  std::vector<PairedCounts> scenes;
  for (int i = 0; i < 20; ++i) scenes.push_back({(i * 5) % 9, 8, (i * 7 + 3) % 9, 8});
  const PairedDifference d = PairedBootstrap(scenes, 2000, 7);
  EXPECT_NEAR(d.difference, 1.0 / 160.0, 1e-12);  // 77/160 - 76/160
  EXPECT_LT(d.interval.lo, 0.0);
  EXPECT_GT(d.interval.hi, 0.0);
  EXPECT_FALSE(d.significant());
  EXPECT_LT(d.interval.hi - d.interval.lo, 0.5);
  // Another seed draws other resamples (a slightly different interval).
  const PairedDifference other = PairedBootstrap(scenes, 2000, 8);
  EXPECT_TRUE(other.interval.lo != d.interval.lo || other.interval.hi != d.interval.hi);
  EXPECT_NEAR(other.interval.lo, d.interval.lo, 0.02);
}

}  // namespace
}  // namespace gads::sim
