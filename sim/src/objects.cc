#include "gads/sim/objects.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "gads/core/check.h"
#include "gads/yaml/yaml_io.h"

namespace gads::sim {
namespace {

using Type = ObjectPiece::Type;
constexpr double kPi = 3.14159265358979323846;

ObjectPiece Box(double x, double y, double z, Eigen::Vector3d pos = Eigen::Vector3d::Zero(),
                Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  ObjectPiece p;
  p.type = Type::kBox;
  p.size = {x / 2, y / 2, z / 2};
  p.pos = pos;
  p.quat = q;
  return p;
}
ObjectPiece Cylinder(double radius, double length, Eigen::Vector3d pos = Eigen::Vector3d::Zero(),
                     Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  ObjectPiece p;
  p.type = Type::kCylinder;
  p.size = {radius, length / 2, 0};
  p.pos = pos;
  p.quat = q;
  return p;
}
ObjectPiece Capsule(double radius, double length, Eigen::Vector3d pos = Eigen::Vector3d::Zero(),
                    Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  ObjectPiece p = Cylinder(radius, length, pos, q);
  p.type = Type::kCapsule;
  return p;
}
ObjectPiece Sphere(double radius, Eigen::Vector3d pos = Eigen::Vector3d::Zero()) {
  ObjectPiece p;
  p.type = Type::kSphere;
  p.size = {radius, 0, 0};
  p.pos = pos;
  return p;
}
/// A convex prism: the polygon `xy` (counter-clockwise) extruded along z.
ObjectPiece Prism(const std::vector<Eigen::Vector2d>& xy, double height) {
  ObjectPiece p;
  p.type = Type::kMesh;
  for (double z : {-height / 2, height / 2})
    for (const auto& q : xy) p.vertices.emplace_back(q.x(), q.y(), z);
  return p;
}
Eigen::Quaterniond AboutZ(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }
Eigen::Quaterniond AboutY(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY())); }

/// Extent of a piece from its centre [m] (conservative).
double PieceRadius(const ObjectPiece& p) {
  switch (p.type) {
    case Type::kBox: return p.size.norm();
    case Type::kCylinder: return std::hypot(p.size.x(), p.size.y());
    case Type::kCapsule: return p.size.x() + p.size.y();
    case Type::kSphere: return p.size.x();
    case Type::kMesh: {
      double r = 0;
      for (const auto& v : p.vertices) r = std::max(r, (p.mesh_scale * v).norm());
      return r;
    }
  }
  return 0;
}

ObjectSpec Finish(ObjectSpec s) {
  s.bounding_radius = 0;
  for (const auto& p : s.pieces) s.bounding_radius = std::max(s.bounding_radius, p.pos.norm() + PieceRadius(p));
  return s;
}

ObjectSpec Make(const std::string& name, std::vector<ObjectPiece> pieces, double mass,
                double friction, Eigen::Vector4f rgba) {
  ObjectSpec s;
  s.name = name;
  s.pieces = std::move(pieces);
  s.mass = mass;
  s.friction = friction;
  s.rgba = rgba;
  return Finish(s);
}

/// A thin-walled open cylinder (walls of `n` boxes) with a bottom.
std::vector<ObjectPiece> OpenCylinder(double radius, double height, double wall, int n) {
  std::vector<ObjectPiece> pieces;
  const double chord = 2 * radius * std::tan(kPi / n) + wall;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    pieces.push_back(Box(wall, chord, height,
                         {(radius - wall / 2) * std::cos(a), (radius - wall / 2) * std::sin(a), 0},
                         AboutZ(a)));
  }
  pieces.push_back(Cylinder(radius - wall / 2, wall, {0, 0, -height / 2 + wall / 2}));
  return pieces;
}

