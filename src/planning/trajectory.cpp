// Time-optimal trajectories from plans (planning/trajectory.hpp, formats.md "Trajectory").
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"

#include "hrmplan/core/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>

namespace hrmplan {

namespace detail {

struct TrajectoryModel {
  std::optional<FollowTheLeaderd> motion;   // a planar plan's motion
  std::optional<FollowTheLeader3d> motion3; // a 3-D plan's motion
  Hrmd arm;
  CableKinematicsd cables;
  PlanarRobot robot;
  std::string units;
  std::vector<int> pitch;   // pitch joint index of pair k
  std::vector<int> active;  // the joints that move: the pitch joints (planar), all (3-D)
  std::vector<Eigen::Vector3d> axis1, axis2;  // pair k's first and second axis at home
  double z0 = 0;            // 3-D: the base plane
  TrajectoryModel(Hrmd a, const PlanarRobot& r, std::string u)
      : arm(std::move(a)), cables(arm.cables(), arm.universal_joints()), robot(r), units(std::move(u)) {
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), my = -Eigen::Vector3d::UnitY();
    for (int k = 0; k < robot.links; ++k) {
      pitch.push_back(arm.pitch_joint(k));
      const bool yaw_first = arm.pair_order(k) == PairOrder::yaw_pitch;
      axis1.push_back(yaw_first ? z : my);
      axis2.push_back(yaw_first ? my : z);
    }
  }
  int dimension() const { return motion3 ? 3 : 2; }
};

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Refinement splits an interval whose midpoint has no limit at least this tight (of the
// margined limits): the profile is then time-optimal to within a few per cent everywhere.
constexpr double kTightEnough = 0.98;

double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// Wraps an angle to (-pi, pi].
double wrap(double a) {
  if (a > -M_PI && a <= M_PI) return a;  // remainder's quotient rounds to 0 there: a itself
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
  if (dim == 3 && w.local.rows() != p) w.local.resize(p, 3);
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
    double xb;
    Point q;
    if (!m.chord_behind_point(w.arc[k], xb, q)) m.chord_behind(w.arc[k]);  // throws the motion's message
    w.arc[k - 1] = xb;
    const int sg = (k == 1 && base_segment >= 0) ? base_segment : pick(xb);
    w.seg[k - 1] = sg;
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

template <class Motion>
double heading_of(const Motion& m, int seg) {
  const auto d = m.direction(seg);
  return std::atan2(d[1], d[0]);
}

// Least squares of a1 x + a2 y = b (3 equations, consistent for a rigid link: the residual is
// rounding); a pair at its gimbal lock (second angle +-90 degrees, a1 || a2) is regularised so the
// rates stay finite and the timing slows down there.
void solve_pair(const Eigen::Vector3d& a1, const Eigen::Vector3d& a2, const Eigen::Vector3d& b, double& x, double& y) {
  const double g11 = a1.squaredNorm(), g12 = a1.dot(a2), g22 = a2.squaredNorm();
  const double det = std::max(g11 * g22 - g12 * g12, 1e-12 * g11 * g22 + 1e-300);
  const double r1 = a1.dot(b), r2 = a2.dot(b);
  x = (g22 * r1 - g12 * r2) / det;
  y = (g11 * r2 - g12 * r1) / det;
}

// Arm joints of a 3-D motion state and their first two derivatives (file comment, "Dimensions").
// The joints are the model's backbone inverse of w.P in the base frame [Rz(heading), (P0.x,
// P0.y, z0)]. Their derivatives follow link by link: link k+1 (e = P_{k+1} - P_k) turns with the
// angular velocity Omega_k of its frame, de = Omega_k x e, and Omega_k = Omega_{k-1} + u1 q1' + u2
// q2' with u1, u2 the world axes of pair k; so (u1 x e) q1' + (u2 x e) q2' = de - Omega_{k-1} x e,
// and its derivative gives q''. Along s the base heading is constant (Omega_{-1} = 0) and de, dde
// come from w.dP, w.ddP; for a turn in place (`turn`: derivatives with respect to the heading)
// the backbone stays (de = dde = 0) and the base turns about +z (Omega_{-1} = z).
void spatial_joint_state(const TrajectoryModel& tm, double heading, bool turn, MotionWork& w) {
  const int n = tm.robot.links;
  const double c = std::cos(heading), sn = std::sin(heading);
  const double x0 = w.P(0, 0), y0 = w.P(0, 1);
  for (int k = 0; k <= n; ++k) {
    const double dx = w.P(k, 0) - x0, dy = w.P(k, 1) - y0;
    w.local(k, 0) = c * dx + sn * dy;
    w.local(k, 1) = -sn * dx + c * dy;
    w.local(k, 2) = w.P(k, 2) - tm.z0;
  }
  tm.arm.joints_from_backbone(w.local, w.q);
  Eigen::Matrix3d R = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d Om = Eigen::Vector3d::Zero();
  if (turn) Om.z() = 1;
  Eigen::Vector3d dOm = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const int j1 = 2 * k, j2 = 2 * k + 1;
    const Eigen::Vector3d e = (w.P.row(k + 1) - w.P.row(k)).transpose();
    Eigen::Vector3d de = Eigen::Vector3d::Zero(), dde = Eigen::Vector3d::Zero();
    if (!turn) {
      de = (w.dP.row(k + 1) - w.dP.row(k)).transpose();
      dde = (w.ddP.row(k + 1) - w.ddP.row(k)).transpose();
    }
    const Eigen::Matrix3d R1 = R * Eigen::AngleAxisd(w.q[j1], tm.axis1[std::size_t(k)]).toRotationMatrix();
    const Eigen::Vector3d u1 = R * tm.axis1[std::size_t(k)], u2 = R1 * tm.axis2[std::size_t(k)];
    const Eigen::Vector3d c1 = u1.cross(e), c2 = u2.cross(e);
    double d1, d2, dd1, dd2;
    solve_pair(c1, c2, de - Om.cross(e), d1, d2);
    const Eigen::Vector3d du1 = Om.cross(u1), du2 = (Om + u1 * d1).cross(u2);
    const Eigen::Vector3d rhs = dde - dOm.cross(e) - Om.cross(de) - (du1.cross(e) + u1.cross(de)) * d1 -
                                (du2.cross(e) + u2.cross(de)) * d2;
    solve_pair(c1, c2, rhs, dd1, dd2);
    dOm += du1 * d1 + u1 * dd1 + du2 * d2 + u2 * dd2;
    Om += u1 * d1 + u2 * d2;
    R = R1 * Eigen::AngleAxisd(w.q[j2], tm.axis2[std::size_t(k)]).toRotationMatrix();
    w.dq[j1] = d1;
    w.dq[j2] = d2;
    w.ddq[j1] = dd1;
    w.ddq[j2] = dd2;
  }
}

// The motion's backbone derivatives at s and the arm joints with theirs (w), with the base on
// `base_segment`; returns the base heading.
double joint_state(const TrajectoryModel& tm, double s, int side, int base_segment, MotionWork& w) {
  // (base_segment < 0: the one the motion picks from `side`.)
  if (tm.motion3) {
    motion_derivatives(*tm.motion3, s, side, base_segment, w);
    const double h = heading_of(*tm.motion3, base_segment >= 0 ? base_segment : int(w.seg[0]));
    spatial_joint_state(tm, h, false, w);
    return h;
  }
  motion_derivatives(*tm.motion, s, side, base_segment, w);
  const double h = heading_of(*tm.motion, base_segment >= 0 ? base_segment : int(w.seg[0]));
  planar_joint_state(tm, h, w);
  return h;
}

// The quantities a grid point carries, one side of it: for every accelerated quantity (tip,
// base, the arm joints) f' and f''; the rate cap on x = s_dot^2 from every rate limit. A view
// into a SidePool (fp null: not evaluated yet); an evaluated state never changes, so grid points
// and their halves share views freely.
struct Side {
  const double* fp = nullptr;   // [tip, base, joints...]
  const double* fpp = nullptr;  // the same order
  double xcap = kInf;
  double xcable = kInf;  // the cable limit's own cap on x (path states; kInf elsewhere)
  explicit operator bool() const { return fp != nullptr; }
};

// The storage of every state one timing evaluates, in blocks that never move: a grid holds
// thousands of them (points, both sides of passages, probes), without an allocation each.
class SidePool {
public:
  explicit SidePool(std::size_t quantities) : nq_(quantities) {}
  std::size_t quantities() const { return nq_; }
  // Room for one state: f' at [0, nq), f'' at [nq, 2 nq).
  double* take() {
    if (blocks_.empty() || used_ == kBlock) {
      blocks_.push_back(std::make_unique<double[]>(kBlock * 2 * nq_));
      used_ = 0;
    }
    return blocks_.back().get() + 2 * nq_ * used_++;
  }

private:
  static constexpr std::size_t kBlock = 256;
  std::size_t nq_, used_ = 0;
  std::vector<std::unique_ptr<double[]>> blocks_;
};

// The same for fixed-size objects: stable addresses, value-initialised, one allocation per block.
template <class T>
class BlockPool {
public:
  T* take() {
    if (blocks_.empty() || used_ == kBlock) {
      blocks_.push_back(std::make_unique<T[]>(kBlock));
      used_ = 0;
    }
    return &blocks_.back()[used_++];
  }

private:
  static constexpr std::size_t kBlock = 256;
  std::size_t used_ = 0;
  std::vector<std::unique_ptr<T[]>> blocks_;
};

// The refinement's evaluations inside an interval, at s + k D / 8 (k = 1..7).
using Probes = std::array<Side, 7>;

struct Limits {
  // Effective (margined) limits, infinity when absent. Order of accelerated quantities: tip,
  // base, joints (the same joint limit for all).
  double v_tip, a_tip, v_base, a_base, v_yaw, v_joint, a_joint, v_cable, T;
};

struct Evaluator {
  const TrajectoryModel& tm;
  const Limits& lim;
  MotionWork w;
  Eigen::VectorXd len, dlen;
  SidePool pool;
  std::size_t nq;  // accelerated quantities: tip, base, the active joints

  // check_bends(): the joint limit (with the readers' 1e-4 rad slack), the cable model's max bend,
  // and the angle below which neither can be reached on a pair (cos^2 of it above cos max_bend).
  double bend_qlim, bend_max, bend_plain;

  Evaluator(const TrajectoryModel& t, const Limits& l) : tm(t), lim(l), pool(2 + t.active.size()), nq(2 + t.active.size()) {
    len.resize(tm.cables.cables());
    dlen.resize(tm.cables.cables());
    bend_qlim = tm.robot.joint_limit + 1e-4;
    bend_max = tm.arm.cables().max_bend_angle();
    const double cm = std::cos(bend_max);
    bend_plain = std::min(bend_qlim, cm > 0 ? std::acos(std::sqrt(cm)) : 0.0);
    if (tm.dimension() == 2) bend_plain = std::min(bend_qlim, bend_max);
    bend_plain = std::nextafter(bend_plain, 0.0);
  }

  // The motion's state at s from one side, with the base on `base_segment`.
  Side eval(double s, int side, int base_segment) {
    joint_state(tm, s, side, base_segment, w);
    check_bends(s);
    const int na = int(tm.active.size());
    double* fp = pool.take();
    double* fpp = fp + nq;
    fp[0] = 1;
    fpp[0] = 0;
    fp[1] = w.lambda[0];
    fpp[1] = w.mu[0];
    for (int k = 0; k < na; ++k) {
      fp[2 + k] = w.dq[tm.active[std::size_t(k)]];
      fpp[2 + k] = w.ddq[tm.active[std::size_t(k)]];
    }
    double xc = lim.v_tip * lim.v_tip;
    auto cap = [&xc](double v, double f) {
      if (std::isfinite(v) && f != 0) xc = std::min(xc, (v / f) * (v / f));
    };
    cap(lim.v_base, w.lambda[0]);
    for (int k = 0; k < na; ++k) cap(lim.v_joint, fp[2 + k]);
    double xcable = kInf;
    if (std::isfinite(lim.v_cable)) {
      tm.cables.length_rates(w.q, w.dq, len, dlen);
      const double big = dlen.cwiseAbs().maxCoeff();
      if (big > 0) xcable = (lim.v_cable / big) * (lim.v_cable / big);
      xc = std::min(xc, xcable);
    }
    return {fp, fpp, xc, xcable};
  }

  double accel_limit(int i) const { return i == 0 ? lim.a_tip : i == 1 ? lim.a_base : lim.a_joint; }

  // Refuses a plan whose joints at this state leave the robot's joint limit (beyond its 1e-4 rad
  // reading slack), or bend a pair to the cable model's max_bend_angle() or beyond: there a
  // crossing's cable length passes through 0 and its rate jumps (the formula is not physical), and
  // above 90 degrees the follow-the-leader motion is not continuous either (scene.hpp), so no
  // timing could keep the rates. (Checked at every state the timing evaluates.)
  void check_bends(double s) const {
    const int pairs = tm.robot.links;
    // A pair bends by acos(cos q1 cos q2) >= max(|q1|, |q2|) (in the plane: |q| of its pitch), so
    // below `plain` on both angles neither limit can be reached and no cosine is needed.
    for (int k = 0; k < pairs; ++k) {
      const double q1 = w.q[2 * k], q2 = w.q[2 * k + 1];
      const double big = std::max(std::abs(q1), std::abs(q2));
      if (big < bend_plain) continue;
      const double c = std::cos(q1) * std::cos(q2);  // cos of the pair's bend
      if (big <= bend_qlim && (tm.dimension() == 2 ? big < bend_max : c > std::cos(bend_max))) continue;
      const double max_bend = bend_max;
      const int j = std::abs(q1) >= std::abs(q2) ? 2 * k : 2 * k + 1;
      raise("time_parameterize: the plan bends arm joint ", j, " to ", w.q[j], " rad (pair ", k, "'s bend ",
            std::acos(std::max(-1.0, std::min(1.0, c))), " rad) at tip arc s = ", s, "; the robot's joint_limit is ",
            bend_qlim - 1e-4, " and the cable model holds below a bend of ", max_bend,
            " rad: no timing can keep the limits of a motion beyond them (a reached plan keeps its joints within the limit)");
    }
  }
};

// A linear constraint alpha x + beta u <= c on (x = s_dot^2 at the interval start, u = s_ddot).
struct Lin {
  double alpha, beta, c;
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
  // The refinement's evaluations inside the interval that starts here (null: none yet), kept
  // across rounds: x changes from round to round, the motion's state does not, and when the
  // interval is split its halves inherit the states at their own eighth points.
  Probes* probes = nullptr;
  // x at both ends when the refinement last passed the interval that starts here (NaN: not yet).
  // Its checks are a function of those two and of states that do not change, so an interval
  // whose ends kept their x passes again and is not re-checked.
  double passed_x0 = std::numeric_limits<double>::quiet_NaN(), passed_x1 = passed_x0;
  // The passes' last results on the interval that starts here, to skip what cannot have changed
  // (NaN: none): the backward pass's K here is a function of the interval's constraints and of
  // the next point's K (memo_k_next -> memo_k); the forward pass's next x of this point's x and
  // that K (memo_x, memo_xk -> memo_x_next). Reset when the interval is split.
  double memo_k_next = std::numeric_limits<double>::quiet_NaN(), memo_k = memo_k_next;
  double memo_x = memo_k_next, memo_xk = memo_k_next, memo_x_next = memo_k_next;
};

// Halves an interval's probes at its new midpoint g: the left half (gi) gets the old k = 1..3 at
// its even eighths, the right half (g) the old k = 5..7; both halves are checked again.
void split_probes(GridPoint& gi, GridPoint& g, BlockPool<Probes>& pool) {
  const Probes& old = *gi.probes;
  Probes* left = pool.take();
  Probes* right = pool.take();
  for (std::size_t j = 1; j <= 3; ++j) {  // old k = j -> left 2j; old k = 4 + j -> right 2j
    (*left)[2 * j - 1] = old[j - 1];
    (*right)[2 * j - 1] = old[4 + j - 1];
  }
  g.probes = right;
  gi.probes = left;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  gi.passed_x0 = gi.passed_x1 = nan;
  gi.memo_k_next = gi.memo_k = gi.memo_x = gi.memo_xk = gi.memo_x_next = nan;
}

// Bitwise equality (a memo's inputs: -0 and 0 may not give the same bits downstream).
bool same_bits(double a, double b) {
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}


// Largest x in [0, xmax] for which some u satisfies all constraints (a 2-variable LP whose
// feasible x set is an interval from 0: g(x) = hi(x) - lo(x) is concave piecewise linear, so
// Newton steps from the right reach its root monotonically).
double max_feasible_x(const std::vector<Lin>& cs, double xmax) {
  for (const Lin& l : cs)
    if (l.beta == 0 && l.alpha > 0) xmax = std::min(xmax, l.c / l.alpha);
  if (!std::isfinite(xmax)) {
    // No rate cap here (no speed limit): start from the first power of two beyond the feasible
    // set, which the acceleration lines bound (Newton from infinity would give NaN).
    auto feasible = [&cs](double xq) {
      double hi = kInf, lo = -kInf;
      for (const Lin& l : cs) {
        if (l.beta > 0) hi = std::min(hi, (l.c - l.alpha * xq) / l.beta);
        else if (l.beta < 0) lo = std::max(lo, (l.c - l.alpha * xq) / l.beta);
      }
      return lo <= hi;
    };
    double xb = 1;
    for (int i = 0; i < 1000 && feasible(xb); ++i) xb *= 2;
    xmax = xb;
  }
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
  const double D = b.s - a.s;
  const double scale = a.half_after ? 0.5 : 1.0;
  const std::size_t nqty = ev.nq;
  cs.resize(4 * nqty + 2);  // (written in place: this runs for every pass that misses its memo)
  Lin* o = cs.data();
  for (std::size_t i = 0; i < nqty; ++i) {
    const double A = ev.accel_limit(int(i)) * scale;
    if (!std::isfinite(A)) continue;
    // start: f'_L u + f''_L x in [-A, A]
    const double f1 = a.right.fp[i], f2 = a.right.fpp[i];
    *o++ = {f2, f1, A};
    *o++ = {-f2, -f1, A};
    // end: f'_R u + f''_R (x + 2 D u)
    const double g1 = b.left.fp[i] + 2 * D * b.left.fpp[i], g2 = b.left.fpp[i];
    *o++ = {g2, g1, A};
    *o++ = {-g2, -g1, A};
  }
  *o++ = {1, 2 * D, K};   // x + 2 D u <= K
  *o++ = {-1, -2 * D, 0}; // x + 2 D u >= 0
  cs.resize(std::size_t(o - cs.data()));
}

// A TOPP over a turn in place in space: the heading's progress p in [0, D] takes the place of s
// (x = p_dot^2), with the states `side_at(p)` (f' and f'' of the joints with respect to p, the
// rate cap from the yaw, joint and cable limits), the path's interval constraints and passes on a
// grid over p, refined like the path's: an interval is split where its middle or quarter points
// break a limit beyond the check, or where its middle keeps more than 2 % below every limit.
// Returns the profile (p, x), x linear in p between its points (constant yaw acceleration).
template <class SideAt>
std::vector<std::pair<double, double>> turn_topp(double D, SideAt&& side_at, const Evaluator& ev, double check,
                                                 int rounds) {
  constexpr int kStart = 32;
  BlockPool<Probes> probe_pool;
  auto point = [&](double p, const Side& sd) {
    GridPoint g;
    g.s = p;
    g.left = g.right = sd;
    g.xcap = (p <= 0 || p >= D) ? 0.0 : sd.xcap;
    g.base_segment = 0;
    return g;
  };
  std::vector<GridPoint> pts, next;
  for (int k = 0; k <= kStart; ++k) {
    const double p = k == kStart ? D : D * k / kStart;
    pts.push_back(point(p, side_at(p)));
  }
  std::vector<double> K, x;
  std::vector<Lin> cons;
  auto passes = [&]() {
    const std::size_t N = pts.size();
    K.assign(N, 0.0);
    x.assign(N, 0.0);
    for (std::size_t i = N - 1; i-- > 0;) {
      interval_constraints(pts[i], pts[i + 1], K[i + 1], ev, cons);
      K[i] = max_feasible_x(cons, pts[i].xcap);
    }
    for (std::size_t i = 0; i + 1 < N; ++i) {
      interval_constraints(pts[i], pts[i + 1], K[i + 1], ev, cons);
      double hi = kInf;
      for (const Lin& l : cons)
        if (l.beta > 0) hi = std::min(hi, (l.c - l.alpha * x[i]) / l.beta);
      const double dp = pts[i + 1].s - pts[i].s;
      x[i + 1] = std::min(std::max(x[i] + 2 * dp * hi, 0.0), K[i + 1]);
    }
  };
  passes();
  for (int round = 0; round < rounds; ++round) {
    next.clear();
    bool split = false;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      GridPoint& gi = pts[i];
      const double a = gi.s, dp = pts[i + 1].s - a;
      if (dp <= 1e-9 * D || (gi.passed_x0 == x[i] && gi.passed_x1 == x[i + 1])) {
        next.push_back(gi);
        continue;
      }
      if (!gi.probes) gi.probes = probe_pool.take();
      Probes& pr = *gi.probes;
      auto probe = [&](int k) {  // at a + k dp / 8
        if (!pr[std::size_t(k - 1)]) pr[std::size_t(k - 1)] = side_at(a + k * dp / 8);
        return pr[std::size_t(k - 1)];
      };
      const double u = (x[i + 1] - x[i]) / (2 * dp);
      bool bad = false;
      for (int k : {4, 2, 6}) {
        const Side sd = probe(k);
        const double xq = x[i] + k * (x[i + 1] - x[i]) / 8;
        bad = xq > sd.xcap * check * check;
        for (std::size_t q = 0; q < ev.nq && !bad; ++q) {
          const double A = ev.accel_limit(int(q)) * check;
          bad = std::isfinite(A) && std::abs(sd.fp[q] * u + sd.fpp[q] * xq) > A;
        }
        if (bad) break;
      }
      if (!bad && dp > D / 512) {
        const Side mid = probe(4);
        const double xm = 0.5 * (x[i] + x[i + 1]);
        double tight = mid.xcap > 0 && std::isfinite(mid.xcap) ? std::sqrt(std::max(xm, 0.0) / mid.xcap) : 0.0;
        for (std::size_t q = 0; q < ev.nq; ++q) {
          const double A = ev.accel_limit(int(q));
          if (std::isfinite(A) && A > 0) tight = std::max(tight, std::abs(mid.fp[q] * u + mid.fpp[q] * xm) / A);
        }
        bad = tight < kTightEnough;
      }
      if (!bad) {
        gi.passed_x0 = x[i];
        gi.passed_x1 = x[i + 1];
        next.push_back(gi);
        continue;
      }
      split = true;
      GridPoint g = point(a + dp / 2, probe(4));
      split_probes(gi, g, probe_pool);
      next.push_back(gi);
      next.push_back(g);
    }
    next.push_back(pts.back());
    pts.swap(next);
    if (!split) break;
    passes();
  }
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < pts.size(); ++i) out.emplace_back(pts[i].s, x[i]);
  return out;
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
  for (const TrajectoryLimitKey& k : kTrajectoryLimitKeys) {
    const std::optional<double>& v = this->*k.field;
    if (v && !(std::isfinite(*v) && *v > 0)) return detail::concat("limits.", k.key, ": must be a finite number > 0, got ", *v);
  }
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
int Trajectory::dimension() const noexcept { return model_->dimension(); }
const FollowTheLeaderd& Trajectory::motion() const {
  if (!model_->motion) detail::raise("Trajectory::motion: a 3-D plan's trajectory (use motion3())");
  return *model_->motion;
}
const FollowTheLeader3d& Trajectory::motion3() const {
  if (!model_->motion3) detail::raise("Trajectory::motion3: a planar plan's trajectory (use motion())");
  return *model_->motion3;
}

// ------------------------------------------------------------------ sampling

namespace {
// Sizes a sample (once) and returns t clamped to [0, duration]. A NaN time is refused: clamped it
// would be the start pose, a jump back that a control loop fed a bad clock must not command.
double prepare_sample(TrajectorySample& out, Eigen::Index nq, Eigen::Index m, double t, double duration) {
  if (t != t) detail::raise<InvalidArgument>("sample: t is NaN (a time in [0, duration = ", duration, "] s was expected)");
  if (out.arm_joints.size() != nq) out.arm_joints.resize(nq);
  if (out.arm_joint_rates.size() != nq) out.arm_joint_rates.resize(nq);
  if (out.cable_lengths.size() != m) out.cable_lengths.resize(m);
  if (out.cable_rates.size() != m) out.cable_rates.resize(m);
  if (!(t >= 0)) return 0;
  return std::min(t, duration);
}
}  // namespace

void Trajectory::sample(double t, TrajectorySample& out) const {
  const detail::TrajectoryModel& tm = *model_;
  t = prepare_sample(out, 2 * tm.robot.links, tm.cables.cables(), t, duration_);
  // The last piece starting at or before t.
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                             [](double v, const detail::TrajectoryPiece& p) { return v < p.t0; });
  const std::size_t idx = it == pieces_.begin() ? 0 : std::size_t(it - pieces_.begin()) - 1;
  const detail::TrajectoryPiece& p = pieces_[idx];
  const double s_end = idx + 1 < pieces_.size() ? pieces_[idx + 1].s0 : (tm.motion3 ? tm.motion3->length() : tm.motion->length());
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
    // From the right, but within the motion's node tolerance (1e-9 L) before the piece's end from
    // the left: a point that reaches a node at the end (a passage, a stop, the motion's end) is
    // still on its segment there, and side +1 would take the next one's derivatives (the base
    // speed at the last samples before a stop then changed by 1.24 x acceleration x period).
    const double L = tm.robot.link_length;
    const int side = (s > p.s0 && s >= s_end - 1e-9 * L) ? -1 : +1;
    const double h = detail::joint_state(tm, s, side, p.base_segment, w);
    out.base << w.P(0, 0), w.P(0, 1), h;
    out.base_velocity << w.lambda[0] * sd, 0.0;
    out.arm_joints = w.q;
    out.arm_joint_rates = w.dq * sd;
  } else if (tm.motion3) {
    // A turn in place in space: the joints of the (fixed) backbone in the turning base frame, their
    // rates the heading derivatives times the yaw rate.
    out.s = p.s0;
    out.s_dot = 0;
    out.s_ddot = 0;
    detail::motion_derivatives(*tm.motion3, p.s0, +1, p.base_segment, w);
    const double h = p.h0 + tau * (p.r0 + 0.5 * p.rdd * tau);
    const double r = p.r0 + p.rdd * tau;
    detail::spatial_joint_state(tm, h, true, w);
    out.base << w.P(0, 0), w.P(0, 1), detail::wrap(h);
    out.base_velocity << 0.0, r;
    out.arm_joints = w.q;
    out.arm_joint_rates = w.dq * r;
  } else {
    out.s = p.s0;
    out.s_dot = 0;
    out.s_ddot = 0;
    detail::motion_derivatives(*tm.motion, p.s0, +1, p.base_segment, w);
    const double h_new = detail::heading_of(*tm.motion, p.base_segment);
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
  tm.cables.length_rates(out.arm_joints, out.arm_joint_rates, out.cable_lengths, out.cable_rates);
}

