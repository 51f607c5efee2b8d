// In-process tests of the daemon over memq:// (one LCM instance shared by
// the daemon and the test client).
#include <array>
#include <atomic>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "daemon_test_util.h"
#include "gads/core/analytic_quality_model.h"
#include "gads/core/check.h"
#include "gads/daemon/daemon.h"

namespace gads {
namespace {

using testing::Collector;
using testing::PlansFor;
using testing::TestConfig;
using testing::TestFrame;
using Clock = std::chrono::steady_clock;

// The analytic model, held up on demand: Evaluate() waits while `hold` is
// set (at most 10 s), so a test can keep a plan in flight.
class HeldModel : public QualityModel {
 public:
  HeldModel(const PlannerConfig& c, std::shared_ptr<std::atomic<bool>> hold)
      : inner_(c.gripper, c.model), hold_(std::move(hold)) {}
  std::string name() const override { return "held-analytic"; }
  const QualityLayout& layout() const override { return inner_.layout(); }
  std::unique_ptr<QualityScratch> MakeScratch() const override { return inner_.MakeScratch(); }
  void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics, QualityScratch* scratch,
                QualityTensor* out, const cv::Mat* centre_mask) const override {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (hold_->load() && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    inner_.Evaluate(depth, intrinsics, scratch, out, centre_mask);
  }

 private:
  AnalyticQualityModel inner_;
  std::shared_ptr<std::atomic<bool>> hold_;
};

// The analytic model, made to fail on demand: Evaluate() throws what
// `fail` says (a bug's InvariantError or an InputError) while it is set.
class FailingModel : public QualityModel {
 public:
  enum class Fail { kNone, kInvariant, kInput };
  FailingModel(const PlannerConfig& c, std::shared_ptr<std::atomic<Fail>> fail)
      : inner_(c.gripper, c.model), fail_(std::move(fail)) {}
  std::string name() const override { return "failing-analytic"; }
  const QualityLayout& layout() const override { return inner_.layout(); }
  std::unique_ptr<QualityScratch> MakeScratch() const override { return inner_.MakeScratch(); }
  void Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics, QualityScratch* scratch,
                QualityTensor* out, const cv::Mat* centre_mask) const override {
    GADS_INVARIANT(fail_->load() != Fail::kInvariant, "injected bug: scratch mismatch");
    GADS_THROW_UNLESS(fail_->load() != Fail::kInput, "injected input error");
    inner_.Evaluate(depth, intrinsics, scratch, out, centre_mask);
  }

 private:
  AnalyticQualityModel inner_;
  std::shared_ptr<std::atomic<Fail>> fail_;
};

long RssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

class DaemonMemq : public ::testing::Test {
 protected:
  void Start(GadsdConfig config = TestConfig(), std::unique_ptr<QualityModel> model = nullptr) {
    config_ = config;
    SetDaemonLogLevel(config.daemon.log_level);  // what gadsd's main() does
    lcm_ = std::make_unique<::lcm::LCM>("memq://");
    ASSERT_TRUE(lcm_->good());
    plans_ = std::make_unique<Collector<plan_t>>(lcm_.get(), ".*GADS_PLAN");
    statuses_ = std::make_unique<Collector<status_t>>(lcm_.get(), "GADS_STATUS");
    daemon_ = std::make_unique<Daemon>(config, lcm_.get(), std::move(model));
    daemon_->Start();
  }
  void TearDown() override {
    daemon_.reset();
    plans_.reset();
    statuses_.reset();
    lcm_.reset();
  }

  depth_frame_t Frame(std::int64_t id, const std::string& robot = "r1",
                      std::int8_t encoding = depth_frame_t::ENCODING_FLOAT32) {
    FrameEncoding e;
    e.encoding = encoding;
    return MakeDepthFrame(frame_.image, &frame_.X_WC, e, id, robot);
  }
  void Publish(const depth_frame_t& f, const std::string& channel = "GADS_DEPTH") {
    ASSERT_EQ(lcm_->publish(channel, &f), 0);
  }
  void PublishBytes(const std::vector<std::uint8_t>& bytes, const std::string& channel = "GADS_DEPTH") {
    ASSERT_EQ(lcm_->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())), 0);
  }
  static std::vector<std::uint8_t> Encode(const depth_frame_t& f) {
    std::vector<std::uint8_t> b(f.getEncodedSize());
    f.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  }
  // The one answer of request `id` (fails when none or several arrive).
  plan_t Answer(std::int64_t id, double timeout_s = 30) {
    EXPECT_TRUE(plans_->WaitFor([id](const auto& m) {
      for (const auto& [c, p] : m) if (p.request_id == id) return true;
      return false;
    }, timeout_s)) << "no answer to request " << id;
    const auto found = PlansFor(plans_->messages(), id);
    EXPECT_EQ(found.size(), 1u) << "request " << id;
    return found.empty() ? plan_t{} : found.front();
  }
  // After Stop() nobody handles the memq bus: deliver what is queued.
  void Pump() {
    while (lcm_->handleTimeout(20) > 0) {
    }
  }
  // Waits until the daemon has received n depth messages and answered or
  // counted all of them.
  void WaitSettled(std::int64_t n) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < deadline) {
      const status_t s = daemon_->Status();
      if (s.frames_received >= n && s.queue_depth == 0 && s.in_flight == 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    FAIL() << "daemon did not settle";
  }

  GadsdConfig config_;
  testing::SyntheticFrame frame_ = TestFrame();
  std::unique_ptr<::lcm::LCM> lcm_;
  std::unique_ptr<Collector<plan_t>> plans_;
  std::unique_ptr<Collector<status_t>> statuses_;
  std::unique_ptr<Daemon> daemon_;
};

