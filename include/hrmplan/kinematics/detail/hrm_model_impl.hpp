#pragma once
// Bodies of hrmplan/kinematics/hrm_model.hpp.
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "hrmplan/core/error.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"

namespace hrmplan {
namespace detail {
namespace generic {
#include "hrmplan/kinematics/detail/hrm_lanes.inc"
}  // namespace generic

/// True if all n values are finite: an integer test of the exponent bits, which vectorises
/// (Eigen's allFinite() costs about 10 ns per 16 angles here, as much as a third of the FK).
template <class Scalar>
bool all_finite(const Scalar* p, long n) {
  if constexpr (std::is_same<Scalar, double>::value || std::is_same<Scalar, float>::value) {
    using U = typename std::conditional<sizeof(Scalar) == 8, unsigned long long, unsigned int>::type;
    const U mask = sizeof(Scalar) == 8 ? U(0x7ff0000000000000ULL) : U(0x7f800000U);
    U bad = 0;
    for (long i = 0; i < n; ++i) {
      U b;
      std::memcpy(&b, p + i, sizeof(U));
      bad |= U((b & mask) == mask);
    }
    return bad == 0;
  } else {
    for (long i = 0; i < n; ++i) {
      using std::isfinite;
      if (!isfinite(p[i])) return false;
    }
    return true;
  }
}

/// Scratch for (n+1) frames: on the stack up to 32 pairs, on the heap beyond.
template <class Scalar>
class FrameScratch {
public:
  explicit FrameScratch(int pairs) {
    const std::size_t need = std::size_t(pairs + 1) * 16;
    if (need > kStack) heap_.resize(need);
    data_ = need > kStack ? heap_.data() : stack_;
  }
  Scalar* data() { return data_; }

private:
  static constexpr std::size_t kStack = 33 * 16;
  Scalar stack_[kStack];
  std::vector<Scalar> heap_;
  Scalar* data_;
};

}  // namespace detail

template <class Scalar>
Hrm<Scalar>::Hrm(const HrmParameters& params) : params_(params) {
  params_.validate();
  n_ = params_.universal_joints;
  d_l_ = Scalar(params_.link_length);
  tip_ = Scalar(params_.tip_offset ? *params_.tip_offset : params_.link_length);
  if (params_.pair_orders.empty()) {
    for (int k = 0; k < n_; ++k) params_.pair_orders.push_back(k % 2 == 0 ? PairOrder::yaw_pitch : PairOrder::pitch_yaw);
  }
  if (!params_.tip_offset) params_.tip_offset = params_.link_length;
  yaw_pitch_.resize(std::size_t(n_));
  for (int k = 0; k < n_; ++k) yaw_pitch_[std::size_t(k)] = params_.pair_orders[std::size_t(k)] == PairOrder::yaw_pitch ? 1 : 0;
}

template <class Scalar>
Hrm<Scalar> Hrm<Scalar>::from_json(const std::string& path) {
  return Hrm(read_robot_json(path));
}

template <class Scalar>
void Hrm<Scalar>::to_json(const std::string& path) const {
  write_robot_json(path, params_);
}

template <class Scalar>
PairOrder Hrm<Scalar>::pair_order(int k) const {
  if (k < 0 || k >= n_) detail::raise("pair_order: k: expected 0 <= k < ", n_, ", got ", k);
  return params_.pair_orders[std::size_t(k)];
}

template <class Scalar>
int Hrm<Scalar>::pitch_joint(int k) const {
  return pair_order(k) == PairOrder::yaw_pitch ? 2 * k + 1 : 2 * k;
}

template <class Scalar>
int Hrm<Scalar>::yaw_joint(int k) const {
  return pair_order(k) == PairOrder::yaw_pitch ? 2 * k : 2 * k + 1;
}

template <class Scalar>
typename Hrm<Scalar>::Pose Hrm<Scalar>::home_pose() const {
  Pose M = Pose::Identity();
  M(0, 3) = Scalar(n_ - 1) * d_l_ + tip_;
  return M;
}

template <class Scalar>
PoeChain<Scalar, Eigen::Dynamic> Hrm<Scalar>::poe_chain() const {
  Eigen::Matrix<Scalar, 6, Eigen::Dynamic> screws(6, 2 * n_);
  std::vector<Pose> homes;
  const Vector3<Scalar> z(0, 0, 1), my(0, -1, 0);
  for (int k = 0; k < n_; ++k) {
    const Vector3<Scalar> qk(Scalar(k) * d_l_, 0, 0);
    const bool yp = yaw_pitch_[std::size_t(k)] != 0;
    const Vector3<Scalar> w[2] = {yp ? z : my, yp ? my : z};
    for (int j = 0; j < 2; ++j) {
      screws.col(2 * k + j).template head<3>() = -w[j].cross(qk);  // v = -omega x q (eq. 1)
      screws.col(2 * k + j).template tail<3>() = w[j];
      Pose H = Pose::Identity();
      H.template topRightCorner<3, 1>() = qk;
      homes.push_back(H);
    }
  }
  return PoeChain<Scalar, Eigen::Dynamic>(screws, home_pose(), homes);
}

template <class Scalar>
void Hrm<Scalar>::check_joints(const Eigen::Ref<const JointVector>& q) const {
  if (q.size() != 2 * n_) detail::raise("q: expected ", 2 * n_, " joint values, got ", q.size());
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    using std::isfinite;
    if (!isfinite(q(j))) detail::raise("q[", j, "]: expected a finite joint angle, got ", q(j));
  }
}

