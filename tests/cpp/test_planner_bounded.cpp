// Bounded planning (issue 5, part 4): every planner entry point returns a failed result with the
// reason (time limit, iteration limit, backtrack limit, where it got stuck) on impossible and huge
// scenes, within its time limit plus a loose slack, and never throws for a plan that cannot be
// found. The slack proves boundedness, not speed: CI runs on a loaded machine and under ASan.
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/reference_path.hpp"

#include "support/limits.hpp"
#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <random>
#include <string>

#include <unistd.h>

using namespace hrmplan;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Generous: a bound on the call, not a speed target (ASan is ~10x slower and the machine is shared).
constexpr double kSlack = test::kSanitized ? 4.0 : 1.0;

std::string scene_file(const std::string& name) { return std::string(HRMPLAN_SCENES_DIR) + "/" + name + ".scene.json"; }

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

template <class F>
double seconds_of(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The cavity with the target enclosed by a ring of overlapping circles: no way in.
Scene enclosed_target_scene() {
  Scene s = test::cavity_scene();
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * kPi * k / 16;
    s.obstacles.push_back(Circle{s.target + 110.0 * Eigen::Vector2d(std::cos(a), std::sin(a)), 30.0});
  }
  return s;
}

/// A 1e6 x 1e6 workspace with 3000 random circles and a target at the far corner.
Scene huge_cluttered_scene() {
  Scene s;
  s.robot = PlanarRobot{8, 128.5, 25.0, kPi / 2};
  s.start_backbone = test::straight_backbone({0.0, 0.0}, 0.0, 8, 128.5);
  s.target = Eigen::Vector2d(1e6, 1e6);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> pos(2000.0, 1e6 - 2000.0), rad(20.0, 400.0);
  for (int k = 0; k < 3000; ++k) s.obstacles.push_back(Circle{Eigen::Vector2d(pos(rng), pos(rng)), rad(rng)});
  return s;
}

void check_failed_chain(const Scene& sc, const PlannerResult& r) {
  CHECK_FALSE(r);
  CHECK_FALSE(r.message.empty());
  // The chain as far as it got is still a valid chain (at least the start backbone).
  REQUIRE(r.path.rows() >= sc.robot.links + 1);
  REQUIRE_NOTHROW(FollowTheLeaderd::validate_path(r.path, sc.robot.links, sc.robot.link_length));
}

}  // namespace

TEST_CASE("bounded: impossible scenes fail with a reason within the time limit for every method", "[bounded]") {
  struct Case {
    std::string name;
    Scene scene;
    std::string reason;  // a phrase the message must contain
  };
  std::vector<Case> cases;
  cases.push_back({"impossible_gap", read_scene(scene_file("impossible_gap")), "no reference path"});
  cases.push_back({"enclosed target", enclosed_target_scene(), "no reference path"});
  // The L corner (where both methods find a reference) with a disc across link 4 of the start.
  Scene colliding = test::l_corner_scene();
  colliding.obstacles.push_back(Circle{Eigen::Vector2d(-450.0, 0.0), 40.0});
  cases.push_back({"colliding start", colliding, "start configuration"});
  for (const Case& c : cases) {
    for (PlannerMethod method : {PlannerMethod::dse, PlannerMethod::expanded}) {
      for (ReferenceMethod rm : {ReferenceMethod::automatic, ReferenceMethod::psabc, ReferenceMethod::grid}) {
        CAPTURE(c.name, to_string(method), to_string(rm));
        PlannerOptions o;
        o.method = method;
        o.reference.method = rm;
        // The reason with a budget never reached (outcomes do not depend on the clock) ...
        o.time_limit = test::kGenerousSeconds;
        const PlannerResult g = plan_dse(c.scene, o);
        CAPTURE(g.message);
        check_failed_chain(c.scene, g);
        CHECK(contains(g.message, c.reason));
        // ... and the limit: within 0.5 s whatever the reason.
        o.time_limit = 0.5;
        PlannerResult r;
        const double t = seconds_of([&] { REQUIRE_NOTHROW(r = plan_dse(c.scene, o)); });
        CAPTURE(r.message, t);
        check_failed_chain(c.scene, r);
        CHECK(t < o.time_limit + kSlack);
      }
    }
  }
}