TEST_F(DaemonMemq, OverviewAnswerEqualsInProcessPlan) {
  Start();
  const depth_frame_t f = Frame(1);
  Publish(f);
  const plan_t p = Answer(1);
  ASSERT_EQ(p.status, plan_t::STATUS_OK) << p.message;
  EXPECT_EQ(p.robot, "r1");
  EXPECT_EQ(p.stage, depth_frame_t::STAGE_OVERVIEW);
  EXPECT_EQ(p.frame_utime, f.utime);
  EXPECT_EQ(p.daemon_version, DaemonVersion());
  EXPECT_TRUE(p.has_grasp);
  EXPECT_GT(p.num_directions, 0);
  EXPECT_GE(p.timing.daemon_ms, p.timing.plan_ms);
  EXPECT_GT(p.timing.plan_ms, 0);

  const DecodedFrame decoded = DepthFrameToImage(f, config_.daemon.limits());
  const PlanResult local = daemon_->planner().Plan(decoded.image, &frame_.X_WC);
  const PlanResult remote = LcmToPlanResult(p);
  ASSERT_EQ(local.status, PlanStatus::kOk);
  EXPECT_NEAR(remote.direction.theta, local.direction.theta, 1e-12);
  EXPECT_NEAR(remote.direction.phi, local.direction.phi, 1e-12);
  EXPECT_NEAR(remote.direction_quality, local.direction_quality, 1e-12);
  ASSERT_TRUE(remote.grasp && local.grasp);
  EXPECT_LT((remote.grasp->X_WG.translation() - local.grasp->X_WG.translation()).norm(), 1e-9);
  EXPECT_TRUE(remote.grasp->X_WG.linear().isApprox(local.grasp->X_WG.linear(), 1e-9));
  EXPECT_NEAR(remote.grasp->width, local.grasp->width, 1e-12);
  EXPECT_EQ(remote.grasps.size(), local.grasps.size());
  EXPECT_EQ(remote.directions.size(), local.directions.size());
  EXPECT_TRUE(remote.X_WV.isApprox(local.X_WV, 1e-9));
}

// A target mask in the frame (depth_frame_t.mask): every grasp of the
// answer, alternatives included, closes on the masked object, for each of
// the scene's objects in turn.
TEST_F(DaemonMemq, TargetMaskInTheFrameGivesGraspsOnTheMaskedObjectOnly) {
  Start();
  const SyntheticScene scene = testing::TestScene();
  std::int64_t id = 300;
  int grasps = 0;
  for (int object = 0; object < static_cast<int>(scene.objects.size()); ++object) {
    depth_frame_t f = Frame(++id);
    const cv::Mat target = frame_.object_id == object + 1;  // CV_8UC1, 255 on the object
    SetFrameTargetMask(target, &f);
    Publish(f);
    const plan_t p = Answer(id);
    ASSERT_EQ(p.status, plan_t::STATUS_OK) << "object " << object << ": " << p.message;
    const PlanResult r = LcmToPlanResult(p);
    std::vector<Grasp6> all = r.grasps;
    for (const auto& a : r.alternatives) all.push_back(a.grasp);
    for (const Grasp6& g : all) {
      ++grasps;
      EXPECT_EQ(testing::ObjectBetweenJaws(scene, g.X_WG, g.width), object)
          << "target " << object << ": grasp at " << g.X_WG.translation().transpose();
    }
  }
  EXPECT_GE(grasps, 6);
}

TEST_F(DaemonMemq, Uint16ZlibBigEndianFramesArePlanned) {
  Start();
  FrameEncoding e;
  e.encoding = depth_frame_t::ENCODING_UINT16;
  e.zlib = true;
  e.big_endian = true;
  depth_frame_t f = MakeDepthFrame(frame_.image, &frame_.X_WC, e, 7, "r1");
  EXPECT_LT(f.data_size, frame_.image.depth.total() * 2);
  Publish(f);
  const plan_t p = Answer(7);
  EXPECT_EQ(p.status, plan_t::STATUS_OK) << p.message;
  EXPECT_TRUE(p.has_grasp);
}

