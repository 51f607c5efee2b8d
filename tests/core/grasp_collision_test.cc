// Tests of the 3-D gripper collision check (core/src/grasp_collision.cc) on
// synthetic depth scenes with known geometry, and of its use by the planner.

#include "gads/core/grasp_collision.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "gads/core/planner.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::RenderFrame;
using testing::SyntheticFrame;

constexpr double kCameraHeight = 0.65;

// A rendered frame and its scene (the checker borrows the scene).
struct Frame {
  SyntheticFrame frame;
  Scene scene;
};

std::unique_ptr<Frame> Observe(const SyntheticScene& world) {
  auto f = std::make_unique<Frame>();
  f->frame = RenderFrame(world, StraightDownCamera(kCameraHeight));
  f->scene = AnalyzeScene(f->frame.image, &f->frame.X_WC, SceneConfig{});
  return f;
}

// Gripper pose X_WG from its origin p_W (the fingertips' midpoint), approach
// z_G and closing axis x_G (orthogonalised against z_G).
Pose GraspPose(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z, const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d z_G = z.normalized();
  const Eigen::Vector3d x_G = (x_hint - x_hint.dot(z_G) * z_G).normalized();
  Pose X_WG = Pose::Identity();
  X_WG.linear().col(0) = x_G;
  X_WG.linear().col(1) = z_G.cross(x_G);
  X_WG.linear().col(2) = z_G;
  X_WG.translation() = p_W;
  return X_WG;
}

