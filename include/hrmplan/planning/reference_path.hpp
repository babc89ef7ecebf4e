#pragma once
/// \file
/// The tip's reference path (Section 4 of the paper): a polyline from the start tip to the
/// target that the follow-the-leader planner tracks with eq. (15) and Algorithm 1.
///
/// As in the paper the reference is planned on the obstacles at their TRUE size: only the tip's
/// own disc, of radius r_tip = half_width + tip_margin, must stay clear of every obstacle and
/// wall; the body's corner cutting is the dynamic safety envelope's business, not this one's.
///
/// Two planners, combined by `ReferenceMethod`:
///
/// * **grid** (deterministic fallback): A* over an 8-connected grid of exact clearances (cell
///   size `grid_resolution`), edges proven free either by the Lipschitz bound (both cell
///   clearances > r_tip + half the edge length) or, near obstacles, by an exact segment distance;
///   then greedy shortcutting with exact segment checks (a shortcut must keep the clearance of
///   the stretch it replaces, up to r_tip + clearance_band) and corner filleting where the turn
///   per link length is too sharp and the fillet is free. It finds a path whenever the tip disc
///   fits through with about one cell to spare; when it finds none the message says why.
///
/// * **psabc**: the hybrid particle-swarm / artificial-bee-colony optimiser of the paper's
///   ref. [27] (Li, Wang, Yan, Li, "PS-ABC", Expert Syst Appl 42(22), 2015), over a fixed number
///   of intermediate waypoints. Each individual carries a PSO position, velocity and personal
///   best (pbest), and the "age" of its pbest (iterations without improvement). As in PS-ABC the
///   age decides the search phase of each individual in each iteration:
///     - age < `pso_age_limit`: the PSO phase, the local search (it plays the role of ABC's
///       employed bees): v <- w v + c1 r1 (pbest - x) + c2 r2 (gbest - x), x <- x + v, with the
///       inertia w decreasing linearly from 0.9 to 0.4, c1 = c2 = 1.5, |v| clamped;
///     - pso_age_limit <= age < `scout_age_limit`: the onlooker-bee phase, a global search: a
///       food source (a pbest) is chosen by fitness-proportional roulette, one of its waypoints
///       is moved by ABC's rule x_j + phi (x_j - x_kj), phi ~ U[-1, 1], k another source; greedy
///       selection against the source and against the individual's own pbest;
///     - age >= scout_age_limit: the modified scout-bee phase: the individual abandons its pbest
///       and restarts around gbest (Gaussian, spread shrinking with the iterations; ABC's
///       uniform restart would almost always give a colliding path in a cavity).
///   Infeasible paths (tip disc touching an obstacle) always rank below feasible ones (a penalty
///   larger than any feasible cost plus the violation), so the best is never made worse.
///   Seeded with the grid path (exactly representable when it has at most `waypoints` corners).
///
/// Cost of a path P_0 .. P_n (the same for both planners, see evaluate_reference_path()):
///
///     J = length + w_clearance * integral_path ((r_tip + band - d(s)) / band)_+^2 ds
///         + w_turn * L_d * sum_i theta_i^2
///         + w_excess * L_d * sum_i ((T_i - turn_allowance * joint_limit)_+ / (turn_allowance * joint_limit))^2
///
/// where d(s) is the exact distance of the path point to each nearby obstacle/wall (the integral
/// is per obstacle, sampled every r_tip / 2 along the segments that come within r_tip + band of it),
/// theta_i is the turning angle at vertex i and T_i the largest |sum of consecutive turning
/// angles| starting at vertex i within one link length of arc: the follow-the-leader body places
/// nodes one link apart, so the turning that falls within one link becomes one joint's bend.
///
/// The first segment leaves the start tip along the last link's direction (the tip cannot turn
/// in place); its length is a decision variable of the optimiser in [0.05, 2] L_d.
///
/// Reproducibility: a run is a pure function of the scene, the options and `seed` (a
/// std::mt19937_64) as long as the iteration limit, not the time limit, stops it.

#include "hrmplan/scene/scene.hpp"

#include <cstdint>
#include <string>

