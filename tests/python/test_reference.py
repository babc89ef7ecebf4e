"""hrmplan.plan_reference and hrmplan.predict_nodes from Python (numpy in, numpy out).

Scenes are built here with numpy, like tests/cpp/support/reference_scenes.hpp; every path is
re-checked with shapely (an independent geometry library): the tip disc, buffered along the
path, must not touch any obstacle or wall.
"""

import time

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

import hrmplan

DEG = np.pi / 180
L = 128.5
R_TIP = 25.0 + 0.02 * L


def backbone(tip, heading, links=8):
    u = np.array([np.cos(heading), np.sin(heading)])
    return np.array([np.asarray(tip, float) - (links - k) * L * u for k in range(links + 1)])


GATES = [(78, [1070, 1310, 1435]), (60, [1070, 1200, 1330]), (42, [1070, 1200, 1435]), (24, [1170, 1300, 1430])]


def cavity():
    circles = np.array([[r * np.cos(a * DEG), r * np.sin(a * DEG), 60.0] for a, rs in GATES for r in rs])
    arcs = np.array([[0, 0, 1000, -10 * DEG, 90 * DEG], [0, 0, 1500, -10 * DEG, 90 * DEG]])
    c, s = np.cos(-10 * DEG), np.sin(-10 * DEG)
    return dict(
        start=backbone((-20, 1250), 0.0),
        target=np.array([1250 * np.cos(8 * DEG), 1250 * np.sin(8 * DEG)]),
        circles=circles,
        arcs=arcs,
        polylines=[np.array([[990 * c, 990 * s], [1510 * c, 1510 * s]])],
    )


def l_corner():
    return dict(
        start=backbone((0, 0), 0.0),
        target=np.array([1125.0, 900.0]),
        polygons=[np.array([[1190, -120], [1245, -120], [1245, -65], [1190, -65.0]])],
        polylines=[
            np.array([[-1200, -125], [1250, -125], [1250, 1100.0]]),
            np.array([[-1200, 125], [1000, 125], [1000, 1100.0]]),
        ],
    )


def shapes(scene):
    out = [Point(c[:2]).buffer(c[2], quad_segs=256) for c in scene.get("circles", [])]
    out += [Polygon(p) for p in scene.get("polygons", [])]
    for a in scene.get("arcs", []):
        t = np.linspace(a[3], a[4], 4000)
        out.append(LineString(np.c_[a[0] + a[2] * np.cos(t), a[1] + a[2] * np.sin(t)]))
    out += [LineString(p) for p in scene.get("polylines", [])]
    return out


def check_path(scene, res):
    assert res.found, res.message
    w = res.waypoints
    assert w.ndim == 2 and w.shape[1] == 2 and w.dtype == np.float64
    np.testing.assert_array_equal(w[0], scene["start"][-1])
    assert np.linalg.norm(w[-1] - scene["target"]) <= 5.0
    u = scene["start"][-1] - scene["start"][-2]
    d = w[1] - w[0]
    assert np.dot(u, d) / np.linalg.norm(u) / np.linalg.norm(d) == pytest.approx(1.0, abs=1e-12)
    path = LineString(w)
    dist = min(path.distance(s) for s in shapes(scene))
    # shapely's circles are 1024-gons (inscribed, error < 0.01) and arcs 4000-point polylines.
    assert dist >= R_TIP - 0.05
    assert dist == pytest.approx(res.min_distance, abs=0.05)
    assert res.length == pytest.approx(path.length, rel=1e-12)


@pytest.mark.parametrize("make", [cavity, l_corner])
@pytest.mark.parametrize("method", ["grid", "auto", "psabc"])
def test_paths_are_clear_for_the_tip_disc(make, method):
    scene = make()
    res = hrmplan.plan_reference(**scene, method=method, seed=5, time_limit=5.0)
    check_path(scene, res)
    assert res.tip_radius == pytest.approx(R_TIP)
    if method != "grid":
        assert res.cost <= res.grid_cost
    assert bool(res) and "ReferenceResult(found=True" in repr(res)


def test_same_seed_same_path_other_seed_valid():
    scene = cavity()
    a = hrmplan.plan_reference(**scene, seed=11, time_limit=5.0)
    b = hrmplan.plan_reference(**scene, seed=11, time_limit=5.0)
    c = hrmplan.plan_reference(**scene, seed=12, time_limit=5.0)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    check_path(scene, c)
    assert a.cost <= a.grid_cost and c.cost <= c.grid_cost
    # The C++ cost of the returned path is the reported cost.
    cost = hrmplan.evaluate_reference_path(a.waypoints, scene["start"], scene["target"], circles=scene["circles"],
                                           arcs=scene["arcs"], polylines=scene["polylines"])
    assert cost.feasible and cost.total == pytest.approx(a.cost, rel=1e-12)


def test_blocked_cavity_fails_promptly_with_a_reason():
    scene = cavity()
    c, s = np.cos(51 * DEG), np.sin(51 * DEG)
    scene["polylines"].append(np.array([[990 * c, 990 * s], [1510 * c, 1510 * s]]))
    res = hrmplan.plan_reference(**scene)  # the outcome: with the default budget, never reached
    assert not res.found and not res
    assert res.waypoints.shape == (0, 2)
    assert "no corridor wide enough for the tip disc" in res.message
    t0 = time.perf_counter()  # the limit, with a margin for a loaded machine
    assert not hrmplan.plan_reference(**scene, time_limit=0.25).found
    assert time.perf_counter() - t0 < 0.25 + 0.2


def test_target_inside_an_obstacle():
    scene = cavity()
    scene["target"] = scene["circles"][7, :2].copy()
    res = hrmplan.plan_reference(**scene)
    assert not res.found
    assert "lies inside obstacles[7] (circle)" in res.message


