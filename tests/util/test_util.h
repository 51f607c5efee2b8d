#pragma once
/// @file
/// Test utilities: synthetic depth scenes with known truth and access to the
/// real frames under ../shared/data (tests skip when it is absent).

#include <functional>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "gads/core/depth_image.h"
#include "gads/core/gripper.h"
#include "gads/core/synthetic_scene.h"

namespace gads::testing {

/// True in a build with AddressSanitizer (preset `asan`): its quarantine of
/// freed memory (256 MB by default) makes the resident size no measure of
/// what the program keeps, so memory-growth bounds are checked elsewhere
/// (the release build and the soak benchmark).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

/// True in a build with ThreadSanitizer (preset `tsan`), which runs code
/// 5-15 times slower: tests of timing promises skip saying so.
#if defined(__SANITIZE_THREAD__)
inline constexpr bool kThreadSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
inline constexpr bool kThreadSanitizer = true;
#else
inline constexpr bool kThreadSanitizer = false;
#endif
#else
inline constexpr bool kThreadSanitizer = false;
#endif

/// What a shell command printed and how it exited.
struct CommandRun {
  int code = -1;    ///< exit status; -1 if it could not start or did not exit normally
  std::string out;  ///< stdout and stderr together
};

/// Runs `command` with /bin/sh (stderr appended to stdout) and waits for it.
CommandRun RunCommand(const std::string& command);

/// The whole contents of the file at `path` ("" when it cannot be read).
std::string ReadFile(const std::string& path);

/// The message of the gads::InputError that `f` throws; records a test
/// failure and returns "" when it throws none.
std::string ErrorOf(const std::function<void()>& f);

/// The real-depth data folder (../shared/data/real-depth beside the source
/// tree, or $GADS_SHARED_DATA/real-depth), if it exists.
std::optional<std::string> RealDepthDir();

/// A temporary directory unique to the running test (created, not removed).
std::string TempDir();

/// A synthetic frame: depth image, camera pose and per-pixel object ids.
struct SyntheticFrame {
  DepthImage image;      ///< depth [m] + intrinsics
  Pose X_WC;             ///< camera pose in W (table top at z_W = 0)
  cv::Mat object_id;     ///< CV_16UC1, 0 = table
};

/// Renders `scene` from X_WC with `intrinsics` (default: 640 x 480).
SyntheticFrame RenderFrame(const SyntheticScene& scene, const Pose& X_WC,
                           const CameraIntrinsics& intrinsics =
                               DefaultSyntheticIntrinsics());

/// One axis-aligned box of the given full size resting on the table with
/// its centre at (x, y), rotated by yaw about z_W.
SyntheticObject MakeBox(const Eigen::Vector3d& size, double x = 0, double y = 0,
                        double yaw = 0);
/// An upright cylinder (diameter, height) resting at (x, y).
SyntheticObject MakeUprightCylinder(double diameter, double height, double x = 0,
                                    double y = 0);
/// A cylinder lying on the table along the direction yaw.
SyntheticObject MakeLyingCylinder(double diameter, double length, double x = 0,
                                  double y = 0, double yaw = 0);
/// A sphere resting at (x, y).
SyntheticObject MakeSphere(double diameter, double x = 0, double y = 0);

/// True when p_W lies inside (or within `margin` of) the primitive.
bool PointInside(const SyntheticObject& object, const Eigen::Vector3d& p_W,
                 double margin = 0.0);

/// Index of the first object of `scene` that the open gripper at X_WG
/// (fingers `opening` apart, palm behind; gripper.h frame) penetrates by
/// more than `tolerance`, -1 for the table top (z_W < -tolerance), or -2 when
/// collision-free. `which` (optional) names the part that collides.
int GripperCollision(const SyntheticScene& scene, const Pose& X_WG, double opening,
                     double tolerance = 0.002, std::string* which = nullptr);

/// Index of an object that the closing region between the fingertips
/// (|x| < opening/2, |y| < finger_width/2, z in [-finger_length, 0] in G)
/// contains material of, or -1 when the jaws would close on air.
int ObjectBetweenJaws(const SyntheticScene& scene, const Pose& X_WG, double opening);

}  // namespace gads::testing

/// Skips the current test with a message when the real data is absent;
/// otherwise declares `const std::string dir` holding its folder.
#define GADS_REQUIRE_REAL_DATA(dir)                                          \
  const auto dir##_opt = ::gads::testing::RealDepthDir();                    \
  if (!dir##_opt) {                                                          \
    GTEST_SKIP() << "../shared/data/real-depth not found: skipping real-data test"; \
  }                                                                          \
  const std::string dir = *dir##_opt
