// Tests of the learned quality model (docs/learned-model.md): the shipped
// model loads and gives the analytic layout and ranges, its C++ output equals
// the exported reference pair, bad model files are errors naming the file,
// and the input normalisation follows the documented rule.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "gads/core/check.h"
#include "gads/core/learned_quality_model.h"
#include "gads/core/planner.h"
#include "gads/core/synthetic_scene.h"
#include "test_util.h"

namespace gads {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

/// A float32 C-order .npy file: its shape and values.
struct NpyArray {
  std::vector<int> shape;
  std::vector<float> values;
};

NpyArray ReadFloatNpy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << path;
  char magic[8];
  f.read(magic, 8);
  unsigned char len[2];
  f.read(reinterpret_cast<char*>(len), 2);
  std::string header(len[0] | (len[1] << 8), '\0');
  f.read(header.data(), static_cast<std::streamsize>(header.size()));
  EXPECT_NE(header.find("'<f4'"), std::string::npos) << path << ": " << header;
  EXPECT_NE(header.find("False"), std::string::npos) << path << ": Fortran order";
  NpyArray a;
  const auto open = header.find('(');
  const auto close = header.find(')');
  std::string dims = header.substr(open + 1, close - open - 1);
  std::size_t n = 1;
  for (std::size_t p = 0; p < dims.size();) {
    const auto comma = dims.find(',', p);
    const std::string d = dims.substr(p, comma == std::string::npos ? std::string::npos : comma - p);
    if (d.find_first_not_of(' ') != std::string::npos) {
      a.shape.push_back(std::stoi(d));
      n *= a.shape.back();
    }
    if (comma == std::string::npos) break;
    p = comma + 1;
  }
  a.values.resize(n);
  f.read(reinterpret_cast<char*>(a.values.data()), static_cast<std::streamsize>(n * sizeof(float)));
  EXPECT_TRUE(f.good()) << path << ": short file";
  return a;
}

std::string ShippedModel() { return ResolveModelFile(""); }

/// A folder of the test's own, removed at the end.
class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("gads-learned-" + std::to_string(::getpid()) + "-" +
                                                  std::to_string(counter_++))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(LearnedQualityModelTest, ShippedModelHasTheAnalyticLayoutAndQualitiesInRange) {
  PlannerConfig config;
  config.quality_model = QualityModelKind::kLearned;
  const auto model = MakeQualityModel(config);
  ASSERT_EQ(model->name(), "learned");
  EXPECT_EQ(model->layout().num_angles, config.model.layout.num_angles);
  EXPECT_EQ(model->layout().num_depths, config.model.layout.num_depths);
  EXPECT_EQ(model->layout().stride, config.model.layout.stride);

  const SyntheticScene scene = MakeClutterScene(10, 0.13, 3);
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  const cv::Mat depth = RenderSyntheticScene(scene, k, StraightDownCamera(0.62)).depth;
  const AnalyticQualityModel analytic(config.gripper, config.model);
  QualityTensor learned_t, analytic_t;
  auto s1 = model->MakeScratch();
  auto s2 = analytic.MakeScratch();
  model->Evaluate(depth, k, s1.get(), &learned_t);
  analytic.Evaluate(depth, k, s2.get(), &analytic_t);
  ASSERT_EQ(learned_t.rows, 64);
  ASSERT_EQ(learned_t.cols, 64);
  ASSERT_EQ(learned_t.size(), analytic_t.size());
  int feasible = 0, differ = 0;
  for (std::size_t i = 0; i < learned_t.size(); ++i) {
    const float q = learned_t.quality[i];
    ASSERT_GE(q, 0.0f);
    ASSERT_LE(q, 1.0f);
    if (analytic_t.quality[i] == 0.0f) {
      ASSERT_EQ(q, 0.0f) << "entry " << i << ": infeasible for the analytic model";
    } else {
      ++feasible;
      differ += std::abs(q - analytic_t.quality[i]) > 1e-3f;
    }
  }
  EXPECT_GT(feasible, 100);
  EXPECT_GT(differ, feasible / 2) << "the network re-scores the feasible grasps";
  // Geometry is the analytic model's.
  EXPECT_EQ(learned_t.top_depth, analytic_t.top_depth);
  EXPECT_EQ(learned_t.opening, analytic_t.opening);
  EXPECT_EQ(learned_t.depth_offsets, analytic_t.depth_offsets);
}

