#pragma once
/// \file
/// Joint space to cable space of the cable-driven arm (paper Sec. 2.2.2): the lengths of all
/// driving cables (paper: 24) from the 2n arm joint angles (paper: 16), their Jacobian J_L_q and
/// the inverse map (lengths to joint angles).
///
/// ## The arm (Table II) and its joint vector
/// Universal joint k (k = 0..n-1) has its centre on the arm's backbone (arm x axis) at
/// x = k d_l. Its two revolute axes, in order, are (z, -y) for even k and (-y, z) for odd k;
/// q[2k] is the angle about the first axis and q[2k+1] about the second, and the arm is the POE
/// product e^{xi_0 q_0} e^{xi_1 q_1} ... (the first axis of a pair is the outer one). The arm's
/// cross-section is its y-z plane.
///
/// ## Disk frames: how a pair maps to eq. (3)
/// Eq. (3) rotates first about y_M (theta_M) and then about the rotated x_M (theta_N), with the
/// disk normal z_M along the backbone. For joint k we take the right-handed disk frame M whose
/// z_M is the arm's +x and whose y_M is the pair's first axis; x_M = y_M x z_M then lies on the
/// line of the second axis (R_arm_M = [x_M y_M z_M], see disk_rotation()):
///
/// | pair k | axes    | x_M  | y_M  | z_M | theta_M  | theta_N    | phi (from psi) |
/// |--------|---------|------|------|-----|----------|------------|----------------|
/// | even   | (z, -y) | +y   | +z   | +x  | q[2k]    | -q[2k+1]   | psi            |
/// | odd    | (-y, z) | +z   | -y   | +x  | q[2k]    | +q[2k+1]   | psi - pi/2     |
///
/// For even pairs no right-handed frame with z_M = +x can have y_M = +z and x_M = -y (that
/// frame is left-handed), so there x_M is +y, the opposite of the second axis -y, and
/// theta_N = -q[2k+1]. With these frames the pair's rotation about the joint centre, written in
/// M, is exactly e^{xi_1 theta_M} e^{xi_2 theta_N} of eq. (3), and disk N (on the next link) is
/// at 2h along z_M from M at home: disk M is at x = k d_l - h, disk N at x = k d_l + h.
///
/// ## Hole angles
/// A hole at physical angle psi (CableLayout::hole_angles: in the arm's y-z plane, from +y
/// towards +z) is at rho (cos psi y + sin psi z) = rho (cos phi x_M + sin phi y_M): phi = psi
/// on even joints, phi = psi - pi/2 on odd joints (hole_phi()).
///
/// ## Cable length
/// Cable c crosses joints 0..end_joint[c]; its length is sum_k L_c(theta_M,k, theta_N,k,
/// phi_k(psi_c)) of eq. (4): the variable part of the cable's path. The segments inside the
/// rigid links (d_l - 2h each) and up to the driving module are constant and not included.
/// At q = 0 every cable is 2h (end_joint + 1) long.
///
/// ## Evaluation
/// Each joint's sin/cos are shared by all cables crossing it. Expanding eq. (4)'s square,
///   L^2 = 2(rho^2 + h^2) - 2 (C - h e_z)^T R (C + h e_z)
///       = a0 + a1 cos(psi) + b1 sin(psi) + a2 cos(2 psi) + b2 sin(2 psi),
/// with five coefficients per joint (from sin/cos of its two angles) and four constants per
/// cable, so each (joint, cable) crossing costs four multiply-adds and one square root. The
/// expansion loses about log2(4 (rho^2 + h^2) / L^2) bits to cancellation: nothing at the
/// default layout's working lengths (~2h), more as a crossing's length approaches 0.
///
/// ## Valid range
/// Eq. (4) is a straight cable between two holes. It stays physical while each joint's bend
/// (the angle between its disk normals, acos(cos theta_M cos theta_N)) is below
/// CableLayout::max_bend_angle() = 2 atan(h/rho) (90 deg for CableLayout::paper(), its joint limit); beyond
/// that the cable on the inside of the bend would pass through the disks, which have collided.
/// The functions here evaluate the formula anyway; the inverse solver is reliable inside that
/// range (see joints_from_lengths()).
///
/// Units: angles rad, lengths in the layout's length unit (mm for CableLayout::paper()).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hrmplan/kinematics/cable_layout.hpp"
#include "hrmplan/kinematics/universal_joint.hpp"

