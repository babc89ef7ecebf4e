"""The DSE planner from Python: hrmplan.plan / plan_file / plan_dse, the bundled scenes, the
``hrmplan plan`` command, every reached plan re-checked by the independent checker."""

from __future__ import annotations

import json
import math
import os
import threading
import time

import numpy as np
import pytest

import hrmplan
from hrmplan import cli
from hrmplan.scenes import SCENE_BUILDERS

# name -> (DSE reaches, expanded reaches)
EXPECTED = {
    "cavity": (True, False),
    "l_corner": (True, True),
    "s_bend": (True, True),
    "zigzag": (True, False),
    "impossible_gap": (False, False),
}


def test_bundled_scene_accessors():
    assert hrmplan.bundled_scenes(dimension=2) == list(EXPECTED)
    for name in hrmplan.bundled_scenes(dimension=2):
        path = hrmplan.bundled_scene_path(name)
        assert os.path.isfile(path)
        scene = hrmplan.bundled_scene(name)
        assert scene.robot.links == 8
    with pytest.raises(ValueError, match="unknown name 'nope'"):
        hrmplan.bundled_scene("nope")


def test_bundled_files_match_their_builders():
    # The committed JSON is exactly what the builders make (regenerate with python -m hrmplan.scenes).
    for name, build in SCENE_BUILDERS.items():
        with open(hrmplan.bundled_scene_path(name), encoding="utf-8") as f:
            assert json.load(f) == json.loads(json.dumps(build())), name


def test_cavity_looks_like_the_paper():
    d = hrmplan.scenes.bundled_scene_dict("cavity")
    arcs = [w for w in d["walls"] if w["type"] == "arc"]
    assert sorted(a["radius"] for a in arcs) == [1000.0, 1500.0]  # 500 mm apart
    circles = [o for o in d["obstacles"] if o["type"] == "circle"]
    assert len(circles) >= 18 and all(c["radius"] == 60.0 for c in circles)
    # In every radial gate the widest gap (between circles or a circle and a wall) lets the 50 mm
    # link through but is far below the 2 x 89.25 mm that the expanded method needs.
    e = hrmplan.max_expanded_size(hrmplan.bundled_scene("cavity").robot)
    assert e == pytest.approx(89.25)
    gates: dict[float, list[float]] = {}
    for c in circles:
        x, y = c["center"]
        gates.setdefault(round(math.degrees(math.atan2(y, x)), 3), []).append(math.hypot(x, y))
    full = [sorted(r) for r in gates.values() if len(r) == 3]
    assert len(full) == 6
    for radii in full:
        edges = [1000.0] + [v for r in radii for v in (r - 60.0, r + 60.0)] + [1500.0]
        gaps = [edges[i + 1] - edges[i] for i in range(0, len(edges), 2)]
        assert min(gaps) > 5.0 and 2 * 25.0 + 50.0 < max(gaps) < 2 * e - 50.0


@pytest.mark.parametrize("name", list(EXPECTED))
@pytest.mark.parametrize("method", ["dse", "expanded"])
def test_bundled_scene_planned_and_checked(name, method):
    scene = hrmplan.bundled_scene(name)
    plan = hrmplan.plan(scene, method=method, seed=1, time_limit=5.0)
    want = EXPECTED[name][0 if method == "dse" else 1]
    assert bool(plan.status) is want, plan.message
    result = hrmplan.check_plan(scene, plan)
    if want:
        assert result.ok, result.problems
        assert result.first_contact is None
        assert result.min_clearance > 0
        assert result.max_joint_angle <= scene.robot.joint_limit + 1e-9
        # The planner's own estimate is conservative (the checker samples, so it can only be higher).
        assert plan.stats.min_clearance <= result.min_clearance + 1e-6
        assert len(plan.frames) > 2
        q = np.array([f.arm_joints for f in plan.frames])
        j = np.array([f.joints for f in plan.frames])
        assert q.shape == (len(plan.frames), 16)
        np.testing.assert_allclose(np.abs(q).sum(axis=1), np.abs(j).sum(axis=1), atol=1e-12)
    else:
        assert plan.message
        assert str(plan.status) == "failed"


