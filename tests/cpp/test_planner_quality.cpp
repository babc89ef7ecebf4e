// Plans a robot would want to run (issue 15) [planner_quality]: the speed gain against finite
// differences of the motion and its 1/sin(e) law at a corner of 90 - e degrees, the objective
// never trading feasibility (every plan re-checked), the wide way preferred to the narrow one,
// the adaptive reference margin through a 55 mm gap for the 50 mm arm, and determinism of the
// ranked search + post-optimisation.
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

using namespace hrmplan;
using V2 = Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string scene_file(const std::string& name) { return std::string(HRMPLAN_SCENES_DIR) + "/" + name + ".scene.json"; }

/// `straight` links along +x from the origin, then one node per deflection (rad).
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

/// Backbone points at tip arc x (from path[0]) through the motion's public backbone().
Points2 backbone_at(const FollowTheLeaderd& m, double x) { return m.backbone(x - m.start_arc()); }

/// Does any backbone point pass a node between tip arcs x0 and x1 (then a finite difference
/// straddles a kink)?
bool crosses_node(const FollowTheLeaderd& m, double x0, double x1) {
  const auto a0 = m.backbone_arcs(x0), a1 = m.backbone_arcs(x1);
  for (Eigen::Index j = 0; j < a0.size(); ++j)
    for (int k = 1; k + 1 < m.nodes(); ++k)
      if (a0[j] <= m.node_arc(k) + 1e-9 && a1[j] >= m.node_arc(k) - 1e-9) return true;
  return false;
}

/// A 50 mm arm (8 links of 128.5) heading +x with its tip at `tip`.
Scene arm_scene(const V2& tip, const V2& target) {
  Scene s;
  s.robot = PlanarRobot{8, 128.5, 25.0, kPi / 2};
  s.start_backbone = test::straight_backbone(tip, 0.0, 8, 128.5);
  s.target = target;
  s.tolerance = 5.0;
  return s;
}

Polygon rect(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.points = test::points({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  return p;
}

/// Independent sampled re-check: smallest capsule clearance over dense backbones (exact
/// segment distances), largest joint angle, smallest non-neighbour link distance.
struct Recheck {
  double clearance = std::numeric_limits<double>::infinity();
  double joint = 0;
  double self = std::numeric_limits<double>::infinity();
};
Recheck recheck(const Scene& sc, const Points2& path) {
  Recheck out;
  const int n = sc.robot.links;
  const double L = sc.robot.link_length, hw = sc.robot.half_width;
  const FollowTheLeaderd m(path, n, L);
  const int samples = std::max(2, int(std::ceil(m.length() / L * 100)));
  for (int k = 0; k <= samples; ++k) {
    const double s = m.length() * k / samples;
    const Points2 bb = m.backbone(s);
    for (int i = 0; i < n; ++i) {
      const V2 a = bb.row(i).transpose(), b = bb.row(i + 1).transpose();
      for (const auto& o : sc.obstacles) {
        double d = 0;
        if (const auto* c = std::get_if<Circle>(&o)) d = segment_disc<double>(a, b, c->center, c->radius).distance;
        else d = segment_polygon<double>(a, b, std::get<Polygon>(o).points).distance;
        out.clearance = std::min(out.clearance, d - hw);
      }
      for (const auto& w : sc.walls) {
        double d = 0;
        if (const auto* arc = std::get_if<Arc>(&w)) {
          d = segment_arc<double>(a, b, ArcGeometry<double>::from_angles(arc->center, arc->radius, arc->start, arc->end)).distance;
        } else {
          const auto& pl = std::get<Polyline>(w);
          d = std::numeric_limits<double>::infinity();
          for (Eigen::Index q = 0; q + 1 < pl.points.rows(); ++q)
            d = std::min(d, segment_segment<double>(a, b, pl.points.row(q).transpose(), pl.points.row(q + 1).transpose()).distance);
        }
        out.clearance = std::min(out.clearance, d - hw);
      }
      for (int j = i + 2; j < n; ++j)
        out.self = std::min(out.self, segment_segment<double>(a, b, bb.row(j).transpose(), bb.row(j + 1).transpose()).distance - 2 * hw);
    }
    out.joint = std::max(out.joint, m.joints(s).cwiseAbs().maxCoeff());
  }
  return out;
}

}  // namespace

TEST_CASE("speed gain: equals central finite differences of the motion on random chains", "[planner_quality]") {
  std::mt19937_64 rng(test::test_seed());
  std::uniform_real_distribution<double> turn(-1.45, 1.45), u01(0, 1);
  const double L = 128.5, h = 1e-6 * L;
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<double> turns;
    for (int k = 0; k < 12; ++k) turns.push_back(turn(rng));
    const FollowTheLeaderd m(chain(L, 6, turns), 6, L);
    for (int q = 0; q < 30; ++q) {
      const double x = m.start_arc() + h + (m.end_arc() - m.start_arc() - 2 * h) * u01(rng);
      if (crosses_node(m, x - 2 * h, x + 2 * h)) continue;
      const Points2 a = backbone_at(m, x - h), b = backbone_at(m, x + h);
      double fd = 0;
      int fd_j = 0;
      for (int j = 0; j <= 6; ++j) {
        const double v = (b.row(j) - a.row(j)).norm() / (2 * h);
        if (v > fd) {
          fd = v;
          fd_j = j;
        }
      }
      int j = -1;
      const double g = detail::speed_gain(m, x, &j);
      CAPTURE(trial, x, fd, g, fd_j, j);
      REQUIRE(g == Approx(fd).epsilon(1e-4 * std::max(1.0, g)));
      ++compared;
    }
  }
  CHECK(compared > 600);
}

