// Cable kinematics (paper Sec. 2.2.2, eqs. (3), (4)): every formula against an independent
// computation. Float and double run the same cases with tolerances scaled by epsilon.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "support/cable_reference.hpp"

using namespace hrmplan;
using hrmplan::test::arm_cable_lengths_ref;
using hrmplan::test::random_q;

namespace {

template <class S>
S eps() {
  return std::numeric_limits<S>::epsilon();
}

// Lengths near 2h (n) with the expanded form lose ~3 bits; allow 256 eps relative to the scale.
template <class S>
double len_tol(double scale) {
  return 256.0 * double(eps<S>()) * scale;
}

CableLayout mirrored_layout(std::mt19937& rng, int n, bool yaw_mirror) {
  // Cable pairs (psi, pi - psi) (yaw mirror: y -> -y) or (psi, -psi) (pitch mirror: z -> -z),
  // random end joints; the angles are generic so all holes differ.
  std::uniform_real_distribution<double> U(0.05, 1.5);
  std::uniform_int_distribution<int> E(0, n - 1);
  CableLayout lay;
  lay.rho = 37.5;
  lay.h = 20.0;
  for (int i = 0; i < 6; ++i) {
    const double psi = U(rng) + i * 0.5;
    const int e = E(rng);
    lay.hole_angles.push_back(psi);
    lay.hole_angles.push_back(yaw_mirror ? M_PI - psi : -psi);
    lay.end_joint.push_back(e);
    lay.end_joint.push_back(e);
  }
  lay.validate();
  return lay;
}

}  // namespace

TEST_CASE("fast sincos matches std::sin/std::cos", "[cables]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-20.0, 20.0);
  for (int t = 0; t < 200; ++t) {
    Eigen::Array<double, 16, 1> x, s, c;
    for (int i = 0; i < 16; ++i) x[i] = U(rng);
    if (t == 0) x.head<6>() << 0.0, 1e-300, M_PI / 4, M_PI / 2, -M_PI, 3 * M_PI / 4;
    if (t == 1) x[3] = 1e7;  // fallback path
    detail::sincos_block(x, s, c);
    for (int i = 0; i < 16; ++i) {
      CAPTURE(t, i, x[i]);
      REQUIRE(std::abs(s[i] - std::sin(x[i])) <= 4e-16);
      REQUIRE(std::abs(c[i] - std::cos(x[i])) <= 4e-16);
    }
  }
}

TEMPLATE_TEST_CASE("eq. (3) equals the product of the two exponentials about [0,0,h]", "[cables]", float, double) {
  using S = TestType;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int t = 0; t < 100; ++t) {
    const double tm = U(rng), tn = U(rng), h = 20.0;
    const Eigen::Matrix4d ref = hrmplan::test::uj_transform_ref(tm, tn, h);
    const Eigen::Matrix<S, 4, 4> T = universal_joint_transform<S>(S(tm), S(tn), S(h));
    CAPTURE(t, tm, tn);
    REQUIRE((T.template cast<double>() - ref).cwiseAbs().maxCoeff() <= 16 * double(eps<S>()) * 2 * h);
  }
  // Zero angles: eq. (2) with the bottom row [0 0 0 1]: a pure 2h translation along z.
  Eigen::Matrix<S, 4, 4> T0 = Eigen::Matrix<S, 4, 4>::Identity();
  T0(2, 3) = S(40);
  REQUIRE(universal_joint_transform<S>(S(0), S(0), S(20)) == T0);
}

