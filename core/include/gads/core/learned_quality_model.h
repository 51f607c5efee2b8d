#pragma once
/// @file
/// The learned fully convolutional quality model (docs/learned-model.md): a
/// small network trained in the project's simulator (sim/learn/), run by
/// OpenCV DNN from an ONNX file. It re-scores the grasps the analytic model
/// finds geometrically feasible: the analytic model of the same gripper
/// gives each grasp centre and angle its top_depth, opening and depth
/// offsets, and every bin where the analytic quality is 0 (fingers collide,
/// nothing between the jaws, contacts outside the friction cone) stays 0;
/// every other bin gets the network's success probability.

#include <memory>
#include <string>
#include <vector>

#include "gads/core/analytic_quality_model.h"
#include "gads/core/gripper.h"
#include "gads/core/quality_model.h"

namespace gads {

/// How a depth view becomes the network input (the model's sidecar YAML,
/// `input:`): with ref the median of the known depths (for an even count,
/// the lower of the two middle values), a known pixel d becomes
/// clamp((d - ref) / scale, -clip, clip) and an unknown one (0) +clip.
struct LearnedInputNormalisation {
  double scale = 0.05;  ///< metres per unit, > 0
  double clip = 4.0;    ///< bound of the normalised value, > 0
};

/// Writes the network input of `depth` (CV_32FC1 metres, 0 = unknown; its
/// top-left rows x cols pixels) into `blob` (1 x 1 x rows x cols CV_32F,
/// reallocated only when the size changes). `buffer`: scratch for the
/// median, owned by the caller.
void NormaliseLearnedInput(const cv::Mat& depth, int rows, int cols,
                           const LearnedInputNormalisation& normalisation,
                           std::vector<float>* buffer, cv::Mat* blob);

/// What the sidecar YAML of a learned model says (path: the .onnx file with
/// the extension .yaml).
struct LearnedModelInfo {
  std::string onnx_path;   ///< the network
  std::string yaml_path;   ///< its sidecar
  QualityLayout layout;    ///< the layout the network was trained for
  LearnedInputNormalisation input;  ///< input normalisation
  std::string reference_input;   ///< reference input .npy (absolute path; "" none)
  std::string reference_output;  ///< reference output .npy (absolute path; "" none)
};

/// Reads the sidecar of `onnx_path`; throws InputError naming the file and
/// the field when it is missing or malformed.
LearnedModelInfo ReadLearnedModelInfo(const std::string& onnx_path);

/// The model file `planner.model_file` names ("" = the shipped model: the
/// installed share/gads/models/gads-fcq.onnx, else the source tree's
/// models/gads-fcq.onnx).
std::string ResolveModelFile(const std::string& model_file);

/// A learned model behind the QualityModel interface (immutable; each
/// worker's scratch holds its own network instance).
class LearnedQualityModel : public QualityModel {
 public:
  /// Loads `onnx_path` and its sidecar (throws InputError naming the file
  /// when either is missing or malformed, or when the network's layout
  /// differs from `config.layout`). `gripper` and `config` build the
  /// analytic model that supplies the geometry.
  LearnedQualityModel(const std::string& onnx_path, const GripperConfig& gripper,
                      const AnalyticModelConfig& config);
  ~LearnedQualityModel() override;

  /// "learned".
  std::string name() const override { return "learned"; }
  /// The tensor layout (the analytic model's, equal to the network's).
  const QualityLayout& layout() const override { return analytic_.layout(); }
  /// A network instance and the analytic model's scratch for one worker.
  std::unique_ptr<QualityScratch> MakeScratch() const override;
  /// QualityModel::Evaluate: the analytic model's tensor, its non-zero
  /// qualities replaced by the network's (throws as the analytic model does;
  /// a network failure is an InvariantError).
  void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                QualityScratch* scratch, QualityTensor* out,
                const cv::Mat* centre_mask = nullptr) const override;

  /// Runs the network alone on a normalised input blob (1 x 1 x H x W,
  /// H and W multiples of the stride) and returns its output (1 x L*K x
  /// H/stride x W/stride). For tests against the exported reference pair.
  cv::Mat RunNetwork(const cv::Mat& blob, QualityScratch* scratch) const;

  /// The sidecar's contents.
  const LearnedModelInfo& info() const { return info_; }

 private:
  LearnedModelInfo info_;
  std::vector<char> onnx_bytes_;  // the network, read once; each scratch parses it
  AnalyticQualityModel analytic_;
};

}  // namespace gads
