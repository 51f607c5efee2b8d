#include "gads/core/scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
// The three PCL templates used here (integral-image normals, RANSAC, the plane model) are
// instantiated in this file from PCL's headers rather than taken from libpcl_features and
// libpcl_sample_consensus: loading those two libraries (hundreds of thousands of relocations)
// cost every GADS process about 40-60 ms at start-up on the development machine
// (docs/benchmarks.md, "One-shot CLI").
#define PCL_NO_PRECOMPILE
#include <pcl/console/print.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/core/validate.h"

namespace gads {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using NormalEstimator = pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>;

// RANSAC hypotheses are scored on at most this many valid points, spread
// evenly over the image; the winning plane is then refined by least squares
// on every valid point. Scoring 500 hypotheses on all 307200 points of a VGA
// frame would cost ~150 M distance evaluations; 8000 points estimate the
// inlier fraction to well under 1 %.
constexpr int kRansacPoints = 8000;
// Planes tried, largest first, before giving up on finding the table.
constexpr int kMaxPlaneCandidates = 4;
// Least-squares refinement passes over all valid points.
constexpr int kRefinePasses = 2;
// A candidate with more points clearly below it (farther from the camera by
// more than kBelowBandFactor * ransac_distance) than above it, and more than
// kMaxBelowFraction of the valid points below, is an object face seen over
// the table, not the table.
constexpr double kBelowBandFactor = 2.0;
constexpr double kMaxBelowFraction = 0.05;

bool IsFinite(const Eigen::Vector3d& v) { return v.allFinite(); }


// PCL's plane model draws its samples from a boost::mt19937 that it seeds
// with the constant 12345 (or the time); this subclass reseeds it so that the
// RANSAC draws follow TableConfig::seed.
class SeededPlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  SeededPlaneModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                   const pcl::Indices& indices, unsigned seed)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, indices) {
    rng_alg_.seed(seed);
  }
};

// Plane n.p + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double Distance(const Eigen::Vector3f& p) const {
    return n.x() * p.x() + n.y() * p.y() + n.z() * p.z() + d;
  }
};

// Least-squares plane through the valid points within `threshold` of
// `plane` (centroid + smallest eigenvector of the scatter matrix). Returns
// false (plane unchanged) when fewer than 3 inliers or a degenerate fit.
bool RefinePlane(const std::vector<Eigen::Vector3f>& points,
                 const std::vector<int>& valid, double threshold, Plane* plane) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  long count = 0;
  // Accumulate relative to a reference point for numerical stability.
  const Eigen::Vector3d ref = -plane->d * plane->n;
  for (int i : valid) {
    const Eigen::Vector3f& p = points[i];
    if (std::abs(plane->Distance(p)) > threshold) continue;
    const Eigen::Vector3d q = p.cast<double>() - ref;
    sum += q;
    outer.noalias() += q * q.transpose();
    ++count;
  }
  if (count < 3) return false;
  const Eigen::Vector3d mean = sum / static_cast<double>(count);
  const Eigen::Matrix3d cov = outer / static_cast<double>(count) - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  if (solver.info() != Eigen::Success) return false;
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  if (!IsFinite(n) || n.norm() < 0.5) return false;
  n.normalize();
  if (n.dot(plane->n) < 0) n = -n;
  plane->n = n;
  plane->d = -n.dot(mean + ref);
  return true;
}

struct PlaneCounts {
  int inliers = 0;
  int above = 0;  // toward the camera, beyond the inlier band
  int below = 0;  // away from the camera, beyond kBelowBandFactor bands
};

PlaneCounts CountAroundPlane(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<int>& valid, const Plane& plane,
                             double threshold) {
  PlaneCounts c;
  const double below_band = kBelowBandFactor * threshold;
  for (int i : valid) {
    const double h = plane.Distance(points[i]);
    if (std::abs(h) <= threshold) {
      ++c.inliers;
    } else if (h > threshold) {
      ++c.above;
    } else if (h < -below_band) {
      ++c.below;
    }
  }
  return c;
}

unsigned FoldSeed(std::uint64_t seed, int attempt) {
  const std::uint64_t mixed = (seed ^ (seed >> 32)) + 0x9E3779B9u * static_cast<unsigned>(attempt);
  return static_cast<unsigned>(mixed & 0xFFFFFFFFu);
}

std::string Percent(double fraction) {
  std::ostringstream s;
  s.precision(3);
  s << 100.0 * fraction << "%";
  return s.str();
}

}  // namespace

