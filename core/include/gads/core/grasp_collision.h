#pragma once
/// @file
/// Collision checking of the whole gripper in 3-D against the observed point
/// cloud of one frame: the palm, both fingers at the commanded opening and
/// the volume they sweep on the approach from the pre-grasp pose, plus the
/// table plane for the fingertips and, optionally, the space the camera
/// could not see (docs/configuration.md, `collision`).
///
/// Geometry (frame G of gripper.h: z_G approach, x_G closing axis, origin
/// midway between the fingertips). The gripper starts at the pre-grasp pose,
/// gripper.pregrasp_distance back along -z_G, and translates along +z_G to
/// the grasp. A box translated along its own z axis sweeps a longer box, so
/// the whole approach is three boxes in G:
///
///   palm:    |x| <= palm_width/2, |y| <= palm_depth/2,
///            z in [-finger_length - palm_height - pregrasp_distance, -finger_length]
///   fingers: x in +-[w/2, w/2 + finger_thickness], |y| <= finger_width/2,
///            z in [-finger_length - pregrasp_distance, 0]
///
/// with w = width + opening_margin (the opening the executor commands). Each
/// box is inflated by `clearance` on every face but the palm's front face
/// (z = -finger_length): the quality model's deepest insertion puts the
/// target's top right below it (about 1 mm away), and an obstacle met
/// head-on there stops a guarded approach instead of being swept aside. The
/// region between the pads (|x| < w/2) is not part of the volume: the
/// object being grasped lies there. An observed point inside the palm or a
/// finger at the grasp pose is a palm or finger collision; one inside only
/// the part swept on the way there is a sweep collision.
///
/// Table: observed points at most `table_band` above the table plane (or
/// below it) are the table. Instead of testing them one by one (the plane's
/// noise and the clearance would veto every grasp that ends near the
/// table), the corners of the palm and fingers at the grasp pose are tested
/// against the plane: lower than `table_tolerance` below it is a table
/// collision.
///
/// Search structure: none; a plain transform-and-test over part of the
/// organized cloud. Every observed point inside a box projects inside the
/// projection of the box's corners, so Check() projects the 24 corners into
/// the input image and tests only the pixels of their bounding rectangle
/// (exact; the whole image when a corner lies behind the camera). Nothing is
/// built per frame. Measured against pcl::octree::OctreePointCloudSearch
/// (1 cm leaves, built over the non-table points) with boxSearch on the
/// axis-aligned bounds of each box and the same exact test, on 640 x 480
/// synthetic clutter frames (5 scenes of 14 objects, 200 planned grasps,
/// identical point counts; development VM, one thread): this walk 0.052 ms
/// per grasp; the octree 1.65 ms to build per frame (13k-19k points) plus
/// 0.014 ms per grasp. The octree pays off only beyond ~43 checks per
/// frame; a view checks its candidates only until top_n are collision-free
/// (5 to 13 checks on the golden-plan scenes, at most candidate_factor x
/// top_n = 20), so the walk is 3x cheaper per plan (about 0.5 ms). The same
/// walk also answers the unknown-space test (a pixel's ray clipped to the
/// boxes, behind the surface the pixel observed), which a point index
/// cannot.

#include <string>
#include <vector>

#include "gads/core/gripper.h"
#include "gads/core/pose.h"
#include "gads/core/scene.h"

namespace gads {

/// How the checker treats space the input camera did not observe.
enum class UnknownSpace {
  /// Only observed points are obstacles. The default: in the simulator
  /// kOccupied was no better and rejected more plans (docs/results.md).
  kFree,
  /// A part of the gripper volume that lies behind an observed surface
  /// (farther along the pixel's ray than the observed depth by more than
  /// `shadow_margin`) is occupied. Pixels without depth and space outside
  /// the image stay free.
  kOccupied,
};

/// "free", "occupied".
const char* ToString(UnknownSpace value);
/// Parses "free" or "occupied"; throws InputError listing the choices.
UnknownSpace ParseUnknownSpace(const std::string& name);

/// Parameters of the collision check (SI units).
struct CollisionConfig {
  bool enabled = true;            ///< false: the planner returns grasps unchecked
  double clearance = 0.003;       ///< every box is inflated by this [m], >= 0
  /// Observed points at most this high above the table plane are the table
  /// (tested through the plane, not one by one) [m], >= 0.
  double table_band = 0.005;
  /// The fingertips (any corner of the palm or fingers) may go this far
  /// below the table plane [m], >= 0.
  double table_tolerance = 0.005;
  /// The fingers are checked at width + this: the extra opening the executor
  /// commands at the pre-grasp (gads-sim's attempt.opening_margin) [m], >= 0.
  double opening_margin = 0.01;
  UnknownSpace unknown_space = UnknownSpace::kFree;  ///< unseen space: free or occupied
  /// unknown_space occupied: a ray segment counts only this far behind the
  /// observed surface [m], >= 0.
  double shadow_margin = 0.01;
  /// Points (or, for unknown space, pixels) inside the volume needed for a
  /// collision, >= 1 (1: a single point vetoes).
  int min_points = 1;
  /// The planner checks up to candidate_factor * top_n distinct grasps of a
  /// view, best first, and keeps the top_n collision-free ones, in [1, 100].
  int candidate_factor = 4;
  /// Second sight: the clouds of the frames seen before it (the overview,
  /// PlanOptions::earlier_frames) join the check in the world frame, so a
  /// side the second camera cannot see but the first one saw still counts
  /// (FusedCollisionChecker). false: the second sight's own cloud only.
  bool fuse_frames = true;

