// The DSE local planner and its sweep geometry [planner]: the planner's sweep queries (LinkSweep +
// scene_clearance over a corner family, every shape type) against brute-force link sampling, the
// mid-slide joint example of method-notes, the bundled scenes re-checked by an independent brute-force motion check, the
// expanded baseline, determinism, limits and bad input.
#include "hrmplan/core/error.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include "support/limits.hpp"
#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

using namespace hrmplan;
using V2 = Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string scene_file(const std::string& name) { return std::string(HRMPLAN_SCENES_DIR) + "/" + name + ".scene.json"; }

/// A chain of `n` nodes L apart starting straight along +x for `straight` links, then turning by
/// the given deflections (rad, one per further node).
Points2 chain(double L, int straight, const std::vector<double>& turns) {
  Points2 p(straight + 1 + int(turns.size()), 2);
  V2 x(0, 0);
  double h = 0;
  p.row(0) = x.transpose();
  for (int k = 1; k <= straight; ++k) {
    x += L * V2(1, 0);
    p.row(k) = x.transpose();
  }
  for (size_t k = 0; k < turns.size(); ++k) {
    h += turns[k];
    x += L * V2(std::cos(h), std::sin(h));
    p.row(straight + 1 + Eigen::Index(k)) = x.transpose();
  }
  return p;
}

/// Exact clearance of one link segment to every shape (brute force over the scene's shapes, with
/// distance2d directly: independent of the planner's hull code).
double brute_segment_clearance(const Scene& sc, const V2& a, const V2& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) {
      best = std::min(best, segment_disc<double>(a, b, c->center, c->radius).distance);
    } else {
      const auto& poly = std::get<Polygon>(o);
      best = std::min(best, segment_polygon<double>(a, b, poly.points).distance);
    }
  }
  for (const auto& w : sc.walls) {
    if (const auto* arc = std::get_if<Arc>(&w)) {
      best = std::min(best, segment_arc<double>(a, b, ArcGeometry<double>::from_angles(arc->center, arc->radius, arc->start, arc->end)).distance);
    } else {
      const auto& pl = std::get<Polyline>(w);
      for (Eigen::Index k = 0; k + 1 < pl.points.rows(); ++k)
        best = std::min(best, segment_segment<double>(a, b, pl.points.row(k).transpose(), pl.points.row(k + 1).transpose()).distance);
    }
  }
  return best - sc.robot.half_width;
}

struct MotionCheck {
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_joint = 0;
  double min_self = std::numeric_limits<double>::infinity();
};

