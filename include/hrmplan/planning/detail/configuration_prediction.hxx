#pragma once
// Bodies of the templates declared in planning/configuration_prediction.hpp.

#include "hrmplan/core/error.hpp"
#include "hrmplan/core/numeric_range.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace hrmplan {
namespace detail {

/// "(x, y)" or "(x, y, z)" of a point or row.
template <class Derived>
std::string coords_text(const Eigen::DenseBase<Derived>& p) {
  std::string out = "(";
  for (Eigen::Index k = 0; k < p.size(); ++k) out += concat(k ? ", " : "", p(k));
  return out + ")";
}

template <class Derived>
bool coords_in_range(const Eigen::DenseBase<Derived>& p) {
  for (Eigen::Index k = 0; k < p.size(); ++k)
    if (!in_planar_range(p(k))) return false;
  return true;
}

template <class Scalar, int Dim>
void check_polyline(const PolylineRef<Scalar, Dim>& p, const char* name, Eigen::Index min_rows) {
  if (p.rows() < min_rows)
    raise<InvalidArgument>(name, ": expected at least ", min_rows, " points (", min_rows, " x ", Dim, "), got ", p.rows());
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (!p.row(i).allFinite())
      raise<InvalidArgument>(name, "[", i, "]: expected finite coordinates, got ", coords_text(p.row(i)));
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (!coords_in_range(p.row(i)))
      raise<InvalidArgument>(name, "[", i, "]: coordinates ", coords_text(p.row(i)), " are outside the valid range |x| <= ",
                             max_planar_magnitude_text<Scalar>(), " (core/numeric_range.hpp)");
}

template <class Scalar, int Dim>
void check_planar_point(const VecN<Scalar, Dim>& p, const char* name) {
  if (!p.allFinite()) raise<InvalidArgument>(name, ": expected a finite point, got ", coords_text(p));
  if (!coords_in_range(p))
    raise<InvalidArgument>(name, ": ", coords_text(p), " is outside the valid range |x| <= ",
                           max_planar_magnitude_text<Scalar>(), " (core/numeric_range.hpp)");
}

/// Cumulative arc length at every vertex (size M, first 0).
template <class Scalar, int Dim>
std::vector<Scalar> cumulative_length(const PolylineRef<Scalar, Dim>& p) {
  std::vector<Scalar> cum(std::size_t(p.rows()), Scalar(0));
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    cum[std::size_t(i)] = cum[std::size_t(i - 1)] + (p.row(i) - p.row(i - 1)).norm();
  return cum;
}

/// Roots t of |a + t (b - a) - c| = r on the closed segment (with a few-ulp slack at the ends, then
/// clamped, so that a crossing exactly at a vertex is not lost between two segments), smaller
/// first. Roots about the foot of the perpendicular (no cancellation for long segments), then one
/// Newton step on the squared distance.
template <class Scalar, int Dim>
int circle_segment_roots(const VecN<Scalar, Dim>& a, const VecN<Scalar, Dim>& b, const VecN<Scalar, Dim>& c, Scalar r,
                         Scalar out[2]) {
  using std::abs;
  using std::sqrt;
  using V = VecN<Scalar, Dim>;
  const V d = b - a, f = a - c;
  const Scalar A = d.squaredNorm();
  if (!(A > Scalar(0))) return 0;
  // Roots about the foot of the perpendicular from c: t = tc +- sqrt(r^2 - h^2) / |d|, with h the
  // distance from c to the line. The textbook discriminant B^2 - A C cancels catastrophically
  // when the segment is long compared with r (B^2 and A C agree to all their digits): a segment
  // 1e10 r long reported a "crossing" of a circle 6 r away from it (found by fuzz_numeric).
  // Here h comes from the perpendicular vector itself, accurate to rounding of |f|.
  const Scalar tc = -f.dot(d) / A;
  const V foot = f + tc * d;
  const Scalar h = foot.norm();
  if (h > r) return 0;
  const Scalar half = sqrt((r - h) * (r + h)) / sqrt(A);
  const Scalar t[2] = {tc - half, tc + half};
  const Scalar slack = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  int n = 0;
  for (int k = 0; k < (half == Scalar(0) ? 1 : 2); ++k) {
    Scalar tk = t[k];
    // Newton on g(t) = |f + t d|^2 - r^2 (skipped at a tangency, where g' vanishes).
    const V e = f + tk * d;
    const Scalar g1 = Scalar(2) * e.dot(d);
    if (abs(g1) > Scalar(1e-3) * sqrt(A) * r) tk -= (e.squaredNorm() - r * r) / g1;
    if (tk < -slack || tk > Scalar(1) + slack) continue;
    out[n++] = std::min(std::max(tk, Scalar(0)), Scalar(1));
  }
  return n;
}

}  // namespace detail