TEST_F(DaemonMemq, TwoPhaseSecondSightAtTheViewpoint) {
  Start();
  Publish(Frame(42));
  const plan_t overview = Answer(42);
  ASSERT_EQ(overview.status, plan_t::STATUS_OK) << overview.message;
  const Pose X_WV = LcmToPose(overview.X_WV, "X_WV");

  // The robot moves its camera to X_WV and captures the real second view.
  const testing::SyntheticFrame view =
      testing::RenderFrame(testing::TestScene(), X_WV, testing::SmallIntrinsics());
  FrameEncoding e;
  e.encoding = depth_frame_t::ENCODING_FLOAT32;
  plans_->Clear();
  Publish(MakeDepthFrame(view.image, nullptr, e, 42, "r1", depth_frame_t::STAGE_SECOND_SIGHT));
  const plan_t final_plan = Answer(42);
  ASSERT_EQ(final_plan.status, plan_t::STATUS_OK) << final_plan.message;
  EXPECT_EQ(final_plan.stage, depth_frame_t::STAGE_SECOND_SIGHT);
  EXPECT_NEAR(final_plan.direction_theta, overview.direction_theta, 1e-12);
  EXPECT_NEAR(final_plan.direction_phi, overview.direction_phi, 1e-12);
  ASSERT_TRUE(final_plan.has_grasp);
  const Grasp6 g = LcmToGrasp(final_plan.grasp);
  // World-frame grasp, consistent with the second-sight camera at X_WV.
  EXPECT_TRUE((X_WV * g.X_CG).isApprox(g.X_WG, 1e-6));
  EXPECT_GE(testing::ObjectBetweenJaws(testing::TestScene(), g.X_WG, g.width), 0)
      << "final grasp closes on air";

  // The same frame with the camera pose given explicitly plans the same.
  plans_->Clear();
  Publish(MakeDepthFrame(view.image, &X_WV, e, 42, "r1", depth_frame_t::STAGE_SECOND_SIGHT));
  const plan_t again = Answer(42);
  ASSERT_EQ(again.status, plan_t::STATUS_OK);
  const Grasp6 g2 = LcmToGrasp(again.grasp);
  EXPECT_LT((g2.X_WG.translation() - g.X_WG.translation()).norm(), 1e-6);
}

