// The DSE planner: hrmplan.plan(), hrmplan.plan_file(), hrmplan.plan_dse() and their value types.
#include "arrays.hpp"
#include "bindings.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/dse_planner3.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <type_traits>

namespace hrmplan::python {

namespace {

using namespace pybind11::literals;

/// A Scene or Scene3 from a Scene / Scene3 object or a scene file path (the file's `dimension`
/// decides). Reading is pure C++ (without the GIL).
AnyScene scene_of(const py::object& obj) {
  if (py::isinstance<Scene>(obj)) return obj.cast<Scene>();
  if (py::isinstance<Scene3>(obj)) return obj.cast<Scene3>();
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(obj));
    py::gil_scoped_release release;  // file reading and parsing are pure C++
    return read_any_scene(path);
  }
  detail::raise<InvalidArgument>("scene: expected an hrmplan.Scene, an hrmplan.Scene3 or a scene file path, got ",
                                 std::string(py::str(py::type::of(obj).attr("__name__"))));
}

/// The default whole-call time limits (s), as `hrmplan plan`'s (cli.py DEFAULT_TIME_LIMIT[_3D]):
/// safety stops far above what planning takes (planar: tens of ms; 3-D: up to a few seconds).
constexpr double kDefaultTimeLimit = 10.0, kDefaultTimeLimit3 = 120.0;
double time_limit_for(const std::optional<double>& given, bool space) {
  return given ? *given : (space ? kDefaultTimeLimit3 : kDefaultTimeLimit);
}

PlannerOptions make_options(const std::string& method, std::uint64_t seed, double time_limit, long long max_iterations,
                            int max_backtracks, int max_nodes, double delta_theta, int tries, double clearance_margin,
                            double joint_margin, double sweep_tolerance, bool look_ahead, int look_ahead_tries,
                            bool verify, double reference_time_limit, double desired_clearance,
                            double max_speed_gain, int rank_candidates, int optimize_moves, int optimize_run) {
  PlannerOptions o;
  o.method = planner_method_from_string(method);
  o.seed = seed;
  o.time_limit = time_limit;
  o.max_iterations = max_iterations;
  o.max_backtracks = max_backtracks;
  o.max_nodes = max_nodes;
  o.delta_theta = delta_theta;
  o.tries = tries;
  o.clearance_margin = clearance_margin;
  o.joint_margin = joint_margin;
  o.sweep_tolerance = sweep_tolerance;
  o.look_ahead = look_ahead;
  o.look_ahead_tries = look_ahead_tries;
  o.verify = verify;
  o.desired_clearance = desired_clearance;
  o.max_speed_gain = max_speed_gain;
  o.rank_candidates = rank_candidates;
  o.optimize_moves = optimize_moves;
  o.optimize_run = optimize_run;
  if (reference_time_limit == 0 || !std::isfinite(reference_time_limit))
    detail::raise<InvalidArgument>("reference_time_limit: expected a finite number of seconds > 0 (< 0: automatic), "
                                   "got ", reference_time_limit);
  o.reference.time_limit = reference_time_limit;  // < 0: the rest of time_limit; capped by it in plan_dse
  validate_planner_options(o);
  return o;
}

/// plan_dse() of either dimension, without the GIL: a PlannerResult or a PlannerResult3.
py::object run_planner(const AnyScene& scene, const PlannerOptions& o, std::chrono::steady_clock::time_point started) {
  return std::visit(
      [&](const auto& sc) -> py::object {
        auto r = [&] {
          py::gil_scoped_release release;  // planning is pure C++: let other Python threads run
          return plan_dse(sc, o, started);
        }();
        return py::cast(std::move(r));
      },
      scene);
}

/// The plan file value of a scene of either dimension (planar: arm_joints optional; 3-D: always
/// arm_joints, cable_lengths with `arm_joints` too), without the GIL.
py::object run_plan(const AnyScene& scene, const PlannerOptions& o, std::chrono::steady_clock::time_point started,
                    double frame_step, bool frames, bool arm_joints, const std::string* out_path = nullptr) {
  return std::visit(
      [&](const auto& sc) -> py::object {
        using S = std::decay_t<decltype(sc)>;
        auto p = [&] {
          py::gil_scoped_release release;  // planning, frames and writing are pure C++
          if constexpr (std::is_same_v<S, Scene>) {
            Plan plan = to_plan(plan_dse(sc, o, started), PlanOutputOptions{frame_step, frames, arm_joints});
            if (out_path) write_plan(*out_path, plan);  // atomic: a temporary file, then a rename
            return plan;
          } else {
            PlanOutputOptions3 out;
            out.frame_step = frame_step;
            out.frames = frames;
            out.cable_lengths = arm_joints;
            Plan3 plan = to_plan(plan_dse(sc, o, started), out);
            if (out_path) write_plan(*out_path, plan);
            return plan;
          }
        }();
        return py::cast(std::move(p));
      },
      scene);
}

