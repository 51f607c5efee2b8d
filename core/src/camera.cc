#include "gads/core/camera.h"

#include <cmath>
#include <string>

#include "gads/core/validate.h"

namespace gads {

bool CameraIntrinsics::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("fx", fx);
  c.Positive("fy", fy);
  c.Require(width > 0, "width", width, "must be > 0");
  c.Require(height > 0, "height", height, "must be > 0");
  // The messages are built only on failure: IsValid() runs per frame and must
  // not allocate (AnalyticQualityModelTest.RepeatedEvaluateAllocatesNothing).
  const bool cx_ok = std::isfinite(cx) && cx >= 0 && cx < width;
  std::string cx_what;
  if (!cx_ok) cx_what = "must lie in [0, width = " + std::to_string(width) + ")";
  c.Require(cx_ok, "cx", cx, cx_what.c_str());
  const bool cy_ok = std::isfinite(cy) && cy >= 0 && cy < height;
  std::string cy_what;
  if (!cy_ok) cy_what = "must lie in [0, height = " + std::to_string(height) + ")";
  c.Require(cy_ok, "cy", cy, cy_what.c_str());
  return c.ok();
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
