// SPDX-License-Identifier: BSD-3-Clause
#include "frame_folder.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>

#include "gads/core/check.h"

namespace gads::driver {
namespace {

namespace fs = std::filesystem;

// Preference of the formats of one frame (lower first).
int FormatRank(const std::string& ext) {
  static const std::vector<std::string> order{"npy", "exr", "tif", "tiff", "png"};
  return static_cast<int>(std::find(order.begin(), order.end(), ext) - order.begin());
}

const std::regex& DepthName() {
  static const std::regex re(R"(depth(?:_(\d+))?\.(npy|png|tif|tiff|exr))");
  return re;
}

}  // namespace

std::vector<std::string> ListDepthFrames(const std::string& dir) {
  GADS_THROW_UNLESS(fs::is_directory(dir), "--folder " << dir << ": not a directory");
  // Frame index (-1: depth.<ext>) -> (format rank, path).
  std::map<long, std::pair<int, fs::path>> frames;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, m, DepthName())) continue;
    const long index = m[1].matched ? std::stol(m[1]) : -1;
    const int rank = FormatRank(m[2]);
    auto it = frames.find(index);
    if (it == frames.end() || rank < it->second.first) frames[index] = {rank, entry.path()};
  }
  GADS_THROW_UNLESS(!frames.empty(), "--folder " << dir
                                                 << ": no depth.<ext> or depth_N.<ext> files "
                                                    "(ext: npy, png, tif, tiff, exr)");
  std::vector<std::string> paths;
  for (const auto& [index, ranked] : frames) paths.push_back(ranked.second.string());
  return paths;
}

std::string FrameIndexOf(const std::string& path) {
  std::smatch m;
  const std::string name = fs::path(path).filename().string();
  if (!std::regex_match(name, m, DepthName()) || !m[1].matched) return "";
  return m[1];
}

}  // namespace gads::driver
