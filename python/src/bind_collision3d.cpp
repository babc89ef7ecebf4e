// 3-D corner swept volumes against 3-D obstacles (collision/swept_volume3.hpp).
#include "bindings.hpp"

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>

namespace hrmplan::python {

namespace {

using namespace pybind11::literals;
using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_str(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  os << ")";
  return os.str();
}

Arr rows_of(const py::handle& obj, const char* name, std::initializer_list<py::ssize_t> widths, const char* expect) {
  Arr a = Arr::ensure(obj);
  if (!a) detail::raise(name, ": expected ", expect, " array of numbers");
  bool ok = a.ndim() == 2;
  if (ok) {
    ok = false;
    for (py::ssize_t w : widths) ok = ok || a.shape(1) == w;
  }
  if (!ok) detail::raise(name, ": expected ", expect, " array, got shape ", shape_str(a));
  return a;
}

Eigen::Vector3d vec3(const py::handle& obj, const char* name) {
  Arr a = Arr::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    detail::raise(name, ": expected a (3,) array, got ", a ? "shape " + shape_str(a) : std::string("a non-numeric value"));
  return {a.at(0), a.at(1), a.at(2)};
}

SweptVolumeOptions make_options(double tolerance, const std::string& method, const std::string& solver,
                                double gjk_tolerance) {
  SweptVolumeOptions o;
  o.tolerance = tolerance;
  if (method == "automatic") o.method = QueryMethod::Automatic;
  else if (method == "fcl") o.method = QueryMethod::Fcl;
  else detail::raise("method = '", method, "': expected 'automatic' or 'fcl'");
  if (solver == "libccd") o.solver = GjkSolver::Libccd;
  else if (solver == "indep") o.solver = GjkSolver::Independent;
  else detail::raise("solver = '", solver, "': expected 'libccd' or 'indep'");
  o.gjk_tolerance = gjk_tolerance;
  return o;
}

std::vector<Shape3> numpy_shapes(const py::object& spheres, const py::object& boxes, const py::object& cylinders) {
  std::vector<Shape3> out;
  if (!spheres.is_none()) {
    const Arr a = rows_of(spheres, "spheres", {4}, "an (M, 4) [x, y, z, radius]");
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      out.emplace_back(Sphere{Eigen::Vector3d(a.at(i, 0), a.at(i, 1), a.at(i, 2)), a.at(i, 3)});
  }
  if (!boxes.is_none()) {
    const Arr a = rows_of(boxes, "boxes", {6, 15}, "an (M, 6) [center, size] or (M, 15) [center, size, rotation row-major]");
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      Box b;
      b.center = Eigen::Vector3d(a.at(i, 0), a.at(i, 1), a.at(i, 2));
      b.size = Eigen::Vector3d(a.at(i, 3), a.at(i, 4), a.at(i, 5));
      if (a.shape(1) == 15)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) b.rotation(r, c) = a.at(i, 6 + 3 * r + c);
      out.emplace_back(b);
    }
  }
  if (!cylinders.is_none()) {
    const Arr a = rows_of(cylinders, "cylinders", {8}, "an (M, 8) [center, axis, radius, length]");
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      out.emplace_back(Cylinder{Eigen::Vector3d(a.at(i, 0), a.at(i, 1), a.at(i, 2)),
                                Eigen::Vector3d(a.at(i, 3), a.at(i, 4), a.at(i, 5)), a.at(i, 6), a.at(i, 7)});
  }
  return out;
}

Shape3 to_shape(const py::handle& o) {
  if (py::isinstance<Sphere>(o)) return o.cast<Sphere>();
  if (py::isinstance<Cylinder>(o)) return o.cast<Cylinder>();
  if (py::isinstance<Box>(o)) return o.cast<Box>();
  if (py::isinstance<Mesh>(o)) {
    const Mesh m = o.cast<Mesh>();
    py::gil_scoped_release release;  // reading a mesh file is pure C++
    return read_mesh(m.resolved_path.empty() ? m.file : m.resolved_path);
  }
  detail::raise("obstacle: expected a Sphere, Cylinder, Box or Mesh, got ", std::string(py::str(py::type::of(o))));
}

py::dict clearance_dict(const MotionClearance3& r) {
  py::dict d;
  d["distance"] = r.distance;
  d["obstacle"] = r.obstacle;
  d["piece"] = r.piece;
  d["on_body"] = Eigen::Vector3d(r.on_body);
  d["on_obstacle"] = Eigen::Vector3d(r.on_obstacle);
  d["exact"] = r.exact;
  return d;
}

