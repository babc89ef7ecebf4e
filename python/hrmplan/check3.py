"""The independent 3-D plan checker: the referee of the 3-D motion, covers and sweeps.

Like the planar checker (``check.py``, whose follow-the-leader search, sampling and certification
between samples it shares: they are dimension-generic numpy), this module is pure Python +
numpy and shares no code with the C++ core: it reads the 3-D scene and plan JSON itself
(``json`` module, validated as formats.md "3-D scenes and plans" says, errors naming the file
and key path), reads STL (ASCII and binary) and OBJ meshes itself, computes the arm's joint
angles with its own forward kinematics of the paper's arm (Table II axes, README
"Conventions") and measures every distance with its own functions:

- sphere: exact (point-segment distance);
- cylinder (any axis) and box (any rotation): the signed distance to a convex solid is a convex
  function of the point, so along a link's centre segment it is a convex function of the
  parameter; a golden-section search brackets its minimum, and the value reported is a lower
  bound, ``f(t) - |ab| * width``, never above the truth and at most ``DISTANCE_TOL`` (1e-7 L)
  below it (a 1-Lipschitz function of the point, ``|ab|``-Lipschitz in the parameter);
- meshes: exact segment-triangle distances (the closest pair lies on an edge of one of them,
  at an end point of the segment, or the segment crosses the triangle), with a broad phase of
  triangle planes and bounding spheres; a closed mesh (after merging identical vertices, every
  edge shared by exactly two triangles) is a solid: a link inside it, by the generalised
  winding number, is in contact. An open mesh is a surface.

Clearances are capsule clearances (distance of the centre segment minus ``half_width``); between
the samples they are certified as in the plane (every backbone point slides along the polyline
at most the arc it travels, so a clearance drops by at most that much; intervals whose bound
is not positive are bisected), so ``extra["clearance_lower_bound"]`` is a proven lower bound of
the continuous motion's clearance (up to ``DISTANCE_TOL`` and rounding).

Also checked: overlaps of non-neighbour links, node deflections <= 90 degrees, every one of the
arm's 2 links joint angles within ``joint_limit`` along the motion (sampled as densely as the
clearance, refined around the largest), the base plane (every path segment the base travels on
lies in z = z0 within 1e-6 L; a violation names the segment), the path starting with the start
backbone, the tip error and the frames (``s``, ``backbone`` within 1e-4 L of the motion, ``base``
and its heading, ``arm_joints`` reproducing ``backbone`` from the base frame
[Rz(heading), (x, y, z0)] within 1e-4 L).

Conventions: lengths in the scene's unit, angles in radians, ``s`` the tip's arc length from
``path[links]``; links 1..links from the base, obstacles by their index in the scene file.
"""

from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass, field

import numpy as np

from .check import (_ANGLE_EPS, _FRAME_TOL, _HALF_PI, _SPACING_TOL, DEFAULT_SAMPLES_PER_LINK, CheckResult, _at_item,
                    _at_link, _certify, _cumulative, _first_contact_in, _fold_certificate, _outcome_problems,
                    _point_segment, _sample_s, _uncertified_problem, _validate_path, _wrap, ftl_backbones)

__all__ = ["check_plan3", "read_scene3", "read_plan3", "read_mesh", "Scene3", "Plan3", "Mesh",
           "arm_backbone", "arm_joints_from_backbone", "cable_lengths", "segment_segment_distance", "segment_triangle_distance",
           "segment_sphere_clearance", "segment_cylinder_distance", "segment_box_distance",
           "point_cylinder_signed", "point_box_signed", "segment_mesh_distance", "DISTANCE_TOL"]

#: Convex-obstacle distances (cylinders, boxes) are lower bounds within this many link lengths.
DISTANCE_TOL = 1e-7
#: Intervals between samples are bisected until the certified bound is within this many link
#: lengths of the sampled minimum clearance (or up to the bisection depth).
CERTIFY_RESOLUTION = 0.005

_BASE_PLANE_TOL = 1e-6     # formats.md: base plane within 1e-6 L
_FRAME_BB_TOL = 2e-4       # a frame's backbone spacing is a format rule within 2e-4 relative (as planar)
_CABLE_TOL = 1e-6          # a frame's cable_lengths against the cable model, in link lengths
_POLE_EPS = 1e-7           # second angle within 1e-7 rad of +-pi/2: the first is taken as 0
_JOINT_LIMIT_SLACK = 1e-4  # joint_limit up to pi/2 + 1e-4 reads as pi/2 (as the planar reader)
_PAPER_ROBOT = dict(links=8, link_length=128.5, half_width=25.0, joint_limit=math.pi / 2)


def _format_error(msg: str) -> Exception:
    from . import _core

    return _core.FormatError(msg)


# --------------------------------------------------------------------------------------------
# JSON with key paths


class _Node:
    """A JSON value with the file and key path it came from; accessors raise FormatError
    ``[hrmplan] FILE: KEY.PATH: what`` on a missing key, a wrong type or a non-finite number."""

    def __init__(self, value, file: str, path: str = ""):
        self.v, self.file, self.path = value, file, path

    def fail(self, what: str):
        raise _format_error(f"[hrmplan] {self.file}: {self.path + ': ' if self.path else ''}{what}")

    def _child(self, key) -> str:
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        return f"{self.path}.{key}" if self.path else key

    def obj(self) -> "_Node":
        if not isinstance(self.v, dict):
            self.fail(f"expected an object, got {_kind(self.v)}")
        return self

    def get(self, key):
        self.obj()
        return _Node(self.v[key], self.file, self._child(key)) if key in self.v else None

    def at(self, key) -> "_Node":
        n = self.get(key)
        if n is None:
            _Node(None, self.file, self._child(key)).fail("missing required key")
        return n

    def has(self, key) -> bool:
        return isinstance(self.v, dict) and key in self.v

    def items(self) -> list:
        if not isinstance(self.v, list):
            self.fail(f"expected an array, got {_kind(self.v)}")
        return [_Node(x, self.file, self._child(i)) for i, x in enumerate(self.v)]

    def number(self) -> float:
        if isinstance(self.v, bool) or not isinstance(self.v, (int, float)):
            self.fail(f"expected a number, got {_kind(self.v)}")
        x = float(self.v)
        if not math.isfinite(x):
            self.fail(f"must be a finite number, got {x}")
        return x

    def integer(self) -> int:
        if isinstance(self.v, bool) or not isinstance(self.v, (int, float)) or float(self.v) != int(self.v):
            self.fail(f"expected an integer, got {_kind(self.v)}")
        return int(self.v)

    def string(self) -> str:
        if not isinstance(self.v, str):
            self.fail(f"expected a string, got {_kind(self.v)}")
        return self.v

    def vector(self, n: int) -> np.ndarray:
        xs = self.items()
        if len(xs) != n:
            self.fail(f"expected {n} numbers, got {len(xs)}")
        return np.array([x.number() for x in xs])

    def points(self, dim: int, min_count: int = 0) -> np.ndarray:
        xs = self.items()
        if len(xs) < min_count:
            self.fail(f"expected at least {min_count} points, got {len(xs)}")
        return np.array([x.vector(dim) for x in xs], float).reshape(-1, dim)