// The camera's quaternion written x,y,z,w into X_WC.quaternion_wxyz (the ROS
// order): the table's normal lies far from +z_W, and the numbers read as
// x,y,z,w would put it there, so the frame is answered invalid with the hint
// (CheckTableUpInWorld, tests/core/scene_test.cc).
TEST_F(DaemonMemq, AQuaternionInRosOrderIsAnsweredInvalidWithTheHint) {
  Start();
  depth_frame_t f = Frame(11);
  const Eigen::Quaterniond q(frame_.X_WC.linear());
  const double xyzw[4] = {q.x(), q.y(), q.z(), q.w()};
  for (int i = 0; i < 4; ++i) f.X_WC.quaternion_wxyz[i] = xyzw[i];
  Publish(f);
  const plan_t p = Answer(11);
  EXPECT_EQ(p.status, plan_t::STATUS_INVALID_FRAME) << p.message;
  EXPECT_NE(p.message.find("camera pose X_WC: the table's normal is"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("quaternion_wxyz looks like x,y,z,w (ROS order): write [w, x, y, z] = ["),
            std::string::npos)
      << p.message;
  EXPECT_EQ(daemon_->Status().rejected_invalid, 1);
  // The rejected overview keeps no session: its second sight is unknown.
  plans_->Clear();
  FrameEncoding e;
  Publish(MakeDepthFrame(frame_.image, nullptr, e, 11, "r1", depth_frame_t::STAGE_SECOND_SIGHT));
  const plan_t second = Answer(11);
  EXPECT_EQ(second.status, plan_t::STATUS_INVALID_FRAME) << second.message;
  EXPECT_EQ(daemon_->Status().rejected_unknown_request, 1);
}

TEST_F(DaemonMemq, SecondSightWithoutOverviewIsRejected) {
  Start();
  FrameEncoding e;
  Publish(MakeDepthFrame(frame_.image, nullptr, e, 5, "r1", depth_frame_t::STAGE_SECOND_SIGHT));
  const plan_t p = Answer(5);
  EXPECT_EQ(p.status, plan_t::STATUS_INVALID_FRAME);
  EXPECT_NE(p.message.find("request_id = 5"), std::string::npos) << p.message;
  EXPECT_EQ(daemon_->Status().rejected_unknown_request, 1);
}

// An overview whose second sight never comes (the robot died between its
// two frames) is forgotten after daemon.session_timeout and counted; a
// used session is not counted; capacity evictions are counted apart.
TEST_F(DaemonMemq, UnusedSessionsExpireAndAreCounted) {
  GadsdConfig config = TestConfig();
  config.daemon.session_timeout = 0.5;
  config.daemon.session_capacity = 2;
  Start(config);
  FrameEncoding e;
  e.encoding = depth_frame_t::ENCODING_FLOAT32;
  // 7: used by its second sight at once; 8 (another robot): never.
  Publish(Frame(7));
  ASSERT_EQ(Answer(7).status, plan_t::STATUS_OK);
  Publish(MakeDepthFrame(frame_.image, &frame_.X_WC, e, 7, "r1", depth_frame_t::STAGE_SECOND_SIGHT));
  Publish(Frame(8, "r2"));
  ASSERT_TRUE(plans_->WaitForCount(3, 30));
  EXPECT_EQ(PlansFor(plans_->messages(), 7).back().status, plan_t::STATUS_OK);
  // Both go after the timeout (the receive thread sweeps); only 8 counts.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (daemon_->Status().sessions_active > 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  status_t s = daemon_->Status();
  EXPECT_EQ(s.sessions_active, 0);
  EXPECT_EQ(s.sessions_expired, 1);
  EXPECT_EQ(s.sessions_evicted, 0);
  // Its second sight, late: rejected, naming the timeout.
  plans_->Clear();
  Publish(MakeDepthFrame(frame_.image, &frame_.X_WC, e, 8, "r2", depth_frame_t::STAGE_SECOND_SIGHT));
  const plan_t late = Answer(8);
  EXPECT_EQ(late.status, plan_t::STATUS_INVALID_FRAME);
  EXPECT_NE(late.message.find("daemon.session_timeout = 0.5 s"), std::string::npos) << late.message;
  EXPECT_EQ(daemon_->Status().rejected_unknown_request, 1);
}

// A timeout far beyond the test, so that only the capacity forgets sessions
// however slow the plans are (sanitizer builds).
TEST_F(DaemonMemq, AFullSessionStoreEvictsTheOldestAndCountsIt) {
  GadsdConfig config = TestConfig();
  config.daemon.session_timeout = 600;
  config.daemon.session_capacity = 2;
  Start(config);
  // Three overviews into a store of two: the oldest, unused, is evicted.
  for (std::int64_t id : {10, 11, 12}) {
    Publish(Frame(id));
    ASSERT_EQ(Answer(id).status, plan_t::STATUS_OK);
  }
  const status_t s = daemon_->Status();
  EXPECT_EQ(s.sessions_evicted, 1);
  EXPECT_EQ(s.sessions_expired, 0);
  EXPECT_EQ(s.sessions_active, 2);
}

TEST_F(DaemonMemq, PerRequestOverrides) {
  Start();
  depth_frame_t f = Frame(3);
  f.method = "top-down";
  f.k = 3;
  f.seed_set = true;
  f.seed = 12345;
  Publish(f);
  const plan_t p = Answer(3);
  ASSERT_EQ(p.status, plan_t::STATUS_OK) << p.message;
  EXPECT_EQ(p.method, "top-down");
  EXPECT_EQ(p.k, 3);
  EXPECT_EQ(p.seed, 12345);
  f = Frame(4);
  f.method = "best";
  Publish(f);
  const plan_t bad = Answer(4);
  EXPECT_EQ(bad.status, plan_t::STATUS_INVALID_FRAME);
  EXPECT_NE(bad.message.find("method"), std::string::npos) << bad.message;
}

TEST_F(DaemonMemq, PrefixedChannelsAreAnsweredOnTheirPrefix) {
  Start();
  Publish(Frame(9, "arm1"), "ARM1_GADS_DEPTH");
  const plan_t p = Answer(9);
  EXPECT_EQ(p.status, plan_t::STATUS_OK) << p.message;
  const auto all = plans_->messages();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].first, "ARM1_GADS_PLAN");
}

