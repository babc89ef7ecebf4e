#pragma once
// The planar side of the 3-D corner queries (private): the E1 chord cover of one corner in the
// paper's frame and exact signed planar distances from it to points, discs and convex polygons.
//
// The cover comes from the envelope module (CornerEnvelope). The planar distances are the
// exact distance2d.hpp closed forms on that cover polygon: unlike planar_clearance.hpp they
// carry no rounding guard and report a common point of overlapping sets, which the 3-D
// product-set distances below need (the extruded-scene tests compare them with
// planar_clearance.hpp's circle_clearance / polygon_clearance).

#include "hrmplan/core/error.hpp"
#include "hrmplan/envelope/corner_envelope.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/scene/scene.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace hrmplan::detail {

struct PlanarCover {
  double alpha = 0, L = 1;
  bool straight = true;  // alpha treated as 0: the cover is the segment (-L, 0) .. (L, 0)
  int segments = 0;      // K chords of E1
  double error = 0;      // Hausdorff excess of the cover over R
  Points2 polygon;       // O, E1(1), ..., E1(0) ((K + 2) x 2, counter-clockwise); straight: 2 x 2
};

// The E1 chord cover of the envelope module (CornerEnvelope::centreline_cover with the fewest
// chords whose error is <= tolerance: the cover SweepRegion::add_corner uses, so 3-D distances
// on extruded scenes equal the planar clearance queries').
inline PlanarCover make_planar_cover(double alpha, double L, double tolerance) {
  PlanarCover c;
  c.alpha = alpha;
  c.L = L;
  c.straight = !(alpha > 0);
  if (c.straight) {
    c.polygon.resize(2, 2);
    c.polygon << -L, 0, L, 0;
    return c;
  }
  const CornerEnvelope<double> env(alpha, L, 0.0);
  c.segments = env.centreline_segments_for(tolerance);
  c.error = env.centreline_chord_error(c.segments);
  c.polygon = env.centreline_cover(c.segments);
  return c;
}

// Signed planar distance (negative inside) from the cover to a point; witness on the cover.
struct Planar {
  double distance;
  Eigen::Vector2d on_cover, on_other;
};

inline Planar cover_point(const PlanarCover& c, const Eigen::Vector2d& p) {
  if (c.straight) {
    const Closest2<double> r = point_segment<double>(p, c.polygon.row(0).transpose(), c.polygon.row(1).transpose());
    return {r.distance, r.on_second, p};
  }
  const Closest2<double> r = point_polygon<double>(p, c.polygon);
  return {r.distance, r.distance < 0 ? p : Eigen::Vector2d(r.on_second), p};
}

inline Planar cover_disc(const PlanarCover& c, const Eigen::Vector2d& centre, double radius) {
  Planar p = cover_point(c, centre);
  const Eigen::Vector2d d = p.on_cover - centre;
  const double n = d.norm();
  p.on_other = n > 0 ? Eigen::Vector2d(centre + radius * d / n) : centre;
  if (p.distance >= radius) {
    p.distance -= radius;
  } else {
    // Overlap: -depth of the disc in the cover (a lower bound when the centre is outside).
    p.distance = std::min(0.0, p.distance - radius);
    if (p.distance < 0 && n == 0) p.on_other = centre;
  }
  return p;
}

// Convex or simple polygon `poly` (N x 2). Overlap gives 0 or minus the deepest vertex depth.
inline Planar cover_polygon(const PlanarCover& c, const Points2& poly) {
  Planar best{std::numeric_limits<double>::infinity(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const Eigen::Index n = c.polygon.rows(), m = poly.rows();
  const Eigen::Index ne = c.straight ? 1 : n;
  for (Eigen::Index i = 0; i < ne; ++i) {
    const Eigen::Vector2d a = c.polygon.row(i).transpose(), b = c.polygon.row((i + 1) % n).transpose();
    for (Eigen::Index j = 0; j < m; ++j) {
      const Closest2<double> r =
          segment_segment<double>(a, b, poly.row(j).transpose(), poly.row((j + 1) % m).transpose());
      if (r.distance < best.distance) best = {r.distance, r.on_first, r.on_second};
    }
  }
  // Containment without crossing edges: one polygon holds a vertex of the other.
  double depth = 0;
  bool inside = best.distance == 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Vector2d v = poly.row(j).transpose();
    if (!c.straight && point_in_polygon(v, c.polygon)) {
      inside = true;
      const double d = -point_polygon<double>(v, c.polygon).distance;
      if (d > depth) {
        depth = d;
        best.on_cover = v;
        best.on_other = v;
      }
    }
  }
  if (!inside) {
    const Eigen::Vector2d v = c.polygon.row(c.straight ? 0 : 1).transpose();
    if (point_in_polygon(v, poly)) {
      inside = true;
      best.on_cover = best.on_other = v;
    }
  }
  if (inside) best.distance = -depth;
  return best;
}

}  // namespace hrmplan::detail
