// Plan files: `hrmplan-plan/1` (formats.md).
#include "hrmplan/io/plan_io.hpp"

#include "detail/json_io.hpp"
#include "detail/validate.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"

#include <cmath>

namespace hrmplan {

namespace {

using detail::json_io::fail;
using detail::json_io::fmt;
using detail::json_io::Node;
using detail::json_io::ojson;
using detail::json_io::to_json;

constexpr const char* kPlanFormat = "hrmplan-plan/1";
constexpr double kPathTolerance = 1e-6;     // formats.md: node spacing within 1e-6 relative
constexpr double kFrameTolerance = 2e-4;    // frames match the motion within 1e-4 L per point

template <class Points>
double tip_travel(const Points& path, int links) {
  double total = 0;
  for (Eigen::Index i = links; i + 1 < path.rows(); ++i) total += (path.row(i + 1) - path.row(i)).norm();
  return total;
}

template <class Points>
void validate_path(const Points& path, const PlanarRobot& r, const std::string& file) {
  const Eigen::Index k = path.rows();
  if (k < r.links + 1)
    fail(file, "path",
         "needs at least links+1 = " + std::to_string(r.links + 1) + " points (the start backbone), got " +
             std::to_string(k));
  for (Eigen::Index i = 0; i < k; ++i)
    for (int c = 0; c < int(path.cols()); ++c)
      if (!std::isfinite(path(i, c)))
        fail(file, "path[" + std::to_string(i) + "][" + std::to_string(c) + "]", "must be a finite number, got " + fmt(path(i, c)));
  const double L = r.link_length;
  for (Eigen::Index i = 0; i + 1 < k; ++i) {
    const double d = (path.row(i + 1) - path.row(i)).norm();
    const std::string where = "path[" + std::to_string(i + 1) + "]";
    const bool last_tip_segment = (i + 2 == k) && (i >= r.links);
    if (last_tip_segment) {
      if (!(d > 0)) fail(file, where, "the last node coincides with the one before it (a zero-length last segment)");
      if (d > L * (1 + kPathTolerance))
        fail(file, where, "the last segment may be shorter than link_length = " + fmt(L) + ", not longer; got " + fmt(d));
    } else if (std::abs(d - L) > kPathTolerance * L) {
      fail(file, where,
           "must be link_length = " + fmt(L) + " from path[" + std::to_string(i) + "] (within 1e-6 relative), got " + fmt(d));
    }
  }
}

PlanarRobot parse_plan_robot(const Node& n) {
  n.expect_object();
  PlanarRobot r;
  if (auto v = n.get("links")) {
    const long long links = v->integer();
    if (links < 2 || links > 100000) v->fail("must be an integer >= 2, got " + std::to_string(links));
    r.links = int(links);
  }
  if (auto v = n.get("link_length")) r.link_length = v->number();
  if (auto v = n.get("half_width")) r.half_width = v->number();
  if (auto v = n.get("joint_limit")) r.joint_limit = v->number();
  r.joint_limit = detail::normalise_joint_limit(r.joint_limit);
  detail::validate_robot(r, n.file(), n.path());
  return r;
}

Eigen::VectorXd parse_numbers(const Node& n, std::size_t count, const std::string& what) {
  n.expect_array();
  if (n.size() != count)
    n.fail("expected " + std::to_string(count) + " " + what + ", got " + std::to_string(n.size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) v[Eigen::Index(i)] = n[i].number();
  return v;
}

// The blocks every plan has (format, status, message, units, robot), into `p` (Plan or Plan3).
template <class P>
void parse_plan_head(const Node& root, P& p) {
  root.expect_object();
  {
    const Node f = root.at("format");
    const std::string s = f.string();
    if (s != kPlanFormat) f.fail(std::string("expected \"") + kPlanFormat + "\", got \"" + s + "\"");
  }
  {
    const Node st = root.at("status");
    const auto status = PlanStatus::from_string(st.string());
    if (!status) st.fail("expected \"reached\" or \"failed\", got \"" + st.string() + "\"");
    p.status = *status;
  }
  if (auto m = root.get("message")) p.message = m->string();
  if (auto u = root.get("units")) {
    p.units = u->string();
    if (p.units->empty()) u->fail("must be a non-empty string");
  }
  p.robot = parse_plan_robot(root.at("robot"));
}

void parse_stats(const Node& root, PlanStats& stats) {
  if (auto st = root.get("stats")) {
    st->expect_object();
    for (std::size_t i = 0; i < st->member_count(); ++i) {
      const std::string key = st->key(i);
      const Node v = st->member(i);
      if (key == "planning_time_ms") {
        stats.planning_time_ms = v.number();
      } else if (key == "min_clearance") {
        stats.min_clearance = v.number();
      } else if (key == "iterations") {
        stats.iterations = v.integer();
      } else if (v.is_number()) {
        stats.extra[key] = v.number();
      }  // other extra entries (strings, objects) are allowed and ignored
    }
  }
}

void validate_stats(const PlanStats& s, const std::string& file) {
  if (s.planning_time_ms && (!std::isfinite(*s.planning_time_ms) || *s.planning_time_ms < 0))
    fail(file, "stats.planning_time_ms", "must be a finite number >= 0, got " + fmt(*s.planning_time_ms));
  if (s.min_clearance && !std::isfinite(*s.min_clearance))
    fail(file, "stats.min_clearance", "must be a finite number, got " + fmt(*s.min_clearance));
  if (s.iterations && *s.iterations < 0)
    fail(file, "stats.iterations", "must be an integer >= 0, got " + std::to_string(*s.iterations));
  for (const auto& [key, value] : s.extra) {
    if (key == "planning_time_ms" || key == "min_clearance" || key == "iterations")
      fail(file, "stats." + key, "belongs in its own field, not in extra");
    if (!std::isfinite(value)) fail(file, "stats." + key, "must be a finite number, got " + fmt(value));
  }
}

// The blocks every plan writes first and last.
template <class P>
ojson format_plan_head(const P& p) {
  ojson j = ojson::object();
  j["format"] = kPlanFormat;
  if (p.units) j["units"] = *p.units;
  j["status"] = p.status.str();
  j["message"] = p.message;
  j["robot"] = ojson{{"links", p.robot.links},
                     {"link_length", p.robot.link_length},
                     {"half_width", p.robot.half_width},
                     {"joint_limit", p.robot.joint_limit}};
  j["path"] = to_json(p.path);
  return j;
}

ojson format_stats(const PlanStats& st) {
  ojson stats = ojson::object();
  if (st.planning_time_ms) stats["planning_time_ms"] = *st.planning_time_ms;
  if (st.min_clearance) stats["min_clearance"] = *st.min_clearance;
  if (st.iterations) stats["iterations"] = *st.iterations;
  for (const auto& [k, v] : st.extra) stats[k] = v;
  return stats;
}

// The number of components of the plan's path points (2 or 3), for telling the two apart; 0
// when the path is absent or not an array of arrays (the reader of either dimension then names
// the problem).
std::size_t path_dimension(const Node& root) {
  const auto path = root.get("path");
  if (!path || !path->is_array() || path->size() == 0 || !(*path)[0].is_array()) return 0;
  return (*path)[0].size();
}

void check_units_robot(const std::optional<std::string>& units, const PlanarRobot& robot, const std::string& scene_units,
                       const PlanarRobot& scene_robot, const std::string& file) {
  if (units && *units != scene_units)
    fail(file, "units", "\"" + *units + "\" does not match the scene's \"" + scene_units + "\"");
  if (robot.links != scene_robot.links)
    fail(file, "robot.links", std::to_string(robot.links) + " does not match the scene's " + std::to_string(scene_robot.links));
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b)); };
  if (!close(robot.link_length, scene_robot.link_length))
    fail(file, "robot.link_length", fmt(robot.link_length) + " does not match the scene's " + fmt(scene_robot.link_length));
  if (!close(robot.half_width, scene_robot.half_width))
    fail(file, "robot.half_width", fmt(robot.half_width) + " does not match the scene's " + fmt(scene_robot.half_width));
}

}  // namespace

