// The tip reference planner (grid fallback + PS-ABC) on scenes built in code, each result
// re-checked by an independent dense sampling of the path against the obstacles and walls.
#include <catch2/catch.hpp>

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/reference_path.hpp"
#include "support/limits.hpp"
#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

using hrmplan::Points2;
using hrmplan::ReferenceMethod;
using hrmplan::ReferenceOptions;
using hrmplan::ReferenceResult;
using hrmplan::Scene;
using V = Eigen::Vector2d;

namespace {

// Points every `step` along a polyline (both ends included).
std::vector<V> sample_polyline(const Points2& p, double step) {
  std::vector<V> out;
  for (Eigen::Index k = 0; k + 1 < p.rows(); ++k) {
    const V a = p.row(k).transpose(), b = p.row(k + 1).transpose();
    const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
    for (int i = 0; i < n; ++i) out.push_back(a + (double(i) / n) * (b - a));
  }
  out.push_back(p.row(p.rows() - 1).transpose());
  return out;
}

// Crossing-number inside test, written independently of distance2d.hpp.
bool inside_polygon(const V& q, const Points2& poly) {
  bool in = false;
  for (Eigen::Index i = 0, j = poly.rows() - 1; i < poly.rows(); j = i++) {
    const double yi = poly(i, 1), yj = poly(j, 1), xi = poly(i, 0), xj = poly(j, 0);
    if ((yi > q.y()) != (yj > q.y()) && q.x() < xi + (q.y() - yi) * (xj - xi) / (yj - yi)) in = !in;
  }
  return in;
}

// Smallest distance between samples of the path (every 0.5) and of every obstacle boundary and
// wall (every 0.5; circles in closed form). A path sample inside a solid counts as -1. The
// sampled value can only overestimate the true distance, by at most about 0.5.
double sampled_min_distance(const Scene& s, const Points2& path) {
  const std::vector<V> ps = sample_polyline(path, 0.5);
  std::vector<V> boundary;
  double best = INFINITY;
  for (const auto& o : s.obstacles) {
    if (const auto* c = std::get_if<hrmplan::Circle>(&o)) {
      for (const V& p : ps) best = std::min(best, (p - c->center).norm() - c->radius);
    } else {
      const Points2& poly = std::get<hrmplan::Polygon>(o).points;
      Points2 closed(poly.rows() + 1, 2);
      closed << poly, poly.row(0);
      for (const V& q : sample_polyline(closed, 0.5)) boundary.push_back(q);
      for (const V& p : ps)
        if (inside_polygon(p, poly)) best = -1.0;
    }
  }
  for (const auto& w : s.walls) {
    if (const auto* a = std::get_if<hrmplan::Arc>(&w)) {
      const double span = std::fmod(a->end - a->start + 8 * M_PI, 2 * M_PI);
      const int n = int(std::ceil(a->radius * span / 0.5));
      for (int i = 0; i <= n; ++i) {
        const double t = a->start + span * i / n;
        boundary.push_back(a->center + a->radius * V(std::cos(t), std::sin(t)));
      }
    } else {
      for (const V& q : sample_polyline(std::get<hrmplan::Polyline>(w).points, 0.5)) boundary.push_back(q);
    }
  }
  for (const V& p : ps)
    for (const V& q : boundary) best = std::min(best, (p - q).norm());
  return best;
}

// Everything a valid reference must satisfy, checked independently of the planner.
void check_valid(const Scene& s, const ReferenceResult& r, double r_tip) {
  INFO(r.message);
  REQUIRE(r.found);
  REQUIRE(r.waypoints.rows() >= 3);
  const V tip = s.start_backbone.row(s.robot.links).transpose();
  REQUIRE((V(r.waypoints.row(0).transpose()) - tip).norm() == 0.0);
  REQUIRE((V(r.waypoints.row(r.waypoints.rows() - 1).transpose()) - s.target).norm() <= s.tolerance);
  // The first segment leaves along the last link.
  const V u = (tip - V(s.start_backbone.row(s.robot.links - 1).transpose())).normalized();
  const V d = (V(r.waypoints.row(1).transpose()) - tip).normalized();
  REQUIRE(u.dot(d) == Approx(1.0).margin(1e-12));
  // Independent clearance check: the tip disc fits everywhere along the path.
  const double sampled = sampled_min_distance(s, r.waypoints);
  CAPTURE(sampled, r.min_distance, r_tip);
  REQUIRE(sampled >= r_tip - 0.6);
  REQUIRE(sampled >= r.min_distance - 1e-9);  // samples never see closer than the exact minimum
  REQUIRE(sampled <= r.min_distance + 0.6);
  REQUIRE(r.min_clearance == Approx(r.min_distance - s.robot.half_width));
  // Length is the polyline's.
  double len = 0.0;
  for (Eigen::Index k = 0; k + 1 < r.waypoints.rows(); ++k) len += (r.waypoints.row(k + 1) - r.waypoints.row(k)).norm();
  REQUIRE(r.length == Approx(len).epsilon(1e-12));
}

ReferenceOptions options(ReferenceMethod m, std::uint64_t seed = 1) {
  ReferenceOptions o;
  o.method = m;
  o.seed = seed;
  o.time_limit = hrmplan::test::kGenerousSeconds;  // the iteration limit binds: reproducible
  return o;
}

const double kTip = 25.0 + 0.02 * 128.5;

double deg50() { return 50.0 * M_PI / 180.0; }

}  // namespace

