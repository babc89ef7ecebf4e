// Time-optimal trajectories of 3-D plans (planning/trajectory.hpp, "Dimensions"): the exact
// s- and heading-derivatives of all 16 arm joints against finite differences of the model's
// backbone inverse, every limit at every sample, the motion at s(t) through the forward
// kinematics (turns in place included), and a plan in its base plane timed as the planar plan.
#include <catch2/catch.hpp>

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"
#include "support/table_deviation.hpp"

#include <cmath>
#include <random>

using namespace hrmplan;

namespace {

constexpr double kL = 128.5;

Eigen::Vector3d direction(double yaw, double pitch) {
  return Eigen::Vector3d(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch));
}

// A 3-D plan of the 8-link arm: the start backbone along +x at height z0, 3 links on, a turn of
// `yaw` in the base plane (which the base passes: a turn in place), 4 links, then the tip climbs
// and bends (yaw, pitch per node from `bends`), never more than 7 links, so the base stays in its
// plane.
Plan3 spatial_plan(double yaw, const std::vector<std::pair<double, double>>& bends, double z0 = 40.0) {
  Plan3 p;
  p.status = PlanStatus::reached;
  p.robot.links = 8;
  p.robot.link_length = kL;
  std::vector<Eigen::Vector3d> pts;
  Eigen::Vector3d x(0, 0, z0);
  for (int i = 0; i < 12; ++i, x += kL * Eigen::Vector3d::UnitX()) pts.push_back(x);
  Eigen::Vector3d d = direction(yaw, 0);
  for (int i = 0; i < 4; ++i) pts.push_back(pts.back() + kL * d);
  for (const auto& b : bends) pts.push_back(pts.back() + kL * direction(b.first, b.second));
  p.path.resize(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) p.path.row(Eigen::Index(i)) = pts[i].transpose();
  return p;
}

const std::vector<std::pair<double, double>> kBends = {{0.8, 0.3}, {1.1, 0.7}, {0.6, 0.9}, {0.2, 0.6}, {-0.2, 0.4}};

double max_abs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

TEST_CASE("time_parameterize 3-D: joint s-derivatives match finite differences of the backbone inverse", "[trajectory]") {
  const Plan3 plan = spatial_plan(0.5, kBends);
  const FollowTheLeader3d m(plan.path, 8, kL);
  const Hrmd arm = arm_model_for(plan.robot);
  const Trajectory tr = time_parameterize(plan, TrajectoryLimits::defaults());
  REQUIRE(tr.dimension() == 3);
  CHECK_THROWS_AS(tr.motion(), InvalidArgument);
  const std::vector<double>& pass = tr.passages();
  // Sample the trajectory at many instants away from passages: arm_joint_rates / s_dot is dq/ds.
  const double h = 1e-4;
  int checked = 0;
  TrajectorySample smp;
  for (int k = 1; k < 400; ++k) {
    tr.sample(tr.duration() * k / 400.0, smp);
    if (smp.s_dot < 1e-3) continue;  // a turn in place or a stop
    const double s = smp.s;
    bool near = s < 2 * h || s > m.length() - 2 * h;
    for (double ps : pass) near |= std::abs(ps - s) < 2 * h;
    if (near) continue;
    CAPTURE(s);
    const Eigen::VectorXd q = arm_joints_at(arm, m, s);
    const Eigen::VectorXd qp = arm_joints_at(arm, m, s + h), qm = arm_joints_at(arm, m, s - h);
    CHECK(max_abs(smp.arm_joints - q) < 1e-12);
    const Eigen::VectorXd fd1 = (qp - qm) / (2 * h), fd2 = (qp - 2 * q + qm) / (h * h);
    const Eigen::VectorXd dq = smp.work.dq, ddq = smp.work.ddq;
    CHECK(max_abs(fd1 - dq) < 1e-7 * (1 + max_abs(dq)));
    CHECK(max_abs(fd2 - ddq) < 2e-4 * (1 + max_abs(ddq)));
    CHECK(max_abs(smp.arm_joint_rates - dq * smp.s_dot) < 1e-12 * (1 + max_abs(dq) * smp.s_dot));
    ++checked;
  }
  CHECK(checked > 200);
}

