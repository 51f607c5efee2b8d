// The gadsd YAML config: planner: and daemon: sections, validation naming
// file and key, dump round trip and digest.
#include <fstream>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/daemon/daemon_config.h"
#include "test_util.h"

namespace gads {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// What gadsd does with --config: the whole file, then its planner and
// daemon sections validated.
GadsdConfig ReadGadsd(const std::string& path) {
  return yaml::ValidGadsdConfigOf(config::ReadConfigFile(path), path);
}

std::string ErrorOf(const std::string& text) {
  try {
    ReadGadsd(Write("bad.yaml", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DaemonConfig, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(DaemonConfig{}.IsValid(&error)) << error;
  EXPECT_TRUE(GadsdConfig{}.IsValid(&error)) << error;
  EXPECT_EQ(DaemonConfig{}.depth_channel, "GADS_DEPTH");
}

TEST(DaemonConfig, ReadsBothSections) {
  const std::string path = Write("gadsd.yaml",
                                 "planner:\n  k: 4\n  method: top-down\n  gripper:\n    max_opening: 0.07\n"
                                 "daemon:\n  lcm_url: memq://\n  planning_threads: 2\n"
                                 "  max_frame_bytes: 1048576\n  shutdown_grace: 0.25\n  session_timeout: 5\n");
  const GadsdConfig c = ReadGadsd(path);
  EXPECT_EQ(c.planner.k, 4);
  EXPECT_EQ(c.planner.method, Method::kTopDown);
  EXPECT_DOUBLE_EQ(c.planner.gripper.max_opening, 0.07);
  EXPECT_EQ(c.daemon.lcm_url, "memq://");
  EXPECT_EQ(c.daemon.planning_threads, 2);
  EXPECT_EQ(c.daemon.max_frame_bytes, 1048576);
  EXPECT_DOUBLE_EQ(c.daemon.shutdown_grace, 0.25);
  EXPECT_DOUBLE_EQ(c.daemon.session_timeout, 5.0);
  EXPECT_EQ(c.daemon.heartbeat_period, 1.0);  // default kept
  EXPECT_EQ(c.daemon.limits().max_frame_bytes, 1048576);
}

TEST(DaemonConfig, ErrorsNameFileAndKey) {
  std::string e = ErrorOf("daemon:\n  planing_threads: 2\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("daemon.planing_threads"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  planning_threads: 0\n");
  EXPECT_NE(e.find("daemon.planning_threads = 0"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  shutdown_grace: 2\n");
  EXPECT_NE(e.find("shutdown_grace"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  depth_channel: 'A.B'\n");
  EXPECT_NE(e.find("depth_channel"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  log_level: loud\n");
  EXPECT_NE(e.find("log_level"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  max_frame_bytes: lots\n");
  EXPECT_NE(e.find("daemon.max_frame_bytes"), std::string::npos) << e;
  e = ErrorOf("planner:\n  k: 0\n");
  EXPECT_NE(e.find("planner.k"), std::string::npos) << e;
  e = ErrorOf("daemon: {}\nk: 3\n");
  EXPECT_NE(e.find("unknown top-level key 'k' (expected planner, daemon, sim)"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  heartbeat_perod: 2\n");
  EXPECT_NE(e.find("unknown key 'daemon.heartbeat_perod'"), std::string::npos) << e;
  e = ErrorOf("sim:\n  camera: {fxx: 1}\n");
  EXPECT_NE(e.find("unknown key 'sim.camera.fxx'"), std::string::npos) << e;
  e = ErrorOf("daemon:\n  session_timeout: 0\n");
  EXPECT_NE(e.find("daemon.session_timeout = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.05, 86400] s"), std::string::npos) << e;
  e = ErrorOf("daemon: [1, 2]\n");
  EXPECT_NE(e.find("daemon"), std::string::npos) << e;
}

TEST(DaemonConfig, DumpRoundTripsAndDigestTracksChanges) {
  GadsdConfig c;
  c.planner.k = 5;
  c.daemon.max_robots = 3;
  const std::string text = yaml::DumpGadsdConfig(c);
  EXPECT_NE(text.find("max_robots: 3"), std::string::npos) << text;
  const GadsdConfig back = ReadGadsd(Write("dump.yaml", text));
  EXPECT_EQ(back.planner.k, 5);
  EXPECT_EQ(back.daemon.max_robots, 3);
  EXPECT_EQ(ConfigDigest(back), ConfigDigest(c));
  EXPECT_EQ(ConfigDigest(c).size(), 16u);
  GadsdConfig d = c;
  d.daemon.max_robots = 4;
  EXPECT_NE(ConfigDigest(d), ConfigDigest(c));
}

// The one config file: gadsd checks but ignores the simulator's section,
// and reads a planner-only file (deploy/primesense.yaml) as its planner.
TEST(DaemonConfig, AcceptsTheSimSectionAndPlannerOnlyFiles) {
  const GadsdConfig c = ReadGadsd(
      Write("with_sim.yaml", "daemon:\n  max_robots: 2\nsim:\n  camera: {z_far: 3.5}\n"));
  EXPECT_EQ(c.daemon.max_robots, 2);
  const GadsdConfig flat = ReadGadsd(std::string(GADS_SOURCE_DIR) + "/deploy/primesense.yaml");
  EXPECT_TRUE(flat.planner.scene.self_mask.has_value());
  EXPECT_EQ(ReadGadsd(Write("flat.yaml", "k: 3\n")).planner.k, 3);
}

// DaemonSection (LCM-free, gads::config) spells the channel defaults out;
// they must stay lcm_client's.
TEST(DaemonConfig, ChannelDefaultsAreTheProtocolChannels) {
  EXPECT_EQ(DaemonConfig{}.depth_channel, kDepthChannel);
  EXPECT_EQ(DaemonConfig{}.plan_channel, kPlanChannel);
  EXPECT_EQ(DaemonConfig{}.status_channel, kStatusChannel);
}

TEST(DaemonConfig, EmptyFileGivesDefaults) {
  const GadsdConfig c = ReadGadsd(Write("empty.yaml", ""));
  EXPECT_EQ(ConfigDigest(c), ConfigDigest(GadsdConfig{}));
}

}  // namespace
}  // namespace gads
