#include "gads/core/reprojection.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

bool ReprojectionConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Require(width >= 0 && width <= 8192, "width", width, "must be in [0, 8192] (0: input width)");
  c.Require(height >= 0 && height <= 8192, "height", height,
            "must be in [0, 8192] (0: input height)");
  c.InRange("hole_fill_radius", hole_fill_radius, 0, 16);
  c.Require(input_stride >= 0 && input_stride <= 16, "input_stride", input_stride,
            "must be in [0, 16] (0: auto)");
  return c.ok();
}

Reprojector::Reprojector(const Scene& scene, const ReprojectionConfig& config,
                         const CameraIntrinsics* virtual_intrinsics, bool label_objects)
    : config_(config), X_WT_(scene.X_WT()), labelled_(label_objects) {
  ThrowIfInvalid(config, "reprojection");
  // Callers check the scene status first (a frame without a table is a
  // planner status, not an error).
  GADS_INVARIANT(scene.status != SceneStatus::kNoTable,
                 "reprojection needs a scene with a table plane");
  if (virtual_intrinsics) {
    std::string error;
    GADS_THROW_UNLESS(virtual_intrinsics->IsValid(&error), "virtual intrinsics: " << error);
    intrinsics_ = *virtual_intrinsics;
  } else {
    const int w = config.width > 0 ? config.width : scene.intrinsics.width;
    const int h = config.height > 0 ? config.height : scene.intrinsics.height;
    intrinsics_ = (w == scene.intrinsics.width && h == scene.intrinsics.height)
                      ? scene.intrinsics
                      : scene.intrinsics.Scaled(w, h);
  }
  const Pose X_TC = scene.X_TC();
  const Eigen::Matrix3f R = X_TC.linear().cast<float>();
  const Eigen::Vector3f t = X_TC.translation().cast<float>();
  const int W = scene.cloud.width, H = scene.cloud.height;
  const auto& pts = scene.cloud.points_C;
  // Decimation strides (see ReprojectionConfig::input_stride).
  int stride_u = config.input_stride, stride_v = config.input_stride;
  const bool automatic = config.input_stride == 0;
  if (automatic) {
    stride_u = std::max(1, W / intrinsics_.width);
    stride_v = std::max(1, H / intrinsics_.height);
  }
  // A point is on a smooth surface when its 4 neighbours are valid and within
  // 5 mm + 1 % of its depth; only those are decimated in auto mode, so depth
  // edges keep every point.
  auto smooth = [&](int u, int v) {
    if (u == 0 || v == 0 || u == W - 1 || v == H - 1) return false;
    const float z = pts[static_cast<size_t>(v) * W + u].z();
    const float tolerance = 0.005f + 0.01f * z;
    const size_t offsets[4] = {static_cast<size_t>(v) * W + u - 1, static_cast<size_t>(v) * W + u + 1,
                               static_cast<size_t>(v - 1) * W + u, static_cast<size_t>(v + 1) * W + u};
    for (size_t o : offsets) {
      const float zn = pts[o].z();
      if (!(std::abs(zn - z) <= tolerance)) return false;  // NaN (missing) fails too
    }
    return true;
  };
  points_T_.reserve(static_cast<size_t>(scene.valid_points) * 3 + 3);
  const bool with_labels = label_objects && !scene.object_mask.empty();
  const std::uint8_t* object_mask = with_labels ? scene.object_mask.ptr<std::uint8_t>(0) : nullptr;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3f& p_C = pts[static_cast<size_t>(v) * W + u];
      if (!std::isfinite(p_C.z())) continue;
      const bool on_grid = u % stride_u == 0 && v % stride_v == 0;
      if (!on_grid && (!automatic || smooth(u, v))) continue;
      const Eigen::Vector3f p_T = R * p_C + t;
      points_T_.push_back(p_T.x());
      points_T_.push_back(p_T.y());
      points_T_.push_back(p_T.z());
      if (with_labels) labels_.push_back(object_mask[static_cast<size_t>(v) * W + u] != 0 ? 255 : 0);
    }
  }
  if (label_objects && !with_labels) labels_.assign(points_T_.size() / 3, 0);  // no object points
  // Hole-filling neighbourhood, nearest offsets first.
  const int r = config.hole_fill_radius;
  for (int dv = -r; dv <= r; ++dv) {
    for (int du = -r; du <= r; ++du) {
      if ((du != 0 || dv != 0) && du * du + dv * dv <= r * r) fill_offsets_.push_back({du, dv});
    }
  }
  std::stable_sort(fill_offsets_.begin(), fill_offsets_.end(), [](const auto& a, const auto& b) {
    return a[0] * a[0] + a[1] * a[1] < b[0] * b[0] + b[1] * b[1];
  });
}

