// Scene files: `hrmplan-scene/1` (formats.md), dimension 2 and 3.
#include "hrmplan/io/scene_io.hpp"

#include "detail/json_io.hpp"
#include "detail/validate.hpp"
#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace hrmplan {

namespace {

using detail::json_io::fail;
using detail::json_io::fmt;
using detail::json_io::Node;
using detail::json_io::ojson;
using detail::json_io::to_json;
namespace fs = std::filesystem;

constexpr const char* kSceneFormat = "hrmplan-scene/1";
constexpr double kBasePlaneTolerance = 1e-6;  // formats.md: a 3-D start's first segment within 1e-6 L of z0

// ---------------------------------------------------------------------------------------------
// Value validation (shared by the reader and validate_scene()).

void check_finite(double v, const std::string& file, const std::string& path) {
  if (!std::isfinite(v)) fail(file, path, "must be a finite number, got " + fmt(v));
}

void check_positive(double v, const std::string& file, const std::string& path) {
  check_finite(v, file, path);
  if (!(v > 0)) fail(file, path, "must be > 0, got " + fmt(v));
}

template <class Derived>
void check_points_finite(const Eigen::MatrixBase<Derived>& p, const std::string& file, const std::string& path) {
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (Eigen::Index k = 0; k < p.cols(); ++k)
      if (!std::isfinite(p(i, k)))  // the key path is only spelled out for a message
        check_finite(p(i, k), file, path + "[" + std::to_string(i) + "][" + std::to_string(k) + "]");
}

void validate_polygon(const Points2& pts, const std::string& file, const std::string& path) {
  const Eigen::Index n = pts.rows();
  if (n < 3) fail(file, path, "a polygon needs at least 3 points, got " + std::to_string(n));
  check_points_finite(pts, file, path);
  using V = Vec2<double>;
  auto pt = [&](Eigen::Index i) -> V {  // i in [0, n]: point n is point 0
    const Eigen::Index k = i < n ? i : i - n;
    return V(pts(k, 0), pts(k, 1));
  };
  double scale = 0;
  for (Eigen::Index i = 0; i < n; ++i) scale = std::max(scale, pt(i).cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < n; ++i) {
    if ((pt(i + 1) - pt(i)).norm() <= 1e-12 * std::max(scale, 1.0))
      fail(file, path, "polygon points [" + std::to_string(i) + "] and [" + std::to_string((i + 1) % n) +
                           "] coincide (a zero-length edge)");
  }
  double area2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) area2 += pt(i).x() * pt(i + 1).y() - pt(i + 1).x() * pt(i).y();
  if (std::abs(area2) <= 1e-12 * std::max(scale * scale, 1.0)) fail(file, path, "polygon has zero area (all points on a line)");
  // Simple polygon: no two non-adjacent edges share a point, and adjacent edges only share
  // their common vertex (no fold-back along the same line). Only edges whose boxes overlap can
  // fail either test (segments_intersect is false for disjoint boxes; adjacent edges always
  // overlap), so a BVH over the edge boxes lists the candidate pairs: O(n log n + pairs), about
  // linear for an outline. The first failing pair in (i, j) order is reported, as an all-pairs
  // scan would.
  std::vector<Box2> boxes(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) boxes[std::size_t(i)] = segment_box(pt(i), pt(i + 1));
  const BoxTree tree(std::move(boxes));
  Eigen::Index fi = n, fj = n;  // first failing pair so far
  bool fold = false;
  tree.overlapping_pairs([&](int pi, int pj) {
    const Eigen::Index i = pi, j = pj;
    if (i > fi || (i == fi && j > fj)) return;
    const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
    const V a0 = pt(i), a1 = pt(i + 1), b0 = pt(j), b1 = pt(j + 1);
    if (adjacent) {
      // Shared vertex v; the other ends must not lie on the other edge.
      const V v = (j == i + 1) ? a1 : a0;
      const V pa = (j == i + 1) ? a0 : a1;
      const V pb = (j == i + 1) ? b1 : b0;
      const V da = pa - v, db = pb - v;
      const double cross = da.x() * db.y() - da.y() * db.x();
      if (std::abs(cross) <= 1e-12 * da.norm() * db.norm() && da.dot(db) > 0) {
        fi = i, fj = j, fold = true;
      }
      return;
    }
    if (segments_intersect(a0, a1, b0, b1)) fi = i, fj = j, fold = false;
  });
  if (fi == n) return;
  const std::string i = std::to_string(fi), j = std::to_string(fj);
  if (fold) fail(file, path, "polygon is self-intersecting: edges " + i + " and " + j + " fold back over each other");
  fail(file, path, "polygon is self-intersecting: edge " + i + " (points[" + i + "]-points[" + std::to_string((fi + 1) % n) +
                       "]) meets edge " + j + " (points[" + j + "]-points[" + std::to_string((fj + 1) % n) + "])");
}

