// The 3-D DSE planner (planning/dse_planner3.hpp): local planning (prediction + update, given the
// reference) with and without the final verification, on the 3-D strut gate of the examples
// (its plan's tip path as the reference) and on the bundled 3-D scenes once they have a
// reference. The scene's CollisionWorld3 (meshes read, BVHs built) is prepared once, outside
// the timing, as a controller would keep it.
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner3.hpp"
#include "hrmplan/planning/reference_path3.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

const std::string kData = HRMPLAN_TEST_DATA_DIR;
const std::string kScenes = HRMPLAN_SCENES_DIR;
const char* const kBundled3[] = {"cavity3d", "pipe3d", "cavity_extruded", "impossible3d"};  // the last only in BM_pipeline3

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

/// A bundled 3-D scene with its prepared world and its reference (planned once, seed 1).
struct Bundled3 {
  std::string name;
  hrmplan::Scene3 scene;
  hrmplan::CollisionWorld3 world;
  hrmplan::ReferenceResult3 ref;
  explicit Bundled3(int which)
      : name(kBundled3[which]), scene(hrmplan::read_scene3(kScenes + "/" + name + ".scene.json")), world(scene) {
    hrmplan::ReferenceOptions ro;
    ro.seed = 1;
    ref = hrmplan::reference_for_scene(scene, world, ro);
  }
};

/// Local planning of a bundled 3-D scene on its reference (planned once, outside the timing).
void BM_local3_bundled(benchmark::State& state) {
  const Bundled3 b(int(state.range(0)));
  const std::string& name = b.name;
  const hrmplan::Scene3& scene = b.scene;
  const hrmplan::CollisionWorld3& world = b.world;
  const hrmplan::ReferenceResult3& ref = b.ref;
  if (!ref) {
    state.SkipWithError(("no reference: " + ref.message).c_str());
    return;
  }
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.verify = state.range(1) != 0;
  long long iterations = 0;
  for (auto _ : state) {
    const hrmplan::PlannerResult3 r = hrmplan::plan_local(scene, world, ref.waypoints, o);
    if (!r) state.SkipWithError(r.message.c_str());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(name);
  state.counters["candidates"] = double(iterations);
}
BENCHMARK(BM_local3_bundled)->ArgNames({"scene", "verify"})->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond);

/// The paper's Algorithm 1 alone on a bundled 3-D scene's reference: the first admissible
/// candidate is taken (rank_candidates = 1) and the chain is not post-optimised
/// (optimize_moves = 0), without the final verification; the default planner adds the ranking by
/// the objective and the post-optimisation (issue 15) on top of this.
void BM_local3_first_fit(benchmark::State& state) {
  const Bundled3 b(int(state.range(0)));
  const std::string& name = b.name;
  const hrmplan::Scene3& scene = b.scene;
  const hrmplan::CollisionWorld3& world = b.world;
  const hrmplan::ReferenceResult3& ref = b.ref;
  if (!ref) {
    state.SkipWithError(("no reference: " + ref.message).c_str());
    return;
  }
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.verify = false;
  o.rank_candidates = 1;
  o.optimize_moves = 0;
  long long iterations = 0;
  for (auto _ : state) {
    const hrmplan::PlannerResult3 r = hrmplan::plan_local(scene, world, ref.waypoints, o);
    if (!r) state.SkipWithError(r.message.c_str());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(name);
  state.counters["candidates"] = double(iterations);
}
BENCHMARK(BM_local3_first_fit)->ArgName("scene")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

/// Prediction + update as the default planner runs them (eq. 15 prediction, Algorithm 1's update
/// with the default ranking of candidates by the objective and the look-ahead), without the
/// post-optimisation pass that the default planner runs on the finished chain and without the
/// final verification: the "local planning (prediction + update)" of the default planner.
void BM_local3_search(benchmark::State& state) {
  const Bundled3 b(int(state.range(0)));
  if (!b.ref) {
    state.SkipWithError(("no reference: " + b.ref.message).c_str());
    return;
  }
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.verify = false;
  o.optimize_moves = 0;
  long long iterations = 0;
  for (auto _ : state) {
    const hrmplan::PlannerResult3 r = hrmplan::plan_local(b.scene, b.world, b.ref.waypoints, o);
    if (!r) state.SkipWithError(r.message.c_str());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(b.name);
  state.counters["candidates"] = double(iterations);
}
BENCHMARK(BM_local3_search)->ArgName("scene")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

/// The whole pipeline (3-D reference + local planning + verification) of a bundled 3-D scene,
/// both methods (the scene's obstacles prepared once); impossible3d must fail (a proof that no
/// corridor exists), within the same target.
void BM_pipeline3(benchmark::State& state) {
  const std::string name = kBundled3[state.range(0)];
  const hrmplan::Scene3 scene = hrmplan::read_scene3(kScenes + "/" + name + ".scene.json");
  const hrmplan::CollisionWorld3 world(scene);
  hrmplan::PlannerOptions o;
  o.seed = 1;
  o.method = state.range(1) ? hrmplan::PlannerMethod::expanded : hrmplan::PlannerMethod::dse;
  std::string status;
  for (auto _ : state) {
    const hrmplan::PlannerResult3 r = hrmplan::plan_dse(scene, world, o, std::chrono::steady_clock::now());
    status = r ? "reached" : "failed";
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(name + " " + hrmplan::to_string(o.method) + " " + status);
}
BENCHMARK(BM_pipeline3)->ArgNames({"scene", "expanded"})->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);

/// The same pipeline from the file, as `hrmplan plan` runs it: reading the scene and its meshes and
/// preparing the obstacles (CollisionWorld3) inside the timing, the envelope method.
void BM_pipeline3_from_file(benchmark::State& state) {
  const std::string name = kBundled3[state.range(0)];
  hrmplan::PlannerOptions o;
  o.seed = 1;
  std::string status;
  for (auto _ : state) {
    const auto started = std::chrono::steady_clock::now();
    const hrmplan::Scene3 scene = hrmplan::read_scene3(kScenes + "/" + name + ".scene.json");
    const hrmplan::CollisionWorld3 world(scene);
    const hrmplan::PlannerResult3 r = hrmplan::plan_dse(scene, world, o, started);
    status = r ? "reached" : "failed";
    benchmark::DoNotOptimize(r.path.data());
  }
  state.SetLabel(name + " dse " + status);
}
BENCHMARK(BM_pipeline3_from_file)->ArgName("scene")->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
