"""Bounded planning from Python (issue 5, part 4): hrmplan.plan / plan_file / plan_dse and the
``hrmplan plan`` command return a failed result with the reason (time limit, iteration limit, where
it got stuck) on impossible and huge scenes, within the time limit plus a loose slack (it proves
boundedness, not speed: CI is loaded), never raise for a plan that cannot be found; and the long
C++ calls release the GIL (a background thread keeps counting while they run)."""

from __future__ import annotations

import json
import math
import sys
import threading
import time

import numpy as np
import pytest

import hrmplan
from hrmplan import cli

L = 128.5
SLACK = 1.0  # seconds beyond the time limit: a bound on the call, not a speed target


def backbone(tip, heading, links=8):
    u = np.array([math.cos(heading), math.sin(heading)])
    return np.array([np.asarray(tip, float) - (links - k) * L * u for k in range(links + 1)])


def scene_of(d):
    d = {"format": "hrmplan-scene/1", **d}
    return hrmplan.parse_scene(json.dumps(d))


def cavity_dict():
    return hrmplan.scenes.bundled_scene_dict("cavity")


def enclosed_target_scene():
    d = cavity_dict()
    tx, ty = d["target"]
    d["obstacles"] = list(d.get("obstacles", [])) + [
        {"type": "circle", "center": [tx + 110 * math.cos(a), ty + 110 * math.sin(a)], "radius": 30.0}
        for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)]
    return scene_of(d)


def colliding_start_scene():
    d = hrmplan.scenes.bundled_scene_dict("l_corner")  # both methods find a reference there
    bb = np.asarray(d["start"]["backbone"], float)
    mid = 0.5 * (bb[3] + bb[4])
    d["obstacles"] = list(d.get("obstacles", [])) + [{"type": "circle", "center": mid.tolist(), "radius": 40.0}]
    return scene_of(d)


def huge_cluttered_dict(n=3000):
    rng = np.random.default_rng(12345)
    xy = rng.uniform(2000, 1e6 - 2000, (n, 2))
    r = rng.uniform(20, 400, n)
    return {"start": {"backbone": backbone((0, 0), 0.0).tolist()}, "target": [1e6, 1e6],
            "obstacles": [{"type": "circle", "center": c.tolist(), "radius": float(rr)} for c, rr in zip(xy, r)]}


IMPOSSIBLE = {
    "impossible_gap": (lambda: hrmplan.bundled_scene("impossible_gap"), "no reference path"),
    "enclosed_target": (enclosed_target_scene, "no reference path"),
    "colliding_start": (colliding_start_scene, "start configuration"),
}


def timed(f, *a, **k):
    t0 = time.perf_counter()
    out = f(*a, **k)
    return out, time.perf_counter() - t0


@pytest.mark.parametrize("name", list(IMPOSSIBLE))
@pytest.mark.parametrize("method", ["dse", "expanded"])
def test_impossible_scenes_fail_with_the_reason_for_every_entry_point(name, method, tmp_path):
    build, reason = IMPOSSIBLE[name]
    scene = build()
    src = tmp_path / "s.scene.json"
    hrmplan.write_scene(src, scene)
    out = tmp_path / "p.plan.json"
    # The reason, with the default budget (never reached: outcomes do not depend on the clock).
    r = hrmplan.plan_dse(scene, method=method)
    assert not r and reason in r.message, r.message
    assert r.path.shape[0] >= scene.robot.links + 1
    p = hrmplan.plan(scene, method=method)
    assert not p.status and reason in p.message
    p = hrmplan.plan_file(src, out, method=method)
    assert not p.status and reason in p.message
    assert hrmplan.read_plan(out).status == hrmplan.PlanStatus.failed
    # The limit: every entry point returns a failed plan within it, whatever the reason.
    limit = 0.5
    r, t = timed(hrmplan.plan_dse, scene, method=method, time_limit=limit)
    assert not r and t < limit + SLACK, (r.message, t)
    p, t = timed(hrmplan.plan, scene, method=method, time_limit=limit)
    assert not p.status and t < limit + SLACK
    p, t = timed(hrmplan.plan_file, src, out, method=method, time_limit=limit)
    assert not p.status and t < limit + SLACK


def test_huge_cluttered_scene_stops_at_its_time_limit(tmp_path):
    scene = scene_of(huge_cluttered_dict())
    for method in ("dse", "expanded"):
        r, t = timed(hrmplan.plan_dse, scene, method=method, time_limit=0.05, max_iterations=10**8)
        assert not r, r.message
        assert "time limit" in r.message, r.message
        assert t < 0.05 + SLACK, t
    # The reference planner alone, asked for a 1e-2 grid cell over 1e12 square units: coarsened.
    res, t = timed(hrmplan.plan_reference, start=backbone((0, 0), 0.0), target=np.array([1e6, 1e6]),
                   circles=np.array([[o.center[0], o.center[1], o.radius] for o in scene.obstacles[:500]]),
                   time_limit=0.05, grid_resolution=0.01, max_iterations=10**6)
    assert t < 0.05 + SLACK
    assert res.found or res.message


