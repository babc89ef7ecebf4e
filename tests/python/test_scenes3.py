"""The bundled 3-D scenes (hrmplan.scenes: cavity3d, pipe3d, cavity_extruded, impossible3d), their
meshes (hrmplan.meshes) and the seeded random 3-D scenes (hrmplan.random_scenes).

The facts the builders' docstrings state are measured here with the independent checker's
readers and distances (check3), so that a change of the geometry that breaks them fails: the
expanded method's closure of the cavity's gates (every point of each gate's cross-section
within 89.25 mm of an obstacle), the ways the DSE method has (witness plans, made without the
planner: nodes one link apart along a curve, that check3 passes), the sealed chamber of the
impossible scene.
"""

import filecmp
import json
import math
import os

import numpy as np
import pytest

import hrmplan
from hrmplan import check3 as c3
from hrmplan import meshes as M
from hrmplan import random_scenes as R
from hrmplan import scenes as S

L = 128.5
HW = 25.0
E = 89.25  # the expanded size of the paper's robot
NAMES3 = ["cavity3d", "pipe3d", "cavity_extruded", "impossible3d"]
# The planar planner, ended by iteration limits only (no outcome may depend on the clock).
DETERMINISTIC = dict(time_limit=600.0, reference_time_limit=600.0, max_iterations=20000)


def scene3(name):
    return c3.read_scene3(hrmplan.bundled_scene_path(name))


def point_distances(sc, pts):
    """(n, obstacles) distances from points to the obstacles of a check3 scene (0 inside solids)."""
    cl = c3._Clearances3(sc)
    pts = np.asarray(pts, float)
    return np.maximum(cl(pts, pts) + sc.half_width, 0.0)


def mesh_boundary_edges(*meshes):
    """Edges used by one triangle only, of the meshes joined (identical vertices merged)."""
    v, t = M.join(*[(m.vertices, m.triangles) for m in meshes])
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    u, c = np.unique(e, axis=0, return_counts=True)
    return v, u[c == 1]


def chain_along(start, curve, target):
    """The start backbone, then nodes one link length apart (chord) along the polyline `curve`
    (which begins at the start tip), the last one the target (a shorter last segment)."""
    nodes = [np.asarray(p, float) for p in start]
    curve = np.asarray(curve, float)
    seg, cur = 0, nodes[-1]
    while np.linalg.norm(target - cur) > L:
        for i in range(seg, len(curve) - 1):
            a, d = curve[i], curve[i + 1] - curve[i]
            f = a - cur
            A, B, C = d @ d, 2 * f @ d, f @ f - L * L
            disc = B * B - 4 * A * C
            u = (-B + math.sqrt(disc)) / (2 * A) if disc >= 0 else -1.0
            if 0.0 <= u <= 1.0:
                seg, cur = i, a + u * d
                break
        else:
            raise AssertionError("the curve ends before the target")
        nodes.append(cur)
    nodes.append(np.asarray(target, float))
    return np.array(nodes)


def check_witness(scene_name, path, tmp_path):
    plan = {"format": "hrmplan-plan/1", "units": "mm", "status": "reached", "message": "witness",
            "robot": {"links": 8, "link_length": L, "half_width": HW, "joint_limit": math.pi / 2},
            "path": np.asarray(path).tolist()}
    p = tmp_path / f"{scene_name}.witness.plan.json"
    p.write_text(json.dumps(plan))
    return c3.check_plan3(hrmplan.bundled_scene_path(scene_name), p, samples_per_link=16)


# ------------------------------------------------------------------------------ files and readers


def test_bundled_scene_lists():
    assert hrmplan.bundled_scenes(dimension=3) == NAMES3
    assert hrmplan.bundled_scenes() == hrmplan.bundled_scenes(dimension=2) + NAMES3
    with pytest.raises(ValueError, match="dimension must be 2, 3 or None"):
        hrmplan.bundled_scenes(dimension=4)


def test_bundled_3d_files_match_their_builders(tmp_path):
    # The committed JSON and STL files are exactly what the builders make (python -m hrmplan.scenes).
    for name, build in S.SCENE3_BUILDERS.items():
        d = build()
        assert json.loads(S.scene_json(d)) == S.bundled_scene_dict(name), name
        written = S.write_scene_dict(d, str(tmp_path / f"{name}.scene.json"))
        assert len(written) == len(d["_meshes"]) + 1
        for rel in d["_meshes"]:
            assert filecmp.cmp(tmp_path / rel, os.path.join(S.scenes_directory(), rel), shallow=False), rel


