#include "gads/core/analytic_quality_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "analytic_quality_model_internal.h"
#include "gads/core/check.h"
#include "gads/core/depth_image.h"
#include "gads/core/validate.h"

// The formula and its terms are documented in docs/quality-model.md; the
// comments below refer to its section names and term numbers. The stages are
// listed in analytic_quality_model_internal.h.

namespace gads {

bool AnalyticModelConfig::IsValid(std::string* error) const {
  Checker check(error);
  check.Nested("layout.", layout);
  check.Positive("friction", friction);
  check.NonNegative("collision_margin", collision_margin);
  check.Positive("min_insertion", min_insertion);
  check.NonNegative("width_margin", width_margin);
  return check.ok();
}

namespace analytic_internal {
namespace {

// ---------------------------------------------------------------------------
// SIMD helpers.

// Min and max over i in [b, e] of min(A[i], B[i]) (values are finite).
inline void BandMinMax(const float* A, const float* B, int b, int e, float* min_out,
                       float* max_out) {
  float lo = kInfF;
  float hi = 0.0f;
  int i = b;
#if defined(__SSE2__)
  __m128 vlo = _mm_set1_ps(kInfF);
  __m128 vhi = _mm_setzero_ps();
  for (; i + 3 <= e; i += 4) {
    const __m128 d = _mm_min_ps(_mm_loadu_ps(A + i), _mm_loadu_ps(B + i));
    vlo = _mm_min_ps(vlo, d);
    vhi = _mm_max_ps(vhi, d);
  }
  alignas(16) float l4[4];
  alignas(16) float h4[4];
  _mm_store_ps(l4, vlo);
  _mm_store_ps(h4, vhi);
  for (int j = 0; j < 4; ++j) {
    lo = std::min(lo, l4[j]);
    hi = std::max(hi, h4[j]);
  }
#endif
  for (; i <= e; ++i) {
    const float d = std::min(A[i], B[i]);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  *min_out = lo;
  *max_out = hi;
}

// out[x] = min(out[x], in[x]) for x in [b, e).
inline void MinInto(float* __restrict out, const float* __restrict in, int b, int e) {
  int x = b;
#if defined(__SSE2__)
  for (; x + 4 <= e; x += 4) {
    _mm_storeu_ps(out + x, _mm_min_ps(_mm_loadu_ps(out + x), _mm_loadu_ps(in + x)));
  }
#endif
  for (; x < e; ++x) out[x] = std::min(out[x], in[x]);
}

// out[x] = min(a[x], b[x]) for x in [b0, e).
inline void MinOf(float* __restrict out, const float* __restrict a, const float* __restrict b,
                  int b0, int e) {
  int x = b0;
#if defined(__SSE2__)
  for (; x + 4 <= e; x += 4) {
    _mm_storeu_ps(out + x, _mm_min_ps(_mm_loadu_ps(a + x), _mm_loadu_ps(b + x)));
  }
#endif
  for (; x < e; ++x) out[x] = std::min(a[x], b[x]);
}

// Fills row[b, e) of a fixed-point resampled row with src samples, 4 per SSE2
// step; (U, V): the 16.16 position of column b, (DU, DV): per column.
inline void SampleRow(const float* src, int W, int H, std::int64_t U, std::int64_t V,
                      std::int64_t DU, std::int64_t DV, int b, int e, float* row) {
  int x = b;
#if defined(__SSE2__)
  if (W < 32768 && H < 32768) {
    // Four samples at a time in 16.16 int32 lanes; the flat index
    // iv * W + iu comes from one 16-bit multiply-add of (iv, iu) by (W, 1).
    const std::int32_t du32 = static_cast<std::int32_t>(DU);
    const std::int32_t dv32 = static_cast<std::int32_t>(DV);
    __m128i vu = _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(U)),
                               _mm_set_epi32(3 * du32, 2 * du32, du32, 0));
    __m128i vv = _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(V)),
                               _mm_set_epi32(3 * dv32, 2 * dv32, dv32, 0));
    const __m128i step_u = _mm_set1_epi32(4 * du32);
    const __m128i step_v = _mm_set1_epi32(4 * dv32);
    const __m128i weights = _mm_set1_epi32((1 << 16) | W);
    alignas(16) std::int32_t index[4];
    for (; x + 4 <= e; x += 4) {
      const __m128i iu = _mm_srai_epi32(vu, kFixedShift);
      const __m128i iv = _mm_srai_epi32(vv, kFixedShift);
      const __m128i packed = _mm_or_si128(iv, _mm_slli_epi32(iu, 16));
      _mm_store_si128(reinterpret_cast<__m128i*>(index), _mm_madd_epi16(packed, weights));
      row[x] = src[index[0]];
      row[x + 1] = src[index[1]];
      row[x + 2] = src[index[2]];
      row[x + 3] = src[index[3]];
      vu = _mm_add_epi32(vu, step_u);
      vv = _mm_add_epi32(vv, step_v);
    }
    U += (x - b) * DU;
    V += (x - b) * DV;
  }
#else
  (void)H;
#endif
  for (; x < e; ++x, U += DU, V += DV) {
    row[x] = src[static_cast<std::size_t>(V >> kFixedShift) * W +
                 static_cast<std::size_t>(U >> kFixedShift)];
  }
}

// ---------------------------------------------------------------------------
// One cell (docs "Geometry of one grasp").

// A (centre, angle) cell: the two half bands around the centre row, the open
// jaws and the columns inside the input.
struct Cell {
  const float* A = nullptr;      // half band: min over rows [y0 - hb, y0]
  const float* B = nullptr;      // half band: min over rows [y0, y0 + hb]
  const float* R_top = nullptr;  // rotated map row y0 - hb (wedge test)
  const float* R_bot = nullptr;  // rotated map row y0 + hb
  double xf = 0.0, yf = 0.0;     // grasp centre [rotated px]
  int x0 = 0, y0 = 0;            // its pixel
  int hw = 1;                    // jaw window: columns each side
  int lo = 0, hi = 0;            // open jaws: x0 -+ hw
  int span_begin = 0, span_end = 0;  // columns where both half bands are inside
  float dc = 0.0f;               // pad band depth at the centre [m]
  float T = 0.0f;                // top depth: nearest surface in the jaws [m]
  float z_enclosed = 0.0f;       // deeper bins: material reaches the jaws [m]

  // Pad band depth D(i) = min(A(i), B(i)).
  float D(int i) const { return std::min(A[i], B[i]); }
};

