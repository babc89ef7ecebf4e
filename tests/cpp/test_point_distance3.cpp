// Exact point-to-obstacle distances of CollisionWorld3::nearest_point / point_distance against
// brute force: dense samples of each solid's surface (the error of a sample set is bounded by
// its spacing), every triangle's exact closest point for meshes, and a solid-angle (winding
// number) inside test for closed meshes, independent of the library's ray parity.
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"

#include "support/brute3.hpp"
#include "support/random.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

using namespace hrmplan;
using test::make_rng;
using test::uniform;
using V3 = Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Dense samples of a solid's surface with their spacing (the largest distance from any surface
// point to its nearest sample is below `spacing`).
struct Samples {
  std::vector<V3> pts;
  double spacing = 0;
};

Samples sphere_samples(const Sphere& s, int n) {
  Samples out;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double th = kPi * i / n, ph = kPi * j / n;
      out.pts.push_back(s.center + s.radius * V3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  out.spacing = s.radius * kPi / n * 1.5;
  return out;
}

Samples cylinder_samples(const Cylinder& c, int n) {
  Samples out;
  const V3 a = c.axis.normalized();
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(V3::UnitZ(), a).toRotationMatrix();
  const V3 u = R.col(0), v = R.col(1);
  for (int j = 0; j < 2 * n; ++j) {
    const double ph = kPi * j / n;
    const V3 e = std::cos(ph) * u + std::sin(ph) * v;
    for (int i = 0; i <= n; ++i) {
      const double t = -0.5 * c.length + c.length * i / n;
      out.pts.push_back(c.center + t * a + c.radius * e);                        // side
      for (int sgn : {-1, 1}) out.pts.push_back(c.center + sgn * 0.5 * c.length * a + c.radius * i / n * e);  // caps
    }
  }
  out.spacing = std::max(c.radius * kPi / n, std::max(c.length, c.radius) / n) * 1.5;
  return out;
}

Samples box_samples(const Box& b, int n) {
  Samples out;
  const Eigen::Matrix3d R = b.rotation;
  for (int k = 0; k < 3; ++k)
    for (int sgn : {-1, 1})
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          V3 q;
          q[k] = sgn * 0.5 * b.size[k];
          q[(k + 1) % 3] = (-0.5 + double(i) / n) * b.size[(k + 1) % 3];
          q[(k + 2) % 3] = (-0.5 + double(j) / n) * b.size[(k + 2) % 3];
          out.pts.push_back(b.center + R * q);
        }
  out.spacing = b.size.maxCoeff() / n * 1.5;
  return out;
}

double sample_distance(const Samples& s, const V3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const V3& q : s.pts) best = std::min(best, (q - p).norm());
  return best;
}

// Exact distance to a mesh's surface: the closest point of every triangle.
double mesh_brute(const TriangleMesh& m, const V3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    const V3 a = m.vertices.row(m.triangles(f, 0)).transpose(), b = m.vertices.row(m.triangles(f, 1)).transpose(),
             c = m.vertices.row(m.triangles(f, 2)).transpose();
    best = std::min(best, (test3::closest_on_triangle(p, a, b, c) - p).norm());
  }
  return best;
}

