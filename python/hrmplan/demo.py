"""``hrmplan demo``: the main job of the quick start.

Plans the bundled aircraft-engine cavity (the paper's Sec. 5.1) with both methods — the dynamic
safety envelopes (DSE) and the expanded-obstacle baseline — checks the plans independently, and
writes to the output folder:

- ``cavity-dse.plan.json``, ``cavity-expanded.plan.json``: the plans (``hrmplan-plan/1``);
- ``fig11-cavity.png``: like the paper's Fig. 11, the expanded method's failure (obstacles grown
  by the maximum expanded size) beside the DSE method's success (reference, safety envelopes of
  the corners, the arm at several steps);
- ``fig12-joints.png``: like Fig. 12, the pitch joint angles along the motion;
- ``cavity-dse.trajectory.json`` and ``fig-trajectory.png``: the plan timed under the default limits
  (``hrmplan retime``), joint angles, rates and cable lengths against time with the limits drawn;
- ``cavity-dse.gif``: the animation of the DSE motion;
- ``cavity-dse.view.html``: the interactive 3-D view of the DSE plan (``hrmplan view``);
- ``kinematics.png``: the paper's arm in 3-D and its 24 cable lengths along a joint-space wave;
- in 3-D (``run_demo3``): the bundled 3-D cavity (``cavity3d``) planned with both methods and
  checked by the independent 3-D referee: ``cavity3d-dse.plan.json``,
  ``cavity3d-expanded.plan.json``, ``fig-cavity3d.png``, ``cavity3d-dse.view.html`` and
  ``cavity3d-dse.gif``.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from . import _core
from .plot import atomic_output


def wave_configurations(arm, n: int = 240, amplitude: float = 0.35) -> np.ndarray:
    """(n, 16) joint angles: a pitch wave travelling from base to tip, with a slower yaw wave."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    k = np.arange(arm.universal_joints)[None, :]
    pitch = amplitude * np.sin(2 * np.pi * (t - k / arm.universal_joints))
    yaw = 0.5 * amplitude * np.sin(2 * np.pi * (0.5 * t - k / (2 * arm.universal_joints)))
    q = np.zeros((n, arm.num_joints))
    for j in range(arm.universal_joints):
        q[:, arm.pitch_joint(j)] = pitch[:, j]
        q[:, arm.yaw_joint(j)] = yaw[:, j]
    return q


def run_kinematics_demo(out_dir: str, stream=None) -> dict:
    """Runs the kinematics demo, writes ``out_dir/kinematics.png``; returns a summary dict."""
    import sys

    stream = stream or sys.stdout
    os.makedirs(out_dir, exist_ok=True)
    arm = _core.Hrm.paper()
    q = wave_configurations(arm)
    t0 = time.perf_counter()
    points = arm.backbone(q)          # (N, 9, 3) mm, base frame
    tips = arm.tip_pose(q)            # (N, 4, 4)
    t1 = time.perf_counter()
    q_back = arm.joints_from_backbone(points)
    lengths = arm.cable_lengths(q)    # (N, 24) mm
    t2 = time.perf_counter()
    summary = {
        "configurations": len(q),
        "fk_us_per_configuration": 1e6 * (t1 - t0) / len(q),
        "inverse_and_cables_us_per_configuration": 1e6 * (t2 - t1) / len(q),
        "round_trip_max_error_rad": float(np.abs(q_back - q).max()),
        "tip_reach_mm": float(np.linalg.norm(tips[:, :3, 3], axis=1).min()),
        "cable_length_range_mm": (float(lengths.min()), float(lengths.max())),
    }
    figure = os.path.join(out_dir, "kinematics.png")
    _kinematics_figure(figure, arm, points, lengths)
    summary["figure"] = figure
    print(f"hrmplan {_core.__version__} demo: the paper's arm ({arm.universal_joints} universal joints, "
          f"{arm.num_joints} + 2 DOF)", file=stream)
    print(f"  {summary['configurations']} configurations: FK {summary['fk_us_per_configuration']:.3f} us each, "
          f"backbone inverse + 24 cables {summary['inverse_and_cables_us_per_configuration']:.3f} us each", file=stream)
    print(f"  q -> backbone -> q max error {summary['round_trip_max_error_rad']:.2e} rad; cable lengths "
          f"{summary['cable_length_range_mm'][0]:.2f} .. {summary['cable_length_range_mm'][1]:.2f} mm", file=stream)
    print(f"  wrote {figure}", file=stream)
    return summary


