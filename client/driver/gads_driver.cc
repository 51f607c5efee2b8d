// gads-driver: a robot-side process speaking to gadsd, and the template a
// user adapts to a robot. It publishes depth frames (from a folder of
// recorded images, or replayed from an LCM log) at a given rate, consumes
// the plans, and hands every grasp to a pluggable executor (executor.h):
// `log` prints it, `lcm` publishes a gads.grasp_command_t for a controller.
// Two-phase: after an OVERVIEW plan the CameraMover may capture the second
// sight at X_WV; recorded data cannot, so the provisional grasp is executed.
// Reach (grasp_choice.h): with --reach-radius, a grasp whose pose or
// pre-grasp pose lies farther than the radius from --reach-base is out of
// reach; the driver then executes the plan's first reachable alternative
// across directions and logs which ("fallback ... alternative=i").
// The protocol side (frames in flight, matching answers by request id and
// stage) is gads::lcm_client's PlannerClient, pipelined: Send() + Poll().
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "executor.h"
#include "frame_folder.h"
#include "gads/config/cli_flags.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/depth_frame_t.hpp"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/lcm_client/planner_client.h"
#include "gads/plan_t.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace gads::driver {
namespace {

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted = true; }

/// A source of frames to publish.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Next frame, or std::nullopt at the end.
  virtual std::optional<depth_frame_t> Next() = 0;
  /// Starts over (for --loop).
  virtual void Rewind() = 0;
};

// The depth files of a folder (frame_folder.h: depth_N.<ext> in order of N,
// or the depth.<ext> of `gads synth`), with one intrinsics file and an
// optional camera pose (per frame pose_N.json wins).
class FolderSource : public FrameSource {
 public:
  FolderSource(const std::string& dir, std::string intrinsics, std::string pose,
               FrameEncoding encoding)
      : encoding_(encoding) {
    for (const auto& path : ListDepthFrames(dir)) frames_.push_back(path);
    if (intrinsics.empty()) intrinsics = FindOne(dir, "intrinsics.json", ".intr");
    GADS_THROW_UNLESS(!intrinsics.empty(), "--folder " << dir
                                              << ": no intrinsics.json or *.intr (use --intrinsics)");
    intrinsics_ = intrinsics;
    if (pose.empty()) pose = FindOne(dir, "camera_pose.json", ".tf");
    if (!pose.empty()) X_WC_ = ReadPose(pose);
  }

  std::optional<depth_frame_t> Next() override {
    if (next_ >= frames_.size()) return std::nullopt;
    const fs::path path = frames_[next_++];
    DepthReadOptions read_options;
    read_options.millimetre_fix =
        "gads-driver reads float depth files as metres: write metres (or 16-bit PNGs in mm)";
    const DepthImage image = ReadDepthImage(path.string(), intrinsics_, read_options);
    std::optional<Pose> X_WC = X_WC_;
    const std::string index = FrameIndexOf(path.string());  // depth_N, or depth
    const fs::path pose_file =
        path.parent_path() / (index.empty() ? std::string("pose.json") : "pose_" + index + ".json");
    if (fs::exists(pose_file)) X_WC = ReadPose(pose_file.string());
    depth_frame_t f = MakeDepthFrame(image, X_WC ? &*X_WC : nullptr, encoding_, 0, "");
    f.camera = path.filename().string();
    return f;
  }
  void Rewind() override { next_ = 0; }

 private:
  static std::string FindOne(const std::string& dir, const std::string& name,
                             const std::string& ext) {
    if (fs::exists(fs::path(dir) / name)) return (fs::path(dir) / name).string();
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() == ext) return entry.path().string();
    }
    return "";
  }

  FrameEncoding encoding_;
  std::vector<fs::path> frames_;
  std::string intrinsics_;
  std::optional<Pose> X_WC_;
  size_t next_ = 0;
};

