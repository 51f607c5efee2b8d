#include "gads/sim/bench.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gads/core/check.h"
#include "gads/core/validate.h"
#include "gads/sim/renderer.h"
#include "gads/sim/scene_gen.h"
#include "gads/sim/sim_yaml.h"

namespace gads::sim {
namespace {


double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Clock(double s) {
  char buf[32];
  const int t = static_cast<int>(std::lround(s));
  if (t >= 3600)
    std::snprintf(buf, sizeof(buf), "%dh%02dm%02ds", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof(buf), "%dm%02ds", t / 60, t % 60);
  return buf;
}

struct Item {
  Clutter clutter;
  int index;
};

/// Progress bar on stderr (thread-safe).
class Progress {
 public:
  Progress(bool enabled, int total) : enabled_(enabled), total_(total), t0_(std::chrono::steady_clock::now()) {}
  void Add(int runs, int attempts) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ += runs;
    attempts_ += attempts;
    if (!enabled_) return;
    const double el = Seconds(t0_);
    const double eta = done_ > 0 ? el / done_ * (total_ - done_) : 0.0;
    const int width = 30, fill = total_ ? width * done_ / total_ : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d runs, %d attempts, %s elapsed, ETA %s   ",
                 std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(), done_,
                 total_, attempts_, Clock(el).c_str(), Clock(eta).c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  int total_, done_ = 0, attempts_ = 0;
  std::chrono::steady_clock::time_point t0_;
  std::mutex mutex_;
};

std::string Percent(double rate) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * rate << " %";
  return s.str();
}

nlohmann::json PoseJson(const Pose& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{"position", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

Variant ParseVariant(const std::string& name) {
  if (name == "k10") return {"k10", 10, true};
  if (name == "k1") return {"k1", 1, true};
  if (name == "no-second-sight") return {"no-second-sight", 10, false};
  GADS_THROW("variant '" << name << "': expected k10, k1 or no-second-sight");
}

bool BenchOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  if (protocol != "paper" && protocol != "clutter-removal")
    why << "protocol = '" << protocol << "': expected paper or clutter-removal";
  else if (methods.empty()) why << "methods: empty, expected at least one";
  else if (variants.empty()) why << "variants: empty, expected at least one";
  else if (scenes < 1) why << "scenes = " << scenes << ": must be >= 1";
  else if (light_attempts < 1) why << "light_attempts = " << light_attempts << ": must be >= 1";
  else if (dense_attempts < 1) why << "dense_attempts = " << dense_attempts << ": must be >= 1";
  else if (max_round_attempts < 1)
    why << "max_round_attempts = " << max_round_attempts << ": must be >= 1";
  else if (jobs < 1 || jobs > 64) why << "jobs = " << jobs << ": must be in [1, 64]";
  else if (pictures < 0) why << "pictures = " << pictures << ": must be >= 0";
  else if (out_dir.empty()) why << "out_dir: empty, expected a folder";
  else return true;
  if (error) *error = why.str();
  return false;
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

BenchResult RunBench(const PlannerConfig& planner_config, const SimConfig& sim_config,
                     const std::vector<ObjectSpec>& objects_in, const BenchOptions& options,
                     const std::string& command) {
  ThrowIfInvalid(options, "bench");
  ThrowIfInvalid(sim_config, "sim");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ObjectSpec>& objects = objects_in.empty() ? BuiltinObjects() : objects_in;
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(options.out_dir) / "scenes");
  fs::create_directories(fs::path(options.out_dir) / "pictures");
  // One planner per job: each plans for one scene at a time with its own
  // worker pool (the workers split between the jobs).
  PlannerConfig per_job = planner_config;
  if (per_job.num_workers == 0) {
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    per_job.num_workers = std::max(1, hw / options.jobs);
  }
  std::vector<std::unique_ptr<Planner>> planners;
  for (int j = 0; j < options.jobs; ++j) planners.push_back(std::make_unique<Planner>(per_job));
  const bool removal = options.protocol == "clutter-removal";

  std::vector<Item> items;
  for (int i = 0; i < options.scenes; ++i) {
    if (removal) {
      items.push_back({Clutter::kPile, i});
    } else {
      items.push_back({Clutter::kDense, i});  // longer first: better balance
      items.push_back({Clutter::kLight, i});
    }
  }
  const int runs_per_item = static_cast<int>(options.methods.size() * options.variants.size());
  Progress progress(options.progress, static_cast<int>(items.size()) * runs_per_item);
  std::vector<std::vector<BenchAttempt>> per_item(items.size());
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;

  auto worker = [&](int job) {
    try {
      InProcessBackend backend(planners[job].get());
      for (size_t it = next++; it < items.size(); it = next++) {
        const Item item = items[it];
        SceneRequest req;
        req.protocol = options.protocol;
        req.clutter = item.clutter;
        req.index = item.index;
        req.seed = options.seed;
        SceneSpec spec;
        auto world = GenerateScene(sim_config, planner_config.gripper, objects, req, &spec);
        const std::string scene_name =
            std::string(ToString(item.clutter)) + "_" + std::to_string(item.index);
        SaveSceneFile(spec, (fs::path(options.out_dir) / "scenes" / (scene_name + ".yaml")).string());
        Renderer renderer(world.get());
        const int budget = removal ? options.max_round_attempts
                           : item.clutter == Clutter::kLight ? options.light_attempts
                                                             : options.dense_attempts;
        for (const Method method : options.methods) {
          for (size_t vi = 0; vi < options.variants.size(); ++vi) {
            const Variant& variant = options.variants[vi];
            ResetScene(spec, world.get());
            int failures_in_row = 0, executed = 0;
            for (int a = 0; a < budget; ++a) {
              if (world->ObjectsOnTable().empty()) break;
              if (removal && failures_in_row >= 2) break;
              AttemptOptions ao;
              ao.plan.method = method;
              ao.plan.k = variant.k;
              ao.plan.seed = SplitMix64(SceneSeed(req) ^ SplitMix64(static_cast<std::uint64_t>(a) + 1));
              ao.second_sight = variant.second_sight && sim_config.attempt.second_sight;
              ao.noise_seed = SplitMix64(*ao.plan.seed ^ 0x5eedull);
              ao.picture = item.index < options.pictures && vi == 0 && a == 0;
              BenchAttempt ba;
              ba.condition = ToString(item.clutter);
              ba.scene = item.index;
              ba.method = method;
              ba.variant = variant.name;
              ba.attempt = a;
              ba.record = RunAttempt(world.get(), &renderer, &backend, ao);
              for (int i : ba.record.held) ba.held.push_back(world->objects()[i].name);
              for (int i : ba.record.fallen) ba.fallen.push_back(world->objects()[i].name);
              if (!ba.record.picture.empty()) {
                ba.picture = "pictures/" + scene_name + "_" + ToString(method) + "_a" +
                             std::to_string(a) + ".png";
                cv::imwrite((fs::path(options.out_dir) / ba.picture).string(), ba.record.picture);
                ba.record.picture.release();
              }
              failures_in_row = ba.record.outcome == Outcome::kSuccess ? 0 : failures_in_row + 1;
              per_item[it].push_back(std::move(ba));
              ++executed;
            }
            progress.Add(1, executed);
          }
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = items.size();
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < options.jobs; ++j) threads.emplace_back(worker, j);
  worker(0);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);

  BenchResult result;
  for (auto& v : per_item)
    for (auto& a : v) result.attempts.push_back(std::move(a));
  // Aggregate per method x variant x condition, in a fixed order.
  std::vector<std::string> conditions = removal ? std::vector<std::string>{"pile"}
                                                : std::vector<std::string>{"light", "dense"};
  for (const Method m : options.methods)
    for (const auto& v : options.variants)
      for (const auto& c : conditions) {
        BenchCell cell;
        cell.method = m;
        cell.variant = v.name;
        cell.condition = c;
        std::map<int, int> first_objects;
        for (const auto& a : result.attempts) {
          if (a.method != m || a.variant != v.name || a.condition != c) continue;
          ++cell.attempts;
          if (a.record.outcome == Outcome::kSuccess) ++cell.successes;
          cell.cleared += static_cast<int>(a.record.held.size());
          if (!first_objects.count(a.scene)) first_objects[a.scene] = a.record.objects_before;
          cell.mean_selection_s += a.record.selection_ms / 1000.0;
          cell.mean_plan_s += a.record.plan_ms / 1000.0;
          cell.mean_attempt_s +=
              (a.record.sim_wall_ms + a.record.plan_ms + a.record.second_ms) / 1000.0;
        }
        for (const auto& [scene, n] : first_objects) cell.objects += n;
        if (cell.attempts) {
          cell.mean_selection_s /= cell.attempts;
          cell.mean_plan_s /= cell.attempts;
          cell.mean_attempt_s /= cell.attempts;
        }
        result.cells.push_back(cell);
      }
  result.wall_s = Seconds(t0);

  // ---- results.csv ----
  {
    std::ofstream f(fs::path(options.out_dir) / "results.csv");
    f << "method,variant,condition,attempts,successes,success_rate,paper_rate,mean_selection_s,"
         "mean_plan_s,mean_attempt_s,objects,cleared\n";
    for (const auto& c : result.cells) {
      const double paper = PaperSuccessRate(c.method, c.variant, c.condition);
      f << ToString(c.method) << ',' << c.variant << ',' << c.condition << ',' << c.attempts << ','
        << c.successes << ',' << c.rate() << ',' << (paper < 0 ? std::string("") : std::to_string(paper))
        << ',' << c.mean_selection_s << ',' << c.mean_plan_s << ',' << c.mean_attempt_s << ','
        << c.objects << ',' << c.cleared << '\n';
    }
  }
  // ---- results.json ----
  {
    nlohmann::json j;
    j["command"] = command;
    j["protocol"] = options.protocol;
    j["seed"] = options.seed;
    j["scenes"] = options.scenes;
    j["jobs"] = options.jobs;
    j["wall_s"] = result.wall_s;
    for (const Method m : options.methods) j["methods"].push_back(ToString(m));
    for (const auto& v : options.variants)
      j["variants"].push_back({{"name", v.name}, {"k", v.k}, {"second_sight", v.second_sight}});
    j["config_yaml"] = DumpSimConfig({planner_config, sim_config});
    j["cells"] = nlohmann::json::array();
    for (const auto& c : result.cells) {
      const double paper = PaperSuccessRate(c.method, c.variant, c.condition);
      j["cells"].push_back({{"method", ToString(c.method)}, {"variant", c.variant},
                            {"condition", c.condition}, {"attempts", c.attempts},
                            {"successes", c.successes}, {"success_rate", c.rate()},
                            {"paper_rate", paper < 0 ? nlohmann::json(nullptr) : nlohmann::json(paper)},
                            {"mean_selection_s", c.mean_selection_s}, {"mean_plan_s", c.mean_plan_s},
                            {"mean_attempt_s", c.mean_attempt_s}, {"objects", c.objects},
                            {"cleared", c.cleared}});
    }
    j["attempts"] = nlohmann::json::array();
    for (const auto& a : result.attempts) {
      const auto& r = a.record;
      nlohmann::json x = {{"condition", a.condition}, {"scene", a.scene},
                          {"method", ToString(a.method)}, {"variant", a.variant},
                          {"attempt", a.attempt}, {"outcome", ToString(r.outcome)},
                          {"plan_status", r.plan_status}, {"plan_message", r.plan_message}, {"second_status", r.second_status},
                          {"used_second_sight", r.used_second_sight},
                          {"direction", {{"theta", r.direction.theta}, {"phi", r.direction.phi}}},
                          {"direction_quality", r.direction_quality},
                          {"held", a.held}, {"fallen", a.fallen},
                          {"approach_blocked", r.approach_blocked},
                          {"approach_depth", r.approach_depth},
                          {"closed_width", r.closed_width}, {"lifted_width", r.lifted_width},
                          {"objects_before", r.objects_before}, {"objects_after", r.objects_after},
                          {"times_ms", {{"selection", r.selection_ms}, {"plan", r.plan_ms},
                                        {"second_sight", r.second_ms}, {"simulation", r.sim_wall_ms}}}};
      if (r.grasp) {
        x["grasp"] = PoseJson(r.grasp->X_WG);
        x["grasp"]["width"] = r.grasp->width;
        x["grasp"]["quality"] = r.grasp_quality;
      } else {
        x["grasp"] = nullptr;
      }
      if (!a.picture.empty()) x["picture"] = a.picture;
      j["attempts"].push_back(x);
    }
    std::ofstream f(fs::path(options.out_dir) / "results.json");
    f << j.dump(1) << '\n';
  }
  // ---- results.md ----
  {
    std::ofstream f(fs::path(options.out_dir) / "results.md");
    f << "# GADS simulation benchmark\n\n";
    f << "Command: `" << command << "`\n\n";
    f << "Protocol `" << options.protocol << "`, " << options.scenes
      << (removal ? " rounds" : " scenes per condition") << ", seed " << options.seed << ", "
      << options.jobs << " jobs, " << result.attempts.size() << " attempts, wall "
      << Clock(result.wall_s) << ".\n\n";
    auto cell = [&](Method m, const std::string& v, const std::string& c) -> const BenchCell* {
      for (const auto& x : result.cells)
        if (x.method == m && x.variant == v && x.condition == c) return &x;
      return nullptr;
    };
    const std::vector<Method> order = {Method::kCemRandom, Method::kNormalHistogram,
                                       Method::kSmoothedNormals, Method::kGads,
                                       Method::kTopDown, Method::kRandom};
    if (!removal) {
      f << "Success rates, ours (paper's Table I in brackets):\n\n| Method |";
      for (const auto& v : options.variants)
        for (const char* c : {"light", "dense"}) f << ' ' << v.name << ' ' << c << " |";
      f << " mean selection time, ours (paper) |\n|---|";
      for (size_t i = 0; i < 2 * options.variants.size(); ++i) f << "---|";
      f << "---|\n";
      for (const Method m : order) {
        if (std::find(options.methods.begin(), options.methods.end(), m) == options.methods.end())
          continue;
        f << "| " << ToString(m) << " |";
        double sel = 0;
        int n = 0;
        for (const auto& v : options.variants)
          for (const char* c : {"light", "dense"}) {
            const BenchCell* x = cell(m, v.name, c);
            const double paper = PaperSuccessRate(m, v.name, c);
            f << ' ' << (x && x->attempts ? Percent(x->rate()) : std::string("-"));
            if (x) f << " (" << x->successes << "/" << x->attempts << ")";
            if (paper >= 0) f << " [" << Percent(paper) << "]";
            f << " |";
            if (x && x->attempts) {
              sel += x->mean_selection_s * x->attempts;
              n += x->attempts;
            }
          }
        const double paper_t = PaperSelectionTime(m);
        f << ' ' << std::fixed << std::setprecision(3) << (n ? sel / n : 0.0) << " s";
        if (paper_t >= 0) f << " [" << std::setprecision(2) << paper_t << " s]";
        f.unsetf(std::ios::floatfield);
        f << " |\n";
      }
      f << "\nThe paper's top-down row is FC-GQ-CNN (4-DoF) and its random row has no k/second-sight "
           "variants.\n";
    } else {
      f << "| Method | variant | success rate | percent cleared | attempts | mean selection time |\n"
           "|---|---|---|---|---|---|\n";
      for (const auto& x : result.cells)
        f << "| " << ToString(x.method) << " | " << x.variant << " | " << Percent(x.rate()) << " ("
          << x.successes << "/" << x.attempts << ") | "
          << Percent(x.objects ? double(x.cleared) / x.objects : 0.0) << " (" << x.cleared << "/"
          << x.objects << ") | " << x.attempts << " | " << std::fixed << std::setprecision(3)
          << x.mean_selection_s << " s |\n";
      f.unsetf(std::ios::floatfield);
    }
    // Outcome breakdown.
    f << "\nOutcomes per method, variant and condition:\n\n"
         "| Method | variant | condition | attempts | success | plan_failed | pregrasp_collision | "
         "nothing_held | mean attempt time |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& x : result.cells) {
      std::map<Outcome, int> count;
      for (const auto& a : result.attempts)
        if (a.method == x.method && a.variant == x.variant && a.condition == x.condition)
          ++count[a.record.outcome];
      f << "| " << ToString(x.method) << " | " << x.variant << " | " << x.condition << " | "
        << x.attempts << " | " << count[Outcome::kSuccess] << " | " << count[Outcome::kPlanFailed]
        << " | " << count[Outcome::kPregraspCollision] << " | " << count[Outcome::kNothingHeld]
        << " | " << std::fixed << std::setprecision(2) << x.mean_attempt_s << " s |\n";
      f.unsetf(std::ios::floatfield);
    }
    f << "\nPictures (overview camera, planned grasp as a translucent green gripper, wrist depth "
         "frame inset):\n\n";
    for (const auto& a : result.attempts)
      if (!a.picture.empty()) f << "- [" << a.picture << "](" << a.picture << ")\n";
  }
  return result;
}

}  // namespace gads::sim
