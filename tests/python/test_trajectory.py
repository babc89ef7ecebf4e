"""Time-optimal trajectories from Python: limits at every sample, the rate-jump rule, the motion at
s(t), rates against finite differences, optimality, turning in place, files, CLI, bad input."""

import json
import math
import pathlib

import numpy as np
import pytest

import hrmplan
from hrmplan.cli import main

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
PLAN = DATA / "two-pillars.plan.json"
L = 128.5


def corner_plan(straight=2, turn=0.8, after=12, links=8):
    """Start backbone along +x, `straight` more links along +x, a turn by `turn`, `after` links."""
    pts, x, d = [], np.zeros(2), np.array([1.0, 0.0])
    for i in range(links + 1 + straight + after):
        pts.append(x.copy())
        if i == links + straight:
            d = np.array([math.cos(turn), math.sin(turn)])
        x = x + L * d
    p = hrmplan.Plan()
    p.status = "reached"
    p.robot = hrmplan.PlanarRobot(links=links, link_length=L)
    p.path = np.array(pts)
    return p


@pytest.fixture(scope="module")
def corner():
    plan = corner_plan()
    lim = hrmplan.TrajectoryLimits.defaults()
    tr = hrmplan.time_parameterize(plan, lim)
    return plan, lim, tr, tr.samples().arrays()


def test_limits_at_every_sample_and_rate_changes(corner):
    _, lim, tr, a = corner
    tol = 1 + 1e-9
    T = lim.control_period
    assert np.all(np.diff(a["t"]) <= T * tol) and a["t"][-1] == tr.duration
    np.testing.assert_allclose(np.diff(a["t"])[:-1], T, rtol=0, atol=1e-9)
    assert np.all(np.diff(a["s"]) >= 0)
    assert np.all(a["s_dot"] <= lim.tip_speed * tol)
    assert np.all(np.abs(a["base_velocity"][:, 0]) <= lim.base_speed * tol)
    assert np.all(np.abs(a["base_velocity"][:, 1]) <= lim.base_yaw_rate * tol)
    assert np.all(np.abs(a["arm_joint_rates"]) <= lim.joint_rate * tol)
    assert np.all(np.abs(a["cable_rates"]) <= lim.cable_rate * tol)
    assert np.all(np.abs(np.diff(a["s_dot"])) <= lim.tip_acceleration * T * tol)
    assert np.all(np.abs(np.diff(a["base_velocity"][:, 0])) <= lim.base_acceleration * T * tol)
    assert np.all(np.abs(np.diff(a["arm_joint_rates"], axis=0)) <= lim.joint_acceleration * T * tol)
    assert a["s_dot"][0] == 0 and a["s_dot"][-1] == pytest.approx(0, abs=1e-9)


def test_motion_at_s_of_t_is_the_plans(corner):
    plan, _, _, a = corner
    idx = np.arange(0, len(a["t"]), 97)
    bb = hrmplan.follow_the_leader_backbone(plan.path, 8, L, a["s"][idx])
    # the base point and the joints rebuild the plan's backbone (planar chain from the base pose)
    arm = hrmplan.Hrm.paper()
    planar = arm.planar_from_arm_joints(a["arm_joints"][idx])
    for j, i in enumerate(idx):
        base = a["base"][i]
        phi = base[2] + np.cumsum(planar[j])
        pts = base[:2] + np.vstack([[0, 0], np.cumsum(L * np.c_[np.cos(phi), np.sin(phi)], axis=0)])
        np.testing.assert_allclose(pts, bb[j], atol=1e-6 * L)
    # and the cables are the model's cable lengths at those joints
    np.testing.assert_allclose(arm.cable_lengths(a["arm_joints"][idx]), a["cable_lengths"][idx], atol=1e-9)


def test_rates_match_finite_differences_away_from_passages(corner):
    _, _, tr, a = corner
    passages = np.array(tr.passages)
    h = 1e-6
    checked = 0
    for t in np.linspace(0.01, tr.duration - 0.01, 400):
        lo, mid, hi = tr.sample(t - h), tr.sample(t), tr.sample(t + h)
        if np.min(np.abs(passages - mid["s"])) < 1e-3 * L or (lo["base"][2] != hi["base"][2] and mid["s_dot"] > 0):
            continue
        if (lo["s_dot"] == 0) != (hi["s_dot"] == 0):
            continue
        for key, rate in [("arm_joints", "arm_joint_rates"), ("cable_lengths", "cable_rates")]:
            fd = (hi[key] - lo[key]) / (2 * h)
            np.testing.assert_allclose(fd, mid[rate], atol=2e-5 * (1 + np.abs(mid[rate]).max()))
        fd_s = (hi["s"] - lo["s"]) / (2 * h)
        assert fd_s == pytest.approx(mid["s_dot"], abs=1e-5)
        u = np.hypot(*(hi["base"][:2] - lo["base"][:2])) / (2 * h)
        assert u == pytest.approx(abs(mid["base_velocity"][0]), abs=1e-4)
        checked += 1
    assert checked > 300


