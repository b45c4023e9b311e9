"""The paper's three entities (JVRC-1, the generated human, the pole) built from `mrqp.ControllerBuilder` calls
alone step to the bit as the system the scenario runner builds (`mrqp_scenario::run::controller_builder`, its
one definition, reached through `Controller.from_scenario` on the same models and first states): feet contacts,
the shared grips on the pole (one force block each), the CoM bound damper (eq. 7), the mirrored hands (eqs.
8-12), the collision dampers, the force regularisation and force rate, for the single MRQP and the cascaded
QP-MRQP. The numbers come from the Rust side (`Controller._system_parts()`), never a second copy.
Negative controls: one changed weight gives other outputs; foreign handles and unknown frames raise the Rust
message."""

import numpy as np
import pytest

import mrqp

# Two numbers of the runner that are literals in crates/mrqp-scenario/src/run/system.rs (robot_part,
# human_grips), not public constants: the CoM bound damper's parameters and the grips' force bound (N). A
# change there makes the bit-equality below fail, which is what it is for.
COM_DAMPER = dict(interaction=0.04, security=0.01, damping=0.0, damping_offset=0.05)
GRIP_MAX_FORCE = 2000.0


@pytest.fixture(params=[("single", "linearised"), ("cascaded", "linearised"),
                                        ("single", "exact")], ids=lambda p: "-".join(p))
def reference(request):
    """The runner's controller of balance-assist for each reconstruction method, and with the feet's exact
    friction cones; a new one for each test (a controller keeps its contacts' state and warm start)."""
    method, friction = request.param
    return mrqp.Controller.from_scenario("balance-assist", method=method, contacts={"friction": friction})


def human_part(b, human, parts, q_human0, t):
    """The human's tracking part (the runner's `human_part`): posture, soles, palm poses."""
    posture = b.add_posture_task(
        "human_posture", human, q_human0, stiffness=t["human_stiffness"], weight=t["human_weight"],
        skip_free_flyer=False,
    )
    for sole, name in zip(("RightSole", "LeftSole"), ("human_right_foot", "human_left_foot")):
        s = parts["human_soles"][sole]
        b.add_contact(name, human, sole, points=s["points"], placement=s["placement"], mu=parts["mu"],
                      kind=t["friction"])
    palms = [
        b.add_frame_pose_task(name, human, palm, mrqp.SE3.Identity(), stiffness=t["human_stiffness"],
                              weight=t["human_weight"])
        for palm, name in zip(parts["human_palms"], ("human_right_hand", "human_left_hand"))
    ]
    return posture, palms


def human_grips(b, human, pole, parts):
    """The human's grips on the pole, held from the start: one shared force block each."""
    g = parts["grip"]
    return [
        b.add_contact(name, human, palm, points=g["points"], placement=g["placement"], kind="bilateral",
                      max_force=GRIP_MAX_FORCE, other=pole, other_frame=parts["pole"])
        for palm, name in zip(parts["human_palms"], ("human_right_grip", "human_left_grip"))
    ]


