// Tests of the direction seeds (core/src/seeds.cc): Algorithm 2,
// SampleSmoothedNormals, and the Surface Normal Histogram baseline.

#include "gads/core/seeds.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/core/limits.h"
#include "test_util.h"

namespace gads {
namespace {

using testing::MakeBox;
using testing::RenderFrame;
using testing::SyntheticFrame;

constexpr double kPi = M_PI;

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double ThetaDifference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 2 * kPi);
  return std::min(d, 2 * kPi - d);
}

Scene AnalyzeOk(const SyntheticFrame& frame) {
  Scene scene = AnalyzeScene(frame.image, &frame.X_WC, {});
  EXPECT_EQ(scene.status, SceneStatus::kOk) << scene.message;
  return scene;
}

// A box rotated by R_WO, floating with its lowest point `clearance` above
// the table (so that its silhouette is a depth discontinuity everywhere).
SyntheticObject FloatingBox(const Eigen::Vector3d& size, const Eigen::Matrix3d& R_WO,
                            double x, double y, double clearance) {
  SyntheticObject box;
  box.shape = SyntheticObject::Shape::kBox;
  box.size = size;
  box.X_WO = Pose::Identity();
  box.X_WO.linear() = R_WO;
  const double half_height = (R_WO.row(2).cwiseAbs() * (size / 2)).value();
  box.X_WO.translation() = Eigen::Vector3d(x, y, half_height + clearance);
  return box;
}

// Rotation whose z axis points along direction (theta, phi) in W.
Eigen::Matrix3d TiltTo(double theta, double phi) {
  return (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

struct FaceHit {
  Eigen::Vector3d normal_W;  // outward normal of the face the point is on
  double margin = 0;         // distance to the face's border [m]
  double off_surface = 0;    // distance from the face plane [m]
};

FaceHit WhichFace(const SyntheticObject& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_O = box.X_WO.inverse() * p_W;
  const Eigen::Vector3d h = box.size / 2;
  int axis = 0;
  for (int a = 1; a < 3; ++a) {
    if (h[a] - std::abs(p_O[a]) < h[axis] - std::abs(p_O[axis])) axis = a;
  }
  FaceHit hit;
  Eigen::Vector3d n_O = Eigen::Vector3d::Zero();
  n_O[axis] = p_O[axis] > 0 ? 1 : -1;
  hit.normal_W = box.X_WO.linear() * n_O;
  hit.off_surface = std::abs(h[axis] - std::abs(p_O[axis]));
  hit.margin = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (a != axis) hit.margin = std::min(hit.margin, h[a] - std::abs(p_O[a]));
  }
  return hit;
}

// ----------------------------------------------------------------- configs

TEST(SeedsConfigTest, DefaultsAreValidAndMatchThePaper) {
  std::string error;
  const SmoothedNormalsConfig smoothed;
  EXPECT_TRUE(smoothed.IsValid(&error)) << error;
  EXPECT_EQ(smoothed.m, 12);
  EXPECT_DOUBLE_EQ(smoothed.epsilon, 0.015);
  EXPECT_NEAR(smoothed.phi_max, kPi / 7, 1e-15);
  const NormalHistogramConfig histogram;
  EXPECT_TRUE(histogram.IsValid(&error)) << error;
  EXPECT_EQ(histogram.theta_bins, 16);
  EXPECT_NEAR(histogram.phi_bin_width, 0.02 * kPi, 1e-15);
}

TEST(SeedsConfigTest, InvalidFieldsAreNamed) {
  auto expect_invalid = [](const auto& config, const std::string& field) {
    std::string error;
    EXPECT_FALSE(config.IsValid(&error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << "'" << error << "' lacks " << field;
  };
  SmoothedNormalsConfig s;
  s.m = 0;
  expect_invalid(s, "m = ");
  s = {};
  s.epsilon = 0;
  expect_invalid(s, "epsilon");
  s = {};
  s.epsilon = NAN;
  expect_invalid(s, "epsilon");
  s = {};
  s.phi_max = 0;
  expect_invalid(s, "phi_max");
  s = {};
  s.phi_max = 1.6;
  expect_invalid(s, "phi_max");
  s = {};
  s.max_tries = 0;
  expect_invalid(s, "max_tries");
  NormalHistogramConfig h;
  h.m = 0;
  expect_invalid(h, "m = ");
  h = {};
  h.theta_bins = 0;
  expect_invalid(h, "theta_bins");
  h = {};
  h.phi_bin_width = -1;
  expect_invalid(h, "phi_bin_width");
  h = {};
  h.phi_bin_width = 1e-9;  // ~5e8 bins
  expect_invalid(h, "phi_bin_width");
  h = {};
  h.phi_max = 2.0;
  expect_invalid(h, "phi_max");
}

TEST(SeedsConfigTest, HistogramSizeLimitsAreTheNamedOnes) {
  std::string error;
  NormalHistogramConfig h;
  h.theta_bins = kMaxThetaBins;
  EXPECT_TRUE(h.IsValid(&error)) << error;
  h.theta_bins = kMaxThetaBins + 1;
  EXPECT_FALSE(h.IsValid(&error));
  EXPECT_NE(error.find("theta_bins = 3601"), std::string::npos) << error;
  h = {};
  h.phi_bin_width = h.phi_max / (0.999 * kMaxPhiBins);
  EXPECT_TRUE(h.IsValid(&error)) << error;
  h.phi_bin_width = h.phi_max / (2.0 * kMaxPhiBins);
  EXPECT_FALSE(h.IsValid(&error));
  EXPECT_NE(error.find("phi_bin_width"), std::string::npos) << error;
}

TEST(SeedsTest, RejectInvalidConfigAndUnusableScene) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.06, 0.06, 0.05})}}, StraightDownCamera(0.7));
  const Scene scene = AnalyzeOk(frame);
  SmoothedNormalsConfig bad;
  bad.max_tries = 0;
  EXPECT_THROW(SampleSmoothedNormals(scene, bad, 1), InputError);
  NormalHistogramConfig bad_histogram;
  bad_histogram.theta_bins = 0;
  EXPECT_THROW(NormalHistogramSeeds(scene, bad_histogram), InputError);

  const Scene empty = AnalyzeScene(RenderFrame(SyntheticScene{}, StraightDownCamera(0.7)).image,
                                   nullptr, {});
  ASSERT_EQ(empty.status, SceneStatus::kNoObjects);
  try {
    SampleSmoothedNormals(empty, {}, 1);
    ADD_FAILURE() << "no-objects scene accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_objects"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NormalHistogramSeeds(empty, {}), InputError);
  Scene broken = scene;
  broken.normals_C.clear();
  EXPECT_THROW(SampleSmoothedNormals(broken, {}, 1), InputError);
}

