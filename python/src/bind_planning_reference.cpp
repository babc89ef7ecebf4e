// The tip reference path (plan_reference) and the configuration prediction of eq. (15)
// (predict_nodes). The scene pieces come in as numpy arrays and are turned into a Scene here;
// the C++ API itself takes `const Scene&`.
#include "arrays.hpp"
#include "bindings.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/configuration_prediction.hpp"
#include "hrmplan/planning/reference_path.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>

namespace hrmplan::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A (N, cols) float array as an N x cols row-major matrix; checks ndim, shape and finiteness.
Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> as_matrix(const py::handle& obj, const char* name,
                                                                                  py::ssize_t cols, py::ssize_t min_rows) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) detail::raise<InvalidArgument>(name, ": expected a float array of shape (N, ", cols, ")");
  if (a.ndim() != 2 || a.shape(1) != cols || a.shape(0) < min_rows)
    detail::raise<InvalidArgument>(name, ": expected an array of shape (N, ", cols, ") with N >= ", min_rows, ", got shape ",
                                   shape_of(a));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(a.shape(0), cols);
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < cols; ++j) {
      if (!std::isfinite(r(i, j)))
        detail::raise<InvalidArgument>(name, "[", i, ", ", j, "]: expected a finite number, got ", r(i, j));
      m(i, j) = r(i, j);
    }
  return m;
}

Points2 as_points(const py::handle& obj, const char* name, py::ssize_t min_rows) {
  return as_matrix(obj, name, 2, min_rows);
}

Eigen::Vector2d as_point(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 2)
    detail::raise<InvalidArgument>(name, ": expected an array of shape (2,), got ",
                                   a ? shape_of(a) : std::string("a non-numeric value"));
  const Eigen::Vector2d p(a.at(0), a.at(1));
  if (!p.allFinite()) detail::raise<InvalidArgument>(name, ": expected finite coordinates, got (", p.x(), ", ", p.y(), ")");
  return p;
}

py::array_t<double> to_numpy(const Points2& p) {
  py::array_t<double> out({p.rows(), Eigen::Index(2)});
  auto w = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    w(i, 0) = p(i, 0);
    w(i, 1) = p(i, 1);
  }
  return out;
}

Scene make_scene(const py::handle& start, const py::handle& target, const py::handle& circles,
                 const py::handle& polygons, const py::handle& arcs, const py::handle& polylines, double link_length,
                 double half_width, double joint_limit, double tolerance) {
  Scene s;
  s.start_backbone = as_points(start, "start", 3);
  s.robot = PlanarRobot{int(s.start_backbone.rows()) - 1, link_length, half_width, joint_limit};
  s.target = as_point(target, "target");
  s.tolerance = tolerance;
  if (!circles.is_none()) {
    const auto c = as_matrix(circles, "circles", 3, 0);
    for (Eigen::Index i = 0; i < c.rows(); ++i) s.obstacles.push_back(Circle{Eigen::Vector2d(c(i, 0), c(i, 1)), c(i, 2)});
  }
  if (!polygons.is_none()) {
    std::size_t k = 0;
    for (const py::handle& p : polygons) {
      const std::string name = "polygons[" + std::to_string(k++) + "]";
      s.obstacles.push_back(Polygon{as_points(p, name.c_str(), 3)});
    }
  }
  if (!arcs.is_none()) {
    const auto a = as_matrix(arcs, "arcs", 5, 0);
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      s.walls.push_back(Arc{Eigen::Vector2d(a(i, 0), a(i, 1)), a(i, 2), a(i, 3), a(i, 4)});
  }
  if (!polylines.is_none()) {
    std::size_t k = 0;
    for (const py::handle& p : polylines) {
      const std::string name = "polylines[" + std::to_string(k++) + "]";
      s.walls.push_back(Polyline{as_points(p, name.c_str(), 2)});
    }
  }
  return s;
}

}  // namespace

ReferenceOptions reference_options(const std::string& method, std::uint64_t seed, double time_limit, int max_iterations,
                                   int population, int waypoints, double tip_margin, double clearance_band,
                                   double w_clearance, double w_turn, double w_excess, double turn_allowance,
                                   double grid_resolution) {
  ReferenceOptions o;
  o.method = reference_method_from_string(method);
  o.seed = seed;
  o.time_limit = time_limit;
  o.max_iterations = max_iterations;
  o.population = population;
  o.waypoints = waypoints;
  o.tip_margin = tip_margin;
  o.clearance_band = clearance_band;
  o.w_clearance = w_clearance;
  o.w_turn = w_turn;
  o.w_excess = w_excess;
  o.turn_allowance = turn_allowance;
  o.grid_resolution = grid_resolution;
  return o;
}