def run_demo(out_dir: str, stream=None, animate: bool = True, seed: int = 1) -> dict:
    """Runs the whole demo (see the module doc); returns a summary dict per method."""
    import sys

    from .check import check_plan
    from .plot import save_animation

    stream = stream or sys.stdout
    os.makedirs(out_dir, exist_ok=True)
    from .scenes import bundled_scene_path

    scene_path = bundled_scene_path("cavity")
    scene = _core.read_scene(scene_path)
    print(f"hrmplan {_core.__version__} demo: the aircraft-engine cavity ({len(scene.obstacles)} obstacles of "
          f"radius 60 mm between two walls 500 mm apart), {scene.robot.links} links of "
          f"{scene.robot.link_length} mm, half width {scene.robot.half_width} mm", file=stream)
    results, plans, summary = {}, {}, {}
    for method in ("expanded", "dse"):
        r = _core.plan_dse(scene, method=method, seed=seed)
        plan = r.to_plan()
        out = os.path.join(out_dir, f"cavity-{method}.plan.json")
        _core.write_plan(out, plan)
        check = check_plan(scene, plan)
        results[method], plans[method] = r, plan
        summary[method] = {
            "status": str(plan.status), "message": plan.message, "planning_time_ms": r.planning_time_ms,
            "planner_min_clearance": r.min_clearance, "checked_min_clearance": check.min_clearance,
            "check_ok": bool(check.ok), "plan": out,
            "max_joint_angle": check.max_joint_angle, "joint_limit_margin": check.extra.get("joint_limit_margin"),
            "max_speed_gain": check.extra.get("max_speed_gain"),
        }
        line = f"  {method:8s}: {plan.status}"
        line += f" in {r.planning_time_ms:.1f} ms"
        if str(plan.status) == "reached":
            line += (f", {len(np.asarray(plan.path)) - scene.robot.links - 1} nodes, min clearance "
                     f"{check.min_clearance:.2f} mm (independent check: {'pass' if check.ok else 'FAIL'})")
            gain = check.extra.get("max_speed_gain")
            at = check.extra.get("max_speed_gain_at") or {}
            line += (f"\n            largest joint angle {math.degrees(check.max_joint_angle):.1f} deg "
                     f"({math.degrees(check.extra['joint_limit_margin']):.1f} deg to the limit), largest speed gain "
                     + (f"{gain:.3g} (backbone point {at.get('point')} at s = {at.get('s', 0):.0f} mm)"
                        if gain is not None else "unbounded (a 90 degree corner)"))
        else:
            line += f" ({plan.message})"
        print(line, file=stream)
    fig11 = os.path.join(out_dir, "fig11-cavity.png")
    _cavity_figure(fig11, scene, results, plans)
    fig12 = os.path.join(out_dir, "fig12-joints.png")
    _joints_figure(fig12, plans["dse"])
    written = [fig11, fig12]
    written += write_demo_views(out_dir, scene_path, [summary["dse"]["plan"]])
    written += run_trajectory_demo(out_dir, plans["dse"], stream=stream)
    stream.flush()  # the animation's progress bar goes to stderr
    if animate and str(plans["dse"].status) == "reached":
        gif = os.path.join(out_dir, "cavity-dse.gif")
        save_animation(gif, scene, plans["dse"], fps=15, step=scene.robot.link_length / 4, dpi=70,
                       progress=stream is sys.stdout)
        written.append(gif)
    kin = run_kinematics_demo(out_dir, stream=_Quiet())
    written.append(kin["figure"])
    print(f"  wrote {', '.join(written)} and the two plans", file=stream)
    summary["3d"] = run_demo3(out_dir, stream=stream, animate=animate, seed=seed)
    written += summary["3d"]["figures"]
    summary["figures"] = written
    return summary


