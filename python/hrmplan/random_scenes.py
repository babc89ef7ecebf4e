"""Seeded random cluttered scenes (``hrmplan-scene/1`` dicts) for property tests and long runs.

``random_cluttered_scene(seed)`` draws one scene of one of the families below (or of the family
you name) for the paper's robot (8 links of 128.5 mm, half width 25 mm, joint limit pi/2, the
constants of :mod:`hrmplan.scenes`). The same seed and arguments always give the same scene (numpy
``default_rng``). Every scene is valid for the reader (formats.md): the start backbone is straight
with its links exactly ``link_length`` apart, polygons are star-shaped about their centre
(vertices in angular order, so simple), arcs have
``start != end``. Except in the ``impossible`` family the start body keeps a positive clearance
(at least ``min_start_clearance``) to every obstacle and (by construction) wall, and the target disc of radius
``half_width`` is free. Everything is built in a local frame (tip at the origin heading +x) and
then moved by a random rigid motion, so no direction is special.

Families (``SCENE_FAMILIES``):

``open_field``
    Random circles (radius 15-90 mm) and star-shaped polygons (3-7 vertices) scattered in front of the
    arm; the target 0.5-1.6 m away within +-70 degrees of the heading.
``corridor``
    A corridor 160-360 mm wide (two polyline walls with mitred joins) with one or two bends of
    20-80 degrees, closed behind the base and beyond the target, with small circles inside.
``arc_corridor``
    An annular channel between two concentric arc walls 250-500 mm apart (like the paper's
    cavity), entered from its open end, with clutter circles inside.
``narrow_gap``
    A barrier (two rectangles, or a polyline wall with a slot) across the way, its gap 52-200 mm
    wide: from barely wider than the 50 mm link to about the 2 x 89.25 mm expanded size.
``near_start``
    Obstacles 0.5-15 mm from the start body (beside the links and just ahead of the tip) and
    obstacles 2-40 mm from the target disc.
``sharp_turn``
    A corridor 200-360 mm wide turning by 70-90 degrees (left or right) one to three links ahead
    of the tip, sometimes with a pillar inside the corner: near-90 degree node deflections.
``cavity``
    A random version of the paper's cavity (Sec. 5.1, :func:`hrmplan.scenes.build_cavity`): 3-6
    radial gates of three circles (radius 45-65 mm) 10-14 degrees apart, each with one gap of
    95-130 mm at a random place, with or without fillers; the target beyond a random gate.
``impossible``
    No plan exists: the target inside an obstacle, the way closed by a slot narrower than the
    link, or the target boxed in by a closed polyline wall.

3-D scenes: ``random_cluttered_scene3(seed)`` draws one of ``SCENE3_FAMILIES`` (``open_field3``,
``casing3``, ``pipe3``, ``gate3``, ``impossible3``: spheres, cylinders and boxes of any orientation,
mesh casings and pipes; see its docstring), with the same guarantees; its meshes travel in the
dict's ``_meshes`` and ``hrmplan.scenes.write_scene_dict`` writes them beside the scene file.

Lengths in mm, angles in radians.
"""

from __future__ import annotations

import math

import numpy as np

from .scenes import HALF_WIDTH, JOINT_LIMIT, LINK, LINKS, build_cavity

__all__ = ["SCENE_FAMILIES", "SCENE3_FAMILIES", "random_cluttered_scene", "random_cluttered_scene3", "random_scenes",
           "random_scenes3", "start_clearance", "start_clearance3"]

#: The scene families, in the order ``random_cluttered_scene(seed)`` cycles through by default.
SCENE_FAMILIES = ("open_field", "corridor", "arc_corridor", "narrow_gap", "near_start", "sharp_turn", "cavity",
                  "impossible")


# ---------------------------------------------------------------------------------------------
# Small geometry (local to the generator: used only to keep scenes valid and the start free)


def _seg_point_dist(p, a, b):
    d = b - a
    dd = float(d @ d)
    t = 0.0 if dd == 0 else min(max(float((p - a) @ d) / dd, 0.0), 1.0)
    return float(np.hypot(*(p - (a + t * d))))


def _seg_seg_dist(a0, a1, b0, b1):
    def cross(u, v):
        return u[0] * v[1] - u[1] * v[0]

    o1, o2 = cross(b1 - b0, a0 - b0), cross(b1 - b0, a1 - b0)
    o3, o4 = cross(a1 - a0, b0 - a0), cross(a1 - a0, b1 - a0)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return 0.0
    return min(_seg_point_dist(a0, b0, b1), _seg_point_dist(a1, b0, b1),
               _seg_point_dist(b0, a0, a1), _seg_point_dist(b1, a0, a1))


