#include "gads/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads::sim {
namespace {

constexpr double kTableThickness = 0.05;
constexpr double kSlotSpacing = 0.28;
constexpr double kGripperMass = 0.6;
constexpr double kFingerMass = 0.3;  // incl. the finger mechanism; lighter fingers chatter at 4 ms steps
// Free-joint damping of objects [N s/m, N m s/rad]: stands in for rolling
// resistance (MuJoCo's condim 3 contacts have none, so balls and cans would
// roll off the table forever).
constexpr double kObjectDamping = 0.01;

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}
std::string Quat(const Eigen::Quaterniond& q) {
  std::ostringstream s;
  s.precision(9);
  s << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}
std::string Rgba(const Eigen::Vector4f& c) {
  std::ostringstream s;
  s << c[0] << ' ' << c[1] << ' ' << c[2] << ' ' << c[3];
  return s.str();
}

/// The <mesh> asset `name` of a kMesh piece (inline vertices or a file).
void AppendMeshAsset(std::ostringstream& x, const std::string& name, const ObjectPiece& p) {
  x << "    <mesh name=\"" << name << "\"";
  if (!p.mesh_file.empty()) {
    x << " file=\"" << p.mesh_file << "\" scale=\"" << p.mesh_scale << ' ' << p.mesh_scale << ' '
      << p.mesh_scale << "\"";
  } else {
    x << " vertex=\"";
    for (const auto& v : p.vertices) x << Vec(p.mesh_scale * v) << ' ';
    x << "\"";
    if (!p.faces.empty()) {
      x << " face=\"";
      for (const auto& f : p.faces) x << f[0] << ' ' << f[1] << ' ' << f[2] << ' ';
      x << "\"";
    }
  }
  x << "/>\n";
}

/// One geom of object `o`: a piece of class `cls` ("object": collides and is
/// seen; "object_collision": collides, unseen; "object_visual": seen only,
/// massless); `mesh`: its asset name when a mesh.
void AppendObjectGeom(std::ostringstream& x, const ObjectSpec& o, const ObjectPiece& p,
                      const char* cls, const std::string& mesh) {
  x << "      <geom class=\"" << cls << "\" rgba=\"" << Rgba(o.rgba) << "\" friction=\"" << o.friction
    << " 0.005 0.0001\" pos=\"" << Vec(p.pos) << "\" quat=\"" << Quat(p.quat) << "\" ";
  if (std::string(cls) == "object_visual") x << "mass=\"0\" ";
  switch (p.type) {
    case ObjectPiece::Type::kBox: x << "type=\"box\" size=\"" << Vec(p.size) << "\""; break;
    case ObjectPiece::Type::kCylinder:
      x << "type=\"cylinder\" size=\"" << p.size.x() << ' ' << p.size.y() << "\""; break;
    case ObjectPiece::Type::kCapsule:
      x << "type=\"capsule\" size=\"" << p.size.x() << ' ' << p.size.y() << "\""; break;
    case ObjectPiece::Type::kSphere: x << "type=\"sphere\" size=\"" << p.size.x() << "\""; break;
    case ObjectPiece::Type::kMesh: x << "type=\"mesh\" mesh=\"" << mesh << "\""; break;
  }
  x << "/>\n";
}

/// Asset names of object i's pieces ("m") and visual pieces ("v").
std::string MeshName(char kind, int i, size_t k) {
  return kind + std::to_string(i) + "_" + std::to_string(k);
}

/// MuJoCo's renderer clips at vis.map.znear/zfar times stat.extent, and
/// mj_setConst recomputes stat.extent from the model (the XML's
/// <statistic extent="1"> does not survive it: 7.1 m for a dense ycb-dev
/// scene, which put the near plane 0.36 m from the camera and cut the tops of
/// objects taller than 0.19 m off the depth image). Sets both so that the
/// planes lie at the configured distances in metres.
void SetClipPlanes(const CameraConfig& camera, mjModel* m) {
  const double extent = m->stat.extent > 0 ? m->stat.extent : 1.0;
  m->vis.map.znear = static_cast<float>(camera.z_near / extent);
  m->vis.map.zfar = static_cast<float>(camera.z_far / extent);
}

int IntegratorOf(const std::string& name) {
  return name == "implicit" ? mjINT_IMPLICIT : name == "RK4" ? mjINT_RK4 : mjINT_EULER;
}

int SlotColumns(int n) { return std::max(1, static_cast<int>(std::ceil(std::sqrt(double(n))))); }

