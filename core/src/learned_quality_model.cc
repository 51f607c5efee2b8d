#include "gads/core/learned_quality_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <opencv2/dnn.hpp>
#include <opencv2/dnn/all_layers.hpp>
#include <yaml-cpp/yaml.h>

#include "gads/core/check.h"

#ifndef GADS_MODEL_INSTALL_DIR
#define GADS_MODEL_INSTALL_DIR ""
#endif
#ifndef GADS_MODEL_SOURCE_DIR
#define GADS_MODEL_SOURCE_DIR ""
#endif

namespace gads {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "gads-learned-quality-model/1";
constexpr const char* kShippedModel = "gads-fcq.onnx";

/// One worker's network and analytic scratch.
class LearnedScratch final : public QualityScratch {
 public:
  cv::dnn::Net net;
  std::unique_ptr<QualityScratch> analytic;
  std::vector<float> median_buffer;
  std::vector<float> features;  // one cell's head input
  cv::Mat blob;
};

std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  GADS_THROW_UNLESS(in.good(), "model file " << path << ": cannot be opened");
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A required scalar of the sidecar: throws naming the file and the key.
template <class T>
T Required(const YAML::Node& node, const char* key, const std::string& path, const char* section) {
  const YAML::Node v = node[key];
  GADS_THROW_UNLESS(v && v.IsScalar(), path << ": " << section << key << " missing (a "
                                            << kFormat << " sidecar needs it)");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    GADS_THROW(path << ": " << section << key << " = '" << v.Scalar() << "' is not a number");
  }
}

// Path `file` of the sidecar, relative to the sidecar's folder.
std::string BesideSidecar(const std::string& yaml_path, const std::string& file) {
  if (file.empty()) return "";
  const fs::path p(file);
  return p.is_absolute() ? file : (fs::path(yaml_path).parent_path() / p).string();
}

// Whether any of q[0..n) (qualities: >= 0, finite) is > 0: an OR of the bit
// patterns without their sign bits, which the compiler vectorises.
bool AnyPositive(const float* q, std::size_t n) {
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t b;
    std::memcpy(&b, q + i, sizeof b);
    bits |= b & 0x7fffffffu;
  }
  return bits != 0;
}

LearnedScratch* CheckScratch(QualityScratch* scratch) {
  auto* s = dynamic_cast<LearnedScratch*>(scratch);
  GADS_THROW_UNLESS(s != nullptr,
                    "LearnedQualityModel: the scratch must come from its MakeScratch()");
  return s;
}

}  // namespace

float LearnedReferenceDepth(const cv::Mat& depth, int rows, int cols,
                            std::vector<float>* buffer) {
  GADS_THROW_UNLESS(depth.type() == CV_32FC1 && rows <= depth.rows && cols <= depth.cols &&
                        rows > 0 && cols > 0,
                    "LearnedReferenceDepth: depth " << depth.cols << "x" << depth.rows
                                                    << " must be CV_32FC1 and cover " << cols
                                                    << "x" << rows);
  buffer->clear();
  for (int v = 0; v < rows; ++v) {
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      if (d[u] > 0.0f && std::isfinite(d[u])) buffer->push_back(d[u]);
    }
  }
  if (buffer->empty()) return 0.0f;
  const auto mid = buffer->begin() + static_cast<std::ptrdiff_t>((buffer->size() - 1) / 2);
  std::nth_element(buffer->begin(), mid, buffer->end());
  return *mid;
}