def _seg_chords_dist(a, b, p0, p1):
    """Distance from the segment [a, b] to the nearest of the segments [p0[i], p1[i]] (vectorised)."""
    def pt_seg(p, s0, s1):
        d = s1 - s0
        dd = np.sum(d * d, axis=-1)
        t = np.clip(np.sum((p - s0) * d, axis=-1) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
        return np.hypot(*np.moveaxis(p - (s0 + t[..., None] * d), -1, 0))

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    dist = np.minimum(np.minimum(pt_seg(a, p0, p1), pt_seg(b, p0, p1)),
                      np.minimum(pt_seg(p0, a, b), pt_seg(p1, a, b)))
    meet = (cross(p1 - p0, a - p0) * cross(p1 - p0, b - p0) < 0) & (cross(b - a, p0 - a) * cross(b - a, p1 - a) < 0)
    return float(np.where(meet, 0.0, dist).min())


def _inside_polygon(p, poly):
    """Even-odd rule (the generator's polygons are star-shaped, not always convex)."""
    inside = False
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        if (y0 > p[1]) != (y1 > p[1]) and p[0] < x0 + (p[1] - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _item_segment_dist(item, a, b):
    """Distance from the segment [a, b] to an obstacle or wall dict (0 when they meet)."""
    t = item["type"]
    if t == "circle":
        return max(_seg_point_dist(np.asarray(item["center"]), a, b) - item["radius"], 0.0)
    if t == "arc":
        # sampled finely (only used for rejection, with a slack of r (1 - cos(span / 1440)))
        c, r = np.asarray(item["center"]), item["radius"]
        ang = np.linspace(item["start"], item["end"], 721)
        arc = c + r * np.c_[np.cos(ang), np.sin(ang)]
        return _seg_chords_dist(a, b, arc[:-1], arc[1:])
    pts = np.asarray(item["points"], float)
    if t == "polygon":
        if _inside_polygon(a, pts) or _inside_polygon(b, pts):
            return 0.0
        return min(_seg_seg_dist(a, b, pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts)))
    return _seg_chords_dist(a, b, pts[:-1], pts[1:])


def start_clearance(scene: dict) -> float:
    """Smallest clearance of the start body (link capsules) of a scene dict to its obstacles and
    walls (arcs approximated by 720 chords: accurate to r (1 - cos(span / 1440)))."""
    bb = np.asarray(scene["start"]["backbone"], float)
    hw = scene["robot"]["half_width"]
    best = math.inf
    for item in list(scene.get("obstacles", [])) + list(scene.get("walls", [])):
        for k in range(len(bb) - 1):
            best = min(best, _item_segment_dist(item, bb[k], bb[k + 1]) - hw)
    return best


# ---------------------------------------------------------------------------------------------
# Builders in the local frame: start tip at the origin, heading +x, base at (-8 L, 0).


def _start_backbone():
    return np.c_[(np.arange(LINKS + 1) - LINKS) * LINK, np.zeros(LINKS + 1)]


def _circle(c, r):
    return {"type": "circle", "center": [float(c[0]), float(c[1])], "radius": float(r)}


def _polygon(pts):
    return {"type": "polygon", "points": [[float(x), float(y)] for x, y in pts]}


def _star_polygon(rng, c, size):
    """3-7 vertices in angular order about c, consecutive ones less than 180 degrees apart (so c
    sees every edge from inside: the polygon is star-shaped about c, hence simple)."""
    n = int(rng.integers(3, 8))
    step = 2 * math.pi / n
    ang = rng.uniform(0, 2 * math.pi) + step * (np.arange(n) + rng.uniform(-0.2, 0.2, n))
    rad = size * rng.uniform(0.6, 1.0, n)
    return _polygon(np.asarray(c) + np.c_[rad * np.cos(ang), rad * np.sin(ang)])


def _rect(x0, y0, x1, y1):
    return _polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def _polyline(pts):
    return {"type": "polyline", "points": [[float(x), float(y)] for x, y in pts]}


def _offset_polyline(center, off):
    """The polyline at signed distance `off` (left positive) of `center`, with mitred joins."""
    c = np.asarray(center, float)
    d = np.diff(c, axis=0)
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    nrm = np.c_[-d[:, 1], d[:, 0]]
    out = [c[0] + off * nrm[0]]
    for i in range(1, len(c) - 1):
        m = nrm[i - 1] + nrm[i]
        m /= np.hypot(*m)
        out.append(c[i] + off * m / float(m @ nrm[i]))
    out.append(c[-1] + off * nrm[-1])
    return np.array(out)


def _closed_corridor(center, width):
    """Walls of a corridor of `width` around the polyline `center`, closed at both ends."""
    left = _offset_polyline(center, width / 2)
    right = _offset_polyline(center, -width / 2)
    ring = np.vstack([left, right[::-1], left[:1]])
    return [_polyline(ring)]


def _turning_center(rng, first, turns, seg_range, back=LINKS * LINK + 150.0):
    """Corridor centre line: from behind the base, straight to x = first, then `turns`
    (deflections in rad) with segments drawn from seg_range; returns (points, end point)."""
    pts = [np.array([-back, 0.0]), np.array([first, 0.0])]
    heading = 0.0
    for t in turns:
        heading += t
        length = rng.uniform(*seg_range)
        pts.append(pts[-1] + length * np.array([math.cos(heading), math.sin(heading)]))
    return np.array(pts), heading


def _clutter_in_corridor(rng, center, width, n, r_range):
    obs = []
    c = np.asarray(center)
    cum = np.r_[0, np.cumsum(np.hypot(*np.diff(c, axis=0).T))]
    for _ in range(n):
        s = rng.uniform(cum[1] * 0.3 if cum[1] > 0 else 0, cum[-1])
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(c) - 2)
        u = (s - cum[i]) / (cum[i + 1] - cum[i])
        p = c[i] + u * (c[i + 1] - c[i])
        d = (c[i + 1] - c[i]) / (cum[i + 1] - cum[i])
        r = rng.uniform(*r_range)
        lateral = rng.uniform(-1, 1) * (width / 2 - r)
        obs.append(_circle(p + lateral * np.array([-d[1], d[0]]), r))
    return obs


