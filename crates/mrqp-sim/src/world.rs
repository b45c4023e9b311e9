//! A simulator-neutral description of a physical world (what a physics engine is built from), the commands
//! a controller sends each tick, and what an engine measures.
//!
//! Conventions: states and commands in Pinocchio's conventions (q: nq, v: nv; the free-flyer's velocity in
//! its local frame); wrenches `[f; n]` in world axes with the moment about the world origin (Pinocchio's
//! WORLD convention), N and N·m; lengths in m.

use std::sync::Arc;

use mrqp_dynamics::Model;
use mrqp_dynamics::spatial::Se3;

use crate::EntityState;

/// Proportional and derivative gains of one degree of freedom (N·m/rad and N·m·s/rad, or N/m and N·s/m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains {
    /// Stiffness `k_p`.
    pub kp: f64,
    /// Damping `k_d`.
    pub kd: f64,
}

/// The joint torque added to the PD's (the PD acts toward the reference).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedforward {
    /// None: the paper's joint position control, `τ = k_p (q_ref − q) + k_d (v_ref − v)`.
    None,
    /// The controller's torques (its [`EntityCommand::torque`]): torque control with a PD around the reference.
    Commanded,
    /// The engine's own bias forces `C(q, v) q̇ + g(q)` at the joint (gravity compensation): for controls that
    /// must not be helped by the controller's model.
    Bias,
}

/// Where the PD's reference comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceSource {
    /// The controller's accelerations integrated on the manifold from the initial state, at the physics
    /// rate: `q_ref(t_k + s) = q_ref,k ⊕ (v_ref,k s + ½ q̈ s²)`, `v_ref(t_k + s) = v_ref,k + q̈ s` (the
    /// paper's "integrated q̈_des", interpolated exactly between control ticks).
    Integrated,
    /// The initial posture, held (a passive, plain-PD robot).
    Held,
    /// The command's [`EntityCommand::reference`] (e.g. the motion capture), extrapolated with its velocity.
    Commanded,
}

/// How an entity is driven.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// Unactuated (an object): only gravity, contacts and welds move it.
    Passive,
    /// Its state is imposed from the command's reference every physics step (a mocap-driven body); the
    /// engine's forces on it are ignored.
    Kinematic,
    /// A motor on every joint except the free flyer: `τ = τ_ff + k_p (q_ref − q) + k_d (v_ref − v)`, clamped
    /// to the model's effort limits.
    Pd {
        /// Gains per velocity coordinate (nv; the free-flyer's six are ignored).
        gains: Vec<PdGains>,
        /// The feed-forward torque.
        feedforward: Feedforward,
        /// The reference.
        reference: ReferenceSource,
    },
}

/// A box sole: the only part of a foot that touches the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct SoleSpec {
    /// Name (e.g. `jvrc1/R_ANKLE_P_S`).
    pub name: String,
    /// The model frame carrying it.
    pub frame: String,
    /// `frame_from_sole`: the sole frame's origin is the centre of the bottom face, z its outward normal
    /// (pointing into the foot, i.e. up when standing).
    pub frame_from_sole: Se3,
    /// Half sizes along the sole frame's x and y (m).
    pub half_x: f64,
    /// Half size along y (m).
    pub half_y: f64,
}

/// One simulated entity.
#[derive(Clone, Debug)]
pub struct WorldEntity {
    /// Name (unique in the world).
    pub name: String,
    /// Its model (the same one the controller uses).
    pub model: Arc<Model>,
    /// Initial state.
    pub initial: EntityState,
    /// How it is driven.
    pub drive: Drive,
    /// Box soles touching the floor.
    pub soles: Vec<SoleSpec>,
    /// Give every link with mass a collision shape derived from the kinematic tree (so that a knee, a hand
    /// or a head touching the floor is seen), besides the soles.
    pub body_shapes: bool,
    /// Rotor inertia added to each velocity coordinate (nv, kg·m²; the free-flyer's ignored).
    pub armature: Vec<f64>,
    /// Viscous joint damping per velocity coordinate (nv, N·m·s/rad).
    pub damping: Vec<f64>,
}

/// A rigid attachment between two entities' frames (a grasp): when made, it holds their relative pose of
/// that instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Weld {
    /// Name (e.g. `robot_right_grip`).
    pub name: String,
    /// Entity and frame of side A (the hand).
    pub a: (String, String),
    /// Entity and frame of side B (the object).
    pub b: (String, String),
    /// Made from the start.
    pub active: bool,
}

/// What to simulate.
#[derive(Clone, Debug)]
pub struct World {
    /// The entities.
    pub entities: Vec<WorldEntity>,
    /// The attachments.
    pub welds: Vec<Weld>,
    /// Coulomb friction of the floor with the soles.
    pub friction: f64,
    /// Physics time step (s); the control period must be a whole multiple of it.
    pub timestep_s: f64,
}

/// The controller's command to one entity for one control period.
#[derive(Clone, Copy, Debug)]
pub struct EntityCommand<'a> {
    /// Generalized acceleration (nv).
    pub acceleration: &'a [f64],
    /// Generalized forces (nv; joint torques after the free flyer's six), or empty.
    pub torque: &'a [f64],
    /// A reference state `(q, v)` (nq, nv) for kinematic entities and [`ReferenceSource::Commanded`].
    pub reference: Option<(&'a [f64], &'a [f64])>,
}

/// A weld's measured wrench during the last control period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeldReading {
    /// Weld name.
    pub name: String,
    /// Made during the period.
    pub active: bool,
    /// The wrench side B receives through the weld, mean over the period's physics steps; world axes,
    /// moment about the world origin (N, N·m).
    pub wrench_on_b_world: [f64; 6],
}

/// A sole's measured floor contact during the last control period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoleReading {
    /// Sole name.
    pub name: String,
    /// Mean normal force (N).
    pub normal_force_n: f64,
    /// Smallest distance of the centre of pressure to the sole's edge over the period's physics steps (m,
    /// positive inside; `NaN` when the sole carried no force).
    pub cop_margin_m: f64,
    /// The sole frame's origin at the end of the period (world, m).
    pub position_world: [f64; 3],
}

/// What an engine measured in the last control period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measurements {
    /// Wall time of the period's physics steps (µs).
    pub physics_step_us: f64,
    /// Physics steps in the period.
    pub substeps: usize,
    /// One per weld of the world, in order.
    pub welds: Vec<WeldReading>,
    /// One per sole of the world (entity order, then sole order).
    pub soles: Vec<SoleReading>,
    /// Per entity: the number of its geometries other than soles that touched the floor during the period.
    pub other_floor_contacts: Vec<usize>,
}