def test_3d_scenes_load_with_both_readers_and_meshes_are_open():
    for name in NAMES3:
        path = hrmplan.bundled_scene_path(name)
        scene = hrmplan.bundled_scene(name)
        assert isinstance(scene, hrmplan.Scene3), name
        sc = c3.read_scene3(path)
        assert len(scene.obstacles) == len(sc.obstacles) == len(S.bundled_scene_dict(name)["obstacles"])
        for o, od in zip(sc.obstacles, S.bundled_scene_dict(name)["obstacles"]):
            if o[0] != "mesh":
                continue
            # the C++ reader sees the same triangles (after its own vertex merge)
            v, t = hrmplan.read_mesh(os.path.join(os.path.dirname(path), od["file"]))
            assert len(t) == len(o[1].triangles) and len(v) == len(o[1].vertices), od["file"]
            assert not o[1].closed, f"{name}: {od['file']} should be an open wall"
            assert M.closed_edges(t) is False


def test_start_backbones_are_valid_and_clear_and_targets_free():
    for name in NAMES3:
        sc = scene3(name)
        bb = sc.start
        assert np.allclose(np.linalg.norm(np.diff(bb, axis=0), axis=1), L, rtol=1e-9)
        assert abs(bb[1, 2] - bb[0, 2]) <= 1e-6 * L  # first segment in the base plane
        assert np.ptp(bb[:, 2]) == 0.0            # straight and level
        assert sc.z0 == 0.0
        cl = c3._Clearances3(sc)(bb[:-1], bb[1:])
        assert cl.min() > 30.0, (name, cl.min())
        if name != "impossible3d":
            # the tip's capsule can be at the target (its ball of radius half_width is free)
            assert (point_distances(sc, [sc.target]) > HW + 20.0).all(), name


def test_meshes_builders():
    # a shell, a plate and a tube are open; a box is closed; join merges shared vertices
    shell = M.cylindrical_shell(1000.0, 0.0, 1.0, 0.0, 100.0)
    assert not M.closed_edges(shell[1])
    full = M.cylindrical_shell(100.0, 0.0, 2 * math.pi, 0.0, 100.0)
    assert not M.closed_edges(full[1]) and len(full[0]) == 2 * 720  # a full turn: two rings of 720
    rings = full[0].reshape(2, -1, 3)
    cap0 = M.ring_plate((0, 0, 0), (0, 0, 1), 0.0, 100.0, outer=rings[0])
    cap1 = M.ring_plate((0, 0, 100.0), (0, 0, 1), 0.0, 100.0, outer=rings[1])
    v, t = M.join(full, cap0, cap1)
    assert M.closed_edges(t)  # the shell and its two caps seal: a closed can
    assert M.closed_edges(M.box_mesh((0, 0, 0), (1, 2, 3))[1])
    # a circumscribed shell's facets lie outside the circle, a plain one's inside
    for circ, sign in ((True, 1), (False, -1)):
        v, t = M.cylindrical_shell(500.0, 0.0, 1.0, 0.0, 10.0, max_step=0.1, circumscribed=circ)
        mid = v[t].mean(axis=1)
        assert (sign * (np.hypot(mid[:, 0], mid[:, 1]) - 500.0) >= -1e-9).all()
    # a mitred tube keeps its radius from the centre line through a 90 degree bend
    pts = np.array([[0, 0, 0], [100, 0, 0], [200, 0, 0], [200, 100, 0], [200, 200, 0.0]])
    v, t, _ = M.tube(pts, 50.0, 64, circumscribed=False)
    sc = c3.Mesh(v, t, False)
    a = np.array([[0.0, 0, 0], [200, 0, 0]])
    b = np.array([[200.0, 0, 0], [200, 200, 0]])
    assert np.allclose(c3.segment_mesh_distance(a, b, sc), 50.0 * math.cos(math.pi / 64), atol=1e-9)
    # a tube's rings are what ring_plate(outer=...) seals
    v, t, rings = M.tube(pts, 50.0, 16, circumscribed=True)
    v, t = M.join((v, t), M.ring_plate(pts[0], (-1, 0, 0), 0.0, 0.0, outer=rings[0]),
                  M.ring_plate(pts[-1], (0, 1, 0), 10.0, 0.0, outer=rings[-1]))
    _, be = mesh_boundary_edges(c3.Mesh(v, t, False))
    assert len(be) == 16 and np.allclose(np.linalg.norm(v[be] - pts[-1], axis=-1), 10.0, atol=1e-4)
    with pytest.raises(ValueError, match="degenerate"):
        M.write_stl("/tmp/never.stl", np.zeros((3, 3)), np.array([[0, 1, 2]]))


