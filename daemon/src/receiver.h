#pragma once
/// @file
/// Receive and validate: the depth channel's LCM callback. It decodes and
/// validates each frame, answers invalid ones at once (INVALID_FRAME with
/// the field named), attaches a second sight's overview session and hands
/// valid frames to the scheduler. Runs on the receive thread and never
/// blocks on planning; nothing escapes into LCM's dispatch. Internal to
/// gads::daemon.

#include <cstdint>
#include <string>

#include "gads/daemon/daemon_config.h"
#include "gads/lcm_client/lcm_convert.h"
#include "job.h"
#include "publisher.h"
#include "scheduler.h"
#include "session_store.h"
#include "stats.h"

namespace lcm {
class LCM;
class ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace gads::gadsd {

/// Receives depth frames on `.*<depth_channel>`.
class Receiver {
 public:
  /// Everything is borrowed (not null; must outlive the receiver):
  /// `lcm` the bus, `config` the daemon settings (channel, limits,
  /// session_capacity), and the parts a frame goes to.
  Receiver(::lcm::LCM* lcm, const DaemonConfig* config, DaemonStats* stats,
           Publisher* publisher, Scheduler* scheduler, SessionStore* sessions);
  /// Unsubscribes.
  ~Receiver() { Unsubscribe(); }
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  /// Subscribes to any prefix + the depth channel (throws InputError when
  /// LCM refuses).
  void Subscribe();
  /// Unsubscribes (idempotent).
  void Unsubscribe();

  /// Dispatches the bus for up to 20 ms (frames arrive in OnDepth); on a
  /// bus error logs once and sleeps 20 ms. Receive thread only.
  void HandleBus();

  /// Handles one depth message (what OnDepth does, without the guard):
  /// answers it or submits it. May throw; OnDepth catches.
  void HandleDepth(const void* data, std::int64_t size, const std::string& channel);

 private:
  void OnDepth(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void AnswerUndecodable(const JobPtr& job, const DecodeResult& decoded, std::int64_t size,
                         const std::string& channel);
  void WarnUndecodable(const DecodeResult& decoded, std::int64_t size, const std::string& channel);
  void Admit(const JobPtr& job);
  bool AttachSession(Job& job);

  ::lcm::LCM* const lcm_;
  const DaemonConfig* const config_;
  const FrameLimits limits_;
  DaemonStats* const stats_;
  Publisher* const publisher_;
  Scheduler* const scheduler_;
  SessionStore* const sessions_;
  ::lcm::Subscription* subscription_ = nullptr;
  bool bus_error_logged_ = false;
  Clock::time_point last_decode_warning_{};  // receive thread only
  std::int64_t suppressed_decode_warnings_ = 0;
};

}  // namespace gads::gadsd
