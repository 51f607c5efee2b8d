#pragma once
/// @file
/// The MuJoCo world of one scene: a table, a drop-zone table, the objects of
/// the scene (free bodies), a floating parallel-jaw gripper built from the
/// planner's GripperConfig, a wrist depth camera and an overview camera.
/// Gripper frame G as in gads/core/gripper.h; world frame W: z up, the table
/// top at z_W = 0, its centre at the origin. Not thread-safe: one World per
/// thread (MuJoCo models and data are cheap to copy by rebuilding).

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "gads/core/gripper.h"
#include "gads/core/pose.h"
#include "gads/sim/objects.h"
#include "gads/sim/sim_config.h"

namespace gads::sim {

/// The MJCF text of a world (for inspection and tests); see World.
std::string BuildMjcf(const SimConfig& config, const GripperConfig& gripper,
                      const std::vector<ObjectSpec>& objects);

/// A compiled world with its state. Owns its mjModel and mjData.
class World {
 public:
  /// Compiles the world for `objects` (in scene order; object i is body
  /// "obj_i"). Every object starts parked in its drop-zone slot, the gripper
  /// open at the top view. Throws InputError on an invalid config, gripper
  /// or object, or when MuJoCo rejects the model (its message included).
  World(const SimConfig& config, const GripperConfig& gripper,
        std::vector<ObjectSpec> objects);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const mjModel* model() const { return model_; }  ///< owned by the world
  mjData* data() { return data_; }                  ///< owned by the world
  const mjData* data() const { return data_; }      ///< owned by the world
  const SimConfig& config() const { return config_; }       ///< in use
  const GripperConfig& gripper() const { return gripper_; } ///< in use
  const std::vector<ObjectSpec>& objects() const { return objects_; }  ///< scene objects

  /// Resets the physics state: time 0, every object parked in its slot,
  /// the gripper open at the top view, at rest.
  void Reset();

  // ---- objects ----
  /// Number of objects in the scene.
  int num_objects() const { return static_cast<int>(objects_.size()); }
  /// Pose of object i in W (body frame).
  Pose ObjectPose(int i) const;
  /// Places object i at X_WO with zero velocity (call Forward() after).
  void SetObjectPose(int i, const Pose& X_WO);
  /// Object i's free-joint coordinates (position, quaternion w x y z).
  void GetObjectQpos(int i, Eigen::Vector3d* p, Eigen::Vector4d* q_wxyz) const;
  /// Sets object i's free-joint coordinates exactly, at rest.
  void SetObjectQpos(int i, const Eigen::Vector3d& p, const Eigen::Vector4d& q_wxyz);
  /// Linear speed of object i [m/s].
  double ObjectSpeed(int i) const;
  /// True when object i rests on the table (not removed, centre above the
  /// table top and inside its outline).
  bool OnTable(int i) const;
  /// Indices of the objects on the table.
  std::vector<int> ObjectsOnTable() const;
  /// Moves object i to its drop-zone slot (removed from the scene). A
  /// removed object floats at rest there without contacts (its geoms do not
  /// collide, its weight is cancelled), so it costs the solver nothing;
  /// SetObjectPose / SetObjectQpos bring it back.
  void RemoveObject(int i);
  /// Removes every object that left the table (fell off); returns them.
  std::vector<int> RemoveFallenObjects();
  /// True when object i was removed.
  bool Removed(int i) const { return removed_[i]; }
  /// Drop-zone slot pose of object i.
  Pose ParkingPose(int i) const;

