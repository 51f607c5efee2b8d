#include "gads/core/grasp_collision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

const char* ToString(UnknownSpace value) {
  switch (value) {
    case UnknownSpace::kFree: return "free";
    case UnknownSpace::kOccupied: return "occupied";
  }
  return "unknown";
}

UnknownSpace ParseUnknownSpace(const std::string& name) {
  if (name == "free") return UnknownSpace::kFree;
  if (name == "occupied") return UnknownSpace::kOccupied;
  GADS_THROW("unknown_space '" << name << "' is unknown; expected one of: free, occupied");
}

const char* ToString(CollisionPart part) {
  switch (part) {
    case CollisionPart::kNone: return "none";
    case CollisionPart::kTable: return "table";
    case CollisionPart::kPalm: return "palm";
    case CollisionPart::kFinger: return "finger";
    case CollisionPart::kSweep: return "sweep";
    case CollisionPart::kUnknown: return "unknown";
  }
  return "unknown";
}

bool CollisionConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.NonNegative("clearance", clearance);
  c.NonNegative("table_band", table_band);
  c.NonNegative("table_tolerance", table_tolerance);
  c.NonNegative("opening_margin", opening_margin);
  c.Require(unknown_space == UnknownSpace::kFree || unknown_space == UnknownSpace::kOccupied,
            "unknown_space", static_cast<int>(unknown_space), "must be free or occupied");
  c.NonNegative("shadow_margin", shadow_margin);
  c.Require(min_points >= 1, "min_points", min_points, "must be >= 1");
  c.InRange("candidate_factor", candidate_factor, 1, 100);
  return c.ok();
}

namespace {

// An axis-aligned box in G.
struct Box {
  Eigen::Vector3d lo, hi;

  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  // Distance of p inside the nearest face (negative outside along some axis).
  double Depth(const Eigen::Vector3d& p) const {
    return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
  }
  Box Inflated(double c) const {
    const Eigen::Vector3d d = Eigen::Vector3d::Constant(c);
    return {lo - d, hi + d};
  }
  Eigen::Vector3d Corner(int i) const {
    return {(i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()};
  }
  // The parameter interval [t0, t1] of the ray o + t d inside the box
  // (t0 > t1: missed).
  void Clip(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t0, double* t1) const {
    *t0 = -std::numeric_limits<double>::infinity();
    *t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        if (o[a] < lo[a] || o[a] > hi[a]) {
          *t0 = 1, *t1 = 0;
          return;
        }
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      *t0 = std::max(*t0, ta);
      *t1 = std::min(*t1, tb);
    }
  }
};

// The approach volume in G: three boxes extended back to the pre-grasp pose.
// Index 0 is the palm, 1 and 2 the fingers.
struct Volume {
  Box raw[3];       // un-inflated, for the penetration depth
  Box inflated[3];  // what is tested
  Box final_raw[3]; // at the grasp pose, un-inflated (table corners)
  double final_z_lo[3];  // inflated lower z of each box at the grasp pose
};

Volume MakeVolume(const GripperConfig& g, const CollisionConfig& c, double width) {
  const double w = std::clamp(width + c.opening_margin, g.min_opening, g.max_opening);
  const double L = g.finger_length, H = g.palm_height, d = g.pregrasp_distance;
  Volume v;
  v.final_raw[0] = {{-g.palm_width / 2, -g.palm_depth / 2, -L - H}, {g.palm_width / 2, g.palm_depth / 2, -L}};
  v.final_raw[1] = {{-w / 2 - g.finger_thickness, -g.finger_width / 2, -L}, {-w / 2, g.finger_width / 2, 0}};
  v.final_raw[2] = {{w / 2, -g.finger_width / 2, -L}, {w / 2 + g.finger_thickness, g.finger_width / 2, 0}};
  for (int i = 0; i < 3; ++i) {
    v.raw[i] = v.final_raw[i];
    v.raw[i].lo.z() -= d;
    v.inflated[i] = v.raw[i].Inflated(c.clearance);
    v.final_z_lo[i] = v.final_raw[i].lo.z() - c.clearance;
  }
  // The palm's front face (toward the fingertips) gets no clearance: the
  // deepest insertion puts the target's top right there, and a guarded
  // approach that meets something head-on stops instead of sweeping it.
  v.inflated[0].hi.z() = v.raw[0].hi.z();
  return v;
}

// The pixel rectangle [u0, u1] x [v0, v1] that holds the projection of every
// corner of the boxes (the whole image when one lies behind the camera);
// false when it misses the image.
bool PixelRect(const Volume& v, const Pose& X_CG, const CameraIntrinsics& k, int* u0, int* u1, int* v0,
               int* v1) {
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  for (const Box& b : v.inflated) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d p = X_CG * b.Corner(i);
      if (p.z() < 1e-3) {
        *u0 = 0, *u1 = k.width - 1, *v0 = 0, *v1 = k.height - 1;
        return true;
      }
      const Eigen::Vector2d px = k.Project(p);
      umin = std::min(umin, px.x()), umax = std::max(umax, px.x());
      vmin = std::min(vmin, px.y()), vmax = std::max(vmax, px.y());
    }
  }
  // Pixel centres at integer coordinates: a point projecting to u lies in
  // the pixel round(u); one pixel of slack on each side.
  *u0 = std::max(0, static_cast<int>(std::floor(umin)) - 1);
  *u1 = std::min(k.width - 1, static_cast<int>(std::ceil(umax)) + 1);
  *v0 = std::max(0, static_cast<int>(std::floor(vmin)) - 1);
  *v1 = std::min(k.height - 1, static_cast<int>(std::ceil(vmax)) + 1);
  return *u0 <= *u1 && *v0 <= *v1;
}

}  // namespace

