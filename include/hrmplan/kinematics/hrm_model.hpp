#pragma once
/// \file
/// The paper's hyper-redundant manipulator (Section 2, Table II, eq. 1) as an immutable model:
/// n universal joints (default 8, so 16 revolute joints) on a 2-DOF differential-drive base.
///
/// ## Frames and joint order
/// - Base frame B: origin at the centre of universal joint 0, +x along the straight arm,
///   +z up. The world frame W has the same axes when the base pose is (0, 0, 0).
/// - Universal joint (pair) k = 0..n-1 sits at q_k = [k d_l, 0, 0] at home. Its two revolute
///   axes intersect there. Table II read literally: pair 0 = (z, -y), pair 1 = (-y, z),
///   alternating ("yaw_pitch" = first axis z then -y; "pitch_yaw" = -y then z). Rotation about
///   -y by +theta turns +x towards +z (pitch up); rotation about z by +theta turns +x towards +y.
/// - Joint vector q (2n values, rad): q[2k] is pair k's first axis, q[2k+1] its second, i.e.
///   theta_1, theta_2, ... of Table II in order.
/// - Tip frame E: at home at [(n-1) d_l + tip_offset, 0, 0] with identity rotation
///   (tip_offset = d_l by default: one link beyond the last pair, x = 8 d_l for the paper).
/// - POE (eq. 1): T_B_E(q) = exp(xi_1^ q_1) ... exp(xi_2n^ q_2n) T_B_E(0), twists [v; omega] in
///   B with v_i = -omega_i x q_i. `poe_chain()` returns exactly this generic chain.
/// - Backbone points P_0..P_n (n+1 points, base frame): P_k = centre of pair k (P_0 = origin),
///   P_n = tip. |P_{k+1} - P_k| = d_l for k < n-1 and |P_n - P_{n-1}| = tip_offset.
/// - Frames F_0..F_n (n+1 poses, base frame): F_k (k < n) = frame of link k, origin P_k,
///   rotation after both joints of pair k (its +x points along link k towards P_{k+1});
///   F_n = T_B_E (origin P_n, same rotation as F_{n-1}).
///
/// ## Jacobians (twists ordered [v; omega], base frame)
/// - space Jacobian J_s (6 x 2n): V_s = J_s qdot with (dT_B_E/dt) T_B_E^-1 = V_s^; v_s is the
///   velocity of the body point at B's origin (not of the tip), omega_s the angular velocity.
/// - body Jacobian J_b = Ad_{T_B_E^-1} J_s: V_b = J_b qdot, T^-1 dT/dt = V_b^; v_b is the tip
///   origin's velocity expressed in E.
///
/// ## The wheeled base (18 DOF for the paper's arm)
/// A differential-drive platform moving in the world x-y plane, pose b = (x, y, heading):
/// T_W_B(b) = [Rz(heading), (x, y, 0)]. Its 2 DOF are the forward speed u (along the
/// platform's +x, length unit/s) and the yaw rate r (rad/s):
///   xdot = u cos(heading), ydot = u sin(heading), headingdot = r.
/// World FK: T_W_E = T_W_B(b) T_B_E(q); world backbone points = T_W_B(b) P_k.
/// World space Jacobian (6 x (2 + 2n)) for the velocity vector [u, r, qdot]:
///   column 0 = [cos h, sin h, 0; 0, 0, 0] (translation along the heading),
///   column 1 = [y, -x, 0; 0, 0, 1]       (rotation about the vertical through (x, y)),
///   columns 2.. = Ad_{T_W_B} J_s(q);
/// so V_s^W = J (u, r, qdot) with (dT_W_E/dt) T_W_E^-1 = V_s^W. The world body Jacobian is
/// Ad_{T_W_E^-1} times it (= [Ad_{T_B_E^-1} Ad_{T_W_B}^-1 base columns, J_b(q)]).
/// A `BaseType::fixed` model has no base DOF: its world Jacobians have 2n columns.
///
/// ## Units
/// Lengths in the model's unit (the paper robot and its file use mm), angles in rad.
///
/// ## Threading and allocation
/// `Hrm` is immutable: every query is const, thread-safe and keeps its scratch on the stack
/// (the "workspace" is per call, so no Model/Data split is needed). Calls writing into
/// caller-provided buffers do not allocate. The double instantiation is compiled in the
/// library with SIMD kernels (runtime dispatch between baseline x86-64, AVX2 and AVX-512; a
/// batch equals a loop of single calls bit for bit on all of them).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hrmplan/kinematics/cable_layout.hpp"
#include "hrmplan/kinematics/poe_chain.hpp"
#include "hrmplan/math/se3.hpp"

