"""Thread safety from Python (issue 5, part 5): scenes, models and worlds are shareable between
threads for const use; hrmplan.plan over a ThreadPoolExecutor gives the plans of one-by-one
planning bit for bit (iteration limits, not the clock, end these runs), and concurrent queries
on one shared CollisionWorld3 / Hrm equal the sequential ones."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import hrmplan

L = 128.5
# Only iteration limits end these runs (the clock, with 4 threads on a loaded machine, would not be
# reproducible): the reference planner gets a far time limit as well.
# (optimize_moves: run moves and all, but not the cavity's whole 5000-move budget; the test is
# about threads, and .ci/test runs it beside busy processes too)
DETERMINISTIC = dict(time_limit=600.0, reference_time_limit=600.0, max_iterations=20000, optimize_moves=600)


def jobs():
    out = []
    for name in hrmplan.bundled_scenes(dimension=2):
        scene = hrmplan.bundled_scene(name)  # one Scene object shared by all its jobs
        for method in ("dse", "expanded"):
            for seed in (1, 2):
                out.append((scene, method, seed))
    return out


def run(job):
    scene, method, seed = job
    return hrmplan.plan(scene, method=method, seed=seed, frames=False, **DETERMINISTIC)


def test_plan_in_a_thread_pool_equals_one_by_one():
    js = jobs()
    serial = [run(j) for j in js]
    assert sum(bool(p.status) for p in serial) >= 4
    with ThreadPoolExecutor(max_workers=4) as ex:
        for _ in range(2):
            par = list(ex.map(run, js))
            for a, b in zip(serial, par):
                assert a.status == b.status and a.message == b.message
                assert a.stats.iterations == b.stats.iterations
                np.testing.assert_array_equal(a.path, b.path)  # bitwise


def test_shared_collision_world_queries_in_threads():
    rng = np.random.default_rng(7)
    spheres = np.hstack([rng.uniform(-800, 1500, (60, 3)), rng.uniform(20, 80, (60, 1))])
    cylinders = np.hstack([rng.uniform(-800, 1500, (30, 3)), rng.normal(size=(30, 3)), rng.uniform(15, 60, (30, 1)),
                           np.full((30, 1), 150.0)])
    world = hrmplan.CollisionWorld3(spheres=spheres, cylinders=cylinders)
    corners = []
    for _ in range(48):
        g = rng.uniform(-300, 1100, 3)
        a, b = rng.uniform(0, 1.4), rng.uniform(-3, 3)
        w = np.array([np.cos(a), np.sin(a) * np.cos(b), np.sin(a) * np.sin(b)])
        corners.append(hrmplan.CornerVolume3(g - [140.0, 0, 0], g, g + 140.0 * w, L, 25.0))

    def q(c):
        d = world.distances(c)
        n = world.nearest(c)
        return d["distance"], d["on_body"], n.distance, n.index, world.collides(c)

    seq = [q(c) for c in corners]
    with ThreadPoolExecutor(max_workers=4) as ex:
        par = list(ex.map(q, corners))
    for a, b in zip(seq, par):
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        assert a[2:] == b[2:]


def test_shared_model_batch_kinematics_in_threads():
    arm = hrmplan.Hrm.paper()
    Q = np.random.default_rng(3).uniform(-1.2, 1.2, (4, 5000, 16))
    seq = [(arm.backbone(q), arm.cable_lengths(q)) for q in Q]
    with ThreadPoolExecutor(max_workers=4) as ex:
        par = list(ex.map(lambda q: (arm.backbone(q), arm.cable_lengths(q)), Q))
    for (a, b), (c, d) in zip(seq, par):
        np.testing.assert_array_equal(a, c)
        np.testing.assert_array_equal(b, d)
