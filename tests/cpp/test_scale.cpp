// Near-linear preparation and queries (issue 11): the BVH broad phase and the O(n log n)
// polygon simplicity check, each against the brute force it replaces on seeded random input.
#include "hrmplan/core/error.hpp"
#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/geometry/indexed_polygon.hpp"
#include "hrmplan/io/scene_io.hpp"

#include "support/random.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <string>

using namespace hrmplan;
using V = Vec2<double>;

namespace {

/// The all-pairs simplicity check the reader used before the BVH (the oracle): the message of
/// the first failing pair in (i, j) order, or nothing for a simple polygon.
std::optional<std::string> quadratic_simplicity(const Points2& pts) {
  const Eigen::Index n = pts.rows();
  auto pt = [&](Eigen::Index i) -> V { return pts.row(i % n).transpose(); };
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      const V a0 = pt(i), a1 = pt(i + 1), b0 = pt(j), b1 = pt(j + 1);
      if (adjacent) {
        const V v = (j == i + 1) ? a1 : a0;
        const V pa = (j == i + 1) ? a0 : a1;
        const V pb = (j == i + 1) ? b1 : b0;
        const V da = pa - v, db = pb - v;
        const double cross = da.x() * db.y() - da.y() * db.x();
        if (std::abs(cross) <= 1e-12 * da.norm() * db.norm() && da.dot(db) > 0)
          return "edges " + std::to_string(i) + " and " + std::to_string(j) + " fold back";
        continue;
      }
      if (segments_intersect(a0, a1, b0, b1))
        return "edge " + std::to_string(i) + " (points[" + std::to_string(i) + "]-points[" +
               std::to_string((i + 1) % n) + "]) meets edge " + std::to_string(j) + " (points[" + std::to_string(j) +
               "]-points[" + std::to_string((j + 1) % n) + "])";
    }
  }
  return std::nullopt;
}

/// What the scene validator says about a polygon: nothing, or the message ("" for other faults
/// than self-intersection: zero-length edges, zero area).
std::optional<std::string> validator_simplicity(const Points2& pts, bool& other_fault) {
  Scene sc;
  sc.start_backbone = Points2(9, 2);
  for (int k = 0; k <= 8; ++k) sc.start_backbone.row(k) << -1e4 + 128.5 * k, -1e4;
  sc.target = V(-1e4, -1e4 + 500);
  sc.obstacles.push_back(Polygon{pts});
  other_fault = false;
  try {
    validate_scene(sc);
  } catch (const Error& e) {
    const std::string m = e.what();
    if (m.find("self-intersecting") == std::string::npos) {
      other_fault = true;
      return m;
    }
    return m;
  }
  return std::nullopt;
}

/// A random polygon: star-shaped around the origin (simple unless collinear vertices make it
/// touch) or random points (mostly self-intersecting), on an integer lattice when `lattice`, so
/// that touching vertices, shared points and collinear overlapping edges are common.
Points2 random_polygon(std::mt19937_64& rng, int n, bool star, bool lattice) {
  Points2 p(n, 2);
  std::vector<double> ang(static_cast<std::size_t>(n));
  for (double& a : ang) a = test::uniform(rng, 0, 2 * M_PI);
  std::sort(ang.begin(), ang.end());
  for (int k = 0; k < n; ++k) {
    V q = star ? V(test::uniform(rng, 0.3, 1.0) * std::cos(ang[std::size_t(k)]),
                   test::uniform(rng, 0.3, 1.0) * std::sin(ang[std::size_t(k)]))
               : V(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1));
    if (lattice) q = (q * 4).array().round();
    p.row(k) = q.transpose();
  }
  return p;
}

}  // namespace

