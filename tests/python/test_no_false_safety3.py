"""No false safety in 3-D (issue 10): seeded random 3-D scenes (hrmplan.random_scenes: cluttered
spheres, cylinders and boxes of any orientation, mesh casings, pipes, gates, impossible ones)
are planned with both methods, and every plan the planner calls reached is re-checked by the
independent 3-D referee (hrmplan.check3, pure numpy, no code shared with the C++ core): any
contact, joint-limit, base-plane or self-overlap violation fails. The long run is
bench/no_false_safety3.py (counts in bench/RESULTS.md)."""

import os

import pytest

import hrmplan
from hrmplan.check3 import check_plan3
from hrmplan.random_scenes import SCENE3_FAMILIES, random_cluttered_scene3
from hrmplan.scenes import write_scene_dict

SEED = int(os.environ.get("HRMPLAN_TEST_SEED", "0"))
# One seed per family and method in CI (the referee is numpy: seconds to a minute per plan on
# mesh scenes); the long run is bench/no_false_safety3.py.
CASES = [(family, SEED) for family in SCENE3_FAMILIES]
# The referee samples 16 tip positions per link and certifies the clearance between them.
SAMPLES = 16


@pytest.mark.parametrize("method", ["dse", "expanded"])
@pytest.mark.parametrize("family,seed", CASES)
def test_reached_3d_plans_pass_the_referee(family, seed, method, tmp_path):
    scene_path = str(tmp_path / f"{family}-{seed}.scene.json")
    write_scene_dict(random_cluttered_scene3(seed, family), scene_path)
    r = hrmplan.plan_dse(scene_path, method=method, seed=seed, time_limit=120.0)
    assert r.message or r.status  # a failed plan says why
    if family == "impossible3":
        assert not r.status, "a plan through an impossible scene"
    if not r.status:
        return
    plan_path = str(tmp_path / "plan.json")
    hrmplan._core.write_plan(plan_path, r.to_plan())
    res = check_plan3(scene_path, plan_path, samples_per_link=SAMPLES)
    assert res.ok, f"{family} seed {seed} ({method}): {res.problems}"
    assert res.first_contact is None
    assert res.extra["clearance_lower_bound"] > 0
    # the planner's own clearance is conservative (never above the referee's samples)
    assert r.min_clearance <= res.min_clearance + 1e-6
