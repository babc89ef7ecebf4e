"""The ``hrmplan`` command line: plan, check, plot and animate scene and plan files.

Exit codes: 0 success (for ``check``: the plan is valid and contact-free; for ``plan``: the
target is reached), 1 the plan is not valid (``check``) or failed (``plan``, whose plan file is
still written with status failed and why), 2 bad input or usage (the message names the file and
key path; nothing is written).

Outputs (``plot -o``, ``animate -o``) are written to a temporary file in the output's directory
and renamed over it only when complete: a failed run leaves an existing output untouched, and
an output path that is one of the inputs is refused (exit 2).

Adding a subcommand is one function decorated with ``@subcommand``: it receives the argparse
sub-parsers object, adds its parser and sets ``run`` (a function of the parsed arguments
returning the exit code).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Callable

#: The registered subcommand builders, in the order they appear in --help.
_SUBCOMMANDS: list[Callable] = []

EXIT_OK = 0
EXIT_INVALID = 1
EXIT_BAD_INPUT = 2


#: Default whole-job time limits of `hrmplan plan` (seconds): safety stops, not tuning knobs.
DEFAULT_TIME_LIMIT = 10.0
DEFAULT_TIME_LIMIT_3D = 120.0


def subcommand(builder: Callable) -> Callable:
    """Registers a subcommand builder ``builder(subparsers) -> None``."""
    _SUBCOMMANDS.append(builder)
    return builder


def _scene_dimension(scene_path: str) -> int:
    """The scene file's ``dimension`` (2 when absent or unreadable: the reader then reports)."""
    try:
        with open(scene_path, encoding="utf-8") as f:
            value = json.load(f)
    except (OSError, ValueError):
        return 2
    d = value.get("dimension", 2) if isinstance(value, dict) else 2
    return 3 if d == 3 and not isinstance(d, bool) else 2


def _load(scene_path: str, plan_path: str | None = None, *, allow_3d: bool = False):
    """Reads and validates the scene (and plan against it); FormatError on bad input.

    A 3-D scene (``dimension: 3``), where ``allow_3d``, is read with its plan by the 3-D
    checker's own readers (``check3.read_scene3`` / ``read_plan3``): a ``check3.Scene3`` and
    ``check3.Plan3``. Otherwise a 3-D scene is refused (the planner is planar)."""
    from . import _core

    if _scene_dimension(scene_path) == 3:
        if not allow_3d:
            raise _core.FormatError(f"[hrmplan] {scene_path}: dimension: only planar (dimension 2) scenes can be "
                                    "planned (3-D scenes can be checked, plotted and animated)")
        from .check3 import read_plan3, read_scene3

        scene = read_scene3(scene_path)
        return scene, (read_plan3(plan_path, scene) if plan_path is not None else None)
    scene = _core.read_scene(scene_path)
    if getattr(scene, "dimension", 2) != 2:
        raise _core.FormatError(f"[hrmplan] {scene_path}: dimension: only planar (dimension 2) scenes are "
                                "supported by this command")
    plan = _core.read_plan(plan_path, scene) if plan_path is not None else None
    return scene, plan


def _check_output(output: str, *inputs: str | None) -> None:
    """Refuses an output path that is one of the inputs (the same file by path or, when both
    exist, by inode): a run must never write inside its input. FormatError (exit 2)."""
    from . import _core

    out_real = os.path.realpath(output)
    for path in inputs:
        if path is None:
            continue
        same = os.path.realpath(path) == out_real
        if not same and os.path.exists(output) and os.path.exists(path):
            same = os.path.samefile(path, output)
        if same:
            raise _core.FormatError(f"[hrmplan] {output}: the output is the input file {path}; "
                                    "choose another output path (inputs are never overwritten)")
    if os.path.isdir(output):
        raise _core.FormatError(f"[hrmplan] {output}: is a directory; expected an output file path")


