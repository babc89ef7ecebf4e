// The follow-the-leader motion: against the example plan's frames, against brute-force
// properties of the definition in formats.md, and (arc positions, any node spacing) against an
// independent bisection simulation (support/ladder.hpp).
#include <catch2/catch.hpp>

#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/plan.hpp"
#include "support/ladder.hpp"
#include "support/random.hpp"

#include <cmath>
#include <vector>

using hrmplan::FollowTheLeaderd;
using Points = FollowTheLeaderd::Points;
using hrmplan::NodeSpacing;
using hrmplan::test::BrutePolyline;
using hrmplan::test::make_chain;
using V2 = Eigen::Vector2d;

namespace {

const std::string kPlanPath = std::string(HRMPLAN_TEST_DATA_DIR) + "/two-pillars.plan.json";

// A random valid node chain: a start backbone with random bends, then `extra` tip nodes with
// deflections up to max_defl, and a last segment of random length in (0, L].
Points random_path(std::mt19937_64& rng, int links, double L, int extra, double max_defl) {
  Points p(links + 1 + extra, 2);
  p.row(0) << hrmplan::test::uniform(rng, -100, 100), hrmplan::test::uniform(rng, -100, 100);
  double theta = hrmplan::test::uniform(rng, -M_PI, M_PI);
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1) theta += hrmplan::test::uniform(rng, -max_defl, max_defl);
    double len = L;
    if (i == p.rows() - 1 && extra > 0) len = L * hrmplan::test::uniform(rng, 0.05, 1.0);
    p.row(i) = p.row(i - 1) + len * Eigen::RowVector2d(std::cos(theta), std::sin(theta));
  }
  return p;
}

// Polyline arc length of the point q, which must lie on the polyline (distance <= tol), taking
// the first segment (from the start) it lies on at or after `from_s`... simplified: the
// segment of least distance, ties to the later one.
double distance_to_polyline(const Points& path, const Eigen::Vector2d& q, double* arc = nullptr) {
  double best = INFINITY, best_arc = 0, acc = 0;
  for (Eigen::Index i = 0; i + 1 < path.rows(); ++i) {
    const Eigen::Vector2d a = path.row(i).transpose(), b = path.row(i + 1).transpose();
    const Eigen::Vector2d d = b - a;
    const double t = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (a + t * d - q).norm();
    if (dist <= best + 1e-12) {
      best = std::min(best, dist);
      best_arc = acc + t * d.norm();
    }
    acc += d.norm();
  }
  if (arc) *arc = best_arc;
  return best;
}

}  // namespace

