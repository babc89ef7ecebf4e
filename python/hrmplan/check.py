"""The independent plan checker: the referee of the planner and of the safety envelopes.

It re-derives the follow-the-leader motion from the plan's ``path`` alone, as formats.md
defines it, samples it finely and measures the exact clearance of every link capsule to
every obstacle and wall. Everything here is pure Python + numpy and written independently of
the C++ library: it uses neither the C++ motion (``FollowTheLeader``) nor any envelope or
collision code. (It does use the C++ *readers* to load and validate files, so that bad input is
reported the same way everywhere.)

The motion, computed differently from the C++ walk-back search: backbone point j is the point
of the path polyline with the *largest arc length below its successor's* that lies exactly one
``link_length`` (chord) from the successor. All circle/segment intersections are solved at once
for every sample and segment, and the largest admissible arc length is kept.

Between the samples the clearance is certified, not assumed: every backbone point slides forward
along the polyline, so between two samples it moves at most the arc length it travelled, and a
capsule clearance can drop by at most that much; intervals where this bound is not positive are
bisected until it is, or until a sample shows the contact (``_certify``). A contact that lies only
between the regular samples (a trailing link swinging fast through a 90 degree corner) is
therefore found, and ``extra["clearance_lower_bound"]`` is a proven lower bound of the motion's
clearance.

Conventions: lengths in the scene's unit, angles in radians, ``s`` the tip's arc length from the
start tip ``path[links]``. Links are numbered 1..links from the base (link k joins backbone points
k-1 and k), obstacles and walls by their index in the scene file. A clearance is the distance
between a link capsule (the link's segment grown by ``half_width``) and the obstacle or wall; the
body must keep it > 0. Negative values mean contact (their magnitude is only indicative when the
centre line enters a polygon).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["CheckResult", "check_plan", "ftl_backbones", "DEFAULT_SAMPLES_PER_LINK"]

#: Default number of tip positions per link length of travel (every node is sampled too).
DEFAULT_SAMPLES_PER_LINK = 50

_SPACING_TOL = 1e-6      # formats.md: node spacing within 1e-6 relative
_FRAME_TOL = 1e-4        # formats.md: a frame's backbone matches the motion within 1e-4 L
_ANGLE_EPS = 1e-9        # slack on angle limits (rad)
_HALF_PI = math.pi / 2
_TWO_PI = 2 * math.pi


# --------------------------------------------------------------------------------------------
# Result


@dataclass
class CheckResult:
    """What the checker found. ``ok`` is True when ``problems`` is empty.

    ``min_clearance_at`` / ``min_self_clearance_at`` / ``first_contact`` are dicts with keys
    ``s`` (tip arc length), ``link`` (1-based), ``kind`` ("obstacle", "wall" or "link"),
    ``index`` (obstacle/wall index, or the other link's 1-based number) and ``what`` (a
    readable name such as "obstacle 0 (circle)").
    """

    ok: bool
    problems: list[str]
    samples: int
    samples_per_link: int
    min_clearance: float
    min_clearance_at: dict | None
    min_self_clearance: float
    min_self_clearance_at: dict | None
    first_contact: dict | None
    tip_error: float
    tolerance: float
    status: str
    max_joint_angle: float
    max_joint_angle_at: dict | None
    max_node_deflection: float
    joint_limit: float
    max_frame_error: float
    planner_min_clearance: float | None
    units: str = "mm"
    extra: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok

    def to_dict(self) -> dict:
        """A JSON-serialisable dict of every field."""
        out = {}
        for k, v in self.__dict__.items():
            if isinstance(v, float) and not math.isfinite(v):
                v = None if math.isnan(v) else ("inf" if v > 0 else "-inf")
            out[k] = v
        return out

    def __getitem__(self, key: str) -> Any:  # dict-style access as well
        return getattr(self, key)

    def summary(self) -> str:
        """A few human-readable lines."""
        u = self.units
        lines = [f"{'PASS' if self.ok else 'FAIL'}: plan status {self.status}, "
                 f"{self.samples} samples ({self.samples_per_link} per link)"]

        def where(at):
            if not at:
                return ""
            return f" at s = {at['s']:.6g} (link {at['link']}, {at['what']})"

        if math.isfinite(self.min_clearance):
            lines.append(f"  min clearance: {self.min_clearance:.6g} {u}{where(self.min_clearance_at)}")
        else:
            lines.append("  min clearance: no obstacles or walls")
        if math.isfinite(self.min_self_clearance):
            lines.append(f"  min clearance between non-neighbour links: {self.min_self_clearance:.6g} {u}"
                         f"{where(self.min_self_clearance_at)}")
        lower = self.extra.get("clearance_lower_bound") if isinstance(self.extra, dict) else None
        if lower is not None:
            lines.append(f"  certified lower bound of the clearance between samples: {lower:.6g} {u}")
        if self.planner_min_clearance is not None:
            lines.append(f"  planner's own min clearance estimate: {self.planner_min_clearance:.6g} {u}")
        lines.append(f"  max joint angle along the motion: {self.max_joint_angle:.6g} rad "
                     f"({math.degrees(self.max_joint_angle):.4g} deg; limit {self.joint_limit:.6g} rad)")
        if self.extra.get("joint_limit_margin") is not None:
            lines.append(f"  joint margin to the limit: {math.degrees(self.extra['joint_limit_margin']):.4g} deg")
        if self.extra.get("max_speed_gain") is not None:
            at = self.extra.get("max_speed_gain_at") or {}
            lines.append(f"  max speed gain (backbone point speed / tip speed): {self.extra['max_speed_gain']:.4g}"
                         f" at s = {at.get('s', math.nan):.6g} (backbone point {at.get('point')}, 0 = base)")
        lines.append(f"  max node deflection: {self.max_node_deflection:.6g} rad "
                     f"({math.degrees(self.max_node_deflection):.4g} deg)")
        lines.append(f"  tip error to target: {self.tip_error:.6g} {u} (tolerance {self.tolerance:.6g})")
        if self.max_frame_error == self.max_frame_error:  # not NaN
            lines.append(f"  frames: max deviation from the motion {self.max_frame_error:.3g} link lengths")
        if self.first_contact:
            lines.append(f"  first contact{where(self.first_contact)}")
        else:
            lines.append("  first contact: none")
        for p in self.problems:
            lines.append(f"  problem: {p}")
        return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Inputs: accept the bound C++ values, file paths or plain dicts.


@dataclass
class _Scene:
    units: str
    links: int
    link_length: float
    half_width: float
    joint_limit: float
    start: np.ndarray
    target: np.ndarray
    tolerance: float
    obstacles: list  # ("circle", center(2), r) | ("polygon", points(n,2))
    walls: list      # ("arc", center(2), r, start, span) | ("polyline", points(n,2))


@dataclass
class _Plan:
    status: str
    message: str
    units: str | None
    links: int
    link_length: float
    half_width: float
    joint_limit: float
    path: np.ndarray
    frames: list     # (s, backbone, base, joints)
    min_clearance: float | None


def _load_scene(scene) -> _Scene:
    from . import _core

    if isinstance(scene, (str, os.PathLike)):
        scene = _core.read_scene(os.fspath(scene))
    elif isinstance(scene, dict):
        scene = _core.parse_scene(json.dumps(scene), "<scene dict>")
    if getattr(scene, "dimension", 2) != 2:
        raise _core.InvalidArgument("[hrmplan] check_plan: a 3-D Scene3 object cannot be checked; pass the scene "
                                    "file path (the 3-D check reads the file and its meshes itself)")
    obstacles, walls = [], []
    for o in scene.obstacles:
        if hasattr(o, "radius"):
            obstacles.append(("circle", np.asarray(o.center, float), float(o.radius)))
        else:
            obstacles.append(("polygon", np.asarray(o.points, float)))
    for w in scene.walls:
        if hasattr(w, "radius"):
            d = float(w.end) - float(w.start)
            # Counter-clockwise from start to end; a span of 2 pi or more is the full circle, a
            # negative one wraps round.
            span = _TWO_PI if d >= _TWO_PI else d % _TWO_PI
            walls.append(("arc", np.asarray(w.center, float), float(w.radius), float(w.start), span))
        else:
            walls.append(("polyline", np.asarray(w.points, float)))
    r = scene.robot
    return _Scene(scene.units, int(r.links), float(r.link_length), float(r.half_width), float(r.joint_limit),
                  np.asarray(scene.start_backbone, float), np.asarray(scene.target, float), float(scene.tolerance),
                  obstacles, walls)


def _load_plan(plan) -> _Plan:
    from . import _core

    if isinstance(plan, (str, os.PathLike)):
        plan = _core.read_plan(os.fspath(plan))
    elif isinstance(plan, dict):
        plan = _core.parse_plan(json.dumps(plan), "<plan dict>")
    frames = [(float(f.s), np.asarray(f.backbone, float), np.asarray(f.base, float), np.asarray(f.joints, float))
              for f in plan.frames]
    r = plan.robot
    return _Plan(str(plan.status), plan.message, plan.units, int(r.links), float(r.link_length), float(r.half_width),
                 float(r.joint_limit), np.asarray(plan.path, float), frames, plan.stats.min_clearance)


# --------------------------------------------------------------------------------------------
# The motion, re-derived (own implementation).


def _cumulative(path: np.ndarray) -> np.ndarray:
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(seg)])


def _point_at(path: np.ndarray, cum: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Points of the polyline at arc lengths sigma (any shape)."""
    i = np.clip(np.searchsorted(cum, sigma, side="right") - 1, 0, len(path) - 2)
    length = cum[i + 1] - cum[i]
    u = np.clip((sigma - cum[i]) / np.where(length > 0, length, 1.0), 0.0, 1.0)
    return path[i] + u[..., None] * (path[i + 1] - path[i])


