#pragma once
/// \file
/// Time-optimal trajectories from plans (formats.md, "Trajectory: hrmplan-trajectory/1").
///
/// A plan is geometric: its motion is indexed by the tip's arc length s (follow_the_leader.hpp).
/// time_parameterize() gives it a timing s(t), non-decreasing from 0 to the plan's end, that is
/// time-optimal under the limits of TrajectoryLimits, and a Trajectory samples the motion at any
/// t: base pose and velocity, the arm's joints and rates, the cable lengths and rates.
///
/// ## The derivatives with respect to s (exact, between node passages)
/// The tip moves with p_n' = d (unit direction of its segment), p_n'' = 0. A trailing point q on a
/// segment of direction d, one chord L behind its leader p (which moves with p', p''), keeps
/// |p - q| = L, so (p - q).(p' - q') = 0 with q' = lambda d:
///   lambda = (p - q).p' / ((p - q).d),
///   mu     = (|p' - q'|^2 + (p - q).p'') / ((p - q).d),   q'' = mu d
/// (the derivative of the same identity). These hold in any dimension. A link e = p - q has
/// angle derivative phi' = (e x e') / L^2 and phi'' = (e x e'') / L^2 in the plane; the relative
/// joint angles are differences of link angles; the cable rates are J_L_q q' (cable_kinematics).
/// The derivatives jump where a backbone point passes a node ("passages").
///
/// ## The timing (a TOPP forward / backward pass over s)
/// On a grid over s (every passage a grid point, the pieces between refined where a limit's
/// midpoint check fails, or where the midpoint keeps more than 2 % below every limit: an
/// acceleration switch inside the interval; down to L / 256), x = s_dot^2 is piecewise linear (s_ddot constant per interval, the
/// scheme of toppra). The checks also look between the midpoint and the ends: the cubic Hermite
/// of every rate's f' from its values and slopes at the two ends, at the eighth points; and in
/// space, where the joint rates bend more sharply, the evaluated eighth points of intervals
/// longer than L / 256, which are split while they ride a rate cap. A check flags a state halfway
/// into `margin`, so a peak between checked points has the other half to stay within the limit.
/// In the plane the cable rates have no Hermite check: where a cable runs within 80 % of its
/// limit at an end or the midpoint, the quarter and eighth points are evaluated, and a long
/// interval riding the cable cap is split. Where the cubic Hermite of a base or joint f' misses
/// its evaluated midpoint by more than 1e-3 of the rate limit (near a near-singular passage, where
/// f' bends too sharply for it), the eighth points are evaluated and checked exactly in both
/// dimensions. Where a base or joint rate at an interval's end would, by its slope there, pass the
/// check within an eighth of the interval (it rides its cap and still rises into the interval),
/// the eighth point next to that end is evaluated and the cubic Hermite of (f' s_dot / V)^2
/// between the end and it, from exact values and slopes, must keep within the check.
/// After the refinement rounds, up to 16 repair rounds
/// lower the caps at the ends of an interval that still breaks a limit (1 % below its x each).
/// The ends of the motion are evaluated from the inside (one-sided). Every rate limit caps x at the grid points (and, refined, at the midpoints);
/// every acceleration limit, f_ddot = f' s_ddot + f'' s_dot^2, is imposed at both ends of each
/// interval (from the inside, so the one-sided derivatives at passages both count). A backward
/// pass gives the largest x from which the end (at rest) is still reachable, a forward pass the
/// largest admissible s_ddot: the bang-bang profile where at every instant a limit is tight.
///
/// ## The rules of formats.md
/// - Rate jumps: at a passage the rates jump by delta(f') s_dot. For passages within a few control
///   periods of each other (a cluster), s_dot is capped so that the sum of the cluster's jumps of
///   each accelerated quantity (joints, base speed) is at most half its acceleration limit times
///   `control_period`, and in a window around the cluster (long enough to hold the samples either
///   side of it, and at least 2e-9 L each side, twice the grid's merge tolerance, so that the
///   window's edges never take a passage's place) the acceleration limits are halved: so the
///   change between two consecutive samples is at most acceleration x period.
/// - The base turns in place: where the base point passes a node the heading would jump by the
///   node deflection. There s_dot = 0 and the trajectory turns the base (yaw rate r) while pair 0's
///   pitch joint turns back at -r, so the backbone stays put: r within base_yaw_rate, joint_rate and
///   cable_rate, r_dot within joint_acceleration. In the plane the turn is time-optimal: x = r^2
///   over the heading's progress p is the largest function below the rate cap X(p) (the cable
///   cap changes with the turning joint's angle) with |dx/dp| <= 2 joint_acceleration and x = 0 at
///   both ends, i.e. the lower envelope of X and of the acceleration cones from every point; X is
///   sampled and refined where the profile rides it (the chord within 2e-4 of X at the midpoint),
///   each chord that passes X is lowered below it (1.25 x its excess at the midpoint), and the pieces
///   between the envelope's breakpoints have constant yaw acceleration. In space every joint may
///   change during the turn (f' = dq/dh, f'' = d2q/dh2 vary along it): the turn is a TOPP over
///   the heading's progress with the path's constraints, passes and refinement (middle and
///   quarter points checked), kept where it beats a cruise at one rate bounded over the whole
///   turn (which is exact when the yaw rate binds all along: the bundled 3-D plans under the
///   defaults).
///
/// ## Dimensions
/// The s-derivative machinery (detail::motion_derivatives) is written on the motion's public API
/// and its point type, so it serves a 3-D motion as is. The joint maps differ: in the plane the
/// planar angles go on the pitch joints (Hrm::arm_joints_from_planar); in space the joints are
/// the model's backbone inverse, and their s-derivatives follow link by link from the link
/// directions' derivatives: link k+1 turns with its frame's angular velocity Omega_k, which is
/// Omega_{k-1} plus pair k's two axis rates, so each pair's two rates solve (u1 x e) q1' +
/// (u2 x e) q2' = e' - Omega_{k-1} x e (and its derivative gives q''), in O(links).
///
/// Units: lengths in the plan's unit, time s, angles rad.