Eigen::Vector2d DropTableSize(int n) {
  const int cols = SlotColumns(n);
  const int rows = (n + cols - 1) / cols;
  return {cols * kSlotSpacing + 0.2, std::max(1, rows) * kSlotSpacing + 0.2};
}

/// The pads of one finger, in the finger body's frame (centred on the finger
/// box): pad_rows x pad_columns boxes of pad_thickness on the inner face, so
/// that a face contact has several contact points (MuJoCo's convex-convex
/// collisions give one point per geom pair). The rest of the finger is a
/// structural box on the outer side. `inward` is the direction of the inner
/// face along x_G (+1 for the left finger at -x_G).
void AppendFingerGeoms(std::ostringstream& x, const std::string& name, const GripperConfig& g,
                       const WorldConfig& w, double inward) {
  const double t_pad = std::min(w.pad_thickness, g.finger_thickness);
  const double t_body = g.finger_thickness - t_pad;
  const int npads = w.pad_rows * w.pad_columns;
  const bool has_body = t_body > 1e-9;
  const double pad_mass = (has_body ? 0.1 : 1.0) * kFingerMass / npads;
  if (has_body) {
    x << "        <geom name=\"" << name << "_body\" class=\"gripper\" type=\"box\" size=\""
      << t_body / 2 << ' ' << g.finger_width / 2 << ' ' << g.finger_length / 2 << "\" pos=\""
      << -inward * t_pad / 2 << " 0 0\" mass=\"" << 0.9 * kFingerMass << "\"/>\n";
  }
  const double dy = g.finger_width / w.pad_columns, dz = g.finger_length / w.pad_rows;
  for (int r = 0; r < w.pad_rows; ++r)
    for (int col = 0; col < w.pad_columns; ++col) {
      x << "        <geom name=\"" << name << "_pad" << r << col << "\" class=\"pad\" type=\"box\" size=\""
        << t_pad / 2 << ' ' << dy / 2 << ' ' << dz / 2 << "\" pos=\""
        << inward * (g.finger_thickness - t_pad) / 2 << ' ' << -g.finger_width / 2 + (col + 0.5) * dy
        << ' ' << -g.finger_length / 2 + (r + 0.5) * dz << "\" mass=\"" << pad_mass << "\"/>\n";
    }
}

/// Gripper geometry as MJCF (body "gripper" or the picture-only ghost).
void AppendGripper(std::ostringstream& x, const GripperConfig& g, const SimConfig& c, bool ghost) {
  const CameraConfig& cam = c.camera;
  const std::string pre = ghost ? "ghost" : "gripper";
  const double half_travel = (g.max_opening - g.min_opening) / 2;
  const std::string cls = ghost ? "class=\"ghost\" " : "class=\"gripper\" ";
  x << "    <body name=\"" << pre << "\" pos=\"0 0 " << (ghost ? -5.0 : 1.0) << "\""
    << (ghost ? " mocap=\"true\"" : "") << ">\n";
  if (!ghost) {
    x << "      <freejoint name=\"gripper_free\"/>\n";
    x << "      <camera name=\"wrist\" pos=\"" << Vec(cam.p_GC) << "\" quat=\"0 1 0 0\" fovy=\""
      << 2 * std::atan(0.5 * cam.intrinsics.height / cam.intrinsics.fy) * 180 / M_PI << "\"/>\n";
  }
  x << "      <geom name=\"" << pre << "_palm\" " << cls << "type=\"box\" size=\"" << g.palm_width / 2
    << ' ' << g.palm_depth / 2 << ' ' << g.palm_height / 2 << "\" pos=\"0 0 "
    << -g.finger_length - g.palm_height / 2 << "\" mass=\"" << kGripperMass << "\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;  // left finger at -x_G
    const std::string name = pre + (side == 0 ? "_finger_l" : "_finger_r");
    x << "      <body name=\"" << name << "\" pos=\""
      << sign * (g.max_opening / 2 + g.finger_thickness / 2) << " 0 " << -g.finger_length / 2
      << "\">\n";
    if (ghost) {
      x << "        <geom name=\"" << name << "\" " << cls << "type=\"box\" size=\""
        << g.finger_thickness / 2 << ' ' << g.finger_width / 2 << ' ' << g.finger_length / 2
        << "\"/>\n";
    } else {
      x << "        <joint name=\"" << name << "_joint\" type=\"slide\" axis=\"" << -sign
        << " 0 0\" limited=\"true\" range=\"0 " << half_travel << "\" damping=\"0\"/>\n";
      AppendFingerGeoms(x, name, g, c.world, -sign);
    }
    x << "      </body>\n";
  }
  x << "    </body>\n";
}

