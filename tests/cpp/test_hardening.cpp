// Hardening (issue 5): regression tests for every bug the sanitizer and fuzzing runs found
// (tests/fuzz/README.md lists them), and the defined answers for degenerate geometry.
#include <catch2/catch.hpp>

#include "hrmplan/envelope/corner_envelope.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/core/numeric_range.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <string>
#include <vector>

using hrmplan::FollowTheLeaderd;
using Points = FollowTheLeaderd::Points;
using V2 = Eigen::Vector2d;

namespace {

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const hrmplan::Error& e) {
    return e.what();
  }
  return "(no hrmplan::Error)";
}

// A chain from a start point, first heading and the turn at each later node.
Points chain(const std::vector<double>& turns, double L, double heading = 0.0) {
  Points p(Eigen::Index(turns.size()) + 2, 2);
  p.row(0) << 0, 0;
  for (Eigen::Index i = 1; i < p.rows(); ++i) {
    if (i > 1) heading += turns[std::size_t(i - 2)];
    p.row(i) = p.row(i - 1) + L * Eigen::RowVector2d(std::cos(heading), std::sin(heading));
  }
  return p;
}

double max_link_error(const Points& bb, double L) {
  double e = 0;
  for (Eigen::Index k = 0; k + 1 < bb.rows(); ++k) e = std::max(e, std::abs((bb.row(k + 1) - bb.row(k)).norm() - L));
  return e;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Regressions (found by tests/fuzz)

TEST_CASE("robot JSON: number overflow is a FormatError, not a leaking nlohmann out_of_range", "[hardening]") {
  const std::string msg =
      message_of([] { hrmplan::parse_robot_json(R"({"format": "hrmplan-robot/1", "link_length": 1e999})", "r.json"); });
  CHECK_THAT(msg, Catch::Contains("r.json: number 1e999 at line 1") && Catch::Contains("not finite"));
  CHECK_THROWS_AS(hrmplan::parse_robot_json("[1e999]", "r.json"), hrmplan::FormatError);
}

TEST_CASE("robot lengths beyond the valid range are rejected", "[hardening]") {
  CHECK_THAT(message_of([] { hrmplan::parse_robot_json(R"({"format": "hrmplan-robot/1", "link_length": 1e300})", "r.json"); }),
             Catch::Contains("r.json: link_length: must be <= 1e+75 (the valid range), got 1e+300"));
  hrmplan::HrmParameters p = hrmplan::HrmParameters::paper();
  p.tip_offset = 1e80;
  CHECK_THAT(p.problem(), Catch::Contains("tip_offset: must be <= "));
  // Too small: the squares would underflow (found by the fuzz campaign: a 1e-300 link read, then
  // its own straight backbone failed the inverse's spacing check).
  CHECK_THAT(message_of([] { hrmplan::parse_robot_json(R"({"format": "hrmplan-robot/1", "link_length": 1e-300})", "r.json"); }),
             Catch::Contains("r.json: link_length: must be >= 1e-75 (the valid range), got 1e-300"));
  p = hrmplan::HrmParameters::paper();
  p.tip_offset = 1e-80;
  CHECK_THAT(p.problem(), Catch::Contains("tip_offset: must be >= 1e-75"));
  // A tip offset lost in the rounding of the arm's coordinates (fuzz_robot, finding 15).
  CHECK_THAT(message_of([] {
               hrmplan::parse_robot_json(R"({"format": "hrmplan-robot/1", "universal_joints": 2, "link_length": 1.1844674407370955e22, "tip_offset": 148966})", "r.json");
             }),
             Catch::Contains("r.json: tip_offset: must be at least 1e-8 of the arm's length"));
  p = hrmplan::HrmParameters::paper();
  p.tip_offset = 1e-8 * p.link_length * p.universal_joints;  // the smallest accepted: the round trip holds
  REQUIRE(p.problem().empty());
  {
    const hrmplan::Hrmd arm(p);
    const hrmplan::Hrmd::JointVector q0 = hrmplan::Hrmd::JointVector::Zero(arm.num_joints());
    CHECK(arm.joints_from_backbone(arm.backbone(q0)).cwiseAbs().maxCoeff() <= 1e-9);
  }
  // The smallest accepted link: the straight arm's backbone inverts to q = 0.
  p = hrmplan::HrmParameters::paper();
  p.link_length = 1e-75;
  p.tip_offset = 1e-75;
  INFO(p.problem());
  REQUIRE(p.problem().empty());
  const hrmplan::Hrmd arm(p);
  const hrmplan::Hrmd::JointVector q0 = hrmplan::Hrmd::JointVector::Zero(arm.num_joints());
  CHECK(arm.joints_from_backbone(arm.backbone(q0)).cwiseAbs().maxCoeff() <= 1e-9);
}

TEST_CASE("write_robot_json is atomic: a failed write leaves the target and no temporary", "[hardening]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("hrmplan-harden-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "target.json");  // a directory where the file should go: rename fails
  const hrmplan::HrmParameters p = hrmplan::HrmParameters::paper();
  CHECK_THROWS_AS(hrmplan::write_robot_json((dir / "target.json").string(), p), hrmplan::FormatError);
  CHECK(fs::is_directory(dir / "target.json"));
  hrmplan::write_robot_json((dir / "ok.json").string(), p);
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  CHECK(n == 2);  // target.json (the directory) and ok.json: no temporaries left behind
  CHECK(hrmplan::read_robot_json((dir / "ok.json").string()).universal_joints == 8);
  fs::remove_all(dir);
}

