// gads_bench_soak: the daemon over a long run (issue 14). gadsd runs as its
// own process (the real binary) in a private network namespace; R robot
// threads, each with its own LCM instance and PlannerClient (the client
// gads-driver uses), publish 640 x 480 uint16+zlib synthetic clutter frames
// at a fixed rate, open loop, whatever the answers; gadsd's resident memory
// (VmRSS of /proc/PID/status) is sampled every second.
//
// Reported: frames sent / planned / dropped / other / unanswered, the round
// trip of planned frames (p50/p95/p99, frame published -> plan received),
// RSS at the end of the warm-up and its growth after it (MB/min, MB = 10^6
// bytes, over the samples after the warm-up: the least-squares slope, and
// the Theil-Sen slope, the median of the slopes between every two samples),
// gadsd's SIGTERM exit, and a JSON summary.
//
// Exit 0 when every frame was answered planned or DROPPED, gadsd exited 0
// on SIGTERM, and the memory growth (below) is at most --max-growth MB/min;
// 1 otherwise; 77 when no network namespace can be made (as ctest's skip
// code); 2 on bad flags.
//
// What RSS measures. With glibc's defaults gadsd's RSS follows its live
// heap: every plan allocates and frees tens of MB, glibc returns the top of
// an arena to the kernel now and then (trim) and serves large buffers from
// mmap, so a sample once a second lands anywhere in a range of ~10 MB
// (measured on the 2-core machine under load: residual sd 0.5-3 MB, and
// Theil-Sen slopes from -3.2 to +4.4 MB/min over 45 s windows of a daemon
// with no growth; 2 of 7 such 60 s runs exceeded 1 MB/min). So gadsd runs
// with trimming off and the mmap threshold at its maximum (kNoTrimTunables,
// unless GLIBC_TUNABLES is set; --malloc-trim keeps glibc's defaults): RSS
// is then the heap's high-water mark, which stops rising once every code
// path has run, and rises steadily by what a leak or an unbounded container
// keeps (leaked blocks are never free again, so the peak working set needs
// that much more heap). Measured the same way, daemon.soak_60s's flags:
// 7 runs gave 0.00 to +0.25 MB/min (the verdict below); after the warm-up
// the series is flat within 0.2 MB but for the odd step when a rare plan
// sets a new maximum (one run: +2 MB at 16 s and +5 MB at 52 s). A leak put into gadsd for the trial (1 KiB or 4 KiB
// per received frame, written: 1.2 or 4.9 MB/min at 20 frames/s) gave
// +1.38 and +5.65 MB/min: both fail.
// The verdict is the Theil-Sen slope (the median of the slopes between
// every two samples after the warm-up) of the series with its largest rise
// between two consecutive samples taken out (WithoutLargestStep): one new
// maximum is one step, a leak is many. Plain Theil-Sen ignores one step
// unless it falls near the middle of the window, where up to half the pairs
// straddle it. The plain Theil-Sen and least-squares slopes are printed
// beside it.
//
//   gads_bench_soak [--seconds 600] [--rate 10] [--robots 2] [--warmup S]
//                   [--workers 0] [--max-growth 1.0] [--session-timeout S]
//                   [--json FILE] [--dir DIR] [--no-netns] [--malloc-trim]
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "gads/core/synthetic_scene.h"
#include "gads/daemon/daemon_config.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/lcm_client/planner_client.h"
#include "gads/status_t.hpp"

namespace gads {
namespace {

using Clock = std::chrono::steady_clock;
const char kUrl[] = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct Options {
  double seconds = 600;
  double rate = 10;
  int robots = 2;
  double warmup = -1;  // < 0: 10 % of the run, at least 15 s, at most 60 s
  int workers = 0;     // planner.num_workers (0: every hardware thread)
  // daemon.session_timeout [s] (< 0: gadsd's default). Every planned
  // overview opens a session, so the session store fills for this long (or
  // up to session_capacity) before memory can be flat: a short run needs a
  // timeout well inside its warm-up.
  double session_timeout = -1;
  double max_growth = 1.0;     // MB/min
  double frame_timeout = 30;   // s: an answer later than this counts as unanswered
  double drain = 60;           // s: the most to wait for the last answers
  std::string json, dir;
  bool netns = true;
  // false: gadsd runs with kNoTrimTunables, so that its RSS is the heap's
  // high-water mark (see the file comment); true: glibc's defaults.
  bool malloc_trim = false;
};

// glibc never gives freed heap back (trim) and serves requests up to 32 MiB
// from the heap, not from mmap: RSS then only grows, and only when the live
// heap reaches a new maximum. Set for gadsd unless GLIBC_TUNABLES is set.
const char kNoTrimTunables[] =
    "glibc.malloc.trim_threshold=4294967295:glibc.malloc.mmap_threshold=33554432";

// One frame a robot sent, and what came back.
struct FrameRecord {
  std::int64_t request_id = 0;
  bool answered = false;
  std::int8_t status = 0;
  double round_trip_ms = 0;
  double daemon_ms = 0;
};

struct RssSample {
  double t = 0;       // s since the first frame
  long rss_kb = 0;    // VmRSS [KiB]
};

// VmRSS of `pid` [KiB], or -1.
long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// Nearest-rank percentile of `v` (sorted here), 0 when empty.
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * v.size()));
  return v[std::min(v.size(), std::max<std::size_t>(rank, 1)) - 1];
}