void Reprojector::Render(const Pose& X_TV, ReprojectionScratch* scratch, cv::Mat* out) const {
  GADS_INVARIANT(scratch != nullptr && out != nullptr, "Render: scratch and out are required");
  RenderInto(X_TV, scratch, out, nullptr);
}

void Reprojector::RenderLabelled(const Pose& X_TV, ReprojectionScratch* scratch, cv::Mat* out,
                                 cv::Mat* labels) const {
  GADS_INVARIANT(scratch != nullptr && out != nullptr && labels != nullptr,
                 "RenderLabelled: scratch, out and labels are required");
  GADS_INVARIANT(labelled(), "RenderLabelled: the re-projector was built without label_objects");
  RenderInto(X_TV, scratch, out, labels);
}

void Reprojector::RenderInto(const Pose& X_TV, ReprojectionScratch* scratch, cv::Mat* out,
                             cv::Mat* labels) const {
  const int w = intrinsics_.width, h = intrinsics_.height;
  // The z-buffer starts at +inf (no point yet), so that "nearest wins" is a branch-free
  // min in the hot loop; pixels still at +inf are empty.
  scratch->depth.create(h, w, CV_32FC1);
  scratch->depth.setTo(std::numeric_limits<float>::infinity());
  out->create(h, w, CV_32FC1);
  GADS_INVARIANT(out->data != scratch->depth.data, "Render: out must not alias scratch->depth");
  std::uint8_t* zlabels = nullptr;
  if (labels != nullptr) {
    scratch->labels.create(h, w, CV_8UC1);
    scratch->labels.setTo(0);
    labels->create(h, w, CV_8UC1);
    GADS_INVARIANT(labels->data != scratch->labels.data, "Render: labels must not alias the scratch");
    zlabels = scratch->labels.ptr<std::uint8_t>(0);
  }
  const Pose X_VT = X_TV.inverse();
  if (zlabels == nullptr) {
    ZBuffer(X_VT, scratch->depth.ptr<float>(0), nullptr);
  } else {
    scratch->keys.create(h, w, CV_32SC1);
    LabelledZBuffer(X_VT, reinterpret_cast<std::uint32_t*>(scratch->keys.ptr<std::int32_t>(0)),
                    scratch->depth.ptr<float>(0), zlabels);
  }
  Fill(X_VT, scratch->depth.ptr<float>(0), zlabels, out, labels);
}

namespace {

// A positive float's bits order like the float (IEEE 754), so the nearest point of a pixel is
// the smallest key; its lowest mantissa bit (a relative 6e-8 of the depth) carries the label.
std::uint32_t FloatBits(float z) {
  std::uint32_t bits;
  std::memcpy(&bits, &z, sizeof bits);
  return bits;
}

float BitsFloat(std::uint32_t bits) {
  float z;
  std::memcpy(&z, &bits, sizeof z);
  return z;
}

}  // namespace

void Reprojector::LabelledZBuffer(const Pose& X_VT, std::uint32_t* keys, float* zbuf,
                                  std::uint8_t* labels) const {
  const int w = intrinsics_.width, h = intrinsics_.height;
  const size_t cells = static_cast<size_t>(w) * h;
  const std::uint32_t empty = FloatBits(std::numeric_limits<float>::infinity());
  std::fill(keys, keys + cells, empty);
  ForEachProjectedPoint(X_VT, [&](size_t i, int cell, float z) {
    const std::uint32_t key = (FloatBits(z) & ~1u) | (labels_[i] != 0 ? 1u : 0u);
    keys[cell] = std::min(keys[cell], key);
  });
  for (size_t c = 0; c < cells; ++c) {
    zbuf[c] = keys[c] == empty ? std::numeric_limits<float>::infinity() : BitsFloat(keys[c] & ~1u);
    labels[c] = keys[c] != empty && (keys[c] & 1u) != 0 ? 255 : 0;
  }
}

void Reprojector::ZBuffer(const Pose& X_VT, float* zbuf, std::uint8_t* labels) const {
  GADS_INVARIANT(labels == nullptr, "ZBuffer: labelled renders use LabelledZBuffer");
  ForEachProjectedPoint(X_VT, [&](size_t, int cell, float z) { zbuf[cell] = std::min(zbuf[cell], z); });
}

