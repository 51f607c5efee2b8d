#include "gads/sim/datagen.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gads/core/check.h"
#include "gads/core/depth_image.h"
#include "gads/core/depth_io.h"
#include "gads/core/validate.h"
#include "gads/sim/attempt.h"
#include "gads/sim/renderer.h"
#include "gads/sim/sim_yaml.h"
#include "gads/sim/world.h"
#include "jobs.h"

namespace gads::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One scene of one condition.
struct DataUnit {
  Clutter clutter = Clutter::kLight;
  int scene = 0;
  std::string name() const {
    std::ostringstream s;
    s << ToString(clutter) << "-" << std::setw(3) << std::setfill('0') << scene;
    return s.str();
  }
};

/// A viewpoint to look from: where the camera goes and the direction it stands for.
struct Viewpoint {
  Pose X_WV = Pose::Identity();
  ApproachDirection direction;
};

/// A grasp to execute, with its cell of the view's tensor.
struct CandidateGrasp {
  GraspCommand command;
  int row = 0, col = 0, angle_bin = 0, depth_bin = 0;
  double analytic_quality = 0.0;
  const char* source = "random";
};

/// One labelled grasp (a row of labels.csv).
struct Label {
  int view = 0;
  CandidateGrasp grasp;
  std::string outcome;
  bool blocked = false;
  std::string target;
};

/// What a unit produced.
struct UnitData {
  std::vector<cv::Mat> views;            // CV_32FC1, all the same size
  std::vector<std::vector<std::uint8_t>> analytic;  // per view: rows*cols*L*K
  int rows = 0, cols = 0, L = 0, K = 0;
  std::vector<Label> labels;
  int views_without_grasp = 0;
};

std::vector<DataUnit> ShardUnits(const DatagenOptions& options) {
  std::vector<DataUnit> units;
  int u = 0;
  for (const Clutter c : options.conditions) {
    for (int s = 0; s < options.scenes; ++s, ++u) {
      if (options.shard.Holds(u)) units.push_back({c, s});
    }
  }
  return units;
}

/// The label of an executed grasp's outcome (sim/learn/README.md).
const char* OutcomeLabel(const AttemptRecord& rec) {
  if (rec.outcome == Outcome::kSuccess) return "success";
  return ToString(rec.failure);
}

/// Depth bin k whose grasp depth top_depth + offsets[k] is nearest `depth`.
int NearestDepthBin(const QualityTensor& t, std::size_t cell_angle, double depth) {
  int best = 0;
  double best_err = 1e300;
  for (int k = 0; k < t.num_depths; ++k) {
    const double err = std::abs(t.top_depth[cell_angle] + t.depth_offsets[k] - depth);
    if (err < best_err) best_err = err, best = k;
  }
  return best;
}

/// The tensor cell of the planner's best grasp of a view.
CandidateGrasp CellOfPlannedGrasp(const Grasp6& g, const QualityTensor& t) {
  CandidateGrasp c;
  c.source = "best";
  c.command = {g.X_WG, g.width};
  c.col = std::clamp(static_cast<int>(g.view_pixel.x()) / t.stride, 0, t.cols - 1);
  c.row = std::clamp(static_cast<int>(g.view_pixel.y()) / t.stride, 0, t.rows - 1);
  const double bin = g.angle / (M_PI / t.num_angles);
  c.angle_bin = ((static_cast<int>(std::lround(bin)) % t.num_angles) + t.num_angles) % t.num_angles;
  const std::size_t ca = (static_cast<std::size_t>(c.row) * t.cols + c.col) * t.num_angles + c.angle_bin;
  c.depth_bin = NearestDepthBin(t, ca, g.depth);
  const float q = t.quality[t.Index(c.row, c.col, c.angle_bin, c.depth_bin)];
  c.analytic_quality = q > 0.0f ? q : g.quality;
  return c;
}