// depth_frame_t events of an LCM log (channels ending in GADS_DEPTH),
// read one at a time.
class LogSource : public FrameSource {
 public:
  explicit LogSource(std::string path) : path_(std::move(path)) { Rewind(); }
  std::optional<depth_frame_t> Next() override {
    while (const ::lcm::LogEvent* event = log_->readNextEvent()) {
      if (!ChannelPrefix(event->channel, kDepthChannel)) continue;
      depth_frame_t f;
      const DecodeResult r = DecodeDepthFrame(event->data, event->datalen, FrameLimits{}, &f);
      if (r.kind != DecodeResult::Kind::kOk) {
        std::cerr << "gads-driver: skipping an undecodable frame in " << path_ << ": "
                  << r.message << "\n";
        continue;
      }
      if (f.stage != depth_frame_t::STAGE_OVERVIEW) continue;  // re-planned from scratch
      return f;
    }
    return std::nullopt;
  }
  void Rewind() override {
    log_ = std::make_unique<::lcm::LogFile>(path_, "r");
    GADS_THROW_UNLESS(log_->good(), "--log " << path_ << ": cannot open the LCM log");
  }

 private:
  std::string path_;
  std::unique_ptr<::lcm::LogFile> log_;
};

struct Options {
  std::string folder, log, intrinsics, camera_pose;
  std::string lcm_url, prefix, robot = "driver";
  std::string executor = "log";
  std::string command_channel = kGraspCommandChannel;
  std::string encoding = "float32";  // lossless, as `gads send` (docs/cli.md)
  bool zlib = false;
  bool loop = false;
  double rate = 1.0;
  int count = 0;
  double timeout = 10.0;
  double pregrasp_offset = 0.10;
  double reach_radius = 0.0;
  std::vector<double> reach_base = {0.0, 0.0, 0.0};
  std::int64_t first_id = 1;
};

// The reach rule of the options; throws InputError naming the flag.
ReachCheck MakeReachCheck(const Options& o) {
  GADS_THROW_UNLESS(o.reach_base.size() == 3,
                    "--reach-base: expected X,Y,Z (3 values), got " << o.reach_base.size());
  ReachCheck reach;
  reach.radius = o.reach_radius;
  reach.p_WB = Eigen::Vector3d(o.reach_base[0], o.reach_base[1], o.reach_base[2]);
  reach.pregrasp_offset = o.pregrasp_offset;
  std::string error;
  GADS_THROW_UNLESS(reach.IsValid(&error), "--reach-radius/--reach-base/--pregrasp-offset: " << error);
  return reach;
}

// What the driver did with the plans, for the summary line.
struct Tally {
  int sent = 0, ok = 0, dropped = 0, other = 0, executed = 0, fallbacks = 0, unreachable = 0;
};

// Executes the first reachable of the plan's grasp and `alternatives`
// (provisional: an OVERVIEW grasp), logging a fallback; counts in `tally`.
void ExecuteReachable(const plan_t& plan, const std::vector<alternative_t>& alternatives,
                      bool provisional, const ReachCheck& reach, GraspExecutor* executor,
                      Tally* tally) {
  const std::optional<GraspChoice> choice = ChooseGrasp(plan.grasp, alternatives, reach);
  if (!choice) {
    std::cout << "unreachable robot=" << plan.robot << " id=" << plan.request_id
              << ": neither the grasp nor its " << alternatives.size()
              << " alternative(s) within --reach-radius " << reach.radius << " m" << std::endl;
    ++tally->unreachable;
    return;
  }
  if (choice->alternative > 0) {
    std::cout << "fallback robot=" << plan.robot << " id=" << plan.request_id
              << " alternative=" << choice->alternative << " of " << alternatives.size()
              << " (the grasp is out of reach)" << std::endl;
    ++tally->fallbacks;
  }
  executor->Execute(plan, *choice, provisional);
  ++tally->executed;
}