void validate_arc(const Arc& a, const std::string& file, const std::string& path) {
  check_points_finite(a.center.transpose(), file, path + ".center");
  check_positive(a.radius, file, path + ".radius");
  check_finite(a.start, file, path + ".start");
  check_finite(a.end, file, path + ".end");
  if (a.start == a.end) fail(file, path, "arc start = end = " + fmt(a.start) + " (an empty arc)");
  const double two_pi = 2 * M_PI;
  if (a.end < a.start) {
    // A negative span wraps (counter-clockwise from start round to end); a multiple of 2 pi
    // would be an empty arc.
    const double span = std::fmod(a.end - a.start, two_pi);
    if (std::abs(span) <= 1e-12)
      fail(file, path, "arc end " + fmt(a.end) + " is start " + fmt(a.start) + " minus a multiple of 2 pi (an empty arc)");
  }
}

void validate_polyline(const Points2& pts, const std::string& file, const std::string& path) {
  if (pts.rows() < 2) fail(file, path, "a polyline needs at least 2 points, got " + std::to_string(pts.rows()));
  check_points_finite(pts, file, path);
  for (Eigen::Index i = 0; i + 1 < pts.rows(); ++i)
    if ((pts.row(i + 1) - pts.row(i)).norm() == 0.0)
      fail(file, path, "polyline points [" + std::to_string(i) + "] and [" + std::to_string(i + 1) + "] coincide");
}

void validate_rotation(const Matrix3r& r, const std::string& file, const std::string& path) {
  check_points_finite(r, file, path);
  const double orth = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-6) fail(file, path, "must be orthonormal (R R^T = I within 1e-6), off by " + fmt(orth));
  if (r.determinant() < 0) fail(file, path, "must be a proper rotation (det +1), got det " + fmt(r.determinant()));
}

template <class SceneT>
void validate_common(const SceneT& sc, const std::string& file) {
  if (sc.units.empty()) fail(file, "units", "must be a non-empty string");
  detail::validate_robot(sc.robot, file, "robot");
  detail::validate_backbone(sc.start_backbone, sc.robot, 1e-6, file, "start.backbone");
  check_points_finite(sc.target.transpose(), file, "target");
  check_positive(sc.tolerance, file, "tolerance");
  if (sc.reference) {
    if (sc.reference->rows() < 1) fail(file, "reference", "needs at least 1 point, got 0");
    check_points_finite(*sc.reference, file, "reference");
  }
}

// ---------------------------------------------------------------------------------------------
// Parsing.

PlanarRobot parse_robot_block(const std::optional<Node>& n) {
  PlanarRobot r;
  if (!n) return r;
  n->expect_object();
  if (auto v = n->get("links")) {
    const long long links = v->integer();
    if (links < 2 || links > 100000) v->fail("must be an integer >= 2, got " + std::to_string(links));
    r.links = int(links);
  }
  if (auto v = n->get("link_length")) r.link_length = v->number();
  if (auto v = n->get("half_width")) r.half_width = v->number();
  if (auto v = n->get("joint_limit")) r.joint_limit = v->number();
  r.joint_limit = detail::normalise_joint_limit(r.joint_limit);
  detail::validate_robot(r, n->file(), n->path());
  return r;
}

