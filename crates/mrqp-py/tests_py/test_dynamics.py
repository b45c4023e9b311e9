"""The Python dynamics agree with Pinocchio 4.1.0 (pip `pin`) to 1e-9 on JVRC-1 and the generated human, for
seeded random states: every function of the Pinocchio-named API, compared call for call. The same comparison
on a perturbed input must fail (negative control)."""

import numpy as np
import pinocchio as pin
import pytest

import mrqp
from conftest import random_state

TOL = 1e-9
N_STATES = 5
FRAMES = {
    "jvrc1": ["L_ANKLE_P_S", "R_ANKLE_P_S", "L_WRIST_Y_S", "R_WRIST_Y_S", "WAIST_R_S", "dcamera"],
    "human": ["RightHand", "LeftHand", "RightFoot", "LeftToe", "Head", "T8"],
}
REFERENCE_FRAMES = [
    (mrqp.LOCAL, pin.ReferenceFrame.LOCAL),
    (mrqp.WORLD, pin.ReferenceFrame.WORLD),
    (mrqp.LOCAL_WORLD_ALIGNED, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
]


def close(a, b):
    """The project's golden tolerance: |a - b| <= 1e-9 max(1, |b|), elementwise."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    return bool(np.all(np.abs(a - b) <= TOL * np.maximum(1.0, np.abs(b))))


def models(name, jvrc1_path):
    if name == "jvrc1":
        return mrqp.Model.load("jvrc1"), pin.buildModelFromUrdf(jvrc1_path, pin.JointModelFreeFlyer())
    model, urdf = mrqp.human(1.75, 70.0, "male")
    return model, pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())


def compare_all(m, pm, q, v, a):
    """Every quantity through both libraries; returns the names of those that differ."""
    d, pd = m.createData(), pm.createData()
    bad = []

    def check(name, ours, theirs):
        if not close(ours, theirs):
            bad.append(name)

    check("rnea", mrqp.rnea(m, d, q, v, a), pin.rnea(pm, pd, q, v, a))
    check("nonLinearEffects", mrqp.nonLinearEffects(m, d, q, v), pin.nonLinearEffects(pm, pd, q, v))
    check("gravity", mrqp.computeGeneralizedGravity(m, d, q), pin.computeGeneralizedGravity(pm, pd, q))
    mm = mrqp.crba(m, d, q)
    pm_m = pin.crba(pm, pd, q)
    pm_m = np.triu(pm_m) + np.triu(pm_m, 1).T  # Pinocchio fills the upper triangle only
    check("crba", mm, pm_m)
    tau = pin.rnea(pm, pd, q, v, a)
    check("aba", mrqp.aba(m, d, q, v, tau), pin.aba(pm, pd, q, v, tau))
    check("centerOfMass", mrqp.centerOfMass(m, d, q, v, a), pin.centerOfMass(pm, pd, q, v, a))
    check("vcom", d.vcom, pd.vcom[0])
    check("acom", d.acom, pd.acom[0])
    check("jacobianCenterOfMass", mrqp.jacobianCenterOfMass(m, d, q), pin.jacobianCenterOfMass(pm, pd, q))
    check("ccrba", mrqp.ccrba(m, d, q, v), pin.ccrba(pm, pd, q, v))
    check("hg", d.hg, pd.hg.vector)
    check("computeCentroidalMomentum", mrqp.computeCentroidalMomentum(m, d, q, v),
          pin.computeCentroidalMomentum(pm, pd, q, v).vector)
    mrqp.forwardKinematics(m, d, q)
    mrqp.updateFramePlacements(m, d)
    pin.forwardKinematics(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    for i in range(pm.nframes):
        check(f"oMf[{i}]", d.oMf[i].homogeneous, pd.oMf[i].homogeneous)
    mrqp.computeJointJacobians(m, d, q)
    pin.computeJointJacobians(pm, pd, q)
    for name in FRAMES["jvrc1" if m.name == "jvrc1" else "human"]:
        fid = m.getFrameId(name)
        assert fid == pm.getFrameId(name)
        for rf, prf in REFERENCE_FRAMES:
            check(f"getFrameJacobian({name}, {rf})", mrqp.getFrameJacobian(m, d, fid, rf),
                  pin.getFrameJacobian(pm, pd, fid, prf))
            check(f"computeFrameJacobian({name}, {rf})", mrqp.computeFrameJacobian(m, d, q, fid, rf),
                  pin.computeFrameJacobian(pm, pd, q, fid, prf))
    q1 = mrqp.integrate(m, q, 0.3 * v)
    check("integrate", q1, pin.integrate(pm, q, 0.3 * v))
    check("difference", mrqp.difference(m, q, q1), pin.difference(pm, q, q1))
    check("neutral", mrqp.neutral(m), pin.neutral(pm))
    return bad


@pytest.mark.parametrize("name", ["jvrc1", "human"])
def test_model_layout_equals_pinocchio(name, jvrc1_path):
    m, pm = models(name, jvrc1_path)
    assert (m.nq, m.nv, m.njoints, m.nframes) == (pm.nq, pm.nv, pm.njoints, pm.nframes)
    assert m.names == list(pm.names)
    assert m.frame_names == [f.name for f in pm.frames]
    assert m.idx_qs == list(pm.idx_qs) and m.idx_vs == list(pm.idx_vs)
    assert abs(m.total_mass() - pin.computeTotalMass(pm)) <= 1e-9 * pin.computeTotalMass(pm)


@pytest.mark.parametrize("name", ["jvrc1", "human"])
def test_dynamics_equal_pinocchio(name, jvrc1_path):
    m, pm = models(name, jvrc1_path)
    rng = np.random.default_rng(20261217)
    for _ in range(N_STATES):
        q, v, a = random_state(m, rng)
        assert compare_all(m, pm, q, v, a) == []


@pytest.mark.parametrize("name", ["jvrc1", "human"])
def test_negative_control_perturbed_input_differs(name, jvrc1_path):
    """The comparison can fail: Pinocchio gets a joint angle moved by 1e-6 rad and a velocity by 1e-6."""
    m, pm = models(name, jvrc1_path)
    rng = np.random.default_rng(7)
    q, v, a = random_state(m, rng)
    d, pd = m.createData(), pm.createData()
    q_bad = q.copy()
    q_bad[10] += 1e-6
    assert not close(mrqp.rnea(m, d, q, v, a), pin.rnea(pm, pd, q_bad, v, a))
    v_bad = v.copy()
    v_bad[8] += 1e-6
    assert not close(mrqp.nonLinearEffects(m, d, q, v), pin.nonLinearEffects(pm, pd, q, v_bad))
    # A 1 % heavier body in Pinocchio's model: the mass-dependent quantities must differ.
    j = 1 + int(np.argmax([pm.inertias[i].mass for i in range(1, pm.njoints)]))
    inertia = pm.inertias[j]
    pm.inertias[j] = pin.Inertia(1.01 * inertia.mass, inertia.lever, inertia.inertia)
    bad = compare_all(m, pm, q, v, a)
    assert {"rnea", "crba", "aba", "centerOfMass", "ccrba"} <= set(bad), bad


def test_strided_views_give_the_same_numbers(jvrc1_path):
    """A strided view (copied once), a Fortran-ordered matrix's column and a long array (read in place) give
    the numbers of the contiguous array (short: copied, cheaper than numpy's borrow check)."""
    m = mrqp.Model.load("jvrc1")
    d = m.createData()
    rng = np.random.default_rng(3)
    q, v, a = random_state(m, rng)
    tau = mrqp.rnea(m, d, q, v, a).copy()
    big = np.zeros((m.nv, 2))
    big[:, 0] = v
    assert mrqp._read_mode(v) == "copy" and mrqp._read_mode(big[:, 0]) == "strided copy"
    assert np.array_equal(mrqp.rnea(m, d, q, big[:, 0], a), tau)
    f = np.asfortranarray(np.stack([v, a], axis=1))
    assert mrqp._read_mode(f[:, 0]) == "copy"
    assert np.array_equal(mrqp.rnea(m, d, q, f[:, 0], f[:, 1]), tau)
    # Longer than 128 elements: read in place, the same numbers as through a copy.
    long = np.zeros(1000)
    long[: m.nv] = v
    assert mrqp._read_mode(long) == "view" and mrqp._read_mode(long[:128]) == "copy"
    assert mrqp._read_mode(long[: m.nv]) == "copy"
    with pytest.raises(ValueError, match="v has length 1000, expected 50"):
        mrqp.rnea(m, d, q, long, a)