def _open_field(rng):
    dist, ang = rng.uniform(500, 1600), math.radians(rng.uniform(-70, 70))
    target = dist * np.array([math.cos(ang), math.sin(ang)])
    obs = []
    for _ in range(int(rng.integers(4, 13))):
        c = np.array([rng.uniform(-150, 1800), rng.uniform(-900, 900)])
        if rng.random() < 0.5:
            obs.append(_circle(c, rng.uniform(15, 90)))
        else:
            obs.append(_star_polygon(rng, c, rng.uniform(25, 110)))
    return target, obs, []


def _corridor(rng):
    width = rng.uniform(160, 360)
    turns = [math.radians(rng.uniform(20, 80)) * rng.choice([-1, 1]) for _ in range(int(rng.integers(1, 3)))]
    center, heading = _turning_center(rng, rng.uniform(100, 500), turns, (450, 900))
    end = center[-1]
    target = end - rng.uniform(100, 250) * np.array([math.cos(heading), math.sin(heading)])
    walls = _closed_corridor(center, width)
    obs = _clutter_in_corridor(rng, center, width, int(rng.integers(0, 4)), (8, 30))
    return target, obs, walls


def _arc_corridor(rng):
    inner = rng.uniform(700, 1500)
    width = rng.uniform(250, 500)
    outer = inner + width
    mid = 0.5 * (inner + outer)
    # Channel around the origin O = (0, -mid) shifted so that the arm enters its open end at
    # angle 90 deg (local frame: the channel's mid radius passes through the start tip going +x
    # means the centre is at (0, -mid) and the channel runs clockwise). Mirror it to run
    # counter-clockwise half the time.
    sign = rng.choice([-1.0, 1.0])
    c = np.array([0.0, -sign * mid])
    span = math.radians(rng.uniform(50, 110))
    a_open = math.pi / 2 if sign > 0 else -math.pi / 2
    # the channel starts 30 mm behind the tip (the arm comes in from its open end)
    a_enter = a_open + sign * (30.0 / mid)
    if sign > 0:   # clockwise in angle: arcs from a_enter - span to a_enter
        start, end = a_enter - span, a_enter
    else:
        start, end = a_enter, a_enter + span
    walls = [{"type": "arc", "center": [float(c[0]), float(c[1])], "radius": float(inner), "start": float(start), "end": float(end)},
             {"type": "arc", "center": [float(c[0]), float(c[1])], "radius": float(outer), "start": float(start), "end": float(end)}]
    a_close = start if sign > 0 else end
    u = np.array([math.cos(a_close), math.sin(a_close)])
    walls.append(_polyline([c + (inner - 10) * u, c + (outer + 10) * u]))
    a_t = a_close + sign * rng.uniform(0.15, 0.6) * span
    target = c + mid * np.array([math.cos(a_t), math.sin(a_t)])
    obs = []
    for _ in range(int(rng.integers(0, 5))):
        a = a_enter - sign * rng.uniform(0.1, 0.95) * span
        r = rng.uniform(20, 60)
        rr = rng.uniform(inner + r, outer - r)
        obs.append(_circle(c + rr * np.array([math.cos(a), math.sin(a)]), r))
    return target, obs, walls


def _narrow_gap(rng):
    gap = rng.uniform(52, 200)
    x = rng.uniform(150, 700)
    y0 = rng.uniform(-120, 120)
    thick = rng.uniform(10, 60)
    half_len = rng.uniform(400, 800)
    top, bottom = y0 + gap / 2 + half_len, y0 - gap / 2 - half_len
    far = x + rng.uniform(500, 1100)
    target = np.array([far - rng.uniform(100, 400), rng.uniform(bottom + 60, top - 60)])
    # the barrier spans a closed box (walls), so that the way on is the gap
    walls = [_polyline([(-LINKS * LINK - 150, bottom), (far, bottom), (far, top), (-LINKS * LINK - 150, top),
                        (-LINKS * LINK - 150, bottom)])]
    if rng.random() < 0.5:
        obs = [_rect(x, y0 + gap / 2, x + thick, top), _rect(x, bottom, x + thick, y0 - gap / 2)]
    else:
        obs = []
        walls += [_polyline([(x, top), (x, y0 + gap / 2), (x + thick, y0 + gap / 2), (x + thick, top)]),
                  _polyline([(x + thick, bottom), (x + thick, y0 - gap / 2), (x, y0 - gap / 2), (x, bottom)])]
    for _ in range(int(rng.integers(0, 4))):
        c = np.array([rng.uniform(x + thick + 80, far), rng.uniform(bottom, top)])
        obs.append(_circle(c, rng.uniform(15, 50)))
    return target, obs, walls