// The work buffers behind a SceneScratch (see scene.h for why they are
// reused).
struct SceneScratch::Buffers {
  PclCloud::Ptr ransac_cloud = std::make_shared<PclCloud>();  // the RANSAC subsample's points
  PclCloud::Ptr crop_cloud = std::make_shared<PclCloud>();    // organized crop around the objects
  // PCL's IntegralImage2D::setInput keeps its old width and height when a new input is not
  // larger than the last one (PCL 1.13), so one estimator serves one crop size only: it is
  // rebuilt when the crop size changes (crop sizes are rounded up to kCropQuantum pixels).
  std::unique_ptr<NormalEstimator> estimator;
  cv::Size estimator_crop;  // the crop size `estimator` was used with
  pcl::PointCloud<pcl::Normal> normals;
  pcl::IndicesPtr indices = std::make_shared<pcl::Indices>();
  std::vector<int> valid;      // pixel indices with valid depth
  pcl::Indices ransac_points;  // RANSAC subsample still unexplained
  pcl::Indices ransac_rest;    // scratch for the next candidate's subsample
  ContainerScratch containers;  // RemoveContainers' per-pixel buffers
};

SceneScratch::SceneScratch() : buffers_(std::make_unique<Buffers>()) {}
SceneScratch::~SceneScratch() = default;
SceneScratch::SceneScratch(SceneScratch&&) noexcept = default;
SceneScratch& SceneScratch::operator=(SceneScratch&&) noexcept = default;

void QuietPclConsole() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

bool TableConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("ransac_distance", ransac_distance);
  c.Require(ransac_iterations >= 1, "ransac_iterations", ransac_iterations, "must be >= 1");
  c.Require(min_table_fraction > 0 && min_table_fraction <= 1, "min_table_fraction",
            min_table_fraction, "must lie in (0, 1]");
  c.Require(max_table_tilt > 0 && max_table_tilt < M_PI / 2, "max_table_tilt", max_table_tilt,
            "must lie in (0, pi/2) so that the optical axis meets the table");
  c.NonNegative("object_margin", object_margin);
  const bool height_ok = std::isfinite(max_object_height) && max_object_height > object_margin;
  std::string height_what;  // built only on failure (IsValid must not allocate)
  if (!height_ok) {
    height_what = "must be finite and > object_margin = " + FormatNumber(object_margin);
  }
  c.Require(height_ok, "max_object_height", max_object_height, height_what.c_str());
  c.Require(min_object_points >= 1, "min_object_points", min_object_points, "must be >= 1");
  if (workspace) {
    c.Nested("workspace: ", workspace->frame == WorkspaceFrame::kTable || workspace->frame == WorkspaceFrame::kWorld,
             "frame must be table or world");
    c.Nested("workspace: ", IsFinite(workspace->min_B) && IsFinite(workspace->max_B),
             "min_B and max_B must be finite");
    const bool ordered = (workspace->min_B.array() < workspace->max_B.array()).all();
    std::string order_why;
    if (!ordered) {
      std::ostringstream s;
      s << "min_B = (" << workspace->min_B.transpose() << ") must be < max_B = ("
        << workspace->max_B.transpose() << ") in every axis";
      order_why = s.str();
    }
    c.Nested("workspace: ", ordered, order_why);
  }
  return c.ok();
}

bool NormalConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("max_depth_change_factor", max_depth_change_factor);
  c.Positive("smoothing_size", smoothing_size);
  return c.ok();
}

bool SceneConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Nested("range.", range);
  c.Nested("table.", table);
  c.Nested("normals.", normals);
  c.Nested("containers.", containers);
  return c.ok();
}

const char* ToString(WorkspaceFrame frame) {
  return frame == WorkspaceFrame::kWorld ? "world" : "table";
}

WorkspaceFrame ParseWorkspaceFrame(const std::string& name) {
  if (name == "table") return WorkspaceFrame::kTable;
  if (name == "world") return WorkspaceFrame::kWorld;
  GADS_THROW("workspace frame '" << name << "' is unknown; expected one of: table, world");
}

const char* ToString(SceneStatus status) {
  switch (status) {
    case SceneStatus::kOk:
      return "ok";
    case SceneStatus::kNoTable:
      return "no_table";
    case SceneStatus::kNoObjects:
      return "no_objects";
  }
  return "unknown";
}

