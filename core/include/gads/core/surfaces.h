#pragma once
/// @file
/// A frame's object points split into surfaces: 4-connected pixels whose
/// depths differ by less than a step. Objects are cut from each other, and
/// from a container's floor, by the depth step at their edges. Used by the
/// container test (containers.h) and the centre-of-mass estimate
/// (centre_of_mass.h).

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace gads {

/// Per-pixel work buffers of SplitIntoSurfaces, reused from frame to frame.
/// Only the entries of the frame's object pixels are initialised and read,
/// so a call costs in proportion to the object points, not to the frame.
/// Not thread-safe; holds no result.
struct SurfaceScratch {
  std::vector<int> parent;  ///< union-find parent of each object pixel
  std::vector<int> slot;    ///< surface index of each union-find root, -1 none
};

/// The object pixels `object_indices` (row-major indices into `points_C`,
/// the organized cloud of `width` columns; 255 in `mask`, CV_8UC1 of the
/// cloud's size) grouped into surfaces: 4-neighbours join when their camera
/// depths z_C differ by less than `depth_jump` [m]. Each surface is a list of
/// pixel indices, in the order of `object_indices`; surfaces are ordered by
/// their first pixel. All arguments are borrowed for the call; `scratch`
/// (not null) holds the work buffers.
std::vector<std::vector<int>> SplitIntoSurfaces(const std::vector<Eigen::Vector3f>& points_C, int width,
                                                const std::vector<int>& object_indices, const cv::Mat& mask,
                                                double depth_jump, SurfaceScratch* scratch);

}  // namespace gads
