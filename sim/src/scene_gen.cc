#include "gads/sim/scene_gen.h"

#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include <yaml-cpp/yaml.h>

#include "gads/core/check.h"

namespace gads::sim {
namespace {

int DefaultCount(const SceneGenConfig& c, Clutter k) {
  return k == Clutter::kLight ? c.light_objects : k == Clutter::kDense ? c.dense_objects : 5;
}

}  // namespace

const char* ToString(Clutter c) {
  switch (c) {
    case Clutter::kLight: return "light";
    case Clutter::kDense: return "dense";
    case Clutter::kPile: return "pile";
  }
  return "?";
}

Clutter ParseClutter(const std::string& name) {
  if (name == "light") return Clutter::kLight;
  if (name == "dense") return Clutter::kDense;
  if (name == "pile") return Clutter::kPile;
  GADS_THROW("clutter '" << name << "': expected light, dense or pile");
}

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t SceneSeed(const SceneRequest& r) {
  std::uint64_t h = SplitMix64(r.seed);
  for (char c : r.protocol) h = SplitMix64(h ^ static_cast<unsigned char>(c));
  h = SplitMix64(h ^ (static_cast<std::uint64_t>(r.clutter) + 1));
  return SplitMix64(h ^ static_cast<std::uint64_t>(r.index));
}

std::unique_ptr<World> GenerateScene(const SimConfig& config, const GripperConfig& gripper,
                                     const std::vector<ObjectSpec>& catalogue,
                                     const SceneRequest& request, SceneSpec* spec) {
  GADS_THROW_UNLESS(!catalogue.empty(), "scene: empty object set");
  GADS_THROW_UNLESS(request.index >= 0, "scene index = " << request.index << " must be >= 0");
  GADS_THROW_UNLESS(request.num_objects >= 0,
                    "scene num_objects = " << request.num_objects << " must be >= 0");
  const auto& sc = config.scenes;
  const int n = request.num_objects > 0 ? request.num_objects : DefaultCount(sc, request.clutter);
  std::mt19937_64 rng(SceneSeed(request));
  std::uniform_int_distribution<size_t> pick(0, catalogue.size() - 1);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ObjectSpec> objects;
  SceneSpec out;
  out.request = request;
  for (int i = 0; i < n; ++i) {
    objects.push_back(catalogue[pick(rng)]);
    out.objects.push_back(objects.back().name);
  }
  auto world = std::make_unique<World>(config, gripper, objects);
  const double radius = request.clutter == Clutter::kLight ? sc.light_radius
                        : request.clutter == Clutter::kDense ? sc.dense_radius
                                                             : 0.5 * sc.dense_radius;
  const double t0 = world->time();
  if (sc.fast_settle) world->UseSettlingPhysics(true);
  // The gripper waits far above while the objects drop.
  Pose away = world->GripperPose();
  away.translation().z() += 3.0;
  world->TeleportGripper(away);
  for (int i = 0; i < n; ++i) {
    // Top of the pile so far (objects still in flight do not count).
    double top = 0;
    for (int j = 0; j < i; ++j)
      if (world->OnTable(j) && world->ObjectSpeed(j) < 0.3)
        top = std::max(top, world->ObjectPose(j).translation().z() + objects[j].bounding_radius);
    const double r = radius * std::sqrt(uni(rng)), a = 2 * M_PI * uni(rng);
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    q.normalize();
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a),
                            top + sc.drop_height + objects[i].bounding_radius);
    world->SetObjectPose(i, MakePose(p, q));
    world->StepFor(sc.drop_interval);
  }
  world->Settle(sc.settle_speed, sc.max_settle_time);
  if (sc.fast_settle) {
    // Settle again with the grasp physics: the saved poses rest under it.
    world->UseSettlingPhysics(false);
    world->Settle(sc.settle_speed, 0.2 * sc.max_settle_time);
  }
  world->RemoveFallenObjects();
  out.settle_time = world->time() - t0;
  for (int i = 0; i < n; ++i)
  {
    if (!world->OnTable(i)) {
      out.poses.push_back(std::nullopt);
      continue;
    }
    Placement pl;
    world->GetObjectQpos(i, &pl.position, &pl.quaternion_wxyz);
    out.poses.push_back(pl);
  }
  ResetScene(out, world.get());
  if (spec) *spec = out;
  return world;
}