def _near_start(rng):
    bb = _start_backbone()
    hw = HALF_WIDTH
    obs = []
    for _ in range(int(rng.integers(2, 6))):
        k = int(rng.integers(0, LINKS))
        p = bb[k] + rng.uniform(0.1, 0.9) * (bb[k + 1] - bb[k])
        side = rng.choice([-1.0, 1.0])
        gap = rng.uniform(0.5, 15.0)
        r = rng.uniform(10, 60)
        obs.append(_circle(p + side * np.array([0.0, hw + gap + r]), r))
    # just ahead of the tip, off the heading
    r = rng.uniform(15, 50)
    ang = rng.uniform(-1.2, 1.2)
    d = hw + rng.uniform(0.5, 15.0) + r
    obs.append(_circle(d * np.array([math.cos(ang), math.sin(ang)]), r))
    dist, a = rng.uniform(400, 1400), math.radians(rng.uniform(-60, 60))
    target = dist * np.array([math.cos(a), math.sin(a)])
    for _ in range(int(rng.integers(1, 4))):
        r = rng.uniform(15, 60)
        ang = rng.uniform(0, 2 * math.pi)
        d = hw + rng.uniform(2.0, 40.0) + r
        obs.append(_circle(target + d * np.array([math.cos(ang), math.sin(ang)]), r))
    return target, obs, []


def _sharp_turn(rng):
    width = rng.uniform(200, 360)
    turn = math.radians(rng.uniform(70, 90)) * rng.choice([-1, 1])
    first = rng.uniform(1, 3) * LINK
    center, heading = _turning_center(rng, first, [turn], (700, 1100))
    target = center[-1] - rng.uniform(120, 300) * np.array([math.cos(heading), math.sin(heading)])
    walls = _closed_corridor(center, width)
    obs = []
    if rng.random() < 0.5:
        # a pillar inside the corner, near the inner wall's corner
        inner = _offset_polyline(center, math.copysign(width / 2, turn))[1]
        r = rng.uniform(10, 35)
        toward = center[1] - inner
        toward /= np.hypot(*toward)
        obs.append(_circle(inner + toward * (r + rng.uniform(2, 20)), r))
    return target, obs, walls


def _cavity(rng):
    n = int(rng.integers(3, 7))
    angles = 82.0 - np.cumsum(np.r_[0.0, rng.uniform(10, 14, n - 1)])
    spec = [(float(a), int(rng.integers(0, 4)), float(rng.uniform(95, 130))) for a in angles]
    inner = float(rng.uniform(900, 1100))
    d = build_cavity(spec, inner=inner, outer=inner + 500.0, radius=float(rng.uniform(45, 65)),
                     target_deg=float(angles[int(rng.integers(0, n))] - rng.uniform(3, 8)),
                     fillers=bool(rng.random() < 0.5))
    # build_cavity's start tip is at (-20, mid) heading +x: move it to the local frame's origin
    tip = np.asarray(d["start"]["backbone"][-1], float)
    scene = {"target": d["target"], "obstacles": d["obstacles"], "walls": d["walls"]}
    scene = _transform(dict(scene, start={"backbone": d["start"]["backbone"]}), 0.0, -tip)
    return np.asarray(scene["target"]), scene["obstacles"], scene["walls"]


def _impossible(rng):
    kind = int(rng.integers(0, 3))
    if kind == 0:      # the target inside an obstacle
        target = np.array([rng.uniform(500, 1400), rng.uniform(-400, 400)])
        r = rng.uniform(40, 120)
        obs = [_circle(target + rng.uniform(0, 0.5) * r * np.array([1.0, 0.0]), r)]
        t2, more, _ = _open_field(rng)
        return target, obs + more[:4], []
    if kind == 1:      # a closed corridor whose only way on is a slot narrower than the link
        slot = rng.uniform(5, 2 * HALF_WIDTH - 2)
        x = rng.uniform(200, 700)
        half = rng.uniform(180, 300)
        walls = [_polyline([(-LINKS * LINK - 200, -half), (x + 900, -half), (x + 900, half),
                            (-LINKS * LINK - 200, half), (-LINKS * LINK - 200, -half)])]
        y0 = rng.uniform(-half + slot, half - slot)
        obs = [_rect(x, y0 + slot / 2, x + 40, half), _rect(x, -half, x + 40, y0 - slot / 2)]
        return np.array([x + rng.uniform(200, 700), rng.uniform(-half + 60, half - 60)]), obs, walls
    # the target boxed in by a closed polyline wall
    target = np.array([rng.uniform(600, 1400), rng.uniform(-400, 400)])
    h = rng.uniform(60, 200)
    box = [target + np.array(v) * h for v in ((-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1))]
    return target, [], [_polyline(box)]


_BUILDERS = {"open_field": _open_field, "corridor": _corridor, "arc_corridor": _arc_corridor,
             "narrow_gap": _narrow_gap, "near_start": _near_start, "sharp_turn": _sharp_turn,
             "cavity": _cavity, "impossible": _impossible}


def _transform(scene: dict, angle: float, shift: np.ndarray) -> dict:
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])

    def pt(p):
        q = R @ np.asarray(p, float) + shift
        return [float(q[0]), float(q[1])]

    scene["start"]["backbone"] = [pt(p) for p in scene["start"]["backbone"]]
    scene["target"] = pt(scene["target"])
    for o in scene["obstacles"]:
        if o["type"] == "circle":
            o["center"] = pt(o["center"])
        else:
            o["points"] = [pt(p) for p in o["points"]]
    for w in scene["walls"]:
        if w["type"] == "arc":
            w["center"] = pt(w["center"])
            w["start"] = float(w["start"] + angle)
            w["end"] = float(w["end"] + angle)
        else:
            w["points"] = [pt(p) for p in w["points"]]
    return scene


