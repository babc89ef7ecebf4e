#pragma once
/// \file
/// The local collision-free motion planner of the paper (Section 4, Algorithm 1): configuration
/// prediction on a tip reference path (eq. 15) and configuration update against the dynamic safety
/// envelopes (Section 3, eqs. 9-14, 16), end to end from a planar Scene to a Plan.
///
/// **What a node choice must satisfy.** The plan is a follow-the-leader node chain G (formats.md).
/// Because every link has the same length, the set swept by the whole body during the motion is
/// the one-parameter family of link positions link(x) = [chord_behind(x), point(x)], x the leading
/// end's arc along the path. When the tip sits on node G_i and the next node c1 is chosen, the part
/// x in [s(G_i), s(c1)] of that family becomes known: it is the corner at G_i (segments
/// G_{i-1} G_i and G_i c1, the ladder family of the paper's Fig. 6), swept first by the tip link
/// and later by every other link. The planner accepts c1 only when
///   1. the deflection at G_i is at most min(joint_limit, 90 degrees);
///   2. the corner's swept region, grown by the link half width, keeps a clearance of at least
///      `clearance_margin` to every obstacle and wall (a conservative query: never larger than
///      the true clearance; links that straddle two nodes are covered the same way);
///   3. every joint angle of the motion over the new step (a joint whose links span two corners
///      bends more than either node deflection) stays within joint_limit - kMinJointMargin;
///   4. non-neighbour links keep 2 half_width + clearance_margin apart (sampled along the step).
/// The paper's look-ahead (the corner at c1, with c2 on the segment c1 G_{i+4}, eq. 16) must pass
/// 1-3 as well for a candidate to be preferred (when the eq. 16 c2 fails, c2 is rotated about c1 a
/// few times: the look-ahead asks whether the next corner can be passed at all); candidates that
/// pass only their own checks are kept as second choices, so a look-ahead false alarm does not
/// stop the plan.
///
/// **The objective.** Rules 1-4 are hard: a plan breaking any of them is never returned, and
/// nothing below trades them away. Among admissible plans the planner prefers, in this order,
///   (a) the larger smallest clearance along the motion, up to `desired_clearance` (default
///       0.15 L): room beyond it earns nothing;
///   (b) joint angles away from the limit: room of `joint_margin` (default 5 degrees) between
///       every joint angle and joint_limit, falling back towards the limit only where the scene
///       leaves no other way (the hard floor is kMinJointMargin);
///   (c) a bounded speed gain: the largest ratio g of a backbone point's speed to the tip's speed
///       along the motion (detail::speed_gain; about 1/sin e at a corner of 90 - e degrees, and
///       corners in series multiply) at most `max_speed_gain`;
///   (d) the shorter tip travel.
/// As a number, per step i of the motion (the tip from G_i to G_{i+1}; c_i the clearance of the
/// corner's envelope, j_i the largest joint angle of the step, g_i its largest speed gain):
///     J = sum_i [ 100 ((D - c_i)_+ / (D - m))^2 + 10 ((M - (limit - j_i))_+ / M)^2
///                 + (log10(g_i / G))_+^2 ] + 0.01 (tip travel / L),
/// D = desired_clearance, m = clearance_margin (so that the term is 1 at the margin), M =
/// joint_margin, G = max_speed_gain; each bracketed term is clamped to at most 1, 1 and 25 times
/// its weight, so the weights fix the order (a) > (b) > (c) > (d) for all but extreme gains.
/// The expanded baseline uses the same J with c_i its centreline clearance beyond e.
/// The search ranks by it (not first fit): when the first admissible candidate at a node has a
/// positive penalty, up to `rank_candidates` further candidates of the sequence below are
/// evaluated and the admissible one with the lowest step penalty is taken (the others stay for
/// backtracking, best first); with a zero penalty the first is taken at once, so in open space a
/// run costs what first fit costs. The reached chain is then post-optimised: up to
/// `optimize_moves` moves, each turning one node pair (G_k, G_{k+1}) about G_{k-1} with G_{k+2}
/// and the spacing kept (G_{k+1} re-solved on the two circles), every move re-checked against
/// rules 1-4 on all the steps it changes (the envelope queries) and kept only when J drops; the
/// pairs with the largest penalty are tried first, with turns of 8, 4, 2, 1, 1/2, 1/4 delta_theta.
/// Where no pair move at G_k lowers J (a gate that needs several nodes to move together), run
/// moves from G_k on are tried and the best kept: slides of G_k .. G_{k+m-1}, m = 1 ..
/// `optimize_run`, translated together by step L sideways or along the run (both neighbours
/// G_{k-1} and G_{k+m} re-closed on the two circles / spheres about their moved and unmoved
/// neighbours), and bends of the segments k .. k+m-1, m = 2 .. `optimize_run`, each turned by
/// +-step or kept parallel (3^m - 1 mixtures: the run turned as one, shifted, or bent), with
/// G_{k+m} re-closing the chain; re-checked and kept the same way. Every evaluated move, pair or
/// run, counts against `optimize_moves`; optimize_run = 0 is the pair moves alone.
/// The objective's clearances come from a coarser sweep (tolerance 0.005 L, still conservative);
/// the fine one decides whenever the coarse one does not clear the margin.
/// Moves are tried in a fixed order, so the result is a pure function of the inputs unless the
/// time limit ends the run.
///
/// **Update (Algorithm 1, lines 8-15).** The first candidate is the predicted G_{i+1} (eq. 15).
/// When it fails, c1 is rotated about G_i by delta_theta away from the nearest obstacle (the
/// witness of the failed query), up to `tries` times; then the other way; then the planner backs
/// off: it removes the last node and takes that node's next candidate (depth-first, within the
/// iteration, backtrack and time limits). Line 3 of Algorithm 1 is misprinted (method-notes):
/// the loop runs while the tip is farther than the tolerance from the target. When the target is
/// within one link of the tip node it is tried as the final node (a shorter last segment).
///
/// **Expanded-obstacle baseline (paper Fig. 11b), `PlannerMethod::expanded`.** Every obstacle AND
/// every wall is grown by the maximum expanded size e = (L/2) tan(alpha_max/2) + d_w, alpha_max =
/// min(joint_limit, 90 degrees) (89.25 mm for the paper's robot): the reference is planned for a
/// tip disc of radius e (+ the reference margin) against the obstacles and walls at true size,
/// which is the same as planning a point against the grown ones, and a node is accepted when its
/// centreline segment keeps e + clearance_margin from every obstacle and wall (no envelope
/// query). Walls are grown like obstacles because the corner cut of a link reaches e from the
/// path on the concave side, which can face a wall as well as an obstacle. Joint angles along the
/// motion and self-overlap are checked as for the DSE method: a plan must be valid either way.
///
/// **Safety net.** Before a plan is returned as reached, its whole motion is verified once more:
/// the node chain's format rules, the conservative clearance of the entire sweep, every joint
/// angle and self-overlap sampled along the motion. A plan failing that comes back failed.
///
/// **Geometry.** The search's node chain is one FollowTheLeaderd grown and shrunk with
/// push_node() / pop_node() (the library's one chord search); every clearance query (a corner,
/// the start backbone and its corners, the baseline's centreline segments, the final
/// verification) is a SweepRegion (LinkSweep of the motion, or exact segments) against the
/// scene's PreparedScene through scene_clearance().
///
/// Determinism: a run is a pure function of the scene and the options (the reference optimiser is
/// seeded by `seed`), unless the time limit stops it. "No plan" is a result, never an exception.
///
/// **Limits: how a run ends.** Every call returns within about `time_limit` (plus one candidate
/// evaluation or one grid row of overrun; more than 10 % + 50 ms is a bug) with status failed and
/// a message that starts with the limit that ended it. The budget is one: the reference planner
/// gets what is left of it (unless reference.time_limit > 0 caps it), and with the `started`
/// overload the time before the call (reading the scene file) counts too. Defaults are safety
/// stops far above what the iteration limits take, so outcomes do not depend on the clock. The
/// message says where the search stood ("stuck at node G_k (x, y), p% along the reference, d
/// from the target: ..."):
///   - `time limit: ...`: the clock, checked before every candidate node, inside the reference
///     planner (every 1024 A* expansions, every grid row of every obstacle while the grid is
///     filled, every PS-ABC individual, every shortcut/prune/fillet step) and during the final
///     verification (then the message says the chain reached the target unverified);
///   - `iteration limit: N candidate evaluations; ...`: max_iterations (each candidate counts once,
///     its look-ahead rotations included, so a run is bounded by max_iterations x (2
///     look_ahead_tries + 2) corner checks);
///   - `backtrack limit: N nodes removed again; ...`: max_backtracks;
///   - `stuck at ...`: every candidate of the start tip was tried; `no reference path: ...` (with
///     the reference planner's reason, e.g. "time limit reached in the grid search" or "no corridor
///     wide enough ... the closest reachable point is ..."); `the start configuration is not
///     valid: ...` (naming the touching link).
/// Memory is bounded too: the grid has at most `reference.max_grid_cells` cells (a huge workspace
/// is coarsened, the count computed in double), the node chain at most `max_nodes` nodes, and
/// the cost of one reference evaluation does not grow with a segment's length.
///
/// **Threads.** plan_dse(), plan_local() and plan_reference_path() keep all state on the call's
/// stack: no globals, static caches or shared RNGs (each run seeds its own std::mt19937_64). Scenes,
/// robots and options are plain values read through const references, so one Scene may be planned
/// from many threads at once; the results equal one-by-one planning bit for bit whenever
/// iteration limits (not the clock) end the runs (tests/cpp/test_threads.cpp). The Python
/// bindings release the GIL for the whole call (reading the scene file included).

