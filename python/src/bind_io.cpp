// Scene and plan value types, their files, and the follow-the-leader motion.
#include "arrays.hpp"
#include "bindings.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <sstream>

namespace hrmplan::python {

namespace {

using namespace pybind11::literals;

std::string fmt_points(Eigen::Index rows, int cols) {
  return "array(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

// Batched: s scalar -> one result, s of shape (N,) -> N results stacked.
template <class Motion>
py::array backbones_of(const Motion& m, const py::handle& s_obj) {
  constexpr int dim = Motion::dimension;
  Arr s = Arr::ensure(s_obj);
  if (!s || s.ndim() > 1)
    detail::raise<InvalidArgument>("s: expected a number or a 1-D array of tip arc lengths, got ",
                                   s ? "shape " + shape_of(s) : std::string("a non-numeric value"));
  const int nb = m.links() + 1;
  if (s.ndim() == 0) {
    py::array_t<double> out({nb, dim});
    const auto bb = m.backbone(*s.data());
    std::copy(bb.data(), bb.data() + bb.size(), out.mutable_data());
    return std::move(out);
  }
  const py::ssize_t n = s.shape(0);
  py::array_t<double> out({n, py::ssize_t(nb), py::ssize_t(dim)});
  double* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const auto bb = m.backbone(s.data()[i]);
      std::copy(bb.data(), bb.data() + bb.size(), dst + i * nb * dim);
    }
  }
  return std::move(out);
}

template <class Motion, class F>
py::array per_s(const Motion& m, const py::handle& s_obj, int width, F&& f) {
  Arr s = Arr::ensure(s_obj);
  if (!s || s.ndim() > 1)
    detail::raise<InvalidArgument>("s: expected a number or a 1-D array of tip arc lengths, got ",
                                   s ? "shape " + shape_of(s) : std::string("a non-numeric value"));
  if (s.ndim() == 0) {
    py::array_t<double> out(width);
    f(*s.data(), out.mutable_data());
    return std::move(out);
  }
  py::array_t<double> out({s.shape(0), py::ssize_t(width)});
  for (py::ssize_t i = 0; i < s.shape(0); ++i) f(s.data()[i], out.mutable_data() + i * width);
  return std::move(out);
}

template <int Dim = 2>
FollowTheLeader<double, Dim> make_motion(const py::handle& path, int links, double link_length, NodeSpacing spacing,
                                         double max_deflection) {
  return FollowTheLeader<double, Dim>(to_points<Dim>(path, "path"), links, link_length, spacing, max_deflection);
}

/// The queries both dimensions share, bound on the class `cls` (planar FollowTheLeader or
/// FollowTheLeader3): same names, numpy arrays, batched over s.
template <int Dim, class Cls>
void bind_motion_queries(Cls& cls, const char* name) {
  using M = FollowTheLeader<double, Dim>;
  const std::string shape = Dim == 2 ? "2" : "3";
  cls.def(py::init(&make_motion<Dim>), "path"_a, "links"_a, "link_length"_a,
          py::arg_v("spacing", NodeSpacing::plan, "NodeSpacing.plan"), "max_deflection"_a = M::half_pi,
          ("path: (K, " + shape + ") node chain, K >= links+1; raises InvalidArgument for a spacing that `spacing` "
           "rejects or a node deflection above max_deflection (rad, in (0, pi/2]).").c_str())
      .def_property_readonly("path", &M::path, ("node chain, shape (K, " + shape + ")").c_str())
      .def_property_readonly("links", &M::links)
      .def_property_readonly("link_length", &M::link_length)
      .def_property_readonly("length", &M::length, "total tip travel (path unit)")
      .def_property_readonly("start_arc", &M::start_arc,
                             "arc length of path[links] from path[0]: the tip at s is at arc start_arc + s")
      .def_property_readonly("end_arc", &M::end_arc, "arc length of the last node from path[0]")
      .def("node_s", &M::node_s, "k"_a, "tip arc length at which the tip is on node k (links <= k < K)")
      .def("node_arc", &M::node_arc, "i"_a, "arc length of node i from path[0]")
      .def("node_deflections", &M::node_deflections, "deflection (rad, in [0, pi]) at nodes 1..K-2, shape (K-2,)")
      .def("deflection", &M::deflection, "node"_a,
           Dim == 2 ? "signed deflection (rad, counter-clockwise positive) at a node; 0 at the two ends"
                    : "deflection (rad, the unsigned angle between the segment directions) at a node; 0 at the ends")
      .def("point_at", &M::point_at, "x"_a, "polyline point at arc x from path[0]")
      .def("chord_behind", &M::chord_behind, "x"_a,
           "arc of the first polyline point behind arc x one link_length from point_at(x); raises where the "
           "motion is undefined (before path[0])")
      .def("chord_ahead", &M::chord_ahead, "x"_a,
           "arc of the first point ahead of arc x one link_length from it; inf when none up to the last node")
      .def("backbone_arcs", &M::backbone_arcs, "tip"_a, "arcs from path[0] of the links+1 backbone points, tip at arc `tip`")
      .def("backbone", [](const M& mo, const py::object& s) { return backbones_of(mo, s); }, "s"_a,
           ("backbone(s): (links+1, " + shape + ") for a number, (N, links+1, " + shape + ") for an (N,) array").c_str())
      .def("base",
           [](const M& mo, const py::object& s) {
             return per_s(mo, s, 3, [&](double si, double* out) {
               const auto b = mo.base(si);
               std::copy(b.data(), b.data() + 3, out);
             });
           },
           "s"_a, "base x, y, heading (rad) of the segment the base point lies on: (3,) or (N, 3)")
      .def("frame_s", &M::frame_s, "step"_a = 0.0,
           "frame sampling: 0, step, 2 step, ... plus the end; step <= 0 means half a link")
      .def("push_node", [](M& mo, const py::object& p) { mo.push_node(to_vector<Dim>(p, "p")); }, "p"_a,
           "appends a node (the rules of the constructor); the motion is unchanged when it raises")
      .def("pop_node", &M::pop_node, "removes the last node (never the start backbone)")
      .def("__repr__", [name](const M& mo) {
        std::ostringstream os;
        os << name << "(nodes=" << mo.path().rows() << ", links=" << mo.links() << ", link_length=" << mo.link_length()
           << ", length=" << mo.length() << ")";
        return os.str();
      });
}

std::string robot_repr(const PlanarRobot& r) {
  std::ostringstream os;
  os << "PlanarRobot(links=" << r.links << ", link_length=" << r.link_length << ", half_width=" << r.half_width
     << ", joint_limit=" << r.joint_limit << ")";
  return os.str();
}

}  // namespace

