// Tests of the container test (core/src/containers.cc) on synthetic bins,
// trays and look-alikes, and of the planner's use of it: grasps go to the
// objects in a bin, never to its walls or floor.

#include "gads/core/containers.h"

#include <cmath>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "gads/core/grasp_collision.h"
#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::RenderFrame;
using testing::SyntheticFrame;

constexpr double kCameraHeight = 0.7;

// A bin of outer side `side`, walls `wall_height` tall and 1 cm thick on a
// 1 cm floor, centred at the origin: objects 1 (floor) to 5 (walls).
std::vector<SyntheticObject> Bin(double side, double wall_height) {
  const double t = 0.01;
  std::vector<SyntheticObject> bin = {MakeBox({side, side, t})};
  for (int s : {-1, 1}) {
    bin.push_back(MakeBox({t, side, wall_height}, s * (side - t) / 2, 0));
    bin.push_back(MakeBox({side - 2 * t, t, wall_height}, 0, s * (side - t) / 2));
  }
  return bin;
}

// A box of `size` standing on the bin floor (1 cm up) at (x, y).
SyntheticObject OnFloor(const Eigen::Vector3d& size, double x, double y, double lift = 0.01) {
  SyntheticObject o = MakeBox(size, x, y);
  o.X_WO.translation().z() += lift;
  return o;
}

// 255 on the pixels of objects with ids in [first, last].
cv::Mat IdMask(const SyntheticFrame& f, int first, int last) {
  cv::Mat m(f.object_id.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const int id = f.object_id.at<uint16_t>(r, c);
      if (id >= first && id <= last) m.at<uint8_t>(r, c) = 255;
    }
  return m;
}

int CountAnd(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat both;
  cv::bitwise_and(a, b, both);
  return cv::countNonZero(both);
}

SyntheticScene BinWithObjects() {
  SyntheticScene s{Bin(0.32, 0.08)};
  s.objects.push_back(OnFloor({0.05, 0.05, 0.06}, -0.06, -0.05));
  s.objects.push_back(OnFloor({0.04, 0.08, 0.04}, 0.07, 0.03));
  s.objects.push_back(OnFloor({0.05, 0.05, 0.10}, -0.04, 0.08));
  return s;
}

TEST(Containers, BinWallsAndFloorAreNotObjectPoints) {
  const SyntheticFrame f = RenderFrame(BinWithObjects(), StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.containers, 1) << scene.message;
  EXPECT_GT(scene.container_points, 0);
  EXPECT_NE(scene.message.find("container"), std::string::npos) << scene.message;
  const cv::Mat bin = IdMask(f, 1, 5), objects = IdMask(f, 6, 8);
  EXPECT_EQ(CountAnd(scene.object_mask, bin), 0) << "bin pixels left as object points";
  // The objects stay (all but their rims, where depth mixes with the floor).
  EXPECT_GT(CountAnd(scene.object_mask, objects), 0.9 * cv::countNonZero(objects));
  EXPECT_EQ(static_cast<int>(scene.object_indices.size()), cv::countNonZero(scene.object_mask));

  // Switched off, the bin is object points again.
  SceneConfig off;
  off.containers.enabled = false;
  const Scene all = AnalyzeScene(f.image, &f.X_WC, off);
  EXPECT_EQ(all.containers, 0);
  EXPECT_GT(CountAnd(all.object_mask, bin), 0.9 * cv::countNonZero(bin));
}

