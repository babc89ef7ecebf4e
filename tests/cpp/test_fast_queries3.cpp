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

// A random corner near the origin: deflection in [0, pi/2] (some exactly straight), a random
// (partial) range; the same corner built with the Automatic and the Fcl options.
struct CornerPair {
  CornerVolume3 fast, fcl;
  double alpha;
};
CornerPair random_corner(std::mt19937_64& rng) {
  const Eigen::Vector3d node(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50));
  const Eigen::Vector3d din = random_unit(rng);
  const double pick = uniform(rng, 0, 1);
  const double alpha = pick < 0.1 ? 0.0 : uniform(rng, 0.05, 1.5707963267948966);
  const Eigen::Vector3d side = din.cross(random_unit(rng)).normalized();
  const Eigen::Vector3d dout = std::cos(alpha) * din + std::sin(alpha) * side;
  CornerRange range;
  const double part = uniform(rng, 0, 1);
  if (part < 0.4) {
    const double a = uniform(rng, 0, 1), b = uniform(rng, 0, 1);
    range = CornerRange{std::min(a, b), std::max(a, b)};
  }
  SweptVolumeOptions fcl;
  fcl.method = QueryMethod::Fcl;
  const Eigen::Vector3d prev = node - kL * din, next = node + kL * dout;
  return {CornerVolume3(prev, node, next, kL, kDw, range, SweptVolumeOptions{}),
          CornerVolume3(prev, node, next, kL, kDw, range, fcl), alpha};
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
  int answered = 0, fell_back = 0, contacts = 0;
  const int cases = test::kSanitized ? 150 : 1500;
  for (int t = 0; t < cases; ++t) {
    const CornerPair pair = random_corner(rng);
    const CornerVolume3& ca = pair.fast;
    const CornerVolume3& cf = pair.fcl;
    const double alpha = pair.alpha;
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

namespace {

// A random open triangle mesh: a jittered height field (a "wall") of nx x ny quads at a random
// place and orientation, so that its triangles are long, thin and shared-vertex like a casing's.
TriangleMesh random_wall(std::mt19937_64& rng) {
  const int nx = int(uniform(rng, 2, 20)), ny = int(uniform(rng, 2, 12));
  const double sx = uniform(rng, 100, 900), sy = uniform(rng, 50, 500);
  const Eigen::Matrix3d R = Eigen::Quaterniond(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1),
                                               uniform(rng, -1, 1)).normalized().toRotationMatrix();
  const Eigen::Vector3d c(uniform(rng, -200, 200), uniform(rng, -200, 200), uniform(rng, -200, 200));
  TriangleMesh m;
  m.vertices.resize((nx + 1) * (ny + 1), 3);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) {
      const Eigen::Vector3d p(sx * (double(i) / nx - 0.5), sy * (double(j) / ny - 0.5), uniform(rng, -20, 20));
      m.vertices.row(i * (ny + 1) + j) = (c + R * p).transpose();
    }
  m.triangles.resize(2 * nx * ny, 3);
  int f = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const int a = i * (ny + 1) + j, b = a + ny + 1;
      m.triangles.row(f++) << a, b, b + 1;
      m.triangles.row(f++) << a, b + 1, a + 1;
    }
  return m;
}

// A closed mesh: an axis box (12 triangles, outward), possibly containing the corner.
TriangleMesh random_closed_box(std::mt19937_64& rng) {
  const Eigen::Vector3d c(uniform(rng, -150, 150), uniform(rng, -150, 150), uniform(rng, -150, 150));
  const Eigen::Vector3d h(uniform(rng, 20, 400), uniform(rng, 20, 400), uniform(rng, 20, 400));
  TriangleMesh m;
  m.vertices.resize(8, 3);
  for (int k = 0; k < 8; ++k)
    m.vertices.row(k) << c.x() + ((k & 1) ? h.x() : -h.x()), c.y() + ((k & 2) ? h.y() : -h.y()), c.z() + ((k & 4) ? h.z() : -h.z());
  m.triangles.resize(12, 3);
  m.triangles << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

}  // namespace

