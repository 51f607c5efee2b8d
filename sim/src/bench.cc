#include "gads/sim/bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "gads/core/check.h"
#include "gads/core/validate.h"
#include "gads/sim/bench_report.h"
#include "gads/sim/renderer.h"
#include "gads/sim/scene_gen.h"
#include "gads/sim/sim_yaml.h"
#include "jobs.h"

namespace gads::sim {
namespace fs = std::filesystem;
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Progress on stderr (thread-safe), when enabled: a `\r` bar redrawn in
/// place when stderr is a terminal; otherwise (a log file, a pipe, Slurm's
/// output) one plain line at every tenth of the runs, so logs never get `\r`.
class Progress {
 public:
  Progress(bool enabled, int total)
      : enabled_(enabled), terminal_(isatty(fileno(stderr)) != 0), total_(total),
        t0_(std::chrono::steady_clock::now()) {}
  void Add(int runs, int attempts) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int tenth_before = total_ ? 10 * done_ / total_ : 10;
    done_ += runs;
    attempts_ += attempts;
    if (!enabled_) return;
    if (terminal_) {
      Draw();
    } else if (total_ && 10 * done_ / total_ != tenth_before) {
      Line();
    }
  }

 private:
  void Draw() {
    const double el = Seconds(t0_);
    const double eta = done_ > 0 ? el / done_ * (total_ - done_) : 0.0;
    const int width = 30, fill = total_ ? width * done_ / total_ : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d runs, %d attempts, %s elapsed, ETA %s   ",
                 std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(), done_,
                 total_, attempts_, Clock(el).c_str(), Clock(eta).c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
  void Line() {
    const double el = Seconds(t0_);
    const double eta = done_ > 0 ? el / done_ * (total_ - done_) : 0.0;
    std::fprintf(stderr, "gads-bench: %d/%d runs, %d attempts, %s elapsed, ETA %s\n", done_, total_,
                 attempts_, Clock(el).c_str(), Clock(eta).c_str());
    std::fflush(stderr);
  }

  bool enabled_, terminal_;
  int total_, done_ = 0, attempts_ = 0;
  std::chrono::steady_clock::time_point t0_;
  std::mutex mutex_;
};

int UnitCount(const BenchOptions& options) {
  return options.scenes * static_cast<int>(BenchConditions(options.protocol).size());
}

/// The units of options.shard, canonical order.
std::vector<BenchUnit> ShardUnits(const BenchOptions& options) {
  const std::vector<BenchUnit> all = BenchUnits(options);
  std::vector<BenchUnit> mine;
  for (std::size_t u = 0; u < all.size(); ++u)
    if (options.shard.Holds(static_cast<int>(u))) mine.push_back(all[u]);
  return mine;
}

/// Execution order of `units` (indices): dense scenes first (the longest),
/// for a better balance between the jobs; the output order stays canonical.
std::vector<std::size_t> ExecutionOrder(const std::vector<BenchUnit>& units) {
  std::vector<std::size_t> order(units.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return (units[a].clutter == Clutter::kDense) > (units[b].clutter == Clutter::kDense);
  });
  return order;
}

/// What the attempts of one unit share.
struct UnitContext {
  const BenchOptions& options;
  const SimConfig& sim_config;
  const BenchUnit& unit;
  const SceneRequest& request;
  const SceneSpec& spec;
  World* world;
  Renderer* renderer;
  PlannerBackend* backend;
};

int AttemptBudget(const BenchOptions& options, Clutter clutter) {
  if (options.protocol == "clutter-removal") return options.max_round_attempts;
  return clutter == Clutter::kLight ? options.light_attempts : options.dense_attempts;
}

/// The plan and noise seeds of attempt `a`: from the scene seed and a only
/// (not the method, the jobs or the sharding).
AttemptOptions MakeAttemptOptions(const UnitContext& u, Method method, std::size_t vi, int a) {
  const Variant& variant = u.options.variants[vi];
  AttemptOptions ao;
  ao.plan.method = method;
  ao.plan.k = variant.k;
  ao.plan.seed = SplitMix64(SceneSeed(u.request) ^ SplitMix64(static_cast<std::uint64_t>(a) + 1));
  ao.second_sight = variant.second_sight && u.sim_config.attempt.second_sight;
  ao.noise_seed = SplitMix64(*ao.plan.seed ^ 0x5eedull);
  ao.picture = u.unit.scene < u.options.pictures && vi == 0 && a == 0;
  return ao;
}

