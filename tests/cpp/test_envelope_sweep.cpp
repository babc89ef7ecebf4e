// Link sweeps and clearance queries against brute-force simulations: one corner (exact ladder
// positions) and whole node chains (an independent follow-the-leader simulation).
#include <catch2/catch.hpp>

#include "hrmplan/collision/scene_clearance.hpp"
#include "support/ladder.hpp"
#include "support/random.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>

using hrmplan::test::BrutePolyline;
using hrmplan::test::Link;
using hrmplan::test::make_chain;
using hrmplan::test::make_rng;
using hrmplan::test::uniform;
using V2 = Eigen::Vector2d;
using P2 = hrmplan::Points2;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Exact ladder positions sampled uniformly in v and in u (small gaps everywhere), and the
/// largest end-point step between neighbours (a Hausdorff bound for the links in between).
std::vector<Link> dense_ladder(double alpha, double L, int n, double& gap) {
  auto out = hrmplan::test::ladder_positions(alpha, L, n);
  for (int i = 0; i < n; ++i) {
    const double u = -L * double(i) / double(n - 1);
    const double v = u * std::cos(alpha) + std::sqrt(std::max(0.0, L * L - u * u * std::sin(alpha) * std::sin(alpha)));
    out.push_back({V2(u, 0), V2(v * std::cos(alpha), v * std::sin(alpha))});
  }
  std::sort(out.begin(), out.end(), [](const Link& a, const Link& b) { return a.b.norm() < b.b.norm(); });
  gap = 0;
  for (size_t i = 1; i < out.size(); ++i)
    gap = std::max({gap, (out[i].a - out[i - 1].a).norm(), (out[i].b - out[i - 1].b).norm()});
  return out;
}

P2 random_convex(std::mt19937_64& rng, const V2& c, double r) {
  const int n = 3 + int(uniform(rng, 0, 4));
  std::vector<double> ang;
  for (int i = 0; i < n; ++i) ang.push_back(uniform(rng, 0, 2 * kPi));
  std::sort(ang.begin(), ang.end());
  P2 p(n, 2);
  for (int i = 0; i < n; ++i) p.row(i) = (c + r * V2(std::cos(ang[size_t(i)]), std::sin(ang[size_t(i)]))).transpose();
  return p;
}

/// Brute-force body clearance of a set of links (capsules of radius d) to shapes.
double brute_circle(const std::vector<Link>& links, const V2& c, double r, double d) {
  return hrmplan::test::min_link_distance(c, links) - d - r;
}
double brute_polygon(const std::vector<Link>& links, const P2& poly, double d) {
  double best = INFINITY;
  for (const Link& l : links) best = std::min(best, hrmplan::segment_polygon<double>(l.a, l.b, poly).distance);
  return best - d;
}
double brute_polyline(const std::vector<Link>& links, const P2& pl, double d) {
  double best = INFINITY;
  for (const Link& l : links)
    for (Eigen::Index i = 0; i + 1 < pl.rows(); ++i)
      best = std::min(best, hrmplan::segment_segment<double>(l.a, l.b, pl.row(i).transpose(), pl.row(i + 1).transpose()).distance);
  return best - d;
}
double brute_arc(const std::vector<Link>& links, const hrmplan::ArcGeometry<double>& a, double d) {
  double best = INFINITY;
  for (const Link& l : links) best = std::min(best, hrmplan::segment_arc<double>(l.a, l.b, a).distance);
  return best - d;
}

/// The reported value must be conservative (<= truth <= brute, as brute samples a subset of
/// the motion) and tight (>= brute - cover error - sampling gap - guard); a brute-force
/// contact must be reported as one.
void check_value(double reported, double brute, double err, double gap) {
  REQUIRE(reported <= brute + 1e-9);
  if (brute > 0) REQUIRE(reported >= brute - err - gap - 1e-7);  // overlap depths are measured differently
  if (brute <= 0) REQUIRE(reported <= 0);
}

/// Links of the motion at many tip positions (independent backbone), and the sampling gap.
std::vector<Link> simulate(const P2& path, int links, double L, double a0, double a1, int steps, double& gap) {
  const BrutePolyline pl(path);
  std::vector<Link> out;
  std::vector<V2> prev;
  gap = 0;
  for (int s = 0; s <= steps; ++s) {
    const double tip = a0 + (a1 - a0) * double(s) / steps;
    const auto bb = pl.backbone(tip, links, L);
    for (int k = 0; k < links; ++k) out.push_back({bb[size_t(k)], bb[size_t(k) + 1]});
    if (!prev.empty())
      for (size_t k = 0; k < bb.size(); ++k) gap = std::max(gap, (bb[k] - prev[k]).norm());
    prev = bb;
  }
  return out;
}

}  // namespace