TEST_CASE("covers vs triangle meshes: the box-tree query equals FCL's BVH-BVH distance bit for bit",
          "[collision3d][fast3]") {
  auto rng = make_rng(1011);
  const int cases = test::kSanitized ? 60 : 600;
  int clear = 0, contact = 0, inside = 0;
  for (int t = 0; t < cases; ++t) {
    const CornerPair pair = random_corner(rng);
    const CornerVolume3& ca = pair.fast;
    const CornerVolume3& cf = pair.fcl;
    const double alpha = pair.alpha;
    std::vector<Shape3> shapes;
    const int count = int(uniform(rng, 1, 4));
    for (int k = 0; k < count; ++k) shapes.emplace_back(uniform(rng, 0, 1) < 0.8 ? random_wall(rng) : random_closed_box(rng));
    INFO("case " << t << " alpha " << alpha << " range " << ca.t_from() << ".." << ca.t_to());
    for (const Shape3& s : shapes) {
      const Distance3 a = ca.distance(s), f = cf.distance(s);
      REQUIRE(a.distance == f.distance);  // the same triangle pairs, the same arithmetic
      // Clear: the same nearest pair (up to ties). In contact any common point is a witness
      // (the first intersecting pair found, which depends on the traversal order).
      if (a.distance > 0) REQUIRE((a.on_obstacle - f.on_obstacle).norm() <= 1e-6 * kL);
      (a.distance > 0 ? clear : a.distance > -kDw ? contact : inside)++;
    }
    // Through the broad phase with bounds (the nearest of several) against FCL's naive loop.
    const CollisionWorld3 world(shapes);
    const Distance3 an = world.nearest(ca), fn = world.nearest_naive(cf);
    if (fn.distance > 0) REQUIRE(an.distance == fn.distance);
    else REQUIRE(an.distance <= 0);  // nearest() stops at the first contact it finds
  }
  INFO("clear " << clear << ", contact " << contact << ", inside a closed mesh " << inside);
  CHECK(clear > 50);
  CHECK(contact > 10);
}

TEST_CASE("point distances to meshes: the plane-pruned tree query equals the brute force over its triangles bit for bit",
          "[point3][fast3]") {
  auto rng = make_rng(1012);
  for (int m = 0; m < (test::kSanitized ? 4 : 30); ++m) {
    const TriangleMesh mesh = random_wall(rng);
    const CollisionWorld3 world({Shape3(mesh)});
    const detail::Prepared& prep = world.impl().prepared[0];
    for (int q = 0; q < 60; ++q) {
      const Eigen::Vector3d p(uniform(rng, -700, 700), uniform(rng, -700, 700), uniform(rng, -700, 700));
      double brute = std::numeric_limits<double>::infinity();
      for (const auto& t : prep.dtri) brute = std::min(brute, (detail::closest_on_triangle(p, t[0], t[1], t[2]) - p).squaredNorm());
      REQUIRE(world.point_distance(p, 0).distance == std::sqrt(brute));
      const double cut = uniform(rng, 0, 400);
      const Distance3 c = world.nearest_point(p, cut);
      if (std::sqrt(brute) < cut) REQUIRE(c.distance == std::sqrt(brute));
      else REQUIRE(c.index == -1);
    }
  }
}

