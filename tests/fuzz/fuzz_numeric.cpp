// Fuzzes the public geometry and kinematics entry points with arbitrary numbers: the exact planar
// distances (geometry/distance2d.hpp), FollowTheLeader, predict_nodes (eq. 15), CableKinematics
// lengths / Jacobian / inverse and Hrm forward kinematics / joints_from_backbone.
//
// Numbers come in three flavours so that the fuzzer reaches both the degenerate cases (coincident
// points, collinear segments, zero-length edges, deflections of exactly 0 and 90 degrees) and the
// extremes: small integers times a scale, uniform values, and raw doubles including 0, -0,
// denormals, huge values, NaN and infinities.
//
// Contract checked: non-finite input is rejected with hrmplan::InvalidArgument where the entry
// point validates (the distance templates do not validate: NaN in, NaN out is allowed there);
// finite input within the documented range (|value| <= kRange) gives finite results that satisfy
// each function's invariant, checked against brute-force sampling.
#include "fuzz_common.hpp"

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
#include <vector>

namespace {

using V2 = Eigen::Vector2d;
using hrmplan::Closest2;

// The range of coordinates for which the exact distances promise finite results
// (geometry/distance2d.hpp, "Valid range").
constexpr double kRange = 1e75;

double number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: return in.ConsumeIntegralInRange<int>(-4, 4) * 0.5;  // exact degeneracies
    case 1: return in.ConsumeFloatingPointInRange<double>(-1000.0, 1000.0);
    case 2: {
      static const double special[] = {0.0, -0.0, 1e-300, 4.9e-324, 1e-12, 1e12, 1e75, -1e75, 1e150, 1e300,
                                       std::numeric_limits<double>::max(),
                                       std::numeric_limits<double>::quiet_NaN(),
                                       std::numeric_limits<double>::infinity(),
                                       -std::numeric_limits<double>::infinity()};
      return special[in.ConsumeIntegralInRange<std::size_t>(0, sizeof special / sizeof special[0] - 1)];
    }
    default: return in.ConsumeFloatingPoint<double>();
  }
}

V2 point(FuzzedDataProvider& in) {
  const double x = number(in);
  return {x, number(in)};
}

bool in_range(double v) { return std::isfinite(v) && std::abs(v) <= kRange; }
bool in_range(const V2& v) { return in_range(v.x()) && in_range(v.y()); }