template <class Scalar>
void Hrm<Scalar>::check_batch(const Eigen::Ref<const Rows>& Q, const char* name) const {
  if (Q.cols() != 2 * n_)
    detail::raise(name, ": expected shape (N, ", 2 * n_, "), got (", Q.rows(), ", ", Q.cols(), ")");
  bool finite = true;
  if (Q.outerStride() == Q.cols()) {
    finite = detail::all_finite(Q.data(), long(Q.size()));
  } else {
    for (Eigen::Index c = 0; c < Q.rows() && finite; ++c) finite = detail::all_finite(Q.row(c).data(), long(Q.cols()));
  }
  if (!finite) {
    for (Eigen::Index c = 0; c < Q.rows(); ++c)
      for (Eigen::Index j = 0; j < Q.cols(); ++j) {
        using std::isfinite;
        if (!isfinite(Q(c, j))) detail::raise(name, "[", c, ", ", j, "]: expected a finite joint angle, got ", Q(c, j));
      }
  }
}

template <class Scalar>
void Hrm<Scalar>::check_out(const Eigen::Ref<Rows>& out, Eigen::Index rows, Eigen::Index cols, const char* name) const {
  if (out.rows() != rows || out.cols() != cols)
    detail::raise(name, ": expected shape (", rows, ", ", cols, "), got (", out.rows(), ", ", out.cols(), ")");
}

template <class Scalar>
void Hrm<Scalar>::fk_raw(const Scalar* q, Scalar* points, Scalar* frames, Scalar* tip) const {
  if constexpr (std::is_same<Scalar, double>::value) {
    detail::hrm_fk_double(n_, d_l_, tip_, yaw_pitch_.data(), q, points, frames, tip);
  } else {
    const detail::generic::LaneShape<Scalar> sh{n_, d_l_, tip_, yaw_pitch_.data()};
    detail::generic::fk_single<Scalar, detail::generic::StdSinCos>(sh, q, points, frames, tip);
  }
}

template <class Scalar>
void Hrm<Scalar>::fk_batch_raw(Eigen::Index count, const Scalar* q, Eigen::Index q_stride, Scalar* points,
                               Eigen::Index p_stride, Scalar* frames, Eigen::Index f_stride, Scalar* tip,
                               Eigen::Index t_stride) const {
  if constexpr (std::is_same<Scalar, double>::value) {
    detail::hrm_fk_batch_double(n_, d_l_, tip_, yaw_pitch_.data(), long(count), q, long(q_stride), points,
                                long(p_stride), frames, long(f_stride), tip, long(t_stride));
  } else {
    // The generic path computes lane by lane, exactly like a loop of single calls.
    for (Eigen::Index c = 0; c < count; ++c)
      fk_raw(q + c * q_stride, points ? points + c * p_stride : nullptr, frames ? frames + c * f_stride : nullptr,
             tip ? tip + c * t_stride : nullptr);
  }
}

