// Tests of the quality-model interface (tensor layout, decoding, top-k mean)
// and of the built-in analytic model (docs/quality-model.md) on synthetic
// scenes with known geometry.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "gads/core/analytic_quality_model.h"
#include "gads/core/check.h"
#include "gads/core/quality_model.h"
#include "gads/core/synthetic_scene.h"
#include "test_util.h"

// ---------------------------------------------------------------------------
// Heap-allocation counter for the "no allocation on repeated calls" test:
// this test binary replaces the global operator new.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace gads {
namespace {

using testing::MakeBox;
using testing::MakeLyingCylinder;
using testing::MakeSphere;
using testing::MakeUprightCylinder;
using testing::RenderFrame;
using testing::SyntheticFrame;

constexpr double kCameraHeight = 0.6;

// 256 x 256 view of the default 640 x 480 stream: fx = 210 != fy = 280, the
// anisotropic case the planner's virtual views have.
CameraIntrinsics View256() { return DefaultSyntheticIntrinsics().Scaled(256, 256); }

SyntheticFrame Render(const SyntheticScene& scene,
                      const CameraIntrinsics& intrinsics = View256()) {
  return RenderFrame(scene, StraightDownCamera(kCameraHeight), intrinsics);
}

SyntheticScene SceneOf(std::vector<SyntheticObject> objects) {
  SyntheticScene scene;
  scene.objects = std::move(objects);
  return scene;
}

struct Evaluated {
  QualityTensor tensor;
  SyntheticFrame frame;
};

Evaluated EvaluateFrame(const SyntheticFrame& frame,
                        const AnalyticModelConfig& config = AnalyticModelConfig{}) {
  AnalyticQualityModel model(GripperConfig{}, config);
  Evaluated e;
  e.frame = frame;
  auto scratch = model.MakeScratch();
  model.Evaluate(e.frame.image.depth, e.frame.image.intrinsics, scratch.get(), &e.tensor);
  return e;
}

Evaluated Evaluate(const SyntheticScene& scene,
                   const AnalyticModelConfig& config = AnalyticModelConfig{}) {
  return EvaluateFrame(Render(scene), config);
}

// Lateral distance [m] in the table plane between the grasp centre pixel and
// a world point, measured at the world point's depth.
double LateralDistance(const SyntheticFrame& frame, double u, double v,
                       const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = frame.X_WC.inverse() * p_W;
  const Eigen::Vector3d q_C = frame.image.intrinsics.Backproject(u, v, p_C.z());
  return (q_C - p_C).head<2>().norm();
}

// Max quality over depth bins and the grid centres (u, v) [px] where
// keep(u, v) holds, for angle bin a (a < 0: every angle).
template <class Keep>
double MaxWhere(const Evaluated& e, int a, Keep keep) {
  const QualityTensor& t = e.tensor;
  double best = 0.0;
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      if (!keep(c * t.stride + t.stride / 2, r * t.stride + t.stride / 2)) continue;  // DecodeGrasp's centre
      for (int ai = 0; ai < t.num_angles; ++ai) {
        if (a >= 0 && ai != a) continue;
        for (int k = 0; k < t.num_depths; ++k) {
          best = std::max(best, static_cast<double>(t.quality[t.Index(r, c, ai, k)]));
        }
      }
    }
  }
  return best;
}

// Max quality over depth bins and all centres within `radius` metres (in the
// table plane) of p_W, for angle bin a (a < 0: every angle).
double MaxNear(const Evaluated& e, const Eigen::Vector3d& p_W, double radius, int a) {
  return MaxWhere(e, a, [&](double u, double v) { return LateralDistance(e.frame, u, v, p_W) <= radius; });
}

double MaxAtAngle(const QualityTensor& t, int a) {
  double best = 0.0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c)
      for (int k = 0; k < t.num_depths; ++k)
        best = std::max(best, static_cast<double>(t.quality[t.Index(r, c, a, k)]));
  return best;
}

std::size_t ArgMax(const QualityTensor& t) {
  return static_cast<std::size_t>(
      std::max_element(t.quality.begin(), t.quality.end()) - t.quality.begin());
}

double MaxQuality(const QualityTensor& t) {
  return *std::max_element(t.quality.begin(), t.quality.end());
}

// Angle bin of the image angle psi for L bins.
int AngleBin(double psi, int L) {
  const int a = static_cast<int>(std::lround(psi / M_PI * L));
  return ((a % L) + L) % L;
}

// Distance between angle bins a and b on the circle of L bins (psi mod pi).
int BinDistance(int a, int b, int L) { return std::min((a - b + L) % L, (b - a + L) % L); }

// Angle bin of a horizontal closing axis along world yaw `yaw`, seen by the
// straight-down camera (x_C = x_W, y_C = -y_W). psi is the image angle
// (docs/frames.md): the camera direction (cos yaw, -sin yaw) maps to the
// image direction (fx cos yaw, -fy sin yaw).
int AngleBinOfWorldYaw(double yaw, int L, const CameraIntrinsics& k = View256()) {
  return AngleBin(std::atan2(-k.fy * std::sin(yaw), k.fx * std::cos(yaw)), L);
}