TEST_CASE("one corner: clearances against dense exact ladder positions", "[envelope]") {
  auto rng = make_rng(51);
  for (int k = 0; k < (hrmplan::test::kSanitized ? 4 : 12); ++k) {
    const double alpha = k == 0 ? kPi / 2 : uniform(rng, 0.02, kPi / 2), L = 128.5, d = uniform(rng, 0, 40);
    CAPTURE(k, alpha, d);
    const hrmplan::CornerEnvelope<double> c(alpha, L, d);
    const auto region = hrmplan::corner_sweep(c, 1e-3);
    double gap;
    const auto links = dense_ladder(alpha, L, 3000, gap);
    const double err = region.error_bound();
    REQUIRE(err <= 1e-3);
    for (int q = 0; q < 25; ++q) {
      const V2 ctr(uniform(rng, -250, 150), uniform(rng, -150, 250));
      const double r = uniform(rng, 0, 60);
      CAPTURE(q, ctr.transpose(), r);
      const auto a = hrmplan::circle_clearance(region, ctr, r);
      const auto b = hrmplan::circle_clearance(region, ctr, r, {false});
      REQUIRE(a.distance == Approx(b.distance).margin(1e-12));
      check_value(a.distance, brute_circle(links, ctr, r, d), err, gap);
      if (a.distance > 0) {  // witnesses realise the value
        REQUIRE((a.on_body - a.on_other).norm() == Approx(a.distance + region.half_width() * 0 + 0).margin(1e-6));
      }
      const P2 poly = random_convex(rng, ctr, r + 5);
      check_value(hrmplan::polygon_clearance(region, poly).distance, brute_polygon(links, poly, d), err, gap);
      const P2 pl = random_convex(rng, ctr, r + 5);
      check_value(hrmplan::polyline_clearance(region, pl).distance, brute_polyline(links, pl, d), err, gap);
      const auto arc = hrmplan::ArcGeometry<double>::from_angles(ctr, r + 20, uniform(rng, -3, 3), uniform(rng, -3, 3));
      check_value(hrmplan::arc_clearance(region, arc).distance, brute_arc(links, arc, d), err, gap);
    }
  }
}

TEST_CASE("one corner in float: conservative against the double brute force", "[envelope]") {
  auto rng = make_rng(52);
  const float alpha = 1.3f, L = 128.5f, d = 25.f;
  const hrmplan::CornerEnvelope<float> c(alpha, L, d);
  const auto region = hrmplan::corner_sweep(c, 1e-2f);
  double gap;
  const auto links = dense_ladder(double(alpha), double(L), 6000, gap);
  for (int q = 0; q < 200; ++q) {
    const V2 ctr(uniform(rng, -250, 150), uniform(rng, -150, 250));
    const double r = uniform(rng, 0, 60);
    const double rep = hrmplan::circle_clearance(region, hrmplan::Vec2<float>(ctr.cast<float>()), float(r)).distance;
    const double br = brute_circle(links, ctr.cast<float>().cast<double>(), double(float(r)), double(d));
    REQUIRE(rep <= br + 1e-9);
    if (br > 0) REQUIRE(rep >= br - double(region.error_bound()) - gap - 2e-2);
    if (br <= 0) REQUIRE(rep <= 0);
  }
}

