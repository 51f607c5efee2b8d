#pragma once
/// @file
/// Internal stages of gads::AnalyticQualityModel (not installed; the model's
/// sources and its tests include it). docs/quality-model.md gives the maths;
/// the stages of one Evaluate() call, in order:
///
///  1. SanitiseDepth, ViewReferenceDepth, MakeViewSetup: the input with
///     unknowns set to 0, the view's reference depth and square-pixel frame.
///  2. Flat-centre prefilter (BlockMinMax, NeighbourhoodMinMax,
///     MarkFlatCentres, FillFlatCentres): centres whose neighbourhood cannot
///     enclose material (and masked centres) score 0 at every angle.
///  3. Region of interest (NonFlatBounds, RoiMargin, RoiInFrame): the part of
///     each rotated frame that the non-flat centres read.
///  4. Rotation (ClosingAxis, MakeRotatedFrame, WarpNearest, QuarterTurn,
///     TurnQuarter, ErodeRows): the rotated square-pixel map of an angle and
///     its min filter over the half bands.
///  5. Per-angle scoring (ScoreAngle -> EvaluateCell): every non-flat centre,
///     all K depth bins of one cell at once.
///
/// EvaluateReference() is the plain implementation of the same maths
/// (analytic_quality_model_reference.cc) that the optimised path must equal
/// bit for bit (tests/core/analytic_reference_test.cc).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/analytic_quality_model.h"
#include "gads/core/camera.h"
#include "gads/core/gripper.h"
#include "gads/core/quality_model.h"

namespace gads::analytic_internal {

/// pi.
inline constexpr double kPi = 3.14159265358979323846;
/// +infinity as a float.
inline constexpr float kInfF = std::numeric_limits<float>::infinity();
/// Depth steps steeper than this slope (tan 60 deg) end a surface run along
/// the pad direction (docs/quality-model.md, term 9).
inline constexpr double kRunSlope = 1.7320508075688772;
/// Fractional bits of the fixed-point sample positions of WarpNearest.
inline constexpr int kFixedShift = 16;

/// floor() of a value well inside the int range, without the library call
/// std::floor is on plain x86-64.
inline int FloorToInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
/// Round half up of a value well inside the int range.
inline int RoundToInt(double x) { return FloorToInt(x + 0.5); }

/// Per-worker working memory of the optimised path: sized on the first call,
/// reused (no allocation on repeated calls with the same sizes).
class AnalyticScratch final : public QualityScratch {
 public:
  std::vector<float> source;   ///< the input with unknowns set to 0, W x H
  std::vector<float> samples;  ///< valid centre depths for the view's median
  std::vector<float> block_min, block_max;  ///< per stride x stride block [m]
  std::vector<float> near_min, near_max;    ///< over each centre's neighbourhood [m]
  std::vector<float> tmp_min, tmp_max;      ///< separable-filter pass [m]
  std::vector<std::uint8_t> flat;  ///< per grid centre: 1 = flat or masked
  std::vector<float> rotated;  ///< R: Hr x Wr [m], 0 = unknown
  std::vector<float> turned;   ///< R of the angle + 90 deg: Wr x Hr [m]
  std::vector<float> eroded;   ///< E(y, x) = min R(y .. y + hb, x) [m]
  std::vector<float> pair_min;  ///< min(R(y), R(y + 1)), for E [m]
  /// Columns [begin, end) of each row of R (r_), of E (e_; rows whose hb + 1
  /// source rows are all inside) and of the turned map (t_) that lie inside
  /// the input. Outside them a map is never read.
  std::vector<int> r_begin, r_end, e_begin, e_end, t_begin, t_end;
};

/// The input of one Evaluate() call after sanitising.
struct ViewInputs {
  const float* source = nullptr;  ///< W x H depths [m], unknown = 0
  int width = 0;                  ///< W [px]
  int height = 0;                 ///< H [px]
  const CameraIntrinsics* intrinsics = nullptr;  ///< of the input
  int rows = 0;     ///< grid rows (H / stride)
  int cols = 0;     ///< grid columns (W / stride)
  int stride = 1;   ///< grid spacing [px]
  const cv::Mat* centre_mask = nullptr;  ///< optional CV_8UC1 rows x cols

