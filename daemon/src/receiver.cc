#include "receiver.h"

#include <exception>
#include <sstream>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include "gads/core/check.h"

namespace gads::gadsd {

Receiver::Receiver(::lcm::LCM* lcm, const DaemonConfig* config, DaemonStats* stats,
                   Publisher* publisher, Scheduler* scheduler, SessionStore* sessions)
    : lcm_(lcm),
      config_(config),
      limits_(config ? config->limits() : FrameLimits{}),
      stats_(stats),
      publisher_(publisher),
      scheduler_(scheduler),
      sessions_(sessions) {
  GADS_INVARIANT(lcm_ != nullptr && config_ != nullptr && stats_ != nullptr &&
                     publisher_ != nullptr && scheduler_ != nullptr && sessions_ != nullptr,
                 "Receiver: every part must be given");
}

void Receiver::Subscribe() {
  // LCM anchors the regex: any prefix followed by the depth channel name.
  subscription_ = lcm_->subscribe(".*" + config_->depth_channel, &Receiver::OnDepth, this);
  GADS_THROW_UNLESS(subscription_ != nullptr,
                    "daemon: subscribing to " << config_->depth_channel << " failed");
}

void Receiver::Unsubscribe() {
  if (subscription_ == nullptr) return;
  lcm_->unsubscribe(subscription_);
  subscription_ = nullptr;
}

void Receiver::HandleBus() {
  if (lcm_->handleTimeout(20) >= 0) return;
  if (!bus_error_logged_) spdlog::error("gadsd: lcm handle failed; retrying");
  bus_error_logged_ = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void Receiver::OnDepth(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  // Nothing may escape into LCM's dispatch: stash and report instead.
  try {
    HandleDepth(rbuf->data, rbuf->data_size, channel);
  } catch (const std::exception& e) {
    stats_->CountUnansweredFailure();
    stats_->Stash(std::string("depth callback: ") + e.what());
  } catch (...) {
    stats_->CountUnansweredFailure();
    stats_->Stash("depth callback: unknown exception");
  }
}

void Receiver::HandleDepth(const void* data, std::int64_t size, const std::string& channel) {
  stats_->CountReceived();
  auto job = std::make_shared<Job>();
  job->received = Clock::now();
  job->prefix = ChannelPrefix(channel, config_->depth_channel).value_or("");
  const DecodeResult decoded = DecodeDepthFrame(data, size, limits_, &job->frame);
  if (decoded.kind != DecodeResult::Kind::kOk) {
    AnswerUndecodable(job, decoded, size, channel);
    return;
  }
  try {
    Admit(job);
  } catch (const std::exception& e) {
    // An InvariantError (a bug) or any other failure: INTERNAL_ERROR.
    stats_->Stash(std::string("frame handling: ") + e.what());
    publisher_->AnswerStatus(*job, plan_t::STATUS_INTERNAL_ERROR, e.what(), Outcome::kFailed);
  }
}

void Receiver::AnswerUndecodable(const JobPtr& job, const DecodeResult& decoded,
                                 std::int64_t size, const std::string& channel) {
  if (decoded.kind == DecodeResult::Kind::kMalformed) stats_->CountDecodeFailure();
  if (!decoded.peek.has_request_id) {
    stats_->CountRejectedDecode();
    WarnUndecodable(decoded, size, channel);
    return;
  }
  // Answer with what could be recovered.
  job->frame = depth_frame_t{};
  job->frame.request_id = decoded.peek.request_id;
  job->frame.utime = decoded.peek.utime;
  job->frame.robot = decoded.peek.has_robot ? decoded.peek.robot : "";
  job->frame.stage = decoded.peek.has_stage ? decoded.peek.stage : 0;
  publisher_->AnswerStatus(
      *job, plan_t::STATUS_INVALID_FRAME, decoded.message,
      decoded.kind == DecodeResult::Kind::kTooLarge ? Outcome::kTooLarge : Outcome::kInvalid);
}

void Receiver::WarnUndecodable(const DecodeResult& decoded, std::int64_t size,
                               const std::string& channel) {
  // Rate-limited: garbage on the bus must not flood the log.
  const auto now = Clock::now();
  if (now - last_decode_warning_ > std::chrono::seconds(1)) {
    spdlog::warn("gadsd: undecodable message on {} ({} bytes): {} ({} more since the last "
                 "warning)", channel, size, decoded.message, suppressed_decode_warnings_);
    last_decode_warning_ = now;
    suppressed_decode_warnings_ = 0;
  } else {
    ++suppressed_decode_warnings_;
  }
}

void Receiver::Admit(const JobPtr& job) {
  job->key = job->prefix + '\x1f' + job->frame.robot;
  const FrameCheck check = CheckDepthFrame(job->frame, limits_);
  if (check.kind != FrameCheck::Kind::kOk) {
    publisher_->AnswerStatus(
        *job, plan_t::STATUS_INVALID_FRAME, check.message,
        check.kind == FrameCheck::Kind::kTooLarge ? Outcome::kTooLarge : Outcome::kInvalid);
    return;
  }
  stats_->NoteRobot(job->key);
  if (!AttachSession(*job)) return;
  scheduler_->Submit(job);
}

bool Receiver::AttachSession(Job& job) {
  if (job.frame.stage != depth_frame_t::STAGE_SECOND_SIGHT) return true;
  job.session = sessions_->Get(SessionStore::Key(job.key, job.frame.request_id), Clock::now());
  if (job.session) return true;
  std::ostringstream message;
  message << "request_id = " << job.frame.request_id << ": no OVERVIEW plan of robot '"
          << job.frame.robot
          << "' with this id is remembered (send the OVERVIEW frame first; the daemon keeps the "
             "last daemon.session_capacity = "
          << config_->session_capacity << " for daemon.session_timeout = "
          << config_->session_timeout << " s after planning or last use)";
  publisher_->AnswerStatus(job, plan_t::STATUS_INVALID_FRAME, message.str(),
                           Outcome::kUnknownRequest);
  return false;
}

}  // namespace gads::gadsd
