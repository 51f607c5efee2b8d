#pragma once
/// @file
/// PNG, TIFF and EXR files through OpenCV's imgcodecs, loaded on first use.
///
/// libopencv_imgcodecs brings about 140 shared libraries with it (GDAL,
/// poppler, HDF5, ...): linking it made every GADS process spend ~70 ms in
/// the dynamic loader before main() on the development machine, also those
/// that never touch an image file (gadsd, `gads plan` on .npy depth with
/// JSON output). The library is opened with dlopen() the first time an
/// image file is read or written, and stays loaded.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace gads {

/// The largest image ReadImageFile decodes: 2^26 pixels (8192 x 8192).
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

/// cv::imread(path, flags) through the lazily loaded imgcodecs, for PNG,
/// TIFF and OpenEXR files only: the extension (.png, .tif/.tiff, .exr) must
/// name the format and the file must start with its signature (imread would
/// pick any of OpenCV's decoders by content). Before decoding, the header
/// is checked where the decoders would allocate by it: PNG chunk lengths
/// and OpenEXR attribute sizes must fit the file, and the image must have
/// at most kMaxImagePixels (read from IHDR and dataWindow; for TIFF,
/// OpenCV's OPENCV_IO_MAX_IMAGE_PIXELS is set to it unless set already).
/// Each is an InputError naming the file. Throws InputError naming the
/// library when it cannot be loaded; cv::Exception from the codec passes
/// through.
cv::Mat ReadImageFile(const std::string& path, int flags);

/// cv::imwrite(path, image) through the lazily loaded imgcodecs; returns its
/// result. Errors as ReadImageFile.
bool WriteImageFile(const std::string& path, const cv::Mat& image);

}  // namespace gads