void validate_plan(const Plan& p, const std::string& file) {
  if (p.units && p.units->empty()) fail(file, "units", "must be a non-empty string");
  detail::validate_robot(p.robot, file, "robot");
  validate_path(p.path, p.robot, file);
  const double total = tip_travel(p.path, p.robot.links);
  const double L = p.robot.link_length;
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    const PlanFrame& f = p.frames[i];
    const std::string fp = "frames[" + std::to_string(i) + "]";
    if (!std::isfinite(f.s)) fail(file, fp + ".s", "must be a finite number, got " + fmt(f.s));
    if (f.s < -1e-4 * L || f.s > total + 1e-4 * L)
      fail(file, fp + ".s", "must be in [0, " + fmt(total) + "] (the tip's travel along path), got " + fmt(f.s));
    detail::validate_backbone(f.backbone, p.robot, kFrameTolerance, file, fp + ".backbone");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(f.base[k])) fail(file, fp + ".base[" + std::to_string(k) + "]", "must be a finite number, got " + fmt(f.base[k]));
    if (f.joints.size() != p.robot.links)
      fail(file, fp + ".joints",
           "expected " + std::to_string(p.robot.links) + " angles (robot.links), got " + std::to_string(f.joints.size()));
    for (Eigen::Index k = 0; k < f.joints.size(); ++k) {
      const double q = f.joints[k];
      if (!std::isfinite(q) || q < -M_PI - 1e-6 || q > M_PI + 1e-6)
        fail(file, fp + ".joints[" + std::to_string(k) + "]", "must be an angle in (-pi, pi], got " + fmt(q));
    }
    if (f.arm_joints) {
      if (f.arm_joints->size() != 2 * p.robot.links)
        fail(file, fp + ".arm_joints",
             "expected 2 x links = " + std::to_string(2 * p.robot.links) + " angles, got " +
                 std::to_string(f.arm_joints->size()));
      for (Eigen::Index k = 0; k < f.arm_joints->size(); ++k)
        if (!std::isfinite((*f.arm_joints)[k]))
          fail(file, fp + ".arm_joints[" + std::to_string(k) + "]", "must be a finite number, got " + fmt((*f.arm_joints)[k]));
    }
  }
  validate_stats(p.stats, file);
}

