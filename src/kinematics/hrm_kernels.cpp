// Double-precision SIMD kernels of the HRM forward kinematics, with runtime dispatch.
//
// hrm_lanes.inc is compiled three times: for the baseline x86-64 (SSE2), for AVX2+FMA and for
// AVX-512, each in its own namespace under `#pragma GCC target`. The lane loops (8
// configurations side by side) vectorise across configurations. Only raw double arrays and
// plain structs cross between these regions and the rest of the library: no Eigen object, so
// the alignment/ABI trap of toolchain-notes.md cannot arise. This file is built with
// -ffp-contract=off (see CMakeLists.txt): the only fused multiply-adds are the explicit
// HRM_MADD of the AVX2/AVX-512 kernels, so within one kernel every lane rounds the same way and
// a batch equals a loop of single calls bit for bit; AVX2 and AVX-512 give the same bits, the
// baseline kernel (no FMA) differs from them in the last bits (about 1e-13 mm).
// Outputs leave the lanes through store8 (hrm_lanes.inc): an in-register 8x8 transpose on
// AVX-512 and 4x4 transposes on AVX2, so every configuration's frames, points, Jacobian rows and
// joint angles are written eight consecutive doubles at a time instead of scalar by scalar.
// Besides FK the kernels compute the tip Jacobians lane-parallel (jac_batch) and the backbone
// inverse (inv_batch, with a branch-free atan2).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>
// The in-register transposes use intrinsics inside the `#pragma GCC target` regions: GCC only.
// Clang ignores that pragma (its "avx2"/"avx512" namespaces are then baseline code, as before),
// so under Clang (the sanitizer build) store8 keeps its portable scalar stores.
#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__))
#define HRMPLAN_KERNEL_INTRINSICS 1
// (-Wmaybe-uninitialized: see the AVX-512 region below; the reports point into this header)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>  // AVX2/AVX-512 intrinsics, used only inside their target regions
#pragma GCC diagnostic pop
#endif

#include "hrmplan/kinematics/hrm_model.hpp"

#include "core/detail/isa_dispatch.hpp"

