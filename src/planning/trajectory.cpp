// Time-optimal trajectories from plans (planning/trajectory.hpp, formats.md "Trajectory").
#include "hrmplan/planning/trajectory.hpp"

#include "hrmplan/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrmplan {

namespace detail {

struct TrajectoryModel {
  FollowTheLeaderd motion;
  Hrmd arm;
  CableKinematicsd cables;
  PlanarRobot robot;
  std::string units;
  std::vector<int> pitch;  // pitch joint index of pair k
  TrajectoryModel(FollowTheLeaderd m, Hrmd a, const PlanarRobot& r, std::string u)
      : motion(std::move(m)), arm(std::move(a)), cables(arm.cables(), arm.universal_joints()), robot(r), units(std::move(u)) {
    for (int k = 0; k < robot.links; ++k) pitch.push_back(arm.pitch_joint(k));
  }
};

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Refinement splits an interval whose midpoint has no limit at least this tight (of the
// margined limits): the profile is then time-optimal to within a few per cent everywhere.
constexpr double kTightEnough = 0.98;

double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// Wraps an angle to (-pi, pi].
double wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

void size_work(MotionWork& w, int links, int dim) {
  const int p = links + 1;
  if (w.P.rows() != p || w.P.cols() != dim) {
    w.P.resize(p, dim);
    w.dP.resize(p, dim);
    w.ddP.resize(p, dim);
  }
  w.arc.resize(p);
  w.lambda.resize(p);
  w.mu.resize(p);
  w.seg.resize(p);
  w.dphi.resize(links);
  w.ddphi.resize(links);
  w.q.resize(2 * links);
  w.dq.resize(2 * links);
  w.ddq.resize(2 * links);
}

}  // namespace

/// The exact s-derivatives of the backbone of a follow-the-leader motion at tip arc s (see the
/// header): written on the motion's public API (point_at, chord_behind, segment_at, node_arc,
/// direction) and its point type, so any dimension works. `side` > 0 takes the segment leaving a
/// node for a point within 1e-9 L of it, < 0 the segment arriving; `base_segment` >= 0 fixes the
/// base point's segment. No allocation once `w` is sized.
template <class Motion>
void motion_derivatives(const Motion& m, double s, int side, int base_segment, MotionWork& w) {
  using Point = std::decay_t<decltype(m.point_at(0.0))>;
  const int n = m.links();
  const int dim = int(Point::RowsAtCompileTime);
  size_work(w, n, dim);
  const double L = m.link_length();
  const double tol = 1e-9 * L;
  const int last = m.nodes() - 2;
  auto pick = [&](double x) {
    int j = m.segment_at(x);
    if (side > 0) {
      if (j < last && m.node_arc(j + 1) - x <= tol) ++j;
    } else if (side < 0) {
      if (j > 0 && x - m.node_arc(j) <= tol) --j;
    }
    return j;
  };
  double x = m.start_arc() + s;
  w.arc[n] = x;
  w.seg[n] = pick(x);
  w.P.row(n) = m.point_at(x).transpose();
  w.dP.row(n) = m.direction(w.seg[n]).transpose();
  w.ddP.row(n).setZero();
  w.lambda[n] = 1;
  w.mu[n] = 0;
  for (int k = n; k >= 1; --k) {
    const double xb = m.chord_behind(w.arc[k]);
    w.arc[k - 1] = xb;
    const int sg = (k == 1 && base_segment >= 0) ? base_segment : pick(xb);
    w.seg[k - 1] = sg;
    const Point q = m.point_at(xb);
    const Point d = m.direction(sg);
    const Point p = w.P.row(k).transpose();
    const Point dp = w.dP.row(k).transpose();
    const Point ddp = w.ddP.row(k).transpose();
    const Point e = p - q;
    // (p - q).d -> 0 only at an exactly 90 degree corner (the tangential root), where the rate is
    // unbounded: kept finite so the timing just stops there.
    const double den = std::max(e.dot(d), 1e-12 * L);
    const double lam = e.dot(dp) / den;
    const Point rel = dp - lam * d;
    const double mu = (rel.squaredNorm() + e.dot(ddp)) / den;
    w.P.row(k - 1) = q.transpose();
    w.dP.row(k - 1) = (lam * d).transpose();
    w.ddP.row(k - 1) = (mu * d).transpose();
    w.lambda[k - 1] = lam;
    w.mu[k - 1] = mu;
  }
}

namespace {

// Planar joints of the motion at the evaluated state: values, d/ds and d2/ds2 of the arm joints
// (planar angles on the pitch joints), given the base heading.
void planar_joint_state(const TrajectoryModel& tm, double heading, MotionWork& w) {
  const int n = tm.robot.links;
  double prev = heading;
  w.q.setZero();
  w.dq.setZero();
  w.ddq.setZero();
  double prev_d = 0, prev_dd = 0;
  for (int k = 1; k <= n; ++k) {
    const double ex = w.P(k, 0) - w.P(k - 1, 0), ey = w.P(k, 1) - w.P(k - 1, 1);
    const double dex = w.dP(k, 0) - w.dP(k - 1, 0), dey = w.dP(k, 1) - w.dP(k - 1, 1);
    const double ddex = w.ddP(k, 0) - w.ddP(k - 1, 0), ddey = w.ddP(k, 1) - w.ddP(k - 1, 1);
    const double l2 = ex * ex + ey * ey;
    const double phi = std::atan2(ey, ex);
    const double dphi = cross2(ex, ey, dex, dey) / l2;
    const double ddphi = cross2(ex, ey, ddex, ddey) / l2;
    w.dphi[k - 1] = dphi;
    w.ddphi[k - 1] = ddphi;
    const int j = tm.pitch[k - 1];
    w.q[j] = wrap(phi - prev);
    w.dq[j] = dphi - prev_d;  // the base heading is constant between the base's node passages
    w.ddq[j] = ddphi - prev_dd;
    prev = phi;
    prev_d = dphi;
    prev_dd = ddphi;
  }
}

double heading_of(const FollowTheLeaderd& m, int seg) {
  const auto d = m.direction(seg);
  return std::atan2(d[1], d[0]);
}

// The quantities a grid point carries, one side of it: for every accelerated quantity (tip,
// base, the arm joints) f' and f''; the rate cap on x = s_dot^2 from every rate limit.
struct Side {
  std::vector<double> fp, fpp;  // [tip, base, joints...]
  double xcap = kInf;
};

struct Limits {
  // Effective (margined) limits, infinity when absent. Order of accelerated quantities: tip,
  // base, joints (the same joint limit for all).
  double v_tip, a_tip, v_base, a_base, v_yaw, v_joint, a_joint, v_cable, T;
};

struct Evaluator {
  const TrajectoryModel& tm;
  const Limits& lim;
  MotionWork w;
  Eigen::MatrixXd J;
  Eigen::VectorXd len, dlen;
  int nq;

