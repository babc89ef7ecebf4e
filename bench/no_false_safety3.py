"""The long run of tests/python/test_no_false_safety3.py: N seeded random 3-D scenes (cycling
through hrmplan.random_scenes.SCENE3_FAMILIES), planned with both methods; every reached plan is
re-checked by the independent referee (hrmplan.check3). Prints the counts per family and method
and every violation (there must be none).

    .venv/bin/python bench/no_false_safety3.py --scenes 100 [--first-seed 0]
"""

import argparse
import collections
import os
import sys
import tempfile
import time

import hrmplan
from hrmplan.check3 import check_plan3
from hrmplan.random_scenes import SCENE3_FAMILIES, random_cluttered_scene3
from hrmplan.scenes import write_scene_dict


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=100)
    ap.add_argument("--first-seed", type=int, default=0)
    args = ap.parse_args()
    counts = collections.Counter()
    bad = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.scenes):
            seed = args.first_seed + i
            family = SCENE3_FAMILIES[i % len(SCENE3_FAMILIES)]
            scene_path = os.path.join(tmp, f"{family}-{seed}.scene.json")
            write_scene_dict(random_cluttered_scene3(seed, family), scene_path)
            for method in ("dse", "expanded"):
                r = hrmplan.plan_dse(scene_path, method=method, seed=seed, time_limit=120.0)
                counts[(family, method, "reached" if r.status else "failed")] += 1
                if not r.status:
                    continue
                plan_path = os.path.join(tmp, "plan.json")
                hrmplan._core.write_plan(plan_path, r.to_plan())
                res = check_plan3(scene_path, plan_path)
                if not res.ok or (family == "impossible3"):
                    bad.append((family, seed, method, res.problems))
    for (family, method, outcome), n in sorted(counts.items()):
        print(f"{family:12s} {method:8s} {outcome:8s} {n}")
    print(f"{args.scenes} scenes x 2 methods in {time.perf_counter() - t0:.0f} s; violations: {len(bad)}")
    for b in bad:
        print("VIOLATION", b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
