// PlannerClient's two-phase exchange over memq:// (in process, no network):
// a fake planner thread answers the frames it receives on GADS_DEPTH with
// plans on GADS_PLAN, as gadsd would, and sometimes with decoys (other
// request ids, robots, stages, garbage) or not at all.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "gads/core/check.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/lcm_client/planner_client.h"
#include "gads/status_t.hpp"

namespace gads {
namespace {

using Clock = std::chrono::steady_clock;

DepthImage TestImage(int w = 32, int h = 24) {
  DepthImage image;
  image.intrinsics = CameraIntrinsics{50, 50, w / 2.0, h / 2.0, w, h};
  image.depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(0.6f));
  return image;
}

Pose TestPose() {
  return MakePose({0.1, -0.2, 0.7},
                  Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())));
}

// A plan answering (request_id, robot, stage) with `status`.
plan_t Answer(std::int64_t request_id, const std::string& robot, std::int8_t stage,
              std::int8_t status = plan_t::STATUS_OK) {
  plan_t p{};
  p.request_id = request_id;
  p.robot = robot;
  p.stage = stage;
  p.status = status;
  p.method = "gads";
  p.X_WV = PoseToLcm(TestPose());
  p.X_WT = PoseToLcm(Pose::Identity());
  p.grasp = GraspToLcm(Grasp6{});
  p.num_grasps = 0;
  p.num_directions = 0;
  return p;
}

// Receives frames on GADS_DEPTH (the callback runs inside the client's
// handle calls) and answers them on a thread of its own with what
// `respond` returns: any number of messages, each published on GADS_PLAN
// (plan_t, or raw bytes when `raw` is set).
class FakePlanner {
 public:
  struct Message {
    plan_t plan;
    std::vector<std::uint8_t> raw;  // published instead of `plan` when not empty
    double delay_s = 0;             // waited before publishing
  };
  using Respond = std::function<std::vector<Message>(const depth_frame_t&)>;

  FakePlanner(::lcm::LCM* lcm, Respond respond) : lcm_(lcm), respond_(std::move(respond)) {
    sub_ = lcm_->subscribe("GADS_DEPTH", &FakePlanner::OnFrame, this);
    thread_ = std::thread([this] { Loop(); });
  }
  ~FakePlanner() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    lcm_->unsubscribe(sub_);
  }
  /// Every frame received so far.
  std::vector<depth_frame_t> frames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  /// Waits until every received frame was answered.
  void WaitIdle() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::seconds(10), [&] { return queue_.empty() && !busy_; });
  }

 private:
  void OnFrame(const ::lcm::ReceiveBuffer* rbuf, const std::string&) {
    depth_frame_t f;
    const DecodeResult r = DecodeDepthFrame(rbuf->data, rbuf->data_size, FrameLimits{}, &f);
    if (r.kind != DecodeResult::Kind::kOk) return;
    std::lock_guard<std::mutex> lock(mutex_);
    frames_.push_back(f);
    queue_.push_back(std::move(f));
    cv_.notify_all();
  }
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      depth_frame_t f = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      for (const Message& m : respond_(f)) {
        if (m.delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(m.delay_s));
        if (!m.raw.empty()) {
          lcm_->publish("GADS_PLAN", m.raw.data(), static_cast<unsigned>(m.raw.size()));
        } else {
          lcm_->publish("GADS_PLAN", &m.plan);
        }
      }
      lock.lock();
      busy_ = false;
      cv_.notify_all();
    }
  }

  ::lcm::LCM* lcm_;
  Respond respond_;
  ::lcm::Subscription* sub_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<depth_frame_t> queue_;
  std::vector<depth_frame_t> frames_;
  bool stop_ = false, busy_ = false;
  std::thread thread_;
};

// Answers every frame with OK for its request id, robot and stage.
std::vector<FakePlanner::Message> AnswerEach(const depth_frame_t& f) {
  return {{Answer(f.request_id, f.robot, f.stage), {}, 0}};
}

class PlannerClientMemq : public ::testing::Test {
 protected:
  void SetUp() override {
    lcm_ = std::make_unique<::lcm::LCM>("memq://");
    ASSERT_TRUE(lcm_->good());
    options_.robot = "arm1";
    options_.camera = "wrist";
    options_.encoding.encoding = depth_frame_t::ENCODING_FLOAT32;
  }
  std::unique_ptr<::lcm::LCM> lcm_;
  PlannerClientOptions options_;
  DepthImage image_ = TestImage();
};

