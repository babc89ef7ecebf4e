#pragma once
// The search of the DSE planner (planning/dse_planner.hpp, Algorithm 1 with ranking, look-ahead,
// backtracking, post-optimisation and the final safety net), written once for the plane and
// space. What differs between them lives in a Space class (src/planning/dse_planner.cpp: the
// plane, angles of candidate directions and the planar envelopes; dse_planner3.cpp: space, unit
// vectors rotated in a cone and MotionSweep3 covers). A Space provides:
//   types   V (point), Path (FollowTheLeader<double, D>), Points, Dir (a candidate direction),
//           Frame (how a level rotates its candidates), Result (PlannerResult or PlannerResult3);
//   values  the SpaceValues below (robot, options and resolved tolerances), `target`, `tolerance`;
//   checks  step_clearance(path, i, cutoff, tol) -> Hit<V> (the envelope of the step, or the
//           expanded baseline's centreline), step_joint(path, x0, x1) (largest joint angle),
//           step_rule(path, i) (a Space's own hard rule, e.g. the base plane; Reason::none when
//           it holds), check_start(points), verify_motion(path, result), describe(shape),
//           point_text(p);
//   candidates  dir_of(vector), along(from, dir, length), deflection(path, node, dir),
//           rotation_directions(level, path), set_frame(level, path, witness or null, tried dir),
//           rotated(level, j, k), is_rotation(level, dir), look_dir(path, dir, k), rotation_text();
//   moves   move_count(), moved_pair(a, gk, gk1, b, move, step, nk, nk1) for the post-optimisation;
//           for its run moves turn_point(a, gk, gk1, move, step, p, out) (the pair move's turn of
//           any point), reclose(prev, old, b, out) (the node at L from prev and |b - old| from b,
//           nearest old), slide_count() and slide_dir(unit run direction, t, out).

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/plan.hpp"
#include "hrmplan/planning/reference_path.hpp"
#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/detail/stretch_cover.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace hrmplan::detail::dse {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;

/// Whether the search takes its exact shortcuts (detail::set_search_shortcuts(), a test hook; on
/// by default) and the count of moves they dropped (dse_planner.cpp).
bool search_shortcuts();
void count_search_shortcut();

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double wrap(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

/// "(x, y)" or "(x, y, z)" with one decimal.
template <class V>
std::string fmt_point(const V& p) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << "(";
  for (int k = 0; k < int(p.size()); ++k) os << (k ? ", " : "") << p(k);
  os << ")";
  return os.str();
}

inline std::string fmt(double v, int prec = 1) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

/// A clearance with its witnesses and the shape (an index the Space can describe).
template <class V>
struct Hit {
  double distance = kInf;    ///< conservative clearance (<= 0: contact)
  V on_body = V::Zero();     ///< witness on the swept body
  V on_shape = V::Zero();    ///< witness on the obstacle / wall
  int shape = -1;            ///< shape index (-1: none)
};

/// Why a candidate failed.
enum class Reason { none, deflection, joint, collision, self, lookahead, rule };

/// The result of checking one candidate.
template <class V>
struct Verdict {
  Reason reason = Reason::none;
  Hit<V> hit;          ///< collision witness (when reason is collision or a look-ahead collision)
  bool has_witness = false;
  double value = 0;    ///< the offending deflection / joint angle / clearance
  std::string rule;    ///< what a Reason::rule failure broke
  // The step's figures for the objective (set when check_step() ran with metrics).
  double clearance = kInf;  ///< clearance of the corner (exact up to desired_clearance)
  double joint = 0;         ///< largest joint angle of the step (or a bound of it below quiet_joint())
  double gain = 1;          ///< largest speed gain of the step (or a bound of it below max_speed_gain)
};

/// One level of the depth-first search: the tip node G_i and its candidate generator.
template <class Sp>
struct Level {
  using V = typename Sp::V;
  using Dir = typename Sp::Dir;
  int node = 0;            ///< index of G_i in the path
  double s_ref = 0;        ///< G_i's arc position on the reference (eq. 15 bookkeeping)
  bool init = false;
  // Prediction (eq. 15): G_{i+1} .. G_{i+4}.
  Dir u0{};                ///< direction of the predicted G_{i+1} from G_i
  double s_next = 0;       ///< reference arc given to the next node
  V far = V::Zero();       ///< G_{i+4} (or the last predicted node) for eq. (16)
  bool has_far = false;
  // Candidate sequence: final (target), u0, then the rotation directions one after the other
  // (phases 2 .. 1 + rotation_directions), then the second choices, then done.
  int phase = 0;
  int k = 0;               ///< rotation count within the phase
  bool frame_set = false;  ///< the rotation frame is decided (by the first failure's witness)
  typename Sp::Frame frame{};
  std::vector<Dir> second;  ///< directions that passed their own checks but not the look-ahead
  size_t second_pos = 0;
  // Ranking (the objective): admissible candidates not taken yet, as (step penalty, direction,
  // is_final), best first when taken; `scan` counts the extra evaluations left for the ranking.
  std::vector<std::tuple<double, Dir, bool>> ranked;
  int scan = -1;  ///< -1: no admissible candidate yet at this level
  // Failure bookkeeping for messages.
  int n_deflection = 0, n_joint = 0, n_collision = 0, n_self = 0, n_lookahead = 0, n_rule = 0, n_evaluated = 0;
  std::map<int, int> hit_shapes;  ///< shape index -> times it blocked a candidate
  std::map<std::string, int> rules;  ///< Space rule -> times it blocked a candidate
};