void NormaliseLearnedWindow(const cv::Mat& depth, const cv::Rect& window, float ref,
                            const LearnedInputNormalisation& normalisation, cv::Mat* blob) {
  GADS_THROW_UNLESS(depth.type() == CV_32FC1 && window.width > 0 && window.height > 0 &&
                        (window & cv::Rect(0, 0, depth.cols, depth.rows)) == window,
                    "NormaliseLearnedWindow: depth " << depth.cols << "x" << depth.rows
                                                     << " must be CV_32FC1 and cover the window "
                                                     << window);
  const float clip = static_cast<float>(normalisation.clip);
  const float inv_scale = static_cast<float>(1.0 / normalisation.scale);
  const int rows = window.height, cols = window.width;
  const int shape[] = {1, 1, rows, cols};
  if (blob->dims != 4 || blob->size[2] != rows || blob->size[3] != cols || blob->type() != CV_32F)
    blob->create(4, shape, CV_32F);
  float* out = blob->ptr<float>();
  for (int v = 0; v < rows; ++v) {
    const float* d = depth.ptr<float>(window.y + v) + window.x;
    for (int u = 0; u < cols; ++u) {
      const float x = d[u];
      out[v * cols + u] = x > 0.0f && std::isfinite(x)
                              ? std::clamp((x - ref) * inv_scale, -clip, clip)
                              : clip;
    }
  }
}

void NormaliseLearnedInput(const cv::Mat& depth, int rows, int cols,
                           const LearnedInputNormalisation& normalisation,
                           std::vector<float>* buffer, cv::Mat* blob) {
  const float ref = LearnedReferenceDepth(depth, rows, cols, buffer);
  NormaliseLearnedWindow(depth, cv::Rect(0, 0, cols, rows), ref, normalisation, blob);
}

float LearnedCalibration::Apply(float q) const {
  if (network.empty()) return q;
  if (q <= network.front()) return analytic.front();
  if (q >= network.back()) return analytic.back();
  const auto hi = std::upper_bound(network.begin(), network.end(), q);
  const std::size_t i = static_cast<std::size_t>(hi - network.begin());  // 1 .. n-1
  const float t = (q - network[i - 1]) / (network[i] - network[i - 1]);
  return analytic[i - 1] + t * (analytic[i] - analytic[i - 1]);
}

namespace {

// kReplace and kMean from the network's sigmoid output `s`.
float CalibratedOrMean(const LearnedModelInfo& info, float analytic, float s) {
  const float network = info.calibration.Apply(std::clamp(s, 0.0f, 1.0f));
  return info.combine == LearnedCombine::kMean
             ? (1.0f - info.mean_weight) * analytic + info.mean_weight * network
             : network;
}

}  // namespace

float CombineLearnedQuality(const LearnedModelInfo& info, float analytic, float z) {
  if (info.combine != LearnedCombine::kResidual)
    return CalibratedOrMean(info, analytic, 1.0f / (1.0f + std::exp(-z)));
  const float qa = std::clamp(analytic, 1e-4f, 1.0f - 1e-4f);
  return 1.0f / (1.0f + std::exp(-(std::log(qa) - std::log1p(-qa) + z)));
}

namespace {

// The quality of a feasible bin from the whole network's output `s` =
// sigmoid(z) (the path without the sparse head).
float CombineSigmoidOutput(const LearnedModelInfo& info, float analytic, float s) {
  if (info.combine != LearnedCombine::kResidual) return CalibratedOrMean(info, analytic, s);
  const float sc = std::clamp(s, 1e-7f, 1.0f - 1e-7f);
  return CombineLearnedQuality(info, analytic, std::log(sc) - std::log1p(-sc));
}

// The knots of calibration.`key`: a sequence of numbers in [0, 1].
std::vector<float> CalibrationKnots(const YAML::Node& node, const char* key,
                                    const std::string& path) {
  const YAML::Node seq = node[key];
  GADS_THROW_UNLESS(seq && seq.IsSequence(),
                    path << ": calibration." << key << " missing (a list of knots)");
  std::vector<float> knots;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    double v = -1;
    try {
      v = seq[i].as<double>();
    } catch (const YAML::Exception&) {
      GADS_THROW(path << ": calibration." << key << "[" << i << "] is not a number");
    }
    GADS_THROW_UNLESS(v >= 0.0 && v <= 1.0, path << ": calibration." << key << "[" << i
                                                 << "] = " << v << ": must be in [0, 1]");
    knots.push_back(static_cast<float>(v));
  }
  return knots;
}