TEST_CASE("speed gain: the one-sided value at a node arrival is the backward difference, 1/sin(e) at 90 - e degrees",
          "[planner_quality]") {
  const double L = 100.0;
  for (double e_deg : {30.0, 10.0, 2.0, 0.5}) {
    const double e = e_deg * kPi / 180;
    // 4 straight links, then a corner of 90 - e degrees and 4 more nodes straight on.
    const FollowTheLeaderd m(chain(L, 4, {kPi / 2 - e, 0.0, 0.0, 0.0, 0.0}), 4, L);
    // The base's leader arrives at the corner node 4 when the tip is links chords ahead of it.
    double x = m.node_arc(4);
    for (int j = 0; j < 1; ++j) x = m.chord_ahead(x);  // point 3 (behind the tip) at the node
    int j = -1;
    const double g = detail::speed_gain(m, x, &j);
    CAPTURE(e_deg, g, j);
    CHECK(g == Approx(1 / std::sin(e)).epsilon(1e-9));
    CHECK(j <= 3);
    // The backward difference approaches it from below the arrival.
    // (the point behind moves hh / sin(e): it must stay well above positions()' 1e-9 L snap of a
    // point onto a node it has all but reached)
    const double hh = 1e-5 * L * std::sin(e) * std::sin(e);
    const Points2 a = backbone_at(m, x - hh), b = backbone_at(m, x);
    double fd = 0;
    for (int k = 0; k <= 4; ++k) fd = std::max(fd, (b.row(k) - a.row(k)).norm() / hh);
    CHECK(fd == Approx(g).epsilon(1e-3));
    // max_speed_gain over the stretch finds the arrival, not just its samples.
    double at = 0;
    const double gm = detail::max_speed_gain(m, m.start_arc(), m.end_arc(), 4, &at);
    CHECK(gm >= g * (1 - 1e-9));
    // Two such corners in series (one link apart, turning back) multiply.
  }
}

TEST_CASE("speed gain: max_speed_gain bounds dense finite differences over whole motions", "[planner_quality]") {
  std::mt19937_64 rng(test::test_seed() + 1);
  std::uniform_real_distribution<double> turn(-1.5, 1.5);
  const double L = 128.5;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<double> turns;
    for (int k = 0; k < 8; ++k) turns.push_back(turn(rng));
    const FollowTheLeaderd m(chain(L, 5, turns), 5, L);
    const double g = detail::max_speed_gain(m, m.start_arc(), m.end_arc(), 64);
    const int n = 4000;
    const double step = (m.end_arc() - m.start_arc()) / n;
    double fd = 0;
    Points2 prev = backbone_at(m, m.start_arc());
    for (int k = 1; k <= n; ++k) {
      const Points2 cur = backbone_at(m, m.start_arc() + k * step);
      for (int j = 0; j <= 5; ++j) fd = std::max(fd, (cur.row(j) - prev.row(j)).norm() / step);
      prev = cur;
    }
    CAPTURE(trial, g, fd);
    CHECK(g >= fd * (1 - 1e-6));  // a chord of the motion never beats its largest derivative
  }
}

TEST_CASE("planner objective: bundled plans keep feasibility, the objective never trades it", "[planner_quality]") {
  for (const std::string name : {"cavity", "l_corner", "s_bend", "zigzag"}) {
    const Scene sc = read_scene(scene_file(name));
    for (bool optimise : {false, true}) {
      PlannerOptions o;
      o.seed = 1;
      o.time_limit = 30.0;
      o.reference.time_limit = 30.0;
      if (!optimise) {
        o.rank_candidates = 0;
        o.optimize_moves = 0;
      }
      const PlannerResult r = plan_dse(sc, o);
      CAPTURE(name, optimise, r.message);
      REQUIRE(r);
      const Recheck c = recheck(sc, r.path);
      CAPTURE(c.clearance, c.joint, c.self, r.min_clearance, r.max_speed_gain, r.objective, r.objective_first);
      CHECK(c.clearance > 0);
      CHECK(r.min_clearance <= c.clearance + 1e-9);
      CHECK(c.joint <= sc.robot.joint_limit - kMinJointMargin + 1e-9);
      CHECK(c.self > 0);
      CHECK(r.objective <= r.objective_first + 1e-12);  // post-optimisation keeps only improvements
      CHECK(r.max_speed_gain >= 1);
      CHECK(r.joint_limit_margin == Approx(sc.robot.joint_limit - r.max_joint_angle));
    }
  }
}