TEMPLATE_TEST_CASE("eq. (4) equals |T C - C| and its gradient matches central differences", "[cables]", float, double) {
  using S = TestType;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> U(-1.2, 1.2), P(-M_PI, M_PI);
  const double rho = 37.5, h = 20.0;
  for (int t = 0; t < 200; ++t) {
    const double tm = U(rng), tn = U(rng), phi = P(rng);
    const double ref = hrmplan::test::uj_length_ref(tm, tn, phi, rho, h);
    Eigen::Matrix<S, 2, 1> g;
    const S L = universal_joint_cable_length<S>(S(tm), S(tn), S(phi), S(rho), S(h), g);
    CAPTURE(t, tm, tn, phi, ref);
    REQUIRE(std::abs(double(L) - ref) <= len_tol<S>(2 * (rho + h)));
    REQUIRE(universal_joint_cable_length<S>(S(tm), S(tn), S(phi), S(rho), S(h)) == L);
    if (ref < 1.0) continue;  // gradient check away from the 0/0 point
    const double e = 1e-5;
    const double gm = (hrmplan::test::uj_length_ref(tm + e, tn, phi, rho, h) -
                       hrmplan::test::uj_length_ref(tm - e, tn, phi, rho, h)) / (2 * e);
    const double gn = (hrmplan::test::uj_length_ref(tm, tn + e, phi, rho, h) -
                                              hrmplan::test::uj_length_ref(tm, tn - e, phi, rho, h)) / (2 * e);
    // FD error ~ e^2 L''' + eps L / e; scale with the lever arm rho + h.
    const double tol = std::is_same_v<S, float> ? 2e-4 * (rho + h) : 1e-7 * (rho + h);
    REQUIRE(std::abs(double(g(0)) - gm) <= tol);
    REQUIRE(std::abs(double(g(1)) - gn) <= tol);
  }
  // 2h at zero angles, for any hole.
  for (double phi : {0.0, 1.0, -2.5, M_PI})
    REQUIRE(std::abs(double(universal_joint_cable_length<S>(0, 0, S(phi), S(rho), S(h))) - 2 * h) <= len_tol<S>(h));
}

TEST_CASE("single joint mirror symmetry of eq. (4)", "[cables]") {
  // Negating theta_M mirrors x_M (phi -> pi - phi), negating theta_N mirrors y_M (phi -> -phi),
  // negating both is the half turn about z_M (phi -> phi + pi).
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> U(-1.0, 1.0), P(-M_PI, M_PI);
  for (int t = 0; t < 100; ++t) {
    const double tm = U(rng), tn = U(rng), phi = P(rng), rho = 37.5, h = 20.0;
    const double L = universal_joint_cable_length(tm, tn, phi, rho, h);
    CAPTURE(t, tm, tn, phi);
    REQUIRE(universal_joint_cable_length(-tm, tn, M_PI - phi, rho, h) == Approx(L).epsilon(1e-13));
    REQUIRE(universal_joint_cable_length(tm, -tn, -phi, rho, h) == Approx(L).epsilon(1e-13));
    REQUIRE(universal_joint_cable_length(-tm, -tn, phi + M_PI, rho, h) == Approx(L).epsilon(1e-13));
  }
}

TEST_CASE("disk frames are right-handed with z along the arm and the pair's axes", "[cables]") {
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix3d R = CableKinematicsd::disk_rotation(k);
    REQUIRE((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-15);
    REQUIRE(R.determinant() == Approx(1.0));
    REQUIRE(R.col(2) == Eigen::Vector3d::UnitX());
    // y_M is the pair's first axis; x_M lies on the second axis' line with sign theta_n_sign.
    const Eigen::Vector3d first = (k % 2 == 0) ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
    const Eigen::Vector3d second = (k % 2 == 0) ? Eigen::Vector3d(-Eigen::Vector3d::UnitY()) : Eigen::Vector3d::UnitZ();
    REQUIRE(R.col(1) == first);
    REQUIRE(R.col(0) == CableKinematicsd::theta_n_sign(k) * second);
    // A hole at psi in the arm's (y, z) is at phi in (x_M, y_M).
    const double psi = 0.3 + k;
    const double phi = CableKinematicsd::hole_phi(k, psi);
    const Eigen::Vector3d hole_arm(0, std::cos(psi), std::sin(psi));
    REQUIRE((R * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0) - hole_arm).norm() < 1e-15);
  }
}

TEMPLATE_TEST_CASE("arm cable lengths equal the distances of the holes posed by Table II's exponentials", "[cables]", float, double) {
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  const CableLayout lay = CableLayout::paper();
  const CableKinematics<S> ck(lay, 8);
  REQUIRE(ck.cables() == 24);
  REQUIRE(ck.dof() == 16);
  std::mt19937 rng(21);
  for (int t = 0; t < 100; ++t) {
    const Eigen::VectorXd q = random_q(rng, 16, t < 50 ? 0.5 : 0.9);
    const Eigen::VectorXd ref = arm_cable_lengths_ref(lay, q);
    const Vec L = ck.lengths(Vec(q.cast<S>()));
    CAPTURE(t);
    for (int c = 0; c < 24; ++c) {
      CAPTURE(c, ref[c], L[c]);
      REQUIRE(std::abs(double(L[c]) - ref[c]) <= len_tol<S>(ref[c] + 2 * 20.0 * 8));
    }
  }
  // Also an arm of another length with an unordered layout (several runs per joint).
  CableLayout odd = lay;
  std::swap(odd.end_joint[0], odd.end_joint[20]);
  std::swap(odd.end_joint[5], odd.end_joint[9]);
  const CableKinematics<S> ck2(odd, 9);
  const Eigen::VectorXd q = random_q(rng, 18, 0.6);
  const Eigen::VectorXd ref = arm_cable_lengths_ref(odd, q);
  const Vec L = ck2.lengths(Vec(q.cast<S>()));
  for (int c = 0; c < 24; ++c) REQUIRE(std::abs(double(L[c]) - ref[c]) <= len_tol<S>(400.0));
}