TEST_F(PlannerClientMemq, TwoPhaseExchangePairsTheStagesByRequestId) {
  FakePlanner planner(lcm_.get(), AnswerEach);
  PlannerClient client(lcm_.get(), options_);
  EXPECT_EQ(client.depth_channel(), "GADS_DEPTH");
  EXPECT_EQ(client.plan_channel(), "GADS_PLAN");
  const Pose X_WC = TestPose();
  PlanOptions overrides;
  overrides.method = Method::kTopDown;
  overrides.k = 3;
  overrides.seed = 0xfedcba9876543210ull;

  const std::optional<PlanReply> first = client.PlanOverview(image_, &X_WC, 42, overrides, 10.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->plan.request_id, 42);
  EXPECT_EQ(first->plan.stage, depth_frame_t::STAGE_OVERVIEW);
  EXPECT_EQ(first->plan.robot, "arm1");
  EXPECT_GE(first->round_trip_ms, 0.0);
  EXPECT_TRUE(AcceptsSecondSight(first->plan));
  EXPECT_EQ(client.num_pending(), 0u);

  // The camera moved to X_WV; the second sight repeats the request id.
  const Pose X_WV = LcmToPose(first->plan.X_WV, "X_WV");
  const std::optional<PlanReply> second =
      client.PlanSecondSight(image_, nullptr, 42, overrides, 10.0);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->plan.request_id, 42);
  EXPECT_EQ(second->plan.stage, depth_frame_t::STAGE_SECOND_SIGHT);
  EXPECT_FALSE(AcceptsSecondSight(second->plan));

  // What the planner received: two frames of one request, overrides and
  // the camera pose as given.
  const std::vector<depth_frame_t> frames = planner.frames();
  ASSERT_EQ(frames.size(), 2u);
  for (const depth_frame_t& f : frames) {
    EXPECT_EQ(f.request_id, 42);
    EXPECT_EQ(f.robot, "arm1");
    EXPECT_EQ(f.camera, "wrist");
    EXPECT_EQ(f.encoding, depth_frame_t::ENCODING_FLOAT32);
    EXPECT_EQ(f.method, "top-down");
    EXPECT_EQ(f.k, 3);
    EXPECT_TRUE(f.seed_set);
    EXPECT_EQ(SeedFromLcm(f.seed), 0xfedcba9876543210ull);
    EXPECT_EQ(f.width, image_.intrinsics.width);
  }
  EXPECT_EQ(frames[0].stage, depth_frame_t::STAGE_OVERVIEW);
  ASSERT_TRUE(frames[0].pose_known);
  EXPECT_TRUE(LcmToPose(frames[0].X_WC, "X_WC").isApprox(X_WC, 1e-12));
  EXPECT_EQ(frames[1].stage, depth_frame_t::STAGE_SECOND_SIGHT);
  EXPECT_FALSE(frames[1].pose_known);  // "at X_WV"
  EXPECT_TRUE(X_WV.isApprox(TestPose(), 1e-9));
}

TEST_F(PlannerClientMemq, DefaultOverridesLeaveTheDaemonsConfiguration) {
  const depth_frame_t f = MakeClientFrame(options_, image_, nullptr, 7,
                                          depth_frame_t::STAGE_OVERVIEW);
  EXPECT_EQ(f.method, "");
  EXPECT_EQ(f.k, 0);
  EXPECT_FALSE(f.seed_set);
  EXPECT_FALSE(f.pose_known);
  EXPECT_EQ(f.request_id, 7);
  EXPECT_EQ(f.robot, "arm1");
  EXPECT_EQ(f.camera, "wrist");
}

