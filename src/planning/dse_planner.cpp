// The DSE local planner (planning/dse_planner.hpp): Algorithm 1 of the paper with the corner
// checks of the dynamic safety envelopes, backtracking, the expanded-obstacle baseline, and the
// conversion to a Plan with frames and arm joints.
#include "hrmplan/planning/dse_planner.hpp"

#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/envelope/link_sweep.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "planning/detail/dse_search.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

namespace hrmplan {

namespace detail {
namespace {
std::atomic<bool> g_search_shortcuts{true};
std::atomic<long long> g_search_shortcut_count{0};
}  // namespace
void set_search_shortcuts(bool on) { g_search_shortcuts.store(on); }
long long search_shortcut_count() { return g_search_shortcut_count.load(); }
namespace dse {
bool search_shortcuts() { return g_search_shortcuts.load(std::memory_order_relaxed); }
void count_search_shortcut() { g_search_shortcut_count.fetch_add(1, std::memory_order_relaxed); }
}  // namespace dse
}  // namespace detail

namespace {

using namespace detail::dse;
using V2 = Eigen::Vector2d;

/// The plane: candidate directions are angles, rotated by delta_theta either way; clearances
/// through the planar envelopes (LinkSweep + scene_clearance on a PreparedScene).
struct PlanarSpace : SpaceValues {
  using V = V2;
  using Path = FollowTheLeaderd;
  using Points = Points2;
  using Result = PlannerResult;
  using Dir = double;  ///< direction angle (rad)
  using Frame = int;   ///< +1 / -1: the first rotation direction (counter-clockwise / clockwise)

  const Scene& scene;
  PreparedScene prepared;  ///< the scene for the envelope clearance queries (obstacles, then walls)
  V target;
  double tolerance;

  PlanarSpace(const Scene& s, const PlannerOptions& o, Clock::time_point start)
      : SpaceValues(s.robot, o, start, std::min(s.robot.joint_limit, kPi / 2), 2),
        scene(s), prepared(s), target(s.target), tolerance(s.tolerance) {}

  // --- clearances ---------------------------------------------------------------------------

  /// Converts an envelope query result to the planner's hit (shape indices: obstacles, then
  /// walls, as in PreparedScene).
  Hit<V> to_hit(const SceneClearance& c) const {
    Hit<V> h;
    h.distance = c.distance;
    h.on_body = c.on_body;
    h.on_shape = c.on_other;
    if (c.kind == SceneClearance::Kind::Obstacle) h.shape = c.index;
    if (c.kind == SceneClearance::Kind::Wall) h.shape = prepared.obstacle_count() + c.index;
    return h;
  }

  /// "obstacle 3 (circle)" / "wall 1 (arc)" for a shape index of to_hit().
  std::string describe(int shape) const {
    const int n = prepared.obstacle_count();
    if (shape < 0) return "an obstacle";
    if (shape < n)
      return detail::concat("obstacle ", shape, std::holds_alternative<Circle>(scene.obstacles[size_t(shape)]) ? " (circle)" : " (polygon)");
    return detail::concat("wall ", shape - n, std::holds_alternative<Arc>(scene.walls[size_t(shape - n)]) ? " (arc)" : " (polyline)");
  }

  /// Exact clearance of the capsule [a, b] of radius `radius` (one link at an instant) to the
  /// scene; values above `cutoff` need not be exact.
  Hit<V> segment_clearance(const V& a, const V& b, double radius, double cutoff = kInf) const {
    SweepRegion<double> seg(radius);
    seg.add_segment(a, b);
    ClearanceOptions<double> o;
    o.cutoff = cutoff;
    return to_hit(scene_clearance(seg, prepared, o));
  }

  /// The dynamic-safety-envelope check of the corner at G_i (paper eqs. 9-14, Algorithm 1 line
  /// 7): the ladder family of a link whose ends slide from (G_{i-1}, G_i) to (G_i, c). Every link
  /// of the follow-the-leader motion sweeps exactly this family at that corner (all links have
  /// the same length and nodes are one link apart), so one query per corner covers the whole
  /// body. The query runs on the last two links (G_{i-2} .. c) while the tip moves from G_i to c:
  /// the leading link sweeps the new corner, the second the corner at G_{i-1} again (already
  /// cleared). A shorter final segment (c = the target) gives the partial family, which
  /// LinkSweep covers too. The expanded baseline checks the centreline G_i c against the
  /// obstacles and walls grown by e.
  ///
  /// The expanded baseline is blind at one corner: the start tip's, whose incoming segment is
  /// the start backbone's last link, never checked grown; the trailing links cut that corner on
  /// the first step, so there it also takes the corner's exact envelope (found by fuzz_planner:
  /// a short wall 0.026 L beside the start's last link was swept through).
  Hit<V> step_clearance(const Path& path, int i, double cutoff, double tolerance_now, bool /*witness*/ = true) const {
    if (opt.method == PlannerMethod::expanded) {
      Hit<V> h = segment_clearance(path.node(i), path.node(i + 1), expanded, cutoff);
      if (i == links) {
        const Hit<V> c = corner_clearance(path, i, cutoff, tolerance_now);
        if (c.distance < h.distance) h = c;
      }
      return h;
    }
    return corner_clearance(path, i, cutoff, tolerance_now);
  }

