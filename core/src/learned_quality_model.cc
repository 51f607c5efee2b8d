#include "gads/core/learned_quality_model.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <opencv2/dnn.hpp>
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

LearnedScratch* CheckScratch(QualityScratch* scratch) {
  auto* s = dynamic_cast<LearnedScratch*>(scratch);
  GADS_THROW_UNLESS(s != nullptr,
                    "LearnedQualityModel: the scratch must come from its MakeScratch()");
  return s;
}

}  // namespace

void NormaliseLearnedInput(const cv::Mat& depth, int rows, int cols,
                           const LearnedInputNormalisation& normalisation,
                           std::vector<float>* buffer, cv::Mat* blob) {
  GADS_THROW_UNLESS(depth.type() == CV_32FC1 && rows <= depth.rows && cols <= depth.cols &&
                        rows > 0 && cols > 0,
                    "NormaliseLearnedInput: depth " << depth.cols << "x" << depth.rows
                                                    << " must be CV_32FC1 and cover " << cols
                                                    << "x" << rows);
  buffer->clear();
  for (int v = 0; v < rows; ++v) {
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      if (d[u] > 0.0f && std::isfinite(d[u])) buffer->push_back(d[u]);
    }
  }
  const float clip = static_cast<float>(normalisation.clip);
  const float inv_scale = static_cast<float>(1.0 / normalisation.scale);
  float ref = 0.0f;
  if (!buffer->empty()) {
    const auto mid = buffer->begin() + static_cast<std::ptrdiff_t>((buffer->size() - 1) / 2);
    std::nth_element(buffer->begin(), mid, buffer->end());
    ref = *mid;
  }
  const int shape[] = {1, 1, rows, cols};
  if (blob->dims != 4 || blob->size[2] != rows || blob->size[3] != cols || blob->type() != CV_32F)
    blob->create(4, shape, CV_32F);
  float* out = blob->ptr<float>();
  for (int v = 0; v < rows; ++v) {
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      const float x = d[u];
      out[v * cols + u] = x > 0.0f && std::isfinite(x)
                              ? std::clamp((x - ref) * inv_scale, -clip, clip)
                              : clip;
    }
  }
}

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

cv::Mat LearnedQualityModel::RunNetwork(const cv::Mat& blob, QualityScratch* scratch) const {
  LearnedScratch* s = CheckScratch(scratch);
  const int stride = info_.layout.stride;
  GADS_THROW_UNLESS(blob.dims == 4 && blob.size[0] == 1 && blob.size[1] == 1 &&
                        blob.size[2] % stride == 0 && blob.size[3] % stride == 0,
                    "LearnedQualityModel::RunNetwork: the input must be 1 x 1 x H x W with H "
                    "and W multiples of " << stride);
  cv::Mat out;
  try {
    s->net.setInput(blob);
    out = s->net.forward();
  } catch (const cv::Exception& e) {
    GADS_INVARIANT(false, "model " << info_.onnx_path << ": forward pass failed: " << e.err);
  }
  const int channels = info_.layout.num_angles * info_.layout.num_depths;
  GADS_INVARIANT(out.dims == 4 && out.size[1] == channels &&
                     out.size[2] == blob.size[2] / stride && out.size[3] == blob.size[3] / stride,
                 "model " << info_.onnx_path << ": output is not 1 x " << channels << " x H/"
                          << stride << " x W/" << stride);
  return out;
}

void LearnedQualityModel::Evaluate(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                                   QualityScratch* scratch, QualityTensor* out,
                                   const cv::Mat* centre_mask) const {
  LearnedScratch* s = CheckScratch(scratch);
  // Geometry (top_depth, opening, depth offsets) and feasibility.
  analytic_.Evaluate(depth, intrinsics, s->analytic.get(), out, centre_mask);
  const int rows = out->rows, cols = out->cols;
  if (rows == 0 || cols == 0) return;
  bool any = false;
  for (const float q : out->quality) {
    if (q > 0.0f) {
      any = true;
      break;
    }
  }
  if (!any) return;  // nothing feasible: the network cannot change it
  const int stride = out->stride;
  NormaliseLearnedInput(depth, rows * stride, cols * stride, info_.input, &s->median_buffer,
                        &s->blob);
  const cv::Mat net_out = RunNetwork(s->blob, s);
  const int L = out->num_angles, K = out->num_depths;
  const std::size_t plane = static_cast<std::size_t>(rows) * cols;
  const float* q_net = net_out.ptr<float>();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t cell = static_cast<std::size_t>(r) * cols + c;
      float* q = out->quality.data() + cell * L * K;
      for (int a = 0; a < L; ++a) {
        for (int k = 0; k < K; ++k, ++q) {
          if (*q > 0.0f) *q = std::clamp(q_net[(a * K + k) * plane + cell], 0.0f, 1.0f);
        }
      }
    }
  }
}

}  // namespace gads
