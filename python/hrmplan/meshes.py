"""Triangle meshes for 3-D scenes: deterministic builders (numpy) and a binary STL writer.

Every builder returns ``(vertices, triangles)``: vertices (n, 3) float, triangles (m, 3) int
vertex indices, counter-clockwise seen from the side the normal points to. A builder's
vertices are shared between its triangles, so what the scene readers see after merging
identical vertices (formats.md: a mesh is closed when every edge is shared by exactly two
triangles) is what the builder meant: the shells, plates and tubes here are OPEN surfaces
(walls), ``box_mesh`` is closed. ``join`` merges several pieces into one mesh (vertices at
identical coordinates become one). Lengths in the caller's unit (the bundled scenes: mm), angles
in radians.

Curved surfaces are faceted; ``circumscribed=True`` puts the vertices of a circle of radius r at
r / cos(step / 2), so that the facets lie outside the true circle (the chords of the plain
polygon lie inside it). A wall whose free side is inside its circle (an outer casing, a pipe) is
then never closer to the free space than the true surface.
"""

from __future__ import annotations

import math
import os
import struct

import numpy as np

__all__ = ["annulus_sector", "box_mesh", "closed_edges", "cylindrical_shell", "join", "quad", "ring_plate",
           "transform", "tube", "write_stl"]


def _grid(rows: np.ndarray, wrap: bool = False):
    """Triangles of a (a, b, 3) grid of points (rows a, columns b): two per cell; with ``wrap``
    the last column joins the first (a closed ring)."""
    a, b = rows.shape[:2]
    idx = np.arange(a * b).reshape(a, b)
    nb = b if wrap else b - 1
    i0, j0 = np.meshgrid(np.arange(a - 1), np.arange(nb), indexing="ij")
    j1 = (j0 + 1) % b
    p00, p01, p10, p11 = idx[i0, j0], idx[i0, j1], idx[i0 + 1, j0], idx[i0 + 1, j1]
    tris = np.concatenate([np.stack([p00, p01, p11], -1).reshape(-1, 3), np.stack([p00, p11, p10], -1).reshape(-1, 3)])
    return rows.reshape(-1, 3).astype(float), tris.astype(np.int64)


def _steps(span: float, max_step: float) -> int:
    return max(1, int(math.ceil(abs(span) / max_step - 1e-12)))


def cylindrical_shell(radius: float, theta0: float, theta1: float, z0: float, z1: float, *,
                      top_radius: float | None = None, max_step: float = math.radians(0.5),
                      circumscribed: bool = False, center=(0.0, 0.0), max_height_step: float | None = None):
    """The surface r = radius (up to ``top_radius`` at z1: a conical shell) about the vertical
    axis through ``center``, for angles theta0..theta1 and heights z0..z1: open (four boundary
    edges; a full turn when theta1 - theta0 >= 2 pi, then two). One row of facets from z0 to z1,
    or rows at most ``max_height_step`` high (near-square facets, as a CAD export has them)."""
    full = theta1 - theta0 >= 2 * math.pi - 1e-12
    n = _steps(theta1 - theta0, max_step)
    th = theta0 + (theta1 - theta0) * np.arange(n + (0 if full else 1)) / n
    scale = 1.0 / math.cos(0.5 * (theta1 - theta0) / n) if circumscribed else 1.0
    rows = 1 if max_height_step is None else _steps(z1 - z0, max_height_step)
    f = np.arange(rows + 1) / rows
    r = (radius + f * ((radius if top_radius is None else top_radius) - radius)) * scale
    z = z0 + f * (z1 - z0)
    g = np.stack([np.stack([center[0] + r[i] * np.cos(th), center[1] + r[i] * np.sin(th), np.full_like(th, z[i])], -1)
                  for i in range(rows + 1)])
    return _grid(g, wrap=full)