namespace hrmplan {

/// The axis order of one universal joint (pair), both axes through the pair's centre.
enum class PairOrder : unsigned char {
  pitch_yaw = 0,  ///< first axis -y (pitch), second z (yaw): pairs 1, 3, 5, 7 of the paper
  yaw_pitch = 1,  ///< first axis z (yaw), second -y (pitch): pairs 0, 2, 4, 6 of the paper
};

/// What carries the arm's base frame.
enum class BaseType : unsigned char {
  fixed = 0,               ///< the arm base frame is fixed in the world (0 base DOF)
  differential_drive = 1,  ///< planar wheeled base: forward speed and yaw rate (2 DOF)
};

/// Name of a pair order in the robot file: "z,-y" (yaw_pitch) or "-y,z" (pitch_yaw).
const char* to_string(PairOrder order);
/// "fixed" or "differential_drive".
const char* to_string(BaseType base);

/// The parameters an `Hrm` is built from (and what the robot JSON file holds). Plain data.
struct HrmParameters {
  int universal_joints = 8;          ///< n: number of universal joints (pairs), >= 1
  double link_length = 128.5;        ///< d_l: distance between consecutive pair centres (length unit, > 0)
  std::optional<double> tip_offset;  ///< last pair centre to tip along the last link (> 0); empty = link_length
  std::vector<PairOrder> pair_orders;  ///< per pair; empty = Table II (yaw_pitch, pitch_yaw, alternating)
  BaseType base = BaseType::differential_drive;  ///< the paper's 2-DOF wheeled platform
  double half_width = 25.0;          ///< d_w: link half width for collision checks (length unit, >= 0; Sec. 5.1)
  double joint_limit = 1.5707963267948966;  ///< |angle| bound of every joint (rad, in (0, pi])
  std::string units = "mm";          ///< the length unit of the numbers above
  CableLayout cables;                ///< cable routing (owned by the cable kinematics; stored here)

  /// The paper's arm (Tables I and II): 8 pairs, d_l = 128.5 mm, tip one link beyond pair 7.
  static HrmParameters paper();

  /// Checks every parameter. Returns an empty string when valid, otherwise the first problem
  /// as "key: must be ..., got ..." (key paths as in the robot JSON file).
  std::string problem() const;
  /// Throws InvalidArgument naming the first bad parameter (see problem()); returns true if valid.
  bool validate() const;
};

/// Reads a robot JSON file ("format": "hrmplan-robot/1"; keys as the HrmParameters fields, pair
/// orders as "pair_axes": [["z", "-y"], ["-y", "z"], ...], cables as {"rho", "h", "hole_angles",
/// "end_joint"}). Missing keys take the defaults of HrmParameters; unknown keys are ignored.
/// \throws FormatError "<path>: <key path>: <problem>", e.g. "robot.json: link_length: must be > 0, got -1".
HrmParameters read_robot_json(const std::string& path);
/// Parses robot JSON text; \p source names it in error messages.
HrmParameters parse_robot_json(const std::string& text, const std::string& source = "<string>");
/// The robot JSON text of \p params (pretty-printed, every key written).
std::string robot_json_text(const HrmParameters& params);
/// Writes robot_json_text(params) to \p path atomically (a temporary file in the same directory,
/// then a rename: a failed write leaves an existing file untouched).
/// \throws FormatError if it cannot be written.
void write_robot_json(const std::string& path, const HrmParameters& params);

/// The paper's HRM. Construct from `HrmParameters` (validated) or take `Hrm::paper()`.
/// \tparam Scalar double (compiled, SIMD kernels) or float (header templates).
template <class Scalar>
class Hrm {
public:
  using Pose = Matrix4<Scalar>;                                                      ///< 4x4 homogeneous
  using Points = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>;          ///< (n+1) x 3
  using Poses = PoseRows<Scalar>;                                                    ///< rows of 16 (row-major 4x4)
  using JointVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;                      ///< 2n angles (rad)
  using Jacobian = Eigen::Matrix<Scalar, 6, Eigen::Dynamic>;                         ///< 6 x columns
  using Rows = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  ///< batch buffers
  using BasePose = Vector3<Scalar>;                                                  ///< (x, y, heading)