const char* kOptionsDoc =
    "Options (keyword only): method 'dse' (dynamic safety envelopes, obstacles at true size) or 'expanded' "
    "(obstacles and walls grown by the maximum expanded size, centreline checks: the paper's Fig. 11b "
    "baseline); seed (reference optimiser); time_limit (s, whole call; None: 10 s for a planar scene, 120 s for a 3-D one, as hrmplan plan); max_iterations (candidate node "
    "evaluations); max_backtracks; max_nodes (< 0: automatic); delta_theta (rad, rotation step of the next "
    "node about the tip node); tries (T, rotations each way); clearance_margin (scene unit, < 0: 0.01 "
    "link_length); joint_margin (rad, preferred room to the joint limit, the objective's; the hard floor is 1e-4); "
    "desired_clearance (scene unit, < 0: 0.15 link_length: larger clearance preferred up to it); max_speed_gain "
    "(speed gains above it penalised); rank_candidates (extra candidates ranked per node, 0: first fit, < 0: "
    "16 planar, 8 in 3-D); optimize_moves (post-optimisation moves, 0: none, < 0: 5000 planar, 200 in 3-D); "
    "optimize_run (most nodes a run move of the post-optimisation moves together, 0: node pairs only, < 0: 3 "
    "planar, 0 in 3-D); sweep_tolerance (scene unit, < 0: 0.001 link_length); look_ahead; "
    "look_ahead_tries; verify (re-verify the whole motion before returning reached); reference_time_limit (s, "
    "an explicit budget of the reference planner, capped by what is left of time_limit; < 0, the default: "
    "automatic, the rest of time_limit).";

}  // namespace

/// The result class of either dimension (PlannerResult, PlannerResult3): the same fields; `D`
/// is the path's column count.
template <class R>
py::class_<R> bind_planner_result(py::module_& m, const char* name, const char* doc, int D) {
  const std::string shape = D == 2 ? "2)" : "3)";
  py::class_<R> cls(m, name, doc);
  cls
      .def_property_readonly("status", [](const R& r) { return r.status; }, "PlanStatus")
      .def_readonly("message", &R::message, "why and where it failed ('' when reached)")
      .def_property_readonly("method", [](const R& r) { return std::string(to_string(r.method)); },
                             "'dse' or 'expanded'")
      .def_readonly("robot", &R::robot, "the scene's robot (PlanarRobot)")
      .def_readonly("units", &R::units, "the scene's length unit")
      .def_readonly("path", &R::path,
                    ("node chain, shape (K, " + shape + ": start backbone (links+1 points, base first) then G_1..G_k").c_str())
      .def_readonly("reference", &R::reference, ("the tip reference path tracked, shape (M, " + shape).c_str())
      .def_readonly("planning_time_ms", &R::planning_time_ms, "whole call (ms)")
      .def_readonly("reference_time_ms", &R::reference_time_ms, "reference planner (ms)")
      .def_readonly("local_time_ms", &R::local_time_ms, "prediction + update, Algorithm 1 (ms)")
      .def_readonly("verify_time_ms", &R::verify_time_ms, "final verification (ms)")
      .def_readonly("min_clearance", &R::min_clearance,
                    "smallest clearance of the whole motion (conservative; NaN when not verified)")
      .def_readonly("min_self_clearance", &R::min_self_clearance,
                    "smallest distance between non-neighbour link capsules (sampled)")
      .def_readonly("max_joint_angle", &R::max_joint_angle,
                    D == 2 ? "largest |joint angle| over the motion (rad)"
                           : "largest |arm joint angle| (any of the 2 links angles) over the motion (rad)")
      .def_readonly("expanded_size", &R::expanded_size, "(L/2) tan(alpha_max/2) + d_w")
      .def_readonly("iterations", &R::iterations, "candidate node evaluations")
      .def_readonly("backtracks", &R::backtracks, "nodes removed again")
      .def_readonly("rotations", &R::rotations, "accepted nodes rotated away from the prediction")
      .def_readonly("second_choices", &R::second_choices, "accepted nodes whose look-ahead failed")
      .def_readonly("tip_error", &R::tip_error, "distance from the last node to the target")
      .def_readonly("joint_limit_margin", &R::joint_limit_margin,
                    "joint_limit - max_joint_angle (rad; NaN when not verified)")
      .def_readonly("max_speed_gain", &R::max_speed_gain,
                    "largest ratio of a backbone point's speed to the tip's along the motion")
      .def_readonly("max_speed_gain_s", &R::max_speed_gain_s, "tip arc s where the largest speed gain occurs")
      .def_readonly("max_speed_gain_point", &R::max_speed_gain_point,
                    "backbone point (0 = base) that moves fastest there")
      .def_readonly("objective", &R::objective, "the objective's penalty J of the returned chain")
      .def_readonly("objective_first", &R::objective_first,
                    "J of the first chain reached (before post-optimisation)")
      .def_readonly("optimized_moves", &R::optimized_moves, "post-optimisation moves kept")
      .def_readonly("reference_tip_margin", &R::reference_tip_margin,
                    "tip margin of the reference tip disc used (r_tip - half_width)")
      .def("__bool__", [](const R& r) { return bool(r); })
      .def("__repr__", [name](const R& r) {
        std::ostringstream os;
        os << name << "(status=" << r.status.str() << ", method=" << to_string(r.method) << ", nodes="
           << r.path.rows() << ", iterations=" << r.iterations << ", planning_time_ms=" << r.planning_time_ms << ")";
        return os.str();
      });
  return cls;
}

