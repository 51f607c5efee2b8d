#pragma once
/// @file
/// The 4-DoF grasp-quality model interface, fully convolutional in the
/// layout of FC-GQ-CNN: for every grasp centre on a strided pixel grid,
/// every one of L gripper angles over [0, pi) and every one of K depth bins,
/// one quality in [0, 1]. Implementations are immutable; per-call memory
/// lives in a QualityScratch owned by the calling worker.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"

namespace gads {

/// Discretisation of the 4-DoF grasp space of one view.
struct QualityLayout {
  int num_angles = 16;  ///< L: angle bins over [0, pi), >= 1
  int num_depths = 16;  ///< K: depth bins, >= 1
  int stride = 4;       ///< grasp-centre spacing [px], >= 1

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

/// Dense qualities of one depth map. Centre (row r, col c) is pixel
/// u = c * stride + stride / 2, v = r * stride + stride / 2. Angle bin a is
/// psi = a * pi / L: the closing axis x_G = (cos psi, sin psi) in the image
/// (u right, v down). Depth bin k is the grasp-point depth
/// z = top_depth(r, c, a) + depth_offsets[k] along the optical axis.
struct QualityTensor {
  int rows = 0;        ///< grid rows
  int cols = 0;        ///< grid columns
  int num_angles = 0;  ///< L
  int num_depths = 0;  ///< K
  int stride = 1;      ///< grid spacing [px]
  std::vector<float> quality;     ///< [(r * cols + c) * L + a] * K + k, in [0, 1]
  std::vector<float> top_depth;   ///< [(r * cols + c) * L + a]: nearest surface
                                  ///< depth between the jaws [m] (0: none)
  std::vector<float> depth_offsets;  ///< K offsets added to top_depth [m]
  std::vector<float> opening;     ///< [(r * cols + c) * L + a]: jaw opening to
                                  ///< command before closing [m]

  /// Number of quality entries.
  std::size_t size() const { return quality.size(); }
  /// Flat index of (r, c, a, k).
  std::size_t Index(int r, int c, int a, int k) const {
    return ((static_cast<std::size_t>(r) * cols + c) * num_angles + a) *
               num_depths + k;
  }
  /// Resizes all arrays for a grid (no allocation when the size is unchanged).
  void Resize(int rows, int cols, int num_angles, int num_depths, int stride);
};

/// A 4-DoF grasp in one view: centre pixel, grasp-point depth, angle.
struct Grasp4 {
  double u = 0.0;        ///< centre column [px]
  double v = 0.0;        ///< centre row [px]
  double depth = 0.0;    ///< grasp-point depth along the optical axis [m]
  double angle = 0.0;    ///< psi: closing axis angle in the image [rad]
  double opening = 0.0;  ///< jaw opening to command [m]
  double quality = 0.0;  ///< model quality in [0, 1]
};

/// Decodes flat index `i` of `tensor` into a 4-DoF grasp.
Grasp4 DecodeGrasp(const QualityTensor& tensor, std::size_t i);

/// Opaque per-worker working memory of a QualityModel (owned by the worker).
class QualityScratch {
 public:
  virtual ~QualityScratch() = default;
};

/// A fully convolutional 4-DoF grasp-quality model.
class QualityModel {
 public:
  virtual ~QualityModel() = default;
  /// Short name, e.g. "analytic".
  virtual std::string name() const = 0;
  /// The tensor layout this model produces.
  virtual const QualityLayout& layout() const = 0;
  /// New scratch for one worker; the caller owns it.
  virtual std::unique_ptr<QualityScratch> MakeScratch() const = 0;
  /// Fills `out` with the qualities of `depth` (CV_32FC1 metres, 0 =
  /// unknown) seen through `intrinsics`. `scratch` comes from MakeScratch()
  /// of this model and is used by one thread at a time. `centre_mask`
  /// (optional, owned by the caller): CV_8UC1 of the grid's rows x cols;
  /// centres where it is 0 must get quality 0 and need not be evaluated (the
  /// planner masks centres that see no object).
  virtual void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                        QualityScratch* scratch, QualityTensor* out,
                        const cv::Mat* centre_mask = nullptr) const = 0;
};

/// Mean of the k largest qualities of `tensor` (one pass with a min-heap of
/// k entries held in `buffer`, which the caller owns and reuses). k >= 1.
/// `centre_mask` (optional, caller-owned): the mask the tensor was evaluated
/// with (CV_8UC1, rows x cols); its masked-out centres hold 0 by the model
/// contract and are not read.
double TopKMean(const QualityTensor& tensor, int k, std::vector<float>* buffer,
                const cv::Mat* centre_mask = nullptr);

/// Mean of the k largest per-centre maxima of `tensor` (each grasp centre's
/// best angle and depth; centres beyond the grid count as 0), so that one
/// grasp's depth bins and angles count once. `buffer` and `centre_mask` as
/// for TopKMean. k >= 1.
double TopKCentreMean(const QualityTensor& tensor, int k, std::vector<float>* buffer,
                      const cv::Mat* centre_mask = nullptr);

}  // namespace gads
