// The 3-D tip reference path (planning/reference_path3.hpp): every returned path checked
// independently (tip ball clear by dense samples against brute-force distances, start, end, the
// base-plane rule), the extruded planar cavity, the strut-gate example, a closed corridor,
// targets the base-plane rule makes unreachable, reproducibility.
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/dse_planner3.hpp"
#include "hrmplan/planning/reference_path3.hpp"

#include "support/brute3.hpp"
#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

using namespace hrmplan;
using V3 = Eigen::Vector3d;

namespace {

// A safety stop far above what the iteration limits take (the sanitizer build is ~10x slower
// than Release): no outcome here races the clock.
constexpr double kSafetyStop = 600.0;
hrmplan::ReferenceOptions safe() {
  hrmplan::ReferenceOptions o;
  o.time_limit = kSafetyStop;
  return o;
}

constexpr double kPi = 3.14159265358979323846;

// Brute-force signed distance from p to the obstacles (closed forms of brute3.hpp; meshes by
// every triangle's closest point, unsigned: the test scenes' meshes are open walls).
double brute_distance(const std::vector<Shape3>& shapes, const V3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Shape3& s : shapes) {
    double d = best;
    if (const auto* sp = std::get_if<Sphere>(&s)) d = test3::point_sphere(p, *sp);
    else if (const auto* c = std::get_if<Cylinder>(&s)) d = test3::point_cylinder(p, *c);
    else if (const auto* b = std::get_if<Box>(&s)) d = test3::point_box(p, *b);
    else if (const auto* m = std::get_if<TriangleMesh>(&s)) {
      for (Eigen::Index f = 0; f < m->triangles.rows(); ++f) {
        const V3 a = m->vertices.row(m->triangles(f, 0)).transpose(), bb = m->vertices.row(m->triangles(f, 1)).transpose(),
                 cc = m->vertices.row(m->triangles(f, 2)).transpose();
        d = std::min(d, (test3::closest_on_triangle(p, a, bb, cc) - p).norm());
      }
    }
    best = std::min(best, d);
  }
  return best;
}

// Every property a returned path must have, checked without the planner's own code.
void check_path(const Scene3& scene, const CollisionWorld3& world, const ReferenceResult3& r) {
  REQUIRE(r.found);
  const double L = scene.robot.link_length, z0 = scene.start_backbone(0, 2);
  const Points3& W = r.waypoints;
  REQUIRE(W.rows() >= 2);
  CHECK((W.row(0) - scene.start_backbone.row(scene.robot.links)).norm() == 0.0);
  CHECK((W.row(W.rows() - 1).transpose() - scene.target).norm() <= scene.tolerance);
  // Tip ball clear along the whole path: dense samples (step r_tip / 8) against brute force.
  const double rt = r.tip_radius;
  double len = 0, min_d = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k + 1 < W.rows(); ++k) {
    const V3 a = W.row(k).transpose(), b = W.row(k + 1).transpose();
    const double l = (b - a).norm();
    len += l;
    const int n = std::max(1, int(std::ceil(l / (rt / 8))));
    // The first segment may start closer than r_tip (where the robot already is).
    for (int i = (k == 0 ? 1 : 0); i <= n; ++i) min_d = std::min(min_d, brute_distance(world.obstacles(), V3(a + (double(i) / n) * (b - a))));
  }
  CHECK(min_d >= rt - 1e-9 * L);
  CHECK(r.min_distance <= min_d + 1e-6 * L);  // the reported minimum is no larger than what samples see
  CHECK(r.length == Approx(len).epsilon(1e-12));
  // The base-plane rule: every point before floor_arc on the plane, the rest within the budget.
  double s = 0;
  for (Eigen::Index k = 0; k < W.rows(); ++k) {
    if (k > 0) s += (W.row(k) - W.row(k - 1)).norm();
    if (s <= r.floor_arc * (1 - 1e-12)) CHECK(std::abs(W(k, 2) - z0) <= 1e-6 * L);
  }
  CHECK(len - r.floor_arc <= kOffPlaneReachFraction * scene.robot.links * L + 1e-9 * L);
  CHECK(r.floor_arc == Approx(floor_arc(W, z0, 1e-6 * L)).margin(1e-9 * L));
}