namespace hrmplan {

/// Settings of the inverse cable kinematics (damped Gauss-Newton / Levenberg-Marquardt).
struct CableInverseOptions {
  int max_iterations = 100;        ///< accepted steps at most (>= 1)
  /// converged when ||L(q) - L*||_2 <= this (length unit); <= 0 picks
  /// 64 eps sqrt(m) max(1, max_c L*_c, 2 h n), eps the Scalar's machine epsilon.
  double residual_tolerance = 0.0;
  double initial_damping = 1e-3;   ///< initial lambda of (J^T J + lambda diag(J^T J)) dq = -J^T r (> 0)
  double max_step = 0.5;           ///< largest change of any joint angle per step (rad, > 0)
};

/// Outcome of joints_from_lengths(). Not converging is an outcome, not an error.
template <class Scalar>
struct CableInverseReport {
  bool converged = false;    ///< residual_norm <= the residual tolerance
  int iterations = 0;        ///< accepted steps taken
  Scalar residual_norm = 0;  ///< ||L(q) - L*||_2 at the returned q (length unit)
  std::string message;       ///< what happened, in words (stalled / iteration limit / converged)
  /// True when converged.
  explicit operator bool() const { return converged; }
};

/// Cable kinematics of an arm with n universal joints and a CableLayout: immutable after
/// construction (it precomputes each cable's hole constants), so one object can serve many
/// threads. m = layout.cables(), the joint vector has 2n entries (see the file comment).
template <class Scalar>
class CableKinematics {
public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using RowMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Report = CableInverseReport<Scalar>;

  /// \param layout validated here (CableLayout::validate()).
  /// \param universal_joints n >= 1, and every layout.end_joint[c] < n.
  /// \throws InvalidArgument naming the bad field, index and value.
  CableKinematics(const CableLayout& layout, int universal_joints);

  const CableLayout& layout() const { return layout_; }  ///< the layout (as given)
  int universal_joints() const { return n_; }            ///< n
  int dof() const { return 2 * n_; }                     ///< 2n joint angles
  int cables() const { return m_; }                      ///< m cables
  /// Whether cable c crosses universal joint k (so depends on q[2k], q[2k+1]): k <= end_joint[c].
  bool crosses(int c, int k) const { return k <= layout_.end_joint[c]; }

  /// Sign s_k with theta_N = s_k q[2k+1]: -1 for even k, +1 for odd k (theta_M = q[2k] always).
  static int theta_n_sign(int k) { return (k % 2 == 0) ? -1 : 1; }
  /// (theta_M, theta_N) of eq. (3) for pair k from its arm angles (q[2k], q[2k+1]).
  static Eigen::Matrix<Scalar, 2, 1> universal_joint_angles(int k, Scalar q_first, Scalar q_second);
  /// phi of eq. (4) on joint k for a physical hole angle psi (rad): psi (even k), psi - pi/2 (odd k).
  static Scalar hole_phi(int k, Scalar psi);
  /// R_arm_M of joint k: columns x_M, y_M, z_M in arm coordinates (right-handed, z_M = +x).
  static Eigen::Matrix<Scalar, 3, 3> disk_rotation(int k);

  /// Cable lengths for one configuration.
  /// \param q (2n,) joint angles (rad), finite.
  /// \param[out] lengths (m,) lengths (length unit).
  /// \throws InvalidArgument on a wrong size or a non-finite angle (naming index and value).
  void lengths(Eigen::Ref<const Vector> q, Eigen::Ref<Vector> lengths) const;
  /// Cable lengths for one configuration, returned (allocates the result).
  Vector lengths(Eigen::Ref<const Vector> q) const;
  /// Cable lengths of a batch, one configuration per row, into the caller's buffer; no
  /// allocation. Row i of the result equals lengths(q.row(i)) exactly.
  /// \param q (N, 2n) row-major; \param[out] lengths (N, m) row-major.
  void lengths_batch(Eigen::Ref<const RowMatrix> q, Eigen::Ref<RowMatrix> lengths) const;

