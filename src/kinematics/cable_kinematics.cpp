// Explicit double instantiation of the cable kinematics (declared extern in the header).
#include "hrmplan/kinematics/cable_kinematics.hpp"

namespace hrmplan {
template class CableKinematics<double>;
}  // namespace hrmplan
