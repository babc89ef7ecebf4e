#pragma once
// Bodies of planar_clearance.hpp. Distances here are first computed against the centreline
// cover ("cover distance") and turned into body distances at the end: body = cover - d_w.

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace hrmplan {
namespace detail {

template <class Scalar>
struct PieceHit {
  Scalar dist = std::numeric_limits<Scalar>::infinity();  // signed cover distance or a lower bound
  Vec2<Scalar> q = Vec2<Scalar>::Zero();                  // nearest point of the piece
  bool exact = false;                                     // false: dist is only a lower bound
};

template <class Scalar>
inline Scalar box_distance(const Vec2<Scalar>& p, const Vec2<Scalar>& lo, const Vec2<Scalar>& hi) {
  const Scalar dx = std::max({lo.x() - p.x(), Scalar(0), p.x() - hi.x()});
  const Scalar dy = std::max({lo.y() - p.y(), Scalar(0), p.y() - hi.y()});
  return std::sqrt(dx * dx + dy * dy);
}

template <class Scalar>
inline Scalar box_box_distance(const Vec2<Scalar>& alo, const Vec2<Scalar>& ahi, const Vec2<Scalar>& blo,
                               const Vec2<Scalar>& bhi) {
  const Scalar dx = std::max({alo.x() - bhi.x(), Scalar(0), blo.x() - ahi.x()});
  const Scalar dy = std::max({alo.y() - bhi.y(), Scalar(0), blo.y() - ahi.y()});
  return std::sqrt(dx * dx + dy * dy);
}

/// Exact signed distance from p to a piece (negative inside a solid piece), scanning its edges.
template <class Scalar>
inline PieceHit<Scalar> piece_point_exact(const SweepPiece<Scalar>& pc, const Vec2<Scalar>& p) {
  constexpr int B = SweepPiece<Scalar>::kBlock;
  using A = Eigen::Array<Scalar, B, 1>;
  const Scalar px = p.x(), py = p.y();
  Scalar best = std::numeric_limits<Scalar>::infinity();
  int bi = 0;
  Eigen::Index crossings = 0;
  const int padded = int(pc.ax.size());
  for (int o = 0; o < padded; o += B) {
    const Eigen::Map<const A> ax(pc.ax.data() + o), ay(pc.ay.data() + o), ex(pc.ex.data() + o),
        ey(pc.ey.data() + o), iee(pc.inv_ee.data() + o);
    const A rx = px - ax, ry = py - ay;
    const A t = ((rx * ex + ry * ey) * iee).max(Scalar(0)).min(Scalar(1));
    const A dx = t * ex - rx, dy = t * ey - ry;
    const A d2 = dx * dx + dy * dy;
    const Scalar m = d2.minCoeff();
    if (m < best) {
      int j;
      d2.minCoeff(&j);
      best = m;
      bi = o + j;
    }
    if (pc.solid) {
      const A by = ay + ey;
      crossings += (((ay > py) != (by > py)) && (px < ax + (py - ay) * ex / ey)).count();
    }
  }
  PieceHit<Scalar> h;
  const Vec2<Scalar> a(pc.ax[bi], pc.ay[bi]), e(pc.ex[bi], pc.ey[bi]);
  const Scalar t = std::clamp(((p - a).dot(e)) * pc.inv_ee[bi], Scalar(0), Scalar(1));
  h.q = a + t * e;
  const Scalar d = std::sqrt(best);
  h.dist = (pc.solid && (crossings & 1)) ? -d : d;
  h.exact = true;
  return h;
}

/// Signed distance from p to a piece, or a lower bound >= bound when the piece's bounds prove
/// it no nearer than `bound`.
template <class Scalar>
inline PieceHit<Scalar> piece_point(const SweepPiece<Scalar>& pc, const Vec2<Scalar>& p, Scalar bound,
                                    bool use_bounds) {
  if (use_bounds) {
    const Scalar lb = box_distance(p, pc.lo, pc.hi);
    if (lb >= bound) return {lb, Vec2<Scalar>::Zero(), false};
    if (pc.has_triangle) {
      Scalar best = std::numeric_limits<Scalar>::infinity(), bt = 0;
      int be = 0;
      Vec2<Scalar> bq = Vec2<Scalar>::Zero();
      Scalar o[3];
      for (int e = 0; e < 3; ++e) {
        const Vec2<Scalar>& a = pc.tri[e];
        const Vec2<Scalar>& b = pc.tri[(e + 1) % 3];
        const Scalar t = closest_segment_parameter(p, a, b);
        const Vec2<Scalar> q = a + t * (b - a);
        const Scalar d2 = (p - q).squaredNorm();
        o[e] = orient(a, b, p);
        if (d2 < best) {
          best = d2;
          be = e;
          bt = t;
          bq = q;
        }
      }
      const bool inside = (o[0] >= 0 && o[1] >= 0 && o[2] >= 0) || (o[0] <= 0 && o[1] <= 0 && o[2] <= 0);
      if (!inside) {
        // Edges 0 (trailing start -> node) and 1 (node -> leading end) and all three vertices
        // belong to the sweep R, which lies in the triangle: then the distance is exact.
        if (be != 2 || bt <= Scalar(0) || bt >= Scalar(1)) return {std::sqrt(best), bq, true};
        const Scalar lbt = std::sqrt(best);
        if (lbt >= bound) return {lbt, bq, false};
      }
    }
  }
  return piece_point_exact(pc, p);
}

template <class Scalar>
inline Scalar rounding_guard(const SweepRegion<Scalar>& region, Scalar extent) {
  const Scalar scale = std::max({std::abs(region.lo().x()), std::abs(region.lo().y()), std::abs(region.hi().x()),
                                 std::abs(region.hi().y()), Scalar(0)}) +
                       extent + region.half_width();
  return Scalar(64) * std::numeric_limits<Scalar>::epsilon() * (std::isfinite(scale) ? scale : Scalar(0));
}

/// Unit direction from q to p (or a fixed one when they coincide).
template <class Scalar>
inline Vec2<Scalar> unit_from(const Vec2<Scalar>& q, const Vec2<Scalar>& p) {
  const Vec2<Scalar> d = p - q;
  const Scalar n = d.norm();
  return n > Scalar(0) ? Vec2<Scalar>(d / n) : Vec2<Scalar>(Scalar(1), Scalar(0));
}

/// Whether edge k of B crosses an edge of piece A (the first such edge of A, in order); then the
/// witnesses get the crossing's closest points (on A, on B).
template <class Scalar>
inline bool edge_crosses_piece(const SweepPiece<Scalar>& A, const SweepPiece<Scalar>& Bs, int k, Vec2<Scalar>& wa,
                               Vec2<Scalar>& wb) {
  constexpr int Bk = SweepPiece<Scalar>::kBlock;
  using Ar = Eigen::Array<Scalar, Bk, 1>;
  const int padded = int(A.ax.size());
  const Scalar ax0 = Bs.ax[k], ay0 = Bs.ay[k], bx0 = ax0 + Bs.ex[k], by0 = ay0 + Bs.ey[k];
  const Scalar fx = Bs.ex[k], fy = Bs.ey[k];
  for (int o = 0; o < padded; o += Bk) {
    const Eigen::Map<const Ar> px(A.ax.data() + o), py(A.ay.data() + o), ex(A.ex.data() + o), ey(A.ey.data() + o);
    const Ar qx = px + ex, qy = py + ey;
    const Ar o1 = fx * (py - ay0) - fy * (px - ax0);
    const Ar o2 = fx * (qy - ay0) - fy * (qx - ax0);
    const Ar o3 = ex * (ay0 - py) - ey * (ax0 - px);
    const Ar o4 = ex * (by0 - py) - ey * (bx0 - px);
    Ar idx;
    for (int j = 0; j < Bk; ++j) idx[j] = Scalar(o + j);
    const auto hit = ((o1 * o2 <= Scalar(0)) && (o3 * o4 <= Scalar(0)) && (idx < Scalar(A.edges)));
    if (!hit.any()) continue;
    for (int j = 0; j < Bk; ++j)
      if (hit[j]) {
        const Vec2<Scalar> a0(px[j], py[j]), a1(qx[j], qy[j]);
        const Closest2<Scalar> c = segment_segment(a0, a1, Vec2<Scalar>(ax0, ay0), Vec2<Scalar>(bx0, by0));
        wa = c.on_first;
        wb = c.on_second;
        return true;
      }
  }
  return false;
}

/// Cover-level result between a piece and another edge set `B` (polygon if B.solid, polyline
/// otherwise): signed cover distance, witnesses (on piece, on B).
template <class Scalar>
inline PieceHit<Scalar> piece_vs_edges(const SweepPiece<Scalar>& A, const SweepPiece<Scalar>& Bs, Scalar bound,
                                       bool use_bounds, Vec2<Scalar>& on_b) {
  PieceHit<Scalar> res;
  if (use_bounds) {
    const Scalar lb = box_box_distance(A.lo, A.hi, Bs.lo, Bs.hi);
    if (lb >= bound) return {lb, Vec2<Scalar>::Zero(), false};
  }
  Scalar best = std::numeric_limits<Scalar>::infinity();
  Scalar depth = -std::numeric_limits<Scalar>::infinity();
  Vec2<Scalar> wa = Vec2<Scalar>::Zero(), wb = Vec2<Scalar>::Zero();
  // Vertices of B against A.
  for (Eigen::Index i = 0; i < Bs.points.rows(); ++i) {
    const Vec2<Scalar> v = Bs.points.row(i).transpose();
    const PieceHit<Scalar> h = piece_point_exact(A, v);
    if (h.dist <= Scalar(0)) {
      if (-h.dist > depth) { depth = -h.dist; wa = h.q; wb = v; }
    } else if (depth == -std::numeric_limits<Scalar>::infinity() && h.dist < best) {
      best = h.dist; wa = h.q; wb = v;  // (once a vertex is inside, the witness is the deepest's)
    }
  }
  // Vertices of A against B.
  for (Eigen::Index i = 0; i < A.points.rows(); ++i) {
    const Vec2<Scalar> w = A.points.row(i).transpose();
    const PieceHit<Scalar> h = piece_point_exact(Bs, w);
    if (h.dist <= Scalar(0)) {
      if (-h.dist > depth) { depth = -h.dist; wa = w; wb = h.q; }
    } else if (depth == -std::numeric_limits<Scalar>::infinity() && h.dist < best) {
      best = h.dist; wa = w; wb = h.q;
    }
  }
  if (depth == -std::numeric_limits<Scalar>::infinity()) {
    // No vertex inside the other set: overlap only through crossing edges.
    for (int k = 0; k < Bs.edges; ++k)
      if (edge_crosses_piece(A, Bs, k, wa, wb)) {
        depth = Scalar(0);
        break;
      }
  }
  on_b = wb;
  if (depth != -std::numeric_limits<Scalar>::infinity()) return {-depth, wa, true};
  return {best, wa, true};
}

/// piece_vs_edges() for a solid polygon B with an edge BVH (PreparedShape::edge_tree): the same
/// values from the same formulas, the candidates from the tree. Vertex i of B starts edge i, so
/// it lies in that edge's box: B's vertices against A are a nearest query (bound: the boxes'
/// gap, -inf where they overlap, as points inside A count negative); A's vertices against B take
/// the nearest edge (squared point-segment distance, as piece_point_exact) and the parity of
/// the crossings of a ray to +x (only edges whose boxes meet the ray can cross it); crossing
/// edges are only among B's edges whose boxes overlap A's, taken in order.
inline PieceHit<double> piece_vs_polygon_tree(const SweepPiece<double>& A, const SweepPiece<double>& Bs,
                                             const BoxTree& tree, double bound, bool use_bounds, Vec2<double>& on_b) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (use_bounds) {
    const double lb = box_box_distance(A.lo, A.hi, Bs.lo, Bs.hi);
    if (lb >= bound) return {lb, Vec2<double>::Zero(), false};
  }
  double best = kInf, depth = -kInf;
  Vec2<double> wa = Vec2<double>::Zero(), wb = Vec2<double>::Zero();
  // Vertices of B against A: the smallest signed distance (the deepest inside, else the nearest).
  {
    int vi = -1;
    PieceHit<double> hv;
    auto value = [&](int i) { return piece_point_exact(A, Vec2<double>(Bs.ax[i], Bs.ay[i])).dist; };
    auto gap = [&](const Box2& b) {
      const double g = box_box_distance(b.lo, b.hi, A.lo, A.hi);
      return g > 0 ? g : -kInf;
    };
    const double v = tree.nearest(gap, value, kInf, &vi);
    if (vi >= 0) {
      const Vec2<double> p(Bs.ax[vi], Bs.ay[vi]);
      hv = piece_point_exact(A, p);
      if (v <= 0) {
        depth = -v;
      } else {
        best = v;
      }
      wa = hv.q;
      wb = p;
    }
  }
  // Signed distance from w to B and its nearest point (piece_point_exact(Bs, w), through the tree).
  auto polygon_point = [&](const Vec2<double>& w) {
    const double px = w.x(), py = w.y();
    auto d2 = [&](int i) {
      const double rx = px - Bs.ax[i], ry = py - Bs.ay[i];
      const double t = std::min(std::max((rx * Bs.ex[i] + ry * Bs.ey[i]) * Bs.inv_ee[i], 0.0), 1.0);
      const double dx = t * Bs.ex[i] - rx, dy = t * Bs.ey[i] - ry;
      return dx * dx + dy * dy;
    };
    auto box2 = [&](const Box2& b) {
      const double bx = std::max({b.lo.x() - px, 0.0, px - b.hi.x()}), by = std::max({b.lo.y() - py, 0.0, py - b.hi.y()});
      return bx * bx + by * by;
    };
    int bi = 0;
    const double m = tree.nearest(box2, d2, kInf, &bi);
    Eigen::Index crossings = 0;
    Box2 ray;
    ray.lo = Vec2<double>(px, py);
    ray.hi = Vec2<double>(kInf, py);
    tree.overlapping(ray, [&](int i) {
      const double ay = Bs.ay[i], by = ay + Bs.ey[i];
      if (((ay > py) != (by > py)) && (px < Bs.ax[i] + (py - ay) * Bs.ex[i] / Bs.ey[i])) ++crossings;
    });
    PieceHit<double> h;
    const Vec2<double> a(Bs.ax[bi], Bs.ay[bi]), e(Bs.ex[bi], Bs.ey[bi]);
    const double t = std::clamp(((w - a).dot(e)) * Bs.inv_ee[bi], 0.0, 1.0);
    h.q = a + t * e;
    const double d = std::sqrt(m);
    h.dist = (crossings & 1) ? -d : d;
    h.exact = true;
    return h;
  };
  // Vertices of A against B.
  for (Eigen::Index i = 0; i < A.points.rows(); ++i) {
    const Vec2<double> w = A.points.row(i).transpose();
    const PieceHit<double> h = polygon_point(w);
    if (h.dist <= 0) {
      if (-h.dist > depth) { depth = -h.dist; wa = w; wb = h.q; }
    } else if (depth == -kInf && h.dist < best) {
      best = h.dist; wa = w; wb = h.q;
    }
  }
  if (depth == -kInf) {
    // No vertex inside the other set: overlap only through crossing edges, among B's edges whose
    // boxes meet A's box, in order.
    Box2 abox;
    abox.lo = A.lo;
    abox.hi = A.hi;
    std::vector<int> cand;
    tree.overlapping(abox, [&](int i) { cand.push_back(i); });
    std::sort(cand.begin(), cand.end());
    for (const int k : cand)
      if (edge_crosses_piece(A, Bs, k, wa, wb)) {
        depth = 0.0;
        break;
      }
  }
  on_b = wb;
  if (depth != -kInf) return {-depth, wa, true};
  return {best, wa, true};
}

/// piece_vs_edges() of a prepared polygon or polyline: through its edge tree when it has one.
template <class Scalar>
inline PieceHit<Scalar> piece_vs_shape_edges(const SweepPiece<Scalar>& A, const PreparedShape<Scalar>& shape,
                                             Scalar bound, bool use_bounds, Vec2<Scalar>& on_b) {
  if constexpr (std::is_same_v<Scalar, double>) {
    if (shape.edge_tree) return piece_vs_polygon_tree(A, shape.shape, *shape.edge_tree, bound, use_bounds, on_b);
  }
  return piece_vs_edges(A, shape.shape, bound, use_bounds, on_b);
}

/// Cover-level result between a piece and an arc wall.
template <class Scalar>
inline PieceHit<Scalar> piece_vs_arc(const SweepPiece<Scalar>& A, const ArcGeometry<Scalar>& arc, Scalar bound,
                                     bool use_bounds, Vec2<Scalar>& on_b) {
  if (use_bounds) {
    // Lower bound: distance from the piece's box to the full circle.
    const Scalar near = box_distance(arc.center, A.lo, A.hi);
    const Scalar fx = std::max(std::abs(A.lo.x() - arc.center.x()), std::abs(A.hi.x() - arc.center.x()));
    const Scalar fy = std::max(std::abs(A.lo.y() - arc.center.y()), std::abs(A.hi.y() - arc.center.y()));
    const Scalar far = std::sqrt(fx * fx + fy * fy);
    const Scalar lb = std::max({Scalar(0), near - arc.radius, arc.radius - far});
    if (lb >= bound) return {lb, Vec2<Scalar>::Zero(), false};
  }
  Scalar depth = -std::numeric_limits<Scalar>::infinity(), best = std::numeric_limits<Scalar>::infinity();
  Vec2<Scalar> wa = Vec2<Scalar>::Zero(), wb = Vec2<Scalar>::Zero();
  if (A.solid) {
    for (const Vec2<Scalar>& e : {arc.first(), arc.last()}) {
      const PieceHit<Scalar> h = piece_point_exact(A, e);
      if (h.dist <= Scalar(0) && -h.dist > depth) { depth = -h.dist; wa = h.q; wb = e; }
    }
  }
  if (depth == -std::numeric_limits<Scalar>::infinity()) {
    for (int i = 0; i < A.edges; ++i) {
      const Vec2<Scalar> a(A.ax[i], A.ay[i]), b = a + Vec2<Scalar>(A.ex[i], A.ey[i]);
      // Per-edge lower bound against the full circle before the exact (atan2-heavy) test.
      const Scalar dmin = point_segment(arc.center, a, b).distance;
      const Scalar dmax = std::max((a - arc.center).norm(), (b - arc.center).norm());
      const Scalar lbe = std::max({Scalar(0), dmin - arc.radius, arc.radius - dmax});
      if (lbe >= std::min(best, bound)) continue;
      const Closest2<Scalar> c = segment_arc(a, b, arc);
      if (c.distance <= Scalar(0)) {
        depth = Scalar(0); wa = c.on_first; wb = c.on_second;
        break;
      }
      if (c.distance < best) { best = c.distance; wa = c.on_first; wb = c.on_second; }
    }
  }
  on_b = wb;
  if (depth != -std::numeric_limits<Scalar>::infinity()) return {-depth, wa, true};
  if (best == std::numeric_limits<Scalar>::infinity()) return {bound, Vec2<Scalar>::Zero(), false};
  return {best, wa, true};
}

/// Turns a cover-level hit into a body clearance (subtracting d_w + extra + guard).
template <class Scalar>
inline void finish(Clearance<Scalar>& out, const SweepRegion<Scalar>& region, Scalar extra, Scalar guard) {
  if (out.piece < 0) return;
  const Vec2<Scalar> u = unit_from(out.on_body, out.on_other);
  const Scalar cover = out.distance;
  out.distance = cover - region.half_width() - extra - guard;
  if (cover > Scalar(0)) out.on_body = out.on_body + region.half_width() * u;
}

}  // namespace detail

