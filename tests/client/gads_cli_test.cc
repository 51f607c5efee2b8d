// The `gads` program end to end: synth -> view / seeds / plan / config, and
// its bad-input contract (exit 2, one line naming file, field, expectation).
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>  // flag constants only

#include "gads/core/depth_io.h"
#include "gads/core/image_codecs.h"
#include "test_util.h"

namespace gads {
namespace {

using CliRun = testing::CommandRun;

CliRun Gads(const std::string& args) {
  return testing::RunCommand(std::string(GADS_CLI) + " " + args);
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class GadsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each case as its own process, in
    // parallel, and each one writes the scene here.
    dir_ = new std::string(testing::TempDir() + "/cli_" + std::to_string(getpid()));
    const CliRun r = Gads("synth --out " + *dir_ + " --num-objects 6 --seed 4");
    ASSERT_EQ(r.code, 0) << r.out;
  }
  // The scene folder goes with the process: one per ctest case would pile up
  // in the temp directory (2.6 MB each).
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  static std::string In() {
    return "--depth " + *dir_ + "/depth.npy --intrinsics " + *dir_ + "/intrinsics.json";
  }
  static std::string* dir_;
};
std::string* GadsCli::dir_ = nullptr;

TEST_F(GadsCli, HelpOnEveryCommand) {
  for (const std::string cmd : {"", "synth", "view", "seeds", "plan", "config", "send", "watch", "status"}) {
    const CliRun r = Gads(cmd + " --help");
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
  }
}

TEST_F(GadsCli, ViewAtTheTopEqualsTheInputForAStraightDownCamera) {
  // The view re-projects the points the depth filter kept (scene.filter); without it, every
  // input point.
  const std::string unfiltered = *dir_ + "/unfiltered.yaml";
  std::ofstream(unfiltered) << "scene:\n  filter:\n    mixed_pixels: false\n    min_speckle_pixels: 0\n";
  const std::string out = *dir_ + "/top.npy";
  const CliRun r = Gads("view " + In() + " --theta 0 --phi 0 --config " + unfiltered + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const cv::Mat input = ReadDepthMap(*dir_ + "/depth.npy", DepthReadOptions{});
  const cv::Mat view = ReadDepthMap(out, DepthReadOptions{});
  ASSERT_EQ(view.size(), input.size());
  int compared = 0;
  for (int v = 0; v < input.rows; ++v) {
    for (int u = 0; u < input.cols; ++u) {
      if (input.at<float>(v, u) <= 0) continue;
      ASSERT_NEAR(view.at<float>(v, u), input.at<float>(v, u), 1e-5) << u << "," << v;
      ++compared;
    }
  }
  EXPECT_GT(compared, 300000);
  const CliRun png = Gads("view " + In() + " --theta 1 --phi 0.3 --size 256x256 --out " + *dir_ + "/v.png");
  ASSERT_EQ(png.code, 0) << png.out;
  EXPECT_EQ(ReadDepthMap(*dir_ + "/v.png", DepthReadOptions{}).cols, 256);
  // v.png stays 16-bit millimetres; beside it a viewable 8-bit colour picture
  // (the 256 px view enlarged to 320 px wide, over its colour bar).
  EXPECT_EQ(ReadImageFile(*dir_ + "/v.png", cv::IMREAD_UNCHANGED).type(), CV_16UC1);
  const cv::Mat color = ReadImageFile(*dir_ + "/v.color.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(color.empty()) << png.out;
  EXPECT_EQ(color.type(), CV_8UC3);
  EXPECT_EQ(color.cols, 320);
  EXPECT_GT(color.rows, 320);
  EXPECT_NE(png.out.find("v.color.png"), std::string::npos) << png.out;
  EXPECT_TRUE(std::ifstream(*dir_ + "/top.color.png").good());
}

TEST_F(GadsCli, SeedsJsonListsDirectionsWithTheirPoints) {
  const CliRun r = Gads("seeds " + In() + " --m 5 --seed 2 --json - --vis " + *dir_ + "/seeds.png");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["seeds"].size(), 5u);
  for (const auto& s : j["seeds"]) {
    EXPECT_LE(s["phi"].get<double>(), M_PI / 7 + 1e-9);
    EXPECT_EQ(s["pixel"].size(), 2u);
    EXPECT_EQ(s["point_table"].size(), 3u);
  }
  EXPECT_TRUE(std::ifstream(*dir_ + "/seeds.png").good());
  const CliRun h = Gads("seeds " + In() + " --method normal-histogram --json -");
  ASSERT_EQ(h.code, 0) << h.out;
  EXPECT_GE(nlohmann::json::parse(h.out)["seeds"].size(), 1u);
  // The text form names the status once: "scene: ok (table with ...)".
  const CliRun text = Gads("seeds " + In() + " --m 2 --seed 2");
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_EQ(text.out.rfind("scene: ok (table with ", 0), 0u) << text.out;
}

TEST_F(GadsCli, PlanWritesTheDocumentedJson) {
  const CliRun r = Gads("plan " + In() + " --camera-pose " + *dir_ + "/camera_pose.json --seed 1 --json - --vis " +
                     *dir_ + "/plan.png");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(r.out.rfind("{\n  \"status\": \"ok\"", 0), 0u) << "status first: " << r.out.substr(0, 60);
  EXPECT_EQ(j["method"], "gads");
  for (const char* key : {"approach", "viewpoint", "grasp", "grasps", "directions", "timing_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"position_world", "quaternion_world_wxyz", "position_camera", "quaternion_camera_wxyz",
                          "width", "quality", "input_pixel"}) {
    EXPECT_TRUE(j["grasp"].contains(key)) << key;
  }
  EXPECT_EQ(j["directions"].size(), 28u);
  EXPECT_EQ(j["viewpoint"]["quaternion_wxyz"].size(), 4u);
  for (const char* key : {"seeds", "reprojection", "quality", "total"}) EXPECT_TRUE(j["timing_ms"].contains(key));
  EXPECT_TRUE(std::ifstream(*dir_ + "/plan.png").good());
  // Same seed: same plan.
  const CliRun again = Gads("plan " + In() + " --camera-pose " + *dir_ + "/camera_pose.json --seed 1 --json -");
  const auto k = nlohmann::json::parse(again.out);
  EXPECT_EQ(k["grasp"]["position_world"], j["grasp"]["position_world"]);
  EXPECT_EQ(k["directions"], j["directions"]);
  EXPECT_EQ(k["alternatives"], j["alternatives"]);
  // Alternatives across directions (default count 2): grasp keys plus
  // direction_quality and viewpoint, best quality first.
  ASSERT_TRUE(j["alternatives"].is_array());
  EXPECT_GE(j["alternatives"].size(), 1u);
  EXPECT_LE(j["alternatives"].size(), 2u);
  for (const auto& a : j["alternatives"]) {
    for (const char* key : {"position_world", "quaternion_world_wxyz", "quality", "approach",
                            "direction_quality", "viewpoint"}) {
      EXPECT_TRUE(a.contains(key)) << key;
    }
    EXPECT_LE(a["quality"].get<double>(), j["alternatives"][0]["quality"].get<double>());
    EXPECT_NE(a["approach"], j["grasp"]["approach"]);
  }
  EXPECT_TRUE(j["timing_ms"].contains("alternatives"));
}

TEST_F(GadsCli, NothingGraspableExitsZeroWithAStatus) {
  const std::string empty = *dir_ + "/empty";
  ASSERT_EQ(Gads("synth --out " + empty + " --num-objects 0").code, 0);
  const CliRun r = Gads("plan --depth " + empty + "/depth.npy --intrinsics " + empty + "/intrinsics.json --json -");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "no_objects");
}

TEST_F(GadsCli, ConfigDumpRoundTripsAndBadConfigsNameTheKey) {
  const CliRun dump = Gads("config --print-config");
  ASSERT_EQ(dump.code, 0);
  const std::string path = *dir_ + "/defaults.yaml";
  std::ofstream(path) << dump.out;
  EXPECT_EQ(Gads("config --config " + path).code, 0);
  const std::string bad = *dir_ + "/bad.yaml";
  std::ofstream(bad) << "gads_cem:\n  p: 3\n";
  const CliRun r = Gads("plan " + In() + " --config " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("gads_cem.p = 3"), std::string::npos) << r.out;
  std::ofstream(bad) << "gripper:\n  max_openin: 0.1\n";
  const CliRun unknown = Gads("plan " + In() + " --config " + bad);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("unknown key 'gripper.max_openin'"), std::string::npos) << unknown.out;
}