def _kind(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return f"a boolean ({str(v).lower()})"
    if isinstance(v, (int, float)):
        return f"the number {v}"
    if isinstance(v, str):
        return f"the string {json.dumps(v)}"
    return "an array" if isinstance(v, list) else "an object"


def _load_json(source, what: str):
    """(value, name) of a path, a JSON string is not accepted: a dict or a file path."""
    if isinstance(source, dict):
        return source, f"<{what} dict>"
    name = os.fspath(source)
    try:
        with open(name, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise _format_error(f"[hrmplan] {name}: cannot read the file: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise _format_error(f"[hrmplan] {name}: not a UTF-8 text file") from None
    try:
        return json.loads(text), name
    except json.JSONDecodeError as e:
        raise _format_error(f"[hrmplan] {name}: not valid JSON (line {e.lineno}, column {e.colno}): {e.msg}") from None


def _robot(root: _Node, defaults=_PAPER_ROBOT, required: bool = False) -> dict:
    r = dict(defaults)
    n = root.at("robot") if required else root.get("robot")
    if n is None:
        return r
    n.obj()
    if (v := n.get("links")) is not None:
        r["links"] = v.integer()
        if not 2 <= r["links"] <= 100000:
            v.fail(f"must be an integer >= 2, got {r['links']}")
    for key in ("link_length", "half_width", "joint_limit"):
        if (v := n.get(key)) is not None:
            r[key] = v.number()
    if not r["link_length"] > 0:
        _Node(None, n.file, n._child("link_length")).fail(f"must be > 0, got {r['link_length']}")
    if not r["half_width"] >= 0:
        _Node(None, n.file, n._child("half_width")).fail(f"must be >= 0, got {r['half_width']}")
    jl = r["joint_limit"]
    if not (0 < jl <= _HALF_PI + _JOINT_LIMIT_SLACK):
        _Node(None, n.file, n._child("joint_limit")).fail(
            f"must be in (0, pi/2] (above 90 degrees the follow-the-leader motion is not continuous), got {jl}")
    r["joint_limit"] = min(jl, _HALF_PI)
    return r


# --------------------------------------------------------------------------------------------
# Meshes


@dataclass
class Mesh:
    """A triangle mesh: ``vertices`` (n, 3) after merging identical ones, ``triangles`` (m, 3)
    vertex indices, ``closed`` when every edge is shared by exactly two triangles."""

    vertices: np.ndarray
    triangles: np.ndarray
    closed: bool
    file: str = ""

    @property
    def corners(self) -> np.ndarray:
        """(m, 3, 3) triangle corner points."""
        return self.vertices[self.triangles]


def _mesh_from_soup(corners: np.ndarray, name: str) -> Mesh:
    if len(corners) == 0:
        raise _format_error(f"[hrmplan] {name}: expected at least one triangle, got none")
    flat = corners.reshape(-1, 3)
    verts, inverse = np.unique(flat, axis=0, return_inverse=True)
    tris = inverse.reshape(-1, 3)
    edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return Mesh(verts, tris, bool(np.all(counts == 2)), name)


def read_mesh(path: str | os.PathLike) -> Mesh:
    """Reads an STL (ASCII or binary: a binary file may also start with "solid", its size
    settles it) or Wavefront OBJ (``v`` and ``f`` lines, ``i/j/k`` tokens, negative indices,
    polygons fanned) mesh. FormatError names the file and line."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower()
    if ext not in (".stl", ".obj"):
        raise _format_error(f"[hrmplan] {name}: expected a .stl or .obj mesh file")
    try:
        with open(name, "rb") as f:
            data = f.read()
    except OSError as e:
        raise _format_error(f"[hrmplan] {name}: cannot open mesh file: {e.strerror or e}") from None
    if ext == ".obj":
        return _mesh_from_soup(_read_obj(data, name), name)
    if len(data) >= 84:
        (n,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * n:
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                                count=n, offset=84)
            corners = rec["v"].astype(float)
            bad = ~np.isfinite(corners).all(axis=(1, 2))
            if bad.any():
                raise _format_error(f"[hrmplan] {name}: triangle {int(np.argmax(bad))}: a vertex is not finite")
            return _mesh_from_soup(corners, name)
    if data[:5] == b"solid":
        return _mesh_from_soup(_read_stl_ascii(data, name), name)
    if len(data) < 84:
        raise _format_error(f"[hrmplan] {name}: too short for a binary STL ({len(data)} bytes)")
    (n,) = struct.unpack_from("<I", data, 80)
    raise _format_error(f"[hrmplan] {name}: binary STL with {n} triangles must be {84 + 50 * n} bytes, "
                        f"got {len(data)}")


def _floats(words, name, lineno, line, what):
    try:
        xs = [float(w) for w in words]
    except ValueError:
        xs = []
    if len(xs) < 3 or not all(math.isfinite(x) for x in xs[:3]):
        raise _format_error(f"[hrmplan] {name}: line {lineno}: expected `{what} x y z` with 3 finite numbers, "
                            f"got `{line.strip()}`")
    return xs[:3]


def _read_stl_ascii(data: bytes, name: str) -> np.ndarray:
    tris, face = [], []
    for lineno, raw in enumerate(data.decode("ascii", errors="replace").splitlines(), 1):
        words = raw.split()
        if not words:
            continue
        if words[0] == "vertex":
            face.append(_floats(words[1:4], name, lineno, raw, "vertex"))
        elif words[0] == "endloop":
            if len(face) != 3:
                raise _format_error(f"[hrmplan] {name}: line {lineno}: expected 3 vertices per facet, got {len(face)}")
            tris.append(face)
            face = []
        elif words[0] in ("outer", "facet"):
            face = []
    return np.array(tris, float).reshape(-1, 3, 3)


def _read_obj(data: bytes, name: str) -> np.ndarray:
    verts, tris = [], []
    for lineno, raw in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
        words = raw.split()
        if not words:
            continue
        if words[0] == "v":
            verts.append(_floats(words[1:4], name, lineno, raw, "v"))
        elif words[0] == "f":
            idx = []
            for tok in words[1:]:
                try:
                    k = int(tok.split("/")[0])
                except ValueError:
                    raise _format_error(f"[hrmplan] {name}: line {lineno}: expected a vertex index, got `{tok}`") from None
                i = k - 1 if k > 0 else len(verts) + k
                if k == 0 or not 0 <= i < len(verts):
                    raise _format_error(f"[hrmplan] {name}: line {lineno}: vertex index {k} out of range "
                                        f"(1..{len(verts)})")
                idx.append(i)
            if len(idx) < 3:
                raise _format_error(f"[hrmplan] {name}: line {lineno}: expected a face with >= 3 vertices, "
                                    f"got {len(idx)}")
            tris += [[verts[idx[0]], verts[idx[j]], verts[idx[j + 1]]] for j in range(1, len(idx) - 1)]
    return np.array(tris, float).reshape(-1, 3, 3)


# --------------------------------------------------------------------------------------------
# The arm's own kinematics (the paper's arm, Table II: pair k at [k L, 0, 0], even pairs turn
# about (z, -y), odd pairs about (-y, z), the tip L beyond the last pair).

_Z = np.array([0.0, 0.0, 1.0])
_MY = np.array([0.0, -1.0, 0.0])


def _rot(axis: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations about the unit ``axis`` by ``theta`` (N,) (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    c, s = np.cos(theta)[:, None, None], np.sin(theta)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def _rz(h: np.ndarray) -> np.ndarray:
    return _rot(_Z, np.asarray(h, float))


def _pair_axes(k: int):
    return (_Z, _MY) if k % 2 == 0 else (_MY, _Z)


def arm_backbone(q, link_length: float, base) -> np.ndarray:
    """Forward kinematics: (N, links+1, 3) world backbones of the arm joints ``q`` (N, 2 links)
    from base frames ``base`` (N, 4) = (x, y, z0, heading): T_W_B = [Rz(heading), (x, y, z0)]."""
    q = np.atleast_2d(np.asarray(q, float))
    base = np.atleast_2d(np.asarray(base, float))
    links = q.shape[1] // 2
    R = _rz(base[:, 3])
    p = base[:, :3].copy()
    out = [p]
    for k in range(links):
        a1, a2 = _pair_axes(k)
        R = R @ _rot(a1, q[:, 2 * k]) @ _rot(a2, q[:, 2 * k + 1])
        p = p + link_length * R[:, :, 0]
        out.append(p)
    return np.stack(out, axis=1)


def arm_joints_from_backbone(backbones, heading) -> np.ndarray:
    """The inverse: (N, 2 links) joint angles of world backbones (N, links+1, 3) whose base frame
    turns by ``heading`` (N,) about +z. Each pair's local link direction u gives its angles in
    closed form (even pairs: theta1 = atan2(u_y, u_x), theta2 = atan2(u_z, |u_xy|); odd pairs:
    theta1 = atan2(u_z, u_x), theta2 = atan2(u_y, |u_xz|)), the branch |theta2| <= pi/2, and
    theta1 = 0 where theta2 is +-pi/2 within 1e-7 rad (formats.md)."""
    bb = np.asarray(backbones, float)
    n, links = bb.shape[0], bb.shape[1] - 1
    R = _rz(np.asarray(heading, float))
    q = np.empty((n, 2 * links))
    v = np.diff(bb, axis=1)
    v = v / np.linalg.norm(v, axis=2, keepdims=True)
    for k in range(links):
        u = np.einsum("nji,nj->ni", R, v[:, k])        # R^T v
        if k % 2 == 0:
            t2 = np.arctan2(u[:, 2], np.hypot(u[:, 0], u[:, 1]))
            t1 = np.arctan2(u[:, 1], u[:, 0])
        else:
            t2 = np.arctan2(u[:, 1], np.hypot(u[:, 0], u[:, 2]))
            t1 = np.arctan2(u[:, 2], u[:, 0])
        t1 = np.where(np.abs(np.abs(t2) - _HALF_PI) <= _POLE_EPS, 0.0, t1)
        q[:, 2 * k], q[:, 2 * k + 1] = t1, t2
        a1, a2 = _pair_axes(k)
        R = R @ _rot(a1, t1) @ _rot(a2, t2)
    return q


def cable_lengths(q, link_length: float) -> np.ndarray:
    """The cable lengths (N, 24) of the arm joints ``q`` (N, 2 links): the paper's cable layout
    (README "Conventions": 3 cables per universal joint 120 degrees apart, cable 3k + i ending at
    joint min(k, links - 1) with its hole at k 15 + i 120 degrees in the arm's y-z plane from +y
    towards +z; rho = h = 20 for 128.5 links, scaled with ``link_length``). Each joint a cable
    crosses adds the straight distance between its hole on the proximal disk, at -h along the
    arm's x axis, and on the distal disk, at +h along the next link's x axis, turned by the
    pair's rotation about the joint centre (paper eqs. (2)-(4), written here as a rotation of
    points rather than eq. (4)'s closed form). At q = 0 a cable is 2h per joint it crosses."""
    q = np.atleast_2d(np.asarray(q, float))
    links = q.shape[1] // 2
    rho = h = 20.0 * link_length / 128.5
    k, i = np.divmod(np.arange(24), 3)
    psi = np.radians(k * 15.0 + i * 120.0)
    end = np.minimum(k, links - 1)
    hole = np.c_[np.zeros(24), rho * np.cos(psi), rho * np.sin(psi)]      # (24, 3) in a disk's plane
    out = np.zeros((len(q), 24))
    for j in range(links):
        a1, a2 = _pair_axes(j)
        R = _rot(a1, q[:, 2 * j]) @ _rot(a2, q[:, 2 * j + 1])
        distal = np.einsum("nab,cb->nca", R, hole + [h, 0.0, 0.0])      # (N, 24, 3)
        seg = np.linalg.norm(distal - (hole - [h, 0.0, 0.0]), axis=2)
        out += np.where(end >= j, seg, 0.0)
    return out


# --------------------------------------------------------------------------------------------
# Scenes and plans


@dataclass
class Scene3:
    """A 3-D scene as the checker reads it. Obstacles: ("sphere", center, radius),
    ("cylinder", center, unit axis, radius, half length), ("box", center, rotation, half sizes),
    ("mesh", Mesh)."""

    file: str
    units: str
    links: int
    link_length: float
    half_width: float
    joint_limit: float
    start: np.ndarray
    target: np.ndarray
    tolerance: float
    obstacles: list
    tags: list
    reference: np.ndarray | None = None
    dimension: int = 3

    @property
    def z0(self) -> float:
        """The base plane's height: z of the start backbone's first point."""
        return float(self.start[0, 2])


@dataclass
class Plan3:
    file: str
    status: str
    message: str
    units: str | None
    links: int
    link_length: float
    half_width: float
    joint_limit: float
    path: np.ndarray
    frames: list = field(default_factory=list)   # (s, backbone (links+1, 3), base (3,), arm_joints (2 links,), cable_lengths (24,) or None)
    min_clearance: float | None = None


def read_scene3(source) -> Scene3:
    """Reads and validates a ``dimension: 3`` scene (a file path or a parsed dict); meshes are
    read relative to the scene file. FormatError names the file and key path."""
    value, name = _load_json(source, "scene")
    root = _Node(value, name).obj()
    fmt = root.at("format")
    if fmt.string() != "hrmplan-scene/1":
        fmt.fail(f'expected "hrmplan-scene/1", got {json.dumps(fmt.v)}')
    dim = root.get("dimension")
    if dim is None or dim.integer() != 3:
        (dim or root).fail("this checker reads dimension 3 scenes (\"dimension\": 3)")
    units = "mm"
    if (u := root.get("units")) is not None:
        units = u.string()
        if not units:
            u.fail("must be a non-empty string")
    r = _robot(root)
    links, L = r["links"], r["link_length"]
    start = _start3(root.at("start").obj(), links, L)
    target = root.at("target").vector(3)
    tol = 5.0
    if (t := root.get("tolerance")) is not None:
        tol = t.number()
        if not tol > 0:
            t.fail(f"must be > 0, got {tol}")
    if (w := root.get("walls")) is not None and len(w.items()) > 0:
        w.fail("a dimension 3 scene takes no walls (open meshes are its walls)")
    reference = None
    if (ref := root.get("reference")) is not None:
        reference = ref.points(3, 1)
    obstacles, tags = [], []
    base_dir = os.path.dirname(name) if not name.startswith("<") else "."
    for o in (root.get("obstacles").items() if root.has("obstacles") else []):
        o.obj()
        tn = o.at("type")
        kind = tn.string()
        if kind == "sphere":
            rad = _positive(o.at("radius"))
            obstacles.append(("sphere", o.at("center").vector(3), rad))
        elif kind == "cylinder":
            c = o.at("center").vector(3)
            an = o.at("axis")
            axis = an.vector(3)
            if not np.linalg.norm(axis) > 0:
                an.fail("must be a non-zero vector")
            rad, length = _positive(o.at("radius")), _positive(o.at("length"))
            obstacles.append(("cylinder", c, axis / np.linalg.norm(axis), rad, length / 2))
        elif kind == "box":
            c = o.at("center").vector(3)
            sn = o.at("size")
            size = sn.vector(3)
            for k in range(3):
                if not size[k] > 0:
                    _Node(None, sn.file, sn._child(k)).fail(f"must be > 0, got {size[k]}")
            R = np.eye(3)
            if (rn := o.get("rotation")) is not None:
                rows = rn.items()
                if len(rows) == 9:
                    R = np.array([x.number() for x in rows]).reshape(3, 3)
                elif len(rows) == 3:
                    R = np.array([x.vector(3) for x in rows])
                else:
                    rn.fail(f"expected a 3x3 row-major matrix (3 rows of 3 numbers, or 9 numbers), got {len(rows)} entries")
                off = np.abs(R @ R.T - np.eye(3)).max()
                if off > 1e-6:
                    rn.fail(f"must be orthonormal (R R^T = I within 1e-6), off by {off:.3g}")
                if np.linalg.det(R) < 0:
                    rn.fail(f"must be a proper rotation (det +1), got det {np.linalg.det(R):.6g}")
            obstacles.append(("box", c, R, size / 2))
        elif kind == "mesh":
            fn = o.at("file")
            rel = fn.string()
            if not rel:
                fn.fail("must be a non-empty path")
            if os.path.splitext(rel)[1].lower() not in (".stl", ".obj"):
                fn.fail(f'expected an .stl or .obj file, got "{rel}"')
            full = os.path.normpath(rel if os.path.isabs(rel) else os.path.join(base_dir, rel))
            if not os.path.isfile(full):
                fn.fail(f'no such file "{rel}" (looked for {full})')
            try:
                mesh = read_mesh(full)
            except ValueError as e:
                fn.fail(str(e).removeprefix("[hrmplan] "))
            obstacles.append(("mesh", mesh))
        elif kind in ("circle", "polygon"):
            tn.fail(f'"{kind}" is planar; a dimension 3 scene takes "sphere", "cylinder", "box" or "mesh"')
        else:
            tn.fail(f'unknown obstacle type "{kind}"; expected "sphere", "cylinder", "box" or "mesh"')
        tg = o.get("tag")
        tags.append(tg.v if tg is not None and isinstance(tg.v, str) else "")
    return Scene3(name, units, links, L, r["half_width"], r["joint_limit"], start, target, tol, obstacles, tags,
                  reference)


def _positive(n: _Node) -> float:
    x = n.number()
    if not x > 0:
        n.fail(f"must be > 0, got {x}")
    return x


def _check_spacing(bb: np.ndarray, L: float, rel: float, node: _Node) -> None:
    d = np.linalg.norm(np.diff(bb, axis=0), axis=1)
    for i in np.flatnonzero(np.abs(d - L) > rel * L):
        _Node(None, node.file, node._child(int(i) + 1)).fail(
            f"must be link_length = {L:g} from {node.path}[{i}] (within {rel:g} relative), got {d[i]:.9g}")


def _start3(st: _Node, links: int, L: float) -> np.ndarray:
    if (bn := st.get("backbone")) is not None:
        bb = bn.points(3)
        if len(bb) != links + 1:
            bn.fail(f"expected links+1 = {links + 1} points (robot.links = {links}), got {len(bb)}")
        _check_spacing(bb, L, _SPACING_TOL, bn)
        dz = abs(bb[1, 2] - bb[0, 2])
        if dz > _BASE_PLANE_TOL * L:
            _Node(None, bn.file, bn._child(1)).fail(
                f"the first segment must lie in the base plane z = {bb[0, 2]:.9g} (|dz| <= 1e-6 link_length), "
                f"got dz = {dz:.6g}")
        return bb
    if st.has("base") or st.has("height") or st.has("arm_joints"):
        base = st.at("base").vector(3)
        z0 = st.at("height").number()
        jn = st.at("arm_joints")
        js = jn.items()
        if len(js) != 2 * links:
            jn.fail(f"expected 2 x links = {2 * links} angles, got {len(js)}")
        q = np.array([j.number() for j in js])
        bb = arm_backbone(q[None], L, [[base[0], base[1], z0, base[2]]])[0]
        dz = abs(bb[1, 2] - bb[0, 2])
        if dz > _BASE_PLANE_TOL * L:
            jn.fail(f"the backbone these joints give has its first segment off the base plane (dz = {dz:.6g}; "
                    "pair 0's pitch angle must be 0)")
        return bb
    if st.has("joints") or st.has("heading"):
        st.fail('the {base, heading, joints} form is planar; a dimension 3 scene needs "backbone" or '
                '"base", "height" and "arm_joints"')
    st.fail('expected "backbone" (links+1 points) or "base" [x, y, heading], "height" and "arm_joints"')


def read_plan3(source, scene: Scene3 | None = None) -> Plan3:
    """Reads and validates a 3-D plan (a file path or a parsed dict), against ``scene`` when
    given (units, robot). FormatError names the file and key path."""
    value, name = _load_json(source, "plan")
    root = _Node(value, name).obj()
    fmt = root.at("format")
    if fmt.string() != "hrmplan-plan/1":
        fmt.fail(f'expected "hrmplan-plan/1", got {json.dumps(fmt.v)}')
    sn = root.at("status")
    status = sn.string()
    if status not in ("reached", "failed"):
        sn.fail(f'expected "reached" or "failed", got "{status}"')
    message = root.get("message").string() if root.has("message") else ""
    units = None
    if (u := root.get("units")) is not None:
        units = u.string()
        if not units:
            u.fail("must be a non-empty string")
    r = _robot(root, required=True)
    links, L = r["links"], r["link_length"]
    pn = root.at("path")
    path = pn.points(3)
    if len(path) < links + 1:
        pn.fail(f"needs at least links+1 = {links + 1} points (the start backbone), got {len(path)}")
    for msg in _validate_path(path, links, L):
        key, _, what = msg.partition(": ")
        _Node(None, name, key).fail(what)
    total = float(_cumulative(path)[-1] - _cumulative(path)[links])
    frames = []
    for f in (root.get("frames").items() if root.has("frames") else []):
        f.obj()
        sn = f.at("s")
        s = sn.number()
        if s < -_FRAME_TOL * L or s > total + _FRAME_TOL * L:
            sn.fail(f"must be in [0, {total:.9g}] (the tip's travel along path), got {s}")
        bn = f.at("backbone")
        bb = bn.points(3)
        if len(bb) != links + 1:
            bn.fail(f"expected links+1 = {links + 1} points, got {len(bb)}")
        _check_spacing(bb, L, _FRAME_BB_TOL, bn)
        base = f.at("base").vector(3)
        jn = f.at("arm_joints")
        js = jn.items()
        if len(js) != 2 * links:
            jn.fail(f"expected 2 x links = {2 * links} angles, got {len(js)}")
        q = np.array([j.number() for j in js])
        cables = None
        if (cn := f.get("cable_lengths")) is not None:
            cables = np.array([c.number() for c in cn.items()])
        frames.append((s, bb, base, q, cables))
    min_clear = None
    if (st := root.get("stats")) is not None:
        st.obj()
        if (mc := st.get("min_clearance")) is not None and mc.v is not None:
            min_clear = mc.number()
    if scene is not None:
        if units is not None and units != scene.units:
            root.at("units").fail(f'"{units}" does not match the scene\'s "{scene.units}"')
        if links != scene.links:
            _Node(None, name, "robot.links").fail(f"{links} does not match the scene's {scene.links}")
        for key, mine, theirs in (("link_length", L, scene.link_length), ("half_width", r["half_width"], scene.half_width)):
            if abs(mine - theirs) > 1e-6 * max(abs(mine), abs(theirs)):
                _Node(None, name, f"robot.{key}").fail(f"{mine:.9g} does not match the scene's {theirs:.9g}")
    return Plan3(name, status, message, units, links, L, r["half_width"], r["joint_limit"], path, frames, min_clear)


# --------------------------------------------------------------------------------------------
# Distances (vectorised; every function broadcasts over leading axes)


def _dot(u, v):
    return np.sum(u * v, axis=-1)


def _interior_critical(a0, a1, b0, b1):
    """Distance between the lines' closest points where they lie inside both segments, else inf."""
    u, v, w = a1 - a0, b1 - b0, a0 - b0
    uu, uv, vv, uw, vw = _dot(u, u), _dot(u, v), _dot(v, v), _dot(u, w), _dot(v, w)
    det = uu * vv - uv * uv
    ok = det > 1e-12 * uu * vv
    safe = np.where(ok, det, 1.0)
    s = (uv * vw - vv * uw) / safe
    t = (uu * vw - uv * uw) / safe
    inside = ok & (s > 0) & (s < 1) & (t > 0) & (t < 1)
    d = np.linalg.norm(w + s[..., None] * u - t[..., None] * v, axis=-1)
    return np.where(inside, d, np.inf)


def segment_segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Exact distance between 3-D segments [a0, a1] and [b0, b1]: the least of the four end
    point-to-segment distances and, where the two lines' closest points lie inside both
    segments, their distance (the minimum of the distance over the parameter square is at its
    interior critical point or on its boundary)."""
    a0, a1, b0, b1 = (np.asarray(x, float) for x in (a0, a1, b0, b1))
    best = np.minimum(np.minimum(_point_segment(a0, b0, b1), _point_segment(a1, b0, b1)),
                      np.minimum(_point_segment(b0, a0, a1), _point_segment(b1, a0, a1)))
    return np.minimum(best, _interior_critical(a0, a1, b0, b1))


def segment_triangle_distance(a, b, t0, t1, t2) -> np.ndarray:
    """Exact distance between segments [a, b] and solid triangles (t0, t1, t2).

    The closest pair has a point on the boundary of one of the two (else the segment is
    parallel to the triangle's plane and a boundary pair is as close): an end point of the
    segment against the triangle (its projection inside: the plane distance; else an edge), a
    triangle vertex against the segment, or an edge against the segment's interior (the lines'
    critical point); and 0 where the segment crosses the triangle. Degenerate triangles reduce
    to their edges."""
    a, b, t0, t1, t2 = (np.asarray(x, float) for x in (a, b, t0, t1, t2))
    edges = ((t0, t1), (t1, t2), (t2, t0))
    d = np.minimum(np.minimum(_point_segment(t0, a, b), _point_segment(t1, a, b)), _point_segment(t2, a, b))
    for p0, p1 in edges:
        d = np.minimum(d, np.minimum(_point_segment(a, p0, p1), _point_segment(b, p0, p1)))
        d = np.minimum(d, _interior_critical(a, b, p0, p1))
    n = np.cross(t1 - t0, t2 - t0)
    nn = _dot(n, n)
    inv = 1.0 / np.sqrt(np.where(nn > 0, nn, 1.0))

    def inside(x):
        return (nn > 0) & (_dot(np.cross(t1 - t0, x - t0), n) >= 0) & (_dot(np.cross(t2 - t1, x - t1), n) >= 0) \
            & (_dot(np.cross(t0 - t2, x - t2), n) >= 0)

    da, db = _dot(a - t0, n), _dot(b - t0, n)
    d = np.where(inside(a), np.minimum(d, np.abs(da) * inv), d)
    d = np.where(inside(b), np.minimum(d, np.abs(db) * inv), d)
    cross = ((da > 0) & (db < 0)) | ((da < 0) & (db > 0))
    lam = da / np.where(cross, da - db, 1.0)
    x = a + lam[..., None] * (b - a)
    return np.where(cross & inside(x), 0.0, d)


def segment_sphere_clearance(a, b, center, radius) -> np.ndarray:
    """Signed distance from segments [a, b] to a solid ball (negative: the centre line enters it)."""
    return _point_segment(np.asarray(center, float), np.asarray(a, float), np.asarray(b, float)) - radius


def point_cylinder_signed(p, center, axis, radius, half_length) -> np.ndarray:
    """Exact signed distance from points to a solid finite cylinder (unit ``axis``)."""
    w = np.asarray(p, float) - center
    h = _dot(w, axis)
    rho = np.linalg.norm(w - h[..., None] * axis, axis=-1)
    dh, dr = np.abs(h) - half_length, rho - radius
    return np.minimum(np.maximum(dh, dr), 0.0) + np.hypot(np.maximum(dh, 0.0), np.maximum(dr, 0.0))


def point_box_signed(p, center, rotation, half) -> np.ndarray:
    """Exact signed distance from points to a solid box: world = center + rotation * local
    (broadcasts: ``rotation`` (..., 3, 3))."""
    q = np.abs(np.einsum("...j,...jk->...k", np.asarray(p, float) - center, rotation)) - half
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _convex_segment_min(f, a, b, tol):
    """A lower bound, within ``tol``, of min over t in [0, 1] of f(a + t (b - a)) for a convex,
    1-Lipschitz f of the point (a signed distance to a convex solid). Golden-section search
    keeps a minimiser in [lo, hi]; f is |b - a|-Lipschitz in t, so min f >= f(x) - |b - a| (hi - lo)
    for any x of the bracket, and the ends are exact values."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    lip = np.linalg.norm(d, axis=-1)
    at = lambda t: f(a + t[..., None] * d)  # noqa: E731
    fa, fb = f(a), f(b)
    lo, hi = np.zeros(lip.shape), np.ones(lip.shape)
    x1, x2 = hi - _GOLDEN, lo + _GOLDEN
    f1, f2 = at(x1), at(x2)
    lmax = float(lip.max()) if lip.size else 0.0
    steps = 0 if lmax <= tol else int(math.ceil(math.log(lmax / tol) / -math.log(_GOLDEN))) + 1
    for _ in range(steps):
        left = f1 <= f2     # a minimiser in [lo, x2]
        lo, hi = np.where(left, lo, x1), np.where(left, x2, hi)
        nx1 = np.where(left, hi - _GOLDEN * (hi - lo), x2)
        nx2 = np.where(left, x1, lo + _GOLDEN * (hi - lo))
        # One new evaluation per element: the kept interior point carries its value over.
        t_new = np.where(left, nx1, nx2)
        f_new = at(t_new)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
        x1, x2 = nx1, nx2
    inner = np.minimum(f1, f2) - lip * (hi - lo)
    return np.minimum(np.minimum(fa, fb), inner)


def segment_cylinder_distance(a, b, center, axis, radius, half_length, tol) -> np.ndarray:
    """Signed distance from segments [a, b] to a solid finite cylinder: a lower bound within
    ``tol`` (negative: the centre line enters the cylinder; its magnitude then bounds the depth
    of the deepest point from below)."""
    return _convex_segment_min(lambda p: point_cylinder_signed(p, center, axis, radius, half_length), a, b, tol)


def segment_box_distance(a, b, center, rotation, half, tol) -> np.ndarray:
    """Signed distance from segments [a, b] to a solid rotated box: a lower bound within ``tol``."""
    return _convex_segment_min(lambda p: point_box_signed(p, center, rotation, half), a, b, tol)


class _MeshIndex:
    """A mesh prepared for segment queries: corners, planes, bounding spheres."""

    def __init__(self, mesh: Mesh):
        self.mesh = mesh
        c = mesh.corners
        self.t0, self.t1, self.t2 = c[:, 0], c[:, 1], c[:, 2]
        n = np.cross(self.t1 - self.t0, self.t2 - self.t0)
        nn = np.linalg.norm(n, axis=1)
        self.good_plane = nn > 0
        self.normal = n / np.where(nn > 0, nn, 1.0)[:, None]
        self.offset = np.sum(self.normal * self.t0, axis=1)
        self.center = c.mean(axis=1)
        self.radius = np.linalg.norm(c - self.center[:, None], axis=2).max(axis=1)
        self.lo, self.hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
        # Edge planes: through each edge, containing the normal, facing away from the triangle.
        # The triangle lies behind all three, so a segment entirely in front of one by e is at
        # least e away (this is what prunes long thin triangles, which bounding spheres cannot).
        m_list, o_list = [], []
        for p0, p1, opp in ((self.t0, self.t1, self.t2), (self.t1, self.t2, self.t0), (self.t2, self.t0, self.t1)):
            mvec = np.cross(p1 - p0, self.normal)
            mn = np.linalg.norm(mvec, axis=1)
            mvec = mvec / np.where(mn > 0, mn, 1.0)[:, None]
            flip = np.sum(mvec * (opp - p0), axis=1) > 0
            mvec[flip] *= -1
            mvec[~(self.good_plane & (mn > 0))] = 0.0
            m_list.append(mvec)
            o_list.append(np.sum(mvec * p0, axis=1))
        self.edge_normal = np.concatenate(m_list)        # (3T, 3)
        self.edge_offset = np.concatenate(o_list)        # (3T,)

    def lower_bounds(self, a, b):
        """(M, T) lower bounds of the distances from segments to triangles: the largest of the
        bounding-sphere bound, the distance to the triangle's plane and the distances to the
        half-spaces behind its three edge planes."""
        t = len(self.t0)
        # Segment to bounding-sphere centre, all (M, T) terms by matrix products.
        d = b - a
        dd = np.maximum(np.sum(d * d, axis=1), 1e-300)[:, None]
        ac = a @ self.center.T                                      # (M, T)
        cd = d @ self.center.T - np.sum(a * d, axis=1)[:, None]     # (c - a) . d
        u = np.clip(cd / dd, 0.0, 1.0)
        dist2 = np.sum(a * a, axis=1)[:, None] - 2 * ac + np.sum(self.center ** 2, axis=1)[None] - 2 * u * cd + u * u * dd
        sph = np.sqrt(np.maximum(dist2, 0.0)) - self.radius[None] - 1e-9 * (1.0 + self.radius[None])
        da = a @ self.normal.T - self.offset
        db = b @ self.normal.T - self.offset
        lb = np.where(da * db <= 0, 0.0, np.minimum(np.abs(da), np.abs(db)))
        lb = np.where(self.good_plane[None], lb, 0.0)
        lb = np.maximum(lb, sph)
        ea = a @ self.edge_normal.T - self.edge_offset
        eb = b @ self.edge_normal.T - self.edge_offset
        e = np.maximum(np.minimum(ea, eb), 0.0)
        return np.maximum(lb, np.maximum(np.maximum(e[:, :t], e[:, t:2 * t]), e[:, 2 * t:]))

    def distance(self, a, b, chunk_elems: int = 250_000):
        """(M,) exact unsigned distances from segments (M, 3) to the mesh surface."""
        m, t = len(a), len(self.t0)
        out = np.empty(m)
        step = max(1, chunk_elems // max(t, 1))
        for i in range(0, m, step):
            aa, bb = a[i: i + step], b[i: i + step]
            lb = self.lower_bounds(aa, bb)                          # (M', T)
            first = np.argmin(lb, axis=1)
            rows = np.arange(len(aa))
            ub = segment_triangle_distance(aa, bb, self.t0[first], self.t1[first], self.t2[first])
            cand_r, cand_t = np.nonzero(lb < ub[:, None])
            d = segment_triangle_distance(aa[cand_r], bb[cand_r], self.t0[cand_t], self.t1[cand_t], self.t2[cand_t])
            best = ub.copy()
            np.minimum.at(best, cand_r, d)
            out[i: i + step] = best
            del rows
        return out

    def inside(self, p, chunk_elems: int = 4_000_000):
        """(M,) True where points lie inside the closed mesh (generalised winding number > 1/2:
        the solid angles of all triangles seen from the point, Van Oosterom and Strackee)."""
        res = np.zeros(len(p), bool)
        box = np.all((p >= self.lo) & (p <= self.hi), axis=1)
        idx = np.flatnonzero(box)
        step = max(1, chunk_elems // max(len(self.t0), 1))
        for i in range(0, len(idx), step):
            q = p[idx[i: i + step]][:, None, :]
            A, B, C = self.t0[None] - q, self.t1[None] - q, self.t2[None] - q
            la, lb, lc = (np.linalg.norm(x, axis=2) for x in (A, B, C))
            num = _dot(A, np.cross(B, C))
            den = la * lb * lc + _dot(A, B) * lc + _dot(B, C) * la + _dot(C, A) * lb
            w = np.sum(2 * np.arctan2(num, den), axis=1) / (4 * math.pi)
            res[idx[i: i + step]] = np.abs(w) > 0.5
        return res


def segment_mesh_distance(a, b, mesh: Mesh) -> np.ndarray:
    """Distance from segments (M, 3) to a mesh: the exact distance to its surface, negated for a
    closed mesh where the segment lies inside the solid (a segment that does not touch the
    surface is entirely inside or outside; its first end point decides)."""
    idx = _MeshIndex(mesh)
    a, b = np.asarray(a, float).reshape(-1, 3), np.asarray(b, float).reshape(-1, 3)
    d = idx.distance(a, b)
    if mesh.closed:
        pos = d > 0
        ins = np.zeros(len(a), bool)
        ins[pos] = idx.inside(a[pos])
        d = np.where(ins, -d, d)
    return d


class _Clearances3:
    """Clearances of many capsules (segments a->b, radius hw) to every obstacle of a 3-D scene."""

    def __init__(self, sc: Scene3):
        self.hw = sc.half_width
        self.tol = DISTANCE_TOL * sc.link_length
        self.obstacles = sc.obstacles
        self.meshes = {i: _MeshIndex(o[1]) for i, o in enumerate(sc.obstacles) if o[0] == "mesh"}
        self.groups: dict[str, list[int]] = {}
        for i, o in enumerate(sc.obstacles):
            self.groups.setdefault(o[0], []).append(i)
        self.names = []
        for i, o in enumerate(sc.obstacles):
            what = o[0] if o[0] != "mesh" else ("closed mesh" if o[1].closed else "open mesh")
            tag = f", {sc.tags[i]}" if sc.tags[i] else ""
            self.names.append(("obstacle", i, f"obstacle {i} ({what}{tag})"))

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(..., items) capsule clearances for segments a, b (..., 3). Each segment's smallest
        clearance is exact (cylinders and boxes within ``DISTANCE_TOL``); a cylinder or box whose
        bounding-sphere bound already exceeds an end point's distance to some obstacle gets that
        bound instead, a valid lower bound (what the certification needs)."""
        shape = a.shape[:-1]
        a2, b2 = a.reshape(-1, 3), b.reshape(-1, 3)
        m = len(a2)
        out = np.empty((m, len(self.obstacles)))
        ub = np.full(m, np.inf)
        convex = []
        for kind, idx in self.groups.items():
            o = [self.obstacles[i] for i in idx]
            if kind == "sphere":
                d = segment_sphere_clearance(a2[:, None], b2[:, None], np.array([x[1] for x in o]),
                                             np.array([x[2] for x in o]))
            elif kind == "mesh":
                d = np.empty((m, len(idx)))
                for col, i in enumerate(idx):
                    mi = self.meshes[i]
                    dm = mi.distance(a2, b2)
                    if self.obstacles[i][1].closed:
                        pos = dm > 0
                        ins = np.zeros(m, bool)
                        ins[pos] = mi.inside(a2[pos])
                        dm = np.where(ins, -dm, dm)
                    d[:, col] = dm
            else:
                c = np.array([x[1] for x in o])
                if kind == "cylinder":
                    params = (c, np.array([x[2] for x in o]), np.array([x[3] for x in o]), np.array([x[4] for x in o]))
                    point = point_cylinder_signed
                    reach = np.hypot(params[2], params[3])
                else:
                    params = (c, np.array([x[2] for x in o]), np.array([x[3] for x in o]))
                    point = point_box_signed
                    reach = np.linalg.norm(params[2], axis=1)
                lb = _point_segment(c, a2[:, None], b2[:, None]) - reach
                d_end = np.minimum(point(a2[:, None], *params), point(b2[:, None], *params))
                ub = np.minimum(ub, d_end.min(axis=1))
                convex.append((idx, params, point, lb))
                continue
            out[:, idx] = d
            ub = np.minimum(ub, d.min(axis=1))
        for idx, params, point, lb in convex:
            out[:, idx] = lb
            r, k = np.nonzero(lb <= ub[:, None])
            if len(r):
                sub = tuple(p[k] for p in params)
                out[r, np.asarray(idx)[k]] = _convex_segment_min(lambda p: point(p, *sub), a2[r], b2[r], self.tol)
        return (out - self.hw).reshape(shape + (len(self.obstacles),))


def _self_clearance3(bb: np.ndarray, hw: float):
    links = bb.shape[1] - 1
    pairs = np.array([(i, j) for i in range(links) for j in range(i + 2, links)], dtype=int).reshape(-1, 2)
    if len(pairs) == 0:
        return np.full((len(bb), 0), np.inf), pairs
    return segment_segment_distance(bb[:, pairs[:, 0]], bb[:, pairs[:, 0] + 1], bb[:, pairs[:, 1]],
                                    bb[:, pairs[:, 1] + 1]) - 2 * hw, pairs


# --------------------------------------------------------------------------------------------
# The check


def _deflections3(path: np.ndarray) -> np.ndarray:
    v = np.diff(path, axis=0)
    u, w = v[:-1], v[1:]
    return np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.sum(u * w, axis=1))


def _base_heading(path, cum, sigma, L, after: bool = False):
    """Heading of the path segment a base point at arc length sigma lies on; on a node, the
    segment arriving at it (``after``: the one leaving it), path[0] on segment 0."""
    shift = 1e-9 * L if after else -1e-9 * L
    i = np.clip(np.searchsorted(cum, sigma + shift, side="right") - 1, 0, len(path) - 2)
    d = path[i + 1] - path[i]
    return np.arctan2(d[..., 1], d[..., 0])


def _fail_result(problems, samples_per_link, sc, pl):
    nan = math.nan
    return CheckResult(False, problems, 0, samples_per_link, nan, None, nan, None, None, nan, sc.tolerance,
                       pl.status, nan, None, nan, sc.joint_limit, nan, pl.min_clearance, sc.units)


def check_plan3(scene, plan, samples_per_link: int = DEFAULT_SAMPLES_PER_LINK, *, chunk: int = 1000) -> CheckResult:
    """Checks a 3-D plan against its scene, independently of the C++ core (see the module doc).

    Args:
        scene: a ``Scene3`` (``read_scene3``), a scene file path or a parsed scene dict.
        plan: a ``Plan3``, a plan file path or a parsed plan dict.
        samples_per_link: tip positions per link length of travel (>= 1; every node and frame's
            s are sampled too).
        chunk: samples processed at once (memory bound).

    Returns:
        CheckResult (as the planar ``check_plan``); ``extra`` holds ``clearance_lower_bound``
        (certified between samples), ``refined_samples``, ``base_plane_z``,
        ``base_travelled_segments`` and ``distance_tolerance``.

    Raises:
        FormatError: a file or dict breaks the format (names the file and key path).
    """
    from . import _core

    if not isinstance(samples_per_link, (int, np.integer)) or samples_per_link < 1:
        raise _core.InvalidArgument(f"[hrmplan] check_plan3: samples_per_link must be an integer >= 1, "
                                    f"got {samples_per_link!r}")
    sc = scene if isinstance(scene, Scene3) else read_scene3(scene)
    pl = plan if isinstance(plan, Plan3) else read_plan3(plan, sc)
    problems: list[str] = []
    links, L, hw = sc.links, sc.link_length, sc.half_width
    limit = min(sc.joint_limit, pl.joint_limit)
    path = pl.path
    z0 = sc.z0

    if len(path) >= links + 1:
        dev = np.abs(path[: links + 1] - sc.start).max()
        if dev > _SPACING_TOL * L:
            problems.append(f"path does not start with the scene's start backbone (off by {dev:.6g})")
    defl = _deflections3(path)
    max_defl = float(defl.max()) if len(defl) else 0.0
    for i in np.flatnonzero(defl > _HALF_PI + _ANGLE_EPS):
        problems.append(f"path[{i + 1}]: node deflection {math.degrees(defl[i]):.6g} deg exceeds 90 deg "
                        "(the motion jumps)")

    cum = _cumulative(path)
    total = float(cum[-1] - cum[links])
    node_s = list(cum[links:] - cum[links])
    frame_s = [f[0] for f in pl.frames if 0.0 <= f[0] <= total]
    s_all = _sample_s(total, L, int(samples_per_link), node_s + frame_s)

    # The motion must be defined from start to end before anything is measured on it.
    _, sig_end = ftl_backbones(path, links, L, [0.0, total], return_arc=True)
    if not np.all(np.isfinite(sig_end)):
        bb, sig = ftl_backbones(path, links, L, s_all, return_arc=True)
        bad = ~np.all(np.isfinite(sig), axis=1)
        problems.append(f"the motion is undefined at s = {float(s_all[np.argmax(bad)]):.6g}: a backbone point "
                        "would lie before path[0]")
        return _fail_result(problems, samples_per_link, sc, pl)

    # The base plane: every segment the base point travels on (it is inside it at some s).
    base_end = float(sig_end[1, 0])
    travelled = int(np.count_nonzero(cum[:-1] < base_end - 1e-9 * L))
    off_plane = np.abs(path[:, 2] - z0)
    for i in range(travelled):
        worst = max(off_plane[i], off_plane[i + 1])
        if worst > _BASE_PLANE_TOL * L:
            j = i if off_plane[i] >= off_plane[i + 1] else i + 1
            problems.append(f"path segment {i} (path[{i}] -> path[{i + 1}]) leaves the base plane z = {z0:.9g}: "
                            f"the base travels on it but path[{j}] is {path[j, 2] - z0:+.6g} off "
                            "(more than 1e-6 link_length)")

    clear = _Clearances3(sc)
    best, best_self, best_joint, first_contact = (math.inf, None), (math.inf, None), (0.0, None), None
    sig_l, c_l, cs_l = [], [], []
    for start in range(0, len(s_all), chunk):
        bb, sigma = ftl_backbones(path, links, L, s_all[start: start + chunk], return_arc=True)
        sig_l.append(sigma)
        c_l.append(clear(bb[:, :-1], bb[:, 1:]))                   # (N, links, items)
        cs, pairs = _self_clearance3(bb, hw)                        # (N, P)
        cs_l.append(cs)
        q = np.abs(arm_joints_from_backbone(bb, _base_heading(path, cum, sigma[:, 0], L)))
        n_i, k_i = np.unravel_index(int(np.argmax(q)), q.shape)
        if q[n_i, k_i] > best_joint[0]:
            best_joint = (float(q[n_i, k_i]), (float(s_all[start + n_i]), int(k_i)))
    sig, c, cs = np.concatenate(sig_l), np.concatenate(c_l), np.concatenate(cs_l)
    s = s_all
    if c.size:
        n_i, l_i, o_i = np.unravel_index(int(np.argmin(c)), c.shape)
        best = (float(c[n_i, l_i, o_i]), (float(s[n_i]), int(l_i), int(o_i)))
    if cs.size:
        n_i, p_i = np.unravel_index(int(np.argmin(cs)), cs.shape)
        best_self = (float(cs[n_i, p_i]), (float(s[n_i]), int(pairs[p_i, 0]), int(pairs[p_i, 1])))
    first_contact = _first_contact_in(s, c, cs, pairs, clear.names)

    def neighbourhood(s0, n=201):
        k = int(np.searchsorted(s_all, s0))
        return np.linspace(s_all[max(k - 1, 0)], s_all[min(k + 1, len(s_all) - 1)], n)

    # Refine the sampled minimum clearance and the largest joint angle between their neighbours.
    if best[1] is not None and len(s_all) > 1:
        s_fine = neighbourhood(best[1][0])
        bb = ftl_backbones(path, links, L, s_fine)
        cf = clear(bb[:, :-1], bb[:, 1:])
        n_i, l_i, o_i = np.unravel_index(int(np.argmin(cf)), cf.shape)
        if cf[n_i, l_i, o_i] < best[0]:
            best = (float(cf[n_i, l_i, o_i]), (float(s_fine[n_i]), int(l_i), int(o_i)))
    if best_joint[1] is not None and len(s_all) > 1:
        s_fine = neighbourhood(best_joint[1][0])
        bb, sig_f = ftl_backbones(path, links, L, s_fine, return_arc=True)
        for after in (False, True):
            q = np.abs(arm_joints_from_backbone(bb, _base_heading(path, cum, sig_f[:, 0], L, after)))
            n_i, k_i = np.unravel_index(int(np.argmax(q)), q.shape)
            if q[n_i, k_i] > best_joint[0]:
                best_joint = (float(q[n_i, k_i]), (float(s_fine[n_i]), int(k_i)))

    # Certify between the samples, to within CERTIFY_RESOLUTION L of the sampled minimum.
    refine_to = max(0.0, best[0] - CERTIFY_RESOLUTION * L) if math.isfinite(best[0]) else 0.0
    lower, contact2, uncertified, refined = _certify(path, links, L, hw, clear, s_all, self_clear=_self_clearance3,
                                                     initial=(sig, c, cs), refine_to=refine_to, split_bound=True)
    first_contact, best = _fold_certificate(contact2, first_contact, best, clear.names)
    problems += _uncertified_problem(uncertified)
    self_at = _at_link(best_self[1])
    joint_at = None
    if best_joint[1] is not None:
        s0, k0 = best_joint[1]
        axis = ("z" if k0 % 4 in (0, 3) else "-y")
        joint_at = {"s": s0, "link": k0 // 2 + 1, "kind": "joint", "index": k0,
                    "what": f"arm_joints[{k0}] (pair {k0 // 2}, about {axis})"}
    if best_joint[0] > limit + _ANGLE_EPS:
        problems.append(f"{joint_at['what']} reaches {best_joint[0]:.6g} rad at s = {joint_at['s']:.6g}, "
                        f"beyond joint_limit {limit:.6g}")
    tip_error = float(np.linalg.norm(path[-1] - sc.target))
    problems += _outcome_problems(first_contact, tip_error, sc.tolerance, pl.status, pl.message)

    max_frame_err = math.nan
    if pl.frames:
        max_frame_err = _check_frames(pl, path, cum, links, L, total, z0, problems)

    return CheckResult(
        ok=not problems, problems=problems, samples=int(len(s_all)), samples_per_link=int(samples_per_link),
        min_clearance=best[0], min_clearance_at=_at_item(best[1], clear.names), min_self_clearance=best_self[0],
        min_self_clearance_at=self_at, first_contact=first_contact, tip_error=tip_error, tolerance=sc.tolerance,
        status=pl.status, max_joint_angle=best_joint[0], max_joint_angle_at=joint_at, max_node_deflection=max_defl,
        joint_limit=limit, max_frame_error=max_frame_err, planner_min_clearance=pl.min_clearance, units=sc.units,
        extra={"clearance_lower_bound": lower if math.isfinite(lower) else None, "refined_samples": refined,
               "dimension": 3, "base_plane_z": z0, "base_travelled_segments": travelled,
               "distance_tolerance": DISTANCE_TOL * L})


def _check_frames(pl: Plan3, path, cum, links, L, total, z0, problems) -> float:
    """Frames are samples of the motion: backbone and base point within 1e-4 L, the heading of
    the base's segment (either one at a node), arm_joints reproducing the backbone, and
    cable_lengths, where a frame has them, the model's at its arm_joints within 1e-6 L."""
    fs = np.array([f[0] for f in pl.frames])
    fbb = np.stack([f[1] for f in pl.frames])
    fbase = np.stack([f[2] for f in pl.frames])
    fq = np.stack([f[3] for f in pl.frames])
    mine, sig = ftl_backbones(path, links, L, np.clip(fs, 0.0, total), return_arc=True)
    err_bb = np.abs(fbb - mine).max(axis=(1, 2)) / L
    err_bb = np.where(np.isfinite(err_bb), err_bb, np.inf)
    err_base = np.abs(fbase[:, :2] - mine[:, 0, :2]).max(axis=1) / L
    h_before = _base_heading(path, cum, sig[:, 0], L)
    h_after = _base_heading(path, cum, sig[:, 0], L, after=True)
    err_h = np.minimum(np.abs(_wrap(fbase[:, 2] - h_before)), np.abs(_wrap(fbase[:, 2] - h_after)))
    base = np.c_[fbase[:, 0], fbase[:, 1], np.full(len(fs), z0), fbase[:, 2]]
    err_fk = np.abs(arm_backbone(fq, L, base) - fbb).max(axis=(1, 2)) / L
    for i in np.flatnonzero((err_bb > _FRAME_TOL) | (err_base > _FRAME_TOL)):
        problems.append(f"frames[{i}] (s = {fs[i]:.6g}) is {max(err_bb[i], err_base[i]):.3g} link lengths off the "
                        "motion (more than 1e-4)")
    for i in np.flatnonzero(err_h > 1e-6):
        problems.append(f"frames[{i}].base heading {fbase[i, 2]:.9g} is not the heading of its path segment")
    for i in np.flatnonzero(err_fk > _FRAME_TOL):
        problems.append(f"frames[{i}].arm_joints give a backbone {err_fk[i]:.3g} link lengths from frames[{i}].backbone "
                        "(forward kinematics from the base frame; more than 1e-4)")
    with_cables = [i for i, f in enumerate(pl.frames) if f[4] is not None]
    if with_cables:
        model = cable_lengths(fq[with_cables], L)
        for row, i in enumerate(with_cables):
            got = pl.frames[i][4]
            if len(got) != model.shape[1]:
                problems.append(f"frames[{i}].cable_lengths has {len(got)} lengths; the arm has {model.shape[1]} cables")
                continue
            c = int(np.argmax(np.abs(got - model[row])))
            if abs(got[c] - model[row, c]) > _CABLE_TOL * L:
                problems.append(f"frames[{i}].cable_lengths[{c}] is {got[c]:.9g}; the cable model gives {model[row, c]:.9g} "
                                f"at frames[{i}].arm_joints (more than {_CABLE_TOL:g} link lengths apart)")
    return float(np.max(np.maximum(np.maximum(err_bb, err_base), err_fk)))
