// The swept set of whole 3-D follow-the-leader motions (MotionSweep3) and its scene clearance,
// against brute force: dense ladders of backbones of the same motion (an independent bisection
// chord search, no closed form) as capsules, on random 3-D chains (with short segments, so that
// links straddle nodes) and random scenes of every obstacle type; broad phase vs naive loop; a
// planar chain embedded in 3-D against extruded cylinders equals the planar chain_clearance.
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/core/error.hpp"

#include "support/brute3.hpp"
#include "support/random.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cstdio>
#include <memory>

using namespace hrmplan;
using test::make_rng;
using test::uniform;
using test3::Seg;
using V3 = Eigen::Vector3d;

namespace {

constexpr double kL = 128.5, kDw = 25.0;
using Motion3 = FollowTheLeader<double, 3>;

V3 random_unit(std::mt19937_64& rng) {
  for (;;) {
    const V3 v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1) return v.normalized();
  }
}

// A random 3-D chain: a straight start backbone of `links` links, then `extra` nodes at random
// deflections (<= max_defl) in random planes; segment lengths L, or short ones (0.25..0.9 L)
// with probability p_short.
Motion3::Points random_chain(std::mt19937_64& rng, int links, int extra, double max_defl, double p_short) {
  Motion3::Points P(links + 1 + extra, 3);
  V3 dir = random_unit(rng), p(0, 0, 0);
  for (int i = 0; i <= links; ++i) P.row(i) = (p + i * kL * dir).transpose();
  p = P.row(links).transpose();
  for (int k = 0; k < extra; ++k) {
    V3 perp = random_unit(rng);
    perp = (perp - perp.dot(dir) * dir).normalized();
    const double a = uniform(rng, 0, max_defl);
    dir = (std::cos(a) * dir + std::sin(a) * perp).normalized();
    const double len = uniform(rng, 0, 1) < p_short ? uniform(rng, 0.25, 0.9) * kL : kL;
    p += len * dir;
    P.row(links + 1 + k) = p.transpose();
  }
  return P;
}

// Independent follow-the-leader backbones: walk back along the polyline in small steps until
// the chord reaches L, then bisect (as support/ladder.hpp's BrutePolyline, in 3-D).
struct Brute3 {
  std::vector<V3> pts;
  std::vector<double> arc;
  explicit Brute3(const Motion3::Points& p) {
    for (Eigen::Index i = 0; i < p.rows(); ++i) pts.push_back(p.row(i).transpose());
    arc.push_back(0);
    for (size_t i = 1; i < pts.size(); ++i) arc.push_back(arc.back() + (pts[i] - pts[i - 1]).norm());
  }
  V3 at(double s) const {
    if (s <= 0) return pts[0] + s * (pts[1] - pts[0]).normalized();
    for (size_t i = 1; i < pts.size(); ++i)
      if (s <= arc[i]) return pts[i - 1] + (s - arc[i - 1]) / (arc[i] - arc[i - 1]) * (pts[i] - pts[i - 1]);
    return pts.back();
  }
  double behind(double s) const {
    const V3 X = at(s);
    const double step = kL / 256;
    double hi = s, lo = s - step;
    while ((at(lo) - X).norm() < kL) hi = lo, lo -= step;
    for (int it = 0; it < 70; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((at(mid) - X).norm() < kL ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  }
  std::vector<V3> backbone(double tip, int links) const {
    std::vector<V3> out(size_t(links) + 1);
    double s = tip;
    out[size_t(links)] = at(s);
    for (int k = links - 1; k >= 0; --k) out[size_t(k)] = at(s = behind(s));
    return out;
  }
};

// Brute clearance of the motion tip in [a0, a1] (arcs from path[0]) to one obstacle: the
// minimum over `n` backbones of every link's capsule, and the largest move of a backbone point
// between consecutive samples (the ladder's gap).
std::pair<double, double> brute_clearance(const Brute3& b, int links, double a0, double a1, int n, const Shape3& ob,
                                          bool solid) {
  double best = std::numeric_limits<double>::infinity(), gap = 0;
  std::vector<V3> prev;
  for (int i = 0; i <= n; ++i) {
    const std::vector<V3> bb = b.backbone(a0 + (a1 - a0) * i / n, links);
    for (int k = 0; k < links; ++k)
      best = std::min(best, test3::segment_shape(Seg{bb[size_t(k)], bb[size_t(k + 1)]}, ob, solid) - kDw);
    if (!prev.empty())
      for (size_t k = 0; k < bb.size(); ++k) gap = std::max(gap, (bb[k] - prev[k]).norm());
    prev = bb;
  }
  return {best, gap};
}

Shape3 random_obstacle(std::mt19937_64& rng, int kind, const V3& p) {
  const V3 dir = random_unit(rng);
  const double gap = kDw + uniform(rng, -0.1 * kL, 0.6 * kL);
  switch (kind) {
    case 0: {
      const double r = uniform(rng, 5, 50);
      return Sphere{p + (gap + r) * dir, r};
    }
    case 1: {
      const double r = uniform(rng, 5, 50);
      return Cylinder{p + (gap + r) * dir, random_unit(rng), r, uniform(rng, 30, 250)};
    }
    case 2: {
      Box b;
      b.size = V3(uniform(rng, 10, 120), uniform(rng, 10, 120), uniform(rng, 10, 120));
      b.rotation = Eigen::Quaterniond(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1))
                       .normalized()
                       .toRotationMatrix();
      b.center = p + (gap + 0.5 * b.size.minCoeff()) * dir;
      return b;
    }
    default: {
      // A tetrahedron-ish convex prism (triangle prism) as a convex mesh (kind 3) or closed mesh (4).
      const double r = uniform(rng, 10, 60);
      const V3 c = p + (gap + r) * dir, u = random_unit(rng), w = u.cross(random_unit(rng)).normalized(), z = u.cross(w);
      Points3 v(6, 3);
      for (int i = 0; i < 3; ++i) {
        const double a = 2.0943951023931953 * i;
        v.row(i) = (c + r * (std::cos(a) * u + std::sin(a) * w) - 40 * z).transpose();
        v.row(3 + i) = (c + r * (std::cos(a) * u + std::sin(a) * w) + 40 * z).transpose();
      }
      Triangles t(8, 3);
      t << 0, 2, 1, 3, 4, 5, 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 2, 0, 3, 2, 3, 5;
      if (kind == 3) return ConvexMesh{v, t};
      return TriangleMesh{v, t};
    }
  }
}

}  // namespace