  Evaluator(const TrajectoryModel& t, const Limits& l) : tm(t), lim(l) {
    nq = 2 * tm.robot.links;
    J.resize(tm.cables.cables(), nq);
    len.resize(tm.cables.cables());
    dlen.resize(tm.cables.cables());
  }

  // Fills `out` for the motion at s from one side, with the base on `base_segment`.
  void eval(double s, int side, int base_segment, Side& out) {
    motion_derivatives(tm.motion, s, side, base_segment, w);
    planar_joint_state(tm, heading_of(tm.motion, base_segment), w);
    const int n = tm.robot.links;
    out.fp.resize(2 + n);
    out.fpp.resize(2 + n);
    out.fp[0] = 1;
    out.fpp[0] = 0;
    out.fp[1] = w.lambda[0];
    out.fpp[1] = w.mu[0];
    for (int k = 0; k < n; ++k) {
      out.fp[2 + k] = w.dq[tm.pitch[k]];
      out.fpp[2 + k] = w.ddq[tm.pitch[k]];
    }
    double xc = lim.v_tip * lim.v_tip;
    auto cap = [&xc](double v, double f) {
      if (std::isfinite(v) && f != 0) xc = std::min(xc, (v / f) * (v / f));
    };
    cap(lim.v_base, w.lambda[0]);
    for (int k = 0; k < n; ++k) cap(lim.v_joint, out.fp[2 + k]);
    if (std::isfinite(lim.v_cable)) {
      tm.cables.jacobian(w.q, J, len);
      dlen.noalias() = J * w.dq;
      for (Eigen::Index c = 0; c < dlen.size(); ++c) cap(lim.v_cable, dlen[c]);
    }
    out.xcap = xc;
  }