std::string check_format(const Node& root, const char* expected) {
  root.expect_object();
  const Node f = root.at("format");
  const std::string s = f.string();
  if (s != expected) f.fail(std::string("expected \"") + expected + "\", got \"" + s + "\"");
  return s;
}

int parse_dimension(const Node& root) {
  auto d = root.get("dimension");
  if (!d) return 2;
  const long long v = d->integer();
  if (v != 2 && v != 3) d->fail("must be 2 or 3, got " + std::to_string(v));
  return int(v);
}

template <class SceneT>
void parse_common(const Node& root, int dim, SceneT& sc) {
  if (auto u = root.get("units")) {
    sc.units = u->string();
    if (sc.units.empty()) u->fail("must be a non-empty string");
  }
  sc.robot = parse_robot_block(root.get("robot"));
  sc.target = root.at("target").vector(dim);
  if (auto t = root.get("tolerance")) {
    sc.tolerance = t->number();
    if (!(sc.tolerance > 0)) t->fail("must be > 0, got " + fmt(sc.tolerance));
  }
  if (auto r = root.get("reference")) sc.reference = r->points(dim, 1);
}

Eigen::MatrixXd parse_start(const Node& root, int dim, const PlanarRobot& robot) {
  const Node start = root.at("start");
  start.expect_object();
  if (auto bb = start.get("backbone")) {
    auto pts = bb->points(dim, 0);
    if (pts.rows() != robot.links + 1)
      bb->fail("expected links+1 = " + std::to_string(robot.links + 1) + " points (robot.links = " +
               std::to_string(robot.links) + "), got " + std::to_string(pts.rows()));
    return pts;
  }
  if (dim == 3 && (start.has("base") || start.has("height") || start.has("arm_joints"))) {
    // formats.md: {base: [x, y, heading], height: z0, arm_joints}: the model's forward
    // kinematics from the base frame [Rz(heading), (x, y, z0)].
    if (start.has("joints") || start.has("heading"))
      start.fail("\"joints\" and \"heading\" belong to the planar start form; a dimension 3 scene takes "
                 "start.backbone or {\"base\": [x, y, heading], \"height\": z0, \"arm_joints\": [2 x links angles]}");
    const Eigen::Vector3d base = start.at("base").vec3();
    const double z0 = start.at("height").number();
    const Node an = start.at("arm_joints");
    an.expect_array();
    if (an.size() != 2 * std::size_t(robot.links))
      an.fail("expected 2 x links = " + std::to_string(2 * robot.links) + " angles (the arm's own joints), got " +
              std::to_string(an.size()));
    Eigen::VectorXd q(2 * robot.links);
    for (int k = 0; k < 2 * robot.links; ++k) q[k] = an[std::size_t(k)].number();
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(base[k])) start.at("base")[std::size_t(k)].fail("must be a finite number, got " + fmt(base[k]));
    if (!std::isfinite(z0)) start.at("height").fail("must be a finite number, got " + fmt(z0));
    detail::validate_robot(robot, start.file(), "robot");
    Points3 bb;
    try {
      bb = backbone_of_arm_joints(Hrmd(plan_arm_parameters(robot)), base, z0, q);
    } catch (const InvalidArgument& e) {
      an.fail(std::string("the robot model cannot place them: ") + e.what());
    }
    const double dz = bb(1, 2) - bb(0, 2);
    if (!(std::abs(dz) <= kBasePlaneTolerance * robot.link_length))
      an.fail("the backbone they give leaves the base plane on its first segment (dz = " + fmt(dz) +
              ", more than 1e-6 link_length): pair 0 must not bend the first link out of the base plane, since the base "
              "drives along it");
    return bb;
  }
  if (start.has("base") || start.has("joints") || start.has("heading")) {
    if (dim != 2)
      start.fail("the {base, heading, joints} form is planar; a dimension 3 scene takes start.backbone or "
                 "{\"base\": [x, y, heading], \"height\": z0, \"arm_joints\": [2 x links angles]}");
    const Eigen::Vector2d base = start.at("base").vec2();
    const double heading = start.at("heading").number();
    const Node jn = start.at("joints");
    jn.expect_array();
    if (jn.size() != std::size_t(robot.links))
      jn.fail("expected " + std::to_string(robot.links) + " angles (robot.links), got " + std::to_string(jn.size()));
    Eigen::VectorXd q(robot.links);
    for (int k = 0; k < robot.links; ++k) q[k] = jn[std::size_t(k)].number();
    return planar_backbone<double>(base, heading, q, robot.link_length);
  }
  if (dim == 3)
    start.fail("expected \"backbone\" (links+1 points) or \"base\" [x, y, heading], \"height\" and \"arm_joints\"");
  start.fail("expected \"backbone\" (links+1 points) or \"base\", \"heading\" and \"joints\"");
}

