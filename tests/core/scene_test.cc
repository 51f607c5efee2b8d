// Tests of the perception front end (core/src/scene.cc): organized cloud,
// RANSAC table plane and frame T, object mask, normals, statuses.

#include "gads/core/scene.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::MakeSphere;
using testing::RenderFrame;
using testing::SyntheticFrame;

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Scene Analyze(const SyntheticFrame& frame, const SceneConfig& config = {}) {
  return AnalyzeScene(frame.image, &frame.X_WC, config);
}

// 255 where the truth says "object".
cv::Mat TruthMask(const SyntheticFrame& frame, int id = -1) {
  cv::Mat mask(frame.object_id.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      const int v = frame.object_id.at<uint16_t>(r, c);
      if (id < 0 ? v > 0 : v == id) mask.at<uint8_t>(r, c) = 255;
    }
  }
  return mask;
}

struct Overlap {
  int intersection = 0;
  int union_ = 0;
  int a = 0;
  int b = 0;
  double IoU() const { return union_ > 0 ? static_cast<double>(intersection) / union_ : 0; }
};

Overlap Compare(const cv::Mat& a, const cv::Mat& b) {
  Overlap o;
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) {
      const bool x = a.at<uint8_t>(r, c) != 0;
      const bool y = b.at<uint8_t>(r, c) != 0;
      o.a += x;
      o.b += y;
      o.intersection += x && y;
      o.union_ += x || y;
    }
  }
  return o;
}

// Binary erosion with a (2 k + 1)^2 square, so that tests can look at the
// interior of a truth region.
cv::Mat Erode(const cv::Mat& mask, int k) {
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int r = k; r < mask.rows - k; ++r) {
    for (int c = k; c < mask.cols - k; ++c) {
      bool all = true;
      for (int dr = -k; dr <= k && all; ++dr) {
        for (int dc = -k; dc <= k && all; ++dc) all = mask.at<uint8_t>(r + dr, c + dc) != 0;
      }
      if (all) out.at<uint8_t>(r, c) = 255;
    }
  }
  return out;
}

cv::Mat Dilate(const cv::Mat& mask, int k) {
  cv::Mat inverted = 255 - mask;
  return 255 - Erode(inverted, k);
}

// Where the optical axis of X_WC meets the table z_W = 0.
Eigen::Vector3d OpticalAxisOnTable(const Pose& X_WC) {
  const Eigen::Vector3d p = X_WC.translation();
  const Eigen::Vector3d z = X_WC.linear().col(2);
  return p - (p.z() / z.z()) * z;
}

void ExpectTableFrame(const Scene& scene, const Pose& X_WC_truth) {
  ASSERT_NE(scene.status, SceneStatus::kNoTable) << scene.message;
  // Plane: unit normal toward the camera, d = camera height above the table.
  const Eigen::Vector3d n_C = scene.plane_C.head<3>();
  EXPECT_NEAR(n_C.norm(), 1.0, 1e-9);
  EXPECT_GT(scene.plane_C[3], 0.0);
  EXPECT_NEAR(scene.plane_C[3], X_WC_truth.translation().z(), 1e-3);
  const Eigen::Vector3d n_W = X_WC_truth.linear() * n_C;
  EXPECT_LT(AngleBetween(n_W, Eigen::Vector3d::UnitZ()), 0.005);

  // T: orthonormal, right-handed, z_T = plane normal, origin on the optical
  // axis and on the plane, x_T = camera x projected onto the plane.
  EXPECT_TRUE(IsRigid(scene.X_CT, 1e-9));
  const Eigen::Matrix3d R_CT = scene.X_CT.linear();
  const Eigen::Vector3d origin_C = scene.X_CT.translation();
  EXPECT_LT((R_CT.col(2) - n_C).norm(), 1e-9);
  EXPECT_NEAR(origin_C.x(), 0.0, 1e-9);
  EXPECT_NEAR(origin_C.y(), 0.0, 1e-9);
  EXPECT_GT(origin_C.z(), 0.0);
  EXPECT_NEAR(scene.HeightAboveTable(origin_C), 0.0, 1e-9);
  EXPECT_GT(R_CT.col(2).dot(-origin_C), 0.0) << "z_T must point toward the camera";
  Eigen::Vector3d x_proj = Eigen::Vector3d::UnitX() - n_C.x() * n_C;
  EXPECT_LT((R_CT.col(0) - x_proj.normalized()).norm(), 1e-9);
  // Against the truth: the origin is where the optical axis meets z_W = 0.
  const Eigen::Vector3d origin_W = X_WC_truth * origin_C;
  EXPECT_LT((origin_W - OpticalAxisOnTable(X_WC_truth)).norm(), 3e-3);
  // With a world pose, X_WT puts z_T along z_W.
  EXPECT_LT(AngleBetween(scene.X_WT().linear().col(2), Eigen::Vector3d::UnitZ()), 0.005);
}