def annulus_sector(r_in: float, r_out: float, theta0: float, theta1: float, z: float, *,
                   max_step: float = math.radians(0.5), r_in_scale: float = 1.0, r_out_scale: float = 1.0,
                   center=(0.0, 0.0), max_radial_step: float | None = None):
    """The flat plate r_in <= r <= r_out, theta0 <= theta <= theta1 at height z (open). The
    scales multiply the inner and outer radius of the vertices (use the casings' faceting,
    e.g. ``1 / cos(step / 2)`` for a circumscribed outer casing, so that the plate's edges are
    the casings' edges). One ring of facets from r_in to r_out, or rings at most
    ``max_radial_step`` wide."""
    n = _steps(theta1 - theta0, max_step)
    th = theta0 + (theta1 - theta0) * np.arange(n + 1) / n
    rings = 1 if max_radial_step is None else _steps(r_out - r_in, max_radial_step)
    r = r_in * r_in_scale + np.arange(rings + 1) / rings * (r_out * r_out_scale - r_in * r_in_scale)
    r[-1] = r_out * r_out_scale  # the outer edge exactly the casing's
    g = np.stack([np.stack([center[0] + r[i] * np.cos(th), center[1] + r[i] * np.sin(th), np.full_like(th, z)], -1)
                  for i in range(rings + 1)])
    return _grid(g)


def quad(p0, p1, p2, p3):
    """The planar quadrilateral p0, p1, p2, p3 (corners in order; two triangles, open). The
    corners are used as given, so that they can be exactly another mesh's vertices."""
    return np.array([p0, p1, p2, p3], float), np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)


