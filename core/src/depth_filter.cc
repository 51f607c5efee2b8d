#include "gads/core/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

bool DepthFilterConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Require(max_incidence > 0 && max_incidence < M_PI / 2, "max_incidence", max_incidence,
            "must lie in (0, pi/2)");
  c.NonNegative("noise_at_1m", noise_at_1m);
  c.Require(min_speckle_pixels >= 0, "min_speckle_pixels", min_speckle_pixels, "must be >= 0");
  return c.ok();
}

double MaxDepthStep(const DepthFilterConfig& config, double focal_px, double z, double distance_px) {
  return distance_px * (z / focal_px) * std::tan(config.max_incidence) +
         3.0 * config.noise_at_1m * z * z;
}

namespace {

// The depth at (u, v), 0 outside the image or where missing.
float DepthAt(const cv::Mat& depth, int u, int v) {
  if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return 0.0f;
  return depth.ptr<float>(v)[u];
}

// True when pixel (u, v) at depth z lies strictly between its two neighbours along (du, dv),
// more than `limit` (scaled by the step's length) from each, at least one of those neighbours
// continues smoothly one step further out, and neither continues its step alike (the first or
// last pixel of a plane seen at grazing incidence, whose steps are all alike): a pixel
// interpolated between a foreground edge and the background.
bool IsMixedAlong(const cv::Mat& depth, int u, int v, float z, int du, int dv, float limit) {
  const float a = DepthAt(depth, u - du, v - dv), b = DepthAt(depth, u + du, v + dv);
  if (!(a > 0.0f && b > 0.0f)) return false;
  const float t = limit * ((du != 0 && dv != 0) ? 1.41421356f : 1.0f);
  const bool between = (z - a > t && b - z > t) || (a - z > t && z - b > t);
  if (!between) return false;
  const float a2 = DepthAt(depth, u - 2 * du, v - 2 * dv), b2 = DepthAt(depth, u + 2 * du, v + 2 * dv);
  const bool smooth_beyond = (a2 > 0.0f && std::abs(a2 - a) <= t) || (b2 > 0.0f && std::abs(b2 - b) <= t);
  // The first or last pixel of a steep plane: its step continues alike on one side.
  const bool plane_continues = (a2 > 0.0f && std::abs((a - a2) - (z - a)) <= 0.5f * t) ||
                               (b2 > 0.0f && std::abs((b2 - b) - (b - z)) <= 0.5f * t);
  return smooth_beyond && !plane_continues;
}

// Drops the mixed pixels of `depth` (IsMixedAlong any of the image's two axes and two
// diagonals); returns how many.
int DropMixedPixels(const DepthFilterConfig& config, double focal, cv::Mat* depth) {
  if (!config.mixed_pixels) return 0;
  const float tan_incidence = static_cast<float>(std::tan(config.max_incidence));
  const float noise_factor = static_cast<float>(3.0 * config.noise_at_1m);
  const float inv_focal = static_cast<float>(1.0 / focal);
  static constexpr int kDirections[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  std::vector<int> mixed;
  for (int v = 0; v < depth->rows; ++v) {
    const float* row = depth->ptr<float>(v);
    for (int u = 0; u < depth->cols; ++u) {
      const float z = row[u];
      if (!(z > 0.0f)) continue;
      const float limit = z * inv_focal * tan_incidence + noise_factor * z * z;
      for (const auto& d : kDirections) {
        if (IsMixedAlong(*depth, u, v, z, d[0], d[1], limit)) {
          mixed.push_back(v * depth->cols + u);
          break;
        }
      }
    }
  }
  // Dropped after the pass, so that every pixel is judged on the same input.
  float* data = depth->ptr<float>(0);
  for (int i : mixed) data[i] = 0.0f;
  return static_cast<int>(mixed.size());
}

// Drops the pieces of fewer than min_speckle_pixels connected pixels; counts them in `stats`.
void DropSpeckles(const DepthFilterConfig& config, double focal, cv::Mat* depth, DepthFilterStats* stats) {
  if (config.min_speckle_pixels <= 1) return;
  const int w = depth->cols, h = depth->rows;
  float* z = depth->ptr<float>(0);
  const float tan_incidence = static_cast<float>(std::tan(config.max_incidence));
  const float noise_factor = static_cast<float>(3.0 * config.noise_at_1m);
  const float inv_focal = static_cast<float>(1.0 / focal);
  std::vector<std::uint8_t> seen(static_cast<size_t>(w) * h, 0);
  // A piece's pixels are kept only while it may still be a speckle: the table's piece is
  // walked, not stored.
  std::vector<int> piece, stack;
  piece.reserve(static_cast<size_t>(config.min_speckle_pixels));
  for (int start = 0; start < w * h; ++start) {
    if (seen[start] != 0 || !(z[start] > 0.0f)) continue;
    piece.clear();
    int size = 0;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      if (++size < config.min_speckle_pixels) piece.push_back(i);
      const int u = i % w, v = i / w;
      const float limit = z[i] * inv_focal * tan_incidence + noise_factor * z[i] * z[i];
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du, y = v + dv;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const int j = y * w + x;
          if (seen[j] != 0 || !(z[j] > 0.0f) || std::abs(z[j] - z[i]) > limit) continue;
          seen[j] = 1;
          stack.push_back(j);
        }
      }
    }
    if (size >= config.min_speckle_pixels) continue;
    for (int i : piece) z[i] = 0.0f;
    stats->speckle_pixels += static_cast<int>(piece.size());
    ++stats->speckles;
  }
}

}  // namespace