TEST_CASE("cable constants of a huge finite hole angle stay finite", "[hardening]") {
  // 2 psi overflowed to infinity and cos(inf) is NaN: every length of that cable was NaN.
  const double psi = -1.4872558616250848e+308;
  const hrmplan::CableKinematicsd ck(hrmplan::CableLayout(20, 20, {psi}, {2}), 3);
  const hrmplan::CableKinematicsd ref(hrmplan::CableLayout(20, 20, {std::remainder(psi, 2 * M_PI)}, {2}), 3);
  Eigen::VectorXd q(6);
  q << -0.054, -0.449, -0.444, -0.374, -0.449, -0.370;
  const Eigen::VectorXd a = ck.lengths(q), b = ref.lengths(q);
  REQUIRE(a.allFinite());
  CHECK(a[0] == b[0]);
  CHECK_THAT(message_of([] { hrmplan::CableLayout(1e200, 20, {0.0}, {0}); }), Catch::Contains("rho = 1e+200: expected a finite value in (0, 1e+75]"));
  // rho / h so large that the lengths are rounding (fuzz_robot, finding 16: 1.8e21 over 20 gave
  // cable lengths at q = 0 far from 2h per joint).
  CHECK_THAT(message_of([] { hrmplan::CableLayout(1.8446744073709552e21, 20, {0.0}, {0}); }),
             Catch::Contains("rho = 1.84467440737e+21 with h = 20: rho / h = 9.22337203685e+19") && Catch::Contains("expected at most 1000"));
  CHECK_THAT(message_of([] {
               hrmplan::parse_robot_json(R"({"format": "hrmplan-robot/1", "universal_joints": 1,
                 "cables": {"rho": 20001, "h": 20, "hole_angles": [0], "end_joint": [0]}})", "r.json");
             }),
             Catch::Contains("r.json: cables: CableLayout: rho = 20001 with h = 20"));
  // The largest accepted ratio: the lengths at q = 0 are 2h (end_joint + 1) to 1e-9, as the fuzzer checks.
  const hrmplan::CableKinematicsd wide(hrmplan::CableLayout(20000, 20, {0.0, 1.0, 2.5}, {0, 3, 7}), 8);
  const Eigen::VectorXd rest = wide.lengths(Eigen::VectorXd::Zero(16));
  CHECK(std::abs(rest[0] - 40.0) <= 40e-9);
  CHECK(std::abs(rest[1] - 160.0) <= 160e-9);
  CHECK(std::abs(rest[2] - 320.0) <= 320e-9);
}

