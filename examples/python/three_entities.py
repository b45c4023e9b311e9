# %% [markdown]
# # The paper's three entities from Python calls
# JVRC-1, the generated human and a pole in one QP per tick (Otani et al.): each entity's feet on the ground,
# the human holding the pole, the robot's mirrored hands (eqs. 8-12) reaching for it, the
# robot's CoM kept over its feet (eq. 7), its hands kept away from the human's torso; its grips on the pole
# are built inactive, to be made when its hands reach the pole. Every grasp is one
# shared force block: the palm receives +f, the pole -f. Build and install: `cargo xtask python`; models:
# `cargo xtask models`. Run: `target/python-venv/bin/python examples/python/three_entities.py`.

# %%
import numpy as np

import mrqp

DT = 0.005  # s (200 Hz, the paper's rate)
robot_model = mrqp.Model.load("jvrc1")
human_model, _ = mrqp.human(1.75, 70.0, "male")
pole_model = mrqp.Model.from_urdf_string("""<robot name="pole">
  <link name="pole"><inertial><mass value="5"/><origin xyz="0 0 0"/>
    <inertia ixx="0.417" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.417"/></inertial></link>
</robot>""")  # 5 kg, 1 m long along y (a solid cylinder of radius 1.5 cm)

# %% First states: the human 1 m in front of the robot, facing it (yaw pi); the pole between its palms.
qr = mrqp.neutral(robot_model)
qh = mrqp.neutral(human_model)
qh[0:7] = [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
hd = human_model.createData()
mrqp.framesForwardKinematics(human_model, hd, qh)
palms = ("RightPalm", "LeftPalm")
palm_world = [hd.oMf[human_model.getFrameId(p)] for p in palms]
qp = np.concatenate([(palm_world[0].translation + palm_world[1].translation) / 2, [0.0, 0.0, 0.0, 1.0]])
states = [(qr, np.zeros(robot_model.nv)), (qh, np.zeros(human_model.nv)), (qp, np.zeros(6))]

# %% The controller, from calls: entities, contacts, tasks, dampers.
b = mrqp.ControllerBuilder(DT)
robot = b.add_robot("jvrc1", robot_model)
human = b.add_robot("human", human_model)  # actuated but for its free flyer: its torques are reconstructed
pole = b.add_object("pole", pole_model)  # moved only by the hands and gravity
# JVRC-1's soles: mc_rtc's jvrc_description surfaces (0.2 m x 0.08 m, centre in the ankle frame).
sole = mrqp.SE3(np.eye(3), np.array([0.0303, -0.0012, -0.1077]))
feet = [b.add_contact(f, robot, f, half_extents=(0.1, 0.04), placement=sole, mu=0.7, generators=4)
        for f in ("L_ANKLE_P_S", "R_ANKLE_P_S")]
for f in ("RightSole", "LeftSole"):
    b.add_contact(f, human, f, half_extents=(0.1, 0.04), kind="exact", mu=0.7)  # the exact friction cone
grip = [[0.03, 0.0, 0.0], [-0.015, 0.026, 0.0], [-0.015, -0.026, 0.0]]  # three points: a full wrench
for p in palms:  # the human holds the pole from the start
    b.add_contact(p, human, p, points=grip, kind="bilateral", max_force=2000.0, other=pole, other_frame="pole")
palm = mrqp.SE3(np.eye(3), np.array([0.0, 0.0, -0.09]))  # the palm 9 cm below the wrist (run/robot.rs)
hands, grips = [], []
for wrist in ("R_WRIST_Y_S", "L_WRIST_Y_S"):
    hands.append(b.add_mirrored_hand_task(wrist, robot, wrist, stiffness=50.0, weight=1e2))
    grips.append(b.add_contact(wrist + "_grip", robot, wrist, points=grip, placement=palm, kind="bilateral",
                               max_force=2000.0, other=pole, other_frame="pole", active=False))
c0 = mrqp.centerOfMass(robot_model, robot_model.createData(), qr)
b.add_com_task("robot_com", robot, c0, stiffness=20.0, weight=1e3)
b.add_posture_task("robot_posture", robot, qr, stiffness=10.0, weight=1.0)
b.add_posture_task("human_posture", human, qh, stiffness=100.0, weight=1e4, skip_free_flyer=False)
b.add_com_bound_damper(robot, feet, interaction=0.04, security=0.01, damping=0.0, damping_offset=0.05)
b.add_joint_limit_dampers(robot)
hand = b.add_collision_geometry(robot, "R_WRIST_Y_S", "right_palm", mrqp.Geometry.sphere(0.06, palm))
torso = b.add_collision_geometry(human, "T8", "torso", mrqp.Geometry.capsule(
    np.array([0.0, 0.0, -0.1]), np.array([0.0, 0.0, 0.15]), 0.12))
b.add_collision_avoidance("palm_torso", hand, torso, interaction=0.10, security=0.03, damping=0.0,
                          damping_offset=0.02)
b.add_force_regularisation("forces", 1e-5)
b.add_force_rate_regularisation("grasp_force_rate", grips, 1e-5 * 1.0 / DT)  # w_f tau / dt, tau = 1 s
b.contact_gains(100.0, 20.0)
controller = b.build()
print(controller)

# %% Twenty ticks integrated kinematically: the robot's hands mirror the human's (eqs. 8-10) towards the pole.
rd = robot_model.createData()
mrqp.framesForwardKinematics(robot_model, rd, qr)
robot_ref, human_ref = rd.oMi[1], hd.oMi[1]  # the reference frames: each one's pelvis (its root joint)
for task, p in zip(hands, palm_world):
    controller.set_mirrored_hand_inputs(task, robot_ref, human_ref.inverse() * p)
for tick in range(20):
    step = controller.step(states)
    assert step.status == "Solved" and not step.fallback, step.status
    on_pole = -step.wrenches[4:6, 2].sum()  # the vertical force of the human's grips on the pole (N)
    print(tick, step.status, f"the human's grips carry {on_pole:.1f} N of the pole's {5 * 9.81:.1f} N")
    states = [(mrqp.integrate(m, q, v * DT + 0.5 * a * DT * DT), v + a * DT)
              for m, (q, v), a in zip(controller.models, states, step.accelerations)]

# %% The grasp: once a hand has reached the pole, make its grip and begin the mirror's contact mode (eq. 11),
# as the scenario runner does (`mrqp.run_scenario("balance-assist")` runs the whole experiment):
#     controller.set_contact_active(grips[0], True); controller.begin_mirrored_hand_contact(hands[0])