template <class Scalar>
typename Hrm<Scalar>::Pose Hrm<Scalar>::tip_pose(const Eigen::Ref<const JointVector>& q) const {
  check_joints(q);
  Eigen::Matrix<Scalar, 4, 4, Eigen::RowMajor> T;
  fk_raw(q.data(), nullptr, nullptr, T.data());
  return T;
}

template <class Scalar>
void Hrm<Scalar>::backbone(const Eigen::Ref<const JointVector>& q, Eigen::Ref<Points> out) const {
  check_joints(q);
  if (out.rows() != n_ + 1) detail::raise("out: expected ", n_ + 1, " rows, got ", out.rows());
  if (out.outerStride() == 3) {
    fk_raw(q.data(), out.data(), nullptr, nullptr);
  } else {
    Points tmp(n_ + 1, 3);
    fk_raw(q.data(), tmp.data(), nullptr, nullptr);
    out = tmp;
  }
}

template <class Scalar>
typename Hrm<Scalar>::Points Hrm<Scalar>::backbone(const Eigen::Ref<const JointVector>& q) const {
  Points P(n_ + 1, 3);
  backbone(q, P);
  return P;
}

template <class Scalar>
void Hrm<Scalar>::frames(const Eigen::Ref<const JointVector>& q, Eigen::Ref<Poses> out) const {
  check_joints(q);
  if (out.rows() != n_ + 1) detail::raise("out: expected ", n_ + 1, " rows, got ", out.rows());
  if (out.outerStride() == 16) {
    fk_raw(q.data(), nullptr, out.data(), nullptr);
  } else {
    Poses tmp(n_ + 1, 16);
    fk_raw(q.data(), nullptr, tmp.data(), nullptr);
    out = tmp;
  }
}

template <class Scalar>
typename Hrm<Scalar>::Poses Hrm<Scalar>::frames(const Eigen::Ref<const JointVector>& q) const {
  Poses F(n_ + 1, 16);
  frames(q, F);
  return F;
}

template <class Scalar>
void Hrm<Scalar>::backbone_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), 3 * (n_ + 1), "out");
  fk_batch_raw(Q.rows(), Q.data(), Q.outerStride(), out.data(), out.outerStride(), nullptr, 0, nullptr, 0);
}

template <class Scalar>
void Hrm<Scalar>::frames_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), 16 * (n_ + 1), "out");
  fk_batch_raw(Q.rows(), Q.data(), Q.outerStride(), nullptr, 0, out.data(), out.outerStride(), nullptr, 0);
}

template <class Scalar>
void Hrm<Scalar>::tip_pose_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), 16, "out");
  fk_batch_raw(Q.rows(), Q.data(), Q.outerStride(), nullptr, 0, nullptr, 0, out.data(), out.outerStride());
}

template <class Scalar>
void Hrm<Scalar>::jacobian_batch_raw(Eigen::Index count, const Scalar* q, Eigen::Index q_stride, Scalar* J,
                                     Eigen::Index j_stride, bool body) const {
  if constexpr (std::is_same<Scalar, double>::value) {
    detail::hrm_jacobian_batch_double(n_, d_l_, tip_, yaw_pitch_.data(), long(count), q, long(q_stride), J,
                                      long(j_stride), body);
  } else {
    const detail::generic::LaneShape<Scalar> sh{n_, d_l_, tip_, yaw_pitch_.data()};
    for (Eigen::Index c = 0; c < count; ++c)
      detail::generic::fk_single<Scalar, detail::generic::StdSinCos>(sh, q + c * q_stride, nullptr, nullptr, nullptr,
                                                                     J + c * j_stride, body);
  }
}