// The one config file (docs/configuration.md): gads plan reads planner:,
// checks daemon: and sim:, and a typo anywhere is an error naming the path.
TEST_F(GadsCli, ConfigFileSectionsOfOtherProgramsAreCheckedAndIgnored) {
  const std::string all = *dir_ + "/all.yaml";
  std::ofstream(all) << "planner:\n  k: 3\ndaemon:\n  heartbeat_period: 2\nsim:\n  camera: {z_far: 3.5}\n";
  const CliRun printed = Gads("config --config " + all + " --print-config");
  ASSERT_EQ(printed.code, 0) << printed.out;
  for (const std::string key : {"planner:", "daemon:", "sim:", "heartbeat_period: 2", "z_far: 3.5", "k: 3"})
    EXPECT_NE(printed.out.find(key), std::string::npos) << key << "\n" << printed.out;
  // Floats print shortest-round-trip.
  EXPECT_NE(printed.out.find("pregrasp_distance: 0.1\n"), std::string::npos) << printed.out;
  EXPECT_EQ(printed.out.find("0.1000000"), std::string::npos) << printed.out;
  // What --print-config prints reads back to the same text.
  const std::string again = *dir_ + "/again.yaml";
  std::ofstream(again) << printed.out;
  EXPECT_EQ(Gads("config --config " + again + " --print-config").out, printed.out);
  const CliRun plan = Gads("plan " + In() + " --config " + all + " --json -");
  ASSERT_EQ(plan.code, 0) << plan.out;
  EXPECT_EQ(nlohmann::json::parse(plan.out)["k"], 3);
  struct Case {
    std::string text, expect;
  };
  for (const Case& c : std::vector<Case>{
           {"planner:\n  k: 3\ndeamon:\n  heartbeat_period: 2\n",
            "unknown top-level key 'deamon' (expected planner, daemon, sim)"},
           {"daemon:\n  heartbeat_perod: 2\n", "unknown key 'daemon.heartbeat_perod'"},
           {"sim:\n  camera: {fxx: 1}\n", "unknown key 'sim.camera.fxx'"},
           {"planner:\n  gads_cem: {q: 1}\n", "unknown key 'planner.gads_cem.q'"},
           {"daemon:\n  max_robots: many\n", "daemon.max_robots: expected an integer"},
           {"k: 3\ndeamon: {}\n", "unknown top-level key 'deamon'"}}) {
    const std::string bad = *dir_ + "/typo.yaml";
    std::ofstream(bad) << c.text;
    const CliRun r = Gads("plan " + In() + " --config " + bad);
    EXPECT_EQ(r.code, 2) << c.text << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.text << r.out;
  }
}

