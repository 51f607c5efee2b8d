#pragma once
/// @file
/// Which grasp of a plan gads-driver executes: the plan's grasp when the arm
/// can reach it, else the first reachable of the plan's alternatives across
/// directions (plan_t.alternatives, best first). "Reach" is a documented,
/// replaceable rule: a sphere of `radius` around the arm's base at p_WB that
/// must contain both the grasp X_WG and its pre-grasp pose X_WP
/// (X_WG backed off by `pregrasp_offset` along -z_G). Adapt
/// ReachCheck::Reachable to your arm (inverse kinematics, joint limits,
/// a workspace box) when a sphere is too coarse.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gads/alternative_t.hpp"
#include "gads/core/pose.h"
#include "gads/grasp_t.hpp"

namespace gads::driver {

/// The reach rule of gads-driver (--reach-radius, --reach-base).
struct ReachCheck {
  /// Reach radius around p_WB [m], >= 0; 0: every grasp is reachable.
  double radius = 0.0;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  ///< arm base in world [m]
  double pregrasp_offset = 0.10;  ///< pre-grasp back-off along -z_G [m], >= 0

  /// Checks the fields above (finite, non-negative); names the violated one.
  bool IsValid(std::string* error) const;
  /// True when both X_WG and its pre-grasp pose lie within radius of p_WB
  /// (always true when radius is 0).
  bool Reachable(const Pose& X_WG) const;
};

/// The grasp chosen for execution.
struct GraspChoice {
  grasp_t grasp;         ///< the grasp to execute
  /// 0: the plan's grasp; i >= 1: alternatives[i - 1].
  int alternative = 0;
};

/// The first reachable of `first` and then `alternatives` (in their order);
/// std::nullopt when none is reachable. Throws InputError for a grasp whose
/// X_WG is not a valid pose.
std::optional<GraspChoice> ChooseGrasp(const grasp_t& first,
                                       const std::vector<alternative_t>& alternatives,
                                       const ReachCheck& reach);

}  // namespace gads::driver
