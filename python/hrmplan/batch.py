"""Many scenes at once: plan and check each scene, one plan file per scene and a summary table.

``run_batch(scenes, out_dir, ...)`` (and ``hrmplan batch SCENE... -o DIR``) plans every scene
(planar or 3-D) with the C++ planner, re-checks every reached plan with the independent referee
(``hrmplan.check.check_plan``, which dispatches 3-D plans to ``check3``), writes
``DIR/<name>.plan.json`` and a result record ``DIR/<name>.result.json`` per scene (both
atomically), then the summary of all scenes, ``DIR/summary.csv`` and ``DIR/summary.json``.

**Resume.** A scene whose result record exists and was made with the same options is not
planned again: a batch that was stopped (Ctrl-C, a lost node, a time-out of the job) is finished
by running the same command again. Changing an option (method, seed, limits, samples) re-plans.

**Where it runs.** ``jobs`` worker processes on this machine (default: every core; one process
per core, since the referee is numpy), or, with ``ray_address``, tasks on a Ray cluster (the
optional extra ``hrmplan[ray]``; ``"local"`` starts a local Ray instance). A worker returns the
plan's text and its row; this process writes every file, so a cluster's nodes need to read the
scenes (and their meshes) but never write to DIR. The results do not depend on where they ran:
each scene is planned with its own seed and iteration limits, and the time limit is a safety
stop (generous by default) that a planned scene does not reach.

A scene that cannot be read or has bad values is a row with status ``error`` and the reason (the
batch goes on); a scene that cannot be planned is a row with status ``failed`` and why.
"""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

from . import _core
# The default safety stops of one scene's planning are `hrmplan plan`'s.
from .cli import DEFAULT_TIME_LIMIT, DEFAULT_TIME_LIMIT_3D, _scene_dimension

#: Columns of summary.csv, in order (summary.json holds the same records).
COLUMNS = ["scene", "plan", "method", "status", "message", "nodes", "iterations", "planning_time_ms", "wall_s",
           "min_clearance", "check", "check_min_clearance", "check_problems"]