// Locates the cell of grasp centre (xf, yf) and measures its open jaws
// (term 1). False: jaws or fingers outside the input or unknown depth in the
// jaws, no grasp at any depth.
inline bool OpenJaws(const AngleMaps& maps, const CellParams& p, double xf, double yf,
                     Cell* cell) {
  const int x0 = RoundToInt(xf);
  const int y0 = RoundToInt(yf);
  const int hb = p.hb;
  if (y0 - hb < 0 || y0 + hb > maps.height - 1) return false;
  const int ya = y0 - hb;
  const int yb = y0;
  cell->span_begin = std::max(maps.e_begin[ya], maps.e_begin[yb]);
  cell->span_end = std::min(maps.e_end[ya], maps.e_end[yb]);
  if (x0 < cell->span_begin || x0 >= cell->span_end) return false;
  const std::size_t Wr = static_cast<std::size_t>(maps.width);
  cell->A = maps.eroded + ya * Wr;
  cell->B = maps.eroded + yb * Wr;
  cell->R_top = maps.rotated + (y0 - hb) * Wr;
  cell->R_bot = maps.rotated + (y0 + hb) * Wr;
  cell->xf = xf;
  cell->yf = yf;
  cell->x0 = x0;
  cell->y0 = y0;
  cell->dc = cell->D(x0);
  if (!(cell->dc > 0.0f)) return false;  // unknown at the centre
  const double s_c = p.f / cell->dc;   // px per metre at the centre's depth
  cell->hw = std::max(1, FloorToInt(0.5 * p.max_opening * s_c));
  const int reach =
      FloorToInt((0.5 * p.max_opening + p.finger_thickness + p.margin) * s_c) + 3;
  if (x0 - reach < cell->span_begin || x0 + reach >= cell->span_end) return false;
  cell->lo = x0 - cell->hw;
  cell->hi = x0 + cell->hw;
  // One pass over the open jaws: T, and the deepest surface on each side of
  // the centre. The run around the centre reaches the left jaw exactly when
  // every column of [lo, x0] is nearer than z, i.e. when z > max_left; so
  // bins with z > min(max_left, max_right) are hopeless.
  float T_left, T_right, max_left, max_right;
  BandMinMax(cell->A, cell->B, cell->lo, x0, &T_left, &max_left);
  BandMinMax(cell->A, cell->B, x0, cell->hi, &T_right, &max_right);
  cell->T = std::min(T_left, T_right);
  if (!(cell->T > 0.0f)) return false;  // unknown depth between the jaws
  cell->z_enclosed = std::min(max_left, max_right);
  return true;
}

// The material run (term 2): contiguous columns [xl, xr] around the centre
// with D < z, and its nearest depth.
struct Run {
  int xl = 0, xr = 0;
  float top = 0.0f;  // [m]
};

// Grows `run` to bin depth z. Runs only grow with z, so the expansion is
// amortised over the bins.
inline void GrowRun(const Cell& cell, float z, Run* run) {
  while (run->xl > cell.lo && cell.D(run->xl - 1) < z) {
    --run->xl;
    run->top = std::min(run->top, cell.D(run->xl));
  }
  while (run->xr < cell.hi && cell.D(run->xr + 1) < z) {
    ++run->xr;
    run->top = std::min(run->top, cell.D(run->xr));
  }
}

// The grasp of one bin before its contact and collision tests.
struct BinGrasp {
  double X0 = 0.0;    // grasp centre along x_G [m]
  double open = 0.0;  // commanded opening [m]
  double s_ins = 0.0, s_width = 0.0, s_cx = 0.0;  // terms 6, 7, 8
};

// Insertion (6), contacts and opening (3), width (7) and centring across (8)
// of the bin at depth z. False: one of them fails (quality 0).
inline bool MeasureGrasp(const AngleMaps& maps, const CellParams& p, const Cell& cell,
                         const Run& run, float z, BinGrasp* g) {
  const double insertion = static_cast<double>(z) - run.top;
  if (insertion < p.min_insertion) return false;
  g->s_ins = std::min(1.0, insertion * p.inv_length);
  // Contacts at the pixel edges, exact perspective at each one's own depth.
  const double Dl = cell.D(run.xl);
  const double Dr = cell.D(run.xr);
  const double Xl = (run.xl - 0.5 - maps.cx) * Dl * p.inv_f;
  const double Xr = (run.xr + 0.5 - maps.cx) * Dr * p.inv_f;
  g->X0 = (cell.xf - maps.cx) * z * p.inv_f;
  const double width = Xr - Xl;
  if (width <= p.min_opening) return false;
  if (p.width_margin > 0) {
    g->s_width = std::clamp((p.max_opening - width) * p.inv_width_margin, 0.0, 1.0);
  } else {
    g->s_width = width <= p.max_opening ? 1.0 : 0.0;
  }
  if (g->s_width <= 0.0) return false;
  // Symmetric about the grasp centre, clearing the farther contact.
  g->open = std::min(p.max_opening,
                     2.0 * std::max(g->X0 - Xl, Xr - g->X0) + 2.0 * p.width_margin);
  const double dx = std::abs(0.5 * (Xl + Xr) - g->X0);
  g->s_cx = 1.0 - dx * p.inv_tolerance;
  return !(g->s_cx <= 0.0);
}

// Surface steepness cot = dX / dd across one contact (term 5), cached while
// the contact column does not change.
struct Steepness {
  int at = -1;  // contact column of `cot`
  double cot = 0.0;
};

// cot of the contact at column x whose outer neighbour is x + side: the
// outer column's lateral position beyond the contact's per metre of depth
// step (D(outer) >= z > D(x)); an overhang (<= 0) gives 0.
inline double ContactCot(const AngleMaps& maps, const CellParams& p, const Cell& cell, int x,
                         int side) {
  const int outer = x + side;
  const double Dc = cell.D(x);
  const double Do = cell.D(outer);
  const double dd = Do - Dc;  // > 0 by construction
  const double Xc = (x - maps.cx) * Dc;
  const double Xo = (outer - maps.cx) * Do;
  const double dX = (side > 0 ? Xo - Xc : Xc - Xo) * p.inv_f;
  return dX > 0 ? dX / dd : 0.0;
}

// Offset j in [0, n] of the first column x + inward j of `row` with material
// (< z), -1 if none.
inline int FirstMaterial(const float* row, int x, int inward, int n, float z) {
  for (int j = 0; j <= n; ++j) {
    if (row[x + inward * j] < z) return j;
  }
  return -1;
}

