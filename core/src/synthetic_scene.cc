#include "gads/core/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "gads/core/check.h"

namespace gads {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest t > 0 where origin + t * dir enters the box |x_i| <= half_i.
double IntersectBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    const Eigen::Vector3d& half) {
  double t_near = -kInf, t_far = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(o[i]) > half[i]) return kInf;
      continue;
    }
    double t1 = (-half[i] - o[i]) / d[i];
    double t2 = (half[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return kInf;
  }
  if (t_far <= 0) return kInf;
  return t_near > 0 ? t_near : kInf;
}

double IntersectSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       double radius) {
  const double a = d.squaredNorm();
  const double b = 2 * o.dot(d);
  const double c = o.squaredNorm() - radius * radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return kInf;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  return t > 0 ? t : kInf;
}

// Capped cylinder around z with the given radius and half length.
double IntersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double radius, double half_length) {
  double best = kInf;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-15) {
    const double b = 2 * (o.x() * d.x() + o.y() * d.y());
    const double c = o.x() * o.x() + o.y() * o.y() - radius * radius;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (t > 0 && std::abs(o.z() + t * d.z()) <= half_length) best = t;
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double cap : {-half_length, half_length}) {
      const double t = (cap - o.z()) / d.z();
      if (t > 0 && t < best) {
        const Eigen::Vector3d p = o + t * d;
        if (p.x() * p.x() + p.y() * p.y() <= radius * radius) best = t;
      }
    }
  }
  return best;
}

}  // namespace

SyntheticRender RenderSyntheticScene(const SyntheticScene& scene,
                                     const CameraIntrinsics& intrinsics,
                                     const Pose& X_WC) {
  std::string error;
  GADS_THROW_UNLESS(intrinsics.IsValid(&error), "synthetic camera: " << error);
  SyntheticRender out;
  out.depth = cv::Mat::zeros(intrinsics.height, intrinsics.width, CV_32FC1);
  out.object_id = cv::Mat::zeros(intrinsics.height, intrinsics.width, CV_16UC1);

  // Rays in each object frame: o_O = X_OC * 0, d_O = R_OC * d_C.
  struct Prepared {
    Eigen::Matrix3d R_OC;
    Eigen::Vector3d p_OC;
  };
  std::vector<Prepared> prepared;
  for (const auto& object : scene.objects) {
    const Pose X_OC = object.X_WO.inverse() * X_WC;
    prepared.push_back({X_OC.linear(), X_OC.translation()});
  }
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d p_WC = X_WC.translation();

  for (int v = 0; v < intrinsics.height; ++v) {
    float* depth_row = out.depth.ptr<float>(v);
    uint16_t* id_row = out.object_id.ptr<uint16_t>(v);
    for (int u = 0; u < intrinsics.width; ++u) {
      // Ray with unit z in C: the hit parameter t is the depth directly.
      const Eigen::Vector3d d_C((u - intrinsics.cx) / intrinsics.fx,
                                (v - intrinsics.cy) / intrinsics.fy, 1.0);
      double best = kInf;
      int best_id = 0;
      const Eigen::Vector3d d_W = R_WC * d_C;
      if (d_W.z() < -1e-12) {
        const double t = -p_WC.z() / d_W.z();
        const Eigen::Vector3d p = p_WC + t * d_W;
        const double h = scene.table_half_extent;
        if (t > 0 && (h <= 0 || (std::abs(p.x()) <= h && std::abs(p.y()) <= h))) {
          best = t;
        }
      }
      for (size_t i = 0; i < scene.objects.size(); ++i) {
        const auto& object = scene.objects[i];
        const Eigen::Vector3d o = prepared[i].p_OC;
        const Eigen::Vector3d d = prepared[i].R_OC * d_C;
        double t = kInf;
        switch (object.shape) {
          case SyntheticObject::Shape::kBox:
            t = IntersectBox(o, d, object.size / 2);
            break;
          case SyntheticObject::Shape::kSphere:
            t = IntersectSphere(o, d, object.size.x() / 2);
            break;
          case SyntheticObject::Shape::kCylinder:
            t = IntersectCylinder(o, d, object.size.x() / 2, object.size.z() / 2);
            break;
        }
        if (t < best) {
          best = t;
          best_id = static_cast<int>(i) + 1;
        }
      }
      if (std::isfinite(best)) {
        depth_row[u] = static_cast<float>(best);
        id_row[u] = static_cast<uint16_t>(best_id);
      }
    }
  }
  return out;
}

Pose StraightDownCamera(double height) {
  Pose X_WC = Pose::Identity();
  X_WC.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  X_WC.translation() = Eigen::Vector3d(0, 0, height);
  return X_WC;
}

Pose LookAtCamera(const Eigen::Vector3d& position_W,
                  const Eigen::Vector3d& target_W) {
  const Eigen::Vector3d z = (target_W - position_W).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down/up
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose X_WC = Pose::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = position_W;
  return X_WC;
}

SyntheticScene MakeClutterScene(int count, double half_extent, std::uint64_t seed) {
  GADS_THROW_UNLESS(count >= 0, "count = " << count << ": must be >= 0");
  GADS_THROW_UNLESS(half_extent > 0, "half_extent = " << half_extent << ": must be > 0");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  SyntheticScene scene;
  std::vector<std::pair<Eigen::Vector2d, double>> footprints;  // centre, radius
  for (int i = 0, tries = 0; i < count && tries < 2000; ++tries) {
    SyntheticObject object;
    const int kind = static_cast<int>(uniform(0, 4));
    double radius = 0, z = 0;
    Eigen::Matrix3d R = Eigen::AngleAxisd(uniform(0, 2 * M_PI),
                                          Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (kind == 0 || kind == 3) {
      object.shape = SyntheticObject::Shape::kBox;
      object.size = {uniform(0.03, 0.06), uniform(0.04, 0.10), uniform(0.03, 0.09)};
      radius = 0.5 * std::hypot(object.size.x(), object.size.y());
      z = object.size.z() / 2;
    } else if (kind == 1) {
      object.shape = SyntheticObject::Shape::kCylinder;
      const double diameter = uniform(0.03, 0.065);
      const double length = uniform(0.05, 0.12);
      object.size = {diameter, diameter, length};
      if (unit(rng) < 0.5) {  // lying on its side
        R = R * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
        radius = 0.5 * std::hypot(diameter, length);
        z = diameter / 2;
      } else {
        radius = diameter / 2;
        z = length / 2;
      }
    } else {
      object.shape = SyntheticObject::Shape::kSphere;
      const double diameter = uniform(0.04, 0.07);
      object.size = {diameter, diameter, diameter};
      radius = diameter / 2;
      z = diameter / 2;
    }
    const Eigen::Vector2d centre(uniform(-half_extent, half_extent),
                                 uniform(-half_extent, half_extent));
    bool overlaps = false;
    for (const auto& [c, r] : footprints) {
      if ((c - centre).norm() < r + radius + 0.01) overlaps = true;
    }
    if (overlaps) continue;
    footprints.emplace_back(centre, radius);
    object.X_WO = Pose::Identity();
    object.X_WO.linear() = R;
    object.X_WO.translation() = Eigen::Vector3d(centre.x(), centre.y(), z);
    scene.objects.push_back(object);
    ++i;
  }
  return scene;
}

CameraIntrinsics DefaultSyntheticIntrinsics() {
  CameraIntrinsics k;
  k.fx = 525.0;
  k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

}  // namespace gads
