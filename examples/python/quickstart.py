# %% [markdown]
# # mrqp from Python: a quickstart
# Build and install: `cargo xtask python` (or `pip install crates/mrqp-py`); models: `cargo xtask models`.

# %%
import numpy as np

import mrqp

# %% Models and dynamics, in Pinocchio's names: JVRC-1 from the model cache, on a free flyer.
model = mrqp.Model.load("jvrc1")
data = model.createData()
mrqp.seed(0)
q = mrqp.randomConfiguration(model)  # (nq,) = [x, y, z, qx, qy, qz, qw, joint angles (rad)]
v = np.zeros(model.nv)  # (nv,), the free flyer's velocity in its local frame
a = np.zeros(model.nv)
tau = mrqp.rnea(model, data, q, v, a)  # (nv,): gravity torques (N·m) and base wrench (N, N·m)
M = mrqp.crba(model, data, q)  # (nv, nv), full and symmetric
wrist = model.getFrameId("L_WRIST_Y_S")
J = mrqp.computeFrameJacobian(model, data, q, wrist, mrqp.LOCAL_WORLD_ALIGNED)  # (6, nv), [linear; angular]
com = mrqp.centerOfMass(model, data, q)  # (3,), m, world
print(model, tau[:6], com)

# %% The generated human (de Leva 1996): a model and its URDF text (load it in Pinocchio to compare).
human, urdf = mrqp.human(1.75, 70.0, "male")
print(human, human.total_mass(), "kg")

# %% A scenario file with overrides (kinematic integrator): summary dict, log, plots.
run = mrqp.run_scenario("pole-placement", duration_s=1.0)
print(run["completed"], run["summary"]["ticks"], run["plots"][:2])
print(run["replay"])  # replay.html: open it in a browser

# %% Motion capture: any take (MVNX v3/v4, BVH) in MVN's world (Z up, m, s), then on the generated human.
take = mrqp.read_take(f"{mrqp.repository_root()}/fixtures/mocap/balance-assist.mvnx")
print(take, take.positions.shape, take.orientations.shape)  # (T, 23, 3) m, (T, 23, 4) [qx, qy, qz, qw]
angles = take.joint_angles()  # (T, 22, 3) degrees, MVN's jointAngle; rows: take.joint_names
traj = mrqp.retarget(take, rate_hz=200.0, height_m=1.75)  # the shipped takes are of a 1.75 m subject
print(traj, traj.t.shape, traj.q.shape, traj.v.shape)  # (T,), (T, 73), (T, 72); traj.model, traj.urdf

# %% The controller the scenario runs (JVRC-1, the human and the pole in one QP), stepped from Python.
c = mrqp.Controller.from_scenario("balance-assist")
states = c.initial_states()  # one (q, v) pair per entity: c.entity_names
c.set_com_target(c.robot_com, np.array([0.0, 0.0, 0.75]))  # a typed handle, not a name
step = c.step(states)
print(step.status, step.objective, step.accelerations[0].shape, step.wrenches.shape)  # wrenches: [f; n], world
print(dict(zip(c.timing_names, step.timings_us)))  # µs per stage; the arrays are overwritten by the next step