namespace hrmplan {
namespace detail {
namespace {

constexpr int kLanes = 8;

namespace isa_base {
#include "hrmplan/kinematics/detail/hrm_lanes.inc"
#include "detail/hrm_single.inc"
#include "detail/hrm_entry_points.inc"
void jac_batch(const LaneShape<double>& sh, long count, const double* q, long qs, double* j, long js, bool body) {
  jac_loop(sh, count, q, qs, j, js, body);  // faster than the lane kernel at this vector width
}
}  // namespace isa_base

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define HRMPLAN_HAVE_X86_DISPATCH 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define HRM_MADD(a, b, c) __builtin_fma((a), (b), (c))
#ifdef HRMPLAN_KERNEL_INTRINSICS
#define HRM_AVX2_TRANSPOSE 1  // store8 transposes 4x4 blocks in registers
#endif
namespace isa_avx2 {
#include "hrmplan/kinematics/detail/hrm_lanes.inc"
#include "detail/hrm_single.inc"
#include "detail/hrm_entry_points.inc"
void jac_batch(const LaneShape<double>& sh, long count, const double* q, long qs, double* j, long js, bool body) {
  jac_loop(sh, count, q, qs, j, js, body);  // faster than the lane kernel at this vector width
}
}  // namespace isa_avx2
#undef HRM_AVX2_TRANSPOSE
#undef HRM_MADD
#pragma GCC pop_options

#pragma GCC push_options
// GCC 12's avx512fintrin.h initialises its "undefined" pass-through operand from itself, which
// -Wmaybe-uninitialized reports at every inlined unpack/shuffle (GCC PR 105593, fixed in 12.3/13).
#pragma GCC diagnostic push
#ifdef HRMPLAN_KERNEL_INTRINSICS
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC target("avx512f,avx512dq,avx512vl,avx2,fma,prefer-vector-width=512")
#define HRM_MADD(a, b, c) __builtin_fma((a), (b), (c))
#ifdef HRMPLAN_KERNEL_INTRINSICS
#define HRM_AVX512_TRANSPOSE 1  // store8 transposes the 8 lanes in registers
#endif
namespace isa_avx512 {
#include "hrmplan/kinematics/detail/hrm_lanes.inc"
#include "detail/hrm_single.inc"
#include "detail/hrm_entry_points.inc"
void jac_batch(const LaneShape<double>& sh, long count, const double* q, long qs, double* j, long js, bool body) {
  fk_lanes<double, PolySinCos, kLanes>(sh, count, q, qs, nullptr, 0, nullptr, 0, nullptr, 0, j, js, body);
}
}  // namespace isa_avx512
#undef HRM_AVX512_TRANSPOSE
#undef HRM_MADD
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

using Shape = isa_base::LaneShape<double>;
struct Kernels {
  const char* name;
  void (*fk_batch)(const isa_base::LaneShape<double>&, long, const double*, long, double*, long, double*, long,
                   double*, long);
  void (*fk_one)(const isa_base::LaneShape<double>&, const double*, double*, double*, double*);
  void (*sincos_n)(const double*, double*, double*, long);
  void (*jac_batch)(const isa_base::LaneShape<double>&, long, const double*, long, double*, long, bool);
  void (*inv_batch)(const isa_base::LaneShape<double>&, long, const double*, long, double*, long);
  double (*atan2_one)(double, double);
};

// The three LaneShape types are layout-identical plain structs; the kernels take the baseline
// one (the other namespaces' functions are wrapped below).
#ifdef HRMPLAN_HAVE_X86_DISPATCH
template <class S>
const S& as(const Shape& s) {
  static_assert(sizeof(S) == sizeof(Shape), "LaneShape layouts differ");
  return reinterpret_cast<const S&>(s);
}
void avx2_batch(const Shape& sh, long n, const double* q, long qs, double* p, long ps, double* f, long fs, double* t,
                long ts) {
  isa_avx2::fk_batch(as<isa_avx2::LaneShape<double>>(sh), n, q, qs, p, ps, f, fs, t, ts);
}
void avx2_one(const Shape& sh, const double* q, double* p, double* f, double* t) {
  isa_avx2::fk_one(as<isa_avx2::LaneShape<double>>(sh), q, p, f, t);
}
void avx2_jac(const Shape& sh, long n, const double* q, long qs, double* j, long js, bool body) {
  isa_avx2::jac_batch(as<isa_avx2::LaneShape<double>>(sh), n, q, qs, j, js, body);
}
void avx2_inv(const Shape& sh, long n, const double* p, long ps, double* q, long qs) {
  isa_avx2::inv_batch(as<isa_avx2::LaneShape<double>>(sh), n, p, ps, q, qs);
}
void avx512_batch(const Shape& sh, long n, const double* q, long qs, double* p, long ps, double* f, long fs,
                  double* t, long ts) {
  isa_avx512::fk_batch(as<isa_avx512::LaneShape<double>>(sh), n, q, qs, p, ps, f, fs, t, ts);
}
void avx512_one(const Shape& sh, const double* q, double* p, double* f, double* t) {
  isa_avx512::fk_one(as<isa_avx512::LaneShape<double>>(sh), q, p, f, t);
}
void avx512_jac(const Shape& sh, long n, const double* q, long qs, double* j, long js, bool body) {
  isa_avx512::jac_batch(as<isa_avx512::LaneShape<double>>(sh), n, q, qs, j, js, body);
}
void avx512_inv(const Shape& sh, long n, const double* p, long ps, double* q, long qs) {
  isa_avx512::inv_batch(as<isa_avx512::LaneShape<double>>(sh), n, p, ps, q, qs);
}
#endif

const Kernels kBase{"baseline", &isa_base::fk_batch, &isa_base::fk_one, &isa_base::sincos_n, &isa_base::jac_batch, &isa_base::inv_batch,
                    &isa_base::atan2_one};
#ifdef HRMPLAN_HAVE_X86_DISPATCH
const Kernels kAvx2{"avx2", &avx2_batch, &avx2_one, &isa_avx2::sincos_n, &avx2_jac, &avx2_inv, &isa_avx2::atan2_one};
const Kernels kAvx512{"avx512", &avx512_batch, &avx512_one, &isa_avx512::sincos_n, &avx512_jac, &avx512_inv, &isa_avx512::atan2_one};
#endif

IsaDispatch<Kernels>& dispatch() {
#ifdef HRMPLAN_HAVE_X86_DISPATCH
  static IsaDispatch<Kernels> d({&kBase, &kAvx2, &kAvx512}, "HRMPLAN_KINEMATICS_ISA", true);
#else
  static IsaDispatch<Kernels> d({&kBase}, "HRMPLAN_KINEMATICS_ISA", true);
#endif
  return d;
}

}  // namespace

const char* kinematics_isa() { return dispatch().active().name; }

bool set_kinematics_isa(const std::string& name) { return dispatch().select(name); }

void sincos_poly(const double* x, double* s, double* c, long n) { dispatch().active().sincos_n(x, s, c, n); }

void hrm_fk_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                   const double* q, double* points, double* frames, double* tip) {
  const Shape sh{pairs, link_length, tip_offset, yaw_pitch};
  dispatch().active().fk_one(sh, q, points, frames, tip);
}

void hrm_fk_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                         long count, const double* q, long q_stride, double* points, long p_stride,
                         double* frames, long f_stride, double* tip, long t_stride) {
  const Shape sh{pairs, link_length, tip_offset, yaw_pitch};
  dispatch().active().fk_batch(sh, count, q, q_stride, points, p_stride, frames, f_stride, tip, t_stride);
}

void hrm_inverse_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                              long count, const double* points, long p_stride, double* q, long q_stride) {
  const Shape sh{pairs, link_length, tip_offset, yaw_pitch};
  dispatch().active().inv_batch(sh, count, points, p_stride, q, q_stride);
}

double atan2_poly(double y, double x) { return dispatch().active().atan2_one(y, x); }

void hrm_jacobian_batch_double(int pairs, double link_length, double tip_offset, const unsigned char* yaw_pitch,
                               long count, const double* q, long q_stride, double* jac, long j_stride, bool body) {
  const Shape sh{pairs, link_length, tip_offset, yaw_pitch};
  dispatch().active().jac_batch(sh, count, q, q_stride, jac, j_stride, body);
}

}  // namespace detail
}  // namespace hrmplan
