"""`hrmplan view`: one self-contained offline HTML page (three.js inlined) of a scene and a plan
or trajectory; its data checked against independent computations, and the page itself opened in
headless Chromium (tests/python/headless_chromium.py): first frame drawn, not blank, the arm's
colour where the tip projects, and moving the slider moves the arm."""

import base64
import io
import json
import math
import os
import pathlib
import re

import numpy as np
import pytest
from PIL import Image

import hrmplan
from hrmplan import cli, viewer
from hrmplan.check import ftl_backbones

from headless_chromium import Chromium

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
SCENE = DATA / "two-pillars.scene.json"
PLAN = DATA / "two-pillars.plan.json"
#: XML namespace names that three.js passes to createElementNS: identifiers, never fetched.
NAMESPACES = {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}


def page_data(html: str) -> dict:
    m = re.search(r'<script id="hrmplan-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    return np.array([[c, 0, -s], [0, 1.0, 0], [s, 0, c]])  # about -y: +x turns towards +z


def reference_backbone(q, links, L, base=(0.0, 0.0, 0.0), z0=0.0):
    """World backbone of the Table II arm by composing rotations (independent of hrmplan's FK)."""
    R = _rot("z", base[2])
    p = np.array([base[0], base[1], z0])
    pts = [p.copy()]
    for k in range(links):
        axes = ("z", "-y") if k % 2 == 0 else ("-y", "z")
        R = R @ _rot(axes[0], q[2 * k]) @ _rot(axes[1], q[2 * k + 1])
        p = p + R @ np.array([L, 0.0, 0.0])
        pts.append(p.copy())
    return np.array(pts)


def test_page_is_self_contained(tmp_path):
    out = tmp_path / "view.html"
    viewer.write_view(str(out), str(SCENE), str(PLAN))
    html = out.read_text(encoding="utf-8")
    # No external resource: every src / href is inline, every URL in the text a namespace name.
    for ref in re.findall(r"""\b(?:src|href)\s*=\s*["']([^"']*)""", html):
        assert ref.startswith(("data:", "#", "blob:")), ref
    assert set(re.findall(r"""https?://[^\s"'`)<>\\]+""", html)) <= NAMESPACES
    assert "url(" not in html.replace("url(#", "")
    # The import map holds the vendored three.js files byte for byte, as data: modules.
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', html, re.S).group(1))["imports"]
    vendored = pathlib.Path(viewer.__file__).parent
    for name, file in (("three", "three.module.min.js"),
                       ("three/addons/controls/OrbitControls.js", "OrbitControls.js")):
        url = imports[name]
        assert url.startswith("data:text/javascript;base64,")
        assert base64.b64decode(url.split(",", 1)[1]) == (vendored / file).read_bytes()
    assert "The MIT License" in html and "three.js authors" in html  # its licence travels with it
    size = sum((vendored / f).stat().st_size for f in ("three.module.min.js", "OrbitControls.js"))
    assert size < 1_000_000


def test_planar_plan_data_is_the_plan_motion_and_envelopes(tmp_path):
    data = viewer.view_data(str(SCENE), str(PLAN))
    scene, plan = hrmplan.read_scene(str(SCENE)), hrmplan.read_plan(str(PLAN))
    sc, m = data["scene"], data["motion"]
    assert sc["dimension"] == 2 and len(sc["obstacles"]) == len(scene.obstacles)
    assert [o["type"] for o in sc["obstacles"]] == ["circle", "polygon"] and len(sc["walls"]) == len(scene.walls)
    path = np.asarray(plan.path)
    links, L = scene.robot.links, scene.robot.link_length
    s = np.asarray(m["values"])
    total = np.linalg.norm(np.diff(path[links:], axis=0), axis=1).sum()
    assert s[0] == 0 and s[-1] == pytest.approx(total, rel=1e-12) and np.all(np.diff(s) > 0)
    assert np.diff(s).max() <= L / 16 + 1e-9
    np.testing.assert_allclose(np.asarray(m["backbones"]), ftl_backbones(path, links, L, s), atol=1e-9 * L)
    assert len(m["envelopes"]) == len(path) - 2  # C_p of every interior node of the chain
    ref = hrmplan.chain_swept_regions(path, L, scene.robot.half_width)
    for got, want in zip(m["envelopes"], ref):
        np.testing.assert_array_equal(np.asarray(got), np.asarray(want))
    assert m["path"] == path.tolist() and m["param"] == "s"


def _planar_trajectory(tmp_path, scene, n=40):
    """A hand-made hrmplan-trajectory/1: the base drives along +x while the arm bends."""
    arm = hrmplan.Hrm.paper()
    start = np.asarray(scene.start_backbone)
    h0 = math.atan2(*(start[1] - start[0])[::-1])
    t = np.linspace(0.0, 2.0, n)
    planar = 0.2 * np.sin(np.outer(t, np.arange(1, 9)) * 0.7)
    samples = [{"t": float(ti), "s": 0.0, "base": [float(start[0, 0] + 10 * ti), float(start[0, 1]), h0 + 0.05 * ti],
                "arm_joints": arm.arm_joints_from_planar(planar[i]).tolist()} for i, ti in enumerate(t)]
    doc = {"format": "hrmplan-trajectory/1", "units": "mm", "duration": 2.0, "limits": {},
           "robot": {"links": 8, "link_length": 128.5, "half_width": 25.0, "joint_limit": math.pi / 2},
           "samples": samples}
    path = tmp_path / "traj.json"
    path.write_text(json.dumps(doc))
    return path, doc, planar


def test_planar_trajectory_is_drawn_through_the_forward_kinematics(tmp_path):
    scene = hrmplan.read_scene(str(SCENE))
    path, doc, planar = _planar_trajectory(tmp_path, scene)
    m = viewer.view_data(str(SCENE), str(path))["motion"]
    assert m["param"] == "t" and m["values"] == [s["t"] for s in doc["samples"]]
    for i, smp in enumerate(doc["samples"]):
        want = hrmplan.planar_backbone(smp["base"][:2], smp["base"][2], planar[i], 128.5)
        np.testing.assert_allclose(np.asarray(m["backbones"][i]), want, atol=1e-9)


def _scene3(tmp_path):
    (tmp_path / "m").mkdir(exist_ok=True)
    # A closed tetrahedron and an open triangle (a wall).
    (tmp_path / "m" / "tet.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    (tmp_path / "m" / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    j = {"format": "hrmplan-scene/1", "dimension": 3,
         "robot": {"links": 3, "link_length": 1.0, "half_width": 0.1, "joint_limit": 1.2},
         "start": {"backbone": [[0, 0, 0.5], [1, 0, 0.5], [2, 0, 0.5], [3, 0, 0.5]]}, "target": [6, 0, 0.5],
         "obstacles": [{"type": "sphere", "center": [4, 2, 0], "radius": 0.5},
                       {"type": "box", "center": [2, -2, 0], "size": [1, 1, 1], "rotation": [0, -1, 0, 1, 0, 0, 0, 0, 1]},
                       {"type": "cylinder", "center": [3, 0, 2], "axis": [1, 0, 0], "radius": 0.2, "length": 2},
                       {"type": "mesh", "file": "m/tet.obj"}, {"type": "mesh", "file": "m/tri.obj"}]}
    path = tmp_path / "s3.json"
    path.write_text(json.dumps(j))
    return path, j


def test_3d_scene_plan_and_trajectory(tmp_path):
    scene_path, j = _scene3(tmp_path)
    sc = viewer.view_data(str(scene_path))["scene"]
    assert [o["type"] for o in sc["obstacles"]] == ["sphere", "box", "cylinder", "mesh", "mesh"]
    assert [o["closed"] for o in sc["obstacles"][3:]] == [True, False]
    assert sc["obstacles"][1]["rotation"] == [0, -1, 0, 1, 0, 0, 0, 0, 1]
    assert len(sc["obstacles"][3]["triangles"]) == 12 and len(sc["obstacles"][3]["vertices"]) == 12
    # A 3-D plan: straight ahead along +x (frames carry the backbones).
    path = [[float(x), 0.0, 0.5] for x in range(7)]
    frames = [{"s": s, "backbone": [[x + s, 0.0, 0.5] for x in range(4)], "base": [s, 0.0, 0.0],
               "arm_joints": [0.0] * 6} for s in (0.0, 1.0, 2.0, 3.0)]
    plan = {"format": "hrmplan-plan/1", "units": "mm", "status": "reached", "robot": j["robot"], "path": path,
            "frames": frames}
    plan_path = tmp_path / "p3.json"
    plan_path.write_text(json.dumps(plan))
    m = viewer.view_data(str(scene_path), str(plan_path))["motion"]
    assert m["values"] == [0.0, 1.0, 2.0, 3.0] and m["backbones"][2] == frames[2]["backbone"]
    # A 3-D trajectory: arm joints through the forward kinematics, on the base plane z0 = 0.5.
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.5, 0.5, (5, 6))
    base = [[0.1 * i, 0.2, 0.3 * i] for i in range(5)]
    traj = {"format": "hrmplan-trajectory/1", "units": "mm", "robot": j["robot"], "duration": 0.4,
            "samples": [{"t": 0.1 * i, "base": base[i], "arm_joints": q[i].tolist()} for i in range(5)]}
    traj_path = tmp_path / "t3.json"
    traj_path.write_text(json.dumps(traj))
    m = viewer.view_data(str(scene_path), str(traj_path))["motion"]
    for i in range(5):
        np.testing.assert_allclose(m["backbones"][i], reference_backbone(q[i], 3, 1.0, base[i], z0=0.5), atol=1e-12)