TEST_CASE("inverse cable kinematics rejects lengths beyond the valid range", "[hardening]") {
  const hrmplan::CableKinematicsd ck(hrmplan::CableLayout::paper(), 8);
  Eigen::VectorXd target = Eigen::VectorXd::Constant(24, 40.0), q = Eigen::VectorXd::Zero(16);
  target[3] = 1e200;  // the squared residual overflowed: residual_norm was inf
  CHECK_THAT(message_of([&] { ck.joints_from_lengths(target, q); }), Catch::Contains("lengths[3] = 1e+200: expected a finite length >= 0 and <= 1e+75"));
  target[3] = 1e6;  // unreachable but in range: an outcome, not an error
  const auto rep = ck.joints_from_lengths(target, q);
  CHECK_FALSE(rep.converged);
  CHECK(std::isfinite(rep.residual_norm));
  CHECK(q.allFinite());
}

TEST_CASE("joints_from_backbone: rel_tol must satisfy 0 <= rel_tol < 1", "[hardening]") {
  const hrmplan::Hrmd arm = hrmplan::Hrmd::paper();
  hrmplan::Hrmd::Points pts = hrmplan::Hrmd::Points::Constant(9, 3, -2.0);  // zero-length links
  pts.row(0) << -163.83, -2, -2;
  for (double tol : {2.0, 1.0, -0.1, std::nan("")})
    CHECK_THAT(message_of([&] { arm.joints_from_backbone(pts, tol); }), Catch::Contains("rel_tol: expected a relative tolerance in [0, 1)"));
}

TEST_CASE("joints_from_backbone at exactly +-90 degrees stays consistent with the frames", "[hardening]") {
  // The first angle of a pair at gimbal lock came out as atan2(+0, -0) = pi while the frame passed
  // on used 0: every later link turned (the round trip was off by the whole arm, 1028 mm).
  const hrmplan::Hrmd arm = hrmplan::Hrmd::paper();
  const double h = M_PI / 2, p = M_PI;
  Eigen::VectorXd q(16);
  q << -h, -h, -h, -h, -h, h, -h, h, -h, p, -p, -p, -p, -p, -p, -p;
  const auto bb = arm.backbone(q);
  const auto q2 = arm.joints_from_backbone(bb);
  CHECK((arm.backbone(q2) - bb).cwiseAbs().maxCoeff() < 1e-9 * arm.link_length());
  hrmplan::Hrmf::JointVector qf = q.cast<float>();
  const hrmplan::Hrmf armf = hrmplan::Hrmf::paper();
  const auto bbf = armf.backbone(qf);
  CHECK((armf.backbone(armf.joints_from_backbone(bbf)) - bbf).cwiseAbs().maxCoeff() < 1e-3f);
}

TEST_CASE("predict_nodes: no spurious crossing on a segment much longer than the link", "[hardening]") {
  // The textbook discriminant B^2 - AC cancelled on a 1e12-long segment and reported a node 742
  // from its predecessor for a link of 129.
  hrmplan::PointsN2<double> ref(6, 2);
  ref << 1e12, 1.5, 0.5, 1.5, 0.5, 1e-300, -624.01957138820717, 1, -741.17647058823525, -2, -2, -2;
  const V2 prev(2, -740.83362513913062), target(-748.22587314442467, -741.17647058823525);
  const double L = 129.41263529411768;
  const auto res = hrmplan::predict_nodes<double>(ref, prev, target, L, 2, 0.0);
  CHECK(res.status == hrmplan::PredictionStatus::no_intersection);
  CHECK(res.nodes.rows() == 0);
  // The same roots on ordinary input: a long segment crossing the circle twice.
  hrmplan::PointsN2<double> line(2, 2);
  line << -1e9, 0.0, 1e9, 0.0;
  const auto two = hrmplan::predict_nodes<double>(line, V2(0, 3), V2(1e9, 0), 5.0, 1, 1e9);
  REQUIRE(two.nodes.rows() == 1);
  CHECK(std::abs((two.nodes.row(0).transpose() - V2(0, 3)).norm() - 5.0) < 1e-6);
}