TEST_F(DaemonMemq, EveryInvalidFieldIsAnsweredAndNamed) {
  GadsdConfig config = TestConfig();
  config.daemon.max_width = 8192;
  config.daemon.max_height = 8192;
  Start(config);
  struct Case {
    const char* name;
    std::function<void(depth_frame_t*)> mutate;
    const char* expect;  // substring of the message
    bool too_large = false;
  };
  const std::vector<Case> cases = {
      {"stage", [](depth_frame_t* f) { f->stage = 9; }, "stage = 9"},
      {"width0", [](depth_frame_t* f) { f->width = 0; }, "width = 0"},
      {"height-neg", [](depth_frame_t* f) { f->height = -4; }, "height = -4"},
      {"encoding", [](depth_frame_t* f) { f->encoding = 0; }, "encoding = 0"},
      {"scale", [](depth_frame_t* f) {
         f->encoding = depth_frame_t::ENCODING_UINT16;
         f->depth_scale = 0;
         f->data.resize(f->data.size() / 2);
         f->data_size = static_cast<int>(f->data.size());
       }, "depth_scale"},
      {"byte_order", [](depth_frame_t* f) { f->byte_order = 3; }, "byte_order = 3"},
      {"compression", [](depth_frame_t* f) { f->compression = 2; }, "compression = 2"},
      {"size", [](depth_frame_t* f) { f->data.pop_back(); f->data_size--; }, "data_size"},
      {"fx0", [](depth_frame_t* f) { f->fx = 0; }, "fx"},
      {"fy-nan", [](depth_frame_t* f) { f->fy = std::nan(""); }, "fy"},
      {"cx-inf", [](depth_frame_t* f) { f->cx = INFINITY; }, "cx"},
      {"cy-outside", [](depth_frame_t* f) { f->cy = 1e6; }, "cy"},
      {"pose-nan", [](depth_frame_t* f) { f->X_WC.position[1] = std::nan(""); }, "X_WC.position"},
      {"quat", [](depth_frame_t* f) { f->X_WC.quaternion_wxyz[0] = 3; }, "X_WC.quaternion_wxyz"},
      {"robot", [](depth_frame_t* f) { f->robot = "no spaces"; }, "robot"},
      {"camera", [](depth_frame_t* f) { f->camera = "tab\there"; }, "camera"},
      {"k", [](depth_frame_t* f) { f->k = -1; }, "k = -1"},
      {"mask-size", [](depth_frame_t* f) { f->mask.assign(100, 1); f->mask_size = 100; },
       "mask_size = 100: expected 0 (no target mask) or width x height = 320 x 240 = 76800 bytes"},
      {"zlib-corrupt", [](depth_frame_t* f) {
         f->compression = depth_frame_t::COMPRESSION_ZLIB;
         f->data.resize(100);
         f->data_size = 100;
       }, "zlib"},
      {"zlib-short", [](depth_frame_t* f) {
         FrameEncoding e;
         e.encoding = depth_frame_t::ENCODING_FLOAT32;
         e.zlib = true;
         DepthImage small;
         small.depth = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.5));
         small.intrinsics = CameraIntrinsics{50, 50, 5, 5, 10, 10};
         const depth_frame_t z = MakeDepthFrame(small, nullptr, e, 0, "");
         f->compression = depth_frame_t::COMPRESSION_ZLIB;
         f->data = z.data;
         f->data_size = z.data_size;
       }, "inflates to 400 bytes"},
      {"huge", [](depth_frame_t* f) { f->width = 100000; f->height = 100000; }, "width = 100000",
       true},
      {"too-many-bytes", [](depth_frame_t* f) { f->width = 8000; f->height = 8000; },
       "max_frame_bytes", true},
  };
  std::int64_t id = 100;
  int invalid = 0, large = 0;
  for (const auto& c : cases) {
    depth_frame_t f = Frame(++id);
    c.mutate(&f);
    Publish(f);
    const plan_t p = Answer(id);
    EXPECT_EQ(p.status, plan_t::STATUS_INVALID_FRAME) << c.name << ": " << p.message;
    EXPECT_NE(p.message.find(c.expect), std::string::npos) << c.name << ": " << p.message;
    EXPECT_EQ(p.robot, f.robot) << c.name;
    (c.too_large ? large : invalid)++;
  }
  // Still serving.
  Publish(Frame(++id));
  EXPECT_EQ(Answer(id).status, plan_t::STATUS_OK);
  const status_t s = daemon_->Status();
  EXPECT_EQ(s.rejected_invalid, invalid);
  EXPECT_EQ(s.rejected_too_large, large);
  EXPECT_EQ(s.frames_ok, 1);
  EXPECT_EQ(s.frames_received, static_cast<std::int64_t>(cases.size()) + 1);
}