def run_demo3(out_dir: str, stream=None, animate: bool = True, seed: int = 1) -> dict:
    """The 3-D part of the demo: plans the bundled 3-D aircraft-engine cavity (``cavity3d``)
    with both methods, checks both plans with the independent 3-D referee (``check3``), and
    writes ``cavity3d-dse.plan.json``, ``cavity3d-expanded.plan.json``, ``fig-cavity3d.png``
    (perspective, top and side views of the DSE motion), ``cavity3d-dse.view.html`` and, with
    ``animate``, ``cavity3d-dse.gif``. Returns a summary dict per method plus ``figures``."""
    import sys

    from .check3 import check_plan3, read_plan3, read_scene3
    from .plot3 import save_animation3, save_plot3
    from .scenes import bundled_scene_path

    stream = stream or sys.stdout
    scene_path = bundled_scene_path("cavity3d")
    scene = _core.read_scene(scene_path)
    print(f"hrmplan demo, 3-D: the aircraft-engine cavity in space ({len(scene.obstacles)} obstacles: casings "
          f"as open meshes, struts as cylinders), the base on the plane z = {scene.start_backbone[0][2]:.1f} mm",
          file=stream)
    summary: dict = {}
    written: list[str] = []
    for method in ("expanded", "dse"):
        # The 3-D reference takes seconds: a generous safety stop, so that a busy machine gives the
        # same plan (the iteration limits end the search).
        r = _core.plan_dse(scene, method=method, seed=seed, time_limit=120.0)
        plan = r.to_plan()
        out = os.path.join(out_dir, f"cavity3d-{method}.plan.json")
        _core.write_plan(out, plan)
        check = check_plan3(scene_path, out)
        summary[method] = {
            "status": str(plan.status), "message": plan.message, "planning_time_ms": r.planning_time_ms,
            "reference_time_ms": r.reference_time_ms, "local_time_ms": r.local_time_ms,
            "planner_min_clearance": r.min_clearance, "checked_min_clearance": check.min_clearance,
            "check_ok": bool(check.ok), "plan": out, "max_joint_angle": check.max_joint_angle,
            "iterations": r.iterations,
        }
        line = f"  {method:8s}: {plan.status} in {r.planning_time_ms:.1f} ms"
        if str(plan.status) == "reached":
            nodes = len(np.asarray(plan.path)) - scene.robot.links - 1
            lifted = float(np.abs(np.asarray(plan.path)[:, 2] - np.asarray(plan.path)[0, 2]).max())
            line += (f", {nodes} nodes, the tip {lifted:.0f} mm off the base plane at most, min clearance "
                     f"{check.min_clearance:.2f} mm (certified >= {check.extra['clearance_lower_bound']:.2f} mm; "
                     f"independent check: {'pass' if check.ok else 'FAIL'}), largest arm joint "
                     f"{math.degrees(check.max_joint_angle):.1f} deg")
        else:
            line += f" ({plan.message})"
        print(line, file=stream)
    dse_plan = summary["dse"]["plan"]
    if summary["dse"]["status"] == "reached":
        sc3, pl3 = read_scene3(scene_path), read_plan3(dse_plan)
        fig = os.path.join(out_dir, "fig-cavity3d.png")
        save_plot3(fig, sc3, pl3)
        written.append(fig)
        written += write_demo_views(out_dir, scene_path, [dse_plan])
        if animate:
            gif = os.path.join(out_dir, "cavity3d-dse.gif")
            stream.flush()
            save_animation3(gif, sc3, pl3, fps=15, step=scene.robot.link_length / 4, dpi=60,
                            progress=stream is sys.stdout)
            written.append(gif)
    print(f"  wrote {', '.join(written) if written else 'no 3-D figures (the DSE plan failed)'} and the two 3-D plans",
          file=stream)
    summary["figures"] = written
    return summary