void bind_planner(py::module_& m) {
  bind_planner_result<PlannerResult>(m, "PlannerResult",
                                     "Outcome of plan_dse() on a planar scene: node chain, status, message and "
                                     "diagnostics. to_plan() makes the Plan file value.", 2)
      .def("to_plan",
           [](const PlannerResult& r, double frame_step, bool frames, bool arm_joints) {
             return to_plan(r, PlanOutputOptions{frame_step, frames, arm_joints});
           },
           "frame_step"_a = 0.0, "frames"_a = true, "arm_joints"_a = true,
           "The Plan: frames every frame_step of tip travel (<= 0: half a link) with arm_joints (2 per link).");
  bind_planner_result<PlannerResult3>(m, "PlannerResult3",
                                      "Outcome of plan_dse() on a 3-D scene: node chain (K, 3), status, message and "
                                      "diagnostics (the arm's 2 links joints). to_plan() makes the Plan3 file value.", 3)
      .def("to_plan",
           [](const PlannerResult3& r, double frame_step, bool frames, bool cable_lengths) {
             PlanOutputOptions3 o;
             o.frame_step = frame_step;
             o.frames = frames;
             o.cable_lengths = cable_lengths;
             py::gil_scoped_release release;
             return to_plan(r, o);
           },
           "frame_step"_a = 0.0, "frames"_a = true, "cable_lengths"_a = true,
           "The Plan3: frames every frame_step of tip travel (<= 0: half a link) with arm_joints (2 per link) and, "
           "with cable_lengths, the robot model's cable lengths.");

  // Algorithm 1 alone on a given reference, in the plane and in space (the overload is chosen by
  // the scene's type).
  auto local = [&m](auto tag) {
    using SceneT = decltype(tag);
    constexpr int D = std::is_same_v<SceneT, Scene3> ? 3 : 2;
    m.def(
        "plan_local",
        [](const SceneT& scene, const py::object& reference, const std::string& method, std::uint64_t seed,
           const std::optional<double>& time_limit, long long max_iterations, int max_backtracks, int max_nodes, double delta_theta, int tries,
           double clearance_margin, double joint_margin, double sweep_tolerance, bool look_ahead, int look_ahead_tries,
           bool verify, double desired_clearance, double max_speed_gain, int rank_candidates, int optimize_moves, int optimize_run) {
          const auto ref = to_points<D>(reference, "reference");
          const PlannerOptions o = make_options(method, seed, time_limit_for(time_limit, D == 3), max_iterations, max_backtracks, max_nodes,
                                                delta_theta, tries, clearance_margin, joint_margin, sweep_tolerance,
                                                look_ahead, look_ahead_tries, verify, -1.0, desired_clearance,
                                                max_speed_gain, rank_candidates, optimize_moves, optimize_run);
          py::gil_scoped_release release;
          return plan_local(scene, ref, o);
        },
        "scene"_a, "reference"_a, py::kw_only(), "method"_a = "dse", "seed"_a = 0, "time_limit"_a = py::none(),
        "max_iterations"_a = 20000, "max_backtracks"_a = 400, "max_nodes"_a = -1, "delta_theta"_a = 0.0261799387799,
        "tries"_a = 60, "clearance_margin"_a = -1.0, "joint_margin"_a = 0.0872664625997, "sweep_tolerance"_a = -1.0,
        "look_ahead"_a = true, "look_ahead_tries"_a = 6, "verify"_a = true, "desired_clearance"_a = -1.0,
        "max_speed_gain"_a = 20.0, "rank_candidates"_a = -1, "optimize_moves"_a = -1, "optimize_run"_a = -1,
        (std::string(D == 2 ? "Algorithm 1 alone (prediction + update + verification) on a planar scene and a given tip "
                              "reference, shape (M, 2): what bench_planner times as local planning. "
                            : "Algorithm 1 alone in space on a 3-D scene and a given tip reference, shape (M, 3) "
                              "(planning/dse_planner3.hpp: candidates turned in a cone, the base-plane rule, all 2 "
                              "links arm joints). ") +
         "Returns the PlannerResult(3); never raises for a plan that cannot be found. The GIL is released. " +
         kOptionsDoc)
            .c_str());
  };
  local(Scene{});
  local(Scene3{});

  m.def("max_expanded_size", &max_expanded_size, "robot"_a,
        "The maximum expanded size (L/2) tan(alpha_max/2) + d_w, alpha_max = min(joint_limit, pi/2): 89.25 for the "
        "paper's robot (scene unit).");

  m.def(
      "plan_dse",
      [](const py::object& scene, const std::string& method, std::uint64_t seed, const std::optional<double>& time_limit,
         long long max_iterations, int max_backtracks, int max_nodes, double delta_theta, int tries,
         double clearance_margin, double joint_margin, double sweep_tolerance, bool look_ahead, int look_ahead_tries,
         bool verify, double reference_time_limit, double desired_clearance, double max_speed_gain, int rank_candidates,
         int optimize_moves, int optimize_run) {
        const auto started = std::chrono::steady_clock::now();  // time_limit bounds reading a scene file too
        const AnyScene s = scene_of(scene);
        const PlannerOptions o = make_options(method, seed, time_limit_for(time_limit, std::holds_alternative<Scene3>(s)), max_iterations, max_backtracks, max_nodes,
                                              delta_theta, tries, clearance_margin, joint_margin, sweep_tolerance,
                                              look_ahead, look_ahead_tries, verify, reference_time_limit, desired_clearance,
                                              max_speed_gain, rank_candidates, optimize_moves, optimize_run);
        return run_planner(s, o, started);
      },
      "scene"_a, py::kw_only(), "method"_a = "dse", "seed"_a = 0, "time_limit"_a = py::none(), "max_iterations"_a = 20000,
      "max_backtracks"_a = 400, "max_nodes"_a = -1, "delta_theta"_a = 0.0261799387799, "tries"_a = 60,
      "clearance_margin"_a = -1.0, "joint_margin"_a = 0.0872664625997, "sweep_tolerance"_a = -1.0, "look_ahead"_a = true,
      "look_ahead_tries"_a = 6, "verify"_a = true, "reference_time_limit"_a = -1.0, "desired_clearance"_a = -1.0,
      "max_speed_gain"_a = 20.0, "rank_candidates"_a = -1, "optimize_moves"_a = -1, "optimize_run"_a = -1,
      (std::string("Plans a scene (a Scene, a Scene3 or a scene file path) and returns the PlannerResult, or "
                   "the PlannerResult3 of a 3-D scene (node chain and diagnostics). Never raises for a plan that cannot be found (status failed, "
                   "message says why and where); raises InvalidArgument / FormatError for bad input. The GIL is "
                   "released while planning. ") + kOptionsDoc).c_str());

  m.def(
      "plan",
      [](const py::object& scene, const std::string& method, std::uint64_t seed, const std::optional<double>& time_limit,
         long long max_iterations, int max_backtracks, int max_nodes, double delta_theta, int tries,
         double clearance_margin, double joint_margin, double sweep_tolerance, bool look_ahead, int look_ahead_tries,
         bool verify, double reference_time_limit, double desired_clearance, double max_speed_gain, int rank_candidates,
         int optimize_moves, int optimize_run, double frame_step, bool frames, bool arm_joints) {
        const auto started = std::chrono::steady_clock::now();  // time_limit bounds reading a scene file too
        const AnyScene s = scene_of(scene);
        const PlannerOptions o = make_options(method, seed, time_limit_for(time_limit, std::holds_alternative<Scene3>(s)), max_iterations, max_backtracks, max_nodes,
                                              delta_theta, tries, clearance_margin, joint_margin, sweep_tolerance,
                                              look_ahead, look_ahead_tries, verify, reference_time_limit, desired_clearance,
                                              max_speed_gain, rank_candidates, optimize_moves, optimize_run);
        return run_plan(s, o, started, frame_step, frames, arm_joints);
      },
      "scene"_a, py::kw_only(), "method"_a = "dse", "seed"_a = 0, "time_limit"_a = py::none(), "max_iterations"_a = 20000,
      "max_backtracks"_a = 400, "max_nodes"_a = -1, "delta_theta"_a = 0.0261799387799, "tries"_a = 60,
      "clearance_margin"_a = -1.0, "joint_margin"_a = 0.0872664625997, "sweep_tolerance"_a = -1.0, "look_ahead"_a = true,
      "look_ahead_tries"_a = 6, "verify"_a = true, "reference_time_limit"_a = -1.0, "desired_clearance"_a = -1.0,
      "max_speed_gain"_a = 20.0, "rank_candidates"_a = -1, "optimize_moves"_a = -1, "optimize_run"_a = -1, "frame_step"_a = 0.0,
      "frames"_a = true, "arm_joints"_a = true,
      (std::string("Plans a scene (a Scene, a Scene3 or a scene file path) and returns the Plan (hrmplan-plan/1), "
                   "or the Plan3 of a 3-D scene: status, message, path, frames every frame_step of tip travel (<= 0: "
                   "half a link) with per-frame arm_joints (2 per link; planar scenes: the planar angles on the "
                   "arm's pitch joints; 3-D: also the cable lengths, both turned off by arm_joints=False) and stats. "
                   "Never raises for a plan that cannot be found; the GIL is released while planning. ") +
       kOptionsDoc)
          .c_str());

  m.def(
      "plan_file",
      [](const std::filesystem::path& scene_path, const std::filesystem::path& out_path, const std::string& method,
         std::uint64_t seed, const std::optional<double>& time_limit, long long max_iterations, int max_backtracks, int max_nodes,
         double delta_theta, int tries, double clearance_margin, double joint_margin, double sweep_tolerance,
         bool look_ahead, int look_ahead_tries, bool verify, double reference_time_limit, double desired_clearance,
         double max_speed_gain, int rank_candidates, int optimize_moves, int optimize_run, double frame_step, bool frames,
         bool arm_joints) {
        // Options are checked before anything is read; the dimension only picks the default time limit.
        PlannerOptions o = make_options(method, seed, time_limit_for(time_limit, false), max_iterations, max_backtracks,
                                        max_nodes, delta_theta, tries, clearance_margin, joint_margin, sweep_tolerance,
                                        look_ahead, look_ahead_tries, verify, reference_time_limit, desired_clearance,
                                        max_speed_gain, rank_candidates, optimize_moves, optimize_run);
        const auto started = std::chrono::steady_clock::now();  // time_limit bounds the reading too
        const AnyScene s = [&] {
          py::gil_scoped_release release;  // reading is pure C++
          return read_any_scene(scene_path.string());
        }();
        o.time_limit = time_limit_for(time_limit, std::holds_alternative<Scene3>(s));
        const std::string out = out_path.string();
        return run_plan(s, o, started, frame_step, frames, arm_joints, &out);
      },
      "scene_path"_a, "out_path"_a, py::kw_only(), "method"_a = "dse", "seed"_a = 0, "time_limit"_a = py::none(),
      "max_iterations"_a = 20000, "max_backtracks"_a = 400, "max_nodes"_a = -1, "delta_theta"_a = 0.0261799387799,
      "tries"_a = 60, "clearance_margin"_a = -1.0, "joint_margin"_a = 0.0872664625997, "sweep_tolerance"_a = -1.0,
      "look_ahead"_a = true, "look_ahead_tries"_a = 6, "verify"_a = true, "reference_time_limit"_a = -1.0, "desired_clearance"_a = -1.0,
      "max_speed_gain"_a = 20.0, "rank_candidates"_a = -1, "optimize_moves"_a = -1, "optimize_run"_a = -1,
      "frame_step"_a = 0.0, "frames"_a = true,
      "arm_joints"_a = true,
      "Reads a scene file (planar or 3-D), plans it (see plan()) and writes the plan file atomically (also when the plan failed: "
      "status failed and why). Returns the Plan. Bad input (unreadable file, schema error, bad option) raises "
      "FormatError / InvalidArgument before anything is written.");
}

}  // namespace hrmplan::python