TEST_CASE("link sweep of a node chain is conservative and tight for the real motion", "[envelope]") {
  auto rng = make_rng(61);
  const double L = 128.5;
  struct Case {
    P2 path;
    int links;
    double from, to;  // fractions of the tip range
    double tol = 1e-3;
  };
  std::vector<Case> cases;
  cases.push_back({make_chain(8, L, {1.3962634, 1.3962634, -0.5, 0.9, -1.5707963, 0.0}), 8, 0, 1});
  cases.push_back({make_chain(4, L, {0.7, -0.7, 1.2, 1.1}), 4, 0.13, 0.71});  // partial motion
  // Short segments: links straddle two nodes (ends on segments i-1 and i+1).
  // (Straddles that are no ladder about the lines' crossing use first-order hulls: coarser tolerance.)
  cases.push_back({make_chain(3, L, {0.6, 0.7, -0.4, 0.0}, {L, 40.0, L, L}), 3, 0, 1, 0.05});
  cases.push_back({make_chain(3, L, {0.5, -0.6, 0.5, 0.2}, {L, 25.0, 60.0, L}), 3, 0, 1, 0.05});
  cases.push_back({make_chain(3, L, {0.5, 0.6, 0.3, 0.0}, {L, 30.0, L, L}), 3, 0, 1});
  for (int r = 0; r < (hrmplan::test::kSanitized ? 1 : 3); ++r) {
    std::vector<double> defl;
    for (int i = 0; i < 6; ++i) defl.push_back(uniform(rng, -kPi / 2, kPi / 2));
    cases.push_back({make_chain(5, L, defl), 5, 0, 1});
  }
  for (size_t ci = 0; ci < cases.size(); ++ci) {
    CAPTURE(ci);
    const Case& cs = cases[ci];
    const hrmplan::FollowTheLeaderd m(cs.path, cs.links, L, hrmplan::NodeSpacing::any);
    const double a0 = m.start_arc() + cs.from * (m.end_arc() - m.start_arc());
    const double a1 = m.start_arc() + cs.to * (m.end_arc() - m.start_arc());
    const double d = 25;
    const hrmplan::LinkSweep sweep(m, d, cs.tol, a0, a1);
    CAPTURE(sweep.stats().full_corners, sweep.stats().partial_corners, sweep.stats().straddle_hulls);
    const auto& region = sweep.region();
    if (ci == 0) {
      REQUIRE(sweep.stats().straddle_hulls == 0);
      REQUIRE(sweep.stats().partial_corners == 0);
    }
    double gap;
    // Fewer instants under the sanitizers (the gap between them enters check_value's bound).
    const auto links = simulate(cs.path, cs.links, L, a0, a1, hrmplan::test::kSanitized ? 300 : 1500, gap);
    // Every link point at every simulated instant is inside the cover (one REQUIRE on the worst
    // point: a REQUIRE per point costs more than the query).
    double worst = -std::numeric_limits<double>::infinity();
    V2 worst_point = V2::Zero();
    const size_t link_stride = hrmplan::test::kSanitized ? 6 : 2;
    const int point_stride = hrmplan::test::kSanitized ? 2 : 1;
    for (size_t i = 0; i < links.size(); i += link_stride)
      for (int j = 0; j <= 6; j += point_stride) {
        const V2 p = links[i].a + (j / 6.0) * (links[i].b - links[i].a);
        const double c = hrmplan::point_clearance(region, p).distance;
        if (c > worst) worst = c, worst_point = p;
      }
    CAPTURE(worst_point.transpose());
    REQUIRE(worst <= -d + 1e-9 * L);
    for (int q = 0; q < (hrmplan::test::kSanitized ? 15 : 40); ++q) {
      const V2 lo = region.lo(), hi = region.hi();
      const V2 ctr(uniform(rng, lo.x() - 100, hi.x() + 100), uniform(rng, lo.y() - 100, hi.y() + 100));
      const double rad = uniform(rng, 0, 60);
      CAPTURE(q);
      check_value(hrmplan::circle_clearance(region, ctr, rad).distance, brute_circle(links, ctr, rad, d),
                  region.error_bound(), gap);
    }
  }
}

TEST_CASE("scene clearance picks the nearest obstacle or wall", "[envelope]") {
  auto rng = make_rng(71);
  const double L = 128.5;
  hrmplan::Scene scene;
  for (int i = 0; i < 12; ++i) scene.obstacles.push_back(hrmplan::Circle{V2(uniform(rng, 0, 900), uniform(rng, -300, 500)), 30});
  scene.obstacles.push_back(hrmplan::Polygon{random_convex(rng, V2(700, 300), 50)});
  P2 wall(2, 2);
  wall << -100, -200, 1200, -200;
  scene.walls.push_back(hrmplan::Polyline{wall});
  scene.walls.push_back(hrmplan::Arc{V2(600, 0), 700, -0.5, 1.5});
  const hrmplan::PreparedScene ps(scene);
  const P2 path = make_chain(4, L, {0.8, 0.6, -0.3});
  const hrmplan::FollowTheLeaderd m(path, 4, L, hrmplan::NodeSpacing::any);
  const hrmplan::LinkSweep sweep(m, 25, 1e-3);
  const auto res = hrmplan::scene_clearance(sweep.region(), ps);
  double best = INFINITY;
  for (const auto& s : ps.shapes()) best = std::min(best, hrmplan::shape_clearance(sweep.region(), s, {false}).distance);
  REQUIRE(res.distance == Approx(best).margin(1e-12));
  REQUIRE(res.kind != hrmplan::SceneClearance::Kind::None);
}