std::string str(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// distance2d

V2 seg_at(const V2& a, const V2& b, double t) { return a + t * (b - a); }

void check_witness_distance(const Closest2<double>& c, double scale, const char* what) {
  FUZZ_CHECK(std::isfinite(c.distance) && c.on_first.allFinite() && c.on_second.allFinite(),
             std::string(what) + ": non-finite result from finite input");
  FUZZ_CHECK(c.distance >= 0, std::string(what) + ": negative distance");
  FUZZ_CHECK(std::abs((c.on_first - c.on_second).norm() - c.distance) <= 1e-9 * scale,
             std::string(what) + ": witnesses are not `distance` apart: " + str((c.on_first - c.on_second).norm()) +
                 " vs " + str(c.distance));
}

void fuzz_distance(FuzzedDataProvider& in) {
  const int which = in.ConsumeIntegralInRange<int>(0, 4);
  const V2 a = point(in), b = point(in), c = point(in), d = point(in);
  const double r = number(in), s0 = number(in), s1 = number(in);
  const bool finite = in_range(a) && in_range(b) && in_range(c) && in_range(d) && in_range(r) && in_range(s0) &&
                      in_range(s1);
  const double scale = std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff(),
                                 d.cwiseAbs().maxCoeff(), std::abs(r)});
  const double tol = 1e-9 * scale;
  constexpr int N = 64;
  switch (which) {
    case 0: {  // point_segment
      const auto res = hrmplan::point_segment(a, b, c);
      if (!finite) return;
      check_witness_distance(res, scale, "point_segment");
      FUZZ_CHECK(hrmplan::point_segment(res.on_second, b, c).distance <= tol, "witness not on the segment");
      for (int i = 0; i <= N; ++i)
        FUZZ_CHECK((a - seg_at(b, c, double(i) / N)).norm() >= res.distance - tol, "a segment point is closer");
      break;
    }
    case 1: {  // segment_segment
      const auto res = hrmplan::segment_segment(a, b, c, d);
      if (!finite) return;
      check_witness_distance(res, scale, "segment_segment");
      FUZZ_CHECK(hrmplan::point_segment(res.on_first, a, b).distance <= tol, "first witness not on [a, b]");
      FUZZ_CHECK(hrmplan::point_segment(res.on_second, c, d).distance <= tol, "second witness not on [c, d]");
      for (int i = 0; i <= N; ++i) {
        const double t = double(i) / N;
        FUZZ_CHECK(hrmplan::point_segment(seg_at(a, b, t), c, d).distance >= res.distance - tol,
                   "a pair of segment points is closer than segment_segment");
      }
      FUZZ_CHECK(hrmplan::segments_intersect(a, b, c, d) == (res.distance == 0.0) || res.distance <= tol,
                 "segments_intersect disagrees with segment_segment");
      break;
    }
    case 2: {  // segment_disc
      const auto res = hrmplan::segment_disc(a, b, c, r);
      if (!finite || !(r > 0)) return;
      FUZZ_CHECK(std::isfinite(res.distance) && res.on_first.allFinite() && res.on_second.allFinite(),
                 "segment_disc: non-finite result from finite input");
      for (int i = 0; i <= N; ++i)
        FUZZ_CHECK((seg_at(a, b, double(i) / N) - c).norm() - r >= res.distance - tol, "segment_disc: not the minimum");
      break;
    }
    case 3: {  // point_polygon / segment_polygon on a triangle or quadrilateral
      hrmplan::PointsN2<double> poly(in.ConsumeBool() ? 3 : 4, 2);
      poly.row(0) = b.transpose();
      poly.row(1) = c.transpose();
      poly.row(2) = d.transpose();
      if (poly.rows() == 4) poly.row(3) << s0, s1;
      const auto pp = hrmplan::point_polygon<double>(a, poly);
      const auto sp = hrmplan::segment_polygon<double>(a, V2(r, s0), poly);
      if (!finite) return;
      FUZZ_CHECK(std::isfinite(pp.distance) && pp.on_second.allFinite(), "point_polygon: non-finite result");
      FUZZ_CHECK(std::isfinite(sp.distance) && sp.distance >= 0, "segment_polygon: non-finite or negative result");
      FUZZ_CHECK(sp.distance <= std::abs(pp.distance) + tol, "segment_polygon above its end point's distance");
      break;
    }
    default: {  // point_arc / segment_arc
      const double radius = std::abs(r);
      const auto arc = hrmplan::ArcGeometry<double>::from_angles(c, radius, s0, s1);
      const auto pa = hrmplan::point_arc(a, arc);
      const auto sa = hrmplan::segment_arc(a, b, arc);
      if (!finite || !(radius > 0) || std::abs(s0) > 1e6 || std::abs(s1) > 1e6) return;
      FUZZ_CHECK(arc.span >= 0 && arc.span <= 2 * M_PI, "arc span outside [0, 2 pi]: " + str(arc.span));
      check_witness_distance(pa, scale, "point_arc");
      check_witness_distance(sa, scale, "segment_arc");
      // Against dense samples of the arc (point_arc) and of the segment (segment_arc). Both
      // functions are 1-Lipschitz, so the sampled minimum is within half a sample spacing.
      const int M = 256;
      double arc_min = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= M; ++i) arc_min = std::min(arc_min, (a - arc.point_at(arc.span * i / M)).norm());
      const double arc_gap = 0.5 * radius * arc.span / M;
      FUZZ_CHECK(pa.distance <= arc_min + tol, "point_arc above an arc sample: " + str(pa.distance) + " > " + str(arc_min));
      FUZZ_CHECK(pa.distance >= arc_min - arc_gap - tol, "point_arc below every arc sample");
      double seg_min = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= M; ++i) seg_min = std::min(seg_min, hrmplan::point_arc(seg_at(a, b, double(i) / M), arc).distance);
      const double seg_gap = 0.5 * (b - a).norm() / M;
      FUZZ_CHECK(sa.distance <= seg_min + tol, "segment_arc above a segment sample: " + str(sa.distance) + " > " + str(seg_min));
      FUZZ_CHECK(sa.distance >= seg_min - seg_gap - tol, "segment_arc below every segment sample");
      break;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// FollowTheLeader

