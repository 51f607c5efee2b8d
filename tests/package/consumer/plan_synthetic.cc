// SPDX-License-Identifier: BSD-3-Clause
// Links the installed gads::core, gads::yaml and gads::json: renders a
// synthetic clutter scene, plans on it with the GADS method and checks that
// a grasp comes back (exit 1 otherwise). Prints one line "plan ok ..." and
// the grasp's pose as JSON.
#include <cmath>
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "gads/core/planner.h"
#include "gads/core/synthetic_scene.h"
#include "gads/json/pose_json.h"
#include "gads/yaml/config_yaml.h"

int main() {
  gads::PlannerConfig config;
  config.k = 4;
  config.num_workers = 2;
  // gads::yaml: the config survives a round trip through its YAML form.
  const gads::PlannerConfig reread =
      gads::yaml::PlannerConfigFromNode(YAML::Load(gads::yaml::DumpPlannerConfig(config)), "config");
  if (reread.k != 4 || reread.num_workers != 2) {
    std::cerr << "config YAML round trip changed k or num_workers\n";
    return 1;
  }

  const gads::SyntheticScene scene = gads::MakeClutterScene(5, 0.12, 7);
  const gads::CameraIntrinsics intrinsics = gads::DefaultSyntheticIntrinsics();
  const gads::Pose X_WC = gads::StraightDownCamera(0.65);
  gads::DepthImage image;
  image.depth = gads::RenderSyntheticScene(scene, intrinsics, X_WC).depth;
  image.intrinsics = intrinsics;

  gads::Planner planner(reread);
  const gads::PlanResult result = planner.Plan(image, &X_WC);
  if (result.status != gads::PlanStatus::kOk || !result.grasp) {
    std::cerr << "plan failed: " << gads::ToString(result.status) << " " << result.message << "\n";
    return 1;
  }
  const gads::Grasp6& grasp = *result.grasp;
  // The grasp lies on the table's objects: above the table (z_W = 0), inside
  // the 0.12 m clutter square, with a jaw opening a gripper can have.
  const Eigen::Vector3d p = grasp.X_WG.translation();
  if (!(p.z() > -0.01 && p.z() < 0.3 && std::abs(p.x()) < 0.2 && std::abs(p.y()) < 0.2 &&
        grasp.width > 0.0 && grasp.width < 0.2 && result.directions.size() > 1)) {
    std::cerr << "implausible grasp at " << p.transpose() << " width " << grasp.width << "\n";
    return 1;
  }
  std::cout << "plan ok: " << result.directions.size() << " directions, grasp quality "
            << grasp.quality << ", width " << grasp.width << "\n"
            << gads::PoseToJson(grasp.X_WG).dump() << "\n";
  return 0;
}
