"""Cable kinematics from Python: shapes, dtypes, errors, and values against an independent numpy
computation of the arm's hole geometry (Table II exponentials) and of eq. (3)/(4)."""
import math

import numpy as np
import pytest

import hrmplan

RHO, H, DL = 20.0, 20.0, 128.5


def rot(axis, t):
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def rev(axis, p, t):
    T = np.eye(4)
    R = rot(axis, t)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(p) - R @ p
    return T


def arm_lengths_ref(layout, q):
    n = len(q) // 2
    pose = [np.eye(4)]
    for k in range(n):
        c = np.array([k * DL, 0.0, 0.0])
        a1, a2 = ([0, 0, 1], [0, -1, 0]) if k % 2 == 0 else ([0, -1, 0], [0, 0, 1])
        pose.append(pose[-1] @ rev(a1, c, q[2 * k]) @ rev(a2, c, q[2 * k + 1]))
    out = np.zeros(layout.cables)
    for ci, (psi, e) in enumerate(zip(layout.hole_angles, layout.end_joint)):
        y, z = layout.rho * math.cos(psi), layout.rho * math.sin(psi)
        for k in range(e + 1):
            pm = np.array([k * DL - layout.h, y, z, 1.0])
            pn = np.array([k * DL + layout.h, y, z, 1.0])
            out[ci] += np.linalg.norm(pose[k + 1] @ pn - pose[k] @ pm)
    return out


@pytest.fixture
def layout():
    return hrmplan.CableLayout.paper()


def test_layout_defaults_and_repr(layout):
    assert layout.cables == 24 and layout.rho == 20.0 and layout.h == 20.0
    assert layout.hole_angles.shape == (24,) and layout.hole_angles.dtype == np.float64
    np.testing.assert_array_equal(layout.end_joint, np.repeat(np.arange(8), 3))
    np.testing.assert_allclose(np.degrees(layout.hole_angles[3:6]), [15, 135, 255])
    assert layout.max_bend_angle() == pytest.approx(math.pi / 2)
    assert "CableLayout(rho=20" in repr(layout)
    custom = hrmplan.CableLayout(rho=30.0, h=10.0, hole_angles=[0.0, 2.0], end_joint=[0, 1])
    assert custom.min_universal_joints() == 2


def test_transform_matches_exponentials():
    rng = np.random.default_rng(1)
    for tm, tn in rng.uniform(-3, 3, (20, 2)):
        c = np.array([0, 0, H])
        T0 = np.eye(4)
        T0[2, 3] = 2 * H
        ref = rev([0, 1, 0], c, tm) @ rev([1, 0, 0], c, tn) @ T0
        T = hrmplan.universal_joint_transform(theta_m=tm, theta_n=tn, h=H)
        assert T.shape == (4, 4)
        np.testing.assert_allclose(T, ref, atol=1e-12)


def test_eq4_broadcasts_and_matches_definition():
    rng = np.random.default_rng(2)
    tm, tn = rng.uniform(-1, 1, (2, 7, 1))
    phi = rng.uniform(-3, 3, (1, 5))
    L = hrmplan.universal_joint_cable_length(tm, tn, phi, RHO, H)
    assert L.shape == (7, 5)
    for i in range(7):
        for j in range(5):
            T = hrmplan.universal_joint_transform(tm[i, 0], tn[i, 0], H)
            C = np.array([RHO * math.cos(phi[0, j]), RHO * math.sin(phi[0, j]), 0, 1])
            assert L[i, j] == pytest.approx(np.linalg.norm(T @ C - C), abs=1e-12)
    assert hrmplan.universal_joint_cable_length(0.0, 0.0, 1.0, RHO, H) == pytest.approx(2 * H)


def test_cable_lengths_match_independent_arm_geometry(layout):
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.7, 0.7, (6, 16))
    L = hrmplan.cable_lengths(layout, q)
    assert L.shape == (6, 24) and L.dtype == np.float64
    for i in range(6):
        np.testing.assert_allclose(L[i], arm_lengths_ref(layout, q[i]), atol=1e-9)
        np.testing.assert_array_equal(hrmplan.cable_lengths(layout, q[i]), L[i])  # batch == single
    np.testing.assert_allclose(hrmplan.cable_lengths(layout, np.zeros(16)), 2 * H * (layout.end_joint + 1))


def test_lengths_equal_sum_of_eq4_with_the_documented_mapping(layout):
    # theta_M = q[2k], theta_N = -q[2k+1] (even k) / +q[2k+1] (odd k); phi = psi (even), psi - pi/2 (odd).
    rng = np.random.default_rng(4)
    q = rng.uniform(-0.6, 0.6, 16)
    L = hrmplan.cable_lengths(layout, q)
    for c, (psi, e) in enumerate(zip(layout.hole_angles, layout.end_joint)):
        k = np.arange(e + 1)
        tm = q[2 * k]
        tn = np.where(k % 2 == 0, -1.0, 1.0) * q[2 * k + 1]
        phi = np.where(k % 2 == 0, psi, psi - math.pi / 2)
        assert L[c] == pytest.approx(hrmplan.universal_joint_cable_length(tm, tn, phi, RHO, H).sum(), abs=1e-10)


