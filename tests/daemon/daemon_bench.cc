// gads_bench_daemon: what the daemon costs on top of planning.
//  1. in-process Planner::Plan on a 640x480 synthetic clutter frame;
//  2. frame-to-plan latency through gadsd over udpm:// (daemon and client
//     on separate LCM instances, real UDP multicast over loopback), for a
//     float32 frame and a uint16 + zlib frame; overhead = latency minus the
//     plan time the daemon reports for that very frame;
//  3. sustained plans/s with two robots (closed loop: each sends its next
//     frame when its answer arrives), with 1 and 2 planning threads.
// Runs in a private network namespace it makes itself (unshare(2)); it
// never multicasts in the caller's namespace.
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "gads/core/planner.h"
#include "gads/core/scene.h"
#include "gads/core/synthetic_scene.h"
#include "gads/daemon/daemon.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/plan_t.hpp"

namespace gads {
namespace {

using Clock = std::chrono::steady_clock;
const char kUrl[] = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Stats {
  double median = 0, p95 = 0, mean = 0;
};
Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p95 = v[std::min(v.size() - 1, static_cast<size_t>(0.95 * v.size()))];
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  return s;
}

// The client side: publishes frames and collects answers by request id.
struct Client {
  explicit Client(::lcm::LCM* bus) : bus(bus) {
    sub = bus->subscribe(".*GADS_PLAN", &Client::On, this);
  }
  ~Client() { bus->unsubscribe(sub); }
  void On(const ::lcm::ReceiveBuffer*, const std::string&, const plan_t* p) {
    answers[p->request_id] = {Clock::now(), *p};
  }
  // Sends and waits (up to 30 s). Returns latency [ms] and the plan.
  bool RoundTrip(const depth_frame_t& f, const std::string& channel, double* ms, plan_t* plan) {
    const auto t0 = Clock::now();
    bus->publish(channel, &f);
    const auto deadline = t0 + std::chrono::seconds(30);
    while (!answers.count(f.request_id) && Clock::now() < deadline) bus->handleTimeout(50);
    auto it = answers.find(f.request_id);
    if (it == answers.end()) return false;
    *ms = Ms(it->second.first - t0);
    *plan = it->second.second;
    answers.erase(it);
    return true;
  }
  ::lcm::LCM* bus;
  ::lcm::Subscription* sub;
  std::map<std::int64_t, std::pair<Clock::time_point, plan_t>> answers;
};

int Main(int argc, char** argv) {
  int frames = 30;
  double seconds = 6;
  bool netns = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (a == "--no-netns") netns = false;
    else {
      std::fprintf(stderr, "usage: gads_bench_daemon [--frames N] [--seconds S] [--no-netns]\n"
                           "  --no-netns: the caller already made a private network namespace\n");
      return 2;
    }
  }
  if (netns) {
    if (unshare(CLONE_NEWNET) != 0) {
      std::perror("gads_bench_daemon: unshare(CLONE_NEWNET) (needs root or CAP_SYS_ADMIN)");
      return 1;
    }
    if (std::system("ip link set lo up && ip link set lo multicast on && "
                    "ip route add 224.0.0.0/4 dev lo") != 0) {
      std::fprintf(stderr, "gads_bench_daemon: could not route multicast over loopback\n");
      return 1;
    }
  }

  // The frame: 640 x 480 synthetic clutter from 0.65 m.
  const CameraIntrinsics K = DefaultSyntheticIntrinsics();
  const Pose X_WC = StraightDownCamera(0.65);
  DepthImage image;
  image.intrinsics = K;
  image.depth = RenderSyntheticScene(MakeClutterScene(8, 0.12, 1), K, X_WC).depth;

  GadsdConfig config;  // default planner, all hardware threads
  config.daemon.log_level = "warn";
  // Process-wide settings belong to main(): the daemon sets none.
  SetDaemonLogLevel(config.daemon.log_level);
  QuietPclConsole();
  std::printf("gads_bench_daemon: %dx%d frame, default planner config, %u hardware threads, "
              "%d frames per measurement\n", K.width, K.height,
              std::thread::hardware_concurrency(), frames);

