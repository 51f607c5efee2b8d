#include "gads/sim/objects.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "gads/core/check.h"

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

/// Vertices of an OBJ (v lines) or STL (binary or ASCII) file.
std::vector<Eigen::Vector3d> ReadMeshVertices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  GADS_THROW_UNLESS(in, path << ": cannot open mesh");
  std::vector<Eigen::Vector3d> v;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".obj") {
    std::string line;
    while (std::getline(in, line)) {
      if (line.size() > 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
        std::istringstream s(line.substr(2));
        Eigen::Vector3d p;
        GADS_THROW_UNLESS(static_cast<bool>(s >> p.x() >> p.y() >> p.z()),
                          path << ": malformed vertex line '" << line << "'");
        v.push_back(p);
      }
    }
  } else {
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bool binary = data.size() >= 84;
    std::uint32_t n = 0;
    if (binary) {
      std::memcpy(&n, data.data() + 80, 4);
      binary = data.size() == 84 + 50ull * n;
    }
    if (binary) {
      for (std::uint32_t t = 0; t < n; ++t)
        for (int k = 0; k < 3; ++k) {
          float f[3];
          std::memcpy(f, data.data() + 84 + 50ull * t + 12 + 12 * k, 12);
          v.emplace_back(f[0], f[1], f[2]);
        }
    } else {
      std::istringstream s(data);
      std::string word;
      while (s >> word) {
        if (word == "vertex") {
          Eigen::Vector3d p;
          GADS_THROW_UNLESS(static_cast<bool>(s >> p.x() >> p.y() >> p.z()),
                            path << ": malformed ASCII STL vertex");
          v.push_back(p);
        }
      }
    }
  }
  GADS_THROW_UNLESS(v.size() >= 4, path << ": mesh has " << v.size() << " vertices, expected >= 4");
  return v;
}

bool IsMeshFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return std::filesystem::is_regular_file(p) && (ext == ".obj" || ext == ".stl");
}

}  // namespace

const std::vector<ObjectSpec>& BuiltinObjects() {
  static const std::vector<ObjectSpec> objects = MakeBuiltins();
  return objects;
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
  for (const auto& p : s.pieces) {
    if (p.type == Type::kMesh) {
      GADS_THROW_UNLESS(p.vertices.size() >= 4 || !p.mesh_file.empty(),
                        "object '" << s.name << "': mesh piece needs >= 4 vertices or a file");
      GADS_THROW_UNLESS(p.mesh_scale > 0, "object '" << s.name << "': mesh_scale must be > 0");
    } else {
      const int n = p.type == Type::kBox ? 3 : p.type == Type::kSphere ? 1 : 2;
      for (int i = 0; i < n; ++i)
        GADS_THROW_UNLESS(std::isfinite(p.size[i]) && p.size[i] > 0,
                          "object '" << s.name << "': piece size[" << i << "] = " << p.size[i]
                                     << " must be > 0");
    }
  }
}

std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, double size, double density) {
  namespace fs = std::filesystem;
  GADS_THROW_UNLESS(fs::is_directory(dir), "--objects " << dir << ": not a directory");
  GADS_THROW_UNLESS(std::isfinite(size) && size > 0, "object_size = " << size << " must be > 0");
  GADS_THROW_UNLESS(std::isfinite(density) && density > 0,
                    "object_density = " << density << " must be > 0");
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  std::vector<ObjectSpec> out;
  for (const auto& e : entries) {
    std::vector<fs::path> files;
    if (IsMeshFile(e)) {
      files.push_back(e);
    } else if (fs::is_directory(e)) {
      for (const auto& f : fs::directory_iterator(e))
        if (IsMeshFile(f.path())) files.push_back(f.path());
      std::sort(files.begin(), files.end());
    }
    if (files.empty()) continue;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector3d hi = -lo;
    double volume_proxy = 0;
    for (const auto& f : files) {
      Eigen::Vector3d plo = lo, phi = hi;
      plo.setConstant(std::numeric_limits<double>::max());
      phi = -plo;
      for (const auto& p : ReadMeshVertices(fs::absolute(f).string())) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        plo = plo.cwiseMin(p);
        phi = phi.cwiseMax(p);
      }
      volume_proxy += (phi - plo).prod();
    }
    const double extent = (hi - lo).maxCoeff();
    GADS_THROW_UNLESS(extent > 0, e.string() << ": degenerate mesh (zero extent)");
    const double scale = size / extent;
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    ObjectSpec s;
    std::string name = e.stem().string();
    for (char& c : name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
    s.name = "user_" + name;
    for (const auto& f : files) {
      ObjectPiece p;
      p.type = Type::kMesh;
      p.mesh_file = fs::absolute(f).string();
      p.mesh_scale = scale;
      p.pos = -scale * centre;
      s.pieces.push_back(p);
    }
    // Mass from the density and the pieces' boxes (about half of a box is
    // filled for typical household shapes).
    s.mass = std::max(0.01, density * 0.5 * volume_proxy * scale * scale * scale);
    s.friction = 0.8;
    s.rgba = {0.6f, 0.55f, 0.5f, 1};
    s.bounding_radius = 0.5 * scale * (hi - lo).norm();
    CheckObjectSpec(s);
    out.push_back(s);
  }
  GADS_THROW_UNLESS(!out.empty(), "--objects " << dir << ": no .obj or .stl meshes found");
  return out;
}

}  // namespace gads::sim