TEST_CASE("planner objective: the bundled cavity plan keeps at least 12 mm from every obstacle", "[planner_quality]") {
  // Issue 15's target: 12 mm (first fit: 1.42 mm; node-pair moves alone: 5.71 mm; with the run
  // moves 13.7 mm, bench/RESULTS.md "Plan quality"), re-checked by the independent sampled check
  // (and by the referee hrmplan.check in tests/python/test_plan_quality.py).
  const Scene sc = read_scene(scene_file("cavity"));
  PlannerOptions o;
  o.seed = 1;
  o.time_limit = 30.0;
  o.reference.time_limit = 30.0;
  PlannerOptions first_fit = o;
  first_fit.rank_candidates = 0;
  first_fit.optimize_moves = 0;
  const PlannerResult r = plan_dse(sc, o), f = plan_dse(sc, first_fit);
  CAPTURE(r.message, f.message, r.min_clearance, f.min_clearance, r.max_speed_gain, r.max_joint_angle);
  REQUIRE(r);
  REQUIRE(f);
  const Recheck c = recheck(sc, r.path), cf = recheck(sc, f.path);
  CAPTURE(c.clearance, cf.clearance);
  CHECK(c.clearance >= 2 * cf.clearance);
  CHECK(c.clearance >= 12.0);
  CHECK(r.min_clearance >= 12.0 - 1e-9);  // the planner's conservative figure too
  CHECK(c.joint <= sc.robot.joint_limit - kMinJointMargin + 1e-9);
  CHECK(c.self > 0);
  CHECK(r.max_speed_gain < 1000);
  CHECK(r.joint_limit_margin > 2 * kPi / 180);
}

TEST_CASE("planner objective: run moves never accept an infeasible plan (no safety net)", "[planner_quality]") {
  // Seeded random circle fields in a box, planned with the post-optimisation's run moves on a
  // large budget and the final verification OFF, so that the chain the moves leave is returned
  // as it is (with verification on, a bad chain would be replaced by the first one unseen):
  // every returned chain is re-checked by the independent sampled check. Pair-only runs
  // (optimize_run 0) of the same scenes show that the run moves changed the plans.
  std::mt19937_64 rng = test::make_rng(15);
  const int scenes = test::kSanitized ? 4 : 16;
  int reached = 0, changed = 0;
  for (int trial = 0; trial < scenes; ++trial) {
    Scene sc = arm_scene({0.0, 0.0}, {1500.0, test::uniform(rng, -150.0, 150.0)});
    sc.walls.push_back(Polyline{test::points({{-1300.0, -450.0}, {1900.0, -450.0}, {1900.0, 450.0}, {-1300.0, 450.0}, {-1300.0, -450.0}})});
    const int count = 6 + trial % 6;
    for (int c = 0; c < count; ++c)
      sc.obstacles.push_back(Circle{V2(test::uniform(rng, 250.0, 1250.0), test::uniform(rng, -400.0, 400.0)),
                                    test::uniform(rng, 30.0, 90.0)});
    PlannerOptions o;
    o.seed = 1;
    o.time_limit = 30.0;
    o.reference.time_limit = 30.0;
    o.verify = false;
    o.optimize_moves = 3000;
    o.optimize_run = 5;
    o.desired_clearance = 60.0;  // a high target: more moves are worth trying
    PlannerOptions pairs = o;
    pairs.optimize_run = 0;
    const PlannerResult r = plan_dse(sc, o);
    CAPTURE(trial, r.message);
    if (!r) continue;
    ++reached;
    const Recheck c = recheck(sc, r.path);
    CAPTURE(c.clearance, c.joint, c.self, r.optimized_moves, r.objective, r.objective_first);
    CHECK(c.clearance > 0);
    CHECK(c.joint <= sc.robot.joint_limit - kMinJointMargin + 1e-9);
    CHECK(c.self > 0);
    CHECK(r.objective <= r.objective_first + 1e-12);
    // The spacing is kept: every segment but the last is one link long.
    for (Eigen::Index k = sc.robot.links; k + 2 < r.path.rows(); ++k)
      CHECK((r.path.row(k + 1) - r.path.row(k)).norm() == Approx(sc.robot.link_length).epsilon(1e-9));
    const PlannerResult p = plan_dse(sc, pairs);
    if (p && (p.path.rows() != r.path.rows() || !p.path.isApprox(r.path, 1e-12))) ++changed;
  }
  CAPTURE(reached, changed);
  CHECK(reached >= scenes / 2);
  CHECK(changed >= 1);
}