template <typename Visit>
void Reprojector::ForEachProjectedPoint(const Pose& X_VT, Visit visit) const {
  const int w = intrinsics_.width, h = intrinsics_.height;
  // Projection folded into one 3x4 matrix P = K [R | t]: (U, V, Z) = P (p, 1),
  // pixel = (U / Z, V / Z). Rows of P as floats for the hot loop.
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = X_VT.linear();
  Rt.col(3) = X_VT.translation();
  const Eigen::Matrix<float, 3, 4> P = (intrinsics_.K() * Rt).cast<float>();
  const float p00 = P(0, 0), p01 = P(0, 1), p02 = P(0, 2), p03 = P(0, 3);
  const float p10 = P(1, 0), p11 = P(1, 1), p12 = P(1, 2), p13 = P(1, 3);
  const float p20 = P(2, 0), p21 = P(2, 1), p22 = P(2, 2), p23 = P(2, 3);
  const float max_u = static_cast<float>(w) - 0.5f, max_v = static_cast<float>(h) - 0.5f;
  const float* p = points_T_.data();
  const size_t n = points_T_.size() / 3;
  // Project every point, the nearest one wins its pixel.
  for (size_t i = 0; i < n; ++i, p += 3) {
    const float z = p20 * p[0] + p21 * p[1] + p22 * p[2] + p23;
    if (z <= 1e-3f) continue;
    const float inv_z = 1.0f / z;
    const float u = (p00 * p[0] + p01 * p[1] + p02 * p[2] + p03) * inv_z;
    const float v = (p10 * p[0] + p11 * p[1] + p12 * p[2] + p13) * inv_z;
    // Round to the nearest pixel centre; u in [-0.5, w - 0.5) lands inside.
    if (!(u >= -0.5f && u < max_u && v >= -0.5f && v < max_v)) continue;
    const int cell = static_cast<int>(v + 0.5f) * w + static_cast<int>(u + 0.5f);
    visit(i, cell, z);
  }
}

void Reprojector::Fill(const Pose& X_VT, const float* zbuf, const std::uint8_t* zlabels, cv::Mat* out,
                       cv::Mat* labels) const {
  constexpr float kEmpty = std::numeric_limits<float>::infinity();
  const int w = intrinsics_.width, h = intrinsics_.height;
  // Table plane z_T = 0 in V: normal n_V and a point t_VT on it.
  const Eigen::Vector3d n_V = X_VT.linear().col(2);
  const double n_dot_p0 = n_V.dot(X_VT.translation());
  // Nearest-neighbour hole filling within the radius, from the z-buffer only
  // (filled pixels never propagate); then the table plane along the ray.
  for (int v = 0; v < h; ++v) {
    const float* zrow = zbuf + static_cast<size_t>(v) * w;
    float* orow = out->ptr<float>(v);
    std::uint8_t* lrow = labels != nullptr ? labels->ptr<std::uint8_t>(v) : nullptr;
    for (int u = 0; u < w; ++u) {
      float z = zrow[u] == kEmpty ? 0.0f : zrow[u];
      std::uint8_t label = z != 0.0f && zlabels != nullptr ? zlabels[v * w + u] : 0;
      if (z == 0.0f) {
        for (const auto& o : fill_offsets_) {
          const int uu = u + o[0], vv = v + o[1];
          if (static_cast<unsigned>(uu) >= static_cast<unsigned>(w) ||
              static_cast<unsigned>(vv) >= static_cast<unsigned>(h)) {
            continue;
          }
          const float candidate = zbuf[vv * w + uu];
          if (candidate != kEmpty) {
            z = candidate;
            if (zlabels != nullptr) label = zlabels[vv * w + uu];
            break;
          }
        }
      }
      if (z == 0.0f && config_.fill_with_table) {
        // Ray d = ((u - cx) / fx, (v - cy) / fy, 1): depth = n.p0 / n.d.
        const double dx = (u - intrinsics_.cx) / intrinsics_.fx;
        const double dy = (v - intrinsics_.cy) / intrinsics_.fy;
        const double denom = n_V.x() * dx + n_V.y() * dy + n_V.z();
        if (std::abs(denom) > 1e-9) {
          const double depth = n_dot_p0 / denom;
          if (depth > 0) z = static_cast<float>(depth);
        }
      }
      orow[u] = z;
      if (lrow != nullptr) lrow[u] = label;
    }
  }
}

}  // namespace gads