/// The values every Space resolves from the robot and the options.
struct SpaceValues {
  const PlannerOptions& opt;
  double L = 0, hw = 0, limit = 0, alpha_max = 0, margin = 0, tol = 0, expanded = 0;
  double desired = 0;  ///< desired_clearance resolved (<= margin: no clearance preference)
  int links = 0;
  Clock::time_point t0;
  double deadline_ms = 0;  ///< time budget from t0
  // The objective's search and post-optimisation budgets resolved (planning/dse_planner.hpp:
  // < 0 is automatic, per dimension).
  int rank_candidates = 0, optimize_moves = 0, optimize_run = 0;
  bool shortcuts = true;  ///< the exact shortcuts of recheck() and the look-ahead (a test switch)
  SpaceValues(const PlanarRobot& robot, const PlannerOptions& o, Clock::time_point start, double max_deflection,
              int dimension)
      : opt(o) {
    const bool plane = dimension == 2;
    rank_candidates = o.rank_candidates >= 0 ? o.rank_candidates : plane ? 16 : 8;
    optimize_moves = o.optimize_moves >= 0 ? o.optimize_moves : plane ? 5000 : 200;
    optimize_run = o.optimize_run >= 0 ? o.optimize_run : plane ? 3 : 0;
    L = robot.link_length;
    hw = robot.half_width;
    limit = robot.joint_limit;
    links = robot.links;
    alpha_max = max_deflection;
    margin = o.clearance_margin < 0 ? 0.01 * L : o.clearance_margin;
    tol = o.sweep_tolerance < 0 ? 0.001 * L : o.sweep_tolerance;
    expanded = max_expanded_size(robot);
    desired = o.desired_clearance < 0 ? 0.15 * L : o.desired_clearance;
    shortcuts = search_shortcuts();
    t0 = start;
    deadline_ms = o.time_limit * 1000.0;
  }
  bool late() const { return ms_since(t0) > deadline_ms; }
  /// A step's joint figure at or below this changes no decision: the hard check is against
  /// limit - kMinJointMargin, the objective's penalty starts at limit - joint_margin (1e-9 rad
  /// below both for the rounding of the exact scan).
  double quiet_joint() const { return limit - std::max(opt.joint_margin, kMinJointMargin) - 1e-9; }
};

/// The step's self clearance for the hard check against the margin: the cheap lower bound when
/// it already clears the margin (the check passes either way), else certified_self_clearance()
/// with 8 samples.
template <class Path>
double step_self_clearance(const SpaceValues& su, const Path& path, double x0, double x1) {
  const double bound = self_clearance_bound(path, x0, x1, su.hw);
  if (bound > su.margin + 1e-9 * su.L) return bound;
  return certified_self_clearance(path, x0, x1, su.hw, su.margin, 8);
}

/// The step's speed gain for the objective: the cheap upper bound when it shows one below
/// max_speed_gain (then no penalty either way; 1e-9 relative for the rounding of the exact
/// figure), else max_speed_gain() with 8 samples.
template <class Path>
double step_speed_gain(const SpaceValues& su, const Path& path, double x0, double x1) {
  const double bound = speed_gain_bound(path, x0, x1, su.opt.max_speed_gain / (1 + 1e-9));
  if (bound < kInf) return bound;
  return max_speed_gain(path, x0, x1, 8);
}

// ---------------------------------------------------------------------------------------------
// Checks of one step of the motion: the tip moves from node i to node i + 1; the link family
// x in [s_i, s_{i+1}] and the joints and self-overlap of that step.

/// The deflection check of candidate c after the chain's last node (before it is appended: the
/// chain holds only deflections <= alpha_max).
template <class Sp>
Verdict<typename Sp::V> check_deflection(const Sp& su, const typename Sp::Path& path, const typename Sp::V& c) {
  Verdict<typename Sp::V> v;
  const int i = path.nodes() - 1;
  const double defl = su.deflection(path, i, su.dir_of(c - path.node(i)));
  if (defl > su.alpha_max) {
    v.reason = Reason::deflection;
    v.value = defl;
  }
  return v;
}

/// The first part of check_step(): the Space's rule and the step's clearance (the corner query),
/// into `v` (its reason set when either fails). True when both pass.
template <class Sp>
bool check_step_clearance(const Sp& su, const typename Sp::Path& path, int i, bool metrics, bool witness,
                          Verdict<typename Sp::V>& v) {
  // A Space's own rule first (cheap; the base plane in space).
  std::string rule = su.step_rule(path, i);
  if (!rule.empty()) {
    v.reason = Reason::rule;
    v.rule = std::move(rule);
    return false;
  }
  const double cutoff = metrics ? std::max(su.margin, su.desired) : su.margin;
  // Collisions next: in clutter they are the common failure, and they give the witness. The
  // DSE method checks the corner's envelope; the expanded-obstacle baseline the node
  // configuration's centreline against the grown obstacles/walls.
  // The objective's figure comes from a coarser (still conservative) sweep, which is far cheaper
  // at the larger cutoff; only when it does not clear the margin does the fine query decide.
  const bool dse = su.opt.method == PlannerMethod::dse;
  const double coarse = std::max(su.tol, 0.005 * su.L);
  Hit<typename Sp::V> h = su.step_clearance(path, i, cutoff, metrics && dse ? coarse : su.tol, witness);
  if (metrics && dse && h.distance <= su.margin && coarse > su.tol) h = su.step_clearance(path, i, cutoff, su.tol, witness);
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
    return false;
  }
  return true;
}

/// The second part of check_step() (its clearance passed): the joints, self clearance and, with
/// `metrics`, the speed gain of the step, into `v`.
template <class Sp>
void check_step_bounds(const Sp& su, const typename Sp::Path& path, int i, bool self_check, bool metrics,
                       Verdict<typename Sp::V>& v) {
  const double x0 = path.node_arc(i), x1 = path.node_arc(i + 1);
  // The joint, self-clearance and speed-gain bounds of the step place their backbones once.
  const BackboneSampleScope<Sp::Path::dimension> samples(path);
  const double jmax = su.step_joint(path, x0, x1);
  v.joint = jmax;
  if (jmax > su.limit - kMinJointMargin) {
    v.reason = Reason::joint;
    v.value = jmax;
    return;
  }
  if (self_check && su.hw > 0) {
    // Certified between its 8 samples (a thin overlap between samples is not missed).
    const double d = step_self_clearance(su, path, x0, x1);
    if (d == d && d <= su.margin) {
      v.reason = Reason::self;
      v.value = d;
      return;
    }
  }
  if (metrics) v.gain = step_speed_gain(su, path, x0, x1);
}

/// The other checks of the step from node i to the appended node i + 1 (its deflection passed).
/// With `metrics` the verdict also carries the step's figures for the objective (the clearance
/// then exact up to desired_clearance, and the step's speed gain). Without `witness` the caller
/// reads only whether the step passes and its figures when it does (a contact's witness, which
/// orients the next turn, is not needed: the clearance query may skip it).
template <class Sp>
Verdict<typename Sp::V> check_step(const Sp& su, const typename Sp::Path& path, int i, bool self_check,
                                   bool metrics = false, bool witness = true) {
  Verdict<typename Sp::V> v;
  if (check_step_clearance(su, path, i, metrics, witness, v)) check_step_bounds(su, path, i, self_check, metrics, v);
  return v;
}

/// The clearance term of step_penalty() alone: the same bits as step_penalty()'s first term, and
/// never above step_penalty() (its other terms are >= 0).
template <class V>
double clearance_penalty(const SpaceValues& su, const Verdict<V>& v) {
  double p = 0;
  if (su.desired > su.margin && v.clearance < su.desired) {
    const double f = std::min(1.0, (su.desired - v.clearance) / (su.desired - su.margin));
    p += 100 * f * f;
  }
  return p;
}