def random_cluttered_scene(seed: int, family: str | None = None, *, min_start_clearance: float = 0.5,
                           transform: bool = True, half_width: float = HALF_WIDTH,
                           joint_limit: float = JOINT_LIMIT) -> dict:
    """One random scene as an ``hrmplan-scene/1`` dict (JSON-ready; read it with
    ``hrmplan.parse_scene(json.dumps(d))``).

    Args:
        seed: the seed (any int >= 0); the scene is a pure function of (seed, family, options).
        family: one of ``SCENE_FAMILIES``; None picks ``SCENE_FAMILIES[seed % len(SCENE_FAMILIES)]``.
        min_start_clearance: obstacles closer than this (mm) to the start body are dropped.
        transform: move the scene by a random rotation and translation (within +-2 m).
        half_width, joint_limit: the robot's (default the paper's 25 mm and pi/2; the layouts are
            drawn for the paper's robot, other values stress the planner with the same scenes).

    Returns:
        dict with the scene keys plus ``name`` ("random-<family>-<seed>"), ``family``, ``seed``
        and ``possible`` (False for the impossible family: no plan exists; True means only that
        nothing was built to block the way).
    """
    if family is None:
        family = SCENE_FAMILIES[int(seed) % len(SCENE_FAMILIES)]
    if family not in _BUILDERS:
        raise ValueError(f"[hrmplan] random_cluttered_scene: family {family!r} unknown, expected one of "
                         f"{list(SCENE_FAMILIES)}")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"[hrmplan] random_cluttered_scene: seed must be an int >= 0, got {seed!r}")
    rng = np.random.default_rng([int(seed), SCENE_FAMILIES.index(family)])
    target, obstacles, walls = _BUILDERS[family](rng)
    bb = _start_backbone()
    scene = {
        "format": "hrmplan-scene/1",
        "name": f"random-{family}-{seed}",
        "family": family,
        "seed": int(seed),
        "possible": family != "impossible",
        "units": "mm",
        "dimension": 2,
        "robot": {"links": LINKS, "link_length": LINK, "half_width": float(half_width),
                  "joint_limit": float(joint_limit)},
        "start": {"backbone": [[float(x), float(y)] for x, y in bb]},
        "target": [float(target[0]), float(target[1])],
        "tolerance": 5.0,
        "obstacles": [],
        "walls": walls,
    }
    for o in obstacles:
        ok = all(_item_segment_dist(o, bb[k], bb[k + 1]) - half_width >= min_start_clearance for k in range(LINKS))
        # keep the target disc free (except where the family puts the target inside on purpose)
        if ok and family != "impossible":
            ok = _item_segment_dist(o, target, target) > half_width
        if ok:
            scene["obstacles"].append(o)
    if transform:
        scene = _transform(scene, float(rng.uniform(-math.pi, math.pi)), rng.uniform(-2000, 2000, 2))
    return scene


def random_scenes(count: int, first_seed: int = 0, families=None, **options) -> list[dict]:
    """``count`` scenes of seeds first_seed, first_seed+1, ... cycling through ``families``
    (default ``SCENE_FAMILIES``)."""
    families = list(SCENE_FAMILIES if families is None else families)
    return [random_cluttered_scene(first_seed + i, families[i % len(families)], **options) for i in range(count)]


# ---------------------------------------------------------------------------------------------
# 3-D scenes (dimension 3): the same idea, for the 3-D planner. Built in a local frame (start
# tip at the origin heading +x, base plane z = 0), then moved by a random turn about +z and a
# random shift (x, y within +-2 m, z within +-0.5 m), so that the base plane stays horizontal.

#: The 3-D scene families, in the order ``random_cluttered_scene3(seed)`` cycles through.
SCENE3_FAMILIES = ("open_field3", "casing3", "pipe3", "gate3", "impossible3")


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _random_rotation(rng) -> np.ndarray:
    q = _unit(rng.normal(size=4))
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _sphere3(c, r):
    return {"type": "sphere", "center": [float(x) for x in c], "radius": float(r)}


def _cylinder3(c, axis, r, length):
    return {"type": "cylinder", "center": [float(x) for x in c], "axis": [float(x) for x in _unit(axis)],
            "radius": float(r), "length": float(length)}


def _box3(c, size, R):
    return {"type": "box", "center": [float(x) for x in c], "size": [float(x) for x in size],
            "rotation": [[float(x) for x in row] for row in np.asarray(R)]}


def _convex3(rng, c, size):
    """A random sphere, cylinder (any axis) or box (any rotation) of about ``size`` at c."""
    k = int(rng.integers(0, 3))
    if k == 0:
        return _sphere3(c, size)
    if k == 1:
        return _cylinder3(c, rng.normal(size=3), size * rng.uniform(0.3, 0.7), size * rng.uniform(1.5, 5.0))
    return _box3(c, size * rng.uniform(0.4, 1.6, 3), _random_rotation(rng))


