#include "target_mask.h"

#include <filesystem>
#include <regex>

#include <opencv2/imgcodecs.hpp>  // flag constants only (the library is loaded lazily)

#include "gads/core/check.h"
#include "gads/core/image_codecs.h"

namespace gads::cli {

cv::Rect ParseRoi(const std::string& text, const cv::Size& image_size) {
  static const std::regex kRoi(R"(\s*(-?\d+)\s*,\s*(-?\d+)\s*,\s*(-?\d+)\s*,\s*(-?\d+)\s*)");
  std::smatch m;
  GADS_THROW_UNLESS(std::regex_match(text, m, kRoi),
                    "--roi '" << text << "': expected X,Y,W,H (integer pixels)");
  const cv::Rect roi(std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4]));
  GADS_THROW_UNLESS(roi.width >= 1 && roi.height >= 1,
                    "--roi " << text << ": W and H must be >= 1 (got " << roi.width << " x "
                             << roi.height << ")");
  const cv::Rect image(0, 0, image_size.width, image_size.height);
  GADS_THROW_UNLESS((roi & image) == roi, "--roi " << text << ": the rectangle must lie inside the "
                                                   << image_size.width << " x " << image_size.height
                                                   << " depth map");
  return roi;
}

cv::Mat ReadTargetMask(const std::string& path, const cv::Size& image_size) {
  const std::string ext = std::filesystem::path(path).extension().string();
  GADS_THROW_UNLESS(ext == ".png", "--mask " << path << ": extension '" << ext
                                             << "' not supported; expected .png");
  const cv::Mat raw = ReadImageFile(path, cv::IMREAD_UNCHANGED);
  GADS_THROW_UNLESS(!raw.empty(), path << ": --mask: cannot read the PNG");
  GADS_THROW_UNLESS(raw.channels() == 1 && (raw.depth() == CV_8U || raw.depth() == CV_16U),
                    path << ": --mask must be a single-channel 8- or 16-bit PNG (got "
                         << raw.channels() << " channels)");
  GADS_THROW_UNLESS(raw.size() == image_size, path << ": --mask is " << raw.cols << " x " << raw.rows
                                                   << " pixels; the depth map is " << image_size.width
                                                   << " x " << image_size.height);
  const cv::Mat target = raw != 0;
  GADS_THROW_UNLESS(cv::countNonZero(target) > 0, path << ": --mask has no non-zero (target) pixel");
  return target;
}

std::optional<cv::Mat> TargetMaskOf(const std::string& mask_path, const std::string& roi,
                                    const cv::Size& image_size) {
  if (mask_path.empty() && roi.empty()) return std::nullopt;
  cv::Mat target = mask_path.empty() ? cv::Mat(image_size, CV_8UC1, cv::Scalar(255))
                                     : ReadTargetMask(mask_path, image_size);
  if (!roi.empty()) {
    cv::Mat inside(image_size, CV_8UC1, cv::Scalar(0));
    inside(ParseRoi(roi, image_size)).setTo(255);
    cv::bitwise_and(target, inside, target);
    GADS_THROW_UNLESS(cv::countNonZero(target) > 0,
                      "--mask " << mask_path << " and --roi " << roi
                                << " do not intersect: no target pixel");
  }
  return target;
}

}  // namespace gads::cli
