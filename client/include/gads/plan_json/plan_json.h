#pragma once
/// @file
/// The JSON form of a plan (schema: docs/plan-json.md), shared by
/// `gads plan` and `gads send` (which converts a plan_t into a PlanResult
/// first). Poses, vectors and quaternions are written by gads::json
/// (gads/json/pose_json.h), the convention the simulator's JSON shares.

#include <string>

#include <nlohmann/json.hpp>

#include "gads/core/planner.h"

namespace gads {

/// JSON of one grasp (keys position_world, quaternion_world_wxyz,
/// position_camera, quaternion_camera_wxyz, width, quality, input_pixel,
/// view_pixel, approach {theta, phi}).
nlohmann::json GraspToJson(const Grasp6& grasp);

/// JSON of an alternative across directions: its grasp's keys (GraspToJson)
/// plus direction_quality and viewpoint (the view's pose X_WV).
nlohmann::json AlternativeToJson(const AlternativeGrasp& alternative);

/// JSON of a whole plan result (status, method, approach, viewpoint, grasp,
/// grasps, alternatives, directions, timing_ms, ...). `stage` is "overview" or
/// "second_sight".
nlohmann::json PlanResultToJson(const PlanResult& result,
                                const std::string& stage = "overview");

/// Writes JSON text to `path` (a temp file renamed into place: never a
/// partial file), or to stdout when path is "-".
void WriteJson(const nlohmann::json& json, const std::string& path);

}  // namespace gads