  /// Checks every bound above (gads::Checker); names the violated field.
  bool IsValid(std::string* error) const;
};

/// The part of the gripper volume a collision was found in.
enum class CollisionPart {
  kNone,     ///< no collision
  kTable,    ///< a corner of the palm or a finger below the table plane
  kPalm,     ///< observed points in the palm at the grasp pose
  kFinger,   ///< observed points in a finger at the grasp pose
  kSweep,    ///< observed points in the volume swept from the pre-grasp pose
  kUnknown,  ///< unknown_space occupied: the volume reaches behind an observed surface
};

/// "none", "table", "palm", "finger", "sweep", "unknown".
const char* ToString(CollisionPart part);

/// What one check found.
struct CollisionResult {
  bool collides = false;  ///< true when any part collides
  /// The first colliding part in the order table, palm, finger, sweep,
  /// unknown (kNone when collision-free).
  CollisionPart part = CollisionPart::kNone;
  int points = 0;          ///< observed points inside the (inflated) volume, all parts
  int palm_points = 0;     ///< of them in the palm at the grasp pose
  int finger_points = 0;   ///< of them in a finger at the grasp pose (not in the palm)
  int sweep_points = 0;    ///< of them only in the swept volume
  int unknown_pixels = 0;  ///< unknown_space occupied: pixels whose ray meets the
                           ///< volume behind the observed surface (0 when free)
  /// Deepest observed point inside the volume: its distance inside the
  /// nearest face of the un-inflated box [m] (negative: only within the
  /// clearance shell; 0 without points).
  double penetration = 0.0;
  /// Lowest corner of the palm and fingers at the grasp pose below the table
  /// plane [m] (negative: above it).
  double table_penetration = 0.0;
};

/// Checks grasps of one frame against its observed cloud. Built once per
/// frame, immutable afterwards; Check() may be called from several threads
/// at once.
class GraspCollisionChecker {
 public:
  /// Validates `gripper` and `config` (throws InputError naming the field)
  /// and requires a scene with a table (status kOk or kNoObjects; else
  /// InputError). `scene` is borrowed: it must outlive the checker, which
  /// reads its organized cloud, intrinsics and table plane (nothing is
  /// copied). The configs are copied.
  GraspCollisionChecker(const Scene& scene, const GripperConfig& gripper,
                        const CollisionConfig& config);

  /// Checks the gripper at X_CG (pose of gripper G in the input camera C of
  /// the scene) with jaw opening `width` [m], approaching from
  /// gripper.pregrasp_distance back along -z_G. Throws InputError when X_CG
  /// is not rigid or width is not finite.
  CollisionResult Check(const Pose& X_CG, double width) const;

  /// The gripper geometry in use.
  const GripperConfig& gripper() const { return gripper_; }
  /// The parameters in use.
  const CollisionConfig& config() const { return config_; }

 private:
  const Scene& scene_;     // borrowed; outlives the checker
  GripperConfig gripper_;  // copied
  CollisionConfig config_; // copied
};

/// The gripper checked against several frames of one scene (the second
/// sight and the overview before it): a grasp collides when it collides in
/// any frame. Each frame is tested by its own GraspCollisionChecker in its
/// own camera, the grasp carried there through the world frame
/// (X_CkG = X_WCk^-1 * X_WC0 * X_C0G), so each frame keeps its own table
/// plane and, with unknown_space occupied, its own shadows (the union of the
/// frames' unseen space: conservative where one frame saw what the other
/// did not). Immutable after construction; Check() may be called from
/// several threads at once.
class FusedCollisionChecker {
 public:
  /// `primary`: the frame the grasps are expressed in (X_C0G); `earlier`:
  /// other frames of the same scene, their X_WC in the same world frame as
  /// primary's. Frames without a table (status kNoTable) are skipped. All
  /// scenes are borrowed and must outlive the checker; `earlier` itself
  /// (the vector) may go away. Throws InputError as GraspCollisionChecker.
  FusedCollisionChecker(const Scene& primary, const std::vector<const Scene*>& earlier,
                        const GripperConfig& gripper, const CollisionConfig& config);

  /// The check of the first frame (primary first) in which the gripper at
  /// X_C0G (in the primary camera) with opening `width` collides, or the
  /// primary frame's collision-free result.
  CollisionResult Check(const Pose& X_C0G, double width) const;

  /// Frames checked (1 + the earlier frames with a table).
  int frames() const { return static_cast<int>(checkers_.size()); }

 private:
  std::vector<GraspCollisionChecker> checkers_;  // primary first
  std::vector<Pose> X_CkC0_;                     // from the primary camera into frame k's
};

}  // namespace gads