// ------------------------------------------------------ SampleSmoothedNormals

TEST(SampleSmoothedNormalsTest, BoxTopGivesStraightDown) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.1, 0.12, 0.06}, 0.02, -0.01, 0.3)}},
                  StraightDownCamera(0.7));
  const Scene scene = AnalyzeOk(frame);
  const SmoothedNormalsConfig config;
  const std::vector<DirectionSeed> seeds = SampleSmoothedNormals(scene, config, 42);
  ASSERT_EQ(static_cast<int>(seeds.size()), config.m);
  const Pose X_TC = scene.X_TC();
  for (const DirectionSeed& s : seeds) {
    EXPECT_LT(s.direction.phi, 0.02);
    EXPECT_LE(s.direction.phi, config.phi_max);
    ASSERT_GE(s.pixel_index, 0);
    EXPECT_EQ(scene.object_mask.data[s.pixel_index], 255);
    EXPECT_GT(s.support, 10);
    EXPECT_NEAR(s.n_T.norm(), 1.0, 1e-9);
    const ApproachDirection d = UnitVectorToDirection(s.n_T);
    EXPECT_DOUBLE_EQ(d.phi, s.direction.phi);
    EXPECT_DOUBLE_EQ(d.theta, s.direction.theta);
    EXPECT_LT((s.p_T - X_TC * scene.cloud.points_C[s.pixel_index].cast<double>()).norm(), 1e-9);
    // Vertical side faces (phi = pi/2) are rejected: every seed is on top.
    EXPECT_NEAR(s.p_T.z(), 0.06, 2e-3);
  }
}