/// Up to n distinct random entries of `t` with quality above `min_quality`
/// (> 0), as grasps labelled `source`.
std::vector<CandidateGrasp> RandomGrasps(const QualityTensor& t, const CameraIntrinsics& k,
                                         const Pose& X_WV, float min_quality, int n,
                                         const char* source, std::mt19937_64* rng) {
  std::vector<std::size_t> feasible;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t.quality[i] > min_quality) feasible.push_back(i);
  std::vector<CandidateGrasp> out;
  for (int j = 0; j < n && j < static_cast<int>(feasible.size()); ++j) {
    std::uniform_int_distribution<std::size_t> pick(j, feasible.size() - 1);
    std::swap(feasible[j], feasible[pick(*rng)]);
    const std::size_t i = feasible[j];
    const Grasp4 g = DecodeGrasp(t, i);
    CandidateGrasp c;
    c.source = source;
    c.command = {X_WV * GraspPoseInView(g, k), g.opening};
    c.depth_bin = static_cast<int>(i % t.num_depths);
    c.angle_bin = static_cast<int>((i / t.num_depths) % t.num_angles);
    const std::size_t cell = i / (static_cast<std::size_t>(t.num_depths) * t.num_angles);
    c.row = static_cast<int>(cell / t.cols);
    c.col = static_cast<int>(cell % t.cols);
    c.analytic_quality = t.quality[i];
    out.push_back(c);
  }
  return out;
}

/// The viewpoints of a scene: GADS's chosen one and its alternatives', the
/// top-down one, then random directions, at most `count`.
std::vector<Viewpoint> SceneViewpoints(const Planner& planner, const DepthImage& top,
                                       const Pose& X_WC, int count, std::mt19937_64* rng) {
  std::vector<Viewpoint> vps;
  const auto plan = [&](Method m) {
    PlanOptions po;
    po.method = m;
    po.seed = (*rng)();
    return planner.Plan(top, &X_WC, po);
  };
  const PlanResult g = plan(Method::kGads);
  if (g.status == PlanStatus::kOk) {
    vps.push_back({g.X_WV, g.direction});
    for (const AlternativeGrasp& a : g.alternatives) vps.push_back({a.X_WV, a.grasp.direction});
  }
  if (static_cast<int>(vps.size()) > count - 1) vps.resize(std::max(0, count - 1));
  const PlanResult td = plan(Method::kTopDown);
  if (td.status == PlanStatus::kOk) vps.push_back({td.X_WV, td.direction});
  for (int tries = 0; static_cast<int>(vps.size()) < count && tries < 2 * count; ++tries) {
    const PlanResult r = plan(Method::kRandom);
    if (r.status == PlanStatus::kOk) vps.push_back({r.X_WV, r.direction});
  }
  if (static_cast<int>(vps.size()) > count) vps.resize(count);
  return vps;
}

/// Executes `c` from the scene's settled state and labels it.
Label ExecuteAndLabel(const SceneSpec& spec, World* world, int view, const CandidateGrasp& c) {
  ResetScene(spec, world);
  AttemptRecord rec;
  ExecuteGrasp(world, c.command, &rec, /*clean_up=*/false);
  Label l;
  l.view = view;
  l.grasp = c;
  l.outcome = OutcomeLabel(rec);
  l.blocked = rec.approach_blocked;
  if (rec.target >= 0) l.target = world->objects()[rec.target].name;
  return l;
}