def test_base_never_moves_sideways_and_turns_only_in_place(corner):
    _, _, tr, a = corner
    d = np.diff(a["base"][:, :2], axis=0)
    h = a["base"][:-1, 2]
    sideways = -d[:, 0] * np.sin(h) + d[:, 1] * np.cos(h)
    assert np.abs(sideways).max() < 1e-9 * L
    turning = a["base_velocity"][:, 1] != 0
    assert turning.any()  # the base passes the corner node
    assert np.all(a["base_velocity"][turning, 0] == 0) and np.all(a["s_dot"][turning] == 0)
    # the heading turns by the node deflection, the backbone stays put while it does
    assert a["base"][-1, 2] - a["base"][0, 2] == pytest.approx(0.8, abs=1e-12)
    s_turn = a["s"][turning]
    assert np.ptp(s_turn) == 0


def test_optimality_one_limit_tight_at_each_sample(corner):
    _, lim, tr, a = corner
    passages = np.array(tr.passages)
    h = 1e-7
    ratios = []
    # Every control sample (refinement splits intervals whose middle had no limit within 2 %;
    # with a constant s_ddot per L/16 interval the middle of a switch once used ~86 %).
    for t in a["t"][1:-1]:
        lo, mid, hi = tr.sample(t - h), tr.sample(t), tr.sample(t + h)
        r = [mid["s_dot"] / lim.tip_speed, abs(mid["base_velocity"][0]) / lim.base_speed,
             abs(mid["base_velocity"][1]) / lim.base_yaw_rate, np.abs(mid["arm_joint_rates"]).max() / lim.joint_rate,
             np.abs(mid["cable_rates"]).max() / lim.cable_rate]
        acc = [abs(hi["s_dot"] - lo["s_dot"]) / (2 * h) / lim.tip_acceleration,
               abs(hi["base_velocity"][0] - lo["base_velocity"][0]) / (2 * h) / lim.base_acceleration,
               np.abs(hi["arm_joint_rates"] - lo["arm_joint_rates"]).max() / (2 * h) / lim.joint_acceleration]
        if np.min(np.abs(passages - mid["s"])) < 1e-3 * L:
            continue  # the jump rule's s_dot cap binds here (formats.md: "or the jump rule")
        near = np.min(np.abs(passages - mid["s"])) < 1.0
        # in a jump window the acceleration limits are halved
        ratios.append((max(max(r), max(acc) * (2 if near else 1)), mid["s"]))
    worst = sorted(ratios)[:5]
    assert all(v > 0.95 for v, _ in ratios), worst


def test_straight_plan_is_the_analytic_trapezoid():
    plan = corner_plan(straight=10, turn=0.0, after=0)
    tr = hrmplan.time_parameterize(plan, {"tip_speed": 100.0, "tip_acceleration": 50.0}, margin=0.0)
    S = 10 * L
    # exact but for the grid interval where the cruise speed is reached (1e-4 relative at L/16)
    assert S / 100 + 100 / 50 <= tr.duration * (1 + 1e-12)
    assert tr.duration == pytest.approx(S / 100 + 100 / 50, rel=1e-4)


def test_sample_scalar_and_array_agree(corner):
    _, _, tr, _ = corner
    ts = np.linspace(0, tr.duration, 11)
    many = tr.sample(ts)
    assert many["arm_joints"].shape == (11, 16) and many["cable_lengths"].shape == (11, 24)
    for i, t in enumerate(ts):
        one = tr.sample(float(t))
        assert isinstance(one["s"], float)
        np.testing.assert_array_equal(one["arm_joints"], many["arm_joints"][i])
        np.testing.assert_array_equal(one["cable_rates"], many["cable_rates"][i])


