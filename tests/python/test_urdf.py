"""URDF export (include/hrmplan/io/urdf.hpp, Hrm.to_urdf, `hrmplan robot urdf`), cross-checked
with Pinocchio (the `pin` package, a test dependency): the URDF loaded by Pinocchio's URDF reader
gives hrmplan's backbone, tip pose and space Jacobian."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import hrmplan
from hrmplan import cli

SEED = int(os.environ.get("HRMPLAN_TEST_SEED", "0"))
REL = 1e-12

#: The bundled arm and a custom one: another link count and length, its own tip offset, pair
#: axes that do not alternate, metres, a smaller joint limit.
MODELS = {
    "paper": lambda: hrmplan.Hrm.paper(),
    "custom": lambda: hrmplan.Hrm(universal_joints=5, link_length=0.31, tip_offset=0.17, units="m",
                                  pair_axes=[("-y", "z"), ("-y", "z"), ("z", "-y"), ("-y", "z"), ("z", "-y")],
                                  half_width=0.04, joint_limit=1.2, base="fixed"),
}



def _pair_axes(arm):
    """Pair k's two axes from the model itself (its screw axes in B at home: the space
    Jacobian's omega rows at q = 0)."""
    J = arm.space_jacobian(np.zeros(arm.num_joints))
    return J[3:, :].T  # (2n, 3)


def _scale(arm):
    return {"mm": 1e-3, "m": 1.0}[arm.units]


@pytest.fixture(params=sorted(MODELS))
def arm(request):
    return MODELS[request.param]()


def test_urdf_is_well_formed_with_the_model_joints_axes_and_limits(arm, tmp_path):
    text = arm.to_urdf()
    root = ET.fromstring(text)  # well-formed XML
    assert root.tag == "robot" and root.get("name") == "hrm"
    joints = root.findall("joint")
    revolute = [j for j in joints if j.get("type") == "revolute"]
    n = arm.num_joints
    assert [j.get("name") for j in revolute] == [f"theta_{i + 1}" for i in range(n)] == arm.urdf_joint_names
    axes = _pair_axes(arm)
    for i, j in enumerate(revolute):
        assert np.array_equal(np.array(j.find("axis").get("xyz").split(), float), axes[i])
        lim = j.find("limit")
        assert float(lim.get("lower")) == -arm.joint_limit and float(lim.get("upper")) == arm.joint_limit
    fixed = [j for j in joints if j.get("type") == "fixed"]
    assert [j.get("name") for j in fixed] == ["tip_joint"] and len(joints) == n + 1
    links = {lk.get("name"): lk for lk in root.findall("link")}
    k = arm.universal_joints
    assert set(links) == {"base_link", "tip"} | {f"link_{i}" for i in range(k)} | {f"pair_{i}_cross" for i in range(k)}
    # The capsule of each link: cylinder of radius d_w along +x, and a sphere at each end.
    s = _scale(arm)
    for i in range(k):
        length = (arm.link_length if i + 1 < k else arm.tip_offset) * s
        for element in ("visual", "collision"):
            parts = links[f"link_{i}"].findall(element)
            assert len(parts) == 3
            cyl = parts[0].find("geometry/cylinder")
            assert float(cyl.get("radius")) == pytest.approx(arm.half_width * s, rel=1e-15)
            assert float(cyl.get("length")) == pytest.approx(length, rel=1e-15)
            ends = [np.array(p.find("origin").get("xyz").split(), float) for p in parts[1:]]
            assert np.allclose(ends, [[0, 0, 0], [length, 0, 0]], rtol=0, atol=1e-15)
    # Pinocchio's URDF reader (urdfdom) parses it: 2n revolute joints, nothing else moves.
    model = pin.buildModelFromXML(text)
    assert model.nq == model.nv == n
    assert list(model.names)[1:] == arm.urdf_joint_names
    assert np.allclose(model.upperPositionLimit, arm.joint_limit) and np.allclose(model.lowerPositionLimit, -arm.joint_limit)
    geom = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    assert geom.ngeoms == 3 * k


def _pinocchio(arm):
    model = pin.buildModelFromXML(arm.to_urdf())
    data = model.createData()
    frames = [model.getFrameId(f"link_{i}") for i in range(arm.universal_joints)] + [model.getFrameId("tip")]
    assert all(f < model.nframes for f in frames)
    return model, data, frames


