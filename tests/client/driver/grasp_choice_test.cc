// gads-driver's grasp choice (client/driver/grasp_choice.h): the plan's
// grasp when in reach, else the first reachable alternative, else none.
#include "grasp_choice.h"

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/lcm_client/lcm_convert.h"

namespace gads::driver {
namespace {

// A top-down grasp (z_G = -z_W) at p_WG, as its message.
grasp_t TopDownGraspAt(const Eigen::Vector3d& p_WG, double quality) {
  Grasp6 g;
  g.X_WG = Pose::Identity();
  g.X_WG.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  g.X_WG.translation() = p_WG;
  g.quality = quality;
  return GraspToLcm(g);
}

alternative_t AlternativeAt(const Eigen::Vector3d& p_WG, double quality) {
  alternative_t a{};
  a.grasp = TopDownGraspAt(p_WG, quality);
  a.X_WV = PoseToLcm(Pose::Identity());
  return a;
}

ReachCheck SphereOfHalfAMetre() {
  ReachCheck reach;
  reach.radius = 0.5;
  reach.p_WB = Eigen::Vector3d(0, 0, 0);
  reach.pregrasp_offset = 0.1;
  return reach;
}

TEST(DriverGraspChoice, ReachableGraspIsExecutedItself) {
  const grasp_t first = TopDownGraspAt({0.3, 0, 0}, 0.9);
  const auto choice = ChooseGrasp(first, {AlternativeAt({0.1, 0, 0}, 0.8)}, SphereOfHalfAMetre());
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->alternative, 0);
  EXPECT_DOUBLE_EQ(choice->grasp.quality, 0.9);
}

TEST(DriverGraspChoice, OutOfReachFallsBackToFirstReachableAlternative) {
  const grasp_t first = TopDownGraspAt({0.8, 0, 0}, 0.9);
  const std::vector<alternative_t> alternatives = {AlternativeAt({0.0, 0.7, 0}, 0.8),
                                                   AlternativeAt({0.2, 0.1, 0}, 0.7),
                                                   AlternativeAt({0.1, 0, 0}, 0.6)};
  const auto choice = ChooseGrasp(first, alternatives, SphereOfHalfAMetre());
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->alternative, 2);  // alternatives[1]: the first one in reach
  EXPECT_DOUBLE_EQ(choice->grasp.quality, 0.7);
  EXPECT_DOUBLE_EQ(choice->grasp.X_WG.position[0], 0.2);
}

TEST(DriverGraspChoice, PregraspPoseMustBeInReachToo) {
  ReachCheck reach = SphereOfHalfAMetre();
  // The grasp at 0.45 m is inside, its pre-grasp 0.1 m above it is at 0.55 m.
  const grasp_t first = TopDownGraspAt({0, 0, 0.45}, 0.9);
  EXPECT_FALSE(reach.Reachable(LcmToPose(first.X_WG, "X_WG")));
  const auto choice = ChooseGrasp(first, {AlternativeAt({0, 0, 0.3}, 0.5)}, reach);
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->alternative, 1);
}

TEST(DriverGraspChoice, NothingInReachIsNone) {
  const grasp_t first = TopDownGraspAt({0.8, 0, 0}, 0.9);
  EXPECT_FALSE(ChooseGrasp(first, {AlternativeAt({0, -0.9, 0}, 0.8)}, SphereOfHalfAMetre()));
  EXPECT_FALSE(ChooseGrasp(first, {}, SphereOfHalfAMetre()));
}

TEST(DriverGraspChoice, ZeroRadiusReachesEverything) {
  const ReachCheck unlimited;  // radius 0
  const auto choice = ChooseGrasp(TopDownGraspAt({100, 0, 0}, 0.9), {}, unlimited);
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->alternative, 0);
}

TEST(DriverGraspChoice, InvalidReachNamesTheField) {
  ReachCheck reach;
  reach.radius = -1;
  std::string error;
  EXPECT_FALSE(reach.IsValid(&error));
  EXPECT_NE(error.find("reach_radius = -1"), std::string::npos) << error;
}

TEST(DriverGraspChoice, InvalidAlternativePoseThrowsNamingIt) {
  std::vector<alternative_t> alternatives = {AlternativeAt({0.1, 0, 0}, 0.8)};
  alternatives[0].grasp.X_WG.quaternion_wxyz[0] = 5;  // not a unit quaternion
  try {
    ChooseGrasp(TopDownGraspAt({0.8, 0, 0}, 0.9), alternatives, SphereOfHalfAMetre());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("alternatives[0]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gads::driver
