// Entry point of hrmplan._core: each area binds itself.
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "hrmplan compiled core: kinematics, cables, envelopes, collision, planning (C++17).";
  hrmplan::python::bind_core(m);
  hrmplan::python::bind_cables(m);
  hrmplan::python::bind_reference(m);
  hrmplan::python::bind_io(m);
  hrmplan::python::bind_reference_scene(m);
  hrmplan::python::bind_planner(m);
  hrmplan::python::bind_kinematics(m);
  hrmplan::python::bind_collision3d(m);
  hrmplan::python::bind_reference3(m);
  hrmplan::python::bind_envelope(m);
  hrmplan::python::bind_trajectory(m);
}
