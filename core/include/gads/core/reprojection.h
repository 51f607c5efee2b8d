#pragma once
/// @file
/// Algorithm 1's re-projection: the observed cloud seen from a virtual
/// camera. A Reprojector is built once per frame and is immutable; each
/// worker owns a ReprojectionScratch so rendering allocates nothing after
/// the first call.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/pose.h"
#include "gads/core/scene.h"

namespace gads {

/// Re-projection parameters.
struct ReprojectionConfig {
  int width = 256;            ///< virtual image width [px], > 0 (0: input's)
  int height = 256;           ///< virtual image height [px], > 0 (0: input's)
  int hole_fill_radius = 2;   ///< nearest-neighbour fill radius [px], >= 0
  /// true: holes left after the neighbour fill get the table plane's depth
  /// (Algorithm 1 as the paper gives it). false (default): they stay 0,
  /// unknown, which the quality model never takes for free space (a grasp
  /// with an unknown pixel in its jaws or fingers scores 0). In a tilted view
  /// the sides the input camera never saw are such holes; filled with the
  /// table they invented room for fingers. Chosen by the views study of
  /// docs/results.md ("Honest virtual views").
  bool fill_with_table = false;
  /// Input decimation: 0 (auto) keeps every point at depth discontinuities
  /// and, on smooth surfaces, every floor(input / output size)-th column and
  /// row (so a view at the input's distance still gets >= 1 point per pixel;
  /// no decimation when the output is as large as the input). n >= 1: every
  /// n-th input row and column, everywhere.
  int input_stride = 0;

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// Per-worker buffers for Reprojector::Render (owned by the worker).
struct ReprojectionScratch {
  cv::Mat depth;     ///< CV_32FC1 z-buffer [m], +inf = empty (work buffer only)
  cv::Mat labels;    ///< CV_8UC1 label of each z-buffer pixel's point (labelled renders only)
  /// CV_32SC1 labelled z-buffer: each pixel's nearest depth with its label in the lowest bit
  /// (labelled renders only; work buffer).
  cv::Mat keys;
};

/// Renders virtual depth maps of one scene.
class Reprojector {
 public:
  /// Copies the valid points of `scene` (status must not be kNoTable:
  /// InvariantError; callers check the status first).
  /// `virtual_intrinsics`: camera matrix of the virtual view; nullptr means
  /// the input intrinsics scaled to config's size.
  /// `label_objects`: also keep, per point, whether it is one of the
  /// scene's object points (scene.object_mask), for RenderLabels().
  Reprojector(const Scene& scene, const ReprojectionConfig& config,
              const CameraIntrinsics* virtual_intrinsics = nullptr,
              bool label_objects = false);

  /// Renders the depth map seen by a camera at X_TV (pose in T) into `out`
  /// (CV_32FC1 metres, 0 where nothing and no table is seen): z-buffer
  /// (nearest wins), nearest-neighbour hole filling within the radius, then
  /// the table plane's depth along each remaining pixel's ray. `out` must
  /// not alias scratch->depth. No allocation once scratch and out are sized.
  /// `scratch` and `out` (borrowed, caller-owned) must not be null; a null
  /// or aliased one is an InvariantError.
  void Render(const Pose& X_TV, ReprojectionScratch* scratch,
              cv::Mat* out) const;

  /// Render() that also writes `labels` (CV_8UC1, borrowed, not null): 255
  /// where the visible point (or the point a hole was filled from) is an
  /// object point of the scene, 0 elsewhere and on the table fill. The
  /// depth written is the same as Render()'s. InvariantError unless the
  /// re-projector was built with label_objects.
  void RenderLabelled(const Pose& X_TV, ReprojectionScratch* scratch, cv::Mat* out,
                      cv::Mat* labels) const;

  /// True when built with label_objects.
  bool labelled() const { return labelled_; }

  /// Intrinsics of the virtual camera.
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// Pose of the scene's table frame T in the world (scene.X_WT()).
  const Pose& X_WT() const { return X_WT_; }
  /// Number of points re-projected per view.
  int num_points() const { return static_cast<int>(points_T_.size() / 3); }

 private:
  ReprojectionConfig config_;
  CameraIntrinsics intrinsics_;
  Pose X_WT_ = Pose::Identity();  // the scene's table in the world
  // Render and RenderLabelled (labels null: depth only), arguments checked.
  void RenderInto(const Pose& X_TV, ReprojectionScratch* scratch, cv::Mat* out,
                  cv::Mat* labels) const;
  // The z-buffer of Render; with `labels` (labelled renders) each pixel also
  // takes the label of its nearest point.
  void ZBuffer(const Pose& X_VT, float* zbuf, std::uint8_t* labels) const;
  // The labelled z-buffer: each pixel's nearest depth and its point's label, by a branch-free
  // min over keys (the depth's bits with the label in the lowest one), into zbuf and labels.
  void LabelledZBuffer(const Pose& X_VT, std::uint32_t* keys, float* zbuf, std::uint8_t* labels) const;
  // Calls visit(point index, pixel index, depth in V) for every point that projects into the
  // view (in front of it, inside the image).
  template <typename Visit>
  void ForEachProjectedPoint(const Pose& X_VT, Visit visit) const;
  // Hole filling and table fill from the z-buffer into `out` (and labels).
  void Fill(const Pose& X_VT, const float* zbuf, const std::uint8_t* zlabels, cv::Mat* out,
            cv::Mat* labels) const;

  std::vector<float> points_T_;  // xyz interleaved, table frame
  bool labelled_ = false;             // built with label_objects
  std::vector<std::uint8_t> labels_;  // per point: 255 object point, 0 not (labelled only)
  std::vector<std::array<int, 2>> fill_offsets_;  // (du, dv), nearest first
};

}  // namespace gads
