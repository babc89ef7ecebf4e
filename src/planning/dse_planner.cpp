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

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

namespace hrmplan {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
using V2 = Eigen::Vector2d;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double wrap(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

std::string fmt_point(const V2& p) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

std::string fmt(double v, int prec = 1) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

/// A clearance with its witnesses and the shape (index into PreparedScene: obstacles, then walls).
struct Hit {
  double distance = kInf;    ///< conservative clearance (<= 0: contact)
  V2 on_body = V2::Zero();   ///< witness on the swept body
  V2 on_shape = V2::Zero();  ///< witness on the obstacle / wall
  int shape = -1;            ///< shape index (-1: none)
};

/// Why a candidate failed.
enum class Reason { none, deflection, joint, collision, self, lookahead };

/// The result of checking one candidate.
struct Verdict {
  Reason reason = Reason::none;
  Hit hit;             ///< collision witness (when reason is collision or a look-ahead collision)
  bool has_witness = false;
  double value = 0;    ///< the offending deflection / joint angle / clearance
  // The step's figures for the objective (set when check_step() ran with metrics).
  double clearance = kInf;  ///< clearance of the corner (exact up to desired_clearance)
  double joint = 0;         ///< largest joint angle of the step
  double gain = 1;          ///< largest speed gain of the step
};

/// One level of the depth-first search: the tip node G_i and its candidate generator.
struct Level {
  int node = 0;            ///< index of G_i in the path
  double s_ref = 0;        ///< G_i's arc position on the reference (eq. 15 bookkeeping)
  bool init = false;
  // Prediction (eq. 15): G_{i+1} .. G_{i+4}.
  double theta0 = 0;       ///< direction of the predicted G_{i+1} from G_i
  double s_next = 0;       ///< reference arc given to the next node
  V2 far = V2::Zero();     ///< G_{i+4} (or the last predicted node) for eq. (16)
  bool has_far = false;
  // Candidate sequence: final (target), theta0, then one direction, then the other.
  int phase = 0;           ///< 0 final, 1 theta0, 2 first direction, 3 second direction, 4 second choices, 5 done
  int k = 0;               ///< rotation count within the phase
  int dir = 0;             ///< +1 / -1 (counter-clockwise / clockwise), 0 until decided
  std::vector<double> second;  ///< angles that passed their own checks but not the look-ahead
  size_t second_pos = 0;
  // Ranking (the objective): admissible candidates not taken yet, as (step penalty, angle,
  // is_final), best first when taken; `scan` counts the extra evaluations left for the ranking.
  std::vector<std::tuple<double, double, bool>> ranked;
  int scan = -1;  ///< -1: no admissible candidate yet at this level
  // Failure bookkeeping for messages.
  int n_deflection = 0, n_joint = 0, n_collision = 0, n_self = 0, n_lookahead = 0, n_evaluated = 0;
  std::map<int, int> hit_shapes;  ///< shape index -> times it blocked a candidate
};

struct Setup {
  Setup(const Scene& s, const PlannerOptions& o) : scene(s), opt(o), prepared(s) {}
  const Scene& scene;
  const PlannerOptions& opt;
  PreparedScene prepared;  ///< the scene for the envelope clearance queries (obstacles, then walls)
  double L = 0, hw = 0, limit = 0, alpha_max = 0, margin = 0, tol = 0, expanded = 0;
  double desired = 0;  ///< desired_clearance resolved (<= margin: no clearance preference)
  int links = 0;
  Clock::time_point t0;
  double deadline_ms = 0;  ///< time budget from t0
};

double planner_margin(const PlannerOptions& o, double L) { return o.clearance_margin < 0 ? 0.01 * L : o.clearance_margin; }
double planner_tolerance(const PlannerOptions& o, double L) { return o.sweep_tolerance < 0 ? 0.001 * L : o.sweep_tolerance; }
double planner_desired(const PlannerOptions& o, double L) { return o.desired_clearance < 0 ? 0.15 * L : o.desired_clearance; }

// ---------------------------------------------------------------------------------------------
// Checks of one step of the motion: the tip moves from node `from` (index i, arc s_i) to the
// appended node; the link family x in [s_i, s_end] and the joints and self-overlap of that step.

/// Converts an envelope query result to the planner's hit (shape indices: obstacles, then walls,
/// as in PreparedScene).
Hit to_hit(const Setup& su, const SceneClearance& c) {
  Hit h;
  h.distance = c.distance;
  h.on_body = c.on_body;
  h.on_shape = c.on_other;
  if (c.kind == SceneClearance::Kind::Obstacle) h.shape = c.index;
  if (c.kind == SceneClearance::Kind::Wall) h.shape = su.prepared.obstacle_count() + c.index;
  return h;
}

/// "obstacle 3 (circle)" / "wall 1 (arc)" for a shape index of to_hit().
std::string describe(const Setup& su, int shape) {
  const int n = su.prepared.obstacle_count();
  if (shape < 0) return "an obstacle";
  if (shape < n)
    return detail::concat("obstacle ", shape, std::holds_alternative<Circle>(su.scene.obstacles[size_t(shape)]) ? " (circle)" : " (polygon)");
  return detail::concat("wall ", shape - n, std::holds_alternative<Arc>(su.scene.walls[size_t(shape - n)]) ? " (arc)" : " (polyline)");
}

/// Exact clearance of the capsule [a, b] of radius `radius` (one link at an instant) to the
/// scene; values above `cutoff` need not be exact.
Hit segment_clearance(const Setup& su, const V2& a, const V2& b, double radius, double cutoff = kInf) {
  SweepRegion<double> seg(radius);
  seg.add_segment(a, b);
  ClearanceOptions<double> opt;
  opt.cutoff = cutoff;
  return to_hit(su, scene_clearance(seg, su.prepared, opt));
}

/// The dynamic-safety-envelope check of the corner at G_i (paper eqs. 9-14, Algorithm 1 line 7):
/// the ladder family of a link whose ends slide from (G_{i-1}, G_i) to (G_i, c). Every link of
/// the follow-the-leader motion sweeps exactly this family at that corner (all links have the
/// same length and nodes are one link apart), so one query per corner covers the whole body.
/// The query runs on the last two links (G_{i-2} .. c) while the tip moves from G_i to c: the
/// leading link sweeps the new corner, the second the corner at G_{i-1} again (already cleared).
/// A shorter final segment (c = the target) gives the partial family, which LinkSweep covers too.
Hit corner_clearance(const Setup& su, const FollowTheLeaderd& path, int i, double cutoff, double tol) {
  Points2 tail(4, 2);
  for (int k = 0; k < 3; ++k) tail.row(k) = path.node(i - 2 + k).transpose();
  tail.row(3) = path.node(i + 1).transpose();
  try {
    const FollowTheLeaderd motion(tail, 2, su.L, NodeSpacing::any, su.alpha_max);
    const LinkSweep sweep(motion, su.hw, tol);
    ClearanceOptions<double> opt;
    opt.cutoff = cutoff;  // values above the cutoff need not be exact: the decision is made
    return to_hit(su, scene_clearance(sweep.region(), su.prepared, opt));
  } catch (const InvalidArgument&) {
    Hit h;  // a corner the envelope cannot bound (it would jump): never safe
    h.distance = -kInf;
    return h;
  }
}

/// The deflection check of candidate c after the chain's last node (before it is appended: the
/// chain holds only deflections <= alpha_max).
Verdict check_deflection(const Setup& su, const FollowTheLeaderd& path, const V2& c) {
  Verdict v;
  const int i = path.nodes() - 1;
  const V2 Gi = path.node(i), Gp = path.node(i - 1);
  const double defl = std::abs(detail::relative_angle<double>(Gi - Gp, c - Gi));
  if (defl > su.alpha_max) {
    v.reason = Reason::deflection;
    v.value = defl;
  }
  return v;
}

/// The other checks of the step from node i to the appended node i + 1 (its deflection passed).
/// With `metrics` the verdict also carries the step's figures for the objective (the clearance
/// then exact up to desired_clearance, and the step's speed gain).
Verdict check_step(const Setup& su, const FollowTheLeaderd& path, int i, bool self_check, bool metrics = false) {
  Verdict v;
  const V2 Gi = path.node(i), c = path.node(i + 1);
  const double x0 = path.node_arc(i), x1 = path.node_arc(i + 1);
  const double cutoff = metrics ? std::max(su.margin, su.desired) : su.margin;
  // Collisions first: in clutter they are the common failure, and they give the witness. The
  // DSE method checks the corner's envelope; the expanded-obstacle baseline the node
  // configuration's centreline against the grown obstacles/walls.
  // The objective's figure comes from a coarser (still conservative) sweep, which is far cheaper
  // at the larger cutoff; only when it does not clear the margin does the fine query decide.
  const double coarse = std::max(su.tol, 0.005 * su.L);
  Hit h = su.opt.method == PlannerMethod::dse ? corner_clearance(su, path, i, cutoff, metrics ? coarse : su.tol)
                                              : segment_clearance(su, Gi, c, su.expanded, cutoff);
  if (metrics && su.opt.method == PlannerMethod::dse && h.distance <= su.margin && coarse > su.tol)
    h = corner_clearance(su, path, i, cutoff, su.tol);
  v.clearance = h.distance;
  if (metrics) {
    v.hit = h;  // the nearest shape: the ranking turns away from it
    v.has_witness = h.shape >= 0 && h.distance < cutoff;
  }
  if (h.distance <= su.margin) {
    v.reason = Reason::collision;
    v.hit = h;
    v.has_witness = h.shape >= 0;
    v.value = h.distance;
    return v;
  }
  // Joint angles along the step: 16 samples, refined only when the largest is near the limit
  // (a joint changes by far less than 0.25 rad between samples 1/15 of a link apart).
  const double jmax = detail::max_trailing_joint(path, x0, x1, 16, su.limit - 0.25);
  v.joint = jmax;
  if (jmax > su.limit - kMinJointMargin) {
    v.reason = Reason::joint;
    v.value = jmax;
    return v;
  }
  if (self_check && su.hw > 0) {
    // Certified between its 8 samples (a thin overlap between samples is not missed).
    const double d = detail::certified_self_clearance(path, x0, x1, su.hw, su.margin, 8);
    if (d == d && d <= su.margin) {
      v.reason = Reason::self;
      v.value = d;
      return v;
    }
  }
  if (metrics) v.gain = detail::max_speed_gain(path, x0, x1, 8);
  return v;
}

/// The objective's penalty of one admitted step (planning/dse_planner.hpp, "The objective"),
/// without the tip-travel term.
double step_penalty(const Setup& su, const Verdict& v) {
  double p = 0;
  if (su.desired > su.margin && v.clearance < su.desired) {
    const double f = std::min(1.0, (su.desired - v.clearance) / (su.desired - su.margin));
    p += 100 * f * f;
  }
  const double M = su.opt.joint_margin;
  if (M > 0 && su.limit - v.joint < M) {
    const double f = std::min(1.0, (M - (su.limit - v.joint)) / M);
    p += 10 * f * f;
  }
  if (v.gain > su.opt.max_speed_gain) {
    const double f = std::min(5.0, std::log10(v.gain / su.opt.max_speed_gain));  // inf -> 5
    p += f * f;
  }
  return p;
}

/// The tip-travel term of the objective.
double travel_penalty(const Setup& su, const FollowTheLeaderd& path) { return 0.01 * path.length() / su.L; }

// ---------------------------------------------------------------------------------------------
// The search

struct Search {
  Setup& su;
  const Points2& reference;
  PlannerResult& res;
  FollowTheLeaderd path;  ///< the growing node chain (start backbone + G_1 .. G_k) and its motion
  std::vector<Level> levels;
  int start_nodes = 0;
  double ref_length = 0;
  // Deepest failure, for the message.
  int deepest = -1;
  std::string deepest_msg;

  Search(Setup& s, const Points2& ref, PlannerResult& r)
      : su(s), reference(ref), res(r), path(s.scene.start_backbone, s.links, s.L, NodeSpacing::any, s.alpha_max) {}

  void predict(Level& lv) {
    const V2 Gi = path.node(lv.node);
    NodePrediction<double> pr;
    bool ok = false;
    if (reference.rows() >= 2) {
      try {
        pr = predict_nodes<double>(reference, Gi, su.scene.target, su.L, 4, lv.s_ref);
        ok = pr.nodes.rows() > 0;
      } catch (const InvalidArgument&) {
        ok = false;
      }
    }
    if (ok) {
      const V2 g1 = pr.nodes.row(0).transpose();
      lv.theta0 = std::atan2(g1.y() - Gi.y(), g1.x() - Gi.x());
      lv.s_next = pr.s(0);
      lv.far = pr.nodes.row(pr.nodes.rows() - 1).transpose();
      lv.has_far = (lv.far - Gi).norm() > 1e-9 * su.L;
    } else {
      // Off the reference (more than L from all of it ahead) or at its end: head for the
      // reference point two links ahead, or the target.
      V2 aim = su.scene.target;
      if (reference.rows() >= 2 && lv.s_ref + 2 * su.L < ref_length)
        aim = polyline_point_at<double>(reference, lv.s_ref + 2 * su.L);
      if ((aim - Gi).norm() < 1e-9 * su.L) aim = Gi + (Gi - path.node(lv.node - 1));
      lv.theta0 = std::atan2(aim.y() - Gi.y(), aim.x() - Gi.x());
      lv.s_next = lv.s_ref;
      lv.far = aim;
      lv.has_far = true;
    }
  }

  /// The look-ahead of the paper: the corner at c1 with c2 = c1 + L (G_{i+4} - c1)/|G_{i+4} - c1|
  /// (eq. 16). When that c2 fails, c2 is rotated about c1 (steps of 2 delta_theta, up to
  /// look_ahead_tries each way): the look-ahead asks whether the corner at c1 can be passed at all.
  Verdict look_ahead(const Level& lv) {
    Verdict v;
    const V2 c1 = path.node(path.nodes() - 1);
    if (!lv.has_far || (lv.far - c1).norm() < 1e-6 * su.L) return v;
    const V2 u = (lv.far - c1).normalized();
    const double th = std::atan2(u.y(), u.x());
    Verdict first;
    for (int k = 0; k <= 2 * su.opt.look_ahead_tries; ++k) {
      const int m = (k + 1) / 2, sign = k % 2 ? 1 : -1;
      const double t = th + sign * m * 2 * su.opt.delta_theta;
      const V2 c2 = c1 + su.L * V2(std::cos(t), std::sin(t));
      v = check_deflection(su, path, c2);
      if (v.reason == Reason::none) {
        path.push_node(c2);
        v = check_step(su, path, path.nodes() - 2, false);
        path.pop_node();
      }
      if (v.reason == Reason::none) return v;
      if (k == 0) first = v;
    }
    first.reason = Reason::lookahead;
    return first;
  }

  void count(Level& lv, const Verdict& v) {
    switch (v.reason) {
      case Reason::deflection: ++lv.n_deflection; break;
      case Reason::joint: ++lv.n_joint; break;
      case Reason::collision: ++lv.n_collision; break;
      case Reason::self: ++lv.n_self; break;
      case Reason::lookahead: ++lv.n_lookahead; break;
      case Reason::none: break;
    }
    if (v.reason == Reason::collision && v.has_witness) ++lv.hit_shapes[v.hit.shape];
  }

  /// Next candidate angle of a level, or false when the level is exhausted. `is_final` marks the
  /// target itself; `second` a second choice (own checks already passed).
  bool next_candidate(Level& lv, double& theta, bool& is_final, bool& second) {
    const V2 Gi = path.node(lv.node);
    const double th_in = [&] {
      const V2 d = Gi - path.node(lv.node - 1);
      return std::atan2(d.y(), d.x());
    }();
    is_final = false;
    second = false;
    while (true) {
      switch (lv.phase) {
        case 0: {
          lv.phase = 1;
          const double d = (su.scene.target - Gi).norm();
          if (d <= su.L && d > 1e-6 * su.L) {
            is_final = true;
            theta = std::atan2(su.scene.target.y() - Gi.y(), su.scene.target.x() - Gi.x());
            return true;
          }
          break;
        }
        case 1:
          lv.phase = 2;
          lv.k = 0;
          theta = lv.theta0;
          return true;
        case 2:
        case 3: {
          if (lv.dir == 0) lv.dir = 1;
          const int d = lv.phase == 2 ? lv.dir : -lv.dir;
          if (lv.k >= su.opt.tries) {
            lv.phase += 1;
            lv.k = 0;
            break;
          }
          ++lv.k;
          theta = lv.theta0 + d * lv.k * su.opt.delta_theta;
          if (std::abs(wrap(theta - th_in)) > su.alpha_max) {
            // Rotating further this way only deflects more.
            if (std::abs(wrap(theta - th_in)) > std::abs(wrap(lv.theta0 - th_in))) {
              lv.phase += 1;
              lv.k = 0;
            }
            break;
          }
          return true;
        }
        case 4:
          if (lv.second_pos < lv.second.size()) {
            theta = lv.second[lv.second_pos++];
            second = true;
            return true;
          }
          lv.phase = 5;
          break;
        default:
          return false;
      }
    }
  }

  void decide_direction(Level& lv, const Verdict& v, double theta) {
    if (lv.dir != 0) return;
    const V2 Gi = path.node(lv.node);
    const V2 u(std::cos(theta), std::sin(theta));
    if (v.has_witness) {
      const V2 w = v.hit.on_shape - Gi;
      const double cr = u.x() * w.y() - u.y() * w.x();
      lv.dir = cr > 0 ? -1 : 1;  // obstacle on the left: turn clockwise, away from it
    } else {
      const V2 din = Gi - path.node(lv.node - 1);
      const double turn = detail::relative_angle<double>(din, u);
      lv.dir = turn > 0 ? -1 : 1;  // toward straight ahead: less deflection
    }
  }

  std::string level_summary(const Level& lv) const {
    const V2 Gi = path.node(lv.node);
    std::string why;
    auto add = [&](int n, const std::string& what) {
      if (n > 0) why += detail::concat(why.empty() ? "" : ", ", n, " ", what);
    };
    std::string shapes;
    if (!lv.hit_shapes.empty()) {
      std::vector<std::pair<int, int>> v(lv.hit_shapes.begin(), lv.hit_shapes.end());
      std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.second > b.second; });
      for (size_t i = 0; i < v.size() && i < 3; ++i)
        shapes += detail::concat(i ? ", " : "", describe(su, v[i].first));
    }
    add(lv.n_collision, su.opt.method == PlannerMethod::dse ? "swept into obstacles/walls" : "came within the expanded size of obstacles/walls");
    if (!shapes.empty()) why += " (" + shapes + ")";
    add(lv.n_joint, "exceeded the joint limit along the motion");
    add(lv.n_self, "made non-neighbour links overlap");
    add(lv.n_lookahead, "failed the look-ahead corner");
    const int node_no = lv.node - start_nodes + 1;  // 0 = start tip
    const double prog = ref_length > 0 ? 100.0 * std::min(1.0, lv.s_ref / ref_length) : 0.0;
    return detail::concat("stuck at ", node_no == 0 ? std::string("the start tip") : detail::concat("node G_", node_no), " ",
                          fmt_point(Gi), ", ", fmt(prog, 0), "% along the reference, ", fmt((su.scene.target - Gi).norm()),
                          " from the target: of ", lv.n_evaluated, " candidate directions (rotations of ",
                          fmt(su.opt.delta_theta * 180 / kPi, 2), " deg, up to ", su.opt.tries, " each way, deflection <= ",
                          fmt(su.alpha_max * 180 / kPi, 1), " deg) ", why.empty() ? std::string("none was admissible") : why);
  }