template <class Scalar, int Dim>
Scalar polyline_length(const PolylineRef<Scalar, Dim>& polyline) {
  detail::check_polyline<Scalar, Dim>(polyline, "polyline", 1);
  return detail::cumulative_length<Scalar, Dim>(polyline).back();
}

template <class Scalar, int Dim>
VecN<Scalar, Dim> polyline_point_at(const PolylineRef<Scalar, Dim>& polyline, Scalar s) {
  detail::check_polyline<Scalar, Dim>(polyline, "polyline", 1);
  if (!std::isfinite(double(s))) detail::raise<InvalidArgument>("s: expected a finite arc length, got ", s);
  const std::vector<Scalar> cum = detail::cumulative_length<Scalar, Dim>(polyline);
  const Eigen::Index m = polyline.rows();
  if (m == 1 || s <= Scalar(0)) return polyline.row(0).transpose();
  if (s >= cum.back()) return polyline.row(m - 1).transpose();
  for (Eigen::Index j = 0; j + 1 < m; ++j) {
    const Scalar len = cum[std::size_t(j + 1)] - cum[std::size_t(j)];
    if (s <= cum[std::size_t(j + 1)] && len > Scalar(0)) {
      const Scalar t = (s - cum[std::size_t(j)]) / len;
      return (polyline.row(j) + t * (polyline.row(j + 1) - polyline.row(j))).transpose();
    }
  }
  return polyline.row(m - 1).transpose();
}

template <class Scalar, int Dim>
PolylineProjection<Scalar, Dim> project_onto_polyline(const PolylineRef<Scalar, Dim>& polyline,
                                                      const VecN<Scalar, Dim>& p) {
  using V = VecN<Scalar, Dim>;
  detail::check_polyline<Scalar, Dim>(polyline, "polyline", 1);
  detail::check_planar_point<Scalar, Dim>(p, "p");
  const std::vector<Scalar> cum = detail::cumulative_length<Scalar, Dim>(polyline);
  PolylineProjection<Scalar, Dim> best;
  best.point = polyline.row(0).transpose();
  best.distance = (p - best.point).norm();
  for (Eigen::Index j = 0; j + 1 < polyline.rows(); ++j) {
    const V a = polyline.row(j).transpose(), b = polyline.row(j + 1).transpose();
    const V ab = b - a;
    const Scalar dd = ab.squaredNorm();
    // closest_segment_parameter(p, a, b) of distance2d.hpp, in any dimension
    const Scalar t = dd > Scalar(0) ? std::clamp((p - a).dot(ab) / dd, Scalar(0), Scalar(1)) : Scalar(0);
    const V q = a + t * ab;
    const Scalar d = (p - q).norm();
    if (d < best.distance) {
      best.distance = d;
      best.point = q;
      best.s = cum[std::size_t(j)] + t * (cum[std::size_t(j + 1)] - cum[std::size_t(j)]);
      best.segment = j;
    }
  }
  return best;
}

