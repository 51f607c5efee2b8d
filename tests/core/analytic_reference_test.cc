// The optimised analytic quality model equals its plain reference
// implementation (core/src/analytic_quality_model_reference.cc) bit for bit
// on random synthetic views: every quality, top depth, opening and depth
// offset is compared with ==. The views cover anisotropic pixels (every angle
// resampled), square pixels (quarter turns), tilted cameras, unknown pixels
// (0, NaN, -1, inf, blanked patches), other layouts and parameters, and a
// centre mask.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_quality_model_internal.h"
#include "gads/core/analytic_quality_model.h"
#include "gads/core/synthetic_scene.h"

namespace gads {
namespace {

// One random view and the model parameters to evaluate it with.
struct RandomCase {
  std::string name;
  cv::Mat depth;
  CameraIntrinsics intrinsics;
  GripperConfig gripper;
  AnalyticModelConfig config;
  cv::Mat mask;  // empty: no centre mask
};

// A camera at `distance` from the table centre, tilted by `tilt` from the
// vertical towards azimuth `azimuth` (tilt 0: straight down).
Pose TiltedCamera(double distance, double tilt, double azimuth) {
  if (tilt == 0.0) return StraightDownCamera(distance);
  const Eigen::Vector3d eye(distance * std::sin(tilt) * std::cos(azimuth),
                            distance * std::sin(tilt) * std::sin(azimuth),
                            distance * std::cos(tilt));
  return LookAtCamera(eye, Eigen::Vector3d::Zero());
}

// Sprinkles unknown values of every kind and blanks a patch.
void AddUnknowns(std::mt19937* rng, cv::Mat* depth) {
  std::uniform_int_distribution<int> u(0, depth->cols - 1);
  std::uniform_int_distribution<int> v(0, depth->rows - 1);
  const float kinds[] = {0.0f, std::numeric_limits<float>::quiet_NaN(), -1.0f,
                         std::numeric_limits<float>::infinity()};
  const int holes = depth->rows * depth->cols / 100;
  for (int i = 0; i < holes; ++i) depth->at<float>(v(*rng), u(*rng)) = kinds[i % 4];
  const int x = u(*rng), y = v(*rng);
  const cv::Rect patch = cv::Rect(x, y, 12, 9) & cv::Rect(0, 0, depth->cols, depth->rows);
  (*depth)(patch).setTo(0.0f);
}

// Random clutter seen by a random camera; `variant` picks the intrinsics,
// layout and parameters so that every code path is covered.
RandomCase MakeCase(int variant, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomCase c;
  const CameraIntrinsics base = DefaultSyntheticIntrinsics();
  double tilt = 0.0;
  switch (variant) {
    case 0:  // the planner's anisotropic 256 x 256 view, defaults
      c.intrinsics = base.Scaled(256, 256);
      break;
    case 1:  // square pixels: angles L/2 .. L-1 are quarter turns
      c.intrinsics = base.Scaled(256, 192);
      break;
    case 2:  // tilted camera, anisotropic, unknown pixels
      c.intrinsics = base.Scaled(256, 256);
      tilt = 0.3 + 0.4 * unit(*rng);
      c.config.centre_row_contact = true;
      break;
    case 3:  // tilted, square, other layout (even L: quarter turns)
      c.intrinsics = base.Scaled(192, 144);
      tilt = 0.2 + 0.3 * unit(*rng);
      c.config.layout.num_angles = 6;
      c.config.layout.num_depths = 5;
      c.config.layout.stride = 3;
      break;
    case 4:  // odd L with square pixels (no quarter turns), other parameters
      c.intrinsics = base.Scaled(200, 150);
      c.config.layout.num_angles = 7;
      c.config.layout.num_depths = 9;
      c.config.friction = 1.2;
      c.config.width_margin = 0.004;
      c.config.collision_margin = 0.001;
      c.config.centre_row_contact = true;
      break;
    case 5:  // width_margin 0 (its own branch of S_width; fingers then touch
             // the contacts, so nearly every grasp collides)
      c.intrinsics = base.Scaled(256, 256);
      c.config.width_margin = 0.0;
      c.config.collision_margin = 0.0;
      break;
    default:  // another gripper, odd image size, non-square pixels
      c.intrinsics = base.Scaled(250, 190);
      c.gripper.finger_width = 0.015;
      c.gripper.max_opening = 0.07;
      c.gripper.finger_length = 0.05;
      c.config.min_insertion = 0.015;
      c.config.width_margin = 0.005;
      break;
  }
  const int objects = 4 + static_cast<int>(9 * unit(*rng));
  const double half_extent = 0.08 + 0.1 * unit(*rng);
  const std::uint64_t seed = (*rng)();
  const double distance = 0.5 + 0.2 * unit(*rng);
  const Pose X_WC = TiltedCamera(distance, tilt, 2 * M_PI * unit(*rng));
  c.depth = RenderSyntheticScene(MakeClutterScene(objects, half_extent, seed), c.intrinsics,
                                 X_WC).depth;
  if (variant >= 2) AddUnknowns(rng, &c.depth);
  char name[160];
  std::snprintf(name, sizeof name,
                "variant %d: %d objects in +-%.3f m, seed %llu, %.3f m, tilt %.2f", variant,
                objects, half_extent, static_cast<unsigned long long>(seed), distance, tilt);
  c.name = name;
  return c;
}

// Number of entries where the two tensors differ (== on every float), with
// the first few printed.
std::size_t CountDifferences(const QualityTensor& got, const QualityTensor& want,
                             const std::string& name) {
  EXPECT_EQ(got.rows, want.rows) << name;
  EXPECT_EQ(got.cols, want.cols) << name;
  EXPECT_EQ(got.num_angles, want.num_angles) << name;
  EXPECT_EQ(got.num_depths, want.num_depths) << name;
  EXPECT_EQ(got.stride, want.stride) << name;
  std::size_t differences = 0;
  auto compare = [&](const std::vector<float>& a, const std::vector<float>& b, const char* what) {
    if (a.size() != b.size()) {
      ADD_FAILURE() << name << ": " << what << " has " << a.size() << " entries, reference "
                    << b.size();
      differences += std::max(a.size(), b.size());
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] == b[i]) continue;
      if (++differences <= 5) {
        ADD_FAILURE() << name << ": " << what << "[" << i << "] = " << a[i] << ", reference "
                      << b[i];
      }
    }
  };
  compare(got.quality, want.quality, "quality");
  compare(got.top_depth, want.top_depth, "top_depth");
  compare(got.opening, want.opening, "opening");
  compare(got.depth_offsets, want.depth_offsets, "depth_offsets");
  return differences;
}