namespace {

Plan parse_plan_node(const Node& root) {
  const std::string& file = root.file();
  root.expect_object();
  Plan p;
  parse_plan_head(root, p);
  if (path_dimension(root) == 3)
    root.at("path").fail("has 3-component points: this is a 3-D plan (read it with read_plan3 or read_any_plan)");
  p.path = root.at("path").points(2, 0);
  validate_path(p.path, p.robot, file);
  if (auto frames = root.get("frames")) {
    frames->expect_array();
    const std::size_t nb = std::size_t(p.robot.links) + 1;
    for (std::size_t i = 0; i < frames->size(); ++i) {
      const Node fn = (*frames)[i];
      fn.expect_object();
      PlanFrame f;
      f.s = fn.at("s").number();
      const Node bn = fn.at("backbone");
      f.backbone = bn.points(2, 0);
      if (std::size_t(f.backbone.rows()) != nb)
        bn.fail("expected links+1 = " + std::to_string(nb) + " points, got " + std::to_string(f.backbone.rows()));
      f.base = parse_numbers(fn.at("base"), 3, "numbers [x, y, heading]");
      f.joints = parse_numbers(fn.at("joints"), std::size_t(p.robot.links), "angles (robot.links)");
      if (auto a = fn.get("arm_joints")) f.arm_joints = parse_numbers(*a, 2 * std::size_t(p.robot.links), "angles (2 x links)");
      p.frames.push_back(std::move(f));
    }
  }
  parse_stats(root, p.stats);
  validate_plan(p, file);
  return p;
}

}  // namespace

