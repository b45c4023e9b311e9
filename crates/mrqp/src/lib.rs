//! The thin multi-robot QP controller of mrqp (ADR 0006).
//!
//! A [`ControllerBuilder`] describes the entities (name, model, actuation, torque limits), their contacts
//! with the environment (frame, surface points, friction cone), the tasks (CoM, posture, frame pose, force
//! regularisation and force rate), the constraints (dynamics rows with torque limits and contact kinematic rows, always;
//! joint-limit dampers on request) and the QP backend, as plain data. Each `add_*` returns a typed handle
//! ([`EntityId`], [`ContactId`], [`TaskId<T>`](TaskId), ...) that the other items and the [`Controller`]
//! take back: `controller.task_mut(com)?` is the `&mut ComTask` itself, never a lookup by name that can
//! miss. [`ControllerBuilder::build`] checks every frame name, handle and setting (each error names what is
//! wrong) and allocates every buffer. Every task is a [`Task`]: its weight, per-row weights and gains are
//! read and set the same way. See ADR 0013 and `examples/`.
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
mod handle;
mod load;
mod output;
mod spec;

pub use builder::ControllerBuilder;
pub use controller::{
    CONE_CUTS_PER_POINT, Controller, EntityInput, ExactConeSettings, MAX_CONTACTS_PER_ENTITY,
    MAX_STAGE_ENTITIES, REFINABLE_CUTS, TaskAccess, TaskKind, WrongCut,
};
pub use error::ControllerError;
pub use handle::{CollisionPairId, ComDamperId, ContactId, EntityId, GeometryId, TaskId};
pub use load::{LoadError, frame_world_placement, human_model, load_robot, load_urdf};
pub use output::{CollisionOutput, ContactOutput, EntityOutput, StepOutput, StepTimings, TaskCost};
pub use spec::{BackendChoice, ContactGains, ContactSpec, EntitySpec, TaskKindSpec, TaskSpec};

pub use mrqp_collision::Geometry;
pub use mrqp_contact::{ContactKind, ContactSurface};
pub use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3};
pub use mrqp_dynamics::{Data, JointType, Model};
pub use mrqp_qp::{ActiveSetSettings, ClarabelSettings, SolveStatus};
pub use mrqp_tasks::{
    ComTask, DamperParams, ForceRegularisationTask, FrameOrientationTask, FramePoseTask, FramePositionTask,
    FrameTarget, Gains, HumanTorqueTask, MirroredHandTask, MomentumTask, PostureTask, RelativePoseTask, Task,
    TorqueLimits,
};

/// The rigid-body dynamics the controller uses (models, algorithms), for building models in place.
pub use mrqp_dynamics as dynamics;
/// Spatial algebra (`Se3`, `Motion`, `Force`, `Vec3`, ...).
pub use mrqp_dynamics::spatial;
/// The generated human (parameters, segments, standing configuration, contact surfaces).
pub use mrqp_human as human;
/// The robot model cache (`cargo xtask models`).
pub use mrqp_models as models;
