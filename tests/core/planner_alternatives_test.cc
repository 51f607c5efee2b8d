// Alternatives across directions (issue 9, item 5; PlanResult::alternatives):
// distinct directions, ranked, collision-free, deterministic.
#include <cmath>

#include <gtest/gtest.h>

#include "gads/core/grasp_collision.h"
#include "gads/core/planner.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::RenderFrame;

PlannerConfig AlternativesConfigWith(int count, double min_separation, int workers = 2) {
  PlannerConfig config;
  config.num_workers = workers;
  config.alternatives.count = count;
  config.alternatives.min_separation = min_separation;
  return config;
}

double AngleBetween(const ApproachDirection& a, const ApproachDirection& b) {
  return std::acos(std::clamp(DirectionToUnitVector(a).dot(DirectionToUnitVector(b)), -1.0, 1.0));
}

bool IsEvaluated(const PlanResult& r, const ApproachDirection& v) {
  for (const auto& d : r.directions) {
    if (d.direction.theta == v.theta && d.direction.phi == v.phi) return true;
  }
  return false;
}

testing::SyntheticFrame ClutterFrame(std::uint64_t seed) {
  return RenderFrame(MakeClutterScene(8, 0.12, seed), StraightDownCamera(0.65));
}

TEST(AlternativesConfig, ValidationNamesTheField) {
  PlannerConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.alternatives.count = kMaxAlternatives + 1;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("alternatives.count = 17: must be in [0, 16]"), std::string::npos) << error;
  config = PlannerConfig{};
  config.alternatives.count = -1;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("alternatives.count = -1"), std::string::npos) << error;
  config = PlannerConfig{};
  config.alternatives.min_separation = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("alternatives.min_separation = 0"), std::string::npos) << error;
  config.alternatives.min_separation = 4;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("alternatives.min_separation = 4"), std::string::npos) << error;
  EXPECT_THROW(Planner{config}, InputError);
}

// Each alternative: an evaluated direction at least min_separation from the
// chosen one and from the others, its grasp from that direction, quality at
// least min_quality, collision-free against the frame's cloud; best first.
TEST(PlannerAlternatives, DistinctDirectionsRankedAndCollisionFree) {
  const PlannerConfig config = AlternativesConfigWith(3, 0.2);
  const Planner planner(config);
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto frame = ClutterFrame(seed);
    for (Method method : {Method::kGads, Method::kSmoothedNormals, Method::kCemRandom}) {
      PlanOptions options;
      options.method = method;
      const PlanResult r = planner.Plan(frame.image, &frame.X_WC, options);
      ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
      const std::string where = "scene " + std::to_string(seed) + " " + ToString(method);
      ASSERT_LE(r.alternatives.size(), 3u) << where;
      const Scene scene = AnalyzeScene(frame.image, &frame.X_WC, config.scene);
      const GraspCollisionChecker checker(scene, config.gripper, config.collision);
      for (size_t i = 0; i < r.alternatives.size(); ++i) {
        const AlternativeGrasp& a = r.alternatives[i];
        ++found;
        EXPECT_TRUE(IsEvaluated(r, a.grasp.direction)) << where;
        EXPECT_GE(AngleBetween(a.grasp.direction, r.direction), 0.2) << where;
        for (size_t j = 0; j < i; ++j) {
          EXPECT_GE(AngleBetween(a.grasp.direction, r.alternatives[j].grasp.direction), 0.2) << where;
          EXPECT_GE(r.alternatives[j].grasp.quality, a.grasp.quality) << where << ": not ranked";
        }
        EXPECT_GE(a.grasp.quality, config.min_quality) << where;
        EXPECT_GT(a.direction_quality, 0.0) << where;
        EXPECT_FALSE(checker.Check(a.grasp.X_CG, a.grasp.width).collides) << where << " alternative " << i;
        EXPECT_TRUE((frame.X_WC * a.grasp.X_CG).isApprox(a.grasp.X_WG, 1e-9)) << where;
        // The viewpoint looks along the alternative's approach axis.
        const Eigen::Vector3d z_V = a.X_WV.linear().col(2), z_G = a.grasp.X_WG.linear().col(2);
        EXPECT_NEAR(z_V.dot(-DirectionToUnitVector(a.grasp.direction)), 1.0, 1e-9) << where;
        EXPECT_LT(std::acos(std::clamp(z_V.dot(z_G), -1.0, 1.0)), 1e-6) << where;
      }
    }
  }
  EXPECT_GE(found, 15) << "fewer alternatives than expected over 9 plans of count 3";
}

// Bit-identical whatever the number of workers, and at selection_view_scale
// < 1 (views then rendered at full size rather than kept) the same
// directions are evaluated again at full size.
TEST(PlannerAlternatives, DeterministicAcrossWorkerCounts) {
  const auto frame = RenderFrame(MakeClutterScene(8, 0.12, 11), LookAtCamera({0.05, -0.1, 0.6}, {0, 0, 0}));
  const Planner one(AlternativesConfigWith(3, 0.3, 1));
  const Planner three(AlternativesConfigWith(3, 0.3, 3));
  const PlanResult a = one.Plan(frame.image, &frame.X_WC);
  const PlanResult b = three.Plan(frame.image, &frame.X_WC);
  const PlanResult c = three.Plan(frame.image, &frame.X_WC);
  ASSERT_EQ(a.status, PlanStatus::kOk) << a.message;
  ASSERT_FALSE(a.alternatives.empty());
  for (const PlanResult* other : {&b, &c}) {
    ASSERT_EQ(a.alternatives.size(), other->alternatives.size());
    for (size_t i = 0; i < a.alternatives.size(); ++i) {
      EXPECT_TRUE(a.alternatives[i].grasp.X_WG.isApprox(other->alternatives[i].grasp.X_WG, 0.0));
      EXPECT_EQ(a.alternatives[i].grasp.quality, other->alternatives[i].grasp.quality);
      EXPECT_EQ(a.alternatives[i].direction_quality, other->alternatives[i].direction_quality);
    }
    EXPECT_EQ(a.evaluated_views, other->evaluated_views);
  }
}