/// The objective's penalty of one admitted step (planning/dse_planner.hpp, "The objective"),
/// without the tip-travel term.
template <class V>
double step_penalty(const SpaceValues& su, const Verdict<V>& v) {
  double p = clearance_penalty(su, v);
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
template <class Path>
double travel_penalty(const SpaceValues& su, const Path& path) {
  return 0.01 * path.length() / su.L;
}

// ---------------------------------------------------------------------------------------------
// The search

template <class Sp>
struct Search {
  using V = typename Sp::V;
  using Dir = typename Sp::Dir;
  using Path = typename Sp::Path;
  using Points = typename Sp::Points;
  using Lv = Level<Sp>;
  using Vd = Verdict<V>;
  static constexpr int D = int(V::RowsAtCompileTime);

  const Sp& su;
  const Points& reference;
  typename Sp::Result& res;
  Path path;  ///< the growing node chain (start backbone + G_1 .. G_k) and its motion
  std::vector<Lv> levels;
  int start_nodes = 0;
  double ref_length = 0;
  int look_pass = 0;  ///< the look-ahead try that passed last (its order only)
  // Deepest failure, for the message.
  int deepest = -1;
  std::string deepest_msg;

  Search(const Sp& s, const Points& ref, typename Sp::Result& r, const Points& start)
      : su(s), reference(ref), res(r), path(start, s.links, s.L, NodeSpacing::any, s.alpha_max) {}

  void predict(Lv& lv) {
    const V Gi = path.node(lv.node);
    NodePrediction<double, D> pr;
    bool ok = false;
    if (reference.rows() >= 2) {
      try {
        pr = predict_nodes<double, D>(reference, Gi, su.target, su.L, 4, lv.s_ref);
        ok = pr.nodes.rows() > 0;
      } catch (const InvalidArgument&) {
        ok = false;
      }
    }
    if (ok) {
      const V g1 = pr.nodes.row(0).transpose();
      lv.u0 = su.dir_of(g1 - Gi);
      lv.s_next = pr.s(0);
      lv.far = pr.nodes.row(pr.nodes.rows() - 1).transpose();
      lv.has_far = (lv.far - Gi).norm() > 1e-9 * su.L;
    } else {
      // Off the reference (more than L from all of it ahead) or at its end: head for the
      // reference point two links ahead, or the target.
      V aim = su.target;
      if (reference.rows() >= 2 && lv.s_ref + 2 * su.L < ref_length)
        aim = polyline_point_at<double, D>(reference, lv.s_ref + 2 * su.L);
      if ((aim - Gi).norm() < 1e-9 * su.L) aim = Gi + (Gi - path.node(lv.node - 1));
      lv.u0 = su.dir_of(aim - Gi);
      lv.s_next = lv.s_ref;
      lv.far = aim;
      lv.has_far = true;
    }
  }

  /// The look-ahead of the paper: the corner at c1 with c2 = c1 + L (G_{i+4} - c1)/|G_{i+4} - c1|
  /// (eq. 16). When that c2 fails, c2 is rotated about c1 (steps of 2 delta_theta, up to
  /// look_ahead_tries each way): the look-ahead asks whether the corner at c1 can be passed at all.
  Vd look_ahead(const Lv& lv) {
    Vd v;
    const V c1 = path.node(path.nodes() - 1);
    if (!lv.has_far || (lv.far - c1).norm() < 1e-6 * su.L) return v;
    const Dir u = su.dir_of(lv.far - c1);
    Vd first;
    // Whether some try passes does not depend on the order of the tries, and only the first
    // try's failure is read: after it, the try that passed last time goes first (neighbouring
    // corners of a corridor need similar turns).
    const int tries = 2 * su.opt.look_ahead_tries;
    const int again = su.shortcuts && look_pass > 0 && look_pass <= tries ? look_pass : 0;
    for (int n = 0; n <= tries; ++n) {
      const int k = n == 0 ? 0 : again == 0 ? n : n == 1 ? again : n <= again ? n - 1 : n;
      const V c2 = su.along(c1, su.look_dir(path, u, k), su.L);
      v = check_deflection(su, path, c2);
      if (v.reason == Reason::none) {
        path.push_node(c2);
        // Only the first try's failure is reported (its witness may orient the level's turns).
        v = check_step(su, path, path.nodes() - 2, false, false, k == 0);
        path.pop_node();
      }
      if (v.reason == Reason::none) {
        if (k > 0) look_pass = k;
        return v;
      }
      if (k == 0) first = v;
    }
    first.reason = Reason::lookahead;
    return first;
  }

  void count(Lv& lv, const Vd& v) {
    switch (v.reason) {
      case Reason::deflection: ++lv.n_deflection; break;
      case Reason::joint: ++lv.n_joint; break;
      case Reason::collision: ++lv.n_collision; break;
      case Reason::self: ++lv.n_self; break;
      case Reason::lookahead: ++lv.n_lookahead; break;
      case Reason::rule: ++lv.n_rule; ++lv.rules[v.rule]; break;
      case Reason::none: break;
    }
    if (v.reason == Reason::collision && v.has_witness) ++lv.hit_shapes[v.hit.shape];
  }

  /// Next candidate direction of a level, or false when the level is exhausted. `is_final` marks
  /// the target itself; `second` a second choice (own checks already passed).
  bool next_candidate(Lv& lv, Dir& u, bool& is_final, bool& second) {
    const V Gi = path.node(lv.node);
    is_final = false;
    second = false;
    const int rot_end = 2 + su.rotation_directions(lv, path);  // first phase after the rotations
    while (true) {
      if (lv.phase == 0) {
        lv.phase = 1;
        const double d = (su.target - Gi).norm();
        if (d <= su.L && d > 1e-6 * su.L) {
          is_final = true;
          u = su.dir_of(su.target - Gi);
          return true;
        }
      } else if (lv.phase == 1) {
        lv.phase = 2;
        lv.k = 0;
        u = lv.u0;
        return true;
      } else if (lv.phase < rot_end) {
        if (!lv.frame_set) {
          su.set_frame(lv, path, nullptr, lv.u0);
          lv.frame_set = true;
        }
        if (lv.k >= su.opt.tries) {
          lv.phase += 1;
          lv.k = 0;
          continue;
        }
        ++lv.k;
        u = su.rotated(lv, lv.phase - 2, lv.k);
        const double defl = su.deflection(path, lv.node, u);
        if (defl > su.alpha_max) {
          // Rotating further this way only deflects more.
          if (defl > su.deflection(path, lv.node, lv.u0)) {
            lv.phase += 1;
            lv.k = 0;
          }
          continue;
        }
        return true;
      } else if (lv.phase == rot_end) {
        if (lv.second_pos < lv.second.size()) {
          u = lv.second[lv.second_pos++];
          second = true;
          return true;
        }
        lv.phase = rot_end + 1;
      } else {
        return false;
      }
    }
  }

  void decide_direction(Lv& lv, const Vd& v, const Dir& u) {
    if (lv.frame_set) return;
    su.set_frame(lv, path, &v, u);
    lv.frame_set = true;
  }

  std::string level_summary(const Lv& lv) const {
    const V Gi = path.node(lv.node);
    std::string why;
    auto add = [&](int n, const std::string& what) {
      if (n > 0) why += detail::concat(why.empty() ? "" : ", ", n, " ", what);
    };
    std::string shapes;
    if (!lv.hit_shapes.empty()) {
      std::vector<std::pair<int, int>> v(lv.hit_shapes.begin(), lv.hit_shapes.end());
      std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.second > b.second; });
      for (size_t i = 0; i < v.size() && i < 3; ++i) shapes += detail::concat(i ? ", " : "", su.describe(v[i].first));
    }
    add(lv.n_collision, su.opt.method == PlannerMethod::dse ? "swept into obstacles/walls"
                                                           : "came within the expanded size of obstacles/walls");
    if (!shapes.empty()) why += " (" + shapes + ")";
    add(lv.n_joint, "exceeded the joint limit along the motion");
    add(lv.n_self, "made non-neighbour links overlap");
    add(lv.n_lookahead, "failed the look-ahead corner");
    if (lv.n_rule > 0) {
      const auto most = std::max_element(lv.rules.begin(), lv.rules.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      add(lv.n_rule, most->first);
    }
    const int node_no = lv.node - start_nodes + 1;  // 0 = start tip
    const double prog = ref_length > 0 ? 100.0 * std::min(1.0, lv.s_ref / ref_length) : 0.0;
    return detail::concat("stuck at ", node_no == 0 ? std::string("the start tip") : detail::concat("node G_", node_no), " ",
                          fmt_point(Gi), ", ", fmt(prog, 0), "% along the reference, ", fmt((su.target - Gi).norm()),
                          " from the target: of ", lv.n_evaluated, " candidate directions (", su.rotation_text(),
                          ", deflection <= ", fmt(su.alpha_max * 180 / kPi, 1), " deg) ",
                          why.empty() ? std::string("none was admissible") : why);
  }

  void fail(const std::string& why) {
    res.status = PlanStatus::failed;
    res.message = why;
  }

  void push_level(const Lv& lv, bool is_final) {
    Lv nx;
    nx.node = path.nodes() - 1;
    nx.s_ref = is_final ? ref_length : std::max(lv.s_next, lv.s_ref);
    levels.push_back(std::move(nx));
  }

  void run() {
    start_nodes = path.nodes();
    ref_length = reference.rows() >= 2 ? polyline_length<double, D>(reference) : 0.0;
    // In double first: a reference of a huge workspace would overflow int (nodes beyond 1e8 are
    // unreachable within any iteration limit anyway).
    const int max_nodes = su.opt.max_nodes >= 0 ? su.opt.max_nodes : int(std::min(3 * ref_length / su.L, 1e8)) + 20;

    Lv root;
    root.node = path.nodes() - 1;
    root.s_ref = reference.rows() >= 2 ? project_onto_polyline<double, D>(reference, path.node(root.node)).s : 0.0;
    levels.push_back(root);

    while (true) {
      Lv& lv = levels.back();
      const V Gi = path.node(lv.node);
      if ((Gi - su.target).norm() <= su.tolerance) {
        res.status = PlanStatus::reached;
        return;
      }
      if (su.late()) {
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
          lv.phase = 1 << 20;  // node budget: this branch is too long; back off
        } else {
          predict(lv);
        }
      }
      Dir u{};
      bool is_final = false, second = false;
      // Ranking: once the level's scan is over (or its sequence exhausted), its best admissible
      // candidate is taken; it passed every check with this same chain before.
      auto take_ranked = [&] {
        auto best = std::min_element(lv.ranked.begin(), lv.ranked.end(),
                                     [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
        u = std::get<1>(*best);
        is_final = std::get<2>(*best);
        lv.ranked.erase(best);
        lv.scan = 0;
      };
      bool ranked_pick = false, got = true;
      if (!lv.ranked.empty() && lv.scan == 0) {
        take_ranked();
        ranked_pick = true;
      } else if (!next_candidate(lv, u, is_final, second)) {
        got = false;
        if (!lv.ranked.empty()) {
          take_ranked();
          ranked_pick = true;
        }
      }
      if (ranked_pick) {
        path.push_node(is_final ? V(su.target) : su.along(Gi, u, su.L));
        if (!is_final && su.is_rotation(lv, u)) ++res.rotations;
        push_level(lv, is_final);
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
      const V c = is_final ? V(su.target) : su.along(Gi, u, su.L);
      ++res.iterations;
      ++lv.n_evaluated;
      // Second choices passed their own checks (the deflection too) before.
      Vd v;
      if (!second) v = check_deflection(su, path, c);
      const bool pushed = v.reason == Reason::none;
      if (pushed) path.push_node(c);
      const bool rank = su.rank_candidates > 0 && !second && lv.scan != 0;
      if (pushed && !second) v = check_step(su, path, lv.node, true, rank);
      bool accept = v.reason == Reason::none;
      if (accept && !is_final && !second && su.opt.look_ahead) {
        const Vd la = look_ahead(lv);
        if (la.reason != Reason::none) {
          accept = false;
          lv.second.push_back(u);
          v = la;
        }
      }
      if (lv.scan > 0) --lv.scan;  // an extra evaluation of the ranking
      if (!accept) {
        if (pushed) path.pop_node();
        count(lv, v);
        if (!is_final) decide_direction(lv, v, u);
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
            lv.scan = su.rank_candidates;
            if (!is_final) decide_direction(lv, v, u);  // scan away from the nearest shape
          }
          lv.ranked.emplace_back(pen, u, is_final);
          if (pen == 0) lv.scan = 0;
          path.pop_node();
          continue;
        }
      }
      if (second) ++res.second_choices;
      if (!is_final && su.is_rotation(lv, u)) ++res.rotations;
      push_level(lv, is_final);
    }
  }
};

