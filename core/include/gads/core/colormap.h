#pragma once
/// @file
/// Depth maps as colour pictures: the one depth colouring of every GADS
/// picture (`gads plan/seeds --vis`, the simulator's attempt pictures).

#include <opencv2/core.hpp>

namespace gads {

/// Colour maps for ColorizeDepth() (OpenCV's of the same names).
enum class DepthColormap {
  kBone,     ///< grey-blue (the `gads` figures)
  kViridis,  ///< purple-green-yellow (the simulator's depth inset)
};

/// Depth [m] (CV_32FC1; 0, negative or NaN = missing) as a BGR image
/// (CV_8UC3, same size): the valid depths' range is stretched over the colour
/// map, nearest = the bright end; missing pixels are black. A depth map with
/// a single valid depth draws it at the bright end.
cv::Mat ColorizeDepth(const cv::Mat& depth, DepthColormap colormap = DepthColormap::kBone);

}  // namespace gads
