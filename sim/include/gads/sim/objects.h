#pragma once
/// @file
/// The object set: household-like objects built from MuJoCo primitives and
/// small convex meshes the project generates, plus user objects loaded from a
/// folder of OBJ/STL meshes (docs/simulation.md).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gads::sim {

/// One collision/visual piece of an object, in the object's body frame.
struct ObjectPiece {
  enum class Type { kBox, kCylinder, kCapsule, kSphere, kMesh };
  Type type = Type::kBox;        ///< primitive type
  Eigen::Vector3d size{0, 0, 0}; ///< MuJoCo size: box half-extents; cylinder/capsule (radius, half-length); sphere (radius)
  Eigen::Vector3d pos{0, 0, 0};  ///< centre in the body frame [m]
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();  ///< orientation in the body frame
  std::vector<Eigen::Vector3d> vertices;  ///< kMesh: convex vertices in the piece frame [m]
  std::string mesh_file;         ///< kMesh from a file (absolute path); vertices empty
  double mesh_scale = 1.0;       ///< kMesh from a file: uniform scale
};

/// One rigid object.
struct ObjectSpec {
  std::string name;             ///< unique, [a-z0-9_-]
  std::vector<ObjectPiece> pieces;  ///< at least one
  double mass = 0.1;            ///< total mass [kg], > 0
  double friction = 0.8;        ///< sliding friction, > 0
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};  ///< colour
  double bounding_radius = 0.05;  ///< radius of a sphere about the body origin holding it [m]
};

/// The built-in set (19 objects: box, mug, can, bottle, bowl, ball, banana,
/// book, cube, L bracket, ...), with realistic sizes, masses and friction.
const std::vector<ObjectSpec>& BuiltinObjects();

/// Loads every *.obj / *.stl in `dir` as one object (its convex hull is the
/// collision shape) and every sub-folder holding *.obj / *.stl files as one
/// object made of those convex pieces; each is scaled uniformly so that its
/// largest extent is `size` [m], with mass from `density`. Throws InputError
/// when the folder is missing, holds no meshes or a mesh cannot be read.
std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, double size,
                                        double density);

/// Throws InputError naming the object and field unless `spec` is usable.
void CheckObjectSpec(const ObjectSpec& spec);

}  // namespace gads::sim
