#include "gads/core/containers.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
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
  c.Positive("max_wall_thickness", max_wall_thickness);
  c.Require(min_wall_length > max_wall_thickness, "min_wall_length", min_wall_length,
            "must exceed max_wall_thickness");
  return c.ok();
}

namespace {

constexpr int kRimSectors = 36;  // angular sectors of the rim around a floor
constexpr double kMinWallPiece = 0.04;  // wall pieces shorter than this are not looked for [m]
constexpr double kMinRidgeDensity = 0.8;  // fraction of a wall piece's cells on the ridge

// Every object point in the table plane (x_T, y_T) and its height z_T.
struct PlanarPoints {
  std::vector<cv::Point2f> xy;
  std::vector<double> z;
};

// A straight run of thin ridge in the table plane: its end points [m].
struct WallSegment {
  Eigen::Vector2d a, b;
  double height = 0.0;  // the median height of its ridge cells above the table [m]
};

// The object points' height map in the table plane and its thin ridges
// (containers.h): each cell holds the highest object point over it (0 where
// there is none); a ridge cell rises at least depth_jump above the map's
// grey-scale opening by a disc wider than max_wall_thickness (a white
// top-hat) and stands min_wall_height above the table.
class RidgeMap {
 public:
  RidgeMap(const std::vector<PlanarPoints>& planar, const ContainerConfig& config) {
    constexpr int kMaxCells = 2048;  // per side: a coarser grid for a wider frame
    Eigen::AlignedBox2d bounds;
    for (const PlanarPoints& s : planar)
      for (const cv::Point2f& p : s.xy) bounds.extend(Eigen::Vector2d(p.x, p.y));
    if (bounds.isEmpty()) return;
    origin_ = bounds.min();
    cell_ = std::max(config.max_wall_thickness / 8, bounds.sizes().maxCoeff() / (kMaxCells - 4));
    const int disc = 2 * static_cast<int>(std::ceil(config.max_wall_thickness / (2 * cell_))) + 1;
    margin_ = disc + 1;  // empty cells around: the opening sees the table beyond the outermost wall
    height_ = cv::Mat(static_cast<int>(std::ceil(bounds.sizes().y() / cell_)) + 2 * margin_,
                      static_cast<int>(std::ceil(bounds.sizes().x() / cell_)) + 2 * margin_, CV_32FC1, cv::Scalar(0));
    for (const PlanarPoints& s : planar) {
      for (std::size_t k = 0; k < s.xy.size(); ++k) {
        float& h = height_.at<float>(CellOf(s.xy[k]));
        h = std::max(h, static_cast<float>(s.z[k]));
      }
    }
    const cv::Mat square3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    cv::morphologyEx(height_, height_, cv::MORPH_CLOSE, square3);  // the gaps between samples
    cv::Mat tophat;
    cv::morphologyEx(height_, tophat, cv::MORPH_TOPHAT, cv::getStructuringElement(cv::MORPH_ELLIPSE, {disc, disc}));
    ridge_ = (tophat >= config.depth_jump) & (height_ >= config.min_wall_height);
    if (config.thin_rim) {
      near_ridge_ = WithoutShortPieces(ridge_, kMinWallPiece / cell_);
      cv::dilate(near_ridge_, near_ridge_, square3);
    }
  }

  /// The cell of table-plane point `p`.
  cv::Point CellOf(const cv::Point2f& p) const {
    return cv::Point(static_cast<int>((p.x - origin_.x()) / cell_) + margin_,
                     static_cast<int>((p.y - origin_.y()) / cell_) + margin_);
  }
  /// The centre of cell (c, r) in the table plane [m].
  Eigen::Vector2d CentreOf(int c, int r) const {
    return origin_ + Eigen::Vector2d(c - margin_ + 0.5, r - margin_ + 0.5) * cell_;
  }
  /// True when object point `p` lies on a ridge cell of a piece at least
  /// kMinWallPiece long or next to one (built only with config.thin_rim).
  bool NearRidge(const cv::Point2f& p) const { return near_ridge_.at<uchar>(CellOf(p)) != 0; }