// ---------------------------------------------------------------------------
// Interface: layout, decoding, top-k mean.

TEST(QualityLayoutTest, ValidatesEveryField) {
  QualityLayout layout;
  std::string error;
  EXPECT_TRUE(layout.IsValid(&error));
  layout.num_angles = 0;
  EXPECT_FALSE(layout.IsValid(&error));
  EXPECT_NE(error.find("num_angles"), std::string::npos) << error;
  layout = QualityLayout{};
  layout.num_depths = 0;
  EXPECT_FALSE(layout.IsValid(&error));
  EXPECT_NE(error.find("num_depths"), std::string::npos) << error;
  layout = QualityLayout{};
  layout.stride = 0;
  EXPECT_FALSE(layout.IsValid(&error));
  EXPECT_NE(error.find("stride"), std::string::npos) << error;
}

TEST(QualityTensorTest, ResizeKeepsStorageWhenSizeIsUnchanged) {
  QualityTensor t;
  t.Resize(5, 7, 3, 4, 2);
  EXPECT_EQ(t.size(), 5u * 7 * 3 * 4);
  EXPECT_EQ(t.top_depth.size(), 5u * 7 * 3);
  EXPECT_EQ(t.opening.size(), 5u * 7 * 3);
  EXPECT_EQ(t.depth_offsets.size(), 4u);
  const float* q = t.quality.data();
  const float* d = t.top_depth.data();
  t.Resize(5, 7, 3, 4, 2);
  EXPECT_EQ(t.quality.data(), q);
  EXPECT_EQ(t.top_depth.data(), d);
  EXPECT_THROW(t.Resize(-1, 7, 3, 4, 2), InputError);
  EXPECT_THROW(t.Resize(5, 7, 0, 4, 2), InputError);
  EXPECT_THROW(t.Resize(5, 7, 3, 4, 0), InputError);
}

TEST(DecodeGraspTest, RoundTripsEveryIndex) {
  QualityTensor t;
  const int rows = 5, cols = 7, L = 3, K = 4, stride = 6;
  t.Resize(rows, cols, L, K, stride);
  for (std::size_t i = 0; i < t.top_depth.size(); ++i) {
    t.top_depth[i] = 0.4f + 0.001f * static_cast<float>(i);
    t.opening[i] = 0.01f + 0.0001f * static_cast<float>(i);
  }
  for (int k = 0; k < K; ++k) t.depth_offsets[k] = 0.01f * static_cast<float>(k + 1);
  for (std::size_t i = 0; i < t.size(); ++i) t.quality[i] = static_cast<float>(i) / t.size();

  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      for (int a = 0; a < L; ++a) {
        for (int k = 0; k < K; ++k) {
          const std::size_t i = t.Index(r, c, a, k);
          const Grasp4 g = DecodeGrasp(t, i);
          const std::size_t cell = (static_cast<std::size_t>(r) * cols + c) * L + a;
          EXPECT_DOUBLE_EQ(g.u, c * stride + stride / 2);
          EXPECT_DOUBLE_EQ(g.v, r * stride + stride / 2);
          EXPECT_NEAR(g.angle, a * M_PI / L, 1e-12);
          EXPECT_NEAR(g.depth, t.top_depth[cell] + t.depth_offsets[k], 1e-6);
          EXPECT_FLOAT_EQ(static_cast<float>(g.opening), t.opening[cell]);
          EXPECT_FLOAT_EQ(static_cast<float>(g.quality), t.quality[i]);
        }
      }
    }
  }
  EXPECT_THROW(DecodeGrasp(t, t.size()), InputError);
}

TEST(TopKMeanTest, EqualsMeanOfFullSort) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::bernoulli_distribution zero(0.7);
  std::vector<float> buffer;
  for (int trial = 0; trial < 20; ++trial) {
    QualityTensor t;
    t.Resize(3 + trial % 4, 5, 4, 3, 4);
    const bool sparse = trial % 2 == 0;
    for (float& q : t.quality) q = (sparse && zero(rng)) ? 0.0f : value(rng);
    std::vector<float> sorted = t.quality;
    std::sort(sorted.begin(), sorted.end(), std::greater<float>());
    for (int k : {1, 2, 10, 57, static_cast<int>(t.size())}) {
      const int kk = std::min<int>(k, static_cast<int>(t.size()));
      double expected = 0.0;
      for (int j = 0; j < kk; ++j) expected += sorted[j];
      expected /= kk;
      EXPECT_NEAR(TopKMean(t, k, &buffer), expected, 1e-6) << "trial " << trial << " k " << k;
    }
    EXPECT_FLOAT_EQ(static_cast<float>(TopKMean(t, 1, &buffer)), sorted.front());
  }
}