OrganizedCloud DepthToOrganizedCloud(const cv::Mat& depth,
                                     const CameraIntrinsics& intrinsics) {
  std::string error;
  GADS_THROW_UNLESS(intrinsics.IsValid(&error), "DepthToOrganizedCloud: intrinsics: " << error);
  CheckDepthMatchesIntrinsics(depth, intrinsics, "DepthToOrganizedCloud");
  OrganizedCloud cloud;
  cloud.width = depth.cols;
  cloud.height = depth.rows;
  cloud.points_C.resize(static_cast<size_t>(depth.cols) * depth.rows);
  const float inv_fx = static_cast<float>(1.0 / intrinsics.fx);
  const float inv_fy = static_cast<float>(1.0 / intrinsics.fy);
  const float cx = static_cast<float>(intrinsics.cx);
  const float cy = static_cast<float>(intrinsics.cy);
  for (int v = 0; v < depth.rows; ++v) {
    const float* row = depth.ptr<float>(v);
    Eigen::Vector3f* out = cloud.points_C.data() + static_cast<size_t>(v) * depth.cols;
    const float y_over_z = (static_cast<float>(v) - cy) * inv_fy;
    for (int u = 0; u < depth.cols; ++u) {
      const float z = row[u];
      if (z > 0.0f && std::isfinite(z)) {
        out[u] = {(static_cast<float>(u) - cx) * inv_fx * z, y_over_z * z, z};
      } else {
        out[u] = {kNaN, kNaN, kNaN};
      }
    }
  }
  return cloud;
}

// The stages of AnalyzeScene, in the order it runs them. Each takes the
// scratch buffers it works in, so that a reused scratch stays allocation-free.
namespace {

// Throws InputError unless the config, intrinsics, depth size and camera pose are valid.
void ValidateInputs(const DepthImage& image, const Pose* X_WC, const SceneConfig& config) {
  ThrowIfInvalid(config, "scene config");
  std::string error;
  GADS_THROW_UNLESS(image.intrinsics.IsValid(&error), "AnalyzeScene: intrinsics: " << error);
  CheckDepthMatchesIntrinsics(image.depth, image.intrinsics, "AnalyzeScene");
  if (X_WC != nullptr) {
    GADS_THROW_UNLESS(X_WC->matrix().allFinite() && IsRigid(*X_WC, 1e-3),
                      "AnalyzeScene: camera pose X_WC must be a finite rigid transform "
                      "(rotation orthonormal within 1e-3)");
  }
}

// A scene with the sanitized depth and its organized cloud; NaN normals, empty mask, no table.
Scene SanitizedScene(const DepthImage& image, const Pose* X_WC, const DepthRange& range) {
  Scene scene;
  scene.intrinsics = image.intrinsics;
  scene.depth = image.depth.clone();
  scene.valid_points = SanitizeDepth(range, &scene.depth);
  scene.cloud = DepthToOrganizedCloud(scene.depth, scene.intrinsics);
  scene.normals_C.assign(scene.cloud.points_C.size(), Eigen::Vector3f(kNaN, kNaN, kNaN));
  scene.object_mask = cv::Mat::zeros(scene.cloud.height, scene.cloud.width, CV_8UC1);
  scene.has_world_pose = X_WC != nullptr;
  if (X_WC != nullptr) scene.X_WC = *X_WC;
  return scene;
}

// Sets the scene's outcome.
void SetOutcome(SceneStatus status, std::string message, Scene* scene) {
  scene->status = status;
  scene->message = std::move(message);
}

// Fills `valid` with the pixel indices whose point is finite (valid depth).
void CollectValidPixels(const std::vector<Eigen::Vector3f>& points, std::vector<int>* valid) {
  valid->clear();
  for (size_t i = 0; i < points.size(); ++i) {
    if (std::isfinite(points[i].z())) valid->push_back(static_cast<int>(i));
  }
}

// The fewest inliers a table plane may have: min_table_fraction of the valid points, >= 3.
int MinTableInliers(double min_table_fraction, size_t num_valid) {
  return std::max(
      3, static_cast<int>(std::ceil(min_table_fraction * static_cast<double>(num_valid))));
}

// The RANSAC subsample, every stride-th valid pixel, as its own small PCL cloud (only these
// points are copied; `subsample` gets the indices 0..n-1 into it). Drawing the same samples in
// the same order from it as from the whole frame gives the same planes.
void SubsampleForRansac(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& valid,
                        PclCloud* ransac_cloud, pcl::Indices* subsample) {
  const size_t stride = std::max<size_t>(1, valid.size() / kRansacPoints);
  ransac_cloud->points.clear();
  subsample->clear();
  for (size_t k = 0; k < valid.size(); k += stride) {
    pcl::PointXYZ p;
    p.getVector3fMap() = points[valid[k]];
    subsample->push_back(static_cast<int>(ransac_cloud->points.size()));
    ransac_cloud->points.push_back(p);
  }
  ransac_cloud->width = static_cast<std::uint32_t>(ransac_cloud->points.size());
  ransac_cloud->height = 1;
  ransac_cloud->is_dense = true;
}

// Flips the plane so that its normal points toward the camera at the origin of C.
void OrientTowardCamera(Plane* plane) {
  if (plane->d < 0) {
    plane->n = -plane->n;
    plane->d = -plane->d;
  }
}

// One seeded RANSAC plane on `subsample`, oriented toward the camera; nullopt when none.
std::optional<Plane> SeededRansacPlane(const PclCloud::Ptr& cloud, const pcl::Indices& subsample,
                                       unsigned seed, const TableConfig& tc) {
  auto model = std::make_shared<SeededPlaneModel>(cloud, subsample, seed);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model);
  ransac.setDistanceThreshold(tc.ransac_distance);
  ransac.setMaxIterations(tc.ransac_iterations);
  if (!ransac.computeModel()) return std::nullopt;
  Eigen::VectorXf coeffs;
  ransac.getModelCoefficients(coeffs);
  if (coeffs.size() != 4 || !coeffs.allFinite()) return std::nullopt;
  Plane plane;
  plane.n = coeffs.head<3>().cast<double>();
  const double norm = plane.n.norm();
  if (!(norm > 1e-9)) return std::nullopt;
  plane.n /= norm;
  plane.d = coeffs[3] / norm;
  OrientTowardCamera(&plane);
  return plane;
}

