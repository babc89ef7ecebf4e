"""``hrmplan view``: one self-contained HTML file with an interactive 3-D view of a scene and,
optionally, a plan (``hrmplan-plan/1``) or a trajectory (``hrmplan-trajectory/1``).

The page draws with three.js (vendored here under its MIT licence, ``LICENSE.three.txt``: the
minified module build ``three.module.min.js`` r170 and the ``OrbitControls`` addon from the
npm package ``three@0.170.0``), inlined into the page as ``data:`` modules of an import map, so
the file opens offline from disk: no server, no network, no external URL. hrmplan writes the
page and its data (``view_data``); three.js renders.

What is drawn:

- planar scenes (the x-y plane, z up): obstacles extruded to prisms (circles as cylinders),
  walls as thin vertical ribbons; 3-D scenes: spheres, cylinders, boxes and meshes (read
  through the C++ readers ``_core.read_scene`` / ``_core.read_mesh``; meshes translucent so
  the arm inside a casing stays visible);
- the start backbone (faint), the target, the reference when the scene has one;
- the plan's node path and, for planar plans, the dynamic safety envelopes C_p of its corners
  (``_core.chain_swept_regions``) as translucent regions under the arm;
- the arm as capsules (radius ``half_width``) that move along the motion: a slider over the
  plan's tip arc length ``s`` (or the trajectory's time ``t``), play / pause, an orbit camera.

Motions: a planar plan is sampled from its path with the library's follow-the-leader motion
(``_core.follow_the_leader_backbone``); a 3-D plan is read with the ``json`` module (its frames
carry backbones, formats.md "3-D scenes and plans"); a trajectory's samples carry ``base`` and
``arm_joints``, turned into backbones by the forward kinematics (``Hrm.world_backbone``; in a
planar scene the arm's x-z plane is the scene's plane, README "Conventions").

The URL fragment sets the view, for links and tests: ``#s=120.5`` (or ``t=3.2``, ``frame=7``)
picks the motion sample (through the slider), ``eye=x,y,z&target=x,y,z&fov=45`` the camera
(scene units, vertical field of view in degrees), ``play=1`` starts playing, ``obstacles=0`` /
``envelopes=0`` / ``path=0`` hide those layers. After the first frame is drawn the page sets
``document.body.dataset.ready = "1"`` (``data-error`` holds a script error, if any).
"""

from __future__ import annotations

import base64
import json
import math
import os
from importlib import resources

import numpy as np

__all__ = ["view_data", "view_html", "write_view", "THREE_VERSION", "ARM_COLOR"]

#: The vendored three.js release.
THREE_VERSION = "0.170.0"
#: The arm's colour in the page (RGB hex); the tests look for it in screenshots.
ARM_COLOR = "#d7263d"

#: At most this many motion samples go into a page (a trajectory at 1 kHz is thinned evenly).
MAX_SAMPLES = 2000


def _fail(message: str):
    from .. import _core

    raise _core.FormatError(f"[hrmplan] {message}")


def _mesh_closed(triangles: np.ndarray, vertices: np.ndarray) -> bool:
    """formats.md: after merging identical vertices, every edge shared by exactly two triangles."""
    _, inverse = np.unique(vertices, axis=0, return_inverse=True)
    tri = inverse.reshape(-1)[triangles]
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(len(counts)) and bool(np.all(counts == 2))


