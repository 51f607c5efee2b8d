// Contact physics of the simulator's parallel-jaw grasps (docs/simulation.md,
// "Physics settings"). Each test asserts one behaviour a trustworthy grasp
// simulation needs; the `Reverted*` tests show that the setting that makes
// it hold is the one guarding it (reverting it alone breaks the behaviour).
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "gads/sim/attempt.h"
#include "gads/sim/objects.h"
#include "gads/sim/world.h"

namespace gads::sim {
namespace {

const ObjectSpec& Builtin(const std::string& name) { return FindObject(name); }

/// A box object with half extents `h` [m] and `mass` [kg].
ObjectSpec BoxObject(const std::string& name, const Eigen::Vector3d& h, double mass) {
  ObjectSpec s;
  s.name = name;
  ObjectPiece p;
  p.type = ObjectPiece::Type::kBox;
  p.size = h;
  s.pieces = {p};
  s.mass = mass;
  s.friction = 0.8;
  s.bounding_radius = h.norm();
  return s;
}

/// A vertical top-down grasp at (x, y) with the gripper origin (between the
/// fingertips) at height z, closing along x_W rotated by `yaw` about z_W.
GraspCommand TopDownGrasp(double x, double y, double z, double width, double yaw = 0) {
  GraspCommand g;
  g.X_WG.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                    Eigen::Vector3d(1, -1, -1).asDiagonal();
  g.X_WG.translation() = Eigen::Vector3d(x, y, z);
  g.width = width;
  return g;
}

/// One object resting at X_WO, settled.
std::unique_ptr<World> OneObjectWorld(const SimConfig& config, const ObjectSpec& object,
                                      const Pose& X_WO) {
  auto world = std::make_unique<World>(config, GripperConfig{}, std::vector<ObjectSpec>{object});
  world->SetObjectPose(0, X_WO);
  world->Forward();
  world->Settle(0.005, 1.0);
  return world;
}

/// Lift test: executes `grasp` on `object` at X_WO; returns the record.
AttemptRecord GraspAndLift(const SimConfig& config, const ObjectSpec& object, const Pose& X_WO,
                           const GraspCommand& grasp) {
  auto world = OneObjectWorld(config, object, X_WO);
  AttemptRecord rec;
  ExecuteGrasp(world.get(), grasp, &rec);
  return rec;
}

// ---- the scenarios (each returns the quantity its test bounds) ----

/// A box as a convex mesh (8 corners): MuJoCo collides it like a household
/// mesh object, one contact point per geom pair.
ObjectSpec MeshBoxObject(const std::string& name, const Eigen::Vector3d& h, double mass) {
  ObjectSpec s = BoxObject(name, h, mass);
  ObjectPiece& p = s.pieces[0];
  p.type = ObjectPiece::Type::kMesh;
  for (int i = 0; i < 8; ++i)
    p.vertices.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  return s;
}

/// 0.5 kg box, 5 cm across the jaws, grasped `offset` off its centre of
/// mass along its long side, lifted with the benchmark's profile: its motion
/// against the pads from closed to lifted [m] (1 when dropped).
double BoxSlip(const SimConfig& config, bool mesh = false, double offset = 0.0, double mass = 0.5) {
  const Eigen::Vector3d h(0.025, 0.05, 0.04);
  const ObjectSpec box = mesh ? MeshBoxObject("heavy_box", h, mass) : BoxObject("heavy_box", h, mass);
  const AttemptRecord r = GraspAndLift(config, box, MakePose({0, 0, h.z()}, Eigen::Quaterniond::Identity()),
                                       TopDownGrasp(0, offset, 0.035, 0.05));
  return r.outcome == Outcome::kSuccess ? r.slip : 1.0;
}

/// A 4 cm cube 1.5 cm off the jaws' centre along the closing axis: its
/// distance from the centre between the pads after closing [m] (1 when it
/// is not between the pads).
double OffCentreError(const SimConfig& config) {
  const ObjectSpec cube = BoxObject("cube", {0.02, 0.02, 0.02}, 0.2);
  auto world = OneObjectWorld(config, cube, MakePose({0.015, 0, 0.02}, Eigen::Quaterniond::Identity()));
  const GraspCommand g = TopDownGrasp(0, 0, 0.01, 0.07);
  world->TeleportGripper(g.X_WG);
  world->SetOpening(world->gripper().max_opening);
  world->Forward();
  world->CommandOpening(world->gripper().min_opening);
  world->StepFor(config.attempt.close_time);
  world->Forward();
  if (!world->TouchesFingers(0)) return 1.0;
  return std::abs(world->ObjectInGripper(0).translation().x());
}

/// A 6 mm plate lying flat (5 x 8 cm), pinched across its 5 cm with the
/// fingertips 2 mm above the table, lifted.
bool PlateLifted(const SimConfig& config) {
  const ObjectSpec plate = BoxObject("plate", {0.025, 0.04, 0.003}, 0.05);
  return GraspAndLift(config, plate, MakePose({0, 0, 0.003}, Eigen::Quaterniond::Identity()),
                      TopDownGrasp(0, 0, 0.002, 0.05))
             .outcome == Outcome::kSuccess;
}

/// The ball (6.8 cm), grasped through its centre.
bool SphereLifted(const SimConfig& config) {
  return GraspAndLift(config, Builtin("ball"), MakePose({0, 0, 0.034}, Eigen::Quaterniond::Identity()),
                      TopDownGrasp(0, 0, 0.02, 0.068))
             .outcome == Outcome::kSuccess;
}

/// The soda can (6.6 x 12 cm) lying along y_W, grasped across its diameter.
bool LyingCylinderLifted(const SimConfig& config) {
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  return GraspAndLift(config, Builtin("soda_can"), MakePose({0, 0, 0.033}, lying),
                      TopDownGrasp(0, 0, 0.02, 0.066))
             .outcome == Outcome::kSuccess;
}

/// The hexagonal block (a convex mesh, 6 cm across flats), standing.
bool MeshLifted(const SimConfig& config) {
  const ObjectSpec& hex = Builtin("hex_block");
  return GraspAndLift(config, hex, MakePose({0, 0, 0.036}, Eigen::Quaterniond::Identity()),
                      TopDownGrasp(0, 0, 0.04, 0.06))
             .outcome == Outcome::kSuccess;
}

// ---- reverted settings: each alone, as the simulator had them before ----
SimConfig Reverted(const std::string& what) {
  SimConfig c;
  auto& w = c.world;
  if (what == "pyramidal") w.cone = "pyramidal";
  if (what == "impratio1") w.impratio = 1;
  if (what == "euler") w.integrator = "Euler";
  if (what == "step4ms") w.timestep = 0.004, w.pad_timeconst = std::max(w.pad_timeconst, 0.008);
  if (what == "uncoupled") w.finger_coupling = false;
  if (what == "no_pads") w.pad_rows = 1, w.pad_columns = 1, w.pad_thickness = GripperConfig{}.finger_thickness;
  if (what == "no_priority") w.pad_priority = 0;
  if (what == "no_multiccd") w.multiccd = false;
  if (what == "noslip10") w.noslip_iterations = 10;
  if (what == "legacy" || what == "legacy_noslip10") {
    w.cone = "pyramidal", w.impratio = 1, w.integrator = "Euler", w.timestep = 0.004;
    w.pad_timeconst = 0.01, w.finger_coupling = false, w.pad_rows = 1, w.pad_columns = 1;
    w.pad_thickness = GripperConfig{}.finger_thickness, w.pad_priority = 0;
    w.solver_iterations = 30, w.solver_tolerance = 1e-6, w.multiccd = false;
    c.attempt.close_min_time = c.attempt.close_time;
    if (what == "legacy_noslip10") w.noslip_iterations = 10;
  }
  return c;
}

TEST(SimPhysics, HeavyBoxDoesNotSlipInTheLift) {
  EXPECT_LT(BoxSlip(SimConfig{}), 0.002);
  // The hard case: a mesh box (one contact point per geom pair) held 3 cm
  // off its centre of mass.
  EXPECT_LT(BoxSlip(SimConfig{}, /*mesh=*/true, /*offset=*/0.03), 0.002);
}
TEST(SimPhysics, HeavyMeshBoxHeldOffItsCentreOfMassDoesNotCreep) {
  // 1.5 kg (a full bottle), held 4 cm off its centre of mass: the pads must
  // not let it creep (the legacy cones let it move millimetres).
  EXPECT_LT(BoxSlip(SimConfig{}, /*mesh=*/true, /*offset=*/0.04, /*mass=*/1.5), 0.0003);
}
TEST(SimPhysics, OffCentreObjectEndsCentredBetweenThePads) {
  EXPECT_LT(OffCentreError(SimConfig{}), 0.003);
}
TEST(SimPhysics, ThinPlateLyingFlatIsPinchedAndLifted) { EXPECT_TRUE(PlateLifted(SimConfig{})); }
TEST(SimPhysics, SphereIsLifted) { EXPECT_TRUE(SphereLifted(SimConfig{})); }
TEST(SimPhysics, LyingCylinderIsLifted) { EXPECT_TRUE(LyingCylinderLifted(SimConfig{})); }
TEST(SimPhysics, MeshObjectIsLifted) { EXPECT_TRUE(MeshLifted(SimConfig{})); }

// The guards: with the setting reverted, the behaviour above breaks.
TEST(SimPhysics, RevertedLegacyPhysicsLetsTheHeavyMeshBoxSlip) {
  EXPECT_GE(BoxSlip(Reverted("legacy"), true, 0.03), 0.002);
}
TEST(SimPhysics, RevertedPyramidalConesLetTheHeavyBoxCreep) {
  EXPECT_GE(BoxSlip(Reverted("pyramidal"), true, 0.04, 1.5), 0.0003);
}
TEST(SimPhysics, RevertedImpratioOneLetsTheHeavyBoxCreep) {
  EXPECT_GE(BoxSlip(Reverted("impratio1"), true, 0.04, 1.5), 0.0003);
}
TEST(SimPhysics, RevertedUncoupledFingersLeaveTheObjectOffCentre) {
  EXPECT_GE(OffCentreError(Reverted("uncoupled")), 0.003);
}
TEST(SimPhysics, RevertedFourMillisecondStepDropsTheThinPlate) {
  EXPECT_FALSE(PlateLifted(Reverted("step4ms")));
}
TEST(SimPhysics, RevertedPadPriorityDropsTheThinPlate) {
  EXPECT_FALSE(PlateLifted(Reverted("no_priority")));
}

/// Prints every scenario under every reverted setting as the Markdown table
/// of docs/simulation.md (slips and the off-centre error in mm; 1000 when
/// the box fell); run with --gtest_also_run_disabled_tests.
TEST(SimPhysics, DISABLED_RevertReport) {
  for (const char* what : {"none", "pyramidal", "impratio1", "euler", "step4ms", "uncoupled",
                           "no_pads", "no_priority", "no_multiccd", "noslip10", "legacy",
                           "legacy_noslip10"}) {
    const SimConfig c = Reverted(what);
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f | %s | %s | %s | %s |\n", what,
                1e3 * BoxSlip(c), 1e3 * BoxSlip(c, false, 0.03), 1e3 * BoxSlip(c, true, 0),
                1e3 * BoxSlip(c, true, 0.03), 1e3 * BoxSlip(c, true, 0.04, 1.5),
                1e3 * OffCentreError(c), PlateLifted(c) ? "yes" : "NO",
                SphereLifted(c) ? "yes" : "NO", LyingCylinderLifted(c) ? "yes" : "NO",
                MeshLifted(c) ? "yes" : "NO");
  }
}

}  // namespace
}  // namespace gads::sim
