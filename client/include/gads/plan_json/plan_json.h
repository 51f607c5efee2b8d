#pragma once
/// @file
/// The JSON form of a plan (schema: docs/plan-json.md), shared by
/// `gads plan` and `gads send` (which converts a plan_t into a PlanResult
/// first). Poses, vectors and quaternions are written by gads::json
/// (gads/json/pose_json.h), the convention the simulator's JSON shares.
///
/// Objects keep the order they are built in (nlohmann::ordered_json):
/// `status`, `message` and the chosen `grasp` come first, the long lists
/// (`grasps`, `alternatives`, `directions`) and `timing_ms` last. Numbers
/// that are single-precision values in the planner (qualities, pixels,
/// depths from the float views) are written as their shortest float form
/// (0.085, not 0.08500000089406967); other numbers as the shortest text that
/// reads back as the same double (ShortenFloats, gads/json/float_json.h).

#include <string>

#include <nlohmann/json.hpp>

#include "gads/core/planner.h"
#include "gads/json/float_json.h"  // ShortestFloatValue, ShortenFloats

namespace gads {

/// JSON of one grasp (keys, in order: position_world, quaternion_world_wxyz,
/// position_camera, quaternion_camera_wxyz, width, quality, input_pixel,
/// view_pixel, view_depth, view_angle, approach {theta, phi}).
nlohmann::ordered_json GraspToJson(const Grasp6& grasp);

/// JSON of an alternative across directions: its grasp's keys (GraspToJson)
/// plus direction_quality and viewpoint (the view's pose X_WV).
nlohmann::ordered_json AlternativeToJson(const AlternativeGrasp& alternative);

/// JSON of what the scene analysis found: object_points, containers,
/// container_points, objects [{points, centroid_world, height}], largest
/// first, excluded_points {self, table_surface, outside_table,
/// small_clusters}, filtered_pixels {mixed, speckles} and binning.
nlohmann::ordered_json SceneToJson(const SceneSummary& scene);

/// JSON of a whole plan result, in this order: status, message, stage,
/// method, k, seed, grasp, approach, viewpoint, table_frame,
/// grasps_in_collision, grasps, alternatives, directions, timing_ms. Floats
/// shortened (ShortenFloats). `stage` is "overview" or "second_sight".
nlohmann::ordered_json PlanResultToJson(const PlanResult& result,
                                        const std::string& stage = "overview");

/// Writes JSON text (indent 2, keys in their stored order) to `path` (a temp
/// file renamed into place: never a partial file), or to stdout when path
/// is "-".
void WriteJson(const nlohmann::ordered_json& json, const std::string& path);

/// WriteJson for a plain (key-sorted) nlohmann::json.
void WriteJson(const nlohmann::json& json, const std::string& path);

}  // namespace gads
