// Mesh objects at their real scale (docs/simulation.md, "Objects"): the
// --objects folder layouts, object.yaml / mass.txt, convex-volume masses,
// rescaling, errors, mixed sets, the ycb-dev set in the world and visual
// meshes in the depth render.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "gads/core/check.h"
#include "gads/sim/attempt.h"
#include "gads/sim/objects.h"
#include "gads/sim/renderer.h"
#include "gads/sim/world.h"
#include "test_util.h"

namespace gads::sim {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

/// The shared ycb-dev folder (env GADS_YCB_DEV_DIR overrides the build's).
std::string YcbDevDir() {
  if (const char* env = std::getenv("GADS_YCB_DEV_DIR")) return env;
  return GADS_YCB_DEV_DIR;
}

#define SKIP_WITHOUT_YCB_DEV()                                                       \
  if (!fs::is_directory(YcbDevDir()))                                                \
    GTEST_SKIP() << "ycb-dev not found at " << YcbDevDir()                           \
                 << " (../shared/data/objects/ycb-dev; set GADS_YCB_DEV_DIR)"

/// A fresh empty folder under the test's temp dir.
std::string FreshDir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/sim_objects_test/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Writes an axis-aligned box [lo, hi] as an OBJ file (plus `extra` vertices).
void WriteBoxObj(const std::string& path, Eigen::Vector3d lo, Eigen::Vector3d hi,
                 const std::vector<Eigen::Vector3d>& extra = {}) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream f(path);
  for (int i = 0; i < 8; ++i)
    f << "v " << (i & 1 ? hi.x() : lo.x()) << ' ' << (i & 2 ? hi.y() : lo.y()) << ' '
      << (i & 4 ? hi.z() : lo.z()) << "\n";
  for (const auto& v : extra) f << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  const int faces[12][3] = {{1, 3, 2}, {2, 3, 4}, {5, 6, 7}, {6, 8, 7}, {1, 2, 5}, {2, 6, 5},
                            {3, 7, 4}, {4, 7, 8}, {1, 5, 3}, {3, 5, 7}, {2, 4, 6}, {4, 8, 6}};
  for (const auto& t : faces) f << "f " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
}

/// Writes `text` to `path`.
void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

/// A 4 cm cube with its corner at `lo`.
void WriteCube(const std::string& path, Eigen::Vector3d lo = Eigen::Vector3d::Zero()) {
  WriteBoxObj(path, lo, lo + Eigen::Vector3d::Constant(0.04));
}

/// Writes a 4 cm cube at the origin as a binary STL file.
void WriteCubeStl(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  const char header[80] = "gads test cube";
  f.write(header, 80);
  const std::uint32_t n = 12;
  f.write(reinterpret_cast<const char*>(&n), 4);
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : faces) {
    float data[12] = {0};  // normal (left 0: MuJoCo recomputes), 3 vertices
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) data[3 + 3 * k + a] = (t[k] >> a) & 1 ? 0.04f : 0.0f;
    f.write(reinterpret_cast<const char*>(data), sizeof(data));
    const std::uint16_t attributes = 0;
    f.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}

/// Expects `message` to contain every one of `parts`.
void ExpectMentions(const std::string& message, const std::vector<std::string>& parts) {
  for (const auto& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message << "\n  lacks: " << p;
}

/// The box of body i's geoms of `group` (-1: any) in its body frame, from the
/// compiled model (mesh vertices through each geom's pose).
Eigen::AlignedBox3d BodyBox(const World& world, int i, int group) {
  const mjModel* m = world.model();
  const int body = mj_name2id(m, mjOBJ_BODY, ("obj_" + std::to_string(i)).c_str());
  Eigen::AlignedBox3d box;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || (group >= 0 && m->geom_group[g] != group)) continue;
    EXPECT_EQ(m->geom_type[g], mjGEOM_MESH);
    const Eigen::Vector3d pos(m->geom_pos + 3 * g);
    const Eigen::Quaterniond q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2],
                               m->geom_quat[4 * g + 3]);
    const int mesh = m->geom_dataid[g];
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      box.extend(pos + q * Eigen::Vector3d(p[0], p[1], p[2]));
    }
  }
  return box;
}

