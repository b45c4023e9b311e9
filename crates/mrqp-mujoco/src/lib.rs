//! MuJoCo behind [`mrqp_sim::Simulator`]: the independent check of the controller, under real contact
//! physics.
//!
//! The controller computes, every tick, accelerations and torques for every entity from the states MuJoCo
//! reports; MuJoCo then advances the world at its own step (1 ms by default) with those commands:
//!
//! - **the model** is generated from the project's own compiled models ([`mjcf`]): one MuJoCo body per
//!   moving link, the same inertias, axes and limits as the controller's; box soles where the controller's
//!   soles are; coarse derived shapes elsewhere, to see a fall; welds for grasps, made at the grasp event;
//! - **drives** ([`mrqp_sim::Drive`]): joint PD toward the integrated reference (the paper's position
//!   control), the controller's torques plus a PD (torque control), a held posture (a passive robot), a
//!   kinematic entity (the motion capture imposed), or nothing (the pole);
//! - **measurements** ([`mrqp_sim::Measurements`]): each weld's wrench on the object (from the weld's own
//!   constraint rows, `Jᵀ f` on the object's free joint), each sole's centre of pressure from MuJoCo's
//!   contact forces, and any other geometry touching the floor.
//!
//! MuJoCo is the library 3.17.0 that `cargo xtask models` installs (`MUJOCO_DYNAMIC_LINK_DIR`, see
//! `.cargo/config.toml`); [`MujocoSim::new`] checks the loaded version before anything else.

pub mod jvrc1;
pub mod mjcf;
mod raw;
mod sim;

pub use sim::{MUJOCO_VERSION, MujocoSim};

/// The version number of the MuJoCo library this process loaded (`mj_version`, e.g. 3017000 for 3.17.0).
pub fn library_version() -> i32 {
    raw::library_version()
}
