// The parts the 3-D planner adds, each against an independent computation: the 3-D segment
// distance (brute-force parameter grid), eq. (15) in space (a planar reference embedded at
// z = const gives the planar nodes; nodes lie on the reference at exactly L), the motion checks
// in space (planar embeddings equal the planar values; the certified self clearance never above
// dense sampling), capsules at rest and the cutoff of motion_clearance.
#include <catch2/catch.hpp>

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/geometry/distance3d.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "support/random.hpp"

#include <cmath>
#include <random>

namespace {

using V3 = Eigen::Vector3d;

double brute_segment_distance(const V3& a0, const V3& a1, const V3& b0, const V3& b1, int n) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const V3 p = a0 + (a1 - a0) * (double(i) / n), q = b0 + (b1 - b0) * (double(j) / n);
      best = std::min(best, (p - q).norm());
    }
  return best;
}

hrmplan::Points3 embed(const hrmplan::Points2& p, double z) {
  hrmplan::Points3 out(p.rows(), 3);
  out.leftCols(2) = p;
  out.col(2).setConstant(z);
  return out;
}

}  // namespace

TEST_CASE("segment_segment3: the exact minimum, never above a dense parameter grid", "[planner3]") {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rv = [&] { return V3(u(rng), u(rng), u(rng)); };
  for (int c = 0; c < 300; ++c) {
    V3 a0 = rv(), a1 = rv(), b0 = rv(), b1 = rv();
    if (c % 10 == 1) b1 = b0 + (a1 - a0) * 0.7;  // parallel
    if (c % 10 == 2) a1 = a0;                    // a point
    if (c % 10 == 3) b0 = b1 = a0 + 0.3 * (a1 - a0);  // a point on the first
    const hrmplan::Closest3<double> d = hrmplan::segment_segment3<double>(a0, a1, b0, b1);
    const double brute = brute_segment_distance(a0, a1, b0, b1, 200);
    // exact: at most the grid's minimum, and the grid is within its spacing of the minimum
    CHECK(d.distance <= brute + 1e-12);
    CHECK(d.distance >= brute - 2 * 4.0 / 200);
    CHECK((d.on_first - d.on_second).norm() == Approx(d.distance).margin(1e-12));
    // witnesses lie on their segments
    CHECK(hrmplan::point_segment3<double>(d.on_first, a0, a1).distance <= 1e-12);
    CHECK(hrmplan::point_segment3<double>(d.on_second, b0, b1).distance <= 1e-12);
  }
}

TEST_CASE("predict_nodes in space: a planar reference at z = const gives the planar nodes", "[planner3]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int c = 0; c < 50; ++c) {
    hrmplan::Points2 ref(6, 2);
    for (int k = 0; k < 6; ++k) ref.row(k) << k * 1.5 + u(rng) * 0.3, u(rng);
    const Eigen::Vector2d prev = ref.row(0).transpose(), target = ref.row(5).transpose();
    const auto p2 = hrmplan::predict_nodes<double>(ref, prev, target, 1.0, 5);
    const double z = 12.5;
    const auto p3 = hrmplan::predict_nodes<double, 3>(embed(ref, z), V3(prev.x(), prev.y(), z),
                                                      V3(target.x(), target.y(), z), 1.0, 5);
    REQUIRE(p3.status == p2.status);
    REQUIRE(p3.nodes.rows() == p2.nodes.rows());
    for (Eigen::Index k = 0; k < p2.nodes.rows(); ++k) {
      CHECK((p3.nodes.row(k).leftCols(2) - p2.nodes.row(k)).norm() <= 1e-12);
      CHECK(p3.nodes(k, 2) == z);
      CHECK(p3.s(k) == Approx(p2.s(k)).margin(1e-12));
    }
  }
}

TEST_CASE("predict_nodes in space: nodes on a 3-D reference, exactly L apart, progressing", "[planner3]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int c = 0; c < 50; ++c) {
    hrmplan::Points3 ref(8, 3);
    for (int k = 0; k < 8; ++k) ref.row(k) << k * 0.8, u(rng), u(rng);
    const V3 prev = ref.row(0).transpose();
    const auto p = hrmplan::predict_nodes<double, 3>(ref, prev, V3(ref.row(7).transpose()), 1.0, 4);
    V3 g = prev;
    double s = 0;
    for (Eigen::Index k = 0; k < p.nodes.rows(); ++k) {
      const V3 x = p.nodes.row(k).transpose();
      if (p.status == hrmplan::PredictionStatus::ok || k + 1 < p.nodes.rows()) CHECK((x - g).norm() == Approx(1.0).epsilon(1e-12));
      // on the reference at its arc s
      CHECK((hrmplan::polyline_point_at<double, 3>(ref, p.s(k)) - x).norm() <= 1e-9);
      CHECK(p.s(k) > s);
      g = x;
      s = p.s(k);
    }
  }
}