// Removes the plane's inliers from `subsample` (indices into `ransac_cloud`) before any later
// attempt (`rest`: swap buffer).
void RemoveSubsampleInliers(const PclCloud& ransac_cloud, const Plane& plane, double threshold,
                            pcl::Indices* subsample, pcl::Indices* rest) {
  rest->clear();
  for (int i : *subsample) {
    const Eigen::Vector3f p = ransac_cloud.points[i].getVector3fMap();
    if (std::abs(plane.Distance(p)) > threshold) rest->push_back(i);
  }
  subsample->swap(*rest);
}

// Least-squares refinement of the RANSAC plane on every valid point, re-oriented toward the camera.
void RefineTablePlane(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& valid,
                      double threshold, Plane* plane) {
  for (int pass = 0; pass < kRefinePasses; ++pass) {
    if (!RefinePlane(points, valid, threshold, plane)) break;
  }
  OrientTowardCamera(plane);
}

// A refined candidate plane: the table, too small (stop looking) or rejected (try the next).
enum class Candidate { kTable, kTooSmall, kRejected };

// Judges a refined candidate; records the first rejection's reason in `rejection`.
Candidate JudgeCandidate(const Plane& plane, const PlaneCounts& counts, size_t num_valid,
                         int min_inliers, const TableConfig& tc, std::string* rejection) {
  const double fraction = static_cast<double>(counts.inliers) / num_valid;
  if (counts.inliers < min_inliers) {
    if (rejection->empty()) {
      *rejection = "largest plane holds " + Percent(fraction) + " of " + std::to_string(num_valid) +
                   " valid points (table.min_table_fraction = " + Percent(tc.min_table_fraction) +
                   ")";
    }
    return Candidate::kTooSmall;
  }
  const double tilt = std::acos(std::clamp(-plane.n.z(), -1.0, 1.0));
  if (tilt > tc.max_table_tilt) {
    std::ostringstream s;
    s << "plane with " << Percent(fraction) << " of the points is tilted " << tilt
      << " rad from the optical axis (table.max_table_tilt = " << tc.max_table_tilt << ")";
    if (rejection->empty()) *rejection = s.str();
    return Candidate::kRejected;
  }
  if (counts.below > counts.above &&
      counts.below > kMaxBelowFraction * static_cast<double>(num_valid)) {
    if (rejection->empty()) {
      *rejection = "plane with " + Percent(fraction) + " of the points has " +
                   Percent(static_cast<double>(counts.below) / num_valid) +
                   " of the points behind it (an object face, not the table)";
    }
    return Candidate::kRejected;
  }
  return Candidate::kTable;
}

// The table plane and its counts on all valid points.
struct TableFit {
  Plane plane;
  PlaneCounts counts;
};

// Candidate planes, largest first: the first one that is big enough, not too tilted and not an
// object face over the table is the table (nullopt: none; `rejection` says why). `subsample`
// holds the RANSAC subsample (indices into `ransac_cloud`) and loses each candidate's inliers;
// `rest` is its swap buffer. Refinement and counts use every valid point.
std::optional<TableFit> FindTable(const PclCloud::Ptr& ransac_cloud,
                                  const std::vector<Eigen::Vector3f>& points,
                                  const std::vector<int>& valid, int min_inliers,
                                  const TableConfig& tc, pcl::Indices* subsample,
                                  pcl::Indices* rest, std::string* rejection) {
  const double thr = tc.ransac_distance;
  for (int attempt = 0; attempt < kMaxPlaneCandidates && subsample->size() >= 3; ++attempt) {
    std::optional<Plane> plane =
        SeededRansacPlane(ransac_cloud, *subsample, FoldSeed(tc.seed, attempt), tc);
    if (!plane) break;
    RemoveSubsampleInliers(*ransac_cloud, *plane, thr, subsample, rest);
    RefineTablePlane(points, valid, thr, &*plane);
    const PlaneCounts counts = CountAroundPlane(points, valid, *plane, thr);
    const Candidate verdict =
        JudgeCandidate(*plane, counts, valid.size(), min_inliers, tc, rejection);
    if (verdict == Candidate::kTable) return TableFit{*plane, counts};
    if (verdict == Candidate::kTooSmall) break;
  }
  return std::nullopt;
}

