#pragma once
/// \file
/// Reading and writing plan files (`"format": "hrmplan-plan/1"`, formats.md).
///
/// Same rules as io/scene_io.hpp: defaults applied, extra keys ignored, every bad input a
/// FormatError naming the file and key path, atomic writes, no JSON types in this header.
/// The reader checks the format (types, counts, node spacing of `path`, frame shapes); whether
/// the motion is valid and contact-free is the checker's question (`hrmplan check`).

#include "hrmplan/planning/plan.hpp"
#include "hrmplan/scene/scene.hpp"

#include <string>
#include <variant>

namespace hrmplan {

/// Reads a plan file.
Plan read_plan(const std::string& path);
/// Reads a plan file and checks it against its scene (check_plan_matches_scene()).
Plan read_plan(const std::string& path, const Scene& scene);
/// Parses plan text; `source_name` is the file name used in messages.
Plan parse_plan(const std::string& text, const std::string& source_name = "<plan>");

/// Checks that a plan belongs to a scene: `units` (when the plan has them) equal the scene's,
/// and the robot's links, link_length and half_width agree (lengths within 1e-6 relative).
/// Throws FormatError naming `plan_source` and the key.
void check_plan_matches_scene(const Plan& plan, const Scene& scene, const std::string& plan_source = "<plan>");

/// Checks a plan value against every rule the reader enforces; throws FormatError.
void validate_plan(const Plan& plan, const std::string& source_name = "<plan>");

// ------------------------------------------------------------------ 3-D plans
/// A plan of either dimension (told apart by the number of components of its `path` points).
using AnyPlan = std::variant<Plan, Plan3>;

/// Reads a 3-D plan file (3-component `path`).
/// \throws FormatError naming the file and key path, e.g. "p.json: path[3]: segment 2 (path[2] ->
///   path[3]) leaves the base plane z = 0 by 5 (> 1e-6 link_length), and the base travels on it".
Plan3 read_plan3(const std::string& path);
/// Reads a 3-D plan file and checks it against its scene (check_plan_matches_scene()).
Plan3 read_plan3(const std::string& path, const Scene3& scene);
/// Parses 3-D plan text.
Plan3 parse_plan3(const std::string& text, const std::string& source_name = "<plan>");
/// Reads a plan of either dimension.
AnyPlan read_any_plan(const std::string& path);
/// Parses plan text of either dimension.
AnyPlan parse_any_plan(const std::string& text, const std::string& source_name = "<plan>");
/// check_plan_matches_scene() for a 3-D plan and scene.
void check_plan_matches_scene(const Plan3& plan, const Scene3& scene, const std::string& plan_source = "<plan>");
/// Checks a 3-D plan against every rule of formats.md ("3-D scenes and plans"): the format's
/// shapes and node spacing; when its motion is defined (it may be a failing plan whose motion
/// is not), the base-plane rule for every segment the base travels on, and every frame: its
/// backbone the motion's at its s within 1e-4 link_length, its base the backbone's first point
/// with the heading of a segment the base point lies on, and the model's forward kinematics of
/// its arm_joints from that base frame within 1e-4 link_length of its backbone.
/// \throws FormatError naming the key path.
void validate_plan(const Plan3& plan, const std::string& source_name = "<plan>");
/// The JSON text of a 3-D plan (validated first).
std::string format_plan(const Plan3& plan);
/// Writes a 3-D plan file atomically (validates first).
void write_plan(const std::string& path, const Plan3& plan);

/// The JSON text of a plan (validated first).
std::string format_plan(const Plan& plan);
/// Writes a plan file atomically (validates first; nothing is written on error).
void write_plan(const std::string& path, const Plan& plan);

}  // namespace hrmplan