int Run(const Options& o) {
  GADS_THROW_UNLESS(o.folder.empty() != o.log.empty(), "give exactly one of --folder and --log");
  GADS_THROW_UNLESS(o.rate > 0 && o.rate <= 1000, "--rate = " << o.rate << ": must be in (0, 1000] Hz");
  GADS_THROW_UNLESS(o.count >= 0, "--count = " << o.count << ": must be >= 0");
  GADS_THROW_UNLESS(o.timeout > 0, "--timeout = " << o.timeout << ": must be > 0");
  GADS_THROW_UNLESS(o.executor == "log" || o.executor == "lcm",
                    "--executor '" << o.executor << "': expected log or lcm");
  GADS_THROW_UNLESS(o.encoding == "uint16" || o.encoding == "float32",
                    "--encoding '" << o.encoding << "': expected uint16 or float32");
  FrameEncoding encoding;
  encoding.encoding = o.encoding == "uint16" ? depth_frame_t::ENCODING_UINT16
                                             : depth_frame_t::ENCODING_FLOAT32;
  encoding.zlib = o.zlib;

  std::unique_ptr<FrameSource> source;
  if (!o.folder.empty()) {
    source = std::make_unique<FolderSource>(o.folder, o.intrinsics, o.camera_pose, encoding);
  } else {
    source = std::make_unique<LogSource>(o.log);
  }

  ::lcm::LCM bus(o.lcm_url);
  GADS_THROW_UNLESS(bus.good(), "--lcm-url '" << o.lcm_url << "': cannot open the LCM bus");
  std::unique_ptr<GraspExecutor> executor;
  if (o.executor == "lcm") {
    executor = std::make_unique<LcmCommandExecutor>(&bus, o.prefix + o.command_channel,
                                                    o.pregrasp_offset);
  } else {
    executor = std::make_unique<LogExecutor>();
  }
  NoCameraMover mover;  // replace with your robot's CameraMover
  const ReachCheck reach = MakeReachCheck(o);

  PlannerClientOptions client_options;
  client_options.prefix = o.prefix;
  client_options.robot = o.robot;
  client_options.encoding = encoding;
  PlannerClient client(&bus, client_options);
  Tally tally;
  int timed_out = 0;  // frames given up on after --timeout
  // Alternatives of the OVERVIEW plans whose second sight is pending (a
  // SECOND_SIGHT answer carries none): the fallbacks of its final grasp.
  std::map<std::int64_t, std::vector<alternative_t>> pending_alternatives;

  auto consume = [&](std::vector<PlanReply> replies) {
    for (const PlanReply& reply : replies) {
      const plan_t& plan = reply.plan;
      std::cout << "plan robot=" << plan.robot << " id=" << plan.request_id
                << " stage=" << StageName(plan.stage) << " status=" << LcmStatusName(plan.status)
                << " round_trip_ms=" << reply.round_trip_ms
                << (plan.message.empty() ? "" : " message=\"" + plan.message + "\"") << std::endl;
      if (plan.status == plan_t::STATUS_OK && plan.has_grasp) {
        if (plan.stage == depth_frame_t::STAGE_OVERVIEW) {
          if (auto frame = mover.MoveAndCapture(LcmToPose(plan.X_WV, "plan.X_WV"))) {
            pending_alternatives[plan.request_id] = plan.alternatives;
            client.Send(client.MakeFrame(frame->image, frame->X_WC ? &*frame->X_WC : nullptr,
                                         plan.request_id, depth_frame_t::STAGE_SECOND_SIGHT));
            continue;  // still pending: wait for the final grasp
          }
          ExecuteReachable(plan, plan.alternatives, /*provisional=*/true, reach, executor.get(), &tally);
        } else {
          const auto it = pending_alternatives.find(plan.request_id);
          const std::vector<alternative_t> alternatives =
              it != pending_alternatives.end() ? it->second : std::vector<alternative_t>{};
          if (it != pending_alternatives.end()) pending_alternatives.erase(it);
          ExecuteReachable(plan, alternatives, /*provisional=*/false, reach, executor.get(), &tally);
        }
        ++tally.ok;
      } else if (plan.status == plan_t::STATUS_DROPPED) {
        ++tally.dropped;
      } else {
        ++tally.other;
      }
    }
  };

  // Frames without an answer after --timeout are given up on (the daemon
  // died, restarted or lost them): said once each, with why, and counted.
  auto give_up = [&](double timeout_s) {
    for (const Unanswered& u : client.GiveUp(timeout_s)) {
      std::cout << "unanswered robot=" << o.robot << " id=" << u.request_id
                << " stage=" << StageName(u.stage) << " after " << u.waited_s << " s: "
                << (g_interrupted ? "the driver was interrupted before the answer came"
                                  : u.reason)
                << std::endl;
      if (u.stage == depth_frame_t::STAGE_SECOND_SIGHT) pending_alternatives.erase(u.request_id);
      ++timed_out;
    }
  };

  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate));
  auto next_send = Clock::now();
  std::int64_t next_id = o.first_id;
  bool exhausted = false;
  while (!g_interrupted && !exhausted && (o.count == 0 || tally.sent < o.count)) {
    std::optional<depth_frame_t> frame = source->Next();
    if (!frame && o.loop) {
      source->Rewind();
      frame = source->Next();
    }
    if (!frame) {
      exhausted = true;
      break;
    }
    // Wait for the send time, serving the bus meanwhile.
    while (Clock::now() < next_send && !g_interrupted) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next_send - Clock::now());
      consume(client.Poll(std::max<long long>(1, left.count()) / 1000.0));
      give_up(o.timeout);
    }
    frame->robot = o.robot;
    frame->request_id = next_id++;
    frame->stage = depth_frame_t::STAGE_OVERVIEW;
    frame->utime = NowUtime();
    client.Send(*frame);
    ++tally.sent;
    next_send += period;
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o.timeout));
  while (client.num_pending() > 0 && Clock::now() < deadline && !g_interrupted) {
    consume(client.Poll(0.05));
    give_up(o.timeout);
  }
  give_up(0);  // what is still pending now stays unanswered
  std::cout << "driver: sent " << tally.sent << ", executed " << tally.executed << " ("
            << executor->name() << " executor), ok " << tally.ok << ", dropped " << tally.dropped
            << ", other " << tally.other << ", unanswered " << timed_out << ", fallbacks "
            << tally.fallbacks << ", unreachable " << tally.unreachable << std::endl;
  return timed_out == 0 ? 0 : 1;
}

}  // namespace
}  // namespace gads::driver