// A single call assembles J from the frames of the single FK (measured faster than the W = 1
// lane kernel: 131 vs 214 ns); the batch kernel performs the very same operations per column
// (same axis and centre values, same cross-product and R^T order, no fused operations), so a
// batch still equals a loop of single calls bit for bit (tested on every instruction set).
// J(r, j) is written at J[r * row_stride + j]... expressed through col_stride: for a column-major
// 6 x 2n matrix col_stride = 6 and rows are contiguous; for the row-major batch layout rows are
// 2n apart. We pass the column stride and derive the row stride from it.
template <class Scalar>
void Hrm<Scalar>::jacobian_from_frames(const Scalar* F, Scalar* J, Eigen::Index col_stride, bool body) const {
  const Eigen::Index row_stride = col_stride == 6 ? 1 : 2 * n_;
  const Scalar* E = F + 16 * n_;  // tip pose
  auto rot = [](const Scalar* T, int r, int c) { return T[4 * r + c]; };
  auto put = [&](int j, const Vector3<Scalar>& v, const Vector3<Scalar>& w) {
    for (int r = 0; r < 3; ++r) {
      J[r * row_stride + j * col_stride] = v(r);
      J[(r + 3) * row_stride + j * col_stride] = w(r);
    }
  };
  const Vector3<Scalar> pE(E[3], E[7], E[11]);
  for (int k = 0; k < n_; ++k) {
    const Scalar* Fk = F + 16 * k;
    const Vector3<Scalar> pk(Fk[3], Fk[7], Fk[11]);
    const bool yp = yaw_pitch_[std::size_t(k)] != 0;
    // First axis: pair k's first unit axis in link k-1's frame (R_{-1} = I); second: in link k's.
    Vector3<Scalar> w1, w2;
    if (k == 0) {
      w1 = yp ? Vector3<Scalar>(0, 0, 1) : Vector3<Scalar>(0, -1, 0);
    } else {
      const Scalar* Fp = F + 16 * (k - 1);
      w1 = yp ? Vector3<Scalar>(rot(Fp, 0, 2), rot(Fp, 1, 2), rot(Fp, 2, 2))
              : Vector3<Scalar>(-rot(Fp, 0, 1), -rot(Fp, 1, 1), -rot(Fp, 2, 1));
    }
    w2 = yp ? Vector3<Scalar>(-rot(Fk, 0, 1), -rot(Fk, 1, 1), -rot(Fk, 2, 1))
            : Vector3<Scalar>(rot(Fk, 0, 2), rot(Fk, 1, 2), rot(Fk, 2, 2));
    const Vector3<Scalar> w[2] = {w1, w2};
    for (int j = 0; j < 2; ++j) {
      if (!body) {
        put(2 * k + j, pk.cross(w[j]), w[j]);  // v = -omega x p
      } else {
        // Ad_{T^-1} [v; w] = [R^T (v - pE x w); R^T w] with v = pk x w.
        const Vector3<Scalar> vs = (pk - pE).cross(w[j]);
        Vector3<Scalar> vb, wb;
        for (int r = 0; r < 3; ++r) {
          vb(r) = rot(E, 0, r) * vs(0) + rot(E, 1, r) * vs(1) + rot(E, 2, r) * vs(2);
          wb(r) = rot(E, 0, r) * w[j](0) + rot(E, 1, r) * w[j](1) + rot(E, 2, r) * w[j](2);
        }
        put(2 * k + j, vb, wb);
      }
    }
  }
}


template <class Scalar>
typename Hrm<Scalar>::Jacobian Hrm<Scalar>::space_jacobian(const Eigen::Ref<const JointVector>& q) const {
  check_joints(q);
  detail::FrameScratch<Scalar> F(n_);
  fk_raw(q.data(), nullptr, F.data(), nullptr);
  Jacobian J(6, 2 * n_);
  jacobian_from_frames(F.data(), J.data(), 6, false);
  return J;
}