// A vertical band of the arc (open mesh), chords of at most 1 degree.
TriangleMesh arc_band(const Arc& a, double z_lo, double z_hi) {
  double span = a.end - a.start;
  while (span <= 0) span += 2 * kPi;
  const int n = std::max(2, int(std::ceil(span / (kPi / 180))));
  TriangleMesh m;
  m.vertices.resize(2 * (n + 1), 3);
  for (int i = 0; i <= n; ++i) {
    const double t = a.start + span * i / n;
    m.vertices.row(i) << a.center.x() + a.radius * std::cos(t), a.center.y() + a.radius * std::sin(t), z_lo;
    m.vertices.row(n + 1 + i) << a.center.x() + a.radius * std::cos(t), a.center.y() + a.radius * std::sin(t), z_hi;
  }
  m.triangles.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    m.triangles.row(2 * i) << i, i + 1, n + 2 + i;
    m.triangles.row(2 * i + 1) << i, n + 2 + i, n + 1 + i;
  }
  return m;
}

TriangleMesh strip(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double z_lo, double z_hi) {
  TriangleMesh m;
  m.vertices.resize(4, 3);
  m.vertices << p.x(), p.y(), z_lo, q.x(), q.y(), z_lo, q.x(), q.y(), z_hi, p.x(), p.y(), z_hi;
  m.triangles.resize(2, 3);
  m.triangles << 0, 1, 2, 0, 2, 3;
  return m;
}

// The planar cavity extruded over z in [-H, H]: circles as vertical cylinders, arc walls as open
// cylindrical bands, polyline walls as vertical strips; the robot in the plane z = 0.
std::pair<Scene3, std::vector<Shape3>> extruded(const Scene& s2, double H) {
  Scene3 s;
  s.robot = s2.robot;
  s.start_backbone = Points3::Zero(s2.start_backbone.rows(), 3);
  s.start_backbone.leftCols(2) = s2.start_backbone;
  s.target = V3(s2.target.x(), s2.target.y(), 0);
  s.tolerance = s2.tolerance;
  std::vector<Shape3> shapes;
  for (const auto& o : s2.obstacles) {
    const Circle& c = std::get<Circle>(o);
    shapes.push_back(Cylinder{V3(c.center.x(), c.center.y(), 0), V3::UnitZ(), c.radius, 2 * H});
  }
  for (const auto& w : s2.walls) {
    if (const auto* a = std::get_if<Arc>(&w)) {
      shapes.push_back(arc_band(*a, -H, H));
    } else {
      const auto& pl = std::get<Polyline>(w);
      for (Eigen::Index k = 0; k + 1 < pl.points.rows(); ++k)
        shapes.push_back(strip(pl.points.row(k).transpose(), pl.points.row(k + 1).transpose(), -H, H));
    }
  }
  return {s, shapes};
}

Scene3 open_scene(const V3& tip, const V3& target) {
  Scene3 s;
  s.robot = PlanarRobot{8, 128.5, 25.0, 1.5707963267948966};
  s.start_backbone.resize(9, 3);
  for (int k = 0; k <= 8; ++k) s.start_backbone.row(k) = (tip - (8 - k) * 128.5 * V3::UnitX()).transpose();
  s.target = target;
  return s;
}

std::string dir() { return HRMPLAN_TEST_DATA_DIR; }

}  // namespace

TEST_CASE("the extruded planar cavity: a path is found and stays on the base plane", "[reference3]") {
  const auto [scene, shapes] = extruded(test::cavity_scene(), 600.0);
  const CollisionWorld3 world(shapes);
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  o.seed = 3;
  const ReferenceResult3 r = plan_reference_path(scene, world, o);
  INFO(r.message);
  check_path(scene, world, r);
  for (Eigen::Index k = 0; k < r.waypoints.rows(); ++k) CHECK(std::abs(r.waypoints(k, 2)) <= 1e-6 * 128.5);
  CHECK(r.floor_arc == Approx(r.length).epsilon(1e-12));
  // The grid alone also finds it, and PS-ABC never returns a costlier path than the grid's.
  o.method = ReferenceMethod::grid;
  const ReferenceResult3 g = plan_reference_path(scene, world, o);
  check_path(scene, world, g);
  CHECK(r.cost <= g.cost + 1e-9);
}