// ---------------------------------------------------------------------------------------------
// Post-optimisation of a reached chain (planning/dse_planner.hpp, "The objective")

/// The objective's figures of every step of a chain: per step i (tip from G_i to G_{i+1}, i in
/// [links, K-2]) the clearance, joint angle and speed gain of check_step().
template <class V>
struct ChainFigures {
  std::vector<Verdict<V>> step;  ///< indexed by i - links
  double penalty(const SpaceValues& su, int i) const { return step_penalty(su, step[size_t(i - su.links)]); }
  template <class Path>
  double total(const SpaceValues& su, const Path& path) const {
    double j = travel_penalty(su, path);
    for (int i = su.links; i + 1 < path.nodes(); ++i) j += penalty(su, i);
    return j;
  }
};

/// Figures of every step of `path` (which passed the search's checks). False when a step breaks
/// a hard rule (then the chain is not post-optimised).
template <class Sp>
bool chain_figures(const Sp& su, const typename Sp::Path& path, ChainFigures<typename Sp::V>& f) {
  f.step.clear();
  for (int i = su.links; i + 1 < path.nodes(); ++i) {
    f.step.push_back(check_step(su, path, i, true, true, false));  // a failure only stops it
    if (f.step.back().reason != Reason::none) return false;
  }
  return true;
}