// With the centre mask the tensor was evaluated with (masked centres hold 0),
// only unmasked centres are read and the mean is the same, for any k (also
// k beyond the masked-out entries, where it reads everything).
TEST(TopKMeanTest, MaskedCentresAreSkippedWithTheSameResult) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::bernoulli_distribution keep(0.4);
  std::vector<float> buffer;
  for (int trial = 0; trial < 20; ++trial) {
    QualityTensor t;
    t.Resize(4 + trial % 3, 6, 4, 3, 4);
    cv::Mat mask(t.rows, t.cols, CV_8UC1);
    const size_t per_centre = static_cast<size_t>(t.num_angles) * t.num_depths;
    for (int c = 0; c < t.rows * t.cols; ++c) {
      const bool on = trial == 0 || keep(rng);  // trial 0: nothing masked out
      mask.data[c] = on ? 255 : 0;
      for (size_t j = 0; j < per_centre; ++j) t.quality[c * per_centre + j] = on ? value(rng) : 0.0f;
    }
    for (int k : {1, 10, 50, 200, static_cast<int>(t.size())}) {
      EXPECT_EQ(TopKMean(t, k, &buffer, &mask), TopKMean(t, k, &buffer)) << trial << " k " << k;
    }
  }
  QualityTensor t;
  t.Resize(2, 2, 1, 1, 1);
  const cv::Mat wrong(3, 2, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(TopKMean(t, 1, &buffer, &wrong), InputError);
}

// The per-centre score: each centre counts once, with its best angle and depth.
TEST(TopKCentreMeanTest, EqualsMeanOfTheBestCentres) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> buffer;
  QualityTensor t;
  t.Resize(5, 6, 4, 3, 4);
  for (float& q : t.quality) q = value(rng);
  std::vector<float> best;
  const size_t per_centre = static_cast<size_t>(t.num_angles) * t.num_depths;
  for (size_t c = 0; c < 30; ++c) {
    best.push_back(*std::max_element(t.quality.begin() + c * per_centre,
                                     t.quality.begin() + (c + 1) * per_centre));
  }
  std::sort(best.begin(), best.end(), std::greater<float>());
  for (int k : {1, 5, 30, 100}) {
    double expected = 0.0;
    const int kk = std::min(k, 30);
    for (int j = 0; j < kk; ++j) expected += best[j];
    EXPECT_NEAR(TopKCentreMean(t, k, &buffer), expected / kk, 1e-6) << k;
  }
  // One centre with every entry at 1 scores 1 at k = 1 but 1/k over k centres
  // when the rest are 0, while the entry-wise top-k would see k ones.
  std::fill(t.quality.begin(), t.quality.end(), 0.0f);
  std::fill(t.quality.begin(), t.quality.begin() + static_cast<long>(per_centre), 1.0f);
  EXPECT_DOUBLE_EQ(TopKCentreMean(t, 1, &buffer), 1.0);
  EXPECT_DOUBLE_EQ(TopKCentreMean(t, 4, &buffer), 0.25);
  EXPECT_DOUBLE_EQ(TopKMean(t, 4, &buffer), 1.0);
  EXPECT_THROW(TopKCentreMean(t, 0, &buffer), InputError);
}

TEST(TopKMeanTest, CountsZerosWhenFewerThanKArePositive) {
  QualityTensor t;
  t.Resize(2, 2, 2, 2, 1);
  std::fill(t.quality.begin(), t.quality.end(), 0.0f);
  t.quality[3] = 0.9f;
  t.quality[7] = 0.3f;
  std::vector<float> buffer;
  EXPECT_NEAR(TopKMean(t, 1, &buffer), 0.9, 1e-7);
  EXPECT_NEAR(TopKMean(t, 4, &buffer), (0.9 + 0.3) / 4, 1e-7);
  EXPECT_NEAR(TopKMean(t, 1000, &buffer), (0.9 + 0.3) / t.size(), 1e-7);
  EXPECT_THROW(TopKMean(t, 0, &buffer), InputError);
  EXPECT_THROW(TopKMean(t, 1, nullptr), InputError);
}

// ---------------------------------------------------------------------------
// Analytic model: configuration and input checks.

