// Kinematics of the paper's arm: class Hrm (double), batched over numpy arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "hrmplan/io/urdf.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"

namespace hrmplan::python {
namespace {

using Rows = Hrmd::Rows;
using RowMap = Eigen::Map<Rows>;
using ConstRowMap = Eigen::Map<const Rows>;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Batches at least this big release the GIL while C++ loops.
constexpr py::ssize_t kReleaseGil = 256;

std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

/// A real-valued array as C-contiguous float64 (converted when needed); rejects other kinds.
Array as_real(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a) detail::raise(name, ": expected a numeric array, got ", std::string(py::str(py::type::of(obj).attr("__name__"))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    detail::raise(name, ": expected a real (float or integer) array, got dtype ", std::string(py::str(a.dtype())));
  return Array::ensure(a);
}

/// Checks that `a` has shape (*lead, ...tail) with ndim = tail.size() (single) or +1 (batch).
/// Returns N (-1 for a single item).
py::ssize_t batch_size(const Array& a, const std::vector<py::ssize_t>& tail, const char* name) {
  const py::ssize_t nt = py::ssize_t(tail.size());
  auto expected = [&]() {
    std::string t;
    for (std::size_t i = 0; i < tail.size(); ++i) t += (i ? ", " : "") + std::to_string(tail[i]);
    return detail::concat("(", t, tail.size() == 1 ? ",)" : ")", " or (N, ", t, ")");
  };
  if (a.ndim() != nt && a.ndim() != nt + 1)
    detail::raise(name, ": expected shape ", expected(), ", got ", shape_str(a));
  const py::ssize_t off = a.ndim() - nt;
  for (py::ssize_t i = 0; i < nt; ++i)
    if (a.shape(off + i) != tail[std::size_t(i)]) detail::raise(name, ": expected shape ", expected(), ", got ", shape_str(a));
  return off ? a.shape(0) : -1;
}

Array make(py::ssize_t n, const std::vector<py::ssize_t>& tail) {
  std::vector<py::ssize_t> shape;
  if (n >= 0) shape.push_back(n);
  shape.insert(shape.end(), tail.begin(), tail.end());
  return Array(shape);
}

ConstRowMap rows_of(const Array& a, py::ssize_t n, py::ssize_t cols) { return ConstRowMap(a.data(), n < 0 ? 1 : n, cols); }
RowMap rows_of(Array& a, py::ssize_t n, py::ssize_t cols) { return RowMap(a.mutable_data(), n < 0 ? 1 : n, cols); }

/// Runs f with the GIL released for big batches.
template <class F>
void run(py::ssize_t n, F&& f) {
  if (n >= kReleaseGil) {
    py::gil_scoped_release release;
    f();
  } else {
    f();
  }
}

/// The caller's output array `out=` (None: a new array): it must be a writeable C-contiguous
/// float64 ndarray of exactly the result's shape that does not overlap the input. Reusing one
/// saves the allocation and the kernel's first-touch page faults of a fresh array (for a 10k batch
/// of frames, 11.5 MB).
Array out_array(const py::object& out_obj, py::ssize_t n, const std::vector<py::ssize_t>& tail, const Array& in) {
  if (out_obj.is_none()) return make(n, tail);
  std::vector<py::ssize_t> shape;
  if (n >= 0) shape.push_back(n);
  shape.insert(shape.end(), tail.begin(), tail.end());
  std::string want = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) want += (i ? ", " : "") + std::to_string(shape[i]);
  want += shape.size() == 1 ? ",)" : ")";
  if (!py::isinstance<py::array>(out_obj))
    detail::raise("out: expected a numpy array of shape ", want, ", got ",
                  std::string(py::str(py::type::of(out_obj).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(out_obj);
  if (!a.dtype().is(py::dtype::of<double>()))
    detail::raise("out: expected dtype float64, got ", std::string(py::str(a.dtype())));
  if (!(a.flags() & py::array::c_style)) detail::raise("out: expected a C-contiguous array");
  if (!a.writeable()) detail::raise("out: expected a writeable array");
  bool same = a.ndim() == py::ssize_t(shape.size());
  for (py::ssize_t i = 0; same && i < a.ndim(); ++i) same = a.shape(i) == shape[std::size_t(i)];
  if (!same) detail::raise("out: expected shape ", want, ", got ", shape_str(a));
  const char* o0 = static_cast<const char*>(a.data());
  const char* i0 = reinterpret_cast<const char*>(in.data());
  if (o0 < i0 + in.nbytes() && i0 < o0 + a.nbytes()) detail::raise("out: must not overlap the input q");
  return py::reinterpret_borrow<Array>(a);
}

// Q (16,) or (N, 16) -> out of shape (tail) or (N, tail), via a batch member.
template <class Method>
Array fk_call(const Hrmd& m, const py::handle& q_obj, const std::vector<py::ssize_t>& out_tail, py::ssize_t out_cols,
              Method method, const py::object& out_obj = py::none()) {
  const Array q = as_real(q_obj, "q");
  const py::ssize_t n = batch_size(q, {m.num_joints()}, "q");
  Array out = out_array(out_obj, n, out_tail, q);
  const ConstRowMap Q = rows_of(q, n, m.num_joints());
  RowMap O = rows_of(out, n, out_cols);
  // Error messages of the batch calls say "Q[c, j]"; a single call's say "q[j]".
  if (n < 0) {
    m.check_joints(Eigen::Map<const Eigen::VectorXd>(q.data(), m.num_joints()));
  }
  run(n, [&] { (m.*method)(Q, O); });
  return out;
}

template <class Method>
Array world_call(const Hrmd& m, const py::handle& base_obj, const py::handle& q_obj,
                 const std::vector<py::ssize_t>& out_tail, py::ssize_t out_cols, Method method) {
  const Array b = as_real(base_obj, "base");
  const Array q = as_real(q_obj, "q");
  const py::ssize_t n = batch_size(q, {m.num_joints()}, "q");
  const py::ssize_t nb = batch_size(b, {3}, "base");
  if (nb != n)
    detail::raise("base: expected shape ", n < 0 ? "(3,)" : detail::concat("(", n, ", 3)"), " to match q, got ",
                  shape_str(b));
  Array out = make(n, out_tail);
  const ConstRowMap Q = rows_of(q, n, m.num_joints()), B = rows_of(b, n, 3);
  RowMap O = rows_of(out, n, out_cols);
  run(n, [&] { (m.*method)(B, Q, O); });
  return out;
}

std::vector<PairOrder> parse_pair_axes(const py::object& obj) {
  std::vector<PairOrder> v;
  if (obj.is_none()) return v;
  py::ssize_t k = 0;
  for (const py::handle& item : obj) {
    std::string s;
    if (py::isinstance<py::str>(item)) {
      s = item.cast<std::string>();
    } else {
      const auto pair = item.cast<std::vector<std::string>>();
      for (std::size_t i = 0; i < pair.size(); ++i) s += (i ? "," : "") + pair[i];
    }
    if (s == "z,-y") {
      v.push_back(PairOrder::yaw_pitch);
    } else if (s == "-y,z") {
      v.push_back(PairOrder::pitch_yaw);
    } else {
      detail::raise("pair_axes[", k, "]: expected (\"z\", \"-y\") or (\"-y\", \"z\"), got \"", s, "\"");
    }
    ++k;
  }
  return v;
}

BaseType parse_base(const std::string& s) {
  if (s == "fixed") return BaseType::fixed;
  if (s == "differential_drive") return BaseType::differential_drive;
  detail::raise("base: expected \"fixed\" or \"differential_drive\", got \"", s, "\"");
}

}  // namespace

void bind_kinematics(py::module_& m) {
  py::class_<Hrmd> c(m, "Hrm", R"doc(
The paper's hyper-redundant arm (Section 2, Table II, eq. 1), immutable.

Frames: base frame B at pair 0's centre, +x along the straight arm, +z up. Pair k sits at
[k d_l, 0, 0]; Table II's axis order alternates (z, -y), (-y, z), ... Joint vector q: the 2n
angles theta_1..theta_2n in Table II order (rad). Backbone: n+1 points (pair centres, then the
tip), in B, length unit of the model (mm for the paper robot). Twists are [v; omega].
Batched calls take (N, 16) arrays, loop in C++ (GIL released for big batches) and return arrays.
)doc");
  c.def(py::init([](int universal_joints, double link_length, std::optional<double> tip_offset,
                    const py::object& pair_axes, const std::string& base, double half_width, double joint_limit,
                    const std::string& units) {
          HrmParameters p;
          p.universal_joints = universal_joints;
          p.link_length = link_length;
          p.tip_offset = tip_offset;
          p.pair_orders = parse_pair_axes(pair_axes);
          p.base = parse_base(base);
          p.half_width = half_width;
          p.joint_limit = joint_limit;
          p.units = units;
          return Hrmd(p);
        }),
        py::kw_only(), py::arg("universal_joints") = 8, py::arg("link_length") = 128.5,
        py::arg("tip_offset") = py::none(), py::arg("pair_axes") = py::none(),
        py::arg("base") = "differential_drive", py::arg("half_width") = 25.0,
        py::arg("joint_limit") = 1.5707963267948966, py::arg("units") = "mm",
        R"doc(Builds a model. tip_offset: last pair centre to tip (default link_length);
pair_axes: one ("z", "-y") or ("-y", "z") per pair (default Table II, alternating);
base: "differential_drive" (2 DOF: forward speed, yaw rate) or "fixed".
Raises InvalidArgument naming the bad parameter.)doc");
  c.def_static("paper", &Hrmd::paper, "The paper's arm: 8 universal joints, d_l = 128.5 mm, 2-DOF base (18 DOF).");
  c.def_static("from_json", &Hrmd::from_json, py::arg("path"),
               "Loads a robot JSON file (hrmplan-robot/1). Raises FormatError naming file and key path.");
  c.def_static(
      "from_json_text", [](const std::string& text) { return Hrmd(parse_robot_json(text, "<string>")); },
      py::arg("text"), "Parses robot JSON text.");
  c.def("to_json", &Hrmd::to_json, py::arg("path"), "Writes the parameters to a robot JSON file.");
  c.def(
      "json_text", [](const Hrmd& h) { return robot_json_text(h.parameters()); }, "The robot JSON text of this model.");
  c.def(
      "to_urdf",
      [](const Hrmd& h, std::optional<std::string> path, const std::string& name, double scale, double effort,
         double velocity, bool geometry) {
        UrdfOptions o;
        o.robot_name = name;
        o.scale = scale;
        o.effort_limit = effort;
        o.velocity_limit = velocity;
        o.geometry = geometry;
        std::string text = urdf_text(h, o);  // validates before anything is written
        if (path) write_urdf(*path, h, o);
        return text;
      },
      py::arg("path") = py::none(), py::kw_only(), py::arg("robot_name") = "hrm", py::arg("scale") = 0.0,
      py::arg("effort_limit") = 1.0, py::arg("velocity_limit") = 1.0, py::arg("geometry") = true,
      R"doc(The URDF of this model (XML text; written atomically to `path` too when given).
Joints theta_1..theta_2n (revolute, Table II order = arm_joints), links base_link, pair_<k>_cross,
link_<k> (frame F_k, with the link's capsule as a cylinder and two spheres) and tip (T_B_E, fixed
joint). base_link is the base frame B, driven from outside (ROS's odom -> base_link). Lengths in
metres: scale = metres per model unit, 0 = from the model's units ("mm" -> 1e-3). Raises
InvalidArgument for a bad option, FormatError if the file cannot be written.)doc");
  c.def_property_readonly(
      "urdf_joint_names", [](const Hrmd& h) { return urdf_joint_names(h); },
      "names of the URDF's revolute joints in q order: theta_1 .. theta_2n");

  c.def_property_readonly("universal_joints", &Hrmd::universal_joints, "n, the number of universal joints");
  c.def_property_readonly("cables", &Hrmd::cables, "the arm's CableLayout (see cable_lengths())");
  c.def_property_readonly("num_joints", &Hrmd::num_joints, "2n arm joints");
  c.def_property_readonly("num_points", &Hrmd::num_points, "n+1 backbone points");
  c.def_property_readonly("num_base_dofs", &Hrmd::num_base_dofs, "2 for a differential-drive base, 0 for fixed");
  c.def_property_readonly("num_dofs", &Hrmd::num_dofs, "base + arm DOF (18 for the paper robot)");
  c.def_property_readonly("link_length", &Hrmd::link_length, "d_l (length unit)");
  c.def_property_readonly("tip_offset", &Hrmd::tip_offset, "last pair centre to tip (length unit)");
  c.def_property_readonly("half_width", &Hrmd::half_width, "link half width d_w (length unit)");
  c.def_property_readonly("joint_limit", &Hrmd::joint_limit, "joint angle bound (rad)");
  c.def_property_readonly("units", [](const Hrmd& h) { return h.parameters().units; }, "length unit name");
  c.def_property_readonly("base_type", [](const Hrmd& h) { return std::string(to_string(h.base_type())); },
                          "\"differential_drive\" or \"fixed\"");
  c.def_property_readonly(
      "pair_axes",
      [](const Hrmd& h) {
        py::list l;
        for (int k = 0; k < h.universal_joints(); ++k)
          l.append(h.pair_order(k) == PairOrder::yaw_pitch ? py::tuple(py::make_tuple("z", "-y"))
                                                           : py::tuple(py::make_tuple("-y", "z")));
        return l;
      },
      "per pair, its two axes in order, e.g. [('z', '-y'), ('-y', 'z'), ...]");
  c.def_property_readonly("home_pose", [](const Hrmd& h) { return Eigen::Matrix4d(h.home_pose()); },
                          "T_B_E(0), (4, 4)");
  c.def("pitch_joint", &Hrmd::pitch_joint, py::arg("k"), "index in q of pair k's -y (pitch) joint");
  c.def("yaw_joint", &Hrmd::yaw_joint, py::arg("k"), "index in q of pair k's z (yaw) joint");
  c.def("__repr__", [](const Hrmd& h) {
    return detail::concat("Hrm(universal_joints=", h.universal_joints(), ", link_length=", h.link_length(),
                          ", tip_offset=", h.tip_offset(), ", base='", to_string(h.base_type()), "', units='",
                          h.parameters().units, "')");
  });

  c.def(
      "backbone",
      [](const Hrmd& h, const py::handle& q, const py::object& out) {
        return fk_call(h, q, {h.num_points(), 3}, 3 * h.num_points(), &Hrmd::backbone_batch, out);
      },
      py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "Backbone points in the base frame: q (16,) -> (9, 3); (N, 16) -> (N, 9, 3). out: optional float64 "
      "array of the result's shape to write into (returned).");
  c.def(
      "frames",
      [](const Hrmd& h, const py::handle& q, const py::object& out) {
        return fk_call(h, q, {h.num_points(), 4, 4}, 16 * h.num_points(), &Hrmd::frames_batch, out);
      },
      py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "Link frames F_0..F_n (F_k at pair k's centre, +x along link k; F_n = tip pose): (16,) -> (9, 4, 4); "
      "(N, 16) -> (N, 9, 4, 4). out: optional float64 array of the result's shape to write into (returned).");
  c.def(
      "tip_pose",
      [](const Hrmd& h, const py::handle& q, const py::object& out) {
        return fk_call(h, q, {4, 4}, 16, &Hrmd::tip_pose_batch, out);
      },
      py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "T_B_E(q) (eq. 1): (16,) -> (4, 4); (N, 16) -> (N, 4, 4). out: optional float64 array of the result's "
      "shape to write into (returned).");
  c.def(
      "space_jacobian",
      [](const Hrmd& h, const py::handle& q, const py::object& out) {
        return fk_call(h, q, {6, h.num_joints()}, 6 * h.num_joints(), &Hrmd::space_jacobian_batch, out);
      },
      py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "Space Jacobian J_s, twist [v; omega] in B: (16,) -> (6, 16); (N, 16) -> (N, 6, 16). out: optional "
      "float64 array of the result's shape to write into (returned).");
  c.def(
      "body_jacobian",
      [](const Hrmd& h, const py::handle& q, const py::object& out) {
        return fk_call(h, q, {6, h.num_joints()}, 6 * h.num_joints(), &Hrmd::body_jacobian_batch, out);
      },
      py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "Body Jacobian J_b = Ad(T_B_E^-1) J_s: (16,) -> (6, 16); (N, 16) -> (N, 6, 16). out: optional float64 "
      "array of the result's shape to write into (returned).");
  c.def(
      "joints_from_backbone",
      [](const Hrmd& h, const py::handle& pts, std::optional<double> rel_tol) {
        const double tol = rel_tol ? *rel_tol : Hrmd::default_backbone_tolerance();
        const Array p = as_real(pts, "points");
        const py::ssize_t n = batch_size(p, {h.num_points(), 3}, "points");
        Array out = make(n, {h.num_joints()});
        const ConstRowMap P = rows_of(p, n, 3 * h.num_points());
        RowMap O = rows_of(out, n, h.num_joints());
        if (n < 0) {
          Eigen::Map<Eigen::VectorXd> q(out.mutable_data(), h.num_joints());
          h.joints_from_backbone(Eigen::Map<const Hrmd::Points>(p.data(), h.num_points(), 3), q, tol);
        } else {
          run(n, [&] { h.joints_from_backbone_batch(P, O, tol); });
        }
        return out;
      },
      py::arg("points"), py::arg("rel_tol") = py::none(),
      "Joint angles from backbone points (base frame): (9, 3) -> (16,); (N, 9, 3) -> (N, 16). Closed form per "
      "universal joint, |second angle| <= pi/2. rel_tol: link-length tolerance (default 1e-6). Raises "
      "InvalidArgument naming the point index and distance when the points are not a backbone.");
  c.def(
      "arm_joints_from_planar",
      [](const Hrmd& h, const py::handle& planar) {
        const Array a = as_real(planar, "planar");
        const py::ssize_t n = batch_size(a, {h.universal_joints()}, "planar");
        Array out = make(n, {h.num_joints()});
        RowMap O = rows_of(out, n, h.num_joints());
        h.arm_joints_from_planar_batch(rows_of(a, n, h.universal_joints()), O);
        return out;
      },
      py::arg("planar"),
      "Arm joints of a plan in the arm's x-z plane: the -y joints get the planar relative angles (positive turns "
      "+x towards +z), z joints 0: (8,) -> (16,); (N, 8) -> (N, 16).");
  c.def(
      "planar_from_arm_joints",
      [](const Hrmd& h, const py::handle& q, double tol) {
        const Array a = as_real(q, "q");
        const py::ssize_t n = batch_size(a, {h.num_joints()}, "q");
        Array out = make(n, {h.universal_joints()});
        RowMap O = rows_of(out, n, h.universal_joints());
        if (n < 0) {
          O.row(0) = h.planar_from_arm_joints(Eigen::Map<const Eigen::VectorXd>(a.data(), h.num_joints()), tol).transpose();
        } else {
          h.planar_from_arm_joints_batch(rows_of(a, n, h.num_joints()), O, tol);
        }
        return out;
      },
      py::arg("q"), py::arg("tol") = 1e-9,
      "Inverse of arm_joints_from_planar: (16,) -> (8,); (N, 16) -> (N, 8). Raises if a z joint exceeds tol (rad).");

  c.def(
      "world_backbone",
      [](const Hrmd& h, const py::handle& base, const py::handle& q) {
        return world_call(h, base, q, {h.num_points(), 3}, 3 * h.num_points(), &Hrmd::world_backbone_batch);
      },
      py::arg("base"), py::arg("q"),
      "World backbone T_W_B(x, y, heading) P_k: base (3,) + q (16,) -> (9, 3); base (N, 3) + q (N, 16) -> (N, 9, 3).");
  c.def(
      "world_tip_pose",
      [](const Hrmd& h, const py::handle& base, const py::handle& q) {
        return world_call(h, base, q, {4, 4}, 16, &Hrmd::world_tip_pose_batch);
      },
      py::arg("base"), py::arg("q"), "T_W_E = T_W_B(base) T_B_E(q): (4, 4) or (N, 4, 4).");
  auto world_jac = [](bool body) {
    return [body](const Hrmd& h, const py::handle& base, const py::handle& q) {
      const Array b = as_real(base, "base");
      const Array a = as_real(q, "q");
      const py::ssize_t n = batch_size(a, {h.num_joints()}, "q");
      const py::ssize_t nb = batch_size(b, {3}, "base");
      if (nb != n) detail::raise("base: expected one base pose per configuration, got shape ", shape_str(b));
      Array out = make(n, {6, h.num_dofs()});
      for (py::ssize_t i = 0; i < (n < 0 ? 1 : n); ++i) {
        const Eigen::Map<const Eigen::Vector3d> bi(b.data() + 3 * i);
        const Eigen::Map<const Eigen::VectorXd> qi(a.data() + i * h.num_joints(), h.num_joints());
        const Eigen::Matrix<double, 6, Eigen::Dynamic> J = body ? h.world_body_jacobian(bi, qi) : h.world_space_jacobian(bi, qi);
        Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data() + i * 6 * h.num_dofs(), 6,
                                                                             h.num_dofs()) = J;
      }
      return out;
    };
  };
  c.def("world_space_jacobian", world_jac(false), py::arg("base"), py::arg("q"),
        "World space Jacobian for [u, r, qdot] (u forward speed, r yaw rate): (6, 18) or (N, 6, 18). Columns 0, 1: "
        "[cos h, sin h, 0, 0, 0, 0] and [y, -x, 0, 0, 0, 1]; the rest Ad(T_W_B) J_s.");
  c.def("world_body_jacobian", world_jac(true), py::arg("base"), py::arg("q"),
        "Ad(T_W_E^-1) world_space_jacobian: (6, 18) or (N, 6, 18).");
  c.def(
      "world_frames",
      [](const Hrmd& h, const py::handle& base, const py::handle& q) {
        const Array b = as_real(base, "base");
        const Array a = as_real(q, "q");
        const py::ssize_t n = batch_size(a, {h.num_joints()}, "q");
        const py::ssize_t nb = batch_size(b, {3}, "base");
        if (nb != n) detail::raise("base: expected one base pose per configuration, got shape ", shape_str(b));
        Array out = make(n, {h.num_points(), 4, 4});
        for (py::ssize_t i = 0; i < (n < 0 ? 1 : n); ++i) {
          Eigen::Map<Hrmd::Poses> F(out.mutable_data() + i * 16 * h.num_points(), h.num_points(), 16);
          h.world_frames(Eigen::Map<const Eigen::Vector3d>(b.data() + 3 * i),
                         Eigen::Map<const Eigen::VectorXd>(a.data() + i * h.num_joints(), h.num_joints()), F);
        }
        return out;
      },
      py::arg("base"), py::arg("q"), "World frames T_W_B F_k: (9, 4, 4) or (N, 9, 4, 4).");
  m.def("kinematics_isa", &detail::kinematics_isa,
        "The SIMD kernel the double kinematics uses: 'avx512', 'avx2' or 'baseline'.");
}

}  // namespace hrmplan::python