/// Lowest point of object i's collision geoms in W [m].
double LowestPoint(const World& world, int i, int collision_group) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  const int body = mj_name2id(m, mjOBJ_BODY, ("obj_" + std::to_string(i)).c_str());
  double z = 1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_group[g] != collision_group) continue;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const int mesh = m->geom_dataid[g];
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      z = std::min(z, d->geom_xpos[3 * g + 2] + R.row(2).dot(Eigen::Vector3d(p[0], p[1], p[2])));
    }
  }
  return z;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Bounding-box sizes of ycb-dev [m]: as printed in its README (rounded to
/// the centimetre or millimetre) and as measured from the collision/*.obj
/// vertex lines (0.1 mm).
struct YcbSize {
  double mass;              ///< mass.txt [kg]
  Eigen::Vector3d readme;   ///< README.md
  Eigen::Vector3d measured; ///< the collision pieces' box
};
const std::map<std::string, YcbSize>& YcbSizes() {
  static const std::map<std::string, YcbSize> sizes = {
      {"YcbBanana", {0.066, {0.19, 0.08, 0.04}, {0.1922, 0.0798, 0.0395}}},
      {"YcbChipsCan", {0.205, {0.079, 0.079, 0.24}, {0.0786, 0.0786, 0.2416}}},
      {"YcbCrackerBox", {0.411, {0.06, 0.16, 0.21}, {0.0616, 0.1575, 0.2068}}},
      {"YcbGelatinBox", {0.097, {0.07, 0.07, 0.09}, {0.0725, 0.0693, 0.0874}}},
      {"YcbMasterChefCan", {0.404, {0.10, 0.10, 0.14}, {0.0994, 0.0994, 0.1409}}},
      {"YcbMediumClamp", {0.059, {0.09, 0.08, 0.03}, {0.0870, 0.0774, 0.0286}}},
      {"YcbPear", {0.049, {0.07, 0.10, 0.07}, {0.0664, 0.1039, 0.0660}}},
      {"YcbTennisBall", {0.058, {0.063, 0.063, 0.063}, {0.0629, 0.0639, 0.0631}}},
  };
  return sizes;
}

TEST(SimObjects, YcbDevLoadsAtRealScaleWithItsMasses) {
  SKIP_WITHOUT_YCB_DEV();
  auto t0 = std::chrono::steady_clock::now();
  const auto objects = LoadMeshObjects(YcbDevDir(), MeshObjectOptions{});
  const double load_s = Seconds(t0);
  ASSERT_EQ(objects.size(), 8u);
  t0 = std::chrono::steady_clock::now();
  World world(SimConfig{}, GripperConfig{}, objects);
  const double compile_s = Seconds(t0);
  std::printf("ycb-dev: LoadMeshObjects %.3f s, World (MuJoCo compile) %.3f s\n", load_s, compile_s);
  RecordProperty("ycb_load_ms", static_cast<int>(1000 * load_s));
  RecordProperty("ycb_compile_ms", static_cast<int>(1000 * compile_s));
  for (int i = 0; i < 8; ++i) {
    const auto& o = objects[i];
    ASSERT_EQ(o.name.rfind("user_", 0), 0u) << o.name;
    const std::string folder = o.name.substr(5);
    ASSERT_TRUE(YcbSizes().count(folder)) << o.name;
    const YcbSize& want = YcbSizes().at(folder);
    EXPECT_DOUBLE_EQ(o.mass, want.mass) << o.name;
    const int b = mj_name2id(world.model(), mjOBJ_BODY, ("obj_" + std::to_string(i)).c_str());
    EXPECT_NEAR(world.model()->body_mass[b], want.mass, 1e-9) << o.name;
    ASSERT_EQ(o.visual.size(), 1u) << o.name;
    for (const auto& p : o.pieces) EXPECT_EQ(p.mesh_scale, 1.0) << o.name;
    // Real scale, centred on the collision pieces' box.
    const Eigen::AlignedBox3d box = BodyBox(world, i, 2);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(box.sizes()[k], want.measured[k], 0.002) << o.name << " axis " << k;
      EXPECT_NEAR(box.sizes()[k], want.readme[k], 0.005) << o.name << " axis " << k << " (README)";
      EXPECT_NEAR(box.center()[k], 0.0, 1e-4) << o.name << " axis " << k;
    }
    EXPECT_LE(o.bounding_radius, 0.5 * box.sizes().norm() + 1e-6) << o.name;
    EXPECT_GE(o.bounding_radius, 0.5 * box.sizes().maxCoeff() - 1e-6) << o.name;
    // MuJoCo 2.2 builds convex hulls only for meshes that collide.
    const mjModel* m = world.model();
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != b) continue;
      EXPECT_EQ(m->mesh_graphadr[m->geom_dataid[g]] >= 0, m->geom_group[g] == 2) << o.name;
    }
    // The visual mesh covers about the same box (the cameras see the object).
    const Eigen::AlignedBox3d seen = BodyBox(world, i, 1);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(seen.sizes()[k], box.sizes()[k], 0.012) << o.name;
  }
}