def test_long_trajectories_are_thinned_evenly(tmp_path):
    scene = hrmplan.read_scene(str(SCENE))
    path, doc, _ = _planar_trajectory(tmp_path, scene, n=viewer.MAX_SAMPLES * 2 + 7)
    m = viewer.view_data(str(SCENE), str(path))["motion"]
    assert len(m["values"]) == viewer.MAX_SAMPLES
    assert m["values"][0] == doc["samples"][0]["t"] and m["values"][-1] == doc["samples"][-1]["t"]


def test_cli_view_writes_the_page(tmp_path, capsys):
    out = tmp_path / "v.html"
    assert cli.main(["view", str(SCENE), str(PLAN), "-o", str(out)]) == 0
    assert page_data(out.read_text())["motion"]["kind"] == "plan"
    assert cli.main(["view", str(SCENE), "-o", str(out)]) == 0
    assert page_data(out.read_text())["motion"] is None
    assert "wrote" in capsys.readouterr().out


def test_demo_writes_the_view(tmp_path):
    from hrmplan.demo import run_demo

    summary = run_demo(str(tmp_path), stream=io.StringIO(), animate=False)
    view = tmp_path / "cavity-dse.view.html"
    assert str(view) in summary["figures"]
    data = page_data(view.read_text())
    assert data["motion"]["status"] == "reached" and data["motion"]["envelopes"]