#include "hrmplan/planning/plan.hpp"
#include "hrmplan/planning/reference_path.hpp"
#include "hrmplan/scene/scene.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace hrmplan {

/// Which planner: the paper's envelope method or the expanded-obstacle baseline.
enum class PlannerMethod {
  dse,       ///< dynamic safety envelopes, obstacles at their true size (Fig. 11c)
  expanded,  ///< obstacles and walls grown by the maximum expanded size, centreline checks (Fig. 11b)
};

/// "dse" or "expanded".
const char* to_string(PlannerMethod method);
/// Parses "dse" or "expanded"; throws InvalidArgument naming the value otherwise.
PlannerMethod planner_method_from_string(const std::string& name);

/// Options of plan_dse(). Lengths in the scene's unit, angles in radians, times in seconds.
/// A negative value means "automatic" where documented.
struct PlannerOptions {
  PlannerMethod method = PlannerMethod::dse;  ///< envelope method or expanded-obstacle baseline
  std::uint64_t seed = 0;         ///< seed of the reference optimiser (overrides reference.seed)
  /// Wall-clock budget of the whole call, reference included (> 0; seconds). A safety stop, not
  /// a tuning knob: the default is far above what the iteration limits allow on this machine
  /// (bench/RESULTS.md), so that a machine ten times slower, or a loaded one, ends the same runs
  /// by the same limits and returns the same plans.
  double time_limit = 10.0;
  long long max_iterations = 20000;  ///< candidate node evaluations (>= 1)
  int max_backtracks = 400;       ///< nodes removed again in all (>= 0)
  int max_nodes = -1;             ///< nodes G_1..G_k placed at most (< 0: 3 reference lengths / L + 20)
  double delta_theta = 0.0261799387799;  ///< rotation step of c1 about G_i (> 0; default 1.5 degrees)
  int tries = 60;                 ///< T: rotations per direction (>= 1)
  double clearance_margin = -1.0; ///< clearance every check must keep (>= 0; < 0: 0.01 link_length)
  /// Preferred room between every joint angle along the motion and the joint limit (objective,
  /// see "The objective"; in [0, 0.5) rad; default 5 degrees). The hard rule stays
  /// joint_limit - kMinJointMargin: a plan falls back towards the limit only where it must.
  double joint_margin = 0.0872664625997;
  /// Clearance up to which a larger smallest clearance is preferred (objective; < 0: 0.15
  /// link_length; 0 or below clearance_margin: no preference).
  double desired_clearance = -1.0;
  /// Speed gain (largest ratio of a backbone point's speed to the tip's) above which a plan is
  /// penalised (objective; >= 1).
  double max_speed_gain = 20.0;
  /// Extra candidates evaluated at a node whose first admissible candidate has a positive
  /// objective penalty, to rank them (0: first fit, the paper's Algorithm 1; < 0: automatic,
  /// 16 in the plane, 8 in space).
  int rank_candidates = -1;
  /// Post-optimisation: moves (node pairs and runs) tried on the reached chain (0: none; < 0:
  /// automatic, 5000 in the plane, 200 in space).
  int optimize_moves = -1;
  /// Post-optimisation: run moves move up to `optimize_run` nodes together (0: node pairs only,
  /// the post-optimisation before run moves; < 0: automatic, 3 in the plane, 0 in space, where
  /// a move's checks cost several times more; see "The objective").
  int optimize_run = -1;
  double sweep_tolerance = -1.0;  ///< accuracy of the conservative sweep query (> 0; < 0: 0.001 link_length)
  bool look_ahead = true;         ///< prefer candidates whose next corner (eq. 16) also passes
  int look_ahead_tries = 6;       ///< rotations of the look-ahead's c2 about c1 each way (steps of 2 delta_theta, >= 0)
  bool verify = true;             ///< re-verify the whole motion before returning reached
  /// Options of the reference planner (its seed is replaced by `seed`). Its time_limit < 0 (the
  /// default here) means automatic: the reference planner gets what is left of `time_limit`
  /// when it starts; a value > 0 is an explicit budget, still capped by what is left.
  ReferenceOptions reference = [] {
    ReferenceOptions r;
    r.time_limit = -1.0;
    return r;
  }();
};

