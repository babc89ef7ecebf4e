// Time-optimal trajectories (planning/trajectory.hpp, io/trajectory_io.hpp): the exact
// s-derivatives against finite differences, every limit at every sample, the rate-jump rule,
// the analytic trapezoid of a straight plan, turning in place, bad input, file round trips.
#include <catch2/catch.hpp>

#include "hrmplan/core/error.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/trajectory_io.hpp"
#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/plan.hpp"
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"
#include "hrmplan/planning/trajectory_usage.hpp"
#include "support/random.hpp"
#include "support/table_deviation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

using namespace hrmplan;

namespace {

// A plan whose start backbone lies along +x and whose path then runs `straight` more links along
// +x, turns by `turn` rad and runs `after` links on.
Plan corner_plan(int straight, double turn, int after, int links = 8, double L = 128.5) {
  Plan p;
  p.status = PlanStatus::reached;
  p.robot.links = links;
  p.robot.link_length = L;
  const int K = links + 1 + straight + after;
  p.path.resize(K, 2);
  Eigen::Vector2d x(0, 0), d(1, 0);
  for (int i = 0; i < K; ++i) {
    p.path.row(i) = x.transpose();
    if (i == links + straight) d = Eigen::Vector2d(std::cos(turn), std::sin(turn));
    x += L * d;
  }
  return p;
}

double max_abs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

TEST_CASE("motion_derivatives: exact d/ds and d2/ds2 of the backbone match finite differences", "[trajectory]") {
  const Plan plan = corner_plan(3, 0.7, 12);
  const FollowTheLeaderd m(plan.path, plan.robot.links, plan.robot.link_length);
  detail::MotionWork w, wp, wm;
  const double h = 1e-3;
  int checked = 0;
  for (double s = 3.0; s < m.length() - 3.0; s += 7.3) {
    detail::motion_derivatives(m, s, 0, -1, w);
    detail::motion_derivatives(m, s + h, 0, int(w.seg[0]), wp);
    detail::motion_derivatives(m, s - h, 0, int(w.seg[0]), wm);
    if ((wp.seg - w.seg).cwiseAbs().sum() || (wm.seg - w.seg).cwiseAbs().sum()) continue;  // a passage in between
    CAPTURE(s);
    const Eigen::MatrixXd fd1 = (wp.P - wm.P) / (2 * h);
    const Eigen::MatrixXd fd2 = (wp.P - 2 * w.P + wm.P) / (h * h);
    CHECK((fd1 - w.dP).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((fd2 - w.ddP).cwiseAbs().maxCoeff() < 1e-4);
    // the links keep their length: (p - q).(p' - q') = 0
    for (int k = 1; k <= plan.robot.links; ++k)
      CHECK(std::abs((w.P.row(k) - w.P.row(k - 1)).dot(w.dP.row(k) - w.dP.row(k - 1))) < 1e-9 * plan.robot.link_length);
    ++checked;
  }
  CHECK(checked > 20);
}

TEST_CASE("time_parameterize: a straight plan gives the analytic trapezoid", "[trajectory]") {
  const Plan plan = corner_plan(10, 0.0, 0);
  TrajectoryLimits lim;
  lim.tip_speed = 100;
  lim.tip_acceleration = 50;
  TrajectoryOptions o;
  o.margin = 0;
  const Trajectory tr = time_parameterize(plan, lim, o);
  const double S = 10 * 128.5, v = 100, a = 50;
  // exact but for the grid: where the profile reaches the cruise speed inside a grid interval
  // that interval accelerates a little less (1e-4 relative at the default grid of L/16)
  CHECK(tr.duration() >= (S / v + v / a) * (1 - 1e-12));
  CHECK(tr.duration() == Approx(S / v + v / a).epsilon(1e-4));
  // short: a triangle
  const Plan short_plan = corner_plan(1, 0.0, 0);
  lim.tip_speed = 1000;
  const Trajectory t2 = time_parameterize(short_plan, lim, o);
  CHECK(t2.duration() == Approx(2 * std::sqrt(128.5 / a)).epsilon(1e-9));
  // the base's speed limit applies too (all points move with the tip on a straight plan)
  TrajectoryLimits lb;
  lb.base_speed = 80;
  lb.base_acceleration = 40;
  const Trajectory t3 = time_parameterize(plan, lb, o);
  CHECK(t3.duration() >= (S / 80 + 80.0 / 40) * (1 - 1e-12));
  CHECK(t3.duration() == Approx(S / 80 + 80.0 / 40).epsilon(1e-4));
}

TEST_CASE("time_parameterize: every sample within every limit, rate changes within acceleration x period", "[trajectory]") {
  for (double turn : {0.4, -0.9, 1.3}) {
    CAPTURE(turn);
    const Plan plan = corner_plan(2, turn, 14);
    const TrajectoryLimits lim = TrajectoryLimits::defaults();
    const Trajectory tr = time_parameterize(plan, lim);
    const TrajectoryRecord r = tr.record();
    REQUIRE(r.samples.size() > 10);
    const double T = lim.control_period;
    const double tol = 1 + 1e-9;
    bool turned = false;
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const TrajectorySample& s = r.samples[i];
      CAPTURE(i, s.t, s.s);
      CHECK(s.s_dot <= *lim.tip_speed * tol);
      CHECK(std::abs(s.base_velocity[0]) <= *lim.base_speed * tol);
      CHECK(std::abs(s.base_velocity[1]) <= *lim.base_yaw_rate * tol);
      CHECK(max_abs(s.arm_joint_rates) <= *lim.joint_rate * tol);
      CHECK(max_abs(s.cable_rates) <= *lim.cable_rate * tol);
      // the base turns only in place
      if (s.base_velocity[1] != 0) {
        CHECK(s.base_velocity[0] == 0);
        CHECK(s.s_dot == 0);
        turned = true;
      }
      if (i == 0) continue;
      const TrajectorySample& p = r.samples[i - 1];
      const double dt = s.t - p.t;
      CHECK(dt <= T * (1 + 1e-9));
      CHECK(s.s >= p.s);
      CHECK(std::abs(s.s_dot - p.s_dot) <= *lim.tip_acceleration * T * tol);
      CHECK(std::abs(s.base_velocity[0] - p.base_velocity[0]) <= *lim.base_acceleration * T * tol);
      CHECK(max_abs(s.arm_joint_rates - p.arm_joint_rates) <= *lim.joint_acceleration * T * tol);
    }
    CHECK(turned);  // the base passes the corner node
    CHECK(r.samples.back().s == Approx(FollowTheLeaderd(plan.path, 8, 128.5).length()));
    CHECK(r.samples.front().s_dot == 0);
    CHECK(r.samples.back().s_dot == Approx(0).margin(1e-9));
  }
}

TEST_CASE("time_parameterize: a turn in place under a cable cap that varies along it is time-optimal", "[trajectory]") {
  // A cable limit low enough to bind on the turn: the turn's joint (pair 0's pitch) drives every
  // cable, at |dL/dq| that changes with the joint angle, so the yaw rate cap varies along the turn.
  for (double turn : {0.9, -1.3}) {
    CAPTURE(turn);
    const Plan plan = corner_plan(2, turn, 10);
    TrajectoryLimits lim;
    lim.tip_speed = 100;
    lim.tip_acceleration = 200;
    lim.base_yaw_rate = 0.5;
    lim.joint_rate = 0.5;
    lim.joint_acceleration = 2;
    lim.cable_rate = 9;
    const Trajectory tr = time_parameterize(plan, lim);  // (the default margin: 1e-4)
    // The turn: its pieces and its duration.
    double t0 = -1, t1 = -1;
    for (std::size_t i = 0; i < tr.pieces().size(); ++i) {
      const auto& p = tr.pieces()[i];
      if (!p.turn) continue;
      if (t0 < 0) t0 = p.t0;
      t1 = i + 1 < tr.pieces().size() ? tr.pieces()[i + 1].t0 : tr.duration();
    }
    REQUIRE(t0 >= 0);
    const TrajectorySample before = tr.sample(t0), after = tr.sample(t1);
    const Hrmd arm = arm_model_for(plan.robot);
    const CableKinematicsd cables(arm.cables(), arm.universal_joints());
    const int j0 = arm.pitch_joint(0);
    const double D = std::abs(turn), sg = turn > 0 ? 1.0 : -1.0;
    CHECK(after.arm_joints[j0] == Approx(before.arm_joints[j0] - turn).margin(1e-12));
    // Independent: a dense grid over the turn's progress, the cap min(yaw, joint, cable / |dL/dq|)^2
    // at every point, forward and backward passes at the joint acceleration, x linear between.
    const int N = 20000;
    std::vector<double> X(N + 1);
    Eigen::VectorXd q = before.arm_joints, len(cables.cables()), dlen(cables.cables());
    const Eigen::VectorXd unit = Eigen::VectorXd::Unit(q.size(), j0);
    double cmin = 1e300, cmax = 0;
    for (int k = 0; k <= N; ++k) {
      q[j0] = before.arm_joints[j0] - sg * D * k / N;
      cables.length_rates(q, unit, len, dlen);
      const double c = dlen.cwiseAbs().maxCoeff();
      cmin = std::min(cmin, c), cmax = std::max(cmax, c);
      const double r = std::min(0.5, 9 / c);
      X[k] = r * r;
    }
    REQUIRE(9 / cmax < 0.5);       // the cable binds somewhere on the turn
    REQUIRE(cmax > 1.05 * cmin);   // and its cap varies
    std::vector<double> F(N + 1), B(N + 1);
    const double dp = D / N, a = 2;
    F[0] = 0;
    for (int k = 1; k <= N; ++k) F[k] = std::min(X[k], F[k - 1] + 2 * a * dp);
    B[N] = 0;
    for (int k = N; k-- > 0;) B[k] = std::min(X[k], B[k + 1] + 2 * a * dp);
    double brute = 0;
    for (int k = 0; k < N; ++k) brute += 2 * dp / (std::sqrt(std::min(F[k], B[k])) + std::sqrt(std::min(F[k + 1], B[k + 1])));
    CHECK((t1 - t0) == Approx(brute).epsilon(2e-4));
    // The previous timing cruised at the cap of the worst angle (a trapezoid at 9 / cmax): slower.
    const double rp = std::min(9 / cmax, std::sqrt(D * a));
    const double trapezoid = rp / a + D / rp;
    CHECK((t1 - t0) < 0.97 * trapezoid);
    // Every limit at dense instants of the turn, and some limit tight (within 2 %) at each.
    TrajectorySample s, sp, sm;
    const double h = 1e-6;
    for (int k = 1; k < 2000; ++k) {
      const double t = t0 + (t1 - t0) * k / 2000;
      tr.sample(t, s);
      tr.sample(t + h, sp);
      tr.sample(t - h, sm);
      CAPTURE(t);
      const double yaw = std::abs(s.base_velocity[1]);
      CHECK(yaw <= 0.5 * (1 + 1e-9));
      CHECK(max_abs(s.arm_joint_rates) <= 0.5 * (1 + 1e-9));
      CHECK(max_abs(s.cable_rates) <= 9 * (1 + 1e-7));
      const double acc = max_abs(sp.arm_joint_rates - sm.arm_joint_rates) / (2 * h);
      CHECK(acc <= 2 * (1 + 1e-4));
      const double tight = std::max({yaw / 0.5, max_abs(s.cable_rates) / 9, acc / 2});
      CHECK(tight > 0.98);
    }
  }
}

TEST_CASE("Trajectory::sample: the motion at s(t) is the plan's motion", "[trajectory]") {
  const Plan plan = corner_plan(2, 0.8, 10);
  const Trajectory tr = time_parameterize(plan);
  const FollowTheLeaderd& m = tr.motion();
  const Hrmd arm = arm_model_for(plan.robot);
  TrajectorySample s;
  for (int k = 0; k <= 200; ++k) {
    const double t = tr.duration() * k / 200.0;
    tr.sample(t, s);
    CAPTURE(t, s.s);
    const FollowTheLeaderd::Points bb = m.backbone(s.s);
    CHECK((s.work.P - Eigen::MatrixXd(bb)).cwiseAbs().maxCoeff() < 1e-6 * 128.5);
    // the joints rebuild the backbone through the planar chain from the base pose
    const Eigen::VectorXd planar = arm.planar_from_arm_joints(s.arm_joints);
    const FollowTheLeaderd::Points re =
        planar_backbone<double>(Eigen::Vector2d(s.base[0], s.base[1]), s.base[2], planar, 128.5);
    CHECK((re - bb).cwiseAbs().maxCoeff() < 1e-6 * 128.5);
  }
}

TEST_CASE("time_parameterize: bad input is refused with a clear message", "[trajectory]") {
  Plan plan = corner_plan(2, 0.5, 4);
  plan.status = PlanStatus::failed;
  plan.message = "time limit: ...";
  CHECK_THROWS_WITH(time_parameterize(plan), Catch::Contains("failed"));
  plan = corner_plan(0, 0.0, 0);
  CHECK_THROWS_WITH(time_parameterize(plan), Catch::Contains("without motion"));
  plan = corner_plan(2, 0.5, 4);
  TrajectoryLimits l;
  l.joint_rate = 0.0;
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("limits.joint_rate"));
  l = TrajectoryLimits{};
  l.cable_rate = -2;
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("limits.cable_rate"));
  l = TrajectoryLimits{};
  l.base_speed = 0.8;  // m/s given for a mm plan
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("m/s"));
  l.base_speed = 1e-4;
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("m/s"));
  l = TrajectoryLimits{};
  l.control_period = 0;
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("control_period"));
  // only joint, yaw and cable limits: nothing bounds the sliding along a straight stretch
  l = TrajectoryLimits{};
  l.joint_rate = 0.5;
  l.joint_acceleration = 2;
  l.base_yaw_rate = 0.5;
  l.cable_rate = 20;
  CHECK_THROWS_WITH(time_parameterize(plan, l), Catch::Contains("none of tip_speed, tip_acceleration, base_speed"));
  CHECK_THROWS_WITH(time_parameterize(plan, TrajectoryLimits{}), Catch::Contains("none of tip_speed"));
  l.tip_acceleration = 200;  // any one of the four is enough
  CHECK(std::isfinite(time_parameterize(plan, l).duration()));
}

