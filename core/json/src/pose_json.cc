#include "gads/json/pose_json.h"

#include <cmath>

namespace gads {

nlohmann::json Vector3ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json QuaternionToJson(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // canonical sign: w >= 0
  return {q.w(), q.x(), q.y(), q.z()};
}

nlohmann::json PoseToJson(const Pose& X) {
  return {{"position", Vector3ToJson(X.translation())},
          {"quaternion_wxyz", QuaternionToJson(X.linear())}};
}

nlohmann::json FiniteOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

}  // namespace gads
