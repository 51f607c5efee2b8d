#pragma once
/// @file
/// The multi-process test harness of the daemon tests: sh scripts that run
/// gadsd, `gads`, gads-driver (and gads-sim where built) as processes over
/// udpm:// inside a private network namespace (unshare -n, multicast routed
/// over loopback only), and a fixture with a synthetic frame on disk.
/// Needs the compile definitions GADS_GADSD_BIN, GADS_CLI_BIN and
/// GADS_DRIVER_BIN (GADS_SIM_BIN optional).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "daemon_test_util.h"
#include "gads/core/depth_io.h"

#ifndef GADS_SIM_BIN
#define GADS_SIM_BIN ""
#endif

namespace gads::testing {

/// True when this process may make a network namespace (`unshare -n`).
inline bool NamespacesAvailable() {
  static const bool ok = std::system("unshare -n true >/dev/null 2>&1") == 0;
  return ok;
}

#define REQUIRE_NETNS()                                                                \
  if (!::gads::testing::NamespacesAvailable()) {                                       \
    GTEST_SKIP() << "`unshare -n` is not permitted here: skipping the udpm:// "        \
                    "multi-process test (it never multicasts outside a namespace)";    \
  }

/// The whole file at `path` ("" when it cannot be read).
inline std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `body` with sh inside a new network namespace whose loopback carries
/// multicast; $URL, $GADSD, $GADS, $DRIVER, $SIM and $DIR are set, and the
/// shell functions below are defined. Output goes to DIR/<name>.out.
/// Returns the script's exit status (-1 when killed, e.g. by the timeout).
///   start_gadsd [ARGS]    gadsd with DIR/gadsd.yaml (log: DIR/gadsd.log,
///                         appended), $GADSD_PID; returns once it answers
///                         `gads status`
///   wait_file F           until F is not empty
///   wait_planned N        until the daemon has planned N frames
///   wait_status REGEX [TRIES]  until `gads status --json` matches REGEX
///                         (grep -E; about 2 tries a second while gadsd runs)
///   stop_gadsd            SIGTERM and wait; prints gadsd_rc=...
inline int RunInNamespace(const std::string& dir, const std::string& name,
                          const std::string& body, int timeout_s = 120) {
  const std::string script = dir + "/" + name + ".sh";
  std::ofstream(script) << "set -u\n"
                        << "ip link set lo up\n"
                        << "ip link set lo multicast on\n"
                        << "ip route add 224.0.0.0/4 dev lo\n"
                        << "URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'\n"
                        << "GADSD='" << GADS_GADSD_BIN << "'\n"
                        << "GADS='" << GADS_CLI_BIN << "'\n"
                        << "DRIVER='" << GADS_DRIVER_BIN << "'\n"
                        << "SIM='" << GADS_SIM_BIN << "'\n"
                        << "DIR='" << dir << "'\n"
                        << "cd \"$DIR\"\n"
                        << "start_gadsd() {\n"
                        << "  \"$GADSD\" --config \"$DIR/gadsd.yaml\" --lcm-url \"$URL\" \"$@\" "
                           ">> \"$DIR/gadsd.log\" 2>&1 &\n"
                        << "  GADSD_PID=$!\n"
                        << "  \"$GADS\" status --lcm-url \"$URL\" --timeout 10 > \"$DIR/status.txt\" "
                           "|| { echo 'gadsd did not come up'; cat \"$DIR/gadsd.log\"; exit 90; }\n"
                        << "}\n"
                        << "wait_file() {  # until $1 is not empty (a subscriber got a message)\n"
                        << "  i=0; until [ -s \"$1\" ]; do i=$((i + 1)); [ $i -lt 200 ] || "
                           "{ echo \"$1 stayed empty\"; return 1; }; sleep 0.05; done\n"
                        << "}\n"
                        << "wait_planned() {  # until the daemon has planned $1 frames\n"
                        << "  i=0; until \"$GADS\" status --lcm-url \"$URL\" --timeout 2 --json | "
                           "grep -q \"\\\"frames_planned\\\": $1,\"; do i=$((i + 1)); "
                           "[ $i -lt 100 ] || { echo \"never planned $1\"; return 1; }; done\n"
                        << "}\n"
                        << "wait_status() {  # until `gads status --json` matches $1\n"
                        << "  i=0; until \"$GADS\" status --lcm-url \"$URL\" --timeout 2 --json | "
                           "grep -Eq \"$1\"; do i=$((i + 1)); "
                           "[ $i -lt \"${2:-100}\" ] || { echo \"status never matched $1\"; "
                           "return 1; }; done\n"
                        << "}\n"
                        << "stop_gadsd() {\n"
                        << "  kill -TERM $GADSD_PID; wait $GADSD_PID; echo \"gadsd_rc=$?\"\n"
                        << "}\n"
                        << body << "\n";
  const std::string out = dir + "/" + name + ".out";
  const std::string cmd = "timeout -k 5 " + std::to_string(timeout_s) + " unshare -n sh '" +
                          script + "' > '" + out + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// A config whose plans take a few seconds (one worker, 640 x 480 views,
/// stride 2: about 2.5 s for either test frame on an idle core): a plan
/// stays in flight long enough for a test to act while it runs, and is
/// short enough to wait for.
inline GadsdConfig FewSecondsPlannerConfig() {
  GadsdConfig config = TestConfig();
  config.planner.num_workers = 1;
  config.planner.reprojection.width = 640;
  config.planner.reprojection.height = 480;
  config.planner.model.layout.stride = 2;
  config.daemon.log_level = "info";
  config.daemon.heartbeat_period = 0.2;
  return config;
}

/// A config whose plans take half a minute (one worker, full-size views, a
/// big CEM, stride 1): a plan is still running whatever a test does
/// meanwhile. Pair it with a full-size frame (WriteBigFrame()).
inline GadsdConfig SlowPlannerConfig() {
  GadsdConfig config = TestConfig();
  config.planner.num_workers = 1;
  config.planner.reprojection.width = 640;
  config.planner.reprojection.height = 480;
  config.planner.gads_cem = CemConfig{48, 16, 2, 4, 0.5};
  config.planner.smoothed_normals.m = 48;
  config.planner.model.layout.stride = 1;
  config.daemon.log_level = "info";
  config.daemon.heartbeat_period = 0.2;
  return config;
}

/// Test data in a fresh temp folder: a synthetic frame (depth.npy float32,
/// intrinsics.json, pose.json) and a fast gadsd.yaml (info log, 0.2 s
/// heartbeat).
class DaemonProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir();
    // Start clean: scripts wait for files to become non-empty.
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    frame_ = TestFrame();
    WriteDepthMap(dir_ + "/depth.npy", frame_.image.depth);
    WriteIntrinsics(dir_ + "/intrinsics.json", frame_.image.intrinsics);
    WritePose(dir_ + "/pose.json", frame_.X_WC);
    GadsdConfig config = TestConfig();
    config.daemon.log_level = "info";
    config.daemon.heartbeat_period = 0.2;
    WriteConfig(config);
  }
  void WriteConfig(const GadsdConfig& config, const std::string& name = "gadsd.yaml") {
    std::ofstream(dir_ + "/" + name) << yaml::DumpGadsdConfig(config);
  }
  std::string Out(const std::string& name) const { return Read(dir_ + "/" + name + ".out"); }
  /// A full-size (640 x 480) frame: big.npy + big_intrinsics.json (pose.json
  /// fits it too).
  void WriteBigFrame() {
    const SyntheticFrame big = TestFrame(DefaultSyntheticIntrinsics());
    WriteDepthMap(dir_ + "/big.npy", big.image.depth);
    WriteIntrinsics(dir_ + "/big_intrinsics.json", big.image.intrinsics);
  }

  std::string dir_;
  SyntheticFrame frame_;
};

}  // namespace gads::testing