TEMPLATE_TEST_CASE("every cable is 2h per crossed joint at zero angles", "[cables]", float, double) {
  using S = TestType;
  const CableLayout lay = CableLayout::paper();
  const CableKinematics<S> ck(lay, 8);
  const auto L = ck.lengths(CableKinematics<S>::Vector::Zero(16));
  for (int c = 0; c < 24; ++c) {
    CAPTURE(c);
    REQUIRE(std::abs(double(L[c]) - 2 * lay.h * (lay.end_joint[c] + 1)) <= len_tol<S>(2 * lay.h * 8));
  }
}

TEMPLATE_TEST_CASE("mirrored arm bends give the lengths of mirrored holes", "[cables]", float, double) {
  // Negating every yaw angle (about the arm's z: q[2k] for even k, q[2k+1] for odd k) mirrors the
  // arm in its x-z plane (y -> -y), which takes the hole at psi to pi - psi; negating every pitch
  // angle (about -y) mirrors in the x-y plane (z -> -z): psi -> -psi. Both: psi -> psi + pi.
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  std::mt19937 rng(31);
  for (bool yaw : {true, false}) {
    const CableLayout lay = mirrored_layout(rng, 8, yaw);
    const CableKinematics<S> ck(lay, 8);
    for (int t = 0; t < 20; ++t) {
      const Eigen::VectorXd q = random_q(rng, 16, 0.8);
      Eigen::VectorXd qm = q;
      for (int k = 0; k < 8; ++k) {
        const int yaw_index = (k % 2 == 0) ? 2 * k : 2 * k + 1;
        const int pitch_index = (k % 2 == 0) ? 2 * k + 1 : 2 * k;
        qm[yaw ? yaw_index : pitch_index] *= -1;
      }
      const Vec L = ck.lengths(Vec(q.cast<S>())), Lm = ck.lengths(Vec(qm.cast<S>()));
      CAPTURE(yaw, t);
      for (int c = 0; c < lay.cables(); c += 2) {
        REQUIRE(std::abs(double(L[c]) - double(Lm[c + 1])) <= len_tol<S>(400.0));
        REQUIRE(std::abs(double(L[c + 1]) - double(Lm[c])) <= len_tol<S>(400.0));
      }
      // And the bend is not mirror-symmetric by accident: the pair really differs.
      if (t == 0) REQUIRE(std::abs(double(L[0]) - double(L[1])) > 1e-2);
    }
  }
}

TEMPLATE_TEST_CASE("cable Jacobian matches central differences and is sparse", "[cables]", float, double) {
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  using Mat = typename CableKinematics<S>::Matrix;
  const CableLayout lay = CableLayout::paper();
  const CableKinematics<S> ck(lay, 8);
  const CableKinematicsd ckd(lay, 8);  // the difference quotient in double, for both Scalars
  std::mt19937 rng(41);
  for (int t = 0; t < 30; ++t) {
    const Eigen::VectorXd q = random_q(rng, 16, 0.8);
    Mat J(24, 16);
    Vec L(24);
    ck.jacobian(Vec(q.cast<S>()), J, Eigen::Ref<Vec>(L));
    REQUIRE((L - ck.lengths(Vec(q.cast<S>()))).cwiseAbs().maxCoeff() <= S(len_tol<S>(320.0)));
    const double e = 1e-6;
    for (int i = 0; i < 16; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += e;
      qm[i] -= e;
      const Eigen::VectorXd fd = (ckd.lengths(qp) - ckd.lengths(qm)) / (2 * e);
      for (int c = 0; c < 24; ++c) {
        CAPTURE(t, i, c, fd[c], J(c, i));
        // Truncation ~ e^2 |L'''| (tiny) + rounding ~ eps L / e (~1e-8 mm/rad).
        REQUIRE(std::abs(double(J(c, i)) - fd[c]) <= (std::is_same_v<S, float> ? 1e-3 * 57.5 : 1e-6));
        if (!ck.crosses(c, i / 2)) REQUIRE(J(c, i) == S(0));
      }
    }
  }
}