TEST_CASE("Trajectory: a NaN time is refused, the sample count is known beforehand and capped", "[trajectory]") {
  const Plan plan = corner_plan(2, 0.5, 4);
  TrajectoryLimits lim = TrajectoryLimits::defaults();
  const Trajectory tr = time_parameterize(plan, lim);
  TrajectorySample s;
  // A NaN clamped to 0 would command the start pose (a reviewer's finding): refused.
  CHECK_THROWS_WITH(tr.sample(std::nan(""), s), Catch::Contains("t is NaN"));
  CHECK_THROWS_AS(TrajectoryTable(tr, 1e-6).sample(std::nan(""), s), InvalidArgument);
  tr.sample(std::numeric_limits<double>::infinity(), s);  // +inf is past the end: the end
  CHECK(s.t == tr.duration());
  for (double T : {1e-3, 0.05, 0.0137, 1.0, 100.0}) {
    CAPTURE(T);
    lim.control_period = T;
    const Trajectory a = time_parameterize(plan, lim);
    CHECK(a.sample_count() == a.sample_times().size());
  }
  // Far below the defaults the motion lasts hours: the file is refused, naming the duration.
  lim = TrajectoryLimits::defaults();
  lim.tip_acceleration = 1e-3;
  const Trajectory slow = time_parameterize(plan, lim);
  REQUIRE(slow.sample_count() > Trajectory::default_max_samples);
  CHECK_THROWS_WITH(slow.record(), Catch::Contains("the trajectory lasts") && Catch::Contains("max_samples = 2000000"));
  CHECK_THROWS_AS(slow.sample_times(), InvalidArgument);
  CHECK_THROWS_AS(tr.record(tr.sample_count() - 1), InvalidArgument);
  CHECK(tr.record(tr.sample_count()).samples.size() == tr.sample_count());
}