TEST_F(PlannerClientMemq, OnlyTheMatchingAnswerIsTaken) {
  // Before the real answer: another request id, another robot, the other
  // stage, a message that is not a plan, a truncated plan.
  FakePlanner planner(lcm_.get(), [](const depth_frame_t& f) {
    std::vector<FakePlanner::Message> m;
    m.push_back({Answer(f.request_id + 1, f.robot, f.stage), {}, 0});
    m.push_back({Answer(f.request_id, "arm2", f.stage), {}, 0});
    m.push_back({Answer(f.request_id, f.robot, depth_frame_t::STAGE_SECOND_SIGHT), {}, 0});
    m.push_back({plan_t{}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0});
    const plan_t good = Answer(f.request_id, f.robot, f.stage, plan_t::STATUS_NO_GRASP);
    std::vector<std::uint8_t> bytes(good.getEncodedSize());
    good.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    bytes.resize(bytes.size() / 2);
    m.push_back({plan_t{}, bytes, 0});
    m.push_back({good, {}, 0});
    m.push_back({Answer(f.request_id, f.robot, f.stage, plan_t::STATUS_DROPPED), {}, 0});  // a duplicate
    return m;
  });
  PlannerClient client(lcm_.get(), options_);
  const std::optional<PlanReply> reply = client.Exchange(
      client.MakeFrame(image_, nullptr, 5, depth_frame_t::STAGE_OVERVIEW), 10.0);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->plan.request_id, 5);
  EXPECT_EQ(reply->plan.robot, "arm1");
  EXPECT_EQ(reply->plan.stage, depth_frame_t::STAGE_OVERVIEW);
  EXPECT_EQ(reply->plan.status, plan_t::STATUS_NO_GRASP);  // the first match
  EXPECT_TRUE(AcceptsSecondSight(reply->plan));
  // The decoys and the duplicate are never returned.
  planner.WaitIdle();
  EXPECT_TRUE(client.Poll(0.1).empty());
  EXPECT_EQ(client.num_pending(), 0u);
}

TEST_F(PlannerClientMemq, NoAnswerTimesOutAndALateAnswerIsIgnored) {
  // Overviews are answered after 0.6 s, second sights never.
  FakePlanner planner(lcm_.get(), [](const depth_frame_t& f) -> std::vector<FakePlanner::Message> {
    if (f.stage == depth_frame_t::STAGE_SECOND_SIGHT) return {};
    return {{Answer(f.request_id, f.robot, f.stage), {}, 0.6}};
  });
  PlannerClient client(lcm_.get(), options_);

  auto t0 = Clock::now();
  std::optional<PlanReply> reply = client.PlanSecondSight(image_, nullptr, 9, {}, 0.2);
  double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_FALSE(reply.has_value());
  EXPECT_GE(waited, 0.2);
  EXPECT_LT(waited, 2.0);
  EXPECT_FALSE(client.IsPending(9, depth_frame_t::STAGE_SECOND_SIGHT));

  t0 = Clock::now();
  reply = client.PlanOverview(image_, nullptr, 10, {}, 0.2);
  waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_FALSE(reply.has_value());
  EXPECT_GE(waited, 0.2);
  EXPECT_EQ(client.num_pending(), 0u);
  // The answer comes after the client gave up: it is not delivered later.
  planner.WaitIdle();
  EXPECT_TRUE(client.Poll(0.2).empty());

  // A longer timeout gets the slow answer.
  reply = client.PlanOverview(image_, nullptr, 11, {}, 10.0);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->plan.request_id, 11);
  EXPECT_GE(reply->round_trip_ms, 500.0);
}

TEST_F(PlannerClientMemq, PipelinedFramesAreAnsweredOutOfOrder) {
  // gads-driver's use: several frames in flight, answers in any order.
  std::mutex mutex;
  std::vector<depth_frame_t> held;
  FakePlanner planner(lcm_.get(), [&](const depth_frame_t& f) {
    std::lock_guard<std::mutex> lock(mutex);
    held.push_back(f);
    std::vector<FakePlanner::Message> m;
    if (held.size() == 3) {  // answer all three, newest first
      for (auto it = held.rbegin(); it != held.rend(); ++it)
        m.push_back({Answer(it->request_id, it->robot, it->stage), {}, 0});
    }
    return m;
  });
  PlannerClient client(lcm_.get(), options_);
  for (std::int64_t id = 1; id <= 3; ++id) {
    client.Send(client.MakeFrame(image_, nullptr, id, depth_frame_t::STAGE_OVERVIEW));
  }
  EXPECT_EQ(client.num_pending(), 3u);
  std::vector<std::int64_t> ids;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (ids.size() < 3 && Clock::now() < deadline) {
    for (const PlanReply& r : client.Poll(0.05)) ids.push_back(r.plan.request_id);
  }
  EXPECT_EQ(ids, (std::vector<std::int64_t>{3, 2, 1}));
  EXPECT_EQ(client.num_pending(), 0u);
}

