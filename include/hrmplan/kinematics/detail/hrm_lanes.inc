// Structure-aware forward kinematics of the HRM, written over "lanes" (L configurations side by
// side, structure of arrays) so that one source serves three uses:
//  - the generic header path (any Scalar, L = 1, std::sin/std::cos),
//  - src/kinematics/hrm_kernels.cpp, which includes this file once per instruction set (baseline, AVX2,
//    AVX-512) under `#pragma GCC target` so the lane loops vectorise across configurations,
//  - the single-configuration double path (L = 1) of the same kernels.
// Every lane performs the same IEEE operations in the same order whatever L is, and the kernels'
// translation unit is built with -ffp-contract=off, so a batch equals a loop of single calls
// bit for bit on every instruction set.
//
// No include guard on purpose; it is included inside a namespace. It uses no Eigen type, so no
// Eigen object crosses between code built with different flags.

#ifndef HRM_LANES_INLINE
#define HRM_LANES_INLINE inline __attribute__((always_inline))
#endif
// a * b + c: the includer defines HRM_MADD as a fused multiply-add where the instruction set
// has one (AVX2, AVX-512); by default it is the unfused expression (baseline and the header
// path). The kernels are built with -ffp-contract=off, so these are the only fused operations
// and every lane, vector or scalar, rounds identically within one instruction set.
#ifndef HRM_MADD
#define HRM_MADD(a, b, c) ((a) * (b) + (c))
#define HRM_MADD_DEFAULTED
#endif

/// The numbers the kernels need (plain data: safe across instruction-set boundaries).
template <class Scalar>
struct LaneShape {
  int pairs;                       ///< number of universal joints n (2n joint angles)
  Scalar link_length;              ///< d_l
  Scalar tip_offset;               ///< last pair centre to tip, along the last link
  const unsigned char* yaw_pitch;  ///< per pair: 1 for (z, -y), 0 for (-y, z)
};

/// sin and cos by the standard library (any Scalar).
struct StdSinCos {
  template <int L, class Scalar>
  static HRM_LANES_INLINE void apply(const Scalar* __restrict x, Scalar* __restrict s, Scalar* __restrict c) {
    using std::cos;
    using std::sin;
    for (int l = 0; l < L; ++l) {
      s[l] = sin(x[l]);
      c[l] = cos(x[l]);
    }
  }
};

/// Branch-free double sin/cos for vector lanes: Cody-Waite reduction by pi/2 (three-part
/// constant, exact products for |x| < 2^20 pi/2), fdlibm's minimax kernels on [-pi/4, pi/4],
/// quadrant fix-up by bit operations. |x| > 1e5 (never a joint angle in practice) falls back to
/// std::sin/std::cos. Measured max error against std::sin/std::cos: see tests ([kinematics][sincos]).
struct PolySinCos {
  template <int L>
  static HRM_LANES_INLINE void apply(const double* __restrict x, double* __restrict s, double* __restrict c) {
    constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
    constexpr double kTwoOverPi = 6.36619772367581382433e-01;
    constexpr double kPio2_1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
    constexpr double kPio2_1t = 6.07710050650619224932e-11;  // pi/2 - kPio2_1
    constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                     S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                     S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
    constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                     C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                     C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    for (int l = 0; l < L; ++l) {
      const double xv = x[l];
      const double t = xv * kTwoOverPi + kMagic;
      const double j = t - kMagic;
      unsigned long long q;
      __builtin_memcpy(&q, &t, 8);  // low bits of t's mantissa = j mod 4 (two's complement)
      // Two-part Cody-Waite: j * kPio2_1 is exact for |j| < 2^20, the tail's rounding error is
      // below |j| 1e-26, far under an ulp of the result for |x| <= 1e5.
      const double r = HRM_MADD(-j, kPio2_1t, HRM_MADD(-j, kPio2_1, xv));
      const double z = r * r;
      const double ps = HRM_MADD(HRM_MADD(HRM_MADD(HRM_MADD(HRM_MADD(S6, z, S5), z, S4), z, S3), z, S2), z, S1);
      const double pc = HRM_MADD(HRM_MADD(HRM_MADD(HRM_MADD(HRM_MADD(C6, z, C5), z, C4), z, C3), z, C2), z, C1);
      const double sp = HRM_MADD(r * z, ps, r);
      const double cp = 1.0 - HRM_MADD(-(z * z), pc, 0.5 * z);
      unsigned long long sb, cb;
      __builtin_memcpy(&sb, &sp, 8);
      __builtin_memcpy(&cb, &cp, 8);
      const unsigned long long swap = 0ULL - (q & 1ULL);  // odd quadrant: sin <-> cos
      unsigned long long so = (sb & ~swap) | (cb & swap);
      unsigned long long co = (cb & ~swap) | (sb & swap);
      so ^= (q & 2ULL) << 62;          // quadrants 2, 3: sin < 0
      co ^= ((q + 1ULL) & 2ULL) << 62;  // quadrants 1, 2: cos < 0
      __builtin_memcpy(&s[l], &so, 8);
      __builtin_memcpy(&c[l], &co, 8);
    }
    // |x| > 1e5, inf or NaN, tested on the bits so that the test vectorises: the bits of |x|
    // compare as integers in the same order as the values.
    constexpr unsigned long long kLimitBits = 0x40F86A0000000000ULL;  // 1e5
    unsigned long long big = 0;
    for (int l = 0; l < L; ++l) {
      unsigned long long b;
      __builtin_memcpy(&b, &x[l], 8);
      big |= (unsigned long long)((b & 0x7fffffffffffffffULL) > kLimitBits);
    }
    if (big) {
      for (int l = 0; l < L; ++l) {
        if (!(__builtin_fabs(x[l]) <= 1e5)) {
          s[l] = std::sin(x[l]);
          c[l] = std::cos(x[l]);
        }
      }
    }
  }
};

