// The 3-D tip reference path (plan_reference3: C++ plan_reference_path on a Scene3 and a
// CollisionWorld3), its result, and the floor-arc helper.
#include "bindings.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/reference_path3.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>

namespace hrmplan::python {

void bind_reference3(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<ReferenceResult3>(m, "ReferenceResult3",
                               "A 3-D tip reference path (see plan_reference3). Lengths in the scene's unit.")
      .def_readonly("found", &ReferenceResult3::found,
                    "a collision-free path for the tip ball obeying the base-plane rule was found")
      .def_property_readonly(
          "waypoints", [](const ReferenceResult3& r) { return Eigen::MatrixXd(r.waypoints); },
          "(M, 3) waypoints: the start tip first, the target (or a free point within tolerance) last")
      .def_readonly("length", &ReferenceResult3::length, "path length")
      .def_readonly("min_distance", &ReferenceResult3::min_distance,
                    "smallest distance from the path to any obstacle (within 1e-3 link_length, refined locally)")
      .def_readonly("min_clearance", &ReferenceResult3::min_clearance, "min_distance - half_width")
      .def_readonly("tip_radius", &ReferenceResult3::tip_radius, "radius of the tip ball kept clear (half_width + margin)")
      .def_readonly("max_turn_per_link", &ReferenceResult3::max_turn_per_link,
                    "largest turning within one link length of arc (rad)")
      .def_readonly("cost", &ReferenceResult3::cost, "cost J of the returned path")
      .def_readonly("grid_cost", &ReferenceResult3::grid_cost, "cost J of the grid path (0 if none)")
      .def_readonly("iterations", &ReferenceResult3::iterations, "PS-ABC iterations run")
      .def_readonly("evaluations", &ReferenceResult3::evaluations, "PS-ABC cost evaluations")
      .def_readonly("time_ms", &ReferenceResult3::time_ms, "wall-clock time of the call (ms)")
      .def_readonly("method", &ReferenceResult3::method, "\"grid\", \"psabc\", \"scene\" or \"\" (nothing found)")
      .def_readonly("message", &ReferenceResult3::message, "why nothing was found, or notes")
      .def_readonly("floor_arc", &ReferenceResult3::floor_arc,
                    "arc length from waypoints[0] where the path first leaves the base plane (length if never)")
      .def_readonly("z0", &ReferenceResult3::z0, "height of the base plane (start_backbone[0])")
      .def_readonly("off_plane_budget", &ReferenceResult3::off_plane_budget,
                    "longest off-plane end allowed (0.9 links link_length, less what the start spends)")
      .def_readonly("grid_cells", &ReferenceResult3::grid_cells, "grid cells the search touched")
      .def_readonly("grid_evaluations", &ReferenceResult3::grid_evaluations, "exact clearance evaluations of cells")
      .def("__bool__", [](const ReferenceResult3& r) { return r.found; })
      .def("__repr__", [](const ReferenceResult3& r) {
        return detail::concat("ReferenceResult3(found=", r.found ? "True" : "False", ", method='", r.method,
                              "', length=", r.length, ", floor_arc=", r.floor_arc, ", waypoints=", r.waypoints.rows(), ")");
      });

  const ReferenceOptions d;
  auto plan = [](const Scene3& scene, const py::object& world, bool use_scene_reference, const std::string& method,
                 std::uint64_t seed, double time_limit, int max_iterations, int population, int waypoints,
                 double tip_margin, double clearance_band, double w_clearance, double w_turn, double w_excess,
                 double turn_allowance, double grid_resolution, int max_grid_cells, int max_evaluations) {
    ReferenceOptions o = reference_options(method, seed, time_limit, max_iterations, population, waypoints, tip_margin,
                                           clearance_band, w_clearance, w_turn, w_excess, turn_allowance,
                                           grid_resolution);
    o.max_grid_cells = max_grid_cells;
    o.max_evaluations = max_evaluations;
    std::optional<CollisionWorld3> own;
    const CollisionWorld3* w = nullptr;
    if (world.is_none()) {
      py::gil_scoped_release nogil;
      own.emplace(scene);  // reads the mesh files
      w = &*own;
    } else {
      w = &world.cast<const CollisionWorld3&>();
    }
    py::gil_scoped_release nogil;
    return use_scene_reference ? reference_for_scene(scene, *w, o) : plan_reference_path(scene, *w, o);
  };
  m.def("plan_reference3", plan, "scene"_a, "world"_a = py::none(), py::kw_only(), "use_scene_reference"_a = false,
        "method"_a = "auto", "seed"_a = d.seed, "time_limit"_a = d.time_limit, "max_iterations"_a = d.max_iterations,
        "population"_a = d.population, "waypoints"_a = d.waypoints, "tip_margin"_a = d.tip_margin,
        "clearance_band"_a = d.clearance_band, "w_clearance"_a = d.w_clearance, "w_turn"_a = d.w_turn,
        "w_excess"_a = d.w_excess, "turn_allowance"_a = d.turn_allowance, "grid_resolution"_a = d.grid_resolution,
        "max_grid_cells"_a = d.max_grid_cells, "max_evaluations"_a = d.max_evaluations,
        R"doc(
Plans the 3-D tip reference path of a Scene3 (C++ plan_reference_path; reference_for_scene with
use_scene_reference=True), on the obstacles at their true size, under the base-plane rule: the
path stays in the base plane z = z0 except for an end of at most 0.9 links link_length (the
base never leaves the plane). world: the scene's CollisionWorld3 (built from the scene when None;
pass one to reuse it). Options as in plan_reference, plus max_grid_cells (cells the lazy 3-D grid
may touch) and max_evaluations (PS-ABC cost evaluations, a count: < 0 automatic, 336 = the
colony of 16 and 20 iterations, so more max_iterations also need max_evaluations = 0, unbounded,
or a larger count). "No path" is a result (found False; message starts with "no corridor", "time limit"
or "the base-plane rule"), not an exception. Releases the GIL.
Returns a ReferenceResult3 (waypoints as an (M, 3) array).)doc");
  m.def("reference_floor_arc", [](const Points3& path, double z0, double tol) { return floor_arc(path, z0, tol); },
        "path"_a, "z0"_a, "tol"_a,
        "Arc length along an (M, 3) path where it first leaves the plane z = z0 (|z - z0| > tol); its length if never.");
}

}  // namespace hrmplan::python
