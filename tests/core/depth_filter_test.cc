// The sensor-artefact stage (depth_filter.h) and what it buys the planner:
// a frame with injected flying pixels, speckles and outliers plans no grasp in
// free space in front of the observed surface.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "gads/core/depth_filter.h"
#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::RenderFrame;

CameraIntrinsics Intrinsics(int width, int height) {
  CameraIntrinsics k;
  k.fx = k.fy = 500.0;
  k.width = width;
  k.height = height;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

// A 60 x 40 frame: background at 0.80 m, a 20-column-wide foreground at 0.60 m in the middle.
cv::Mat StepFrame() {
  cv::Mat depth(40, 60, CV_32FC1, cv::Scalar(0.80f));
  depth(cv::Rect(20, 0, 20, 40)).setTo(0.60f);
  return depth;
}

TEST(DepthFilter, ValidationNamesTheField) {
  DepthFilterConfig c;
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  c.max_incidence = 1.6;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("max_incidence = 1.6: must lie in (0, pi/2)"), std::string::npos) << error;
  c = DepthFilterConfig{};
  c.min_speckle_pixels = -1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("min_speckle_pixels = -1"), std::string::npos) << error;
  cv::Mat depth = StepFrame();
  EXPECT_THROW(FilterDepth(c, Intrinsics(60, 40), &depth), InputError);
}

TEST(DepthFilter, MixedPixelsBetweenTheTwoSidesOfAStepAreDropped) {
  cv::Mat depth = StepFrame();
  // Column 19 blends the two sides (a flying pixel of the edge), column 41 too.
  depth.col(19).setTo(0.70f);
  depth.col(40).setTo(0.66f);
  const DepthFilterStats stats = FilterDepth(DepthFilterConfig{}, Intrinsics(60, 40), &depth);
  EXPECT_EQ(stats.mixed_pixels, 80);
  for (int v = 0; v < depth.rows; ++v) {
    EXPECT_EQ(depth.at<float>(v, 19), 0.0f);
    EXPECT_EQ(depth.at<float>(v, 40), 0.0f);
    // Both sides of the edge stay.
    EXPECT_EQ(depth.at<float>(v, 18), 0.80f);
    EXPECT_EQ(depth.at<float>(v, 20), 0.60f);
    EXPECT_EQ(depth.at<float>(v, 39), 0.60f);
    EXPECT_EQ(depth.at<float>(v, 41), 0.80f);
  }
  // A clean step has no mixed pixel.
  cv::Mat clean = StepFrame();
  EXPECT_EQ(FilterDepth(DepthFilterConfig{}, Intrinsics(60, 40), &clean).mixed_pixels, 0);
  // Off: nothing is dropped.
  cv::Mat kept = StepFrame();
  kept.col(19).setTo(0.70f);
  DepthFilterConfig off;
  off.mixed_pixels = false;
  off.min_speckle_pixels = 0;
  const DepthFilterStats none = FilterDepth(off, Intrinsics(60, 40), &kept);
  EXPECT_EQ(none.mixed_pixels + none.speckle_pixels, 0);
  EXPECT_EQ(kept.at<float>(5, 19), 0.70f);
}

TEST(DepthFilter, APlaneSeenAtGrazingIncidenceIsKept) {
  // Depth growing 2 cm per column: a plane seen about 86 deg from its normal at 0.6 m
  // (a pixel is 1.2 mm there), steeper than max_incidence, but its steps are all alike.
  cv::Mat depth(40, 60, CV_32FC1);
  for (int u = 0; u < depth.cols; ++u) depth.col(u).setTo(0.40f + 0.02f * u);
  const DepthFilterStats stats = FilterDepth(DepthFilterConfig{}, Intrinsics(60, 40), &depth);
  EXPECT_EQ(stats.mixed_pixels, 0);
  EXPECT_EQ(stats.speckle_pixels, 0);
}

