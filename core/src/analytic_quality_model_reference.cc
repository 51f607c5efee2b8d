// The plain reference implementation of the analytic quality model, term by
// term as docs/quality-model.md writes it: full rotated maps (no region of
// interest), the half bands and the pad band read straight from the rotated
// map, every depth bin scored from scratch (no amortised run, no caches, no
// early exits across bins), no SIMD. The optimised path
// (analytic_quality_model.cc) must equal it bit for bit
// (tests/core/analytic_reference_test.cc).
//
// Exact equality needs the same floating-point operations in the same order,
// so every formula below is written exactly as the optimised path evaluates
// it: reciprocals multiplied (x * (1 / f), not x / f) where it multiplies,
// float depths added in float (z = T + off_k), the 16.16 fixed-point sample
// positions of the nearest-neighbour resampling, and the quarter turn of
// angle a's map for angle a + L/2 (square pixels, even L). Those are part of
// the model's definition (docs "Dense computation"); the shortcuts are not.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "analytic_quality_model_internal.h"
#include "gads/core/check.h"

namespace gads::analytic_internal {
namespace {

// The view: the sanitised input and everything that is fixed per view.
struct RefView {
  int W = 0, H = 0;           // input size [px]
  std::vector<float> depth;   // W x H [m], unknown = 0
  CameraIntrinsics k;
  int rows = 0, cols = 0, stride = 1, L = 1, K = 1;
  std::vector<float> offsets;  // K depth offsets [m]
  double f = 1.0;              // square-pixel focal length [px]
  int hb = 1;                  // half band [rows]
  int pad = 3;                 // frame border [px]
  float z_near = 0.0f;         // nearest valid depth [m]
  double max_opening = 0.0, min_opening = 0.0, finger_thickness = 0.0;
  double finger_length = 0.0, finger_width = 0.0;
  double friction = 0.0, margin = 0.0, min_insertion = 0.0, width_margin = 0.0;
  bool centre_row_contact = false;
};

// A rotated square-pixel map with its frame: pixel (x, y) has normalised
// coordinates ((x - cx) / f, (y - cy) / f) along the axes (c, s), (-s, c).
struct RefMap {
  double c = 1.0, s = 0.0;  // sampling axis
  int width = 0, height = 0;
  double cx = 0.0, cy = 0.0;
  std::vector<float> R;           // width x height [m], 0 = unknown
  std::vector<int> begin, end;    // per row: columns inside the input

