#pragma once
/// \file
/// The tip's reference path in 3-D (`dimension: 3` scenes): a polyline from the start tip to the
/// target, planned on the obstacles at their TRUE size for the tip's own ball of radius
/// r_tip = half_width + tip_margin, as in the plane (planning/reference_path.hpp: the same
/// options, the same cost J with 3-D distances and turning angles, the same PS-ABC optimiser,
/// templated on the dimension).
///
/// **The base-plane rule** (formats.md, "3-D scenes and plans"). The wheeled base drives in the
/// plane z = z0 (the z of start_backbone row 0) and every path segment the base point travels
/// lies in it. The base point trails the tip by at least links * link_length of arc (chords of
/// L between consecutive backbone points are never longer than the arc between them), so a
/// reference whose part after it first leaves the plane is at most links * L long keeps the
/// base on the plane. The planner allows `kOffPlaneReachFraction` (0.9) of that: the local
/// planner's nodes deviate from the reference (eq. 15 and Algorithm 1's updates), and the
/// margin keeps their off-plane part within the reach too. So:
///   * `floor_arc` is the arc length (from waypoints[0]) where the path first leaves z = z0;
///     every waypoint before it has z = z0 exactly (the start tip may differ by the format's
///     1e-6 L), and length - floor_arc <= off_plane_budget;
///   * a start backbone that itself leaves the plane (only its first segment must lie in it)
///     has already spent part of the reach: its arc from the first point off the plane to the
///     tip counts, the whole reference counts as off the plane (floor_arc = 0) and must fit in
///     what is left; when nothing is left the result says so.
///
/// **Grid search** (deterministic; finds a path whenever one exists at its resolution): A* over
/// a lazy 26-connected grid of cell size `grid_resolution` (default r_tip / 2), one layer of
/// cells exactly on z = z0. Only the cells the search touches are evaluated, by exact point
/// distances (CollisionWorld3::nearest_point), and a cell whose clearance is implied by a
/// neighbour's exact value (Lipschitz: clearance(q) >= clearance(p) - |p - q|) far from any
/// obstacle is not evaluated at all. Edges are proven free as in the plane (both end clearances
/// > r_tip + half the edge, or, near obstacles, a segment proof by bisection with point
/// distances). The search runs backwards from the target on two layers of states: "off the
/// plane" (26 neighbours, the arc from the target bounded by the budget) and "on the plane"
/// (8 neighbours in z = z0, unbounded), entered at any cell of the plane's layer; the start is
/// reached on the plane (or off it, for a start backbone that leaves the plane). The search
/// cost prefers the middle of corridors (as in the plane); when the budget cut a branch and no
/// path came out, the off-plane layer is searched again by pure length (so the budget test is
/// exact), and once more without the budget to tell "the base-plane rule makes the target
/// unreachable" from "no corridor". `max_grid_cells` bounds the number of cells the search may
/// touch (the region's own cell count is not bounded: cells are stored in a hash map).
/// **Coarse to fine** (automatic grid_resolution only): the search first runs on cells of
/// kCoarseGridFactor (2) times the automatic size h. Its path (shortcut, pruned, filleted, of
/// length l_c) is checked against an optimistic grid of size h: a cell counts as free when some
/// point of it might be (centre clearance >= r_tip - h sqrt(3) / 2, point distances being
/// 1-Lipschitz), and a pure-length A* (26 neighbours, no edge proofs, no base-plane rule, no
/// corridor weights: a supergraph of the h search's, with costs no larger) bounds from below,
/// by B, the cost and the centre polyline's length of every path the h search can find. The
/// coarse path is replaced when B proves the h grid could do much better, that is when
/// l_c > kCoarseAcceptFactor (lead + B), lead = |W1 - tip|: then the grid of size h runs (its
/// cells' clearances computed for the bound are reused, so its path can differ from a fresh h
/// search's where exact distance ties break differently), then h / 2 when h found nothing, as
/// without the coarse level, and the coarse path is used only when they find none.
/// The A* stops as soon as l_c <= kCoarseAcceptFactor (lead + B) is proven, and it may touch
/// at most as many cells as the coarse search did (a count, never the clock): without a verdict
/// by then the coarse path stands, unproven. A coarse detour past an opening the coarse cells
/// missed is the case it is for: the optimistic A* runs through the opening (a reviewer saw
/// kept coarse paths 2.1x costlier than the fine grid's on random gate scenes before the
/// bound; after it, 1 of 92 such scenes keeps a path > 1.1x). A complete bound (no cell limit) cost about as much as the h
/// search itself on the bundled scenes (bench/RESULTS.md, issue 10, session 10). A coarse level
/// that finds nothing leaves no trace, so whenever the fine grid finds a path, a path is found.
/// The finer level h / 2 always runs when h found no corridor (the time limit, not a
/// prediction of its time, stops it). An explicit grid_resolution runs that resolution (and
/// its half) only.
///
/// **A proof that no corridor exists.** When the first grid level finds no path (for another
/// reason than the time limit), the free space is over-approximated on the box of every
/// obstacle, the start and the target padded by max(2 L, 4 r_tip) (outside it every point is
/// free): cubes of side s = kProofCellFraction r, r = the radius of options.proof_tip_margin
/// (at most r_tip, and at most the start tip's own distance, since the first segment may begin
/// closer than r_tip), each cube possibly free when its centre's exact distance is
/// >= r - s sqrt(3) / 2 (point distances are 1-Lipschitz, meshes as walls or solids alike; the
/// base-plane rule is ignored, which only adds paths). Every tip path meets only possibly free
/// cubes, 26-connected, and leaves the box only through its boundary layer. When the cubes
/// reachable from the start tip's cube and those reachable from the cubes meeting the target's
/// tolerance ball neither meet nor both reach the boundary layer, no tip path of radius r or
/// larger exists at any resolution, by the grid or PS-ABC: the call fails at once with
/// "no corridor ... at any resolution: proven ..." and no_corridor_radius = r (plan_dse then
/// skips the smaller tip margins the proof covers). Without a verdict (max_grid_cells cubes, the
/// time limit) or when the floods meet, the grid levels go on as above. An opening the ball
/// fits through is never declared closed; one narrower than the ball but wider than about
/// 2 (r - s sqrt(3) / 2) = 1.57 r may not be proven closed (then the grid levels decide, as
/// before).
/// The grid path is shortcut (in its on-plane and off-plane parts separately, so the departure
/// point stays), pruned, filleted, and PS-ABC refines it (automatic method; the waypoints on
/// the plane keep z = z0 exactly, infeasibility includes breaking the rule), the lower cost wins.
/// PS-ABC's budget in space is max_iterations and, by default, kPsabcEvaluations3 cost
/// evaluations (ReferenceOptions::max_evaluations): counts, never the clock.
///
/// Messages: "no corridor ..." when no corridor admits the ball (plan_dse retries smaller tip
/// margins on that prefix, except those a proof covers), "time limit ..." when the time limit
/// stopped the search, "the base-plane rule ..." when only the rule stands in the way.
///
/// Reproducibility: a run is a pure function of the scene, the options and `seed` as long as the
/// iteration limit, not the time limit, stops it.