TEST_CASE("planner objective: of a wide and a narrow way the plan takes the wide one", "[planner_quality]") {
  // A straight channel blocked by a 400 mm long block with a 60 mm way below it (5 mm a side
  // for the 50 mm arm, admissible: the margin is 1.285 mm) and a 300 mm way above; the straight
  // line is nearer the narrow way.
  Scene sc = arm_scene({0.0, 0.0}, {1700.0, 0.0});
  sc.walls.push_back(Polyline{test::points({{-1300.0, -200.0}, {2200.0, -200.0}, {2200.0, 500.0}, {-1300.0, 500.0}, {-1300.0, -200.0}})});
  sc.obstacles.push_back(rect(600.0, -140.0, 1000.0, 200.0));  // narrow way: y in (-200, -140), wide: (200, 500)
  PlannerOptions o;
  o.seed = 1;
  o.time_limit = 30.0;
  o.reference.time_limit = 30.0;
  const PlannerResult r = plan_dse(sc, o);
  CAPTURE(r.message);
  REQUIRE(r);
  const Recheck c = recheck(sc, r.path);
  CAPTURE(c.clearance, r.min_clearance);
  CHECK(c.clearance > 15.0);  // the narrow way leaves at most 5 mm (the wide one: 21.6 mm)
  // Where the tip passes the block (x 600 .. 700), it is above it.
  const FollowTheLeaderd m(r.path, sc.robot.links, sc.robot.link_length);
  bool passed = false;
  for (int k = 0; k <= 400; ++k) {
    const V2 tip = m.backbone(m.length() * k / 400).row(sc.robot.links).transpose();
    if (tip.x() > 600 && tip.x() < 1000) {
      CHECK(tip.y() > 200);
      passed = true;
    }
  }
  CHECK(passed);
}

TEST_CASE("planner reference margin: a 55 mm gap is passed by the 50 mm arm", "[planner_quality]") {
  // A wall across the channel with one 55 mm gap on the straight line: 2.5 mm a side, below
  // the default tip disc's 0.02 L = 2.57 mm margin.
  Scene sc = arm_scene({0.0, 0.0}, {900.0, 0.0});
  // A closed box: the arm cannot back out and go round.
  sc.walls.push_back(Polyline{test::points({{-1300.0, -300.0}, {1200.0, -300.0}, {1200.0, 300.0}, {-1300.0, 300.0}, {-1300.0, -300.0}})});
  sc.obstacles.push_back(rect(400.0, 27.5, 430.0, 300.0));
  sc.obstacles.push_back(rect(400.0, -300.0, 430.0, -27.5));
  PlannerOptions o;
  o.seed = 1;
  o.time_limit = 30.0;
  o.reference.time_limit = 30.0;
  const PlannerResult r = plan_dse(sc, o);
  CAPTURE(r.message, r.reference_tip_margin);
  REQUIRE(r);
  CHECK(r.reference_tip_margin < 0.02 * sc.robot.link_length);
  CHECK(r.reference_tip_margin >= 0.01 * sc.robot.link_length - 1e-12);
  const Recheck c = recheck(sc, r.path);
  CHECK(c.clearance > 0);
  CHECK(c.clearance <= 2.5 + 1e-9);
  CHECK(c.joint <= sc.robot.joint_limit);
  // With the tip margin fixed at its default the reference is refused (the message says why).
  PlannerOptions fixed = o;
  fixed.reference.tip_margin = 0.02 * sc.robot.link_length;
  fixed.clearance_margin = 0.02 * sc.robot.link_length;
  const PlannerResult f = plan_dse(sc, fixed);
  CHECK_FALSE(f);
  CHECK(f.message.find("no corridor") != std::string::npos);
}

TEST_CASE("planner objective: ranked search and post-optimisation are deterministic", "[planner_quality]") {
  const Scene sc = read_scene(scene_file("zigzag"));
  PlannerOptions o;
  o.seed = 3;
  o.time_limit = 30.0;
  o.reference.time_limit = 30.0;
  const PlannerResult a = plan_dse(sc, o), b = plan_dse(sc, o);
  REQUIRE(a);
  CHECK(a.path == b.path);
  CHECK(a.optimized_moves == b.optimized_moves);
  CHECK(a.objective == b.objective);
}