Plan parse_plan(const std::string& text, const std::string& file) {
  const detail::json_io::Document doc(text, file);
  return parse_plan_node(Node(doc, file));
}

Plan read_plan(const std::string& path) { return parse_plan(detail::json_io::read_file(path), path); }

Plan read_plan(const std::string& path, const Scene& scene) {
  Plan p = read_plan(path);
  check_plan_matches_scene(p, scene, path);
  return p;
}

void check_plan_matches_scene(const Plan& p, const Scene& scene, const std::string& file) {
  check_units_robot(p.units, p.robot, scene.units, scene.robot, file);
}

std::string format_plan(const Plan& p) {
  validate_plan(p, "<plan being written>");
  ojson j = format_plan_head(p);
  ojson frames = ojson::array();
  for (const auto& f : p.frames) {
    ojson fj = ojson::object();
    fj["s"] = f.s;
    fj["backbone"] = to_json(f.backbone);
    fj["base"] = to_json(Eigen::VectorXd(f.base));
    fj["joints"] = to_json(f.joints);
    if (f.arm_joints) fj["arm_joints"] = to_json(*f.arm_joints);
    frames.push_back(std::move(fj));
  }
  j["frames"] = frames;
  j["stats"] = format_stats(p.stats);
  return detail::json_io::dump(j);
}

void write_plan(const std::string& path, const Plan& p) { detail::json_io::atomic_write(path, format_plan(p)); }

// ---------------------------------------------------------------------------------- 3-D plans

namespace {

constexpr double kBasePlaneTolerance = 1e-6;  // formats.md: the base's segments within 1e-6 L of z0
constexpr double kMotionTolerance = 1e-4;     // formats.md: frames match the motion within 1e-4 L

double angle_gap(double a, double b) {
  const double d = std::remainder(a - b, 2 * M_PI);
  return std::abs(d);
}

// The checks that need the motion (formats.md, "3-D scenes and plans"); skipped when the motion
// jumps or is undefined (a failing plan, the checker's verdict, not a malformed file).
void validate_plan3_motion(const Plan3& p, const std::string& file) {
  const int links = p.robot.links;
  const double L = p.robot.link_length;
  if (!FollowTheLeader3d::check_path(p.path, links, L).empty()) return;
  const FollowTheLeader3d motion(p.path, links, L);
  std::vector<PathPosition<double>> end;
  try {
    end = motion.positions(motion.length());
  } catch (const InvalidArgument&) {
    return;
  }
  // The base-plane rule: every segment the base point travels on, from path[0] to where it
  // ends (a base that ends exactly on a node has not travelled the next segment).
  const double z0 = p.path(0, 2);
  const int last = end[0].u > 0 ? end[0].segment : std::max(end[0].segment - 1, 0);
  for (int i = 0; i <= last; ++i) {
    const double dz = p.path(i + 1, 2) - z0;
    if (!(std::abs(dz) <= kBasePlaneTolerance * L))
      fail(file, "path[" + std::to_string(i + 1) + "]",
           "segment " + std::to_string(i) + " (path[" + std::to_string(i) + "] -> path[" + std::to_string(i + 1) +
               "]) leaves the base plane z = " + fmt(z0) + " by " + fmt(dz) +
               " (more than 1e-6 link_length), and the base point travels on it (the path may leave the base plane "
               "only where the base never goes)");
  }
  const Hrmd arm = [&] {
    try {
      return Hrmd(plan_arm_parameters(p.robot, p.units.value_or("mm")));
    } catch (const InvalidArgument& e) {
      fail(file, "robot", std::string("gives no arm model: ") + e.what());
    }
  }();
  const double tol = kMotionTolerance * L;
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    const PlanFrame3& f = p.frames[i];
    const std::string fp = "frames[" + std::to_string(i) + "]";
    std::vector<PathPosition<double>> pos;
    try {
      pos = motion.positions(std::clamp(f.s, 0.0, motion.length()));
    } catch (const InvalidArgument&) {
      continue;  // undefined there: the checker's verdict
    }
    for (int j = 0; j <= links; ++j) {
      const double d = (f.backbone.row(j).transpose() - motion.point(pos[size_t(j)])).norm();
      if (!(d <= tol))
        fail(file, fp + ".backbone[" + std::to_string(j) + "]",
             "is " + fmt(d) + " from the motion's point at s = " + fmt(f.s) + " (more than 1e-4 link_length)");
    }
    const double db = std::hypot(f.base[0] - f.backbone(0, 0), f.base[1] - f.backbone(0, 1));
    if (!(db <= tol))
      fail(file, fp + ".base", "[x, y] is " + fmt(db) + " from the backbone's first point (more than 1e-4 link_length)");
    // The heading of the segment the base lies on; on a node (within the frame tolerance), of either.
    const int seg = pos[0].segment;
    double gap = angle_gap(f.base[2], motion.heading_at(pos[0]));
    const Eigen::Vector3d b0 = motion.point(pos[0]);
    if (seg > 0 && (b0 - motion.node(seg)).norm() <= tol) gap = std::min(gap, angle_gap(f.base[2], motion.heading_at({seg - 1, 1.0})));
    if (seg + 2 < motion.nodes() && (b0 - motion.node(seg + 1)).norm() <= tol)
      gap = std::min(gap, angle_gap(f.base[2], motion.heading_at({seg + 1, 0.0})));
    if (!(gap <= 1e-6))
      fail(file, fp + ".base[2]",
           "heading " + fmt(f.base[2]) + " is not that of the path segment the base point lies on (" +
               fmt(motion.heading_at(pos[0])) + ", segment " + std::to_string(seg) + ")");
    const Points3 fk = backbone_of_arm_joints(arm, f.base, z0, f.arm_joints);
    for (int j = 0; j <= links; ++j) {
      const double d = (fk.row(j) - f.backbone.row(j)).norm();
      if (!(d <= tol))
        fail(file, fp + ".arm_joints",
             "the model's forward kinematics from the base frame puts point " + std::to_string(j) + " " + fmt(d) +
                 " from backbone[" + std::to_string(j) + "] (more than 1e-4 link_length)");
    }
  }
}

