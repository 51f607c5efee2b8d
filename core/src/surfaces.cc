#include "gads/core/surfaces.h"

#include <algorithm>
#include <cmath>

#include "gads/core/check.h"

namespace gads {
namespace {

// Union-find over the object pixels, in the scratch's parent array (only
// object pixels' entries are set and read).
int FindRoot(std::vector<int>* parent, int i) {
  std::vector<int>& p = *parent;
  while (p[i] != i) i = p[i] = p[p[i]];
  return i;
}

void JoinSets(std::vector<int>* parent, int a, int b) {
  a = FindRoot(parent, a), b = FindRoot(parent, b);
  if (a != b) (*parent)[std::max(a, b)] = std::min(a, b);
}

}  // namespace

std::vector<std::vector<int>> SplitIntoSurfaces(const std::vector<Eigen::Vector3f>& points, int width,
                                                const std::vector<int>& object_indices, const cv::Mat& mask,
                                                double depth_jump, SurfaceScratch* scratch) {
  GADS_INVARIANT(scratch != nullptr, "SplitIntoSurfaces: null scratch");
  GADS_INVARIANT(mask.type() == CV_8UC1 && mask.isContinuous() &&
                     static_cast<std::size_t>(mask.total()) == points.size() && mask.cols == width,
                 "SplitIntoSurfaces: mask must be CV_8UC1 of the cloud's size");
  std::vector<int>& parent = scratch->parent;
  std::vector<int>& slot = scratch->slot;
  if (parent.size() < points.size()) parent.resize(points.size());
  if (slot.size() < points.size()) slot.resize(points.size());
  for (int i : object_indices) parent[i] = i, slot[i] = -1;
  const uchar* m = mask.ptr<uchar>(0);
  for (int i : object_indices) {
    const int u = i % width;
    for (int j : {i + 1, i + width}) {
      if ((j == i + 1 && u + 1 >= width) || j >= static_cast<int>(points.size()) || m[j] == 0) continue;
      if (std::abs(points[i].z() - points[j].z()) < depth_jump) JoinSets(&parent, i, j);
    }
  }
  std::vector<std::vector<int>> surfaces;
  for (int i : object_indices) {
    const int root = FindRoot(&parent, i);
    if (slot[root] < 0) {
      slot[root] = static_cast<int>(surfaces.size());
      surfaces.emplace_back();
    }
    surfaces[slot[root]].push_back(i);
  }
  return surfaces;
}

}  // namespace gads