TEST_CASE("strut-gate: the path leaves the base plane only within the reach of its end", "[reference3]") {
  const Scene3 scene = read_scene3(dir() + "/strut-gate.scene.json");
  const CollisionWorld3 world(scene);
  for (auto method : {ReferenceMethod::grid, ReferenceMethod::automatic}) {
    ReferenceOptions o;
    o.time_limit = kSafetyStop;
    o.method = method;
    o.seed = 1;
    const ReferenceResult3 r = plan_reference_path(scene, world, o);
    INFO(r.message);
    check_path(scene, world, r);
    CHECK(r.floor_arc > 0);                 // it drives on the plane first ...
    CHECK(r.floor_arc < r.length - 100.0);  // ... and climbs to the target (416 above the plane's -181)
  }
}

TEST_CASE("same seed, same path (bitwise) when the iteration limit ends the run", "[reference3]") {
  const Scene3 scene = read_scene3(dir() + "/strut-gate.scene.json");
  const CollisionWorld3 world(scene);
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  o.seed = 7;
  o.max_iterations = 15;
  o.method = ReferenceMethod::psabc;
  const ReferenceResult3 a = plan_reference_path(scene, world, o), b = plan_reference_path(scene, world, o);
  REQUIRE(a.found);
  CHECK(a.iterations == 15);
  CHECK(a.waypoints.rows() == b.waypoints.rows());
  CHECK(a.waypoints == b.waypoints);
  CHECK(a.cost == b.cost);
  CHECK(a.evaluations == b.evaluations);
}

TEST_CASE("a closed corridor: found = false, 'no corridor', without the time limit", "[reference3]") {
  // The target on the plane inside a hollow box of six solid walls.
  Scene3 scene = open_scene(V3(0, 0, 0), V3(600, 0, 0));
  std::vector<Shape3> shapes;
  const V3 c(600, 0, 0);
  for (int k = 0; k < 3; ++k)
    for (int sgn : {-1, 1}) {
      Box b;
      b.size = V3::Constant(320);
      b.size[k] = 20;
      b.center = c;
      b.center[k] += sgn * 150;
      shapes.push_back(b);
    }
  const CollisionWorld3 world(shapes);
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  const ReferenceResult3 r = plan_reference_path(scene, world, o);
  CHECK_FALSE(r.found);
  INFO(r.message);
  CHECK(r.message.rfind("no corridor", 0) == 0);
  CHECK(r.grid_cells > 0);
}

TEST_CASE("targets the base-plane rule makes unreachable", "[reference3]") {
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  SECTION("high above the plane, in free space") {
    const Scene3 scene = open_scene(V3(0, 0, 0), V3(800, 0, 1200));
    const CollisionWorld3 world(std::vector<Shape3>{Sphere{V3(2000, 2000, 0), 10}});
    const ReferenceResult3 r = plan_reference_path(scene, world, o);
    CHECK_FALSE(r.found);
    INFO(r.message);
    CHECK(r.message.rfind("the base-plane rule makes the target unreachable", 0) == 0);
  }
  SECTION("within reach of the plane, but only by a long way round") {
    // The target 500 above the plane in a vertical pipe open only at its top (1400 above the
    // plane): the way in is at least 900 + 900 off the plane, beyond 0.9 x 8 x 128.5 = 925.
    const V3 t(800, 0, 500);
    Scene3 scene = open_scene(V3(0, 0, 0), t);
    std::vector<Shape3> shapes;
    shapes.push_back(arc_band(Arc{Eigen::Vector2d(800, 0), 120.0, 0.0, 2 * kPi}, -100, 1400));
    shapes.push_back(Cylinder{V3(800, 0, 0), V3::UnitZ(), 150.0, 100.0});  // the pipe's bottom plug
    const CollisionWorld3 world(shapes);
    const ReferenceResult3 r = plan_reference_path(scene, world, o);
    CHECK_FALSE(r.found);
    INFO(r.message);
    CHECK(r.message.rfind("the base-plane rule makes the target unreachable: a tip path exists", 0) == 0);
    // The target at 250 in a pipe whose top is at 400: up about 430, over 150, down 180: found.
    shapes[0] = arc_band(Arc{Eigen::Vector2d(800, 0), 120.0, 0.0, 2 * kPi}, -100, 400);
    const CollisionWorld3 world2(shapes);
    scene.target = V3(800, 0, 250);
    const ReferenceResult3 r2 = plan_reference_path(scene, world2, o);
    INFO(r2.message);
    check_path(scene, world2, r2);
  }
}

