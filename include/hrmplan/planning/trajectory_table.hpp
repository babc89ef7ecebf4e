#pragma once
/// \file
/// A trajectory tabulated for playback: sample(t) in a fraction of Trajectory::sample()'s time.
///
/// Trajectory::sample() is exact: it re-solves the follow-the-leader motion, the arm's joints and
/// the cable lengths at every call (about 1.6 us for the paper's arm). A control loop at 1 kHz
/// or faster, or a tool drawing a trajectory densely, wants less. A TrajectoryTable keeps, for
/// every piece of the timing, polynomials of the motion in the piece's own parameter: the tip arc
/// s on a path piece, the heading on a turn in place (cut into pieces of at most 1/16 rad). The
/// polynomials are quintic Hermite interpolants of the exact values and first two derivatives
/// at the pieces' ends, taken from the inside (the pieces end at the passages, where the
/// derivatives jump, so each one is smooth). Per quantity (base x and y, the base point's arc,
/// the arm joints, the cables):
/// - values and d/ds, d2/ds2 are the Trajectory's own (detail::motion_derivatives and the joint
///   maps); for the cables d2L/ds2 = J q'' + (the directional derivative of J q' along q'), the
///   latter by a central difference of J q' over 1e-5 rad of joint motion;
/// - s(t), s_dot, s_ddot, the heading and the yaw rate come from the timing exactly, as in
///   Trajectory::sample();
/// - rates are the polynomials' derivatives times s_dot (or the yaw rate on a turn).
///
/// Accuracy: the interpolation error of a quintic Hermite is h^6 / 46080 max |f^(6)| on a piece
/// of length h; the pieces of a timing are at most L / 16 long and much shorter where the motion
/// bends. At construction every piece is checked at its midpoint against the exact state and
/// halved (up to 12 times) while a value, or a derivative times the piece's length, is off by
/// more than `tolerance` (rad for angles, x L for lengths); max_angle_error() and
/// max_length_error() report the largest midpoint deviations kept. A piece still off after the
/// 12 halvings is kept as it is and counted: capped_segments() > 0 (within_tolerance() false)
/// says that the table is worse than its tolerance there, by the max_*_error() figures; a caller
/// that needs the tolerance must check it (or ask a Trajectory::sample instead). The tests (test_trajectory.cpp,
/// test_trajectory3.cpp) compare it with Trajectory::sample() at 2 x 10^4 random times per plan and
/// at every piece's start: on planar plans with turns in place, the bundled cavity and random 3-D
/// plans the values keep within 9.1e-10 rad and 8.1e-10 L, the rates within 1.3e-7 of their limits.
///
/// Speed (bench_trajectory, the cavity's trajectory): sample() 114 ns against 1.3 us exact;
/// building the table 7 ms (about one retiming).

#include "hrmplan/planning/trajectory.hpp"

#include <vector>

namespace hrmplan {

class TrajectoryTable {
public:
  /// Tabulates `trajectory` (planar or 3-D). Costs about one retiming; immutable after.
  /// \throws InvalidArgument for a tolerance that is not a finite number > 0.
  /// \param tolerance the largest midpoint deviation kept (angles rad, lengths x L), > 0.
  explicit TrajectoryTable(const Trajectory& trajectory, double tolerance = 1e-9);

  double duration() const noexcept { return duration_; }
  /// The largest deviation from Trajectory::sample() seen at the pieces' midpoints, for angles
  /// (rad) and lengths (plan unit).
  double max_angle_error() const noexcept { return max_angle_error_; }
  double max_length_error() const noexcept { return max_length_error_; }
  /// Segments kept at the depth cap (12 halvings) with their midpoint still beyond `tolerance`.
  std::size_t capped_segments() const noexcept { return capped_; }
  /// True when every segment's midpoint is within `tolerance` (no segment hit the depth cap).
  bool within_tolerance() const noexcept { return capped_ == 0; }
  /// The tolerance the table was built for.
  double tolerance() const noexcept { return tolerance_; }
  /// Number of polynomial pieces.
  std::size_t segments() const noexcept { return segments_.size(); }

  /// The motion at time t (clamped to [0, duration()]), as Trajectory::sample() gives it, from
  /// the tables (sample.work is left untouched). No allocation once `out` has its sizes.
  /// \throws InvalidArgument for a NaN t.
  void sample(double t, TrajectorySample& out) const;

private:
  struct Segment {
    double p0 = 0, p1 = 0;  // parameter range: s on a path piece, the heading on a turn
    std::size_t coef = 0;   // into coef_: 6 rows of `quantities_` values (c0 .. c5)
  };
  struct Piece {
    double t0 = 0, s0 = 0, sd0 = 0, sdd = 0, s_end = 0;  // the timing (Trajectory's piece)
    bool turn = false;
    double h0 = 0, r0 = 0, rdd = 0;  // turn: heading, yaw rate, yaw acceleration at t0
    double heading = 0;              // path piece: the base heading (constant)
    std::size_t first = 0, count = 0;  // its segments
  };
  // Quantities: 0 base x, 1 base y, 2 the base point's arc, then the arm joints, then the cables.
  int joints_ = 0, cables_ = 0, quantities_ = 0;
  std::vector<Piece> pieces_;
  std::vector<Segment> segments_;
  std::vector<double> coef_;
  double duration_ = 0, max_angle_error_ = 0, max_length_error_ = 0, tolerance_ = 0;
  std::size_t capped_ = 0;
};

}  // namespace hrmplan