  /// Builds the model. \throws InvalidArgument if `params.validate()` fails.
  explicit Hrm(const HrmParameters& params);
  /// The paper's arm: `Hrm(HrmParameters::paper())`.
  static Hrm paper() { return Hrm(HrmParameters::paper()); }
  /// Loads a robot JSON file (see robot_io.hpp). \throws FormatError naming file and key path.
  static Hrm from_json(const std::string& path);
  /// Writes the parameters to a robot JSON file. \throws FormatError if the file cannot be written.
  void to_json(const std::string& path) const;

  const HrmParameters& parameters() const { return params_; }
  const CableLayout& cables() const { return params_.cables; }  ///< the stored cable layout
  int universal_joints() const { return n_; }       ///< n
  int num_joints() const { return 2 * n_; }         ///< 2n arm joints
  int num_points() const { return n_ + 1; }         ///< backbone points / frames
  int num_base_dofs() const { return params_.base == BaseType::differential_drive ? 2 : 0; }
  int num_dofs() const { return num_base_dofs() + num_joints(); }  ///< 18 for the paper robot
  Scalar link_length() const { return d_l_; }       ///< d_l (length unit)
  Scalar tip_offset() const { return tip_; }        ///< length unit
  Scalar half_width() const { return Scalar(params_.half_width); }
  Scalar joint_limit() const { return Scalar(params_.joint_limit); }
  PairOrder pair_order(int k) const;                ///< \throws InvalidArgument if k is out of range
  BaseType base_type() const { return params_.base; }
  /// T_B_E(0): translation [(n-1) d_l + tip_offset, 0, 0].
  Pose home_pose() const;
  /// The same arm as a generic POE chain (screws of Table II in B, home T_B_E(0), joint homes
  /// at the pair centres): the reference the fast kernels are tested against.
  PoeChain<Scalar, Eigen::Dynamic> poe_chain() const;

  /// Throws InvalidArgument unless q has 2n finite values ("q: expected 16 joint values, got 15",
  /// "q[3]: expected a finite joint angle, got nan").
  void check_joints(const Eigen::Ref<const JointVector>& q) const;

  // ---- forward kinematics, one configuration (q: 2n angles, rad) ----
  /// Tip pose T_B_E(q) (eq. 1).
  Pose tip_pose(const Eigen::Ref<const JointVector>& q) const;
  /// Backbone points P_0..P_n in B into \p out ((n+1) x 3).
  void backbone(const Eigen::Ref<const JointVector>& q, Eigen::Ref<Points> out) const;
  Points backbone(const Eigen::Ref<const JointVector>& q) const;  ///< allocating convenience
  /// Frames F_0..F_n (see file doc; F_n = T_B_E) into \p out ((n+1) x 16, row-major 4x4 rows).
  void frames(const Eigen::Ref<const JointVector>& q, Eigen::Ref<Poses> out) const;
  Poses frames(const Eigen::Ref<const JointVector>& q) const;  ///< allocating convenience

  // ---- batched forward kinematics: Q is N x 2n (one configuration per row) ----
  /// Backbones into \p out (N x 3(n+1): row c = P_0 x, y, z, P_1 x, ...).
  void backbone_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const;
  /// Frames into \p out (N x 16(n+1): row c = F_0 row-major, F_1, ..., F_n).
  void frames_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const;
  /// Tip poses into \p out (N x 16, row-major 4x4 per row).
  void tip_pose_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const;

