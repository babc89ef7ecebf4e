// Fuzzes the planners end to end: plan_reference_path (grid, psabc, auto) and plan_dse (dse and
// expanded) plus to_plan, on small scenes decoded from arbitrary bytes.
//
// Input: text starting with '{' is a scene file (the seed corpus is the bundled scenes; scenes
// larger than kMaxShapes shapes / kMaxLinks links are skipped); anything else is decoded by
// FuzzedDataProvider into a small scene: 2-6 links, a start backbone from joint angles (bent
// within the joint limit, sometimes broken), a target up to 8 links from the tip, up to 4 circles
// / star-shaped polygons (sometimes arbitrary point lists) and up to 2 arcs / polylines. Options
// are decoded from the input's tail in both cases: small iteration, node, backtrack, grid-cell
// and PS-ABC limits decide, so an execution stays in the milliseconds; the time limits are only
// a backstop.
//
// Contract checked (besides "no crash, no sanitizer report, no non-hrmplan exception"):
//  - reference: found -> finite waypoints from the start tip to within tolerance of the target,
//    length and min_distance equal an independent recomputation with distance2d, and the tip
//    disc (tip_radius) keeps clear of every obstacle and wall; not found -> a message.
//  - planner: reached or failed, failed -> a non-empty message; the path starts with the start
//    backbone and is a valid node chain (FollowTheLeaderd::check_path, formats.md), reached ->
//    the tip within tolerance of the target; to_plan()'s value passes validate_plan and its
//    frames are finite; a reached plan's joints stay within the joint limit, and its clearance
//    re-checked independently (scene_clearance of a LinkSweep of the FollowTheLeader motion, at
//    1e-4 L) is >= 0, is never above the true capsule clearance sampled along the motion with
//    distance2d, and is not below the planner's own min_clearance by more than the error bounds.
#include "fuzz_common.hpp"

#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/envelope/link_sweep.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/reference_path.hpp"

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
constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxLinks = 10;
constexpr int kMaxShapes = 12;
constexpr int kMaxPolygonPoints = 64;

bool verbose() { return std::getenv("HRMPLAN_FUZZ_VERBOSE") != nullptr; }

