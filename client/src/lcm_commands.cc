// The LCM clients of the `gads` program: send (a frame to gadsd, print the
// plan; the two-phase exchange is gads::lcm_client's PlannerClient), watch
// (plans and heartbeats as they arrive) and status (the latest heartbeat).
// Protocol: docs/protocol.md.
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "gads/config/cli_flags.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/grasp_command_t.hpp"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/lcm_client/planner_client.h"
#include "gads/plan_t.hpp"
#include "gads/status_t.hpp"
#include "gads/plan_json/plan_json.h"
#include "target_mask.h"

namespace gads::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted = true; }

// Opens the bus or throws InputError naming the URL.
std::unique_ptr<::lcm::LCM> OpenLcm(const std::string& url) {
  auto bus = std::make_unique<::lcm::LCM>(url);
  GADS_THROW_UNLESS(bus->good(), "--lcm-url '" << url
                                               << "': cannot open the LCM bus (udpm:// needs a "
                                                  "multicast route)");
  return bus;
}

// Handles the bus until `done()` or `timeout_s` (<= 0: forever) or Ctrl-C.
// Returns true when done() became true.
template <typename Done>
bool HandleUntil(::lcm::LCM* bus, double timeout_s, Done done) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  while (!done()) {
    if (g_interrupted) return false;
    int wait_ms = 100;
    if (timeout_s > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return done();
      wait_ms = static_cast<int>(std::min<long long>(left.count(), 100));
    }
    if (bus->handleTimeout(std::max(wait_ms, 1)) < 0) {
      if (g_interrupted || errno == EINTR) continue;  // Ctrl-C / SIGTERM, or a stray signal
      throw std::runtime_error("LCM handle failed");
    }
  }
  return true;
}

template <typename T>
bool DecodeAs(const ::lcm::ReceiveBuffer* rbuf, T* msg) {
  if (!HasFingerprint(rbuf, T::getHash())) return false;
  try {
    return msg->decode(rbuf->data, 0, rbuf->data_size) == static_cast<int>(rbuf->data_size);
  } catch (const std::exception&) {
    return false;
  }
}

std::string Stamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  std::ostringstream s;
  s << buf << '.' << std::setw(3) << std::setfill('0') << ms;
  return s.str();
}

// `utime` [us since the epoch] as local "YYYY-MM-DD HH:MM:SS.mmm".
std::string LocalTime(std::int64_t utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1000000);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  std::ostringstream s;
  s << buf << '.' << std::setw(3) << std::setfill('0') << (utime / 1000) % 1000;
  return s.str();
}

// ------------------------------------------------------------------- send

struct SendOptions {
  std::string depth, intrinsics, camera_pose;
  std::string second_sight, second_sight_intrinsics, second_sight_pose;
  std::string lcm_url;
  std::string prefix;
  std::string robot = "gads-send";
  std::string json = "-";
  std::string method;
  std::string mask, roi;  // target (target_mask.h): its pixels go in the OVERVIEW frame
  std::string encoding = "float32";  // lossless: the daemon plans what `gads plan` would
  double depth_scale = 0.001;
  bool zlib = false;
  int k = 0;
  std::optional<std::uint64_t> seed;
  std::optional<std::int64_t> request_id;
  double timeout = 10.0;
};

// Exit code and stderr line of a non-planner status.
int ReportFailure(const plan_t& plan) {
  std::cerr << "gads send: daemon answered " << LcmStatusName(plan.status) << " for request "
            << plan.request_id << " (" << StageName(plan.stage) << "): " << plan.message << "\n";
  return plan.status == plan_t::STATUS_INVALID_FRAME ? kExitBadInput : kExitFailure;
}

nlohmann::ordered_json PlanJson(const PlanReply& reply) {
  const plan_t& plan = reply.plan;
  nlohmann::ordered_json j = PlanResultToJson(LcmToPlanResult(plan), StageName(plan.stage));
  j["daemon"] = {
      {"request_id", plan.request_id},
      {"robot", plan.robot},
      {"version", plan.daemon_version},
      {"round_trip_ms", reply.round_trip_ms},
      {"timing_ms",
       {{"queue", plan.timing.queue_ms},
        {"decode", plan.timing.decode_ms},
        {"daemon", plan.timing.daemon_ms}}},
  };
  ShortenFloats(&j["daemon"]);
  return j;
}