// The bin of WorldConfig::bin (nothing when it is off): a floor on the table
// and four walls standing on the table around it, static, rendered like the
// table (group 0), with MuJoCo's default friction.
void AppendBin(std::ostringstream& x, const BinConfig& b) {
  if (!b.enabled) return;
  const double t = b.wall_thickness, h = b.floor_thickness + b.wall_height;
  const double sx = b.outer_size.x(), sy = b.outer_size.y();
  auto box = [&](const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector3d& pos) {
    x << "    <geom name=\"" << name << "\" type=\"box\" size=\"" << Vec(size / 2) << "\" pos=\""
      << Vec(pos) << "\" rgba=\"0.35 0.45 0.6 1\" group=\"0\"/>\n";
  };
  box("bin_floor", {sx - 2 * t, sy - 2 * t, b.floor_thickness}, {0, 0, b.floor_thickness / 2});
  box("bin_wall_0", {t, sy, h}, {(sx - t) / 2, 0, h / 2});
  box("bin_wall_1", {t, sy, h}, {-(sx - t) / 2, 0, h / 2});
  box("bin_wall_2", {sx - 2 * t, t, h}, {0, (sy - t) / 2, h / 2});
  box("bin_wall_3", {sx - 2 * t, t, h}, {0, -(sy - t) / 2, h / 2});
}

/// Coupled fingers: the joint equality q_l = q_r that keeps the jaw
/// symmetric about the gripper's centre (nothing when uncoupled).
void AppendFingerEquality(std::ostringstream& x, const WorldConfig& w) {
  if (!w.finger_coupling) return;
  x << "    <joint joint1=\"gripper_finger_l_joint\" joint2=\"gripper_finger_r_joint\" "
       "polycoef=\"0 1 0 0 0\" solref=\""
    << std::max(0.005, 2 * w.timestep) << " 1\" solimp=\"0.95 0.99 0.001\"/>\n";
}

/// The finger drive: coupled, one position actuator on the tendon q_l + q_r
/// (the closing travel, max_opening - opening); uncoupled, one actuator per
/// finger. Either way each pad squeezes with at most max_force.
void AppendFingerDrive(std::ostringstream& x, const GripperConfig& g, const WorldConfig& w) {
  const double travel = g.max_opening - g.min_opening;
  const char* joints[2] = {"gripper_finger_l_joint", "gripper_finger_r_joint"};
  if (w.finger_coupling) {
    x << "  <tendon>\n    <fixed name=\"grip\">\n";
    for (const char* j : joints) x << "      <joint joint=\"" << j << "\" coef=\"1\"/>\n";
    x << "    </fixed>\n  </tendon>\n";
    x << "  <actuator>\n    <position name=\"grip\" tendon=\"grip\" kp=\"" << w.finger_kp
      << "\" ctrllimited=\"true\" ctrlrange=\"0 " << travel
      << "\" forcelimited=\"true\" forcerange=\"" << -g.max_force << ' ' << g.max_force
      << "\"/>\n  </actuator>\n";
    return;
  }
  x << "  <actuator>\n";
  for (const char* j : joints)
    x << "    <position joint=\"" << j << "\" kp=\"" << w.finger_kp
      << "\" ctrllimited=\"true\" ctrlrange=\"0 " << travel / 2
      << "\" forcelimited=\"true\" forcerange=\"" << -g.max_force << ' ' << g.max_force
      << "\"/>\n";
  x << "  </actuator>\n";
}

}  // namespace

