#pragma once
/// \file
/// Where the driving cables run: hole radius, disk height and hole angles (paper Sec. 2.2.2).
///
/// The paper gives none of these numbers; the defaults of `CableLayout::paper()` are ours and
/// documented there. Owned by the cable-kinematics module (kinematics/cable_kinematics.hpp),
/// which also documents the frames and the hole-angle convention.

#include <string>
#include <vector>

namespace hrmplan {

/// The routing of the driving cables through the universal joints of an arm.
///
/// Cable c ends at universal joint `end_joint[c]` (0-based, base first) and so crosses the
/// joints 0 .. end_joint[c]; its length is the sum of eq. (4) over the joints it crosses.
///
/// Hole angle convention: `hole_angles[c]` is the angle psi of cable c's hole in the arm's
/// cross-section (the arm's y-z plane at home), measured from the arm's +y axis towards its +z
/// axis, so the hole sits at rho (cos psi, sin psi) in (y, z) on every disk it passes. At home
/// (all joints 0) all disks are parallel, so a cable keeps one angle all along the arm.
///
/// Plain data with public fields (the arm model stores and serialises it); `validate()` and the
/// four-argument constructor check it.
struct CableLayout {
  double rho = 0.0;                 ///< radius of the hole circle on every disk (length unit)
  double h = 0.0;                   ///< disk to universal-joint centre distance (length unit); a cable spans 2h per joint at zero angles
  std::vector<double> hole_angles;  ///< angle of each cable's hole in the arm's cross-section (rad), one per cable
  std::vector<int> end_joint;       ///< universal joint (0-based) at which each cable is anchored, one per cable

  /// An empty (invalid until filled) layout.
  CableLayout() = default;

  /// A validated layout.
  /// \throws InvalidArgument naming the field, index and value when `validate()` fails.
  CableLayout(double rho_, double h_, std::vector<double> hole_angles_, std::vector<int> end_joint_);

  /// Largest accepted rho / h. Beyond it eq. (4) is physical only for bends below
  /// 2 atan(h / rho) < 0.11 deg, and its evaluation loses more than 20 bits to cancellation.
  static constexpr double max_rho_over_h = 1000.0;

  /// Checks the layout: 0 < rho, h <= 1e75 (core/numeric_range.hpp); rho <= max_rho_over_h h;
  /// at least one cable; one end joint per hole angle; every angle finite; every end joint >= 0; no two holes at the same angle (modulo
  /// 2 pi, to 1e-9 rad) -- every cable crosses joint 0, so two equal angles would share a hole.
  /// \param throw_on_error throw InvalidArgument (naming field, index, value) instead of
  ///        returning false.
  /// \return true when valid.
  bool validate(bool throw_on_error = true) const;
  /// validate()'s finding as text ("CableLayout: rho = ...: expected ..."), "" when valid.
  std::string problem() const;

  /// Number of cables (size of `hole_angles`).
  int cables() const { return static_cast<int>(hole_angles.size()); }

  /// Number of universal joints the layout needs at least: max(end_joint) + 1 (0 if empty).
  int min_universal_joints() const;

  /// Largest bend (angle between the two disk normals of one joint, rad) for which eq. (4) is
  /// physical in every bending direction: 2 atan(h / rho). At that bend towards a hole, the two
  /// holes of that cable meet (length 0); beyond it eq. (4) measures through crossed disks.
  /// The rims of real disks (radius > rho) touch earlier.
  double max_bend_angle() const;

  /// The layout of the paper's arm (8 universal joints, 24 driving modules), with our defaults
  /// (the paper prints none of these numbers):
  ///
  /// - 3 cables per universal joint, 120 degrees apart: 24 driving modules for 8 joints, and
  ///   3 cables are the fewest that drive 2 DOF with cables that can only pull.
  /// - Cable c = 3k + i (k = 0..n-1, i = 0..2) ends at joint k, at hole angle
  ///   k * (120 / n) deg + i * 120 deg: for n = 8 that is k * 15 deg + {0, 120, 240} deg, so the
  ///   3n holes every cable passes on joint 0 are evenly spread, 360 / (3n) deg apart (15 deg,
  ///   5.2 mm of arc for n = 8: room for the 1 mm cables of Table I).
  /// - rho = 20 mm, h = 20 mm: the straight-cable model of eq. (4) holds up to a bend of
  ///   2 atan(h / rho), and h = rho makes that exactly 90 deg, the largest joint angle the
  ///   planner may use (formats.md caps joint_limit at pi/2). The holes sit inside the link's
  ///   25 mm half width (Sec. 5.1), and 2h = 40 mm of joint leaves 88.5 mm of rigid link per
  ///   128.5 mm pitch.
  ///
  /// Lengths are in millimetres, like the paper's drawings and the bundled scene files.
  /// \param universal_joints n >= 1.
  /// \throws InvalidArgument if universal_joints < 1.
  static CableLayout paper(int universal_joints = 8);
};

}  // namespace hrmplan