// The overrides of the SECOND_SIGHT frame: the overview's without its
// target mask (a mask is in the pixels of the frame it came with).
PlanOptions SecondSightOverrides(PlanOptions overrides) {
  overrides.target_mask = cv::Mat();
  return overrides;
}

int RunSend(const SendOptions& o) {
  PlannerClientOptions client_options;
  client_options.prefix = o.prefix;
  client_options.robot = o.robot;
  client_options.camera = "gads-send";
  GADS_THROW_UNLESS(o.encoding == "uint16" || o.encoding == "float32",
                    "--encoding '" << o.encoding << "': expected uint16 or float32");
  FrameEncoding& encoding = client_options.encoding;
  encoding.encoding = o.encoding == "uint16" ? depth_frame_t::ENCODING_UINT16
                                             : depth_frame_t::ENCODING_FLOAT32;
  encoding.depth_scale = o.depth_scale;
  encoding.zlib = o.zlib;
  GADS_THROW_UNLESS(o.k >= 0, "--k = " << o.k << ": must be >= 1 (0: the daemon's k)");
  GADS_THROW_UNLESS(o.timeout > 0, "--timeout = " << o.timeout << ": must be > 0 s");
  PlanOptions overrides;
  if (!o.method.empty()) overrides.method = ParseMethod(o.method);  // bad names are bad input here already
  if (o.k > 0) overrides.k = o.k;
  overrides.seed = o.seed;

  DepthReadOptions read_options;
  read_options.millimetre_fix =
      "gads send reads float depth files as metres: write metres (or a 16-bit PNG in mm; gads "
      "plan takes --depth-scale)";
  const DepthImage image = ReadDepthImage(o.depth, o.intrinsics, read_options);
  if (auto target = TargetMaskOf(o.mask, o.roi, image.depth.size())) overrides.target_mask = *target;
  std::optional<Pose> X_WC;
  if (!o.camera_pose.empty()) X_WC = ReadPose(o.camera_pose);
  std::optional<DepthImage> second;
  std::optional<Pose> X_WV_real;
  if (!o.second_sight.empty()) {
    second = ReadDepthImage(o.second_sight,
                            o.second_sight_intrinsics.empty() ? o.intrinsics
                                                              : o.second_sight_intrinsics,
                            read_options);
    if (!o.second_sight_pose.empty()) X_WV_real = ReadPose(o.second_sight_pose);
  } else {
    GADS_THROW_UNLESS(o.second_sight_pose.empty() && o.second_sight_intrinsics.empty(),
                      "--second-sight-pose / --second-sight-intrinsics need --second-sight");
  }

  const std::int64_t request_id = o.request_id ? *o.request_id : NowUtime();
  // Built before the bus is opened: a bad image is bad input, whatever the bus.
  const depth_frame_t overview =
      MakeClientFrame(client_options, image, X_WC ? &*X_WC : nullptr, request_id,
                      depth_frame_t::STAGE_OVERVIEW, overrides);

  auto bus = OpenLcm(o.lcm_url);
  PlannerClient client(bus.get(), client_options);
  std::string why;
  std::optional<PlanReply> first = client.Exchange(overview, o.timeout, &why);
  if (!first) {
    std::cerr << "gads send: no answer on " << client.plan_channel() << " within " << o.timeout
              << " s (--timeout): " << why << "\n";
    return kExitFailure;
  }
  if (!IsPlannerStatus(first->plan.status)) return ReportFailure(first->plan);
  nlohmann::ordered_json out = PlanJson(*first);

  if (second) {
    if (!AcceptsSecondSight(first->plan)) {
      std::cerr << "gads send: overview answered " << LcmStatusName(first->plan.status)
                << ": no second sight sent\n";
      WriteJson(nlohmann::ordered_json{{"overview", out}, {"second_sight", nullptr}}, o.json);
      return kExitOk;
    }
    std::optional<PlanReply> final_plan = client.PlanSecondSight(
        *second, X_WV_real ? &*X_WV_real : nullptr, request_id, SecondSightOverrides(overrides),
        o.timeout, &why);
    if (!final_plan) {
      std::cerr << "gads send: no answer to the second sight within " << o.timeout
                << " s (--timeout): " << why << "\n";
      return kExitFailure;
    }
    if (!IsPlannerStatus(final_plan->plan.status)) return ReportFailure(final_plan->plan);
    out = nlohmann::ordered_json{{"overview", out}, {"second_sight", PlanJson(*final_plan)}};
  }
  WriteJson(out, o.json);
  return kExitOk;
}