DepthFilterStats FilterDepth(const DepthFilterConfig& config, const CameraIntrinsics& intrinsics,
                             cv::Mat* depth) {
  GADS_INVARIANT(depth != nullptr, "FilterDepth: depth must not be null");
  ThrowIfInvalid(config, "depth filter config");
  GADS_THROW_UNLESS(depth->type() == CV_32FC1 && depth->isContinuous(),
                    "FilterDepth: depth map must be a continuous CV_32FC1 (float metres)");
  const double focal = std::sqrt(intrinsics.fx * intrinsics.fy);
  DepthFilterStats stats;
  stats.mixed_pixels = DropMixedPixels(config, focal, depth);
  DropSpeckles(config, focal, depth, &stats);
  return stats;
}

int WorkingResolutionFactor(int width, int height, int working_pixels) {
  GADS_THROW_UNLESS(working_pixels >= 1, "working_pixels = " << working_pixels << ": must be >= 1");
  const double ratio = static_cast<double>(width) * height / working_pixels;
  return std::max(1, static_cast<int>(std::lround(std::sqrt(ratio))));
}

DepthImage BinDepthImage(const DepthImage& image, int factor) {
  GADS_THROW_UNLESS(factor >= 1, "BinDepthImage: factor = " << factor << ": must be >= 1");
  if (factor == 1) return image;
  GADS_THROW_UNLESS(image.depth.type() == CV_32FC1, "BinDepthImage: depth map must be CV_32FC1");
  const int w = image.depth.cols / factor, h = image.depth.rows / factor;
  GADS_THROW_UNLESS(w >= 1 && h >= 1, "BinDepthImage: a " << image.depth.cols << " x " << image.depth.rows
                                                          << " frame is smaller than the factor " << factor);
  DepthImage out;
  out.depth.create(h, w, CV_32FC1);
  const int need = (factor * factor + 1) / 2;
  std::vector<float> values;
  for (int v = 0; v < h; ++v) {
    float* row = out.depth.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      values.clear();
      for (int dv = 0; dv < factor; ++dv) {
        const float* in = image.depth.ptr<float>(v * factor + dv) + u * factor;
        for (int du = 0; du < factor; ++du) {
          if (in[du] > 0.0f && std::isfinite(in[du])) values.push_back(in[du]);
        }
      }
      if (static_cast<int>(values.size()) < need) {
        row[u] = 0.0f;
        continue;
      }
      auto mid = values.begin() + static_cast<std::ptrdiff_t>((values.size() - 1) / 2);
      std::nth_element(values.begin(), mid, values.end());
      row[u] = *mid;
    }
  }
  const CameraIntrinsics& k = image.intrinsics;
  out.intrinsics = k;
  out.intrinsics.width = w;
  out.intrinsics.height = h;
  out.intrinsics.fx = k.fx / factor;
  out.intrinsics.fy = k.fy / factor;
  // Input pixel centre x = factor * u + (factor - 1) / 2 for binned pixel u.
  out.intrinsics.cx = (k.cx - 0.5 * (factor - 1)) / factor;
  out.intrinsics.cy = (k.cy - 0.5 * (factor - 1)) / factor;
  return out;
}

cv::Mat BinMask(const cv::Mat& mask, int factor) {
  GADS_THROW_UNLESS(factor >= 1, "BinMask: factor = " << factor << ": must be >= 1");
  if (factor == 1 || mask.empty()) return mask;
  GADS_THROW_UNLESS(mask.type() == CV_8UC1, "BinMask: mask must be CV_8UC1");
  const int w = mask.cols / factor, h = mask.rows / factor;
  cv::Mat out(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h * factor; ++v) {
    const uchar* in = mask.ptr<uchar>(v);
    uchar* row = out.ptr<uchar>(v / factor);
    for (int u = 0; u < w * factor; ++u) {
      if (in[u] != 0) row[u / factor] = 255;
    }
  }
  return out;
}

}  // namespace gads
