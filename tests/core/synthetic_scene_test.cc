#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::MakeSphere;
using testing::MakeUprightCylinder;

TEST(SyntheticScene, StraightDownDepthsAreExact) {
  SyntheticScene scene;
  scene.objects.push_back(MakeBox({0.04, 0.06, 0.05}, 0.1, 0.0));
  scene.objects.push_back(MakeSphere(0.06, -0.1, 0.0));
  scene.objects.push_back(MakeUprightCylinder(0.04, 0.08, 0.0, 0.1));
  const auto k = DefaultSyntheticIntrinsics();
  const Pose X_WC = StraightDownCamera(0.7);
  const auto render = RenderSyntheticScene(scene, k, X_WC);
  auto pixel_of = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector2d uv = k.Project(X_WC.inverse() * p_W);
    return cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  };
  // Table far from objects.
  const cv::Point table = pixel_of({0.2, -0.15, 0});
  EXPECT_NEAR(render.depth.at<float>(table), 0.7, 1e-5);
  EXPECT_EQ(render.object_id.at<uint16_t>(table), 0);
  // Box top, sphere apex, cylinder top.
  const cv::Point box = pixel_of({0.1, 0.0, 0.05});
  EXPECT_NEAR(render.depth.at<float>(box), 0.65, 1e-5);
  EXPECT_EQ(render.object_id.at<uint16_t>(box), 1);
  const cv::Point sphere = pixel_of({-0.1, 0.0, 0.06});
  EXPECT_NEAR(render.depth.at<float>(sphere), 0.64, 2e-4);
  EXPECT_EQ(render.object_id.at<uint16_t>(sphere), 2);
  const cv::Point cylinder = pixel_of({0.0, 0.1, 0.08});
  EXPECT_NEAR(render.depth.at<float>(cylinder), 0.62, 1e-5);
  EXPECT_EQ(render.object_id.at<uint16_t>(cylinder), 3);
}

TEST(SyntheticScene, TiltedCameraSeesTheBoxSide) {
  SyntheticScene scene;
  scene.objects.push_back(MakeBox({0.05, 0.05, 0.10}));
  const auto k = DefaultSyntheticIntrinsics();
  // Camera on the +x side, looking at the box centre: the +x face is visible.
  const Pose X_WC = LookAtCamera({0.5, 0, 0.35}, {0, 0, 0.05});
  const auto render = RenderSyntheticScene(scene, k, X_WC);
  const Eigen::Vector3d p_face(0.025, 0.0, 0.05);
  const Eigen::Vector3d p_C = X_WC.inverse() * p_face;
  const Eigen::Vector2d uv = k.Project(p_C);
  const cv::Point px(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  EXPECT_EQ(render.object_id.at<uint16_t>(px), 1);
  EXPECT_NEAR(render.depth.at<float>(px), p_C.z(), 2e-3);
}

TEST(SyntheticScene, ClutterIsReproducibleAndSeparated) {
  const auto a = MakeClutterScene(10, 0.15, 7);
  const auto b = MakeClutterScene(10, 0.15, 7);
  const auto c = MakeClutterScene(10, 0.15, 8);
  ASSERT_EQ(a.objects.size(), 10u);
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_TRUE(a.objects[i].X_WO.isApprox(b.objects[i].X_WO));
  }
  EXPECT_FALSE(a.objects[0].X_WO.isApprox(c.objects[0].X_WO));
}

TEST(SyntheticScene, LookAtCameraIsRollFree) {
  const Pose X = LookAtCamera({0.3, 0.2, 0.5}, {0, 0, 0});
  EXPECT_NEAR(X.linear().col(0).z(), 0.0, 1e-12);
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT(X.linear().col(1).z(), 0.0);  // image y points downward in the world
}

}  // namespace
}  // namespace gads
