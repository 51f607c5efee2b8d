// A CI-sized in-process benchmark run: attempts execute, every results file
// is written, and GADS succeeds on easy (light clutter) scenes.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gads/core/check.h"
#include "gads/sim/bench.h"
#include "test_util.h"

namespace gads::sim {
namespace {

TEST(SimBench, ShortPaperRunWritesResultsAndGadsGrasps) {
  BenchOptions options;
  options.methods = {Method::kGads, Method::kTopDown};
  options.scenes = 1;
  options.light_attempts = 3;
  options.dense_attempts = 2;
  options.jobs = 2;
  options.pictures = 1;
  options.progress = false;
  options.seed = 4;
  options.out_dir = testing::TempDir() + "/bench";
  PlannerConfig planner;
  planner.num_workers = 2;
  const BenchResult r = RunBench(planner, SimConfig{}, {}, options, "sim_bench_test");
  // 2 methods x (3 light + 2 dense) attempts (a table never clears that fast).
  ASSERT_EQ(r.attempts.size(), 10u);
  ASSERT_EQ(r.cells.size(), 4u);
  int gads_light = 0, gads_light_ok = 0;
  for (const auto& a : r.attempts) {
    EXPECT_GE(a.record.objects_before, 1);
    if (a.method == Method::kGads && a.condition == "light") {
      ++gads_light;
      if (a.record.outcome == Outcome::kSuccess) ++gads_light_ok;
      EXPECT_EQ(a.record.plan_status, "ok");
    }
  }
  EXPECT_EQ(gads_light, 3);
  EXPECT_GE(gads_light_ok, 2) << "GADS should grasp in light clutter";
  namespace fs = std::filesystem;
  for (const char* f : {"results.md", "results.csv", "results.json", "scenes/light_0.yaml",
                        "scenes/dense_0.yaml", "pictures/light_0_gads_a0.png"})
    EXPECT_TRUE(fs::exists(fs::path(options.out_dir) / f)) << f;
  std::ifstream in(fs::path(options.out_dir) / "results.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["attempts"].size(), 10u);
  EXPECT_EQ(j["command"], "sim_bench_test");
  std::ifstream md(fs::path(options.out_dir) / "results.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| gads |"), std::string::npos);
  EXPECT_NE(text.find("[90.8 %]"), std::string::npos);  // the paper's number beside ours
}

TEST(SimBench, ClutterRemovalStopsWhenClearOrAfterTwoFailures) {
  BenchOptions options;
  options.protocol = "clutter-removal";
  options.methods = {Method::kGads};
  options.scenes = 1;
  options.progress = false;
  options.pictures = 0;
  options.out_dir = testing::TempDir() + "/removal";
  PlannerConfig planner;
  planner.num_workers = 2;
  const BenchResult r = RunBench(planner, SimConfig{}, {}, options, "removal");
  ASSERT_EQ(r.cells.size(), 1u);
  const BenchCell& cell = r.cells[0];
  EXPECT_EQ(cell.condition, "pile");
  EXPECT_GE(cell.objects, 4);  // a 5-object pile (one may roll off while settling)
  EXPECT_LE(cell.cleared, cell.objects);
  EXPECT_GE(cell.cleared, cell.successes);  // a grasp may lift two objects
  ASSERT_FALSE(r.attempts.empty());
  // The round ended because the table was clear or after two failures in a row.
  const auto& last = r.attempts.back().record;
  const bool two_failures =
      r.attempts.size() >= 2 && last.outcome != Outcome::kSuccess &&
      r.attempts[r.attempts.size() - 2].record.outcome != Outcome::kSuccess;
  EXPECT_TRUE(last.objects_after == 0 || two_failures ||
              static_cast<int>(r.attempts.size()) == options.max_round_attempts);
  EXPECT_GE(cell.successes, 2) << "GADS should clear part of an isolated pile";
}

TEST(SimBench, InvalidOptionsNameTheField) {
  BenchOptions options;
  options.out_dir = testing::TempDir();
  options.scenes = 0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("scenes"), std::string::npos) << why;
  options.scenes = 1;
  options.protocol = "vgn";
  EXPECT_THROW(RunBench(PlannerConfig{}, SimConfig{}, {}, options, ""), InputError);
  EXPECT_THROW(ParseVariant("k5"), InputError);
  EXPECT_EQ(ParseVariant("no-second-sight").second_sight, false);
}

TEST(SimBench, PaperNumbersAreTableOne) {
  EXPECT_DOUBLE_EQ(PaperSuccessRate(Method::kGads, "k10", "light"), 0.9083);
  EXPECT_DOUBLE_EQ(PaperSuccessRate(Method::kGads, "k10", "dense"), 0.8625);
  EXPECT_DOUBLE_EQ(PaperSuccessRate(Method::kTopDown, "k10", "dense"), 0.7625);
  EXPECT_LT(PaperSuccessRate(Method::kTopDown, "k1", "dense"), 0);
  EXPECT_DOUBLE_EQ(PaperSelectionTime(Method::kGads), 2.48);
}

}  // namespace
}  // namespace gads::sim
