// The cheap bounds of a step's figures from the directions its backbone covers
// (planning/detail/stretch_cover.hpp): arm_joint_bound (motion_joints.hpp), speed_gain_bound
// and self_clearance_bound (detail/motion_checks.hpp) against the exact figures sampled
// densely, on seeded random chains, planar and in space. A bound the planner trusts to skip a
// scan must never be on the wrong side of any sample.
#include <catch2/catch.hpp>

#include "hrmplan/planning/detail/motion_checks.hpp"
#include "hrmplan/planning/detail/stretch_cover.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"
#include "support/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

using hrmplan::FollowTheLeader3d;
using hrmplan::FollowTheLeaderd;
using hrmplan::Hrmd;
using hrmplan::NodeSpacing;
using hrmplan::test::uniform;
using V3 = Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A chain as the planner grows them: a start backbone in the base plane (z = 0), then nodes a
// link apart (the last one sometimes shorter), the first `flat` segments horizontal (turns
// about z), the rest turned about random axes; deflections up to max_defl, turning mostly one
// way when `curl` (so that links come near each other). `jitter` perturbs spacings and the
// base plane by up to that much relative (the spacing tolerance is 1e-6).
FollowTheLeader3d::Points chain3(std::mt19937_64& rng, int links, double L, int extra, int flat, double max_defl,
                                 bool curl, double jitter) {
  FollowTheLeader3d::Points p(links + 1 + extra, 3);
  p.row(0) << uniform(rng, -500, 500), uniform(rng, -500, 500), 0.0;
  double h = uniform(rng, -M_PI, M_PI);
  V3 d(std::cos(h), std::sin(h), 0.0);
  const double side = uniform(rng, 0, 1) < 0.5 ? -1 : 1;
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1 && i - 1 < flat) {
      h += curl ? side * uniform(rng, 0, max_defl) : uniform(rng, -max_defl, max_defl);
      d = V3(std::cos(h), std::sin(h), 0.0);
    } else if (i > 1) {
      const V3 a = std::abs(d.x()) < 0.9 ? V3::UnitX() : V3::UnitY();
      const V3 e1 = (a - a.dot(d) * d).normalized(), e2 = d.cross(e1);
      const double phi = curl ? 0.3 * uniform(rng, -1, 1) : uniform(rng, -M_PI, M_PI), t = uniform(rng, 0.0, max_defl);
      d = (std::cos(t) * d + std::sin(t) * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
    }
    // The start backbone within the spacing tolerance; later nodes (any spacing) around its edge.
    double len = L * (1 + jitter * (i <= links ? uniform(rng, -0.9, 0.9) : uniform(rng, -3, 3)));
    if (i == p.rows() - 1 && uniform(rng, 0, 1) < 0.3) len = L * uniform(rng, 0.2, 1.0);
    p.row(i) = p.row(i - 1) + len * d.transpose();
    if (i - 1 < flat) p(i, 2) = jitter * L * uniform(rng, -1, 1);
  }
  return p;
}

FollowTheLeaderd::Points chain2(std::mt19937_64& rng, int links, double L, int extra, double max_defl, bool curl) {
  FollowTheLeaderd::Points p(links + 1 + extra, 2);
  p.row(0) << uniform(rng, -500, 500), uniform(rng, -500, 500);
  double h = uniform(rng, -M_PI, M_PI);
  const double side = uniform(rng, 0, 1) < 0.5 ? -1 : 1;
  for (int i = 1; i < p.rows(); ++i) {
    if (i > 1) h += curl ? side * uniform(rng, 0, max_defl) : uniform(rng, -max_defl, max_defl);
    p.row(i) = p.row(i - 1) + L * Eigen::RowVector2d(std::cos(h), std::sin(h));
  }
  return p;
}

Hrmd arm(int links, double L) {
  hrmplan::PlanarRobot r;
  r.links = links;
  r.link_length = L;
  return Hrmd(hrmplan::plan_arm_parameters(r));
}

