#pragma once
/// @file
/// The object set: household-like objects built from MuJoCo primitives and
/// small convex meshes the project generates, plus user objects loaded from
/// folders of OBJ/STL meshes at their real scale, and sets mixing both
/// (docs/simulation.md, "Objects").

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
  /// kMesh inline: vertices in the piece frame (times mesh_scale) [m]; the
  /// piece is their convex hull unless `faces` is set.
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;  ///< kMesh inline: triangles (0-based indices into vertices)
  std::string mesh_file;         ///< kMesh from a file (absolute path); vertices empty
  double mesh_scale = 1.0;       ///< kMesh from a file: uniform scale
};

/// One rigid object.
struct ObjectSpec {
  std::string name;             ///< unique, [a-z0-9_-]
  std::vector<ObjectPiece> pieces;  ///< at least one; collision (and visual unless `visual` is set)
  /// What the cameras see when not empty (no contacts, no mass); the pieces
  /// are then collision-only and invisible to the renderer and mj_ray.
  std::vector<ObjectPiece> visual;
  double mass = 0.1;            ///< total mass [kg], > 0
  double friction = 0.8;        ///< sliding friction, > 0
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};  ///< colour
  double bounding_radius = 0.05;  ///< radius of a sphere about the body origin holding it [m]
};

/// The built-in set (19 objects: box, mug, can, bottle, bowl, ball, banana,
/// book, cube, L bracket, ...), with realistic sizes, masses and friction.
const std::vector<ObjectSpec>& BuiltinObjects();

/// The object called `name` in `set` (default: the built-in set); throws
/// InputError naming it when the set has none. The reference points into `set`.
const ObjectSpec& FindObject(const std::string& name,
                             const std::vector<ObjectSpec>& set = BuiltinObjects());

/// How mesh folders become objects (LoadMeshObjects(), LoadObjectSets()).
struct MeshObjectOptions {
  /// Mass of an object without object.yaml `mass` or mass.txt: density times
  /// the summed convex-hull volume of its collision pieces [kg/m^3], > 0.
  double density = 400.0;
  /// 0: units as given (metres). > 0: each object without an object.yaml
  /// `scale` is scaled uniformly so that its largest extent is this [m].
  double rescale_to = 0.0;
};

/// Loads the objects of `dir` (sorted by name), at their own scale unless
/// `options.rescale_to` > 0:
///  - a sub-folder with `collision/*.obj|*.stl` (the convex pieces), an
///    optional `visual.obj` or `visual.stl` (what the cameras see), an
///    optional `mass.txt` [kg] and an optional `object.yaml` (mass, friction,
///    scale, rgba or colour, name) is one object;
///  - a sub-folder holding meshes directly is one object made of those
///    pieces (`visual.*`, `mass.txt` and `object.yaml` as above);
///  - every loose *.obj / *.stl file in `dir` is one object.
/// Mass: object.yaml, else mass.txt, else density x convex volume. The body
/// origin is the centre of the collision pieces' bounding box. Objects get
/// distinct palette colours unless object.yaml gives one. Throws InputError
/// naming the file, field and limit when the folder is missing or holds no
/// meshes, a mesh cannot be read, or mass.txt / object.yaml is invalid.
std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, const MeshObjectOptions& options);

/// LoadMeshObjects() with every object rescaled so that its largest extent
/// is `size` [m] (> 0) and `density` [kg/m^3] for objects without a mass.
std::vector<ObjectSpec> LoadMeshObjects(const std::string& dir, double size, double density);

/// The objects of a comma-separated list of sets, in order: `builtin` (the
/// built-in set) or a folder (LoadMeshObjects()); e.g. "builtin,ycb,mine".
/// Mesh objects without a user colour get palette colours distinct from
/// every colour already in the set. Throws InputError on an empty list or
/// entry, or when two objects share a name (naming both sets).
std::vector<ObjectSpec> LoadObjectSets(const std::string& list, const MeshObjectOptions& options);

/// Throws InputError naming the object and field unless `spec` is usable.
void CheckObjectSpec(const ObjectSpec& spec);

}  // namespace gads::sim
