// The DSE planner in space (planning/dse_planner3.hpp): Algorithm 1 on a given 3-D reference.
// Every reached plan is re-judged by independent means: the motion's clearance by a dense
// ladder of capsule positions against the obstacles through CollisionWorld3's own corner-free
// capsule queries, every arm joint by dense sampling, the base-plane rule by the plan reader.
#include <catch2/catch.hpp>

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner3.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <cmath>
#include <string>

using Catch::Contains;

namespace {

const std::string kData = HRMPLAN_TEST_DATA_DIR;

hrmplan::Scene3 strut_gate() { return std::get<hrmplan::Scene3>(hrmplan::read_any_scene(kData + "/strut-gate.scene.json")); }

/// The example plan's tip path (from the start tip on): a 3-D reference that leaves the floor
/// only within the arm's reach of its end.
hrmplan::Points3 strut_gate_reference() {
  const hrmplan::Plan3 p = hrmplan::read_plan3(kData + "/strut-gate.plan.json");
  const int links = p.robot.links;
  return p.path.bottomRows(p.path.rows() - links);
}

/// Smallest clearance of the motion sampled densely (the links at rest at each sample, as
/// capsules): never below the planner's conservative figure.
double sampled_clearance(const hrmplan::Points3& path, const hrmplan::PlanarRobot& robot,
                         const hrmplan::CollisionWorld3& world, int per_link) {
  const hrmplan::FollowTheLeader3d m(path, robot.links, robot.link_length);
  const int n = std::max(2, int(std::ceil(m.length() / robot.link_length * per_link)));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k) {
    const hrmplan::Points3 bb = m.backbone(m.length() * k / n);
    const hrmplan::MotionSweep3 rest(bb, robot.half_width, robot.link_length);
    best = std::min(best, hrmplan::motion_clearance(rest, world).distance);
  }
  return best;
}

double sampled_max_joint(const hrmplan::Points3& path, const hrmplan::PlanarRobot& robot, int per_link) {
  const hrmplan::Hrmd arm(hrmplan::plan_arm_parameters(robot));
  const hrmplan::FollowTheLeader3d m(path, robot.links, robot.link_length);
  const int n = std::max(2, int(std::ceil(m.length() / robot.link_length * per_link)));
  double best = 0;
  for (int k = 0; k <= n; ++k) best = std::max(best, hrmplan::arm_joints_at(arm, m, m.length() * k / n).cwiseAbs().maxCoeff());
  return best;
}

}  // namespace

TEST_CASE("3-D planner: the strut gate is passed on the example's reference, leaving the floor near the end", "[planner3]") {
  const hrmplan::Scene3 scene = strut_gate();
  const hrmplan::CollisionWorld3 world(scene);
  const hrmplan::Points3 ref = strut_gate_reference();
  const hrmplan::PlannerResult3 r = hrmplan::plan_local(scene, world, ref);
  INFO(r.message);
  REQUIRE(r.status == hrmplan::PlanStatus::reached);
  REQUIRE((r.path.bottomRows(1).transpose() - scene.target).norm() <= scene.tolerance);
  // The format's rules, the base-plane rule included, as the reader sees them.
  const hrmplan::Plan3 plan = hrmplan::to_plan(r);
  REQUIRE(hrmplan::FollowTheLeader3d::check_path(plan.path, 8, 128.5).empty());
  REQUIRE_FALSE(plan.frames.empty());
  REQUIRE(plan.frames.front().arm_joints.size() == 16);
  REQUIRE(plan.frames.front().cable_lengths);
  // The yaw joints are used (the path turns in the floor plane and leaves it).
  double yaw = 0, pitch = 0;
  for (const auto& f : plan.frames)
    for (int j = 0; j < 16; ++j) (j % 2 == 0 ? yaw : pitch) = std::max(j % 2 == 0 ? yaw : pitch, std::abs(f.arm_joints[j]));
  CHECK(std::max(yaw, pitch) > 0.1);
  // Independent judges: clearance sampled densely is never below the planner's conservative
  // figure (which must be > 0), and the joints stay within the limit.
  REQUIRE(r.min_clearance > 0);
  const double dense = sampled_clearance(r.path, scene.robot, world, 64);
  CHECK(dense >= r.min_clearance - 1e-9);
  CHECK(dense > 0);
  const double jmax = sampled_max_joint(r.path, scene.robot, 64);
  CHECK(jmax <= scene.robot.joint_limit);
  CHECK(jmax <= r.max_joint_angle + 1e-9);
  // Off the floor only within the arm's reach of the end.
  int off = 0;
  for (Eigen::Index i = 0; i < r.path.rows(); ++i)
    if (std::abs(r.path(i, 2) - r.path(0, 2)) > 1e-6 * 128.5) ++off;
  CHECK(off > 0);
  CHECK(off <= 8);
}