// A stretch of tip arcs (from path[0]) as the planner checks them: node to node, or anywhere.
template <class Motion>
void stretch(std::mt19937_64& rng, const Motion& m, double& x0, double& x1) {
  const int k = m.links() + int(uniform(rng, 0, m.nodes() - 1 - m.links()));
  const int k1 = std::min(m.nodes() - 1, k + 1 + int(uniform(rng, 0, 2)));
  if (uniform(rng, 0, 1) < 0.6) {
    x0 = m.node_arc(k);
    x1 = m.node_arc(k1);
  } else {
    x0 = uniform(rng, m.start_arc(), m.end_arc());
    x1 = std::min(m.end_arc(), x0 + uniform(rng, 0, 2) * m.link_length());
  }
}

}  // namespace

TEST_CASE("stretch bounds: arm_joint_bound is above every sampled arm joint, and where it is below pi/2 the joints "
          "are defined all along",
          "[stretch_bounds]") {
  auto rng = hrmplan::test::make_rng(3301);
  const int chains = hrmplan::test::kSanitized ? 20 : 300;
  const int dense = hrmplan::test::kSanitized ? 60 : 400;
  int bounded = 0, tight = 0, undefined_seen = 0;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const int links = 3 + c % 7;
    const double L = uniform(rng, 10, 200);
    const Hrmd model = arm(links, L);
    const double defl = c % 3 == 0 ? 1.2 : 0.5;
    const double jitter = c % 5 == 0 ? 1e-6 : 0.0;
    const int flat = links + 1 + int(uniform(rng, 0, 6));
    const FollowTheLeader3d m(chain3(rng, links, L, 6, flat, defl, c % 2 == 0, jitter), links, L, NodeSpacing::any);
    for (int t = 0; t < 4; ++t) {
      double x0 = 0, x1 = 0;
      stretch(rng, m, x0, x1);
      const double s0 = x0 - m.start_arc(), s1 = x1 - m.start_arc();
      const double below = t % 2 ? 1.5 : uniform(rng, 0.2, 1.5);
      const double b = hrmplan::arm_joint_bound(model, m, s0, s1, below);
      CAPTURE(t, s0, s1, below, b);
      REQUIRE(b >= 0);
      bool threw = false;
      double brute = 0;
      for (int i = 0; i <= dense && !threw; ++i) {
        try {
          brute = std::max(brute, hrmplan::arm_joints_at(model, m, s0 + (s1 - s0) * i / dense).cwiseAbs().maxCoeff());
        } catch (const hrmplan::InvalidArgument&) {
          threw = true;
        }
      }
      if (threw) ++undefined_seen;
      if (!(b < below)) {
        REQUIRE(b == kInf);
        continue;
      }
      ++bounded;
      REQUIRE_FALSE(threw);
      // The refined peak too (every local maximum, not only near a limit).
      const double peak = hrmplan::max_arm_joint(model, m, s0, s1, 32, 0.0).angle;
      CAPTURE(brute, peak);
      REQUIRE(brute <= b + 1e-12);
      REQUIRE(peak <= b + 1e-12);
      if (peak > 0.2 && b < 1.5 * peak) ++tight;
    }
  }
  INFO("bounded stretches " << bounded << ", within 1.5x of the peak " << tight << ", undefined somewhere "
                            << undefined_seen);
  CHECK(bounded > chains);  // most stretches are bounded: the planner's skip is not vacuous
  CHECK(tight > chains / 4);
  CHECK(undefined_seen > 0);  // the no-throw promise was put to the test
  // Never a bound where the base starts at path[0] (the tolerance there may shorten a chord).
  const FollowTheLeader3d straight(chain3(rng, 8, 128.5, 4, 12, 0.0, false, 0.0), 8, 128.5, NodeSpacing::any);
  CHECK(hrmplan::arm_joint_bound(Hrmd::paper(), straight, 0.0, 128.5, 1.5) == kInf);
  CHECK(hrmplan::arm_joint_bound(Hrmd::paper(), straight, 1.0, 128.5, 1.5) < 1e-6);
}

