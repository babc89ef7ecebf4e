#pragma once
/// \file
/// URDF export of an `Hrm` model, so that ROS / MoveIt / RViz / Pinocchio / Drake / PyBullet can
/// load the arm.
///
/// ## What the URDF holds
/// - Links: `base_link` (the base frame B), then per universal joint k = 0..n-1 a massless
///   `pair_<k>_cross` (the cross between the pair's two revolute axes) and `link_<k>` (frame F_k
///   of hrm_model.hpp: origin at pair k's centre, +x along link k), and `tip` (T_B_E).
/// - Joints: one revolute joint per arm angle, named `theta_1` ... `theta_2n` and in that order
///   (the order of `arm_joints` and of q: Table II, pair k's first axis is theta_{2k+1}).
///   `theta_{2k+1}`: parent `link_{k-1}` (`base_link` for k = 0), origin [d_l, 0, 0] (0 for
///   k = 0), axis the pair's first axis (z or -y); `theta_{2k+2}`: parent `pair_<k>_cross`,
///   origin 0, the second axis. Limits [-joint_limit, +joint_limit]. `tip_joint` is fixed:
///   `link_<n-1>` to `tip`, origin [tip_offset, 0, 0].
///   Every frame has the identity rotation at q = 0, so the URDF's product
///   origin_1 Rot(axis_1, q_1) ... equals the POE of eq. (1): link_<k> is F_k(q), tip T_B_E(q).
/// - Geometry: each link_<k> carries the link's capsule (radius d_w, from P_k to P_{k+1}) as
///   visual and collision geometry. URDF has no capsule primitive, so the capsule is written as
///   its exact union: a cylinder (radius d_w, length d_l or tip_offset, axis along +x) and a
///   sphere of radius d_w at each end. With d_w = 0 the links have no geometry (a URDF
///   cylinder needs a radius > 0).
/// - No <inertial>: the model has no mass data; URDF links without one are massless.
///
/// ## The mobile base: a fixed `base_link` driven from outside (the ROS convention)
/// The differential-drive platform is not written as joints. Its motion is non-holonomic
/// (it cannot slide sideways), which no URDF joint expresses: a planar joint or an x / y / yaw
/// joint triple would let IK, planners and Pinocchio's Jacobians move the base sideways. ROS
/// instead drives `base_link` from outside (the `odom` -> `base_link` transform of REP 105), so
/// the URDF's joints are exactly the 2n arm angles and match `arm_joints` one to one. The base
/// pose b = (x, y, heading) of hrmplan is that transform: T_W_B = [Rz(heading), (x, y, 0)]
/// (in metres after scaling). The same file serves `BaseType::fixed` models.
///
/// ## Units
/// URDF lengths are metres. The model's lengths are multiplied by `UrdfOptions::scale`
/// (metres per model unit); 0 (the default) takes it from the model's `units`
/// (metres_per_unit(): "mm" gives 1e-3, so the bundled arm's 128.5 mm links become 0.1285 m).
/// Numbers are written with 17 significant digits (doubles round-trip exactly).

#include <string>
#include <vector>

#include "hrmplan/kinematics/hrm_model.hpp"

namespace hrmplan {

/// Options of the URDF writer.
struct UrdfOptions {
  std::string robot_name = "hrm";  ///< <robot name>; letters, digits, '_', '-', '.' only
  double scale = 0.0;              ///< metres per model length unit; 0 = metres_per_unit(units)
  double effort_limit = 1.0;       ///< <limit effort> of every joint (N m): the model has no dynamics
  double velocity_limit = 1.0;     ///< <limit velocity> of every joint (rad/s)
  bool geometry = true;            ///< write the links' capsules (visual and collision)
};

/// Metres per unit for "m", "dm", "cm", "mm", "um", "in", "ft"; 0 for any other name.
double metres_per_unit(const std::string& units);

/// The names of the URDF's revolute joints in q order: "theta_1" ... "theta_2n".
std::vector<std::string> urdf_joint_names(const Hrmd& model);

/// The URDF (XML text) of \p model (see the file doc).
/// \throws InvalidArgument if the robot name is empty or has other characters than letters,
///   digits, '_', '-' and '.'; if scale is negative or not finite; if scale is 0 and the model's
///   units have no known length in metres; or if effort_limit / velocity_limit are not finite and >= 0.
std::string urdf_text(const Hrmd& model, const UrdfOptions& options = {});

/// Writes urdf_text(model, options) to \p path atomically (a temporary file in the same
/// directory, then a rename): on any error nothing is written.
/// \throws InvalidArgument as urdf_text; FormatError if the file cannot be written.
void write_urdf(const std::string& path, const Hrmd& model, const UrdfOptions& options = {});

}  // namespace hrmplan
