// Fuzzes the float instantiations against the double ones: distance2d<float>,
// FollowTheLeader<float>, CornerEnvelope<float> with the envelope_batch kernels, Hrm<float> (FK,
// space Jacobian, joints_from_backbone) and CableKinematics<float> (lengths, Jacobian, inverse).
//
// Inputs are drawn in double, rounded to float, and the double computation runs on exactly the
// rounded values, so only the float arithmetic is measured, not the input rounding.
// Contract checked (tolerances documented in tests/fuzz/README.md, "fuzz_float"):
//  - finite input inside the valid range (|x| <= 1e9 for float, numeric_range.hpp; angles as
//    documented per entry point) gives finite float results within the tolerance of double;
//  - the validating entry points reject out-of-range float input (a coordinate or length beyond
//    1e9, a non-finite value, a deflection above the limit) with InvalidArgument, never a NaN;
//  - the vectorised envelope sampling equals the scalar calls exactly.
#include "fuzz_common.hpp"

#include "hrmplan/core/numeric_range.hpp"
#include "hrmplan/envelope/corner_envelope.hpp"
#include "hrmplan/envelope/envelope_batch.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

namespace {

using Vd = Eigen::Vector2d;
using Vf = Eigen::Vector2f;
constexpr double kPi = 3.14159265358979323846;
constexpr double kEpsF = std::numeric_limits<float>::epsilon();  // 1.19e-7
constexpr double kRangeF = 1e9;                                   // max_planar_magnitude<float>()

bool verbose() { return std::getenv("HRMPLAN_FUZZ_VERBOSE") != nullptr; }

std::string str(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A float-representable double: small integers times a scale (exact degeneracies), uniform in
// +-scale, or (rarely) a special or out-of-range value.
double fnum(FuzzedDataProvider& in, double scale) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return double(float(in.ConsumeIntegralInRange<int>(-4, 4) * 0.5 * scale));
    case 1: {
      static const double special[] = {0.0, -0.0, 1e-30, 1e-45, 1e9, -1e9, 2e9, 1e20, 3e38,
                                       std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
      return double(float(special[in.ConsumeIntegralInRange<std::size_t>(0, sizeof special / sizeof special[0] - 1)]));
    }
    default: return double(float(in.ConsumeFloatingPointInRange<double>(-scale, scale)));
  }
}

double pick_scale(FuzzedDataProvider& in) {
  static const double scales[] = {1.0, 128.5, 1e3, 1e5, 1e9};
  return scales[in.ConsumeIntegralInRange<int>(0, 4)];
}

bool in_range(double v) { return std::isfinite(v) && std::abs(v) <= kRangeF; }

// ---------------------------------------------------------------------------------------------
// distance2d: |float - double| <= 64 eps_f scale (scale = the largest coordinate or radius).

void fuzz_distance(FuzzedDataProvider& in) {
  const double S = pick_scale(in);
  Vd p[4];
  for (auto& q : p) q = Vd(fnum(in, S), fnum(in, S));
  const double r = std::abs(fnum(in, S));
  const double a0 = double(float(in.ConsumeFloatingPointInRange<double>(-2 * kPi, 2 * kPi)));
  const double a1 = double(float(a0 + in.ConsumeFloatingPointInRange<double>(-1.0, 7.0)));
  bool ok = in_range(r);
  double scale = std::max(1e-30, r);
  for (const auto& q : p) {
    ok = ok && in_range(q.x()) && in_range(q.y());
    scale = std::max(scale, q.cwiseAbs().maxCoeff());
  }
  const Vf f[4] = {p[0].cast<float>(), p[1].cast<float>(), p[2].cast<float>(), p[3].cast<float>()};
  const int which = in.ConsumeIntegralInRange<int>(0, 5);
  double df = 0, dd = 0;
  const char* what = "";
  switch (which) {
    case 0:
      what = "point_segment";
      df = hrmplan::point_segment<float>(f[0], f[1], f[2]).distance;
      dd = hrmplan::point_segment<double>(p[0], p[1], p[2]).distance;
      break;
    case 1:
      what = "segment_segment";
      df = hrmplan::segment_segment<float>(f[0], f[1], f[2], f[3]).distance;
      dd = hrmplan::segment_segment<double>(p[0], p[1], p[2], p[3]).distance;
      break;
    case 2:
      what = "segment_disc";
      if (!(r > 0)) return;
      df = hrmplan::segment_disc<float>(f[0], f[1], f[2], float(r)).distance;
      dd = hrmplan::segment_disc<double>(p[0], p[1], p[2], r).distance;
      break;
    case 3: {
      what = "point_polygon";
      hrmplan::PointsN2<float> pf(3, 2);
      hrmplan::PointsN2<double> pd(3, 2);
      for (int i = 0; i < 3; ++i) {
        pf.row(i) = f[i + 1].transpose();
        pd.row(i) = p[i + 1].transpose();
      }
      df = hrmplan::point_polygon<float>(f[0], pf).distance;
      dd = hrmplan::point_polygon<double>(p[0], pd).distance;
      break;
    }
    default: {
      if (!(r > 0)) return;
      what = which == 4 ? "point_arc" : "segment_arc";
      const auto gf = hrmplan::ArcGeometry<float>::from_angles(f[2], float(r), float(a0), float(a1));
      const auto gd = hrmplan::ArcGeometry<double>::from_angles(p[2], r, a0, a1);
      df = which == 4 ? hrmplan::point_arc<float>(f[0], gf).distance : hrmplan::segment_arc<float>(f[0], f[1], gf).distance;
      dd = which == 4 ? hrmplan::point_arc<double>(p[0], gd).distance : hrmplan::segment_arc<double>(p[0], p[1], gd).distance;
      // The float arc's ends are rounded angles: each moves by up to eps_f |angle| r.
      scale += 8 * std::abs(r) * (std::abs(a0) + std::abs(a1) + 1);
      break;
    }
  }
  if (!ok) return;  // unchecked templates: anything goes outside the range, but no crash / UB
  if (verbose()) {
    std::fprintf(stderr, "%s: float %.9g double %.17g scale %g\n", what, df, dd, scale);
    for (int i = 0; i < 4; ++i) std::fprintf(stderr, "  p[%d] = (%.17g, %.17g)\n", i, p[i].x(), p[i].y());
    std::fprintf(stderr, "  r = %.17g, a0 = %.17g, a1 = %.17g\n", r, a0, a1);
  }
  FUZZ_CHECK(std::isfinite(df), std::string(what) + ": non-finite float result from in-range input");
  // Plus an absolute floor: float squares of lengths below ~1e-19 underflow (FLT_MIN ~ 1.2e-38),
  // so distances that small are resolved only to about sqrt(FLT_MIN).
  FUZZ_CHECK(std::abs(df - dd) <= 64 * kEpsF * scale + 64 * std::sqrt(double(std::numeric_limits<float>::min())),
             std::string(what) + ": float " + str(df) + " vs double " + str(dd) + " (scale " + str(scale) + ")");
}

// ---------------------------------------------------------------------------------------------
// FollowTheLeader<float, Dim>: backbone within 1e-3 L + 64 eps_f scale of the double motion
// (planar, and in space: FollowTheLeader3f vs FollowTheLeader3d).

template <int Dim>
void compare_motions(const Eigen::Matrix<double, Eigen::Dynamic, Dim, Eigen::RowMajor>& chain, int links, double L);

void fuzz_follow_the_leader(FuzzedDataProvider& in) {
  const int links = in.ConsumeIntegralInRange<int>(2, 8);
  double L = double(float(in.ConsumeFloatingPointInRange<double>(1e-2, 1e3)));
  const int k = links + 1 + in.ConsumeIntegralInRange<int>(0, 8);
  double origin = in.ConsumeBool() ? 0.0 : fnum(in, pick_scale(in));
  if (in.ConsumeIntegralInRange<int>(0, 9) == 0) L = double(float(pick_scale(in) * 4));  // 4e9: out of range
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> pd(k, 2);
  pd.row(0) << origin, double(float(origin * 0.5));
  double heading = in.ConsumeFloatingPointInRange<double>(-kPi, kPi);
  for (int i = 1; i < k; ++i) {
    if (i > 1) {
      switch (in.ConsumeIntegralInRange<int>(0, 3)) {
        case 0: break;
        case 1: heading += in.ConsumeBool() ? kPi / 2 : -kPi / 2; break;
        default: heading += in.ConsumeFloatingPointInRange<double>(-kPi / 2, kPi / 2); break;
      }
    }
    double len = L;
    if (i == k - 1 && k - 1 > links && in.ConsumeBool()) len = L * in.ConsumeFloatingPointInRange<double>(1e-3, 1.0);
    pd.row(i) = pd.row(i - 1) + len * Eigen::RowVector2d(std::cos(heading), std::sin(heading));
  }
  compare_motions<2>(pd, links, L);
}

// The same in space: bends about random axes (exactly 90 degrees now and then).
void fuzz_follow_the_leader3(FuzzedDataProvider& in) {
  const int links = in.ConsumeIntegralInRange<int>(2, 8);
  double L = double(float(in.ConsumeFloatingPointInRange<double>(1e-2, 1e3)));
  const int k = links + 1 + in.ConsumeIntegralInRange<int>(0, 8);
  const double origin = in.ConsumeBool() ? 0.0 : fnum(in, pick_scale(in));
  if (in.ConsumeIntegralInRange<int>(0, 9) == 0) L = double(float(pick_scale(in) * 4));  // out of range
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> pd(k, 3);
  pd.row(0) << origin, double(float(origin * 0.5)), double(float(-origin * 0.25));
  const double h = in.ConsumeFloatingPointInRange<double>(-kPi, kPi);
  Eigen::Vector3d d(std::cos(h), std::sin(h), 0.0);
  for (int i = 1; i < k; ++i) {
    if (i > 1) {
      const int kind = in.ConsumeIntegralInRange<int>(0, 3);
      if (kind > 0) {
        const Eigen::Vector3d a = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d e1 = (a - a.dot(d) * d).normalized(), e2 = d.cross(e1);
        const double phi = in.ConsumeFloatingPointInRange<double>(-kPi, kPi);
        const double t = kind == 1 ? kPi / 2 : in.ConsumeFloatingPointInRange<double>(0, kPi / 2);
        d = (std::cos(t) * d + std::sin(t) * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
      }
    }
    double len = L;
    if (i == k - 1 && k - 1 > links && in.ConsumeBool()) len = L * in.ConsumeFloatingPointInRange<double>(1e-3, 1.0);
    pd.row(i) = pd.row(i - 1) + len * d.transpose();
  }
  compare_motions<3>(pd, links, L);
}

template <int Dim>
void compare_motions(const Eigen::Matrix<double, Eigen::Dynamic, Dim, Eigen::RowMajor>& chain, int links, double L) {
  using Mf = hrmplan::FollowTheLeader<float, Dim>;
  using Md = hrmplan::FollowTheLeader<double, Dim>;
  const int k = int(chain.rows());
  const typename Mf::Points pf = chain.template cast<float>();
  const typename Md::Points pd = pf.template cast<double>();  // the double motion on exactly the float chain
  const bool range_ok = in_range(L) && (pd.cwiseAbs().maxCoeff() <= kRangeF) && pd.allFinite();
  std::optional<Mf> mf;
  const bool accepted = FUZZ_TRY(mf.emplace(pf, links, float(L)));
  if (!range_ok) {
    FUZZ_CHECK(!accepted, "FollowTheLeaderf accepted a chain beyond the float range (|x| <= 1e9): L " + str(L) + ", max |x| " +
                              str(pd.cwiseAbs().maxCoeff()));
    return;
  }
  if (!accepted) return;  // e.g. float rounding broke the 1e-6 node spacing: a clear rejection
  // The double motion admits the same chain with the float spacing slack (any spacing).
  std::optional<Md> md;
  if (!FUZZ_TRY(md.emplace(pd, links, L, hrmplan::NodeSpacing::any))) return;
  const double scale = std::max(L, pd.cwiseAbs().maxCoeff());
  const bool near_right_angle =
      md->node_deflections().size() > 0 && md->node_deflections().cwiseAbs().maxCoeff() > kPi / 2 - 1e-3;
  const double total = double(mf->length());
  FUZZ_CHECK(std::isfinite(total) && std::abs(total - md->length()) <= 64 * kEpsF * scale * k,
             "length: float " + str(total) + " vs double " + str(md->length()));
  for (int i = 0; i <= 4; ++i) {
    const float s = float(total * i / 4.0);
    typename Mf::Points bf;
    if (!FUZZ_TRY(bf = mf->backbone(s))) continue;
    typename Md::Points bd;
    if (!FUZZ_TRY(bd = md->backbone(std::min(double(s), md->length())))) continue;
    FUZZ_CHECK(bf.allFinite(), "FollowTheLeaderf: non-finite backbone");
    // Within a hair of 90 degrees the trailing end's root is tangential: float and double
    // rounding of the same chain may pick roots on either side of the node, so their backbones
    // differ by a good part of a link. Only finiteness is checked there.
    if (near_right_angle) continue;
    // The accuracy follow_the_leader.hpp states ("Conditioning"): rounding, the spacing slack and
    // a node passage that float and double resolve on either side move a point by their size
    // times the product of the gains 1/cos(link, trailing segment) from the tip back to it. At a
    // corner of exactly 90 degrees the trailing end is a near-tangent root: its position is
    // sqrt-conditioned, so float rounding of the chain moves it by ~sqrt(eps scale L).
    const auto pos = md->positions(std::min(double(s), md->length()));
    const double rounding = 64 * kEpsF * scale * links + 1e-5 * L;
    double gain = 1;
    for (int j = links; j >= 0; --j) {
      if (j < links) {
        const double c = std::abs((bd.row(j + 1) - bd.row(j)).normalized().dot(md->direction(pos[std::size_t(j)].segment).transpose()));
        gain = std::min(gain / std::max(c, 1e-300), 1e300);
      }
      const double err = (bf.row(j).template cast<double>() - bd.row(j)).cwiseAbs().maxCoeff();
      if (verbose()) std::fprintf(stderr, "ftl%d s %g point %d err %g gain %g (L %g scale %g)\n", Dim, double(s), j, err, gain, L, scale);
      FUZZ_CHECK(err <= 1e-3 * L + rounding * gain + 8 * links * std::sqrt(kEpsF * scale * L),
                 "FollowTheLeaderf backbone point " + std::to_string(j) + " off the double one by " + str(err) + " (gain " + str(gain) +
                     "), L = " + str(L) + " at s = " + str(s));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// CornerEnvelope<float> and envelope_batch: points and incursion within 4e-6 (L + d_w), areas
// within 1e-5 relative (+ 1e-6 (L + d_w)^2) of double; batch == scalar exactly.

void fuzz_envelope(FuzzedDataProvider& in) {
  double alpha = double(float(in.ConsumeFloatingPointInRange<double>(0, kPi / 2)));
  if (in.ConsumeIntegralInRange<int>(0, 5) == 0) alpha = double(float(in.ConsumeIntegralInRange<int>(0, 4) * kPi / 8));
  double L = double(float(in.ConsumeFloatingPointInRange<double>(1e-3, 1e4)));
  double d = double(float(L * in.ConsumeFloatingPointInRange<double>(0, 2)));
  const int bad = in.ConsumeIntegralInRange<int>(0, 9);
  if (bad == 0) alpha = double(float(pick_scale(in) * 2));  // above pi/2
  if (bad == 1) L = double(float(pick_scale(in) * 4));      // up to 4e9: beyond the float range
  if (bad == 2) d = -d;
  if (bad == 3) L = std::numeric_limits<double>::quiet_NaN();
  if (bad == 4) d = double(float(3e9));
  std::optional<hrmplan::CornerEnvelopef> cf;
  const bool accepted = FUZZ_TRY(cf.emplace(float(alpha), float(L), float(d)));
  const bool valid = alpha >= 0 && alpha <= double(float(kPi / 2)) && in_range(L) && L > 0 && in_range(d) && d >= 0;
  if (!valid) {
    FUZZ_CHECK(!accepted, "CornerEnvelopef accepted alpha " + str(alpha) + ", L " + str(L) + ", d_w " + str(d));
    return;
  }
  FUZZ_CHECK(accepted, "CornerEnvelopef rejected valid input alpha " + str(alpha) + ", L " + str(L) + ", d_w " + str(d));
  const hrmplan::CornerEnveloped cd(std::min(alpha, kPi / 2), L, d);
  const double scale = L + d, tol = 4e-6 * scale;
  auto close = [&](const hrmplan::Vec2<float>& a, const hrmplan::Vec2<double>& b, const char* what, double t) {
    FUZZ_CHECK(a.allFinite(), std::string(what) + ": non-finite float point");
    const double e = (a.cast<double>() - b).cwiseAbs().maxCoeff();
    FUZZ_CHECK(e <= tol, std::string(what) + "(" + str(t) + ") float off double by " + str(e) + " (alpha " + str(alpha) + ", L " +
                             str(L) + ", d_w " + str(d) + ")");
  };
  Eigen::Array<float, Eigen::Dynamic, 1> ts(9);
  for (int i = 0; i < ts.size(); ++i) ts[i] = i < 2 ? float(i) : float(in.ConsumeProbability<double>());
  for (int i = 0; i < ts.size(); ++i) {
    close(cf->e1(ts[i]), cd.e1(double(ts[i])), "e1", ts[i]);
    // E2 near the trim point moves fast with theta* (sqrt-conditioned): compare where the double
    // trim agrees; the exact trim angle is checked separately.
    close(cf->e2(ts[i]), cd.e2(double(ts[i])), "e2", ts[i]);
  }
  FUZZ_CHECK(std::abs(double(cf->max_incursion()) - cd.max_incursion()) <= tol, "max_incursion: float " + str(cf->max_incursion()) +
                                                                                   " vs double " + str(cd.max_incursion()));
  const double af = cf->area(), ad = cd.area(), cf_a = cf->centreline_area(), cd_a = cd.centreline_area();
  FUZZ_CHECK(std::isfinite(af) && std::isfinite(cf_a), "non-finite float area");
  FUZZ_CHECK(std::abs(af - ad) <= 1e-5 * ad + 1e-6 * scale * scale, "area: float " + str(af) + " vs double " + str(ad));
  FUZZ_CHECK(std::abs(cf_a - cd_a) <= 1e-5 * cd_a + 1e-6 * scale * scale,
             "centreline_area: float " + str(cf_a) + " vs double " + str(cd_a));
  // The vectorised kernels equal the scalar calls bit for bit (no FMA contraction by default).
  const auto e1s = hrmplan::sample_envelope<float>(*cf, ts, false);
  const auto e2s = hrmplan::sample_envelope<float>(*cf, ts, true);
  for (int i = 0; i < ts.size(); ++i) {
    const auto a = cf->e1(ts[i]), b = cf->e2(ts[i]);
    FUZZ_CHECK(e1s(i, 0) == a.x() && e1s(i, 1) == a.y(), "sample_envelope E1 != e1() at t = " + str(ts[i]));
    FUZZ_CHECK(e2s(i, 0) == b.x() && e2s(i, 1) == b.y(), "sample_envelope E2 != e2() at t = " + str(ts[i]));
  }
}

// ---------------------------------------------------------------------------------------------
// Hrm<float>: backbone / tip position within 2e-5 of the arm length (n d_l), rotation and
// Jacobian entries within 2e-5 (scaled); backbone(joints_from_backbone(P)) within 1e-3 d_l.

void fuzz_hrm(FuzzedDataProvider& in) {
  static const hrmplan::Hrmf armf = hrmplan::Hrmf::paper();
  static const hrmplan::Hrmd armd = hrmplan::Hrmd::paper();
  const int dof = armf.num_joints();
  hrmplan::Hrmf::JointVector qf(dof);
  const int mode = in.ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < dof; ++i) {
    if (mode == 0) qf[i] = float(in.ConsumeFloatingPointInRange<double>(-kPi, kPi));
    else if (mode == 1) qf[i] = float(in.ConsumeIntegralInRange<int>(-2, 2) * kPi / 2);
    else if (mode == 2) qf[i] = float(in.ConsumeFloatingPointInRange<double>(-0.8, 0.8));
    else qf[i] = float(fnum(in, 10.0));
  }
  const hrmplan::Hrmd::JointVector qd = qf.cast<double>();
  hrmplan::Hrmf::Points bf;
  const bool accepted = FUZZ_TRY(bf = armf.backbone(qf));
  if (!qd.allFinite()) {
    FUZZ_CHECK(!accepted, "Hrmf accepted non-finite joint angles");
    return;
  }
  FUZZ_CHECK(accepted, "Hrmf rejected finite joint angles");
  const double reach = armd.link_length() * armd.universal_joints() + armd.tip_offset();
  const auto bd = armd.backbone(qd);
  FUZZ_CHECK(bf.allFinite(), "Hrmf: non-finite backbone");
  // Angles beyond a few pi lose float resolution in the argument itself: scale the tolerance.
  const double amax = std::max(1.0, qd.cwiseAbs().maxCoeff());
  const double ptol = 2e-5 * reach * amax;
  const double eb = (bf.cast<double>() - bd).cwiseAbs().maxCoeff();
  FUZZ_CHECK(eb <= ptol, "Hrmf backbone off double by " + str(eb));
  const auto Tf = armf.tip_pose(qf);
  const auto Td = armd.tip_pose(qd);
  FUZZ_CHECK(Tf.allFinite(), "Hrmf: non-finite tip pose");
  FUZZ_CHECK((Tf.topLeftCorner<3, 3>().cast<double>() - Td.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff() <= 2e-5 * amax * dof,
             "Hrmf tip rotation off double");
  FUZZ_CHECK((Tf.topRightCorner<3, 1>().cast<double>() - Td.topRightCorner<3, 1>()).cwiseAbs().maxCoeff() <= ptol,
             "Hrmf tip position off double");
  const auto Jf = armf.space_jacobian(qf);
  const auto Jd = armd.space_jacobian(qd);
  FUZZ_CHECK(Jf.allFinite(), "Hrmf: non-finite Jacobian");
  const double ej = (Jf.cast<double>() - Jd).cwiseAbs().maxCoeff();
  FUZZ_CHECK(ej <= ptol, "Hrmf space Jacobian off double by " + str(ej));
  // Inverse in float: the round trip reproduces the float backbone (gimbal lock may pick other angles).
  hrmplan::Hrmf::JointVector q2;
  if (!FUZZ_TRY(q2 = armf.joints_from_backbone(bf))) {
    // Rounding the backbone to float can break the 1e-4 relative link spacing only far from home.
    FUZZ_CHECK(amax > 4, "Hrmf::joints_from_backbone rejected its own float backbone");
    return;
  }
  FUZZ_CHECK(q2.allFinite(), "Hrmf::joints_from_backbone: non-finite joints");
  const double er = (armf.backbone(q2) - bf).cwiseAbs().maxCoeff();
  FUZZ_CHECK(er <= 1e-3 * armd.link_length(), "Hrmf backbone(joints_from_backbone(P)) off P by " + str(er));
}

// ---------------------------------------------------------------------------------------------
// CableKinematics<float>: lengths within 64 eps_f (rho + h) per crossed joint, Jacobian within
// 1e-3 (rho + h) (a central cable's derivative is sqrt-conditioned near zero bend), inverse
// from its own lengths back to the angles within 2e-3 rad for |q| <= 0.6.

void fuzz_cables(FuzzedDataProvider& in) {
  static const hrmplan::CableKinematicsf paperf(hrmplan::CableLayout::paper(), 8);
  static const hrmplan::CableKinematicsd paperd(hrmplan::CableLayout::paper(), 8);
  if (in.ConsumeIntegralInRange<int>(0, 5) == 0) {
    // Out-of-range layouts must be rejected for float (their squares overflow float).
    const double rho = double(float(in.ConsumeBool() ? 20.0 : fnum(in, 1e10)));
    const double h = double(float(in.ConsumeBool() ? 20.0 : fnum(in, 1e10)));
    std::optional<hrmplan::CableKinematicsf> ck;
    const bool accepted = FUZZ_TRY(ck.emplace(hrmplan::CableLayout(rho, h, {0.0, 2.0, 4.0}, {0, 1, 1}), 2));
    const bool valid = in_range(rho) && in_range(h) && rho > 0 && h > 0;
    if (!valid) FUZZ_CHECK(!accepted, "CableKinematicsf accepted rho " + str(rho) + ", h " + str(h));
    if (!accepted) return;
    hrmplan::CableKinematicsf::Vector q = hrmplan::CableKinematicsf::Vector::Constant(4, 0.3f);
    hrmplan::CableKinematicsf::Vector len;
    FUZZ_NOTHROW(len = ck->lengths(q));
    FUZZ_CHECK(len.allFinite(), "CableKinematicsf: non-finite lengths from an accepted layout (rho " + str(rho) + ", h " + str(h) + ")");
    return;
  }
  const int dof = paperf.dof();
  hrmplan::CableKinematicsf::Vector qf(dof);
  const bool small = in.ConsumeBool();
  for (int i = 0; i < dof; ++i)
    qf[i] = float(small ? in.ConsumeFloatingPointInRange<double>(-0.6, 0.6) : fnum(in, kPi));
  // Compared only where eq. (4) is physical: every joint's bend acos(cos q_M cos q_N) below
  // max_bend_angle() (90 degrees here). Beyond it a crossing can pass through length 0, where the
  // derivative is undefined and float and double differ (README finding 8).
  for (int k = 0; k < dof / 2; ++k)
    if (std::isfinite(qf[2 * k]) && std::isfinite(qf[2 * k + 1]) &&
        std::acos(std::cos(double(qf[2 * k])) * std::cos(double(qf[2 * k + 1]))) >= paperd.layout().max_bend_angle() * 0.95)
      return;
  const hrmplan::CableKinematicsd::Vector qd = qf.cast<double>();
  hrmplan::CableKinematicsf::Vector lf;
  const bool accepted = FUZZ_TRY(lf = paperf.lengths(qf));
  if (!qd.allFinite()) {
    FUZZ_CHECK(!accepted, "CableKinematicsf accepted non-finite angles");
    return;
  }
  FUZZ_CHECK(accepted, "CableKinematicsf rejected finite angles");
  const auto ld = paperd.lengths(qd);
  const double rh = paperd.layout().rho + paperd.layout().h;
  const double amax = std::max(1.0, qd.cwiseAbs().maxCoeff());
  FUZZ_CHECK(lf.allFinite(), "CableKinematicsf: non-finite lengths");
  const double el = (lf.cast<double>() - ld).cwiseAbs().maxCoeff();
  FUZZ_CHECK(el <= 64 * kEpsF * rh * 8 * amax, "CableKinematicsf lengths off double by " + str(el));
  hrmplan::CableKinematicsf::Matrix Jf(paperf.cables(), dof);
  hrmplan::CableKinematicsd::Matrix Jd(paperd.cables(), dof);
  FUZZ_NOTHROW(paperf.jacobian(qf, Jf));
  paperd.jacobian(qd, Jd);
  FUZZ_CHECK(Jf.allFinite(), "CableKinematicsf: non-finite Jacobian");
  const double ej = (Jf.cast<double>() - Jd).cwiseAbs().maxCoeff();
  FUZZ_CHECK(ej <= 1e-3 * rh * amax, "CableKinematicsf Jacobian off double by " + str(ej));
  if (!small) return;
  hrmplan::CableKinematicsf::Vector sol = hrmplan::CableKinematicsf::Vector::Zero(dof);
  hrmplan::CableInverseOptions opt;
  opt.max_iterations = 40;
  hrmplan::CableInverseReportf rep;
  FUZZ_NOTHROW(rep = paperf.joints_from_lengths(lf, sol, opt));
  FUZZ_CHECK(sol.allFinite() && std::isfinite(rep.residual_norm), "CableKinematicsf inverse: non-finite");
  if (rep.converged) {
    const double eq = (sol.cast<double>() - qd).cwiseAbs().maxCoeff();
    FUZZ_CHECK(eq <= 2e-3, "CableKinematicsf inverse converged " + str(eq) + " rad away from the angles");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange<int>(0, 4)) {
    case 0: fuzz_distance(in); break;
    case 1:
      fuzz_follow_the_leader(in);
      // The 3-D motion from the bytes the planar case left (planar inputs decode as before).
      if (in.remaining_bytes() > 0 && in.ConsumeBool()) fuzz_follow_the_leader3(in);
      break;
    case 2: fuzz_envelope(in); break;
    case 3: fuzz_hrm(in); break;
    default: fuzz_cables(in); break;
  }
  return 0;
}
