"""Scaling benchmark (issue 11): reading time, planning time and peak memory against the size of
the scene, with the fitted growth exponent.

Families (each added to the bundled cavity, whose own obstacles stay what the arm meets):
  polygon_far   one smooth n-vertex outline (radius 500) centred at (3500, 700), away from the arm
  polygon_near  one smooth n-vertex outline of radius ~985 just inside the inner wall: near the
                whole path, every query meets it
  circles_far   n small circles scattered over a square beside the cavity, away from the arm
  mesh_far      3-D: the bundled cavity3d plus one open n-triangle mesh (a wavy plate 1 m square)
                beside the duct, away from the arm
  casing_fine   3-D: cavity3d with its casings, floor and ceiling faceted into about n near-square
                triangles in all (the bundled scene has 1600 long thin ones): the same duct,
                every query meets the bigger mesh
  casing_sliver 3-D: the same duct faceted only along the angle, as CAD exports a cylinder: n
                long thin triangles (373 mm x 0.14 mm at 10^5)

Each point runs in a fresh process (peak RSS via getrusage): the scene file is written, read with
hrmplan.read_scene() (C++ parse + validation; a 3-D scene's meshes with hrmplan.read_mesh()) and planned with hrmplan.plan_file() (C++: read,
plan, write; the GIL is released), `--repeat` times; then `python -m hrmplan plan` (the CLI,
start-up included) as often; the medians are reported. The exponent is
the least-squares slope of log(time) against log(n) over n >= 10^3.

    .venv/bin/python bench/scaling.py [--max-exp 5] [--repeat 3] [--figure bench/scaling.png]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

FAMILIES = ("polygon_far", "polygon_near", "circles_far", "mesh_far", "casing_fine", "casing_sliver")
FAMILIES3 = ("mesh_far", "casing_fine", "casing_sliver")

CHILD = r"""
import json, resource, sys, time
import hrmplan
path, out, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
reads, plans, status = [], [], ""
for _ in range(repeat):
    t = time.perf_counter(); sc = hrmplan.read_scene(path)
    # a 3-D scene names its meshes; reading them is part of reading the scene
    for o in (sc.obstacles if sc.dimension == 3 else []):
        if isinstance(o, hrmplan.Mesh): hrmplan.read_mesh(o.resolved_path)
    reads.append(time.perf_counter() - t)
    t = time.perf_counter()
    p = hrmplan.plan_file(path, out, time_limit=120.0)
    plans.append(time.perf_counter() - t)
    status = str(p.status) + ("" if p.status else ": " + p.message[:60])
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print(json.dumps({"read": reads, "plan": plans, "rss_mb": rss, "status": status}))
"""


def outline(n: int, centre, radius: float, wiggle: float) -> list:
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    r = radius + wiggle * np.sin(40 * t)
    return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]).tolist()


def scene(family: str, n: int) -> dict:
    import hrmplan.scenes

    d = hrmplan.scenes.bundled_scene_dict("cavity")
    obs = list(d.get("obstacles", []))
    if family == "polygon_far":
        obs.append({"type": "polygon", "points": outline(n, (3500.0, 700.0), 500.0, 5.0)})
    elif family == "polygon_near":
        obs.append({"type": "polygon", "points": outline(n, (0.0, 0.0), 985.0, 5.0)})
    elif family == "circles_far":
        rng = np.random.default_rng(n)
        side = 1000.0
        xy = rng.uniform(0, side, (n, 2)) + np.array([3000.0, 200.0])
        rad = 0.2 * side / math.sqrt(n)
        obs += [{"type": "circle", "center": p.tolist(), "radius": rad} for p in xy]
    d["obstacles"] = obs
    return {"format": "hrmplan-scene/1", **d}


def scene3(family: str, n: int) -> dict:
    """A 3-D family's scene dict (with its ``_meshes``, written by write_scene_dict)."""
    from hrmplan.scenes import build_cavity3d

    if family == "casing_fine":
        # The duct's surfaces: the two casings (r 1000 and 1500, 100 degrees, 373 mm high), the
        # floor and the ceiling: about 3.8 m^2; n triangles of two per square cell of side h.
        h = math.sqrt(2 * 3.8e6 / n)
        return build_cavity3d(duct_step=h / 1250.0, duct_facet=h)
    if family == "casing_sliver":
        # 8 triangles per angular step (two per casing, floor and ceiling), over 100 degrees
        return build_cavity3d(duct_step=math.radians(100.0) / max(1.0, n / 8.0))
    d = build_cavity3d()
    k = max(1, round(math.sqrt(n / 2)))  # k x k cells, 2 triangles each
    x, y = np.meshgrid(np.linspace(3000.0, 4000.0, k + 1), np.linspace(-2000.0, -1000.0, k + 1), indexing="ij")
    z = 100.0 + 20.0 * np.sin(x / 37.0) * np.cos(y / 53.0)
    idx = np.arange((k + 1) ** 2).reshape(k + 1, k + 1)
    a, b, c, e = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, e], -1)])
    d["_meshes"]["meshes/far_plate.stl"] = (np.stack([x.ravel(), y.ravel(), z.ravel()], -1), tris)
    d["obstacles"].append({"type": "mesh", "file": "meshes/far_plate.stl", "tag": "far plate"})
    return d