/// R <- R A(a, b), with A = Rz(a) R_-y(b) (yaw_pitch) or R_-y(a) Rz(b), R row-major 3x3 per lane.
/// R_-y(b) is the rotation about -y by b: it turns +x towards +z.
template <class Scalar, int L>
HRM_LANES_INLINE void pair_step(Scalar (&R)[9][L], const Scalar* ca, const Scalar* sa, const Scalar* cb,
                                const Scalar* sb, bool yaw_pitch) {
  if (yaw_pitch) {
    for (int i = 0; i < 3; ++i)
      for (int l = 0; l < L; ++l) {
        const Scalar r0 = R[3 * i][l], r1 = R[3 * i + 1][l], r2 = R[3 * i + 2][l];
        const Scalar u0 = HRM_MADD(r0, ca[l], r1 * sa[l]);   // R Rz(a), column 0
        const Scalar u1 = HRM_MADD(r1, ca[l], -(r0 * sa[l]));  // column 1
        R[3 * i][l] = HRM_MADD(u0, cb[l], r2 * sb[l]);       // then R_-y(b)
        R[3 * i + 1][l] = u1;
        R[3 * i + 2][l] = HRM_MADD(r2, cb[l], -(u0 * sb[l]));
      }
  } else {
    for (int i = 0; i < 3; ++i)
      for (int l = 0; l < L; ++l) {
        const Scalar r0 = R[3 * i][l], r1 = R[3 * i + 1][l], r2 = R[3 * i + 2][l];
        const Scalar u0 = HRM_MADD(r0, ca[l], r2 * sa[l]);     // R R_-y(a), column 0
        const Scalar u2 = HRM_MADD(r2, ca[l], -(r0 * sa[l]));  // column 2
        R[3 * i][l] = HRM_MADD(u0, cb[l], r1 * sb[l]);         // then Rz(b)
        R[3 * i + 1][l] = HRM_MADD(r1, cb[l], -(u0 * sb[l]));
        R[3 * i + 2][l] = u2;
      }
  }
}