template <class Scalar, int Dim>
NodePrediction<Scalar, Dim> predict_nodes(const PolylineRef<Scalar, Dim>& reference,
                                          const VecN<Scalar, Dim>& previous, const VecN<Scalar, Dim>& target,
                                          Scalar link_length, int count, std::optional<Scalar> s_previous,
                                          PredictionRule rule) {
  using detail::raise;
  using V = VecN<Scalar, Dim>;
  detail::check_polyline<Scalar, Dim>(reference, "reference", 2);
  detail::check_planar_point<Scalar, Dim>(previous, "previous");
  detail::check_planar_point<Scalar, Dim>(target, "target");
  if (!(link_length > Scalar(0)) || !in_planar_range(link_length))
    raise<InvalidArgument>("link_length: expected a finite value in (0, ", max_planar_magnitude_text<Scalar>(), "], got ",
                           link_length);
  if (count < 1) raise<InvalidArgument>("count: expected >= 1 nodes, got ", count);
  if (rule != PredictionRule::first_beyond && rule != PredictionRule::nearest_target)
    raise<InvalidArgument>("rule: expected first_beyond or nearest_target, got ", int(rule));

  const std::vector<Scalar> cum = detail::cumulative_length<Scalar, Dim>(reference);
  const Scalar total = cum.back();
  const Eigen::Index m = reference.rows();
  if (s_previous) {
    const Scalar sp = *s_previous;
    if (!std::isfinite(double(sp)) || sp < Scalar(0) || sp > total * (Scalar(1) + Scalar(1e-12)))
      raise<InvalidArgument>("s_previous: expected an arc length in [0, ", total, "], got ", sp);
  }
  Scalar s0 = s_previous ? std::min(*s_previous, total) : project_onto_polyline<Scalar, Dim>(reference, previous).s;
  V g = previous;

  const V end = reference.row(m - 1).transpose();
  // "At the end": within a tiny fraction of a link of the end point (the format forbids a
  // zero-length last segment, so such a node has nothing after it).
  const Scalar at_end_tol = Scalar(1e-9) * link_length;

  std::vector<V> nodes;
  std::vector<Scalar> svals;
  NodePrediction<Scalar, Dim> out;
  out.status = PredictionStatus::ok;
  for (int k = 0; k < count; ++k) {
    // Segment holding s0: the last vertex at or before it.
    Eigen::Index j0 = 0;
    while (j0 + 2 < m && cum[std::size_t(j0 + 1)] <= s0) ++j0;
    bool found = false;
    V best_x = V::Zero();
    Scalar best_s = 0, best_key = std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index j = j0; j + 1 < m; ++j) {
      const Scalar len = cum[std::size_t(j + 1)] - cum[std::size_t(j)];
      if (!(len > Scalar(0))) continue;
      const V a = reference.row(j).transpose(), b = reference.row(j + 1).transpose();
      Scalar roots[2];
      const int n = detail::circle_segment_roots<Scalar, Dim>(a, b, g, link_length, roots);
      for (int r = 0; r < n; ++r) {
        const Scalar s = cum[std::size_t(j)] + roots[r] * len;
        if (!(s > s0)) continue;  // only ahead of the previous node
        const V x = a + roots[r] * (b - a);
        const Scalar key = rule == PredictionRule::first_beyond ? s : (x - target).norm();
        if (key < best_key || (key == best_key && s < best_s)) {
          best_key = key;
          best_s = s;
          best_x = x;
          found = true;
        }
      }
      if (found && rule == PredictionRule::first_beyond) break;  // later segments are farther along
    }
    if (found) {
      nodes.push_back(best_x);
      svals.push_back(best_s);
      g = best_x;
      s0 = best_s;
      continue;
    }
    const Scalar d_end = (end - g).norm();
    if (d_end <= at_end_tol) {
      out.status = k == 0 ? PredictionStatus::at_end : PredictionStatus::reached_end;
      if (k == 0) out.message = "the previous node is the end of the reference: nothing left to predict";
    } else if (d_end <= link_length) {
      nodes.push_back(end);
      svals.push_back(total);
      out.status = PredictionStatus::reached_end;
      out.message = detail::concat("node ", k, " is the end of the reference, ", d_end, " from its predecessor (",
                                   "link length ", link_length, ")");
    } else {
      out.status = PredictionStatus::no_intersection;
      out.message = detail::concat("node ", k, ": no point of the reference beyond arc length ", s0, " (of ", total,
                                   ") lies at ", link_length, " from ", detail::coords_text(g),
                                   " and its end is ", d_end, " away");
    }
    break;
  }
  out.nodes.resize(Eigen::Index(nodes.size()), Dim);
  out.s.resize(Eigen::Index(nodes.size()));
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    out.nodes.row(Eigen::Index(i)) = nodes[i].transpose();
    out.s(Eigen::Index(i)) = svals[i];
  }
  return out;
}

}  // namespace hrmplan