TEMPLATE_TEST_CASE("length_rates equals the lengths and J_L_q q_dot", "[cables]", float, double) {
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  using Mat = typename CableKinematics<S>::Matrix;
  const CableKinematics<S> ck(CableLayout::paper(), 8);
  std::mt19937 rng(43);
  for (int t = 0; t < 50; ++t) {
    const Vec q = random_q(rng, 16, 0.9).cast<S>();
    Vec qd = random_q(rng, 16, 0.5).cast<S>();
    // Some joints at rest (the kernel skips their terms): a planar arm's yaw joints, every
    // other joint, one whole pair.
    if (t % 4 == 1) for (int j = 1; j < 16; j += 2) qd[j] = 0;
    if (t % 4 == 2) for (int j = 0; j < 16; j += 3) qd[j] = 0;
    if (t % 4 == 3) qd[4] = qd[5] = 0;
    Mat J(24, 16);
    ck.jacobian(q, J);
    const Vec want = J * qd;
    Vec L(24), rate(24);
    ck.length_rates(q, qd, L, rate);
    const S tol = std::is_same_v<S, float> ? S(1e-4) : S(1e-12);
    CAPTURE(t);
    REQUIRE((L - ck.lengths(q)).cwiseAbs().maxCoeff() <= S(len_tol<S>(320.0)));
    REQUIRE((rate - want).cwiseAbs().maxCoeff() <= tol * (1 + want.cwiseAbs().maxCoeff()));
  }
  Vec L(24), rate(24), bad = Vec::Zero(16);
  bad[5] = std::numeric_limits<S>::quiet_NaN();
  CHECK_THROWS_WITH(ck.length_rates(Vec::Zero(16), bad, L, rate), Catch::Contains("q_dot[5]"));
  Vec short_out(3);
  CHECK_THROWS_WITH(ck.length_rates(Vec::Zero(16), Vec::Zero(16), short_out, rate), Catch::Contains("24"));
}

TEMPLATE_TEST_CASE("cable length rates never exceed the holes' speed sqrt(rho^2 + h^2)", "[cables]", float, double) {
  // The bound holds for the exact derivative everywhere (checked in double by central differences
  // over the whole angle range, bends far beyond the physical range included); the kernel clamps
  // to it, which matters only where a crossing's length passes near 0 (found by fuzz_float:
  // float entry -5.1e9 against -26.7 in double).
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  using Mat = typename CableKinematics<S>::Matrix;
  const CableLayout lay = CableLayout::paper();
  const double bound = std::sqrt(lay.rho * lay.rho + lay.h * lay.h);
  const CableKinematics<S> ck(lay, 8);
  const CableKinematicsd ckd(lay, 8);
  std::mt19937 rng(43);
  double worst_fd = 0;
  for (int t = 0; t < 40; ++t) {
    const Eigen::VectorXd q = random_q(rng, 16, 3.1);
    Mat J(24, 16);
    ck.jacobian(Vec(q.cast<S>()), J);
    REQUIRE(J.allFinite());
    REQUIRE(double(J.cwiseAbs().maxCoeff()) <= bound * (1 + 1e-6));
    const double e = 1e-6;
    for (int i = 0; i < 16; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += e;
      qm[i] -= e;
      worst_fd = std::max(worst_fd, ((ckd.lengths(qp) - ckd.lengths(qm)) / (2 * e)).cwiseAbs().maxCoeff());
    }
  }
  CAPTURE(worst_fd, bound);
  REQUIRE(worst_fd <= bound * (1 + 1e-6));
  REQUIRE(worst_fd >= 0.5 * bound);  // the bound is not loose by orders of magnitude
  // The fuzz_float input: q0 = float(-pi), the others float(-2 pi).
  Vec q(16);
  q.setConstant(S(-2 * 3.14159265358979323846));
  q[0] = S(-3.14159265358979323846);
  Mat J(24, 16);
  ck.jacobian(q, J);
  REQUIRE(J.allFinite());
  REQUIRE(double(J.cwiseAbs().maxCoeff()) <= bound * (1 + 1e-6));
}