TEST(DepthFilter, SpecklesAreDroppedAndSurfacesKept) {
  cv::Mat depth(60, 80, CV_32FC1, cv::Scalar(0.80f));
  depth(cv::Rect(10, 10, 4, 4)).setTo(0.50f);   // 16 px floating 30 cm in front: a speckle
  depth(cv::Rect(40, 20, 10, 10)).setTo(0.70f);  // 100 px: an object top
  depth.at<float>(50, 70) = 0.30f;               // an isolated outlier
  const DepthFilterStats stats = FilterDepth(DepthFilterConfig{}, Intrinsics(80, 60), &depth);
  EXPECT_EQ(stats.speckles, 2);
  EXPECT_EQ(stats.speckle_pixels, 17);
  EXPECT_EQ(depth.at<float>(11, 11), 0.0f);
  EXPECT_EQ(depth.at<float>(50, 70), 0.0f);
  EXPECT_EQ(depth.at<float>(25, 45), 0.70f);
  EXPECT_EQ(depth.at<float>(0, 0), 0.80f);
}

TEST(DepthFilter, MaxDepthStepGrowsWithDepthAndDistance) {
  const DepthFilterConfig c;
  const double near = MaxDepthStep(c, 500.0, 0.5, 1.0), far = MaxDepthStep(c, 500.0, 1.0, 1.0);
  EXPECT_NEAR(near, 0.5 / 500.0 * std::tan(c.max_incidence) + 3 * c.noise_at_1m * 0.25, 1e-12);
  EXPECT_GT(far, 2 * near);
  EXPECT_NEAR(MaxDepthStep(c, 500.0, 1.0, 2.0) - far, 1.0 / 500.0 * std::tan(c.max_incidence), 1e-12);
}

TEST(WorkingResolution, FactorAndBinning) {
  EXPECT_EQ(WorkingResolutionFactor(640, 480, 307200), 1);
  EXPECT_EQ(WorkingResolutionFactor(848, 480, 307200), 1);
  EXPECT_EQ(WorkingResolutionFactor(516, 386, 307200), 1);
  EXPECT_EQ(WorkingResolutionFactor(1280, 720, 307200), 2);
  EXPECT_EQ(WorkingResolutionFactor(1920, 1080, 307200), 3);
  EXPECT_THROW(WorkingResolutionFactor(640, 480, 0), InputError);

  DepthImage image;
  image.intrinsics = Intrinsics(6, 4);
  image.depth = cv::Mat(4, 6, CV_32FC1, cv::Scalar(1.0f));
  image.depth.at<float>(0, 0) = 0.5f;  // block (0, 0): {0.5, 1, 1, 1} -> lower median 1
  image.depth.at<float>(0, 2) = 0.0f;  // block (1, 0): {0, 0, 1, 1}: half valid -> 1
  image.depth.at<float>(0, 3) = 0.0f;
  image.depth.at<float>(0, 4) = 0.0f;  // block (2, 0): {0, 0, 0, 1}: too few valid -> 0
  image.depth.at<float>(0, 5) = 0.0f;
  image.depth.at<float>(1, 4) = 0.0f;
  image.depth.at<float>(2, 0) = 0.3f;  // block (0, 1): {0.3, 0.4, 1, 1} -> 0.4, a real sample
  image.depth.at<float>(2, 1) = 0.4f;
  const DepthImage binned = BinDepthImage(image, 2);
  ASSERT_EQ(binned.depth.size(), cv::Size(3, 2));
  EXPECT_EQ(binned.depth.at<float>(0, 0), 1.0f);
  EXPECT_EQ(binned.depth.at<float>(0, 1), 1.0f);
  EXPECT_EQ(binned.depth.at<float>(0, 2), 0.0f);
  EXPECT_EQ(binned.depth.at<float>(1, 0), 0.4f);
  // Pixel centres: binned u maps to input 2u + 0.5, so a ray keeps its direction.
  EXPECT_DOUBLE_EQ(binned.intrinsics.fx, 250.0);
  EXPECT_DOUBLE_EQ(binned.intrinsics.cx, (2.5 - 0.5) / 2);
  EXPECT_EQ(binned.intrinsics.width, 3);
  const Eigen::Vector3d p_C(0.05, -0.02, 0.7);
  const Eigen::Vector2d uv_in = image.intrinsics.Project(p_C), uv_bin = binned.intrinsics.Project(p_C);
  EXPECT_NEAR(2 * uv_bin.x() + 0.5, uv_in.x(), 1e-9);
  EXPECT_NEAR(2 * uv_bin.y() + 0.5, uv_in.y(), 1e-9);
  // A mask bins to "any pixel set".
  cv::Mat mask(4, 6, CV_8UC1, cv::Scalar(0));
  mask.at<uchar>(3, 5) = 1;
  const cv::Mat m = BinMask(mask, 2);
  EXPECT_EQ(m.at<uchar>(1, 2), 255);
  EXPECT_EQ(cv::countNonZero(m), 1);
}