TEST_CASE("follow-the-leader reproduces the example plan's frames", "[io][follow_the_leader]") {
  const hrmplan::Plan plan = hrmplan::read_plan(kPlanPath);
  const double L = plan.robot.link_length;
  const FollowTheLeaderd m(plan.path, plan.robot.links, L);
  REQUIRE(plan.frames.size() == 15);
  for (std::size_t i = 0; i < plan.frames.size(); ++i) {
    const auto& f = plan.frames[i];
    CAPTURE(i, f.s);
    Points bb;
    FollowTheLeaderd::Vector3 base;
    FollowTheLeaderd::VectorX q;
    m.state(f.s, bb, base, q);
    CHECK((bb - f.backbone).cwiseAbs().maxCoeff() < 1e-4 * L);
    CHECK((base - f.base).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((q - f.joints).cwiseAbs().maxCoeff() < 1e-6);
  }
  // The frame sampling is the example's: every half link plus the end.
  const auto s = m.frame_s();
  REQUIRE(s.size() == 15);
  for (Eigen::Index i = 0; i < s.size(); ++i) CHECK(s[i] == Approx(plan.frames[std::size_t(i)].s).margin(1e-5));
  const auto frames = hrmplan::plan_frames(plan.path, plan.robot.links, L);
  REQUIRE(frames.size() == 15);
  CHECK((frames.back().backbone - plan.frames.back().backbone).cwiseAbs().maxCoeff() < 1e-4 * L);
}

TEST_CASE("follow-the-leader: brute-force properties on random chains", "[io][follow_the_leader]") {
  auto rng = hrmplan::test::make_rng(71);
  for (int trial = 0; trial < 60; ++trial) {
    const int links = 2 + int(rng() % 8);
    const double L = hrmplan::test::uniform(rng, 0.1, 200.0);
    const int extra = int(rng() % 10);
    const double max_defl = (trial % 3 == 0) ? M_PI / 2 : hrmplan::test::uniform(rng, 0.1, 1.5);
    const Points path = random_path(rng, links, L, extra, max_defl);
    CAPTURE(trial, links, L, extra);
    const FollowTheLeaderd m(path, links, L);
    const int n = 40;
    std::vector<double> prev_arc(std::size_t(links + 1), -INFINITY);
    for (int k = 0; k <= n; ++k) {
      const double s = m.length() * k / n;
      const Points bb = m.backbone(s);
      std::vector<double> arc(std::size_t(links + 1));
      for (int j = 0; j <= links; ++j) {
        // On the polyline.
        CHECK(distance_to_polyline(path, bb.row(j).transpose(), &arc[std::size_t(j)]) < 1e-9 * L);
        // Exactly one link length (chord) from its successor.
        if (j < links) CHECK(std::abs((bb.row(j + 1) - bb.row(j)).norm() - L) < 1e-9 * L);
      }
      // The tip is at arc length s beyond path[links].
      CHECK(arc[std::size_t(links)] == Approx(m.node_s(links) + s + (k == 0 ? 0 : 0) + [&] {
              double a = 0;
              for (int i = 0; i < links; ++i) a += (path.row(i + 1) - path.row(i)).norm();
              return a;
            }()).margin(1e-9 * L));
      // The search is the first crossing walking backwards: every polyline point between a
      // backbone point and its successor is within L of the successor.
      const auto pos = m.positions(s);
      for (int j = 0; j < links; ++j) {
        const Eigen::Vector2d succ = bb.row(j + 1).transpose();
        for (int seg = pos[std::size_t(j)].segment; seg <= pos[std::size_t(j + 1)].segment; ++seg) {
          const double u0 = seg == pos[std::size_t(j)].segment ? pos[std::size_t(j)].u : 0.0;
          const double u1 = seg == pos[std::size_t(j + 1)].segment ? pos[std::size_t(j + 1)].u : 1.0;
          for (int t = 0; t <= 20; ++t) {
            const double u = u0 + (u1 - u0) * t / 20.0;
            const Eigen::Vector2d x = (path.row(seg) + u * (path.row(seg + 1) - path.row(seg))).transpose();
            CHECK((x - succ).norm() <= L * (1 + 1e-9));
          }
        }
      }
      // Points move forward along the path and continuously in s.
      for (int j = 0; j <= links; ++j) CHECK(arc[std::size_t(j)] >= prev_arc[std::size_t(j)] - 1e-9 * L);
      prev_arc = arc;
      // Continuity: a tiny step of the tip moves every point a little (not Lipschitz: at a
      // 90 degree corner the trailing end moves like a sliding ladder's, as the square root).
      if (s + 1e-9 * L <= m.length()) CHECK((m.backbone(s + 1e-9 * L) - bb).rowwise().norm().maxCoeff() < 1e-2 * L);
    }
    // With the tip on node k, the backbone is the nodes k-links ... k.
    // (The last node only when the last segment is a full link.)
    const bool full_last = std::abs((path.row(path.rows() - 1) - path.row(path.rows() - 2)).norm() - L) < 1e-9 * L;
    for (int node = links; node < path.rows() - (full_last ? 0 : 1); ++node) {
      const Points bb = m.backbone(m.node_s(node));
      CHECK((bb - path.middleRows(node - links, links + 1)).cwiseAbs().maxCoeff() < 1e-6 * L);
    }
  }
}

TEST_CASE("follow-the-leader: joints and base pose", "[io][follow_the_leader]") {
  // An L-shaped path: straight start along +x, a 90 degree left turn at the tip.
  const int links = 3;
  const double L = 2.0;
  Points path(6, 2);
  path << 0, 0, 2, 0, 4, 0, 6, 0, 6, 2, 6, 4;
  const FollowTheLeaderd m(path, links, L);
  CHECK(m.length() == Approx(4.0));
  CHECK(m.node_deflections()[2] == Approx(M_PI / 2));
  // Tip at (6, 1): the last link's chord from there back to the x axis: (6 - sqrt(3), 0).
  const auto q = m.joints(1.0);
  const auto bb = m.backbone(1.0);
  CHECK(bb(2, 0) == Approx(6 - std::sqrt(3.0)));
  CHECK(bb(2, 1) == Approx(0.0).margin(1e-12));
  CHECK(q[0] == Approx(0.0).margin(1e-12));
  CHECK(q[1] == Approx(0.0).margin(1e-12));
  CHECK(q[2] == Approx(std::atan2(1.0, std::sqrt(3.0))));
  // At the end the base is at (6, 0): on the node, so on the segment that leaves it (heading +y);
  // the first joint is then measured from +y to link 1, which points along +y too.
  const auto base = m.base(m.length());
  CHECK(base[0] == Approx(6.0 - 2.0).margin(1e-9));
  const auto end_bb = m.backbone(m.length());
  CHECK((end_bb.row(3) - path.row(5)).norm() < 1e-12);
  // A clockwise bend is negative.
  Points mirror = path;
  mirror.col(1) *= -1.0;
  CHECK(FollowTheLeaderd(mirror, links, L).joints(1.0)[2] == Approx(-q[2]));
  // planar_backbone inverts planar_joints.
  const auto back = hrmplan::planar_backbone<double>(bb.row(0).transpose(), base[2] * 0.0, q, L);
  CHECK((back - bb).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("follow-the-leader rejects bad chains with clear errors", "[io][follow_the_leader]") {
  Points straight(5, 2);
  straight << 0, 0, 1, 0, 2, 0, 3, 0, 4, 0;
  CHECK_NOTHROW(FollowTheLeaderd(straight, 3, 1.0));
  CHECK_THROWS_WITH(FollowTheLeaderd(straight, 1, 1.0), Catch::Contains("links must be >= 2, got 1"));
  CHECK_THROWS_WITH(FollowTheLeaderd(straight, 3, 0.0), Catch::Contains("link_length must be a finite number > 0"));
  CHECK_THROWS_WITH(FollowTheLeaderd(straight.topRows(3), 3, 1.0), Catch::Contains("path needs at least links+1 = 4 points"));
  Points bad = straight;
  bad(2, 0) = 2.1;
  CHECK_THROWS_WITH(FollowTheLeaderd(bad, 3, 1.0), Catch::Contains("path[1] -> path[2]: consecutive nodes must be link_length"));
  bad = straight;
  bad(4, 0) = 3.5;  // a shorter last tip segment is fine
  CHECK_NOTHROW(FollowTheLeaderd(bad, 3, 1.0));
  bad(4, 0) = 3.0;
  CHECK_THROWS_WITH(FollowTheLeaderd(bad, 3, 1.0), Catch::Contains("the last segment must be in (0, link_length"));
  bad = straight;
  bad(4, 0) = 3.0 + std::cos(1.7);
  bad(4, 1) = std::sin(1.7);
  CHECK_THROWS_WITH(FollowTheLeaderd(bad, 3, 1.0), Catch::Contains("path[3]: node deflection 1.7"));
  bad(4, 0) = 3.0 + std::cos(M_PI / 2);
  bad(4, 1) = 1.0;
  CHECK_NOTHROW(FollowTheLeaderd(bad, 3, 1.0));  // exactly 90 degrees is allowed
  bad(1, 0) = NAN;
  CHECK_THROWS_WITH(FollowTheLeaderd(bad, 3, 1.0), Catch::Contains("path[1] is not finite"));
  const FollowTheLeaderd m(straight, 3, 1.0);
  CHECK_THROWS_WITH(m.backbone(1.5), Catch::Contains("s must be in [0, 1]"));
  CHECK_THROWS_WITH(m.backbone(-0.1), Catch::Contains("s must be in [0, 1]"));
  CHECK_THROWS_WITH(m.backbone(NAN), Catch::Contains("s must be in"));
  CHECK_THROWS_AS(hrmplan::plan_frames(bad, 3, 1.0), hrmplan::InvalidArgument);
}

TEST_CASE("follow-the-leader: a chain that never moves has one frame", "[io][follow_the_leader]") {
  Points p(4, 2);
  p << 0, 0, 1, 0, 2, 0, 3, 0;
  const FollowTheLeaderd m(p, 3, 1.0);
  CHECK(m.length() == 0.0);
  CHECK(m.frame_s().size() == 1);
  CHECK((m.backbone(0.0) - p).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("follow-the-leader in float agrees with double", "[io][follow_the_leader]") {
  const hrmplan::Plan plan = hrmplan::read_plan(kPlanPath);
  const hrmplan::FollowTheLeaderf mf(plan.path.cast<float>(), plan.robot.links, float(plan.robot.link_length));
  const FollowTheLeaderd md(plan.path, plan.robot.links, plan.robot.link_length);
  for (double s = 0; s <= md.length(); s += 17.0)
    CHECK((mf.backbone(float(s)).cast<double>() - md.backbone(s)).cwiseAbs().maxCoeff() < 1e-3 * plan.robot.link_length);
}

TEST_CASE("follow-the-leader: closed-form backbones match an independent simulation", "[follow_the_leader]") {
  const double L = 128.5;
  const Points path = make_chain(8, L, {1.0, -1.5, 1.5707963, 0.3, -0.2, 0.0, 1.2});
  const FollowTheLeaderd m(path, 8, L, NodeSpacing::any);
  const BrutePolyline pl(path);
  for (int s = 0; s <= 200; ++s) {
    const double tip = m.start_arc() + (m.end_arc() - m.start_arc()) * s / 200;
    CAPTURE(s, tip);
    const auto a = m.backbone(tip - m.start_arc());
    const auto arcs = m.backbone_arcs(tip);
    const auto b = pl.backbone(tip, 8, L);
    // (Near a 90 degree corner the chord search is ill-conditioned: a rounding-level change of
    // one backbone point moves the next by ~sqrt(eps) L; both searches agree to 1e-6 L.)
    for (int k = 0; k <= 8; ++k) {
      REQUIRE((a.row(k).transpose() - b[size_t(k)]).norm() <= 1e-6 * L);
      // The arc form (what LinkSweep uses) is the same search without positions()' 1e-9 node
      // snap, which the 90 degree corner can amplify to ~sqrt(1e-9) L: compare it to the truth.
      REQUIRE((m.point_at(arcs[k]) - b[size_t(k)]).norm() <= 1e-6 * L);
    }
    for (int k = 0; k < 8; ++k) REQUIRE((a.row(k + 1) - a.row(k)).norm() == Approx(L).epsilon(1e-12));
  }
  // Two 80 degree corners one link apart: the joint between the links spanning them bends
  // more than either node deflection mid-slide (method-notes: about 101 degrees).
  const Points two = make_chain(3, L, {1.3962634, 1.3962634, 0, 0});
  const FollowTheLeaderd m2(two, 3, L, NodeSpacing::any);
  double worst = 0;
  for (int s = 0; s <= 2000; ++s) {
    const auto bb = m2.backbone(m2.length() * s / 2000);
    for (int k = 1; k < 3; ++k) {
      const V2 a = (bb.row(k) - bb.row(k - 1)).transpose(), b = (bb.row(k + 1) - bb.row(k)).transpose();
      worst = std::max(worst, std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))));
    }
  }
  REQUIRE(worst * 180 / M_PI == Approx(101).margin(1.0));
}

TEST_CASE("follow-the-leader: arc queries on chains with short segments", "[follow_the_leader]") {
  auto rng = hrmplan::test::make_rng(73);
  const double L = 128.5;
  // Short segments: links straddle nodes (NodeSpacing::any); the plan rule rejects them.
  const Points path = make_chain(3, L, {0.5, -0.6, 0.5, 0.2, -0.9}, {L, 25.0, 60.0, L, 40.0});
  CHECK_THROWS_WITH(FollowTheLeaderd(path, 3, L), Catch::Contains("path[4] -> path[5]: consecutive nodes must be"));
  const FollowTheLeaderd m(path, 3, L, NodeSpacing::any);
  const BrutePolyline pl(path);
  REQUIRE(m.nodes() == path.rows());
  REQUIRE(m.start_arc() == Approx(3 * L));
  REQUIRE(m.end_arc() - m.start_arc() == Approx(m.length()));
  for (int i = 0; i < m.nodes(); ++i) {
    CHECK(m.node_arc(i) == Approx(pl.arc[size_t(i)]).margin(1e-12 * L));
    CHECK((m.point_at(m.node_arc(i)) - path.row(i).transpose()).norm() <= 1e-12 * L);
  }
  const auto abs_defl = m.node_deflections();
  for (int i = 1; i + 1 < m.nodes(); ++i) {
    CHECK(std::abs(m.deflection(i)) == Approx(abs_defl[i - 1]).margin(1e-15));
    // Signed: the direction of segment i is that of segment i-1 turned by the deflection.
    const double h = std::atan2(m.direction(i - 1).y(), m.direction(i - 1).x()) + m.deflection(i);
    CHECK((m.direction(i) - V2(std::cos(h), std::sin(h))).norm() <= 1e-12);
  }
  CHECK(m.deflection(0) == 0.0);
  CHECK(m.deflection(m.nodes() - 1) == 0.0);
  for (int q = 0; q < 300; ++q) {
    const double x = hrmplan::test::uniform(rng, L, m.end_arc());
    CAPTURE(q, x);
    // chord_behind: one link back, the first such point (the bisection scan), on the polyline.
    const double b = m.chord_behind(x);
    CHECK(b <= x);
    CHECK((m.point_at(b) - m.point_at(x)).norm() == Approx(L).epsilon(1e-12));
    CHECK(b == Approx(pl.behind(x, L)).margin(1e-7 * L));
    // chord_ahead inverts it wherever the point ahead exists on the path.
    const double f = m.chord_ahead(b);
    CHECK(f == Approx(x).margin(1e-9 * L));
    const double a = m.chord_ahead(x);
    if (std::isfinite(a)) {
      CHECK(a >= x);
      CHECK((m.point_at(a) - m.point_at(x)).norm() == Approx(L).epsilon(1e-12));
      CHECK(m.chord_behind(a) == Approx(x).margin(1e-9 * L));
    } else {
      CHECK((path.row(path.rows() - 1).transpose() - m.point_at(x)).norm() < L);
    }
    CHECK(m.segment_at(x) == std::clamp(int(std::upper_bound(pl.arc.begin(), pl.arc.end(), x) - pl.arc.begin()) - 1, 0,
                                        int(path.rows()) - 2));
  }
  // Before path[0] the motion is undefined; non-finite arcs are refused.
  CHECK_THROWS_WITH(m.chord_behind(0.5 * L), Catch::Contains("would lie before path[0] (by 64.25"));
  CHECK_THROWS_WITH(m.chord_behind(-1.0), Catch::Contains("would lie before path[0]"));
  CHECK_THROWS_WITH(m.chord_behind(NAN), Catch::Contains("expected a finite arc length"));
  CHECK_THROWS_WITH(m.backbone_arcs(INFINITY), Catch::Contains("tip arc = inf"));
}

TEST_CASE("follow-the-leader: node spacings short by 1e-6 still give the start backbone", "[follow_the_leader]") {
  // Every segment 0.9e-6 relative short (valid by formats.md): each backbone point inherits its
  // successor's offset, so at s = 0 the base is searched ~7e-6 L short of path[0]; it must be
  // taken as path[0], not reported as "before path[0]".
  const int links = 8;
  const double L = 128.5, len = L * (1 - 0.9e-6);
  Points path(links + 3, 2);
  for (Eigen::Index i = 0; i < path.rows(); ++i) path.row(i) << len * double(i), 0.0;
  const FollowTheLeaderd m(path, links, L);
  const Points bb = m.backbone(0.0);
  CHECK((bb - path.topRows(links + 1)).cwiseAbs().maxCoeff() < 1e-5 * L);
  CHECK((bb.row(0) - path.row(0)).norm() == 0.0);
  CHECK_NOTHROW(hrmplan::plan_frames(path, links, L));
}

TEST_CASE("follow-the-leader: bad general chains are rejected with the place named", "[follow_the_leader]") {
  using Catch::Contains;
  const double L = 128.5;
  REQUIRE_THROWS_WITH(FollowTheLeaderd(make_chain(2, L, {1.7}), 2, L, NodeSpacing::any), Contains("path[2]: node deflection"));
  REQUIRE_THROWS_WITH(FollowTheLeaderd(make_chain(2, L, {1.2}), 2, L, NodeSpacing::any, 1.0), Contains("exceeds the limit 1"));
  REQUIRE_THROWS_WITH(FollowTheLeaderd(make_chain(2, L, {0.2}), 2, L, NodeSpacing::any, 1.6), Contains("max_deflection = 1.6"));
  Points bad = make_chain(2, L, {0.1});
  bad(1, 0) += 1;
  REQUIRE_THROWS_WITH(FollowTheLeaderd(bad, 2, L, NodeSpacing::any), Contains("start backbone"));
  REQUIRE_THROWS_WITH(FollowTheLeaderd(make_chain(2, L, {}), 3, L, NodeSpacing::any), Contains("at least links + 1"));
  Points nanp = make_chain(2, L, {0.1});
  nanp(3, 1) = NAN;
  REQUIRE_THROWS_WITH(FollowTheLeaderd(nanp, 2, L, NodeSpacing::any), Contains("path[3]"));
  REQUIRE_THROWS_WITH(FollowTheLeaderd(make_chain(2, L, {0.1, 0.2}, {L, 0.0}), 2, L, NodeSpacing::any),
                      Contains("path[3] -> path[4]: the nodes coincide"));
}

TEST_CASE("follow-the-leader: a chain grown by push_node and shrunk by pop_node equals the chain built at once", "[follow_the_leader]") {
  auto rng = hrmplan::test::make_rng(74);
  const double L = 128.5;
  // Every query of the grown chain is bitwise that of the chain built from the same prefix.
  auto same = [&](const FollowTheLeaderd& a, const FollowTheLeaderd& b) {
    REQUIRE(a.nodes() == b.nodes());
    REQUIRE((a.path().array() == b.path().array()).all());
    REQUIRE(a.length() == b.length());
    for (int i = 0; i < a.nodes(); ++i) {
      REQUIRE(a.node_arc(i) == b.node_arc(i));
      REQUIRE(a.deflection(i) == b.deflection(i));
      REQUIRE((a.node(i) - b.path().row(i).transpose()).norm() == 0.0);
      if (i + 1 < a.nodes()) REQUIRE((a.direction(i).array() == b.direction(i).array()).all());
    }
    REQUIRE((a.node_deflections().array() == b.node_deflections().array()).all());
    for (int q = 0; q <= 8; ++q) {
      const double s = a.length() * q / 8.0;
      REQUIRE((a.backbone(s).array() == b.backbone(s).array()).all());
      REQUIRE((a.backbone_arcs(a.start_arc() + s).array() == b.backbone_arcs(b.start_arc() + s).array()).all());
      const double x = a.start_arc() + s;
      REQUIRE(a.chord_ahead(x - L) == b.chord_ahead(x - L));
    }
  };
  for (int trial = 0; trial < 24; ++trial) {
    CAPTURE(trial);
    const int links = 2 + trial % 7;
    const NodeSpacing spacing = trial % 2 ? NodeSpacing::any : NodeSpacing::plan;
    const Points path = random_path(rng, links, L, 6, 1.5);
    FollowTheLeaderd m(path.topRows(links + 1), links, L, spacing);
    for (Eigen::Index k = links + 1; k < path.rows(); ++k) {
      m.push_node(path.row(k).transpose());
      same(m, FollowTheLeaderd(path.topRows(k + 1), links, L, spacing));
    }
    same(m, FollowTheLeaderd(path, links, L, spacing));
    for (Eigen::Index k = path.rows() - 1; k > links; --k) {
      m.pop_node();
      same(m, FollowTheLeaderd(path.topRows(k), links, L, spacing));
    }
    CHECK_THROWS_WITH(m.pop_node(), Catch::Contains("only the start backbone (links + 1 = " + std::to_string(links + 1)));
  }
}

TEST_CASE("follow-the-leader: push_node rejects what check_path rejects and leaves the chain unchanged", "[follow_the_leader]") {
  using Catch::Contains;
  const double L = 128.5;
  const Points start = make_chain(3, L, {});
  FollowTheLeaderd m(start, 3, L);
  auto at = [&](double turn, double len) {  // a node after the last one, turned by `turn`
    const V2 last = m.node(m.nodes() - 1), d = m.direction(m.nodes() - 2);
    return V2(last + len * V2(std::cos(turn) * d.x() - std::sin(turn) * d.y(), std::sin(turn) * d.x() + std::cos(turn) * d.y()));
  };
  const Points before = m.path();
  const double end = m.end_arc();
  auto unchanged = [&] {
    CHECK((m.path().array() == before.array()).all());
    CHECK(m.end_arc() == end);
  };
  CHECK_THROWS_WITH(m.push_node(at(1.6, L)), Contains("path[3]: node deflection 1.6"));
  unchanged();
  CHECK_THROWS_WITH(m.push_node(at(0.1, 1.01 * L)), Contains("path[3] -> path[4]: the last segment must be in (0, link_length"));
  unchanged();
  CHECK_THROWS_WITH(m.push_node(V2(NAN, 0.0)), Contains("path[4] = [nan, 0]: expected a finite point"));
  unchanged();
  CHECK_THROWS_WITH(m.push_node(V2(1e80, 0.0)), Contains("expected a finite point with |x| <= 1e+75"));
  unchanged();
  CHECK_THROWS_WITH(m.node(4), Contains("node index must be in [0, 3], got 4"));
  // The plan rule: a shorter segment may only be the last one.
  m.push_node(at(0.2, 0.5 * L));
  CHECK_THROWS_WITH(m.push_node(at(0.1, L)), Contains("path[3] -> path[4]: consecutive nodes must be link_length"));
  CHECK(m.nodes() == 5);
  m.pop_node();
  // A deflection bound below 90 degrees is enforced too; NodeSpacing::any admits short segments
  // but not coincident nodes.
  FollowTheLeaderd g(start, 3, L, NodeSpacing::any, 0.5);
  CHECK_THROWS_WITH(g.push_node(g.node(3) + 0.5 * L * V2(std::cos(0.8), std::sin(0.8))), Contains("exceeds the limit 0.5"));
  g.push_node(g.node(3) + 0.25 * L * g.direction(2));
  g.push_node(g.node(4) + 0.25 * L * g.direction(3));
  CHECK_THROWS_WITH(g.push_node(g.node(5)), Contains("path[5] -> path[6]: the nodes coincide"));
  CHECK(g.nodes() == 6);
  CHECK(g.end_arc() == Approx(3.5 * L));
}

TEST_CASE("follow-the-leader: chord_behind_point is bitwise chord_behind and point_at", "[follow_the_leader]") {
  auto rng = hrmplan::test::make_rng(911);
  const double L = 128.5;
  const int chains = hrmplan::test::kSanitized ? 4 : 20;
  const auto same = [](const V2& a, const V2& b) { return a.x() == b.x() && a.y() == b.y(); };
  for (int c = 0; c < chains; ++c) {
    // Plan spacing (every link one L) and short segments (links straddle nodes).
    const bool any = c % 2 == 1;
    Points path = random_path(rng, 4, L, 8, 1.4);
    if (any) {
      std::vector<double> defl, lengths;
      for (int i = 0; i < 9; ++i) {
        defl.push_back(hrmplan::test::uniform(rng, -1.4, 1.4));
        lengths.push_back(L * hrmplan::test::uniform(rng, 0.05, 1.0));
      }
      path = make_chain(4, L, defl, lengths);
    }
    const FollowTheLeaderd m(path, 4, L, any ? NodeSpacing::any : NodeSpacing::plan);
    std::vector<double> xs = {-1.0, 0.0, 0.5 * L, L, m.start_arc(), m.end_arc(), m.end_arc() + L, NAN, INFINITY};
    for (int i = 0; i < m.nodes(); ++i) xs.push_back(m.node_arc(i));
    for (int q = 0; q < 200; ++q) xs.push_back(hrmplan::test::uniform(rng, 0.0, m.end_arc()));
    for (const double x : xs) {
      CAPTURE(c, x);
      double arc = -7;
      V2 p(-7, -7);
      bool threw = false;
      double b = 0;
      try {
        b = m.chord_behind(x);
      } catch (const hrmplan::InvalidArgument&) {
        threw = true;
      }
      const bool ok = m.chord_behind_point(x, arc, p);
      REQUIRE(ok == !threw);
      if (!ok) {
        CHECK(arc == -7);  // left unchanged
        continue;
      }
      CHECK(arc == b);
      CHECK(same(p, m.point_at(b)));
      // Chained, as the joint check and the backbone walk use it.
      double arc2 = 0;
      V2 p2;
      if (m.chord_behind_point(arc, arc2, p2)) {
        CHECK(arc2 == m.chord_behind(b));
        CHECK(same(p2, m.point_at(arc2)));
      }
    }
  }
}