TrajectorySample Trajectory::sample(double t) const {
  TrajectorySample s;
  sample(t, s);
  return s;
}

std::size_t Trajectory::sample_count() const noexcept {
  const double T = limits_.control_period;
  const double n = std::floor(duration_ / T);
  if (!(n < 1e15)) return std::numeric_limits<std::size_t>::max();  // k below stays an exact integer
  std::size_t c = 1;  // the duration
  for (double k = std::max(0.0, n - 2); k <= n; ++k)
    if (k * T < duration_ - 1e-9 * T) c = std::size_t(k) + 2;  // 0 .. k and the duration
  return c;
}

std::vector<double> Trajectory::sample_times(std::size_t max_samples) const {
  const double T = limits_.control_period;
  const std::size_t count = sample_count();
  if (count > max_samples)
    detail::raise<InvalidArgument>("the trajectory lasts ", duration_, " s: ", count == std::numeric_limits<std::size_t>::max() ? std::string("more than 10^15") : std::to_string(count),
                                   " samples at the control period ", T, " s, more than max_samples = ", max_samples,
                                   " (raise it, use a longer control period, or sample(t) in the control loop; "
                                   "limits far below the defaults, or in the wrong unit, make such durations)");
  std::vector<double> ts;
  ts.reserve(count);
  const auto n = static_cast<long long>(std::floor(duration_ / T));
  for (long long k = 0; k <= n; ++k) {
    const double t = double(k) * T;
    if (t < duration_ - 1e-9 * T) ts.push_back(t);
  }
  ts.push_back(duration_);
  return ts;
}

