"""The independent 3-D checker (check3), its readers and distances, and the 3-D pictures."""

import copy
import json
import math
import os
import pathlib
import struct

import numpy as np
import pytest

import hrmplan
from hrmplan import check as chk
from hrmplan import check3 as c3
from hrmplan import cli

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
SCENE3 = DATA / "strut-gate.scene.json"
PLAN3 = DATA / "strut-gate.plan.json"
SCENE2 = DATA / "two-pillars.scene.json"
PLAN2 = DATA / "two-pillars.plan.json"
L = 128.5
SEED = int(os.environ.get("HRMPLAN_TEST_SEED", "0"))


def rng(k=0):
    return np.random.default_rng(SEED * 1000 + k)


# ------------------------------------------------------------------------------ the example pair


def test_strut_gate_passes_with_about_20_6mm():
    r = c3.check_plan3(SCENE3, PLAN3)
    assert r.ok, r.problems
    assert r.min_clearance == pytest.approx(20.6, abs=0.05)
    assert r.extra["clearance_lower_bound"] >= 19.5
    assert r.extra["clearance_lower_bound"] <= r.min_clearance
    assert r.first_contact is None and r.tip_error < 1e-6
    assert r.max_frame_error < 1e-4
    assert r.max_joint_angle <= r.joint_limit
    assert r.extra["base_plane_z"] == pytest.approx(-181.5000857885835)
    # the planar entry point dispatches on the dimension
    r2 = hrmplan.check_plan(SCENE3, PLAN3)
    assert r2.ok and r2.min_clearance == r.min_clearance
    assert json.dumps(r.to_dict())