std::string BuildMjcf(const SimConfig& c, const GripperConfig& g,
                      const std::vector<ObjectSpec>& objects) {
  const auto& w = c.world;
  const int n = static_cast<int>(objects.size());
  const int off = std::max({c.camera.intrinsics.width, c.camera.intrinsics.height, c.picture_size});
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"gads_clutter\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"true\" boundmass=\"1e-4\" boundinertia=\"1e-8\"/>\n"
    << "  <option timestep=\"" << w.timestep << "\" iterations=\"" << w.solver_iterations
    << "\" tolerance=\"" << w.solver_tolerance << "\" solver=\"Newton\" integrator=\""
    << w.integrator << "\" cone=\"" << w.cone << "\" impratio=\"" << w.impratio
    << "\" noslip_iterations=\"" << w.noslip_iterations << "\">\n"
    << "    <flag multiccd=\"" << (w.multiccd ? "enable" : "disable") << "\"/>\n  </option>\n"
    << "  <size njmax=\"" << 600 + 120 * n << "\" nconmax=\"" << 200 + 40 * n << "\"/>\n"
    << "  <statistic extent=\"1\" center=\"0 0 0\"/>\n"
    << "  <visual>\n    <global offwidth=\"" << off << "\" offheight=\"" << off << "\"/>\n"
    << "    <quality offsamples=\"0\" shadowsize=\"0\"/>\n"
    << "    <map znear=\"" << c.camera.z_near << "\" zfar=\"" << c.camera.z_far << "\"/>\n"
    << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.4 0.4 0.4\"/>\n  </visual>\n";
  x << "  <default>\n"
    << "    <geom condim=\"3\" solref=\"0.01 1\" solimp=\"0.95 0.99 0.001\" margin=\"0\"/>\n"
    << "    <default class=\"gripper\"><geom group=\"3\" rgba=\"0.25 0.25 0.28 1\" friction=\"0.5 0.005 0.0001\"/>\n"
    << "      <default class=\"pad\"><geom condim=\"4\" friction=\"" << w.finger_friction
    << " 0.01 0.0001\" solref=\"" << w.pad_timeconst << " 1\" priority=\"" << w.pad_priority
    << "\" rgba=\"0.15 0.15 0.15 1\"/></default>\n    </default>\n"
    << "    <default class=\"ghost\"><geom group=\"4\" contype=\"0\" conaffinity=\"0\" rgba=\"0.1 0.9 0.2 0.55\"/></default>\n"
    << "    <default class=\"object\"><geom group=\"1\"/></default>\n"
    << "    <default class=\"object_collision\"><geom group=\"2\"/></default>\n"
    << "    <default class=\"object_visual\"><geom group=\"1\" contype=\"0\" conaffinity=\"0\"/></default>\n"
    << "  </default>\n";
  // Meshes: generated convex pieces inline, user meshes from files.
  x << "  <asset>\n";
  for (int i = 0; i < n; ++i) {
    for (size_t k = 0; k < objects[i].pieces.size(); ++k)
      if (objects[i].pieces[k].type == ObjectPiece::Type::kMesh)
        AppendMeshAsset(x, MeshName('m', i, k), objects[i].pieces[k]);
    for (size_t k = 0; k < objects[i].visual.size(); ++k)
      if (objects[i].visual[k].type == ObjectPiece::Type::kMesh)
        AppendMeshAsset(x, MeshName('v', i, k), objects[i].visual[k]);
  }
  x << "  </asset>\n";
  x << "  <worldbody>\n"
    << "    <light directional=\"true\" pos=\"0 0 3\" dir=\"0.2 0.3 -1\" castshadow=\"false\" diffuse=\"0.6 0.6 0.6\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"6 6 0.1\" pos=\"0 0 -0.75\" rgba=\"0.35 0.35 0.38 1\" group=\"0\"/>\n"
    << "    <geom name=\"table\" type=\"box\" size=\"" << w.table_size.x() / 2 << ' '
    << w.table_size.y() / 2 << ' ' << kTableThickness / 2 << "\" pos=\"0 0 " << -kTableThickness / 2
    << "\" friction=\"" << w.table_friction << " 0.005 0.0001\" rgba=\"0.62 0.5 0.38 1\" group=\"0\"/>\n";
  AppendBin(x, w.bin);
  const Eigen::Vector2d drop = DropTableSize(n);
  x << "    <geom name=\"drop_table\" type=\"box\" size=\"" << drop.x() / 2 << ' ' << drop.y() / 2
    << ' ' << kTableThickness / 2 << "\" pos=\"" << w.drop_zone_x << " 0 " << -kTableThickness / 2
    << "\" friction=\"" << w.table_friction << " 0.005 0.0001\" rgba=\"0.45 0.5 0.6 1\" group=\"0\"/>\n";
  {
    // Overview camera for pictures: in front of the table, looking down at it.
    const Eigen::Vector3d eye(0.62, 0.0, 0.55);
    const Eigen::Vector3d z_cam = eye.normalized();  // MuJoCo cameras look along -z
    const Eigen::Vector3d x_cam = Eigen::Vector3d::UnitZ().cross(z_cam).normalized();
    const Eigen::Vector3d y_cam = z_cam.cross(x_cam);
    x << "    <camera name=\"overview\" pos=\"" << Vec(eye) << "\" xyaxes=\"" << Vec(x_cam) << ' '
      << Vec(y_cam) << "\" fovy=\"50\"/>\n";
  }
  AppendGripper(x, g, c, false);
  x << "    <body name=\"gripper_mocap\" mocap=\"true\" pos=\"0 0 1\"/>\n";
  AppendGripper(x, g, c, true);
  for (int i = 0; i < n; ++i) {
    const auto& o = objects[i];
    x << "    <body name=\"obj_" << i << "\" pos=\"" << w.drop_zone_x << " 0 1\">\n"
      << "      <joint type=\"free\" damping=\"" << kObjectDamping << "\"/>\n";
    // With a visual mesh the pieces only collide (group 2, not rendered).
    const char* cls = o.visual.empty() ? "object" : "object_collision";
    for (size_t k = 0; k < o.pieces.size(); ++k)
      AppendObjectGeom(x, o, o.pieces[k], cls, MeshName('m', i, k));
    for (size_t k = 0; k < o.visual.size(); ++k)
      AppendObjectGeom(x, o, o.visual[k], "object_visual", MeshName('v', i, k));
    x << "    </body>\n";
  }
  x << "  </worldbody>\n";
  x << "  <equality>\n    <weld body1=\"gripper\" body2=\"gripper_mocap\" solref=\"0.01 1\" solimp=\"0.95 0.99 0.001\"/>\n";
  AppendFingerEquality(x, w);
  x << "  </equality>\n";
  x << "  <contact>\n    <exclude body1=\"gripper_finger_l\" body2=\"gripper_finger_r\"/>\n  </contact>\n";
  AppendFingerDrive(x, g, w);
  x << "</mujoco>\n";
  return x.str();
}