  // 1. In-process.
  std::vector<double> local_ms;
  {
    Planner planner(config.planner);
    for (int i = 0; i < 2; ++i) planner.Plan(image, &X_WC);
    for (int i = 0; i < frames; ++i) {
      const auto t0 = Clock::now();
      const PlanResult r = planner.Plan(image, &X_WC);
      local_ms.push_back(Ms(Clock::now() - t0));
      if (r.status != PlanStatus::kOk) std::printf("  warning: in-process status %s\n", ToString(r.status));
    }
  }
  const Stats local = Summarise(local_ms);
  std::printf("in-process Planner::Plan:        median %7.1f ms  p95 %7.1f ms  (%.1f plans/s)\n",
              local.median, local.p95, 1000.0 / local.mean);

  // 2. Through the daemon.
  for (const bool compressed : {false, true}) {
    ::lcm::LCM daemon_bus(kUrl), client_bus(kUrl);
    if (!daemon_bus.good() || !client_bus.good()) {
      std::fprintf(stderr, "gads_bench_daemon: cannot open %s\n", kUrl);
      return 1;
    }
    Daemon daemon(config, &daemon_bus);
    daemon.Start();
    Client client(&client_bus);
    FrameEncoding e;
    e.encoding = compressed ? depth_frame_t::ENCODING_UINT16 : depth_frame_t::ENCODING_FLOAT32;
    e.zlib = compressed;
    depth_frame_t f = MakeDepthFrame(image, &X_WC, e, 0, "bench");
    std::vector<double> latency, overhead, daemon_internal;
    for (int i = -2; i < frames; ++i) {
      f.request_id = 100 + i;
      double ms = 0;
      plan_t p;
      if (!client.RoundTrip(f, kDepthChannel, &ms, &p)) {
        std::fprintf(stderr, "gads_bench_daemon: no answer\n");
        return 1;
      }
      if (i < 0) continue;  // warm-up
      latency.push_back(ms);
      overhead.push_back(ms - p.timing.plan_ms);
      daemon_internal.push_back(p.timing.daemon_ms - p.timing.plan_ms);
    }
    daemon.Stop();
    const Stats l = Summarise(latency), o = Summarise(overhead), d = Summarise(daemon_internal);
    std::printf("daemon over udpm, %-15s  latency median %7.1f ms  p95 %7.1f ms | overhead "
                "(latency - plan time) median %5.2f ms  p95 %5.2f ms | inside daemon median %5.2f ms"
                " | %d bytes/frame\n",
                compressed ? "uint16+zlib:" : "float32:", l.median, l.p95, o.median, o.p95,
                d.median, f.data_size);
  }

  // 3. Sustained throughput, two robots in closed loop.
  for (int threads : {1, 2}) {
    GadsdConfig c = config;
    c.daemon.planning_threads = threads;
    ::lcm::LCM daemon_bus(kUrl), client_bus(kUrl);
    Daemon daemon(c, &daemon_bus);
    daemon.Start();
    Client client(&client_bus);
    FrameEncoding e;
    e.encoding = depth_frame_t::ENCODING_UINT16;
    e.zlib = true;
    depth_frame_t fa = MakeDepthFrame(image, &X_WC, e, 0, "robot_a");
    depth_frame_t fb = fa;
    fb.robot = "robot_b";
    std::int64_t next_id = 1;
    std::map<std::int64_t, int> outstanding;  // id -> robot
    auto send = [&](int robot) {
      depth_frame_t& f = robot == 0 ? fa : fb;
      f.request_id = next_id++;
      outstanding[f.request_id] = robot;
      client_bus.publish(robot == 0 ? "GADS_DEPTH" : "B_GADS_DEPTH", &f);
    };
    send(0);
    send(1);
    int done = 0;
    const auto t0 = Clock::now();
    const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    while (Clock::now() < end) {
      client_bus.handleTimeout(20);
      for (auto it = client.answers.begin(); it != client.answers.end();) {
        auto o = outstanding.find(it->first);
        if (o != outstanding.end()) {
          ++done;
          const int robot = o->second;
          outstanding.erase(o);
          send(robot);
        }
        it = client.answers.erase(it);
      }
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const status_t s = daemon.Status();
    daemon.Stop();
    std::printf("two robots, closed loop, %d planning thread(s): %5.2f plans/s (%d plans in %.1f s, "
                "daemon latency mean %.1f ms, p95 %.1f ms)\n",
                threads, done / elapsed, done, elapsed, s.latency_mean_ms, s.latency_p95_ms);
  }
  return 0;
}

}  // namespace
}  // namespace gads

int main(int argc, char** argv) { return gads::Main(argc, argv); }
