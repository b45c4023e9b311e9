"""The controller from Python calls (`mrqp.ControllerBuilder`): JVRC-1 standing, built from Python, steps
to the same outputs, to the bit, as the same system built in Rust (`mrqp._standing_jvrc1_in_rust`, the
system of crates/mrqp/examples/standing.rs); a changed weight is another controller (negative control).
Unknown frames, foreign handles and bad arguments raise with the Rust message. The paper's three entities
(JVRC-1, the human, the pole) are built from Python calls and step."""

import numpy as np
import pytest

import mrqp

DT = 0.005
# JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m x 0.08 m, centre in the ankle frame).
SOLE = mrqp.SE3(np.eye(3), np.array([0.0303, -0.0012, -0.1077]))


@pytest.fixture(scope="module")
def jvrc1():
    return mrqp.Model.load("jvrc1")


def standing(model, com_weight=1e3, sole_frame="L_ANKLE_P_S"):
    """The system of `_standing_jvrc1_in_rust`, from Python calls."""
    q = mrqp.neutral(model)
    c0 = mrqp.centerOfMass(model, model.createData(), q)
    b = mrqp.ControllerBuilder(DT)
    robot = b.add_robot("jvrc1", model)
    for name, frame in (("L_ANKLE_P_S", sole_frame), ("R_ANKLE_P_S", "R_ANKLE_P_S")):
        b.add_contact(name, robot, frame, half_extents=(0.1, 0.04), placement=SOLE, mu=0.7, generators=4)
    com = b.add_com_task("com", robot, c0 - np.array([0.0, 0.0, 0.02]), stiffness=20.0, weight=com_weight)
    b.add_posture_task("posture", robot, q, stiffness=10.0, weight=1.0)
    b.add_force_regularisation("forces", 1e-5)
    b.add_joint_limit_dampers(robot)
    return b, com


def run(c, model, ticks=10):
    """`ticks` steps integrated kinematically (the loop of examples/standing.rs); every output copied."""
    q, v = mrqp.neutral(model), np.zeros(model.nv)
    outs = []
    for _ in range(ticks):
        s = c.step([(q, v)])
        assert s.status in ("Solved", "AlmostSolved") and not s.fallback
        a = s.accelerations[0].copy()
        outs.append((a, s.torques[0].copy(), s.wrenches.copy(), s.objective, s.iterations))
        q = mrqp.integrate(model, q, v * DT + 0.5 * a * DT * DT)
        v = v + a * DT
    return outs


def test_a_python_built_standing_robot_steps_as_the_rust_built_one_to_the_bit(jvrc1):
    b, _ = standing(jvrc1)
    py_c, rs_c = b.build(), mrqp._standing_jvrc1_in_rust(jvrc1, DT)
    assert py_c.entity_names == rs_c.entity_names == ["jvrc1"]
    assert py_c.contact_names == rs_c.contact_names == ["L_ANKLE_P_S", "R_ANKLE_P_S"]
    assert py_c.task_names == rs_c.task_names
    assert py_c.dt == rs_c.dt == DT
    py_out, rs_out = run(py_c, jvrc1), run(rs_c, jvrc1)
    for (a1, t1, w1, o1, i1), (a2, t2, w2, o2, i2) in zip(py_out, rs_out):
        assert np.array_equal(a1, a2) and np.array_equal(t1, t2) and np.array_equal(w1, w2)
        assert o1 == o2 and i1 == i2
    # The feet carry the robot's weight (the system stands).
    fz = py_out[-1][2][:, 2].sum()
    assert fz == pytest.approx(jvrc1.total_mass() * 9.81, rel=0.05)


def test_another_weight_is_another_controller(jvrc1):
    """Negative control: the comparison above can fail (a CoM weight of 1e2 gives other accelerations)."""
    b, _ = standing(jvrc1, com_weight=1e2)
    a = run(b.build(), jvrc1, ticks=2)
    r = run(mrqp._standing_jvrc1_in_rust(jvrc1, DT), jvrc1, ticks=2)
    assert not np.array_equal(a[1][0], r[1][0])


def test_the_builder_is_reusable_and_its_handles_work(jvrc1):
    b, com = standing(jvrc1)
    c1, c2 = b.build(), b.build()
    assert repr(com) == "ComTaskId('com')"
    q, v = mrqp.neutral(jvrc1), np.zeros(jvrc1.nv)
    c1.set_com_target(com, np.array([0.0, 0.0, 0.7]))
    c2.set_com_target(com, np.array([0.0, 0.0, 0.7]))
    assert np.array_equal(c1.step([(q, v)]).accelerations[0], c2.step([(q, v)]).accelerations[0])
    left = c1.step([(q, v)])
    assert c1.contact_names[0] == "L_ANKLE_P_S"
    with pytest.raises(ValueError, match="built by mrqp.ControllerBuilder, not from a scenario"):
        c1.initial_states()
    with pytest.raises(ValueError, match="not from a scenario"):
        c1.robot_com
    assert left.wrenches.shape == (2, 6)