// Antipodal contact within the friction cone (term 5) for one side of the
// run: side -1 is the left contact (column xl, outward normal -x_G), +1 the
// right one (xr, +x_G). Writes a = 1 - (cot^2 + t^2) / mu^2; false when the
// tilt search finds no material or a <= 0.
inline bool ContactInCone(const AngleMaps& maps, const CellParams& p, const Cell& cell,
                          const Run& run, int side, float z, Steepness* steep, double* a) {
  const int x = side < 0 ? run.xl : run.xr;
  const int inward = -side;
  const int across = run.xr - run.xl;  // columns from this contact to the other
  if (x != steep->at) {
    steep->at = x;
    steep->cot = ContactCot(maps, p, cell, x, side);
  }
  // Tilt: first columns of A and B with material, within tilt_cap columns.
  const int reach = std::min(p.tilt_cap, across);
  int ja = -1, jb = -1;
  for (int j = 0; j <= reach && (ja < 0 || jb < 0); ++j) {
    const int i = x + inward * j;
    if (ja < 0 && cell.A[i] < z) ja = j;
    if (jb < 0 && cell.B[i] < z) jb = j;
  }
  if (ja < 0 || jb < 0) return false;
  const int tilt = std::abs(ja - jb);
  // Wedge: where the outermost pad rows meet the material (0 if one never).
  const int et = FirstMaterial(cell.R_top, x, inward, across, z);
  const int eb = FirstMaterial(cell.R_bot, x, inward, across, z);
  const int wedge = (et >= 0 && eb >= 0) ? std::min(et, eb) : 0;
  const double t = std::max(tilt, wedge) * p.inv_hb;
  const double cot = steep->cot;
  *a = 1.0 - (cot * cot + t * t) * p.inv_mu2;
  return !(*a <= 0.0);
}

// R(y, x), 0 outside the input.
inline float RotatedAt(const AngleMaps& maps, int x, int y) {
  return (x >= maps.r_begin[y] && x < maps.r_end[y])
             ? maps.rotated[static_cast<std::size_t>(y) * maps.width + x]
             : 0.0f;
}

// Last row of the depth-continuous surface run through row y0 of column x,
// stepping by `step` (-1 up, +1 down), at most `cap` rows.
inline int SurfaceRunEnd(const AngleMaps& maps, int x, int y0, int step, int cap,
                         double slope_px) {
  int y = y0;
  while (y + step >= 0 && y + step <= maps.height - 1 && (y - y0) * step < cap) {
    const float a = RotatedAt(maps, x, y + step);
    const float b = RotatedAt(maps, x, y);
    if (!(a > 0.0f) || std::abs(a - b) > slope_px * b) break;
    y += step;
  }
  return y;
}

// Centring along the pads (term 9) at the run's middle column, for fingertips
// at depth z; 0 when centre_row_contact asks for material on the centre row.
inline double PadCentring(const AngleMaps& maps, const CellParams& p, const Cell& cell,
                          const Run& run, float z) {
  const int xm = (run.xl + run.xr) / 2;
  if (p.centre_row_contact) {
    const float centre = RotatedAt(maps, xm, cell.y0);
    if (!(centre > 0.0f && centre < z)) return 0.0;
  }
  const int cap = 2 * cell.hw;
  const double slope_px = kRunSlope / p.f;  // allowed step per metre of depth
  const int y_up = SurfaceRunEnd(maps, xm, cell.y0, -1, cap, slope_px);
  const int y_dn = SurfaceRunEnd(maps, xm, cell.y0, +1, cap, slope_px);
  const double half = std::max(1.0, 0.5 * (y_dn - y_up + 1));
  const double dy = std::abs(cell.yf - 0.5 * (y_up + y_dn));
  return 1.0 - 0.5 * std::min(1.0, dy / half);
}

// Does a finger spanning [X_lo, X_hi] along x_G (metres, margins included),
// swept from above down to depth z_clear, meet the scene (term 4)? Exact
// perspective: column i holds material from depth D(i) on, at lateral
// positions (i -+ 1/2 - cx') D(i) / f. Candidate columns are where the
// finger projects for depths in [z_near, z_clear], within the input.
inline bool FingerHits(const AngleMaps& maps, const CellParams& p, const Cell& cell,
                       double X_lo, double X_hi, double z_clear) {
  const double a = p.f / p.z_near;
  const double b = p.f / z_clear;
  const double p_lo = std::min(X_lo * a, X_lo * b) + maps.cx;
  const double p_hi = std::max(X_hi * a, X_hi * b) + maps.cx;
  // At the fingertip depth the finger must be inside the input.
  if (X_lo * b + maps.cx < cell.span_begin || X_hi * b + maps.cx > cell.span_end - 1) {
    return true;
  }
  const int i0 = std::max(cell.span_begin, RoundToInt(p_lo));
  const int i1 = std::min(cell.span_end - 1, RoundToInt(p_hi));
  for (int i = i0; i <= i1; ++i) {
    const double d = cell.D(i);
    if (!(d < z_clear)) continue;
    if (!(d > 0.0)) return true;  // unknown
    const double X_near = (i - 0.5 - maps.cx) * d * p.inv_f;
    const double X_far = (i + 0.5 - maps.cx) * d * p.inv_f;
    if (X_far >= X_lo && X_near <= X_hi) return true;
  }
  return false;
}

// Either finger at opening `open` around X0 meets the scene above z + margin.
inline bool FingersCollide(const AngleMaps& maps, const CellParams& p, const Cell& cell,
                           double X0, double open, float z) {
  const double half = 0.5 * open;
  const double z_clear = z + p.margin;
  return FingerHits(maps, p, cell, X0 - half - p.finger_thickness - p.margin,
                    X0 - half + p.margin, z_clear) ||
         FingerHits(maps, p, cell, X0 + half - p.margin,
                    X0 + half + p.finger_thickness + p.margin, z_clear);
}

// The K bins of an open cell, shallowest first: cheap tests first, the
// y-run once per cell (at the first bin that passes terms 1-8), the finger
// test last. Writes q[k] and, for the best bin, the opening.
inline void ScoreBins(const AngleMaps& maps, const CellParams& p, const Cell& cell, float* q,
                      float* opening) {
  const int K = p.num_depths;
  const float* offsets = p.offsets;
  // Shallowest bin enclosed, deepest bin with material at the centre.
  if (!(cell.T + offsets[0] <= cell.z_enclosed) || !(cell.dc < cell.T + offsets[K - 1])) return;
  Run run;
  run.xl = run.xr = cell.x0;
  run.top = cell.dc;
  Steepness left, right;
  bool have_y = false;
  double s_cy = 1.0;
  float best_q = 0.0f;
  int k = 0;  // first bin with material at the centre above the fingertips
  while (k < K && !(cell.dc < cell.T + offsets[k])) ++k;
  for (; k < K; ++k) {
    const float z = cell.T + offsets[k];
    if (!(z <= cell.z_enclosed)) break;  // the material reaches the open jaws
    GrowRun(cell, z, &run);
    // Material as wide as the opening (deeper bins only widen the run).
    if (run.xl == cell.lo || run.xr == cell.hi) break;
    BinGrasp g;
    if (!MeasureGrasp(maps, p, cell, run, z, &g)) continue;
    double a_left, a_right;
    if (!ContactInCone(maps, p, cell, run, -1, z, &left, &a_left) ||
        !ContactInCone(maps, p, cell, run, +1, z, &right, &a_right)) {
      continue;
    }
    const double s_anti = std::min(a_left, a_right);
    if (!have_y) {
      have_y = true;
      s_cy = PadCentring(maps, p, cell, run, z);
      if (!(s_cy > 0.0)) return;  // every bin of the cell scores 0
    }
    if (FingersCollide(maps, p, cell, g.X0, g.open, z)) continue;
    const double quality = g.s_ins * g.s_width * s_anti * g.s_cx * s_cy;
    const float qf = static_cast<float>(std::clamp(quality, 0.0, 1.0));
    q[k] = qf;
    if (qf > best_q) {
      best_q = qf;
      *opening = static_cast<float>(g.open);
    }
  }
}