#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/planning/reference_path.hpp"
#include "hrmplan/scene/scene.hpp"

#include <string>

namespace hrmplan {

/// Fraction of the arm's reach (links * link_length) that the off-plane end of a 3-D reference
/// may use (see the file comment).
inline constexpr double kOffPlaneReachFraction = 0.9;

/// Coarse-to-fine grid (automatic grid_resolution only): the grid search first runs on cells
/// this many times the automatic size; its path is kept when a lower bound proves it close to
/// the automatic size's (kCoarseAcceptFactor), else the automatic size and its half run, as they
/// would without it (see the file comment).
inline constexpr double kCoarseGridFactor = 2.0;

/// The coarse grid's path is kept when it is at most this many times the optimistic grid's
/// shortest length (see the file comment): 26-connected centre paths are up to ~8 % longer
/// than their shortcuts.
inline constexpr double kCoarseAcceptFactor = 1.1;

/// The proof that no corridor exists uses cubes of this fraction of the tip radius r: a cube is
/// possibly free from a centre distance of r - 0.217 r, so openings narrower than a ball of
/// about 0.78 r are proven closed, at (r / s)^3 = 64 cubes per r^3 of free space enumerated.
inline constexpr double kProofCellFraction = 0.25;

/// The automatic PS-ABC budget in space (ReferenceOptions::max_evaluations < 0): 336 cost
/// evaluations, the initial colony and 20 iterations at the default population of 16. A 3-D
/// evaluation costs 0.1-0.3 ms of exact point queries (against 12 us in the plane), and on the
/// bundled 3-D scenes the 40 further iterations of the plane's default of 60 lowered the cost by
/// 0.1-0.9 % for 3-4 times the time (bench/RESULTS.md, "The 3-D reference: coarse to fine, a
/// PS-ABC budget").
inline constexpr int kPsabcEvaluations3 = 336;

/// A planned (or given) 3-D tip reference path (the fields of ReferenceResult, with Points3).
struct ReferenceResult3 {
  bool found = false;          ///< a collision-free path for the tip ball obeying the base-plane rule was found
  Points3 waypoints;           ///< M x 3: the start tip first, the target (or a free point within tolerance) last
  double length = 0.0;         ///< path length
  double min_distance = 0.0;   ///< smallest distance from the path to any obstacle: a distance a path point has,
                               ///< proven within 1e-3 link_length of the minimum, refined locally
  double min_clearance = 0.0;  ///< min_distance - half_width
  double tip_radius = 0.0;     ///< r_tip used (half_width + tip_margin)
  double max_turn_per_link = 0.0;  ///< largest turning within one link length (rad)
  double cost = 0.0;           ///< J of the returned path
  double grid_cost = 0.0;      ///< J of the grid path (0 when the grid planner did not run or failed)
  int iterations = 0;          ///< PS-ABC iterations run
  int evaluations = 0;         ///< PS-ABC cost evaluations
  double time_ms = 0.0;        ///< wall-clock time of the call
  std::string method;          ///< "grid", "psabc", "scene" or "" (none)
  std::string message;         ///< why nothing was found, or notes
  /// Arc length (from waypoints[0]) where the path first leaves the base plane (length when it never does).
  double floor_arc = 0;
  double z0 = 0;               ///< the base plane's height (start_backbone row 0)
  double off_plane_budget = 0; ///< the longest off-plane end allowed (see the file comment)
  int grid_cells = 0;          ///< grid cells the search touched (summed over every grid it ran: coarse, h, h / 2, each region, the lower bound's and the proof's lattices)
  int grid_evaluations = 0;    ///< exact clearance evaluations of grid cells (summed the same way)
  /// > 0: it is proven that no tip path (at any resolution, by any method) leads from the start
  /// tip to within the tolerance of the target for a tip ball of this radius or larger (the
  /// message says so); 0: no such proof (see the file comment, "A proof that no corridor exists").
  double no_corridor_radius = 0;
  /// True when found.
  explicit operator bool() const { return found; }
};

/// Plans the 3-D tip reference path of `scene` (start tip = last row of start_backbone, leaving
/// along the last link; end = scene.target) among `world`, the scene's obstacles already
/// prepared (CollisionWorld3(scene)). Ignores scene.reference (see reference_for_scene()).
/// "No path" is a result (found = false with a message), never an exception.
/// \throws InvalidArgument on an invalid scene (robot block, start shape, first segment off the
///         base plane, non-finite target) or options, naming the bad value
ReferenceResult3 plan_reference_path(const Scene3& scene, const CollisionWorld3& world,
                                     const ReferenceOptions& options = {});

/// The scene's own `reference` when it has one (used as given, evaluated, method = "scene",
/// found = true; its floor_arc measured, a note when it breaks the base-plane rule or comes
/// too close), else plan_reference_path(scene, world, options).
ReferenceResult3 reference_for_scene(const Scene3& scene, const CollisionWorld3& world,
                                     const ReferenceOptions& options = {});

/// The cost J of an arbitrary 3-D path (M x 3, M >= 2) as the planner sees it (infeasible also
/// when it breaks the base-plane rule).
ReferenceCost evaluate_reference_path(const Scene3& scene, const CollisionWorld3& world, const Points3& path,
                                      const ReferenceOptions& options = {});

/// Arc length along `path` where it first leaves the plane z = z0 (|z - z0| > tol): the start
/// of the first segment with an end off the plane; the path's length when none has.
double floor_arc(const Points3& path, double z0, double tol);

}  // namespace hrmplan
