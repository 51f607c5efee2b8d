#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/core/hemisphere.h"
#include "gads/core/synthetic_scene.h"

namespace gads {
namespace {

Pose CameraAbove(double height) {
  // Straight down camera at (0, 0, height) in T.
  return StraightDownCamera(height);
}

TEST(Hemisphere, CentreAndRadius) {
  const Hemisphere h(CameraAbove(0.7), HemisphereConfig{0.05});
  EXPECT_NEAR((h.center_T() - Eigen::Vector3d(0, 0, 0.05)).norm(), 0, 1e-12);
  EXPECT_NEAR(h.radius(), 0.65, 1e-12);
}

TEST(Hemisphere, TopOfTheHemisphereIsTheStraightDownInputCamera) {
  const Pose X_TC = CameraAbove(0.7);
  const Hemisphere h(X_TC, HemisphereConfig{0.05});
  for (double theta : {0.0, 1.0, 4.0}) {
    const Pose X_TV = h.CameraPose({theta, 0.0});
    EXPECT_TRUE(X_TV.isApprox(X_TC, 1e-12)) << theta;
  }
}

TEST(Hemisphere, VirtualCameraLooksAtTheCentreFromInclinationPhi) {
  const Hemisphere h(CameraAbove(0.8), HemisphereConfig{0.03});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> theta(0, 2 * M_PI), phi(0, 1.2);
  for (int i = 0; i < 100; ++i) {
    const ApproachDirection v{theta(rng), phi(rng)};
    const Pose X_TV = h.CameraPose(v);
    const Eigen::Matrix3d R = X_TV.linear();
    EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1, 1e-12);
    const Eigen::Vector3d to_centre = h.center_T() - X_TV.translation();
    EXPECT_NEAR(to_centre.norm(), h.radius(), 1e-12);
    EXPECT_NEAR(R.col(2).dot(to_centre.normalized()), 1.0, 1e-12);  // optical axis hits c
    EXPECT_NEAR(std::acos(-R.col(2).z()), v.phi, 1e-9);             // inclination
    if (v.phi > 0.05) {                                              // azimuth of the viewpoint
      const Eigen::Vector3d offset = X_TV.translation() - h.center_T();
      EXPECT_NEAR(std::remainder(std::atan2(offset.y(), offset.x()) - v.theta, 2 * M_PI), 0, 1e-9);
    }
    // The tilt axis a = (-sin theta, cos theta, 0) is unchanged by the tilt:
    // the camera's x/y axes rotate about it from the straight-down frame.
    const Eigen::Vector3d a(-std::sin(v.theta), std::cos(v.theta), 0);
    const Eigen::Matrix3d R0 = Eigen::Vector3d(1, -1, -1).asDiagonal();
    EXPECT_NEAR((R * R0.transpose() * a - a).norm(), 0, 1e-12);
  }
}

TEST(Hemisphere, PoseIsContinuousInDirection) {
  const Hemisphere h(CameraAbove(0.7), HemisphereConfig{0.05});
  // Near the pole, changing theta barely moves the camera (continuity at phi = 0).
  const Pose a = h.CameraPose({0.0, 1e-4});
  const Pose b = h.CameraPose({3.0, 1e-4});
  EXPECT_LT((a.linear() - b.linear()).norm(), 1e-3);
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-3);
  // Across the theta seam.
  const Pose c = h.CameraPose({1e-5, 0.4});
  const Pose d = h.CameraPose({2 * M_PI - 1e-5, 0.4});
  EXPECT_LT((c.linear() - d.linear()).norm(), 1e-4);
}

TEST(Hemisphere, RejectsCameraBelowTheCentre) {
  EXPECT_THROW(Hemisphere(CameraAbove(0.02), HemisphereConfig{0.05}), InputError);
  EXPECT_THROW(Hemisphere(CameraAbove(0.7), HemisphereConfig{-1.0}), InputError);
}

}  // namespace
}  // namespace gads
