#pragma once
// Shared declarations of the binding sources: one bind_<area>() per area, called from module.cpp.
#include "hrmplan/planning/reference_path.hpp"

#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

namespace hrmplan::python {

namespace py = pybind11;

void bind_core(py::module_& m);
void bind_cables(py::module_& m);
void bind_reference(py::module_& m);  // bind_planning_reference.cpp
void bind_reference_scene(py::module_& m);  // bind_planning_reference.cpp (after bind_io: Scene)
void bind_io(py::module_& m);
void bind_planner(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_collision3d(py::module_& m);  // after bind_io (uses Scene3, Sphere, ...)
void bind_envelope(py::module_& m);
void bind_trajectory(py::module_& m);  // after bind_io (uses Plan, PlanarRobot)
void bind_reference3(py::module_& m);  // bind_planning_reference3.cpp; after bind_collision3d

/// ReferenceOptions from the keyword arguments of plan_reference / plan_reference3 (bind_planning_reference.cpp).
ReferenceOptions reference_options(const std::string& method, std::uint64_t seed, double time_limit, int max_iterations,
                                   int population, int waypoints, double tip_margin, double clearance_band,
                                   double w_clearance, double w_turn, double w_excess, double turn_allowance,
                                   double grid_resolution);

}  // namespace hrmplan::python