World::World(const SimConfig& config, const GripperConfig& gripper, std::vector<ObjectSpec> objects)
    : config_(config), gripper_(gripper), objects_(std::move(objects)) {
  ThrowIfInvalid(config_, "sim");
  ThrowIfInvalid(gripper_, "planner.gripper");
  for (const auto& o : objects_) CheckObjectSpec(o);
  GADS_THROW_UNLESS(config_.world.pad_thickness <= gripper_.finger_thickness,
                    "sim.world.pad_thickness = " << config_.world.pad_thickness
                        << ": must be <= planner.gripper.finger_thickness = "
                        << gripper_.finger_thickness);
  const std::string xml = BuildMjcf(config_, gripper_, objects_);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "gads_world.xml";
  GADS_THROW_UNLESS(mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) == 0,
                    "MuJoCo VFS: cannot hold the world XML");
  const int idx = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1024] = "";
  {
    // MuJoCo 2.2's XML loader keeps global state: one load at a time.
    static std::mutex load_mutex;
    std::lock_guard<std::mutex> lock(load_mutex);
    model_ = mj_loadXML(kName, vfs.get(), error, sizeof(error));
  }
  mj_deleteVFS(vfs.get());
  GADS_THROW_UNLESS(model_ != nullptr, "MuJoCo rejected the world: " << error);
  // Give each object its specified total mass (geoms were compiled with the
  // default density): scale body mass and inertia.
  for (int i = 0; i < num_objects(); ++i) {
    const int b = mj_name2id(model_, mjOBJ_BODY, ("obj_" + std::to_string(i)).c_str());
    const double s = objects_[i].mass / model_->body_mass[b];
    model_->body_mass[b] *= s;
    for (int k = 0; k < 3; ++k) model_->body_inertia[3 * b + k] *= s;
  }
  data_ = mj_makeData(model_);
  mj_setConst(model_, data_);
  mj_resetData(model_, data_);
  SetClipPlanes(config_.camera, model_);

  auto body = [&](const std::string& name) {
    const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
    GADS_THROW_UNLESS(id >= 0, "world: body " << name << " missing");
    return id;
  };
  for (int i = 0; i < num_objects(); ++i) {
    const int b = body("obj_" + std::to_string(i));
    obj_body_.push_back(b);
    const int j = model_->body_jntadr[b];
    obj_qpos_.push_back(model_->jnt_qposadr[j]);
    obj_qvel_.push_back(model_->jnt_dofadr[j]);
  }
  removed_.assign(num_objects(), true);
  obj_geom_collision_.resize(num_objects());
  for (int gi = 0; gi < model_->ngeom; ++gi) {
    const int i = ObjectOfBody(model_->geom_bodyid[gi]);
    if (i >= 0) obj_geom_collision_[i].push_back({gi, model_->geom_contype[gi], model_->geom_conaffinity[gi]});
  }
  gripper_body_ = body("gripper");
  gripper_qpos_ = model_->jnt_qposadr[model_->body_jntadr[gripper_body_]];
  gripper_qvel_ = model_->jnt_dofadr[model_->body_jntadr[gripper_body_]];
  mocap_ = model_->body_mocapid[body("gripper_mocap")];
  ghost_mocap_ = model_->body_mocapid[body("ghost")];
  const char* fingers[2] = {"gripper_finger_l", "gripper_finger_r"};
  for (int s = 0; s < 2; ++s) {
    const int j = mj_name2id(model_, mjOBJ_JOINT, (std::string(fingers[s]) + "_joint").c_str());
    finger_qpos_[s] = model_->jnt_qposadr[j];
    finger_qvel_[s] = model_->jnt_dofadr[j];
    finger_act_[s] = config_.world.finger_coupling ? 0 : s;
    finger_body_[s] = body(fingers[s]);
    ghost_finger_geom_[s] =
        mj_name2id(model_, mjOBJ_GEOM, s == 0 ? "ghost_finger_l" : "ghost_finger_r");
    model_->dof_damping[finger_qvel_[s]] = config_.world.finger_damping;
  }
  if (config_.world.bin.enabled) {
    bin_geom_begin_ = mj_name2id(model_, mjOBJ_GEOM, "bin_floor");
    bin_geom_end_ = mj_name2id(model_, mjOBJ_GEOM, "bin_wall_3") + 1;
    GADS_INVARIANT(bin_geom_begin_ >= 0 && bin_geom_end_ == bin_geom_begin_ + 5,
                   "World: the bin's geoms are not consecutive, its floor first");
  }
  gripper_geom_begin_ = mj_name2id(model_, mjOBJ_GEOM, "gripper_palm");
  gripper_geom_end_ = gripper_geom_begin_ + 1;
  while (gripper_geom_end_ < model_->ngeom &&
         (model_->geom_bodyid[gripper_geom_end_] == finger_body_[0] ||
          model_->geom_bodyid[gripper_geom_end_] == finger_body_[1]))
    ++gripper_geom_end_;
  wrist_cam_ = mj_name2id(model_, mjOBJ_CAMERA, "wrist");
  overview_cam_ = mj_name2id(model_, mjOBJ_CAMERA, "overview");
  Reset();
}