// A large frame is analysed at the working resolution, its grasps' pixels given in its own; a
// principal point at the border, which binning would push out of the image, keeps the frame's
// own resolution.
TEST(WorkingResolution, ALargeFramePlansAtTheWorkingResolution) {
  const CameraIntrinsics big = DefaultSyntheticIntrinsics().Scaled(1280, 960);
  const testing::SyntheticFrame frame =
      RenderFrame(MakeClutterScene(6, 0.1, 3), LookAtCamera({0.1, -0.25, 0.55}, {0, 0, 0}), big);
  const Scene scene = AnalyzeScene(frame.image, &frame.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.binning, 2);
  EXPECT_EQ(scene.cloud.width, 640);
  const PlanResult plan = Planner(PlannerConfig{}).Plan(frame.image, &frame.X_WC);
  ASSERT_EQ(plan.status, PlanStatus::kOk) << plan.message;
  EXPECT_EQ(plan.scene->binning, 2);
  // The best grasp's centre projects to its input_pixel in the 1280 x 960 image.
  const Eigen::Vector2d px = big.Project(plan.grasp->X_CG.translation());
  EXPECT_LT((px - plan.grasp->input_pixel).norm(), 1e-6);
  DepthImage corner = frame.image;
  corner.intrinsics.cx = 0.2;
  EXPECT_EQ(AnalyzeScene(corner, &frame.X_WC, SceneConfig{}).binning, 1);
}

// Flying pixels as real sensors make them, on a synthetic clutter frame: a random blend of the
// two sides at half of the pixels beside a depth discontinuity, small floating blobs 5 to 30 cm
// in front of the surface, isolated outliers.
cv::Mat WithSensorArtefacts(const cv::Mat& clean, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  cv::Mat depth = clean.clone();
  for (int v = 1; v + 1 < clean.rows; ++v) {
    for (int u = 1; u + 1 < clean.cols; ++u) {
      const float z = clean.at<float>(v, u);
      const float far = std::max({clean.at<float>(v, u - 1), clean.at<float>(v, u + 1),
                                  clean.at<float>(v - 1, u), clean.at<float>(v + 1, u)});
      if (z > 0.0f && far - z > 0.02f && unit(rng) < 0.5f) {
        const float a = unit(rng);
        depth.at<float>(v, u) = a * z + (1.0f - a) * far;
      }
    }
  }
  std::uniform_int_distribution<int> col(5, clean.cols - 10), row(5, clean.rows - 10), side(2, 5);
  for (int blob = 0; blob < 30; ++blob) {
    const int u = col(rng), v = row(rng), w = side(rng), h = side(rng);
    const float in_front = 0.05f + 0.25f * unit(rng);
    for (int dv = 0; dv < h; ++dv) {
      for (int du = 0; du < w; ++du) depth.at<float>(v + dv, u + du) = clean.at<float>(v, u) - in_front;
    }
  }
  for (int k = 0; k < 600; ++k) {
    const int u = col(rng), v = row(rng);
    depth.at<float>(v, u) = clean.at<float>(v, u) * (0.4f + 0.5f * unit(rng));
  }
  return depth;
}

// The largest distance [m] by which any returned grasp centre (grasps and alternatives) lies
// in front of the clean frame's surface around its pixel (DistanceInFrontOfSurface, 1 cm).
double WorstInFront(const PlanResult& plan, const Scene& clean) {
  double worst = -1.0;
  auto consider = [&](const Grasp6& g) {
    const double d = DistanceInFrontOfSurface(clean, g.X_CG.translation(), 0.01);
    if (std::isfinite(d)) worst = std::max(worst, d);
  };
  for (const Grasp6& g : plan.grasps) consider(g);
  for (const AlternativeGrasp& a : plan.alternatives) consider(a.grasp);
  return worst;
}

