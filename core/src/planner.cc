#include "gads/core/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "gads/core/check.h"
#include "gads/core/thread_pool.h"
#include "gads/core/validate.h"

namespace gads {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct MethodName {
  Method method;
  const char* name;
};
constexpr MethodName kMethodNames[] = {
    {Method::kGads, "gads"},
    {Method::kCemRandom, "cem-random"},
    {Method::kSmoothedNormals, "smoothed-normals"},
    {Method::kNormalHistogram, "normal-histogram"},
    {Method::kRandom, "random"},
    {Method::kTopDown, "top-down"},
};

// Rotation R_VG of a 4-DoF grasp in a view: z_G along the optical axis, x_G
// the closing axis. The image direction (cos psi, sin psi) [px] is the
// metric direction (cos psi / fx, sin psi / fy) in the camera plane.
Eigen::Matrix3d GraspRotationInView(double psi, const CameraIntrinsics& k) {
  Eigen::Vector3d x(std::cos(psi) / k.fx, std::sin(psi) / k.fy, 0.0);
  x.normalize();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

}  // namespace

const char* ToString(Method method) {
  for (const auto& entry : kMethodNames) {
    if (entry.method == method) return entry.name;
  }
  return "unknown";
}

Method ParseMethod(const std::string& name) {
  for (const auto& entry : kMethodNames) {
    if (name == entry.name) return entry.method;
  }
  std::ostringstream names;
  for (const auto& entry : kMethodNames) names << (&entry == kMethodNames ? "" : ", ") << entry.name;
  GADS_THROW("method '" << name << "' is unknown; expected one of: " << names.str());
}

std::vector<Method> AllMethods() {
  std::vector<Method> methods;
  for (const auto& entry : kMethodNames) methods.push_back(entry.method);
  return methods;
}

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoTable: return "no_table";
    case PlanStatus::kNoObjects: return "no_objects";
    case PlanStatus::kNoGrasp: return "no_grasp";
  }
  return "unknown";
}

