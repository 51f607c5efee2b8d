#include "planning.h"

#include <exception>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

#include "gads/core/check.h"
#include "gads/core/depth_io.h"

namespace gads::gadsd {

JobPlanner::JobPlanner(const PlannerConfig& config, std::unique_ptr<QualityModel> model,
                       const FrameLimits& limits, SessionStore* sessions)
    : config_(config), limits_(limits), sessions_(sessions) {
  GADS_INVARIANT(sessions_ != nullptr, "JobPlanner: sessions must not be null");
  planner_ = std::make_unique<Planner>(config_, std::move(model));
}

PlanResult JobPlanner::PlanOverview(const Job& job, const DecodedFrame& frame) {
  PlanResult result =
      planner_->Plan(frame.image, frame.X_WC ? &*frame.X_WC : nullptr, frame.options);
  CheckFramePose(job, frame, &result);  // before a session is kept for it
  if (result.status == PlanStatus::kOk || result.status == PlanStatus::kNoGrasp) {
    Session session{result.direction, result.X_WV, frame.options};
    session.options.method = result.method;
    session.options.k = result.k;
    session.options.seed = result.seed;
    // A mask is in the pixels of its own frame: the second sight brings its own.
    session.options.target_mask = cv::Mat();
    // The overview's cloud joins the second sight's collision check
    // (collision.fuse_frames), kept at half resolution (a copy: a quarter of
    // the frame's memory per session).
    session.options.earlier_frames.clear();
    if (config_.collision.enabled && config_.collision.fuse_frames) {
      session.options.earlier_frames.push_back(
          {HalfResolution(frame.image), result.X_WC});
    }
    sessions_->Put(SessionStore::Key(job.key, job.frame.request_id), session, Clock::now());
  }
  return result;
}

PlanResult JobPlanner::PlanSecondSight(const Job& job, const DecodedFrame& frame) {
  GADS_INVARIANT(job.session.has_value(),
                 "second sight of request " << job.frame.request_id << " queued without its session");
  const Session& s = *job.session;
  PlanOptions options = s.options;
  if (frame.options.method) options.method = frame.options.method;
  if (frame.options.k) options.k = frame.options.k;
  if (frame.options.seed) options.seed = frame.options.seed;
  options.target_mask = frame.options.target_mask;  // this frame's own (or none)
  const Pose X_WV = frame.X_WC ? *frame.X_WC : s.X_WV;
  PlanResult result = planner_->PlanSecondSight(frame.image, X_WV, s.direction, options);
  CheckFramePose(job, frame, &result);
  return result;
}

void JobPlanner::CheckFramePose(const Job& job, const DecodedFrame& frame, PlanResult* result) {
  if (!frame.X_WC || result->status == PlanStatus::kNoTable) return;
  const auto& q = job.frame.X_WC.quaternion_wxyz;  // as the sender wrote it
  const std::string warning = CheckCameraPoseAgainstTable(
      *frame.X_WC, frame.X_WC->inverse() * result->X_WT, Eigen::Vector4d(q[0], q[1], q[2], q[3]),
      "frame of '" + job.frame.robot + "'", "X_WC.quaternion_wxyz");
  if (warning.empty()) return;
  spdlog::warn("gadsd: request {}: {}", job.frame.request_id, warning);
  result->message += "; " + warning;
}

plan_t JobPlanner::Plan(Job& job, Outcome* outcome) {
  const auto t0 = Clock::now();
  try {
    const DecodedFrame frame = DepthFrameToImage(job.frame, limits_);
    const double decode_ms = MsSince(t0);
    const PlanResult result = frame.stage == depth_frame_t::STAGE_OVERVIEW
                                  ? PlanOverview(job, frame)
                                  : PlanSecondSight(job, frame);
    plan_t plan = PlanResultToLcm(result);
    plan.timing.queue_ms = MsSince(job.received, t0);
    plan.timing.decode_ms = decode_ms;
    *outcome = result.status == PlanStatus::kOk ? Outcome::kOk : Outcome::kPlannerStatus;
    return plan;
  } catch (const InvariantError& e) {
    *outcome = Outcome::kFailed;
    spdlog::error("gadsd: internal error (a bug) planning request {} of '{}': {}",
                  job.frame.request_id, job.frame.robot, e.what());
    return MakeStatusPlan(config_, plan_t::STATUS_INTERNAL_ERROR,
                          std::string("internal error (a bug): ") + e.what());
  } catch (const InputError& e) {
    *outcome = Outcome::kInvalid;
    return MakeStatusPlan(config_, plan_t::STATUS_INVALID_FRAME, e.what());
  } catch (const std::exception& e) {
    *outcome = Outcome::kFailed;
    spdlog::error("gadsd: planning request {} of '{}' failed: {}", job.frame.request_id,
                  job.frame.robot, e.what());
    return MakeStatusPlan(config_, plan_t::STATUS_INTERNAL_ERROR,
                          std::string("planner: ") + e.what());
  } catch (...) {
    *outcome = Outcome::kFailed;
    return MakeStatusPlan(config_, plan_t::STATUS_INTERNAL_ERROR, "planner: unknown exception");
  }
}

PlanningThreads::PlanningThreads(Scheduler* scheduler, JobPlanner* planner, Publisher* publisher)
    : scheduler_(scheduler), planner_(planner), publisher_(publisher) {
  GADS_INVARIANT(scheduler_ != nullptr && planner_ != nullptr && publisher_ != nullptr,
                 "PlanningThreads: scheduler, planner and publisher must not be null");
}

void PlanningThreads::Start(int count) {
  for (int i = 0; i < count; ++i) threads_.emplace_back([this] { Loop(); });
}

void PlanningThreads::Join() {
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void PlanningThreads::Loop() {
  while (std::optional<JobPtr> job = scheduler_->Take()) {
    PlanAndAnswer(*job);
    scheduler_->Finish(*job);
  }
}

void PlanningThreads::PlanAndAnswer(const JobPtr& job) {
  Outcome outcome = Outcome::kFailed;
  plan_t plan = planner_->Plan(*job, &outcome);
  try {
    if (!publisher_->Answer(*job, std::move(plan), outcome)) {
      spdlog::info("gadsd: plan of request {} finished after it was abandoned",
                   job->frame.request_id);
    }
  } catch (const std::exception& e) {
    spdlog::error("gadsd: answering request {}: {}", job->frame.request_id, e.what());
  }
}

}  // namespace gads::gadsd