namespace {

// A random strip of a cylinder faceted along the angle only, as CAD exports one: k slivers of
// full height (up to 400 of them, 0.1 degree wide), at a random place (up to 1e4 from the
// origin) and orientation; radius up to 1e5 (nearly flat) or exactly flat; some triangles
// degenerate (a repeated vertex, or three collinear points).
TriangleMesh random_sliver_strip(std::mt19937_64& rng) {
  const int k = int(uniform(rng, 2, 400));
  const double rad = uniform(rng, 0, 1) < 0.2 ? 0.0 : std::exp(uniform(rng, std::log(100.0), std::log(1e5)));
  const double span = uniform(rng, 0.05, 1.5), height = uniform(rng, 50, 800), width = uniform(rng, 50, 1500);
  const Eigen::Matrix3d R = Eigen::Quaterniond(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1),
                                               uniform(rng, -1, 1)).normalized().toRotationMatrix();
  const double far = uniform(rng, 0, 1) < 0.3 ? 1e4 : 300;
  const Eigen::Vector3d c(uniform(rng, -far, far), uniform(rng, -far, far), uniform(rng, -far, far));
  auto at = [&](int i, double z) {
    const double s = double(i) / k;
    const Eigen::Vector3d q = rad > 0 ? Eigen::Vector3d(rad * std::cos(span * s), rad * std::sin(span * s), z)
                                      : Eigen::Vector3d(0.0, width * s, z);
    return Eigen::Vector3d(c + R * q);
  };
  TriangleMesh m;
  m.vertices.resize(2 * (k + 1) + 3, 3);
  for (int i = 0; i <= k; ++i) {
    m.vertices.row(2 * i) = at(i, 0.0).transpose();
    m.vertices.row(2 * i + 1) = at(i, height).transpose();
  }
  const int e = 2 * (k + 1);  // three collinear points on the first edge
  for (int j = 0; j < 3; ++j) m.vertices.row(e + j) = (at(0, 0.0) + (0.25 * (j + 1)) * (at(0, height) - at(0, 0.0))).transpose();
  std::vector<std::array<int, 3>> tris;
  for (int i = 0; i < k; ++i) {
    tris.push_back({2 * i, 2 * i + 2, 2 * i + 3});
    tris.push_back({2 * i, 2 * i + 3, 2 * i + 1});
    if (uniform(rng, 0, 1) < 0.02) tris.push_back({2 * i, 2 * i, 2 * i + 3});  // a repeated vertex
  }
  tris.push_back({e, e + 1, e + 2});
  m.triangles.resize(Eigen::Index(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t) m.triangles.row(Eigen::Index(t)) << tris[t][0], tris[t][1], tris[t][2];
  return m;
}

}  // namespace

TEST_CASE("point distances to sliver meshes: the oriented node boxes bound every triangle from below, and the "
          "tree query equals the brute force bit for bit",
          "[point3][fast3]") {
  auto rng = make_rng(1013);
  int framed = 0, tighter = 0;
  for (int m = 0; m < (test::kSanitized ? 4 : 40); ++m) {
    const TriangleMesh mesh = m % 4 == 3 ? random_wall(rng) : random_sliver_strip(rng);
    const CollisionWorld3 world({Shape3(mesh)});
    const detail::Prepared& prep = world.impl().prepared[0];
    const auto& nodes = prep.dist_tree.nodes;
    for (int q = 0; q < 40; ++q) {
      // Near the surface (a vertex pushed off by up to 50 mm, often much less) or anywhere around it.
      const Eigen::Index vi = Eigen::Index(uniform(rng, 0, double(mesh.vertices.rows()) - 1e-9));
      const double off = std::pow(10.0, uniform(rng, -6, 1.7));
      const Eigen::Vector3d p = q % 3 == 2 ? Eigen::Vector3d(prep.lo + (prep.hi - prep.lo).cwiseProduct(Eigen::Vector3d(
                                                                uniform(rng, -0.2, 1.2), uniform(rng, -0.2, 1.2), uniform(rng, -0.2, 1.2))))
                                           : Eigen::Vector3d(mesh.vertices.row(vi).transpose() + off * random_unit(rng));
      std::vector<double> tri2(prep.dtri.size());
      double brute = std::numeric_limits<double>::infinity();
      for (size_t t = 0; t < prep.dtri.size(); ++t) {
        const auto& tr = prep.dtri[t];
        tri2[t] = (detail::closest_on_triangle(p, tr[0], tr[1], tr[2]) - p).squaredNorm();
        brute = std::min(brute, tri2[t]);
      }
      // Every node's oriented box: not above the computed distance to any of its triangles (a
      // degenerate one may give NaN, which the query never takes).
      int above = 0;
      for (size_t i = 0; i < nodes.size(); ++i) {
        const double g2 = detail::node_frame_gap2(prep, i, p);
        if (q == 0 && g2 > 0) ++framed;
        for (int t = nodes[i].begin; t < nodes[i].end; ++t) above += g2 > tri2[size_t(t)];
        if (g2 > detail::box_gap(nodes[i].lo, nodes[i].hi, p) * detail::box_gap(nodes[i].lo, nodes[i].hi, p)) ++tighter;
      }
      REQUIRE(above == 0);
      REQUIRE(world.point_distance(p, 0).distance == std::sqrt(brute));
      const double cut = std::pow(10.0, uniform(rng, -3, 2.5));
      const Distance3 c = world.nearest_point(p, cut);
      if (std::sqrt(brute) < cut) REQUIRE(c.distance == std::sqrt(brute));
      else REQUIRE(c.index == -1);
    }
  }
  INFO("nodes with a positive bound " << framed << ", bounds above the axis box's " << tighter);
  CHECK(framed > 100);
  CHECK(tighter > 1000);  // the oriented boxes do prune beyond the axis boxes
}

