#pragma once
/// @file
/// Parallel-jaw gripper geometry: one source of truth for the planner's
/// quality model and the simulator's gripper. Frame G (docs/frames.md):
/// z_G = approach (into the scene), x_G = closing axis, y_G = z_G x x_G,
/// origin at the grasp point: midway between the two fingertips (the tips of
/// the inner pad faces). Fingers span z_G in [-finger_length, 0]; the palm
/// starts at z_G = -finger_length and extends to -finger_length - palm_height.

#include <string>

namespace gads {

/// Gripper dimensions [m]; defaults: a common 85 mm parallel-jaw gripper.
struct GripperConfig {
  double max_opening = 0.085;      ///< inner distance of open pads, > min_opening
  double min_opening = 0.0;        ///< inner distance of closed pads, >= 0
  double finger_width = 0.022;     ///< pad extent along y_G, > 0
  double finger_thickness = 0.010; ///< finger extent along x_G, > 0
  double finger_length = 0.045;    ///< finger extent along z_G, > 0
  double palm_width = 0.125;       ///< palm extent along x_G, >= max_opening
  double palm_depth = 0.040;       ///< palm extent along y_G, > 0
  double palm_height = 0.060;      ///< palm extent along z_G, > 0
  double max_force = 60.0;         ///< closing force limit [N], > 0 (simulator)
  /// Pre-grasp pose: this far back along -z_G from the grasp; the approach
  /// translates along +z_G from there [m], > 0. The planner's collision
  /// check sweeps the gripper over it; gads-sim places the gripper there.
  double pregrasp_distance = 0.10;

  /// Checks every bound above; names the violated field.
  bool IsValid(std::string* error) const;
};

}  // namespace gads