TEST_F(DaemonMemq, GarbageTruncatedAndOversizedPayloads) {
  Start();
  std::mt19937 rng(7);
  // Random bytes: no fingerprint, nothing to answer; counted.
  const int kGarbage = 200;
  for (int i = 0; i < kGarbage; ++i) {
    std::vector<std::uint8_t> bytes(std::uniform_int_distribution<int>(0, 3000)(rng));
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    PublishBytes(bytes);
  }
  // Truncations of a valid frame: answered when the request id survived.
  const std::vector<std::uint8_t> valid = Encode(Frame(500));
  const std::vector<size_t> cuts = {0, 7, 8, 23, 24, 30, 60, 200, valid.size() / 2,
                                    valid.size() - 1};
  int answerable = 0;
  for (size_t cut : cuts) {
    std::vector<std::uint8_t> t(valid.begin(), valid.begin() + cut);
    PublishBytes(t);
    if (cut >= 24) ++answerable;
  }
  // Random corruption after the header of a valid frame.
  std::vector<std::uint8_t> corrupt = valid;
  for (int i = 0; i < 50; ++i) corrupt[40 + rng() % 60] = static_cast<std::uint8_t>(rng());
  // A payload above max_frame_bytes + header slack with a valid head.
  depth_frame_t big = Frame(501);
  big.data.assign(config_.daemon.max_frame_bytes + kFrameHeaderSlack + 10, 0);
  big.data_size = static_cast<int>(big.data.size());
  Publish(big);
  WaitSettled(kGarbage + static_cast<int>(cuts.size()) + 1);

  const auto answers = PlansFor(plans_->messages(), 500);
  EXPECT_EQ(static_cast<int>(answers.size()), answerable);
  for (const auto& p : answers) {
    EXPECT_EQ(p.status, plan_t::STATUS_INVALID_FRAME);
    EXPECT_NE(p.message.find("payload"), std::string::npos) << p.message;
  }
  const plan_t big_answer = Answer(501);
  EXPECT_EQ(big_answer.status, plan_t::STATUS_INVALID_FRAME);
  EXPECT_NE(big_answer.message.find("max_frame_bytes"), std::string::npos) << big_answer.message;

  const status_t s = daemon_->Status();
  EXPECT_EQ(s.rejected_decode, kGarbage + static_cast<int>(cuts.size()) - answerable);
  EXPECT_EQ(s.rejected_invalid, answerable);
  EXPECT_EQ(s.rejected_too_large, 1);
  EXPECT_GE(s.decode_failures, kGarbage + static_cast<int>(cuts.size()) - 1);
  EXPECT_EQ(s.frames_failed, 0);

  // Still serving.
  Publish(Frame(502));
  EXPECT_EQ(Answer(502).status, plan_t::STATUS_OK);
  PublishBytes(corrupt);  // answered or counted, never a crash
  Publish(Frame(503));
  EXPECT_EQ(Answer(503).status, plan_t::STATUS_OK);
}

// Found by tests/fuzz (lcm_frame): a camera name with a NUL byte inside is
// well-formed LCM, and the daemon echoes the name in its answer, but
// lcm-gen's encoder writes a string only up to its first NUL while sizing
// the message by its full length: the answer went out with the name cut,
// and with uninitialised heap bytes at its end, which PlannerClient (gads
// send, gads-driver, gads-sim --lcm-url) rejects for not decoding to its
// size, so the robot timed out. Such a payload is malformed now, answered
// INVALID_FRAME with an answer that decodes exactly.
TEST_F(DaemonMemq, ANameWithANulByteIsAnsweredInvalid) {
  Start();
  // Each answer's datagram size and the bytes plan_t decodes from it.
  struct Raw {
    std::mutex mutex;
    std::vector<std::array<std::int64_t, 3>> answers;  // request_id, size, decoded
    static void On(const ::lcm::ReceiveBuffer* rbuf, const std::string&, Raw* self) {
      plan_t p;
      const int n = p.decode(rbuf->data, 0, rbuf->data_size);
      std::lock_guard<std::mutex> lock(self->mutex);
      self->answers.push_back({p.request_id, rbuf->data_size, n});
    }
  } raw;
  ::lcm::Subscription* sub = lcm_->subscribeFunction("GADS_PLAN", &Raw::On, &raw);

  depth_frame_t f = Frame(600);
  f.camera = "cam_X_1";
  std::vector<std::uint8_t> bytes = Encode(f);
  // fingerprint, utime, request_id (24), robot "r1" (4 + 3), camera length (4).
  const size_t x_at = 24 + 4 + 3 + 4 + 4;
  EXPECT_EQ(bytes[x_at], 'X');
  bytes[x_at] = 0;
  PublishBytes(bytes);
  const plan_t p = Answer(600, 10);
  EXPECT_EQ(p.status, plan_t::STATUS_INVALID_FRAME);
  EXPECT_NE(p.message.find("'camera' contains a NUL byte"), std::string::npos) << p.message;
  EXPECT_EQ(p.robot, "r1");
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  std::vector<std::array<std::int64_t, 3>> answers;
  while (answers.empty() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::lock_guard<std::mutex> lock(raw.mutex);
    answers = raw.answers;
  }
  lcm_->unsubscribe(sub);
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0][0], 600);
  EXPECT_EQ(answers[0][2], answers[0][1]) << "the answer does not decode to its size";
  Publish(Frame(601));
  EXPECT_EQ(Answer(601).status, plan_t::STATUS_OK);
}

