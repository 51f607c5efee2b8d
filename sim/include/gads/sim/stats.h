#pragma once
/// @file
/// The statistics of gads-bench (docs/simulation.md, "Statistics"): the
/// Wilson score interval of a success rate and a seeded percentile bootstrap
/// of a paired difference of pooled success rates over scenes. Small enough
/// to be written here (Boost.Math has Clopper-Pearson and Jeffreys intervals
/// but no Wilson interval and no bootstrap); deterministic on every platform
/// (own SplitMix64 stream, no std:: distributions).

#include <cstdint>
#include <vector>

namespace gads::sim {

/// z of a two-sided 95 % normal interval (the 97.5 % quantile).
inline constexpr double kZ95 = 1.959963984540054;

/// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;  ///< lower bound
  double hi = 0.0;  ///< upper bound
};

/// The Wilson score interval of `successes` out of `trials` at normal
/// quantile `z` (kZ95: 95 %). [0, 1] when trials = 0. Throws InputError
/// unless 0 <= successes <= trials and z > 0.
Interval WilsonInterval(int successes, int trials, double z = kZ95);

/// Successes and attempts of two methods A and B on one scene.
struct PairedCounts {
  int successes_a = 0;  ///< successes of A
  int attempts_a = 0;   ///< attempts of A
  int successes_b = 0;  ///< successes of B
  int attempts_b = 0;   ///< attempts of B
};

/// A difference of rates with its bootstrap interval.
struct PairedDifference {
  double difference = 0.0;  ///< pooled rate A - pooled rate B on all scenes
  Interval interval;        ///< percentile bootstrap interval of the difference
  int scenes = 0;           ///< scenes compared
  int resamples = 0;        ///< bootstrap resamples drawn
  /// The interval excludes 0.
  bool significant() const { return interval.lo > 0.0 || interval.hi < 0.0; }
};

/// Paired percentile bootstrap over scenes: `resamples` times, draws
/// scenes.size() scene indices with replacement, pools each method's
/// successes / attempts over the drawn scenes (rate 0 when no attempts) and
/// takes the difference A - B; the interval is the (1 - confidence) / 2 and
/// (1 + confidence) / 2 quantiles (Quantile()) of the differences. The same
/// `seed` gives the same interval. Throws InputError unless resamples >= 1,
/// 0 < confidence < 1 and the counts are consistent. No scenes: all zero.
PairedDifference PairedBootstrap(const std::vector<PairedCounts>& scenes, int resamples,
                                 std::uint64_t seed, double confidence = 0.95);

/// The p-quantile (0 <= p <= 1) of `sorted` (ascending, non-empty) by
/// linear interpolation between order statistics (Hyndman & Fan type 7,
/// R's default): h = (n - 1) p, x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
double Quantile(const std::vector<double>& sorted, double p);

/// The median of `values` (type-7 quantile 0.5: the mean of the two middle
/// values for an even count); NaN when empty.
double Median(std::vector<double> values);

/// A 64-bit FNV-1a hash of `text` (a stable seed ingredient).
std::uint64_t Fnv1a(const char* text);

}  // namespace gads::sim
