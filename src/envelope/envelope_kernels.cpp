// Double-precision envelope sampling kernels (E1 / trimmed E2 of one corner), with runtime
// dispatch: the same scalar kernel (detail/corner_envelope_kernels.hpp) in a plain loop that GCC
// vectorises for the baseline x86-64 (SSE2, 2 lanes), for AVX2 (4 lanes) and for AVX-512
// (8 lanes), each loop in its own `#pragma GCC target` region. Only raw double arrays and the
// plain CornerConstants struct cross: no Eigen object (the alignment/ABI trap of
// toolchain-notes.md cannot arise).
//
// This file is built with -ffp-contract=off (CMakeLists.txt): no a*b+c is fused, so every ISA
// performs the very same IEEE operations as the scalar CornerEnvelope::e1/e2 compiled with the
// default x86-64 flags, and all paths give the same bits (tests/cpp/test_envelope_isa.cpp).
// Why not Eigen blocks: with SSE2 the fixed 8-double blocks of the header path are split into
// 2-lane packets anyway, and Eigen's packet width is fixed at include time by the global flags,
// so a target region cannot widen them; GCC's vectoriser on the scalar loop can.
//
// Clang (the sanitizer build) ignores `#pragma GCC target`; there only the baseline exists.
#include "hrmplan/envelope/envelope_batch.hpp"

#include "core/detail/isa_dispatch.hpp"

#include <string>

namespace hrmplan {
namespace detail {
namespace {

using K = CornerConstants<double>;

// The loop body shared by every ISA. `k` is copied to a local so the compiler knows stores to
// x/y cannot change it; __restrict lets it vectorise without run-time alias checks.
#define HRMPLAN_ENVELOPE_LOOPS                                                                   \
  void sample_e1_n(const K& kref, const double* __restrict t, long n, double* __restrict x,     \
                   double* __restrict y) {                                                      \
    const K k = kref;                                                                           \
    for (long i = 0; i < n; ++i) e1_kernel<double>(t[i], k, x[i], y[i]);                         \
  }                                                                                             \
  void sample_e2_n(const K& kref, const double* __restrict t, long n, double* __restrict x,     \
                   double* __restrict y) {                                                      \
    const K k = kref;                                                                           \
    for (long i = 0; i < n; ++i) e2_kernel<double>(t[i], k, x[i], y[i]);                         \
  }

namespace isa_base {
HRMPLAN_ENVELOPE_LOOPS
}  // namespace isa_base

#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__))
#define HRMPLAN_HAVE_ENVELOPE_DISPATCH 1
#pragma GCC push_options
#pragma GCC target("avx2")
namespace isa_avx2 {
HRMPLAN_ENVELOPE_LOOPS
}  // namespace isa_avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl,avx2,prefer-vector-width=512")
namespace isa_avx512 {
HRMPLAN_ENVELOPE_LOOPS
}  // namespace isa_avx512
#pragma GCC pop_options
#endif
#undef HRMPLAN_ENVELOPE_LOOPS

struct Kernels {
  const char* name;
  void (*e1)(const K&, const double*, long, double*, double*);
  void (*e2)(const K&, const double*, long, double*, double*);
};

const Kernels kBase{"baseline", &isa_base::sample_e1_n, &isa_base::sample_e2_n};
#ifdef HRMPLAN_HAVE_ENVELOPE_DISPATCH
const Kernels kAvx2{"avx2", &isa_avx2::sample_e1_n, &isa_avx2::sample_e2_n};
const Kernels kAvx512{"avx512", &isa_avx512::sample_e1_n, &isa_avx512::sample_e2_n};
#endif

IsaDispatch<Kernels>& dispatch() {
#ifdef HRMPLAN_HAVE_ENVELOPE_DISPATCH
  static IsaDispatch<Kernels> d({&kBase, &kAvx2, &kAvx512}, "HRMPLAN_ENVELOPE_ISA", false);
#else
  static IsaDispatch<Kernels> d({&kBase}, "HRMPLAN_ENVELOPE_ISA", false);
#endif
  return d;
}

}  // namespace

const char* envelope_isa() { return dispatch().active().name; }

bool set_envelope_isa(const std::string& name) { return dispatch().select(name); }

void envelope_sample_double(const CornerConstants<double>& k, bool inner, const double* t, long n, double* x,
                            double* y) {
  if (n <= 0) return;
  if (inner)
    dispatch().active().e2(k, t, n, x, y);
  else
    dispatch().active().e1(k, t, n, x, y);
}

}  // namespace detail
}  // namespace hrmplan