void World::Reset() {
  mj_resetData(model_, data_);
  steps_ = 0;
  // Gravity compensation of the floating gripper (the arm carries it).
  for (int b = 0; b < model_->nbody; ++b) {
    int root = b;
    while (root > 0 && model_->body_parentid[root] != 0) root = model_->body_parentid[root];
    if (root == gripper_body_)
      data_->xfrc_applied[6 * b + 2] = -model_->opt.gravity[2] * model_->body_mass[b];
  }
  for (int i = 0; i < num_objects(); ++i) RemoveObject(i);
  Pose home = Pose::Identity();
  home.translation() = Eigen::Vector3d(0, 0, config_.attempt.view_height);
  home.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // camera straight down
  TeleportGripper(GripperPoseForCamera(home));
  SetOpening(gripper_.max_opening);
  ShowGhost(nullptr, 0);
  Forward();
}

World::~World() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

Pose World::BodyPose(int b) const {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * b);
  X.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->xmat + 9 * b);
  return X;
}

Pose World::ObjectPose(int i) const {
  const double* q = data_->qpos + obj_qpos_[i];
  return MakePose({q[0], q[1], q[2]}, Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized());
}

void World::SetObjectPose(int i, const Pose& X) {
  double* q = data_->qpos + obj_qpos_[i];
  const Eigen::Quaterniond r(X.linear());
  q[0] = X.translation().x(); q[1] = X.translation().y(); q[2] = X.translation().z();
  q[3] = r.w(); q[4] = r.x(); q[5] = r.y(); q[6] = r.z();
  std::fill(data_->qvel + obj_qvel_[i], data_->qvel + obj_qvel_[i] + 6, 0.0);
  SetParked(i, false);
}

void World::SetParked(int i, bool parked) {
  removed_[i] = parked;
  for (const auto& g : obj_geom_collision_[i]) {
    model_->geom_contype[g.geom] = parked ? 0 : g.contype;
    model_->geom_conaffinity[g.geom] = parked ? 0 : g.conaffinity;
  }
  // A parked object floats at rest in its slot: gravity cancelled, no contacts.
  const int b = obj_body_[i];
  data_->xfrc_applied[6 * b + 2] = parked ? -model_->opt.gravity[2] * model_->body_mass[b] : 0.0;
}

void World::GetObjectQpos(int i, Eigen::Vector3d* p, Eigen::Vector4d* q) const {
  const double* x = data_->qpos + obj_qpos_[i];
  *p = Eigen::Vector3d(x[0], x[1], x[2]);
  *q = Eigen::Vector4d(x[3], x[4], x[5], x[6]);
}