std::string str(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

V2 dir(double a) { return {std::cos(a), std::sin(a)}; }

// ---------------------------------------------------------------------------------------------
// Decoding

double pick(FuzzedDataProvider& in, std::initializer_list<double> values) {
  const std::size_t i = in.ConsumeIntegralInRange<std::size_t>(0, values.size() - 1);
  return *(values.begin() + i);
}

// A length in units of L: mostly moderate, sometimes exact small integers (touching contacts).
double length(FuzzedDataProvider& in, double L, double lo, double hi) {
  if (in.ConsumeIntegralInRange<int>(0, 3) == 0) return L * in.ConsumeIntegralInRange<int>(int(std::ceil(lo * 2)), int(hi * 2)) * 0.5;
  return L * in.ConsumeFloatingPointInRange<double>(lo, hi);
}

hrmplan::Scene decode_scene(FuzzedDataProvider& in) {
  hrmplan::Scene sc;
  hrmplan::PlanarRobot& rb = sc.robot;
  rb.links = in.ConsumeIntegralInRange<int>(2, 6);
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0: rb.link_length = 1.0; break;
    case 1: rb.link_length = 10.0; break;
    case 2: rb.link_length = pick(in, {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), 1e300}); break;  // invalid
    case 3: case 4: case 5: rb.link_length = in.ConsumeFloatingPointInRange<double>(1e-3, 1e4); break;
    default: rb.link_length = 128.5; break;
  }
  const double L = std::isfinite(rb.link_length) && rb.link_length > 0 && rb.link_length < 1e10 ? rb.link_length : 1.0;
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0: rb.half_width = 0.0; break;
    case 1: rb.half_width = -0.1 * L; break;  // invalid
    case 2: case 3: case 4: case 5: rb.half_width = L * in.ConsumeFloatingPointInRange<double>(0.0, 1.5); break;
    default: rb.half_width = L * pick(in, {0.05, 0.1946, 0.3}); break;  // 0.1946 = 25 / 128.5
  }
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0: rb.joint_limit = kPi / 3; break;
    case 1: rb.joint_limit = pick(in, {0.0, 2.0, kPi / 2 * (1 + 1e-8)}); break;  // mostly invalid
    case 2: case 3: case 4: case 5: rb.joint_limit = in.ConsumeFloatingPointInRange<double>(0.05, kPi / 2); break;
    default: rb.joint_limit = kPi / 2; break;
  }

  // Start backbone from a base pose and relative angles (a valid chain unless broken below).
  const V2 base(length(in, L, -4, 4), length(in, L, -4, 4));
  double heading = in.ConsumeBool() ? 0.0 : in.ConsumeFloatingPointInRange<double>(-kPi, kPi);
  const bool bent = in.ConsumeBool();
  sc.start_backbone.resize(rb.links + 1, 2);
  sc.start_backbone.row(0) = base.transpose();
  for (int k = 1; k <= rb.links; ++k) {
    if (bent && k > 1) heading += in.ConsumeFloatingPointInRange<double>(-1.0, 1.0) * std::min(rb.joint_limit, kPi / 2) * 0.9;
    sc.start_backbone.row(k) = sc.start_backbone.row(k - 1) + L * dir(heading).transpose();
  }
  switch (in.ConsumeIntegralInRange<int>(0, 31)) {
    case 0: sc.start_backbone(rb.links, 0) += 0.01 * L; break;  // broken spacing
    case 1: sc.start_backbone.conservativeResize(rb.links, 2); break;  // wrong count
    case 2: sc.start_backbone(0, 1) = std::numeric_limits<double>::quiet_NaN(); break;
    default: break;
  }
  const V2 tip = sc.start_backbone.row(sc.start_backbone.rows() - 1).transpose();
  sc.target = tip + length(in, L, 0, 8) * dir(in.ConsumeFloatingPointInRange<double>(-kPi, kPi));
  sc.tolerance = in.ConsumeBool() ? 0.04 * L : L * pick(in, {0.001, 0.2, 0.5, 0.04, 0.1, 0.01, 0.3, 0.0});

  // Obstacles and walls around the start and the target.
  const V2 lo = sc.start_backbone.colwise().minCoeff().transpose().cwiseMin(sc.target) - V2(2 * L, 2 * L);
  const V2 hi = sc.start_backbone.colwise().maxCoeff().transpose().cwiseMax(sc.target) + V2(2 * L, 2 * L);
  auto place = [&] {
    if (!lo.allFinite() || !hi.allFinite()) return V2(0, 0);
    return V2(in.ConsumeFloatingPointInRange<double>(lo.x(), hi.x()), in.ConsumeFloatingPointInRange<double>(lo.y(), hi.y()));
  };
  const int obstacles = in.ConsumeIntegralInRange<int>(0, 4);
  for (int i = 0; i < obstacles; ++i) {
    const V2 c = place();
    switch (in.ConsumeIntegralInRange<int>(0, 4)) {
      case 0:
      case 1: sc.obstacles.emplace_back(hrmplan::Circle{c, length(in, L, 0.05, 2)}); break;
      case 2: {  // arbitrary points: possibly self-intersecting or degenerate
        const int n = in.ConsumeIntegralInRange<int>(3, 5);
        hrmplan::Polygon p;
        p.points.resize(n, 2);
        for (int j = 0; j < n; ++j) p.points.row(j) = (c + length(in, L, -1.5, 1.5) * V2(1, 0) + length(in, L, -1.5, 1.5) * V2(0, 1)).transpose();
        sc.obstacles.emplace_back(p);
        break;
      }
      default: {  // star-shaped about c: simple
        const int n = in.ConsumeIntegralInRange<int>(3, 6);
        hrmplan::Polygon p;
        p.points.resize(n, 2);
        const double a0 = in.ConsumeFloatingPointInRange<double>(0, 2 * kPi);
        for (int j = 0; j < n; ++j)
          p.points.row(j) = (c + length(in, L, 0.1, 1.5) * dir(a0 + 2 * kPi * (j + in.ConsumeProbability<double>() * 0.8) / n)).transpose();
        sc.obstacles.emplace_back(p);
        break;
      }
    }
  }
  const int walls = in.ConsumeIntegralInRange<int>(0, 2);
  for (int i = 0; i < walls; ++i) {
    const V2 c = place();
    if (in.ConsumeBool()) {
      hrmplan::Arc a;
      a.center = c;
      a.radius = length(in, L, 0.1, 6);
      a.start = in.ConsumeFloatingPointInRange<double>(-kPi, kPi);
      a.end = a.start + (in.ConsumeBool() ? 2 * kPi : in.ConsumeFloatingPointInRange<double>(-1, 7));
      sc.walls.emplace_back(a);
    } else {
      hrmplan::Polyline pl;
      const int n = in.ConsumeIntegralInRange<int>(2, 4);
      pl.points.resize(n, 2);
      pl.points.row(0) = c.transpose();
      for (int j = 1; j < n; ++j) pl.points.row(j) = place().transpose();
      sc.walls.emplace_back(pl);
    }
  }
  return sc;
}