def test_max_iterations_one_gives_iteration_limit_and_where():
    scene = hrmplan.bundled_scene("cavity")
    r = hrmplan.plan_dse(scene, max_iterations=1, time_limit=30.0)
    assert not r and r.iterations == 1
    assert r.message.startswith("iteration limit: 1 candidate evaluations"), r.message
    assert "stuck at" in r.message and "% along the reference" in r.message


def test_cli_plan_is_bounded_and_writes_a_failed_plan(tmp_path, capsys):
    src = tmp_path / "huge.scene.json"
    src.write_text(json.dumps({"format": "hrmplan-scene/1", **huge_cluttered_dict(1000)}))
    out = tmp_path / "huge.plan.json"
    t0 = time.perf_counter()
    code = cli.main(["plan", str(src), "-o", str(out), "--time-limit", "0.05"])
    assert time.perf_counter() - t0 < 0.05 + SLACK + 1.0  # + reading the file
    assert code == 1
    plan = json.loads(out.read_text())
    assert plan["status"] == "failed" and "time limit" in plan["message"]
    code = cli.main(["plan", hrmplan.bundled_scene_path("cavity"), "-o", str(tmp_path / "c.plan.json"),
                     "--max-iterations", "1"])
    assert code == 1
    assert json.loads((tmp_path / "c.plan.json").read_text())["message"].startswith("iteration limit")
    capsys.readouterr()


# ------------------------------------------------------------------------------- the GIL

class Counter:
    """Counts in a background thread as fast as the GIL lets it, with a time stamp every 64 counts.
    A call that held the GIL would leave no stamp inside its middle part: CPython switches
    threads only between bytecodes (every sys.getswitchinterval(), set to 1 ms here)."""

    def __init__(self):
        self.n = 0
        self.stamps = []
        self.stop = False
        self.t = threading.Thread(target=self.run, daemon=True)

    def run(self):
        clock = time.perf_counter
        while not self.stop:
            self.n += 1
            if self.n & 63 == 0:
                self.stamps.append(clock())

    def __enter__(self):
        self.old = sys.getswitchinterval()
        sys.setswitchinterval(0.001)
        self.t.start()
        while self.n == 0:
            time.sleep(0.001)
        return self

    def __exit__(self, *exc):
        self.stop = True
        self.t.join()
        sys.setswitchinterval(self.old)


def assert_runs_during(f, min_seconds=0.03, prepare=None, attempts=3):
    """Runs f() while a thread counts; the counter must advance in the middle 60 % of the call.
    With `prepare`, the call is f(prepare(k)) (the input made outside the timed call), k doubled
    until a warm call (the second on that input: a first call can take three times as long,
    touching fresh memory) lasts min_seconds. A call that holds the GIL fails every attempt; up
    to `attempts` calls are made because beside two CPU-bound processes on 2 cores (.ci/test)
    the counter thread once got no time slice in a 0.1 s call's middle 60 ms (and a calibration
    on the cold first call once left 6 ms calls, too short for it)."""
    scale = 1
    while True:
        arg = prepare(scale) if prepare else None
        call = (lambda: f(arg)) if prepare else f
        if prepare:
            call()  # warm-up
        t0 = time.perf_counter()
        call()
        dt = time.perf_counter() - t0
        if dt > min_seconds or not prepare or scale >= 64:
            break
        scale *= 2
    assert dt > min_seconds, f"the call took {dt:.4f} s: too short to tell"
    for _ in range(attempts):
        with Counter() as c:
            t0 = time.perf_counter()
            out = call()
            t1 = time.perf_counter()
        dt = t1 - t0
        inside = [s for s in c.stamps if t0 + 0.2 * dt < s < t1 - 0.2 * dt]
        if inside:
            return out
    raise AssertionError(f"the counter did not advance during any of {attempts} calls (the last {dt:.3f} s): the GIL was held")


def test_planning_releases_the_gil():
    # A call of a few hundred ms that the time limit ends.
    scene = scene_of(huge_cluttered_dict())
    r = assert_runs_during(lambda: hrmplan.plan_dse(scene, time_limit=0.3, max_iterations=10**8), 0.2)
    assert not r
    assert_runs_during(lambda: hrmplan.plan(scene, time_limit=0.3, max_iterations=10**8), 0.2)
    assert_runs_during(lambda: hrmplan.plan_reference(
        start=backbone((0, 0), 0.0), target=np.array([1e6, 1e6]),
        circles=np.array([[o.center[0], o.center[1], o.radius] for o in scene.obstacles]),
        time_limit=0.3, max_iterations=10**6), 0.2)


