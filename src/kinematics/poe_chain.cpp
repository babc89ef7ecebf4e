// Explicit double instantiations of the generic POE chain (declared extern in the header).
#include "hrmplan/kinematics/poe_chain.hpp"

namespace hrmplan {
template class PoeChain<double, 16>;
template class PoeChain<double, Eigen::Dynamic>;
}  // namespace hrmplan
