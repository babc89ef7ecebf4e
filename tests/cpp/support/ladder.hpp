#pragma once
// Brute-force references for the envelope tests: exact ladder positions (solved from the chord
// constraint directly, independent of the library's theta parameterisation) and an
// independent follow-the-leader backbone (bisection on the polyline, no closed form).
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hrmplan::test {

using V2 = Eigen::Vector2d;

struct Link {
  V2 a, b;
};

/// Ladder positions for deflection alpha (paper frame): leading end v in [0, L] uniformly,
/// trailing end u = v cos(alpha) - sqrt(L^2 - v^2 sin^2(alpha)) from u^2 + v^2 - 2uv cos(alpha) = L^2.
inline std::vector<Link> ladder_positions(double alpha, double L, int n) {
  std::vector<Link> out;
  for (int i = 0; i < n; ++i) {
    const double v = L * double(i) / double(n - 1);
    const double u = v * std::cos(alpha) - std::sqrt(std::max(0.0, L * L - v * v * std::sin(alpha) * std::sin(alpha)));
    out.push_back({V2(u, 0), V2(v * std::cos(alpha), v * std::sin(alpha))});
  }
  return out;
}

inline double point_link_distance(const V2& p, const Link& l) {
  const V2 d = l.b - l.a;
  const double t = std::clamp((p - l.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (l.a + t * d)).norm();
}

inline double min_link_distance(const V2& p, const std::vector<Link>& links) {
  double best = std::numeric_limits<double>::infinity();
  for (const Link& l : links) best = std::min(best, point_link_distance(p, l));
  return best;
}

/// A polyline (in Dim = 2 or 3) with an independent "point one chord behind/ahead" search: scan
/// in small arc steps until the distance reaches L, then bisect.
template <int Dim>
struct BrutePolylineT {
  using V = Eigen::Matrix<double, Dim, 1>;
  std::vector<V> pts;
  std::vector<double> arc;
  explicit BrutePolylineT(const Eigen::Matrix<double, Eigen::Dynamic, Dim, Eigen::RowMajor>& p) {
    for (Eigen::Index i = 0; i < p.rows(); ++i) pts.push_back(p.row(i).transpose());
    arc.push_back(0);
    for (size_t i = 1; i < pts.size(); ++i) arc.push_back(arc.back() + (pts[i] - pts[i - 1]).norm());
  }
  V at(double s) const {
    if (s <= 0) return pts[0] + s * (pts[1] - pts[0]).normalized();
    for (size_t i = 1; i < pts.size(); ++i)
      if (s <= arc[i]) return pts[i - 1] + (s - arc[i - 1]) / (arc[i] - arc[i - 1]) * (pts[i] - pts[i - 1]);
    const size_t n = pts.size();
    return pts[n - 1] + (s - arc[n - 1]) * (pts[n - 1] - pts[n - 2]).normalized();
  }
  /// The first arc behind s (walking backwards, `step` apart, then bisected) at distance L from
  /// at(s); it may lie before 0 (on segment 0's extension).
  double behind(double s, double L, double step = 0) const {
    const V X = at(s);
    if (step <= 0) step = L / 512;
    double hi = s, lo = s - step;
    while ((at(lo) - X).norm() < L) {
      hi = lo;
      lo -= step;
    }
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((at(mid) - X).norm() < L ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  }
  /// The first arc ahead of s at distance L from at(s), up to the last node; +inf when none.
  double ahead(double s, double L, double step = 0) const {
    const V X = at(s);
    if (step <= 0) step = L / 512;
    double lo = s, hi = s + step;
    const double end = arc.back();
    while ((at(std::min(hi, end)) - X).norm() < L) {
      if (hi >= end) return INFINITY;
      lo = hi;
      hi += step;
    }
    hi = std::min(hi, end);
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((at(mid) - X).norm() < L ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  std::vector<V> backbone(double tip, int links, double L) const {
    std::vector<V> out(size_t(links) + 1);
    double s = tip;
    out[size_t(links)] = at(s);
    for (int k = links - 1; k >= 0; --k) {
      s = behind(s, L);
      out[size_t(k)] = at(s);
    }
    return out;
  }
};
using BrutePolyline = BrutePolylineT<2>;  ///< the planar one

/// Node chain: `links` straight links along +x, then the given deflections (rad), one link apart
/// unless `lengths` gives the length of each further segment.
inline Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> make_chain(int links, double L,
                                                                           const std::vector<double>& defl,
                                                                           const std::vector<double>& lengths = {}) {
  std::vector<V2> pts;
  for (int i = 0; i <= links; ++i) pts.push_back(V2(L * i, 0));
  double h = 0;
  for (size_t i = 0; i < defl.size(); ++i) {
    h += defl[i];
    const double len = i < lengths.size() ? lengths[i] : L;
    pts.push_back(pts.back() + len * V2(std::cos(h), std::sin(h)));
  }
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> p(Eigen::Index(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) p.row(Eigen::Index(i)) = pts[i].transpose();
  return p;
}

}  // namespace hrmplan::test
