// The follow-the-leader motion in space (FollowTheLeader<Scalar, 3>): a planar chain embedded at
// z = const gives the planar motion; chord queries and backbones against an independent
// brute-force search (support/ladder.hpp) on random 3-D polylines; push/pop bitwise equal to a
// chain built at once; the validity rules (spacing, deflection <= 90 degrees, undefined motion).
#include <catch2/catch.hpp>

#include "hrmplan/planning/follow_the_leader.hpp"
#include "support/ladder.hpp"
#include "support/random.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

using hrmplan::FollowTheLeader3d;
using hrmplan::FollowTheLeaderd;
using hrmplan::NodeSpacing;
using Points3 = FollowTheLeader3d::Points;
using Points2 = FollowTheLeaderd::Points;
using V3 = Eigen::Vector3d;
using hrmplan::test::uniform;

namespace {

// A unit vector perpendicular to d (|d| = 1), at a random angle about d.
V3 random_normal(std::mt19937_64& rng, const V3& d) {
  const V3 a = std::abs(d.x()) < 0.9 ? V3::UnitX() : V3::UnitY();
  const V3 e1 = (a - a.dot(d) * d).normalized(), e2 = d.cross(e1);
  const double phi = uniform(rng, -M_PI, M_PI);
  return std::cos(phi) * e1 + std::sin(phi) * e2;
}

// A random 3-D node chain: a start backbone whose first segment is horizontal, bends of up to
// max_defl about random axes, `extra` tip nodes; plan spacing (L, the last in (0.05 L, L]) or any
// spacing (later segments of random lengths).
Points3 random_path3(std::mt19937_64& rng, int links, double L, int extra, double max_defl, bool any) {
  Points3 p(links + 1 + extra, 3);
  p.row(0) << uniform(rng, -100, 100), uniform(rng, -100, 100), uniform(rng, -50, 50);
  const double h = uniform(rng, -M_PI, M_PI);
  V3 d(std::cos(h), std::sin(h), 0.0);
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1) {
      const double t = uniform(rng, 0.0, max_defl);
      d = (std::cos(t) * d + std::sin(t) * random_normal(rng, d)).normalized();
    }
    double len = L;
    if (i > links && any) len = L * uniform(rng, 0.05, 1.0);
    if (i == p.rows() - 1 && extra > 0 && !any) len = L * uniform(rng, 0.05, 1.0);
    p.row(i) = p.row(i - 1) + len * d.transpose();
  }
  return p;
}

// A random planar chain (as in test_io_follow_the_leader.cpp).
Points2 random_path2(std::mt19937_64& rng, int links, double L, int extra, double max_defl, bool any) {
  Points2 p(links + 1 + extra, 2);
  p.row(0) << uniform(rng, -100, 100), uniform(rng, -100, 100);
  double theta = uniform(rng, -M_PI, M_PI);
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1) theta += uniform(rng, -max_defl, max_defl);
    double len = L;
    if (i > links && any) len = L * uniform(rng, 0.05, 1.0);
    if (i == p.rows() - 1 && extra > 0 && !any) len = L * uniform(rng, 0.05, 1.0);
    p.row(i) = p.row(i - 1) + len * Eigen::RowVector2d(std::cos(theta), std::sin(theta));
  }
  return p;
}

Points3 embed(const Points2& p, double z) {
  Points3 q(p.rows(), 3);
  q.leftCols(2) = p;
  q.col(2).setConstant(z);
  return q;
}

}  // namespace