#ifdef HRM_AVX512_TRANSPOSE
/// In-register 8x8 transpose: r[i] holds element i of 8 lanes; writes lane l's 8 elements to
/// base + l * stride (8 unpacks, 8 two-source permutes, 8 128-bit shuffles, 8 vector stores).
HRM_LANES_INLINE void transpose8_store(__m512d r0, __m512d r1, __m512d r2, __m512d r3, __m512d r4, __m512d r5,
                                       __m512d r6, __m512d r7, double* base, long stride) {
  const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  const __m512d t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  // u0: lanes 0 and 4 of rows 0-3; u1: lanes 2, 6; u2: lanes 1, 5; u3: lanes 3, 7 (u4-u7: rows 4-7)
  const __m512d u0 = _mm512_permutex2var_pd(t0, lo, t2), u1 = _mm512_permutex2var_pd(t0, hi, t2);
  const __m512d u2 = _mm512_permutex2var_pd(t1, lo, t3), u3 = _mm512_permutex2var_pd(t1, hi, t3);
  const __m512d u4 = _mm512_permutex2var_pd(t4, lo, t6), u5 = _mm512_permutex2var_pd(t4, hi, t6);
  const __m512d u6 = _mm512_permutex2var_pd(t5, lo, t7), u7 = _mm512_permutex2var_pd(t5, hi, t7);
  _mm512_storeu_pd(base + 0 * stride, _mm512_shuffle_f64x2(u0, u4, 0x44));
  _mm512_storeu_pd(base + 4 * stride, _mm512_shuffle_f64x2(u0, u4, 0xEE));
  _mm512_storeu_pd(base + 2 * stride, _mm512_shuffle_f64x2(u1, u5, 0x44));
  _mm512_storeu_pd(base + 6 * stride, _mm512_shuffle_f64x2(u1, u5, 0xEE));
  _mm512_storeu_pd(base + 1 * stride, _mm512_shuffle_f64x2(u2, u6, 0x44));
  _mm512_storeu_pd(base + 5 * stride, _mm512_shuffle_f64x2(u2, u6, 0xEE));
  _mm512_storeu_pd(base + 3 * stride, _mm512_shuffle_f64x2(u3, u7, 0x44));
  _mm512_storeu_pd(base + 7 * stride, _mm512_shuffle_f64x2(u3, u7, 0xEE));
}
#endif