TEST(Containers, OneScratchAcrossFramesGivesEachFramesOwnResult) {
  // The planner's SceneScratch keeps the per-pixel buffers from frame to
  // frame; stale entries of an earlier frame must not leak into the next.
  const SyntheticFrame bin = RenderFrame(BinWithObjects(), StraightDownCamera(kCameraHeight));
  const SyntheticFrame tilted =
      RenderFrame(BinWithObjects(), LookAtCamera({-0.3, -0.1, 0.6}, Eigen::Vector3d::Zero()));
  const SyntheticFrame clutter = RenderFrame(MakeClutterScene(14, 0.12, 4), StraightDownCamera(kCameraHeight));
  SceneConfig off;
  off.containers.enabled = false;  // the object points before the container test
  ContainerScratch shared;
  for (const SyntheticFrame* f : {&bin, &clutter, &tilted, &bin}) {
    const Scene scene = AnalyzeScene(f->image, &f->X_WC, off);
    ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
    std::vector<int> fresh_indices = scene.object_indices, reused_indices = scene.object_indices;
    cv::Mat fresh_mask = scene.object_mask.clone(), reused_mask = scene.object_mask.clone();
    const ContainerResult fresh = RemoveContainers(scene.cloud.points_C, scene.cloud.width, scene.cloud.height,
                                                   scene.X_TC(), ContainerConfig{}, &fresh_indices, &fresh_mask);
    const ContainerResult reused =
        RemoveContainers(scene.cloud.points_C, scene.cloud.width, scene.cloud.height, scene.X_TC(),
                         ContainerConfig{}, &reused_indices, &reused_mask, &shared);
    EXPECT_EQ(reused.containers, fresh.containers);
    EXPECT_EQ(reused.container_points, fresh.container_points);
    EXPECT_EQ(reused_indices, fresh_indices);
    EXPECT_EQ(cv::countNonZero(reused_mask != fresh_mask), 0);
    EXPECT_EQ(fresh.containers, f == &clutter ? 0 : 1);
  }
}

TEST(Containers, SeenFromAnInclinedCameraToo) {
  const SyntheticFrame f = RenderFrame(BinWithObjects(), LookAtCamera({-0.3, -0.1, 0.6}, Eigen::Vector3d::Zero()));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.containers, 1) << scene.message;
  EXPECT_LT(CountAnd(scene.object_mask, IdMask(f, 1, 5)), 50);
}

TEST(Containers, EmptyBinIsNoObjects) {
  const SyntheticFrame f = RenderFrame(SyntheticScene{Bin(0.30, 0.06)}, StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  EXPECT_EQ(scene.status, SceneStatus::kNoObjects) << scene.message;
  EXPECT_EQ(scene.containers, 1);
}

TEST(Containers, FlatTopsStacksAndClutterAreNotContainers) {
  // A large lying box with a small one on top (no rim: the top is flat), a
  // tall box (small area) and the planner's usual clutter.
  SyntheticScene stack{{MakeBox({0.20, 0.25, 0.06}), OnFloor({0.05, 0.05, 0.05}, 0.02, 0.0, 0.06),
                        MakeBox({0.06, 0.06, 0.20}, 0.25, 0.0)}};
  for (const SyntheticScene& world : {stack, MakeClutterScene(14, 0.12, 4)}) {
    const SyntheticFrame f = RenderFrame(world, StraightDownCamera(kCameraHeight));
    const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
    ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
    EXPECT_EQ(scene.containers, 0) << scene.message;
  }
}

// A bin full to the brim: nine boxes 5.5 cm tall fill it, so no floor
// shows (the gaps between them are 0.5 mm), and the walls rise 1.5 cm above
// them (less than min_wall_height: their flat tops are no floor either):
// objects 6-14.
SyntheticScene FullBin() {
  SyntheticScene s{Bin(0.32, 0.08)};
  const double pitch = 0.1, side = 0.0995;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) s.objects.push_back(OnFloor({side, side, 0.055}, i * pitch, j * pitch));
  return s;
}

// FullBin() in frame `f` under the default config: one container, < 5 % of
// the wall pixels left as object points, at least `kept` of the boxes'.
void ExpectOneBinAndItsWallsGone(const SyntheticFrame& f, double kept) {
  const cv::Mat walls = IdMask(f, 2, 5), objects = IdMask(f, 6, 14);
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.containers, 1) << scene.message;
  EXPECT_LT(CountAnd(scene.object_mask, walls), 0.05 * cv::countNonZero(walls)) << "wall pixels left as object points";
  EXPECT_GT(CountAnd(scene.object_mask, objects), kept * cv::countNonZero(objects));
}

