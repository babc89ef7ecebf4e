// DSE planner timings on the bundled scenes (python/hrmplan/data/scenes): the whole pipeline
// (reference optimiser + Algorithm 1 + final verification) for both methods, and local planning
// alone (prediction + update on a fixed reference, with and without the final verification).
// Run: build/bench/bench/bench_planner --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"

#include <cmath>
#include <string>

namespace {

const char* kScenes[] = {"cavity", "l_corner", "s_bend", "zigzag", "impossible_gap"};

hrmplan::Scene load(int which) {
  return hrmplan::read_scene(std::string(HRMPLAN_SCENES_DIR) + "/" + kScenes[which] + ".scene.json");
}

void counters(benchmark::State& state, const hrmplan::PlannerResult& r) {
  state.counters["reached"] = r ? 1 : 0;
  state.counters["iters"] = double(r.iterations);
  state.counters["backtracks"] = r.backtracks;
  state.counters["nodes"] = double(r.path.rows());
  state.counters["min_clear"] = std::isfinite(r.min_clearance) ? r.min_clearance : -1;
  state.counters["ref_ms"] = r.reference_time_ms;
  state.counters["local_ms"] = r.local_time_ms;
  state.counters["verify_ms"] = r.verify_time_ms;
}

// Args: scene index, method (0 dse, 1 expanded).
void BM_pipeline(benchmark::State& state) {
  const hrmplan::Scene s = load(int(state.range(0)));
  hrmplan::PlannerOptions o;
  o.method = state.range(1) == 0 ? hrmplan::PlannerMethod::dse : hrmplan::PlannerMethod::expanded;
  o.seed = 1;
  o.time_limit = 10.0;  // measure the work, not the limit
  hrmplan::PlannerResult r;
  for (auto _ : state) {
    r = hrmplan::plan_dse(s, o);
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(std::string(kScenes[state.range(0)]) + (state.range(1) == 0 ? " dse" : " expanded"));
  counters(state, r);
}
BENCHMARK(BM_pipeline)
    ->ArgNames({"scene", "expanded"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Local planning alone on the reference the pipeline plans (computed once, outside the timing).
// Args: scene index, verify (0/1).
void BM_local(benchmark::State& state) {
  const hrmplan::Scene s = load(int(state.range(0)));
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.time_limit = 10.0;
  const hrmplan::PlannerResult full = hrmplan::plan_dse(s, o);
  if (full.reference.rows() < 2) {
    state.SkipWithError("no reference");
    return;
  }
  o.verify = state.range(1) != 0;
  hrmplan::PlannerResult r;
  for (auto _ : state) {
    r = hrmplan::plan_local(s, full.reference, o);
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(std::string(kScenes[state.range(0)]) + (o.verify ? " local+verify" : " local"));
  counters(state, r);
}
BENCHMARK(BM_local)->ArgNames({"scene", "verify"})->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMicrosecond);

// BM_local with verification under the post-optimisation before the run moves (issue 15's
// previous defaults: rank_candidates 8, optimize_moves 200, node pairs only): the comparison
// for the run moves' cost. Same reference as BM_local. Arg: scene index.
void BM_local_pairs(benchmark::State& state) {
  const hrmplan::Scene s = load(int(state.range(0)));
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.time_limit = 10.0;
  const hrmplan::PlannerResult full = hrmplan::plan_dse(s, o);
  if (full.reference.rows() < 2) {
    state.SkipWithError("no reference");
    return;
  }
  o.rank_candidates = 8;
  o.optimize_moves = 200;
  o.optimize_run = 0;
  hrmplan::PlannerResult r;
  for (auto _ : state) {
    r = hrmplan::plan_local(s, full.reference, o);
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(std::string(kScenes[state.range(0)]) + " local+verify, pairs only");
  counters(state, r);
}
BENCHMARK(BM_local_pairs)->ArgName("scene")->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