/// Independent re-check of a plan: FollowTheLeader backbones at `per_link` samples per link of
/// travel, exact capsule distances (distance2d), joints, non-neighbour link distances.
MotionCheck brute_check(const Scene& sc, const Points2& path, int per_link = 100) {
  MotionCheck out;
  const int n = sc.robot.links;
  const double L = sc.robot.link_length, hw = sc.robot.half_width;
  const FollowTheLeaderd m(path, n, L);
  const int samples = std::max(2, int(std::ceil(m.length() / L * per_link)));
  for (int k = 0; k <= samples; ++k) {
    const double s = m.length() * k / samples;
    const Points2 bb = m.backbone(s);
    for (int i = 0; i < n; ++i)
      out.min_clearance = std::min(out.min_clearance, brute_segment_clearance(sc, bb.row(i).transpose(), bb.row(i + 1).transpose()));
    out.max_joint = std::max(out.max_joint, m.joints(s).cwiseAbs().maxCoeff());
    for (int i = 0; i < n; ++i)
      for (int j = i + 2; j < n; ++j)
        out.min_self = std::min(out.min_self, segment_segment<double>(bb.row(i).transpose(), bb.row(i + 1).transpose(),
                                                                      bb.row(j).transpose(), bb.row(j + 1).transpose())
                                                      .distance -
                                                  2 * hw);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Geometry of the planner

TEST_CASE("planner sweep query: LinkSweep of a corner family is conservative and tight against brute-force link sampling", "[planner]") {
  auto rng = test::make_rng(402);
  const double L = 100.0, hw = 10.0;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    // Two corners of random deflection (<= 90 degrees) after a straight start.
    const std::vector<double> turns = {test::uniform(rng, -1.5707, 1.5707), test::uniform(rng, -1.5707, 1.5707),
                                       test::uniform(rng, -1.2, 1.2)};
    const Points2 p = chain(L, 2, turns);
    // The planner's start-corner query: a 2-link motion, whose links lead over every arc in
    // [arc(node 1), end] together.
    const FollowTheLeaderd cp(p, 2, L, NodeSpacing::any);
    // Random shapes near the corners: circles, a triangle, an arc, a polyline.
    Scene sc;
    sc.robot = PlanarRobot{2, L, hw, kPi / 2};
    const V2 c = 0.5 * (V2(p.row(2).transpose()) + V2(p.row(3).transpose()));
    for (int k = 0; k < 3; ++k)
      sc.obstacles.push_back(Circle{c + V2(test::uniform(rng, -120, 120), test::uniform(rng, -120, 120)), test::uniform(rng, 5, 30)});
    const V2 q = c + V2(test::uniform(rng, -100, 100), test::uniform(rng, -100, 100));
    Polygon tri;
    tri.points.resize(3, 2);
    tri.points << q.x(), q.y(), q.x() + 30, q.y() + 5, q.x() + 10, q.y() + 25;
    sc.obstacles.push_back(tri);
    const V2 ac = c + V2(test::uniform(rng, -200, 200), test::uniform(rng, -200, 200));
    sc.walls.push_back(Arc{ac, test::uniform(rng, 50, 150), test::uniform(rng, 0, 6), test::uniform(rng, 0, 6)});
    Polyline pl;
    pl.points.resize(2, 2);
    pl.points << c.x() - 150, c.y() + test::uniform(rng, -150, 150), c.x() + 150, c.y() + test::uniform(rng, -150, 150);
    sc.walls.push_back(pl);
    const PreparedScene shapes(sc);

    const double x0 = cp.node_arc(1), x1 = cp.end_arc();
    // Brute force: 4000 link positions, exact distances (an upper bound of the true minimum).
    double brute = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 4000; ++k) {
      const double x = x0 + (x1 - x0) * k / 4000.0;
      const double t = cp.chord_behind(x);
      brute = std::min(brute, brute_segment_clearance(sc, cp.point_at(t), cp.point_at(x)));
    }
    const LinkSweep sweep(cp, hw, 1e-3 * L);
    const SceneClearance h = scene_clearance(sweep.region(), shapes);
    CAPTURE(brute, h.distance);
    if (brute > 0) {
      CHECK(h.distance <= brute + 1e-9);            // never larger than the truth
      CHECK(h.distance >= brute - 3e-3 * L - 0.2);  // tight: tolerance plus the brute-force sampling gap
    } else {
      CHECK(h.distance <= 1e-9);  // a contact is never called safe
    }
    // With a cutoff (the planner's decisions) it agrees with the minimum (thresholds are
    // clearances, so only for clear cases).
    if (brute > 1.0)
    for (double thr : {brute - 1.0, brute + 1.0}) {
      ClearanceOptions<double> opt;
      opt.cutoff = thr;
      const SceneClearance d = scene_clearance(sweep.region(), shapes, opt);
      if (thr > brute) CHECK(d.distance <= thr);
      if (thr < brute - 3e-3 * L - 0.2) CHECK(d.distance > thr);
    }
  }
}

TEST_CASE("planner sweep query: a corner cut that every node configuration misses is caught", "[planner]") {
  // 90-degree corner at (2L, 0); a disc just inside it on the bisector, at 40 (< (L/2) tan 45 = 64.25)
  // from the corner: every link lying on a segment misses it, the sliding link hits it.
  const double L = 128.5;
  const Points2 p = chain(L, 2, {kPi / 2, 0.0});
  const FollowTheLeaderd cp(p, 2, L);
  Scene sc;
  sc.robot = PlanarRobot{2, L, 0.0, kPi / 2};
  const V2 corner = p.row(2).transpose();
  sc.obstacles.push_back(Circle{corner + 40.0 * V2(-1, 1).normalized() + V2(-3, 3), 5.0});
  for (Eigen::Index k = 0; k + 1 < p.rows(); ++k)
    REQUIRE(brute_segment_clearance(sc, p.row(k).transpose(), p.row(k + 1).transpose()) > 20.0);
  // The corner_clearance() query of the planner: the tip moves from node 2 to node 3.
  const LinkSweep sweep(cp, 0.0, 0.1, cp.node_arc(2), cp.node_arc(3));
  ClearanceOptions<double> opt;
  opt.cutoff = 0;
  const SceneClearance h = scene_clearance(sweep.region(), PreparedScene(sc), opt);
  CHECK(h.distance < 0);
  CHECK(h.kind == SceneClearance::Kind::Obstacle);
  CHECK(h.index == 0);
}

