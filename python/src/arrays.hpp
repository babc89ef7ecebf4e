#pragma once
// numpy <-> Eigen conversions shared by the binding sources, with errors that name the argument
// and the shape it had ("reference: expected an (N, 3) array, got shape (4, 2)").
#include "hrmplan/core/error.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>

#include <algorithm>
#include <string>

namespace hrmplan::python {

namespace py = pybind11;

/// A C-order float64 array (converted from any numeric array-like).
using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// "(3, 2)" or "(3,)".
inline std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// An (N, Dim) float array as a row-major point list.
template <int Dim>
Eigen::Matrix<double, Eigen::Dynamic, Dim, Eigen::RowMajor> to_points(const py::handle& obj, const char* name,
                                                                     py::ssize_t min_rows = 0) {
  Arr a = Arr::ensure(obj);
  if (!a) detail::raise<InvalidArgument>(name, ": expected an (N, ", Dim, ") array of numbers");
  if (a.ndim() != 2 || a.shape(1) != Dim)
    detail::raise<InvalidArgument>(name, ": expected an (N, ", Dim, ") array, got shape ", shape_of(a));
  if (a.shape(0) < min_rows)
    detail::raise<InvalidArgument>(name, ": expected at least ", min_rows, " points, got ", a.shape(0));
  Eigen::Matrix<double, Eigen::Dynamic, Dim, Eigen::RowMajor> out(a.shape(0), Dim);
  std::copy(a.data(), a.data() + a.size(), out.data());
  return out;
}

/// A (Dim,) float array as a vector.
template <int Dim>
Eigen::Matrix<double, Dim, 1> to_vector(const py::handle& obj, const char* name) {
  Arr a = Arr::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != Dim)
    detail::raise<InvalidArgument>(name, ": expected a (", Dim, ",) array, got ",
                                   a ? "shape " + shape_of(a) : std::string("a non-numeric value"));
  Eigen::Matrix<double, Dim, 1> v;
  std::copy(a.data(), a.data() + Dim, v.data());
  return v;
}

/// A 1-D float array as a vector.
inline Eigen::VectorXd to_vectorx(const py::handle& obj, const char* name) {
  Arr a = Arr::ensure(obj);
  if (!a || a.ndim() != 1)
    detail::raise<InvalidArgument>(name, ": expected a 1-D array, got ", a ? "shape " + shape_of(a) : std::string("a non-numeric value"));
  Eigen::VectorXd v(a.shape(0));
  std::copy(a.data(), a.data() + a.size(), v.data());
  return v;
}

}  // namespace hrmplan::python
