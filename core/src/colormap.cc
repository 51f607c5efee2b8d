#include "gads/core/colormap.h"

#include <opencv2/imgproc.hpp>

namespace gads {

cv::Mat ColorizeDepth(const cv::Mat& depth, DepthColormap colormap) {
  double lo = 0, hi = 0;
  const cv::Mat valid = depth > 0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, valid);
  if (hi <= lo) hi = lo + 1e-3;
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8UC1, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));  // near = bright
  cv::Mat color;
  cv::applyColorMap(scaled, color,
                    colormap == DepthColormap::kViridis ? cv::COLORMAP_VIRIDIS : cv::COLORMAP_BONE);
  color.setTo(cv::Scalar(0, 0, 0), ~valid);
  return color;
}

}  // namespace gads