TEST(SimObjects, YcbDevObjectsSettleAndStayOnTheTable) {
  SKIP_WITHOUT_YCB_DEV();
  const auto objects = LoadMeshObjects(YcbDevDir(), MeshObjectOptions{});
  World world(SimConfig{}, GripperConfig{}, objects);
  for (int i = 0; i < world.num_objects(); ++i) {
    const Eigen::Vector3d p(-0.36 + 0.24 * (i % 4), i < 4 ? -0.15 : 0.15,
                            0.5 * BodyBox(world, i, 2).sizes().z() + 0.005);
    world.SetObjectPose(i, MakePose(p, Eigen::Quaterniond::Identity()));
  }
  world.Forward();
  world.StepFor(1.0);
  for (int i = 0; i < world.num_objects(); ++i) {
    const std::string& name = objects[i].name;
    EXPECT_TRUE(world.OnTable(i)) << name;
    // MuJoCo 2.2 gives one contact per mesh-box pair: flat-bottomed meshes
    // keep jittering in place at up to ~1.5 cm/s (not drifting, see below).
    EXPECT_LT(world.ObjectSpeed(i), 0.02) << name;
    EXPECT_NEAR(LowestPoint(world, i, 2), 0.0, 0.003) << name << " rests on the table top";
  }
  // ... and stays there.
  std::vector<Eigen::Vector3d> before;
  for (int i = 0; i < world.num_objects(); ++i) before.push_back(world.ObjectPose(i).translation());
  world.StepFor(0.5);
  for (int i = 0; i < world.num_objects(); ++i) {
    EXPECT_TRUE(world.OnTable(i)) << objects[i].name;
    EXPECT_LT((world.ObjectPose(i).translation() - before[i]).norm(), 0.005) << objects[i].name;
  }
}