// ----------------------------------------------------------------- configs

TEST(SceneConfigTest, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(SceneConfig{}.IsValid(&error)) << error;
  EXPECT_TRUE(TableConfig{}.IsValid(&error)) << error;
  EXPECT_TRUE(NormalConfig{}.IsValid(&error)) << error;
}

TEST(SceneConfigTest, InvalidFieldsAreNamed) {
  struct Case {
    std::function<void(SceneConfig*)> mutate;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](SceneConfig* c) { c->range.z_max = 0.0; }, "range.z_max"},
      {[](SceneConfig* c) { c->table.ransac_distance = 0.0; }, "table.ransac_distance"},
      {[](SceneConfig* c) { c->table.ransac_distance = NAN; }, "table.ransac_distance"},
      {[](SceneConfig* c) { c->table.ransac_iterations = 0; }, "table.ransac_iterations"},
      {[](SceneConfig* c) { c->table.min_table_fraction = 0.0; }, "table.min_table_fraction"},
      {[](SceneConfig* c) { c->table.min_table_fraction = 1.5; }, "table.min_table_fraction"},
      {[](SceneConfig* c) { c->table.max_table_tilt = M_PI / 2; }, "table.max_table_tilt"},
      {[](SceneConfig* c) { c->table.max_table_tilt = 0.0; }, "table.max_table_tilt"},
      {[](SceneConfig* c) { c->table.object_margin = -0.001; }, "table.object_margin"},
      {[](SceneConfig* c) { c->table.max_object_height = 0.004; }, "table.max_object_height"},
      {[](SceneConfig* c) { c->table.min_object_points = 0; }, "table.min_object_points"},
      {[](SceneConfig* c) {
         c->table.workspace = WorkspaceBox{};
         c->table.workspace->max_B.x() = -2.0;
       },
       "table.workspace"},
      {[](SceneConfig* c) {
         c->table.workspace = WorkspaceBox{};
         c->table.workspace->min_B.y() = INFINITY;
       },
       "table.workspace"},
      {[](SceneConfig* c) { c->normals.max_depth_change_factor = 0.0; },
       "normals.max_depth_change_factor"},
      {[](SceneConfig* c) { c->normals.smoothing_size = -1.0; }, "normals.smoothing_size"},
  };
  for (const Case& c : cases) {
    SceneConfig config;
    c.mutate(&config);
    std::string error;
    EXPECT_FALSE(config.IsValid(&error)) << c.field;
    EXPECT_NE(error.find(c.field), std::string::npos) << "error '" << error << "' lacks " << c.field;
    EXPECT_FALSE(config.IsValid(nullptr));  // a null error pointer is allowed
  }
}

TEST(SceneStatusTest, ToString) {
  EXPECT_STREQ(ToString(SceneStatus::kOk), "ok");
  EXPECT_STREQ(ToString(SceneStatus::kNoTable), "no_table");
  EXPECT_STREQ(ToString(SceneStatus::kNoObjects), "no_objects");
}

// ------------------------------------------------------------ organized cloud

TEST(DepthToOrganizedCloudTest, BackprojectsAndMarksMissing) {
  CameraIntrinsics k;
  k.fx = 500;
  k.fy = 400;
  k.cx = 2.0;
  k.cy = 1.5;
  k.width = 5;
  k.height = 4;
  cv::Mat depth(4, 5, CV_32FC1, cv::Scalar(0.8f));
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(1, 1) = NAN;
  depth.at<float>(2, 2) = -1.0f;
  depth.at<float>(3, 4) = 1.25f;
  const OrganizedCloud cloud = DepthToOrganizedCloud(depth, k);
  ASSERT_EQ(cloud.width, 5);
  ASSERT_EQ(cloud.height, 4);
  ASSERT_EQ(cloud.points_C.size(), 20u);
  EXPECT_TRUE(std::isnan(cloud.points_C[0].z()));
  EXPECT_TRUE(std::isnan(cloud.points_C[1 * 5 + 1].x()));
  EXPECT_TRUE(std::isnan(cloud.points_C[2 * 5 + 2].y()));
  const Eigen::Vector3f p = cloud.points_C[3 * 5 + 4];
  EXPECT_NEAR(p.x(), (4 - 2.0) * 1.25 / 500, 1e-6);
  EXPECT_NEAR(p.y(), (3 - 1.5) * 1.25 / 400, 1e-6);
  EXPECT_NEAR(p.z(), 1.25, 1e-6);
  const Eigen::Vector3d q = k.Backproject(3, 0, 0.8);
  EXPECT_LT((cloud.points_C[3].cast<double>() - q).norm(), 1e-6);
}