#ifdef HRM_AVX2_TRANSPOSE
/// 4x4 transpose: r[i] holds element i of 4 lanes; writes lane l's 4 elements to base + l * stride.
HRM_LANES_INLINE void transpose4_store(__m256d r0, __m256d r1, __m256d r2, __m256d r3, double* base, long stride) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  _mm256_storeu_pd(base + 0 * stride, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_storeu_pd(base + 1 * stride, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_storeu_pd(base + 2 * stride, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_storeu_pd(base + 3 * stride, _mm256_permute2f128_pd(t1, t3, 0x31));
}
#endif

/// Writes v[i][l] (i < 8, v[i] a row of W lanes) to base + l * stride + i for every lane l: the
/// lanes-to-configurations transpose of the outputs. AVX-512 and AVX2 kernels with W = 8 do it
/// in registers (transpose8_store, four transpose4_store); otherwise scalar stores. Stores do not round: same bits.
template <class Scalar, int W>
HRM_LANES_INLINE void store8(const Scalar* v0, const Scalar* v1, const Scalar* v2, const Scalar* v3,
                             const Scalar* v4, const Scalar* v5, const Scalar* v6, const Scalar* v7, Scalar* base,
                             long stride) {
#ifdef HRM_AVX512_TRANSPOSE
  if constexpr (W == 8 && std::is_same<Scalar, double>::value) {
    transpose8_store(_mm512_loadu_pd(v0), _mm512_loadu_pd(v1), _mm512_loadu_pd(v2), _mm512_loadu_pd(v3),
                     _mm512_loadu_pd(v4), _mm512_loadu_pd(v5), _mm512_loadu_pd(v6), _mm512_loadu_pd(v7), base,
                     stride);
    return;
  }
#endif
#ifdef HRM_AVX2_TRANSPOSE
  if constexpr (W == 8 && std::is_same<Scalar, double>::value) {  // four 4x4 blocks
    for (int h = 0; h < 8; h += 4) {
      transpose4_store(_mm256_loadu_pd(v0 + h), _mm256_loadu_pd(v1 + h), _mm256_loadu_pd(v2 + h),
                       _mm256_loadu_pd(v3 + h), base + h * stride, stride);
      transpose4_store(_mm256_loadu_pd(v4 + h), _mm256_loadu_pd(v5 + h), _mm256_loadu_pd(v6 + h),
                       _mm256_loadu_pd(v7 + h), base + h * stride + 4, stride);
    }
    return;
  }
#endif
  const Scalar* v[8] = {v0, v1, v2, v3, v4, v5, v6, v7};
  for (int l = 0; l < W; ++l)
    for (int i = 0; i < 8; ++i) base[l * stride + i] = v[i][l];
}

/// Lane rows of constants for the last row of a pose.
template <class Scalar, int W>
struct LaneConst {
  Scalar zero[W], one[W];
  LaneConst() {
    for (int l = 0; l < W; ++l) {
      zero[l] = Scalar(0);
      one[l] = Scalar(1);
    }
  }
};

/// All W lanes' poses [R, p; 0 0 0 1] row-major, lane l at out + l * stride (16 values each).
template <class Scalar, int W>
HRM_LANES_INLINE void store_poses(const Scalar (&R)[9][W], const Scalar (&p)[3][W], const LaneConst<Scalar, W>& k,
                                  Scalar* out, long stride) {
  store8<Scalar, W>(R[0], R[1], R[2], p[0], R[3], R[4], R[5], p[1], out, stride);
  store8<Scalar, W>(R[6], R[7], R[8], p[2], k.zero, k.zero, k.zero, k.one, out + 8, stride);
}

/// Writes lane l's pose [R, p; 0 0 0 1] row-major into out[0..16).
template <class Scalar, int L>
HRM_LANES_INLINE void store_pose(const Scalar (&R)[9][L], const Scalar (&p)[3][L], int l, Scalar* out) {
  for (int i = 0; i < 3; ++i) {
    out[4 * i] = R[3 * i][l];
    out[4 * i + 1] = R[3 * i + 1][l];
    out[4 * i + 2] = R[3 * i + 2][l];
    out[4 * i + 3] = p[i][l];
  }
  out[12] = Scalar(0);
  out[13] = Scalar(0);
  out[14] = Scalar(0);
  out[15] = Scalar(1);
}

/// p <- p + len * (first column of R): the next backbone point along the current link.
template <class Scalar, int L>
HRM_LANES_INLINE void advance(Scalar (&p)[3][L], const Scalar (&R)[9][L], Scalar len) {
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < L; ++l) p[i][l] = HRM_MADD(len, R[3 * i][l], p[i][l]);
}

/// Scratch of the Jacobian staging for W lanes: the 2n joint axes w_j and the n pair centres
/// p_k (base frame, 3 lane rows each); on the stack up to 16 pairs, on the heap beyond.
template <class Scalar, int W>
class JacScratch {
public:
  explicit JacScratch(int pairs) {
    const std::size_t need = std::size_t(pairs) * 9;
    if (need > kStack) heap_.resize(need * W);
    axes = need > kStack ? reinterpret_cast<Scalar(*)[W]>(heap_.data()) : stack_;
    centres = axes + 6 * pairs;
  }
  Scalar (*axes)[W];     ///< row 3 j + i: component i of joint j's unit axis
  Scalar (*centres)[W];  ///< row 3 k + i: component i of pair k's centre

private:
  static constexpr std::size_t kStack = 16 * 9;
  Scalar stack_[kStack][W];
  std::vector<Scalar> heap_;
};

/// The Jacobian outputs of one chunk (null jac = none).
template <class Scalar>
struct JacOut {
  Scalar* jac;  ///< row-major 6 x 2n per configuration, configuration l at jac + l * stride
  long stride;
  bool body;  ///< J_b = Ad_{T_B_E^-1} J_s instead of J_s
};

/// One chunk of W configurations (structure of arrays; W = 1 is the single-configuration path,
/// which runs the very same per-lane operations). q: configuration l at q + l * q_stride holds
/// the 2n angles. Outputs (each may be null), configuration l at out + l * stride: points
/// (n+1) x 3, frames (n+1) x 16 (row-major 4x4 each), tip 16, Jacobian 6 x 2n (row-major).
/// Pairs are processed in blocks of 8: the block's angles are transposed into lanes, their
/// sin/cos computed in one long vector loop; outputs leave the lanes through store8 (an
/// in-register transpose on AVX-512), eight consecutive values of each configuration at a time.
template <class Scalar, class SinCos, int W>
HRM_LANES_INLINE void fk_chunk(const LaneShape<Scalar>& sh, const Scalar* q, long q_stride, Scalar* points,
                               long p_stride, Scalar* frames, long f_stride, Scalar* tip, long t_stride,
                               const JacOut<Scalar>& J, JacScratch<Scalar, W>* js) {
  const int n = sh.pairs;
  constexpr int B = 8;  // pairs per block
  const LaneConst<Scalar, W> kc;
  Scalar R[9][W], p[3][W];
  for (int e = 0; e < 9; ++e)
    for (int l = 0; l < W; ++l) R[e][l] = (e % 4 == 0) ? Scalar(1) : Scalar(0);
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) p[i][l] = Scalar(0);
  for (int k0 = 0; k0 < n; k0 += B) {
    const int mb = n - k0 < B ? n - k0 : B;
    Scalar x[2 * B][W], s[2 * B][W], c[2 * B][W];
    // Lane-innermost (strided) loads build each vector in registers; writing the lanes one
    // scalar at a time and reloading them as a vector would stall store forwarding.
    const Scalar* base = q + 2 * k0;
    for (int j = 0; j < 2 * B; ++j) {
      if (j < 2 * mb) {
        for (int l = 0; l < W; ++l) x[j][l] = base[l * q_stride + j];
      } else {
        for (int l = 0; l < W; ++l) x[j][l] = Scalar(0);
      }
    }
    SinCos::template apply<2 * B * W>(&x[0][0], &s[0][0], &c[0][0]);
    Scalar pst[3 * B][W];
    for (int kk = 0; kk < mb; ++kk) {
      const int k = k0 + kk;
      const bool yp = sh.yaw_pitch[k] != 0;
      if (J.jac) {  // first axis of pair k: in link k-1's frame (R before the pair)
        Scalar(*w)[W] = js->axes + 6 * k;
        // pair 0: the constant axis itself, (0, 0, 1) or (0, -1, 0) with +0 (negating the
        // identity would give -0 and differ in sign bits from Hrm's single-call Jacobian)
        const Scalar z0[3] = {Scalar(0), Scalar(0), Scalar(1)}, my0[3] = {Scalar(0), Scalar(-1), Scalar(0)};
        for (int i = 0; i < 3; ++i)
          for (int l = 0; l < W; ++l)
            w[i][l] = k == 0 ? (yp ? z0[i] : my0[i]) : (yp ? R[3 * i + 2][l] : -R[3 * i + 1][l]);
      }
      pair_step<Scalar, W>(R, c[2 * kk], s[2 * kk], c[2 * kk + 1], s[2 * kk + 1], yp);
      if (J.jac) {  // second axis: in link k's frame; the centre p_k
        Scalar(*w)[W] = js->axes + 6 * k + 3;
        Scalar(*pc)[W] = js->centres + 3 * k;
        for (int i = 0; i < 3; ++i)
          for (int l = 0; l < W; ++l) {
            w[i][l] = yp ? -R[3 * i + 1][l] : R[3 * i + 2][l];
            pc[i][l] = p[i][l];
          }
      }
      if (points)
        for (int i = 0; i < 3; ++i)
          for (int l = 0; l < W; ++l) pst[3 * kk + i][l] = p[i][l];
      if (frames) store_poses<Scalar, W>(R, p, kc, frames + 16 * k, f_stride);
      advance<Scalar, W>(p, R, k + 1 < n ? sh.link_length : sh.tip_offset);
    }
    if (points) {
      Scalar* o = points + 3 * k0;
      if (mb == B) {
        for (int g = 0; g < 3; ++g)
          store8<Scalar, W>(pst[8 * g], pst[8 * g + 1], pst[8 * g + 2], pst[8 * g + 3], pst[8 * g + 4],
                            pst[8 * g + 5], pst[8 * g + 6], pst[8 * g + 7], o + 8 * g, p_stride);
      } else {
        for (int l = 0; l < W; ++l)
          for (int j = 0; j < 3 * mb; ++j) o[l * p_stride + j] = pst[j][l];
      }
    }
  }
  for (int l = 0; l < W; ++l) {
    if (points) {
      Scalar* o = points + l * p_stride + 3 * n;
      o[0] = p[0][l];
      o[1] = p[1][l];
      o[2] = p[2][l];
    }
  }
  if (frames) store_poses<Scalar, W>(R, p, kc, frames + 16 * n, f_stride);
  if (tip) store_poses<Scalar, W>(R, p, kc, tip, t_stride);
  if (!J.jac) return;
  // Columns j = 2k, 2k+1: space [p_k x w_j; w_j] (v = -w x p_k); body
  // [R_E^T ((p_k - p_E) x w_j); R_E^T w_j] (Ad_{T_B_E^-1}), eight columns at a time.
  const int cols = 2 * n;
  for (int j0 = 0; j0 < cols; j0 += 8) {
    const int mc = cols - j0 < 8 ? cols - j0 : 8;
    Scalar v[6][8][W];
    for (int jj = 0; jj < mc; ++jj) {
      const int j = j0 + jj;
      const Scalar(*w)[W] = js->axes + 3 * j;
      const Scalar(*pk)[W] = js->centres + 3 * (j / 2);
      for (int l = 0; l < W; ++l) {
        Scalar a0 = pk[0][l], a1 = pk[1][l], a2 = pk[2][l];
        if (J.body) {
          a0 = a0 - p[0][l];
          a1 = a1 - p[1][l];
          a2 = a2 - p[2][l];
        }
        const Scalar w0 = w[0][l], w1 = w[1][l], w2 = w[2][l];
        const Scalar c0 = a1 * w2 - a2 * w1, c1 = a2 * w0 - a0 * w2, c2 = a0 * w1 - a1 * w0;
        if (J.body) {
          for (int r = 0; r < 3; ++r) {
            v[r][jj][l] = R[r][l] * c0 + R[3 + r][l] * c1 + R[6 + r][l] * c2;
            v[r + 3][jj][l] = R[r][l] * w0 + R[3 + r][l] * w1 + R[6 + r][l] * w2;
          }
        } else {
          v[0][jj][l] = c0;
          v[1][jj][l] = c1;
          v[2][jj][l] = c2;
          v[3][jj][l] = w0;
          v[4][jj][l] = w1;
          v[5][jj][l] = w2;
        }
      }
    }
    for (int r = 0; r < 6; ++r) {
      Scalar* o = J.jac + r * cols + j0;
      if (mc == 8) {
        store8<Scalar, W>(v[r][0], v[r][1], v[r][2], v[r][3], v[r][4], v[r][5], v[r][6], v[r][7], o, J.stride);
      } else {
        for (int l = 0; l < W; ++l)
          for (int jj = 0; jj < mc; ++jj) o[l * J.stride + jj] = v[r][jj][l];
      }
    }
  }
}

