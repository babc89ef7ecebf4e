"""No false safety (issue 5, part 7): random cluttered scenes are planned with both methods and
every reached plan is re-checked by the independent referee (hrmplan.check, pure numpy); any
contact, joint-limit or self-overlap violation in a plan the planner called reached fails.

Before the referee is trusted it is itself tested here: against a brute-force follow-the-leader
motion written independently below (dense polyline sampling, no circle/segment algebra), on
plans made to collide on purpose (discs put against the body at random tip positions, grown
obstacles, a node chain turned into an obstacle) and on a contact that exists only between the
referee's regular samples, in the fast swing of a trailing link through a 90 degree corner.
"""

import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import hrmplan
from hrmplan import check as chk
from hrmplan.random_scenes import SCENE_FAMILIES, random_cluttered_scene, start_clearance

L = 128.5
HW = 25.0
LINKS = 8
SEED = int(os.environ.get("HRMPLAN_TEST_SEED", "0"))
REGRESSIONS = pathlib.Path(__file__).resolve().parents[1] / "data" / "regressions"


def parse(scene_dict):
    return hrmplan.parse_scene(json.dumps(scene_dict), scene_dict.get("name", "<scene>"))


# --------------------------------------------------------------------------------------------
# Brute force, independent of check.py and of the C++ motion: the path polyline is sampled every
# `h` of arc length (its nodes included); a trailing point is where |P(sigma) - successor| - L
# last changes sign below the successor's arc length, interpolated linearly between samples.


def dense_polyline(path, h):
    path = np.asarray(path, float)
    pts, arcs, acc = [path[:1]], [np.zeros(1)], 0.0
    for a, b in zip(path[:-1], path[1:]):
        n = max(int(math.ceil(np.hypot(*(b - a)) / h)), 1)
        t = np.arange(1, n + 1) / n
        pts.append(a + t[:, None] * (b - a))
        arcs.append(acc + t * np.hypot(*(b - a)))
        acc += np.hypot(*(b - a))
    return np.vstack(pts), np.concatenate(arcs)


def brute_ftl(path, s, links=LINKS, link=L, h=0.25, chunk=400):
    """(N, links+1, 2) backbones at tip arc lengths s (from path[links])."""
    s = np.asarray(s, float)
    if len(s) > chunk:
        return np.concatenate([brute_ftl(path, s[k:k + chunk], links, link, h, chunk)
                               for k in range(0, len(s), chunk)])
    P, A = dense_polyline(path, h)
    node_arc = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(np.asarray(path, float), axis=0).T))])
    s = np.asarray(s, float)
    sig = node_arc[links] + s
    out = np.empty((len(s), links + 1, 2))
    out[:, links] = np.array([np.interp(sig, A, P[:, 0]), np.interp(sig, A, P[:, 1])]).T
    for j in range(links - 1, -1, -1):
        succ = out[:, j + 1]
        f = np.hypot(P[None, :, 0] - succ[:, None, 0], P[None, :, 1] - succ[:, None, 1]) - link
        behind = A[None, :] < sig[:, None] - 1e-9
        # last index i with f[i] >= 0, f[i+1] < 0 among points behind the successor
        cross = (f[:, :-1] >= 0) & (f[:, 1:] < 0) & behind[:, 1:]
        i = (cross.shape[1] - 1) - np.argmax(cross[:, ::-1], axis=1)
        assert cross[np.arange(len(s)), i].all(), "brute force: no trailing point found"
        r = np.arange(len(s))
        w = f[r, i] / (f[r, i] - f[r, i + 1])
        sig = A[i] + w * (A[i + 1] - A[i])
        out[:, j] = P[i] + w[:, None] * (P[i + 1] - P[i])
    return out


def seg_point(p, a, b):
    d = b - a
    t = np.clip(np.sum((p - a) * d, -1) / np.sum(d * d, -1), 0, 1)
    return np.hypot(*np.moveaxis(p - (a + t[..., None] * d), -1, 0))


def brute_disc_clearance(bb, center, radius, hw=HW):
    """(N, links) clearance of every link capsule to a disc."""
    return seg_point(np.asarray(center, float), bb[:, :-1], bb[:, 1:]) - radius - hw