  double accel_limit(int i) const { return i == 0 ? lim.a_tip : i == 1 ? lim.a_base : lim.a_joint; }
};

// One grid point of the timing.
struct GridPoint {
  double s;
  Side left, right;   // one-sided data (equal away from passages)
  double xcap;        // min of both sides and of the jump / window caps
  int base_segment;   // the base's segment on the interval that starts here
  bool stop = false;  // the base passes a node here: s_dot = 0, then the turn
  int stop_node = -1;
  bool half_after = false;  // the interval that starts here lies in a jump window
};

// A linear constraint alpha x + beta u <= c on (x = s_dot^2 at the interval start, u = s_ddot).
struct Lin {
  double alpha, beta, c;
};

// Largest x in [0, xmax] for which some u satisfies all constraints (a 2-variable LP whose
// feasible x set is an interval from 0: g(x) = hi(x) - lo(x) is concave piecewise linear, so
// Newton steps from the right reach its root monotonically).
double max_feasible_x(const std::vector<Lin>& cs, double xmax) {
  for (const Lin& l : cs)
    if (l.beta == 0 && l.alpha > 0) xmax = std::min(xmax, l.c / l.alpha);
  double x = std::max(0.0, xmax);
  for (int it = 0; it < 100; ++it) {
    double hi = kInf, lo = -kInf;
    const Lin* lh = nullptr;
    const Lin* ll = nullptr;
    for (const Lin& l : cs) {
      if (l.beta > 0) {
        const double v = (l.c - l.alpha * x) / l.beta;
        if (v < hi) hi = v, lh = &l;
      } else if (l.beta < 0) {
        const double v = (l.c - l.alpha * x) / l.beta;
        if (v > lo) lo = v, ll = &l;
      }
    }
    if (lo <= hi + 1e-12 * (std::abs(hi) + std::abs(lo)) || !lh || !ll) return x;
    // Root of the two active lines: (c_h - a_h x)/b_h = (c_l - a_l x)/b_l.
    const double num = lh->c * ll->beta - ll->c * lh->beta;
    const double den = lh->alpha * ll->beta - ll->alpha * lh->beta;
    double xn = den != 0 ? num / den : 0;
    if (!(xn < x)) xn = x * (1 - 1e-12) - 1e-300;  // rounding: step strictly left
    if (xn <= 0) return 0;
    x = xn;
  }
  return x;
}

// Constraints of interval i: the acceleration limits at both of its ends, x_{i+1} in [0, K].
void interval_constraints(const GridPoint& a, const GridPoint& b, double K, const Evaluator& ev,
                          std::vector<Lin>& cs) {
  cs.clear();
  const double D = b.s - a.s;
  const double scale = a.half_after ? 0.5 : 1.0;
  const std::size_t nqty = a.right.fp.size();
  for (std::size_t i = 0; i < nqty; ++i) {
    const double A = ev.accel_limit(int(i)) * scale;
    if (!std::isfinite(A)) continue;
    // start: f'_L u + f''_L x in [-A, A]
    const double f1 = a.right.fp[i], f2 = a.right.fpp[i];
    cs.push_back({f2, f1, A});
    cs.push_back({-f2, -f1, A});
    // end: f'_R u + f''_R (x + 2 D u)
    const double g1 = b.left.fp[i] + 2 * D * b.left.fpp[i], g2 = b.left.fpp[i];
    cs.push_back({g2, g1, A});
    cs.push_back({-g2, -g1, A});
  }
  cs.push_back({1, 2 * D, K});   // x + 2 D u <= K
  cs.push_back({-1, -2 * D, 0}); // x + 2 D u >= 0
}

}  // namespace
}  // namespace detail

// ------------------------------------------------------------------ limits

TrajectoryLimits TrajectoryLimits::defaults(const std::string& units) {
  double f = 1;
  if (units == "mm") f = 1;
  else if (units == "cm") f = 0.1;
  else if (units == "m") f = 1e-3;
  else
    detail::raise("TrajectoryLimits::defaults: no default limits for units \"", units,
                  "\" (known: mm, cm, m); give the limits explicitly");
  TrajectoryLimits l;
  l.base_speed = 800.0 * f;  // the paper's platform: 0.8 m/s
  l.base_acceleration = 400.0 * f;
  l.base_yaw_rate = 0.5;
  l.tip_speed = 100.0 * f;
  l.tip_acceleration = 200.0 * f;
  l.joint_rate = 0.5;
  l.joint_acceleration = 2.0;
  l.cable_rate = 20.0 * f;
  l.control_period = 0.001;
  return l;
}

std::string TrajectoryLimits::problem(const std::string& units) const {
  auto bad = [](const std::optional<double>& v) { return v && !(std::isfinite(*v) && *v > 0); };
  const std::pair<const char*, const std::optional<double>*> all[] = {
      {"base_speed", &base_speed},       {"base_acceleration", &base_acceleration},
      {"base_yaw_rate", &base_yaw_rate}, {"tip_speed", &tip_speed},
      {"tip_acceleration", &tip_acceleration}, {"joint_rate", &joint_rate},
      {"joint_acceleration", &joint_acceleration}, {"cable_rate", &cable_rate}};
  for (const auto& [name, v] : all)
    if (bad(*v)) return detail::concat("limits.", name, ": must be a finite number > 0, got ", **v);
  if (!(std::isfinite(control_period) && control_period > 0))
    return detail::concat("limits.control_period: must be a finite number > 0 (s), got ", control_period);
  if (base_speed) {
    double per_m = 0;  // the unit's length per metre
    if (units == "mm") per_m = 1000;
    else if (units == "cm") per_m = 100;
    else if (units == "m") per_m = 1;
    if (per_m > 0 && *base_speed < 1e-3 * per_m)
      return detail::concat("limits.base_speed: ", *base_speed, " ", units, "/s is below 1 mm/s: likely given in m/s (the paper's base: 0.8 m/s = ",
                            0.8 * per_m, " ", units, "/s)");
  }
  return "";
}