/// One configuration (the W = 1 chunk: the same per-lane operations as the batch).
template <class Scalar, class SinCos>
void fk_single(const LaneShape<Scalar>& sh, const Scalar* q, Scalar* points, Scalar* frames, Scalar* tip,
               Scalar* jac = nullptr, bool body = false) {
  if (jac) {
    JacScratch<Scalar, 1> js(sh.pairs);
    fk_chunk<Scalar, SinCos, 1>(sh, q, 0, points, 0, frames, 0, tip, 0, JacOut<Scalar>{jac, 0, body}, &js);
  } else {
    fk_chunk<Scalar, SinCos, 1>(sh, q, 0, points, 0, frames, 0, tip, 0, JacOut<Scalar>{nullptr, 0, false},
                                nullptr);
  }
}

/// Forward kinematics (and optionally Jacobians) of `count` configurations, W at a time;
/// configuration c at q + c * q_stride, outputs at out + c * stride (each may be null). A last
/// partial chunk of fewer than W configurations goes through the W = 1 chunk: same bits.
template <class Scalar, class SinCos, int W>
void fk_lanes(const LaneShape<Scalar>& sh, long count, const Scalar* q, long q_stride, Scalar* points,
              long p_stride, Scalar* frames, long f_stride, Scalar* tip, long t_stride, Scalar* jac = nullptr,
              long j_stride = 0, bool body = false) {
  auto at = [](Scalar* o, long c, long stride) { return o ? o + c * stride : nullptr; };
  long c0 = 0;
  if (jac) {
    JacScratch<Scalar, W> js(sh.pairs);
    JacScratch<Scalar, 1> js1(sh.pairs);
    for (; c0 + W <= count; c0 += W)
      fk_chunk<Scalar, SinCos, W>(sh, q + c0 * q_stride, q_stride, at(points, c0, p_stride), p_stride,
                                  at(frames, c0, f_stride), f_stride, at(tip, c0, t_stride), t_stride,
                                  JacOut<Scalar>{jac + c0 * j_stride, j_stride, body}, &js);
    for (; c0 < count; ++c0)
      fk_chunk<Scalar, SinCos, 1>(sh, q + c0 * q_stride, q_stride, at(points, c0, p_stride), p_stride,
                                  at(frames, c0, f_stride), f_stride, at(tip, c0, t_stride), t_stride,
                                  JacOut<Scalar>{jac + c0 * j_stride, j_stride, body}, &js1);
    return;
  }
  const JacOut<Scalar> none{nullptr, 0, false};
  for (; c0 + W <= count; c0 += W)
    fk_chunk<Scalar, SinCos, W>(sh, q + c0 * q_stride, q_stride, at(points, c0, p_stride), p_stride,
                                at(frames, c0, f_stride), f_stride, at(tip, c0, t_stride), t_stride, none, nullptr);
  for (; c0 < count; ++c0)
    fk_chunk<Scalar, SinCos, 1>(sh, q + c0 * q_stride, q_stride, at(points, c0, p_stride), p_stride,
                                at(frames, c0, f_stride), f_stride, at(tip, c0, t_stride), t_stride, none, nullptr);
}