def corner_path(deg=90.0, extra=4):
    start = np.c_[(np.arange(LINKS + 1) - LINKS) * L, np.zeros(LINKS + 1)]
    a = math.radians(deg)
    nodes = L * np.arange(1, extra + 1)[:, None] * np.array([math.cos(a), math.sin(a)])
    return np.vstack([start, nodes])


def scene_dict(start, target, obstacles=(), walls=()):
    return {"format": "hrmplan-scene/1", "units": "mm",
            "robot": {"links": LINKS, "link_length": L, "half_width": HW, "joint_limit": math.pi / 2},
            "start": {"backbone": np.asarray(start).tolist()}, "target": list(map(float, target)),
            "obstacles": list(obstacles), "walls": list(walls)}


def plan_dict(path):
    return {"format": "hrmplan-plan/1", "status": "reached", "units": "mm",
            "robot": {"links": LINKS, "link_length": L, "half_width": HW, "joint_limit": math.pi / 2},
            "path": np.asarray(path).tolist()}


# --------------------------------------------------------------------------------------------
# 1. The generator


def test_random_scenes_are_valid_deterministic_and_varied():
    seen = set()
    for seed in range(3 * len(SCENE_FAMILIES)):
        d = random_cluttered_scene(seed)
        assert d == random_cluttered_scene(seed)                      # pure function of the seed
        sc = parse(d)                                                  # formats.md reader accepts it
        assert len(sc.obstacles) == len(d["obstacles"]) and len(sc.walls) == len(d["walls"])
        bb = np.asarray(d["start"]["backbone"])
        assert np.allclose(np.hypot(*np.diff(bb, axis=0).T), L, rtol=1e-9)
        if d["family"] != "impossible":
            assert start_clearance(d) >= 0.5 - 1e-6, d["name"]
        seen.add(d["family"])
        assert d["obstacles"] or d["walls"]
    assert seen == set(SCENE_FAMILIES)
    with pytest.raises(ValueError, match="family 'nope' unknown"):
        random_cluttered_scene(0, "nope")


def test_near_start_family_is_really_near():
    gaps = [start_clearance(random_cluttered_scene(s, "near_start")) for s in range(10)]
    assert max(gaps) < 15.0 + 1e-6 and min(gaps) >= 0.5 - 1e-6


# --------------------------------------------------------------------------------------------
# 2. The referee, checked before it is trusted


def test_referee_motion_matches_brute_force():
    rng = np.random.default_rng(SEED + 11)
    start = corner_path(0, 0)
    path = [*start]
    heading = 0.0
    for _ in range(6):
        heading += rng.uniform(-1.5, 1.5)
        path.append(path[-1] + L * np.array([math.cos(heading), math.sin(heading)]))
    path = np.array(path)
    s = np.sort(rng.uniform(0, 6 * L, 300))
    mine = brute_ftl(path, s)
    ref = chk.ftl_backbones(path, LINKS, L, s)
    # the brute force interpolates |P - successor| linearly every 0.25 mm: ~1e-3 mm after 8 links
    assert np.abs(mine - ref).max() < 5e-3