  float At(int x, int y) const { return R[static_cast<std::size_t>(y) * width + x]; }
  bool Inside(int x, int y) const { return x >= begin[y] && x < end[y]; }
  // R(x, y), 0 outside the input.
  float Known(int x, int y) const { return Inside(x, y) ? At(x, y) : 0.0f; }
};

// The closing axis of angle bin a in the square-pixel image plane.
void RefClosingAxis(const RefView& v, int a, double* c, double* s) {
  const double psi = a * kPi / v.L;
  const double dx = std::cos(psi) / v.k.fx;
  const double dy = std::sin(psi) / v.k.fy;
  const double n = std::hypot(dx, dy);
  *c = dx / n;
  *s = dy / n;
}

// The frame of axis (c, s): bounding box of the rotated pixel centres of
// the input's border, plus the pad.
RefMap RefFrame(const RefView& v, double c, double s) {
  RefMap m;
  m.c = c;
  m.s = s;
  const double nu[2] = {(0.0 - v.k.cx) / v.k.fx, (v.W - 1.0 - v.k.cx) / v.k.fx};
  const double nv[2] = {(0.0 - v.k.cy) / v.k.fy, (v.H - 1.0 - v.k.cy) / v.k.fy};
  double ax_min = 1e300, ax_max = -1e300, ay_min = 1e300, ay_max = -1e300;
  for (double u : nu) {
    for (double w : nv) {
      ax_min = std::min(ax_min, c * u + s * w);
      ax_max = std::max(ax_max, c * u + s * w);
      ay_min = std::min(ay_min, -s * u + c * w);
      ay_max = std::max(ay_max, -s * u + c * w);
    }
  }
  m.width = static_cast<int>(std::ceil((ax_max - ax_min) * v.f)) + 2 * v.pad;
  m.height = static_cast<int>(std::ceil((ay_max - ay_min) * v.f)) + 2 * v.pad;
  m.cx = -ax_min * v.f + v.pad;
  m.cy = -ay_min * v.f + v.pad;
  return m;
}

// The input pixel nearest to pixel (x, y) of frame m, with 16.16 fixed-point
// positions: u = floor(floor((u(0, y) + 1/2) 2^16) + x round(du 2^16)) / 2^16,
// the same for v. False when it falls outside the input.
bool RefSource(const RefView& v, const RefMap& m, int x, int y, std::int64_t* iu,
               std::int64_t* iv) {
  const double one = 1 << kFixedShift;
  const std::int64_t DU = std::llround(v.k.fx * m.c / v.f * one);
  const std::int64_t DV = std::llround(v.k.fy * m.s / v.f * one);
  const double ay = (y - m.cy) / v.f;
  const double ax0 = -m.cx / v.f;
  const double u0 = v.k.cx + v.k.fx * (m.c * ax0 - m.s * ay) + 0.5;
  const double v0 = v.k.cy + v.k.fy * (m.s * ax0 + m.c * ay) + 0.5;
  *iu = (static_cast<std::int64_t>(std::floor(u0 * one)) + x * DU) >> kFixedShift;
  *iv = (static_cast<std::int64_t>(std::floor(v0 * one)) + x * DV) >> kFixedShift;
  return *iu >= 0 && *iu < v.W && *iv >= 0 && *iv < v.H;
}

// Columns of each row of m whose sample is inside the input: [first, last].
void RefSpans(const RefView& v, RefMap* m) {
  m->begin.assign(m->height, 0);
  m->end.assign(m->height, 0);
  for (int y = 0; y < m->height; ++y) {
    int first = -1, last = -1;
    for (int x = 0; x < m->width; ++x) {
      std::int64_t iu, iv;
      if (!RefSource(v, *m, x, y, &iu, &iv)) continue;
      if (first < 0) first = x;
      last = x;
    }
    if (first >= 0) {
      m->begin[y] = first;
      m->end[y] = last + 1;
    }
  }
}

// The nearest-neighbour resampling of the input into the frame of (c, s).
RefMap RefRotatedMap(const RefView& v, double c, double s) {
  RefMap m = RefFrame(v, c, s);
  m.R.assign(static_cast<std::size_t>(m.width) * m.height, 0.0f);
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      std::int64_t iu, iv;
      if (RefSource(v, m, x, y, &iu, &iv)) {
        m.R[static_cast<std::size_t>(y) * m.width + x] = v.depth[iv * v.W + iu];
      }
    }
  }
  RefSpans(v, &m);
  return m;
}

// Angle a + L/2 for square pixels: T(x'', y'') = R(Wr - 1 - y'', x''), axes
// (-s, c); its pixels inside the input are those its own sampling puts there.
RefMap RefQuarterTurn(const RefView& v, const RefMap& r) {
  RefMap t;
  t.c = -r.s;
  t.s = r.c;
  t.width = r.height;
  t.height = r.width;
  t.cx = r.cy;
  t.cy = r.width - 1 - r.cx;
  t.R.assign(static_cast<std::size_t>(t.width) * t.height, 0.0f);
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      t.R[static_cast<std::size_t>(y) * t.width + x] = r.At(r.width - 1 - y, x);
    }
  }
  RefSpans(v, &t);
  return t;
}

// The rotated map of angle bin a.
RefMap RefAngleMap(const RefView& v, int a) {
  const bool pairs = v.L % 2 == 0 && v.k.fx == v.k.fy;
  double c, s;
  if (pairs && a >= v.L / 2) {
    RefClosingAxis(v, a - v.L / 2, &c, &s);
    return RefQuarterTurn(v, RefRotatedMap(v, c, s));
  }
  RefClosingAxis(v, a, &c, &s);
  return RefRotatedMap(v, c, s);
}

// One cell: its centre row y0, the band's rows and the open jaws.
struct RefCell {
  const RefMap* m = nullptr;
  double xf = 0.0, yf = 0.0;
  int x0 = 0, y0 = 0, hb = 1;
  int band_begin = 0, band_end = 0;  // columns where all band rows are inside
  int hw = 1, lo = 0, hi = 0;
  float T = 0.0f;

  // Half band A(x) = min R(y0 - hb .. y0, x).
  float A(int x) const {
    float d = kInfF;
    for (int y = y0 - hb; y <= y0; ++y) d = std::min(d, m->At(x, y));
    return d;
  }
  // Half band B(x) = min R(y0 .. y0 + hb, x).
  float B(int x) const {
    float d = kInfF;
    for (int y = y0; y <= y0 + hb; ++y) d = std::min(d, m->At(x, y));
    return d;
  }
  // Pad band D(x) = min(A(x), B(x)).
  float D(int x) const { return std::min(A(x), B(x)); }
};

