#pragma once
// Bodies of envelope_batch.hpp.

#include <cmath>
#include <type_traits>

namespace hrmplan {
namespace detail {

/// Block length of the batch kernels: 64 bytes of values (8 doubles, 16 floats), which keeps
/// every temporary of the kernel in registers (measured: larger blocks spill and run slower).
template <class Scalar>
constexpr int kEnvelopeBlock = int(64 / sizeof(Scalar));

/// Runs kernel(t_block, x_block, y_block) over [0, n) in blocks; the tail block is padded
/// with t = 0 and only its first values are stored.
template <class Scalar, class Kernel, class Store>
inline void run_blocks(const Scalar* t, Eigen::Index n, Kernel&& kernel, Store&& store) {
  using A = Eigen::Array<Scalar, kEnvelopeBlock<Scalar>, 1>;
  Eigen::Index i = 0;
  for (; i + kEnvelopeBlock<Scalar> <= n; i += kEnvelopeBlock<Scalar>) {
    const A tt = Eigen::Map<const A>(t + i);
    A xx, yy;
    kernel(tt, xx, yy);
    store(i, kEnvelopeBlock<Scalar>, xx, yy);
  }
  if (i < n) {
    A tt = A::Zero();
    const Eigen::Index r = n - i;
    for (Eigen::Index j = 0; j < r; ++j) tt[j] = t[i + j];
    A xx, yy;
    kernel(tt, xx, yy);
    store(i, r, xx, yy);
  }
}

template <class Scalar>
inline void store_soa(Scalar* x, Scalar* y, Eigen::Index i, Eigen::Index r,
                      const Eigen::Array<Scalar, kEnvelopeBlock<Scalar>, 1>& xx,
                      const Eigen::Array<Scalar, kEnvelopeBlock<Scalar>, 1>& yy) {
  if (r == kEnvelopeBlock<Scalar>) {
    Eigen::Map<Eigen::Array<Scalar, kEnvelopeBlock<Scalar>, 1>>(x + i) = xx;
    Eigen::Map<Eigen::Array<Scalar, kEnvelopeBlock<Scalar>, 1>>(y + i) = yy;
  } else {
    for (Eigen::Index j = 0; j < r; ++j) {
      x[i + j] = xx[j];
      y[i + j] = yy[j];
    }
  }
}

}  // namespace detail

template <class Scalar>
void sample_e1(const CornerEnvelope<Scalar>& corner, const Scalar* t, Eigen::Index n, Scalar* x, Scalar* y) {
  const auto& k = corner.constants();
  if constexpr (std::is_same_v<Scalar, double>) {
    detail::envelope_sample_double(k, false, t, long(n), x, y);  // run-time SIMD dispatch (src/)
    return;
  }
  using A = Eigen::Array<Scalar, detail::kEnvelopeBlock<Scalar>, 1>;
  detail::run_blocks<Scalar>(
      t, n, [&k](const A& tt, A& xx, A& yy) { detail::e1_kernel<Scalar>(tt, k, xx, yy); },
      [x, y](Eigen::Index i, Eigen::Index r, const A& xx, const A& yy) { detail::store_soa(x, y, i, r, xx, yy); });
}

template <class Scalar>
void sample_e2(const CornerEnvelope<Scalar>& corner, const Scalar* t, Eigen::Index n, Scalar* x, Scalar* y) {
  const auto& k = corner.constants();
  if constexpr (std::is_same_v<Scalar, double>) {
    detail::envelope_sample_double(k, true, t, long(n), x, y);  // run-time SIMD dispatch (src/)
    return;
  }
  using A = Eigen::Array<Scalar, detail::kEnvelopeBlock<Scalar>, 1>;
  detail::run_blocks<Scalar>(
      t, n, [&k](const A& tt, A& xx, A& yy) { detail::e2_kernel<Scalar>(tt, k, xx, yy); },
      [x, y](Eigen::Index i, Eigen::Index r, const A& xx, const A& yy) { detail::store_soa(x, y, i, r, xx, yy); });
}

template <class Scalar>
PointsX2<Scalar> sample_envelope(const CornerEnvelope<Scalar>& corner,
                                 const Eigen::Array<Scalar, Eigen::Dynamic, 1>& t, bool inner) {
  const Eigen::Index n = t.size();
  Eigen::Array<Scalar, Eigen::Dynamic, 1> x(n), y(n);
  const Scalar* tt = t.data();
  if (inner)
    sample_e2(corner, tt, n, x.data(), y.data());
  else
    sample_e1(corner, tt, n, x.data(), y.data());
  PointsX2<Scalar> out(n, 2);
  out.col(0) = x.matrix();
  out.col(1) = y.matrix();
  return out;
}

template <class Scalar>
CornerChain<Scalar>::CornerChain(const Eigen::Ref<const PointsX2<Scalar>>& nodes, Scalar link_length,
                                 Scalar half_width, Scalar max_deflection) {
  if (nodes.rows() < 3) detail::raise("nodes: expected a chain of at least 3 points (K x 2), got ", nodes.rows());
  if (!nodes.allFinite()) detail::raise("nodes: expected finite coordinates");
  for (Eigen::Index i = 0; i + 1 < nodes.rows(); ++i)
    if (!((nodes.row(i + 1) - nodes.row(i)).norm() > Scalar(0)))
      detail::raise("nodes[", i, "] and nodes[", i + 1, "] coincide: expected distinct consecutive nodes");
  for (Eigen::Index i = 1; i + 1 < nodes.rows(); ++i) {
    const Vec2<Scalar> a = (nodes.row(i) - nodes.row(i - 1)).transpose().normalized();
    const Vec2<Scalar> b = (nodes.row(i + 1) - nodes.row(i)).transpose().normalized();
    const Scalar defl = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    const Scalar mag = std::abs(defl);
    if (mag > max_deflection)
      detail::raise("nodes[", i, "]: deflection ", defl, " rad exceeds the limit ", max_deflection,
                    " rad (min(joint limit, pi/2))");
    corners_.emplace_back(mag, link_length, half_width, max_deflection);
    CornerFrame<Scalar> f;
    f.origin = nodes.row(i).transpose();
    f.dir = a;
    f.side = defl < Scalar(0) ? Scalar(-1) : Scalar(1);
    frames_.push_back(f);
  }
}

template <class Scalar>
PointsX2<Scalar> CornerChain<Scalar>::sample(const Eigen::Ref<const Eigen::Array<Scalar, Eigen::Dynamic, 1>>& t,
                                             bool inner) const {
  const Eigen::Index n = t.size();
  PointsX2<Scalar> out(n * Eigen::Index(size()), 2);
  Eigen::Array<Scalar, Eigen::Dynamic, 1> tt = t;
  using A = Eigen::Array<Scalar, detail::kEnvelopeBlock<Scalar>, 1>;
  for (int c = 0; c < size(); ++c) {
    const auto& k = corners_[size_t(c)].constants();
    const CornerFrame<Scalar> f = frames_[size_t(c)];
    const Scalar px = -f.side * f.dir.y(), py = f.side * f.dir.x();
    const Eigen::Index base = Eigen::Index(c) * n;
    detail::run_blocks<Scalar>(
        tt.data(), n,
        [&k, inner](const A& t_, A& xx, A& yy) {
          if (inner)
            detail::e2_kernel<Scalar>(t_, k, xx, yy);
          else
            detail::e1_kernel<Scalar>(t_, k, xx, yy);
        },
        [&](Eigen::Index i, Eigen::Index r, const A& xx, const A& yy) {
          const A wx = f.origin.x() + f.dir.x() * xx + px * yy;
          const A wy = f.origin.y() + f.dir.y() * xx + py * yy;
          for (Eigen::Index j = 0; j < r; ++j) {
            out(base + i + j, 0) = wx[j];
            out(base + i + j, 1) = wy[j];
          }
        });
  }
  return out;
}

template <class Scalar>
Vec2<Scalar> CornerChain<Scalar>::point(int i, Scalar t, bool inner) const {
  const auto& k = corners_[size_t(i)].constants();
  const CornerFrame<Scalar>& f = frames_[size_t(i)];
  const Scalar px = -f.side * f.dir.y(), py = f.side * f.dir.x();
  Scalar x, y;
  if (inner)
    detail::e2_kernel<Scalar>(t, k, x, y);
  else
    detail::e1_kernel<Scalar>(t, k, x, y);
  // Same expression order as the batch store in sample().
  return Vec2<Scalar>(f.origin.x() + f.dir.x() * x + px * y, f.origin.y() + f.dir.y() * x + py * y);
}

template <class Scalar>
PointsX2<Scalar> CornerChain<Scalar>::sample(int n, bool inner) const {
  if (n < 2) detail::raise("samples = ", n, ": expected at least 2");
  Eigen::Array<Scalar, Eigen::Dynamic, 1> t(n);
  for (int i = 0; i < n; ++i) t[i] = Scalar(i) / Scalar(n - 1);
  return sample(t, inner);
}

template <class Scalar>
std::vector<PointsX2<Scalar>> CornerChain<Scalar>::region_polygons(int n, int arc_segments) const {
  std::vector<PointsX2<Scalar>> out;
  for (int c = 0; c < size(); ++c) {
    PointsX2<Scalar> p = corners_[size_t(c)].region_polygon(n, arc_segments);
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      p.row(i) = frames_[size_t(c)].to_world(Vec2<Scalar>(p.row(i).transpose())).transpose();
    out.push_back(std::move(p));
  }
  return out;
}

template <class Scalar>
PointsX2<Scalar> arc_node_chain(const Vec2<Scalar>& center, Scalar radius, Scalar start, Scalar span,
                                Scalar link_length) {
  if (!center.allFinite() || !std::isfinite(radius) || !std::isfinite(start) || !std::isfinite(span))
    detail::raise("arc_node_chain: expected finite center, radius, start and span");
  if (!(link_length > Scalar(0)) || !std::isfinite(link_length))
    detail::raise("link_length = ", link_length, ": expected a finite length > 0");
  if (!(radius > link_length / 2))
    detail::raise("radius = ", radius, ": expected more than half the link length (", link_length / 2, ")");
  const Scalar step = Scalar(2) * std::asin(link_length / (Scalar(2) * radius));
  const int count = int(std::floor(std::abs(span) / step + Scalar(1e-9))) + 1;
  if (count > 10000000) detail::raise("arc_node_chain: span ", span, " would need more than 1e7 nodes");
  const Scalar sgn = span < Scalar(0) ? Scalar(-1) : Scalar(1);
  PointsX2<Scalar> out(count, 2);
  for (int i = 0; i < count; ++i) {
    const Scalar a = start + sgn * step * Scalar(i);
    out(i, 0) = center.x() + radius * std::cos(a);
    out(i, 1) = center.y() + radius * std::sin(a);
  }
  return out;
}

}  // namespace hrmplan