TEST(AnalyticModelConfigTest, NamesTheViolatedField) {
  std::string error;
  EXPECT_TRUE(AnalyticModelConfig{}.IsValid(&error));
  auto expect_field = [](AnalyticModelConfig c, const char* field) {
    std::string why;
    EXPECT_FALSE(c.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  AnalyticModelConfig c;
  c.friction = 0.0;
  expect_field(c, "friction");
  c = {};
  c.collision_margin = -0.001;
  expect_field(c, "collision_margin");
  c = {};
  c.min_insertion = 0.0;
  expect_field(c, "min_insertion");
  c = {};
  c.width_margin = std::nan("");
  expect_field(c, "width_margin");
  c = {};
  c.layout.stride = 0;
  expect_field(c, "layout.stride");
}

TEST(AnalyticModelConfigTest, MessagesGiveFieldValueAndBound) {
  auto message = [](AnalyticModelConfig c) {
    std::string why;
    EXPECT_FALSE(c.IsValid(&why));
    EXPECT_FALSE(c.IsValid(nullptr));
    return why;
  };
  AnalyticModelConfig c;
  c.friction = 0.0;
  EXPECT_EQ(message(c), "friction = 0: must be finite and > 0");
  c = {};
  c.collision_margin = -0.001;
  EXPECT_EQ(message(c), "collision_margin = -0.001: must be finite and >= 0");
  c = {};
  c.min_insertion = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message(c), "min_insertion = inf: must be finite and > 0");
  c = {};
  c.layout.stride = 0;  // the nested layout's message, prefixed
  EXPECT_EQ(message(c).rfind("layout.stride = 0: ", 0), 0u) << message(c);
  // The first violation is reported.
  c = {};
  c.friction = -1.0;
  c.width_margin = -1.0;
  EXPECT_EQ(message(c), "friction = -1: must be finite and > 0");
}

TEST(AnalyticQualityModelTest, RejectsBadSetupAndInput) {
  GripperConfig bad_gripper;
  bad_gripper.finger_width = 0.0;
  EXPECT_THROW(AnalyticQualityModel(bad_gripper, AnalyticModelConfig{}), InputError);
  AnalyticModelConfig deep;
  deep.min_insertion = GripperConfig{}.finger_length;
  try {
    AnalyticQualityModel model(GripperConfig{}, deep);
    ADD_FAILURE() << "min_insertion >= finger_length accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_insertion"), std::string::npos) << e.what();
  }

  AnalyticQualityModel model(GripperConfig{}, AnalyticModelConfig{});
  auto scratch = model.MakeScratch();
  QualityTensor out;
  const CameraIntrinsics k = View256();
  cv::Mat depth(k.height, k.width, CV_32FC1, cv::Scalar(0.6));
  EXPECT_THROW(model.Evaluate(depth, k, nullptr, &out), InputError);
  EXPECT_THROW(model.Evaluate(depth, k, scratch.get(), nullptr), InputError);
  class OtherScratch : public QualityScratch {};
  OtherScratch other;
  EXPECT_THROW(model.Evaluate(depth, k, &other, &out), InputError);
  cv::Mat wrong_type(k.height, k.width, CV_64FC1, cv::Scalar(0.6));
  EXPECT_THROW(model.Evaluate(wrong_type, k, scratch.get(), &out), InputError);
  cv::Mat wrong_size(k.height + 1, k.width, CV_32FC1, cv::Scalar(0.6));
  EXPECT_THROW(model.Evaluate(wrong_size, k, scratch.get(), &out), InputError);
  CameraIntrinsics bad_k = k;
  bad_k.fx = -1;
  EXPECT_THROW(model.Evaluate(depth, bad_k, scratch.get(), &out), InputError);
}

// ---------------------------------------------------------------------------
// Analytic model: behaviour on synthetic scenes.

TEST(AnalyticQualityModelTest, LayoutOf256ViewIs64x64x16x16) {
  const Evaluated e = Evaluate(SceneOf({MakeBox({0.04, 0.10, 0.05})}));
  const QualityTensor& t = e.tensor;
  EXPECT_EQ(t.rows, 64);
  EXPECT_EQ(t.cols, 64);
  EXPECT_EQ(t.num_angles, 16);
  EXPECT_EQ(t.num_depths, 16);
  EXPECT_EQ(t.stride, 4);
  EXPECT_EQ(t.size(), 64u * 64 * 16 * 16);
  EXPECT_EQ(t.top_depth.size(), 64u * 64 * 16);
  EXPECT_EQ(t.opening.size(), 64u * 64 * 16);
  ASSERT_EQ(t.depth_offsets.size(), 16u);
  const AnalyticModelConfig config;
  const GripperConfig gripper;
  for (int k = 0; k < 16; ++k) {
    EXPECT_GT(t.depth_offsets[k], config.min_insertion);
    EXPECT_LT(t.depth_offsets[k], gripper.finger_length);
    if (k > 0) {
      EXPECT_GT(t.depth_offsets[k], t.depth_offsets[k - 1]);
    }
  }
}

TEST(AnalyticQualityModelTest, NarrowBoxIsGraspedAcrossItsNarrowSideOnly) {
  // 4 cm along x_W, 10 cm along y_W, 5 cm tall, rotated by 30 deg of yaw so
  // that neither axis lines up with the image axes.
  const double yaw = M_PI / 6;
  const Evaluated e = Evaluate(SceneOf({MakeBox({0.04, 0.10, 0.05}, 0.02, -0.01, yaw)}));
  const int L = e.tensor.num_angles;
  const int across = AngleBinOfWorldYaw(yaw, L);          // closing along the 4 cm side
  const int along = (across + L / 2) % L;                  // closing along the 10 cm side
  const Eigen::Vector3d centre(0.02, -0.01, 0.05);
  const double q_across = MaxNear(e, centre, 0.015, across);
  const double q_along = MaxAtAngle(e.tensor, along);
  EXPECT_GT(q_across, 0.5);
  EXPECT_LT(q_along, 0.05);
  // The best grasp of the whole view is across the narrow side (within one
  // angle bin: 30 deg of yaw falls between two bins), on the box.
  const Grasp4 best = DecodeGrasp(e.tensor, ArgMax(e.tensor));
  EXPECT_LE(BinDistance(AngleBin(best.angle, L), across, L), 1);
  EXPECT_LT(LateralDistance(e.frame, best.u, best.v, centre), 0.015);
  // Its opening clears the 4 cm width by about width_margin per side.
  EXPECT_GT(best.opening, 0.04);
  EXPECT_LE(best.opening, GripperConfig{}.max_opening + 1e-6);
  // Fingertips below the top face (0.55 m) and above the table (0.6 m).
  EXPECT_GT(best.depth, kCameraHeight - 0.05 + AnalyticModelConfig{}.min_insertion - 1e-3);
  EXPECT_LT(best.depth, kCameraHeight - AnalyticModelConfig{}.collision_margin);
}

