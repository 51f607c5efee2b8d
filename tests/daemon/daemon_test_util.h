#pragma once
/// @file
/// Helpers shared by the daemon tests: small synthetic frames, a fast
/// planner config, and a thread-safe collector of LCM messages.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "gads/core/planner.h"
#include "gads/daemon/daemon_config.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/plan_t.hpp"
#include "gads/status_t.hpp"
#include "test_util.h"

namespace gads::testing {

/// 320 x 240 intrinsics (the default synthetic camera, halved).
inline CameraIntrinsics SmallIntrinsics() {
  return DefaultSyntheticIntrinsics().Scaled(320, 240);
}

/// A few graspable objects on the table.
inline SyntheticScene TestScene() {
  SyntheticScene scene;
  scene.objects.push_back(MakeBox({0.05, 0.03, 0.06}, 0.0, 0.0, 0.3));
  scene.objects.push_back(MakeUprightCylinder(0.04, 0.08, 0.09, 0.04));
  scene.objects.push_back(MakeSphere(0.05, -0.08, -0.05));
  return scene;
}

/// The test scene seen from an oblique camera 0.6 m away.
inline SyntheticFrame TestFrame(const CameraIntrinsics& intrinsics = SmallIntrinsics()) {
  return RenderFrame(TestScene(), LookAtCamera({0.15, -0.25, 0.55}, {0, 0, 0}), intrinsics);
}

/// A planner config that plans a small frame quickly.
inline PlannerConfig FastPlannerConfig() {
  PlannerConfig c;
  c.num_workers = 2;
  c.reprojection.width = 128;
  c.reprojection.height = 128;
  return c;
}

/// Daemon + planner config for in-process tests.
inline GadsdConfig TestConfig() {
  GadsdConfig c;
  c.planner = FastPlannerConfig();
  c.daemon.heartbeat_period = 0.05;
  c.daemon.max_frame_bytes = 4 << 20;
  c.daemon.max_width = 2048;
  c.daemon.max_height = 2048;
  c.daemon.log_level = "warn";
  return c;
}

/// Collects messages of type T from channels matching a regex; callbacks
/// may run on any thread.
template <typename T>
class Collector {
 public:
  Collector(::lcm::LCM* lcm, const std::string& regex) : lcm_(lcm) {
    sub_ = lcm->subscribe(regex, &Collector::On, this);
  }
  ~Collector() { lcm_->unsubscribe(sub_); }

  /// Waits until pred(messages) holds or `timeout_s` passes; returns pred.
  bool WaitFor(const std::function<bool(const std::vector<std::pair<std::string, T>>&)>& pred,
               double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return pred(msgs_); });
  }
  /// Waits for at least n messages.
  bool WaitForCount(size_t n, double timeout_s) {
    return WaitFor([n](const auto& m) { return m.size() >= n; }, timeout_s);
  }
  /// A copy of every message so far (channel, message).
  std::vector<std::pair<std::string, T>> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return msgs_;
  }
  void Clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    msgs_.clear();
  }

 private:
  void On(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel, const T* msg) {
    (void)rbuf;
    std::lock_guard<std::mutex> lock(mutex_);
    msgs_.emplace_back(channel, *msg);
    cv_.notify_all();
  }
  ::lcm::LCM* lcm_;
  ::lcm::Subscription* sub_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::pair<std::string, T>> msgs_;
};

/// Plans whose request_id is `id`.
inline std::vector<plan_t> PlansFor(const std::vector<std::pair<std::string, plan_t>>& all,
                                    std::int64_t id) {
  std::vector<plan_t> out;
  for (const auto& [c, p] : all) {
    if (p.request_id == id) out.push_back(p);
  }
  return out;
}

}  // namespace gads::testing