TEST(Containers, AFullBinIsFoundByItsWallsAlone) {
  const SyntheticFrame f = RenderFrame(FullBin(), StraightDownCamera(kCameraHeight));
  const cv::Mat walls = IdMask(f, 2, 5);
  ASSERT_GT(cv::countNonZero(walls), 1000);
  SceneConfig floor_only;
  floor_only.containers.walls_without_floor = false;
  const Scene without = AnalyzeScene(f.image, &f.X_WC, floor_only);
  ASSERT_EQ(without.status, SceneStatus::kOk) << without.message;
  EXPECT_EQ(without.containers, 0) << "the floor rule finds a full bin: " << without.message;
  EXPECT_GT(CountAnd(without.object_mask, walls), 0.8 * cv::countNonZero(walls));

  // The walls' band (max_wall_thickness / 2 either side of their centre
  // lines) takes the outer boxes' last 5 mm.
  ExpectOneBinAndItsWallsGone(f, 0.85);
}

TEST(Containers, AFullBinSeenFromAnInclinedCamera) {
  // Inclined, the walls' outer faces show (the floor rule takes their L for
  // a floor, with the walls as its rim): either way, no wall is an object.
  ExpectOneBinAndItsWallsGone(RenderFrame(FullBin(), LookAtCamera({-0.3, -0.1, 0.6}, Eigen::Vector3d::Zero())), 0.7);
}

TEST(Containers, AWallHiddenInPlacesIsWallAlongTheWholeBin) {
  // FullBin() with a box 2 cm taller than the walls standing across its +x
  // wall (object 4) at y = 0.05-0.13: beside it the wall touches a taller
  // object (no ridge there), and the piece between it and the corner is too
  // short a run. The bin's sides span it from corner to corner, so none of
  // that is a grasp target (with the wall pieces alone, 51 pixels were).
  SyntheticScene world = FullBin();
  world.objects.push_back(MakeBox({0.05, 0.08, 0.10}, 0.155, 0.09));
  const SyntheticFrame f = RenderFrame(world, StraightDownCamera(kCameraHeight));
  const cv::Mat wall = IdMask(f, 4, 4), tall = IdMask(f, 15, 15);
  ASSERT_GT(cv::countNonZero(wall), 1000);
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.containers, 1) << scene.message;
  EXPECT_LT(CountAnd(scene.object_mask, wall), 0.01 * cv::countNonZero(wall))
      << CountAnd(scene.object_mask, wall) << " of the wall's " << cv::countNonZero(wall)
      << " pixels left as object points";
  // The tall box loses the strip over the wall (2 of its 5 cm), no more.
  EXPECT_GT(CountAnd(scene.object_mask, tall), 0.55 * cv::countNonZero(tall));
}

TEST(Containers, OneThinBoardOrALongBoxIsNotAWall) {
  // One board standing on its edge (a straight thin ridge but no corner),
  // and a long narrow box beside a block (thick, so no ridge).
  SyntheticScene board{{MakeBox({0.01, 0.30, 0.08}), MakeBox({0.05, 0.05, 0.06}, 0.08, 0.0)}};
  SyntheticScene boxes{{MakeBox({0.03, 0.25, 0.05}), MakeBox({0.25, 0.03, 0.05}, 0.12, 0.14),
                        MakeBox({0.05, 0.05, 0.06}, 0.08, 0.0)}};
  for (const SyntheticScene& world : {board, boxes}) {
    const SyntheticFrame f = RenderFrame(world, StraightDownCamera(kCameraHeight));
    const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
    ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
    EXPECT_EQ(scene.containers, 0) << scene.message;
  }
}

TEST(Containers, WithThinRimObjectsStandingAroundAFlatTopAreNoRim) {
  // A large flat box (a "floor" of 0.075 m^2) with 12 taller blocks around
  // its edges: thick, so no ridge. Without thin_rim (the old default) they make
  // a rim.
  SyntheticScene world{{MakeBox({0.30, 0.25, 0.03})}};
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    world.objects.push_back(MakeBox({0.05, 0.05, 0.08}, 0.18 * std::cos(a), 0.155 * std::sin(a)));
  }
  const SyntheticFrame f = RenderFrame(world, StraightDownCamera(kCameraHeight));
  SceneConfig any_rim;
  any_rim.containers.thin_rim = false;
  any_rim.containers.walls_without_floor = false;
  const Scene old_rule = AnalyzeScene(f.image, &f.X_WC, any_rim);
  ASSERT_EQ(old_rule.status, SceneStatus::kOk) << old_rule.message;
  EXPECT_EQ(old_rule.containers, 1) << "no rim without thin_rim either: " << old_rule.message;
  SceneConfig thin;
  thin.containers.thin_rim = true;
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, thin);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  EXPECT_EQ(scene.containers, 0) << scene.message;
  // (Object points in clusters under min_cluster_points are dropped after the containers.)
  EXPECT_EQ(cv::countNonZero(scene.object_mask) + scene.excluded.small_clusters,
            cv::countNonZero(old_rule.object_mask) + old_rule.container_points + old_rule.excluded.small_clusters);
}