// The worked example of docs/quality-model.md, number for number.
TEST(AnalyticQualityModelTest, WorkedExampleOfTheDocs) {
  const Evaluated e = Evaluate(SceneOf({MakeBox({0.04, 0.10, 0.05})}));
  const QualityTensor& t = e.tensor;
  const std::size_t cell = (31u * 64 + 31) * 16 + 0;  // (r, c) = (31, 31), a = 0
  EXPECT_NEAR(t.top_depth[cell], 0.55, 1e-6);
  EXPECT_NEAR(t.depth_offsets[15], 0.043906, 1e-6);
  EXPECT_NEAR(t.quality[t.Index(31, 31, 0, 15)], 0.8356, 5e-4);
  EXPECT_NEAR(t.quality[t.Index(31, 31, 0, 0)], 0.212, 1e-3);
  EXPECT_NEAR(t.opening[cell], 0.070562, 1e-5);
  for (int k = 0; k < 16; ++k) EXPECT_EQ(t.quality[t.Index(31, 31, 8, k)], 0.0f) << k;
  const Grasp4 g = DecodeGrasp(t, t.Index(31, 31, 0, 15));
  EXPECT_DOUBLE_EQ(g.u, 126);
  EXPECT_DOUBLE_EQ(g.v, 126);
  EXPECT_NEAR(g.depth, 0.593906, 1e-6);
}

TEST(AnalyticQualityModelTest, BoxWiderThanTheOpeningScoresZero) {
  const Evaluated e = Evaluate(SceneOf({MakeBox({0.12, 0.12, 0.05})}));
  EXPECT_LT(MaxQuality(e.tensor), 0.05);
}

TEST(AnalyticQualityModelTest, EmptyTableScoresZero) {
  const Evaluated e = Evaluate(SceneOf({}));
  EXPECT_LT(MaxQuality(e.tensor), 0.05);
  // The table is the nearest surface between the jaws.
  const std::size_t mid = (32u * 64 + 32) * 16;
  EXPECT_NEAR(e.tensor.top_depth[mid], kCameraHeight, 1e-3);
}

TEST(AnalyticQualityModelTest, FingerIntoNeighbourScoresZero) {
  // Two 4 cm cubes with a 1 cm gap along x_W. Closing along x_W puts a
  // finger into the neighbour; closing along y_W is free.
  const Eigen::Vector3d size(0.04, 0.04, 0.05);
  const Eigen::Vector3d centre(0.0, 0.0, 0.05);
  const int L = AnalyticModelConfig{}.layout.num_angles;
  const int along_x = AngleBinOfWorldYaw(0.0, L);
  const int along_y = AngleBinOfWorldYaw(M_PI / 2, L);
  const Evaluated alone = Evaluate(SceneOf({MakeBox(size)}));
  const Evaluated pair = Evaluate(SceneOf({MakeBox(size), MakeBox(size, 0.05, 0.0)}));
  EXPECT_GT(MaxNear(alone, centre, 0.015, along_x), 0.5);   // fine without the neighbour
  EXPECT_LT(MaxNear(pair, centre, 0.015, along_x), 0.05);   // finger into the neighbour
  EXPECT_GT(MaxNear(pair, centre, 0.015, along_y), 0.5);    // other angle, same box
  // No centre grasps either cube across the gap.
  EXPECT_LT(MaxAtAngle(pair.tensor, along_x), 0.05);
}

// Blanks (sets to unknown) the pixels whose table-plane point lies in
// x0 < x_W < x1, |y_W| < 0.03 (straight-down camera).
void BlankStrip(SyntheticFrame* frame, double x0, double x1) {
  const CameraIntrinsics& k = frame->image.intrinsics;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double x = (u - k.cx) * kCameraHeight / k.fx;
      const double y = (v - k.cy) * kCameraHeight / k.fy;
      if (x > x0 && x < x1 && std::abs(y) < 0.03) frame->image.depth.at<float>(v, u) = 0;
    }
  }
}

TEST(AnalyticQualityModelTest, UnknownDepthUnderAFingerOrBetweenTheJawsScoresZero) {
  const Eigen::Vector3d centre(0.0, 0.0, 0.05);
  const int L = AnalyticModelConfig{}.layout.num_angles;
  const int along_x = AngleBinOfWorldYaw(0.0, L);
  const int along_y = AngleBinOfWorldYaw(M_PI / 2, L);
  const SyntheticFrame frame = Render(SceneOf({MakeBox({0.04, 0.04, 0.05})}));
  // Where the left finger goes when closing along x_W (opening ~6 cm).
  SyntheticFrame finger = frame;
  BlankStrip(&finger, -0.05, -0.025);
  const Evaluated under_finger = EvaluateFrame(finger);
  EXPECT_LT(MaxNear(under_finger, centre, 0.015, along_x), 0.05);
  EXPECT_GT(MaxNear(under_finger, centre, 0.015, along_y), 0.5);
  // In the gap between the cube's side (x = 2 cm) and the right finger.
  SyntheticFrame gap = frame;
  BlankStrip(&gap, 0.0205, 0.024);
  const Evaluated in_gap = EvaluateFrame(gap);
  EXPECT_LT(MaxNear(in_gap, centre, 0.015, along_x), 0.05);
  EXPECT_GT(MaxNear(in_gap, centre, 0.015, along_y), 0.5);
}

