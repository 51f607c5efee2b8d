#include "gads/core/pose.h"

namespace gads {

Pose MakePose(const Eigen::Vector3d& p_AB, const Eigen::Quaterniond& q_AB) {
  Pose X = Pose::Identity();
  X.linear() = q_AB.normalized().toRotationMatrix();
  X.translation() = p_AB;
  return X;
}

bool IsRigid(const Pose& X, double tolerance) {
  const Eigen::Matrix3d R = X.linear();
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <
             tolerance &&
         std::abs(R.determinant() - 1.0) < tolerance && X.matrix().allFinite();
}

}  // namespace gads