TrajectoryRecord Trajectory::record(std::size_t max_samples) const {
  const std::vector<double> ts = sample_times(max_samples);
  TrajectoryRecord r;
  r.units = model_->units;
  r.robot = model_->robot;
  r.limits = limits_;
  r.duration = duration_;
  r.samples.resize(ts.size());
  TrajectorySample work;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    sample(ts[i], work);
    r.samples[i] = work;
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

// The time-optimal profile of a planar turn in place over its progress p in [0, D], where
// x = r^2 (r the yaw rate) is bounded by a cap X(p) and |dx/dp| <= 2a (the turn's joint
// acceleration), with x = 0 at both ends (when a is finite). X is known at the samples P and
// taken as linear between them (the turn code refines the samples where the profile rides the
// cap, then lowers any chord that passes the cap). The largest admissible x is then the lower envelope of X and of the cones
// 2a|p - p'| from every sample and from the ends: a forward pass F_k = min(X_k, F_{k-1} + 2a dp)
// and a backward pass B_k, and on each interval the least of three lines (the chord of X, the
// forward cone from its start, the backward cone from its end). Returns that envelope's
// breakpoints (p, x), from 0 to D.
class TurnProfile {
public:
  TurnProfile(const std::vector<double>& P, const std::vector<double>& X, double a) : P_(P), X_(X), a_(a) {
    const std::size_t n = P.size();
    F_.assign(n, 0.0);
    B_.assign(n, 0.0);
    const bool cone = std::isfinite(a);
    F_[0] = cone ? 0.0 : X[0];
    for (std::size_t k = 1; k < n; ++k) F_[k] = cone ? std::min(X[k], F_[k - 1] + 2 * a * (P[k] - P[k - 1])) : X[k];
    B_[n - 1] = cone ? 0.0 : X[n - 1];
    for (std::size_t k = n - 1; k-- > 0;) B_[k] = cone ? std::min(X[k], B_[k + 1] + 2 * a * (P[k + 1] - P[k])) : X[k];
  }
  // x at p in interval k ([P_k, P_{k+1}]).
  double at(std::size_t k, double p) const {
    const double h = P_[k + 1] - P_[k];
    const double t = h > 0 ? (p - P_[k]) / h : 0.0;
    const double x0 = X_[k], x1 = X_[k + 1];
    // (an infinite cap: no rate limit there; the chord is the finite end's)
    double x = x0 == x1 ? x0 : !std::isfinite(x0) || !std::isfinite(x1) ? std::min(x0, x1) : x0 + t * (x1 - x0);
    if (std::isfinite(a_)) x = std::min({x, F_[k] + 2 * a_ * (p - P_[k]), B_[k + 1] + 2 * a_ * (P_[k + 1] - p)});
    return x;
  }
  // Where two of interval k's lines cross inside it (at most three, sorted); returns how many.
  int cuts(std::size_t k, double* out) const {
    const double p0 = P_[k], p1 = P_[k + 1], h = p1 - p0;
    int nc = 0;
    if (!(h > 0) || !std::isfinite(a_)) return 0;
    // Lines in p: chord X_k + m (p - p0); forward F_k + 2a (p - p0); backward B_{k+1} + 2a (p1 - p).
    const double m = (X_[k + 1] - X_[k]) / h;
    auto cut = [&](double pc) {
      if (pc > p0 && pc < p1) out[nc++] = pc;
    };
    if (2 * a_ != m) cut(p0 + (X_[k] - F_[k]) / (2 * a_ - m));              // chord = forward
    cut(p0 + (B_[k + 1] + 2 * a_ * h - X_[k]) / (m + 2 * a_));              // chord = backward
    cut(p0 + (B_[k + 1] + 2 * a_ * h - F_[k]) / (4 * a_));                  // forward = backward
    for (int i = 1; i < nc; ++i)
      for (int j = i; j > 0 && out[j] < out[j - 1]; --j) std::swap(out[j], out[j - 1]);
    return nc;
  }
  // Does the profile run on interval k's chord anywhere (its ends, its middle, its cuts)?
  bool on_chord(std::size_t k) const {
    const double p0 = P_[k], p1 = P_[k + 1];
    double pts[6] = {p0, p1, 0.5 * (p0 + p1)};
    const int n = 3 + cuts(k, pts + 3);
    for (int i = 0; i < n; ++i) {
      const double t = p1 > p0 ? (pts[i] - p0) / (p1 - p0) : 0.0;
      const double chord = X_[k] == X_[k + 1] ? X_[k] : X_[k] + t * (X_[k + 1] - X_[k]);
      if (at(k, pts[i]) >= chord * (1 - 1e-12)) return true;
    }
    return false;
  }
  // The breakpoints: the samples and, inside each interval, where two of its lines cross.
  std::vector<std::pair<double, double>> breakpoints() const {
    std::vector<std::pair<double, double>> out;
    const std::size_t n = P_.size();
    for (std::size_t k = 0; k + 1 < n; ++k) {
      out.emplace_back(P_[k], at(k, P_[k]));
      double c[3];
      const int nc = cuts(k, c);
      for (int i = 0; i < nc; ++i) out.emplace_back(c[i], at(k, c[i]));
    }
    out.emplace_back(P_[n - 1], at(n - 2, P_[n - 1]));
    return out;
  }

private:
  const std::vector<double>& P_;
  const std::vector<double>& X_;
  double a_;
  std::vector<double> F_, B_;
};

// The checks both dimensions share, before the motion is built.
template <class AnyPlan>
void check_timing_input(const AnyPlan& plan, const std::string& units, const TrajectoryLimits& limits,
                        const TrajectoryOptions& options) {
  using detail::raise;
  if (plan.status != PlanStatus::reached)
    raise("time_parameterize: the plan has status \"failed\" (", plan.message.empty() ? "no message" : plan.message,
          "): only a reached plan can be timed");
  limits.validate(units);
  // Where the arm slides along a straight stretch its joints and cables stand still: only a tip
  // or base limit bounds s_dot there (else that stretch would take no time).
  if (!limits.tip_speed && !limits.tip_acceleration && !limits.base_speed && !limits.base_acceleration)
    raise("time_parameterize: the limits give none of tip_speed, tip_acceleration, base_speed and base_acceleration: "
          "where the arm slides along a straight stretch its joints and cables stand still, so nothing would bound "
          "its speed there; give at least one of them");
  if (!(options.margin >= 0 && options.margin < 0.1))
    raise("TrajectoryOptions.margin: must be in [0, 0.1), got ", options.margin);
  if (options.max_refinements < 0) raise("TrajectoryOptions.max_refinements: must be >= 0, got ", options.max_refinements);
  if (!std::isfinite(options.grid_step)) raise("TrajectoryOptions.grid_step: must be finite, got ", options.grid_step);
  const int n = plan.robot.links;
  if (plan.path.rows() <= n + 1)
    raise("time_parameterize: the plan's path has only the start backbone (", plan.path.rows(),
          " points, links + 1 = ", n + 1, "): a plan without motion cannot be timed");
}

}  // namespace