std::size_t Positive(const QualityTensor& t) {
  std::size_t n = 0;
  for (float q : t.quality) n += q > 0.0f;
  return n;
}

// Evaluates `c` both ways (the optimised path twice through one scratch, as
// the planner reuses it) and compares.
void ExpectEqualToReference(const RandomCase& c, std::size_t* positive) {
  const AnalyticQualityModel model(c.gripper, c.config);
  const cv::Mat* mask = c.mask.empty() ? nullptr : &c.mask;
  auto scratch = model.MakeScratch();
  QualityTensor got, want;
  model.Evaluate(c.depth, c.intrinsics, scratch.get(), &got, mask);
  model.Evaluate(c.depth, c.intrinsics, scratch.get(), &got, mask);
  analytic_internal::EvaluateReference(c.gripper, c.config, c.depth, c.intrinsics, &want, mask);
  EXPECT_EQ(CountDifferences(got, want, c.name), 0u) << c.name;
  *positive += Positive(want);
}

TEST(AnalyticReferenceTest, OptimisedEqualsReferenceOnRandomViews) {
  std::mt19937 rng(20240611);
  for (int round = 0; round < 2; ++round) {
    for (int variant = 0; variant < 7; ++variant) {
      const RandomCase c = MakeCase(variant, &rng);
      std::size_t positive = 0;
      ExpectEqualToReference(c, &positive);
      std::printf("[ reference] %s: %zu positive qualities\n", c.name.c_str(), positive);
      // Not vacuous: the clutter has graspable objects.
      if (variant != 5) {
        EXPECT_GT(positive, 0u) << c.name;
      }
    }
  }
}

TEST(AnalyticReferenceTest, OptimisedEqualsReferenceWithACentreMask) {
  std::mt19937 rng(77);
  for (int variant : {0, 1}) {
    RandomCase c = MakeCase(variant, &rng);
    const int rows = c.depth.rows / c.config.layout.stride;
    const int cols = c.depth.cols / c.config.layout.stride;
    c.mask = cv::Mat(rows, cols, CV_8UC1);
    std::bernoulli_distribution keep(0.6);
    for (int r = 0; r < rows; ++r) {
      for (int col = 0; col < cols; ++col) c.mask.at<uchar>(r, col) = keep(rng) ? 255 : 0;
    }
    c.name += ", random centre mask";
    std::size_t positive = 0;
    ExpectEqualToReference(c, &positive);
    EXPECT_GT(positive, 0u) << c.name;
  }
}

TEST(AnalyticReferenceTest, OptimisedEqualsReferenceOnDegenerateViews) {
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  std::size_t positive = 0;
  RandomCase unknown;  // nothing known: the early exit
  unknown.name = "all unknown";
  unknown.intrinsics = k;
  unknown.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0.0));
  ExpectEqualToReference(unknown, &positive);
  RandomCase table = unknown;  // every centre flat
  table.name = "empty table";
  table.depth = RenderSyntheticScene(SyntheticScene{}, k, StraightDownCamera(0.6)).depth;
  ExpectEqualToReference(table, &positive);
  EXPECT_EQ(positive, 0u);
}

}  // namespace
}  // namespace gads
