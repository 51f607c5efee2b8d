#include "gads/core/analytic_quality_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "gads/core/check.h"
#include "gads/core/depth_image.h"
#include "gads/core/validate.h"

// The formula and its terms are documented in docs/quality-model.md; the
// comments below refer to its section names.

namespace gads {

bool AnalyticModelConfig::IsValid(std::string* error) const {
  std::string layout_error;
  std::ostringstream why;
  if (!layout.IsValid(&layout_error)) {
    why << "layout." << layout_error;
  } else if (!(std::isfinite(friction) && friction > 0)) {
    why << "friction = " << friction << ": must be finite and > 0";
  } else if (!(std::isfinite(collision_margin) && collision_margin >= 0)) {
    why << "collision_margin = " << collision_margin << ": must be finite and >= 0";
  } else if (!(std::isfinite(min_insertion) && min_insertion > 0)) {
    why << "min_insertion = " << min_insertion << ": must be finite and > 0";
  } else if (!(std::isfinite(width_margin) && width_margin >= 0)) {
    why << "width_margin = " << width_margin << ": must be finite and >= 0";
  } else {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInfF = std::numeric_limits<float>::infinity();
// Depth steps steeper than this slope (tan 60 deg) end a surface run along
// the pad direction (docs/quality-model.md, term 9, "Centred along the pads").
constexpr double kRunSlope = 1.7320508075688772;

// Per-worker working memory: the rotated depth map of one angle and its
// half-band minimum along the pad direction. Sized once, reused.
class AnalyticScratch final : public QualityScratch {
 public:
  std::vector<float> source;   // the input with unknowns set to 0, W x H
  std::vector<float> samples;  // valid centre depths for the view's median
  std::vector<float> block_min, block_max;  // per stride x stride block
  std::vector<float> near_min, near_max;    // over each centre's neighbourhood
  std::vector<float> tmp_min, tmp_max;      // separable-filter pass
  std::vector<float> rotated;  // R: Hr x Wr, metres, 0 = unknown
  std::vector<float> turned;   // R of the angle + 90 deg: Wr x Hr
  std::vector<float> eroded;   // E(y, x) = min R(y .. y + hb, x)
  std::vector<float> pair_min;  // min(R(y), R(y + 1)), for E
  // Columns [begin, end) of each row of R that lie inside the input, and of
  // each row of E whose hb + 1 source rows all do. Outside: never read.
  std::vector<int> r_begin, r_end, e_begin, e_end, t_begin, t_end;
};

// Everything EvaluateCell needs for one angle (read-only).
struct AngleContext {
  const float* rotated = nullptr;
  const float* eroded = nullptr;
  const int* r_begin = nullptr;  // spans of R rows inside the input
  const int* r_end = nullptr;
  const int* e_begin = nullptr;  // spans of E rows
  const int* e_end = nullptr;
  int width = 0;        // Wr
  int height = 0;       // Hr
  int hb = 1;           // half band [rows]
  double f = 1.0;       // square-pixel focal length [px]
  double inv_f = 1.0;   // 1 / f
  double cx = 0.0;      // principal point column of the rotated image
  // Model constants.
  double max_opening = 0.0;
  double min_opening = 0.0;
  double finger_thickness = 0.0;
  double finger_length = 0.0;
  double margin = 0.0;        // collision_margin
  double width_margin = 0.0;
  double mu = 0.0;
  double min_insertion = 0.0;
  double centre_tolerance = 0.0;
  double z_near = 1.0;  // nearest valid depth of the view [m]
  const float* offsets = nullptr;
  int num_depths = 0;
};

// floor() and round-to-nearest of values well inside the int range, without
// the library call std::floor is on plain x86-64.
inline int FloorToInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
inline int RoundToInt(double x) { return FloorToInt(x + 0.5); }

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

// Scores one (centre, angle) cell for all K depth bins. (xf, yf): the grasp
// centre in rotated pixels. Writes q[0..K), the top depth and the opening of
// the best bin.
void EvaluateCell(const AngleContext& ctx, double xf, double yf, float* q,
                  float* top_depth, float* opening) {
  const int K = ctx.num_depths;
  std::fill(q, q + K, 0.0f);
  *top_depth = 0.0f;
  *opening = static_cast<float>(ctx.max_opening);
  const int Wr = ctx.width;
  const int x0 = RoundToInt(xf);
  const int y0 = RoundToInt(yf);
  const int hb = ctx.hb;
  if (y0 - hb < 0 || y0 + hb > ctx.height - 1) return;
  const int ya = y0 - hb;
  const int yb = y0;
  // The columns where both half bands are inside the input.
  const int span_begin = std::max(ctx.e_begin[ya], ctx.e_begin[yb]);
  const int span_end = std::min(ctx.e_end[ya], ctx.e_end[yb]);
  if (x0 < span_begin || x0 >= span_end) return;
  // Half bands: A covers rows [y0 - hb, y0], B rows [y0, y0 + hb]; together
  // they are the pads' footprint across the finger width.
  const float* A = ctx.eroded + static_cast<std::size_t>(ya) * Wr;
  const float* B = ctx.eroded + static_cast<std::size_t>(yb) * Wr;
  auto D = [&](int i) { return std::min(A[i], B[i]); };
  // The outermost pad rows of the rotated map itself (for the wedge test).
  const float* R_top = ctx.rotated + static_cast<std::size_t>(y0 - hb) * Wr;
  const float* R_bot = ctx.rotated + static_cast<std::size_t>(y0 + hb) * Wr;

  const float dc = D(x0);
  if (!(dc > 0.0f)) return;  // unknown at the centre
  const double f = ctx.f;
  const double s_c = f / dc;  // px per metre at the centre's depth
  const int hw = std::max(1, FloorToInt(0.5 * ctx.max_opening * s_c));
  const int reach =
      FloorToInt((0.5 * ctx.max_opening + ctx.finger_thickness + ctx.margin) * s_c) + 3;
  // Jaws or fingers outside the input: unknown, no grasp.
  if (x0 - reach < span_begin || x0 + reach >= span_end) return;
  const int lo = x0 - hw;
  const int hi = x0 + hw;
  // One pass over the open jaws: T = nearest surface between them, and the
  // deepest surface on each side of the centre. The material run around the
  // centre reaches the left jaw exactly when every column of [lo, x0] is
  // nearer than z, i.e. when z > max_left; so bins with z > min(max_left,
  // max_right) are hopeless and are never scanned.
  float T_left, T_right, max_left, max_right;
  BandMinMax(A, B, lo, x0, &T_left, &max_left);
  BandMinMax(A, B, x0, hi, &T_right, &max_right);
  const float T = std::min(T_left, T_right);
  if (!(T > 0.0f)) return;  // unknown depth between the jaws: no grasp
  *top_depth = T;
  const float z_enclosed = std::min(max_left, max_right);

  // Shallowest bin with material at the centre, deepest bin enclosed.
  if (!(T + ctx.offsets[0] <= z_enclosed) || !(dc < T + ctx.offsets[K - 1])) return;
  const double inv_mu2 = 1.0 / (ctx.mu * ctx.mu);
  const double inv_hb = 1.0 / hb;
  const double inv_f = ctx.inv_f;
  const double inv_length = 1.0 / ctx.finger_length;
  const double inv_width_margin = ctx.width_margin > 0 ? 1.0 / ctx.width_margin : 0.0;
  const double inv_tolerance = 1.0 / ctx.centre_tolerance;
  int cot_l_at = -1, cot_r_at = -1;  // contact columns of the cached steepness
  double cot_l = 0.0, cot_r_val = 0.0;
  const int tilt_cap = FloorToInt(ctx.mu * hb);
  int xl = x0;
  int xr = x0;
  float run_min = dc;
  bool have_y = false;
  double centre_y_score = 1.0;
  float best_q = 0.0f;
  // Does a finger spanning [X_lo, X_hi] along x_G (metres, margins
  // included), swept from above down to depth z_clear, meet the scene? Exact
  // perspective: column i holds material from depth D(i) on, at lateral
  // positions (i -+ 1/2 - cx') D(i) / f. Candidate columns are where the
  // finger projects for depths in [z_near, z_clear], within the input.
  auto finger_hits = [&](double X_lo, double X_hi, double z_clear) {
    const double a = f / ctx.z_near;
    const double b = f / z_clear;
    const double p_lo = std::min(X_lo * a, X_lo * b) + ctx.cx;
    const double p_hi = std::max(X_hi * a, X_hi * b) + ctx.cx;
    // At the fingertip depth the finger must be inside the input.
    if (X_lo * b + ctx.cx < span_begin || X_hi * b + ctx.cx > span_end - 1) return true;
    const int i0 = std::max(span_begin, RoundToInt(p_lo));
    const int i1 = std::min(span_end - 1, RoundToInt(p_hi));
    for (int i = i0; i <= i1; ++i) {
      const double d = D(i);
      if (!(d < z_clear)) continue;
      if (!(d > 0.0)) return true;  // unknown
      const double X_near = (i - 0.5 - ctx.cx) * d * inv_f;
      const double X_far = (i + 0.5 - ctx.cx) * d * inv_f;
      if (X_far >= X_lo && X_near <= X_hi) return true;
    }
    return false;
  };

  int k_first = 0;  // first bin with material at the centre above the fingertips
  while (k_first < K && !(dc < T + ctx.offsets[k_first])) ++k_first;
  for (int k = k_first; k < K; ++k) {
    const float z = T + ctx.offsets[k];
    if (!(z <= z_enclosed)) break;  // the material reaches the open jaws
    // Material run around the centre: contiguous columns with D < z. Runs
    // only grow with k, so the expansion is amortised over the bins.
    while (xl > lo && D(xl - 1) < z) {
      --xl;
      run_min = std::min(run_min, D(xl));
    }
    while (xr < hi && D(xr + 1) < z) {
      ++xr;
      run_min = std::min(run_min, D(xr));
    }
    // Material reaches the open jaws: it is at least as wide as the opening
    // (or continues beyond it). Deeper bins only widen the run.
    if (xl == lo || xr == hi) break;

    // Insertion: fingertip depth below the top of the grasped material.
    const double insertion = static_cast<double>(z) - run_min;
    if (insertion < ctx.min_insertion) continue;
    const double s_ins = std::min(1.0, insertion * inv_length);

    // Contacts (metric, exact perspective at each contact's own depth).
    const double Dl = D(xl);
    const double Dr = D(xr);
    const double Xl = (xl - 0.5 - ctx.cx) * Dl * inv_f;
    const double Xr = (xr + 0.5 - ctx.cx) * Dr * inv_f;
    const double X0 = (xf - ctx.cx) * z * inv_f;
    const double width = Xr - Xl;
    if (width <= ctx.min_opening) continue;
    double s_width;
    if (ctx.width_margin > 0) {
      s_width = std::clamp((ctx.max_opening - width) * inv_width_margin, 0.0, 1.0);
    } else {
      s_width = width <= ctx.max_opening ? 1.0 : 0.0;
    }
    if (s_width <= 0.0) continue;

    // Opening: symmetric about the grasp centre, clearing the farther
    // contact by width_margin.
    const double open = std::min(
        ctx.max_opening, 2.0 * std::max(X0 - Xl, Xr - X0) + 2.0 * ctx.width_margin);

    // Antipodality: each contact normal within the friction cone about the
    // closing axis: tan^2(angle) = cot^2 + t^2 <= mu^2, where cot = dX/dd is
    // the surface steepness across the contact and t the in-plane deviation
    // of the contact face: max(tilt, wedge) (docs/quality-model.md).
    double s_anti;
    {
      // Left contact: outward normal points to -x. Steepness from the step
      // between the contact column and its outer neighbour (D(xl - 1) >= z >
      // D(xl)); it only changes when the contact column does.
      if (xl != cot_l_at) {
        cot_l_at = xl;
        const double Dout = D(xl - 1);
        const double dd = Dout - Dl;  // > 0 by construction
        const double dX = ((xl - ctx.cx) * Dl - (xl - 1 - ctx.cx) * Dout) * inv_f;
        cot_l = dX > 0 ? dX / dd : 0.0;
      }
      const double cot = cot_l;
      const int end = std::min(xl + tilt_cap, xr);
      int ia = -1, ib = -1;
      for (int i = xl; i <= end && (ia < 0 || ib < 0); ++i) {
        if (ia < 0 && A[i] < z) ia = i;
        if (ib < 0 && B[i] < z) ib = i;
      }
      if (ia < 0 || ib < 0) continue;
      const int tilt_l = std::abs(ia - ib);
      // Wedge: where the outer pad rows meet the material (-1: not at all).
      int et = -1, eb = -1;
      for (int i = xl; i <= xr && et < 0; ++i) {
        if (R_top[i] < z) et = i - xl;
      }
      for (int i = xl; i <= xr && eb < 0; ++i) {
        if (R_bot[i] < z) eb = i - xl;
      }
      const int wedge_l = (et >= 0 && eb >= 0) ? std::min(et, eb) : 0;
      const double t_l = std::max(tilt_l, wedge_l) * inv_hb;
      const double a_l = 1.0 - (cot * cot + t_l * t_l) * inv_mu2;
      if (a_l <= 0.0) continue;
      // Right contact: outward normal points to +x.
      if (xr != cot_r_at) {
        cot_r_at = xr;
        const double Dout_r = D(xr + 1);
        const double dd_r = Dout_r - Dr;
        const double dX_r = ((xr + 1 - ctx.cx) * Dout_r - (xr - ctx.cx) * Dr) * inv_f;
        cot_r_val = dX_r > 0 ? dX_r / dd_r : 0.0;
      }
      const double cot_r = cot_r_val;
      const int start = std::max(xr - tilt_cap, xl);
      ia = -1;
      ib = -1;
      for (int i = xr; i >= start && (ia < 0 || ib < 0); --i) {
        if (ia < 0 && A[i] < z) ia = i;
        if (ib < 0 && B[i] < z) ib = i;
      }
      if (ia < 0 || ib < 0) continue;
      const int tilt_r = std::abs(ia - ib);
      et = -1;
      eb = -1;
      for (int i = xr; i >= xl && et < 0; --i) {
        if (R_top[i] < z) et = xr - i;
      }
      for (int i = xr; i >= xl && eb < 0; --i) {
        if (R_bot[i] < z) eb = xr - i;
      }
      const int wedge_r = (et >= 0 && eb >= 0) ? std::min(et, eb) : 0;
      const double t_r = std::max(tilt_r, wedge_r) * inv_hb;
      const double a_r = 1.0 - (cot_r * cot_r + t_r * t_r) * inv_mu2;
      if (a_r <= 0.0) continue;
      s_anti = std::min(a_l, a_r);
    }

    // Centring along the closing axis.
    const double dx = std::abs(0.5 * (Xl + Xr) - X0);
    const double s_cx = 1.0 - dx * inv_tolerance;
    if (s_cx <= 0.0) continue;

    // Centring along the pads: the depth-continuous surface run through the
    // material's middle column, up and down from the centre row.
    if (!have_y) {
      have_y = true;
      const int xm = (xl + xr) / 2;
      const int cap = 2 * hw;
      const float* col = ctx.rotated + xm;
      // R(y) at column xm, 0 outside the input.
      auto R = [&](int y) {
        return (xm >= ctx.r_begin[y] && xm < ctx.r_end[y])
                   ? col[static_cast<std::size_t>(y) * Wr]
                   : 0.0f;
      };
      const double slope_px = kRunSlope / f;  // allowed step per metre of depth
      int y_up = y0;
      while (y_up > 0 && y0 - y_up < cap) {
        const float a = R(y_up - 1);
        const float b = R(y_up);
        if (!(a > 0.0f) || std::abs(a - b) > slope_px * b) break;
        --y_up;
      }
      int y_dn = y0;
      while (y_dn < ctx.height - 1 && y_dn - y0 < cap) {
        const float a = R(y_dn + 1);
        const float b = R(y_dn);
        if (!(a > 0.0f) || std::abs(a - b) > slope_px * b) break;
        ++y_dn;
      }
      const double half = std::max(1.0, 0.5 * (y_dn - y_up + 1));
      const double dy = std::abs(yf - 0.5 * (y_up + y_dn));
      centre_y_score = 1.0 - 0.5 * std::min(1.0, dy / half);
    }

    // Fingers at the commanded opening must clear the scene by the margin,
    // sideways and below the fingertips.
    {
      const double half = 0.5 * open;
      const double z_clear = z + ctx.margin;
      if (finger_hits(X0 - half - ctx.finger_thickness - ctx.margin, X0 - half + ctx.margin,
                      z_clear) ||
          finger_hits(X0 + half - ctx.margin, X0 + half + ctx.finger_thickness + ctx.margin,
                      z_clear)) {
        continue;
      }
    }

    const double quality = s_ins * s_width * s_anti * s_cx * centre_y_score;
    const float qf = static_cast<float>(std::clamp(quality, 0.0, 1.0));
    q[k] = qf;
    if (qf > best_q) {
      best_q = qf;
      *opening = static_cast<float>(open);
    }
  }
}

// Copies `depth` into a contiguous W x H buffer with every unknown value
// (<= 0, NaN, inf) set to 0, so that the per-angle resampling needs no test.
void Sanitise(const cv::Mat& depth, float* out) {
  for (int v = 0; v < depth.rows; ++v) {
    const float* in = depth.ptr<float>(v);
    float* o = out + static_cast<std::size_t>(v) * depth.cols;
    for (int u = 0; u < depth.cols; ++u) {
      const float d = in[u];
      o[u] = (d > 0.0f && d < kInfF) ? d : 0.0f;
    }
  }
}

// Nearest-neighbour resampling of the sanitised W x H map `src` into the
// rotated square-pixel frame of one angle: output pixel (x, y) has
// normalised coordinates ((x - cxr) / f, (y - cyr) / f) along (x_G, y_G).
// [span_begin[y], span_end[y]) are the columns inside the input; the rest
// of the region of interest is 0 (unknown).
// Only the region of interest [x_lo, x_hi] x [y_lo, y_hi] is resampled; rows
// outside it get empty spans. With out == nullptr only the spans are
// computed.
void WarpNearest(const float* src, int W, int H, const CameraIntrinsics& K, double f,
                 double c, double s, double cxr, double cyr, int Wr, int Hr, int x_lo,
                 int x_hi, int y_lo, int y_hi, float* out, int* span_begin, int* span_end) {
  constexpr int kShift = 16;
  constexpr double kOne = 1 << kShift;
  const double du = K.fx * c / f;  // input u per output column
  const double dv = K.fy * s / f;  // input v per output column
  const std::int64_t DU = static_cast<std::int64_t>(std::llround(du * kOne));
  const std::int64_t DV = static_cast<std::int64_t>(std::llround(dv * kOne));
  for (int y = 0; y < Hr; ++y) {
    if (y < y_lo || y > y_hi) {
      span_begin[y] = 0;
      span_end[y] = 0;
      continue;
    }
    const double ay = (y - cyr) / f;
    const double ax0 = -cxr / f;
    // +0.5 so that flooring rounds to the nearest input pixel.
    const double u0 = K.cx + K.fx * (c * ax0 - s * ay) + 0.5;
    const double v0 = K.cy + K.fy * (s * ax0 + c * ay) + 0.5;
    // Columns where 0 <= u0 + x du < W and 0 <= v0 + x dv < H.
    double xa = x_lo, xb = static_cast<double>(x_hi + 1);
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
    clip(u0, du, W);
    clip(v0, dv, H);
    // (xa, xb are clamped first: the clip may leave them far outside.)
    xa = std::min(std::max(xa, static_cast<double>(x_lo)), static_cast<double>(x_hi + 1));
    xb = std::min(std::max(xb, xa), static_cast<double>(x_hi + 1));
    int x_begin = std::max(x_lo, FloorToInt(xa) - 1);
    int x_end = std::max(x_begin, std::min(x_hi + 1, FloorToInt(xb) + 2));
    // Fixed-point stepping along the row. u and v are linear in x, so once
    // the first and the last sample are inside the input, all between are.
    const std::int64_t U0 = static_cast<std::int64_t>(std::floor(u0 * kOne));
    const std::int64_t V0 = static_cast<std::int64_t>(std::floor(v0 * kOne));
    auto inside = [&](int x) {
      const std::int64_t iu = (U0 + x * DU) >> kShift;
      const std::int64_t iv = (V0 + x * DV) >> kShift;
      return iu >= 0 && iu < W && iv >= 0 && iv < H;
    };
    while (x_begin < x_end && !inside(x_begin)) ++x_begin;
    while (x_end > x_begin && !inside(x_end - 1)) --x_end;
    span_begin[y] = x_begin;
    span_end[y] = x_end;
    if (out == nullptr) continue;
    float* row = out + static_cast<std::size_t>(y) * Wr;
    std::fill(row + x_lo, row + x_begin, 0.0f);
    std::int64_t U = U0 + x_begin * DU;
    std::int64_t V = V0 + x_begin * DV;
    int x = x_begin;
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
      for (; x + 4 <= x_end; x += 4) {
        const __m128i iu = _mm_srai_epi32(vu, kShift);
        const __m128i iv = _mm_srai_epi32(vv, kShift);
        const __m128i packed = _mm_or_si128(iv, _mm_slli_epi32(iu, 16));
        _mm_store_si128(reinterpret_cast<__m128i*>(index), _mm_madd_epi16(packed, weights));
        row[x] = src[index[0]];
        row[x + 1] = src[index[1]];
        row[x + 2] = src[index[2]];
        row[x + 3] = src[index[3]];
        vu = _mm_add_epi32(vu, step_u);
        vv = _mm_add_epi32(vv, step_v);
      }
      U = U0 + x * DU;
      V = V0 + x * DV;
    }
#endif
    for (; x < x_end; ++x, U += DU, V += DV) {
      row[x] = src[static_cast<std::size_t>(V >> kShift) * W +
                   static_cast<std::size_t>(U >> kShift)];
    }
    std::fill(row + x_end, row + x_hi + 1, 0.0f);
  }
}

// The quarter turn of a rotated map: T(x'', y'') = R(Wr - 1 - y'', x'') for
// the angle psi + 90 deg (T has Wr rows of Hr columns), over the region of
// interest [x_lo, x_hi] x [y_lo, y_hi] of R. R is 0 there outside its spans,
// so T is 0 outside the input too.
void TurnQuarter(const float* R, int Wr, int Hr, int x_lo, int x_hi, int y_lo, int y_hi,
                 float* T) {
  const int y_end = y_hi + 1;
  const int x_end = x_hi + 1;
  int y0 = y_lo;
#if defined(__SSE2__)
  for (; y0 + 4 <= y_end; y0 += 4) {
    int x0 = x_lo;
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
    for (int x = x_lo; x < x_end; ++x) {
      T[static_cast<std::size_t>(Wr - 1 - x) * Hr + y0] = R[static_cast<std::size_t>(y0) * Wr + x];
    }
  }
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

// E(y, x) = min_{j = 0..hb} R(y + j, x) for y <= Hr - 1 - hb, over the
// columns where all hb + 1 rows are inside the input (the span of E's row).
// Pairs P(y) = min(R(y), R(y + 1)) halve the work: E(y) = min(P(y),
// P(y + 2), ..., [R(y + hb) when hb + 1 is odd]).
void ErodeRows(const float* R, const int* r_begin, const int* r_end, int Wr, int Hr, int hb,
               float* P, float* E, int* e_begin, int* e_end) {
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

void AnalyticQualityModel::Evaluate(const cv::Mat& depth,
                                    const CameraIntrinsics& intrinsics,
                                    QualityScratch* scratch, QualityTensor* out,
                                    const cv::Mat* centre_mask) const {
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
  const QualityLayout& layout = config_.layout;
  const int stride = layout.stride;
  const int L = layout.num_angles;
  const int K = layout.num_depths;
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
  out->Resize(rows, cols, L, K, stride);
  // Depth bins: insertions spread over [min_insertion, finger_length].
  const double span = gripper_.finger_length - config_.min_insertion;
  for (int k = 0; k < K; ++k) {
    out->depth_offsets[k] =
        static_cast<float>(config_.min_insertion + (k + 0.5) / K * span);
  }
  const std::size_t per_centre = static_cast<std::size_t>(L) * K;

  const int W = depth.cols;
  const int H = depth.rows;
  work->source.resize(static_cast<std::size_t>(W) * H);
  Sanitise(depth, work->source.data());
  const float* source = work->source.data();

  // Reference depth of the view (median of the valid centre depths) for the
  // finger width in rows; see docs/quality-model.md, the table of pixel sizes.
  std::vector<float>& samples = work->samples;
  samples.clear();
  samples.reserve(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    const float* row = source + static_cast<std::size_t>(r * stride + stride / 2) * W;
    for (int c = 0; c < cols; ++c) {
      const float d = row[c * stride + stride / 2];
      if (d > 0.0f) samples.push_back(d);
    }
  }
  if (samples.empty()) {  // nothing known: no grasp anywhere
    std::fill(out->quality.begin(), out->quality.end(), 0.0f);
    std::fill(out->top_depth.begin(), out->top_depth.end(), 0.0f);
    std::fill(out->opening.begin(), out->opening.end(),
              static_cast<float>(gripper_.max_opening));
    return;
  }
  std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
  const double z_view = samples[samples.size() / 2];

  // Square pixels: resample with the geometric-mean focal length.
  const double f = std::sqrt(intrinsics.fx * intrinsics.fy);
  const int hb = std::max(1, RoundToInt(0.5 * gripper_.finger_width * f / z_view));
  const int pad = hb + 2;

  // Pre-filter (docs/quality-model.md, "Dense computation"): a centre can only
  // score where the depth range within reach of its jaws, over all angles, is
  // at least the shallowest depth offset. Min and max of the valid depths per
  // stride x stride block, then over each centre's block neighbourhood.
  const int nbc = (W + stride - 1) / stride;
  const int nbr = (H + stride - 1) / stride;
  const std::size_t nb = static_cast<std::size_t>(nbc) * nbr;
  for (auto* v : {&work->block_min, &work->block_max, &work->tmp_min, &work->tmp_max,
                  &work->near_min, &work->near_max}) {
    v->resize(nb);
  }
  std::fill(work->block_min.begin(), work->block_min.end(), kInfF);
  std::fill(work->block_max.begin(), work->block_max.end(), 0.0f);
  for (int v = 0; v < H; ++v) {
    const float* row = source + static_cast<std::size_t>(v) * W;
    float* bmin = work->block_min.data() + static_cast<std::size_t>(v / stride) * nbc;
    float* bmax = work->block_max.data() + static_cast<std::size_t>(v / stride) * nbc;
    for (int bc = 0; bc < nbc; ++bc) {
      const int u_end = std::min(W, (bc + 1) * stride);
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
  const float z_min = *std::min_element(work->block_min.begin(), work->block_min.end());
  {
    // Largest reach of the jaw window [square px]: at the nearest depth.
    const double hw_max = 0.5 * gripper_.max_opening * f / z_min;
    const double rad = std::sqrt(hw_max * hw_max + static_cast<double>(hb) * hb) + 2.0;
    const int rbu = static_cast<int>(std::ceil((rad * intrinsics.fx / f + stride) / stride));
    const int rbv = static_cast<int>(std::ceil((rad * intrinsics.fy / f + stride) / stride));
    for (int br = 0; br < nbr; ++br) {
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
    for (int br = 0; br < nbr; ++br) {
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
  // Flat centres get zero quality at every angle and, as their top depth, the
  // nearest surface within reach (within one depth offset of the exact one).
  const float min_range = out->depth_offsets[0];
  // Centres the caller masked out are treated as flat (quality 0).
  auto flat = [&](int r, int c) {
    if (centre_mask != nullptr && centre_mask->at<uchar>(r, c) == 0) return true;
    const std::size_t b = static_cast<std::size_t>(r) * nbc + c;
    return !(work->near_max[b] - work->near_min[b] >= min_range);
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!flat(r, c)) continue;
      const std::size_t centre = static_cast<std::size_t>(r) * cols + c;
      const float nearest = work->near_min[static_cast<std::size_t>(r) * nbc + c];
      std::fill_n(out->quality.begin() + centre * per_centre, per_centre, 0.0f);
      std::fill_n(out->top_depth.begin() + centre * L, L,
                  nearest < kInfF ? nearest : 0.0f);
      std::fill_n(out->opening.begin() + centre * L, L,
                  static_cast<float>(gripper_.max_opening));
    }
  }

  // Region of interest: the non-flat centres (normalised coordinates), and
  // how far (square px) a cell reads around its centre at the nearest depth.
  double roi_u[2] = {1e300, -1e300};
  double roi_v[2] = {1e300, -1e300};
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (flat(r, c)) continue;
      const double au = (c * stride + stride / 2 - intrinsics.cx) / intrinsics.fx;
      const double av = (r * stride + stride / 2 - intrinsics.cy) / intrinsics.fy;
      roi_u[0] = std::min(roi_u[0], au);
      roi_u[1] = std::max(roi_u[1], au);
      roi_v[0] = std::min(roi_v[0], av);
      roi_v[1] = std::max(roi_v[1], av);
    }
  }
  if (roi_u[0] > roi_u[1]) return;  // every centre is flat
  const double scale_near = f / z_min;
  const int roi_margin =
      static_cast<int>(std::ceil(std::max(
          (0.5 * gripper_.max_opening + gripper_.finger_thickness + config_.collision_margin) *
                  scale_near + 3.0,
          gripper_.max_opening * scale_near + 2.0 + hb))) + 2;

  AngleContext ctx;
  ctx.hb = hb;
  ctx.f = f;
  ctx.inv_f = 1.0 / f;
  ctx.max_opening = gripper_.max_opening;
  ctx.min_opening = gripper_.min_opening;
  ctx.finger_thickness = gripper_.finger_thickness;
  ctx.finger_length = gripper_.finger_length;
  ctx.margin = config_.collision_margin;
  ctx.width_margin = config_.width_margin;
  ctx.mu = config_.friction;
  ctx.min_insertion = config_.min_insertion;
  ctx.centre_tolerance = 0.5 * gripper_.max_opening;
  ctx.z_near = z_min;
  ctx.offsets = out->depth_offsets.data();
  ctx.num_depths = K;

  // Normalised coordinates of the image border and of the centres.
  // (Pixel centres, not edges: with f = fx = fy the angle-0 frame then puts
  // every input pixel centre on an integer column, an exact copy.)
  const double nu[2] = {(0.0 - intrinsics.cx) / intrinsics.fx,
                        (W - 1.0 - intrinsics.cx) / intrinsics.fx};
  const double nv[2] = {(0.0 - intrinsics.cy) / intrinsics.fy,
                        (H - 1.0 - intrinsics.cy) / intrinsics.fy};

  // Angle bin a is the image angle psi = a pi / L of the closing axis
  // (docs/frames.md): in the camera frame x_G is along (cos psi / fx,
  // sin psi / fy, 0). (c, s): that direction, normalised, i.e. the rotation
  // of the square-pixel frame.
  auto closing_axis = [&](int a, double* c, double* s) {
    const double psi = a * kPi / L;
    const double dx = std::cos(psi) / intrinsics.fx;
    const double dy = std::sin(psi) / intrinsics.fy;
    const double n = std::hypot(dx, dy);
    *c = dx / n;
    *s = dy / n;
  };

  // Scores every non-flat centre at angle bin a, given the rotated map R of
  // that angle (Wr x Hr, principal point (cxr, cyr), row spans).
  auto score_angle = [&](int a, const float* R, const int* rb, const int* re, int Wr, int Hr,
                         double cxr, double cyr) {
    double c, s;
    closing_axis(a, &c, &s);
    ErodeRows(R, rb, re, Wr, Hr, hb, work->pair_min.data(), work->eroded.data(),
              work->e_begin.data(), work->e_end.data());
    ctx.rotated = R;
    ctx.eroded = work->eroded.data();
    ctx.r_begin = rb;
    ctx.r_end = re;
    ctx.e_begin = work->e_begin.data();
    ctx.e_end = work->e_end.data();
    ctx.width = Wr;
    ctx.height = Hr;
    ctx.cx = cxr;
    for (int r = 0; r < rows; ++r) {
      const double av = (r * stride + stride / 2 - intrinsics.cy) / intrinsics.fy;
      for (int col = 0; col < cols; ++col) {
        if (flat(r, col)) continue;
        const double au = (col * stride + stride / 2 - intrinsics.cx) / intrinsics.fx;
        const double xf = cxr + f * (c * au + s * av);
        const double yf = cyr + f * (-s * au + c * av);
        const std::size_t cell = (static_cast<std::size_t>(r) * cols + col) * L + a;
        EvaluateCell(ctx, xf, yf, out->quality.data() + cell * K, out->top_depth.data() + cell,
                     out->opening.data() + cell);
      }
    }
  };

  // With an even L and square pixels (fx == fy), angle a + L/2 is angle a
  // turned by 90 degrees: its rotated map is an exact quarter turn of angle
  // a's (x'' = y', y'' = Wr - 1 - x'), cheaper than resampling. (With
  // fx != fy the image angles psi and psi + pi/2 are not perpendicular in
  // the camera frame, so every angle is resampled.)
  const bool pairs = L % 2 == 0 && intrinsics.fx == intrinsics.fy;
  const int first_angles = pairs ? L / 2 : L;
  for (int a = 0; a < first_angles; ++a) {
    double c, s;
    closing_axis(a, &c, &s);
    // Bounding box of the rotated image in normalised coordinates.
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
    const int Wr = static_cast<int>(std::ceil((ax_max - ax_min) * f)) + 2 * pad;
    const int Hr = static_cast<int>(std::ceil((ay_max - ay_min) * f)) + 2 * pad;
    const double cxr = -ax_min * f + pad;
    const double cyr = -ay_min * f + pad;
    const std::size_t n = static_cast<std::size_t>(Wr) * Hr;
    const std::size_t lines = static_cast<std::size_t>(std::max(Wr, Hr));
    if (work->rotated.size() < n) {
      work->rotated.resize(n);
      work->eroded.resize(n);
      work->pair_min.resize(n);
    }
    if (pairs && work->turned.size() < n) work->turned.resize(n);
    if (work->r_begin.size() < lines) {
      for (auto* v : {&work->r_begin, &work->r_end, &work->e_begin, &work->e_end,
                      &work->t_begin, &work->t_end}) {
        v->resize(lines);
      }
    }
    // The region of interest in this frame.
    double rx[2] = {1e300, -1e300}, ry[2] = {1e300, -1e300};
    for (double u : roi_u) {
      for (double v : roi_v) {
        const double x = cxr + f * (c * u + s * v);
        const double y = cyr + f * (-s * u + c * v);
        rx[0] = std::min(rx[0], x);
        rx[1] = std::max(rx[1], x);
        ry[0] = std::min(ry[0], y);
        ry[1] = std::max(ry[1], y);
      }
    }
    const int x_lo = std::max(0, FloorToInt(rx[0]) - roi_margin);
    const int x_hi = std::min(Wr - 1, FloorToInt(rx[1]) + 1 + roi_margin);
    const int y_lo = std::max(0, FloorToInt(ry[0]) - roi_margin);
    const int y_hi = std::min(Hr - 1, FloorToInt(ry[1]) + 1 + roi_margin);
    float* R = work->rotated.data();
    WarpNearest(source, W, H, intrinsics, f, c, s, cxr, cyr, Wr, Hr, x_lo, x_hi, y_lo, y_hi, R,
                work->r_begin.data(), work->r_end.data());
    score_angle(a, R, work->r_begin.data(), work->r_end.data(), Wr, Hr, cxr, cyr);
    if (!pairs) continue;
    // T(x'', y'') = R(Wr - 1 - y'', x''): Hr columns, Wr rows.
    float* T = work->turned.data();
    TurnQuarter(R, Wr, Hr, x_lo, x_hi, y_lo, y_hi, T);
    // Its spans, from the same clipping in the turned frame (at most a border
    // pixel differs from R's; R is 0 outside its spans, i.e. unknown).
    WarpNearest(source, W, H, intrinsics, f, -s, c, cyr, Wr - 1 - cxr, Hr, Wr, y_lo, y_hi,
                Wr - 1 - x_hi, Wr - 1 - x_lo, nullptr, work->t_begin.data(),
                work->t_end.data());
    score_angle(a + L / 2, T, work->t_begin.data(), work->t_end.data(), Hr, Wr, cyr,
                Wr - 1 - cxr);
  }
}

}  // namespace gads