def three_entities(ref, com_weight=None, palm_frame=None):
    """The runner's system from Python calls, on the reference's models, first states and parts."""
    parts = ref._system_parts()
    t = parts["tuning"]
    robot_model, human_model, pole_model = ref.models
    q_robot, q_human0 = parts["q_robot"], ref.initial_states()[1][0]
    b = mrqp.ControllerBuilder(ref.dt)
    robot = b.add_robot(parts["robot"], robot_model)
    human = b.add_robot(parts["human"], human_model)
    pole = b.add_object(parts["pole"], pole_model)
    # The robot: CoM at its standing CoM, posture, joint-limit dampers, feet, CoM bound damper, hands, grips.
    c0 = mrqp.centerOfMass(robot_model, robot_model.createData(), np.array(q_robot))
    com = b.add_com_task("robot_com", robot, c0, stiffness=t["robot_com_stiffness"],
                         weight=t["robot_com_weight"] if com_weight is None else com_weight)
    b.add_posture_task("robot_posture", robot, np.array(q_robot), stiffness=t["robot_posture_stiffness"],
                       weight=t["robot_posture_weight"])
    b.add_joint_limit_dampers(robot)
    feet = []
    for frame, name in zip(parts["robot_feet"], ("robot_left_foot", "robot_right_foot")):
        s = parts["robot_feet"][frame]
        feet.append(b.add_contact(name, robot, frame, points=s["points"], placement=s["placement"],
                                  mu=parts["mu"], kind=t["friction"]))
    damper = b.add_com_bound_damper(robot, feet, **COM_DAMPER)
    hands, grips = [], []
    g = parts["grip"]
    for i, (hand, grip) in enumerate((("robot_right_hand", "robot_right_grip"),
                                      ("robot_left_hand", "robot_left_grip"))):
        palm = parts["robot_palms"][i] if palm_frame is None or i else palm_frame
        hands.append(b.add_mirrored_hand_task(hand, robot, palm, stiffness=t["robot_hand_stiffness"],
                                              weight=t["robot_hand_weight"], position_only=True))
        grips.append(b.add_contact(grip, robot, palm, points=g["points"], placement=g["placement"],
                                   kind="bilateral", max_force=GRIP_MAX_FORCE, other=pole,
                                   other_frame=parts["pole"], active=False))
    # The human, its grips, the collision geometry (every robot part against every human part).
    posture, palms = human_part(b, human, parts, q_human0, t)
    held = human_grips(b, human, pole, parts)
    mine, theirs = [], []
    for on_robot, frame, name, geometry in parts["collision_parts"]:
        gid = b.add_collision_geometry(robot if on_robot else human, frame, name, geometry)
        (mine if on_robot else theirs).append((name, gid))
    for r, gr in mine:
        for h, gh in theirs:
            b.add_collision_avoidance(f"{r}_{h}", gr, gh, **parts["collision_damper"])
    stage_posture, stage_palms = None, None
    if parts["method"] == "cascaded":
        # The first stage: the mocap tracked on the human holding the pole, kinematics only.
        stage = mrqp.ControllerBuilder(ref.dt)
        stage.kinematic_only()
        stage_human = stage.add_robot(parts["human"], human_model)
        stage_posture, stage_palms = human_part(stage, stage_human, parts, q_human0, t)
        stage_pole = stage.add_object(parts["pole"], pole_model)
        human_grips(stage, stage_human, stage_pole, parts)
        stage.contact_gains(t["contact_stiffness"], t["contact_damping"])
        b.cascade(human, stage)
    # Common: force regularisation, contact gains, the grasps' force rate (w = w_f tau / dt).
    b.add_force_regularisation("forces", t["force_regularisation"])
    b.contact_gains(t["contact_stiffness"], t["contact_damping"])
    tau = t["grasp_force_time_constant_s"]
    if tau > 0:
        b.add_force_rate_regularisation("grasp_force_rate", grips + held,
                                        t["force_regularisation"] * tau / ref.dt)
    handles = dict(com=com, hands=hands, grips=grips, posture=posture, palms=palms, damper=damper,
                   stage_posture=stage_posture, stage_palms=stage_palms)
    return b, handles


def handles_of(ref):
    """The runner's handles the loop drives, as `three_entities` returns them."""
    return dict(hands=ref.robot_hands, grips=ref.robot_grips, palms=ref.human_palms,
                stage_palms=ref.stage_human_palms)


