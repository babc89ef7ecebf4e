"""The 3-D follow-the-leader motion and 3-D plan files from Python (issue 9, items 1, 2, 5):
FollowTheLeader3 has the planar class's names with (K, 3) arrays and batched backbones; a planar
chain embedded at z = const gives the planar motion; arm joints round-trip through the model;
3-D plans read, round-trip and are rejected with the key path."""

import json
import pathlib

import numpy as np
import pytest

import hrmplan

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
PLAN3 = DATA / "strut-gate.plan.json"
SCENE3 = DATA / "strut-gate.scene.json"
PLAN2 = DATA / "two-pillars.plan.json"


def test_planar_chain_embedded_in_space_gives_the_planar_motion():
    p2 = hrmplan.read_plan(PLAN2).path
    p3 = np.column_stack([p2, np.full(len(p2), 12.5)])
    m2 = hrmplan.FollowTheLeader(p2, 8, 128.5)
    m3 = hrmplan.FollowTheLeader3(p3, 8, 128.5)
    s = np.linspace(0.0, m2.length, 57)
    b2, b3 = m2.backbone(s), m3.backbone(s)
    assert b3.shape == (57, 9, 3)
    np.testing.assert_allclose(b3[:, :, :2], b2, rtol=0, atol=1e-12 * 128.5)
    assert np.all(b3[:, :, 2] == 12.5)
    np.testing.assert_allclose(m3.base(s), m2.base(s), rtol=0, atol=1e-12)
    np.testing.assert_allclose(m3.node_deflections(), m2.node_deflections(), rtol=0, atol=1e-12)
    assert m3.backbone(1.0).shape == (9, 3)
    assert repr(m3).startswith("FollowTheLeader3(nodes=")


def test_motion3_queries_push_pop_and_errors():
    plan = hrmplan.read_plan(PLAN3)
    assert isinstance(plan, hrmplan.Plan3) and plan.path.shape[1] == 3
    m = hrmplan.FollowTheLeader3(plan.path, 8, 128.5)
    x = m.start_arc + 0.3 * m.length
    a = m.chord_behind(x)
    assert np.linalg.norm(m.point_at(a) - m.point_at(x)) == pytest.approx(128.5, abs=1e-9)
    assert m.chord_ahead(a) == pytest.approx(x, abs=1e-7)
    arcs = m.backbone_arcs(x)
    np.testing.assert_allclose([m.point_at(v) for v in arcs], m.backbone(x - m.start_arc), atol=1e-9)
    # push/pop: the grown chain is the chain built at once, bitwise.
    g = hrmplan.FollowTheLeader3(plan.path[:9], 8, 128.5)
    for row in plan.path[9:]:
        g.push_node(row)
    s = np.linspace(0, m.length, 11)
    assert np.array_equal(g.backbone(s), m.backbone(s))
    g.pop_node()
    assert np.array_equal(g.path, plan.path[:-1])
    with pytest.raises(hrmplan.InvalidArgument, match=r"path: expected an \(N, 3\) array"):
        hrmplan.FollowTheLeader3(plan.path[:, :2], 8, 128.5)
    with pytest.raises(hrmplan.InvalidArgument, match=r"node deflection"):
        bad = plan.path[:10].copy()
        bad[9] = bad[8] - (bad[8] - bad[7])  # folds back onto the last link: 180 degrees
        hrmplan.FollowTheLeader3(bad, 8, 128.5)


def test_arm_joints_round_trip_and_frames():
    plan = hrmplan.read_plan(PLAN3)
    m = hrmplan.FollowTheLeader3(plan.path, 8, 128.5)
    arm = hrmplan.plan_arm(plan.robot)
    s = np.array([f.s for f in plan.frames])
    q = m.arm_joints(arm, s)
    assert q.shape == (len(s), 16)
    np.testing.assert_allclose(q, np.stack([f.arm_joints for f in plan.frames]), atol=1e-6)
    z0 = plan.path[0, 2]
    for si, qi, base in zip(s, q, m.base(s)):
        back = hrmplan.backbone_of_arm_joints(arm, base, z0, qi)
        np.testing.assert_allclose(back, m.backbone(si), rtol=0, atol=1e-9 * 128.5)
        np.testing.assert_allclose(hrmplan.arm_joints_of_backbone(arm, m.backbone(si), base[2], z0), qi, atol=1e-12)
    frames = m.frames(cable_lengths=True)
    assert isinstance(frames[0], hrmplan.PlanFrame3) and frames[0].cable_lengths.shape == (24,)
    np.testing.assert_allclose(m.cable_lengths(arm, s[1]), hrmplan.plan_frames(plan.path, 8, 128.5, s[1], True)[1].cable_lengths)
    angle, s_at, joint = m.max_arm_joint(arm, 0.0, m.length)
    dense = np.abs(m.arm_joints(arm, np.linspace(0, m.length, 4001))).max()
    assert angle >= dense - 1e-9
    assert abs(m.arm_joints(arm, s_at)[joint]) == angle


def test_plan3_files_round_trip_and_errors(tmp_path):
    scene = hrmplan.read_scene(SCENE3)
    plan = hrmplan.read_plan(PLAN3, scene)
    out = tmp_path / "p.json"
    hrmplan.write_plan(out, plan)
    again = hrmplan.read_plan(out)
    assert np.array_equal(again.path, plan.path)
    assert all(np.array_equal(a.arm_joints, b.arm_joints) for a, b in zip(again.frames, plan.frames))
    assert json.loads(hrmplan.format_plan(plan))["frames"][0].keys() >= {"s", "backbone", "base", "arm_joints"}
    with pytest.raises(hrmplan.FormatError, match=r"a 3-D plan \(3-component points\), but the scene is planar"):
        hrmplan.read_plan(PLAN3, hrmplan.read_scene(DATA / "two-pillars.scene.json"))
    j = json.loads(PLAN3.read_text())
    j["frames"][2]["arm_joints"] = j["frames"][2]["arm_joints"][:3]
    with pytest.raises(hrmplan.FormatError, match=r"bad\.json: frames\[2\]\.arm_joints: expected 16 angles"):
        hrmplan.parse_plan(json.dumps(j), "bad.json")
    # A path that lifts the base off its plane is rejected naming the segment.
    p = hrmplan.Plan3()
    p.robot = plan.robot
    L = plan.robot.link_length
    pts = [[L * i, 0.0, 0.0] for i in range(9)]
    for _ in range(12):
        pts.append([pts[-1][0] + L * np.cos(0.3), 0.0, pts[-1][2] + L * np.sin(0.3)])
    p.path = np.array(pts)
    with pytest.raises(hrmplan.FormatError, match=r"path\[9\]: segment 8 \(path\[8\] -> path\[9\]\) leaves the base plane"):
        hrmplan.validate_plan(p, "lift.json")
