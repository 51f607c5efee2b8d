#pragma once
/// @file
/// The built-in geometric quality model (docs/quality-model.md): fingers fit
/// without collision, material between the jaws that fits the opening,
/// antipodal contacts within the friction cone, insertion depth and
/// centring, computed densely with image operations.

#include <memory>
#include <string>

#include "gads/core/gripper.h"
#include "gads/core/quality_model.h"

namespace gads {

/// Parameters of the analytic model (SI units).
struct AnalyticModelConfig {
  QualityLayout layout;          ///< tensor layout
  double friction = 0.5;         ///< mu: friction coefficient, > 0
  double collision_margin = 0.003;  ///< finger clearance above the scene [m], >= 0
  double min_insertion = 0.01;   ///< shallowest useful insertion [m], > 0
  double width_margin = 0.01;    ///< opening beyond the object width [m], >= 0
  /// Term 9 (docs/quality-model.md): the pads' centre row must meet the
  /// material between the jaws (at the run's middle column, nearer than the
  /// fingertips); false keeps only the half-score penalty, so a grasp whose
  /// pads touch the object with their edge alone still scores.
  bool centre_row_contact = false;

  /// Checks every bound above (gads::Checker); on failure writes the first
  /// violation to `*error` (may be null) as "field = value: what".
  bool IsValid(std::string* error) const;
};

/// Geometric FC-GQ-CNN stand-in driven by the gripper's real dimensions.
class AnalyticQualityModel : public QualityModel {
 public:
  /// Validates both configs (throws InputError).
  AnalyticQualityModel(const GripperConfig& gripper,
                       const AnalyticModelConfig& config);
  /// "analytic".
  std::string name() const override { return "analytic"; }
  /// The tensor layout (config().layout).
  const QualityLayout& layout() const override { return config_.layout; }
  /// Working memory for one worker: sized on the first Evaluate(), reused
  /// without allocation by later calls with the same sizes.
  std::unique_ptr<QualityScratch> MakeScratch() const override;
  /// The dense qualities of docs/quality-model.md (QualityModel::Evaluate).
  /// Throws InputError on a null `out`, a scratch from another model, bad
  /// intrinsics, a depth map that does not match them or is smaller than the
  /// stride, or a centre_mask that is not CV_8UC1 of the grid's size.
  void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                QualityScratch* scratch, QualityTensor* out,
                const cv::Mat* centre_mask = nullptr) const override;

  /// The gripper this model was built for.
  const GripperConfig& gripper() const { return gripper_; }
  /// The model parameters.
  const AnalyticModelConfig& config() const { return config_; }

 private:
  GripperConfig gripper_;
  AnalyticModelConfig config_;
};

}  // namespace gads