TEST_CASE("scene_clearance through the shape tree equals nearest_shape's scan bit for bit", "[envelope]") {
  // A scene of many shapes takes its candidates from the BoxTree; distance, shape, witnesses
  // and piece must be the scan's exactly, with and without a cutoff, also with equal shapes
  // (ties go to the first, as in the scan).
  auto rng = make_rng(83);
  const double L = 128.5;
  for (int t = 0; t < 40; ++t) {
    hrmplan::Scene scene;
    const int n = 40 + int(uniform(rng, 0, 400));
    for (int i = 0; i < n; ++i)
      scene.obstacles.push_back(hrmplan::Circle{V2(uniform(rng, -800, 1600), uniform(rng, -900, 900)), uniform(rng, 5, 40)});
    for (int i = 0; i < 5; ++i) scene.obstacles.push_back(hrmplan::Polygon{random_convex(rng, V2(uniform(rng, 0, 900), uniform(rng, -300, 300)), 40)});
    scene.obstacles.push_back(scene.obstacles[3]);  // a twin: a tie
    scene.walls.push_back(hrmplan::Arc{V2(400, 0), 1100, -0.7, 2.0});
    const hrmplan::PreparedScene ps(scene);
    REQUIRE(ps.shapes().size() >= 32);
    const P2 path = make_chain(4, L, {uniform(rng, -0.8, 0.8), uniform(rng, -0.8, 0.8), uniform(rng, -0.8, 0.8)});
    const hrmplan::FollowTheLeaderd m(path, 4, L, hrmplan::NodeSpacing::any);
    const hrmplan::LinkSweep sweep(m, 25, 1e-3);
    for (const double cutoff : {double(INFINITY), 50.0, 5.0}) {
      hrmplan::ClearanceOptions<double> o;
      o.cutoff = cutoff;
      const auto res = hrmplan::scene_clearance(sweep.region(), ps, o);
      const auto want = hrmplan::nearest_shape(sweep.region(), ps.shapes(), o);
      CAPTURE(t, cutoff, res.distance, want.distance);
      CHECK(res.distance == want.distance);
      const int idx = want.index < 0 ? -1 : (want.index < ps.obstacle_count() ? want.index : want.index - ps.obstacle_count());
      CHECK(res.index == idx);
      if (want.index >= 0) {
        CHECK(res.on_body == want.on_body);
        CHECK(res.on_other == want.on_other);
        CHECK(res.piece == want.piece);
      }
    }
  }
}

TEST_CASE("a big polygon's clearance through its edge tree equals the all-edges scan bit for bit", "[envelope]") {
  // Polygons of 64 edges or more get an edge BVH (PreparedShape::edge_tree); the clearance of a
  // sweep through it must be the scan's exactly: distance, witnesses, piece, with and without a
  // cutoff, for bodies clear of the outline, touching it and deep inside it.
  auto rng = make_rng(89);
  const double L = 128.5;
  int inside = 0, clear = 0;
  for (int t = 0; t < 60; ++t) {
    const int n = 64 + int(uniform(rng, 0, 1500));
    const V2 c(uniform(rng, 100, 700), uniform(rng, -300, 300));
    const double r0 = uniform(rng, 60, 400);
    P2 pts(n, 2);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n, r = r0 * (1 + 0.25 * std::sin(7 * a + t) + uniform(rng, -0.02, 0.02));
      pts.row(i) << c.x() + r * std::cos(a), c.y() + r * std::sin(a);
    }
    const auto tree_shape = hrmplan::PreparedShape<double>::polygon(pts);
    REQUIRE(tree_shape.edge_tree);
    auto scan_shape = tree_shape;
    scan_shape.edge_tree.reset();
    const P2 path = make_chain(4, L, {uniform(rng, -0.8, 0.8), uniform(rng, -0.8, 0.8), uniform(rng, -0.8, 0.8)});
    const hrmplan::FollowTheLeaderd m(path, 4, L, hrmplan::NodeSpacing::any);
    const hrmplan::LinkSweep sweep(m, 25, 1e-3);
    for (const double cutoff : {double(INFINITY), 40.0, 1.0}) {
      hrmplan::ClearanceOptions<double> o;
      o.cutoff = cutoff;
      const auto a = hrmplan::shape_clearance(sweep.region(), tree_shape, o);
      const auto b = hrmplan::shape_clearance(sweep.region(), scan_shape, o);
      CAPTURE(t, n, cutoff, a.distance, b.distance);
      CHECK(a.distance == b.distance);
      CHECK(a.piece == b.piece);
      if (b.piece >= 0) {
        CHECK(a.on_body == b.on_body);
        CHECK(a.on_other == b.on_other);
      }
      if (std::isinf(cutoff)) (b.distance < 0 ? inside : clear) += 1;
    }
  }
  CHECK(inside >= 5);  // both kinds of cases were met
  CHECK(clear >= 5);
}