TEST(LearnedQualityModelTest, OutputEqualsTheExportedReferenceWithin1e4) {
  const LearnedQualityModel model(ShippedModel(), GripperConfig{}, AnalyticModelConfig{});
  ASSERT_FALSE(model.info().reference_input.empty());
  const NpyArray in = ReadFloatNpy(model.info().reference_input);
  const NpyArray want = ReadFloatNpy(model.info().reference_output);
  ASSERT_EQ(in.shape.size(), 4u);
  cv::Mat blob(4, in.shape.data(), CV_32F, const_cast<float*>(in.values.data()));
  auto scratch = model.MakeScratch();
  const cv::Mat got = model.RunNetwork(blob, scratch.get());
  ASSERT_EQ(want.shape.size(), 4u);
  for (int d = 0; d < 4; ++d) ASSERT_EQ(got.size[d], want.shape[d]) << "dim " << d;
  const float* g = got.ptr<float>();
  double worst = 0;
  for (std::size_t i = 0; i < want.values.size(); ++i)
    worst = std::max(worst, static_cast<double>(std::abs(g[i] - want.values[i])));
  EXPECT_LE(worst, 1e-4);
}

/// The shipped model copied into `dir` under `stem`, the line of its sidecar
/// that starts with `key` replaced by `line` ("" drops it); the copy's path.
std::string CopyShippedModelWithLine(const TempDir& dir, const std::string& stem,
                                     const std::string& key, const std::string& line) {
  const std::string shipped = ShippedModel();
  std::ifstream in(fs::path(shipped).replace_extension(".yaml"));
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto found = yaml.find("\n" + key);
  EXPECT_NE(found, std::string::npos) << "the shipped sidecar has a line '" << key << "'";
  if (found != std::string::npos) {
    const auto at = found + 1;
    yaml.replace(at, yaml.find('\n', at) + 1 - at, line);
  }
  fs::copy_file(shipped, dir / (stem + ".onnx"));
  WriteText(dir / (stem + ".yaml"), yaml);
  return (dir / (stem + ".onnx")).string();
}

/// The shipped model copied into `dir` under `stem`, its sidecar's
/// network.receptive_field line replaced by `receptive_field_line` ("" drops it).
std::string CopyShippedModel(const TempDir& dir, const std::string& stem,
                             const std::string& receptive_field_line) {
  return CopyShippedModelWithLine(dir, stem, "  receptive_field: ", receptive_field_line);
}

/// Two boxes in one corner of a 256^2 view: the feasible cells cover a small
/// part of it.
cv::Mat CornerObjectsView(CameraIntrinsics* k) {
  SyntheticScene scene;
  for (const double x : {0.08, 0.12}) {
    SyntheticObject box;
    box.size = {0.03, 0.05, 0.06};
    box.X_WO = Pose::Identity();
    box.X_WO.translation() = Eigen::Vector3d(x, 0.09, 0.03);
    scene.objects.push_back(box);
  }
  *k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  return RenderSyntheticScene(scene, *k, StraightDownCamera(0.62)).depth;
}

double MaxDifference(const QualityTensor& a, const QualityTensor& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::max(worst, static_cast<double>(std::abs(a.quality[i] - b.quality[i])));
  return worst;
}