Scene parse_scene2(const Node& root) {
  Scene sc;
  sc.dimension = 2;
  parse_common(root, 2, sc);
  sc.start_backbone = parse_start(root, 2, sc.robot);
  if (auto obs = root.get("obstacles")) {
    obs->expect_array();
    for (std::size_t i = 0; i < obs->size(); ++i) {
      const Node o = (*obs)[i];
      o.expect_object();
      const Node tn = o.at("type");
      const std::string type = tn.string();
      if (type == "circle") {
        Circle c;
        c.center = o.at("center").vec2();
        c.radius = o.at("radius").number();
        sc.obstacles.emplace_back(c);
      } else if (type == "polygon") {
        Polygon p;
        p.points = o.at("points").points(2, 0);
        sc.obstacles.emplace_back(p);
      } else if (type == "sphere" || type == "cylinder" || type == "box" || type == "mesh") {
        tn.fail("\"" + type + "\" needs \"dimension\": 3; a planar scene takes \"circle\" or \"polygon\"");
      } else {
        tn.fail("unknown obstacle type \"" + type + "\"; expected \"circle\" or \"polygon\"");
      }
    }
  }
  if (auto walls = root.get("walls")) {
    walls->expect_array();
    for (std::size_t i = 0; i < walls->size(); ++i) {
      const Node w = (*walls)[i];
      w.expect_object();
      const Node tn = w.at("type");
      const std::string type = tn.string();
      if (type == "arc") {
        Arc a;
        a.center = w.at("center").vec2();
        a.radius = w.at("radius").number();
        a.start = w.at("start").number();
        a.end = w.at("end").number();
        sc.walls.emplace_back(a);
      } else if (type == "polyline") {
        Polyline p;
        p.points = w.at("points").points(2, 0);
        sc.walls.emplace_back(p);
      } else {
        tn.fail("unknown wall type \"" + type + "\"; expected \"arc\" or \"polyline\"");
      }
    }
  }
  validate_scene(sc, root.file());
  return sc;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

fs::path scene_directory(const std::string& source_name) {
  const fs::path p(source_name);
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

Scene3 parse_scene3_node(const Node& root) {
  Scene3 sc;
  parse_common(root, 3, sc);
  sc.start_backbone = parse_start(root, 3, sc.robot);
  if (auto walls = root.get("walls")) {
    walls->expect_array();
    if (walls->size() > 0) walls->fail("a dimension 3 scene takes no walls (walls are planar arcs and polylines)");
  }
  if (auto obs = root.get("obstacles")) {
    obs->expect_array();
    for (std::size_t i = 0; i < obs->size(); ++i) {
      const Node o = (*obs)[i];
      o.expect_object();
      const Node tn = o.at("type");
      const std::string type = tn.string();
      if (type == "sphere") {
        Sphere s;
        s.center = o.at("center").vec3();
        s.radius = o.at("radius").number();
        sc.obstacles.emplace_back(s);
      } else if (type == "cylinder") {
        Cylinder c;
        c.center = o.at("center").vec3();
        c.axis = o.at("axis").vec3();
        c.radius = o.at("radius").number();
        c.length = o.at("length").number();
        sc.obstacles.emplace_back(c);
      } else if (type == "box") {
        Box b;
        b.center = o.at("center").vec3();
        b.size = o.at("size").vec3();
        if (auto r = o.get("rotation")) {
          // Row-major 3x3: [[r00, r01, r02], [r10, ...], [r20, ...]] or the flat 9 numbers.
          r->expect_array();
          if (r->size() == 9) {
            for (int k = 0; k < 9; ++k) b.rotation(k / 3, k % 3) = (*r)[std::size_t(k)].number();
          } else if (r->size() == 3) {
            for (int row = 0; row < 3; ++row) b.rotation.row(row) = (*r)[std::size_t(row)].vec3().transpose();
          } else {
            r->fail("expected a 3x3 row-major matrix (3 rows of 3 numbers, or 9 numbers), got " +
                    std::to_string(r->size()) + " entries");
          }
        }
        sc.obstacles.emplace_back(b);
      } else if (type == "mesh") {
        Mesh m;
        const Node fn = o.at("file");
        m.file = fn.string();
        if (m.file.empty()) fn.fail("must be a non-empty path");
        const fs::path rel(m.file);
        m.resolved_path = (rel.is_absolute() ? rel : scene_directory(root.file()) / rel).lexically_normal().string();
        const std::string ext = lower(rel.extension().string());
        if (ext != ".stl" && ext != ".obj") fn.fail("expected an .stl or .obj file, got \"" + m.file + "\"");
        std::error_code ec;
        if (!fs::is_regular_file(m.resolved_path, ec))
          fn.fail("no such file \"" + m.file + "\" (looked for " + m.resolved_path + ")");
        sc.obstacles.emplace_back(m);
      } else if (type == "circle" || type == "polygon") {
        tn.fail("\"" + type + "\" is planar; a dimension 3 scene takes \"sphere\", \"cylinder\", \"box\" or \"mesh\"");
      } else {
        tn.fail("unknown obstacle type \"" + type + "\"; expected \"sphere\", \"cylinder\", \"box\" or \"mesh\"");
      }
    }
  }
  validate_scene(sc, root.file());
  return sc;
}

AnyScene parse_any_node(const Node& root) {
  check_format(root, kSceneFormat);
  if (parse_dimension(root) == 3) return parse_scene3_node(root);
  return parse_scene2(root);
}

ojson robot_json(const PlanarRobot& r) {
  ojson j = ojson::object();
  j["links"] = r.links;
  j["link_length"] = r.link_length;
  j["half_width"] = r.half_width;
  j["joint_limit"] = r.joint_limit;
  return j;
}

ojson vec_json(const Eigen::VectorXd& v) { return to_json(v); }

}  // namespace

// -----------------------------------------------------------------------------------------------

void validate_scene(const Scene& sc, const std::string& file) {
  if (sc.dimension != 2) fail(file, "dimension", "a planar Scene has dimension 2, got " + std::to_string(sc.dimension));
  validate_common(sc, file);
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const std::string path = "obstacles[" + std::to_string(i) + "]";
    if (const auto* c = std::get_if<Circle>(&sc.obstacles[i])) {
      check_points_finite(c->center.transpose(), file, path + ".center");
      check_positive(c->radius, file, path + ".radius");
    } else {
      validate_polygon(std::get<Polygon>(sc.obstacles[i]).points, file, path + ".points");
    }
  }
  for (std::size_t i = 0; i < sc.walls.size(); ++i) {
    const std::string path = "walls[" + std::to_string(i) + "]";
    if (const auto* a = std::get_if<Arc>(&sc.walls[i])) {
      validate_arc(*a, file, path);
    } else {
      validate_polyline(std::get<Polyline>(sc.walls[i]).points, file, path + ".points");
    }
  }
}

