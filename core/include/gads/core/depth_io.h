#pragma once
/// @file
/// Readers and writers for depth maps, intrinsics and camera poses (the file
/// formats are documented in docs/formats.md). Every reader throws
/// gads::InputError whose message is one line naming the file, the field and
/// what was expected.

#include <string>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/depth_image.h"
#include "gads/core/pose.h"

namespace gads {

/// How raw depth files are turned into metres.
struct DepthReadOptions {
  double png_scale = 0.001;  ///< metres per unit of a 16-bit PNG (default mm)
  double npy_uint16_scale = 0.001;  ///< metres per unit of a uint16 .npy
  DepthRange range;          ///< depths outside are set to 0 (missing)

  /// Checks positive finite scales and a valid range.
  bool IsValid(std::string* error) const;
};

/// Reads a depth map from .png (16-bit, scaled by png_scale), .tif/.tiff/.exr
/// (32-bit float metres) or .npy (float32/float64 metres or uint16 scaled by
/// npy_uint16_scale; H x W or H x W x 1; little-endian; C order). Returns
/// CV_32FC1 metres with invalid pixels set to 0.
cv::Mat ReadDepthMap(const std::string& path, const DepthReadOptions& options);

/// Parses an in-memory .npy file (same rules as ReadDepthMap); `name` is used
/// in error messages. Returns the raw values as CV_32FC1 in the file's units
/// converted to metres.
cv::Mat ParseNpyDepth(const std::string& bytes, const std::string& name,
                      const DepthReadOptions& options);

/// Writes a CV_32FC1 metres depth map: .npy as float32 metres H x W, .png as
/// 16-bit millimetres (rounded, clamped to 65535), .tif/.tiff/.exr as float.
void WriteDepthMap(const std::string& path, const cv::Mat& depth_m);

/// Reads intrinsics from JSON {"fx","fy","cx","cy","width","height"} or the
/// Berkeley .intr JSON (keys "_fx", "_fy", "_cx", "_cy", "_width",
/// "_height"); validates them.
CameraIntrinsics ReadIntrinsics(const std::string& path);

/// Parses in-memory intrinsics (the bytes of a file ReadIntrinsics accepts,
/// same rules); `name` is used in error messages.
CameraIntrinsics ParseIntrinsics(const std::string& text, const std::string& name);

/// Writes intrinsics as the plain JSON form ReadIntrinsics accepts.
void WriteIntrinsics(const std::string& path, const CameraIntrinsics& k);

/// Reads a camera pose X_WC: JSON {"translation": [x,y,z],
/// "quaternion_wxyz": [w,x,y,z]} or {"matrix": 4x4 row-major nested list},
/// or the Berkeley .tf text format (from-frame line, to-frame line,
/// translation line, three rotation rows).
Pose ReadPose(const std::string& path);

/// Parses an in-memory camera pose (same rules as ReadPose): `name` is used
/// in error messages, and its extension picks the format as the path's does
/// for ReadPose (.tf: Berkeley text; anything else: JSON).
Pose ParsePose(const std::string& text, const std::string& name);

/// Writes X_WC in the JSON translation + quaternion form.
void WritePose(const std::string& path, const Pose& X_WC);

/// Reads depth + intrinsics and checks that their sizes agree.
DepthImage ReadDepthImage(const std::string& depth_path,
                          const std::string& intrinsics_path,
                          const DepthReadOptions& options);

}  // namespace gads