TEST(AnalyticQualityModelTest, CubeIsGraspedAcrossItsFacesNotAlongItsDiagonal) {
  // Closing along the diagonal puts the pads on the vertical edges, whose
  // faces are inclined 45 deg to the closing axis: outside the friction cone.
  const Evaluated e = Evaluate(SceneOf({MakeBox({0.04, 0.04, 0.05})}));
  const Eigen::Vector3d centre(0.0, 0.0, 0.05);
  const int L = e.tensor.num_angles;
  EXPECT_GT(MaxNear(e, centre, 0.015, AngleBinOfWorldYaw(0.0, L)), 0.5);
  EXPECT_GT(MaxNear(e, centre, 0.015, AngleBinOfWorldYaw(M_PI / 2, L)), 0.5);
  EXPECT_LT(MaxNear(e, centre, 0.015, AngleBinOfWorldYaw(M_PI / 4, L)), 0.05);
  EXPECT_LT(MaxNear(e, centre, 0.015, AngleBinOfWorldYaw(-M_PI / 4, L)), 0.05);
}

// Max quality at angle bin a over the cells whose centre, back-projected to
// the depth `depth`, lies in the world box |x_W| <= x_max, y_lo <= |y_W| <= y_hi.
double MaxInWorldBand(const Evaluated& e, int a, double depth, double x_max, double y_lo,
                      double y_hi) {
  return MaxWhere(e, a, [&](double u, double v) {
    const Eigen::Vector3d p_W = e.frame.X_WC * e.frame.image.intrinsics.Backproject(u, v, depth);
    return std::abs(p_W.x()) <= x_max && std::abs(p_W.y()) >= y_lo && std::abs(p_W.y()) <= y_hi;
  });
}

TEST(AnalyticQualityModelTest, CentreRowContactRejectsPadsStraddlingAGap) {
  // Two 4 cm boxes side by side along y_W with an 8 mm gap, closed along
  // x_W: a grasp centred in the gap touches each box with one edge of its
  // 22 mm pads, and its centre row sees the table. Without the condition
  // both half bands find material and it scores; with it, it scores 0, and
  // the grasps centred on a box keep their quality.
  const double gap = 0.008;
  const double y_box = 0.02 + 0.5 * gap;
  const SyntheticScene scene = SceneOf(
      {MakeBox({0.04, 0.04, 0.05}, 0.0, y_box), MakeBox({0.04, 0.04, 0.05}, 0.0, -y_box)});
  AnalyticModelConfig on;
  on.centre_row_contact = true;
  const Evaluated off_e = Evaluate(scene);
  const Evaluated on_e = Evaluate(scene, on);
  const int a = AngleBinOfWorldYaw(0.0, off_e.tensor.num_angles);
  const double top = kCameraHeight - 0.05;
  EXPECT_GT(MaxInWorldBand(off_e, a, top, 0.01, 0.0, 0.003), 0.3);
  EXPECT_EQ(MaxInWorldBand(on_e, a, top, 0.01, 0.0, 0.003), 0.0);
  const double on_a_box = MaxInWorldBand(off_e, a, top, 0.01, y_box - 0.008, y_box + 0.008);
  EXPECT_GT(on_a_box, 0.3);
  EXPECT_EQ(MaxInWorldBand(on_e, a, top, 0.01, y_box - 0.008, y_box + 0.008), on_a_box);
}

TEST(AnalyticQualityModelTest, FrictionConeRejectsPadsInclinedToTheFaces) {
  // Camera tilted by 0.9 rad (52 deg) about y_W: its image u axis stays
  // horizontal (along y_W), its v axis is tilted. Closing along image v
  // across the box's 4 cm side (x_W) puts pads tilted by 52 deg against its
  // vertical faces: outside the cone of mu = 0.5 (27 deg), inside mu = 3.
  const double tilt = 0.9;
  const Pose X_WC = LookAtCamera(
      Eigen::Vector3d(kCameraHeight * std::sin(tilt), 0.0, kCameraHeight * std::cos(tilt)),
      Eigen::Vector3d::Zero());
  const Eigen::Vector3d centre(0.0, 0.0, 0.05);
  const int L = AnalyticModelConfig{}.layout.num_angles;
  const int along_v = L / 2;  // image angle 90 deg
  const int along_u = 0;      // horizontal closing axis
  const SyntheticFrame across_x = RenderFrame(SceneOf({MakeBox({0.04, 0.10, 0.05})}), X_WC,
                                              View256());
  AnalyticModelConfig slippery;
  AnalyticModelConfig sticky;
  sticky.friction = 3.0;
  EXPECT_LT(MaxNear(EvaluateFrame(across_x, slippery), centre, 0.02, along_v), 0.05);
  EXPECT_GT(MaxNear(EvaluateFrame(across_x, sticky), centre, 0.02, along_v), 0.15);
  // The same box turned by 90 deg is grasped with a horizontal closing axis.
  const SyntheticFrame across_y = RenderFrame(
      SceneOf({MakeBox({0.04, 0.10, 0.05}, 0.0, 0.0, M_PI / 2)}), X_WC, View256());
  EXPECT_GT(MaxNear(EvaluateFrame(across_y, slippery), centre, 0.02, along_u), 0.5);
}

