// Explicit double instantiations of the follow-the-leader motion (planar and in space).
#include "hrmplan/planning/follow_the_leader.hpp"

namespace hrmplan {
template class FollowTheLeader<double, 2>;
template class FollowTheLeader<double, 3>;
}  // namespace hrmplan