  /// Normalised image coordinate u of grid column c (its centre pixel).
  double CentreU(int c) const {
    return (c * stride + stride / 2 - intrinsics->cx) / intrinsics->fx;
  }
  /// Normalised image coordinate v of grid row r (its centre pixel).
  double CentreV(int r) const {
    return (r * stride + stride / 2 - intrinsics->cy) / intrinsics->fy;
  }
};

/// View-wide constants (docs/quality-model.md, table of pixel sizes).
struct ViewSetup {
  double f = 1.0;       ///< square-pixel focal length sqrt(fx fy) [px]
  double z_view = 1.0;  ///< median of the valid centre depths [m]
  int hb = 1;           ///< half band: finger width / 2 at z_view [rows]
  int pad = 3;          ///< border of every rotated frame: hb + 2 [px]
};

/// Everything a cell needs that does not change with the angle.
struct CellParams {
  int hb = 1;             ///< half band [rows]
  double f = 1.0;         ///< square-pixel focal length [px]
  double inv_f = 1.0;     ///< 1 / f
  double max_opening = 0.0;       ///< gripper max_opening [m]
  double min_opening = 0.0;       ///< gripper min_opening [m]
  double finger_thickness = 0.0;  ///< [m]
  double finger_length = 0.0;     ///< [m]
  double margin = 0.0;            ///< collision_margin [m]
  double width_margin = 0.0;      ///< [m]
  double min_insertion = 0.0;     ///< [m]
  bool centre_row_contact = false;  ///< term 9's hard condition (config)
  double z_near = 1.0;   ///< nearest valid depth of the view [m]
  int tilt_cap = 0;      ///< floor(mu hb): tilt search limit [columns]
  double inv_mu2 = 1.0;  ///< 1 / mu^2
  double inv_hb = 1.0;   ///< 1 / hb
  double inv_length = 1.0;        ///< 1 / finger_length [1/m]
  double inv_width_margin = 0.0;  ///< 1 / width_margin, 0 when it is 0 [1/m]
  double inv_tolerance = 1.0;     ///< 1 / (max_opening / 2) [1/m]
  const float* offsets = nullptr;  ///< K depth offsets [m]
  int num_depths = 0;              ///< K
};

/// The rotated square-pixel frame of one angle: pixel (x, y) has normalised
/// coordinates ((x - cx) / f, (y - cy) / f) along the sampling axes
/// x = (c, s), y = (-s, c) of the normalised image plane.
struct RotatedFrame {
  double c = 1.0;   ///< cos of the sampling axis
  double s = 0.0;   ///< sin of the sampling axis
  int width = 0;    ///< Wr [px]
  int height = 0;   ///< Hr [px]
  double cx = 0.0;  ///< principal point column [px]
  double cy = 0.0;  ///< principal point row [px]
};

/// Inclusive pixel rectangle [x_lo, x_hi] x [y_lo, y_hi].
struct PixelBox {
  int x_lo = 0, x_hi = -1, y_lo = 0, y_hi = -1;  ///< bounds [px]
};

/// Bounds of the non-flat grid centres in normalised image coordinates.
struct CentreBounds {
  double u[2] = {1e300, -1e300};  ///< min, max of u
  double v[2] = {1e300, -1e300};  ///< min, max of v
};

/// What the cells of one angle read: its rotated map R, the min filter E,
/// their row spans, and the frame's size and principal point column.
struct AngleMaps {
  const float* rotated = nullptr;  ///< R, width x height [m]
  const float* eroded = nullptr;   ///< E, width x height [m]
  const int* r_begin = nullptr;    ///< spans of R rows inside the input
  const int* r_end = nullptr;
  const int* e_begin = nullptr;    ///< spans of E rows
  const int* e_end = nullptr;
  int width = 0;     ///< Wr [px]
  int height = 0;    ///< Hr [px]
  double cx = 0.0;   ///< principal point column [px]
};

// --- 1. Input and view constants -------------------------------------------

/// Copies `depth` (CV_32FC1) into a contiguous W x H buffer with every
/// unknown value (<= 0, NaN, inf) set to 0.
void SanitiseDepth(const cv::Mat& depth, float* out);

/// Fills depth_offsets of `out` (its K bins, docs "Depth bins").
void SetDepthOffsets(const GripperConfig& gripper, const AnalyticModelConfig& config,
                     QualityTensor* out);

/// Median of the valid depths at the grid centres into `*z_view` [m]
/// (`samples` is working memory). False when no centre is valid.
bool ViewReferenceDepth(const ViewInputs& in, std::vector<float>* samples, double* z_view);

/// Square-pixel focal length, half band and frame border of the view.
ViewSetup MakeViewSetup(const CameraIntrinsics& intrinsics, const GripperConfig& gripper,
                        double z_view);

/// Every centre scores 0 (top depth 0, opening max_opening).
void FillNoGrasp(float max_opening, QualityTensor* out);

// --- 2. Flat-centre prefilter ----------------------------------------------

/// Min and max of the valid depths of every stride x stride block into
/// work->block_min / block_max; returns the nearest valid depth of the view
/// (kInfF when none).
float BlockMinMax(const ViewInputs& in, AnalyticScratch* work);

/// Min and max over each block's neighbourhood (the reach of the open jaws
/// at any angle at depth z_near, in blocks) into work->near_min / near_max.
void NeighbourhoodMinMax(const ViewInputs& in, const ViewSetup& view, double max_opening,
                         float z_near, AnalyticScratch* work);

/// work->flat per centre: masked out, or depth range of its neighbourhood
/// below `min_range` (the shallowest depth offset).
void MarkFlatCentres(const ViewInputs& in, float min_range, AnalyticScratch* work);

/// Flat centres: top depth the neighbourhood's nearest depth, opening
/// max_opening, at every angle (their quality, 0, is left as zeroed).
void FillFlatCentres(const ViewInputs& in, const AnalyticScratch& work, float max_opening,
                     QualityTensor* out);

// --- 3. Region of interest -------------------------------------------------

/// Bounds of the non-flat centres; false when every centre is flat.
bool NonFlatBounds(const ViewInputs& in, const AnalyticScratch& work, CentreBounds* bounds);

/// How far [square px] a cell reads around its centre at the nearest depth.
int RoiMargin(const GripperConfig& gripper, const AnalyticModelConfig& config,
              const ViewSetup& view, float z_near);

/// The region of interest in `frame`: the non-flat centres' box, widened by
/// `margin`, clipped to the frame.
PixelBox RoiInFrame(const CentreBounds& bounds, const RotatedFrame& frame, double f,
                    int margin);

// --- 4. Rotation ------------------------------------------------------------

/// The closing axis of angle bin `a` of L, normalised in the square-pixel
/// image plane: (cos psi / fx, sin psi / fy) / norm, psi = a pi / L.
void ClosingAxis(const CameraIntrinsics& intrinsics, int a, int L, double* c, double* s);

/// The frame of sampling axis (c, s): the input's pixel centres rotated,
/// plus `pad` pixels on every side.
RotatedFrame MakeRotatedFrame(const CameraIntrinsics& intrinsics, double f, int pad, double c,
                              double s);

/// The frame of `frame` turned by +90 deg: axes (-s, c), size Hr x Wr,
/// principal point (cy, Wr - 1 - cx); T(x'', y'') = R(Wr - 1 - y'', x'').
RotatedFrame QuarterTurn(const RotatedFrame& frame);

/// `box` of a frame of width Wr, in the quarter-turned frame.
PixelBox QuarterTurn(const PixelBox& box, int Wr);

/// Nearest-neighbour resampling of the sanitised input into `frame`, only
/// over `box` (rows outside it get empty spans). Sample positions are 16.16
/// fixed point (docs "Dense computation"); [span_begin[y], span_end[y]) are
/// the columns of row y inside the input, the rest of the box is 0. With
/// out == nullptr only the spans are computed.
void WarpNearest(const ViewInputs& in, double f, const RotatedFrame& frame, const PixelBox& box,
                 float* out, int* span_begin, int* span_end);

/// The quarter turn T(x'', y'') = R(Wr - 1 - y'', x'') of R (Wr x Hr) over
/// `box` of R.
void TurnQuarter(const float* R, int Wr, int Hr, const PixelBox& box, float* T);

/// E(y, x) = min_{j = 0..hb} R(y + j, x) over the columns where all hb + 1
/// rows are inside the input (E's span). P: working memory of R's size.
void ErodeRows(const float* R, const int* r_begin, const int* r_end, int Wr, int Hr, int hb,
               float* P, float* E, int* e_begin, int* e_end);

// --- 5. Scoring -------------------------------------------------------------

/// Scores one (centre, angle) cell for all K depth bins; (xf, yf): the grasp
/// centre in rotated pixels. q[0..K) must arrive zeroed; writes the bins
/// that hold a grasp, the top depth and the opening of the best bin.
void EvaluateCell(const AngleMaps& maps, const CellParams& params, double xf, double yf,
                  float* q, float* top_depth, float* opening);

/// Scores every non-flat centre at angle bin `a` on its rotated map
/// (`maps.eroded` and its spans are computed here, into `work`). `frame`
/// gives the map's principal point; the centres are placed with
/// ClosingAxis(a).
void ScoreAngle(const ViewInputs& in, const CellParams& params, int a, int L,
                const RotatedFrame& frame, AngleMaps maps, AnalyticScratch* work,
                QualityTensor* out);

// --- Reference --------------------------------------------------------------

/// The plain reference implementation of the whole model (same contract as
/// AnalyticQualityModel::Evaluate, inputs assumed valid): full rotated maps,
/// every bin scored from scratch, no SIMD, no region of interest.
void EvaluateReference(const GripperConfig& gripper, const AnalyticModelConfig& config,
                       const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                       QualityTensor* out, const cv::Mat* centre_mask = nullptr);

}  // namespace gads::analytic_internal