def _item3_segment_clearance(item, a, b, mesh=None) -> float:
    """Signed distance from the segment [a, b] to an obstacle dict (a mesh's (vertices,
    triangles) passed as ``mesh``), with the checker's exact (or within 1e-7 L) distances."""
    from . import check3 as c3

    a, b = np.asarray(a, float)[None], np.asarray(b, float)[None]
    t = item["type"]
    if t == "sphere":
        return float(c3.segment_sphere_clearance(a, b, np.asarray(item["center"]), item["radius"])[0])
    tol = 1e-7 * LINK
    if t == "cylinder":
        return float(c3.segment_cylinder_distance(a, b, np.asarray(item["center"]), _unit(item["axis"]),
                                                  item["radius"], item["length"] / 2, tol)[0])
    if t == "box":
        return float(c3.segment_box_distance(a, b, np.asarray(item["center"]), np.asarray(item["rotation"]),
                                             np.asarray(item["size"]) / 2, tol)[0])
    from .meshes import closed_edges

    v, tri = mesh
    return float(c3.segment_mesh_distance(a, b, c3.Mesh(np.asarray(v), np.asarray(tri), closed_edges(tri)))[0])


def start_clearance3(scene: dict) -> float:
    """Smallest clearance of the start body (link capsules) of a 3-D scene dict to its obstacles
    (meshes from the dict's ``_meshes``), with the checker's distances."""
    bb = np.asarray(scene["start"]["backbone"], float)
    hw = scene["robot"]["half_width"]
    meshes = scene.get("_meshes", {})
    best = math.inf
    for o in scene["obstacles"]:
        m = meshes.get(o.get("file")) if o["type"] == "mesh" else None
        for k in range(len(bb) - 1):
            best = min(best, _item3_segment_clearance(o, bb[k], bb[k + 1], m) - hw)
    return best


def _open_field3(rng, b):
    dist, ang = rng.uniform(500, 1600), math.radians(rng.uniform(-70, 70))
    target = np.array([dist * math.cos(ang), dist * math.sin(ang), rng.uniform(-250, 250)])
    for _ in range(int(rng.integers(4, 13))):
        c = np.array([rng.uniform(-150, 1800), rng.uniform(-900, 900), rng.uniform(-400, 400)])
        b.obstacles.append(_convex3(rng, c, rng.uniform(20, 110)))
    return target


def _casing3(rng, b):
    """A random cavity3d: a duct of mesh casings about a vertical axis, random gates of vertical
    struts with one 95-130 mm gap each, sometimes a slot gate of two radial vanes (a 110-140 mm
    slot above or below the base plane) after them; the target beyond a random gate."""
    from .scenes import _duct, _gate

    inner = float(rng.uniform(900, 1100))
    width = float(rng.uniform(400, 500))
    outer, mid = inner + width, inner + 0.5 * width
    r = float(rng.uniform(45, 65))
    zf, zc = -float(rng.uniform(60, 320)), float(rng.uniform(200, 450))
    # the duct in a frame whose centre is at (0, -mid): the mouth at 90 degrees is just ahead of the tip
    n = int(rng.integers(2, 5))
    angles = 82.0 - np.cumsum(np.r_[0.0, rng.uniform(11, 15, n - 1)])
    lo = math.radians(float(angles[-1]) - 30.0)
    _duct(b, inner, outer, lo, math.radians(90.0), zf, zc)
    for a in angles:
        pos, gap = int(rng.integers(0, 4)), float(rng.uniform(95, 130))
        free = width - 6 * r
        if free - gap < 3 * 4.0:  # keep the other spacings >= 4 mm
            gap = free - 12.0
        for rad in _gate(inner, outer, r, pos, gap):
            ar = math.radians(float(a))
            b.obstacles.append(_cylinder3((rad * math.cos(ar), rad * math.sin(ar), 0.5 * (zf + zc)), (0, 0, 1), r,
                                          zc - zf + 20.0))
    a_t = float(angles[int(rng.integers(0, n))]) - rng.uniform(4, 8)
    z_t = 0.0
    slot, s0 = float(rng.uniform(110, 140)), float(rng.uniform(60, 90))
    room_up, room_down = zc - (s0 + slot) >= 10.0, -(s0 + slot) - zf >= 10.0
    if rng.random() < 0.6 and (room_up or room_down):
        # a slot gate: two radial vanes (cylinders across the whole width, into both casings),
        # 4 mm into the floor and the ceiling, leaving only the slot [z0, z1] off the base plane
        up = room_up if not room_down else (room_up and rng.random() < 0.5)
        z0, z1 = (s0, s0 + slot) if up else (-s0 - slot, -s0)
        av = math.radians(float(angles[-1]) - 14.0)
        u = (math.cos(av), math.sin(av), 0.0)
        r1, r2 = 0.5 * (z0 - zf + 4.0), 0.5 * (zc + 4.0 - z1)
        for zv, rv in ((z0 - r1, r1), (z1 + r2, r2)):
            b.obstacles.append(_cylinder3((mid * u[0], mid * u[1], zv), u, rv, width + 20.0))
        a_t = math.degrees(av) - rng.uniform(6, 10)
        z_t = 0.5 * (z0 + z1)
    t = math.radians(a_t)
    target = np.array([mid * math.cos(t), mid * math.sin(t), z_t])
    return target, np.array([20.0, -mid, 0.0])  # the duct's axis to (20, -mid): its mouth 20 mm ahead of the tip