TEST(SampleSmoothedNormalsTest, TiltedBoxTopAndSideFaces) {
  // Box tilted by 0.5 rad about y_W: its top faces (theta, phi) = (0, 0.5)
  // and its -x face (pi, pi/2 - 0.5) in W; the camera looks at both from -x.
  const SyntheticObject box = FloatingBox({0.16, 0.16, 0.12}, TiltTo(0.0, 0.5), 0, 0, 0.03);
  const Pose X_WC = LookAtCamera({-0.45, 0.0, 0.5}, {0.0, 0.0, 0.08});
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{box}}, X_WC);
  const Scene scene = AnalyzeOk(frame);
  SmoothedNormalsConfig config;
  config.m = 60;
  config.phi_max = kPi / 2 - 0.1;
  const std::vector<DirectionSeed> seeds = SampleSmoothedNormals(scene, config, 7);
  ASSERT_EQ(static_cast<int>(seeds.size()), config.m);

  const Eigen::Matrix3d R_TW = scene.X_WT().linear().transpose();
  const Eigen::Vector3d top_W = box.X_WO.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d side_W = box.X_WO.linear() * -Eigen::Vector3d::UnitX();
  std::map<int, int> interior_per_face;  // 0 top, 1 side
  for (const DirectionSeed& s : seeds) {
    EXPECT_LE(s.direction.phi, config.phi_max);
    const Eigen::Vector3d p_W = scene.X_WT() * s.p_T;
    const FaceHit hit = WhichFace(box, p_W);
    ASSERT_LT(hit.off_surface, 2e-3) << "seed point not on the box";
    const bool is_top = AngleBetween(hit.normal_W, top_W) < 1e-6;
    const bool is_side = AngleBetween(hit.normal_W, side_W) < 1e-6;
    ASSERT_TRUE(is_top || is_side) << "seed on a face the camera cannot see";
    // Away from the face border by more than epsilon plus the PCL window,
    // the smoothed normal is the face normal.
    if (hit.margin < config.epsilon + 0.01) continue;
    ++interior_per_face[is_top ? 0 : 1];
    const Eigen::Vector3d n_T = R_TW * hit.normal_W;
    const ApproachDirection truth = UnitVectorToDirection(n_T);
    EXPECT_LT(AngleBetween(s.n_T, n_T), 0.03);
    EXPECT_NEAR(s.direction.phi, truth.phi, 0.03);
    EXPECT_LT(ThetaDifference(s.direction.theta, truth.theta), 0.05);
  }
  EXPECT_GE(interior_per_face[0], 5);
  EXPECT_GE(interior_per_face[1], 5);
  // In W the two faces' directions are (0, 0.5) and (pi, pi/2 - 0.5).
  const ApproachDirection top_dir = UnitVectorToDirection(top_W);
  const ApproachDirection side_dir = UnitVectorToDirection(side_W);
  EXPECT_NEAR(top_dir.phi, 0.5, 1e-9);
  EXPECT_NEAR(side_dir.phi, kPi / 2 - 0.5, 1e-9);
  EXPECT_NEAR(side_dir.theta, kPi, 1e-9);
}

TEST(SampleSmoothedNormalsTest, PhiMaxIsNeverExceeded) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(8, 0.18, 11),
                                           LookAtCamera({0.3, -0.25, 0.55}, {0, 0, 0}));
  const Scene scene = AnalyzeOk(frame);
  for (double phi_max : {kPi / 7, 0.15, 1.2}) {
    SmoothedNormalsConfig config;
    config.phi_max = phi_max;
    int total = 0;
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
      const auto seeds = SampleSmoothedNormals(scene, config, seed);
      ASSERT_LE(static_cast<int>(seeds.size()), config.m);
      for (const DirectionSeed& s : seeds) {
        ASSERT_LE(s.direction.phi, phi_max) << "seed " << seed;
        ASSERT_GE(s.direction.theta, 0.0);
        ASSERT_LT(s.direction.theta, 2 * kPi);
        ASSERT_GT(s.n_T.z(), 0.0);
        ASSERT_EQ(scene.object_mask.data[s.pixel_index], 255);
      }
      total += static_cast<int>(seeds.size());
    }
    EXPECT_GT(total, 60 * config.m / 2) << "phi_max " << phi_max;
  }
}

