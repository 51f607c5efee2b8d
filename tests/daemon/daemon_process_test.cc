// Multi-process tests over udpm://: gadsd, `gads send/watch/status`,
// gads-driver, the Java and Lua example clients, lcm-logger/lcm-logplayer.
// Every test runs its processes inside a private network namespace
// (unshare -n, multicast routed over loopback only) and skips when the
// machine does not allow that.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "daemon_process_util.h"
#include "daemon_test_util.h"
#include "gads/core/depth_io.h"
#include "gads/grasp_command_t.hpp"

namespace gads {
namespace {

using testing::DaemonProcess;
using testing::Read;
using testing::RunInNamespace;

// JSON equality up to floating-point rounding (poses travel as quaternions).
::testing::AssertionResult JsonNear(const nlohmann::json& a, const nlohmann::json& b,
                                    const std::string& path = "") {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(y))) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << path << ": " << x << " != " << y;
  }
  if (a.type() != b.type()) return ::testing::AssertionFailure() << path << ": types differ";
  if (a.is_object()) {
    if (a.size() != b.size()) return ::testing::AssertionFailure() << path << ": key sets differ";
    for (const auto& [k, v] : b.items()) {
      if (!a.contains(k)) return ::testing::AssertionFailure() << path << "." << k << " missing";
      auto r = JsonNear(a[k], v, path + "." + k);
      if (!r) return r;
    }
    return ::testing::AssertionSuccess();
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return ::testing::AssertionFailure() << path << ": lengths differ";
    for (size_t i = 0; i < a.size(); ++i) {
      auto r = JsonNear(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!r) return r;
    }
    return ::testing::AssertionSuccess();
  }
  if (a == b) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << path << ": " << a.dump() << " != " << b.dump();
}

std::map<std::int64_t, plan_t> PlansInLog(const std::string& path) {
  std::map<std::int64_t, plan_t> plans;
  ::lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  if (!log.good()) return plans;
  while (const ::lcm::LogEvent* e = log.readNextEvent()) {
    if (!ChannelPrefix(e->channel, kPlanChannel)) continue;
    plan_t p;
    if (p.decode(e->data, 0, e->datalen) == e->datalen) plans[p.request_id] = p;
  }
  return plans;
}

TEST_F(DaemonProcess, SendPrintsTheSameJsonAsOfflinePlan) {
  REQUIRE_NETNS();
  const int rc = RunInNamespace(dir_, "send", R"SH(
start_gadsd
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --seed 3 --json send.json
echo "send_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --seed 3 --encoding uint16 --zlib --prefix ARM2_ --robot arm2 --json send_zlib.json  # --prefix: the deprecated alias of --channel-prefix, kept working
echo "send_zlib_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json --method nonsense
echo "send_bad_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --seed 3 --roi 0,0,160,240 --json send_roi.json
echo "send_roi_rc=$?"
stop_gadsd
"$GADS" plan --config gadsd.yaml --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --seed 3 --json plan.json > /dev/null
echo "plan_rc=$?"
"$GADS" plan --config gadsd.yaml --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --seed 3 --roi 0,0,160,240 --json plan_roi.json > /dev/null
echo "plan_roi_rc=$?"
)SH");
  const std::string out = Out("send");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("send_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("send_zlib_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("send_bad_rc=2"), std::string::npos) << out;
  EXPECT_NE(out.find("gadsd_rc=0"), std::string::npos) << out;
  ASSERT_NE(out.find("plan_rc=0"), std::string::npos) << out;
  const auto sent = nlohmann::json::parse(Read(dir_ + "/send.json"));
  const auto offline = nlohmann::json::parse(Read(dir_ + "/plan.json"));
  EXPECT_EQ(sent["status"], "ok");
  for (const auto& [key, value] : offline.items()) {
    if (key == "timing_ms") continue;
    ASSERT_TRUE(sent.contains(key)) << key;
    if (key == "scene") {  // gads.plan_t does not carry it (docs/plan-json.md)
      EXPECT_TRUE(sent[key].is_null()) << sent[key].dump();
      continue;
    }
    EXPECT_TRUE(JsonNear(sent[key], value, key));
  }
  EXPECT_TRUE(sent.contains("daemon"));
  EXPECT_GT(sent["daemon"]["round_trip_ms"].get<double>(), 0);
  const auto zlib = nlohmann::json::parse(Read(dir_ + "/send_zlib.json"));
  EXPECT_EQ(zlib["status"], "ok");
  EXPECT_EQ(zlib["daemon"]["robot"], "arm2");
  // --roi travels as the frame's target mask: the daemon plans what `gads plan --roi` plans.
  ASSERT_NE(out.find("send_roi_rc=0"), std::string::npos) << out;
  ASSERT_NE(out.find("plan_roi_rc=0"), std::string::npos) << out;
  const auto sent_roi = nlohmann::json::parse(Read(dir_ + "/send_roi.json"));
  const auto offline_roi = nlohmann::json::parse(Read(dir_ + "/plan_roi.json"));
  EXPECT_EQ(offline_roi["status"], "ok");
  EXPECT_FALSE(JsonNear(offline_roi["grasps"], offline["grasps"], "grasps")) << "the roi changed nothing";
  for (const char* key : {"status", "approach", "grasps", "alternatives", "directions"}) {
    EXPECT_TRUE(JsonNear(sent_roi[key], offline_roi[key], key)) << key;
  }
}

