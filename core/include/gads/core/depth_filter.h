#pragma once
/// @file
/// The sensor-artefact stage that runs on every frame before the scene
/// analysis: working-resolution binning, mixed ("flying") pixels at depth
/// discontinuities, and speckles (small pieces of depth not connected to
/// any larger surface). Real depth cameras (stereo, structured light, ToF)
/// all have them. On an ideal simulated camera it drops only one-pixel
/// strips of surface between two others (docs/real-cameras.md).

#include <string>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/depth_image.h"

namespace gads {

/// Parameters of FilterDepth().
struct DepthFilterConfig {
  /// Mixed pixels: a pixel is dropped when it lies between its two
  /// neighbours along an image axis or diagonal, farther than the step
  /// threshold from each, and one of them continues smoothly beyond: the
  /// signature of a pixel interpolated between a foreground edge and the
  /// background (a real surface keeps one side continuous; a plane seen at
  /// grazing incidence steps alike all along its slope and is kept).
  bool mixed_pixels = true;
  /// Sets the step threshold between neighbouring pixels: the depth step
  /// of a surface seen at this incidence (angle between the viewing ray and
  /// the surface normal) [rad], in (0, pi/2), plus the noise term.
  /// 1.48 rad (85 deg): 11 pixel footprints per pixel.
  double max_incidence = 1.48;
  /// The sensor's depth noise (one standard deviation) at 1 m [m], growing
  /// with z^2 (structured light and stereo), >= 0: three of them are added
  /// to every step threshold. 0.0015: a PrimeSense / Kinect v1 (Khoshelham
  /// and Elberink 2012).
  double noise_at_1m = 0.0015;
  /// Speckles: pieces of 8-connected pixels (neighbours within the step
  /// threshold of their distance) with fewer pixels than this are dropped,
  /// >= 0 (0: off). Counted at the working resolution.
  int min_speckle_pixels = 40;

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// What FilterDepth() removed.
struct DepthFilterStats {
  int mixed_pixels = 0;    ///< pixels dropped as mixed (between two depths)
  int speckle_pixels = 0;  ///< pixels dropped in speckles
  int speckles = 0;        ///< speckles dropped
};

/// The largest depth step [m] between two pixels `distance_px` apart on a
/// surface at depth z [m] that `config` keeps: distance * (z / f) *
/// tan(max_incidence) + 3 * noise_at_1m * z^2 (f: the mean focal length [px]).
double MaxDepthStep(const DepthFilterConfig& config, double focal_px, double z, double distance_px);

/// Drops (sets to 0) the mixed pixels and then the speckles of `depth`
/// (CV_32FC1 metres, 0 = missing, borrowed, not null; sized as
/// `intrinsics`). Deterministic and sequential (no OpenCV threads).
/// Throws InputError on an invalid config or a depth map of the wrong type.
DepthFilterStats FilterDepth(const DepthFilterConfig& config, const CameraIntrinsics& intrinsics,
                             cv::Mat* depth);

/// The integer binning factor that brings a frame of `width` x `height`
/// pixels nearest to `working_pixels` pixels: max(1, round(sqrt(width *
/// height / working_pixels))). 1280 x 720 at the default 307200 is 2.
int WorkingResolutionFactor(int width, int height, int working_pixels);

/// `image` binned by `factor` (>= 1; 1 returns it unchanged, pixels
/// shared): each factor x factor block becomes one pixel holding the lower
/// median of its valid depths (a real sample, never a blend of an edge's
/// two sides), 0 when fewer than half of them are valid; the intrinsics
/// scaled so that each new pixel's centre is its block's centre. The last
/// partial row and column are dropped.
DepthImage BinDepthImage(const DepthImage& image, int factor);

/// `mask` (CV_8UC1) binned as BinDepthImage bins its depth: 255 where any
/// pixel of the block is non-zero.
cv::Mat BinMask(const cv::Mat& mask, int factor);

}  // namespace gads
