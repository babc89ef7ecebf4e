#pragma once
// Bodies of corner_envelope.hpp.

#include "hrmplan/core/numeric_range.hpp"
#include "hrmplan/envelope/detail/corner_envelope_kernels.hpp"

#include <algorithm>
#include <cmath>

namespace hrmplan {
namespace detail {

template <class Scalar>
constexpr Scalar pi_v = Scalar(3.14159265358979323846);

/// alpha at or below this is evaluated as exactly 0 (sin(alpha) would lose precision).
template <class Scalar>
inline Scalar tiny_deflection() {
  return std::sqrt(std::numeric_limits<Scalar>::min());
}

/// g(psi) = psi + 1.5 sin(2 psi) - 4 sin(psi) = sum_{k>=1} (-1)^k psi^(2k+1) (3 4^k - 4) / (2k+1)!
/// (series below 0.25, where the direct form cancels).
template <class Scalar>
inline Scalar area_g(Scalar psi) {
  if (psi < Scalar(0.25)) {
    const double p = double(psi), p2 = p * p;
    double term = p;  // psi^(2k+1) / (2k+1)!
    double pow4 = 1, sum = 0;
    for (int k = 1; k <= 12; ++k) {
      term *= p2 / double((2 * k) * (2 * k + 1));
      pow4 *= 4;
      sum += ((k % 2) ? -1.0 : 1.0) * term * (3 * pow4 - 4);
    }
    return Scalar(sum);
  }
  return psi + Scalar(1.5) * std::sin(Scalar(2) * psi) - Scalar(4) * std::sin(psi);
}

}  // namespace detail

template <class Scalar>
void validate_corner(Scalar alpha, Scalar link_length, Scalar half_width, Scalar max_deflection) {
  const Scalar half_pi = detail::pi_v<Scalar> / 2;
  if (!std::isfinite(max_deflection) || !(max_deflection > Scalar(0)) ||
      max_deflection > half_pi * (Scalar(1) + 4 * std::numeric_limits<Scalar>::epsilon()))
    detail::raise("max_deflection (joint limit) = ", max_deflection,
                  " rad: expected a value in (0, pi/2]; above 90 degrees the follow-the-leader slide is not continuous");
  if (!std::isfinite(alpha))
    detail::raise("corner deflection alpha = ", alpha, ": expected a finite angle in radians");
  if (alpha < Scalar(0))
    detail::raise("corner deflection alpha = ", alpha,
                  " rad: expected alpha >= 0 (the corner frame turns left; mirror right turns)");
  if (alpha > max_deflection)
    detail::raise("corner deflection alpha = ", alpha, " rad exceeds the limit ", max_deflection,
                  " rad (min(joint limit, pi/2)): the envelope would not bound the sweep");
  if (!std::isfinite(link_length) || !(link_length > Scalar(0)))
    detail::raise("link_length = ", link_length, ": expected a finite length > 0");
  if (link_length > max_planar_magnitude<Scalar>())
    detail::raise("link_length = ", link_length, ": expected at most ", max_planar_magnitude_text<Scalar>(),
                  " (the valid numeric range, core/numeric_range.hpp)");
  if (!std::isfinite(half_width) || half_width < Scalar(0))
    detail::raise("half_width = ", half_width, ": expected a finite length >= 0");
  if (half_width > max_planar_magnitude<Scalar>())
    detail::raise("half_width = ", half_width, ": expected at most ", max_planar_magnitude_text<Scalar>(),
                  " (the valid numeric range, core/numeric_range.hpp)");
}

template <class Scalar>
CornerEnvelope<Scalar>::CornerEnvelope(Scalar alpha, Scalar link_length, Scalar half_width, Scalar max_deflection) {
  validate_corner(alpha, link_length, half_width, max_deflection);
  auto& k = k_;
  k.L = link_length;
  k.d = half_width;
  const bool tiny = !(alpha > detail::tiny_deflection<Scalar>());
  k.alpha = tiny ? Scalar(0) : alpha;
  k.sa = std::sin(k.alpha);
  k.ca = std::cos(k.alpha);
  k.keep = tiny ? Scalar(0) : Scalar(1);
  k.tiny = Scalar(1) - k.keep;
  k.inv_sa = tiny ? Scalar(0) : Scalar(1) / k.sa;

  // Trim angle theta*: root of h(theta) = L (1 + cos theta) cos(alpha - theta) - d sin(alpha),
  // increasing on [0, alpha/2] (h' = L [sin(alpha - theta) + sin(alpha - 2 theta)] there).
  Scalar th = 0;
  const Scalar L = k.L, d = k.d, a = k.alpha;
  auto h = [&](Scalar x) { return L * (Scalar(1) + std::cos(x)) * std::cos(a - x) - d * k.sa; };
  if (!tiny && d > Scalar(0) && h(Scalar(0)) < Scalar(0)) {
    if (h(a / 2) <= Scalar(0)) {
      th = a / 2;
      k.curve = Scalar(0);
      k.apex = Scalar(1);
      k.apex_x = -d * std::tan(a / 2);
      k.apex_y = d;
    } else {
      Scalar lo = 0, hi = a / 2, x = a / 4;
      for (int it = 0; it < 200; ++it) {
        const Scalar f = h(x);
        if (f > Scalar(0)) hi = x; else lo = x;
        const Scalar df = L * (std::sin(a - x) + std::sin(a - 2 * x));
        Scalar xn = df > Scalar(0) ? x - f / df : (lo + hi) / 2;
        if (!(xn > lo && xn < hi)) xn = (lo + hi) / 2;
        if (std::abs(xn - x) <= 4 * std::numeric_limits<Scalar>::epsilon() * a || hi - lo <= 4 * std::numeric_limits<Scalar>::epsilon() * a) {
          x = xn;
          break;
        }
        x = xn;
      }
      th = x;
    }
  }
  k.theta_trim = th;
  k.tau0 = tiny ? Scalar(0) : th / k.alpha;
  k.tau_span = Scalar(1) - Scalar(2) * k.tau0;
  span_ = std::max(L, -e2(Scalar(0)).x());
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Point CornerEnvelope<Scalar>::trailing_end(Scalar t) const {
  Scalar x, y, s, c;
  detail::centreline_kernel<Scalar>(k_.alpha * t, t, k_, x, y, s, c);
  const Scalar r1 = k_.keep * ((k_.sa * c - k_.ca * s) * k_.inv_sa) + k_.tiny * (Scalar(1) - t);
  return Point(-k_.L * r1, Scalar(0));
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Point CornerEnvelope<Scalar>::leading_end(Scalar t) const {
  Scalar s, c;
  detail::sincos_quadrant<Scalar>(k_.alpha * t, s, c);
  const Scalar v = k_.L * (k_.keep * (s * k_.inv_sa) + k_.tiny * t);
  return Point(v * k_.ca, v * k_.sa);
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Point CornerEnvelope<Scalar>::e1(Scalar t) const {
  Scalar x, y;
  detail::e1_kernel<Scalar>(t, k_, x, y);
  return Point(x, y);
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Point CornerEnvelope<Scalar>::e2(Scalar t) const {
  Scalar x, y;
  detail::e2_kernel<Scalar>(t, k_, x, y);
  return Point(x, y);
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Points CornerEnvelope<Scalar>::e1_points(int n) const {
  if (n < 2) detail::raise("samples = ", n, ": expected at least 2");
  Points out(n, 2);
  for (int i = 0; i < n; ++i) out.row(i) = e1(Scalar(i) / Scalar(n - 1)).transpose();
  return out;
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Points CornerEnvelope<Scalar>::e2_points(int n) const {
  if (n < 2) detail::raise("samples = ", n, ": expected at least 2");
  Points out(n, 2);
  for (int i = 0; i < n; ++i) out.row(i) = e2(Scalar(i) / Scalar(n - 1)).transpose();
  return out;
}

namespace detail {

/// Appends p unless it repeats the last row (within `tol`).
template <class Scalar>
inline void push_point(std::vector<Vec2<Scalar>>& pts, const Vec2<Scalar>& p, Scalar tol) {
  if (pts.empty() || (pts.back() - p).norm() > tol) pts.push_back(p);
}

template <class Scalar>
inline PointsX2<Scalar> to_rows(const std::vector<Vec2<Scalar>>& pts) {
  PointsX2<Scalar> out(Eigen::Index(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) out.row(Eigen::Index(i)) = pts[i].transpose();
  return out;
}

}  // namespace detail

template <class Scalar>
typename CornerEnvelope<Scalar>::Points CornerEnvelope<Scalar>::e3_points(int arc_segments) const {
  if (arc_segments < 0) detail::raise("arc_segments = ", arc_segments, ": expected >= 0 (0 = automatic)");
  const auto& k = k_;
  const Scalar tol = Scalar(16) * std::numeric_limits<Scalar>::epsilon() * (span_ + k.d);
  std::vector<Point> pts;
  detail::push_point(pts, Point(-span_, -k.d), tol);
  detail::push_point(pts, Point(Scalar(0), -k.d), tol);
  if (k.d > Scalar(0) && k.alpha > Scalar(0)) {
    const int m = arc_segments > 0 ? arc_segments
                                   : std::max(1, int(std::ceil(Scalar(16) * k.alpha / (detail::pi_v<Scalar> / 2))));
    const Scalar step = k.alpha / Scalar(m), r = k.d / std::cos(step / 2);
    for (int i = 0; i < m; ++i) {
      const Scalar phi = -detail::pi_v<Scalar> / 2 + (Scalar(i) + Scalar(0.5)) * step;
      detail::push_point(pts, Point(r * std::cos(phi), r * std::sin(phi)), tol);
    }
  }
  const Point out_normal(k.sa, -k.ca);  // right normal of the outgoing direction
  const Point dir(k.ca, k.sa);
  detail::push_point(pts, Point(k.d * out_normal), tol);
  detail::push_point(pts, Point(span_ * dir + k.d * out_normal), tol);
  return detail::to_rows(pts);
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Points CornerEnvelope<Scalar>::region_polygon(int n, int arc_segments) const {
  if (n < 2) detail::raise("samples = ", n, ": expected at least 2");
  const auto& k = k_;
  const Scalar tol = Scalar(16) * std::numeric_limits<Scalar>::epsilon() * (span_ + k.d);
  const Points e3 = e3_points(arc_segments);
  std::vector<Point> pts;
  for (Eigen::Index i = 0; i < e3.rows(); ++i) detail::push_point(pts, Point(e3.row(i).transpose()), tol);
  const Point dir(k.ca, k.sa), left(-k.sa, k.ca);
  detail::push_point(pts, Point(span_ * dir + k.d * left), tol);
  for (int i = n - 1; i >= 0; --i) detail::push_point(pts, e2(Scalar(i) / Scalar(n - 1)), tol);
  detail::push_point(pts, Point(-span_, k.d), tol);
  while (pts.size() > 1 && (pts.back() - pts.front()).norm() <= tol) pts.pop_back();
  return detail::to_rows(pts);
}

template <class Scalar>
Scalar CornerEnvelope<Scalar>::max_incursion() const {
  const Scalar half = k_.alpha / 2;
  return std::max(k_.L / 2 * std::tan(half) + k_.d, k_.d / std::cos(half));
}

template <class Scalar>
Scalar CornerEnvelope<Scalar>::centreline_area() const {
  const auto& k = k_;
  if (k.keep == Scalar(0)) return Scalar(0);
  const Scalar a = Scalar(2) * std::sin(k.alpha / 2) * std::sin(k.alpha / 2);  // 1 - cos(alpha)
  const Scalar phi = detail::area_g(k.alpha) + Scalar(4) * a * (k.sa + k.alpha) - Scalar(2) * a * a * k.alpha;
  return k.L * k.L * phi / (Scalar(16) * k.sa * k.sa);
}

template <class Scalar>
Scalar CornerEnvelope<Scalar>::area() const {
  const auto& k = k_;
  using P = Point;
  const P dir(k.ca, k.sa), right(k.sa, -k.ca);
  const P A1(-span_, -k.d), A2(Scalar(0), -k.d), A3 = k.d * right, A4 = span_ * dir + k.d * right,
      A5 = span_ * dir - k.d * right, A6 = e2(Scalar(1)), A7 = e2(Scalar(0)), A8(-span_, k.d);
  auto cross = [](const P& p, const P& q) { return p.x() * q.y() - p.y() * q.x(); };
  const Scalar straight =
      cross(A1, A2) + cross(A3, A4) + cross(A4, A5) + cross(A5, A6) + cross(A7, A8) + cross(A8, A1);
  // E2 part: -1/2 I, I = int_{theta*}^{alpha-theta*} (c + d)(c + d + c'') dtheta
  //   = 1/2 { -(L^2 / (4 sin^2 a)) Phi(psi0) - (2 d L / sin a)(sin psi0 + cos a psi0) + 2 d^2 psi0 },
  // psi0 = alpha - 2 theta*, Phi = g(psi0) + 4 a1 (sin psi0 + psi0) - 2 a1^2 psi0, a1 = 1 - cos a.
  Scalar t1 = 0, t2 = 2, psi0 = k.alpha - Scalar(2) * k.theta_trim;
  if (k.keep != Scalar(0)) {
    const Scalar a1 = Scalar(2) * std::sin(k.alpha / 2) * std::sin(k.alpha / 2);
    const Scalar sp = std::sin(psi0);
    const Scalar phi = detail::area_g(psi0) + Scalar(4) * a1 * (sp + psi0) - Scalar(2) * a1 * a1 * psi0;
    t1 = phi / (k.sa * k.sa);
    t2 = (sp + k.ca * psi0) / k.sa;
  }
  const Scalar I = Scalar(0.5) * (-(k.L * k.L / Scalar(4)) * t1 - Scalar(2) * k.d * k.L * t2 + Scalar(2) * k.d * k.d * psi0);
  return Scalar(0.5) * straight + Scalar(0.5) * k.d * k.d * k.alpha - Scalar(0.5) * I;
}

template <class Scalar>
Scalar CornerEnvelope<Scalar>::centreline_chord_error(int segments) const {
  if (segments < 1) detail::raise("segments = ", segments, ": expected >= 1");
  if (k_.keep == Scalar(0)) return Scalar(0);
  const Scalar s = std::sin(k_.alpha / (Scalar(4) * Scalar(segments)));
  return k_.L * (Scalar(3) + k_.ca) / (Scalar(2) * k_.sa) * Scalar(2) * s * s;
}

template <class Scalar>
int CornerEnvelope<Scalar>::centreline_segments_for(Scalar tolerance) const {
  if (!(tolerance > Scalar(0)) || !std::isfinite(tolerance))
    detail::raise("tolerance = ", tolerance, ": expected a finite length > 0");
  if (centreline_chord_error(1) <= tolerance) return 1;
  const Scalar x = tolerance * k_.sa / (k_.L * (Scalar(3) + k_.ca));
  const Scalar h = Scalar(4) * std::asin(std::sqrt(std::min(Scalar(1), x)));
  int n = int(std::min<Scalar>(Scalar(1e6), std::ceil(k_.alpha / h)));
  n = std::max(n, 1);
  while (n < 1000000 && centreline_chord_error(n) > tolerance) ++n;
  return n;
}

template <class Scalar>
Scalar CornerEnvelope<Scalar>::e2_chord_error(int segments) const {
  if (segments < 1) detail::raise("segments = ", segments, ": expected >= 1");
  if (k_.keep == Scalar(0)) return Scalar(0);
  const Scalar rho = std::max(Scalar(0), k_.L * (Scalar(3) + k_.ca) / (Scalar(2) * k_.sa) - k_.d);
  const Scalar s = std::sin((k_.alpha - Scalar(2) * k_.theta_trim) / (Scalar(4) * Scalar(segments)));
  return rho * Scalar(2) * s * s;
}

template <class Scalar>
typename CornerEnvelope<Scalar>::Points CornerEnvelope<Scalar>::centreline_cover(int segments) const {
  if (segments < 1) detail::raise("segments = ", segments, ": expected >= 1");
  Points out(segments + 2, 2);
  out.row(0).setZero();
  for (int i = 0; i <= segments; ++i)
    out.row(i + 1) = e1(Scalar(segments - i) / Scalar(segments)).transpose();
  return out;
}

template <class Scalar>
Scalar max_incursion(Scalar alpha, Scalar link_length, Scalar half_width, Scalar max_deflection) {
  validate_corner(alpha, link_length, half_width, max_deflection);
  const Scalar half = alpha / 2;
  return std::max(link_length / 2 * std::tan(half) + half_width, half_width / std::cos(half));
}

}  // namespace hrmplan
