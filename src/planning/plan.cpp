// Frame sampling of a plan's motion (planar and 3-D) and the arm model of a plan's robot block.
#include "hrmplan/planning/plan.hpp"

#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"

#include <algorithm>

namespace hrmplan {

std::vector<PlanFrame> plan_frames(const Points2& path, int links, double link_length, double step) {
  const FollowTheLeaderd motion(path, links, link_length);
  const Eigen::VectorXd s = motion.frame_s(step);
  std::vector<PlanFrame> frames(std::size_t(s.size()));
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    PlanFrame& f = frames[std::size_t(i)];
    f.s = s[i];
    FollowTheLeaderd::Points bb;
    FollowTheLeaderd::Vector3 base;
    FollowTheLeaderd::VectorX q;
    motion.state(s[i], bb, base, q);
    f.backbone = bb;
    f.base = base;
    f.joints = q;
  }
  return frames;
}

HrmParameters plan_arm_parameters(const PlanarRobot& robot, const std::string& units) {
  HrmParameters hp = HrmParameters::paper();
  hp.universal_joints = robot.links;
  hp.link_length = robot.link_length;
  hp.half_width = robot.half_width;
  hp.joint_limit = robot.joint_limit;
  hp.units = units.empty() ? "mm" : units;
  hp.pair_orders.clear();  // Table II's alternating axis orders, for any pair count
  hp.tip_offset.reset();   // one link beyond the last pair
  // The cable routing plays no part in the joint angles; cables of the paper's arm that would
  // end beyond the last pair of a shorter arm end at its last pair instead.
  for (int& e : hp.cables.end_joint) e = std::min(e, robot.links - 1);
  // The paper's cable geometry (rho = h = 20 mm for its 128.5 mm links) scaled with the link, so
  // that the model is the same arm whatever the length unit (a plan in metres gets cable lengths
  // in metres) and an arm of other links is the paper's arm drawn to that scale (the same bend
  // limit 2 atan(h / rho)). The bundled 128.5 mm arm is scaled by exactly 1.
  const double scale = robot.link_length / HrmParameters().link_length;
  hp.cables.rho *= scale;
  hp.cables.h *= scale;
  hp.validate();
  return hp;
}

std::vector<PlanFrame3> plan_frames(const Points3& path, int links, double link_length, double step,
                                    bool cable_lengths) {
  const FollowTheLeader3d motion(path, links, link_length);
  PlanarRobot robot;
  robot.links = links;
  robot.link_length = link_length;
  const Hrmd arm(plan_arm_parameters(robot));  // the model is unit-free (its cables scale with the link)
  const Eigen::VectorXd s = motion.frame_s(step);
  std::vector<PlanFrame3> frames(std::size_t(s.size()));
  const double z0 = path(0, 2);
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    PlanFrame3& f = frames[std::size_t(i)];
    f.s = s[i];
    FollowTheLeader3d::Points bb;
    FollowTheLeader3d::Vector3 base;
    motion.pose(s[i], bb, base);
    f.backbone = bb;
    f.base = base;
    f.arm_joints = arm_joints_of_backbone(arm, bb, base[2], z0);
  }
  if (cable_lengths) {
    const CableKinematics<double> cables(arm.cables(), arm.universal_joints());
    for (PlanFrame3& f : frames) f.cable_lengths = cables.lengths(f.arm_joints);
  }
  return frames;
}

}  // namespace hrmplan