LearnedCalibration ReadCalibration(const YAML::Node& node, const std::string& path) {
  LearnedCalibration c;
  c.network = CalibrationKnots(node, "network", path);
  c.analytic = CalibrationKnots(node, "analytic", path);
  GADS_THROW_UNLESS(c.network.size() == c.analytic.size() && c.network.size() >= 2,
                    path << ": calibration.network has " << c.network.size()
                         << " knots and calibration.analytic " << c.analytic.size()
                         << ": must be equal and >= 2");
  for (std::size_t i = 1; i < c.network.size(); ++i) {
    GADS_THROW_UNLESS(c.network[i] > c.network[i - 1],
                      path << ": calibration.network[" << i << "] = " << c.network[i]
                           << ": must be > calibration.network[" << i - 1
                           << "] = " << c.network[i - 1] << " (strictly increasing)");
    GADS_THROW_UNLESS(c.analytic[i] >= c.analytic[i - 1],
                      path << ": calibration.analytic[" << i << "] = " << c.analytic[i]
                           << ": must be >= calibration.analytic[" << i - 1
                           << "] = " << c.analytic[i - 1] << " (non-decreasing)");
  }
  GADS_THROW_UNLESS(c.analytic.front() > 0.0f,
                    path << ": calibration.analytic[0] = " << c.analytic.front()
                         << ": must be > 0 (a feasible bin must keep a non-zero quality)");
  return c;
}

}  // namespace

LearnedModelInfo ReadLearnedModelInfo(const std::string& onnx_path) {
  LearnedModelInfo info;
  info.onnx_path = onnx_path;
  info.yaml_path = fs::path(onnx_path).replace_extension(".yaml").string();
  GADS_THROW_UNLESS(fs::is_regular_file(onnx_path),
                    "model file " << onnx_path << ": no such file (planner.model_file)");
  GADS_THROW_UNLESS(fs::is_regular_file(info.yaml_path),
                    "model file " << onnx_path << ": its sidecar " << info.yaml_path
                                  << " is missing (layout and input normalisation live there)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(info.yaml_path);
  } catch (const YAML::Exception& e) {
    GADS_THROW(info.yaml_path << ": not YAML: " << e.what());
  }
  const std::string& path = info.yaml_path;
  GADS_THROW_UNLESS(root.IsMap() && root["format"] && root["format"].IsScalar() &&
                        root["format"].Scalar() == kFormat,
                    path << ": format must be '" << kFormat << "'");
  const YAML::Node layout = root["layout"];
  GADS_THROW_UNLESS(layout && layout.IsMap(), path << ": layout: missing");
  info.layout.num_angles = Required<int>(layout, "num_angles", path, "layout.");
  info.layout.num_depths = Required<int>(layout, "num_depths", path, "layout.");
  info.layout.stride = Required<int>(layout, "stride", path, "layout.");
  std::string error;
  GADS_THROW_UNLESS(info.layout.IsValid(&error), path << ": layout." << error);
  const YAML::Node input = root["input"];
  GADS_THROW_UNLESS(input && input.IsMap(), path << ": input: missing");
  info.input.scale = Required<double>(input, "scale", path, "input.");
  info.input.clip = Required<double>(input, "clip", path, "input.");
  GADS_THROW_UNLESS(info.input.scale > 0 && std::isfinite(info.input.scale),
                    path << ": input.scale = " << info.input.scale << ": must be > 0 [m]");
  GADS_THROW_UNLESS(info.input.clip > 0 && std::isfinite(info.input.clip),
                    path << ": input.clip = " << info.input.clip << ": must be > 0");
  if (const YAML::Node net = root["network"]; net && net.IsMap() && net["receptive_field"]) {
    info.receptive_field = Required<int>(net, "receptive_field", path, "network.");
    GADS_THROW_UNLESS(info.receptive_field >= 1,
                      path << ": network.receptive_field = " << info.receptive_field
                           << ": must be >= 1 [px]");
  }
  if (const YAML::Node net = root["network"]; net && net.IsMap() && net["combine"]) {
    const std::string combine = net["combine"].IsScalar() ? net["combine"].Scalar() : "";
    GADS_THROW_UNLESS(combine == "replace" || combine == "residual" || combine == "mean",
                      path << ": network.combine = '" << combine
                           << "': must be 'replace', 'residual' or 'mean'");
    info.combine = combine == "residual" ? LearnedCombine::kResidual
                   : combine == "mean"   ? LearnedCombine::kMean
                                         : LearnedCombine::kReplace;
    if (info.combine == LearnedCombine::kMean) {
      const double w = Required<double>(net, "mean_weight", path, "network.");
      GADS_THROW_UNLESS(w > 0.0 && w <= 1.0, path << ": network.mean_weight = " << w
                                                  << ": must be in (0, 1] with combine 'mean'");
      info.mean_weight = static_cast<float>(w);
    }
  }
  if (const YAML::Node cal = root["calibration"]; cal && !cal.IsNull()) {
    GADS_THROW_UNLESS(info.combine != LearnedCombine::kResidual,
                      path << ": calibration: must be null with network.combine 'residual' "
                              "(a correction of the analytic model is on its scale)");
    GADS_THROW_UNLESS(cal.IsMap(), path << ": calibration: must be a map with network and "
                                           "analytic knots (or null)");
    info.calibration = ReadCalibration(cal, path);
  }
  if (const YAML::Node ref = root["reference"]; ref && ref.IsMap()) {
    if (ref["input"]) info.reference_input = BesideSidecar(path, ref["input"].as<std::string>());
    if (ref["output"]) info.reference_output = BesideSidecar(path, ref["output"].as<std::string>());
  }
  return info;
}