  void fail(const std::string& why) {
    res.status = PlanStatus::failed;
    res.message = why;
  }

  bool out_of_time() const { return ms_since(su.t0) > su.deadline_ms; }

  void run() {
    start_nodes = path.nodes();
    ref_length = reference.rows() >= 2 ? polyline_length<double>(reference) : 0.0;
    // In double first: a reference of a huge workspace would overflow int (nodes beyond 1e8 are
    // unreachable within any iteration limit anyway).
    const int max_nodes = su.opt.max_nodes >= 0 ? su.opt.max_nodes : int(std::min(3 * ref_length / su.L, 1e8)) + 20;

    Level root;
    root.node = path.nodes() - 1;
    root.s_ref = reference.rows() >= 2 ? project_onto_polyline<double>(reference, path.node(root.node)).s : 0.0;
    levels.push_back(root);

    while (true) {
      Level& lv = levels.back();
      const V2 Gi = path.node(lv.node);
      if ((Gi - su.scene.target).norm() <= su.scene.tolerance) {
        res.status = PlanStatus::reached;
        return;
      }
      if (out_of_time()) {
        fail(detail::concat("time limit: ", fmt(su.opt.time_limit * 1000, 1), " ms used up after ", res.iterations,
                            " candidate evaluations; ", deepest >= 0 ? deepest_msg : level_summary(lv)));
        return;
      }
      if (res.iterations >= su.opt.max_iterations) {
        fail(detail::concat("iteration limit: ", su.opt.max_iterations, " candidate evaluations; ",
                            deepest >= 0 ? deepest_msg : level_summary(lv)));
        return;
      }
      if (!lv.init) {
        lv.init = true;
        if (int(levels.size()) - 1 >= max_nodes) {
          lv.phase = 5;  // node budget: this branch is too long; back off
        } else {
          predict(lv);
        }
      }
      double theta = 0;
      bool is_final = false, second = false;
      // Ranking: once the level's scan is over (or its sequence exhausted), its best admissible
      // candidate is taken; it passed every check with this same chain before.
      auto take_ranked = [&] {
        auto best = std::min_element(lv.ranked.begin(), lv.ranked.end(),
                                     [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
        theta = std::get<1>(*best);
        is_final = std::get<2>(*best);
        lv.ranked.erase(best);
        lv.scan = 0;
      };
      bool ranked_pick = false, got = true;
      if (!lv.ranked.empty() && lv.scan == 0) {
        take_ranked();
        ranked_pick = true;
      } else if (!next_candidate(lv, theta, is_final, second)) {
        got = false;
        if (!lv.ranked.empty()) {
          take_ranked();
          ranked_pick = true;
        }
      }
      if (ranked_pick) {
        const V2 c = is_final ? V2(su.scene.target) : V2(Gi + su.L * V2(std::cos(theta), std::sin(theta)));
        path.push_node(c);
        if (!is_final && std::abs(wrap(theta - lv.theta0)) > 1e-12) ++res.rotations;
        Level nx;
        nx.node = path.nodes() - 1;
        nx.s_ref = is_final ? ref_length : std::max(lv.s_next, lv.s_ref);
        levels.push_back(nx);
        continue;
      }
      if (!got) {
        // Exhausted: back off one node.
        const int depth = int(levels.size()) - 1;
        if (depth >= deepest) {
          deepest = depth;
          deepest_msg = level_summary(lv);
        }
        if (levels.size() == 1) {
          fail(deepest_msg.empty() ? level_summary(lv) : deepest_msg);
          return;
        }
        if (res.backtracks >= su.opt.max_backtracks) {
          fail(detail::concat("backtrack limit: ", su.opt.max_backtracks, " nodes removed again; ", deepest_msg));
          return;
        }
        levels.pop_back();
        path.pop_node();
        ++res.backtracks;
        continue;
      }
      const double len = is_final ? (su.scene.target - Gi).norm() : su.L;
      const V2 c = is_final ? V2(su.scene.target) : V2(Gi + len * V2(std::cos(theta), std::sin(theta)));
      ++res.iterations;
      ++lv.n_evaluated;
      // Second choices passed their own checks (the deflection too) before.
      Verdict v;
      if (!second) v = check_deflection(su, path, c);
      const bool pushed = v.reason == Reason::none;
      if (pushed) path.push_node(c);
      const bool rank = su.opt.rank_candidates > 0 && !second && lv.scan != 0;
      if (pushed && !second) v = check_step(su, path, lv.node, true, rank);
      bool accept = v.reason == Reason::none;
      if (accept && !is_final && !second && su.opt.look_ahead) {
        const Verdict la = look_ahead(lv);
        if (la.reason != Reason::none) {
          accept = false;
          lv.second.push_back(theta);
          v = la;
        }
      }
      if (lv.scan > 0) --lv.scan;  // an extra evaluation of the ranking
      if (!accept) {
        if (pushed) path.pop_node();
        count(lv, v);
        if (!is_final) decide_direction(lv, v, theta);
        continue;
      }
      if (rank) {
        // The first admissible candidate with a positive penalty opens the scan; while scanning,
        // every admissible one is ranked; a zero penalty ends the scan (nothing can beat it).
        const double pen = step_penalty(su, v);
        if (lv.scan < 0 && (pen == 0 || is_final)) {
          lv.scan = 0;
        } else {
          if (lv.scan < 0) {
            lv.scan = su.opt.rank_candidates;
            if (!is_final) decide_direction(lv, v, theta);  // scan away from the nearest shape
          }
          lv.ranked.emplace_back(pen, theta, is_final);
          if (pen == 0) lv.scan = 0;
          path.pop_node();
          continue;
        }
      }
      if (second) ++res.second_choices;
      if (!is_final && std::abs(wrap(theta - lv.theta0)) > 1e-12) ++res.rotations;
      Level nx;
      nx.node = path.nodes() - 1;
      nx.s_ref = is_final ? ref_length : std::max(lv.s_next, lv.s_ref);
      levels.push_back(nx);
    }
  }
};

/// Checks the start: backbone capsules and the corners of a bent start clear, its joints within
/// the limit, no self-overlap. Returns "" when fine.
std::string check_start(const Setup& su, const Points2& start) {
  const int n = int(start.rows());
  for (int k = 0; k + 1 < n; ++k) {
    const Hit h = segment_clearance(su, start.row(k).transpose(), start.row(k + 1).transpose(), su.hw);
    if (h.distance <= 0)
      return detail::concat("the start backbone's link ", k + 1, " touches ", describe(su, h.shape), " (clearance ",
                            fmt(h.distance, 3), ")");
  }
  for (int k = 1; k + 1 < n; ++k) {
    const double a = std::abs(detail::relative_angle<double>((start.row(k) - start.row(k - 1)).transpose(),
                                                             (start.row(k + 1) - start.row(k)).transpose()));
    if (a > su.limit)
      return detail::concat("the start backbone's joint ", k + 1, " bends ", a, " rad, above the joint limit ", su.limit);
    if (a > kPi / 2 + 1e-9)
      return detail::concat("the start backbone's joint ", k + 1, " bends ", a,
                            " rad, above 90 degrees (the follow-the-leader motion would jump)");
  }
  // As the tip moves on, every start corner is swept by the links: the leading ends of all links
  // together pass every arc x in [arc(node 1), arc(tip)]. A 2-link motion over the start
  // backbone has exactly that family (link 1 leads over [arc(1), arc(n-2)], link 2 over
  // [arc(2), arc(n-1)]), so its LinkSweep is the start corners' cover.
  const double threshold = 1e-9 * su.L;
  Hit h;
  try {
    const FollowTheLeaderd corners(start, 2, su.L, NodeSpacing::any, kPi / 2);
    const LinkSweep sweep(corners, su.hw, su.tol);
    ClearanceOptions<double> opt;
    opt.cutoff = threshold;
    h = to_hit(su, scene_clearance(sweep.region(), su.prepared, opt));
  } catch (const InvalidArgument& e) {
    return std::string("the start backbone's motion cannot be bounded by the safety envelopes: ") + e.what();
  }
  if (h.distance <= threshold)
    return detail::concat("the links of the bent start backbone would sweep into ", describe(su, h.shape), " near ",
                          fmt_point(h.on_shape), " as they follow the tip");
  const FollowTheLeaderd motion(start, su.links, su.L, NodeSpacing::any, su.alpha_max);
  const double sc = detail::self_clearance(motion, motion.end_arc(), su.hw);
  if (sc == sc && sc <= 0) return "non-neighbour links of the start backbone overlap";
  return "";
}

// ---------------------------------------------------------------------------------------------
// Post-optimisation of a reached chain (planning/dse_planner.hpp, "The objective")

/// The objective's figures of every step of a chain: per step i (tip from G_i to G_{i+1}, i in
/// [links, K-2]) the clearance, joint angle and speed gain of check_step().
struct ChainFigures {
  std::vector<Verdict> step;  ///< indexed by i - links
  double penalty(const Setup& su, int i) const { return step_penalty(su, step[size_t(i - su.links)]); }
  double total(const Setup& su, const FollowTheLeaderd& path) const {
    double j = travel_penalty(su, path);
    for (int i = su.links; i + 1 < path.nodes(); ++i) j += penalty(su, i);
    return j;
  }
};

/// Figures of every step of `path` (which passed the search's checks). False when a step breaks
/// a hard rule (then the chain is not post-optimised).
bool chain_figures(const Setup& su, const FollowTheLeaderd& path, ChainFigures& f) {
  f.step.clear();
  for (int i = su.links; i + 1 < path.nodes(); ++i) {
    f.step.push_back(check_step(su, path, i, true, true));
    if (f.step.back().reason != Reason::none) return false;
  }
  return true;
}

/// The steps a move of nodes (k, k+1) changes: the corners at k-1 .. k+3 (corner_clearance(i)
/// reads nodes i-2 .. i+1) and, for joints, self-overlap and speed gain, every step whose
/// backbone reaches back over the moved segments (links chords of up to L sqrt(2) of arc each).
void move_range(const Setup& su, int n, int k, int& c0, int& c1, int& e1) {
  c0 = std::max(su.links, k - 1);
  c1 = std::min(n - 2, k + 3);
  e1 = std::min(n - 2, k + 2 + int(std::ceil(1.5 * su.links)));
}

/// Re-checks the steps [c0, e1] of a moved chain (full checks on [c0, c1], the rest without the
/// unchanged corner query) into `out`; false when any breaks a hard rule.
bool recheck(const Setup& su, const FollowTheLeaderd& m, const ChainFigures& old, int c0, int c1, int e1,
             std::vector<Verdict>& out) {
  out.clear();
  for (int i = c0; i <= e1; ++i) {
    Verdict v;
    if (i <= c1) {
      v = check_step(su, m, i, true, true);
    } else {
      v = old.step[size_t(i - su.links)];
      const double x0 = m.node_arc(i), x1 = m.node_arc(i + 1);
      v.joint = detail::max_trailing_joint(m, x0, x1, 16, su.limit - 0.25);
      if (v.joint > su.limit - kMinJointMargin) v.reason = Reason::joint;
      if (v.reason == Reason::none && su.hw > 0) {
        const double d = detail::certified_self_clearance(m, x0, x1, su.hw, su.margin, 8);
        if (d == d && d <= su.margin) v.reason = Reason::self;
      }
      if (v.reason == Reason::none) v.gain = detail::max_speed_gain(m, x0, x1, 8);
    }
    if (v.reason != Reason::none) return false;
    out.push_back(v);
  }
  return true;
}

/// Moves node pairs of the reached chain to lower the objective (see the header). Every move
/// keeps the node spacing, G_{k-1} and G_{k+2}; it is kept only when every changed step passes
/// the hard checks and J drops. Returns the number of moves kept.
int optimise_chain(const Setup& su, FollowTheLeaderd& path, ChainFigures& fig, PlannerResult& res) {
  const int n = path.nodes();
  int budget = su.opt.optimize_moves, kept = 0;
  const int first = su.links + 1;  // G_1: the start backbone stays
  if (n - 3 < first || budget <= 0) return 0;
  double step = 8 * su.opt.delta_theta;
  const double min_step = 0.25 * su.opt.delta_theta;
  std::vector<Verdict> figs, best_figs;
  auto late = [&] { return ms_since(su.t0) > su.deadline_ms; };
  while (budget > 0 && step >= min_step) {
    bool improved = false;
    // Worst pairs first (by the penalty of the corners they move; ties by position), so that a
    // small budget goes to the bottlenecks.
    std::vector<std::pair<double, int>> order;
    for (int k = first; k + 2 <= n - 1; ++k) {
      double p = 0;
      for (int i = std::max(su.links, k - 1); i <= std::min(n - 2, k + 3); ++i) p += fig.penalty(su, i);
      if (p > 0) order.emplace_back(-p, k);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [neg_p, k] : order) {
      if (budget <= 0) break;
      (void)neg_p;
      int c0 = 0, c1 = 0, e1 = 0;
      move_range(su, n, k, c0, c1, e1);
      double old_pen = 0;
      for (int i = c0; i <= e1; ++i) old_pen += fig.penalty(su, i);
      if (old_pen <= 0) continue;  // nothing to gain around this pair
      if (late()) return kept;
      const Points2& P = path.path();
      const V2 a = P.row(k - 1).transpose(), gk = P.row(k).transpose(), gk1 = P.row(k + 1).transpose(),
               b = P.row(k + 2).transpose();
      const double r2 = (b - gk1).norm();
      double best = -1e-9 * old_pen;  // a move must lower J
      Points2 best_P;
      for (int t = 0; t < 2 && budget > 0; ++t) {
        const double phi = t == 0 ? step : -step;
        const V2 d = gk - a;
        const V2 nk = a + V2(std::cos(phi) * d.x() - std::sin(phi) * d.y(), std::sin(phi) * d.x() + std::cos(phi) * d.y());
        // G_{k+1}: on the circle of radius L about the new G_k and of radius r2 about G_{k+2},
        // the intersection nearer the old G_{k+1}.
        const V2 e = b - nk;
        const double D = e.norm();
        if (!(D > 1e-12 * su.L) || D > su.L + r2 || D < std::abs(su.L - r2)) continue;
        const double along = (su.L * su.L - r2 * r2 + D * D) / (2 * D);
        const double h = std::sqrt(std::max(0.0, su.L * su.L - along * along));
        const V2 u = e / D, w(-u.y(), u.x());
        const V2 p1 = nk + along * u + h * w, p2 = nk + along * u - h * w;
        const V2 nk1 = (p1 - gk1).squaredNorm() <= (p2 - gk1).squaredNorm() ? p1 : p2;
        Points2 Q = P;
        Q.row(k) = nk.transpose();
        Q.row(k + 1) = nk1.transpose();
        --budget;
        try {
          const FollowTheLeaderd m(Q, su.links, su.L, NodeSpacing::any, su.alpha_max);
          if (!recheck(su, m, fig, c0, c1, e1, figs)) continue;
        } catch (const InvalidArgument&) {
          continue;  // a deflection above alpha_max
        }
        double pen = 0;
        for (const Verdict& v : figs) pen += step_penalty(su, v);
        if (pen - old_pen < best) {
          best = pen - old_pen;
          best_P = Q;
          best_figs = figs;
        }
      }
      if (best_P.rows() > 0) {
        path = FollowTheLeaderd(best_P, su.links, su.L, NodeSpacing::any, su.alpha_max);
        for (int i = c0; i <= e1; ++i) fig.step[size_t(i - su.links)] = best_figs[size_t(i - c0)];
        ++kept;
        improved = true;
      }
    }
    if (!improved) step *= 0.5;
  }
  (void)res;
  return kept;
}

/// The quality figures of a chain (PlannerResult: joint_limit_margin, max_speed_gain and where).
void quality_figures(const Setup& su, const FollowTheLeaderd& path, PlannerResult& res) {
  double g = 1, at = path.start_arc();
  int point = su.links;
  for (int i = su.links; i + 1 < path.nodes(); ++i) {
    double x = 0;
    int j = 0;
    const double gi = detail::max_speed_gain(path, path.node_arc(i), path.node_arc(i + 1), 16, &x, &j);
    if (gi > g) {
      g = gi;
      at = x;
      point = j;
    }
  }
  res.max_speed_gain = g;
  res.max_speed_gain_s = at - path.start_arc();
  res.max_speed_gain_point = point;
  if (res.max_joint_angle == res.max_joint_angle) res.joint_limit_margin = su.limit - res.max_joint_angle;
}

/// The final safety net over the whole motion. Fills the result's clearance statistics; returns
/// "" when the motion is valid.
std::string verify_motion(const Setup& su, const FollowTheLeaderd& path, PlannerResult& res) {
  const Points2& pts = path.path();
  const std::string bad = FollowTheLeaderd::check_path(pts, su.links, su.L);
  if (!bad.empty()) return "the node chain breaks the plan format: " + bad;
  const int n = path.nodes();
  // Clearance of the whole sweep through the safety envelopes (conservative, to within the
  // tolerance): the same query as the per-corner checks, over the whole motion at once.
  Hit h;
  try {
    h = to_hit(su, chain_clearance(pts, su.scene.robot, su.prepared, su.tol));
  } catch (const InvalidArgument& e) {
    return std::string("the motion cannot be bounded by the safety envelopes: ") + e.what();
  }
  res.min_clearance = h.distance;
  // Joint angles: the interior joints of the family, refined per stretch, and the frames of the
  // motion as FollowTheLeader computes them (the first joint is relative to the base heading).
  // The verification belongs to the call's time budget too: a very long chain that cannot be
  // verified in time is not returned as reached ("time limit", with where it stopped).
  auto late = [&] { return ms_since(su.t0) > su.deadline_ms; };
  auto late_msg = [&](const std::string& where) {
    return detail::concat("time limit: ", fmt(su.opt.time_limit * 1000, 1), " ms used up during the final verification of the ",
                          n - (su.links + 1), "-node plan (", where, "); the node chain reached the target but is not verified");
  };
  if (late()) return late_msg("before the joint checks");
  double jmax = 0;
  for (int i = 2; i + 1 < n; ++i) {
    jmax = std::max(jmax, detail::max_trailing_joint(path, path.node_arc(i), path.node_arc(i + 1), 32));
    if ((i & 15) == 0 && late()) return late_msg(detail::concat("joint check at node index ", i, " of ", n));
  }
  const FollowTheLeaderd motion(pts, su.links, su.L);
  const double S = motion.length();
  const int samples = std::max(2, int(std::ceil(S / su.L * 64)));
  double self = kInf;
  for (int k = 0; k <= samples; ++k) {
    const double s = S * k / samples;
    if ((k & 255) == 255 && late()) return late_msg(detail::concat("motion sample at tip arc ", fmt(s), " of ", fmt(S)));
    const Eigen::VectorXd q = motion.joints(s);
    jmax = std::max(jmax, q.cwiseAbs().maxCoeff());
  }
  // Self clearance certified between samples (every L/32 of tip travel), node step by node step.
  if (su.hw > 0)
    for (int i = su.links; i + 1 < n; ++i) {
      if ((i & 15) == 0 && late()) return late_msg(detail::concat("self-clearance check at node index ", i, " of ", n));
      const double x0 = path.node_arc(i), x1 = path.node_arc(i + 1);
      const int steps = std::max(2, int(std::ceil((x1 - x0) / su.L * 32)));
      const double d = detail::certified_self_clearance(path, x0, x1, su.hw, 0.0, steps);
      if (d == d) self = std::min(self, d);
    }
  res.max_joint_angle = jmax;
  res.min_self_clearance = self;
  if (!(h.distance > 0))
    return detail::concat("the motion comes within ", fmt(h.distance, 3), " of ",
                          describe(su, h.shape), " near ", fmt_point(h.on_shape));
  if (jmax > su.limit + 1e-9) return detail::concat("a joint bends ", jmax, " rad along the motion, above the limit ", su.limit);
  if (!(self > 0)) return detail::concat("non-neighbour links come within ", fmt(self, 3), " of each other");
  return "";
}

Setup make_setup(const Scene& scene, const PlannerOptions& opt, Clock::time_point t0) {
  Setup su(scene, opt);
  su.L = scene.robot.link_length;
  su.hw = scene.robot.half_width;
  su.limit = scene.robot.joint_limit;
  su.links = scene.robot.links;
  su.alpha_max = std::min(su.limit, kPi / 2);
  su.margin = planner_margin(opt, su.L);
  su.tol = planner_tolerance(opt, su.L);
  su.expanded = max_expanded_size(scene.robot);
  su.desired = planner_desired(opt, su.L);
  su.t0 = t0;
  su.deadline_ms = opt.time_limit * 1000.0;
  return su;
}

void fill_common(PlannerResult& r, const Scene& scene, const PlannerOptions& opt) {
  r.method = opt.method;
  r.robot = scene.robot;
  r.units = scene.units;
  r.path = scene.start_backbone;
  r.expanded_size = max_expanded_size(scene.robot);
  r.min_clearance = std::numeric_limits<double>::quiet_NaN();
  r.min_self_clearance = std::numeric_limits<double>::quiet_NaN();
  r.max_joint_angle = std::numeric_limits<double>::quiet_NaN();
  r.joint_limit_margin = std::numeric_limits<double>::quiet_NaN();
  r.max_speed_gain = std::numeric_limits<double>::quiet_NaN();
  r.max_speed_gain_s = std::numeric_limits<double>::quiet_NaN();
  r.objective = r.objective_first = std::numeric_limits<double>::quiet_NaN();
  r.reference_tip_margin = std::numeric_limits<double>::quiet_NaN();
}

void local_impl(const Scene& scene, const Points2& reference, const PlannerOptions& opt, Clock::time_point t0,
                PlannerResult& res) {
  Setup su = make_setup(scene, opt, t0);
  const Clock::time_point tl = Clock::now();
  const std::string bad_start = check_start(su, scene.start_backbone);
  if (!bad_start.empty()) {
    res.status = PlanStatus::failed;
    res.message = "the start configuration is not valid: " + bad_start;
    res.local_time_ms = ms_since(tl);
    return;
  }
  Search search(su, reference, res);
  search.run();
  // The objective: the figures of the first chain reached, then the post-optimisation. The
  // first chain is kept: should the optimised one fail the final verification (a bug), the
  // first is verified and returned instead.
  FollowTheLeaderd first_chain = search.path;
  if (res.status == PlanStatus::reached) {
    ChainFigures fig;
    if (chain_figures(su, search.path, fig)) {
      res.objective_first = res.objective = fig.total(su, search.path);
      res.optimized_moves = optimise_chain(su, search.path, fig, res);
      res.objective = fig.total(su, search.path);
    }
  }
  res.path = search.path.path();
  res.tip_error = (search.path.node(search.path.nodes() - 1) - scene.target).norm();
  res.local_time_ms = ms_since(tl);
  if (res.status == PlanStatus::reached && opt.verify) {
    const Clock::time_point tv = Clock::now();
    std::string bad = verify_motion(su, search.path, res);
    if (!bad.empty() && res.optimized_moves > 0 && bad.rfind("time limit:", 0) != 0) {
      search.path = first_chain;
      res.path = first_chain.path();
      res.optimized_moves = 0;
      res.objective = res.objective_first;
      bad = verify_motion(su, search.path, res);
    }
    if (bad.empty()) quality_figures(su, search.path, res);
    res.verify_time_ms = ms_since(tv);
    if (!bad.empty()) {
      res.status = PlanStatus::failed;
      res.message = bad.rfind("time limit:", 0) == 0
                        ? bad
                        : "internal verification rejected the plan (a planner bug, please report): " + bad;
    }
  }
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
  if (o.rank_candidates < 0) raise<InvalidArgument>("rank_candidates: expected >= 0, got ", o.rank_candidates);
  if (o.optimize_moves < 0) raise<InvalidArgument>("optimize_moves: expected >= 0, got ", o.optimize_moves);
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
  const Clock::time_point t0 = started;
  validate_reference_scene(scene);
  validate_planner_options(options);
  PlannerResult res;
  fill_common(res, scene, options);

  // One budget: the reference planner gets what is left of it (reading and validating the
  // scene may have used some), or its explicit budget when that is smaller.
  const double left = options.time_limit - 1e-3 * ms_since(t0);
  if (!(left > 0)) {
    res.status = PlanStatus::failed;
    res.message = detail::concat("time limit: ", fmt(options.time_limit * 1000, 1),
                                 " ms used up before planning began (reading and checking the scene took ",
                                 fmt(ms_since(t0), 1), " ms)");
    res.planning_time_ms = ms_since(t0);
    return res;
  }
  // The reference path: obstacles at true size for the envelope method; for the baseline a tip
  // disc of the expanded size, i.e. every obstacle and wall grown by e.
  ReferenceOptions ro = options.reference;
  ro.seed = options.seed;
  ro.time_limit = ro.time_limit < 0 ? left : std::min(ro.time_limit, left);
  Scene ref_scene = scene;
  if (options.method == PlannerMethod::expanded) ref_scene.robot.half_width = max_expanded_size(scene.robot);
  const Clock::time_point tr = Clock::now();
  ReferenceResult ref = reference_for_scene(ref_scene, ro);
  // A reference margin that adapts: when no corridor admits the default tip disc, smaller tip
  // margins are tried (halving, down to the clearance margin: a disc of half_width +
  // clearance_margin is the narrowest a plan can pass), each with a grid fine enough to resolve
  // the margin. The margin used is reported (reference_tip_margin).
  const double L = scene.robot.link_length;
  double tip_margin = ro.tip_margin >= 0 ? ro.tip_margin : 0.02 * L;
  const double floor_margin = planner_margin(options, L);
  // The envelope method only: the expanded baseline stays the paper's (its grown obstacles
  // with the default margin), so that the comparison of Fig. 11 keeps its meaning.
  while (options.method == PlannerMethod::dse && !ref.found && ref.message.rfind("no corridor", 0) == 0 &&
         tip_margin > floor_margin) {
    tip_margin = std::max(floor_margin, 0.5 * tip_margin);
    ReferenceOptions r2 = ro;
    const double left = options.time_limit - ms_since(t0) / 1000;  // retries share the call's budget
    if (!(left > 0)) break;
    r2.time_limit = std::min(ro.time_limit, left);
    r2.tip_margin = tip_margin;
    if (r2.grid_resolution < 0) r2.grid_resolution = std::max(0.5 * tip_margin, 1e-3 * L);
    ReferenceResult again = reference_for_scene(ref_scene, r2);
    if (!again.found && tip_margin <= floor_margin && again.message.rfind("no corridor", 0) == 0) {
      // The grid resolves a corridor only to about a cell; at the narrowest disc PS-ABC, seeded
      // by the straight line when the grid finds nothing, gets the last word.
      r2.method = ReferenceMethod::psabc;
      r2.time_limit = std::min(ro.time_limit, options.time_limit - ms_since(t0) / 1000);
      ReferenceResult last = r2.time_limit > 0 ? reference_for_scene(ref_scene, r2) : ReferenceResult{};
      if (last.found) again = std::move(last);
    }
    if (again.found || again.message.rfind("no corridor", 0) == 0) ref = std::move(again);
    else break;  // another reason (e.g. the time limit): report the first failure
  }
  res.reference_tip_margin = ref.found ? ref.tip_radius - ref_scene.robot.half_width : tip_margin;
  res.reference_time_ms = ms_since(tr);
  if (!ref.found) {
    res.status = PlanStatus::failed;
    res.message = options.method == PlannerMethod::expanded
                      ? detail::concat("no reference path with the obstacles and walls grown by the expanded size ",
                                       fmt(res.expanded_size, 2), ": ", ref.message)
                      : detail::concat("no reference path: ", ref.message);
    res.planning_time_ms = ms_since(t0);
    return res;
  }
  res.reference = ref.waypoints;
  local_impl(scene, ref.waypoints, options, t0, res);
  res.planning_time_ms = ms_since(t0);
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
  auto nan_to_opt = [](double v) { return v == v ? std::optional<double>(v) : std::nullopt; };
  p.stats.planning_time_ms = r.planning_time_ms;
  if (std::isfinite(r.min_clearance)) p.stats.min_clearance = r.min_clearance;
  (void)nan_to_opt;
  p.stats.iterations = r.iterations;
  p.stats.extra["reference_time_ms"] = r.reference_time_ms;
  p.stats.extra["local_time_ms"] = r.local_time_ms;
  p.stats.extra["verify_time_ms"] = r.verify_time_ms;
  p.stats.extra["backtracks"] = r.backtracks;
  p.stats.extra["rotations"] = r.rotations;
  p.stats.extra["second_choices"] = r.second_choices;
  p.stats.extra["expanded_size"] = r.expanded_size;
  p.stats.extra["tip_error"] = r.tip_error;
  p.stats.extra["nodes"] = double(r.path.rows() - (links + 1));
  if (std::isfinite(r.max_joint_angle)) p.stats.extra["max_joint_angle"] = r.max_joint_angle;
  if (std::isfinite(r.min_self_clearance)) p.stats.extra["min_self_clearance"] = r.min_self_clearance;
  // Quality of the plan (planning/dse_planner.hpp, "The objective").
  if (std::isfinite(r.joint_limit_margin)) p.stats.extra["joint_limit_margin"] = r.joint_limit_margin;
  if (r.max_speed_gain == r.max_speed_gain) {
    p.stats.extra["max_speed_gain"] = std::isfinite(r.max_speed_gain) ? r.max_speed_gain : 1e300;
    p.stats.extra["max_speed_gain_s"] = r.max_speed_gain_s;
    p.stats.extra["max_speed_gain_point"] = r.max_speed_gain_point;
  }
  if (std::isfinite(r.objective)) p.stats.extra["objective"] = r.objective;
  if (std::isfinite(r.objective_first)) p.stats.extra["objective_first"] = r.objective_first;
  p.stats.extra["optimized_moves"] = r.optimized_moves;
  if (std::isfinite(r.reference_tip_margin)) p.stats.extra["reference_tip_margin"] = r.reference_tip_margin;
  return p;
}

Plan plan_scene(const Scene& scene, const PlannerOptions& options, const PlanOutputOptions& output) {
  return to_plan(plan_dse(scene, options), output);
}

}  // namespace hrmplan
