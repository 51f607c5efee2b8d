#include "gads/core/depth_image.h"

#include <cmath>
#include <sstream>

#include "gads/core/check.h"

namespace gads {

bool DepthRange::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(std::isfinite(z_min) && z_min >= 0)) {
    why << "z_min = " << z_min << ": must be finite and >= 0";
  } else if (!(std::isfinite(z_max) && z_max > z_min)) {
    why << "z_max = " << z_max << ": must be finite and > z_min = " << z_min;
  } else {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

int SanitizeDepth(const DepthRange& range, cv::Mat* depth) {
  GADS_INVARIANT(depth != nullptr, "SanitizeDepth: depth must not be null");
  GADS_THROW_UNLESS(depth->type() == CV_32FC1, "depth map must be CV_32FC1 (float metres)");
  const float lo = static_cast<float>(range.z_min);
  const float hi = static_cast<float>(range.z_max);
  int valid = 0;
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      const float z = row[c];
      // NaN fails every comparison, so it lands in the else branch.
      if (z > 0.0f && z >= lo && z <= hi && std::isfinite(z)) {
        ++valid;
      } else {
        row[c] = 0.0f;
      }
    }
  }
  return valid;
}

void CheckDepthMatchesIntrinsics(const cv::Mat& depth,
                                 const CameraIntrinsics& intrinsics,
                                 const std::string& what) {
  GADS_THROW_UNLESS(depth.type() == CV_32FC1,
                    what << ": depth map must be CV_32FC1 (float metres)");
  GADS_THROW_UNLESS(depth.cols == intrinsics.width && depth.rows == intrinsics.height,
                    what << ": image size " << depth.cols << "x" << depth.rows
                         << " does not match intrinsics width x height "
                         << intrinsics.width << "x" << intrinsics.height);
}

}  // namespace gads