namespace hrmplan {

/// Which planner makes the reference path.
enum class ReferenceMethod {
  automatic,  ///< grid first; if it finds a path, PS-ABC refines it; the lower-cost of the two wins
  psabc,      ///< PS-ABC always (seeded by the grid path when there is one, else by the straight line)
  grid,       ///< the deterministic grid planner alone
};

/// "auto", "psabc" or "grid".
const char* to_string(ReferenceMethod method);
/// Parses "auto" (or "automatic"), "psabc", "grid"; throws InvalidArgument otherwise.
ReferenceMethod reference_method_from_string(const std::string& name);

/// Options of plan_reference_path(). Lengths are in the scene's unit; a negative value means
/// "automatic" where documented. Defaults were chosen from bench/bench_reference.cpp
/// (bench/RESULTS.md, "Reference path").
struct ReferenceOptions {
  ReferenceMethod method = ReferenceMethod::automatic;  ///< planner(s) to use
  std::uint64_t seed = 0;          ///< seed of the optimiser's std::mt19937_64
  double time_limit = 10.0;        ///< wall-clock budget of the whole call, seconds (> 0): a safety stop
                                   ///< far above what max_iterations takes (outcomes do not depend on the clock)
  int max_iterations = 60;         ///< PS-ABC iterations (>= 0; 0 = no optimisation)
  /// PS-ABC cost evaluations, a budget besides max_iterations: PS-ABC evaluates its initial
  /// colony (population paths) and then runs at most (max_evaluations - population) / population
  /// iterations (each evaluates population paths). < 0: automatic, unbounded in the plane and
  /// kPsabcEvaluations3 (planning/reference_path3.hpp) in space; 0: unbounded. A count, never
  /// the clock: the same seed gives the same path.
  int max_evaluations = -1;
  int population = 16;             ///< PS-ABC individuals (>= 2)
  int waypoints = 0;               ///< PS-ABC intermediate waypoints (0 = automatic: the grid path's
                                   ///< corners plus one per 1.5 link lengths of path, within [3, 32])
  int pso_age_limit = 4;           ///< pbest age below which an individual does the PSO phase (>= 1)
  int scout_age_limit = 12;        ///< pbest age from which it becomes a scout (> pso_age_limit)
  double tip_margin = -1.0;        ///< r_tip = half_width + tip_margin (< 0: 0.02 link_length)
  double clearance_band = -1.0;    ///< clearance below r_tip + band is penalised (< 0: half_width, or
                                   ///< 0.2 link_length when half_width is 0)
  double w_clearance = 1.0;        ///< weight of the clearance integral (dimensionless)
  double w_turn = 0.05;            ///< weight of the squared turning angles
  double w_excess = 20.0;          ///< weight of the turning in excess of the allowance per link length
  double turn_allowance = 0.8;     ///< fraction of joint_limit allowed per link length of path, in (0, 1]
  double grid_resolution = -1.0;   ///< grid cell size (< 0: r_tip / 2, enlarged to respect max_grid_cells)
  int max_grid_cells = 250000;     ///< bound on the grid's cell count (>= 100)
  /// 3-D only: the tip margin at which a failed grid search tries to prove that no corridor
  /// exists at any resolution (planning/reference_path3.hpp, "A proof that no corridor exists");
  /// < 0: tip_margin itself; a value above tip_margin acts as tip_margin. A proof at a smaller
  /// margin covers every larger one, so plan_dse passes its floor margin: one proof then covers
  /// all its retries.
  double proof_tip_margin = -1.0;
  /// 3-D only: try that proof at all. plan_dse turns it off in its retries: a proof at its floor
  /// margin that proved nothing in the first call would prove nothing again.
  bool prove_no_corridor = true;
};

/// The parts of the cost J of a path (see the file comment).
struct ReferenceCost {
  double total = 0.0;            ///< J (plus the infeasibility penalty when not feasible)
  double length = 0.0;           ///< path length
  double clearance = 0.0;        ///< w_clearance times the clearance integral
  double turning = 0.0;          ///< the w_turn term
  double excess = 0.0;           ///< the w_excess term
  double violation = 0.0;        ///< how deep the tip disc enters obstacles (0 when feasible)
  bool feasible = false;         ///< tip disc (r_tip) clear of everything along the whole path
  double min_distance = 0.0;     ///< exact smallest distance from the path (centreline) to any obstacle or wall
  double max_turn_per_link = 0.0;  ///< largest T_i (rad): the turning that falls within one link length
};

/// A planned (or given) tip reference path.
struct ReferenceResult {
  bool found = false;        ///< a collision-free path for the tip disc was found
  Points2 waypoints;         ///< M x 2: the start tip first, the target (or a free point within tolerance) last
  double length = 0.0;       ///< path length
  double min_distance = 0.0; ///< exact smallest distance from the path to any obstacle or wall
  double min_clearance = 0.0;///< min_distance - half_width: the clearance of the tip's capsule
  double tip_radius = 0.0;   ///< r_tip used (half_width + tip_margin)
  double max_turn_per_link = 0.0;  ///< largest turning within one link length (rad); compare with joint_limit
  double cost = 0.0;         ///< J of the returned path
  double grid_cost = 0.0;    ///< J of the grid path (0 when the grid planner did not run or failed)
  int iterations = 0;        ///< PS-ABC iterations run
  int evaluations = 0;       ///< PS-ABC cost evaluations
  double time_ms = 0.0;      ///< wall-clock time of the call
  std::string method;        ///< what produced `waypoints`: "grid", "psabc", "scene" or "" (none)
  std::string message;       ///< why nothing was found, or notes (e.g. the target moved within tolerance)
  /// True when found.
  explicit operator bool() const { return found; }
};

/// Plans the tip reference path of `scene` (start tip = last row of start_backbone, leaving
/// along the last link; end = scene.target). Ignores scene.reference (see reference_for_scene()).
///
/// "No path" is a result (found = false with a message), never an exception.
/// \throws InvalidArgument on an invalid scene (robot block, start shape, non-finite or
///         impossible geometry) or options, naming the bad value.
ReferenceResult plan_reference_path(const Scene& scene, const ReferenceOptions& options = {});

/// The scene's own `reference` when it has one (used as given, with its length and clearances
/// evaluated, method = "scene", found = true), else plan_reference_path(scene, options).
ReferenceResult reference_for_scene(const Scene& scene, const ReferenceOptions& options = {});

/// The cost J of an arbitrary path (M x 2, M >= 2) in `scene`, as the planners see it (the same
/// r_tip, band and weights from `options`). Useful to compare paths.
/// \throws InvalidArgument on an invalid scene, options or path
ReferenceCost evaluate_reference_path(const Scene& scene, const Points2& path, const ReferenceOptions& options = {});

/// Checks the parts of a scene the reference planner uses; throws InvalidArgument naming the
/// first bad value (robot block, start_backbone shape and spacing, target, obstacles, walls).
void validate_reference_scene(const Scene& scene);

}  // namespace hrmplan