void World::SetObjectQpos(int i, const Eigen::Vector3d& p, const Eigen::Vector4d& q) {
  double* x = data_->qpos + obj_qpos_[i];
  for (int k = 0; k < 3; ++k) x[k] = p[k];
  for (int k = 0; k < 4; ++k) x[3 + k] = q[k];
  std::fill(data_->qvel + obj_qvel_[i], data_->qvel + obj_qvel_[i] + 6, 0.0);
  SetParked(i, false);
}

double World::ObjectSpeed(int i) const {
  return Eigen::Map<const Eigen::Vector3d>(data_->qvel + obj_qvel_[i]).norm();
}

bool World::OnTable(int i) const {
  if (removed_[i]) return false;
  const double* q = data_->qpos + obj_qpos_[i];
  return q[2] > -0.02 && std::abs(q[0]) < config_.world.table_size.x() / 2 &&
         std::abs(q[1]) < config_.world.table_size.y() / 2;
}

std::vector<int> World::ObjectsOnTable() const {
  std::vector<int> v;
  for (int i = 0; i < num_objects(); ++i)
    if (OnTable(i)) v.push_back(i);
  return v;
}

Pose World::ParkingPose(int i) const {
  const int n = num_objects();
  const int cols = SlotColumns(n);
  const int rows = (n + cols - 1) / cols;
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(config_.world.drop_zone_x + ((i % cols) - 0.5 * (cols - 1)) * kSlotSpacing,
                                    ((i / cols) - 0.5 * (rows - 1)) * kSlotSpacing,
                                    objects_[i].bounding_radius + 0.005);
  return X;
}

void World::RemoveObject(int i) {
  SetObjectPose(i, ParkingPose(i));
  SetParked(i, true);
}

std::vector<int> World::RemoveFallenObjects() {
  std::vector<int> fallen;
  for (int i = 0; i < num_objects(); ++i)
    if (!removed_[i] && !OnTable(i)) {
      RemoveObject(i);
      fallen.push_back(i);
    }
  return fallen;
}

void World::TeleportGripper(const Pose& X_WG) {
  CommandGripper(X_WG);
  double* q = data_->qpos + gripper_qpos_;
  const Eigen::Quaterniond r(X_WG.linear());
  q[0] = X_WG.translation().x(); q[1] = X_WG.translation().y(); q[2] = X_WG.translation().z();
  q[3] = r.w(); q[4] = r.x(); q[5] = r.y(); q[6] = r.z();
  std::fill(data_->qvel + gripper_qvel_, data_->qvel + gripper_qvel_ + 6, 0.0);
}

void World::CommandGripper(const Pose& X_WG) {
  const Eigen::Quaterniond r(X_WG.linear());
  for (int k = 0; k < 3; ++k) data_->mocap_pos[3 * mocap_ + k] = X_WG.translation()[k];
  double* q = data_->mocap_quat + 4 * mocap_;
  q[0] = r.w(); q[1] = r.x(); q[2] = r.y(); q[3] = r.z();
}

Pose World::CommandedGripperPose() const {
  const double* p = data_->mocap_pos + 3 * mocap_;
  const double* q = data_->mocap_quat + 4 * mocap_;
  return MakePose({p[0], p[1], p[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized());
}

Pose World::GripperPose() const {
  const double* q = data_->qpos + gripper_qpos_;
  return MakePose({q[0], q[1], q[2]}, Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized());
}

void World::CommandOpening(double width) {
  const double w = std::clamp(width, gripper_.min_opening, gripper_.max_opening);
  const double travel = gripper_.max_opening - w;  // q_l + q_r
  if (config_.world.finger_coupling) {
    data_->ctrl[finger_act_[0]] = travel;
  } else {
    for (int s = 0; s < 2; ++s) data_->ctrl[finger_act_[s]] = travel / 2;
  }
}

void World::SetOpening(double width) {
  CommandOpening(width);
  const double w = std::clamp(width, gripper_.min_opening, gripper_.max_opening);
  for (int s = 0; s < 2; ++s) {
    data_->qpos[finger_qpos_[s]] = (gripper_.max_opening - w) / 2;
    data_->qvel[finger_qvel_[s]] = 0;
  }
}

double World::Opening() const {
  return gripper_.max_opening - data_->qpos[finger_qpos_[0]] - data_->qpos[finger_qpos_[1]];
}

double World::GripperContactForce(double* penetration) const {
  double force = 0, depth = 0;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const bool g1 = con.geom1 >= gripper_geom_begin_ && con.geom1 < gripper_geom_end_;
    const bool g2 = con.geom2 >= gripper_geom_begin_ && con.geom2 < gripper_geom_end_;
    if (g1 == g2) continue;
    mjtNum f[6];
    mj_contactForce(model_, data_, c, f);
    force += std::abs(f[0]);
    depth = std::max(depth, -con.dist);
  }
  if (penetration) *penetration = depth;
  return force;
}

int World::GripperContacts() const {
  int n = 0;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const bool g1 = con.geom1 >= gripper_geom_begin_ && con.geom1 < gripper_geom_end_;
    const bool g2 = con.geom2 >= gripper_geom_begin_ && con.geom2 < gripper_geom_end_;
    if (g1 != g2) ++n;
  }
  return n;
}

