//! Objectives and constraints of the multi-robot QP as linear rows over named variable blocks.
//!
//! * [`VariableLayout`]: the decision vector `x = [q̈_1 | … | q̈_n | τ … | λ_1 | … | λ_m]` and its offsets.
//! * Row storage ([`TaskRows`], [`ConstraintRows`], [`BoundRows`]), preallocated per task or constraint,
//!   as pieces over an explicit list of variable blocks so the assembly can exploit the block sparsity.
//!   Sign convention: a task's cost is `Σ_i weights_i (J x − r)_i²` with `J q̈ = ÿ* − J̇ v` (see [`rows`]).
//! * Tasks, each a [`Task`] (its rows, weights and gains, read and set the same way): [`PostureTask`], [`FramePositionTask`], [`FrameOrientationTask`], [`FramePoseTask`],
//!   [`RelativePoseTask`], [`ComTask`], [`MomentumTask`], [`MirroredHandTask`] (paper eqs. 8–12),
//!   [`ForceRegularisationTask`], [`HumanTorqueTask`].
//! * Constraints: [`DynamicsRows`] (eq. 4, with [`TorqueLimits`]), [`ContactKinematicRows`],
//!   [`JointLimitDamper`], [`ComBoundDamper`] (eq. 7), [`CollisionDamper`].
//!
//! Every per-tick `update` validates its inputs (sizes, finiteness) and returns a [`TaskError`] instead of
//! panicking, and allocates nothing. Tasks read an entity's kinematics from its `Data` after
//! [`prepare_entity`]; frames are LOCAL_WORLD_ALIGNED (world axes at the frame origin), SI units.
#![allow(non_snake_case)]

mod com;
mod common;
mod constraints;
mod dynamics;
mod error;
mod force;
mod frame;
mod kinematics;
mod layout;
mod mirror;
mod posture;
mod relative;
pub mod rows;
mod task;

pub use com::{ComTask, MomentumTask};
pub use common::{Axes, Gains};
pub use constraints::{
    CollisionDamper, ComBoundDamper, ContactKinematicRows, ContactSide, DamperParams, JointLimitDamper,
    SurfaceOther, SurfaceSide,
};
pub use dynamics::{ContactTerm, DynamicsRows, HumanTorqueTask, TorqueLimits};
pub use error::{TaskError, all_finite};
pub use force::ForceRegularisationTask;
pub use frame::{FrameOrientationTask, FramePoseTask, FramePositionTask, FrameTarget};
pub use kinematics::{EntityScratch, FrameState, prepare_entity};
pub use layout::{
    ContactId, ContactLayout, EntityId, EntityLayout, VariableBlock, VariableLayout, VariableLayoutBuilder,
};
pub use mirror::{HandMirror, MirroredHandTask, mirror_quaternion, mirror_rotation};
pub use posture::PostureTask;
pub use relative::RelativePoseTask;
pub use rows::{BlockRows, BoundRows, ConstraintRows, RowBlock, TaskRows};
pub use task::{Task, WeightsMut};
