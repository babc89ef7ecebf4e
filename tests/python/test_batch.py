"""Many scenes at once (issue 11 item 4): ``hrmplan batch`` / ``hrmplan.batch.run_batch`` plans and
checks every scene, writes one plan per scene and a summary table, resumes where it stopped, and
gives the same results on one process, several, or a local Ray instance."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import hrmplan
from hrmplan import batch, cli
from hrmplan.scenes import bundled_scene_path

TIMING = ("planning_time_ms", "local_time_ms", "reference_time_ms", "verify_time_ms", "wall_s")


def without_timing(x):
    if isinstance(x, dict):
        return {k: without_timing(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [without_timing(v) for v in x]
    return x


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    d = tmp_path_factory.mktemp("scenes")
    bad = d / "bad.scene.json"
    bad.write_text('{"format": "hrmplan-scene/1", "robot": {"links": 1}}')
    # Two scenes with the same file name in different folders get distinct outputs.
    other = d / "sub"
    other.mkdir()
    twin = other / "l_corner.scene.json"
    twin.write_text(Path(bundled_scene_path("l_corner")).read_text())
    return [bundled_scene_path("l_corner"), bundled_scene_path("impossible_gap"), str(bad),
            bundled_scene_path("pipe3d"), str(twin)]


@pytest.fixture(scope="module")
def two_jobs(scenes, tmp_path_factory):
    out = tmp_path_factory.mktemp("batch2")
    return out, batch.run_batch(scenes, out, jobs=2)


def test_rows_plans_and_summary(scenes, two_jobs):
    out, rows = two_jobs
    assert [r["scene"] for r in rows] == scenes
    assert [r["status"] for r in rows] == ["reached", "failed", "error", "reached", "reached"]
    assert [r["plan"] for r in rows] == ["l_corner.plan.json", "impossible_gap.plan.json", None, "pipe3d.plan.json",
                                         "l_corner-2.plan.json"]
    # Reached plans are checked by the referee; failed ones say why; a bad scene names its error.
    for r in rows:
        if r["status"] == "reached":
            assert r["check"] == "valid" and r["check_min_clearance"] > 0 and r["min_clearance"] > 0, r
            assert r["nodes"] > 0 and r["iterations"] > 0
        else:
            assert r["check"] is None and r["message"]
    assert "no reference path" in rows[1]["message"]
    assert "bad.scene.json" in rows[2]["message"] and "robot" in rows[2]["message"]
    # The plan written is the plan `hrmplan plan` makes (same options), timing aside.
    written = json.loads((out / "l_corner.plan.json").read_text())
    direct = json.loads(hrmplan.format_plan(hrmplan.plan(bundled_scene_path("l_corner"), seed=0)))
    assert without_timing(written) == without_timing(direct)
    assert len(json.loads((out / "pipe3d.plan.json").read_text())["path"][0]) == 3  # a 3-D plan
    # summary.csv and summary.json hold the same rows.
    with open(out / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == batch.COLUMNS
    assert [t["status"] for t in table] == [r["status"] for r in rows]
    assert [t["check"] for t in table] == [r["check"] or "" for r in rows]
    assert json.loads((out / "summary.json").read_text()) == rows


def test_one_process_gives_the_same_results(scenes, two_jobs, tmp_path):
    _, rows2 = two_jobs
    rows1 = batch.run_batch(scenes, tmp_path, jobs=1)
    assert without_timing(rows1) == without_timing(rows2)


def test_resume_plans_only_what_is_missing(scenes, tmp_path, monkeypatch):
    planned = []
    real = batch.plan_and_check

    def counting(scene, options):
        planned.append(scene)
        return real(scene, options)

    monkeypatch.setattr(batch, "plan_and_check", counting)
    first = batch.run_batch(scenes[:2], tmp_path, jobs=1)
    assert planned == scenes[:2]
    # Everything done: nothing is planned again, the same rows come back.
    planned.clear()
    seen = []
    again = batch.run_batch(scenes[:2], tmp_path, jobs=1, progress=lambda r, done, total: seen.append((done, total)))
    assert planned == [] and again == first and seen == [(2, 2), (2, 2)]
    # A lost record (a stop before it was written) or a lost plan: that scene only.
    (tmp_path / "impossible_gap.result.json").unlink()
    (tmp_path / "l_corner.plan.json").unlink()
    batch.run_batch(scenes[:2], tmp_path, jobs=1)
    assert planned == scenes[:2]
    # Other options: planned again.
    planned.clear()
    batch.run_batch(scenes[:1], tmp_path, batch.BatchOptions(seed=3), jobs=1)
    assert planned == scenes[:1]


def test_cli_table_exit_codes_and_bad_options(scenes, tmp_path, capsys):
    assert cli.main(["batch", scenes[0], scenes[1], "-o", str(tmp_path / "a"), "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "l_corner.scene.json" in out and "reached" in out and "valid" in out and "1 reached, 1 failed" in out
    # A scene that cannot be read: exit 1 (the others are still planned and written).
    assert cli.main(["batch", scenes[0], scenes[2], "-o", str(tmp_path / "b"), "--jobs", "1"]) == 1
    assert (tmp_path / "b" / "l_corner.plan.json").exists()
    capsys.readouterr()
    assert cli.main(["batch", scenes[0], "-o", str(tmp_path / "c"), "--jobs", "0"]) == 2
    assert "jobs" in capsys.readouterr().err
    assert cli.main(["batch", scenes[0], "-o", str(tmp_path / "d"), "--time-limit", "-1"]) == 2
    assert "time_limit" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert cli.main(["batch", scenes[0], "-o", str(tmp_path / "file")]) == 2


def test_a_local_ray_instance_gives_the_same_results(scenes, two_jobs, tmp_path):
    pytest.importorskip("ray")  # the optional extra hrmplan[ray] (in the test extra, so CI runs this)
    _, rows2 = two_jobs
    rows = batch.run_batch(scenes, tmp_path, ray_address="local")
    assert without_timing(rows) == without_timing(rows2)
    for r in rows:
        if r["plan"]:
            assert (tmp_path / r["plan"]).exists()