TEST_CASE("the bundled two-pillars plan clears by about 3 mm", "[envelope]") {
  using nlohmann::json;
  std::ifstream fs(std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.scene.json"),
      fp(std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.plan.json");
  const json js = json::parse(fs), jp = json::parse(fp);
  hrmplan::Scene scene;
  for (const auto& o : js["obstacles"]) {
    if (o["type"] == "circle")
      scene.obstacles.push_back(hrmplan::Circle{V2(o["center"][0], o["center"][1]), o["radius"]});
    else {
      P2 p(Eigen::Index(o["points"].size()), 2);
      for (size_t i = 0; i < o["points"].size(); ++i) p.row(Eigen::Index(i)) << o["points"][i][0], o["points"][i][1];
      scene.obstacles.push_back(hrmplan::Polygon{p});
    }
  }
  for (const auto& w : js["walls"]) {
    if (w["type"] == "arc")
      scene.walls.push_back(hrmplan::Arc{V2(w["center"][0], w["center"][1]), w["radius"], w["start"], w["end"]});
    else {
      P2 p(Eigen::Index(w["points"].size()), 2);
      for (size_t i = 0; i < w["points"].size(); ++i) p.row(Eigen::Index(i)) << w["points"][i][0], w["points"][i][1];
      scene.walls.push_back(hrmplan::Polyline{p});
    }
  }
  P2 path(Eigen::Index(jp["path"].size()), 2);
  for (size_t i = 0; i < jp["path"].size(); ++i) path.row(Eigen::Index(i)) << jp["path"][i][0], jp["path"][i][1];
  hrmplan::PlanarRobot robot;
  robot.links = jp["robot"]["links"];
  robot.link_length = jp["robot"]["link_length"];
  robot.half_width = jp["robot"]["half_width"];
  robot.joint_limit = jp["robot"]["joint_limit"];
  const hrmplan::PreparedScene ps(scene);
  const auto res = hrmplan::chain_clearance(path, robot, ps, 1e-3);
  CAPTURE(res.distance, res.index, int(res.kind));
  REQUIRE(res.distance > 0);
  REQUIRE(res.distance == Approx(double(jp["stats"]["min_clearance"])).margin(0.05));
}

TEST_CASE("link sweep of a motion without travel is the links at rest", "[envelope]") {
  // Found by fuzz_planner: tip_from == tip_to gave an empty region (clearance +inf).
  const double L = 128.5, d = 25;
  const P2 path = make_chain(3, L, {0.7, -0.4});
  const hrmplan::FollowTheLeaderd m(path, 3, L, hrmplan::NodeSpacing::any);
  for (const double tip : {m.start_arc(), 0.5 * (m.start_arc() + m.end_arc()), m.end_arc()}) {
    CAPTURE(tip);
    const hrmplan::LinkSweep sweep(m, d, 1e-3, tip, tip);
    REQUIRE(sweep.region().pieces().size() == 3);
    std::vector<Link> rest;
    const auto arcs = m.backbone_arcs(tip);
    for (int k = 0; k < 3; ++k) rest.push_back({m.point_at(arcs[k]), m.point_at(arcs[k + 1])});
    auto rng = make_rng(71);
    for (int q = 0; q < 50; ++q) {
      const V2 ctr(uniform(rng, -200, 600), uniform(rng, -300, 300));
      const double rad = uniform(rng, 0, 60);
      REQUIRE(hrmplan::circle_clearance(sweep.region(), ctr, rad).distance == Approx(brute_circle(rest, ctr, rad, d)).margin(1e-9));
    }
  }
}

TEST_CASE("bad link sweeps are rejected with the value named", "[envelope]") {
  // (The chain checks themselves are in test_io_follow_the_leader.cpp.)
  using Catch::Contains;
  const double L = 128.5;
  const hrmplan::FollowTheLeaderd m(make_chain(2, L, {0.3}), 2, L, hrmplan::NodeSpacing::any);
  REQUIRE_THROWS_WITH(hrmplan::LinkSweep(m, 25, 1e-3, 0.0, 10.0), Contains("tip range"));
  REQUIRE_THROWS_WITH(hrmplan::LinkSweep(m, 25, 0.0), Contains("tolerance = 0"));
  REQUIRE_THROWS_WITH(hrmplan::LinkSweep(m, -1, 1e-3), Contains("half_width = -1"));
}
