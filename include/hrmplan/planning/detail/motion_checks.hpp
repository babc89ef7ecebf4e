#pragma once
/// \file
/// Internal checks of the DSE planner (not a public API) that the envelope module does not
/// cover: joint angles along the follow-the-leader motion (a joint whose two links span two
/// corners bends more than either node deflection, method-notes) and the distance between
/// non-neighbour links. Both work on the library's one motion, FollowTheLeader (its chord
/// searches); the clearance of the sweep itself is LinkSweep + scene_clearance.

#include "hrmplan/planning/follow_the_leader.hpp"

namespace hrmplan::detail {

/// The joint angle (rad, in (-pi, pi]) at the trailing end of the link whose leading end is at
/// arc x (from path[0]): from the link behind it to that link; NaN when the link behind would
/// start before path[0].
double trailing_joint(const FollowTheLeaderd& motion, double x);

/// Largest |trailing_joint| over x in [x0, x1]: `samples` uniform samples, then (when the largest
/// sample is at least `refine_above`) golden-section refinement around it. Returns 0 when no
/// sample is defined.
double max_trailing_joint(const FollowTheLeaderd& motion, double x0, double x1, int samples = 24,
                          double refine_above = 0.0);

/// Smallest distance minus 2 half_width between non-neighbour links of the backbone with the tip
/// at arc x (from path[0]; the FollowTheLeader::backbone at s = x - start_arc); +inf when
/// there are no such pairs, NaN when the backbone would start before path[0].
double self_clearance(const FollowTheLeaderd& motion, double x, double half_width);

}  // namespace hrmplan::detail
