// SPDX-License-Identifier: BSD-3-Clause
// Built by tests/package/package_test.sh with nothing but
// `c++ pkg_config_check.cc $(pkg-config --cflags --libs gads)`: calls
// gads::core (camera projection, a rendered scene) and gads::json and checks
// the results. Prints "pkg-config ok: ..." (exit 1 otherwise).
#include <cmath>
#include <iostream>

#include "gads/core/synthetic_scene.h"
#include "gads/json/pose_json.h"

int main() {
  const gads::CameraIntrinsics k = gads::DefaultSyntheticIntrinsics();
  const gads::Pose X_WC = gads::StraightDownCamera(0.5);
  // Nothing but the table below a camera 0.5 m above it: every pixel that
  // hits the table is 0.5 m away along the optical axis.
  const cv::Mat depth = gads::RenderSyntheticScene(gads::SyntheticScene{}, k, X_WC).depth;
  const float centre = depth.at<float>(depth.rows / 2, depth.cols / 2);
  const nlohmann::json pose = gads::PoseToJson(X_WC);
  if (std::abs(centre - 0.5f) > 1e-4f || !pose.contains("quaternion_wxyz")) {
    std::cerr << "unexpected: centre depth " << centre << ", pose " << pose.dump() << "\n";
    return 1;
  }
  std::cout << "pkg-config ok: " << depth.cols << "x" << depth.rows << " depth, centre " << centre
            << " m, camera " << pose.dump() << "\n";
  return 0;
}
