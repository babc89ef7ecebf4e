// Follow-the-leader motion queries, planar and 3-D (issue 9: "3-D backbone at s (8 links)
// under 300 ns"), and the arm joints along a 3-D motion, on the bundled 3-D example plan
// (tests/data/strut-gate.plan.json: 8 links, 20 nodes, the tip leaving the base plane) and on
// the same chain flattened into its base plane (planar, for comparison).
// Run: build/bench/bench/bench_motion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"

#include <random>
#include <string>
#include <vector>

namespace {

const hrmplan::Plan3& example() {
  static const hrmplan::Plan3 p = hrmplan::read_plan3(std::string(HRMPLAN_TEST_DATA_DIR) + "/strut-gate.plan.json");
  return p;
}

// 1024 tip positions spread over the motion (the same for every benchmark).
std::vector<double> tip_positions(double length) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, length);
  std::vector<double> s(1024);
  for (double& v : s) v = u(rng);
  return s;
}

void BM_backbone3(benchmark::State& st) {
  const hrmplan::Plan3& p = example();
  const hrmplan::FollowTheLeader3d m(p.path, p.robot.links, p.robot.link_length);
  const std::vector<double> s = tip_positions(m.length());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto bb = m.backbone(s[i++ & 1023]);
    benchmark::DoNotOptimize(bb.data());
  }
  st.counters["links"] = m.links();
  st.counters["nodes"] = m.nodes();
}
BENCHMARK(BM_backbone3);

// The same chain in the plane (the 3-D path's x, y with the same spacing: a planar chain of
// the same node count built from its xy turn angles).
void BM_backbone2(benchmark::State& st) {
  const hrmplan::Plan3& p = example();
  const hrmplan::FollowTheLeader3d m3(p.path, p.robot.links, p.robot.link_length);
  hrmplan::FollowTheLeaderd::Points q(p.path.rows(), 2);
  q.row(0) = p.path.row(0).head<2>();
  for (Eigen::Index i = 1; i < p.path.rows(); ++i) {
    const Eigen::Vector2d d = (p.path.row(i) - p.path.row(i - 1)).head<2>().transpose();
    const double len = (p.path.row(i) - p.path.row(i - 1)).norm();
    q.row(i) = q.row(i - 1) + len * d.normalized().transpose();
  }
  const hrmplan::FollowTheLeaderd m(q, p.robot.links, p.robot.link_length, hrmplan::NodeSpacing::any);
  const std::vector<double> s = tip_positions(m.length());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto bb = m.backbone(s[i++ & 1023]);
    benchmark::DoNotOptimize(bb.data());
  }
}
BENCHMARK(BM_backbone2);

void BM_backbone_arcs3(benchmark::State& st) {
  const hrmplan::Plan3& p = example();
  const hrmplan::FollowTheLeader3d m(p.path, p.robot.links, p.robot.link_length);
  const std::vector<double> s = tip_positions(m.length());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto a = m.backbone_arcs(m.start_arc() + s[i++ & 1023]);
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_backbone_arcs3);

void BM_arm_joints3(benchmark::State& st) {
  const hrmplan::Plan3& p = example();
  const hrmplan::FollowTheLeader3d m(p.path, p.robot.links, p.robot.link_length);
  const hrmplan::Hrmd arm(hrmplan::plan_arm_parameters(p.robot));
  // The base stays in the plane until the end of this plan; sample the whole motion.
  const std::vector<double> s = tip_positions(m.length());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto q = hrmplan::arm_joints_at(arm, m, s[i++ & 1023]);
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK(BM_arm_joints3);

void BM_max_arm_joint_whole(benchmark::State& st) {
  const hrmplan::Plan3& p = example();
  const hrmplan::FollowTheLeader3d m(p.path, p.robot.links, p.robot.link_length);
  const hrmplan::Hrmd arm(hrmplan::plan_arm_parameters(p.robot));
  hrmplan::ArmJointPeak pk;
  for (auto _ : st) {
    pk = hrmplan::max_arm_joint(arm, m, 0.0, m.length());
    benchmark::DoNotOptimize(&pk);  // not the double itself (see bench_trajectory.cpp)
    benchmark::ClobberMemory();
  }
  st.counters["peak_rad"] = pk.angle;
}
BENCHMARK(BM_max_arm_joint_whole)->Unit(benchmark::kMicrosecond);

}  // namespace
BENCHMARK_MAIN();