TEST_CASE("a start backbone that leaves the plane spends reach: the whole reference counts off it", "[reference3]") {
  // Two links on the plane, then the arm rises at 20 degrees: 6 links off the plane already.
  Scene3 scene;
  scene.robot = PlanarRobot{8, 128.5, 25.0, 1.5707963267948966};
  scene.start_backbone.resize(9, 3);
  const V3 up(std::cos(20 * kPi / 180), 0, std::sin(20 * kPi / 180));
  for (int k = 0; k <= 8; ++k)
    scene.start_backbone.row(k) = (k <= 2 ? V3(128.5 * k, 0, 0) : V3(257.0 * V3::UnitX() + 128.5 * (k - 2) * up)).transpose();
  const V3 tip = scene.start_backbone.row(8).transpose();
  const CollisionWorld3 world(std::vector<Shape3>{Sphere{V3(0, 2000, 0), 10}});
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  scene.target = tip + V3(120, 60, 0);  // 0.9 x 8 L - 6 L = 154.2 left
  const ReferenceResult3 r = plan_reference_path(scene, world, o);
  INFO(r.message);
  REQUIRE(r.found);
  CHECK(r.floor_arc == 0.0);
  CHECK(r.length <= 0.9 * 8 * 128.5 - 6 * 128.5 + 1e-9);
  scene.target = tip + V3(300, 0, 0);
  const ReferenceResult3 far = plan_reference_path(scene, world, o);
  CHECK_FALSE(far.found);
  CHECK(far.message.rfind("the base-plane rule", 0) == 0);
}

TEST_CASE("a large tip ball (the expanded baseline's size) is planned clear of everything", "[reference3]") {
  // Struts 300 apart across the way: a ball of radius 89.25 + 2.57 passes between them.
  Scene3 scene = open_scene(V3(0, 0, 0), V3(1200, 0, 0));
  scene.robot.half_width = 89.25;
  std::vector<Shape3> shapes;
  for (double y : {-300.0, 0.0, 300.0}) shapes.push_back(Cylinder{V3(600, y, 0), V3::UnitZ(), 40.0, 400.0});
  const CollisionWorld3 world(shapes);
  const ReferenceResult3 r = plan_reference_path(scene, world, safe());
  INFO(r.message);
  check_path(scene, world, r);
  CHECK(r.tip_radius == Approx(89.25 + 0.02 * 128.5));
  // In a closed room, a plate across it with a window of struts 200 apart: the window admits
  // the default tip ball (27.6) but not the large one (91.8).
  std::vector<Shape3> tight;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto wall = [&](const V3& lo, const V3& hi) { tight.push_back(Box{0.5 * (lo + hi), hi - lo, I}); };
  wall(V3(-1340, -640, -340), V3(-1320, 640, 340));  // the room: x in [-1320, 1520], |y| < 620, |z| < 320
  wall(V3(1520, -640, -340), V3(1540, 640, 340));
  wall(V3(-1340, -640, -340), V3(1540, -620, 340));
  wall(V3(-1340, 620, -340), V3(1540, 640, 340));
  wall(V3(-1340, -640, -340), V3(1540, 640, -320));
  wall(V3(-1340, -640, 320), V3(1540, 640, 340));
  wall(V3(590, -640, 190), V3(610, 640, 340));  // the plate, around a window |y| < 490, |z| < 190
  wall(V3(590, -640, -340), V3(610, 640, -190));
  wall(V3(590, -640, -340), V3(610, -490, 340));
  wall(V3(590, 490, -340), V3(610, 640, 340));
  for (double y : {-400.0, -200.0, 0.0, 200.0, 400.0}) tight.push_back(Cylinder{V3(600, y, 0), V3::UnitZ(), 40.0, 400.0});
  const CollisionWorld3 tight_world(tight);
  Scene3 small = scene;
  small.robot.half_width = 25.0;
  const ReferenceResult3 ok = plan_reference_path(small, tight_world, safe());
  INFO(ok.message);
  check_path(small, tight_world, ok);
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  const ReferenceResult3 t = plan_reference_path(scene, tight_world, o);
  INFO(t.message);
  CHECK_FALSE(t.found);
  CHECK(t.message.rfind("no corridor", 0) == 0);
}