namespace detail {

struct TrajectoryBuilder {
  template <class Motion>
  static Trajectory timing(std::shared_ptr<TrajectoryModel> model, const Motion& m, const TrajectoryLimits& limits,
                           const TrajectoryOptions& options);
};

template <class Motion>
Trajectory TrajectoryBuilder::timing(std::shared_ptr<TrajectoryModel> model, const Motion& m,
                                     const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  const int n = model->robot.links;
  const double S = m.length();
  const double L = m.link_length();
  if (!(S > 1e-12 * L)) raise("time_parameterize: the plan's tip travel is ", S, ": a plan without motion cannot be timed");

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
  (void)base_seg_at;

  // Both sides of each (non-stop) passage, evaluated once for the jump clusters and kept for the
  // grid. (A side evaluated with the base's segment left free picks the segment that side's
  // base_segment_left/right would give: the same state, bit for bit.)
  struct PassageSides {
    double s;
    Side left, right;
    int base_right;
  };
  std::vector<PassageSides> passage_sides;  // sorted by s (the seeds are)

  // Jump clusters (non-stop passages): cap on s_dot so that each accelerated quantity's summed
  // jumps are <= half its limit x period, and the window where the acceleration limits halve.
  // The window reaches 4 T cap beyond the cluster's first and last passage (the distance of four
  // periods at twice the cap), and at least 2 tol: the seeds merge within tol, and an edge merged
  // into its passage took the passage's place (a near-singular cluster's cap of 3e-6 mm/s gave a
  // window of 1e-8 mm, its jump then fell inside an interval and broke the rule by 1.23 x a T).
  struct Window {
    double lo, hi, cap;  // cap on s_dot within [lo, hi]
    double first, last;  // the cluster's passages (the cap itself holds there)
  };
  auto window_of = [&](double first, double last, double cc) {
    const double reach = std::max(4 * lim.T * cc, 2 * tol);
    return Window{first - reach, last + reach, cc, first, last};
  };
  std::vector<Window> windows;
  {
    const int nqty = 2 + int(model->active.size());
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
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const Seed& sd = seeds[i];
      if (!sd.passage || sd.stop) continue;
      const Side l = ev.eval(sd.s, -1, -1);
      const Side r = ev.eval(sd.s, +1, -1);
      passage_sides.push_back({sd.s, l, r, int(ev.w.seg[0])});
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
        windows.push_back(window_of(first, last, cluster_cap()));
      }
      open = true;
      first = last = sd.s;
      jump_sum = jumps;
      vcap = std::min(l.xcap, r.xcap);
    }
    if (open) windows.push_back(window_of(first, last, cluster_cap()));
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
        // (A passage keeps its place: a window edge or an end within tol of it does not move it.)
        if (sd.passage && !merged.back().passage && merged.back().s > 0) merged.back().s = sd.s;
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
      if (s >= wdw.first - tol && s <= wdw.last + tol) c = std::min(c, wdw.cap);
    return c;
  };

  auto make_point = [&](double s, bool passage, int stop_node, int base_seg_hint, const Side* known = nullptr) {
    GridPoint g;
    g.s = s;
    g.stop = stop_node >= 0;
    g.stop_node = stop_node;
    if (passage || g.stop) {
      const auto it = std::lower_bound(passage_sides.begin(), passage_sides.end(), s,
                                       [](const PassageSides& p, double v) { return p.s < v; });
      if (it != passage_sides.end() && it->s == s) {
        g.left = it->left;
        g.right = it->right;
        g.base_segment = it->base_right;
      } else {
        g.left = ev.eval(s, -1, -1);
        g.right = ev.eval(s, +1, -1);
        g.base_segment = int(ev.w.seg[0]);
      }
    } else if (s >= S - tol || s <= tol) {
      // The ends, one-sided: the motion's derivatives jump there when its points sit on bent
      // nodes (a path that ends with its last links on bends), and only the inner side counts.
      g.right = ev.eval(s, s <= tol ? +1 : -1, -1);
      g.left = g.right;
      g.base_segment = int(ev.w.seg[0]);
    } else if (known || base_seg_hint >= 0) {
      const int b = base_seg_hint >= 0 ? base_seg_hint : base_segment_right(s);
      g.right = known ? *known : ev.eval(s, 0, b);
      g.left = g.right;
      g.base_segment = b;
    } else {
      // Away from passages: the state from the right with the base's segment free is the
      // two-sided one (side 0, the base on base_segment_right) whenever no point's segment
      // depended on the side, which holds unless a point lies within 1e-9 L of a node.
      g.right = ev.eval(s, +1, -1);
      g.base_segment = int(ev.w.seg[0]);
      bool one_way = true;
      for (Eigen::Index k = 0; k < ev.w.seg.size() && one_way; ++k) one_way = ev.w.seg[k] == m.segment_at(ev.w.arc[k]);
      if (!one_way) g.right = ev.eval(s, 0, g.base_segment);
      g.left = g.right;
    }
    double xc = std::min(g.left.xcap, g.right.xcap);
    const double wc = std::min(window_cap(s), passage_cap(s));
    if (std::isfinite(wc)) xc = std::min(xc, wc * wc);
    if (g.stop || s <= 0 || s >= S) xc = 0;
    g.xcap = xc;
    return g;
  };

  // Refinement grows the grid about fivefold (splits near the passages): room for eight times
  // the seeds in both buffers, so no round moves the points again.
  std::vector<GridPoint> grid, next;
  grid.reserve(8 * grid_s.size());
  next.reserve(8 * grid_s.size());
  for (std::size_t i = 0; i < grid_s.size(); ++i) {
    grid.push_back(make_point(grid_s[i], grid_passage[i], grid_stop[i], -1));
  }
  auto set_half = [&]() {
    for (std::size_t i = 0; i + 1 < grid.size(); ++i) grid[i].half_after = cluster_contains(grid[i].s, grid[i + 1].s);
  };
  set_half();

  std::vector<double> K, x;
  // (Built when needed: the passes' memos skip most intervals.)
  std::vector<Lin> cons;
  auto constraints_of = [&](std::size_t i, double Kn) -> const std::vector<Lin>& {
    interval_constraints(grid[i], grid[i + 1], Kn, ev, cons);
    return cons;
  };
  BlockPool<Probes> probe_pool;
  auto passes = [&]() {
    const std::size_t N = grid.size();
    K.assign(N, 0.0);
    x.assign(N, 0.0);
    K[N - 1] = 0;
    for (std::size_t i = N - 1; i-- > 0;) {
      GridPoint& g = grid[i];
      if (same_bits(g.memo_k_next, K[i + 1])) {
        K[i] = g.memo_k;
        continue;
      }
      K[i] = max_feasible_x(constraints_of(i, K[i + 1]), g.xcap);
      g.memo_k_next = K[i + 1];
      g.memo_k = K[i];
    }
    x[0] = 0;
    for (std::size_t i = 0; i + 1 < N; ++i) {
      GridPoint& g = grid[i];
      if (same_bits(g.memo_x, x[i]) && same_bits(g.memo_xk, K[i + 1])) {
        x[i + 1] = g.memo_x_next;
        continue;
      }
      const std::vector<Lin>& cs = constraints_of(i, K[i + 1]);
      double hi = kInf;
      for (const Lin& l : cs)
        if (l.beta > 0) hi = std::min(hi, (l.c - l.alpha * x[i]) / l.beta);
      const double D = grid[i + 1].s - g.s;
      double xn = x[i] + 2 * D * hi;
      xn = std::min(std::max(xn, 0.0), K[i + 1]);
      x[i + 1] = xn;
      g.memo_x = x[i];
      g.memo_xk = K[i + 1];
      g.memo_x_next = xn;
    }
  };
  passes();

  // --- midpoint refinement: split intervals whose midpoint breaks a limit. In space the joint
  // rates (the backbone inverse, coupled through the links' roll) bend sharply enough between
  // the midpoint and the ends to need the thorough check below (eighth points, cap riding).
  const bool thorough = model->dimension() == 3;
  // After max_refinements rounds, up to 16 more check the intervals again and, where
  // one still breaks a limit, lower the caps at its ends 1 % below their x (no more splits):
  // near a passage where a rate cap falls steeply (a link almost square to the segment behind
  // it) the 12 rounds could end with intervals of L / 65536 still 2e-4 over a cable limit.
  // (None when max_refinements is 0: the grid as it is, unchecked.)
  const int repair_rounds = options.max_refinements > 0 ? 16 : 0;
  for (int round = 0; round < options.max_refinements + repair_rounds; ++round) {
    const bool repair = round >= options.max_refinements;
    next.clear();
    next.reserve(grid.size() * 2);
    bool split = false;
    for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
      GridPoint& gi = grid[i];
      const double a = gi.s, b = grid[i + 1].s;
      const double D = b - a;
      if (D <= 1e-9 * L || (gi.passed_x0 == x[i] && gi.passed_x1 == x[i + 1])) {
        next.push_back(std::move(gi));
        continue;
      }
      if (!gi.probes) gi.probes = probe_pool.take();
      Probes& probes = *gi.probes;
      auto probe_at = [&](int k) -> Side {
        Side& o = probes[std::size_t(k - 1)];
        if (!o) o = ev.eval(a + k * D / 8, 0, gi.base_segment);
        return o;
      };
      const double sm = a + 4 * D / 8;
      const double xm = 0.5 * (x[i] + x[i + 1]);
      const double u = (x[i + 1] - x[i]) / (2 * D);
      const double scale = grid[i].half_after ? 0.5 : 1.0;
      // The checks flag a state halfway into the margin (the profile rides the margined limits),
      // so that a peak between the checked points has half the margin to stay within the limit.
      const double check = (1 - 0.5 * options.margin) / keep + 1e-12;
      // Does the evaluated state `sd` at x = s_dot^2 = xq break a limit (beyond the margin)?
      auto breaks = [&](const Side& sd, double xq) {
        if (xq > sd.xcap * (check * check)) return true;
        for (std::size_t q = 0; q < ev.nq; ++q) {
          const double A = ev.accel_limit(int(q)) * scale * check;
          if (std::isfinite(A) && std::abs(sd.fp[q] * u + sd.fpp[q] * xq) > A) return true;
        }
        return false;
      };
      const Side mid = probe_at(4);
      bool bad = breaks(mid, xm);
      // Between the midpoint and the ends a rate can peak where neither shows it (a joint rate
      // that rises steeply near a sharp corner in space). In space, on a long interval (over
      // L / 256) the eighth points are evaluated too; on every interval the cubic Hermite of each f' from its
      // values and slopes (f'') at the two ends, and that Hermite's derivative for f'', must keep
      // the eighth points within the base and joint limits.
      if (!bad && thorough && D > L / 256) {
        // (A long interval that rides a rate cap at one of them is split as well: x is linear
        // in s on it, the cap curved, and between the points the chord can cross the cap.)
        const double riding = 0.998 * check * check;
        bool rides = xm >= mid.xcap * riding;
        for (int k : {2, 6, 1, 3, 5, 7}) {
          const double xq = x[i] + k * (x[i + 1] - x[i]) / 8;
          const Side probe = probe_at(k);
          rides |= xq >= probe.xcap * riding;
          if ((bad = breaks(probe, xq))) break;
        }
        bad |= rides;
      }
      // In the plane the cable rates have no Hermite check (their f'' would need the cable
      // Jacobian's derivative): where a cable runs within 80 % of its limit at an end or the
      // midpoint, the quarter and eighth points are evaluated and checked as well (a cable rate
      // peaking between the checked points broke its limit by 1.3 % on a long decelerating piece).
      if (!bad && !thorough && std::isfinite(lim.v_cable)) {
        constexpr double kNear = 0.8 * 0.8;
        const bool near = x[i] >= gi.right.xcable * kNear || x[i + 1] >= grid[i + 1].left.xcable * kNear ||
                          xm >= mid.xcable * kNear;
        if (near) {
          // (As in space, a long interval that rides the cable cap at an end or a probe is split
          // too: x is linear on it, the cap curved, and the chord can cross the cap between them.)
          const double riding = 0.998 * check * check;
          bool rides = x[i] >= gi.right.xcable * riding || x[i + 1] >= grid[i + 1].left.xcable * riding ||
                       xm >= mid.xcable * riding;
          for (int k : {2, 6, 1, 3, 5, 7}) {
            const double xq = x[i] + k * (x[i + 1] - x[i]) / 8;
            const Side probe = probe_at(k);
            rides |= xq >= probe.xcable * riding;
            if ((bad = breaks(probe, xq))) break;
          }
          bad |= rides && !repair && D > L / 256;
        }
      }
      // The Hermite checks below trust a cubic of each f' between the ends. Near a near-singular
      // passage (a link almost square to the segment behind it) f' bends too sharply for it, and a
      // joint rate peaked 3 % over its limit between checked points (a planner plan). The midpoint
      // is evaluated anyway: where the cubic misses a base or joint f' there by more than 1e-3 of
      // the rate limit, the eighth points are evaluated and checked exactly as well.
      if (!bad) {
        const Side& l = gi.right;
        const Side& r = grid[i + 1].left;
        const double sx = std::sqrt(std::max(xm, 0.0));
        bool poor = false;
        for (std::size_t q = 1; q < ev.nq && !poor; ++q) {
          const double V = q == 1 ? lim.v_base : lim.v_joint;
          if (!std::isfinite(V)) continue;
          const double fh = 0.5 * (l.fp[q] + r.fp[q]) + 0.125 * D * (l.fpp[q] - r.fpp[q]);
          poor = std::abs(fh - mid.fp[q]) * sx > 1e-3 * V;
        }
        if (poor)
          for (int k : {2, 6, 1, 3, 5, 7})
            if ((bad = breaks(probe_at(k), x[i] + k * (x[i + 1] - x[i]) / 8))) break;
      }
      // A base or joint rate that rides its cap at an end and still rises into the interval (the
      // cap falls faster than the chord there: an L / 256 interval before a near-singular passage
      // peaked 3e-4 over the joint rate at 1/16 of it, between the end and the first checked
      // point). Where the rate's slope at an end would carry it past the check within an eighth,
      // the eighth point next to that end is evaluated, and the cubic Hermite of
      // g = (f' s_dot / V)^2 (exact values and s-derivatives at both) must keep within the check
      // between them. (Arithmetic everywhere else: the slope is f' f'' x + f'^2 u at the end.)
      if (!bad) {
        const double c2 = check * check, h = D / 8;
        for (int end = 0; end < 2 && !bad; ++end) {
          const Side& e = end == 0 ? gi.right : grid[i + 1].left;
          const double xe = end == 0 ? x[i] : x[i + 1];
          bool rising = false;
          for (std::size_t q = 1; q < ev.nq && !rising; ++q) {
            const double V = q == 1 ? lim.v_base : lim.v_joint;
            if (!std::isfinite(V)) continue;
            const double g = e.fp[q] * e.fp[q] * xe / (V * V);
            const double dg = 2 * e.fp[q] * (e.fpp[q] * xe + e.fp[q] * u) / (V * V);
            rising = g + (end == 0 ? dg : -dg) * h > c2;
          }
          if (!rising) continue;
          const int k = end == 0 ? 1 : 7;
          const Side p = probe_at(k);
          const double xp = x[i] + k * (x[i + 1] - x[i]) / 8;
          // the sub-interval [sa, sa + h]: A at its start, B at its end
          const Side& A = end == 0 ? e : p;
          const Side& B = end == 0 ? p : e;
          const double xa = end == 0 ? xe : xp, xb = end == 0 ? xp : xe;
          for (std::size_t q = 1; q < ev.nq && !bad; ++q) {
            const double V = q == 1 ? lim.v_base : lim.v_joint;
            if (!std::isfinite(V)) continue;
            const double iv = 1 / (V * V);
            const double ga = A.fp[q] * A.fp[q] * xa * iv, gb = B.fp[q] * B.fp[q] * xb * iv;
            const double da = 2 * A.fp[q] * (A.fpp[q] * xa + A.fp[q] * u) * iv;
            const double db = 2 * B.fp[q] * (B.fpp[q] * xb + B.fp[q] * u) * iv;
            for (int j = 1; j < 8 && !bad; ++j) {
              const double tq = j / 8.0, t2 = tq * tq, t3 = t2 * tq;
              const double G = (2 * t3 - 3 * t2 + 1) * ga + (t3 - 2 * t2 + tq) * h * da + (-2 * t3 + 3 * t2) * gb +
                               (t3 - t2) * h * db;
              bad = G > c2;
            }
          }
        }
      }
      for (double tq : {0.125, 0.25, 0.375, 0.625, 0.75, 0.875}) {
        if (bad) break;
        const double xq = x[i] + tq * (x[i + 1] - x[i]);
        const double t2 = tq * tq, t3 = t2 * tq;
        const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + tq, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        const double g00 = 6 * t2 - 6 * tq, g10 = 3 * t2 - 4 * tq + 1, g01 = -6 * t2 + 6 * tq, g11 = 3 * t2 - 2 * tq;
        const Side& l = gi.right;
        const Side& r = grid[i + 1].left;
        for (std::size_t q = 1; q < ev.nq && !bad; ++q) {
          const double V = (q == 1 ? lim.v_base : lim.v_joint) * check;
          const double f = h00 * l.fp[q] + h10 * D * l.fpp[q] + h01 * r.fp[q] + h11 * D * r.fpp[q];
          if (std::isfinite(V)) bad = f * f * xq > V * V;
          const double A = ev.accel_limit(int(q)) * scale * check;
          if (!bad && std::isfinite(A)) {
            const double fd = (g00 * l.fp[q] + g01 * r.fp[q]) / D + g10 * l.fpp[q] + g11 * r.fpp[q];
            bad = std::abs(f * u + fd * xq) > A;
          }
        }
      }
      // Time-optimality: x is linear in s on an interval (constant s_ddot), so where the binding
      // limit changes inside it (an acceleration switch, a rate curve bending away) its middle
      // keeps below every limit. Such an interval is split too, down to L / 256, so that at
      // every instant some limit is within a few per cent of tight.
      if (!bad && !repair && D > L / 256) {
        double tight = mid.xcap > 0 && std::isfinite(mid.xcap) ? std::sqrt(std::max(xm, 0.0) / mid.xcap) : 0.0;
        for (std::size_t q = 0; q < ev.nq; ++q) {
          const double A = ev.accel_limit(int(q)) * scale;
          if (std::isfinite(A) && A > 0) tight = std::max(tight, std::abs(mid.fp[q] * u + mid.fpp[q] * xm) / A);
        }
        bad = tight < kTightEnough;
      }
      if (bad && repair) {
        // Not split again (the grid would double where a cap falls steeply): the interval's two
        // ends are capped 1 % below their x, and the passes run again.
        split = true;
        const double nan = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t e : {i, i + 1}) {
          GridPoint& ge = grid[e];
          ge.xcap = std::min(ge.xcap, 0.99 * x[e]);
          ge.memo_k_next = ge.memo_k = nan;
        }
        next.push_back(std::move(gi));
      } else if (bad) {
        split = true;
        GridPoint g = make_point(sm, false, -1, gi.base_segment, &mid);
        g.half_after = gi.half_after;
        split_probes(gi, g, probe_pool);  // the interval is [a, sm] now
        next.push_back(std::move(gi));
        next.push_back(std::move(g));
      } else {
        gi.passed_x0 = x[i];
        gi.passed_x1 = x[i + 1];
        next.push_back(std::move(gi));
      }
    }
    next.push_back(std::move(grid.back()));
    grid.swap(next);  // (the points were moved: the grid is `next` now, split or not)
    if (!split) break;
    passes();
  }

  // --- pieces
  Trajectory traj;
  traj.model_ = model;
  traj.limits_ = limits;
  double t = 0;
  const int j0 = model->pitch[0];  // the planar turn's joint
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    const GridPoint& g = grid[i];
    if (g.stop) {
      // Turn in place: from the heading of the segment before the node to the one after it.
      const int node = g.stop_node;
      const double h0 = heading_of(m, node - 1);
      double dh = 0, rmax = std::min(lim.v_yaw, lim.v_joint), a = lim.a_joint;
      std::vector<std::pair<double, double>> profile;  // planar: the turn's (progress, x) breakpoints
      if (model->dimension() == 2) {
        // Only the turn's joint moves (q_j0 = its value before the turn - dh at the heading's
        // progress), at the yaw rate r: the caps are r <= v_yaw, v_joint and v_cable / |dL/dq_j0|,
        // its acceleration |r_dot| <= a_joint.
        dh = m.deflection(node);
        const double D = std::abs(dh), sg = dh >= 0 ? 1.0 : -1.0;
        MotionWork& w = ev.w;
        joint_state(*model, g.s, +1, node, w);
        Eigen::VectorXd q = w.q;
        const Eigen::VectorXd unit = Eigen::VectorXd::Unit(q.size(), j0);  // dL/dq_j0 as a rate
        const double qa = q[j0] + dh;  // before the turn (heading h0)
        const double flat = rmax * rmax;
        auto cap_at = [&](double p) {
          if (!std::isfinite(lim.v_cable)) return flat;
          q[j0] = qa - sg * p;
          model->cables.length_rates(q, unit, ev.len, ev.dlen);
          const double c = ev.dlen.cwiseAbs().maxCoeff();
          return c > 0 ? std::min(flat, (lim.v_cable / c) * (lim.v_cable / c)) : flat;
        };
        if (D > 0 && (std::isfinite(flat) || std::isfinite(a) || std::isfinite(lim.v_cable))) {
          // Samples of the cap, refined where the profile rides a curved cap: at an interval's
          // midpoint the chord must be within 2e-4 of the cap (x is linear in the progress on
          // a piece, so this is how close to the cap the turn runs), and the profile must not
          // pass the cap beyond the check (half the margin, as on the path).
          constexpr int kStart = 16;
          std::vector<double> P, X;
          for (int k = 0; k <= kStart; ++k) {
            P.push_back(D * k / kStart);
            X.push_back(cap_at(P.back()));
          }
          const double check = (1 - 0.5 * options.margin) / keep + 1e-12;
          const double nan = std::numeric_limits<double>::quiet_NaN();
          std::vector<double> XM(P.size() - 1, nan);  // the cap at each interval's midpoint (NaN: not yet)
          for (int round = 0; round < 12 && std::isfinite(lim.v_cable); ++round) {
            // Every round checks every interval again (with its cached midpoint): a sample added
            // elsewhere can raise the cones, and with them the profile here.
            const TurnProfile tp(P, X, a);
            std::vector<double> P2, X2, XM2;
            bool split = false;
            for (std::size_t k = 0; k + 1 < P.size(); ++k) {
              P2.push_back(P[k]);
              X2.push_back(X[k]);
              const double pm = 0.5 * (P[k] + P[k + 1]);
              if (std::isnan(XM[k])) XM[k] = cap_at(pm);
              const double Xm = XM[k], chord = 0.5 * (X[k] + X[k + 1]), xm = tp.at(k, pm);
              // Off the chord (on a cone) the profile must keep below the cap at the middle; a
              // chord above the cap is lowered below it after the refinement (no split could
              // make a chord of a convex cap exact).
              const bool on = tp.on_chord(k);
              const bool over = xm > Xm * check * check && xm < chord * (1 - 1e-12);
              const bool rides = (on || xm >= 0.99 * std::min(chord, Xm)) && std::abs(chord - Xm) > 2e-4 * Xm;
              if (!(over || rides) || P[k + 1] - P[k] <= 1e-9 * D) {
                XM2.push_back(Xm);
                continue;
              }
              split = true;
              P2.push_back(pm);
              X2.push_back(Xm);
              XM2.push_back(nan);
              XM2.push_back(nan);
            }
            P2.push_back(P.back());
            X2.push_back(X.back());
            P.swap(P2);
            X.swap(X2);
            XM.swap(XM2);
            if (!split) break;
          }
          if (std::isfinite(lim.v_cable)) {
            // Each sample lowered by 1.25 x the larger excess of its two chords over the cap at
            // their middles (where a smooth cap's chord departs most): every chord then keeps
            // below the cap, with room for the next order.
            for (std::size_t k = 0; k + 1 < P.size(); ++k)
              if (std::isnan(XM[k])) XM[k] = cap_at(0.5 * (P[k] + P[k + 1]));
            std::vector<double> low = X;
            for (std::size_t k = 0; k + 1 < P.size(); ++k) {
              const double e = 0.5 * (X[k] + X[k + 1]) - XM[k];
              if (!(e > 0)) continue;
              low[k] = std::min(low[k], X[k] - 1.25 * e);
              low[k + 1] = std::min(low[k + 1], X[k + 1] - 1.25 * e);
            }
            for (std::size_t k = 0; k < X.size(); ++k) X[k] = std::max(low[k], 0.5 * X[k]);
          }
          profile = TurnProfile(P, X, a).breakpoints();
          // One piece per straight run of the profile (the cruise, each constant acceleration).
          std::vector<std::pair<double, double>> merged;
          for (const auto& bp : profile) {
            if (merged.size() >= 2) {
              const auto& [p0, x0] = merged[merged.size() - 2];
              const auto& [p1, x1] = merged.back();
              const double m1 = (x1 - x0) / (p1 - p0), m2 = (bp.second - x1) / (bp.first - p1);
              if (p1 > p0 && bp.first > p1 && std::abs(m1 - m2) <= 1e-12 * std::max(std::abs(m1), std::abs(m2)) + 1e-15 * x1) {
                merged.back() = bp;
                continue;
              }
            }
            merged.push_back(bp);
          }
          profile.swap(merged);
        }
      } else {
        // In space every joint may turn back (how pair 0's bend splits between its angles
        // changes with the heading, and with it the roll of every later link). Over 65 headings of
        // the turn, the largest |dq/dh| (G1), |d2q/dh2| (G2) and |dL/dh| (C1), each raised by how
        // far it can grow between two samples (step x the next derivative's bound, or the largest
        // change between neighbours), bound the joint rates G1 r, the cable rates C1 r and the
        // joint accelerations G1 |r_dot| + G2 r^2. (An arm in its base plane: G1 = 1, G2 = 0.)
        dh = wrap(heading_of(m, node) - h0);
        MotionWork& w = ev.w;
        double G1 = 0, G2 = 0, C1 = 0, dG2 = 0, dC1 = 0;
        Eigen::VectorXd prev_ddq, prev_dlen;
        // The backbone at the stop, once: the turn's joint states read it (w.P) and leave it.
        motion_derivatives(m, g.s, +1, node, w);
        for (int k = 0; k <= 64; ++k) {
          spatial_joint_state(*model, h0 + dh * k / 64.0, true, w);
          G1 = std::max(G1, w.dq.cwiseAbs().maxCoeff());
          G2 = std::max(G2, w.ddq.cwiseAbs().maxCoeff());
          if (k > 0) dG2 = std::max(dG2, (w.ddq - prev_ddq).cwiseAbs().maxCoeff());
          prev_ddq = w.ddq;
          if (std::isfinite(lim.v_cable)) {
            model->cables.length_rates(w.q, w.dq, ev.len, ev.dlen);
            C1 = std::max(C1, ev.dlen.cwiseAbs().maxCoeff());
            if (k > 0) dC1 = std::max(dC1, (ev.dlen - prev_dlen).cwiseAbs().maxCoeff());
            prev_dlen = ev.dlen;
          }
        }
        G1 += std::abs(dh) / 64 * G2;
        G2 += dG2;
        C1 += dC1;
        rmax = std::min(lim.v_yaw, G1 > 0 ? lim.v_joint / G1 : kInf);
        if (C1 > 0) rmax = std::min(rmax, lim.v_cable / C1);
        if (std::isfinite(a)) {
          if (G2 > 0) rmax = std::min(rmax, std::sqrt(0.5 * a / G2));
          a = G1 > 0 ? (a - G2 * rmax * rmax) / G1 : kInf;
        }
        // That cruise at one bounded rate is exact where the yaw rate binds all along (the
        // bundled plans under the defaults); where a joint or cable limit binds, the TOPP over
        // the heading follows the caps as they change along the turn. The shorter one is kept
        // (both keep every limit).
        const double D3 = std::abs(dh), sg3 = dh >= 0 ? 1.0 : -1.0;
        if (D3 > 0 && std::isfinite(a) && std::isfinite(rmax)) {
          const double rp = std::min(rmax, std::sqrt(D3 * a));
          const double trapezoid = rp / a + D3 / rp;
          auto side_at = [&](double p) {  // (w.P: the backbone at the stop, from above)
            spatial_joint_state(*model, h0 + sg3 * p, true, w);
            double* fp = ev.pool.take();
            double* fpp = fp + ev.nq;
            fp[0] = fpp[0] = fp[1] = fpp[1] = 0;  // the tip and the base stand still
            double xc = lim.v_yaw * lim.v_yaw;
            auto cap = [&xc](double v, double f) {
              if (std::isfinite(v) && f != 0) xc = std::min(xc, (v / f) * (v / f));
            };
            for (std::size_t k = 0; k < model->active.size(); ++k) {
              fp[2 + k] = sg3 * w.dq[model->active[k]];  // d/dp = sg d/dh, d2/dp2 = d2/dh2
              fpp[2 + k] = w.ddq[model->active[k]];
              cap(lim.v_joint, fp[2 + k]);
            }
            if (std::isfinite(lim.v_cable)) {
              model->cables.length_rates(w.q, w.dq, ev.len, ev.dlen);
              for (Eigen::Index c = 0; c < ev.dlen.size(); ++c) cap(lim.v_cable, ev.dlen[c]);
            }
            return Side{fp, fpp, xc};
          };
          const double check = (1 - 0.5 * options.margin) / keep + 1e-12;
          auto topp = turn_topp(D3, side_at, ev, check, 12);
          double dur = 0;
          for (std::size_t k = 0; k + 1 < topp.size(); ++k) {
            const double ra = std::sqrt(std::max(topp[k].second, 0.0)), rb = std::sqrt(std::max(topp[k + 1].second, 0.0));
            dur += ra + rb > 0 ? 2 * (topp[k + 1].first - topp[k].first) / (ra + rb) : kInf;
          }
          if (dur < trapezoid * (1 - 1e-9)) profile.swap(topp);
        }
      }
      const double D = std::abs(dh);
      const double sg = dh >= 0 ? 1.0 : -1.0;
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
      if (!profile.empty()) {
        // planar: constant yaw acceleration between breakpoints (x = r^2 is linear in progress)
        for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
          const auto [pa, xa] = profile[k];
          const auto [pb, xb] = profile[k + 1];
          if (!(pb > pa)) continue;
          const double ra = std::sqrt(std::max(xa, 0.0)), rb = std::sqrt(std::max(xb, 0.0));
          if (!(ra + rb > 0)) raise("time_parameterize: the turn in place at node ", node, " cannot move (every admissible yaw rate is 0)");
          push_turn(2 * (pb - pa) / (ra + rb), h0 + sg * pa, sg * ra, sg * (xb - xa) / (2 * (pb - pa)));
        }
      } else if (D > 0 && model->dimension() == 3) {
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

}  // namespace detail