@subcommand
def _check(sub) -> None:
    p = sub.add_parser(
        "check", help="check a plan against its scene (independent re-derivation of the motion)",
        description="Re-derives the follow-the-leader motion from the plan's path, samples it finely and "
                    "checks clearances to every obstacle and wall, self-overlap, node deflections, joint "
                    "limits, the tip error and the frames (3-D plans too: also every arm joint along the "
                    "motion and the base plane). Exit 0 when valid and contact-free, 1 when not, "
                    "2 for bad input.")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("plan", metavar="PLAN.json")
    p.add_argument("--samples-per-link", type=int, default=None, metavar="N",
                   help="tip positions per link length of travel (default 50; every node is sampled too)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of a summary")

    def run(args) -> int:
        from .check import DEFAULT_SAMPLES_PER_LINK, check_plan
        from .check3 import Scene3, check_plan3

        scene, plan = _load(args.scene, args.plan, allow_3d=True)
        n = DEFAULT_SAMPLES_PER_LINK if args.samples_per_link is None else args.samples_per_link
        check = check_plan3 if isinstance(scene, Scene3) else check_plan
        result = check(scene, plan, samples_per_link=n)
        if args.json:
            print(json.dumps(result.to_dict(), indent=2))
        else:
            print(f"hrmplan check {args.scene} {args.plan}")
            print(result.summary())
        return EXIT_OK if result.ok else EXIT_INVALID

    p.set_defaults(run=run)