TEST(Containers, ConfigValidationNamesTheField) {
  SceneConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.containers.min_area = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("containers.min_area"), std::string::npos) << error;
  config.containers = {};
  config.containers.min_points = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("containers.min_points"), std::string::npos) << error;
  config.containers = {};
  config.containers.min_wall_length = config.containers.max_wall_thickness;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("containers.min_wall_length"), std::string::npos) << error;
}

// The planner on the bin: every grasp centre lies on an object inside, none
// on the walls or the floor, and the gripper clears the walls.
// The planner config of the bin tests: 2 workers, the 5 best grasps.
PlannerConfig TwoWorkersTopFive() {
  PlannerConfig config;
  config.num_workers = 2;
  config.top_n = 5;
  return config;
}

// The last object of `world` within 3 cm of p_W (the bin's are 0-4, the
// objects in it 5-7), -1 when none.
int ObjectAt(const SyntheticScene& world, const Eigen::Vector3d& p_W) {
  int on = -1;
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    if (testing::PointInside(world.objects[i], p_W, 0.03)) on = static_cast<int>(i);
  }
  return on;
}

// A close view over the bin's +x wall (what a second sight near it sees):
// too little of the floor to recognise the bin.
SyntheticFrame CloseViewOfTheWall() {
  return RenderFrame(BinWithObjects(), LookAtCamera({0.10, 0.0, 0.28}, {0.12, 0.0, 0.0}));
}

TEST(Containers, ACloseViewTakesOverTheContainerOfAnEarlierFrame) {
  const SyntheticFrame overview = RenderFrame(BinWithObjects(), StraightDownCamera(kCameraHeight));
  SceneScratch scratch;
  const Scene earlier = AnalyzeScene(overview.image, &overview.X_WC, SceneConfig{}, &scratch, SceneStages::kObjects);
  ASSERT_EQ(earlier.status, SceneStatus::kOk) << earlier.message;
  ASSERT_EQ(earlier.containers, 1) << earlier.message;
  EXPECT_EQ(static_cast<int>(earlier.container_indices.size()), earlier.container_points);
  EXPECT_TRUE(std::isnan(earlier.normals_C[earlier.object_indices.front()].x())) << "kObjects: no normals";

  const SyntheticFrame close = CloseViewOfTheWall();
  // The floor rule alone: on its own the close view does not recognise the
  // bin, so its walls and floor are object points. (Its walls alone find it:
  // walls_without_floor.)
  SceneConfig floor_only;
  floor_only.containers.walls_without_floor = false;
  Scene scene = AnalyzeScene(close.image, &close.X_WC, floor_only);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  const cv::Mat bin = IdMask(close, 1, 5), objects = IdMask(close, 6, 8);
  ASSERT_GT(cv::countNonZero(objects), 500);
  EXPECT_EQ(scene.containers, 0) << scene.message;
  ASSERT_GT(CountAnd(scene.object_mask, bin), 1000);

  const int removed = RemoveEarlierContainerPoints(earlier, ContainerConfig{}.depth_jump, &scene);
  EXPECT_GT(removed, 1000);
  EXPECT_EQ(scene.containers, 1);
  EXPECT_EQ(scene.container_points, removed);
  EXPECT_LT(CountAnd(scene.object_mask, bin), 0.05 * cv::countNonZero(bin));
  EXPECT_GT(CountAnd(scene.object_mask, objects), 0.9 * cv::countNonZero(objects));
  EXPECT_EQ(static_cast<int>(scene.object_indices.size()), cv::countNonZero(scene.object_mask));
  // An earlier frame without a container changes nothing.
  const SyntheticFrame clutter = RenderFrame(MakeClutterScene(14, 0.12, 4), StraightDownCamera(kCameraHeight));
  const Scene none = AnalyzeScene(clutter.image, &clutter.X_WC, SceneConfig{}, &scratch, SceneStages::kObjects);
  ASSERT_EQ(none.containers, 0);
  EXPECT_EQ(RemoveEarlierContainerPoints(none, 0.01, &scene), 0);
}