// ---------------------------------------------------------------------------
// Evaluate() helpers.

// The model's scratch after checking every argument of Evaluate().
AnalyticScratch* CheckArguments(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                                const QualityLayout& layout, QualityScratch* scratch,
                                const QualityTensor* out, const cv::Mat* centre_mask) {
  GADS_THROW_UNLESS(out != nullptr, "AnalyticQualityModel::Evaluate: out must not be null");
  auto* work = dynamic_cast<AnalyticScratch*>(scratch);
  GADS_THROW_UNLESS(work != nullptr,
                    "AnalyticQualityModel::Evaluate: scratch must come from "
                    "AnalyticQualityModel::MakeScratch()");
  // Function-local statics: the names are built once, so that repeated calls
  // allocate nothing.
  static const std::string kWhatIntrinsics = "AnalyticQualityModel::Evaluate: intrinsics";
  static const std::string kWhatDepth = "AnalyticQualityModel::Evaluate";
  ThrowIfInvalid(intrinsics, kWhatIntrinsics);
  CheckDepthMatchesIntrinsics(depth, intrinsics, kWhatDepth);
  const int stride = layout.stride;
  const int rows = depth.rows / stride;
  const int cols = depth.cols / stride;
  GADS_THROW_UNLESS(rows >= 1 && cols >= 1,
                    "AnalyticQualityModel::Evaluate: depth map " << depth.cols << "x"
                        << depth.rows << " is smaller than layout.stride = " << stride);
  GADS_THROW_UNLESS(centre_mask == nullptr ||
                        (centre_mask->type() == CV_8UC1 && centre_mask->rows == rows &&
                         centre_mask->cols == cols),
                    "AnalyticQualityModel::Evaluate: centre_mask must be CV_8UC1 of the grid's "
                        << cols << "x" << rows << " centres");
  return work;
}