template <class Motion, class Gen>
void check_gain_and_self(std::mt19937_64& rng, Gen&& gen, int chains, int& gain_bounded, int& self_bounded,
                         int& self_positive) {
  const int dense = hrmplan::test::kSanitized ? 60 : 400;
  for (int c = 0; c < chains; ++c) {
    CAPTURE(c);
    const Motion m = gen(c);
    const double hw = uniform(rng, 0.0, 0.3) * m.link_length();
    for (int t = 0; t < 4; ++t) {
      double x0 = 0, x1 = 0;
      stretch(rng, m, x0, x1);
      CAPTURE(t, x0, x1);
      const double below = t % 2 ? 20.0 : uniform(rng, 1.0, 5.0);
      const double g = hrmplan::detail::speed_gain_bound(m, x0, x1, below);
      const double exact = hrmplan::detail::max_speed_gain(m, x0, x1, dense);
      CAPTURE(below, g, exact);
      REQUIRE(g >= 1);
      REQUIRE((g < below || g == kInf));
      REQUIRE(exact <= g * (1 + 1e-12));
      if (g < kInf) ++gain_bounded;
      const double sb = hrmplan::detail::self_clearance_bound(m, x0, x1, hw);
      CAPTURE(sb);
      if (sb > -kInf) ++self_bounded;
      if (sb > 0 && sb < kInf) ++self_positive;
      for (int i = 0; i <= dense; ++i) {
        const double d = hrmplan::detail::self_clearance(m, x0 + (x1 - x0) * i / dense, hw);
        if (d == d) REQUIRE(sb <= d + 1e-9 * m.link_length());
      }
      // What the planner asks: whenever the bound clears a threshold, the certified check does.
      const double thr = uniform(rng, -0.1, 0.3) * m.link_length();
      if (sb > thr) {
        const double cert = hrmplan::detail::certified_self_clearance(m, x0, x1, hw, thr, 8);
        REQUIRE(!(cert <= thr));
      }
    }
  }
}

TEST_CASE("stretch bounds: speed_gain_bound is above the sampled speed gain, self_clearance_bound below the sampled "
          "self clearance",
          "[stretch_bounds]") {
  auto rng = hrmplan::test::make_rng(3302);
  const int chains = hrmplan::test::kSanitized ? 20 : 250;
  int gain_bounded = 0, self_bounded = 0, self_positive = 0;
  check_gain_and_self<FollowTheLeader3d>(
      rng,
      [&](int c) {
        const int links = 3 + c % 7;
        const double L = uniform(rng, 10, 200);
        return FollowTheLeader3d(chain3(rng, links, L, 6, links + 3, c % 3 == 0 ? 1.4 : 0.6, c % 2 == 0, 0.0), links,
                                 L, NodeSpacing::any);
      },
      chains, gain_bounded, self_bounded, self_positive);
  check_gain_and_self<FollowTheLeaderd>(
      rng,
      [&](int c) {
        const int links = 3 + c % 7;
        const double L = uniform(rng, 10, 200);
        return FollowTheLeaderd(chain2(rng, links, L, 6, c % 3 == 0 ? 1.4 : 0.6, c % 2 == 0), links, L,
                                NodeSpacing::any);
      },
      chains, gain_bounded, self_bounded, self_positive);
  INFO("gain bounded " << gain_bounded << ", self bounded " << self_bounded << ", positive " << self_positive);
  CHECK(gain_bounded > chains);
  CHECK(self_positive > chains / 2);
}