def test_contact_between_regular_samples_in_a_corner_swing_is_found():
    """In a 90 degree corner the link that trails into the corner swings fastest just before the
    tip reaches the next node (its trailing end moves like the square root of the tip's travel).
    Even so its 50-per-link samples leave scallops of only ~0.07 mm uncovered (a brute-force grid
    search, done once); a 0.955 mm disc placed there (re-verified here) touches the body only
    between the samples, by ~0.03 mm."""
    path = corner_path(90.0, 4)
    disc_c, disc_r = np.array([-26.0, 128.5]), 0.955
    # brute force, 8000 tip positions over the last tenth of the first link of travel (where the
    # tip link, trailing into the corner, swings fastest); only the tip link comes near the disc,
    # and its motion depends only on the path from path[links - 1] on
    s_dense = np.linspace(0.9 * L, L, 8001)
    tip_path = path[LINKS - 1:]

    def truth(c):
        return brute_disc_clearance(brute_ftl(tip_path, s_dense, links=1, h=0.1), c, disc_r).min()

    dense = truth(disc_c)
    assert -0.07 < dense < 0, dense
    # the referee's own regular samples all miss it ...
    s_reg = np.linspace(0, 4 * L, 4 * 50 + 1)
    reg = brute_disc_clearance(chk.ftl_backbones(path, LINKS, L, s_reg), disc_c, disc_r).min()
    assert reg > 0, reg
    # ... but its certification between the samples finds it
    scene = scene_dict(path[:LINKS + 1], path[-1], [{"type": "circle", "center": disc_c.tolist(), "radius": disc_r}])
    r = chk.check_plan(scene, plan_dict(path))
    assert not r.ok and r.first_contact is not None and r.first_contact["kind"] == "obstacle", r.summary()
    assert r.first_contact["clearance"] <= 0 and r.min_clearance <= 0
    assert r.extra["refined_samples"] > 0
    # and with the disc moved 1 mm away the plan is clear, with a lower bound below the truth
    far = disc_c + np.array([-1.0, 1.0]) / math.sqrt(2)
    scene["obstacles"][0]["center"] = far.tolist()
    r2 = chk.check_plan(scene, plan_dict(path))
    far_truth = truth(far)
    assert far_truth > 0 and r2.ok, (far_truth, r2.problems)
    assert r2.extra["clearance_lower_bound"] <= far_truth + 1e-9
    assert r2.min_clearance == pytest.approx(far_truth, abs=0.05)


@pytest.fixture(scope="module")
def reached_open_field():
    """A few reached DSE plans of open-field scenes (circles only kept) with their scenes."""
    out = []
    seed = 1000
    while len(out) < 3 and seed < 1040:
        d = random_cluttered_scene(seed, "open_field")
        seed += 1
        d["obstacles"] = [o for o in d["obstacles"] if o["type"] == "circle"]
        if len(d["obstacles"]) < 2:
            continue
        plan = hrmplan.plan(parse(d), method="dse", seed=1, time_limit=10.0)
        if str(plan.status) == "reached":
            out.append((d, plan))
    assert len(out) == 3
    return out


def test_referee_finds_discs_put_against_the_body_anywhere(reached_open_field):
    rng = np.random.default_rng(SEED + 5)
    for d, plan in reached_open_field:
        path = np.asarray(plan.path)
        total = float(np.sum(np.hypot(*np.diff(path[LINKS:], axis=0).T)))
        assert chk.check_plan(d, plan).ok
        for _ in range(4):
            s = rng.uniform(0, total)                 # anywhere, mostly between the regular samples
            bb = brute_ftl(path, [s])[0]
            k = int(rng.integers(0, LINKS))
            p = bb[k] + rng.uniform(0, 1) * (bb[k + 1] - bb[k])
            t = (bb[k + 1] - bb[k]) / L
            depth = rng.uniform(0.05, 3.0)
            r = rng.uniform(2, 20)
            c = p + rng.choice([-1, 1]) * (HW + r - depth) * np.array([-t[1], t[0]])
            hit = dict(d, obstacles=d["obstacles"] + [{"type": "circle", "center": c.tolist(), "radius": r}])
            res = chk.check_plan(hit, plan)
            assert not res.ok and res.first_contact is not None, (d["name"], s, k, depth)
            assert res.min_clearance <= -depth + 0.05


def test_referee_min_clearance_is_exact_from_both_sides(reached_open_field):
    """Growing every circle by the referee's minimum clearance minus / plus 0.05 mm keeps the plan
    clear / makes it collide: the reported minimum is the true one within that."""
    for d, plan in reached_open_field:
        r = chk.check_plan(d, plan)
        assert r.ok and r.min_clearance_at["kind"] == "obstacle"
        for grow, want in ((r.min_clearance - 0.05, True), (r.min_clearance + 0.05, False)):
            g = json.loads(json.dumps(d))
            for o in g["obstacles"]:
                o["radius"] += grow
            assert chk.check_plan(g, plan).ok is want, (d["name"], grow)
        assert r.extra["clearance_lower_bound"] <= r.min_clearance + 1e-9