template <class Scalar>
Clearance<Scalar> circle_clearance(const SweepRegion<Scalar>& region, const Vec2<Scalar>& center, Scalar radius,
                                   const ClearanceOptions<Scalar>& opt) {
  if (!center.allFinite() || !std::isfinite(radius) || radius < Scalar(0))
    detail::raise("circle: expected a finite centre and radius >= 0, got radius ", radius);
  const Scalar guard = detail::rounding_guard(region, center.cwiseAbs().maxCoeff() + radius);
  const Scalar offset = region.half_width() + radius + guard;
  Scalar bound = opt.cutoff + offset;
  Clearance<Scalar> out;
  Scalar lower = std::numeric_limits<Scalar>::infinity();
  const auto& ps = region.pieces();
  for (size_t i = 0; i < ps.size(); ++i) {
    const detail::PieceHit<Scalar> h = detail::piece_point(ps[i], center, bound, opt.use_bounds);
    if (!h.exact) {
      lower = std::min(lower, h.dist);
      continue;
    }
    if (h.dist < out.distance || out.piece < 0) {
      out.distance = h.dist;
      out.on_body = h.q;
      out.piece = int(i);
      bound = std::min(bound, h.dist);
    }
  }
  if (out.piece < 0) {
    out.distance = lower - offset;
    return out;
  }
  const Vec2<Scalar> u = detail::unit_from(out.on_body, center);
  const bool outside = out.distance > Scalar(0);
  out.on_other = outside ? Vec2<Scalar>(center - radius * u) : center;
  out.distance = out.distance - offset;
  if (outside) out.on_body = out.on_body + region.half_width() * u;
  return out;
}