// Generalised winding number (sum of the triangles' solid angles, Van Oosterom & Strackee):
// about 1 inside a closed outward mesh, 0 outside.
double winding(const TriangleMesh& m, const V3& p) {
  double sum = 0;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    const V3 a = m.vertices.row(m.triangles(f, 0)).transpose() - p, b = m.vertices.row(m.triangles(f, 1)).transpose() - p,
             c = m.vertices.row(m.triangles(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    sum += 2 * std::atan2(a.dot(b.cross(c)), la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return sum / (4 * kPi);
}

// A closed, non-convex mesh: an L-shaped prism (two unit boxes and one more stacked), outward faces.
TriangleMesh l_prism(double s, const V3& off) {
  // Profile in x-y (counter-clockwise), extruded along z over [0, s].
  const std::vector<Eigen::Vector2d> prof = {{0, 0}, {2 * s, 0}, {2 * s, s}, {s, s}, {s, 2 * s}, {0, 2 * s}};
  const int n = int(prof.size());
  TriangleMesh m;
  m.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    m.vertices.row(i) = (V3(prof[size_t(i)].x(), prof[size_t(i)].y(), 0) + off).transpose();
    m.vertices.row(n + i) = (V3(prof[size_t(i)].x(), prof[size_t(i)].y(), s) + off).transpose();
  }
  std::vector<std::array<int, 3>> t;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    t.push_back({i, j, n + j});
    t.push_back({i, n + j, n + i});
  }
  // Caps: the profile split into two convex pieces (0,1,2,3) and (0,3,4,5); bottom faces down.
  for (auto q : {std::array<int, 4>{0, 1, 2, 3}, std::array<int, 4>{0, 3, 4, 5}}) {
    t.push_back({q[0], q[2], q[1]});
    t.push_back({q[0], q[3], q[2]});
    t.push_back({n + q[0], n + q[1], n + q[2]});
    t.push_back({n + q[0], n + q[2], n + q[3]});
  }
  m.triangles.resize(Eigen::Index(t.size()), 3);
  for (size_t k = 0; k < t.size(); ++k) m.triangles.row(Eigen::Index(k)) << t[k][0], t[k][1], t[k][2];
  return m;
}

// An open mesh: a cylindrical band (a casing) of radius R about the z axis, height H.
TriangleMesh band(double R, double H, int n) {
  TriangleMesh m;
  m.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    m.vertices.row(i) << R * std::cos(a), R * std::sin(a), -H / 2;
    m.vertices.row(n + i) << R * std::cos(a), R * std::sin(a), H / 2;
  }
  m.triangles.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.row(2 * i) << i, j, n + j;
    m.triangles.row(2 * i + 1) << i, n + j, n + i;
  }
  return m;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  return Eigen::Quaterniond(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1))
      .normalized()
      .toRotationMatrix();
}

}  // namespace

TEST_CASE("point distances to spheres, cylinders and boxes match dense surface samples", "[point3]") {
  auto rng = make_rng(301);
  const int cases = test::kSanitized ? 4 : 24;
  for (int c = 0; c < cases; ++c) {
    Sphere s{V3(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50)), uniform(rng, 10, 60)};
    Cylinder cy{V3(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50)),
                V3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)), uniform(rng, 10, 50),
                uniform(rng, 20, 150)};
    Box b;
    b.center = V3(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50));
    b.size = V3(uniform(rng, 10, 100), uniform(rng, 10, 100), uniform(rng, 10, 100));
    b.rotation = random_rotation(rng);
    const CollisionWorld3 world({s, cy, b});
    const Samples S[3] = {sphere_samples(s, 90), cylinder_samples(cy, 90), box_samples(b, 60)};
    for (int q = 0; q < 20; ++q) {
      // Points near and far, inside and outside.
      const V3 p(uniform(rng, -150, 150), uniform(rng, -150, 150), uniform(rng, -150, 150));
      const double inside[3] = {test3::point_sphere(p, s), test3::point_cylinder(p, cy), test3::point_box(p, b)};
      double best = std::numeric_limits<double>::infinity();
      int best_i = -1;
      for (int i = 0; i < 3; ++i) {
        const Distance3 d = world.point_distance(p, i);
        const double brute = sample_distance(S[i], p);
        // The unsigned distance to the surface within the sample spacing, the sign from inside-ness.
        CHECK(std::abs(std::abs(d.distance) - brute) <= S[i].spacing);
        CHECK((d.distance < 0) == (inside[i] < 0));
        // The witness lies on the surface, |d| from p.
        CHECK(std::abs((d.on_obstacle - p).norm() - std::abs(d.distance)) <= 1e-9 * (1 + std::abs(d.distance)));
        CHECK(sample_distance(S[i], d.on_obstacle) <= S[i].spacing);
        if (d.distance < best) best = d.distance, best_i = i;
      }
      const Distance3 n = world.nearest_point(p);
      CHECK(n.distance == best);
      CHECK(n.index == best_i);
      // A cutoff keeps exact answers below it and reports nothing above it.
      const Distance3 nc = world.nearest_point(p, best + 1.0);
      CHECK(nc.distance == best);
      const Distance3 nf = world.nearest_point(p, best);
      CHECK(nf.index == -1);
      CHECK(std::isinf(nf.distance));
    }
  }
}