Trajectory time_parameterize(const Plan& plan, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  const std::string units = plan.units.value_or("mm");
  check_timing_input(plan, units, limits, options);
  auto model = std::make_shared<detail::TrajectoryModel>(arm_model_for(plan.robot, units), plan.robot, units);
  model->motion.emplace(plan.path, plan.robot.links, plan.robot.link_length);
  for (int k = 0; k < plan.robot.links; ++k) model->active.push_back(model->pitch[std::size_t(k)]);
  return detail::TrajectoryBuilder::timing(model, *model->motion, limits, options);
}

Trajectory time_parameterize(const Plan3& plan, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  const std::string units = plan.units.value_or("mm");
  check_timing_input(plan, units, limits, options);
  auto model = std::make_shared<detail::TrajectoryModel>(arm_model_for(plan.robot, units), plan.robot, units);
  model->motion3.emplace(plan.path, plan.robot.links, plan.robot.link_length);
  model->z0 = plan.path(0, 2);
  {
    // formats.md: every segment the base point travels lies in the base plane.
    const FollowTheLeader3d& m = *model->motion3;
    const double L = m.link_length(), xb = m.backbone_arcs(m.end_arc())[0];
    for (int j = 0; j + 1 < m.nodes() && m.node_arc(j) < xb - 1e-9 * L; ++j) {
      const double dz = plan.path(j + 1, 2) - model->z0;
      if (std::abs(dz) > 1e-6 * L)
        detail::raise("time_parameterize: path[", j + 1, "] is ", dz, " off the base plane z = ", model->z0,
                      " but the base travels the segment to it (the path may leave the base plane only where the base never goes)");
    }
  }
  for (int j = 0; j < 2 * plan.robot.links; ++j) model->active.push_back(j);
  return detail::TrajectoryBuilder::timing(model, *model->motion3, limits, options);
}