TEST_CASE("contacts without FCL's witness (contact_witness = false): the same verdict, the same distances elsewhere",
          "[collision3d][fast3]") {
  // A pass / fail query (the planner's look-ahead tries, its post-optimisation re-checks) takes
  // a contact the cylinder closed form proves as it is. It must say contact exactly where the
  // witness query does, and give bit-identical answers wherever there is no contact.
  auto rng = make_rng(1013);
  int closed_contacts = 0, agreed = 0;
  const int cases = test::kSanitized ? 200 : 2000;
  for (int t = 0; t < cases; ++t) {
    const Eigen::Vector3d node(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50));
    const Eigen::Vector3d din = random_unit(rng);
    const double alpha = uniform(rng, 0, 1) < 0.1 ? 0.0 : uniform(rng, 0.05, 1.5707963267948966);
    const Eigen::Vector3d side = din.cross(random_unit(rng)).normalized();
    const Eigen::Vector3d dout = std::cos(alpha) * din + std::sin(alpha) * side;
    CornerRange range;
    if (uniform(rng, 0, 1) < 0.4) {
      const double a = uniform(rng, 0, 1), b = uniform(rng, 0, 1);
      range = CornerRange{std::min(a, b), std::max(a, b)};
    }
    SweptVolumeOptions quick;
    quick.contact_witness = false;
    const Eigen::Vector3d prev = node - kL * din, next = node + kL * dout;
    const CornerVolume3 full(prev, node, next, kL, kDw, range, SweptVolumeOptions{});
    const CornerVolume3 pass(prev, node, next, kL, kDw, range, quick);
    Cylinder cyl;
    cyl.axis = random_unit(rng);
    cyl.radius = uniform(rng, 5, 80);
    cyl.length = uniform(rng, 20, 600);
    cyl.center = Eigen::Vector3d(uniform(rng, -150, 150), uniform(rng, -150, 150), uniform(rng, -150, 150));
    for (int i = 0; i < full.part_count(); ++i)
      if (!full.impl().parts[size_t(i)]->cylinder_by_axis(cyl) && pass.impl().parts[size_t(i)]->cylinder_by_axis(cyl))
        ++closed_contacts;
    const Distance3 a = full.distance(Shape3(cyl)), b = pass.distance(Shape3(cyl));
    INFO("case " << t << " alpha " << alpha << " a " << a.distance << " b " << b.distance);
    REQUIRE((a.distance <= 0) == (b.distance <= 0));
    if (a.distance > 0) {
      REQUIRE(b.distance == a.distance);
      ++agreed;
    }
    // In a world, through the broad phase, with the planner's cutoff.
    const CollisionWorld3 one({Shape3(cyl)});
    REQUIRE((one.nearest(full).distance <= 0) == (one.nearest(pass).distance <= 0));
  }
  INFO("contacts the closed form proved " << closed_contacts << ", clear cases " << agreed);
  CHECK(closed_contacts > 20);
  CHECK(agreed > cases / 4);
}
