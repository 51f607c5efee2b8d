#include <cmath>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "gads/yaml/config_yaml.h"
#include "test_util.h"

namespace gads {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text) {
  try {
    yaml::ReadPlannerConfigFile(WriteFile("c.yaml", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlannerYaml, ReadsNestedValuesOverDefaults) {
  const auto config = yaml::ReadPlannerConfigFile(WriteFile("ok.yaml",
      "method: cem-random\nk: 3\nseed: 42\ngads_cem: {c: 10}\n"
      "gripper:\n  max_opening: 0.1\n  palm_width: 0.14\n"
      "scene:\n  table:\n    workspace: {min: [-0.3, -0.3, -0.01], max: [0.3, 0.3, 0.4]}\n"));
  EXPECT_EQ(config.method, Method::kCemRandom);
  EXPECT_EQ(config.k, 3);
  EXPECT_EQ(config.seed, 42u);
  EXPECT_EQ(config.gads_cem.c, 10);
  EXPECT_EQ(config.gads_cem.m, 12);  // default kept
  EXPECT_DOUBLE_EQ(config.gripper.max_opening, 0.1);
  ASSERT_TRUE(config.scene.table.workspace.has_value());
  EXPECT_DOUBLE_EQ(config.scene.table.workspace->max_B.z(), 0.4);
}

// A camera preset sets the range and the filter's noise before the file's own keys.
TEST(PlannerYaml, ACameraPresetComesBeforeTheFilesKeys) {
  const auto config = yaml::ReadPlannerConfigFile(
      WriteFile("cam.yaml", "scene:\n  camera: realsense-d435\n  range: {z_max: 2.0}\n"));
  EXPECT_EQ(config.scene.camera, "realsense-d435");
  EXPECT_DOUBLE_EQ(config.scene.range.z_min, 0.2);  // the preset's
  EXPECT_DOUBLE_EQ(config.scene.range.z_max, 2.0);  // the file's
  EXPECT_DOUBLE_EQ(config.scene.filter.noise_at_1m, 0.0024);
  // The key order in the file does not matter.
  const auto later = yaml::ReadPlannerConfigFile(
      WriteFile("cam2.yaml", "planner:\n  scene:\n    range: {z_max: 2.0}\n    camera: phoxi-m\n"));
  EXPECT_DOUBLE_EQ(later.scene.range.z_min, 0.45);
  EXPECT_DOUBLE_EQ(later.scene.range.z_max, 2.0);
  // An explicit camera replaces the file's.
  const YAML::Node node = YAML::Load("scene: {camera: phoxi-m}");
  EXPECT_DOUBLE_EQ(yaml::PlannerConfigFromNode(node, "", "primesense").scene.range.z_min, 0.5);
  const std::string unknown = ErrorOf("scene: {camera: kinect-v9}\n");
  EXPECT_NE(unknown.find("camera preset 'kinect-v9' is unknown; expected one of: primesense, kinect-v1, "
                         "realsense-d435"),
            std::string::npos)
      << unknown;
}

TEST(PlannerYaml, AcceptsAPlannerSection) {
  const auto config = yaml::ReadPlannerConfigFile(WriteFile("s.yaml", "planner:\n  k: 7\n"));
  EXPECT_EQ(config.k, 7);
}

TEST(PlannerYaml, AFileOfOtherSectionsGivesTheDefaults) {
  // A daemon:-only or sim:-only file is a sectioned file without planner:
  // (gads::config::ReadConfigFile accepts it too): the default planner.
  EXPECT_EQ(ErrorOf("daemon:\n  max_robots: 4\n"), "");
  EXPECT_EQ(ErrorOf("sim:\n  picture_size: 100\n"), "");
  EXPECT_EQ(yaml::ReadPlannerConfigFile(WriteFile("d.yaml", "daemon: {}\n")).k, PlannerConfig{}.k);
  EXPECT_EQ(yaml::ReadPlannerConfigFile(WriteFile("ds.yaml", "sim: {}\nplanner: {k: 6}\n")).k, 6);
  EXPECT_EQ(yaml::ConfigSectionNames(), (std::vector<std::string>{"planner", "daemon", "sim"}));
  // Without a section name the file is planner-only: its keys are checked.
  EXPECT_NE(ErrorOf("deamon: {}\n").find("unknown key 'deamon'"), std::string::npos)
      << ErrorOf("deamon: {}\n");
}

TEST(PlannerYaml, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_NE(ErrorOf("kk: 3\n").find("unknown key 'kk'"), std::string::npos);
  EXPECT_NE(ErrorOf("gads_cem: {q: 1}\n").find("'gads_cem.q'"), std::string::npos);
}

// A list, mapping or null key threw YAML::BadConversion, which is no
// InputError: `gadsd --config` and `gads plan --config` aborted
// (std::terminate) instead of naming the problem. Found while writing the
// tests/fuzz yaml_config target; its reproducers are in
// tests/fuzz/regressions/yaml_config/.
TEST(PlannerYaml, NonScalarKeysAreInputErrors) {
  EXPECT_NE(ErrorOf("? [a, b]\n: 1\n").find("config: every key must be a name; got a list as a key"),
            std::string::npos) << ErrorOf("? [a, b]\n: 1\n");
  EXPECT_NE(ErrorOf("gads_cem:\n  ? {c: 1}\n  : 2\n")
                .find("gads_cem: every key must be a name; got a mapping as a key"),
            std::string::npos) << ErrorOf("gads_cem:\n  ? {c: 1}\n  : 2\n");
  EXPECT_NE(ErrorOf("planner:\n  ~: 1\n").find("planner: every key must be a name; got null"),
            std::string::npos) << ErrorOf("planner:\n  ~: 1\n");
}

TEST(PlannerYaml, OutOfRangeAndBadTypesNameTheKey) {
  EXPECT_NE(ErrorOf("k: 0\n").find("k = 0"), std::string::npos) << ErrorOf("k: 0\n");
  EXPECT_NE(ErrorOf("gads_cem: {p: 1.5}\n").find("gads_cem.p = 1.5"), std::string::npos)
      << ErrorOf("gads_cem: {p: 1.5}\n");
  EXPECT_NE(ErrorOf("k: three\n").find("k: expected an integer"), std::string::npos) << ErrorOf("k: three\n");
  EXPECT_NE(ErrorOf("method: best\n").find("method 'best' is unknown"), std::string::npos);
  EXPECT_NE(ErrorOf("k: [\n").find("syntax error"), std::string::npos);
}

TEST(PlannerYaml, SelectionKeys) {
  const auto config = yaml::ReadPlannerConfigFile(
      WriteFile("sel.yaml", "selection_view_scale: 0.5\ndirection_score: centres\n"));
  EXPECT_DOUBLE_EQ(config.selection_view_scale, 0.5);
  EXPECT_EQ(config.direction_score, DirectionScore::kCentres);
  const std::string dump = yaml::DumpPlannerConfig(PlannerConfig{});
  EXPECT_NE(dump.find("direction_score: entries"), std::string::npos) << dump;
  EXPECT_NE(ErrorOf("direction_score: best\n").find("direction_score"), std::string::npos)
      << ErrorOf("direction_score: best\n");
  EXPECT_NE(ErrorOf("selection_view_scale: 2\n").find("selection_view_scale = 2"), std::string::npos)
      << ErrorOf("selection_view_scale: 2\n");
}

TEST(PlannerYaml, AlternativesKeys) {
  const auto config = yaml::ReadPlannerConfigFile(
      WriteFile("alt.yaml", "alternatives: {count: 4, min_separation: 0.25}\n"));
  EXPECT_EQ(config.alternatives.count, 4);
  EXPECT_DOUBLE_EQ(config.alternatives.min_separation, 0.25);
  const std::string dump = yaml::DumpPlannerConfig(PlannerConfig{});
  EXPECT_NE(dump.find("alternatives:"), std::string::npos) << dump;
  EXPECT_NE(dump.find("  min_separation: 0.3"), std::string::npos) << dump;
  EXPECT_NE(ErrorOf("alternatives: {count: 99}\n").find("alternatives.count = 99"), std::string::npos)
      << ErrorOf("alternatives: {count: 99}\n");
  EXPECT_NE(ErrorOf("alternatives: {cuont: 1}\n").find("unknown key 'alternatives.cuont'"), std::string::npos)
      << ErrorOf("alternatives: {cuont: 1}\n");
}

TEST(PlannerYaml, CollisionKeysAndPregraspDistance) {
  const auto config = yaml::ReadPlannerConfigFile(WriteFile("coll.yaml",
      "gripper: {pregrasp_distance: 0.12}\n"
      "collision: {enabled: false, clearance: 0.004, table_band: 0.006, table_tolerance: 0.002,\n"
      "            opening_margin: 0.0, unknown_space: occupied, shadow_margin: 0.02,\n"
      "            min_points: 3, candidate_factor: 6}\n"));
  EXPECT_DOUBLE_EQ(config.gripper.pregrasp_distance, 0.12);
  EXPECT_FALSE(config.collision.enabled);
  EXPECT_DOUBLE_EQ(config.collision.clearance, 0.004);
  EXPECT_DOUBLE_EQ(config.collision.table_band, 0.006);
  EXPECT_DOUBLE_EQ(config.collision.table_tolerance, 0.002);
  EXPECT_DOUBLE_EQ(config.collision.opening_margin, 0.0);
  EXPECT_EQ(config.collision.unknown_space, UnknownSpace::kOccupied);
  EXPECT_DOUBLE_EQ(config.collision.shadow_margin, 0.02);
  EXPECT_EQ(config.collision.min_points, 3);
  EXPECT_EQ(config.collision.candidate_factor, 6);
  const std::string dump = yaml::DumpPlannerConfig(PlannerConfig{});
  EXPECT_NE(dump.find("unknown_space: free"), std::string::npos) << dump;
  EXPECT_NE(dump.find("pregrasp_distance: 0.1"), std::string::npos) << dump;
  EXPECT_NE(ErrorOf("collision: {clearence: 0.1}\n").find("unknown key 'collision.clearence'"), std::string::npos)
      << ErrorOf("collision: {clearence: 0.1}\n");
  EXPECT_NE(ErrorOf("collision: {unknown_space: maybe}\n").find("collision.unknown_space"), std::string::npos)
      << ErrorOf("collision: {unknown_space: maybe}\n");
  EXPECT_NE(ErrorOf("collision: {clearance: -1}\n").find("collision.clearance = -1"), std::string::npos)
      << ErrorOf("collision: {clearance: -1}\n");
  EXPECT_NE(ErrorOf("gripper: {pregrasp_distance: 0}\n").find("gripper.pregrasp_distance = 0"), std::string::npos)
      << ErrorOf("gripper: {pregrasp_distance: 0}\n");
}

TEST(PlannerYaml, DumpRoundTrips) {
  PlannerConfig original;
  original.k = 4;
  original.method = Method::kTopDown;
  original.scene.table.workspace = WorkspaceBox{};
  const std::string text = yaml::DumpPlannerConfig(original);
  EXPECT_NE(text.find("gads_cem:"), std::string::npos);
  const auto back = yaml::ReadPlannerConfigFile(WriteFile("dump.yaml", text));
  EXPECT_EQ(back.k, 4);
  EXPECT_EQ(back.method, Method::kTopDown);
  EXPECT_TRUE(back.scene.table.workspace.has_value());
  EXPECT_EQ(yaml::DumpPlannerConfig(back), text);
}

}  // namespace
}  // namespace gads

namespace gads {
namespace {

TEST(PlannerYaml, ShippedDeployConfigsAreValid) {
  const auto config = yaml::ReadPlannerConfigFile(std::string(GADS_SOURCE_DIR) + "/deploy/primesense.yaml");
  // The fingers' self mask in C, no workspace box.
  ASSERT_TRUE(config.scene.self_mask.has_value());
  EXPECT_GT(config.scene.self_mask->min_C.y(), 0.1);
  EXPECT_FALSE(config.scene.table.workspace.has_value());
}

}  // namespace
}  // namespace gads

namespace gads {
namespace {

// Dumps print numbers shortest-round-trip: 0.1, not 0.10000000000000001.
TEST(YamlNumbers, ShortestTextThatReadsBackExactly) {
  EXPECT_EQ(yaml::FormatNumber(0.1), "0.1");
  EXPECT_EQ(yaml::FormatNumber(0.1f), "0.1");
  EXPECT_EQ(yaml::FormatNumber(1.0), "1");
  EXPECT_EQ(yaml::FormatNumber(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(yaml::FormatNumber(std::numeric_limits<double>::infinity()), ".inf");
  EXPECT_EQ(yaml::FormatNumber(-std::numeric_limits<double>::infinity()), "-.inf");
  EXPECT_EQ(yaml::FormatNumber(std::nan("")), ".nan");
  for (const double x : {0.1, 1.0 / 3.0, 6.02214076e23, 5e-324, 0.085, -0.0, M_PI / 7}) {
    const double back = YAML::Load(yaml::FormatNumber(x)).as<double>();
    EXPECT_EQ(back, x) << yaml::FormatNumber(x);
  }
  EXPECT_TRUE(std::isinf(YAML::Load(yaml::FormatNumber(-HUGE_VAL)).as<double>()));
}

TEST(YamlNumbers, PlannerDumpHasNoFloatNoise) {
  const std::string dump = yaml::DumpPlannerConfig(PlannerConfig{});
  EXPECT_NE(dump.find("pregrasp_distance: 0.1\n"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("00000000"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("99999999"), std::string::npos) << dump;
}

}  // namespace
}  // namespace gads