def ftl_backbones(path, links: int, link_length: float, s, *, return_arc: bool = False):
    """Backbones of the follow-the-leader motion of ``path`` at tip arc lengths ``s``.

    Independent of the C++ ``FollowTheLeader``: backbone point j is the polyline point with the
    largest arc length below its successor's at exactly ``link_length`` (chord) from it; a
    successor on a node has the previous node behind it when that segment is ``link_length``
    within the spacing tolerance (formats.md: it counts as exactly ``link_length``).

    Args:
        path: (K, D) node chain (start backbone first), D = 2 (planar) or 3 (the polyline
            is searched with circles or spheres of radius ``link_length`` alike).
        links: number of links.
        link_length: link length L.
        s: (N,) tip arc lengths from ``path[links]``.
        return_arc: also return the (N, links+1) arc lengths of the points along the polyline.

    Returns:
        (N, links+1, D) backbones; points that would lie before ``path[0]`` (motion undefined)
        are NaN.
    """
    path = np.asarray(path, float)
    s = np.atleast_1d(np.asarray(s, float))
    L = float(link_length)
    cum = _cumulative(path)
    n = len(s)
    sigma = np.empty((n, links + 1))
    sigma[:, links] = cum[links] + np.clip(s, 0.0, cum[-1] - cum[links])
    a0 = path[:-1]                    # (S, 2) segment starts
    d = path[1:] - path[:-1]          # (S, 2) segment vectors
    seg_len = np.linalg.norm(d, axis=1)
    aa = np.einsum("ij,ij->i", d, d)  # (S,)
    for j in range(links - 1, -1, -1):
        p = _point_at(path, cum, sigma[:, j + 1])                   # (N, 2)
        f = a0[None, :, :] - p[:, None, :]                          # (N, S, 2)
        b = np.einsum("nsk,sk->ns", f, d)                           # (N, S)
        c = np.einsum("nsk,nsk->ns", f, f) - L * L
        disc = b * b - aa[None, :] * c
        ok = disc >= 0
        root = np.sqrt(np.where(ok, disc, 0.0))
        best = np.full(n, -np.inf)
        for u in ((-b - root) / aa[None, :], (-b + root) / aa[None, :]):
            u_ok = ok & (u >= -1e-12) & (u <= 1 + 1e-12)
            sig = cum[:-1][None, :] + np.clip(u, 0.0, 1.0) * seg_len[None, :]
            # Strictly behind the successor (the forward crossing is excluded by this too).
            u_ok &= sig < sigma[:, j + 1][:, None] - 1e-9 * L
            best = np.maximum(best, np.max(np.where(u_ok, sig, -np.inf), axis=1))
        # A successor on node m: a segment within the spacing tolerance of L counts as exactly L
        # (formats.md), so the point is node m-1 itself, not the exact chord root near it.
        m = np.clip(np.searchsorted(cum, sigma[:, j + 1] - 1e-9 * L), 1, len(path) - 1)
        on_node = np.abs(cum[m] - sigma[:, j + 1]) <= 1e-9 * L
        near = np.abs(np.linalg.norm(path[m - 1] - p, axis=1) - L) <= _SPACING_TOL * L
        best = np.where(on_node & near, cum[m - 1], best)
        # path[0] itself when it is L away within the spacing tolerance (no exact root).
        d0 = np.linalg.norm(path[0] - p, axis=1)
        at_start = ~np.isfinite(best) & (d0 >= L * (1 - 2 * _SPACING_TOL))
        best[at_start] = 0.0
        sigma[:, j] = np.where(np.isfinite(best), best, np.nan)
    pts = np.full((n, links + 1, path.shape[1]), np.nan)
    good = np.isfinite(sigma)
    pts[good] = _point_at(path, cum, sigma[good])
    return (pts, sigma) if return_arc else pts


