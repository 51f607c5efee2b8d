#pragma once
/// @file
/// The learned fully convolutional quality model (docs/learned-model.md): a
/// small network trained in the project's simulator (sim/learn/), run by
/// OpenCV DNN from an ONNX file. It re-scores the grasps the analytic model
/// finds geometrically feasible: the analytic model of the same gripper
/// gives each grasp centre and angle its top_depth, opening and depth
/// offsets, and every bin where the analytic quality is 0 (fingers collide,
/// nothing between the jaws, contacts outside the friction cone) stays 0;
/// every other bin gets the network's quality, calibrated to the analytic
/// scale when the sidecar has a calibration.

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

/// The reference depth ref of LearnedInputNormalisation: the median of the
/// known depths among the top-left rows x cols pixels of `depth` (CV_32FC1
/// metres, 0 = unknown), 0 when none is known. `buffer`: scratch for the
/// median, owned by the caller.
float LearnedReferenceDepth(const cv::Mat& depth, int rows, int cols, std::vector<float>* buffer);

/// Writes the network input of the pixels `window` of `depth` (CV_32FC1
/// metres, 0 = unknown), normalised about `ref`, into `blob` (1 x 1 x
/// window.height x window.width CV_32F, reallocated only when the size
/// changes).
void NormaliseLearnedWindow(const cv::Mat& depth, const cv::Rect& window, float ref,
                            const LearnedInputNormalisation& normalisation, cv::Mat* blob);

/// Writes the network input of `depth` (its top-left rows x cols pixels,
/// normalised about their LearnedReferenceDepth) into `blob` (1 x 1 x rows x
/// cols). `buffer`: scratch for the median, owned by the caller.
void NormaliseLearnedInput(const cv::Mat& depth, int rows, int cols,
                           const LearnedInputNormalisation& normalisation,
                           std::vector<float>* buffer, cv::Mat* blob);

/// The sidecar's `calibration:` (sim/learn/train.py writes it): a monotone
/// piecewise-linear map from the network's quality to the analytic model's
/// scale, fitted by quantile matching over the feasible bins of the training
/// views, so that the planner's thresholds (min_quality) mean what they mean
/// for the analytic model while the ranking stays the network's.
struct LearnedCalibration {
  std::vector<float> network;   ///< knots: network qualities, strictly increasing, in [0, 1]
  std::vector<float> analytic;  ///< knots: analytic qualities, non-decreasing, in (0, 1]
  /// True when the sidecar has none (Apply is the identity).
  bool empty() const { return network.empty(); }
  /// The map at `q`: linear between knots, the end knots' values beyond them.
  float Apply(float q) const;
};

/// How a network's output becomes a quality (the sidecar's
/// network.combine). The analytic model runs first in every case: it
/// supplies the geometry and the feasible bins, and only those are changed.
enum class LearnedCombine {
  /// quality = calibration(sigmoid(z)): the network replaces the analytic
  /// quality (absent network.combine means this).
  kReplace,
  /// quality = sigmoid(logit(q_analytic) + z), q_analytic clamped to
  /// [1e-4, 1 - 1e-4]: the network is a learned correction of the analytic
  /// model (z = 0 leaves it unchanged); no calibration.
  kResidual,
  /// quality = (1 - w) q_analytic + w calibration(sigmoid(z)), w =
  /// network.mean_weight: an ensemble of the two models.
  kMean,
};

