"""Plots and animations of scenes and plans (matplotlib, imported lazily).

Nothing here touches pyplot or the global matplotlib backend: figures are built on an Agg
canvas directly, so importing hrmplan never changes an interactive session. Files are written
atomically (a temporary file in the target's directory, then a rename), so a failed run never
leaves a half-written or clobbered output.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile

import numpy as np

__all__ = ["draw_scene", "draw_plan", "scene_figure", "save_plot", "save_animation", "atomic_output",
           "capsule_outline", "ProgressBar"]

_OBSTACLE = dict(facecolor="#c9ced6", edgecolor="#4a5562", linewidth=1.0, zorder=2)
_WALL = dict(color="#222222", linewidth=2.0, zorder=3)


class ProgressBar:
    """A small text progress bar on a stream (stderr by default): ``label [#####.....] 12/40``."""

    def __init__(self, total: int, label: str = "", width: int = 30, stream=None, enabled: bool = True):
        self.total = max(int(total), 1)
        self.label = label
        self.width = width
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.count = 0

    def update(self, n: int = 1) -> None:
        self.count = min(self.count + n, self.total)
        if not self.enabled:
            return
        filled = int(round(self.width * self.count / self.total))
        bar = f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {self.count}/{self.total}"
        isatty = getattr(self.stream, "isatty", lambda: False)()
        if isatty:
            self.stream.write("\r" + bar + ("\n" if self.count >= self.total else ""))
        else:
            # Not a terminal (a log file): one line per tenth, no carriage returns.
            tenth = (10 * self.count) // self.total
            if tenth != getattr(self, "_last_tenth", -1) or self.count >= self.total:
                self._last_tenth = tenth
                self.stream.write(bar + "\n")
        self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.enabled and self.count < self.total and getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\n")
            self.stream.flush()


def _umask() -> int:
    """The process umask, read without changing it (os.umask would, for every thread)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return 0o022


class atomic_output:
    """Context manager yielding a temporary path next to ``path`` (same suffix); on success it is
    renamed over ``path``, on an exception it is removed and ``path`` is left untouched."""

    def __init__(self, path: str | os.PathLike):
        self.path = os.fspath(path)

    def __enter__(self) -> str:
        directory = os.path.dirname(os.path.abspath(self.path))
        base = os.path.basename(self.path)
        suffix = os.path.splitext(base)[1]
        fd, self.tmp = tempfile.mkstemp(prefix=f".{base}.", suffix=f".tmp{suffix}", dir=directory)
        os.close(fd)
        # mkstemp makes the file private (0600): keep an existing output's mode, else give it
        # the mode a plain open() would.
        try:
            mode = os.stat(self.path).st_mode & 0o777
        except OSError:
            mode = 0o666 & ~_umask()
        os.chmod(self.tmp, mode)
        return self.tmp

    def _discard(self) -> None:
        try:
            os.remove(self.tmp)
        except OSError:
            pass

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            try:
                os.replace(self.tmp, self.path)
            except BaseException:
                # e.g. the output path is a directory: never leave the temporary behind.
                self._discard()
                raise
        else:
            self._discard()
        return False


def capsule_outline(a, b, radius: float, n: int = 16) -> np.ndarray:
    """Outline (M, 2) of the capsule of segment a-b grown by ``radius`` (rounded ends)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    d = b - a
    th = math.atan2(d[1], d[0]) if np.hypot(*d) > 0 else 0.0
    t1 = np.linspace(th - math.pi / 2, th + math.pi / 2, n)
    t0 = np.linspace(th + math.pi / 2, th + 3 * math.pi / 2, n)
    end_b = b + radius * np.stack([np.cos(t1), np.sin(t1)], axis=1)
    end_a = a + radius * np.stack([np.cos(t0), np.sin(t0)], axis=1)
    return np.concatenate([end_b, end_a])


def _arc_points(center, radius, start, end, n=200):
    d = end - start
    span = 2 * math.pi if d >= 2 * math.pi else d % (2 * math.pi)
    t = start + np.linspace(0.0, span, n)
    return np.asarray(center) + radius * np.stack([np.cos(t), np.sin(t)], axis=1)


def _draw_arm(ax, backbone, half_width, color, alpha, zorder=5, label=None):
    from matplotlib.patches import Polygon as MplPolygon

    artists = []
    for k in range(len(backbone) - 1):
        outline = capsule_outline(backbone[k], backbone[k + 1], half_width)
        patch = MplPolygon(outline, closed=True, facecolor=color, edgecolor=color, alpha=alpha, linewidth=0.6,
                           zorder=zorder, label=label if k == 0 else None)
        ax.add_patch(patch)
        artists.append(patch)
    (line,) = ax.plot(backbone[:, 0], backbone[:, 1], "-o", color="black", markersize=2.0, linewidth=0.8,
                      alpha=min(1.0, alpha + 0.3), zorder=zorder + 1)
    artists.append(line)
    return artists


def draw_scene(ax, scene) -> None:
    """Draws a planar Scene: obstacles, walls, start backbone (capsules), target with its
    tolerance circle, and the reference when present."""
    from matplotlib.patches import Circle as MplCircle
    from matplotlib.patches import Polygon as MplPolygon

    for i, o in enumerate(scene.obstacles):
        if hasattr(o, "radius"):
            ax.add_patch(MplCircle(tuple(o.center), o.radius, **_OBSTACLE, label="obstacles" if i == 0 else None))
            ax.annotate(str(i), tuple(o.center), ha="center", va="center", fontsize=7, zorder=3)
        else:
            pts = np.asarray(o.points)
            ax.add_patch(MplPolygon(pts, closed=True, **_OBSTACLE, label="obstacles" if i == 0 else None))
            ax.annotate(str(i), tuple(pts.mean(axis=0)), ha="center", va="center", fontsize=7, zorder=3)
    for i, w in enumerate(scene.walls):
        pts = _arc_points(w.center, w.radius, w.start, w.end) if hasattr(w, "radius") else np.asarray(w.points)
        ax.plot(pts[:, 0], pts[:, 1], **_WALL, label="walls" if i == 0 else None)
    start = np.asarray(scene.start_backbone)
    _draw_arm(ax, start, scene.robot.half_width, "#3b7dd8", 0.35, zorder=4, label="start")
    if scene.reference is not None:
        ref = np.asarray(scene.reference)
        ax.plot(ref[:, 0], ref[:, 1], "--", color="#2a9d8f", linewidth=1.2, zorder=3, label="reference")
    t = np.asarray(scene.target)
    ax.add_patch(MplCircle(tuple(t), scene.tolerance, fill=False, edgecolor="#d62828", linewidth=1.0, zorder=6))
    ax.plot([t[0]], [t[1]], marker="*", color="#d62828", markersize=12, linestyle="none", zorder=7, label="target")


def _plan_frames(plan):
    """(s, backbone) pairs of the plan's frames, or sampled from its path when it has none."""
    if plan.frames:
        return [(f.s, np.asarray(f.backbone)) for f in plan.frames]
    from . import _core

    r = plan.robot
    try:
        return [(f.s, np.asarray(f.backbone)) for f in _core.plan_frames(plan.path, r.links, r.link_length)]
    except ValueError:
        return []


def draw_plan(ax, scene, plan, steps: int = 6) -> None:
    """Draws a plan over its scene: the node chain and the arm at ``steps`` evenly spread frames
    (the last one highlighted)."""
    path = np.asarray(plan.path)
    links = plan.robot.links
    ax.plot(path[:, 0], path[:, 1], "-", color="#f4a261", linewidth=1.5, zorder=4, label="plan path")
    ax.plot(path[links:, 0], path[links:, 1], "o", color="#e76f51", markersize=3, zorder=4)
    frames = _plan_frames(plan)
    if not frames:
        return
    idx = np.unique(np.round(np.linspace(0, len(frames) - 1, max(int(steps), 1))).astype(int))
    for n, i in enumerate(idx):
        last = i == len(frames) - 1
        alpha = 0.15 + 0.5 * (n + 1) / len(idx)
        _draw_arm(ax, frames[i][1], plan.robot.half_width, "#e76f51" if last else "#8d99ae", alpha,
                  zorder=5 + (1 if last else 0), label="arm (end)" if last else ("arm" if n == 0 else None))


def scene_figure(scene, plan=None, steps: int = 6, title: str | None = None, size=(8.0, 6.0)):
    """A matplotlib Figure (Agg canvas, no pyplot) of a scene and optionally a plan."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    draw_scene(ax, scene)
    if plan is not None:
        draw_plan(ax, scene, plan, steps=steps)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.set_xlabel(f"x [{scene.units}]")
    ax.set_ylabel(f"y [{scene.units}]")
    if title is None and plan is not None:
        title = f"plan: {plan.status}" + (f" ({plan.message})" if plan.message else "")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    return fig


def save_plot(path, scene, plan=None, steps: int = 6, dpi: int = 120) -> None:
    """Writes a PNG of the scene (and plan) to ``path`` atomically."""
    fig = scene_figure(scene, plan, steps=steps)
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)


def _save_animation_impl(out, scene, plan, fps, step, dpi, progress, stream):
    from . import _core

    r = plan.robot
    motion = _core.FollowTheLeader(plan.path, r.links, r.link_length)
    step = r.link_length / 8 if step is None else float(step)
    s = np.asarray(motion.frame_s(step))
    backbones = motion.backbone(s)
    fig = scene_figure(scene, None, title="")
    ax = fig.axes[0]
    path = np.asarray(plan.path)
    ax.plot(path[:, 0], path[:, 1], "-", color="#f4a261", linewidth=1.2, zorder=4)
    all_pts = np.concatenate([path, backbones.reshape(-1, 2)])
    pad = 2 * r.half_width
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    ax.set_xlim(min(x0, all_pts[:, 0].min() - pad), max(x1, all_pts[:, 0].max() + pad))
    ax.set_ylim(min(y0, all_pts[:, 1].min() - pad), max(y1, all_pts[:, 1].max() + pad))
    title = ax.set_title("", fontsize=9)
    write_gif(out, fig, s, title, scene.units, lambda i: _draw_arm(ax, backbones[i], r.half_width, "#e76f51", 0.6,
                                                                   zorder=6), fps, dpi, progress, stream)
    return len(s)


def write_gif(out, fig, s, title, units, draw, fps, dpi, progress, stream) -> None:
    """Writes the animated GIF of ``fig`` at tip arc lengths ``s`` atomically: frame i removes the
    previous frame's artists, adds ``draw(i)``'s and sets ``title`` to the instant."""
    from matplotlib.animation import PillowWriter

    writer = PillowWriter(fps=fps)
    artists: list = []
    with atomic_output(out) as tmp, ProgressBar(len(s), "animate", stream=stream, enabled=progress) as bar:
        with writer.saving(fig, tmp, dpi):
            for i in range(len(s)):
                for a in artists:
                    a.remove()
                artists = draw(i)
                title.set_text(f"s = {s[i]:.1f} {units} of {s[-1]:.1f}")
                writer.grab_frame()
                bar.update()


def save_animation(path, scene, plan, fps: int = 20, step: float | None = None, dpi: int = 80,
                   progress: bool = True, stream=None) -> int:
    """Writes an animated GIF of the plan's motion to ``path`` atomically (matplotlib's pillow
    writer).

    The arm is drawn at tip arc lengths 0, step, 2 step, ... and the end (``step`` defaults to an
    eighth of a link), from the plan's path by the follow-the-leader motion. Returns the number
    of frames. A text progress bar goes to ``stream`` (default stderr) when ``progress``.
    """
    return _save_animation_impl(os.fspath(path), scene, plan, fps, step, dpi, progress, stream)