def _scene_block(scene) -> dict:
    from .. import _core
    from ..plot import _arc_points  # the walls' arcs as the 2-D plots sample them

    r = scene.robot
    out: dict = {
        "dimension": int(scene.dimension),
        "links": int(r.links), "link_length": float(r.link_length), "half_width": float(r.half_width),
        "start": np.asarray(scene.start_backbone, float).tolist(),
        "target": np.asarray(scene.target, float).tolist(), "tolerance": float(scene.tolerance),
        "reference": None if scene.reference is None else np.asarray(scene.reference, float).tolist(),
        "obstacles": [], "walls": [],
    }
    if scene.dimension == 2:
        for o in scene.obstacles:
            if hasattr(o, "radius"):
                out["obstacles"].append({"type": "circle", "center": np.asarray(o.center).tolist(), "radius": o.radius})
            else:
                out["obstacles"].append({"type": "polygon", "points": np.asarray(o.points).tolist()})
        for w in scene.walls:
            pts = _arc_points(w.center, w.radius, w.start, w.end) if hasattr(w, "radius") else np.asarray(w.points)
            out["walls"].append(np.asarray(pts, float).tolist())
        return out
    for o in scene.obstacles:
        if isinstance(o, _core.Sphere):
            out["obstacles"].append({"type": "sphere", "center": np.asarray(o.center).tolist(), "radius": o.radius})
        elif isinstance(o, _core.Cylinder):
            out["obstacles"].append({"type": "cylinder", "center": np.asarray(o.center).tolist(),
                                     "axis": np.asarray(o.axis).tolist(), "radius": o.radius, "length": o.length})
        elif isinstance(o, _core.Box):
            out["obstacles"].append({"type": "box", "center": np.asarray(o.center).tolist(),
                                     "size": np.asarray(o.size).tolist(),
                                     "rotation": np.asarray(o.rotation).reshape(-1).tolist()})
        else:
            vertices, triangles = _core.read_mesh(o.resolved_path or o.file)
            vertices = np.asarray(vertices, float)
            triangles = np.asarray(triangles, np.int64)
            out["obstacles"].append({"type": "mesh", "vertices": vertices.reshape(-1).tolist(),
                                     "triangles": triangles.reshape(-1).tolist(),
                                     "closed": _mesh_closed(triangles, vertices)})
    return out


def _number_list(value, n: int | None, where: str) -> np.ndarray:
    ok = isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        _fail(f"{where}: expected a list of numbers, got {type(value).__name__}")
    if n is not None and len(value) != n:
        _fail(f"{where}: expected {n} numbers, got {len(value)}")
    a = np.asarray(value, float)
    if not np.all(np.isfinite(a)):
        _fail(f"{where}: expected finite numbers, got {value}")
    return a


def _check_robot(doc: dict, scene, source: str) -> None:
    """The motion file's robot block and units must be the scene's (as read_plan checks)."""
    r = scene.robot
    robot = doc.get("robot")
    if not isinstance(robot, dict):
        _fail(f"{source}: robot: expected an object, got {type(robot).__name__}")
    for key, want in (("links", r.links), ("link_length", r.link_length), ("half_width", r.half_width)):
        got = robot.get(key)
        if not isinstance(got, (int, float)) or isinstance(got, bool):
            _fail(f"{source}: robot.{key}: expected a number, got {got!r}")
        if abs(got - want) > 1e-6 * max(1.0, abs(want)):
            _fail(f"{source}: robot.{key}: {got} does not match the scene's {want}")
    units = doc.get("units")
    if units is not None and units != scene.units:
        _fail(f"{source}: units: \"{units}\" does not match the scene's \"{scene.units}\"")


def _planar_plan_motion(scene, plan_path: str) -> dict:
    from .. import _core

    plan = _core.read_plan(plan_path, scene)
    path = np.asarray(plan.path, float)
    r = scene.robot
    links, L = int(r.links), float(r.link_length)
    total = float(np.sum(np.linalg.norm(np.diff(path[links:], axis=0), axis=1)))
    # Evenly spaced samples plus every node (the tip's corners), capped in number.
    count = int(min(MAX_SAMPLES, max(2, math.ceil(total / (L / 16.0)) + 1)))
    nodes = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path[links:], axis=0), axis=1))])
    s = np.unique(np.concatenate([np.linspace(0.0, total, count), nodes]))
    s = s[(s >= 0) & (s <= total)]
    backbones = np.asarray(_core.follow_the_leader_backbone(path, links, L, s), float)
    try:
        envelopes = [np.asarray(p, float).tolist() for p in _core.chain_swept_regions(path, L, float(r.half_width))]
    except ValueError:  # a failed plan's chain may not admit envelopes; the motion is still drawn
        envelopes = []
    return {"kind": "plan", "param": "s", "status": str(plan.status), "message": plan.message,
            "path": path.tolist(), "values": s.tolist(), "backbones": backbones.tolist(), "envelopes": envelopes}