/// What the sidecar YAML of a learned model says (path: the .onnx file with
/// the extension .yaml).
struct LearnedModelInfo {
  std::string onnx_path;   ///< the network
  std::string yaml_path;   ///< its sidecar
  QualityLayout layout;    ///< the layout the network was trained for
  LearnedInputNormalisation input;  ///< input normalisation
  std::string reference_input;   ///< reference input .npy (absolute path; "" none)
  std::string reference_output;  ///< reference output .npy (absolute path; "" none)
  /// network.receptive_field: width [px] of the input window that one output
  /// cell reads, for a network whose windows are centred on their cells
  /// ("same" padding); 0 when the sidecar does not say (the network then
  /// always runs on the whole view).
  int receptive_field = 0;
  /// calibration: applied to every network quality (empty: none; always
  /// empty with kResidual).
  LearnedCalibration calibration;
  /// network.combine: "replace" (default), "residual" or "mean".
  LearnedCombine combine = LearnedCombine::kReplace;
  /// network.mean_weight: the network's weight w in (0, 1] with kMean (1 otherwise).
  float mean_weight = 1.0f;
};

/// The quality of one feasible bin from its analytic quality `analytic`
/// (> 0) and the network's logit `z`, as `info.combine` says.
float CombineLearnedQuality(const LearnedModelInfo& info, float analytic, float z);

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
  /// qualities replaced by the network's, corrected by it or averaged with
  /// it (info().combine;
  /// throws as the analytic model does; a network failure is an
  /// InvariantError).
  void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                QualityScratch* scratch, QualityTensor* out,
                const cv::Mat* centre_mask = nullptr) const override;

  /// Runs the network alone on a normalised input blob (1 x 1 x H x W,
  /// H and W multiples of the stride) and returns its output (1 x L*K x
  /// H/stride x W/stride). For tests against the exported reference pair.
  cv::Mat RunNetwork(const cv::Mat& blob, QualityScratch* scratch) const;

  /// Runs the network up to the input of its output head (see
  /// has_sparse_head()) and returns those features (1 x F x H/stride x
  /// W/stride); requires has_sparse_head().
  cv::Mat RunFeatures(const cv::Mat& blob, QualityScratch* scratch) const;

  /// True when the network ends in a 1x1 convolution, a Sigmoid and
  /// Identity layers (as sim/learn/train.py exports it) and the features
  /// before that head, found at load time, reproduce the network's output.
  /// Evaluate() then runs the network to those features and computes the
  /// head (one dot product and a sigmoid) only at the feasible bins instead
  /// of at all L x K channels of every cell.
  bool has_sparse_head() const { return !head_.features_layer.empty(); }

  /// The pixels of a view (`tensor`'s grid, as the analytic model filled it)
  /// that the network must read: the box of the cells with a non-zero
  /// quality widened on each side by the whole cells that hold half the
  /// receptive field from any pixel of a cell, clipped to the grid; the network's output on that window equals
  /// its output on the whole view at every such cell. The whole grid when
  /// the receptive field is unknown; empty when no cell is feasible.
  cv::Rect NetworkWindow(const QualityTensor& tensor) const;

  /// The sidecar's contents.
  const LearnedModelInfo& info() const { return info_; }

 private:
  // The output head of has_sparse_head(): quality of channel ch at a cell
  // with features f = sigmoid(bias[ch] + sum_i weights[ch * F + i] f[i]).
  struct SparseHead {
    std::string features_layer;  // "" = none: the whole network runs
    int num_features = 0;        // F
    std::vector<float> weights;  // channels x F
    std::vector<float> bias;     // channels
  };
  void FindSparseHead();
  // The network's output (`layer` "") or that layer's, checked to be
  // 1 x channels x H/stride x W/stride; `caller` names the public function.
  cv::Mat Forward(const cv::Mat& blob, const std::string& layer, int channels,
                  const char* caller, QualityScratch* scratch) const;
  void ApplyNetwork(const cv::Mat& net_out, const cv::Rect& window, QualityTensor* out) const;
  void ApplySparseHead(const cv::Mat& features, const cv::Rect& window,
                       std::vector<float>* cell_features, QualityTensor* out) const;

  LearnedModelInfo info_;
  std::vector<char> onnx_bytes_;  // the network, read once; each scratch parses it
  AnalyticQualityModel analytic_;
  SparseHead head_;
};

}  // namespace gads
