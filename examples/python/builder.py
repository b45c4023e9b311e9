# %% [markdown]
# # A controller from Python calls
# `mrqp.ControllerBuilder` is the Rust `mrqp::ControllerBuilder`: entities from models, contacts on surfaces,
# tasks with weights and gains; every `add_*` returns a typed handle, `build()` checks every frame name and
# handle. Build and install: `cargo xtask python`; models: `cargo xtask models`.
# Run: `target/python-venv/bin/python examples/python/builder.py`.

# %%
import numpy as np

import mrqp

DT = 0.005  # s (200 Hz)

# %% JVRC-1 standing on its soles (the system of crates/mrqp/examples/standing.rs).
robot_model = mrqp.Model.load("jvrc1")
q = mrqp.neutral(robot_model)
v = np.zeros(robot_model.nv)
c0 = mrqp.centerOfMass(robot_model, robot_model.createData(), q)

b = mrqp.ControllerBuilder(DT)
robot = b.add_robot("jvrc1", robot_model)  # actuated but for the free flyer, torque limits from the URDF
# JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m x 0.08 m, centre in the ankle frame).
sole = mrqp.SE3(np.eye(3), np.array([0.0303, -0.0012, -0.1077]))
for foot in ("L_ANKLE_P_S", "R_ANKLE_P_S"):
    b.add_contact(foot, robot, foot, half_extents=(0.1, 0.04), placement=sole, mu=0.7, generators=4)
com = b.add_com_task("com", robot, c0 - np.array([0.0, 0.0, 0.02]), stiffness=20.0, weight=1e3)
b.add_posture_task("posture", robot, q, stiffness=10.0, weight=1.0)  # free flyer left out
b.add_force_regularisation("forces", 1e-5)
b.add_joint_limit_dampers(robot)
controller = b.build()
print(controller)

# %% Ten ticks, integrated kinematically: the CoM goes down 2 cm, the feet carry the weight.
for tick in range(10):
    step = controller.step([(q, v)])
    a = step.accelerations[0]
    print(tick, step.status, f"feet carry {step.wrenches[:, 2].sum():.1f} N")
    q = mrqp.integrate(robot_model, q, v * DT + 0.5 * a * DT * DT)
    v = v + a * DT
controller.set_com_target(com, c0 - np.array([0.0, 0.0, 0.04]))  # the handle, not a name

# %% The paper's three entities: JVRC-1, the generated human on its soles, a pole in the human's palms.
human_model, _ = mrqp.human(1.75, 70.0, "male")
pole_model = mrqp.Model.from_urdf_string("""<robot name="pole">
  <link name="pole"><inertial><mass value="2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.1"/></inertial></link>
</robot>""")
qr, qh = mrqp.neutral(robot_model), mrqp.neutral(human_model)
qh[0:3] = [1.0, 0.0, 1.0]  # the human's pelvis 1 m in front of the robot
hd = human_model.createData()
mrqp.framesForwardKinematics(human_model, hd, qh)
palms = ("RightPalm", "LeftPalm")
mid = sum(hd.oMf[human_model.getFrameId(p)].translation for p in palms) / 2
qp = np.concatenate([mid, [0.0, 0.0, 0.0, 1.0]])

b = mrqp.ControllerBuilder(DT)
r = b.add_robot("jvrc1", robot_model)
n = human_model.nv - 6
h = b.add_entity("human", human_model, [i >= 6 for i in range(human_model.nv)], [-1e3] * n, [1e3] * n)
p = b.add_object("pole", pole_model)
for foot in ("L_ANKLE_P_S", "R_ANKLE_P_S"):
    b.add_contact(foot, r, foot, half_extents=(0.1, 0.04), placement=sole)
for foot in ("RightSole", "LeftSole"):
    b.add_contact(foot, h, foot, half_extents=(0.1, 0.04))
for palm in palms:  # one shared force block each: the palm receives +f, the pole -f
    b.add_contact(palm, h, palm, max_force=500.0, other=p, other_frame="pole")
b.add_posture_task("robot_posture", r, qr, stiffness=10.0, weight=1.0)
b.add_posture_task("human_posture", h, qh, stiffness=10.0, weight=1.0)
b.add_force_regularisation("forces", 1e-5)
three = b.build()
step = three.step([(qr, np.zeros(robot_model.nv)), (qh, np.zeros(human_model.nv)), (qp, np.zeros(6))])
print(three.entity_names, step.status, "palms hold the pole with", -step.wrenches[4:, 2].sum(), "N")
