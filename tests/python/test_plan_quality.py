"""Plan quality (issue 15): the referee's speed gain against finite differences of its own motion,
the planner's quality figures against the referee's, and every bundled plan re-checked."""

import math

import numpy as np
import pytest

import hrmplan
from hrmplan import check as chk

L = 128.5


def chain(straight, turns, link=L):
    pts, x, h = [np.zeros(2)], np.zeros(2), 0.0
    for _ in range(straight):
        x = x + link * np.array([1.0, 0.0])
        pts.append(x)
    for t in turns:
        h += t
        x = x + link * np.array([math.cos(h), math.sin(h)])
        pts.append(x)
    return np.array(pts)


def test_speed_gains_match_central_differences():
    rng = np.random.default_rng(15)
    compared = 0
    for _ in range(20):
        path = chain(6, rng.uniform(-1.45, 1.45, 10))
        total = float(np.sum(np.hypot(*np.diff(path[6:], axis=0).T)))
        s = rng.uniform(0.01 * L, total - 0.01 * L, 40)
        h = 1e-6 * L
        g = chk.speed_gains(path, 6, L, s)
        a = chk.ftl_backbones(path, 6, L, s - h)
        b = chk.ftl_backbones(path, 6, L, s + h)
        _, sig_a = chk.ftl_backbones(path, 6, L, s - 2 * h, return_arc=True)
        _, sig_b = chk.ftl_backbones(path, 6, L, s + 2 * h, return_arc=True)
        cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        fd = np.hypot(*(b - a).transpose(2, 0, 1)) / (2 * h)          # (N, links+1)
        for n in range(len(s)):
            # Skip samples where a point passes a node within the difference (a kink).
            if np.any((sig_a[n][:, None] <= cum[None, 1:-1] + 1e-9) & (sig_b[n][:, None] >= cum[None, 1:-1] - 1e-9)):
                continue
            np.testing.assert_allclose(g[n], fd[n], rtol=1e-4 * max(1.0, g[n].max()))
            compared += 1
    assert compared > 300


@pytest.mark.parametrize("e_deg", [20.0, 5.0, 1.0])
def test_speed_gain_at_a_corner_of_90_minus_e_is_one_over_sin_e(e_deg):
    e = math.radians(e_deg)
    path = chain(4, [math.pi / 2 - e, 0.0, 0.0, 0.0, 0.0], link=100.0)
    s = np.linspace(0, 500, 101)
    g, s_at, point = chk.max_speed_gain(path, 4, 100.0, s)
    assert g == pytest.approx(1 / math.sin(e), rel=1e-6)
    assert point <= 3


@pytest.mark.parametrize("name", ["cavity", "l_corner", "s_bend", "zigzag"])
def test_bundled_plans_report_their_quality_and_pass_the_referee(name):
    scene = hrmplan.bundled_scene(name)
    plan = hrmplan.plan(scene, seed=1, time_limit=30.0, reference_time_limit=30.0)
    assert str(plan.status) == "reached", plan.message
    r = chk.check_plan(scene, plan)
    assert r.ok, r.problems                       # the objective never trades feasibility
    ex = plan.stats.extra
    for key in ("max_joint_angle", "joint_limit_margin", "max_speed_gain", "max_speed_gain_s",
                "max_speed_gain_point", "objective", "objective_first", "reference_tip_margin"):
        assert key in ex, key
    assert ex["objective"] <= ex["objective_first"] + 1e-12
    # The planner's figures agree with the independent referee's.
    assert plan.stats.min_clearance <= r.min_clearance + 1e-9
    assert ex["max_joint_angle"] == pytest.approx(r.max_joint_angle, abs=1e-3)
    assert r.extra["joint_limit_margin"] == pytest.approx(ex["joint_limit_margin"], abs=1e-3)
    assert r.extra["max_speed_gain"] == pytest.approx(ex["max_speed_gain"], rel=1e-3)
    assert "max speed gain" in r.summary()


def test_bundled_cavity_plan_keeps_12_mm_by_the_referee():
    # Issue 15's target: the bundled cavity plan keeps at least 12 mm from every obstacle and
    # wall, as the independent referee (hrmplan.check) measures it. Node-pair moves alone left
    # 5.71 mm (optimize_run=0, the previous defaults); the run moves of the post-optimisation
    # pass the gates that need several nodes moved together.
    scene = hrmplan.bundled_scene("cavity")
    plan = hrmplan.plan(scene, seed=1, time_limit=30.0, reference_time_limit=30.0)
    assert str(plan.status) == "reached", plan.message
    r = chk.check_plan(scene, plan)
    assert r.ok, r.problems
    assert r.min_clearance >= 12.0, r.summary()
    assert r.extra["max_speed_gain"] < 1000
    assert math.degrees(r.extra["joint_limit_margin"]) > 2.0
    before = hrmplan.plan(scene, seed=1, time_limit=30.0, reference_time_limit=30.0,
                          rank_candidates=8, optimize_moves=200, optimize_run=0)
    rb = chk.check_plan(scene, before)
    assert rb.ok, rb.problems
    assert r.min_clearance > rb.min_clearance