TEST(AnalyticQualityModelTest, WidthBeyondMaxOpeningMinusMarginIsPenalised) {
  // A 7 cm wide box: with width_margin 1 cm it fits fully (S_width = 1);
  // with 3 cm, S_width = (8.5 - 7) / 3 = 0.5. The opening is max_opening in
  // both cases, so nothing else changes.
  const SyntheticScene scene = SceneOf({MakeBox({0.07, 0.04, 0.05})});
  const Eigen::Vector3d centre(0.0, 0.0, 0.05);
  const int across = AngleBinOfWorldYaw(0.0, AnalyticModelConfig{}.layout.num_angles);
  AnalyticModelConfig wide;
  wide.width_margin = 0.03;
  const double q1 = MaxNear(Evaluate(scene), centre, 0.015, across);
  const double q3 = MaxNear(Evaluate(scene, wide), centre, 0.015, across);
  ASSERT_GT(q1, 0.4);
  EXPECT_NEAR(q3 / q1, 0.5, 0.12);
}

// Best grasp of the whole view: high quality, centred on the object.
void ExpectGraspedThroughCentre(const SyntheticObject& object, const char* what) {
  const Evaluated e = Evaluate(SceneOf({object}));
  const Grasp4 best = DecodeGrasp(e.tensor, ArgMax(e.tensor));
  const Eigen::Vector3d p_W = object.X_WO.translation();
  EXPECT_GT(best.quality, 0.5) << what;
  EXPECT_LT(LateralDistance(e.frame, best.u, best.v, p_W), 0.01)
      << what << ": best grasp at pixel (" << best.u << ", " << best.v << ")";
}

TEST(AnalyticQualityModelTest, SphereIsGraspedThroughItsCentre) {
  ExpectGraspedThroughCentre(MakeSphere(0.05, 0.03, -0.02), "5 cm sphere");
}

TEST(AnalyticQualityModelTest, UprightCylinderIsGraspedThroughItsCentre) {
  ExpectGraspedThroughCentre(MakeUprightCylinder(0.04, 0.06, -0.04, 0.03),
                             "upright 4 cm cylinder");
}

TEST(AnalyticQualityModelTest, LyingCylinderIsGraspedThroughItsCentreAcrossItsAxis) {
  const double yaw = 0.4;
  const SyntheticObject cylinder = MakeLyingCylinder(0.04, 0.10, 0.01, 0.02, yaw);
  ExpectGraspedThroughCentre(cylinder, "lying 4 cm cylinder");
  const Evaluated e = Evaluate(SceneOf({cylinder}));
  const Grasp4 best = DecodeGrasp(e.tensor, ArgMax(e.tensor));
  // Closing across the axis (world yaw + 90 deg), within one angle bin.
  const int L = e.tensor.num_angles;
  const int across = AngleBinOfWorldYaw(yaw + M_PI / 2, L);
  const int got = AngleBin(best.angle, L);
  EXPECT_LE(BinDistance(got, across, L), 1) << "angle bin " << got << " expected " << across;
}

TEST(AnalyticQualityModelTest, SquarePixelViewsTurnAnglesByAQuarterConsistently) {
  // With fx == fy, angles L/2 .. L-1 come from quarter turns of angles
  // 0 .. L/2-1; a tiny fy change forces resampling every angle instead.
  const CameraIntrinsics square = DefaultSyntheticIntrinsics().Scaled(256, 192);
  ASSERT_EQ(square.fx, square.fy);
  CameraIntrinsics nearly = square;
  nearly.fy *= 1.0 + 1e-12;
  const SyntheticFrame frame =
      RenderFrame(MakeClutterScene(8, 0.15, 3), StraightDownCamera(kCameraHeight), square);
  SyntheticFrame frame_nearly = frame;
  frame_nearly.image.intrinsics = nearly;
  const Evaluated turned = EvaluateFrame(frame);
  const Evaluated resampled = EvaluateFrame(frame_nearly);
  const QualityTensor& a = turned.tensor;
  const QualityTensor& b = resampled.tensor;
  ASSERT_EQ(a.size(), b.size());
  const int L = a.num_angles;
  double max_diff_resampled_in_both = 0.0;
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c)
      for (int ai = 0; ai <= L / 2; ++ai)
        for (int k = 0; k < a.num_depths; ++k) {
          const std::size_t i = a.Index(r, c, ai, k);
          max_diff_resampled_in_both =
              std::max(max_diff_resampled_in_both,
                       static_cast<double>(std::abs(a.quality[i] - b.quality[i])));
        }
  EXPECT_LT(max_diff_resampled_in_both, 1e-5);
  // The turned angles are another valid discretisation of the same view:
  // the view's top-k means agree.
  std::vector<float> buffer;
  EXPECT_NEAR(TopKMean(a, 10, &buffer), TopKMean(b, 10, &buffer), 0.02);
  EXPECT_NEAR(TopKMean(a, 100, &buffer), TopKMean(b, 100, &buffer), 0.02);
  // And a narrow box across y_W is grasped at a turned angle (psi = 90 deg).
  const Evaluated box = EvaluateFrame(
      RenderFrame(SceneOf({MakeBox({0.10, 0.04, 0.05})}), StraightDownCamera(kCameraHeight),
                  square));
  const Grasp4 best = DecodeGrasp(box.tensor, ArgMax(box.tensor));
  EXPECT_GT(best.quality, 0.5);
  EXPECT_LE(BinDistance(AngleBin(best.angle, L), L / 2, L), 1);
}