# ------------------------------------------------------------------------------ cavity3d


def gate_section_points(angle_deg, inner, outer, z0, z1, step=5.0):
    a = math.radians(angle_deg)
    r, z = np.meshgrid(np.arange(inner, outer + 1e-9, step), np.arange(z0, z1 + 1e-9, step), indexing="ij")
    return np.c_[r.ravel() * math.cos(a), r.ravel() * math.sin(a), z.ravel()], r.ravel(), z.ravel()


def test_cavity3d_expanded_method_has_no_way():
    sc = scene3("cavity3d")
    gates = [g[0] for g in S.CAVITY3D_GATES] + [S.CAVITY3D_VANE_DEG]
    step = 10.0
    for ang in gates:
        pts, r, z = gate_section_points(ang, 1000.0, 1500.0, S.CAVITY3D_FLOOR, S.CAVITY3D_CEILING, step)
        d = point_distances(sc, pts).min(axis=1)
        # every point of the gate's cross-section (within step / sqrt 2 of a sample; distances
        # are 1-Lipschitz) is within E of an obstacle: grown by E, the gate is solid
        assert d.max() + step / math.sqrt(2) < E, (ang, d.max())
        # ... and only just: the widest way is 110-120 mm, so its middle is 55-60 mm from both sides
        assert 55.0 - step <= d.max() <= 60.0 + 1e-6, (ang, d.max())
    # the widest free interval across each strut gate's radial line, and across the vane gate's height
    d = S.bundled_scene_dict("cavity3d")
    for ang, _, gap in S.CAVITY3D_GATES:
        rs = sorted(np.hypot(*o["center"][:2]) for o in d["obstacles"]
                    if o["type"] == "cylinder" and abs(math.degrees(math.atan2(o["center"][1], o["center"][0])) - ang) < 1e-6)
        assert len(rs) == 3
        edges = [1000.0] + [x for rr in rs for x in (rr - 60.0, rr + 60.0)] + [1500.0]
        gaps = np.diff(edges)[::2]
        assert max(gaps) == pytest.approx(gap) and 110.0 <= gap <= 115.0 < 2 * E
        assert sorted(gaps)[-2] < 2 * HW  # the other ways are narrower than the link
    vanes = sorted((o["center"][2], o["radius"]) for o in d["obstacles"] if o.get("tag", "").startswith("vane"))
    edges = [S.CAVITY3D_FLOOR] + [x for zc, rv in vanes for x in (zc - rv, zc + rv)] + [S.CAVITY3D_CEILING]
    ways = np.diff(edges)[::2]
    assert list(ways) == pytest.approx([5.0, 120.0, 8.0]) and max(ways) < 2 * E
    assert hrmplan.max_expanded_size(hrmplan.bundled_scene("cavity3d").robot) == pytest.approx(E)
    # the struts and vanes reach into the floor, ceiling and casings
    for o in d["obstacles"]:
        if o["type"] == "cylinder":
            if o["axis"] == [0.0, 0.0, 1.0]:
                assert o["center"][2] - o["length"] / 2 < S.CAVITY3D_FLOOR
                assert o["center"][2] + o["length"] / 2 > S.CAVITY3D_CEILING
            else:
                rc = np.hypot(*o["center"][:2])
                assert rc - o["length"] / 2 < 1000.0 and rc + o["length"] / 2 > 1500.0 / math.cos(math.radians(0.25))
    # the duct is closed but for its mouth: every boundary edge of the joined casings, floor,
    # ceiling and end wall lies in the mouth's plane x = 0 (angle 90 degrees)
    v, be = mesh_boundary_edges(*[o[1] for o in sc.obstacles if o[0] == "mesh"])
    assert len(be) > 0 and np.abs(v[be][..., 0]).max() < 1e-3