def _frame(n: np.ndarray):
    """Two unit vectors completing the unit vector n to a right-handed frame."""
    a = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(n, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def ring_plate(center, normal, r_in: float, r_out: float, n_around: int = 48, *, outer=None):
    """A flat ring (r_in < r <= r_out) about ``center`` perpendicular to ``normal``; r_in = 0
    gives a disc (a fan about the centre). ``outer`` (n, 3), when given, is the outer edge's
    vertices, used as they are (a ``tube`` ring, so that the plate shares its edge exactly:
    r_out and n_around are then taken from it), the inner ones at r_in in the same directions."""
    c, nrm = np.asarray(center, float), np.asarray(normal, float)
    nrm = nrm / np.linalg.norm(nrm)
    if outer is None:
        e1, e2 = _frame(nrm)
        ph = 2 * math.pi * (np.arange(n_around) + 0.5) / n_around
        outer = c + r_out * (np.cos(ph)[:, None] * e1 + np.sin(ph)[:, None] * e2)
    outer = np.asarray(outer, float)
    n_around = len(outer)
    if r_in <= 0:
        v = np.vstack([outer, c[None]])
        k = np.arange(n_around)
        return v, np.stack([np.full(n_around, n_around), k, (k + 1) % n_around], -1).astype(np.int64)
    radial = outer - c
    radial -= np.outer(radial @ nrm, nrm)
    inner = c + r_in * radial / np.linalg.norm(radial, axis=1)[:, None]
    return _grid(np.stack([inner, outer]), wrap=True)


def tube(centerline, radius: float, n_around: int = 48, *, circumscribed: bool = True, cap_end: bool = False,
         cap_start: bool = False):
    """The tube of ``radius`` about the polyline ``centerline`` (k, 3): rings of n_around
    vertices carried along by parallel transport (rotation-minimising frames), each ring in the
    plane that bisects the turn at its point (mitred), so that the wall keeps its radius through
    the bends. Open at both ends unless capped (a cap is a fan to the end point; the tube stays
    open while either end is uncapped). The vertices sit half a step off the frame's axes (no
    vertex in the plane of a bend or of the base plane, where a section would graze it).
    Returns (vertices, triangles, rings): rings (k, n_around, 3) the vertices of each ring (for
    ``ring_plate(outer=...)``)."""
    c = np.asarray(centerline, float)
    d = np.diff(c, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    tang = np.vstack([d[:1], d[:-1] + d[1:], d[-1:]])
    tang /= np.linalg.norm(tang, axis=1)[:, None]
    e1, _ = _frame(tang[0])
    scale = 1.0 / math.cos(math.pi / n_around) if circumscribed else 1.0
    ph = 2 * math.pi * (np.arange(n_around) + 0.5) / n_around
    rings = []
    u = e1
    for i in range(len(c)):
        if i > 0:  # transport u from the previous tangent to this one (rotation about their cross product)
            a, b = tang[i - 1], tang[i]
            ax = np.cross(a, b)
            s, co = np.linalg.norm(ax), float(np.dot(a, b))
            if s > 1e-15:
                ax /= s
                u = u * co + np.cross(ax, u) * s + ax * np.dot(ax, u) * (1 - co)
            u = u - tang[i] * np.dot(u, tang[i])
            u /= np.linalg.norm(u)
        w = np.cross(tang[i], u)
        ring = np.cos(ph)[:, None] * u + np.sin(ph)[:, None] * w
        # a mitred ring: stretch the component along the bend so the wall stays at `radius`
        # from both neighbouring segments (the section of the tube by the bisecting plane)
        if 0 < i < len(c) - 1:
            din, dout = d[i - 1], d[i]
            half = 0.5 * math.acos(max(-1.0, min(1.0, float(np.dot(din, dout)))))
            bend = dout - din
            if np.linalg.norm(bend) > 1e-12 and half > 1e-12:
                bend -= tang[i] * np.dot(bend, tang[i])
                bend /= np.linalg.norm(bend)
                along = ring @ bend
                ring = ring + np.outer(along * (1.0 / math.cos(half) - 1.0), bend)
        rings.append(c[i] + radius * scale * ring)
    v, t = _grid(np.stack(rings), wrap=True)
    n = len(v)
    k = np.arange(n_around)
    extra_v, extra_t = [], []
    if cap_start:
        extra_v.append(c[0])
        extra_t.append(np.stack([np.full(n_around, n), (k + 1) % n_around, k], -1))
        n += 1
    if cap_end:
        last = (len(c) - 1) * n_around
        extra_v.append(c[-1])
        extra_t.append(np.stack([np.full(n_around, n), last + k, last + (k + 1) % n_around], -1))
    if extra_v:
        v = np.vstack([v] + [np.asarray(extra_v)])
        t = np.vstack([t] + extra_t)
    return v, t.astype(np.int64), np.stack(rings)


def box_mesh(center, size, rotation=None):
    """The closed surface of a box (12 triangles, outward normals)."""
    h = 0.5 * np.asarray(size, float)
    R = np.eye(3) if rotation is None else np.asarray(rotation, float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * h
    v = np.asarray(center, float) + corners @ R.T
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    t = [(a, b, c) for a, b, c, d in faces] + [(a, c, d) for a, b, c, d in faces]
    return v, np.array(t, dtype=np.int64)


def join(*pieces):
    """One mesh of several (vertices, triangles) pieces; vertices at identical coordinates (after
    the float32 rounding of STL) become one, so pieces that share an edge are joined along it."""
    v = np.vstack([p[0] for p in pieces])
    offs = np.cumsum([0] + [len(p[0]) for p in pieces[:-1]])
    t = np.vstack([p[1] + o for p, o in zip(pieces, offs)])
    v32 = v.astype(np.float32)
    uniq, inverse = np.unique(v32, axis=0, return_inverse=True)
    return uniq.astype(float), inverse.reshape(-1)[t].astype(np.int64)


def transform(vertices, rotation, shift):
    """vertices moved by world = rotation @ v + shift."""
    return np.asarray(vertices, float) @ np.asarray(rotation, float).T + np.asarray(shift, float)


def closed_edges(triangles) -> bool:
    """True when every edge of the triangles is shared by exactly two of them (formats.md's
    closed mesh; identical vertices must already be merged)."""
    t = np.asarray(triangles)
    edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def write_stl(path, vertices, triangles, name: str = "hrmplan") -> None:
    """Writes a binary STL (float32, little-endian, facet normals from the corner order)."""
    v = np.asarray(vertices, float)
    t = np.asarray(triangles, np.int64)
    if len(t) == 0:
        raise ValueError(f"[hrmplan] write_stl {path}: no triangles")
    corners = v[t].astype(np.float32)
    nrm = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]).astype(np.float64)
    ln = np.linalg.norm(nrm, axis=1)
    if np.any(ln == 0):
        raise ValueError(f"[hrmplan] write_stl {path}: triangle {int(np.argmin(ln))} is degenerate")
    nrm = (nrm / ln[:, None]).astype(np.float32)
    rec = np.zeros(len(t), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    rec["n"], rec["v"] = nrm, corners
    header = name.encode("ascii", "replace")[:80].ljust(80, b" ")
    if header.startswith(b"solid"):
        header = b"binary " + header[7:]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = f"{path}.tmp"
    with open(tmp, "wb") as f:
        f.write(header + struct.pack("<I", len(t)) + rec.tobytes())
    os.replace(tmp, path)