// Options: small limits decide; time limits are a backstop only (ASan runs are slow).
void decode_options(FuzzedDataProvider& in, hrmplan::PlannerOptions& po, hrmplan::ReferenceOptions& ro) {
  ro.method = hrmplan::ReferenceMethod(in.ConsumeIntegralInRange<int>(0, 2));
  ro.seed = in.ConsumeIntegralInRange<std::uint64_t>(0, 3);
  ro.time_limit = 0.2;
  ro.max_iterations = in.ConsumeIntegralInRange<int>(0, 6);
  ro.population = in.ConsumeIntegralInRange<int>(2, 6);
  ro.waypoints = in.ConsumeIntegralInRange<int>(0, 6);
  ro.max_grid_cells = in.ConsumeIntegralInRange<int>(100, 1500);
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0) ro.tip_margin = pick(in, {0.0, 1e-3, 5.0});
  po.method = in.ConsumeBool() ? hrmplan::PlannerMethod::dse : hrmplan::PlannerMethod::expanded;
  po.seed = ro.seed;
  po.time_limit = 0.5;
  po.max_iterations = in.ConsumeIntegralInRange<long long>(1, 150);
  po.max_backtracks = in.ConsumeIntegralInRange<int>(0, 12);
  po.max_nodes = in.ConsumeIntegralInRange<int>(-1, 24);
  po.tries = in.ConsumeIntegralInRange<int>(1, 10);
  if (in.ConsumeBool()) po.delta_theta = in.ConsumeFloatingPointInRange<double>(0.005, 0.3);
  po.look_ahead = in.ConsumeBool();
  po.look_ahead_tries = in.ConsumeIntegralInRange<int>(0, 3);
  po.verify = in.ConsumeIntegralInRange<int>(0, 5) != 0;
  if (in.ConsumeIntegralInRange<int>(0, 3) == 0) po.clearance_margin = pick(in, {0.0, 1e-6, 0.05});
  if (in.ConsumeIntegralInRange<int>(0, 3) == 0) po.sweep_tolerance = pick(in, {1e-6, 0.01, 0.1});
  po.reference = ro;
}

bool small_enough(const hrmplan::Scene& sc) {
  if (sc.robot.links > kMaxLinks || sc.obstacles.size() + sc.walls.size() > std::size_t(kMaxShapes)) return false;
  Eigen::Index pts = 0;
  for (const auto& o : sc.obstacles)
    if (const auto* p = std::get_if<hrmplan::Polygon>(&o)) pts += p->points.rows();
  for (const auto& w : sc.walls)
    if (const auto* p = std::get_if<hrmplan::Polyline>(&w)) pts += p->points.rows();
  return pts <= kMaxPolygonPoints && !sc.reference;  // a given reference skips the reference planner
}

// ---------------------------------------------------------------------------------------------
// Independent geometry (distance2d only): distance from a segment to each obstacle and wall.

double segment_scene_distance(const V2& a, const V2& b, const hrmplan::Scene& sc) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<hrmplan::Circle>(&o)) d = std::min(d, hrmplan::segment_disc<double>(a, b, c->center, c->radius).distance);
    else d = std::min(d, hrmplan::segment_polygon<double>(a, b, std::get<hrmplan::Polygon>(o).points).distance);
  }
  for (const auto& w : sc.walls) {
    if (const auto* arc = std::get_if<hrmplan::Arc>(&w)) {
      const auto g = hrmplan::ArcGeometry<double>::from_angles(arc->center, arc->radius, arc->start, arc->end);
      d = std::min(d, hrmplan::segment_arc<double>(a, b, g).distance);
    } else {
      const auto& p = std::get<hrmplan::Polyline>(w).points;
      for (Eigen::Index j = 0; j + 1 < p.rows(); ++j)
        d = std::min(d, hrmplan::segment_segment<double>(a, b, p.row(j).transpose(), p.row(j + 1).transpose()).distance);
    }
  }
  return d;
}