TEST_CASE("pipe3d with a tip ball nearly the pipe's size: found, and within a time limit", "[reference3]") {
  // The expanded baseline's ball (89.25 + 2.57) along the pipe's axis: the shortcut's segment
  // proofs then run at a clearance barely above the cutoff along their whole length, which once
  // took a second of point queries each and, with the clock read every 64th extension only, a
  // 0.5 s limit ended after 9.5 s. Each proof is now bounded by a query count (not the clock).
  Scene3 scene = std::get<Scene3>(read_any_scene(std::string(HRMPLAN_SCENES_DIR) + "/pipe3d.scene.json"));
  scene.robot.half_width = 89.25;
  const CollisionWorld3 world(scene);
  ReferenceOptions o = safe();
  o.method = ReferenceMethod::grid;
  const ReferenceResult3 r = plan_reference_path(scene, world, o);
  INFO(r.message);
  check_path(scene, world, r);
  // The limit (a clock test): 1.1 x limit + 50 ms is the bug line, plus room for a loaded machine.
  for (ReferenceMethod m : {ReferenceMethod::grid, ReferenceMethod::automatic}) {
    o.method = m;
    o.time_limit = 0.5;
    const auto t0 = std::chrono::steady_clock::now();
    const ReferenceResult3 q = plan_reference_path(scene, world, o);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CAPTURE(to_string(m), dt, q.message);
    CHECK(dt < 1.1 * o.time_limit + 0.05 + (test::kSanitized ? 3.0 : 0.3));
  }
}

TEST_CASE("3-D reference: bad input is rejected with named values", "[reference3]") {
  Scene3 scene = open_scene(V3(0, 0, 0), V3(500, 0, 0));
  const CollisionWorld3 world(std::vector<Shape3>{});
  scene.start_backbone(1, 2) = 1.0;  // first segment off the plane (and not L long)
  CHECK_THROWS_AS(plan_reference_path(scene, world, safe()), InvalidArgument);
  scene = open_scene(V3(0, 0, 0), V3(500, 0, 0));
  scene.target.x() = std::nan("");
  CHECK_THROWS_WITH(plan_reference_path(scene, world, safe()), Catch::Contains("target"));
  scene = open_scene(V3(0, 0, 0), V3(500, 0, 0));
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  o.population = 1;
  CHECK_THROWS_WITH(plan_reference_path(scene, world, o), Catch::Contains("options.population"));
  // An empty world: the straight way, on the plane.
  const ReferenceResult3 r = plan_reference_path(scene, world, safe());
  check_path(scene, world, r);
  CHECK(r.floor_arc == Approx(r.length));
}

TEST_CASE("far obstacles leave the 3-D grid and the reference path unchanged", "[reference3]") {
  // As in the plane: the grid spans what lies near the way, so 200 spheres far beside the
  // extruded cavity change neither the cells the grid touches nor the path.
  auto [scene, shapes] = extruded(test::cavity_scene(), 600.0);
  ReferenceOptions o;
  o.time_limit = kSafetyStop;
  o.method = ReferenceMethod::grid;
  const CollisionWorld3 world(shapes);
  const ReferenceResult3 r0 = plan_reference_path(scene, world, o);
  REQUIRE(r0.found);
  std::mt19937_64 rng(5);
  for (int i = 0; i < 200; ++i)
    shapes.push_back(Sphere{V3(test::uniform(rng, 5000, 7000), test::uniform(rng, 5000, 7000), test::uniform(rng, -500, 500)), 30.0});
  const CollisionWorld3 far_world(shapes);
  const ReferenceResult3 r1 = plan_reference_path(scene, far_world, o);
  REQUIRE(r1.found);
  CHECK(r1.waypoints == r0.waypoints);
  CHECK(r1.grid_cells == r0.grid_cells);
  check_path(scene, far_world, r1);
}