TEST_F(DaemonMemq, OverloadTwoRobotsAnswersEveryFrameAndPlansTheNewest) {
  Start();
  const int kPerRobot = 250;  // 500 frames, each robot at 100 Hz
  const depth_frame_t a = Frame(0, "robot_a");
  const depth_frame_t b = Frame(0, "robot_b");
  const long rss_before = RssKb();
  int max_queue = 0;
  auto next = Clock::now();
  for (int i = 0; i < kPerRobot; ++i) {
    depth_frame_t fa = a, fb = b;
    fa.request_id = 1000 + i;
    fb.request_id = 5000 + i;
    Publish(fa);
    Publish(fb);
    max_queue = std::max(max_queue, daemon_->Status().queue_depth);
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
  }
  ASSERT_TRUE(plans_->WaitForCount(2 * kPerRobot, 60)) << plans_->messages().size();
  const auto all = plans_->messages();
  std::map<std::int64_t, int> answers;
  int dropped = 0, planned = 0;
  for (const auto& [c, p] : all) {
    answers[p.request_id]++;
    if (p.status == plan_t::STATUS_DROPPED) {
      ++dropped;
    } else {
      EXPECT_TRUE(IsPlannerStatus(p.status)) << LcmStatusName(p.status) << ": " << p.message;
      ++planned;
    }
  }
  EXPECT_EQ(all.size(), 2u * kPerRobot);
  EXPECT_EQ(answers.size(), 2u * kPerRobot);
  for (const auto& [id, n] : answers) EXPECT_EQ(n, 1) << "request " << id;
  // The newest frame of each robot is planned.
  EXPECT_EQ(PlansFor(all, 1000 + kPerRobot - 1).at(0).status, plan_t::STATUS_OK);
  EXPECT_EQ(PlansFor(all, 5000 + kPerRobot - 1).at(0).status, plan_t::STATUS_OK);
  EXPECT_GT(dropped, 0);
  EXPECT_GT(planned, 1);
  EXPECT_LE(max_queue, 2);  // one pending frame per robot
  const status_t s = daemon_->Status();
  EXPECT_EQ(s.frames_dropped, dropped);
  EXPECT_EQ(s.frames_planned, planned);
  EXPECT_EQ(s.frames_received, 2 * kPerRobot);
  const long growth_mb = (RssKb() - rss_before) / 1024;
  if (!testing::kAddressSanitizer) {
    EXPECT_LT(growth_mb, 200) << "memory grew by " << growth_mb << " MB";
  }
  std::printf("overload: %d planned, %d dropped, max queue %d, RSS growth %ld MB\n", planned,
              dropped, max_queue, growth_mb);
}