TEST_CASE("point distances to triangle meshes: every triangle's closest point, winding-number sign", "[point3]") {
  auto rng = make_rng(302);
  const TriangleMesh closed = l_prism(70.0, V3(-60, -50, -30));
  const TriangleMesh open = band(120.0, 80.0, 48);
  ConvexMesh hull;
  {
    // A rotated box as a convex mesh (12 triangles, mixed orientations).
    const Eigen::Matrix3d R = random_rotation(rng);
    hull.vertices.resize(8, 3);
    for (int i = 0; i < 8; ++i)
      hull.vertices.row(i) = (R * V3((i & 1) ? 30 : -30, (i & 2) ? 45 : -45, (i & 4) ? 20 : -20) + V3(90, 0, 0)).transpose();
    const int f[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 7, 5}, {4, 6, 7}, {0, 5, 1}, {0, 4, 5},
                          {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
    hull.faces.resize(12, 3);
    for (int k = 0; k < 12; ++k) hull.faces.row(k) << f[k][0], f[k][2], f[k][1];  // orientation is not relied on
  }
  TriangleMesh hull_mesh;
  hull_mesh.vertices = hull.vertices;
  hull_mesh.triangles = hull.faces;
  const CollisionWorld3 world({closed, open, hull});
  int inside_seen = 0;
  for (int q = 0; q < (test::kSanitized ? 60 : 600); ++q) {
    const V3 p(uniform(rng, -160, 160), uniform(rng, -160, 160), uniform(rng, -80, 80));
    const Distance3 a = world.point_distance(p, 0), b = world.point_distance(p, 1), c = world.point_distance(p, 2);
    const double wa = winding(closed, p), wc = std::abs(winding(hull_mesh, p));
    REQUIRE((std::abs(wa) < 1e-6 || std::abs(std::abs(wa) - 1) < 1e-6));
    CHECK(std::abs(std::abs(a.distance) - mesh_brute(closed, p)) <= 1e-9);
    CHECK((a.distance < 0) == (std::abs(wa) > 0.5));
    CHECK(b.distance == Approx(mesh_brute(open, p)).margin(1e-9));  // open: unsigned
    CHECK(b.distance >= 0);
    CHECK(std::abs(std::abs(c.distance) - mesh_brute(hull_mesh, p)) <= 1e-9);
    CHECK((c.distance < 0) == (wc > 0.5));
    inside_seen += (a.distance < 0) + (c.distance < 0);
    for (const Distance3* d : {&a, &b, &c}) CHECK(std::abs((d->on_obstacle - p).norm() - std::abs(d->distance)) <= 1e-9);
    // The broad phase and the cutoff agree with the single-obstacle answers.
    const double best = std::min({a.distance, b.distance, c.distance});
    CHECK(world.nearest_point(p).distance == best);
    CHECK(world.nearest_point(p, best + 1e-6).distance == best);
    CHECK(world.nearest_point(p, best).index == -1);
  }
  CHECK(inside_seen > (test::kSanitized ? 0 : 10));  // the sample really tests the signed branch (scaled with the subset)
}

TEST_CASE("point queries reject bad input", "[point3]") {
  const CollisionWorld3 world({Sphere{V3::Zero(), 1.0}});
  CHECK_THROWS_AS(world.nearest_point(V3(std::nan(""), 0, 0)), InvalidArgument);
  CHECK_THROWS_AS(world.point_distance(V3::Zero(), 1), InvalidArgument);
  CHECK(world.point_distance(V3::Zero(), 0).distance == -1.0);
  const CollisionWorld3 empty(std::vector<Shape3>{});
  CHECK(std::isinf(empty.nearest_point(V3::Zero()).distance));
}
