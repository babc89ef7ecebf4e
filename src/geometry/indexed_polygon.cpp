// A polygon with a BVH over its edges (indexed_polygon.hpp).
#include "hrmplan/geometry/indexed_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrmplan {

using V = Vec2<double>;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

IndexedPolygon::IndexedPolygon(const Points2& points) : points_(points) {
  const int n = int(points_.rows());
  std::vector<Box2> boxes(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    boxes[std::size_t(k)] = segment_box(a(k), b(k));
    box_.add(boxes[std::size_t(k)]);
  }
  scale_ = n > 0 ? points_.cwiseAbs().maxCoeff() : 0.0;
  tree_ = BoxTree(std::move(boxes));
}

V IndexedPolygon::a(int k) const { return points_.row(k == 0 ? points_.rows() - 1 : k - 1).transpose(); }

double IndexedPolygon::slack(const V& p) const {
  // Computed per-edge distances and crossing abscissae may differ from the exact ones (and lie a
  // few ulps outside an edge's box) by rounding: far below this allowance.
  return 1e-9 * (scale_ + p.cwiseAbs().maxCoeff() + 1.0);
}

double IndexedPolygon::min_edge_distance(const V& p, double cutoff) const {
  Box2 pb;
  pb.add(p);
  const double s = slack(p);
  return tree_.nearest([&](const Box2& bx) { return std::max(0.0, bx.gap(pb) - s); },
                       [&](int k) { return point_segment(p, a(k), b(k)).distance; }, cutoff);
}

bool IndexedPolygon::odd_crossings(const V& p) const {
  // point_in_polygon's crossing rule, on the edges that can straddle the horizontal through p
  // and reach right of p.
  const double s = slack(p);
  bool inside = false;
  tree_.descend([&](const Box2& bx) { return bx.lo.y() <= p.y() && p.y() <= bx.hi.y() && p.x() < bx.hi.x() + s; },
                [&](int k) {
                  const V ea = a(k), eb = b(k);
                  if ((ea.y() > p.y()) != (eb.y() > p.y())) {
                    const double x = ea.x() + (p.y() - ea.y()) * (eb.x() - ea.x()) / (eb.y() - ea.y());
                    if (p.x() < x) inside = !inside;
                  }
                });
  return inside;
}

bool IndexedPolygon::contains(const V& p) const {
  // On the boundary when some edge is at distance 0: only edges whose (slightly grown) box holds p.
  const double s = slack(p);
  Box2 q;
  q.add(V(p.array() - s));
  q.add(V(p.array() + s));
  bool boundary = false;
  tree_.overlapping(q, [&](int k) {
    boundary = point_segment(p, a(k), b(k)).distance == 0.0;
    return !boundary;
  });
  return boundary || odd_crossings(p);
}

double IndexedPolygon::point_distance(const V& p, double cutoff) const {
  if (!(cutoff > 0) || std::isinf(cutoff)) {
    const double d = min_edge_distance(p);
    // d == 0 is the boundary, which point_in_polygon counts as inside.
    return (d == 0.0 || odd_crossings(p)) ? -d : d;
  }
  // Inside, the (negative) value is below any cutoff: exact; outside, the search stops at it.
  if (odd_crossings(p)) return -min_edge_distance(p);
  const double d = min_edge_distance(p, std::max(cutoff, 0.0));
  return d == 0.0 ? -d : d;
}

double IndexedPolygon::segment_distance(const V& p, const V& q, double cutoff) const {
  if (contains(p)) return 0.0;
  const Box2 sb = segment_box(p, q);
  const double s = slack(V(p.cwiseAbs().cwiseMax(q.cwiseAbs())));
  return tree_.nearest([&](const Box2& bx) { return std::max(0.0, bx.gap(sb) - s); },
                       [&](int k) { return segment_segment(p, q, a(k), b(k)).distance; }, cutoff);
}