TEMPLATE_TEST_CASE("inverse round trip q -> lengths -> q", "[cables]", float, double) {
  using S = TestType;
  using Vec = typename CableKinematics<S>::Vector;
  const CableKinematics<S> ck(CableLayout::paper(), 8);
  std::mt19937 rng(51);
  for (int t = 0; t < 40; ++t) {
    const Eigen::VectorXd q = random_q(rng, 16, 0.6);
    const Vec L = ck.lengths(Vec(q.cast<S>()));
    Vec qs = Vec::Zero(16);
    const auto rep = ck.joints_from_lengths(L, qs);
    CAPTURE(t, rep.message);
    REQUIRE(rep.converged);
    REQUIRE(static_cast<bool>(rep));
    REQUIRE(rep.iterations <= 20);
    REQUIRE(rep.message.rfind("converged", 0) == 0);
    REQUIRE((qs.template cast<double>() - q).cwiseAbs().maxCoeff() <= (std::is_same_v<S, float> ? 2e-3 : 1e-9));
  }
}

TEST_CASE("inverse: unreachable lengths and far starts are reported non-convergence", "[cables]") {
  const CableKinematicsd ck(CableLayout::paper(), 8);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  // Far longer than any straight cable through a joint can be (2 sqrt(rho^2 + h^2) per joint).
  const auto rep = ck.joints_from_lengths(Eigen::VectorXd::Constant(24, 1000.0), q);
  REQUIRE_FALSE(rep.converged);
  REQUIRE_FALSE(static_cast<bool>(rep));
  REQUIRE(rep.residual_norm > 100.0);
  REQUIRE(rep.message.find("stalled") != std::string::npos);
  REQUIRE(q.allFinite());
  // An iteration cap that is too small is reported as such.
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(16);
  std::mt19937 rng(52);
  CableInverseOptions o;
  o.max_iterations = 1;
  const auto rep2 = ck.joints_from_lengths(ck.lengths(random_q(rng, 16, 0.5)), q2, o);
  REQUIRE_FALSE(rep2.converged);
  REQUIRE(rep2.message.find("iteration limit") != std::string::npos);
  // Beyond the valid bend range (angles up to 1.2 rad: bends past 2 atan(h/rho) = 56 deg) a start
  // at 0 often ends in another least-squares minimum: it must be reported, never claimed.
  int reported = 0, converged = 0;
  for (int t = 0; t < 30; ++t) {
    const Eigen::VectorXd qt = random_q(rng, 16, 1.2);
    Eigen::VectorXd qs = Eigen::VectorXd::Zero(16);
    const auto r = ck.joints_from_lengths(ck.lengths(qt), qs);
    if (r.converged) {
      ++converged;
      REQUIRE((ck.lengths(qs) - ck.lengths(qt)).norm() <= 1e-9);
    } else {
      ++reported;
      REQUIRE(r.residual_norm > 1e-9);
    }
  }
  REQUIRE(reported > 0);  // the documented failure mode exists (seeded)
  REQUIRE(converged > 0);
}

TEMPLATE_TEST_CASE("batches equal loops exactly", "[cables]", float, double) {
  using S = TestType;
  using K = CableKinematics<S>;
  const K ck(CableLayout::paper(), 8);
  std::mt19937 rng(61);
  const int N = 17;
  typename K::RowMatrix Q(N, 16), L(N, 24), J(N, 24 * 16);
  for (int i = 0; i < N; ++i) Q.row(i) = random_q(rng, 16, 0.7).cast<S>().transpose();
  ck.lengths_batch(Q, L);
  ck.jacobian_batch(Q, J);
  for (int i = 0; i < N; ++i) {
    const typename K::Vector qi = Q.row(i).transpose();
    REQUIRE(L.row(i).transpose() == ck.lengths(qi));
    typename K::Matrix Ji(24, 16);
    ck.jacobian(qi, Ji);
    for (int c = 0; c < 24; ++c)
      for (int j = 0; j < 16; ++j) REQUIRE(J(i, c * 16 + j) == Ji(c, j));
  }
  typename K::RowMatrix Q0 = K::RowMatrix::Zero(N, 16);
  const auto reps = ck.joints_from_lengths_batch(L, Q0);
  REQUIRE(reps.size() == std::size_t(N));
  for (int i = 0; i < N; ++i) {
    typename K::Vector q0 = K::Vector::Zero(16);
    const auto r = ck.joints_from_lengths(typename K::Vector(L.row(i).transpose()), q0);
    REQUIRE(Q0.row(i).transpose() == q0);
    REQUIRE(r.converged == reps[i].converged);
    REQUIRE(r.iterations == reps[i].iterations);
    REQUIRE(r.residual_norm == reps[i].residual_norm);
  }
}