#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/plan.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrmplan {

class TrajectoryTable;

/// The limits of formats.md (`limits`). Every limit is optional (absent: not enforced) and > 0
/// when given. Length-based limits are in the plan's unit per second (mm/s for the bundled arm).
struct TrajectoryLimits {
  std::optional<double> base_speed;          ///< |u|, the base's forward speed (length/s)
  std::optional<double> base_acceleration;   ///< |u_dot| (length/s^2)
  std::optional<double> base_yaw_rate;       ///< |r| (rad/s)
  std::optional<double> tip_speed;           ///< |s_dot| (length/s)
  std::optional<double> tip_acceleration;    ///< |s_ddot| (length/s^2)
  std::optional<double> joint_rate;          ///< every |arm joint rate| (rad/s)
  std::optional<double> joint_acceleration;  ///< every |arm joint acceleration| (rad/s^2)
  std::optional<double> cable_rate;          ///< every |cable length rate| (length/s)
  double control_period = 0.001;             ///< the sample step (s, > 0)

  /// The documented defaults for a plan in `units` (the paper gives only the base's 0.8 m/s;
  /// the others are assumptions stated here and in the README), in mm: base_speed 800,
  /// base_acceleration 400, base_yaw_rate 0.5 rad/s, tip_speed 100, tip_acceleration 200,
  /// joint_rate 0.5 rad/s, joint_acceleration 2 rad/s^2, cable_rate 20 mm/s, control_period
  /// 1 ms (the example of formats.md). Length-based values are converted for "m" and "cm".
  /// \throws InvalidArgument for another unit.
  static TrajectoryLimits defaults(const std::string& units = "mm");
  /// "" when valid, else the first problem ("limits.joint_rate: must be > 0, got -1"). A base
  /// speed below 1e-3 m/s (1 mm/s) in the plan's unit is refused as likely given in m/s.
  std::string problem(const std::string& units = "mm") const;
  /// problem() that throws InvalidArgument.
  void validate(const std::string& units = "mm") const;
};

/// One optional limit of TrajectoryLimits by its formats.md key.
struct TrajectoryLimitKey {
  const char* key;
  std::optional<double> TrajectoryLimits::*field;
};
/// The optional limits in formats.md's order: the one table that problem(), the file reader and
/// writer (io/trajectory_io.hpp) and the Python binding go through.
inline constexpr TrajectoryLimitKey kTrajectoryLimitKeys[] = {
    {"base_speed", &TrajectoryLimits::base_speed},
    {"base_acceleration", &TrajectoryLimits::base_acceleration},
    {"base_yaw_rate", &TrajectoryLimits::base_yaw_rate},
    {"tip_speed", &TrajectoryLimits::tip_speed},
    {"tip_acceleration", &TrajectoryLimits::tip_acceleration},
    {"joint_rate", &TrajectoryLimits::joint_rate},
    {"joint_acceleration", &TrajectoryLimits::joint_acceleration},
    {"cable_rate", &TrajectoryLimits::cable_rate},
};