TEST(LearnedQualityModelTest, NetworkRunsOnTheFeasibleWindowWithTheWholeViewsQualities) {
  TempDir dir;
  const LearnedQualityModel windowed(ShippedModel(), GripperConfig{}, AnalyticModelConfig{});
  ASSERT_EQ(windowed.info().receptive_field, 65);
  const LearnedQualityModel whole(CopyShippedModel(dir, "whole", ""), GripperConfig{},
                                  AnalyticModelConfig{});
  ASSERT_EQ(whole.info().receptive_field, 0);
  CameraIntrinsics k;
  const cv::Mat depth = CornerObjectsView(&k);
  auto s1 = windowed.MakeScratch();
  auto s2 = whole.MakeScratch();
  QualityTensor a, b;
  windowed.Evaluate(depth, k, s1.get(), &a);
  whole.Evaluate(depth, k, s2.get(), &b);
  const cv::Rect window = windowed.NetworkWindow(a);
  EXPECT_EQ(whole.NetworkWindow(b), cv::Rect(0, 0, 256, 256));
  EXPECT_EQ(window.x % 4, 0);
  EXPECT_EQ(window.y % 4, 0);
  EXPECT_LT(window.area(), 256 * 256 / 2) << window;
  EXPECT_GT(window.area(), 0);
  EXPECT_LE(MaxDifference(a, b), 1e-5);
  EXPECT_EQ(a.top_depth, b.top_depth);

  // Both equal the plain network (whole view, all channels, ONNX Sigmoid,
  // then the calibration and the sidecar's combine) at every feasible bin:
  // neither the window nor the sparse head changes a value.
  ASSERT_TRUE(windowed.has_sparse_head());
  const AnalyticQualityModel analytic(GripperConfig{}, AnalyticModelConfig{});
  auto s_a = analytic.MakeScratch();
  QualityTensor q_a;
  analytic.Evaluate(depth, k, s_a.get(), &q_a);
  std::vector<float> buffer;
  cv::Mat blob;
  NormaliseLearnedInput(depth, 256, 256, windowed.info().input, &buffer, &blob);
  const cv::Mat plain = windowed.RunNetwork(blob, s1.get());
  const std::size_t plane = 64 * 64;
  int feasible = 0;
  double worst = 0;
  for (int cell = 0; cell < 64 * 64; ++cell) {
    for (int ch = 0; ch < 256; ++ch) {
      const float q = a.quality[static_cast<std::size_t>(cell) * 256 + ch];
      if (q == 0.0f) continue;
      ++feasible;
      const float s = plain.ptr<float>()[ch * plane + cell];
      const float want = CombineLearnedQuality(windowed.info(),
                                               q_a.quality[static_cast<std::size_t>(cell) * 256 + ch],
                                               std::log(s) - std::log1p(-s));
      worst = std::max(worst, static_cast<double>(std::abs(q - want)));
    }
  }
  EXPECT_GT(feasible, 50);
  EXPECT_LE(worst, 1e-5);

  // With a centre mask (the planner's): a smaller window, the same qualities.
  cv::Mat mask(a.rows, a.cols, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, a.cols * 3 / 4, a.rows)).setTo(1);
  windowed.Evaluate(depth, k, s1.get(), &a, &mask);
  whole.Evaluate(depth, k, s2.get(), &b, &mask);
  EXPECT_LE(windowed.NetworkWindow(a).area(), window.area());
  EXPECT_LE(MaxDifference(a, b), 1e-5);

  // A receptive field stated too small is caught by the comparison above:
  // cells near the window's edge then read the padding.
  const LearnedQualityModel narrow(CopyShippedModel(dir, "narrow", "  receptive_field: 1\n"),
                                   GripperConfig{}, AnalyticModelConfig{});
  auto s3 = narrow.MakeScratch();
  windowed.Evaluate(depth, k, s1.get(), &a);
  narrow.Evaluate(depth, k, s3.get(), &b);
  EXPECT_GT(MaxDifference(a, b), 1e-3);
}

TEST(LearnedQualityModelTest, ViewWithNothingFeasibleRunsNoNetworkAndStaysZero) {
  const LearnedQualityModel model(ShippedModel(), GripperConfig{}, AnalyticModelConfig{});
  const CameraIntrinsics k = DefaultSyntheticIntrinsics().Scaled(256, 256);
  const cv::Mat table = RenderSyntheticScene(SyntheticScene{}, k, StraightDownCamera(0.62)).depth;
  auto scratch = model.MakeScratch();
  QualityTensor t;
  model.Evaluate(table, k, scratch.get(), &t);
  EXPECT_TRUE(model.NetworkWindow(t).empty());
  for (const float q : t.quality) ASSERT_EQ(q, 0.0f);
}