TEST(PlannerContainers, GraspsGoToTheObjectsInTheBinNotItsWalls) {
  const PlannerConfig config = TwoWorkersTopFive();
  const Planner planner(config);
  const SyntheticScene world = BinWithObjects();
  const SyntheticFrame f = RenderFrame(world, StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, config.scene);
  const GraspCollisionChecker checker(scene, config.gripper, config.collision);
  int grasps = 0;
  for (Method method : {Method::kGads, Method::kTopDown}) {
    PlanOptions options;
    options.method = method;
    const PlanResult r = planner.Plan(f.image, &f.X_WC, options);
    ASSERT_EQ(r.status, PlanStatus::kOk) << ToString(method) << ": " << r.message;
    ASSERT_TRUE(r.scene.has_value());
    EXPECT_EQ(r.scene->containers, 1);
    EXPECT_EQ(r.scene->container_points, scene.container_points);
    EXPECT_EQ(r.scene->object_points, static_cast<int>(scene.object_indices.size()));
    for (const Grasp6& g : r.grasps) {
      const Eigen::Vector3d p_W = g.X_WG.translation();
      const int on = ObjectAt(world, p_W);
      EXPECT_GE(on, 5) << ToString(method) << ": grasp at " << p_W.transpose()
                       << " is not on an object in the bin (object " << on << ")";
      EXPECT_FALSE(checker.Check(g.X_CG, g.width).collides) << ToString(method);
      ++grasps;
    }
  }
  EXPECT_GT(grasps, 0);
}

TEST(PlannerContainers, ASecondSightNearTheWallGraspsTheObjectsNotTheWall) {
  const PlannerConfig config = TwoWorkersTopFive();
  const Planner planner(config);
  const SyntheticScene world = BinWithObjects();
  const SyntheticFrame overview = RenderFrame(world, StraightDownCamera(kCameraHeight));
  const SyntheticFrame close = CloseViewOfTheWall();
  PlanOptions options;
  options.earlier_frames.push_back({overview.image, overview.X_WC});
  const PlanResult r = planner.PlanSecondSight(close.image, close.X_WC, ApproachDirection{}, options);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  for (const Grasp6& g : r.grasps) {
    const Eigen::Vector3d p_W = g.X_WG.translation();
    const int on = ObjectAt(world, p_W);
    EXPECT_GE(on, 5) << "grasp at " << p_W.transpose() << " is not on an object in the bin (object " << on << ")";
  }
}

TEST(PlannerContainers, ABinAtAKnownPoseIsAWorkspaceBoxInTheWorld) {
  // The container test off; the bin's inside (1 cm in from its walls, above
  // its floor) is the workspace box in W. In the close view over the +x wall
  // the planner then grasps only the objects in the bin; without the box it
  // grasps the bin too.
  PlannerConfig config = TwoWorkersTopFive();
  config.scene.containers.enabled = false;
  const SyntheticScene world = BinWithObjects();
  const SyntheticFrame close = CloseViewOfTheWall();
  const auto walls_grasped = [&](const PlannerConfig& c) {
    const PlanResult r = Planner(c).Plan(close.image, &close.X_WC, PlanOptions{});
    EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
    int on_bin = 0;
    for (const Grasp6& g : r.grasps) on_bin += ObjectAt(world, g.X_WG.translation()) < 5;
    return std::make_pair(on_bin, static_cast<int>(r.grasps.size()));
  };
  const auto [unbounded, unbounded_grasps] = walls_grasped(config);
  EXPECT_GT(unbounded, 0) << "without the box no grasp of " << unbounded_grasps << " is on the bin";
  WorkspaceBox inside;
  inside.frame = WorkspaceFrame::kWorld;
  inside.min_B = {-0.14, -0.14, 0.015};
  inside.max_B = {0.14, 0.14, 1.0};
  config.scene.table.workspace = inside;
  const auto [bounded, bounded_grasps] = walls_grasped(config);
  EXPECT_GT(bounded_grasps, 0);
  EXPECT_EQ(bounded, 0) << bounded << " of " << bounded_grasps << " grasps on the bin";
}

}  // namespace
}  // namespace gads
