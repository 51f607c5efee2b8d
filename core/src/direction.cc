#include "gads/core/direction.h"

#include <algorithm>
#include <cmath>

namespace gads {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
}

double WrapTwoPi(double angle) {
  double a = std::fmod(angle, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a = 0.0;  // fmod rounding at exactly -0 / 2 pi
  return a;
}

Eigen::Vector3d DirectionToUnitVector(const ApproachDirection& v) {
  const double s = std::sin(v.phi);
  return {s * std::cos(v.theta), s * std::sin(v.theta), std::cos(v.phi)};
}

ApproachDirection UnitVectorToDirection(const Eigen::Vector3d& u_T) {
  const Eigen::Vector3d u = u_T.normalized();
  ApproachDirection v;
  v.phi = std::acos(std::clamp(u.z(), -1.0, 1.0));
  const double horizontal = std::hypot(u.x(), u.y());
  v.theta = horizontal > 1e-12 ? WrapTwoPi(std::atan2(u.y(), u.x())) : 0.0;
  return v;
}

Eigen::Vector2d DirectionToDisk(const ApproachDirection& v) {
  return {v.phi * std::cos(v.theta), v.phi * std::sin(v.theta)};
}

ApproachDirection DiskToDirection(const Eigen::Vector2d& disk) {
  ApproachDirection v;
  v.phi = disk.norm();
  v.theta = v.phi > 1e-12 ? WrapTwoPi(std::atan2(disk.y(), disk.x())) : 0.0;
  return v;
}

}  // namespace gads