bool IndexedPolygon::fill_grid(int i0, int i1, int j0, int j1, double cap, const std::function<V(int, int)>& centre,
                               const std::function<double&(int, int)>& value,
                               const std::function<bool()>& keep_going) const {
  if (i1 < i0 || j1 < j0) return true;
  const int nx = i1 - i0 + 1, ny = j1 - j0 + 1;
  // The grid's geometry from its own centres (origin and spacing): only to choose which cells
  // to visit, with a margin of a cell; the values come from centre() itself.
  const V c00 = centre(i0, j0);
  const double h = std::max(nx > 1 ? centre(i0 + 1, j0).x() - c00.x() : 0.0, ny > 1 ? centre(i0, j0 + 1).y() - c00.y() : 0.0);
  if (!(h > 0)) {
    // A single cell: the point query itself.
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        double& c = value(i, j);
        c = std::min(c, std::max(point_distance(centre(i, j)), -cap));
      }
    return true;
  }
  auto row = [&](double y) { return (y - c00.y()) / h; };
  // An index from a real one, clamped in double first (no int overflow for far-away edges).
  auto clampi = [](double v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : int(v); };
  const double R = cap + 2 * h + 1e-9 * (scale_ + std::abs(c00.x()) + std::abs(c00.y()) + 1.0);
  std::vector<double> u(std::size_t(nx) * std::size_t(ny), kInf);  // unsigned distance to the boundary, within R
  auto at = [&](int i, int j) -> double& { return u[std::size_t(j - j0) * std::size_t(nx) + std::size_t(i - i0)]; };
  std::vector<double> row_y(static_cast<std::size_t>(ny));
  for (int j = j0; j <= j1; ++j) row_y[std::size_t(j - j0)] = centre(i0, j).y();
  // Crossing abscissae per row (point_in_polygon's rule with the cell centre's y), in CSR form.
  std::vector<int> count(std::size_t(ny) + 1, 0);
  std::vector<std::pair<int, double>> crossings;
  const int n = int(points_.rows());
  for (int k = 0; k < n; ++k) {
    if ((k & 255) == 0 && !keep_going()) return false;
    const V ea = a(k), eb = b(k);
    const int jl = clampi(j0 + std::floor(row(std::min(ea.y(), eb.y()))) - 1, j0, j1 + 1);
    const int jh = clampi(j0 + std::ceil(row(std::max(ea.y(), eb.y()))) + 1, j0 - 1, j1);
    for (int j = jl; j <= jh; ++j) {
      const double py = row_y[std::size_t(j - j0)];
      if ((ea.y() > py) != (eb.y() > py))
        crossings.emplace_back(j - j0, ea.x() + (py - ea.y()) * (eb.x() - ea.x()) / (eb.y() - ea.y()));
    }
  }
  // Unsigned distances within R of the boundary, cell by cell through the BVH (exact below the
  // cutoff R): ~log n box tests per cell, instead of stamping every edge's neighbourhood (which
  // costs (R / h)^2 cells per edge however short the edge is).
  for (int j = j0; j <= j1; ++j) {
    if ((j & 15) == 0 && !keep_going()) return false;
    for (int i = i0; i <= i1; ++i) {
      const V p = centre(i, j);
      Box2 pb;
      pb.add(p);
      const double s = slack(p);
      const double v = tree_.nearest([&](const Box2& bx) { return std::max(0.0, bx.gap(pb) - s); },
                                     [&](int k) { return point_segment(p, a(k), b(k)).distance; }, R);
      if (v < R) at(i, j) = v;
    }
  }
  for (const auto& c : crossings) ++count[std::size_t(c.first) + 1];
  for (int j = 0; j < ny; ++j) count[std::size_t(j) + 1] += count[std::size_t(j)];
  std::vector<double> xs(crossings.size());
  {
    std::vector<int> fillp(count.begin(), count.end() - 1);
    for (const auto& c : crossings) xs[std::size_t(fillp[std::size_t(c.first)]++)] = c.second;
  }
  for (int j = j0; j <= j1; ++j) {
    if ((j & 63) == 0 && !keep_going()) return false;
    const auto first = xs.begin() + count[std::size_t(j - j0)], last = xs.begin() + count[std::size_t(j - j0) + 1];
    std::sort(first, last);
    // Parity of the crossings right of the cell centre (p.x < x), walking the row left to right.
    auto next = first;
    for (int i = i0; i <= i1; ++i) {
      const double px = centre(i, j).x();
      while (next != last && !(px < *next)) ++next;
      const bool inside_by_parity = ((last - next) & 1) != 0;
      const double d = at(i, j);
      const bool inside = d == 0.0 || inside_by_parity;
      double& c = value(i, j);
      if (inside)
        c = std::min(c, -std::min(d, cap));
      else if (d < cap)
        c = std::min(c, d);
    }
  }
  return true;
}

}  // namespace hrmplan