def test_an_unknown_frame_raises_the_rust_message(jvrc1):
    b, _ = standing(jvrc1, sole_frame="L_FOOT")
    with pytest.raises(mrqp.MrqpError, match="entity 'jvrc1' has no frame 'L_FOOT'"):
        b.build()


def test_foreign_handles_raise_the_rust_message(jvrc1):
    b1, com1 = standing(jvrc1)
    b2, _ = standing(jvrc1)
    c2 = b2.build()
    # A task handle of another builder, on a controller.
    with pytest.raises(mrqp.MrqpError, match="was not made by this controller's builder"):
        c2.set_com_target(com1, np.zeros(3))
    # An entity handle of another builder, in a builder.
    other = mrqp.ControllerBuilder(DT)
    mine = other.add_robot("jvrc1", jvrc1)
    foreign = b1.add_robot("jvrc1_bis", jvrc1)
    other.add_contact("foot", foreign, "L_ANKLE_P_S", half_extents=(0.1, 0.04))
    with pytest.raises(mrqp.MrqpError, match="was not made by this controller's builder"):
        other.build()
    # The handles are typed: a contact handle is not a task handle.
    ok = mrqp.ControllerBuilder(DT)
    e = ok.add_robot("jvrc1", jvrc1)
    foot = ok.add_contact("foot", e, "L_ANKLE_P_S", half_extents=(0.1, 0.04), placement=SOLE)
    c = ok.build()
    with pytest.raises(TypeError):
        c.set_com_target(foot, np.zeros(3))
    assert mine.name == "jvrc1"


def test_bad_arguments_raise_the_rust_message(jvrc1):
    b = mrqp.ControllerBuilder(DT)
    robot = b.add_robot("jvrc1", jvrc1)
    with pytest.raises(mrqp.MrqpError, match="stiffness"):
        b.add_com_task("com", robot, np.zeros(3), stiffness=-1.0, weight=1.0)
    with pytest.raises(mrqp.MrqpError):
        b.add_contact("foot", robot, "L_ANKLE_P_S", half_extents=(0.0, 0.04))
    with pytest.raises(ValueError, match="other_frame"):
        b.add_contact("grip", robot, "L_ANKLE_P_S", other=robot)
    with pytest.raises(TypeError, match="float64"):
        b.add_com_task("com", robot, np.zeros(3, dtype=np.float32), stiffness=1.0, weight=1.0)
    with pytest.raises(ValueError, match="control period"):
        mrqp.ControllerBuilder(0.0)
    # A posture target of the wrong size is refused at build, naming the task's entity.
    b.add_posture_task("posture", robot, np.zeros(3), stiffness=1.0, weight=1.0)
    with pytest.raises(mrqp.MrqpError, match="posture"):
        b.build()


def test_the_paper_s_three_entities_from_python_calls(jvrc1):
    """JVRC-1 and the generated human on their soles, the pole held between the human's palms (bilateral
    grasps): one QP. The pole's dynamics hold through the shared force blocks: the palms receive the
    opposite of what holds the pole, m (a - g) to the solver's accuracy."""
    human, _ = mrqp.human(1.75, 70.0, "male")
    pole = mrqp.Model.from_urdf_string(POLE_URDF)
    qr, qh = mrqp.neutral(jvrc1), mrqp.neutral(human)
    qh[0:3] = [1.0, 0.0, 1.0]
    hd = human.createData()
    mrqp.framesForwardKinematics(human, hd, qh)
    palms = ["RightPalm", "LeftPalm"]
    pts = [hd.oMf[human.getFrameId(p)].translation for p in palms]
    qp = np.concatenate([(pts[0] + pts[1]) / 2, [0.0, 0.0, 0.0, 1.0]])
    b = mrqp.ControllerBuilder(DT)
    r = b.add_robot("jvrc1", jvrc1)
    n = human.nv - 6
    h = b.add_entity("human", human, [i >= 6 for i in range(human.nv)], [-1e3] * n, [1e3] * n)
    p = b.add_object("pole", pole)
    for foot in ("L_ANKLE_P_S", "R_ANKLE_P_S"):
        b.add_contact(foot, r, foot, half_extents=(0.1, 0.04), placement=SOLE)
    for sole in ("RightSole", "LeftSole"):  # held where they are at the first step
        b.add_contact(sole, h, sole, half_extents=(0.1, 0.04))
    for palm in palms:
        b.add_contact(palm, h, palm, max_force=500.0, other=p, other_frame="pole")
    b.add_posture_task("robot_posture", r, qr, stiffness=10.0, weight=1.0)
    b.add_posture_task("human_posture", h, qh, stiffness=10.0, weight=1.0)
    b.add_force_regularisation("forces", 1e-5)
    c = b.build()
    assert c.entity_names == ["jvrc1", "human", "pole"]
    assert c.contact_names[4:] == palms
    s = c.step([(qr, np.zeros(jvrc1.nv)), (qh, np.zeros(human.nv)), (qp, np.zeros(6))])
    assert s.status in ("Solved", "AlmostSolved") and not s.fallback
    a_pole = s.accelerations[2][:3]  # the pole's axes are the world's
    held = -s.wrenches[4:, :3].sum(axis=0)  # what the palms exert on the pole (N, world)
    assert np.allclose(held, POLE_MASS * (a_pole - np.array([0.0, 0.0, -9.81])), atol=1e-6)
    assert held[2] > 0.5 * POLE_MASS * 9.81  # they carry it