def test_sample_times_are_numbers_and_the_sample_count_is_capped(corner, tmp_path, capsys):
    _, _, tr, _ = corner
    for bad in ("1", b"1", np.array(["0.5"]), [0.1, "x"]):
        with pytest.raises((hrmplan.InvalidArgument, TypeError, ValueError)):
            tr.sample(bad)
    with pytest.raises(hrmplan.InvalidArgument, match="t is NaN"):
        tr.sample(float("nan"))  # clamped it would be the start pose
    with pytest.raises(hrmplan.InvalidArgument, match=r"t\[2\] is NaN"):
        tr.sample(np.array([0.0, 1.0, np.nan]))
    assert tr.sample_count == len(tr.sample_times) == len(tr.samples())
    assert hrmplan.Trajectory.default_max_samples == 2_000_000
    with pytest.raises(hrmplan.InvalidArgument, match="the trajectory lasts .* more than max_samples = 10"):
        tr.samples(10)
    # the command line: a tip acceleration far below the defaults (hours of motion) is refused, nothing written
    out = tmp_path / "slow.json"
    assert main(["retime", str(PLAN), "-o", str(out), "--tip-acceleration", "1e-3"]) == 2
    err = capsys.readouterr().err
    assert "the trajectory lasts" in err and "max_samples = 2000000" in err and not out.exists()
    assert main(["retime", str(PLAN), "-o", str(out), "--max-samples", "0"]) == 2
    assert "--max-samples" in capsys.readouterr().err


def test_bad_inputs():
    plan = corner_plan()
    plan.status = "failed"
    with pytest.raises(hrmplan.InvalidArgument, match="failed"):
        hrmplan.time_parameterize(plan)
    with pytest.raises(hrmplan.InvalidArgument, match="without motion"):
        hrmplan.time_parameterize(corner_plan(straight=0, turn=0, after=0))
    for key, value in [("joint_rate", 0.0), ("cable_rate", -1.0), ("tip_speed", float("nan"))]:
        with pytest.raises(hrmplan.InvalidArgument, match=f"limits.{key}"):
            hrmplan.time_parameterize(corner_plan(), {key: value})
    for speed in (0.8, 1e-4):
        with pytest.raises(hrmplan.InvalidArgument, match="likely given in m/s"):
            hrmplan.time_parameterize(corner_plan(), {"base_speed": speed})
    with pytest.raises(hrmplan.InvalidArgument, match='unknown limit "joint_rates"'):
        hrmplan.time_parameterize(corner_plan(), {"joint_rates": 0.5})
    with pytest.raises(hrmplan.InvalidArgument, match="expected a TrajectoryLimits, a dict of its keys or None, got str"):
        hrmplan.time_parameterize(corner_plan(), "x")
    # joint, yaw and cable limits alone leave the sliding along a straight stretch unbounded
    with pytest.raises(hrmplan.InvalidArgument, match="none of tip_speed"):
        hrmplan.time_parameterize(corner_plan(), {"joint_rate": 0.5, "base_yaw_rate": 0.5, "cable_rate": 20.0})


def test_files_round_trip_and_csv(tmp_path):
    plan = hrmplan.read_plan(PLAN)
    lim = hrmplan.TrajectoryLimits.defaults()
    lim.control_period = 0.02
    rec = hrmplan.time_parameterize(plan, lim).samples()
    out = tmp_path / "t.json"
    hrmplan.write_trajectory(out, rec)
    back = hrmplan.read_trajectory(out)
    assert len(back) == len(rec) and back.duration == rec.duration
    for k, v in rec.arrays().items():
        if k != "s_ddot":  # not a key of the file
            np.testing.assert_array_equal(back.arrays()[k], v)
    assert np.isnan(back.arrays()["s_ddot"]).all()  # unknown, not a made-up 0
    j = json.loads(out.read_text())
    assert j["format"] == "hrmplan-trajectory/1" and j["limits"]["base_speed"] == 800.0
    j["samples"][4]["cable_rates"] = j["samples"][4]["cable_rates"][:-1]
    with pytest.raises(hrmplan.FormatError, match=r"x.json: samples\[4\].cable_rates"):
        hrmplan.parse_trajectory(json.dumps(j), "x.json")
    csv = tmp_path / "t.csv"
    hrmplan.write_trajectory_csv(csv, rec)
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("t [s],s [mm],s_dot [mm/s]") and "cable23_rate [mm/s]" in lines[0]
    assert len(lines) == len(rec) + 1
    arr = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(arr[:, 0], rec.arrays()["t"])