namespace {

// The target inside a hollow box of six solid walls (as in "a closed corridor"), the wall facing
// the start replaced by four boxes around a square window of side s centred at (yc, zc): the
// only way in.
std::vector<Shape3> boxed_window(const V3& c, double s, double yc, double zc) {
  std::vector<Shape3> shapes;
  auto add = [&](const V3& centre, const V3& size) {
    Box b;
    b.center = centre;
    b.size = size;
    shapes.push_back(b);
  };
  for (int k = 0; k < 3; ++k)
    for (int sgn : {-1, 1}) {
      if (k == 0 && sgn < 0) continue;  // the window's wall
      V3 size = V3::Constant(320), centre = c;
      size[k] = 20;
      centre[k] += sgn * 150;
      add(centre, size);
    }
  const double x = c.x() - 150, lo = -160, hi = 160;
  const double y0 = c.y() + yc - s / 2, y1 = c.y() + yc + s / 2, z0 = c.z() + zc - s / 2, z1 = c.z() + zc + s / 2;
  add(V3(x, 0.5 * (c.y() + lo + y0), c.z()), V3(20, y0 - (c.y() + lo), 320));  // y below the window
  add(V3(x, 0.5 * (y1 + c.y() + hi), c.z()), V3(20, c.y() + hi - y1, 320));    // y above it
  add(V3(x, 0.5 * (y0 + y1), 0.5 * (c.z() + lo + z0)), V3(20, s, z0 - (c.z() + lo)));  // below, in the window's column
  add(V3(x, 0.5 * (y0 + y1), 0.5 * (z1 + c.z() + hi)), V3(20, s, c.z() + hi - z1));    // above it
  return shapes;
}

}  // namespace

TEST_CASE("coarse to fine: the automatic grid finds every path the fine grid finds", "[reference3]") {
  // Windows a little wider than the tip ball at random places: the coarse cells (2 h) often miss
  // them. Whenever the fine resolution h alone finds a path, so does the automatic one, never
  // much longer; when the automatic one finds none, the fine one finds none, with the same
  // message; a path found passes the independent check.
  const Scene3 scene = open_scene(V3(0, 0, 0), V3(600, 0, 0));
  const double L = scene.robot.link_length;
  std::mt19937_64 rng(2027);
  int same = 0, coarse_kept = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const double s = test::uniform(rng, 56.0, 80.0), yc = test::uniform(rng, -40, 40), zc = test::uniform(rng, -40, 40);
    const std::vector<Shape3> shapes = boxed_window(V3(600, 0, 0), s, yc, zc);
    const CollisionWorld3 world(shapes);
    ReferenceOptions o = safe();
    o.method = ReferenceMethod::grid;
    const ReferenceResult3 a = plan_reference_path(scene, world, o);
    o.grid_resolution = std::max(a.tip_radius, 0.05 * L) / 2;  // the automatic h, without the coarse level
    const ReferenceResult3 e = plan_reference_path(scene, world, o);
    INFO("trial " << trial << " s " << s << " yc " << yc << " zc " << zc << ": " << a.message << " / " << e.message);
    if (e.found) CHECK(a.found);
    if (a.found) check_path(scene, world, a);
    if (!a.found) {
      CHECK_FALSE(e.found);
      CHECK(a.message == e.message);
    }
    if (a.found && e.found) {
      // kCoarseAcceptFactor of the h grid's path before its shortcut (a 26-connected polyline at
      // most ~10 % longer than e's shortcut path here).
      CHECK(a.length <= 1.25 * e.length);
      if (a.waypoints == e.waypoints) ++same;
      else ++coarse_kept;
    }
  }
  // Both branches were exercised.
  CHECK(same > 0);
  CHECK(coarse_kept > 0);
}

namespace {

// A solid plate x in [290, 310], |y|, |z| <= 300, with a square window of side s centred at
// (yc, zc): the straight way through it, or around the plate's edge (about 1.5 times longer).
std::vector<Shape3> gate_plate(double s, double yc, double zc) {
  std::vector<Shape3> shapes;
  auto add = [&](double y0, double y1, double z0, double z1) {
    Box b;
    b.center = V3(300, 0.5 * (y0 + y1), 0.5 * (z0 + z1));
    b.size = V3(20, y1 - y0, z1 - z0);
    shapes.push_back(b);
  };
  const double W = 300, wy0 = yc - s / 2, wy1 = yc + s / 2, wz0 = zc - s / 2, wz1 = zc + s / 2;
  add(-W, wy0, -W, W);
  add(wy1, W, -W, W);
  add(wy0, wy1, -W, wz0);
  add(wy0, wy1, wz1, W);
  return shapes;
}

}  // namespace