/// The steps a move of the nodes lo .. hi changes: the corners at lo-1 .. hi+2 (a step's
/// clearance query reads nodes i-2 .. i+1) and, for joints, self-overlap, speed gain and the
/// Space's rule, every step whose backbone reaches back over the moved segments (links chords of
/// up to L sqrt(2) of arc each).
inline void move_range(const SpaceValues& su, int n, int lo, int hi, int& c0, int& c1, int& e1) {
  c0 = std::max(su.links, lo - 1);
  c1 = std::min(n - 2, hi + 2);
  e1 = std::min(n - 2, hi + 1 + int(std::ceil(1.5 * su.links)));
}

/// A bend of the run G_k .. G_{k+m} (m >= 2) of the chain P (rows = nodes) into Q: segment
/// k + j (G_{k+j-1} G_{k+j}, j < m) turned by digit j of `code` in base 3 (0: kept parallel, 1:
/// +step, 2: -step; the Space's turns 0 and 1 of the pair move, about the new G_{k+j-1}), each
/// node placed one link on from the node before it, then G_{k+m} re-closed at L from the new
/// G_{k+m-1} and at its old distance from G_{k+m+1}. All 3^m - 1 codes together hold the run
/// turned as one (all digits 1) or shifted (only the first digit) and every mixture. G_{k-1},
/// G_{k+m+1} and every other node stay, so the spacing is kept. False when the chain cannot
/// be re-closed (the circles / spheres do not meet) or a turn does not apply.
template <class Sp, class Points>
bool moved_bend(const Sp& su, const Points& P, int k, int m, int code, double step, Points& Q) {
  using V = typename Sp::V;
  Q = P;
  for (int j = k; j < k + m; ++j, code /= 3) {
    const V prev = Q.row(j - 1).transpose();
    const V seg = (P.row(j) - P.row(j - 1)).transpose(), next = (P.row(j + 1) - P.row(j)).transpose();
    V g = prev + seg;
    if (code % 3 != 0) {
      V q;
      if (!su.turn_point(prev, g, V(g + next), code % 3 == 1 ? 0 : 1, step, g, q)) return false;
      g = q;
    }
    Q.row(j) = g.transpose();
  }
  V last;
  if (!su.reclose(Q.row(k + m - 1).transpose(), P.row(k + m).transpose(), P.row(k + m + 1).transpose(), last))
    return false;
  Q.row(k + m) = last.transpose();
  return true;
}

/// A slide of the nodes G_k .. G_{k+m-1} (m >= 1) of P into Q: translated together by step L
/// along the Space's direction t (slide_dir) of the run (G_k -> G_{k+m-1}; for one node G_{k-1}
/// -> G_{k+1}), then G_{k-1} and G_{k+m} re-closed on the circles / spheres about their moved
/// and unmoved neighbours, so the spacing is kept; G_{k-2} and G_{k+m+1} stay. False when a
/// re-closing fails.
template <class Sp, class Points>
bool moved_slide(const Sp& su, const Points& P, int k, int m, int t, double step, Points& Q) {
  using V = typename Sp::V;
  const V along = m >= 2 ? V((P.row(k + m - 1) - P.row(k)).transpose()) : V((P.row(k + 1) - P.row(k - 1)).transpose());
  if (!(along.norm() > 1e-9 * su.L)) return false;
  V d;
  if (!su.slide_dir(V(along / along.norm()), t, d)) return false;
  Q = P;
  for (int j = k; j < k + m; ++j) Q.row(j) += step * su.L * d.transpose();
  V last, before;
  if (!su.reclose(Q.row(k + m - 1).transpose(), P.row(k + m).transpose(), P.row(k + m + 1).transpose(), last))
    return false;
  if (!su.reclose(Q.row(k).transpose(), P.row(k - 1).transpose(), P.row(k - 2).transpose(), before)) return false;
  Q.row(k + m) = last.transpose();
  Q.row(k - 1) = before.transpose();
  return true;
}

/// Tail step i of a moved chain (its corner unchanged): the old figures with the Space's rule,
/// joints, self clearance and speed gain of the moved chain.
template <class Sp>
Verdict<typename Sp::V> recheck_tail(const Sp& su, const typename Sp::Path& m, const ChainFigures<typename Sp::V>& old,
                                     int i) {
  Verdict<typename Sp::V> v = old.step[size_t(i - su.links)];
  const double x0 = m.node_arc(i), x1 = m.node_arc(i + 1);
  const BackboneSampleScope<Sp::Path::dimension> samples(m);  // shared by the three bounds
  if (!su.step_rule(m, i).empty()) v.reason = Reason::rule;
  v.joint = su.step_joint(m, x0, x1);
  if (v.reason == Reason::none && v.joint > su.limit - kMinJointMargin) v.reason = Reason::joint;
  if (v.reason == Reason::none && su.hw > 0) {
    const double d = step_self_clearance(su, m, x0, x1);
    if (d == d && d <= su.margin) v.reason = Reason::self;
  }
  if (v.reason == Reason::none) v.gain = step_speed_gain(su, m, x0, x1);
  return v;
}

/// recheck() step by step, without its shortcuts (what the shortcuts must agree with; the test
/// hook detail::set_search_shortcuts(false) selects it): each step fully checked in order, false
/// as soon as the partial sum of penalties shows that the move cannot beat `best`.
template <class Sp>
bool recheck_stepwise(const Sp& su, const typename Sp::Path& m, const ChainFigures<typename Sp::V>& old, int c0, int c1,
                      int e1, double old_pen, double best, std::vector<Verdict<typename Sp::V>>& out, double& pen) {
  out.clear();
  pen = 0;
  for (int i = c0; i <= e1; ++i) {
    const Verdict<typename Sp::V> v = i <= c1 ? check_step(su, m, i, true, true, false) : recheck_tail(su, m, old, i);
    if (v.reason != Reason::none) return false;
    out.push_back(v);
    pen += step_penalty(su, v);
    if (!(pen - old_pen < best)) return false;
  }
  return true;
}