TEST_CASE("trajectory files: JSON round trip, CSV header with units, errors name the key path", "[trajectory][io]") {
  const Plan plan = read_plan(std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.plan.json");
  TrajectoryLimits lim = TrajectoryLimits::defaults();
  lim.control_period = 0.05;
  const TrajectoryRecord r = time_parameterize(plan, lim).record();
  const std::string text = format_trajectory(r);
  const TrajectoryRecord back = parse_trajectory(text, "t.json");
  REQUIRE(back.samples.size() == r.samples.size());
  CHECK(back.duration == r.duration);
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    CHECK(back.samples[i].t == r.samples[i].t);
    CHECK(back.samples[i].arm_joints == r.samples[i].arm_joints);
    CHECK(back.samples[i].cable_rates == r.samples[i].cable_rates);
  }
  CHECK(format_trajectory(back) == text);
  CHECK(std::isnan(back.samples[5].s_ddot));  // the format has no s_ddot: not a made-up 0
  {
    std::string ms = text;  // a base speed in m/s in a mm file (0.8 m/s written as 0.8)
    const std::size_t at = ms.find("\"base_speed\"");
    REQUIRE(at != std::string::npos);
    ms.replace(at, ms.find(',', at) - at, "\"base_speed\": 0.8");
    CHECK_THROWS_WITH(parse_trajectory(ms, "t.json"), Catch::Contains("t.json: limits.base_speed") && Catch::Contains("m/s"));
  }
  const std::string csv = format_trajectory_csv(r);
  CHECK(csv.rfind("t [s],s [mm],s_dot [mm/s],base_x [mm]", 0) == 0);
  CHECK(csv.find("q15_rate [rad/s]") != std::string::npos);
  CHECK(csv.find("cable23_rate [mm/s]") != std::string::npos);
  std::size_t rows = 0;
  for (char c : csv) rows += c == '\n';
  CHECK(rows == r.samples.size() + 1);

  TrajectoryRecord bad = r;
  bad.samples[3].arm_joints.resize(15);
  CHECK_THROWS_WITH(format_trajectory(bad), Catch::Contains("samples[3].arm_joints") && Catch::Contains("got 15"));
  bad = r;
  bad.samples[2].t += 0.01;
  CHECK_THROWS_WITH(format_trajectory(bad), Catch::Contains("samples[2].t"));
  std::string broken = text;
  broken.replace(broken.find("\"control_period\""), 16, "\"control_perio\"");
  CHECK_THROWS_WITH(parse_trajectory(broken, "t.json"), Catch::Contains("t.json: limits.control_period"));
  CHECK_THROWS_WITH(parse_limits("{\"joint_rte\": 1}", "l.json"), Catch::Contains("unknown limit \"joint_rte\""));
  CHECK_THROWS_WITH(parse_limits("{\"limits\": {\"joint_rate\": -1}}", "l.json"), Catch::Contains("l.json: limits.joint_rate"));
  CHECK(*parse_limits("{\"joint_rate\": 0.25}").joint_rate == 0.25);
}

