#pragma once
/// @file
/// The viewing hemisphere over the table (paper Fig. 2) and the virtual
/// camera pose for an approach direction. Conventions: docs/frames.md.

#include <string>

#include "gads/core/direction.h"
#include "gads/core/pose.h"

namespace gads {

/// Hemisphere parameters.
struct HemisphereConfig {
  double center_height = 0.05;  ///< d: centre raised above the table [m], >= 0

  /// Checks center_height is finite and >= 0.
  bool IsValid(std::string* error) const;
};

/// The hemisphere: centre c = (0, 0, d) in T (above the point where the input
/// camera's optical axis meets the table), radius r = |p_TC - c| (the input
/// camera lies on it). Immutable.
class Hemisphere {
 public:
  /// `X_TC`: input camera in the table frame. Throws InputError when the
  /// camera is not above the centre (radius <= 0 or camera below c).
  Hemisphere(const Pose& X_TC, const HemisphereConfig& config);

  /// Pose X_TV of the virtual camera for v: at c + r u(v), looking at c; its
  /// rotation is the straight-down camera R_TV0 = [x_T, -y_T, -z_T] tilted by
  /// phi about the horizontal axis a = (-sin theta, cos theta, 0).
  Pose CameraPose(const ApproachDirection& v) const;

  /// Same as CameraPose with another radius (e.g. a second-sight standoff).
  Pose CameraPoseAtRadius(const ApproachDirection& v, double radius) const;

  /// Centre c in T [m].
  const Eigen::Vector3d& center_T() const { return center_T_; }
  /// Radius r [m].
  double radius() const { return radius_; }

 private:
  Eigen::Vector3d center_T_;
  double radius_ = 0.0;
};

/// Rotation of the virtual camera for v (see Hemisphere::CameraPose).
Eigen::Matrix3d VirtualCameraRotation(const ApproachDirection& v);

}  // namespace gads