// Term 5 for the contact on `side` (-1: column xl, outward -x_G; +1: xr).
bool RefContact(const RefView& v, const RefCell& cell, int xl, int xr, int side, float z,
                double* a) {
  const RefMap& m = *cell.m;
  const int x = side < 0 ? xl : xr;
  const int outer = x + side;
  const int inward = -side;
  // cot = dX / dd across the contact and its outer neighbour.
  const double Dc = cell.D(x);
  const double Do = cell.D(outer);
  const double dd = Do - Dc;
  const double Xc = (x - m.cx) * Dc;
  const double Xo = (outer - m.cx) * Do;
  const double dX = (side > 0 ? Xo - Xc : Xc - Xo) * (1.0 / v.f);
  const double cot = dX > 0 ? dX / dd : 0.0;
  // Tilt: first columns of A and B with material, at most floor(mu hb)
  // columns from the contact (and not beyond the run).
  const int tilt_cap = std::min(FloorToInt(v.friction * cell.hb), xr - xl);
  int ja = -1, jb = -1;
  for (int j = tilt_cap; j >= 0; --j) {
    if (cell.A(x + inward * j) < z) ja = j;
    if (cell.B(x + inward * j) < z) jb = j;
  }
  if (ja < 0 || jb < 0) return false;
  const int tilt = std::abs(ja - jb);
  // Wedge: where the outermost pad rows first meet the material.
  int et = -1, eb = -1;
  for (int j = xr - xl; j >= 0; --j) {
    if (m.At(x + inward * j, cell.y0 - cell.hb) < z) et = j;
    if (m.At(x + inward * j, cell.y0 + cell.hb) < z) eb = j;
  }
  const int wedge = (et >= 0 && eb >= 0) ? std::min(et, eb) : 0;
  const double t = std::max(tilt, wedge) * (1.0 / cell.hb);
  *a = 1.0 - (cot * cot + t * t) * (1.0 / (v.friction * v.friction));
  return !(*a <= 0.0);
}

// Term 9 at column xm: the depth-continuous surface run through y0; with
// centre_row_contact, 0 unless row y0 holds material nearer than z there.
double RefPadCentring(const RefView& v, const RefCell& cell, int xm, float z) {
  const RefMap& m = *cell.m;
  if (v.centre_row_contact) {
    const float centre = m.Known(xm, cell.y0);
    if (!(centre > 0.0f && centre < z)) return 0.0;
  }
  const int cap = 2 * cell.hw;
  const double slope = kRunSlope / v.f;
  auto continuous = [&](int y_from, int y_to) {
    const float a = m.Known(xm, y_to);
    const float b = m.Known(xm, y_from);
    return a > 0.0f && !(std::abs(a - b) > slope * b);
  };
  int y_up = cell.y0;
  while (y_up > 0 && cell.y0 - y_up < cap && continuous(y_up, y_up - 1)) --y_up;
  int y_dn = cell.y0;
  while (y_dn < m.height - 1 && y_dn - cell.y0 < cap && continuous(y_dn, y_dn + 1)) ++y_dn;
  const double half = std::max(1.0, 0.5 * (y_dn - y_up + 1));
  const double dy = std::abs(cell.yf - 0.5 * (y_up + y_dn));
  return 1.0 - 0.5 * std::min(1.0, dy / half);
}

// Term 4 for one finger spanning [X_lo, X_hi] down to z_clear.
bool RefFingerHits(const RefView& v, const RefCell& cell, double X_lo, double X_hi,
                   double z_clear) {
  const RefMap& m = *cell.m;
  const double near_scale = v.f / static_cast<double>(v.z_near);
  const double tip_scale = v.f / z_clear;
  if (X_lo * tip_scale + m.cx < cell.band_begin || X_hi * tip_scale + m.cx > cell.band_end - 1) {
    return true;  // fingertip outside the input
  }
  const double p_lo = std::min(X_lo * near_scale, X_lo * tip_scale) + m.cx;
  const double p_hi = std::max(X_hi * near_scale, X_hi * tip_scale) + m.cx;
  for (int i = std::max(cell.band_begin, RoundToInt(p_lo));
       i <= std::min(cell.band_end - 1, RoundToInt(p_hi)); ++i) {
    const double d = cell.D(i);
    if (!(d < z_clear)) continue;
    if (!(d > 0.0)) return true;
    const double X_near = (i - 0.5 - m.cx) * d * (1.0 / v.f);
    const double X_far = (i + 0.5 - m.cx) * d * (1.0 / v.f);
    if (X_far >= X_lo && X_near <= X_hi) return true;
  }
  return false;
}

