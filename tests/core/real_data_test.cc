// The front end on the real PrimeSense frames in ../shared/data/real-depth
// (skipped when that folder is absent): table plane, object mask against the
// dataset's segmentation masks, seeds, and timing.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gads/core/depth_io.h"
#include "gads/core/scene.h"
#include "gads/core/seeds.h"
#include "test_util.h"

namespace gads {
namespace {

namespace fs = std::filesystem;

struct RealFrame {
  std::string name;     // e.g. "clutter-primesense/depth_0"
  DepthImage image;
  Pose X_WC;            // from primesense.tf
  cv::Mat segmask;      // CV_8UC1, nonzero on the objects
};

std::vector<RealFrame> LoadFrames(const std::string& root) {
  std::vector<RealFrame> frames;
  for (const char* set : {"clutter-primesense", "single_object-primesense"}) {
    const fs::path dir = fs::path(root) / set;
    if (!fs::is_directory(dir)) continue;
    const CameraIntrinsics k = ReadIntrinsics((dir / "primesense.intr").string());
    const Pose X_WC = ReadPose((dir / "primesense.tf").string());
    for (int i = 0;; ++i) {
      const fs::path depth = dir / ("depth_" + std::to_string(i) + ".npy");
      const fs::path mask = dir / ("segmask_" + std::to_string(i) + ".png");
      if (!fs::exists(depth)) break;
      RealFrame f;
      f.name = std::string(set) + "/depth_" + std::to_string(i);
      f.image.depth = ReadDepthMap(depth.string(), DepthReadOptions{});
      f.image.intrinsics = k;
      f.X_WC = X_WC;
      f.segmask = cv::imread(mask.string(), cv::IMREAD_GRAYSCALE);
      frames.push_back(std::move(f));
    }
  }
  return frames;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(RealDataTest, TableAndObjectsOnEveryFrame) {
  GADS_REQUIRE_REAL_DATA(dir);
  const std::vector<RealFrame> frames = LoadFrames(dir);
  ASSERT_GE(frames.size(), 10u) << "expected the clutter and single-object frames in " << dir;
  double coverage_sum = 0;
  for (const RealFrame& f : frames) {
    SCOPED_TRACE(f.name);
    ASSERT_EQ(f.image.depth.size(), cv::Size(640, 480));
    ASSERT_FALSE(f.segmask.empty());
    ASSERT_EQ(f.segmask.size(), f.image.depth.size());
    const Scene scene = AnalyzeScene(f.image, &f.X_WC, {});
    ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;

    // The table faces the camera, roughly against the optical axis (the
    // camera is tilted ~13 degrees), and the given pose puts it level.
    const Eigen::Vector3d n_C = scene.plane_C.head<3>();
    EXPECT_LT(AngleBetween(n_C, -Eigen::Vector3d::UnitZ()), 0.5);
    EXPECT_LT(AngleBetween(f.X_WC.linear() * n_C, Eigen::Vector3d::UnitZ()), 0.05);
    EXPECT_GT(scene.plane_C[3], 0.5);  // camera ~0.7 m above the table
    EXPECT_LT(scene.plane_C[3], 0.9);
    EXPECT_GT(scene.table_inliers, scene.valid_points / 2);

    // Our objects cover the dataset's objects: all of their pixels that
    // rise clearly above the object margin, and most of all their pixels
    // (thin parts such as a brush handle lie within the 5 mm margin).
    const cv::Mat seg = f.segmask > 0;
    const int seg_pixels = cv::countNonZero(seg);
    ASSERT_GT(seg_pixels, 500);
    const int covered = cv::countNonZero(seg & scene.object_mask);
    EXPECT_GE(covered, 0.5 * seg_pixels) << covered << " of " << seg_pixels;
    coverage_sum += static_cast<double>(covered) / seg_pixels;
    int high = 0, high_covered = 0;
    for (size_t i = 0; i < seg.total(); ++i) {
      if (!seg.data[i]) continue;
      if (scene.HeightAboveTable(scene.cloud.points_C[i].cast<double>()) < 0.008) continue;
      ++high;
      high_covered += scene.object_mask.data[i] != 0;
    }
    ASSERT_GT(high, 500);
    EXPECT_GE(high_covered, 0.98 * high) << high_covered << " of " << high;

    // The mask's blobs that overlap a dataset object do not spill onto the
    // table: they lie inside the segmentation grown by 5 px. (Other blobs
    // are things that truly rise above the table but are no dataset
    // object: the gripper fingers at the bottom of the image and a raised
    // strip along the table's far edge.)
    cv::Mat labels;
    const int num_labels = cv::connectedComponents(scene.object_mask, labels, 8, CV_32S);
    std::vector<char> on_object(num_labels, 0);
    for (size_t i = 0; i < seg.total(); ++i) {
      if (seg.data[i]) on_object[labels.at<int>(static_cast<int>(i))] = 1;
    }
    cv::Mat seg_grown;
    cv::dilate(seg, seg_grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11)));
    int ours = 0, inside = 0;
    for (size_t i = 0; i < seg.total(); ++i) {
      const int label = labels.at<int>(static_cast<int>(i));
      if (label == 0 || !on_object[label]) continue;
      ++ours;
      inside += seg_grown.data[i] != 0;
    }
    EXPECT_GE(inside, 0.97 * ours) << inside << " of " << ours;

    // Seeds come back and obey phi_max.
    const SmoothedNormalsConfig config;
    const auto seeds = SampleSmoothedNormals(scene, config, 1);
    EXPECT_EQ(static_cast<int>(seeds.size()), config.m);
    for (const auto& s : seeds) EXPECT_LE(s.direction.phi, config.phi_max);
    const auto bins = NormalHistogramSeeds(scene, NormalHistogramConfig{});
    EXPECT_FALSE(bins.empty());
  }
  EXPECT_GE(coverage_sum / frames.size(), 0.8) << "mean share of segmask pixels in our mask";
}

}  // namespace
}  // namespace gads