  /// The exact envelope of the step's last two links (the corners at G_i and G_{i-1}).
  Hit<V> corner_clearance(const Path& path, int i, double cutoff, double tolerance_now) const {
    Points2 tail(4, 2);
    for (int k = 0; k < 3; ++k) tail.row(k) = path.node(i - 2 + k).transpose();
    tail.row(3) = path.node(i + 1).transpose();
    try {
      const FollowTheLeaderd motion(tail, 2, L, NodeSpacing::any, alpha_max);
      const LinkSweep sweep(motion, hw, tolerance_now);
      ClearanceOptions<double> o;
      o.cutoff = cutoff;  // values above the cutoff need not be exact: the decision is made
      return to_hit(scene_clearance(sweep.region(), prepared, o));
    } catch (const InvalidArgument&) {
      Hit<V> h;  // a corner the envelope cannot bound (it would jump): never safe
      h.distance = -kInf;
      return h;
    }
  }

  /// Joint angles along the step: 16 samples, refined only when the largest is near the limit
  /// (a joint changes by far less than 0.25 rad between samples 1/15 of a link apart).
  /// Largest joint angle over the step. The joint right behind the tip covers every arc the tip
  /// has passed; while some link still slides across the start backbone (its base point before
  /// the start tip's arc: the tip within sqrt(2) links x L of it, chords being at least 1/sqrt(2)
  /// of their arcs below 90 degrees), every joint of the backbone is checked too.
  double step_joint(const Path& path, double x0, double x1) const {
    double j = detail::max_trailing_joint(path, x0, x1, 16, limit - 0.25);
    if (x0 < path.start_arc() + std::sqrt(2.0) * links * L)
      j = std::max(j, detail::max_backbone_joint(path, x0, x1, 16, limit - 0.25));
    return j;
  }

  std::string step_rule(const Path&, int) const { return ""; }

  // --- candidate directions -----------------------------------------------------------------

  static Dir dir_of(const V& d) { return std::atan2(d.y(), d.x()); }
  static V along(const V& from, Dir theta, double len) { return from + len * V(std::cos(theta), std::sin(theta)); }
  static double incoming(const Path& path, int node) {
    const V d = path.node(node) - path.node(node - 1);
    return std::atan2(d.y(), d.x());
  }
  double deflection(const Path& path, int node, Dir theta) const {
    return std::abs(wrap(theta - incoming(path, node)));
  }
  int rotation_directions(const Level<PlanarSpace>&, const Path&) const { return 2; }
  /// With the witness of a failed candidate: turn away from the nearest shape (obstacle on the
  /// left: clockwise first); without one: toward straight ahead (less deflection); with no
  /// failure at all (null): counter-clockwise first.
  void set_frame(Level<PlanarSpace>& lv, const Path& path, const Verdict<V>* v, Dir theta) const {
    if (!v) {
      lv.frame = 1;
      return;
    }
    const V Gi = path.node(lv.node);
    const V u(std::cos(theta), std::sin(theta));
    if (v->has_witness) {
      const V w = v->hit.on_shape - Gi;
      const double cr = u.x() * w.y() - u.y() * w.x();
      lv.frame = cr > 0 ? -1 : 1;
    } else {
      const V din = Gi - path.node(lv.node - 1);
      const double turn = detail::relative_angle<double>(din, u);
      lv.frame = turn > 0 ? -1 : 1;
    }
  }
  Dir rotated(const Level<PlanarSpace>& lv, int j, int k) const {
    const int d = j == 0 ? lv.frame : -lv.frame;
    return lv.u0 + d * k * opt.delta_theta;
  }
  static bool is_rotation(const Level<PlanarSpace>& lv, Dir theta) { return std::abs(wrap(theta - lv.u0)) > 1e-12; }
  /// Look-ahead direction k: the eq. (16) direction, then +-m 2 delta_theta.
  Dir look_dir(const Path&, Dir theta, int k) const {
    const int m = (k + 1) / 2, sign = k % 2 ? 1 : -1;
    return theta + sign * m * 2 * opt.delta_theta;
  }
  std::string rotation_text() const {
    return detail::concat("rotations of ", fmt(opt.delta_theta * 180 / kPi, 2), " deg, up to ", opt.tries, " each way");
  }
  static std::string point_text(const V& p) { return fmt_point(p); }

