// SPDX-License-Identifier: BSD-3-Clause
// The figures' legends match what each figure draws, and the depth preview
// is a viewable 8-bit colour picture (client/src/visualize.h).
#include "visualize.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/synthetic_scene.h"
#include "test_util.h"

namespace gads::cli {
namespace {

bool Has(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines) {
    if (l.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(Legends, SeedsFigureNamesSeedsAndSupportNotThePlansQualityOrCem) {
  std::vector<DirectionSeed> seeds(3);
  seeds[0].support = 12;
  seeds[1].support = 40;
  seeds[2].support = 7;
  const auto lines = SeedsPolarLegend(seeds);
  EXPECT_TRUE(Has(lines, "3 seed directions")) << lines[0];
  EXPECT_TRUE(Has(lines, "support 7 (blue) .. 40 (red)")) << lines[1];
  EXPECT_FALSE(Has(lines, "quality"));
  EXPECT_FALSE(Has(lines, "CEM"));
}

TEST(Legends, PlanPolarLegendSaysCemOnlyWhenThereAreCemIterations) {
  std::vector<EvaluatedDirection> d = {{{0, 0.1}, 0.25, 0}, {{1, 0.2}, 0.75, 0}};
  auto lines = PlanPolarLegend(d, false);
  EXPECT_FALSE(Has(lines, "CEM"));
  EXPECT_TRUE(Has(lines, "quality 0.250 (blue) .. 0.750 (red)"));
  EXPECT_FALSE(Has(lines, "cross"));
  d.push_back({{2, 0.3}, 0.5, 1});
  lines = PlanPolarLegend(d, true);
  EXPECT_TRUE(Has(lines, "ringed: CEM"));
  EXPECT_TRUE(Has(lines, "cross: chosen direction"));
  // Equal qualities say so instead of a range "q .. q".
  lines = PlanPolarLegend({{{0, 0.1}, 1.0, 0}, {{1, 0.1}, 1.0, 0}}, false);
  EXPECT_TRUE(Has(lines, "quality 1.000 (all equal)"));
  EXPECT_FALSE(Has(lines, ".."));
}

TEST(Legends, PlanViewLegendNamesGraspsTwoToN) {
  PlanResult r;
  r.grasps.resize(4);
  EXPECT_TRUE(Has(PlanViewLegend(r), "green: best grasp, red: grasps 2-4"));
  r.grasps.resize(2);
  EXPECT_TRUE(Has(PlanViewLegend(r), "green: best grasp, red: grasp 2"));
  EXPECT_FALSE(Has(PlanViewLegend(r), "2-2"));
  r.grasps.resize(1);
  const auto one = PlanViewLegend(r);
  EXPECT_TRUE(Has(one, "green: best grasp"));
  EXPECT_TRUE(Has(one, "yellow arrows: approach"));
  EXPECT_FALSE(Has(one, "red"));
}

// The input panel's overlay names every kind of point it tints, with its count, and the
// table's extent.
TEST(Legends, SceneOverlayNamesWhatItDraws) {
  const testing::SyntheticFrame f = testing::RenderFrame(
      SyntheticScene{{testing::MakeBox({0.06, 0.08, 0.05})}}, StraightDownCamera(0.7));
  SceneConfig config;
  SelfMask self;
  self.min_C = {-1.0, 0.0, 0.0};
  self.max_C = {1.0, 1.0, 1.0};  // the box's lower half in the image
  config.self_mask = self;
  const Scene scene = AnalyzeScene(f.image, &f.X_WC, config);
  ASSERT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  ASSERT_GT(scene.excluded.self, 0);
  cv::Mat image(f.image.depth.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  const std::vector<std::string> legend = DrawSceneOverlay(scene, &image);
  EXPECT_TRUE(Has(legend, "green: objects (" + std::to_string(scene.object_indices.size()) + " points)"));
  EXPECT_TRUE(Has(legend, "magenta: self mask (" + std::to_string(scene.excluded.self) + " points)"));
  EXPECT_TRUE(Has(legend, "white outline: the table's observed extent"));
  EXPECT_FALSE(Has(legend, "orange"));
  EXPECT_GT(cv::countNonZero(image.reshape(1)), 0);
}

TEST(DepthPreview, IsEightBitColourWithTheMetreRangeAndAtLeast320Wide) {
  cv::Mat1f depth(100, 200, 0.0f);
  depth(cv::Rect(10, 10, 50, 50)) = 0.5f;
  depth(cv::Rect(100, 10, 50, 50)) = 0.75f;
  const cv::Mat preview = RenderDepthPreview(depth);
  EXPECT_EQ(preview.type(), CV_8UC3);
  EXPECT_EQ(preview.cols, 320);
  EXPECT_EQ(preview.rows, 160 + 16 + 24);
  EXPECT_EQ(DepthPreviewLegend(0.5, 0.75, true), "depth 0.500 m (bright) .. 0.750 m (dark); black: none");
  EXPECT_EQ(DepthPreviewLegend(0, 0, false), "depth: no valid pixels");
  EXPECT_EQ(RenderDepthPreview(cv::Mat1f(10, 400, 0.0f)).type(), CV_8UC3);  // nothing valid: still a picture
  EXPECT_EQ(ColorPreviewPath("out/v.png"), "out/v.color.png");
  EXPECT_EQ(ColorPreviewPath("v.npy"), "v.color.png");
}

}  // namespace
}  // namespace gads::cli