  /// Analytic Jacobian J_L_q = dL/dq (m, 2n): entry (c, i) is 0 unless cable c crosses joint
  /// i/2. A crossing whose length is exactly 0 (no derivative) contributes 0.
  /// \param[out] J_L_q (m, 2n), any storage with unit inner stride.
  /// \param[out] lengths optional (m,): the lengths, computed on the way.
  void jacobian(Eigen::Ref<const Vector> q, Eigen::Ref<Matrix> J_L_q,
                std::optional<Eigen::Ref<Vector>> lengths = std::nullopt) const;
  /// Jacobians of a batch: row i of J holds configuration i's (m, 2n) Jacobian in row-major
  /// order (entry (c, j) at column c 2n + j), so an (N, m, 2n) C-order array maps onto it.
  /// \param q (N, 2n); \param[out] J (N, m 2n) row-major.
  void jacobian_batch(Eigen::Ref<const RowMatrix> q, Eigen::Ref<RowMatrix> J) const;
  /// The cable lengths at q and their rates J_L_q q_dot for joints moving at q_dot, crossing by
  /// crossing (no Jacobian is formed: what a control loop needs per sample). No allocation.
  /// \param q, q_dot (2n,); \param[out] lengths, rates (m,).
  /// \throws InvalidArgument for a wrong size or a non-finite entry (naming it).
  void length_rates(Eigen::Ref<const Vector> q, Eigen::Ref<const Vector> q_dot, Eigen::Ref<Vector> lengths,
                    Eigen::Ref<Vector> rates) const;

  /// Joint angles that give the target cable lengths (inverse cable kinematics): damped
  /// Gauss-Newton (Levenberg-Marquardt) least squares on the analytic Jacobian, with steps
  /// limited to options.max_step. m >= 2n cables make it (over)determined; it converges from
  /// q = 0 for arms bent well inside the valid range (tested: every angle within +-0.6 rad for
  /// the paper layout); far outside, or for lengths no configuration has, it reports
  /// non-convergence with the best q it found (a local least-squares minimum).
  /// \param target (m,) lengths (length unit), in [0, max_planar_magnitude()] (1e75 for double; core/numeric_range.hpp).
  /// \param[in,out] q (2n,): start on entry (finite), result on return.
  /// \throws InvalidArgument on wrong sizes, non-finite or negative inputs, bad options.
  Report joints_from_lengths(Eigen::Ref<const Vector> target, Eigen::Ref<Vector> q,
                             const CableInverseOptions& options = {}) const;
  /// Batched inverse: row i of q (start on entry, result on return) for row i of target.
  /// \param target (N, m); \param[in,out] q (N, 2n). All input is checked before any solve.
  /// \return one report per row.
  std::vector<Report> joints_from_lengths_batch(Eigen::Ref<const RowMatrix> target,
                                                Eigen::Ref<RowMatrix> q,
                                                const CableInverseOptions& options = {}) const;

private:
  void check_q(const Scalar* q, Eigen::Index size, const char* name, Eigen::Index row) const;
  void check_target(const Scalar* L, Eigen::Index size, Eigen::Index row) const;
  void check_options(const CableInverseOptions& o) const;
  // Kernels on raw pointers (sizes already checked). J at J[c * rs + i * cs].
  void lengths_kernel(const Scalar* q, Scalar* out) const;
  void jacobian_kernel(const Scalar* q, Scalar* J, Eigen::Index rs, Eigen::Index cs, Scalar* len) const;
  void length_rates_kernel(const Scalar* q, const Scalar* q_dot, Scalar* len, Scalar* rate) const;
  // Calls f(k, c, L, dL/dq_2k, dL/dq_2k+1, has_rates) for every crossing of cable c over joint
  // k at q: the crossing's length and its two angle derivatives (clamped to the holes' speed;
  // has_rates is false where the length is 0 and there is no derivative).
  template <class F>
  void for_each_crossing(const Scalar* q, F&& f) const;
  struct Workspace;
  Report solve(const Scalar* target, Scalar* q, const CableInverseOptions& o, Workspace& w) const;

  CableLayout layout_;
  int n_ = 0;
  int m_ = 0;
  Scalar rho_{}, h_{};
  // Per cable: cos psi, sin psi, cos 2psi, sin 2psi (layout order).
  Vector cpsi_, spsi_, c2psi_, s2psi_;
  // Joint k crosses the cables of runs run_offset_[k] .. run_offset_[k+1]-1; run r is the
  // contiguous cable range [run_begin_[r], run_end_[r]) (one run per joint when the layout is
  // ordered by end joint, like CableLayout::paper()).
  std::vector<int> run_offset_, run_begin_, run_end_;
};

using CableKinematicsd = CableKinematics<double>;  ///< double precision
using CableKinematicsf = CableKinematics<float>;   ///< single precision
using CableInverseReportd = CableInverseReport<double>;  ///< double report
using CableInverseReportf = CableInverseReport<float>;   ///< float report

}  // namespace hrmplan

#include "hrmplan/kinematics/detail/cable_kinematics.hxx"

namespace hrmplan {
// Compiled once in src/kinematics/cable_kinematics.cpp; float (and other Scalars) instantiate from the headers.
extern template class CableKinematics<double>;
}  // namespace hrmplan