void validate_scene(const Scene3& sc, const std::string& file) {
  validate_common(sc, file);
  // formats.md: the start backbone's first segment lies in the base plane (the base drives along it).
  const double dz = sc.start_backbone(1, 2) - sc.start_backbone(0, 2);
  if (!(std::abs(dz) <= kBasePlaneTolerance * sc.robot.link_length))
    fail(file, "start.backbone[1]",
         "the first segment (start.backbone[0] -> [1]) must lie in the base plane z = " + fmt(sc.start_backbone(0, 2)) +
             " (|dz| <= 1e-6 link_length; the base drives along it), got dz = " + fmt(dz));
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const std::string path = "obstacles[" + std::to_string(i) + "]";
    const auto& o = sc.obstacles[i];
    if (const auto* s = std::get_if<Sphere>(&o)) {
      check_points_finite(s->center.transpose(), file, path + ".center");
      check_positive(s->radius, file, path + ".radius");
    } else if (const auto* c = std::get_if<Cylinder>(&o)) {
      check_points_finite(c->center.transpose(), file, path + ".center");
      check_points_finite(c->axis.transpose(), file, path + ".axis");
      if (!(c->axis.norm() > 0)) fail(file, path + ".axis", "must be a non-zero vector");
      check_positive(c->radius, file, path + ".radius");
      check_positive(c->length, file, path + ".length");
    } else if (const auto* b = std::get_if<Box>(&o)) {
      check_points_finite(b->center.transpose(), file, path + ".center");
      for (int k = 0; k < 3; ++k) check_positive(b->size[k], file, path + ".size[" + std::to_string(k) + "]");
      validate_rotation(b->rotation, file, path + ".rotation");
    } else {
      const auto& m = std::get<Mesh>(o);
      if (m.file.empty()) fail(file, path + ".file", "must be a non-empty path");
      const std::string ext = lower(fs::path(m.file).extension().string());
      if (ext != ".stl" && ext != ".obj") fail(file, path + ".file", "expected an .stl or .obj file, got \"" + m.file + "\"");
    }
  }
}

