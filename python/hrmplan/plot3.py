"""Pictures of 3-D scenes and plans: a perspective view beside a top view and a side view.

The perspective view shows the obstacles as light surfaces (meshes cropped to the region of the
motion), the path, the arm as thick links at a few instants and the target. The two orthographic
views make the out-of-plane motion readable: the top view (x-y, seen from +z) and the side view
(the vertical plane along the base's drive direction: horizontal distance along it against z).
In those views a convex obstacle near the motion is its projected outline, a mesh is its section
by the view's plane (the base plane z = z0 for the top view, the vertical plane through the
base's path for the side view), and every arm link is its capsule's exact outline (the
orthographic projection of a capsule is the capsule of the projected segment).

Scenes and plans are read by the 3-D checker's readers (``check3.read_scene3`` /
``read_plan3``); the motion is the checker's follow-the-leader (``check.ftl_backbones``), so
pictures need no C++ 3-D motion.
"""

from __future__ import annotations

import math

import numpy as np

from .check import ftl_backbones
from .check3 import Plan3, Scene3

__all__ = ["obstacle_triangles", "scene3_figure", "save_plot3", "save_animation3"]

_SURFACE = "#9fb3c8"
_SOLID = "#7d8a99"
_PATH = "#f4a261"
_START = "#3b7dd8"
_END = "#e76f51"
_MID = "#6c7a89"


def obstacle_triangles(o, n: int = 24) -> np.ndarray:
    """(m, 3, 3) triangles of a checker obstacle tuple (spheres and cylinders faceted)."""
    if o[0] == "mesh":
        return o[1].corners
    if o[0] == "box":
        c, R, h = o[1], o[2], o[3]
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * h
        v = c + corners @ R.T
        faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        return np.array([[v[a], v[b], v[cc]] for a, b, cc, d in faces] + [[v[a], v[cc], v[d]] for a, b, cc, d in faces])
    if o[0] == "sphere":
        c, r = o[1], o[2]
        th = np.linspace(0, math.pi, n // 2 + 1)
        ph = np.linspace(0, 2 * math.pi, n + 1)
        T, P = np.meshgrid(th, ph, indexing="ij")
        g = c + r * np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1)
        return _grid_triangles(g)
    c, u, r, hl = o[1], o[2], o[3], o[4]
    e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    ph = np.linspace(0, 2 * math.pi, n + 1)
    ring = r * (np.cos(ph)[:, None] * e1 + np.sin(ph)[:, None] * e2)
    g = np.stack([c - hl * u + ring, c + hl * u + ring])
    tube = _grid_triangles(g)
    caps = []
    for end in (c - hl * u, c + hl * u):
        pts = end + ring
        caps += [[end, pts[k], pts[k + 1]] for k in range(n)]
    return np.concatenate([tube, np.array(caps)])


def _grid_triangles(g: np.ndarray) -> np.ndarray:
    a, b, c, d = g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], axis=-2).reshape(-1, 3, 3), np.stack([a, c, d], axis=-2).reshape(-1, 3, 3)])


def _subdivide(tris: np.ndarray, max_edge: float, max_count: int = 200_000) -> np.ndarray:
    """Splits triangles (at the midpoint of their longest edge) until no edge exceeds max_edge."""
    done = []
    while len(tris):
        e = np.linalg.norm(tris[:, [1, 2, 0]] - tris, axis=2)      # edge k: corner k -> k+1
        longest = e.max(axis=1)
        small = longest <= max_edge
        done.append(tris[small])
        big = tris[~small]
        if len(big) == 0 or sum(len(d) for d in done) + 2 * len(big) > max_count:
            done.append(big)
            break
        k = np.argmax(e[~small], axis=1)
        i0, i1, i2 = k, (k + 1) % 3, (k + 2) % 3
        rows = np.arange(len(big))
        p0, p1, p2 = big[rows, i0], big[rows, i1], big[rows, i2]
        m = 0.5 * (p0 + p1)
        tris = np.concatenate([np.stack([p0, m, p2], axis=1), np.stack([m, p1, p2], axis=1)])
    return np.concatenate(done) if done else tris