std::vector<ObjectSpec> MakeBuiltins() {
  std::vector<ObjectSpec> v;
  // Cereal-box-like: graspable only across its 5 cm thickness.
  v.push_back(Make("cracker_box", {Box(0.14, 0.05, 0.19)}, 0.35, 0.7, {0.85f, 0.2f, 0.15f, 1}));
  // Mug: open cylinder with a handle.
  {
    auto p = OpenCylinder(0.04, 0.09, 0.006, 10);
    p.push_back(Box(0.012, 0.012, 0.06, {0.052, 0, 0}));
    p.push_back(Box(0.016, 0.012, 0.01, {0.044, 0, 0.025}));
    p.push_back(Box(0.016, 0.012, 0.01, {0.044, 0, -0.025}));
    v.push_back(Make("mug", p, 0.30, 0.8, {0.9f, 0.9f, 0.85f, 1}));
  }
  v.push_back(Make("soda_can", {Cylinder(0.033, 0.12)}, 0.35, 0.5, {0.75f, 0.1f, 0.1f, 1}));
  v.push_back(Make("bottle", {Cylinder(0.033, 0.16, {0, 0, -0.025}),
                              Cylinder(0.014, 0.05, {0, 0, 0.08})},
                   0.45, 0.6, {0.2f, 0.6f, 0.3f, 1}));
  // Bowl: a ring of tilted plates on a round base; graspable at the rim.
  {
    std::vector<ObjectPiece> p;
    const int n = 12;
    const double tilt = 0.7, plate = 0.055, r_mid = 0.055;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      p.push_back(Box(0.005, 2 * r_mid * std::tan(kPi / n) + 0.01, plate,
                      {r_mid * std::cos(a), r_mid * std::sin(a), 0.0},
                      AboutZ(a) * AboutY(-tilt)));
    }
    p.push_back(Cylinder(0.038, 0.006, {0, 0, -plate / 2 * std::cos(tilt)}));
    v.push_back(Make("bowl", p, 0.25, 0.7, {0.3f, 0.4f, 0.8f, 1}));
  }
  v.push_back(Make("ball", {Sphere(0.034)}, 0.15, 0.9, {0.9f, 0.8f, 0.1f, 1}));
  // Banana: capsules along an arc.
  {
    std::vector<ObjectPiece> p;
    const double R = 0.11, r = 0.017;
    const double a0 = -0.75, a1 = 0.75;
    const int n = 4;
    for (int i = 0; i < n; ++i) {
      const double a = a0 + (a1 - a0) * (i + 0.5) / n;
      const double len = R * (a1 - a0) / n;
      p.push_back(Capsule(r, len, {R * std::sin(a), R * std::cos(a) - R * 0.85, 0},
                          AboutZ(-a) * AboutY(kPi / 2)));
    }
    v.push_back(Make("banana", p, 0.12, 0.8, {0.95f, 0.85f, 0.2f, 1}));
  }
  // Book: graspable only across its thickness (from the side when flat).
  v.push_back(Make("book", {Box(0.13, 0.18, 0.03)}, 0.30, 0.7, {0.2f, 0.3f, 0.6f, 1}));
  v.push_back(Make("small_cube", {Box(0.04, 0.04, 0.04)}, 0.06, 0.8, {0.9f, 0.4f, 0.1f, 1}));
  v.push_back(Make("l_bracket", {Box(0.10, 0.03, 0.008, {0, 0, 0}),
                                 Box(0.008, 0.03, 0.06, {0.046, 0, 0.034})},
                   0.09, 0.6, {0.6f, 0.6f, 0.65f, 1}));
  v.push_back(Make("toothpaste", {Box(0.19, 0.045, 0.035)}, 0.12, 0.8, {0.95f, 0.95f, 0.95f, 1}));
  v.push_back(Make("marker", {Capsule(0.011, 0.12)}, 0.03, 0.7, {0.1f, 0.1f, 0.1f, 1}));
  v.push_back(Make("tuna_can", {Cylinder(0.038, 0.045)}, 0.18, 0.6, {0.6f, 0.6f, 0.7f, 1}));
  v.push_back(Make("brick", {Box(0.08, 0.05, 0.05)}, 0.20, 0.9, {0.7f, 0.3f, 0.2f, 1}));
  v.push_back(Make("mustard", {Box(0.085, 0.05, 0.15, {0, 0, -0.01}),
                               Cylinder(0.015, 0.03, {0, 0, 0.075})},
                   0.40, 0.7, {0.95f, 0.8f, 0.0f, 1}));
  v.push_back(Make("pear", {Sphere(0.036, {0, 0, -0.015}), Sphere(0.024, {0, 0, 0.03})},
                   0.16, 0.8, {0.6f, 0.8f, 0.2f, 1}));
  v.push_back(Make("hammer", {Capsule(0.013, 0.20, {0, 0, 0}, AboutY(kPi / 2)),
                              Box(0.03, 0.035, 0.10, {0.11, 0, 0})},
                   0.30, 0.8, {0.5f, 0.3f, 0.15f, 1}));
  // Convex meshes generated here: a wedge (door stop) and a hexagonal block.
  v.push_back(Make("wedge", {Prism({{-0.04, -0.02}, {0.04, -0.02}, {-0.04, 0.025}}, 0.05)},
                   0.08, 0.9, {0.4f, 0.25f, 0.5f, 1}));
  {
    std::vector<Eigen::Vector2d> hex;
    for (int i = 0; i < 6; ++i) hex.emplace_back(0.03 * std::cos(kPi / 3 * i), 0.03 * std::sin(kPi / 3 * i));
    v.push_back(Make("hex_block", {Prism(hex, 0.07)}, 0.15, 0.8, {0.3f, 0.7f, 0.7f, 1}));
  }
  for (auto& s : v) CheckObjectSpec(s);
  return v;
}

