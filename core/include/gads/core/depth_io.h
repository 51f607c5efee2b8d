#pragma once
/// @file
/// Readers and writers for depth maps, intrinsics and camera poses (the file
/// formats are documented in docs/formats.md). Every reader throws
/// gads::InputError whose message is one line naming the file, the field and
/// what was expected.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/depth_image.h"
#include "gads/core/pose.h"

namespace gads {

/// How raw depth files are turned into metres.
struct DepthReadOptions {
  double png_scale = 0.001;  ///< metres per unit of a 16-bit PNG (default mm)
  double npy_uint16_scale = 0.001;  ///< metres per unit of a uint16 .npy
  /// Metres per unit of a float file (.npy float32/float64, .tif, .exr);
  /// 0.001 reads float millimetres.
  double float_scale = 1.0;
  DepthRange range;          ///< depths outside are set to 0 (missing)
  /// What the millimetre hint tells the user to do (the program's own flag).
  std::string millimetre_fix = "use --depth-scale 0.001 (metres per depth unit) or write metres";

  /// Checks positive finite scales and a valid range.
  bool IsValid(std::string* error) const;
};

/// Reads a depth map from .png (16-bit, scaled by png_scale), .tif/.tiff/.exr
/// (32-bit float, scaled by float_scale) or .npy (float32/float64 scaled by
/// float_scale, or uint16 scaled by npy_uint16_scale; H x W, H x W x 1 or
/// 1 x H x W; little-endian; C order). Returns CV_32FC1 metres with invalid
/// pixels set to 0. Throws InputError with the hint of DepthUnitHint when
/// the depths look like another unit (GuessDepthUnitMistake; a median just
/// ten times too far is left to the scene's no_table message).
cv::Mat ReadDepthMap(const std::string& path, const DepthReadOptions& options);

/// Depth-unit check: the median of the finite positive values of `depth_m`
/// (CV_32FC1, read as metres, before the range check) when it exceeds
/// max(20 m, range.z_max): a depth camera sees no table that far, and
/// millimetres read as metres land there (0.8 m reads as 800). nullopt when
/// the depths look like metres (or there are none).
std::optional<double> LooksLikeMillimetres(const cv::Mat& depth_m, const DepthRange& range);

/// "depth looks like millimetres (median 812.0 'm'): <fix>".
std::string MillimetreHint(double median, const std::string& fix);

/// A depth map whose values look like another unit read as metres.
struct DepthUnitMistake {
  double median = 0.0;  ///< median of the finite positive values as read [m]
  double factor = 1.0;  ///< what to multiply them by: 0.001, 0.0001, 0.01, 0.1 or 1000
  std::string unit;     ///< the unit they look like: "millimetres", "0.1 mm units", ...
};

/// Depth-unit check for every unit mistake seen in practice: the median of
/// the finite positive values of `depth_m` lies outside `range` and
/// multiplying by one factor puts it at a table's distance (0.2 to 3 m and
/// inside `range`): millimetres (0.001; the median exceeds max(20 m,
/// z_max), as LooksLikeMillimetres), 0.1 mm (0.0001, a 16-bit image in
/// tenths of millimetres read as millimetres or metres), centimetres
/// (0.01), 0.1 mm read as millimetres (0.1: a median of 5 to 30 m), or
/// metres read as millimetres (1000). nullopt otherwise.
std::optional<DepthUnitMistake> GuessDepthUnitMistake(const cv::Mat& depth_m, const DepthRange& range);

/// "depth looks like <unit> (median 7.0 'm'): <fix>", with the factor for
/// every unit but millimetres (whose fix names its scale itself):
/// "... multiply the depth scale by 0.1 ...".
std::string DepthUnitHint(const DepthUnitMistake& mistake, const std::string& millimetre_fix);

/// Parses an in-memory .npy file (same rules as ReadDepthMap); `name` is used
/// in error messages. Returns the raw values as CV_32FC1 in the file's units
/// converted to metres.
cv::Mat ParseNpyDepth(const std::string& bytes, const std::string& name,
                      const DepthReadOptions& options);

/// The bytes of a version 1.0 .npy file that precede its data: magic, header
/// length and the header dict for C-order `descr` (e.g. "<f4", "|u1") and
/// `shape`, padded so that the data starts at a multiple of 64 bytes.
std::string NpyPreamble(const std::string& descr, const std::vector<int>& shape);

/// Writes a CV_32FC1 metres depth map: .npy as float32 metres H x W, .png as
/// 16-bit millimetres (rounded, clamped to 65535), .tif/.tiff/.exr as float.
void WriteDepthMap(const std::string& path, const cv::Mat& depth_m);

/// Reads intrinsics (docs/formats.md): a .yaml/.yml file as ROS camera_info
/// YAML (image_width, image_height, camera_matrix, distortion_coefficients);
/// anything else as JSON: {"fx","fy","cx","cy","width","height"}, the
/// Berkeley .intr keys ("_fx", ..., "_height"), camera_info keys, or a K
/// matrix {"K" (3x3 or 9 numbers; ROS CameraInfo JSON, or ROS 2 "k"), "width",
/// "height", optional "D"/"d"}. Non-zero distortion coefficients and skew are
/// rejected (GADS needs a rectified image); validates the result.
CameraIntrinsics ReadIntrinsics(const std::string& path);

/// Parses in-memory intrinsics (the bytes of a file ReadIntrinsics accepts,
/// same rules); `name` is used in error messages.
CameraIntrinsics ParseIntrinsics(const std::string& text, const std::string& name);

/// Writes intrinsics as the plain JSON form ReadIntrinsics accepts.
void WriteIntrinsics(const std::string& path, const CameraIntrinsics& k);

/// Reads a camera pose X_WC: JSON {"position": [x,y,z], "quaternion_wxyz":
/// [w,x,y,z]} (the plan JSON's pose schema; "translation" is a synonym of
/// "position", both given must agree) or {"matrix": 4x4 row-major nested
/// list}, or the Berkeley .tf text format (from-frame line, to-frame line,
/// translation line, three rotation rows).
Pose ReadPose(const std::string& path);

/// Parses an in-memory camera pose (same rules as ReadPose): `name` is used
/// in error messages, and its extension picks the format as the path's does
/// for ReadPose (.tf: Berkeley text; anything else: JSON).
Pose ParsePose(const std::string& text, const std::string& name);

/// Writes X_WC in the JSON form {"position": [x, y, z], "quaternion_wxyz":
/// [w, x, y, z]} (the pose schema of the plan JSON, so that ReadPose reads
/// either).
void WritePose(const std::string& path, const Pose& X_WC);

/// Checks a camera pose X_WC read from `pose_path` against the table its
/// frame shows (X_CT: table frame T in the camera, z_T toward the camera).
/// The world W has z up (docs/frames.md), so the table normal in W,
/// n_W = R_WC z_T, points up. When n_W points down (n_W.z < 0: the camera is
/// below the table), and `pose_path` holds a 'quaternion_wxyz' whose four
/// numbers read as x, y, z, w instead put n_W within 60 degrees of +z_W,
/// throws InputError "quaternion_wxyz looks like x,y,z,w (ROS order): write
/// [w, x, y, z]". When n_W points down otherwise, returns a one-line warning
/// naming the file; "" when the pose is plausible.
std::string CheckCameraPoseAgainstTable(const Pose& X_WC, const Pose& X_CT,
                                        const std::string& pose_path);

/// The same check for a pose that did not come from a file (an LCM frame's
/// X_WC): `written_wxyz` are the four quaternion numbers as the sender wrote
/// them ([w, x, y, z]; nullopt: unknown, warn only), `source` names the
/// input and `key` the quaternion's field in messages. Throws InputError on
/// the x,y,z,w mistake; returns the warning, or "" when plausible.
std::string CheckCameraPoseAgainstTable(const Pose& X_WC, const Pose& X_CT,
                                        const std::optional<Eigen::Vector4d>& written_wxyz,
                                        const std::string& source, const std::string& key);

/// Reads depth + intrinsics and checks that their sizes agree.
DepthImage ReadDepthImage(const std::string& depth_path,
                          const std::string& intrinsics_path,
                          const DepthReadOptions& options);

}  // namespace gads