TEST_F(GadsCli, VersionNamesTheProgramAndTheProjectVersion) {
  const CliRun r = Gads("--version");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("gads 0.", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("(git "), std::string::npos) << r.out;
}

// Renamed flags keep working and say so in one line on stderr (docs/cli.md).
TEST_F(GadsCli, DeprecatedAliasesWorkWithOneWarningLine) {
  const std::string old_synth = *dir_ + "/old_synth";
  const CliRun synth = Gads("synth --out " + old_synth + " --objects 2 --seed 4");
  ASSERT_EQ(synth.code, 0) << synth.out;
  EXPECT_NE(synth.out.find("warning: --objects is deprecated; use --num-objects\n"), std::string::npos)
      << synth.out;
  EXPECT_NE(synth.out.find("(2 objects)"), std::string::npos) << synth.out;
  const CliRun plan = Gads("plan " + In() + " --workers 1 --json -");
  ASSERT_EQ(plan.code, 0) << plan.out;
  EXPECT_EQ(plan.out.rfind("warning: --workers is deprecated; use --planner-workers\n", 0), 0u) << plan.out;
  const CliRun dump = Gads("config --dump");
  ASSERT_EQ(dump.code, 0) << dump.out;
  EXPECT_EQ(dump.out.rfind("warning: --dump is deprecated; use --print-config\n", 0), 0u) << dump.out;
  EXPECT_NE(dump.out.find("planner:"), std::string::npos) << dump.out;
  // gads send's wire scale was --depth-scale (the depth file's scale in gads
  // plan): the alias warns first, then the send runs (no daemon: no answer).
  const CliRun send = Gads("send --lcm-url memq:// " + In() +
                           " --encoding uint16 --depth-scale 0.002 --timeout 0.2");
  EXPECT_NE(send.code, 0) << send.out;
  EXPECT_EQ(send.out.rfind("warning: --depth-scale is deprecated; use --uint16-scale\n", 0), 0u)
      << send.out;
}