TEST_CASE("coordinates beyond the valid range are rejected by the checked planar entry points", "[hardening]") {
  Points path(3, 2);
  path << 0, 0, 1e100, 0, 2e100, 0;
  CHECK_THAT(message_of([&] { FollowTheLeaderd(path, 2, 1e100); }), Catch::Contains("link_length must be a finite number > 0 (and <= 1e+75), got 1e+100"));
  path << 0, 0, 1, 0, 1e80, 0;
  CHECK_THAT(FollowTheLeaderd::check_path(path, 2, 1.0), Catch::Contains("path[2] = [1e+80, 0] is outside the valid range"));
  hrmplan::PointsN2<double> ref(2, 2);
  ref << 0, 0, 1e80, 0;
  CHECK_THAT(message_of([&] { hrmplan::predict_nodes<double>(ref, V2(0, 0), V2(1, 0), 1.0, 1); }),
             Catch::Contains("reference[1]: coordinates (1e+80, 0) are outside the valid range"));
  CHECK_THAT(message_of([&] { hrmplan::predict_nodes<double>(ref.topRows(1).replicate(2, 1), V2(1e300, 0), V2(1, 0), 1.0, 1); }),
             Catch::Contains("previous: (1e+300, 0) is outside the valid range |x| <= 1e+75"));
  CHECK(hrmplan::max_planar_magnitude<float>() == 1e9f);
  // Corner envelopes follow the same rule (found by fuzz_float: a float envelope took d_w = 3e9).
  CHECK_THAT(message_of([] { hrmplan::CornerEnvelope<float>(0.5f, 128.5f, 3e9f); }),
             Catch::Contains("half_width = 3000000000: expected at most 1e+09"));
  CHECK_THAT(message_of([] { hrmplan::CornerEnvelope<float>(0.5f, 4e9f, 25.f); }),
             Catch::Contains("link_length = 4000000000: expected at most 1e+09"));
  CHECK_THAT(message_of([] { hrmplan::CornerEnvelope<double>(0.5, 1e80, 25.0); }),
             Catch::Contains("link_length = 1e+80: expected at most 1e+75"));
  CHECK_NOTHROW(hrmplan::CornerEnvelope<float>(0.5f, 1e9f, 1e9f));
}

// ---------------------------------------------------------------------------------------------
// Degenerate geometry: defined answers

TEST_CASE("degenerate: deflection 0 everywhere is the straight slide", "[hardening][degenerate]") {
  const double L = 128.5;
  const FollowTheLeaderd m(chain(std::vector<double>(10, 0.0), L), 8, L);
  CHECK(m.node_deflections().cwiseAbs().maxCoeff() == 0.0);
  for (double s : {0.0, 0.3 * L, L, 2.5 * L, m.length()}) {
    const Points bb = m.backbone(s);
    CHECK(bb.col(1).cwiseAbs().maxCoeff() == 0.0);
    CHECK(bb(8, 0) == Approx(8 * L + s));
    CHECK(m.joints(s).cwiseAbs().maxCoeff() == 0.0);
    CHECK(max_link_error(bb, L) < 1e-9 * L);
  }
}