  // --- post-optimisation moves --------------------------------------------------------------

  static int move_count() { return 2; }
  /// Move t of a node pair: G_k turned about G_{k-1} by +-step; G_{k+1} on the circle of radius
  /// L about the new G_k and of radius |G_{k+2} - G_{k+1}| about G_{k+2}, the intersection
  /// nearer the old G_{k+1}.
  bool moved_pair(const V& a, const V& gk, const V& gk1, const V& b, int t, double step, V& nk, V& nk1) const {
    turn_point(a, gk, gk1, t, step, gk, nk);
    return reclose(nk, gk1, b, nk1);
  }

  /// The turn of move t (the rotation of moved_pair's G_k about G_{k-1} = a) applied to any
  /// point p: about a by +-step. The chain's run moves turn or shift several nodes with it.
  bool turn_point(const V& a, const V&, const V&, int t, double step, const V& p, V& out) const {
    const double phi = t == 0 ? step : -step;
    const V d = p - a;
    out = a + V(std::cos(phi) * d.x() - std::sin(phi) * d.y(), std::sin(phi) * d.x() + std::cos(phi) * d.y());
    return true;
  }
  /// Directions of the slide moves of a run whose unit direction is u: +-normal, +-along.
  static int slide_count() { return 4; }
  static bool slide_dir(const V& u, int t, V& d) {
    const V w(-u.y(), u.x());
    d = t == 0 ? w : t == 1 ? V(-w) : t == 2 ? u : V(-u);
    return true;
  }
  /// Re-closes a chain: the point at L from `prev` and at |b - old| from b, the intersection
  /// nearer `old` (moved_pair's G_{k+1}); false when the circles do not meet.
  bool reclose(const V& prev, const V& old, const V& b, V& out) const {
    const double r2 = (b - old).norm();
    const V e = b - prev;
    const double D = e.norm();
    if (!(D > 1e-12 * L) || D > L + r2 || D < std::abs(L - r2)) return false;
    const double along_e = (L * L - r2 * r2 + D * D) / (2 * D);
    const double h = std::sqrt(std::max(0.0, L * L - along_e * along_e));
    const V u = e / D, w(-u.y(), u.x());
    const V p1 = prev + along_e * u + h * w, p2 = prev + along_e * u - h * w;
    out = (p1 - old).squaredNorm() <= (p2 - old).squaredNorm() ? p1 : p2;
    return true;
  }

  // --- start and final verification --------------------------------------------------------

  /// Checks the start: backbone capsules and the corners of a bent start clear, its joints
  /// within the limit, no self-overlap. Returns "" when fine.
  std::string check_start(const Points2& start) const {
    const int n = int(start.rows());
    for (int k = 0; k + 1 < n; ++k) {
      const Hit<V> h = segment_clearance(start.row(k).transpose(), start.row(k + 1).transpose(), hw);
      if (h.distance <= 0)
        return detail::concat("the start backbone's link ", k + 1, " touches ", describe(h.shape), " (clearance ",
                              fmt(h.distance, 3), ")");
    }
    for (int k = 1; k + 1 < n; ++k) {
      const double a = std::abs(detail::relative_angle<double>((start.row(k) - start.row(k - 1)).transpose(),
                                                               (start.row(k + 1) - start.row(k)).transpose()));
      if (a > limit)
        return detail::concat("the start backbone's joint ", k + 1, " bends ", a, " rad, above the joint limit ", limit);
      if (a > kPi / 2 + 1e-9)
        return detail::concat("the start backbone's joint ", k + 1, " bends ", a,
                              " rad, above 90 degrees (the follow-the-leader motion would jump)");
    }
    // As the tip moves on, every start corner is swept by the links: the leading ends of all
    // links together pass every arc x in [arc(node 1), arc(tip)]. A 2-link motion over the start
    // backbone has exactly that family (link 1 leads over [arc(1), arc(n-2)], link 2 over
    // [arc(2), arc(n-1)]), so its LinkSweep is the start corners' cover.
    const double threshold = 1e-9 * L;
    Hit<V> h;
    try {
      const FollowTheLeaderd corners(start, 2, L, NodeSpacing::any, kPi / 2);
      const LinkSweep sweep(corners, hw, tol);
      ClearanceOptions<double> o;
      o.cutoff = threshold;
      h = to_hit(scene_clearance(sweep.region(), prepared, o));
    } catch (const InvalidArgument& e) {
      return std::string("the start backbone's motion cannot be bounded by the safety envelopes: ") + e.what();
    }
    if (h.distance <= threshold)
      return detail::concat("the links of the bent start backbone would sweep into ", describe(h.shape), " near ",
                            fmt_point(h.on_shape), " as they follow the tip");
    const FollowTheLeaderd motion(start, links, L, NodeSpacing::any, alpha_max);
    const double sc = detail::self_clearance(motion, motion.end_arc(), hw);
    if (sc == sc && sc <= 0) return "non-neighbour links of the start backbone overlap";
    return "";
  }