TEST_CASE("time_parameterize 3-D: heading derivatives of the turn in place match finite differences", "[trajectory]") {
  const Plan3 plan = spatial_plan(0.7, kBends);
  const Hrmd arm = arm_model_for(plan.robot);
  const Trajectory tr = time_parameterize(plan, TrajectoryLimits::defaults());
  const FollowTheLeader3d& m = tr.motion3();
  TrajectorySample smp;
  int turning = 0;
  for (int k = 1; k < 4000; ++k) {
    tr.sample(tr.duration() * k / 4000.0, smp);
    const double r = smp.base_velocity[1];
    if (r == 0) continue;
    CAPTURE(smp.t, smp.base[2], r);
    CHECK(smp.s_dot == 0);
    CHECK(smp.base_velocity[0] == 0);
    // the backbone stays: the joints at this heading rebuild the motion's backbone
    const Points3 bb = m.backbone(smp.s);
    const Points3 re = backbone_of_arm_joints(arm, smp.base, plan.path(0, 2), smp.arm_joints);
    CHECK((re - bb).cwiseAbs().maxCoeff() < 1e-9 * kL);
    // rates = dq/dh r, with dq/dh from finite differences of the inverse in the heading
    const double d = 1e-5;
    const Eigen::VectorXd qp = arm_joints_of_backbone(arm, bb, smp.base[2] + d, plan.path(0, 2));
    const Eigen::VectorXd qm = arm_joints_of_backbone(arm, bb, smp.base[2] - d, plan.path(0, 2));
    CHECK(max_abs((qp - qm) / (2 * d) * r - smp.arm_joint_rates) < 1e-7);
    ++turning;
  }
  CHECK(turning > 10);
}

TEST_CASE("time_parameterize 3-D: every sample within every limit, motion at s(t) through the forward kinematics",
          "[trajectory]") {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> yaw(-0.9, 0.9), pitch(-0.8, 0.8), turn(-1.2, 1.2);
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<std::pair<double, double>> bends;
    for (int i = 0; i < 5; ++i) bends.push_back({yaw(rng), pitch(rng)});
    const Plan3 plan = spatial_plan(turn(rng), bends, 25.0 * trial);
    CAPTURE(trial);
    const TrajectoryLimits lim = TrajectoryLimits::defaults();
    const Trajectory tr = time_parameterize(plan, lim);
    const Hrmd arm = arm_model_for(plan.robot);
    const TrajectoryRecord r = tr.record();
    REQUIRE(r.samples.size() > 10);
    const double T = lim.control_period, tol = 1 + 1e-9;
    int turned = 0;
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const TrajectorySample& s = r.samples[i];
      CAPTURE(i, s.t, s.s);
      CHECK(s.s_dot <= *lim.tip_speed * tol);
      CHECK(std::abs(s.base_velocity[0]) <= *lim.base_speed * tol);
      CHECK(std::abs(s.base_velocity[1]) <= *lim.base_yaw_rate * tol);
      CHECK(max_abs(s.arm_joint_rates) <= *lim.joint_rate * tol);
      CHECK(max_abs(s.cable_rates) <= *lim.cable_rate * tol);
      if (s.base_velocity[1] != 0) {
        CHECK(s.s_dot == 0);
        ++turned;
      }
      if (i % 7 == 0) {
        const Points3 re = backbone_of_arm_joints(arm, s.base, plan.path(0, 2), s.arm_joints);
        CHECK((re - tr.motion3().backbone(s.s)).cwiseAbs().maxCoeff() < 1e-6 * kL);
      }
      if (i == 0) continue;
      const TrajectorySample& p = r.samples[i - 1];
      CHECK(s.s >= p.s);
      CHECK(std::abs(s.s_dot - p.s_dot) <= *lim.tip_acceleration * T * tol);
      CHECK(std::abs(s.base_velocity[0] - p.base_velocity[0]) <= *lim.base_acceleration * T * tol);
      CHECK(max_abs(s.arm_joint_rates - p.arm_joint_rates) <= *lim.joint_acceleration * T * tol);
    }
    CHECK(turned > 0);
    CHECK(r.samples.back().s == Approx(tr.motion3().length()));
    CHECK(r.samples.back().s_dot == Approx(0).margin(1e-9));
  }
}

