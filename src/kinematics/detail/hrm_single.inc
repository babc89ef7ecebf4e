// The straight-line single-configuration FK of the double kernels (no Jacobian), included by
// src/kinematics/hrm_kernels.cpp once per instruction set after hrm_lanes.inc (it uses pair_step,
// store_pose and advance from there). No include guard on purpose.

/// One configuration: sin/cos of all 2n angles first (vectorised over the angles, 16 at a time),
/// then the chain of pair rotations, writing each output as soon as it is known. The same
/// per-lane operations as fk_chunk (so a batch still equals a loop of single calls bit for bit),
/// but straight-line: the W = 1 chunk with its staged stores and Jacobian hooks measured ~10 ns
/// slower for a single backbone or tip pose.
template <class Scalar, class SinCos>
void fk_single_straight(const LaneShape<Scalar>& sh, const Scalar* q, Scalar* points, Scalar* frames, Scalar* tip) {
  const int n = sh.pairs;
  Scalar R[9][1] = {{1}, {0}, {0}, {0}, {1}, {0}, {0}, {0}, {1}};
  Scalar p[3][1] = {{0}, {0}, {0}};
  constexpr int B = 8;  // pairs per block of sin/cos
  for (int k0 = 0; k0 < n; k0 += B) {
    const int m = n - k0 < B ? n - k0 : B;
    Scalar x[2 * B], s[2 * B], c[2 * B];
    for (int j = 0; j < 2 * B; ++j) x[j] = j < 2 * m ? q[2 * k0 + j] : Scalar(0);
    SinCos::template apply<2 * B>(x, s, c);
    for (int kk = 0; kk < m; ++kk) {
      const int k = k0 + kk;
      pair_step<Scalar, 1>(R, &c[2 * kk], &s[2 * kk], &c[2 * kk + 1], &s[2 * kk + 1], sh.yaw_pitch[k] != 0);
      if (points) {
        points[3 * k] = p[0][0];
        points[3 * k + 1] = p[1][0];
        points[3 * k + 2] = p[2][0];
      }
      if (frames) store_pose<Scalar, 1>(R, p, 0, frames + 16 * k);
      advance<Scalar, 1>(p, R, k + 1 < n ? sh.link_length : sh.tip_offset);
    }
  }
  if (points) {
    points[3 * n] = p[0][0];
    points[3 * n + 1] = p[1][0];
    points[3 * n + 2] = p[2][0];
  }
  if (frames) store_pose<Scalar, 1>(R, p, 0, frames + 16 * n);
  if (tip) store_pose<Scalar, 1>(R, p, 0, tip);
}

/// Tip Jacobian (row-major 6 x 2n at J) from one configuration's n+1 frames (row-major 4x4 each):
/// the operations of Hrm::jacobian_from_frames in the same order (pair 0's constant axis, axes
/// from the frames' columns, p_k x w, and R_E^T ((p_k - p_E) x w) for the body Jacobian), so it
/// gives the single call's bits. The AVX2 and baseline kernels batch Jacobians with it: there the
/// lane-parallel version (fk_chunk) measured slower than this per-configuration loop (4-wide or
/// 2-wide vectors do not pay for the staging and the transposes).
template <class Scalar>
void jac_from_frames(const LaneShape<Scalar>& sh, const Scalar* F, Scalar* J, bool body) {
  const int n = sh.pairs, cols = 2 * n;
  const Scalar* E = F + 16 * n;
  const Scalar pE[3] = {E[3], E[7], E[11]};
  for (int k = 0; k < n; ++k) {
    const Scalar* Fk = F + 16 * k;
    const Scalar pk[3] = {Fk[3], Fk[7], Fk[11]};
    const bool yp = sh.yaw_pitch[k] != 0;
    Scalar w[2][3];
    if (k == 0) {
      w[0][0] = Scalar(0);
      w[0][1] = yp ? Scalar(0) : Scalar(-1);
      w[0][2] = yp ? Scalar(1) : Scalar(0);
    } else {
      const Scalar* Fp = F + 16 * (k - 1);
      for (int i = 0; i < 3; ++i) w[0][i] = yp ? Fp[4 * i + 2] : -Fp[4 * i + 1];
    }
    for (int i = 0; i < 3; ++i) w[1][i] = yp ? -Fk[4 * i + 1] : Fk[4 * i + 2];
    for (int j = 0; j < 2; ++j) {
      const int c = 2 * k + j;
      const Scalar* wj = w[j];
      Scalar a0 = pk[0], a1 = pk[1], a2 = pk[2];
      if (body) {
        a0 = a0 - pE[0];
        a1 = a1 - pE[1];
        a2 = a2 - pE[2];
      }
      const Scalar v0 = a1 * wj[2] - a2 * wj[1], v1 = a2 * wj[0] - a0 * wj[2], v2 = a0 * wj[1] - a1 * wj[0];
      if (body) {
        for (int r = 0; r < 3; ++r) {
          J[r * cols + c] = E[r] * v0 + E[4 + r] * v1 + E[8 + r] * v2;
          J[(r + 3) * cols + c] = E[r] * wj[0] + E[4 + r] * wj[1] + E[8 + r] * wj[2];
        }
      } else {
        J[c] = v0;
        J[cols + c] = v1;
        J[2 * cols + c] = v2;
        J[3 * cols + c] = wj[0];
        J[4 * cols + c] = wj[1];
        J[5 * cols + c] = wj[2];
      }
    }
  }
}

/// Batched Jacobians as a loop of single FK + jac_from_frames (frames staged on the stack up to
/// 32 pairs, on the heap beyond).
inline void jac_loop(const LaneShape<double>& sh, long count, const double* q, long qs, double* J, long js,
                     bool body) {
  double stack[33 * 16];
  std::vector<double> heap;
  double* F = stack;
  if (sh.pairs > 32) {
    heap.resize(std::size_t(sh.pairs + 1) * 16);
    F = heap.data();
  }
  for (long c = 0; c < count; ++c) {
    fk_single_straight<double, PolySinCos>(sh, q + c * qs, nullptr, F, nullptr);
    jac_from_frames<double>(sh, F, J + c * js, body);
  }
}