TEST(DepthToOrganizedCloudTest, RejectsMismatchedInput) {
  const CameraIntrinsics k = DefaultSyntheticIntrinsics();
  EXPECT_THROW(DepthToOrganizedCloud(cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)), k),
               InputError);
  EXPECT_THROW(DepthToOrganizedCloud(cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(1)), k),
               InputError);
  CameraIntrinsics bad = k;
  bad.fx = -1;
  EXPECT_THROW(DepthToOrganizedCloud(cv::Mat(k.height, k.width, CV_32FC1), bad), InputError);
}

// ---------------------------------------------------------------- bad input

TEST(AnalyzeSceneTest, RejectsBadInput) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.05, 0.05, 0.05})}}, StraightDownCamera(0.7));
  SceneConfig bad_config;
  bad_config.table.ransac_iterations = 0;
  try {
    AnalyzeScene(frame.image, nullptr, bad_config);
    ADD_FAILURE() << "invalid config accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("table.ransac_iterations"), std::string::npos)
        << e.what();
  }
  DepthImage wrong_size = frame.image;
  wrong_size.depth = cv::Mat(100, 100, CV_32FC1, cv::Scalar(0.7f));
  EXPECT_THROW(AnalyzeScene(wrong_size, nullptr, {}), InputError);
  DepthImage wrong_type = frame.image;
  frame.image.depth.convertTo(wrong_type.depth, CV_64FC1);
  EXPECT_THROW(AnalyzeScene(wrong_type, nullptr, {}), InputError);
  DepthImage bad_intrinsics = frame.image;
  bad_intrinsics.intrinsics.cx = -5;
  EXPECT_THROW(AnalyzeScene(bad_intrinsics, nullptr, {}), InputError);
  Pose not_rigid = frame.X_WC;
  not_rigid.linear() *= 2.0;
  EXPECT_THROW(AnalyzeScene(frame.image, &not_rigid, {}), InputError);
}

// ----------------------------------------------------------- table and frame

TEST(AnalyzeSceneTest, StraightDownTableAndFrame) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.06, 0.08, 0.05}, 0.05, -0.03)}},
                  StraightDownCamera(0.7));
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  ExpectTableFrame(scene, frame.X_WC);
  // Straight down: n_C = -z_C and T coincides with W.
  EXPECT_LT((scene.plane_C.head<3>() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-3);
  EXPECT_LT(scene.X_WT().translation().norm(), 1e-3);
  EXPECT_LT((scene.X_WT().linear() - Eigen::Matrix3d::Identity()).norm(), 2e-3);
  EXPECT_TRUE(scene.has_world_pose);
  EXPECT_TRUE(scene.X_WC.isApprox(frame.X_WC));
  // An ideal camera: the depth filter drops at most a few one-pixel strips of box side
  // between the top and the table, no speckles.
  const int pixels = frame.image.depth.rows * frame.image.depth.cols;
  EXPECT_EQ(scene.valid_points + scene.filtered.mixed_pixels, pixels);
  EXPECT_LT(scene.filtered.mixed_pixels, pixels / 1000);
  EXPECT_EQ(scene.filtered.speckle_pixels, 0);
  EXPECT_GT(scene.table_inliers, scene.valid_points / 2);
  EXPECT_EQ(scene.intrinsics, frame.image.intrinsics);
  EXPECT_FALSE(scene.message.empty());
}

// A frame in millimetres (as a daemon client may send it) has no valid
// pixel at the default range: the no-table status says why.
TEST(AnalyzeSceneTest, MillimetreDepthGetsAUnitHint) {
  SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.06, 0.08, 0.05}, 0.05, -0.03)}},
                  StraightDownCamera(0.7));
  frame.image.depth *= 1000.0;
  const Scene scene = Analyze(frame);
  EXPECT_EQ(scene.status, SceneStatus::kNoTable);
  EXPECT_NE(scene.message.find("no table: only 0 valid depth pixels"), std::string::npos)
      << scene.message;
  EXPECT_NE(scene.message.find("depth looks like millimetres (median 7"), std::string::npos)
      << scene.message;
  EXPECT_NE(scene.message.find("set the depth scale to 0.001"), std::string::npos) << scene.message;
  // Metres that are simply out of range get no such hint.
  frame.image.depth /= 1000.0 * 10.0;  // 7 cm: nearer than z_min
  const Scene near = Analyze(frame);
  EXPECT_EQ(near.status, SceneStatus::kNoTable);
  EXPECT_EQ(near.message.find("millimetres"), std::string::npos) << near.message;
}