/// The quantised analytic qualities of a tensor.
std::vector<std::uint8_t> Quantise(const QualityTensor& t) {
  std::vector<std::uint8_t> q(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    q[i] = static_cast<std::uint8_t>(std::lround(std::clamp(t.quality[i], 0.0f, 1.0f) * 255.0f));
  return q;
}

/// One view: capture, second-sight plan, analytic tensor, grasps executed.
void CollectView(const Planner& planner, QualityScratch* scratch, const SceneSpec& spec,
                 World* world, Renderer* renderer, const Viewpoint& vp, int random_grasps,
                 std::mt19937_64* rng, UnitData* data) {
  ResetScene(spec, world);
  Pose X_WV;
  const DepthImage frame = Capture(world, renderer, vp.X_WV, rng, &X_WV);
  const PlanResult r = planner.PlanSecondSight(frame, X_WV, vp.direction, PlanOptions{});
  if (r.view_depth.empty()) {
    ++data->views_without_grasp;
    return;
  }
  QualityTensor t;
  planner.model().Evaluate(r.view_depth, r.view_intrinsics, scratch, &t);
  std::vector<CandidateGrasp> grasps;
  if (r.status == PlanStatus::kOk && r.grasp) grasps.push_back(CellOfPlannedGrasp(*r.grasp, t));
  // Half uniform over the feasible entries (coverage, negatives), half over
  // the good ones (>= half the view's best: where the planner's choice lies).
  const float best = *std::max_element(t.quality.begin(), t.quality.end());
  const int good = random_grasps / 2;
  for (const auto& c : RandomGrasps(t, r.view_intrinsics, X_WV, 0.0f, random_grasps - good,
                                    "random", rng))
    grasps.push_back(c);
  for (const auto& c : RandomGrasps(t, r.view_intrinsics, X_WV, 0.5f * best,
                                    good, "good", rng))
    grasps.push_back(c);
  if (grasps.empty()) {
    ++data->views_without_grasp;
    return;
  }
  GADS_INVARIANT(data->views.empty() || (data->views[0].size() == r.view_depth.size()),
                 "datagen: views of one unit differ in size");
  const int view = static_cast<int>(data->views.size());
  data->views.push_back(r.view_depth.clone());
  data->analytic.push_back(Quantise(t));
  data->rows = t.rows, data->cols = t.cols, data->L = t.num_angles, data->K = t.num_depths;
  for (const auto& c : grasps) data->labels.push_back(ExecuteAndLabel(spec, world, view, c));
}

std::string UnitsDir(const DatagenOptions& o) { return (fs::path(o.out_dir) / "units").string(); }

std::string UnitPath(const DatagenOptions& o, const DataUnit& u, const std::string& suffix) {
  return (fs::path(UnitsDir(o)) / (u.name() + suffix)).string();
}

/// A CSV field: quoted when it holds a comma or a quote.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

void WriteLabels(const std::string& path, const DataUnit& u, const UnitData& d) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    GADS_THROW_UNLESS(f.good(), tmp << ": cannot be written");
    f << "unit,condition,scene,view,source,row,col,angle_bin,depth_bin,analytic_quality,outcome,"
         "blocked,target\n";
    for (const Label& l : d.labels) {
      f << u.name() << "," << ToString(u.clutter) << "," << u.scene << "," << l.view << ","
        << l.grasp.source << "," << l.grasp.row << "," << l.grasp.col << "," << l.grasp.angle_bin
        << "," << l.grasp.depth_bin << "," << std::setprecision(6) << l.grasp.analytic_quality
        << "," << l.outcome << "," << (l.blocked ? 1 : 0) << "," << CsvField(l.target) << "\n";
    }
    GADS_THROW_UNLESS(f.good(), tmp << ": write failed");
  }
  fs::rename(tmp, path);
}

/// Writes a unit's arrays, then (last: it marks the unit complete) its labels.
void WriteUnit(const DatagenOptions& o, const DataUnit& u, const UnitData& d) {
  if (!d.views.empty()) {
    const int V = static_cast<int>(d.views.size());
    const int H = d.views[0].rows, W = d.views[0].cols;
    std::vector<float> views(static_cast<std::size_t>(V) * H * W);
    for (int v = 0; v < V; ++v) {
      const cv::Mat m = d.views[v].isContinuous() ? d.views[v] : d.views[v].clone();
      std::copy(m.ptr<float>(), m.ptr<float>() + static_cast<std::size_t>(H) * W,
                views.begin() + static_cast<std::ptrdiff_t>(v) * H * W);
    }
    WriteNpyArray(UnitPath(o, u, ".views.npy"), "<f4", {V, H, W}, views.data(),
                  views.size() * sizeof(float));
    std::vector<std::uint8_t> q;
    for (const auto& a : d.analytic) q.insert(q.end(), a.begin(), a.end());
    WriteNpyArray(UnitPath(o, u, ".analytic.npy"), "|u1", {V, d.rows, d.cols, d.L, d.K},
                  q.data(), q.size());
  }
  WriteLabels(UnitPath(o, u, ".labels.csv"), u, d);
}

/// The settled state after the planner's grasp from `vp` was executed from
/// `spec`'s state (clean-up included: held and fallen objects removed): the
/// next state of a scene, as a bench attempt leaves it.
SceneSpec NextState(const SceneSpec& spec, const Planner& planner, World* world, Renderer* renderer,
                    const Viewpoint& vp, std::mt19937_64* rng) {
  ResetScene(spec, world);
  Pose X_WV;
  const DepthImage frame = Capture(world, renderer, vp.X_WV, rng, &X_WV);
  const PlanResult r = planner.PlanSecondSight(frame, X_WV, vp.direction, PlanOptions{});
  if (r.status == PlanStatus::kOk && r.grasp) {
    AttemptRecord rec;
    ExecuteGrasp(world, {r.grasp->X_WG, r.grasp->width}, &rec);
  }
  SceneSpec next = spec;
  for (int i = 0; i < world->num_objects(); ++i) {
    next.poses[i].reset();
    if (world->Removed(i) || !world->OnTable(i)) continue;
    Placement p;
    world->GetObjectQpos(i, &p.position, &p.quaternion_wxyz);
    next.poses[i] = p;
  }
  return next;
}