TEST_CASE("grid planner finds valid tip paths", "[reference]") {
  for (const auto& [name, scene] : {std::pair<const char*, Scene>{"l_corner", hrmplan::test::l_corner_scene()},
                                    {"cavity", hrmplan::test::cavity_scene()},
                                    {"clutter", hrmplan::test::clutter_scene()}}) {
    CAPTURE(name);
    const ReferenceResult r = hrmplan::plan_reference_path(scene, options(ReferenceMethod::grid));
    check_valid(scene, r, kTip);
    REQUIRE(r.method == "grid");
    REQUIRE(r.iterations == 0);
    REQUIRE(r.cost == Approx(r.grid_cost));
    REQUIRE(r.tip_radius == Approx(kTip));
  }
}

TEST_CASE("PS-ABC paths are valid, reproducible and never costlier than the grid path", "[reference]") {
  for (const auto& [name, scene] : {std::pair<const char*, Scene>{"l_corner", hrmplan::test::l_corner_scene()},
                                    {"cavity", hrmplan::test::cavity_scene()},
                                    {"clutter", hrmplan::test::clutter_scene()}}) {
    CAPTURE(name);
    const ReferenceResult a = hrmplan::plan_reference_path(scene, options(ReferenceMethod::automatic, 7));
    check_valid(scene, a, kTip);
    REQUIRE(a.iterations == options(ReferenceMethod::automatic).max_iterations);
    REQUIRE(a.grid_cost > 0);
    REQUIRE(a.cost <= a.grid_cost);
    // The returned cost is the cost of the returned path.
    REQUIRE(hrmplan::evaluate_reference_path(scene, a.waypoints, options(ReferenceMethod::automatic)).total ==
            Approx(a.cost).epsilon(1e-12));
    const ReferenceResult b = hrmplan::plan_reference_path(scene, options(ReferenceMethod::automatic, 7));
    REQUIRE(b.waypoints == a.waypoints);
    REQUIRE(b.evaluations == a.evaluations);
    const ReferenceResult c = hrmplan::plan_reference_path(scene, options(ReferenceMethod::psabc, 8));
    check_valid(scene, c, kTip);
    REQUIRE(c.cost <= c.grid_cost);
  }
}

TEST_CASE("PS-ABC improves the grid path on the cluttered scenes", "[reference]") {
  for (const auto& [name, scene] : {std::pair<const char*, Scene>{"cavity", hrmplan::test::cavity_scene()},
                                    {"clutter", hrmplan::test::clutter_scene()}}) {
    CAPTURE(name);
    const ReferenceResult r = hrmplan::plan_reference_path(scene, options(ReferenceMethod::automatic, 3));
    CAPTURE(r.cost, r.grid_cost, r.method);
    REQUIRE(r.method == "psabc");
    REQUIRE(r.cost < r.grid_cost);
  }
}

TEST_CASE("a wall across the cavity: found = false, promptly, saying why", "[reference]") {
  const Scene s = hrmplan::test::blocked_cavity_scene();
  for (ReferenceMethod m : {ReferenceMethod::automatic, ReferenceMethod::grid, ReferenceMethod::psabc}) {
    // The outcome, with a budget the run never reaches (no clock in the verdict) ...
    const ReferenceResult g = hrmplan::plan_reference_path(s, options(m));
    CAPTURE(hrmplan::to_string(m), g.message);
    REQUIRE_FALSE(g.found);
    REQUIRE(g.waypoints.rows() == 0);
    REQUIRE_THAT(g.message, Catch::Contains("no corridor wide enough for the tip disc"));
    // ... and the limit: with 0.25 s it returns within it (whichever reason), slack for a loaded machine.
    ReferenceOptions o = options(m);
    o.time_limit = 0.25;
    const auto t0 = std::chrono::steady_clock::now();
    const ReferenceResult r = hrmplan::plan_reference_path(s, o);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CAPTURE(r.message, dt);
    REQUIRE_FALSE(r.found);
    REQUIRE(dt < o.time_limit + 0.2);
    REQUIRE(r.time_ms == Approx(1e3 * dt).margin(50.0));
  }
}

