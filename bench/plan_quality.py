"""Plan quality (issue 15): clearance, joint margin, speed gain and planning time of the DSE
planner's plans, before (the paper's first fit: rank_candidates=0, optimize_moves=0) and after
(the objective: ranked search + post-optimisation, the defaults), on the bundled scenes and
seeded random scenes (hrmplan.random_scenes, every family in turn). Every figure is the
independent referee's (hrmplan.check), every reached plan is re-checked (a rejected one is
counted and printed). A "long" run (10x the iteration budgets, 10x the post-optimisation)
is run on the scenes whose default plan has a speed gain above 1000 or a joint within 2 degrees
of its limit, to tell whether that could have been avoided.

    .venv/bin/python bench/plan_quality.py --scenes 200 --first-seed 0 --modes before after long
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys

import hrmplan
from hrmplan.scenes import bundled_scene_dict
from hrmplan import check as chk
from hrmplan.random_scenes import SCENE_FAMILIES, random_cluttered_scene

BUNDLED = ["cavity", "l_corner", "s_bend", "zigzag"]

MODES = {
    "before": dict(rank_candidates=0, optimize_moves=0),
    "pairs": dict(rank_candidates=8, optimize_moves=200, optimize_run=0),  # issue 15's first defaults
    "after": dict(),
    "long": dict(max_iterations=200000, max_backtracks=4000, rank_candidates=16, optimize_moves=6000),
}


def scenes(n: int, first: int):
    for name in BUNDLED:
        yield name, bundled_scene_dict(name)
    for i in range(n):
        fam = SCENE_FAMILIES[i % len(SCENE_FAMILIES)]
        yield f"random-{first + i}-{fam}", random_cluttered_scene(first + i, fam)


def run(mode: str, items, time_limit: float, plan_seed: int) -> dict:
    out = {}
    for name, d in items:
        sc = hrmplan.parse_scene(json.dumps(d), name)
        plan = hrmplan.plan(sc, seed=plan_seed, time_limit=time_limit, reference_time_limit=time_limit,
                            **MODES[mode])
        row = {"reached": str(plan.status) == "reached", "time_ms": plan.stats.planning_time_ms}
        if row["reached"]:
            r = chk.check_plan(d, plan)
            row.update(ok=bool(r.ok), clearance=r.min_clearance, joint_margin_deg=math.degrees(r.extra["joint_limit_margin"]),
                       gain=r.extra.get("max_speed_gain") or math.inf,
                       first_ms=plan.stats.extra.get("local_time_ms", math.nan))
            if not r.ok:
                print(f"REJECTED {name} ({mode}): {r.problems}", flush=True)
        out[name] = row
    return out


def median(v):
    v = [x for x in v if x == x]
    return statistics.median(v) if v else math.nan


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=200, help="random scenes (default 200)")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--plan-seed", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=30.0,
                    help="per call, s (generous: the iteration limits, not the clock, end the runs)")
    ap.add_argument("--modes", nargs="+", default=["before", "after", "long"], choices=list(MODES))
    ap.add_argument("--json", help="write the per-scene rows here")
    args = ap.parse_args(argv)
    items = list(scenes(args.scenes, args.first_seed))
    res = {}
    for m in args.modes:
        todo = items
        if m == "long" and "after" in res:
            # Only where the default run's plan has a speed gain above 1000 or a joint within 2
            # degrees of its limit: could a longer budget avoid it?
            flagged = {n for n, r in res["after"].items()
                       if r["reached"] and (r["gain"] > 1000 or r["joint_margin_deg"] < 2)}
            todo = [(n, d) for n, d in items if n in flagged]
        res[m] = run(m, todo, args.time_limit, args.plan_seed)
    bad = 0
    for m, rows in res.items():
        reached = [r for r in rows.values() if r["reached"]]
        bad += sum(1 for r in reached if not r["ok"])
        print(f"{m}: reached {len(reached)}/{len(rows)}, rejected {sum(1 for r in reached if not r['ok'])}, "
              f"median min clearance {median([r['clearance'] for r in reached]):.3f} mm, "
              f"cavity {rows.get('cavity', {}).get('clearance', math.nan):.3f} mm, "
              f"within 3 mm {sum(1 for r in reached if r['clearance'] < 3)}, "
              f"gain > 1000: {sum(1 for r in reached if r['gain'] > 1000)}, "
              f"median gain {median([r['gain'] for r in reached]):.3g}, "
              f"joint within 2 deg: {sum(1 for r in reached if r['joint_margin_deg'] < 2)}, "
              f"median planning time {median([r['time_ms'] for r in rows.values()]):.1f} ms "
              f"(reached: {median([r['time_ms'] for r in reached]):.1f} ms)")
    if "after" in res and "long" in res:
        avoidable = [n for n, r in res["after"].items() if r["reached"] and (r["gain"] > 1000 or r["joint_margin_deg"] < 2)
                     and n in res["long"] and res["long"][n]["reached"] and res["long"][n]["gain"] <= 1000
                     and res["long"][n]["joint_margin_deg"] >= 2]
        print(f"after: plans with gain > 1000 or a joint within 2 deg that the long run avoids: {len(avoidable)} "
              f"{avoidable[:10]}")
    for ref in ("before", "pairs"):
        if ref in res and "after" in res:
            both = [n for n in res["after"] if res["after"][n]["reached"] and res[ref][n]["reached"]]
            print(f"scenes reached by both {ref} and after: {len(both)}; median min clearance {ref} "
                  f"{median([res[ref][n]['clearance'] for n in both]):.3f}, after "
                  f"{median([res['after'][n]['clearance'] for n in both]):.3f} mm")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(res, f, indent=1, default=str)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