TEST_F(GadsCli, BadInputExitsTwoWithOneLineNamingTheProblem) {
  struct Case {
    std::string args, expect;
  };
  const std::string k = *dir_ + "/intrinsics.json";
  std::ofstream(*dir_ + "/small.json") << R"({"fx": 500, "fy": 500, "cx": 100, "cy": 100, "width": 200, "height": 200})";
  std::ofstream(*dir_ + "/nofx.json") << R"({"fy": 500, "cx": 100, "cy": 100, "width": 200, "height": 200})";
  std::ofstream(*dir_ + "/junk.npy") << "not a numpy file";
  const std::vector<Case> cases = {
      {"plan --depth " + *dir_ + "/missing.npy --intrinsics " + k, "missing.npy"},
      {"plan --depth " + *dir_ + "/junk.npy --intrinsics " + k, "junk.npy"},
      {"plan --depth " + *dir_ + "/depth.npy --intrinsics " + *dir_ + "/small.json", "does not match"},
      {"plan --depth " + *dir_ + "/depth.npy --intrinsics " + *dir_ + "/nofx.json", "fx"},
      {"plan " + In() + " --method best", "method 'best' is unknown"},
      {"view " + In() + " --theta 0 --phi 0 --out " + *dir_ + "/x.jpg", "expected .npy, .png"},
      {"view " + In() + " --theta 0 --phi 0 --size 12 --out " + *dir_ + "/x.npy", "--size"},
  };
  for (const auto& c : cases) {
    const CliRun r = Gads(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  }
}

// A failing `gads plan` leaves no output file: nothing is written before
// the inputs are read and the plan is made, the JSON goes through a temp
// file renamed into place, and it is removed again when the --vis PNG that
// belongs with it cannot be written. A good run leaves no temp file.
TEST_F(GadsCli, FailuresLeaveNoPartialOutputs) {
  const std::string out = *dir_ + "/outputs";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  std::ofstream(out + "/malformed.yaml") << "gads_cem:\n  m: [1,\n";
  const std::string json = " --json " + out + "/plan.json";
  const std::vector<std::string> failing = {
      "plan " + In() + " --config " + out + "/malformed.yaml" + json,
      "plan " + In() + " --config " + out + "/missing.yaml" + json,
      "plan --depth " + out + "/missing.npy --intrinsics " + *dir_ + "/intrinsics.json" + json,
      "plan " + In() + json + " --vis /proc/no/such/dir/plan.png",
  };
  for (const std::string& args : failing) {
    const CliRun r = Gads(args);
    EXPECT_NE(r.code, 0) << args << "\n" << r.out;
    EXPECT_FALSE(std::filesystem::exists(out + "/plan.json")) << args << "\n" << r.out;
    EXPECT_FALSE(std::filesystem::exists(out + "/plan.json.partial")) << args;
  }
  const CliRun ok = Gads("plan " + In() + json + " --vis " + out + "/plan.png");
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/plan.json"));
  EXPECT_TRUE(std::filesystem::exists(out + "/plan.png"));
  EXPECT_FALSE(std::filesystem::exists(out + "/plan.json.partial"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out + "/plan.json"))["status"], "ok");
}