/// Settings of the timing computation (none changes the contract, only resolution).
struct TrajectoryOptions {
  double grid_step = 0.0;      ///< initial s grid step between passages (plan unit); <= 0: L/16
  /// Rounds of midpoint refinement (>= 0); after them up to 16 repair rounds lower the caps where
  /// an interval still breaks a limit (none when 0: the initial grid, unchecked between points).
  int max_refinements = 12;
  double margin = 1e-4;        ///< limits are enforced at (1 - margin) of their value, in [0, 0.1)
};

namespace detail {
/// Workspace of the s-derivatives of a motion (links+1 backbone points, any dimension): kept in
/// the caller's TrajectorySample so that sampling never allocates.
struct MotionWork {
  Eigen::MatrixXd P, dP, ddP;     ///< (links+1) x dim: points, d/ds, d2/ds2
  Eigen::VectorXd arc, lambda, mu; ///< arc from path[0], its d/ds and d2/ds2 (points slide along segments)
  Eigen::VectorXi seg;             ///< the segment each point is on (one-sided at nodes)
  Eigen::VectorXd dphi, ddphi;     ///< planar link angle derivatives (links)
  Eigen::VectorXd q, dq, ddq;      ///< arm joints and their d/ds, d2/ds2 (2 links)
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> local;  ///< 3-D: the backbone in the base frame
};
}  // namespace detail

/// The motion at one instant (formats.md, `samples[i]`). Sized by Trajectory::sample(); a sample
/// object that is reused is never reallocated.
struct TrajectorySample {
  double t = 0;       ///< time (s)
  double s = 0;       ///< tip arc length (plan unit)
  double s_dot = 0;   ///< ds/dt (plan unit / s): the tip speed
  double s_ddot = 0;  ///< d2s/dt2 (from the right at piece boundaries); NaN in a sample read from a file (the format has none)
  /// base x, y (plan unit), heading (rad, wrapped to (-pi, pi] as in the plan's frames: a controller
  /// that integrates the yaw rate r should compare headings modulo 2 pi)
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  Eigen::Vector2d base_velocity = Eigen::Vector2d::Zero();  ///< [u (length/s), r (rad/s)]
  Eigen::VectorXd arm_joints;       ///< 2 links arm joint angles (rad), the model's order
  Eigen::VectorXd arm_joint_rates;  ///< their rates (rad/s)
  Eigen::VectorXd cable_lengths;    ///< the model's cable lengths (plan unit)
  Eigen::VectorXd cable_rates;      ///< their rates (plan unit / s)
  detail::MotionWork work;          ///< workspace of the motion's derivatives
};

/// A trajectory read from or written to a file: the samples at the control period.
struct TrajectoryRecord {
  std::string units = "mm";              ///< length unit
  PlanarRobot robot;                     ///< the plan's robot block
  TrajectoryLimits limits;               ///< the limits it was made under
  double duration = 0;                   ///< s
  std::vector<TrajectorySample> samples; ///< at t = 0, T, 2T, ... and duration
};

namespace detail {
/// One piece of a trajectory: constant s_ddot (a path piece) or constant yaw acceleration with s
/// fixed (a turn in place).
struct TrajectoryPiece {
  double t0 = 0, s0 = 0, sd0 = 0, sdd = 0;  ///< start time, s, s_dot, s_ddot
  int base_segment = 0;                     ///< the path segment the base point is on
  bool turn = false;                        ///< a turn in place
  double h0 = 0, r0 = 0, rdd = 0;           ///< turn: heading, yaw rate, yaw acceleration at t0
};
struct TrajectoryModel;    // the motion, the arm and the cables (shared, immutable)
struct TrajectoryBuilder;  // time_parameterize()'s timing, for both dimensions

/// The exact s-derivatives of a follow-the-leader motion's backbone at tip arc s (file comment):
/// fills w.P, w.dP, w.ddP (points and d/ds, d2/ds2), w.arc, w.lambda, w.mu, w.seg. `side` > 0
/// takes the segment leaving a node for a point within 1e-9 L of it, < 0 the arriving one, 0 the
/// motion's own choice; `base_segment` >= 0 fixes the base point's segment. Written on the
/// motion's public API only (any dimension); compiled for FollowTheLeaderd.
/// \throws InvalidArgument where the motion is undefined (as chord_behind()).
template <class Motion>
void motion_derivatives(const Motion& motion, double s, int side, int base_segment, MotionWork& w);
}  // namespace detail

