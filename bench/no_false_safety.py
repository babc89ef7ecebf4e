"""No false safety, the long run (issue 5, part 7).

Plans many seeded random scenes (hrmplan.random_scenes, every family in turn) with the chosen
methods and re-checks every reached plan with the independent referee (hrmplan.check). Prints the
counts: scenes tried, reached, failed (by reason), reached plans the referee rejects (contacts,
self-overlap, joint limit, any other problem) and the distribution of the referee's minimum
clearance over the reached plans. A scene whose reached plan is rejected is written to --out
(scene + plan) for a regression test. Exit code 1 when any reached plan is rejected.

    .venv/bin/python bench/no_false_safety.py --scenes 1050 --first-seed 0 --methods dse expanded
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import re
import sys
import time

import numpy as np

import hrmplan
from hrmplan import check as chk
from hrmplan.random_scenes import SCENE_FAMILIES, random_cluttered_scene


def reason_of(message: str) -> str:
    """A failure message reduced to its kind (numbers, indices and coordinates removed)."""
    m = message.split(":")[0].strip() if message else "(no message)"
    m = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "#", m)
    return m[:70]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=1050, help="scenes per method (default 1050)")
    ap.add_argument("--first-seed", type=int, default=0, help="seed of the first scene (default 0)")
    ap.add_argument("--methods", nargs="+", default=["dse", "expanded"], choices=["dse", "expanded"])
    ap.add_argument("--families", nargs="+", default=list(SCENE_FAMILIES), choices=list(SCENE_FAMILIES))
    ap.add_argument("--plan-seed", type=int, default=1, help="planner (reference optimiser) seed")
    ap.add_argument("--time-limit", type=float, default=10.0, help="planner time limit per scene, s")
    ap.add_argument("--clearance-margin", type=float, default=-1.0,
                    help="planner clearance margin, mm (< 0: its default 0.01 link_length; 0 stresses "
                         "the planner's conservative queries to the limit)")
    ap.add_argument("--half-width", type=float, default=25.0, help="robot half width, mm (default the paper's 25)")
    ap.add_argument("--joint-limit-deg", type=float, default=90.0, help="robot joint limit, degrees (default 90)")
    ap.add_argument("--no-look-ahead", action="store_true", help="plan without the eq. 16 look-ahead")
    ap.add_argument("--samples-per-link", type=int, default=chk.DEFAULT_SAMPLES_PER_LINK)
    ap.add_argument("--out", default="no_false_safety_failures", help="where rejected cases are written")
    ap.add_argument("--json", action="store_true", help="print the counts as JSON as well")
    args = ap.parse_args(argv)

    report = {}
    bad_total = 0
    for method in args.methods:
        t0 = time.perf_counter()
        tried = reached = 0
        failed = collections.Counter()
        per_family = collections.defaultdict(lambda: [0, 0])   # family -> [tried, reached]
        rejected = collections.Counter()
        clearances, lower_bounds, refined = [], [], 0
        impossible_reached = 0
        estimate_above = 0   # planner's "conservative" min clearance above the referee's
        for i in range(args.scenes):
            fam = args.families[i % len(args.families)]
            d = random_cluttered_scene(args.first_seed + i, fam, half_width=args.half_width,
                                       joint_limit=math.radians(args.joint_limit_deg))
            plan = hrmplan.plan(hrmplan.parse_scene(json.dumps(d), d["name"]), method=method,
                                seed=args.plan_seed, time_limit=args.time_limit,
                                clearance_margin=args.clearance_margin, look_ahead=not args.no_look_ahead)
            tried += 1
            per_family[fam][0] += 1
            if str(plan.status) != "reached":
                failed[reason_of(plan.message)] += 1
                continue
            reached += 1
            per_family[fam][1] += 1
            if not d["possible"]:
                impossible_reached += 1
            r = chk.check_plan(d, plan, samples_per_link=args.samples_per_link)
            refined += r.extra["refined_samples"]
            if math.isfinite(r.min_clearance):
                clearances.append(r.min_clearance)
            est = plan.stats.min_clearance
            if est is not None and math.isfinite(r.min_clearance) and est > r.min_clearance + 1e-6:
                estimate_above += 1
                print(f"ESTIMATE ABOVE REFEREE {d['name']} ({method}): planner {est:.6g}, "
                      f"referee {r.min_clearance:.6g}", flush=True)
            if r.extra["clearance_lower_bound"] is not None:
                lower_bounds.append(r.extra["clearance_lower_bound"])
            if not r.ok or not d["possible"]:
                bad_total += 1
                kinds = set()
                for p in r.problems:
                    kinds.add("contact" if p.startswith("contact") else
                              "joint limit" if "joint_limit" in p else re.sub(r"[-+]?\d[\d.e+-]*", "#", p)[:50])
                for k in kinds or {"impossible scene reached"}:
                    rejected[k] += 1
                os.makedirs(args.out, exist_ok=True)
                base = os.path.join(args.out, f"{d['name']}-{method}")
                with open(base + ".scene.json", "w", encoding="utf-8") as f:
                    json.dump(d, f, indent=1)
                hrmplan.write_plan(base + ".plan.json", plan)
                print(f"REJECTED {d['name']} ({method}): {r.problems}", flush=True)
        secs = time.perf_counter() - t0
        c = np.array(clearances) if clearances else np.array([math.nan])
        rep = {
            "method": method, "scenes": tried, "reached": reached, "failed": tried - reached,
            "failed_by_reason": dict(failed.most_common()),
            "reached_by_family": {f: f"{v[1]}/{v[0]}" for f, v in per_family.items()},
            "rejected_by_referee": sum(rejected.values()), "rejected_by_kind": dict(rejected),
            "impossible_reached": impossible_reached, "planner_estimate_above_referee": estimate_above,
            "options": {"clearance_margin": args.clearance_margin, "half_width": args.half_width,
                        "joint_limit_deg": args.joint_limit_deg, "look_ahead": not args.no_look_ahead},
            "min_clearance_mm": {"min": float(np.min(c)), "p5": float(np.percentile(c, 5)),
                                 "median": float(np.median(c)), "p95": float(np.percentile(c, 95)),
                                 "max": float(np.max(c))},
            "min_certified_lower_bound_mm": float(min(lower_bounds)) if lower_bounds else None,
            "referee_refined_samples": refined, "seconds": round(secs, 1),
        }
        report[method] = rep
        print(f"== {method}: {tried} scenes, {reached} reached, {tried - reached} failed, "
              f"{rep['rejected_by_referee']} rejected by the referee (contacts etc.), "
              f"{impossible_reached} impossible scenes reached, {estimate_above} planner clearance estimates "
              f"above the referee's; {secs:.0f} s")
        print("   reached by family: " + ", ".join(f"{k} {v}" for k, v in rep["reached_by_family"].items()))
        print("   failed by reason: " + "; ".join(f"{k} x{v}" for k, v in failed.most_common()))
        mc = rep["min_clearance_mm"]
        print(f"   referee min clearance of reached plans (mm): min {mc['min']:.3f}, 5% {mc['p5']:.3f}, "
              f"median {mc['median']:.3f}, 95% {mc['p95']:.3f}, max {mc['max']:.3f}; smallest certified "
              f"lower bound {rep['min_certified_lower_bound_mm']}")
        if rejected:
            print("   rejected by kind: " + ", ".join(f"{k} x{v}" for k, v in rejected.items()))
    if args.json:
        print(json.dumps(report, indent=1))
    return 1 if bad_total else 0


if __name__ == "__main__":
    sys.exit(main())
