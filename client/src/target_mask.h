#pragma once
/// @file
/// The target of `gads plan` and `gads send`: --mask FILE.png (non-zero
/// pixels = the target object(s), the gqcnn segmask convention) and/or
/// --roi X,Y,W,H (a rectangle of the depth map, in pixels). Both given: the
/// target is their intersection.

#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace gads::cli {

/// Parses "X,Y,W,H" (integers [px]: top-left corner, width, height) into a
/// rectangle inside an image of `image_size`; throws InputError naming --roi
/// for malformed text, W or H < 1, or a rectangle not inside the image.
cv::Rect ParseRoi(const std::string& text, const cv::Size& image_size);

/// Reads --mask: a single-channel 8- or 16-bit PNG of `image_size`; returns
/// CV_8UC1, 255 where it is non-zero. Throws InputError naming the file.
cv::Mat ReadTargetMask(const std::string& path, const cv::Size& image_size);

/// The target mask of the flags (CV_8UC1 of `image_size`, 255 on the
/// target): `mask_path` ("" = none), `roi` ("" = none), their intersection
/// when both are given; std::nullopt when neither is. Throws InputError
/// when the target has no pixel.
std::optional<cv::Mat> TargetMaskOf(const std::string& mask_path, const std::string& roi,
                                    const cv::Size& image_size);

}  // namespace gads::cli
