#pragma once
/// @file
/// Approach directions v = (theta, phi) on the hemisphere over the table.
/// theta: azimuth in [0, 2 pi) about the table normal z_T, measured from x_T
/// toward y_T. phi: inclination from z_T, in [0, phi_max]. The camera (and
/// gripper) sits at the hemisphere point along
/// u(v) = (sin phi cos theta, sin phi sin theta, cos phi) in T and approaches
/// along -u(v).

#include <Eigen/Core>

namespace gads {

/// An approach direction (azimuth theta, inclination phi), radians.
struct ApproachDirection {
  double theta = 0.0;  ///< azimuth [rad], [0, 2 pi)
  double phi = 0.0;    ///< inclination from the table normal [rad], >= 0
};

/// Unit vector u_T from the hemisphere centre toward the viewpoint of v.
Eigen::Vector3d DirectionToUnitVector(const ApproachDirection& v);

/// The direction whose viewpoint lies along unit vector u_T (any length > 0);
/// theta wrapped into [0, 2 pi), theta = 0 when u_T is along z_T.
ApproachDirection UnitVectorToDirection(const Eigen::Vector3d& u_T);

/// Wraps an angle into [0, 2 pi).
double WrapTwoPi(double angle);

/// Disk coordinates (phi cos theta, phi sin theta): continuous across the
/// theta = 0 / 2 pi seam, used by the cross-entropy search.
Eigen::Vector2d DirectionToDisk(const ApproachDirection& v);

/// Inverse of DirectionToDisk.
ApproachDirection DiskToDirection(const Eigen::Vector2d& disk);

}  // namespace gads