std::string ResolveModelFile(const std::string& model_file) {
  if (!model_file.empty()) return model_file;
  for (const char* dir : {GADS_MODEL_INSTALL_DIR, GADS_MODEL_SOURCE_DIR}) {
    if (*dir == '\0') continue;
    const fs::path p = fs::path(dir) / kShippedModel;
    if (fs::is_regular_file(p)) return p.string();
  }
  GADS_THROW("planner.model_file is empty and the shipped model " << kShippedModel
             << " is in neither " << GADS_MODEL_INSTALL_DIR << " nor " << GADS_MODEL_SOURCE_DIR
             << ": name a model file");
}

LearnedQualityModel::LearnedQualityModel(const std::string& onnx_path,
                                         const GripperConfig& gripper,
                                         const AnalyticModelConfig& config)
    : info_(ReadLearnedModelInfo(onnx_path)), onnx_bytes_(ReadBytes(onnx_path)),
      analytic_(gripper, config) {
  const QualityLayout& want = config.layout;
  GADS_THROW_UNLESS(info_.layout.num_angles == want.num_angles &&
                        info_.layout.num_depths == want.num_depths &&
                        info_.layout.stride == want.stride,
                    info_.yaml_path << ": the network was trained for layout (num_angles "
                                    << info_.layout.num_angles << ", num_depths "
                                    << info_.layout.num_depths << ", stride "
                                    << info_.layout.stride << "); planner.model.layout is ("
                                    << want.num_angles << ", " << want.num_depths << ", "
                                    << want.stride << ")");
  // Parse once here so that a malformed file is an error at start-up, not in
  // the first worker's first view.
  MakeScratch();
  FindSparseHead();
}