// ------------------------------------------------------------------ watch

std::string PlanLine(const std::string& channel, const plan_t& p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3);
  s << Stamp() << ' ' << channel << " robot=" << (p.robot.empty() ? "-" : p.robot)
    << " id=" << p.request_id << " stage=" << StageName(p.stage)
    << " status=" << LcmStatusName(p.status);
  if (IsPlannerStatus(p.status)) {
    s << " method=" << p.method << " theta=" << p.direction_theta << " phi=" << p.direction_phi
      << " dir_quality=" << p.direction_quality;
  }
  if (p.has_grasp) {
    s << " grasp=[" << p.grasp.X_WG.position[0] << ',' << p.grasp.X_WG.position[1] << ','
      << p.grasp.X_WG.position[2] << "] width=" << p.grasp.width
      << " quality=" << p.grasp.quality;
  }
  s << std::setprecision(1) << " daemon_ms=" << p.timing.daemon_ms;
  if (!IsPlannerStatus(p.status) || p.status != plan_t::STATUS_OK) {
    if (!p.message.empty()) s << " message=\"" << p.message << '"';
  }
  return s.str();
}

std::string StatusLine(const std::string& channel, const status_t& st) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  s << Stamp() << ' ' << channel << " start_utime=" << st.start_utime << " up=" << st.uptime_s
    << "s recv=" << st.frames_received
    << " planned=" << st.frames_planned << " ok=" << st.frames_ok
    << " dropped=" << st.frames_dropped << " rejected=" << st.frames_rejected
    << " failed=" << st.frames_failed << " queue=" << st.queue_depth
    << " in_flight=" << st.in_flight << " robots=" << st.num_robots
    << " sessions=" << st.sessions_active << " expired=" << st.sessions_expired
    << " latency_mean_ms=" << st.latency_mean_ms << " p95_ms=" << st.latency_p95_ms
    << " workers=" << st.num_workers << " digest=" << st.config_digest;
  return s.str();
}

std::string CommandLine(const std::string& channel, const grasp_command_t& c) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3);
  s << Stamp() << ' ' << channel << " robot=" << c.robot << " id=" << c.request_id
    << " X_WG=[" << c.X_WG.position[0] << ',' << c.X_WG.position[1] << ',' << c.X_WG.position[2]
    << "] width=" << c.width << " quality=" << c.quality
    << " provisional=" << (c.provisional ? "true" : "false");
  return s.str();
}

struct WatchOptions {
  std::string lcm_url;
  std::vector<std::string> channels{".*" + std::string(kPlanChannel),
                                    ".*" + std::string(kStatusChannel)};
  int count = 0;
  double timeout = 0;
};

int RunWatch(const WatchOptions& o) {
  GADS_THROW_UNLESS(o.count >= 0, "--count = " << o.count << ": must be >= 0");
  GADS_THROW_UNLESS(o.timeout >= 0, "--timeout = " << o.timeout << ": must be >= 0");
  auto bus = OpenLcm(o.lcm_url);
  struct Printer {
    int lines = 0;
    void On(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      plan_t plan;
      status_t status;
      grasp_command_t command;
      std::string line;
      if (DecodeAs(rbuf, &plan)) {
        line = PlanLine(channel, plan);
      } else if (DecodeAs(rbuf, &status)) {
        line = StatusLine(channel, status);
      } else if (DecodeAs(rbuf, &command)) {
        line = CommandLine(channel, command);
      } else {
        line = Stamp() + ' ' + channel + ' ' + std::to_string(rbuf->data_size) +
               " bytes (not a gads plan, status or grasp command)";
      }
      std::cout << line << std::endl;
      ++lines;
    }
  } printer;
  std::vector<::lcm::Subscription*> subs;
  for (const auto& c : o.channels) subs.push_back(bus->subscribe(c, &Printer::On, &printer));
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  const bool reached = HandleUntil(bus.get(), o.timeout,
                                   [&] { return o.count > 0 && printer.lines >= o.count; });
  for (auto* s : subs) bus->unsubscribe(s);
  if (o.count > 0 && !reached && !g_interrupted) {
    std::cerr << "gads watch: " << printer.lines << " of " << o.count << " messages within "
              << o.timeout << " s\n";
    return kExitFailure;
  }
  return kExitOk;
}