def _plan3_motion(scene, doc: dict, source: str) -> dict:
    _check_robot(doc, scene, source)
    links = int(scene.robot.links)
    path = doc.get("path")
    if not isinstance(path, list) or len(path) < links + 1:
        _fail(f"{source}: path: expected a list of at least {links + 1} points")
    path = np.array([_number_list(p, 3, f"{source}: path[{i}]") for i, p in enumerate(path)])
    frames = doc.get("frames")
    if not isinstance(frames, list) or not frames:
        _fail(f"{source}: frames: a 3-D plan needs its frames (with backbones) to be viewed")
    values, backbones = [], []
    for i, f in enumerate(frames):
        where = f"{source}: frames[{i}]"
        if not isinstance(f, dict):
            _fail(f"{where}: expected an object")
        s = f.get("s")
        if not isinstance(s, (int, float)) or isinstance(s, bool) or not math.isfinite(s):
            _fail(f"{where}.s: expected a finite number, got {s!r}")
        bb = f.get("backbone")
        if not isinstance(bb, list) or len(bb) != links + 1:
            _fail(f"{where}.backbone: expected {links + 1} points")
        backbones.append([_number_list(p, 3, f"{where}.backbone[{j}]").tolist() for j, p in enumerate(bb)])
        values.append(float(s))
    if any(b < a for a, b in zip(values, values[1:])):
        _fail(f"{source}: frames: s must not decrease")
    status = doc.get("status")
    return {"kind": "plan", "param": "s", "status": str(status), "message": str(doc.get("message", "")),
            "path": path.tolist(), "values": values, "backbones": backbones, "envelopes": []}


def _trajectory_motion(scene, doc: dict, source: str, robot=None) -> dict:
    from .. import _core

    _check_robot(doc, scene, source)
    r = scene.robot
    if robot is None:
        robot = _core.Hrm(universal_joints=int(r.links), link_length=float(r.link_length),
                          half_width=float(r.half_width), joint_limit=float(r.joint_limit), units=scene.units)
    samples = doc.get("samples")
    if not isinstance(samples, list) or not samples:
        _fail(f"{source}: samples: expected a non-empty list of samples")
    nq = robot.num_joints
    if len(samples) > MAX_SAMPLES:  # thin evenly, keeping the first and the last
        keep = np.unique(np.round(np.linspace(0, len(samples) - 1, MAX_SAMPLES)).astype(int))
    else:
        keep = np.arange(len(samples))
    t, base, q = [], [], []
    for i in keep:
        smp = samples[int(i)]
        where = f"{source}: samples[{int(i)}]"
        if not isinstance(smp, dict):
            _fail(f"{where}: expected an object")
        ti = smp.get("t")
        if not isinstance(ti, (int, float)) or isinstance(ti, bool) or not math.isfinite(ti):
            _fail(f"{where}.t: expected a finite number, got {ti!r}")
        t.append(float(ti))
        base.append(_number_list(smp.get("base"), 3, f"{where}.base"))
        q.append(_number_list(smp.get("arm_joints"), nq, f"{where}.arm_joints"))
    if any(b < a for a, b in zip(t, t[1:])):
        _fail(f"{source}: samples: t must not decrease")
    base, q = np.array(base), np.array(q)
    if scene.dimension == 3:
        z0 = float(np.asarray(scene.start_backbone)[0, 2])
        bb = np.asarray(robot.world_backbone(base, q), float)
        bb[..., 2] += z0
    else:
        # Planar: the arm's x-z plane is the scene's plane (pitch joints carry the planar angles).
        local = np.asarray(robot.backbone(q), float)  # (N, n+1, 3) in B
        c, s = np.cos(base[:, 2])[:, None], np.sin(base[:, 2])[:, None]
        x = base[:, 0:1] + c * local[..., 0] - s * local[..., 2]
        y = base[:, 1:2] + s * local[..., 0] + c * local[..., 2]
        bb = np.stack([x, y], axis=-1)
    return {"kind": "trajectory", "param": "t", "status": "", "message": "", "path": None,
            "values": t, "backbones": bb.tolist(), "envelopes": []}