TEST_F(PlannerClientMemq, ExchangeKeepsOtherAnswersForPoll) {
  // The answer to an earlier Send() arrives while Exchange() waits for its own.
  FakePlanner planner(lcm_.get(), [](const depth_frame_t& f) -> std::vector<FakePlanner::Message> {
    if (f.request_id == 1) return {};
    return {{Answer(1, f.robot, f.stage), {}, 0}, {Answer(f.request_id, f.robot, f.stage), {}, 0}};
  });
  PlannerClient client(lcm_.get(), options_);
  client.Send(client.MakeFrame(image_, nullptr, 1, depth_frame_t::STAGE_OVERVIEW));
  const std::optional<PlanReply> reply = client.Exchange(
      client.MakeFrame(image_, nullptr, 2, depth_frame_t::STAGE_OVERVIEW), 10.0);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->plan.request_id, 2);
  const std::vector<PlanReply> rest = client.Poll(0);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].plan.request_id, 1);
  EXPECT_EQ(client.num_pending(), 0u);
}

TEST_F(PlannerClientMemq, PrefixedChannels) {
  options_.prefix = "ARM1_";
  PlannerClient client(lcm_.get(), options_);
  EXPECT_EQ(client.depth_channel(), "ARM1_GADS_DEPTH");
  EXPECT_EQ(client.plan_channel(), "ARM1_GADS_PLAN");
  // Answer on the prefixed plan channel, as gadsd does.
  std::atomic<int> frames{0};
  struct Echo {
    ::lcm::LCM* lcm;
    std::atomic<int>* frames;
    void On(const ::lcm::ReceiveBuffer*, const std::string&, const depth_frame_t* f) {
      ++*frames;
      const plan_t p = Answer(f->request_id, f->robot, f->stage);
      lcm->publish("ARM1_GADS_PLAN", &p);
    }
  } echo{lcm_.get(), &frames};
  ::lcm::Subscription* sub = lcm_->subscribe("ARM1_GADS_DEPTH", &Echo::On, &echo);
  const std::optional<PlanReply> reply = client.PlanOverview(image_, nullptr, 3, {}, 10.0);
  lcm_->unsubscribe(sub);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->plan.request_id, 3);
  EXPECT_EQ(frames.load(), 1);
}