/// The hard floor of the joint rule: every joint angle along the motion stays below
/// joint_limit - kMinJointMargin (rad) whatever the objective's joint_margin.
constexpr double kMinJointMargin = 1e-4;

/// Throws InvalidArgument naming the first bad option.
void validate_planner_options(const PlannerOptions& options);

/// The outcome of plan_dse(): a node chain plus diagnostics. to_plan() makes the file value.
/// PathPoints is Points2 for a planar scene (PlannerResult) and Points3 in space
/// (PlannerResult3, planning/dse_planner3.hpp).
template <class PathPoints>
struct BasicPlannerResult {
  PlanStatus status = PlanStatus::failed;  ///< reached or failed
  std::string message;     ///< "" when reached; otherwise why and where it failed
  PlannerMethod method = PlannerMethod::dse;  ///< the method used
  PlanarRobot robot;       ///< the scene's robot
  std::string units;       ///< the scene's unit
  /// K x 2 (K x 3) follow-the-leader node chain: the start backbone (links+1 points, base
  /// first), then G_1 .. G_k (link_length apart, the last segment possibly shorter). On failure:
  /// the chain as far as it got (still a valid chain; it may be just the start backbone).
  PathPoints path;
  PathPoints reference;    ///< the tip reference path tracked (M x 2 or M x 3; empty when none was found)
  double planning_time_ms = 0;   ///< wall-clock time of the whole call
  double reference_time_ms = 0;  ///< of which the reference planner
  double local_time_ms = 0;      ///< of which prediction + update (Algorithm 1)
  double verify_time_ms = 0;     ///< of which the final verification
  /// Smallest clearance of the whole motion (conservative: never above the true value, at most
  /// sweep_tolerance below it); +inf without obstacles and walls; NaN when not verified.
  double min_clearance = 0;
  double min_self_clearance = 0; ///< smallest distance between non-neighbour link capsules (sampled)
  double max_joint_angle = 0;    ///< largest |joint angle| over the motion (rad, sampled and refined)
  double expanded_size = 0;      ///< e = (L/2) tan(alpha_max/2) + d_w (reported for both methods)
  long long iterations = 0;      ///< candidate node evaluations
  int backtracks = 0;            ///< nodes removed again
  int rotations = 0;             ///< candidates rotated away from the prediction that were accepted
  int second_choices = 0;        ///< accepted candidates whose look-ahead failed
  double tip_error = 0;          ///< distance from the last node to the target
  // Quality of the plan (see "The objective"; NaN when not computed).
  double joint_limit_margin = 0; ///< joint_limit - max_joint_angle (rad)
  double max_speed_gain = 0;     ///< largest speed gain along the motion (detail::speed_gain)
  double max_speed_gain_s = 0;   ///< tip arc s (from the start tip) where it occurs
  int max_speed_gain_point = -1; ///< backbone point (0 = base) that moves fastest there
  double objective = 0;          ///< the objective's penalty J of the returned chain (lower is better)
  double objective_first = 0;    ///< J of the first chain the search reached (before post-optimisation)
  int optimized_moves = 0;       ///< post-optimisation moves accepted
  /// Tip margin of the reference tip disc used (r_tip - half_width). For `dse`, when no corridor
  /// admits the default disc, smaller margins are tried down to clearance_margin (the grid
  /// resolving the margin, PS-ABC from the straight line last); `expanded` keeps the default.
  double reference_tip_margin = 0;
  /// True when reached.
  explicit operator bool() const { return bool(status); }
};