TEST_CASE("3-D planner: run moves of the post-optimisation never accept an infeasible plan", "[planner3]") {
  // Run moves are off in space by default (optimize_run < 0: 0 there); turned on, with a high
  // desired clearance so that moves are worth trying and the final verification OFF (so the
  // chain the moves leave is returned as it is), the plan is re-judged independently.
  const hrmplan::Scene3 scene = strut_gate();
  const hrmplan::CollisionWorld3 world(scene);
  const hrmplan::Points3 ref = strut_gate_reference();
  hrmplan::PlannerOptions o;
  o.verify = false;
  o.optimize_run = 3;
  o.optimize_moves = 600;
  o.desired_clearance = 60.0;
  hrmplan::PlannerOptions pairs = o;
  pairs.optimize_run = 0;
  const hrmplan::PlannerResult3 r = hrmplan::plan_local(scene, world, ref, o);
  const hrmplan::PlannerResult3 p = hrmplan::plan_local(scene, world, ref, pairs);
  INFO(r.message);
  REQUIRE(r.status == hrmplan::PlanStatus::reached);
  REQUIRE(p.status == hrmplan::PlanStatus::reached);
  CAPTURE(r.optimized_moves, r.objective, r.objective_first, p.objective);
  CHECK(r.objective <= r.objective_first + 1e-12);
  CHECK((r.path.rows() != p.path.rows() || (r.path - p.path).cwiseAbs().maxCoeff() > 0));  // the run moves acted
  // The format's rules (spacing, deflections, the base-plane rule) as the reader sees them.
  const hrmplan::Plan3 plan = hrmplan::to_plan(r);
  CHECK(hrmplan::FollowTheLeader3d::check_path(plan.path, 8, 128.5).empty());
  const double dense = sampled_clearance(r.path, scene.robot, world, 64);
  CAPTURE(dense);
  CHECK(dense > 0);
  CHECK(sampled_max_joint(r.path, scene.robot, 64) <= scene.robot.joint_limit);
}

TEST_CASE("3-D planner: the same inputs give the same plan, bit for bit", "[planner3]") {
  const hrmplan::Scene3 scene = strut_gate();
  const hrmplan::CollisionWorld3 world(scene);
  const hrmplan::Points3 ref = strut_gate_reference();
  const hrmplan::PlannerResult3 a = hrmplan::plan_local(scene, world, ref);
  const hrmplan::PlannerResult3 b = hrmplan::plan_local(scene, world, ref);
  REQUIRE(a.status == b.status);
  REQUIRE(a.path.rows() == b.path.rows());
  CHECK((a.path - b.path).cwiseAbs().maxCoeff() == 0.0);
  CHECK(a.iterations == b.iterations);
}