TEST_F(DaemonProcess, TwoPhaseSendWatchAndStatus) {
  REQUIRE_NETNS();
  const int rc = RunInNamespace(dir_, "twophase", R"SH(
start_gadsd
"$GADS" watch --lcm-url "$URL" --channels '.*GADS_PLAN' 'GADS_STATUS' > watch.txt &
W=$!
wait_file watch.txt
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --camera-pose pose.json --second-sight depth.npy --second-sight-pose pose.json --json two.json
echo "send_rc=$?"
sleep 0.3
kill -INT $W; wait $W; echo "watch_rc=$?"
"$GADS" status --lcm-url "$URL" --timeout 5 > status_after.txt; echo "status_rc=$?"
"$GADS" status --lcm-url "$URL" --timeout 5 --json > status.json
"$GADS" status --lcm-url "$URL" --timeout 5 --json status_file.json; echo "status_file_rc=$?"
stop_gadsd
"$GADS" status --lcm-url "$URL" --timeout 0.5; echo "status_gone_rc=$?"
)SH");
  const std::string out = Out("twophase");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("send_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("watch_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("status_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("status_gone_rc=1"), std::string::npos) << out;
  const auto two = nlohmann::json::parse(Read(dir_ + "/two.json"));
  EXPECT_EQ(two["overview"]["status"], "ok");
  EXPECT_EQ(two["second_sight"]["status"], "ok");
  EXPECT_EQ(two["second_sight"]["stage"], "second_sight");
  EXPECT_EQ(two["overview"]["daemon"]["request_id"], two["second_sight"]["daemon"]["request_id"]);
  const std::string watch = Read(dir_ + "/watch.txt");
  EXPECT_NE(watch.find("GADS_PLAN robot=gads-send"), std::string::npos) << watch;
  EXPECT_NE(watch.find("stage=overview status=ok"), std::string::npos) << watch;
  EXPECT_NE(watch.find("stage=second_sight status=ok"), std::string::npos) << watch;
  EXPECT_NE(Read(dir_ + "/status_after.txt").find("planned 2 (ok 2)"), std::string::npos)
      << Read(dir_ + "/status_after.txt");
  const auto status = nlohmann::json::parse(Read(dir_ + "/status.json"));
  EXPECT_EQ(status["frames_ok"], 2);
  EXPECT_EQ(status["frames_rejected"], 0);
  // --json FILE as in gads plan/send (docs/cli.md); the daemon's version
  // carries the git describe of --version.
  EXPECT_NE(out.find("status_file_rc=0"), std::string::npos) << out;
  const auto status_file = nlohmann::json::parse(Read(dir_ + "/status_file.json"));
  EXPECT_EQ(status_file["frames_ok"], 2);
  EXPECT_NE(status_file["daemon_version"].get<std::string>().find("(git "), std::string::npos)
      << status_file["daemon_version"];
  EXPECT_NE(Read(dir_ + "/status_after.txt").find("gadsd 0."), std::string::npos);
}

TEST_F(DaemonProcess, SigtermDuringAPlanAnswersItAndExitsWithinASecond) {
  REQUIRE_NETNS();
  // A full-size frame and a slow planner: the plan takes seconds.
  WriteBigFrame();
  GadsdConfig config = testing::SlowPlannerConfig();
  config.daemon.heartbeat_period = 0.05;  // as TestConfig(): in_flight shows at once
  config.daemon.shutdown_grace = 0.3;
  WriteConfig(config);
  const int rc = RunInNamespace(dir_, "sigterm", R"SH(
start_gadsd
"$GADS" send --lcm-url "$URL" --depth big.npy --intrinsics big_intrinsics.json \
  --camera-pose pose.json --timeout 20 > sent.json 2> send.err &
S=$!
# Wait until the daemon is planning the frame (heartbeat shows it in flight).
i=0
until "$GADS" status --lcm-url "$URL" --timeout 2 --json | grep -q '"in_flight": 1'; do
  i=$((i + 1)); [ $i -lt 100 ] || { echo "frame never in flight"; break; }
done
T0=$(date +%s%N)
kill -TERM $GADSD_PID; wait $GADSD_PID; echo "gadsd_rc=$?"
T1=$(date +%s%N)
echo "exit_ms=$(( (T1 - T0) / 1000000 ))"
wait $S; echo "send_rc=$?"
)SH");
  const std::string out = Out("sigterm");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("gadsd_rc=0"), std::string::npos) << out;
  const auto pos = out.find("exit_ms=");
  ASSERT_NE(pos, std::string::npos) << out;
  const int exit_ms = std::stoi(out.substr(pos + 8));
  EXPECT_LT(exit_ms, 1000) << out;
  // The plan in flight was answered: SHUTTING_DOWN (exit 1) with the reason.
  EXPECT_NE(out.find("send_rc=1"), std::string::npos) << out << Read(dir_ + "/gadsd.log");
  EXPECT_NE(Read(dir_ + "/send.err").find("shutting_down"), std::string::npos)
      << Read(dir_ + "/send.err");
  EXPECT_NE(Read(dir_ + "/gadsd.log").find("1 plan(s) abandoned"), std::string::npos)
      << Read(dir_ + "/gadsd.log");
}

TEST_F(DaemonProcess, JavaAndLuaExampleClients) {
  REQUIRE_NETNS();
  std::string body = "start_gadsd\n";
#if GADS_HAVE_JAVA
  body += "java -cp '" + std::string(GADS_LCM_JAVA_JAR) + ":" + GADS_LCM_JAR + ":" +
          GADS_EXAMPLES_JAR +
          "' GadsSendExample --lcm-url \"$URL\" --depth depth.npy --intrinsics intrinsics.json "
          "> java.txt 2>&1\necho \"java_rc=$?\"\n";
#endif
  body += "LUA_PATH='" + std::string(GADS_LUA_DIR) + "/?.lua;" + GADS_LUA_DIR +
          "/?/init.lua;;' lua5.2 '" + GADS_LUA_EXAMPLE +
          "' --lcm-url \"$URL\" --depth depth.npy --intrinsics intrinsics.json --robot lua1 "
          "> lua.txt 2>&1\necho \"lua_rc=$?\"\nstop_gadsd\n";
  const int rc = RunInNamespace(dir_, "clients", body);
  const std::string out = Out("clients");
  ASSERT_EQ(rc, 0) << out;
  const std::string lua = Read(dir_ + "/lua.txt");
  EXPECT_NE(out.find("lua_rc=0"), std::string::npos) << out << lua;
  EXPECT_NE(lua.find("robot=lua1 status=ok method=gads"), std::string::npos) << lua;
  EXPECT_NE(lua.find("grasp position=["), std::string::npos) << lua;
#if GADS_HAVE_JAVA
  const std::string java = Read(dir_ + "/java.txt");
  EXPECT_NE(out.find("java_rc=0"), std::string::npos) << out << java;
  EXPECT_NE(java.find("robot=java-example status=ok method=gads"), std::string::npos) << java;
  EXPECT_NE(java.find("grasp position=["), std::string::npos) << java;
#else
  std::printf("javac/lcm.jar not found at configure time: Java client not tested\n");
#endif
}

TEST_F(DaemonProcess, ReplayOfARecordedSessionGivesTheSamePlans) {
  REQUIRE_NETNS();
  // Session 1: three requests with different seeds and methods, recorded.
  int rc = RunInNamespace(dir_, "record", R"SH(
start_gadsd
lcm-logger --lcm-url="$URL" -q -f session.lcm &
L=$!
wait_file session.lcm
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json --camera-pose pose.json \
  --request-id 11 --seed 1 --json /dev/null; echo "send11_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json --camera-pose pose.json \
  --request-id 12 --seed 2 --method cem-random --json /dev/null; echo "send12_rc=$?"
"$GADS" send --lcm-url "$URL" --depth depth.npy --intrinsics intrinsics.json \
  --request-id 13 --seed 3 --encoding uint16 --zlib --json /dev/null; echo "send13_rc=$?"
sleep 0.5
kill -INT $L; wait $L
stop_gadsd
)SH");
  std::string out = Out("record");
  ASSERT_EQ(rc, 0) << out;
  for (const char* s : {"send11_rc=0", "send12_rc=0", "send13_rc=0"}) {
    EXPECT_NE(out.find(s), std::string::npos) << out;
  }
  // Session 2, in a fresh namespace with a fresh daemon: replay only the
  // frames, record the new plans; then gads-driver replays the log too.
  rc = RunInNamespace(dir_, "replay", R"SH(
start_gadsd
lcm-logger --lcm-url="$URL" -q -c '.*GADS_PLAN|GADS_STATUS' -f replay.lcm &
L=$!
wait_file replay.lcm
lcm-logplayer --lcm-url="$URL" -e 'GADS_DEPTH' session.lcm; echo "player_rc=$?"
wait_planned 3 && echo "planned_3"
sleep 0.5
kill -INT $L; wait $L
"$DRIVER" --lcm-url "$URL" --log session.lcm --rate 5 --executor log --robot replayer > driver.txt
echo "driver_rc=$?"
stop_gadsd
)SH");
  out = Out("replay");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("player_rc=0"), std::string::npos) << out;
  EXPECT_NE(out.find("planned_3"), std::string::npos) << out;
  EXPECT_NE(out.find("driver_rc=0"), std::string::npos) << out << Read(dir_ + "/driver.txt");
  // The driver replays at 5 Hz: a frame may be superseded (DROPPED) while the
  // previous one is planned; every frame is answered.
  const std::string driver = Read(dir_ + "/driver.txt");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(driver, m, std::regex(
      R"(driver: sent 3, executed (\d+) \(log executor\), ok \d+, dropped (\d+), other 0, unanswered 0)")))
      << driver;
  EXPECT_GE(std::stoi(m[1]), 1) << driver;
  EXPECT_EQ(std::stoi(m[1]) + std::stoi(m[2]), 3) << driver;

  const auto original = PlansInLog(dir_ + "/session.lcm");
  const auto replayed = PlansInLog(dir_ + "/replay.lcm");
  ASSERT_EQ(original.size(), 3u);
  ASSERT_EQ(replayed.size(), 3u);
  for (const auto& [id, a] : original) {
    ASSERT_TRUE(replayed.count(id)) << id;
    const plan_t& b = replayed.at(id);
    EXPECT_EQ(a.status, plan_t::STATUS_OK) << a.message;
    EXPECT_EQ(b.status, a.status);
    EXPECT_EQ(b.method, a.method);
    EXPECT_EQ(b.seed, a.seed);
    EXPECT_EQ(b.direction_theta, a.direction_theta) << id;
    EXPECT_EQ(b.direction_phi, a.direction_phi) << id;
    EXPECT_EQ(b.direction_quality, a.direction_quality) << id;
    ASSERT_EQ(b.num_grasps, a.num_grasps);
    for (int i = 0; i < a.num_grasps; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_EQ(b.grasps[i].X_WG.position[j], a.grasps[i].X_WG.position[j]);
      for (int j = 0; j < 4; ++j) {
        EXPECT_EQ(b.grasps[i].X_WG.quaternion_wxyz[j], a.grasps[i].X_WG.quaternion_wxyz[j]);
      }
      EXPECT_EQ(b.grasps[i].width, a.grasps[i].width);
      EXPECT_EQ(b.grasps[i].quality, a.grasps[i].quality);
    }
    ASSERT_EQ(b.num_directions, a.num_directions);
    for (int i = 0; i < a.num_directions; ++i) {
      EXPECT_EQ(b.directions[i].quality, a.directions[i].quality);
    }
  }
  EXPECT_EQ(original.at(12).method, "cem-random");
}