// ----------------------------------------------------------------- status

struct StatusOptions {
  std::string lcm_url;
  std::string channel = kStatusChannel;
  double timeout = 3.0;
  std::string json;  // --json [FILE]: empty = text; "-" = stdout
};

int RunStatus(const StatusOptions& o) {
  GADS_THROW_UNLESS(o.timeout > 0, "--timeout = " << o.timeout << ": must be > 0 s");
  auto bus = OpenLcm(o.lcm_url);
  std::optional<status_t> latest;
  struct Handler {
    std::optional<status_t>* latest;
    void On(const ::lcm::ReceiveBuffer* rbuf, const std::string&) {
      status_t s;
      if (DecodeAs(rbuf, &s)) *latest = std::move(s);
    }
  } handler{&latest};
  auto* sub = bus->subscribe(o.channel, &Handler::On, &handler);
  HandleUntil(bus.get(), o.timeout, [&] { return latest.has_value(); });
  bus->unsubscribe(sub);
  if (!latest) {
    std::cerr << "gads status: no heartbeat on " << o.channel << " within " << o.timeout
              << " s (is gadsd running on this LCM URL?)\n";
    return kExitFailure;
  }
  const status_t& s = *latest;
  if (!o.json.empty()) {
    nlohmann::ordered_json j = {  // in this order, floats short (plan_json.h)
        {"daemon_version", s.daemon_version}, {"uptime_s", s.uptime_s},
        {"start_utime", s.start_utime},
        {"frames_received", s.frames_received}, {"frames_planned", s.frames_planned},
        {"frames_ok", s.frames_ok}, {"frames_dropped", s.frames_dropped},
        {"frames_failed", s.frames_failed}, {"frames_aborted", s.frames_aborted},
        {"frames_rejected", s.frames_rejected},
        {"rejected", {{"decode", s.rejected_decode}, {"invalid", s.rejected_invalid},
                      {"too_large", s.rejected_too_large},
                      {"unknown_request", s.rejected_unknown_request},
                      {"too_many_robots", s.rejected_too_many_robots}}},
        {"decode_failures", s.decode_failures},
        {"sessions", {{"active", s.sessions_active}, {"expired", s.sessions_expired},
                      {"evicted", s.sessions_evicted}}},
        {"queue_depth", s.queue_depth},
        {"in_flight", s.in_flight}, {"num_robots", s.num_robots},
        {"latency_mean_ms", s.latency_mean_ms}, {"latency_p95_ms", s.latency_p95_ms},
        {"num_workers", s.num_workers}, {"planning_threads", s.planning_threads},
        {"config_digest", s.config_digest}};
    ShortenFloats(&j);
    WriteJson(j, o.json);
    return kExitOk;
  }
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "gadsd " << s.daemon_version << ", started " << LocalTime(s.start_utime)
            << " (up " << s.uptime_s << " s; a restart shows as a new start time), config "
            << s.config_digest << "\n"
            << "frames:   received " << s.frames_received << ", planned " << s.frames_planned
            << " (ok " << s.frames_ok << "), dropped " << s.frames_dropped << ", failed "
            << s.frames_failed << ", aborted " << s.frames_aborted << "\n"
            << "rejected: " << s.frames_rejected << " (decode " << s.rejected_decode
            << ", invalid " << s.rejected_invalid << ", too large " << s.rejected_too_large
            << ", unknown request " << s.rejected_unknown_request << ", too many robots "
            << s.rejected_too_many_robots << "); payload decode failures "
            << s.decode_failures << "\n"
            << "now:      queue " << s.queue_depth << ", in flight " << s.in_flight
            << ", robots seen " << s.num_robots << "\n"
            << "sessions: " << s.sessions_active << " awaiting a second sight; forgotten unused: "
            << s.sessions_expired << " expired (daemon.session_timeout), " << s.sessions_evicted
            << " evicted (daemon.session_capacity)\n"
            << "latency:  mean " << s.latency_mean_ms << " ms, p95 " << s.latency_p95_ms
            << " ms (frame received -> plan published)\n"
            << "threads:  " << s.num_workers << " planner workers, " << s.planning_threads
            << " planning thread(s)\n";
  return kExitOk;
}

}  // namespace