TEST(SimObjects, ObjectYamlOverridesMassFrictionScaleNameAndColour) {
  const std::string dir = FreshDir("yaml");
  WriteCube(dir + "/a/collision/part_0.obj");
  WriteText(dir + "/a/mass.txt", "0.2\n");
  WriteText(dir + "/a/object.yaml",
            "mass: 0.5\nfriction: 1.2\nscale: 0.5\nname: my_cube\nrgba: [0.1, 0.2, 0.3, 1]\n");
  WriteCube(dir + "/b/collision/part_0.obj");
  WriteText(dir + "/b/mass.txt", " .25 \n");
  WriteText(dir + "/b/object.yaml", "colour: [1, 0, 0]\n");
  const auto objects = LoadMeshObjects(dir, MeshObjectOptions{});
  ASSERT_EQ(objects.size(), 2u);
  const ObjectSpec& a = objects[0];
  EXPECT_EQ(a.name, "my_cube");
  EXPECT_DOUBLE_EQ(a.mass, 0.5);  // object.yaml wins over mass.txt
  EXPECT_DOUBLE_EQ(a.friction, 1.2);
  ASSERT_EQ(a.pieces.size(), 1u);
  EXPECT_DOUBLE_EQ(a.pieces[0].mesh_scale, 0.5);
  EXPECT_TRUE(a.pieces[0].pos.isApprox(Eigen::Vector3d::Constant(-0.01)));  // centred
  EXPECT_TRUE(a.rgba.isApprox(Eigen::Vector4f(0.1f, 0.2f, 0.3f, 1)));
  EXPECT_TRUE(a.visual.empty());
  const ObjectSpec& b = objects[1];
  EXPECT_EQ(b.name, "user_b");
  EXPECT_DOUBLE_EQ(b.mass, 0.25);  // mass.txt
  EXPECT_DOUBLE_EQ(b.friction, 0.8);
  EXPECT_DOUBLE_EQ(b.pieces[0].mesh_scale, 1.0);
  EXPECT_TRUE(b.rgba.isApprox(Eigen::Vector4f(1, 0, 0, 1)));
  World world(SimConfig{}, GripperConfig{}, objects);
  EXPECT_NEAR(BodyBox(world, 0, 1).sizes().maxCoeff(), 0.02, 1e-6);  // scale 0.5
  const int geom = world.model()->body_geomadr[mj_name2id(world.model(), mjOBJ_BODY, "obj_0")];
  EXPECT_DOUBLE_EQ(world.model()->geom_friction[3 * geom], 1.2);
}

TEST(SimObjects, DensityTimesConvexVolumeGivesTheMass) {
  const std::string dir = FreshDir("density");
  // A 4 cm cube away from the origin, with points inside it (not on its hull).
  WriteBoxObj(dir + "/cube/collision/part_0.obj", {1, 2, 3}, {1.04, 2.04, 3.04},
              {{1.02, 2.02, 3.02}, {1.01, 2.03, 3.005}});
  // Two pieces: a 4 cm cube and a tetrahedron of legs 3 cm (loose-piece layout).
  WriteCube(dir + "/two/a.obj");
  WriteText(dir + "/two/b.obj",
            "v 0 0 0.04\nv 0.03 0 0.04\nv 0 0.03 0.04\nv 0 0 0.07\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  WriteCubeStl(dir + "/loose.stl");  // a loose binary STL file: the 4 cm cube
  const double density = 500.0;
  const auto objects = LoadMeshObjects(dir, MeshObjectOptions{density, 0.0});
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0].name, "user_cube");
  EXPECT_EQ(objects[1].name, "user_loose");
  EXPECT_EQ(objects[2].name, "user_two");
  EXPECT_NEAR(objects[0].mass, density * 6.4e-5, 0.01 * density * 6.4e-5);
  EXPECT_NEAR(objects[1].mass, density * 6.4e-5, 0.01 * density * 6.4e-5);
  const double tetra = 0.03 * 0.03 * 0.03 / 6;
  EXPECT_NEAR(objects[2].mass, density * (6.4e-5 + tetra), 0.01 * density * 6.4e-5);
  // Centred on the pieces' box; the bounding sphere holds the cube's corners.
  EXPECT_TRUE(objects[0].pieces[0].pos.isApprox(-Eigen::Vector3d(1.02, 2.02, 3.02)));
  EXPECT_NEAR(objects[0].bounding_radius, 0.02 * std::sqrt(3.0), 1e-9);
  World world(SimConfig{}, GripperConfig{}, objects);
  const int b = mj_name2id(world.model(), mjOBJ_BODY, "obj_0");
  EXPECT_NEAR(world.model()->body_mass[b], objects[0].mass, 1e-12);
  EXPECT_TRUE(BodyBox(world, 0, 1).center().isZero(1e-5));
  world.SetObjectPose(0, MakePose({0, 0, 0.03}, Eigen::Quaterniond::Identity()));
  world.Forward();
  world.StepFor(0.5);
  EXPECT_NEAR(world.ObjectPose(0).translation().z(), 0.02, 0.002);  // rests on its face
}

