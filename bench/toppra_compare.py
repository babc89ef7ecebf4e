"""hrmplan's time-optimal trajectories beside toppra's on the same joint paths (issue 12).

For each bundled planar scene: the DSE plan (seed 1), timed by hrmplan.time_parameterize under
the joint and tip limits only (joint rate 0.5 rad/s and acceleration 2 rad/s^2 for all 16 arm
joints, tip 100 mm/s and 200 mm/s^2; no base, yaw or cable limit, since toppra sees only the
joint path). toppra (TOPPRA, constant-acceleration parametrizer) times the same path: the arm
joints against the tip arc s, taken from hrmplan's own samples, with s itself as a 17th
coordinate so the tip limits hold too. hrmplan stops where the base passes a node and turns the
base in place (s constant); toppra cannot express that turn, so both are compared on the motion
between those stops: every stretch rest to rest, hrmplan's turn time left out.

Needs toppra beside hrmplan: `.venv/bin/pip install toppra==0.6.10` (not a dependency of
hrmplan), then `.venv/bin/python bench/toppra_compare.py [--gridpoints N] [--json]`.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import hrmplan
from hrmplan import _core

SCENES = ["cavity", "l_corner", "s_bend", "zigzag"]
DATA = pathlib.Path(hrmplan.__file__).parent / "data" / "scenes"


def joint_path(tr):
    """hrmplan's samples of a trajectory split at its turns in place: a list of (s, q) stretches
    (s strictly increasing, q (N, 16)), and the time spent turning (to the control period)."""
    a = tr.samples().arrays()
    s, q, sd, r, t = a["s"], a["arm_joints"], a["s_dot"], a["base_velocity"][:, 1], a["t"]
    turning = (sd == 0) & (r != 0)
    turn_time = float(np.sum(np.diff(t)[turning[:-1]]))
    stops = np.unique(s[turning])
    edges = [0.0, *stops.tolist(), float(s[-1])]
    stretches = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (s >= lo) & (s <= hi) & ~turning
        ss, qq = s[m], q[m]
        keep = np.concatenate([[True], np.diff(ss) > 1e-6 * (hi - lo)])  # strictly increasing
        if keep.sum() >= 4:
            stretches.append((ss[keep], qq[keep]))
    return stretches, turn_time


def toppra_duration(stretches, lim, gridpoints):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    total = 0.0
    for ss, qq in stretches:
        way = np.c_[qq, ss]  # the tip arc as a 17th coordinate: its rate is the tip speed
        dof = way.shape[1]
        vlim = np.array([[-lim.joint_rate, lim.joint_rate]] * (dof - 1) + [[-lim.tip_speed, lim.tip_speed]])
        alim = np.array([[-lim.joint_acceleration, lim.joint_acceleration]] * (dof - 1)
                        + [[-lim.tip_acceleration, lim.tip_acceleration]])
        path = ta.SplineInterpolator(ss - ss[0], way)
        n = max(gridpoints, int(np.ceil((ss[-1] - ss[0]) / 0.5)))  # at least every 0.5 mm
        inst = algo.TOPPRA([constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)],
                           path, gridpoints=np.linspace(0, ss[-1] - ss[0], n + 1),
                           parametrizer="ParametrizeConstAccel")
        traj = inst.compute_trajectory(0, 0)
        if traj is None:
            raise RuntimeError("toppra found no parameterization")
        total += float(traj.duration)
    return total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--gridpoints", type=int, default=2000, help="toppra grid points per stretch (at least)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    lim = _core.TrajectoryLimits(joint_rate=0.5, joint_acceleration=2.0, tip_speed=100.0, tip_acceleration=200.0)
    rows = []
    for name in SCENES:
        plan = _core.plan(str(DATA / f"{name}.scene.json"), seed=1)
        t0 = time.perf_counter()
        tr = _core.time_parameterize(plan, lim)
        t_ours = time.perf_counter() - t0
        stretches, turn = joint_path(tr)
        t0 = time.perf_counter()
        theirs = toppra_duration(stretches, lim, args.gridpoints)
        t_theirs = time.perf_counter() - t0
        ours = tr.duration - turn
        rows.append({"scene": name, "hrmplan_s": ours, "toppra_s": theirs, "ratio": ours / theirs,
                     "turns_s": turn, "stretches": len(stretches), "hrmplan_ms": 1e3 * t_ours,
                     "toppra_ms": 1e3 * t_theirs})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print("| scene | hrmplan motion (s) | toppra (s) | ratio | stretches | turns left out (s) | hrmplan / toppra compute (ms) |")
        print("|---|---|---|---|---|---|---|")
        for r in rows:
            print(f"| {r['scene']} | {r['hrmplan_s']:.3f} | {r['toppra_s']:.3f} | {r['ratio']:.4f} | {r['stretches']} | "
                  f"{r['turns_s']:.3f} | {r['hrmplan_ms']:.1f} / {r['toppra_ms']:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