std::string ObjectName(const World& world, int index) {
  return index >= 0 && index < static_cast<int>(world.objects().size())
             ? world.objects()[index].name
             : std::string();
}

/// Runs one attempt and names its objects; writes its picture.
BenchAttempt RunOneAttempt(const UnitContext& u, Method method, std::size_t vi, int a) {
  BenchAttempt ba;
  ba.condition = ToString(u.unit.clutter);
  ba.scene = u.unit.scene;
  ba.method = method;
  ba.variant = u.options.variants[vi].name;
  ba.attempt = a;
  ba.record = RunAttempt(u.world, u.renderer, u.backend, MakeAttemptOptions(u, method, vi, a));
  for (int i : ba.record.held) ba.held.push_back(ObjectName(*u.world, i));
  for (int i : ba.record.fallen) ba.fallen.push_back(ObjectName(*u.world, i));
  ba.target = ObjectName(*u.world, ba.record.target);
  if (!ba.record.picture.empty()) {
    ba.picture = "pictures/" + u.unit.name() + "_" + ToString(method) + "_a" + std::to_string(a) +
                 ".png";
    cv::imwrite((fs::path(u.options.out_dir) / ba.picture).string(), ba.record.picture);
    ba.record.picture.release();
  }
  return ba;
}

/// The attempts of one method x variant on the reset scene, until the
/// budget, a clear table or (clutter-removal) two failures in a row.
int RunVariant(const UnitContext& u, Method method, std::size_t vi,
               std::vector<BenchAttempt>* out) {
  const bool removal = u.options.protocol == "clutter-removal";
  const int budget = AttemptBudget(u.options, u.unit.clutter);
  ResetScene(u.spec, u.world);
  int failures_in_row = 0, executed = 0;
  for (int a = 0; a < budget; ++a) {
    if (u.world->ObjectsOnTable().empty()) break;
    if (removal && failures_in_row >= 2) break;
    out->push_back(RunOneAttempt(u, method, vi, a));
    failures_in_row = out->back().record.outcome == Outcome::kSuccess ? 0 : failures_in_row + 1;
    ++executed;
  }
  return executed;
}

/// Loads a unit's scene saved by an earlier run (`--scenes-from`); throws
/// InputError when the file is missing or was made for another request.
std::unique_ptr<World> LoadUnitScene(const std::string& dir, const std::string& file,
                                     const SceneRequest& req, const SimConfig& sim_config,
                                     const GripperConfig& gripper,
                                     const std::vector<ObjectSpec>& objects, SceneSpec* spec) {
  const std::string path = (fs::path(dir) / file).string();
  GADS_THROW_UNLESS(fs::is_regular_file(path),
                    "--scenes-from " << dir << ": " << file << " missing (the earlier run must "
                                     << "cover the same protocol, scenes and seed)");
  *spec = LoadSceneFile(path);
  const SceneRequest& r = spec->request;
  GADS_THROW_UNLESS(r.protocol == req.protocol && r.clutter == req.clutter &&
                        r.index == req.index && r.seed == req.seed,
                    path << ": a scene of protocol " << r.protocol << ", " << ToString(r.clutter)
                         << " " << r.index << ", seed " << r.seed << "; this run needs "
                         << req.protocol << ", " << ToString(req.clutter) << " " << req.index
                         << ", seed " << req.seed);
  return LoadScene(sim_config, gripper, objects, *spec);
}

