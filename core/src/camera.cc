#include "gads/core/camera.h"

#include <cmath>
#include <sstream>

namespace gads {

bool CameraIntrinsics::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(std::isfinite(fx) && fx > 0)) {
    why << "fx = " << fx << ": must be finite and > 0";
  } else if (!(std::isfinite(fy) && fy > 0)) {
    why << "fy = " << fy << ": must be finite and > 0";
  } else if (width <= 0) {
    why << "width = " << width << ": must be > 0";
  } else if (height <= 0) {
    why << "height = " << height << ": must be > 0";
  } else if (!(std::isfinite(cx) && cx >= 0 && cx < width)) {
    why << "cx = " << cx << ": must lie in [0, width = " << width << ")";
  } else if (!(std::isfinite(cy) && cy >= 0 && cy < height)) {
    why << "cy = " << cy << ": must lie in [0, height = " << height << ")";
  } else {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

CameraIntrinsics CameraIntrinsics::Scaled(int new_width, int new_height) const {
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  CameraIntrinsics k;
  k.fx = fx * sx;
  k.fy = fy * sy;
  // Pixel centres sit at integer coordinates: scale about the image corner
  // (-0.5, -0.5) so that the field of view is preserved exactly.
  k.cx = (cx + 0.5) * sx - 0.5;
  k.cy = (cy + 0.5) * sy - 0.5;
  k.width = new_width;
  k.height = new_height;
  return k;
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

}  // namespace gads