template <class Scalar>
typename Hrm<Scalar>::Jacobian Hrm<Scalar>::body_jacobian(const Eigen::Ref<const JointVector>& q) const {
  check_joints(q);
  detail::FrameScratch<Scalar> F(n_);
  fk_raw(q.data(), nullptr, F.data(), nullptr);
  Jacobian J(6, 2 * n_);
  jacobian_from_frames(F.data(), J.data(), 6, true);
  return J;
}

template <class Scalar>
void Hrm<Scalar>::space_jacobian_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), 12 * n_, "out");
  jacobian_batch_raw(Q.rows(), Q.data(), Q.outerStride(), out.data(), out.outerStride(), false);
}

template <class Scalar>
void Hrm<Scalar>::body_jacobian_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), 12 * n_, "out");
  jacobian_batch_raw(Q.rows(), Q.data(), Q.outerStride(), out.data(), out.outerStride(), true);
}

namespace detail {
template <class Scalar>
void check_base(const Eigen::Ref<const Vector3<Scalar>>& b, const char* name, Eigen::Index row = -1) {
  for (int i = 0; i < 3; ++i) {
    using std::isfinite;
    if (!isfinite(b(i))) {
      if (row < 0) raise(name, "[", i, "]: expected a finite base pose (x, y, heading), got ", b(i));
      raise(name, "[", row, ", ", i, "]: expected a finite base pose (x, y, heading), got ", b(i));
    }
  }
}
}  // namespace detail

template <class Scalar>
typename Hrm<Scalar>::Pose Hrm<Scalar>::world_tip_pose(const Eigen::Ref<const BasePose>& base,
                                                       const Eigen::Ref<const JointVector>& q) const {
  detail::check_base<Scalar>(base, "base");
  return planar_pose(base(0), base(1), base(2)) * tip_pose(q);
}

template <class Scalar>
void Hrm<Scalar>::world_backbone(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q,
                                 Eigen::Ref<Points> out) const {
  detail::check_base<Scalar>(base, "base");
  backbone(q, out);
  using std::cos;
  using std::sin;
  const Scalar c = cos(base(2)), s = sin(base(2));
  for (Eigen::Index k = 0; k < out.rows(); ++k) {
    const Scalar x = out(k, 0), y = out(k, 1);
    out(k, 0) = c * x - s * y + base(0);
    out(k, 1) = s * x + c * y + base(1);
  }
}

template <class Scalar>
void Hrm<Scalar>::world_frames(const Eigen::Ref<const BasePose>& base, const Eigen::Ref<const JointVector>& q,
                               Eigen::Ref<Poses> out) const {
  detail::check_base<Scalar>(base, "base");
  frames(q, out);
  const Pose Twb = planar_pose(base(0), base(1), base(2));
  for (Eigen::Index k = 0; k < out.rows(); ++k) {
    Eigen::Map<Eigen::Matrix<Scalar, 4, 4, Eigen::RowMajor>> F(out.row(k).data());
    const Pose Fw = Twb * Pose(F);
    F = Fw;
  }
}

template <class Scalar>
typename Hrm<Scalar>::Jacobian Hrm<Scalar>::world_space_jacobian(const Eigen::Ref<const BasePose>& base,
                                                                 const Eigen::Ref<const JointVector>& q) const {
  detail::check_base<Scalar>(base, "base");
  const int nb = num_base_dofs();
  Jacobian J(6, nb + 2 * n_);
  const Pose Twb = planar_pose(base(0), base(1), base(2));
  J.rightCols(2 * n_) = se3_adjoint(Twb) * space_jacobian(q);
  if (nb == 2) {
    using std::cos;
    using std::sin;
    J.col(0) << cos(base(2)), sin(base(2)), Scalar(0), Scalar(0), Scalar(0), Scalar(0);
    J.col(1) << base(1), -base(0), Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  }
  return J;
}

template <class Scalar>
typename Hrm<Scalar>::Jacobian Hrm<Scalar>::world_body_jacobian(const Eigen::Ref<const BasePose>& base,
                                                                const Eigen::Ref<const JointVector>& q) const {
  const Jacobian Js = world_space_jacobian(base, q);
  return se3_adjoint(se3_inverse(world_tip_pose(base, q))) * Js;
}