  double cell() const { return cell_; }
  const cv::Mat& height() const { return height_; }
  const cv::Mat& ridge() const { return ridge_; }

 private:
  // `mask` without its 8-connected pieces that span fewer than `cells` in
  // both directions: the opening also leaves an object's corners standing.
  // A sequential flood fill, not cv::connectedComponentsWithStats: OpenCV
  // labels on its TBB threads, whose hand-overs ThreadSanitizer cannot see
  // (docs/reliability.md).
  static cv::Mat WithoutShortPieces(const cv::Mat& mask, double cells) {
    cv::Mat out = mask.clone();
    cv::Mat seen(mask.size(), CV_8UC1, cv::Scalar(0));
    std::vector<cv::Point> piece, todo;
    for (int r = 0; r < mask.rows; ++r) {
      for (int c = 0; c < mask.cols; ++c) {
        if (!mask.at<uchar>(r, c) || seen.at<uchar>(r, c)) continue;
        const cv::Rect box = FloodPiece(mask, {c, r}, &seen, &piece, &todo);
        if (std::max(box.width, box.height) >= cells) continue;
        for (const cv::Point& q : piece) out.at<uchar>(q) = 0;
      }
    }
    return out;
  }

  // Marks in `seen` the 8-connected piece of `mask` through `start`, lists its
  // cells in `piece` and returns its bounding box. `todo` is scratch; the
  // caller owns all three.
  static cv::Rect FloodPiece(const cv::Mat& mask, cv::Point start, cv::Mat* seen, std::vector<cv::Point>* piece,
                             std::vector<cv::Point>* todo) {
    piece->clear();
    todo->assign(1, start);
    seen->at<uchar>(start) = 1;
    cv::Point lo = start, hi = start;
    while (!todo->empty()) {
      const cv::Point p = todo->back();
      todo->pop_back();
      piece->push_back(p);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const cv::Point q(p.x + dc, p.y + dr);
          if (q.x < 0 || q.y < 0 || q.x >= mask.cols || q.y >= mask.rows) continue;
          if (!mask.at<uchar>(q) || seen->at<uchar>(q)) continue;
          seen->at<uchar>(q) = 1;
          todo->push_back(q);
        }
      }
    }
    return {lo, hi + cv::Point(1, 1)};
  }

  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int margin_ = 0;
  cv::Mat height_, ridge_, near_ridge_;
};

// The straight runs of `map`'s ridges, each at least kMinWallPiece long
// with kMinRidgeDensity of its cells on the ridge (a wall is solid).
std::vector<WallSegment> FindThinStraightRidges(const RidgeMap& map) {
  if (map.ridge().empty()) return {};
  const double piece_cells = kMinWallPiece / map.cell();
  std::vector<cv::Vec4i> runs;
  cv::HoughLinesP(map.ridge(), runs, 1, CV_PI / 180, static_cast<int>(kMinRidgeDensity * piece_cells), piece_cells, 2);
  std::vector<WallSegment> segments;
  for (const cv::Vec4i& r : runs) {
    std::vector<float> heights;
    cv::LineIterator it(map.ridge(), {r[0], r[1]}, {r[2], r[3]});
    for (int n = 0; n < it.count; ++n, ++it)
      if (map.ridge().at<uchar>(it.pos())) heights.push_back(map.height().at<float>(it.pos()));
    if (heights.size() < kMinRidgeDensity * it.count) continue;
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    segments.push_back({map.CentreOf(r[0], r[1]), map.CentreOf(r[2], r[3]), heights[heights.size() / 2]});
  }
  return segments;
}

// |cos| of the angle between two segments.
double AbsCos(const WallSegment& s, const WallSegment& t) {
  return std::abs((s.b - s.a).normalized().dot((t.b - t.a).normalized()));
}

// The ridges on one straight line at one height.
struct WallLine {
  std::vector<WallSegment> pieces;