void bind_reference(py::module_& m) {
  py::class_<ReferenceResult>(m, "ReferenceResult",
                              "A tip reference path (see plan_reference). Lengths in the scene's unit.")
      .def_readonly("found", &ReferenceResult::found, "a collision-free path for the tip disc was found")
      .def_property_readonly(
          "waypoints", [](const ReferenceResult& r) { return to_numpy(r.waypoints); },
          "(M, 2) waypoints: the start tip first, the target (or a free point within tolerance) last")
      .def_readonly("length", &ReferenceResult::length, "path length")
      .def_readonly("min_distance", &ReferenceResult::min_distance,
                    "exact smallest distance from the path to any obstacle or wall")
      .def_readonly("min_clearance", &ReferenceResult::min_clearance, "min_distance - half_width")
      .def_readonly("tip_radius", &ReferenceResult::tip_radius, "radius of the tip disc kept clear (half_width + margin)")
      .def_readonly("max_turn_per_link", &ReferenceResult::max_turn_per_link,
                    "largest turning within one link length of path (rad)")
      .def_readonly("cost", &ReferenceResult::cost, "cost J of the returned path")
      .def_readonly("grid_cost", &ReferenceResult::grid_cost, "cost J of the grid path (0 if none)")
      .def_readonly("iterations", &ReferenceResult::iterations, "PS-ABC iterations run")
      .def_readonly("evaluations", &ReferenceResult::evaluations, "PS-ABC cost evaluations")
      .def_readonly("time_ms", &ReferenceResult::time_ms, "wall-clock time of the call (ms)")
      .def_readonly("method", &ReferenceResult::method, "\"grid\", \"psabc\", \"scene\" or \"\" (nothing found)")
      .def_readonly("message", &ReferenceResult::message, "why nothing was found, or notes")
      .def("__bool__", [](const ReferenceResult& r) { return r.found; })
      .def("__repr__", [](const ReferenceResult& r) {
        return detail::concat("ReferenceResult(found=", r.found ? "True" : "False", ", method='", r.method,
                              "', waypoints=", r.waypoints.rows(), ", length=", r.length,
                              ", min_clearance=", r.min_clearance, ", time_ms=", r.time_ms, ", message='", r.message,
                              "')");
      });

  py::class_<ReferenceCost>(m, "ReferenceCost", "The parts of the reference cost J (see evaluate_reference_path).")
      .def_readonly("total", &ReferenceCost::total)
      .def_readonly("length", &ReferenceCost::length)
      .def_readonly("clearance", &ReferenceCost::clearance)
      .def_readonly("turning", &ReferenceCost::turning)
      .def_readonly("excess", &ReferenceCost::excess)
      .def_readonly("violation", &ReferenceCost::violation)
      .def_readonly("feasible", &ReferenceCost::feasible)
      .def_readonly("min_distance", &ReferenceCost::min_distance)
      .def_readonly("max_turn_per_link", &ReferenceCost::max_turn_per_link)
      .def("__repr__", [](const ReferenceCost& c) {
        return detail::concat("ReferenceCost(total=", c.total, ", feasible=", c.feasible ? "True" : "False",
                              ", length=", c.length, ", min_distance=", c.min_distance, ")");
      });

  auto options_of = &reference_options;
  const ReferenceOptions d;
  auto plan = [options_of](const py::object& start, const py::object& target, const py::object& circles,
                           const py::object& polygons, const py::object& arcs, const py::object& polylines,
                           double link_length, double half_width, double joint_limit, double tolerance,
                           const std::string& method, std::uint64_t seed, double time_limit, int max_iterations,
                           int population, int waypoints, double tip_margin, double clearance_band,
                           double w_clearance, double w_turn, double w_excess, double turn_allowance,
                           double grid_resolution) {
    const Scene s = make_scene(start, target, circles, polygons, arcs, polylines, link_length, half_width, joint_limit,
                               tolerance);
    const ReferenceOptions o = options_of(method, seed, time_limit, max_iterations, population, waypoints, tip_margin,
                                          clearance_band, w_clearance, w_turn, w_excess, turn_allowance,
                                          grid_resolution);
    py::gil_scoped_release nogil;
    return plan_reference_path(s, o);
  };
  const char* plan_doc = R"doc(
Plans the tip's reference path (C++ plan_reference_path), on the obstacles at their true size.

The tip's disc (radius half_width + tip_margin) must stay clear of every obstacle and wall; the
path leaves the start tip along the last link and ends at the target (or at a free point within
tolerance). method "grid" is the deterministic A* fallback, "psabc" the PS-ABC optimiser (seeded
by the grid path when there is one), "auto" the grid path refined by PS-ABC (the lower cost wins).
"No path" is a result (found False, message says why), not an exception.

Parameters (lengths in the scene's unit, angles in radians):
  start      (links+1, 2) backbone, base first, tip last, consecutive points link_length apart
  target     (2,) where the tip must go
  circles    (C, 3) solid discs [x, y, radius], or None
  polygons   list of (P, 2) solid simple polygons, or None
  arcs       (A, 5) arc walls [cx, cy, radius, start, end] (counter-clockwise start -> end), or None
  polylines  list of (P, 2) open polyline walls, or None
  link_length, half_width, joint_limit, tolerance: the robot block and the scene's tolerance
  method     "auto" | "psabc" | "grid";  seed: PS-ABC's std::mt19937_64 seed
  time_limit seconds for the whole call; max_iterations, population, waypoints (0 = automatic),
  tip_margin (< 0: 0.02 link_length), clearance_band (< 0: half_width), w_clearance, w_turn,
  w_excess, turn_allowance (fraction of joint_limit per link length), grid_resolution (< 0: auto)
Returns a ReferenceResult (waypoints as an (M, 2) array).
Raises hrmplan.InvalidArgument on bad shapes or values.)doc";
#define HRMPLAN_PLAN_ARGS                                                                                              \
  py::arg("start"), py::arg("target"), py::kw_only(), py::arg("circles") = py::none(),                                 \
      py::arg("polygons") = py::none(), py::arg("arcs") = py::none(), py::arg("polylines") = py::none(),              \
      py::arg("link_length") = 128.5, py::arg("half_width") = 25.0, py::arg("joint_limit") = 1.5707963267948966,     \
      py::arg("tolerance") = 5.0, py::arg("method") = "auto", py::arg("seed") = d.seed,                                \
      py::arg("time_limit") = d.time_limit, py::arg("max_iterations") = d.max_iterations,                              \
      py::arg("population") = d.population, py::arg("waypoints") = d.waypoints, py::arg("tip_margin") = d.tip_margin, \
      py::arg("clearance_band") = d.clearance_band, py::arg("w_clearance") = d.w_clearance,                            \
      py::arg("w_turn") = d.w_turn, py::arg("w_excess") = d.w_excess, py::arg("turn_allowance") = d.turn_allowance,   \
      py::arg("grid_resolution") = d.grid_resolution
  m.def("plan_reference", plan, HRMPLAN_PLAN_ARGS, plan_doc);
  m.def("plan_reference_path", plan, HRMPLAN_PLAN_ARGS, "Same as plan_reference (the C++ name).");
#undef HRMPLAN_PLAN_ARGS

  m.def(
      "evaluate_reference_path",
      [options_of](const py::object& path, const py::object& start, const py::object& target,
                   const py::object& circles, const py::object& polygons, const py::object& arcs,
                   const py::object& polylines, double link_length, double half_width, double joint_limit,
                   double tip_margin, double clearance_band, double w_clearance, double w_turn, double w_excess,
                   double turn_allowance) {
        const Scene s =
            make_scene(start, target, circles, polygons, arcs, polylines, link_length, half_width, joint_limit, 5.0);
        const ReferenceOptions o = options_of("auto", 0, 1.0, 0, 2, 0, tip_margin, clearance_band, w_clearance, w_turn,
                                              w_excess, turn_allowance, -1.0);
        return evaluate_reference_path(s, as_points(path, "path", 2), o);
      },
      py::arg("path"), py::arg("start"), py::arg("target"), py::kw_only(), py::arg("circles") = py::none(),
      py::arg("polygons") = py::none(), py::arg("arcs") = py::none(), py::arg("polylines") = py::none(),
      py::arg("link_length") = 128.5, py::arg("half_width") = 25.0, py::arg("joint_limit") = 1.5707963267948966,
      py::arg("tip_margin") = d.tip_margin, py::arg("clearance_band") = d.clearance_band,
      py::arg("w_clearance") = d.w_clearance, py::arg("w_turn") = d.w_turn, py::arg("w_excess") = d.w_excess,
      py::arg("turn_allowance") = d.turn_allowance,
      "The reference cost J of an (M, 2) path in the scene given as in plan_reference -> ReferenceCost "
      "(feasible: the tip disc is clear along the whole path; min_distance exact).");

  py::class_<NodePredictiond>(m, "NodePrediction", "Nodes predicted on a reference by eq. (15) (see predict_nodes).")
      .def_property_readonly(
          "nodes", [](const NodePredictiond& p) { return to_numpy(p.nodes); }, "(k, 2) predicted nodes, k <= count")
      .def_property_readonly(
          "s", [](const NodePredictiond& p) { return py::array_t<double>(p.s.size(), p.s.data()); },
          "(k,) their arc-length positions on the reference")
      .def_property_readonly(
          "status", [](const NodePredictiond& p) { return std::string(to_string(p.status)); },
          "\"ok\", \"reached_end\", \"at_end\" or \"no_intersection\"")
      .def_readonly("message", &NodePredictiond::message)
      .def("__bool__", [](const NodePredictiond& p) { return bool(p); })
      .def("__len__", [](const NodePredictiond& p) { return p.nodes.rows(); })
      .def("__repr__", [](const NodePredictiond& p) {
        return detail::concat("NodePrediction(status='", to_string(p.status), "', nodes=", p.nodes.rows(), ")");
      });

  m.def(
      "predict_nodes",
      [](const py::object& reference, const py::object& previous, const py::object& target, double link_length,
         int count, std::optional<double> s_previous, const std::string& rule) {
        const Points2 ref = as_points(reference, "reference", 2);
        return predict_nodes<double>(ref, as_point(previous, "previous"), as_point(target, "target"), link_length,
                                     count, s_previous, prediction_rule_from_string(rule));
      },
      py::arg("reference"), py::arg("previous"), py::arg("target"), py::arg("link_length"), py::arg("count") = 5,
      py::kw_only(), py::arg("s_previous") = py::none(), py::arg("rule") = "first_beyond",
      R"doc(
Configuration prediction, eq. (15): the next `count` follow-the-leader nodes on a reference.

Each node is a point of the reference polyline at exactly link_length from the one before (the
first from `previous`). rule "first_beyond" (default) takes the first intersection along the curve
beyond the previous node's curve position; "nearest_target" (eq. 15 literally, but never
backwards) the one nearest the target. When the reference's end is within link_length and no
intersection lies ahead, the end is the last node (status "reached_end").

  reference  (M, 2) polyline, start first;  previous (2,) node G_{i-1};  target (2,)
  link_length  node spacing (> 0);  count  nodes wanted (>= 1)
  s_previous   arc length of `previous` on the reference (default: its closest point's)
Returns a NodePrediction (nodes (k, 2), s (k,), status, message).)doc");

  m.def(
      "project_onto_polyline",
      [](const py::object& polyline, const py::object& point) {
        const Points2 p = as_points(polyline, "polyline", 1);
        const auto r = project_onto_polyline<double>(p, as_point(point, "point"));
        return py::make_tuple(r.s, py::array_t<double>(2, r.point.data()), r.distance, r.segment);
      },
      py::arg("polyline"), py::arg("point"),
      "Closest point of an (M, 2) polyline to a (2,) point -> (s, point (2,), distance, segment index); "
      "on ties the smallest arc length s.");
}