  // ---- Jacobians of the tip frame ----
  /// Space Jacobian J_s(q) (6 x 2n), twist [v; omega] in B.
  Jacobian space_jacobian(const Eigen::Ref<const JointVector>& q) const;
  /// Body Jacobian J_b(q) = Ad_{T_B_E^-1} J_s (6 x 2n), twist in E.
  Jacobian body_jacobian(const Eigen::Ref<const JointVector>& q) const;
  /// Batched J_s into \p out (N x 12n: row c = J_s row-major, 6 rows of 2n).
  void space_jacobian_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const;
  /// Batched J_b, layout as space_jacobian_batch.
  void body_jacobian_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const;

  // ---- world frame (base pose b = (x, y, heading)) ----
  /// T_W_E = T_W_B(b) T_B_E(q).
  Pose world_tip_pose(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q) const;
  /// World backbone points T_W_B(b) P_k into \p out ((n+1) x 3).
  void world_backbone(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q,
                      Eigen::Ref<Points> out) const;
  /// World frames T_W_B(b) F_k into \p out ((n+1) x 16).
  void world_frames(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q,
                    Eigen::Ref<Poses> out) const;
  /// World space Jacobian (6 x num_dofs()) for [u, r, qdot] (see file doc).
  Jacobian world_space_jacobian(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q) const;
  /// World body Jacobian Ad_{T_W_E^-1} world_space_jacobian (6 x num_dofs()).
  Jacobian world_body_jacobian(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q) const;
  /// Batched world backbones: bases N x 3, Q N x 2n, out N x 3(n+1).
  void world_backbone_batch(const Eigen::Ref<const Rows>& bases, const Eigen::Ref<const Rows>& Q,
                            Eigen::Ref<Rows> out) const;
  /// Batched world tip poses: bases N x 3, Q N x 2n, out N x 16.
  void world_tip_pose_batch(const Eigen::Ref<const Rows>& bases, const Eigen::Ref<const Rows>& Q,
                            Eigen::Ref<Rows> out) const;

  // ---- backbone inverse ----
  /// Default relative tolerance of the link-length check in joints_from_backbone:
  /// 1e-6 for double (as in the scene format), 1e-4 for float.
  static Scalar default_backbone_tolerance();
  /// Joint angles from the n+1 backbone points (base frame, P_0 at the origin), closed form per
  /// universal joint: with R_{k-1} the rotation of link k-1 (identity before pair 0), the unit
  /// direction u = R_{k-1}^T (P_{k+1} - P_k)/|.| gives, for (z, -y): a = atan2(u_y, u_x),
  /// b = atan2(u_z, hypot(u_x, u_y)); for (-y, z): a = atan2(u_z, u_x),
  /// b = atan2(u_y, hypot(u_x, u_z)). Branch: |second angle| <= pi/2, first in (-pi, pi]; at
  /// |b| = pi/2 the first angle is undetermined: it is taken from atan2 of the rounding residue, or
  /// 0 when the residue is exactly 0 (always consistent with the frame passed on to the next pairs).
  /// \throws InvalidArgument if rel_tol is not in [0, 1) (1 would admit zero-length links), there
  ///   are not n+1 points, a value is not finite, |P_0| exceeds
  ///   rel_tol d_l, or a consecutive distance differs from d_l (tip_offset for the last link)
  ///   by more than rel_tol times it (the message names the index and the distance).
  void joints_from_backbone(const Eigen::Ref<const Points>& points, Eigen::Ref<JointVector> q,
                            Scalar rel_tol = default_backbone_tolerance()) const;
  JointVector joints_from_backbone(const Eigen::Ref<const Points>& points,
                                   Scalar rel_tol = default_backbone_tolerance()) const;
  /// Batched: P is N x 3(n+1) (backbone_batch layout), out N x 2n.
  void joints_from_backbone_batch(const Eigen::Ref<const Rows>& P, Eigen::Ref<Rows> out,
                                  Scalar rel_tol = default_backbone_tolerance()) const;

