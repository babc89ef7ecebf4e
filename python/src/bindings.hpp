#pragma once
// Shared declarations of the binding sources: one bind_<area>() per area, called from module.cpp.
#include <pybind11/pybind11.h>

namespace hrmplan::python {

namespace py = pybind11;

void bind_core(py::module_& m);
void bind_cables(py::module_& m);
void bind_reference(py::module_& m);  // bind_planning_reference.cpp
void bind_io(py::module_& m);
void bind_planner(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_collision3d(py::module_& m);  // after bind_io (uses Scene3, Sphere, ...)
void bind_envelope(py::module_& m);
void bind_trajectory(py::module_& m);  // after bind_io (uses Plan, PlanarRobot)

}  // namespace hrmplan::python
