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
#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "gads/yaml/config_yaml.h"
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
    // (The table's surface takes the gentle rim of a flat object within a few millimetres of
    // the table: single_object depth_6 keeps 49 %.)
    EXPECT_GE(covered, 0.45 * seg_pixels) << covered << " of " << seg_pixels;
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

    // The raised strip along the table's far edge (the top rows of the image; it rises
    // smoothly to 2 cm above the fitted plane) is the table's surface, not an object: no object
    // point away from the dataset's objects in rows 3 to 59 (the slope of the first three rows
    // is not measured: TableConfig::surface_slope).
    int far_edge = 0;
    for (int v = 3; v < 60; ++v) {
      for (int u = 0; u < seg.cols; ++u) {
        far_edge += scene.object_mask.at<uchar>(v, u) != 0 && seg_grown.at<uchar>(v, u) == 0;
      }
    }
    EXPECT_LT(far_edge, 0.01 * 57 * seg.cols) << far_edge << " object points along the far edge";
    EXPECT_GT(scene.excluded.table_surface, 0);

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

// Plans every shared frame and counts, per config: frames whose best grasp lies on a dataset
// object (its input pixel inside the segmentation grown by 5 px, 7 mm there: the centre
// between the jaws of a grasp at an object's edge may lie just off it) and the largest distance by
// which any of the top 5 grasp centres lies in front of the observed surface around its pixel
// (DistanceInFrontOfSurface within 1 cm).
struct RealPlanCounts {
  int frames = 0, planned = 0, best_on_object = 0;
  double worst_in_front = -1.0;
  std::string off_object;  // the frames whose best grasp is elsewhere, with its pixel
};

RealPlanCounts PlanEveryFrame(const std::vector<RealFrame>& frames, const PlannerConfig& config) {
  const Planner planner(config);
  RealPlanCounts counts;
  for (const RealFrame& f : frames) {
    const PlanResult r = planner.Plan(f.image, &f.X_WC);
    ++counts.frames;
    if (r.status != PlanStatus::kOk) {
      counts.off_object += " " + f.name + " (" + ToString(r.status) + ")";
      continue;
    }
    ++counts.planned;
    cv::Mat seg;
    cv::dilate(f.segmask > 0, seg, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11)));
    const Eigen::Vector2d px = r.grasp->input_pixel;
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    if (u >= 0 && v >= 0 && u < seg.cols && v < seg.rows && seg.at<uchar>(v, u) != 0) {
      ++counts.best_on_object;
    } else {
      counts.off_object += " " + f.name + " (" + std::to_string(u) + ", " + std::to_string(v) + ")";
    }
    const Scene scene = AnalyzeScene(f.image, &f.X_WC, config.scene);
    for (const Grasp6& g : r.grasps) {
      const double d = DistanceInFrontOfSurface(scene, g.X_CG.translation(), 0.01);
      if (std::isfinite(d)) counts.worst_in_front = std::max(counts.worst_in_front, d);
    }
  }
  return counts;
}

// With the robot's fingers in a self mask (deploy/primesense.yaml; no workspace box) every
// frame's best grasp is on a dataset object, and no grasp of the top 5 floats in front of the
// surface.
// The default config has no self mask: the fingers are objects, and the counts are printed.
TEST(RealDataTest, BestGraspsLieOnTheObjectsAndNoneInFreeSpace) {
  GADS_REQUIRE_REAL_DATA(dir);
  const std::vector<RealFrame> frames = LoadFrames(dir);
  ASSERT_GE(frames.size(), 10u);
  const PlannerConfig self_mask =
      yaml::ReadPlannerConfigFile(std::string(GADS_SOURCE_DIR) + "/deploy/primesense.yaml");
  ASSERT_FALSE(self_mask.scene.table.workspace.has_value());
  const RealPlanCounts masked = PlanEveryFrame(frames, self_mask);
  std::cout << "self mask: best grasp on an object in " << masked.best_on_object << " of " << masked.frames
            << " frames; worst top-5 grasp " << masked.worst_in_front << " m in front of the surface;"
            << masked.off_object << "\n";
  // (single_object depth_5, a flat object 2 cm tall, may plan no_grasp: its best quality is
  // just under min_quality.)
  EXPECT_GE(masked.planned, masked.frames - 1);
  EXPECT_EQ(masked.best_on_object, masked.planned);
  EXPECT_LE(masked.worst_in_front, 0.03);
  const RealPlanCounts plain = PlanEveryFrame(frames, PlannerConfig{});
  std::cout << "default config: best grasp on an object in " << plain.best_on_object << " of " << plain.frames
            << " frames; worst top-5 grasp " << plain.worst_in_front << " m in front of the surface;"
            << plain.off_object << "\n";
  EXPECT_LE(plain.worst_in_front, 0.03);
}

}  // namespace
}  // namespace gads