// Grows the per-angle buffers of `work` for a frame (never shrinks them).
void ReserveFrame(const RotatedFrame& frame, bool turned, AnalyticScratch* work) {
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  const std::size_t lines = static_cast<std::size_t>(std::max(frame.width, frame.height));
  if (work->rotated.size() < n) {
    work->rotated.resize(n);
    work->eroded.resize(n);
    work->pair_min.resize(n);
  }
  if (turned && work->turned.size() < n) work->turned.resize(n);
  if (work->r_begin.size() < lines) {
    for (auto* v : {&work->r_begin, &work->r_end, &work->e_begin, &work->e_end,
                    &work->t_begin, &work->t_end}) {
      v->resize(lines);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// 1. Input and view constants.

void SanitiseDepth(const cv::Mat& depth, float* out) {
  for (int v = 0; v < depth.rows; ++v) {
    const float* in = depth.ptr<float>(v);
    float* o = out + static_cast<std::size_t>(v) * depth.cols;
    for (int u = 0; u < depth.cols; ++u) {
      const float d = in[u];
      o[u] = (d > 0.0f && d < kInfF) ? d : 0.0f;
    }
  }
}

void SetDepthOffsets(const GripperConfig& gripper, const AnalyticModelConfig& config,
                     QualityTensor* out) {
  // Insertions spread over [min_insertion, finger_length].
  const int K = out->num_depths;
  const double span = gripper.finger_length - config.min_insertion;
  for (int k = 0; k < K; ++k) {
    out->depth_offsets[k] = static_cast<float>(config.min_insertion + (k + 0.5) / K * span);
  }
}

bool ViewReferenceDepth(const ViewInputs& in, std::vector<float>* samples, double* z_view) {
  samples->clear();
  samples->reserve(static_cast<std::size_t>(in.rows) * in.cols);
  for (int r = 0; r < in.rows; ++r) {
    const float* row =
        in.source + static_cast<std::size_t>(r * in.stride + in.stride / 2) * in.width;
    for (int c = 0; c < in.cols; ++c) {
      const float d = row[c * in.stride + in.stride / 2];
      if (d > 0.0f) samples->push_back(d);
    }
  }
  if (samples->empty()) return false;
  std::nth_element(samples->begin(), samples->begin() + samples->size() / 2, samples->end());
  *z_view = (*samples)[samples->size() / 2];
  return true;
}

ViewSetup MakeViewSetup(const CameraIntrinsics& intrinsics, const GripperConfig& gripper,
                        double z_view) {
  ViewSetup view;
  view.z_view = z_view;
  view.f = std::sqrt(intrinsics.fx * intrinsics.fy);
  view.hb = std::max(1, RoundToInt(0.5 * gripper.finger_width * view.f / z_view));
  view.pad = view.hb + 2;
  return view;
}

void FillNoGrasp(float max_opening, QualityTensor* out) {
  std::fill(out->quality.begin(), out->quality.end(), 0.0f);
  std::fill(out->top_depth.begin(), out->top_depth.end(), 0.0f);
  std::fill(out->opening.begin(), out->opening.end(), max_opening);
}

// ---------------------------------------------------------------------------
// 2. Flat-centre prefilter (docs "Dense computation"): a centre can only
// score where the depth range within reach of its jaws, over all angles, is
// at least the shallowest depth offset.

float BlockMinMax(const ViewInputs& in, AnalyticScratch* work) {
  const int stride = in.stride;
  const int nbc = (in.width + stride - 1) / stride;
  const int nbr = (in.height + stride - 1) / stride;
  const std::size_t nb = static_cast<std::size_t>(nbc) * nbr;
  for (auto* v : {&work->block_min, &work->block_max, &work->tmp_min, &work->tmp_max,
                  &work->near_min, &work->near_max}) {
    v->resize(nb);
  }
  std::fill(work->block_min.begin(), work->block_min.end(), kInfF);
  std::fill(work->block_max.begin(), work->block_max.end(), 0.0f);
  for (int v = 0; v < in.height; ++v) {
    const float* row = in.source + static_cast<std::size_t>(v) * in.width;
    float* bmin = work->block_min.data() + static_cast<std::size_t>(v / stride) * nbc;
    float* bmax = work->block_max.data() + static_cast<std::size_t>(v / stride) * nbc;
    for (int bc = 0; bc < nbc; ++bc) {
      const int u_end = std::min(in.width, (bc + 1) * stride);
      float lo = bmin[bc], hi = bmax[bc];
      for (int u = bc * stride; u < u_end; ++u) {
        const float d = row[u];
        if (d > 0.0f) {
          lo = std::min(lo, d);
          hi = std::max(hi, d);
        }
      }
      bmin[bc] = lo;
      bmax[bc] = hi;
    }
  }
  return *std::min_element(work->block_min.begin(), work->block_min.end());
}

void NeighbourhoodMinMax(const ViewInputs& in, const ViewSetup& view, double max_opening,
                         float z_near, AnalyticScratch* work) {
  const int stride = in.stride;
  const int nbc = (in.width + stride - 1) / stride;
  const int nbr = (in.height + stride - 1) / stride;
  // Largest reach of the jaw window [square px]: at the nearest depth.
  const double f = view.f;
  const double hw_max = 0.5 * max_opening * f / z_near;
  const double rad = std::sqrt(hw_max * hw_max + static_cast<double>(view.hb) * view.hb) + 2.0;
  const int rbu = static_cast<int>(std::ceil((rad * in.intrinsics->fx / f + stride) / stride));
  const int rbv = static_cast<int>(std::ceil((rad * in.intrinsics->fy / f + stride) / stride));
  for (int br = 0; br < nbr; ++br) {  // along rows
    const std::size_t o = static_cast<std::size_t>(br) * nbc;
    for (int bc = 0; bc < nbc; ++bc) {
      float lo = kInfF, hi = 0.0f;
      for (int j = std::max(0, bc - rbu); j <= std::min(nbc - 1, bc + rbu); ++j) {
        lo = std::min(lo, work->block_min[o + j]);
        hi = std::max(hi, work->block_max[o + j]);
      }
      work->tmp_min[o + bc] = lo;
      work->tmp_max[o + bc] = hi;
    }
  }
  for (int br = 0; br < nbr; ++br) {  // then along columns
    for (int bc = 0; bc < nbc; ++bc) {
      float lo = kInfF, hi = 0.0f;
      for (int j = std::max(0, br - rbv); j <= std::min(nbr - 1, br + rbv); ++j) {
        lo = std::min(lo, work->tmp_min[static_cast<std::size_t>(j) * nbc + bc]);
        hi = std::max(hi, work->tmp_max[static_cast<std::size_t>(j) * nbc + bc]);
      }
      work->near_min[static_cast<std::size_t>(br) * nbc + bc] = lo;
      work->near_max[static_cast<std::size_t>(br) * nbc + bc] = hi;
    }
  }
}

void MarkFlatCentres(const ViewInputs& in, float min_range, AnalyticScratch* work) {
  const int nbc = (in.width + in.stride - 1) / in.stride;
  work->flat.resize(static_cast<std::size_t>(in.rows) * in.cols);
  for (int r = 0; r < in.rows; ++r) {
    for (int c = 0; c < in.cols; ++c) {
      const std::size_t b = static_cast<std::size_t>(r) * nbc + c;
      // Centres the caller masked out are treated as flat (quality 0).
      const bool masked = in.centre_mask != nullptr && in.centre_mask->at<uchar>(r, c) == 0;
      const bool flat = masked || !(work->near_max[b] - work->near_min[b] >= min_range);
      work->flat[static_cast<std::size_t>(r) * in.cols + c] = flat ? 1 : 0;
    }
  }
}

void FillFlatCentres(const ViewInputs& in, const AnalyticScratch& work, float max_opening,
                     QualityTensor* out) {
  const int L = out->num_angles;
  const int nbc = (in.width + in.stride - 1) / in.stride;
  for (int r = 0; r < in.rows; ++r) {
    for (int c = 0; c < in.cols; ++c) {
      const std::size_t centre = static_cast<std::size_t>(r) * in.cols + c;
      if (!work.flat[centre]) continue;
      // Top depth: the nearest surface within reach (within one depth
      // offset of the exact one).
      const float nearest = work.near_min[static_cast<std::size_t>(r) * nbc + c];
      // (Their qualities are already 0: Evaluate() zeroes the whole tensor at once.)
      std::fill_n(out->top_depth.begin() + centre * L, L, nearest < kInfF ? nearest : 0.0f);
      std::fill_n(out->opening.begin() + centre * L, L, max_opening);
    }
  }
}

// ---------------------------------------------------------------------------
// 3. Region of interest: only the part of each rotated frame that the
// non-flat centres read is resampled.

bool NonFlatBounds(const ViewInputs& in, const AnalyticScratch& work, CentreBounds* bounds) {
  for (int r = 0; r < in.rows; ++r) {
    for (int c = 0; c < in.cols; ++c) {
      if (work.flat[static_cast<std::size_t>(r) * in.cols + c]) continue;
      const double au = in.CentreU(c);
      const double av = in.CentreV(r);
      bounds->u[0] = std::min(bounds->u[0], au);
      bounds->u[1] = std::max(bounds->u[1], au);
      bounds->v[0] = std::min(bounds->v[0], av);
      bounds->v[1] = std::max(bounds->v[1], av);
    }
  }
  return bounds->u[0] <= bounds->u[1];
}

int RoiMargin(const GripperConfig& gripper, const AnalyticModelConfig& config,
              const ViewSetup& view, float z_near) {
  const double scale_near = view.f / z_near;
  const double fingers =
      (0.5 * gripper.max_opening + gripper.finger_thickness + config.collision_margin) *
          scale_near + 3.0;
  const double pad_run = gripper.max_opening * scale_near + 2.0 + view.hb;
  return static_cast<int>(std::ceil(std::max(fingers, pad_run))) + 2;
}

PixelBox RoiInFrame(const CentreBounds& bounds, const RotatedFrame& frame, double f,
                    int margin) {
  double rx[2] = {1e300, -1e300}, ry[2] = {1e300, -1e300};
  for (double u : bounds.u) {
    for (double v : bounds.v) {
      const double x = frame.cx + f * (frame.c * u + frame.s * v);
      const double y = frame.cy + f * (-frame.s * u + frame.c * v);
      rx[0] = std::min(rx[0], x);
      rx[1] = std::max(rx[1], x);
      ry[0] = std::min(ry[0], y);
      ry[1] = std::max(ry[1], y);
    }
  }
  PixelBox box;
  box.x_lo = std::max(0, FloorToInt(rx[0]) - margin);
  box.x_hi = std::min(frame.width - 1, FloorToInt(rx[1]) + 1 + margin);
  box.y_lo = std::max(0, FloorToInt(ry[0]) - margin);
  box.y_hi = std::min(frame.height - 1, FloorToInt(ry[1]) + 1 + margin);
  return box;
}

// ---------------------------------------------------------------------------
// 4. Rotation.

void ClosingAxis(const CameraIntrinsics& intrinsics, int a, int L, double* c, double* s) {
  // Angle bin a is the image angle psi = a pi / L of the closing axis
  // (docs/frames.md): in the camera frame x_G is along (cos psi / fx,
  // sin psi / fy, 0).
  const double psi = a * kPi / L;
  const double dx = std::cos(psi) / intrinsics.fx;
  const double dy = std::sin(psi) / intrinsics.fy;
  const double n = std::hypot(dx, dy);
  *c = dx / n;
  *s = dy / n;
}

RotatedFrame MakeRotatedFrame(const CameraIntrinsics& intrinsics, double f, int pad, double c,
                              double s) {
  // Normalised coordinates of the image border's pixel centres (not edges:
  // with f = fx = fy the angle-0 frame then puts every input pixel centre on
  // an integer column, an exact copy), and their bounding box when rotated.
  const double nu[2] = {(0.0 - intrinsics.cx) / intrinsics.fx,
                        (intrinsics.width - 1.0 - intrinsics.cx) / intrinsics.fx};
  const double nv[2] = {(0.0 - intrinsics.cy) / intrinsics.fy,
                        (intrinsics.height - 1.0 - intrinsics.cy) / intrinsics.fy};
  double ax_min = 1e300, ax_max = -1e300, ay_min = 1e300, ay_max = -1e300;
  for (double u : nu) {
    for (double v : nv) {
      const double ax = c * u + s * v;
      const double ay = -s * u + c * v;
      ax_min = std::min(ax_min, ax);
      ax_max = std::max(ax_max, ax);
      ay_min = std::min(ay_min, ay);
      ay_max = std::max(ay_max, ay);
    }
  }
  RotatedFrame frame;
  frame.c = c;
  frame.s = s;
  frame.width = static_cast<int>(std::ceil((ax_max - ax_min) * f)) + 2 * pad;
  frame.height = static_cast<int>(std::ceil((ay_max - ay_min) * f)) + 2 * pad;
  frame.cx = -ax_min * f + pad;
  frame.cy = -ay_min * f + pad;
  return frame;
}

RotatedFrame QuarterTurn(const RotatedFrame& frame) {
  RotatedFrame turned;
  turned.c = -frame.s;
  turned.s = frame.c;
  turned.width = frame.height;
  turned.height = frame.width;
  turned.cx = frame.cy;
  turned.cy = frame.width - 1 - frame.cx;
  return turned;
}

PixelBox QuarterTurn(const PixelBox& box, int Wr) {
  PixelBox turned;
  turned.x_lo = box.y_lo;
  turned.x_hi = box.y_hi;
  turned.y_lo = Wr - 1 - box.x_hi;
  turned.y_hi = Wr - 1 - box.x_lo;
  return turned;
}

namespace {

// The 16.16 fixed-point sampling of one row of a rotated frame: the input
// position of column 0 (u0, v0; +0.5 so that flooring rounds to the nearest
// pixel) and its steps per column, in double and in fixed point.
struct RowSampling {
  double u0 = 0.0, v0 = 0.0, du = 0.0, dv = 0.0;
  std::int64_t U0 = 0, V0 = 0, DU = 0, DV = 0;
};

// Columns [*begin, *end) of `box` whose samples are inside the W x H input.
// u and v are linear in x, so they form one interval: clipped in double
// first, then trimmed with the exact fixed-point test at both ends.
void RowSpan(const RowSampling& rs, int W, int H, const PixelBox& box, int* begin, int* end) {
  double xa = box.x_lo, xb = static_cast<double>(box.x_hi + 1);
  auto clip = [&](double p0, double dp, double limit) {
    if (std::abs(dp) < 1e-12) {
      if (p0 < 0.0 || p0 >= limit) xb = xa;  // empty
      return;
    }
    double t0 = (0.0 - p0) / dp;
    double t1 = (limit - p0) / dp;
    if (t0 > t1) std::swap(t0, t1);
    xa = std::max(xa, t0);
    xb = std::min(xb, t1);
  };
  clip(rs.u0, rs.du, W);
  clip(rs.v0, rs.dv, H);
  // (xa, xb are clamped first: the clip may leave them far outside.)
  const double x_end_box = static_cast<double>(box.x_hi + 1);
  xa = std::min(std::max(xa, static_cast<double>(box.x_lo)), x_end_box);
  xb = std::min(std::max(xb, xa), x_end_box);
  int x_begin = std::max(box.x_lo, FloorToInt(xa) - 1);
  int x_end = std::max(x_begin, std::min(box.x_hi + 1, FloorToInt(xb) + 2));
  auto inside = [&](int x) {
    const std::int64_t iu = (rs.U0 + x * rs.DU) >> kFixedShift;
    const std::int64_t iv = (rs.V0 + x * rs.DV) >> kFixedShift;
    return iu >= 0 && iu < W && iv >= 0 && iv < H;
  };
  while (x_begin < x_end && !inside(x_begin)) ++x_begin;
  while (x_end > x_begin && !inside(x_end - 1)) --x_end;
  *begin = x_begin;
  *end = x_end;
}

}  // namespace

void WarpNearest(const ViewInputs& in, double f, const RotatedFrame& frame, const PixelBox& box,
                 float* out, int* span_begin, int* span_end) {
  constexpr double kOne = 1 << kFixedShift;
  const CameraIntrinsics& K = *in.intrinsics;
  const double c = frame.c;
  const double s = frame.s;
  RowSampling rs;
  rs.du = K.fx * c / f;  // input u per output column
  rs.dv = K.fy * s / f;  // input v per output column
  rs.DU = static_cast<std::int64_t>(std::llround(rs.du * kOne));
  rs.DV = static_cast<std::int64_t>(std::llround(rs.dv * kOne));
  for (int y = 0; y < frame.height; ++y) {
    if (y < box.y_lo || y > box.y_hi) {
      span_begin[y] = 0;
      span_end[y] = 0;
      continue;
    }
    const double ay = (y - frame.cy) / f;
    const double ax0 = -frame.cx / f;
    rs.u0 = K.cx + K.fx * (c * ax0 - s * ay) + 0.5;
    rs.v0 = K.cy + K.fy * (s * ax0 + c * ay) + 0.5;
    rs.U0 = static_cast<std::int64_t>(std::floor(rs.u0 * kOne));
    rs.V0 = static_cast<std::int64_t>(std::floor(rs.v0 * kOne));
    RowSpan(rs, in.width, in.height, box, &span_begin[y], &span_end[y]);
    if (out == nullptr) continue;
    const int b = span_begin[y];
    const int e = span_end[y];
    float* row = out + static_cast<std::size_t>(y) * frame.width;
    std::fill(row + box.x_lo, row + b, 0.0f);
    SampleRow(in.source, in.width, in.height, rs.U0 + b * rs.DU, rs.V0 + b * rs.DV, rs.DU,
              rs.DV, b, e, row);
    std::fill(row + e, row + box.x_hi + 1, 0.0f);
  }
}

void TurnQuarter(const float* R, int Wr, int Hr, const PixelBox& box, float* T) {
  // R is 0 outside its spans inside the box, so T is 0 outside the input too.
  const int y_end = box.y_hi + 1;
  const int x_end = box.x_hi + 1;
  int y0 = box.y_lo;
#if defined(__SSE2__)
  for (; y0 + 4 <= y_end; y0 += 4) {
    int x0 = box.x_lo;
    for (; x0 + 4 <= x_end; x0 += 4) {
      __m128 r0 = _mm_loadu_ps(R + static_cast<std::size_t>(y0) * Wr + x0);
      __m128 r1 = _mm_loadu_ps(R + static_cast<std::size_t>(y0 + 1) * Wr + x0);
      __m128 r2 = _mm_loadu_ps(R + static_cast<std::size_t>(y0 + 2) * Wr + x0);
      __m128 r3 = _mm_loadu_ps(R + static_cast<std::size_t>(y0 + 3) * Wr + x0);
      _MM_TRANSPOSE4_PS(r0, r1, r2, r3);  // r_j = column x0 + j, rows y0..y0+3
      _mm_storeu_ps(T + static_cast<std::size_t>(Wr - 1 - x0) * Hr + y0, r0);
      _mm_storeu_ps(T + static_cast<std::size_t>(Wr - 2 - x0) * Hr + y0, r1);
      _mm_storeu_ps(T + static_cast<std::size_t>(Wr - 3 - x0) * Hr + y0, r2);
      _mm_storeu_ps(T + static_cast<std::size_t>(Wr - 4 - x0) * Hr + y0, r3);
    }
    for (; x0 < x_end; ++x0) {
      float* trow = T + static_cast<std::size_t>(Wr - 1 - x0) * Hr;
      for (int y = y0; y < y0 + 4; ++y) trow[y] = R[static_cast<std::size_t>(y) * Wr + x0];
    }
  }
#endif
  for (; y0 < y_end; ++y0) {
    for (int x = box.x_lo; x < x_end; ++x) {
      T[static_cast<std::size_t>(Wr - 1 - x) * Hr + y0] = R[static_cast<std::size_t>(y0) * Wr + x];
    }
  }
}

void ErodeRows(const float* R, const int* r_begin, const int* r_end, int Wr, int Hr, int hb,
               float* P, float* E, int* e_begin, int* e_end) {
  // Pairs P(y) = min(R(y), R(y + 1)) halve the work: E(y) = min(P(y),
  // P(y + 2), ..., [R(y + hb) when hb + 1 is odd]).
  auto row = [&](const float* img, int y) { return img + static_cast<std::size_t>(y) * Wr; };
  for (int y = 0; y + 1 < Hr; ++y) {
    const int b = std::max(r_begin[y], r_begin[y + 1]);
    const int e = std::max(b, std::min(r_end[y], r_end[y + 1]));
    MinOf(P + static_cast<std::size_t>(y) * Wr, row(R, y), row(R, y + 1), b, e);
  }
  for (int y = 0; y < Hr; ++y) {
    if (y + hb >= Hr) {
      e_begin[y] = 0;
      e_end[y] = 0;
      continue;
    }
    int b = r_begin[y];
    int e = r_end[y];
    for (int j = 1; j <= hb; ++j) {
      b = std::max(b, r_begin[y + j]);
      e = std::min(e, r_end[y + j]);
    }
    e = std::max(e, b);
    e_begin[y] = b;
    e_end[y] = e;
    float* out = E + static_cast<std::size_t>(y) * Wr;
    if (hb == 0) {
      std::copy(row(R, y) + b, row(R, y) + e, out + b);
      continue;
    }
    int j = 2;
    if (hb >= 3) {
      MinOf(out, row(P, y), row(P, y + 2), b, e);
      j = 4;
    } else if (hb == 2) {
      MinOf(out, row(P, y), row(R, y + 2), b, e);
      continue;
    } else {
      std::copy(row(P, y) + b, row(P, y) + e, out + b);
      continue;
    }
    for (; j + 1 <= hb; j += 2) MinInto(out, row(P, y + j), b, e);
    if (j == hb) MinInto(out, row(R, y + hb), b, e);
  }
}

// ---------------------------------------------------------------------------
// 5. Scoring.

void EvaluateCell(const AngleMaps& maps, const CellParams& params, double xf, double yf,
                  float* q, float* top_depth, float* opening) {
  // q[0..K) arrives zeroed (Evaluate() zeroes the tensor once: one memset of the whole
  // tensor instead of one per cell); bins without a grasp stay 0.
  *top_depth = 0.0f;
  *opening = static_cast<float>(params.max_opening);
  Cell cell;
  if (!OpenJaws(maps, params, xf, yf, &cell)) return;
  *top_depth = cell.T;
  ScoreBins(maps, params, cell, q, opening);
}

void ScoreAngle(const ViewInputs& in, const CellParams& params, int a, int L,
                const RotatedFrame& frame, AngleMaps maps, AnalyticScratch* work,
                QualityTensor* out) {
  ErodeRows(maps.rotated, maps.r_begin, maps.r_end, maps.width, maps.height, params.hb,
            work->pair_min.data(), work->eroded.data(), work->e_begin.data(),
            work->e_end.data());
  maps.eroded = work->eroded.data();
  maps.e_begin = work->e_begin.data();
  maps.e_end = work->e_end.data();
  double c, s;
  ClosingAxis(*in.intrinsics, a, L, &c, &s);
  const double f = params.f;
  const int K = params.num_depths;
  for (int r = 0; r < in.rows; ++r) {
    const double av = in.CentreV(r);
    for (int col = 0; col < in.cols; ++col) {
      if (work->flat[static_cast<std::size_t>(r) * in.cols + col]) continue;
      const double au = in.CentreU(col);
      const double xf = frame.cx + f * (c * au + s * av);
      const double yf = frame.cy + f * (-s * au + c * av);
      const std::size_t cell = (static_cast<std::size_t>(r) * in.cols + col) * L + a;
      EvaluateCell(maps, params, xf, yf, out->quality.data() + cell * K,
                   out->top_depth.data() + cell, out->opening.data() + cell);
    }
  }
}

}  // namespace analytic_internal

// ---------------------------------------------------------------------------
// The model.

namespace {

using analytic_internal::AnalyticScratch;

// Everything a cell needs from the gripper, the config and the view.
analytic_internal::CellParams MakeCellParams(const GripperConfig& gripper,
                                             const AnalyticModelConfig& config,
                                             const analytic_internal::ViewSetup& view,
                                             float z_near, const QualityTensor& out) {
  analytic_internal::CellParams p;
  p.hb = view.hb;
  p.f = view.f;
  p.inv_f = 1.0 / view.f;
  p.max_opening = gripper.max_opening;
  p.min_opening = gripper.min_opening;
  p.finger_thickness = gripper.finger_thickness;
  p.finger_length = gripper.finger_length;
  p.margin = config.collision_margin;
  p.width_margin = config.width_margin;
  p.min_insertion = config.min_insertion;
  p.centre_row_contact = config.centre_row_contact;
  p.z_near = z_near;
  p.tilt_cap = analytic_internal::FloorToInt(config.friction * view.hb);
  p.inv_mu2 = 1.0 / (config.friction * config.friction);
  p.inv_hb = 1.0 / view.hb;
  p.inv_length = 1.0 / gripper.finger_length;
  p.inv_width_margin = config.width_margin > 0 ? 1.0 / config.width_margin : 0.0;
  p.inv_tolerance = 1.0 / (0.5 * gripper.max_opening);
  p.offsets = out.depth_offsets.data();
  p.num_depths = out.num_depths;
  return p;
}

// Stages 4 and 5 for every angle. With an even L and square pixels
// (fx == fy), angle a + L/2 is angle a turned by 90 degrees: its rotated map
// is an exact quarter turn of angle a's, cheaper than resampling. (With
// fx != fy the image angles psi and psi + pi/2 are not perpendicular in the
// camera frame, so every angle is resampled.)
void ScoreAllAngles(const analytic_internal::ViewInputs& in,
                    const analytic_internal::CellParams& params,
                    const analytic_internal::CentreBounds& bounds, int pad, int roi_margin,
                    AnalyticScratch* work, QualityTensor* out) {
  namespace ai = analytic_internal;
  const CameraIntrinsics& intrinsics = *in.intrinsics;
  const int L = out->num_angles;
  const bool pairs = L % 2 == 0 && intrinsics.fx == intrinsics.fy;
  for (int a = 0; a < (pairs ? L / 2 : L); ++a) {
    double c, s;
    ai::ClosingAxis(intrinsics, a, L, &c, &s);
    const ai::RotatedFrame frame = ai::MakeRotatedFrame(intrinsics, params.f, pad, c, s);
    ai::ReserveFrame(frame, pairs, work);
    const ai::PixelBox box = ai::RoiInFrame(bounds, frame, params.f, roi_margin);
    float* R = work->rotated.data();
    ai::WarpNearest(in, params.f, frame, box, R, work->r_begin.data(), work->r_end.data());
    ai::AngleMaps maps;
    maps.rotated = R;
    maps.r_begin = work->r_begin.data();
    maps.r_end = work->r_end.data();
    maps.width = frame.width;
    maps.height = frame.height;
    maps.cx = frame.cx;
    ai::ScoreAngle(in, params, a, L, frame, maps, work, out);
    if (!pairs) continue;
    // The turned map and its spans, from the same clipping in the turned
    // frame (at most a border pixel differs from R's; R is 0 outside its
    // spans, i.e. unknown).
    const ai::RotatedFrame turned = ai::QuarterTurn(frame);
    float* T = work->turned.data();
    ai::TurnQuarter(R, frame.width, frame.height, box, T);
    ai::WarpNearest(in, params.f, turned, ai::QuarterTurn(box, frame.width), nullptr,
                    work->t_begin.data(), work->t_end.data());
    maps.rotated = T;
    maps.r_begin = work->t_begin.data();
    maps.r_end = work->t_end.data();
    maps.width = turned.width;
    maps.height = turned.height;
    maps.cx = turned.cx;
    ai::ScoreAngle(in, params, a + L / 2, L, turned, maps, work, out);
  }
}

}  // namespace

AnalyticQualityModel::AnalyticQualityModel(const GripperConfig& gripper,
                                           const AnalyticModelConfig& config)
    : gripper_(gripper), config_(config) {
  ThrowIfInvalid(gripper_, "gripper");
  ThrowIfInvalid(config_, "analytic quality model");
  GADS_THROW_UNLESS(config_.min_insertion < gripper_.finger_length,
                    "analytic quality model: min_insertion = "
                        << config_.min_insertion << " must be < gripper finger_length = "
                        << gripper_.finger_length);
}

std::unique_ptr<QualityScratch> AnalyticQualityModel::MakeScratch() const {
  return std::make_unique<AnalyticScratch>();
}

void AnalyticQualityModel::Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                                    QualityScratch* scratch, QualityTensor* out,
                                    const cv::Mat* centre_mask) const {
  namespace ai = analytic_internal;
  AnalyticScratch* work =
      ai::CheckArguments(depth, intrinsics, config_.layout, scratch, out, centre_mask);
  const QualityLayout& layout = config_.layout;
  ai::ViewInputs in;
  in.width = depth.cols;
  in.height = depth.rows;
  in.intrinsics = &intrinsics;
  in.stride = layout.stride;
  in.rows = depth.rows / layout.stride;
  in.cols = depth.cols / layout.stride;
  in.centre_mask = centre_mask;
  out->Resize(in.rows, in.cols, layout.num_angles, layout.num_depths, layout.stride);
  ai::SetDepthOffsets(gripper_, config_, out);
  const float max_opening = static_cast<float>(gripper_.max_opening);
  std::fill(out->quality.begin(), out->quality.end(), 0.0f);  // every bin without a grasp

  // 1. The input and the view's constants.
  work->source.resize(static_cast<std::size_t>(in.width) * in.height);
  ai::SanitiseDepth(depth, work->source.data());
  in.source = work->source.data();
  double z_view;
  if (!ai::ViewReferenceDepth(in, &work->samples, &z_view)) {
    ai::FillNoGrasp(max_opening, out);  // nothing known: no grasp anywhere
    return;
  }
  const ai::ViewSetup view = ai::MakeViewSetup(intrinsics, gripper_, z_view);

  // 2. Flat-centre prefilter.
  const float z_near = ai::BlockMinMax(in, work);
  ai::NeighbourhoodMinMax(in, view, gripper_.max_opening, z_near, work);
  ai::MarkFlatCentres(in, out->depth_offsets[0], work);
  ai::FillFlatCentres(in, *work, max_opening, out);

  // 3. Region of interest.
  ai::CentreBounds bounds;
  if (!ai::NonFlatBounds(in, *work, &bounds)) return;  // every centre is flat
  const int roi_margin = ai::RoiMargin(gripper_, config_, view, z_near);

  // 4 and 5. Rotation and scoring, angle by angle.
  const ai::CellParams params = MakeCellParams(gripper_, config_, view, z_near, *out);
  ScoreAllAngles(in, params, bounds, view.pad, roi_margin, work, out);
}

}  // namespace gads