TEST(DepthFilter, FlyingPixelsGiveNoGraspInFreeSpace) {
  const Planner planner{PlannerConfig{}};
  int plans = 0, filtered = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("scene " + std::to_string(seed));
    const testing::SyntheticFrame frame =
        RenderFrame(MakeClutterScene(8, 0.12, seed), LookAtCamera({0.1, -0.25, 0.55}, {0, 0, 0}));
    const Scene clean = AnalyzeScene(frame.image, &frame.X_WC, SceneConfig{});
    ASSERT_EQ(clean.status, SceneStatus::kOk) << clean.message;
    DepthImage noisy = frame.image;
    noisy.depth = WithSensorArtefacts(frame.image.depth, seed);
    const PlanResult plan = planner.Plan(noisy, &frame.X_WC);
    ASSERT_EQ(plan.status, PlanStatus::kOk) << plan.message;
    ASSERT_TRUE(plan.scene.has_value());
    filtered += plan.scene->filtered.mixed_pixels + plan.scene->filtered.speckle_pixels;
    std::cout << "scene " << seed << ": worst grasp " << WorstInFront(plan, clean)
              << " m in front of the surface\n";
    EXPECT_LE(WorstInFront(plan, clean), 0.03);
    ++plans;
  }
  EXPECT_EQ(plans, 4);
  EXPECT_GT(filtered, 4 * 1000) << "the filter dropped the injected pixels";
}

// Without the filter and the object stages the same frames do plan grasps in free space
// (the check above can fail).
TEST(DepthFilter, WithoutTheFilterFlyingPixelsBecomeGrasps) {
  PlannerConfig config;
  config.scene.filter.mixed_pixels = false;
  config.scene.filter.min_speckle_pixels = 0;
  config.scene.table.min_cluster_points = 1;
  const Planner planner(config);
  int floating = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const testing::SyntheticFrame frame =
        RenderFrame(MakeClutterScene(8, 0.12, seed), LookAtCamera({0.1, -0.25, 0.55}, {0, 0, 0}));
    const Scene clean = AnalyzeScene(frame.image, &frame.X_WC, SceneConfig{});
    DepthImage noisy = frame.image;
    noisy.depth = WithSensorArtefacts(frame.image.depth, seed);
    const PlanResult plan = planner.Plan(noisy, &frame.X_WC);
    std::cout << "unfiltered scene " << seed << ": worst grasp " << WorstInFront(plan, clean)
              << " m in front of the surface\n";
    floating += WorstInFront(plan, clean) > 0.03;
  }
  EXPECT_GE(floating, 3);
}

TEST(DepthFilter, DistanceInFrontOfSurfaceMeasuresFreeSpace) {
  const testing::SyntheticFrame frame =
      RenderFrame(SyntheticScene{{testing::MakeBox({0.06, 0.08, 0.05})}}, StraightDownCamera(0.7));
  const Scene scene = AnalyzeScene(frame.image, &frame.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk);
  // The box top is 0.65 m from the camera: a point 10 cm above it floats 10 cm in front.
  EXPECT_NEAR(DistanceInFrontOfSurface(scene, {0.0, 0.0, 0.55}, 0.01), 0.10, 1e-3);
  // Inside the box: behind the surface.
  EXPECT_LT(DistanceInFrontOfSurface(scene, {0.0, 0.0, 0.67}, 0.01), 0.0);
  // Beside the box, 2 cm above the table: within 1 cm the nearest surface is the table.
  EXPECT_NEAR(DistanceInFrontOfSurface(scene, {0.15, 0.0, 0.68}, 0.01), 0.02, 1e-3);
  EXPECT_TRUE(std::isnan(DistanceInFrontOfSurface(scene, {0.0, 0.0, -0.1}, 0.01)));
  EXPECT_TRUE(std::isnan(DistanceInFrontOfSurface(scene, {5.0, 0.0, 0.5}, 0.01)));
}

}  // namespace
}  // namespace gads