// A 16-bit PNG in 0.1 mm read as millimetres: every depth 10 times too far, no table, and the
// message says which scale to use.
TEST(AnalyzeSceneTest, DepthTenTimesTooFarGetsAUnitHint) {
  SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.06, 0.08, 0.05}, 0.05, -0.03)}}, StraightDownCamera(0.7));
  frame.image.depth *= 10.0;
  const Scene scene = Analyze(frame);
  EXPECT_EQ(scene.status, SceneStatus::kNoTable);
  EXPECT_NE(scene.message.find("depth looks like 0.1 mm units read as millimetres (median 7.0 'm'"),
            std::string::npos)
      << scene.message;
  EXPECT_NE(scene.message.find("multiply the depth scale (metres per depth unit) by 0.1"), std::string::npos)
      << scene.message;
}

// A camera pose whose table normal lies far from +z_W is refused, naming the likely mistake;
// a world frame that is not gravity-aligned may say so.
TEST(CheckTableUpInWorld, NamesTheQuaternionOrderTheInversePoseOrNeither) {
  const Pose X_WC = LookAtCamera({0.2, -0.3, 0.6}, {0.0, 0.0, 0.0});
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{MakeBox({0.06, 0.08, 0.05})}}, X_WC);
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk);
  const TableConfig config;
  CheckTableUpInWorld(X_WC, scene.X_CT, config);  // the right pose passes
  // The same four numbers read as [x, y, z, w].
  Eigen::Quaterniond q(X_WC.linear());
  Pose ros = X_WC;
  ros.linear() = Eigen::Quaterniond(q.x(), q.y(), q.z(), q.w()).normalized().toRotationMatrix();
  const std::string order = testing::ErrorOf([&] { CheckTableUpInWorld(ros, scene.X_CT, config); });
  EXPECT_NE(order.find("quaternion_wxyz looks like x,y,z,w (ROS order)"), std::string::npos) << order;
  EXPECT_NE(order.find("scene.table.max_world_tilt = 30.0 deg"), std::string::npos) << order;
  // X_CW given for X_WC.
  const std::string inverse =
      testing::ErrorOf([&] { CheckTableUpInWorld(X_WC.inverse(), scene.X_CT, config); });
  EXPECT_NE(inverse.find("looks like X_CW"), std::string::npos) << inverse;
  // Tilted 50 deg about the optical axis' normal plane: neither reading explains it.
  Pose tilted = X_WC;
  tilted.linear() = Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitX()).toRotationMatrix() * X_WC.linear();
  const std::string neither = testing::ErrorOf([&] { CheckTableUpInWorld(tilted, scene.X_CT, config); });
  EXPECT_NE(neither.find("world_z_up: false"), std::string::npos) << neither;
  TableConfig any_world;
  any_world.world_z_up = false;
  CheckTableUpInWorld(tilted, scene.X_CT, any_world);
  // A whole frame with the ROS-order pose is an InputError from AnalyzeScene.
  EXPECT_THROW(AnalyzeScene(frame.image, &ros, SceneConfig{}), InputError);
}

class TiltedCameraTest : public ::testing::TestWithParam<Eigen::Vector3d> {};

TEST_P(TiltedCameraTest, TableFrameAndObjectMask) {
  const Eigen::Vector3d eye = GetParam();
  const Pose X_WC = LookAtCamera(eye, Eigen::Vector3d(0.02, 0.01, 0.0));
  const SyntheticScene objects{{MakeBox({0.06, 0.08, 0.05}, 0.05, -0.03, 0.4),
                                MakeSphere(0.07, -0.08, 0.06),
                                testing::MakeUprightCylinder(0.05, 0.09, -0.05, -0.1),
                                testing::MakeLyingCylinder(0.04, 0.12, 0.1, 0.1, 1.0)}};
  const SyntheticFrame frame = RenderFrame(objects, X_WC);
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  ExpectTableFrame(scene, X_WC);

  // The object mask matches the truth except for a thin band at the bottom
  // of each object (points lower than object_margin) and its outline.
  const cv::Mat truth = TruthMask(frame);
  const Overlap o = Compare(scene.object_mask, truth);
  EXPECT_GT(o.IoU(), 0.95) << "ours " << o.a << " truth " << o.b << "; filtered: "
                           << scene.filtered.mixed_pixels << " mixed, " << scene.filtered.speckle_pixels
                           << " in speckles; excluded: " << scene.excluded.table_surface << " table surface, "
                           << scene.excluded.outside_table << " outside, " << scene.excluded.small_clusters
                           << " in small clusters";
  const Overlap outside = Compare(scene.object_mask, Dilate(truth, 1));
  EXPECT_EQ(outside.intersection, outside.a) << "object pixels away from every object";
  // object_indices and object_mask agree.
  EXPECT_EQ(static_cast<int>(scene.object_indices.size()), o.a);
  for (int i : scene.object_indices) ASSERT_EQ(scene.object_mask.data[i], 255);
  EXPECT_TRUE(std::is_sorted(scene.object_indices.begin(), scene.object_indices.end()));
}