/// Appends the 8 corners and 12 triangles of box [lo, hi] as OBJ shape `name`
/// (vertex numbers continue after `first` - 1 earlier vertices).
void AppendObjBox(std::ofstream& f, const std::string& name, int first, Eigen::Vector3d lo,
                  Eigen::Vector3d hi) {
  f << "o " << name << "\n";
  for (int i = 0; i < 8; ++i)
    f << "v " << (i & 1 ? hi.x() : lo.x()) << ' ' << (i & 2 ? hi.y() : lo.y()) << ' '
      << (i & 4 ? hi.z() : lo.z()) << "\nvt 0 0\n";
  const int faces[12][3] = {{1, 3, 2}, {2, 3, 4}, {5, 6, 7}, {6, 8, 7}, {1, 2, 5}, {2, 6, 5},
                            {3, 7, 4}, {4, 7, 8}, {1, 5, 3}, {3, 5, 7}, {2, 4, 6}, {4, 8, 6}};
  for (const auto& t : faces)
    f << "f " << first + t[0] - 1 << "/1 " << first + t[1] - 1 << "/1 " << first + t[2] - 1 << "/1\n";
}

TEST(SimObjects, ObjFilesWithSeveralShapesKeepEveryShape) {
  // MuJoCo 2.2 loads only an OBJ's first shape: two 4 cm cubes 10 cm apart
  // in one collision file and in the visual file must both be there.
  const std::string dir = FreshDir("shapes");
  fs::create_directories(dir + "/pair/collision");
  for (const char* name : {"/pair/collision/hulls.obj", "/pair/visual.obj"}) {
    std::ofstream f(dir + name);
    AppendObjBox(f, "left", 1, {0, 0, 0}, {0.04, 0.04, 0.04});
    AppendObjBox(f, "right", 9, {0.10, 0, 0}, {0.14, 0.04, 0.04});
  }
  const auto objects = LoadMeshObjects(dir, MeshObjectOptions{});
  ASSERT_EQ(objects.size(), 1u);
  ASSERT_EQ(objects[0].pieces.size(), 2u);  // one convex piece per shape
  ASSERT_EQ(objects[0].visual.size(), 1u);
  EXPECT_EQ(objects[0].visual[0].faces.size(), 24u);
  EXPECT_NEAR(objects[0].mass, 400.0 * 2 * 6.4e-5, 1e-6);  // two cubes, not their hull
  World world(SimConfig{}, GripperConfig{}, objects);
  for (int group : {1, 2}) {
    const Eigen::AlignedBox3d box = BodyBox(world, 0, group);
    EXPECT_NEAR(box.sizes().x(), 0.14, 1e-6) << "group " << group;
    EXPECT_NEAR(box.center().x(), 0.0, 1e-6) << "group " << group;
  }
}

