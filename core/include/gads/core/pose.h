#pragma once
/// @file
/// Rigid transforms. Naming: X_AB is the pose of frame B in frame A, so that
/// p_AQ = X_AB * p_BQ. R_AB is its rotation.

#include <Eigen/Geometry>

namespace gads {

/// A rigid transform X_AB (pose of B in A), double precision.
using Pose = Eigen::Isometry3d;

/// Builds X_AB from a translation p_AB and a unit quaternion (w, x, y, z).
Pose MakePose(const Eigen::Vector3d& p_AB, const Eigen::Quaterniond& q_AB);

/// True when X's linear part is a rotation within `tolerance`.
bool IsRigid(const Pose& X, double tolerance = 1e-6);

}  // namespace gads
