#pragma once
/// @file
/// Analytic depth rendering of primitives on a table plane, for tests,
/// demos and benchmarks: exact depth by ray casting, so callers know the
/// ground truth (object ids per pixel, surface normals).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/pose.h"

namespace gads {

/// A primitive resting in the world frame W (table top is z_W = 0).
struct SyntheticObject {
  enum class Shape { kBox, kCylinder, kSphere };
  Shape shape = Shape::kBox;         ///< primitive type
  Pose X_WO = Pose::Identity();      ///< object frame O (centred) in W
  Eigen::Vector3d size{0.04, 0.04, 0.04};  ///< box: full extents; cylinder:
                                     ///< (diameter, diameter, length along z_O);
                                     ///< sphere: (diameter, -, -) [m]
};

/// A table plane z_W = 0 (infinite unless table_half_extent > 0) and objects.
struct SyntheticScene {
  std::vector<SyntheticObject> objects;  ///< objects, id = index + 1
  double table_half_extent = 0.0;  ///< > 0: table is a square of this half size
};

/// Rendered truth.
struct SyntheticRender {
  cv::Mat depth;      ///< CV_32FC1 metres, 0 where the ray hits nothing
  cv::Mat object_id;  ///< CV_16UC1: 0 table/nothing, i + 1 for objects[i]
};

/// Ray-casts `scene` from a camera at X_WC with `intrinsics`.
SyntheticRender RenderSyntheticScene(const SyntheticScene& scene,
                                     const CameraIntrinsics& intrinsics,
                                     const Pose& X_WC);

/// Camera looking straight down at the world origin from `height` metres:
/// x_C = x_W, y_C = -y_W, z_C = -z_W.
Pose StraightDownCamera(double height);

/// Camera at `position_W` looking at `target_W`, with its x axis horizontal
/// (roll-free); up is +z_W.
Pose LookAtCamera(const Eigen::Vector3d& position_W,
                  const Eigen::Vector3d& target_W);

/// A reproducible clutter of `count` boxes, cylinders and spheres of
/// graspable sizes, placed without overlap in a `half_extent` square.
SyntheticScene MakeClutterScene(int count, double half_extent,
                                std::uint64_t seed);

/// 640 x 480 intrinsics close to a PrimeSense / RealSense depth stream.
CameraIntrinsics DefaultSyntheticIntrinsics();

}  // namespace gads