GraspCollisionChecker::GraspCollisionChecker(const Scene& scene, const GripperConfig& gripper,
                                             const CollisionConfig& config)
    : scene_(scene), gripper_(gripper), config_(config) {
  ThrowIfInvalid(gripper_, "collision checker: gripper");
  ThrowIfInvalid(config_, "collision checker: collision");
  GADS_THROW_UNLESS(scene.status != SceneStatus::kNoTable,
                    "collision checker: the scene has no table (" << scene.message << ")");
  const OrganizedCloud& cloud = scene.cloud;
  GADS_THROW_UNLESS(cloud.width == scene.intrinsics.width && cloud.height == scene.intrinsics.height &&
                        cloud.points_C.size() == static_cast<size_t>(cloud.width) * cloud.height,
                    "collision checker: the scene's cloud (" << cloud.width << " x " << cloud.height
                                                             << ") does not match its intrinsics");
}

CollisionResult GraspCollisionChecker::Check(const Pose& X_CG, double width) const {
  GADS_THROW_UNLESS(IsRigid(X_CG, 1e-4), "collision check: X_CG is not a rigid transform");
  GADS_THROW_UNLESS(std::isfinite(width), "collision check: width = " << width << ": must be finite");
  const Volume vol = MakeVolume(gripper_, config_, width);
  const Eigen::Vector3d n_C = scene_.plane_C.head<3>();
  const double d_C = scene_.plane_C[3];
  CollisionResult r;

  // Table: the lowest corner of the palm and fingers at the grasp pose.
  double lowest = std::numeric_limits<double>::infinity();
  for (const Box& b : vol.final_raw) {
    for (int i = 0; i < 8; ++i) lowest = std::min(lowest, scene_.HeightAboveTable(X_CG * b.Corner(i)));
  }
  r.table_penetration = -lowest;

  // Observed points (and, for unknown space, rays) in the pixel rectangle.
  const CameraIntrinsics& k = scene_.intrinsics;
  int u0, u1, v0, v1;
  if (PixelRect(vol, X_CG, k, &u0, &u1, &v0, &v1)) {
    const Pose X_GC = X_CG.inverse();
    const Eigen::Matrix3d R_GC = X_GC.linear();
    const Eigen::Vector3d o_G = X_GC.translation();  // camera origin in G
    const bool unknown = config_.unknown_space == UnknownSpace::kOccupied;
    double deepest = -std::numeric_limits<double>::infinity();
    for (int v = v0; v <= v1; ++v) {
      const Eigen::Vector3f* row = scene_.cloud.points_C.data() + static_cast<size_t>(v) * k.width;
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector3f& pf = row[u];
        if (!std::isfinite(pf.z())) continue;  // no depth: free
        const Eigen::Vector3d p_C = pf.cast<double>();
        if (n_C.dot(p_C) + d_C > config_.table_band) {
          const Eigen::Vector3d p_G = R_GC * p_C + o_G;
          bool inside[3];
          for (int b = 0; b < 3; ++b) inside[b] = vol.inflated[b].Contains(p_G);
          if (inside[0] || inside[1] || inside[2]) {
            ++r.points;
            if (inside[0] && p_G.z() >= vol.final_z_lo[0]) {
              ++r.palm_points;
            } else if ((inside[1] || inside[2]) && p_G.z() >= vol.final_z_lo[1]) {
              ++r.finger_points;
            } else {
              ++r.sweep_points;
            }
            for (int b = 0; b < 3; ++b) {
              if (inside[b]) deepest = std::max(deepest, vol.raw[b].Depth(p_G));
            }
          }
        }
        if (!unknown) continue;
        // The pixel's ray t * (x, y, 1) (t = depth along z_C): the part of it
        // behind the observed surface and above the table band.
        const Eigen::Vector3d ray_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const double t_behind = p_C.z() + config_.shadow_margin;
        const double slope = n_C.dot(ray_C);  // height change per unit t
        const double t_table = slope < 0 ? (config_.table_band - d_C) / slope
                                         : std::numeric_limits<double>::infinity();
        if (t_behind >= t_table) continue;
        const Eigen::Vector3d ray_G = R_GC * ray_C;
        for (const Box& b : vol.inflated) {
          double t0, t1;
          b.Clip(o_G, ray_G, &t0, &t1);
          if (std::max(t0, t_behind) < std::min(t1, t_table)) {
            ++r.unknown_pixels;
            break;
          }
        }
      }
    }
    if (r.points > 0) r.penetration = deepest;
  }

  if (r.table_penetration > config_.table_tolerance) {
    r.part = CollisionPart::kTable;
  } else if (r.points >= config_.min_points) {
    r.part = r.palm_points > 0 ? CollisionPart::kPalm
             : r.finger_points > 0 ? CollisionPart::kFinger
                                   : CollisionPart::kSweep;
  } else if (r.unknown_pixels >= config_.min_points) {
    r.part = CollisionPart::kUnknown;
  }
  r.collides = r.part != CollisionPart::kNone;
  return r;
}

FusedCollisionChecker::FusedCollisionChecker(const Scene& primary,
                                             const std::vector<const Scene*>& earlier,
                                             const GripperConfig& gripper, const CollisionConfig& config) {
  checkers_.emplace_back(primary, gripper, config);
  X_CkC0_.push_back(Pose::Identity());
  for (const Scene* scene : earlier) {
    GADS_INVARIANT(scene != nullptr, "FusedCollisionChecker: null earlier scene");
    if (scene->status == SceneStatus::kNoTable) continue;
    checkers_.emplace_back(*scene, gripper, config);
    X_CkC0_.push_back(scene->X_WC.inverse() * primary.X_WC);
  }
}

CollisionResult FusedCollisionChecker::Check(const Pose& X_C0G, double width) const {
  CollisionResult first = checkers_.front().Check(X_C0G, width);
  if (first.collides) return first;
  for (std::size_t k = 1; k < checkers_.size(); ++k) {
    CollisionResult r = checkers_[k].Check(X_CkC0_[k] * X_C0G, width);
    if (r.collides) return r;
  }
  return first;
}

}  // namespace gads