template <class Scalar>
void Hrm<Scalar>::world_backbone_batch(const Eigen::Ref<const Rows>& bases, const Eigen::Ref<const Rows>& Q,
                                       Eigen::Ref<Rows> out) const {
  if (bases.cols() != 3 || bases.rows() != Q.rows())
    detail::raise("bases: expected shape (", Q.rows(), ", 3), got (", bases.rows(), ", ", bases.cols(), ")");
  for (Eigen::Index c = 0; c < bases.rows(); ++c) detail::check_base<Scalar>(bases.row(c).transpose(), "bases", c);
  backbone_batch(Q, out);
  using std::cos;
  using std::sin;
  for (Eigen::Index c = 0; c < Q.rows(); ++c) {
    const Scalar co = cos(bases(c, 2)), si = sin(bases(c, 2));
    Scalar* row = out.data() + c * out.outerStride();
    for (int k = 0; k <= n_; ++k) {
      const Scalar x = row[3 * k], y = row[3 * k + 1];
      row[3 * k] = co * x - si * y + bases(c, 0);
      row[3 * k + 1] = si * x + co * y + bases(c, 1);
    }
  }
}

template <class Scalar>
void Hrm<Scalar>::world_tip_pose_batch(const Eigen::Ref<const Rows>& bases, const Eigen::Ref<const Rows>& Q,
                                       Eigen::Ref<Rows> out) const {
  if (bases.cols() != 3 || bases.rows() != Q.rows())
    detail::raise("bases: expected shape (", Q.rows(), ", 3), got (", bases.rows(), ", ", bases.cols(), ")");
  for (Eigen::Index c = 0; c < bases.rows(); ++c) detail::check_base<Scalar>(bases.row(c).transpose(), "bases", c);
  tip_pose_batch(Q, out);
  for (Eigen::Index c = 0; c < Q.rows(); ++c) {
    Eigen::Map<Eigen::Matrix<Scalar, 4, 4, Eigen::RowMajor>> T(out.data() + c * out.outerStride());
    const Pose Tw = planar_pose(bases(c, 0), bases(c, 1), bases(c, 2)) * Pose(T);
    T = Tw;
  }
}

template <class Scalar>
Scalar Hrm<Scalar>::default_backbone_tolerance() {
  return std::is_same<Scalar, float>::value ? Scalar(1e-4) : Scalar(1e-6);
}

template <class Scalar>
void Hrm<Scalar>::check_backbone_raw(const Scalar* P, Scalar rel_tol, Eigen::Index row) const {
  using std::abs;
  using std::isfinite;
  using std::sqrt;
  auto where = [&](int k) {
    return row < 0 ? detail::concat("points[", k, "]") : detail::concat("points[", row, ", ", k, "]");
  };
  // A relative tolerance of 1 or more would admit zero-length links (no direction to invert).
  if (!(rel_tol >= Scalar(0) && rel_tol < Scalar(1)))
    detail::raise("rel_tol: expected a relative tolerance in [0, 1), got ", rel_tol);
  if (!detail::all_finite(P, 3 * (n_ + 1)))
    for (int k = 0; k <= n_; ++k)
      for (int i = 0; i < 3; ++i)
        if (!isfinite(P[3 * k + i]))
          detail::raise(where(k), ": expected finite coordinates, got ", P[3 * k + i], " at component ", i);
  const Scalar r0 = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
  if (r0 > rel_tol * d_l_)
    detail::raise(where(0), ": expected the base origin (pair 0's centre, within ", rel_tol * d_l_, "), got (",
                  P[0], ", ", P[1], ", ", P[2], ")");
  for (int k = 0; k < n_; ++k) {
    const Scalar d[3] = {P[3 * k + 3] - P[3 * k], P[3 * k + 4] - P[3 * k + 1], P[3 * k + 5] - P[3 * k + 2]};
    const Scalar len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const Scalar expect = k + 1 < n_ ? d_l_ : tip_;
    if (!(abs(len - expect) <= rel_tol * expect))
      detail::raise(where(k + 1), ": distance to ", row < 0 ? detail::concat("points[", k, "]") : detail::concat("point ", k),
                    " is ", len, ", expected ", k + 1 < n_ ? "link_length " : "tip_offset ", expect,
                    " (relative tolerance ", rel_tol, ")");
  }
}