def run(c, states, h, ticks=6):
    """`ticks` steps integrated kinematically, driven as the runner drives them: the human's palm targets at
    their first placements (in the first stage too), the mirrored hands' inputs, the robot's grips made and
    the hands' contact mode begun at tick 2; every output copied."""
    models = c.models
    states = [(q.copy(), v.copy()) for q, v in states]
    human = models[1]
    data = human.createData()
    mrqp.framesForwardKinematics(human, data, states[1][0])
    for palms in (h["palms"], h["stage_palms"]):
        for task, frame in zip(palms or (), ("RightPalm", "LeftPalm")):
            c.set_frame_target(task, data.oMf[human.getFrameId(frame)])
    hands, grips = h["hands"], h["grips"]
    for i, h in enumerate(hands):
        c.set_mirrored_hand_inputs(h, mrqp.SE3.Identity(),
                                   mrqp.SE3(np.eye(3), np.array([0.35, 0.2 - 0.4 * i, 0.9])))
    outs = []
    for tick in range(ticks):
        if tick == 2:
            for g, hand in zip(grips, hands):  # the grasp, as the runner makes it
                c.set_contact_active(g, True)
                c.begin_mirrored_hand_contact(hand)
        s = c.step(states)
        outs.append(([a.copy() for a in s.accelerations], [t.copy() for t in s.torques], s.wrenches.copy(),
                     s.objective, s.iterations, s.status, s.fallback))
        states = [(mrqp.integrate(m, q, v * c.dt + 0.5 * a * c.dt**2), v + a * c.dt)
                  for m, (q, v), a in zip(models, states, outs[-1][0])]
    return outs


def same(a, b):
    """Every output equal to the bit."""
    for (a1, t1, w1, o1, i1, s1, f1), (a2, t2, w2, o2, i2, s2, f2) in zip(a, b):
        if not (all(np.array_equal(x, y) for x, y in zip(a1, a2))
                and all(np.array_equal(x, y) for x, y in zip(t1, t2))
                and np.array_equal(w1, w2) and (o1 == o2 or (np.isnan(o1) and np.isnan(o2)))
                and i1 == i2 and s1 == s2 and f1 == f2):
            return False
    return True


def test_the_three_entities_from_python_calls_step_as_the_runner_s_to_the_bit(reference):
    b, h = three_entities(reference)
    c = b.build()
    assert c.entity_names == reference.entity_names == ["jvrc1", "human", "pole"]
    assert c.contact_names == reference.contact_names
    assert c.task_names == reference.task_names
    states = reference.initial_states()
    ours = run(c, states, h)
    theirs = run(reference, states, handles_of(reference))
    assert all(o[5] in ("Solved", "AlmostSolved") and not o[6] for o in ours)
    assert same(ours, theirs)
    # The grips are shared force blocks: the pole receives the opposite of what the palms receive, and with
    # gravity that is its momentum rate (m a = Σ f + m g; at the first tick the pole is at rest in world axes,
    # so its first three acceleration coordinates are its CoM's acceleration in the world).
    accel, _, wrenches, *_ = ours[0]
    held = [c.contact_names.index(n) for n in ("robot_right_grip", "robot_left_grip",
                                                "human_right_grip", "human_left_grip")]
    on_pole = -wrenches[held, :3].sum(axis=0)
    mass = reference.models[2].total_mass()
    assert np.allclose(on_pole + mass * np.array([0.0, 0.0, -9.81]), mass * accel[2][:3], atol=1e-5)
    # The CoM bound damper sees the robot's CoM inside its feet's support.
    d = c.com_bound_distances(h["damper"])
    assert np.all(d[np.isfinite(d)] > 0.0)


def test_one_changed_weight_gives_other_outputs(reference):
    """Negative control: the comparison above can fail."""
    b, h = three_entities(reference, com_weight=reference._system_parts()["tuning"]["robot_com_weight"] * 2)
    states = reference.initial_states()
    ours = run(b.build(), states, h, ticks=2)
    theirs = run(reference, states, handles_of(reference), ticks=2)
    assert not same(ours, theirs)


def test_a_changed_weight_on_the_built_controller_gives_other_outputs_and_back(reference):
    """set_task_weight reaches the task (negative control of the handle path): doubling the CoM weight
    changes the outputs, restoring it gives the reference's again."""
    b, h = three_entities(reference)
    c1, c2 = b.build(), b.build()
    states = reference.initial_states()
    w = reference._system_parts()["tuning"]["robot_com_weight"]
    c2.set_task_weight(h["com"], 2 * w)
    assert not same(run(c1, states, h, ticks=1), run(c2, states, h, ticks=1))
    c3, c4 = b.build(), b.build()
    c3.set_task_weight(h["com"], w)
    assert same(run(c3, states, h, ticks=1), run(c4, states, h, ticks=1))
    with pytest.raises(TypeError, match="task handle"):
        c3.set_task_weight(h["grips"][0], 1.0)