TEST_CASE("scale: polygon simplicity through the BVH agrees with the all-pairs check", "[scale]") {
  auto rng = test::make_rng(1101);
  int simple = 0, crossing = 0, compared = 0;
  const int rounds = test::kSanitized ? 600 : 4000;
  for (int round = 0; round < rounds; ++round) {
    const int n = 3 + int(rng() % (round % 10 == 0 ? 200 : 12));
    const bool star = rng() % 2 == 0, lattice = rng() % 3 != 0;
    Points2 p = random_polygon(rng, n, star, lattice);
    if (star && !lattice && n > 4 && rng() % 4 == 0) p.row(int(rng() % n)).swap(p.row(int(rng() % n)));  // a likely crossing
    bool other = false;
    const std::optional<std::string> got = validator_simplicity(p, other);
    if (other) continue;  // zero-length edge or zero area: rejected before the simplicity test
    const std::optional<std::string> want = quadratic_simplicity(p);
    CAPTURE(round, n, p);
    ++compared;
    REQUIRE(got.has_value() == want.has_value());
    if (want) {
      ++crossing;
      CHECK_THAT(*got, Catch::Contains(*want));  // the same first pair
    } else {
      ++simple;
    }
  }
  // Both kinds were exercised, many times.
  CHECK(simple > rounds / 10);
  CHECK(crossing > rounds / 10);
  CHECK(compared > rounds / 2);
}

TEST_CASE("scale: a 100,000-vertex outline is checked for simplicity", "[scale]") {
  // A smooth closed outline and the same with one vertex pulled across the far side.
  const int n = test::kSanitized ? 20000 : 100000;
  Points2 p(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n, r = 1000 + 50 * std::sin(7 * t);
    p.row(k) << r * std::cos(t), r * std::sin(t);
  }
  bool other = false;
  CHECK_FALSE(validator_simplicity(p, other).has_value());
  p.row(n / 4) << -2000.0, 0.0;
  const std::optional<std::string> bad = validator_simplicity(p, other);
  REQUIRE(bad.has_value());
  CHECK_THAT(*bad, Catch::Contains("self-intersecting"));
}

TEST_CASE("scale: BoxTree queries equal brute force on random boxes", "[scale]") {
  auto rng = test::make_rng(1102);
  for (int round = 0; round < 40; ++round) {
    const int n = 1 + int(rng() % 500);
    std::vector<Box2> boxes;
    for (int k = 0; k < n; ++k) {
      const V c(test::uniform(rng, -100, 100), test::uniform(rng, -100, 100));
      // Some degenerate (points, horizontal or vertical segments), some large.
      const double w = rng() % 5 == 0 ? 0.0 : test::uniform(rng, 0, rng() % 10 == 0 ? 80 : 8);
      const double h = rng() % 5 == 0 ? 0.0 : test::uniform(rng, 0, 8);
      Box2 b;
      b.add(c);
      b.add(V(c + V(w, h)));
      boxes.push_back(b);
    }
    const BoxTree tree(boxes);
    REQUIRE(tree.size() == std::size_t(n));
    // Overlap queries.
    for (int q = 0; q < 20; ++q) {
      Box2 qb;
      qb.add(V(test::uniform(rng, -110, 110), test::uniform(rng, -110, 110)));
      qb.add(V(qb.lo + V(test::uniform(rng, 0, 30), test::uniform(rng, 0, 30))));
      std::vector<int> got, want;
      tree.overlapping(qb, [&](int i) { got.push_back(i); });
      for (int i = 0; i < n; ++i)
        if (boxes[std::size_t(i)].overlaps(qb)) want.push_back(i);
      std::sort(got.begin(), got.end());
      CHECK(got == want);
    }
    // Nearest box to a point (ties: the first index), with and without a cutoff.
    for (int q = 0; q < 20; ++q) {
      const V p(test::uniform(rng, -150, 150), test::uniform(rng, -150, 150));
      Box2 pb;
      pb.add(p);
      const double cutoff = q % 2 ? 5.0 : std::numeric_limits<double>::infinity();
      int which = -2;
      // floor(gap) of a node's box never exceeds that of a box inside it: a valid bound.
      const double got = tree.nearest([&](const Box2& b) { return std::floor(b.gap(pb)); },
                                      [&](int i) { return std::floor(boxes[std::size_t(i)].gap(pb)); }, cutoff, &which);
      double want = cutoff;
      int want_i = -1;
      for (int i = 0; i < n; ++i) {
        const double d = std::floor(boxes[std::size_t(i)].gap(pb));  // integer values: many ties
        if (d < want) want = d, want_i = i;
      }
      CHECK(got == want);
      CHECK(which == want_i);
    }
    // All overlapping pairs, each once.
    std::vector<std::pair<int, int>> got, want;
    tree.overlapping_pairs([&](int i, int j) { got.emplace_back(i, j); });
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (boxes[std::size_t(i)].overlaps(boxes[std::size_t(j)])) want.emplace_back(i, j);
    std::sort(got.begin(), got.end());
    CHECK(got == want);
  }
}