POLE_MASS = 2.0
POLE_URDF = f"""<robot name="pole">
  <link name="pole"><inertial><mass value="{POLE_MASS}"/><origin xyz="0 0 0"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.1"/></inertial></link>
</robot>"""


def _targets_system(model, pos, rot, rel):
    q = mrqp.neutral(model)
    c0 = mrqp.centerOfMass(model, model.createData(), q)
    b = mrqp.ControllerBuilder(DT)
    robot = b.add_robot("jvrc1", model)
    for name in ("L_ANKLE_P_S", "R_ANKLE_P_S"):
        b.add_contact(name, robot, name, half_extents=(0.1, 0.04), placement=SOLE, mu=0.7, generators=4)
    b.add_com_task("com", robot, c0, stiffness=20.0, weight=1e3)
    b.add_posture_task("posture", robot, q, stiffness=10.0, weight=1.0)
    handles = (
        b.add_frame_position_task("r_wrist", robot, "R_WRIST_Y_S", pos, stiffness=30.0, weight=10.0),
        b.add_frame_orientation_task("l_wrist", robot, "L_WRIST_Y_S", rot, stiffness=30.0, weight=10.0),
        b.add_relative_pose_task("wrists", robot, "R_WRIST_Y_S", robot, "L_WRIST_Y_S", rel, stiffness=30.0,
                                 weight=1.0),
        b.add_momentum_task("momentum", robot, gain=5.0, weight=0.1),
    )
    b.add_force_regularisation("forces", 1e-5)
    return b.build(), handles


def test_every_task_target_set_from_python_equals_the_target_given_at_build(jvrc1):
    d = jvrc1.createData()
    q = mrqp.neutral(jvrc1)
    mrqp.framesForwardKinematics(jvrc1, d, q)
    r = d.oMf[jvrc1.getFrameId("R_WRIST_Y_S")]
    l_ = d.oMf[jvrc1.getFrameId("L_WRIST_Y_S")]
    pos0, rot0, rel0 = r.translation, l_, l_.inverse() * r
    pos1 = pos0 + np.array([0.05, 0.0, 0.03])
    turn = mrqp.SE3(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))
    rot1 = mrqp.SE3(l_.rotation @ turn.rotation, l_.translation)
    rel1 = mrqp.SE3(rel0.rotation, rel0.translation + np.array([0.0, 0.02, 0.0]))

    def outs(c):
        return [(a.copy(), t.copy(), w.copy()) for a, t, w, *_ in run(c, jvrc1, ticks=3)]

    # Set after build to the other targets = built with them, to the bit.
    moved, (tp, to, tr, tm) = _targets_system(jvrc1, pos0, rot0, rel0)
    moved.set_frame_target(tp, mrqp.SE3(np.eye(3), pos1))
    moved.set_frame_target(to, rot1)
    moved.set_relative_pose_target(tr, rel1)
    built, _ = _targets_system(jvrc1, pos1, rot1, rel1)
    kept, _ = _targets_system(jvrc1, pos0, rot0, rel0)
    for (a1, t1, w1), (a2, t2, w2) in zip(outs(moved), outs(built)):
        assert np.array_equal(a1, a2) and np.array_equal(t1, t2) and np.array_equal(w1, w2)
    # Negative control: the targets move the robot (the kept controller differs).
    assert not np.array_equal(outs(kept)[0][0], outs(built)[0][0])

    # The momentum target: zero is the build's; another one changes the step; NaN raises.
    zero, (_, _, _, tm0) = _targets_system(jvrc1, pos0, rot0, rel0)
    zero.set_momentum_target(tm0, np.zeros(6), np.zeros(6))
    assert all(np.array_equal(x[0], y[0]) for x, y in zip(outs(zero), outs(kept)))
    push, (_, _, _, tm1) = _targets_system(jvrc1, pos0, rot0, rel0)
    push.set_momentum_target(tm1, np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    assert not np.array_equal(outs(push)[0][0], outs(kept)[0][0])
    with pytest.raises((ValueError, mrqp.MrqpError), match="momentum target"):
        push.set_momentum_target(tm1, np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="length 5, expected 6"):
        push.set_momentum_target(tm1, np.zeros(5))
    # Another kind of handle is refused by set_frame_target, naming the kinds it takes.
    with pytest.raises(TypeError, match="FramePositionTaskId"):
        push.set_frame_target(tm1, r)
    # A handle of another controller is refused with the Rust message.
    with pytest.raises(mrqp.MrqpError, match="was not made by this controller's builder"):
        kept.set_frame_target(tp, r)
