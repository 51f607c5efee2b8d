#include "gads/sim/attempt.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "gads/core/check.h"

namespace gads::sim {
namespace {

double NowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Pose Translate(const Pose& X, const Eigen::Vector3d& p_local) {
  Pose out = X;
  out.translation() = X * p_local;
  return out;
}

}  // namespace

PlanResult InProcessBackend::Plan(const DepthImage& image, const Pose& X_WC,
                                  const PlanOptions& options) {
  return planner_->Plan(image, &X_WC, options);
}

PlanResult InProcessBackend::PlanSecondSight(const DepthImage& image, const Pose& X_WV,
                                             const ApproachDirection& direction,
                                             const PlanOptions& options) {
  return planner_->PlanSecondSight(image, X_WV, direction, options);
}

const char* ToString(Outcome o) {
  switch (o) {
    case Outcome::kSuccess: return "success";
    case Outcome::kPlanFailed: return "plan_failed";
    case Outcome::kPregraspCollision: return "pregrasp_collision";
    case Outcome::kNothingHeld: return "nothing_held";
  }
  return "?";
}

Pose TopViewCameraPose(const AttemptConfig& config) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(0, 0, config.view_height);
  X.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return X;
}

DepthImage Capture(World* world, Renderer* renderer, const Pose& X_WC, std::mt19937_64* noise_rng,
                   Pose* X_WC_actual) {
  world->TeleportGripper(world->GripperPoseForCamera(X_WC));
  world->Forward();
  DepthImage image = renderer->RenderDepth();
  if (noise_rng) ApplyDepthNoise(world->config().noise, noise_rng, &image.depth);
  if (X_WC_actual) *X_WC_actual = world->CameraPose(world->wrist_camera());
  return image;
}

namespace {

/// Held/fallen objects to the drop zone, gripper home and open, settle.
void CleanUp(World* world, AttemptRecord* record) {
  const auto& ac = world->config().attempt;
  for (int i : record->held) world->RemoveObject(i);
  world->SetOpening(world->gripper().max_opening);
  world->TeleportGripper(world->GripperPoseForCamera(TopViewCameraPose(ac)));
  world->Forward();
  auto fallen = world->RemoveFallenObjects();
  world->Settle(world->config().scenes.settle_speed, ac.settle_time);
  for (int i : world->RemoveFallenObjects()) fallen.push_back(i);
  record->fallen.insert(record->fallen.end(), fallen.begin(), fallen.end());
  world->Forward();
  record->objects_after = static_cast<int>(world->ObjectsOnTable().size());
}

}  // namespace

void ExecuteGrasp(World* world, const GraspCommand& grasp, AttemptRecord* record) {
  GADS_THROW_UNLESS(world && record, "ExecuteGrasp: world and record must not be null");
  GADS_THROW_UNLESS(IsRigid(grasp.X_WG, 1e-4), "ExecuteGrasp: X_WG is not a rigid transform");
  const auto& ac = world->config().attempt;
  const auto& g = world->gripper();
  const double dt = world->model()->opt.timestep;
  record->grasp = grasp;
  record->objects_before = static_cast<int>(world->ObjectsOnTable().size());
  std::vector<double> z0(world->num_objects());
  for (int i = 0; i < world->num_objects(); ++i) z0[i] = world->ObjectPose(i).translation().z();

  // Pre-grasp: back along the approach axis, fingers open to the width.
  const Pose X_WP = Translate(grasp.X_WG, {0, 0, -ac.pregrasp_distance});
  world->TeleportGripper(X_WP);
  world->SetOpening(std::clamp(grasp.width + ac.opening_margin, g.min_opening, g.max_opening));
  world->Forward();
  if (world->GripperContacts() > 0) {
    record->outcome = Outcome::kPregraspCollision;
    CleanUp(world, record);
    return;
  }
  // Approach along z_G, guarded by the contact force.
  const int approach_steps =
      std::max(1, static_cast<int>(std::ceil(ac.pregrasp_distance / (ac.approach_speed * dt))));
  for (int s = 1; s <= approach_steps; ++s) {
    record->approach_depth = ac.pregrasp_distance * s / static_cast<double>(approach_steps);
    world->CommandGripper(Translate(X_WP, {0, 0, record->approach_depth}));
    world->Step();
    if (world->GripperContactForce() > ac.approach_force) {
      record->approach_blocked = true;
      world->CommandGripper(world->GripperPose());
      break;
    }
  }
  // Close with the force limit, then lift straight up.
  world->CommandOpening(g.min_opening);
  world->StepFor(ac.close_time);
  record->closed_width = world->Opening();
  const Pose X_start = world->CommandedGripperPose();
  const int lift_steps =
      std::max(1, static_cast<int>(std::ceil(1.5 * ac.lift_height / (ac.lift_speed * dt))));
  for (int s = 1; s <= lift_steps; ++s) {
    Pose X = X_start;
    // Smooth start and stop (no velocity step that would shake the object loose).
    const double tau = s / static_cast<double>(lift_steps);
    X.translation().z() += ac.lift_height * tau * tau * (3 - 2 * tau);
    world->CommandGripper(X);
    world->Step();
  }
  world->StepFor(ac.hold_time);
  world->Forward();
  record->lifted_width = world->Opening();
  for (int i = 0; i < world->num_objects(); ++i) {
    if (world->Removed(i)) continue;
    const double rise = world->ObjectPose(i).translation().z() - z0[i];
    if (rise >= ac.success_height && world->TouchesFingers(i)) record->held.push_back(i);
  }
  record->outcome = record->held.empty() ? Outcome::kNothingHeld : Outcome::kSuccess;
  CleanUp(world, record);
}