TEST_CASE("scale: IndexedPolygon queries and grid fill equal the all-edges scans", "[scale]") {
  auto rng = test::make_rng(1103);
  int inside = 0, boundary = 0, outside = 0;
  for (int round = 0; round < (test::kSanitized ? 30 : 120); ++round) {
    const bool lattice = round % 3 == 0;
    const int n = 3 + int(rng() % (round % 4 == 0 ? 400 : 30));
    // Star-shaped polygons are simple (up to collinear lattice points, which the queries accept).
    Points2 p = random_polygon(rng, n, true, lattice);
    if (!lattice) p *= 100.0;
    const IndexedPolygon ip(p);
    const double ext = lattice ? 6.0 : 150.0;
    auto random_point = [&]() -> V {
      switch (rng() % 4) {
        case 0: return p.row(int(rng() % n)).transpose();  // a vertex
        case 1: {                                          // a point on an edge
          const int k = int(rng() % n);
          const V a = p.row(k).transpose(), b = p.row((k + 1) % n).transpose();
          return a + (lattice ? 0.5 : test::uniform(rng, 0, 1)) * (b - a);
        }
        default: {
          V q(test::uniform(rng, -ext, ext), test::uniform(rng, -ext, ext));
          if (lattice) q = q.array().round();
          return q;
        }
      }
    };
    for (int q = 0; q < 60; ++q) {
      const V x = random_point(), y = random_point();
      CAPTURE(round, n, x, y);
      const bool in = point_in_polygon(x, p);
      REQUIRE(ip.contains(x) == in);
      const double want = point_polygon(x, p).distance;
      const double got = ip.point_distance(x);
      REQUIRE(got == want);
      REQUIRE(std::signbit(got) == std::signbit(want));
      const double want_seg = segment_polygon(x, y, p).distance;
      REQUIRE(ip.segment_distance(x, y) == want_seg);
      // With a cutoff: exact below it (bit for bit, the sign of a boundary point too), some
      // value at or above it otherwise.
      const double cut = test::uniform(rng, -1, 0.5 * ext);
      const double gc = ip.point_distance(x, cut), sc = ip.segment_distance(x, y, cut);
      if (want < cut) {
        REQUIRE(gc == want);
        REQUIRE(std::signbit(gc) == std::signbit(want));
      } else {
        REQUIRE(gc >= cut);
      }
      if (want_seg < cut) REQUIRE(sc == want_seg); else REQUIRE(sc >= cut);
      (want == 0 ? boundary : in ? inside : outside) += 1;
    }
    // The grid fill: every cell of a grid over the polygon's box grown by cap, starting at cap.
    const double h = lattice ? 0.25 : test::uniform(rng, 2.0, 12.0), cap = lattice ? 1.3 : test::uniform(rng, 5.0, 40.0);
    const V origin = ip.box().lo - V(cap + 3 * h, cap + 3 * h);
    const int nx = int(std::ceil((ip.box().hi.x() - origin.x() + cap + 3 * h) / h)) + 1;
    const int ny = int(std::ceil((ip.box().hi.y() - origin.y() + cap + 3 * h) / h)) + 1;
    std::vector<double> grid(std::size_t(nx) * std::size_t(ny), cap);
    auto centre = [&](int i, int j) -> V { return origin + h * V(i, j); };
    // A sub-window (as the grid planner's per-obstacle window), the rest must stay untouched.
    const int i0 = int(rng() % 3), j0 = int(rng() % 3), i1 = nx - 1 - int(rng() % 3), j1 = ny - 1 - int(rng() % 3);
    REQUIRE(ip.fill_grid(i0, i1, j0, j1, cap, centre,
                         [&](int i, int j) -> double& { return grid[std::size_t(j) * std::size_t(nx) + std::size_t(i)]; },
                         [] { return true; }));
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double d = point_polygon(centre(i, j), p).distance;
        const bool in_window = i >= i0 && i <= i1 && j >= j0 && j <= j1;
        const double want = in_window ? std::clamp(d, -cap, cap) : cap;
        CAPTURE(round, i, j, d);
        REQUIRE(grid[std::size_t(j) * std::size_t(nx) + std::size_t(i)] == want);
      }
  }
  CHECK(inside > 100);
  CHECK(outside > 100);
  CHECK(boundary > 100);
}