// Table frame T in C: z along the plane normal, origin where the optical axis meets the plane,
// x along the camera's x projected onto the plane.
Pose TableFrame(const Plane& table) {
  const Eigen::Vector3d z_T = table.n;
  const double t_axis = -table.d / table.n.z();  // optical-axis ray (0, 0, t)
  const Eigen::Vector3d origin(0.0, 0.0, t_axis);
  Eigen::Vector3d x_T = Eigen::Vector3d::UnitX() - z_T.x() * z_T;
  x_T.normalize();
  const Eigen::Vector3d y_T = z_T.cross(x_T);
  Pose X_CT = Pose::Identity();
  X_CT.linear().col(0) = x_T;
  X_CT.linear().col(1) = y_T;
  X_CT.linear().col(2) = z_T;
  X_CT.translation() = origin;
  return X_CT;
}

// Records the table in the scene: plane, inliers, table frame T (and W = T without a camera pose).
void SetTable(const TableFit& table, const Pose* X_WC, Scene* scene) {
  scene->plane_C << table.plane.n, table.plane.d;
  scene->table_inliers = table.counts.inliers;
  scene->X_CT = TableFrame(table.plane);
  if (X_WC == nullptr) scene->X_WC = scene->X_TC();
}

// The optional workspace box as a test on points in C (everything passes
// without a box): the point moved into the box's frame B in float, then
// WorkspaceBox::Contains.
class WorkspaceTest {
 public:
  // X_BC: the camera in the box's frame B; `box` is borrowed for the test's life.
  WorkspaceTest(const std::optional<WorkspaceBox>& box, const Pose& X_BC)
      : box_(box ? &*box : nullptr),
        R_BC_(X_BC.linear().cast<float>()),
        p_BC_(X_BC.translation().cast<float>()) {}

  // True when there is no box or p_C lies inside it (bounds included).
  bool Contains(const Eigen::Vector3f& p_C) const {
    return box_ == nullptr || box_->Contains((R_BC_ * p_C + p_BC_).cast<double>());
  }

 private:
  const WorkspaceBox* box_;
  Eigen::Matrix3f R_BC_;
  Eigen::Vector3f p_BC_;
};

// Object points: valid pixels between object_margin and max_object_height above the table and
// inside the workspace box, into `object_indices` and (255) `object_mask` (continuous, zeroed).
void SelectObjectPoints(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& valid,
                        const Plane& table, const Pose& X_TC, const TableConfig& tc,
                        const Pose& X_WT, std::vector<int>* object_indices, cv::Mat* object_mask) {
  const WorkspaceTest workspace(tc.workspace, tc.workspace ? tc.workspace->X_BT(X_WT) * X_TC : X_TC);
  object_indices->clear();
  for (int i : valid) {
    const double h = table.Distance(points[i]);
    if (!(h > tc.object_margin && h < tc.max_object_height)) continue;
    if (!workspace.Contains(points[i])) continue;
    object_indices->push_back(i);
    object_mask->data[i] = 255;
  }
}

// Crop sides are rounded up to a multiple of this many pixels (or the image side), so that
// frame-to-frame jitter of the objects' bounding box rarely changes the crop size.
constexpr int kCropQuantum = 32;

// [lo, hi] grown to a length that is a multiple of kCropQuantum (at most `size`), shifted to
// lie inside [0, size).
void QuantizeSpan(int size, int* lo, int* hi) {
  const int length = std::min(size, (*hi - *lo + kCropQuantum) / kCropQuantum * kCropQuantum);
  *lo = std::clamp(*lo, 0, size - length);
  *hi = *lo + length - 1;
}

// The pixel rectangle holding every object pixel, grown by `margin` pixels, its sides rounded
// up to multiples of kCropQuantum and placed inside the image (empty for no object pixels).
cv::Rect ObjectBoundingBox(const std::vector<int>& object_indices, int width, int height,
                           int margin) {
  if (object_indices.empty()) return {};
  int u_lo = width, u_hi = -1, v_lo = height, v_hi = -1;
  for (int i : object_indices) {
    const int u = i % width, v = i / width;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
  }
  u_lo = std::max(0, u_lo - margin);
  v_lo = std::max(0, v_lo - margin);
  u_hi = std::min(width - 1, u_hi + margin);
  v_hi = std::min(height - 1, v_hi + margin);
  QuantizeSpan(width, &u_lo, &u_hi);
  QuantizeSpan(height, &v_lo, &v_hi);
  return {u_lo, v_lo, u_hi - u_lo + 1, v_hi - v_lo + 1};
}

