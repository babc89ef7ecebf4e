"""Degenerate geometry for the reference planner and the checker (issue 5, part 3): each case has
a defined, documented answer (README, "Degenerate geometry")."""

import math
import time

import numpy as np

import hrmplan
from hrmplan import check as chk

L = 128.5


def backbone(tip, heading, links=8):
    u = np.array([np.cos(heading), np.sin(heading)])
    return np.array([np.asarray(tip, float) - (links - k) * L * u for k in range(links + 1)])


START = backbone((1028, 0), 0.0)
# A closed box 250 wide around the straight start.
CORRIDOR = [np.array([[-200, -125], [3000, -125], [3000, 125], [-200, 125], [-200, -125.0]])]


def test_obstacle_touching_both_walls_closes_the_corridor():
    # A disc tangent to both corridor walls: the gaps are exactly 0, so no tip disc passes.
    scene = dict(start=START, target=np.array([2500.0, 0.0]), circles=np.array([[1800, 0, 125.0]]), polylines=CORRIDOR)
    res = hrmplan.plan_reference(**scene)  # the outcome: with the default budget, never reached
    assert not res.found and "no corridor wide enough for the tip disc" in res.message
    t0 = time.perf_counter()  # the limit, with a margin for a loaded machine
    assert not hrmplan.plan_reference(**scene, time_limit=0.2).found
    assert time.perf_counter() - t0 < 0.2 + 0.3


def test_obstacle_touching_one_wall_is_passed_on_the_other_side():
    res = hrmplan.plan_reference(start=START, target=np.array([1600.0, 0.0]), circles=np.array([[1300, -90, 60.0]]),
                                 polylines=[np.array([[-100, -150], [2000, -150.0]])])
    assert res.found and res.min_clearance > 0


def test_start_touching_an_obstacle_is_planned_and_the_checker_reports_the_contact():
    # The scene reader and the reference planner do not judge the start shape (the reference is a
    # tip path); the independent checker reports the contact at s = 0.
    circle = np.array([[500, 25 + 60, 60.0]])  # tangent to link 4's capsule from above
    res = hrmplan.plan_reference(start=START, target=np.array([1600.0, 300.0]), circles=circle)
    assert res.found
    scene = {"format": "hrmplan-scene/1", "start": {"backbone": START.tolist()}, "target": [1600.0, 0.0],
             "obstacles": [{"type": "circle", "center": circle[0, :2].tolist(), "radius": 60.0}]}
    path = np.vstack([START, START[-1] + [L, 0.0]])
    plan = {"format": "hrmplan-plan/1", "status": "failed", "robot": {}, "path": path.tolist()}
    result = chk.check_plan(scene, plan)
    assert not result.ok
    assert result.first_contact is not None and result.first_contact["s"] == 0.0
    assert result.min_clearance <= 1e-9


def test_target_unreachable_behind_a_closed_wall_fails_promptly_naming_the_closest_point():
    scene = dict(start=START, target=np.array([1800.0, 0.0]), arcs=np.array([[1800, 0, 200, 0, 2 * math.pi]]))
    res = hrmplan.plan_reference(**scene)  # the outcome: with the default budget, never reached
    assert not res.found and res.waypoints.shape == (0, 2)
    t0 = time.perf_counter()  # the limit, with a margin for a loaded machine
    assert not hrmplan.plan_reference(**scene, time_limit=0.2).found
    assert time.perf_counter() - t0 < 0.2 + 0.3
    assert "the closest reachable point is" in res.message


def test_target_far_beyond_the_arm_gives_a_long_reference():
    # The reference is a tip path (the base drives along it), so any distance is plannable.
    target = np.array([1e7, 0.0])
    res = hrmplan.plan_reference(start=START, target=target)
    assert res.found
    assert res.length >= np.linalg.norm(target - START[-1]) - 5.0
    assert np.linalg.norm(res.waypoints[-1] - target) <= 5.0
