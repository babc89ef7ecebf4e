// Time-optimal trajectories (planning/trajectory.hpp): retiming the bundled plans under the
// default limits (the plans are made once, outside the timing, by the DSE planner with seed 1),
// and Trajectory::sample(t) on a reused sample (what a 1 kHz control loop calls).
// Run: build/bench/bench/bench_trajectory --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"

#include <string>

namespace {

const char* kScenes[] = {"cavity", "l_corner", "s_bend", "zigzag"};

hrmplan::Plan bundled_plan(int which) {
  const hrmplan::Scene s = hrmplan::read_scene(std::string(HRMPLAN_SCENES_DIR) + "/" + kScenes[which] + ".scene.json");
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.time_limit = 10.0;
  return hrmplan::to_plan(hrmplan::plan_dse(s, o));
}

// Args: scene index. Counters: the trajectory's duration (s) and sample count.
void BM_retime(benchmark::State& state) {
  const hrmplan::Plan plan = bundled_plan(int(state.range(0)));
  state.SetLabel(kScenes[state.range(0)]);
  if (!plan.status) {
    state.SkipWithError("the plan failed");
    return;
  }
  double duration = 0;
  std::size_t pieces = 0;
  for (auto _ : state) {
    const hrmplan::Trajectory t = hrmplan::time_parameterize(plan);
    duration = t.duration();
    pieces = t.pieces().size();
    // Not DoNotOptimize(duration): benchmark 1.7's "+m,r" constraint on a double lvalue makes
    // GCC -O3 report garbage (the counter showed the tip travel); a pointer is safe.
    benchmark::DoNotOptimize(&duration);
    benchmark::ClobberMemory();
  }
  state.counters["duration_s"] = duration;
  state.counters["pieces"] = double(pieces);
  state.counters["tip_travel"] = hrmplan::FollowTheLeaderd(plan.path, plan.robot.links, plan.robot.link_length).length();
}
BENCHMARK(BM_retime)->ArgName("scene")->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// sample(t) at times spread over the cavity trajectory (a fixed pseudo-random sequence).
void BM_sample(benchmark::State& state) {
  const hrmplan::Plan plan = bundled_plan(0);
  const hrmplan::Trajectory t = hrmplan::time_parameterize(plan);
  hrmplan::TrajectorySample s;
  t.sample(0.0, s);
  double x = 0.1234;
  for (auto _ : state) {
    x += 0.6180339887498949;
    if (x >= 1) x -= 1;
    t.sample(x * t.duration(), s);
    benchmark::DoNotOptimize(s.cable_rates.data());
  }
}
BENCHMARK(BM_sample)->Unit(benchmark::kNanosecond);

// TrajectoryTable::sample(t) at the same times: what a control loop plays back.
void BM_table_sample(benchmark::State& state) {
  const hrmplan::Plan plan = bundled_plan(0);
  const hrmplan::Trajectory t = hrmplan::time_parameterize(plan);
  const hrmplan::TrajectoryTable table(t);
  hrmplan::TrajectorySample s;
  table.sample(0.0, s);
  double x = 0.1234;
  for (auto _ : state) {
    x += 0.6180339887498949;
    if (x >= 1) x -= 1;
    table.sample(x * t.duration(), s);
    benchmark::DoNotOptimize(s.cable_rates.data());
  }
  state.counters["segments"] = double(table.segments());
  state.counters["max_angle_error"] = table.max_angle_error();
  state.counters["max_length_error"] = table.max_length_error();
}
BENCHMARK(BM_table_sample)->Unit(benchmark::kNanosecond);

// Building the table of the cavity's trajectory.
void BM_table_build(benchmark::State& state) {
  const hrmplan::Plan plan = bundled_plan(0);
  const hrmplan::Trajectory t = hrmplan::time_parameterize(plan);
  for (auto _ : state) {
    const hrmplan::TrajectoryTable table(t);
    benchmark::DoNotOptimize(&table);
  }
}
BENCHMARK(BM_table_build)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
