#include "gads/core/containers.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "gads/core/check.h"
#include "gads/core/surfaces.h"
#include "gads/core/validate.h"

namespace gads {

bool ContainerConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("depth_jump", depth_jump);
  c.Positive("min_area", min_area);
  c.Positive("rim_width", rim_width);
  c.Positive("min_wall_height", min_wall_height);
  c.Require(min_rim_coverage > 0 && min_rim_coverage <= 1, "min_rim_coverage", min_rim_coverage,
            "must lie in (0, 1]");
  c.Require(min_points >= 1, "min_points", min_points, "must be >= 1");
  return c.ok();
}

namespace {

constexpr int kRimSectors = 36;  // angular sectors of the rim around a floor

// Every object point in the table plane (x_T, y_T) and its height z_T.
struct PlanarPoints {
  std::vector<cv::Point2f> xy;
  std::vector<double> z;
};

// The container test of candidate floor surface `f` (containers.h). Its
// floor is the part of the surface at the floor's height (its 10th
// percentile height, +- depth_jump): objects seen with their sides joining
// the floor in an inclined view stay out of it. On success marks the
// container's pixels in `remove`: the floor, the surface's rim points and
// the surfaces that are walls.
bool FindContainerAt(const std::vector<std::vector<int>>& surfaces, const std::vector<PlanarPoints>& planar,
                     std::size_t f, const ContainerConfig& config, std::vector<char>* remove) {
  std::vector<double> heights = planar[f].z;
  const auto p10 = heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 10);
  std::nth_element(heights.begin(), p10, heights.end());
  const double floor_height = *p10;
  std::vector<cv::Point2f> floor_xy;
  std::vector<int> floor_px;
  for (std::size_t k = 0; k < planar[f].xy.size(); ++k) {
    if (std::abs(planar[f].z[k] - floor_height) > config.depth_jump) continue;
    floor_xy.push_back(planar[f].xy[k]);
    floor_px.push_back(surfaces[f][k]);
  }
  if (static_cast<int>(floor_px.size()) < config.min_points) return false;
  std::vector<cv::Point2f> hull;
  cv::convexHull(floor_xy, hull);
  if (hull.size() < 3 || cv::contourArea(hull) < config.min_area) return false;
  const cv::Moments mo = cv::moments(hull);
  const cv::Point2f centre(static_cast<float>(mo.m10 / mo.m00), static_cast<float>(mo.m01 / mo.m00));
  std::vector<bool> sector(kRimSectors, false);
  std::vector<int> rim_px;  // of surface f
  std::vector<std::size_t> walls;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    int in_band = 0;
    for (std::size_t k = 0; k < planar[s].xy.size(); ++k) {
      const cv::Point2f& p = planar[s].xy[k];
      if (std::abs(cv::pointPolygonTest(hull, p, true)) > config.rim_width) continue;
      ++in_band;
      if (s == f) rim_px.push_back(surfaces[s][k]);  // floor or wall: the floor's own band
      if (planar[s].z[k] < floor_height + config.min_wall_height) continue;
      const double angle = std::atan2(p.y - centre.y, p.x - centre.x);
      const int a = static_cast<int>(std::floor((angle + M_PI) / (2 * M_PI) * kRimSectors));
      sector[static_cast<std::size_t>(std::clamp(a, 0, kRimSectors - 1))] = true;
    }
    if (s != f && in_band >= 0.8 * static_cast<double>(planar[s].xy.size())) walls.push_back(s);
  }
  const int covered = static_cast<int>(std::count(sector.begin(), sector.end(), true));
  if (covered < config.min_rim_coverage * kRimSectors) return false;
  for (int i : floor_px) (*remove)[i] = 1;
  for (int i : rim_px) (*remove)[i] = 1;
  for (std::size_t s : walls)
    for (int i : surfaces[s]) (*remove)[i] = 1;
  return true;
}

}  // namespace

ContainerResult RemoveContainers(const std::vector<Eigen::Vector3f>& points_C, int width, int height,
                                 const Pose& X_TC, const ContainerConfig& config,
                                 std::vector<int>* object_indices, cv::Mat* object_mask,
                                 ContainerScratch* scratch, std::vector<int>* container_indices) {
  GADS_INVARIANT(object_indices != nullptr && object_mask != nullptr,
                 "RemoveContainers: null object_indices or object_mask");
  GADS_INVARIANT(static_cast<int>(points_C.size()) == width * height && object_mask->type() == CV_8UC1 &&
                     object_mask->cols == width && object_mask->rows == height && object_mask->isContinuous(),
                 "RemoveContainers: cloud and mask must be " << width << " x " << height);
  ContainerResult result;
  if (!config.enabled || object_indices->empty()) return result;
  ContainerScratch own;
  ContainerScratch& work = scratch != nullptr ? *scratch : own;
  uchar* m = object_mask->ptr<uchar>(0);
  const std::vector<std::vector<int>> surfaces =
      SplitIntoSurfaces(points_C, width, *object_indices, *object_mask, config.depth_jump, &work.surfaces);
  std::vector<PlanarPoints> planar(surfaces.size());
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    for (int i : surfaces[s]) {
      const Eigen::Vector3d p_T = X_TC * points_C[i].cast<double>();
      planar[s].xy.emplace_back(static_cast<float>(p_T.x()), static_cast<float>(p_T.y()));
      planar[s].z.push_back(p_T.z());
    }
  }
  std::vector<char>& remove = work.remove;
  if (remove.size() < points_C.size()) remove.resize(points_C.size());
  for (int i : *object_indices) remove[i] = 0;  // containers are made of object pixels
  for (std::size_t f = 0; f < surfaces.size(); ++f) {
    if (static_cast<int>(surfaces[f].size()) < config.min_points || remove[surfaces[f].front()]) continue;
    if (FindContainerAt(surfaces, planar, f, config, &remove)) ++result.containers;
  }
  for (int i : *object_indices) {
    if (!remove[i]) continue;
    ++result.container_points;
    m[i] = 0;
    if (container_indices != nullptr) container_indices->push_back(i);
  }
  if (result.containers > 0) {
    object_indices->erase(std::remove_if(object_indices->begin(), object_indices->end(),
                                         [&](int i) { return m[i] == 0; }),
                          object_indices->end());
  }
  return result;
}

}  // namespace gads