TEST_CASE("follow-the-leader 3-D: a planar chain embedded at z = const gives the planar motion", "[follow_the_leader3]") {
  auto rng = hrmplan::test::make_rng(3101);
  const double L = 128.5;
  const int chains = hrmplan::test::kSanitized ? 6 : 40;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const int links = 2 + c % 7;
    const bool any = c % 2 == 1;
    const NodeSpacing spacing = any ? NodeSpacing::any : NodeSpacing::plan;
    const Points2 p2 = random_path2(rng, links, L, 6, 1.5, any);
    const double z = uniform(rng, -500, 500);
    const FollowTheLeaderd m2(p2, links, L, spacing);
    const FollowTheLeader3d m3(embed(p2, z), links, L, spacing);
    const double tol = 1e-12 * L;
    REQUIRE(m3.length() == Approx(m2.length()).margin(tol));
    REQUIRE(m3.start_arc() == Approx(m2.start_arc()).margin(tol));
    for (int i = 0; i < m2.nodes(); ++i) {
      REQUIRE(m3.node_arc(i) == Approx(m2.node_arc(i)).margin(tol));
      // The unsigned 3-D deflection is the planar one's magnitude.
      REQUIRE(m3.deflection(i) == Approx(std::abs(m2.deflection(i))).margin(1e-12));
    }
    REQUIRE((m3.node_deflections() - m2.node_deflections()).cwiseAbs().maxCoeff() <= 1e-12);
    for (int q = 0; q <= 40; ++q) {
      const double s = m2.length() * q / 40.0;
      CAPTURE(s);
      Points2 b2;
      try {
        b2 = m2.backbone(s);
      } catch (const hrmplan::InvalidArgument&) {
        // Undefined in the plane (a point before path[0]): undefined in space too.
        REQUIRE_THROWS_AS(m3.backbone(s), hrmplan::InvalidArgument);
        continue;
      }
      const Points3 b3 = m3.backbone(s);
      REQUIRE((b3.leftCols(2) - b2).cwiseAbs().maxCoeff() <= tol);
      REQUIRE((b3.col(2).array() == z).all());
      REQUIRE((m3.base(s) - m2.base(s)).cwiseAbs().maxCoeff() <= 1e-12);
      const double x = m2.start_arc() + s;
      REQUIRE((m3.backbone_arcs(x) - m2.backbone_arcs(x)).cwiseAbs().maxCoeff() <= tol);
      REQUIRE(m3.chord_ahead(x - L) == Approx(m2.chord_ahead(x - L)).margin(tol));
      double a2 = 0, a3 = 0;
      Eigen::Vector2d p2pt;
      Eigen::Vector3d p3pt;
      const bool ok2 = m2.chord_behind_point(x, a2, p2pt), ok3 = m3.chord_behind_point(x, a3, p3pt);
      REQUIRE(ok2 == ok3);
      if (ok2) {
        REQUIRE(a3 == Approx(a2).margin(tol));
        REQUIRE((p3pt.head<2>() - p2pt).cwiseAbs().maxCoeff() <= tol);
        REQUIRE(p3pt.z() == z);
      }
    }
    const auto f2 = m2.frame_s(), f3 = m3.frame_s();
    REQUIRE(f2.size() == f3.size());
    REQUIRE((f2 - f3).cwiseAbs().maxCoeff() <= tol);
  }
  // The same validity verdicts: a deflection above 90 degrees, a bad start spacing.
  const Points2 bent = hrmplan::test::make_chain(2, L, {1.7});
  CHECK_THROWS_WITH(FollowTheLeader3d(embed(bent, 3.0), 2, L), Catch::Contains("path[2]: node deflection 1.7"));
  Points2 bad = hrmplan::test::make_chain(3, L, {0.1});
  bad(2, 0) += 0.01 * L;
  CHECK(FollowTheLeaderd::check_path(bad, 3, L) != "");
  CHECK(FollowTheLeader3d::check_path(embed(bad, 3.0), 3, L) != "");
}