TEST(LearnedQualityModelTest, CalibrationIsLinearBetweenKnotsAndClampsBeyondThem) {
  LearnedCalibration c;
  EXPECT_EQ(c.Apply(0.3f), 0.3f);  // none: the identity
  c.network = {0.1f, 0.2f, 0.6f};
  c.analytic = {0.05f, 0.4f, 0.8f};
  EXPECT_FLOAT_EQ(c.Apply(0.0f), 0.05f);
  EXPECT_FLOAT_EQ(c.Apply(0.1f), 0.05f);
  EXPECT_FLOAT_EQ(c.Apply(0.15f), 0.225f);
  EXPECT_FLOAT_EQ(c.Apply(0.2f), 0.4f);
  EXPECT_FLOAT_EQ(c.Apply(0.5f), 0.7f);
  EXPECT_FLOAT_EQ(c.Apply(0.9f), 0.8f);
  for (float q = 0.0f; q < 1.0f; q += 0.01f) EXPECT_LE(c.Apply(q), c.Apply(q + 0.01f));

  // The shipped model's: monotone, raises the network's shrunk qualities to
  // the analytic scale and keeps every feasible bin above 0.
  const LearnedQualityModel model(ShippedModel(), GripperConfig{}, AnalyticModelConfig{});
  const LearnedCalibration& shipped = model.info().calibration;
  ASSERT_FALSE(shipped.empty());
  EXPECT_GT(shipped.Apply(0.0f), 0.0f);
  EXPECT_GT(shipped.Apply(0.3f), 0.3f);
  for (float q = 0.0f; q < 1.0f; q += 0.001f) ASSERT_LE(shipped.Apply(q), shipped.Apply(q + 0.001f));
}

/// The shipped network under `stem` in `dir` with a minimal sidecar whose
/// network section is `network` (YAML flow map) and calibration `calibration`.
std::string ShippedNetworkWithSidecar(const TempDir& dir, const std::string& stem,
                                      const std::string& network,
                                      const std::string& calibration = "null") {
  fs::copy_file(ShippedModel(), dir / (stem + ".onnx"));
  WriteText(dir / (stem + ".yaml"),
            "format: gads-learned-quality-model/1\nlayout: {num_angles: 16, num_depths: 16, "
            "stride: 4}\ninput: {scale: 0.05, clip: 4}\nnetwork: " + network +
                "\ncalibration: " + calibration + "\n");
  return (dir / (stem + ".onnx")).string();
}

/// Two learned models' and the analytic model's tensors of CornerObjectsView.
struct CornerTensors {
  cv::Mat depth;
  CameraIntrinsics k;
  QualityTensor first, second, analytic;
};

CornerTensors EvaluateCornerView(const LearnedQualityModel& first,
                                 const LearnedQualityModel& second) {
  CornerTensors t;
  t.depth = CornerObjectsView(&t.k);
  const AnalyticQualityModel analytic(GripperConfig{}, AnalyticModelConfig{});
  auto s1 = first.MakeScratch();
  auto s2 = second.MakeScratch();
  auto s3 = analytic.MakeScratch();
  first.Evaluate(t.depth, t.k, s1.get(), &t.first);
  second.Evaluate(t.depth, t.k, s2.get(), &t.second);
  analytic.Evaluate(t.depth, t.k, s3.get(), &t.analytic);
  return t;
}