TEST_F(DaemonProcess, DriverFromAFolderPublishesGraspCommands) {
  REQUIRE_NETNS();
  const std::string folder = dir_ + "/frames";
  std::filesystem::create_directories(folder);
  for (int i = 0; i < 3; ++i) {
    const auto f = testing::RenderFrame(
        testing::TestScene(), LookAtCamera({0.15 - 0.05 * i, -0.25, 0.55}, {0, 0, 0}),
        testing::SmallIntrinsics());
    WriteDepthMap(folder + "/depth_" + std::to_string(i) + ".npy", f.image.depth);
    WritePose(folder + "/pose_" + std::to_string(i) + ".json", f.X_WC);
  }
  WriteIntrinsics(folder + "/intrinsics.json", testing::SmallIntrinsics());
  const int rc = RunInNamespace(dir_, "driver", R"SH(
start_gadsd
lcm-logger --lcm-url="$URL" -q -c '.*GADS_GRASP_COMMAND|GADS_STATUS' -f commands.lcm &
L=$!
wait_file commands.lcm
"$DRIVER" --lcm-url "$URL" --folder frames --rate 2 --executor lcm --channel-prefix CELL1_ \
  --pregrasp-offset 0.08 > driver.txt
echo "driver_rc=$?"
sleep 0.3
kill -INT $L; wait $L
"$DRIVER" --folder frames --executor teleport; echo "bad_executor_rc=$?"
"$DRIVER" --lcm-url "$URL" --folder frames --rate 2 --reach-radius 0.001 > unreachable.txt
echo "unreachable_rc=$?"
"$DRIVER" --folder frames --reach-base 1,2; echo "bad_base_rc=$?"
stop_gadsd
)SH");
  const std::string out = Out("driver");
  const std::string driver = Read(dir_ + "/driver.txt");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("driver_rc=0"), std::string::npos) << out << driver;
  EXPECT_NE(out.find("bad_executor_rc=2"), std::string::npos) << out;
  EXPECT_NE(out.find("bad_base_rc=2"), std::string::npos) << out;
  // A 1 mm reach: neither a grasp nor its alternatives is reachable, nothing is executed.
  const std::string unreachable = Read(dir_ + "/unreachable.txt");
  EXPECT_NE(out.find("unreachable_rc=0"), std::string::npos) << out << unreachable;
  std::smatch u;
  ASSERT_TRUE(std::regex_search(unreachable, u, std::regex(
      R"(driver: sent 3, executed 0 \(log executor\), ok (\d+), .*, fallbacks 0, unreachable (\d+))")))
      << unreachable;
  EXPECT_EQ(u[1], u[2]) << unreachable;
  EXPECT_GE(std::stoi(u[2]), 1) << unreachable;
  EXPECT_NE(unreachable.find("within --reach-radius 0.001 m"), std::string::npos) << unreachable;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(driver, m, std::regex(
      R"(driver: sent 3, executed (\d+) \(lcm executor\), ok \d+, dropped (\d+), other 0, unanswered 0)")))
      << driver;
  const int executed = std::stoi(m[1]);
  EXPECT_GE(executed, 1) << driver;
  EXPECT_EQ(executed + std::stoi(m[2]), 3) << driver;
  ::lcm::LogFile log(dir_ + "/commands.lcm", "r");
  ASSERT_TRUE(log.good());
  int n = 0;
  while (const ::lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "GADS_STATUS") continue;
    EXPECT_EQ(e->channel, "CELL1_GADS_GRASP_COMMAND");
    grasp_command_t c;
    ASSERT_EQ(c.decode(e->data, 0, e->datalen), e->datalen);
    EXPECT_EQ(c.robot, "driver");
    EXPECT_TRUE(c.provisional);
    const Pose X_WG = LcmToPose(c.X_WG, "X_WG");
    const Pose X_WP = LcmToPose(c.X_WP, "X_WP");
    EXPECT_TRUE((X_WP.translation() - (X_WG.translation() - 0.08 * X_WG.linear().col(2)))
                    .isZero(1e-9));
    EXPECT_GT(c.width, 0);
    ++n;
  }
  EXPECT_EQ(n, executed);
}

}  // namespace
}  // namespace gads
