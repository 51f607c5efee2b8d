#pragma once
/// @file
/// Pictures a person reads at a glance: depth maps in colour
/// (gads::ColorizeDepth, gads/core/colormap.h), grasps drawn as two jaws with
/// an approach arrow, quality heat-maps and the evaluated directions on a
/// polar plot.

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

/// The --vis figure of `gads plan`: input depth with the grasp, the chosen
/// view with its quality heat-map and grasp, and the polar direction plot.
/// `X_WC`: pose of the input camera in the plan's world frame.
cv::Mat RenderPlanFigure(const PlanResult& result, const DepthImage& input,
                         const Pose& X_WC, const PlannerConfig& config);

/// The --vis figure of `gads seeds`: the seeds' source points and their
/// normals drawn over the depth image, plus the polar plot of directions.
cv::Mat RenderSeedsFigure(const Scene& scene, const std::vector<DirectionSeed>& seeds,
                          double phi_max);

}  // namespace gads::cli
