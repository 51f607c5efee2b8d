#pragma once
/// @file
/// Pictures a person reads at a glance: depth maps in colour
/// (gads::ColorizeDepth, gads/core/colormap.h), grasps drawn as two jaws with
/// an approach arrow, quality heat-maps and the evaluated directions on a
/// polar plot. Every figure carries its own legend (the *Legend functions
/// return its lines, so tests can check them).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "gads/core/seeds.h"

namespace gads::cli {

/// Draws a grasp (gripper frame G in camera C at X_CG) into a BGR image of
/// that camera: two jaws (finger pads) and the approach arrow.
void DrawGrasp(const CameraIntrinsics& k, const Pose& X_CG, double width,
               const GripperConfig& gripper, const cv::Scalar& color, cv::Mat* image);

/// Legend of the plan figure's polar plot: what the radius, fill, rings,
/// colours (the quality range of `directions`) and the cross mean.
std::vector<std::string> PlanPolarLegend(const std::vector<EvaluatedDirection>& directions,
                                         bool has_best);

/// Legend of the plan figure's middle panel (the chosen view): direction,
/// top-k quality, the heat-map, and the grasps drawn (best in green, 2..N in
/// red when there are several).
std::vector<std::string> PlanViewLegend(const PlanResult& result);

/// Legend of the seeds figure's polar plot: seed directions coloured by
/// their support (normals in the ball or bin), not by quality.
std::vector<std::string> SeedsPolarLegend(const std::vector<DirectionSeed>& seeds);

/// The --vis figure of `gads plan`: input depth with the grasp, the chosen
/// view with its quality heat-map and grasps, and the polar direction plot.
/// `X_WC`: pose of the input camera in the plan's world frame. `scene`
/// (borrowed; null: none): the frame's scene analysis, drawn over the input
/// depth: the objects, the points above the table that are no objects (by
/// reason), the containers and the table's extent, each in the legend.
cv::Mat RenderPlanFigure(const PlanResult& result, const DepthImage& input,
                         const Pose& X_WC, const PlannerConfig& config,
                         const Scene* scene = nullptr);

/// Tints the pixels of `scene`'s objects, exclusions and containers on
/// `image` (the input's size, BGR) and outlines the table's extent; returns
/// the legend lines of what it drew.
std::vector<std::string> DrawSceneOverlay(const Scene& scene, cv::Mat* image);

/// The --vis figure of `gads seeds`: the seeds' source points and their
/// normals drawn over the depth image, plus the polar plot of directions.
cv::Mat RenderSeedsFigure(const Scene& scene, const std::vector<DirectionSeed>& seeds,
                          double phi_max);

/// The legend line of a depth preview: the metre range of the valid depths
/// (`valid` false: the map has none).
std::string DepthPreviewLegend(double near_m, double far_m, bool valid);

/// A viewable 8-bit picture (CV_8UC3) of a depth map [m] (CV_32FC1): the
/// colours of ColorizeDepth (nearest = bright), enlarged to at least 320 px
/// wide, over a colour bar labelled with the metre range (DepthPreviewLegend).
cv::Mat RenderDepthPreview(const cv::Mat& depth_m);

/// The path of the colour preview written beside a depth map:
/// "dir/v.png" -> "dir/v.color.png" (also for .npy).
std::string ColorPreviewPath(const std::string& depth_path);

}  // namespace gads::cli
