"""MotionSweep3 / motion_clearance from Python: numpy in and out, against a brute-force ladder of
capsules of the same motion (an independent numpy bisection chord search) on random 3-D chains
and sphere scenes, and the broad phase against the naive loop."""

import numpy as np
import pytest

import hrmplan

L, DW = 128.5, 25.0


def chain(rng, links=8, extra=6, max_defl=1.2):
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    pts = [i * L * d for i in range(links + 1)]
    for _ in range(extra):
        perp = rng.normal(size=3)
        perp -= perp.dot(d) * d
        perp /= np.linalg.norm(perp)
        a = rng.uniform(0, max_defl)
        d = np.cos(a) * d + np.sin(a) * perp
        pts.append(pts[-1] + L * d)
    return np.array(pts)


def backbone(path, tips, links):
    """Backbones (tips x links+1 x 3) of the follow-the-leader motion along the polyline `path` with
    the tip at arc lengths `tips`: node by node from the tip, a step search then a 60-step bisection
    for the arc length whose chord to the previous node is L (numpy, vectorised over the tips)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0], np.cumsum(seg)])

    def at(s):
        i = np.clip(np.searchsorted(arc, s) - 1, 0, len(seg) - 1)
        return path[i] + ((s - arc[i]) / seg[i])[:, None] * (path[i + 1] - path[i])

    def inside(s, x):  # chord from x to the path point at s shorter than L
        return np.linalg.norm(at(s) - x, axis=1) < L

    s = np.asarray(tips, dtype=float)
    out = [at(s)]
    for _ in range(links):
        x, hi, lo = out[-1], s.copy(), s - L / 256
        step = inside(lo, x)
        while step.any():
            hi = np.where(step, lo, hi)
            lo = np.where(step, lo - L / 256, lo)
            step = inside(lo, x)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            ins = inside(mid, x)
            hi, lo = np.where(ins, mid, hi), np.where(ins, lo, mid)
        s = 0.5 * (lo + hi)
        out.append(at(s))
    return np.stack(out[::-1], axis=1), arc


def point_segment(p, a, b):
    """Distances of points p (..., 3) to segments [a, b] (..., 3), broadcast."""
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sweep_against_brute_force_capsules(seed):
    rng = np.random.default_rng(seed)
    path = chain(rng)
    sweep = hrmplan.MotionSweep3(path, 8, L, DW)
    _, arc = backbone(path, [8 * L], 8)
    tips = np.linspace(arc[8], arc[-1], 300)
    bbs, _ = backbone(path, tips, 8)
    spheres = []
    for _ in range(20):
        bb = bbs[rng.integers(len(bbs))]
        k = rng.integers(8)
        p = bb[k] + rng.uniform() * (bb[k + 1] - bb[k])
        r = rng.uniform(5, 40)
        d = rng.normal(size=3)
        spheres.append(np.concatenate([p + (DW + r + rng.uniform(20, 120)) * d / np.linalg.norm(d), [r]]))
    spheres = np.array(spheres)
    world = hrmplan.CollisionWorld3(spheres=spheres)
    res = hrmplan.motion_clearance(sweep, world)
    naive = hrmplan.motion_clearance(sweep, world, naive=True)
    assert res["on_body"].shape == (3,)
    # Every sphere against every link of every ladder backbone: (spheres, tips, links).
    p = spheres[:, None, None, :3]
    brute = float(np.min(point_segment(p, bbs[None, :, :-1], bbs[None, :, 1:]) - spheres[:, 3, None, None] - DW))
    if naive["distance"] <= 0:  # contact: the broad phase stops at the first one found
        assert res["distance"] <= 0 and brute <= 0.02 * L
        return
    assert res["distance"] == naive["distance"]
    assert res["obstacle"] == naive["obstacle"]
    assert res["exact"]
    # Never optimistic; within the cover bound plus the ladder's step.
    assert res["distance"] <= brute + 1e-9 * L
    assert res["distance"] >= brute - sweep.error_bound - 0.02 * L


def test_partial_corner_and_bad_input():
    c = hrmplan.CornerVolume3([-L, 0, 0], [0, 0, 0], [0, L, 0], L, DW, t_from=0.2, t_to=0.6)
    assert c.partial and c.part_count == 2
    assert c.part_points(0).shape[1] == 3
    with pytest.raises(hrmplan.InvalidArgument, match="t_from"):
        hrmplan.CornerVolume3([-L, 0, 0], [0, 0, 0], [0, L, 0], L, DW, t_from=0.7, t_to=0.6)
    with pytest.raises(hrmplan.InvalidArgument, match="path"):
        hrmplan.MotionSweep3(np.zeros((3, 2)), 2, L, DW)
