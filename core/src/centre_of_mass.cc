#include "gads/core/centre_of_mass.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gads/core/check.h"
#include "gads/core/surfaces.h"
#include "gads/core/validate.h"

namespace gads {

bool CentreOfMassConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("depth_jump", depth_jump);
  c.Positive("scale_x", scale_x);
  c.Positive("scale_y", scale_y);
  c.Positive("scale_z", scale_z);
  c.Require(min_points >= 1, "min_points", min_points, "must be >= 1");
  return c.ok();
}

namespace {

// The weighted centroid of the columns under one surface's points (in T),
// nullopt when it has no weight.
std::optional<Eigen::Vector3d> ColumnCentroid(const Scene& scene, const std::vector<int>& pixels) {
  const Pose X_TC = scene.X_TC();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (int i : pixels) {
    const Eigen::Vector3d p_C = scene.cloud.points_C[i].cast<double>();
    const Eigen::Vector3d p_T = X_TC * p_C;
    const double h = p_T.z();
    if (!(h > 0.0)) continue;
    const double w = h * p_C.z() * p_C.z();
    sum += w * Eigen::Vector3d(p_T.x(), p_T.y(), 0.5 * h);
    weight += w;
  }
  if (!(weight > 0.0)) return std::nullopt;
  return sum / weight;
}

}  // namespace

ObjectCentres::ObjectCentres(const Scene& scene, const CentreOfMassConfig& config)
    : width_(scene.cloud.width), height_(scene.cloud.height) {
  GADS_INVARIANT(scene.status != SceneStatus::kNoTable, "ObjectCentres: the scene has no table");
  label_.assign(scene.cloud.points_C.size(), -1);
  if (scene.object_indices.empty()) return;
  SurfaceScratch scratch;
  const std::vector<std::vector<int>> surfaces = SplitIntoSurfaces(
      scene.cloud.points_C, width_, scene.object_indices, scene.object_mask, config.depth_jump, &scratch);
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    for (int i : surfaces[s]) label_[i] = static_cast<int>(s);
    p_TCm_.push_back(static_cast<int>(surfaces[s].size()) >= config.min_points
                         ? ColumnCentroid(scene, surfaces[s])
                         : std::nullopt);
  }
}

std::optional<Eigen::Vector3d> ObjectCentres::CentreAt(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return std::nullopt;
  const int u0 = static_cast<int>(std::lround(pixel.x()));
  const int v0 = static_cast<int>(std::lround(pixel.y()));
  int best = -1;
  int best_d2 = std::numeric_limits<int>::max();
  for (int dv = -kSearchRadius; dv <= kSearchRadius; ++dv) {
    for (int du = -kSearchRadius; du <= kSearchRadius; ++du) {
      const int u = u0 + du, v = v0 + dv, d2 = du * du + dv * dv;
      if (u < 0 || v < 0 || u >= width_ || v >= height_ || d2 > kSearchRadius * kSearchRadius) continue;
      const int label = label_[static_cast<std::size_t>(v) * width_ + u];
      if (label >= 0 && d2 < best_d2) best = label, best_d2 = d2;
    }
  }
  if (best < 0) return std::nullopt;
  return p_TCm_[best];
}

double CentreOfMassFactor(const Eigen::Vector3d& p_GCm, const CentreOfMassConfig& config) {
  const double x = p_GCm.x() / config.scale_x;
  const double y = p_GCm.y() / config.scale_y;
  const double z = std::max(0.0, p_GCm.z()) / config.scale_z;
  return 1.0 / (1.0 + x * x + y * y + z * z);
}

}  // namespace gads
