#include "gads/core/seeds.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "gads/core/check.h"
#include "gads/core/limits.h"
#include "gads/core/validate.h"

namespace gads {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

void CheckSceneUsable(const Scene& scene, const char* who) {
  GADS_THROW_UNLESS(scene.status == SceneStatus::kOk,
                    who << ": scene status is '" << ToString(scene.status)
                        << "', needs 'ok' (a table and object points)");
  const size_t pixels = static_cast<size_t>(scene.cloud.width) * scene.cloud.height;
  GADS_THROW_UNLESS(scene.cloud.points_C.size() == pixels &&
                        scene.normals_C.size() == pixels &&
                        scene.object_mask.type() == CV_8UC1 &&
                        scene.object_mask.isContinuous() &&
                        static_cast<size_t>(scene.object_mask.total()) == pixels,
                    who << ": scene cloud, normals_C and object_mask must all hold "
                        << scene.cloud.width << " x " << scene.cloud.height << " pixels");
}

// Half-size in pixels of a window around a pixel at point p (coordinate `a`
// along the image axis, depth z) that contains the projection of every point
// within `epsilon` of p: for q = p + e, |e| <= epsilon,
//   |a_q / z_q - a / z| = |z e_a - a e_z| / (z z_q) <= epsilon |(a, z)| / (z (z - epsilon)).
int WindowHalfSize(double focal, double a, double z, double epsilon, int limit) {
  if (!(z > epsilon)) return limit;
  const double h = focal * epsilon * std::hypot(a, z) / (z * (z - epsilon));
  return static_cast<int>(std::min<double>(limit, std::ceil(h)));
}

// First eigenvector of M = sum n n^T over the valid object normals within
// `epsilon` of the point at `index`, signed toward the camera. Returns false
// when the ball holds no normal.
bool SmoothedNormal(const Scene& scene, int index, double epsilon, Eigen::Vector3d* n_C,
                    int* support) {
  const int width = scene.cloud.width;
  const int height = scene.cloud.height;
  const Eigen::Vector3f& p = scene.cloud.points_C[index];
  const int u0 = index % width;
  const int v0 = index / width;
  const int hu = WindowHalfSize(scene.intrinsics.fx, p.x(), p.z(), epsilon, width);
  const int hv = WindowHalfSize(scene.intrinsics.fy, p.y(), p.z(), epsilon, height);
  const int u_lo = std::max(0, u0 - hu), u_hi = std::min(width - 1, u0 + hu);
  const int v_lo = std::max(0, v0 - hv), v_hi = std::min(height - 1, v0 + hv);
  const float eps2 = static_cast<float>(epsilon * epsilon);
  const std::uint8_t* mask = scene.object_mask.ptr<std::uint8_t>(0);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  int count = 0;
  for (int v = v_lo; v <= v_hi; ++v) {
    const int row = v * width;
    for (int u = u_lo; u <= u_hi; ++u) {
      const int j = row + u;
      if (mask[j] == 0) continue;
      if ((scene.cloud.points_C[j] - p).squaredNorm() > eps2) continue;
      const Eigen::Vector3f& n = scene.normals_C[j];
      if (!std::isfinite(n.x())) continue;
      const Eigen::Vector3d nd = n.cast<double>();
      M.noalias() += nd * nd.transpose();
      ++count;
    }
  }
  if (count == 0) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(M);
  if (solver.info() != Eigen::Success) return false;
  Eigen::Vector3d n = solver.eigenvectors().col(2);  // eigenvalues ascending
  if (!n.allFinite() || n.norm() < 0.5) return false;
  n.normalize();
  if (n.dot(-p.cast<double>()) < 0) n = -n;  // toward the camera at the origin of C
  *n_C = n;
  *support = count;
  return true;
}

}  // namespace

bool SmoothedNormalsConfig::IsValid(std::string* error) const {
  Checker check(error);
  check.Require(m >= 1, "m", m, "must be >= 1");
  check.Require(std::isfinite(epsilon) && epsilon > 0, "epsilon", epsilon, "must be finite and > 0 [m]");
  check.Require(phi_max > 0 && phi_max <= M_PI / 2, "phi_max", phi_max, "must lie in (0, pi/2]");
  check.Require(max_tries >= 1, "max_tries", max_tries, "must be >= 1");
  return check.ok();
}

bool NormalHistogramConfig::IsValid(std::string* error) const {
  Checker check(error);
  check.Require(m >= 1, "m", m, "must be >= 1");
  check.InRange("theta_bins", theta_bins, 1, kMaxThetaBins);
  check.Require(phi_max > 0 && phi_max <= M_PI / 2, "phi_max", phi_max, "must lie in (0, pi/2]");
  const std::string bin_limit =
      "must be finite, > 0 and >= phi_max / " + std::to_string(kMaxPhiBins) + " (kMaxPhiBins)";
  check.Require(std::isfinite(phi_bin_width) && phi_bin_width > 0 &&
                    phi_max / phi_bin_width <= kMaxPhiBins,
                "phi_bin_width", phi_bin_width, bin_limit.c_str());
  return check.ok();
}