// Copies the organized cloud inside `box` into `crop` (organized, NaN where depth is missing).
void FillCropCloud(const OrganizedCloud& cloud, const cv::Rect& box, PclCloud* crop) {
  crop->width = static_cast<std::uint32_t>(box.width);
  crop->height = static_cast<std::uint32_t>(box.height);
  crop->is_dense = false;
  crop->points.resize(static_cast<size_t>(box.width) * box.height);
  for (int v = 0; v < box.height; ++v) {
    const Eigen::Vector3f* in =
        cloud.points_C.data() + static_cast<size_t>(box.y + v) * cloud.width + box.x;
    pcl::PointXYZ* out = crop->points.data() + static_cast<size_t>(v) * box.width;
    for (int u = 0; u < box.width; ++u) out[u].getVector3fMap() = in[u];
  }
}

// Margin [px] around the object pixels that makes normals on a crop equal those on the whole
// frame: PCL ignores pixels within smoothing_size of the image border and caps each pixel's
// window (half of smoothing_size) by its distance to a depth change, so depth changes and
// borders farther than smoothing_size + 2 pixels from every object pixel change nothing.
int NormalCropMargin(const NormalConfig& config) {
  return static_cast<int>(std::ceil(config.smoothing_size)) + 2;
}

// Runs the reused normal estimator on the crop cloud at the object pixels, into `normals`
// (`indices`: the estimator's index buffer, in crop pixels).
//
// The integral images, depth-change and distance maps of PCL's estimator cover its whole input
// cloud, so it runs on the objects' bounding box (grown by NormalCropMargin) rather than the
// frame: on the shared PrimeSense clutter frames that is a fraction of the 640 x 480 pixels.
//
// Algorithm 2 needs normals on the object points P_O only; elsewhere they stay NaN (the
// table's normal is plane_C). SIMPLE_3D_GRADIENT needs one first-order integral image that the
// reused estimator keeps between frames. Measured on this 2-core VM, VGA, 20 % object pixels:
// SIMPLE_3D_GRADIENT 5 ms, COVARIANCE_MATRIX 21 ms (9-channel integral image),
// AVERAGE_3D_GRADIENT 48 ms: it reallocates two 4.9 MB gradient images in every call and
// spends most of its time in page faults. On the real PrimeSense frames all three agree
// (median 0.4 deg on the table); on exact synthetic data SIMPLE_3D_GRADIENT and
// AVERAGE_3D_GRADIENT are exact on planes.
void EstimateObjectNormals(const NormalConfig& config, const OrganizedCloud& cloud,
                           const std::vector<int>& object_indices, const PclCloud::Ptr& crop,
                           std::unique_ptr<NormalEstimator>* reused, cv::Size* reused_crop,
                           const pcl::IndicesPtr& indices, pcl::PointCloud<pcl::Normal>* normals) {
  const cv::Rect box =
      ObjectBoundingBox(object_indices, cloud.width, cloud.height, NormalCropMargin(config));
  FillCropCloud(cloud, box, crop.get());
  if (!*reused || *reused_crop != box.size()) {
    *reused = std::make_unique<NormalEstimator>();
    *reused_crop = box.size();
  }
  NormalEstimator* estimator = reused->get();
  estimator->setNormalEstimationMethod(estimator->SIMPLE_3D_GRADIENT);
  estimator->setMaxDepthChangeFactor(static_cast<float>(config.max_depth_change_factor));
  estimator->setNormalSmoothingSize(static_cast<float>(config.smoothing_size));
  estimator->setViewPoint(0.0f, 0.0f, 0.0f);
  estimator->setInputCloud(crop);
  indices->clear();
  for (int i : object_indices) {
    indices->push_back((i / cloud.width - box.y) * box.width + (i % cloud.width - box.x));
  }
  estimator->setIndices(indices);
  estimator->compute(*normals);
}