// Least-squares line through (t, y): slope and residual standard deviation.
struct Fit {
  double slope = 0, intercept = 0, residual_sd = 0, slope_se = 0;
};
// Theil-Sen slope: the median of (y_j - y_i) / (t_j - t_i) over all i < j.
double TheilSen(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> slopes;
  slopes.reserve(t.size() * (t.size() - 1) / 2);
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (std::size_t j = i + 1; j < t.size(); ++j) {
      if (t[j] != t[i]) slopes.push_back((y[j] - y[i]) / (t[j] - t[i]));
    }
  }
  if (slopes.empty()) return 0;
  const std::size_t mid = slopes.size() / 2;
  std::nth_element(slopes.begin(), slopes.begin() + mid, slopes.end());
  if (slopes.size() % 2 == 1) return slopes[mid];
  const double upper = slopes[mid];
  return 0.5 * (upper + *std::max_element(slopes.begin(), slopes.begin() + mid));
}

// y with its largest rise between two consecutive samples taken out: that
// rise is subtracted from the sample where it happens and every later one
// (unchanged when y never rises).
std::vector<double> WithoutLargestStep(std::vector<double> y) {
  std::size_t at = 0;
  double largest = 0;
  for (std::size_t i = 1; i < y.size(); ++i) {
    if (y[i] - y[i - 1] > largest) largest = y[i] - y[i - 1], at = i;
  }
  if (at > 0) {
    for (std::size_t i = at; i < y.size(); ++i) y[i] -= largest;
  }
  return y;
}

Fit LeastSquares(const std::vector<double>& t, const std::vector<double>& y) {
  Fit f;
  const double n = static_cast<double>(t.size());
  if (t.size() < 3) return f;
  double mt = 0, my = 0;
  for (std::size_t i = 0; i < t.size(); ++i) mt += t[i], my += y[i];
  mt /= n;
  my /= n;
  double stt = 0, sty = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    stt += (t[i] - mt) * (t[i] - mt);
    sty += (t[i] - mt) * (y[i] - my);
  }
  if (stt <= 0) return f;
  f.slope = sty / stt;
  f.intercept = my - f.slope * mt;
  double sse = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = y[i] - (f.intercept + f.slope * t[i]);
    sse += r * r;
  }
  f.residual_sd = std::sqrt(sse / (n - 2));
  f.slope_se = f.residual_sd / std::sqrt(stt);
  return f;
}

// Latest heartbeat, from the sampling thread's own bus.
struct StatusWatch {
  void On(const ::lcm::ReceiveBuffer* rbuf, const std::string&) {
    status_t s;
    if (!HasFingerprint(rbuf, status_t::getHash())) return;
    if (s.decode(rbuf->data, 0, rbuf->data_size) != static_cast<int>(rbuf->data_size)) return;
    std::lock_guard<std::mutex> lock(mutex);
    latest = s;
    max_queue = std::max(max_queue, s.queue_depth);
    max_sessions = std::max(max_sessions, s.sessions_active);
    ++count;
  }
  std::mutex mutex;
  std::optional<status_t> latest;
  int max_queue = 0, max_sessions = 0;
  long count = 0;
};