namespace fs = std::filesystem;

/// A mesh file as read here: its vertices and, for OBJ, the triangles of
/// each shape (faces after an `o` or `g` line; MuJoCo 2.2 loads only the
/// first shape of an OBJ file).
struct MeshData {
  std::vector<Eigen::Vector3d> vertices;             ///< file units
  std::vector<std::vector<Eigen::Vector3i>> shapes;  ///< OBJ: triangles per shape, 0-based
  bool obj = false;                                  ///< read as OBJ (else STL)
};

/// Vertex index of one `f` entry ("7", "7/1", "7//2", "-1/..."), 0-based.
int ObjFaceIndex(const std::string& token, int num_vertices, const std::string& where) {
  int k = 0;
  try {
    k = std::stoi(token.substr(0, token.find('/')));
  } catch (const std::exception&) {
    GADS_THROW(where << ": malformed face entry '" << token << "'");
  }
  const int i = k < 0 ? num_vertices + k : k - 1;
  GADS_THROW_UNLESS(k != 0 && i >= 0 && i < num_vertices,
                    where << ": face index " << k << " out of range (" << num_vertices
                          << " vertices so far)");
  return i;
}

/// Reads the `v` and `f` lines of an OBJ file (polygons fan-triangulated).
MeshData ReadObj(const std::string& path, std::ifstream& in) {
  MeshData m;
  bool new_shape = true;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.size() < 2 || !(line[1] == ' ' || line[1] == '\t')) continue;
    const std::string where = path + ":" + std::to_string(n);
    std::istringstream s(line.substr(2));
    if (line[0] == 'v') {
      Eigen::Vector3d p;
      GADS_THROW_UNLESS(static_cast<bool>(s >> p.x() >> p.y() >> p.z()),
                        where << ": malformed vertex line '" << line << "'");
      m.vertices.push_back(p);
    } else if (line[0] == 'o' || line[0] == 'g') {
      new_shape = true;
    } else if (line[0] == 'f') {
      std::vector<int> f;
      for (std::string t; s >> t;) f.push_back(ObjFaceIndex(t, static_cast<int>(m.vertices.size()), where));
      GADS_THROW_UNLESS(f.size() >= 3, where << ": face with " << f.size() << " vertices, expected >= 3");
      if (new_shape) m.shapes.emplace_back();
      new_shape = false;
      for (size_t k = 1; k + 1 < f.size(); ++k) m.shapes.back().emplace_back(f[0], f[k], f[k + 1]);
    }
  }
  return m;
}

/// Reads the triangles of a binary STL file (MuJoCo 2.2 reads no ASCII
/// STL: an error here rather than when the world compiles).
MeshData ReadStl(const std::string& path, std::ifstream& in) {
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t n = 0;
  if (data.size() >= 84) std::memcpy(&n, data.data() + 80, 4);
  GADS_THROW_UNLESS(data.size() >= 84 && data.size() == 84 + 50ull * n,
                    path << ": not a binary STL (" << data.size() << " bytes; an ASCII STL?): "
                            "MuJoCo 2.2 reads binary STL only, convert it");
  MeshData m;
  for (std::uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      float f[3];
      std::memcpy(f, data.data() + 84 + 50ull * t + 12 + 12 * k, 12);
      m.vertices.emplace_back(f[0], f[1], f[2]);
    }
  return m;
}

/// An OBJ or binary STL file; >= 4 finite vertices.
MeshData ReadMesh(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  GADS_THROW_UNLESS(in, path << ": cannot open mesh ("
                              << (errno ? std::strerror(errno) : "unreadable") << ")");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  MeshData m = ext == ".obj" ? ReadObj(path, in) : ReadStl(path, in);
  m.obj = ext == ".obj";
  GADS_THROW_UNLESS(m.vertices.size() >= 4,
                    path << ": mesh has " << m.vertices.size() << " vertices, expected >= 4");
  for (const auto& p : m.vertices)
    GADS_THROW_UNLESS(p.allFinite(), path << ": vertex (" << p.transpose() << ") is not finite");
  return m;
}

bool IsMeshFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return fs::is_regular_file(p) && (ext == ".obj" || ext == ".stl");
}

/// The mesh files directly in `dir`, sorted (without visual.* unless `all`).
std::vector<fs::path> MeshFilesIn(const fs::path& dir, bool all) {
  std::vector<fs::path> files;
  for (const auto& f : fs::directory_iterator(dir))
    if (IsMeshFile(f.path()) && (all || f.path().stem() != "visual")) files.push_back(f.path());
  std::sort(files.begin(), files.end());
  return files;
}

// ---- convex-hull volume ----