TEST_CASE("bounded: the reference planner alone says why and returns within its limit", "[bounded]") {
  const Scene gap = read_scene(scene_file("impossible_gap"));
  const Scene enclosed = enclosed_target_scene();
  for (const Scene* sc : {&gap, &enclosed}) {
    for (ReferenceMethod rm : {ReferenceMethod::automatic, ReferenceMethod::psabc, ReferenceMethod::grid}) {
      CAPTURE(to_string(rm));
      ReferenceOptions o;
      o.method = rm;
      o.time_limit = test::kGenerousSeconds;
      const ReferenceResult g = plan_reference_path(*sc, o);
      CAPTURE(g.message);
      CHECK_FALSE(g.found);
      CHECK(contains(g.message, "no corridor wide enough"));
      o.time_limit = 0.2;
      ReferenceResult r;
      const double t = seconds_of([&] { REQUIRE_NOTHROW(r = plan_reference_path(*sc, o)); });
      CAPTURE(r.message, t);
      CHECK_FALSE(r.found);
      CHECK(t < o.time_limit + kSlack);
    }
  }
}

TEST_CASE("bounded: a huge cluttered workspace with a tiny grid cell stops at 0.05 s", "[bounded]") {
  const Scene sc = huge_cluttered_scene();
  for (PlannerMethod method : {PlannerMethod::dse, PlannerMethod::expanded}) {
    for (ReferenceMethod rm : {ReferenceMethod::automatic, ReferenceMethod::psabc, ReferenceMethod::grid}) {
      CAPTURE(to_string(method), to_string(rm));
      PlannerOptions o;
      o.method = method;
      o.time_limit = 0.05;
      o.reference.method = rm;
      o.reference.grid_resolution = 0.01;  // 1e16 cells asked for: the grid is coarsened to the cell budget
      o.reference.max_iterations = 1000000;
      o.max_iterations = 100000000;
      PlannerResult r;
      const double t = seconds_of([&] { REQUIRE_NOTHROW(r = plan_dse(sc, o)); });
      CAPTURE(r.message, t, r.reference_time_ms, r.local_time_ms);
      check_failed_chain(sc, r);
      CHECK(contains(r.message, "time limit"));
      CHECK(t < o.time_limit + kSlack);
    }
  }
  // The reference planner alone, with the budget of the cell count at its minimum and maximum.
  for (int cells : {100, 4000000}) {
    ReferenceOptions ro;
    ro.time_limit = 0.05;
    ro.grid_resolution = 0.01;
    ro.max_grid_cells = cells;
    ro.max_iterations = 1000000;
    ReferenceResult rr;
    const double t = seconds_of([&] { REQUIRE_NOTHROW(rr = plan_reference_path(sc, ro)); });
    CAPTURE(cells, rr.message, t, rr.found);
    CHECK(t < ro.time_limit + kSlack);
    if (!rr.found) CHECK_FALSE(rr.message.empty());
  }
}

TEST_CASE("bounded: coordinates near the valid range do not overflow the grid", "[bounded]") {
  // A 1e12-long strip: the cell count is capped in double, so no int overflow and no huge allocation.
  Scene sc;
  sc.robot = PlanarRobot{8, 128.5, 25.0, kPi / 2};
  sc.start_backbone = test::straight_backbone({0.0, 0.0}, 0.0, 8, 128.5);
  sc.target = Eigen::Vector2d(1e12, 0.0);
  sc.obstacles.push_back(Circle{Eigen::Vector2d(5e11, 0.0), 1000.0});
  ReferenceOptions ro;
  ro.time_limit = 0.1;
  ReferenceResult rr;
  const double t = seconds_of([&] { REQUIRE_NOTHROW(rr = plan_reference_path(sc, ro)); });
  CAPTURE(rr.message, t);
  CHECK(t < ro.time_limit + kSlack);
  PlannerOptions o;
  o.time_limit = 0.1;
  PlannerResult r;
  const double t2 = seconds_of([&] { REQUIRE_NOTHROW(r = plan_dse(sc, o)); });
  CAPTURE(r.message, t2);
  CHECK_FALSE(r);
  CHECK(t2 < o.time_limit + kSlack);
}