namespace {

/// Every field of two backbone samples, bit for bit.
template <int Dim>
bool same_bits(const hrmplan::detail::BackboneSample<Dim>& a, const hrmplan::detail::BackboneSample<Dim>& b) {
  auto eq = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  if (!eq(a.s, b.s) || a.arc.size() != b.arc.size() || a.u.size() != b.u.size() || a.seg != b.seg) return false;
  for (size_t j = 0; j < a.arc.size(); ++j) {
    if (!eq(a.arc[j], b.arc[j])) return false;
    for (int c = 0; c < Dim; ++c)
      if (!eq(a.p[j][c], b.p[j][c])) return false;
  }
  for (size_t j = 0; j < a.u.size(); ++j)
    for (int c = 0; c < Dim; ++c)
      if (!eq(a.u[j][c], b.u[j][c])) return false;
  return true;
}

bool same_double(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

}  // namespace

TEST_CASE("stretch bounds: backbone samples shared in a scope are the samples placed afresh, bit for bit; another "
          "motion's are never taken for them",
          "[stretch_bounds]") {
  using hrmplan::detail::BackboneSample;
  using hrmplan::detail::BackboneSampleScope;
  auto rng = hrmplan::test::make_rng(3303);
  const int chains = hrmplan::test::kSanitized ? 20 : 200;
  int shared = 0, undefined = 0;
  for (int c = 0; c < chains; ++c) {
    const int links = 3 + c % 7;
    const double L = uniform(rng, 10, 200);
    const FollowTheLeader3d m(chain3(rng, links, L, 6, links + 3, c % 3 == 0 ? 1.4 : 0.6, c % 2 == 0, c % 4 == 0 ? 1e-6 : 0.0),
                              links, L, NodeSpacing::any);
    // A second motion (another chain of the same arm) whose samples must never be taken for m's.
    const FollowTheLeader3d other(chain3(rng, links, L, 6, links + 3, 0.6, false, 0.0), links, L, NodeSpacing::any);
    const Hrmd model = arm(links, L);
    double x0 = 0, x1 = 0;
    stretch(rng, m, x0, x1);
    const double s0 = x0 - m.start_arc(), s1 = x1 - m.start_arc();
    std::vector<double> ss;
    for (int k = 0; k < 12; ++k) ss.push_back(uniform(rng, 0, m.length()));
    ss.push_back(std::clamp(s0, 0.0, m.length()));
    ss.push_back(std::clamp(s1, 0.0, m.length()));
    std::vector<BackboneSample<3>> fresh(ss.size());
    std::vector<bool> ok(ss.size());
    for (size_t k = 0; k < ss.size(); ++k) ok[k] = hrmplan::detail::sample_backbone(m, ss[k], fresh[k]);
    std::vector<BackboneSample<3>> o_fresh(ss.size());
    std::vector<bool> o_ok(ss.size());
    for (size_t k = 0; k < ss.size(); ++k)
      o_ok[k] = hrmplan::detail::sample_backbone(other, std::min(ss[k], other.length()), o_fresh[k]);
    {
      const BackboneSampleScope<3> scope(m);
      const BackboneSampleScope<3> nested(other);  // opened inside another: does nothing
      // Bounds that never certify (threshold 0) halve up to their 24 samples: the store fills.
      CHECK(hrmplan::arm_joint_bound(model, m, s0, s1, 0.0) == kInf);
      CHECK(hrmplan::detail::speed_gain_bound(m, x0, x1, 0.0) == kInf);
      (void)hrmplan::detail::self_clearance_bound(m, x0, x1, 0.1 * L);
      BackboneSample<3> b, o;
      for (int round = 0; round < 2; ++round)
        for (size_t k = 0; k < ss.size(); ++k) {
          const bool got = hrmplan::detail::sample_backbone(m, ss[k], b);
          REQUIRE(got == bool(ok[k]));
          if (got) {
            CHECK(same_bits(b, fresh[k]));
            ++shared;
          } else {
            ++undefined;
          }
          // The other motion's samples are its own (placed afresh; never m's), also at m's arcs.
          REQUIRE(hrmplan::detail::sample_backbone(other, std::min(ss[k], other.length()), o) == bool(o_ok[k]));
          if (o_ok[k]) CHECK(same_bits(o, o_fresh[k]));
        }
    }
  }
  INFO("shared " << shared << ", undefined " << undefined);
  CHECK(shared > chains);
}

TEST_CASE("stretch bounds: the joint, gain and self bounds in a scope equal them afresh, bit for bit", "[stretch_bounds]") {
  using hrmplan::detail::BackboneSampleScope;
  auto rng = hrmplan::test::make_rng(3304);
  const int chains = hrmplan::test::kSanitized ? 20 : 300;
  int finite = 0;
  for (int c = 0; c < chains; ++c) {
    const int links = 3 + c % 7;
    const double L = uniform(rng, 10, 200);
    const FollowTheLeader3d m(chain3(rng, links, L, 6, links + 3, c % 3 == 0 ? 1.4 : 0.6, c % 2 == 0, c % 4 == 0 ? 1e-6 : 0.0),
                              links, L, NodeSpacing::any);
    const Hrmd model = arm(links, L);
    double x0 = 0, x1 = 0;
    stretch(rng, m, x0, x1);
    const double s0 = x0 - m.start_arc(), s1 = x1 - m.start_arc();
    const double below_j = uniform(rng, 0.2, 1.5), below_g = uniform(rng, 1.0, 30.0), hw = uniform(rng, 0, 0.3) * L;
    const double joint = hrmplan::arm_joint_bound(model, m, s0, s1, below_j);
    const double gain = hrmplan::detail::speed_gain_bound(m, x0, x1, below_g);
    const double self = hrmplan::detail::self_clearance_bound(m, x0, x1, hw);
    finite += std::isfinite(joint) + std::isfinite(gain);
    const BackboneSampleScope<3> scope(m);
    // The planner's order (joint, self, gain), then again in reverse (every sample shared now).
    CHECK(same_double(hrmplan::arm_joint_bound(model, m, s0, s1, below_j), joint));
    CHECK(same_double(hrmplan::detail::self_clearance_bound(m, x0, x1, hw), self));
    CHECK(same_double(hrmplan::detail::speed_gain_bound(m, x0, x1, below_g), gain));
    CHECK(same_double(hrmplan::detail::speed_gain_bound(m, x0, x1, below_g), gain));
    CHECK(same_double(hrmplan::detail::self_clearance_bound(m, x0, x1, hw), self));
    CHECK(same_double(hrmplan::arm_joint_bound(model, m, s0, s1, below_j), joint));
  }
  CHECK(finite > chains);
}

TEST_CASE("follow the leader: positions into a kept vector equal positions(s), bit for bit", "[stretch_bounds]") {
  auto rng = hrmplan::test::make_rng(3305);
  std::vector<hrmplan::PathPosition<double>> kept;  // reused across chains of different link counts
  int compared = 0;
  for (int c = 0; c < 200; ++c) {
    const int links = 3 + (c * 5) % 7;
    const double L = uniform(rng, 10, 200);
    const FollowTheLeader3d m(chain3(rng, links, L, 5, links + 2, 0.9, c % 2 == 0, 0.0), links, L, NodeSpacing::any);
    for (int k = 0; k < 10; ++k) {
      const double s = k == 0 ? 0.0 : k == 1 ? m.length() : uniform(rng, 0, m.length());
      std::vector<hrmplan::PathPosition<double>> fresh;
      bool threw = false;
      try {
        fresh = m.positions(s);
      } catch (const hrmplan::InvalidArgument&) {
        threw = true;
      }
      if (threw) {
        CHECK_THROWS_AS(m.positions(s, kept), hrmplan::InvalidArgument);
        continue;
      }
      m.positions(s, kept);
      REQUIRE(kept.size() == fresh.size());
      for (size_t j = 0; j < kept.size(); ++j) {
        CHECK(kept[j].segment == fresh[j].segment);
        CHECK(same_double(kept[j].u, fresh[j].u));
      }
      ++compared;
    }
  }
  CHECK(compared > 1000);
}

TEST_CASE("follow the leader: segment_at_hint is segment_at for any hint", "[stretch_bounds]") {
  auto rng = hrmplan::test::make_rng(3306);
  long compared = 0, hinted = 0;
  for (int c = 0; c < 200; ++c) {
    const int links = 3 + c % 7;
    const double L = uniform(rng, 10, 200);
    const FollowTheLeader3d m(chain3(rng, links, L, 5, links + 2, 0.9, c % 2 == 0, c % 3 == 0 ? 1e-6 : 0.0), links, L,
                              NodeSpacing::any);
    for (int k = 0; k < 60; ++k) {
      // Node arcs exactly, a rounding or the bounds' 1e-6 L either side of them, anywhere, and
      // beyond both ends.
      const int node = int(uniform(rng, 0, m.nodes() - 1e-9));
      const double off = k % 4 == 0 ? 0.0 : k % 4 == 1 ? 1e-6 * L * uniform(rng, -1, 1) : k % 4 == 2 ? 1e-15 * (k % 8 - 4) : 0.0;
      const double x = k % 4 == 3 ? uniform(rng, -L, m.end_arc() + L) : m.node_arc(node) + off;
      const int want = m.segment_at(x);
      for (int hint = -2; hint <= m.nodes() + 1; ++hint) {
        const int got = m.segment_at_hint(x, hint);
        CHECK(got == want);
        hinted += hint == want;
        ++compared;
      }
    }
  }
  CHECK(compared > 100000);
  CHECK(hinted > 10000);
}