/// A triangle of the hull, counter-clockwise seen from outside.
struct HullFace {
  int a, b, c;
  Eigen::Vector3d n;  ///< outward unit normal (zero when degenerate)
  double d = 0;       ///< plane offset n . x
  bool alive = true;
};

HullFace MakeFace(const std::vector<Eigen::Vector3d>& p, int a, int b, int c) {
  HullFace f{a, b, c, (p[b] - p[a]).cross(p[c] - p[a]), 0, true};
  const double len = f.n.norm();
  f.n = len > 0 ? Eigen::Vector3d(f.n / len) : Eigen::Vector3d::Zero();
  f.d = f.n.dot(p[a]);
  return f;
}

/// Index of the point maximising `score`.
template <class F>
int ArgMax(const std::vector<Eigen::Vector3d>& p, F score) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(p.size()); ++i)
    if (score(p[i]) > score(p[best])) best = i;
  return best;
}

/// The initial tetrahedron (outward faces), or empty when all points are
/// coplanar within `eps` [m].
std::vector<HullFace> HullSeed(const std::vector<Eigen::Vector3d>& p, double eps,
                               Eigen::Vector3d* inside) {
  const int i0 = ArgMax(p, [](const Eigen::Vector3d& q) { return -q.x(); });
  const int i1 = ArgMax(p, [&](const Eigen::Vector3d& q) { return (q - p[i0]).norm(); });
  const Eigen::Vector3d u = p[i1] - p[i0];
  const int i2 = ArgMax(p, [&](const Eigen::Vector3d& q) { return (q - p[i0]).cross(u).norm(); });
  const Eigen::Vector3d n = u.cross(p[i2] - p[i0]);
  if (n.norm() <= eps * u.norm()) return {};
  const Eigen::Vector3d nu = n.normalized();
  const int i3 = ArgMax(p, [&](const Eigen::Vector3d& q) { return std::abs((q - p[i0]).dot(nu)); });
  if (std::abs((p[i3] - p[i0]).dot(nu)) <= eps) return {};
  *inside = (p[i0] + p[i1] + p[i2] + p[i3]) / 4;
  std::vector<HullFace> faces;
  const int t[4][3] = {{i0, i1, i2}, {i0, i1, i3}, {i0, i2, i3}, {i1, i2, i3}};
  for (const auto& f : t) {
    HullFace h = MakeFace(p, f[0], f[1], f[2]);
    if (h.n.dot(*inside) > h.d) h = MakeFace(p, f[0], f[2], f[1]);
    faces.push_back(h);
  }
  return faces;
}

/// Grows the hull `faces` by point `i` (no-op when it is inside).
void AddHullPoint(const std::vector<Eigen::Vector3d>& p, int i, double eps,
                  std::vector<HullFace>* faces) {
  std::set<std::pair<int, int>> edges;  // directed edges of the faces `i` sees
  for (auto& f : *faces) {
    if (!f.alive || f.n.dot(p[i]) - f.d <= eps) continue;
    f.alive = false;
    edges.insert({f.a, f.b});
    edges.insert({f.b, f.c});
    edges.insert({f.c, f.a});
  }
  for (const auto& [a, b] : edges)
    if (!edges.count({b, a})) faces->push_back(MakeFace(p, a, b, i));  // the horizon
  if (!edges.empty() && faces->size() > 64) {
    faces->erase(std::remove_if(faces->begin(), faces->end(),
                                [](const HullFace& f) { return !f.alive; }),
                 faces->end());
  }
}

