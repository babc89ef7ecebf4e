// The 3-D DSE planner (planning/dse_planner3.hpp): local planning (prediction + update, given the
// reference) with and without the final verification, on the 3-D strut gate of the examples
// (its plan's tip path as the reference) and on the bundled 3-D scenes once they have a
// reference. The scene's CollisionWorld3 (meshes read, BVHs built) is prepared once, outside
// the timing, as a controller would keep it.
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner3.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

const std::string kData = HRMPLAN_TEST_DATA_DIR;

void BM_local3_strut_gate(benchmark::State& state) {
  const hrmplan::Scene3 scene = std::get<hrmplan::Scene3>(hrmplan::read_any_scene(kData + "/strut-gate.scene.json"));
  const hrmplan::Plan3 plan = hrmplan::read_plan3(kData + "/strut-gate.plan.json");
  const hrmplan::Points3 ref = plan.path.bottomRows(plan.path.rows() - plan.robot.links);
  const hrmplan::CollisionWorld3 world(scene);
  hrmplan::PlannerOptions o;
  o.verify = state.range(0) != 0;
  long long iterations = 0;
  for (auto _ : state) {
    const hrmplan::PlannerResult3 r = hrmplan::plan_local(scene, world, ref, o);
    if (!r) state.SkipWithError(r.message.c_str());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.path.data());
  }
  state.counters["candidates"] = double(iterations);
}
BENCHMARK(BM_local3_strut_gate)->ArgName("verify")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
