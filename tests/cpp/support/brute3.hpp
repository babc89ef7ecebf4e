#pragma once
// Brute-force 3-D references for the cover tests (independent of the library's geometry):
// segment-to-shape distances of link positions (capsule centrelines) by exact closed forms
// (points, segments, triangles) or golden-section search of convex functions, and ladders of
// link positions of a 3-D corner solved from the chord constraint directly.
#include "hrmplan/collision/swept_volume3.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace hrmplan::test3 {

using V3 = Eigen::Vector3d;

struct Seg {
  V3 a, b;
};

// Closest point of triangle abc to p (Ericson 5.1.5).
inline V3 closest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

// Minimum of a convex function on [lo, hi] by golden-section search (plus the two ends).
inline double golden_min(const std::function<double(double)>& f, double lo, double hi, int iters = 90) {
  const double g = 0.6180339887498949;
  double a = lo, b = hi, c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iters; ++i) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
    }
  }
  return std::min({f(lo), f(hi), fc, fd});
}

// Signed distance from a point to solid convex shapes (negative inside: minus the depth).
inline double point_sphere(const V3& p, const Sphere& s) { return (p - s.center).norm() - s.radius; }
inline double point_cylinder(const V3& p, const Cylinder& c) {
  const V3 a = c.axis.normalized(), d = p - c.center;
  const double h = std::abs(d.dot(a)) - 0.5 * c.length, r = (d - d.dot(a) * a).norm() - c.radius;
  if (h <= 0 && r <= 0) return std::max(h, r);
  return std::hypot(std::max(h, 0.0), std::max(r, 0.0));
}
inline double point_box(const V3& p, const Box& b) {
  const V3 l = Eigen::Matrix3d(b.rotation).transpose() * (p - b.center);
  const V3 q = l.cwiseAbs() - 0.5 * b.size;
  if ((q.array() <= 0).all()) return q.maxCoeff();
  return q.cwiseMax(0.0).norm();
}
// Convex hull given by its vertices and triangulated faces (any orientation).
inline double point_convex(const V3& p, const ConvexMesh& m) {
  const V3 centre = m.vertices.colwise().mean().transpose();
  bool inside = true;
  double depth = std::numeric_limits<double>::infinity(), best = depth;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const V3 a = m.vertices.row(m.faces(f, 0)).transpose(), b = m.vertices.row(m.faces(f, 1)).transpose(),
             c = m.vertices.row(m.faces(f, 2)).transpose();
    V3 n = (b - a).cross(c - a).normalized();
    if (n.dot(centre - a) > 0) n = -n;
    const double h = n.dot(p - a);
    if (h > 0) inside = false;
    depth = std::min(depth, -h);
    best = std::min(best, (closest_on_triangle(p, a, b, c) - p).norm());
  }
  return inside ? -depth : best;
}

// Distance between segments p1q1 and p2q2 (Ericson 5.1.9).
inline double segment_segment(const V3& p1, const V3& q1, const V3& p2, const V3& q2) {
  const V3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.norm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// Exact distance from a segment to a triangle (0 when the segment pierces it).
inline double segment_triangle(const Seg& s, const V3& a, const V3& b, const V3& c) {
  const V3 n = (b - a).cross(c - a);
  const double ha = n.dot(s.a - a), hb = n.dot(s.b - a);
  if ((ha <= 0 && hb >= 0) || (ha >= 0 && hb <= 0)) {
    if (ha != hb) {
      const V3 x = s.a + ha / (ha - hb) * (s.b - s.a);
      if ((closest_on_triangle(x, a, b, c) - x).norm() <= 1e-12 * (b - a).norm()) return 0;
    }
  }
  return std::min({(closest_on_triangle(s.a, a, b, c) - s.a).norm(), (closest_on_triangle(s.b, a, b, c) - s.b).norm(),
                   segment_segment(s.a, s.b, a, b), segment_segment(s.a, s.b, b, c), segment_segment(s.a, s.b, c, a)});
}

// Parity of the crossings of the ray p + s dir with a closed mesh (naive loop).
inline bool inside_mesh(const V3& p, const TriangleMesh& m) {
  const V3 dir = V3(0.3141592653, 0.2718281828, 0.9).normalized();
  int hits = 0;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    const V3 a = m.vertices.row(m.triangles(f, 0)).transpose(), b = m.vertices.row(m.triangles(f, 1)).transpose(),
             c = m.vertices.row(m.triangles(f, 2)).transpose();
    const V3 n = (b - a).cross(c - a);
    const double den = n.dot(dir);
    if (std::abs(den) < 1e-300) continue;
    const double s = n.dot(a - p) / den;
    if (s <= 0) continue;
    const V3 x = p + s * dir;
    if ((closest_on_triangle(x, a, b, c) - x).norm() <= 1e-12 * (b - a).norm()) ++hits;
  }
  return hits % 2 == 1;
}