INSTANTIATE_TEST_SUITE_P(Cameras, TiltedCameraTest,
                         ::testing::Values(Eigen::Vector3d(0.35, -0.25, 0.55),
                                           Eigen::Vector3d(-0.4, 0.1, 0.45),
                                           Eigen::Vector3d(0.0, -0.6, 0.4)));

TEST(AnalyzeSceneTest, WithoutPoseTheWorldIsTheTable) {
  const Pose X_WC = LookAtCamera({0.3, 0.2, 0.5}, {0, 0, 0});
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{MakeBox({0.05, 0.05, 0.05})}}, X_WC);
  const Scene scene = AnalyzeScene(frame.image, nullptr, {});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_FALSE(scene.has_world_pose);
  EXPECT_TRUE(scene.X_WC.isApprox(scene.X_TC(), 1e-12));
  EXPECT_TRUE(scene.X_WT().isApprox(Pose::Identity(), 1e-12));
  // The camera sits at the truth height above the table, in T.
  EXPECT_NEAR(scene.X_TC().translation().z(), 0.5, 1e-3);
}

TEST(AnalyzeSceneTest, DeterministicForSeed) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(6, 0.15, 3),
                                           LookAtCamera({0.3, -0.2, 0.6}, {0, 0, 0}));
  const Scene a = Analyze(frame);
  const Scene b = Analyze(frame);
  ASSERT_EQ(a.status, SceneStatus::kOk) << a.message;
  EXPECT_EQ(a.plane_C, b.plane_C);
  EXPECT_EQ(a.object_indices, b.object_indices);
  SceneConfig other;
  other.table.seed = 987654321;
  const Scene c = Analyze(frame, other);
  ASSERT_EQ(c.status, SceneStatus::kOk) << c.message;
  EXPECT_LT((a.plane_C - c.plane_C).norm(), 1e-4);  // another seed, same table
}

TEST(AnalyzeSceneTest, TableStagesGiveTheSameCloudAndTableWithoutObjects) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(6, 0.15, 3),
                                           LookAtCamera({0.3, -0.2, 0.6}, {0, 0, 0}));
  SceneScratch scratch;
  const Scene all = AnalyzeScene(frame.image, &frame.X_WC, {}, &scratch, SceneStages::kAll);
  const Scene table = AnalyzeScene(frame.image, &frame.X_WC, {}, &scratch, SceneStages::kTable);
  ASSERT_EQ(all.status, SceneStatus::kOk) << all.message;
  ASSERT_EQ(table.status, SceneStatus::kOk) << table.message;
  EXPECT_NE(table.message.find("objects not analysed"), std::string::npos) << table.message;
  EXPECT_EQ(table.plane_C, all.plane_C);
  EXPECT_TRUE(table.X_WT().isApprox(all.X_WT()));
  EXPECT_EQ(table.table_inliers, all.table_inliers);
  ASSERT_EQ(table.cloud.points_C.size(), all.cloud.points_C.size());
  for (std::size_t i = 0; i < all.cloud.points_C.size(); ++i) {
    const Eigen::Vector3f& a = all.cloud.points_C[i];
    const Eigen::Vector3f& b = table.cloud.points_C[i];
    ASSERT_TRUE(std::isfinite(a.z()) ? a == b : !std::isfinite(b.z())) << "pixel " << i;
  }
  EXPECT_FALSE(all.object_indices.empty());
  EXPECT_TRUE(table.object_indices.empty());
  for (const Eigen::Vector3f& n : table.normals_C) ASSERT_FALSE(std::isfinite(n.x()));
  EXPECT_EQ(table.containers, 0);

  // A frame without a table is kNoTable either way.
  DepthImage empty = frame.image;
  empty.depth = cv::Mat::zeros(empty.depth.size(), CV_32FC1);
  EXPECT_EQ(AnalyzeScene(empty, &frame.X_WC, {}, &scratch, SceneStages::kTable).status,
            SceneStatus::kNoTable);
}

// ---------------------------------------------------------------- statuses

TEST(AnalyzeSceneTest, EmptyTableIsNoObjects) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{}, LookAtCamera({0.2, -0.3, 0.6}, {0, 0, 0}));
  const Scene scene = Analyze(frame);
  EXPECT_EQ(scene.status, SceneStatus::kNoObjects) << scene.message;
  EXPECT_NE(scene.message.find("min_object_points"), std::string::npos) << scene.message;
  ExpectTableFrame(scene, frame.X_WC);
  EXPECT_TRUE(scene.object_indices.empty());
}

