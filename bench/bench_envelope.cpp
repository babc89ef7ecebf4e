// Envelope sampling throughput, one corner against 40 circles, and an 8-link chain in a cluttered
// cavity. Results and the machine are recorded in bench/RESULTS.md ("Envelopes").
#include <benchmark/benchmark.h>

#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/envelope/envelope_batch.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

template <class S>
struct SampleData {
  hrmplan::CornerEnvelope<S> corner{S(1.3), S(128.5), S(25)};
  std::vector<S> t, x, y;
  explicit SampleData(int n) : t(size_t(n)), x(size_t(n)), y(size_t(n)) {
    for (int i = 0; i < n; ++i) t[size_t(i)] = S(i) / S(std::max(1, n - 1));
  }
};

template <class S>
__attribute__((noinline)) void scalar_loop(const SampleData<S>& d, S* x, S* y, int n, bool inner) {
  for (int i = 0; i < n; ++i) {
    const auto p = inner ? d.corner.e2(d.t[size_t(i)]) : d.corner.e1(d.t[size_t(i)]);
    x[i] = p.x();
    y[i] = p.y();
  }
}

template <class S>
void BM_EnvelopeScalar(benchmark::State& st) {
  const int n = int(st.range(0));
  SampleData<S> d(n);
  for (auto _ : st) {
    scalar_loop(d, d.x.data(), d.y.data(), n, st.range(1) != 0);
    benchmark::DoNotOptimize(d.x.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n);
}

template <class S>
void BM_EnvelopeBatch(benchmark::State& st) {
  const int n = int(st.range(0));
  SampleData<S> d(n);
  for (auto _ : st) {
    if (st.range(1) != 0)
      hrmplan::sample_e2(d.corner, d.t.data(), n, d.x.data(), d.y.data());
    else
      hrmplan::sample_e1(d.corner, d.t.data(), n, d.x.data(), d.y.data());
    benchmark::DoNotOptimize(d.x.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n);
}

// The header's portable Eigen-block path (what sample_e1/e2<double> ran before the compiled,
// run-time dispatched kernels of src/envelope/envelope_kernels.cpp; float still uses it).
template <class S>
void BM_EnvelopeBlocks(benchmark::State& st) {
  const int n = int(st.range(0));
  SampleData<S> d(n);
  const auto& k = d.corner.constants();
  using A = Eigen::Array<S, hrmplan::detail::kEnvelopeBlock<S>, 1>;
  const bool inner = st.range(1) != 0;
  for (auto _ : st) {
    S* x = d.x.data();
    S* y = d.y.data();
    hrmplan::detail::run_blocks<S>(
        d.t.data(), n,
        [&k, inner](const A& tt, A& xx, A& yy) {
          if (inner)
            hrmplan::detail::e2_kernel<S>(tt, k, xx, yy);
          else
            hrmplan::detail::e1_kernel<S>(tt, k, xx, yy);
        },
        [x, y](Eigen::Index i, Eigen::Index r, const A& xx, const A& yy) { hrmplan::detail::store_soa(x, y, i, r, xx, yy); });
    benchmark::DoNotOptimize(d.x.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n);
}

// sample_e1/e2<double> with each compiled kernel forced (range(2): 0 baseline, 1 avx2, 2 avx512).
void BM_EnvelopeIsa(benchmark::State& st) {
  const int n = int(st.range(0));
  SampleData<double> d(n);
  const char* names[] = {"baseline", "avx2", "avx512"};
  const std::string saved = hrmplan::detail::envelope_isa();
  if (!hrmplan::detail::set_envelope_isa(names[st.range(2)])) {
    st.SkipWithError("ISA not available on this CPU/compiler");
    return;
  }
  for (auto _ : st) {
    if (st.range(1) != 0)
      hrmplan::sample_e2(d.corner, d.t.data(), n, d.x.data(), d.y.data());
    else
      hrmplan::sample_e1(d.corner, d.t.data(), n, d.x.data(), d.y.data());
    benchmark::DoNotOptimize(d.x.data());
    benchmark::ClobberMemory();
  }
  hrmplan::detail::set_envelope_isa(saved);
  st.SetItemsProcessed(st.iterations() * n);
  st.SetLabel(names[st.range(2)]);
}
BENCHMARK(BM_EnvelopeIsa)->ArgsProduct({{256, 65536}, {0, 1}, {0, 1, 2}})->ArgNames({"N", "E2", "isa"});

void sizes(benchmark::internal::Benchmark* b) {
  for (int inner : {0, 1})
    for (int n : {16, 256, 4096, 65536, 100000}) b->Args({n, inner});
  b->ArgNames({"N", "E2"});
}

BENCHMARK_TEMPLATE(BM_EnvelopeScalar, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_EnvelopeBlocks, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_EnvelopeBatch, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_EnvelopeScalar, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_EnvelopeBatch, float)->Apply(sizes);

// A whole node chain of corners at once (32 corners x N samples), world frame.
void BM_ChainSample(benchmark::State& st) {
  const auto nodes = hrmplan::arc_node_chain<double>(Eigen::Vector2d(0, 0), 1250.0, 0.0, 3.0, 128.5);
  const hrmplan::CornerChain<double> chain(nodes, 128.5, 25.0);
  const int n = int(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(chain.sample(n, true).data());
  st.SetItemsProcessed(st.iterations() * n * chain.size());
}
BENCHMARK(BM_ChainSample)->Arg(64)->Arg(1024);

// One 90 degree corner (paper frame, tolerance 1e-4 L) against 40 circles of radius 10-60 mm
// scattered over a 600 x 600 mm square around it.
struct CornerScene {
  hrmplan::CornerEnvelope<double> corner{kPi / 2, 128.5, 25.0};
  hrmplan::SweepRegion<double> region = hrmplan::corner_sweep(corner, 1e-4 * 128.5);
  std::vector<hrmplan::PreparedShape<double>> circles;
  CornerScene() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> xy(-400, 200), rr(10, 60);
    for (int i = 0; i < 40; ++i)
      circles.push_back(hrmplan::PreparedShape<double>::circle(Eigen::Vector2d(xy(rng), xy(rng) + 200), rr(rng)));
  }
};

void BM_CornerNearestOf40(benchmark::State& st) {
  static const CornerScene s;
  hrmplan::ClearanceOptions<double> opt;
  opt.use_bounds = st.range(0) != 0;
  for (auto _ : st) benchmark::DoNotOptimize(hrmplan::nearest_shape(s.region, s.circles, opt).distance);
  st.SetItemsProcessed(st.iterations() * 40);
  st.counters["chord_edges"] = double(s.region.pieces()[0].edges);
}
BENCHMARK(BM_CornerNearestOf40)->Arg(1)->Arg(0)->ArgName("bounds");

void BM_CornerAll40(benchmark::State& st) {
  static const CornerScene s;
  hrmplan::ClearanceOptions<double> opt;
  opt.use_bounds = st.range(0) != 0;
  for (auto _ : st)
    for (const auto& c : s.circles) benchmark::DoNotOptimize(hrmplan::shape_clearance(s.region, c, opt).distance);
  st.SetItemsProcessed(st.iterations() * 40);
}
BENCHMARK(BM_CornerAll40)->Arg(1)->Arg(0)->ArgName("bounds");

// The cavity: two arc walls 500 mm apart (radii 1000 and 1500 about the origin), ~30 circles of
// radius 60 between them (kept off the chain's path), and an 8-link robot that has driven in
// along the mid-radius arc (chord nodes one link apart after a straight start).
struct Cavity {
  hrmplan::Scene scene;
  hrmplan::Points2 path;
  hrmplan::PlanarRobot robot;
  Cavity() {
    scene.walls.push_back(hrmplan::Arc{Eigen::Vector2d(0, 0), 1000.0, -0.3, 2.0});
    scene.walls.push_back(hrmplan::Arc{Eigen::Vector2d(0, 0), 1500.0, -0.3, 2.0});
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ang(-0.2, 1.9), rad(1065, 1435);
    while (scene.obstacles.size() < 30) {
      const double a = ang(rng), r = rad(rng);
      if (std::abs(r - 1250) < 60 + 25 + 40) continue;
      scene.obstacles.push_back(hrmplan::Circle{Eigen::Vector2d(r * std::cos(a), r * std::sin(a)), 60.0});
    }
    const auto arcn = hrmplan::arc_node_chain<double>(Eigen::Vector2d(0, 0), 1250.0, 0.0, 1.6, 128.5);
    // Straight start: 8 links ending at the arc's first node, heading along its tangent.
    const Eigen::Vector2d p0 = arcn.row(0).transpose(), dir = (arcn.row(1) - arcn.row(0)).transpose().normalized();
    path.resize(8 + arcn.rows(), 2);
    for (int i = 0; i < 8; ++i) path.row(i) = (p0 - (8 - i) * 128.5 * dir).transpose();
    for (Eigen::Index i = 0; i < arcn.rows(); ++i) path.row(8 + i) = arcn.row(i);
  }
};

void BM_ChainSweepBuild(benchmark::State& st) {
  static const Cavity c;
  const hrmplan::FollowTheLeaderd m(c.path, 8, 128.5, hrmplan::NodeSpacing::any);
  for (auto _ : st) {
    const hrmplan::LinkSweep s(m, 25.0, 1e-4 * 128.5);
    benchmark::DoNotOptimize(s.region().pieces().size());
  }
  st.counters["nodes"] = double(c.path.rows());
}
BENCHMARK(BM_ChainSweepBuild);

void BM_ChainVsCavity(benchmark::State& st) {
  static const Cavity c;
  static const hrmplan::PreparedScene ps(c.scene);
  const hrmplan::FollowTheLeaderd m(c.path, 8, 128.5, hrmplan::NodeSpacing::any);
  // The last 8 links' worth of motion (the tip's newest segment range), as a planner step checks.
  const double to = m.end_arc(), from = std::max(m.start_arc(), to - 128.5);
  const hrmplan::LinkSweep s(m, 25.0, 1e-4 * 128.5, from, to);
  hrmplan::ClearanceOptions<double> opt;
  opt.use_bounds = st.range(0) != 0;
  for (auto _ : st) benchmark::DoNotOptimize(hrmplan::scene_clearance(s.region(), ps, opt).distance);
  st.counters["pieces"] = double(s.region().pieces().size());
  st.counters["clearance_mm"] = hrmplan::scene_clearance(s.region(), ps, opt).distance;
}
BENCHMARK(BM_ChainVsCavity)->Arg(1)->Arg(0)->ArgName("bounds");

void BM_ChainCheckWhole(benchmark::State& st) {
  static const Cavity c;
  static const hrmplan::PreparedScene ps(c.scene);
  for (auto _ : st) benchmark::DoNotOptimize(hrmplan::chain_clearance(c.path, c.robot, ps, 1e-4 * 128.5).distance);
  st.counters["nodes"] = double(c.path.rows());
  st.counters["clearance_mm"] = hrmplan::chain_clearance(c.path, c.robot, ps, 1e-4 * 128.5).distance;
}
BENCHMARK(BM_ChainCheckWhole);

}  // namespace

BENCHMARK_MAIN();