template <class Scalar>
Clearance<Scalar> point_clearance(const SweepRegion<Scalar>& region, const Vec2<Scalar>& p,
                                  const ClearanceOptions<Scalar>& opt) {
  return circle_clearance(region, p, Scalar(0), opt);
}

template <class Scalar>
PreparedShape<Scalar> PreparedShape<Scalar>::circle(const Vec2<Scalar>& c, Scalar r) {
  if (!c.allFinite() || !std::isfinite(r) || !(r >= Scalar(0)))
    detail::raise("circle: expected a finite centre and radius >= 0, got radius ", r);
  PreparedShape s;
  s.type = Type::Circle;
  s.center = c;
  s.radius = r;
  s.lo = c.array() - r;
  s.hi = c.array() + r;
  return s;
}

template <class Scalar>
PreparedShape<Scalar> PreparedShape<Scalar>::polygon(const PointsX2<Scalar>& pts) {
  if (pts.rows() < 3 || !pts.allFinite())
    detail::raise("polygon: expected at least 3 finite vertices (N x 2), got ", pts.rows());
  PreparedShape s;
  s.type = Type::Polygon;
  s.shape = SweepPiece<Scalar>::make(pts, true, SweepPieceKind::Hull, Scalar(0), -1);
  s.lo = s.shape.lo;
  s.hi = s.shape.hi;
  if constexpr (std::is_same_v<Scalar, double>) {
    if (s.shape.edges >= kEdgeTreeFrom) {
      std::vector<Box2> boxes(std::size_t(s.shape.edges));
      for (int i = 0; i < s.shape.edges; ++i) {
        const Vec2<double> a(s.shape.ax[i], s.shape.ay[i]), b = a + Vec2<double>(s.shape.ex[i], s.shape.ey[i]);
        boxes[std::size_t(i)] = segment_box(a, b);
      }
      s.edge_tree = std::make_shared<const BoxTree>(std::move(boxes));
    }
  }
  return s;
}