TEST_F(DaemonMemq, StopAbandonsAPlanInFlightAndAnswersEverything) {
  auto hold = std::make_shared<std::atomic<bool>>(true);
  GadsdConfig config = TestConfig();
  config.daemon.shutdown_grace = 0.2;
  Start(config, std::make_unique<HeldModel>(config.planner, hold));
  Publish(Frame(1, "a"));
  while (daemon_->Status().in_flight == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  Publish(Frame(2, "b"));  // waits in the mailbox
  while (daemon_->Status().queue_depth == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const auto t0 = Clock::now();
  EXPECT_FALSE(daemon_->Stop());
  const double stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(stop_s, 0.5);
  Pump();
  const plan_t p1 = Answer(1, 1);
  const plan_t p2 = Answer(2, 1);
  EXPECT_EQ(p1.status, plan_t::STATUS_SHUTTING_DOWN);
  EXPECT_NE(p1.message.find("abandoned"), std::string::npos) << p1.message;
  EXPECT_EQ(p2.status, plan_t::STATUS_SHUTTING_DOWN);
  EXPECT_NE(p2.message.find("not planned"), std::string::npos) << p2.message;
  EXPECT_EQ(daemon_->Status().frames_aborted, 2);
  *hold = false;  // the abandoned plan finishes; its result is not sent again
  daemon_.reset();
  Pump();
  EXPECT_EQ(PlansFor(plans_->messages(), 1).size(), 1u);
}

TEST_F(DaemonMemq, StopLetsAQuickPlanFinish) {
  auto hold = std::make_shared<std::atomic<bool>>(true);
  if (testing::kThreadSanitizer) {
    GTEST_SKIP() << "a timing promise (the rest of a plan within shutdown_grace <= 0.9 s): "
                    "ThreadSanitizer slows the plan beyond it; checked by the release and asan runs";
  }
  GadsdConfig config = TestConfig();
  config.daemon.shutdown_grace = 0.9;
  Start(config, std::make_unique<HeldModel>(config.planner, hold));
  Publish(Frame(1));
  while (daemon_->Status().in_flight == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::thread release([hold] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    *hold = false;
  });
  EXPECT_TRUE(daemon_->Stop());
  release.join();
  Pump();
  const plan_t p = Answer(1, 1);
  EXPECT_EQ(p.status, plan_t::STATUS_OK) << p.message;
}

TEST_F(DaemonMemq, TooManyRobotsAreDroppedNotQueued) {
  auto hold = std::make_shared<std::atomic<bool>>(true);
  GadsdConfig config = TestConfig();
  config.daemon.max_robots = 1;
  Start(config, std::make_unique<HeldModel>(config.planner, hold));
  Publish(Frame(1, "a"));
  while (daemon_->Status().in_flight == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  Publish(Frame(2, "b"));
  Publish(Frame(3, "c"));
  const plan_t p3 = Answer(3);
  EXPECT_EQ(p3.status, plan_t::STATUS_DROPPED);
  EXPECT_NE(p3.message.find("max_robots"), std::string::npos) << p3.message;
  *hold = false;
  EXPECT_EQ(Answer(1).status, plan_t::STATUS_OK);
  EXPECT_EQ(Answer(2).status, plan_t::STATUS_OK);
  EXPECT_EQ(daemon_->Status().rejected_too_many_robots, 1);
}

TEST_F(DaemonMemq, AnInvariantErrorWhilePlanningIsAnInternalErrorNotAnInvalidFrame) {
  using Fail = FailingModel::Fail;
  auto fail = std::make_shared<std::atomic<Fail>>(Fail::kInvariant);
  Start(TestConfig(), std::make_unique<FailingModel>(TestConfig().planner, fail));
  Publish(Frame(1));
  const plan_t bug = Answer(1);
  EXPECT_EQ(bug.status, plan_t::STATUS_INTERNAL_ERROR) << bug.message;
  EXPECT_NE(bug.message.find("internal error (a bug)"), std::string::npos) << bug.message;
  EXPECT_NE(bug.message.find("injected bug"), std::string::npos) << bug.message;
  EXPECT_NE(bug.message.find("daemon_memq_test.cc:"), std::string::npos) << bug.message;
  EXPECT_FALSE(bug.has_grasp);
  status_t s = daemon_->Status();
  EXPECT_EQ(s.frames_failed, 1);
  EXPECT_EQ(s.rejected_invalid, 0);
  EXPECT_EQ(s.frames_planned, 0);

  // An InputError from the same call is still the frame's fault.
  *fail = Fail::kInput;
  Publish(Frame(2));
  const plan_t bad = Answer(2);
  EXPECT_EQ(bad.status, plan_t::STATUS_INVALID_FRAME) << bad.message;
  EXPECT_NE(bad.message.find("injected input error"), std::string::npos) << bad.message;
  s = daemon_->Status();
  EXPECT_EQ(s.frames_failed, 1);
  EXPECT_EQ(s.rejected_invalid, 1);

  // Still serving.
  *fail = Fail::kNone;
  Publish(Frame(3));
  EXPECT_EQ(Answer(3).status, plan_t::STATUS_OK);
  EXPECT_EQ(daemon_->Status().frames_ok, 1);
}

TEST_F(DaemonMemq, CallerBugsAreInvariantErrors) {
  EXPECT_THROW(Daemon(TestConfig(), nullptr), InvariantError);
  Start();
  EXPECT_THROW(daemon_->Start(), InvariantError);
  EXPECT_THROW(SetDaemonLogLevel("loud"), InputError);
}

TEST_F(DaemonMemq, HeartbeatReportsCountersAndLatency) {
  Start();
  Publish(Frame(1));
  ASSERT_EQ(Answer(1).status, plan_t::STATUS_OK);
  ASSERT_TRUE(statuses_->WaitFor([](const auto& m) {
    return !m.empty() && m.back().second.frames_ok == 1;
  }, 5));
  const status_t s = statuses_->messages().back().second;
  EXPECT_EQ(s.frames_received, 1);
  EXPECT_EQ(s.frames_planned, 1);
  EXPECT_EQ(s.frames_rejected, 0);
  EXPECT_EQ(s.queue_depth, 0);
  EXPECT_EQ(s.num_robots, 1);
  EXPECT_EQ(s.num_workers, 2);
  EXPECT_EQ(s.planning_threads, 1);
  EXPECT_GT(s.latency_mean_ms, 0);
  EXPECT_GE(s.latency_p95_ms, s.latency_mean_ms - 1e-9);
  EXPECT_EQ(s.config_digest, daemon_->config_digest());
  EXPECT_EQ(s.daemon_version, DaemonVersion());
  EXPECT_GT(s.uptime_s, 0);
  // start_utime: when this instance started, the same in every heartbeat.
  EXPECT_GT(s.start_utime, 0);
  const std::int64_t started = s.utime - static_cast<std::int64_t>(1e6 * s.uptime_s);
  EXPECT_NEAR(static_cast<double>(s.start_utime), static_cast<double>(started), 1e5);
  EXPECT_EQ(statuses_->messages().front().second.start_utime, s.start_utime);
  // Heartbeats keep coming at the configured period (0.05 s).
  const size_t n = statuses_->messages().size();
  EXPECT_TRUE(statuses_->WaitForCount(n + 3, 2));
}

}  // namespace
}  // namespace gads