// ------------------------------------------------------------------ the playback table

namespace detail {
namespace {

// The table's quantities at one parameter value (trajectory_table.hpp): values and their first
// two derivatives in the piece's parameter (s on a path piece, the heading on a turn).
struct TableState {
  Eigen::VectorXd f, d1, d2;
};

struct TableEvaluator {
  const TrajectoryModel& tm;
  MotionWork w;
  Eigen::VectorXd len, jq2, a, b, qs;
  int nq, m;

  explicit TableEvaluator(const TrajectoryModel& t)
      : tm(t), len(t.cables.cables()), jq2(t.cables.cables()), a(t.cables.cables()), b(t.cables.cables()),
        nq(2 * t.robot.links), m(t.cables.cables()) {}

  void size(TableState& st) const {
    const int n = 3 + nq + m;
    st.f.resize(n);
    st.d1.resize(n);
    st.d2.resize(n);
  }

  // The cables from w.q, w.dq, w.ddq: L, L' = J q', L'' = J q'' + (d/de) J(q + e q') q'.
  void cables(TableState& st) {
    const int c0 = 3 + nq;
    tm.cables.length_rates(w.q, w.dq, st.f.segment(c0, m), st.d1.segment(c0, m));
    tm.cables.length_rates(w.q, w.ddq, len, jq2);
    const double big = w.dq.cwiseAbs().maxCoeff();
    if (big > 0) {
      const double e = 1e-5 / big;  // 1e-5 rad of the fastest joint
      qs = w.q + e * w.dq;
      tm.cables.length_rates(qs, w.dq, len, a);
      qs = w.q - e * w.dq;
      tm.cables.length_rates(qs, w.dq, len, b);
      st.d2.segment(c0, m) = jq2 + (a - b) / (2 * e);
    } else {
      st.d2.segment(c0, m) = jq2;
    }
  }

