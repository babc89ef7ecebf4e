#pragma once
#include "hrmplan/core/numeric_range.hpp"
// Bodies of cable_kinematics.hpp. The derivation of the per-joint coefficients is in the file
// comment there; the names follow it (A*, B* in the disk frame M, a*, b* in the arm frame).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hrmplan/core/error.hpp"
#include "hrmplan/kinematics/detail/fast_sincos.hpp"

namespace hrmplan {

namespace detail {

// Coefficients of L^2 = a0 + a1 cos psi + b1 sin psi + a2 cos 2psi + b2 sin 2psi for one joint,
// from the sin/cos of theta_M and theta_N; optionally their derivatives wrt q[2k] and q[2k+1].
template <class Scalar>
struct CableJointCoeffs {
  Scalar c[5];    // a0, a1, b1, a2, b2
  Scalar dm[5];   // d/dq[2k]
  Scalar dn[5];   // d/dq[2k+1]
};

// Eq. (4) squared, expanded: with C the hole, a = C + h e_z, b = C - h e_z (|a| = |b|), the
// vector of eq. (4) is R a - b, so L^2 = 2(rho^2 + h^2) - 2 b^T R a, R = Ry(theta_M) Rx(theta_N).
// In the disk frame (phi):
//   A0 = 2(rho^2+h^2) - rho^2 (cM + cN) + 2 h^2 cM cN,  A1 = -2 h rho sM (1 + cN),
//   B1 = 2 h rho sN (1 + cM),  A2 = -rho^2 (cM - cN),  B2 = -rho^2 sM sN.
// Odd joints have phi = psi - pi/2, i.e. (cos, sin, cos2, sin2)(phi) = (s, -c, -c2, -s2)(psi),
// so their arm-frame coefficients are (A0, -B1, A1, -A2, -B2).
template <class Scalar>
inline void cable_joint_coeffs(int k, Scalar sm, Scalar cm, Scalar sq2, Scalar cn, Scalar rho,
                               Scalar h, bool derivatives, CableJointCoeffs<Scalar>& out) {
  const bool odd = (k % 2) != 0;
  const Scalar sgn = odd ? Scalar(1) : Scalar(-1);  // theta_N = sgn q[2k+1]
  const Scalar sn = sgn * sq2;
  const Scalar r2 = rho * rho, h2 = h * h, hr2 = Scalar(2) * h * rho;
  Scalar A[5] = {Scalar(2) * (r2 + h2) - r2 * (cm + cn) + Scalar(2) * h2 * cm * cn,
                 -hr2 * sm * (Scalar(1) + cn), hr2 * sn * (Scalar(1) + cm), -r2 * (cm - cn),
                 -r2 * sm * sn};
  auto to_arm = [odd](const Scalar* a, Scalar* o) {
    if (odd) {
      o[0] = a[0]; o[1] = -a[2]; o[2] = a[1]; o[3] = -a[3]; o[4] = -a[4];
    } else {
      for (int i = 0; i < 5; ++i) o[i] = a[i];
    }
  };
  to_arm(A, out.c);
  if (derivatives) {
    // d/dtheta_M, then d/dtheta_N times dtheta_N/dq[2k+1] = sgn.
    Scalar dM[5] = {sm * (r2 - Scalar(2) * h2 * cn), -hr2 * cm * (Scalar(1) + cn), -hr2 * sm * sn,
                    r2 * sm, -r2 * cm * sn};
    Scalar dN[5] = {sn * (r2 - Scalar(2) * h2 * cm), hr2 * sm * sn, hr2 * cn * (Scalar(1) + cm),
                    -r2 * sn, -r2 * sm * cn};
    for (Scalar& v : dN) v *= sgn;
    to_arm(dM, out.dm);
    to_arm(dN, out.dn);
  }
}

}  // namespace detail

template <class Scalar>
CableKinematics<Scalar>::CableKinematics(const CableLayout& layout, int universal_joints)
    : layout_(layout), n_(universal_joints), m_(layout.cables()) {
  layout_.validate(true);
  if (universal_joints < 1)
    detail::raise<InvalidArgument>("CableKinematics: universal_joints = ", universal_joints,
                                   ": expected >= 1");
  for (int c = 0; c < m_; ++c)
    if (layout_.end_joint[c] >= n_)
      detail::raise<InvalidArgument>("CableKinematics: end_joint[", c, "] = ", layout_.end_joint[c],
                                     ": expected < universal_joints = ", n_);
  rho_ = Scalar(layout_.rho);
  h_ = Scalar(layout_.h);
  if (!in_planar_range(rho_) || !in_planar_range(h_))
    detail::raise<InvalidArgument>("CableKinematics: rho = ", layout_.rho, " and h = ", layout_.h,
                                   " must be at most ", max_planar_magnitude_text<Scalar>(), " for this scalar type");
  cpsi_.resize(m_); spsi_.resize(m_); c2psi_.resize(m_); s2psi_.resize(m_);
  for (int c = 0; c < m_; ++c) {
    // Constants in double, then rounded once. The angle is reduced to [-pi, pi] first: 2 psi of
    // a huge finite angle would overflow to infinity (and its cosine to NaN).
    const double a = std::remainder(layout_.hole_angles[c], 2.0 * M_PI);
    cpsi_[c] = Scalar(std::cos(a));
    spsi_[c] = Scalar(std::sin(a));
    c2psi_[c] = Scalar(std::cos(2.0 * a));
    s2psi_[c] = Scalar(std::sin(2.0 * a));
  }
  run_offset_.assign(1, 0);
  for (int k = 0; k < n_; ++k) {
    int c = 0;
    while (c < m_) {
      while (c < m_ && layout_.end_joint[c] < k) ++c;
      if (c == m_) break;
      const int b = c;
      while (c < m_ && layout_.end_joint[c] >= k) ++c;
      run_begin_.push_back(b);
      run_end_.push_back(c);
    }
    run_offset_.push_back(static_cast<int>(run_begin_.size()));
  }
}

template <class Scalar>
Eigen::Matrix<Scalar, 2, 1> CableKinematics<Scalar>::universal_joint_angles(int k, Scalar q_first,
                                                                            Scalar q_second) {
  return {q_first, Scalar(theta_n_sign(k)) * q_second};
}

template <class Scalar>
Scalar CableKinematics<Scalar>::hole_phi(int k, Scalar psi) {
  return (k % 2 == 0) ? psi : psi - Scalar(M_PI / 2);
}

template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> CableKinematics<Scalar>::disk_rotation(int k) {
  Eigen::Matrix<Scalar, 3, 3> R;
  if (k % 2 == 0)  // x_M = +y, y_M = +z, z_M = +x
    R << 0, 0, 1,
         1, 0, 0,
         0, 1, 0;
  else             // x_M = +z, y_M = -y, z_M = +x
    R << 0, 0, 1,
         0, -1, 0,
         1, 0, 0;
  return R;
}

template <class Scalar>
void CableKinematics<Scalar>::check_q(const Scalar* q, Eigen::Index size, const char* name,
                                      Eigen::Index row) const {
  if (size != 2 * n_)
    detail::raise<InvalidArgument>(name, ": expected ", 2 * n_, " joint angles (2 x ", n_,
                                   " universal joints), got ", size);
  for (Eigen::Index i = 0; i < size; ++i)
    if (!std::isfinite(q[i])) {
      if (row < 0) detail::raise<InvalidArgument>(name, "[", i, "] = ", q[i], ": expected a finite angle (rad)");
      detail::raise<InvalidArgument>(name, "[", row, ", ", i, "] = ", q[i], ": expected a finite angle (rad)");
    }
}

template <class Scalar>
void CableKinematics<Scalar>::check_target(const Scalar* L, Eigen::Index size, Eigen::Index row) const {
  if (size != m_)
    detail::raise<InvalidArgument>("lengths: expected ", m_, " cable lengths, got ", size);
  for (Eigen::Index c = 0; c < size; ++c)
    // The upper bound keeps the squared residual finite (core/numeric_range.hpp); any length
    // above 2 sqrt(rho^2 + h^2) per crossed joint is unreachable anyway.
    if (!(in_planar_range(L[c]) && L[c] >= Scalar(0))) {
      if (row < 0)
        detail::raise<InvalidArgument>("lengths[", c, "] = ", L[c], ": expected a finite length >= 0 and <= ",
                                       max_planar_magnitude_text<Scalar>());
      detail::raise<InvalidArgument>("lengths[", row, ", ", c, "] = ", L[c], ": expected a finite length >= 0 and <= ",
                                     max_planar_magnitude_text<Scalar>());
    }
}

template <class Scalar>
void CableKinematics<Scalar>::check_options(const CableInverseOptions& o) const {
  if (o.max_iterations < 1)
    detail::raise<InvalidArgument>("CableInverseOptions.max_iterations = ", o.max_iterations, ": expected >= 1");
  if (!std::isfinite(o.residual_tolerance))
    detail::raise<InvalidArgument>("CableInverseOptions.residual_tolerance = ", o.residual_tolerance,
                                   ": expected a finite value (<= 0 for automatic)");
  if (!(std::isfinite(o.initial_damping) && o.initial_damping > 0))
    detail::raise<InvalidArgument>("CableInverseOptions.initial_damping = ", o.initial_damping, ": expected > 0");
  if (!(std::isfinite(o.max_step) && o.max_step > 0))
    detail::raise<InvalidArgument>("CableInverseOptions.max_step = ", o.max_step, ": expected > 0");
}

template <class Scalar>
void CableKinematics<Scalar>::lengths_kernel(const Scalar* q, Scalar* out) const {
  constexpr int kChunk = 8;  // universal joints per vectorised sin/cos block
  using Block = Eigen::Array<Scalar, 2 * kChunk, 1>;
  Eigen::Map<Vector> L(out, m_);
  L.setZero();
  detail::CableJointCoeffs<Scalar> co;
  for (int k0 = 0; k0 < n_; k0 += kChunk) {
    const int nk = std::min(kChunk, n_ - k0);
    Block ang = Block::Zero(), s, c;
    ang.head(2 * nk) = Eigen::Map<const Eigen::Array<Scalar, Eigen::Dynamic, 1>>(q + 2 * k0, 2 * nk);
    detail::sincos_block(ang, s, c);
    for (int kk = 0; kk < nk; ++kk) {
      const int k = k0 + kk;
      detail::cable_joint_coeffs(k, s[2 * kk], c[2 * kk], s[2 * kk + 1], c[2 * kk + 1], rho_, h_, false, co);
      const Scalar a0 = co.c[0], a1 = co.c[1], b1 = co.c[2], a2 = co.c[3], b2 = co.c[4];
      for (int r = run_offset_[k]; r < run_offset_[k + 1]; ++r) {
        const int b = run_begin_[r], len = run_end_[r] - b;
        // Rounding can take L^2 a hair below 0 where a crossing's length is 0.
        L.segment(b, len).array() +=
            (a0 + a1 * cpsi_.segment(b, len).array() + b1 * spsi_.segment(b, len).array() +
             a2 * c2psi_.segment(b, len).array() + b2 * s2psi_.segment(b, len).array())
                .max(Scalar(0))
                .sqrt();
      }
    }
  }
}

template <class Scalar>
template <class F>
void CableKinematics<Scalar>::for_each_crossing(const Scalar* q, F&& f) const {
  using std::sqrt;
  detail::CableJointCoeffs<Scalar> co;
  // |dL/dq| <= sqrt(rho^2 + h^2): a joint angle turns the upper hole about an axis through the
  // joint centre, at distance sqrt(rho^2 + h^2) from it, and a distance changes no faster than
  // an end point moves. d(L^2) / (2 L) cancels where a crossing's length passes near 0 (only
  // beyond max_bend_angle()); in float the rounding of L^2 then gives huge quotients. Clamping
  // to the bound changes nothing elsewhere (the exact value is within it).
  const Scalar bound = sqrt(rho_ * rho_ + h_ * h_);
  auto clamp_rate = [bound](Scalar v) { return std::clamp(v, -bound, bound); };
  for (int k = 0; k < n_; ++k) {
    Eigen::Array<Scalar, 2, 1> ang(q[2 * k], q[2 * k + 1]), s, c;
    detail::sincos_block(ang, s, c);
    detail::cable_joint_coeffs(k, s[0], c[0], s[1], c[1], rho_, h_, true, co);
    for (int r = run_offset_[k]; r < run_offset_[k + 1]; ++r)
      for (int cb = run_begin_[r]; cb < run_end_[r]; ++cb) {
        const Scalar t[5] = {Scalar(1), cpsi_[cb], spsi_[cb], c2psi_[cb], s2psi_[cb]};
        Scalar L2 = 0, dm = 0, dn = 0;
        for (int i = 0; i < 5; ++i) {
          L2 += co.c[i] * t[i];
          dm += co.dm[i] * t[i];
          dn += co.dn[i] * t[i];
        }
        const Scalar Lk = sqrt(std::max(L2, Scalar(0)));
        if (Lk > Scalar(0))  // dL = d(L^2) / (2 L); no derivative where the holes meet
          f(k, cb, Lk, clamp_rate(dm / (Scalar(2) * Lk)), clamp_rate(dn / (Scalar(2) * Lk)), true);
        else
          f(k, cb, Lk, Scalar(0), Scalar(0), false);
      }
  }
}

template <class Scalar>
void CableKinematics<Scalar>::jacobian_kernel(const Scalar* q, Scalar* J, Eigen::Index rs,
                                              Eigen::Index cs, Scalar* len) const {
  for (int c = 0; c < m_; ++c)
    for (int i = 0; i < 2 * n_; ++i) J[c * rs + i * cs] = Scalar(0);
  if (len)
    for (int c = 0; c < m_; ++c) len[c] = Scalar(0);
  for_each_crossing(q, [&](int k, int cb, Scalar Lk, Scalar d1, Scalar d2, bool has) {
    if (len) len[cb] += Lk;
    if (has) {
      J[cb * rs + (2 * k) * cs] = d1;
      J[cb * rs + (2 * k + 1) * cs] = d2;
    }
  });
}

template <class Scalar>
void CableKinematics<Scalar>::length_rates_kernel(const Scalar* q, const Scalar* qd, Scalar* len, Scalar* rate) const {
  // for_each_crossing's arithmetic in the same order, up to 16 cables of a run at a time
  // (vectorised): the same bits as the per-crossing loop.
  using std::sqrt;
  constexpr int kChunk = 16;  // cables per step: fixed-capacity arrays, no allocation
  using Arr = Eigen::Array<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, kChunk, 1>;
  Eigen::Map<Eigen::Array<Scalar, Eigen::Dynamic, 1>> L(len, m_), R(rate, m_);
  L.setZero();
  R.setZero();
  detail::CableJointCoeffs<Scalar> co;
  const Scalar bound = sqrt(rho_ * rho_ + h_ * h_);
  for (int k = 0; k < n_; ++k) {
    Eigen::Array<Scalar, 2, 1> ang(q[2 * k], q[2 * k + 1]), s, c;
    detail::sincos_block(ang, s, c);
    detail::cable_joint_coeffs(k, s[0], c[0], s[1], c[1], rho_, h_, true, co);
    const Scalar r0 = qd[2 * k], r1 = qd[2 * k + 1];
    for (int r = run_offset_[k]; r < run_offset_[k + 1]; ++r)
      for (int b = run_begin_[r]; b < run_end_[r]; b += kChunk) {
        const int n = std::min(kChunk, run_end_[r] - b);
        const auto cp = cpsi_.segment(b, n).array(), sp = spsi_.segment(b, n).array();
        const auto c2 = c2psi_.segment(b, n).array(), s2 = s2psi_.segment(b, n).array();
        auto poly = [&](const Scalar* a) { return a[0] + a[1] * cp + a[2] * sp + a[3] * c2 + a[4] * s2; };
        const Arr Lk = poly(co.c).max(Scalar(0)).sqrt();
        const Arr twoL = Scalar(2) * Lk;
        // dL = d(L^2) / (2 L), clamped to the holes' speed; no derivative where the holes meet.
        auto rate_of = [&](const Scalar* dpoly) {
          return (Lk > Scalar(0)).select((poly(dpoly) / twoL).max(-bound).min(bound), Scalar(0));
        };
        L.segment(b, n) += Lk;
        // An angle at rest adds a zero term: skipped (a planar arm's yaw joints), which changes
        // at most the sign of a rate that is zero.
        if (r0 != Scalar(0) && r1 != Scalar(0)) R.segment(b, n) += rate_of(co.dm) * r0 + rate_of(co.dn) * r1;
        else if (r0 != Scalar(0)) R.segment(b, n) += rate_of(co.dm) * r0;
        else if (r1 != Scalar(0)) R.segment(b, n) += rate_of(co.dn) * r1;
      }
  }
}

template <class Scalar>
void CableKinematics<Scalar>::length_rates(Eigen::Ref<const Vector> q, Eigen::Ref<const Vector> q_dot,
                                           Eigen::Ref<Vector> len, Eigen::Ref<Vector> rate) const {
  check_q(q.data(), q.size(), "q", -1);
  check_q(q_dot.data(), q_dot.size(), "q_dot", -1);
  if (len.size() != m_ || rate.size() != m_)
    detail::raise<InvalidArgument>("length_rates (outputs): expected ", m_, " entries each, got ", len.size(), " and ",
                                   rate.size());
  length_rates_kernel(q.data(), q_dot.data(), len.data(), rate.data());
}

template <class Scalar>
void CableKinematics<Scalar>::lengths(Eigen::Ref<const Vector> q, Eigen::Ref<Vector> out) const {
  check_q(q.data(), q.size(), "q", -1);
  if (out.size() != m_)
    detail::raise<InvalidArgument>("lengths (output): expected ", m_, " entries, got ", out.size());
  lengths_kernel(q.data(), out.data());
}

template <class Scalar>
typename CableKinematics<Scalar>::Vector CableKinematics<Scalar>::lengths(Eigen::Ref<const Vector> q) const {
  Vector out(m_);
  lengths(q, out);
  return out;
}

template <class Scalar>
void CableKinematics<Scalar>::lengths_batch(Eigen::Ref<const RowMatrix> q, Eigen::Ref<RowMatrix> out) const {
  if (q.cols() != 2 * n_)
    detail::raise<InvalidArgument>("q: expected shape (N, ", 2 * n_, "), got (", q.rows(), ", ", q.cols(), ")");
  if (out.rows() != q.rows() || out.cols() != m_)
    detail::raise<InvalidArgument>("lengths (output): expected shape (", q.rows(), ", ", m_, "), got (",
                                   out.rows(), ", ", out.cols(), ")");
  for (Eigen::Index i = 0; i < q.rows(); ++i) check_q(q.row(i).data(), q.cols(), "q", i);
  for (Eigen::Index i = 0; i < q.rows(); ++i) lengths_kernel(q.row(i).data(), out.row(i).data());
}

template <class Scalar>
void CableKinematics<Scalar>::jacobian(Eigen::Ref<const Vector> q, Eigen::Ref<Matrix> J,
                                       std::optional<Eigen::Ref<Vector>> len) const {
  check_q(q.data(), q.size(), "q", -1);
  if (J.rows() != m_ || J.cols() != 2 * n_)
    detail::raise<InvalidArgument>("J_L_q (output): expected shape (", m_, ", ", 2 * n_, "), got (",
                                   J.rows(), ", ", J.cols(), ")");
  if (len && len->size() != m_)
    detail::raise<InvalidArgument>("lengths (output): expected ", m_, " entries, got ", len->size());
  jacobian_kernel(q.data(), J.data(), 1, J.outerStride(), len ? len->data() : nullptr);
}

template <class Scalar>
void CableKinematics<Scalar>::jacobian_batch(Eigen::Ref<const RowMatrix> q, Eigen::Ref<RowMatrix> J) const {
  if (q.cols() != 2 * n_)
    detail::raise<InvalidArgument>("q: expected shape (N, ", 2 * n_, "), got (", q.rows(), ", ", q.cols(), ")");
  if (J.rows() != q.rows() || J.cols() != Eigen::Index(m_) * 2 * n_)
    detail::raise<InvalidArgument>("J_L_q (output): expected shape (", q.rows(), ", ", m_ * 2 * n_,
                                   "), got (", J.rows(), ", ", J.cols(), ")");
  for (Eigen::Index i = 0; i < q.rows(); ++i) check_q(q.row(i).data(), q.cols(), "q", i);
  for (Eigen::Index i = 0; i < q.rows(); ++i) jacobian_kernel(q.row(i).data(), J.row(i).data(), 2 * n_, 1, nullptr);
}

// Buffers of one solve, reused across a batch.
template <class Scalar>
struct CableKinematics<Scalar>::Workspace {
  Matrix J, A;
  Vector L, r, g, dq, q_try, L_try, diag;
  Eigen::LDLT<Matrix> ldlt;
  Workspace(int m, int d)
      : J(m, d), A(d, d), L(m), r(m), g(d), dq(d), q_try(d), L_try(m), diag(d), ldlt(d) {}
};

template <class Scalar>
typename CableKinematics<Scalar>::Report CableKinematics<Scalar>::solve(const Scalar* target, Scalar* qp,
                                                                        const CableInverseOptions& o,
                                                                        Workspace& w) const {
  const int d = 2 * n_;
  Eigen::Map<Vector> q(qp, d);
  Eigen::Map<const Vector> Lt(target, m_);
  Report rep;
  Scalar tol = Scalar(o.residual_tolerance);
  if (!(o.residual_tolerance > 0)) {
    const Scalar scale = std::max({Scalar(1), Lt.maxCoeff(), Scalar(2) * h_ * Scalar(n_)});
    tol = Scalar(64) * std::numeric_limits<Scalar>::epsilon() * std::sqrt(Scalar(m_)) * scale;
  }
  Scalar lambda = Scalar(o.initial_damping);
  const Scalar max_step = Scalar(o.max_step);
  jacobian_kernel(q.data(), w.J.data(), 1, w.J.outerStride(), w.L.data());
  w.r = w.L - Lt;
  Scalar cost = w.r.squaredNorm();
  auto finish = [&](bool ok, std::string why) {
    rep.converged = ok;
    rep.residual_norm = std::sqrt(cost);
    rep.message = detail::concat(why, ": residual ", rep.residual_norm, ok ? " <= " : " > ",
                                 "tolerance ", tol, " after ", rep.iterations, " iterations");
    return rep;
  };
  while (true) {
    if (std::sqrt(cost) <= tol) return finish(true, "converged");
    if (rep.iterations >= o.max_iterations) return finish(false, "iteration limit reached");
    w.A.noalias() = w.J.transpose() * w.J;
    w.g.noalias() = w.J.transpose() * w.r;
    w.diag = w.A.diagonal().cwiseMax(std::numeric_limits<Scalar>::epsilon() * (Scalar(1) + w.A.diagonal().maxCoeff()));
    bool accepted = false;
    while (lambda <= Scalar(1e10)) {
      w.A.diagonal() += lambda * w.diag;
      w.ldlt.compute(w.A);
      w.dq = -w.ldlt.solve(w.g);
      w.A.diagonal() -= lambda * w.diag;
      const Scalar big = w.dq.cwiseAbs().maxCoeff();
      if (!std::isfinite(big)) { lambda *= Scalar(4); continue; }
      if (big > max_step) w.dq *= max_step / big;
      w.q_try = q + w.dq;
      lengths_kernel(w.q_try.data(), w.L_try.data());
      const Scalar cost_try = (w.L_try - Lt).squaredNorm();
      if (cost_try < cost) {
        q = w.q_try;
        cost = cost_try;
        lambda = std::max(lambda / Scalar(3), Scalar(1e-12));
        accepted = true;
        break;
      }
      lambda *= Scalar(4);
    }
    if (!accepted) {
      if (std::sqrt(cost) <= tol) return finish(true, "converged");
      return finish(false,
                    "stalled at a least-squares minimum (no step reduces the residual; the lengths are "
                    "probably not reachable, or q0 is too far from a solution)");
    }
    ++rep.iterations;
    jacobian_kernel(q.data(), w.J.data(), 1, w.J.outerStride(), w.L.data());
    w.r = w.L - Lt;
  }
}

template <class Scalar>
typename CableKinematics<Scalar>::Report CableKinematics<Scalar>::joints_from_lengths(
    Eigen::Ref<const Vector> target, Eigen::Ref<Vector> q, const CableInverseOptions& o) const {
  check_target(target.data(), target.size(), -1);
  check_q(q.data(), q.size(), "q0", -1);
  check_options(o);
  Workspace w(m_, 2 * n_);
  return solve(target.data(), q.data(), o, w);
}

template <class Scalar>
std::vector<typename CableKinematics<Scalar>::Report> CableKinematics<Scalar>::joints_from_lengths_batch(
    Eigen::Ref<const RowMatrix> target, Eigen::Ref<RowMatrix> q, const CableInverseOptions& o) const {
  if (target.cols() != m_)
    detail::raise<InvalidArgument>("lengths: expected shape (N, ", m_, "), got (", target.rows(), ", ",
                                   target.cols(), ")");
  if (q.rows() != target.rows() || q.cols() != 2 * n_)
    detail::raise<InvalidArgument>("q0: expected shape (", target.rows(), ", ", 2 * n_, "), got (",
                                   q.rows(), ", ", q.cols(), ")");
  for (Eigen::Index i = 0; i < target.rows(); ++i) check_target(target.row(i).data(), m_, i);
  for (Eigen::Index i = 0; i < q.rows(); ++i) check_q(q.row(i).data(), q.cols(), "q0", i);
  check_options(o);
  Workspace w(m_, 2 * n_);
  std::vector<Report> reports;
  reports.reserve(static_cast<std::size_t>(target.rows()));
  for (Eigen::Index i = 0; i < target.rows(); ++i)
    reports.push_back(solve(target.row(i).data(), q.row(i).data(), o, w));
  return reports;
}

}  // namespace hrmplan