def test_same_seed_same_plan():
    scene = hrmplan.bundled_scene("cavity")
    a = hrmplan.plan(scene, seed=3, time_limit=5.0)
    b = hrmplan.plan(scene, seed=3, time_limit=5.0)
    assert str(a.status) == str(b.status) == "reached"
    np.testing.assert_array_equal(a.path, b.path)
    assert a.stats.iterations == b.stats.iterations


def test_impossible_scene_fails_within_its_time_limit():
    scene = hrmplan.bundled_scene("impossible_gap")
    t0 = time.perf_counter()
    plan = hrmplan.plan(scene, time_limit=0.5)
    elapsed = time.perf_counter() - t0
    assert not plan.status
    assert elapsed < 2.5  # the limit, loosely (shared machine)
    assert "no reference path" in plan.message


def test_time_limit_is_reported():
    # A straight-line reference through the cavity's gates: the local planner has to work hard,
    # and with a tiny budget it stops with the reason "time limit".
    scene = hrmplan.bundled_scene("cavity")
    scene.reference = np.array([scene.start_backbone[-1], scene.target])
    plan = hrmplan.plan(scene, time_limit=1e-4, max_iterations=10**8)
    assert not plan.status
    assert plan.message.startswith("time limit")


def test_plan_dse_result_and_gil_release():
    scene = hrmplan.bundled_scene("l_corner")
    r = hrmplan.plan_dse(scene, seed=0)
    assert r and r.method == "dse" and r.iterations > 0
    assert r.path.shape[1] == 2 and r.path.shape[0] > scene.robot.links + 1
    np.testing.assert_array_equal(r.path[: scene.robot.links + 1], scene.start_backbone)
    p = r.to_plan(frame_step=10.0, arm_joints=False)
    assert p.frames[0].arm_joints is None and len(p.frames) > 100
    # Planning in threads works and gives the same chains (the GIL is released while planning).
    out = [None] * 3

    def work(i):
        out[i] = hrmplan.plan_dse(scene, seed=0).path

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, r.path)


def test_bad_arguments_are_named():
    scene = hrmplan.bundled_scene("l_corner")
    with pytest.raises(hrmplan.InvalidArgument, match="method"):
        hrmplan.plan(scene, method="astar")
    with pytest.raises(hrmplan.InvalidArgument, match="time_limit"):
        hrmplan.plan(scene, time_limit=-1.0)
    with pytest.raises(hrmplan.InvalidArgument, match="delta_theta"):
        hrmplan.plan(scene, delta_theta=0.0)
    with pytest.raises(hrmplan.InvalidArgument, match="scene"):
        hrmplan.plan(42)


def test_plan_file_and_cli_agree(tmp_path, capsys):
    scene_path = hrmplan.bundled_scene_path("cavity")
    api = hrmplan.plan(scene_path, seed=2, time_limit=5.0)
    out_api = tmp_path / "api.plan.json"
    hrmplan.plan_file(scene_path, out_api, seed=2, time_limit=5.0)
    out_cli = tmp_path / "cli.plan.json"
    code = cli.main(["plan", scene_path, "-o", str(out_cli), "--seed", "2", "--time-limit", "5"])
    assert code == 0
    assert "REACHED" in capsys.readouterr().out
    a = hrmplan.read_plan(str(out_api))
    c = hrmplan.read_plan(str(out_cli))
    np.testing.assert_array_equal(a.path, c.path)
    np.testing.assert_array_equal(a.path, api.path)
    # The written plan passes the checker from the command line too.
    assert cli.main(["check", scene_path, str(out_cli)]) == 0


def test_cli_failed_plan_is_written_with_exit_1(tmp_path, capsys):
    out = tmp_path / "cavity-expanded.plan.json"
    code = cli.main(["plan", hrmplan.bundled_scene_path("cavity"), "-o", str(out), "--method", "expanded"])
    assert code == 1
    assert "FAILED" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["status"] == "failed" and "expanded size 89.25" in doc["message"]