TEST_F(PlannerClientMemq, BadUseIsInputError) {
  PlannerClient client(lcm_.get(), options_);
  depth_frame_t f = client.MakeFrame(image_, nullptr, 1, depth_frame_t::STAGE_OVERVIEW);
  f.robot = "someone-else";
  EXPECT_THROW(client.Send(f), InputError);
  EXPECT_EQ(client.num_pending(), 0u);
  EXPECT_THROW(client.Exchange(client.MakeFrame(image_, nullptr, 1, 0), 0.0), InputError);
  EXPECT_THROW(client.Poll(-1), InputError);
  DepthImage wrong = image_;
  wrong.intrinsics.width += 1;
  EXPECT_THROW(client.MakeFrame(wrong, nullptr, 1, 0), InputError);
  EXPECT_THROW(PlannerClient(nullptr, options_), InputError);
  PlanOptions targeted;  // a mask of another size is refused, not dropped
  targeted.target_mask = cv::Mat(image_.depth.rows, image_.depth.cols + 1, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(client.MakeFrame(image_, nullptr, 1, 0, targeted), InputError);
  targeted.target_mask = cv::Mat(image_.depth.size(), CV_16UC1, cv::Scalar(255));
  EXPECT_THROW(client.MakeFrame(image_, nullptr, 1, 0, targeted), InputError);
}

// A target mask travels in the frame: row-major, width x height bytes, and
// back into PlanOptions::target_mask on the daemon's side.
TEST_F(PlannerClientMemq, TargetMaskIsSentInTheFrame) {
  PlannerClient client(lcm_.get(), options_);
  PlanOptions targeted;
  cv::Mat target(image_.depth.size(), CV_8UC1, cv::Scalar(0));
  target(cv::Rect(3, 2, 5, 4)).setTo(255);
  targeted.target_mask = target(cv::Rect(0, 0, target.cols, target.rows));
  const depth_frame_t f = client.MakeFrame(image_, nullptr, 1, 0, targeted);
  ASSERT_EQ(f.mask_size, image_.depth.cols * image_.depth.rows);
  EXPECT_EQ(f.mask[2 * image_.depth.cols + 3], 255);
  EXPECT_EQ(f.mask[0], 0);
  const DecodedFrame back = DepthFrameToImage(f, FrameLimits{});
  EXPECT_EQ(cv::countNonZero(back.options.target_mask != target), 0);
  EXPECT_EQ(client.MakeFrame(image_, nullptr, 1, 0).mask_size, 0);  // none: 0
}

// Publishes gadsd-like heartbeats on GADS_STATUS every `period_s` while
// beating, as the daemon instance `start_utime`.
class FakeHeartbeat {
 public:
  FakeHeartbeat(::lcm::LCM* lcm, double period_s) : lcm_(lcm), period_s_(period_s) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~FakeHeartbeat() {
    stop_ = true;
    thread_.join();
  }
  void Beat(std::int64_t start_utime) {
    start_utime_ = start_utime;
    beating_ = true;
  }
  void Silence() { beating_ = false; }

 private:
  void Loop() {
    const auto t0 = Clock::now();
    while (!stop_) {
      if (beating_) {
        status_t s{};
        s.utime = NowUtime();
        s.start_utime = start_utime_;
        s.uptime_s = std::chrono::duration<double>(Clock::now() - t0).count();
        s.queue_depth = 1;
        s.in_flight = 1;
        lcm_->publish("GADS_STATUS", &s);
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(period_s_));
    }
  }
  ::lcm::LCM* lcm_;
  const double period_s_;
  std::atomic<bool> stop_{false}, beating_{false};
  std::atomic<std::int64_t> start_utime_{0};
  std::thread thread_;
};

// Without an answer, the heartbeats tell why: no daemon, a daemon that
// stopped beating (died), one that restarted, one alive but busy.
TEST_F(PlannerClientMemq, ATimeoutSaysWhatTheHeartbeatsShow) {
  PlannerClient client(lcm_.get(), options_);
  std::string why;
  ASSERT_FALSE(client.PlanOverview(image_, nullptr, 1, {}, 0.3, &why));
  EXPECT_NE(why.find("no gadsd heartbeat on GADS_STATUS"), std::string::npos) << why;
  EXPECT_NE(why.find("start gadsd"), std::string::npos) << why;

  FakeHeartbeat heartbeat(lcm_.get(), 0.05);
  heartbeat.Beat(1000);
  // Alive but silent: says so, with the queue it reports.
  ASSERT_FALSE(client.PlanOverview(image_, nullptr, 2, {}, 0.5, &why));
  ASSERT_TRUE(client.last_status().has_value());
  EXPECT_EQ(client.last_status()->start_utime, 1000);
  EXPECT_NE(why.find("gadsd is running"), std::string::npos) << why;
  EXPECT_NE(why.find("queue 1, in flight 1"), std::string::npos) << why;

  // A new instance while the frame waits: restarted, the frame was lost.
  client.Send(client.MakeFrame(image_, nullptr, 3, depth_frame_t::STAGE_OVERVIEW));
  heartbeat.Beat(2000);
  client.Poll(0.5);
  std::vector<Unanswered> lost = client.GiveUp(0);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].request_id, 3);
  EXPECT_NE(lost[0].reason.find("gadsd restarted while the frame was pending"), std::string::npos)
      << lost[0].reason;

  // Heartbeats stop (killed): after three missed periods, and at least 1 s.
  heartbeat.Silence();
  ASSERT_FALSE(client.PlanOverview(image_, nullptr, 4, {}, 1.5, &why));
  EXPECT_NE(why.find("heartbeat on GADS_STATUS stopped"), std::string::npos) << why;
  EXPECT_NE(why.find("died or was killed"), std::string::npos) << why;
  EXPECT_NE(why.find("restart gadsd"), std::string::npos) << why;
}

TEST_F(PlannerClientMemq, GiveUpReturnsOnlyTheFramesOlderThanTheTimeout) {
  FakePlanner planner(lcm_.get(), [](const depth_frame_t&) { return std::vector<FakePlanner::Message>{}; });
  PlannerClient client(lcm_.get(), options_);
  client.Send(client.MakeFrame(image_, nullptr, 1, depth_frame_t::STAGE_OVERVIEW));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  client.Send(client.MakeFrame(image_, nullptr, 2, depth_frame_t::STAGE_OVERVIEW));
  EXPECT_TRUE(client.GiveUp(10).empty());
  const std::vector<Unanswered> old = client.GiveUp(0.2);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].request_id, 1);
  EXPECT_GE(old[0].waited_s, 0.2);
  EXPECT_FALSE(old[0].reason.empty());
  EXPECT_TRUE(client.IsPending(2, depth_frame_t::STAGE_OVERVIEW));
  const std::vector<Unanswered> rest = client.GiveUp(0);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].request_id, 2);
  EXPECT_EQ(client.num_pending(), 0u);
  EXPECT_THROW(client.GiveUp(-1), InputError);
}

}  // namespace
}  // namespace gads