TEST_CASE("degenerate: exactly 90 degrees is valid, continuous and exact at the nodes", "[hardening][degenerate]") {
  const double L = 1e-9;  // tiny lengths too (the hypothesis case that failed)
  for (double scale : {1.0, 128.5e9}) {
    const double l = L * scale;
    const Points path = chain({0, M_PI / 2, 0, 0, 0, 0, -M_PI / 2}, l, 0.0625);
    const FollowTheLeaderd m(path, 8, l);
    // s = 0 is the start backbone itself (every backbone point on a node, taken exactly).
    CHECK((m.backbone(0.0) - path).cwiseAbs().maxCoeff() <= 4e-16 * scale * 1e-9 * 16);
    const Points p2 = chain({0, M_PI / 2, 0, M_PI / 2, 0, 0}, l);
    const FollowTheLeaderd m2(p2, 5, l);
    CHECK((m2.backbone(0.0) - p2.topRows(6)).cwiseAbs().maxCoeff() <= 1e-15 * l);
    // Continuity through the slide: the chord constraint has a square-root speed near a 90 degree
    // corner, and two such corners compound it, so a step ds moves a point by O(L^(3/4) ds^(1/4))
    // (measured: 32, 18, 10 mm for ds = 0.096, 0.0096, 0.00096 mm at L = 128.5): it tends to 0
    // with ds, never a jump (a corner above 90 degrees jumps by a link).
    const double ds = m2.length() / 4000;
    Points prev = m2.backbone(0.0);
    double worst = 0;
    for (int i = 1; i <= 4000; ++i) {
      const Points bb = m2.backbone(std::min(i * ds, m2.length()));
      worst = std::max(worst, (bb - prev).rowwise().norm().maxCoeff());
      CHECK(max_link_error(bb, l) <= 2e-6 * l);
      prev = bb;
    }
    CHECK(worst <= 4 * std::pow(l, 0.75) * std::pow(ds, 0.25));
  }
}

TEST_CASE("degenerate: just above 90 degrees is rejected, within 1e-9 rad accepted", "[hardening][degenerate]") {
  const double L = 128.5;
  CHECK_THAT(FollowTheLeaderd::check_path(chain({0, M_PI / 2 + 1e-6}, L), 2, L),
             Catch::Contains("path[2]: node deflection") && Catch::Contains("exceeds the limit") && Catch::Contains("90 deg"));
  CHECK(FollowTheLeaderd::check_path(chain({0, M_PI / 2 + 1e-10}, L), 2, L).empty());
  CHECK(FollowTheLeaderd::check_path(chain({0, -M_PI / 2}, L), 2, L).empty());
}