TEST(SampleSmoothedNormalsTest, RunsOutOfTriesWhenEveryNormalIsTooSteep) {
  // Top face at phi = 0.3; with phi_max = 1e-4 every draw is rejected.
  const SyntheticObject box =
      FloatingBox({0.12, 0.1, 0.08}, TiltTo(0.4, 0.3) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                  0, 0, 0.15);
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{box}}, StraightDownCamera(0.7));
  const Scene scene = AnalyzeOk(frame);
  SmoothedNormalsConfig config;
  config.phi_max = 1e-4;
  config.max_tries = 20;
  EXPECT_TRUE(SampleSmoothedNormals(scene, config, 3).empty());
  config.phi_max = 0.6;
  EXPECT_EQ(static_cast<int>(SampleSmoothedNormals(scene, config, 3).size()), config.m);
}

TEST(SampleSmoothedNormalsTest, DeterministicForSeed) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(6, 0.15, 5),
                                           LookAtCamera({0.2, 0.3, 0.6}, {0, 0, 0}));
  const Scene scene = AnalyzeOk(frame);
  SmoothedNormalsConfig config;
  config.phi_max = 1.2;
  const auto a = SampleSmoothedNormals(scene, config, 2024);
  const auto b = SampleSmoothedNormals(scene, config, 2024);
  const auto c = SampleSmoothedNormals(scene, config, 2025);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pixel_index, b[i].pixel_index);
    EXPECT_EQ(a[i].direction.theta, b[i].direction.theta);
    EXPECT_EQ(a[i].direction.phi, b[i].direction.phi);
    EXPECT_EQ(a[i].n_T, b[i].n_T);
    EXPECT_EQ(a[i].support, b[i].support);
  }
  std::vector<int> pa, pc;
  for (const auto& s : a) pa.push_back(s.pixel_index);
  for (const auto& s : c) pc.push_back(s.pixel_index);
  EXPECT_NE(pa, pc);
  // The seeds are spread over the objects, not one point drawn repeatedly.
  EXPECT_GT(std::set<int>(pa.begin(), pa.end()).size(), a.size() / 2);
}

// ------------------------------------------------------ NormalHistogramSeeds

TEST(NormalHistogramSeedsTest, BoxTopFillsTheCentralRing) {
  const SyntheticFrame frame =
      RenderFrame(SyntheticScene{{MakeBox({0.12, 0.1, 0.06}, 0.0, 0.02, 0.2)}},
                  StraightDownCamera(0.7));
  const Scene scene = AnalyzeOk(frame);
  const NormalHistogramConfig config;
  const auto seeds = NormalHistogramSeeds(scene, config);
  ASSERT_FALSE(seeds.empty());
  ASSERT_LE(static_cast<int>(seeds.size()), config.m);
  EXPECT_DOUBLE_EQ(seeds[0].direction.phi, 0.5 * config.phi_bin_width);
  EXPECT_EQ(seeds[0].pixel_index, -1);
  EXPECT_NEAR(seeds[0].p_T.z(), 0.06, 3e-3);  // mean of the top face's points
  for (size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_LE(seeds[i].direction.phi, config.phi_max);
    EXPECT_GT(seeds[i].support, 0);
    EXPECT_LT(AngleBetween(seeds[i].n_T, DirectionToUnitVector(seeds[i].direction)), 1e-12);
    if (i > 0) {
      EXPECT_GE(seeds[i - 1].support, seeds[i].support);
    }
  }
}

struct TiltedFaceCase {
  double theta;
  double phi;
};

// Readable ctest names: "theta=1 phi=0.3".
void PrintTo(const TiltedFaceCase& c, std::ostream* os) {
  *os << "theta=" << c.theta << " phi=" << c.phi;
}

class HistogramTiltedFaceTest : public ::testing::TestWithParam<TiltedFaceCase> {};