def test_cli_check_3d_exit_codes(tmp_path, capsys):
    assert cli.main(["check", str(SCENE3), str(PLAN3)]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and "min clearance: 20.59" in out and "certified lower bound" in out
    assert cli.main(["check", str(SCENE3), str(PLAN3), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ok"] is True
    # plan takes 3-D scenes (issue 10): the plan it writes passes the 3-D check
    out_plan = tmp_path / "p.json"
    assert cli.main(["plan", str(SCENE3), "-o", str(out_plan)]) == 0
    assert "REACHED" in capsys.readouterr().out
    assert cli.main(["check", str(SCENE3), str(out_plan)]) == 0
    # bad input to a 3-D plan is still exit 2, writing nothing
    bad = tmp_path / "bad.scene.json"
    bad.write_text(SCENE3.read_text().replace('"tolerance": 5.0', '"tolerance": -1', 1))
    assert cli.main(["plan", str(bad), "-o", str(tmp_path / "q.json")]) == 2
    assert "tolerance" in capsys.readouterr().err
    assert not (tmp_path / "q.json").exists()


# ------------------------------------------------------------------------------ building 3-D cases


def straight_start3(links=8, z0=0.0):
    return np.c_[np.arange(links + 1) * L, np.zeros(links + 1), np.full(links + 1, z0)]


def scene3_dict(start, target, obstacles=(), links=8, half_width=25.0, joint_limit=math.pi / 2):
    return {"format": "hrmplan-scene/1", "units": "mm", "dimension": 3,
            "robot": {"links": links, "link_length": L, "half_width": half_width, "joint_limit": joint_limit},
            "start": {"backbone": np.asarray(start).tolist()}, "target": list(map(float, target)),
            "tolerance": 5.0, "obstacles": list(obstacles)}


def plan3_dict(path, links=8, half_width=25.0, frames=True):
    path = np.asarray(path, float)
    p = {"format": "hrmplan-plan/1", "units": "mm", "status": "reached", "message": "",
         "robot": {"links": links, "link_length": L, "half_width": half_width, "joint_limit": math.pi / 2},
         "path": path.tolist(), "frames": []}
    if frames:
        cum = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        total = cum[-1] - cum[links]
        s = np.linspace(0, total, 9)
        bb, sig = chk.ftl_backbones(path, links, L, s, return_arc=True)
        i = np.clip(np.searchsorted(cum, sig[:, 0] - 1e-9 * L, side="right") - 1, 0, len(path) - 2)
        d = path[i + 1] - path[i]
        h = np.arctan2(d[:, 1], d[:, 0])
        q = c3.arm_joints_from_backbone(bb, h)
        p["frames"] = [{"s": float(s[k]), "backbone": bb[k].tolist(), "base": [bb[k, 0, 0], bb[k, 0, 1], float(h[k])],
                        "arm_joints": q[k].tolist()} for k in range(len(s))]
    return p


def corner_up_case(obstacle):
    """A 90 degree turn straight up (+z) at the start tip O = (8 L, 0, 0): the base stays on the
    floor. The obstacle sits inside the corner, 70 mm from O on the bisector (in the x-z plane):
    every node configuration clears it, but the link cutting the corner mid-slide reaches
    L/2 tan(45 deg) = 64.25 mm in from O and hits it."""
    start = straight_start3()
    o = start[-1]
    nodes = o + np.c_[np.zeros(4), np.zeros(4), L * np.arange(1, 5)]
    path = np.vstack([start, nodes])
    return scene3_dict(start, path[-1], [obstacle(o + 70.0 * np.array([-1.0, 0.0, 1.0]) / math.sqrt(2))]), \
        plan3_dict(path)


def box_mesh_obj(center, half):
    """A closed axis-aligned box as OBJ text (12 triangles, outward faces)."""
    c = np.asarray(center, float)
    v = [c + half * np.array([sx, sy, sz]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    faces = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    return "".join(f"v {float(p[0])!r} {float(p[1])!r} {float(p[2])!r}\n" for p in v) + "".join(f"f {a} {b} {cc} {d}\n" for a, b, cc, d in faces)


@pytest.mark.parametrize("kind", ["sphere", "cylinder", "box", "closed mesh"])
def test_corner_cut_between_samples_is_caught(kind, tmp_path):
    def obstacle(c):
        if kind == "sphere":
            return {"type": "sphere", "center": c.tolist(), "radius": 10.0}
        if kind == "cylinder":   # axis along y, normal to the corner's plane
            return {"type": "cylinder", "center": c.tolist(), "axis": [0, 1, 0], "radius": 10.0, "length": 400.0}
        if kind == "box":        # turned 45 degrees about x (any rotation)
            a = math.pi / 4
            R = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
            return {"type": "box", "center": c.tolist(), "size": [14.0, 14.0, 14.0], "rotation": R}
        (tmp_path / "cube.obj").write_text(box_mesh_obj(c, 7.0))
        return {"type": "mesh", "file": "cube.obj"}

    sc, pl = corner_up_case(obstacle)
    sp, pp = tmp_path / "s.json", tmp_path / "p.json"
    sp.write_text(json.dumps(sc))
    pp.write_text(json.dumps(pl))
    scene = c3.read_scene3(sp)
    # Every node configuration is clear ...
    path = np.asarray(pl["path"])
    node_s = np.arange(5) * L
    bb = chk.ftl_backbones(path, 8, L, node_s)
    assert (c3._Clearances3(scene)(bb[:, :-1], bb[:, 1:]) > 0).all()
    # ... the samples (only the nodes at 1 per link) miss the contact; the certification finds it.
    r = c3.check_plan3(sp, pp, samples_per_link=1)
    assert not r.ok
    assert r.first_contact is not None and r.first_contact["kind"] == "obstacle" and r.first_contact["index"] == 0
    assert 0 < r.first_contact["s"] < L and r.first_contact["clearance"] <= 0
    assert any("contact" in p for p in r.problems)
    assert r.extra["refined_samples"] > 0
    assert cli.main(["check", str(sp), str(pp), "--samples-per-link", "1"]) == 1
    # Without the obstacle the same plan passes.
    sc["obstacles"] = []
    sp.write_text(json.dumps(sc))
    assert c3.check_plan3(sp, pp, samples_per_link=1).ok


def test_joint_limit_along_the_motion_and_deflection(tmp_path):
    sc, pl = corner_up_case(lambda c: {"type": "sphere", "center": [0, 1000, 0], "radius": 1.0})
    sc["robot"]["joint_limit"] = 1.2
    r = c3.check_plan3(sc, pl)
    assert not r.ok and any("beyond joint_limit 1.2" in p for p in r.problems)
    assert r.max_joint_angle > 1.2 and r.max_joint_angle_at["kind"] == "joint"
    # a deflection above 90 degrees jumps
    path = np.asarray(pl["path"])
    o = path[8]
    bad = np.vstack([path[:9], o + L * np.array([[-0.5, 0, math.sqrt(3) / 2]])])
    r = c3.check_plan3(scene3_dict(path[:9], bad[-1]), plan3_dict(bad, frames=False))
    assert any("exceeds 90 deg" in p for p in r.problems)


def test_base_leaving_its_plane_is_rejected_naming_the_segment(tmp_path):
    start = straight_start3()
    o = start[-1]
    up = np.array([math.cos(math.radians(30)), 0, math.sin(math.radians(30))])
    # 9 nodes on a 30 degree ramp: the base point passes O = path[8] and travels the ramp.
    path = np.vstack([start, o + L * np.arange(1, 10)[:, None] * up])
    sc, pl = scene3_dict(start, path[-1]), plan3_dict(path)
    r = c3.check_plan3(sc, pl)
    msgs = [p for p in r.problems if "leaves the base plane" in p]
    assert not r.ok and len(msgs) == 1 and "path segment 8 (path[8] -> path[9])" in msgs[0]
    sp, pp = tmp_path / "s.json", tmp_path / "p.json"
    sp.write_text(json.dumps(sc))
    pp.write_text(json.dumps(pl))
    assert cli.main(["check", str(sp), str(pp)]) == 1
    # 8 ramp nodes: the base ends exactly on O and has not travelled the ramp
    path8 = path[:-1]
    r8 = c3.check_plan3(scene3_dict(start, path8[-1]), plan3_dict(path8))
    assert not any("base plane" in p for p in r8.problems), r8.problems
    # a lift of 1e-6 L is tolerated, 2e-6 L is not
    for lift, ok in ((0.9e-6, True), (2e-6, False)):
        p2 = path8.copy()
        p2[5:, 2] += lift * L      # the base travels path[4] -> path[8]
        rr = c3.check_plan3(scene3_dict(start, p2[-1]), plan3_dict(p2, frames=False), samples_per_link=2)
        assert (not any("base plane" in p for p in rr.problems)) == ok, rr.problems


# ------------------------------------------------------------------------------ malformed files


def _write_pair(tmp_path, scene, plan):
    sp, pp = tmp_path / "s.json", tmp_path / "p.json"
    sp.write_text(json.dumps(scene))
    pp.write_text(json.dumps(plan))
    if not (tmp_path / "meshes").exists():
        (tmp_path / "meshes").symlink_to(DATA / "meshes")
    return sp, pp


def _edit(obj, keys, value):
    o = obj
    for k in keys[:-1]:
        o = o[k]
    if value is _DELETE:
        del o[keys[-1]]
    else:
        o[keys[-1]] = value


_DELETE = object()


@pytest.mark.parametrize("which,keys,value,expect", [
    ("scene", ["obstacles", 2, "radius"], -3.0, r"obstacles\[2\]\.radius: must be > 0, got -3"),
    ("scene", ["obstacles", 3, "axis"], [0, 0, 0], r"obstacles\[3\]\.axis: must be a non-zero vector"),
    ("scene", ["obstacles", 0, "file"], "meshes/nope.stl", r"obstacles\[0\]\.file: no such file"),
    ("scene", ["obstacles", 1, "type"], "circle", r"obstacles\[1\]\.type: \"circle\" is planar"),
    ("scene", ["start", "backbone", 3], [1.0, 2.0], r"start\.backbone\[3\]: expected 3 numbers, got 2"),
    ("scene", ["target"], "x", r"target: expected an array"),
    ("scene", ["robot", "joint_limit"], 2.0, r"robot\.joint_limit: must be in \(0, pi/2\]"),
    ("scene", ["walls"], [{"type": "polyline", "points": [[0, 0], [1, 1]]}], r"walls: a dimension 3 scene takes no walls"),
    ("scene", ["start"], {"base": [0, 0, 0], "height": 0.0, "arm_joints": [0.0] * 15},
     r"start\.arm_joints: expected 2 x links = 16 angles, got 15"),
    ("plan", ["path", 12], [1.0, 2.0, None], r"path\[12\]\[2\]: expected a number, got null"),
    ("plan", ["path", 12], [0.0, 0.0, 0.0], r"path\[12\]: .* expected link_length"),
    ("plan", ["frames", 1, "arm_joints"], [0.0] * 3, r"frames\[1\]\.arm_joints: expected 2 x links = 16 angles, got 3"),
    ("plan", ["frames", 2, "backbone", 4], [0.0, 0.0, 0.0], r"frames\[2\]\.backbone\[4\]: must be link_length"),
    ("plan", ["frames", 0, "s"], -50.0, r"frames\[0\]\.s: must be in \[0, "),
    ("plan", ["status"], "done", r"status: expected \"reached\" or \"failed\""),
    ("plan", ["robot"], _DELETE, r"robot: missing required key"),
    ("plan", ["robot", "half_width"], 20.0, r"robot\.half_width: 20 does not match the scene's 25"),
    ("plan", ["units"], "m", r"units: \"m\" does not match the scene's \"mm\""),
])
def test_malformed_3d_files_exit_2_with_the_key_path(tmp_path, capsys, which, keys, value, expect):
    scene = json.loads(SCENE3.read_text())
    plan = json.loads(PLAN3.read_text())
    _edit(scene if which == "scene" else plan, keys, value)
    sp, pp = _write_pair(tmp_path, scene, plan)
    for cmd in (["check", str(sp), str(pp)], ["plot", str(sp), str(pp), "-o", str(tmp_path / "f.png")]):
        assert cli.main(cmd) == 2
        err = capsys.readouterr().err
        assert str(sp if which == "scene" else pp) in err
        assert __import__("re").search(expect, err), err
    assert not (tmp_path / "f.png").exists()


def test_start_backbone_off_the_base_plane_and_broken_meshes(tmp_path, capsys):
    scene = json.loads(SCENE3.read_text())
    scene["start"]["backbone"][1][2] += 1e-3
    sp, pp = _write_pair(tmp_path, scene, json.loads(PLAN3.read_text()))
    assert cli.main(["check", str(sp), str(pp)]) == 2
    assert "start.backbone[1]: the first segment must lie in the base plane" in capsys.readouterr().err
    bad = tmp_path / "bad.stl"
    bad.write_text("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\nendloop\nendfacet\n")
    scene = json.loads(SCENE3.read_text())
    scene["obstacles"][0]["file"] = "bad.stl"
    sp, pp = _write_pair(tmp_path, scene, json.loads(PLAN3.read_text()))
    assert cli.main(["check", str(sp), str(pp)]) == 2
    err = capsys.readouterr().err
    assert "obstacles[0].file" in err and "line 5" in err
    (tmp_path / "trunc.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 3) + b"\0" * 50)
    with pytest.raises(hrmplan.FormatError, match="binary STL with 3 triangles must be 234 bytes, got 134"):
        c3.read_mesh(tmp_path / "trunc.stl")
    (tmp_path / "o.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(hrmplan.FormatError, match=r"line 3: vertex index 7 out of range \(1..2\)"):
        c3.read_mesh(tmp_path / "o.obj")


# ------------------------------------------------------------------------------ meshes


def test_stl_ascii_binary_and_obj_read_alike(tmp_path):
    m = c3.read_mesh(DATA / "meshes" / "strut-gate_0_inner_casing.stl")
    assert not m.closed and len(m.triangles) > 10
    corners = m.corners.astype(np.float32)
    rec = b"".join(struct.pack("<3f", 0, 0, 0) + c.tobytes() + b"\0\0" for c in corners)
    # a binary file whose header starts with "solid" (its size settles it)
    (tmp_path / "b.stl").write_bytes(b"solid binary".ljust(80, b" ") + struct.pack("<I", len(corners)) + rec)
    mb = c3.read_mesh(tmp_path / "b.stl")
    np.testing.assert_allclose(mb.corners, corners.astype(float), atol=0)
    (tmp_path / "c.obj").write_text(box_mesh_obj([1, 2, 3], 0.5))
    cube = c3.read_mesh(tmp_path / "c.obj")
    assert cube.closed and len(cube.triangles) == 12 and len(cube.vertices) == 8
    open_cube = c3.Mesh(cube.vertices, cube.triangles[:-1], False)
    a, b = np.array([[1.0, 2.0, 3.0]]), np.array([[1.1, 2.0, 3.0]])   # a segment inside the cube
    assert c3.segment_mesh_distance(a, b, cube)[0] == pytest.approx(-0.4)
    assert c3.segment_mesh_distance(a, b, open_cube)[0] == pytest.approx(0.4)


# ------------------------------------------------------------------------------ distances vs brute force


def _rand_segments(g, n, scale=2.0):
    return g.uniform(-scale, scale, (n, 3)), g.uniform(-scale, scale, (n, 3))


def _dense(a, b, k=2001):
    t = np.linspace(0, 1, k)
    return a[:, None] + t[None, :, None] * (b - a)[:, None]


def test_segment_segment_and_triangle_against_dense_sampling():
    g = rng(1)
    n = 200
    a0, a1 = _rand_segments(g, n)
    b0, b1 = _rand_segments(g, n)
    b1[:20] = b0[:20] + 0.3 * (a1[:20] - a0[:20])  # parallel pairs
    exact = c3.segment_segment_distance(a0, a1, b0, b1)
    pa, pb = _dense(a0, a1, 401), _dense(b0, b1, 401)
    brute = np.array([np.linalg.norm(pa[i][:, None] - pb[i][None], axis=2).min() for i in range(n)])
    step = np.maximum(np.linalg.norm(a1 - a0, axis=1), np.linalg.norm(b1 - b0, axis=1)) / 400
    assert np.all(exact <= brute + 1e-12)
    assert np.all(brute - exact <= step)
    # triangles: a dense barycentric grid
    t0, t1, t2 = (g.uniform(-2, 2, (n, 3)) for _ in range(3))
    a, b = _rand_segments(g, n)
    a[:30], b[:30] = t0[:30] + 0.2 * (t1[:30] - t0[:30]) + 0.2 * (t2[:30] - t0[:30]) - 0.5, \
        t0[:30] + 0.2 * (t1[:30] - t0[:30]) + 0.2 * (t2[:30] - t0[:30]) + 0.5   # crossing ones
    exact = c3.segment_triangle_distance(a, b, t0, t1, t2)
    u, v = np.meshgrid(np.linspace(0, 1, 121), np.linspace(0, 1, 121))
    keep = u + v <= 1
    u, v = u[keep], v[keep]
    seg = _dense(a, b, 301)
    brute = np.empty(n)
    for i in range(n):
        tri = t0[i] + u[:, None] * (t1[i] - t0[i]) + v[:, None] * (t2[i] - t0[i])
        brute[i] = np.linalg.norm(seg[i][:, None] - tri[None], axis=2).min()
    res = (np.linalg.norm(b - a, axis=1) / 300 + 2 * np.max([np.linalg.norm(t1 - t0, axis=1),
                                                             np.linalg.norm(t2 - t0, axis=1)], axis=0) / 120)
    assert np.all(exact <= brute + 1e-12)
    assert np.all(brute - exact <= res)
    assert np.count_nonzero(exact == 0) >= 30


def _cylinder_surface(c, u, r, hl, k=90):
    e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    ph = np.linspace(0, 2 * math.pi, k, endpoint=False)
    h = np.linspace(-hl, hl, k)
    rr = np.linspace(0, r, k // 3)
    ring = np.cos(ph)[:, None] * e1 + np.sin(ph)[:, None] * e2
    side = c + h[:, None, None] * u + r * ring[None]
    caps = c + np.array([-hl, hl])[:, None, None, None] * u + rr[None, :, None, None] * ring[None, None]
    return np.concatenate([side.reshape(-1, 3), caps.reshape(-1, 3)])


def _box_surface(c, R, half, k=40):
    t = np.linspace(-1, 1, k)
    A, B = np.meshgrid(t, t)
    faces = []
    for ax in range(3):
        for sgn in (-1, 1):
            p = np.zeros((k * k, 3))
            o = [i for i in range(3) if i != ax]
            p[:, ax] = sgn
            p[:, o[0]], p[:, o[1]] = A.ravel(), B.ravel()
            faces.append(p * half)
    return c + np.concatenate(faces) @ R.T


def _inside_sign(sd_exact):
    return np.where(sd_exact < 0, -1.0, 1.0)


def _random_rotation(g):
    q, r = np.linalg.qr(g.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@pytest.mark.parametrize("shape", ["cylinder", "box", "sphere"])
def test_convex_obstacles_against_dense_sampling(shape):
    g = rng(2)
    for trial in range(6):
        c = g.uniform(-1, 1, 3)
        if shape == "cylinder":
            u = g.normal(size=3)
            u /= np.linalg.norm(u)
            r, hl = g.uniform(0.2, 1.0), g.uniform(0.2, 1.5)
            surf = _cylinder_surface(c, u, r, hl)
            point_sd = lambda p: c3.point_cylinder_signed(p, c, u, r, hl)  # noqa: E731
            seg_sd = lambda a, b, tol: c3.segment_cylinder_distance(a, b, c, u, r, hl, tol)  # noqa: E731
            res = 2 * math.pi * r / 90 + 2 * hl / 89
        elif shape == "box":
            R = _random_rotation(g)
            half = g.uniform(0.2, 1.0, 3)
            surf = _box_surface(c, R, half)
            point_sd = lambda p: c3.point_box_signed(p, c, R, half)  # noqa: E731
            seg_sd = lambda a, b, tol: c3.segment_box_distance(a, b, c, R, half, tol)  # noqa: E731
            res = 2 * half.max() / 39 * math.sqrt(2)
        else:
            r = g.uniform(0.2, 1.0)
            th, ph = np.meshgrid(np.linspace(0, math.pi, 120), np.linspace(0, 2 * math.pi, 240))
            surf = c + r * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
            point_sd = lambda p: np.linalg.norm(p - c, axis=-1) - r  # noqa: E731
            seg_sd = lambda a, b, tol: c3.segment_sphere_clearance(a, b, c, r)  # noqa: E731
            res = 2 * math.pi * r / 120
        # points: the signed distance against the sampled surface (sign from the exact value)
        p = g.uniform(-2.5, 2.5, (300, 3))
        sd = point_sd(p)
        brute = np.linalg.norm(p[:, None] - surf[None], axis=2).min(axis=1) * _inside_sign(sd)
        assert np.all(np.abs(np.abs(sd) - np.abs(brute)) <= res + 1e-12)
        assert np.all(np.abs(sd) <= np.abs(brute) + 1e-12)       # the surface samples are on the surface
        # segments: a lower bound within the tolerance of the dense minimum of the point function
        a, b = _rand_segments(g, 120, 2.5)
        tol = 1e-7
        lo = seg_sd(a, b, tol)
        dense = point_sd(_dense(a, b, 4001)).min(axis=1)
        step = np.linalg.norm(b - a, axis=1) / 4000
        assert np.all(lo <= dense + 1e-12), "never optimistic"
        assert np.all(dense - lo <= tol + step + 1e-12)


def test_mesh_distance_is_the_least_triangle_distance_with_the_broad_phase():
    m = c3.read_mesh(DATA / "meshes" / "strut-gate_1_outer_casing.stl")
    g = rng(3)
    lo, hi = m.vertices.min(axis=0), m.vertices.max(axis=0)
    a = g.uniform(lo, hi, (300, 3))
    b = a + g.normal(size=(300, 3)) * 100
    d = c3.segment_mesh_distance(a, b, m)
    c = m.corners
    full = c3.segment_triangle_distance(a[:, None], b[:, None], c[None, :, 0], c[None, :, 1], c[None, :, 2]).min(axis=1)
    np.testing.assert_array_equal(d, full)


def test_closed_mesh_winding_against_the_box():
    g = rng(4)
    tmp = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / f"check3-cube-{os.getpid()}.obj"
    tmp.write_text(box_mesh_obj([0.5, -0.2, 0.1], 0.7))
    try:
        cube = c3.read_mesh(tmp)
    finally:
        tmp.unlink()
    a, b = _rand_segments(g, 400, 1.5)
    b = a + 0.05 * (b - a)
    d = c3.segment_mesh_distance(a, b, cube)
    box = c3.segment_box_distance(a, b, np.array([0.5, -0.2, 0.1]), np.eye(3), np.full(3, 0.7), 1e-9)
    outside = box > 1e-9
    inside = np.maximum(c3.point_box_signed(a, np.array([0.5, -0.2, 0.1]), np.eye(3), np.full(3, 0.7)),
                        c3.point_box_signed(b, np.array([0.5, -0.2, 0.1]), np.eye(3), np.full(3, 0.7))) < -1e-9
    np.testing.assert_allclose(d[outside], box[outside], atol=2e-9)
    assert np.all(d[inside] < 0) and inside.sum() > 10 and outside.sum() > 10


# ------------------------------------------------------------------------------ kinematics


def test_arm_kinematics_against_the_model():
    g = rng(5)
    arm = hrmplan.Hrm.paper()
    Q = g.uniform(-1.4, 1.4, (200, 16))
    base = np.c_[g.uniform(-500, 500, (200, 3)), g.uniform(-math.pi, math.pi, 200)]
    mine = c3.arm_backbone(Q, L, base)
    P = arm.backbone(Q)                                      # base frame B
    c, s = np.cos(base[:, 3]), np.sin(base[:, 3])
    Rz = np.stack([np.stack([c, -s, 0 * c], -1), np.stack([s, c, 0 * c], -1), np.stack([0 * c, 0 * c, 1 + 0 * c], -1)], 1)
    world = np.einsum("nij,nkj->nki", Rz, P) + base[:, None, :3]
    np.testing.assert_allclose(mine, world, atol=1e-9 * L)
    back = c3.arm_joints_from_backbone(mine, base[:, 3])
    np.testing.assert_allclose(back, Q, atol=1e-9)
    np.testing.assert_allclose(back, arm.joints_from_backbone(P), atol=1e-9)


# ------------------------------------------------------------------------------ planar embedded in 3-D


def _prism_obj(poly, z0, h):
    n = len(poly)
    v = [(x, y, z0 - h) for x, y in poly] + [(x, y, z0 + h) for x, y in poly]
    f = [(1 + k, 1 + (k + 1) % n, 1 + n + (k + 1) % n, 1 + n + k) for k in range(n)]
    f += [tuple(range(n, 0, -1)), tuple(range(n + 1, 2 * n + 1))]
    return "".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in v) + "".join("f " + " ".join(map(str, x)) + "\n" for x in f)


def _strip_stl(points, z0, h):
    tris = []
    for p, q in zip(points[:-1], points[1:]):
        a, b, c, d = (p[0], p[1], z0 - h), (q[0], q[1], z0 - h), (q[0], q[1], z0 + h), (p[0], p[1], z0 + h)
        tris += [(a, b, c), (a, c, d)]
    body = b"".join(struct.pack("<3f", 0, 0, 0) + struct.pack("<9f", *sum(map(list, t), [])) + b"\0\0" for t in tris)
    return b"\0" * 80 + struct.pack("<I", len(tris)) + body


def test_planar_plan_embedded_at_constant_z_gives_the_planar_clearance(tmp_path):
    z0 = 40.0
    scene2 = json.loads(SCENE2.read_text())
    scene2["walls"] = [w for w in scene2["walls"] if w["type"] != "arc"]   # arcs have no exact mesh
    plan2 = json.loads(PLAN2.read_text())
    planar = hrmplan.check_plan(scene2, plan2)
    assert planar.ok
    obstacles = []
    for i, o in enumerate(scene2["obstacles"]):
        if o["type"] == "circle":
            obstacles.append({"type": "cylinder", "center": o["center"] + [z0], "axis": [0, 0, 1], "radius": o["radius"],
                              "length": 3000.0})
        else:
            (tmp_path / f"prism{i}.obj").write_text(_prism_obj(o["points"], z0, 1500.0))
            obstacles.append({"type": "mesh", "file": f"prism{i}.obj"})
    for i, w in enumerate(scene2["walls"]):
        (tmp_path / f"wall{i}.stl").write_bytes(_strip_stl(w["points"], z0, 1024.0))
        obstacles.append({"type": "mesh", "file": f"wall{i}.stl"})
    emb = lambda pts: np.c_[np.asarray(pts, float), np.full(len(pts), z0)]  # noqa: E731
    sc3 = scene3_dict(emb(scene2["start"]["backbone"]), emb([scene2["target"]])[0], obstacles)
    path3 = emb(plan2["path"])
    pl3 = plan3_dict(path3, frames=False)
    # frames from the planar ones, arm joints by the C++ model's inverse (an independent oracle)
    arm = hrmplan.Hrm.paper()
    for f in plan2["frames"]:
        x, y, h = f["base"]
        bb = emb(f["backbone"])
        c, s = math.cos(h), math.sin(h)
        local = (bb - [x, y, z0]) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        pl3["frames"].append({"s": f["s"], "backbone": bb.tolist(), "base": [x, y, h],
                              "arm_joints": arm.joints_from_backbone(local).tolist()})
    sp, pp = tmp_path / "s.json", tmp_path / "p.json"
    sp.write_text(json.dumps(sc3))
    pp.write_text(json.dumps(pl3))
    r = c3.check_plan3(sp, pp)
    assert r.ok, r.problems
    assert r.min_clearance == pytest.approx(planar.min_clearance, abs=1e-6)
    assert r.min_clearance_at["index"] == planar.min_clearance_at["index"]
    # both certified; the 3-D check bisects on until within 0.005 L of the sampled minimum
    assert planar.extra["clearance_lower_bound"] - 1e-6 <= r.extra["clearance_lower_bound"] <= r.min_clearance
    assert r.extra["clearance_lower_bound"] >= r.min_clearance - c3.CERTIFY_RESOLUTION * L - 1e-9
    assert r.max_joint_angle == pytest.approx(planar.max_joint_angle, abs=1e-9)
    assert r.min_self_clearance == pytest.approx(planar.min_self_clearance, abs=1e-9)
    assert r.max_frame_error < 1e-4


# ------------------------------------------------------------------------------ frames


def test_frames_must_follow_the_motion_and_reproduce_their_backbone():
    scene = json.loads(SCENE3.read_text())
    scene_path = str(SCENE3)
    plan = json.loads(PLAN3.read_text())
    bad = copy.deepcopy(plan)
    bad["frames"][5]["arm_joints"][6] += 0.01
    r = c3.check_plan3(scene_path, bad, samples_per_link=2)
    assert not r.ok and any(p.startswith("frames[5].arm_joints give a backbone") for p in r.problems)
    bad = copy.deepcopy(plan)
    bad["frames"][4]["base"][2] += 0.01
    r = c3.check_plan3(scene_path, bad, samples_per_link=2)
    assert any(p.startswith("frames[4].base heading") for p in r.problems)
    bad = copy.deepcopy(plan)
    bad["frames"][7]["s"] += 2.0
    r = c3.check_plan3(scene_path, bad, samples_per_link=2)
    assert any(p.startswith("frames[7] (s = ") for p in r.problems)
    assert scene["dimension"] == 3


def test_cable_lengths_against_the_model():
    """check3's own cable model (holes turned by each pair's rotation) against the C++ one (eq. (4)
    expanded), for the paper's arm in mm and in m and a shorter arm of other links: the cables
    scale with the link (a reviewer found them fixed at the paper's 20 mm in a plan in metres)."""
    g = rng(11)
    for links, link_length, units in ((8, L, "mm"), (8, L * 1e-3, "m"), (5, 100.0, "mm")):
        robot = hrmplan._core.PlanarRobot()
        robot.links, robot.link_length = links, link_length
        arm = hrmplan._core.plan_arm(robot, units)
        Q = g.uniform(-1.3, 1.3, (300, 2 * links))
        mine = c3.cable_lengths(Q, link_length)
        assert mine.shape == (300, 24)
        np.testing.assert_allclose(mine, hrmplan._core.cable_lengths(arm.cables, Q), rtol=0, atol=1e-12 * link_length)
        rest = c3.cable_lengths(np.zeros((1, 2 * links)), link_length)[0]
        h = 20.0 * link_length / 128.5
        np.testing.assert_allclose(rest, 2 * h * (np.minimum(np.arange(24) // 3, links - 1) + 1), rtol=1e-13)


def test_frames_cable_lengths_must_be_the_model_s():
    plan = json.loads(PLAN3.read_text())
    robot = hrmplan._core.PlanarRobot()
    robot.links, robot.link_length = plan["robot"]["links"], plan["robot"]["link_length"]
    cables = hrmplan._core.plan_arm(robot, "mm").cables
    for f in plan["frames"]:
        f["cable_lengths"] = hrmplan._core.cable_lengths(cables, np.array(f["arm_joints"])).tolist()
    assert c3.check_plan3(str(SCENE3), plan, samples_per_link=2).ok
    bad = copy.deepcopy(plan)
    bad["frames"][3]["cable_lengths"][17] += 5.0
    r = c3.check_plan3(str(SCENE3), bad, samples_per_link=2)
    assert not r.ok and any(p.startswith("frames[3].cable_lengths[17] is ") for p in r.problems), r.problems
    bad = copy.deepcopy(plan)
    bad["frames"][2]["cable_lengths"] = bad["frames"][2]["cable_lengths"][:20]
    r = c3.check_plan3(str(SCENE3), bad, samples_per_link=2)
    assert any(p.startswith("frames[2].cable_lengths has 20 lengths") for p in r.problems), r.problems


# ------------------------------------------------------------------------------ pictures


def test_cli_plot_and_animate_3d(tmp_path, capsys):
    png = tmp_path / "f.png"
    assert cli.main(["plot", str(SCENE3), str(PLAN3), "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert cli.main(["plot", str(SCENE3), "-o", str(tmp_path / "scene.png")]) == 0
    gif = tmp_path / "a.gif"
    assert cli.main(["animate", str(SCENE3), str(PLAN3), "-o", str(gif), "--step", "200", "--no-progress"]) == 0
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames == math.ceil(1413.5 / 200) + 1


def test_start_from_base_height_and_arm_joints():
    g = rng(6)
    q = g.uniform(-0.5, 0.5, 16)
    q[1] = 0.0                   # pair 0's pitch (about -y) 0: the first segment stays in the base plane
    base = [100.0, -50.0, 0.7]
    sc = scene3_dict(straight_start3(), [0, 0, 0])
    sc["start"] = {"base": base, "height": 12.5, "arm_joints": q.tolist()}
    scene = c3.read_scene3(sc)
    expected = c3.arm_backbone(q[None], L, [[base[0], base[1], 12.5, base[2]]])[0]
    np.testing.assert_allclose(scene.start, expected, atol=0)
    assert scene.z0 == 12.5 and abs(scene.start[1, 2] - 12.5) < 1e-9
    # the model's own forward kinematics agrees (an independent oracle)
    P = hrmplan.Hrm.paper().backbone(q)
    c, s = math.cos(base[2]), math.sin(base[2])
    world = P @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) + [base[0], base[1], 12.5]
    np.testing.assert_allclose(scene.start, world, atol=1e-9 * L)
    q[1] = 0.2
    sc["start"]["arm_joints"] = q.tolist()
    with pytest.raises(hrmplan.FormatError, match=r"start\.arm_joints: the backbone these joints give has its first "
                                                  r"segment off the base plane"):
        c3.read_scene3(sc)