def view_data(scene_path: str, motion_path: str | None = None, *, robot=None) -> dict:
    """The data of a page: the scene and, optionally, the motion of a plan or trajectory file.

    Planar points get z = 0. Raises FormatError naming the file and key path on bad input.
    ``robot``: the ``Hrm`` whose forward kinematics turns a trajectory's ``arm_joints`` into
    backbones (default: the scene's robot block on the Table II axes).
    """
    from .. import _core

    scene = _core.read_scene(scene_path)
    data = {"title": os.path.basename(scene_path), "units": scene.units, "three": THREE_VERSION,
            "arm_color": ARM_COLOR, "scene": _scene_block(scene), "motion": None}
    if motion_path is not None:
        data["title"] += " + " + os.path.basename(motion_path)
        try:
            with open(motion_path, encoding="utf-8") as f:
                doc = json.load(f)
        except json.JSONDecodeError as e:
            _fail(f"{motion_path}: invalid JSON at line {e.lineno}, column {e.colno}: {e.msg}")
        fmt = doc.get("format") if isinstance(doc, dict) else None
        if fmt == "hrmplan-plan/1":
            if scene.dimension == 2:
                data["motion"] = _planar_plan_motion(scene, motion_path)
            else:
                data["motion"] = _plan3_motion(scene, doc, motion_path)
        elif fmt == "hrmplan-trajectory/1":
            data["motion"] = _trajectory_motion(scene, doc, motion_path, robot)
        else:
            _fail(f"{motion_path}: format: expected \"hrmplan-plan/1\" or \"hrmplan-trajectory/1\", got {fmt!r}")
    return data


def _asset(name: str) -> bytes:
    return resources.files(__name__).joinpath(name).read_bytes()


def _data_module(name: str) -> str:
    return "data:text/javascript;base64," + base64.b64encode(_asset(name)).decode("ascii")


def view_html(data: dict) -> str:
    """The self-contained page (HTML text) showing ``data`` (from ``view_data``)."""
    template = _asset("page.html").decode("utf-8")
    imports = {"three": _data_module("three.module.min.js"),
               "three/addons/controls/OrbitControls.js": _data_module("OrbitControls.js")}
    # "</" inside a script element would end it: JSON lets it be written as "<\/".
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    licence = _asset("LICENSE.three.txt").decode("utf-8").replace("--", "- -")
    return (template.replace("@@IMPORTMAP@@", json.dumps({"imports": imports}))
            .replace("@@DATA@@", payload)
            .replace("@@TITLE@@", _html_escape(data.get("title", "hrmplan view")))
            .replace("@@THREE_LICENSE@@", licence)
            .replace("@@THREE_VERSION@@", THREE_VERSION))


def _html_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def write_view(output: str, scene_path: str, motion_path: str | None = None, *, robot=None) -> dict:
    """Writes the page of ``scene_path`` (+ ``motion_path``) to ``output`` atomically; every
    input is read and checked before anything is written. Returns the page's data."""
    from ..plot import atomic_output

    data = view_data(scene_path, motion_path, robot=robot)
    html = view_html(data)
    with atomic_output(output) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(html)
    return data