void check_motion(const hrmplan::FollowTheLeaderd& ftl, FuzzedDataProvider& in) {
  const double L = ftl.link_length(), total = ftl.length();
  FUZZ_CHECK(std::isfinite(total) && total >= 0, "length() not finite");
  const double scale = std::max(L, ftl.path().cwiseAbs().maxCoeff());
  for (int i = 0; i < 4; ++i) {
    double s = in.ConsumeProbability<double>() * total;
    if (i == 0) s = 0;
    if (i == 1) s = total;
    hrmplan::FollowTheLeaderd::Points bb;
    hrmplan::FollowTheLeaderd::Vector3 base;
    hrmplan::FollowTheLeaderd::VectorX q;
    if (!FUZZ_TRY(ftl.state(s, bb, base, q))) continue;
    FUZZ_CHECK(bb.allFinite() && base.allFinite() && q.allFinite(), "non-finite motion state");
    for (Eigen::Index k = 0; k + 1 < bb.rows(); ++k) {
      const double len = (bb.row(k + 1) - bb.row(k)).norm();
      // Documented slack: node spacings are L within 1e-6 relative and each backbone point
      // inherits its successor's offset, so the base point may be taken as path[0] up to
      // (links + 1) 1e-6 L short (FollowTheLeader::search_behind).
      FUZZ_CHECK(std::abs(len - L) <= (ftl.links() + 1) * 1e-6 * L + 1e-12 * scale,
                 "link " + std::to_string(k) + " is " + str(len) + " long, L = " + str(L) + " at s = " + str(s));
    }
    for (Eigen::Index k = 0; k < q.size(); ++k) FUZZ_CHECK(q[k] > -M_PI && q[k] <= M_PI, "joint outside (-pi, pi]");
    // The batch and the single call agree exactly.
    hrmplan::FollowTheLeaderd::VectorX sv(1);
    sv[0] = s;
    const auto rows = ftl.backbones(sv);
    for (Eigen::Index k = 0; k < bb.rows(); ++k)
      FUZZ_CHECK(rows(0, 2 * k) == bb(k, 0) && rows(0, 2 * k + 1) == bb(k, 1), "backbones() != state()");
  }
}

void fuzz_follow_the_leader(FuzzedDataProvider& in) {
  const int links = in.ConsumeIntegralInRange<int>(in.ConsumeBool() ? -1 : 2, 10);
  const double L = in.ConsumeBool() ? in.ConsumeFloatingPointInRange<double>(1e-6, 1e6) : number(in);
  hrmplan::FollowTheLeaderd::Points path;
  if (in.ConsumeBool()) {
    // Raw points: mostly rejected, must never misbehave.
    const int k = in.ConsumeIntegralInRange<int>(0, 16);
    path.resize(k, 2);
    for (int i = 0; i < k; ++i) path.row(i) = point(in).transpose();
    hrmplan::FollowTheLeaderd::check_path(path, links, L);
  } else {
    // A chain built from angles: valid by construction when every turn is within +-90 degrees.
    const int extra = in.ConsumeIntegralInRange<int>(0, 12);
    const int k = std::max(links, 2) + 1 + extra;
    path.resize(k, 2);
    path.row(0) = V2(in.ConsumeFloatingPointInRange<double>(-1e4, 1e4), in.ConsumeFloatingPointInRange<double>(-1e4, 1e4)).transpose();
    double heading = in.ConsumeFloatingPointInRange<double>(-M_PI, M_PI);
    for (int i = 1; i < k; ++i) {
      double turn;
      switch (in.ConsumeIntegralInRange<int>(0, 3)) {
        case 0: turn = 0.0; break;
        case 1: turn = in.ConsumeBool() ? M_PI / 2 : -M_PI / 2; break;  // exactly the limit
        case 2: turn = in.ConsumeFloatingPointInRange<double>(-M_PI / 2, M_PI / 2); break;
        default: turn = in.ConsumeFloatingPointInRange<double>(-M_PI, M_PI); break;
      }
      if (i > 1) heading += turn;
      double len = L;
      if (i == k - 1 && k - 1 > links && in.ConsumeBool()) len = L * in.ConsumeFloatingPointInRange<double>(1e-9, 1.0);
      path.row(i) = path.row(i - 1) + len * Eigen::RowVector2d(std::cos(heading), std::sin(heading));
    }
  }
  std::optional<hrmplan::FollowTheLeaderd> ftl;
  if (!FUZZ_TRY(ftl.emplace(path, links, L))) return;
  check_motion(*ftl, in);
}

