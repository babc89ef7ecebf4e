// 3-D corner swept volumes: FCL corner-vs-cylinder per pair, and one corner against 40 cylinders
// through the broad phase (FCL throughout, and the automatic mix of exact closed forms and FCL).
// Each fixture also reports, as counters, the largest disagreement with the exact planar path
// on the same extruded scene (cylinders normal to the corner plane), in units of L.
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/io/scene_io.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <array>
#include <vector>

using namespace hrmplan;

namespace {

constexpr double kL = 128.5, kDw = 25.0;

CornerVolume3 make_corner(double alpha, QueryMethod m, GjkSolver s = GjkSolver::Libccd, double tol_rel = 1e-4,
                          double gjk_tol = 1e-6) {
  SweptVolumeOptions o;
  o.method = m;
  o.solver = s;
  o.tolerance = tol_rel * kL;
  o.gjk_tolerance = gjk_tol;
  return CornerVolume3({-kL, 0, 0}, {0, 0, 0}, {kL * std::cos(alpha), kL * std::sin(alpha), 0}, kL, kDw, o);
}

// 40 tall cylinders (radius 20..60, axis z or tilted) scattered round the corner, none touching it.
std::vector<Shape3> cylinders(bool tilted, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-700, 700), r(20, 60), t(-0.4, 0.4);
  const CornerVolume3 probe = make_corner(1.2, QueryMethod::Automatic);
  std::vector<Shape3> out;
  while (out.size() < 40) {
    Cylinder c{{u(rng), u(rng), 0}, {0, 0, 1}, r(rng), 600};
    if (tilted) c.axis = Eigen::Vector3d(t(rng), t(rng), 1);
    if (probe.distance(Cylinder{c.center, {0, 0, 1}, c.radius + 5, c.length}).distance > 5) out.push_back(c);
  }
  return out;
}

void BM_PairCornerCylinder(benchmark::State& st) {
  const bool fcl = st.range(0) != 0;
  const auto solver = st.range(1) ? GjkSolver::Independent : GjkSolver::Libccd;
  const CornerVolume3 c = make_corner(1.2, fcl ? QueryMethod::Fcl : QueryMethod::Automatic, solver);
  const CornerVolume3 ex = make_corner(1.2, QueryMethod::Automatic);
  const Cylinder cyl{{-20, 140, 0}, {0, 0, 1}, 40, 600};  // on the inner side, near E1
  double err = std::abs(c.distance(cyl).distance - ex.distance(cyl).distance);
  for (auto _ : st) benchmark::DoNotOptimize(c.distance(cyl));
  st.counters["err_over_L"] = err / kL;
  st.SetLabel(fcl ? (st.range(1) ? "FCL indep" : "FCL libccd") : "exact planar reduction");
}
BENCHMARK(BM_PairCornerCylinder)->Args({0, 0})->Args({1, 0})->Args({1, 1});

// Same pair through a world of one (prepared FCL object; no per-call shape preparation).
void BM_PairPreparedTiltedCylinder(benchmark::State& st) {
  const auto solver = st.range(0) ? GjkSolver::Independent : GjkSolver::Libccd;
  const CornerVolume3 c = make_corner(1.2, QueryMethod::Fcl, solver);
  const CollisionWorld3 w(std::vector<Shape3>{Cylinder{{-20, 140, 0}, {0.2, -0.1, 1}, 40, 600}});
  for (auto _ : st) benchmark::DoNotOptimize(w.nearest_naive(c));
  st.SetLabel(st.range(0) ? "FCL indep" : "FCL libccd");
}
BENCHMARK(BM_PairPreparedTiltedCylinder)->Arg(0)->Arg(1);

// One corner against 40 cylinders normal to its plane: method x solver x cover tolerance.
void BM_Corner40Cylinders(benchmark::State& st) {
  const bool fcl = st.range(0) != 0;
  const auto solver = st.range(1) ? GjkSolver::Independent : GjkSolver::Libccd;
  const double tol_rel = std::pow(10.0, -double(st.range(2)));
  const bool naive = st.range(3) != 0;
  const double gjk = std::pow(10.0, -double(st.range(4)));
  const CollisionWorld3 w(cylinders(false));
  const CornerVolume3 c = make_corner(1.2, fcl ? QueryMethod::Fcl : QueryMethod::Automatic, solver, tol_rel, gjk);
  const CornerVolume3 ex = make_corner(1.2, QueryMethod::Automatic, GjkSolver::Libccd, tol_rel);
  double err = 0;
  for (const auto& d : w.distances(c)) err = std::max(err, std::abs(d.distance - ex.distance(w.obstacles()[size_t(d.index)]).distance));
  for (auto _ : st) benchmark::DoNotOptimize(naive ? w.nearest_naive(c) : w.nearest(c));
  st.counters["max_err_over_L"] = err / kL;
  st.counters["cover_points"] = double(c.cover_points().rows());
  st.SetLabel(std::string(fcl ? (st.range(1) ? "FCL indep" : "FCL libccd") : "automatic") +
              (naive ? ", naive loop" : ", broad phase"));
}
// Args: FCL?, indep?, cover tolerance 1e-k L, naive loop?, GJK tolerance 1e-k.
BENCHMARK(BM_Corner40Cylinders)
    ->Args({0, 0, 4, 0, 6})->Args({0, 0, 4, 1, 6})->Args({0, 0, 6, 0, 6})
    ->Args({1, 0, 4, 0, 6})->Args({1, 0, 4, 0, 9})->Args({1, 0, 4, 0, 12})->Args({1, 0, 4, 1, 9})
    ->Args({1, 1, 4, 0, 6})->Args({1, 1, 4, 0, 9})
    ->Args({1, 0, 3, 0, 9})->Args({1, 0, 6, 0, 9})
    ->Unit(benchmark::kMicrosecond);

