//! [`ControllerBuilder`]: the description of a controller (entities, contacts, tasks, constraints,
//! backend), validated and preallocated by [`ControllerBuilder::build`].

use std::sync::Arc;

use mrqp_collision::Geometry;
use mrqp_contact::{ContactKind, ContactSurface};
use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::{JointType, Model};
use mrqp_qp::{ActiveSetSettings, ClarabelSettings};
use mrqp_tasks::{DamperParams, Gains, TorqueLimits};

use crate::controller::Controller;
use crate::controller::collision::{AvoidanceSpec, GeometrySpec};
use crate::error::ControllerError;

/// One entity of the controller: a robot, the human, an object.
#[derive(Clone, Debug)]
pub struct EntitySpec {
    /// Unique name.
    pub name: String,
    /// The entity's model (shared, immutable).
    pub model: Arc<Model>,
    /// For each velocity coordinate, whether it is actuated (length nv).
    pub actuated: Vec<bool>,
    /// Torque limits of the actuated coordinates (one per actuated coordinate, in coordinate order).
    pub torque_limits: TorqueLimits,
}

impl EntitySpec {
    /// An entity with an explicit actuation mask and torque limits.
    pub fn new(
        name: impl Into<String>,
        model: Arc<Model>,
        actuated: Vec<bool>,
        torque_limits: TorqueLimits,
    ) -> Self {
        EntitySpec {
            name: name.into(),
            model,
            actuated,
            torque_limits,
        }
    }

    /// A robot: every coordinate actuated except a free-flyer's six, with the symmetric effort limits of
    /// its model (`±effort_limit`).
    pub fn robot(name: impl Into<String>, model: Arc<Model>) -> Self {
        let ff = model.njoints > 1 && model.joints[1] == JointType::FreeFlyer;
        let actuated: Vec<bool> = (0..model.nv).map(|k| !(ff && k < 6)).collect();
        let idx: Vec<usize> = (0..model.nv).filter(|&k| actuated[k]).collect();
        let torque_limits = TorqueLimits::symmetric(&model.effort_limit, &idx);
        EntitySpec::new(name, model, actuated, torque_limits)
    }

    /// An unactuated object (the pole): no coordinate actuated, moved only by its contacts and gravity.
    pub fn object(name: impl Into<String>, model: Arc<Model>) -> Self {
        let actuated = vec![false; model.nv];
        EntitySpec::new(
            name,
            model,
            actuated,
            TorqueLimits {
                lower: Vec::new(),
                upper: Vec::new(),
            },
        )
    }
}

/// A contact of an entity's frame with the fixed environment (a foot on the ground).
///
/// The surface's points and contact frame are given in the frame `frame` of the entity's model
/// (`mrqp_contact` conventions: the contact normal, the surface's z axis, points into the link). The
/// kinematic rows hold the frame at an anchor placement: its placement at the first step, or the one set by
/// [`Controller::set_contact_anchor`].
#[derive(Clone, Debug)]
pub struct EnvironmentContactSpec {
    /// Unique contact name.
    pub name: String,
    /// The entity carrying the surface.
    pub entity: String,
    /// The frame of the entity's model the surface is attached to.
    pub frame: String,
    /// Contact points and contact frame, in `frame`.
    pub surface: ContactSurface,
    /// Unilateral friction cone or bilateral grasp.
    pub kind: ContactKind,
    /// Whether the contact is active at the first step (see [`Controller::set_contact_active`]).
    pub active: bool,
}

impl EnvironmentContactSpec {
    /// A contact named `name` of `entity`'s frame `frame` with the environment.
    pub fn new(
        name: impl Into<String>,
        entity: impl Into<String>,
        frame: impl Into<String>,
        surface: ContactSurface,
        kind: ContactKind,
    ) -> Self {
        EnvironmentContactSpec {
            name: name.into(),
            entity: entity.into(),
            frame: frame.into(),
            surface,
            kind,
            active: true,
        }
    }

    /// The same contact, inactive until [`Controller::set_contact_active`] makes it.
    pub fn initially_inactive(mut self) -> Self {
        self.active = false;
        self
    }
}