std::vector<DirectionSeed> SampleSmoothedNormals(const Scene& scene,
                                                 const SmoothedNormalsConfig& config,
                                                 std::uint64_t seed) {
  ThrowIfInvalid(config, "smoothed normals config");
  CheckSceneUsable(scene, "SampleSmoothedNormals");
  GADS_THROW_UNLESS(!scene.object_indices.empty(),
                    "SampleSmoothedNormals: scene has no object points");
  const Pose X_TC = scene.X_TC();
  const Eigen::Matrix3d R_TC = X_TC.linear();

  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, scene.object_indices.size() - 1);
  std::vector<DirectionSeed> seeds;
  seeds.reserve(config.m);
  for (int s = 0; s < config.m; ++s) {
    for (int attempt = 0; attempt < config.max_tries; ++attempt) {
      const int index = scene.object_indices[pick(rng)];
      Eigen::Vector3d n_C;
      int support = 0;
      if (!SmoothedNormal(scene, index, config.epsilon, &n_C, &support)) continue;
      const Eigen::Vector3d n_T = R_TC * n_C;
      const ApproachDirection direction = UnitVectorToDirection(n_T);
      if (direction.phi > config.phi_max) continue;  // reject and resample
      DirectionSeed out;
      out.direction = direction;
      out.pixel_index = index;
      out.p_T = X_TC * scene.cloud.points_C[index].cast<double>();
      out.n_T = n_T;
      out.support = support;
      seeds.push_back(out);
      break;
    }
  }
  return seeds;
}

namespace {

// Object normals binned over (theta, phi): counts and summed points (in T).
struct NormalHistogram {
  int theta_bins = 0;
  int phi_bins = 0;
  double theta_width = 0.0;  // [rad]
  std::vector<int> counts;   // per bin, index phi_bin * theta_bins + theta_bin
  std::vector<Eigen::Vector3d> point_sums;
};

// Bins every finite object normal with phi <= phi_max (see NormalHistogramSeeds).
NormalHistogram BinObjectNormals(const Scene& scene, const NormalHistogramConfig& config) {
  const Pose X_TC = scene.X_TC();
  const Eigen::Matrix3d R_TC = X_TC.linear();
  NormalHistogram h;
  h.theta_bins = config.theta_bins;
  h.theta_width = kTwoPi / config.theta_bins;
  h.phi_bins = std::max(1, static_cast<int>(std::ceil(config.phi_max / config.phi_bin_width - 1e-9)));
  const size_t num_bins = static_cast<size_t>(h.phi_bins) * config.theta_bins;
  h.counts.assign(num_bins, 0);
  h.point_sums.assign(num_bins, Eigen::Vector3d::Zero());
  for (int index : scene.object_indices) {
    const Eigen::Vector3f& n = scene.normals_C[index];
    if (!std::isfinite(n.x())) continue;
    const ApproachDirection d = UnitVectorToDirection(R_TC * n.cast<double>());
    if (d.phi > config.phi_max) continue;
    const int tb = std::min(config.theta_bins - 1, static_cast<int>(d.theta / h.theta_width));
    const int pb = std::min(h.phi_bins - 1, static_cast<int>(d.phi / config.phi_bin_width));
    const size_t bin = static_cast<size_t>(pb) * config.theta_bins + tb;
    ++h.counts[bin];
    h.point_sums[bin] += X_TC * scene.cloud.points_C[index].cast<double>();
  }
  return h;
}

// The non-empty bins with the most normals, at most `m`, fullest first (ties
// by the smaller bin index).
std::vector<int> FullestBins(const std::vector<int>& counts, int m) {
  std::vector<int> order;
  for (size_t b = 0; b < counts.size(); ++b) {
    if (counts[b] > 0) order.push_back(static_cast<int>(b));
  }
  const size_t keep = std::min<size_t>(order.size(), static_cast<size_t>(m));
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), [&](int a, int b) {
    return counts[a] != counts[b] ? counts[a] > counts[b] : a < b;
  });
  order.resize(keep);
  return order;
}

// The seed of one bin: its centre, clipped to phi <= phi_max.
DirectionSeed BinCentreSeed(const NormalHistogram& h, int bin, const NormalHistogramConfig& config) {
  const int pb = bin / h.theta_bins;
  const int tb = bin % h.theta_bins;
  const double phi_lo = pb * config.phi_bin_width;
  const double phi_hi = std::min(config.phi_max, (pb + 1) * config.phi_bin_width);
  DirectionSeed out;
  out.direction.theta = (tb + 0.5) * h.theta_width;
  out.direction.phi = std::min(config.phi_max, 0.5 * (phi_lo + phi_hi));
  out.pixel_index = -1;
  out.p_T = h.point_sums[bin] / h.counts[bin];
  out.n_T = DirectionToUnitVector(out.direction);
  out.support = h.counts[bin];
  return out;
}

}  // namespace

// Surface Normal Histogram. Every object normal is expressed in T as
// (theta, phi) (UnitVectorToDirection). Bins: theta in [0, 2 pi) split into
// theta_bins equal bins; phi in [0, phi_max] split into bins of width
// phi_bin_width starting at 0, the last bin ending at phi_max (partial when
// phi_max is not a multiple of the width, e.g. pi/7 with 0.02 pi gives 7 full
// bins and one of 0.0029 pi). Normals with phi > phi_max are not counted.
// Bin index = phi_bin * theta_bins + theta_bin. The m non-empty bins with the
// most normals are returned, ties broken by the smaller bin index. Each
// seed's direction is the bin centre: theta at the middle of its theta bin,
// phi at the middle of the bin's extent clipped to [0, phi_max] (so never
// beyond phi_max); p_T is the mean of the bin's points, n_T the unit vector of
// the direction, support the count, pixel_index -1.
std::vector<DirectionSeed> NormalHistogramSeeds(const Scene& scene,
                                                const NormalHistogramConfig& config) {
  ThrowIfInvalid(config, "normal histogram config");
  CheckSceneUsable(scene, "NormalHistogramSeeds");
  const NormalHistogram histogram = BinObjectNormals(scene, config);
  std::vector<DirectionSeed> seeds;
  for (int bin : FullestBins(histogram.counts, config.m)) {
    seeds.push_back(BinCentreSeed(histogram, bin, config));
  }
  return seeds;
}

}  // namespace gads