double scene_scale(const hrmplan::Scene& sc) {
  double s = std::max(sc.robot.link_length, sc.start_backbone.cwiseAbs().maxCoeff());
  s = std::max(s, sc.target.cwiseAbs().maxCoeff());
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<hrmplan::Circle>(&o)) s = std::max({s, c->center.cwiseAbs().maxCoeff() + c->radius});
    else s = std::max(s, std::get<hrmplan::Polygon>(o).points.cwiseAbs().maxCoeff());
  }
  for (const auto& w : sc.walls) {
    if (const auto* a = std::get_if<hrmplan::Arc>(&w)) s = std::max(s, a->center.cwiseAbs().maxCoeff() + a->radius);
    else s = std::max(s, std::get<hrmplan::Polyline>(w).points.cwiseAbs().maxCoeff());
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Oracles

void check_reference(const hrmplan::Scene& sc, const hrmplan::ReferenceResult& r, const char* what) {
  const std::string w = what;
  if (!r.found) {
    FUZZ_CHECK(!r.message.empty(), w + ": not found without a message");
    return;
  }
  const auto& P = r.waypoints;
  FUZZ_CHECK(P.rows() >= 2 && P.allFinite(), w + ": bad waypoints");
  const V2 tip = sc.start_backbone.row(sc.robot.links).transpose();
  const double scale = scene_scale(sc);
  const double eps = 1e-9 * scale;
  FUZZ_CHECK((V2(P.row(0).transpose()) - tip).norm() <= eps, w + ": does not start at the start tip");
  FUZZ_CHECK((V2(P.row(P.rows() - 1).transpose()) - sc.target).norm() <= sc.tolerance + eps,
             w + ": ends " + str((V2(P.row(P.rows() - 1).transpose()) - sc.target).norm()) + " from the target, tolerance " + str(sc.tolerance));
  double len = 0, dmin = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i + 1 < P.rows(); ++i) {
    len += (P.row(i + 1) - P.row(i)).norm();
    dmin = std::min(dmin, segment_scene_distance(P.row(i).transpose(), P.row(i + 1).transpose(), sc));
  }
  FUZZ_CHECK(std::abs(len - r.length) <= 1e-9 * std::max(len, scale), w + ": length " + str(r.length) + " != " + str(len));
  if (std::isfinite(dmin)) {
    FUZZ_CHECK(std::abs(dmin - r.min_distance) <= eps, w + ": min_distance " + str(r.min_distance) + " != recomputed " + str(dmin));
    // The first segment may start closer than the tip radius when the start tip already is, but
    // never closer than the start tip (reference_path.hpp); every other segment keeps the radius.
    const double d_start = segment_scene_distance(tip, tip, sc);
    for (Eigen::Index i = 0; i + 1 < P.rows(); ++i) {
      const double d = segment_scene_distance(P.row(i).transpose(), P.row(i + 1).transpose(), sc);
      const double need = i == 0 ? std::min(r.tip_radius, d_start) : r.tip_radius;
      FUZZ_CHECK(d >= need - eps, w + ": segment " + std::to_string(i) + " of the path comes within " + str(d) +
                                      " of an obstacle or wall; the tip disc has radius " + str(r.tip_radius) +
                                      ", the start tip is " + str(d_start) + " from the nearest");
    }
  }
}

