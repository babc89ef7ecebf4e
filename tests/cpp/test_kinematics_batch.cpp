// Batched kinematics kernels (src/kinematics/hrm_kernels.cpp, hrm_lanes.inc): the lane kernels with their
// in-register transposes (AVX-512), the lane-parallel Jacobians, and arms whose pair counts are
// not multiples of the 8-pair blocks / 8-column groups, on every instruction set this CPU has.
#include <catch2/catch.hpp>

#include "hrmplan/kinematics/hrm_model.hpp"
#include "support/kinematics_support.hpp"
#include "support/random.hpp"

#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace hrmplan;
namespace ht = hrmplan_test;

namespace {

Hrmd make_arm(int pairs, std::mt19937_64& rng) {
  HrmParameters p;
  p.universal_joints = pairs;
  p.link_length = 100.0;
  p.tip_offset = 37.0;
  std::bernoulli_distribution coin(0.5);
  for (int k = 0; k < pairs; ++k) p.pair_orders.push_back(coin(rng) ? PairOrder::yaw_pitch : PairOrder::pitch_yaw);
  return Hrmd(p);
}

// Independent Jacobians from the naive long-double POE frames: the joints of pair k act through
// its centre P_k; the first axis is pair k's first axis turned by link k-1's rotation, the
// second by the rotation after pair k's first joint; space column [P_k x w; w]; body
// Ad_{T^-1} of it.
void naive_jacobians(const Hrmd& m, const Eigen::VectorXd& q, Eigen::Matrix<double, 6, Eigen::Dynamic>& Js,
                     Eigen::Matrix<double, 6, Eigen::Dynamic>& Jb) {
  const int n = m.universal_joints();
  std::vector<bool> yf;
  for (int k = 0; k < n; ++k) yf.push_back(m.pair_order(k) == PairOrder::yaw_pitch);
  const ht::NaiveFk fk = ht::naive_fk(n, m.link_length(), m.tip_offset(), yf, q);
  Js.resize(6, 2 * n);
  Jb.resize(6, 2 * n);
  const Eigen::Matrix3d RE = fk.tip.topLeftCorner<3, 3>();
  const Eigen::Vector3d pE = fk.tip.topRightCorner<3, 1>();
  const Eigen::Vector3d z(0, 0, 1), my(0, -1, 0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d Rprev = k == 0 ? Eigen::Matrix3d::Identity()
                                         : Eigen::Matrix3d(fk.link_frames[std::size_t(k - 1)].topLeftCorner<3, 3>());
    const Eigen::Vector3d pk = fk.link_frames[std::size_t(k)].topRightCorner<3, 1>();
    const Eigen::Vector3d a0 = yf[std::size_t(k)] ? z : my, a1 = yf[std::size_t(k)] ? my : z;
    // the first joint's rotation about a0 (Rodrigues), then the second axis
    const double t = q(2 * k);
    const Eigen::Matrix3d K = (Eigen::Matrix3d() << 0, -a0(2), a0(1), a0(2), 0, -a0(0), -a0(1), a0(0), 0).finished();
    const Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity() + std::sin(t) * K + (1 - std::cos(t)) * K * K;
    const Eigen::Vector3d w[2] = {Rprev * a0, Rprev * R0 * a1};
    for (int j = 0; j < 2; ++j) {
      const int c = 2 * k + j;
      Js.col(c) << pk.cross(w[j]), w[j];
      Jb.col(c) << RE.transpose() * (pk - pE).cross(w[j]), RE.transpose() * w[j];
    }
  }
}

}  // namespace

