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

/// Largest |joint angle| of every joint of the backbone over tip arcs x in [x0, x1] (the same
/// sampling and refinement). The trailing joint alone covers a joint wherever a leading end
/// passes after the tip has (follow-the-leader: the shape behind a point depends on its arc
/// only), but not the joints whose leading end slides across the start backbone's own corners:
/// three 81 degree corners in series bend a joint to 103 degrees as the arm moves off them
/// (found by the fuzz campaign). 0 when no backbone is defined on the stretch.
double max_backbone_joint(const FollowTheLeaderd& motion, double x0, double x1, int samples = 24,
                          double refine_above = 0.0);

/// Smallest distance minus 2 half_width between non-neighbour links of the backbone with the tip
/// at arc x (from path[0]; the FollowTheLeader::backbone at s = x - start_arc); +inf when
/// there are no such pairs, NaN when the backbone would start before path[0].
double self_clearance(const FollowTheLeaderd& motion, double x, double half_width);
/// The same in space (3-D segment distances).
double self_clearance(const FollowTheLeader3d& motion, double x, double half_width);

/// Self clearance over the whole stretch of tip arcs [x0, x1], certified between samples: a
/// backbone point slides along the path, so between two tip positions no point of a link moves
/// more than the larger arc change D_a of its two end points, and a pair's distance changes by at
/// most D_a + D_b. With `samples` uniform samples, each interval where some pair's bound
/// max(value at either end) - D_a - D_b is not above `threshold` is halved (up to `max_depth`
/// times). Returns the smallest sampled value
/// when every interval is proven above `threshold`; otherwise a value <= threshold: the first
/// sample at or below it, or the bound of an interval that could not be proven. Tip arcs whose
/// backbone would start before path[0] are skipped (as self_clearance() gives NaN there); +inf
/// when there are no non-neighbour pairs.
double certified_self_clearance(const FollowTheLeaderd& motion, double x0, double x1, double half_width,
                                double threshold, int samples, int max_depth = 16);
/// The same in space (the bound holds in any dimension: points slide along the path).
double certified_self_clearance(const FollowTheLeader3d& motion, double x0, double x1, double half_width,
                                double threshold, int samples, int max_depth = 16);

/// A lower bound of self_clearance() everywhere on tip arcs [x0, x1], cheap (two backbones, no
/// segment distances): for links a and b >= a + 2, w the unit mean of the directions of the
/// segments they can cover there (detail/stretch_cover.hpp) and c the smallest cosine of those
/// to w, the path's projection on w grows by at least c per unit of arc, so link b lies at
/// least c times the arc between them, c (b - a - 1) chords, beyond link a along w. -inf where
/// some c is not positive or the backbone is undefined at x0; +inf without non-neighbour pairs.
double self_clearance_bound(const FollowTheLeaderd& motion, double x0, double x1, double half_width);
/// The same in space.
double self_clearance_bound(const FollowTheLeader3d& motion, double x0, double x1, double half_width);

/// The speed gain of the motion with the tip at arc x (from path[0]): the largest ratio, over
/// the backbone points (base included), of a point's speed to the tip's speed. Every point slides
/// along the polyline, so its speed is |d sigma_j / d x|; differentiating |P_{j+1} - P_j| = L gives
/// d sigma_j = d sigma_{j+1} (c . t_{j+1}) / (c . t_j), c = P_{j+1} - P_j, t the unit tangent of
/// the segment a point lies on. The value is the limit from below (the tip arriving at x): a point
/// exactly on a node takes the incoming segment's tangent, the larger of the two one-sided values
/// (the gain rises as a trailing point approaches a corner of 90 - e degrees, about 1/sin e, and
/// drops as it passes it). +inf when a chord is perpendicular to its trailing tangent; NaN where
/// the motion is undefined (a point before path[0]). `point` receives the index (0 = base) of
/// the fastest point.
double speed_gain(const FollowTheLeaderd& motion, double x, int* point = nullptr);
/// The same in space (the derivation above is dimension-free).
double speed_gain(const FollowTheLeader3d& motion, double x, int* point = nullptr);

/// Largest speed_gain() over tip arcs x in [x0, x1]: `samples` uniform samples plus every tip arc
/// in the stretch at which a backbone point arrives at a node (where the one-sided gain peaks).
/// `at_x` / `at_point` receive where. Returns 1 when no sample is defined (the tip alone moves).
double max_speed_gain(const FollowTheLeaderd& motion, double x0, double x1, int samples, double* at_x = nullptr,
                      int* at_point = nullptr);
/// The same in space.
double max_speed_gain(const FollowTheLeader3d& motion, double x0, double x1, int samples, double* at_x = nullptr,
                      int* at_point = nullptr);

/// An upper bound below `below` of max_speed_gain() on tip arcs [x0, x1] for any samples, or
/// +inf when it cannot show one; cheap: a few backbones (2 per link of tip travel, halving
/// intervals where needed, at most 24). Between two backbone samples, link j's chord c stays
/// within the turn of its ends (detail/stretch_cover.hpp) of its directions there, and the
/// tangent t_j at its trailing end is one of the segments that end passes; so the angle
/// between them is bounded, and the link's factor (c . t_{j+1}) / (c . t_j) of the gain is at
/// most 1 / cos of that bound. Every point's gain is a product of such factors.
double speed_gain_bound(const FollowTheLeaderd& motion, double x0, double x1, double below);
/// The same in space.
double speed_gain_bound(const FollowTheLeader3d& motion, double x0, double x1, double below);

}  // namespace hrmplan::detail