TEST_CASE("time_parameterize 3-D: a turn in place where joint and cable limits bind is time-optimal", "[trajectory]") {
  // Joint and cable limits below the yaw limit: in space every joint may turn back during the
  // turn at |dq/dh| that changes along it, so a cruise at one bounded rate would be slow; the
  // heading's TOPP keeps some limit tight at every instant of the turn, and every limit holds.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> yaw(-0.9, 0.9), pitch(-0.8, 0.8), turn(-1.2, 1.2);
  int turn_samples = 0;
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<std::pair<double, double>> bends;
    for (int i = 0; i < 5; ++i) bends.push_back({yaw(rng), pitch(rng)});
    const Plan3 plan = spatial_plan(turn(rng), bends, 30.0);
    CAPTURE(trial);
    TrajectoryLimits lim = TrajectoryLimits::defaults();
    lim.joint_rate = 0.3;
    lim.cable_rate = 6;
    const Trajectory tr = time_parameterize(plan, lim);
    TrajectorySample s, sp, sm;
    const double h = 1e-6, T = lim.control_period;
    for (double t = 0; t < tr.duration(); t += T) {
      tr.sample(t, s);
      if (s.base_velocity[1] == 0) continue;
      tr.sample(t + h, sp);
      tr.sample(t - h, sm);
      if (sp.base_velocity[1] == 0 || sm.base_velocity[1] == 0) continue;  // the turn's ends
      CAPTURE(t);
      const double yaw_rate = std::abs(s.base_velocity[1]), jr = max_abs(s.arm_joint_rates), cr = max_abs(s.cable_rates);
      const double acc = max_abs(sp.arm_joint_rates - sm.arm_joint_rates) / (2 * h);
      CHECK(yaw_rate <= *lim.base_yaw_rate * (1 + 1e-9));
      CHECK(jr <= *lim.joint_rate * (1 + 1e-9));
      CHECK(cr <= *lim.cable_rate * (1 + 1e-9));
      CHECK(acc <= *lim.joint_acceleration * (1 + 1e-4));
      const double tight = std::max({yaw_rate / *lim.base_yaw_rate, jr / *lim.joint_rate, cr / *lim.cable_rate,
                                     acc / *lim.joint_acceleration});
      CHECK(tight > 0.95);
      ++turn_samples;
    }
  }
  CHECK(turn_samples > 1000);
}