@pytest.fixture(scope="module")
def cavity3d_witness():
    """A node chain through cavity3d made without the 3-D planner: in the base plane the strut
    gates are the planar cavity's, so the planar DSE planner plans that section (with the
    target's x, y); the tip's path is then lifted smoothly into the slot (a 250 mm rise, level
    150 mm before the vanes) and cut into nodes one link apart."""
    sc = scene3("cavity3d")
    planar = S.build_cavity(S.CAVITY3D_GATES, target_deg=S.CAVITY3D_TARGET[0])
    p = hrmplan.plan(hrmplan.parse_scene(json.dumps(planar)), method="dse", seed=1, frames=False, **DETERMINISTIC)
    assert p.status == hrmplan.PlanStatus.reached, p.message
    tip = np.asarray(p.path)[8:]
    cum = np.r_[0, np.cumsum(np.linalg.norm(np.diff(tip, axis=0), axis=1))]
    s = np.linspace(0, cum[-1], 4000)
    xy = np.c_[np.interp(s, cum, tip[:, 0]), np.interp(s, cum, tip[:, 1])]
    ang = np.degrees(np.arctan2(xy[:, 1], xy[:, 0]))
    s_vane = s[np.argmax(ang <= S.CAVITY3D_VANE_DEG)]
    u = np.clip((s - (s_vane - 400.0)) / 250.0, 0, 1)
    curve = np.c_[xy, S.CAVITY3D_TARGET[1] * u * u * (3 - 2 * u)]
    return chain_along(sc.start, curve, sc.target)


def test_cavity3d_dse_way_exists_and_leaves_the_floor_only_near_its_end(cavity3d_witness, tmp_path):
    sc = scene3("cavity3d")
    path = cavity3d_witness
    r = check_witness("cavity3d", path, tmp_path)
    assert r.ok, r.problems
    assert r.min_clearance > 5.0 and r.max_joint_angle < r.joint_limit
    # out of plane: the base plane is closed at the vanes, the tip passes them at the slot's height
    off = np.nonzero(np.abs(path[:, 2]) > 1e-9)[0]
    assert path[off[0] - 1:, 2].max() == pytest.approx(S.CAVITY3D_TARGET[1])
    arc_off = np.linalg.norm(np.diff(path[off[0] - 1:], axis=0), axis=1).sum()
    assert arc_off < 8 * L
    zs = sc.target[2]
    assert S.CAVITY3D_SLOT[0] + HW + 30 <= zs <= S.CAVITY3D_SLOT[1] - HW - 30


def test_cavity3d_local_planner_on_the_witness_reference(cavity3d_witness, tmp_path):
    # Algorithm 1 alone (plan_local) tracking the witness's tip path: the DSE method reaches with
    # a plan the independent checker passes; the expanded method is stuck at once (every way is
    # narrower than 2 x 89.25 mm)
    scene = hrmplan.bundled_scene("cavity3d")
    ref = cavity3d_witness[8:]
    limits = dict(seed=1, time_limit=600.0, max_iterations=20000)
    r = hrmplan.plan_local(scene, ref, method="dse", **limits)
    assert r.status == hrmplan.PlanStatus.reached, r.message
    out = tmp_path / "cavity3d.local.plan.json"
    hrmplan.write_plan(str(out), r.to_plan())
    chk = c3.check_plan3(hrmplan.bundled_scene_path("cavity3d"), out, samples_per_link=16)
    assert chk.ok, chk.problems
    assert np.abs(np.asarray(r.path)[:, 2]).max() > S.CAVITY3D_SLOT[0]  # it left the floor to pass the vanes
    e = hrmplan.plan_local(scene, ref, method="expanded", **limits)
    assert e.status == hrmplan.PlanStatus.failed


# ------------------------------------------------------------------------------ pipe3d


