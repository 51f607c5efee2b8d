#pragma once
/// @file
/// The pluggable parts of gads-driver, the template of a robot-side process:
/// a GraspExecutor receives every plan that carries a grasp, and a
/// CameraMover may take the second-sight frame at the returned viewpoint.
/// Adapt these to your robot: implement GraspExecutor::Execute with your
/// motion stack and CameraMover::MoveAndCapture with your arm and camera.

#include <memory>
#include <optional>
#include <string>

#include "gads/core/depth_image.h"
#include "gads/core/pose.h"
#include "gads/plan_t.hpp"
#include "grasp_choice.h"

namespace lcm {
class LCM;
}  // namespace lcm

namespace gads::driver {

/// Executes grasps. Called on the driver's thread, one plan at a time.
class GraspExecutor {
 public:
  virtual ~GraspExecutor() = default;
  /// Short name for logs ("log", "lcm").
  virtual std::string name() const = 0;
  /// Executes `choice.grasp` of `plan` (plan.has_grasp is true): the plan's
  /// grasp, or the alternative the reach check fell back to
  /// (choice.alternative >= 1). `provisional`: the grasp comes from the
  /// OVERVIEW's virtual view (no second sight was taken).
  virtual void Execute(const plan_t& plan, const GraspChoice& choice, bool provisional) = 0;
};

/// Prints one line per grasp to stdout (for dry runs and tests).
class LogExecutor : public GraspExecutor {
 public:
  std::string name() const override { return "log"; }
  void Execute(const plan_t& plan, const GraspChoice& choice, bool provisional) override;
};

/// Publishes a gads.grasp_command_t per grasp on `channel` (a robot
/// controller subscribes to it). The pre-grasp pose is X_WG backed off by
/// `pregrasp_offset` metres along -z_G.
class LcmCommandExecutor : public GraspExecutor {
 public:
  /// `lcm`: the bus (not owned; must outlive the executor).
  LcmCommandExecutor(::lcm::LCM* lcm, std::string channel, double pregrasp_offset);
  std::string name() const override { return "lcm"; }
  void Execute(const plan_t& plan, const GraspChoice& choice, bool provisional) override;

 private:
  ::lcm::LCM* lcm_;
  std::string channel_;
  double pregrasp_offset_;
};

/// A frame taken by the robot's camera.
struct CapturedFrame {
  DepthImage image;            ///< depth [m] + intrinsics
  std::optional<Pose> X_WC;    ///< where the camera really was (nullopt: at X_WV)
};

/// Moves the camera to the second-sight viewpoint and captures a frame.
class CameraMover {
 public:
  virtual ~CameraMover() = default;
  /// Moves to X_WV and returns the frame, or std::nullopt when this robot
  /// cannot (then the provisional grasp is executed).
  virtual std::optional<CapturedFrame> MoveAndCapture(const Pose& X_WV) = 0;
};

/// Recorded data has no camera to move: always std::nullopt.
class NoCameraMover : public CameraMover {
 public:
  std::optional<CapturedFrame> MoveAndCapture(const Pose&) override { return std::nullopt; }
};

}  // namespace gads::driver