def test_two_threads_plan_at_once_while_a_third_counts():
    scene = hrmplan.bundled_scene("zigzag")
    ref = hrmplan.plan_dse(scene, seed=3, time_limit=600.0, reference_time_limit=600.0, max_iterations=20000)
    results = [None, None]
    barrier = threading.Barrier(2)

    def work(i):
        barrier.wait()
        results[i] = hrmplan.plan_dse(scene, seed=3, time_limit=600.0, reference_time_limit=600.0,
                                     max_iterations=20000)

    def both():
        ts = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    assert_runs_during(both, 0.01)
    for r in results:
        assert r.status == ref.status and r.message == ref.message
        np.testing.assert_array_equal(r.path, ref.path)


def test_other_long_calls_release_the_gil(tmp_path):
    # Batch kinematics, cables, envelope batches, link sweeps, 3-D world queries and file readers:
    # one big call each (a loop of small calls would let the counter in between them).
    arm = hrmplan.Hrm.paper()
    rng = np.random.default_rng(0)

    def configurations(k):
        return rng.uniform(-1, 1, (100_000 * k, 16))

    assert_runs_during(arm.backbone, prepare=configurations)
    assert_runs_during(arm.cable_lengths, prepare=configurations)

    def chain(k):
        return hrmplan.arc_node_chain(np.array([0.0, 0.0]), 5000.0 * k, 0.0, 6.0, L)

    assert_runs_during(lambda c: hrmplan.chain_safety_envelopes(c, L, 25.0, samples=1000), prepare=chain)
    assert_runs_during(lambda c: hrmplan.link_sweep(c, 8, L, 25.0), prepare=lambda k: chain(2 * k))

    def big_file(k):
        big = tmp_path / f"big{k}.scene.json"
        big.write_text(json.dumps({"format": "hrmplan-scene/1", **huge_cluttered_dict(10000 * k)}))
        return big

    assert_runs_during(hrmplan.read_scene, prepare=big_file)

    def world_and_corner(k):
        n = 10000 * k
        spheres = np.hstack([rng.uniform(-2000, 2000, (n, 3)), rng.uniform(10, 50, (n, 1))])
        world = hrmplan.CollisionWorld3(spheres=spheres)
        return world, hrmplan.CornerVolume3([-140.0, 0, 0], [0.0, 0, 0], [100.0, 100.0, 0], L, 25.0)

    assert_runs_during(lambda wc: wc[0].distances(wc[1]), prepare=world_and_corner)


def outline_scene_file(tmp_path, n=50000):
    """The cavity with a smooth solid n-vertex outline just inside its inner wall (near the whole
    path), written as a file: what a CAD export looks like."""
    d = cavity_dict()
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    r = 985.0 + 5.0 * np.sin(40 * t)
    d["obstacles"] = list(d.get("obstacles", [])) + [
        {"type": "polygon", "points": np.column_stack([r * np.cos(t), r * np.sin(t)]).tolist()}]
    src = tmp_path / "outline.scene.json"
    src.write_text(json.dumps({"format": "hrmplan-scene/1", **d}))
    return src


@pytest.mark.parametrize("method", ["dse", "expanded"])
def test_one_time_limit_bounds_reading_and_planning_a_50000_vertex_outline(method, tmp_path):
    # A limit test (issue 11): the whole job, reading included, within 1 s; an overrun beyond
    # 10 % + 50 ms is a bug, 1.2 s leaves room for a loaded machine (bench/RESULTS.md).
    src = outline_scene_file(tmp_path)
    out = tmp_path / "p.plan.json"
    p, t = timed(hrmplan.plan_file, src, out, method=method, time_limit=1.0, max_iterations=10**8)
    assert t < 1.2, (t, p.message)
    assert p.status or p.message
    r, t = timed(hrmplan.plan_dse, str(src), method=method, time_limit=1.0, max_iterations=10**8)
    assert t < 1.2, (t, r.message)
    code, t = timed(cli.main, ["plan", str(src), "-o", str(out), "--method", method, "--time-limit", "1",
                               "--max-iterations", str(10**8)])
    assert code in (0, 1) and t < 1.2, (code, t)


SCENES3 = ["cavity3d", "pipe3d", "cavity_extruded", "impossible3d"]


@pytest.mark.parametrize("method", ["dse", "expanded"])
@pytest.mark.parametrize("name", SCENES3)
def test_one_time_limit_bounds_every_bundled_3d_scene(name, method, tmp_path):
    # A limit test (issue 11): reading the scene and its meshes, the 3-D reference and the local
    # planner within the limit, reached or failed. pipe3d's grown reference once took 9.5 s with a
    # 0.5 s limit (its shortcut read the clock every 64th extension only, and one segment proof
    # along the pipe's axis took a second of point queries). 1.1 x limit + 50 ms is the bug
    # line; the 0.25 s beyond it leaves room for a loaded machine.
    src = hrmplan.scenes.bundled_scene_path(name)
    out = tmp_path / "p.plan.json"
    for limit in (0.2, 1.0):
        p, t = timed(hrmplan.plan_file, src, out, method=method, time_limit=limit, max_iterations=10**8)
        assert t < 1.1 * limit + 0.05 + 0.25, (limit, t, p.message)
        assert p.status or p.message