def _crop(tris: np.ndarray, lo: np.ndarray, hi: np.ndarray, max_edge: float) -> np.ndarray:
    """The part of a surface inside the box [lo, hi]: triangles overlapping it, subdivided,
    those whose centroid lies inside kept."""
    keep = np.all(tris.max(axis=1) >= lo, axis=1) & np.all(tris.min(axis=1) <= hi, axis=1)
    t = _subdivide(tris[keep], max_edge)
    c = t.mean(axis=1)
    return t[np.all((c >= lo) & (c <= hi), axis=1)]


def _section(tris: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """(k, 2, 3) segments where triangles cross the plane normal . x = offset."""
    d = tris @ normal - offset                                      # (m, 3)
    out = []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        out.append((d[:, i] * d[:, j] < 0, i, j))
    pts = np.full((len(tris), 3, 3), np.nan)
    for k, (cross, i, j) in enumerate(out):
        t = d[:, i] / np.where(cross, d[:, i] - d[:, j], 1.0)
        p = tris[:, i] + t[:, None] * (tris[:, j] - tris[:, i])
        pts[cross, k] = p[cross]
    ok = np.sum(np.isfinite(pts[:, :, 0]), axis=1) == 2
    segs = [row[np.isfinite(row[:, 0])] for row in pts[ok]]
    return np.array(segs).reshape(-1, 2, 3)


def _hull(p: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of 2-D points (monotone chain)."""
    p = np.unique(p, axis=0)
    if len(p) < 3:
        return p

    def half(points):
        h = []
        for q in points:
            while len(h) >= 2 and ((h[-1][0] - h[-2][0]) * (q[1] - h[-2][1])
                                   - (h[-1][1] - h[-2][1]) * (q[0] - h[-2][0])) <= 0:
                h.pop()
            h.append(q)
        return h

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _capsule_2d(a, b, r, n=12):
    from .plot import capsule_outline

    return capsule_outline(a, b, r, n)


class _Views:
    """The geometry of the views. The side view is developed along the path's horizontal
    track: the vertical surface through the path's x-y polyline, unrolled, horizontal arc
    length along the track against z. The arm always lies on that surface (its points lie on
    the path), so obstacles are shown as their exact sections by it."""

    def __init__(self, sc: Scene3, pts: np.ndarray, path: np.ndarray):
        L = sc.link_length
        self.lo = pts.min(axis=0) - 2.5 * L
        self.hi = pts.max(axis=0) + 2.5 * L
        self.z0 = sc.z0
        xy = path[:, :2]
        keep = np.r_[True, np.linalg.norm(np.diff(xy, axis=0), axis=1) > 1e-9 * L]
        xy = xy[keep]
        if len(xy) < 2:   # a path without horizontal extent: the start's direction
            xy = np.vstack([xy[:1], xy[:1] + [L, 0.0]])
        e_first = (xy[1] - xy[0]) / np.linalg.norm(xy[1] - xy[0])
        e_last = (xy[-1] - xy[-2]) / np.linalg.norm(xy[-1] - xy[-2])
        # Extended by 2.5 L at both ends, so that the view has room around the path.
        self.track = np.vstack([xy[0] - 2.5 * L * e_first, xy[1:-1], xy[-1] + 2.5 * L * e_last])
        seg = np.diff(self.track, axis=0)
        self.seg_len = np.linalg.norm(seg, axis=1)
        self.dirs = seg / self.seg_len[:, None]
        self.u0 = np.concatenate([[0.0], np.cumsum(self.seg_len)]) - 2.5 * L   # u = 0 at path[0]

    def top(self, p):
        return p[..., :2]

    def side(self, p):
        """(..., 2): (arc length along the track of the nearest track point, z)."""
        q = np.asarray(p, float)
        flat = q.reshape(-1, 3)
        rel = flat[:, None, :2] - self.track[None, :-1]                       # (n, S, 2)
        t = np.clip(np.sum(rel * self.dirs[None], axis=2), 0.0, self.seg_len[None])
        off = np.linalg.norm(rel - t[..., None] * self.dirs[None], axis=2)
        k = np.argmin(off, axis=1)
        u = self.u0[k] + t[np.arange(len(flat)), k]
        return np.stack([u, flat[:, 2]], axis=-1).reshape(q.shape[:-1] + (2,))

    def side_sections(self, tris: np.ndarray) -> np.ndarray:
        """(k, 2, 2) side-view segments: the triangles cut by the vertical track surface."""
        out = []
        for k in range(len(self.dirs)):
            e = self.dirs[k]
            n = np.array([-e[1], e[0], 0.0])
            p0 = np.array([self.track[k, 0], self.track[k, 1], 0.0])
            segs = _section(tris, n, float(n @ p0))
            if not len(segs):
                continue
            along = (segs[:, :, :2] - self.track[k]) @ e                      # (m, 2)
            a0, a1 = along[:, 0], along[:, 1]
            # clip each section segment to the track segment's extent [0, len]
            lo = np.minimum(a0, a1)
            hi = np.maximum(a0, a1)
            ok = (hi >= 0) & (lo <= self.seg_len[k])
            da = np.where(a1 != a0, a1 - a0, 1.0)
            t0 = np.clip((np.clip(a0, 0, self.seg_len[k]) - a0) / da, 0, 1)
            t1 = np.clip((np.clip(a1, 0, self.seg_len[k]) - a0) / da, 0, 1)
            pa = segs[:, 0] + t0[:, None] * (segs[:, 1] - segs[:, 0])
            pb = segs[:, 0] + t1[:, None] * (segs[:, 1] - segs[:, 0])
            ua = self.u0[k] + (pa[:, :2] - self.track[k]) @ e
            ub = self.u0[k] + (pb[:, :2] - self.track[k]) @ e
            out.append(np.stack([np.c_[ua, pa[:, 2]], np.c_[ub, pb[:, 2]]], axis=1)[ok])
        return np.concatenate(out) if out else np.empty((0, 2, 2))


def _draw_obstacles(ax3, ax_top, ax_side, sc: Scene3, views: _Views, near: np.ndarray):
    from matplotlib.collections import LineCollection, PolyCollection
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    L = sc.link_length
    labelled = set()
    for i, o in enumerate(sc.obstacles):
        tris = obstacle_triangles(o)
        mesh = o[0] == "mesh"
        kind = "mesh surface" if mesh else "solid obstacle"
        label = None if kind in labelled else (f"{'meshes' if mesh else 'solids'}")
        crop = _crop(tris, views.lo, views.hi, max_edge=L)
        if len(crop):
            ax3.add_collection3d(Poly3DCollection(crop, facecolor=_SURFACE if mesh else _SOLID,
                                                  alpha=0.12 if mesh else 0.55, edgecolor="none"))
        side = views.side_sections(tris)
        if len(side):
            ax_side.add_collection(LineCollection(side, colors="#4a5562" if mesh else "#2f3a46",
                                                  linewidths=1.4 if mesh else 1.0, zorder=3))
        if mesh:
            segs = _section(tris, np.array([0, 0, 1.0]), views.z0)
            if len(segs):
                ax_top.add_collection(LineCollection(views.top(segs), colors="#4a5562", linewidths=1.4, zorder=3,
                                                     label=label))
                labelled.add(kind)
        else:
            # Near the motion only: a far strut would clutter the projection.
            gap = np.linalg.norm(tris.reshape(-1, 3)[:, None] - near[None], axis=2).min()
            if gap > 3 * L:
                continue
            ax_top.add_collection(PolyCollection([_hull(views.top(tris.reshape(-1, 3)))], facecolor=_SOLID,
                                                 alpha=0.45, edgecolor="#4a5562", linewidth=0.6, zorder=2, label=label))
            labelled.add(kind)


def _draw_arm(ax3, ax_top, ax_side, bb, hw, views, color, alpha, lw, label=None, zorder=5):
    from matplotlib.patches import Polygon as MplPolygon

    artists = []
    (line,) = ax3.plot(bb[:, 0], bb[:, 1], bb[:, 2], "-", color=color, linewidth=lw, alpha=alpha,
                       solid_capstyle="round", label=label)
    (dots,) = ax3.plot(bb[:, 0], bb[:, 1], bb[:, 2], "o", color="black", markersize=1.8, alpha=min(1, alpha + 0.2))
    artists += [line, dots]
    for ax, proj in ((ax_top, views.top), (ax_side, views.side)):
        p = proj(bb)
        for k in range(len(bb) - 1):
            patch = MplPolygon(_capsule_2d(p[k], p[k + 1], hw), closed=True, facecolor=color, edgecolor=color,
                               alpha=alpha * 0.8, linewidth=0.5, zorder=zorder)
            ax.add_patch(patch)
            artists.append(patch)
        (l2,) = ax.plot(p[:, 0], p[:, 1], "-o", color="black", markersize=1.5, linewidth=0.6, alpha=min(1, alpha + 0.3),
                        zorder=zorder + 1)
        artists.append(l2)
    return artists


def _setup_axes(fig, sc: Scene3, views: _Views, title: str | None):
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    ax_top = fig.add_subplot(1, 3, 2)
    ax_side = fig.add_subplot(1, 3, 3)
    ax3.set_proj_type("persp", focal_length=0.4)
    span = views.hi - views.lo
    ax3.set_xlim(views.lo[0], views.hi[0])
    ax3.set_ylim(views.lo[1], views.hi[1])
    ax3.set_zlim(views.lo[2], views.hi[2])
    ax3.set_box_aspect(span / span.max())
    # Look across the overall direction of the track, from a little above: the rise out of the
    # base plane shows.
    d = views.track[-1] - views.track[0]
    azim = math.degrees(math.atan2(d[0], -d[1])) + 30.0
    ax3.view_init(elev=22, azim=azim)
    u = sc.units
    ax3.set_xlabel(f"x [{u}]", fontsize=7)
    ax3.set_ylabel(f"y [{u}]", fontsize=7)
    ax3.set_zlabel(f"z [{u}]", fontsize=7)
    ax3.tick_params(labelsize=6)
    ax3.set_title("perspective", fontsize=9)
    ax_top.set_title(f"top view (meshes cut at the base plane z = {views.z0:.0f})", fontsize=9)
    ax_top.set_xlabel(f"x [{u}]", fontsize=8)
    ax_top.set_ylabel(f"y [{u}]", fontsize=8)
    ax_side.set_title("side view, developed along the path's track:\nobstacles cut by the vertical surface through the path",
                      fontsize=9)
    ax_side.set_xlabel(f"horizontal distance along the path from its base point [{u}]", fontsize=8)
    ax_side.set_ylabel(f"z [{u}]", fontsize=8)
    for ax in (ax_top, ax_side):
        ax.set_aspect("equal")
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.tick_params(labelsize=7)
    ax_side.axhline(views.z0, color="#2a9d8f", linewidth=0.8, linestyle=":", zorder=1, label="base plane")
    if title:
        fig.suptitle(title, fontsize=10)
    return ax3, ax_top, ax_side


def _limits_2d(ax_top, ax_side, views: _Views, pts, pad):
    t, s = views.top(pts), views.side(pts)
    ax_top.set_xlim(t[:, 0].min() - pad, t[:, 0].max() + pad)
    ax_top.set_ylim(t[:, 1].min() - pad, t[:, 1].max() + pad)
    ax_side.set_xlim(s[:, 0].min() - pad, s[:, 0].max() + pad)
    ax_side.set_ylim(s[:, 1].min() - pad, s[:, 1].max() + pad)


def _motion(pl: Plan3 | None, sc: Scene3, step: float | None = None, count: int | None = None):
    """(s, backbones) of the plan's motion: ``count`` evenly spread instants, or every ``step``."""
    if pl is None:
        return np.zeros(1), sc.start[None]
    path = pl.path
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(seg[sc.links:].sum())
    if count is not None:
        s = np.linspace(0.0, total, max(int(count), 1)) if count > 1 else np.array([total])
    else:
        n = max(int(math.ceil(total / step)), 1)
        s = np.linspace(0.0, total, n + 1)
    bb = ftl_backbones(path, sc.links, sc.link_length, s)
    ok = np.all(np.isfinite(bb), axis=(1, 2))
    return s[ok], bb[ok]


def scene3_figure(sc: Scene3, pl: Plan3 | None = None, steps: int = 6, title: str | None = None, size=(16.0, 6.0)):
    """A matplotlib Figure (Agg canvas) of a 3-D scene and optionally a plan: perspective, top
    and side views, the arm at ``steps`` instants (start blue, end orange)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s, bbs = _motion(pl, sc, count=steps)
    path = pl.path if pl is not None else sc.start
    pts = np.concatenate([path, bbs.reshape(-1, 3), sc.start, sc.target[None]])
    views = _Views(sc, pts, path)
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    if title is None:
        title = "3-D scene" if pl is None else f"plan: {pl.status}" + (f" ({pl.message})" if pl.message else "")
        if pl is not None and pl.min_clearance is not None:
            title += f", planner's min clearance {pl.min_clearance:.1f} {sc.units}"
    ax3, ax_top, ax_side = _setup_axes(fig, sc, views, title)
    _draw_obstacles(ax3, ax_top, ax_side, sc, views, pts)
    hw = sc.half_width
    _draw_arm(ax3, ax_top, ax_side, sc.start, hw, views, _START, 0.5, 5, label="start (s = 0)")
    _draw_path(ax3, ax_top, ax_side, sc, pl, views)
    if pl is not None:
        from matplotlib.colors import to_rgb

        c0, c1 = np.array(to_rgb(_START)), np.array(to_rgb(_END))
        for n, bb in enumerate(bbs[1:], 1):
            last = n == len(bbs) - 1
            f = n / max(len(bbs) - 1, 1)
            color = tuple((1 - f) * c0 + f * c1)
            label = f"arm at s = {s[n]:.0f} {sc.units}" + (" (end)" if last else "")
            _draw_arm(ax3, ax_top, ax_side, bb, hw, views, color, 0.8 if last else 0.45, 5, label=label,
                      zorder=5 + n)
    _limits_2d(ax_top, ax_side, views, pts, 1.5 * sc.link_length)
    handles, labels = [], []
    for ax in (ax3, ax_top, ax_side):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 6), fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.14, top=0.86, wspace=0.25)
    return fig


def _draw_path(ax3, ax_top, ax_side, sc, pl, views):
    t = sc.target
    ax3.plot([t[0]], [t[1]], [t[2]], "*", color="#d62828", markersize=12, label="target")
    for ax, proj in ((ax_top, views.top), (ax_side, views.side)):
        p = proj(t[None])[0]
        ax.plot([p[0]], [p[1]], "*", color="#d62828", markersize=12, zorder=8)
    if pl is None:
        return
    path, links = pl.path, sc.links
    ax3.plot(path[:, 0], path[:, 1], path[:, 2], "-", color=_PATH, linewidth=1.5, label="plan path")
    ax3.plot(path[links:, 0], path[links:, 1], path[links:, 2], "o", color=_END, markersize=2.5)
    for ax, proj in ((ax_top, views.top), (ax_side, views.side)):
        p = proj(path)
        ax.plot(p[:, 0], p[:, 1], "-", color=_PATH, linewidth=1.3, zorder=7)
        ax.plot(p[links:, 0], p[links:, 1], "o", color=_END, markersize=2.5, zorder=7)


def save_plot3(path, sc: Scene3, pl: Plan3 | None = None, steps: int = 6, dpi: int = 120) -> None:
    """Writes the PNG of a 3-D scene (and plan) to ``path`` atomically."""
    from .plot import atomic_output

    fig = scene3_figure(sc, pl, steps=steps)
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)


def save_animation3(path, sc: Scene3, pl: Plan3, fps: int = 20, step: float | None = None, dpi: int = 80,
                    progress: bool = True, stream=None) -> int:
    """Writes an animated GIF of a 3-D plan's motion (the three views) atomically; returns the
    number of frames. ``step`` is the tip travel between frames (default an eighth of a link)."""
    from .plot import write_gif

    step = sc.link_length / 8 if step is None else float(step)
    if not (math.isfinite(step) and step > 0):
        from . import _core

        raise _core.InvalidArgument(f"[hrmplan] animate: --step must be a finite length > 0, got {step}")
    s, bbs = _motion(pl, sc, step=step)
    fig = scene3_figure(sc, pl, steps=1, title="")
    ax3, ax_top, ax_side = fig.axes[:3]
    views = _Views(sc, np.concatenate([pl.path, bbs.reshape(-1, 3), sc.start, sc.target[None]]), pl.path)
    title = fig.suptitle("", fontsize=10)
    write_gif(path, fig, s, title, sc.units,
              lambda i: _draw_arm(ax3, ax_top, ax_side, bbs[i], sc.half_width, views, _END, 0.85, 5, zorder=6),
              fps, dpi, progress, stream)
    return len(s)