// ---------------------------------------------------------------------------------------------
// predict_nodes (eq. 15)

void fuzz_prediction(FuzzedDataProvider& in) {
  const int m = in.ConsumeIntegralInRange<int>(0, 10);
  hrmplan::PointsN2<double> ref(m, 2);
  for (int i = 0; i < m; ++i) ref.row(i) = point(in).transpose();
  const V2 prev = in.ConsumeBool() && m > 0 ? V2(ref.row(0).transpose()) : point(in);
  const V2 target = point(in);
  const double L = in.ConsumeBool() ? in.ConsumeFloatingPointInRange<double>(1e-3, 1e3) : number(in);
  const int count = in.ConsumeIntegralInRange<int>(-1, 8);
  std::optional<double> s_prev;
  if (in.ConsumeBool()) s_prev = in.ConsumeBool() ? 0.0 : number(in);
  const auto rule = in.ConsumeBool() ? hrmplan::PredictionRule::first_beyond : hrmplan::PredictionRule::nearest_target;
  if (std::getenv("HRMPLAN_FUZZ_VERBOSE")) {
    std::fprintf(stderr, "predict_nodes: reference (%d rows)\n", m);
    for (int i = 0; i < m; ++i) std::fprintf(stderr, "  %.17g %.17g\n", ref(i, 0), ref(i, 1));
    std::fprintf(stderr, "previous %.17g %.17g target %.17g %.17g L %.17g count %d s_prev %s %.17g rule %d\n", prev.x(),
                 prev.y(), target.x(), target.y(), L, count, s_prev ? "yes" : "no", s_prev ? *s_prev : 0.0, int(rule));
  }
  hrmplan::NodePredictiond res;
  if (!FUZZ_TRY(res = hrmplan::predict_nodes<double>(ref, prev, target, L, count, s_prev, rule))) return;
  FUZZ_CHECK(res.nodes.rows() == res.s.size() && res.nodes.rows() <= count, "node and s counts disagree");
  FUZZ_CHECK(res.nodes.allFinite() && res.s.allFinite(), "non-finite nodes from accepted input");
  const double total = hrmplan::polyline_length<double>(ref);
  const double scale = std::max({L, ref.cwiseAbs().maxCoeff(), prev.cwiseAbs().maxCoeff()});
  V2 before = prev;
  for (Eigen::Index i = 0; i < res.nodes.rows(); ++i) {
    const V2 g = res.nodes.row(i).transpose();
    const double d = (g - before).norm();
    const bool last_end = (i + 1 == res.nodes.rows()) && res.status == hrmplan::PredictionStatus::reached_end;
    if (last_end) {
      // A link below the coordinates' resolution (numeric_range.hpp) may end on its predecessor.
      FUZZ_CHECK((d > 0 || L <= 1e-12 * scale) && d <= L * (1 + 1e-9) + 1e-12 * scale, "end node not within (0, L]: " + str(d));
    } else {
      FUZZ_CHECK(std::abs(d - L) <= 1e-9 * L + 1e-12 * scale,
                 "node " + std::to_string(i) + " is " + str(d) + " from its predecessor, L = " + str(L));
    }
    FUZZ_CHECK(res.s[i] >= -1e-12 * scale && res.s[i] <= total + 1e-9 * scale, "s outside the reference");
    // Non-decreasing: s is resolved only to rounding of the total length (numeric_range.hpp).
    FUZZ_CHECK(i == 0 || res.s[i] >= res.s[i - 1], "s decreasing");
    const V2 on = hrmplan::polyline_point_at<double>(ref, res.s[i]);
    FUZZ_CHECK((on - g).norm() <= 1e-9 * scale, "node is not the reference point at its s");
    before = g;
  }
}