Plan3 parse_plan3_node(const Node& root) {
  const std::string& file = root.file();
  root.expect_object();
  Plan3 p;
  parse_plan_head(root, p);
  if (path_dimension(root) == 2)
    root.at("path").fail("has 2-component points: this is a planar plan (read it with read_plan or read_any_plan)");
  p.path = root.at("path").points(3, 0);
  validate_path(p.path, p.robot, file);
  if (auto frames = root.get("frames")) {
    frames->expect_array();
    const std::size_t nb = std::size_t(p.robot.links) + 1;
    for (std::size_t i = 0; i < frames->size(); ++i) {
      const Node fn = (*frames)[i];
      fn.expect_object();
      PlanFrame3 f;
      f.s = fn.at("s").number();
      const Node bn = fn.at("backbone");
      f.backbone = bn.points(3, 0);
      if (std::size_t(f.backbone.rows()) != nb)
        bn.fail("expected links+1 = " + std::to_string(nb) + " points, got " + std::to_string(f.backbone.rows()));
      f.base = parse_numbers(fn.at("base"), 3, "numbers [x, y, heading]");
      f.arm_joints = parse_numbers(fn.at("arm_joints"), 2 * std::size_t(p.robot.links), "angles (2 x links)");
      if (auto c = fn.get("cable_lengths")) {
        c->expect_array();
        if (c->size() == 0) c->fail("expected the robot model's cable lengths, got an empty list");
        f.cable_lengths = parse_numbers(*c, c->size(), "lengths");
      }
      p.frames.push_back(std::move(f));
    }
  }
  parse_stats(root, p.stats);
  validate_plan(p, file);
  return p;
}

}  // namespace