TEST_CASE("a tip disc of radius 0 (no width, no margin) still keeps the path out of the obstacles", "[reference]") {
  // The pruning of segment queries once took a box gap of 0 as a bound of 0: with a tip radius of
  // 0 every primitive was skipped and coarse-grid edges, shortcuts and fillets through circles
  // were "free" (found by fuzz_planner; 69 of 250 such paths entered a circle).
  auto rng = hrmplan::test::make_rng(31);
  int found = 0;
  const int cases = hrmplan::test::kSanitized ? 60 : 300;
  for (int t = 0; t < cases; ++t) {
    Scene s;
    s.robot.links = 2;
    s.robot.link_length = 1.0;
    s.robot.half_width = 0.0;
    s.robot.joint_limit = 1.5;
    s.start_backbone.resize(3, 2);
    s.start_backbone << -5, 0, -4, 0, -3, 0;
    s.target = V(4 + hrmplan::test::uniform(rng, -1, 1), hrmplan::test::uniform(rng, -2, 2));
    s.tolerance = 0.04;
    for (int k = 0; k < 4; ++k)
      s.obstacles.emplace_back(hrmplan::Circle{V(hrmplan::test::uniform(rng, -3, 3), hrmplan::test::uniform(rng, -2.5, 2.5)),
                                               hrmplan::test::uniform(rng, 0.5, 1.0)});
    ReferenceOptions o = options(ReferenceMethod(t % 3));
    o.tip_margin = 0.0;
    o.max_grid_cells = 100 + 50 * (t % 5);  // coarse grids: cells larger than the gaps
    o.max_iterations = t % 4;
    o.population = 4;
    const ReferenceResult r = hrmplan::plan_reference_path(s, o);
    CAPTURE(t, r.message);
    REQUIRE(r.tip_radius == 0.0);
    if (!r.found) {
      REQUIRE_FALSE(r.message.empty());
      continue;
    }
    ++found;
    // Independent: the waypoints' segments against the circles in closed form.
    double d = INFINITY;
    for (Eigen::Index k = 0; k + 1 < r.waypoints.rows(); ++k) {
      const V a = r.waypoints.row(k).transpose(), b = r.waypoints.row(k + 1).transpose();
      for (const auto& o2 : s.obstacles) {
        const auto& c = std::get<hrmplan::Circle>(o2);
        const double u = std::clamp((c.center - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        d = std::min(d, (a + u * (b - a) - c.center).norm() - c.radius);
      }
    }
    REQUIRE(d >= 0.0);
    REQUIRE(r.min_distance == Approx(d).margin(1e-9));
  }
  REQUIRE(found >= cases / 2);  // most of them are found (250 of 300 when this was written)
}

TEST_CASE("not found: the reason comes first, notes after it", "[reference]") {
  // The blocked cavity with its target 25 from the outer wall: the path would end at a free point
  // within the tolerance (a note), but no corridor leads there. plan_dse reads the prefix "no
  // corridor" to retry with a smaller tip margin; the planar planner once put the note first.
  Scene s = hrmplan::test::blocked_cavity_scene();
  const double a = std::atan2(s.target.y(), s.target.x());
  s.target = (1500.0 - 25.0) * V(std::cos(a), std::sin(a));
  for (ReferenceMethod m : {ReferenceMethod::grid, ReferenceMethod::automatic, ReferenceMethod::psabc}) {
    ReferenceOptions o = options(m);
    o.max_iterations = 5;
    const ReferenceResult r = hrmplan::plan_reference_path(s, o);
    CAPTURE(hrmplan::to_string(m), r.message);
    REQUIRE_FALSE(r.found);
    CHECK(r.message.rfind("no corridor wide enough for the tip disc", 0) == 0);
    CHECK(r.message.find("within tolerance") != std::string::npos);
  }
}

TEST_CASE("target inside an obstacle or too close to a wall", "[reference]") {
  Scene s = hrmplan::test::cavity_scene();
  s.target = std::get<hrmplan::Circle>(s.obstacles[7]).center + V(10.0, 0.0);
  ReferenceResult r = hrmplan::plan_reference_path(s, options(ReferenceMethod::automatic));
  REQUIRE_FALSE(r.found);
  REQUIRE(r.message.find("lies inside obstacles[7] (circle)") != std::string::npos);

  // 10 from the outer wall: the tip disc does not fit, nor anywhere within the tolerance of 5.
  s = hrmplan::test::cavity_scene();
  s.target = 1490.0 * V(std::cos(hrmplan::test::deg(10)), std::sin(hrmplan::test::deg(10)));
  r = hrmplan::plan_reference_path(s, options(ReferenceMethod::grid));
  REQUIRE_FALSE(r.found);
  REQUIRE(r.message.find("walls[1] (arc)") != std::string::npos);
  REQUIRE(r.message.find("does not fit") != std::string::npos);

  // 25 from it with a tolerance of 5: the path ends at a free point within the tolerance.
  s.target = (1500.0 - 25.0) * V(std::cos(hrmplan::test::deg(10)), std::sin(hrmplan::test::deg(10)));
  r = hrmplan::plan_reference_path(s, options(ReferenceMethod::grid));
  check_valid(s, r, kTip);
  REQUIRE(r.message.find("within tolerance") != std::string::npos);
}

TEST_CASE("start in collision and a blocked first link are reported", "[reference]") {
  Scene s = hrmplan::test::l_corner_scene();
  s.obstacles.push_back(hrmplan::Circle{V(10.0, 0.0), 5.0});
  ReferenceResult r = hrmplan::plan_reference_path(s, options(ReferenceMethod::grid));
  REQUIRE_FALSE(r.found);
  REQUIRE(r.message.find("start tip") != std::string::npos);
  REQUIRE(r.message.find("obstacles[1]") != std::string::npos);

  s = hrmplan::test::l_corner_scene();
  s.walls.push_back(hrmplan::Polyline{hrmplan::test::points({{29, -100}, {29, 100}})});
  r = hrmplan::plan_reference_path(s, options(ReferenceMethod::grid));
  REQUIRE_FALSE(r.found);
  REQUIRE(r.message.find("cannot move forward") != std::string::npos);
}

TEST_CASE("a scene's own reference is used as given", "[reference]") {
  Scene s = hrmplan::test::l_corner_scene();
  s.reference = hrmplan::test::points({{0, 0}, {1125, 0}, {1125, 900}});
  const ReferenceResult r = hrmplan::reference_for_scene(s);
  REQUIRE(r.found);
  REQUIRE(r.method == "scene");
  REQUIRE(r.waypoints == *s.reference);
  REQUIRE(r.length == Approx(2025.0));
  // The walls are 125 away; the block's corner (1190, -65) is closer to the path's corner.
  REQUIRE(r.min_distance == Approx(std::hypot(1190.0 - 1125.0, 65.0)));
  REQUIRE(r.max_turn_per_link == Approx(M_PI / 2));
  s.reference.reset();
  REQUIRE(hrmplan::reference_for_scene(s, options(ReferenceMethod::grid)).method == "grid");
}

TEST_CASE("the cost's parts", "[reference]") {
  const Scene s = hrmplan::test::l_corner_scene();
  ReferenceOptions o;
  // Straight, far from everything except the corridor walls 125 away (> r_tip + band): pure length.
  auto c = hrmplan::evaluate_reference_path(s, hrmplan::test::points({{0, 0}, {500, 0}}), o);
  REQUIRE(c.feasible);
  REQUIRE(c.total == Approx(500.0));
  REQUIRE(c.min_distance == Approx(125.0));
  // A 60 degree turn within one link: turning term and, above 0.8 * 90 = 72 degrees, excess.
  c = hrmplan::evaluate_reference_path(s, hrmplan::test::points({{0, 0}, {300, 0}, {300 + 50 * std::cos(M_PI / 3), 50 * std::sin(M_PI / 3)}}), o);
  REQUIRE(c.max_turn_per_link == Approx(M_PI / 3));
  REQUIRE(c.turning == Approx(0.05 * 128.5 * (M_PI / 3) * (M_PI / 3)));
  REQUIRE(c.excess == 0.0);
  // Two 50 degree turns 60 apart (within one link) add up to 100 degrees.
  c = hrmplan::evaluate_reference_path(
      s, hrmplan::test::points({{0, 0}, {300, 0}, {300 + 60 * std::cos(deg50()), 60 * std::sin(deg50())}, {300 + 60 * std::cos(deg50()) + 20 * std::cos(2 * deg50()), 60 * std::sin(deg50()) + 20 * std::sin(2 * deg50())}}), o);
  REQUIRE(c.max_turn_per_link == Approx(2 * deg50()));
  const double e = (2 * deg50() - 0.8 * M_PI / 2) / (0.8 * M_PI / 2);
  // Windows start at each vertex: the first holds both turns, the second one only (50 < 72).
  REQUIRE(c.excess == Approx(20.0 * 128.5 * e * e));
  // Through the wall: infeasible, ranked above any feasible cost.
  c = hrmplan::evaluate_reference_path(s, hrmplan::test::points({{0, 0}, {0, 400}}), o);
  REQUIRE_FALSE(c.feasible);
  REQUIRE(c.violation > 0);
  REQUIRE(c.total > 1e9);
  REQUIRE(c.min_distance == 0.0);
}

TEST_CASE("bad scenes and options are rejected with named values", "[reference]") {
  Scene s = hrmplan::test::l_corner_scene();
  s.start_backbone(3, 0) += 1.0;
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(s), Catch::Contains("start.backbone[3]"));
  s = hrmplan::test::l_corner_scene();
  s.start_backbone.conservativeResize(5, 2);
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(s), Catch::Contains("expected links + 1 = 9 points, got 5"));
  s = hrmplan::test::l_corner_scene();
  s.obstacles.push_back(hrmplan::Circle{V(5000, 0), -1.0});
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(s), Catch::Contains("obstacles[1].radius"));
  s = hrmplan::test::l_corner_scene();
  s.target = V(NAN, 0);
  REQUIRE_THROWS_AS(hrmplan::plan_reference_path(s), hrmplan::InvalidArgument);
  s = hrmplan::test::l_corner_scene();
  s.robot.joint_limit = 2.0;
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(s), Catch::Contains("robot.joint_limit"));
  ReferenceOptions o;
  o.population = 1;
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(hrmplan::test::l_corner_scene(), o),
                      Catch::Contains("options.population: expected >= 2, got 1"));
  o = ReferenceOptions{};
  o.time_limit = 0;
  REQUIRE_THROWS_WITH(hrmplan::plan_reference_path(hrmplan::test::l_corner_scene(), o),
                      Catch::Contains("options.time_limit"));
  REQUIRE_THROWS_WITH(hrmplan::reference_method_from_string("astar"), Catch::Contains("\"astar\""));
  REQUIRE(hrmplan::reference_method_from_string("auto") == ReferenceMethod::automatic);
}