bool PlannerConfig::IsValid(std::string* error) const {
  std::ostringstream why;
  std::string sub;
  auto check = [&](const auto& config, const char* name) {
    if (config.IsValid(&sub)) return true;
    why << name << "." << sub;
    return false;
  };
  if (k < 1 || k > 1000000) {
    why << "k = " << k << ": must be in [1, 1000000]";
  } else if (num_workers < 0 || num_workers > 256) {
    why << "num_workers = " << num_workers << ": must be in [0, 256] (0: hardware threads)";
  } else if (top_n < 1 || top_n > 100) {
    why << "top_n = " << top_n << ": must be in [1, 100]";
  } else if (!(min_grasp_separation >= 0 && std::isfinite(min_grasp_separation))) {
    why << "min_grasp_separation = " << min_grasp_separation << ": must be finite and >= 0";
  } else if (!(min_quality >= 0 && min_quality < 1)) {
    why << "min_quality = " << min_quality << ": must be in [0, 1)";
  } else if (!(phi_max > 0 && phi_max <= M_PI / 2)) {
    why << "phi_max = " << phi_max << ": must be in (0, pi/2]";
  } else if (check(scene, "scene") && check(hemisphere, "hemisphere") &&
             check(reprojection, "reprojection") && check(smoothed_normals, "smoothed_normals") &&
             check(normal_histogram, "normal_histogram") && check(gads_cem, "gads_cem") &&
             check(random_cem, "random_cem") && check(gripper, "gripper") && check(model, "model")) {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

/// Per-worker working memory (one per pool thread, used by it alone).
struct WorkerScratch {
  ReprojectionScratch reprojection;
  std::unique_ptr<QualityScratch> quality;
  QualityTensor tensor;
  cv::Mat view;
  cv::Mat object_centres;  // CV_8UC1 grid mask passed to the model
  std::vector<float> top_k;
};

struct Planner::Impl {
  explicit Impl(int workers) : pool(workers) {}
  ThreadPool pool;
  std::vector<WorkerScratch> scratch;
};

/// What evaluating one view produced.
struct ViewScore {
  double quality = 0.0;
  double reprojection_ms = 0.0;
  double quality_ms = 0.0;
};

Planner::Planner(const PlannerConfig& config, std::unique_ptr<QualityModel> model)
    : config_(config), model_(std::move(model)) {
  // One phi_max for every component.
  config_.smoothed_normals.phi_max = config_.phi_max;
  config_.normal_histogram.phi_max = config_.phi_max;
  config_.gads_cem.phi_max = config_.phi_max;
  config_.random_cem.phi_max = config_.phi_max;
  ThrowIfInvalid(config_, "planner");
  if (!model_) model_ = std::make_unique<AnalyticQualityModel>(config_.gripper, config_.model);
  impl_ = std::make_unique<Impl>(config_.num_workers);
  impl_->scratch.resize(impl_->pool.size());
  for (auto& s : impl_->scratch) s.quality = model_->MakeScratch();
}

Planner::~Planner() = default;

int Planner::num_workers() const { return impl_->pool.size(); }

namespace {

// Converts a 4-DoF grasp of a view (camera V at X_TV) into a 6-DoF grasp.
Grasp6 ToGrasp6(const Grasp4& g, const CameraIntrinsics& view_k, const Pose& X_TV,
                const Scene& scene, const ApproachDirection& direction) {
  Pose X_VG = Pose::Identity();
  X_VG.linear() = GraspRotationInView(g.angle, view_k);
  X_VG.translation() = view_k.Backproject(g.u, g.v, g.depth);
  Grasp6 out;
  const Pose X_TG = X_TV * X_VG;
  out.X_CG = scene.X_CT * X_TG;
  out.X_WG = scene.X_WT() * X_TG;
  out.width = g.opening;
  out.quality = g.quality;
  out.direction = direction;
  out.view_pixel = Eigen::Vector2d(g.u, g.v);
  const Eigen::Vector3d p_CG = out.X_CG.translation();
  out.input_pixel = p_CG.z() > 1e-6 ? scene.intrinsics.Project(p_CG)
                                    : Eigen::Vector2d(std::nan(""), std::nan(""));
  out.depth = g.depth;
  out.angle = g.angle;
  return out;
}

// The best distinct grasps of a tensor: best first, grasp points at least
// `separation` apart in the view frame.
std::vector<Grasp4> TopDistinctGrasps(const QualityTensor& tensor, const CameraIntrinsics& k,
                                      int top_n, double separation, double min_quality) {
  std::vector<size_t> candidates;
  for (size_t i = 0; i < tensor.size(); ++i) {
    if (tensor.quality[i] > min_quality) candidates.push_back(i);
  }
  // Best first, ties by index: a total order, so partial sorting in chunks
  // gives exactly the order of a full sort.
  const auto better = [&](size_t a, size_t b) {
    return tensor.quality[a] > tensor.quality[b] || (tensor.quality[a] == tensor.quality[b] && a < b);
  };
  std::vector<Grasp4> picked;
  std::vector<Eigen::Vector3d> points;
  constexpr size_t kChunk = 2048;  // the greedy pick rarely looks further
  for (size_t begin = 0; begin < candidates.size() && static_cast<int>(picked.size()) < top_n;
       begin += kChunk) {
    const size_t end = std::min(candidates.size(), begin + kChunk);
    std::partial_sort(candidates.begin() + begin, candidates.begin() + end, candidates.end(), better);
    for (size_t c = begin; c < end; ++c) {
      const Grasp4 g = DecodeGrasp(tensor, candidates[c]);
      const Eigen::Vector3d p = k.Backproject(g.u, g.v, g.depth);
      bool distinct = true;
      for (const auto& q : points) {
        if ((p - q).norm() < separation) {
          distinct = false;
          break;
        }
      }
      if (!distinct) continue;
      picked.push_back(g);
      points.push_back(p);
      if (static_cast<int>(picked.size()) >= top_n) break;
    }
  }
  return picked;
}

// Marks the grasp centres that see an object point of the scene (a surface
// higher than object_margin above the table, inside the workspace box, below
// max_object_height): grasps go to objects, not to the table, the robot
// itself or clutter outside the workspace. The model scores only these.
void ObjectCentreMask(const cv::Mat& view, const CameraIntrinsics& k, const Pose& X_TV,
                      const TableConfig& table, int stride, cv::Mat* mask) {
  const int rows = view.rows / stride, cols = view.cols / stride;
  mask->create(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    uchar* out = mask->ptr<uchar>(r);
    for (int c = 0; c < cols; ++c) {
      const int u = c * stride + stride / 2;
      const int v = r * stride + stride / 2;
      bool object = false;
      const float z = view.at<float>(v, u);
      if (z > 0) {
        const Eigen::Vector3d p_T = X_TV * k.Backproject(u, v, z);
        object = p_T.z() > table.object_margin && p_T.z() < table.max_object_height;
        if (object && table.workspace) {
          object = (p_T.array() >= table.workspace->min_T.array()).all() &&
                   (p_T.array() <= table.workspace->max_T.array()).all();
        }
      }
      out[c] = object ? 255 : 0;
    }
  }
}

// A result with the method, k and seed of `options` over the config.
PlanResult NewResult(const PlannerConfig& config, const PlanOptions& options) {
  PlanResult result;
  result.method = options.method.value_or(config.method);
  result.k = options.k.value_or(config.k);
  result.seed = options.seed.value_or(config.seed);
  GADS_THROW_UNLESS(result.k >= 1 && result.k <= 1000000, "k = " << result.k << ": must be in [1, 1000000]");
  return result;
}

// Sets the status from the grasps found: ok with the best one, or no_grasp.
void SetGraspStatus(double min_quality, const std::string& stage, PlanResult* result) {
  if (!result->grasps.empty() && result->grasps.front().quality >= min_quality) {
    result->status = PlanStatus::kOk;
    result->grasp = result->grasps.front();
    result->message = "ok";
    return;
  }
  result->status = PlanStatus::kNoGrasp;
  std::ostringstream why;
  why << stage << "best grasp quality " << (result->grasps.empty() ? 0.0 : result->grasps.front().quality)
      << " is below min_quality " << min_quality;
  result->message = why.str();
}

cv::Mat MaxQualityMap(const QualityTensor& t) {
  cv::Mat map(t.rows, t.cols, CV_32FC1, cv::Scalar(0));
  const size_t per_centre = static_cast<size_t>(t.num_angles) * t.num_depths;
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const float* q = t.quality.data() + (static_cast<size_t>(r) * t.cols + c) * per_centre;
      map.at<float>(r, c) = *std::max_element(q, q + per_centre);
    }
  }
  return map;
}

}  // namespace