// Straight down, closing along x_W.
Pose TopDown(double x, double y, double z_tips) {
  return GraspPose({x, y, z_tips}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
}

// Tilted by `tilt` about y_W: z_G = (sin tilt, 0, -cos tilt); the pre-grasp
// lies back toward -x_W and up.
Pose Tilted(const Eigen::Vector3d& p_W, double tilt) {
  return GraspPose(p_W, {std::sin(tilt), 0, -std::cos(tilt)}, {std::cos(tilt), 0, std::sin(tilt)});
}

CollisionResult Check(const Frame& f, const Pose& X_WG, double width, const CollisionConfig& config = {},
                      const GripperConfig& gripper = {}) {
  const GraspCollisionChecker checker(f.scene, gripper, config);
  return checker.Check(f.frame.X_WC.inverse() * X_WG, width);
}

std::string Describe(const CollisionResult& r) {
  return std::string(ToString(r.part)) + ", points " + std::to_string(r.points) + " (palm " +
         std::to_string(r.palm_points) + ", finger " + std::to_string(r.finger_points) + ", sweep " +
         std::to_string(r.sweep_points) + "), unknown " + std::to_string(r.unknown_pixels) +
         ", table penetration " + std::to_string(r.table_penetration);
}

// The target of most tests: a 4 x 4 x 6 cm box at the origin, grasped from
// above 3 cm deep with a 6 cm opening (fingers checked at 7 cm).
const Eigen::Vector3d kTarget(0.04, 0.04, 0.06);
constexpr double kWidth = 0.06;

TEST(GraspCollision, ObjectBetweenTheOpenFingersIsNoCollision) {
  const SyntheticScene world{{MakeBox(kTarget)}};
  const auto f = Observe(world);
  ASSERT_EQ(f->scene.status, SceneStatus::kOk) << f->scene.message;
  for (UnknownSpace unknown : {UnknownSpace::kFree, UnknownSpace::kOccupied}) {
    CollisionConfig config;
    config.unknown_space = unknown;
    const CollisionResult r = Check(*f, TopDown(0, 0, 0.03), kWidth, config);
    EXPECT_FALSE(r.collides) << ToString(unknown) << ": " << Describe(r);
    EXPECT_EQ(r.points, 0) << ToString(unknown);
    EXPECT_EQ(r.part, CollisionPart::kNone);
  }
  // Closed to 3 cm the fingers are inside the box.
  CollisionConfig tight;
  tight.opening_margin = 0;
  const CollisionResult closed = Check(*f, TopDown(0, 0, 0.03), 0.03, tight);
  EXPECT_TRUE(closed.collides);
  EXPECT_EQ(closed.part, CollisionPart::kFinger) << Describe(closed);
  EXPECT_GT(closed.penetration, 0.0);
}

TEST(GraspCollision, PalmHittingATallerNeighbourIsRejected) {
  // Neighbour 12 cm tall, 1 cm beside the target along x_W: the fingers
  // (outer faces at 4.5 cm) clear it, the palm (6.25 cm half width, bottom
  // 7.5 cm above the table) does not.
  const SyntheticScene world{{MakeBox(kTarget), MakeBox({0.04, 0.04, 0.12}, 0.075, 0)}};
  const auto f = Observe(world);
  ASSERT_EQ(f->scene.status, SceneStatus::kOk) << f->scene.message;
  const CollisionResult r = Check(*f, TopDown(0, 0, 0.03), kWidth);
  EXPECT_TRUE(r.collides);
  EXPECT_EQ(r.part, CollisionPart::kPalm) << Describe(r);
  EXPECT_GT(r.palm_points, 0);
  EXPECT_EQ(r.finger_points, 0);
  // A neighbour as low as the target does not reach the palm.
  const SyntheticScene low{{MakeBox(kTarget), MakeBox({0.04, 0.04, 0.06}, 0.075, 0)}};
  EXPECT_FALSE(Check(*Observe(low), TopDown(0, 0, 0.03), kWidth).collides);
}

TEST(GraspCollision, PalmNeighbourJustBeyondTheClearanceIsKept) {
  const GripperConfig g;
  const CollisionConfig c;
  const double boundary = g.palm_width / 2 + c.clearance;  // inflated palm's x extent
  const auto world_with_face_at = [&](double face) {
    return SyntheticScene{{MakeBox(kTarget), MakeBox({0.04, 0.04, 0.12}, face + 0.02, 0)}};
  };
  const Pose grasp = TopDown(0, 0, 0.03);
  const CollisionResult beyond = Check(*Observe(world_with_face_at(boundary + 0.001)), grasp, kWidth);
  EXPECT_FALSE(beyond.collides) << Describe(beyond);
  const CollisionResult within = Check(*Observe(world_with_face_at(boundary - 0.002)), grasp, kWidth);
  EXPECT_TRUE(within.collides) << Describe(within);
  EXPECT_EQ(within.part, CollisionPart::kPalm);
  EXPECT_LT(within.penetration, 0.0) << "only within the clearance shell";
}

// The tilted grasp of the sweep tests: 0.4 rad about y_W, at the target's
// mid height. The neighbour stands on the -x side where only the palm's
// sweep from the pre-grasp pose passes: its top edge at (x_G, z_G) = (edge,
// -0.15) in G, i.e. 4 cm behind the palm's back face at the grasp pose.
constexpr double kTilt = 0.4;
const Pose kTiltedGrasp = Tilted({0, 0, 0.03}, kTilt);

SyntheticScene SweepWorld(double edge_x_G) {
  const Eigen::Vector3d edge_W = kTiltedGrasp * Eigen::Vector3d(edge_x_G, 0, -0.15);
  // 4 cm deep along x_W ending at the edge, 6 cm along y_W, up to the edge.
  SyntheticObject neighbour = MakeBox({0.04, 0.06, edge_W.z()}, edge_W.x() - 0.02, 0);
  return SyntheticScene{{MakeBox(kTarget), neighbour}};
}

TEST(GraspCollision, TiltedApproachWhoseSweepPassesThroughANeighbourIsRejected) {
  const GripperConfig g;
  const SyntheticScene world = SweepWorld(-g.palm_width / 2 + 0.008);  // 8 mm inside the palm's side
  const auto f = Observe(world);
  ASSERT_EQ(f->scene.status, SceneStatus::kOk) << f->scene.message;
  // At the grasp pose itself nothing collides (truth and checker agree)...
  EXPECT_EQ(testing::GripperCollision(world, kTiltedGrasp, kWidth + 0.01), -2);
  GripperConfig no_approach;
  no_approach.pregrasp_distance = 1e-4;
  const CollisionResult at_grasp = Check(*f, kTiltedGrasp, kWidth, {}, no_approach);
  EXPECT_FALSE(at_grasp.collides) << Describe(at_grasp);
  // ...but the palm sweeps through the neighbour on the way in.
  const CollisionResult r = Check(*f, kTiltedGrasp, kWidth);
  EXPECT_TRUE(r.collides);
  EXPECT_EQ(r.part, CollisionPart::kSweep) << Describe(r);
  EXPECT_GT(r.sweep_points, 0);
  EXPECT_EQ(r.palm_points + r.finger_points, 0);
  EXPECT_GT(r.penetration, 0.0);
}

TEST(GraspCollision, SweepNeighbourJustBeyondTheClearanceIsKept) {
  const GripperConfig g;
  const CollisionConfig c;
  const double boundary = -g.palm_width / 2 - c.clearance;  // inflated palm side, x_G
  const CollisionResult beyond = Check(*Observe(SweepWorld(boundary - 0.001)), kTiltedGrasp, kWidth);
  EXPECT_FALSE(beyond.collides) << Describe(beyond);
  const CollisionResult within = Check(*Observe(SweepWorld(boundary + 0.002)), kTiltedGrasp, kWidth);
  EXPECT_TRUE(within.collides) << Describe(within);
  EXPECT_EQ(within.part, CollisionPart::kSweep);
  // No clearance: the 1 mm shell no longer counts.
  CollisionConfig none;
  none.clearance = 0;
  EXPECT_FALSE(Check(*Observe(SweepWorld(-g.palm_width / 2 - 0.001)), kTiltedGrasp, kWidth, none).collides);
}

TEST(GraspCollision, FingersBelowTheTableAreRejected) {
  const SyntheticScene world{{MakeBox({0.04, 0.04, 0.03})}};
  const auto f = Observe(world);
  ASSERT_EQ(f->scene.status, SceneStatus::kOk) << f->scene.message;
  const CollisionConfig c;
  // Fingertips 1 cm into the table.
  const CollisionResult below = Check(*f, TopDown(0, 0, -0.01), kWidth);
  EXPECT_TRUE(below.collides);
  EXPECT_EQ(below.part, CollisionPart::kTable) << Describe(below);
  EXPECT_NEAR(below.table_penetration, 0.01, 1e-3);
  // Within the tolerance, and just above the table: no collision (the
  // table's own points are not obstacles).
  const CollisionResult touching = Check(*f, TopDown(0, 0, -(c.table_tolerance - 0.002)), kWidth);
  EXPECT_FALSE(touching.collides) << Describe(touching);
  const CollisionResult above = Check(*f, TopDown(0, 0, 0.002), kWidth);
  EXPECT_FALSE(above.collides) << Describe(above);
  EXPECT_LT(above.table_penetration, 0.0);
  // A tilted grasp low over the table: its lower fingertip corner dips below.
  const CollisionResult tilted = Check(*f, Tilted({0, 0, 0.008}, 0.4), kWidth);
  EXPECT_TRUE(tilted.collides);
  EXPECT_EQ(tilted.part, CollisionPart::kTable) << Describe(tilted);
}

TEST(GraspCollision, OccupiedUnknownSpaceRejectsAFingerInAShadow) {
  // A 20 cm neighbour between the camera axis and a grasp at x = 0.2 hides
  // the space where the +y finger goes (grasp closes along y_W).
  const SyntheticScene world{{MakeBox({0.03, 0.04, 0.04}, 0.2, 0), MakeBox({0.04, 0.06, 0.2}, 0.14, 0.03)}};
  const auto f = Observe(world);
  ASSERT_EQ(f->scene.status, SceneStatus::kOk) << f->scene.message;
  const Pose X_WG = GraspPose({0.2, 0, 0.02}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
  const CollisionResult free = Check(*f, X_WG, 0.05);
  EXPECT_FALSE(free.collides) << Describe(free);
  EXPECT_EQ(free.unknown_pixels, 0);
  CollisionConfig occupied;
  occupied.unknown_space = UnknownSpace::kOccupied;
  const CollisionResult r = Check(*f, X_WG, 0.05, occupied);
  EXPECT_TRUE(r.collides);
  EXPECT_EQ(r.part, CollisionPart::kUnknown) << Describe(r);
  EXPECT_GT(r.unknown_pixels, 0);
  EXPECT_EQ(r.points, 0);
}

TEST(GraspCollision, ChecksInputAndScene) {
  const auto f = Observe(SyntheticScene{{MakeBox(kTarget)}});
  const GraspCollisionChecker checker(f->scene, GripperConfig{}, CollisionConfig{});
  Pose bad = Pose::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(checker.Check(bad, 0.05), InputError);
  EXPECT_THROW(checker.Check(Pose::Identity(), std::nan("")), InputError);
  Scene no_table;
  no_table.status = SceneStatus::kNoTable;
  EXPECT_THROW(GraspCollisionChecker(no_table, GripperConfig{}, CollisionConfig{}), InputError);
  CollisionConfig bad_config;
  bad_config.min_points = 0;
  EXPECT_THROW(GraspCollisionChecker(f->scene, GripperConfig{}, bad_config), InputError);
  // Behind the camera: the whole image is searched, no crash, no collision.
  EXPECT_FALSE(checker.Check(Pose::Identity(), 0.05).collides);
}

TEST(CollisionConfig, ValidationNamesTheField) {
  std::string error;
  EXPECT_TRUE(CollisionConfig{}.IsValid(&error)) << error;
  CollisionConfig c;
  c.clearance = -0.001;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("clearance = -0.001"), std::string::npos) << error;
  c = CollisionConfig{};
  c.table_tolerance = std::nan("");
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("table_tolerance"), std::string::npos) << error;
  c = CollisionConfig{};
  c.candidate_factor = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("candidate_factor = 0"), std::string::npos) << error;
  PlannerConfig p;
  p.collision.min_points = 0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("collision.min_points = 0"), std::string::npos) << error;
  p = PlannerConfig{};
  p.gripper.pregrasp_distance = 0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("gripper.pregrasp_distance = 0"), std::string::npos) << error;
  EXPECT_THROW(Planner{p}, InputError);
  EXPECT_EQ(ParseUnknownSpace("occupied"), UnknownSpace::kOccupied);
  EXPECT_STREQ(ToString(UnknownSpace::kFree), "free");
  EXPECT_THROW(ParseUnknownSpace("maybe"), InputError);
}

