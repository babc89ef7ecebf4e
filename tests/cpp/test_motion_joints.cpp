// The arm joints along a 3-D follow-the-leader motion (planning/motion_joints.hpp): backbones
// round-trip through arm_joints and the model's forward kinematics; the largest joint angle of
// a stretch against dense brute-force sampling; cable lengths from the cable model.
#include <catch2/catch.hpp>

#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"
#include "support/random.hpp"

#include <Eigen/Geometry>

#include <cmath>

using hrmplan::FollowTheLeader3d;
using hrmplan::Hrmd;
using hrmplan::NodeSpacing;
using Points3 = FollowTheLeader3d::Points;
using V3 = Eigen::Vector3d;
using hrmplan::test::uniform;

namespace {

Hrmd arm(int links, double L) {
  hrmplan::PlanarRobot r;  // the arm a plan's robot block means (plan.hpp)
  r.links = links;
  r.link_length = L;
  return Hrmd(hrmplan::plan_arm_parameters(r));
}

// A random 3-D chain that keeps the base plane: the first `flat` segments horizontal (bends
// about z only), the rest bent about random axes by up to max_defl.
Points3 chain(std::mt19937_64& rng, int links, double L, int extra, int flat, double max_defl) {
  Points3 p(links + 1 + extra, 3);
  p.row(0) << uniform(rng, -500, 500), uniform(rng, -500, 500), uniform(rng, -200, 200);
  double h = uniform(rng, -M_PI, M_PI);
  V3 d(std::cos(h), std::sin(h), 0.0);
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1 && i - 1 < flat) {
      h += uniform(rng, -max_defl, max_defl);
      d = V3(std::cos(h), std::sin(h), 0.0);
    } else if (i > 1) {
      const V3 a = std::abs(d.x()) < 0.9 ? V3::UnitX() : V3::UnitY();
      const V3 e1 = (a - a.dot(d) * d).normalized(), e2 = d.cross(e1);
      const double phi = uniform(rng, -M_PI, M_PI), t = uniform(rng, 0.0, max_defl);
      d = (std::cos(t) * d + std::sin(t) * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
    }
    p.row(i) = p.row(i - 1) + L * d.transpose();
  }
  return p;
}

// The s up to which the base stays on the first `flat` segments (the base plane).
double flat_until(const FollowTheLeader3d& m, int flat) {
  double lo = 0, hi = m.length();
  if (m.positions(hi)[0].segment < flat) return hi;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (m.positions(mid)[0].segment < flat ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

TEST_CASE("arm joints along a 3-D motion: backbones round-trip through arm_joints and the forward kinematics",
          "[motion_joints]") {
  auto rng = hrmplan::test::make_rng(3201);
  const int chains = hrmplan::test::kSanitized ? 4 : 30;
  double worst = 0;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const int links = 3 + c % 6;
    const double L = uniform(rng, 10, 200);
    const Hrmd model = arm(links, L);
    const int extra = 8, flat = links + 3;
    const FollowTheLeader3d m(chain(rng, links, L, extra, flat, 1.2), links, L);
    const double z0 = m.path()(0, 2);
    const double until = flat_until(m, flat);
    for (int q = 0; q <= 40; ++q) {
      const double s = until * q / 40.0;
      CAPTURE(s);
      const Points3 bb = m.backbone(s);
      const V3 base = m.base(s);
      const Eigen::VectorXd joints = hrmplan::arm_joints_at(model, m, s);
      REQUIRE(joints.size() == 2 * links);
      // The model's branch: |second angle of each pair| <= pi/2.
      for (int k = 0; k < links; ++k) REQUIRE(std::abs(joints[2 * k + 1]) <= M_PI / 2 + 1e-12);
      const Points3 back = hrmplan::backbone_of_arm_joints(model, base, z0, joints);
      const double err = (back - bb).cwiseAbs().maxCoeff();
      worst = std::max(worst, err / L);
      REQUIRE(err <= 1e-9 * L);
    }
    // Batched = one at a time.
    const Eigen::VectorXd ss = Eigen::VectorXd::LinSpaced(7, 0.0, until);
    const hrmplan::MotionRows rows = hrmplan::arm_joints_at(model, m, ss);
    for (Eigen::Index i = 0; i < ss.size(); ++i)
      REQUIRE((rows.row(i).transpose() - hrmplan::arm_joints_at(model, m, ss[i])).cwiseAbs().maxCoeff() == 0.0);
  }
  INFO("worst round-trip error / L: " << worst);
  CHECK(worst < 1e-9);
}

TEST_CASE("arm joints: a planar chain in the base plane bends only the yaw joints, by the planar angles",
          "[motion_joints]") {
  const double L = 128.5;
  const Hrmd model = Hrmd::paper();
  Points3 p(12, 3);
  double h = 0.3;
  p.row(0) << 10, 20, 55;
  const double defl[] = {0, 0.2, -0.4, 0.5, 0.1, -0.3, 0.6, 0.2, -0.5, 0.4, 0.3};
  for (int i = 1; i < 12; ++i) {
    h += defl[i - 1];
    p.row(i) = p.row(i - 1) + L * Eigen::RowVector3d(std::cos(h), std::sin(h), 0.0);
  }
  const FollowTheLeader3d m(p, 8, L);
  hrmplan::FollowTheLeaderd::Points p2 = p.leftCols(2);
  const hrmplan::FollowTheLeaderd m2(p2, 8, L);
  for (double s : {0.0, 0.37 * L, 1.5 * L, m.length()}) {
    const Eigen::VectorXd q = hrmplan::arm_joints_at(model, m, s);
    const Eigen::VectorXd planar = m2.joints(s);
    for (int k = 0; k < 8; ++k) {
      CAPTURE(s, k);
      CHECK(q[model.yaw_joint(k)] == Approx(planar[k]).margin(1e-12));
      CHECK(std::abs(q[model.pitch_joint(k)]) <= 1e-12);
    }
  }
}

TEST_CASE("arm joints: the largest joint angle of a stretch against dense brute-force sampling", "[motion_joints]") {
  auto rng = hrmplan::test::make_rng(3202);
  const double L = 128.5;
  const Hrmd model = Hrmd::paper();
  const int chains = hrmplan::test::kSanitized ? 2 : 10;
  int above_nodes = 0;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const int flat = 12;
    const FollowTheLeader3d m(chain(rng, 8, L, 8, flat, 1.3), 8, L);
    const double until = flat_until(m, flat);
    const double s0 = until * uniform(rng, 0.0, 0.3), s1 = until * uniform(rng, 0.7, 1.0);
    const hrmplan::ArmJointPeak peak = hrmplan::max_arm_joint(model, m, s0, s1);
    // Dense brute force over the stretch.
    const int n = hrmplan::test::kSanitized ? 2000 : 20000;
    double brute = 0;
    for (int i = 0; i <= n; ++i) {
      const double s = s0 + (s1 - s0) * i / n;
      brute = std::max(brute, hrmplan::arm_joints_at(model, m, s).cwiseAbs().maxCoeff());
    }
    CAPTURE(peak.angle, brute, peak.s);
    REQUIRE(peak.s >= s0);
    REQUIRE(peak.s <= s1);
    // Attained where it says (never above the true maximum) and not below the dense samples.
    REQUIRE(std::abs(hrmplan::arm_joints_at(model, m, peak.s)[peak.joint]) == peak.angle);
    REQUIRE(peak.angle >= brute - 1e-9);
    // The grid + node events alone are below the peak where it lies mid-slide: the refinement
    // matters. At the tip positions where the tip is on a node, the joints are often smaller.
    double at_nodes = 0;
    for (int k = 8; k < m.nodes(); ++k) {
      const double s = m.node_s(k);
      if (s >= s0 && s <= s1) at_nodes = std::max(at_nodes, hrmplan::arm_joints_at(model, m, s).cwiseAbs().maxCoeff());
    }
    if (peak.angle > at_nodes + 1e-3) ++above_nodes;
  }
  INFO("stretches whose peak exceeds every at-node value: " << above_nodes);
  CHECK(above_nodes > 0);
  CHECK_THROWS_WITH(hrmplan::max_arm_joint(model, FollowTheLeader3d(chain(rng, 8, L, 2, 10, 0.3), 8, L), 1.0, 0.5),
                    Catch::Contains("expected finite s0 <= s1"));
}