void LearnedQualityModel::FindSparseHead() {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(onnx_bytes_.data(), onnx_bytes_.size());
  const std::vector<cv::String> names = net.getLayerNames();
  if (names.empty()) return;
  // The single input of layer `id`, or -1.
  const auto input_of = [&](int id) {
    const std::vector<cv::Ptr<cv::dnn::Layer>> in = net.getLayerInputs(id);
    return in.size() == 1 ? net.getLayerId(in[0]->name) : -1;
  };
  int id = net.getLayerId(names.back());
  while (id > 0 && net.getLayer(id)->type == "Identity") id = input_of(id);
  if (id <= 0 || net.getLayer(id)->type != "Sigmoid") return;
  id = input_of(id);
  if (id <= 0) return;
  const cv::Ptr<cv::dnn::Layer> layer = net.getLayer(id);
  const auto* conv = dynamic_cast<const cv::dnn::BaseConvolutionLayer*>(layer.get());
  const int channels = info_.layout.num_angles * info_.layout.num_depths;
  if (conv == nullptr || layer->type != "Convolution" || layer->blobs.empty()) return;
  const cv::Mat& w = layer->blobs[0];
  const auto ones = [](const std::vector<size_t>& v) {
    return std::all_of(v.begin(), v.end(), [](size_t x) { return x == 1; });
  };
  const auto zeros = [](const std::vector<size_t>& v) {
    return std::all_of(v.begin(), v.end(), [](size_t x) { return x == 0; });
  };
  if (w.dims != 4 || w.size[0] != channels || w.size[2] != 1 || w.size[3] != 1 ||
      w.type() != CV_32F || !ones(conv->strides) || !ones(conv->dilations) ||
      !zeros(conv->pads_begin) || !zeros(conv->pads_end))
    return;
  const int features_id = input_of(id);
  if (features_id <= 0) return;
  SparseHead head;
  head.features_layer = net.getLayer(features_id)->name;
  head.num_features = w.size[1];
  const cv::Mat wc = w.isContinuous() ? w : w.clone();
  head.weights.assign(wc.ptr<float>(), wc.ptr<float>() + w.total());
  head.bias.assign(channels, 0.0f);
  if (layer->blobs.size() > 1 && layer->blobs[1].total() == static_cast<std::size_t>(channels) &&
      layer->blobs[1].type() == CV_32F) {
    const cv::Mat b = layer->blobs[1].isContinuous() ? layer->blobs[1] : layer->blobs[1].clone();
    std::copy(b.ptr<float>(), b.ptr<float>() + channels, head.bias.begin());
  }
  // Self-check on a random input: the features and the head must give the
  // network's own output (else, e.g. a grouped conv, the whole network runs).
  const int side = 8 * info_.layout.stride;
  const int shape[] = {1, 1, side, side};
  cv::Mat blob(4, shape, CV_32F);
  cv::RNG rng(12345);  // fixed: a load-time check, not a random choice
  rng.fill(blob, cv::RNG::UNIFORM, -2.0, 2.0);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  net.setInput(blob);
  const cv::Mat full = net.forward().clone();
  net.setInput(blob);
  const cv::Mat f = net.forward(head.features_layer);
  if (f.dims != 4 || f.size[1] != head.num_features || full.dims != 4 ||
      full.size[1] != channels || f.size[2] != full.size[2] || f.size[3] != full.size[3])
    return;
  const std::size_t plane = static_cast<std::size_t>(f.size[2]) * f.size[3];
  const float* fp = f.ptr<float>();
  const float* qp = full.ptr<float>();
  for (int ch = 0; ch < channels; ++ch) {
    for (std::size_t p = 0; p < plane; ++p) {
      float z = head.bias[ch];
      for (int i = 0; i < head.num_features; ++i)
        z += head.weights[static_cast<std::size_t>(ch) * head.num_features + i] * fp[i * plane + p];
      if (std::abs(1.0f / (1.0f + std::exp(-z)) - qp[ch * plane + p]) > 1e-5f) return;
    }
  }
  head_ = std::move(head);
}

LearnedQualityModel::~LearnedQualityModel() = default;