def measure(family: str, n: int, repeat: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "s.scene.json")
        if family in FAMILIES3:
            from hrmplan.scenes import write_scene_dict

            d = scene3(family, n)
            n = sum(len(t) for _, t in d["_meshes"].values())  # the triangles actually written
            write_scene_dict(d, path)
        else:
            with open(path, "w") as f:
                json.dump(scene(family, n), f)
        out = os.path.join(tmp, "p.plan.json")
        r = subprocess.run([sys.executable, "-c", CHILD, path, out, str(repeat)], capture_output=True, text=True,
                           check=True)
        m = json.loads(r.stdout.strip().splitlines()[-1])
        # The command line as a user runs it (Python start-up and imports included).
        cli = []
        for _ in range(repeat):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "hrmplan", "plan", path, "-o", out, "--time-limit", "120"],
                           capture_output=True, check=False)
            cli.append(time.perf_counter() - t)
    return {"family": family, "n": n, "read_s": statistics.median(m["read"]), "plan_s": statistics.median(m["plan"]),
            "cli_s": statistics.median(cli), "rss_mb": m["rss_mb"], "status": m["status"]}


def exponent(rows: list, key: str) -> float:
    pts = [(math.log(r["n"]), math.log(max(r[key], 1e-6))) for r in rows if r["n"] >= 1000]
    if len(pts) < 2:
        return float("nan")
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max-exp", type=int, default=5, help="largest size 10^k (default 5)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--figure", default="", help="write a log-log figure (PNG) here")
    a = ap.parse_args()
    families = a.families.split(",")
    rows = []
    for fam in families:
        for k in range(1 if fam == "circles_far" else 2 if fam not in FAMILIES3 else 3 if fam in ("casing_fine", "casing_sliver") else 2,
                       a.max_exp + 1):
            r = measure(fam, 10**k, a.repeat)
            rows.append(r)
            print(f"{fam:13s} n=1e{k}: read {r['read_s'] * 1e3:9.1f} ms  plan+read {r['plan_s'] * 1e3:9.1f} ms  "
                  f"cli {r['cli_s'] * 1e3:9.1f} ms  rss {r['rss_mb']:7.1f} MB  {r['status']}", flush=True)
    print()
    print("| family | n | read (ms) | read + plan (ms) | CLI (ms) | peak RSS (MB) | status |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['family']} | {r['n']:.0e} | {r['read_s'] * 1e3:.1f} | {r['plan_s'] * 1e3:.1f} | "
              f"{r['cli_s'] * 1e3:.0f} | {r['rss_mb']:.0f} | {r['status']} |")
    print()
    for fam in families:
        fr = [r for r in rows if r["family"] == fam]
        print(f"{fam}: growth exponent (n >= 1e3) read {exponent(fr, 'read_s'):.2f}, "
              f"read + plan {exponent(fr, 'plan_s'):.2f}, memory {exponent(fr, 'rss_mb'):.2f}")
    if a.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4.2))
        for fam in families:
            fr = [r for r in rows if r["family"] == fam]
            ns = [r["n"] for r in fr]
            ax.loglog(ns, [r["read_s"] * 1e3 for r in fr], "o--", label=f"{fam}: read")
            ax.loglog(ns, [r["plan_s"] * 1e3 for r in fr], "s-", label=f"{fam}: read + plan")
        ax.set_xlabel("scene size n (vertices, circles or triangles)")
        ax.set_ylabel("time (ms, median)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.figure, dpi=110)


if __name__ == "__main__":
    main()
