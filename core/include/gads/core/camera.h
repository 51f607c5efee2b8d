#pragma once
/// @file
/// Pinhole camera intrinsics. Camera frames follow the OpenCV convention:
/// x right, y down, z forward along the optical axis (see docs/frames.md).

#include <string>

#include <Eigen/Core>

namespace gads {

/// Pinhole intrinsics in pixels; pixel (u, v) = column, row of the pixel
/// centre, so the pixel centre of column 0 is u = 0.
struct CameraIntrinsics {
  double fx = 0.0;  ///< focal length along u [px], > 0
  double fy = 0.0;  ///< focal length along v [px], > 0
  double cx = 0.0;  ///< principal point u [px], inside [0, width)
  double cy = 0.0;  ///< principal point v [px], inside [0, height)
  int width = 0;    ///< image width [px], > 0
  int height = 0;   ///< image height [px], > 0

  /// True when focal lengths are finite and positive, the size is positive
  /// and the principal point lies inside the image; else names the field.
  bool IsValid(std::string* error) const;

  /// These intrinsics for the same field of view at another image size
  /// (focal lengths and principal point scaled per axis).
  CameraIntrinsics Scaled(int new_width, int new_height) const;

  /// The 3x3 camera matrix K.
  Eigen::Matrix3d K() const;

  /// Point p_C in the camera frame seen at pixel (u, v) with depth z.
  Eigen::Vector3d Backproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }

  /// Pixel (u, v) of a point p_C in the camera frame (z must be > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }

  bool operator==(const CameraIntrinsics& o) const {
    return fx == o.fx && fy == o.fy && cx == o.cx && cy == o.cy &&
           width == o.width && height == o.height;
  }
};

}  // namespace gads