TEST_CASE("batched kernels: other pair counts and orders and strided rows equal single calls bitwise",
          "[kinematics][batch]") {
  std::mt19937_64 rng(11);
  const std::string saved = detail::kinematics_isa();
  for (int pairs : {1, 3, 4, 5, 8, 9, 12, 17}) {
    const Hrmd m = make_arm(pairs, rng);
    const int nj = 2 * pairs, np = pairs + 1;
    const int N = hrmplan::test::kSanitized ? 11 : 21;  // not a multiple of the 8 lanes
    // Q as a block of a wider matrix: a row stride that is not the row length
    Hrmd::Rows wide(N, nj + 3);
    for (int c = 0; c < N; ++c) wide.row(c).head(nj) = ht::random_joints(rng, nj, 1.5).transpose();
    const Eigen::Ref<const Hrmd::Rows> Q = wide.leftCols(nj);
    REQUIRE(Q.outerStride() == nj + 3);
    for (const char* isa : {"baseline", "avx2", "avx512"}) {
      if (!detail::set_kinematics_isa(isa)) continue;
      CAPTURE(pairs, isa);
      Hrmd::Rows P(N, 3 * np), F(N, 16 * np), T(N, 16), J(N, 6 * nj), JB(N, 6 * nj);
      m.backbone_batch(Q, P);
      m.frames_batch(Q, F);
      m.tip_pose_batch(Q, T);
      m.space_jacobian_batch(Q, J);
      m.body_jacobian_batch(Q, JB);
      for (int c = 0; c < N; ++c) {
        const Eigen::VectorXd q = Q.row(c).transpose();
        const Hrmd::Points p1 = m.backbone(q);
        const Hrmd::Poses f1 = m.frames(q);
        const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> t1 = m.tip_pose(q);
        const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> j1 = m.space_jacobian(q);
        const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> jb1 = m.body_jacobian(q);
        CHECK(std::memcmp(P.row(c).data(), p1.data(), sizeof(double) * 3 * np) == 0);
        CHECK(std::memcmp(F.row(c).data(), f1.data(), sizeof(double) * 16 * np) == 0);
        CHECK(std::memcmp(T.row(c).data(), t1.data(), sizeof(double) * 16) == 0);
        CHECK(std::memcmp(J.row(c).data(), j1.data(), sizeof(double) * 6 * nj) == 0);
        CHECK(std::memcmp(JB.row(c).data(), jb1.data(), sizeof(double) * 6 * nj) == 0);
        // the points, frames and tip agree with each other
        for (int k = 0; k < np; ++k)
          for (int i = 0; i < 3; ++i) CHECK(P(c, 3 * k + i) == F(c, 16 * k + 4 * i + 3));
        CHECK(std::memcmp(T.row(c).data(), F.row(c).data() + 16 * pairs, sizeof(double) * 16) == 0);
        // the last rows of the poses are exactly (0, 0, 0, 1)
        for (int k = 0; k < np; ++k) {
          CHECK(F(c, 16 * k + 12) == 0.0);
          CHECK(F(c, 16 * k + 15) == 1.0);
        }
      }
    }
  }
  detail::set_kinematics_isa(saved);
}

TEST_CASE("lane-parallel Jacobians equal an independent long-double POE construction", "[kinematics][batch]") {
  std::mt19937_64 rng(12);
  const std::string saved = detail::kinematics_isa();
  for (int pairs : {2, 8, 13}) {
    const Hrmd m = pairs == 8 ? Hrmd::paper() : make_arm(pairs, rng);
    const int nj = 2 * pairs;
    const int N = hrmplan::test::kSanitized ? 9 : 40;
    Hrmd::Rows Q(N, nj);
    for (int c = 0; c < N; ++c) Q.row(c) = ht::random_joints(rng, nj, c < 2 ? 1e-9 : 3.0).transpose();
    for (const char* isa : {"baseline", "avx2", "avx512"}) {
      if (!detail::set_kinematics_isa(isa)) continue;
      CAPTURE(pairs, isa);
      Hrmd::Rows J(N, 6 * nj), JB(N, 6 * nj);
      m.space_jacobian_batch(Q, J);
      m.body_jacobian_batch(Q, JB);
      double worst = 0;
      for (int c = 0; c < N; ++c) {
        Eigen::Matrix<double, 6, Eigen::Dynamic> Js, Jb;
        naive_jacobians(m, Q.row(c).transpose(), Js, Jb);
        for (int r = 0; r < 6; ++r)
          for (int j = 0; j < nj; ++j) {
            // v rows scale with the arm length (~1e3 mm), omega rows are unit vectors
            const double scale = r < 3 ? 1e3 : 1.0;
            worst = std::max(worst, std::abs(J(c, r * nj + j) - Js(r, j)) / scale);
            worst = std::max(worst, std::abs(JB(c, r * nj + j) - Jb(r, j)) / scale);
          }
      }
      INFO("max relative deviation " << worst);
      CHECK(worst < 1e-13);
    }
  }
  detail::set_kinematics_isa(saved);
}