/// Generates one unit's scene and data.
UnitData RunDataUnit(const PlannerConfig& planner_config, const SimConfig& sim_config,
                     const std::vector<ObjectSpec>& objects, const DatagenOptions& o,
                     const DataUnit& u, const Planner& planner, QualityScratch* scratch) {
  SceneRequest req;
  req.protocol = "paper";
  req.clutter = u.clutter;
  req.index = u.scene;
  req.seed = o.seed;
  SceneSpec spec;
  auto world = GenerateScene(sim_config, planner_config.gripper, objects, req, &spec);
  Renderer renderer(world.get());
  std::mt19937_64 rng(SplitMix64(SceneSeed(req) ^ 0xda7a6e4ull));
  UnitData data;
  for (int state = 0; state < o.states_per_scene; ++state) {
    ResetScene(spec, world.get());
    if (world->ObjectsOnTable().empty()) break;
    Pose X_WC;
    const DepthImage top =
        Capture(world.get(), &renderer, TopViewCameraPose(sim_config.attempt), &rng, &X_WC);
    const std::vector<Viewpoint> vps = SceneViewpoints(planner, top, X_WC, o.views_per_scene, &rng);
    if (vps.empty()) break;
    for (const Viewpoint& vp : vps)
      CollectView(planner, scratch, spec, world.get(), &renderer, vp, o.random_grasps, &rng, &data);
    if (state + 1 < o.states_per_scene) spec = NextState(spec, planner, world.get(), &renderer, vps[0], &rng);
  }
  return data;
}

/// The run's identity (datagen.json): what makes the data, not the shard.
nlohmann::ordered_json RunIdentity(const PlannerConfig& planner_config, const SimConfig& sim_config,
                                   const DatagenOptions& o, const Planner& planner) {
  QualityTensor t;
  const cv::Mat flat(16, 16, CV_32FC1, cv::Scalar(0.5f));
  auto scratch = planner.model().MakeScratch();
  CameraIntrinsics k;
  k.width = 16, k.height = 16, k.fx = k.fy = 20, k.cx = k.cy = 8;
  planner.model().Evaluate(flat, k, scratch.get(), &t);
  nlohmann::ordered_json j;
  j["format"] = "gads-datagen/1";
  const QualityLayout& layout = planner.model().layout();
  j["layout"] = {{"num_angles", layout.num_angles}, {"num_depths", layout.num_depths},
                 {"stride", layout.stride}};
  j["view"] = {{"width", planner_config.reprojection.width},
               {"height", planner_config.reprojection.height}};
  j["depth_offsets"] = t.depth_offsets;
  j["seed"] = o.seed;
  j["objects"] = o.objects;
  std::vector<std::string> conditions;
  for (const Clutter c : o.conditions) conditions.push_back(ToString(c));
  j["conditions"] = conditions;
  j["scenes"] = o.scenes;
  j["states_per_scene"] = o.states_per_scene;
  j["views_per_scene"] = o.views_per_scene;
  j["random_grasps"] = o.random_grasps;
  j["quality_model"] = planner.model().name();
  j["config"] = DumpSimConfig({planner_config, sim_config});
  return j;
}

/// Writes datagen.json, or checks that the folder's one matches.
void WriteOrCheckIdentity(const DatagenOptions& o, const nlohmann::ordered_json& id) {
  const std::string path = (fs::path(o.out_dir) / "datagen.json").string();
  const std::string text = id.dump(2) + "\n";
  if (fs::exists(path)) {
    std::ifstream f(path);
    const std::string old((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    GADS_THROW_UNLESS(old == text, "--out " << o.out_dir
                                            << ": datagen.json there was written by a run with "
                                               "other options or config; use another folder");
    return;
  }
  const std::string tmp = path + ".tmp" + std::to_string(o.shard.index);
  {
    std::ofstream f(tmp);
    f << text;
    GADS_THROW_UNLESS(f.good(), tmp << ": cannot be written");
  }
  fs::rename(tmp, path);
}

void AppendRunLog(const DatagenOptions& o, const DatagenSummary& s) {
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  nlohmann::ordered_json j;
  j["shard"] = std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count);
  j["jobs"] = o.jobs;
  j["units"] = s.units;
  j["units_skipped"] = s.units_skipped;
  j["views"] = s.views;
  j["labels"] = s.labels;
  j["successes"] = s.successes;
  j["wall_s"] = s.wall_s;
  j["labels_per_s"] = s.wall_s > 0 ? s.labels / s.wall_s : 0.0;
  std::ofstream f((fs::path(o.out_dir) / "datagen-runs.jsonl").string(), std::ios::app);
  f << j.dump() << "\n";
}

}  // namespace