/// The result of planning a planar scene.
using PlannerResult = BasicPlannerResult<Points2>;

/// Plans a scene (any robot block; with or without `reference`): the reference tip path (the
/// scene's own, else plan_reference_path() with the obstacles at true size for `dse`, or grown for
/// `expanded`), then Algorithm 1. Never throws for a plan that cannot be found.
/// \throws InvalidArgument for an invalid scene (names the value) or options.
PlannerResult plan_dse(const Scene& scene, const PlannerOptions& options = {});

/// plan_dse() with the budget counted from `started` instead of the call's start: time spent
/// before the call (reading the scene file, say) counts against `options.time_limit`, so that
/// time_limit bounds the whole job. When nothing is left the result is failed with a message
/// that starts with "time limit:".
PlannerResult plan_dse(const Scene& scene, const PlannerOptions& options, std::chrono::steady_clock::time_point started);

/// Algorithm 1 alone (prediction + update + verification) on a given reference path (M x 2, first
/// point within 1e-6 L of the start tip is not required: tracking starts at the closest point).
/// This is what bench_planner times as "local planning".
/// \throws InvalidArgument for an invalid scene, options or reference.
PlannerResult plan_local(const Scene& scene, const Points2& reference, const PlannerOptions& options = {});

/// The maximum expanded size e = (L/2) tan(alpha_max/2) + d_w, alpha_max = min(joint_limit, pi/2):
/// 89.25 for the paper's robot (L 128.5, d_w 25, joint limit pi/2).
double max_expanded_size(const PlanarRobot& robot);