TEST_CASE("planner joints: two 80-degree corners one link apart bend a joint to about 101 degrees", "[planner]") {
  const double L = 1.0;
  const double a = 80.0 * kPi / 180.0;
  const Points2 p = chain(L, 3, {a, a, 0.0, 0.0});
  const FollowTheLeaderd m(p, 3, L);
  const double refined = detail::max_trailing_joint(m, m.node_arc(3), m.end_arc(), 24);
  // Brute force over the follow-the-leader motion.
  double brute = 0;
  for (int k = 0; k <= 20000; ++k) brute = std::max(brute, m.joints(m.length() * k / 20000.0).cwiseAbs().maxCoeff());
  CAPTURE(refined * 180 / kPi, brute * 180 / kPi);
  CHECK(brute * 180 / kPi > 100.0);
  CHECK(refined == Approx(brute).margin(1e-6));
}

TEST_CASE("planner joints: a start backbone's own corners in series are checked as the arm moves off them", "[planner]") {
  // The fuzz campaign's scene: a start backbone with three 81-degree corners (each within the
  // 90-degree limit at rest). As the arm moves forward, a joint whose links straddle two of them
  // bends to ~103 degrees. The joint right behind the tip never passes there, so the search once
  // admitted such steps (a reached plan with verify off bent a frame's joint to 97 degrees; with
  // verify on, the safety net called it "a planner bug").
  Scene s;
  s.robot = PlanarRobot{6, 128.5, 25.0061, kPi / 2};
  s.start_backbone.resize(7, 2);
  s.start_backbone << 257.0, -187.64061177063928, 175.58780110385362, -88.22077536514973, 58.481626038721856,
      -35.320928847274914, 7.818980992986361, 82.77033415287177, -116.74376637366524, 51.20497389084197,
      -105.05293482441684, -76.76210960209029, 23.16751050079901, -85.23367383801128;
  s.target = V2(-1004.832489499201, -85.23367383801116);
  s.tolerance = 5.14;
  // max_backbone_joint against brute force over a motion that leaves the start straight ahead.
  Points2 p(8, 2);
  p.topRows(7) = s.start_backbone;
  const V2 tip = s.start_backbone.row(6).transpose();
  const V2 dir = (tip - V2(s.start_backbone.row(5).transpose())).normalized();
  p.row(7) = (tip + 128.5 * dir).transpose();
  const FollowTheLeaderd m(p, 6, 128.5);
  const double fast = detail::max_backbone_joint(m, m.start_arc(), m.end_arc(), 16);
  double brute = 0;
  for (int k = 0; k <= 20000; ++k) brute = std::max(brute, m.joints(m.length() * k / 20000.0).cwiseAbs().maxCoeff());
  CAPTURE(fast * 180 / kPi, brute * 180 / kPi);
  CHECK(brute > kPi / 2 + 0.1);
  CHECK(fast == Approx(brute).margin(1e-6));
  CHECK(detail::max_trailing_joint(m, m.start_arc(), m.end_arc(), 16) < kPi / 2);  // the joint behind the tip misses it
  // The planner: no step off this start is admissible, with or without the final verification.
  for (bool verify : {false, true}) {
    PlannerOptions o;
    o.verify = verify;
    o.time_limit = test::kGenerousSeconds;
    const PlannerResult r = plan_dse(s, o);
    CAPTURE(verify, r.message);
    CHECK_FALSE(r);
    CHECK_THAT(r.message, Catch::Contains("exceeded the joint limit along the motion"));
    CHECK(r.message.find("planner bug") == std::string::npos);
  }
}

