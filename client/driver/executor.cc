#include "executor.h"

#include <iomanip>
#include <iostream>
#include <sstream>

#include <lcm/lcm-cpp.hpp>

#include "gads/grasp_command_t.hpp"
#include "gads/lcm_client/lcm_convert.h"

namespace gads::driver {

void LogExecutor::Execute(const plan_t& plan, const GraspChoice& choice, bool provisional) {
  const grasp_t& grasp = choice.grasp;
  const auto& p = grasp.X_WG.position;
  const auto& q = grasp.X_WG.quaternion_wxyz;
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "execute robot=" << plan.robot
    << " id=" << plan.request_id << " stage=" << StageName(plan.stage)
    << (provisional ? " provisional" : " final") << " alternative=" << choice.alternative
    << " X_WG.position=[" << p[0] << ',' << p[1]
    << ',' << p[2] << "] X_WG.quaternion_wxyz=[" << q[0] << ',' << q[1] << ',' << q[2] << ','
    << q[3] << "] width=" << grasp.width << " quality=" << grasp.quality;
  std::cout << s.str() << std::endl;
}

LcmCommandExecutor::LcmCommandExecutor(::lcm::LCM* lcm, std::string channel,
                                       double pregrasp_offset)
    : lcm_(lcm), channel_(std::move(channel)), pregrasp_offset_(pregrasp_offset) {}

void LcmCommandExecutor::Execute(const plan_t& plan, const GraspChoice& choice, bool provisional) {
  const Pose X_WG = LcmToPose(choice.grasp.X_WG, "grasp.X_WG");
  Pose X_WP = X_WG;
  X_WP.translation() -= pregrasp_offset_ * X_WG.linear().col(2);  // back off along -z_G
  grasp_command_t cmd{};
  cmd.utime = NowUtime();
  cmd.request_id = plan.request_id;
  cmd.robot = plan.robot;
  cmd.X_WG = PoseToLcm(X_WG);
  cmd.X_WP = PoseToLcm(X_WP);
  cmd.width = choice.grasp.width;
  cmd.quality = choice.grasp.quality;
  cmd.provisional = provisional;
  lcm_->publish(channel_, &cmd);
  std::cout << "command robot=" << plan.robot << " id=" << plan.request_id << " on " << channel_
            << (provisional ? " (provisional)" : " (final)") << " alternative=" << choice.alternative
            << std::endl;
}

}  // namespace gads::driver
