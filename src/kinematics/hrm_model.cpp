// HrmParameters validation and the explicit double instantiation of Hrm.
#include "hrmplan/kinematics/hrm_model.hpp"

#include "hrmplan/core/numeric_range.hpp"

#include <cmath>

namespace hrmplan {

const char* to_string(PairOrder order) { return order == PairOrder::yaw_pitch ? "z,-y" : "-y,z"; }
const char* to_string(BaseType base) { return base == BaseType::fixed ? "fixed" : "differential_drive"; }

HrmParameters HrmParameters::paper() {
  HrmParameters p;  // the defaults are the paper's numbers (Tables I, II; Sec. 5.1)
  p.tip_offset = p.link_length;
  for (int k = 0; k < p.universal_joints; ++k)
    p.pair_orders.push_back(k % 2 == 0 ? PairOrder::yaw_pitch : PairOrder::pitch_yaw);
  p.cables = CableLayout::paper(p.universal_joints);
  return p;
}

std::string HrmParameters::problem() const {
  using detail::concat;
  if (universal_joints < 1 || universal_joints > 100000)
    return concat("universal_joints: must be in [1, 100000], got ", universal_joints);
  // Upper bound: the kinematics squares lengths (core/numeric_range.hpp).
  constexpr double kMax = max_planar_magnitude<double>();
  if (!(std::isfinite(link_length) && link_length > 0)) return concat("link_length: must be > 0, got ", link_length);
  if (link_length > kMax) return concat("link_length: must be <= ", max_planar_magnitude_text<double>(), " (the valid range), got ", link_length);
  if (link_length < min_planar_length<double>())
    return concat("link_length: must be >= ", min_planar_length_text<double>(), " (the valid range), got ", link_length);
  if (tip_offset && !(std::isfinite(*tip_offset) && *tip_offset > 0))
    return concat("tip_offset: must be > 0, got ", *tip_offset);
  if (tip_offset && *tip_offset > kMax)
    return concat("tip_offset: must be <= ", max_planar_magnitude_text<double>(), " (the valid range), got ", *tip_offset);
  if (tip_offset && *tip_offset < min_planar_length<double>())
    return concat("tip_offset: must be >= ", min_planar_length_text<double>(), " (the valid range), got ", *tip_offset);
  // The tip point sits tip_offset beyond the last pair, at coordinates up to the arm's length: an
  // offset below 1e-8 of that length is lost in their rounding (the backbone inverse then meets
  // a tip on the last pair; found by fuzz_robot: 148966 beyond two links of 1.2e22).
  if (tip_offset && *tip_offset < 1e-8 * link_length * universal_joints)
    return concat("tip_offset: must be at least 1e-8 of the arm's length (universal_joints x link_length = ",
                  link_length * universal_joints, "), got ", *tip_offset, ": below that it is lost in the rounding of the backbone's coordinates");
  if (!pair_orders.empty() && int(pair_orders.size()) != universal_joints)
    return concat("pair_axes: expected ", universal_joints, " pairs (one per universal joint), got ", pair_orders.size());
  for (std::size_t k = 0; k < pair_orders.size(); ++k)
    if (pair_orders[k] != PairOrder::yaw_pitch && pair_orders[k] != PairOrder::pitch_yaw)
      return concat("pair_axes[", k, "]: must be (z, -y) or (-y, z), got code ", int(pair_orders[k]));
  if (base != BaseType::fixed && base != BaseType::differential_drive)
    return concat("base: must be \"fixed\" or \"differential_drive\", got code ", int(base));
  if (!(std::isfinite(half_width) && half_width >= 0)) return concat("half_width: must be >= 0, got ", half_width);
  if (!(std::isfinite(joint_limit) && joint_limit > 0 && joint_limit <= 3.141592653589793))
    return concat("joint_limit: must be in (0, pi], got ", joint_limit);
  if (units.empty()) return "units: must be a non-empty unit name, got \"\"";
  if (!std::isfinite(cables.rho)) return concat("cables.rho: must be finite, got ", cables.rho);
  if (!std::isfinite(cables.h)) return concat("cables.h: must be finite, got ", cables.h);
  if (!cables.hole_angles.empty() || !cables.end_joint.empty()) {
    const std::string why = cables.problem();
    if (!why.empty()) return concat("cables: ", why);
    if (cables.min_universal_joints() > universal_joints)
      return concat("cables.end_joint: a cable ends at joint ", cables.min_universal_joints() - 1, " but the arm has ",
                    universal_joints, " universal joints");
  }
  for (std::size_t c = 0; c < cables.hole_angles.size(); ++c)
    if (!std::isfinite(cables.hole_angles[c]))
      return concat("cables.hole_angles[", c, "]: must be finite, got ", cables.hole_angles[c]);
  return {};
}

bool HrmParameters::validate() const {
  const std::string why = problem();
  if (!why.empty()) detail::raise<InvalidArgument>("robot parameters: ", why);
  return true;
}

template class Hrm<double>;

}  // namespace hrmplan