def test_length_rates_are_lengths_and_jacobian_times_rates(layout):
    rng = np.random.default_rng(6)
    q, qd = rng.uniform(-0.7, 0.7, (5, 16)), rng.uniform(-0.5, 0.5, (5, 16))
    L, rate = hrmplan.cable_length_rates(layout, q, qd)
    assert L.shape == rate.shape == (5, 24)
    np.testing.assert_allclose(L, hrmplan.cable_lengths(layout, q), atol=1e-12)
    np.testing.assert_allclose(rate, np.einsum("ncj,nj->nc", hrmplan.cable_jacobian(layout, q), qd), atol=1e-12)
    l1, r1 = hrmplan.cable_length_rates(layout, q[2], qd[2])
    np.testing.assert_array_equal(l1, L[2])
    np.testing.assert_array_equal(r1, rate[2])
    with pytest.raises(hrmplan.InvalidArgument, match="q_dot"):
        hrmplan.cable_length_rates(layout, q, qd[:, :8])


def test_jacobian_matches_finite_differences(layout):
    rng = np.random.default_rng(5)
    q = rng.uniform(-0.7, 0.7, (3, 16))
    J = hrmplan.cable_jacobian(layout, q)
    assert J.shape == (3, 24, 16)
    np.testing.assert_array_equal(hrmplan.cable_jacobian(layout, q[1]), J[1])
    e = 1e-6
    E = np.eye(16) * e
    for i in range(3):
        fd = (hrmplan.cable_lengths(layout, q[i] + E) - hrmplan.cable_lengths(layout, q[i] - E)).T / (2 * e)
        np.testing.assert_allclose(J[i], fd, atol=1e-6)
    crosses = np.arange(8)[None, :] <= layout.end_joint[:, None]  # (24, 8)
    assert np.all(J[:, ~np.repeat(crosses, 2, axis=1)] == 0)


def test_inverse_round_trip_and_failure_report(layout):
    rng = np.random.default_rng(6)
    q = rng.uniform(-0.6, 0.6, (8, 16))
    L = hrmplan.cable_lengths(layout, q)
    Q, reports = hrmplan.joints_from_cable_lengths(layout, L)
    assert Q.shape == (8, 16) and len(reports) == 8
    assert all(r.converged for r in reports)
    np.testing.assert_allclose(Q, q, atol=1e-9)
    q1, rep = hrmplan.joints_from_cable_lengths(layout, L[0], q0=np.zeros(16))
    assert rep and rep.iterations > 0 and rep.residual_norm < 1e-9
    np.testing.assert_array_equal(q1, Q[0])
    q2, bad = hrmplan.joints_from_cable_lengths(layout, np.full(24, 1000.0))
    assert not bad and not bad.converged and "stalled" in bad.message and np.all(np.isfinite(q2))
    assert "converged=False" in repr(bad)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda lay: hrmplan.cable_lengths(lay, np.zeros(15)), r"q: expected shape \(16,\) or \(N, 16\).*got \(15,\)"),
        (lambda lay: hrmplan.cable_lengths(lay, np.zeros((2, 2, 16))), r"q: expected shape .*got \(2, 2, 16\)"),
        (lambda lay: hrmplan.cable_lengths(lay, np.array(["a"] * 16)), r"q: expected a float or integer array, got dtype <U1"),
        (lambda lay: hrmplan.cable_lengths(lay, np.r_[np.zeros(4), np.nan, np.zeros(11)]), r"q\[4\] = nan"),
        (lambda lay: hrmplan.cable_jacobian(lay, np.full((2, 16), np.inf)), r"q\[0, 0\] = inf"),
        (lambda lay: hrmplan.joints_from_cable_lengths(lay, np.r_[np.ones(3), -2.0, np.ones(20)]), r"lengths\[3\] = -2"),
        (lambda lay: hrmplan.joints_from_cable_lengths(lay, np.ones(23)), r"lengths: expected shape \(24,\) or \(N, 24\), got \(23,\)"),
        (lambda lay: hrmplan.joints_from_cable_lengths(lay, np.ones((2, 24)), q0=np.zeros((3, 16))), r"q0: expected shape"),
        (lambda lay: hrmplan.joints_from_cable_lengths(lay, np.ones(24), max_iterations=0), r"max_iterations = 0"),
        (lambda lay: hrmplan.CableLayout(rho=-1.0, h=1.0, hole_angles=[0.0], end_joint=[0]), r"rho = -1"),
        (lambda lay: hrmplan.CableLayout(rho=1.0, h=1.0, hole_angles=[0.0, 0.0], end_joint=[0, 0]), r"same hole"),
    ],
)
def test_bad_input_messages(layout, call, match):
    with pytest.raises(hrmplan.InvalidArgument, match=match):
        call(layout)


def test_integer_and_list_inputs_are_accepted(layout):
    np.testing.assert_array_equal(hrmplan.cable_lengths(layout, [0] * 16), hrmplan.cable_lengths(layout, np.zeros(16)))


def test_hrm_model_delegates_to_its_cable_layout():
    arm = hrmplan.Hrm.paper()
    assert arm.cables.cables == 24 and arm.cables.rho == 20.0
    Q = np.random.default_rng(7).uniform(-0.5, 0.5, (5, 16))
    np.testing.assert_array_equal(arm.cable_lengths(Q), hrmplan.cable_lengths(arm.cables, Q))
    np.testing.assert_array_equal(arm.cable_jacobian(Q[0]), hrmplan.cable_jacobian(arm.cables, Q[0]))
    q, report = arm.joints_from_cable_lengths(arm.cable_lengths(Q[0]))
    assert report.converged
    np.testing.assert_allclose(q, Q[0], atol=1e-8)