TEST(SimObjects, RescaleOptionScalesTheLargestExtent) {
  EXPECT_EQ(SimConfig{}.object_rescale_to, 0.0);  // real scale by default
  const std::string dir = FreshDir("rescale");
  WriteBoxObj(dir + "/block.obj", {10, 10, 10}, {12, 11, 11});  // 2 x 1 x 1 units
  WriteBoxObj(dir + "/fixed/collision/a.obj", {0, 0, 0}, {2, 1, 1});
  WriteText(dir + "/fixed/object.yaml", "scale: 0.01\n");  // object.yaml wins
  const auto objects = LoadMeshObjects(dir, MeshObjectOptions{400.0, 0.1});
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_DOUBLE_EQ(objects[0].pieces[0].mesh_scale, 0.05);  // largest extent 2 -> 10 cm
  EXPECT_NEAR(objects[0].mass, 400.0 * 0.1 * 0.05 * 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(objects[1].pieces[0].mesh_scale, 0.01);
  World world(SimConfig{}, GripperConfig{}, objects);
  EXPECT_NEAR(BodyBox(world, 0, 1).sizes().maxCoeff(), 0.1, 1e-6);
  EXPECT_NEAR(BodyBox(world, 1, 1).sizes().maxCoeff(), 0.02, 1e-6);
  // Without the option the same file is 2 m long.
  const auto real = LoadMeshObjects(dir, MeshObjectOptions{});
  EXPECT_DOUBLE_EQ(real[0].pieces[0].mesh_scale, 1.0);
}

TEST(SimObjects, BadInputsNameTheFileFieldAndLimit) {
  const std::string dir = FreshDir("errors");
  const MeshObjectOptions opt;
  auto load = [&](const std::string& d) { return [d, opt] { LoadMeshObjects(d, opt); }; };
  ExpectMentions(ErrorOf(load(dir + "/missing")), {dir + "/missing", "not a directory"});
  fs::create_directories(dir + "/empty/unrelated");
  ExpectMentions(ErrorOf(load(dir + "/empty")), {dir + "/empty", "no .obj or .stl"});
  fs::create_directories(dir + "/nocoll/obj/collision");
  ExpectMentions(ErrorOf(load(dir + "/nocoll")), {"obj/collision", "no .obj or .stl"});
  WriteText(dir + "/badmesh/x/collision/p.obj", "v 0 0 0\nv 1 zero 0\n");
  ExpectMentions(ErrorOf(load(dir + "/badmesh")), {"collision/p.obj", "malformed vertex", "1 zero 0"});
  WriteText(dir + "/asciistl/x.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n");
  ExpectMentions(ErrorOf(load(dir + "/asciistl")), {"x.stl", "binary STL"});
  WriteText(dir + "/fewverts/x.obj", "v 0 0 0\nv 1 0 0\n");
  ExpectMentions(ErrorOf(load(dir + "/fewverts")), {"x.obj", "2 vertices", ">= 4"});
  WriteCube(dir + "/badvisual/x/collision/p.obj");
  WriteText(dir + "/badvisual/x/visual.obj", "v 0 0 0\n");
  ExpectMentions(ErrorOf(load(dir + "/badvisual")), {"x/visual.obj", "1 vertices", ">= 4"});
  WriteCube(dir + "/badmass/x/collision/p.obj");
  WriteText(dir + "/badmass/x/mass.txt", "heavy\n");
  ExpectMentions(ErrorOf(load(dir + "/badmass")), {"x/mass.txt", "mass", "heavy", "one number"});
  WriteText(dir + "/badmass/x/mass.txt", "-0.3\n");
  ExpectMentions(ErrorOf(load(dir + "/badmass")), {"x/mass.txt", "mass = -0.3", "> 0"});
  WriteText(dir + "/badmass/x/mass.txt", "0.3 0.4\n");
  ExpectMentions(ErrorOf(load(dir + "/badmass")), {"x/mass.txt", "one number"});
  WriteCube(dir + "/yaml/x/collision/p.obj");
  const std::string yaml = dir + "/yaml/x/object.yaml";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"weight: 1\n", {"unknown key", "weight"}},
      {"mass: -2\n", {"mass = -2", "> 0"}},
      {"friction: slippery\n", {"friction", "expected a number", "slippery"}},
      {"scale: 0\n", {"scale = 0", "> 0"}},
      {"rgba: [1, 0, 0]\n", {"rgba", "3 numbers", "expected 4"}},
      {"colour: [1, 0, 2]\n", {"colour[2] = 2", "[0, 1]"}},
      {"rgba: [1, 0, 0, 1]\ncolour: [1, 0, 0]\n", {"rgba or colour"}},
      {"name: 'a b'\n", {"a b", "[A-Za-z0-9_-]"}},
  };
  for (const auto& [text, parts] : cases) {
    WriteText(yaml, text);
    std::vector<std::string> want = parts;
    want.push_back(yaml);
    ExpectMentions(ErrorOf(load(dir + "/yaml")), want);
  }
  ExpectMentions(ErrorOf([&] { LoadMeshObjects(dir + "/yaml", MeshObjectOptions{-1.0, 0.0}); }),
                 {"object_density = -1", "> 0"});
  ExpectMentions(ErrorOf([&] { LoadMeshObjects(dir + "/yaml", MeshObjectOptions{400.0, -0.1}); }),
                 {"object_rescale_to = -0.1", ">= 0"});
  SimConfig config;
  config.object_rescale_to = -1;
  std::string why;
  EXPECT_FALSE(config.IsValid(&why));
  ExpectMentions(why, {"object_rescale_to"});
}

