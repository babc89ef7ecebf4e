// Exact planar distances against dense brute-force sampling of both sets.
#include <catch2/catch.hpp>

#include "hrmplan/geometry/distance2d.hpp"
#include "support/random.hpp"

#include <cmath>
#include <vector>

using hrmplan::ArcGeometry;
using V = hrmplan::Vec2<double>;
using hrmplan::test::make_rng;
using hrmplan::test::uniform;

namespace {

std::vector<V> sample_segment(const V& a, const V& b, int n) {
  std::vector<V> out;
  for (int i = 0; i <= n; ++i) out.push_back(a + (double(i) / n) * (b - a));
  return out;
}

std::vector<V> sample_arc(const ArcGeometry<double>& arc, int n) {
  std::vector<V> out;
  for (int i = 0; i <= n; ++i) out.push_back(arc.point_at(arc.span * double(i) / n));
  return out;
}

double min_pair_distance(const std::vector<V>& p, const std::vector<V>& q) {
  double best = INFINITY;
  for (const V& x : p)
    for (const V& y : q) best = std::min(best, (x - y).norm());
  return best;
}

V random_point(std::mt19937_64& rng, double r = 10.0) { return V(uniform(rng, -r, r), uniform(rng, -r, r)); }

}  // namespace

TEST_CASE("point and segment distances match sampling", "[geometry]") {
  auto rng = make_rng(1);
  for (int k = 0; k < 300; ++k) {
    CAPTURE(k);
    const V a = random_point(rng), b = random_point(rng), p = random_point(rng);
    const auto c = hrmplan::point_segment(p, a, b);
    const double sampled = min_pair_distance({p}, sample_segment(a, b, 4000));
    REQUIRE(c.distance <= sampled + 1e-12);
    REQUIRE(c.distance >= sampled - (b - a).norm() / 4000);
    REQUIRE((c.on_second - p).norm() == Approx(c.distance).margin(1e-12));
  }
  // A point segment is a point.
  REQUIRE(hrmplan::point_segment(V(3, 4), V(0, 0), V(0, 0)).distance == Approx(5.0));
}

TEST_CASE("segment-segment distance matches sampling, 0 on crossing", "[geometry]") {
  auto rng = make_rng(2);
  int crossings = 0;
  for (int k = 0; k < 300; ++k) {
    CAPTURE(k);
    const V a0 = random_point(rng), a1 = random_point(rng), b0 = random_point(rng), b1 = random_point(rng);
    const auto c = hrmplan::segment_segment(a0, a1, b0, b1);
    const double sampled = min_pair_distance(sample_segment(a0, a1, 600), sample_segment(b0, b1, 600));
    REQUIRE(c.distance <= sampled + 1e-12);
    REQUIRE(c.distance >= sampled - 0.1);
    REQUIRE((c.on_first - c.on_second).norm() == Approx(c.distance).margin(1e-9));
    REQUIRE(hrmplan::point_segment(c.on_first, a0, a1).distance < 1e-9);
    REQUIRE(hrmplan::point_segment(c.on_second, b0, b1).distance < 1e-9);
    crossings += c.distance == 0.0;
  }
  REQUIRE(crossings > 10);  // the random set exercises the crossing branch
  // Touching at an endpoint and collinear overlap are contact.
  REQUIRE(hrmplan::segment_segment(V(0, 0), V(1, 0), V(1, 0), V(2, 5)).distance == 0.0);
  REQUIRE(hrmplan::segment_segment(V(0, 0), V(2, 0), V(1, 0), V(3, 0)).distance == 0.0);
  REQUIRE(hrmplan::segment_segment(V(0, 0), V(1, 0), V(2, 0), V(3, 0)).distance == Approx(1.0));
}