@pytest.mark.parametrize("edit, key", [
    (lambda d: d["obstacles"][0].__setitem__("radius", -5), "obstacles[0].radius"),
    (lambda d: d.__setitem__("target", [1.0, "x"]), "target[1]"),
    (lambda d: d["start"]["backbone"].pop(), "start"),
    (lambda d: d["start"]["backbone"][3].__setitem__(0, d["start"]["backbone"][3][0] + 7.0), "start.backbone"),
    (lambda d: d.pop("format"), "format"),
])
def test_cli_malformed_scene_exit_2_names_the_key(tmp_path, capsys, edit, key):
    d = hrmplan.scenes.bundled_scene_dict("l_corner")
    edit(d)
    bad = tmp_path / "bad.scene.json"
    bad.write_text(json.dumps(d))
    out = tmp_path / "out.plan.json"
    code = cli.main(["plan", str(bad), "-o", str(out)])
    assert code == 2
    assert key in capsys.readouterr().err
    assert not out.exists()


def test_cli_non_finite_and_unreadable_exit_2(tmp_path, capsys):
    bad = tmp_path / "nan.scene.json"
    bad.write_text(hrmplan.format_scene(hrmplan.bundled_scene("l_corner")).replace('"tolerance": 5', '"tolerance": NaN', 1))
    out = tmp_path / "o.json"
    assert cli.main(["plan", str(bad), "-o", str(out)]) == 2
    assert cli.main(["plan", str(tmp_path / "missing.json"), "-o", str(out)]) == 2
    assert cli.main(["plan", hrmplan.bundled_scene_path("l_corner"), "-o", str(out), "--time-limit", "nan"]) == 2
    assert not out.exists()
    capsys.readouterr()


def _corner_scene(pillar):
    """Straight start along +x ending at the origin, a 90-degree left turn at (L, 0)."""
    L = 128.5
    d = {
        "format": "hrmplan-scene/1", "units": "mm",
        "robot": {"links": 8, "link_length": L, "half_width": 25.0, "joint_limit": math.pi / 2},
        "start": {"backbone": [[-(8 - k) * L, 0.0] for k in range(9)]},
        "target": [L, 4 * L], "tolerance": 5.0,
        "obstacles": [{"type": "circle", "center": pillar, "radius": 8.0}], "walls": [],
    }
    path = [[-(8 - k) * L, 0.0] for k in range(9)] + [[L, 0.0]] + [[L, k * L] for k in range(1, 5)]
    return d, np.array(path, dtype=float)


def test_corner_cut_missed_by_node_configurations_is_caught(tmp_path):
    # A thin pillar inside the corner at 60 mm from the corner node on the bisector: every node
    # configuration (links lying on the path segments) keeps > 25 mm from it, but the sliding links
    # cut the corner by up to (L/2) tan 45 + d_w = 89.25 mm.
    L = 128.5
    pillar = [L - 60 / math.sqrt(2), 60 / math.sqrt(2)]
    d, path = _corner_scene(pillar)
    scene = hrmplan.parse_scene(json.dumps(d))
    # Node configurations are clear ...
    for k in range(path.shape[0] - 1):
        a, b = path[k], path[k + 1]
        t = np.clip(np.dot(np.array(pillar) - a, b - a) / np.dot(b - a, b - a), 0, 1)
        assert np.linalg.norm(a + t * (b - a) - pillar) - 8.0 - 25.0 > 5.0
    plan = hrmplan.Plan()
    plan.status = "reached"
    plan.robot = scene.robot
    plan.path = path
    result = hrmplan.check_plan(scene, plan)
    assert not result.ok and result.first_contact is not None  # ... the motion is not
    # The planner does not make that mistake: it plans around the pillar, and the checker agrees.
    planned = hrmplan.plan(scene, time_limit=5.0)
    assert planned.status, planned.message
    assert hrmplan.check_plan(scene, planned).ok
    # The command line says the same (exit 1 for the cut-through plan).
    sp, pp = tmp_path / "c.scene.json", tmp_path / "c.plan.json"
    sp.write_text(json.dumps(d))
    hrmplan.write_plan(str(pp), plan)
    assert cli.main(["check", str(sp), str(pp)]) == 1