// --mask: the synthetic object ids of `gads synth` as a target mask plan on
// that object; a mask of the wrong size or without target pixels exits 2
// naming --mask.
TEST_F(GadsCli, PlanMaskTargetsAnObjectAndRejectsBadMasks) {
  const std::string ids = *dir_ + "/object_ids.png";
  const CliRun ok = Gads("plan " + In() + " --camera-pose " + *dir_ + "/camera_pose.json --mask " + ids);
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("status: ok"), std::string::npos) << ok.out;
  EXPECT_EQ(ok.out.find("status: ok (ok)"), std::string::npos) << "status said twice: " << ok.out;
  // A 256 x 256 PNG (a virtual view) is the wrong size for the 640 x 480 frame.
  const std::string small = *dir_ + "/small.png";
  ASSERT_EQ(Gads("view " + In() + " --theta 0 --phi 0 --size 256x256 --out " + small).code, 0);
  const CliRun wrong = Gads("plan " + In() + " --mask " + small);
  EXPECT_EQ(wrong.code, 2) << wrong.out;
  EXPECT_NE(wrong.out.find("--mask is 256 x 256 pixels; the depth map is 640 x 480"), std::string::npos)
      << wrong.out;
  const CliRun not_png = Gads("plan " + In() + " --mask " + *dir_ + "/depth.npy");
  EXPECT_EQ(not_png.code, 2) << not_png.out;
  EXPECT_NE(not_png.out.find("--mask"), std::string::npos) << not_png.out;
}

// --roi: a rectangle becomes the target (grasps centred inside it); with
// --mask the intersection; malformed or outside rectangles exit 2 naming --roi.
TEST_F(GadsCli, PlanRoiTargetsARectangleAndRejectsBadOnes) {
  const std::string pose = " --camera-pose " + *dir_ + "/camera_pose.json";
  const CliRun left = Gads("plan " + In() + pose + " --roi 0,0,320,480 --json -");
  ASSERT_EQ(left.code, 0) << left.out;
  const auto j = nlohmann::json::parse(left.out);
  ASSERT_EQ(j["status"], "ok") << left.out;
  for (const auto& g : j["grasps"]) EXPECT_LT(g["input_pixel"][0].get<double>(), 320.0 + 8.0) << g;
  const CliRun right = Gads("plan " + In() + pose + " --roi 320,0,320,480 --json -");
  ASSERT_EQ(right.code, 0) << right.out;
  const auto right_json = nlohmann::json::parse(right.out);  // outlives the loop
  for (const auto& g : right_json["grasps"]) {
    EXPECT_GT(g["input_pixel"][0].get<double>(), 320.0 - 8.0) << g;
  }
  const struct { std::string args, expect; } cases[] = {
      {" --roi 1,2,3", "expected X,Y,W,H"},
      {" --roi 600,400,100,100", "must lie inside the 640 x 480 depth map"},
      {" --roi 0,0,0,10", "W and H must be >= 1"},
      {" --roi 0,0,1,1 --mask " + *dir_ + "/object_ids.png", "do not intersect"},
  };
  for (const auto& c : cases) {
    const CliRun r = Gads("plan " + In() + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  }
}

// ----------------------------------------------- inputs robotics users have --

// The plan JSON without its timings (which differ run to run).
nlohmann::json WithoutTiming(nlohmann::json j) {
  j.erase("timing_ms");
  return j;
}

// The pose schema is one for input and output: a plan's viewpoint, written
// to a file, reads back as a camera pose.
TEST_F(GadsCli, APlansViewpointFeedsBackAsACameraPose) {
  const CliRun r = Gads("plan " + In() + " --camera-pose " + *dir_ + "/camera_pose.json --seed 3 --json -");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["status"], "ok");
  const std::string viewpoint = *dir_ + "/viewpoint.json";
  std::ofstream(viewpoint) << j["viewpoint"].dump(2);
  const Pose X_WV = ReadPose(viewpoint);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(X_WV.translation()[i], j["viewpoint"]["position"][i].get<double>());
  }
  const Eigen::Quaterniond q(X_WV.linear());
  const auto& qj = j["viewpoint"]["quaternion_wxyz"];
  EXPECT_LT(std::abs(std::abs(q.w() * qj[0].get<double>() + q.x() * qj[1].get<double>() +
                              q.y() * qj[2].get<double>() + q.z() * qj[3].get<double>()) - 1.0),
            1e-6);  // the plan JSON may print the quaternion at float precision
  // And `gads plan` takes it as --camera-pose (the viewpoint looks at the
  // table from above: no pose warning).
  const CliRun again = Gads("plan " + In() + " --camera-pose " + viewpoint + " --seed 3");
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find("warning"), std::string::npos) << again.out;
}