namespace {
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no exception>";
}
}  // namespace

TEST_CASE("bad input is an InvalidArgument naming the index and value", "[cables]") {
  using Catch::Matchers::Contains;
  const CableKinematicsd ck(CableLayout::paper(), 8);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  REQUIRE_THAT(message_of([&] { ck.lengths(Eigen::VectorXd::Zero(15)); }), Contains("expected 16 joint angles") && Contains("got 15"));
  q[7] = std::nan("");
  REQUIRE_THAT(message_of([&] { ck.lengths(q); }), Contains("q[7] = nan"));
  q[7] = 0;
  Eigen::VectorXd L = ck.lengths(q);
  L[5] = -1.0;
  REQUIRE_THAT(message_of([&] { ck.joints_from_lengths(L, q); }), Contains("lengths[5] = -1") && Contains(">= 0"));
  L[5] = std::numeric_limits<double>::infinity();
  REQUIRE_THAT(message_of([&] { ck.joints_from_lengths(L, q); }), Contains("lengths[5] = inf"));
  REQUIRE_THAT(message_of([&] { ck.joints_from_lengths(Eigen::VectorXd::Zero(23), q); }), Contains("expected 24 cable lengths, got 23"));
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(16);
  q0[3] = std::nan("");
  REQUIRE_THAT(message_of([&] { ck.joints_from_lengths(ck.lengths(Eigen::VectorXd::Zero(16)), q0); }), Contains("q0[3] = nan"));
  CableKinematicsd::RowMatrix Q = CableKinematicsd::RowMatrix::Zero(3, 16), LL(3, 24);
  Q(2, 4) = std::nan("");
  REQUIRE_THAT(message_of([&] { ck.lengths_batch(Q, LL); }), Contains("q[2, 4] = nan"));
  CableKinematicsd::RowMatrix LL2(2, 24);
  Q(2, 4) = 0;
  REQUIRE_THAT(message_of([&] { ck.lengths_batch(Q, LL2); }), Contains("expected shape (3, 24), got (2, 24)"));
  CableInverseOptions o;
  o.max_iterations = 0;
  REQUIRE_THAT(message_of([&] { Eigen::VectorXd qq = Eigen::VectorXd::Zero(16); ck.joints_from_lengths(ck.lengths(qq), qq, o); }), Contains("max_iterations = 0"));
  // Layouts.
  REQUIRE_THAT(message_of([] { CableLayout(-1.0, 20.0, {0.0}, {0}); }), Contains("rho = -1"));
  REQUIRE_THAT(message_of([] { CableLayout(37.5, 0.0, {0.0}, {0}); }), Contains("h = 0"));
  REQUIRE_THAT(message_of([] { CableLayout(37.5, 20.0, {0.0, 1.0}, {0}); }), Contains("end_joint has 1 entries"));
  REQUIRE_THAT(message_of([] { CableLayout(37.5, 20.0, {0.0, 1.0}, {0, -2}); }), Contains("end_joint[1] = -2"));
  REQUIRE_THAT(message_of([] { CableLayout(37.5, 20.0, {0.5, 0.5 + 2 * M_PI}, {0, 1}); }), Contains("same hole"));
  REQUIRE_THAT(message_of([] { CableLayout(37.5, 20.0, {0.0, std::nan("")}, {0, 1}); }), Contains("hole_angles[1] = nan"));
  REQUIRE_THAT(message_of([] { CableKinematicsd(CableLayout::paper(), 7); }), Contains("end_joint[21] = 7") && Contains("< universal_joints = 7"));
  REQUIRE_THAT(message_of([] { CableLayout::paper(0); }), Contains("universal_joints = 0"));
  REQUIRE_FALSE(CableLayout().validate(false));
}

TEST_CASE("paper layout defaults", "[cables]") {
  const CableLayout lay = CableLayout::paper();
  REQUIRE(lay.cables() == 24);
  REQUIRE(lay.rho == 20.0);
  REQUIRE(lay.h == 20.0);
  REQUIRE(lay.min_universal_joints() == 8);
  REQUIRE(lay.max_bend_angle() == Approx(M_PI / 2));
  for (int c = 0; c < 24; ++c) {
    REQUIRE(lay.end_joint[c] == c / 3);
    REQUIRE(lay.hole_angles[c] == Approx(((c / 3) * 15.0 + (c % 3) * 120.0) * M_PI / 180));
  }
}
