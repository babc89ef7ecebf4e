// Fuzzes the plan readers (parse_plan, parse_plan3, parse_any_plan) on arbitrary text. Oracles:
// the readers agree (parse_any_plan gives what the reader of the plan's dimension gives); a plan
// that reads writes back to text that reads back to the same text; when its path is a valid
// follow-the-leader chain (planar or 3-D), the motion is finite, keeps every link one
// link_length long, and the frames sampled from it (plan_frames, with arm_joints and cable
// lengths in 3-D) pass the plan validator; in 3-D, arm_joints of each backbone give it back
// through the model's forward kinematics. Trajectory files (hrmplan-trajectory/1) and limits
// files go through their readers: a trajectory that reads writes back to text that reads back to
// the same text, and its CSV form is written without error.
#include "fuzz_common.hpp"

#include "hrmplan/io/trajectory_io.hpp"

#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace {

// rigid links, finite values (both dimensions)
template <class Points>
void check_rigid(const Points& bb, double L) {
  FUZZ_CHECK(bb.allFinite(), "non-finite backbone from a valid path");
  for (Eigen::Index k = 0; k + 1 < bb.rows(); ++k) {
    const double d = (bb.row(k + 1) - bb.row(k)).norm();
    FUZZ_CHECK(std::abs(d - L) <= 2e-6 * L + 1e-12 * bb.cwiseAbs().maxCoeff(),
               "link " + std::to_string(k) + " has length " + std::to_string(d) + ", L = " + std::to_string(L));
  }
}

int fuzz_plan3(const hrmplan::Plan3& plan) {
  std::string t1, t2;
  FUZZ_NOTHROW(t1 = hrmplan::format_plan(plan));
  hrmplan::Plan3 again;
  FUZZ_NOTHROW(again = hrmplan::parse_plan3(t1, "written.plan.json"));
  FUZZ_NOTHROW(t2 = hrmplan::format_plan(again));
  FUZZ_CHECK(t1 == t2, "3-D: format(parse(format(plan))) != format(plan)");
  const int links = plan.robot.links;
  const double L = plan.robot.link_length;
  if (plan.path.rows() > 64 || links > 32) return 0;
  std::optional<hrmplan::FollowTheLeader3d> ftl;
  if (!FUZZ_TRY(ftl.emplace(plan.path, links, L))) return 0;
  std::optional<hrmplan::Hrmd> arm;
  if (!FUZZ_TRY(arm.emplace(hrmplan::plan_arm_parameters(plan.robot)))) return 0;
  const double total = ftl->length();
  FUZZ_CHECK(std::isfinite(total) && total >= 0, "3-D motion length not finite");
  const double z0 = plan.path(0, 2);
  for (int i = 0; i <= 8; ++i) {
    const double s = total * i / 8.0;
    hrmplan::FollowTheLeader3d::Points bb;
    hrmplan::FollowTheLeader3d::Vector3 base;
    if (!FUZZ_TRY(ftl->pose(s, bb, base))) continue;  // undefined motion
    check_rigid(bb, L);
    FUZZ_CHECK(base.allFinite(), "3-D: non-finite base");
    Eigen::VectorXd q;
    if (!FUZZ_TRY(q = hrmplan::arm_joints_of_backbone(*arm, bb, base[2], z0))) continue;  // base off the plane
    const hrmplan::Points3 back = hrmplan::backbone_of_arm_joints(*arm, base, z0, q);
    FUZZ_CHECK((back - bb).cwiseAbs().maxCoeff() <= 1e-6 * L + 1e-12 * bb.cwiseAbs().maxCoeff(),
               "3-D: arm_joints do not give the backbone back through the forward kinematics");
  }
  std::vector<hrmplan::PlanFrame3> frames;
  if (FUZZ_TRY(frames = hrmplan::plan_frames(plan.path, links, L, 0.0, true))) {
    hrmplan::Plan3 with_frames = plan;
    with_frames.frames = frames;
    FUZZ_NOTHROW(hrmplan::validate_plan(with_frames, "sampled.plan.json"));
  }
  return 0;
}

}  // namespace