py::dict results_dict(const std::vector<Distance3>& r) {
  const py::ssize_t n = py::ssize_t(r.size());
  py::array_t<double> dist(n), on_body({n, py::ssize_t(3)}), on_obst({n, py::ssize_t(3)});
  py::array_t<int> index(n);
  py::array_t<bool> exact(n);
  auto d = dist.mutable_unchecked<1>();
  auto b = on_body.mutable_unchecked<2>();
  auto o = on_obst.mutable_unchecked<2>();
  auto ix = index.mutable_unchecked<1>();
  auto ex = exact.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Distance3& x = r[size_t(i)];
    d(i) = x.distance;
    ix(i) = x.index;
    ex(i) = x.exact;
    for (int k = 0; k < 3; ++k) {
      b(i, k) = x.on_body[k];
      o(i, k) = x.on_obstacle[k];
    }
  }
  py::dict out;
  out["distance"] = dist;
  out["index"] = index;
  out["on_body"] = on_body;
  out["on_obstacle"] = on_obst;
  out["exact"] = exact;
  return out;
}

}  // namespace

void bind_collision3d(py::module_& m) {
  py::class_<Distance3>(m, "Distance3", "Signed distance between a corner's swept body and an obstacle, with witnesses.")
      .def_readonly("distance", &Distance3::distance, "signed clearance (scene unit); <= 0 means contact")
      .def_property_readonly("on_body", [](const Distance3& d) { return Eigen::Vector3d(d.on_body); },
                             "witness on the swept body, shape (3,), world")
      .def_property_readonly("on_obstacle", [](const Distance3& d) { return Eigen::Vector3d(d.on_obstacle); },
                             "witness on the obstacle, shape (3,), world")
      .def_readonly("index", &Distance3::index, "obstacle index (nearest queries), -1 otherwise")
      .def_readonly("exact", &Distance3::exact, "True when a closed form answered (no GJK error)")
      .def("__repr__", [](const Distance3& d) {
        return detail::concat("Distance3(distance=", d.distance, ", index=", d.index, ", exact=", d.exact ? "True" : "False", ")");
      });

  py::class_<CornerVolume3>(m, "CornerVolume3",
                            "The swept body of one 3-D corner G_{i-1}, G_i, G_{i+1}: the planar centreline region of\n"
                            "the paper's envelope (eq. 9) in the plane of the two segments, grown by the link radius d_w.\n"
                            "Distances are distance(cover, obstacle) - d_w; exact closed forms for spheres and for\n"
                            "cylinders/boxes normal to the corner plane, FCL otherwise (method='fcl': FCL throughout).")
      .def(py::init([](const py::object& previous, const py::object& node, const py::object& next, double link_length,
                       double half_width, double tolerance, const std::string& method, const std::string& solver,
                       double gjk_tolerance, double max_deflection, double t_from, double t_to) {
             return CornerVolume3(vec3(previous, "previous"), vec3(node, "node"), vec3(next, "next"), link_length,
                                  half_width, CornerRange{t_from, t_to},
                                  make_options(tolerance, method, solver, gjk_tolerance), max_deflection);
           }),
           "previous"_a, "node"_a, "next"_a, "link_length"_a, "half_width"_a, py::kw_only(), "tolerance"_a = 0.0,
           "method"_a = "automatic", "solver"_a = "libccd", "gjk_tolerance"_a = 1e-9,
           "max_deflection"_a = 1.5707963267948966, "t_from"_a = 0.0, "t_to"_a = 1.0,
           "previous, node, next: (3,) points (scene unit); both segments >= link_length (or, for a partial\n"
           "corner, as long as the travelled parts). t_from, t_to: the covered part of the slide in\n"
           "t = theta/alpha (0 <= t_from <= t_to <= 1; [0, 1] is the full corner, else two lobes).\n"
           "half_width: link radius d_w >= 0. tolerance: cover chord error (<= 0: 1e-4 link_length).\n"
           "method: 'automatic' | 'fcl'; solver: 'libccd' | 'indep' (FCL GJK); gjk_tolerance: FCL's GJK\n"
           "stopping tolerance (absolute). max_deflection: joint limit in (0, pi/2].")
      .def_property_readonly("alpha", &CornerVolume3::alpha, "deflection (rad)")
      .def_property_readonly("link_length", &CornerVolume3::link_length, "L")
      .def_property_readonly("half_width", &CornerVolume3::half_width, "d_w")
      .def_property_readonly("error_bound", &CornerVolume3::error_bound, "Hausdorff excess of the cover over the region")
      .def_property_readonly("t_from", &CornerVolume3::t_from, "start of the covered slide (t = theta/alpha)")
      .def_property_readonly("t_to", &CornerVolume3::t_to, "end of the covered slide")
      .def_property_readonly("partial", &CornerVolume3::partial, "True unless [t_from, t_to] = [0, 1]")
      .def_property_readonly("part_count", &CornerVolume3::part_count, "number of cover parts (1, or 2 lobes)")
      .def("part_points", &CornerVolume3::part_points, "i"_a, "vertices of cover part i, (N, 3) world (2 rows: a segment)")
      .def_property_readonly("cover_points", &CornerVolume3::cover_points,
                             "cover polygon O, E1(1), ..., E1(0), shape (K+2, 3), world (2 points for alpha = 0)")
      .def_property_readonly("frame", [](const CornerVolume3& c) {
        const CornerFrame3& f = c.frame();
        Eigen::Matrix<double, 4, 3, Eigen::RowMajor> out;
        out.row(0) = f.origin.transpose();
        out.row(1) = f.x.transpose();
        out.row(2) = f.y.transpose();
        out.row(3) = f.normal.transpose();
        return out;
      }, "corner frame rows: origin (the node), x (incoming), y (in-plane, towards the outgoing), normal; (4, 3)")
      .def("distance", [](const CornerVolume3& c, const py::object& o) { return c.distance(to_shape(o)); }, "obstacle"_a,
           "Signed distance to one Sphere / Cylinder / Box / Mesh (Distance3).")
      .def("collides", [](const CornerVolume3& c, const py::object& o) { return c.collides(to_shape(o)); }, "obstacle"_a,
           "True when the body touches or overlaps the obstacle.")
      .def("__repr__", [](const CornerVolume3& c) {
        return detail::concat("CornerVolume3(alpha=", c.alpha(), ", link_length=", c.link_length(),
                              ", half_width=", c.half_width(), ")");
      });

  py::class_<CollisionWorld3>(m, "CollisionWorld3",
                              "Obstacles prepared once (FCL dynamic AABB tree broad phase) for nearest-obstacle queries.\n"
                              "Obstacle order (the indices results report): scene.obstacles, then `obstacles`, then the\n"
                              "rows of spheres, boxes, cylinders.")
      .def(py::init([](const py::object& scene, const py::object& obstacles, const py::object& spheres,
                       const py::object& boxes, const py::object& cylinders) {
             std::vector<Shape3> shapes;
             if (!scene.is_none()) {
               if (!py::isinstance<Scene3>(scene))
                 detail::raise("scene: expected a Scene3, got ", std::string(py::str(py::type::of(scene))));
               for (const auto& o : scene.attr("obstacles")) shapes.push_back(to_shape(o));
             }
             if (!obstacles.is_none())
               for (const auto& o : obstacles) shapes.push_back(to_shape(o));
             for (auto& s : numpy_shapes(spheres, boxes, cylinders)) shapes.push_back(std::move(s));
             py::gil_scoped_release release;  // building the FCL objects and the broad phase is pure C++
             return CollisionWorld3(std::move(shapes));
           }),
           "scene"_a = py::none(), py::kw_only(), "obstacles"_a = py::none(), "spheres"_a = py::none(),
           "boxes"_a = py::none(), "cylinders"_a = py::none(),
           "scene: a Scene3 (mesh files are read). obstacles: list of Sphere/Cylinder/Box/Mesh.\n"
           "spheres: (M, 4) [x, y, z, radius]; boxes: (M, 6) [center, size] (axis-aligned) or (M, 15)\n"
           "[center, size, rotation 3x3 row-major]; cylinders: (M, 8) [center, axis, radius, length].")
      .def_property_readonly("size", &CollisionWorld3::size, "number of obstacles")
      .def("__len__", &CollisionWorld3::size)
      // Queries are const and thread-safe (swept_volume3.hpp) and release the GIL.
      .def("nearest", &CollisionWorld3::nearest, "corner"_a, py::call_guard<py::gil_scoped_release>(),
           "Nearest obstacle to the corner's body (broad phase).")
      .def("nearest_naive", &CollisionWorld3::nearest_naive, "corner"_a, py::call_guard<py::gil_scoped_release>(),
           "Same by the loop over all obstacles.")
      .def("distances",
           [](const CollisionWorld3& w, const CornerVolume3& c) {
             std::vector<Distance3> r;
             {
               py::gil_scoped_release release;
               r = w.distances(c);
             }
             return results_dict(r);
           },
           "corner"_a, "Distances to every obstacle: dict of arrays distance (M,), index (M,), on_body (M, 3),\n"
           "on_obstacle (M, 3), exact (M,).")
      .def("collides", [](const CollisionWorld3& w, const CornerVolume3& c) { return w.collides(c); }, "corner"_a,
           py::call_guard<py::gil_scoped_release>(),
           "True when the body touches or overlaps any obstacle.")
      .def("nearest_point",
           [](const CollisionWorld3& w, const py::object& points, double cutoff) {
             const py::array_t<double, py::array::c_style | py::array::forcecast> a = py::array_t<double>::ensure(points);
             if (!a || !((a.ndim() == 2 && a.shape(1) == 3) || (a.ndim() == 1 && a.shape(0) == 3)))
               detail::raise("points: expected an array of shape (N, 3) or (3,)");
             const py::ssize_t n = a.ndim() == 1 ? 1 : a.shape(0);
             const double* data = a.data();
             std::vector<Distance3> r(static_cast<std::size_t>(n));
             {
               py::gil_scoped_release release;
               for (py::ssize_t i = 0; i < n; ++i)
                 r[size_t(i)] = w.nearest_point(Eigen::Vector3d(data[3 * i], data[3 * i + 1], data[3 * i + 2]), cutoff);
             }
             return results_dict(r);
           },
           "points"_a, "cutoff"_a = std::numeric_limits<double>::infinity(),
           "Nearest obstacle to each point, exactly (C++ nearest_point): dict of arrays distance (N,)\n"
           "(signed for solids, unsigned for open meshes; +inf with index -1 when nothing is nearer than\n"
           "cutoff), index (N,), on_body (N, 3) (the points), on_obstacle (N, 3), exact (N,).");

  py::class_<MotionSweep3>(m, "MotionSweep3",
                           "The set swept by all links of a 3-D follow-the-leader motion (node chain `path`, tip from\n"
                           "path[links] to the last node, or the arcs [tip_from, tip_to] from path[0]) as conservative\n"
                           "cover pieces: corners (in their plane), partial-corner lobes, straddle hulls, segments.\n"
                           "Distances are never larger than the true clearance of the moving capsules and at most\n"
                           "error_bound + guard smaller (guard only on GJK answers).")
      .def(py::init([](const py::object& path, int links, double link_length, double half_width, double tip_from,
                       double tip_to, double tolerance, const std::string& method, const std::string& solver,
                       double gjk_tolerance, double max_deflection) {
             const Arr a = rows_of(path, "path", {3}, "a (K, 3)");
             FollowTheLeader<double, 3>::Points P(a.shape(0), 3);
             std::copy(a.data(), a.data() + a.size(), P.data());
             const SweptVolumeOptions o = make_options(tolerance, method, solver, gjk_tolerance);
             py::gil_scoped_release release;
             const FollowTheLeader<double, 3> motion(P, links, link_length, NodeSpacing::any, max_deflection);
             return MotionSweep3(motion, half_width, o, tip_from, tip_to);
           }),
           "path"_a, "links"_a, "link_length"_a, "half_width"_a, py::kw_only(), "tip_from"_a = std::nan(""),
           "tip_to"_a = std::nan(""), "tolerance"_a = 0.0, "method"_a = "automatic", "solver"_a = "libccd",
           "gjk_tolerance"_a = 1e-9, "max_deflection"_a = 1.5707963267948966,
           "path: (K, 3) node chain (the start backbone's links+1 points, then the tip's nodes; any spacing).\n"
           "half_width: link radius d_w. tip_from, tip_to: tip arcs from path[0] (NaN: the whole motion).\n"
           "tolerance: cover excess (<= 0: 1e-4 link_length). method/solver/gjk_tolerance as CornerVolume3.")
      .def_property_readonly("error_bound", &MotionSweep3::error_bound, "largest piece excess over the true sweep")
      .def_property_readonly("guard", &MotionSweep3::guard, "subtracted from every GJK answer")
      .def_property_readonly("half_width", &MotionSweep3::half_width, "d_w")
      .def_property_readonly("piece_count", &MotionSweep3::piece_count, "number of pieces")
      .def_property_readonly("stats", [](const MotionSweep3& s) {
        py::dict d;
        d["full_corners"] = s.stats().full_corners;
        d["partial_corners"] = s.stats().partial_corners;
        d["segments"] = s.stats().segments;
        d["straddle_hulls"] = s.stats().straddle_hulls;
        return d;
      }, "piece counts: dict full_corners, partial_corners, segments, straddle_hulls")
      .def("piece_kind", [](const MotionSweep3& s, int i) {
        switch (s.piece_kind(i)) {
          case Sweep3PieceKind::Corner: return "corner";
          case Sweep3PieceKind::Lobe: return "lobe";
          case Sweep3PieceKind::Hull: return "hull";
          default: return "segment";
        }
      }, "i"_a, "'corner' | 'lobe' | 'hull' | 'segment'")
      .def("piece_node", &MotionSweep3::piece_node, "i"_a, "node of a corner or lobe piece, else -1")
      .def("piece_points", &MotionSweep3::piece_points, "i"_a, "vertices of piece i, (N, 3) world")
      .def("distance", [](const MotionSweep3& s, const py::object& o) {
        const Shape3 shape = to_shape(o);
        MotionClearance3 r;
        {
          py::gil_scoped_release release;
          r = s.distance(shape);
        }
        return clearance_dict(r);
      }, "obstacle"_a, "Signed distance to one obstacle: dict distance, obstacle (-1), piece, on_body, on_obstacle, exact.");

  m.def(
      "motion_clearance",
      [](const MotionSweep3& s, const CollisionWorld3& w, bool naive) {
        MotionClearance3 r;
        {
          py::gil_scoped_release release;
          r = naive ? motion_clearance_naive(s, w) : motion_clearance(s, w);
        }
        return clearance_dict(r);
      },
      "sweep"_a, "world"_a, py::kw_only(), "naive"_a = false,
      "Nearest obstacle of `world` to the swept motion (broad phase; naive=True: loop over everything):\n"
      "dict distance (signed; +inf for an empty world), obstacle, piece, on_body (3,), on_obstacle (3,), exact.\n"
      "Stops at the first contact found.");

  m.def(
      "chain_corner_distances",
      [](const py::object& nodes, double link_length, double half_width, const CollisionWorld3& world, double tolerance,
         const std::string& method, const std::string& solver, double gjk_tolerance, double max_deflection) {
        const Arr a = rows_of(nodes, "nodes", {3}, "a (K, 3)");
        if (a.shape(0) < 3) detail::raise("nodes: expected a chain of K >= 3 points, got shape ", shape_str(a));
        Points3 P(a.shape(0), 3);
        std::copy(a.data(), a.data() + a.size(), P.data());
        std::vector<Distance3> r;
        {
          py::gil_scoped_release release;
          r = chain_corner_distances(P, link_length, half_width, world,
                                     make_options(tolerance, method, solver, gjk_tolerance), max_deflection);
        }
        return results_dict(r);
      },
      "nodes"_a, "link_length"_a, "half_width"_a, "world"_a, py::kw_only(), "tolerance"_a = 0.0, "method"_a = "automatic",
      "solver"_a = "libccd", "gjk_tolerance"_a = 1e-9, "max_deflection"_a = 1.5707963267948966,
      "Nearest obstacle of `world` to every interior node's corner body of the node chain `nodes` (K, 3):\n"
      "dict of arrays distance (K-2,), index (K-2,), on_body (K-2, 3), on_obstacle (K-2, 3), exact (K-2,).\n"
      "Corner k sits at node k + 1; both its segments must be >= link_length.");

  m.def(
      "read_mesh",
      [](const std::string& path) {
        const TriangleMesh t = [&] {
          py::gil_scoped_release release;  // file reading and parsing are pure C++
          return read_mesh(path);
        }();
        return py::make_tuple(t.vertices, t.triangles);
      },
      "path"_a, "Reads an STL (ASCII/binary) or OBJ file: (vertices (N, 3) float, triangles (F, 3) int).");
}

}  // namespace hrmplan::python