/// atan2(y, x) without branches (so that loops over lanes vectorise): the octant is reduced with
/// |y|, |x|, min/max and (a - 1)/(a + 1) above 0.66, then Cephes' rational minimax atan on
/// [-0.2, 0.66] and the quadrant restored with the low parts of pi/4, pi/2 and pi; signs follow
/// std::atan2 (signed zeros, x = -0 gives +-pi). Max error against std::atan2: a few ulp (tested
/// in [kinematics][atan2]). Inputs must not be NaN or infinite (the backbone inverse checks).
template <class Scalar>
HRM_LANES_INLINE Scalar lane_atan2(Scalar y, Scalar x) {
  constexpr double P0 = -8.750608600031904122785e-1, P1 = -1.615753718733365076637e1,
                   P2 = -7.500855792314704667340e1, P3 = -1.228866684490136173410e2,
                   P4 = -6.485021904942025371773e1;
  constexpr double Q0 = 2.485846490142306297962e1, Q1 = 1.650270098316988542046e2,
                   Q2 = 4.328810604912902668951e2, Q3 = 4.853903996359136964868e2,
                   Q4 = 1.945506571482613964425e2;
  constexpr double kPio4 = 7.85398163397448278999e-01, kPio2 = 1.57079632679489655800e+00,
                   kPi = 3.14159265358979311600e+00, kMoreBits = 6.123233995736765886130e-17;
  const Scalar ax = __builtin_fabs(x), ay = __builtin_fabs(y);
  const bool swap = ay > ax;
  const Scalar mn = swap ? ax : ay, mx = swap ? ay : ax;
  const Scalar ratio = mn / mx;  // 0/0 when both are 0: replaced below
  const Scalar a = mx > Scalar(0) ? ratio : Scalar(0);
  const bool big = a > Scalar(0.66);
  const Scalar tb = (a - Scalar(1)) / (a + Scalar(1));
  const Scalar t = big ? tb : a;
  const Scalar z = t * t;
  const Scalar pn = (((Scalar(P0) * z + Scalar(P1)) * z + Scalar(P2)) * z + Scalar(P3)) * z + Scalar(P4);
  const Scalar pd = ((((z + Scalar(Q0)) * z + Scalar(Q1)) * z + Scalar(Q2)) * z + Scalar(Q3)) * z + Scalar(Q4);
  const Scalar poly = (t * z) * (pn / pd) + t;  // atan(t)
  Scalar r = big ? Scalar(kPio4) + (poly + Scalar(0.5 * kMoreBits)) : poly;
  r = swap ? (Scalar(kPio2) - r) + Scalar(kMoreBits) : r;
  unsigned long long xb;
  const double xd = double(x);
  __builtin_memcpy(&xb, &xd, 8);
  r = (xb >> 63) ? (Scalar(kPi) - r) + Scalar(2 * kMoreBits) : r;
  return __builtin_copysign(r, y);
}