TEST_CASE("3-D motion sweeps against brute-force backbone ladders, every obstacle type", "[motion_sweep3]") {
  auto rng = make_rng(9401);
  int straddles = 0, partials = 0, cases = 0, contacts = 0, jumps = 0;
  double worst_over = -1e300, worst_under = 0;
  // Under the sanitizers (about 50x slower) the first 6 chains: straddles and partial corners occur.
  for (int c = 0; c < (hrmplan::test::kSanitized ? 6 : 16); ++c) {
    const int links = 3 + c % 3;
    INFO("chain " << c);
    const Motion3::Points P = random_chain(rng, links, 3 + c % 3, 1.2, c % 2 ? 0.5 : 0.0);
    const Motion3 m(P, links, kL, NodeSpacing::any);
    // Whole motions and partial ones (starting and ending mid-slide).
    double a0 = m.start_arc(), a1 = m.end_arc();
    if (c % 3 == 1) {
      a0 += uniform(rng, 0, 0.4) * (a1 - a0);
      a1 -= uniform(rng, 0, 0.4) * (a1 - a0);
    }
    // A coarser tolerance where links straddle nodes (the hull count grows as 1 / tolerance).
    SweptVolumeOptions opt;
    opt.tolerance = c % 2 ? 2e-3 * kL : 1e-4 * kL;
    // Short segments in space can make the rule's trailing point jump (a later chord crossing
    // takes over): the motion is undefined there, and the sweep must say so rather than cover it.
    std::unique_ptr<MotionSweep3> made;
    try {
      made = std::make_unique<MotionSweep3>(m, kDw, opt, a0, a1);
    } catch (const InvalidArgument& e) {
      CHECK_THAT(e.what(), Catch::Contains("motion jumps"));
      ++jumps;
      continue;
    }
    const MotionSweep3& sweep = *made;
    straddles += sweep.stats().straddle_hulls;
    partials += sweep.stats().partial_corners;
    const Brute3 brute(P);
    for (int kind = 0; kind < 5; ++kind) {
      // Near a random backbone point of the motion.
      const std::vector<V3> bb = brute.backbone(uniform(rng, a0, a1), links);
      const int k = int(uniform(rng, 0, links - 0.001));
      const V3 p = bb[size_t(k)] + uniform(rng, 0, 1) * (bb[size_t(k + 1)] - bb[size_t(k)]);
      const Shape3 ob = random_obstacle(rng, kind, p);
      const auto [b, gap] = brute_clearance(brute, links, a0, a1, 300, ob, kind == 4);
      const MotionClearance3 r = sweep.distance(ob);
      INFO("case " << c << " kind " << kind << " brute " << b << " gap " << gap << " sweep " << r.distance << " exact "
                   << r.exact << " pieces " << sweep.piece_count());
      if (b <= 0) {
        // The brute ladder found contact: the true motion has it too.
        CHECK(r.distance <= 1e-9 * kL);
        ++contacts;
        continue;
      }
      // Never optimistic up to the ladder's own coarseness (the ladder is an upper bound of the
      // true clearance, at most `gap` above it), and within error_bound + guard of it.
      CHECK(r.distance <= b + 1e-9 * kL);
      CHECK(r.distance >= b - gap - sweep.error_bound() - sweep.guard() - 1e-9 * kL);
      ++cases;
      worst_over = std::max(worst_over, r.distance - b);
      worst_under = std::min(worst_under, r.distance - b);
    }
  }
  std::printf("motion_sweep3: %d cases, sweep - brute in [%.3g, %.3g] L, %d contacts; %d straddle hulls, %d partial corners, %d chains rejected as jumping\n",
              cases, worst_under / kL, worst_over / kL, contacts, straddles, partials, jumps);
  CHECK(jumps <= 3);
  CHECK(straddles > 0);
  CHECK(partials > 0);
}

