// The straight-line single-configuration FK of the double kernels (no Jacobian), included by
// src/hrm_kernels.cpp once per instruction set after hrm_lanes.inc (it uses pair_step,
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