/// Joint angles of W backbones at once (validated input: finite, link lengths as the model's);
/// configuration l's n+1 points at P + l * p_stride (x, y, z each), its 2n angles to
/// q + l * q_stride. Same closed form and branch as Hrm::joints_from_backbone (see there):
/// u = R_{k-1}^T (P_{k+1} - P_k)/|.|, first angle atan2(u_b, u_a), second atan2(u_s, hypot);
/// the rotation is propagated with the sines and cosines taken from u (no trigonometry).
template <class Scalar, int W>
HRM_LANES_INLINE void inverse_chunk(const LaneShape<Scalar>& sh, const Scalar* P, long p_stride, Scalar* q,
                                    long q_stride) {
  const int n = sh.pairs;
  Scalar R[9][W];
  for (int e = 0; e < 9; ++e)
    for (int l = 0; l < W; ++l) R[e][l] = (e % 4 == 0) ? Scalar(1) : Scalar(0);
  Scalar qst[8][W];  // four pairs' angles, then stored together
  for (int k = 0; k < n; ++k) {
    const bool yp = sh.yaw_pitch[k] != 0;
    Scalar ca[W], sa[W], cb[W], sb[W];
    const int slot = 2 * (k % 4);
    for (int l = 0; l < W; ++l) {
      const Scalar* pk = P + l * p_stride + 3 * k;
      const Scalar d0 = pk[3] - pk[0], d1 = pk[4] - pk[1], d2 = pk[5] - pk[2];
      const Scalar len = __builtin_sqrt(d0 * d0 + d1 * d1 + d2 * d2);
      const Scalar u0 = (R[0][l] * d0 + R[3][l] * d1 + R[6][l] * d2) / len;
      const Scalar u1 = (R[1][l] * d0 + R[4][l] * d1 + R[7][l] * d2) / len;
      const Scalar u2 = (R[2][l] * d0 + R[5][l] * d1 + R[8][l] * d2) / len;
      const Scalar ua = u0, ub = yp ? u1 : u2, us = yp ? u2 : u1;
      const Scalar hyp = __builtin_sqrt(ua * ua + ub * ub);
      const Scalar nrm = __builtin_sqrt(hyp * hyp + us * us);  // 1 up to rounding
      const bool pos = hyp > Scalar(0);
      // At exactly +-90 degrees on the second axis the first angle is free: 0, consistent with
      // the frame propagated below (ca = 1, sa = 0).
      qst[slot][l] = pos ? lane_atan2<Scalar>(ub, ua) : Scalar(0);
      qst[slot + 1][l] = lane_atan2<Scalar>(us, hyp);
      const Scalar ih = ua / hyp, jh = ub / hyp;
      ca[l] = pos ? ih : Scalar(1);
      sa[l] = pos ? jh : Scalar(0);
      cb[l] = hyp / nrm;
      sb[l] = us / nrm;
    }
    pair_step<Scalar, W>(R, ca, sa, cb, sb, yp);
    if (k % 4 == 3) {
      store8<Scalar, W>(qst[0], qst[1], qst[2], qst[3], qst[4], qst[5], qst[6], qst[7], q + 2 * (k - 3), q_stride);
    } else if (k == n - 1) {
      for (int l = 0; l < W; ++l)
        for (int j = 0; j <= slot + 1; ++j) q[l * q_stride + 2 * (k - k % 4) + j] = qst[j][l];
    }
  }
}

/// Backbone inverse of `count` validated configurations, W at a time (the tail through W = 1).
template <class Scalar, int W>
void inverse_lanes(const LaneShape<Scalar>& sh, long count, const Scalar* P, long p_stride, Scalar* q,
                   long q_stride) {
  long c0 = 0;
  for (; c0 + W <= count; c0 += W) inverse_chunk<Scalar, W>(sh, P + c0 * p_stride, p_stride, q + c0 * q_stride, q_stride);
  for (; c0 < count; ++c0) inverse_chunk<Scalar, 1>(sh, P + c0 * p_stride, p_stride, q + c0 * q_stride, q_stride);
}

#ifdef HRM_MADD_DEFAULTED
#undef HRM_MADD
#undef HRM_MADD_DEFAULTED
#endif
