"""The 3-D tip reference path (hrmplan.plan_reference3) checked by the independent numpy
checker's exact segment distances (hrmplan.check3), and CollisionWorld3.nearest_point."""

import math
import pathlib

import numpy as np
import pytest

import hrmplan
from hrmplan import check3 as c3

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
SCENE3 = DATA / "strut-gate.scene.json"
L = 128.5


def segment_distances(scene3: c3.Scene3, a, b):
    """Smallest distance from each segment [a_i, b_i] to the scene's obstacles (check3's own code)."""
    d = np.full(len(a), np.inf)
    for o in scene3.obstacles:
        kind = o[0]
        if kind == "sphere":
            d = np.minimum(d, c3.segment_sphere_clearance(a, b, o[1], o[2]))
        elif kind == "cylinder":
            d = np.minimum(d, c3.segment_cylinder_distance(a, b, o[1], o[2], o[3], o[4], 1e-6))
        elif kind == "box":
            d = np.minimum(d, c3.segment_box_distance(a, b, o[1], o[2], o[3], 1e-6))
        else:
            d = np.minimum(d, c3.segment_mesh_distance(a, b, o[1]))
    return d


def test_strut_gate_reference_is_clear_and_keeps_the_base_plane_rule():
    scene = hrmplan.read_scene(SCENE3)
    world = hrmplan.CollisionWorld3(scene)
    r = hrmplan.plan_reference3(scene, world, seed=2)
    assert r.found, r.message
    w = r.waypoints
    assert w.shape[1] == 3 and w.shape[0] >= 2
    ref = c3.read_scene3(SCENE3)
    assert np.array_equal(w[0], ref.start[-1])
    assert np.linalg.norm(w[-1] - ref.target) <= ref.tolerance
    # The tip ball clear along every segment (first one: it may start where the robot is).
    d = segment_distances(ref, w[:-1], w[1:])
    assert np.all(d[1:] >= r.tip_radius - 1e-6), d.min()
    assert d[0] >= min(r.tip_radius, ref.half_width) - 1e-6
    assert r.min_distance == pytest.approx(d.min(), abs=1e-3 * L)
    # The base-plane rule: on the plane up to floor_arc, then at most 0.9 links L.
    seg = np.linalg.norm(np.diff(w, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    assert r.length == pytest.approx(s[-1])
    on = s <= r.floor_arc * (1 - 1e-12)
    assert np.all(np.abs(w[on, 2] - ref.z0) <= 1e-6 * L)
    assert r.length - r.floor_arc <= 0.9 * ref.links * L + 1e-9
    assert r.floor_arc == pytest.approx(hrmplan.reference_floor_arc(w, ref.z0, 1e-6 * L))
    assert 0 < r.floor_arc < r.length
    # Same seed, same path; the world is optional (built from the scene).
    r2 = hrmplan.plan_reference3(scene, seed=2)
    assert np.array_equal(r2.waypoints, w)


def test_unreachable_targets_say_why():
    scene = hrmplan.read_scene(SCENE3)
    world = hrmplan.CollisionWorld3(scene)
    scene.target = np.array([-827.8, 3374.8, 2416.4])  # 2600 above the plane
    r = hrmplan.plan_reference3(scene, world)
    assert not r.found
    assert r.message.startswith("the base-plane rule makes the target unreachable")


def test_nearest_point_matches_the_checker():
    scene = hrmplan.read_scene(SCENE3)
    world = hrmplan.CollisionWorld3(scene)
    ref = c3.read_scene3(SCENE3)
    rng = np.random.default_rng(5)
    p = ref.start[-1] + rng.uniform(-600, 600, size=(200, 3))
    got = world.nearest_point(p)
    want = segment_distances(ref, p, p)  # zero-length segments: point distances
    assert got["distance"].shape == (200,)
    np.testing.assert_allclose(got["distance"], want, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(got["on_obstacle"] - p, axis=1), np.abs(got["distance"]), atol=1e-9)
    cut = world.nearest_point(p, cutoff=50.0)
    far = want >= 50.0
    assert np.all(np.isinf(cut["distance"][far])) and np.all(cut["index"][far] == -1)
    np.testing.assert_allclose(cut["distance"][~far], want[~far], atol=1e-6)
    with pytest.raises(Exception):
        world.nearest_point(np.zeros((3, 2)))


def test_psabc_budget_is_a_count_the_caller_can_lift():
    """max_iterations beyond the automatic budget needs max_evaluations (0: unbounded), never silently."""
    scene = hrmplan.read_scene(SCENE3)
    world = hrmplan.CollisionWorld3(scene)
    auto = hrmplan.plan_reference3(scene, world, seed=2, max_iterations=30)
    assert auto.found and auto.evaluations <= 336 and auto.iterations == (336 - 16) // 16
    free = hrmplan.plan_reference3(scene, world, seed=2, max_iterations=30, max_evaluations=0)
    assert free.found and free.iterations == 30 and free.evaluations == 16 * 31
    capped = hrmplan.plan_reference3(scene, world, seed=2, max_iterations=30, max_evaluations=16 * 6)
    assert capped.iterations == 5