// Signed distance from a link centreline to an obstacle (a mesh: its surface, and when
// `solid`, negative for a segment wholly inside).
inline double segment_shape(const Seg& s, const Shape3& shape, bool solid_mesh) {
  const auto along = [&](const std::function<double(const V3&)>& f) {
    return golden_min([&](double u) { return f(s.a + u * (s.b - s.a)); }, 0.0, 1.0);
  };
  if (const auto* p = std::get_if<Sphere>(&shape)) return along([&](const V3& q) { return point_sphere(q, *p); });
  if (const auto* p = std::get_if<Cylinder>(&shape)) return along([&](const V3& q) { return point_cylinder(q, *p); });
  if (const auto* p = std::get_if<Box>(&shape)) return along([&](const V3& q) { return point_box(q, *p); });
  if (const auto* p = std::get_if<ConvexMesh>(&shape)) return along([&](const V3& q) { return point_convex(q, *p); });
  const auto& m = std::get<TriangleMesh>(shape);
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f)
    best = std::min(best, segment_triangle(s, m.vertices.row(m.triangles(f, 0)).transpose(),
                                           m.vertices.row(m.triangles(f, 1)).transpose(),
                                           m.vertices.row(m.triangles(f, 2)).transpose()));
  if (solid_mesh && best > 0 && inside_mesh(s.a, m)) return -best;
  return best;
}

// A 3-D corner: trailing end on the line node - u_in e_in, leading end node + v e_out.
struct Corner3 {
  V3 prev, node, next;
  double L;
  // Link with the leading end v along the outgoing segment (chord constraint solved directly).
  Seg link(double v) const {
    const V3 ei = (node - prev).normalized(), eo = (next - node).normalized();
    const double c = ei.dot(eo);
    // |node + v eo - (node - w ei)| = L, w >= 0: w^2 + 2 w v c + v^2 - L^2 = 0.
    const double w = -v * c + std::sqrt(std::max(0.0, v * v * c * c - v * v + L * L));
    return {node - w * ei, node + v * eo};
  }
};

// Clearance of the best link of a family link(v), v in [v0, v1]: a dense ladder, then golden
// refinement around the best rung (the family is smooth). Returns min over positions, an upper
// bound on the true minimum that is tight to the refinement's precision.
inline double ladder_clearance(const std::function<Seg(double)>& link, double v0, double v1, const Shape3& shape,
                               bool solid_mesh, double d, int rungs = 400) {
  double best = std::numeric_limits<double>::infinity();
  int arg = 0;
  for (int i = 0; i <= rungs; ++i) {
    const double v = v0 + (v1 - v0) * i / rungs;
    const double r = segment_shape(link(v), shape, solid_mesh);
    if (r < best) best = r, arg = i;
  }
  const double lo = v0 + (v1 - v0) * std::max(0, arg - 1) / rungs, hi = v0 + (v1 - v0) * std::min(rungs, arg + 1) / rungs;
  if (best > 0 && hi > lo)
    best = std::min(best, golden_min([&](double v) { return segment_shape(link(v), shape, solid_mesh); }, lo, hi, 60));
  return best - d;
}

}  // namespace hrmplan::test3