// One bin at fingertip depth z: terms 2, 3, 5, 6, 7, 8 (not 4 and 9). False
// when any fails; else the run, the grasp centre, the opening and the
// product S_ins S_width S_anti S_cx in that order of factors.
struct RefBin {
  int xl = 0, xr = 0;
  double X0 = 0.0, open = 0.0;
  double s_ins = 0.0, s_width = 0.0, s_anti = 0.0, s_cx = 0.0;
};

bool RefScoreBin(const RefView& v, const RefCell& cell, float z, RefBin* b) {
  const RefMap& m = *cell.m;
  if (!(cell.D(cell.x0) < z)) return false;  // no material at the centre
  int xl = cell.x0, xr = cell.x0;
  while (xl > cell.lo && cell.D(xl - 1) < z) --xl;
  while (xr < cell.hi && cell.D(xr + 1) < z) ++xr;
  if (xl == cell.lo || xr == cell.hi) return false;  // reaches the open jaws
  float top_run = kInfF;
  for (int i = xl; i <= xr; ++i) top_run = std::min(top_run, cell.D(i));
  const double insertion = static_cast<double>(z) - top_run;
  if (insertion < v.min_insertion) return false;
  b->s_ins = std::min(1.0, insertion * (1.0 / v.finger_length));
  const double Dl = cell.D(xl);
  const double Dr = cell.D(xr);
  const double Xl = (xl - 0.5 - m.cx) * Dl * (1.0 / v.f);
  const double Xr = (xr + 0.5 - m.cx) * Dr * (1.0 / v.f);
  b->X0 = (cell.xf - m.cx) * z * (1.0 / v.f);
  const double width = Xr - Xl;
  if (width <= v.min_opening) return false;
  b->s_width = v.width_margin > 0
                   ? std::clamp((v.max_opening - width) * (1.0 / v.width_margin), 0.0, 1.0)
                   : (width <= v.max_opening ? 1.0 : 0.0);
  if (b->s_width <= 0.0) return false;
  b->open = std::min(v.max_opening,
                     2.0 * std::max(b->X0 - Xl, Xr - b->X0) + 2.0 * v.width_margin);
  double a_left, a_right;
  if (!RefContact(v, cell, xl, xr, -1, z, &a_left)) return false;
  if (!RefContact(v, cell, xl, xr, +1, z, &a_right)) return false;
  b->s_anti = std::min(a_left, a_right);
  b->s_cx = 1.0 - std::abs(0.5 * (Xl + Xr) - b->X0) * (1.0 / (0.5 * v.max_opening));
  if (b->s_cx <= 0.0) return false;
  b->xl = xl;
  b->xr = xr;
  return true;
}

// Term 1: the cell at rotated position (xf, yf) and its open jaws at the
// centre's depth, inside the input and known. False: no grasp (top depth 0).
bool RefOpenJaws(const RefView& v, const RefMap& m, double xf, double yf, RefCell* cell) {
  cell->m = &m;
  cell->xf = xf;
  cell->yf = yf;
  cell->x0 = RoundToInt(xf);
  cell->y0 = RoundToInt(yf);
  cell->hb = v.hb;
  if (cell->y0 - v.hb < 0 || cell->y0 + v.hb > m.height - 1) return false;
  cell->band_begin = 0;
  cell->band_end = m.width;
  for (int y = cell->y0 - v.hb; y <= cell->y0 + v.hb; ++y) {
    cell->band_begin = std::max(cell->band_begin, m.begin[y]);
    cell->band_end = std::min(cell->band_end, m.end[y]);
  }
  if (cell->x0 < cell->band_begin || cell->x0 >= cell->band_end) return false;
  const float dc = cell->D(cell->x0);
  if (!(dc > 0.0f)) return false;
  const double s_c = v.f / dc;
  cell->hw = std::max(1, FloorToInt(0.5 * v.max_opening * s_c));
  const int reach = FloorToInt((0.5 * v.max_opening + v.finger_thickness + v.margin) * s_c) + 3;
  if (cell->x0 - reach < cell->band_begin || cell->x0 + reach >= cell->band_end) return false;
  cell->lo = cell->x0 - cell->hw;
  cell->hi = cell->x0 + cell->hw;
  cell->T = kInfF;
  for (int i = cell->lo; i <= cell->hi; ++i) cell->T = std::min(cell->T, cell->D(i));
  return cell->T > 0.0f;
}