TEST(LearnedQualityModelTest, CombineResidualIsALogitCorrectionOfTheAnalyticQuality) {
  LearnedModelInfo residual;
  residual.combine = LearnedCombine::kResidual;
  // z = 0 leaves the analytic quality; the correction is monotone in z.
  for (const float qa : {0.01f, 0.2f, 0.5f, 0.93f}) {
    EXPECT_NEAR(CombineLearnedQuality(residual, qa, 0.0f), qa, 1e-6);
    EXPECT_GT(CombineLearnedQuality(residual, qa, 0.5f), qa);
    EXPECT_LT(CombineLearnedQuality(residual, qa, -0.5f), qa);
  }
  EXPECT_NEAR(CombineLearnedQuality(residual, 0.2f, std::log(3.0f)), 0.75f / 1.75f,
              1e-6);  // odds 0.25 x 3 = 0.75
  EXPECT_NEAR(CombineLearnedQuality(residual, 0.5f, std::log(3.0f)), 0.75f, 1e-6);  // odds 1 x 3
  // Replace ignores the analytic quality: sigmoid(z), then the calibration.
  const LearnedModelInfo replace;
  EXPECT_NEAR(CombineLearnedQuality(replace, 0.9f, 0.0f), 0.5f, 1e-6);

  // A residual sidecar over the shipped network: every feasible bin is
  // sigmoid(logit(analytic) + z) with z the plain network's logit, on the
  // sparse-head path and on the whole network; infeasible bins stay 0.
  TempDir dir;
  const LearnedQualityModel sparse(
      ShippedNetworkWithSidecar(dir, "res", "{receptive_field: 65, combine: residual}"),
      GripperConfig{}, AnalyticModelConfig{});
  ASSERT_EQ(sparse.info().combine, LearnedCombine::kResidual);
  ASSERT_TRUE(sparse.has_sparse_head());
  const LearnedQualityModel whole(ShippedNetworkWithSidecar(dir, "res-whole", "{combine: residual}"),
                                  GripperConfig{}, AnalyticModelConfig{});
  const CornerTensors t = EvaluateCornerView(sparse, whole);
  const QualityTensor &a = t.first, &b = t.second, &q_a = t.analytic;
  std::vector<float> buffer;
  cv::Mat blob;
  NormaliseLearnedInput(t.depth, 256, 256, sparse.info().input, &buffer, &blob);
  auto s1 = sparse.MakeScratch();
  const cv::Mat plain = sparse.RunNetwork(blob, s1.get());
  const std::size_t plane = 64 * 64;
  int feasible = 0, changed = 0;
  double worst = 0;
  for (int cell = 0; cell < 64 * 64; ++cell) {
    for (int ch = 0; ch < 256; ++ch) {
      const std::size_t i = static_cast<std::size_t>(cell) * 256 + ch;
      if (q_a.quality[i] == 0.0f) {
        ASSERT_EQ(a.quality[i], 0.0f);
        ASSERT_EQ(b.quality[i], 0.0f);
        continue;
      }
      ++feasible;
      const double s = plain.ptr<float>()[ch * plane + cell];
      const double qa = std::clamp(static_cast<double>(q_a.quality[i]), 1e-4, 1 - 1e-4);
      const double want =
          1 / (1 + std::exp(-(std::log(qa / (1 - qa)) + std::log(s / (1 - s)))));
      worst = std::max({worst, std::abs(a.quality[i] - want), std::abs(b.quality[i] - want)});
      changed += std::abs(a.quality[i] - q_a.quality[i]) > 1e-3f;
    }
  }
  EXPECT_GT(feasible, 50);
  EXPECT_GT(changed, feasible / 2);
  EXPECT_LE(worst, 1e-4);
}

TEST(LearnedQualityModelTest, CombineMeanWeighsTheCalibratedNetworkAgainstTheAnalyticQuality) {
  LearnedModelInfo mean;
  mean.combine = LearnedCombine::kMean;
  mean.mean_weight = 0.25f;
  // (1 - w) q_a + w sigmoid(z): with z = 0 the network says 0.5.
  EXPECT_NEAR(CombineLearnedQuality(mean, 0.9f, 0.0f), 0.75f * 0.9f + 0.25f * 0.5f, 1e-6);
  EXPECT_NEAR(CombineLearnedQuality(mean, 0.2f, std::log(3.0f)), 0.75f * 0.2f + 0.25f * 0.75f,
              1e-6);
  // The network part is calibrated first.
  mean.calibration.network = {0.0f, 1.0f};
  mean.calibration.analytic = {0.1f, 0.6f};
  EXPECT_NEAR(CombineLearnedQuality(mean, 0.4f, 0.0f), 0.75f * 0.4f + 0.25f * 0.35f, 1e-6);
  // A weak network cannot pull a feasible grasp below (1 - w) of its
  // analytic quality (the floor that keeps min_quality meaningful).
  EXPECT_GE(CombineLearnedQuality(mean, 0.4f, -30.0f), 0.75f * 0.4f);

  // The shipped model (combine mean, weight 0.5), on the sparse-head path:
  // every feasible bin is the mean of the analytic quality and the same
  // network's calibrated quality (its sidecar with combine: replace).
  TempDir dir;
  const std::string replace_onnx =
      CopyShippedModelWithLine(dir, "replace", "  combine: ", "  combine: replace\n");
  const LearnedQualityModel blended(ShippedModel(), GripperConfig{}, AnalyticModelConfig{});
  const LearnedQualityModel network(replace_onnx, GripperConfig{}, AnalyticModelConfig{});
  ASSERT_EQ(blended.info().combine, LearnedCombine::kMean);
  ASSERT_FLOAT_EQ(blended.info().mean_weight, 0.5f);
  ASSERT_EQ(network.info().combine, LearnedCombine::kReplace);
  ASSERT_FALSE(blended.info().calibration.empty());
  const CornerTensors t = EvaluateCornerView(blended, network);
  const QualityTensor &b = t.first, &n = t.second, &q_a = t.analytic;
  int feasible = 0;
  double worst = 0;
  for (std::size_t i = 0; i < q_a.size(); ++i) {
    if (q_a.quality[i] == 0.0f) {
      ASSERT_EQ(b.quality[i], 0.0f);
      continue;
    }
    ++feasible;
    worst = std::max(worst, std::abs(b.quality[i] - 0.5 * (q_a.quality[i] + n.quality[i])));
  }
  EXPECT_GT(feasible, 50);
  EXPECT_LE(worst, 1e-5);
}