// The identity-looking quaternion [1, 0, 0, 0] of a straight-down camera
// written in ROS order (x, y, z, w) puts the table 1.3 m up, facing down:
// exit 2 with the hint, not "ok".
TEST_F(GadsCli, RosOrderQuaternionExitsTwoWithTheHint) {
  const nlohmann::json pose = nlohmann::json::parse(std::ifstream(*dir_ + "/camera_pose.json"));
  const auto& q = pose["quaternion_wxyz"];
  nlohmann::json ros = pose;
  ros["quaternion_wxyz"] = {q[1], q[2], q[3], q[0]};
  const std::string path = *dir_ + "/ros_order.json";
  std::ofstream(path) << ros.dump();
  for (const std::string cmd : {"plan", "seeds"}) {
    const CliRun r = Gads(cmd + " " + In() + " --camera-pose " + path);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("camera pose X_WC: the table's normal is (0.00, 0.00, -1.00) in W, 180.0 deg from +z_W"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("quaternion_wxyz looks like x,y,z,w (ROS order): write [w, x, y, z] = ["),
              std::string::npos)
        << r.out;
  }
  // The synth pose itself (w, x, y, z) passes.
  EXPECT_EQ(Gads("plan " + In() + " --camera-pose " + *dir_ + "/camera_pose.json").code, 0);
}