double Planner::EvaluateDirection(const Scene& scene, const ApproachDirection& v, int k) const {
  GADS_THROW_UNLESS(scene.status == SceneStatus::kOk, "EvaluateDirection needs a scene with objects");
  const Reprojector reprojector(scene, config_.reprojection);
  const Hemisphere hemisphere(scene.X_TC(), config_.hemisphere);
  double quality = 0.0;
  impl_->pool.ParallelFor(1, [&](int, int worker) {
    WorkerScratch& s = impl_->scratch[worker];
    const Pose X_TV = hemisphere.CameraPose(v);
    reprojector.Render(X_TV, &s.reprojection, &s.view);
    ObjectCentreMask(s.view, reprojector.intrinsics(), X_TV, config_.scene.table, model_->layout().stride, &s.object_centres);
    model_->Evaluate(s.view, reprojector.intrinsics(), s.quality.get(), &s.tensor, &s.object_centres);
    quality = TopKMean(s.tensor, k, &s.top_k);
  });
  return quality;
}

PlanResult Planner::Plan(const DepthImage& image, const Pose* X_WC,
                         const PlanOptions& options) const {
  const auto start = Clock::now();
  PlanResult result = NewResult(config_, options);
  std::mt19937_64 rng(result.seed);

  const auto scene_start = Clock::now();
  const Scene scene = AnalyzeScene(image, X_WC, config_.scene);
  result.timing_ms.scene = MillisecondsSince(scene_start);
  result.X_WT = scene.X_WT();
  result.X_WC = scene.X_WC;
  if (scene.status != SceneStatus::kOk) {
    result.status = scene.status == SceneStatus::kNoTable ? PlanStatus::kNoTable : PlanStatus::kNoObjects;
    result.message = scene.message;
    result.timing_ms.total = MillisecondsSince(start);
    return result;
  }
  const Hemisphere hemisphere(scene.X_TC(), config_.hemisphere);
  const Reprojector reprojector(scene, config_.reprojection);
  const CameraIntrinsics& view_k = reprojector.intrinsics();

  // Scores a batch of camera poses (in T) on the pool; deterministic: each
  // result lands at its own index whatever worker computed it.
  auto score_poses = [&](const std::vector<Pose>& poses) {
    std::vector<ViewScore> scores(poses.size());
    impl_->pool.ParallelFor(static_cast<int>(poses.size()), [&](int task, int worker) {
      WorkerScratch& s = impl_->scratch[worker];
      const auto t0 = Clock::now();
      reprojector.Render(poses[task], &s.reprojection, &s.view);
      const auto t1 = Clock::now();
      ObjectCentreMask(s.view, view_k, poses[task], config_.scene.table, model_->layout().stride, &s.object_centres);
      model_->Evaluate(s.view, view_k, s.quality.get(), &s.tensor, &s.object_centres);
      scores[task].quality = TopKMean(s.tensor, result.k, &s.top_k);
      scores[task].reprojection_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      scores[task].quality_ms = MillisecondsSince(t1);
    });
    for (const auto& s : scores) {
      result.timing_ms.reprojection += s.reprojection_ms;
      result.timing_ms.quality += s.quality_ms;
    }
    return scores;
  };
  auto score_directions = [&](const std::vector<ApproachDirection>& directions,
                              std::vector<double>* qualities) {
    std::vector<Pose> poses;
    for (const auto& v : directions) poses.push_back(hemisphere.CameraPose(v));
    const auto scores = score_poses(poses);
    qualities->resize(directions.size());
    for (size_t i = 0; i < scores.size(); ++i) (*qualities)[i] = scores[i].quality;
  };

  const auto selection_start = Clock::now();
  std::vector<ApproachDirection> seeds;
  auto pad_uniform = [&](size_t count) {
    while (seeds.size() < count) seeds.push_back(SampleUniformDirection(config_.phi_max, &rng));
  };
  const std::uint64_t seed_stream = rng();  // seeds of Algorithm 2
  switch (result.method) {
    case Method::kGads:
    case Method::kSmoothedNormals: {
      SmoothedNormalsConfig c = config_.smoothed_normals;
      if (result.method == Method::kGads) c.m = config_.gads_cem.m;
      for (const auto& s : SampleSmoothedNormals(scene, c, seed_stream)) seeds.push_back(s.direction);
      // Too few normals within phi_max: fill up with uniform directions.
      pad_uniform(static_cast<size_t>(c.m));
      break;
    }
    case Method::kNormalHistogram:
      for (const auto& s : NormalHistogramSeeds(scene, config_.normal_histogram)) seeds.push_back(s.direction);
      if (seeds.empty()) seeds.push_back(ApproachDirection{});
      break;
    case Method::kCemRandom:
      pad_uniform(static_cast<size_t>(config_.random_cem.m));
      break;
    case Method::kRandom:
      pad_uniform(1);
      break;
    case Method::kTopDown:
      break;
  }
  result.timing_ms.seeds = MillisecondsSince(selection_start);

  Pose X_TV_best = scene.X_TC();
  if (result.method == Method::kTopDown) {
    // 4-DoF baseline: the input view itself (resampled to the view size).
    const Eigen::Vector3d toward_camera_T = -scene.X_TC().linear().col(2);
    result.direction = UnitVectorToDirection(toward_camera_T);
    const auto scores = score_poses({X_TV_best});
    result.direction_quality = scores[0].quality;
    result.directions.push_back({result.direction, scores[0].quality, 0});
  } else {
    std::vector<ScoredDirection> scored;
    if (result.method == Method::kGads || result.method == Method::kCemRandom) {
      const CemConfig& cem = result.method == Method::kGads ? config_.gads_cem : config_.random_cem;
      scored = RunCrossEntropy(seeds, cem, score_directions, &rng);
    } else {
      std::vector<double> qualities;
      score_directions(seeds, &qualities);
      for (size_t i = 0; i < seeds.size(); ++i) scored.push_back({seeds[i], qualities[i], 0});
    }
    size_t best = 0;
    for (size_t i = 0; i < scored.size(); ++i) {
      result.directions.push_back({scored[i].direction, scored[i].quality, scored[i].iteration});
      if (scored[i].quality > scored[best].quality) best = i;
    }
    result.direction = scored[best].direction;
    result.direction_quality = scored[best].quality;
    X_TV_best = hemisphere.CameraPose(result.direction);
  }
  result.timing_ms.selection = MillisecondsSince(selection_start);
  result.X_WV = scene.X_WT() * X_TV_best;

  // The chosen view again, for its grasps (cheaper than keeping every tensor).
  std::vector<Grasp4> grasps;
  impl_->pool.ParallelFor(1, [&](int, int worker) {
    WorkerScratch& s = impl_->scratch[worker];
    reprojector.Render(X_TV_best, &s.reprojection, &s.view);
    ObjectCentreMask(s.view, view_k, X_TV_best, config_.scene.table, model_->layout().stride, &s.object_centres);
    model_->Evaluate(s.view, view_k, s.quality.get(), &s.tensor, &s.object_centres);
    grasps = TopDistinctGrasps(s.tensor, view_k, config_.top_n, config_.min_grasp_separation, 0.0);
    result.view_depth = s.view.clone();
    result.view_quality = MaxQualityMap(s.tensor);
  });
  result.view_intrinsics = view_k;
  for (const auto& g : grasps) {
    result.grasps.push_back(ToGrasp6(g, view_k, X_TV_best, scene, result.direction));
  }
  SetGraspStatus(config_.min_quality, "", &result);
  result.timing_ms.total = MillisecondsSince(start);
  return result;
}

