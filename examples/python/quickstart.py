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