def test_cli_retime(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert main(["retime", str(PLAN), "-o", str(out), "--control-period", "0.01"]) == 0
    rec = hrmplan.read_trajectory(out)
    assert rec.limits.control_period == 0.01 and rec.limits.base_speed == 800.0
    lim = tmp_path / "lim.json"
    lim.write_text(json.dumps({"tip_speed": 50.0, "joint_rate": 0.3}))
    assert main(["retime", str(PLAN), "-o", str(tmp_path / "t.csv"), "--limits", str(lim)]) == 0
    assert (tmp_path / "t.csv").read_text().startswith("t [s],")
    capsys.readouterr()
    assert main(["retime", str(PLAN), "-o", str(tmp_path / "x.json"), "--base-speed", "0.8"]) == 2
    assert "m/s" in capsys.readouterr().err and not (tmp_path / "x.json").exists()
    assert main(["retime", str(PLAN), "-o", str(tmp_path / "x.json"), "--joint-rate", "-1"]) == 2
    assert "limits.joint_rate" in capsys.readouterr().err
    failed = json.loads(PLAN.read_text())
    failed["status"] = "failed"
    fp = tmp_path / "failed.plan.json"
    fp.write_text(json.dumps(failed))
    assert main(["retime", str(fp), "-o", str(tmp_path / "x.json")]) == 2
    assert "failed" in capsys.readouterr().err and not (tmp_path / "x.json").exists()
    lim.write_text(json.dumps({"joint_rte": 1}))
    assert main(["retime", str(PLAN), "-o", str(tmp_path / "x.json"), "--limits", str(lim)]) == 2
    assert "unknown limit" in capsys.readouterr().err


@pytest.fixture(scope="module")
def cavity3d(tmp_path_factory):
    """The bundled 3-D cavity planned by the CLI, and its trajectory under the default limits."""
    out = tmp_path_factory.mktemp("traj3") / "cavity3d.plan.json"
    scene = pathlib.Path(hrmplan.__file__).parent / "data" / "scenes" / "cavity3d.scene.json"
    assert main(["plan", str(scene), "-o", str(out)]) == 0
    plan = hrmplan.read_plan(out)
    assert isinstance(plan, hrmplan.Plan3)
    lim = hrmplan.TrajectoryLimits.defaults()
    tr = hrmplan.time_parameterize(plan, lim)
    return plan, lim, tr, tr.samples().arrays(), out


def test_3d_plan_every_limit_at_every_sample(cavity3d):
    _, lim, tr, a, _ = cavity3d
    assert tr.dimension == 3
    tol, T = 1 + 1e-9, lim.control_period
    assert a["arm_joints"].shape[1] == 16
    assert np.all(np.abs(a["arm_joint_rates"]) <= lim.joint_rate * tol)
    assert np.all(np.abs(a["cable_rates"]) <= lim.cable_rate * tol)
    assert np.all(np.abs(a["base_velocity"][:, 0]) <= lim.base_speed * tol)
    assert np.all(np.abs(a["base_velocity"][:, 1]) <= lim.base_yaw_rate * tol)
    assert np.all(a["s_dot"] <= lim.tip_speed * tol)
    assert np.all(np.abs(np.diff(a["arm_joint_rates"], axis=0)) <= lim.joint_acceleration * T * tol)
    assert np.all(np.abs(np.diff(a["base_velocity"][:, 0])) <= lim.base_acceleration * T * tol)
    assert np.all(np.abs(np.diff(a["s_dot"])) <= lim.tip_acceleration * T * tol)
    # the base turns only in place, and both angles of some pairs move (a motion in space)
    turning = a["base_velocity"][:, 1] != 0
    assert np.all(a["s_dot"][turning] == 0)
    moved = np.ptp(a["arm_joints"], axis=0)
    assert np.all(moved[0::2] > 1e-3) or np.all(moved[1::2] > 1e-3)


def test_3d_plan_joints_rebuild_the_motion_and_rates_match_differences(cavity3d):
    plan, _, tr, a, _ = cavity3d
    arm = hrmplan.plan_arm(plan.robot)
    z0 = plan.path[0, 2]
    motion = hrmplan.FollowTheLeader3(plan.path, plan.robot.links, plan.robot.link_length)
    for i in range(0, len(a["t"]), 211):
        bb = hrmplan.backbone_of_arm_joints(arm, a["base"][i], z0, a["arm_joints"][i])
        np.testing.assert_allclose(bb, motion.backbone(a["s"][i]), atol=1e-6 * plan.robot.link_length)
    passages = np.array(tr.passages)
    h, checked = 1e-6, 0
    for t in np.linspace(0.01, tr.duration - 0.01, 300):
        lo, mid, hi = tr.sample(t - h), tr.sample(t), tr.sample(t + h)
        if np.min(np.abs(passages - mid["s"])) < 1e-3 * L or (lo["s_dot"] == 0) != (hi["s_dot"] == 0):
            continue
        if lo["base"][2] != hi["base"][2] and mid["s_dot"] > 0:
            continue
        fd = (hi["arm_joints"] - lo["arm_joints"]) / (2 * h)
        np.testing.assert_allclose(fd, mid["arm_joint_rates"], atol=2e-5 * (1 + np.abs(mid["arm_joint_rates"]).max()))
        checked += 1
    assert checked > 200


def test_cli_retime_3d_plan(cavity3d, tmp_path, capsys):
    _, _, tr, _, plan_file = cavity3d
    out = tmp_path / "c3.trajectory.json"
    assert main(["retime", str(plan_file), "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["duration_s"] == pytest.approx(tr.duration, rel=1e-12)
    rec = hrmplan.read_trajectory(out)
    assert len(rec) == len(tr.sample_times) and len(rec.arrays()["arm_joints"][0]) == 16
    # The quality report: the peak use of every default limit, none beyond it, one at 1 - margin.
    use = summary["limit_usage"]
    assert set(use) == {"base_speed", "base_acceleration", "base_yaw_rate", "tip_speed", "tip_acceleration",
                        "joint_rate", "joint_acceleration", "cable_rate"}
    assert max(e["ratio"] for e in use.values()) == pytest.approx(1.0, abs=2e-4)
    assert all(e["ratio"] <= 1.0 + 1e-9 for e in use.values())


def test_trajectory_usage_matches_a_numpy_sweep():
    """trajectory_usage against the samples' own arrays (rates and consecutive changes)."""
    rec = hrmplan.time_parameterize(hrmplan.read_plan(PLAN), hrmplan.TrajectoryLimits.defaults()).samples()
    a, lim = rec.arrays(), rec.limits
    use = hrmplan.trajectory_usage(rec)
    assert use.joint_rate.ratio == np.abs(a["arm_joint_rates"]).max() / lim.joint_rate
    assert use.cable_rate.ratio == np.abs(a["cable_rates"]).max() / lim.cable_rate
    assert use.base_speed.ratio == np.abs(a["base_velocity"][:, 0]).max() / lim.base_speed
    dq = np.abs(np.diff(a["arm_joint_rates"], axis=0)).max()
    assert use.joint_acceleration.ratio == pytest.approx(dq / (lim.joint_acceleration * lim.control_period), rel=1e-12)
    peak, name = use.worst()
    assert name in use.as_dict() and peak.ratio == use.as_dict()[name]["ratio"] <= 1.0 + 1e-9
    bare = hrmplan.TrajectoryLimits(tip_speed=50.0)
    rec2 = hrmplan.time_parameterize(hrmplan.read_plan(PLAN), bare).samples()
    u2 = hrmplan.trajectory_usage(rec2)
    assert u2.joint_rate is None and set(u2.as_dict()) == {"tip_speed"}
    assert u2.tip_speed.ratio == pytest.approx(1.0, abs=2e-4)


@pytest.mark.parametrize("which", ["corner", "cavity3d"])
def test_table_samples_are_the_trajectorys(which, request):
    """TrajectoryTable (the playback tables) against Trajectory.sample at random times, numpy in and out."""
    tr = request.getfixturevalue(which)[2]
    table = hrmplan.TrajectoryTable(tr)
    assert table.duration == tr.duration and table.segments > len(tr.passages)
    assert table.max_angle_error <= 1e-9 and table.max_length_error <= 1e-9 * L
    ts = np.random.default_rng(3).uniform(0, tr.duration, 4000)
    exact, fast = tr.sample(ts), table.sample(ts)
    # (a time within 1e-8 L of a passage, but not on it as in a turn in place, may take the
    # derivatives from either side: skipped)
    p = np.asarray(tr.passages)
    gap = np.min(np.abs(exact["s"][:, None] - p[None, :]), axis=1) if p.size else np.ones(ts.size)
    away = (gap > 1e-8 * L) | (gap == 0)
    assert away.sum() > 3900
    np.testing.assert_array_equal(fast["s"], exact["s"])
    np.testing.assert_array_equal(fast["s_dot"], exact["s_dot"])
    for key, tol in [("arm_joints", 2e-9), ("cable_lengths", 2e-9 * L), ("base", 2e-9 * L)]:
        assert np.max(np.abs(fast[key] - exact[key])) <= tol, key
    for key, tol in [("arm_joint_rates", 1e-6 * 0.5), ("cable_rates", 1e-6 * 20.0), ("base_velocity", 1e-6 * 800.0)]:
        assert np.max(np.abs(fast[key][away] - exact[key][away])) <= tol, key
    one = table.sample(float(ts[0]))
    np.testing.assert_array_equal(one["arm_joints"], fast["arm_joints"][0])
    with pytest.raises(hrmplan.InvalidArgument, match="tolerance"):
        hrmplan.TrajectoryTable(tr, tolerance=-1.0)
