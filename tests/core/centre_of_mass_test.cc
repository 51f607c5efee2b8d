// The centre-of-mass estimate of one frame (core/src/centre_of_mass.cc) and
// the planner's re-ranking of its final grasps by it (issue 9, item 3).
#include "gads/core/centre_of_mass.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::RenderFrame;
using testing::SyntheticFrame;

constexpr double kCameraHeight = 0.7;

// The pixel of world point p_W in the frame's camera.
Eigen::Vector2d PixelOf(const SyntheticFrame& f, const Eigen::Vector3d& p_W) {
  return f.image.intrinsics.Project(f.X_WC.inverse() * p_W);
}

// The estimate at the pixel of p_W (its top, seen from above), in W.
std::optional<Eigen::Vector3d> CentreInWorld(const SyntheticFrame& f, const Scene& scene,
                                             const ObjectCentres& centres, const Eigen::Vector3d& p_W) {
  const std::optional<Eigen::Vector3d> p_TCm = centres.CentreAt(PixelOf(f, p_W));
  if (!p_TCm) return std::nullopt;
  return scene.X_WT() * *p_TCm;
}

TEST(CentreOfMassConfig, ValidationNamesTheField) {
  CentreOfMassConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.scale_x = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("scale_x"), std::string::npos) << error;
  config = CentreOfMassConfig{};
  config.min_points = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("min_points"), std::string::npos) << error;
  PlannerConfig planner;
  planner.centre_of_mass.depth_jump = -1;
  EXPECT_FALSE(planner.IsValid(&error));
  EXPECT_NE(error.find("centre_of_mass.depth_jump"), std::string::npos) << error;
}

TEST(ObjectCentres, BoxOnTheTableHasItsCentreOfMassInItsMiddle) {
  const Eigen::Vector3d size(0.12, 0.06, 0.05);
  const SyntheticFrame f = RenderFrame(SyntheticScene{{MakeBox(size, 0.03, -0.02)}},
                                       StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  const ObjectCentres centres(scene, CentreOfMassConfig{});
  EXPECT_EQ(centres.size(), 1);
  // Asked at a corner of its top as well as at its middle: one object.
  for (const Eigen::Vector3d& p_W : {Eigen::Vector3d(0.03, -0.02, 0.05), Eigen::Vector3d(0.08, 0.0, 0.05)}) {
    const std::optional<Eigen::Vector3d> p_WCm = CentreInWorld(f, scene, centres, p_W);
    ASSERT_TRUE(p_WCm) << p_W.transpose();
    EXPECT_LT((*p_WCm - Eigen::Vector3d(0.03, -0.02, 0.025)).norm(), 0.005) << p_WCm->transpose();
  }
}

TEST(ObjectCentres, TwoObjectsApartAreTwoSurfacesEachWithItsOwnCentre) {
  const SyntheticFrame f = RenderFrame(
      SyntheticScene{{MakeBox({0.05, 0.05, 0.10}, -0.08, 0.0), MakeBox({0.06, 0.04, 0.03}, 0.08, 0.02)}},
      StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  // (The tall box's side faces, seen steeply, split into slivers of a few
  // points each: surfaces without an estimate.)
  const ObjectCentres centres(scene, CentreOfMassConfig{});
  const auto tall = CentreInWorld(f, scene, centres, {-0.08, 0.0, 0.10});
  const auto flat = CentreInWorld(f, scene, centres, {0.08, 0.02, 0.03});
  ASSERT_TRUE(tall && flat);
  EXPECT_LT((*tall - Eigen::Vector3d(-0.08, 0.0, 0.05)).norm(), 0.005) << tall->transpose();
  EXPECT_LT((*flat - Eigen::Vector3d(0.08, 0.02, 0.015)).norm(), 0.005) << flat->transpose();
  // The table between them, far from both: no object, no estimate.
  EXPECT_FALSE(centres.CentreAt(PixelOf(f, {0.0, -0.15, 0.0})));
}

TEST(ObjectCentres, SurfaceBelowMinPointsHasNoEstimate) {
  const SyntheticFrame f = RenderFrame(SyntheticScene{{MakeBox({0.05, 0.05, 0.05})}},
                                       StraightDownCamera(kCameraHeight));
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, SceneConfig{});
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  CentreOfMassConfig config;
  config.min_points = static_cast<int>(scene.object_indices.size()) + 1;
  EXPECT_FALSE(ObjectCentres(scene, config).CentreAt(PixelOf(f, {0, 0, 0.05})));
  config.min_points = static_cast<int>(scene.object_indices.size());
  EXPECT_TRUE(ObjectCentres(scene, config).CentreAt(PixelOf(f, {0, 0, 0.05})));
}

TEST(CentreOfMassFactor, HalvesAtEachScaleAndIgnoresAMassAboveTheGraspPoint) {
  const CentreOfMassConfig c;
  EXPECT_DOUBLE_EQ(CentreOfMassFactor(Eigen::Vector3d::Zero(), c), 1.0);
  EXPECT_DOUBLE_EQ(CentreOfMassFactor({c.scale_x, 0, 0}, c), 0.5);
  EXPECT_DOUBLE_EQ(CentreOfMassFactor({0, -c.scale_y, 0}, c), 0.5);
  EXPECT_DOUBLE_EQ(CentreOfMassFactor({0, 0, c.scale_z}, c), 0.5);
  EXPECT_DOUBLE_EQ(CentreOfMassFactor({0, 0, -0.2}, c), 1.0);  // grasp point below the centre
  EXPECT_DOUBLE_EQ(CentreOfMassFactor({c.scale_x, c.scale_y, c.scale_z}, c), 0.25);
}

// A bar lying along y_W: the analytic model scores grasps across it the same
// all along it (the pads see the bar run past them either way), so only the
// centre of mass tells its middle from its ends.
TEST(PlannerCentreOfMass, FirstGraspOfALongBarIsTakenNearItsMiddle) {
  const SyntheticFrame f = RenderFrame(SyntheticScene{{MakeBox({0.04, 0.26, 0.04}, 0.02, 0.01)}},
                                       StraightDownCamera(kCameraHeight));
  PlannerConfig config;
  config.num_workers = 1;
  config.method = Method::kTopDown;
  const auto along_bar = [](const Grasp6& g) { return std::abs(g.X_WG.translation().y() - 0.01); };
  const PlanResult plain = Planner(config).Plan(f.image, &f.X_WC);
  config.centre_of_mass.enabled = true;
  const PlanResult ranked = Planner(config).Plan(f.image, &f.X_WC);
  ASSERT_EQ(plain.status, PlanStatus::kOk) << plain.message;
  ASSERT_EQ(ranked.status, PlanStatus::kOk) << ranked.message;
  ASSERT_GE(plain.grasps.size(), 3u);
  ASSERT_GE(ranked.grasps.size(), 3u);
  double plain_farthest = 0;
  for (const Grasp6& g : plain.grasps) plain_farthest = std::max(plain_farthest, along_bar(g));
  EXPECT_GT(plain_farthest, 0.04) << "quality alone ranks grasps away from the middle too";
  EXPECT_LT(along_bar(ranked.grasps[0]), 0.02) << ranked.grasps[0].X_WG.translation().transpose();
  // Nearer the middle first, as far as the qualities are alike.
  for (std::size_t i = 1; i < ranked.grasps.size(); ++i) {
    EXPECT_LE(along_bar(ranked.grasps[0]), along_bar(ranked.grasps[i]) + 1e-9) << i;
  }
}

}  // namespace
}  // namespace gads