bool World::TouchesFingers(int i) const {
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const int b1 = model_->geom_bodyid[con.geom1], b2 = model_->geom_bodyid[con.geom2];
    const bool f1 = IsFingerBody(b1), f2 = IsFingerBody(b2);
    if ((f1 && b2 == obj_body_[i]) || (f2 && b1 == obj_body_[i])) return true;
  }
  return false;
}

int World::ObjectOfBody(int b) const {
  for (int i = 0; i < num_objects(); ++i)
    if (obj_body_[i] == b) return i;
  return -1;
}

void World::ShowGhost(const Pose* X_WG, double width) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(0, 0, -5);
  if (X_WG) X = *X_WG;
  const Eigen::Quaterniond r(X.linear());
  for (int k = 0; k < 3; ++k) data_->mocap_pos[3 * ghost_mocap_ + k] = X.translation()[k];
  double* q = data_->mocap_quat + 4 * ghost_mocap_;
  q[0] = r.w(); q[1] = r.x(); q[2] = r.y(); q[3] = r.z();
  const double w = std::clamp(width, gripper_.min_opening, gripper_.max_opening);
  // The ghost's fingers are fixed bodies: move their bodies' offsets.
  for (int s = 0; s < 2; ++s) {
    const int b = model_->geom_bodyid[ghost_finger_geom_[s]];
    model_->body_pos[3 * b] = (s == 0 ? -1 : 1) * (w / 2 + gripper_.finger_thickness / 2);
  }
}

Pose World::CameraPose(int cam) const {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Map<const Eigen::Vector3d>(data_->cam_xpos + 3 * cam);
  const Eigen::Matrix3d R_WM =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->cam_xmat + 9 * cam);
  // OpenCV camera: x_C = x_M, y_C = -y_M, z_C = -z_M.
  X.linear() = R_WM * Eigen::Vector3d(1, -1, -1).asDiagonal();
  return X;
}

Pose World::X_GC() const {
  Pose X = Pose::Identity();
  X.translation() = config_.camera.p_GC;
  return X;
}

Pose World::GripperPoseForCamera(const Pose& X_WC) const { return X_WC * X_GC().inverse(); }

void World::UseSettlingPhysics(bool on) {
  const WorldConfig& w = config_.world;
  mjOption& opt = model_->opt;
  opt.integrator = on ? mjINT_EULER : IntegratorOf(w.integrator);
  opt.cone = on || w.cone == "pyramidal" ? mjCONE_PYRAMIDAL : mjCONE_ELLIPTIC;
  opt.impratio = on ? 1.0 : w.impratio;
  opt.timestep = on ? std::max(w.timestep, 0.004) : w.timestep;
  opt.tolerance = on ? std::max(w.solver_tolerance, 1e-6) : w.solver_tolerance;
}

void World::Forward() { mj_forward(model_, data_); }

void World::Step(int n) {
  for (int k = 0; k < n; ++k) mj_step(model_, data_);
  steps_ += n;
}

void World::StepFor(double seconds) {
  Step(std::max(0, static_cast<int>(std::lround(seconds / model_->opt.timestep))));
}

double World::Settle(double speed, double max_time) {
  const double t0 = time();
  const int chunk = std::max(1, static_cast<int>(std::lround(0.02 / model_->opt.timestep)));
  int calm = 0;  // consecutive checks with everything at rest
  while (time() - t0 < max_time && calm < 3) {
    Step(chunk);
    bool rest = true;
    for (int i = 0; i < num_objects() && rest; ++i)
      if (!removed_[i] && ObjectSpeed(i) > speed) rest = false;
    calm = rest ? calm + 1 : 0;
  }
  return time() - t0;
}

}  // namespace gads::sim