void ResetScene(const SceneSpec& spec, World* world) {
  GADS_THROW_UNLESS(world && world->num_objects() == static_cast<int>(spec.poses.size()),
                    "scene: world has " << (world ? world->num_objects() : 0) << " objects, scene "
                                        << spec.poses.size());
  world->Reset();
  for (size_t i = 0; i < spec.poses.size(); ++i)
    if (spec.poses[i])
      world->SetObjectQpos(static_cast<int>(i), spec.poses[i]->position,
                           spec.poses[i]->quaternion_wxyz);
  world->Forward();
}

std::unique_ptr<World> LoadScene(const SimConfig& config, const GripperConfig& gripper,
                                 const std::vector<ObjectSpec>& catalogue, const SceneSpec& spec) {
  GADS_THROW_UNLESS(spec.objects.size() == spec.poses.size(),
                    "scene: " << spec.objects.size() << " objects but " << spec.poses.size()
                              << " poses");
  std::vector<ObjectSpec> objects;
  for (const auto& name : spec.objects) objects.push_back(FindObject(name, catalogue));
  auto world = std::make_unique<World>(config, gripper, objects);
  ResetScene(spec, world.get());
  return world;
}

void SaveSceneFile(const SceneSpec& spec, const std::string& path) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  e << YAML::Key << "protocol" << YAML::Value << spec.request.protocol;
  e << YAML::Key << "clutter" << YAML::Value << ToString(spec.request.clutter);
  e << YAML::Key << "index" << YAML::Value << spec.request.index;
  e << YAML::Key << "seed" << YAML::Value << spec.request.seed;
  e << YAML::Key << "num_objects" << YAML::Value << spec.request.num_objects;
  e << YAML::Key << "settle_time" << YAML::Value << spec.settle_time;
  e << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (size_t i = 0; i < spec.objects.size(); ++i) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << spec.objects[i];
    if (spec.poses[i]) {
      const Placement& pl = *spec.poses[i];
      e << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int k = 0; k < 3; ++k) e << pl.position[k];
      e << YAML::EndSeq << YAML::Key << "quaternion_wxyz" << YAML::Value << YAML::Flow
        << YAML::BeginSeq;
      for (int k = 0; k < 4; ++k) e << pl.quaternion_wxyz[k];
      e << YAML::EndSeq;
    } else {
      e << YAML::Key << "fell_off" << YAML::Value << true;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  std::ofstream f(path);
  GADS_THROW_UNLESS(f, path << ": cannot write scene file");
  f << e.c_str() << "\n";
}

SceneSpec LoadSceneFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    GADS_THROW(path << ": cannot read scene file: " << e.what());
  }
  SceneSpec s;
  try {
    s.request.protocol = root["protocol"].as<std::string>();
    s.request.clutter = ParseClutter(root["clutter"].as<std::string>());
    s.request.index = root["index"].as<int>();
    s.request.seed = root["seed"].as<std::uint64_t>();
    s.request.num_objects = root["num_objects"].as<int>(0);
    s.settle_time = root["settle_time"].as<double>(0.0);
    GADS_THROW_UNLESS(root["objects"].IsSequence(), path << ": objects: expected a list");
    for (const auto& o : root["objects"]) {
      s.objects.push_back(o["name"].as<std::string>());
      if (o["position"]) {
        const auto p = o["position"].as<std::vector<double>>();
        const auto q = o["quaternion_wxyz"].as<std::vector<double>>();
        GADS_THROW_UNLESS(p.size() == 3 && q.size() == 4,
                          path << ": object " << s.objects.back()
                               << ": position needs 3 and quaternion_wxyz 4 numbers");
        Placement pl;
        pl.position = Eigen::Vector3d(p[0], p[1], p[2]);
        pl.quaternion_wxyz = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
        GADS_THROW_UNLESS(std::abs(pl.quaternion_wxyz.norm() - 1) < 1e-6,
                          path << ": object " << s.objects.back()
                               << ": quaternion_wxyz must have unit norm");
        s.poses.push_back(pl);
      } else {
        s.poses.push_back(std::nullopt);
      }
    }
  } catch (const YAML::Exception& e) {
    GADS_THROW(path << ": malformed scene file: " << e.what());
  }
  return s;
}

}  // namespace gads::sim