  // How much of the line its pieces cover [m]: the union of their extents
  // along it (the Hough transform returns overlapping runs of one ridge).
  double Covered() const {
    const Eigen::Vector2d o = pieces.front().a, d = (pieces.front().b - o).normalized();
    std::vector<std::pair<double, double>> spans;
    for (const WallSegment& p : pieces) spans.push_back(std::minmax((p.a - o).dot(d), (p.b - o).dot(d)));
    std::sort(spans.begin(), spans.end());
    double covered = 0.0, begin = spans.front().first, end = spans.front().second;
    for (const auto& [b, e] : spans) {
      if (b > end) {
        covered += end - begin;
        begin = b;
      }
      end = std::max(end, e);
    }
    return covered + end - begin;
  }
};

// `ridges` grouped by the line they lie on (directions within 3 degrees,
// each piece's midpoint within max_wall_thickness / 2 of the first piece's
// line, its height within depth_jump of the first's: a wall's top is
// level); only the lines whose pieces cover min_wall_length.
std::vector<WallLine> WallLines(const std::vector<WallSegment>& ridges, const ContainerConfig& config) {
  const double cos3 = std::cos(3 * M_PI / 180);
  std::vector<WallLine> lines;
  for (const WallSegment& r : ridges) {
    const Eigen::Vector2d mid = (r.a + r.b) / 2;
    WallLine* on = nullptr;
    for (WallLine& l : lines) {
      const WallSegment& f = l.pieces.front();
      const Eigen::Vector2d d = (f.b - f.a).normalized();
      const Eigen::Vector2d offset = mid - f.a;
      if (AbsCos(r, f) >= cos3 && std::abs(offset.x() * d.y() - offset.y() * d.x()) <= config.max_wall_thickness / 2 &&
          std::abs(r.height - f.height) <= config.depth_jump) {
        on = &l;
        break;
      }
    }
    if (on == nullptr) on = &lines.emplace_back();
    on->pieces.push_back(r);
  }
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [&](const WallLine& l) { return l.Covered() < config.min_wall_length; }),
              lines.end());
  return lines;
}

// The walls of a bin among `ridges`: when the pieces of two perpendicular
// lines (+- 10 degrees) at one height (+- depth_jump: a bin's rim is
// level) each cover min_wall_length, those two lines and every such line
// parallel or perpendicular to them at that height; none otherwise.
// (Objects leaning over a wall cut it into pieces, so the two lines need
// not meet where they show.)
std::vector<WallLine> WallsOfACorner(const std::vector<WallSegment>& ridges, const ContainerConfig& config) {
  const double cos80 = std::cos(80 * M_PI / 180), cos10 = std::cos(10 * M_PI / 180);
  const std::vector<WallLine> lines = WallLines(ridges, config);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    for (std::size_t j = i + 1; j < lines.size(); ++j) {
      const WallSegment& first = lines[i].pieces.front();
      const auto level = [&](const WallLine& l) {
        return std::abs(l.pieces.front().height - first.height) <= config.depth_jump;
      };
      if (AbsCos(first, lines[j].pieces.front()) > cos80 || !level(lines[j])) continue;
      std::vector<WallLine> walls;
      for (const WallLine& l : lines) {
        const double c = AbsCos(l.pieces.front(), first);
        if ((c < cos80 || c > cos10) && level(l)) walls.push_back(l);
      }
      return walls;
    }
  }
  return {};
}