@dataclass(frozen=True)
class BatchOptions:
    """What every scene of a batch is planned and checked with (part of each result record, so
    that a resumed batch re-plans a scene whose options changed)."""

    method: str = "dse"
    seed: int = 0
    time_limit: float | None = None  # None: DEFAULT_TIME_LIMIT planar, DEFAULT_TIME_LIMIT_3D in 3-D
    max_iterations: int = 20000
    check: bool = True
    samples_per_link: int | None = None  # None: the referee's default

    def validate(self) -> None:
        if self.method not in ("dse", "expanded"):
            raise _core.InvalidArgument(f"[hrmplan] method: expected 'dse' or 'expanded', got {self.method!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise _core.InvalidArgument(f"[hrmplan] seed: expected an integer >= 0, got {self.seed!r}")
        if self.time_limit is not None and not (math.isfinite(self.time_limit) and self.time_limit > 0):
            raise _core.InvalidArgument(f"[hrmplan] time_limit: expected a finite number of seconds > 0, got "
                                        f"{self.time_limit!r}")
        if not isinstance(self.max_iterations, int) or self.max_iterations < 1:
            raise _core.InvalidArgument(f"[hrmplan] max_iterations: expected an integer >= 1, got "
                                        f"{self.max_iterations!r}")
        if self.samples_per_link is not None and (not isinstance(self.samples_per_link, int)
                                                  or self.samples_per_link < 1):
            raise _core.InvalidArgument(f"[hrmplan] samples_per_link: expected an integer >= 1, got "
                                        f"{self.samples_per_link!r}")


def plan_and_check(scene: str, options: BatchOptions) -> dict:
    """Plans one scene file and checks its plan. Returns {"row": the summary row (COLUMNS but
    "plan"), "plan_text": the plan file's text or None}. Never raises for a bad scene (status
    "error" with the reason). Runs in a worker process or a Ray task."""
    from .check import check_plan

    t0 = time.perf_counter()
    row = {k: None for k in COLUMNS if k != "plan"}
    row.update(scene=scene, method=options.method)
    try:
        limit = options.time_limit
        if limit is None:
            limit = DEFAULT_TIME_LIMIT_3D if _scene_dimension(scene) == 3 else DEFAULT_TIME_LIMIT
        plan = _core.plan(scene, method=options.method, seed=options.seed, time_limit=limit,
                          max_iterations=options.max_iterations)
        text = _core.format_plan(plan)
    except (ValueError, OSError) as e:  # FormatError / InvalidArgument / unreadable file
        row.update(status="error", message=str(e), wall_s=time.perf_counter() - t0)
        return {"row": row, "plan_text": None}
    st = plan.stats
    row.update(status=str(plan.status), message=plan.message, nodes=int(plan.path.shape[0]) - (plan.robot.links + 1),
               iterations=int(st.iterations), planning_time_ms=float(st.planning_time_ms),
               min_clearance=None if st.min_clearance is None else float(st.min_clearance))
    if options.check and plan.status:
        kw = {} if options.samples_per_link is None else {"samples_per_link": options.samples_per_link}
        result = check_plan(scene, json.loads(text), **kw)
        row.update(check="valid" if result.ok else "INVALID", check_min_clearance=float(result.min_clearance),
                   check_problems="; ".join(result.problems))
    row["wall_s"] = time.perf_counter() - t0
    return {"row": row, "plan_text": text}


def _output_names(scenes: Sequence[str]) -> list[str]:
    """One output name per scene: the file name less .scene.json / .json, made unique in order."""
    names, seen = [], {}
    for s in scenes:
        base = os.path.basename(s)
        for suffix in (".scene.json", ".json"):
            if base.endswith(suffix):
                base = base[: -len(suffix)]
                break
        n = seen.get(base, 0) + 1
        seen[base] = n
        names.append(base if n == 1 else f"{base}-{n}")
    return names


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _load_record(path: Path, scene: str, options: BatchOptions) -> dict | None:
    """The row of a finished scene, or None when it must be planned (none yet, other options,
    unreadable record, or its plan file missing)."""
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(rec, dict) or rec.get("scene") != scene or rec.get("options") != asdict(options):
        return None
    row = rec.get("row")
    if not isinstance(row, dict) or (row.get("plan") and not (path.parent / row["plan"]).exists()):
        return None
    return row


def run_batch(scenes: Iterable[str], out_dir: str | os.PathLike, options: BatchOptions | None = None, *,
              jobs: int | None = None, ray_address: str | None = None,
              progress: Callable[[dict, int, int], None] | None = None) -> list[dict]:
    """Plans and checks every scene file (see the module doc); returns the summary rows in the
    order of `scenes` (also written to out_dir/summary.csv and summary.json).

    Args:
        scenes: scene file paths (planar or 3-D).
        out_dir: output directory (created); holds <name>.plan.json, <name>.result.json, summary.*.
        options: planning and checking options (BatchOptions()).
        jobs: worker processes (default: os.cpu_count()); 1 runs in this process.
        ray_address: run the scenes as Ray tasks on this cluster ("local": a local instance).
        progress: called as progress(row, done, total) after each scene (also for resumed ones).

    Raises:
        InvalidArgument: bad options, no scenes, or `jobs` < 1.
        ImportError: ray_address given but Ray is not installed (pip install 'hrmplan[ray]').
    """
    options = options or BatchOptions()
    options.validate()
    scenes = [os.fspath(s) for s in scenes]
    if not scenes:
        raise _core.InvalidArgument("[hrmplan] scenes: expected at least one scene file")
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise _core.InvalidArgument(f"[hrmplan] jobs: expected an integer >= 1, got {jobs!r}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise _core.FormatError(f"[hrmplan] {out}: exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    names = _output_names(scenes)
    rows: list[dict | None] = [None] * len(scenes)
    todo = []
    for i, (scene, name) in enumerate(zip(scenes, names)):
        rows[i] = _load_record(out / f"{name}.result.json", scene, options)
        if rows[i] is None:
            todo.append(i)
    done = len(scenes) - len(todo)
    if progress:
        for r in rows:
            if r is not None:
                progress(r, done, len(scenes))

    def finish(i: int, result: dict) -> None:
        nonlocal done
        row = dict(result["row"])
        name = names[i]
        if result["plan_text"] is not None:
            _write_atomic(out / f"{name}.plan.json", result["plan_text"])
            row["plan"] = f"{name}.plan.json"
        else:
            row["plan"] = None
        row = {k: row.get(k) for k in COLUMNS}
        # The record last: a scene counts as done only when its plan is on disk.
        _write_atomic(out / f"{name}.result.json",
                      json.dumps({"scene": scenes[i], "options": asdict(options), "row": row}, indent=1))
        rows[i] = row
        done += 1
        if progress:
            progress(row, done, len(scenes))

    if todo:
        if ray_address is not None:
            _run_ray(ray_address, [scenes[i] for i in todo], options, lambda k, res: finish(todo[k], res))
        elif (jobs or os.cpu_count() or 1) == 1 or len(todo) == 1:
            for i in todo:
                finish(i, plan_and_check(scenes[i], options))
        else:
            import multiprocessing

            # spawn: a fresh interpreter per worker (no state inherited from a threaded parent).
            with ProcessPoolExecutor(max_workers=min(jobs or os.cpu_count() or 1, len(todo)),
                                     mp_context=multiprocessing.get_context("spawn")) as pool:
                futures = {pool.submit(plan_and_check, scenes[i], options): i for i in todo}
                for f in as_completed(futures):
                    finish(futures[f], f.result())
    final = [r for r in rows if r is not None]
    write_summary(out, final)
    return final


def _run_ray(address: str, scenes: list[str], options: BatchOptions, finish: Callable[[int, dict], None]) -> None:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the optional extra
        raise ImportError("hrmplan batch --ray needs Ray: pip install 'hrmplan[ray]'") from e
    started = False
    if not ray.is_initialized():
        if address == "local":
            ray.init(include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    try:
        task = ray.remote(plan_and_check)
        pending = {task.remote(s, options): k for k, s in enumerate(scenes)}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                finish(pending.pop(ref), ray.get(ref))
    finally:
        if started:
            ray.shutdown()


def write_summary(out: Path, rows: list[dict]) -> None:
    """out/summary.csv (a header, one row per scene) and out/summary.json (the same records)."""
    out = Path(out)
    _write_atomic(out / "summary.json", json.dumps(rows, indent=1))
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r[k]) for k in COLUMNS})
    _write_atomic(out / "summary.csv", buf.getvalue())


def format_table(rows: list[dict]) -> str:
    """A fixed-width text table of the summary (status, time, clearance, check verdict)."""
    head = f"{'scene':<32} {'status':<8} {'nodes':>5} {'time ms':>9} {'clearance':>9} {'check':<8}"
    lines = [head, "-" * len(head)]

    def num(v, fmt):
        return "-" if v is None else format(v, fmt)

    for r in rows:
        lines.append(f"{os.path.basename(r['scene'])[:32]:<32} {r['status']:<8} {num(r['nodes'], 'd'):>5} "
                     f"{num(r['planning_time_ms'], '.1f'):>9} {num(r['min_clearance'], '.2f'):>9} "
                     f"{r['check'] or '-':<8}")
    n = len(rows)
    reached = sum(r["status"] == "reached" for r in rows)
    invalid = sum(r["check"] == "INVALID" for r in rows)
    errors = sum(r["status"] == "error" for r in rows)
    lines.append(f"{n} scenes: {reached} reached, {n - reached - errors} failed, {errors} errors; "
                 f"{invalid} reached plans rejected by the check")
    return "\n".join(lines)