/// A contact between a frame of one entity (side A, carrying the surface) and a frame of another entity
/// (side B): a hand on the pole. One force block is shared: A receives `+G λ` at the surface points, B
/// receives `−G λ` at the same points (Newton's third law by construction).
///
/// The surface's points and contact frame are given in `frame` (side A). The kinematic rows hold
/// `frame_b_from_frame_a` at its anchor: the relative placement at the step where the contact becomes
/// active (so making a grasp never jerks the hand).
#[derive(Clone, Debug)]
pub struct EntityContactSpec {
    /// Unique contact name.
    pub name: String,
    /// Side A: the entity carrying the surface.
    pub entity: String,
    /// The frame of side A the surface is attached to.
    pub frame: String,
    /// Side B: the other entity.
    pub other_entity: String,
    /// The frame of side B the contact is held relative to.
    pub other_frame: String,
    /// Contact points and contact frame, in `frame`.
    pub surface: ContactSurface,
    /// Unilateral friction cone or bilateral grasp.
    pub kind: ContactKind,
    /// Whether the contact is active at the first step.
    pub active: bool,
}

impl EntityContactSpec {
    /// A contact named `name` of `entity`'s frame `frame` with `other_entity`'s frame `other_frame`.
    pub fn new(
        name: impl Into<String>,
        entity: impl Into<String>,
        frame: impl Into<String>,
        other_entity: impl Into<String>,
        other_frame: impl Into<String>,
        surface: ContactSurface,
        kind: ContactKind,
    ) -> Self {
        EntityContactSpec {
            name: name.into(),
            entity: entity.into(),
            frame: frame.into(),
            other_entity: other_entity.into(),
            other_frame: other_frame.into(),
            surface,
            kind,
            active: true,
        }
    }

    /// The same contact, inactive until [`Controller::set_contact_active`] makes it.
    pub fn initially_inactive(mut self) -> Self {
        self.active = false;
        self
    }
}

/// Either kind of contact, in the builder's order.
#[derive(Clone, Debug)]
pub(crate) enum ContactSpec {
    Environment(EnvironmentContactSpec),
    Entity(EntityContactSpec),
}

impl ContactSpec {
    pub(crate) fn name(&self) -> &str {
        match self {
            ContactSpec::Environment(c) => &c.name,
            ContactSpec::Entity(c) => &c.name,
        }
    }
    pub(crate) fn entity(&self) -> &str {
        match self {
            ContactSpec::Environment(c) => &c.entity,
            ContactSpec::Entity(c) => &c.entity,
        }
    }
    pub(crate) fn frame(&self) -> &str {
        match self {
            ContactSpec::Environment(c) => &c.frame,
            ContactSpec::Entity(c) => &c.frame,
        }
    }
    pub(crate) fn surface(&self) -> &ContactSurface {
        match self {
            ContactSpec::Environment(c) => &c.surface,
            ContactSpec::Entity(c) => &c.surface,
        }
    }
    pub(crate) fn kind(&self) -> &ContactKind {
        match self {
            ContactSpec::Environment(c) => &c.kind,
            ContactSpec::Entity(c) => &c.kind,
        }
    }
    pub(crate) fn active(&self) -> bool {
        match self {
            ContactSpec::Environment(c) => c.active,
            ContactSpec::Entity(c) => c.active,
        }
    }
}