TEST_CASE("coarse to fine: a coarse detour around a gate whose window the coarse cells miss is not kept", "[reference3]") {
  // Seeded windows a little wider than the tip ball: where the coarse grid (2 h) misses the
  // window it goes around the plate (~1.5x). The coarse path must then give way to the h grid's
  // (the lower bound of the h grid proves it much shorter); before the bound it was kept.
  const Scene3 scene = open_scene(V3(0, 0, 0), V3(600, 0, 0));
  const double L = scene.robot.link_length;
  std::mt19937_64 rng(4051);
  int missed = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const double s = test::uniform(rng, 57.0, 70.0), yc = test::uniform(rng, -40, 40), zc = test::uniform(rng, -40, 40);
    const CollisionWorld3 world(gate_plate(s, yc, zc));
    ReferenceOptions o = safe();
    o.method = ReferenceMethod::grid;
    const ReferenceResult3 a = plan_reference_path(scene, world, o);
    const double h = std::max(a.tip_radius, 0.05 * L) / 2;
    o.grid_resolution = h;
    const ReferenceResult3 e = plan_reference_path(scene, world, o);
    o.grid_resolution = kCoarseGridFactor * h;  // the coarse level alone (when it finds a path)
    const ReferenceResult3 c = plan_reference_path(scene, world, o);
    INFO("trial " << trial << " s " << s << " yc " << yc << " zc " << zc << ": lengths auto " << a.length << " fine "
                  << e.length << " coarse " << c.length);
    REQUIRE(e.found);
    REQUIRE(a.found);
    check_path(scene, world, a);
    CHECK(a.length == Approx(polyline_length<double, 3>(a.waypoints)).epsilon(1e-12));
    CHECK(a.length <= 1.25 * e.length);
    if (c.found && c.length > 1.3 * e.length) ++missed;
  }
  CHECK(missed > 0);  // the scene exercises the case
}

TEST_CASE("a proof that no corridor exists: narrow windows proven closed, a window the ball fits never", "[reference3]") {
  // A thin robot (half_width 5) with a large tip margin (r_tip = 30), the target in a hollow box
  // whose only way in is a square window of random side s. When the proof says "apart", an
  // explicit fine grid (r / 4, and r / 8) and PS-ABC, run with a proof at half_width only (which
  // cannot close windows of 20 or more), find nothing; a window the ball fits through (s > 2 r)
  // is never declared closed; narrow ones are.
  Scene3 scene = open_scene(V3(0, 0, 0), V3(600, 0, 0));
  scene.robot.half_width = 5.0;
  std::mt19937_64 rng(611);
  int proven = 0, open_checked = 0;
  for (int trial = 0; trial < 14; ++trial) {
    const double s = trial < 2 ? 61.0 + trial : test::uniform(rng, 20.0, 80.0);  // two barely open windows
    const double yc = test::uniform(rng, -40, 40), zc = test::uniform(rng, -40, 40);
    const CollisionWorld3 world(boxed_window(V3(600, 0, 0), s, yc, zc));
    ReferenceOptions o = safe();
    o.tip_margin = 25.0;
    o.method = ReferenceMethod::grid;
    const ReferenceResult3 a = plan_reference_path(scene, world, o);
    const double r = a.tip_radius;
    INFO("trial " << trial << " s " << s << " yc " << yc << " zc " << zc << ": " << a.message);
    REQUIRE(r == 30.0);
    if (s > 2 * r) {
      ++open_checked;
      CHECK(a.no_corridor_radius == 0.0);
    }
    if (a.no_corridor_radius > 0) {
      ++proven;
      CHECK_FALSE(a.found);
      CHECK(a.no_corridor_radius == r);
      CHECK(a.message.rfind("no corridor", 0) == 0);
      CHECK(a.message.find("at any resolution") != std::string::npos);
      CHECK(s < 2 * r);
      ReferenceOptions f = o;
      f.proof_tip_margin = 0.0;
      f.grid_resolution = r / 4;  // the automatic h / 2
      const ReferenceResult3 g = plan_reference_path(scene, world, f);
      INFO(g.message);
      CHECK_FALSE(g.found);
      CHECK(g.no_corridor_radius == 0.0);
      f.grid_resolution = -1;
      f.method = ReferenceMethod::psabc;
      f.max_iterations = 30;
      f.max_evaluations = 0;
      const ReferenceResult3 p = plan_reference_path(scene, world, f);
      CHECK_FALSE(p.found);
    }
  }
  CHECK(proven >= 3);
  CHECK(open_checked >= 2);
}