/// Volume of the convex hull of `p` (incremental hull; 0 when flat).
double ConvexHullVolume(const std::vector<Eigen::Vector3d>& p) {
  if (p.size() < 4) return 0;
  Eigen::Vector3d lo = p[0], hi = p[0];
  for (const auto& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double eps = 1e-9 * (hi - lo).norm();
  Eigen::Vector3d inside;
  std::vector<HullFace> faces = HullSeed(p, eps, &inside);
  if (faces.empty()) return 0;
  for (int i = 0; i < static_cast<int>(p.size()); ++i) AddHullPoint(p, i, eps, &faces);
  double volume = 0;
  for (const auto& f : faces)
    if (f.alive)
      volume += (p[f.a] - inside).dot((p[f.b] - inside).cross(p[f.c] - inside)) / 6;
  return volume;
}

// ---- object folders ----

/// The files of one object in an --objects folder.
struct MeshFolder {
  std::string stem;             ///< default name (the folder or file stem)
  std::vector<fs::path> pieces; ///< collision pieces
  fs::path visual;              ///< visual mesh, or empty
  fs::path mass_txt;            ///< mass.txt, or empty
  fs::path object_yaml;         ///< object.yaml, or empty
};

/// The optional file `dir`/`name`, or empty.
fs::path OptionalFile(const fs::path& dir, const std::string& name) {
  const fs::path f = dir / name;
  return fs::exists(f) ? f : fs::path();
}

/// The object described by `entry` of an --objects folder (nothing when it
/// is neither a mesh nor a folder holding object files).
std::optional<MeshFolder> ScanEntry(const fs::path& entry) {
  MeshFolder m;
  m.stem = entry.stem().string();
  if (IsMeshFile(entry)) {
    m.pieces = {entry};
    return m;
  }
  if (!fs::is_directory(entry)) return std::nullopt;
  const fs::path collision = entry / "collision";
  const bool layout = fs::is_directory(collision);
  m.pieces = layout ? MeshFilesIn(collision, true) : MeshFilesIn(entry, false);
  const fs::path obj = OptionalFile(entry, "visual.obj"), stl = OptionalFile(entry, "visual.stl");
  GADS_THROW_UNLESS(obj.empty() || stl.empty(),
                    entry.string() << ": both visual.obj and visual.stl; keep one");
  m.visual = obj.empty() ? stl : obj;
  m.mass_txt = OptionalFile(entry, "mass.txt");
  m.object_yaml = OptionalFile(entry, "object.yaml");
  const bool has_object_files = layout || !m.visual.empty() || !m.mass_txt.empty() ||
                                !m.object_yaml.empty();
  if (m.pieces.empty() && !has_object_files) return std::nullopt;  // not an object folder
  GADS_THROW_UNLESS(!m.pieces.empty(), (layout ? collision : entry).string()
                                           << ": no .obj or .stl collision meshes");
  return m;
}

/// The mass in a mass.txt file [kg]: one number > 0.
double ReadMassTxt(const fs::path& path) {
  std::ifstream in(path);
  GADS_THROW_UNLESS(in, path.string() << ": cannot open");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const char* begin = text.c_str();
  char* end = nullptr;
  const double mass = std::strtod(begin, &end);
  const bool parsed = end != begin && text.find_first_not_of(" \t\r\n", end - begin) == std::string::npos;
  GADS_THROW_UNLESS(parsed, path.string() << ": mass = '" << text
                                          << "' must be one number (kg)");
  GADS_THROW_UNLESS(std::isfinite(mass) && mass > 0,
                    path.string() << ": mass = " << mass << " must be > 0 (kg)");
  return mass;
}

/// The keys of object.yaml (all optional).
struct ObjectYaml {
  std::optional<double> mass;      ///< [kg], > 0
  std::optional<double> friction;  ///< sliding friction, > 0
  std::optional<double> scale;     ///< uniform mesh scale, > 0 (overrides rescale_to)
  std::optional<std::vector<double>> rgba;    ///< 4 numbers in [0, 1]
  std::optional<std::vector<double>> colour;  ///< 3 or 4 numbers in [0, 1]
  std::optional<std::string> name;            ///< object name
};

template <class A>
void Serialize(A* a, ObjectYaml* y) {
  a->Visit("mass", &y->mass);
  a->Visit("friction", &y->friction);
  a->Visit("scale", &y->scale);
  a->Visit("rgba", &y->rgba);
  a->Visit("colour", &y->colour);
  a->Visit("name", &y->name);
}

/// `key` = value must be finite and > 0.
void RequirePositive(const fs::path& file, const char* key, const std::optional<double>& v) {
  if (v) GADS_THROW_UNLESS(std::isfinite(*v) && *v > 0,
                           file.string() << ": " << key << " = " << *v << " must be > 0");
}

/// The colour of object.yaml's `rgba` (4 numbers) or `colour` (3 or 4).
std::optional<Eigen::Vector4f> YamlColour(const fs::path& file, const ObjectYaml& y) {
  GADS_THROW_UNLESS(!(y.rgba && y.colour), file.string() << ": give rgba or colour, not both");
  if (!y.rgba && !y.colour) return std::nullopt;
  const std::vector<double>& c = y.rgba ? *y.rgba : *y.colour;
  const char* key = y.rgba ? "rgba" : "colour";
  const bool size_ok = y.rgba ? c.size() == 4 : (c.size() == 3 || c.size() == 4);
  GADS_THROW_UNLESS(size_ok, file.string() << ": " << key << " has " << c.size() << " numbers, expected "
                                           << (y.rgba ? "4" : "3 or 4"));
  Eigen::Vector4f out(1, 1, 1, 1);
  for (size_t i = 0; i < c.size(); ++i) {
    GADS_THROW_UNLESS(c[i] >= 0 && c[i] <= 1, file.string() << ": " << key << "[" << i << "] = "
                                                            << c[i] << " must be in [0, 1]");
    out[i] = static_cast<float>(c[i]);
  }
  return out;
}

/// Parses and checks object.yaml (unknown keys are errors).
ObjectYaml ReadObjectYaml(const fs::path& file) {
  ObjectYaml y;
  try {
    yaml::LoadFromNode(yaml::LoadFile(file.string()), "", &y);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(file.string(), 0) == 0) throw;  // already names the file
    GADS_THROW(file.string() << ": " << what);
  }
  RequirePositive(file, "mass", y.mass);
  RequirePositive(file, "friction", y.friction);
  RequirePositive(file, "scale", y.scale);
  if (y.name) {
    GADS_THROW_UNLESS(!y.name->empty(), file.string() << ": name is empty");
    for (char c : *y.name)
      GADS_THROW_UNLESS(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-',
                        file.string() << ": name = '" << *y.name
                                      << "' may hold only [A-Za-z0-9_-]");
  }
  return y;
}