/// Generates (or loads) the unit's scene (timed, saved) and runs every
/// method and variant on it.
void RunUnit(const BenchOptions& options, const PlannerConfig& planner_config,
             const SimConfig& sim_config, const std::vector<ObjectSpec>& objects,
             const BenchUnit& unit, PlannerBackend* backend, Progress* progress, BenchScene* scene,
             std::vector<BenchAttempt>* attempts) {
  SceneRequest req;
  req.protocol = options.protocol;
  req.clutter = unit.clutter;
  req.index = unit.scene;
  req.seed = options.seed;
  SceneSpec spec;
  const auto t0 = std::chrono::steady_clock::now();
  scene->file = "scenes/" + unit.name() + ".yaml";
  auto world = options.scenes_from.empty()
                   ? GenerateScene(sim_config, planner_config.gripper, objects, req, &spec)
                   : LoadUnitScene(options.scenes_from, scene->file, req, sim_config,
                                   planner_config.gripper, objects, &spec);
  scene->generation_ms = 1000.0 * Seconds(t0);
  scene->condition = ToString(unit.clutter);
  scene->scene = unit.scene;
  SaveSceneFile(spec, (fs::path(options.out_dir) / scene->file).string());
  Renderer renderer(world.get());
  const UnitContext u{options, sim_config, unit, req, spec, world.get(), &renderer, backend};
  for (const Method method : options.methods)
    for (std::size_t vi = 0; vi < options.variants.size(); ++vi)
      progress->Add(1, RunVariant(u, method, vi, attempts));
}

}  // namespace

Variant ParseVariant(const std::string& name) {
  if (name == "k10") return {"k10", 10, true};
  if (name == "k1") return {"k1", 1, true};
  if (name == "no-second-sight") return {"no-second-sight", 10, false};
  GADS_THROW("variant '" << name << "': expected k10, k1 or no-second-sight");
}

bool BenchOptions::IsValid(std::string* error) const {
  Checker c(error);
  c.OneOf("protocol", protocol, {"paper", "clutter-removal"});
  c.Require(!methods.empty(), "methods (count)", 0, "expected at least one method");
  c.Require(!variants.empty(), "variants (count)", 0, "expected at least one variant");
  c.Require(scenes >= 1, "scenes", scenes, "must be >= 1");
  c.Require(light_attempts >= 1, "light_attempts", light_attempts, "must be >= 1");
  c.Require(dense_attempts >= 1, "dense_attempts", dense_attempts, "must be >= 1");
  c.Require(max_round_attempts >= 1, "max_round_attempts", max_round_attempts, "must be >= 1");
  c.InRange("jobs", jobs, 1, 64);
  c.Require(pictures >= 0, "pictures", pictures, "must be >= 0");
  if (c.ok() && (shard.count < 1 || shard.index < 0 || shard.index >= shard.count)) {
    std::ostringstream why;
    why << "expected I/N with 0 <= I < N (--shard), got " << shard.index << "/" << shard.count;
    c.Nested("shard: ", false, why.str());
  }
  if (c.ok() && shard.count > UnitCount(*this)) {
    std::ostringstream why;
    why << "N = " << shard.count << " exceeds the " << UnitCount(*this)
        << " work units (scenes x conditions) (--shard)";
    c.Nested("shard: ", false, why.str());
  }
  c.Require(!out_dir.empty(), "out_dir (length)", 0, "empty, expected a folder");
  return c.ok();
}

double PaperSuccessRate(Method m, const std::string& variant, const std::string& cond) {
  // Table I of the paper: (k10 light, k10 dense, k1 light, k1 dense,
  // no-second-sight light, no-second-sight dense) in percent.
  static const std::map<Method, std::vector<double>> table = {
      {Method::kCemRandom, {85.00, 82.50, 85.00, 75.63, 85.83, 81.25}},
      {Method::kNormalHistogram, {81.67, 78.75, 80.00, 78.13, 71.67, 65.00}},
      {Method::kSmoothedNormals, {86.67, 82.50, 85.83, 75.63, 82.50, 81.25}},
      {Method::kGads, {90.83, 86.25, 88.30, 83.13, 81.67, 79.38}},
      {Method::kTopDown, {87.50, 76.25, -1, -1, -1, -1}},  // FC-GQ-CNN (4-DoF)
      {Method::kRandom, {77.50, 77.50, -1, -1, -1, -1}},
  };
  const auto it = table.find(m);
  if (it == table.end()) return -1;
  const int col = (variant == "k10" ? 0 : variant == "k1" ? 2 : variant == "no-second-sight" ? 4 : -10) +
                  (cond == "light" ? 0 : cond == "dense" ? 1 : -10);
  if (col < 0) return -1;
  const double v = it->second[col];
  return v < 0 ? -1 : v / 100.0;
}

