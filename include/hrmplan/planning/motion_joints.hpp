#pragma once
/// \file
/// The arm's own joints along a 3-D follow-the-leader motion (formats.md, "3-D scenes and
/// plans"): the 2 x links revolute angles (`arm_joints`, in the robot model's order) of every
/// backbone, their largest magnitude over a stretch of the motion (joint limits hold mid-slide
/// too), and the cable lengths they mean.
///
/// Base frame: the wheeled base drives in the horizontal plane z = z0 (z0 = path[0].z, the base
/// point of the start backbone), so the arm's base frame B at tip arc s is [Rz(heading), (x, y,
/// z0)] with (x, y, heading) = FollowTheLeader::base(s): the base point and the heading of the path
/// segment it lies on. The angles are the model's backbone inverse (Hrm::joints_from_backbone:
/// the branch with |second angle of each pair| <= pi/2), never a second inverse.
///
/// Why a whole-stretch maximum: a link whose ends lie on two different segments bends its joint
/// more than either node deflection, and in 3-D how one bend splits between the two angles of a
/// pair depends on the roll accumulated by the pairs before it, so the angles at the nodes alone
/// do not bound them.
///
/// The model must be the motion's arm: `links` universal joints, link length and tip offset
/// equal to the motion's link_length (check_arm_fits_motion()).

#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/scene/scene.hpp"  // Points3

#include <Eigen/Core>

namespace hrmplan {

/// Row-major N x M numbers (one row per tip position).
using MotionRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Throws InvalidArgument unless `model` is the arm of a motion with `links` links of
/// `link_length`: model.universal_joints() == links and its link length and tip offset equal
/// link_length within 1e-9 relative (the message names the mismatching value).
void check_arm_fits_motion(const Hrmd& model, int links, double link_length);

/// The arm joints (2 links angles, the model's order) of a world backbone ((links+1) x 3, base
/// first) in the base frame [Rz(heading), (backbone[0].x, backbone[0].y, z0)].
/// \throws InvalidArgument from the model's inverse when backbone[0].z is not z0 within 1e-6
///   link_length or a link is not link_length long (1e-6 relative), or when the model does not fit.
Eigen::VectorXd arm_joints_of_backbone(const Hrmd& model, const Points3& backbone, double heading, double z0);

/// The world backbone ((n+1) x 3) of the arm joints `q` in the base frame [Rz(base[2]),
/// (base[0], base[1], z0)]: the model's forward kinematics (the inverse of
/// arm_joints_of_backbone()). \throws InvalidArgument for a q of the wrong size or not finite.
Points3 backbone_of_arm_joints(const Hrmd& model, const Eigen::Vector3d& base, double z0, const Eigen::VectorXd& q);

/// The arm joints of the motion's backbone at tip arc length s, with z0 = path[0].z.
/// \throws InvalidArgument where the motion is undefined, or the backbone's base is off the base
///   plane (a path that lifts the base), or the model does not fit.
Eigen::VectorXd arm_joints_at(const Hrmd& model, const FollowTheLeader3d& motion, double s);

/// arm_joints_at() at many s: N x 2 links, one row per s.
MotionRows arm_joints_at(const Hrmd& model, const FollowTheLeader3d& motion, const Eigen::VectorXd& s);

/// The largest |arm joint angle| over a stretch of a motion, and where.
struct ArmJointPeak {
  double angle = 0.0;  ///< max over the stretch of max_j |arm_joints(s)[j]| (rad)
  double s = 0.0;      ///< the tip arc length where it was found
  int joint = -1;      ///< the joint index j (model order)
};

/// The largest |arm joint angle| over tip arcs s in [s0, s1] (clamped to [0, length()]): the
/// joints are smooth between the tip positions where a backbone point passes a node and kink
/// there, so it samples those tip positions plus a uniform grid of `samples_per_link` per link of
/// tip travel (at least 2 samples), then refines every local maximum of the samples by a
/// golden-section search between its neighbours (to ~1e-9 link of tip travel). The value is
/// never above the true maximum (it is attained at `s`) and is within the refinement's
/// resolution of it when the maximum is a local one of a sampled bracket. With `refine_above`,
/// only local maxima of at least that value are refined (a planner that decides against a
/// limit needs the exact peak only near it: between samples 1/16 link of tip travel apart a joint
/// moves by far less than 0.25 rad); the others keep their sampled value.
/// \throws InvalidArgument where the motion is undefined on the stretch, or the base leaves the
///   base plane, or the model does not fit, or s0 > s1, or samples_per_link < 1.
ArmJointPeak max_arm_joint(const Hrmd& model, const FollowTheLeader3d& motion, double s0, double s1,
                           int samples_per_link = 16, double refine_above = 0.0);

/// An upper bound below `below` (<= pi/2) of the largest |arm joint angle| over tip arcs s in
/// [s0, s1] (clamped as in max_arm_joint()), or +inf when it cannot show one; cheap: a few
/// backbones (2 per link of tip travel, halving intervals where needed, at most 24) and no
/// inverse. Both angles of a pair are at most the pair's bend (the angle between its link and
/// the link before it, or the base heading, while that is at most 90 degrees); between two
/// backbone samples a bend is at most the mean of its values there plus half the turn of its
/// links (planning/detail/stretch_cover.hpp), and the heading is one of the base's segments'.
/// A finite result also means that arm_joints_at() is defined (does not throw) everywhere on
/// the stretch: it is +inf where the base is within 1e-3 links of path[0] (a point before it is
/// taken as path[0] there), a node of the base's segments is off the base plane by more than
/// half the inverse's tolerance, or a segment the backbone covers is near the edge of the
/// spacing tolerance. The exact scan (max_arm_joint()) decides there.
/// \throws InvalidArgument when the model does not fit the motion (as max_arm_joint()).
double arm_joint_bound(const Hrmd& model, const FollowTheLeader3d& motion, double s0, double s1, double below);

/// The cable lengths (the model's cable layout, CableKinematics) at the arm joints of the motion
/// at each s: N x cables.
MotionRows cable_lengths_at(const Hrmd& model, const FollowTheLeader3d& motion, const Eigen::VectorXd& s);

}  // namespace hrmplan