TEST_CASE("far obstacles leave the grid region and the reference path unchanged", "[reference]") {
  // The grid spans the start, the target and the obstacles near them (grown repeatedly), not
  // every obstacle of the scene: obstacles that nothing near the way touches, however many,
  // change neither the grid nor the path (before, they stretched the grid, which then took
  // other cells and could give another path).
  const Scene base = hrmplan::test::cavity_scene();
  const ReferenceResult r0 = hrmplan::plan_reference_path(base, options(ReferenceMethod::grid));
  REQUIRE(r0.found);
  Scene far = base;
  std::mt19937_64 rng(11);
  for (int i = 0; i < 300; ++i)
    far.obstacles.push_back(
        hrmplan::Circle{Eigen::Vector2d(hrmplan::test::uniform(rng, 6000, 8000), hrmplan::test::uniform(rng, -3000, -1000)), 20.0});
  const ReferenceResult r1 = hrmplan::plan_reference_path(far, options(ReferenceMethod::grid));
  REQUIRE(r1.found);
  CHECK(r1.waypoints == r0.waypoints);
  CHECK(r1.cost == r0.cost);
  check_valid(far, r1, kTip);
}

TEST_CASE("max_evaluations caps PS-ABC in the plane too; unbounded by default there", "[reference]") {
  const Scene scene = hrmplan::test::cavity_scene();
  ReferenceOptions o = options(ReferenceMethod::automatic, 5);
  const ReferenceResult d = hrmplan::plan_reference_path(scene, o);
  CHECK(d.iterations == o.max_iterations);  // the automatic budget leaves the plane's 60 iterations
  CHECK(d.evaluations == o.population * (o.max_iterations + 1));
  o.max_evaluations = 100;  // the colony (16) and 5 iterations of 16
  const ReferenceResult b = hrmplan::plan_reference_path(scene, o);
  check_valid(scene, b, kTip);
  CHECK(b.iterations == (100 - o.population) / o.population);
  CHECK(b.evaluations <= 100);
  // The same as asking for those iterations.
  o.max_evaluations = -1;
  o.max_iterations = b.iterations;
  CHECK(hrmplan::plan_reference_path(scene, o).waypoints == b.waypoints);
}