  // ---- planar special case (the arm's x-z plane) ----
  /// Arm joints of a plan in the arm's x-z plane: the -y (pitch) joint of pair k gets
  /// planar[k] (the relative angle from link k-1 to link k, positive turning +x towards +z),
  /// every z (yaw) joint 0. Link k then points along (cos phi_k, 0, sin phi_k) with
  /// phi_k = planar[0] + ... + planar[k]. \p planar: n values (rad). Returns 2n.
  JointVector arm_joints_from_planar(const Eigen::Ref<const JointVector>& planar) const;
  /// Inverse of arm_joints_from_planar. \throws InvalidArgument if a z joint exceeds \p tol (rad).
  JointVector planar_from_arm_joints(const Eigen::Ref<const JointVector>& q, Scalar tol = Scalar(1e-9)) const;
  /// Batched: planar N x n -> out N x 2n.
  void arm_joints_from_planar_batch(const Eigen::Ref<const Rows>& planar, Eigen::Ref<Rows> out) const;
  /// Batched: Q N x 2n -> out N x n.
  void planar_from_arm_joints_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out,
                                    Scalar tol = Scalar(1e-9)) const;
  /// Index in q of pair k's -y (pitch) joint and of its z (yaw) joint.
  int pitch_joint(int k) const;
  int yaw_joint(int k) const;

private:
  void check_batch(const Eigen::Ref<const Rows>& Q, const char* name) const;
  void check_out(const Eigen::Ref<Rows>& out, Eigen::Index rows, Eigen::Index cols, const char* name) const;
  void fk_raw(const Scalar* q, Scalar* points, Scalar* frames, Scalar* tip) const;
  void fk_batch_raw(Eigen::Index count, const Scalar* q, Eigen::Index q_stride, Scalar* points,
                    Eigen::Index p_stride, Scalar* frames, Eigen::Index f_stride, Scalar* tip,
                    Eigen::Index t_stride) const;
  void jacobian_from_frames(const Scalar* frames, Scalar* J, Eigen::Index col_stride, bool body) const;
  void jacobian_batch_raw(Eigen::Index count, const Scalar* q, Eigen::Index q_stride, Scalar* J,
                          Eigen::Index j_stride, bool body) const;
  void inverse_raw(const Scalar* points, Scalar* q, Scalar rel_tol, Eigen::Index row) const;
  void check_backbone_raw(const Scalar* points, Scalar rel_tol, Eigen::Index row) const;

  HrmParameters params_;
  int n_;
  Scalar d_l_;
  Scalar tip_;
  std::vector<unsigned char> yaw_pitch_;  // per pair, for the kernels
};

using Hrmd = Hrm<double>;
using Hrmf = Hrm<float>;

namespace detail {
/// Which SIMD kernel the double FK uses: "avx512", "avx2" or "baseline" (chosen at start-up
/// from the CPU; HRMPLAN_KINEMATICS_ISA=baseline|avx2|avx512 in the environment lowers it).
const char* kinematics_isa();
/// Forces a kernel (tests and benchmarks compare them); returns false if the CPU lacks it.
bool set_kinematics_isa(const std::string& name);
/// Vectorised double sin/cos of \p n angles (the kernels' polynomial; exposed for its tests).
void sincos_poly(const double* x, double* s, double* c, long n);

/// The double FK kernels (src/kinematics/hrm_kernels.cpp). Raw buffers, rows with strides (in doubles).
void hrm_fk_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                   const double* q, double* points, double* frames, double* tip);
void hrm_fk_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                         long count, const double* q, long q_stride, double* points, long p_stride,
                         double* frames, long f_stride, double* tip, long t_stride);
/// Batched backbone inverse of validated backbones (finite, consecutive points one link apart):
/// points row c at points + c * p_stride (3(n+1) values), angles to q + c * q_stride (2n).
void hrm_inverse_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                              long count, const double* points, long p_stride, double* q, long q_stride);
/// The kernels' branch-free atan2 (exposed for its accuracy test).
double atan2_poly(double y, double x);
/// Batched tip-frame Jacobians (J_s, or J_b if \p body), row-major 6 x 2n per configuration at
/// jac + c * j_stride, computed lane-parallel inside the FK sweep; count = 1 is the single call.
void hrm_jacobian_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                               long count, const double* q, long q_stride, double* jac, long j_stride, bool body);
}  // namespace detail

extern template class Hrm<double>;

}  // namespace hrmplan

#include "hrmplan/kinematics/detail/hrm_model_impl.hpp"