// The segments of a bin's `walls` (from WallsOfACorner) whose points are
// container points: every piece, and in each of the two directions the
// outermost lines, the bin's sides, also as one segment across the bin (the
// extent of every piece's end points along it, at its pieces' mean offset),
// so the parts that objects leaning over it hide, and its corners, are wall
// too. The lines between them (dividers, or an object's ridge at the rim's
// height) are only their pieces.
std::vector<WallSegment> WallSegments(const std::vector<WallLine>& walls) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto normal = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()); };
  const WallSegment& first = walls.front().pieces.front();
  const Eigen::Vector2d d0 = (first.b - first.a).normalized();
  const std::array<Eigen::Vector2d, 2> axis = {d0, normal(d0)};  // the bin's two directions
  std::vector<int> along(walls.size());      // each line's axis, as it runs
  std::vector<double> offset(walls.size());  // each line's pieces' mean signed offset from the origin
  std::array<double, 2> low = {kInf, kInf}, high = {-kInf, -kInf};    // the extreme offsets per axis
  std::array<double, 2> begin = {kInf, kInf}, end = {-kInf, -kInf};  // every piece's extent along each axis
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const WallSegment& f = walls[i].pieces.front();
    const Eigen::Vector2d d = (f.b - f.a).normalized();
    const int a = std::abs(d.dot(axis[0])) >= std::abs(d.dot(axis[1])) ? 0 : 1;
    const Eigen::Vector2d n = normal(axis[a]);
    double sum = 0.0;
    for (const WallSegment& p : walls[i].pieces) {
      sum += n.dot((p.a + p.b) / 2);
      for (int k = 0; k < 2; ++k) {
        begin[k] = std::min({begin[k], axis[k].dot(p.a), axis[k].dot(p.b)});
        end[k] = std::max({end[k], axis[k].dot(p.a), axis[k].dot(p.b)});
      }
    }
    along[i] = a;
    offset[i] = sum / walls[i].pieces.size();
    low[a] = std::min(low[a], offset[i]);
    high[a] = std::max(high[a], offset[i]);
  }
  std::vector<WallSegment> segments;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    segments.insert(segments.end(), walls[i].pieces.begin(), walls[i].pieces.end());
    const int a = along[i];
    if (offset[i] != low[a] && offset[i] != high[a]) continue;
    const Eigen::Vector2d n = normal(axis[a]);
    segments.push_back({offset[i] * n + begin[a] * axis[a], offset[i] * n + end[a] * axis[a],
                        walls[i].pieces.front().height});
  }
  return segments;
}

// Distance from `p` to segment `s` [m].
double DistanceToSegment(const Eigen::Vector2d& p, const WallSegment& s) {
  const Eigen::Vector2d d = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (s.a + t * d)).norm();
}

// Walls without a floor (containers.h): marks in `remove` the object points
// within max_wall_thickness / 2 of the WallSegments of a bin; true when it
// found one.
bool FindWallsWithoutFloor(const std::vector<std::vector<int>>& surfaces, const std::vector<PlanarPoints>& planar,
                           const RidgeMap& ridges, const ContainerConfig& config, std::vector<char>* remove) {
  const std::vector<WallLine> lines = WallsOfACorner(FindThinStraightRidges(ridges), config);
  if (lines.empty()) return false;
  const std::vector<WallSegment> walls = WallSegments(lines);
  const double reach = config.max_wall_thickness / 2;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    for (std::size_t k = 0; k < planar[s].xy.size(); ++k) {
      const Eigen::Vector2d p(planar[s].xy[k].x, planar[s].xy[k].y);
      for (const WallSegment& w : walls) {
        if (DistanceToSegment(p, w) > reach) continue;
        (*remove)[surfaces[s][k]] = 1;
        break;
      }
    }
  }
  return true;
}

// The container test of candidate floor surface `f` (containers.h). Its
// floor is the part of the surface at the floor's height (its 10th
// percentile height, +- depth_jump): objects seen with their sides joining
// the floor in an inclined view stay out of it. With config.thin_rim only
// rim points on `ridges`' ridges count. On success marks the container's
// pixels in `remove`: the floor, the surface's rim points and the surfaces
// that are walls.
bool FindContainerAt(const std::vector<std::vector<int>>& surfaces, const std::vector<PlanarPoints>& planar,
                     std::size_t f, const RidgeMap& ridges, const ContainerConfig& config,
                     std::vector<char>* remove) {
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
      if (config.thin_rim && !ridges.NearRidge(p)) continue;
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
  const bool need_ridges = config.walls_without_floor || config.thin_rim;  // else an empty map
  const RidgeMap ridges(need_ridges ? planar : std::vector<PlanarPoints>{}, config);
  for (std::size_t f = 0; f < surfaces.size(); ++f) {
    if (static_cast<int>(surfaces[f].size()) < config.min_points || remove[surfaces[f].front()]) continue;
    if (FindContainerAt(surfaces, planar, f, ridges, config, &remove)) ++result.containers;
  }
  if (config.walls_without_floor && FindWallsWithoutFloor(surfaces, planar, ridges, config, &remove) &&
      result.containers == 0)
    ++result.containers;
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