def test_referee_finds_a_node_chain_turned_into_an_obstacle(reached_open_field):
    """Turn the nodes after G_1 about G_1, step by step, until a node configuration (the backbone
    is then the path's own points) overlaps an obstacle by more than 0.5 mm: the referee reports
    the contact, at least as deep."""
    checked = 0
    for d, plan in reached_open_field:
        path = np.asarray(plan.path)
        pivot = LINKS + 1
        if len(path) < pivot + 3:
            continue
        done = False
        for deg in np.r_[np.arange(3, 90, 3), -np.arange(3, 90, 3)]:
            a = math.radians(deg)
            R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
            bent = path.copy()
            bent[pivot + 1:] = (path[pivot + 1:] - path[pivot]) @ R.T + path[pivot]
            defl = np.abs(chk._wrap(np.diff(np.arctan2(*np.diff(bent, axis=0).T[::-1]))))
            if defl.max() > math.pi / 2:
                continue
            segs = (bent[pivot:-1], bent[pivot + 1:])
            c = min(float((seg_point(np.asarray(o["center"], float), *segs) - o["radius"] - HW).min())
                    for o in d["obstacles"])
            if c < -0.5:
                res = chk.check_plan(dict(d, target=bent[-1].tolist()), plan_dict(bent))
                assert not res.ok and res.first_contact is not None, (d["name"], deg)
                assert res.min_clearance <= c + 1e-9
                checked += 1
                done = True
                break
        if done and checked >= 2:
            break
    assert checked >= 1


def test_referee_reports_self_overlap_and_joint_limit():
    # A chain coiling back on itself: 85 degree turns every link make the tip come back across link 1.
    path = [*corner_path(0, 0)]
    h = 0.0
    for _ in range(5):
        h += math.radians(85)
        path.append(path[-1] + L * np.array([math.cos(h), math.sin(h)]))
    r = chk.check_plan(scene_dict(path[:LINKS + 1], path[-1]), plan_dict(np.array(path)))
    assert not r.ok
    assert r.min_self_clearance < 0 and any("joint" in p for p in r.problems)


# --------------------------------------------------------------------------------------------
# 3. The property test


N_SCENES = 48   # 6 of each family, times 2 methods (about 15 s here)


def _plan_and_check(d, method):
    sc = parse(d)
    plan = hrmplan.plan(sc, method=method, seed=1, time_limit=10.0)
    status = str(plan.status)
    res = chk.check_plan(d, plan) if status == "reached" else None
    return plan, status, res


@pytest.mark.parametrize("method", ["dse", "expanded"])
def test_no_false_safety_on_random_scenes(method, tmp_path):
    reached, failed, cli_checked = [], [], 0
    for i in range(N_SCENES):
        d = random_cluttered_scene(SEED + i, SCENE_FAMILIES[i % len(SCENE_FAMILIES)])
        plan, status, res = _plan_and_check(d, method)
        if status == "reached":
            assert res.ok, f"FALSE SAFETY {d['name']} ({method}): {res.problems}"
            assert res.min_clearance > 0 and res.min_self_clearance > 0
            assert res.max_joint_angle <= math.pi / 2 + 1e-9
            assert res.extra["clearance_lower_bound"] is None or res.extra["clearance_lower_bound"] > 0
            # the planner's own estimate is conservative
            if plan.stats.min_clearance is not None and math.isfinite(res.min_clearance):
                assert plan.stats.min_clearance <= res.min_clearance + 1e-6
            reached.append(d["name"])
            if cli_checked < 2:      # the command line says the same
                sp, pp = tmp_path / f"{i}.scene.json", tmp_path / f"{i}.plan.json"
                sp.write_text(json.dumps(d))
                hrmplan.write_plan(str(pp), plan)
                out = subprocess.run([sys.executable, "-m", "hrmplan", "check", str(sp), str(pp), "--json"],
                                     capture_output=True, text=True, timeout=120)
                assert out.returncode == 0, out.stdout + out.stderr
                assert json.loads(out.stdout)["ok"] is True
                cli_checked += 1
        else:
            assert status == "failed" and plan.message.strip(), d["name"]
            failed.append(d["name"])
        if not d["possible"]:
            assert status == "failed", f"{d['name']} is impossible but came back {status}"
    assert cli_checked == 2
    # sanity: the possible scenes are mostly planned (the expanded baseline fails more often)
    possible = sum(1 for i in range(N_SCENES) if SCENE_FAMILIES[i % len(SCENE_FAMILIES)] != "impossible")
    assert len(reached) >= (0.5 if method == "dse" else 0.3) * possible, (reached, failed)


