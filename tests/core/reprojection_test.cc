#include <cmath>

#include <gtest/gtest.h>

#include "gads/core/hemisphere.h"
#include "gads/core/reprojection.h"
#include "gads/core/scene.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::RenderFrame;

constexpr double kPhi = M_PI / 7;

Scene AnalyzeStraightDown(const testing::SyntheticFrame& frame) {
  Scene scene = AnalyzeScene(frame.image, nullptr, SceneConfig{});
  EXPECT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  return scene;
}

TEST(Reprojection, IdentityAtTheTopForAStraightDownCamera) {
  SyntheticScene world;
  world.objects.push_back(MakeBox({0.05, 0.07, 0.06}, 0.03, -0.02, 0.4));
  world.objects.push_back(testing::MakeSphere(0.06, -0.1, 0.05));
  const auto frame = RenderFrame(world, StraightDownCamera(0.7));
  const Scene scene = AnalyzeStraightDown(frame);
  ReprojectionConfig config;
  config.width = 0;  // keep the input size
  config.height = 0;
  const Reprojector reprojector(scene, config);
  EXPECT_EQ(reprojector.intrinsics(), frame.image.intrinsics);
  const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
  ReprojectionScratch scratch;
  cv::Mat out;
  reprojector.Render(hemisphere.CameraPose({0.0, 0.0}), &scratch, &out);
  ASSERT_EQ(out.size(), frame.image.depth.size());
  int compared = 0;
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      const float z = frame.image.depth.at<float>(v, u);
      if (z <= 0) continue;
      ASSERT_NEAR(out.at<float>(v, u), z, 1e-5) << u << "," << v;
      ++compared;
    }
  }
  EXPECT_EQ(compared, out.rows * out.cols);
}

// The top face of a known box seen from phi = pi/7 lands where geometry
// says: compare with a direct ray-cast from the virtual camera.
TEST(Reprojection, BoxAtInclinationLandsWhereGeometrySays) {
  SyntheticScene world;
  const double height = 0.06;
  world.objects.push_back(MakeBox({0.05, 0.05, height}, 0.02, 0.01, 0.3));
  const auto frame = RenderFrame(world, StraightDownCamera(0.7));
  const Scene scene = AnalyzeStraightDown(frame);
  // Pure projection (no hole filling, which would dilate the top face over
  // the unseen side face by up to the fill radius).
  ReprojectionConfig config;  // 256 x 256
  config.hole_fill_radius = 0;
  const Reprojector reprojector(scene, config);
  const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
  for (double theta : {0.0, 1.3, 4.0}) {
    const Pose X_TV = hemisphere.CameraPose({theta, kPhi});
    ReprojectionScratch scratch;
    cv::Mat out;
    reprojector.Render(X_TV, &scratch, &out);
    const Pose X_WV = scene.X_WT() * X_TV;  // W = T here
    const auto truth = RenderSyntheticScene(world, reprojector.intrinsics(), X_WV);
    // Top-face pixels: back-projected points at the box height.
    auto top_centroid = [&](const cv::Mat& depth, int* count) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      *count = 0;
      for (int v = 0; v < depth.rows; ++v) {
        for (int u = 0; u < depth.cols; ++u) {
          const float z = depth.at<float>(v, u);
          if (z <= 0) continue;
          const Eigen::Vector3d p_W = X_WV * reprojector.intrinsics().Backproject(u, v, z);
          if (std::abs(p_W.z() - height) < 0.003) {
            sum += Eigen::Vector2d(u, v);
            ++*count;
          }
        }
      }
      return Eigen::Vector2d(sum / std::max(*count, 1));
    };
    int n_out = 0, n_truth = 0;
    const Eigen::Vector2d c_out = top_centroid(out, &n_out);
    const Eigen::Vector2d c_truth = top_centroid(truth.depth, &n_truth);
    ASSERT_GT(n_truth, 50);
    EXPECT_NEAR(n_out, n_truth, 0.1 * n_truth) << theta;
    EXPECT_LT((c_out - c_truth).norm(), 0.5) << "theta " << theta;  // sub-pixel
    // The top-face centre point itself.
    const Eigen::Vector3d p_V = X_WV.inverse() * Eigen::Vector3d(0.02, 0.01, height);
    const Eigen::Vector2d uv = reprojector.intrinsics().Project(p_V);
    EXPECT_NEAR(out.at<float>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x()))),
                p_V.z(), 2e-3);
  }
}