TEST_CASE("degenerate: repeated nodes and zero-length segments", "[hardening][degenerate]") {
  const double L = 10;
  Points p = chain({0, 0.3, 0.2}, L);
  Points rep(p.rows() + 1, 2);
  rep << p.topRows(3), p.row(2), p.bottomRows(p.rows() - 3);
  CHECK_THAT(FollowTheLeaderd::check_path(rep, 2, L),
             Catch::Contains("path[2] -> path[3]: consecutive nodes must be link_length = 10 apart") && Catch::Contains("got 0"));
  Points last = p;
  last.row(last.rows() - 1) = last.row(last.rows() - 2);
  CHECK_THAT(FollowTheLeaderd::check_path(last, 2, L), Catch::Contains("the last segment must be in (0, link_length"));
  // Distances: a zero-length segment is its point.
  const V2 a(1, 2), b(4, 6);
  CHECK(hrmplan::point_segment(b, a, a).distance == 5.0);
  CHECK(hrmplan::segment_segment(a, a, b, b).distance == 5.0);
  CHECK(hrmplan::segment_disc(a, a, b, 1.0).distance == 4.0);
  const auto arc = hrmplan::ArcGeometry<double>::from_angles(V2(0, 0), 2.0, 0.0, M_PI);
  CHECK(hrmplan::segment_arc(b, b, arc).distance == hrmplan::point_arc(b, arc).distance);
  hrmplan::PointsN2<double> sq(4, 2);
  sq << 0, 0, 2, 0, 2, 2, 0, 2;
  CHECK(hrmplan::segment_polygon<double>(V2(1, 1), V2(1, 1), sq).distance == 0.0);
  CHECK(hrmplan::point_polygon<double>(V2(1, 1), sq).distance == -1.0);
  // Prediction skips a repeated reference vertex: the same nodes as without it.
  hrmplan::PointsN2<double> ref(4, 2), dup(5, 2);
  ref << 0, 0, 30, 0, 30, 40, 60, 40;
  dup << 0, 0, 30, 0, 30, 0, 30, 40, 60, 40;
  const auto r1 = hrmplan::predict_nodes<double>(ref, V2(0, 0), V2(60, 40), L, 8);
  const auto r2 = hrmplan::predict_nodes<double>(dup, V2(0, 0), V2(60, 40), L, 8);
  REQUIRE(r1.nodes.rows() == r2.nodes.rows());
  CHECK((r1.nodes - r2.nodes).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("degenerate: scenes with touching shapes read; coincident polygon points do not", "[hardening][degenerate]") {
  const std::string head = R"({"format": "hrmplan-scene/1", "start": {"base": [0, 0], "heading": 0, "joints": [0,0,0,0,0,0,0,0]},
      "target": [1500, 0], )";
  // An obstacle touching a wall, and the start backbone touching an obstacle: the reader checks
  // the format, not contact (contact is the checker's and the planner's business).
  const auto sc = hrmplan::parse_scene(head + R"("obstacles": [{"type": "circle", "center": [1300, -90], "radius": 60},
      {"type": "circle", "center": [500, 85], "radius": 60}],
      "walls": [{"type": "polyline", "points": [[-100, -150], [2000, -150]]}]})", "touch.json");
  CHECK(sc.obstacles.size() == 2);
  CHECK_THAT(message_of([&] {
               hrmplan::parse_scene(head + R"("obstacles": [{"type": "polygon", "points": [[0, 500], [10, 500], [10, 500], [0, 510]]}]})", "p.json");
             }),
             Catch::Contains("p.json: obstacles[0].points: polygon points [1] and [2] coincide"));
}

TEST_CASE("follow-the-leader: a node within the spacing tolerance of one chord is that node (fuzz_float, issue 14)",
          "[hardening]") {
  // fuzz_float's input regressions/float/ftl-chain-of-81-degree-corners: eight corners of 80.8
  // degrees in series, segments L within float rounding (~1.5e-7 relative). Each trailing point
  // multiplies an error of its leader by 1/cos(80.8 deg) = 6.25, so over 8 links the double motion
  // put the base 45 mm (0.045 L) off node 1 with the tip on the last node, where formats.md says
  // a segment within 1e-6 relative of L counts as exactly L: every backbone point is then a node.
  const double L = 997.5810546875;
  Points path(10, 2);
  path << 115.39804077148438, 57.699020385742188, -831.44097900390625, 371.80694580078125, -1292.52685546875,
      -512.8216552734375, -492.75186157226562, -1109.083251953125, 223.42347717285156, -414.63327026367188,
      -347.92623901367188, 403.12429809570312, -1246.33447265625, -30.500661849975586, -961.53350830078125,
      -986.5635986328125, 27.712480545043945, -857.87640380859375, 58.433048248291016, 139.23149108886719;
  for (auto spacing : {hrmplan::NodeSpacing::plan, hrmplan::NodeSpacing::any}) {
    const FollowTheLeaderd md(path, 8, L, spacing);
    const Points end = md.backbone(md.length());
    CHECK((end - path.bottomRows(9)).cwiseAbs().maxCoeff() <= 1e-9 * L);
    const Points start = md.backbone(0.0);
    CHECK((start - path.topRows(9)).cwiseAbs().maxCoeff() <= 1e-9 * L);
  }
  const hrmplan::FollowTheLeaderf mf(path.cast<float>(), 8, float(L));
  const auto endf = mf.backbone(mf.length());
  CHECK((endf.cast<double>() - path.bottomRows(9)).cwiseAbs().maxCoeff() <= 1e-5 * L);
}
