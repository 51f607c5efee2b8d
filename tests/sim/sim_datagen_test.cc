// gads-datagen's library (issue 10, docs/learned-model.md): options are
// checked field by field, a run is a function of its seed (two runs write the
// same labels and views), a shard writes only its units, a rerun resumes, and
// the .npy files have the documented headers.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/sim/datagen.h"
#include "test_util.h"

namespace gads::sim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;

DatagenOptions TinyOptions(const std::string& out) {
  DatagenOptions o;
  o.out_dir = out;
  o.conditions = {Clutter::kLight};
  o.scenes = 2;
  o.states_per_scene = 1;
  o.views_per_scene = 1;
  o.random_grasps = 1;
  o.jobs = 1;
  o.progress = false;
  return o;
}

TEST(DatagenOptions, InvalidFieldsAreNamed) {
  std::string error;
  DatagenOptions o = TinyOptions("x");
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.views_per_scene = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("views_per_scene"), std::string::npos) << error;
  o = TinyOptions("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("out_dir"), std::string::npos) << error;
  o = TinyOptions("x");
  o.shard = {2, 2};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("shard.index"), std::string::npos) << error;
}

TEST(Datagen, SameSeedSameDataAndShardsSplitTheUnits) {
  const fs::path dir = testing::TempDir();
  fs::remove_all(dir / "a");  // a folder of an earlier run would be resumed
  fs::remove_all(dir / "b");
  const PlannerConfig planner;
  const SimConfig sim;
  const DatagenSummary a = RunDatagen(planner, sim, {}, TinyOptions((dir / "a").string()));
  ASSERT_EQ(a.units, 2);
  EXPECT_GT(a.labels, 0);
  DatagenOptions s0 = TinyOptions((dir / "b").string()), s1 = s0;
  s0.shard = {0, 2};
  s1.shard = {1, 2};
  EXPECT_EQ(RunDatagen(planner, sim, {}, s0).units, 1);
  EXPECT_FALSE(fs::exists(dir / "b" / "units" / "light-001.labels.csv")) << "shard 0 ran unit 1";
  EXPECT_EQ(RunDatagen(planner, sim, {}, s1).units, 1);
  for (const char* f : {"light-000.labels.csv", "light-001.labels.csv", "light-000.views.npy",
                        "light-000.analytic.npy"}) {
    EXPECT_EQ(ReadFile(dir / "a" / "units" / f), ReadFile(dir / "b" / "units" / f)) << f;
  }
  EXPECT_EQ(ReadFile(dir / "a" / "datagen.json"), ReadFile(dir / "b" / "datagen.json"));
  // A rerun resumes: nothing is redone.
  const DatagenSummary again = RunDatagen(planner, sim, {}, TinyOptions((dir / "a").string()));
  EXPECT_EQ(again.units_skipped, 2);
  EXPECT_EQ(again.labels, 0);
  // Other options into the same folder: refused, naming datagen.json.
  DatagenOptions other = TinyOptions((dir / "a").string());
  other.seed = 5;
  try {
    RunDatagen(planner, sim, {}, other);
    ADD_FAILURE() << "a run with another seed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("datagen.json"), std::string::npos) << e.what();
  }
}

TEST(Datagen, NpyHeaderIsVersion1AlignedTo64) {
  const fs::path path = fs::path(testing::TempDir()) / "a.npy";
  const std::uint8_t data[6] = {1, 2, 3, 4, 5, 6};
  WriteNpyArray(path.string(), "|u1", {2, 3}, data, sizeof(data));
  const std::string bytes = ReadFile(path);
  ASSERT_GE(bytes.size(), 16u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
  EXPECT_EQ((10 + header) % 64, 0u);
  EXPECT_NE(bytes.find("'shape': (2, 3)"), std::string::npos) << bytes.substr(10, header);
  EXPECT_EQ(bytes.substr(10 + header), std::string(reinterpret_cast<const char*>(data), 6));
  EXPECT_EQ(bytes[10 + header - 1], '\n');
}

}  // namespace
}  // namespace gads::sim