Scene parse_scene(const std::string& text, const std::string& source_name) {
  const detail::json_io::Document doc(text, source_name);
  const Node root(doc, source_name);
  check_format(root, kSceneFormat);
  if (parse_dimension(root) != 2)
    root.at("dimension").fail("this is a dimension 3 scene: read it with read_scene3 or read_any_scene");
  return parse_scene2(root);
}

Scene3 parse_scene3(const std::string& text, const std::string& source_name) {
  const detail::json_io::Document doc(text, source_name);
  const Node root(doc, source_name);
  check_format(root, kSceneFormat);
  if (parse_dimension(root) != 3) {
    if (root.has("dimension")) root.at("dimension").fail("this is a planar scene: read it with read_scene or read_any_scene");
    fail(source_name, "dimension", "absent, so 2: this is a planar scene (read it with read_scene or read_any_scene)");
  }
  return parse_scene3_node(root);
}

AnyScene parse_any_scene(const std::string& text, const std::string& source_name) {
  const detail::json_io::Document doc(text, source_name);
  return parse_any_node(Node(doc, source_name));
}

Scene read_scene(const std::string& path) { return parse_scene(detail::json_io::read_file(path), path); }
Scene3 read_scene3(const std::string& path) { return parse_scene3(detail::json_io::read_file(path), path); }
AnyScene read_any_scene(const std::string& path) { return parse_any_scene(detail::json_io::read_file(path), path); }