// All K bins of the cell at rotated position (xf, yf).
void RefEvaluateCell(const RefView& v, const RefMap& m, double xf, double yf, float* q,
                     float* top_depth, float* opening) {
  std::fill(q, q + v.K, 0.0f);
  *top_depth = 0.0f;
  *opening = static_cast<float>(v.max_opening);
  RefCell cell;
  if (!RefOpenJaws(v, m, xf, yf, &cell)) return;
  *top_depth = cell.T;
  // Term 9 is measured once per cell, at the run of the shallowest bin that
  // passes every other term but the fingers.
  bool have_y = false;
  double s_cy = 1.0;
  float best = 0.0f;
  for (int k = 0; k < v.K; ++k) {
    const float z = cell.T + v.offsets[k];
    RefBin b;
    if (!RefScoreBin(v, cell, z, &b)) continue;
    if (!have_y) {
      have_y = true;
      s_cy = RefPadCentring(v, cell, (b.xl + b.xr) / 2, z);
    }
    const double half = 0.5 * b.open;
    const double z_clear = z + v.margin;
    if (RefFingerHits(v, cell, b.X0 - half - v.finger_thickness - v.margin, b.X0 - half + v.margin,
                      z_clear) ||
        RefFingerHits(v, cell, b.X0 + half - v.margin, b.X0 + half + v.finger_thickness + v.margin,
                      z_clear)) {
      continue;
    }
    const double quality = b.s_ins * b.s_width * b.s_anti * b.s_cx * s_cy;
    q[k] = static_cast<float>(std::clamp(quality, 0.0, 1.0));
    if (q[k] > best) {
      best = q[k];
      *opening = static_cast<float>(b.open);
    }
  }
}

// The flat-centre rule: min and max of the valid depths over the centre's
// block neighbourhood (blocks of stride x stride pixels; the reach of the
// open jaws at any angle at z_near). Returns whether the centre is flat or
// masked, and its neighbourhood's nearest depth.
bool RefFlat(const RefView& v, const cv::Mat* mask, int r, int c, float* nearest) {
  const int nbc = (v.W + v.stride - 1) / v.stride;
  const int nbr = (v.H + v.stride - 1) / v.stride;
  const double hw_max = 0.5 * v.max_opening * v.f / v.z_near;
  const double rad = std::sqrt(hw_max * hw_max + static_cast<double>(v.hb) * v.hb) + 2.0;
  const int rbu = static_cast<int>(std::ceil((rad * v.k.fx / v.f + v.stride) / v.stride));
  const int rbv = static_cast<int>(std::ceil((rad * v.k.fy / v.f + v.stride) / v.stride));
  const int u_begin = std::max(0, c - rbu) * v.stride;
  const int u_end = std::min(v.W, (std::min(nbc - 1, c + rbu) + 1) * v.stride);
  const int v_begin = std::max(0, r - rbv) * v.stride;
  const int v_end = std::min(v.H, (std::min(nbr - 1, r + rbv) + 1) * v.stride);
  float lo = kInfF, hi = 0.0f;
  for (int y = v_begin; y < v_end; ++y) {
    for (int x = u_begin; x < u_end; ++x) {
      const float d = v.depth[static_cast<std::size_t>(y) * v.W + x];
      if (d > 0.0f) {
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    }
  }
  *nearest = lo < kInfF ? lo : 0.0f;
  const bool masked = mask != nullptr && mask->at<uchar>(r, c) == 0;
  return masked || !(hi - lo >= v.offsets[0]);
}

// The view's constants; false when no grid centre has a valid depth.
bool RefSetUp(const GripperConfig& gripper, const AnalyticModelConfig& config,
              const cv::Mat& depth, const CameraIntrinsics& intrinsics, RefView* v) {
  v->W = depth.cols;
  v->H = depth.rows;
  v->k = intrinsics;
  v->stride = config.layout.stride;
  v->L = config.layout.num_angles;
  v->K = config.layout.num_depths;
  v->rows = v->H / v->stride;
  v->cols = v->W / v->stride;
  v->max_opening = gripper.max_opening;
  v->min_opening = gripper.min_opening;
  v->finger_thickness = gripper.finger_thickness;
  v->finger_length = gripper.finger_length;
  v->finger_width = gripper.finger_width;
  v->friction = config.friction;
  v->margin = config.collision_margin;
  v->min_insertion = config.min_insertion;
  v->width_margin = config.width_margin;
  v->centre_row_contact = config.centre_row_contact;
  v->offsets.resize(v->K);
  const double span = v->finger_length - v->min_insertion;
  for (int k = 0; k < v->K; ++k) {
    v->offsets[k] = static_cast<float>(v->min_insertion + (k + 0.5) / v->K * span);
  }
  v->depth.resize(static_cast<std::size_t>(v->W) * v->H);
  v->z_near = kInfF;
  for (int y = 0; y < v->H; ++y) {
    for (int x = 0; x < v->W; ++x) {
      const float d = depth.at<float>(y, x);
      const bool known = d > 0.0f && d < kInfF;
      v->depth[static_cast<std::size_t>(y) * v->W + x] = known ? d : 0.0f;
      if (known) v->z_near = std::min(v->z_near, d);
    }
  }
  std::vector<float> centres;
  for (int r = 0; r < v->rows; ++r) {
    for (int c = 0; c < v->cols; ++c) {
      const float d = v->depth[static_cast<std::size_t>(r * v->stride + v->stride / 2) * v->W +
                               c * v->stride + v->stride / 2];
      if (d > 0.0f) centres.push_back(d);
    }
  }
  if (centres.empty()) return false;
  std::sort(centres.begin(), centres.end());
  const double z_view = centres[centres.size() / 2];
  v->f = std::sqrt(intrinsics.fx * intrinsics.fy);
  v->hb = std::max(1, RoundToInt(0.5 * v->finger_width * v->f / z_view));
  v->pad = v->hb + 2;
  return true;
}

}  // namespace

