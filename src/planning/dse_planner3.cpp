// The DSE planner in space (planning/dse_planner3.hpp): the planner's one search
// (planning/detail/dse_search.hpp) with candidate directions turned in a cone, the 3-D safety
// envelopes (MotionSweep3 against a CollisionWorld3), the arm's 2 x links joints and the
// base-plane rule.
#include "hrmplan/planning/dse_planner3.hpp"

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"
#include "hrmplan/planning/reference_path3.hpp"
#include "hrmplan/planning/detail/bit_memo.hpp"
#include "planning/detail/dse_search.hpp"

#include <array>
#include <atomic>
#include <cmath>

namespace hrmplan {

namespace detail {
namespace {
std::atomic<bool> g_step_memo{true};
std::atomic<long long> g_step_memo_hits{0};
}  // namespace
void set_step_clearance_memo(bool on) { g_step_memo.store(on); }
long long step_clearance_memo_hits() { return g_step_memo_hits.load(); }
}  // namespace detail

namespace {

using namespace detail::dse;
using V3 = Eigen::Vector3d;

/// Angle between two non-zero vectors, in [0, pi].
double angle_between(const V3& a, const V3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// A unit vector normal to u (u unit): the horizontal one to its left when u is not vertical.
V3 some_normal(const V3& u) {
  V3 h = V3::UnitZ().cross(u);
  if (h.norm() < 1e-9) h = V3::UnitX().cross(u);
  return h.normalized();
}

/// The part of w normal to the unit vector u, normalised; `fallback` when w is (nearly) along u.
V3 normal_part(const V3& w, const V3& u, const V3& fallback) {
  const V3 n = w - w.dot(u) * u;
  return n.norm() > 1e-9 * std::max(1.0, w.norm()) ? V3(n.normalized()) : fallback;
}

/// Space: candidate directions are unit vectors, turned in a cone about the prediction;
/// clearances through MotionSweep3 on the scene's CollisionWorld3; joints of the arm model.
struct Space3 : SpaceValues {
  using V = V3;
  using Path = FollowTheLeader3d;
  using Points = Points3;
  using Result = PlannerResult3;
  using Dir = V3;  ///< unit direction
  /// How a level turns its candidates: cos(k delta) u0 + sin(k delta) push[j], j < count.
  struct Frame {
    std::array<V3, 8> push{};
    int count = 0;
  };

  const Scene3& scene;
  const CollisionWorld3& world;
  Hrmd arm;           ///< the plan's arm model (plan_arm_parameters of the robot block)
  double z0 = 0;      ///< the base plane
  double floor_tol = 0;  ///< 1e-6 L: on the floor
  V target;
  double tolerance;
  SweptVolumeOptions sweep_options;
  /// The step clearances already answered in this call (the DSE method's corner queries), by
  /// the bits of the query's four nodes, tolerance, cutoff and witness flag: a candidate's
  /// corner comes again in the chain's figures and in the post-optimisation's re-checks of
  /// places whose nodes did not move. Bounded; exact (the query is a pure function of those).
  mutable detail::BitMemo<15, Hit<V3>> step_memo{detail::g_step_memo.load() ? 8192u : 0u};

  Space3(const Scene3& s, const CollisionWorld3& w, const PlannerOptions& o, Clock::time_point start)
      : SpaceValues(s.robot, o, start, kPi / 2, 3), scene(s), world(w), arm(plan_arm_parameters(s.robot, s.units)),
        z0(s.start_backbone(0, 2)), floor_tol(1e-6 * s.robot.link_length), target(s.target), tolerance(s.tolerance) {}

  bool on_floor(const V& p) const { return std::abs(p.z() - z0) <= floor_tol; }

  // --- clearances ---------------------------------------------------------------------------

  Hit<V> to_hit(const MotionClearance3& c) const {
    Hit<V> h;
    h.distance = c.distance;
    h.on_body = c.on_body;
    h.on_shape = c.on_obstacle;
    h.shape = c.obstacle;
    return h;
  }

  /// "obstacle 3 (cylinder)" / "obstacle 0 (mesh casing.stl)".
  std::string describe(int shape) const {
    if (shape < 0 || shape >= int(scene.obstacles.size())) return "an obstacle";
    const Obstacle3& o = scene.obstacles[size_t(shape)];
    const std::string kind = std::holds_alternative<Sphere>(o)     ? "sphere"
                             : std::holds_alternative<Cylinder>(o) ? "cylinder"
                             : std::holds_alternative<Box>(o)      ? "box"
                                                                   : "mesh " + std::get<Mesh>(o).file;
    return detail::concat("obstacle ", shape, " (", kind, ")");
  }

  /// Clearance of the capsules of a polyline at rest, radius `radius`.
  Hit<V> capsules_clearance(const Points3& polyline, double radius, double cutoff = kInf) const {
    SweptVolumeOptions o = sweep_options;
    o.tolerance = tol;
    const MotionSweep3 sweep(polyline, radius, L, o);
    return to_hit(motion_clearance(sweep, world, cutoff));
  }

  /// The 3-D envelope of the step (the planar one's reasoning: one query on the last two links
  /// G_{i-2} .. G_{i+1} while the tip moves from G_i to G_{i+1} covers the corner every link will
  /// sweep), or the expanded baseline's centreline capsule G_i G_{i+1} of radius e. Without
  /// `witness` only pass / fail against the margin matters (contacts keep no FCL witness).
  Hit<V> step_clearance(const Path& path, int i, double cutoff, double tolerance_now, bool witness = true) const {
    if (opt.method == PlannerMethod::expanded) {
      Points3 seg(2, 3);
      seg.row(0) = path.node(i).transpose();
      seg.row(1) = path.node(i + 1).transpose();
      return capsules_clearance(seg, expanded, cutoff);
    }
    Points3 tail(4, 3);
    for (int k = 0; k < 3; ++k) tail.row(k) = path.node(i - 2 + k).transpose();
    tail.row(3) = path.node(i + 1).transpose();
    detail::BitMemo<15, Hit<V>>::Key key;
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) key[size_t(3 * k + c)] = tail(k, c);
    key[12] = tolerance_now;
    key[13] = cutoff;
    key[14] = witness ? 1.0 : 0.0;
    if (const Hit<V>* known = step_memo.find(key)) {
      detail::g_step_memo_hits.fetch_add(1, std::memory_order_relaxed);
      return *known;
    }
    const Hit<V> h = corner_clearance(tail, cutoff, tolerance_now, witness);
    step_memo.put(key, h);
    return h;
  }

  /// The step's corner query itself (step_clearance() without the memo).
  Hit<V> corner_clearance(const Points3& tail, double cutoff, double tolerance_now, bool witness) const {
    try {
      const FollowTheLeader3d motion(tail, 2, L, NodeSpacing::any, alpha_max);
      SweptVolumeOptions o = sweep_options;
      o.tolerance = tolerance_now;
      o.contact_witness = witness;
      const MotionSweep3 sweep(motion, hw, o);
      return to_hit(motion_clearance(sweep, world, cutoff));
    } catch (const InvalidArgument&) {
      Hit<V> h;  // a step the envelopes cannot bound (it would jump): never safe
      h.distance = -kInf;
      return h;
    }
  }

  /// Largest arm joint angle over the step (every one of the 2 x links angles): 16 samples per
  /// link plus the node passes, refined only near the limit (as the planar planner); +inf where
  /// the motion or the base frame is undefined (never admissible). Below quiet_joint() no
  /// decision reads the exact figure, so a cheap upper bound that stays there is returned.
  double step_joint(const Path& path, double x0, double x1) const {
    try {
      const double s0 = x0 - path.start_arc(), s1 = x1 - path.start_arc();
      const double bound = arm_joint_bound(arm, path, s0, s1, quiet_joint());
      if (bound < kInf) return bound;
      return max_arm_joint(arm, path, s0, s1, 16, limit - 0.25).angle;
    } catch (const InvalidArgument&) {
      return kInf;
    }
  }

  /// The base-plane rule: while the tip moves from G_i to G_{i+1} the base point travels segment
  /// (i - links, i + 1 - links), which must lie in the base plane.
  std::string step_rule(const Path& path, int i) const {
    const int j = i + 1 - links;
    if (j >= 1 && !on_floor(path.node(j)))
      return "would drive the base off its plane z = " + fmt(z0, 3) + " (the base may leave it only within the arm's reach of the end)";
    return "";
  }

  // --- candidate directions -----------------------------------------------------------------

  static Dir dir_of(const V& d) { return d.normalized(); }
  static V along(const V& from, const Dir& u, double len) { return from + len * u; }
  double deflection(const Path& path, int node, const Dir& u) const {
    return angle_between(path.node(node) - path.node(node - 1), u);
  }
  /// On the floor with a horizontal prediction: the two horizontal turns; else the cone.
  bool floor_level(const Level<Space3>& lv, const Path& path) const {
    return on_floor(path.node(lv.node)) && std::abs(lv.u0.z()) <= 1e-12;
  }
  int rotation_directions(const Level<Space3>& lv, const Path& path) const { return floor_level(lv, path) ? 2 : 8; }
  /// The first turn: away from the witness of a failed candidate; without a witness towards the
  /// incoming direction (less deflection); with no failure (null) to the left / upwards.
  void set_frame(Level<Space3>& lv, const Path& path, const Verdict<V>* v, const Dir&) const {
    const V Gi = path.node(lv.node);
    const V u0 = lv.u0;
    const V din = (Gi - path.node(lv.node - 1)).normalized();
    Frame& f = lv.frame;
    if (floor_level(lv, path)) {
      const V h = some_normal(u0);  // horizontal, to the left of u0
      double side = 1;              // +1: turn left first
      if (v && v->has_witness) side = (v->hit.on_shape - Gi).dot(h) > 0 ? -1 : 1;
      else if (v) side = din.dot(h) > 0 ? 1 : -1;
      f.push[0] = side * h;
      f.push[1] = -side * h;
      f.count = 2;
      return;
    }
    V p0 = normal_part(V3::UnitZ(), u0, some_normal(u0));  // default: upwards
    if (v && v->has_witness) p0 = -normal_part(v->hit.on_shape - Gi, u0, -p0);
    else if (v) p0 = normal_part(din, u0, p0);
    const V q = u0.cross(p0).normalized();
    const double r = std::sqrt(0.5);
    f.push = {p0, -p0, q, -q, r * (p0 + q), r * (p0 - q), r * (-p0 + q), r * (-p0 - q)};
    f.count = 8;
  }
  Dir rotated(const Level<Space3>& lv, int j, int k) const {
    const double a = k * opt.delta_theta;
    return (std::cos(a) * lv.u0 + std::sin(a) * lv.frame.push[size_t(j)]).normalized();
  }
  static bool is_rotation(const Level<Space3>& lv, const Dir& u) { return (u - lv.u0).norm() > 1e-12; }
  /// Look-ahead direction k: eq. (16)'s, then turned by +-m 2 delta_theta in the plane of the
  /// corner at c1 (about the normal of the last segment and u; horizontal turns on the floor).
  Dir look_dir(const Path& path, const Dir& u, int k) const {
    if (k == 0) return u;
    const int m = (k + 1) / 2, sign = k % 2 ? 1 : -1;
    const int n = path.nodes();
    const V c1 = path.node(n - 1);
    const V din = (c1 - path.node(n - 2)).normalized();
    V axis = din.cross(u);
    if (on_floor(c1) && std::abs(u.z()) <= 1e-12) axis = V3::UnitZ();
    else if (axis.norm() < 1e-9) axis = some_normal(u);
    axis.normalize();
    const double a = sign * m * 2 * opt.delta_theta;
    // Rodrigues (u normal to axis unless on the floor, where axis is z and u horizontal)
    return (std::cos(a) * u + std::sin(a) * axis.cross(u) + (1 - std::cos(a)) * axis.dot(u) * axis).normalized();
  }
  std::string rotation_text() const {
    return detail::concat("turns of ", fmt(opt.delta_theta * 180 / kPi, 2), " deg, up to ", opt.tries,
                          " in each of 8 directions about the prediction (2 on the floor)");
  }

  // --- post-optimisation moves --------------------------------------------------------------

  static int move_count() { return 4; }
  /// Moves 0, 1: G_k turned about G_{k-1} by +-step about the normal of the plane (G_{k-1},
  /// G_k, G_{k+1}); moves 2, 3: about the axis in that plane normal to G_k - G_{k-1}. G_{k+1}:
  /// the point nearest the old one on the circle where the spheres of radius L about the new
  /// G_k and |G_{k+2} - G_{k+1}| about G_{k+2} meet. On the floor only the vertical axis.
  bool moved_pair(const V& a, const V& gk, const V& gk1, const V& b, int t, double step, V& nk, V& nk1) const {
    const V d = gk - a;
    const bool flat = on_floor(a) && on_floor(gk) && on_floor(gk1) && on_floor(b);
    if (flat && t >= 2) return false;
    V n1 = d.cross(gk1 - gk);
    if (flat) n1 = V3::UnitZ();
    if (n1.norm() < 1e-9 * L * L) n1 = some_normal(d.normalized()) * L;
    n1.normalize();
    const V axis = t < 2 ? n1 : V(d.normalized().cross(n1).normalized());
    const double phi = t % 2 == 0 ? step : -step;
    nk = a + std::cos(phi) * d + std::sin(phi) * axis.cross(d) + (1 - std::cos(phi)) * axis.dot(d) * axis;
    const double r2 = (b - gk1).norm();
    const V e = b - nk;
    const double D = e.norm();
    if (!(D > 1e-12 * L) || D > L + r2 || D < std::abs(L - r2)) return false;
    const double along_e = (L * L - r2 * r2 + D * D) / (2 * D);
    const double h = std::sqrt(std::max(0.0, L * L - along_e * along_e));
    const V u = e / D;
    const V centre = nk + along_e * u;
    const V towards = normal_part(gk1 - centre, u, some_normal(u));
    nk1 = centre + h * towards;
    if (flat) nk1.z() = z0;  // keep the floor exactly (rounding of the rotation)
    if (flat) nk.z() = z0;
    return true;
  }
  /// The turn of move t (moved_pair's rotation of G_k about G_{k-1} = a, its axis from a, gk,
  /// gk1) applied to any point p; the chain's run moves turn or shift several nodes with it.
  bool turn_point(const V& a, const V& gk, const V& gk1, int t, double step, const V& p, V& out) const {
    const V d = gk - a;
    const bool flat = on_floor(a) && on_floor(gk) && on_floor(gk1);
    if (flat && t >= 2) return false;
    V n1 = d.cross(gk1 - gk);
    if (flat) n1 = V3::UnitZ();
    if (n1.norm() < 1e-9 * L * L) n1 = some_normal(d.normalized()) * L;
    n1.normalize();
    const V axis = t < 2 ? n1 : V(d.normalized().cross(n1).normalized());
    const double phi = t % 2 == 0 ? step : -step;
    const V w = p - a;
    out = a + std::cos(phi) * w + std::sin(phi) * axis.cross(w) + (1 - std::cos(phi)) * axis.dot(w) * axis;
    if (flat && on_floor(p)) out.z() = z0;
    return true;
  }
  /// Directions of the slide moves of a run whose unit direction is u: +-p, +-q (normal to u;
  /// p as near the vertical as it gets), +-along.
  static int slide_count() { return 6; }
  static bool slide_dir(const V& u, int t, V& d) {
    const V p = normal_part(V3::UnitZ(), u, some_normal(u));
    const V q = u.cross(p).normalized();
    const V dirs[6] = {p, -p, q, -q, u, -u};
    d = dirs[t];
    return true;
  }
  /// Re-closes a chain: the point nearest `old` at L from `prev` and at |b - old| from b
  /// (moved_pair's G_{k+1}); false when the spheres do not meet.
  bool reclose(const V& prev, const V& old, const V& b, V& out) const {
    const double r2 = (b - old).norm();
    const V e = b - prev;
    const double D = e.norm();
    if (!(D > 1e-12 * L) || D > L + r2 || D < std::abs(L - r2)) return false;
    const double along_e = (L * L - r2 * r2 + D * D) / (2 * D);
    const double h = std::sqrt(std::max(0.0, L * L - along_e * along_e));
    const V u = e / D;
    const V centre = prev + along_e * u;
    out = centre + h * normal_part(old - centre, u, some_normal(u));
    if (on_floor(prev) && on_floor(old) && on_floor(b)) out.z() = z0;
    return true;
  }

  // --- start and final verification --------------------------------------------------------

  /// Checks the start: its links clear, the corners of a bent start clear as the links follow
  /// the tip, its arm joints within the limit, no self-overlap. Returns "" when fine.
  std::string check_start(const Points3& start) const {
    const Hit<V> rest = capsules_clearance(start, hw);
    if (rest.distance <= 0)
      return detail::concat("the start backbone touches ", describe(rest.shape), " near ", fmt_point(rest.on_shape),
                            " (clearance ", fmt(rest.distance, 3), ")");
    const double threshold = 1e-9 * L;
    Hit<V> h;
    try {
      // As in the plane: a 2-link motion over the start backbone sweeps every start corner.
      const FollowTheLeader3d corners(start, 2, L, NodeSpacing::any, kPi / 2);
      SweptVolumeOptions o = sweep_options;
      o.tolerance = tol;
      const MotionSweep3 sweep(corners, hw, o);
      h = to_hit(motion_clearance(sweep, world, threshold));
    } catch (const InvalidArgument& e) {
      return std::string("the start backbone's motion cannot be bounded by the safety envelopes: ") + e.what();
    }
    if (h.distance <= threshold)
      return detail::concat("the links of the bent start backbone would sweep into ", describe(h.shape), " near ",
                            fmt_point(h.on_shape), " as they follow the tip");
    const FollowTheLeader3d motion(start, links, L, NodeSpacing::any, alpha_max);
    try {
      const Eigen::VectorXd q = arm_joints_at(arm, motion, 0.0);
      const double qmax = q.cwiseAbs().maxCoeff();
      if (qmax > limit) return detail::concat("an arm joint of the start bends ", qmax, " rad, above the joint limit ", limit);
    } catch (const InvalidArgument& e) {
      return std::string("the start backbone has no arm joints: ") + e.what();
    }
    const double sc = detail::self_clearance(motion, motion.end_arc(), hw);
    if (sc == sc && sc <= 0) return "non-neighbour links of the start backbone overlap";
    return "";
  }

  /// The final safety net over the whole motion (the plan format's rules, the base plane, the
  /// whole sweep's clearance, every arm joint, self-overlap). "" when the motion is valid.
  std::string verify_motion(const Path& path, PlannerResult3& res) const {
    const Points3& pts = path.path();
    const std::string bad = FollowTheLeader3d::check_path(pts, links, L);
    if (!bad.empty()) return "the node chain breaks the plan format: " + bad;
    const int n = path.nodes();
    for (int i = links; i + 1 < n; ++i) {
      const std::string r = step_rule(path, i);
      if (!r.empty()) return detail::concat("the step to node index ", i + 1, " ", r);
    }
    auto late_msg = [&](const std::string& where) {
      return detail::concat("time limit: ", fmt(opt.time_limit * 1000, 1), " ms used up during the final verification of the ",
                            n - (links + 1), "-node plan (", where, "); the node chain reached the target but is not verified");
    };
    Hit<V> h;
    try {
      SweptVolumeOptions o = sweep_options;
      o.tolerance = tol;
      h = to_hit(chain_clearance3(pts, scene.robot, world, o));
    } catch (const InvalidArgument& e) {
      return std::string("the motion cannot be bounded by the safety envelopes: ") + e.what();
    }
    res.min_clearance = h.distance;
    if (late()) return late_msg("before the joint checks");
    double jmax = 0;
    try {
      for (int i = links; i + 1 < n; ++i) {
        jmax = std::max(jmax, max_arm_joint(arm, path, path.node_arc(i) - path.start_arc(),
                                            path.node_arc(i + 1) - path.start_arc(), 32).angle);
        if ((i & 15) == 0 && late()) return late_msg(detail::concat("joint check at node index ", i, " of ", n));
      }
      jmax = std::max(jmax, arm_joints_at(arm, path, 0.0).cwiseAbs().maxCoeff());
    } catch (const InvalidArgument& e) {
      return std::string("the arm joints are undefined along the motion: ") + e.what();
    }
    return verify_self_and_verdict(*this, path, h, jmax, "an arm joint", res, late_msg);
  }
};

void check_reference3(const Points3& reference) {
  if (reference.rows() < 2) detail::raise<InvalidArgument>("reference: expected at least 2 points, got ", reference.rows());
  if (!reference.allFinite()) detail::raise<InvalidArgument>("reference: expected finite points");
}

}  // namespace

PlannerResult3 plan_local(const Scene3& scene, const CollisionWorld3& world, const Points3& reference,
                          const PlannerOptions& options) {
  const Clock::time_point t0 = Clock::now();
  validate_planner_options(options);
  check_reference3(reference);
  PlannerResult3 res;
  fill_common(res, scene, options);
  res.reference = reference;
  const Space3 su(scene, world, options, t0);
  detail::dse::local_impl(su, scene.start_backbone, reference, res);
  res.planning_time_ms = ms_since(t0);
  return res;
}

PlannerResult3 plan_dse(const Scene3& scene, const PlannerOptions& options) { return plan_dse(scene, options, Clock::now()); }

PlannerResult3 plan_dse(const Scene3& scene, const PlannerOptions& options, Clock::time_point started) {
  validate_planner_options(options);
  const CollisionWorld3 world(scene);  // meshes read once, for the reference and the envelopes
  return plan_dse(scene, world, options, started);
}

PlannerResult3 plan_dse(const Scene3& scene, const CollisionWorld3& world, const PlannerOptions& options,
                        Clock::time_point started) {
  validate_planner_options(options);
  PlannerResult3 res;
  fill_common(res, scene, options);
  plan_pipeline(
      scene, options, started, res,
      [&world](const Scene3& s, const ReferenceOptions& ro) { return reference_for_scene(s, world, ro); },
      [&](const Points3& reference) {
        const Space3 su(scene, world, options, started);
        detail::dse::local_impl(su, scene.start_backbone, reference, res);
      });
  return res;
}

Plan3 plan_scene(const Scene3& scene, const PlannerOptions& options, const PlanOutputOptions3& output) {
  return to_plan(plan_dse(scene, options), output);
}

PlannerResult3 plan_local(const Scene3& scene, const Points3& reference, const PlannerOptions& options) {
  const CollisionWorld3 world(scene);
  return plan_local(scene, world, reference, options);
}

Plan3 to_plan(const PlannerResult3& r, const PlanOutputOptions3& out) {
  Plan3 p;
  p.status = r.status;
  p.message = r.message;
  p.units = r.units;
  p.robot = r.robot;
  p.path = r.path;
  const int links = r.robot.links;
  if (out.frames && r.path.rows() > links + 1) {
    try {
      p.frames = plan_frames(r.path, links, r.robot.link_length, out.frame_step, out.cable_lengths);
    } catch (const InvalidArgument&) {
      // A failed chain whose motion has no arm joints everywhere (it lifts the base): the plan
      // keeps its path and says why it failed; frames would be wrong.
      if (r.status == PlanStatus::reached) throw;
    }
  }
  fill_plan_stats(r, p.stats);
  return p;
}

}  // namespace hrmplan