std::unique_ptr<QualityScratch> LearnedQualityModel::MakeScratch() const {
  auto s = std::make_unique<LearnedScratch>();
  try {
    s->net = cv::dnn::readNetFromONNX(onnx_bytes_.data(), onnx_bytes_.size());
  } catch (const cv::Exception& e) {
    GADS_THROW("model file " << info_.onnx_path << ": OpenCV DNN cannot read it as ONNX ("
                             << e.err << ")");
  }
  GADS_THROW_UNLESS(!s->net.empty(), "model file " << info_.onnx_path << ": an empty network");
  s->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  s->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  s->analytic = analytic_.MakeScratch();
  return s;
}

cv::Mat LearnedQualityModel::Forward(const cv::Mat& blob, const std::string& layer, int channels,
                                     const char* caller, QualityScratch* scratch) const {
  LearnedScratch* s = CheckScratch(scratch);
  const int stride = info_.layout.stride;
  GADS_THROW_UNLESS(blob.dims == 4 && blob.size[0] == 1 && blob.size[1] == 1 &&
                        blob.size[2] % stride == 0 && blob.size[3] % stride == 0,
                    "LearnedQualityModel::" << caller << ": the input must be 1 x 1 x H x W with "
                                            << "H and W multiples of " << stride);
  cv::Mat out;
  try {
    s->net.setInput(blob);
    out = s->net.forward(layer);
  } catch (const cv::Exception& e) {
    GADS_INVARIANT(false, "model " << info_.onnx_path << ": forward pass failed: " << e.err);
  }
  GADS_INVARIANT(out.dims == 4 && out.size[1] == channels &&
                     out.size[2] == blob.size[2] / stride && out.size[3] == blob.size[3] / stride,
                 "model " << info_.onnx_path << ": " << (layer.empty() ? "output" : layer)
                          << " is not 1 x " << channels << " x H/" << stride << " x W/"
                          << stride);
  return out;
}

cv::Mat LearnedQualityModel::RunNetwork(const cv::Mat& blob, QualityScratch* scratch) const {
  return Forward(blob, "", info_.layout.num_angles * info_.layout.num_depths, "RunNetwork",
                 scratch);
}

cv::Mat LearnedQualityModel::RunFeatures(const cv::Mat& blob, QualityScratch* scratch) const {
  GADS_INVARIANT(has_sparse_head(), "LearnedQualityModel::RunFeatures: no sparse head");
  return Forward(blob, head_.features_layer, head_.num_features, "RunFeatures", scratch);
}

cv::Rect LearnedQualityModel::NetworkWindow(const QualityTensor& tensor) const {
  const int rows = tensor.rows, cols = tensor.cols, stride = tensor.stride;
  const std::size_t bins = static_cast<std::size_t>(tensor.num_angles) * tensor.num_depths;
  int r0 = rows, r1 = -1, c0 = cols, c1 = -1;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!AnyPositive(tensor.quality.data() + (static_cast<std::size_t>(r) * cols + c) * bins,
                       bins))
        continue;
      r0 = std::min(r0, r);
      r1 = std::max(r1, r);
      c0 = std::min(c0, c);
      c1 = std::max(c1, c);
    }
  }
  if (r1 < 0) return {};
  if (info_.receptive_field == 0) return {0, 0, cols * stride, rows * stride};
  // Cell j reads rf input pixels centred within its own s pixels
  // [j s, j s + s), so rf / 2 + s - 1 pixels on each side of the cell hold
  // all it reads. Whole cells keep the window on the network's grid (its
  // offset a multiple of the stride), so every layer sees the same samples
  // as on the whole view.
  const int reach = info_.receptive_field / 2 + stride - 1;   // [px]
  const int margin = (reach + stride - 1) / stride;             // [cells], rounded up
  const int x0 = std::max(0, c0 - margin), x1 = std::min(cols, c1 + 1 + margin);
  const int y0 = std::max(0, r0 - margin), y1 = std::min(rows, r1 + 1 + margin);
  return {x0 * stride, y0 * stride, (x1 - x0) * stride, (y1 - y0) * stride};
}