// Stores the estimated normals as unit vectors toward the camera at their object pixels
// (skipping non-finite or zero ones; nothing when the counts disagree).
void StoreObjectNormals(const pcl::PointCloud<pcl::Normal>& normals,
                        const std::vector<int>& object_indices,
                        const std::vector<Eigen::Vector3f>& points,
                        std::vector<Eigen::Vector3f>* normals_C) {
  if (normals.size() != object_indices.size()) return;
  for (size_t k = 0; k < normals.size(); ++k) {
    const int i = object_indices[k];
    const auto& pn = normals.points[k];
    Eigen::Vector3f n(pn.normal_x, pn.normal_y, pn.normal_z);
    if (!n.allFinite()) continue;
    const float len = n.norm();
    if (!(len > 1e-6f)) continue;
    n /= len;
    if (n.dot(points[i]) > 0) n = -n;  // toward the camera: n . (0 - p) > 0
    (*normals_C)[i] = n;
  }
}

// Wall-clock laps of the stages of one AnalyzeScene call.
class StageClock {
 public:
  using Clock = std::chrono::steady_clock;
  // Milliseconds since the last lap (or the start).
  double Lap() {
    const Clock::time_point now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }
  // Records the call's total in `scene` and returns it (moved).
  Scene Finish(Scene* scene) const {
    scene->timing_ms.total =
        std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    return std::move(*scene);
  }

 private:
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = start_;
};

// False (status kNoTable) when the frame has fewer valid pixels than a table needs inliers.
// `raw_depth`: the input depth before the range check, for the unit hint
// (depths in millimetres are all out of range).
bool EnoughValidPixels(size_t num_valid, int min_inliers, const cv::Mat& raw_depth,
                       const DepthRange& range, Scene* scene) {
  if (static_cast<int>(num_valid) >= min_inliers) return true;
  std::string message = "no table: only " + std::to_string(num_valid) +
                        " valid depth pixels (need at least " + std::to_string(min_inliers) + ")";
  if (const std::optional<double> median = LooksLikeMillimetres(raw_depth, range)) {
    message += "; " + MillimetreHint(*median, "set the depth scale to 0.001 m per unit or send metres");
  }
  SetOutcome(SceneStatus::kNoTable, message, scene);
  return false;
}

// The kNoTable message after the candidate planes (`rejection`: the first one's reason).
std::string NoTableMessage(const std::string& rejection) {
  return "no table: " + (rejection.empty() ? std::string("RANSAC found no plane") : rejection);
}

// False (status kNoObjects) when the scene has fewer than min_object_points object points.
bool EnoughObjectPoints(int min_object_points, Scene* scene) {
  const size_t num_objects = scene->object_indices.size();
  if (static_cast<int>(num_objects) >= min_object_points) return true;
  SetOutcome(SceneStatus::kNoObjects,
             "no objects: " + std::to_string(num_objects) +
                 " points above the table (table.min_object_points = " +
                 std::to_string(min_object_points) + ")",
             scene);
  return false;
}

// The kOk message.
std::string OkMessage(int table_inliers, size_t num_valid, size_t num_objects) {
  std::ostringstream msg;
  msg << "ok: table with " << table_inliers << " of " << num_valid << " valid points, "
      << num_objects << " object points";
  return msg.str();
}

}  // namespace

int RemoveEarlierContainerPoints(const Scene& earlier, double depth_jump, Scene* scene) {
  GADS_INVARIANT(scene != nullptr && scene->status == SceneStatus::kOk,
                 "RemoveEarlierContainerPoints: the scene must be analysed (status ok)");
  if (earlier.container_indices.empty()) return 0;
  const Pose X_CE = scene->X_WC.inverse() * earlier.X_WC;  // earlier camera E in this camera C
  const CameraIntrinsics& k = scene->intrinsics;
  const double f_earlier = std::sqrt(earlier.intrinsics.fx * earlier.intrinsics.fy);
  const int width = scene->cloud.width, height = scene->cloud.height;
  uchar* mask = scene->object_mask.ptr<uchar>(0);
  int removed = 0;
  for (int i : earlier.container_indices) {
    const Eigen::Vector3f& p_E = earlier.cloud.points_C[i];
    const Eigen::Vector3d p_C = X_CE * p_E.cast<double>();
    if (!(p_C.z() > 0.0)) continue;
    const double size = p_E.z() / f_earlier;  // the earlier pixel's size at its depth [m]
    const Eigen::Vector2d uv = k.Project(p_C);
    const int r = std::max(1, static_cast<int>(std::ceil(0.5 * size * std::max(k.fx, k.fy) / p_C.z())));
    const int u0 = static_cast<int>(std::lround(uv.x())), v0 = static_cast<int>(std::lround(uv.y()));
    const double reach2 = (depth_jump + size) * (depth_jump + size);
    for (int v = std::max(0, v0 - r); v <= std::min(height - 1, v0 + r); ++v) {
      for (int u = std::max(0, u0 - r); u <= std::min(width - 1, u0 + r); ++u) {
        const int j = v * width + u;
        if (mask[j] == 0) continue;
        if ((scene->cloud.points_C[j].cast<double>() - p_C).squaredNorm() > reach2) continue;
        mask[j] = 0;
        scene->container_indices.push_back(j);
        ++removed;
      }
    }
  }
  if (removed == 0) return 0;
  scene->object_indices.erase(std::remove_if(scene->object_indices.begin(), scene->object_indices.end(),
                                             [&](int j) { return mask[j] == 0; }),
                              scene->object_indices.end());
  scene->container_points += removed;
  scene->containers = std::max(scene->containers, 1);
  return removed;
}