BAD = ["missing_scene", "bad_scene", "bad_motion_json", "unknown_format", "other_robot", "traj_short_joints",
       "traj_nan", "traj_t_decreasing", "plan3_no_frames", "output_is_input", "output_dir", "other_units"]


@pytest.mark.parametrize("case", BAD)
def test_cli_view_bad_input_exits_2_and_writes_nothing(case, tmp_path, capsys):
    work = tmp_path / "w"
    work.mkdir()
    scene, motion = str(SCENE), str(work / "motion.json")
    traj = json.loads(_planar_trajectory(tmp_path, hrmplan.read_scene(str(SCENE)), n=4)[0].read_text())
    plan = json.loads(PLAN.read_text())
    expect = {"missing_scene": "nope.json", "bad_scene": "scene.json", "bad_motion_json": "invalid JSON",
              "unknown_format": "format", "other_robot": "links", "traj_short_joints": "samples[2].arm_joints",
              "traj_nan": "samples[1].base", "traj_t_decreasing": "t must not decrease",
              "plan3_no_frames": "frames", "output_is_input": "is the input", "output_dir": "is a directory",
              "other_units": "units"}[case]
    doc = None
    if case == "missing_scene":
        scene = str(work / "nope.json")
    elif case == "bad_scene":
        scene = str(work / "scene.json")
        (work / "scene.json").write_text('{"format": "hrmplan-scene/1", "start": {}}')
    elif case == "bad_motion_json":
        (work / "motion.json").write_text("{ nope")
    elif case == "unknown_format":
        doc = {"format": "hrmplan-scene/1"}
    elif case == "other_robot":
        plan["robot"]["links"] = 7
        doc = plan
    elif case == "traj_short_joints":
        traj["samples"][2]["arm_joints"] = traj["samples"][2]["arm_joints"][:-1]
        doc = traj
    elif case == "traj_nan":
        traj["samples"][1]["base"] = [0.0, "x", 0.0]
        doc = traj
    elif case == "traj_t_decreasing":
        traj["samples"][3]["t"] = -1.0
        doc = traj
    elif case == "plan3_no_frames":
        scene_path, j = _scene3(work)
        scene = str(scene_path)
        doc = {"format": "hrmplan-plan/1", "status": "reached", "robot": j["robot"],
               "path": [[float(x), 0.0, 0.5] for x in range(5)]}
    elif case == "other_units":
        traj["units"] = "m"
        doc = traj
    if doc is not None:
        (work / "motion.json").write_text(json.dumps(doc))
    out = str(work / "out.html")
    if case == "output_is_input":
        (work / "motion.json").write_text(PLAN.read_text())
        out = motion
    elif case == "output_dir":
        motion, out = str(PLAN), str(work)
    before = {p: p.stat().st_mtime_ns for p in work.iterdir()}
    assert cli.main(["view", scene, motion, "-o", out]) == 2
    err = capsys.readouterr().err
    assert expect in err, err
    assert {p: p.stat().st_mtime_ns for p in work.iterdir()} == before  # nothing written


# ---- in a real browser ----

W, H = 800, 600