TEST_CASE("follow-the-leader 3-D: chord queries and backbones match a brute-force search on random polylines",
          "[follow_the_leader3]") {
  auto rng = hrmplan::test::make_rng(3102);
  const double L = 128.5;
  const int chains = hrmplan::test::kSanitized ? 4 : 24;
  int compared = 0, undefined = 0;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const int links = 2 + c % 7;
    const bool any = c % 2 == 1;
    const Points3 path = random_path3(rng, links, L, 8, 1.45, any);
    const FollowTheLeader3d m(path, links, L, any ? NodeSpacing::any : NodeSpacing::plan);
    const hrmplan::test::BrutePolylineT<3> brute(path);
    const double tol = 1e-7 * L;
    for (int q = 0; q < 60; ++q) {
      const double x = uniform(rng, 0.0, m.end_arc());
      CAPTURE(x);
      // Behind: the brute-force first crossing walking backwards; before 0 means undefined,
      // except within the (links+1) 1e-6 L slack at path[0].
      const double b = brute.behind(x, L, L / 4096);
      if (b < -1e-4 * L) {
        REQUIRE_THROWS_AS(m.chord_behind(x), hrmplan::InvalidArgument);
        double arc = 0;
        V3 pt;
        REQUIRE(!m.chord_behind_point(x, arc, pt));
        ++undefined;
      } else if (b > 1e-4 * L) {
        const double a = m.chord_behind(x);
        REQUIRE(a == Approx(b).margin(tol));
        REQUIRE((m.point_at(a) - m.point_at(x)).norm() == Approx(L).margin(1e-9 * L));
        double arc = 0;
        V3 pt;
        REQUIRE(m.chord_behind_point(x, arc, pt));
        REQUIRE(arc == a);
        REQUIRE((pt.array() == m.point_at(a).array()).all());
        ++compared;
      }
      // Ahead: first crossing walking forwards up to the last node.
      const double f = brute.ahead(x, L, L / 4096);
      const double g = m.chord_ahead(x);
      if (std::isinf(f)) {
        // None up to the last node (or tangent within the scan step): the motion says +inf.
        if (!std::isinf(g)) REQUIRE(g >= m.end_arc() - 1e-6 * L);
      } else {
        REQUIRE(g == Approx(f).margin(tol));
      }
      REQUIRE((m.point_at(x) - brute.at(x)).norm() <= 1e-12 * L);
    }
    // Backbones at many tip positions against the brute-force chain of chord searches.
    for (int q = 0; q <= 30; ++q) {
      const double s = m.length() * q / 30.0;
      CAPTURE(s);
      Points3 bb;
      try {
        bb = m.backbone(s);
      } catch (const hrmplan::InvalidArgument&) {
        continue;  // undefined: the brute-force behind() check above covers these
      }
      const auto ref = brute.backbone(m.start_arc() + s, links, L);
      for (int j = 0; j <= links; ++j) {
        REQUIRE((bb.row(j).transpose() - ref[size_t(j)]).norm() <= 1e-6 * L);
        if (j < links) REQUIRE((bb.row(j + 1) - bb.row(j)).norm() == Approx(L).margin(1e-9 * L));
      }
      // Base heading: atan2 of the xy of the segment the base point lies on.
      const auto pos = m.positions(s);
      const int seg = pos[0].segment;
      const V3 base = m.base(s);
      REQUIRE(base[2] == std::atan2(path(seg + 1, 1) - path(seg, 1), path(seg + 1, 0) - path(seg, 0)));
      REQUIRE(base[0] == bb(0, 0));
      REQUIRE(base[1] == bb(0, 1));
    }
  }
  CHECK(compared > (hrmplan::test::kSanitized ? 100 : 500));  // 4 of 24 chains under the sanitizers
  INFO("undefined chord queries: " << undefined);
}

TEST_CASE("follow-the-leader 3-D: push_node/pop_node equal a chain built at once, bitwise", "[follow_the_leader3]") {
  auto rng = hrmplan::test::make_rng(3103);
  const double L = 128.5;
  auto same = [&](const FollowTheLeader3d& a, const FollowTheLeader3d& b) {
    REQUIRE(a.nodes() == b.nodes());
    REQUIRE((a.path().array() == b.path().array()).all());
    REQUIRE(a.length() == b.length());
    for (int i = 0; i < a.nodes(); ++i) {
      REQUIRE(a.node_arc(i) == b.node_arc(i));
      REQUIRE(a.deflection(i) == b.deflection(i));
      if (i + 1 < a.nodes()) REQUIRE((a.direction(i).array() == b.direction(i).array()).all());
    }
    REQUIRE((a.node_deflections().array() == b.node_deflections().array()).all());
    for (int q = 0; q <= 8; ++q) {
      const double s = a.length() * q / 8.0;
      REQUIRE((a.backbone(s).array() == b.backbone(s).array()).all());
      REQUIRE((a.base(s).array() == b.base(s).array()).all());
      REQUIRE((a.backbone_arcs(a.start_arc() + s).array() == b.backbone_arcs(b.start_arc() + s).array()).all());
      const double x = a.start_arc() + s;
      REQUIRE(a.chord_ahead(x - L) == b.chord_ahead(x - L));
    }
  };
  for (int trial = 0; trial < 24; ++trial) {
    CAPTURE(trial);
    const int links = 2 + trial % 7;
    const bool any = trial % 2 == 1;
    const NodeSpacing spacing = any ? NodeSpacing::any : NodeSpacing::plan;
    const Points3 path = random_path3(rng, links, L, 6, 1.5, any);
    FollowTheLeader3d m(path.topRows(links + 1), links, L, spacing);
    for (Eigen::Index k = links + 1; k < path.rows(); ++k) {
      m.push_node(path.row(k).transpose());
      same(m, FollowTheLeader3d(path.topRows(k + 1), links, L, spacing));
    }
    for (Eigen::Index k = path.rows() - 1; k > links; --k) {
      m.pop_node();
      same(m, FollowTheLeader3d(path.topRows(k), links, L, spacing));
    }
    CHECK_THROWS_WITH(m.pop_node(), Catch::Contains("only the start backbone"));
  }
}

