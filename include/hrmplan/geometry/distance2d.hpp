#pragma once
/// \file
/// Exact planar distances between points, segments, discs, polygons and circular arcs.
///
/// These closed forms are the exact path for 2-D clearance decisions (a capsule's clearance
/// is the distance from its segment minus its radius). Templated on the scalar type; all
/// functions are branch-light and allocation-free. Degenerate input is handled: a segment
/// whose ends coincide is a point, a zero-span arc is a point.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrmplan {

template <class Scalar>
using Vec2 = Eigen::Matrix<Scalar, 2, 1>;

/// Closest points of two sets and their distance. `on_first` lies on the first argument,
/// `on_second` on the second; at distance 0 they coincide (or are any common point).
template <class Scalar>
struct Closest2 {
  Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< Euclidean distance (>= 0)
  Vec2<Scalar> on_first = Vec2<Scalar>::Zero();               ///< witness on the first set
  Vec2<Scalar> on_second = Vec2<Scalar>::Zero();              ///< witness on the second set
};

/// Parameter t in [0, 1] of the point of segment [a, b] closest to p (0 for a point segment).
template <class Scalar>
Scalar closest_segment_parameter(const Vec2<Scalar>& p, const Vec2<Scalar>& a, const Vec2<Scalar>& b) {
  const Vec2<Scalar> d = b - a;
  const Scalar dd = d.squaredNorm();
  if (!(dd > Scalar(0))) return Scalar(0);
  return std::clamp((p - a).dot(d) / dd, Scalar(0), Scalar(1));
}

/// Distance from point p to segment [a, b]; witnesses: p and the closest segment point.
template <class Scalar>
Closest2<Scalar> point_segment(const Vec2<Scalar>& p, const Vec2<Scalar>& a, const Vec2<Scalar>& b) {
  const Vec2<Scalar> q = a + closest_segment_parameter(p, a, b) * (b - a);
  return {(p - q).norm(), p, q};
}