void check_plan_result(const hrmplan::Scene& sc, const hrmplan::PlannerOptions& po, const hrmplan::PlannerResult& r) {
  const std::string w = std::string("plan_dse/") + hrmplan::to_string(po.method);
  const int links = sc.robot.links;
  const double L = sc.robot.link_length, hw = sc.robot.half_width;
  FUZZ_CHECK(r.status == hrmplan::PlanStatus::reached || r.status == hrmplan::PlanStatus::failed, w + ": bad status");
  if (!r) FUZZ_CHECK(!r.message.empty(), w + ": failed without a message");
  const auto& path = r.path;
  FUZZ_CHECK(path.rows() >= links + 1 && path.allFinite(), w + ": path shorter than the start or not finite");
  FUZZ_CHECK(path.topRows(links + 1) == sc.start_backbone, w + ": path does not start with the start backbone");
  // Reached or failed, the chain must be a valid plan path (formats.md).
  const std::string bad = hrmplan::FollowTheLeaderd::check_path(path, links, L);
  FUZZ_CHECK(bad.empty(), w + ": the node chain breaks the plan format: " + bad);

  hrmplan::Plan plan;
  FUZZ_NOTHROW(plan = hrmplan::to_plan(r));
  FUZZ_NOTHROW(hrmplan::validate_plan(plan, "fuzz.plan.json"));
  for (const auto& f : plan.frames) {
    FUZZ_CHECK(std::isfinite(f.s) && f.backbone.allFinite() && f.base.allFinite() && f.joints.allFinite(), w + ": non-finite frame");
    FUZZ_CHECK(!f.arm_joints || f.arm_joints->allFinite(), w + ": non-finite arm joints");
  }
  if (!r) return;

  const double scale = scene_scale(sc);
  FUZZ_CHECK(r.message.empty(), w + ": reached with a message: " + r.message);
  const V2 end = path.row(path.rows() - 1).transpose();
  FUZZ_CHECK((end - sc.target).norm() <= sc.tolerance * (1 + 1e-9) + 1e-12 * scale,
             w + ": reached but the tip ends " + str((end - sc.target).norm()) + " from the target");
  const double limit = std::min(sc.robot.joint_limit, kPi / 2);
  for (const auto& f : plan.frames)
    FUZZ_CHECK(f.joints.cwiseAbs().maxCoeff() <= limit + 1e-6, w + ": a frame's joint bends " +
                                                                   str(f.joints.cwiseAbs().maxCoeff()) + " > limit " + str(limit));

  // Independent clearance: the exact FollowTheLeader motion's conservative sweep, finer tolerance.
  const hrmplan::FollowTheLeaderd motion(path, links, L, hrmplan::NodeSpacing::plan, limit);
  if (sc.obstacles.empty() && sc.walls.empty()) return;
  if (!(motion.length() > 0)) {
    // No travel (target within tolerance of the start tip): check the links at rest directly
    // (LinkSweep of a zero-length motion was once empty, README finding 7).
    double rest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < links; ++k)
      rest = std::min(rest, segment_scene_distance(path.row(k).transpose(), path.row(k + 1).transpose(), sc) - hw);
    FUZZ_CHECK(rest > 0, w + ": reached without moving, but the start backbone's clearance is " + str(rest));
    return;
  }
  const double tol = 1e-4 * L;
  std::optional<hrmplan::LinkSweep> sweep;
  FUZZ_NOTHROW(sweep.emplace(motion, hw, tol));
  const hrmplan::PreparedScene prepared(sc);
  const hrmplan::SceneClearance c = hrmplan::scene_clearance(sweep->region(), prepared);
  FUZZ_CHECK(c.distance >= 0, w + ": reached plan's independent clearance is " + str(c.distance));
  const double guard = sweep->region().error_bound() + 64 * std::numeric_limits<double>::epsilon() * (scale + hw);
  if (po.verify && std::isfinite(r.min_clearance))
    FUZZ_CHECK(r.min_clearance <= c.distance + guard + 1e-3 * L * 1e-6,
               w + ": planner's min_clearance " + str(r.min_clearance) + " above the independent " + str(c.distance));
  // The sweep's clearance never exceeds the true capsule clearance at any instant (sampled).
  const double S = motion.length();
  const int samples = std::min(64, 8 * int(path.rows() - links));
  double truth = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= samples; ++k) {
    const auto bb = motion.backbone(S * k / samples);
    for (Eigen::Index j = 0; j + 1 < bb.rows(); ++j)
      truth = std::min(truth, segment_scene_distance(bb.row(j).transpose(), bb.row(j + 1).transpose(), sc) - hw);
  }
  FUZZ_CHECK(c.distance <= truth + 1e-9 * scale,
             w + ": sweep clearance " + str(c.distance) + " above the sampled true clearance " + str(truth));
}