void TrajectoryLimits::validate(const std::string& units) const {
  const std::string p = problem(units);
  if (!p.empty()) detail::raise(p);
}

// ------------------------------------------------------------------ model

Hrmd arm_model_for(const PlanarRobot& robot, const std::string& units) {
  try {
    return Hrmd(plan_arm_parameters(robot, units));
  } catch (const InvalidArgument& e) {
    detail::raise("arm model of the plan's robot: ", e.what());
  }
}

const PlanarRobot& Trajectory::robot() const noexcept { return model_->robot; }
const std::string& Trajectory::units() const noexcept { return model_->units; }
int Trajectory::arm_joint_count() const noexcept { return 2 * model_->robot.links; }
int Trajectory::cable_count() const noexcept { return model_->cables.cables(); }
const FollowTheLeaderd& Trajectory::motion() const noexcept { return model_->motion; }

// ------------------------------------------------------------------ sampling

void Trajectory::sample(double t, TrajectorySample& out) const {
  const detail::TrajectoryModel& tm = *model_;
  const int nq = 2 * tm.robot.links;
  const int m = tm.cables.cables();
  if (out.arm_joints.size() != nq) out.arm_joints.resize(nq);
  if (out.arm_joint_rates.size() != nq) out.arm_joint_rates.resize(nq);
  if (out.cable_lengths.size() != m) out.cable_lengths.resize(m);
  if (out.cable_rates.size() != m) out.cable_rates.resize(m);
  if (out.cable_jacobian.rows() != m || out.cable_jacobian.cols() != nq) out.cable_jacobian.resize(m, nq);
  if (!(t >= 0)) t = 0;  // NaN too
  if (t > duration_) t = duration_;
  // The last piece starting at or before t.
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                             [](double v, const detail::TrajectoryPiece& p) { return v < p.t0; });
  const std::size_t idx = it == pieces_.begin() ? 0 : std::size_t(it - pieces_.begin()) - 1;
  const detail::TrajectoryPiece& p = pieces_[idx];
  const double s_end = idx + 1 < pieces_.size() ? pieces_[idx + 1].s0 : tm.motion.length();
  const double tau = t - p.t0;
  out.t = t;
  detail::MotionWork& w = out.work;
  if (!p.turn) {
    double s = p.s0 + tau * (p.sd0 + 0.5 * p.sdd * tau);
    s = std::min(std::max(s, p.s0), std::max(p.s0, s_end));
    const double sd = std::max(0.0, p.sd0 + p.sdd * tau);
    out.s = s;
    out.s_dot = sd;
    out.s_ddot = p.sdd;
    detail::motion_derivatives(tm.motion, s, +1, p.base_segment, w);
    const double h = detail::heading_of(tm.motion, p.base_segment);
    detail::planar_joint_state(tm, h, w);
    out.base << w.P(0, 0), w.P(0, 1), h;
    out.base_velocity << w.lambda[0] * sd, 0.0;
    out.arm_joints = w.q;
    out.arm_joint_rates = w.dq * sd;
  } else {
    out.s = p.s0;
    out.s_dot = 0;
    out.s_ddot = 0;
    detail::motion_derivatives(tm.motion, p.s0, +1, p.base_segment, w);
    const double h_new = detail::heading_of(tm.motion, p.base_segment);
    detail::planar_joint_state(tm, h_new, w);
    const double h = p.h0 + tau * (p.r0 + 0.5 * p.rdd * tau);
    const double r = p.r0 + p.rdd * tau;
    const int j0 = tm.pitch[0];
    out.base << w.P(0, 0), w.P(0, 1), detail::wrap(h);
    out.base_velocity << 0.0, r;
    out.arm_joints = w.q;
    out.arm_joints[j0] = detail::wrap(w.q[j0] + (h_new - h));
    out.arm_joint_rates.setZero();
    out.arm_joint_rates[j0] = -r;
  }
  tm.cables.jacobian(out.arm_joints, out.cable_jacobian, out.cable_lengths);
  out.cable_rates.noalias() = out.cable_jacobian * out.arm_joint_rates;
}