/// Re-checks the steps [c0, e1] of a moved chain (full checks on [c0, c1], the rest without the
/// unchanged corner query) into `out`, with `pen` the sum of their penalties (in that order);
/// false when any breaks a hard rule, or when the penalties show that the move cannot beat
/// `best` (pen - old_pen >= best). The Space's rule and the corner queries run first: with the
/// unchanged corners' clearance terms they give a lower bound of pen (every term of a step's
/// penalty is >= 0 and floating-point addition is monotone, so a sum in the same order of terms
/// no larger is no larger), and a move that cannot win on its clearances alone skips the joint,
/// self and gain bounds. A false answer is false either way (which check said so is not read), and when the
/// answer is true every step was checked as check_step() would and pen summed in order: the
/// moves kept are the same as with the step-by-step checks, with fewer bounds.
template <class Sp>
bool recheck(const Sp& su, const typename Sp::Path& m, const ChainFigures<typename Sp::V>& old, int c0, int c1, int e1,
             double old_pen, double best, std::vector<Verdict<typename Sp::V>>& out, double& pen) {
  using Vd = Verdict<typename Sp::V>;
  out.clear();
  pen = 0;
  if (!su.shortcuts) return recheck_stepwise(su, m, old, c0, c1, e1, old_pen, best, out, pen);
  // Lower bounds of the steps' penalties: the unchanged corners' clearance terms, 0 for the
  // corners not queried yet.
  thread_local std::vector<double> low;
  low.assign(size_t(e1 - c0 + 1), 0.0);
  for (int i = c1 + 1; i <= e1; ++i) low[size_t(i - c0)] = clearance_penalty(su, old.step[size_t(i - su.links)]);
  const auto cannot_win = [&] {
    double p = 0;
    for (double t : low) p += t;
    return !(p - old_pen < best);
  };
  if (cannot_win()) {
    count_search_shortcut();
    return false;
  }
  // The Space's rule (cheap) on every step first: a move that breaks it needs no query.
  for (int i = c0; i <= e1; ++i)
    if (!su.step_rule(m, i).empty()) {
      count_search_shortcut();
      return false;
    }
  for (int i = c0; i <= std::min(c1, e1); ++i) {
    Vd v;
    if (!check_step_clearance(su, m, i, true, false, v)) return false;  // a failure only rejects the move
    out.push_back(v);
    low[size_t(i - c0)] = clearance_penalty(su, v);
    if (cannot_win()) {
      count_search_shortcut();
      return false;
    }
  }
  for (int i = c0; i <= e1; ++i) {
    Vd v;
    if (i <= c1) {
      v = out[size_t(i - c0)];
      check_step_bounds(su, m, i, true, true, v);
    } else {
      v = recheck_tail(su, m, old, i);
    }
    if (v.reason != Reason::none) return false;
    if (i <= c1) out[size_t(i - c0)] = v;
    else out.push_back(v);
    pen += step_penalty(su, v);
    if (!(pen - old_pen < best)) return false;
  }
  return true;
}

/// Moves nodes of the reached chain to lower the objective (see the header): at each place G_k,
/// worst first, the node pair (G_k, G_{k+1}) about G_{k-1}; where no pair move lowers J, the run
/// moves from G_k on (moved_slide of 1 .. optimize_run nodes, moved_bend of 2 .. optimize_run
/// segments), the best of them kept. Every move keeps the node spacing; it is kept only when
/// every changed step passes the hard checks and J drops. Every evaluated move counts against
/// optimize_moves. Returns the number of moves kept.
template <class Sp>
int optimise_chain(const Sp& su, typename Sp::Path& path, ChainFigures<typename Sp::V>& fig) {
  using V = typename Sp::V;
  using Path = typename Sp::Path;
  using Points = typename Sp::Points;
  const int n = path.nodes();
  int budget = su.optimize_moves, kept = 0;
  const int first = su.links + 1;  // G_1: the start backbone stays
  if (n - 3 < first || budget <= 0) return 0;
  const int max_run = su.optimize_run;
  double step = 8 * su.opt.delta_theta;
  const double min_step = 0.25 * su.opt.delta_theta;
  std::vector<Verdict<V>> figs, best_figs;
  auto range_pen = [&](int c0, int e1) {
    double p = 0;
    for (int i = c0; i <= e1; ++i) p += fig.penalty(su, i);
    return p;
  };
  while (budget > 0 && step >= min_step) {
    bool improved = false;
    // Worst places first (by the penalty of the corners a pair move at k changes; ties by
    // position), so that a small budget goes to the bottlenecks.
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
      if (su.late()) return kept;
      const Points& P = path.path();
      double best = 0;  // the best change of J so far (a move must lower it)
      Points best_P;
      int best_c0 = 0, best_e1 = -1;
      // One candidate: re-checked on the steps it changes, kept when it lowers J the most.
      auto evaluate = [&](const Points& Q, int lo, int hi) {
        int c0 = 0, c1 = 0, e1 = 0;
        move_range(su, n, lo, hi, c0, c1, e1);
        const double old_pen = range_pen(c0, e1);
        if (old_pen <= 0) return;  // nothing to gain around these nodes
        --budget;
        const double need = std::min(best, -1e-9 * old_pen);
        double pen = 0;
        try {
          const Path mv(Q, su.links, su.L, NodeSpacing::any, su.alpha_max);
          if (!recheck(su, mv, fig, c0, c1, e1, old_pen, need, figs, pen)) return;
        } catch (const InvalidArgument&) {
          return;  // a deflection above alpha_max
        }
        if (pen - old_pen < need) {
          best = pen - old_pen;
          best_P = Q;
          best_figs = figs;
          best_c0 = c0;
          best_e1 = e1;
        }
      };
      // The pair (G_k, G_{k+1}) about G_{k-1}.
      {
        const V a = P.row(k - 1).transpose(), gk = P.row(k).transpose(), gk1 = P.row(k + 1).transpose(),
                b = P.row(k + 2).transpose();
        for (int t = 0; t < su.move_count() && budget > 0; ++t) {
          V nk, nk1;
          if (!su.moved_pair(a, gk, gk1, b, t, step, nk, nk1)) continue;
          Points Q = P;
          Q.row(k) = nk.transpose();
          Q.row(k + 1) = nk1.transpose();
          evaluate(Q, k, k + 1);
        }
      }
      // Runs from G_k on, only where no pair move lowers J (a gate that needs several nodes to
      // move together): slides of m nodes (m >= 1), bends of m segments (m >= 2), the shortest
      // runs first; the best of them is kept.
      for (int m = 1; m <= max_run && k + m + 1 <= n - 1 && budget > 0 && best_P.rows() == 0; ++m) {
        Points Q;
        if (k - 1 >= first) {  // G_{k-1} re-closed: from G_1 on
          for (int t = 0; t < su.slide_count() && budget > 0; ++t)
            if (moved_slide(su, P, k, m, t, step, Q)) evaluate(Q, k - 1, k + m);
        }
        if (m < 2) continue;  // one segment: the pair move
        int codes = 1;
        for (int j = 0; j < m; ++j) codes *= 3;
        for (int code = 1; code < codes && budget > 0; ++code)
          if (moved_bend(su, P, k, m, code, step, Q)) evaluate(Q, k, k + m);
      }
      if (best_P.rows() > 0) {
        path = Path(best_P, su.links, su.L, NodeSpacing::any, su.alpha_max);
        for (int i = best_c0; i <= best_e1; ++i) fig.step[size_t(i - su.links)] = best_figs[size_t(i - best_c0)];
        ++kept;
        improved = true;
      }
    }
    if (!improved) step *= 0.5;
  }
  return kept;
}

