#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "gads/core/camera.h"
#include "gads/core/check.h"
#include "gads/core/depth_image.h"
#include "gads/core/direction.h"
#include "gads/core/pose.h"

namespace gads {
namespace {

CameraIntrinsics Valid() {
  CameraIntrinsics k;
  k.fx = 500;
  k.fy = 510;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return k;
}

TEST(CameraIntrinsics, ValidatesEveryField) {
  std::string error;
  EXPECT_TRUE(Valid().IsValid(&error));
  auto expect_invalid = [](CameraIntrinsics k, const std::string& field) {
    std::string why;
    EXPECT_FALSE(k.IsValid(&why));
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  auto k = Valid();
  k.fx = 0;
  expect_invalid(k, "fx");
  k = Valid();
  k.fy = -3;
  expect_invalid(k, "fy");
  k = Valid();
  k.fx = std::nan("");
  expect_invalid(k, "fx");
  k = Valid();
  k.cx = 640;
  expect_invalid(k, "cx");
  k = Valid();
  k.cy = -1;
  expect_invalid(k, "cy");
  k = Valid();
  k.width = 0;
  expect_invalid(k, "width");
}

TEST(CameraIntrinsics, ProjectInvertsBackproject) {
  const auto k = Valid();
  const Eigen::Vector3d p = k.Backproject(100.25, 33.5, 0.8);
  EXPECT_NEAR(p.z(), 0.8, 1e-12);
  const Eigen::Vector2d uv = k.Project(p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-9);
  EXPECT_NEAR(uv.y(), 33.5, 1e-9);
}

TEST(CameraIntrinsics, ScalingKeepsTheFieldOfView) {
  const auto k = Valid();
  const auto s = k.Scaled(256, 256);
  EXPECT_EQ(s.width, 256);
  EXPECT_EQ(s.height, 256);
  // The outer edges of the image map to the same rays.
  const Eigen::Vector3d left_edge = k.Backproject(-0.5, -0.5, 1.0);
  const Eigen::Vector3d left_edge_scaled = s.Backproject(-0.5, -0.5, 1.0);
  EXPECT_NEAR((left_edge - left_edge_scaled).norm(), 0, 1e-12);
  const Eigen::Vector3d right = k.Backproject(639.5, 479.5, 1.0);
  const Eigen::Vector3d right_scaled = s.Backproject(255.5, 255.5, 1.0);
  EXPECT_NEAR((right - right_scaled).norm(), 0, 1e-12);
}

TEST(DepthImage, SanitizeMarksInvalidDepthMissing) {
  cv::Mat d(1, 6, CV_32FC1);
  d.at<float>(0) = 0.5f;
  d.at<float>(1) = 0.0f;
  d.at<float>(2) = std::nanf("");
  d.at<float>(3) = INFINITY;
  d.at<float>(4) = 0.05f;  // below z_min
  d.at<float>(5) = 9.0f;   // above z_max
  DepthRange range;
  EXPECT_EQ(SanitizeDepth(range, &d), 1);
  EXPECT_EQ(d.at<float>(0), 0.5f);
  for (int i = 1; i < 6; ++i) EXPECT_EQ(d.at<float>(i), 0.0f) << i;
}

TEST(DepthImage, SizeMismatchIsAnError) {
  cv::Mat d(480, 641, CV_32FC1, cv::Scalar(1));
  EXPECT_THROW(CheckDepthMatchesIntrinsics(d, Valid(), "frame"), InputError);
  try {
    CheckDepthMatchesIntrinsics(d, Valid(), "frame");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("641x480"), std::string::npos) << e.what();
  }
}

TEST(DepthImage, HalfResolutionKeepsEveryOtherPixelOnTheSameRays) {
  DepthImage full;
  full.intrinsics = CameraIntrinsics{500.0, 510.0, 319.5, 239.5, 640, 480};
  full.depth.create(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) full.depth.at<float>(v, u) = 0.5f + 0.001f * u + 0.0001f * v;
  }
  const DepthImage half = HalfResolution(full);
  ASSERT_EQ(half.depth.cols, 320);
  ASSERT_EQ(half.depth.rows, 240);
  EXPECT_EQ(half.intrinsics.width, 320);
  EXPECT_EQ(half.intrinsics.height, 240);
  std::string error;
  EXPECT_TRUE(half.intrinsics.IsValid(&error)) << error;
  for (int v : {0, 17, 239}) {
    for (int u : {0, 101, 319}) {
      const float z = half.depth.at<float>(v, u);
      EXPECT_EQ(z, full.depth.at<float>(2 * v, 2 * u));
      // The same 3-D point as the full image's pixel (2u, 2v).
      const Eigen::Vector3d a = half.intrinsics.Backproject(u, v, z);
      const Eigen::Vector3d b = full.intrinsics.Backproject(2 * u, 2 * v, z);
      EXPECT_LT((a - b).norm(), 1e-12) << u << "," << v;
    }
  }
  // Odd sizes keep the last row and column.
  DepthImage odd;
  odd.intrinsics = CameraIntrinsics{10.0, 10.0, 2.0, 1.0, 5, 3};
  odd.depth = cv::Mat(3, 5, CV_32FC1, cv::Scalar(1.0f));
  const DepthImage h = HalfResolution(odd);
  EXPECT_EQ(h.depth.cols, 3);
  EXPECT_EQ(h.depth.rows, 2);
  EXPECT_EQ(h.intrinsics.width, 3);
  // A depth that does not match its intrinsics is an input error.
  odd.intrinsics.width = 6;
  EXPECT_THROW(HalfResolution(odd), InputError);
}

TEST(Direction, UnitVectorRoundTripAndWrap) {
  for (double theta : {0.0, 0.3, 3.0, 6.2}) {
    for (double phi : {0.05, 0.4, 1.2}) {
      const auto v = UnitVectorToDirection(DirectionToUnitVector({theta, phi}));
      EXPECT_NEAR(v.theta, theta, 1e-9);
      EXPECT_NEAR(v.phi, phi, 1e-9);
      const auto w = DiskToDirection(DirectionToDisk({theta, phi}));
      EXPECT_NEAR(w.theta, theta, 1e-9);
      EXPECT_NEAR(w.phi, phi, 1e-9);
    }
  }
  EXPECT_NEAR(WrapTwoPi(-0.1), 2 * M_PI - 0.1, 1e-12);
  EXPECT_NEAR(WrapTwoPi(2 * M_PI + 0.2), 0.2, 1e-12);
  EXPECT_EQ(UnitVectorToDirection(Eigen::Vector3d::UnitZ()).theta, 0.0);
  // Disk coordinates are continuous across the seam.
  const Eigen::Vector2d a = DirectionToDisk({0.001, 0.3});
  const Eigen::Vector2d b = DirectionToDisk({2 * M_PI - 0.001, 0.3});
  EXPECT_LT((a - b).norm(), 0.001);
}

TEST(Pose, MakePoseIsRigid) {
  const Pose X = MakePose({1, 2, 3}, Eigen::Quaterniond(0.9, 0.1, 0.3, -0.2));
  EXPECT_TRUE(IsRigid(X));
  Pose bad = X;
  bad.linear()(0, 0) += 0.1;
  EXPECT_FALSE(IsRigid(bad));
}

}  // namespace
}  // namespace gads