  void joints_into(TableState& st) {
    st.f.segment(3, nq) = w.q;
    st.d1.segment(3, nq) = w.dq;
    st.d2.segment(3, nq) = w.ddq;
  }

  // A path piece at s from one side, the base on base_segment.
  void path(double s, int side, int base_segment, TableState& st) {
    size(st);
    joint_state(tm, s, side, base_segment, w);
    for (int k = 0; k < 2; ++k) {
      st.f[k] = w.P(0, k);
      st.d1[k] = w.dP(0, k);
      st.d2[k] = w.ddP(0, k);
    }
    st.f[2] = w.arc[0];
    st.d1[2] = w.lambda[0];
    st.d2[2] = w.mu[0];
    joints_into(st);
    cables(st);
  }

  // A turn in place at s0 (base on base_segment) at heading h.
  void turn(double s0, int base_segment, double h, TableState& st) {
    size(st);
    if (tm.motion3) {
      motion_derivatives(*tm.motion3, s0, +1, base_segment, w);
      spatial_joint_state(tm, h, true, w);
    } else {
      // The backbone stays; pair 0's pitch joint turns back against the heading.
      motion_derivatives(*tm.motion, s0, +1, base_segment, w);
      const double h_new = heading_of(*tm.motion, base_segment);
      planar_joint_state(tm, h_new, w);
      const int j0 = tm.pitch[0];
      w.q[j0] = wrap(w.q[j0] + (h_new - h));
      w.dq.setZero();
      w.ddq.setZero();
      w.dq[j0] = -1;
    }
    for (int k = 0; k < 2; ++k) {
      st.f[k] = w.P(0, k);
      st.d1[k] = 0;
      st.d2[k] = 0;
    }
    st.f[2] = w.arc[0];
    st.d1[2] = 0;
    st.d2[2] = 0;
    joints_into(st);
    cables(st);
  }
};

// Quintic Hermite coefficients in (p - p0) on [p0, p0 + h] into c[k * n + j] (k = 0..5); h may
// be negative (a turn to smaller headings).
void quintic(const TableState& l, const TableState& r, double h, double* c) {
  const Eigen::Index n = l.f.size();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double f0 = l.f[j], g0 = l.d1[j], k0 = l.d2[j];
    c[0 * n + j] = f0;
    c[1 * n + j] = g0;
    c[2 * n + j] = 0.5 * k0;
    if (h == 0) {
      c[3 * n + j] = c[4 * n + j] = c[5 * n + j] = 0;
      continue;
    }
    const double D = r.f[j] - (f0 + h * (g0 + 0.5 * h * k0));
    const double D1 = (r.d1[j] - (g0 + h * k0)) * h;
    const double D2 = (r.d2[j] - k0) * h * h;
    const double h3 = h * h * h;
    c[3 * n + j] = (10 * D - 4 * D1 + 0.5 * D2) / h3;
    c[4 * n + j] = (-15 * D + 7 * D1 - D2) / (h3 * h);
    c[5 * n + j] = (6 * D - 3 * D1 + 0.5 * D2) / (h3 * h * h);
  }
}

}  // namespace
}  // namespace detail