TEST(AnalyzeSceneTest, TooFewObjectPointsIsNoObjects) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.02, 0.02, 0.02})}}, StraightDownCamera(0.7));
  SceneConfig config;
  const Scene ok = Analyze(frame, config);
  ASSERT_EQ(ok.status, SceneStatus::kOk) << ok.message;
  config.table.min_object_points = static_cast<int>(ok.object_indices.size()) + 1;
  const Scene none = Analyze(frame, config);
  EXPECT_EQ(none.status, SceneStatus::kNoObjects) << none.message;
}

TEST(AnalyzeSceneTest, AllZeroDepthIsNoTable) {
  DepthImage image;
  image.intrinsics = DefaultSyntheticIntrinsics();
  image.depth = cv::Mat::zeros(image.intrinsics.height, image.intrinsics.width, CV_32FC1);
  const Scene scene = AnalyzeScene(image, nullptr, {});
  EXPECT_EQ(scene.status, SceneStatus::kNoTable);
  EXPECT_EQ(scene.valid_points, 0);
  EXPECT_FALSE(scene.message.empty());
  EXPECT_EQ(scene.object_mask.rows, image.intrinsics.height);
}

TEST(AnalyzeSceneTest, GarbageDepthIsNoTable) {
  DepthImage image;
  image.intrinsics = DefaultSyntheticIntrinsics();
  image.depth = cv::Mat(image.intrinsics.height, image.intrinsics.width, CV_32FC1);
  cv::RNG rng(42);
  rng.fill(image.depth, cv::RNG::UNIFORM, 0.3, 3.0);
  // NaN, inf and negative values are missing, not a crash.
  image.depth.at<float>(0, 0) = NAN;
  image.depth.at<float>(0, 1) = INFINITY;
  image.depth.at<float>(0, 2) = -1.0f;
  // The depth filter takes uniform noise for speckles, every pixel of it, and says so.
  const Scene scene = AnalyzeScene(image, nullptr, {});
  EXPECT_EQ(scene.status, SceneStatus::kNoTable) << scene.message;
  EXPECT_EQ(scene.valid_points, 0);
  EXPECT_EQ(scene.filtered.mixed_pixels + scene.filtered.speckle_pixels,
            image.intrinsics.width * image.intrinsics.height - 3);
  EXPECT_NE(scene.message.find("the depth filter dropped"), std::string::npos) << scene.message;
  // Without the filter, RANSAC finds no plane big enough.
  SceneConfig unfiltered;
  unfiltered.filter.mixed_pixels = false;
  unfiltered.filter.min_speckle_pixels = 0;
  const Scene raw = AnalyzeScene(image, nullptr, unfiltered);
  EXPECT_EQ(raw.status, SceneStatus::kNoTable) << raw.message;
  EXPECT_NE(raw.message.find("min_table_fraction"), std::string::npos) << raw.message;
  EXPECT_EQ(raw.valid_points, image.intrinsics.width * image.intrinsics.height - 3);
}

TEST(AnalyzeSceneTest, GrazingPlaneIsNoTable) {
  // Almost horizontal optical axis: the only plane is tilted ~87 degrees
  // from it, beyond max_table_tilt (1.4 rad).
  const Pose X_WC = LookAtCamera({0, 0, 0.05}, {1.0, 0, 0});
  const SyntheticFrame frame = RenderFrame(SyntheticScene{}, X_WC);
  const Scene scene = Analyze(frame);
  EXPECT_EQ(scene.status, SceneStatus::kNoTable) << scene.message;
  EXPECT_NE(scene.message.find("max_table_tilt"), std::string::npos) << scene.message;
}

TEST(AnalyzeSceneTest, CurvedObjectsWithoutTableIsNoTable) {
  // A frame filled with large spheres at different heights and no table:
  // no plane holds min_table_fraction of the points (the best plane, tangent
  // to several spheres, holds ~9 %; the threshold is raised to 20 % so that
  // the test does not hinge on the exact RANSAC draw).
  SyntheticScene scene;
  scene.table_half_extent = 1e-4;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> lift(0.0, 0.25);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 4; ++j) {
      SyntheticObject s = MakeSphere(0.2, -0.42 + 0.21 * i, -0.315 + 0.21 * j);
      s.X_WO.translation().z() += lift(rng);
      scene.objects.push_back(s);
    }
  }
  const SyntheticFrame frame = RenderFrame(scene, StraightDownCamera(1.0));
  SceneConfig config;
  config.table.min_table_fraction = 0.2;
  const Scene result = Analyze(frame, config);
  EXPECT_EQ(result.status, SceneStatus::kNoTable) << result.message;
  EXPECT_NE(result.message.find("min_table_fraction"), std::string::npos) << result.message;
  EXPECT_GT(result.valid_points, static_cast<int>(frame.image.depth.total()) / 2);
}