// Tilted cylinders (no closed form: FCL in both methods).
void BM_Corner40TiltedCylinders(benchmark::State& st) {
  const auto solver = st.range(0) ? GjkSolver::Independent : GjkSolver::Libccd;
  const CollisionWorld3 w(cylinders(true));
  const CornerVolume3 c = make_corner(1.2, QueryMethod::Automatic, solver);
  for (auto _ : st) benchmark::DoNotOptimize(w.nearest(c));
  st.SetLabel(st.range(0) ? "FCL indep, broad phase" : "FCL libccd, broad phase");
}
BENCHMARK(BM_Corner40TiltedCylinders)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_BuildCorner(benchmark::State& st) {
  const double tol_rel = std::pow(10.0, -double(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(make_corner(1.2, QueryMethod::Automatic, GjkSolver::Libccd, tol_rel));
}
BENCHMARK(BM_BuildCorner)->Arg(3)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);

}  // namespace

// A closed tube (a casing-like annulus wall) of about 10^4 triangles round a corner: radius
// 600 mm, length 1200 mm, n x m quads split in two, caps fanned; the corner sits inside it
// 100-200 mm from the wall.
TriangleMesh tube(int n, int m) {
  TriangleMesh t;
  t.vertices.resize(n * (m + 1) + 2, 3);
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * 3.141592653589793 * i / n;
      t.vertices.row(j * n + i) << 600 * std::cos(a), 600 * std::sin(a), -600 + 1200.0 * j / m;
    }
  const int c0 = n * (m + 1), c1 = c0 + 1;
  t.vertices.row(c0) << 0, 0, -600;
  t.vertices.row(c1) << 0, 0, 600;
  std::vector<std::array<int, 3>> f;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * n + i, b = j * n + (i + 1) % n, c = a + n, d = b + n;
      f.push_back({a, b, d});
      f.push_back({a, d, c});
    }
  for (int i = 0; i < n; ++i) {
    f.push_back({c0, (i + 1) % n, i});
    f.push_back({c1, m * n + i, m * n + (i + 1) % n});
  }
  t.triangles.resize(Eigen::Index(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) t.triangles.row(Eigen::Index(k)) << f[k][0], f[k][1], f[k][2];
  return t;
}

// One corner against a 10^4-triangle closed mesh: FCL's BVH (exact triangle distances) and
// the ray-tree inside test. The corner lies inside the solid tube: a contact answer would be
// a bug, so the distance is reported as a counter (negative: the cover is inside the solid).
void BM_CornerMesh10k(benchmark::State& st) {
  const TriangleMesh t = tube(100, 50);
  const CollisionWorld3 w(std::vector<Shape3>{t});
  const CornerVolume3 c(Eigen::Vector3d(300, -kL, 0), Eigen::Vector3d(300, 0, 0), Eigen::Vector3d(300 + kL * std::sin(1.2), kL * std::cos(1.2), 50),
                        kL, kDw);
  Distance3 r;
  for (auto _ : st) benchmark::DoNotOptimize(r = w.nearest(c));
  st.counters["triangles"] = double(t.triangles.rows());
  st.counters["distance"] = r.distance;
}
BENCHMARK(BM_CornerMesh10k)->Unit(benchmark::kMicrosecond);

// The whole motion of the strut-gate example plan (/work/shared/spec/examples: two casing
// meshes + 26 strut cylinders) against its scene: MotionSweep3 construction and the clearance.
void BM_MotionStrutGate(benchmark::State& st) {
  const std::string dir = "/work/shared/spec/examples/";
  const Scene3 scene = read_scene3(dir + "strut-gate.scene.json");
  const CollisionWorld3 w(scene);
  std::ifstream in(dir + "strut-gate.plan.json");
  const nlohmann::json plan = nlohmann::json::parse(in);
  const auto& path = plan.at("path");
  FollowTheLeader<double, 3>::Points P(Eigen::Index(path.size()), 3);
  for (size_t i = 0; i < path.size(); ++i)
    for (int k = 0; k < 3; ++k) P(Eigen::Index(i), k) = path[i][size_t(k)].get<double>();
  const FollowTheLeader<double, 3> m(P, scene.robot.links, scene.robot.link_length, NodeSpacing::any);
  MotionClearance3 r;
  int pieces = 0;
  for (auto _ : st) {
    const MotionSweep3 s(m, scene.robot.half_width);
    benchmark::DoNotOptimize(r = motion_clearance(s, w));
    pieces = s.piece_count();
  }
  st.counters["nodes"] = double(P.rows());
  st.counters["pieces"] = pieces;
  st.counters["obstacles"] = w.size();
  st.counters["distance"] = r.distance;
}
BENCHMARK(BM_MotionStrutGate)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