// Views: each alternative costs at most one full-size view (none when the
// selection kept it); count 0 renders none and returns none.
TEST(PlannerAlternatives, EachCostsAtMostOneView) {
  const auto frame = ClutterFrame(5);
  const PlanResult none = Planner(AlternativesConfigWith(0, 0.35)).Plan(frame.image, &frame.X_WC);
  const PlanResult some = Planner(AlternativesConfigWith(3, 0.35)).Plan(frame.image, &frame.X_WC);
  ASSERT_EQ(none.status, PlanStatus::kOk) << none.message;
  EXPECT_TRUE(none.alternatives.empty());
  EXPECT_EQ(none.evaluated_views, 28);  // 12 + 8 + 8 candidates; the chosen one kept
  EXPECT_EQ(none.timing_ms.alternatives, 0.0);
  EXPECT_GT(some.evaluated_views, 28);
  EXPECT_LE(some.evaluated_views, 28 + 3);
  EXPECT_GT(some.timing_ms.alternatives, 0.0);
  // The chosen direction's plan is the same with or without alternatives.
  ASSERT_TRUE(some.grasp.has_value());
  EXPECT_TRUE(some.grasp->X_WG.isApprox(none.grasp->X_WG, 0.0));
  EXPECT_EQ(some.direction_quality, none.direction_quality);
}

// One evaluated candidate (top-down, random) and second sights: none.
TEST(PlannerAlternatives, SingleViewMethodsAndSecondSightsHaveNone) {
  const Planner planner(AlternativesConfigWith(3, 0.1));
  const auto frame = ClutterFrame(2);
  for (Method method : {Method::kTopDown, Method::kRandom}) {
    PlanOptions options;
    options.method = method;
    const PlanResult r = planner.Plan(frame.image, &frame.X_WC, options);
    ASSERT_EQ(r.status, PlanStatus::kOk) << ToString(method) << ": " << r.message;
    EXPECT_TRUE(r.alternatives.empty()) << ToString(method);
  }
  const PlanResult first = planner.Plan(frame.image, &frame.X_WC);
  ASSERT_EQ(first.status, PlanStatus::kOk) << first.message;
  EXPECT_FALSE(first.alternatives.empty());
  const auto second = RenderFrame(MakeClutterScene(8, 0.12, 2), first.X_WV);
  const PlanResult r2 = planner.PlanSecondSight(second.image, first.X_WV, first.direction);
  EXPECT_TRUE(r2.alternatives.empty());
}

// A chosen direction without a collision-free grasp is replaced by the best
// alternative direction that has one (alternatives.replace_failed_choice);
// plans whose choice had a grasp are unchanged. A large clearance makes the
// chosen direction's candidates collide in some of these scenes.
TEST(PlannerAlternatives, FailedChoiceIsReplacedByTheBestAlternative) {
  PlannerConfig on = AlternativesConfigWith(2, 0.35);
  on.collision.clearance = 0.017;
  PlannerConfig off = on;
  off.alternatives.replace_failed_choice = false;
  const Planner with(on), without(off);
  int replaced = 0, unchanged = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const testing::SyntheticFrame f = ClutterFrame(seed);
    const PlanResult a = with.Plan(f.image, &f.X_WC);
    const PlanResult b = without.Plan(f.image, &f.X_WC);
    if (b.status == PlanStatus::kOk) {
      ASSERT_EQ(a.status, PlanStatus::kOk) << "seed " << seed;
      EXPECT_TRUE(a.grasp->X_WG.isApprox(b.grasp->X_WG)) << "seed " << seed;
      EXPECT_EQ(a.message, b.message);
      ++unchanged;
      continue;
    }
    if (a.status != PlanStatus::kOk) continue;  // no direction had a grasp
    ++replaced;
    EXPECT_EQ(b.status, PlanStatus::kNoGrasp) << "seed " << seed;
    EXPECT_NE(a.message.find("took the best alternative direction"), std::string::npos) << a.message;
    EXPECT_GE(AngleBetween(a.direction, b.direction), on.alternatives.min_separation - 1e-9) << "seed " << seed;
    EXPECT_GE(a.grasp->quality, on.min_quality);
    ASSERT_EQ(a.grasps.size(), 1u);
    EXPECT_LE(a.alternatives.size(), 1u) << "the best alternative became the choice";
    const Scene scene = AnalyzeScene(f.image, &f.X_WC, on.scene);
    const GraspCollisionChecker checker(scene, on.gripper, on.collision);
    EXPECT_FALSE(checker.Check(a.grasp->X_CG, a.grasp->width).collides) << "seed " << seed;
    EXPECT_TRUE(a.X_WV.isApprox(scene.X_WT() * Hemisphere(scene.X_TC(), on.hemisphere).CameraPose(a.direction), 1e-9))
        << "the viewpoint follows the new direction";
  }
  std::cout << replaced << " failed choices replaced, " << unchanged << " plans unchanged of 16\n";
  EXPECT_GT(replaced, 0);
  EXPECT_GT(unchanged, 0);
}

}  // namespace
}  // namespace gads