TEST(Reprojection, HolesAreFilledFromNeighbours) {
  SyntheticScene world;
  world.objects.push_back(MakeBox({0.06, 0.06, 0.05}));
  auto frame = RenderFrame(world, StraightDownCamera(0.7));
  // Knock out isolated pixels on the box top.
  cv::Mat& d = frame.image.depth;
  // The box top spans about u, v in [296, 344] x [216, 264].
  for (int v = 222; v < 260; v += 3) {
    for (int u = 302; u < 340; u += 3) d.at<float>(v, u) = 0.0f;
  }
  const Scene scene = AnalyzeStraightDown(frame);
  ReprojectionConfig config;
  config.width = 0;
  config.height = 0;
  config.fill_with_table = false;  // holes must be filled by neighbours alone
  const Reprojector reprojector(scene, config);
  ReprojectionScratch scratch;
  cv::Mat out;
  reprojector.Render(scene.X_TC(), &scratch, &out);
  for (int v = 222; v < 260; v += 3) {
    for (int u = 302; u < 340; u += 3) {
      EXPECT_NEAR(out.at<float>(v, u), 0.65f, 1e-4) << u << "," << v;
    }
  }
}

TEST(Reprojection, UnseenTableIsFilledWithThePlane) {
  SyntheticScene world;
  world.objects.push_back(MakeBox({0.05, 0.05, 0.10}));
  const auto frame = RenderFrame(world, StraightDownCamera(0.6));
  const Scene scene = AnalyzeStraightDown(frame);
  ReprojectionConfig config;
  config.fill_with_table = true;  // the paper's Algorithm 1 (not the default)
  const Reprojector reprojector(scene, config);
  const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
  const Pose X_TV = hemisphere.CameraPose({0.5, kPhi});
  ReprojectionScratch scratch;
  cv::Mat out;
  reprojector.Render(X_TV, &scratch, &out);
  // Empty table seen from the same virtual camera.
  const auto table_only = RenderSyntheticScene(SyntheticScene{}, reprojector.intrinsics(), X_TV);
  const auto truth = RenderSyntheticScene(world, reprojector.intrinsics(), X_TV);
  int zero = 0, table_pixels = 0, off_by_more_than_2mm = 0, off_by_more_than_8mm = 0;
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      if (out.at<float>(v, u) == 0) ++zero;
      if (truth.object_id.at<uint16_t>(v, u) == 0) {
        // Every pixel that sees the table in truth has table depth: seen
        // table from the cloud, unseen (the box's shadow, the view beyond
        // the input's field of view) from the plane.
        // (Nearest-neighbour filling copies a neighbour up to 2 px away: a
        // few mm on a tilted table; a missing fill would be off by > 5 cm.)
        const float error = std::abs(out.at<float>(v, u) - table_only.depth.at<float>(v, u));
        if (error > 8e-3) ++off_by_more_than_8mm;
        if (error > 2e-3) ++off_by_more_than_2mm;
        ++table_pixels;
      }
    }
  }
  EXPECT_EQ(zero, 0);
  EXPECT_GT(table_pixels, 40000);
  EXPECT_LT(off_by_more_than_2mm, table_pixels / 100);
  EXPECT_LT(off_by_more_than_8mm, table_pixels / 1000) << "box-edge pixels only";
}

TEST(Reprojection, RenderAllocatesNothingAfterTheFirstCall) {
  SyntheticScene world;
  world.objects.push_back(MakeBox({0.05, 0.05, 0.05}));
  const auto frame = RenderFrame(world, StraightDownCamera(0.7));
  const Scene scene = AnalyzeStraightDown(frame);
  const Reprojector reprojector(scene, ReprojectionConfig{});
  const Hemisphere hemisphere(scene.X_TC(), HemisphereConfig{});
  ReprojectionScratch scratch;
  cv::Mat out;
  reprojector.Render(hemisphere.CameraPose({0, 0.2}), &scratch, &out);
  const uchar* zbuf = scratch.depth.data;
  const uchar* data = out.data;
  for (int i = 0; i < 5; ++i) reprojector.Render(hemisphere.CameraPose({i * 1.0, 0.3}), &scratch, &out);
  EXPECT_EQ(scratch.depth.data, zbuf);
  EXPECT_EQ(out.data, data);
  EXPECT_EQ(out.rows, 256);
  EXPECT_EQ(out.cols, 256);
}

TEST(ReprojectionConfig, NamesTheViolatedField) {
  ReprojectionConfig c;
  c.input_stride = -1;
  std::string error;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("input_stride"), std::string::npos);
}

}  // namespace
}  // namespace gads