def test_regression_scenes():
    """Cases found by bench/no_false_safety.py (tests/data/regressions, each file's description says
    what went wrong): a stored plan is valid (so far only the referee was wrong), and planning the
    scene again with both methods (default options) gives no false safety."""
    scenes = sorted(REGRESSIONS.glob("*.scene.json"))
    assert scenes
    for p in scenes:
        d = json.loads(p.read_text())
        stored = p.with_name(p.name.replace(".scene.json", ".plan.json"))
        if stored.exists():
            r = chk.check_plan(d, json.loads(stored.read_text()))
            assert r.ok, (p.name, r.problems)
        for method in ("dse", "expanded"):
            plan, status, res = _plan_and_check(d, method)
            if status == "reached":
                assert res.ok, (p.name, method, res.problems)
            else:
                assert plan.message.strip()


def test_collinear_links_are_not_crossing():
    """Referee regression (tests/data/regressions/collinear-links): the links of a straight
    backbone anywhere in the plane, at any heading, keep L - 2 d_w = 78.5 mm between non-neighbours;
    the cross-product signs of collinear segments are rounding noise, not a crossing."""
    rng = np.random.default_rng(SEED + 3)
    for _ in range(40):
        h = rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(h), math.sin(h)])
        path = rng.uniform(-3000, 3000, 2) + np.arange(LINKS + 4)[:, None] * L * u
        r = chk.check_plan(scene_dict(path[:LINKS + 1], path[-1]), plan_dict(path))
        assert r.ok, r.problems
        assert r.min_self_clearance == pytest.approx(L - 2 * HW, abs=1e-9)


def test_margin0_verification_accepts_its_valid_plan():
    """Collinear links of a straight arm were read as crossing (distance2d segments_intersect, fixed)."""
    d = json.loads((REGRESSIONS / "cavity-38-margin0-verify.scene.json").read_text())
    unverified = hrmplan.plan(parse(d), method="dse", seed=1, time_limit=10.0, clearance_margin=0.0, verify=False)
    assert str(unverified.status) == "reached" and chk.check_plan(d, unverified).ok
    plan = hrmplan.plan(parse(d), method="dse", seed=1, time_limit=10.0, clearance_margin=0.0)
    assert str(plan.status) == "reached", plan.message


def test_self_overlap_between_the_planners_samples_is_caught():
    """tests/data/regressions/near-start-740-self-overlap: the planner's search once checked self
    overlap at 8 samples per step and accepted a step where links 1 and 8 overlap for only ~3.4 mm
    of tip travel (its final verification caught it by luck). The search now certifies the self
    clearance between its samples, so even without the final verification every plan it calls
    reached passes the referee, and the verified call agrees."""
    d = json.loads((REGRESSIONS / "near-start-740-self-overlap.scene.json").read_text())
    unverified = hrmplan.plan(parse(d), method="dse", seed=1, time_limit=10.0, verify=False)
    verified = hrmplan.plan(parse(d), method="dse", seed=1, time_limit=10.0)
    assert str(unverified.status) == str(verified.status)
    if str(unverified.status) == "reached":
        r = chk.check_plan(d, unverified)
        assert r.ok, r.problems
        assert r.min_self_clearance > 0
        # brute force over the whole motion: no non-neighbour pair comes within 2 half widths
        path = np.asarray(unverified.path)
        arcs = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        s = np.linspace(0.0, arcs[-1] - arcs[LINKS], 4001)
        bb = brute_ftl(path, s)
        for a in range(bb.shape[1] - 1):
            for b in range(a + 2, bb.shape[1] - 1):
                a0, a1, b0, b1 = bb[:, a], bb[:, a + 1], bb[:, b], bb[:, b + 1]
                gap = np.min([seg_point(a0, b0, b1), seg_point(a1, b0, b1), seg_point(b0, a0, a1), seg_point(b1, a0, a1)], axis=0)
                assert gap.min() >= 2 * HW - 1e-2, (a, b, gap.min())  # brute force resolves ~1e-3 mm
    else:
        assert verified.message