def test_bad_inputs_name_the_argument():
    scene = l_corner()
    with pytest.raises(hrmplan.InvalidArgument, match=r"start: expected an array of shape \(N, 2\)"):
        hrmplan.plan_reference(scene["start"][:, :1], scene["target"])
    with pytest.raises(hrmplan.InvalidArgument, match=r"target: expected an array of shape \(2,\), got \(3,\)"):
        hrmplan.plan_reference(scene["start"], np.zeros(3))
    with pytest.raises(hrmplan.InvalidArgument, match=r"circles: expected an array of shape \(N, 3\)"):
        hrmplan.plan_reference(scene["start"], scene["target"], circles=np.zeros((2, 2)))
    with pytest.raises(hrmplan.InvalidArgument, match=r"start.backbone\[2\]"):
        bent = scene["start"].copy()
        bent[2, 1] += 3.0
        hrmplan.plan_reference(bent, scene["target"])
    with pytest.raises(hrmplan.InvalidArgument, match=r"method"):
        hrmplan.plan_reference(scene["start"], scene["target"], method="astar")
    with pytest.raises(ValueError, match=r"polygons\[0\]"):
        hrmplan.plan_reference(scene["start"], scene["target"], polygons=[np.zeros((2, 2))])


def test_prediction_nodes_are_link_length_apart_on_the_reference():
    rng = np.random.default_rng(3)
    for _ in range(20):
        heading = np.cumsum(rng.uniform(-1.5, 1.5, 7))
        seg = rng.uniform(0.3, 3.0, 7)[:, None] * L * np.c_[np.cos(heading), np.sin(heading)]
        ref = np.vstack([np.zeros(2), np.cumsum(seg, axis=0)])
        p = hrmplan.predict_nodes(ref, ref[0], ref[-1], L, 5)
        assert p and p.status in ("ok", "reached_end")
        chain = np.vstack([ref[0], p.nodes])
        gaps = np.linalg.norm(np.diff(chain, axis=0), axis=1)
        full = gaps if p.status == "ok" else gaps[:-1]
        np.testing.assert_allclose(full, L, rtol=1e-9)
        assert np.all(np.diff(np.r_[0.0, p.s]) > 0)
        line = LineString(ref)
        assert max(line.distance(Point(q)) for q in p.nodes) < 1e-9 * L
        for q, s in zip(p.nodes, p.s):
            assert line.line_locate_point(Point(q)) == pytest.approx(s, abs=1e-6 * L)


def test_prediction_end_and_status():
    ref = np.array([[0, 0], [2, 0], [2, 1.5]])
    p = hrmplan.predict_nodes(ref, np.array([0.0, 0.0]), ref[-1], 1.0, 5)
    assert p.status == "reached_end" and len(p) == 4
    np.testing.assert_array_equal(p.nodes[-1], ref[-1])
    p = hrmplan.predict_nodes(ref, ref[-1], ref[-1], 1.0, 2)
    assert p.status == "at_end" and not p and p.nodes.shape == (0, 2)
    p = hrmplan.predict_nodes(ref, np.array([1.0, -3.0]), ref[-1], 1.0, 2, s_previous=1.0)
    assert p.status == "no_intersection" and "no point of the reference" in p.message
    hairpin = np.array([[0, 0], [3, 0], [3, 0.8], [0, 0.8]])
    a = hrmplan.predict_nodes(hairpin, np.array([1.0, 0]), hairpin[-1], 1.0, 1)
    b = hrmplan.predict_nodes(hairpin, np.array([1.0, 0]), hairpin[-1], 1.0, 1, rule="nearest_target")
    np.testing.assert_allclose(a.nodes[0], [2, 0], atol=1e-15)
    np.testing.assert_allclose(b.nodes[0], [0.4, 0.8], atol=1e-12)
    with pytest.raises(hrmplan.InvalidArgument, match="count"):
        hrmplan.predict_nodes(ref, ref[0], ref[-1], 1.0, 0)
    with pytest.raises(hrmplan.InvalidArgument, match=r"reference: expected an array of shape \(N, 2\)"):
        hrmplan.predict_nodes(ref.ravel(), ref[0], ref[-1], 1.0, 1)


def test_project_onto_polyline():
    s, q, d, k = hrmplan.project_onto_polyline(np.array([[0, 0], [2, 0], [2, 2.0]]), np.array([3.0, 1.0]))
    assert s == pytest.approx(3.0) and d == pytest.approx(1.0) and k == 1
    np.testing.assert_allclose(q, [2, 1])
    assert shapely.__version__  # shapely is the independent checker of this file


def test_a_scene_object_plans_as_its_arrays():
    # plan_reference(scene) (read_scene / parse_scene) is plan_reference on the scene's arrays.
    d = hrmplan.scenes.bundled_scene_dict("l_corner")
    scene = hrmplan.read_scene(hrmplan.scenes.bundled_scene_path("l_corner"))
    a = hrmplan.plan_reference(scene, seed=3, time_limit=600.0)
    b = hrmplan.plan_reference(
        np.array(d["start"]["backbone"]), np.array(d["target"]),
        circles=np.array([[*o["center"], o["radius"]] for o in d["obstacles"]]),
        polylines=[np.array(w["points"], float) for w in d["walls"]],
        link_length=d["robot"]["link_length"], half_width=d["robot"]["half_width"],
        joint_limit=d["robot"]["joint_limit"], tolerance=d["tolerance"], seed=3, time_limit=600.0)
    assert a.found and b.found
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    assert a.cost == b.cost and a.method == b.method
    assert hrmplan.plan_reference_path(scene, method="grid", time_limit=600.0).method == "grid"
    with pytest.raises(hrmplan.InvalidArgument, match="method"):
        hrmplan.plan_reference(scene, method="fast")