template <class Scalar>
PreparedShape<Scalar> PreparedShape<Scalar>::polyline(const PointsX2<Scalar>& pts) {
  if (pts.rows() < 2 || !pts.allFinite())
    detail::raise("polyline: expected at least 2 finite vertices (N x 2), got ", pts.rows());
  PreparedShape s;
  s.type = Type::Polyline;
  s.shape = SweepPiece<Scalar>::make(pts, false, SweepPieceKind::Segment, Scalar(0), -1);
  s.lo = s.shape.lo;
  s.hi = s.shape.hi;
  return s;
}

template <class Scalar>
PreparedShape<Scalar> PreparedShape<Scalar>::arc_wall(const ArcGeometry<Scalar>& a) {
  if (!a.center.allFinite() || !std::isfinite(a.radius) || !(a.radius > Scalar(0)) || !std::isfinite(a.start) ||
      !std::isfinite(a.span))
    detail::raise("arc: expected a finite centre, radius > 0 and finite angles, got radius ", a.radius);
  PreparedShape s;
  s.type = Type::Arc;
  s.arc = a;
  s.center = a.center;
  s.radius = a.radius;
  s.lo = a.center.array() - a.radius;
  s.hi = a.center.array() + a.radius;
  return s;
}

template <class Scalar>
Clearance<Scalar> shape_clearance(const SweepRegion<Scalar>& region, const PreparedShape<Scalar>& shape,
                                  const ClearanceOptions<Scalar>& opt) {
  using Type = typename PreparedShape<Scalar>::Type;
  if (shape.type == Type::Circle) return circle_clearance(region, shape.center, shape.radius, opt);
  const Scalar ext = std::max({shape.lo.cwiseAbs().maxCoeff(), shape.hi.cwiseAbs().maxCoeff()});
  const Scalar guard = detail::rounding_guard(region, ext);
  const Scalar offset = region.half_width() + guard;
  Scalar bound = opt.cutoff + offset;
  Clearance<Scalar> out;
  Scalar lower = std::numeric_limits<Scalar>::infinity();
  const auto& ps = region.pieces();
  for (size_t i = 0; i < ps.size(); ++i) {
    Vec2<Scalar> on_b;
    const detail::PieceHit<Scalar> h = shape.type == Type::Arc
                                           ? detail::piece_vs_arc(ps[i], shape.arc, bound, opt.use_bounds, on_b)
                                           : detail::piece_vs_shape_edges(ps[i], shape, bound, opt.use_bounds, on_b);
    if (!h.exact) {
      lower = std::min(lower, h.dist);
      continue;
    }
    if (out.piece < 0 || h.dist < out.distance) {
      out.distance = h.dist;
      out.on_body = h.q;
      out.on_other = on_b;
      out.piece = int(i);
      bound = std::min(bound, h.dist);
    }
  }
  if (out.piece < 0) {
    out.distance = lower - offset;
    return out;
  }
  detail::finish(out, region, Scalar(0), guard);
  return out;
}

