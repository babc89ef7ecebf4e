// Bindings of planning/trajectory.hpp and io/trajectory_io.hpp: time-optimal trajectories.
#include "bindings.hpp"

#include "hrmplan/io/trajectory_io.hpp"
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"
#include "hrmplan/planning/trajectory_usage.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hrmplan::python {

using namespace pybind11::literals;

namespace {

// A type passed as a value (to bind one function for several argument types).
template <class T>
struct TypeTag {
  using type = T;
};

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The samples of a record (or of sample() at many t) as a dict of numpy arrays.
py::dict samples_dict(const std::vector<TrajectorySample>& ss, bool scalar) {
  const Eigen::Index N = Eigen::Index(ss.size());
  const Eigen::Index nq = N ? ss[0].arm_joints.size() : 0;
  const Eigen::Index m = N ? ss[0].cable_lengths.size() : 0;
  Eigen::VectorXd t(N), s(N), sd(N), sdd(N);
  RowMatrix base(N, 3), vel(N, 2), q(N, nq), dq(N, nq), c(N, m), dc(N, m);
  for (Eigen::Index i = 0; i < N; ++i) {
    const TrajectorySample& x = ss[std::size_t(i)];
    t[i] = x.t;
    s[i] = x.s;
    sd[i] = x.s_dot;
    sdd[i] = x.s_ddot;
    base.row(i) = x.base.transpose();
    vel.row(i) = x.base_velocity.transpose();
    q.row(i) = x.arm_joints.transpose();
    dq.row(i) = x.arm_joint_rates.transpose();
    c.row(i) = x.cable_lengths.transpose();
    dc.row(i) = x.cable_rates.transpose();
  }
  py::dict d;
  if (scalar && N == 1) {
    d["t"] = t[0];
    d["s"] = s[0];
    d["s_dot"] = sd[0];
    d["s_ddot"] = sdd[0];
    d["base"] = Eigen::VectorXd(base.row(0).transpose());
    d["base_velocity"] = Eigen::VectorXd(vel.row(0).transpose());
    d["arm_joints"] = Eigen::VectorXd(q.row(0).transpose());
    d["arm_joint_rates"] = Eigen::VectorXd(dq.row(0).transpose());
    d["cable_lengths"] = Eigen::VectorXd(c.row(0).transpose());
    d["cable_rates"] = Eigen::VectorXd(dc.row(0).transpose());
    return d;
  }
  d["t"] = t;
  d["s"] = s;
  d["s_dot"] = sd;
  d["s_ddot"] = sdd;
  d["base"] = base;
  d["base_velocity"] = vel;
  d["arm_joints"] = q;
  d["arm_joint_rates"] = dq;
  d["cable_lengths"] = c;
  d["cable_rates"] = dc;
  return d;
}

// sample(t) of a Trajectory or a TrajectoryTable for a number or a 1-D array of times.
template <class Source>
py::dict sample_dict(const Source& src, const py::object& t) {
  const bool scalar = !py::isinstance<py::array>(t) && !py::isinstance<py::list>(t) && !py::isinstance<py::tuple>(t);
  // Times are numbers: a string (numpy would parse "1") or an object array is refused.
  const py::array raw = py::array::ensure(t);
  if (!raw || py::isinstance<py::str>(t) || py::isinstance<py::bytes>(t) ||
      std::string("biuf").find(raw.dtype().kind()) == std::string::npos)
    throw InvalidArgument("[hrmplan] sample: t must be a number or a 1-D array of numbers (s), got " +
                          std::string(py::str(py::type::of(t).attr("__name__"))));
  const auto ts = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(t);
  if (ts.ndim() > 1) throw InvalidArgument("[hrmplan] sample: t must be a number or a 1-D array, got ndim " + std::to_string(ts.ndim()));
  const auto n = std::size_t(ts.size());
  const double* p = ts.data();
  for (std::size_t i = 0; i < n; ++i)
    if (std::isnan(p[i]))
      throw InvalidArgument(scalar ? std::string("[hrmplan] sample: t is NaN")
                                   : "[hrmplan] sample: t[" + std::to_string(i) + "] is NaN");
  std::vector<TrajectorySample> out(n);
  {
    py::gil_scoped_release release;
    TrajectorySample work;
    for (std::size_t i = 0; i < n; ++i) {
      src.sample(p[i], work);
      out[i] = work;
    }
  }
  return samples_dict(out, scalar);
}

std::string limits_repr(const TrajectoryLimits& l) {
  std::ostringstream os;
  os << "TrajectoryLimits(";
  for (const TrajectoryLimitKey& k : kTrajectoryLimitKeys)
    if (const std::optional<double>& v = l.*k.field) os << k.key << "=" << *v << ", ";
  os << "control_period=" << l.control_period << ")";
  return os.str();
}

}  // namespace