bool DatagenOptions::IsValid(std::string* error) const {
  Checker check(error);
  check.Require(!out_dir.empty(), "out_dir", 0, "is required (the output folder)");
  check.Require(!conditions.empty(), "conditions", 0, "must name one at least");
  check.InRange("scenes", scenes, 1, 100000);
  check.InRange("views_per_scene", views_per_scene, 1, 64);
  check.InRange("states_per_scene", states_per_scene, 1, 64);
  check.InRange("random_grasps", random_grasps, 0, 1000);
  check.InRange("jobs", jobs, 1, 256);
  check.Require(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count, "shard.index",
                shard.index, "must be in [0, shard.count)");
  return check.ok();
}

void WriteNpyArray(const std::string& path, const std::string& descr,
                   const std::vector<int>& shape, const void* data, std::size_t bytes) {
  const std::string preamble = NpyPreamble(descr, shape);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    GADS_THROW_UNLESS(f.good(), path << ": cannot be written");
    f.write(preamble.data(), static_cast<std::streamsize>(preamble.size()));
    f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    GADS_THROW_UNLESS(f.good(), path << ": write failed");
  }
  fs::rename(tmp, path);
}

namespace {

/// One job's planner (owned by RunDatagen) and its quality-model scratch.
struct JobState {
  explicit JobState(const Planner* p) : planner(p), scratch(p->model().MakeScratch()) {}
  const Planner* planner;
  std::unique_ptr<QualityScratch> scratch;
};

}  // namespace

DatagenSummary RunDatagen(const PlannerConfig& planner_config, const SimConfig& sim_config,
                          const std::vector<ObjectSpec>& objects_in, const DatagenOptions& options) {
  ThrowIfInvalid(options, "datagen");
  ThrowIfInvalid(sim_config, "sim");
  const auto t0 = Clock::now();
  const std::vector<ObjectSpec>& objects = objects_in.empty() ? BuiltinObjects() : objects_in;
  fs::create_directories(UnitsDir(options));
  const auto planners = MakeJobPlanners(planner_config, options.jobs);
  WriteOrCheckIdentity(options, RunIdentity(planner_config, sim_config, options, *planners[0]));

  const std::vector<DataUnit> units = ShardUnits(options);
  DatagenSummary summary;
  summary.units = static_cast<int>(units.size());
  std::mutex mutex;
  RunJobs(
      options.jobs, units.size(), [&](int job) { return JobState{planners[job].get()}; },
      [&](const JobState& job, std::size_t n) {
        const DataUnit& u = units[n];
        if (fs::exists(UnitPath(options, u, ".labels.csv"))) {
          std::lock_guard<std::mutex> lock(mutex);
          ++summary.units_skipped;
          return;
        }
        const auto tu = Clock::now();
        const UnitData d = RunDataUnit(planner_config, sim_config, objects, options, u,
                                       *job.planner, job.scratch.get());
        WriteUnit(options, u, d);
        std::lock_guard<std::mutex> lock(mutex);
        summary.views += static_cast<int>(d.views.size());
        summary.views_without_grasp += d.views_without_grasp;
        summary.labels += static_cast<int>(d.labels.size());
        for (const Label& l : d.labels) summary.successes += l.outcome == "success";
        if (options.progress)
          std::cerr << "gads-datagen: " << u.name() << ": " << d.views.size() << " views, "
                    << d.labels.size() << " labels in " << std::setprecision(3)
                    << SecondsSince(tu) << " s\n";
      });
  summary.wall_s = SecondsSince(t0);
  AppendRunLog(options, summary);
  return summary;
}

}  // namespace gads::sim