TEST_CASE("planner self clearance: certified between samples against dense brute-force sampling", "[planner]") {
  // Curled random chains (self-overlap likely). A certified check may only prove a threshold the
  // dense minimum is above; plain sampling at the same points misses some overlaps (found by the
  // random-scene property test: a 0.71 mm overlap between the planner's 8 samples).
  auto rng = hrmplan::test::make_rng(77);
  const double L = 1.0, hw = 0.12;
  int missed_by_plain = 0, proven_below = 0, cases = 0;
  for (int c = 0; c < (hrmplan::test::kSanitized ? 20 : 80); ++c) {
    std::vector<double> defl;
    const double sign = c % 2 ? 1.0 : -1.0;
    for (int i = 0; i < 6; ++i) defl.push_back(sign * hrmplan::test::uniform(rng, 0.4, 1.5));
    const FollowTheLeaderd m(chain(L, 6, defl), 6, L);
    const double x0 = m.start_arc(), x1 = m.end_arc();
    double dense = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 6000; ++k) {
      const double d = detail::self_clearance(m, x0 + (x1 - x0) * k / 6000.0, hw);
      if (d == d) dense = std::min(dense, d);
    }
    if (!std::isfinite(dense)) continue;
    ++cases;
    CAPTURE(c, dense);
    double plain = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 4; ++k) plain = std::min(plain, detail::self_clearance(m, x0 + (x1 - x0) * k / 4.0, hw));
    missed_by_plain += plain > dense + 0.02;
    // Never proves a threshold above the (dense, hence true-or-higher) minimum...
    REQUIRE(detail::certified_self_clearance(m, x0, x1, hw, dense + 1e-9, 48) <= dense + 1e-9);
    // ...and proves one a little below it (8 samples per link of travel, as the planner).
    const double t = dense - 0.01;
    const double got = detail::certified_self_clearance(m, x0, x1, hw, t, 48);  // 8 per link, as the planner
    proven_below += got > t;
  }
  CAPTURE(cases, missed_by_plain, proven_below);
  REQUIRE(cases >= 10);
  CHECK(missed_by_plain >= 1);
  CHECK(proven_below >= cases * 9 / 10);
}

TEST_CASE("planner: maximum expanded size is the paper's 89.25 mm", "[planner]") {
  CHECK(max_expanded_size(PlanarRobot{8, 128.5, 25.0, kPi / 2}) == Approx(89.25).margin(1e-9));
  // Joint limit below 90 degrees: the corner deflection is bounded by it.
  CHECK(max_expanded_size(PlanarRobot{8, 100.0, 10.0, kPi / 3}) == Approx(50.0 * std::tan(kPi / 6) + 10.0));
}

// ---------------------------------------------------------------------------------------------
// The planner on the bundled scenes

TEST_CASE("planner: bundled scenes with both methods re-checked independently", "[planner]") {
  struct Expect {
    std::string name;
    bool dse, expanded;
  };
  const std::vector<Expect> cases = {{"cavity", true, false},
                                     {"l_corner", true, true},
                                     {"s_bend", true, true},
                                     {"zigzag", true, false},
                                     {"impossible_gap", false, false}};
  for (const auto& e : cases) {
    const Scene sc = read_scene(scene_file(e.name));
    for (PlannerMethod method : {PlannerMethod::dse, PlannerMethod::expanded}) {
      CAPTURE(e.name, to_string(method));
      PlannerOptions o;
      o.method = method;
      o.seed = 1;
      o.time_limit = test::kGenerousSeconds;  // the iteration limits end the search, not the clock
      const PlannerResult r = plan_dse(sc, o);
      CAPTURE(r.message, r.iterations);
      const bool want = method == PlannerMethod::dse ? e.dse : e.expanded;
      REQUIRE(bool(r) == want);
      REQUIRE_NOTHROW(FollowTheLeaderd::validate_path(r.path, sc.robot.links, sc.robot.link_length));
      if (!r) {
        CHECK_FALSE(r.message.empty());
        continue;
      }
      CHECK(r.message.empty());
      CHECK(r.tip_error <= sc.tolerance);
      const MotionCheck mc = brute_check(sc, r.path);
      CAPTURE(mc.min_clearance, r.min_clearance, mc.max_joint, mc.min_self);
      CHECK(mc.min_clearance > 0);
      CHECK(r.min_clearance <= mc.min_clearance + 1e-9);  // the planner's estimate is conservative
      CHECK(r.min_clearance > 0);
      CHECK(mc.max_joint <= sc.robot.joint_limit + 1e-9);
      CHECK(mc.min_self > 0);
      // The Plan value: frames of the motion with 16 arm joints for the 8-link arm.
      const Plan plan = to_plan(r);
      REQUIRE_NOTHROW(validate_plan(plan));
      REQUIRE(plan.frames.size() > 2);
      for (const PlanFrame& f : plan.frames) {
        REQUIRE(f.arm_joints);
        REQUIRE(f.arm_joints->size() == 2 * sc.robot.links);
        // Planar angles on the pitch joints: the same multiset of values, the rest zero.
        CHECK(f.arm_joints->cwiseAbs().sum() == Approx(f.joints.cwiseAbs().sum()).margin(1e-12));
      }
    }
  }
}