PlanResult Planner::PlanSecondSight(const DepthImage& image, const Pose& X_WV,
                                    const ApproachDirection& direction,
                                    const PlanOptions& options) const {
  const auto start = Clock::now();
  PlanResult result = NewResult(config_, options);
  result.direction = direction;
  result.X_WV = X_WV;

  const auto scene_start = Clock::now();
  const Scene scene = AnalyzeScene(image, &X_WV, config_.scene);
  result.timing_ms.scene = MillisecondsSince(scene_start);
  result.X_WT = scene.X_WT();
  result.X_WC = X_WV;
  if (scene.status != SceneStatus::kOk) {
    result.status = scene.status == SceneStatus::kNoTable ? PlanStatus::kNoTable : PlanStatus::kNoObjects;
    result.message = "second sight: " + scene.message;
    result.timing_ms.total = MillisecondsSince(start);
    return result;
  }
  // The real view itself, resampled to the virtual-view size (same scale the
  // quality model saw during selection), holes filled as for virtual views.
  const Reprojector reprojector(scene, config_.reprojection);
  const CameraIntrinsics& view_k = reprojector.intrinsics();
  const Pose X_TV = scene.X_TC();
  std::vector<Grasp4> grasps;
  impl_->pool.ParallelFor(1, [&](int, int worker) {
    WorkerScratch& s = impl_->scratch[worker];
    const auto t0 = Clock::now();
    reprojector.Render(X_TV, &s.reprojection, &s.view);
    const auto t1 = Clock::now();
    ObjectCentreMask(s.view, view_k, X_TV, config_.scene.table, model_->layout().stride, &s.object_centres);
    model_->Evaluate(s.view, view_k, s.quality.get(), &s.tensor, &s.object_centres);
    result.direction_quality = TopKMean(s.tensor, result.k, &s.top_k);
    grasps = TopDistinctGrasps(s.tensor, view_k, config_.top_n, config_.min_grasp_separation, 0.0);
    result.timing_ms.reprojection = std::chrono::duration<double, std::milli>(t1 - t0).count();
    result.timing_ms.quality = MillisecondsSince(t1);
    result.view_depth = s.view.clone();
    result.view_quality = MaxQualityMap(s.tensor);
  });
  result.view_intrinsics = view_k;
  result.directions.push_back({direction, result.direction_quality, 0});
  for (const auto& g : grasps) result.grasps.push_back(ToGrasp6(g, view_k, X_TV, scene, direction));
  SetGraspStatus(config_.min_quality, "second sight: ", &result);
  result.timing_ms.total = MillisecondsSince(start);
  return result;
}

}  // namespace gads