void bind_io(py::module_& m) {
  // ----------------------------------------------------------------------------- scene values
  py::class_<PlanarRobot>(m, "PlanarRobot",
                          "The planar robot of a scene: `links` capsules of length `link_length` and radius "
                          "`half_width` (scene unit); `joint_limit` (rad, in (0, pi/2]) bounds every relative joint "
                          "angle and node deflection. Defaults: the bundled HRM (8 x 128.5 mm, 25 mm, pi/2).")
      .def(py::init([](int links, double link_length, double half_width, double joint_limit) {
             return PlanarRobot{links, link_length, half_width, joint_limit};
           }),
           "links"_a = 8, "link_length"_a = 128.5, "half_width"_a = 25.0, "joint_limit"_a = 1.5707963267948966)
      .def_readwrite("links", &PlanarRobot::links, "number of links (>= 2)")
      .def_readwrite("link_length", &PlanarRobot::link_length, "link length L (scene unit, > 0)")
      .def_readwrite("half_width", &PlanarRobot::half_width, "capsule radius d_w (scene unit, >= 0)")
      .def_readwrite("joint_limit", &PlanarRobot::joint_limit, "joint and node-deflection bound (rad, in (0, pi/2])")
      .def("__repr__", &robot_repr);

  py::class_<Circle>(m, "Circle", "A solid disc obstacle.")
      .def(py::init([](const py::object& center, double radius) { return Circle{to_vector<2>(center, "center"), radius}; }),
           "center"_a, "radius"_a)
      .def_property("center", [](const Circle& c) { return Eigen::Vector2d(c.center); },
                    [](Circle& c, const py::object& v) { c.center = to_vector<2>(v, "center"); }, "centre, shape (2,)")
      .def_readwrite("radius", &Circle::radius, "radius (> 0)")
      .def("__repr__", [](const Circle& c) {
        std::ostringstream os;
        os << "Circle(center=[" << c.center.x() << ", " << c.center.y() << "], radius=" << c.radius << ")";
        return os.str();
      });

  py::class_<Polygon>(m, "Polygon", "A solid simple polygon obstacle (>= 3 points, either orientation).")
      .def(py::init([](const py::object& points) { return Polygon{to_points<2>(points, "points")}; }), "points"_a)
      .def_property("points", [](const Polygon& p) { return p.points; },
                    [](Polygon& p, const py::object& v) { p.points = to_points<2>(v, "points"); }, "vertices, shape (N, 2)")
      .def("__repr__", [](const Polygon& p) { return "Polygon(points=" + fmt_points(p.points.rows(), 2) + ")"; });

  py::class_<Arc>(m, "Arc", "A zero-thickness arc wall, counter-clockwise from `start` to `end` (rad).")
      .def(py::init([](const py::object& center, double radius, double start, double end) {
             return Arc{to_vector<2>(center, "center"), radius, start, end};
           }),
           "center"_a, "radius"_a, "start"_a, "end"_a)
      .def_property("center", [](const Arc& a) { return Eigen::Vector2d(a.center); },
                    [](Arc& a, const py::object& v) { a.center = to_vector<2>(v, "center"); }, "centre, shape (2,)")
      .def_readwrite("radius", &Arc::radius, "radius (> 0)")
      .def_readwrite("start", &Arc::start, "start angle (rad)")
      .def_readwrite("end", &Arc::end, "end angle (rad); a span of 2 pi or more is a full circle")
      .def("__repr__", [](const Arc& a) {
        std::ostringstream os;
        os << "Arc(center=[" << a.center.x() << ", " << a.center.y() << "], radius=" << a.radius << ", start=" << a.start
           << ", end=" << a.end << ")";
        return os.str();
      });

  py::class_<Polyline>(m, "Polyline", "A zero-thickness open polyline wall (>= 2 points).")
      .def(py::init([](const py::object& points) { return Polyline{to_points<2>(points, "points")}; }), "points"_a)
      .def_property("points", [](const Polyline& p) { return p.points; },
                    [](Polyline& p, const py::object& v) { p.points = to_points<2>(v, "points"); }, "vertices, shape (N, 2)")
      .def("__repr__", [](const Polyline& p) { return "Polyline(points=" + fmt_points(p.points.rows(), 2) + ")"; });

  py::class_<Scene>(m, "Scene",
                    "A planar scene (hrmplan-scene/1, dimension 2). Lists (obstacles, walls) are returned as copies: "
                    "assign a new list to change them.")
      .def(py::init<>())
      .def_readwrite("units", &Scene::units, "length unit name")
      .def_readonly("dimension", &Scene::dimension, "2")
      .def_readwrite("robot", &Scene::robot, "the robot block (PlanarRobot)")
      .def_property("start_backbone", [](const Scene& s) { return s.start_backbone; },
                    [](Scene& s, const py::object& v) { s.start_backbone = to_points<2>(v, "start_backbone"); },
                    "start shape, shape (links+1, 2), base first")
      .def_property("target", [](const Scene& s) { return Eigen::Vector2d(s.target); },
                    [](Scene& s, const py::object& v) { s.target = to_vector<2>(v, "target"); }, "target, shape (2,)")
      .def_readwrite("tolerance", &Scene::tolerance, "reach tolerance (scene unit, > 0)")
      .def_readwrite("obstacles", &Scene::obstacles, "list of Circle / Polygon (file order)")
      .def_readwrite("walls", &Scene::walls, "list of Arc / Polyline (file order)")
      .def_property("reference",
                    [](const Scene& s) -> py::object {
                      if (!s.reference) return py::none();
                      return py::cast(*s.reference);
                    },
                    [](Scene& s, const py::object& v) {
                      if (v.is_none()) s.reference.reset();
                      else s.reference = to_points<2>(v, "reference");
                    },
                    "optional tip reference waypoints, shape (N, 2), or None")
      .def("__repr__", [](const Scene& s) {
        std::ostringstream os;
        os << "Scene(units='" << s.units << "', " << robot_repr(s.robot) << ", obstacles=" << s.obstacles.size()
           << ", walls=" << s.walls.size() << ", target=[" << s.target.x() << ", " << s.target.y() << "])";
        return os.str();
      });

  py::class_<Sphere>(m, "Sphere", "A solid ball obstacle (dimension 3).")
      .def(py::init([](const py::object& c, double r) { return Sphere{to_vector<3>(c, "center"), r}; }), "center"_a, "radius"_a)
      .def_property("center", [](const Sphere& s) { return Eigen::Vector3d(s.center); },
                    [](Sphere& s, const py::object& v) { s.center = to_vector<3>(v, "center"); }, "centre, shape (3,)")
      .def_readwrite("radius", &Sphere::radius, "radius (> 0)");
  py::class_<Cylinder>(m, "Cylinder", "A solid finite cylinder (dimension 3), centred on `center` along `axis`.")
      .def(py::init([](const py::object& c, const py::object& axis, double r, double len) {
             return Cylinder{to_vector<3>(c, "center"), to_vector<3>(axis, "axis"), r, len};
           }),
           "center"_a, "axis"_a, "radius"_a, "length"_a)
      .def_property("center", [](const Cylinder& s) { return Eigen::Vector3d(s.center); },
                    [](Cylinder& s, const py::object& v) { s.center = to_vector<3>(v, "center"); }, "centre, shape (3,)")
      .def_property("axis", [](const Cylinder& s) { return Eigen::Vector3d(s.axis); },
                    [](Cylinder& s, const py::object& v) { s.axis = to_vector<3>(v, "axis"); }, "axis direction, shape (3,)")
      .def_readwrite("radius", &Cylinder::radius, "radius (> 0)")
      .def_readwrite("length", &Cylinder::length, "length along the axis (> 0)");
  py::class_<Box>(m, "Box", "A solid box (dimension 3): edge lengths `size`, turned by `rotation` about `center`.")
      .def(py::init([](const py::object& c, const py::object& size, const py::object& rot) {
             Box b{to_vector<3>(c, "center"), to_vector<3>(size, "size"), Matrix3r::Identity()};
             if (!rot.is_none()) b.rotation = to_points<3>(rot, "rotation");
             return b;
           }),
           "center"_a, "size"_a, "rotation"_a = py::none())
      .def_property("center", [](const Box& s) { return Eigen::Vector3d(s.center); },
                    [](Box& s, const py::object& v) { s.center = to_vector<3>(v, "center"); }, "centre, shape (3,)")
      .def_property("size", [](const Box& s) { return Eigen::Vector3d(s.size); },
                    [](Box& s, const py::object& v) { s.size = to_vector<3>(v, "size"); }, "edge lengths, shape (3,)")
      .def_property("rotation", [](const Box& s) { return s.rotation; },
                    [](Box& s, const py::object& v) {
                      const auto r = to_points<3>(v, "rotation");
                      if (r.rows() != 3) detail::raise<InvalidArgument>("rotation: expected a (3, 3) array, got (", r.rows(), ", 3)");
                      s.rotation = r;
                    },
                    "rotation, shape (3, 3)");
  py::class_<Mesh>(m, "Mesh", "A solid triangle mesh obstacle given by an STL/OBJ file (dimension 3).")
      .def(py::init([](std::string file, std::string resolved) { return Mesh{std::move(file), std::move(resolved)}; }),
           "file"_a, "resolved_path"_a = "")
      .def_readwrite("file", &Mesh::file, "path as written in the scene file")
      .def_readwrite("resolved_path", &Mesh::resolved_path, "path resolved against the scene file's directory");

  py::class_<Scene3>(m, "Scene3", "A 3-D scene (hrmplan-scene/1, dimension 3): points have 3 components; no walls.")
      .def(py::init<>())
      .def_readwrite("units", &Scene3::units, "length unit name")
      .def_property_readonly("dimension", [](const Scene3&) { return 3; }, "3")
      .def_readwrite("robot", &Scene3::robot, "the robot block (PlanarRobot)")
      .def_property("start_backbone", [](const Scene3& s) { return s.start_backbone; },
                    [](Scene3& s, const py::object& v) { s.start_backbone = to_points<3>(v, "start_backbone"); },
                    "start shape, shape (links+1, 3)")
      .def_property("target", [](const Scene3& s) { return Eigen::Vector3d(s.target); },
                    [](Scene3& s, const py::object& v) { s.target = to_vector<3>(v, "target"); }, "target, shape (3,)")
      .def_readwrite("tolerance", &Scene3::tolerance, "reach tolerance (> 0)")
      .def_readwrite("obstacles", &Scene3::obstacles, "list of Sphere / Cylinder / Box / Mesh")
      .def_property("reference",
                    [](const Scene3& s) -> py::object {
                      if (!s.reference) return py::none();
                      return py::cast(*s.reference);
                    },
                    [](Scene3& s, const py::object& v) {
                      if (v.is_none()) s.reference.reset();
                      else s.reference = to_points<3>(v, "reference");
                    },
                    "optional reference waypoints, shape (N, 3), or None");

  // ------------------------------------------------------------------------------ plan values
  py::class_<PlanStatus>(m, "PlanStatus",
                         "Outcome of planning: PlanStatus.reached or PlanStatus.failed. bool(status) is True when "
                         "reached; str(status) is the file form.")
      .def(py::init([](const std::string& s) {
             const auto v = PlanStatus::from_string(s);
             if (!v) detail::raise<InvalidArgument>("status: expected \"reached\" or \"failed\", got \"", s, "\"");
             return *v;
           }),
           "status"_a)
      .def_property_readonly_static("reached", [](const py::object&) { return PlanStatus(PlanStatus::reached); })
      .def_property_readonly_static("failed", [](const py::object&) { return PlanStatus(PlanStatus::failed); })
      .def("__bool__", [](const PlanStatus& s) { return bool(s); })
      .def("__str__", [](const PlanStatus& s) { return std::string(s.str()); })
      .def("__repr__", [](const PlanStatus& s) { return std::string("PlanStatus.") + s.str(); })
      .def("__eq__", [](const PlanStatus& a, const PlanStatus& b) { return a == b; })
      .def("__eq__", [](const PlanStatus& a, const std::string& b) { return b == a.str(); })
      .def("__hash__", [](const PlanStatus& s) { return int(s.value()); });
  py::implicitly_convertible<std::string, PlanStatus>();

  py::class_<PlanFrame>(m, "PlanFrame", "One sample of a plan's motion (formats.md frames[i]).")
      .def(py::init<>())
      .def_readwrite("s", &PlanFrame::s, "tip arc length from the start tip path[links] (plan unit)")
      .def_property("backbone", [](const PlanFrame& f) { return f.backbone; },
                    [](PlanFrame& f, const py::object& v) { f.backbone = to_points<2>(v, "backbone"); },
                    "backbone, shape (links+1, 2), base first")
      .def_property("base", [](const PlanFrame& f) { return Eigen::Vector3d(f.base); },
                    [](PlanFrame& f, const py::object& v) { f.base = to_vector<3>(v, "base"); },
                    "base x, y and heading (rad), shape (3,)")
      .def_property("joints", [](const PlanFrame& f) { return f.joints; },
                    [](PlanFrame& f, const py::object& v) { f.joints = to_vectorx(v, "joints"); },
                    "relative planar joint angles (rad), shape (links,)")
      .def_property("arm_joints",
                    [](const PlanFrame& f) -> py::object {
                      if (!f.arm_joints) return py::none();
                      return py::cast(*f.arm_joints);
                    },
                    [](PlanFrame& f, const py::object& v) {
                      if (v.is_none()) f.arm_joints.reset();
                      else f.arm_joints = to_vectorx(v, "arm_joints");
                    },
                    "optional arm joint angles for controllers (2 per link), shape (2 links,), or None")
      .def("__repr__", [](const PlanFrame& f) {
        std::ostringstream os;
        os << "PlanFrame(s=" << f.s << ", base=[" << f.base.x() << ", " << f.base.y() << ", " << f.base.z() << "])";
        return os.str();
      });

  py::class_<PlanFrame3>(m, "PlanFrame3",
                         "One sample of a 3-D plan's motion (formats.md, \"3-D scenes and plans\"): no planar joints.")
      .def(py::init<>())
      .def_readwrite("s", &PlanFrame3::s, "tip arc length from the start tip path[links] (plan unit)")
      .def_property("backbone", [](const PlanFrame3& f) { return f.backbone; },
                    [](PlanFrame3& f, const py::object& v) { f.backbone = to_points<3>(v, "backbone"); },
                    "backbone, shape (links+1, 3), base first")
      .def_property("base", [](const PlanFrame3& f) { return Eigen::Vector3d(f.base); },
                    [](PlanFrame3& f, const py::object& v) { f.base = to_vector<3>(v, "base"); },
                    "base x, y and the heading (rad) of the path segment it lies on, shape (3,)")
      .def_property("arm_joints", [](const PlanFrame3& f) { return f.arm_joints; },
                    [](PlanFrame3& f, const py::object& v) { f.arm_joints = to_vectorx(v, "arm_joints"); },
                    "the arm's 2 links joint angles (model order; FK from [Rz(heading), (x, y, z0)] gives backbone)")
      .def_property("cable_lengths",
                    [](const PlanFrame3& f) -> py::object {
                      if (!f.cable_lengths) return py::none();
                      return py::cast(*f.cable_lengths);
                    },
                    [](PlanFrame3& f, const py::object& v) {
                      if (v.is_none()) f.cable_lengths.reset();
                      else f.cable_lengths = to_vectorx(v, "cable_lengths");
                    },
                    "optional cable lengths at arm_joints (the robot model's cables), or None")
      .def("__repr__", [](const PlanFrame3& f) {
        std::ostringstream os;
        os << "PlanFrame3(s=" << f.s << ", base=[" << f.base.x() << ", " << f.base.y() << ", " << f.base.z() << "])";
        return os.str();
      });

  py::class_<PlanStats>(m, "PlanStats", "Planner statistics; every entry may be None.")
      .def(py::init<>())
      .def_readwrite("planning_time_ms", &PlanStats::planning_time_ms, "planning time (ms) or None")
      .def_readwrite("min_clearance", &PlanStats::min_clearance, "planner's smallest-clearance estimate (plan unit) or None")
      .def_readwrite("iterations", &PlanStats::iterations, "iterations or None")
      .def_readwrite("extra", &PlanStats::extra, "other numeric entries (dict, a copy)");

  py::class_<Plan>(m, "Plan", "A plan (hrmplan-plan/1): node chain `path` plus frames and stats.")
      .def(py::init<>())
      .def_readwrite("status", &Plan::status, "PlanStatus (assigning 'reached'/'failed' works too)")
      .def_readwrite("message", &Plan::message, "why a plan failed and where")
      .def_readwrite("units", &Plan::units, "length unit or None")
      .def_readwrite("robot", &Plan::robot, "the robot (PlanarRobot)")
      .def_property("path", [](const Plan& p) { return p.path; },
                    [](Plan& p, const py::object& v) { p.path = to_points<2>(v, "path"); },
                    "node chain G, shape (K, 2): start backbone then the nodes the tip visits")
      .def_readwrite("frames", &Plan::frames, "list of PlanFrame (a copy)")
      .def_readwrite("stats", &Plan::stats, "PlanStats")
      .def("__repr__", [](const Plan& p) {
        std::ostringstream os;
        os << "Plan(status=" << p.status.str() << ", path=" << fmt_points(p.path.rows(), 2) << ", frames=" << p.frames.size()
           << ")";
        return os.str();
      });

  py::class_<Plan3>(m, "Plan3", "A 3-D plan (hrmplan-plan/1 with 3-component path): node chain `path` plus frames and stats.")
      .def(py::init<>())
      .def_readwrite("status", &Plan3::status, "PlanStatus (assigning 'reached'/'failed' works too)")
      .def_readwrite("message", &Plan3::message, "why a plan failed and where")
      .def_readwrite("units", &Plan3::units, "length unit or None")
      .def_readwrite("robot", &Plan3::robot, "the robot (PlanarRobot)")
      .def_property_readonly("dimension", [](const Plan3&) { return 3; }, "3")
      .def_property("path", [](const Plan3& p) { return p.path; },
                    [](Plan3& p, const py::object& v) { p.path = to_points<3>(v, "path"); },
                    "node chain G, shape (K, 3): start backbone then the nodes the tip visits")
      .def_readwrite("frames", &Plan3::frames, "list of PlanFrame3 (a copy)")
      .def_readwrite("stats", &Plan3::stats, "PlanStats")
      .def("__repr__", [](const Plan3& p) {
        std::ostringstream os;
        os << "Plan3(status=" << p.status.str() << ", path=" << fmt_points(p.path.rows(), 3) << ", frames=" << p.frames.size()
           << ")";
        return os.str();
      });

  // ------------------------------------------------------------------------------- files
  auto any_to_py = [](AnyScene s) -> py::object {
    if (auto* s2 = std::get_if<Scene>(&s)) return py::cast(std::move(*s2));
    return py::cast(std::get<Scene3>(std::move(s)));
  };
  // Readers, parsers and writers are pure C++ and release the GIL while they run.
  m.def("read_scene",
        [any_to_py](const std::filesystem::path& path) {
          AnyScene s = [&] {
            py::gil_scoped_release release;
            return read_any_scene(path.string());
          }();
          return any_to_py(std::move(s));
        },
        "path"_a,
        "Reads a scene file (hrmplan-scene/1). Returns a Scene (dimension 2) or a Scene3 (dimension 3). "
        "Raises FormatError naming the file and key path on bad input.");
  m.def("parse_scene",
        [any_to_py](const std::string& text, const std::string& source_name) {
          AnyScene s = [&] {
            py::gil_scoped_release release;
            return parse_any_scene(text, source_name);
          }();
          return any_to_py(std::move(s));
        },
        "text"_a, "source_name"_a = "<scene>",
        "Parses scene JSON text; `source_name` names it in errors (and is where mesh paths are relative to).");
  m.def("validate_scene", py::overload_cast<const Scene&, const std::string&>(&validate_scene), "scene"_a,
        "source_name"_a = "<scene>", "Checks a Scene against the format's rules; raises FormatError.");
  m.def("validate_scene", py::overload_cast<const Scene3&, const std::string&>(&validate_scene), "scene"_a,
        "source_name"_a = "<scene>");
  m.def("format_scene", [](const Scene& s) { return format_scene(s); }, "scene"_a, "The JSON text of a scene.");
  m.def("format_scene", [](const Scene3& s) { return format_scene(s); }, "scene"_a);
  m.def("write_scene", [](const std::filesystem::path& p, const Scene& s) { write_scene(p.string(), s); }, "path"_a,
        py::call_guard<py::gil_scoped_release>(),
        "scene"_a, "Writes a scene file atomically (validated first; nothing written on error).");
  m.def("write_scene", [](const std::filesystem::path& p, const Scene3& s) { write_scene(p.string(), s); }, "path"_a, "scene"_a,
        py::call_guard<py::gil_scoped_release>());

  // A plan of either dimension, checked against a scene of the same dimension when one is given.
  auto plan_to_py = [](AnyPlan p, const py::object& scene, const std::string& source) -> py::object {
    if (auto* p2 = std::get_if<Plan>(&p)) {
      if (!scene.is_none()) {
        if (!py::isinstance<Scene>(scene))
          detail::raise<FormatError>(source, ": path: a planar plan, but the scene is not planar (a Scene3)");
        check_plan_matches_scene(*p2, scene.cast<const Scene&>(), source);
      }
      return py::cast(std::move(*p2));
    }
    Plan3& p3 = std::get<Plan3>(p);
    if (!scene.is_none()) {
      if (!py::isinstance<Scene3>(scene))
        detail::raise<FormatError>(source, ": path: a 3-D plan (3-component points), but the scene is planar");
      check_plan_matches_scene(p3, scene.cast<const Scene3&>(), source);
    }
    return py::cast(std::move(p3));
  };
  m.def("read_plan",
        [plan_to_py](const std::filesystem::path& path, const py::object& scene) {
          AnyPlan p = [&] {
            py::gil_scoped_release release;
            return read_any_plan(path.string());
          }();
          return plan_to_py(std::move(p), scene, path.string());
        },
        "path"_a, "scene"_a = py::none(),
        "Reads a plan file (hrmplan-plan/1): a Plan (2-component path) or a Plan3 (3-component path); with `scene` "
        "(Scene or Scene3), also checks units and robot against it. Raises FormatError naming the file and key path "
        "on bad input.");
  m.def("parse_plan",
        [plan_to_py](const std::string& text, const std::string& source_name, const py::object& scene) {
          AnyPlan p = [&] {
            py::gil_scoped_release release;
            return parse_any_plan(text, source_name);
          }();
          return plan_to_py(std::move(p), scene, source_name);
        },
        "text"_a, "source_name"_a = "<plan>", "scene"_a = py::none(),
        "Parses plan JSON text: a Plan or a Plan3 (told apart by the path's points).");
  m.def("check_plan_matches_scene", py::overload_cast<const Plan&, const Scene&, const std::string&>(&check_plan_matches_scene), "plan"_a, "scene"_a, "plan_source"_a = "<plan>",
        "Raises FormatError when the plan's units or robot (links, link_length, half_width) differ from the scene's.");
  m.def("validate_plan", py::overload_cast<const Plan&, const std::string&>(&validate_plan), "plan"_a, "source_name"_a = "<plan>",
        "Checks a Plan against the format's rules; raises FormatError.");
  m.def("format_plan", py::overload_cast<const Plan&>(&format_plan), "plan"_a, "The JSON text of a plan.");
  m.def("write_plan", [](const std::filesystem::path& p, const Plan& plan) { write_plan(p.string(), plan); }, "path"_a,
        py::call_guard<py::gil_scoped_release>(),
        "plan"_a, "Writes a plan file atomically (validated first; nothing written on error).");
  m.def("check_plan_matches_scene", py::overload_cast<const Plan3&, const Scene3&, const std::string&>(&check_plan_matches_scene),
        "plan"_a, "scene"_a, "plan_source"_a = "<plan>");
  m.def("validate_plan", py::overload_cast<const Plan3&, const std::string&>(&validate_plan), "plan"_a,
        "source_name"_a = "<plan>", "Checks a Plan3 against the format's rules (base plane, frames); raises FormatError.");
  m.def("format_plan", py::overload_cast<const Plan3&>(&format_plan), "plan"_a, "The JSON text of a 3-D plan.");
  m.def("write_plan", [](const std::filesystem::path& p, const Plan3& plan) { write_plan(p.string(), plan); }, "path"_a,
        "plan"_a, py::call_guard<py::gil_scoped_release>());

  // ----------------------------------------------------------------------------- the motion
  py::enum_<NodeSpacing>(m, "NodeSpacing", "Which node spacings after the start backbone a FollowTheLeader accepts.")
      .value("plan", NodeSpacing::plan,
             "formats.md: every segment link_length (1e-6 relative), the last one may be shorter (not zero)")
      .value("any", NodeSpacing::any, "any segment length > 0 (links may straddle nodes), as link_sweep accepts");
  py::class_<FollowTheLeaderd> ftl(m, "FollowTheLeader",
                                   "The follow-the-leader motion of a planar node chain (formats.md): the tip slides "
                                   "along the path from path[links]; each other backbone point is the polyline point, "
                                   "searched backwards from its successor, one link_length (chord) from it. `s` is the "
                                   "tip's arc length from path[links], in [0, length]. Methods taking `s` accept a "
                                   "number or an (N,) array and return one result or N stacked results.");
  bind_motion_queries<2>(ftl, "FollowTheLeader");
  ftl.def("joints",
          [](const FollowTheLeaderd& mo, const py::object& s) {
            return per_s(mo, s, mo.links(), [&](double si, double* out) {
              const auto q = mo.joints(si);
              std::copy(q.data(), q.data() + q.size(), out);
            });
          },
          "s"_a, "relative joint angles (rad, in (-pi, pi]): (links,) or (N, links)")
      .def("frames",
           [](const FollowTheLeaderd& mo, double step) { return plan_frames(mo.path(), mo.links(), mo.link_length(), step); },
           "step"_a = 0.0, "list of PlanFrame sampled every `step` (default half a link) plus the end");
  py::class_<FollowTheLeader3d> ftl3(m, "FollowTheLeader3",
                                     "The follow-the-leader motion of a node chain in space (formats.md, \"3-D scenes "
                                     "and plans\"): the same rule and queries as FollowTheLeader, with (K, 3) nodes "
                                     "and (links+1, 3) backbones; the chord search is a sphere-segment intersection and "
                                     "node deflections are unsigned. The base heading is atan2 of the xy of the path "
                                     "segment the base point lies on.");
  bind_motion_queries<3>(ftl3, "FollowTheLeader3");
  ftl3.def("frames",
           [](const FollowTheLeader3d& mo, double step, bool cable_lengths) {
             py::gil_scoped_release release;
             return plan_frames(mo.path(), mo.links(), mo.link_length(), step, cable_lengths);
           },
           "step"_a = 0.0, "cable_lengths"_a = false,
           "list of PlanFrame3 sampled every `step` (default half a link) plus the end, with arm_joints of the plan's "
           "arm model (and cable_lengths when asked)")
      .def("arm_joints",
           [](const FollowTheLeader3d& mo, const Hrmd& model, const py::object& s) {
             check_arm_fits_motion(model, mo.links(), mo.link_length());
             return per_s(mo, s, model.num_joints(), [&](double si, double* out) {
               const Eigen::VectorXd q = arm_joints_at(model, mo, si);
               std::copy(q.data(), q.data() + q.size(), out);
             });
           },
           "model"_a, "s"_a,
           "the arm's 2 links joint angles (model order) at s, base frame [Rz(heading), (x, y, path[0].z)]: (2 links,) "
           "or (N, 2 links); raises where the base leaves the base plane")
      .def("cable_lengths",
           [](const FollowTheLeader3d& mo, const Hrmd& model, const py::object& s) {
             Arr a = Arr::ensure(s);
             if (!a || a.ndim() > 1) detail::raise<InvalidArgument>("s: expected a number or a 1-D array");
             Eigen::VectorXd sv(a.ndim() == 0 ? 1 : a.shape(0));
             std::copy(a.data(), a.data() + sv.size(), sv.data());
             MotionRows out = cable_lengths_at(model, mo, sv);
             if (a.ndim() == 0) return py::cast(Eigen::VectorXd(out.row(0).transpose()));
             return py::cast(out);
           },
           "model"_a, "s"_a, "the model's cable lengths at arm_joints(model, s): (cables,) or (N, cables)")
      .def("max_arm_joint",
           [](const FollowTheLeader3d& mo, const Hrmd& model, double s0, double s1, int samples_per_link) {
             ArmJointPeak pk;
             {
               py::gil_scoped_release release;
               pk = max_arm_joint(model, mo, s0, s1, samples_per_link);
             }
             return py::make_tuple(pk.angle, pk.s, pk.joint);
           },
           "model"_a, "s0"_a, "s1"_a, "samples_per_link"_a = 16,
           "(angle, s, joint): the largest |arm joint angle| over tip arcs [s0, s1], sampled at the node passages "
           "plus samples_per_link per link and refined (mid-slide bends count)");
  m.def("arm_joints_of_backbone",
        [](const Hrmd& model, const py::object& backbone, double heading, double z0) {
          return arm_joints_of_backbone(model, to_points<3>(backbone, "backbone", 2), heading, z0);
        },
        "model"_a, "backbone"_a, "heading"_a, "z0"_a,
        "The arm joints (2 links) of a world backbone ((links+1, 3)) in the base frame [Rz(heading), (x0, y0, z0)]: "
        "the model's backbone inverse.");
  m.def("backbone_of_arm_joints",
        [](const Hrmd& model, const py::object& base, double z0, const py::object& q) {
          return backbone_of_arm_joints(model, to_vector<3>(base, "base"), z0, to_vectorx(q, "arm_joints"));
        },
        "model"_a, "base"_a, "z0"_a, "arm_joints"_a,
        "The world backbone ((n+1, 3)) of arm joints from the base frame [Rz(base[2]), (base[0], base[1], z0)].");
  m.def("plan_arm",
        [](const PlanarRobot& robot, const std::string& units) { return Hrmd(plan_arm_parameters(robot, units)); },
        "robot"_a, "units"_a = "mm",
        "The arm model a plan's robot block means: one universal joint per link, tip one link beyond, Table II pairs.");

  m.def("follow_the_leader_backbone",
        [](const py::object& path, int links, double link_length, const py::object& s, NodeSpacing spacing,
           double max_deflection) { return backbones_of(make_motion(path, links, link_length, spacing, max_deflection), s); },
        "path"_a, "links"_a, "link_length"_a, "s"_a, py::arg_v("spacing", NodeSpacing::plan, "NodeSpacing.plan"),
        "max_deflection"_a = FollowTheLeaderd::half_pi,
        "Backbones of the follow-the-leader motion of `path` ((K, 2)) at tip arc lengths `s` from path[links]: "
        "(links+1, 2) for a number, (N, links+1, 2) for an (N,) array. spacing and max_deflection as in "
        "FollowTheLeader.");
  m.def("plan_frames",
        [](const py::object& path, int links, double link_length, double step, bool cable_lengths) -> py::object {
          Arr a = Arr::ensure(path);
          if (a && a.ndim() == 2 && a.shape(1) == 3)
            return py::cast(plan_frames(to_points<3>(path, "path"), links, link_length, step, cable_lengths));
          return py::cast(plan_frames(to_points<2>(path, "path"), links, link_length, step));
        },
        "path"_a, "links"_a, "link_length"_a, "step"_a = 0.0, "cable_lengths"_a = false,
        "Frames of the motion of `path`, every `step` (default half a link) plus the end: a list of PlanFrame for a "
        "(K, 2) path, of PlanFrame3 (with arm_joints, and cable_lengths when asked) for a (K, 3) path.");
  m.attr("follow_the_leader_frames") = m.attr("plan_frames");
  m.def("planar_joints",
        [](const py::object& backbone, double heading) {
          return planar_joints<double>(to_points<2>(backbone, "backbone", 2), heading);
        },
        "backbone"_a, "heading"_a, "Relative joint angles (rad) of a (links+1, 2) backbone with base heading (rad).");
  m.def("planar_backbone",
        [](const py::object& base, double heading, const py::object& joints, double link_length) {
          return planar_backbone<double>(to_vector<2>(base, "base"), heading, to_vectorx(joints, "joints"), link_length);
        },
        "base"_a, "heading"_a, "joints"_a, "link_length"_a,
        "The (links+1, 2) backbone of a base point, heading (rad) and relative joint angles (rad).");
}

}  // namespace hrmplan::python