/// The collision pieces of an object, unscaled and not yet centred.
struct PieceSet {
  std::vector<ObjectPiece> pieces;                     ///< file pieces or inline hulls
  std::vector<std::vector<Eigen::Vector3d>> vertices;  ///< per piece, file units
  double volume = 0;                                   ///< summed hull volume, file units^3
  Eigen::AlignedBox3d box;                             ///< of every vertex
};

/// Adds one convex piece to `set`: the file itself, or inline `vertices`.
void AddPiece(PieceSet* set, const fs::path& file, std::vector<Eigen::Vector3d> vertices) {
  ObjectPiece p;
  p.type = Type::kMesh;
  if (file.empty()) p.vertices = vertices;
  else p.mesh_file = fs::absolute(file).string();
  for (const auto& v : vertices) set->box.extend(v);
  set->volume += ConvexHullVolume(vertices);
  set->pieces.push_back(std::move(p));
  set->vertices.push_back(std::move(vertices));
}

/// The vertices the triangles of `shape` use.
std::vector<Eigen::Vector3d> ShapeVertices(const MeshData& m, const std::vector<Eigen::Vector3i>& shape) {
  std::vector<int> used;
  for (const auto& t : shape) used.insert(used.end(), {t[0], t[1], t[2]});
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::vector<Eigen::Vector3d> v;
  for (int i : used) v.push_back(m.vertices[i]);
  return v;
}

/// Reads the collision files: each is one convex piece, except an OBJ
/// holding several shapes (e.g. V-HACD hulls in one file), which gives one
/// piece per shape (inline, as MuJoCo 2.2 would load only the first).
PieceSet ReadPieces(const std::vector<fs::path>& files) {
  PieceSet set;
  for (const auto& f : files) {
    MeshData m = ReadMesh(f.string());
    if (m.shapes.size() <= 1) {
      AddPiece(&set, f, std::move(m.vertices));
      continue;
    }
    for (size_t k = 0; k < m.shapes.size(); ++k) {
      std::vector<Eigen::Vector3d> v = ShapeVertices(m, m.shapes[k]);
      GADS_THROW_UNLESS(v.size() >= 4, f.string() << ": shape " << k << " has " << v.size()
                                                  << " vertices, expected >= 4");
      AddPiece(&set, fs::path(), std::move(v));
    }
  }
  return set;
}

/// The visual mesh: the file, or (an OBJ with several shapes) every
/// triangle inline, as MuJoCo 2.2 would load only the first shape.
ObjectPiece ReadVisual(const fs::path& file) {
  MeshData m = ReadMesh(file.string());
  ObjectPiece p;
  p.type = Type::kMesh;
  GADS_THROW_UNLESS(!m.obj || !m.shapes.empty(), file.string() << ": a visual mesh needs faces (f lines)");
  if (m.shapes.size() <= 1) {
    p.mesh_file = fs::absolute(file).string();
    return p;
  }
  p.vertices = std::move(m.vertices);
  for (const auto& shape : m.shapes) p.faces.insert(p.faces.end(), shape.begin(), shape.end());
  return p;
}

/// "user_" + the stem with characters outside [A-Za-z0-9_-] replaced.
std::string DefaultName(const std::string& stem) {
  std::string name = stem;
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  return "user_" + name;
}