TEST_CASE("follow-the-leader 3-D: validity rules and messages", "[follow_the_leader3]") {
  using Catch::Contains;
  const double L = 2.0;
  Points3 p(5, 3);
  p << 0, 0, 1, L, 0, 1, 2 * L, 0, 1, 2 * L, 0, 1 + L, 2 * L, L, 1 + L;  // two 90-degree bends out of plane
  const FollowTheLeader3d m(p, 2, L);
  CHECK(m.deflection(2) == Approx(M_PI / 2));
  CHECK(m.deflection(3) == Approx(M_PI / 2));
  CHECK(m.deflection(0) == 0.0);
  // Unsigned: a bend up and a bend down of the same angle give the same deflection.
  Points3 up(4, 3), down(4, 3);
  up << 0, 0, 0, L, 0, 0, 2 * L, 0, 0, 2 * L + L * std::cos(0.7), 0, L * std::sin(0.7);
  down = up;
  down(3, 2) = -down(3, 2);
  CHECK(FollowTheLeader3d(up, 2, L).deflection(2) == Approx(0.7).epsilon(1e-14));
  CHECK(FollowTheLeader3d(up, 2, L).deflection(2) == FollowTheLeader3d(down, 2, L).deflection(2));
  // Above 90 degrees: rejected naming the node.
  Points3 back = up;
  back.row(3) << 2 * L + L * std::cos(1.7), 0, L * std::sin(1.7);
  CHECK_THROWS_WITH(FollowTheLeader3d(back, 2, L), Contains("path[2]: node deflection 1.7"));
  Points3 nanp = up;
  nanp(1, 2) = NAN;
  CHECK_THROWS_WITH(FollowTheLeader3d(nanp, 2, L), Contains("path[1] is not finite: [2, 0, nan]"));
  Points3 far = up;
  far(3, 2) = 1e80;
  CHECK_THAT(FollowTheLeader3d::check_path(far, 2, L), Contains(", 0, 1e+80] is outside the valid range"));
  Points3 gap = up;
  gap(1, 2) += 0.01;
  CHECK_THROWS_WITH(FollowTheLeader3d(gap, 2, L), Contains("path[0] -> path[1]: consecutive nodes must be link_length"));
  FollowTheLeader3d g(up.topRows(3), 2, L);
  CHECK_THROWS_WITH(g.push_node(V3(2 * L, 0, 0)), Contains("path[2] -> path[3]: the last segment must be in (0, link_length"));
  CHECK_THROWS_WITH(g.push_node(V3(NAN, 0, 0)), Contains("path[3] = [nan, 0, 0]: expected a finite point"));
  CHECK_THROWS_WITH(g.push_node(back.row(3).transpose()), Contains("path[2]: node deflection 1.7"));
  CHECK(g.nodes() == 3);
  // Undefined motion: the point one link behind an arc within L of path[0] lies before it.
  CHECK_THROWS_WITH(m.chord_behind(0.5 * L), Contains("would lie before path[0] (by 1"));
  CHECK_THROWS_WITH(m.backbone_arcs(NAN), Contains("expected a finite arc length"));
  // The float motion follows the double one.
  auto rng = hrmplan::test::make_rng(3104);
  const Points3 r = random_path3(rng, 6, 128.5, 6, 1.2, false);
  const FollowTheLeader3d md(r, 6, 128.5);
  const hrmplan::FollowTheLeader3f mff(r.cast<float>(), 6, 128.5f);
  for (int q = 0; q <= 20; ++q) {
    const double s = md.length() * q / 20.0;
    CHECK((mff.backbone(float(s)).cast<double>() - md.backbone(s)).cwiseAbs().maxCoeff() <= 1e-3 * 128.5);
  }
}
