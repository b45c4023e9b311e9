//! Rigid-body dynamics of kinematic trees with a floating base, in Pinocchio's conventions.
//!
//! The equation of motion of a tree with configuration `q` (nq), velocity `v` (nv) and acceleration `v̇`:
//!
//! ```text
//! M(q) v̇ + b(q, v) = τ + Σ_c J_cᵀ(q) f_c
//! ```
//!
//! where `M` is the joint-space mass matrix ([`crba`]), `b = C(q, v) v + g(q)` the non-linear effects
//! ([`nonlinear_effects`]), `τ` the joint torques ([`rnea`] computes `τ` from `v̇`, [`aba`] the converse) and
//! `f_c` external wrenches through frame Jacobians ([`frame_jacobian`]).
//!
//! Usage follows Pinocchio's Model/Data split: a [`ModelSpec`] (editable) is compiled into an immutable
//! [`Model`]; a [`Data`] holds every buffer, allocated once by [`Data::new`]; each algorithm is a free
//! function over `(&Model, &mut Data, ...)` that validates its inputs (lengths, finiteness, unit quaternions),
//! returns a [`DynamicsError`] instead of panicking, and never allocates.
//!
//! Conventions (see `docs/conventions.md`): SI units; spatial vectors `[linear; angular]`; free-flyer
//! `q = [x, y, z, qx, qy, qz, qw]` with velocity in the base frame; gravity `(0, 0, -9.81)`.

mod aba;
mod centroidal;
mod check;
mod com;
mod configuration;
mod crba;
mod data;
mod error;
mod jacobian;
mod joint;
mod kinematics;
mod model;
mod names;
mod rnea;
#[cfg(feature = "testing")]
pub mod sample;
mod spec;

pub use aba::{aba, aba_with_external_forces};
pub use centroidal::{ccrba, centroidal_momentum_time_variation};
pub use com::{center_of_mass, jacobian_center_of_mass};
pub use configuration::{difference, integrate, neutral, normalize, random_configuration};
pub use crba::crba;
pub use data::Data;
pub use error::{DynamicsError, ModelError};
pub use jacobian::{
    ReferenceFrame, compute_joint_jacobians, frame_acceleration, frame_classical_acceleration,
    frame_jacobian, frame_velocity, joint_jacobian,
};
pub use joint::{Axis, JointType};
pub use kinematics::{
    forward_kinematics, forward_kinematics_acceleration, forward_kinematics_velocity, frame_placement,
    update_frame_placements,
};
pub use model::{Frame, FrameId, FrameKind, JointId, Model};
pub use names::{configuration_names, velocity_names};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea, rnea_with_external_forces};
pub use spec::{FrameSpec, InertialSpec, JointKind, JointLimits, JointSpec, LinkSpec, ModelSpec, RootJoint};

/// Re-exported spatial algebra.
pub use mrqp_spatial as spatial;