  /// The final safety net over the whole motion. Fills the result's clearance statistics;
  /// returns "" when the motion is valid.
  std::string verify_motion(const Path& path, PlannerResult& res) const {
    const Points2& pts = path.path();
    const std::string bad = FollowTheLeaderd::check_path(pts, links, L);
    if (!bad.empty()) return "the node chain breaks the plan format: " + bad;
    const int n = path.nodes();
    // Clearance of the whole sweep through the safety envelopes (conservative, to within the
    // tolerance): the same query as the per-corner checks, over the whole motion at once.
    Hit<V> h;
    try {
      h = to_hit(chain_clearance(pts, scene.robot, prepared, tol));
    } catch (const InvalidArgument& e) {
      return std::string("the motion cannot be bounded by the safety envelopes: ") + e.what();
    }
    res.min_clearance = h.distance;
    // Joint angles: the interior joints of the family, refined per stretch, and the frames of the
    // motion as FollowTheLeader computes them (the first joint is relative to the base heading).
    // The verification belongs to the call's time budget too: a very long chain that cannot be
    // verified in time is not returned as reached ("time limit", with where it stopped).
    auto late_msg = [&](const std::string& where) {
      return detail::concat("time limit: ", fmt(opt.time_limit * 1000, 1), " ms used up during the final verification of the ",
                            n - (links + 1), "-node plan (", where, "); the node chain reached the target but is not verified");
    };
    if (late()) return late_msg("before the joint checks");
    double jmax = 0;
    for (int i = 2; i + 1 < n; ++i) {
      jmax = std::max(jmax, detail::max_trailing_joint(path, path.node_arc(i), path.node_arc(i + 1), 32));
      if ((i & 15) == 0 && late()) return late_msg(detail::concat("joint check at node index ", i, " of ", n));
    }
    const FollowTheLeaderd motion(pts, links, L);
    const double S = motion.length();
    const int samples = std::max(2, int(std::ceil(S / L * 64)));
    for (int k = 0; k <= samples; ++k) {
      const double s = S * k / samples;
      if ((k & 255) == 255 && late()) return late_msg(detail::concat("motion sample at tip arc ", fmt(s), " of ", fmt(S)));
      const Eigen::VectorXd q = motion.joints(s);
      jmax = std::max(jmax, q.cwiseAbs().maxCoeff());
    }
    return verify_self_and_verdict(*this, path, h, jmax, "a joint", res, late_msg);
  }
};

void local_impl(const Scene& scene, const Points2& reference, const PlannerOptions& opt, Clock::time_point t0,
                PlannerResult& res) {
  const PlanarSpace su(scene, opt, t0);
  detail::dse::local_impl(su, scene.start_backbone, reference, res);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

const char* to_string(PlannerMethod method) { return method == PlannerMethod::dse ? "dse" : "expanded"; }

PlannerMethod planner_method_from_string(const std::string& name) {
  if (name == "dse") return PlannerMethod::dse;
  if (name == "expanded") return PlannerMethod::expanded;
  detail::raise<InvalidArgument>("method: expected \"dse\" or \"expanded\", got \"", name, "\"");
}

double max_expanded_size(const PlanarRobot& robot) {
  const double a = std::min(robot.joint_limit, kPi / 2);
  return 0.5 * robot.link_length * std::tan(0.5 * a) + robot.half_width;
}

void validate_planner_options(const PlannerOptions& o) {
  using detail::raise;
  if (!(o.time_limit > 0) || !std::isfinite(o.time_limit))
    raise<InvalidArgument>("time_limit: expected a finite number of seconds > 0, got ", o.time_limit);
  if (o.max_iterations < 1) raise<InvalidArgument>("max_iterations: expected >= 1, got ", o.max_iterations);
  if (o.reference.time_limit == 0 || !std::isfinite(o.reference.time_limit))
    raise<InvalidArgument>("reference.time_limit: expected a finite number of seconds > 0 (< 0: automatic, the rest of "
                           "time_limit), got ", o.reference.time_limit);
  if (o.max_backtracks < 0) raise<InvalidArgument>("max_backtracks: expected >= 0, got ", o.max_backtracks);
  if (!(o.delta_theta > 0) || !(o.delta_theta < kPi / 2))
    raise<InvalidArgument>("delta_theta: expected a value in (0, pi/2) rad, got ", o.delta_theta);
  if (o.tries < 1) raise<InvalidArgument>("tries: expected >= 1, got ", o.tries);
  if (o.look_ahead_tries < 0) raise<InvalidArgument>("look_ahead_tries: expected >= 0, got ", o.look_ahead_tries);
  if (!std::isfinite(o.clearance_margin))
    raise<InvalidArgument>("clearance_margin: expected a finite value (< 0 for automatic), got ", o.clearance_margin);
  if (!(o.joint_margin >= 0) || !(o.joint_margin < 0.5))
    raise<InvalidArgument>("joint_margin: expected a value in [0, 0.5) rad, got ", o.joint_margin);
  if (!std::isfinite(o.desired_clearance))
    raise<InvalidArgument>("desired_clearance: expected a finite value (< 0 for automatic), got ", o.desired_clearance);
  if (!(o.max_speed_gain >= 1) || !std::isfinite(o.max_speed_gain))
    raise<InvalidArgument>("max_speed_gain: expected a finite value >= 1, got ", o.max_speed_gain);
  if (!std::isfinite(o.sweep_tolerance) || o.sweep_tolerance == 0)
    raise<InvalidArgument>("sweep_tolerance: expected a finite value > 0 (< 0 for automatic), got ", o.sweep_tolerance);
}

PlannerResult plan_local(const Scene& scene, const Points2& reference, const PlannerOptions& options) {
  const Clock::time_point t0 = Clock::now();
  validate_reference_scene(scene);
  validate_planner_options(options);
  if (reference.rows() < 2) detail::raise<InvalidArgument>("reference: expected at least 2 points, got ", reference.rows());
  if (!reference.allFinite()) detail::raise<InvalidArgument>("reference: expected finite points");
  PlannerResult res;
  fill_common(res, scene, options);
  res.reference = reference;
  local_impl(scene, reference, options, t0, res);
  res.planning_time_ms = ms_since(t0);
  return res;
}

PlannerResult plan_dse(const Scene& scene, const PlannerOptions& options) {
  return plan_dse(scene, options, Clock::now());
}

PlannerResult plan_dse(const Scene& scene, const PlannerOptions& options, Clock::time_point started) {
  validate_reference_scene(scene);
  validate_planner_options(options);
  PlannerResult res;
  fill_common(res, scene, options);
  plan_pipeline(
      scene, options, started, res,
      [](const Scene& s, const ReferenceOptions& ro) { return reference_for_scene(s, ro); },
      [&](const Points2& reference) { local_impl(scene, reference, options, started, res); });
  return res;
}

Plan to_plan(const PlannerResult& r, const PlanOutputOptions& out) {
  Plan p;
  p.status = r.status;
  p.message = r.message;
  p.units = r.units;
  p.robot = r.robot;
  p.path = r.path;
  const int links = r.robot.links;
  if (out.frames && r.path.rows() > links + 1) {
    p.frames = plan_frames(r.path, links, r.robot.link_length, out.frame_step);
    if (out.arm_joints) {
      // The arm model with one universal joint per link (plan_arm_parameters): planar angles on
      // the pitch joints. A robot block the model cannot take (none is known) leaves them out.
      const std::optional<HrmParameters> hp = [&]() -> std::optional<HrmParameters> {
        try {
          return plan_arm_parameters(r.robot, r.units);
        } catch (const Error&) {
          return std::nullopt;
        }
      }();
      if (hp) {
        const Hrm<double> arm(*hp);
        for (PlanFrame& f : p.frames) f.arm_joints = arm.arm_joints_from_planar(f.joints);
      }
    }
  }
  fill_plan_stats(r, p.stats);
  return p;
}

Plan plan_scene(const Scene& scene, const PlannerOptions& options, const PlanOutputOptions& output) {
  return to_plan(plan_dse(scene, options), output);
}

}  // namespace hrmplan
