// Covers of every corner situation of a 3-D follow-the-leader motion (CornerVolume3, full and
// partial) against brute-force ladders of link positions (capsules), per obstacle type: spheres,
// cylinders of any axis, boxes of any rotation, convex meshes, closed triangle meshes as solids
// (a cover wholly inside is contact) and open meshes as surfaces. Seeded random cases.
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"

#include "support/brute3.hpp"
#include "support/random.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cstdio>

using namespace hrmplan;
using test::make_rng;
using test::uniform;
using test3::Corner3;
using test3::Seg;
using V3 = Eigen::Vector3d;

namespace {

constexpr double kL = 128.5, kDw = 25.0, kHalfPi = 1.5707963267948966;

V3 random_unit(std::mt19937_64& rng) {
  for (;;) {
    const V3 v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1) return v.normalized();
  }
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  Eigen::Quaterniond q(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  return q.normalized().toRotationMatrix();
}

// A prism over a regular n-gon (radius r, height h), placed by R and c; as vertices + faces
// (outward: the cap and side faces of an n-gon prism). `open` drops the top cap.
std::pair<Points3, Triangles> prism(int n, double r, double h, const Eigen::Matrix3d& R, const V3& c, bool open = false) {
  Points3 v(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.141592653589793 * i / n;
    v.row(i) = (c + R * V3(r * std::cos(a), r * std::sin(a), -0.5 * h)).transpose();
    v.row(n + i) = (c + R * V3(r * std::cos(a), r * std::sin(a), 0.5 * h)).transpose();
  }
  std::vector<std::array<int, 3>> f;
  for (int i = 1; i + 1 < n; ++i) {
    f.push_back({0, i + 1, i});
    if (!open) f.push_back({n, n + i, n + i + 1});
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    f.push_back({i, j, n + j});
    f.push_back({i, n + j, n + i});
  }
  Triangles t(Eigen::Index(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) t.row(Eigen::Index(k)) << f[k][0], f[k][1], f[k][2];
  return {v, t};
}

enum class Kind { Sphere, Cylinder, CylinderNormal, Box, BoxNormal, Convex, ClosedMesh, OpenMesh };
const char* name(Kind k) {
  switch (k) {
    case Kind::Sphere: return "sphere";
    case Kind::Cylinder: return "cylinder (any axis)";
    case Kind::CylinderNormal: return "cylinder (axis normal to the plane)";
    case Kind::Box: return "box (any rotation)";
    case Kind::BoxNormal: return "box (edge normal to the plane)";
    case Kind::Convex: return "convex mesh";
    case Kind::ClosedMesh: return "closed triangle mesh";
    default: return "open triangle mesh";
  }
}

// An obstacle of kind k whose nearest surface is about `gap` from point p (direction dir).
Shape3 make_obstacle(std::mt19937_64& rng, Kind k, const V3& p, const V3& dir, double gap, const V3& normal) {
  switch (k) {
    case Kind::Sphere: {
      const double r = uniform(rng, 3, 60);
      return Sphere{p + (gap + r) * dir, r};
    }
    case Kind::Cylinder:
    case Kind::CylinderNormal: {
      const double r = uniform(rng, 3, 50);
      const V3 axis = k == Kind::CylinderNormal ? normal : random_unit(rng);
      const V3 side = (dir - dir.dot(axis) * axis).norm() > 0.2 ? V3((dir - dir.dot(axis) * axis).normalized()) : dir;
      return Cylinder{p + (gap + r) * side + uniform(rng, -20, 20) * axis, axis * uniform(rng, 0.5, 2), r,
                      uniform(rng, 20, 300)};
    }
    case Kind::Box:
    case Kind::BoxNormal: {
      Box b;
      b.size = V3(uniform(rng, 5, 150), uniform(rng, 5, 150), uniform(rng, 5, 150));
      Eigen::Matrix3d R = random_rotation(rng);
      if (k == Kind::BoxNormal) {
        const V3 z = normal, x = (R.col(0) - R.col(0).dot(z) * z).normalized();
        R.col(0) = x;
        R.col(1) = z.cross(x);
        R.col(2) = z;
      }
      b.rotation = R;
      b.center = p + (gap + 0.5 * b.size.minCoeff()) * dir;
      return b;
    }
    default: {
      const int n = int(uniform(rng, 3, 9));
      const double r = uniform(rng, 10, 70), h = uniform(rng, 10, 150);
      const auto [v, t] = prism(n, r, h, random_rotation(rng), p + (gap + r) * dir, k == Kind::OpenMesh);
      if (k == Kind::Convex) return ConvexMesh{v, t};
      return TriangleMesh{v, t};
    }
  }
}

// A random 3-D corner with deflection alpha; segment lengths from `in_len`, `out_len`.
Corner3 random_corner(std::mt19937_64& rng, double alpha, double in_len, double out_len) {
  const V3 node(uniform(rng, -300, 300), uniform(rng, -300, 300), uniform(rng, -300, 300));
  const V3 ein = random_unit(rng);
  V3 perp = random_unit(rng);
  perp = (perp - perp.dot(ein) * ein).normalized();
  const V3 eout = std::cos(alpha) * ein + std::sin(alpha) * perp;
  return {node - in_len * ein, node, node + out_len * eout, kL};
}

struct Stats {
  int cases = 0, contacts = 0;
  double worst_over = -1e300, worst_under = 0;  // cover - brute (over: optimistic side)
};

}  // namespace

TEST_CASE("3-D corner covers, full and partial, against brute-force capsule ladders for every obstacle type",
          "[cover3]") {
  auto rng = make_rng(9301);
  const double guard = 1e-7 * kL + 100 * 1e-9;  // MotionSweep3::guard() at the defaults
  for (Kind k : {Kind::Sphere, Kind::Cylinder, Kind::CylinderNormal, Kind::Box, Kind::BoxNormal, Kind::Convex,
                 Kind::ClosedMesh, Kind::OpenMesh}) {
    Stats st;
    Stats st_fcl;
    // Under the sanitizers (about 50x slower) a subset: every shape kind still occurs.
    for (int c = 0; c < (hrmplan::test::kSanitized ? 8 : 60); ++c) {
      const int shape = c % 4;  // full; partial start; partial end; partial with short segments
      const double alpha = c % 9 == 0 ? 0.0 : (c % 7 == 0 ? kHalfPi : uniform(rng, 0.05, kHalfPi));
      double t0 = 0, t1 = 1;
      if (shape == 1) t1 = uniform(rng, 0.05, 0.9);
      if (shape == 2) t0 = uniform(rng, 0.1, 0.95);
      if (shape == 3) {
        t0 = uniform(rng, 0.0, 0.6);
        t1 = uniform(rng, t0 + 0.02, 1.0);
      }
      const double sa = std::sin(alpha);
      const double vlo = alpha > 0 ? kL * std::sin(t0 * alpha) / sa : t0 * kL;
      const double vhi = alpha > 0 ? kL * std::sin(t1 * alpha) / sa : t1 * kL;
      const double need_in = alpha > 0 ? kL * std::sin(alpha - t0 * alpha) / sa : (1 - t0) * kL;
      const double in_len = shape == 3 ? need_in : uniform(rng, kL, 2 * kL);
      const double out_len = shape == 3 ? std::max(vhi, 1e-3) : uniform(rng, kL, 2 * kL);
      const Corner3 cr = random_corner(rng, alpha, in_len, out_len);
      const CornerVolume3 vol(cr.prev, cr.node, cr.next, kL, kDw, CornerRange{t0, t1});
      REQUIRE(vol.partial() == (shape != 0));
      // An obstacle near a random link of the range, at a random gap (some overlapping).
      const Seg l = cr.link(uniform(rng, vlo, vhi));
      const V3 p = l.a + uniform(rng, 0, 1) * (l.b - l.a);
      const double gap = kDw + uniform(rng, -0.05 * kL, 0.5 * kL);
      const Shape3 ob = make_obstacle(rng, k, p, random_unit(rng), gap, vol.frame().normal);
      const bool solid = k == Kind::ClosedMesh;
      const double brute = test3::ladder_clearance([&](double v) { return cr.link(v); }, vlo, vhi, ob, solid, kDw);
      const Distance3 r = vol.distance(ob);
      INFO(name(k) << " case " << c << " alpha " << alpha << " t [" << t0 << ", " << t1 << "] brute " << brute
                   << " cover " << r.distance << " exact " << r.exact);
      if (brute <= 0) {
        CHECK(r.distance <= 1e-9 * kL);  // contact must be reported
        ++st.contacts;
        continue;
      }
      // Never optimistic (GJK answers once lowered by the guard), and within the bound.
      CHECK(r.distance - (r.exact ? 0.0 : guard) <= brute + 1e-9 * kL);
      CHECK(r.distance >= brute - vol.error_bound() - 1e-9 * kL);
      Stats& s = r.exact ? st : st_fcl;
      ++s.cases;
      s.worst_over = std::max(s.worst_over, r.distance - brute);
      s.worst_under = std::min(s.worst_under, r.distance - brute);
    }
    if (st.cases == 0) st.worst_over = 0;
    if (st_fcl.cases == 0) st_fcl.worst_over = 0;
    std::printf("cover3 %-38s exact: %2d cases (cover - brute in [%.3g, %.3g] L)  GJK: %2d cases ([%.3g, %.3g] L)  "
                "contacts %d\n",
                name(k), st.cases, st.worst_under / kL, st.worst_over / kL, st_fcl.cases, st_fcl.worst_under / kL,
                st_fcl.worst_over / kL, st.contacts + st_fcl.contacts);
  }
}

TEST_CASE("a cover wholly inside a closed mesh is contact; inside an open mesh it is a surface distance", "[cover3]") {
  auto rng = make_rng(9302);
  for (int c = 0; c < 10; ++c) {
    const double alpha = uniform(rng, 0.1, kHalfPi);
    const Corner3 cr = random_corner(rng, alpha, kL, kL);
    for (bool partial : {false, true}) {
      const CornerVolume3 vol(cr.prev, cr.node, cr.next, kL, 5.0, partial ? CornerRange{0.2, 0.7} : CornerRange{});
      const auto [v, t] = prism(12, 4 * kL, 5 * kL, random_rotation(rng), cr.node);
      const Distance3 closed = vol.distance(TriangleMesh{v, t});
      CHECK(closed.distance < 0);
      const double brute = test3::segment_shape(cr.link(0.3 * kL), TriangleMesh{v, t}, true) - 5.0;
      CHECK(brute < 0);
      // The same mesh with the top cap removed is an open surface: a positive distance.
      const auto [vo, to] = prism(12, 4 * kL, 5 * kL, random_rotation(rng), cr.node, true);
      const Distance3 open = vol.distance(TriangleMesh{vo, to});
      CHECK(open.distance > 0);
      // As a world: the broad phase must not prune the enclosing mesh.
      const CollisionWorld3 w(std::vector<Shape3>{TriangleMesh{v, t}, Sphere{cr.node + V3(1e4, 0, 0), 1}});
      const Distance3 n = w.nearest(vol);
      CHECK(n.index == 0);
      CHECK(n.distance < 0);
    }
  }
}

TEST_CASE("partial corners: full range equals the full corner; lobes and ranges are validated", "[cover3]") {
  auto rng = make_rng(9303);
  const Corner3 cr = random_corner(rng, 1.0, kL, kL);
  const CornerVolume3 full(cr.prev, cr.node, cr.next, kL, kDw);
  const CornerVolume3 same(cr.prev, cr.node, cr.next, kL, kDw, CornerRange{0, 1});
  CHECK_FALSE(same.partial());
  CHECK(same.part_count() == 1);
  const Sphere s{cr.node + V3(30, 40, 50), 10};
  CHECK(full.distance(s).distance == same.distance(s).distance);
  const CornerVolume3 part(cr.prev, cr.node, cr.next, kL, kDw, CornerRange{0.25, 0.5});
  CHECK(part.partial());
  CHECK(part.part_count() == 2);
  CHECK(part.error_bound() <= full.error_bound() + 1e-15);
  // A partial cover lies inside the full one: never nearer to anything.
  for (int i = 0; i < 50; ++i) {
    const Sphere q{cr.node + V3(uniform(rng, -200, 200), uniform(rng, -200, 200), uniform(rng, -200, 200)), 5};
    CHECK(part.distance(q).distance >= full.distance(q).distance - full.error_bound() - 1e-9 * kL);
  }
  CHECK_THROWS_WITH(CornerVolume3(cr.prev, cr.node, cr.next, kL, kDw, CornerRange{0.6, 0.5}), Catch::Contains("t_from"));
  // A segment shorter than L is fine for a range whose ends stay on it, and rejected otherwise.
  const V3 ei = (cr.node - cr.prev).normalized();
  CHECK_NOTHROW(CornerVolume3(cr.node - 0.5 * kL * ei, cr.node, cr.next, kL, kDw, CornerRange{0.7, 1.0}));
  CHECK_THROWS_WITH(CornerVolume3(cr.node - 0.5 * kL * ei, cr.node, cr.next, kL, kDw, CornerRange{0.0, 1.0}),
                    Catch::Contains("|node - previous|"));
}