template <class Scalar>
void Hrm<Scalar>::inverse_raw(const Scalar* P, Scalar* q, Scalar rel_tol, Eigen::Index row) const {
  using std::atan2;
  using std::sqrt;
  check_backbone_raw(P, rel_tol, row);
  if constexpr (std::is_same<Scalar, double>::value) {
    // the vectorised kernel (count = 1: the same operations as a batch)
    detail::hrm_inverse_batch_double(n_, d_l_, tip_, yaw_pitch_.data(), 1, P, 0, q, 0);
    return;
  }
  Scalar R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int k = 0; k < n_; ++k) {
    const Scalar d[3] = {P[3 * k + 3] - P[3 * k], P[3 * k + 4] - P[3 * k + 1], P[3 * k + 5] - P[3 * k + 2]};
    const Scalar len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    // u = R^T d / len, the link direction in link k-1's frame.
    Scalar u[3];
    for (int i = 0; i < 3; ++i) u[i] = (R[i] * d[0] + R[3 + i] * d[1] + R[6 + i] * d[2]) / len;
    const bool yp = yaw_pitch_[std::size_t(k)] != 0;
    // A e_x = (ca cb, sa cb, sb) for (z, -y), (ca cb, sb, sa cb) for (-y, z); with cb >= 0 the
    // sines and cosines follow from u without trigonometry (only the angles need atan2).
    const Scalar ua = u[0], ub = yp ? u[1] : u[2], us = yp ? u[2] : u[1];
    const Scalar hyp = sqrt(ua * ua + ub * ub);
    q[2 * k] = atan2(ub, ua);
    q[2 * k + 1] = atan2(us, hyp);
    const Scalar nrm = sqrt(hyp * hyp + us * us);  // 1 up to rounding
    Scalar ca[1] = {Scalar(1)}, sa[1] = {Scalar(0)};
    if (hyp > Scalar(0)) {
      ca[0] = ua / hyp;
      sa[0] = ub / hyp;
    } else {
      // Exactly +-90 degrees on the second axis: the first angle is free. Take 0, the angle the
      // rotation update below uses (ca = 1, sa = 0); atan2 of signed zeros could give +-pi, and a
      // stored angle that differs from the frame propagated to the next pairs turned every later
      // link (fuzz_numeric found backbone(joints_from_backbone(P)) off by the whole arm).
      q[2 * k] = Scalar(0);
    }
    const Scalar cb[1] = {hyp / nrm}, sb[1] = {us / nrm};
    Scalar R2[9][1];
    for (int e = 0; e < 9; ++e) R2[e][0] = R[e];
    detail::generic::pair_step<Scalar, 1>(R2, ca, sa, cb, sb, yp);
    for (int e = 0; e < 9; ++e) R[e] = R2[e][0];
  }
}

template <class Scalar>
void Hrm<Scalar>::joints_from_backbone(const Eigen::Ref<const Points>& points, Eigen::Ref<JointVector> q,
                                       Scalar rel_tol) const {
  if (points.rows() != n_ + 1) detail::raise("points: expected ", n_ + 1, " backbone points, got ", points.rows());
  if (q.size() != 2 * n_) detail::raise("q: expected ", 2 * n_, " joint values, got ", q.size());
  if (points.outerStride() == 3) {
    inverse_raw(points.data(), q.data(), rel_tol, -1);
  } else {
    const Points tmp = points;
    inverse_raw(tmp.data(), q.data(), rel_tol, -1);
  }
}

template <class Scalar>
typename Hrm<Scalar>::JointVector Hrm<Scalar>::joints_from_backbone(const Eigen::Ref<const Points>& points,
                                                                    Scalar rel_tol) const {
  JointVector q(2 * n_);
  joints_from_backbone(points, q, rel_tol);
  return q;
}