TEST(AnalyzeSceneTest, LargeBoxTopIsNotTheTable) {
  // The box top covers more of the image than the table around it.
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.55, 0.45, 0.12})}}, StraightDownCamera(0.7));
  const cv::Mat truth = TruthMask(frame);
  ASSERT_GT(cv::countNonZero(truth), static_cast<int>(truth.total()) / 2);
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  ExpectTableFrame(scene, frame.X_WC);
  EXPECT_GT(Compare(scene.object_mask, truth).IoU(), 0.97);
}

TEST(AnalyzeSceneTest, WorkspaceBoxExcludesOutsideObjects) {
  const SyntheticFrame frame = RenderFrame(
      SyntheticScene{{MakeBox({0.06, 0.06, 0.05}, -0.15, 0.0), MakeBox({0.06, 0.06, 0.05}, 0.15, 0.0)}},
      StraightDownCamera(0.7));
  SceneConfig config;
  config.table.workspace = WorkspaceBox{WorkspaceFrame::kTable, {0.0, -0.3, -0.05}, {0.3, 0.3, 0.5}};
  const Scene scene = Analyze(frame, config);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_GT(Compare(scene.object_mask, TruthMask(frame, 2)).IoU(), 0.95);
  EXPECT_EQ(Compare(scene.object_mask, TruthMask(frame, 1)).intersection, 0);
  // Without the box both objects are found.
  const Scene all = Analyze(frame);
  EXPECT_GT(Compare(all.object_mask, TruthMask(frame)).IoU(), 0.95);
}

// A box in the world frame stays on the same object from any camera; the
// same numbers in the table frame move with the camera's T (origin where
// the optical axis meets the table).
TEST(AnalyzeSceneTest, WorkspaceBoxInTheWorldFrameIsFixedAcrossCameras) {
  const SyntheticScene world{{MakeBox({0.06, 0.06, 0.05}, -0.15, 0.0), MakeBox({0.06, 0.06, 0.05}, 0.15, 0.0)}};
  const SyntheticFrame overview = RenderFrame(world, StraightDownCamera(0.7));
  // Straight down from 0.3 m along +x_W: T's origin (and x_T = x_W) lies there.
  Pose X_WC_aside = StraightDownCamera(0.7);
  X_WC_aside.translation().x() += 0.3;
  const SyntheticFrame aside = RenderFrame(world, X_WC_aside);
  SceneConfig config;
  config.table.workspace = WorkspaceBox{WorkspaceFrame::kWorld, {0.0, -0.3, -0.05}, {0.3, 0.3, 0.5}};
  for (const SyntheticFrame* frame : {&overview, &aside}) {
    const Scene scene = Analyze(*frame, config);
    ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
    EXPECT_GT(Compare(scene.object_mask, TruthMask(*frame, 2)).IoU(), 0.9);
    EXPECT_EQ(Compare(scene.object_mask, TruthMask(*frame, 1)).intersection, 0);
  }
  // The same box in T: from the second camera it lies 0.3 m further along
  // x_W, past both objects.
  config.table.workspace->frame = WorkspaceFrame::kTable;
  EXPECT_EQ(Analyze(aside, config).status, SceneStatus::kNoObjects);
  // Frame names parse and print.
  EXPECT_EQ(ParseWorkspaceFrame("world"), WorkspaceFrame::kWorld);
  EXPECT_STREQ(ToString(WorkspaceFrame::kTable), "table");
  EXPECT_THROW(ParseWorkspaceFrame("camera"), InputError);
}

TEST(AnalyzeSceneTest, HeightLimitsAndDepthRange) {
  const SyntheticFrame frame = RenderFrame(
      SyntheticScene{{MakeBox({0.06, 0.06, 0.3}, -0.12, 0.0), MakeBox({0.06, 0.06, 0.04}, 0.12, 0.0)}},
      StraightDownCamera(0.7));
  SceneConfig config;
  config.table.max_object_height = 0.2;  // the tall box's top is ignored
  const Scene scene = Analyze(frame, config);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  for (int i : scene.object_indices) {
    const double h = scene.HeightAboveTable(scene.cloud.points_C[i].cast<double>());
    ASSERT_GT(h, config.table.object_margin);
    ASSERT_LT(h, 0.2);
  }
  // The tall box's top face: its pixels at depth 0.7 - 0.3.
  cv::Mat tall_top(frame.object_id.size(), CV_8UC1, cv::Scalar(0));
  for (size_t i = 0; i < tall_top.total(); ++i) {
    if (std::abs(frame.image.depth.at<float>(static_cast<int>(i)) - 0.4f) < 1e-3f) {
      tall_top.data[i] = 255;
    }
  }
  ASSERT_GT(cv::countNonZero(tall_top), 1000);
  EXPECT_EQ(Compare(scene.object_mask, tall_top).intersection, 0);
  // Depths beyond z_max are missing.
  config = SceneConfig{};
  config.range.z_max = 0.5;  // only the tall box top (z = 0.4) is nearer
  const Scene cut = Analyze(frame, config);
  EXPECT_LT(cut.valid_points, static_cast<int>(frame.image.depth.total()) / 10);
  EXPECT_NE(cut.status, SceneStatus::kOk) << cut.message;
  const cv::Mat far = cut.depth > 0.5;
  EXPECT_EQ(cv::countNonZero(far), 0);
}