/// One object from its files; `colour` tells whether object.yaml gave one.
ObjectSpec BuildObject(const MeshFolder& m, const MeshObjectOptions& options, bool* colour) {
  const ObjectYaml y = m.object_yaml.empty() ? ObjectYaml{} : ReadObjectYaml(m.object_yaml);
  PieceSet g = ReadPieces(m.pieces);
  const double extent = g.box.sizes().maxCoeff();
  const std::string where = m.pieces.size() == 1 ? m.pieces[0].string()
                                                 : m.pieces[0].parent_path().string();
  GADS_THROW_UNLESS(extent > 0, where << ": degenerate mesh (zero extent)");
  const double scale = y.scale ? *y.scale : options.rescale_to > 0 ? options.rescale_to / extent : 1.0;
  const Eigen::Vector3d centre = g.box.center();
  ObjectSpec s;
  s.name = y.name ? *y.name : DefaultName(m.stem);
  s.pieces = std::move(g.pieces);
  if (!m.visual.empty()) s.visual.push_back(ReadVisual(m.visual));
  for (auto* list : {&s.pieces, &s.visual})
    for (auto& p : *list) {
      p.mesh_scale = scale;
      p.pos = -scale * centre;  // body origin at the pieces' box centre
    }
  const double volume = g.volume * scale * scale * scale;
  GADS_THROW_UNLESS(y.mass || !m.mass_txt.empty() || volume > 0,
                    where << ": the convex pieces have no volume (flat); give a mass");
  s.mass = y.mass ? *y.mass : !m.mass_txt.empty() ? ReadMassTxt(m.mass_txt) : options.density * volume;
  s.friction = y.friction ? *y.friction : 0.8;
  const auto rgba = YamlColour(m.object_yaml, y);
  *colour = rgba.has_value();
  if (rgba) s.rgba = *rgba;
  s.bounding_radius = 0;
  for (const auto& piece : g.vertices)
    for (const auto& p : piece) s.bounding_radius = std::max(s.bounding_radius, scale * (p - centre).norm());
  CheckObjectSpec(s);
  return s;
}

/// The objects of one folder; `colour[i]`: object i has a user colour.
std::vector<ObjectSpec> LoadFolder(const std::string& dir, const MeshObjectOptions& options,
                                   std::vector<bool>* colour) {
  GADS_THROW_UNLESS(fs::is_directory(dir), "--objects " << dir << ": not a directory");
  GADS_THROW_UNLESS(std::isfinite(options.rescale_to) && options.rescale_to >= 0,
                    "object_rescale_to = " << options.rescale_to << " must be >= 0 (0 = off)");
  GADS_THROW_UNLESS(std::isfinite(options.density) && options.density > 0,
                    "object_density = " << options.density << " must be > 0");
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  std::vector<ObjectSpec> out;
  for (const auto& e : entries) {
    const std::optional<MeshFolder> m = ScanEntry(e);
    if (!m) continue;
    bool c = false;
    out.push_back(BuildObject(*m, options, &c));
    colour->push_back(c);
  }
  GADS_THROW_UNLESS(!out.empty(), "--objects " << dir << ": no .obj or .stl meshes found");
  return out;
}

// ---- colours ----