TEST_CASE("arm joints: base off the plane, model mismatch, cable lengths", "[motion_joints]") {
  using Catch::Contains;
  const double L = 128.5;
  const Hrmd model = Hrmd::paper();
  // The path lifts off the base plane at segment 1: once the base slides onto it, it is off the plane.
  Points3 p(12, 3);
  for (int i = 0; i < 12; ++i) p.row(i) << L * i, 0, 7;
  for (int i = 2; i < 12; ++i) p.row(i) = p.row(1) + L * (i - 1) * Eigen::RowVector3d(std::cos(0.1), 0, std::sin(0.1));
  const FollowTheLeader3d m(p, 8, L);
  CHECK_NOTHROW(hrmplan::arm_joints_at(model, m, 0.0));
  CHECK_THROWS_AS(hrmplan::arm_joints_at(model, m, m.length()), hrmplan::InvalidArgument);
  // Model mismatch.
  CHECK_THROWS_WITH(hrmplan::arm_joints_at(arm(6, L), m, 0.0), Contains("has 6 universal joints, the motion has 8 links"));
  CHECK_THROWS_WITH(hrmplan::arm_joints_at(arm(8, 100.0), m, 0.0), Contains("link_length 100 differs"));
  // Cable lengths: the cable model at the arm joints; straight arm: every cable 2h (end_joint + 1).
  const hrmplan::CableKinematics<double> ck(model.cables(), 8);
  Eigen::VectorXd ss(3);
  ss << 0.0, 0.4 * L, 0.9 * L;
  const hrmplan::MotionRows len = hrmplan::cable_lengths_at(model, m, ss);
  REQUIRE(len.rows() == 3);
  REQUIRE(len.cols() == ck.cables());
  for (int i = 0; i < 3; ++i)
    CHECK((len.row(i).transpose() - ck.lengths(hrmplan::arm_joints_at(model, m, ss[i]))).cwiseAbs().maxCoeff() == 0.0);
  Points3 straight(10, 3);
  for (int i = 0; i < 10; ++i) straight.row(i) << 5.0 + L * i, -3.0, 7.0;
  const hrmplan::MotionRows len0 = hrmplan::cable_lengths_at(model, FollowTheLeader3d(straight, 8, L), ss);
  for (int c = 0; c < ck.cables(); ++c)
    CHECK(len0(1, c) == Approx(2 * model.cables().h * (model.cables().end_joint[size_t(c)] + 1)).epsilon(1e-12));
}