template <class Scalar>
Clearance<Scalar> polygon_clearance(const SweepRegion<Scalar>& region, const PointsX2<Scalar>& polygon,
                                    const ClearanceOptions<Scalar>& opt) {
  return shape_clearance(region, PreparedShape<Scalar>::polygon(polygon), opt);
}

template <class Scalar>
Clearance<Scalar> polyline_clearance(const SweepRegion<Scalar>& region, const PointsX2<Scalar>& polyline,
                                     const ClearanceOptions<Scalar>& opt) {
  return shape_clearance(region, PreparedShape<Scalar>::polyline(polyline), opt);
}

template <class Scalar>
Clearance<Scalar> arc_clearance(const SweepRegion<Scalar>& region, const ArcGeometry<Scalar>& arc,
                                const ClearanceOptions<Scalar>& opt) {
  return shape_clearance(region, PreparedShape<Scalar>::arc_wall(arc), opt);
}

namespace detail {
/// One step of nearest_shape(): the shape's clearance within o.cutoff; a nearer one than `best`
/// becomes it (index i) and lowers the cutoff; while none is within the cutoff, `best.distance`
/// keeps the smallest lower bound seen.
template <class Scalar>
void consider_shape(const SweepRegion<Scalar>& region, const PreparedShape<Scalar>& shape, int i,
                    NearestClearance<Scalar>& best, ClearanceOptions<Scalar>& o) {
  const Clearance<Scalar> c = shape_clearance(region, shape, o);
  if (c.piece >= 0 && (best.index < 0 || c.distance < best.distance)) {
    static_cast<Clearance<Scalar>&>(best) = c;
    best.index = i;
    o.cutoff = std::min(o.cutoff, c.distance);
  } else if (best.index < 0 && c.distance < best.distance) {
    best.distance = c.distance;  // lower bound only (nothing within the cutoff yet)
  }
}
}  // namespace detail

template <class Scalar>
NearestClearance<Scalar> nearest_shape(const SweepRegion<Scalar>& region, const std::vector<PreparedShape<Scalar>>& shapes,
                                       const ClearanceOptions<Scalar>& opt) {
  NearestClearance<Scalar> best;
  if (shapes.empty() || region.empty()) return best;
  // Seed with the shape whose box is nearest the region's box, then prune the rest against it.
  size_t first = 0;
  Scalar first_lb = std::numeric_limits<Scalar>::infinity();
  for (size_t i = 0; i < shapes.size(); ++i) {
    const Scalar lb = detail::box_box_distance(region.lo(), region.hi(), shapes[i].lo, shapes[i].hi);
    if (lb < first_lb) { first_lb = lb; first = i; }
  }
  ClearanceOptions<Scalar> o = opt;
  auto consider = [&](size_t i) { detail::consider_shape(region, shapes[i], int(i), best, o); };
  consider(first);
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (i == first) continue;
    if (opt.use_bounds && detail::box_box_distance(region.lo(), region.hi(), shapes[i].lo, shapes[i].hi) -
                                  region.half_width() >= o.cutoff)
      continue;
    consider(i);
  }
  return best;
}

}  // namespace hrmplan