std::string format_scene(const Scene& sc) {
  validate_scene(sc, "<scene being written>");
  ojson j = ojson::object();
  j["format"] = kSceneFormat;
  j["units"] = sc.units;
  j["dimension"] = 2;
  j["robot"] = robot_json(sc.robot);
  j["start"] = ojson{{"backbone", to_json(sc.start_backbone)}};
  j["target"] = vec_json(sc.target);
  j["tolerance"] = sc.tolerance;
  ojson obs = ojson::array();
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) {
      obs.push_back(ojson{{"type", "circle"}, {"center", vec_json(c->center)}, {"radius", c->radius}});
    } else {
      obs.push_back(ojson{{"type", "polygon"}, {"points", to_json(std::get<Polygon>(o).points)}});
    }
  }
  j["obstacles"] = obs;
  ojson walls = ojson::array();
  for (const auto& w : sc.walls) {
    if (const auto* a = std::get_if<Arc>(&w)) {
      walls.push_back(ojson{{"type", "arc"}, {"center", vec_json(a->center)}, {"radius", a->radius},
                            {"start", a->start}, {"end", a->end}});
    } else {
      walls.push_back(ojson{{"type", "polyline"}, {"points", to_json(std::get<Polyline>(w).points)}});
    }
  }
  j["walls"] = walls;
  if (sc.reference) j["reference"] = to_json(*sc.reference);
  return detail::json_io::dump(j);
}

std::string format_scene(const Scene3& sc, const std::string& directory) {
  validate_scene(sc, "<scene being written>");
  ojson j = ojson::object();
  j["format"] = kSceneFormat;
  j["units"] = sc.units;
  j["dimension"] = 3;
  j["robot"] = robot_json(sc.robot);
  j["start"] = ojson{{"backbone", to_json(sc.start_backbone)}};
  j["target"] = vec_json(sc.target);
  j["tolerance"] = sc.tolerance;
  ojson obs = ojson::array();
  for (const auto& o : sc.obstacles) {
    if (const auto* s = std::get_if<Sphere>(&o)) {
      obs.push_back(ojson{{"type", "sphere"}, {"center", vec_json(s->center)}, {"radius", s->radius}});
    } else if (const auto* c = std::get_if<Cylinder>(&o)) {
      obs.push_back(ojson{{"type", "cylinder"}, {"center", vec_json(c->center)}, {"axis", vec_json(c->axis)},
                          {"radius", c->radius}, {"length", c->length}});
    } else if (const auto* b = std::get_if<Box>(&o)) {
      ojson rot = ojson::array();
      for (int r = 0; r < 3; ++r) rot.push_back({b->rotation(r, 0), b->rotation(r, 1), b->rotation(r, 2)});
      obs.push_back(ojson{{"type", "box"}, {"center", vec_json(b->center)}, {"size", vec_json(b->size)}, {"rotation", rot}});
    } else {
      const auto& m = std::get<Mesh>(o);
      std::string file = m.file;
      if (!directory.empty() && !m.resolved_path.empty()) {
        // Keep the mesh reachable from the new file's directory.
        std::error_code ec;
        const fs::path rel = fs::proximate(fs::absolute(m.resolved_path, ec), fs::absolute(directory, ec), ec);
        if (!ec) file = rel.generic_string();
      }
      obs.push_back(ojson{{"type", "mesh"}, {"file", file}});
    }
  }
  j["obstacles"] = obs;
  if (sc.reference) j["reference"] = to_json(*sc.reference);
  return detail::json_io::dump(j);
}

void write_scene(const std::string& path, const Scene& scene) { detail::json_io::atomic_write(path, format_scene(scene)); }

void write_scene(const std::string& path, const Scene3& scene) {
  detail::json_io::atomic_write(path, format_scene(scene, scene_directory(path).string()));
}

}  // namespace hrmplan
