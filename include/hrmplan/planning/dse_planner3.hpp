#pragma once
/// \file
/// The DSE planner in space: Algorithm 1 of the paper with the 3-D safety envelopes
/// (collision/motion_sweep3.hpp), planning with all 2 x links joints of the arm, for
/// `dimension: 3` scenes (formats.md, "3-D scenes and plans").
///
/// It is the planar planner's search (planning/dse_planner.hpp: prediction, update, ranking by
/// the same objective, look-ahead, backtracking, post-optimisation, the same options, limits and
/// messages; the code is one template, src/planning/detail/dse_search.hpp); what space changes:
///
/// * **Prediction (eq. 15)** with spheres of radius L about the previous node on a 3-D reference.
/// * **Update**: a candidate direction is a unit vector. When the predicted one fails, it is
///   turned about G_i by k delta_theta (k = 1 .. tries) towards each of several directions
///   perpendicular to it, one direction after the other: first away from the nearest obstacle
///   (the witness of the failed query, projected normal to the prediction), then towards it, then
///   the two directions normal to both, then the four diagonals (the cone of admissible
///   directions, up to the 90-degree deflection bound). On the floor (G_i in the base plane and a
///   horizontal prediction) only the two horizontal turns are tried: the base drives in its plane.
/// * **The base-plane rule** (a hard rule): every path segment the base point travels lies in the
///   base plane z = z0 (z of the start's base point) within 1e-6 L. The base point enters segment
///   (i - links, i + 1 - links) while the tip moves from G_i to G_{i+1}, so a step is admitted
///   only when node i + 1 - links is on the floor: the path may leave the floor only within the
///   arm's reach of its end.
/// * **Joints**: every one of the 2 x links arm joints (the model's backbone inverse,
///   planning/motion_joints.hpp) stays within joint_limit - kMinJointMargin along the whole step
///   (max_arm_joint: sampled, node passes included, refined), and the objective's joint margin is
///   measured on them. Node deflections are bounded by 90 degrees, not by the joint limit.
/// * **Clearance**: the step's MotionSweep3 (the corner's planar envelope in its own plane,
///   partial corners, straddle hulls) against the scene's CollisionWorld3 (spheres, cylinders,
///   boxes, closed meshes as solids, open meshes as walls), conservative: never above the true
///   clearance. The expanded baseline checks the centreline capsule of radius e instead.
/// * **Post-optimisation** moves turn G_k about G_{k-1} about two axes (normal to the corner's
///   plane and in it), G_{k+1} re-solved on the circle where the spheres about the new G_k and
///   G_{k+2} meet.
///
/// Threads, determinism and limits as in the plane; "no plan" is a result, never an exception.
/// The whole pipeline (reference + local) is plan_dse(); plan_local() takes a given reference.

#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/scene/scene.hpp"

#include <chrono>

namespace hrmplan {

class CollisionWorld3;

/// The result of planning a 3-D scene (path and reference K x 3).
using PlannerResult3 = BasicPlannerResult<Points3>;

/// Plans a 3-D scene: the 3-D reference tip path (the scene's own, else plan_reference_path()
/// of planning/reference_path3.hpp: obstacles at true size for `dse`, the tip ball grown to the
/// expanded size for `expanded`; the base-plane rule kept), then Algorithm 1 in space, under one
/// time budget (as the planar plan_dse()). Never throws for a plan that cannot be found.
/// \throws InvalidArgument for an invalid scene or options, FormatError for an unreadable mesh
PlannerResult3 plan_dse(const Scene3& scene, const PlannerOptions& options = {});

/// plan_dse() with the budget counted from `started` (time spent reading the scene counts).
PlannerResult3 plan_dse(const Scene3& scene, const PlannerOptions& options, std::chrono::steady_clock::time_point started);

/// plan_dse() on the scene's obstacles already prepared (`world` = CollisionWorld3(scene)).
PlannerResult3 plan_dse(const Scene3& scene, const CollisionWorld3& world, const PlannerOptions& options,
                        std::chrono::steady_clock::time_point started);

/// Algorithm 1 alone (prediction + update + verification) in space, on a given 3-D reference
/// (M x 3; tracking starts at its point closest to the start tip). `world` must hold the
/// scene's obstacles (CollisionWorld3(scene): meshes read once by the caller).
/// \throws InvalidArgument for bad options or reference
PlannerResult3 plan_local(const Scene3& scene, const CollisionWorld3& world, const Points3& reference,
                          const PlannerOptions& options = {});

/// plan_local() that prepares the scene's obstacles itself (reads the mesh files).
/// \throws FormatError for an unreadable mesh, InvalidArgument as plan_local()
PlannerResult3 plan_local(const Scene3& scene, const Points3& reference, const PlannerOptions& options = {});

namespace detail {
/// Test hook: whether 3-D planning calls started from now on memoise their step clearances
/// (default on; the memo is exact, so plans are the same either way, which tests prove by
/// switching it off). Not for production use.
void set_step_clearance_memo(bool on);
/// Test hook: how many step clearances all 3-D planning calls so far took from their memo.
long long step_clearance_memo_hits();
}  // namespace detail

/// Options of to_plan() for 3-D plans (PlanOutputOptions, plus cable lengths per frame).
struct PlanOutputOptions3 : PlanOutputOptions {
  bool cable_lengths = true;  ///< per frame, the robot model's cable lengths
};

/// The plan file value of a 3-D result: status, message, robot, units, path, frames (s,
/// backbone, base, arm_joints and cable_lengths; plan_frames() of the 3-D path) and the same
/// stats as the planar to_plan(). Frames are written for failed plans too when the chain moves.
Plan3 to_plan(const PlannerResult3& result, const PlanOutputOptions3& output = {});

/// plan_dse() then to_plan().
Plan3 plan_scene(const Scene3& scene, const PlannerOptions& options = {}, const PlanOutputOptions3& output = {});

}  // namespace hrmplan
