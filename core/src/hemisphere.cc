#include "gads/core/hemisphere.h"

#include <cmath>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

bool HemisphereConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.NonNegative("center_height", center_height);
  return c.ok();
}

Eigen::Matrix3d VirtualCameraRotation(const ApproachDirection& v) {
  // Straight-down camera: x_V0 = x_T, y_V0 = -y_T, z_V0 = -z_T.
  const Eigen::Matrix3d R_TV0 = Eigen::Vector3d(1, -1, -1).asDiagonal();
  // Tilt about the horizontal axis perpendicular to the azimuth. At phi = 0
  // this is the identity for every theta, so the pose is continuous in v.
  const Eigen::Vector3d axis_T(-std::sin(v.theta), std::cos(v.theta), 0.0);
  return Eigen::AngleAxisd(v.phi, axis_T).toRotationMatrix() * R_TV0;
}

Hemisphere::Hemisphere(const Pose& X_TC, const HemisphereConfig& config) {
  ThrowIfInvalid(config, "hemisphere");
  center_T_ = Eigen::Vector3d(0, 0, config.center_height);
  const Eigen::Vector3d p_TC = X_TC.translation();
  radius_ = (p_TC - center_T_).norm();
  GADS_THROW_UNLESS(p_TC.z() > config.center_height && radius_ > 1e-3,
                    "hemisphere: camera height " << p_TC.z()
                        << " m must exceed the hemisphere centre height d = "
                        << config.center_height << " m");
}

Pose Hemisphere::CameraPose(const ApproachDirection& v) const {
  return CameraPoseAtRadius(v, radius_);
}

Pose Hemisphere::CameraPoseAtRadius(const ApproachDirection& v, double radius) const {
  Pose X_TV = Pose::Identity();
  X_TV.linear() = VirtualCameraRotation(v);
  X_TV.translation() = center_T_ + radius * DirectionToUnitVector(v);
  return X_TV;
}

}  // namespace gads