def test_pipe3d_way_along_its_centre_line(tmp_path):
    sc = scene3("pipe3d")
    pts, ends = S._pipe_centerline(S.PIPE3D_LEGS)
    path = chain_along(sc.start, np.vstack([sc.start[-1], pts]), sc.target)
    r = check_witness("pipe3d", path, tmp_path)
    assert r.ok, r.problems
    assert r.min_clearance > 100.0  # 140 - 25 less the chords' cut of the bends
    # the last elbow leaves the base plane within the arm's reach of the target
    leave = pts[ends[len(S.PIPE3D_LEGS) - 3]]
    i = int(np.argmin(np.linalg.norm(pts - leave, axis=1)))
    along = np.linalg.norm(np.diff(pts[i:], axis=0), axis=1).sum() - (400.0 - S.PIPE3D_TARGET_PAST_ELBOW)
    assert sc.target[2] > 100.0 and along < 8 * L
    # one open wall with two boundary loops (the two ends)
    m = sc.obstacles[0][1]
    v, be = mesh_boundary_edges(m)
    assert len(be) == 2 * S.PIPE3D_AROUND
    ends_at = v[be].reshape(-1, 3)
    d0 = np.linalg.norm(ends_at - pts[0], axis=1)
    d1 = np.linalg.norm(ends_at - pts[-1], axis=1)
    assert (np.minimum(d0, d1) < PIPE_R_MAX).all()


PIPE_R_MAX = S.PIPE3D_RADIUS / math.cos(math.pi / S.PIPE3D_AROUND) + 1e-3


# ------------------------------------------------------------------------------ cavity_extruded


def test_cavity_extruded_answer_is_the_planar_one(tmp_path):
    planar = hrmplan.bundled_scene("cavity")
    p = hrmplan.plan(planar, method="dse", seed=1, frames=False, **DETERMINISTIC)
    assert p.status == hrmplan.PlanStatus.reached, p.message
    path = np.c_[np.asarray(p.path), np.zeros(len(p.path))]
    r3 = check_witness("cavity_extruded", path, tmp_path)
    r2 = hrmplan.check_plan(hrmplan.bundled_scene_path("cavity"), p)
    assert r3.ok and r2.ok, r3.problems
    # the same nearest obstacle at the same distance (meshes are float32 and faceted outwards)
    assert r3.min_clearance == pytest.approx(r2.min_clearance, abs=1e-3)
    # every horizontal section is the planar scene: struts and casings span floor to ceiling
    d = S.bundled_scene_dict("cavity_extruded")
    circles = S.build_cavity()["obstacles"]
    cyl = [o for o in d["obstacles"] if o["type"] == "cylinder"]
    assert [o["center"][:2] for o in cyl] == [c["center"] for c in circles]
    assert all(o["center"][2] - o["length"] / 2 < S.EXTRUDED_FLOOR and o["center"][2] + o["length"] / 2 > S.EXTRUDED_CEILING
               for o in cyl)
    # without the end wall the duct is open at its mouth (90 degrees) and at -10 degrees only;
    # the end wall closes that end, 10 mm beyond both casings
    sc = scene3("cavity_extruded")
    v, be = mesh_boundary_edges(*[o[1] for o, tag in zip(sc.obstacles, sc.tags) if o[0] == "mesh" and tag != "end wall"])
    lo = math.radians(-10.0)
    mouth = (np.abs(v[be][..., 0]) < 1e-3).all(axis=1)
    low = (np.abs(v[be][..., 1] * math.cos(lo) - v[be][..., 0] * math.sin(lo)) < 1e-2).all(axis=1)
    assert (mouth | low).all() and mouth.any() and low.any()
    wall = next(o[1] for o, tag in zip(sc.obstacles, sc.tags) if tag == "end wall")
    r = wall.vertices[:, 0] * math.cos(lo) + wall.vertices[:, 1] * math.sin(lo)
    assert r.min() == pytest.approx(990.0, abs=1e-3) and r.max() > 1510.0
    assert wall.vertices[:, 2].min() == S.EXTRUDED_FLOOR and wall.vertices[:, 2].max() == S.EXTRUDED_CEILING


# ------------------------------------------------------------------------------ impossible3d


