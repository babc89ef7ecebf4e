// Cable kinematics: eq. (3), eq. (4), CableLayout and the batched joint <-> cable maps.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>
#include <string>

#include "bindings.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/kinematics/cable_kinematics.hpp"

namespace hrmplan::python {

namespace {

using K = CableKinematicsd;
using RowMatrix = K::RowMatrix;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_str(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  os << (a.ndim() == 1 ? ",)" : ")");
  return os.str();
}

// A real numeric array (float or integer dtype) as C-order float64; anything else is refused
// with its dtype named.
Array as_real_array(py::handle obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a) detail::raise<InvalidArgument>(name, ": expected a numeric array, got ", std::string(py::str(py::type::of(obj))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    detail::raise<InvalidArgument>(name, ": expected a float or integer array, got dtype ", std::string(py::str(a.dtype())));
  return Array::ensure(a);
}

// Number of universal joints for a joint array whose last axis has `last` entries.
int joints_from_last(const CableLayout& lay, const py::array& q, py::ssize_t last, const char* name) {
  const int nmin = lay.min_universal_joints();
  if (last % 2 != 0 || last < 2 * nmin)
    detail::raise<InvalidArgument>(name, ": expected shape (", 2 * nmin, ",) or (N, ", 2 * nmin,
                                   ") (2 angles per universal joint, at least ", nmin,
                                   " joints for this layout), got ", shape_str(q));
  return static_cast<int>(last / 2);
}

void check_ndim(const py::array& a, const char* name, const std::string& expected) {
  if (a.ndim() != 1 && a.ndim() != 2)
    detail::raise<InvalidArgument>(name, ": expected shape ", expected, ", got ", shape_str(a));
}

Eigen::Map<const RowMatrix> rows_of(const Array& a) {
  const py::ssize_t N = a.ndim() == 1 ? 1 : a.shape(0);
  const py::ssize_t C = a.shape(a.ndim() - 1);
  return Eigen::Map<const RowMatrix>(a.data(), N, C);
}

// 1-D inputs are named without a row index, as the C++ single-configuration API does.
void check_finite_1d(const Array& a, const char* name) {
  if (a.ndim() != 1) return;
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    if (!std::isfinite(a.data()[i]))
      detail::raise<InvalidArgument>(name, "[", i, "] = ", a.data()[i], ": expected a finite angle (rad)");
}

std::string report_repr(const CableInverseReportd& r) {
  return detail::concat("CableInverseReport(converged=", r.converged ? "True" : "False",
                        ", iterations=", r.iterations, ", residual_norm=", r.residual_norm,
                        ", message='", r.message, "')");
}

}  // namespace

void bind_cables(py::module_& m) {
  m.def("universal_joint_cable_length", py::vectorize([](double theta_m, double theta_n, double phi, double rho, double h) {
          return universal_joint_cable_length(theta_m, theta_n, phi, rho, h);
        }),
        py::arg("theta_m"), py::arg("theta_n"), py::arg("phi"), py::arg("rho"), py::arg("h"),
        R"doc(Eq. (4): distance between the hole at angle phi on disk M and the same hole on disk N.

theta_m (rad) is the rotation about y_M, theta_n (rad) about the rotated x_M, phi (rad) the hole
angle in the disk frame (from x_M towards y_M), rho the hole-circle radius and h the disk to
joint-centre distance (length unit). Broadcasts over numpy arrays like a ufunc; 2h at zero angles.)doc");

  m.def("universal_joint_transform",
        [](double theta_m, double theta_n, double h) {
          const Eigen::Matrix4d T = universal_joint_transform(theta_m, theta_n, h);
          return Eigen::Matrix<double, 4, 4, Eigen::RowMajor>(T);
        },
        py::arg("theta_m"), py::arg("theta_n"), py::arg("h"),
        R"doc(Eq. (3): T_MN, the (4, 4) pose of disk frame N in disk frame M.

Rotation theta_m (rad) about y_M, then theta_n (rad) about the rotated x_M, both through the
joint centre [0, 0, h]; at zero angles a translation by 2h along z_M.)doc");

  py::class_<CableLayout>(m, "CableLayout", R"doc(Routing of the driving cables (paper Sec. 2.2.2).

rho: hole-circle radius; h: disk to joint-centre distance (length unit); hole_angles (m,): each
cable's hole angle in the arm's y-z cross-section, from +y towards +z (rad); end_joint (m,): the
universal joint (0-based) where each cable is anchored; it crosses joints 0..end_joint.)doc")
      .def(py::init([](double rho, double h, std::vector<double> hole_angles, std::vector<int> end_joint) {
             return CableLayout(rho, h, std::move(hole_angles), std::move(end_joint));
           }),
           py::arg("rho"), py::arg("h"), py::arg("hole_angles"), py::arg("end_joint"),
           "A validated layout (raises InvalidArgument naming the bad field, index and value).")
      .def_static("paper", &CableLayout::paper, py::arg("universal_joints") = 8,
                  "The paper arm's layout with our defaults: rho = 20 mm, h = 20 mm, 3 cables per\n"
                  "joint; cable 3k+i ends at joint k at angle k*120/n + 120 i degrees.")
      .def_readwrite("rho", &CableLayout::rho, "hole-circle radius (length unit)")
      .def_readwrite("h", &CableLayout::h, "disk to universal-joint centre distance (length unit)")
      .def_property(
          "hole_angles",
          [](const CableLayout& l) { return py::array_t<double>(l.hole_angles.size(), l.hole_angles.data()); },
          [](CableLayout& l, std::vector<double> v) { l.hole_angles = std::move(v); },
          "(m,) hole angle of each cable (rad, arm y-z plane, from +y towards +z); returns a copy")
      .def_property(
          "end_joint",
          [](const CableLayout& l) { return py::array_t<int>(l.end_joint.size(), l.end_joint.data()); },
          [](CableLayout& l, std::vector<int> v) { l.end_joint = std::move(v); },
          "(m,) universal joint (0-based) at which each cable ends; returns a copy")
      .def_property_readonly("cables", &CableLayout::cables, "number of cables m")
      .def("validate", &CableLayout::validate, py::arg("throw_on_error") = true,
           "Checks the layout; raises InvalidArgument (or returns False) when invalid.")
      .def("min_universal_joints", &CableLayout::min_universal_joints, "max(end_joint) + 1")
      .def("max_bend_angle", &CableLayout::max_bend_angle,
           "2 atan(h / rho) (rad): the largest joint bend for which eq. (4) is physical")
      .def("__repr__", [](const CableLayout& l) {
        return detail::concat("CableLayout(rho=", l.rho, ", h=", l.h, ", cables=", l.cables(),
                              ", min_universal_joints=", l.min_universal_joints(), ")");
      });

  py::class_<CableInverseReportd>(m, "CableInverseReport", "Outcome of joints_from_cable_lengths().")
      .def_readonly("converged", &CableInverseReportd::converged, "residual_norm <= tolerance")
      .def_readonly("iterations", &CableInverseReportd::iterations, "accepted steps")
      .def_readonly("residual_norm", &CableInverseReportd::residual_norm, "||L(q) - L*||_2 (length unit)")
      .def_readonly("message", &CableInverseReportd::message, "what happened, in words")
      .def("__bool__", [](const CableInverseReportd& r) { return r.converged; })
      .def("__repr__", &report_repr);

  m.def("cable_lengths",
        [](const CableLayout& layout, py::object q_obj) {
          Array q = as_real_array(q_obj, "q");
          check_ndim(q, "q", "(2n,) or (N, 2n)");
          const int n = joints_from_last(layout, q, q.shape(q.ndim() - 1), "q");
          check_finite_1d(q, "q");
          const K ck(layout, n);
          const auto Q = rows_of(q);
          Array out = q.ndim() == 1 ? Array({py::ssize_t(ck.cables())}) : Array({q.shape(0), py::ssize_t(ck.cables())});
          Eigen::Map<RowMatrix> L(out.mutable_data(), Q.rows(), ck.cables());
          {
            py::gil_scoped_release release;
            ck.lengths_batch(Q, L);
          }
          return out;
        },
        py::arg("layout"), py::arg("q"),
        R"doc(Cable lengths (sum of eq. (4) over the joints each cable crosses).

q: (2n,) or (N, 2n) arm joint angles (rad) in Table II order; n is q.shape[-1] / 2.
Returns (m,) or (N, m) lengths in the layout's unit. Frames and hole angles: see the README.)doc");

  m.def("cable_jacobian",
        [](const CableLayout& layout, py::object q_obj) {
          Array q = as_real_array(q_obj, "q");
          check_ndim(q, "q", "(2n,) or (N, 2n)");
          const int n = joints_from_last(layout, q, q.shape(q.ndim() - 1), "q");
          check_finite_1d(q, "q");
          const K ck(layout, n);
          const auto Q = rows_of(q);
          const py::ssize_t mm = ck.cables(), d = ck.dof();
          Array out = q.ndim() == 1 ? Array({mm, d}) : Array({q.shape(0), mm, d});
          Eigen::Map<RowMatrix> J(out.mutable_data(), Q.rows(), mm * d);
          {
            py::gil_scoped_release release;
            ck.jacobian_batch(Q, J);
          }
          return out;
        },
        py::arg("layout"), py::arg("q"),
        R"doc(Analytic Jacobian J_L_q = dL/dq of the cable lengths.

q: (2n,) or (N, 2n) joint angles (rad). Returns (m, 2n) or (N, m, 2n) (length unit per rad);
entry (c, i) is 0 unless cable c crosses joint i // 2.)doc");

  m.def("cable_length_rates",
        [](const CableLayout& layout, py::object q_obj, py::object qd_obj) -> py::tuple {
          Array q = as_real_array(q_obj, "q"), qd = as_real_array(qd_obj, "q_dot");
          check_ndim(q, "q", "(2n,) or (N, 2n)");
          if (qd.ndim() != q.ndim() || qd.shape(0) != q.shape(0) || (q.ndim() == 2 && qd.shape(1) != q.shape(1)))
            detail::raise<InvalidArgument>("q_dot: expected the shape of q ", shape_str(q), ", got ", shape_str(qd));
          const int n = joints_from_last(layout, q, q.shape(q.ndim() - 1), "q");
          check_finite_1d(q, "q");
          check_finite_1d(qd, "q_dot");
          const K ck(layout, n);
          const auto Q = rows_of(q);
          const auto QD = rows_of(qd);
          const py::ssize_t mm = ck.cables();
          Array L = q.ndim() == 1 ? Array({mm}) : Array({q.shape(0), mm});
          Array R = q.ndim() == 1 ? Array({mm}) : Array({q.shape(0), mm});
          Eigen::Map<RowMatrix> Lm(L.mutable_data(), Q.rows(), mm), Rm(R.mutable_data(), Q.rows(), mm);
          {
            py::gil_scoped_release release;
            typename K::Vector l(mm), r(mm);
            for (Eigen::Index i = 0; i < Q.rows(); ++i) {
              ck.length_rates(Q.row(i).transpose(), QD.row(i).transpose(), l, r);
              Lm.row(i) = l.transpose();
              Rm.row(i) = r.transpose();
            }
          }
          return py::make_tuple(L, R);
        },
        py::arg("layout"), py::arg("q"), py::arg("q_dot"),
        R"doc(Cable lengths at q and their rates J_L_q q_dot, crossing by crossing (no Jacobian formed).

q, q_dot: (2n,) or (N, 2n) joint angles (rad) and rates (rad/s). Returns (lengths, rates), each
(m,) or (N, m) (length unit, length unit / s).)doc");

  m.def("joints_from_cable_lengths",
        [](const CableLayout& layout, py::object lengths_obj, py::object q0_obj, int max_iterations,
           double residual_tolerance, double initial_damping, double max_step) -> py::tuple {
          Array L = as_real_array(lengths_obj, "lengths");
          const py::ssize_t mm = layout.cables();
          const std::string lexp = detail::concat("(", mm, ",) or (N, ", mm, ")");
          check_ndim(L, "lengths", lexp);
          if (L.shape(L.ndim() - 1) != mm)
            detail::raise<InvalidArgument>("lengths: expected shape ", lexp, ", got ", shape_str(L));
          const bool batched = L.ndim() == 2;
          const py::ssize_t N = batched ? L.shape(0) : 1;
          int n = layout.min_universal_joints();
          Array q0;
          if (!q0_obj.is_none()) {
            q0 = as_real_array(q0_obj, "q0");
            check_ndim(q0, "q0", batched ? "(2n,) or (N, 2n)" : "(2n,)");
            n = joints_from_last(layout, q0, q0.shape(q0.ndim() - 1), "q0");
            if (q0.ndim() == 2 && (!batched || q0.shape(0) != N))
              detail::raise<InvalidArgument>("q0: expected shape (", 2 * n, ",)", batched ? detail::concat(" or (", N, ", ", 2 * n, ")") : std::string(),
                                             ", got ", shape_str(q0));
          }
          const K ck(layout, n);
          const py::ssize_t d = ck.dof();
          Array qout = batched ? Array({N, d}) : Array({d});
          Eigen::Map<RowMatrix> Q(qout.mutable_data(), N, d);
          if (q0_obj.is_none()) Q.setZero();
          else if (q0.ndim() == 1) Q.rowwise() = Eigen::Map<const Eigen::RowVectorXd>(q0.data(), d);
          else Q = rows_of(q0);
          CableInverseOptions o;
          o.max_iterations = max_iterations;
          o.residual_tolerance = residual_tolerance;
          o.initial_damping = initial_damping;
          o.max_step = max_step;
          if (!batched) {
            Eigen::Map<Eigen::VectorXd> q1(qout.mutable_data(), d);
            CableInverseReportd rep;
            {
              py::gil_scoped_release release;
              rep = ck.joints_from_lengths(Eigen::Map<const Eigen::VectorXd>(L.data(), mm), q1, o);
            }
            return py::make_tuple(qout, rep);
          }
          std::vector<CableInverseReportd> reps;
          {
            py::gil_scoped_release release;
            reps = ck.joints_from_lengths_batch(rows_of(L), Q, o);
          }
          return py::make_tuple(qout, py::cast(reps));
        },
        py::arg("layout"), py::arg("lengths"), py::arg("q0") = py::none(), py::arg("max_iterations") = 100,
        py::arg("residual_tolerance") = 0.0, py::arg("initial_damping") = 1e-3, py::arg("max_step") = 0.5,
        R"doc(Joint angles from cable lengths (damped Gauss-Newton / Levenberg-Marquardt).

lengths: (m,) or (N, m) target lengths (length unit, finite, >= 0).
q0: start, (2n,) (used for every row) or (N, 2n); default zeros with n = layout.min_universal_joints().
residual_tolerance <= 0 picks 64 eps sqrt(m) max(1, max L*, 2 h n).
Returns (q, report) with q (2n,) and a CableInverseReport, or (q (N, 2n), list of N reports).
Non-convergence (unreachable lengths, start too far) is reported, not raised.)doc");
}

}  // namespace hrmplan::python