TEST(AnalyticQualityModelTest, QualitiesStayInUnitIntervalOnClutter) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Evaluated e = Evaluate(MakeClutterScene(8, 0.15, seed));
    const QualityTensor& t = e.tensor;
    for (float q : t.quality) {
      ASSERT_TRUE(std::isfinite(q));
      ASSERT_GE(q, 0.0f);
      ASSERT_LE(q, 1.0f);
    }
    for (std::size_t i = 0; i < t.top_depth.size(); ++i) {
      ASSERT_GE(t.top_depth[i], 0.0f);
      ASSERT_GT(t.opening[i], 0.0f);
      ASSERT_LE(t.opening[i], GripperConfig{}.max_opening + 1e-6);
    }
    EXPECT_GT(MaxQuality(t), 0.3) << "seed " << seed << ": clutter has graspable objects";
  }
}

TEST(AnalyticQualityModelTest, RepeatedEvaluateAllocatesNothing) {
  AnalyticQualityModel model(GripperConfig{}, AnalyticModelConfig{});
  const SyntheticFrame frame = Render(MakeClutterScene(8, 0.15, 7));
  auto scratch = model.MakeScratch();
  QualityTensor out;
  model.Evaluate(frame.image.depth, frame.image.intrinsics, scratch.get(), &out);
  const std::vector<float> first = out.quality;
  const float* data = out.quality.data();
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 3; ++i) {
    model.Evaluate(frame.image.depth, frame.image.intrinsics, scratch.get(), &out);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(out.quality.data(), data);
  EXPECT_EQ(out.quality, first);  // deterministic
}

// A clutter view has a graspable centre (the model's speed is tracked by
// tests/bench/planner_bench.cc, BM_QualityTensor256).
TEST(AnalyticQualityModelTest, ClutterViewHasAGraspableCentre) {
  AnalyticQualityModel model(GripperConfig{}, AnalyticModelConfig{});
  const SyntheticFrame frame = Render(MakeClutterScene(10, 0.15, 11));
  auto scratch = model.MakeScratch();
  QualityTensor out;
  model.Evaluate(frame.image.depth, frame.image.intrinsics, scratch.get(), &out);
  EXPECT_GT(MaxQuality(out), 0.0);
}

}  // namespace
}  // namespace gads

namespace gads {
namespace {

// Centres masked out score 0; every other centre scores exactly as unmasked.
TEST(AnalyticQualityModelMask, MaskedCentresAreZeroAndOthersUnchanged) {
  const AnalyticQualityModel model(GripperConfig{}, AnalyticModelConfig{});
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  const cv::Mat depth =
      RenderSyntheticScene(MakeClutterScene(6, 0.12, 4), k, StraightDownCamera(0.6)).depth;
  auto scratch = model.MakeScratch();
  QualityTensor full, masked;
  model.Evaluate(depth, k, scratch.get(), &full);
  cv::Mat mask(full.rows, full.cols, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, full.cols / 2, full.rows)).setTo(255);  // left half only
  model.Evaluate(depth, k, scratch.get(), &masked, &mask);
  const size_t per_centre = static_cast<size_t>(full.num_angles) * full.num_depths;
  int scored_left = 0;
  for (int r = 0; r < full.rows; ++r) {
    for (int c = 0; c < full.cols; ++c) {
      for (size_t i = 0; i < per_centre; ++i) {
        const size_t idx = (static_cast<size_t>(r) * full.cols + c) * per_centre + i;
        if (c < full.cols / 2) {
          ASSERT_EQ(masked.quality[idx], full.quality[idx]) << r << "," << c;
          scored_left += full.quality[idx] > 0;
        } else {
          ASSERT_EQ(masked.quality[idx], 0.0f) << r << "," << c;
        }
      }
    }
  }
  EXPECT_GT(scored_left, 0);
  cv::Mat wrong(3, 3, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(model.Evaluate(depth, k, scratch.get(), &masked, &wrong), InputError);
}

}  // namespace
}  // namespace gads