TEST_CASE("planner: the same seed gives the same plan", "[planner]") {
  const Scene sc = read_scene(scene_file("cavity"));
  PlannerOptions o;
  o.seed = 7;
  // Only iteration limits may stop the run (a time limit would make it machine-speed dependent,
  // as under the sanitizers); the reference planner gets the rest of the budget.
  o.time_limit = test::kGenerousSeconds;
  const PlannerResult a = plan_dse(sc, o), b = plan_dse(sc, o);
  REQUIRE(a.status == b.status);
  REQUIRE(a.path.rows() == b.path.rows());
  CHECK(a.path == b.path);
  CHECK(a.iterations == b.iterations);
}

TEST_CASE("planner: at clearance margin 0 the final verification accepts a straight arm's valid plan", "[planner]") {
  // Found by the random-scene property test (tests/python/test_no_false_safety.py): collinear
  // non-neighbour links read as crossing (self clearance -50) from rounding noise in
  // segments_intersect(), so a valid plan came back failed.
  const Scene sc = read_scene(std::string(HRMPLAN_TEST_DATA_DIR) + "/regressions/cavity-38-margin0-verify.scene.json");
  PlannerOptions o;
  o.seed = 1;
  o.time_limit = 60.0;
  o.reference.time_limit = 60.0;
  o.clearance_margin = 0.0;
  const PlannerResult r = plan_dse(sc, o);
  INFO(r.message);
  REQUIRE(r.status == PlanStatus::reached);
  CHECK(r.min_self_clearance > 0);
}

TEST_CASE("planner: a given reference (plan_local) and a non-paper robot", "[planner]") {
  // L-corner of the reference planner's tests with a 6-link robot of 90 mm links, half width 15,
  // joint limit 70 degrees: the start backbone is rebuilt for it.
  Scene sc = test::l_corner_scene();
  sc.robot = PlanarRobot{6, 90.0, 15.0, 70.0 * kPi / 180.0};
  sc.start_backbone = test::straight_backbone({0.0, 0.0}, 0.0, 6, 90.0);
  PlannerOptions o;
  o.time_limit = test::kGenerousSeconds;
  const PlannerResult r = plan_dse(sc, o);
  CAPTURE(r.message);
  REQUIRE(r);
  const MotionCheck mc = brute_check(sc, r.path);
  CHECK(mc.min_clearance > 0);
  CHECK(mc.max_joint <= sc.robot.joint_limit + 1e-9);
  const Plan plan = to_plan(r);
  REQUIRE(plan.frames.front().arm_joints);
  CHECK(plan.frames.front().arm_joints->size() == 12);
  // The same reference given to plan_local gives the same chain.
  const PlannerResult l = plan_local(sc, r.reference, o);
  REQUIRE(l);
  CHECK(l.path == r.path);
  CHECK(l.reference_time_ms == 0);
}

TEST_CASE("planner: impossible scenes fail promptly with a reason and limits are honoured", "[planner]") {
  const Scene sc = read_scene(scene_file("impossible_gap"));
  PlannerOptions o;
  o.time_limit = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const PlannerResult r = plan_dse(sc, o);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CHECK_FALSE(r);
  CHECK(ms < 5 * 500.0);  // within (a loose multiple of) its limit on a shared machine
  CHECK_FALSE(r.message.empty());
  // The blocked cavity with a straight-line reference given: the local planner gets stuck at the wall
  // and says where; with a tiny time limit it says "time limit".
  Scene blocked = test::blocked_cavity_scene();
  Points2 ref(2, 2);
  ref << -20.0, 1250.0, blocked.target.x(), blocked.target.y();
  PlannerOptions q;
  q.time_limit = test::kGenerousSeconds;
  q.max_iterations = 3000;
  const PlannerResult s = plan_local(blocked, ref, q);
  CHECK_FALSE(s);
  CHECK((s.message.find("stuck at") != std::string::npos || s.message.find("limit") != std::string::npos));
  q.time_limit = 1e-4;
  q.max_iterations = 100000000;
  const PlannerResult t = plan_local(blocked, ref, q);
  CHECK_FALSE(t);
  CHECK(t.message.rfind("time limit", 0) == 0);
  // A start touching an obstacle is a failed plan, not an exception.
  Scene touching = test::cavity_scene();
  touching.obstacles.push_back(Circle{V2(-500.0, 1260.0), 20.0});
  PlannerOptions g;
  g.time_limit = test::kGenerousSeconds;  // an outcome: the reference must be found first
  const PlannerResult u = plan_dse(touching, g);
  CHECK_FALSE(u);
  CHECK(u.message.find("start configuration") != std::string::npos);
}