TrajectorySample Trajectory::sample(double t) const {
  TrajectorySample s;
  sample(t, s);
  return s;
}

std::vector<double> Trajectory::sample_times() const {
  const double T = limits_.control_period;
  std::vector<double> ts;
  const auto n = static_cast<long long>(std::floor(duration_ / T));
  for (long long k = 0; k <= n; ++k) {
    const double t = double(k) * T;
    if (t < duration_ - 1e-9 * T) ts.push_back(t);
  }
  ts.push_back(duration_);
  return ts;
}

TrajectoryRecord Trajectory::record() const {
  TrajectoryRecord r;
  r.units = model_->units;
  r.robot = model_->robot;
  r.limits = limits_;
  r.duration = duration_;
  const std::vector<double> ts = sample_times();
  r.samples.resize(ts.size());
  TrajectorySample work;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    sample(ts[i], work);
    r.samples[i] = work;
    r.samples[i].cable_jacobian.resize(0, 0);
    r.samples[i].work = detail::MotionWork{};
  }
  return r;
}

// ------------------------------------------------------------------ the timing

namespace {

struct Passage {
  double s;
  int point;  // backbone point index (0 = base)
  int node;
};

}  // namespace

Trajectory time_parameterize(const Plan& plan, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  using namespace detail;
  const std::string units = plan.units.value_or("mm");
  if (plan.status != PlanStatus::reached)
    raise("time_parameterize: the plan has status \"failed\" (", plan.message.empty() ? "no message" : plan.message,
          "): only a reached plan can be timed");
  limits.validate(units);
  if (!(options.margin >= 0 && options.margin < 0.1))
    raise("TrajectoryOptions.margin: must be in [0, 0.1), got ", options.margin);
  if (options.max_refinements < 0) raise("TrajectoryOptions.max_refinements: must be >= 0, got ", options.max_refinements);
  if (!std::isfinite(options.grid_step)) raise("TrajectoryOptions.grid_step: must be finite, got ", options.grid_step);
  const int n = plan.robot.links;
  if (plan.path.rows() <= n + 1)
    raise("time_parameterize: the plan's path has only the start backbone (", plan.path.rows(),
          " points, links + 1 = ", n + 1, "): a plan without motion cannot be timed");
  FollowTheLeaderd motion(plan.path, n, plan.robot.link_length);
  const double S = motion.length();
  const double L = motion.link_length();
  if (!(S > 1e-12 * L)) raise("time_parameterize: the plan's tip travel is ", S, ": a plan without motion cannot be timed");
  auto model = std::make_shared<TrajectoryModel>(std::move(motion), arm_model_for(plan.robot, units), plan.robot, units);
  const FollowTheLeaderd& m = model->motion;

  const double keep = 1 - options.margin;
  auto eff = [&](const std::optional<double>& v) { return v ? *v * keep : kInf; };
  Limits lim{eff(limits.tip_speed), eff(limits.tip_acceleration), eff(limits.base_speed), eff(limits.base_acceleration),
             eff(limits.base_yaw_rate), eff(limits.joint_rate), eff(limits.joint_acceleration), eff(limits.cable_rate),
             limits.control_period};
  Evaluator ev(*model, lim);

  // --- passages: point k at node i (exact: the tip's arc follows by chord_ahead)
  std::vector<Passage> passages;
  const Eigen::VectorXd end_arcs = m.backbone_arcs(m.end_arc());
  const double tol = 1e-9 * L;
  for (int k = 0; k <= n; ++k) {
    for (int i = k + 1; i < m.nodes(); ++i) {
      const double xa = m.node_arc(i);
      if (xa > end_arcs[k] + tol) break;
      double x = xa;
      for (int j = k; j < n && std::isfinite(x); ++j) x = m.chord_ahead(x);
      if (!std::isfinite(x)) continue;
      const double s = x - m.start_arc();
      if (s > tol && s < S - tol) passages.push_back({s, k, i});
    }
  }
  std::sort(passages.begin(), passages.end(), [](const Passage& a, const Passage& b) { return a.s < b.s; });

  // --- the base's segment on each stretch and the stops
  auto base_seg_at = [&](double s) { return m.segment_at(m.backbone_arcs(m.start_arc() + s)[0]); };

  // Grid seeds: 0, S, every passage (merged within tol), plus uniform points between.
  struct Seed {
    double s;
    bool passage = false;
    bool stop = false;
    int stop_node = -1;
  };
  std::vector<Seed> seeds;
  seeds.push_back({0.0});
  for (const Passage& p : passages) {
    if (p.s - seeds.back().s <= tol) {
      seeds.back().passage = true;
    } else {
      seeds.push_back({p.s, true});
    }
    if (p.point == 0 && std::abs(m.deflection(p.node)) > 1e-12) {  // a straight node needs no turn
      seeds.back().stop = true;
      seeds.back().stop_node = p.node;
    }
  }
  if (S - seeds.back().s > tol) seeds.push_back({S});
  else seeds.back().s = S;

  // One-sided evaluation helpers.
  auto base_segment_right = [&](double s) {
    MotionWork& w = ev.w;
    motion_derivatives(m, s, +1, -1, w);
    return int(w.seg[0]);
  };
  auto base_segment_left = [&](double s) {
    MotionWork& w = ev.w;
    motion_derivatives(m, s, -1, -1, w);
    return int(w.seg[0]);
  };
  (void)base_seg_at;

  // Jump clusters (non-stop passages): cap on s_dot so that each accelerated quantity's summed
  // jumps are <= half its limit x period, and the window where the acceleration limits halve.
  struct Window {
    double lo, hi, cap;  // cap on s_dot within [lo, hi]
  };
  std::vector<Window> windows;
  {
    const int nqty = 2 + n;
    std::vector<double> jump_sum(std::size_t(nqty), 0.0);
    double first = 0, last = 0, vcap = kInf;
    bool open = false;
    auto cluster_cap = [&]() {
      double c = std::sqrt(vcap);
      for (int q = 0; q < nqty; ++q) {
        const double A = ev.accel_limit(q);
        if (std::isfinite(A) && jump_sum[std::size_t(q)] > 0) c = std::min(c, 0.5 * A * lim.T / jump_sum[std::size_t(q)]);
      }
      return c;
    };
    Side l, r;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const Seed& sd = seeds[i];
      if (!sd.passage || sd.stop) continue;
      const int bl = base_segment_left(sd.s), br = base_segment_right(sd.s);
      ev.eval(sd.s, -1, bl, l);
      ev.eval(sd.s, +1, br, r);
      std::vector<double> jumps(static_cast<std::size_t>(nqty));
      for (int q = 0; q < nqty; ++q) jumps[std::size_t(q)] = std::abs(r.fp[std::size_t(q)] - l.fp[std::size_t(q)]);
      bool jumps_any = false;
      for (int q = 0; q < nqty; ++q) jumps_any |= std::isfinite(ev.accel_limit(q)) && jumps[std::size_t(q)] > 1e-9;
      if (!jumps_any) continue;  // a straight passage: nothing jumps
      if (open) {
        const double c = cluster_cap();
        if (sd.s - last <= 8 * lim.T * c) {
          for (int q = 0; q < nqty; ++q) jump_sum[std::size_t(q)] += jumps[std::size_t(q)];
          vcap = std::min({vcap, l.xcap, r.xcap});
          last = sd.s;
          continue;
        }
        const double cc = cluster_cap();
        windows.push_back({first - 4 * lim.T * cc, last + 4 * lim.T * cc, cc});
      }
      open = true;
      first = last = sd.s;
      jump_sum = jumps;
      vcap = std::min(l.xcap, r.xcap);
    }
    if (open) {
      const double cc = cluster_cap();
      windows.push_back({first - 4 * lim.T * cc, last + 4 * lim.T * cc, cc});
    }
  }
  // Window edges become grid seeds.
  for (const Window& wdw : windows) {
    for (double e : {wdw.lo, wdw.hi})
      if (e > tol && e < S - tol) seeds.push_back({e});
  }
  std::sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) { return a.s < b.s; });
  {
    std::vector<Seed> merged;
    for (const Seed& sd : seeds) {
      if (!merged.empty() && sd.s - merged.back().s <= tol) {
        merged.back().passage |= sd.passage;
        if (sd.stop) merged.back().stop = true, merged.back().stop_node = sd.stop_node;
        continue;
      }
      merged.push_back(sd);
    }
    seeds.swap(merged);
  }

  const double h = options.grid_step > 0 ? options.grid_step : L / 16;
  std::vector<double> grid_s;
  std::vector<char> grid_passage;
  std::vector<int> grid_stop;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    grid_s.push_back(seeds[i].s);
    grid_passage.push_back(seeds[i].passage);
    grid_stop.push_back(seeds[i].stop ? seeds[i].stop_node : -1);
    if (i + 1 < seeds.size()) {
      const double a = seeds[i].s, b = seeds[i + 1].s;
      const int k = int(std::ceil((b - a) / h));
      for (int j = 1; j < k; ++j) {
        grid_s.push_back(a + (b - a) * j / k);
        grid_passage.push_back(0);
        grid_stop.push_back(-1);
      }
    }
  }

  auto window_cap = [&](double s) {
    double c = kInf;
    for (const Window& wdw : windows)
      if (s >= wdw.lo - tol && s <= wdw.hi + tol) c = std::min(c, 2 * wdw.cap);
    return c;
  };
  auto cluster_contains = [&](double a, double b) {
    const double mid = 0.5 * (a + b);
    for (const Window& wdw : windows)
      if (mid > wdw.lo && mid < wdw.hi) return true;
    return false;
  };
  // Passage caps at the passages themselves (jump rule).
  auto passage_cap = [&](double s) {
    double c = kInf;
    for (const Window& wdw : windows)
      if (s >= wdw.lo + 4 * lim.T * wdw.cap - tol && s <= wdw.hi - 4 * lim.T * wdw.cap + tol) c = std::min(c, wdw.cap);
    return c;
  };

  auto make_point = [&](double s, bool passage, int stop_node, int base_seg_hint) {
    GridPoint g;
    g.s = s;
    g.stop = stop_node >= 0;
    g.stop_node = stop_node;
    if (passage || g.stop) {
      const int bl = base_segment_left(s), br = base_segment_right(s);
      ev.eval(s, -1, bl, g.left);
      ev.eval(s, +1, br, g.right);
      g.base_segment = br;
    } else {
      const int b = base_seg_hint >= 0 ? base_seg_hint : base_segment_right(s);
      ev.eval(s, 0, b, g.right);
      g.left = g.right;
      g.base_segment = b;
    }
    double xc = std::min(g.left.xcap, g.right.xcap);
    const double wc = std::min(window_cap(s), passage_cap(s));
    if (std::isfinite(wc)) xc = std::min(xc, wc * wc);
    if (g.stop || s <= 0 || s >= S) xc = 0;
    g.xcap = xc;
    return g;
  };

  std::vector<GridPoint> grid;
  grid.reserve(grid_s.size());
  for (std::size_t i = 0; i < grid_s.size(); ++i) {
    grid.push_back(make_point(grid_s[i], grid_passage[i], grid_stop[i], -1));
  }
  auto set_half = [&]() {
    for (std::size_t i = 0; i + 1 < grid.size(); ++i) grid[i].half_after = cluster_contains(grid[i].s, grid[i + 1].s);
  };
  set_half();

  std::vector<double> K, x;
  std::vector<Lin> cs;
  auto passes = [&]() {
    const std::size_t N = grid.size();
    K.assign(N, 0.0);
    x.assign(N, 0.0);
    K[N - 1] = 0;
    for (std::size_t i = N - 1; i-- > 0;) {
      interval_constraints(grid[i], grid[i + 1], K[i + 1], ev, cs);
      K[i] = max_feasible_x(cs, grid[i].xcap);
    }
    x[0] = 0;
    for (std::size_t i = 0; i + 1 < N; ++i) {
      interval_constraints(grid[i], grid[i + 1], K[i + 1], ev, cs);
      double hi = kInf;
      for (const Lin& l : cs)
        if (l.beta > 0) hi = std::min(hi, (l.c - l.alpha * x[i]) / l.beta);
      const double D = grid[i + 1].s - grid[i].s;
      double xn = x[i] + 2 * D * hi;
      xn = std::min(std::max(xn, 0.0), K[i + 1]);
      x[i + 1] = xn;
    }
  };
  passes();

  // --- midpoint refinement: split intervals whose midpoint breaks a limit.
  for (int round = 0; round < options.max_refinements; ++round) {
    std::vector<GridPoint> next;
    next.reserve(grid.size() * 2);
    bool split = false;
    Side mid;
    for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
      next.push_back(grid[i]);
      const double a = grid[i].s, b = grid[i + 1].s;
      const double D = b - a;
      if (D <= 1e-9 * L) continue;
      const double sm = 0.5 * (a + b);
      const double xm = 0.5 * (x[i] + x[i + 1]);
      const double u = (x[i + 1] - x[i]) / (2 * D);
      ev.eval(sm, 0, grid[i].base_segment, mid);
      bool bad = xm > mid.xcap / (keep * keep) * (1 + 1e-9);
      const double scale = grid[i].half_after ? 0.5 : 1.0;
      for (std::size_t q = 0; q < mid.fp.size() && !bad; ++q) {
        const double A = ev.accel_limit(int(q)) * scale / keep;
        if (std::isfinite(A) && std::abs(mid.fp[q] * u + mid.fpp[q] * xm) > A * (1 + 1e-9)) bad = true;
      }
      // Time-optimality: x is linear in s on an interval (constant s_ddot), so where the binding
      // limit changes inside it (an acceleration switch, a rate curve bending away) its middle
      // keeps below every limit. Such an interval is split too, down to L / 256, so that at
      // every instant some limit is within a few per cent of tight.
      if (!bad && D > L / 256) {
        double tight = mid.xcap > 0 && std::isfinite(mid.xcap) ? std::sqrt(std::max(xm, 0.0) / mid.xcap) : 0.0;
        for (std::size_t q = 0; q < mid.fp.size(); ++q) {
          const double A = ev.accel_limit(int(q)) * scale;
          if (std::isfinite(A) && A > 0) tight = std::max(tight, std::abs(mid.fp[q] * u + mid.fpp[q] * xm) / A);
        }
        bad = tight < kTightEnough;
      }
      if (bad) {
        split = true;
        GridPoint g = make_point(sm, false, -1, grid[i].base_segment);
        g.half_after = grid[i].half_after;
        next.push_back(std::move(g));
      }
    }
    next.push_back(grid.back());
    if (!split) break;
    grid.swap(next);
    passes();
  }

  // --- pieces
  Trajectory traj;
  traj.model_ = model;
  traj.limits_ = limits;
  double t = 0;
  const int j0 = model->pitch[0];
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    const GridPoint& g = grid[i];
    if (g.stop) {
      // Turn in place: from the heading of the segment before the node to the one after it.
      const int node = g.stop_node;
      const double dh = m.deflection(node);
      const double h0 = heading_of(m, node - 1);
      double rmax = std::min(lim.v_yaw, lim.v_joint);
      if (std::isfinite(lim.v_cable)) {
        // Largest |dL/dq_j0| over the turn (q_j0 sweeps from its value before to after).
        MotionWork& w = ev.w;
        motion_derivatives(m, g.s, +1, node, w);
        planar_joint_state(*model, heading_of(m, node), w);
        Eigen::VectorXd q = w.q;
        const double qa = q[j0] + dh;  // before the turn (heading h0)
        double jmax = 0;
        for (int k = 0; k <= 64; ++k) {
          q[j0] = qa - dh * k / 64.0;
          model->cables.jacobian(q, ev.J, ev.len);
          jmax = std::max(jmax, ev.J.col(j0).cwiseAbs().maxCoeff());
        }
        if (jmax > 0) rmax = std::min(rmax, lim.v_cable / (jmax * 1.01));
      }
      const double D = std::abs(dh);
      const double sg = dh >= 0 ? 1.0 : -1.0;
      const double a = lim.a_joint;
      auto push_turn = [&](double dur, double hs, double r0, double rdd) {
        if (!(dur > 0)) return;
        TrajectoryPiece p;
        p.t0 = t;
        p.s0 = g.s;
        p.turn = true;
        p.base_segment = node;
        p.h0 = hs;
        p.r0 = r0;
        p.rdd = rdd;
        traj.pieces_.push_back(p);
        t += dur;
      };
      if (D > 0) {
        if (!std::isfinite(rmax) && !std::isfinite(a)) {
          // no limit on the turn: it takes no time (the heading jumps)
        } else if (!std::isfinite(a)) {
          push_turn(D / rmax, h0, sg * rmax, 0);
        } else {
          const double rp = std::min(rmax, std::sqrt(D * a));
          const double ta = rp / a;
          const double cruise = (D - rp * rp / a) / rp;
          double hs = h0;
          push_turn(ta, hs, 0, sg * a);
          hs += sg * 0.5 * a * ta * ta;
          if (cruise > 1e-12 * ta) {
            push_turn(cruise, hs, sg * rp, 0);
            hs += sg * rp * cruise;
          }
          push_turn(ta, hs, sg * rp, -sg * a);
        }
      }
    }
    const GridPoint& b = grid[i + 1];
    const double D = b.s - g.s;
    const double v0 = std::sqrt(x[i]), v1 = std::sqrt(x[i + 1]);
    if (!(v0 + v1 > 0))
      raise("time_parameterize: the motion cannot move at s = ", g.s, " (every admissible speed is 0 there; a 90 degree corner?)");
    TrajectoryPiece p;
    p.t0 = t;
    p.s0 = g.s;
    p.sd0 = v0;
    p.sdd = (x[i + 1] - x[i]) / (2 * D);
    p.base_segment = g.base_segment;
    traj.pieces_.push_back(p);
    t += 2 * D / (v0 + v1);
  }
  traj.duration_ = t;
  traj.passages_.reserve(passages.size());
  for (const Passage& p : passages) traj.passages_.push_back(p.s);
  return traj;
}

template void detail::motion_derivatives<FollowTheLeaderd>(const FollowTheLeaderd&, double, int, int, detail::MotionWork&);

}  // namespace hrmplan