def _pipe3(rng, b):
    """A random tube mesh (radius 110-180 mm) with 1-3 elbows in the base plane and, half the
    time, a last one pitching up or down by 20-70 degrees; the target on the centre line past
    the last elbow."""
    from .meshes import tube
    from .scenes import _pipe_centerline

    radius = float(rng.uniform(110, 180))
    legs = [("straight", float(rng.uniform(150, 600)))]
    heading = 0.0
    for _ in range(int(rng.integers(1, 4))):
        turn = float(rng.uniform(30, 90) * rng.choice([-1, 1]))
        if abs(heading + turn) > 120.0:  # never back towards the start
            turn = -turn
        heading += turn
        legs += [("elbow", float(rng.uniform(350, 700)), turn, "z"), ("straight", float(rng.uniform(150, 500)))]
    if rng.random() < 0.5:
        legs += [("elbow", float(rng.uniform(300, 600)), float(rng.uniform(20, 70) * rng.choice([-1, 1])), "up"),
                 ("straight", float(rng.uniform(300, 500)))]
    pts, ends = _pipe_centerline(legs, start=(30.0, 0.0, 0.0))
    v, t, _ = tube(pts, radius, 32)
    b.mesh("pipe", (v, t), "pipe")
    last = pts[ends[len(legs) - 2]]
    return last + _unit(pts[-1] - last) * rng.uniform(100, 250)


def _gate3(rng, b):
    """A wall (two or four boxes) across the way with a gap 52-200 mm wide, a vertical slot, a
    horizontal slot or a square hole, centred on the base plane or (a hole) up to 200 mm above
    or below it; clutter behind it."""
    x = rng.uniform(150, 700)
    thick = rng.uniform(10, 60)
    gap = rng.uniform(52, 200)
    half = rng.uniform(500, 900)
    kind = int(rng.integers(0, 3))
    yc = rng.uniform(-150, 150)
    zc = rng.uniform(-200, 200) if kind == 2 else 0.0
    R = np.eye(3)

    def slab(y0, y1, z0, z1):
        b.obstacles.append(_box3(((x + thick / 2), (y0 + y1) / 2, (z0 + z1) / 2), (thick, y1 - y0, z1 - z0), R))

    if kind == 0:      # vertical slot
        slab(yc + gap / 2, half, -half, half)
        slab(-half, yc - gap / 2, -half, half)
    elif kind == 1:    # horizontal slot at the base plane
        slab(-half, half, gap / 2, half)
        slab(-half, half, -half, -gap / 2)
    else:              # a square hole
        slab(-half, half, zc + gap / 2, half)
        slab(-half, half, -half, zc - gap / 2)
        slab(yc + gap / 2, half, zc - gap / 2, zc + gap / 2)
        slab(-half, yc - gap / 2, zc - gap / 2, zc + gap / 2)
    far = x + rng.uniform(300, 700)
    for _ in range(int(rng.integers(0, 4))):
        c = np.array([rng.uniform(x + thick + 80, far + 300), rng.uniform(-half, half), rng.uniform(-300, 300)])
        b.obstacles.append(_convex3(rng, c, rng.uniform(15, 50)))
    return np.array([far, rng.uniform(-300, 300), zc if kind == 2 else rng.uniform(-100, 100)])


def _impossible3(rng, b):
    """No plan exists: the target inside a solid (a sphere, a box, a closed box mesh), or in a
    capped pipe closed by a plate whose only opening is a hole narrower than the link."""
    from .meshes import box_mesh, ring_plate, tube

    kind = int(rng.integers(0, 3))
    target = np.array([rng.uniform(500, 1400), rng.uniform(-400, 400), rng.uniform(-200, 200)])
    if kind == 0:
        size = rng.uniform(60, 160)
        o = _sphere3(target + rng.uniform(-0.3, 0.3, 3) * size, size) if rng.random() < 0.5 else \
            _box3(target + rng.uniform(-0.2, 0.2, 3) * size, rng.uniform(1.4, 2.5, 3) * size, _random_rotation(rng))
        b.obstacles.append(o)
        _open_field3(rng, b)
        return target
    if kind == 1:
        b.mesh("block", box_mesh(target + rng.uniform(-20, 20, 3), rng.uniform(120, 400, 3), _random_rotation(rng)),
               "closed box mesh")
        return target
    radius, length = rng.uniform(100, 170), rng.uniform(900, 1500)
    at = rng.uniform(250, 0.6 * length)
    hole = rng.uniform(5, 2 * HALF_WIDTH - 2)
    xs = np.array([30.0, 30.0 + at, 30.0 + length])
    pts = np.c_[xs, np.zeros_like(xs), np.zeros_like(xs)]
    v, t, rings = tube(pts, radius, 32, cap_end=True)
    b.mesh("pipe", (v, t), "pipe (capped)")
    k = int(np.searchsorted(xs, 30.0 + at))
    b.mesh("plate", ring_plate(pts[k], (1.0, 0.0, 0.0), hole / 2, radius, outer=rings[k]), "plate")
    return np.array([30.0 + at + rng.uniform(0.3, 0.9) * (length - at), 0.0, 0.0])