// Planner level: with the check on, every returned grasp of dense synthetic
// clutter is collision-free in the frame it was planned in.
TEST(PlannerCollision, ReturnedGraspsOfClutterAreCollisionFree) {
  PlannerConfig config;
  config.num_workers = 2;
  PlannerConfig unchecked = config;
  unchecked.collision.enabled = false;
  const Planner planner(config);
  const Planner planner_unchecked(unchecked);
  int rejected = 0, colliding_unchecked = 0, plans = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const SyntheticScene world = MakeClutterScene(14, 0.10, seed);
    const SyntheticFrame frame = RenderFrame(world, StraightDownCamera(kCameraHeight));
    const Scene scene = AnalyzeScene(frame.image, &frame.X_WC, config.scene);
    const GraspCollisionChecker checker(scene, config.gripper, config.collision);
    for (Method method : {Method::kGads, Method::kTopDown}) {
      PlanOptions options;
      options.method = method;
      options.seed = seed;
      const PlanResult r = planner.Plan(frame.image, &frame.X_WC, options);
      ASSERT_TRUE(r.status == PlanStatus::kOk || r.status == PlanStatus::kNoGrasp) << r.message;
      ++plans;
      rejected += r.grasps_in_collision;
      EXPECT_LE(static_cast<int>(r.grasps.size()), config.top_n);
      for (const Grasp6& g : r.grasps) {
        const CollisionResult c = checker.Check(g.X_CG, g.width);
        EXPECT_FALSE(c.collides) << "scene " << seed << " " << ToString(method) << ": " << Describe(c);
      }
      for (size_t i = 1; i < r.grasps.size(); ++i) EXPECT_LE(r.grasps[i].quality, r.grasps[i - 1].quality);
      EXPECT_GE(r.timing_ms.collision, 0.0);
      const PlanResult u = planner_unchecked.Plan(frame.image, &frame.X_WC, options);
      EXPECT_EQ(u.grasps_in_collision, 0);
      EXPECT_EQ(u.timing_ms.collision, 0.0);
      for (const Grasp6& g : u.grasps) colliding_unchecked += checker.Check(g.X_CG, g.width).collides;
    }
  }
  // The clutter is dense enough for the check to matter.
  EXPECT_GT(colliding_unchecked, 0);
  EXPECT_GT(rejected, 0);
  std::cout << plans << " plans: " << rejected << " candidates rejected; unchecked plans returned "
            << colliding_unchecked << " colliding grasps\n";
}