def _segment_heading(path: np.ndarray, cum: np.ndarray, sigma: np.ndarray, L: float) -> np.ndarray:
    """Heading of the path segment a point at arc length sigma lies on (a node counts as on the
    segment that leaves it, except the last node)."""
    i = np.searchsorted(cum, sigma + 1e-9 * L, side="right") - 1
    i = np.clip(i, 0, len(path) - 2)
    d = path[i + 1] - path[i]
    return np.arctan2(d[..., 1], d[..., 0])


def speed_gains(path, links: int, link_length: float, s) -> np.ndarray:
    """(N, links+1) speed gains of the follow-the-leader motion at tip arc lengths ``s``.

    Entry j is the ratio of backbone point j's speed (0 = base) to the tip's, as the tip arrives
    at ``s`` (the limit from below). Every point slides along the polyline at |d sigma_j / d s|;
    differentiating |P_{j+1} - P_j| = L gives d sigma_j = d sigma_{j+1} (c . t_{j+1}) / (c . t_j),
    c = P_{j+1} - P_j, t a point's unit tangent (a point on a node, or within 1e-9 L after it,
    takes the arriving segment's). NaN where the motion is undefined, inf where a chord is
    perpendicular to its trailing tangent.
    """
    path = np.asarray(path, float)
    L = float(link_length)
    bb, sigma = ftl_backbones(path, links, L, s, return_arc=True)
    cum = _cumulative(path)
    seg = np.searchsorted(cum, sigma, side="right") - 1
    at_node = (seg > 0) & (sigma - cum[np.clip(seg, 0, len(cum) - 1)] <= 1e-9 * L)
    seg = np.clip(np.where(at_node, seg - 1, seg), 0, len(path) - 2)
    d = path[1:] - path[:-1]
    t = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    tan = t[np.where(np.isfinite(sigma), seg, 0)]                  # (N, links+1, 2)
    c = bb[:, 1:] - bb[:, :-1]                                     # (N, links, 2)
    num = np.einsum("nlk,nlk->nl", c, tan[:, 1:])
    den = np.einsum("nlk,nlk->nl", c, tan[:, :-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(den > 0, np.maximum(num, 0.0) / np.where(den > 0, den, 1.0), np.inf)
    g = np.ones((len(bb), links + 1))
    for j in range(links - 1, -1, -1):
        g[:, j] = g[:, j + 1] * ratio[:, j]
    g[~np.all(np.isfinite(sigma), axis=1)] = np.nan
    return g


def max_speed_gain(path, links: int, link_length: float, s_all) -> tuple[float, float, int]:
    """Largest speed gain of the motion: over the samples ``s_all`` and every tip arc length at
    which a backbone point arrives at a node (found by bisection on the sampled arcs), where the
    one-sided gain peaks. Returns (gain, s, point index, 0 = base)."""
    path = np.asarray(path, float)
    L = float(link_length)
    s_all = np.asarray(s_all, float)
    _, sigma = ftl_backbones(path, links, L, s_all, return_arc=True)
    cum = _cumulative(path)
    lo, hi, pts, nodes = [], [], [], []
    for j in range(links):
        sj = sigma[:, j]
        for k in range(1, len(path) - 1):
            ok = np.isfinite(sj[:-1]) & np.isfinite(sj[1:]) & (sj[:-1] < cum[k]) & (sj[1:] >= cum[k])
            for i in np.flatnonzero(ok):
                lo.append(s_all[i]); hi.append(s_all[i + 1]); pts.append(j); nodes.append(k)
    extra = np.empty(0)
    if lo:
        lo, hi, pts, nodes = np.array(lo), np.array(hi), np.array(pts), np.array(nodes)
        for _ in range(48):
            mid = 0.5 * (lo + hi)
            _, sg = ftl_backbones(path, links, L, mid, return_arc=True)
            past = sg[np.arange(len(mid)), pts] >= cum[nodes]
            hi = np.where(past, mid, hi)
            lo = np.where(past, lo, mid)
        extra = hi
    s_eval = np.concatenate([s_all, extra])
    best = (1.0, float(s_all[-1]) if len(s_all) else 0.0, links)
    for start in range(0, len(s_eval), 2000):
        ss = s_eval[start: start + 2000]
        g = speed_gains(path, links, L, ss)
        g = np.where(np.isnan(g), -np.inf, g)
        n_i, j_i = np.unravel_index(int(np.argmax(g)), g.shape)
        if g[n_i, j_i] > best[0]:
            best = (float(g[n_i, j_i]), float(ss[n_i]), int(j_i))
    return best


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angle into (-pi, pi]."""
    w = np.mod(a + np.pi, _TWO_PI) - np.pi
    return np.where(w <= -np.pi, np.pi, w)


def _joints(backbones: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """(N, links) relative joint angles: first from the base heading, then link to link."""
    v = np.diff(backbones, axis=1)
    ang = np.arctan2(v[..., 1], v[..., 0])
    prev = np.concatenate([heading[:, None], ang[:, :-1]], axis=1)
    return _wrap(ang - prev)


# --------------------------------------------------------------------------------------------
# Exact planar distances (own implementation, vectorised).


def _point_segment(p, a, b):
    """Distance from points p to segments [a, b] (broadcast over leading axes)."""
    d = b - a
    dd = np.sum(d * d, axis=-1)
    t = np.sum((p - a) * d, axis=-1) / np.where(dd > 0, dd, 1.0)
    t = np.clip(np.where(dd > 0, t, 0.0), 0.0, 1.0)
    q = a + t[..., None] * d
    return np.sqrt(np.sum((p - q) ** 2, axis=-1))


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _segment_segment(a0, a1, b0, b1):
    """Distance between segments [a0, a1] and [b0, b1] (broadcast); 0 when they cross or touch."""
    dist = np.minimum(np.minimum(_point_segment(a0, b0, b1), _point_segment(a1, b0, b1)),
                      np.minimum(_point_segment(b0, a0, a1), _point_segment(b1, a0, a1)))
    # Proper crossings only, decided on signed distances to the other segment's line that clear
    # a rounding tolerance: for (nearly) collinear segments the signs of the cross products are
    # rounding noise (two links of a straight backbone would "cross" at a 50 mm distance), and
    # there the end-point distances above are already exact.
    la = np.hypot(*np.moveaxis(a1 - a0, -1, 0))
    lb = np.hypot(*np.moveaxis(b1 - b0, -1, 0))
    tol = 1e-12 * (la + lb + np.abs(a0).max(axis=-1) + np.abs(b0).max(axis=-1))
    o1 = _cross(b1 - b0, a0 - b0) / np.where(lb > 0, lb, 1.0)
    o2 = _cross(b1 - b0, a1 - b0) / np.where(lb > 0, lb, 1.0)
    o3 = _cross(a1 - a0, b0 - a0) / np.where(la > 0, la, 1.0)
    o4 = _cross(a1 - a0, b1 - a0) / np.where(la > 0, la, 1.0)
    crossing = ((o1 > tol) & (o2 < -tol) | (o1 < -tol) & (o2 > tol)) \
        & ((o3 > tol) & (o4 < -tol) | (o3 < -tol) & (o4 > tol))
    return np.where(crossing, 0.0, dist)


def _inside_polygon(p, poly):
    """Even-odd rule: True where points p (..., 2) lie strictly inside the polygon (n, 2)."""
    x, y = p[..., 0][..., None], p[..., 1][..., None]
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(poly[:, 0], -1), np.roll(poly[:, 1], -1)
    straddle = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.sum(straddle & (x < xc), axis=-1) % 2 == 1


def _segment_polygon_signed(a, b, poly):
    """Distance from segments [a, b] to a solid polygon; <= 0 when the segment meets it (minus the
    depth of an endpoint inside)."""
    e0 = poly
    e1 = np.roll(poly, -1, axis=0)
    d = _segment_segment(a[..., None, :], b[..., None, :], e0, e1)  # (..., n)
    dist = d.min(axis=-1)
    in_a = _inside_polygon(a, poly)
    in_b = _inside_polygon(b, poly)
    depth_a = np.where(in_a, _point_segment(a[..., None, :], e0, e1).min(axis=-1), 0.0)
    depth_b = np.where(in_b, _point_segment(b[..., None, :], e0, e1).min(axis=-1), 0.0)
    return np.where(in_a | in_b, -np.maximum(depth_a, depth_b), dist)


def _in_span(theta, start, span):
    if span >= _TWO_PI:
        return np.ones_like(theta, dtype=bool)
    return np.mod(theta - start, _TWO_PI) <= span


def _point_arc(p, c, r, start, span):
    v = p - c
    n = np.hypot(v[..., 0], v[..., 1])
    inside = _in_span(np.arctan2(v[..., 1], v[..., 0]), start, span) & (n > 0)
    e0 = c + r * np.array([math.cos(start), math.sin(start)])
    e1 = c + r * np.array([math.cos(start + span), math.sin(start + span)])
    ends = np.minimum(np.hypot(*np.moveaxis(p - e0, -1, 0)), np.hypot(*np.moveaxis(p - e1, -1, 0)))
    return np.where(inside, np.abs(n - r), ends)


def _segment_arc(a, b, c, r, start, span):
    """Distance from segments [a, b] (..., 2) to an arc: the minimum over the end points of both
    curves, the crossings of the segment with the circle inside the span, and the two points of
    the circle whose radius is perpendicular to the segment (each an attained distance)."""
    best = np.minimum(_point_arc(a, c, r, start, span), _point_arc(b, c, r, start, span))
    e0 = c + r * np.array([math.cos(start), math.sin(start)])
    e1 = c + r * np.array([math.cos(start + span), math.sin(start + span)])
    best = np.minimum(best, np.minimum(_point_segment(e0, a, b), _point_segment(e1, a, b)))
    d = b - a
    f = a - c
    A = np.sum(d * d, axis=-1)
    B = np.sum(f * d, axis=-1)
    C = np.sum(f * f, axis=-1) - r * r
    disc = B * B - A * C
    okd = (disc >= 0) & (A > 0)
    root = np.sqrt(np.where(okd, disc, 0.0))
    Asafe = np.where(A > 0, A, 1.0)
    for t in ((-B - root) / Asafe, (-B + root) / Asafe):
        x = a + t[..., None] * d
        v = x - c
        hit = okd & (t >= 0) & (t <= 1) & _in_span(np.arctan2(v[..., 1], v[..., 0]), start, span)
        best = np.where(hit, 0.0, best)
    nrm = np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.sqrt(Asafe)[..., None]
    for sign in (1.0, -1.0):
        q = c + sign * r * nrm
        ang = np.arctan2(sign * nrm[..., 1], sign * nrm[..., 0])
        ok = (A > 0) & _in_span(ang, start, span)
        best = np.where(ok, np.minimum(best, _point_segment(q, a, b)), best)
    return best


# --------------------------------------------------------------------------------------------
# The check.


def _sample_s(total: float, L: float, per_link: int, extra: list[float]) -> np.ndarray:
    n = max(int(math.ceil(total / L * per_link)), 1)
    s = np.concatenate([np.linspace(0.0, total, n + 1), np.asarray(extra, float)])
    s = np.unique(np.clip(s, 0.0, total))
    return s


def _validate_path(path: np.ndarray, links: int, L: float) -> list[str]:
    problems = []
    k = len(path)
    if k < links + 1:
        return [f"path has {k} points, fewer than links+1 = {links + 1}"]
    if not np.all(np.isfinite(path)):
        return ["path has non-finite coordinates"]
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    for i, length in enumerate(seg):
        last_tip = i == k - 2 and i >= links
        if last_tip:
            if not (0 < length <= L * (1 + _SPACING_TOL)):
                problems.append(f"path[{i + 1}]: last segment length {length:.9g} not in (0, link_length = {L:g}]")
        elif abs(length - L) > _SPACING_TOL * L:
            problems.append(f"path[{i + 1}]: {length:.9g} from path[{i}], expected link_length = {L:g} "
                            "(within 1e-6 relative)")
    return problems


def _deflections(path: np.ndarray) -> np.ndarray:
    v = np.diff(path, axis=0)
    ang = np.arctan2(v[:, 1], v[:, 0])
    return np.abs(_wrap(np.diff(ang)))


class _Clearances:
    """Clearances of many capsules (segments a->b, radius hw) to the scene, per obstacle/wall."""

    def __init__(self, sc: _Scene):
        self.sc = sc
        self.names = []
        for i, o in enumerate(sc.obstacles):
            self.names.append(("obstacle", i, f"obstacle {i} ({o[0]})"))
        for i, w in enumerate(sc.walls):
            self.names.append(("wall", i, f"wall {i} ({w[0]})"))

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(..., n_items) clearances for segments a, b of shape (..., 2)."""
        hw = self.sc.half_width
        cols = []
        for o in self.sc.obstacles:
            if o[0] == "circle":
                cols.append(_point_segment(o[1], a, b) - o[2] - hw)
            else:
                cols.append(_segment_polygon_signed(a, b, o[1]) - hw)
        for w in self.sc.walls:
            if w[0] == "arc":
                cols.append(_segment_arc(a, b, w[1], w[2], w[3], w[4]) - hw)
            else:
                pts = w[1]
                cols.append(_segment_segment(a[..., None, :], b[..., None, :], pts[:-1], pts[1:]).min(axis=-1) - hw)
        if not cols:
            return np.full(a.shape[:-1] + (0,), np.inf)
        return np.stack(cols, axis=-1)


def _self_clearance(bb: np.ndarray, hw: float):
    """(N, P) clearances between non-neighbour link pairs and the (P, 2) 0-based pair indices."""
    links = bb.shape[1] - 1
    pairs = np.array([(i, j) for i in range(links) for j in range(i + 2, links)], dtype=int).reshape(-1, 2)
    if len(pairs) == 0:
        return np.full((len(bb), 0), np.inf), pairs
    a0, a1 = bb[:, pairs[:, 0]], bb[:, pairs[:, 0] + 1]
    b0, b1 = bb[:, pairs[:, 1]], bb[:, pairs[:, 1] + 1]
    return _segment_segment(a0, a1, b0, b1) - 2 * hw, pairs


def _certify(path, links, L, hw, clear, s_all, max_depth=24, max_work=400_000, self_clear=None, initial=None,
             refine_to=0.0, split_bound=False):
    """Certifies the clearance of the continuous motion between the samples ``s_all``.

    Every backbone point slides forward along the path polyline (its arc length is
    nondecreasing in s for deflections <= 90 degrees), so between two samples it stays within the
    arc length it travelled, d_sigma, of its sampled position; every point of a link stays within
    the larger d_sigma of its two ends of the sampled link, and a capsule clearance is 1-Lipschitz
    in that displacement. So on an interval [s_a, s_b] a link's clearance to an item is at least
    max(c(s_a), c(s_b)) - d, d = max d_sigma of its ends (and a pair of links' mutual clearance at
    least max(...) - (d_i + d_j)). Intervals whose bound is not positive are bisected (all at
    once, level by level) until it is, a sample shows contact, or ``max_depth`` halvings.

    Returns (lower_bound, contact, uncertified, evaluations): a lower bound of the motion's
    clearance to the scene (inf without items), the contact of smallest s found at a refined
    sample as (s, link0, item, clearance) or None, likewise for self-contact
    (s, link0, other0, clearance) in the same slot with item = -1 - other0, the s of an
    interval left uncertified (or None) and the number of extra motion samples evaluated.
    ``self_clear(bb, hw)`` gives the (N, P) non-neighbour link clearances and the pairs
    (default: the planar ``_self_clearance``; the 3-D check passes its own). ``initial`` is
    (sig, c, cs) of ``s_all`` when the caller has evaluated them already. Intervals whose
    clearance bound is not above ``refine_to`` (>= 0) are bisected too, so that the returned
    lower bound comes within about ``refine_to`` of the sampled minimum; only a bound <= 0 that
    stays is reported as uncertified.

    ``split_bound`` also uses (c(s_a) + c(s_b) - d) / 2: at any s between, the closest link point
    has moved D1 from its place at s_a and D2 to its place at s_b with D1 + D2 <= d (it is a
    fixed convex combination of the link's ends, each of which slides d_j in all), so the
    clearance is at least max(c(s_a) - D1, c(s_b) - D2) >= (c(s_a) + c(s_b) - d) / 2.
    """
    self_clear = _self_clearance if self_clear is None else self_clear
    pairs = np.array([(i, j) for i in range(links) for j in range(i + 2, links)], dtype=int).reshape(-1, 2)

    def evaluate(s):
        bb, sig = ftl_backbones(path, links, L, s, return_arc=True)
        c = clear(bb[:, :-1], bb[:, 1:])                       # (N, links, items)
        cs, _ = self_clear(bb, hw)                             # (N, P)
        return sig, c, cs

    def bound(sig_a, sig_b, c_a, c_b, cs_a, cs_b):
        d_pt = np.abs(sig_b - sig_a)                           # (N, links+1)
        d_link = np.maximum(d_pt[:, :-1], d_pt[:, 1:])         # (N, links)
        lo = np.maximum(c_a, c_b) - d_link[:, :, None]         # (N, links, items)
        if split_bound:
            lo = np.maximum(lo, 0.5 * (c_a + c_b - d_link[:, :, None]))
        lo_obj = lo.min(axis=(1, 2)) if lo.size else np.full(len(sig_a), np.inf)
        if len(pairs):
            d_pair = d_link[:, pairs[:, 0]] + d_link[:, pairs[:, 1]]
            los = np.maximum(cs_a, cs_b) - d_pair
            if split_bound:
                los = np.maximum(los, 0.5 * (cs_a + cs_b - d_pair))
            lo_self = los.min(axis=1)
        else:
            lo_self = np.full(len(sig_a), np.inf)
        return lo_obj, lo_self

    if len(s_all) < 2 or not np.all(np.isfinite(ftl_backbones(path, links, L, s_all[[0, -1]]))):
        return math.inf, None, None, 0
    lower = math.inf
    contact = None
    uncertified = None
    evaluations = 0
    work = []   # (s_a, s_b, sig_a, sig_b, c_a, c_b, cs_a, cs_b) of intervals still open
    chunk = 2000
    for k0 in range(0, len(s_all) - 1, chunk):
        s = s_all[k0: k0 + chunk + 1]
        sig, c, cs = evaluate(s) if initial is None else (x[k0: k0 + chunk + 1] for x in initial)
        args = (sig[:-1], sig[1:], c[:-1], c[1:], cs[:-1], cs[1:])
        lo_o, lo_s = bound(*args)
        ok = (lo_o > refine_to) & (lo_s > 0)
        if ok.any():
            lower = min(lower, float(lo_o[ok].min()))
        bad = ~ok
        if bad.any():
            work.append((s[:-1][bad], s[1:][bad]) + tuple(a[bad] for a in args))
    for _ in range(max_depth):
        if not work:
            break
        s_a, s_b, sig_a, sig_b, c_a, c_b, cs_a, cs_b = (np.concatenate(x) for x in zip(*work))
        if len(s_a) > max_work:
            break
        work = []
        s_m = 0.5 * (s_a + s_b)
        sig_m, c_m, cs_m = evaluate(s_m)
        evaluations += len(s_m)
        hit_o = (c_m <= 0).any(axis=(1, 2)) if c_m.size else np.zeros(len(s_m), bool)
        hit_s = (cs_m <= 0).any(axis=1) if cs_m.size else np.zeros(len(s_m), bool)
        hit = hit_o | hit_s
        if hit.any():
            n = int(np.flatnonzero(hit)[np.argmin(s_m[hit])])
            if contact is None or s_m[n] < contact[0]:
                if hit_o[n]:
                    l_i, o_i = np.unravel_index(int(np.argmin(c_m[n])), c_m[n].shape)
                    contact = (float(s_m[n]), int(l_i), int(o_i), float(c_m[n, l_i, o_i]))
                else:
                    p_i = int(np.argmin(cs_m[n]))
                    contact = (float(s_m[n]), int(pairs[p_i, 0]), -1 - int(pairs[p_i, 1]), float(cs_m[n, p_i]))
            if c_m.size:
                lower = min(lower, float(c_m[hit].min()))
        keep = ~hit
        for half in ((s_a, s_m, sig_a, sig_m, c_a, c_m, cs_a, cs_m), (s_m, s_b, sig_m, sig_b, c_m, c_b, cs_m, cs_b)):
            h = tuple(a[keep] for a in half)
            lo_o, lo_s = bound(*h[2:])
            ok = (lo_o > refine_to) & (lo_s > 0)
            if ok.any():
                lower = min(lower, float(lo_o[ok].min()))
            if (~ok).any():
                work.append(tuple(a[~ok] for a in h))
    for w in work:
        lo_o, lo_s = bound(*w[2:])
        if len(lo_o):
            lower = min(lower, float(lo_o.min()))
            bad = (lo_o <= 0) | (lo_s <= 0)
            if bad.any():
                s_bad = float(w[0][bad].min())
                uncertified = s_bad if uncertified is None else min(uncertified, s_bad)
    return lower, contact, uncertified, evaluations


def _first_contact_in(s, c, cs, pairs, names) -> dict | None:
    """The contact of smallest s among samples ``s`` with clearances c (N, links, items) and
    self-clearances cs (N, P) of link ``pairs``, as a result dict, or None."""
    hit_o = (c <= 0).any(axis=(1, 2)) if c.size else np.zeros(len(s), bool)
    hit_s = (cs <= 0).any(axis=1) if cs.size else np.zeros(len(s), bool)
    hit = hit_o | hit_s
    if not hit.any():
        return None
    n_i = int(np.argmax(hit))
    if hit_o[n_i]:
        l_i, o_i = np.unravel_index(int(np.argmin(c[n_i])), c[n_i].shape)
        kind, idx, what = names[o_i]
        return {"s": float(s[n_i]), "link": int(l_i) + 1, "kind": kind, "index": idx, "what": what,
                "clearance": float(c[n_i, l_i, o_i])}
    p_i = int(np.argmin(cs[n_i]))
    i0, j0 = pairs[p_i]
    return {"s": float(s[n_i]), "link": int(i0) + 1, "kind": "link", "index": int(j0) + 1,
            "what": f"link {int(j0) + 1}", "clearance": float(cs[n_i, p_i])}


def _fold_certificate(contact2, first_contact, best, names):
    """Folds the certification's earliest contact (``_certify``) into the sampled first contact
    and minimum clearance: returns (first_contact, best)."""
    if contact2 is not None and (first_contact is None or contact2[0] < first_contact["s"]):
        s2, l2, item2, c2 = contact2
        kind, idx, what = names[item2] if item2 >= 0 else ("link", -item2, f"link {-item2}")
        first_contact = {"s": s2, "link": l2 + 1, "kind": kind, "index": idx, "what": what, "clearance": c2}
        if item2 >= 0 and c2 < best[0]:
            best = (c2, (s2, l2, item2))
    return first_contact, best


def _at_item(entry, names) -> dict | None:
    """(s, link0, item) -> the result's ``..._at`` dict."""
    if entry is None:
        return None
    s0, l0, o0 = entry
    kind, idx, what = names[o0]
    return {"s": s0, "link": l0 + 1, "kind": kind, "index": idx, "what": what}


def _at_link(entry) -> dict | None:
    """(s, link0, other0) -> the result's ``min_self_clearance_at`` dict."""
    if entry is None:
        return None
    s0, i0, j0 = entry
    return {"s": s0, "link": i0 + 1, "kind": "link", "index": j0 + 1, "what": f"link {j0 + 1}"}


def _outcome_problems(first_contact, tip_error, tolerance, status, message) -> list[str]:
    """The contact, tip and status problems of a check."""
    out = []
    if first_contact is not None:
        out.append(f"contact at s = {first_contact['s']:.6g}: link {first_contact['link']} "
                   f"touches {first_contact['what']} (clearance {first_contact['clearance']:.6g})")
    if status == "reached":
        if tip_error > tolerance:
            out.append(f"status is 'reached' but the tip ends {tip_error:.6g} from the target (tolerance {tolerance:g})")
    else:
        out.append(f"plan status is '{status}'" + (f": {message}" if message else ""))
    return out


def _uncertified_problem(uncertified) -> list[str]:
    if uncertified is None:
        return []
    return [f"the clearance between samples near s = {uncertified:.6g} could not be certified positive "
            "(lower bound <= 0)"]


def _is_3d(scene) -> bool:
    """A 3-D scene for ``check_plan3``: a ``check3.Scene3``, or a dict or file with dimension 3."""
    from .check3 import Scene3

    if isinstance(scene, Scene3):
        return True
    if isinstance(scene, dict):
        return scene.get("dimension") == 3
    if isinstance(scene, (str, os.PathLike)):
        try:
            with open(scene, encoding="utf-8") as f:
                value = json.load(f)
        except (OSError, ValueError):
            return False  # the reader reports it
        return isinstance(value, dict) and value.get("dimension") == 3
    return False


def check_plan(scene, plan, samples_per_link: int = DEFAULT_SAMPLES_PER_LINK, *, chunk: int = 2000) -> CheckResult:
    """Checks a plan against its scene, independently of the planner and the envelopes.

    Args:
        scene: a ``Scene``, a scene file path, or a scene dict (parsed JSON). A 3-D scene (a
            file or dict with ``dimension: 3``, or a ``check3.Scene3``) is checked by
            ``check3.check_plan3`` (its plan then a file path, dict or ``check3.Plan3``).
        plan: a ``Plan``, a plan file path, or a plan dict.
        samples_per_link: tip positions per link length of travel (>= 1; every node and every
            frame's s are sampled too).
        chunk: samples processed at once (memory bound).

    Returns:
        CheckResult: ``ok`` is True when the motion is defined, every node deflection is
        <= 90 degrees and <= joint_limit, every joint angle along the motion is within
        joint_limit, every link capsule keeps a clearance > 0 to every obstacle and wall,
        non-neighbour links never overlap, the plan's path starts with the scene's start
        backbone, its status is "reached" with the tip within tolerance of the target, and
        its frames match the motion (1e-4 link lengths).

    Raises:
        FormatError: a file or dict breaks the format (names the file and key path).
        InvalidArgument: bad arguments (e.g. samples_per_link < 1, a 3-D scene).
    """
    from . import _core

    if _is_3d(scene):
        from .check3 import check_plan3

        return check_plan3(scene, plan, samples_per_link, chunk=chunk)
    if not isinstance(samples_per_link, (int, np.integer)) or samples_per_link < 1:
        raise _core.InvalidArgument(f"[hrmplan] check_plan: samples_per_link must be an integer >= 1, "
                                    f"got {samples_per_link!r}")
    sc = _load_scene(scene)
    pl = _load_plan(plan)
    problems: list[str] = []

    if pl.units is not None and pl.units != sc.units:
        problems.append(f"plan units '{pl.units}' differ from the scene's '{sc.units}'")
    if pl.links != sc.links or abs(pl.link_length - sc.link_length) > 1e-6 * sc.link_length \
            or abs(pl.half_width - sc.half_width) > 1e-6 * max(sc.half_width, 1e-12):
        problems.append("plan robot (links, link_length, half_width) differs from the scene's")
    links, L, hw = sc.links, sc.link_length, sc.half_width
    limit = min(sc.joint_limit, pl.joint_limit, _HALF_PI)
    path = pl.path

    problems += _validate_path(path, links, L)
    if len(path) >= links + 1 and sc.start.shape == (links + 1, 2):
        dev = np.abs(path[: links + 1] - sc.start).max()
        if dev > _SPACING_TOL * L:
            problems.append(f"path does not start with the scene's start backbone (off by {dev:.6g})")
    if len(path) < links + 1 or not np.all(np.isfinite(path)):
        return CheckResult(False, problems, 0, samples_per_link, math.nan, None, math.nan, None, None, math.nan,
                           sc.tolerance, pl.status, math.nan, None, math.nan, limit, math.nan, pl.min_clearance,
                           sc.units)

    defl = _deflections(path)
    max_defl = float(defl.max()) if len(defl) else 0.0
    for i in np.flatnonzero(defl > _HALF_PI + _ANGLE_EPS):
        problems.append(f"path[{i + 1}]: node deflection {math.degrees(defl[i]):.6g} deg exceeds 90 deg "
                        "(the motion jumps)")
    for i in np.flatnonzero((defl > limit + _ANGLE_EPS) & (defl <= _HALF_PI + _ANGLE_EPS)):
        problems.append(f"path[{i + 1}]: node deflection {defl[i]:.6g} rad exceeds joint_limit {limit:.6g}")

    cum = _cumulative(path)
    total = float(cum[-1] - cum[links])
    node_s = list(cum[links:] - cum[links])
    frame_s = [f[0] for f in pl.frames if 0.0 <= f[0] <= total]
    s_all = _sample_s(total, L, int(samples_per_link), node_s + frame_s)
    clear = _Clearances(sc)

    best = (math.inf, None)        # (clearance, (s, link0, item))
    best_self = (math.inf, None)   # (clearance, (s, link0, other0))
    best_joint = (0.0, None)
    first_contact = None
    undefined_at = None
    for start in range(0, len(s_all), chunk):
        s = s_all[start: start + chunk]
        bb, sigma = ftl_backbones(path, links, L, s, return_arc=True)
        bad = ~np.all(np.isfinite(sigma), axis=1)
        if bad.any() and undefined_at is None:
            undefined_at = float(s[np.argmax(bad)])
        keep = ~bad
        s, bb, sigma = s[keep], bb[keep], sigma[keep]
        if len(s) == 0:
            continue
        a, b = bb[:, :-1], bb[:, 1:]
        c = clear(a, b)                                   # (N, links, items)
        sc_self, pairs = _self_clearance(bb, hw)          # (N, P)
        heading = _segment_heading(path, cum, sigma[:, 0], L)
        q = np.abs(_joints(bb, heading))                  # (N, links)
        if c.size:
            flat = int(np.argmin(c))
            n_i, l_i, o_i = np.unravel_index(flat, c.shape)
            if c[n_i, l_i, o_i] < best[0]:
                best = (float(c[n_i, l_i, o_i]), (float(s[n_i]), int(l_i), int(o_i)))
        if sc_self.size:
            n_i, p_i = np.unravel_index(int(np.argmin(sc_self)), sc_self.shape)
            if sc_self[n_i, p_i] < best_self[0]:
                best_self = (float(sc_self[n_i, p_i]), (float(s[n_i]), int(pairs[p_i, 0]), int(pairs[p_i, 1])))
        n_i, l_i = np.unravel_index(int(np.argmax(q)), q.shape)
        if q[n_i, l_i] > best_joint[0]:
            best_joint = (float(q[n_i, l_i]), (float(s[n_i]), int(l_i)))
        if first_contact is None:
            first_contact = _first_contact_in(s, c, sc_self, pairs, clear.names)

    # Refine the minimum clearance between its neighbouring samples (the sampled minimum is an
    # upper bound of the true one).
    if best[1] is not None and len(s_all) > 1:
        s0 = best[1][0]
        k = int(np.searchsorted(s_all, s0))
        lo, hi = s_all[max(k - 1, 0)], s_all[min(k + 1, len(s_all) - 1)]
        s_fine = np.linspace(lo, hi, 201)
        bb = ftl_backbones(path, links, L, s_fine)
        okf = np.all(np.isfinite(bb), axis=(1, 2))
        if okf.any():
            c = clear(bb[okf, :-1], bb[okf, 1:])
            n_i, l_i, o_i = np.unravel_index(int(np.argmin(c)), c.shape)
            if c[n_i, l_i, o_i] < best[0]:
                best = (float(c[n_i, l_i, o_i]), (float(s_fine[okf][n_i]), int(l_i), int(o_i)))

    # Between the samples: certify the continuous motion (the samples alone can miss a contact
    # while a trailing link swings fast through a sharp corner).
    lower, contact2, uncertified, refined = _certify(path, links, L, hw, clear, s_all)
    first_contact, best = _fold_certificate(contact2, first_contact, best, clear.names)
    problems += _uncertified_problem(uncertified)
    min_at = _at_item(best[1], clear.names)
    self_at = _at_link(best_self[1])
    joint_at = None
    if best_joint[1] is not None:
        joint_at = {"s": best_joint[1][0], "link": best_joint[1][1] + 1, "kind": "joint",
                    "index": best_joint[1][1] + 1, "what": f"joint {best_joint[1][1] + 1}"}

    if undefined_at is not None:
        problems.append(f"the motion is undefined at s = {undefined_at:.6g}: a backbone point would lie "
                        "before path[0]")
    if best_joint[0] > limit + _ANGLE_EPS:
        problems.append(f"joint {joint_at['index']} reaches {best_joint[0]:.6g} rad at s = {joint_at['s']:.6g}, "
                        f"beyond joint_limit {limit:.6g}")

    # Quality figures (issue 15): the joints' room to the limit and the largest speed gain.
    quality = {"joint_limit_margin": float(sc.joint_limit - best_joint[0])}
    if undefined_at is None and total > 0:
        g, g_s, g_j = max_speed_gain(path, links, L, s_all)
        quality["max_speed_gain"] = g if math.isfinite(g) else None
        quality["max_speed_gain_at"] = {"s": g_s, "point": g_j}

    tip_error = float(np.hypot(*(path[-1] - sc.target)))
    problems += _outcome_problems(first_contact, tip_error, sc.tolerance, pl.status, pl.message)

    # Frames must be samples of this motion.
    max_frame_err = math.nan
    if pl.frames:
        fs = np.array([f[0] for f in pl.frames])
        fbb = np.stack([f[1] for f in pl.frames])
        mine, sig = ftl_backbones(path, links, L, np.clip(fs, 0.0, total), return_arc=True)
        err_bb = np.abs(fbb - mine).max(axis=(1, 2)) / L
        fbase = np.stack([f[2] for f in pl.frames])
        err_base = np.abs(fbase[:, :2] - mine[:, 0]).max(axis=1) / L
        # At a node the heading is either adjacent segment's (the base turns there).
        h_after = _segment_heading(path, cum, sig[:, 0], L)
        h_before = _segment_heading(path, cum, sig[:, 0] - 2e-9 * L, L)
        err_h = np.minimum(np.abs(_wrap(fbase[:, 2] - h_after)), np.abs(_wrap(fbase[:, 2] - h_before)))
        fq = np.stack([f[3] for f in pl.frames])
        q_after, q_before = _joints(mine, h_after), _joints(mine, h_before)
        err_q = np.minimum(np.abs(_wrap(fq - q_after)).max(axis=1), np.abs(_wrap(fq - q_before)).max(axis=1))
        err_bb = np.where(np.isfinite(err_bb), err_bb, np.inf)
        max_frame_err = float(np.max(np.maximum(err_bb, err_base)))
        for i in np.flatnonzero((err_bb > _FRAME_TOL) | (err_base > _FRAME_TOL)):
            problems.append(f"frames[{i}] (s = {fs[i]:.6g}) is {max(err_bb[i], err_base[i]):.3g} link lengths off the "
                            "motion (more than 1e-4)")
        for i in np.flatnonzero(err_h > 1e-6):
            problems.append(f"frames[{i}].base heading {fbase[i, 2]:.9g} is not the heading of its path segment")
        for i in np.flatnonzero(err_q > 10 * _FRAME_TOL):
            problems.append(f"frames[{i}].joints differ from the motion's by {err_q[i]:.3g} rad")

    return CheckResult(
        ok=not problems, problems=problems, samples=int(len(s_all)), samples_per_link=int(samples_per_link),
        min_clearance=best[0], min_clearance_at=min_at, min_self_clearance=best_self[0],
        min_self_clearance_at=self_at, first_contact=first_contact, tip_error=tip_error, tolerance=sc.tolerance,
        status=pl.status, max_joint_angle=best_joint[0], max_joint_angle_at=joint_at, max_node_deflection=max_defl,
        joint_limit=limit, max_frame_error=max_frame_err, planner_min_clearance=pl.min_clearance, units=sc.units,
        extra={"clearance_lower_bound": lower if math.isfinite(lower) else None, "refined_samples": refined,
               **quality})