TEST_CASE("3-D motion clearance: broad phase equals the naive loop on random scenes", "[motion_sweep3]") {
  auto rng = make_rng(9402);
  for (int c = 0; c < 12; ++c) {
    const Motion3::Points P = random_chain(rng, 8, 8, 1.2, c % 4 == 1 ? 0.3 : 0.0);
    const Motion3 m(P, 8, kL, NodeSpacing::any);
    SweptVolumeOptions opt;
    opt.tolerance = c % 4 == 1 ? 1e-2 * kL : 1e-4 * kL;
    const MotionSweep3 sweep(m, kDw, opt);
    std::vector<Shape3> shapes;
    const Brute3 brute(P);
    for (int i = 0; i < 60; ++i) {
      const std::vector<V3> bb = brute.backbone(uniform(rng, m.start_arc(), m.end_arc()), 8);
      const V3 p = bb[size_t(i % 8)] + uniform(rng, 200, 900) * random_unit(rng);
      shapes.push_back(random_obstacle(rng, i % 5, p));
    }
    const CollisionWorld3 w(shapes);
    const MotionClearance3 a = motion_clearance(sweep, w), b = motion_clearance_naive(sweep, w);
    INFO("case " << c << " broad " << a.distance << " naive " << b.distance);
    if (b.distance > 0) {
      CHECK(a.distance == b.distance);
      CHECK(a.obstacle == b.obstacle);
    } else {
      CHECK(a.distance <= 0);
    }
    // The single-obstacle query agrees with the world's answer.
    if (a.obstacle >= 0 && a.distance > 0) CHECK(sweep.distance(shapes[size_t(a.obstacle)]).distance == a.distance);
  }
}

TEST_CASE("a planar chain embedded in 3-D: sweep clearance to extruded cylinders equals the planar chain_clearance",
          "[motion_sweep3]") {
  auto rng = make_rng(9403);
  for (int c = 0; c < 8; ++c) {
    // A planar chain (z = 0) with nodes L apart and deflections in both senses.
    Points2 P2(14, 2);
    double h = uniform(rng, -3, 3);
    Eigen::Vector2d p(0, 0);
    for (int i = 0; i < 14; ++i) {
      if (i > 8) h += uniform(rng, -1.3, 1.3);
      if (i > 0) p += kL * Eigen::Vector2d(std::cos(h), std::sin(h));
      P2.row(i) = p.transpose();
    }
    Scene scene;
    std::vector<Shape3> cyl;
    for (int i = 0; i < 30; ++i) {
      const Circle ci{Eigen::Vector2d(P2.row(6 + i % 8).transpose()) +
                          Eigen::Vector2d(uniform(rng, -400, 400), uniform(rng, -400, 400)),
                      uniform(rng, 10, 60)};
      scene.obstacles.push_back(ci);
      cyl.push_back(Cylinder{V3(ci.center.x(), ci.center.y(), 0), V3(0, 0, 1), ci.radius, 400});
    }
    PlanarRobot robot;
    const SceneClearance planar = chain_clearance(P2, robot, PreparedScene(scene), 1e-4 * kL);
    Points3 P3(14, 3);
    P3.leftCols<2>() = P2;
    P3.col(2).setConstant(0.0);
    const MotionClearance3 space = chain_clearance3(P3, robot, CollisionWorld3(cyl));
    INFO("case " << c << " planar " << planar.distance << " space " << space.distance);
    if (planar.distance > 1e-3) {
      CHECK(space.exact);
      CHECK(space.obstacle == planar.index);
      CHECK(std::abs(space.distance - planar.distance) <= 2e-4 * kL);
    } else {
      CHECK(space.distance <= 2e-4 * kL);
    }
  }
}

TEST_CASE("MotionSweep3 rejects bad input with messages naming the value", "[motion_sweep3]") {
  auto rng = make_rng(9404);
  const Motion3::Points P = random_chain(rng, 4, 3, 1.0, 0.0);
  const Motion3 m(P, 4, kL, NodeSpacing::any);
  CHECK_THROWS_WITH(MotionSweep3(m, -1.0), Catch::Contains("half_width = -1"));
  CHECK_THROWS_WITH(MotionSweep3(m, kDw, {}, m.start_arc() - 10, m.end_arc()), Catch::Contains("tip range"));
  const MotionSweep3 rest(m, kDw, {}, m.start_arc(), m.start_arc());
  CHECK(rest.stats().segments == 4);
  CHECK_THROWS_WITH(rest.piece_points(99), Catch::Contains("piece index 99"));
}