TEST_CASE("bounded: max_iterations 1 gives iteration limit and max_backtracks 0 backtrack limit", "[bounded]") {
  const Scene cavity = read_scene(scene_file("cavity"));
  for (PlannerMethod method : {PlannerMethod::dse, PlannerMethod::expanded}) {
    CAPTURE(to_string(method));
    PlannerOptions o;
    o.method = method;
    o.max_iterations = 1;
    o.time_limit = 30.0;
    o.reference.time_limit = 30.0;
    const PlannerResult r = plan_dse(cavity, o);
    CAPTURE(r.message);
    if (method == PlannerMethod::expanded && !contains(r.message, "iteration limit")) {
      CHECK(contains(r.message, "no reference path"));  // the baseline finds no reference in the cavity
      continue;
    }
    check_failed_chain(cavity, r);
    CHECK(r.message.rfind("iteration limit: 1 candidate evaluations", 0) == 0);
    CHECK(contains(r.message, "stuck at"));  // and where
    CHECK(r.iterations == 1);
  }
  // The blocked cavity tracked along a straight line: the search advances, then must back off.
  const Scene blocked = test::blocked_cavity_scene();
  Points2 ref(2, 2);
  ref << -20.0, 1250.0, blocked.target.x(), blocked.target.y();
  PlannerOptions q;
  q.time_limit = 30.0;
  q.max_backtracks = 0;
  const PlannerResult b = plan_local(blocked, ref, q);
  CAPTURE(b.message);
  check_failed_chain(blocked, b);
  CHECK((b.message.rfind("backtrack limit: 0", 0) == 0 || b.message.rfind("stuck at", 0) == 0));
  CHECK(contains(b.message, "% along the reference"));
  CHECK(b.backtracks == 0);
}

TEST_CASE("bounded: a 50,000-vertex outline, read and planned with a 1 s limit, ends within 1.2 s", "[bounded]") {
  // One budget for the whole job (issue 11): reading the file, checking the 50,000-vertex polygon
  // for simplicity, the grid and the clearance queries all count. The outline is a smooth solid
  // disc of radius ~990 just inside the cavity's inner wall: near the whole path, so every
  // reference and envelope query meets it. Limit 1 s; an overrun beyond 10 % + 50 ms is a bug,
  // the test allows 1.2 s (a loaded machine; bench/RESULTS.md has the measured overruns).
  const int n = test::kSanitized ? 5000 : 50000;
  Scene sc = read_scene(scene_file("cavity"));
  Points2 outline(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * k / n, r = 985.0 + 5.0 * std::sin(40 * t);
    outline.row(k) << r * std::cos(t), r * std::sin(t);
  }
  sc.obstacles.push_back(Polygon{outline});
  const std::string path =
      (std::filesystem::temp_directory_path() / ("hrmplan-outline-" + std::to_string(::getpid()) + ".scene.json")).string();
  write_scene(path, sc);
  for (PlannerMethod method : {PlannerMethod::dse, PlannerMethod::expanded}) {
    CAPTURE(to_string(method));
    PlannerOptions o;
    o.method = method;
    o.time_limit = 1.0;
    o.max_iterations = 100000000;  // only the clock may end it
    PlannerResult r;
    const double t = seconds_of([&] {
      const auto started = std::chrono::steady_clock::now();
      const Scene s = read_scene(path);
      r = plan_dse(s, o, started);
    });
    CAPTURE(r.message, t, r.reference_time_ms, r.local_time_ms, r.verify_time_ms);
    CHECK(t < 1.2 + (test::kSanitized ? kSlack : 0.0));
    if (!r) CHECK_FALSE(r.message.empty());
  }
  std::filesystem::remove(path);
}
