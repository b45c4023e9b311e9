//! [`StepOutput`]: what one [`Controller::step`](crate::Controller::step) decided, preallocated once.

use std::time::Duration;

use mrqp_dynamics::spatial::{Force, Se3, Vec3};
use mrqp_qp::SolveStatus;

/// Per-entity result of a step.
#[derive(Clone, Debug, PartialEq)]
pub struct EntityOutput {
    /// Entity name.
    pub name: String,
    /// Generalized acceleration `q̈` (nv; the entity's velocity convention).
    pub acceleration: Vec<f64>,
    /// `τ = M q̈ + b − Σ Jᵀ G λ` over every coordinate (nv; N·m or N), recomputed from the solution with
    /// `DynamicsRows::torques`. The unactuated entries are zero up to the solver's accuracy.
    pub torques: Vec<f64>,
}

/// Per-contact result of a step.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactOutput {
    /// Contact name.
    pub name: String,
    /// The force coefficients `λ` (points × coefficients per point).
    pub coefficients: Vec<f64>,
    /// Whether the contact was active at this step (inactive contacts carry zero force).
    pub active: bool,
    /// The contact points in the world at this step (m).
    pub points_world: Vec<Vec3>,
    /// The point forces the entity receives, world axes (N).
    pub point_forces_world: Vec<Vec3>,
    /// The wrench the entity receives, world axes, moment about the world origin (Pinocchio's WORLD
    /// convention; N, N·m).
    pub wrench_world: Force,
    /// The wrench side B receives (the other entity, or the environment), same convention: exactly
    /// `−wrench_world` (Newton's third law, by construction of the shared force block).
    pub reaction_world: Force,
    /// The wrench the entity receives in the contact frame, moment about the contact frame's origin.
    pub wrench_contact: Force,
    /// `world_from_frame` of the frame carrying the surface, at this step.
    pub frame_placement: Se3,
}

/// Per-collision-pair result of a step (world frame).
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionOutput {
    /// Pair name.
    pub name: String,
    /// Signed distance between the two geometries at the step's state (m; negative when penetrating).
    pub distance: f64,
    /// Witness point on geometry A (m).
    pub point_a: Vec3,
    /// Witness point on geometry B (m).
    pub point_b: Vec3,
    /// Unit normal from A to B.
    pub normal: Vec3,
    /// Whether the damper row was active (distance below the interaction distance).
    pub active: bool,
}

/// Wall time of each stage of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTimings {
    /// The first stage of a cascade (zero without one).
    pub first_stage: Duration,
    /// Input checks, `crba`, `nonlinear_effects`, `prepare_entity` for every entity.
    pub dynamics: Duration,
    /// Contact Jacobians and generator products, and every task and constraint row.
    pub rows: Duration,
    /// Assembly of the QP.
    pub assembly: Duration,
    /// The backend's solve.
    pub solve: Duration,
    /// Accelerations, torques and wrenches from the solution.
    pub output: Duration,
    /// The whole step.
    pub total: Duration,
}

/// The result of one step. Allocated by `build`, overwritten by every step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutput {
    /// The solver's status.
    pub status: SolveStatus,
    /// `true` when the solve failed and the outputs are the fallback command: zero accelerations, zero
    /// contact forces, torques `b` (gravity and velocity terms). Never NaN.
    pub fallback: bool,
    /// The QP objective `½ xᵀ H x + gᵀ x` (NaN on fallback).
    pub objective: f64,
    /// Solver iterations (with exact cones on the active set, summed over the step's solves).
    pub iterations: u32,
    /// Largest constraint violation of the QP solution (0 on fallback).
    pub primal_residual: f64,
    /// The decision vector `x` (the layout's `n`; zeros on fallback).
    pub x: Vec<f64>,
    /// Per entity, in the builder's order.
    pub entities: Vec<EntityOutput>,
    /// Per contact, in the builder's order.
    pub contacts: Vec<ContactOutput>,
    /// Per collision pair, in the builder's order.
    pub collisions: Vec<CollisionOutput>,
    /// Friction-cone residual of the exact cones ([`ContactKind::UnilateralSoc`](mrqp_contact::ContactKind)):
    /// `max(‖t‖ − μ λ_n, 0)` over the points of the active exact-cone contacts (N; `t`, `λ_n` the point
    /// force's tangential and normal parts in the contact frame); 0 without them and on fallback. With the
    /// active-set backend it is at most [`ExactConeSettings::tolerance`](crate::ExactConeSettings) unless the
    /// refinement ran out of rounds (ADR 0022).
    pub cone_residual: f64,
    /// Solves after the first in this step that refined the exact cones' cuts (0 without them, or when
    /// the cuts in place were enough).
    pub cone_rounds: u32,
    /// Each task's term `½ w ‖J x − r‖²` of the objective, in the builder's order (NaN on fallback).
    pub task_costs: Vec<TaskCost>,
    /// Stage timings.
    pub timings: StepTimings,
}

/// One task's term of the objective.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskCost {
    /// Task name.
    pub name: String,
    /// `½ w ‖J x − r‖²` at the solution.
    pub value: f64,
}