/// Signed area test: > 0 when c lies left of the directed line a -> b.
template <class Scalar>
Scalar orient(const Vec2<Scalar>& a, const Vec2<Scalar>& b, const Vec2<Scalar>& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

/// True when closed segments [a0, a1] and [b0, b1] share a point (touching counts).
template <class Scalar>
bool segments_intersect(const Vec2<Scalar>& a0, const Vec2<Scalar>& a1, const Vec2<Scalar>& b0,
                        const Vec2<Scalar>& b1) {
  // Disjoint bounding boxes: no common point. Exact, and it keeps rounding noise in the signs
  // below from reading two separate collinear segments (the links of a straight arm) as crossing.
  if (std::max(a0.x(), a1.x()) < std::min(b0.x(), b1.x()) || std::max(b0.x(), b1.x()) < std::min(a0.x(), a1.x()) ||
      std::max(a0.y(), a1.y()) < std::min(b0.y(), b1.y()) || std::max(b0.y(), b1.y()) < std::min(a0.y(), a1.y()))
    return false;
  const Scalar d1 = orient(b0, b1, a0), d2 = orient(b0, b1, a1);
  const Scalar d3 = orient(a0, a1, b0), d4 = orient(a0, a1, b1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  // Collinear or touching cases: an endpoint on the other segment.
  auto on = [](const Vec2<Scalar>& p, const Vec2<Scalar>& q, const Vec2<Scalar>& r, Scalar o) {
    return o == Scalar(0) && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(b0, b1, a0, d1) || on(b0, b1, a1, d2) || on(a0, a1, b0, d3) || on(a0, a1, b1, d4);
}

/// Distance between segments [a0, a1] and [b0, b1] (0 when they cross or touch).
template <class Scalar>
Closest2<Scalar> segment_segment(const Vec2<Scalar>& a0, const Vec2<Scalar>& a1, const Vec2<Scalar>& b0,
                                 const Vec2<Scalar>& b1) {
  if (segments_intersect(a0, a1, b0, b1)) {
    // Witness: the crossing point (or a shared endpoint for collinear overlaps).
    const Vec2<Scalar> da = a1 - a0, db = b1 - b0;
    const Scalar den = da.x() * db.y() - da.y() * db.x();
    Vec2<Scalar> x;
    if (den != Scalar(0)) {
      const Scalar t = ((b0.x() - a0.x()) * db.y() - (b0.y() - a0.y()) * db.x()) / den;
      x = a0 + std::clamp(t, Scalar(0), Scalar(1)) * da;
    } else {
      // Parallel (collinear) overlap: the endpoint nearest the other segment (one of the four
      // lies on it; a0 and b0 alone can both miss it, as for [0, 2] and [3, 1]).
      const Scalar e[4] = {point_segment(a0, b0, b1).distance, point_segment(a1, b0, b1).distance,
                           point_segment(b0, a0, a1).distance, point_segment(b1, a0, a1).distance};
      const int k = int(std::min_element(e, e + 4) - e);
      x = k == 0 ? a0 : k == 1 ? a1 : k == 2 ? b0 : b1;
    }
    return {Scalar(0), x, x};
  }
  // Disjoint segments: the minimum is attained at an endpoint of one of them.
  Closest2<Scalar> best;
  auto consider = [&best](const Closest2<Scalar>& c, bool swap) {
    if (c.distance < best.distance) best = swap ? Closest2<Scalar>{c.distance, c.on_second, c.on_first} : c;
  };
  consider(point_segment(a0, b0, b1), false);
  consider(point_segment(a1, b0, b1), false);
  consider(point_segment(b0, a0, a1), true);
  consider(point_segment(b1, a0, a1), true);
  return best;
}

/// Signed distance from p to a disc (negative inside); witness on the circle boundary.
template <class Scalar>
Closest2<Scalar> point_disc(const Vec2<Scalar>& p, const Vec2<Scalar>& center, Scalar radius) {
  const Vec2<Scalar> d = p - center;
  const Scalar n = d.norm();
  const Vec2<Scalar> dir = n > Scalar(0) ? Vec2<Scalar>(d / n) : Vec2<Scalar>(Scalar(1), Scalar(0));
  return {n - radius, p, center + radius * dir};
}

/// Signed distance from segment [a, b] to a disc (negative when the segment enters it by
/// that much: radius minus the centre's distance to the segment).
template <class Scalar>
Closest2<Scalar> segment_disc(const Vec2<Scalar>& a, const Vec2<Scalar>& b, const Vec2<Scalar>& center,
                              Scalar radius) {
  const Closest2<Scalar> c = point_segment(center, a, b);
  const Closest2<Scalar> d = point_disc(c.on_second, center, radius);
  return {d.distance, c.on_second, d.on_second};
}

/// True when p lies inside or on the closed polygon given by the rows of `poly` (N x 2).
template <class Scalar, class Derived>
bool point_in_polygon(const Vec2<Scalar>& p, const Eigen::MatrixBase<Derived>& poly) {
  bool inside = false;
  const Eigen::Index n = poly.rows();
  for (Eigen::Index i = 0, j = n - 1; i < n; j = i++) {
    const Vec2<Scalar> a = poly.row(j).transpose().template cast<Scalar>();
    const Vec2<Scalar> b = poly.row(i).transpose().template cast<Scalar>();
    if (point_segment(p, a, b).distance == Scalar(0)) return true;  // on the boundary
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const Scalar x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

/// Signed distance from p to a solid polygon (negative inside); witness on its boundary.
template <class Scalar, class Derived>
Closest2<Scalar> point_polygon(const Vec2<Scalar>& p, const Eigen::MatrixBase<Derived>& poly) {
  Closest2<Scalar> best;
  const Eigen::Index n = poly.rows();
  for (Eigen::Index i = 0, j = n - 1; i < n; j = i++) {
    const Closest2<Scalar> c = point_segment(p, Vec2<Scalar>(poly.row(j).transpose().template cast<Scalar>()),
                                             Vec2<Scalar>(poly.row(i).transpose().template cast<Scalar>()));
    if (c.distance < best.distance) best = c;
  }
  if (point_in_polygon(p, poly)) best.distance = -best.distance;
  return best;
}

/// Distance from segment [a, b] to a solid polygon: 0 when the segment touches or enters it;
/// otherwise the distance to its boundary.
template <class Scalar, class Derived>
Closest2<Scalar> segment_polygon(const Vec2<Scalar>& a, const Vec2<Scalar>& b,
                                 const Eigen::MatrixBase<Derived>& poly) {
  if (point_in_polygon(a, poly)) return {Scalar(0), a, a};
  Closest2<Scalar> best;
  const Eigen::Index n = poly.rows();
  for (Eigen::Index i = 0, j = n - 1; i < n; j = i++) {
    const Closest2<Scalar> c = segment_segment(a, b, Vec2<Scalar>(poly.row(j).transpose().template cast<Scalar>()),
                                               Vec2<Scalar>(poly.row(i).transpose().template cast<Scalar>()));
    if (c.distance < best.distance) best = c;
  }
  return best;
}

/// A circular arc, counter-clockwise from angle `start` through `span` radians
/// (0 <= span <= 2 pi; span = 2 pi is the full circle).
template <class Scalar>
struct ArcGeometry {
  Vec2<Scalar> center = Vec2<Scalar>::Zero();
  Scalar radius = 0;
  Scalar start = 0;
  Scalar span = 0;

  /// Builds the arc of formats.md: counter-clockwise from `start` to `end`; an end - start
  /// of 2 pi or more is the full circle; a negative one wraps (CCW from start round to end).
  static ArcGeometry from_angles(const Vec2<Scalar>& c, Scalar r, Scalar start_angle, Scalar end_angle) {
    const Scalar two_pi = Scalar(2 * 3.14159265358979323846);
    Scalar span = end_angle - start_angle;
    if (span >= two_pi) {
      span = two_pi;
    } else {
      span = std::fmod(span, two_pi);
      if (span < Scalar(0)) span += two_pi;
    }
    return {c, r, start_angle, span};
  }

  /// True when the direction at angle `theta` lies within the arc's angular range.
  bool contains_angle(Scalar theta) const {
    const Scalar two_pi = Scalar(2 * 3.14159265358979323846);
    if (span >= two_pi) return true;
    Scalar t = std::fmod(theta - start, two_pi);
    if (t < Scalar(0)) t += two_pi;
    return t <= span;
  }

  /// Point at angle start + t (t in [0, span]).
  Vec2<Scalar> point_at(Scalar t) const {
    using std::cos;
    using std::sin;
    return center + radius * Vec2<Scalar>(cos(start + t), sin(start + t));
  }
  Vec2<Scalar> first() const { return point_at(Scalar(0)); }
  Vec2<Scalar> last() const { return point_at(span); }
};

/// Distance from p to an arc; witness on the arc.
template <class Scalar>
Closest2<Scalar> point_arc(const Vec2<Scalar>& p, const ArcGeometry<Scalar>& arc) {
  using std::atan2;
  const Vec2<Scalar> d = p - arc.center;
  const Scalar n = d.norm();
  if (n > Scalar(0) && arc.contains_angle(atan2(d.y(), d.x()))) {
    const Vec2<Scalar> q = arc.center + arc.radius * (d / n);
    return {std::abs(n - arc.radius), p, q};
  }
  // Outside the angular range (or at the centre): nearest end point.
  const Vec2<Scalar> e0 = arc.first(), e1 = arc.last();
  const Scalar d0 = (p - e0).norm(), d1 = (p - e1).norm();
  return d0 <= d1 ? Closest2<Scalar>{d0, p, e0} : Closest2<Scalar>{d1, p, e1};
}

/// Distance from segment [a, b] to an arc (0 when they touch or cross).
///
/// The minimum is at a crossing, at an end of either curve, or at an interior critical pair
/// where the arc's radius is perpendicular to the segment (q = c +- r n, n the segment normal).
template <class Scalar>
Closest2<Scalar> segment_arc(const Vec2<Scalar>& a, const Vec2<Scalar>& b, const ArcGeometry<Scalar>& arc) {
  using std::atan2;
  using std::sqrt;
  Closest2<Scalar> best;
  auto consider = [&best](const Closest2<Scalar>& c) {
    if (c.distance < best.distance) best = c;
  };
  // Crossings of the segment with the full circle that fall inside the arc's range.
  const Vec2<Scalar> d = b - a, f = a - arc.center;
  const Scalar A = d.squaredNorm();
  if (A > Scalar(0)) {
    // disc = B^2 - A (|f|^2 - r^2) = A r^2 - (d x f)^2 (Lagrange's identity), written so that it
    // does not cancel: B^2 - A |f|^2 lost the sign of disc when the segment passed within
    // sqrt(eps) |f| of the circle (float called a segment 0.0017 from a point-like arc crossing;
    // found by the fuzz campaign).
    const Scalar B = f.dot(d), cr = d.x() * f.y() - d.y() * f.x();
    const Scalar disc = A * (arc.radius * arc.radius) - cr * cr;
    if (disc >= Scalar(0)) {
      const Scalar s = sqrt(disc);
      for (Scalar t : {(-B - s) / A, (-B + s) / A}) {
        if (t >= Scalar(0) && t <= Scalar(1)) {
          const Vec2<Scalar> x = a + t * d;
          const Vec2<Scalar> r = x - arc.center;
          if (arc.contains_angle(atan2(r.y(), r.x()))) return {Scalar(0), x, x};
        }
      }
    }
    // Interior critical points: radial direction perpendicular to the segment.
    const Vec2<Scalar> nrm = Vec2<Scalar>(-d.y(), d.x()) / sqrt(A);
    for (Scalar sign : {Scalar(1), Scalar(-1)}) {
      const Vec2<Scalar> q = arc.center + sign * arc.radius * nrm;
      if (!arc.contains_angle(atan2(sign * nrm.y(), sign * nrm.x()))) continue;
      const Scalar t = (q - a).dot(d) / A;
      if (t > Scalar(0) && t < Scalar(1)) {
        const Vec2<Scalar> p = a + t * d;
        consider({(p - q).norm(), p, q});
      }
    }
  }
  // Segment ends against the arc, arc ends against the segment.
  consider(point_arc(a, arc));
  consider(point_arc(b, arc));
  for (const Vec2<Scalar>& e : {arc.first(), arc.last()}) {
    const Closest2<Scalar> c = point_segment(e, a, b);
    consider({c.distance, c.on_second, e});
  }
  return best;
}

}  // namespace hrmplan