/// Entry k of a fixed palette of 64 saturated colours (golden-ratio hues).
Eigen::Vector3f Palette(int k) {
  const float h = std::fmod(0.05f + 0.618034f * k, 1.0f) * 6;
  const float s = (k % 3 == 0) ? 0.8f : (k % 3 == 1) ? 0.55f : 0.95f;
  const float v = ((k / 3) % 2 == 0) ? 0.9f : 0.7f;
  const float f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (static_cast<int>(h) % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

constexpr int kPaletteSize = 64;
constexpr float kMinColourDistance = 0.3f;  // RGB distance to every colour in use

/// Smallest RGB distance from `c` to `used`.
float Distance(const Eigen::Vector3f& c, const std::vector<Eigen::Vector3f>& used) {
  float d = std::numeric_limits<float>::max();
  for (const auto& u : used) d = std::min(d, (c - u).norm());
  return d;
}

/// Colours of the table and the floor (world.cc), which objects avoid.
std::vector<Eigen::Vector3f> SceneColours() { return {{0.62f, 0.5f, 0.38f}, {0.35f, 0.35f, 0.38f}}; }

/// Object `index` of the set: the first palette entry from `index` on that
/// is kMinColourDistance from `used`, else the farthest one.
Eigen::Vector3f PickColour(int index, const std::vector<Eigen::Vector3f>& used) {
  Eigen::Vector3f best = Palette(index % kPaletteSize);
  for (int j = 0; j < kPaletteSize; ++j) {
    const Eigen::Vector3f c = Palette((index + j) % kPaletteSize);
    if (Distance(c, used) >= kMinColourDistance) return c;
    if (Distance(c, used) > Distance(best, used)) best = c;
  }
  return best;
}

/// Gives objects without a user colour palette colours distinct from
/// `used` (which grows); `first_index`: index of objects[0] in the set.
void AssignColours(std::vector<ObjectSpec>* objects, const std::vector<bool>& colour,
                   int first_index, std::vector<Eigen::Vector3f>* used) {
  for (size_t i = 0; i < objects->size(); ++i)
    if (colour[i]) used->push_back((*objects)[i].rgba.head<3>());
  for (size_t i = 0; i < objects->size(); ++i) {
    if (colour[i]) continue;
    const Eigen::Vector3f c = PickColour(first_index + static_cast<int>(i), *used);
    (*objects)[i].rgba = Eigen::Vector4f(c.x(), c.y(), c.z(), 1.0f);
    used->push_back(c);
  }
}

/// Throws unless the names in `objects` are unique; `origin[i]` is where
/// object i came from.
void CheckUniqueNames(const std::vector<ObjectSpec>& objects, const std::vector<std::string>& origin) {
  for (size_t i = 0; i < objects.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      GADS_THROW_UNLESS(objects[i].name != objects[j].name,
                        "object name '" << objects[i].name << "' of " << origin[i]
                                        << " is already used by " << origin[j]
                                        << " (set `name` in object.yaml)");
}

}  // namespace

const std::vector<ObjectSpec>& BuiltinObjects() {
  static const std::vector<ObjectSpec> objects = MakeBuiltins();
  return objects;
}

namespace {
void CheckPiece(const ObjectSpec& s, const ObjectPiece& p) {
  if (p.type == Type::kMesh) {
    GADS_THROW_UNLESS(p.vertices.size() >= 4 || !p.mesh_file.empty(),
                      "object '" << s.name << "': mesh piece needs >= 4 vertices or a file");
    GADS_THROW_UNLESS(p.mesh_scale > 0, "object '" << s.name << "': mesh_scale must be > 0");
    for (const auto& f : p.faces)
      GADS_THROW_UNLESS(f.minCoeff() >= 0 && f.maxCoeff() < static_cast<int>(p.vertices.size()),
                        "object '" << s.name << "': face (" << f.transpose() << ") indexes past "
                                   << p.vertices.size() << " vertices");
    return;
  }
  const int n = p.type == Type::kBox ? 3 : p.type == Type::kSphere ? 1 : 2;
  for (int i = 0; i < n; ++i)
    GADS_THROW_UNLESS(std::isfinite(p.size[i]) && p.size[i] > 0,
                      "object '" << s.name << "': piece size[" << i << "] = " << p.size[i]
                                 << " must be > 0");
}
}  // namespace

const ObjectSpec& FindObject(const std::string& name, const std::vector<ObjectSpec>& set) {
  for (const auto& o : set)
    if (o.name == name) return o;
  GADS_THROW("object '" << name << "' is not in the object set (built-in or --objects)");
}

void CheckObjectSpec(const ObjectSpec& s) {
  GADS_THROW_UNLESS(!s.name.empty(), "object: empty name");
  for (char c : s.name)
    GADS_THROW_UNLESS(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-',
                      "object '" << s.name << "': name may hold only [A-Za-z0-9_-]");
  GADS_THROW_UNLESS(!s.pieces.empty(), "object '" << s.name << "': no pieces");
  GADS_THROW_UNLESS(std::isfinite(s.mass) && s.mass > 0,
                    "object '" << s.name << "': mass = " << s.mass << " must be > 0");
  GADS_THROW_UNLESS(std::isfinite(s.friction) && s.friction > 0,
                    "object '" << s.name << "': friction = " << s.friction << " must be > 0");
  for (const auto& p : s.pieces) CheckPiece(s, p);
  for (const auto& p : s.visual) CheckPiece(s, p);
}

std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, const MeshObjectOptions& options) {
  std::vector<bool> colour;
  std::vector<ObjectSpec> out = LoadFolder(dir, options, &colour);
  CheckUniqueNames(out, std::vector<std::string>(out.size(), dir));
  std::vector<Eigen::Vector3f> used = SceneColours();
  AssignColours(&out, colour, 0, &used);
  return out;
}

std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, double size, double density) {
  GADS_THROW_UNLESS(std::isfinite(size) && size > 0, "object size = " << size << " must be > 0");
  return LoadMeshObjects(dir, MeshObjectOptions{density, size});
}

std::vector<ObjectSpec> LoadObjectSets(const std::string& list, const MeshObjectOptions& options) {
  std::vector<ObjectSpec> out;
  std::vector<std::string> origin;
  std::vector<Eigen::Vector3f> used = SceneColours();
  std::stringstream in(list);
  std::string entry;
  while (std::getline(in, entry, ',')) {
    GADS_THROW_UNLESS(!entry.empty(), "--objects '" << list << "': empty entry");
    std::vector<ObjectSpec> set;
    std::vector<bool> colour;
    if (entry == "builtin") {
      set = BuiltinObjects();
      colour.assign(set.size(), true);
    } else {
      set = LoadFolder(entry, options, &colour);
    }
    AssignColours(&set, colour, static_cast<int>(out.size()), &used);
    out.insert(out.end(), set.begin(), set.end());
    origin.resize(out.size(), entry);
  }
  GADS_THROW_UNLESS(!out.empty(), "--objects '" << list << "': no object sets");
  CheckUniqueNames(out, origin);
  return out;
}

}  // namespace gads::sim