def test_the_cascade_s_first_stage_is_reached_through_its_builder_s_handles(reference):
    if reference._system_parts()["method"] != "cascaded":
        pytest.skip("the single MRQP has no first stage")
    b, h = three_entities(reference)
    c, c_moved = b.build(), b.build()
    states = reference.initial_states()
    q = states[1][0].copy()
    q[7] += 0.2  # one joint's target moved in the first stage's posture task
    c_moved.set_posture_target(h["stage_posture"], q)
    a = run(c, states, h, ticks=1)
    moved = run(c_moved, states, h, ticks=1)
    assert not same(a, moved)  # the stage's target reaches the human's imposed accelerations


def test_foreign_handles_and_unknown_frames_raise_the_rust_message(reference):
    b, h = three_entities(reference)
    c = b.build()
    with pytest.raises(mrqp.MrqpError, match="was not made by this controller's builder"):
        c.set_contact_active(reference.robot_grips[0], True)
    with pytest.raises(mrqp.MrqpError, match="was not made by this controller's builder"):
        reference.set_com_target(h["com"], np.zeros(3))
    bad, _ = three_entities(reference, palm_frame="r_plam")
    with pytest.raises(mrqp.MrqpError, match="entity 'jvrc1' has no frame 'r_plam'"):
        bad.build()


def test_contact_kinds_and_settings(reference):
    """The exact cone, the other backend, torques as variables and a diagonal regularisation build and
    solve the same system; wrong kinds and backends raise, naming the choices."""
    b, h = three_entities(reference)
    b.torques_as_variables()
    c = b.build()
    states = reference.initial_states()
    a = run(c, states, h, ticks=1)
    ref = run(reference, states, handles_of(reference), ticks=1)
    # Torques as variables: the same optimum, another QP (solved to the active set's accuracy on each form:
    # their accelerations agree to 1e-5 rad/s² and m/s²).
    assert a[0][5] in ("Solved", "AlmostSolved") and not a[0][6]
    assert np.allclose(a[0][0][0], ref[0][0][0], atol=1e-5)
    b2, h2 = three_entities(reference)
    b2.backend("clarabel")
    b2.diagonal_regularisation(1e-9)
    cl = run(b2.build(), states, h2, ticks=1)
    assert cl[0][5] in ("Solved", "AlmostSolved") and not cl[0][6]
    # The interior point's default tolerances (1e-8 relative gaps) against the active set's exact optimum.
    assert np.allclose(cl[0][0][0], ref[0][0][0], atol=1e-3)
    with pytest.raises(ValueError, match="'active_set', 'clarabel'"):
        b2.backend("osqp")
    e = mrqp.ControllerBuilder(0.005)
    robot = e.add_robot("jvrc1", reference.models[0])
    with pytest.raises(ValueError, match="'linearised', 'exact', 'bilateral'"):
        e.add_contact("foot", robot, "L_ANKLE_P_S", kind="pyramid")
    with pytest.raises(ValueError, match="needs max_force"):
        e.add_contact("foot", robot, "L_ANKLE_P_S", kind="bilateral")
    with pytest.raises(ValueError, match="max_force is for kind='bilateral'"):
        e.add_contact("foot", robot, "L_ANKLE_P_S", kind="exact", max_force=10.0)
    with pytest.raises(mrqp.MrqpError):
        e.add_contact("foot", robot, "L_ANKLE_P_S", kind="exact", mu=-1.0)
    with pytest.raises(mrqp.MrqpError):
        mrqp.Geometry.sphere(-0.1)
    assert repr(mrqp.Geometry.sphere(0.1)).startswith("Geometry(")