TEST_CASE("time_parameterize 3-D: a plan in its base plane is timed as the planar plan", "[trajectory]") {
  // In the base plane the yaw joints take the planar angles: without cable limits (the cables
  // of a yaw and of a pitch bend differ) the timing is the planar one.
  Plan3 p3 = spatial_plan(0.6, {{0.9, 0.0}, {1.2, 0.0}, {0.7, 0.0}});
  Plan p2;
  p2.status = PlanStatus::reached;
  p2.robot = p3.robot;
  p2.path = p3.path.leftCols(2);
  TrajectoryLimits lim = TrajectoryLimits::defaults();
  lim.cable_rate.reset();
  TrajectoryOptions same;  // the same grid (space refines more thoroughly)
  same.max_refinements = 0;
  const Trajectory t2 = time_parameterize(p2, lim, same), t3 = time_parameterize(p3, lim, same);
  CHECK(t3.duration() == Approx(t2.duration()).epsilon(1e-9));
  // refined, the 3-D timing checks more points (a finer grid): both within the few per cent of
  // optimality that refinement promises
  const double d2 = time_parameterize(p2, lim).duration(), d3 = time_parameterize(p3, lim).duration();
  CHECK(std::abs(d3 - d2) <= 0.02 * d2);
  const Hrmd arm = arm_model_for(p3.robot);
  TrajectorySample a, b;
  for (int k = 0; k <= 100; ++k) {
    const double t = t2.duration() * k / 100.0;
    t2.sample(t, a);
    t3.sample(t, b);
    CAPTURE(t);
    CHECK(b.s == Approx(a.s).margin(1e-9 * kL));
    for (int j = 0; j < 8; ++j) {
      CHECK(b.arm_joint_rates[arm.yaw_joint(j)] == Approx(a.arm_joint_rates[arm.pitch_joint(j)]).margin(1e-9));
      CHECK(b.arm_joint_rates[arm.pitch_joint(j)] == Approx(0).margin(1e-9));
    }
  }
}

TEST_CASE("time_parameterize 3-D: bad input is refused with a clear message", "[trajectory]") {
  Plan3 p = spatial_plan(0.5, kBends);
  p.status = PlanStatus::failed;
  p.message = "stuck";
  CHECK_THROWS_WITH(time_parameterize(p), Catch::Contains("failed") && Catch::Contains("stuck"));
  Plan3 still = spatial_plan(0.5, {});
  still.path.conservativeResize(9, 3);
  CHECK_THROWS_WITH(time_parameterize(still), Catch::Contains("only the start backbone"));
  // a base that leaves its plane: 10 climbing links, so the base reaches them
  Plan3 lift = spatial_plan(0.0, {});
  lift.path.conservativeResize(22, 3);
  for (Eigen::Index i = 12; i < 22; ++i) lift.path.row(i) = lift.path.row(i - 1) + kL * direction(0.0, 0.3).transpose();
  CHECK_THROWS_WITH(time_parameterize(lift), Catch::Contains("plane"));
}

TEST_CASE("TrajectoryTable 3-D: its samples are Trajectory::sample's within the tolerance", "[trajectory]") {
  std::mt19937 rng(20261224);  // the plans of the limits test above
  std::uniform_real_distribution<double> yaw(-0.9, 0.9), pitch(-0.8, 0.8), turn(-1.2, 1.2);
  const TrajectoryLimits lim = TrajectoryLimits::defaults();
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<std::pair<double, double>> bends;
    for (int i = 0; i < 5; ++i) bends.push_back({yaw(rng), pitch(rng)});
    const Trajectory tr = time_parameterize(spatial_plan(turn(rng), bends, 20.0 * trial), lim);
    const TrajectoryTable table(tr);
    const test::TableDeviation d = test::table_deviation(tr, table, unsigned(trial));
    CAPTURE(trial, table.segments(), d.time, d.angle, d.length, d.angle_rate, d.length_rate, d.base_rate);
    CHECK(table.max_angle_error() <= 1e-9);
    CHECK(table.max_length_error() <= 1e-9 * kL);
    CHECK(d.time == 0);
    CHECK(d.angle <= 2e-9);
    CHECK(d.length <= 2e-9 * kL);
    CHECK(d.angle_rate <= 1e-6 * *lim.joint_rate);
    CHECK(d.length_rate <= 1e-6 * *lim.cable_rate);
    CHECK(d.base_rate <= 1e-6 * *lim.base_speed);
  }
  CHECK_THROWS_WITH(TrajectoryTable(time_parameterize(spatial_plan(0.5, kBends), lim), 0.0),
                    Catch::Contains("tolerance must be a finite number > 0, got 0"));
}