def test_impossible3d_chamber_is_sealed_but_for_a_hole_narrower_than_the_link():
    sc = scene3("impossible3d")
    v, be = mesh_boundary_edges(*[o[1] for o in sc.obstacles])
    ends = v[be].reshape(-1, 3)
    at_mouth = np.abs(ends[:, 0]) < 1e-3
    rim = np.hypot(ends[:, 1], ends[:, 2])
    at_hole = (np.abs(ends[:, 0] - S.IMPOSSIBLE3D_PLATE_AT) < 1e-3) & (np.abs(rim - S.IMPOSSIBLE3D_HOLE / 2) < 1e-3)
    assert (at_mouth | at_hole).all() and at_hole.any()  # the plate's rim is the pipe's ring: no gap
    assert S.IMPOSSIBLE3D_HOLE < 2 * HW
    t = sc.target
    assert S.IMPOSSIBLE3D_PLATE_AT < t[0] < S.IMPOSSIBLE3D_LENGTH and np.hypot(t[1], t[2]) < S.IMPOSSIBLE3D_RADIUS
    # the link cannot enter the hole: a capsule centred on its axis touches the plate
    axis_seg = np.array([[S.IMPOSSIBLE3D_PLATE_AT - 60.0, 0, 0]]), np.array([[S.IMPOSSIBLE3D_PLATE_AT + 60.0, 0, 0]])
    plate = sc.obstacles[1][1]
    # (the hole's polygon is inscribed in its circle: the link meets the plate 25 - 20 cos(pi / 48) mm deep)
    assert c3.segment_mesh_distance(*axis_seg, plate)[0] == pytest.approx(S.IMPOSSIBLE3D_HOLE / 2 * math.cos(math.pi / 48),
                                                                          abs=1e-4)


# ------------------------------------------------------------------------------ random 3-D scenes


def test_random_scenes3_are_valid_clear_and_reproducible(tmp_path):
    seen = set()
    for seed in range(2 * len(R.SCENE3_FAMILIES)):
        d = R.random_cluttered_scene3(seed)
        again = R.random_cluttered_scene3(seed)
        assert S.scene_json(d) == S.scene_json(again)
        assert all(np.array_equal(d["_meshes"][f][0], again["_meshes"][f][0]) for f in d["_meshes"])
        seen.add(d["family"])
        path = str(tmp_path / f"{d['name']}.scene.json")
        S.write_scene_dict(d, path)
        scene = hrmplan.read_scene(path)  # the C++ reader takes it
        assert isinstance(scene, hrmplan.Scene3)
        sc = c3.read_scene3(path)
        assert len(sc.obstacles) == len(d["obstacles"])
        bb = sc.start
        assert np.allclose(np.linalg.norm(np.diff(bb, axis=0), axis=1), L, rtol=1e-9)
        assert np.ptp(bb[:, 2]) < 1e-9
        cl = c3._Clearances3(sc)(bb[:-1], bb[1:]).min() if sc.obstacles else math.inf
        assert cl >= 0.5 - 1e-3, (seed, cl)
        assert R.start_clearance3(d) == pytest.approx(cl, abs=1e-2)
        dt = point_distances(sc, [sc.target]).min() if sc.obstacles else math.inf
        if d["possible"]:
            assert dt > HW, (seed, dt)
        for o, od in zip(sc.obstacles, d["obstacles"]):
            if o[0] == "mesh":
                assert o[1].closed == ("closed" in od["tag"]), od
    assert seen == set(R.SCENE3_FAMILIES)
    with pytest.raises(ValueError, match="family 'nope' unknown"):
        R.random_cluttered_scene3(0, "nope")


def test_random_impossible3_has_no_way():
    for seed in range(12):
        d = R.random_cluttered_scene3(seed, "impossible3", transform=False)
        t = np.asarray(d["target"])
        kinds = [o["type"] for o in d["obstacles"]]
        if "mesh" in kinds and len(d["_meshes"]) == 1:       # a closed box mesh around the target
            v, tri = next(iter(d["_meshes"].values()))
            m = c3.Mesh(*M.join((v, tri)), True)
            assert M.closed_edges(m.triangles) and c3._MeshIndex(m).inside(t[None])[0]
        elif "mesh" in kinds:                                 # the capped pipe and its plate
            ms = [c3.Mesh(*M.join(x), False) for x in d["_meshes"].values()]
            v, be = mesh_boundary_edges(*ms)
            p = v[be].reshape(-1, 3)
            mouth = np.abs(p[:, 0] - 30.0) < 1e-3
            rim = np.hypot(p[:, 1], p[:, 2])
            assert mouth.any() and (~mouth).any()
            assert rim[~mouth].max() < HW  # sealed but for a hole narrower than the link
            assert p[~mouth, 0].max() < t[0]
        else:                                                 # the target inside a solid
            sc = c3.read_scene3(dict(d, _meshes=None))
            assert point_distances(sc, [t]).min() == 0.0