/// The quality figures of a chain (the result's joint_limit_margin, max_speed_gain and where).
template <class Sp>
void quality_figures(const Sp& su, const typename Sp::Path& path, typename Sp::Result& res) {
  double g = 1, at = path.start_arc();
  int point = su.links;
  for (int i = su.links; i + 1 < path.nodes(); ++i) {
    double x = 0;
    int j = 0;
    const double gi = max_speed_gain(path, path.node_arc(i), path.node_arc(i + 1), 16, &x, &j);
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

/// The end of a Space's verify_motion(): the self clearance certified between samples (every
/// L/32 of tip travel), node step by node step, then the verdict on the sweep's clearance `h`,
/// the largest joint angle `jmax` ("a joint" / "an arm joint": `joint_word`) and self-overlap.
/// `late_msg(where)` is the message when the time limit ends the verification. "" when valid.
template <class Sp, class LateMsg>
std::string verify_self_and_verdict(const Sp& su, const typename Sp::Path& path, const Hit<typename Sp::V>& h,
                                    double jmax, const char* joint_word, typename Sp::Result& res, LateMsg&& late_msg) {
  const int n = path.nodes();
  double self = kInf;
  if (su.hw > 0)
    for (int i = su.links; i + 1 < n; ++i) {
      if ((i & 15) == 0 && su.late()) return late_msg(detail::concat("self-clearance check at node index ", i, " of ", n));
      const double x0 = path.node_arc(i), x1 = path.node_arc(i + 1);
      const int steps = std::max(2, int(std::ceil((x1 - x0) / su.L * 32)));
      const double d = certified_self_clearance(path, x0, x1, su.hw, 0.0, steps);
      if (d == d) self = std::min(self, d);
    }
  res.max_joint_angle = jmax;
  res.min_self_clearance = self;
  if (!(h.distance > 0))
    return detail::concat("the motion comes within ", fmt(h.distance, 3), " of ", su.describe(h.shape), " near ",
                          fmt_point(h.on_shape));
  if (jmax > su.limit + 1e-9)
    return detail::concat(joint_word, " bends ", jmax, " rad along the motion, above the limit ", su.limit);
  if (!(self > 0)) return detail::concat("non-neighbour links come within ", fmt(self, 3), " of each other");
  return "";
}

/// The result fields every run starts with.
template <class Result, class SceneT>
void fill_common(Result& r, const SceneT& scene, const PlannerOptions& opt) {
  r.method = opt.method;
  r.robot = scene.robot;
  r.units = scene.units;
  r.path = scene.start_backbone;
  r.expanded_size = max_expanded_size(scene.robot);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.min_clearance = r.min_self_clearance = r.max_joint_angle = r.joint_limit_margin = nan;
  r.max_speed_gain = r.max_speed_gain_s = nan;
  r.objective = r.objective_first = nan;
  r.reference_tip_margin = nan;
}

/// Algorithm 1 on a reference, then the objective's post-optimisation and the final safety net,
/// into `res` (start checked first).
template <class Sp>
void local_impl(const Sp& su, const typename Sp::Points& start, const typename Sp::Points& reference,
                typename Sp::Result& res) {
  using Path = typename Sp::Path;
  const Clock::time_point tl = Clock::now();
  const std::string bad_start = su.check_start(start);
  if (!bad_start.empty()) {
    res.status = PlanStatus::failed;
    res.message = "the start configuration is not valid: " + bad_start;
    res.local_time_ms = ms_since(tl);
    return;
  }
  Search<Sp> search(su, reference, res, start);
  search.run();
  // The objective: the figures of the first chain reached, then the post-optimisation. The
  // first chain is kept: should the optimised one fail the final verification (a bug), the
  // first is verified and returned instead.
  Path first_chain = search.path;
  if (res.status == PlanStatus::reached) {
    ChainFigures<typename Sp::V> fig;
    if (chain_figures(su, search.path, fig)) {
      res.objective_first = res.objective = fig.total(su, search.path);
      res.optimized_moves = optimise_chain(su, search.path, fig);
      res.objective = fig.total(su, search.path);
    }
  }
  res.path = search.path.path();
  res.tip_error = (search.path.node(search.path.nodes() - 1) - su.target).norm();
  res.local_time_ms = ms_since(tl);
  if (res.status == PlanStatus::reached && su.opt.verify) {
    const Clock::time_point tv = Clock::now();
    std::string bad = su.verify_motion(search.path, res);
    if (!bad.empty() && res.optimized_moves > 0 && bad.rfind("time limit:", 0) != 0) {
      search.path = first_chain;
      res.path = first_chain.path();
      res.optimized_moves = 0;
      res.objective = res.objective_first;
      bad = su.verify_motion(search.path, res);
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

/// The plan file's stats of a result (formats.md: planning_time_ms, min_clearance, iterations,
/// plus the planner's extra figures).
template <class Result>
void fill_plan_stats(const Result& r, PlanStats& st) {
  st.planning_time_ms = r.planning_time_ms;
  if (std::isfinite(r.min_clearance)) st.min_clearance = r.min_clearance;
  st.iterations = r.iterations;
  auto& x = st.extra;
  x["reference_time_ms"] = r.reference_time_ms;
  x["local_time_ms"] = r.local_time_ms;
  x["verify_time_ms"] = r.verify_time_ms;
  x["backtracks"] = r.backtracks;
  x["rotations"] = r.rotations;
  x["second_choices"] = r.second_choices;
  x["expanded_size"] = r.expanded_size;
  x["tip_error"] = r.tip_error;
  x["nodes"] = double(r.path.rows() - (r.robot.links + 1));
  if (std::isfinite(r.max_joint_angle)) x["max_joint_angle"] = r.max_joint_angle;
  if (std::isfinite(r.min_self_clearance)) x["min_self_clearance"] = r.min_self_clearance;
  // Quality of the plan (planning/dse_planner.hpp, "The objective").
  if (std::isfinite(r.joint_limit_margin)) x["joint_limit_margin"] = r.joint_limit_margin;
  if (r.max_speed_gain == r.max_speed_gain) {
    x["max_speed_gain"] = std::isfinite(r.max_speed_gain) ? r.max_speed_gain : 1e300;
    x["max_speed_gain_s"] = r.max_speed_gain_s;
    x["max_speed_gain_point"] = r.max_speed_gain_point;
  }
  if (std::isfinite(r.objective)) x["objective"] = r.objective;
  if (std::isfinite(r.objective_first)) x["objective_first"] = r.objective_first;
  x["optimized_moves"] = r.optimized_moves;
  if (std::isfinite(r.reference_tip_margin)) x["reference_tip_margin"] = r.reference_tip_margin;
}

/// Whether a reference result carries no_corridor_radius (the 3-D one does; see plan_pipeline).
template <class R, class = void>
struct HasNoCorridorRadius : std::false_type {};
template <class R>
struct HasNoCorridorRadius<R, std::void_t<decltype(std::declval<const R&>().no_corridor_radius)>> : std::true_type {};

/// The whole pipeline of plan_dse() in either dimension, into `res` (already filled by
/// fill_common): one time budget counted from `started` (the reference planner gets what is
/// left of it, or its explicit budget when smaller), the reference (`reference_for(scene,
/// options)`: obstacles at true size for the envelope method; for the baseline a tip disc / ball
/// of the expanded size, i.e. every obstacle and wall grown by e), then `local(reference)`.
///
/// A reference margin that adapts (the envelope method only; the expanded baseline stays the
/// paper's, its grown obstacles with the default margin, so that the comparison of Fig. 11 keeps
/// its meaning): when no corridor admits the default tip disc ("no corridor" from the reference
/// planner), smaller tip margins are tried (halving, down to the clearance margin: a disc of
/// half_width + clearance_margin is the narrowest a plan can pass), each with a grid fine enough
/// to resolve the margin; at the narrowest PS-ABC, seeded by the straight line when the grid
/// finds nothing, gets the last word. The margin used is reported (reference_tip_margin).
/// The reference planner is asked to prove, at the narrowest margin, that no corridor exists
/// (ReferenceOptions::proof_tip_margin; the 3-D planner's no_corridor_radius): the retries a
/// proof covers (every tip radius >= its radius) are skipped, PS-ABC's last word included.
template <class SceneT, class Result, class ReferenceFn, class LocalFn>
void plan_pipeline(const SceneT& scene, const PlannerOptions& options, Clock::time_point started, Result& res,
                   ReferenceFn&& reference_for, LocalFn&& local) {
  const Clock::time_point t0 = started;
  const double left = options.time_limit - 1e-3 * ms_since(t0);
  if (!(left > 0)) {
    res.status = PlanStatus::failed;
    res.message = detail::concat("time limit: ", fmt(options.time_limit * 1000, 1),
                                 " ms used up before planning began (reading and checking the scene took ",
                                 fmt(ms_since(t0), 1), " ms)");
    res.planning_time_ms = ms_since(t0);
    return;
  }
  ReferenceOptions ro = options.reference;
  ro.seed = options.seed;
  ro.time_limit = ro.time_limit < 0 ? left : std::min(ro.time_limit, left);
  const double L = scene.robot.link_length;
  double tip_margin = ro.tip_margin >= 0 ? ro.tip_margin : 0.02 * L;
  const double floor_margin = options.clearance_margin < 0 ? 0.01 * L : options.clearance_margin;
  // One proof at the narrowest margin covers every retry below.
  if (options.method == PlannerMethod::dse && ro.proof_tip_margin < 0) ro.proof_tip_margin = floor_margin;
  SceneT ref_scene = scene;
  if (options.method == PlannerMethod::expanded) ref_scene.robot.half_width = max_expanded_size(scene.robot);
  const Clock::time_point tr = Clock::now();
  auto ref = reference_for(ref_scene, ro);
  using Ref = decltype(ref);
  // A proof (3-D) that no tip path of radius >= no_corridor_radius exists covers a retry at
  // tip margin m when half_width + m >= that radius.
  auto covered = [&](const Ref& r, double m) {
    if constexpr (HasNoCorridorRadius<Ref>::value)
      return r.no_corridor_radius > 0 && ref_scene.robot.half_width + m >= r.no_corridor_radius;
    else
      return false;
  };
  while (options.method == PlannerMethod::dse && !ref.found && ref.message.rfind("no corridor", 0) == 0 &&
         tip_margin > floor_margin && !covered(ref, std::max(floor_margin, 0.5 * tip_margin))) {
    tip_margin = std::max(floor_margin, 0.5 * tip_margin);
    ReferenceOptions r2 = ro;
    const double left_now = options.time_limit - ms_since(t0) / 1000;  // retries share the call's budget
    if (!(left_now > 0)) break;
    r2.time_limit = std::min(ro.time_limit, left_now);
    r2.tip_margin = tip_margin;
    // The first call's proof at the floor margin (proof_tip_margin) settled nothing: it would
    // settle nothing again (a reviewer measured retries 40 % slower redoing it).
    r2.prove_no_corridor = false;
    if (r2.grid_resolution < 0) r2.grid_resolution = std::max(0.5 * tip_margin, 1e-3 * L);
    Ref again = reference_for(ref_scene, r2);
    if (!again.found && tip_margin <= floor_margin && again.message.rfind("no corridor", 0) == 0 &&
        !covered(again, tip_margin)) {
      r2.method = ReferenceMethod::psabc;
      r2.time_limit = std::min(ro.time_limit, options.time_limit - ms_since(t0) / 1000);
      Ref last = r2.time_limit > 0 ? reference_for(ref_scene, r2) : Ref{};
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
    return;
  }
  res.reference = ref.waypoints;
  local(ref.waypoints);
  res.planning_time_ms = ms_since(t0);
}

}  // namespace hrmplan::detail::dse