// The raw numbers of a scene the writer refuses (an invalid polygon, say), for reproducing it.
void dump_scene(const hrmplan::Scene& sc) {
  auto rows = [](const char* what, const hrmplan::Points2& p) {
    std::fprintf(stderr, "  %s:", what);
    for (Eigen::Index i = 0; i < p.rows(); ++i) std::fprintf(stderr, " [%.17g, %.17g]", p(i, 0), p(i, 1));
    std::fprintf(stderr, "\n");
  };
  const auto& rb = sc.robot;
  std::fprintf(stderr, "  robot: links %d L %.17g hw %.17g limit %.17g; target [%.17g, %.17g] tolerance %.17g\n", rb.links,
               rb.link_length, rb.half_width, rb.joint_limit, sc.target.x(), sc.target.y(), sc.tolerance);
  rows("start", sc.start_backbone);
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<hrmplan::Circle>(&o))
      std::fprintf(stderr, "  circle [%.17g, %.17g] r %.17g\n", c->center.x(), c->center.y(), c->radius);
    else rows("polygon", std::get<hrmplan::Polygon>(o).points);
  }
  for (const auto& w : sc.walls) {
    if (const auto* a = std::get_if<hrmplan::Arc>(&w))
      std::fprintf(stderr, "  arc [%.17g, %.17g] r %.17g from %.17g to %.17g\n", a->center.x(), a->center.y(), a->radius, a->start, a->end);
    else rows("polyline", std::get<hrmplan::Polyline>(w).points);
  }
}

void run(const hrmplan::Scene& sc, FuzzedDataProvider& in) {
  hrmplan::PlannerOptions po;
  hrmplan::ReferenceOptions ro;
  decode_options(in, po, ro);
  if (verbose()) {
    try {
      std::fprintf(stderr, "scene:\n%s\n", hrmplan::format_scene(sc).c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scene (not writable: %s):\n", e.what());
      dump_scene(sc);
    }
    std::fprintf(stderr, "reference %s iters %d pop %d waypoints %d cells %d tip_margin %g; planner %s iters %lld backtracks %d "
                 "nodes %d tries %d dtheta %g look_ahead %d/%d verify %d margin %g sweep_tol %g\n",
                 hrmplan::to_string(ro.method), ro.max_iterations, ro.population, ro.waypoints, ro.max_grid_cells, ro.tip_margin,
                 hrmplan::to_string(po.method), po.max_iterations, po.max_backtracks, po.max_nodes, po.tries, po.delta_theta,
                 int(po.look_ahead), po.look_ahead_tries, int(po.verify), po.clearance_margin, po.sweep_tolerance);
  }
  hrmplan::ReferenceResult ref;
  if (verbose()) {
    try {
      hrmplan::validate_reference_scene(sc);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rejected: %s\n", e.what());
    }
  }
  if (!FUZZ_TRY(ref = hrmplan::plan_reference_path(sc, ro))) return;  // an invalid scene: rejected
  check_reference(sc, ref, hrmplan::to_string(ro.method));
  // The scene passed the reference planner's validation, so plan_dse must accept it too.
  hrmplan::PlannerResult res;
  if (!FUZZ_TRY(res = hrmplan::plan_dse(sc, po))) return;
  check_plan_result(sc, po, res);
  if (verbose())
    std::fprintf(stderr, "reference found %d (%s); plan %s: %s (%ld nodes, %lld iterations)\n", int(ref.found), ref.message.c_str(),
                 res.status.str(), res.message.c_str(), long(res.path.rows() - sc.robot.links - 1), res.iterations);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  if (size > 0 && data[0] == '{') {
    hrmplan::Scene sc;
    const std::string text(reinterpret_cast<const char*>(data), size);
    bool ok = false;
    if (!FUZZ_TRY(ok = [&] {
          auto any = hrmplan::parse_any_scene(text, "fuzz.scene.json");
          if (auto* s = std::get_if<hrmplan::Scene>(&any)) sc = *s;
          else return false;
          return true;
        }()))
      return 0;
    if (!ok || !small_enough(sc)) return 0;
    run(sc, in);  // options from the text's tail bytes
  } else {
    const hrmplan::Scene sc = decode_scene(in);
    run(sc, in);
  }
  return 0;
}