// Float depth in millimetres: exit 2 with the unit hint; --depth-scale
// 0.001 reads it.
TEST_F(GadsCli, MillimetreDepthExitsTwoWithTheScaleHint) {
  const cv::Mat m = ReadDepthMap(*dir_ + "/depth.npy", DepthReadOptions{});
  const std::string mm = *dir_ + "/depth_mm.npy";
  WriteDepthMap(mm, cv::Mat(m * 1000.0));
  const std::string k = " --intrinsics " + *dir_ + "/intrinsics.json";
  const CliRun r = Gads("plan --depth " + mm + k);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(mm + ": depth looks like millimetres (median 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("use --depth-scale 0.001"), std::string::npos) << r.out;
  const CliRun scaled = Gads("plan --depth " + mm + k + " --depth-scale 0.001 --json -");
  ASSERT_EQ(scaled.code, 0) << scaled.out;
  EXPECT_EQ(nlohmann::json::parse(scaled.out)["status"], "ok");
}

// Messages are for users: file, field, expectation; the source location of
// the failed check only with --verbose.
TEST_F(GadsCli, ErrorsNameTheSourceLocationOnlyWithVerbose) {
  const std::string bad = *dir_ + "/bad_syntax.json";
  std::ofstream(bad) << "{\n  \"fx\": 500,\n  \"fy\": 500\n  \"cx\": 1\n}\n";
  const std::string args = "plan --depth " + *dir_ + "/depth.npy --intrinsics " + bad;
  const CliRun r = Gads(args);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(bad + ": invalid JSON at line 4, column 6"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(".cc:"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("[failed"), std::string::npos) << r.out;
  for (const std::string& verbose : {args + " --verbose", "--verbose " + args}) {
    const CliRun v = Gads(verbose);
    EXPECT_EQ(v.code, 2) << v.out;
    EXPECT_EQ(Lines(v.out), 1) << v.out;
    EXPECT_NE(v.out.find(bad + ": invalid JSON at line 4, column 6"), std::string::npos) << v.out;
    EXPECT_EQ(v.out.find("[failed"), std::string::npos) << v.out;  // a GADS_THROW: no check
  }
  const std::string dir_as_depth = "plan --depth " + *dir_ + " --intrinsics " + *dir_ + "/intrinsics.json";
  const CliRun d = Gads(dir_as_depth);
  EXPECT_EQ(d.code, 2) << d.out;
  EXPECT_NE(d.out.find("is a directory"), std::string::npos) << d.out;
  // A failed GADS_THROW_UNLESS check: its location appears only with --verbose.
  const std::string small = *dir_ + "/small_k.json";
  std::ofstream(small) << R"({"fx": 500, "fy": 500, "cx": 100, "cy": 100, "width": 200, "height": 200})";
  const std::string mismatch = "plan --depth " + *dir_ + "/depth.npy --intrinsics " + small;
  const CliRun quiet = Gads(mismatch);
  EXPECT_EQ(quiet.code, 2) << quiet.out;
  EXPECT_EQ(quiet.out.find(".cc:"), std::string::npos) << quiet.out;
  const CliRun loud = Gads(mismatch + " --verbose");
  EXPECT_EQ(loud.code, 2) << loud.out;
  EXPECT_EQ(Lines(loud.out), 1) << loud.out;
  EXPECT_NE(loud.out.find(" [failed: "), std::string::npos) << loud.out;
  EXPECT_NE(loud.out.find(".cc:"), std::string::npos) << loud.out;
}

// ROS camera_info YAML and a K-matrix JSON plan exactly as the intrinsics
// JSON they hold.
TEST_F(GadsCli, CameraInfoAndKMatrixIntrinsicsPlanIdentically) {
  const CameraIntrinsics k = ReadIntrinsics(*dir_ + "/intrinsics.json");
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "image_width: " << k.width << "\nimage_height: " << k.height
       << "\ncamera_name: synth\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx << ", 0, "
       << k.cx << ", 0, " << k.fy << ", " << k.cy << ", 0, 0, 1]\ndistortion_model: plumb_bob\n"
       << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n";
  const std::string info = *dir_ + "/camera_info.yaml";
  std::ofstream(info) << yaml.str();
  const nlohmann::json kj = {{"K", {{k.fx, 0, k.cx}, {0, k.fy, k.cy}, {0, 0, 1}}},
                             {"width", k.width}, {"height", k.height}, {"D", {0, 0, 0, 0, 0}}};
  const std::string kfile = *dir_ + "/k_matrix.json";
  std::ofstream(kfile) << kj.dump();
  const std::string rest = " --camera-pose " + *dir_ + "/camera_pose.json --seed 3 --json -";
  const std::string depth = "plan --depth " + *dir_ + "/depth.npy --intrinsics ";
  const CliRun base = Gads(depth + *dir_ + "/intrinsics.json" + rest);
  ASSERT_EQ(base.code, 0) << base.out;
  for (const std::string& file : {info, kfile}) {
    const CliRun r = Gads(depth + file + rest);
    ASSERT_EQ(r.code, 0) << file << "\n" << r.out;
    EXPECT_EQ(WithoutTiming(nlohmann::json::parse(r.out)), WithoutTiming(nlohmann::json::parse(base.out)))
        << file;
  }
}

// One of the shared real frames: its .intr as ROS camera_info gives the
// identical plan.
TEST_F(GadsCli, RealFrameIntrAsCameraInfoPlansIdentically) {
  GADS_REQUIRE_REAL_DATA(root);
  const std::string dir = root + "/clutter-primesense";
  const CameraIntrinsics k = ReadIntrinsics(dir + "/primesense.intr");
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "image_width: " << k.width << "\nimage_height: " << k.height
       << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, " << k.fy
       << ", " << k.cy << ", 0, 0, 1]\ndistortion_model: plumb_bob\n"
       << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n";
  const std::string info = *dir_ + "/primesense_info.yaml";
  std::ofstream(info) << yaml.str();
  const std::string rest = " --camera-pose " + dir + "/primesense.tf --seed 1 --json -";
  const CliRun a = Gads("plan --depth " + dir + "/depth_0.npy --intrinsics " + dir + "/primesense.intr" + rest);
  const CliRun b = Gads("plan --depth " + dir + "/depth_0.npy --intrinsics " + info + rest);
  ASSERT_EQ(a.code, 0) << a.out;
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(WithoutTiming(nlohmann::json::parse(a.out)), WithoutTiming(nlohmann::json::parse(b.out)));
  EXPECT_EQ(nlohmann::json::parse(a.out)["status"], "ok");
}

}  // namespace
}  // namespace gads