def write_demo_views(out_dir: str, scene_path: str, plan_paths: list[str]) -> list[str]:
    """Writes the interactive view (``hrmplan view``) of each plan over its scene next to the
    plan, as ``<plan name>.view.html``; returns the written paths."""
    from .viewer import write_view

    written = []
    for plan_path in plan_paths:
        name = os.path.basename(plan_path)
        name = name[: -len(".plan.json")] if name.endswith(".plan.json") else os.path.splitext(name)[0]
        out = os.path.join(out_dir, f"{name}.view.html")
        write_view(out, scene_path, plan_path)
        written.append(out)
    return written


def run_trajectory_demo(out_dir: str, plan, stream=None) -> list:
    """Times the cavity plan under the default limits (hrmplan retime): writes
    ``cavity-dse.trajectory.json`` and ``fig-trajectory.png`` (joint angles, joint rates and cable
    lengths against time, the paper's Fig. 12 on a time axis, with the limits drawn). Returns the
    paths written (none for a failed plan)."""
    import sys

    stream = stream or sys.stdout
    if str(plan.status) != "reached":
        return []
    limits = _core.TrajectoryLimits.defaults(plan.units or "mm")
    traj = _core.time_parameterize(plan, limits)
    record = traj.samples()
    out = os.path.join(out_dir, "cavity-dse.trajectory.json")
    _core.write_trajectory(out, record)
    fig = os.path.join(out_dir, "fig-trajectory.png")
    _trajectory_figure(fig, record, limits)
    print(f"  trajectory: {traj.duration:.2f} s under the default limits ({len(record)} samples every "
          f"{limits.control_period * 1e3:g} ms)", file=stream)
    return [out, fig]


def _trajectory_figure(path, record, limits) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    a = record.arrays()
    t = a["t"]
    n = record.robot.links
    arm = _core.Hrm.paper() if n == 8 else None
    pitch = [arm.pitch_joint(k) for k in range(n)] if arm is not None else list(range(1, 2 * n, 2))
    fig = Figure(figsize=(9, 8.5))
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(3, 1, i + 1) for i in range(3)]
    q = np.degrees(a["arm_joints"][:, pitch])
    dq = a["arm_joint_rates"][:, pitch]
    for k in range(len(pitch)):
        axes[0].plot(t, q[:, k], linewidth=0.9, label=f"theta_p{k + 1}")
        axes[1].plot(t, dq[:, k], linewidth=0.9)
    for c in range(a["cable_lengths"].shape[1]):
        axes[2].plot(t, a["cable_lengths"][:, c], linewidth=0.6)
    axes[0].set_ylabel("pitch joint angle [deg]")
    limit_deg = np.degrees(record.robot.joint_limit)
    for sign in (1, -1):  # the robot's joint limit (the planner keeps every joint off it)
        axes[0].axhline(sign * limit_deg, color="red", linestyle="--", linewidth=0.8,
                        label="joint limit" if sign > 0 else None)
    axes[0].set_ylim(-1.1 * limit_deg, 1.45 * limit_deg)  # room for the legend above the upper limit
    axes[0].legend(fontsize=7, ncol=9, loc="upper left")
    axes[1].set_ylabel("pitch joint rate [rad/s]")
    if limits.joint_rate is not None:
        for sign in (1, -1):
            axes[1].axhline(sign * limits.joint_rate, color="red", linestyle="--", linewidth=0.8,
                            label="joint rate limit" if sign > 0 else None)
        axes[1].legend(fontsize=7, loc="upper right")
    axes[2].set_ylabel(f"cable length [{record.units}]")
    if limits.cable_rate is not None:
        rate = np.abs(a["cable_rates"]).max(axis=1)
        ax2 = axes[2].twinx()
        ax2.plot(t, rate, color="0.3", linewidth=0.6, label="max |cable rate|")
        ax2.axhline(limits.cable_rate, color="red", linestyle="--", linewidth=0.8, label="cable rate limit")
        ax2.set_ylabel(f"max |cable rate| [{record.units}/s]")
        ax2.legend(fontsize=7, loc="upper right")
    axes[2].set_xlabel("time t [s]")
    axes[0].set_title(f"the DSE cavity motion in time: {record.duration:.2f} s under the default limits "
                      "(cf. the paper's Fig. 12)", fontsize=10)
    for ax in axes:
        ax.grid(True, linewidth=0.3)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


