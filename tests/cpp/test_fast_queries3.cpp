// The fast 3-D cover queries (issue 10's speed work) against the paths they replace: a cylinder at
// any angle through its axis segment (PlanarBody3::cylinder_by_axis) against FCL's GJK
// (QueryMethod::Fcl) and a brute-force upper bound over sampled cover points. Random, seeded
// covers (full, partial and straight corners) and cylinders; the test fails if the fast answer
// differs from FCL's beyond GJK's error or exceeds any sampled point's true distance.
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/collision/swept_volume3.hpp"

#include "../../src/collision/detail/collision3.hpp"
#include "support/random.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>

using namespace hrmplan;
using test::make_rng;
using test::uniform;

namespace {

constexpr double kL = 128.5, kDw = 25.0;

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  for (;;) {
    const Eigen::Vector3d v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1) return v.normalized();
  }
}

// A random corner at the origin region: deflection in [0, pi/2] (some exactly straight), a
// random (partial) range.
CornerVolume3 random_corner(std::mt19937_64& rng, const SweptVolumeOptions& o, double& alpha, CornerRange& range) {
  const Eigen::Vector3d node(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50));
  const Eigen::Vector3d din = random_unit(rng);
  const double pick = uniform(rng, 0, 1);
  alpha = pick < 0.1 ? 0.0 : uniform(rng, 0.05, 1.5707963267948966);
  const Eigen::Vector3d side = din.cross(random_unit(rng)).normalized();
  const Eigen::Vector3d dout = std::cos(alpha) * din + std::sin(alpha) * side;
  range = CornerRange{};
  const double part = uniform(rng, 0, 1);
  if (part < 0.4) {
    const double a = uniform(rng, 0, 1), b = uniform(rng, 0, 1);
    range = CornerRange{std::min(a, b), std::max(a, b)};
  }
  return CornerVolume3(node - kL * din, node, node + kL * dout, kL, kDw, range, o);
}

// Points of a cover part (polygon fan or segment), world, for the brute-force upper bound.
std::vector<Eigen::Vector3d> samples(const Points3& P, int n) {
  std::vector<Eigen::Vector3d> out;
  if (P.rows() == 2) {
    for (int i = 0; i <= n; ++i) out.push_back(P.row(0).transpose() + (double(i) / n) * (P.row(1) - P.row(0)).transpose());
    return out;
  }
  // Triangles of a fan from vertex 0 cover convex parts; for the (possibly non-convex) lobes use
  // only their boundary edges and vertices, which lie in the part whatever its shape.
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d a = P.row(i).transpose(), b = P.row((i + 1) % P.rows()).transpose();
    for (int k = 0; k < n; ++k) out.push_back(a + (double(k) / n) * (b - a));
  }
  return out;
}

}  // namespace

TEST_CASE("cylinders at any angle: the axis closed form equals FCL's GJK and never exceeds a sampled distance",
          "[collision3d][fast3]") {
  auto rng = make_rng(1010);
  SweptVolumeOptions automatic;  // default: Automatic
  SweptVolumeOptions fcl;
  fcl.method = QueryMethod::Fcl;
  int answered = 0, fell_back = 0, contacts = 0;
  const int cases = test::kSanitized ? 150 : 1500;
  for (int t = 0; t < cases; ++t) {
    double alpha = 0;
    CornerRange range;
    const CornerVolume3 ca = random_corner(rng, automatic, alpha, range);
    const CornerVolume3 cf(ca.frame().origin - (ca.frame().x * kL), ca.frame().origin,
                           ca.frame().origin + kL * (std::cos(ca.alpha()) * ca.frame().x + std::sin(ca.alpha()) * ca.frame().y),
                           kL, kDw, CornerRange{ca.t_from(), ca.t_to()}, fcl);
    Cylinder cyl;
    cyl.axis = random_unit(rng);
    cyl.radius = uniform(rng, 5, 80);
    cyl.length = uniform(rng, 20, 600);
    cyl.center = Eigen::Vector3d(uniform(rng, -250, 250), uniform(rng, -250, 250), uniform(rng, -250, 250));
    for (const auto& part : ca.impl().parts) (part->cylinder_by_axis(cyl) ? answered : fell_back)++;
    const Distance3 a = ca.distance(Shape3(cyl)), f = cf.distance(Shape3(cyl));
    INFO("case " << t << " alpha " << alpha << " range " << ca.t_from() << ".." << ca.t_to());
    REQUIRE(std::isfinite(a.distance));
    if (f.distance <= 0 || a.distance <= 0) {
      // Contact: both must say so (FCL's unsigned queries report -d_w there, as does the closed form).
      ++contacts;
      REQUIRE(a.distance <= 1e-9 * kL);
      REQUIRE(f.distance <= 1e-9 * kL);
      continue;
    }
    // GJK's own error at gjk_tolerance 1e-9 is below 1.1e-10 L (test_motion_sweep3.cpp).
    REQUIRE(std::abs(a.distance - f.distance) <= 1e-9 * std::max(std::abs(f.distance), kL));
    // Never falsely safe: no sampled point of the grown cover is nearer than the answer.
    const CollisionWorld3 one({Shape3(cyl)});
    double upper = std::numeric_limits<double>::infinity();
    for (int i = 0; i < ca.part_count(); ++i)
      for (const Eigen::Vector3d& p : samples(ca.part_points(i), 24))
        upper = std::min(upper, one.point_distance(p, 0).distance - kDw);
    REQUIRE(a.distance <= upper + 1e-9 * kL);
    // The witnesses are at the reported distance.
    REQUIRE((a.on_body - a.on_obstacle).norm() == Approx(a.distance).margin(1e-7 * kL));
  }
  INFO("answered " << answered << ", fell back " << fell_back << ", contacts " << contacts);
  CHECK(answered > fell_back);  // (random lengths: many nearest points lie over a cap)
  CHECK(contacts > 10);
}