TEST_P(HistogramTiltedFaceTest, TopBinHoldsTheDominantFace) {
  const TiltedFaceCase c = GetParam();
  const SyntheticObject box = FloatingBox({0.16, 0.14, 0.05}, TiltTo(c.theta, c.phi), 0, 0, 0.1);
  const SyntheticFrame frame = RenderFrame(SyntheticScene{{box}}, StraightDownCamera(0.7));
  const Scene scene = AnalyzeOk(frame);
  const NormalHistogramConfig config;
  const auto seeds = NormalHistogramSeeds(scene, config);
  ASSERT_FALSE(seeds.empty());
  // The face's direction in T (T = W up to the fitted plane here).
  const ApproachDirection truth = UnitVectorToDirection(
      scene.X_WT().linear().transpose() * (box.X_WO.linear() * Eigen::Vector3d::UnitZ()));
  const double theta_width = 2 * kPi / config.theta_bins;
  const int tb = static_cast<int>(truth.theta / theta_width);
  const int pb = static_cast<int>(truth.phi / config.phi_bin_width);
  const double phi_lo = pb * config.phi_bin_width;
  const double phi_hi = std::min(config.phi_max, phi_lo + config.phi_bin_width);
  EXPECT_NEAR(seeds[0].direction.theta, (tb + 0.5) * theta_width, 1e-12);
  EXPECT_NEAR(seeds[0].direction.phi, 0.5 * (phi_lo + phi_hi), 1e-12);
  EXPECT_LE(seeds[0].direction.phi, config.phi_max);
  EXPECT_GT(seeds[0].support, static_cast<int>(scene.object_indices.size()) / 2);
}

INSTANTIATE_TEST_SUITE_P(
    Faces, HistogramTiltedFaceTest,
    ::testing::Values(TiltedFaceCase{1.0, 0.3}, TiltedFaceCase{4.0, 0.2},
                      // In the last, partial phi bin [0.14 pi, pi/7].
                      TiltedFaceCase{2.6, 0.444}));

TEST(NormalHistogramSeedsTest, CountsEveryNormalUpToPhiMaxOnce) {
  const SyntheticFrame frame = RenderFrame(MakeClutterScene(8, 0.18, 21),
                                           LookAtCamera({-0.2, -0.3, 0.55}, {0, 0, 0}));
  const Scene scene = AnalyzeOk(frame);
  NormalHistogramConfig config;
  config.m = 1000000;  // every non-empty bin
  config.phi_max = 0.9;
  const auto seeds = NormalHistogramSeeds(scene, config);
  const Eigen::Matrix3d R_TC = scene.X_TC().linear();
  int expected = 0, beyond = 0;
  for (int i : scene.object_indices) {
    const Eigen::Vector3f n = scene.normals_C[i];
    if (!n.allFinite()) continue;
    const double phi = std::acos(std::clamp((R_TC * n.cast<double>()).z(), -1.0, 1.0));
    (phi <= config.phi_max ? expected : beyond) += 1;
  }
  ASSERT_GT(beyond, 0) << "the scene should have normals beyond phi_max";
  int total = 0;
  std::set<std::pair<double, double>> centres;
  for (const auto& s : seeds) {
    total += s.support;
    EXPECT_LE(s.direction.phi, config.phi_max);
    EXPECT_TRUE(centres.insert({s.direction.theta, s.direction.phi}).second) << "bin twice";
  }
  EXPECT_EQ(total, expected);
  // Fullest first, ties by bin index (phi ring, then theta).
  for (size_t i = 1; i < seeds.size(); ++i) {
    ASSERT_GE(seeds[i - 1].support, seeds[i].support);
    if (seeds[i - 1].support == seeds[i].support) {
      const auto key = [&](const DirectionSeed& s) {
        return std::make_pair(s.direction.phi, s.direction.theta);
      };
      EXPECT_LT(key(seeds[i - 1]), key(seeds[i]));
    }
  }
  // m limits the count and keeps the fullest bins.
  config.m = 3;
  const auto top3 = NormalHistogramSeeds(scene, config);
  ASSERT_EQ(top3.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(top3[i].support, seeds[i].support);
    EXPECT_EQ(top3[i].direction.theta, seeds[i].direction.theta);
  }
}

}  // namespace
}  // namespace gads