Scene AnalyzeScene(const DepthImage& image, const Pose* X_WC, const SceneConfig& config) {
  SceneScratch scratch;
  return AnalyzeScene(image, X_WC, config, &scratch);
}

Scene AnalyzeScene(const DepthImage& image, const Pose* X_WC, const SceneConfig& config,
                   SceneScratch* scene_scratch) {
  return AnalyzeScene(image, X_WC, config, scene_scratch, SceneStages::kAll);
}

Scene AnalyzeScene(const DepthImage& image, const Pose* X_WC, const SceneConfig& config,
                   SceneScratch* scene_scratch, SceneStages stages) {
  GADS_INVARIANT(scene_scratch != nullptr && scene_scratch->buffers_ != nullptr,
                 "AnalyzeScene: scratch must not be null (or moved from)");
  // RANSAC rejects degenerate samples here, as expected; PCL prints each
  // one unless the program called QuietPclConsole() in main().
  StageClock clock;
  ValidateInputs(image, X_WC, config);
  Scene scene = SanitizedScene(image, X_WC, config.range);
  const std::vector<Eigen::Vector3f>& points = scene.cloud.points_C;
  SceneScratch::Buffers& scratch = *scene_scratch->buffers_;
  const std::vector<int>& valid = scratch.valid;
  const TableConfig& tc = config.table;
  CollectValidPixels(points, &scratch.valid);
  scene.timing_ms.sanitize = clock.Lap();
  const int min_inliers = MinTableInliers(tc.min_table_fraction, valid.size());
  if (!EnoughValidPixels(valid.size(), min_inliers, image.depth, config.range, &scene)) {
    return clock.Finish(&scene);
  }

  SubsampleForRansac(points, valid, scratch.ransac_cloud.get(), &scratch.ransac_points);
  std::string rejection;
  const std::optional<TableFit> table =
      FindTable(scratch.ransac_cloud, points, valid, min_inliers, tc, &scratch.ransac_points,
                &scratch.ransac_rest, &rejection);
  scene.timing_ms.table = clock.Lap();
  if (!table) {
    SetOutcome(SceneStatus::kNoTable, NoTableMessage(rejection), &scene);
    return clock.Finish(&scene);
  }
  SetTable(*table, X_WC, &scene);
  if (stages == SceneStages::kTable) {
    SetOutcome(SceneStatus::kOk,
               OkMessage(table->counts.inliers, valid.size(), 0) + " (objects not analysed)",
               &scene);
    return clock.Finish(&scene);
  }

  SelectObjectPoints(points, valid, table->plane, scene.X_TC(), tc, scene.X_WT(), &scene.object_indices,
                     &scene.object_mask);
  const ContainerResult containers =
      RemoveContainers(points, image.depth.cols, image.depth.rows, scene.X_TC(), config.containers,
                       &scene.object_indices, &scene.object_mask, &scratch.containers,
                       &scene.container_indices);
  scene.containers = containers.containers;
  scene.container_points = containers.container_points;
  scene.timing_ms.objects = clock.Lap();
  if (!EnoughObjectPoints(tc.min_object_points, &scene)) return clock.Finish(&scene);
  if (stages == SceneStages::kObjects) {
    SetOutcome(SceneStatus::kOk,
               OkMessage(table->counts.inliers, valid.size(), scene.object_indices.size()) +
                   " (normals not estimated)",
               &scene);
    return clock.Finish(&scene);
  }

  EstimateObjectNormals(config.normals, scene.cloud, scene.object_indices, scratch.crop_cloud,
                        &scratch.estimator, &scratch.estimator_crop, scratch.indices,
                        &scratch.normals);
  StoreObjectNormals(scratch.normals, scene.object_indices, points, &scene.normals_C);
  scene.timing_ms.normals = clock.Lap();
  std::string message = OkMessage(table->counts.inliers, valid.size(), scene.object_indices.size());
  if (scene.containers > 0) {
    message += " (" + std::to_string(scene.containers) + " container(s) of " +
               std::to_string(scene.container_points) + " points excluded: obstacles, not targets)";
  }
  SetOutcome(SceneStatus::kOk, message, &scene);
  return clock.Finish(&scene);
}

}  // namespace gads