TEST_CASE("separate collinear segments of a rotated straight arm are never read as crossing", "[geometry]") {
  // The links of a straight arm lie on one line; the orientation signs of its points are
  // rounding noise (found by the random-scene property test: clearance -50 for links two apart).
  auto rng = make_rng(3);
  const double L = 128.5;
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const double th = uniform(rng, -M_PI, M_PI);
    const V o = random_point(rng, 1000.0), u(std::cos(th), std::sin(th));
    std::vector<V> p;
    // Positions as a motion computes them: on the line up to a few ulps of noise.
    for (int i = 0; i <= 8; ++i) p.push_back(o + (double(i) * L) * u + 1e-13 * random_point(rng, 1.0));
    for (int i = 0; i < 8; ++i)
      for (int j = i + 2; j < 8; ++j) {
        const double expect = double(j - i - 1) * L;
        worst = std::max(worst, std::abs(hrmplan::segment_segment(p[size_t(i)], p[size_t(i) + 1], p[size_t(j)], p[size_t(j) + 1]).distance - expect));
        REQUIRE_FALSE(hrmplan::segments_intersect(p[size_t(i)], p[size_t(i) + 1], p[size_t(j)], p[size_t(j) + 1]));
      }
  }
  REQUIRE(worst < 1e-9);
}

TEST_CASE("disc distances are signed", "[geometry]") {
  REQUIRE(hrmplan::point_disc(V(3, 4), V(0, 0), 2.0).distance == Approx(3.0));
  REQUIRE(hrmplan::point_disc(V(0.5, 0), V(0, 0), 2.0).distance == Approx(-1.5));
  REQUIRE(hrmplan::segment_disc(V(-5, 1), V(5, 1), V(0, 0), 2.0).distance == Approx(-1.0));
  REQUIRE(hrmplan::segment_disc(V(-5, 3), V(5, 3), V(0, 0), 2.0).distance == Approx(1.0));
}

TEST_CASE("polygon distances match sampling on random star polygons", "[geometry]") {
  auto rng = make_rng(3);
  for (int k = 0; k < 150; ++k) {
    CAPTURE(k);
    // A star-shaped (generally non-convex) simple polygon around a random centre.
    const int n = 3 + int(uniform(rng, 0, 8));
    Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> poly(n, 2);
    const V c = random_point(rng, 3);
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * (i + uniform(rng, 0.1, 0.9)) / n;
      const double r = uniform(rng, 1.0, 5.0);
      poly.row(i) << c.x() + r * std::cos(t), c.y() + r * std::sin(t);
    }
    std::vector<V> boundary;
    for (int i = 0; i < n; ++i) {
      const auto s = sample_segment(V(poly.row(i).transpose()), V(poly.row((i + 1) % n).transpose()), 500);
      boundary.insert(boundary.end(), s.begin(), s.end());
    }
    const V p = random_point(rng);
    const auto d = hrmplan::point_polygon(p, poly);
    const double sampled = min_pair_distance({p}, boundary);
    REQUIRE(std::abs(d.distance) <= sampled + 1e-12);
    REQUIRE(std::abs(d.distance) >= sampled - 0.03);
    // Inside test against a ray-free reference: the winding angle sum.
    double winding = 0;
    for (int i = 0; i < n; ++i) {
      const V u = V(poly.row(i).transpose()) - p, w = V(poly.row((i + 1) % n).transpose()) - p;
      winding += std::atan2(u.x() * w.y() - u.y() * w.x(), u.dot(w));
    }
    REQUIRE((d.distance < 0) == (std::abs(winding) > M_PI));

    const V a = random_point(rng), b = random_point(rng);
    const auto s = hrmplan::segment_polygon(a, b, poly);
    const auto seg = sample_segment(a, b, 500);
    bool any_inside = false;
    for (const V& x : seg) any_inside |= hrmplan::point_in_polygon(x, poly);
    if (any_inside) {
      REQUIRE(s.distance == 0.0);
    } else {
      const double sampled_seg = min_pair_distance(seg, boundary);
      REQUIRE(s.distance <= sampled_seg + 1e-12);
      REQUIRE(s.distance >= sampled_seg - 0.05);
    }
  }
}

TEST_CASE("arc distances match sampling", "[geometry]") {
  auto rng = make_rng(4);
  int contacts = 0;
  for (int k = 0; k < 200; ++k) {
    CAPTURE(k);
    const double start = uniform(rng, -7, 7), span = uniform(rng, 0.05, 7.0);
    const auto arc = ArcGeometry<double>::from_angles(random_point(rng, 3), uniform(rng, 0.5, 6), start, start + span);
    REQUIRE(arc.span == Approx(std::min(span, 2 * M_PI)));
    const auto arc_pts = sample_arc(arc, 2000);
    const V p = random_point(rng);
    const auto d = hrmplan::point_arc(p, arc);
    const double sampled = min_pair_distance({p}, arc_pts);
    REQUIRE(d.distance <= sampled + 1e-12);
    REQUIRE(d.distance >= sampled - 0.02);

    const V a = random_point(rng), b = random_point(rng);
    const auto s = hrmplan::segment_arc(a, b, arc);
    const double sampled_seg = min_pair_distance(sample_segment(a, b, 300), arc_pts);
    REQUIRE(s.distance <= sampled_seg + 1e-9);
    REQUIRE(s.distance >= sampled_seg - 0.05);
    REQUIRE((s.on_first - s.on_second).norm() == Approx(s.distance).margin(1e-9));
    contacts += s.distance == 0.0;
  }
  REQUIRE(contacts > 10);
}

