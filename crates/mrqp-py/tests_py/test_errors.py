"""Bad input raises a Python exception carrying the Rust message; it never crashes or silently converts."""

import numpy as np
import pytest

import mrqp


@pytest.fixture(scope="module")
def md():
    m = mrqp.Model.load("jvrc1")
    return m, m.createData()


def test_wrong_length(md):
    m, d = md
    with pytest.raises(ValueError, match=r"q has length 3, expected 51"):
        mrqp.rnea(m, d, np.zeros(3), np.zeros(m.nv), np.zeros(m.nv))
    with pytest.raises(mrqp.MrqpError, match=r"v has length 49, expected 50"):
        mrqp.rnea(m, d, mrqp.neutral(m), np.zeros(49), np.zeros(m.nv))


def test_wrong_ndim(md):
    m, d = md
    with pytest.raises(ValueError, match=r"shape \(51,\), got shape \[51, 1\]"):
        mrqp.rnea(m, d, mrqp.neutral(m).reshape(-1, 1), np.zeros(m.nv), np.zeros(m.nv))


@pytest.mark.parametrize("dtype", [np.float32, np.int64, np.complex128])
def test_wrong_dtype_refused_not_converted(md, dtype):
    m, d = md
    with pytest.raises(TypeError, match="float64"):
        mrqp.rnea(m, d, mrqp.neutral(m).astype(dtype), np.zeros(m.nv), np.zeros(m.nv))


def test_not_an_array(md):
    m, d = md
    with pytest.raises(TypeError, match="got list"):
        mrqp.crba(m, d, [0.0] * m.nq)


def test_nan_and_bad_quaternion(md):
    m, d = md
    q = mrqp.neutral(m)
    q[9] = np.nan
    with pytest.raises(mrqp.MrqpError, match=r"q\[9\] is not finite"):
        mrqp.crba(m, d, q)
    q = mrqp.neutral(m)
    q[3:7] = [0.0, 0.0, 0.0, 2.0]
    with pytest.raises(mrqp.MrqpError, match=r"quaternion q\[3..7\] has norm 2"):
        mrqp.aba(m, d, q, np.zeros(m.nv), np.zeros(m.nv))
    v = np.zeros(m.nv)
    v[4] = np.inf
    with pytest.raises(mrqp.MrqpError, match=r"v\[4\] is not finite"):
        mrqp.nonLinearEffects(m, d, mrqp.neutral(m), v)


def test_unknown_frame_and_joint(md):
    m, d = md
    with pytest.raises(KeyError, match="no frame 'L_HAND_NOPE'"):
        m.getFrameId("L_HAND_NOPE")
    with pytest.raises(KeyError, match="no joint 'KNEE'"):
        m.getJointId("KNEE")
    mrqp.computeJointJacobians(m, d, mrqp.neutral(m))
    with pytest.raises(mrqp.MrqpError, match="frame index 5000 out of range"):
        mrqp.getFrameJacobian(m, d, 5000, mrqp.LOCAL)
    with pytest.raises(KeyError, match="not in"):
        mrqp.Model.load("no_such_robot")


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read URDF file"):
        mrqp.Model.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'/><joint name='j' type='revolute'><parent link='a'/></joint></robot>")
    with pytest.raises(mrqp.MrqpError, match=r"bad.urdf|line"):
        mrqp.Model.from_urdf(bad)
    with pytest.raises(mrqp.MrqpError, match="malformed XML"):
        mrqp.Model.from_urdf_string("<robot name='r'><link>")


def test_data_of_another_model(md):
    m, _ = md
    other, _ = mrqp.human(1.75, 70.0, "male")
    with pytest.raises(ValueError, match="data was made for model"):
        mrqp.rnea(m, other.createData(), mrqp.neutral(m), np.zeros(m.nv), np.zeros(m.nv))


def test_bad_human_parameters():
    with pytest.raises(mrqp.MrqpError):
        mrqp.human(0.2, 70.0, "male")
    with pytest.raises(ValueError, match="'male' or 'female'"):
        mrqp.human(1.75, 70.0, "other")