/// Options of to_plan().
struct PlanOutputOptions {
  double frame_step = 0.0;  ///< tip travel between frames (<= 0: half a link, formats.md's default)
  bool frames = true;       ///< write frames
  bool arm_joints = true;   ///< per frame, the arm's 2 links revolute angles (planar angles on the pitch joints)
};

/// The plan file value of a result: status, message, robot, units, path, frames of the motion
/// (plan_frames(): s, backbone, base, planar joints) with `arm_joints` from the arm model
/// (Hrm with `links` universal joints of the scene's link length: arm_joints_from_planar), and
/// stats planning_time_ms, min_clearance, iterations plus extra entries (reference_time_ms,
/// local_time_ms, backtracks, rotations, max_joint_angle, min_self_clearance, expanded_size,
/// tip_error). Frames are written for failed plans too (the chain as far as it got) when it moves.
Plan to_plan(const PlannerResult& result, const PlanOutputOptions& output = {});

/// plan_dse() then to_plan().
Plan plan_scene(const Scene& scene, const PlannerOptions& options = {}, const PlanOutputOptions& output = {});

namespace detail {
/// Test hook: whether planning calls (plane and space) started from now on take the search's
/// exact shortcuts (default on): the post-optimisation re-checks a move's rule and corner
/// queries before its joint, self and gain bounds and drops a move its clearances alone show
/// cannot win, and the look-ahead tries the turn that passed last right after its first try.
/// Either way the plans are the same, bit for bit, which tests prove by switching them off
/// (then the re-checks run step by step and the look-ahead in its plain order). Not for
/// production use.
void set_search_shortcuts(bool on);
/// Test hook: how many post-optimisation moves all planning calls so far dropped before their
/// joint, self and gain bounds.
long long search_shortcut_count();
}  // namespace detail

}  // namespace hrmplan