@subcommand
def _plan(sub) -> None:
    p = sub.add_parser(
        "plan", help="plan a scene with the DSE local planner (or the expanded-obstacle baseline)",
        description="Plans the tip reference path and the follow-the-leader node chain of a scene, planar or "
                    "3-D (Algorithm 1 of the paper with dynamic safety envelopes; in 3-D with all 2 x links arm "
                    "joints, the base on its plane) and writes the plan file (hrmplan-plan/1) with frames and "
                    "arm joints (3-D: and cable lengths). Exit 0 when the target is reached, 1 when the "
                    "plan failed (the plan file is still written, with status failed and why), 2 for bad input "
                    "(nothing is written).")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("-o", "--output", required=True, metavar="PLAN.json", help="output plan file (written atomically)")
    p.add_argument("--method", choices=["dse", "expanded"], default="dse",
                   help="dse: envelopes, obstacles at true size (default); expanded: obstacles and walls grown by "
                        "the maximum expanded size (paper Fig. 11b)")
    p.add_argument("--seed", type=int, default=0, help="seed of the reference optimiser (default 0)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="time limit of the whole job in seconds, reading the scene included (default 10 for a "
                        "planar scene, 120 for a 3-D one: safety stops far above what the iteration limits take, "
                        "so that a loaded machine gives the same plans)")
    p.add_argument("--reference-time-limit", type=float, default=None, metavar="S",
                   help="an explicit budget of the reference planner in seconds (default: the rest of --time-limit)")
    p.add_argument("--max-iterations", type=int, default=20000, metavar="N", help="candidate evaluations (default 20000)")
    p.add_argument("--frame-step", type=float, default=0.0, metavar="D",
                   help="tip travel between frames (scene unit; default half a link)")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of text")

    def run(args) -> int:
        import math

        from . import _core

        if args.seed < 0:
            raise _core.InvalidArgument(f"[hrmplan] --seed: expected an integer >= 0, got {args.seed}")
        if args.time_limit is None:  # a safety stop: 3-D references take seconds where planar ones take ms
            args.time_limit = DEFAULT_TIME_LIMIT_3D if _scene_dimension(args.scene) == 3 else DEFAULT_TIME_LIMIT
        if not (math.isfinite(args.time_limit) and args.time_limit > 0):
            raise _core.InvalidArgument(f"[hrmplan] --time-limit: expected a finite number of seconds > 0, got "
                                        f"{args.time_limit}")
        if args.reference_time_limit is not None and not (math.isfinite(args.reference_time_limit)
                                                          and args.reference_time_limit > 0):
            raise _core.InvalidArgument(f"[hrmplan] --reference-time-limit: expected a finite number of seconds "
                                        f"> 0, got {args.reference_time_limit}")
        # plan_file reads the scene itself (bad input raises before anything is written), so that
        # --time-limit bounds the whole job, reading included, and the file is read once.
        plan = _core.plan_file(args.scene, args.output, method=args.method, seed=args.seed,
                               time_limit=args.time_limit, max_iterations=args.max_iterations,
                               reference_time_limit=(-1.0 if args.reference_time_limit is None
                                                     else args.reference_time_limit),
                               frame_step=args.frame_step)
        reached = bool(plan.status)
        st = plan.stats
        summary = {
            "scene": args.scene, "plan": args.output, "method": args.method, "status": str(plan.status),
            "message": plan.message, "nodes": int(plan.path.shape[0]) - (plan.robot.links + 1),
            "planning_time_ms": st.planning_time_ms, "min_clearance": st.min_clearance,
            "iterations": st.iterations,
        }
        if args.json:
            print(json.dumps(summary, indent=2))
        else:
            print(f"hrmplan plan {args.scene} -> {args.output} ({args.method})")
            print(f"{'REACHED' if reached else 'FAILED'}: {summary['nodes']} nodes, "
                  f"{st.planning_time_ms:.2f} ms, {st.iterations} candidate evaluations"
                  + (f", min clearance {st.min_clearance:.3f} {plan.units}" if st.min_clearance is not None else ""))
            if plan.message:
                print(f"  {plan.message}")
        return EXIT_OK if reached else EXIT_INVALID

    p.set_defaults(run=run)


@subcommand
def _batch(sub) -> None:
    p = sub.add_parser(
        "batch", help="plan and check many scenes on all cores (or a Ray cluster), with a summary table",
        description="Plans every scene (planar or 3-D), re-checks every reached plan with the independent referee "
                    "(as hrmplan check), writes DIR/<name>.plan.json per scene and DIR/summary.csv / summary.json "
                    "(status, time, clearance, check verdict). Resumes where it stopped: a scene already done with "
                    "the same options is not planned again. Exit 0 when every scene was planned and every reached "
                    "plan passed its check (failed plans are results), 1 when a check rejected a plan or a scene "
                    "could not be read, 2 for bad options.")
    p.add_argument("scenes", nargs="+", metavar="SCENE.json")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output directory (created)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes (default: every core)")
    p.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="run on a Ray cluster at ADDRESS ('local': start a local instance); needs hrmplan[ray]")
    p.add_argument("--method", choices=["dse", "expanded"], default="dse", help="planner method (default dse)")
    p.add_argument("--seed", type=int, default=0, help="seed of every scene's planning (default 0)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="safety stop per scene in seconds (default 10 planar, 120 for 3-D, as hrmplan plan)")
    p.add_argument("--max-iterations", type=int, default=20000, metavar="N", help="candidate evaluations (default 20000)")
    p.add_argument("--samples-per-link", type=int, default=None, metavar="N", help="the check's tip samples per link")
    p.add_argument("--no-check", action="store_true", help="plan only, do not re-check the plans")
    p.add_argument("--json", action="store_true", help="print the summary records as JSON instead of a table")

    def run(args) -> int:
        from .batch import BatchOptions, format_table, run_batch

        opts = BatchOptions(method=args.method, seed=args.seed, time_limit=args.time_limit,
                            max_iterations=args.max_iterations, check=not args.no_check,
                            samples_per_link=args.samples_per_link)

        def progress(row, done, total):
            if not args.json:
                print(f"[{done}/{total}] {row['scene']}: {row['status']}"
                      + (f", check {row['check']}" if row.get("check") else ""), file=sys.stderr)

        rows = run_batch(args.scenes, args.output, opts, jobs=args.jobs, ray_address=args.ray, progress=progress)
        if args.json:
            print(json.dumps(rows, indent=2))
        else:
            print(format_table(rows))
            print(f"summary: {os.path.join(args.output, 'summary.csv')}")
        bad = any(r["status"] == "error" or r["check"] == "INVALID" for r in rows)
        return EXIT_INVALID if bad else EXIT_OK

    p.set_defaults(run=run)


@subcommand
def _plot(sub) -> None:
    p = sub.add_parser("plot", help="plot a scene, optionally with a plan, to a PNG",
                       description="Draws the obstacles, walls, start backbone, target, reference and, with a "
                                   "plan, its path and the arm at several steps. A 3-D scene gets a perspective "
                                   "view beside a top view and a side view.")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("plan", metavar="PLAN.json", nargs="?")
    p.add_argument("-o", "--output", required=True, metavar="FIG.png", help="output PNG (written atomically)")
    p.add_argument("--steps", type=int, default=6, help="arm poses drawn along the plan (default 6)")
    p.add_argument("--dpi", type=int, default=120)

    def run(args) -> int:
        from .check3 import Scene3
        from .plot import save_plot

        _check_output(args.output, args.scene, args.plan)
        scene, plan = _load(args.scene, args.plan, allow_3d=True)
        if isinstance(scene, Scene3):
            from .plot3 import save_plot3

            save_plot3(args.output, scene, plan, steps=args.steps, dpi=args.dpi)
        else:
            save_plot(args.output, scene, plan, steps=args.steps, dpi=args.dpi)
        print(f"wrote {args.output}")
        return EXIT_OK

    p.set_defaults(run=run)


@subcommand
def _animate(sub) -> None:
    p = sub.add_parser("animate", help="animate a plan's motion to a GIF",
                       description="Replays the follow-the-leader motion of the plan's path over the scene and "
                                   "writes an animated GIF (pillow), with a progress bar on stderr.")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("plan", metavar="PLAN.json")
    p.add_argument("-o", "--output", required=True, metavar="ANIM.gif", help="output GIF (written atomically)")
    p.add_argument("--fps", type=int, default=20)
    p.add_argument("--step", type=float, default=None,
                   help="tip travel between frames (scene unit; default an eighth of a link)")
    p.add_argument("--dpi", type=int, default=80)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    def run(args) -> int:
        from .check3 import Scene3
        from .plot import save_animation
        from .plot3 import save_animation3

        _check_output(args.output, args.scene, args.plan)
        scene, plan = _load(args.scene, args.plan, allow_3d=True)
        animate = save_animation3 if isinstance(scene, Scene3) else save_animation
        n = animate(args.output, scene, plan, fps=args.fps, step=args.step, dpi=args.dpi, progress=not args.no_progress)
        print(f"wrote {args.output} ({n} frames)")
        return EXIT_OK

    p.set_defaults(run=run)


@subcommand
def _demo(sub) -> None:
    p = sub.add_parser("demo", help="run the bundled demo and write its results",
                       description="The quick start's main job: runs the bundled demo and writes its "
                                   "figures (and plans) to the output folder.")
    p.add_argument("--out", default="demo-output", metavar="DIR", help="output folder (default demo-output)")
    p.add_argument("--no-animation", action="store_true", help="skip the GIF (the slowest part)")
    p.add_argument("--seed", type=int, default=1, help="planner seed (default 1)")

    def run(args) -> int:
        from .demo import run_demo

        summary = run_demo(args.out, animate=not args.no_animation, seed=args.seed)
        ok = summary["dse"]["check_ok"] and summary["3d"]["dse"]["check_ok"]
        return EXIT_OK if ok else EXIT_INVALID

    p.set_defaults(run=run)


@subcommand
def _robot(sub) -> None:
    p = sub.add_parser("robot", help="the robot model: export it as URDF",
                       description="Robot model files. `hrmplan robot urdf` writes the arm as URDF (ROS, MoveIt, "
                                   "RViz, Pinocchio, Drake, PyBullet): revolute joints theta_1..theta_2n in Table II "
                                   "order (arm_joints), a link capsule per link, the tip frame; base_link is the "
                                   "arm base frame, driven from outside as ROS does for mobile bases; metres.")
    actions = p.add_subparsers(dest="robot_command", metavar="ACTION")
    u = actions.add_parser("urdf", help="write the robot as URDF",
                           description="Writes the URDF of the bundled robot or of --robot ROBOT.json "
                                       "(include/hrmplan/io/urdf.hpp). Exit 2 for bad input (nothing is written).")
    u.add_argument("--robot", metavar="ROBOT.json", default=None,
                   help="robot file (hrmplan-robot/1; default the bundled paper arm)")
    u.add_argument("-o", "--output", required=True, metavar="ROBOT.urdf", help="output URDF (written atomically)")
    u.add_argument("--name", default="hrm", help="the URDF robot name (default hrm)")
    u.add_argument("--scale", type=float, default=0.0,
                   help="metres per model length unit (default 0: from the model's units, mm -> 0.001)")

    def run_urdf(args) -> int:
        from . import _core

        _check_output(args.output, args.robot)
        arm = _core.Hrm.from_json(args.robot) if args.robot is not None else _core.Hrm.paper()
        arm.to_urdf(args.output, robot_name=args.name, scale=args.scale)
        print(f"wrote {args.output} ({arm.num_joints} revolute joints theta_1..theta_{arm.num_joints})")
        return EXIT_OK

    def run(args) -> int:
        if args.robot_command is None:
            print("hrmplan robot: error: expected an action (urdf)", file=sys.stderr)
            p.print_help(sys.stderr)
            return EXIT_BAD_INPUT
        return run_urdf(args)

    p.set_defaults(run=run)


@subcommand
def _view(sub) -> None:
    p = sub.add_parser("view", help="write an interactive 3-D view (one offline HTML file)",
                       description="Writes one self-contained HTML file (three.js inlined; opens offline, no "
                                   "server) showing the scene (planar: extruded obstacles and walls; 3-D: "
                                   "spheres, cylinders, boxes, meshes) and, with a plan or trajectory, the arm as "
                                   "capsules moving along it (play / pause, an s or t slider, orbit camera), the "
                                   "path and the planar safety envelopes. Exit 2 for bad input (nothing is "
                                   "written).")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("motion", metavar="PLAN.json|TRAJ.json", nargs="?",
                   help="a plan (hrmplan-plan/1) or a trajectory (hrmplan-trajectory/1)")
    p.add_argument("-o", "--output", required=True, metavar="VIEW.html", help="output HTML (written atomically)")
    p.add_argument("--robot", metavar="ROBOT.json", default=None,
                   help="robot model for a trajectory's arm_joints (default: the scene's robot on Table II axes)")

    def run(args) -> int:
        from . import _core
        from .viewer import write_view

        _check_output(args.output, args.scene, args.motion, args.robot)
        robot = _core.Hrm.from_json(args.robot) if args.robot is not None else None
        data = write_view(args.output, args.scene, args.motion, robot=robot)
        motion = data["motion"]
        what = f", {len(motion['values'])} {motion['kind']} samples" if motion else ""
        print(f"wrote {args.output}{what}")
        return EXIT_OK

    p.set_defaults(run=run)


@subcommand
def _retime(sub) -> None:
    p = sub.add_parser(
        "retime", help="time a plan: a time-optimal trajectory within the robot's limits",
        description="Reads a reached plan (hrmplan-plan/1, planar or 3-D) and writes its time-optimal trajectory "
                    "(hrmplan-trajectory/1 JSON, or CSV for a .csv output: one row per sample, a header naming "
                    "each column with its unit), sampled at the control period. Limits: the documented defaults "
                    "(TrajectoryLimits.defaults: base 800 mm/s, the paper's 0.8 m/s; base acceleration 400 mm/s^2; "
                    "base yaw rate 0.5 rad/s; tip 100 mm/s and 200 mm/s^2; joints 0.5 rad/s and 2 rad/s^2; cables "
                    "20 mm/s; control period 1 ms; assumptions, since the paper gives only the base speed), replaced "
                    "whole by --limits FILE, then by the single options. Exit 0 written, 2 bad input (a failed plan, a "
                    "plan without motion, bad limits; nothing is written).")
    p.add_argument("plan", metavar="PLAN.json")
    p.add_argument("-o", "--output", required=True, metavar="TRAJ.json|TRAJ.csv",
                   help="output trajectory (JSON, or CSV when it ends in .csv; written atomically)")
    p.add_argument("--limits", metavar="LIMITS.json",
                   help="limits file: the keys of a trajectory's limits block (top level or under \"limits\"); "
                        "limits it leaves out are not enforced")
    for key, unit in [("base-speed", "plan unit/s"), ("base-acceleration", "plan unit/s^2"), ("base-yaw-rate", "rad/s"),
                      ("tip-speed", "plan unit/s"), ("tip-acceleration", "plan unit/s^2"), ("joint-rate", "rad/s"),
                      ("joint-acceleration", "rad/s^2"), ("cable-rate", "plan unit/s")]:
        p.add_argument(f"--{key}", type=float, metavar="V", help=f"{key.replace('-', ' ')} limit ({unit})")
    p.add_argument("--control-period", type=float, metavar="S", help="sample step in seconds (default 0.001)")
    p.add_argument("--max-samples", type=int, default=None, metavar="N",
                   help="refuse (exit 2, nothing written) a trajectory of more samples than N (default 2000000: "
                        "33 min at 1 kHz); limits far below the defaults or in the wrong unit make such durations")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of text")

    def run(args) -> int:
        from . import _core

        _check_output(args.output, args.plan, args.limits)
        plan = _core.read_plan(args.plan)
        units = plan.units or "mm"
        limits = _core.read_limits(args.limits) if args.limits else _core.TrajectoryLimits.defaults(units)
        for key in ["base_speed", "base_acceleration", "base_yaw_rate", "tip_speed", "tip_acceleration",
                    "joint_rate", "joint_acceleration", "cable_rate", "control_period"]:
            value = getattr(args, key)
            if value is not None:
                setattr(limits, key, value)
        limits.validate(units)
        traj = _core.time_parameterize(plan, limits)
        max_samples = _core.Trajectory.default_max_samples if args.max_samples is None else args.max_samples
        if max_samples < 1:
            raise _core.InvalidArgument(f"[hrmplan] --max-samples: expected an integer >= 1, got {max_samples}")
        record = traj.samples(max_samples)
        if args.output.lower().endswith(".csv"):
            _core.write_trajectory_csv(args.output, record)
        else:
            _core.write_trajectory(args.output, record)
        # The quality of the timing as a controller plays it back: the peak use of each limit.
        usage = _core.trajectory_usage(record)
        peak, worst = usage.worst()
        summary = {"plan": args.plan, "trajectory": args.output, "duration_s": traj.duration,
                   "samples": len(record), "control_period_s": limits.control_period, "limits": repr(limits),
                   "limit_usage": usage.as_dict()}
        if args.json:
            print(json.dumps(summary, indent=2))
        else:
            print(f"hrmplan retime {args.plan} -> {args.output}")
            print(f"duration {traj.duration:.3f} s, {len(record)} samples every {limits.control_period * 1e3:g} ms")
            print(f"  {limits!r}")
            uses = ", ".join(f"{name.replace('_', ' ')} {e['ratio'] * 100:.2f} %" for name, e in usage.as_dict().items())
            print(f"  peak use of the limits: {uses}")
        if worst and peak.ratio > 1.0 + 1e-6:
            where = f" ({'joint' if 'joint' in worst else 'cable'} {peak.index})" if peak.index >= 0 else ""
            print(f"hrmplan retime: warning: {worst}{where} reaches {peak.ratio * 100:.4f} % of its limit at "
                  f"t = {peak.t:.4f} s", file=sys.stderr)
        return EXIT_OK

    p.set_defaults(run=run)


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="hrmplan", description=__doc__.split("\n\n")[0],
                                     epilog="Exit codes: 0 ok, 1 plan not valid (check) or failed (plan), 2 bad input.")
    parser.add_argument("--version", action="version", version=f"hrmplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for builder in _SUBCOMMANDS:
        builder(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit code (never raises for bad input)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help / --version (0) and usage errors (2)
        return int(e.code) if isinstance(e.code, int) else EXIT_BAD_INPUT
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return args.run(args)
    except ValueError as e:  # FormatError, InvalidArgument: bad input, named by file and key path
        print(f"hrmplan {args.command}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        print(f"hrmplan {args.command}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