// One robot: sends `frames` in turn at `rate` until `end`, then waits for
// the last answers; every frame ends in `records`.
void RunRobot(int index, const Options& o, const std::vector<depth_frame_t>& frames,
              Clock::time_point start, Clock::time_point end, std::vector<FrameRecord>* records,
              std::atomic<int>* failures) {
  try {
    ::lcm::LCM bus(kUrl);
    if (!bus.good()) throw std::runtime_error("cannot open the LCM bus");
    PlannerClientOptions co;
    co.prefix = "SOAK" + std::to_string(index) + "_";
    co.robot = "soak" + std::to_string(index);
    PlannerClient client(&bus, co);
    std::map<std::int64_t, std::size_t> index_of;  // request id -> records slot
    auto take = [&](const std::vector<PlanReply>& replies) {
      for (const PlanReply& r : replies) {
        const auto it = index_of.find(r.plan.request_id);
        if (it == index_of.end()) continue;
        FrameRecord& f = (*records)[it->second];
        f.answered = true;
        f.status = r.plan.status;
        f.round_trip_ms = r.round_trip_ms;
        f.daemon_ms = r.plan.timing.daemon_ms;
        index_of.erase(it);
      }
    };
    auto give_up = [&](double timeout_s) {
      for (const Unanswered& u : client.GiveUp(timeout_s)) {
        std::fprintf(stderr, "gads_bench_soak: robot %d request %lld unanswered after %.1f s: %s\n",
                     index, static_cast<long long>(u.request_id), u.waited_s, u.reason.c_str());
        index_of.erase(u.request_id);
      }
    };
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / o.rate));
    // Robots start a fraction of a period apart, as independent cameras.
    auto next = start + period * index / std::max(o.robots, 1);
    std::int64_t i = 0;
    while (next < end) {
      while (Clock::now() < next) {
        take(client.Poll(std::min(0.05, std::max(0.0, Seconds(next - Clock::now())))));
      }
      give_up(o.frame_timeout);
      depth_frame_t f = frames[static_cast<std::size_t>((i + index) % frames.size())];
      f.robot = co.robot;
      f.request_id = 1000000000LL * (index + 1) + i;
      f.utime = NowUtime();
      index_of[f.request_id] = records->size();
      records->push_back({f.request_id});
      client.Send(f);
      ++i;
      next += period;
      if (Clock::now() - next > std::chrono::seconds(1)) next = Clock::now();  // fell far behind
    }
    const auto drain_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(o.drain));
    while (client.num_pending() > 0 && Clock::now() < drain_end) {
      take(client.Poll(0.05));
      give_up(o.frame_timeout);
    }
    give_up(0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gads_bench_soak: robot %d: %s\n", index, e.what());
    ++*failures;
  }
}

