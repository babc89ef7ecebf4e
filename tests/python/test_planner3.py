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


def _reference():
    p = json.load(open(STRUT_GATE_PLAN))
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
    r = hrmplan.plan_dse(STRUT_GATE)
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
