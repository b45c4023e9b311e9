//! The thin multi-robot QP controller of mrqp (ADR 0006).
//!
//! A [`ControllerBuilder`] describes the entities (name, model, actuation, torque limits), their contacts
//! with the environment (frame, surface points, friction cone), the tasks (CoM, posture, frame pose, force
//! regularisation and force rate), the constraints (dynamics rows with torque limits and contact kinematic rows, always;
//! joint-limit dampers on request) and the QP backend. [`ControllerBuilder::build`] checks every name
//! (an unknown entity or frame is a [`ControllerError`] naming it) and allocates every buffer.
//!
//! [`Controller::step`] takes the entities' states ([`EntityInput`], builder order) and returns a
//! [`StepOutput`]: per entity the accelerations and torques, per contact the coefficients, point forces and
//! wrench (world and contact frame), the solve status, objective and stage timings. The decision vector is
//! `x = [q̈_1 | … | q̈_n | λ_1 | … | λ_m]` (torques eliminated, recomputed from the solution; with
//! [`ControllerBuilder::torques_as_variables`] the actuated torques get their own blocks after the accelerations).
//!
//! ```text
//! min  Σ_tasks ½ w ‖J q̈ − r‖²_W + ½ ε ‖x‖²
//! s.t. M q̈ + b − Σ_c Jᵀ G λ_c ∈ {0} (unactuated) or [τ_min, τ_max] (actuated)
//!      J_c q̈ = −J̇_c v − K_d v_c − K_p e_c        (each contact frame held at its anchor)
//!      λ_c ≥ 0 (unilateral),  joint-limit, CoM-bound and collision dampers on q̈ (optional)
//! ```
//!
//! Failure policy: invalid input (wrong sizes, NaN, a non-unit quaternion) is a typed error; a failed solve
//! is a [`SolveStatus`] with the fallback command of [`StepOutput::fallback`] (zero accelerations and
//! forces, finite torques); nothing panics. With the active-set backend a step allocates nothing.

mod builder;
mod controller;
mod error;
mod output;

pub use builder::{
    BackendChoice, ContactGains, ControllerBuilder, EntityContactSpec, EntitySpec, EnvironmentContactSpec,
    TaskSpec,
};
pub use controller::{Controller, EntityInput, MAX_CONTACTS_PER_ENTITY, MAX_STAGE_ENTITIES};
pub use error::ControllerError;
pub use output::{CollisionOutput, ContactOutput, EntityOutput, StepOutput, StepTimings, TaskCost};

pub use mrqp_collision::Geometry;
pub use mrqp_qp::SolveStatus;
pub use mrqp_tasks::{DamperParams, Gains};