double PaperSelectionTime(Method m) {
  switch (m) {
    case Method::kCemRandom: return 3.50;
    case Method::kNormalHistogram: return 0.97;
    case Method::kSmoothedNormals: return 1.15;
    case Method::kGads: return 2.48;
    default: return -1;
  }
}


BenchShard ParseShard(const std::string& text) {
  BenchShard shard;
  char slash = 0, rest = 0;
  std::istringstream s(text);
  const bool parsed = (s >> shard.index >> slash >> shard.count) && slash == '/' && !(s >> rest);
  GADS_THROW_UNLESS(parsed && shard.count >= 1 && shard.index >= 0 && shard.index < shard.count,
                    "--shard '" << text << "': expected I/N with integers 0 <= I < N");
  return shard;
}

std::vector<Clutter> BenchConditions(const std::string& protocol) {
  if (protocol == "clutter-removal") return {Clutter::kPile};
  return {Clutter::kLight, Clutter::kDense};
}

std::string BenchUnit::name() const {
  return std::string(ToString(clutter)) + "_" + std::to_string(scene);
}

std::vector<BenchUnit> BenchUnits(const BenchOptions& options) {
  std::vector<BenchUnit> units;
  for (const Clutter c : BenchConditions(options.protocol))
    for (int i = 0; i < options.scenes; ++i) units.push_back({c, i});
  return units;
}

BenchResult RunBenchAttempts(const PlannerConfig& planner_config, const SimConfig& sim_config,
                             const std::vector<ObjectSpec>& objects_in, const BenchOptions& options,
                             const std::string& command) {
  ThrowIfInvalid(options, "bench");
  ThrowIfInvalid(sim_config, "sim");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ObjectSpec>& objects = objects_in.empty() ? BuiltinObjects() : objects_in;
  fs::create_directories(fs::path(options.out_dir) / "scenes");
  fs::create_directories(fs::path(options.out_dir) / "pictures");
  const auto planners = MakeJobPlanners(planner_config, options.jobs);
  const std::vector<BenchUnit> units = ShardUnits(options);
  const std::vector<std::size_t> order = ExecutionOrder(units);
  const int runs_per_unit = static_cast<int>(options.methods.size() * options.variants.size());
  Progress progress(options.progress, static_cast<int>(units.size()) * runs_per_unit);
  std::vector<BenchScene> scenes(units.size());
  std::vector<std::vector<BenchAttempt>> per_unit(units.size());
  RunJobs(
      options.jobs, order.size(),
      [&](int job) { return std::make_unique<InProcessBackend>(planners[job].get()); },
      [&](const std::unique_ptr<InProcessBackend>& backend, std::size_t n) {
        const std::size_t u = order[n];
        RunUnit(options, planner_config, sim_config, objects, units[u], backend.get(), &progress,
                &scenes[u], &per_unit[u]);
      });

  BenchResult result;
  result.command = command;
  result.options = options;
  result.config_yaml = DumpSimConfig({planner_config, sim_config});
  result.scenes = std::move(scenes);
  for (auto& v : per_unit)
    for (auto& a : v) result.attempts.push_back(std::move(a));
  result.cells = AggregateCells(result);
  result.wall_s = Seconds(t0);
  return result;
}

BenchResult RunBench(const PlannerConfig& planner_config, const SimConfig& sim_config,
                     const std::vector<ObjectSpec>& objects, const BenchOptions& options,
                     const std::string& command) {
  BenchResult result = RunBenchAttempts(planner_config, sim_config, objects, options, command);
  WriteBenchReports(result, options.out_dir);
  return result;
}

}  // namespace gads::sim
