#include "gads/core/depth_image.h"

#include <cmath>
#include <sstream>
#include <string>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

bool DepthRange::IsValid(std::string* error) const {
  Checker c(error);
  c.NonNegative("z_min", z_min);
  const bool z_max_ok = std::isfinite(z_max) && z_max > z_min;
  std::string z_max_what;  // built only on failure (IsValid must not allocate)
  if (!z_max_ok) z_max_what = "must be finite and > z_min = " + FormatNumber(z_min);
  c.Require(z_max_ok, "z_max", z_max, z_max_what.c_str());
  return c.ok();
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

DepthImage HalfResolution(const DepthImage& image) {
  CheckDepthMatchesIntrinsics(image.depth, image.intrinsics, "HalfResolution: depth");
  const int w = (image.depth.cols + 1) / 2, h = (image.depth.rows + 1) / 2;
  DepthImage half;
  half.depth.create(h, w, CV_32FC1);
  for (int v = 0; v < h; ++v) {
    const float* in = image.depth.ptr<float>(2 * v);
    float* out = half.depth.ptr<float>(v);
    for (int u = 0; u < w; ++u) out[u] = in[2 * u];
  }
  // Pixel u of the half grid is pixel 2u of the full one: u' = u / 2.
  const CameraIntrinsics& k = image.intrinsics;
  half.intrinsics = k;
  half.intrinsics.fx = k.fx / 2.0;
  half.intrinsics.fy = k.fy / 2.0;
  half.intrinsics.cx = k.cx / 2.0;
  half.intrinsics.cy = k.cy / 2.0;
  half.intrinsics.width = w;
  half.intrinsics.height = h;
  return half;
}

}  // namespace gads
