// Process faults (issue 14): kill -9 of a client between its overview and
// its second sight, of gads-sim mid-run, of gadsd mid-plan; and gadsd's
// answer to a malformed, missing or invalid config. The multi-process cases
// run inside a private network namespace (daemon_process_util.h) and skip
// when the machine does not allow one.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_process_util.h"
#include "daemon_test_util.h"
#include "gads/core/depth_io.h"

namespace gads {
namespace {

namespace fs = std::filesystem;
using testing::DaemonProcess;
using testing::Read;
using testing::RunInNamespace;

nlohmann::json ReadJson(const std::string& path) {
  const std::string text = Read(path);
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text, nullptr, false);
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

using DaemonFault = DaemonProcess;

// A robot dies (kill -9) after sending its OVERVIEW frame and before its
// SECOND_SIGHT: the daemon keeps the session only daemon.session_timeout,
// then forgets it and counts it in sessions_expired.
TEST_F(DaemonFault, ClientKilledBetweenOverviewAndSecondSightExpiresItsSession) {
  REQUIRE_NETNS();
  GadsdConfig config = testing::FewSecondsPlannerConfig();  // the overview takes seconds
  // Long enough that `gads status`, polled every few tenths of a second,
  // sees the session active also in the slow sanitizer builds.
  config.daemon.session_timeout = 4.0;
  WriteConfig(config);
  const int rc = RunInNamespace(dir_, "client_kill", R"SH(
start_gadsd
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --second-sight depth.npy --second-sight-pose pose.json \
  --robot victim --timeout 60 --json victim.json 2> victim.err &
C=$!
# The daemon has the overview and plans it for seconds: freeze the client
# now, before the answer can reach it, so that it never sends the second
# sight; once the overview is planned (its session stored), kill it.
wait_status '"frames_received": 1,' || exit 1
kill -STOP $C
wait_status '"active": 1' || exit 1
"$GADS" status --lcm-url "$URL" --json > planned.json
kill -9 $C; wait $C; echo "client_rc=$?"
wait_status '"expired": 1' || exit 1
"$GADS" status --lcm-url "$URL" --json > expired.json
"$GADS" status --lcm-url "$URL" > expired.txt
stop_gadsd
)SH");
  const std::string out = Out("client_kill");
  ASSERT_EQ(rc, 0) << out << Read(dir_ + "/gadsd.log");
  EXPECT_NE(out.find("client_rc=137"), std::string::npos) << out;
  EXPECT_NE(out.find("gadsd_rc=0"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ + "/victim.json")) << "the killed client wrote its JSON";

  const nlohmann::json planned = ReadJson(dir_ + "/planned.json");
  ASSERT_TRUE(planned.is_object()) << Read(dir_ + "/planned.json");
  EXPECT_EQ(planned["frames_planned"], 1);
  EXPECT_EQ(planned["sessions"]["active"], 1);
  EXPECT_EQ(planned["sessions"]["expired"], 0);

  const nlohmann::json expired = ReadJson(dir_ + "/expired.json");
  ASSERT_TRUE(expired.is_object()) << Read(dir_ + "/expired.json");
  EXPECT_EQ(expired["sessions"]["active"], 0);
  EXPECT_EQ(expired["sessions"]["expired"], 1);
  EXPECT_EQ(expired["sessions"]["evicted"], 0);
  EXPECT_EQ(expired["frames_received"], 1);  // no second sight ever came
  EXPECT_EQ(expired["rejected"]["unknown_request"], 0);
  const std::string text = Read(dir_ + "/expired.txt");
  EXPECT_NE(text.find("forgotten unused: 1 expired (daemon.session_timeout)"), std::string::npos)
      << text;
}

// gads-sim is killed (kill -9) in the middle of its attempts: the daemon
// answers what it had, and serves the next gads-sim and `gads send` as
// before; the killed run left no attempts.json (the mark of a complete run).
TEST_F(DaemonFault, SimKilledMidRunThenTheDaemonServesTheNextClient) {
  REQUIRE_NETNS();
  if (std::string(GADS_SIM_BIN).empty()) GTEST_SKIP() << "gads-sim is not built";
  const int rc = RunInNamespace(dir_, "sim_kill", R"SH(
start_gadsd
"$SIM" --lcm-url "$URL" --clutter light --scenes 1 --attempts 6 --seed 3 --timeout 30 \
  --out sim1 --quiet > sim1.log 2>&1 &
S=$!
wait_status '"frames_received": [1-9]' || exit 1
kill -9 $S; wait $S; echo "sim_rc=$?"
wait_status '"in_flight": 0,' || exit 1
"$GADS" status --lcm-url "$URL" --json > after_kill.json
"$SIM" --lcm-url "$URL" --clutter light --scenes 1 --attempts 1 --seed 4 --timeout 30 \
  --out sim2 --quiet > sim2.log 2>&1
echo "sim2_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --json send.json
echo "send_rc=$?"
"$GADS" status --lcm-url "$URL" --json > final.json
stop_gadsd
)SH");
  const std::string out = Out("sim_kill");
  ASSERT_EQ(rc, 0) << out << Read(dir_ + "/gadsd.log");
  EXPECT_NE(out.find("sim_rc=137"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ + "/sim1/attempts.json"));
  EXPECT_NE(out.find("sim2_rc=0"), std::string::npos) << out << Read(dir_ + "/sim2.log");
  const std::string attempts = Read(dir_ + "/sim2/attempts.json");
  EXPECT_EQ(Count(attempts, "\"outcome\""), 1) << attempts;
  EXPECT_NE(attempts.find("\"plan_status\": \"ok\""), std::string::npos) << attempts;
  EXPECT_NE(out.find("send_rc=0"), std::string::npos) << out;
  EXPECT_EQ(ReadJson(dir_ + "/send.json")["status"], "ok");
  EXPECT_NE(out.find("gadsd_rc=0"), std::string::npos) << out;

  // Every frame received was answered and counted, the killed run's too.
  for (const char* name : {"after_kill.json", "final.json"}) {
    const nlohmann::json s = ReadJson(dir_ + "/" + name);
    ASSERT_TRUE(s.is_object()) << name;
    EXPECT_EQ(s["queue_depth"], 0) << name;
    EXPECT_EQ(s["frames_failed"], 0) << name;
    EXPECT_EQ(s["frames_received"].get<int>(),
              s["frames_planned"].get<int>() + s["frames_dropped"].get<int>() +
                  s["frames_rejected"].get<int>() + s["frames_aborted"].get<int>())
        << name << ": " << s.dump();
  }
  EXPECT_GT(ReadJson(dir_ + "/final.json")["frames_planned"].get<int>(),
            ReadJson(dir_ + "/after_kill.json")["frames_planned"].get<int>());
}

// gadsd is killed (kill -9) while it plans: the clients waiting for it time
// out saying that its heartbeat stopped (it died or was killed) and what to
// do; a restarted gadsd serves them, and `gads status` shows the restart (a
// new start time, uptime and counters from zero).
TEST_F(DaemonFault, DaemonKilledMidPlanClientsSaySoAndARestartedDaemonServesThem) {
  REQUIRE_NETNS();
  WriteConfig(testing::FewSecondsPlannerConfig());  // the first instance: plans take seconds
  GadsdConfig fast = testing::TestConfig();
  fast.daemon.log_level = "info";
  fast.daemon.heartbeat_period = 0.2;
  WriteConfig(fast, "fast.yaml");  // the restarted one
  fs::create_directories(dir_ + "/frames");
  WriteDepthMap(dir_ + "/frames/depth_0.npy", frame_.image.depth);
  WriteIntrinsics(dir_ + "/frames/intrinsics.json", frame_.image.intrinsics);
  WritePose(dir_ + "/frames/pose_0.json", frame_.X_WC);
  const int rc = RunInNamespace(dir_, "daemon_kill", R"SH(
start_gadsd
"$GADS" status --lcm-url "$URL" --json > before.json
# A robot streams frames (one in flight for seconds, the next waiting) and
# `gads send` waits behind it: two frames queued while a plan runs. Its
# timeout leaves gadsd silent for well over 3 heartbeat periods (3 s) after the
# kill however slow the build (sanitizers), so the client can tell "died".
"$DRIVER" --lcm-url "$URL" --folder frames --loop --rate 2 --timeout 1.5 --robot drv \
  > driver.txt 2>&1 &
D=$!
wait_status '"in_flight": 1' || exit 1
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --timeout 8 > lost.json 2> lost.err &
S=$!
wait_status '"queue_depth": 2,' || exit 1
kill -9 $GADSD_PID; wait $GADSD_PID; echo "gadsd_killed_rc=$?"
wait $S; echo "lost_rc=$?"
# Down until the driver, too, has given up on a frame: it says the daemon died.
i=0
until grep -q 'died or was killed' driver.txt; do
  i=$((i + 1)); [ $i -lt 200 ] || { echo "the driver never gave up on a frame"; break; }
  sleep 0.05
done
N0=$(grep -c 'status=ok' driver.txt)
cp fast.yaml gadsd.yaml
start_gadsd
i=0
until [ "$(grep -c 'status=ok' driver.txt)" -gt "$N0" ]; do
  i=$((i + 1)); [ $i -lt 300 ] || { echo "the restarted gadsd never served the driver"; break; }
  sleep 0.05
done
echo "driver_ok_before_restart=$N0 after=$(grep -c 'status=ok' driver.txt)"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --json served.json
echo "served_rc=$?"
"$GADS" status --lcm-url "$URL" --json > after.json
"$GADS" status --lcm-url "$URL" > after.txt
kill -INT $D; wait $D; echo "driver_rc=$?"
stop_gadsd
)SH");
  const std::string out = Out("daemon_kill");
  const std::string driver = Read(dir_ + "/driver.txt");
  ASSERT_EQ(rc, 0) << out << driver << Read(dir_ + "/gadsd.log");
  EXPECT_NE(out.find("gadsd_killed_rc=137"), std::string::npos) << out;

  // The blocked `gads send`: exit 1, one line saying what happened and what to do.
  EXPECT_NE(out.find("lost_rc=1"), std::string::npos) << out;
  const std::string lost = Read(dir_ + "/lost.err");
  EXPECT_NE(lost.find("gads send: no answer on GADS_PLAN within 8 s (--timeout): gadsd's "
                      "heartbeat on GADS_STATUS stopped"),
            std::string::npos)
      << lost;
  EXPECT_NE(lost.find("gadsd died or was killed before answering; restart gadsd"),
            std::string::npos)
      << lost;
  EXPECT_EQ(Read(dir_ + "/lost.json"), "");

  // The streaming driver: frames lost with the daemon are reported one by
  // one with the reason; the restarted daemon answers the ones after.
  EXPECT_NE(driver.find("died or was killed before answering"), std::string::npos) << driver;
  EXPECT_NE(out.find("driver_rc=1"), std::string::npos) << out;  // some frames unanswered
  std::smatch m;
  ASSERT_TRUE(std::regex_search(driver, m, std::regex(
      R"(driver: sent (\d+), executed \d+ \(log executor\), ok (\d+), dropped \d+, other 0, unanswered (\d+))")))
      << driver;
  std::smatch served;
  ASSERT_TRUE(std::regex_search(out, served, std::regex(R"(driver_ok_before_restart=(\d+) after=(\d+))")))
      << out;
  EXPECT_GT(std::stoi(served[2]), std::stoi(served[1])) << out << driver;
  EXPECT_GE(std::stoi(m[2]), 1) << driver;
  EXPECT_GE(std::stoi(m[3]), 1) << driver;
  EXPECT_EQ(Count(driver, "unanswered robot=drv"), std::stoi(m[3])) << driver;

  // The next `gads send` is served by the new instance...
  EXPECT_NE(out.find("served_rc=0"), std::string::npos) << out;
  EXPECT_EQ(ReadJson(dir_ + "/served.json")["status"], "ok");
  // ... which `gads status` shows as a restart.
  const nlohmann::json before = ReadJson(dir_ + "/before.json");
  const nlohmann::json after = ReadJson(dir_ + "/after.json");
  ASSERT_TRUE(before.is_object() && after.is_object());
  EXPECT_GT(after["start_utime"].get<std::int64_t>(), before["start_utime"].get<std::int64_t>());
  EXPECT_LT(after["uptime_s"].get<double>(),
            (after["start_utime"].get<std::int64_t>() - before["start_utime"].get<std::int64_t>()) / 1e6);
  EXPECT_NE(after["config_digest"], before["config_digest"]);  // fast.yaml now
  // The new instance planned the driver's frame and the served send.
  EXPECT_GE(after["frames_ok"].get<int>(), 2) << after.dump();
  const std::string text = Read(dir_ + "/after.txt");
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(^gadsd \d+\.\d+\.\d+ \(git \S+\), started \d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} \(up )")))
      << text;
  EXPECT_NE(out.find("gadsd_rc=0"), std::string::npos) << out;
}

// ------------------------------------------------------------ bad configs

using ShellRun = testing::CommandRun;

// Runs `command` with sh in `dir`, stdout and stderr together.
ShellRun Shell(const std::string& dir, const std::string& command) {
  return testing::RunCommand("cd '" + dir + "' && " + command);
}

int FilesIn(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

// A malformed, missing or invalid config stops gadsd before it opens the
// bus: exit 2, one line naming the file (and line or key), no file written.
// memq:// keeps a gadsd that wrongly started off the network; `timeout`
// ends it.
TEST(GadsdConfigFault, MalformedMissingOrInvalidConfigExitsTwoNamingTheFile) {
  const std::string dir = testing::TempDir() + "/gadsd_config_fault";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/malformed.yaml") << "daemon:\n  planning_threads: [1,\n";
  std::ofstream(dir + "/invalid.yaml") << "daemon:\n  session_timeout: 0\n";
  std::ofstream(dir + "/unknown.yaml") << "daemon:\n  sesion_timeout: 5\n";
  struct Case {
    std::string config, expect;
  };
  for (const Case& c : {Case{"malformed.yaml", "malformed.yaml: YAML syntax error at line 3"},
                        Case{"missing.yaml", "missing.yaml"},
                        Case{"invalid.yaml", "invalid.yaml: invalid config: daemon.session_timeout = 0"},
                        Case{"unknown.yaml", "unknown key 'daemon.sesion_timeout'"}}) {
    const int before = FilesIn(dir);
    const ShellRun r = Shell(dir, std::string("timeout 20 '") + GADS_GADSD_BIN + "' --config " +
                                 c.config + " --lcm-url memq://");
    EXPECT_EQ(r.code, 2) << c.config << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.config << ": " << r.out;
    EXPECT_LE(Count(r.out, "\n"), 2) << c.config << ": " << r.out;
    EXPECT_EQ(FilesIn(dir), before) << c.config << ": gadsd wrote a file";
  }
}

}  // namespace
}  // namespace gads