TEST(PlannerCollision, EveryCandidateCollidingIsNoGraspSayingSo) {
  PlannerConfig config;
  config.num_workers = 2;
  config.collision.clearance = 0.5;  // everything is within half a metre
  const Planner planner(config);
  const SyntheticScene world = MakeClutterScene(6, 0.10, 3);
  const SyntheticFrame frame = RenderFrame(world, StraightDownCamera(kCameraHeight));
  const PlanResult r = planner.Plan(frame.image, &frame.X_WC);
  EXPECT_EQ(r.status, PlanStatus::kNoGrasp);
  EXPECT_TRUE(r.grasps.empty());
  EXPECT_FALSE(r.grasp.has_value());
  EXPECT_GT(r.grasps_in_collision, 0);
  EXPECT_LE(r.grasps_in_collision, config.top_n * config.collision.candidate_factor);
  EXPECT_NE(r.message.find("candidate grasps collide"), std::string::npos) << r.message;
}

// Fused frames (second sight + overview): a neighbour only the earlier
// frame saw still vetoes the grasp, through the world frame and at half
// resolution too.
TEST(FusedCollision, NeighbourSeenOnlyByTheEarlierFrameVetoes) {
  const SyntheticScene seen_now{{MakeBox(kTarget)}};
  const SyntheticScene seen_before{{MakeBox(kTarget), MakeBox({0.04, 0.04, 0.12}, 0.075, 0)}};
  // The second sight from an inclined camera (another camera frame than the
  // overview's), which "did not see" the neighbour.
  auto now = std::make_unique<Frame>();
  now->frame = RenderFrame(seen_now, LookAtCamera({-0.25, 0.05, 0.55}, Eigen::Vector3d::Zero()));
  now->scene = AnalyzeScene(now->frame.image, &now->frame.X_WC, SceneConfig{});
  ASSERT_EQ(now->scene.status, SceneStatus::kOk) << now->scene.message;
  const auto before = Observe(seen_before);
  ASSERT_EQ(before->scene.status, SceneStatus::kOk) << before->scene.message;
  const Pose X_WC0 = now->frame.X_WC;
  const Pose X_C0G = X_WC0.inverse() * TopDown(0, 0, 0.03);
  const GripperConfig gripper;
  const CollisionConfig config;

  const FusedCollisionChecker alone(now->scene, {}, gripper, config);
  EXPECT_EQ(alone.frames(), 1);
  EXPECT_FALSE(alone.Check(X_C0G, kWidth).collides) << Describe(alone.Check(X_C0G, kWidth));

  const FusedCollisionChecker fused(now->scene, {&before->scene}, gripper, config);
  EXPECT_EQ(fused.frames(), 2);
  const CollisionResult r = fused.Check(X_C0G, kWidth);
  EXPECT_TRUE(r.collides);
  EXPECT_EQ(r.part, CollisionPart::kPalm) << Describe(r);

  const Scene half = AnalyzeScene(HalfResolution(before->frame.image), &before->frame.X_WC, SceneConfig{});
  ASSERT_NE(half.status, SceneStatus::kNoTable) << half.message;
  const FusedCollisionChecker fused_half(now->scene, {&half}, gripper, config);
  const CollisionResult rh = fused_half.Check(X_C0G, kWidth);
  EXPECT_TRUE(rh.collides);
  EXPECT_EQ(rh.part, CollisionPart::kPalm) << Describe(rh);

  // Without the neighbour in either frame the fused check keeps the grasp.
  const auto empty_before = Observe(seen_now);
  const FusedCollisionChecker clear(now->scene, {&empty_before->scene}, gripper, config);
  EXPECT_FALSE(clear.Check(X_C0G, kWidth).collides) << Describe(clear.Check(X_C0G, kWidth));
}