TEST(LearnedQualityModelTest, MissingModelFileIsAnErrorNamingIt) {
  PlannerConfig config;
  config.quality_model = QualityModelKind::kLearned;
  config.model_file = "/nonexistent/net.onnx";
  const std::string e = ErrorOf([&] { MakeQualityModel(config); });
  EXPECT_NE(e.find("/nonexistent/net.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
}

TEST(LearnedQualityModelTest, MalformedFilesAreErrorsNamingTheFileAndField) {
  TempDir dir;
  const std::string shipped = ShippedModel();
  const std::string sidecar = fs::path(shipped).replace_extension(".yaml").string();
  std::ifstream in(sidecar);
  const std::string good_yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // The network is not ONNX.
  WriteText(dir / "bad.onnx", "this is not a protobuf");
  WriteText(dir / "bad.yaml", good_yaml);
  std::string e = ErrorOf([&] {
    LearnedQualityModel m((dir / "bad.onnx").string(), GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find((dir / "bad.onnx").string()), std::string::npos) << e;

  // No sidecar.
  fs::copy_file(shipped, dir / "lonely.onnx");
  e = ErrorOf([&] {
    LearnedQualityModel m((dir / "lonely.onnx").string(), GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("lonely.yaml"), std::string::npos) << e;

  // A receptive field that is not a positive number of pixels.
  CopyShippedModel(dir, "rf0", "  receptive_field: 0\n");
  e = ErrorOf([&] {
    LearnedQualityModel m((dir / "rf0.onnx").string(), GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("network.receptive_field = 0"), std::string::npos) << e;

  // Calibrations that are not monotone maps onto (0, 1].
  const auto calibrated = [&](const std::string& stem, const std::string& calibration) {
    const std::string onnx = ShippedNetworkWithSidecar(dir, stem, "{}", calibration);
    return ErrorOf([&] { LearnedQualityModel m(onnx, GripperConfig{}, AnalyticModelConfig{}); });
  };
  e = calibrated("c1", "{network: [0.1, 0.1], analytic: [0.1, 0.2]}");
  EXPECT_NE(e.find("calibration.network[1] = 0.1: must be > calibration.network[0]"),
            std::string::npos) << e;
  e = calibrated("c2", "{network: [0.1, 0.2], analytic: [0.3, 0.2]}");
  EXPECT_NE(e.find("calibration.analytic[1] = 0.2: must be >="), std::string::npos) << e;
  e = calibrated("c3", "{network: [0.1, 0.2, 0.3], analytic: [0.1, 0.2]}");
  EXPECT_NE(e.find("must be equal and >= 2"), std::string::npos) << e;
  e = calibrated("c4", "{network: [0.0, 0.2], analytic: [0.0, 0.2]}");
  EXPECT_NE(e.find("calibration.analytic[0] = 0: must be > 0"), std::string::npos) << e;
  e = calibrated("c5", "{network: [0.0, 1.5], analytic: [0.1, 0.2]}");
  EXPECT_NE(e.find("calibration.network[1] = 1.5: must be in [0, 1]"), std::string::npos) << e;
  e = calibrated("c6", "{analytic: [0.1, 0.2]}");
  EXPECT_NE(e.find("calibration.network missing"), std::string::npos) << e;
  e = calibrated("c7", "[0.1, 0.2]");
  EXPECT_NE(e.find("calibration: must be a map"), std::string::npos) << e;

  // network.combine: only replace or residual, and a residual model has no
  // calibration.
  e = ErrorOf([&] {
    LearnedQualityModel m(ShippedNetworkWithSidecar(dir, "blend", "{combine: blend}"),
                          GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("network.combine = 'blend': must be 'replace', 'residual' or 'mean'"),
            std::string::npos) << e;
  e = ErrorOf([&] {
    LearnedQualityModel m(ShippedNetworkWithSidecar(dir, "mean0", "{combine: mean, mean_weight: 0}"),
                          GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("network.mean_weight = 0: must be in (0, 1] with combine 'mean'"),
            std::string::npos) << e;
  e = ErrorOf([&] {
    LearnedQualityModel m(ShippedNetworkWithSidecar(dir, "meannow", "{combine: mean}"),
                          GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("network.mean_weight"), std::string::npos) << e;
  e = ErrorOf([&] {
    LearnedQualityModel m(ShippedNetworkWithSidecar(dir, "rescal", "{combine: residual}",
                                                    "{network: [0.1, 0.2], analytic: [0.1, 0.2]}"),
                          GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("calibration: must be null with network.combine 'residual'"),
            std::string::npos) << e;

  // A sidecar without layout.num_depths.
  fs::copy_file(shipped, dir / "nolayout.onnx");
  WriteText(dir / "nolayout.yaml",
            "format: gads-learned-quality-model/1\nlayout: {num_angles: 16, stride: 4}\n"
            "input: {scale: 0.05, clip: 4}\n");
  e = ErrorOf([&] {
    LearnedQualityModel m((dir / "nolayout.onnx").string(), GripperConfig{}, AnalyticModelConfig{});
  });
  EXPECT_NE(e.find("nolayout.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("layout.num_depths"), std::string::npos) << e;

  // A layout other than the planner's.
  AnalyticModelConfig eight;
  eight.layout.num_angles = 8;
  e = ErrorOf([&] { LearnedQualityModel m(shipped, GripperConfig{}, eight); });
  EXPECT_NE(e.find("num_angles 16"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.model.layout"), std::string::npos) << e;
}

TEST(LearnedQualityModelTest, NormalisationUsesTheLowerMedianAndClips) {
  cv::Mat depth(2, 4, CV_32FC1);
  const float values[] = {0.50f, 0.60f, 0.0f, 0.70f, 0.55f, 2.0f, 0.52f, 0.0f};
  std::memcpy(depth.data, values, sizeof(values));
  // Known: 0.50 0.60 0.70 0.55 2.0 0.52 (6 values): sorted 0.50 0.52 0.55 0.60
  // 0.70 2.0; the lower middle is 0.55.
  std::vector<float> buffer;
  cv::Mat blob;
  NormaliseLearnedInput(depth, 2, 4, LearnedInputNormalisation{0.05, 4.0}, &buffer, &blob);
  ASSERT_EQ(blob.dims, 4);
  const float* x = blob.ptr<float>();
  EXPECT_NEAR(x[0], (0.50f - 0.55f) / 0.05f, 1e-5);
  EXPECT_NEAR(x[1], (0.60f - 0.55f) / 0.05f, 1e-5);
  EXPECT_EQ(x[2], 4.0f);  // unknown: far
  EXPECT_NEAR(x[4], 0.0f, 1e-6);
  EXPECT_EQ(x[5], 4.0f);  // clipped
  EXPECT_EQ(x[7], 4.0f);
}

TEST(LearnedQualityModelTest, QualityModelKindParsesBothNamesAndRejectsOthers) {
  EXPECT_EQ(ParseQualityModelKind("learned"), QualityModelKind::kLearned);
  EXPECT_EQ(ParseQualityModelKind("analytic"), QualityModelKind::kAnalytic);
  const std::string e = ErrorOf([] { ParseQualityModelKind("fcgqcnn"); });
  EXPECT_NE(e.find("analytic, learned"), std::string::npos) << e;
}

}  // namespace
}  // namespace gads