int Main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--seconds") o.seconds = std::stod(value());
      else if (a == "--rate") o.rate = std::stod(value());
      else if (a == "--robots") o.robots = std::stoi(value());
      else if (a == "--warmup") o.warmup = std::stod(value());
      else if (a == "--workers") o.workers = std::stoi(value());
      else if (a == "--session-timeout") o.session_timeout = std::stod(value());
      else if (a == "--max-growth") o.max_growth = std::stod(value());
      else if (a == "--frame-timeout") o.frame_timeout = std::stod(value());
      else if (a == "--json") o.json = value();
      else if (a == "--dir") o.dir = value();
      else if (a == "--no-netns") o.netns = false;
      else if (a == "--malloc-trim") o.malloc_trim = true;
      else throw std::invalid_argument("unknown flag " + a);
    } catch (const std::exception& e) {
      std::fprintf(stderr,
                   "gads_bench_soak: %s\nusage: gads_bench_soak [--seconds 600] [--rate 10] "
                   "[--robots 2] [--warmup S] [--workers 0] [--max-growth 1.0] "
                   "[--session-timeout S] [--frame-timeout 30] [--json FILE] [--dir DIR] [--no-netns] "
                   "[--malloc-trim]\n",
                   e.what());
      return 2;
    }
  }
  if (o.warmup < 0) o.warmup = std::clamp(0.1 * o.seconds, 15.0, 60.0);
  if (!(o.seconds > 0 && o.rate > 0 && o.rate <= 1000 && o.robots >= 1 && o.robots <= 16 &&
        o.warmup >= 0 && o.warmup + 10 <= o.seconds && o.workers >= 0)) {
    std::fprintf(stderr, "gads_bench_soak: need --seconds > 0, --rate in (0, 1000], --robots in "
                         "[1, 16], --workers >= 0 and at least 10 s after --warmup\n");
    return 2;
  }
  if (o.netns) {
    if (unshare(CLONE_NEWNET) != 0) {
      std::printf("SKIP: gads_bench_soak: unshare(CLONE_NEWNET): %s (needs root or "
                  "CAP_SYS_ADMIN; it never multicasts outside a private namespace)\n",
                  std::strerror(errno));
      return 77;
    }
    if (std::system("ip link set lo up && ip link set lo multicast on && "
                    "ip route add 224.0.0.0/4 dev lo") != 0) {
      std::fprintf(stderr, "gads_bench_soak: could not route multicast over loopback\n");
      return 1;
    }
  }
  if (o.dir.empty()) {
    char tmpl[] = "/tmp/gads_soak_XXXXXX";
    if (!mkdtemp(tmpl)) {
      std::perror("gads_bench_soak: mkdtemp");
      return 1;
    }
    o.dir = tmpl;
  } else if (std::system(("mkdir -p '" + o.dir + "'").c_str()) != 0) {
    return 1;
  }

  // gadsd: the default planner on every worker (or --workers), warn log.
  GadsdConfig config;
  config.planner.num_workers = o.workers;
  if (o.session_timeout >= 0) config.daemon.session_timeout = o.session_timeout;
  config.daemon.lcm_url = kUrl;
  config.daemon.log_level = "warn";
  const std::string config_path = o.dir + "/gadsd.yaml";
  std::ofstream(config_path) << yaml::DumpGadsdConfig(config);
  const std::string log_path = o.dir + "/gadsd.log";
  const pid_t gadsd = fork();
  if (gadsd == 0) {
    std::freopen(log_path.c_str(), "w", stdout);
    std::freopen(log_path.c_str(), "a", stderr);
    if (!o.malloc_trim) setenv("GLIBC_TUNABLES", kNoTrimTunables, /*overwrite=*/0);
    execl(GADS_GADSD_BIN, "gadsd", "--config", config_path.c_str(), nullptr);
    std::perror("gads_bench_soak: exec gadsd");
    std::_Exit(127);
  }
  double exit_ms = -1;  // SIGTERM -> gadsd gone
  auto stop_gadsd = [&]() -> int {
    const auto t0 = Clock::now();
    kill(gadsd, SIGTERM);
    const auto deadline = t0 + std::chrono::seconds(10);
    int status = 0;
    while (Clock::now() < deadline) {
      if (waitpid(gadsd, &status, WNOHANG) == gadsd) {
        exit_ms = 1000 * Seconds(Clock::now() - t0);
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    kill(gadsd, SIGKILL);
    waitpid(gadsd, &status, 0);
    return -1;
  };

  ::lcm::LCM status_bus(kUrl);
  StatusWatch watch;
  status_bus.subscribe(kStatusChannel, &StatusWatch::On, &watch);
  const auto up_deadline = Clock::now() + std::chrono::seconds(60);
  while (true) {
    status_bus.handleTimeout(100);
    std::lock_guard<std::mutex> lock(watch.mutex);
    if (watch.latest) break;
    int st = 0;
    if (waitpid(gadsd, &st, WNOHANG) == gadsd || Clock::now() > up_deadline) {
      std::fprintf(stderr, "gads_bench_soak: gadsd did not come up (log: %s)\n", log_path.c_str());
      return 1;
    }
  }

  // The frames: 640 x 480 synthetic clutter, four scenes in turn, as a
  // robot's camera would send them (uint16 millimetres, zlib).
  std::vector<depth_frame_t> frames;
  FrameEncoding encoding;
  encoding.encoding = depth_frame_t::ENCODING_UINT16;
  encoding.zlib = true;
  const CameraIntrinsics K = DefaultSyntheticIntrinsics();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Pose X_WC = StraightDownCamera(0.6 + 0.02 * static_cast<double>(seed));
    DepthImage image;
    image.intrinsics = K;
    image.depth = RenderSyntheticScene(MakeClutterScene(8, 0.12, seed), K, X_WC).depth;
    frames.push_back(MakeDepthFrame(image, &X_WC, encoding, 0, ""));
  }
  std::printf("gads_bench_soak: gadsd pid %d (%s), %d robots x %.1f Hz for %.0f s, warm-up %.0f s, "
              "%dx%d uint16+zlib frames of ~%d bytes, planner workers %s, dir %s, malloc %s\n",
              static_cast<int>(gadsd), GADS_GADSD_BIN, o.robots, o.rate, o.seconds, o.warmup,
              K.width, K.height, frames[0].data_size,
              o.workers == 0 ? "all" : std::to_string(o.workers).c_str(), o.dir.c_str(),
              o.malloc_trim ? "glibc defaults (--malloc-trim)" : "no trim (GLIBC_TUNABLES)");
  std::fflush(stdout);

  const auto start = Clock::now() + std::chrono::milliseconds(200);
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(o.seconds));
  std::vector<std::vector<FrameRecord>> records(static_cast<std::size_t>(o.robots));
  std::atomic<int> robot_failures{0};
  std::vector<std::thread> robots;
  for (int r = 0; r < o.robots; ++r) {
    robots.emplace_back(RunRobot, r, std::cref(o), std::cref(frames), start, end,
                        &records[static_cast<std::size_t>(r)], &robot_failures);
  }
  std::atomic<bool> robots_done{false};
  std::thread joiner([&] {
    for (auto& t : robots) t.join();
    robots_done = true;
  });

  // Sample RSS every second (and keep the heartbeats coming in).
  std::vector<RssSample> samples;
  auto next_sample = start;
  while (!robots_done) {
    status_bus.handleTimeout(50);
    if (Clock::now() < next_sample) continue;
    const long kb = RssKb(gadsd);
    if (kb < 0) {
      std::fprintf(stderr, "gads_bench_soak: gadsd (pid %d) is gone\n", static_cast<int>(gadsd));
      break;
    }
    samples.push_back({Seconds(Clock::now() - start), kb});
    next_sample += std::chrono::seconds(1);
    if (samples.size() % 60 == 0) {
      std::lock_guard<std::mutex> lock(watch.mutex);
      std::printf("  t=%4.0f s  rss %.1f MB  planned %lld  dropped %lld  queue %d  sessions %d\n",
                  samples.back().t, kb * 1024.0 / 1e6,
                  static_cast<long long>(watch.latest->frames_planned),
                  static_cast<long long>(watch.latest->frames_dropped), watch.latest->queue_depth,
                  watch.latest->sessions_active);
      std::fflush(stdout);
    }
  }
  joiner.join();
  // One more heartbeat after the last answer: the daemon's own counts.
  const long seen = [&] {
    std::lock_guard<std::mutex> lock(watch.mutex);
    return watch.count;
  }();
  const auto hb_deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < hb_deadline) {
    status_bus.handleTimeout(100);
    std::lock_guard<std::mutex> lock(watch.mutex);
    if (watch.count > seen + 1) break;
  }
  const double rss_end_mb = RssKb(gadsd) * 1024.0 / 1e6;
  const int gadsd_rc = stop_gadsd();

  // Tally.
  long sent = 0, planned = 0, ok = 0, dropped = 0, other = 0, unanswered = 0;
  std::vector<double> planned_ms, planned_daemon_ms, dropped_ms;
  for (const auto& robot : records) {
    for (const FrameRecord& f : robot) {
      ++sent;
      if (!f.answered) {
        ++unanswered;
      } else if (IsPlannerStatus(f.status)) {
        ++planned;
        ok += f.status == plan_t::STATUS_OK;
        planned_ms.push_back(f.round_trip_ms);
        planned_daemon_ms.push_back(f.daemon_ms);
      } else if (f.status == plan_t::STATUS_DROPPED) {
        ++dropped;
        dropped_ms.push_back(f.round_trip_ms);
      } else {
        ++other;
      }
    }
  }
  std::vector<double> t_after, mb_after;
  double rss_warm_mb = 0, rss_max_mb = 0;
  for (const RssSample& s : samples) {
    const double mb = s.rss_kb * 1024.0 / 1e6;
    rss_max_mb = std::max(rss_max_mb, mb);
    if (s.t < o.warmup) continue;
    if (t_after.empty()) rss_warm_mb = mb;
    t_after.push_back(s.t / 60.0);
    mb_after.push_back(mb);
  }
  const Fit fit = LeastSquares(t_after, mb_after);
  const double theil_sen = TheilSen(t_after, mb_after);
  const double growth = TheilSen(t_after, WithoutLargestStep(mb_after));
  status_t final_status{};
  {
    std::lock_guard<std::mutex> lock(watch.mutex);
    final_status = *watch.latest;
  }
  const bool enough_samples = t_after.size() >= 10;
  const bool pass = unanswered == 0 && other == 0 && robot_failures == 0 && enough_samples &&
                    growth <= o.max_growth && gadsd_rc == 0;

  std::printf("frames:  sent %ld, planned %ld (ok %ld), dropped %ld, other %ld, unanswered %ld "
              "(daemon: received %lld, planned %lld, dropped %lld, rejected %lld, failed %lld; "
              "queue max %d)\n",
              sent, planned, ok, dropped, other, unanswered,
              static_cast<long long>(final_status.frames_received),
              static_cast<long long>(final_status.frames_planned),
              static_cast<long long>(final_status.frames_dropped),
              static_cast<long long>(final_status.frames_rejected),
              static_cast<long long>(final_status.frames_failed), watch.max_queue);
  std::printf("latency: planned frames, round trip p50 %.1f ms, p95 %.1f ms, p99 %.1f ms "
              "(inside gadsd p50 %.1f / p95 %.1f / p99 %.1f ms); DROPPED answers p50 %.1f ms\n",
              Percentile(planned_ms, 50), Percentile(planned_ms, 95), Percentile(planned_ms, 99),
              Percentile(planned_daemon_ms, 50), Percentile(planned_daemon_ms, 95),
              Percentile(planned_daemon_ms, 99), Percentile(dropped_ms, 50));
  std::printf("memory:  gadsd RSS %.1f MB at the end of the warm-up (first %.0f s), %.1f MB at the "
              "end, %.1f MB max; growth after the warm-up, over %zu samples 1 s apart: "
              "Theil-Sen without the largest step %+.3f MB/min (the verdict; limit %.2f), "
              "Theil-Sen %+.3f MB/min, least squares %+.3f MB/min "
              "(standard error %.3f; residual sd %.2f MB); MB = 10^6 bytes\n",
              rss_warm_mb, o.warmup, rss_end_mb, rss_max_mb, t_after.size(), growth, o.max_growth,
              theil_sen,
              fit.slope, fit.slope_se, fit.residual_sd);
  std::printf("gadsd:   SIGTERM: exit status %d after %.0f ms; sessions max %d; %s\n", gadsd_rc,
              exit_ms, watch.max_sessions, pass ? "PASS" : "FAIL");
  if (!o.json.empty()) {
    nlohmann::json j = {
        {"seconds", o.seconds}, {"rate_hz", o.rate}, {"robots", o.robots},
        {"warmup_s", o.warmup}, {"planner_workers", o.workers},
        {"malloc", o.malloc_trim ? "glibc defaults" : kNoTrimTunables},
        {"frame_bytes", frames[0].data_size},
        {"frames", {{"sent", sent}, {"planned", planned}, {"ok", ok}, {"dropped", dropped},
                    {"other", other}, {"unanswered", unanswered}}},
        {"daemon", {{"frames_received", final_status.frames_received},
                    {"frames_planned", final_status.frames_planned},
                    {"frames_dropped", final_status.frames_dropped},
                    {"frames_rejected", final_status.frames_rejected},
                    {"frames_failed", final_status.frames_failed},
                    {"queue_depth_max", watch.max_queue},
                    {"sessions_max", watch.max_sessions},
                    {"sigterm_exit_status", gadsd_rc},
                    {"sigterm_exit_ms", exit_ms}}},
        {"latency_ms", {{"planned_round_trip", {{"p50", Percentile(planned_ms, 50)},
                                                {"p95", Percentile(planned_ms, 95)},
                                                {"p99", Percentile(planned_ms, 99)}}},
                        {"planned_inside_gadsd", {{"p50", Percentile(planned_daemon_ms, 50)},
                                                  {"p95", Percentile(planned_daemon_ms, 95)},
                                                  {"p99", Percentile(planned_daemon_ms, 99)}}},
                        {"dropped_round_trip_p50", Percentile(dropped_ms, 50)}}},
        {"rss_mb", {{"warmup_end", rss_warm_mb}, {"end", rss_end_mb}, {"max", rss_max_mb},
                    {"growth_theil_sen_mb_per_min", theil_sen},
                    {"growth_theil_sen_without_largest_step_mb_per_min", growth},
                    {"growth_least_squares_mb_per_min", fit.slope},
                    {"growth_least_squares_se_mb_per_min", fit.slope_se},
                    {"residual_sd_mb", fit.residual_sd}, {"samples_after_warmup", t_after.size()},
                    {"limit_mb_per_min", o.max_growth}}},
        {"pass", pass}};
    nlohmann::json series = nlohmann::json::array();
    for (const RssSample& s : samples) series.push_back({s.t, s.rss_kb});
    j["rss_samples_t_s_kib"] = series;
    std::ofstream(o.json) << j.dump(1) << "\n";
  }
  if (!enough_samples) std::fprintf(stderr, "gads_bench_soak: too few RSS samples after the warm-up\n");
  return pass ? 0 : 1;
}

}  // namespace
}  // namespace gads

int main(int argc, char** argv) { return gads::Main(argc, argv); }
