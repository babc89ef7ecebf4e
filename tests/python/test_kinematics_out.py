"""`out=` of the batched kinematics calls: same numbers as a fresh result, clear errors."""

import numpy as np
import pytest

import hrmplan


@pytest.fixture(scope="module")
def model():
    return hrmplan.Hrm.paper()


CALLS = [
    ("backbone", (9, 3)),
    ("frames", (9, 4, 4)),
    ("tip_pose", (4, 4)),
    ("space_jacobian", (6, 16)),
    ("body_jacobian", (6, 16)),
]


@pytest.mark.parametrize("name,tail", CALLS)
def test_out_equals_fresh_result(model, name, tail):
    Q = np.random.default_rng(3).uniform(-1.5, 1.5, size=(37, 16))
    f = getattr(model, name)
    ref = f(Q)
    out = np.full((37, *tail), np.nan)
    got = f(Q, out=out)
    assert got is out or np.shares_memory(got, out)
    np.testing.assert_array_equal(out, ref)
    one = np.full(tail, np.nan)
    f(Q[5], out=one)
    np.testing.assert_array_equal(one, ref[5])


@pytest.mark.parametrize("name,tail", CALLS)
def test_out_errors(model, name, tail):
    Q = np.zeros((4, 16))
    f = getattr(model, name)
    with pytest.raises(hrmplan.InvalidArgument, match=r"out: expected shape \(4, "):
        f(Q, out=np.empty((5, *tail)))
    with pytest.raises(hrmplan.InvalidArgument, match="out: expected dtype float64, got float32"):
        f(Q, out=np.empty((4, *tail), dtype=np.float32))
    with pytest.raises(hrmplan.InvalidArgument, match="out: expected a C-contiguous array"):
        f(Q, out=np.empty((4, *tail), order="F"))
    ro = np.empty((4, *tail))
    ro.flags.writeable = False
    with pytest.raises(hrmplan.InvalidArgument, match="out: expected a writeable array"):
        f(Q, out=ro)
    with pytest.raises(hrmplan.InvalidArgument, match="out: expected a numpy array"):
        f(Q, out=[[0.0] * 16] * 4)


def test_out_must_not_overlap_q(model):
    buf = np.zeros(4 * 9 * 16)
    Q = buf[:64].reshape(4, 16)  # q is a view into the memory of out
    with pytest.raises(hrmplan.InvalidArgument, match="out: must not overlap the input q"):
        model.frames(Q, out=buf.reshape(4, 9, 4, 4))