/// A task of the controller's cost.
#[derive(Clone, Debug)]
pub enum TaskSpec {
    /// Centre of mass of `entity` towards `target` (world, m).
    Com {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Target (m).
        target: Vec3,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Joint-space posture of `entity` towards `target` (nq).
    Posture {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Target configuration (nq).
        target: Vec<f64>,
        /// Leave out the free-flyer coordinates.
        skip_free_flyer: bool,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Pose of frame `frame` of `entity` towards `target` (world).
    FramePose {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Frame name.
        frame: String,
        /// Target placement `world_from_frame`.
        target: Se3,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Position of frame `frame` of `entity` towards `target` (world, m).
    FramePosition {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Frame name.
        frame: String,
        /// Target position (m).
        target: Vec3,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Orientation of frame `frame` of `entity` towards `target` (world from frame; 3 rows, the position is
    /// free).
    FrameOrientation {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Frame name.
        frame: String,
        /// Target rotation, world from frame.
        target: Mat3,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Pose of frame `a.1` of entity `a.0` relative to frame `b.1` of entity `b.0` (6 rows over both
    /// acceleration blocks, or one when they are the same entity), target `b_from_a`.
    RelativePose {
        /// Task name.
        name: String,
        /// (entity, frame) of side A.
        a: (String, String),
        /// (entity, frame) of side B.
        b: (String, String),
        /// Target placement of A's frame in B's frame.
        target: Se3,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// Centroidal momentum `h = A_G v` of `entity` towards `h* = 0` (`A_G q̈ = −Ȧ_G v − K h`, 6 rows;
    /// kg·m/s and kg·m²/s about the CoM); set another target with [`Controller::momentum_task_mut`].
    Momentum {
        /// Task name.
        name: String,
        /// Entity.
        entity: String,
        /// Gain `K` (1/s).
        gain: f64,
        /// Weight.
        weight: f64,
    },
    /// The mirrored hand of the paper (eqs. 8–12) on the robot hand frame `frame` of `entity`; its inputs
    /// (robot reference frame, human hand in the human reference frame) are set every tick with
    /// [`Controller::mirrored_hand_task_mut`].
    MirroredHand {
        /// Task name.
        name: String,
        /// The robot entity.
        entity: String,
        /// The robot hand frame.
        frame: String,
        /// Track the position only (`true`) or the full pose.
        position_only: bool,
        /// PD gains.
        gains: Gains,
        /// Weight.
        weight: f64,
    },
    /// `w ‖τ_actuated(x)‖²`: the simulated human's joint torques, so the robot takes load off them.
    JointTorque {
        /// Task name.
        name: String,
        /// Entity (the human).
        entity: String,
        /// Weight (1/(N·m)²).
        weight: f64,
    },
    /// `w ‖λ‖²` over every contact's coefficients.
    ForceRegularisation {
        /// Task name.
        name: String,
        /// Weight (1/N²).
        weight: f64,
    },
    /// `w ‖λ_c − λ_c⁻‖²` over the coefficients of the contacts `contacts`, `λ_c⁻` those of the last
    /// successful step: the change of these contact forces from one tick to the next (see
    /// [`ControllerBuilder::force_rate_regularisation`]).
    ForceRate {
        /// Task name.
        name: String,
        /// The contacts (names) whose force changes are penalised.
        contacts: Vec<String>,
        /// Weight (1/N²).
        weight: f64,
    },
}

impl TaskSpec {
    pub(crate) fn name(&self) -> &str {
        match self {
            TaskSpec::Com { name, .. }
            | TaskSpec::Posture { name, .. }
            | TaskSpec::FramePose { name, .. }
            | TaskSpec::FramePosition { name, .. }
            | TaskSpec::FrameOrientation { name, .. }
            | TaskSpec::RelativePose { name, .. }
            | TaskSpec::Momentum { name, .. }
            | TaskSpec::MirroredHand { name, .. }
            | TaskSpec::JointTorque { name, .. }
            | TaskSpec::ForceRegularisation { name, .. }
            | TaskSpec::ForceRate { name, .. } => name,
        }
    }
}

/// The QP backend of a controller.
#[derive(Clone, Debug, PartialEq)]
pub enum BackendChoice {
    /// The dense dual active-set backend (real-time path, allocation-free, warm-started).
    ActiveSet(ActiveSetSettings),
    /// The Clarabel interior-point backend (reference; allocates per solve).
    Clarabel(ClarabelSettings),
}

impl Default for BackendChoice {
    fn default() -> Self {
        BackendChoice::ActiveSet(ActiveSetSettings::default())
    }
}

/// Gains of the kinematic contact rows: `J q̈ = −J̇ v − K_d v − K_p e` with `e` the frame's pose error to
/// its anchor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGains {
    /// `K_p` (1/s²).
    pub stiffness: f64,
    /// `K_d` (1/s).
    pub damping: f64,
}

impl Default for ContactGains {
    fn default() -> Self {
        ContactGains {
            stiffness: 0.0,
            damping: 0.0,
        }
    }
}

/// Description of a [`Controller`]; [`build`](Self::build) validates it and allocates everything the
/// steps use.
#[derive(Clone, Debug)]
pub struct ControllerBuilder {
    pub(crate) dt: f64,
    pub(crate) entities: Vec<EntitySpec>,
    pub(crate) contacts: Vec<ContactSpec>,
    pub(crate) tasks: Vec<TaskSpec>,
    pub(crate) dampers: Vec<String>,
    pub(crate) com_dampers: Vec<ComDamperSpec>,
    pub(crate) geometries: Vec<GeometrySpec>,
    pub(crate) avoidances: Vec<AvoidanceSpec>,
    pub(crate) kinematic_only: bool,
    pub(crate) cascade: Option<(String, Box<ControllerBuilder>)>,
    pub(crate) backend: BackendChoice,
    pub(crate) contact_gains: ContactGains,
    pub(crate) diagonal_regularisation: f64,
    pub(crate) torque_variables: bool,
}

impl ControllerBuilder {
    /// A controller ticking every `dt` seconds (used by the dampers' one-step look-ahead).
    pub fn new(dt: f64) -> Self {
        ControllerBuilder {
            dt,
            entities: Vec::new(),
            contacts: Vec::new(),
            tasks: Vec::new(),
            dampers: Vec::new(),
            com_dampers: Vec::new(),
            geometries: Vec::new(),
            avoidances: Vec::new(),
            kinematic_only: false,
            cascade: None,
            backend: BackendChoice::default(),
            contact_gains: ContactGains::default(),
            diagonal_regularisation: 0.0,
            torque_variables: false,
        }
    }

    /// Adds an entity (its acceleration block comes after those of the entities added before).
    pub fn entity(mut self, entity: EntitySpec) -> Self {
        self.entities.push(entity);
        self
    }

    /// Adds a contact with the environment.
    pub fn environment_contact(mut self, contact: EnvironmentContactSpec) -> Self {
        self.contacts.push(ContactSpec::Environment(contact));
        self
    }

    /// Adds a contact between two entities (one shared force block).
    pub fn entity_contact(mut self, contact: EntityContactSpec) -> Self {
        self.contacts.push(ContactSpec::Entity(contact));
        self
    }

    /// Adds a task.
    pub fn task(mut self, task: TaskSpec) -> Self {
        self.tasks.push(task);
        self
    }

    /// Adds a CoM task.
    pub fn com_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        target: Vec3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::Com {
            name: name.into(),
            entity: entity.into(),
            target,
            gains,
            weight,
        })
    }

    /// Adds a posture task (free-flyer coordinates left out when `skip_free_flyer`).
    pub fn posture_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        target: Vec<f64>,
        skip_free_flyer: bool,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::Posture {
            name: name.into(),
            entity: entity.into(),
            target,
            skip_free_flyer,
            gains,
            weight,
        })
    }

    /// Adds a frame pose task.
    pub fn frame_pose_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        frame: impl Into<String>,
        target: Se3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::FramePose {
            name: name.into(),
            entity: entity.into(),
            frame: frame.into(),
            target,
            gains,
            weight,
        })
    }

    /// Adds a frame position task.
    pub fn frame_position_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        frame: impl Into<String>,
        target: Vec3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::FramePosition {
            name: name.into(),
            entity: entity.into(),
            frame: frame.into(),
            target,
            gains,
            weight,
        })
    }

    /// Adds a [`TaskSpec::FrameOrientation`] task.
    pub fn frame_orientation_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        frame: impl Into<String>,
        target: Mat3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::FrameOrientation {
            name: name.into(),
            entity: entity.into(),
            frame: frame.into(),
            target,
            gains,
            weight,
        })
    }

    /// Adds a [`TaskSpec::RelativePose`] task: frame `a = (entity, frame)` held at `b_from_a` in frame `b`.
    pub fn relative_pose_task(
        self,
        name: impl Into<String>,
        a: (&str, &str),
        b: (&str, &str),
        b_from_a: Se3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::RelativePose {
            name: name.into(),
            a: (a.0.to_string(), a.1.to_string()),
            b: (b.0.to_string(), b.1.to_string()),
            target: b_from_a,
            gains,
            weight,
        })
    }

    /// Adds a [`TaskSpec::Momentum`] task (target zero momentum, gain `gain` in 1/s).
    pub fn momentum_task(
        self,
        name: impl Into<String>,
        entity: impl Into<String>,
        gain: f64,
        weight: f64,
    ) -> Self {
        self.task(TaskSpec::Momentum {
            name: name.into(),
            entity: entity.into(),
            gain,
            weight,
        })
    }

    /// Adds the force regularisation `w ‖λ‖²` over every contact.
    pub fn force_regularisation(self, name: impl Into<String>, weight: f64) -> Self {
        self.task(TaskSpec::ForceRegularisation {
            name: name.into(),
            weight,
        })
    }

    /// Adds the force-rate regularisation `w ‖λ_c − λ_c⁻‖²` over the coefficients of the contacts named in
    /// `contacts` (`λ_c⁻`: their coefficients at the last successful step; weight `w` in 1/N² like
    /// [`force_regularisation`](Self::force_regularisation)'s). The tick-to-tick change of these forces then
    /// costs like their size does under the force regularisation, in the contact frame (for a grasp, the
    /// point forces in the hand's own frame, what a wrist force sensor measures).
    ///
    /// **What it does.** The dynamics fix only part of the contact forces (each entity's total wrench is its
    /// momentum rate); the rest (how a load is shared between the feet and the hands, between two hands,
    /// between the robot and the human holding one object) is chosen by the force regularisation `w_f ‖λ‖²`
    /// alone, which is nearly flat. So any fast change of an entity's momentum (a joint reaching its damper,
    /// a kink in a reference) is spread over all its contacts in one tick, hands included, even where the
    /// feet could take it. With this term, on the forces the dynamics leave free, each tick solves
    /// `min ½ w_f ‖λ‖² + ½ w ‖λ_c − λ_c⁻‖²`: with `P` the projection on the free forces and `λ*` the
    /// regularised optimum, `λ − λ* = ρ P (λ⁻ − λ*)`, `ρ = w / (w + w_f)` per tick for a load only the
    /// chosen contacts can carry (faster where other contacts, which have no memory, share it), a
    /// first-order relaxation towards the regularised split with a time constant of at most
    ///
    /// ```text
    /// τ = Δt · w / w_f      (s; from −Δt / ln ρ for w ≫ w_f),   i.e.   w = w_f · τ / Δt   for a chosen τ,
    /// ```
    ///
    /// whatever the control rate; and a fast change of load goes to the contacts outside `contacts`.
    /// The forces the dynamics impose (an object's weight and acceleration, a pull the feet cannot give)
    /// are not delayed: they are equality rows, not costs.
    ///
    /// The term is left out of the first step (there is no `λ⁻` yet); a contact made at run time starts
    /// from its inactive zero force, so it takes its load within `τ` too. A failed step keeps the last
    /// successful `λ⁻`. Allocation-free.
    pub fn force_rate_regularisation(self, name: impl Into<String>, contacts: &[&str], weight: f64) -> Self {
        self.task(TaskSpec::ForceRate {
            name: name.into(),
            contacts: contacts.iter().map(|c| c.to_string()).collect(),
            weight,
        })
    }

    /// Adds joint-limit velocity dampers (bounds on the accelerations) to `entity`.
    pub fn joint_limit_dampers(mut self, entity: impl Into<String>) -> Self {
        self.dampers.push(entity.into());
        self
    }

    /// Adds the CoM bound damper of eq. 7 to `entity`: its CoM's ground projection stays inside the support
    /// polygon of the active contacts among `support` (their surface points projected on the ground,
    /// recomputed whenever one of them is made or broken).
    pub fn com_bound_damper(
        mut self,
        entity: impl Into<String>,
        support: &[&str],
        params: DamperParams,
    ) -> Self {
        self.com_dampers.push(ComDamperSpec {
            entity: entity.into(),
            support: support.iter().map(|s| s.to_string()).collect(),
            params,
        });
        self
    }

    /// Attaches the convex `geometry` (placed in the frame) to frame `frame` of `entity` under `name`
    /// (unique within the entity), for [`collision_avoidance`](Self::collision_avoidance).
    pub fn collision_geometry(
        mut self,
        entity: impl Into<String>,
        frame: impl Into<String>,
        name: impl Into<String>,
        geometry: Geometry,
    ) -> Self {
        self.geometries.push(GeometrySpec {
            entity: entity.into(),
            frame: frame.into(),
            name: name.into(),
            geometry,
        });
        self
    }

    /// Keeps geometry `a = (entity, geometry name)` away from geometry `b` with a collision velocity damper
    /// (one inequality row, active while their distance is below `params.interaction`; see
    /// [`mrqp_tasks::CollisionDamper`]): between two entities (robot vs human) or within one (self-collision).
    /// The pair's distance, witness points and normal are in [`StepOutput::collisions`](crate::StepOutput).
    pub fn collision_avoidance(
        mut self,
        name: impl Into<String>,
        a: (&str, &str),
        b: (&str, &str),
        params: DamperParams,
    ) -> Self {
        self.avoidances.push(AvoidanceSpec {
            name: name.into(),
            a: (a.0.to_string(), a.1.to_string()),
            b: (b.0.to_string(), b.1.to_string()),
            params,
        });
        self
    }

    /// A kinematic controller: no dynamics rows and no contact forces (the force coefficients are held at
    /// zero); the contacts only constrain the motion. The first stage of the cascaded reconstruction.
    pub fn kinematic_only(mut self) -> Self {
        self.kinematic_only = true;
        self
    }

    /// The cascaded QP-MRQP of the paper (section III-B, method 2): every step first runs `stage` (a
    /// controller on `entity` alone, e.g. [`kinematic_only`](Self::kinematic_only) mocap tracking), then
    /// imposes its accelerations of `entity` as equalities on this controller's acceleration block of
    /// `entity`. When the first stage fails, or the imposed motion is infeasible for the multi-robot QP,
    /// the step reports the status and the fallback command.
    pub fn cascade(mut self, entity: impl Into<String>, stage: ControllerBuilder) -> Self {
        self.cascade = Some((entity.into(), Box::new(stage)));
        self
    }

    /// Sets the gains of the kinematic contact rows (default `K_p = K_d = 0`: zero contact acceleration).
    pub fn contact_gains(mut self, gains: ContactGains) -> Self {
        self.contact_gains = gains;
        self
    }

    /// Sets the `ε` added to the whole diagonal of `H` (default 0).
    ///
    /// The active-set backend handles a positive semi-definite `H` itself (proximal iterations, no bias), and
    /// measured on JVRC-1 standing, `ε = 1e-8` makes its equality rows 10⁴ times less accurate (residual
    /// 9e-7 instead of 6e-11: the free-flyer rotations, which no task covers, then look definite and are
    /// factorised with a condition number ~1e11). Use it for backends that need a definite `H`.
    pub fn diagonal_regularisation(mut self, epsilon: f64) -> Self {
        self.diagonal_regularisation = epsilon;
        self
    }

    /// Keeps the actuated torques as QP variables (`x = [q̈ | τ | λ]`, the actuated rows of the dynamics become
    /// equalities `M q̈ + b − Σ JᵀGλ − τ = 0` and the torque limits box bounds on `τ`) instead of eliminating
    /// them (the default: the actuated rows are the inequalities `τ_min ≤ M q̈ + b − Σ JᵀGλ ≤ τ_max`). The
    /// optimum is the same; the QP is larger. Ignored by a [`kinematic_only`](Self::kinematic_only)
    /// controller, which has no dynamics rows.
    pub fn torques_as_variables(mut self) -> Self {
        self.torque_variables = true;
        self
    }

    /// Chooses the QP backend (default: active set with default settings).
    pub fn backend(mut self, backend: BackendChoice) -> Self {
        self.backend = backend;
        self
    }

    /// Validates the description (names of entities, frames, tasks; sizes; settings) and allocates the
    /// controller.
    pub fn build(self) -> Result<Controller, ControllerError> {
        Controller::from_builder(self)
    }
}

/// A CoM bound damper (see [`ControllerBuilder::com_bound_damper`]).
#[derive(Clone, Debug)]
pub(crate) struct ComDamperSpec {
    pub(crate) entity: String,
    pub(crate) support: Vec<String>,
    pub(crate) params: DamperParams,
}

/// Checks an entity spec against its model.
pub(crate) fn check_entity(e: &EntitySpec) -> Result<(), ControllerError> {
    let bad = |reason| ControllerError::InvalidEntity {
        entity: e.name.clone(),
        reason,
    };
    if e.actuated.len() != e.model.nv {
        return Err(bad("the actuation mask must have nv entries"));
    }
    Ok(())
}