AttemptRecord RunAttempt(World* world, Renderer* renderer, PlannerBackend* backend,
                         const AttemptOptions& options) {
  GADS_THROW_UNLESS(world && renderer && backend, "RunAttempt: null world, renderer or backend");
  const double t_begin = NowMs();
  double t_plan = 0;
  AttemptRecord rec;
  rec.objects_before = static_cast<int>(world->ObjectsOnTable().size());
  std::mt19937_64 rng(options.noise_seed ^ world->config().noise.seed);
  Pose X_WC;
  const DepthImage image = Capture(world, renderer, TopViewCameraPose(world->config().attempt),
                                   &rng, &X_WC);
  double t0 = NowMs();
  const PlanResult first = backend->Plan(image, X_WC, options.plan);
  t_plan += NowMs() - t0;
  rec.plan_status = ToString(first.status);
  rec.plan_message = first.message;
  rec.selection_ms = first.timing_ms.selection;
  rec.plan_ms = first.timing_ms.total;
  rec.direction = first.direction;
  rec.direction_quality = first.direction_quality;
  if (first.status != PlanStatus::kOk || !first.grasp) {
    rec.outcome = Outcome::kPlanFailed;
    rec.objects_after = rec.objects_before;
    if (options.picture) rec.picture = AttemptPicture(world, renderer, nullptr, &image);
    rec.sim_wall_ms = NowMs() - t_begin - t_plan;
    return rec;
  }
  Grasp6 chosen = *first.grasp;
  if (options.second_sight) {
    Pose X_WV;
    const DepthImage second = Capture(world, renderer, first.X_WV, &rng, &X_WV);
    t0 = NowMs();
    const PlanResult r2 = backend->PlanSecondSight(second, X_WV, first.direction, options.plan);
    t_plan += NowMs() - t0;
    rec.second_status = ToString(r2.status);
    rec.second_ms = r2.timing_ms.total;
    if (r2.status == PlanStatus::kOk && r2.grasp) {
      chosen = *r2.grasp;
      rec.used_second_sight = true;
    }
  }
  rec.grasp_quality = chosen.quality;
  const GraspCommand command{chosen.X_WG, chosen.width};
  if (options.picture) rec.picture = AttemptPicture(world, renderer, &command, &image);
  const int before = rec.objects_before;
  ExecuteGrasp(world, command, &rec);
  rec.objects_before = before;
  rec.sim_wall_ms = NowMs() - t_begin - t_plan;
  return rec;
}

cv::Mat AttemptPicture(World* world, Renderer* renderer, const GraspCommand* grasp,
                       const DepthImage* depth) {
  const int size = world->config().picture_size;
  // Park the real gripper out of the picture while the ghost shows the grasp.
  const Pose X_home = world->GripperPose();
  Pose away = X_home;
  away.translation().z() += 5.0;
  world->TeleportGripper(away);
  if (grasp) world->ShowGhost(&grasp->X_WG, grasp->width);
  world->Forward();
  cv::Mat picture = renderer->RenderColor(world->overview_camera(), size);
  world->ShowGhost(nullptr, 0);
  world->TeleportGripper(X_home);
  world->Forward();
  if (depth && !depth->depth.empty()) {
    cv::Mat d8;
    double lo = 0, hi = 1;
    cv::minMaxLoc(depth->depth, &lo, &hi, nullptr, nullptr, depth->depth > 0);
    depth->depth.convertTo(d8, CV_8U, hi > lo ? -255.0 / (hi - lo) : 0,
                           hi > lo ? 255.0 * hi / (hi - lo) : 0);
    d8.setTo(0, depth->depth <= 0);
    cv::Mat colored;
    cv::applyColorMap(d8, colored, cv::COLORMAP_VIRIDIS);
    const int w = size / 3, h = w * depth->depth.rows / depth->depth.cols;
    cv::Mat inset;
    cv::resize(colored, inset, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
    inset.copyTo(picture(cv::Rect(size - w - 4, 4, w, h)));
    cv::rectangle(picture, cv::Rect(size - w - 5, 3, w + 2, h + 2), cv::Scalar(255, 255, 255));
  }
  return picture;
}

}  // namespace gads::sim
