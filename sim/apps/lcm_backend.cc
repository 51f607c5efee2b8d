#include "lcm_backend.h"

#include <chrono>
#include <optional>

#include <lcm/lcm-cpp.hpp>

#include "gads/core/check.h"
#include "gads/daemon/lcm_convert.h"

namespace gads::sim {
namespace {

class LcmBackend : public PlannerBackend {
 public:
  explicit LcmBackend(const LcmBackendOptions& o) : options_(o), lcm_(o.url) {
    GADS_THROW_UNLESS(o.timeout_s > 0, "--timeout = " << o.timeout_s << ": must be > 0");
    GADS_THROW_UNLESS(lcm_.good(), "LCM: cannot start on '" << o.url
                                   << "' (udpm:// needs a multicast route; see docs/simulation.md)");
    lcm_.subscribe(o.prefix + kPlanChannel, &LcmBackend::OnPlan, this);
    next_id_ = o.first_request_id;
  }

  PlanResult Plan(const DepthImage& image, const Pose& X_WC, const PlanOptions& opt) override {
    current_id_ = next_id_++;
    return Exchange(image, X_WC, opt, depth_frame_t::STAGE_OVERVIEW);
  }

  PlanResult PlanSecondSight(const DepthImage& image, const Pose& X_WV, const ApproachDirection&,
                             const PlanOptions& opt) override {
    // Same request id as the overview: the daemon pairs the two phases.
    return Exchange(image, X_WV, opt, depth_frame_t::STAGE_SECOND_SIGHT);
  }

 private:
  PlanResult Exchange(const DepthImage& image, const Pose& X_WC, const PlanOptions& opt,
                      std::int8_t stage) {
    FrameEncoding enc;
    enc.encoding = depth_frame_t::ENCODING_FLOAT32;  // exact metres
    enc.zlib = true;
    depth_frame_t frame = MakeDepthFrame(image, &X_WC, enc, current_id_, options_.robot, stage);
    frame.camera = "wrist";
    if (opt.method) frame.method = ToString(*opt.method);
    if (opt.k) frame.k = *opt.k;
    if (opt.seed) {
      frame.seed_set = true;
      frame.seed = SeedToLcm(*opt.seed);
    }
    reply_.reset();
    waiting_stage_ = stage;
    GADS_THROW_UNLESS(lcm_.publish(options_.prefix + kDepthChannel, &frame) == 0,
                      "LCM: publish on " << options_.prefix << kDepthChannel << " failed");
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.timeout_s);
    while (!reply_) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      GADS_THROW_UNLESS(left > 0, "no plan from gadsd on " << options_.prefix << kPlanChannel
                                      << " within " << options_.timeout_s << " s (request "
                                      << current_id_ << ", " << StageName(stage)
                                      << "): is gadsd running on the same LCM URL?");
      lcm_.handleTimeout(static_cast<int>(std::min<long long>(left, 1000)));
    }
    const plan_t& msg = *reply_;
    if (!IsPlannerStatus(msg.status)) {
      // dropped / invalid / internal error: an attempt without a grasp.
      PlanResult r;
      r.status = PlanStatus::kNoGrasp;
      r.message = std::string("gadsd: ") + LcmStatusName(msg.status) + ": " + msg.message;
      return r;
    }
    return LcmToPlanResult(msg);
  }

  void OnPlan(const lcm::ReceiveBuffer*, const std::string&, const plan_t* msg) {
    if (msg->request_id != current_id_ || msg->stage != waiting_stage_ ||
        msg->robot != options_.robot)
      return;
    reply_ = *msg;
  }

  LcmBackendOptions options_;
  lcm::LCM lcm_;
  std::int64_t next_id_ = 1, current_id_ = 0;
  std::int8_t waiting_stage_ = 0;
  std::optional<plan_t> reply_;
};

}  // namespace

std::unique_ptr<PlannerBackend> MakeLcmBackend(const LcmBackendOptions& options) {
  return std::make_unique<LcmBackend>(options);
}

}  // namespace gads::sim
