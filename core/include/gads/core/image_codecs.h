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

#include <string>

#include <opencv2/core.hpp>

namespace gads {

/// cv::imread(path, flags) through the lazily loaded imgcodecs. Throws
/// InputError naming the library when it cannot be loaded; cv::Exception
/// from the codec passes through.
cv::Mat ReadImageFile(const std::string& path, int flags);

/// cv::imwrite(path, image) through the lazily loaded imgcodecs; returns its
/// result. Errors as ReadImageFile.
bool WriteImageFile(const std::string& path, const cv::Mat& image);

}  // namespace gads