TEST_CASE("3-D planner: a reference that stays on the floor keeps every node on it", "[planner3]") {
  // The start and the target on the floor with a sphere in the way: the plan turns in the base
  // plane (yaw joints) and never leaves it.
  hrmplan::Scene3 s;
  s.robot = hrmplan::PlanarRobot{};
  const double L = s.robot.link_length;
  s.start_backbone.resize(9, 3);
  for (int k = 0; k <= 8; ++k) s.start_backbone.row(k) << (k - 8) * L, 0, 100;
  s.target = Eigen::Vector3d(12 * L, 0, 100);
  hrmplan::Sphere ball;
  ball.center = Eigen::Vector3d(5 * L, 10, 100);
  ball.radius = 60;
  s.obstacles.push_back(ball);
  hrmplan::Points3 ref(2, 3);
  ref.row(0) = s.start_backbone.row(8);
  ref.row(1) = s.target.transpose();
  const hrmplan::PlannerResult3 r = hrmplan::plan_local(s, ref);
  INFO(r.message);
  REQUIRE(r.status == hrmplan::PlanStatus::reached);
  CHECK((r.path.col(2).array() - 100).abs().maxCoeff() <= 1e-9);
  CHECK(r.rotations > 0);
  const hrmplan::CollisionWorld3 world(s);
  CHECK(sampled_clearance(r.path, s.robot, world, 64) > 0);
}

TEST_CASE("3-D planner: a blocked way fails with a message that says where", "[planner3]") {
  hrmplan::Scene3 s;
  const double L = s.robot.link_length;
  s.start_backbone.resize(9, 3);
  for (int k = 0; k <= 8; ++k) s.start_backbone.row(k) << (k - 8) * L, 0, 0;
  s.target = Eigen::Vector3d(6 * L, 0, 0);
  hrmplan::Box wall;  // a wall across the way, far larger than the arm's reach
  wall.center = Eigen::Vector3d(3 * L, 0, 0);
  wall.size = Eigen::Vector3d(20, 40 * L, 40 * L);
  s.obstacles.push_back(wall);
  hrmplan::Points3 ref(2, 3);
  ref.row(0) = s.start_backbone.row(8);
  ref.row(1) = s.target.transpose();
  hrmplan::PlannerOptions o;
  o.max_iterations = 400;
  const hrmplan::PlannerResult3 r = hrmplan::plan_local(s, ref, o);
  REQUIRE(r.status == hrmplan::PlanStatus::failed);
  CHECK_THAT(r.message, Contains("stuck at") || Contains("iteration limit") || Contains("backtrack limit"));
  CHECK_THAT(r.message, Contains("obstacle 0 (box)"));
}

TEST_CASE("3-D planner: the expanded baseline keeps e from every obstacle", "[planner3]") {
  hrmplan::Scene3 s;
  const double L = s.robot.link_length;
  s.start_backbone.resize(9, 3);
  for (int k = 0; k <= 8; ++k) s.start_backbone.row(k) << (k - 8) * L, 0, 0;
  s.target = Eigen::Vector3d(10 * L, 0, 0);
  hrmplan::Cylinder post;  // a vertical post just off the straight way
  post.center = Eigen::Vector3d(4 * L, 60, 0);
  post.radius = 30;
  post.length = 2000;
  s.obstacles.push_back(post);
  hrmplan::Points3 ref(3, 3);
  ref.row(0) = s.start_backbone.row(8);
  ref.row(1) << 4 * L, -200, 0;
  ref.row(2) = s.target.transpose();
  hrmplan::PlannerOptions o;
  o.method = hrmplan::PlannerMethod::expanded;
  const hrmplan::PlannerResult3 r = hrmplan::plan_local(s, ref, o);
  INFO(r.message);
  REQUIRE(r.status == hrmplan::PlanStatus::reached);
  // Every node segment's centreline keeps e (89.25) from the post: the capsule of radius e.
  const hrmplan::CollisionWorld3 world(s);
  const hrmplan::Points3 nodes = r.path.bottomRows(r.path.rows() - 8);
  const hrmplan::MotionSweep3 grown(nodes, hrmplan::max_expanded_size(s.robot), L);
  CHECK(hrmplan::motion_clearance(grown, world).distance > 0);
}
