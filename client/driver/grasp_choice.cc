#include "grasp_choice.h"

#include <cmath>

#include "gads/core/validate.h"
#include "gads/lcm_client/lcm_convert.h"

namespace gads::driver {

bool ReachCheck::IsValid(std::string* error) const {
  Checker c(error);
  c.NonNegative("reach_radius", radius);
  c.Require(p_WB.allFinite(), "reach_base.x", p_WB.x(), "every coordinate must be finite");
  c.NonNegative("pregrasp_offset", pregrasp_offset);
  return c.ok();
}

bool ReachCheck::Reachable(const Pose& X_WG) const {
  if (radius == 0.0) return true;
  const Eigen::Vector3d p_WG = X_WG.translation();
  const Eigen::Vector3d p_WP = p_WG - pregrasp_offset * X_WG.linear().col(2);
  return (p_WG - p_WB).norm() <= radius && (p_WP - p_WB).norm() <= radius;
}

std::optional<GraspChoice> ChooseGrasp(const grasp_t& first,
                                       const std::vector<alternative_t>& alternatives,
                                       const ReachCheck& reach) {
  if (reach.Reachable(LcmToPose(first.X_WG, "plan.grasp.X_WG"))) return GraspChoice{first, 0};
  for (size_t i = 0; i < alternatives.size(); ++i) {
    const grasp_t& g = alternatives[i].grasp;
    if (reach.Reachable(LcmToPose(g.X_WG, "plan.alternatives[" + std::to_string(i) + "].grasp.X_WG"))) {
      return GraspChoice{g, static_cast<int>(i) + 1};
    }
  }
  return std::nullopt;
}

}  // namespace gads::driver