def _project(points, eye, target, fov_deg=45.0, width=W, height=H):
    """Pixel coordinates of world points seen by a three.js PerspectiveCamera (up +z) at eye
    looking at target, computed here independently of the page."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    rel = np.asarray(points, float) - eye
    xc, yc, zc = rel @ right, rel @ up, rel @ back
    f = 1.0 / math.tan(math.radians(fov_deg) / 2)
    ndc_x, ndc_y = f / (width / height) * xc / -zc, f * yc / -zc
    return np.stack([(ndc_x + 1) / 2 * width, (1 - ndc_y) / 2 * height], axis=-1)


def _is_arm(rgb):
    rgb = np.asarray(rgb, float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 100) & (r > 1.8 * g) & (r > 1.8 * b)


def _arm_near(img, px, radius=3):
    x, y = int(round(px[0])), int(round(px[1]))
    window = img[max(0, y - radius): y + radius + 1, max(0, x - radius): x + radius + 1]
    return bool(_is_arm(window).any())


def _png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def test_in_headless_chromium(tmp_path):
    out = tmp_path / "view.html"
    data = viewer.write_view(str(out), str(SCENE), str(PLAN))
    m = data["motion"]
    bb = np.asarray(m["backbones"])
    pts = np.concatenate([bb.reshape(-1, 2), np.asarray(data["scene"]["target"])[None]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = np.r_[(lo + hi) / 2, 0.0]
    extent = float(np.linalg.norm(hi - lo))
    eye = centre + np.array([0.0, -0.35 * extent, 1.1 * extent])
    frames = [len(m["values"]) // 4, len(m["values"]) - 1]
    url = (out.as_uri() + f"#frame={frames[0]}&eye={','.join(map(str, eye))}&target={','.join(map(str, centre))}"
           "&fov=45")
    tips = [np.r_[bb[i][-1], 0.0] for i in frames]
    shots = []
    with Chromium(W, H) as browser:
        browser.open(url)
        assert browser.evaluate("document.body.dataset.frame") == str(frames[0])
        shots.append(_png(browser.screenshot()))
        # Move the slider as a user would: set it and fire its input event.
        browser.evaluate("(() => { const s = document.getElementById('slider'); s.value = '%d';"
                         " s.dispatchEvent(new Event('input')); })()" % frames[1])
        browser.frames()
        assert browser.evaluate("document.body.dataset.frame") == str(frames[1])
        assert browser.evaluate("document.getElementById('label').textContent") == f"s = {m['values'][frames[1]]:.1f} mm"
        shots.append(_png(browser.screenshot()))
        # A 3-D scene and trajectory page draws too (meshes, boxes, the arm), without a script error.
        scene3, j = _scene3(tmp_path)
        q = np.zeros((3, 6))
        q[:, 1] = [0.0, 0.3, 0.6]
        traj = {"format": "hrmplan-trajectory/1", "units": "mm", "robot": j["robot"], "duration": 0.2,
                "samples": [{"t": 0.1 * i, "base": [0.0, 0.0, 0.0], "arm_joints": q[i].tolist()} for i in range(3)]}
        traj_path = tmp_path / "t3.json"
        traj_path.write_text(json.dumps(traj))
        out3 = tmp_path / "view3.html"
        viewer.write_view(str(out3), str(scene3), str(traj_path))
        eye3, target3 = np.array([1.5, -6.0, 4.0]), np.array([1.5, 0.0, 0.5])
        browser.open(out3.as_uri() + f"#t=0.2&obstacles=0&eye={','.join(map(str, eye3))}"
                                     f"&target={','.join(map(str, target3))}")
        shot3 = _png(browser.screenshot())
    if os.environ.get("HRMPLAN_SCREENSHOTS"):  # to look at them: HRMPLAN_SCREENSHOTS=DIR
        for name, img in (("plan-a", shots[0]), ("plan-b", shots[1]), ("traj3", shot3)):
            Image.fromarray(img).save(os.path.join(os.environ["HRMPLAN_SCREENSHOTS"], f"view-{name}.png"))
    for img, tip in zip(shots, tips):
        assert img.shape == (H, W, 3)
        background = (np.abs(img.astype(int) - [0xF4, 0xF6, 0xF8]).sum(axis=-1) < 6).mean()
        assert background < 0.97 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # not blank
        assert _is_arm(img).sum() > 500
        px = _project(tip, eye, centre)
        assert 0 <= px[0] < W and 0 <= px[1] < H - 40  # inside, above the control bar
        assert _arm_near(img, px), px
    assert (np.abs(shots[0].astype(int) - shots[1].astype(int)).sum(axis=-1) > 30).sum() > 500
    tip3 = reference_backbone(q[2], 3, 1.0, z0=0.5)[-1]
    assert _arm_near(shot3, _project(tip3, eye3, target3)) and _is_arm(shot3).sum() > 200