namespace {
// Distance in units in the last place between two doubles of the same sign region.
double ulp_diff(double a, double b) {
  if (a == b) return 0;
  return std::abs(a - b) / std::abs(std::nextafter(b, 2 * b + 1) - b);
}
}  // namespace

TEST_CASE("branch-free atan2 of the backbone inverse matches std::atan2 within 2 ulp", "[kinematics][atan2]") {
  const std::string saved = detail::kinematics_isa();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> e(-30, 30);
  for (const char* isa : {"baseline", "avx2", "avx512"}) {
    if (!detail::set_kinematics_isa(isa)) continue;
    CAPTURE(isa);
    // special values: signed zeros, axes, diagonals, the 0.66 switch and tiny/huge ratios
    const double sv[] = {0.0, -0.0, 1.0, -1.0, 0.66, -0.66, 1e-300, -1e-300, 1e300, 0.5, 2.0, 1.0 / 0.66};
    for (double y : sv)
      for (double x : sv) {
        CAPTURE(y, x);
        const double r = detail::atan2_poly(y, x), ref = std::atan2(y, x);
        CHECK(std::signbit(r) == std::signbit(ref));
        CHECK(ulp_diff(r, ref) <= 2);
      }
    const int n = hrmplan::test::kSanitized ? 20000 : 200000;
    double worst = 0;
    for (int i = 0; i < n; ++i) {
      const double y = u(rng) * std::pow(10.0, i % 3 == 0 ? e(rng) : 0.0), x = u(rng);
      worst = std::max(worst, ulp_diff(detail::atan2_poly(y, x), std::atan2(y, x)));
    }
    INFO("max error " << worst << " ulp");
    CHECK(worst <= 2);
  }
  detail::set_kinematics_isa(saved);
}

TEST_CASE("vectorised backbone inverse: batch equals single calls bitwise and round-trips", "[kinematics][batch]") {
  std::mt19937_64 rng(14);
  const std::string saved = detail::kinematics_isa();
  for (int pairs : {1, 3, 4, 8, 9}) {
    const Hrmd m = pairs == 8 ? Hrmd::paper() : make_arm(pairs, rng);
    const int nj = 2 * pairs, np = pairs + 1;
    const int N = hrmplan::test::kSanitized ? 13 : 45;
    Hrmd::Rows Q(N, nj);
    for (int c = 0; c < N; ++c) Q.row(c) = ht::random_joints(rng, nj, c < 2 ? 1e-9 : 1.5).transpose();
    // a pair at exactly +90 degrees on its second axis (first angle free: 0 expected)
    Q.row(2).setZero();
    Q(2, 1) = 1.5707963267948966;
    for (const char* isa : {"baseline", "avx2", "avx512"}) {
      if (!detail::set_kinematics_isa(isa)) continue;
      CAPTURE(pairs, isa);
      Hrmd::Rows P(N, 3 * np), Qi(N, nj), P2(N, 3 * np);
      m.backbone_batch(Q, P);
      m.joints_from_backbone_batch(P, Qi);
      m.backbone_batch(Qi, P2);
      CHECK((P2 - P).cwiseAbs().maxCoeff() < 1e-9);
      for (int c = 0; c < N; ++c) {
        const Eigen::VectorXd q1 = m.joints_from_backbone(Eigen::Map<const Hrmd::Points>(P.row(c).data(), np, 3));
        CHECK(std::memcmp(q1.data(), Qi.row(c).data(), sizeof(double) * nj) == 0);
      }
      // inside the branch (|second| <= pi/2, first in (-pi, pi]) the angles come back
      for (int c = 3; c < N; ++c) CHECK((Qi.row(c) - Q.row(c)).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
  detail::set_kinematics_isa(saved);
}