class _Quiet:
    def write(self, _text):
        return 0

    def flush(self):
        pass


def _cavity_figure(path, scene, results, plans) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle as MplCircle
    from matplotlib.patches import Polygon as MplPolygon

    from .plot import draw_plan, draw_scene

    fig = Figure(figsize=(14, 6.5))
    FigureCanvasAgg(fig)
    grown = results["expanded"].expanded_size
    for k, method in enumerate(("expanded", "dse")):
        ax = fig.add_subplot(1, 2, k + 1)
        draw_scene(ax, scene)
        r, plan = results[method], plans[method]
        if method == "expanded":
            for i, o in enumerate(scene.obstacles):
                if hasattr(o, "radius"):
                    ax.add_patch(MplCircle(tuple(o.center), o.radius + grown, facecolor="#e63946", alpha=0.18,
                                           edgecolor="none", zorder=1,
                                           label=f"grown by {grown:.2f} mm" if i == 0 else None))
            title = f"(b) expanded obstacles: {plan.status}"
        else:
            ref = np.asarray(r.reference)
            if len(ref) >= 2:
                ax.plot(ref[:, 0], ref[:, 1], "--", color="#2a9d8f", linewidth=1.2, zorder=3, label="reference (PS-ABC)")
            nodes = np.asarray(plan.path)
            try:
                regions = _core.chain_swept_regions(nodes, scene.robot.link_length, scene.robot.half_width)
            except ValueError:
                regions = []
            for i, poly in enumerate(regions):
                ax.add_patch(MplPolygon(np.asarray(poly), closed=True, facecolor="#ffb703", alpha=0.35,
                                        edgecolor="#fb8500", linewidth=0.5, zorder=2,
                                        label="safety envelopes C_p" if i == 0 else None))
            title = f"(c) dynamic safety envelopes: {plan.status}"
        if str(plan.status) == "reached":
            draw_plan(ax, scene, plan, steps=5)
        if plan.message:
            import textwrap

            # The reason, not the whole diagnosis (the plan file has all of it).
            reason = plan.message.split("; ")[0]
            title += "\n" + "\n".join(textwrap.wrap(reason, 95, max_lines=3, placeholder=" ..."))
        ax.set_title(title, fontsize=8)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.set_xlabel(f"x [{scene.units}]")
        ax.set_ylabel(f"y [{scene.units}]")
        ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


def _joints_figure(path, plan) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    r = plan.robot
    frames = _core.plan_frames(np.asarray(plan.path), r.links, r.link_length, r.link_length / 16)
    if frames:
        s = np.array([f.s for f in frames])
        q = np.degrees(np.array([np.asarray(f.joints) for f in frames]))
        for k in range(q.shape[1]):
            ax.plot(s, q[:, k], linewidth=1.0, label=f"theta_p{k + 1}")
    ax.set_xlabel("tip travel s [mm]")
    ax.set_ylabel("pitch joint angle [deg]")
    ax.set_title("pitch rotation joint angles along the DSE motion (cf. the paper's Fig. 12)", fontsize=10)
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


def _kinematics_figure(path, arm, points, lengths) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for i in np.linspace(0, len(points) - 1, 6).astype(int):
        p = points[i]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "o-", ms=3, label=f"t = {i / (len(points) - 1):.2f}")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title("backbone (9 points, base frame)", fontsize=10)
    ax.legend(fontsize=7)
    ax2 = fig.add_subplot(1, 2, 2)
    t = np.linspace(0, 1, len(lengths))
    for c in range(lengths.shape[1]):
        ax2.plot(t, lengths[:, c], linewidth=0.8)
    ax2.set_xlabel("t")
    ax2.set_ylabel("cable length [mm]")
    ax2.set_title("24 driving cables, eq. (4) summed per cable", fontsize=10)
    ax2.grid(True, linewidth=0.3)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