TEST_CASE("motion checks in space: planar embeddings equal the planar values; certified self clearance", "[planner3]") {
  // A planar zigzag chain that folds back near itself, embedded at z = 3.
  const double L = 1.0;
  hrmplan::Points2 p2(16, 2);
  for (int k = 0; k <= 8; ++k) p2.row(k) << k * L, 0;
  const double turns[] = {1.3, 1.35, 1.35, 1.2, 0.2, -0.4, 0.3};
  Eigen::Vector2d dir(1, 0), pt = p2.row(8).transpose();
  for (int k = 0; k < 7; ++k) {
    const double a = turns[k];
    dir = Eigen::Vector2d(std::cos(a) * dir.x() - std::sin(a) * dir.y(), std::sin(a) * dir.x() + std::cos(a) * dir.y());
    pt += L * dir;
    p2.row(9 + k) = pt.transpose();
  }
  const hrmplan::FollowTheLeaderd m2(p2, 8, L);
  const hrmplan::FollowTheLeader3d m3(embed(p2, 3.0), 8, L);
  const double hw = 0.2;
  for (int i = 0; i <= 20; ++i) {
    const double x = m2.start_arc() + (m2.end_arc() - m2.start_arc()) * i / 20;
    CHECK(hrmplan::detail::self_clearance(m3, x, hw) == Approx(hrmplan::detail::self_clearance(m2, x, hw)).margin(1e-12));
    CHECK(hrmplan::detail::speed_gain(m3, x) == Approx(hrmplan::detail::speed_gain(m2, x)).epsilon(1e-9));
  }
  // Tilt the chain's end out of the plane (a 3-D chain): certified never above dense samples.
  hrmplan::Points3 p3 = embed(p2, 0.0);
  for (Eigen::Index k = 9; k < p3.rows(); ++k) {
    const V3 d = (p3.row(k) - p3.row(k - 1)).transpose();
    const V3 tilted = V3(d.x(), d.y() * std::cos(0.3), d.y() * std::sin(0.3) + 0.05).normalized() * L;
    p3.row(k) = p3.row(k - 1) + tilted.transpose();
  }
  const hrmplan::FollowTheLeader3d t(p3, 8, L, hrmplan::NodeSpacing::any);
  const double x0 = t.start_arc(), x1 = t.end_arc();
  double dense = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 4000; ++i) dense = std::min(dense, hrmplan::detail::self_clearance(t, x0 + (x1 - x0) * i / 4000, hw));
  // Certified against a threshold: below the true minimum it is proven (a value above the
  // threshold); above it, it cannot be (a value at or below the threshold). The dense samples
  // are 7 L / 4000 apart, so the true minimum is within about 0.006 of theirs (a pair's distance
  // changes by at most 2 x 1.5 x the tip's travel): thresholds 0.01 either side.
  CHECK(hrmplan::detail::certified_self_clearance(t, x0, x1, hw, dense - 0.01, 8) > dense - 0.01);
  CHECK(hrmplan::detail::certified_self_clearance(t, x0, x1, hw, dense + 0.01, 8) <= dense + 0.01);
  CHECK(dense < 0.3);  // the chain folds back near itself: the check has something to find
}

TEST_CASE("MotionSweep3 of capsules at rest, and motion_clearance's cutoff", "[planner3]") {
  hrmplan::Points3 poly(3, 3);
  poly << 0, 0, 0, 1, 0, 0, 1, 1, 0;
  hrmplan::Sphere s;
  s.center = V3(0.5, -0.6, 0);
  s.radius = 0.25;
  const hrmplan::CollisionWorld3 world(std::vector<hrmplan::Shape3>{s});
  const hrmplan::MotionSweep3 rest(poly, 0.1, 1.0);
  CHECK(rest.piece_count() == 2);
  const hrmplan::MotionClearance3 c = hrmplan::motion_clearance(rest, world);
  CHECK(c.distance == Approx(0.6 - 0.25 - 0.1).margin(1e-12));
  CHECK(c.obstacle == 0);
  // Below the cutoff: the same answer; above it: +inf, no obstacle.
  CHECK(hrmplan::motion_clearance(rest, world, 1.0).distance == Approx(c.distance).margin(1e-12));
  const hrmplan::MotionClearance3 far = hrmplan::motion_clearance(rest, world, 0.1);
  CHECK(std::isinf(far.distance));
  CHECK(far.obstacle == -1);
  CHECK_THROWS_AS(hrmplan::MotionSweep3(poly.topRows(1), 0.1, 1.0), hrmplan::InvalidArgument);
}