void bind_trajectory(py::module_& m) {
  using Opt = std::optional<double>;
  py::class_<TrajectoryLimits>(m, "TrajectoryLimits",
                               "Limits of a trajectory (formats.md `limits`): each optional (None: not enforced), > 0 when "
                               "given; lengths in the plan's unit per second, angles rad.")
      .def(py::init([](Opt base_speed, Opt base_acceleration, Opt base_yaw_rate, Opt tip_speed, Opt tip_acceleration,
                       Opt joint_rate, Opt joint_acceleration, Opt cable_rate, double control_period) {
             TrajectoryLimits l;
             l.base_speed = base_speed;
             l.base_acceleration = base_acceleration;
             l.base_yaw_rate = base_yaw_rate;
             l.tip_speed = tip_speed;
             l.tip_acceleration = tip_acceleration;
             l.joint_rate = joint_rate;
             l.joint_acceleration = joint_acceleration;
             l.cable_rate = cable_rate;
             l.control_period = control_period;
             return l;
           }),
           "base_speed"_a = py::none(), "base_acceleration"_a = py::none(), "base_yaw_rate"_a = py::none(),
           "tip_speed"_a = py::none(), "tip_acceleration"_a = py::none(), "joint_rate"_a = py::none(),
           "joint_acceleration"_a = py::none(), "cable_rate"_a = py::none(), "control_period"_a = 0.001,
           "Limits; the ones not given are not enforced (TrajectoryLimits.defaults() has the documented defaults).")
      .def_static("defaults", &TrajectoryLimits::defaults, "units"_a = "mm",
                  "The documented defaults (the paper's 0.8 m/s base; assumed joint and cable limits), in `units`.")
      .def_readwrite("base_speed", &TrajectoryLimits::base_speed, "|u| (length/s) or None")
      .def_readwrite("base_acceleration", &TrajectoryLimits::base_acceleration, "|u_dot| (length/s^2) or None")
      .def_readwrite("base_yaw_rate", &TrajectoryLimits::base_yaw_rate, "|r| (rad/s) or None")
      .def_readwrite("tip_speed", &TrajectoryLimits::tip_speed, "|s_dot| (length/s) or None")
      .def_readwrite("tip_acceleration", &TrajectoryLimits::tip_acceleration, "|s_ddot| (length/s^2) or None")
      .def_readwrite("joint_rate", &TrajectoryLimits::joint_rate, "every |arm joint rate| (rad/s) or None")
      .def_readwrite("joint_acceleration", &TrajectoryLimits::joint_acceleration, "every |arm joint acceleration| (rad/s^2) or None")
      .def_readwrite("cable_rate", &TrajectoryLimits::cable_rate, "every |cable rate| (length/s) or None")
      .def_readwrite("control_period", &TrajectoryLimits::control_period, "sample step (s)")
      .def("problem", &TrajectoryLimits::problem, "units"_a = "mm", "'' when valid, else the first problem.")
      .def("validate", &TrajectoryLimits::validate, "units"_a = "mm", "Raises InvalidArgument when not valid.")
      .def("__repr__", &limits_repr);

  py::class_<TrajectoryRecord>(m, "TrajectoryRecord",
                               "A trajectory as its file holds it (hrmplan-trajectory/1): samples at the control period.")
      .def_readonly("units", &TrajectoryRecord::units, "length unit")
      .def_readonly("robot", &TrajectoryRecord::robot, "the plan's robot (PlanarRobot)")
      .def_readonly("limits", &TrajectoryRecord::limits, "the limits it was made under")
      .def_readonly("duration", &TrajectoryRecord::duration, "total time (s)")
      .def("arrays", [](const TrajectoryRecord& r) { return samples_dict(r.samples, false); },
           "The samples as numpy arrays: t, s, s_dot, s_ddot (N,), base (N, 3), base_velocity (N, 2), arm_joints and "
           "arm_joint_rates (N, 2 links), cable_lengths and cable_rates (N, cables).")
      .def("__len__", [](const TrajectoryRecord& r) { return r.samples.size(); })
      .def("__repr__", [](const TrajectoryRecord& r) {
        std::ostringstream os;
        os << "TrajectoryRecord(duration=" << r.duration << ", samples=" << r.samples.size() << ")";
        return os.str();
      });

  py::class_<Trajectory>(m, "Trajectory",
                         "A timed plan (planning/trajectory.hpp): immutable; sample(t) at any t, samples() at the control period.")
      .def_property_readonly("duration", &Trajectory::duration, "total time (s)")
      .def_property_readonly("limits", &Trajectory::limits, "the limits it was made under")
      .def_property_readonly("units", &Trajectory::units, "the plan's length unit")
      .def_property_readonly("robot", &Trajectory::robot, "the plan's robot")
      .def_property_readonly("dimension", &Trajectory::dimension, "2 for a planar plan's trajectory, 3 for a 3-D plan's")
      .def_property_readonly("passages", [](const Trajectory& t) { return t.passages(); },
                             "tip arc lengths s where a backbone point passes a node (the derivatives jump there)")
      .def_property_readonly("sample_times", [](const Trajectory& t) { return t.sample_times(); },
                             "0, T, 2T, ... and duration (s); raises past Trajectory.default_max_samples")
      .def_property_readonly("sample_count", &Trajectory::sample_count, "how many samples samples() gives, without making them")
      .def_readonly_static("default_max_samples", &Trajectory::default_max_samples,
                           "samples() refuses more samples than this by default (2e6: 33 min at 1 kHz)")
      .def("sample",
           [](const Trajectory& tr, const py::object& t) { return sample_dict(tr, t); },
           "t"_a,
           "The motion at time t (s; clamped to [0, duration]): a dict with t, s, s_dot, s_ddot, base [x, y, heading], "
           "base_velocity [u, r], arm_joints, arm_joint_rates, cable_lengths, cable_rates; for an array t every entry "
           "gets a leading N axis.")
      .def("samples", [](const Trajectory& t, std::size_t max_samples) { return t.record(max_samples); },
           "max_samples"_a = Trajectory::default_max_samples, py::call_guard<py::gil_scoped_release>(),
           "The samples at the control period (TrajectoryRecord; .arrays() gives numpy arrays). Raises InvalidArgument, "
           "naming the duration, when there would be more than max_samples.")
      .def("__repr__", [](const Trajectory& t) {
        std::ostringstream os;
        os << "Trajectory(duration=" << t.duration() << ", samples=" << t.sample_count() << ")";
        return os.str();
      });

  py::class_<TrajectoryTable>(m, "TrajectoryTable",
                              "A Trajectory tabulated for playback (planning/trajectory_table.hpp): quintic Hermite pieces "
                              "of the exact motion, each checked at its midpoint; sample(t) about 10x faster than "
                              "Trajectory.sample, within `tolerance` (rad, x L for lengths).")
      .def(py::init<const Trajectory&, double>(), "trajectory"_a, "tolerance"_a = 1e-9,
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("duration", &TrajectoryTable::duration, "total time (s)")
      .def_property_readonly("segments", &TrajectoryTable::segments, "number of polynomial pieces")
      .def_property_readonly("max_angle_error", &TrajectoryTable::max_angle_error,
                             "largest midpoint deviation of an angle from Trajectory.sample (rad)")
      .def_property_readonly("max_length_error", &TrajectoryTable::max_length_error,
                             "largest midpoint deviation of a length (plan unit)")
      .def_property_readonly("capped_segments", &TrajectoryTable::capped_segments,
                             "segments kept at the depth cap (12 halvings) still beyond the tolerance")
      .def_property_readonly("within_tolerance", &TrajectoryTable::within_tolerance,
                             "True when no segment hit the depth cap beyond the tolerance")
      .def_property_readonly("tolerance", &TrajectoryTable::tolerance,
                             "the tolerance it was built with (rad, x L for lengths)")
      .def("sample",
           [](const TrajectoryTable& tab, const py::object& t) { return sample_dict(tab, t); },
           "t"_a, "As Trajectory.sample, from the tables.")
      .def("__repr__", [](const TrajectoryTable& t) {
        std::ostringstream os;
        os << "TrajectoryTable(duration=" << t.duration() << ", segments=" << t.segments()
           << (t.within_tolerance() ? "" : ", NOT within tolerance: capped_segments=" + std::to_string(t.capped_segments())) << ")";
        return os.str();
      });

  // One binding per plan type (Plan, Plan3): the same arguments and defaults.
  auto bind_time_parameterize = [&m](auto plan_tag, const char* doc) {
    using AnyPlan = typename decltype(plan_tag)::type;
    m.def("time_parameterize",
          [m](const AnyPlan& plan, const py::object& limits_in, double grid_step, int max_refinements, double margin) {
            std::optional<TrajectoryLimits> limits;
            if (py::isinstance<py::dict>(limits_in)) {
              // Keys by name, so that a misspelt one is named (not a signature dump).
              for (const auto& kv : limits_in.cast<py::dict>()) {
                const std::string k = py::str(kv.first);
                const bool known = k == "control_period" ||
                                   std::any_of(std::begin(kTrajectoryLimitKeys), std::end(kTrajectoryLimitKeys),
                                               [&k](const TrajectoryLimitKey& e) { return k == e.key; });
                if (!known)
                  throw InvalidArgument("[hrmplan] limits: unknown limit \"" + k +
                                        "\" (the keys: base_speed, base_acceleration, base_yaw_rate, tip_speed, "
                                        "tip_acceleration, joint_rate, joint_acceleration, cable_rate, control_period)");
              }
              limits = m.attr("TrajectoryLimits")(**limits_in.cast<py::dict>()).cast<TrajectoryLimits>();
            } else if (py::isinstance<TrajectoryLimits>(limits_in)) {
              limits = limits_in.cast<TrajectoryLimits>();
            } else if (!limits_in.is_none()) {
              throw InvalidArgument("[hrmplan] limits: expected a TrajectoryLimits, a dict of its keys or None, got " +
                                    std::string(py::str(py::type::of(limits_in).attr("__name__"))));
            }
            TrajectoryOptions o;
            o.grid_step = grid_step;
            o.max_refinements = max_refinements;
            o.margin = margin;
            py::gil_scoped_release release;
            return time_parameterize(plan, limits ? *limits : TrajectoryLimits::defaults(plan.units.value_or("mm")), o);
          },
          "plan"_a, "limits"_a = py::none(), "grid_step"_a = 0.0, "max_refinements"_a = 12, "margin"_a = 1e-4, doc);
  };
  bind_time_parameterize(TypeTag<Plan>{},
                         "Times a reached planar plan's motion, time-optimally under `limits` (a TrajectoryLimits, a dict of its "
                         "keyword arguments, or None: TrajectoryLimits.defaults(plan units)). Returns a Trajectory. Raises "
                         "InvalidArgument for a failed plan, a plan without motion or bad limits.");
  bind_time_parameterize(TypeTag<Plan3>{},
                         "Times a reached 3-D plan's motion (all 2 links arm joints limited; the base turns in place about +z "
                         "where it passes a node while every joint keeps the backbone still). Raises InvalidArgument as for a "
                         "planar plan, and for a path that lifts the base off its plane.");

  m.def("read_trajectory", [](const std::filesystem::path& p) { return read_trajectory(p.string()); }, "path"_a,
        py::call_guard<py::gil_scoped_release>(), "Reads a trajectory file (hrmplan-trajectory/1); FormatError names the key path.");
  m.def("parse_trajectory", &parse_trajectory, "text"_a, "source_name"_a = "<trajectory>",
        py::call_guard<py::gil_scoped_release>(), "Parses trajectory JSON text.");
  m.def("format_trajectory", &format_trajectory, "record"_a, "The JSON text of a trajectory record.");
  m.def("write_trajectory",
        [](const std::filesystem::path& p, const TrajectoryRecord& r) { write_trajectory(p.string(), r); }, "path"_a,
        "record"_a, py::call_guard<py::gil_scoped_release>(), "Writes a trajectory file atomically (validated first).");
  m.def("format_trajectory_csv", &format_trajectory_csv, "record"_a,
        "CSV text: one row per sample, a header naming each column with its unit.");
  m.def("write_trajectory_csv",
        [](const std::filesystem::path& p, const TrajectoryRecord& r) { write_trajectory_csv(p.string(), r); }, "path"_a,
        "record"_a, py::call_guard<py::gil_scoped_release>(), "Writes the CSV form atomically.");
  py::class_<LimitPeak>(m, "LimitPeak", "The peak use of one limit (planning/trajectory_usage.hpp).")
      .def_readonly("ratio", &LimitPeak::ratio, "peak |value| / limit (1 = at the limit)")
      .def_readonly("t", &LimitPeak::t, "time of the sample where it occurs (s)")
      .def_readonly("index", &LimitPeak::index, "the joint or cable (-1 for the base and the tip)")
      .def("__repr__", [](const LimitPeak& p) {
        std::ostringstream os;
        os << "LimitPeak(ratio=" << p.ratio << ", t=" << p.t << ", index=" << p.index << ")";
        return os.str();
      });
  py::class_<TrajectoryUsage>(m, "TrajectoryUsage",
                              "The peak use of every limit a trajectory record sets (None: not set): rates over the "
                              "samples, accelerations as changes between consecutive samples over limit x control_period.")
      .def_readonly("base_speed", &TrajectoryUsage::base_speed)
      .def_readonly("base_acceleration", &TrajectoryUsage::base_acceleration)
      .def_readonly("base_yaw_rate", &TrajectoryUsage::base_yaw_rate)
      .def_readonly("tip_speed", &TrajectoryUsage::tip_speed)
      .def_readonly("tip_acceleration", &TrajectoryUsage::tip_acceleration)
      .def_readonly("joint_rate", &TrajectoryUsage::joint_rate)
      .def_readonly("joint_acceleration", &TrajectoryUsage::joint_acceleration)
      .def_readonly("cable_rate", &TrajectoryUsage::cable_rate)
      .def("worst", &TrajectoryUsage::worst,
           "(LimitPeak, name): the largest ratio of the set limits and its key (e.g. 'joint_rate'); name '' when none is set.")
      .def("as_dict", [](const TrajectoryUsage& u) {
        py::dict d;
        for (const auto& [name, peak] : u.named())
          if (*peak) {
            py::dict e;
            e["ratio"] = (*peak)->ratio;
            e["t"] = (*peak)->t;
            e["index"] = (*peak)->index;
            d[name] = e;
          }
        return d;
      }, "The set limits' peaks as {name: {'ratio', 't', 'index'}} (JSON-ready).");
  m.def("trajectory_usage", &trajectory_usage, "record"_a, py::call_guard<py::gil_scoped_release>(),
        "How close a record comes to each of its limits (TrajectoryUsage; planning/trajectory_usage.hpp).");
  m.def("read_limits", [](const std::filesystem::path& p) { return read_limits(p.string()); }, "path"_a,
        "Reads a limits JSON file (the keys of a trajectory's `limits`, top level or under \"limits\").");
  m.def("parse_limits", &parse_limits, "text"_a, "source_name"_a = "<limits>", "Parses limits JSON text.");
}

}  // namespace hrmplan::python