int fuzz_trajectory(const std::string& text) {
  hrmplan::TrajectoryRecord r;
  if (FUZZ_TRY(r = hrmplan::parse_trajectory(text, "fuzz.trajectory.json"))) {
    std::string t1, t2;
    if (!FUZZ_TRY(t1 = hrmplan::format_trajectory(r))) return 0;
    hrmplan::TrajectoryRecord again;
    FUZZ_NOTHROW(again = hrmplan::parse_trajectory(t1, "written.trajectory.json"));
    FUZZ_NOTHROW(t2 = hrmplan::format_trajectory(again));
    FUZZ_CHECK(t1 == t2, "format(parse(format(trajectory))) != format(trajectory)");
    (void)FUZZ_TRY((void)hrmplan::format_trajectory_csv(r));
  }
  hrmplan::TrajectoryLimits limits;
  (void)FUZZ_TRY(limits = hrmplan::parse_limits(text, "fuzz.limits.json"));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("hrmplan-trajectory") != std::string::npos || text.find("control_period") != std::string::npos)
    return fuzz_trajectory(text);
  hrmplan::AnyPlan any;
  if (!FUZZ_TRY(any = hrmplan::parse_any_plan(text, "fuzz.plan.json"))) return 0;
  if (auto* p3 = std::get_if<hrmplan::Plan3>(&any)) {
    hrmplan::Plan3 direct;
    FUZZ_NOTHROW(direct = hrmplan::parse_plan3(text, "fuzz.plan.json"));
    FUZZ_CHECK(hrmplan::format_plan(direct) == hrmplan::format_plan(*p3), "parse_plan3 != parse_any_plan");
    return fuzz_plan3(*p3);
  }
  hrmplan::Plan plan;
  FUZZ_NOTHROW(plan = hrmplan::parse_plan(text, "fuzz.plan.json"));
  FUZZ_CHECK(hrmplan::format_plan(plan) == hrmplan::format_plan(std::get<hrmplan::Plan>(any)), "parse_plan != parse_any_plan");

  std::string t1, t2;
  FUZZ_NOTHROW(t1 = hrmplan::format_plan(plan));
  hrmplan::Plan again;
  FUZZ_NOTHROW(again = hrmplan::parse_plan(t1, "written.plan.json"));
  FUZZ_NOTHROW(t2 = hrmplan::format_plan(again));
  FUZZ_CHECK(t1 == t2, "format(parse(format(plan))) != format(plan)");

  // The motion of the path (the reader does not check node deflections; the motion does).
  const int links = plan.robot.links;
  const double L = plan.robot.link_length;
  if (plan.path.rows() > 64 || links > 32) return 0;  // keep executions fast
  std::optional<hrmplan::FollowTheLeaderd> ftl;
  if (!FUZZ_TRY(ftl.emplace(plan.path, links, L))) return 0;
  const double total = ftl->length();
  FUZZ_CHECK(std::isfinite(total) && total >= 0, "motion length not finite");
  for (int i = 0; i <= 8; ++i) {
    const double s = total * i / 8.0;
    hrmplan::FollowTheLeaderd::Points bb;
    hrmplan::FollowTheLeaderd::Vector3 base;
    hrmplan::FollowTheLeaderd::VectorX q;
    if (!FUZZ_TRY(ftl->state(s, bb, base, q))) continue;  // a point before path[0]: undefined motion
    FUZZ_CHECK(bb.allFinite() && base.allFinite() && q.allFinite(), "non-finite state from a valid path");
    check_rigid(bb, L);
    for (Eigen::Index k = 0; k < q.size(); ++k)
      FUZZ_CHECK(q[k] > -M_PI - 1e-12 && q[k] <= M_PI + 1e-12, "joint angle outside (-pi, pi]");
  }
  // Frames the library samples itself must be accepted by its own validator.
  std::vector<hrmplan::PlanFrame> frames;
  if (FUZZ_TRY(frames = hrmplan::plan_frames(plan.path, links, L))) {
    hrmplan::Plan with_frames = plan;
    with_frames.frames = frames;
    FUZZ_NOTHROW(hrmplan::validate_plan(with_frames, "sampled.plan.json"));
  }
  return 0;
}
