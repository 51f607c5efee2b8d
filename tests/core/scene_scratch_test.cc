// AnalyzeScene with the caller's SceneScratch: the same scene as with the
// per-thread one, whatever the scratch held before.
#include <cstring>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/core/scene.h"
#include "gads/core/synthetic_scene.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::MakeSphere;
using testing::RenderFrame;
using testing::SyntheticFrame;

SyntheticFrame Frame(double x, double tilt_y) {
  SyntheticScene scene;
  scene.objects.push_back(MakeBox({0.06, 0.04, 0.05}, x, 0.0, 0.4));
  scene.objects.push_back(MakeSphere(0.05, -0.07, 0.05));
  return RenderFrame(scene, LookAtCamera({0.05, tilt_y, 0.6}, {0, 0, 0}),
                     DefaultSyntheticIntrinsics().Scaled(320, 240));
}

// Bit-identical scenes (normals compared bitwise: NaN where unknown).
void ExpectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.plane_C, b.plane_C);
  EXPECT_TRUE(a.X_CT.matrix() == b.X_CT.matrix());
  EXPECT_EQ(a.object_indices, b.object_indices);
  EXPECT_EQ(a.table_inliers, b.table_inliers);
  ASSERT_EQ(a.normals_C.size(), b.normals_C.size());
  EXPECT_EQ(std::memcmp(a.normals_C.data(), b.normals_C.data(),
                        a.normals_C.size() * sizeof(a.normals_C[0])),
            0);
}

TEST(SceneScratchTest, ExplicitScratchEqualsThePerThreadOne) {
  const SyntheticFrame f1 = Frame(0.0, -0.2), f2 = Frame(0.05, 0.15);
  const Scene r1 = AnalyzeScene(f1.image, &f1.X_WC, {});
  const Scene r2 = AnalyzeScene(f2.image, &f2.X_WC, {});
  ASSERT_EQ(r1.status, SceneStatus::kOk) << r1.message;
  SceneScratch scratch;
  ExpectSameScene(AnalyzeScene(f1.image, &f1.X_WC, {}, &scratch), r1);
  // Reused for another frame, and back: nothing carries over.
  ExpectSameScene(AnalyzeScene(f2.image, &f2.X_WC, {}, &scratch), r2);
  ExpectSameScene(AnalyzeScene(f1.image, &f1.X_WC, {}, &scratch), r1);
  SceneScratch moved = std::move(scratch);
  ExpectSameScene(AnalyzeScene(f2.image, &f2.X_WC, {}, &moved), r2);
}

TEST(SceneScratchTest, OneScratchPerWorkerThread) {
  const SyntheticFrame f = Frame(0.0, -0.2);
  const Scene expected = AnalyzeScene(f.image, &f.X_WC, {});
  std::vector<SceneScratch> scratches(2);
  std::vector<Scene> results(2);
  std::vector<std::thread> workers;
  for (int i = 0; i < 2; ++i) {
    workers.emplace_back([&, i] { results[i] = AnalyzeScene(f.image, &f.X_WC, {}, &scratches[i]); });
  }
  for (auto& w : workers) w.join();
  for (const Scene& r : results) ExpectSameScene(r, expected);
}

TEST(SceneScratchTest, NullScratchIsAnInvariantError) {
  const SyntheticFrame f = Frame(0.0, -0.2);
  EXPECT_THROW(AnalyzeScene(f.image, &f.X_WC, {}, nullptr), InvariantError);
  SceneScratch scratch;
  SceneScratch other = std::move(scratch);
  EXPECT_THROW(AnalyzeScene(f.image, &f.X_WC, {}, &scratch), InvariantError);  // moved from
}

}  // namespace
}  // namespace gads
