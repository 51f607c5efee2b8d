#pragma once
/// @file
/// The JSON form of vectors, rotations and poses, one convention for every
/// JSON GADS writes (the plan JSON of docs/plan-json.md, the simulator's
/// attempts.json and results.json): a pose is
///   {"position": [x, y, z], "quaternion_wxyz": [w, x, y, z]}
/// with a unit quaternion whose w >= 0 (q and -q are the same rotation; the
/// sign is fixed so that equal rotations print equally). gads::json is a
/// separate target next to gads::yaml so that gads::core stays
/// Eigen/PCL/OpenCV only.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "gads/core/pose.h"

namespace gads {

/// [x, y, z].
nlohmann::json Vector3ToJson(const Eigen::Vector3d& v);

/// The rotation `R` as a unit quaternion [w, x, y, z] with w >= 0.
nlohmann::json QuaternionToJson(const Eigen::Matrix3d& R);

/// {"position": [x, y, z], "quaternion_wxyz": [w, x, y, z]} (w >= 0).
nlohmann::json PoseToJson(const Pose& X);

/// `x`, or null when it is NaN or infinite (neither is valid JSON).
nlohmann::json FiniteOrNull(double x);

}  // namespace gads