void RegisterLcmCommands(CLI::App* app, std::vector<Command>* commands) {
  // send
  {
    auto o = std::make_shared<SendOptions>();
    auto seed = std::make_shared<std::uint64_t>(0);
    auto request_id = std::make_shared<std::int64_t>(0);
    CLI::App* sub = app->add_subcommand(
        "send", "send a depth frame to gadsd over LCM and print the plan (JSON as `gads plan`)");
    sub->add_option("--depth", o->depth, "depth map (.npy, .png, .tif, .exr)")->required();
    sub->add_option("--intrinsics", o->intrinsics, "intrinsics JSON or .intr")->required();
    sub->add_option("--camera-pose", o->camera_pose, "camera pose X_WC (JSON or .tf)");
    sub->add_option("--second-sight", o->second_sight,
                    "depth map taken at the returned viewpoint: sent as the SECOND_SIGHT frame");
    sub->add_option("--second-sight-intrinsics", o->second_sight_intrinsics,
                    "its intrinsics (default: --intrinsics)");
    sub->add_option("--second-sight-pose", o->second_sight_pose,
                    "where the camera really was (default: the daemon's viewpoint X_WV)");
    sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL or udpm)");
    sub->add_option("--channel-prefix", o->prefix, "channel prefix of this robot (e.g. ARM1_)");
    AddDeprecatedOption(sub, "--prefix", "--channel-prefix", &o->prefix);
    sub->add_option("--robot", o->robot, "robot name in the frame")->capture_default_str();
    sub->add_option("--timeout", o->timeout, "seconds to wait for each answer")->capture_default_str();
    sub->add_option("--json", o->json, "write the plan JSON here (- = stdout)")->capture_default_str();
    sub->add_option("--method", o->method, "method override (gads, cem-random, ...)");
    sub->add_option("--k", o->k, "k override (0: the daemon's)");
    sub->add_option("--mask", o->mask,
                    "target object(s): PNG of the depth map's size, non-zero on the target; sent "
                    "in the OVERVIEW frame (depth_frame_t.mask)");
    sub->add_option("--roi", o->roi,
                    "target rectangle X,Y,W,H [px] of the OVERVIEW frame; with --mask: their "
                    "intersection");
    CLI::Option* seed_opt = sub->add_option("--seed", *seed, "seed override");
    CLI::Option* id_opt = sub->add_option("--request-id", *request_id,
                                          "request id (default: the current time in us)");
    sub->add_option("--encoding", o->encoding, "pixel encoding: uint16 or float32")
        ->capture_default_str();
    sub->add_option("--uint16-scale", o->depth_scale,
                    "--encoding uint16: metres per unit on the wire")
        ->capture_default_str();
    // It was --depth-scale, which gads plan/view/seeds use for the scale of
    // the depth file (docs/cli.md).
    AddDeprecatedOption(sub, "--depth-scale", "--uint16-scale", &o->depth_scale);
    sub->add_flag("--zlib", o->zlib, "compress the pixels with zlib");
    commands->push_back({sub, [o, seed, request_id, seed_opt, id_opt] {
                           if (seed_opt->count()) o->seed = *seed;
                           if (id_opt->count()) o->request_id = *request_id;
                           return RunSend(*o);
                         }});
  }
  // watch
  {
    auto o = std::make_shared<WatchOptions>();
    CLI::App* sub = app->add_subcommand(
        "watch", "print gads plans, heartbeats and grasp commands as they arrive, one line each");
    sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL or udpm)");
    sub->add_option("--channels", o->channels, "channel regexes")->capture_default_str();
    sub->add_option("--count", o->count, "exit after this many lines (0: run until Ctrl-C)");
    sub->add_option("--timeout", o->timeout, "give up after this many seconds (0: never)");
    commands->push_back({sub, [o] { return RunWatch(*o); }});
  }
  // status
  {
    auto o = std::make_shared<StatusOptions>();
    CLI::App* sub = app->add_subcommand("status", "print gadsd's next heartbeat, readable");
    sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL or udpm)");
    sub->add_option("--channel", o->channel, "heartbeat channel")->capture_default_str();
    sub->add_option("--timeout", o->timeout, "seconds to wait")->capture_default_str();
    sub->add_option("--json", o->json, "write the heartbeat as JSON to FILE, or - (also with no FILE) for stdout")
        ->expected(0, 1)
        ->default_str("-");
    commands->push_back({sub, [o] { return RunStatus(*o); }});
  }
}

}  // namespace gads::cli