// ---------------------------------------------------------------------------------------------
// Cable kinematics

void fuzz_cables(FuzzedDataProvider& in) {
  static const hrmplan::CableKinematicsd paper(hrmplan::CableLayout::paper(), 8);
  std::optional<hrmplan::CableKinematicsd> custom;
  const hrmplan::CableKinematicsd* ck = &paper;
  if (in.ConsumeBool()) {
    const int n = in.ConsumeIntegralInRange<int>(0, 4);
    const int m = in.ConsumeIntegralInRange<int>(0, 6);
    std::vector<double> angles;
    std::vector<int> ends;
    for (int c = 0; c < m; ++c) {
      angles.push_back(in.ConsumeBool() ? c * 2.0 * M_PI / 6 : number(in));
      ends.push_back(in.ConsumeIntegralInRange<int>(-1, 4));
    }
    const double rho = in.ConsumeBool() ? 20.0 : number(in), h = in.ConsumeBool() ? 20.0 : number(in);
    if (!FUZZ_TRY(custom.emplace(hrmplan::CableLayout(rho, h, angles, ends), n))) return;
    ck = &*custom;
  }
  const int dof = ck->dof(), m = ck->cables();
  hrmplan::CableKinematicsd::Vector q(in.ConsumeBool() ? dof : in.ConsumeIntegralInRange<int>(0, dof + 1));
  const bool small = in.ConsumeBool();
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = small ? in.ConsumeFloatingPointInRange<double>(-0.6, 0.6) : number(in);
  const double scale = std::max({1.0, ck->layout().rho, ck->layout().h});
  if (std::getenv("HRMPLAN_FUZZ_VERBOSE")) {
    std::fprintf(stderr, "cables: rho %.17g h %.17g, %d cables, %d joints; q =", ck->layout().rho, ck->layout().h, m,
                 ck->universal_joints());
    for (Eigen::Index i = 0; i < q.size(); ++i) std::fprintf(stderr, " %.17g", q[i]);
    std::fprintf(stderr, "\n  holes:");
    for (int c = 0; c < m; ++c)
      std::fprintf(stderr, " (%.17g, end %d)", ck->layout().hole_angles[std::size_t(c)], ck->layout().end_joint[std::size_t(c)]);
    std::fprintf(stderr, "\n");
    if (q.size() == dof && q.allFinite()) {
      const auto l = ck->lengths(q);
      for (Eigen::Index c = 0; c < l.size(); ++c) std::fprintf(stderr, "  L[%ld] = %.17g\n", long(c), l[c]);
    }
  }
  hrmplan::CableKinematicsd::Vector len;
  if (!FUZZ_TRY(len = ck->lengths(q))) return;
  // Accepted: the right size, every angle finite. Lengths are distances between holes.
  FUZZ_CHECK(len.size() == m && len.allFinite() && (len.array() >= 0).all(), "bad lengths from finite angles");
  hrmplan::CableKinematicsd::Matrix J(m, dof);
  FUZZ_NOTHROW(ck->jacobian(q, J));
  FUZZ_CHECK(J.allFinite(), "non-finite Jacobian from finite angles");
  // Inverse: from its own lengths (converges inside the documented range) or arbitrary targets.
  hrmplan::CableKinematicsd::Vector target = len;
  if (!small && in.ConsumeBool())
    for (Eigen::Index c = 0; c < m; ++c) target[c] = std::abs(number(in));
  hrmplan::CableKinematicsd::Vector sol = hrmplan::CableKinematicsd::Vector::Zero(dof);
  hrmplan::CableInverseReportd rep;
  hrmplan::CableInverseOptions opt;
  opt.max_iterations = 30;
  if (!FUZZ_TRY(rep = ck->joints_from_lengths(target, sol, opt))) return;
  FUZZ_CHECK(sol.allFinite() && std::isfinite(rep.residual_norm), "non-finite inverse from finite lengths");
  if (rep.converged) {
    const auto back = ck->lengths(sol);
    FUZZ_CHECK((back - target).norm() <= rep.residual_norm * (1 + 1e-9) + 1e-12 * scale, "reported residual is wrong");
  }
}