void validate_plan(const Plan3& p, const std::string& file) {
  if (p.units && p.units->empty()) fail(file, "units", "must be a non-empty string");
  detail::validate_robot(p.robot, file, "robot");
  validate_path(p.path, p.robot, file);
  const double total = tip_travel(p.path, p.robot.links);
  const double L = p.robot.link_length;
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    const PlanFrame3& f = p.frames[i];
    const std::string fp = "frames[" + std::to_string(i) + "]";
    if (!std::isfinite(f.s)) fail(file, fp + ".s", "must be a finite number, got " + fmt(f.s));
    if (f.s < -1e-4 * L || f.s > total + 1e-4 * L)
      fail(file, fp + ".s", "must be in [0, " + fmt(total) + "] (the tip's travel along path), got " + fmt(f.s));
    detail::validate_backbone(f.backbone, p.robot, kFrameTolerance, file, fp + ".backbone");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(f.base[k])) fail(file, fp + ".base[" + std::to_string(k) + "]", "must be a finite number, got " + fmt(f.base[k]));
    if (f.arm_joints.size() != 2 * p.robot.links)
      fail(file, fp + ".arm_joints",
           "expected 2 x links = " + std::to_string(2 * p.robot.links) + " angles, got " + std::to_string(f.arm_joints.size()));
    for (Eigen::Index k = 0; k < f.arm_joints.size(); ++k) {
      const double q = f.arm_joints[k];
      if (!std::isfinite(q) || q < -M_PI - 1e-6 || q > M_PI + 1e-6)
        fail(file, fp + ".arm_joints[" + std::to_string(k) + "]", "must be an angle in [-pi, pi], got " + fmt(q));
    }
    if (f.cable_lengths)
      for (Eigen::Index k = 0; k < f.cable_lengths->size(); ++k)
        if (!std::isfinite((*f.cable_lengths)[k]) || (*f.cable_lengths)[k] < 0)
          fail(file, fp + ".cable_lengths[" + std::to_string(k) + "]",
               "must be a finite length >= 0, got " + fmt((*f.cable_lengths)[k]));
  }
  validate_stats(p.stats, file);
  validate_plan3_motion(p, file);
}

Plan3 parse_plan3(const std::string& text, const std::string& file) {
  const detail::json_io::Document doc(text, file);
  return parse_plan3_node(Node(doc, file));
}

Plan3 read_plan3(const std::string& path) { return parse_plan3(detail::json_io::read_file(path), path); }

Plan3 read_plan3(const std::string& path, const Scene3& scene) {
  Plan3 p = read_plan3(path);
  check_plan_matches_scene(p, scene, path);
  return p;
}

AnyPlan parse_any_plan(const std::string& text, const std::string& file) {
  const detail::json_io::Document doc(text, file);
  const Node root(doc, file);
  root.expect_object();
  if (path_dimension(root) == 3) return parse_plan3_node(root);
  return parse_plan_node(root);
}

AnyPlan read_any_plan(const std::string& path) { return parse_any_plan(detail::json_io::read_file(path), path); }

void check_plan_matches_scene(const Plan3& p, const Scene3& scene, const std::string& file) {
  check_units_robot(p.units, p.robot, scene.units, scene.robot, file);
}

std::string format_plan(const Plan3& p) {
  validate_plan(p, "<plan being written>");
  ojson j = format_plan_head(p);
  ojson frames = ojson::array();
  for (const auto& f : p.frames) {
    ojson fj = ojson::object();
    fj["s"] = f.s;
    fj["backbone"] = to_json(f.backbone);
    fj["base"] = to_json(Eigen::VectorXd(f.base));
    fj["arm_joints"] = to_json(f.arm_joints);
    if (f.cable_lengths) fj["cable_lengths"] = to_json(*f.cable_lengths);
    frames.push_back(std::move(fj));
  }
  j["frames"] = frames;
  j["stats"] = format_stats(p.stats);
  return detail::json_io::dump(j);
}

void write_plan(const std::string& path, const Plan3& p) { detail::json_io::atomic_write(path, format_plan(p)); }

}  // namespace hrmplan
