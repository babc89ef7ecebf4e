// CableLayout: validation and the documented defaults of the paper's arm.
#include "hrmplan/kinematics/cable_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hrmplan/core/error.hpp"
#include "hrmplan/core/numeric_range.hpp"

namespace hrmplan {

CableLayout::CableLayout(double rho_, double h_, std::vector<double> hole_angles_,
                         std::vector<int> end_joint_)
    : rho(rho_), h(h_), hole_angles(std::move(hole_angles_)), end_joint(std::move(end_joint_)) {
  validate(true);
}

bool CableLayout::validate(bool throw_on_error) const {
  const std::string why = problem();
  if (!why.empty() && throw_on_error) detail::raise<InvalidArgument>(why);
  return why.empty();
}

std::string CableLayout::problem() const {
  auto fail = [](auto&&... args) { return detail::concat("CableLayout: ", args...); };
  // Upper bound: eq. (4) squares rho and h (core/numeric_range.hpp), which must stay finite.
  if (!(std::isfinite(rho) && rho > 0.0 && rho <= max_planar_magnitude<double>()))
    return fail("rho = ", rho, ": expected a finite value in (0, ", max_planar_magnitude_text<double>(), "]");
  if (!(std::isfinite(h) && h > 0.0 && h <= max_planar_magnitude<double>()))
    return fail("h = ", h, ": expected a finite value in (0, ", max_planar_magnitude_text<double>(), "]");
  // Eq. (4)'s expansion (cable_kinematics.hpp) loses log2(1 + (rho/h)^2) bits at the at-rest
  // length 2h: 20 bits at rho/h = 1000, where the straight-cable model also stops at a bend of
  // 2 atan(h/rho) = 0.11 deg. Beyond that the lengths are rounding (fuzz_robot, finding 16).
  if (rho > max_rho_over_h * h)
    return fail("rho = ", rho, " with h = ", h, ": rho / h = ", rho / h, ", expected at most ", max_rho_over_h,
                " (the cables stay straight only for bends below 2 atan(h / rho) = ", 2.0 * std::atan2(h, rho) * 180.0 / M_PI,
                " deg, and their lengths would be lost to rounding)");
  if (hole_angles.empty()) return fail("hole_angles is empty: expected at least one cable");
  if (end_joint.size() != hole_angles.size())
    return fail("end_joint has ", end_joint.size(), " entries: expected one per hole angle (",
                hole_angles.size(), ")");
  for (std::size_t c = 0; c < hole_angles.size(); ++c) {
    if (!std::isfinite(hole_angles[c]))
      return fail("hole_angles[", c, "] = ", hole_angles[c], ": expected a finite angle (rad)");
    if (end_joint[c] < 0)
      return fail("end_joint[", c, "] = ", end_joint[c], ": expected a joint index >= 0");
  }
  // Every cable crosses joint 0, so all holes must differ there. Sort the wrapped angles and
  // compare neighbours (and the wrap-around pair): O(m log m).
  const double two_pi = 2.0 * M_PI;
  std::vector<std::size_t> idx(hole_angles.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::vector<double> wrapped(hole_angles.size());
  for (std::size_t c = 0; c < hole_angles.size(); ++c) {
    double a = std::fmod(hole_angles[c], two_pi);
    wrapped[c] = a < 0.0 ? a + two_pi : a;
  }
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return wrapped[a] < wrapped[b]; });
  const double tol = 1e-9;
  for (std::size_t s = 0; s < idx.size() && idx.size() > 1; ++s) {
    const std::size_t a = idx[s], b = idx[(s + 1) % idx.size()];
    double gap = wrapped[b] - wrapped[a];
    if (s + 1 == idx.size()) gap += two_pi;
    if (gap < tol)
      return fail("hole_angles[", std::min(a, b), "] = ", hole_angles[std::min(a, b)],
                  " and hole_angles[", std::max(a, b), "] = ", hole_angles[std::max(a, b)],
                  " are the same hole (modulo 2 pi): expected distinct angles");
  }
  return {};
}

int CableLayout::min_universal_joints() const {
  int n = 0;
  for (int k : end_joint) n = std::max(n, k + 1);
  return n;
}

double CableLayout::max_bend_angle() const { return 2.0 * std::atan2(h, rho); }

CableLayout CableLayout::paper(int universal_joints) {
  if (universal_joints < 1)
    detail::raise<InvalidArgument>("CableLayout::paper: universal_joints = ", universal_joints,
                                   ": expected >= 1");
  const double deg = M_PI / 180.0;
  std::vector<double> angles;
  std::vector<int> ends;
  angles.reserve(3 * universal_joints);
  ends.reserve(3 * universal_joints);
  for (int k = 0; k < universal_joints; ++k)
    for (int i = 0; i < 3; ++i) {
      angles.push_back((k * (120.0 / universal_joints) + i * 120.0) * deg);
      ends.push_back(k);
    }
  return CableLayout(20.0, 20.0, std::move(angles), std::move(ends));
}

}  // namespace hrmplan
