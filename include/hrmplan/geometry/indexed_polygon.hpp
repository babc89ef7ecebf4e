#pragma once
/// \file
/// A solid simple polygon with a BVH over its edges (BoxTree): the exact point and segment
/// distances of distance2d.hpp (point_polygon, point_in_polygon, segment_polygon) at a cost that
/// grows with the edges near the query instead of with all n edges, and a grid fill whose cost
/// grows with cells x log n, not with cells x vertices.
///
/// **Same values.** Every result is computed by the same per-edge functions, on the edges in
/// the same orientation (points[k-1] -> points[k]) as the all-edges scans, and the pruning bounds
/// are lowered by a rounding allowance, so the values are bit for bit those of the scans
/// (tests/cpp/test_scale.cpp compares them on random polygons).

#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/scene/scene.hpp"

#include <functional>
#include <limits>
#include <vector>

namespace hrmplan {

class IndexedPolygon {
public:
  IndexedPolygon() = default;
  /// O(n log n). `points`: N x 2, N >= 3, finite (the caller validates simplicity).
  explicit IndexedPolygon(const Points2& points);

  const Points2& points() const { return points_; }
  const Box2& box() const { return box_; }

  /// == point_in_polygon(p, points()): inside or on the boundary.
  bool contains(const Vec2<double>& p) const;
  /// == point_polygon(p, points()).distance: signed (negative inside, -0 on the boundary). With a
  /// `cutoff`, a point outside at `cutoff` or farther gets some value >= cutoff instead (the
  /// search stops there: a caller that only needs what is nearer pays for what is near).
  double point_distance(const Vec2<double>& p, double cutoff = std::numeric_limits<double>::infinity()) const;
  /// == segment_polygon(a, b, points()).distance: 0 when the segment touches or enters; with a
  /// `cutoff`, some value >= cutoff where the distance is at least that.
  double segment_distance(const Vec2<double>& a, const Vec2<double>& b,
                          double cutoff = std::numeric_limits<double>::infinity()) const;

  /// The cells of a grid whose centre of cell (i, j) is `centre(i, j)` (the caller's own
  /// expression, so that the values match its point queries bit for bit), i in [i0, i1], j in
  /// [j0, j1], are lowered in place to min(value, d), d = point_distance(centre(i, j)), wherever
  /// |d| < cap; `value(i, j)` is the cell's storage. Requires every value <= cap already (cells
  /// farther than cap outside are left alone). Cells deeper than cap inside get min(value, -cap):
  /// negative like d, not its exact depth. `keep_going()` is asked every few hundred edges and
  /// rows; when it says false the fill stops early (values then lie between the old and the
  /// full result) and fill_grid returns false. Cost: O(n + cells x log n + crossings): one BVH
  /// query per cell (cut off beyond cap) and one crossing list per row.
  bool fill_grid(int i0, int i1, int j0, int j1, double cap, const std::function<Vec2<double>(int, int)>& centre,
                 const std::function<double&(int, int)>& value, const std::function<bool()>& keep_going) const;

private:
  Vec2<double> a(int k) const;  // edge k runs a(k) -> b(k) = points[k-1] -> points[k]
  Vec2<double> b(int k) const { return points_.row(k).transpose(); }
  double slack(const Vec2<double>& p) const;  // rounding allowance of the pruning bounds near p
  double min_edge_distance(const Vec2<double>& p, double cutoff = std::numeric_limits<double>::infinity()) const;
  bool odd_crossings(const Vec2<double>& p) const;

  Points2 points_;
  Box2 box_;
  double scale_ = 0;  // largest |coordinate|
  BoxTree tree_;
};

}  // namespace hrmplan