TEST_CASE("impossible3d: proven without a corridor at the floor margin, and plan_dse fails at once", "[reference3]") {
  const Scene3 scene = read_scene3(std::string(HRMPLAN_SCENES_DIR) + "/impossible3d.scene.json");
  const CollisionWorld3 world(scene);
  const double L = scene.robot.link_length;
  ReferenceOptions o = safe();
  o.proof_tip_margin = 0.01 * L;
  const ReferenceResult3 a = plan_reference_path(scene, world, o);
  INFO(a.message);
  CHECK_FALSE(a.found);
  CHECK(a.no_corridor_radius == scene.robot.half_width + 0.01 * L);
  CHECK(a.message.rfind("no corridor", 0) == 0);
  CHECK(a.message.find("at any resolution") != std::string::npos);
  // Without the proof (plan_dse's retries) the grid levels decide, as before the proof existed.
  o.prove_no_corridor = false;
  const ReferenceResult3 b = plan_reference_path(scene, world, o);
  INFO(b.message);
  CHECK_FALSE(b.found);
  CHECK(b.no_corridor_radius == 0);
  CHECK(b.message.find("at any resolution") == std::string::npos);
  CHECK(b.message.rfind("no corridor", 0) == 0);
  CHECK(b.message.find("a finer grid") != std::string::npos);  // the h / 2 level ran: the proof had stopped it
  PlannerOptions po;
  po.seed = 1;
  po.time_limit = kSafetyStop;
  const PlannerResult3 p = plan_dse(scene, world, po, std::chrono::steady_clock::now());
  INFO(p.message);
  CHECK(p.status == PlanStatus::failed);
  CHECK(p.message.find("at any resolution") != std::string::npos);
  CHECK(p.reference_tip_margin == Approx(0.02 * L));  // no retry: the proof at the floor margin covers them
}

TEST_CASE("the PS-ABC evaluation budget: 336 in space by default, a count, never the clock", "[reference3]") {
  auto [scene, shapes] = extruded(test::cavity_scene(), 600.0);
  const CollisionWorld3 world(shapes);
  ReferenceOptions o = safe();
  o.method = ReferenceMethod::psabc;
  o.seed = 3;
  const ReferenceResult3 d = plan_reference_path(scene, world, o);
  REQUIRE(d.found);
  CHECK(d.iterations == (kPsabcEvaluations3 - o.population) / o.population);
  CHECK(d.evaluations == kPsabcEvaluations3);
  check_path(scene, world, d);
  // The planner's evaluator keeps segment terms between evaluations; a fresh evaluation of the
  // returned path gives its cost bit for bit.
  CHECK(evaluate_reference_path(scene, world, d.waypoints, o).total == d.cost);
  o.max_evaluations = 100;  // the colony (16) and 5 iterations of 16
  const ReferenceResult3 b = plan_reference_path(scene, world, o);
  CHECK(b.iterations == 5);
  CHECK(b.evaluations == 96);
  o.max_evaluations = 0;  // unbounded: max_iterations decides
  o.max_iterations = 24;
  const ReferenceResult3 u = plan_reference_path(scene, world, o), u2 = plan_reference_path(scene, world, o);
  CHECK(u.iterations == 24);
  CHECK(u.evaluations == 16 * 25);
  CHECK(u.waypoints == u2.waypoints);
  // The budget is the same run cut short: the first 20 iterations at max_iterations = 20
  // reproduce the default run bit for bit.
  o.max_evaluations = -1;
  o.max_iterations = 20;
  CHECK(plan_reference_path(scene, world, o).waypoints == d.waypoints);
}
