"""The 3-D DSE planner from Python and the command line, judged by the independent numpy referee
(hrmplan.check3): every reached plan has zero contacts, its joints within the limit and the
base on its plane; failures are results with a message; bad input is an error."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import hrmplan
from hrmplan import _core
from hrmplan.check3 import check_plan3

DATA = os.path.join(os.path.dirname(__file__), "..", "data")
STRUT_GATE = os.path.join(DATA, "strut-gate.scene.json")
STRUT_GATE_PLAN = os.path.join(DATA, "strut-gate.plan.json")
# A generous safety stop for 3-D runs (the 3-D reference takes seconds on a loaded machine): the
# iteration limits, not the clock, end every run here.
LIMIT = 120.0


def _reference():
    with open(STRUT_GATE_PLAN) as f:
        p = json.load(f)
    return np.array(p["path"][p["robot"]["links"]:])


def test_plan_local_3d_passes_the_referee(tmp_path):
    scene = _core.read_scene(STRUT_GATE)
    r = _core.plan_local(scene, _reference())
    assert isinstance(r, _core.PlannerResult3)
    assert r.status, r.message
    assert r.path.shape[1] == 3
    plan = r.to_plan()
    out = tmp_path / "sg.plan.json"
    _core.write_plan(str(out), plan)
    res = check_plan3(STRUT_GATE, str(out))
    assert res.ok, res.problems
    assert res.min_clearance > 0
    # the planner's figure is conservative: never above the referee's sampled one
    assert r.min_clearance <= res.min_clearance + 1e-6
    assert res.extra["clearance_lower_bound"] > 0
    # all 16 arm joints are written; the yaw joints move (the way turns in the floor plane)
    q = np.array([f.arm_joints for f in plan.frames])
    assert q.shape[1] == 16
    assert np.abs(q).max() > 0.05
    assert len(plan.frames[0].cable_lengths) == 24


def test_plan_dse_3d_whole_pipeline(tmp_path):
    r = hrmplan.plan_dse(STRUT_GATE, time_limit=LIMIT)
    assert isinstance(r, _core.PlannerResult3)
    assert r.status, r.message
    assert r.reference.shape[1] == 3
    out = tmp_path / "sg.plan.json"
    _core.write_plan(str(out), r.to_plan())
    res = check_plan3(STRUT_GATE, str(out))
    assert res.ok, res.problems


def test_cli_plans_a_3d_scene(tmp_path):
    out = tmp_path / "cli.plan.json"
    cp = subprocess.run([sys.executable, "-m", "hrmplan", "plan", STRUT_GATE, "-o", str(out), "--json"],
                        capture_output=True, text=True)
    assert cp.returncode == 0, cp.stdout + cp.stderr
    summary = json.loads(cp.stdout)
    assert summary["status"] == "reached"
    cp = subprocess.run([sys.executable, "-m", "hrmplan", "check", STRUT_GATE, str(out)], capture_output=True, text=True)
    assert cp.returncode == 0, cp.stdout + cp.stderr


def test_bad_3d_reference_is_an_error():
    scene = _core.read_scene(STRUT_GATE)
    with pytest.raises(_core.InvalidArgument, match=r"reference: expected an \(N, 3\) array"):
        _core.plan_local(scene, np.zeros((4, 2)))
    with pytest.raises(_core.InvalidArgument, match="reference: expected at least 2 points"):
        _core.plan_local(scene, np.zeros((1, 3)))


# The bundled 3-D scenes (hrmplan.scenes): every feasible one is planned by the DSE method and
# passes the independent referee with zero contacts; the 3-D cavity defeats the expanded
# baseline; the impossible scene fails, promptly, as a result.
from hrmplan.scenes import bundled_scene_path  # noqa: E402

FEASIBLE3 = ["cavity3d", "pipe3d", "cavity_extruded"]


@pytest.mark.parametrize("name", FEASIBLE3)
def test_bundled_3d_scene_planned_and_checked(name, tmp_path):
    path = bundled_scene_path(name)
    r = hrmplan.plan_dse(path, method="dse", seed=1, time_limit=LIMIT)
    assert r.status, f"{name}: {r.message}"
    out = tmp_path / f"{name}.plan.json"
    _core.write_plan(str(out), r.to_plan())
    res = check_plan3(path, str(out), samples_per_link=16)  # certified between the samples
    assert res.ok, res.problems
    assert res.first_contact is None
    assert res.extra["clearance_lower_bound"] > 0
    assert res.max_joint_angle <= r.robot.joint_limit


def test_cavity3d_needs_the_envelopes():
    r = hrmplan.plan_dse(bundled_scene_path("cavity3d"), method="expanded", seed=1, time_limit=LIMIT)
    assert not r.status
    assert "expanded size" in r.message


def test_cavity3d_leaves_the_floor_only_near_the_end():
    r = hrmplan.plan_dse(bundled_scene_path("cavity3d"), seed=1, time_limit=LIMIT)
    assert r.status, r.message
    z = r.path[:, 2] - r.path[0, 2]
    off = np.nonzero(np.abs(z) > 1e-6 * r.robot.link_length)[0]
    assert off.size > 0                       # the slot is above the base plane
    assert off[0] >= len(z) - 1 - r.robot.links  # only the last `links` nodes are off the floor


def test_impossible3d_fails_within_its_time_limit():
    import time

    t0 = time.perf_counter()
    r = hrmplan.plan_dse(bundled_scene_path("impossible3d"), time_limit=10.0)
    assert not r.status
    assert r.message
    assert time.perf_counter() - t0 < 10.0 * 1.1 + 0.5


def test_same_seed_same_3d_plan():
    a = hrmplan.plan_dse(bundled_scene_path("cavity3d"), seed=3, time_limit=LIMIT)
    b = hrmplan.plan_dse(bundled_scene_path("cavity3d"), seed=3, time_limit=LIMIT)
    assert str(a.status) == str(b.status)
    assert np.array_equal(a.path, b.path)
    assert np.array_equal(a.reference, b.reference)
    assert a.iterations == b.iterations