// The Scene overloads of plan_reference / plan_reference_path, bound after bind_io (which
// registers Scene) so that their signatures name the type.
void bind_reference_scene(py::module_& m) {
  auto options_of = &reference_options;
  const ReferenceOptions d;
  // The same on a Scene (read_scene, parse_scene): the scene's robot, tolerance and obstacles;
  // its own `reference`, if any, is ignored (as in C++ plan_reference_path).
  auto plan_scene = [options_of](const Scene& scene, const std::string& method, std::uint64_t seed, double time_limit,
                                 int max_iterations, int population, int waypoints, double tip_margin,
                                 double clearance_band, double w_clearance, double w_turn, double w_excess,
                                 double turn_allowance, double grid_resolution) {
    const ReferenceOptions o = options_of(method, seed, time_limit, max_iterations, population, waypoints, tip_margin,
                                          clearance_band, w_clearance, w_turn, w_excess, turn_allowance,
                                          grid_resolution);
    py::gil_scoped_release nogil;
    return plan_reference_path(scene, o);
  };
#define HRMPLAN_SCENE_ARGS                                                                                             \
  py::arg("scene"), py::kw_only(), py::arg("method") = "auto", py::arg("seed") = d.seed,                               \
      py::arg("time_limit") = d.time_limit, py::arg("max_iterations") = d.max_iterations,                              \
      py::arg("population") = d.population, py::arg("waypoints") = d.waypoints, py::arg("tip_margin") = d.tip_margin, \
      py::arg("clearance_band") = d.clearance_band, py::arg("w_clearance") = d.w_clearance,                            \
      py::arg("w_turn") = d.w_turn, py::arg("w_excess") = d.w_excess, py::arg("turn_allowance") = d.turn_allowance,   \
      py::arg("grid_resolution") = d.grid_resolution
  const char* scene_doc =
      "The same on a Scene (read_scene / parse_scene): its robot, tolerance, obstacles and walls; a reference the "
      "scene carries is ignored. Options as above.";
  m.def("plan_reference", plan_scene, HRMPLAN_SCENE_ARGS, scene_doc);
  m.def("plan_reference_path", plan_scene, HRMPLAN_SCENE_ARGS, "Same as plan_reference (the C++ name), on a Scene.");
#undef HRMPLAN_SCENE_ARGS
}

}  // namespace hrmplan::python