TEST(SimObjects, MixingBuiltinAndFoldersGivesDistinctColours) {
  const std::string a = FreshDir("mix_a"), b = FreshDir("mix_b");
  for (const char* n : {"c1", "c2", "c3"}) WriteCube(a + "/" + n + "/collision/p.obj");
  WriteCube(a + "/c4/collision/p.obj");
  WriteText(a + "/c4/object.yaml", "rgba: [0.2, 0.2, 0.9, 1]\n");
  WriteCube(b + "/other.obj");
  const auto set = LoadObjectSets("builtin," + a + "," + b, MeshObjectOptions{});
  const size_t nb = BuiltinObjects().size();
  ASSERT_EQ(nb, 19u);
  ASSERT_EQ(set.size(), nb + 5);
  for (size_t i = 0; i < nb; ++i) {
    EXPECT_EQ(set[i].name, BuiltinObjects()[i].name);
    EXPECT_TRUE(set[i].rgba.isApprox(BuiltinObjects()[i].rgba)) << set[i].name;
  }
  EXPECT_EQ(set[nb + 3].name, "user_c4");
  EXPECT_TRUE(set[nb + 3].rgba.isApprox(Eigen::Vector4f(0.2f, 0.2f, 0.9f, 1)));  // user colour wins
  EXPECT_EQ(set[nb + 4].name, "user_other");
  for (size_t i = 0; i < set.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const float d = (set[i].rgba.head<3>() - set[j].rgba.head<3>()).norm();
      EXPECT_GT(d, 0.04f) << set[i].name << " vs " << set[j].name;
      if (i >= nb && i != nb + 3) {
        EXPECT_GE(d, 0.3f) << set[i].name << " vs " << set[j].name;
      }
    }
  // Palette colours are fixed: the same list gives the same colours.
  const auto again = LoadObjectSets("builtin," + a + "," + b, MeshObjectOptions{});
  for (size_t i = 0; i < set.size(); ++i) EXPECT_TRUE(again[i].rgba.isApprox(set[i].rgba));
  // Only the folders: 5 objects, distinct colours too.
  const auto only = LoadObjectSets(a + "," + b, MeshObjectOptions{});
  ASSERT_EQ(only.size(), 5u);
  World world(SimConfig{}, GripperConfig{}, set);
  EXPECT_EQ(world.num_objects(), static_cast<int>(nb + 5));
  // Errors: a name twice, an empty entry.
  ExpectMentions(ErrorOf([&] { LoadObjectSets("builtin,builtin", MeshObjectOptions{}); }),
                 {"cracker_box", "builtin", "already used"});
  ExpectMentions(ErrorOf([&] { LoadObjectSets(a + "," + a, MeshObjectOptions{}); }),
                 {"user_c1", a, "already used"});
  ExpectMentions(ErrorOf([&] { LoadObjectSets("builtin,," + a, MeshObjectOptions{}); }),
                 {"empty entry"});
}