// ------------------------------------------------------------------ normals

TEST(NormalsTest, BoxTopAlongTableNormalAndAllTowardCamera) {
  const SyntheticFrame frame = RenderFrame(
      SyntheticScene{{MakeBox({0.12, 0.1, 0.06}, 0.03, 0.02, 0.3)}},
      LookAtCamera({0.25, -0.2, 0.6}, {0, 0, 0}));
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  ASSERT_EQ(scene.normals_C.size(), scene.cloud.points_C.size());
  const Eigen::Matrix3d R_TC = scene.X_TC().linear();
  // Top-face interior: pixels of the box whose height is the box height,
  // away from the face border by more than the smoothing window.
  cv::Mat top(frame.object_id.size(), CV_8UC1, cv::Scalar(0));
  for (int i : scene.object_indices) {
    if (std::abs(scene.HeightAboveTable(scene.cloud.points_C[i].cast<double>()) - 0.06) < 1e-3) {
      top.data[i] = 255;
    }
  }
  const cv::Mat interior = Erode(top, 8);
  int checked = 0, good = 0;
  for (size_t i = 0; i < interior.total(); ++i) {
    if (!interior.data[i]) continue;
    ++checked;
    const Eigen::Vector3f n = scene.normals_C[i];
    if (n.allFinite() && AngleBetween(R_TC * n.cast<double>(), Eigen::Vector3d::UnitZ()) < 0.02) {
      ++good;
    }
  }
  ASSERT_GT(checked, 500);
  EXPECT_GT(good, 0.98 * checked);
  // Every known normal is a unit vector toward the camera at an object
  // point (normals are estimated on P_O only); most object pixels have one.
  for (size_t i = 0; i < scene.normals_C.size(); ++i) {
    const Eigen::Vector3f& n = scene.normals_C[i];
    if (!n.allFinite()) continue;
    ASSERT_EQ(scene.object_mask.data[i], 255) << "normal off the object at pixel " << i;
    ASSERT_NEAR(n.norm(), 1.0f, 1e-4f);
    ASSERT_GT(n.dot(-scene.cloud.points_C[i]), 0.0f);
  }
  int object_known = 0;
  for (int i : scene.object_indices) object_known += scene.normals_C[i].allFinite();
  EXPECT_GT(object_known, 0.9 * scene.object_indices.size());
}

TEST(NormalsTest, SphereNormalsAreRadial) {
  const Eigen::Vector3d centre_W(0.05, 0.02, 0.06);
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{MakeSphere(0.12, 0.05, 0.02)}},
                                           LookAtCamera({0.2, -0.2, 0.6}, {0, 0, 0}));
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  const cv::Mat interior = Erode(TruthMask(frame, 1), 8);
  std::vector<double> errors;
  for (size_t i = 0; i < interior.total(); ++i) {
    if (!interior.data[i]) continue;
    const Eigen::Vector3f n = scene.normals_C[i];
    ASSERT_TRUE(n.allFinite()) << "pixel " << i;
    const Eigen::Vector3d p_W = frame.X_WC * scene.cloud.points_C[i].cast<double>();
    errors.push_back(AngleBetween(frame.X_WC.linear() * n.cast<double>(), p_W - centre_W));
  }
  ASSERT_GT(errors.size(), 1000u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.03);
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.1);
}

// A 640x480 clutter frame is analysed (its speed is tracked by
// tests/bench/front_end_bench.cc, not here).
TEST(AnalyzeSceneTest, ClutterFrame640x480IsAnalysed) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(10, 0.2, 7),
                                           LookAtCamera({0.25, -0.2, 0.65}, {0, 0, 0}));
  ASSERT_EQ(frame.image.depth.cols, 640);
  ASSERT_EQ(frame.image.depth.rows, 480);
  const Scene scene = Analyze(frame);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
}

}  // namespace
}  // namespace gads
