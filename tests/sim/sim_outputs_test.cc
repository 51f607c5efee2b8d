// gads-sim end to end on bad inputs and failures (issue 14): a malformed or
// missing config, a missing object folder or scene file, a corrupt or
// unreadable mesh, an --out that cannot be made, a daemon that never
// answers. Each exits nonzero with one line naming the file (or flag) and
// leaves no output behind: --out is not created, or is removed again. A
// good run leaves its pictures, scene and attempts.json and no temp file.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gads/core/depth_io.h"
#include "gads/json/float_json.h"
#include "test_util.h"

namespace gads {
namespace {

namespace fs = std::filesystem;

using SimRun = testing::CommandRun;

// Runs `prefix` gads-sim `args` in `dir` (prefix: e.g. a setpriv command).
SimRun Sim(const std::string& dir, const std::string& args, const std::string& prefix = "") {
  return testing::RunCommand("cd '" + dir + "' && " + prefix + " '" + GADS_SIM_BIN + "' " + args);
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A closed tetrahedron as OBJ text.
const char kTetrahedron[] =
    "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

class SimOutputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ + "/malformed.yaml") << "sim:\n  object_density: [1,\n";
    fs::create_directories(dir_ + "/corrupt");
    std::ofstream(dir_ + "/corrupt/box.obj") << "v 0 0 0\nv 1 0\nf 1 2 3\n";
    fs::create_directories(dir_ + "/truncated");
    std::ofstream(dir_ + "/truncated/part.stl", std::ios::binary) << std::string(90, '\0');
    fs::create_directories(dir_ + "/locked");
    std::ofstream(dir_ + "/locked/tet.obj") << kTetrahedron;
    fs::permissions(dir_ + "/locked/tet.obj", fs::perms::none);
  }
  // Expects exit 2, one line containing `expect`, and no `out` folder.
  void ExpectCleanFailure(const std::string& args, const std::string& expect,
                          const std::string& prefix = "") {
    const SimRun r = Sim(dir_, args + " --out out --scenes 1 --attempts 1 --quiet", prefix);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(dir_ + "/out")) << args << ": left " << dir_ << "/out behind";
    fs::remove_all(dir_ + "/out");
  }
  std::string dir_;
};

TEST_F(SimOutputs, BadConfigsAndMissingFilesExitTwoNamingThemAndWriteNothing) {
  ExpectCleanFailure("--config malformed.yaml", "malformed.yaml: YAML syntax error at line 3");
  ExpectCleanFailure("--config missing.yaml", "missing.yaml: cannot open file (No such file");
  ExpectCleanFailure("--objects no_such_folder", "--objects no_such_folder: not a directory");
  // The scene file is read before --out is touched (it was read after).
  ExpectCleanFailure("--scene-file missing_scene.yaml", "missing_scene.yaml");
}

TEST_F(SimOutputs, CorruptOrUnreadableMeshesExitTwoNamingTheFileAndWriteNothing) {
  ExpectCleanFailure("--objects corrupt", "corrupt/box.obj:2: malformed vertex line 'v 1 0'");
  ExpectCleanFailure("--objects truncated", "truncated/part.stl");
  // Permissions do not stop root: drop to nobody for this case when root.
  std::string prefix;
  if (geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "running as root without setpriv: the unreadable-mesh case needs a "
                      "user that permissions apply to";
    }
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups";
    fs::permissions(dir_, fs::perms::all);  // nobody may create out/ here
  }
  ExpectCleanFailure("--objects locked", "locked/tet.obj: cannot open mesh (Permission denied)",
                     prefix);
}

TEST_F(SimOutputs, FailuresAfterTheStartRemoveWhatTheRunWrote) {
  // --out cannot be made: an InputError (it was an uncaught filesystem_error,
  // abort, exit 134).
  const SimRun bad_out = Sim(dir_, "--out /proc/no/such/dir --scenes 1 --attempts 1 --quiet");
  EXPECT_EQ(bad_out.code, 2) << bad_out.out;
  EXPECT_NE(bad_out.out.find("--out /proc/no/such/dir: cannot create the folder"),
            std::string::npos)
      << bad_out.out;
#if GADS_SIM_HAS_LCM
  // No daemon on the bus: the first plan times out after the scene file and
  // folders were written; they are removed again (memq:// reaches no one
  // and needs no network).
  const SimRun no_daemon =
      Sim(dir_, "--lcm-url memq:// --timeout 0.3 --out nested/out --scenes 1 --attempts 1 --quiet");
  EXPECT_EQ(no_daemon.code, 2) << no_daemon.out;
  EXPECT_NE(no_daemon.out.find("no plan from gadsd on GADS_PLAN within 0.3 s"), std::string::npos)
      << no_daemon.out;
  EXPECT_NE(no_daemon.out.find("no gadsd heartbeat"), std::string::npos) << no_daemon.out;
  EXPECT_FALSE(fs::exists(dir_ + "/nested")) << "the failed run left its folders behind";
#endif
  // An --out that existed before keeps what was there, and only that.
  fs::create_directories(dir_ + "/kept");
  std::ofstream(dir_ + "/kept/mine.txt") << "not gads-sim's\n";
  const SimRun bad_mesh = Sim(dir_, "--objects corrupt --out kept --scenes 1 --attempts 1");
  EXPECT_EQ(bad_mesh.code, 2) << bad_mesh.out;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_ + "/kept")) left.push_back(e.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{"mine.txt"});
}