TrajectoryTable::TrajectoryTable(const Trajectory& tr, double tolerance) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    detail::raise("TrajectoryTable: tolerance must be a finite number > 0, got ", tolerance);
  const detail::TrajectoryModel& tm = *tr.model_;
  const double L = tm.robot.link_length;
  tolerance_ = tolerance;
  joints_ = 2 * tm.robot.links;
  cables_ = tm.cables.cables();
  quantities_ = 3 + joints_ + cables_;
  duration_ = tr.duration_;
  const std::size_t nQ = std::size_t(quantities_);
  detail::TableEvaluator ev(tm);
  detail::TableState left, right, mid;
  const double length = tm.motion3 ? tm.motion3->length() : tm.motion->length();

  // Deviation of the interpolant at the segment's midpoint from the exact state `mid`: of the
  // values, and of the derivatives times h (so that a rate is as good as its value).
  auto midpoint_error = [&](const double* c, double h, double& angle, double& len) {
    const double x = 0.5 * h;
    angle = len = 0;
    for (std::size_t j = 0; j < nQ; ++j) {
      double v = c[5 * nQ + j], d = 5 * c[5 * nQ + j];
      for (int k = 4; k >= 1; --k) {
        v = v * x + c[std::size_t(k) * nQ + j];
        d = d * x + k * c[std::size_t(k) * nQ + j];
      }
      v = v * x + c[j];
      const Eigen::Index jj = Eigen::Index(j);
      const double e = std::max(std::abs(v - mid.f[jj]), std::abs((d - mid.d1[jj]) * h));
      if (j >= 3 && j < 3 + std::size_t(joints_)) {
        angle = std::max(angle, e);
      } else {
        len = std::max(len, e);
      }
    }
  };
  // Tabulates [a, b] (states l at a, r at b) with `state(p, side, st)`, halving while the
  // midpoint is off by more than the tolerance.
  std::vector<double> c(6 * nQ);
  auto tabulate = [&](auto&& state, double a, double b, const detail::TableState& l, const detail::TableState& r,
                      int depth, auto&& self) -> void {
    const double h = b - a;
    detail::quintic(l, r, h, c.data());
    if (h != 0) {
      state(0.5 * (a + b), 0, mid);
      double ea, el;
      midpoint_error(c.data(), h, ea, el);
      const bool off = ea > tolerance || el > tolerance * L;
      if (off && depth < 12) {
        const detail::TableState m = mid;
        self(state, a, 0.5 * (a + b), l, m, depth + 1, self);
        self(state, 0.5 * (a + b), b, m, r, depth + 1, self);
        return;
      }
      if (off) ++capped_;  // kept beyond the tolerance at the depth cap: said by within_tolerance()
      max_angle_error_ = std::max(max_angle_error_, ea);
      max_length_error_ = std::max(max_length_error_, el);
    }
    segments_.push_back({a, b, coef_.size()});
    coef_.insert(coef_.end(), c.begin(), c.end());
  };

  const auto& ps = tr.pieces_;
  auto near_passage = [&](double s) {
    auto it = std::lower_bound(tr.passages_.begin(), tr.passages_.end(), s - 1e-9 * L);
    return it != tr.passages_.end() && *it <= s + 1e-9 * L;
  };
  bool reuse = false;
  double prev_end = 0;
  int prev_base_segment = -1;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const detail::TrajectoryPiece& p = ps[i];
    Piece q;
    q.t0 = p.t0;
    q.s0 = p.s0;
    q.sd0 = p.sd0;
    q.sdd = p.sdd;
    q.s_end = i + 1 < ps.size() ? ps[i + 1].s0 : length;
    q.turn = p.turn;
    q.h0 = p.h0;
    q.r0 = p.r0;
    q.rdd = p.rdd;
    q.first = segments_.size();
    if (!p.turn) {
      q.heading = tm.motion3 ? detail::heading_of(*tm.motion3, p.base_segment) : detail::heading_of(*tm.motion, p.base_segment);
      const double a = p.s0, b = std::max(p.s0, q.s_end);
      auto state = [&](double s, int side, detail::TableState& st) { ev.path(s, side, p.base_segment, st); };
      // The previous piece's end state serves as this one's start where the derivatives do not
      // jump: the same s and base segment, and no point passing a node there.
      const bool smooth = reuse && p.base_segment == prev_base_segment && a == prev_end && !near_passage(a);
      if (smooth) {
        left = right;
      } else {
        state(a, +1, left);
      }
      state(b, -1, right);
      tabulate(state, a, b, left, right, 0, tabulate);
      reuse = true;
      prev_end = b;
      prev_base_segment = p.base_segment;
    } else {
      // The heading runs from h0 to where the turn's yaw comes to rest: the next piece's t0.
      const double dt = (i + 1 < ps.size() ? ps[i + 1].t0 : duration_) - p.t0;
      const double h_end = p.h0 + dt * (p.r0 + 0.5 * p.rdd * dt);
      const int k = std::max(1, int(std::ceil(std::abs(h_end - p.h0) * 16)));
      auto state = [&](double h, int, detail::TableState& st) { ev.turn(p.s0, p.base_segment, h, st); };
      state(p.h0, 0, left);
      for (int j = 1; j <= k; ++j) {
        const double a = p.h0 + (h_end - p.h0) * (j - 1) / k, b = p.h0 + (h_end - p.h0) * j / k;
        state(b, 0, right);
        // A turn runs either way: the parameter is the heading, increasing or not.
        tabulate(state, a, b, left, right, 0, tabulate);
        std::swap(left, right);
      }
      reuse = false;
    }
    q.count = segments_.size() - q.first;
    pieces_.push_back(q);
  }
}

void TrajectoryTable::sample(double t, TrajectorySample& out) const {
  const Eigen::Index nq = joints_, m = cables_;
  t = prepare_sample(out, nq, m, t, duration_);
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double v, const Piece& p) { return v < p.t0; });
  const Piece& p = pieces_[it == pieces_.begin() ? 0 : std::size_t(it - pieces_.begin()) - 1];
  const double tau = t - p.t0;
  out.t = t;
  double param, rate;  // the piece's parameter and its time derivative
  if (!p.turn) {
    double s = p.s0 + tau * (p.sd0 + 0.5 * p.sdd * tau);
    s = std::min(std::max(s, p.s0), std::max(p.s0, p.s_end));
    out.s = s;
    out.s_dot = std::max(0.0, p.sd0 + p.sdd * tau);
    out.s_ddot = p.sdd;
    param = s;
    rate = out.s_dot;
  } else {
    out.s = p.s0;
    out.s_dot = 0;
    out.s_ddot = 0;
    param = p.h0 + tau * (p.r0 + 0.5 * p.rdd * tau);
    rate = p.r0 + p.rdd * tau;
  }
  // The segment holding param (segments run in the direction of the parameter).
  std::size_t k = p.first;
  if (p.count > 1) {
    const Segment* b = segments_.data() + p.first;
    const bool up = b[p.count - 1].p1 >= b[0].p0;
    auto seg = std::partition_point(b, b + p.count, [&](const Segment& g) { return up ? g.p1 < param : g.p1 > param; });
    k = p.first + std::min<std::size_t>(std::size_t(seg - b), p.count - 1);
  }
  const Segment& g = segments_[k];
  const double x = param - g.p0;
  const std::size_t n = std::size_t(quantities_);
  const double* c = coef_.data() + g.coef;
  // Quantities [j0, j0 + count): values c0 + c1 x + ... + c5 x^5 into v, derivatives x `scale` into d.
  auto eval = [&](std::size_t j0, std::size_t count, double* v, double* d, double scale) {
    const double *c0 = c + j0, *c1 = c0 + n, *c2 = c1 + n, *c3 = c2 + n, *c4 = c3 + n, *c5 = c4 + n;
    for (std::size_t j = 0; j < count; ++j) {
      double a = c5[j], b = 5 * c5[j];
      a = a * x + c4[j];
      b = b * x + 4 * c4[j];
      a = a * x + c3[j];
      b = b * x + 3 * c3[j];
      a = a * x + c2[j];
      b = b * x + 2 * c2[j];
      a = a * x + c1[j];
      b = b * x + c1[j];
      v[j] = a * x + c0[j];
      d[j] = b * scale;
    }
  };
  double base[3], base_rate[3];
  eval(0, 3, base, base_rate, rate);
  if (!p.turn) {
    out.base << base[0], base[1], p.heading;
    out.base_velocity << base_rate[2], 0.0;
  } else {
    out.base << base[0], base[1], detail::wrap(param);
    out.base_velocity << 0.0, rate;
  }
  eval(3, std::size_t(nq), out.arm_joints.data(), out.arm_joint_rates.data(), rate);
  eval(3 + std::size_t(nq), std::size_t(m), out.cable_lengths.data(), out.cable_rates.data(), rate);
}

template void detail::motion_derivatives<FollowTheLeaderd>(const FollowTheLeaderd&, double, int, int, detail::MotionWork&);
template void detail::motion_derivatives<FollowTheLeader3d>(const FollowTheLeader3d&, double, int, int, detail::MotionWork&);

}  // namespace hrmplan
