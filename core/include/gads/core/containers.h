#pragma once
/// @file
/// Containers (bins, trays) among the object points of a frame: their walls
/// and floor are obstacles, never grasp targets (docs/configuration.md,
/// `scene.containers`).
///
/// Thin ridges. Both rules below read the object points' height map in the
/// table plane (x_T, y_T): cells of max_wall_thickness / 8 holding the
/// highest object point over them (0 where there is none). A ridge cell
/// rises at least `depth_jump` above the map's grey-scale opening by a disc
/// wider than `max_wall_thickness` (a white top-hat: what is narrower than
/// the disc, a wall's top, stands out; an object's flat top or its edge
/// does not) and stands at least `min_wall_height` above the table. A wall
/// touching a taller object is no ridge there.
///
/// The floor rule. The object points are split into surfaces: 4-connected
/// pixels whose depths differ by less than `depth_jump` (objects in a bin
/// are cut from its floor by the depth step at their edges, and so are the
/// tops of its walls when the camera cannot see their inner faces). A
/// surface is a container's floor when its floor part (the points at its
/// 10th percentile height, +- depth_jump: in an inclined view the objects'
/// visible sides join them to the floor, but they rise above it), in the
/// table plane:
///   * has a convex hull that covers at least `min_area` (a bin, not a mug or a
///     lying box: the largest ycb-dev face, the cracker box's, is 0.034 m^2),
///   * and a rim surrounds it: object points (its own or other surfaces')
///     within `rim_width` of the hull's boundary, at least
///     `min_wall_height` above the floor's median height and, with
///     `thin_rim`, on a ridge at least 4 cm long or next to one, in at
///     least `min_rim_coverage` of 36 angular sectors around the hull's
///     centre. With thin_rim off (it is on by default) objects standing around a
///     flat top (a lying box, several joined at one height) can make a rim
///     on an open table. With it, a full bin whose visible floor lies well
///     inside its walls is found only by the walls rule (docs/configuration.md).
/// The floor part, its surface's points within rim_width of the floor's
/// boundary (the walls' inner faces, at any height) and every surface with >= 80 %
/// of its points within rim_width of the floor's boundary (the walls) are
/// the container.
///
/// The walls rule (`walls_without_floor`). A bin full to the brim hides its
/// floor, but its walls still show as long, straight, level ridges. Straight
/// runs of ridge cells at least 4 cm long, 80 % of their cells on the ridge
/// (OpenCV's probabilistic Hough transform, which is deterministic), are
/// grouped by line: directions within 3 degrees, within
/// max_wall_thickness / 2 of the line, heights within depth_jump. A line
/// whose runs cover at least `min_wall_length` is a wall (objects leaning
/// over it cut it into pieces). Two walls at one height (+- depth_jump: a
/// bin's rim is level) perpendicular within 10 degrees make a container,
/// with every wall at that height parallel or perpendicular to them: every
/// object point (at any height) within max_wall_thickness / 2 of a wall's
/// runs is a container point, and so is every one within that distance of
/// the bin's sides: the outermost walls of each direction, each spanning
/// the extent of all the bin's runs (from corner to corner, across the parts
/// objects leaning over it hide). A lone straight ridge is not a container.
///
/// Limits: an object that leans on a wall without a depth step to it joins
/// the wall; a tray or large bowl is a container; flat objects filling a
/// bin below its rim by more than min_wall_height can look like its floor;
/// a bin seen with one wall only is found only through an earlier frame
/// (RemoveEarlierContainerPoints).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "gads/core/pose.h"
#include "gads/core/surfaces.h"

namespace gads {

/// Parameters of the container test (SI units).
struct ContainerConfig {
  bool enabled = true;           ///< false: every object point may be a grasp target
  double depth_jump = 0.01;      ///< neighbours this much apart in depth split surfaces [m], > 0
  double min_area = 0.05;        ///< floor's convex hull area in the table plane [m^2], > 0
  double rim_width = 0.02;       ///< band either side of the floor's hull boundary holding the rim [m], > 0
  double min_wall_height = 0.02; ///< rim points rise this far above the floor's median [m], > 0
  double min_rim_coverage = 0.6; ///< fraction of the 36 sectors around the floor with rim points, (0, 1]
  int min_points = 200;          ///< surfaces with fewer points are not tested, >= 1
  bool walls_without_floor = true;  ///< also find a bin by its walls alone (its floor hidden)
  bool thin_rim = true;             ///< only rim points on thin ridges count (walls, not objects around a flat top)
  double max_wall_thickness = 0.02; ///< a wall's width in the table plane at most [m], > 0
  double min_wall_length = 0.10;    ///< a wall's straight run at least [m], > max_wall_thickness

  /// Checks every bound above (gads::Checker); names the violated field.
  bool IsValid(std::string* error) const;
};

/// What FindContainers found.
struct ContainerResult {
  int containers = 0;        ///< surfaces judged containers
  int container_points = 0;  ///< object points they held (now removed)
};

/// Per-pixel work buffers of RemoveContainers, reused from frame to frame
/// (SceneScratch holds one). Only the entries of the frame's object pixels
/// are initialised and read, so a call costs in proportion to the object
/// points, not to the frame. Not thread-safe; holds no result.
struct ContainerScratch {
  SurfaceScratch surfaces;  ///< the split into surfaces (surfaces.h)
  std::vector<char> remove; ///< 1: the pixel belongs to a container
};

/// Finds containers among the object points and removes their points from
/// `object_indices` and `object_mask` (both borrowed, not null; the mask is
/// CV_8UC1 of the cloud's width x height, 255 on object points). `points_C`:
/// the organized cloud (row-major, width x height; borrowed), `X_TC` the
/// camera in the table frame. Does nothing when config.enabled is false.
/// `scratch`: the caller's work buffers (borrowed for the call), or nullptr
/// for buffers of the call's own. `container_indices` (borrowed; nullptr:
/// not wanted) receives the removed pixels' indices, appended.
ContainerResult RemoveContainers(const std::vector<Eigen::Vector3f>& points_C, int width, int height,
                                 const Pose& X_TC, const ContainerConfig& config,
                                 std::vector<int>* object_indices, cv::Mat* object_mask,
                                 ContainerScratch* scratch = nullptr,
                                 std::vector<int>* container_indices = nullptr);

}  // namespace gads
