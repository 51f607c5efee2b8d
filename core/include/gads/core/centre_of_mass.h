#pragma once
/// @file
/// The centre of mass of the object under a grasp, estimated from one depth
/// frame, and the factor by which it re-ranks a plan's final grasps
/// (issue 9, item 3; docs/quality-model.md, "Centre of mass").
///
/// Why. In the simulator's records a grasp fails in the lift or closes on
/// nothing mostly when the object's centre of mass lies far from the grasp:
/// along the closing axis x_G (the jaws take a part of the object and it
/// turns out of them) or below a grasp point high on a tall object (docs/
/// results.md). One 2.5-D view cannot see an object's mass, so this is an
/// estimate: the object is the surface (surfaces.h) that holds the grasp
/// centre's pixel, and its mass the solid between that surface and the
/// table, of uniform density.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gads/core/pose.h"
#include "gads/core/scene.h"

namespace gads {

/// Parameters of the centre-of-mass ranking (SI units; YAML
/// `planner.centre_of_mass`).
struct CentreOfMassConfig {
  /// true: the final grasps of a view are ordered by quality times
  /// CentreOfMassFactor; false: by quality alone.
  bool enabled = false;
  double depth_jump = 0.01;  ///< 4-neighbours this far apart in depth belong to different objects [m], > 0
  double scale_x = 0.02;     ///< centre of mass this far off along the closing axis x_G halves the factor [m], > 0
  double scale_y = 0.05;     ///< ... along the pads y_G [m], > 0
  double scale_z = 0.03;     ///< ... below the grasp point along the approach z_G [m], > 0 (above: no penalty)
  int min_points = 30;       ///< smaller surfaces have no estimate (factor 1), >= 1

  /// Checks every bound above (gads::Checker); names the violated field.
  bool IsValid(std::string* error) const;
};

/// The object surfaces of one frame, each with its estimated centre of
/// mass in the table frame T: the centroid of the columns from each surface
/// point down to the table, a column weighted by its height times the
/// square of its camera depth (the pixel's footprint). Immutable once built;
/// holds copies of what it needs, nothing borrowed.
class ObjectCentres {
 public:
  /// Splits `scene`'s object points (borrowed for the call; needs a table:
  /// status other than kNoTable) into surfaces of config.depth_jump.
  ObjectCentres(const Scene& scene, const CentreOfMassConfig& config);

  /// p_TCm [m] of the surface at pixel `pixel` of the input image, or of
  /// the nearest surface pixel within kSearchRadius pixels (the grasp
  /// centre can project between two points of a thin part); nullopt when
  /// there is none or its surface has fewer than min_points points.
  std::optional<Eigen::Vector3d> CentreAt(const Eigen::Vector2d& pixel) const;

  /// Surfaces found (with or without an estimate).
  int size() const { return static_cast<int>(p_TCm_.size()); }

  /// Search radius of CentreAt [px].
  static constexpr int kSearchRadius = 3;

 private:
  int width_ = 0, height_ = 0;
  std::vector<int> label_;                          // per pixel: surface index, -1 none
  std::vector<std::optional<Eigen::Vector3d>> p_TCm_;  // per surface
};

/// The ranking factor in (0, 1] of a grasp whose target's centre of mass is
/// p_GCm in the gripper frame G (x_G closing axis, y_G along the pads, z_G
/// the approach): 1 / (1 + (x/scale_x)^2 + (y/scale_y)^2 + (max(0, z)/scale_z)^2).
double CentreOfMassFactor(const Eigen::Vector3d& p_GCm, const CentreOfMassConfig& config);

}  // namespace gads