/// A timed plan. Immutable; sample() is const, O(log pieces) and allocation-free on a reused
/// sample, so one object serves many threads and a control loop.
class Trajectory {
public:
  /// Total time (s).
  double duration() const noexcept { return duration_; }
  /// The limits it was made under.
  const TrajectoryLimits& limits() const noexcept { return limits_; }
  const PlanarRobot& robot() const noexcept;   ///< the plan's robot block
  const std::string& units() const noexcept;   ///< the plan's length unit
  int arm_joint_count() const noexcept;        ///< 2 links
  int cable_count() const noexcept;            ///< the model's cables
  const std::vector<detail::TrajectoryPiece>& pieces() const noexcept { return pieces_; }  ///< the timing
  /// Tip arc lengths s (sorted) where a backbone point passes a node: the derivatives jump there.
  const std::vector<double>& passages() const noexcept { return passages_; }
  /// 2 for a planar plan's trajectory, 3 for a 3-D plan's.
  int dimension() const noexcept;
  /// A planar plan's motion (FollowTheLeader of its path). \throws InvalidArgument for a 3-D one.
  const FollowTheLeaderd& motion() const;
  /// A 3-D plan's motion. \throws InvalidArgument for a planar one.
  const FollowTheLeader3d& motion3() const;

  /// The motion at time t (clamped to [0, duration()]). Rates are exact derivatives (from the
  /// right where a link end passes a node). No allocation once `out` has its sizes.
  /// \throws InvalidArgument for a NaN t (clamping it would command the start pose).
  void sample(double t, TrajectorySample& out) const;
  /// sample() into a new object.
  TrajectorySample sample(double t) const;
  /// The default cap of sample_times() and record(): 2 x 10^6 samples, 33 min at 1 kHz (about
  /// 2 GB as samples, 3 GB as JSON); a longer motion is meant for sample(t) in the loop.
  static constexpr std::size_t default_max_samples = 2000000;
  /// How many samples the file has (sample_times().size()), without making them.
  std::size_t sample_count() const noexcept;
  /// The sample times of the file: 0, T, 2T, ... below duration, and duration.
  /// \throws InvalidArgument (naming the duration, the period and the count) when there would be
  ///   more than `max_samples`.
  std::vector<double> sample_times(std::size_t max_samples = default_max_samples) const;
  /// The samples at the control period, as a file holds them. \throws as sample_times().
  TrajectoryRecord record(std::size_t max_samples = default_max_samples) const;

private:
  friend struct detail::TrajectoryBuilder;
  friend class TrajectoryTable;
  std::shared_ptr<const detail::TrajectoryModel> model_;
  std::vector<detail::TrajectoryPiece> pieces_;
  std::vector<double> passages_;
  TrajectoryLimits limits_;
  double duration_ = 0;
};

/// Times a plan's motion (see the file comment).
/// \param plan a planar plan with status reached and a path with motion (length() > 0).
/// \throws InvalidArgument for a failed plan, a plan without motion, or bad limits/options
///   (naming the value); and for a plan that bends an arm joint beyond the robot's joint_limit
///   (+1e-4 rad) or a pair to the cable model's max_bend_angle() at a state the timing evaluates
///   (naming the joint, its angle and s): there the cable lengths are not physical (a crossing's
///   rate changes sign) and no timing can keep the limits.
Trajectory time_parameterize(const Plan& plan, const TrajectoryLimits& limits = TrajectoryLimits::defaults(),
                             const TrajectoryOptions& options = {});

/// Times a 3-D plan's motion: the same timing, with the arm joints of formats.md ("3-D scenes and
/// plans": the model's backbone inverse in the base frame [Rz(heading), (x, y, z0)]) and all 2
/// links of them limited. Where the base passes a node it turns in place about +z while the
/// joints keep the backbone where it is (in space every joint may change during the turn).
/// \throws InvalidArgument as the planar overload, and where the motion leaves the base plane.
Trajectory time_parameterize(const Plan3& plan, const TrajectoryLimits& limits = TrajectoryLimits::defaults(),
                             const TrajectoryOptions& options = {});

/// The arm model of a planar plan's robot (one universal joint per link, Table II's axis orders,
/// the paper's cable layout with cables ending at the last pair of a shorter arm).
Hrmd arm_model_for(const PlanarRobot& robot, const std::string& units = "mm");

}  // namespace hrmplan