TEST_CASE("segment-arc: a segment passing near a small arc is not a crossing (float and double)", "[geometry]") {
  // The fuzz campaign's case: a horizontal segment 0.0017 below a point-like arc (radius 1e-30)
  // at scale ~120. The crossing test B^2 - A (|f|^2 - r^2) cancelled in float and found a crossing.
  using Vf = hrmplan::Vec2<float>;
  const Vf af(-125.44497680664062f, -117.41372680664062f), bf(-117.41372680664062f, -117.41372680664062f);
  const Vf cf(-117.41372680664062f, -117.41202545166016f);
  const auto gf = ArcGeometry<float>::from_angles(cf, 1e-30f, -4.6558265686035156f, -1.1232285499572754f);
  const double truth = double(cf.y()) - double(af.y());  // the centre's height above the segment's line
  CHECK(double(hrmplan::segment_arc<float>(af, bf, gf).distance) == Approx(truth).epsilon(1e-3));
  // The same family in double and float: a segment at height h under a circle of radius r, with
  // h - r from 1e-1 down to 1e-6 of the scale; the distance is h - r, never 0.
  for (double gap : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
    const double r = 10.0, h = r + gap * 100;
    const auto gd = ArcGeometry<double>::from_angles(V(0, h), r, 0.0, 7.0);
    const auto d = hrmplan::segment_arc<double>(V(-100, 0), V(100, 0), gd);
    CAPTURE(gap);
    CHECK(d.distance == Approx(h - r).epsilon(1e-9));
    if (gap >= 1e-4) {  // float resolves a gap of 1e-2 and more (h - r >= 64 eps_f x 100)
      const auto gf2 = ArcGeometry<float>::from_angles(Vf(0, float(h)), float(r), 0.0f, 7.0f);
      const auto f = hrmplan::segment_arc<float>(Vf(-100, 0), Vf(100, 0), gf2);
      CHECK(double(f.distance) == Approx(h - r).margin(64 * 1.2e-7 * 100));
    }
  }
}

TEST_CASE("arc angle conventions follow formats.md", "[geometry]") {
  const V o(0, 0);
  // A negative end - start wraps counter-clockwise.
  const auto wrap = ArcGeometry<double>::from_angles(o, 1.0, 1.2, 0.0);
  REQUIRE(wrap.span == Approx(2 * M_PI - 1.2));
  REQUIRE(wrap.contains_angle(M_PI));
  REQUIRE_FALSE(wrap.contains_angle(0.6));
  const auto full = ArcGeometry<double>::from_angles(o, 1.0, 0.0, 7.0);
  REQUIRE(full.contains_angle(123.0));
  // A point at the centre of a quarter arc is one radius from it.
  const auto quarter = ArcGeometry<double>::from_angles(o, 2.0, 0.0, M_PI / 2);
  REQUIRE(hrmplan::point_arc(o, quarter).distance == Approx(2.0));
  // Outside the angular range the nearest end point counts: (0, 2), not (2, 0).
  REQUIRE(hrmplan::point_arc(V(-3, 0), quarter).distance == Approx(std::hypot(3.0, 2.0)));
}

TEST_CASE("float instantiation agrees with double", "[geometry]") {
  using Vf = hrmplan::Vec2<float>;
  const auto f = hrmplan::segment_segment(Vf(0, 0), Vf(1, 0), Vf(0.5f, 1), Vf(2, 3));
  const auto d = hrmplan::segment_segment(V(0, 0), V(1, 0), V(0.5, 1), V(2, 3));
  REQUIRE(double(f.distance) == Approx(d.distance).epsilon(1e-6));
}