TEST(FusedCollision, EarlierFrameWithoutTableIsSkipped) {
  const auto now = Observe(SyntheticScene{{MakeBox(kTarget)}});
  DepthImage nothing = now->frame.image;
  nothing.depth = cv::Mat::zeros(nothing.depth.size(), CV_32FC1);
  const Scene no_table = AnalyzeScene(nothing, &now->frame.X_WC, SceneConfig{});
  ASSERT_EQ(no_table.status, SceneStatus::kNoTable);
  const FusedCollisionChecker fused(now->scene, {&no_table}, GripperConfig{}, CollisionConfig{});
  EXPECT_EQ(fused.frames(), 1);
}

// The planner's second sight with the overview frame in
// PlanOptions::earlier_frames: its grasps are collision-free in both
// frames; fuse_frames false ignores the earlier frames.
TEST(PlannerCollision, SecondSightChecksAgainstTheOverviewToo) {
  PlannerConfig config;
  config.num_workers = 2;
  int checked = 0, rejected_more = 0;
  for (std::uint64_t seed : {3u, 5u, 8u}) {
    const SyntheticScene world = MakeClutterScene(14, 0.10, seed);
    const SyntheticFrame overview = RenderFrame(world, StraightDownCamera(kCameraHeight));
    const Planner planner(config);
    const PlanResult first = planner.Plan(overview.image, &overview.X_WC);
    if (first.status != PlanStatus::kOk) continue;
    const SyntheticFrame second = RenderFrame(world, first.X_WV);
    PlanOptions options;
    options.earlier_frames.push_back({HalfResolution(overview.image), overview.X_WC});
    const PlanResult fused = planner.PlanSecondSight(second.image, first.X_WV, first.direction, options);
    const PlanResult alone = planner.PlanSecondSight(second.image, first.X_WV, first.direction);
    EXPECT_GE(fused.grasps_in_collision, alone.grasps_in_collision) << "seed " << seed;
    rejected_more += fused.grasps_in_collision > alone.grasps_in_collision;
    const Scene s0 = AnalyzeScene(second.image, &first.X_WV, config.scene);
    const Scene s1 = AnalyzeScene(options.earlier_frames[0].image, &overview.X_WC, config.scene);
    const FusedCollisionChecker both(s0, {&s1}, config.gripper, config.collision);
    for (const Grasp6& g : fused.grasps) {
      EXPECT_FALSE(both.Check(g.X_CG, g.width).collides) << "seed " << seed;
      ++checked;
    }
    PlannerConfig off = config;
    off.collision.fuse_frames = false;
    const PlanResult ignored = Planner(off).PlanSecondSight(second.image, first.X_WV, first.direction, options);
    ASSERT_EQ(ignored.grasps.size(), alone.grasps.size());
    for (std::size_t i = 0; i < alone.grasps.size(); ++i) {
      EXPECT_TRUE(ignored.grasps[i].X_WG.isApprox(alone.grasps[i].X_WG)) << "seed " << seed;
    }
  }
  EXPECT_GT(checked, 0);
  std::cout << checked << " fused second-sight grasps checked; " << rejected_more
            << " of 3 second sights rejected more candidates with the overview\n";
}

}  // namespace
}  // namespace gads
