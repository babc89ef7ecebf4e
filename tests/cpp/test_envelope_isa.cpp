// The compiled, run-time dispatched double envelope samplers (src/envelope/envelope_kernels.cpp): every
// ISA path the CPU has (baseline SSE2, AVX2, AVX-512; forced one after the other) must equal the
// scalar CornerEnvelope::e1/e2 sample by sample, in the plain, trimmed and fully-trimmed E2
// regimes, at alpha = 0, tiny and small angles, and for every tail length (n mod 8).
#include <catch2/catch.hpp>

#include "hrmplan/envelope/envelope_batch.hpp"
#include "support/random.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace hrmplan;

namespace {

// With FMA in the test's own flags (-march=native) the scalar e1/e2 here may contract a*b+c
// while the kernels (built with -ffp-contract=off) do not: then a few ulp of the size L + d_w.
#ifdef __FMA__
constexpr double kRelTol = 1e-13;
#else
constexpr double kRelTol = 0.0;  // the same IEEE operations: bit for bit
#endif

struct Case {
  double alpha, L, d;
};

std::vector<Case> cases() {
  const double pi = 3.14159265358979323846;
  std::vector<Case> c = {
      {0.0, 128.5, 25.0},       {1e-12, 128.5, 25.0}, {1e-8, 128.5, 25.0},  {1e-4, 128.5, 25.0},
      {0.01, 128.5, 25.0},      {0.3, 128.5, 0.0},    {1.3, 128.5, 25.0},   {pi / 2, 128.5, 25.0},
      {pi / 2, 128.5, 0.0},     {1.0, 10.0, 100.0},   {pi / 2, 10.0, 100.0}, {0.05, 1.0, 500.0},
      {pi / 2, 128.5, 64.0},    {0.8, 128.5, 200.0},
  };
  auto rng = test::make_rng(303);
  for (int i = 0; i < 20; ++i)
    c.push_back({test::uniform(rng, 0.0, pi / 2), test::uniform(rng, 1.0, 300.0), test::uniform(rng, 0.0, 300.0)});
  return c;
}

}  // namespace

TEST_CASE("envelope ISA kernels equal the scalar e1 and e2 on every path", "[envelope][isa]") {
  const std::string saved = detail::envelope_isa();
  auto rng = test::make_rng(304);
  int paths = 0;
  bool saw_trimmed = false, saw_full_trim = false, saw_untrimmed = false;
  for (const char* isa : {"baseline", "avx2", "avx512"}) {
    if (!detail::set_envelope_isa(isa)) continue;  // CPU or compiler (clang) lacks it
    REQUIRE(std::string(detail::envelope_isa()) == isa);
    ++paths;
    for (const Case& cs : cases()) {
      const CornerEnvelope<double> corner(cs.alpha, cs.L, cs.d);
      const auto& k = corner.constants();
      saw_full_trim |= k.curve == 0.0;
      saw_trimmed |= k.curve == 1.0 && k.theta_trim > 0.0;
      saw_untrimmed |= k.theta_trim == 0.0;
      const double tol = kRelTol * (cs.L + cs.d);
      // Every tail length, plus a long run; t includes the ends 0 and 1 exactly.
      for (int n : {1, 2, 3, 5, 7, 8, 9, 15, 16, 17, 31, 33, 203}) {
        const size_t m = static_cast<size_t>(n);
        std::vector<double> t(m), x(m + 1, -7.0), y(m + 1, -7.0);
        for (int i = 0; i < n; ++i) t[size_t(i)] = test::uniform(rng, 0.0, 1.0);
        t[0] = 0.0;
        if (n > 1) t[size_t(n) - 1] = 1.0;
        for (bool inner : {false, true}) {
          if (inner)
            sample_e2(corner, t.data(), n, x.data(), y.data());
          else
            sample_e1(corner, t.data(), n, x.data(), y.data());
          for (int i = 0; i < n; ++i) {
            const Vec2<double> p = inner ? corner.e2(t[size_t(i)]) : corner.e1(t[size_t(i)]);
            INFO(isa << " alpha " << cs.alpha << " L " << cs.L << " d " << cs.d << " n " << n << " i " << i
                      << " inner " << inner);
            REQUIRE(std::isfinite(x[size_t(i)]));
            REQUIRE(std::isfinite(y[size_t(i)]));
            REQUIRE(std::abs(x[size_t(i)] - p.x()) <= tol);
            REQUIRE(std::abs(y[size_t(i)] - p.y()) <= tol);
          }
          // Nothing written past the end.
          REQUIRE(x[size_t(n)] == -7.0);
          REQUIRE(y[size_t(n)] == -7.0);
        }
      }
    }
  }
  detail::set_envelope_isa(saved);
  CHECK(paths >= 1);
  CHECK(saw_trimmed);
  CHECK(saw_full_trim);
  CHECK(saw_untrimmed);
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  // A GCC x86-64 build offers all three paths on an AVX-512 machine; say which ran.
  WARN("envelope ISA paths tested: " << paths);
#endif
}

TEST_CASE("envelope ISA selection rejects unknown or unavailable kernels", "[envelope][isa]") {
  const std::string saved = detail::envelope_isa();
  CHECK_FALSE(detail::set_envelope_isa("sse9"));
  CHECK(std::string(detail::envelope_isa()) == saved);
  CHECK(detail::set_envelope_isa("baseline"));
  CHECK(std::string(detail::envelope_isa()) == "baseline");
  detail::set_envelope_isa(saved);
}

TEST_CASE("sample_envelope double equals the scalar E2 after the dispatch", "[envelope][isa]") {
  const CornerEnvelope<double> corner(1.1, 128.5, 25.0);
  Eigen::ArrayXd t = Eigen::ArrayXd::LinSpaced(101, 0.0, 1.0);
  const PointsX2<double> p = sample_envelope(corner, t, true);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const Vec2<double> q = corner.e2(t[i]);
    REQUIRE(std::abs(p(i, 0) - q.x()) <= kRelTol * 200);
    REQUIRE(std::abs(p(i, 1) - q.y()) <= kRelTol * 200);
  }
}