TEST_CASE("planner: bad options and scenes are rejected with named values", "[planner]") {
  const Scene sc = test::cavity_scene();
  auto bad = [&](auto edit, const std::string& what) {
    PlannerOptions o;
    edit(o);
    CHECK_THROWS_WITH(plan_dse(sc, o), Catch::Contains(what));
  };
  bad([](PlannerOptions& o) { o.time_limit = 0; }, "time_limit");
  bad([](PlannerOptions& o) { o.time_limit = std::nan(""); }, "time_limit");
  bad([](PlannerOptions& o) { o.delta_theta = -0.1; }, "delta_theta");
  bad([](PlannerOptions& o) { o.tries = 0; }, "tries");
  bad([](PlannerOptions& o) { o.max_iterations = 0; }, "max_iterations");
  bad([](PlannerOptions& o) { o.clearance_margin = INFINITY; }, "clearance_margin");
  CHECK_THROWS_WITH(planner_method_from_string("astar"), Catch::Contains("astar"));
  Scene s2 = sc;
  s2.start_backbone(3, 0) += 1.0;
  CHECK_THROWS_AS(plan_dse(s2, {}), InvalidArgument);
  Scene s3 = sc;
  s3.target.x() = std::nan("");
  CHECK_THROWS_WITH(plan_dse(s3, {}), Catch::Contains("target"));
}

TEST_CASE("expanded baseline: the corner at the start tip is checked exactly (fuzz_planner)", "[planner]") {
  // Found by CI's fuzz_planner run (regressions/planner/expanded-start-tip-corner-short-wall):
  // a short wall 0.026 L beside the start's last link, on the inner side of the first corner.
  // The expanded method checks only the new centrelines grown by e, so the trailing link that
  // cuts the start tip's corner swept through the wall; without the final verification the
  // plan came back "reached" with clearance -0.0024. Every reached plan must clear, with and
  // without verification; with a real, longer wall piece too.
  for (const double len : {0.0, 1e-3, 0.05}) {
    Scene s;
    s.robot.links = 2;
    s.robot.link_length = 1;
    s.robot.half_width = 0;
    s.robot.joint_limit = 0.44803507067446657;
    s.target = Eigen::Vector2d(6.9828674335726326, 2.4193550700708557);
    s.tolerance = 0.5;
    s.start_backbone.resize(3, 2);
    s.start_backbone << -2.1950149536077337, -1, -1.1950149536077337, -1, -0.20026864117702903, -1.102370766850282;
    s.obstacles.push_back(Circle{Eigen::Vector2d(3.3499686876798478, 1.2041859868378979), 1.1664705882352941});
    Points2 w1(2, 2);
    w1 << 3.326955841599295, 0.084222561468471735, 1.487740242348389, 2.2269018207409235;
    s.walls.push_back(Polyline{w1});
    Points2 w2(2, 2);
    w2 << -0.57755704340135816, -1.0375832822052637, -0.57755704340135816 + len, -1.0375832822052637;
    s.walls.push_back(Polyline{w2});
    for (const bool verify : {false, true})
      for (const int tries : {1, 60}) {
        PlannerOptions po;
        po.method = PlannerMethod::expanded;
        po.time_limit = hrmplan::test::kGenerousSeconds;
        po.max_iterations = tries == 1 ? 71 : 2000;
        po.max_backtracks = 5;
        po.tries = tries;
        po.delta_theta = 0.005;
        po.look_ahead = false;
        po.verify = verify;
        po.clearance_margin = 0;
        po.sweep_tolerance = 1e-6;
        po.reference.method = ReferenceMethod::psabc;
        po.reference.max_iterations = 0;
        po.reference.population = 2;
        po.reference.max_grid_cells = 1278;
        const PlannerResult r = plan_dse(s, po);
        CAPTURE(len, verify, tries, r.message);
        CHECK(r.message.find("internal verification") == std::string::npos);
        if (r.status == PlanStatus::reached) {
          const PreparedScene ps(s);
          CHECK(chain_clearance(r.path, s.robot, ps, 1e-6).distance >= 0);
        }
      }
  }
}