  // ---- gripper ----
  /// Moves the gripper instantly to X_WG (mocap target and body), at rest.
  void TeleportGripper(const Pose& X_WG);
  /// Sets the commanded (mocap) pose; the gripper follows through a weld.
  void CommandGripper(const Pose& X_WG);
  /// Commanded pose.
  Pose CommandedGripperPose() const;
  /// Actual pose of the gripper body G.
  Pose GripperPose() const;
  /// Commands the finger opening [m] (clamped to [min_opening, max_opening]);
  /// each finger pushes with at most GripperConfig::max_force.
  void CommandOpening(double width);
  /// Teleports the fingers to `width` (at rest) and commands it.
  void SetOpening(double width);
  /// Current inner distance between the pads [m].
  double Opening() const;
  /// Sum of the contact normal forces on the gripper's geoms from anything
  /// else [N]; `penetration`: deepest gripper contact penetration [m].
  double GripperContactForce(double* penetration = nullptr) const;
  /// Number of contacts between gripper geoms and other geoms (any depth).
  int GripperContacts() const;
  /// True when object i touches a finger (pad or finger body).
  bool TouchesFingers(int i) const;
  /// True when MuJoCo body `b` is one of the two fingers.
  bool IsFingerBody(int b) const { return b == finger_body_[0] || b == finger_body_[1]; }
  /// True when MuJoCo geom `g` belongs to the gripper (palm or fingers).
  bool IsGripperGeom(int g) const { return g >= gripper_geom_begin_ && g < gripper_geom_end_; }
  /// True when MuJoCo geom `g` is part of the bin (WorldConfig::bin: its
  /// floor or a wall); always false without a bin.
  bool IsBinGeom(int g) const { return g >= bin_geom_begin_ && g < bin_geom_end_; }
  /// True when MuJoCo geom `g` is one of the bin's four walls (not its floor).
  bool IsBinWallGeom(int g) const { return g > bin_geom_begin_ && g < bin_geom_end_; }
  /// MuJoCo body id of object i.
  int ObjectBody(int i) const { return obj_body_[i]; }
  /// Object index of MuJoCo body `b`, or -1 when it is no object.
  int ObjectOfBody(int b) const;
  /// Pose X_GO of object i in the gripper frame G: X_WG^-1 X_WO.
  Pose ObjectInGripper(int i) const { return GripperPose().inverse() * ObjectPose(i); }
  /// Places the translucent picture-only gripper at X_WG with `width`
  /// (nullptr: hides it).
  void ShowGhost(const Pose* X_WG, double width);

  // ---- cameras ----
  /// MuJoCo id of the wrist depth camera ("wrist").
  int wrist_camera() const { return wrist_cam_; }
  /// MuJoCo id of the overview camera ("overview").
  int overview_camera() const { return overview_cam_; }
  /// Pose X_WC of a camera in OpenCV convention (x right, y down, z
  /// forward), converted from MuJoCo's (looks along -z, y up).
  Pose CameraPose(int cam_id) const;
  /// Gripper pose that puts the wrist camera at X_WC: X_WC * X_GC^-1.
  Pose GripperPoseForCamera(const Pose& X_WC) const;
  /// The mounting X_GC of the wrist camera.
  Pose X_GC() const;

  /// Switches the solver options to cheap settling physics (Euler,
  /// pyramidal cones, impratio 1, 4 ms steps, tolerance 1e-6) for dropping
  /// and settling scenes without the gripper, or back to the configured
  /// grasp physics (`on` = false).
  void UseSettlingPhysics(bool on);

  // ---- time ----
  /// Recomputes positions, contacts and sensors without stepping.
  void Forward();
  /// Advances `n` physics steps.
  void Step(int n = 1);
  /// Steps for `seconds` (rounded to steps).
  void StepFor(double seconds);
  /// Steps until every on-table object is slower than `speed` (checked
  /// every 20 ms, three checks in a row) or `max_time` passed; returns the time simulated [s].
  double Settle(double speed, double max_time);
  /// Simulated time [s].
  double time() const { return data_->time; }
  /// Physics steps since construction.
  long steps() const { return steps_; }

 private:
  Pose BodyPose(int body) const;
  /// Parks (no contacts, weight cancelled) or un-parks object i.
  void SetParked(int i, bool parked);

  /// A geom of an object with its compiled collision masks.
  struct GeomCollision {
    int geom;
    int contype, conaffinity;
  };

  SimConfig config_;
  GripperConfig gripper_;
  std::vector<ObjectSpec> objects_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::vector<int> obj_body_, obj_qpos_, obj_qvel_;
  std::vector<bool> removed_;
  std::vector<std::vector<GeomCollision>> obj_geom_collision_;  // per object
  int gripper_body_ = -1, gripper_qpos_ = -1, gripper_qvel_ = -1, mocap_ = -1;
  int ghost_mocap_ = -1;
  int finger_qpos_[2] = {-1, -1}, finger_qvel_[2] = {-1, -1}, finger_act_[2] = {-1, -1};
  int ghost_finger_geom_[2] = {-1, -1};
  int finger_body_[2] = {-1, -1};
  int gripper_geom_begin_ = 0, gripper_geom_end_ = 0;  // [begin, end) geoms of the gripper
  int bin_geom_begin_ = 0, bin_geom_end_ = 0;  // [begin, end) geoms of the bin (empty without one)
  int wrist_cam_ = -1, overview_cam_ = -1;
  long steps_ = 0;
};

}  // namespace gads::sim