TEST_CASE("TrajectoryTable: its samples are Trajectory::sample's within the tolerance", "[trajectory]") {
  std::vector<std::pair<std::string, Plan>> plans = {
      {"corner 0.8 (turn in place)", corner_plan(2, 0.8, 10)},
      {"corner -1.3 (turn in place)", corner_plan(1, -1.3, 6)},
      {"corner 0.5 behind the base", corner_plan(12, 0.5, 4)},
      {"two-pillars", read_plan(std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.plan.json")}};
  {
    PlannerOptions o;
    o.seed = 1;
    o.time_limit = 600;  // a safety stop: the iteration limits end the search
    plans.push_back({"bundled cavity", to_plan(plan_dse(read_scene(std::string(HRMPLAN_SCENES_DIR) + "/cavity.scene.json"), o))});
  }
  for (const auto& [name, plan] : plans) {
    CAPTURE(name);
    REQUIRE(plan.status);
    const double L = plan.robot.link_length;
    const Trajectory tr = time_parameterize(plan);
    const TrajectoryTable table(tr);
    CHECK(table.within_tolerance());
    CHECK(table.capped_segments() == 0);
    CHECK(table.max_angle_error() <= 1e-9);
    CHECK(table.max_length_error() <= 1e-9 * L);
    const test::TableDeviation d = test::table_deviation(tr, table, 5);
    CAPTURE(table.segments(), d.time, d.angle, d.length, d.angle_rate, d.length_rate, d.base_rate);
    // s(t) and its derivatives are the timing's own; the interpolated quantities keep within twice
    // the tolerance (measured: 6.4e-10 rad, 7.4e-10 L), their rates within 1e-6 of the limits.
    const TrajectoryLimits lim = TrajectoryLimits::defaults();
    CHECK(d.time == 0);
    CHECK(d.angle <= 2e-9);
    CHECK(d.length <= 2e-9 * L);
    CHECK(d.angle_rate <= 1e-6 * *lim.joint_rate);
    CHECK(d.length_rate <= 1e-6 * *lim.cable_rate);
    CHECK(d.base_rate <= 1e-6 * *lim.base_speed);
  }
}

namespace {

// A planar plan whose start backbone lies along +x and whose path then changes its heading by
// turns[i] at each node after the start tip (one link apart).
Plan heading_plan(int links, double L, const std::vector<double>& turns) {
  Plan p;
  p.status = PlanStatus::reached;
  p.robot.links = links;
  p.robot.link_length = L;
  const int K = links + 1 + int(turns.size());
  p.path.resize(K, 2);
  Eigen::Vector2d x(0, 0);
  double h = 0;
  for (int i = 0; i < K; ++i) {
    p.path.row(i) = x.transpose();
    if (i >= links) h += turns[std::size_t(i - links)];
    x += L * Eigen::Vector2d(std::cos(h), std::sin(h));
  }
  return p;
}

// Independent: the largest |relative link angle| of the motion's backbones at n + 1 tip arcs,
// from the backbone points alone (FollowTheLeader::backbone).
double brute_max_joint(const Plan& plan, int n) {
  const FollowTheLeaderd m(plan.path, plan.robot.links, plan.robot.link_length);
  double qm = 0;
  for (int k = 0; k <= n; ++k) {
    const FollowTheLeaderd::Points bb = m.backbone(m.length() * k / n);
    Eigen::Vector2d prev = bb.row(1) - bb.row(0);
    for (Eigen::Index j = 2; j < bb.rows(); ++j) {
      const Eigen::Vector2d e = bb.row(j) - bb.row(j - 1);
      qm = std::max(qm, std::abs(std::atan2(prev.x() * e.y() - prev.y() * e.x(), prev.dot(e))));
      prev = e;
    }
  }
  return qm;
}

// The largest ratio of each rate to its limit over samples every period / per (the exact
// sample()): tip speed, base speed, yaw rate, joint rates, cable rates (0 for an absent limit).
std::array<double, 5> dense_rate_ratios(const Trajectory& tr, int per) {
  const TrajectoryLimits& lim = tr.limits();
  std::array<double, 5> r{};
  TrajectorySample s;
  const double T = lim.control_period;
  const auto n = static_cast<long long>(std::ceil(tr.duration() / T * per));
  auto ratio = [](double v, const std::optional<double>& l) { return l ? v / *l : 0.0; };
  for (long long k = 0; k <= n; ++k) {
    tr.sample(std::min(tr.duration(), double(k) * T / per), s);
    r[0] = std::max(r[0], ratio(s.s_dot, lim.tip_speed));
    r[1] = std::max(r[1], ratio(std::abs(s.base_velocity[0]), lim.base_speed));
    r[2] = std::max(r[2], ratio(std::abs(s.base_velocity[1]), lim.base_yaw_rate));
    r[3] = std::max(r[3], ratio(max_abs(s.arm_joint_rates), lim.joint_rate));
    r[4] = std::max(r[4], ratio(max_abs(s.cable_rates), lim.cable_rate));
  }
  return r;
}

}  // namespace

TEST_CASE("time_parameterize: a plan that bends a joint past its limit is refused (a reviewer's 1.84x cable rate)", "[trajectory]") {
  // The reviewer's case: two 1.5 rad corners one link apart bend a joint to 1.96 rad, past the
  // robot's joint limit (pi/2) and past the cable model's max bend (90 degrees), where a
  // crossing's cable length passes through 0 and its rate jumps (the timing then broke the cable
  // limit by 1.84x between two grid points). Such a plan is refused, naming the joint and where.
  const Plan plan = heading_plan(6, 17.116629129500602,
                                 {1.5, 1.5, 1.6763523436382459e-06, -1.0567383180312975, -1.5, 0, 0, 0, 0, 0, 0, 0});
  REQUIRE(brute_max_joint(plan, 20000) > M_PI / 2 + 0.3);  // independent: the plan is past the limit
  TrajectoryLimits lim;
  lim.tip_speed = 100;
  lim.joint_rate = 0.486234;
  lim.cable_rate = 3.97806;
  lim.control_period = 0.00381599;
  TrajectoryOptions o;
  o.margin = 0;
  CHECK_THROWS_WITH(time_parameterize(plan, lim, o),
                    Catch::Contains("bends arm joint") && Catch::Contains("joint_limit is 1.57") && Catch::Contains("at tip arc s ="));
  // The same corners two links apart stay within the limit: timed, and every dense sample keeps
  // every rate (cable rates included) within its limit.
  const Plan ok = heading_plan(6, 17.116629129500602, {1.5, 0, 1.5, 0, -1.0567383180312975, 0, -1.5, 0, 0, 0, 0, 0, 0, 0});
  REQUIRE(brute_max_joint(ok, 20000) < M_PI / 2 - 1e-3);
  const Trajectory tr = time_parameterize(ok, lim, o);
  const auto r = dense_rate_ratios(tr, 20);
  CAPTURE(r[0], r[3], r[4]);
  for (double v : r) CHECK(v <= 1 + 1e-9);  // (1.00018 before the repair rounds)
}

TEST_CASE("time_parameterize: seeded random planar plans with sharp corners keep every rate at dense samples", "[trajectory]") {
  // Sharp heading changes (up to 1.5 rad, some in series), tight cable and joint rate limits,
  // margins 0 and small; samples every 1/20 of the control period from the exact sample(). A
  // plan whose joints leave the limit (by an independent scan of its backbones) must be refused.
  auto rng = test::make_rng(1212);
  int timed = 0, refused = 0;
  for (int c = 0; c < (test::kSanitized ? 3 : 10); ++c) {
    const int links = 4 + int(test::uniform(rng, 0, 5));
    const double L = std::exp(test::uniform(rng, std::log(15.0), std::log(300.0)));
    std::vector<double> turns;
    const int nodes = 3 + int(test::uniform(rng, 0, 4));
    for (int i = 0; i < nodes; ++i) {
      const double u = test::uniform(rng, 0, 1);
      const double t = u < 0.45 ? test::uniform(rng, 1.0, 1.5) : u < 0.8 ? test::uniform(rng, 0, 0.6) : 0.0;
      turns.push_back(test::uniform(rng, 0, 1) < 0.5 ? t : -t);
    }
    turns.push_back(0);
    turns.push_back(0);
    const Plan plan = heading_plan(links, L, turns);
    const double sc = L / 128.5;
    TrajectoryLimits lim;
    lim.tip_speed = test::uniform(rng, 20, 150) * sc;
    lim.joint_rate = test::uniform(rng, 0.1, 0.8);
    lim.cable_rate = test::uniform(rng, 1, 15) * sc;
    lim.base_yaw_rate = test::uniform(rng, 0.2, 1.0);
    lim.control_period = std::exp(test::uniform(rng, std::log(2e-3), std::log(0.01)));
    // Acceleration limits in about half the cases (the base's are what a stop's approach tests).
    if (test::uniform(rng, 0, 1) < 0.5) lim.tip_acceleration = test::uniform(rng, 20, 400) * sc;
    if (test::uniform(rng, 0, 1) < 0.5) lim.base_acceleration = test::uniform(rng, 20, 400) * sc;
    if (test::uniform(rng, 0, 1) < 0.5) lim.joint_acceleration = test::uniform(rng, 0.2, 5.0);
    TrajectoryOptions o;
    const double margins[] = {0, 0, 1e-5, 1e-4, 1e-3};
    o.margin = margins[int(test::uniform(rng, 0, 5))];
    const double qmax = brute_max_joint(plan, 20000);
    CAPTURE(c, links, L, qmax, o.margin, lim.control_period);
    if (qmax > M_PI / 2 + 1e-3) {
      CHECK_THROWS_WITH(time_parameterize(plan, lim, o), Catch::Contains("bends arm joint"));
      ++refused;
      continue;
    }
    if (qmax > M_PI / 2 - 1e-3) continue;  // at the limit within the scan's resolution: either answer
    const Trajectory tr = time_parameterize(plan, lim, o);
    const auto r = dense_rate_ratios(tr, 20);
    CAPTURE(r[0], r[2], r[3], r[4]);
    // Every rate within its limit, to 1e-9 (the checks flag a state halfway into the margin, the
    // other half is for the peaks between checked points; measured: at most 1 + 5e-10 at margin
    // 0, 1 - 3.9e-6 at margin 1e-5; before these fixes cable rates reached 1.0126 on such plans,
    // and 1.0002 at margin 0).
    for (double v : r) CHECK(v <= 1 + 1e-9);
    // Between consecutive samples of the file no rate changes by more than acceleration x period
    // (the last samples before a stop broke the base's by up to 24 %: sample() took the
    // derivatives of the segment after the node for a point within 1e-9 L before it).
    const TrajectoryRecord rec = tr.record();
    const double T = lim.control_period;
    double acc[3] = {0, 0, 0};
    for (std::size_t i = 1; i < rec.samples.size(); ++i) {
      const TrajectorySample &a = rec.samples[i - 1], &b = rec.samples[i];
      if (lim.tip_acceleration) acc[0] = std::max(acc[0], std::abs(b.s_dot - a.s_dot) / (*lim.tip_acceleration * T));
      if (lim.base_acceleration)
        acc[1] = std::max(acc[1], std::abs(b.base_velocity[0] - a.base_velocity[0]) / (*lim.base_acceleration * T));
      if (lim.joint_acceleration)
        acc[2] = std::max(acc[2], max_abs(b.arm_joint_rates - a.arm_joint_rates) / (*lim.joint_acceleration * T));
    }
    CAPTURE(acc[0], acc[1], acc[2]);
    for (double v : acc) CHECK(v <= 1 + 1e-9);
    ++timed;
  }
  CHECK(timed >= 4);
  CHECK(refused >= 1);
}

TEST_CASE("TrajectoryTable: a table that stops at its depth cap beyond the tolerance says so", "[trajectory]") {
  // 1e-17 rad (and x L) is below the rounding of the exact states: every piece halves 12 times
  // and stays beyond it, which the table must report (not only through max_*_error).
  const Plan plan = corner_plan(0, 0.8, 2, 3, 128.5);
  const Trajectory tr = time_parameterize(plan);
  const TrajectoryTable table(tr, 1e-17);
  CHECK(table.tolerance() == 1e-17);
  CHECK_FALSE(table.within_tolerance());
  CHECK(table.capped_segments() > 0);
  CHECK(table.capped_segments() <= table.segments());
  CHECK(std::max(table.max_angle_error(), table.max_length_error() / 128.5) > 1e-17);
  // The default tolerance on the same trajectory: within it, nothing capped.
  const TrajectoryTable ok(tr);
  CHECK(ok.within_tolerance());
  CHECK(ok.capped_segments() == 0);
  CHECK(ok.max_angle_error() <= 1e-9);
}

TEST_CASE("trajectory_usage: peaks of a hand-made record", "[trajectory]") {
  TrajectoryRecord r;
  r.limits.base_speed = 10.0;
  r.limits.joint_rate = 0.5;
  r.limits.joint_acceleration = 2.0;
  r.limits.cable_rate = 4.0;
  r.limits.control_period = 0.01;
  const double rates[3][2] = {{0.0, 0.0}, {0.01, -0.02}, {0.03, -0.045}};  // joint rates per sample
  const double cable[3] = {1.0, -3.0, 2.0}, u[3] = {2.0, -9.0, 5.0};
  for (int i = 0; i < 3; ++i) {
    TrajectorySample x;
    x.t = 0.01 * i;
    x.base_velocity = Eigen::Vector2d(u[i], 7.0);  // yaw rate 7: no yaw limit set, not measured
    x.arm_joint_rates = Eigen::Vector2d(rates[i][0], rates[i][1]);
    x.cable_rates = Eigen::VectorXd::Constant(1, cable[i]);
    r.samples.push_back(x);
  }
  const TrajectoryUsage use = trajectory_usage(r);
  REQUIRE(use.base_speed);
  CHECK(use.base_speed->ratio == Approx(0.9));
  CHECK(use.base_speed->t == Approx(0.01));
  CHECK_FALSE(use.base_yaw_rate);
  CHECK_FALSE(use.base_acceleration);
  CHECK_FALSE(use.tip_speed);
  REQUIRE(use.joint_rate);
  CHECK(use.joint_rate->ratio == Approx(0.09));  // |-0.045| / 0.5
  CHECK(use.joint_rate->index == 1);
  REQUIRE(use.joint_acceleration);
  // changes: (0.01, -0.02), (0.02, -0.025); over 2 x 0.01: the largest is 0.025 / 0.02
  CHECK(use.joint_acceleration->ratio == Approx(1.25));
  CHECK(use.joint_acceleration->index == 1);
  CHECK(use.joint_acceleration->t == Approx(0.02));
  REQUIRE(use.cable_rate);
  CHECK(use.cable_rate->ratio == Approx(0.75));
  CHECK(use.cable_rate->index == 0);
  const auto [peak, name] = use.worst();
  CHECK(name == "joint_acceleration");
  CHECK(peak.ratio == Approx(1.25));
  r.samples[2].cable_rates.resize(2);
  CHECK_THROWS_WITH(trajectory_usage(r), Catch::Contains("samples[2] has 2 joint rates and 2 cable rates"));
  CHECK(trajectory_usage(TrajectoryRecord{}).worst().second == "");
}

TEST_CASE("trajectory_usage: a timed plan uses its binding limit to 1 - margin and none beyond", "[trajectory]") {
  const std::vector<std::pair<std::string, Plan>> plans = {
      {"corner 0.8 (turn in place)", corner_plan(2, 0.8, 10)},
      {"two-pillars", read_plan(std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.plan.json")}};
  for (const auto& [name, plan] : plans) {
    CAPTURE(name);
    const Trajectory tr = time_parameterize(plan);
    const TrajectoryRecord rec = tr.record();
    const TrajectoryUsage use = trajectory_usage(rec);
    const TrajectoryLimits& lim = rec.limits;
    // An independent sweep of the samples for the rates.
    double joint = 0, cable = 0, speed = 0;
    for (const TrajectorySample& x : rec.samples) {
      joint = std::max(joint, x.arm_joint_rates.cwiseAbs().maxCoeff() / *lim.joint_rate);
      cable = std::max(cable, x.cable_rates.cwiseAbs().maxCoeff() / *lim.cable_rate);
      speed = std::max(speed, std::abs(x.s_dot) / *lim.tip_speed);
    }
    CHECK(use.joint_rate->ratio == joint);
    CHECK(use.cable_rate->ratio == cable);
    CHECK(use.tip_speed->ratio == speed);
    const auto [peak, worst] = use.worst();
    CAPTURE(worst, peak.ratio, peak.t);
    CHECK(peak.ratio <= 1.0 + 1e-9);
    CHECK(peak.ratio >= 1.0 - 2e-4);  // time-optimal: some limit is tight (at 1 - margin)
  }
}

TEST_CASE("time_parameterize: joint rates keep their limit before a near-singular passage (a reviewer's planner plans)", "[trajectory]") {
  // Two plans of the planner on random scenes (planar and 3-D, default limits and margin): a link
  // almost square to the segment behind it makes a joint's f' bend too sharply for the Hermite
  // check between grid points, and the joint rate peaked 3.2 % (planar, t = 67.915 s) and 0.66 %
  // (3-D, t = 27.926 s) over its limit. Checked on the record (trajectory_usage) and densely
  // (20 samples per period) around the old peaks.
  // The riding-end-peak plans (session 10): 3-D, an L / 256 interval before a passage where every
  // backbone point passes a node at once, its start on the joint-rate cap and the rate still
  // rising into it; the peak (3.2e-4 and 2.3e-4 over, at 1/16 of the interval) lay between the
  // start and the first checked point; planar (cavity-342 seed 0 of a fresh planner sweep), the
  // same 2.0e-5 over at t = 30.652 s.
  const std::pair<const char*, double> cases[] = {{"near-singular-passage.plan.json", 67.9152},
                                                  {"near-singular-passage3.plan.json", 27.9258},
                                                  {"riding-end-peak3.plan.json", 28.4275},
                                                  {"riding-end-peak3b.plan.json", 54.7644},
                                                  {"riding-end-peak.plan.json", 30.6520}};
  for (const auto& [file, t_old] : cases) {
    CAPTURE(file);
    const AnyPlan plan = read_any_plan(std::string(HRMPLAN_TEST_DATA_DIR) + "/regressions/" + file);
    const Trajectory tr = std::visit([](const auto& p) { return time_parameterize(p); }, plan);
    const auto [peak, name] = trajectory_usage(tr.record()).worst();
    CAPTURE(name, peak.ratio, peak.t);
    CHECK(peak.ratio <= 1.0 + 1e-9);
    const double limit = *tr.limits().joint_rate, dt = tr.limits().control_period / 20;
    double dense = 0;
    TrajectorySample s;
    for (double t = std::max(0.0, t_old - 1.0); t <= std::min(tr.duration(), t_old + 1.0); t += dt) {
      tr.sample(t, s);
      dense = std::max(dense, s.arm_joint_rates.cwiseAbs().maxCoeff() / limit);
    }
    CHECK(dense <= 1.0 + 1e-9);
    CHECK(dense >= 0.99);  // the joint rate binds there (the window is not empty of the peak)
  }
}

TEST_CASE("time_parameterize: the same plan in millimetres and in metres gives one motion (the cable model scales with the link)", "[trajectory]") {
  // A reviewer's finding: the cables kept the paper's 20 mm geometry in a plan in metres, so its
  // cable lengths came out 1000x too long and the cable rates capped the timing 150-400x slower.
  const Hrmd arm_mm(plan_arm_parameters(corner_plan(0, 0, 0).robot, "mm"));
  const CableKinematics<double> cables_mm(arm_mm.cables(), arm_mm.universal_joints());
  for (double turn : {0.4, -1.1}) {
    CAPTURE(turn);
    const Plan mm = corner_plan(2, turn, 10);
    Plan m = corner_plan(2, turn, 10, 8, 128.5e-3);
    m.units = "m";
    const Trajectory a = time_parameterize(mm, TrajectoryLimits::defaults("mm"));
    const Trajectory b = time_parameterize(m, TrajectoryLimits::defaults("m"));
    // Equal within the optimality tolerance (the refinement's decisions round differently).
    CHECK(b.duration() == Approx(a.duration()).epsilon(2e-4));
    const TrajectoryRecord rb = b.record();
    const TrajectoryUsage ua = trajectory_usage(a.record()), ub = trajectory_usage(rb);
    CHECK(ub.cable_rate->ratio == Approx(ua.cable_rate->ratio).margin(1e-3));
    double worst = 0;
    for (const TrajectorySample& s : rb.samples) {
      REQUIRE(s.cable_lengths.size() == 24);
      worst = std::max(worst, max_abs(s.cable_lengths - 1e-3 * cables_mm.lengths(s.arm_joints)));
    }
    CHECK(worst <= 1e-15);  // lengths up to 0.32 m
  }
  // The model's cables at rest are 2h per crossed joint: 40 mm (0.04 m) per joint for the paper's arm.
  const Hrmd arm(plan_arm_parameters(corner_plan(0, 0, 0, 8, 128.5e-3).robot, "m"));
  const CableKinematics<double> cables(arm.cables(), arm.universal_joints());
  const Eigen::VectorXd rest = cables.lengths(Eigen::VectorXd::Zero(16));
  CHECK(rest[0] == Approx(0.040).epsilon(1e-12));   // cable 0 ends at joint 0
  CHECK(rest[23] == Approx(0.320).epsilon(1e-12));  // cable 23 crosses all 8 joints
}

TEST_CASE("time_parameterize: a jump window narrower than the seed tolerance keeps its passage in place (3-D planner plan)", "[trajectory]") {
  // casing3-461 seed 1: at s = 899.5 all nine backbone points pass nodes at once, next to a corner
  // of 89.5 degrees (node 11): joint 4's f' jumps from -350 rad/mm to 0 and the base's by 35000, so
  // the jump rule caps s_dot at 2.9e-6 mm/s there and the window around the cluster is 4 T x that
  // = 1.1e-8 mm wide, below the seeds' merge tolerance (1e-9 L = 1.3e-7 mm). The window's lower
  // edge took the passage's place, the jump fell inside a piece (no grid point at 899.5) and
  // the joint rate changed by 1.2258 x acceleration x period between two samples (t = 39.471 s).
  const Plan3 plan = std::get<Plan3>(read_any_plan(std::string(HRMPLAN_TEST_DATA_DIR) + "/regressions/near-singular-cluster3.plan.json"));
  const Trajectory tr = time_parameterize(plan);
  // An independent look at the motion: the passage at s = 899.5 (every point at a node).
  const FollowTheLeader3d m(plan.path, plan.robot.links, plan.robot.link_length);
  const Eigen::VectorXd arcs = m.backbone_arcs(m.start_arc() + 899.5);
  int at_nodes = 0;
  for (Eigen::Index k = 0; k < arcs.size(); ++k)
    for (int i = 0; i < m.nodes(); ++i) at_nodes += std::abs(arcs[k] - m.node_arc(i)) < 1e-6;
  REQUIRE(at_nodes == plan.robot.links + 1);
  // The timing has a grid point there (a piece starts at the passage) and s_dot keeps the jump
  // rule there: the base speed's jump (its f' jump times s_dot) within half of acceleration x period.
  const auto& ps = tr.pieces();
  const auto at = std::find_if(ps.begin(), ps.end(), [](const detail::TrajectoryPiece& p) { return std::abs(p.s0 - 899.5) < 1e-9; });
  REQUIRE(at != ps.end());
  detail::MotionWork wl, wr;
  detail::motion_derivatives(m, 899.5, -1, -1, wl);
  detail::motion_derivatives(m, 899.5, +1, -1, wr);
  const double lam_jump = std::abs(wl.lambda[0] - wr.lambda[0]);
  CAPTURE(lam_jump, at->sd0);
  CHECK(lam_jump > 1e4);  // (the base's f' jumps by 35000 there: near-singular)
  const TrajectoryLimits& lim = tr.limits();
  CHECK(at->sd0 * lam_jump <= 0.5 * *lim.base_acceleration * lim.control_period * (1 + 1e-9));
  // The spec's rule on the record: no joint rate changes by more than acceleration x period.
  const TrajectoryUsage use = trajectory_usage(tr.record());
  CAPTURE(use.joint_acceleration->ratio, use.joint_acceleration->t);
  CHECK(use.joint_acceleration->ratio <= 1.0 + 1e-9);
  const auto [peak, name] = use.worst();
  CAPTURE(name, peak.ratio, peak.t);
  CHECK(peak.ratio <= 1.0 + 1e-9);
  // and densely around the old break (20 samples per period: the rate's change over any period)
  const double T = lim.control_period, dt = T / 20;
  TrajectorySample s;
  std::vector<Eigen::VectorXd> rates;
  double worst = 0;
  const double t_break = at->t0;
  for (double t = std::max(0.0, t_break - 0.05); t <= std::min(tr.duration(), t_break + 0.05); t += dt) {
    tr.sample(t, s);
    rates.push_back(s.arm_joint_rates);
    if (rates.size() > 20) worst = std::max(worst, (rates.back() - rates[rates.size() - 21]).cwiseAbs().maxCoeff());
  }
  CHECK(worst / (*lim.joint_acceleration * T) <= 1.0 + 1e-9);
}