def test_pinocchio_gives_the_backbone_tip_pose_and_space_jacobian(arm):
    model, data, frames = _pinocchio(arm)
    rng = np.random.default_rng(SEED)
    Q = rng.uniform(-arm.joint_limit, arm.joint_limit, (1000, arm.num_joints))
    s = _scale(arm)
    P = arm.backbone(Q) * s                      # (N, n+1, 3), metres
    T = arm.tip_pose(Q)
    T[:, :3, 3] *= s
    J = arm.space_jacobian(Q)                    # [v; omega], v of the body point at B's origin
    J[:, :3, :] *= s
    reach = (arm.link_length * (arm.universal_joints - 1) + arm.tip_offset) * s
    worst = {"backbone": 0.0, "tip": 0.0, "jacobian": 0.0}
    for c, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pts = np.array([data.oMf[f].translation for f in frames])
        worst["backbone"] = max(worst["backbone"], np.abs(pts - P[c]).max() / reach)
        worst["tip"] = max(worst["tip"], np.abs(data.oMf[frames[-1]].homogeneous - T[c]).max() / max(1.0, reach))
        # Pinocchio's WORLD Jacobian is the spatial twist [v; omega] at the world origin: J_s.
        Jp = pin.computeFrameJacobian(model, data, q, frames[-1], pin.ReferenceFrame.WORLD)
        worst["jacobian"] = max(worst["jacobian"], np.abs(Jp - J[c]).max() / max(1.0, reach))
    assert max(worst.values()) < REL, worst


def test_urdf_options_and_bad_options(tmp_path):
    arm = hrmplan.Hrm.paper()
    metres = ET.fromstring(arm.to_urdf())
    same_units = ET.fromstring(arm.to_urdf(scale=1.0, robot_name="snake-2"))
    assert same_units.get("name") == "snake-2"
    tip = lambda root: float(root.find("joint[@name='tip_joint']/origin").get("xyz").split()[0])  # noqa: E731
    assert tip(metres) == pytest.approx(0.1285, rel=1e-15) and tip(same_units) == 128.5
    assert ET.fromstring(arm.to_urdf(geometry=False)).find("link/visual") is None
    with pytest.raises(hrmplan.InvalidArgument, match="robot_name"):
        arm.to_urdf(robot_name='a"b')
    with pytest.raises(hrmplan.InvalidArgument, match="scale"):
        arm.to_urdf(scale=-1.0)
    odd = hrmplan.Hrm(units="furlong")
    with pytest.raises(hrmplan.InvalidArgument, match='units: the model\'s unit "furlong"'):
        odd.to_urdf()
    out = tmp_path / "x.urdf"
    with pytest.raises(hrmplan.InvalidArgument):
        odd.to_urdf(str(out))
    assert not out.exists()
    assert ET.fromstring(odd.to_urdf(scale=201.168)) is not None


def test_cli_robot_urdf(tmp_path, capsys):
    out = tmp_path / "hrm.urdf"
    assert cli.main(["robot", "urdf", "-o", str(out)]) == 0
    assert out.read_text() == hrmplan.Hrm.paper().to_urdf()
    custom = MODELS["custom"]()
    robot = tmp_path / "robot.json"
    custom.to_json(str(robot))
    out2 = tmp_path / "custom.urdf"
    assert cli.main(["robot", "urdf", "--robot", str(robot), "-o", str(out2)]) == 0
    assert pin.buildModelFromXML(out2.read_text()).nq == 10
    capsys.readouterr()


@pytest.mark.parametrize("case", ["missing", "bad_json", "bad_value", "output_is_input", "output_dir", "no_action",
                                  "bad_scale"])
def test_cli_robot_urdf_bad_input_exits_2_and_writes_nothing(case, tmp_path, capsys):
    out = tmp_path / "out.urdf"
    robot = tmp_path / "robot.json"
    if case == "bad_json":
        robot.write_text("{ not json")
    elif case == "bad_value":
        robot.write_text('{"format": "hrmplan-robot/1", "link_length": -1}')
    elif case in ("output_is_input", "bad_scale"):
        hrmplan.Hrm.paper().to_json(str(robot))
    args = {"missing": ["robot", "urdf", "--robot", str(tmp_path / "nope.json"), "-o", str(out)],
            "bad_json": ["robot", "urdf", "--robot", str(robot), "-o", str(out)],
            "bad_value": ["robot", "urdf", "--robot", str(robot), "-o", str(out)],
            "output_is_input": ["robot", "urdf", "--robot", str(robot), "-o", str(robot)],
            "output_dir": ["robot", "urdf", "-o", str(tmp_path)],
            "no_action": ["robot"],
            "bad_scale": ["robot", "urdf", "--robot", str(robot), "-o", str(out), "--scale", "-2"]}[case]
    before = sorted(os.listdir(tmp_path))
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert err
    expect = {"missing": "nope.json", "bad_json": "robot.json", "bad_value": "link_length",
              "output_is_input": "is the input", "output_dir": "is a directory", "no_action": "urdf",
              "bad_scale": "scale"}[case]
    assert expect in err
    assert sorted(os.listdir(tmp_path)) == before  # nothing written, not even a temporary
    if case == "output_is_input":
        assert hrmplan.Hrm.from_json(str(robot)).link_length == 128.5