// ---------------------------------------------------------------------------------------------
// Hrm forward kinematics and the backbone inverse

void fuzz_hrm(FuzzedDataProvider& in) {
  static const hrmplan::Hrmd arm = hrmplan::Hrmd::paper();
  const int dof = arm.num_joints();
  if (in.ConsumeBool()) {
    hrmplan::Hrmd::JointVector q(in.ConsumeBool() ? dof : in.ConsumeIntegralInRange<int>(0, dof + 1));
    const int mode = in.ConsumeIntegralInRange<int>(0, 2);
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      if (mode == 0) q[i] = in.ConsumeFloatingPointInRange<double>(-M_PI, M_PI);
      else if (mode == 1) q[i] = in.ConsumeIntegralInRange<int>(-2, 2) * M_PI / 2;  // exactly +-90, 180 degrees
      else q[i] = number(in);
    }
    if (std::getenv("HRMPLAN_FUZZ_VERBOSE")) {
      std::fprintf(stderr, "hrm: q =");
      for (Eigen::Index i = 0; i < q.size(); ++i) std::fprintf(stderr, " %.17g", q[i]);
      std::fprintf(stderr, "\n");
    }
    hrmplan::Hrmd::Points bb;
    if (!FUZZ_TRY(bb = arm.backbone(q))) return;
    FUZZ_CHECK(bb.allFinite(), "non-finite backbone from finite angles");
    const auto T = arm.tip_pose(q);
    FUZZ_CHECK(T.allFinite(), "non-finite tip pose");
    const auto R = T.topLeftCorner<3, 3>();
    FUZZ_CHECK((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "tip rotation not orthonormal");
    FUZZ_CHECK(arm.space_jacobian(q).allFinite(), "non-finite Jacobian");
    for (Eigen::Index k = 0; k + 1 < bb.rows(); ++k)
      FUZZ_CHECK(std::abs((bb.row(k + 1) - bb.row(k)).norm() - arm.link_length()) <= 1e-9 * arm.link_length(),
                 "link " + std::to_string(k) + " changed length");
    // Round trip through the backbone inverse: same backbone (angles may differ at +-90 degrees).
    hrmplan::Hrmd::JointVector q2;
    FUZZ_NOTHROW(q2 = arm.joints_from_backbone(bb));
    FUZZ_CHECK(q2.allFinite(), "non-finite joints_from_backbone");
    const auto bb2 = arm.backbone(q2);
    FUZZ_CHECK((bb2 - bb).cwiseAbs().maxCoeff() <= 1e-7 * arm.link_length(),
               "backbone(joints_from_backbone(P)) != P, off by " + str((bb2 - bb).cwiseAbs().maxCoeff()));
  } else {
    hrmplan::Hrmd::Points pts(in.ConsumeBool() ? arm.num_points() : in.ConsumeIntegralInRange<int>(0, 12), 3);
    for (Eigen::Index i = 0; i < pts.rows(); ++i)
      for (int c = 0; c < 3; ++c) pts(i, c) = number(in);
    const double tol = in.ConsumeBool() ? 1e-6 : std::abs(number(in));
    if (std::getenv("HRMPLAN_FUZZ_VERBOSE")) {
      std::fprintf(stderr, "joints_from_backbone: rel_tol %.17g, points\n", tol);
      for (Eigen::Index i = 0; i < pts.rows(); ++i)
        std::fprintf(stderr, "  %.17g %.17g %.17g\n", pts(i, 0), pts(i, 1), pts(i, 2));
    }
    hrmplan::Hrmd::JointVector q;
    if (!FUZZ_TRY(q = arm.joints_from_backbone(pts, tol))) return;
    FUZZ_CHECK(q.allFinite(), "non-finite joints from accepted points");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0: fuzz_distance(in); break;
    case 1: fuzz_follow_the_leader(in); break;
    case 2: fuzz_prediction(in); break;
    case 3: fuzz_cables(in); break;
    case 4: fuzz_hrm(in); break;
    default: FUZZ_TRY(fuzz_distance(in)); break;
  }
  return 0;
}