TEST_F(SimOutputs, AGoodRunLeavesItsOutputsAndNoTempFile) {
  const SimRun r = Sim(dir_, "--out good --scenes 1 --attempts 1 --seed 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir_ + "/good")) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"attempts.json", "light_0.yaml",
                                             "light_0_attempt0.png"}));
  // attempts.json: identity and outcome first, the times last (not
  // alphabetically), and the planner's floats in their shortest form.
  std::ifstream in(dir_ + "/good/attempts.json");
  const auto log = nlohmann::ordered_json::parse(in);
  ASSERT_EQ(log.size(), 1u);
  std::vector<std::string> keys;
  for (auto it = log[0].begin(); it != log[0].end(); ++it) keys.push_back(it.key());
  ASSERT_GE(keys.size(), 6u);
  EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 6),
            (std::vector<std::string>{"scene", "attempt", "outcome", "failure", "target", "held"}));
  EXPECT_EQ(keys.back(), "phase_ms");
  ASSERT_TRUE(log[0].contains("quality")) << log[0].dump();  // seed 3 plans a grasp
  for (const char* key : {"quality", "width"}) {
    // A float32 value: printed as the float's shortest form, not widened.
    const double x = log[0][key].get<double>();
    EXPECT_EQ(ShortestFloatValue(static_cast<float>(x)), x) << key << " " << log[0][key].dump();
  }
}

// --frames: each attempt's frames in the format 'gads plan' reads, frame 0
// the overview from above the table, frame 1 the second sight.
TEST_F(SimOutputs, FramesAreWrittenForGadsPlan) {
  const SimRun r = Sim(dir_, "--out frames --scenes 1 --attempts 1 --seed 3 --quiet --frames");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(dir_ + "/frames/attempts.json");
  const auto log = nlohmann::ordered_json::parse(in);
  ASSERT_EQ(log.size(), 1u);
  ASSERT_EQ(log[0]["second_status"], "ok") << log[0].dump();  // seed 3: a second sight
  for (int i : {0, 1}) {
    SCOPED_TRACE(i);
    const std::string stem = dir_ + "/frames/light_0_attempt0_frame" + std::to_string(i);
    const cv::Mat depth = ReadDepthMap(stem + ".npy", DepthReadOptions{});
    const CameraIntrinsics k = ReadIntrinsics(stem + ".intr");
    const Pose X_WC = ReadPose(stem + "_pose.json");
    EXPECT_EQ(depth.cols, k.width);
    EXPECT_EQ(depth.rows, k.height);
    EXPECT_GT(cv::countNonZero(depth > 0), depth.total() / 2);
    EXPECT_GT(X_WC.translation().z(), 0.2) << "the camera looks down from above the table";
    EXPECT_LT((X_WC.linear() * Eigen::Vector3d::UnitZ()).z(), -0.8);
  }
  EXPECT_FALSE(fs::exists(dir_ + "/frames/light_0_attempt0_frame2.npy"));
  // Without --frames, none.
  const SimRun plain = Sim(dir_, "--out plain --scenes 1 --attempts 1 --seed 3 --quiet");
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_FALSE(fs::exists(dir_ + "/plain/light_0_attempt0_frame0.npy"));
}

// A person gets a line per attempt and a summary table (rate with its 95 %
// Wilson interval, failure kinds); --jsonl gives JSON lines on stdout only,
// the table on stderr.
TEST_F(SimOutputs, PrintsASummaryTableAndJsonLinesOnlyWithJsonl) {
  const SimRun r = Sim(dir_, "--out human --scenes 1 --attempts 2 --seed 3 --method top-down");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find('{'), std::string::npos) << "JSON without --jsonl:\n" << r.out;
  EXPECT_NE(r.out.find("light_0 attempt 0: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("clutter"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("95% Wilson"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("light   top-down"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("successful attempts"), std::string::npos) << r.out;

  const SimRun j =
      Sim(dir_, "--out jsonl --scenes 1 --attempts 2 --seed 3 --method top-down --jsonl "
                "2> jsonl.err; exit $?");
  ASSERT_EQ(j.code, 0) << j.out;
  std::istringstream lines(j.out);
  int records = 0;
  for (std::string line; std::getline(lines, line);) {
    ASSERT_TRUE(line.front() == '{' && line.back() == '}') << "not a JSON record: " << line;
    EXPECT_EQ(line.rfind("{\"scene\":\"light_0\",\"attempt\":" + std::to_string(records) +
                             ",\"outcome\":",
                         0),
              0u)
        << line;
    ++records;
  }
  EXPECT_GE(records, 1);
  EXPECT_LE(records, 2);
  std::ifstream err_file(dir_ + "/jsonl.err");
  const std::string err((std::istreambuf_iterator<char>(err_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("95% Wilson"), std::string::npos) << err;
}

}  // namespace
}  // namespace gads
