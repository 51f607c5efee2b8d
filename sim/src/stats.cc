#include "gads/sim/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gads/core/check.h"
#include "gads/sim/scene_gen.h"

namespace gads::sim {
namespace {

/// A SplitMix64 stream: state advanced by the golden gamma, output mixed.
class SplitMixStream {
 public:
  explicit SplitMixStream(std::uint64_t seed) : state_(seed) {}
  /// A uniform index in [0, n) (Lemire's multiply-shift; bias < n / 2^64).
  std::size_t Index(std::size_t n) {
    state_ += 0x9e3779b97f4a7c15ull;
    const unsigned __int128 wide = static_cast<unsigned __int128>(SplitMix64(state_)) * n;
    return static_cast<std::size_t>(wide >> 64);
  }

 private:
  std::uint64_t state_;
};

void CheckCounts(const PairedCounts& c) {
  GADS_THROW_UNLESS(c.successes_a >= 0 && c.successes_a <= c.attempts_a &&
                        c.successes_b >= 0 && c.successes_b <= c.attempts_b,
                    "paired counts: successes (" << c.successes_a << ", " << c.successes_b
                                                 << ") must be in [0, attempts] ("
                                                 << c.attempts_a << ", " << c.attempts_b << ")");
}

double Rate(long successes, long attempts) {
  return attempts > 0 ? static_cast<double>(successes) / static_cast<double>(attempts) : 0.0;
}

/// Pooled rate A - pooled rate B over the scenes `pick` names.
double PooledDifference(const std::vector<PairedCounts>& scenes,
                        const std::vector<std::size_t>& pick) {
  long sa = 0, na = 0, sb = 0, nb = 0;
  for (const std::size_t i : pick) {
    sa += scenes[i].successes_a;
    na += scenes[i].attempts_a;
    sb += scenes[i].successes_b;
    nb += scenes[i].attempts_b;
  }
  return Rate(sa, na) - Rate(sb, nb);
}

}  // namespace

Interval WilsonInterval(int successes, int trials, double z) {
  GADS_THROW_UNLESS(trials >= 0 && successes >= 0 && successes <= trials,
                    "Wilson interval: successes = " << successes << " must be in [0, trials = "
                                                    << trials << "]");
  GADS_THROW_UNLESS(z > 0, "Wilson interval: z = " << z << " must be > 0");
  if (trials == 0) return {0.0, 1.0};
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

PairedDifference PairedBootstrap(const std::vector<PairedCounts>& scenes, int resamples,
                                 std::uint64_t seed, double confidence) {
  GADS_THROW_UNLESS(resamples >= 1, "bootstrap: resamples = " << resamples << " must be >= 1");
  GADS_THROW_UNLESS(confidence > 0 && confidence < 1,
                    "bootstrap: confidence = " << confidence << " must be in (0, 1)");
  for (const auto& c : scenes) CheckCounts(c);
  PairedDifference out;
  out.scenes = static_cast<int>(scenes.size());
  if (scenes.empty()) return out;
  std::vector<std::size_t> pick(scenes.size());
  for (std::size_t i = 0; i < pick.size(); ++i) pick[i] = i;
  out.difference = PooledDifference(scenes, pick);
  out.resamples = resamples;
  SplitMixStream rng(seed);
  std::vector<double> differences(static_cast<std::size_t>(resamples));
  for (double& d : differences) {
    for (std::size_t& i : pick) i = rng.Index(scenes.size());
    d = PooledDifference(scenes, pick);
  }
  std::sort(differences.begin(), differences.end());
  out.interval = {Quantile(differences, (1 - confidence) / 2),
                  Quantile(differences, (1 + confidence) / 2)};
  return out;
}

double Quantile(const std::vector<double>& sorted, double p) {
  GADS_THROW_UNLESS(!sorted.empty(), "quantile: no values");
  GADS_THROW_UNLESS(p >= 0 && p <= 1, "quantile: p = " << p << " must be in [0, 1]");
  const double h = (static_cast<double>(sorted.size()) - 1) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  return Quantile(values, 0.5);
}

std::uint64_t Fnv1a(const char* text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char* c = text; *c; ++c) {
    h ^= static_cast<unsigned char>(*c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace gads::sim