void LearnedQualityModel::Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                                   QualityScratch* scratch, QualityTensor* out,
                                   const cv::Mat* centre_mask) const {
  LearnedScratch* s = CheckScratch(scratch);
  // Geometry (top_depth, opening, depth offsets) and feasibility.
  analytic_.Evaluate(depth, intrinsics, s->analytic.get(), out, centre_mask);
  if (out->rows == 0 || out->cols == 0) return;
  const cv::Rect window = NetworkWindow(*out);
  if (window.empty()) return;  // nothing feasible: the network cannot change it
  const int stride = out->stride;
  const float ref =
      LearnedReferenceDepth(depth, out->rows * stride, out->cols * stride, &s->median_buffer);
  NormaliseLearnedWindow(depth, window, ref, info_.input, &s->blob);
  if (has_sparse_head()) {
    ApplySparseHead(RunFeatures(s->blob, s), window, &s->features, out);
  } else {
    ApplyNetwork(RunNetwork(s->blob, s), window, out);
  }
}

void LearnedQualityModel::ApplyNetwork(const cv::Mat& net_out, const cv::Rect& window,
                                       QualityTensor* out) const {
  const int stride = out->stride, L = out->num_angles, K = out->num_depths;
  const int r0 = window.y / stride, c0 = window.x / stride;
  const int net_rows = window.height / stride, net_cols = window.width / stride;
  const std::size_t plane = static_cast<std::size_t>(net_rows) * net_cols;
  const float* q_net = net_out.ptr<float>();
  for (int r = 0; r < net_rows; ++r) {
    for (int c = 0; c < net_cols; ++c) {
      const std::size_t cell = static_cast<std::size_t>(r0 + r) * out->cols + (c0 + c);
      const std::size_t net_cell = static_cast<std::size_t>(r) * net_cols + c;
      float* q = out->quality.data() + cell * L * K;
      for (int ch = 0; ch < L * K; ++ch) {
        if (q[ch] > 0.0f) q[ch] = CombineSigmoidOutput(info_, q[ch], q_net[ch * plane + net_cell]);
      }
    }
  }
}

void LearnedQualityModel::ApplySparseHead(const cv::Mat& features, const cv::Rect& window,
                                          std::vector<float>* cell_features,
                                          QualityTensor* out) const {
  const int stride = out->stride, channels = out->num_angles * out->num_depths;
  const int F = head_.num_features;
  const int r0 = window.y / stride, c0 = window.x / stride;
  const int net_rows = window.height / stride, net_cols = window.width / stride;
  const std::size_t plane = static_cast<std::size_t>(net_rows) * net_cols;
  const float* fp = features.ptr<float>();
  cell_features->resize(static_cast<std::size_t>(F));
  float* f = cell_features->data();
  for (int r = 0; r < net_rows; ++r) {
    for (int c = 0; c < net_cols; ++c) {
      const std::size_t cell = static_cast<std::size_t>(r0 + r) * out->cols + (c0 + c);
      float* q = out->quality.data() + cell * channels;
      bool gathered = false;
      for (int ch = 0; ch < channels; ++ch) {
        if (q[ch] <= 0.0f) continue;
        if (!gathered) {  // this cell's features, once
          const std::size_t net_cell = static_cast<std::size_t>(r) * net_cols + c;
          for (int i = 0; i < F; ++i) f[i] = fp[i * plane + net_cell];
          gathered = true;
        }
        const float* w = head_.weights.data() + static_cast<std::size_t>(ch) * F;
        float z = head_.bias[ch];
        for (int i = 0; i < F; ++i) z += w[i] * f[i];
        q[ch] = CombineLearnedQuality(info_, q[ch], z);
      }
    }
  }
}

}  // namespace gads