template <class Scalar>
void Hrm<Scalar>::joints_from_backbone_batch(const Eigen::Ref<const Rows>& P, Eigen::Ref<Rows> out,
                                             Scalar rel_tol) const {
  if (P.cols() != 3 * (n_ + 1))
    detail::raise("points: expected shape (N, ", 3 * (n_ + 1), "), got (", P.rows(), ", ", P.cols(), ")");
  check_out(out, P.rows(), 2 * n_, "out");
  if constexpr (std::is_same<Scalar, double>::value) {
    // validate every row first (messages name the row), then the vectorised kernel
    for (Eigen::Index c = 0; c < P.rows(); ++c) check_backbone_raw(P.data() + c * P.outerStride(), rel_tol, c);
    detail::hrm_inverse_batch_double(n_, d_l_, tip_, yaw_pitch_.data(), long(P.rows()), P.data(),
                                     long(P.outerStride()), out.data(), long(out.outerStride()));
  } else {
    for (Eigen::Index c = 0; c < P.rows(); ++c)
      inverse_raw(P.data() + c * P.outerStride(), out.data() + c * out.outerStride(), rel_tol, c);
  }
}

template <class Scalar>
typename Hrm<Scalar>::JointVector Hrm<Scalar>::arm_joints_from_planar(const Eigen::Ref<const JointVector>& planar) const {
  if (planar.size() != n_) detail::raise("planar: expected ", n_, " planar joint angles, got ", planar.size());
  JointVector q = JointVector::Zero(2 * n_);
  for (int k = 0; k < n_; ++k) {
    using std::isfinite;
    if (!isfinite(planar(k))) detail::raise("planar[", k, "]: expected a finite angle, got ", planar(k));
    q(pitch_joint(k)) = planar(k);
  }
  return q;
}

template <class Scalar>
typename Hrm<Scalar>::JointVector Hrm<Scalar>::planar_from_arm_joints(const Eigen::Ref<const JointVector>& q,
                                                                      Scalar tol) const {
  check_joints(q);
  JointVector planar(n_);
  for (int k = 0; k < n_; ++k) {
    using std::abs;
    if (abs(q(yaw_joint(k))) > tol)
      detail::raise("q[", yaw_joint(k), "]: the z joint of pair ", k, " must be 0 (within ", tol,
                    ") for a planar configuration, got ", q(yaw_joint(k)));
    planar(k) = q(pitch_joint(k));
  }
  return planar;
}

template <class Scalar>
void Hrm<Scalar>::arm_joints_from_planar_batch(const Eigen::Ref<const Rows>& planar, Eigen::Ref<Rows> out) const {
  if (planar.cols() != n_)
    detail::raise("planar: expected shape (N, ", n_, "), got (", planar.rows(), ", ", planar.cols(), ")");
  check_out(out, planar.rows(), 2 * n_, "out");
  for (Eigen::Index c = 0; c < planar.rows(); ++c) {
    for (int k = 0; k < n_; ++k) {
      using std::isfinite;
      if (!isfinite(planar(c, k))) detail::raise("planar[", c, ", ", k, "]: expected a finite angle, got ", planar(c, k));
      out(c, pitch_joint(k)) = planar(c, k);
      out(c, yaw_joint(k)) = Scalar(0);
    }
  }
}

template <class Scalar>
void Hrm<Scalar>::planar_from_arm_joints_batch(const Eigen::Ref<const Rows>& Q, Eigen::Ref<Rows> out, Scalar tol) const {
  check_batch(Q, "Q");
  check_out(out, Q.rows(), n_, "out");
  for (Eigen::Index c = 0; c < Q.rows(); ++c) {
    for (int k = 0; k < n_; ++k) {
      using std::abs;
      if (abs(Q(c, yaw_joint(k))) > tol)
        detail::raise("Q[", c, ", ", yaw_joint(k), "]: the z joint of pair ", k, " must be 0 (within ", tol,
                      ") for a planar configuration, got ", Q(c, yaw_joint(k)));
      out(c, k) = Q(c, pitch_joint(k));
    }
  }
}

}  // namespace hrmplan
