// Reading files (issue 11: CAD-sized scenes): the bundled cavity with one more polygon of n
// vertices (a smooth outline as CAD writes it), text made by format_scene, read by parse_scene.
// BM_ParseOnly is the JSON parse alone (the readers' Document), BM_ReadScene the whole read
// (parse, validation with the simplicity check, Scene), BM_ReadPlan a plan with frames.
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"

#include "../src/io/detail/json_document.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

namespace {

std::string cavity_with_outline(int n) {
  hrmplan::Scene sc = hrmplan::read_scene(std::string(HRMPLAN_SCENES_DIR) + "/cavity.scene.json");
  hrmplan::Polygon p;
  p.points.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n, r = 500.0 + 5.0 * std::sin(40 * t);
    p.points(i, 0) = 3500.0 + r * std::cos(t);
    p.points(i, 1) = 700.0 + r * std::sin(t);
  }
  sc.obstacles.push_back(p);
  return hrmplan::format_scene(sc);
}

void BM_ParseOnly(benchmark::State& state) {
  const std::string text = cavity_with_outline(int(state.range(0)));
  for (auto _ : state) {
    hrmplan::detail::json_io::Document d(text, "s.json");
    benchmark::DoNotOptimize(&d);
  }
  state.counters["MB"] = double(text.size()) / 1e6;
}
BENCHMARK(BM_ParseOnly)->Arg(100)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_ReadScene(benchmark::State& state) {
  const std::string text = cavity_with_outline(int(state.range(0)));
  for (auto _ : state) {
    hrmplan::Scene sc = hrmplan::parse_scene(text, "s.json");
    benchmark::DoNotOptimize(&sc);
  }
  state.counters["MB"] = double(text.size()) / 1e6;
}
BENCHMARK(BM_ReadScene)->Arg(100)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
