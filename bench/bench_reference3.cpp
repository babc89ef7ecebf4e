// 3-D reference path timings (planning/reference_path3.hpp) on the strut-gate example (open
// casing meshes + 26 cylinder struts, target 600 above the base plane) and on the planar cavity
// extruded in height (the answer stays on the plane): the grid alone and grid + PS-ABC ("auto"),
// the obstacles prepared once outside the timing (as the planner's caller does).
// Run: build/cpp/bench/bench_reference3 --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/reference_path3.hpp"

#include <string>

namespace {

// Args: method (0 grid, 1 auto), PS-ABC iterations.
void BM_reference3_strut_gate(benchmark::State& state) {
  const hrmplan::Scene3 s = hrmplan::read_scene3(std::string(HRMPLAN_TEST_DATA_DIR) + "/strut-gate.scene.json");
  const hrmplan::CollisionWorld3 world(s);
  hrmplan::ReferenceOptions o;
  o.method = state.range(0) == 0 ? hrmplan::ReferenceMethod::grid : hrmplan::ReferenceMethod::automatic;
  o.max_iterations = int(state.range(1));
  o.seed = 1;
  hrmplan::ReferenceResult3 r;
  for (auto _ : state) {
    r = hrmplan::plan_reference_path(s, world, o);
    benchmark::DoNotOptimize(r.waypoints.data());
  }
  if (!r.found) state.SkipWithError(r.message.c_str());
  state.SetLabel(state.range(0) == 0 ? "grid" : "auto");
  state.counters["cost"] = r.cost;
  state.counters["grid_cost"] = r.grid_cost;
  state.counters["min_clear"] = r.min_clearance;
  state.counters["cells"] = r.grid_cells;
  state.counters["cell_evals"] = r.grid_evaluations;
  state.counters["evals"] = r.evaluations;
  state.counters["off_plane"] = r.length - r.floor_arc;
}
BENCHMARK(BM_reference3_strut_gate)
    ->ArgNames({"auto", "iters"})
    ->Args({0, 0})
    ->Args({1, 20})
    ->Args({1, 60})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