TEST(SimObjects, DepthRenderSeesTheVisualMeshNotTheCollisionPieces) {
  // Collision: a flat 8 x 8 x 4 cm slab; visual: a 2 x 2 x 8 cm post that
  // starts at the slab's bottom (the slab is invisible, the post has no contacts).
  const std::string dir = FreshDir("visual");
  WriteBoxObj(dir + "/post/collision/slab.obj", {-0.04, -0.04, 0}, {0.04, 0.04, 0.04});
  WriteBoxObj(dir + "/post/visual.obj", {-0.01, -0.01, 0}, {0.01, 0.01, 0.08});
  SimConfig config;
  const auto objects = LoadMeshObjects(dir, MeshObjectOptions{});
  ASSERT_EQ(objects.size(), 1u);
  ASSERT_EQ(objects[0].visual.size(), 1u);
  World world(config, GripperConfig{}, objects);
  world.SetObjectPose(0, MakePose({0, 0, 0.021}, Eigen::Quaterniond::Identity()));
  world.Forward();
  world.StepFor(0.3);
  // Rests on the slab (MuJoCo 2.2 gives one mesh-box contact: ~2.5 mm deep).
  const double z_body = world.ObjectPose(0).translation().z();
  EXPECT_NEAR(z_body, 0.02, 0.004);
  Renderer renderer(&world);
  Pose X_WC;
  const DepthImage image = Capture(&world, &renderer, TopViewCameraPose(config.attempt), nullptr, &X_WC);
  const double h = X_WC.translation().z();
  const auto& K = config.camera.intrinsics;
  // Pixel of a table point (x, y) on the object's top view.
  auto pixel_depth = [&](double x, double y, double top) {
    const double z = h - top;
    const double u = K.cx + K.fx * x / z, v = K.cy - K.fy * y / z;
    return std::make_pair(static_cast<double>(image.depth.at<float>(std::lround(v), std::lround(u))),
                          RayDepth(world, u, v));
  };
  const double top = z_body + 0.06;  // the post's top
  const auto post = pixel_depth(0, 0, top);
  EXPECT_NEAR(post.first, h - top, 1e-3) << "the visual post";
  EXPECT_NEAR(post.second, h - top, 1e-3) << "mj_ray sees the visual post";
  const auto slab = pixel_depth(0.03, 0.03, 0.0);
  EXPECT_NEAR(slab.first, h, 2e-3) << "the collision slab is not rendered";
  EXPECT_NEAR(slab.second, h, 2e-3) << "mj_ray skips the collision slab";
}

TEST(SimObjects, TallObjectsAreNotClippedByTheNearPlaneInLargeWorlds) {
  // A 30 cm post among 20 other objects: the drop table of a large world
  // makes MuJoCo's stat.extent several metres, and the renderer's near plane
  // (vis.map.znear x extent) used to lie 0.36 m from the camera, cutting the
  // post's top off the depth image at 0.19 m above the table.
  const std::string dir = FreshDir("tall");
  WriteBoxObj(dir + "/post/collision/post.obj", {-0.03, -0.03, 0}, {0.03, 0.03, 0.30});
  auto objects = LoadMeshObjects(dir, MeshObjectOptions{});
  ASSERT_EQ(objects.size(), 1u);
  for (int i = 0; i < 20; ++i) objects.push_back(BuiltinObjects()[i % BuiltinObjects().size()]);
  SimConfig config;
  World world(config, GripperConfig{}, objects);
  EXPECT_GT(world.model()->stat.extent, 2.0) << "the case this test is about: a large world";
  EXPECT_NEAR(world.model()->vis.map.znear * world.model()->stat.extent, config.camera.z_near, 1e-6);
  EXPECT_NEAR(world.model()->vis.map.zfar * world.model()->stat.extent, config.camera.z_far, 1e-5);
  world.SetObjectPose(0, MakePose({0, 0, 0.15}, Eigen::Quaterniond::Identity()));
  world.Forward();
  Renderer renderer(&world);
  Pose X_WC;
  const DepthImage image = Capture(&world, &renderer, TopViewCameraPose(config.attempt), nullptr, &X_WC);
  const auto& K = config.camera.intrinsics;
  const int u = static_cast<int>(std::lround(K.cx)), v = static_cast<int>(std::lround(K.cy));
  const double top = 0.30;  // body at the box centre 0.15, half height 0.15
  ASSERT_GT(X_WC.translation().z() - top, config.camera.min_depth);
  EXPECT_NEAR(image.depth.at<float>(v, u), X_WC.translation().z() - top, 2e-3) << "the post's top";
  EXPECT_NEAR(RayDepth(world, u, v), X_WC.translation().z() - top, 2e-3);
}

}  // namespace
}  // namespace gads::sim
