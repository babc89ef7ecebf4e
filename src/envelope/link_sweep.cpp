// The swept set of a node chain's follow-the-leader motion (link_sweep.hpp).
#include "hrmplan/envelope/link_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace hrmplan {
namespace {

using V = Eigen::Vector2d;
using Interval = std::pair<double, double>;

std::vector<Interval> merge(std::vector<Interval> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<Interval> out;
  for (const Interval& i : v) {
    if (!out.empty() && i.first <= out.back().second + tol)
      out.back().second = std::max(out.back().second, i.second);
    else
      out.push_back(i);
  }
  return out;
}

/// Convex hull (counter-clockwise, no repeats) of up to 4 points.
PointsX2<double> hull4(std::vector<V> p) {
  std::sort(p.begin(), p.end(), [](const V& a, const V& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const V& o, const V& a, const V& b) { return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x(); };
  std::vector<V> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  PointsX2<double> out(Eigen::Index(h.size()), 2);
  for (size_t i = 0; i < h.size(); ++i) out.row(Eigen::Index(i)) = h[i].transpose();
  return out;
}

}  // namespace

LinkSweep::LinkSweep(const FollowTheLeaderd& m, double half_width, double tolerance, double tip_from, double tip_to)
    : region_(half_width) {
  if (!std::isfinite(tolerance) || !(tolerance > 0))
    detail::raise("tolerance = ", tolerance, ": expected a finite length > 0");
  const double L = m.link_length();
  const double a0 = std::isnan(tip_from) ? m.start_arc() : tip_from;
  const double a1 = std::isnan(tip_to) ? m.end_arc() : tip_to;
  const double slack = 1e-9 * L;
  if (!std::isfinite(a0) || !std::isfinite(a1) || a0 < m.start_arc() - slack || a1 > m.end_arc() + slack || a0 > a1)
    detail::raise("tip range [", a0, ", ", a1, "]: expected start_arc ", m.start_arc(), " <= tip_from <= tip_to <= end_arc ",
                  m.end_arc());
  if (!(a1 > a0)) {  // no travel: the swept set is the links at rest
    const Eigen::VectorXd arcs = m.backbone_arcs(a0);
    for (Eigen::Index k = 0; k + 1 < arcs.size(); ++k) {
      region_.add_segment(m.point_at(arcs[k]), m.point_at(arcs[k + 1]), -1);
      ++stats_.segments;
    }
    return;
  }
  const int K = m.nodes();
  const double snap = 1e-7;

  std::map<int, std::vector<Interval>> corner_t;   // node -> t ranges
  std::map<int, std::vector<Interval>> straight;   // segment -> arc ranges

  // A link with ends on segments i < j - 1 is a ladder on the two (extended) lines: about their
  // intersection Z with the angle beta between them. When the trailing end stays before Z and
  // the leading end after it (u <= 0 <= v) and |beta| <= 90 degrees, the stretch is the part
  // t in [ta, tb] of that corner's family and gets the same lobe cover. Parallel lines (the link
  // translates) give an exact parallelogram. Anything else falls back to convex hulls.
  auto straddle_as_corner = [this, &m, L](int i, int j, double xa, double xb, double hw, double tol) {
    const V di = m.direction(i), dj = m.direction(j);
    const double cr = di.x() * dj.y() - di.y() * dj.x(), dt = di.dot(dj);
    const V Pa = m.point_at(m.chord_behind(xa)), Pb = m.point_at(m.chord_behind(xb));
    const V Qa = m.point_at(xa), Qb = m.point_at(xb);
    if (std::abs(cr) <= 1e-12 && dt > 0) {
      const PointsX2<double> h = hull4({Pa, Pb, Qa, Qb});
      if (h.rows() >= 3) region_.add_polygon(h, 0.0, SweepPieceKind::Hull, -1);
      else region_.add_segment(h.row(0).transpose(), h.row(h.rows() - 1).transpose(), -1);
      return true;
    }
    if (std::abs(cr) <= 1e-12) return false;
    const double beta = std::atan2(cr, dt);
    if (std::abs(beta) > 1.5707963267948966) return false;
    const V Gi = m.path().row(i).transpose(), Gj = m.path().row(j).transpose();
    const V w = Gj - Gi;  // Gi + s di = Gj + r dj
    const double sI = (w.x() * dj.y() - w.y() * dj.x()) / cr;
    const V Z = Gi + sI * di;
    const double ua = (Pa - Z).dot(di), ub = (Pb - Z).dot(di), va = (Qa - Z).dot(dj), vb = (Qb - Z).dot(dj);
    const double eps = 1e-9 * L;
    if (!(ua <= eps && ub <= eps && va >= -eps && vb >= -eps)) return false;
    const double ab = std::abs(beta);
    const CornerEnvelope<double> c(ab, L, hw);
    auto t_of = [&](double v) {
      v = std::clamp(v, 0.0, L);
      if (c.constants().keep == 0) return v / L;
      return std::clamp(std::asin(std::min(1.0, v * std::sin(ab) / L)) / ab, 0.0, 1.0);
    };
    CornerFrame<double> f;
    f.origin = Z;
    f.dir = di;
    f.side = beta < 0 ? -1.0 : 1.0;
    region_.add_corner_part(c, f, t_of(va), t_of(vb), tol, -1);
    return true;
  };

  double x0 = a0, x1 = a1;  // leading-end interval of the current link
  for (int k = 1; k <= m.links(); ++k) {
    if (k > 1) {
      x0 = m.chord_behind(x0);
      x1 = m.chord_behind(x1);
    }
    // Break points: nodes passed by the leading end, and where the trailing end passes a node.
    std::vector<double> br{x0, x1};
    const double b0 = m.chord_behind(x0), b1 = m.chord_behind(x1);
    for (int n = 0; n < K; ++n) {
      const double A = m.node_arc(n);
      if (A > x0 && A < x1) br.push_back(A);
      if (A > b0 && A < b1) {
        const double f = m.chord_ahead(A);
        if (!std::isfinite(f) || !(std::abs(m.chord_behind(f) - A) <= 1e-7 * L))
          detail::raise("motion jumps: the backbone point behind arc ", f, " skips path node ", n,
                        " (a deflection above 90 degrees across a short segment?)");
        if (f > x0 && f < x1) br.push_back(f);
      }
    }
    std::sort(br.begin(), br.end());
    for (size_t q = 0; q + 1 < br.size(); ++q) {
      const double xa = br[q], xb = br[q + 1];
      if (!(xb - xa > 1e-12 * L)) continue;
      const double xm = 0.5 * (xa + xb);
      const int j = m.segment_at(xm);
      const int i = m.segment_at(m.chord_behind(xm));
      if (i == j) {
        straight[j].push_back({m.chord_behind(xa), xb});
      } else if (i == j - 1) {
        const double alpha = std::abs(m.deflection(j));
        const CornerEnvelope<double> c(alpha, L, half_width);
        auto t_of = [&](double x) {
          const double v = std::clamp(x - m.node_arc(j), 0.0, L);
          if (c.constants().keep == 0) return v / L;
          return std::clamp(std::asin(std::min(1.0, v * std::sin(alpha) / L)) / alpha, 0.0, 1.0);
        };
        double ta = t_of(xa), tb = t_of(xb);
        if (ta < snap) ta = 0;
        if (tb > 1 - snap) tb = 1;
        corner_t[j].push_back({ta, tb});
      } else if (straddle_as_corner(i, j, xa, xb, half_width, tolerance)) {
        ++stats_.partial_corners;
      } else {
        // Straddle: halve until both ends move at most `tolerance`; each stretch lies in the
        // hull of its four end positions.
        struct Item { double xa, xb; int depth; };
        std::vector<Item> stack{{xa, xb, 0}};
        while (!stack.empty()) {
          const Item it = stack.back();
          stack.pop_back();
          const V Pa = m.point_at(m.chord_behind(it.xa)), Pb = m.point_at(m.chord_behind(it.xb));
          const V Qa = m.point_at(it.xa), Qb = m.point_at(it.xb);
          const double move = std::max((Pb - Pa).norm(), (Qb - Qa).norm());
          if (move <= tolerance || it.depth >= 60) {
            if (it.depth >= 60 && move > tolerance)
              detail::raise("motion jumps near tip arc ", it.xa, ": a link end moves ", move, " over a vanishing stretch");
            const PointsX2<double> h = hull4({Pa, Pb, Qa, Qb});
            if (h.rows() >= 3)
              region_.add_polygon(h, move, SweepPieceKind::Hull, -1);
            else  // all four on one line: the stretch is a segment
              region_.add_segment(h.row(0).transpose(), h.row(h.rows() - 1).transpose(), -1);
            ++stats_.straddle_hulls;
            if (stats_.straddle_hulls > 200000)
              detail::raise("LinkSweep: more than 200000 straddle hulls; raise the tolerance (", tolerance, ")");
            continue;
          }
          const double xm2 = 0.5 * (it.xa + it.xb);
          stack.push_back({it.xa, xm2, it.depth + 1});
          stack.push_back({xm2, it.xb, it.depth + 1});
        }
      }
    }
  }
  for (auto& [seg, v] : straight) {
    for (const Interval& r : merge(v, 1e-12 * L)) {
      region_.add_segment(m.point_at(r.first), m.point_at(r.second), -1);
      ++stats_.segments;
    }
  }
  for (auto& [node, v] : corner_t) {
    const double defl = m.deflection(node);
    const CornerEnvelope<double> c(std::abs(defl), L, half_width);
    CornerFrame<double> f;
    f.origin = m.path().row(node).transpose();
    f.dir = m.direction(node - 1);
    f.side = defl < 0 ? -1.0 : 1.0;
    for (const Interval& r : merge(v, 1e-12)) {
      if (r.first == 0 && r.second == 1) {
        region_.add_corner(c, f, tolerance, node);
        ++stats_.full_corners;
      } else {
        region_.add_corner_part(c, f, r.first, r.second, tolerance, node);
        ++stats_.partial_corners;
      }
    }
  }
}

}  // namespace hrmplan