_BUILDERS3 = {"open_field3": _open_field3, "casing3": _casing3, "pipe3": _pipe3, "gate3": _gate3,
              "impossible3": _impossible3}


def _transform3(scene: dict, angle: float, shift) -> dict:
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    shift = np.asarray(shift, float)

    def pt(p):
        return [float(x) for x in R @ np.asarray(p, float) + shift]

    scene["start"]["backbone"] = [pt(p) for p in scene["start"]["backbone"]]
    scene["target"] = pt(scene["target"])
    for o in scene["obstacles"]:
        if o["type"] in ("sphere", "cylinder", "box"):
            o["center"] = pt(o["center"])
        if o["type"] == "cylinder":
            o["axis"] = [float(x) for x in R @ np.asarray(o["axis"])]
        if o["type"] == "box":
            o["rotation"] = [[float(x) for x in row] for row in R @ np.asarray(o["rotation"])]
    scene["_meshes"] = {f: (np.asarray(v) @ R.T + shift, t) for f, (v, t) in scene["_meshes"].items()}
    return scene


def random_cluttered_scene3(seed: int, family: str | None = None, *, min_start_clearance: float = 0.5,
                            transform: bool = True) -> dict:
    """One random 3-D scene as an ``hrmplan-scene/1`` dict with ``dimension: 3``, for the paper's
    robot; write it with ``hrmplan.scenes.write_scene_dict(scene, path)`` (which writes the meshes
    it carries under ``_meshes`` beside it, as ``meshes/random3-<family>-<seed>_<part>.stl``).

    Families (``SCENE3_FAMILIES``): ``open_field3`` (random spheres, cylinders and boxes of any
    orientation in front of the arm, the target 0.5-1.6 m away, up to 250 mm off the base plane),
    ``casing3`` (a random ``cavity3d``: mesh casings, floor and ceiling, 2-4 gates of vertical
    struts with 95-130 mm gaps, sometimes a slot gate of radial vanes above or below the base
    plane), ``pipe3`` (a tube mesh with 1-3 elbows in the base plane and sometimes one pitching
    near its end), ``gate3`` (a wall of boxes with a slot or a hole 52-200 mm wide, the hole up to
    200 mm off the base plane) and ``impossible3`` (no plan exists: the target inside a solid or
    a closed mesh, or behind a plate whose only hole is narrower than the link).

    Same seed and arguments, same scene. Except in ``impossible3``, convex obstacles closer than
    ``min_start_clearance`` (mm) to the start body or touching the target's ball of radius
    half_width are dropped; meshes are built clear of both. Returns the dict with ``name``,
    ``family``, ``seed``, ``possible`` (False for ``impossible3``; True means only that nothing
    was built to block the way) and ``_meshes``.
    """
    from .scenes import _robot, _Scene3Builder, _straight_backbone3

    if family is None:
        family = SCENE3_FAMILIES[int(seed) % len(SCENE3_FAMILIES)]
    if family not in _BUILDERS3:
        raise ValueError(f"[hrmplan] random_cluttered_scene3: family {family!r} unknown, expected one of "
                         f"{list(SCENE3_FAMILIES)}")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"[hrmplan] random_cluttered_scene3: seed must be an int >= 0, got {seed!r}")
    rng = np.random.default_rng([int(seed), 100 + SCENE3_FAMILIES.index(family)])
    name = f"random3-{family}-{seed}"
    b = _Scene3Builder(name)
    out = _BUILDERS3[family](rng, b)
    target, shift = (out, None) if not isinstance(out, tuple) else out
    bb = np.asarray(_straight_backbone3((0.0, 0.0, 0.0)))
    if shift is not None:  # the family built its scene about another origin: move it to the local frame
        for o in b.obstacles:
            if "center" in o:
                o["center"] = [float(x) for x in np.asarray(o["center"]) + shift]
        b.meshes = {f: (v + shift, t) for f, (v, t) in b.meshes.items()}
        target = target + shift
    scene = {
        "format": "hrmplan-scene/1", "name": name, "family": family, "seed": int(seed),
        "possible": family != "impossible3", "units": "mm", "dimension": 3, "robot": _robot(),
        "start": {"backbone": bb.tolist()}, "target": [float(x) for x in target], "tolerance": 5.0,
        "obstacles": [], "_meshes": b.meshes,
    }
    for o in b.obstacles:
        if o["type"] != "mesh":
            ok = all(_item3_segment_clearance(o, bb[k], bb[k + 1]) - HALF_WIDTH >= min_start_clearance
                     for k in range(LINKS))
            if ok and family != "impossible3":
                ok = _item3_segment_clearance(o, target, target) > HALF_WIDTH
            if not ok:
                continue
        scene["obstacles"].append(o)
    if transform:
        scene = _transform3(scene, float(rng.uniform(-math.pi, math.pi)),
                            np.r_[rng.uniform(-2000, 2000, 2), rng.uniform(-500, 500)])
    return scene


def random_scenes3(count: int, first_seed: int = 0, families=None, **options) -> list[dict]:
    """``count`` 3-D scenes of seeds first_seed, first_seed+1, ... cycling through ``families``
    (default ``SCENE3_FAMILIES``)."""
    families = list(SCENE3_FAMILIES if families is None else families)
    return [random_cluttered_scene3(first_seed + i, families[i % len(families)], **options) for i in range(count)]