void EvaluateReference(const GripperConfig& gripper, const AnalyticModelConfig& config,
                       const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                       QualityTensor* out, const cv::Mat* centre_mask) {
  GADS_THROW_UNLESS(out != nullptr && depth.type() == CV_32FC1,
                    "EvaluateReference: needs a CV_32FC1 depth map and an output");
  RefView v;
  const bool known = RefSetUp(gripper, config, depth, intrinsics, &v);
  out->Resize(v.rows, v.cols, v.L, v.K, v.stride);
  std::copy(v.offsets.begin(), v.offsets.end(), out->depth_offsets.begin());
  std::fill(out->quality.begin(), out->quality.end(), 0.0f);
  std::fill(out->top_depth.begin(), out->top_depth.end(), 0.0f);
  std::fill(out->opening.begin(), out->opening.end(), static_cast<float>(v.max_opening));
  if (!known) return;  // no valid centre: no grasp anywhere
  std::vector<bool> flat(static_cast<std::size_t>(v.rows) * v.cols);
  for (int r = 0; r < v.rows; ++r) {
    for (int c = 0; c < v.cols; ++c) {
      const std::size_t centre = static_cast<std::size_t>(r) * v.cols + c;
      float nearest;
      flat[centre] = RefFlat(v, centre_mask, r, c, &nearest);
      if (!flat[centre]) continue;
      for (int a = 0; a < v.L; ++a) out->top_depth[centre * v.L + a] = nearest;
    }
  }
  for (int a = 0; a < v.L; ++a) {
    const RefMap m = RefAngleMap(v, a);
    double c, s;
    RefClosingAxis(v, a, &c, &s);  // places the centres (also on a turned map)
    for (int r = 0; r < v.rows; ++r) {
      for (int col = 0; col < v.cols; ++col) {
        const std::size_t centre = static_cast<std::size_t>(r) * v.cols + col;
        if (flat[centre]) continue;
        const double au = (col * v.stride + v.stride / 2 - v.k.cx) / v.k.fx;
        const double av = (r * v.stride + v.stride / 2 - v.k.cy) / v.k.fy;
        const double xf = m.cx + v.f * (c * au + s * av);
        const double yf = m.cy + v.f * (-s * au + c * av);
        const std::size_t cell = centre * v.L + a;
        RefEvaluateCell(v, m, xf, yf, out->quality.data() + cell * v.K,
                        out->top_depth.data() + cell, out->opening.data() + cell);
      }
    }
  }
}

}  // namespace gads::analytic_internal