int main(int argc, char** argv) {
  gads::driver::Options o;
  CLI::App app{"gads-driver: publish depth frames to gadsd and execute the grasps it plans"};
  app.add_option("--folder", o.folder,
                 "folder of depth_N.npy/.png/.tif/.exr, or the depth.npy of `gads synth` (+ intrinsics, pose)");
  app.add_option("--log", o.log, "LCM log with depth_frame_t events (e.g. from lcm-logger)");
  app.add_option("--intrinsics", o.intrinsics, "intrinsics file (default: DIR/intrinsics.json or DIR/*.intr)");
  app.add_option("--camera-pose", o.camera_pose, "camera pose X_WC (default: DIR/camera_pose.json or DIR/*.tf)");
  app.add_option("--lcm-url", o.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL or udpm)");
  app.add_option("--channel-prefix", o.prefix, "channel prefix of this robot (e.g. ARM1_)");
  gads::cli::AddDeprecatedOption(&app, "--prefix", "--channel-prefix", &o.prefix);
  app.add_option("--robot", o.robot, "robot name in the frames")->capture_default_str();
  app.add_option("--rate", o.rate, "frames per second")->capture_default_str();
  app.add_option("--count", o.count, "frames to send (0: each frame once, or forever with --loop)");
  app.add_flag("--loop", o.loop, "start over at the end of the source");
  app.add_option("--executor", o.executor, "log or lcm")->capture_default_str();
  app.add_option("--command-channel", o.command_channel, "lcm executor: channel after the prefix")
      ->capture_default_str();
  app.add_option("--pregrasp-offset", o.pregrasp_offset, "lcm executor: pre-grasp back-off [m]")
      ->capture_default_str();
  app.add_option("--reach-radius", o.reach_radius,
                 "arm reach [m] around --reach-base: a grasp (or its pre-grasp pose) farther away "
                 "is skipped for the plan's next alternative direction (0: no limit)")
      ->capture_default_str();
  app.add_option("--reach-base", o.reach_base, "arm base position X,Y,Z in world [m]")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  app.add_option("--encoding", o.encoding, "uint16 or float32")->capture_default_str();
  app.add_flag("--zlib", o.zlib, "compress the pixels with zlib");
  app.add_option("--timeout", o.timeout,
                 "seconds to wait for each answer (a frame older is reported unanswered)")
      ->capture_default_str();
  app.add_option("--first-id", o.first_id, "request id of the first frame")->capture_default_str();
  gads::cli::AddVersionFlag(&app, "gads-driver");
  bool verbose = false;
  gads::cli::AddVerboseFlag(&app, &verbose);
  if (const auto exit_code = gads::cli::ParseCommandLine(&app, argc, argv)) return *exit_code;
  try {
    return gads::RunWithExitCodes("gads-driver", [&] { return gads::driver::Run(o); }, verbose);
  } catch (const std::exception& e) {
    std::cerr << "gads-driver: internal error: " << e.what() << "\n";
    return 1;
  }
}
