//! The plain data a [`ControllerBuilder`](crate::ControllerBuilder) collects: entities, contacts, tasks,
//! constraints and settings. Nothing here refers to the controller; every name and size is checked by
//! [`ControllerBuilder::build`](crate::ControllerBuilder::build).

use std::marker::PhantomData;
use std::sync::Arc;

use mrqp_collision::Geometry;
use mrqp_contact::{ContactKind, ContactSurface};
use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::{JointType, Model};
use mrqp_qp::{ActiveSetSettings, ClarabelSettings};
use mrqp_tasks::{
    ComTask, DamperParams, ForceRegularisationTask, FrameOrientationTask, FramePoseTask, FramePositionTask,
    Gains, HumanTorqueTask, MirroredHandTask, MomentumTask, PostureTask, RelativePoseTask, TorqueLimits,
};

use crate::handle::{ContactId, EntityId, GeometryId};

/// One entity of the controller: a robot, the human, an object.
#[derive(Clone, Debug)]
pub struct EntitySpec {
    /// Unique name (its outputs and log columns carry it).
    pub name: String,
    /// The entity's model (shared, immutable).
    pub model: Arc<Model>,
    /// For each velocity coordinate, whether it is actuated (length nv).
    pub actuated: Vec<bool>,
    /// Torque limits of the actuated coordinates (one per actuated coordinate, in coordinate order; N·m, N).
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
        let none = TorqueLimits {
            lower: Vec::new(),
            upper: Vec::new(),
        };
        EntitySpec::new(name, model, actuated, none)
    }
}

/// A contact of an entity's frame with the fixed environment (a foot on the ground) or with a frame of
/// another entity (a hand on the pole).
///
/// The surface's points and contact frame are given in the frame `frame` of `entity`'s model
/// (`mrqp_contact` conventions: the contact normal, the surface's z axis, points into the link).
///
/// * With the environment, the kinematic rows hold the frame at an anchor placement: its placement at the
///   first step, or the one set by [`Controller::set_contact_anchor`](crate::Controller::set_contact_anchor).
/// * Between entities, one force block is shared: `entity` (side A) receives `+G λ` at the surface points,
///   `other` (side B) receives `−G λ` at the same points (Newton's third law by construction), and the rows
///   hold `frame_b_from_frame_a` at its placement of the step where the contact becomes active (so making a
///   grasp never jerks the hand).
#[derive(Clone, Debug)]
pub struct ContactSpec {
    /// Unique contact name.
    pub name: String,
    /// Side A: the entity carrying the surface.
    pub entity: EntityId,
    /// The frame of side A the surface is attached to.
    pub frame: String,
    /// Side B: another entity and its frame the contact is held relative to; `None` for the environment.
    pub other: Option<(EntityId, String)>,
    /// Contact points and contact frame, in `frame`.
    pub surface: ContactSurface,
    /// Unilateral friction cone or bilateral grasp.
    pub kind: ContactKind,
    /// Whether the contact is active at the first step (see
    /// [`Controller::set_contact_active`](crate::Controller::set_contact_active)).
    pub active: bool,
}

impl ContactSpec {
    /// A contact named `name` of `entity`'s frame `frame` with the environment, active from the start.
    pub fn with_environment(
        name: impl Into<String>,
        entity: EntityId,
        frame: impl Into<String>,
        surface: ContactSurface,
        kind: ContactKind,
    ) -> Self {
        ContactSpec {
            name: name.into(),
            entity,
            frame: frame.into(),
            other: None,
            surface,
            kind,
            active: true,
        }
    }

    /// A contact named `name` of `a = (entity, frame)` with `b = (entity, frame)`, active from the start.
    pub fn between(
        name: impl Into<String>,
        a: (EntityId, &str),
        b: (EntityId, &str),
        surface: ContactSurface,
        kind: ContactKind,
    ) -> Self {
        ContactSpec {
            name: name.into(),
            entity: a.0,
            frame: a.1.to_string(),
            other: Some((b.0, b.1.to_string())),
            surface,
            kind,
            active: true,
        }
    }

    /// The same contact, inactive until
    /// [`Controller::set_contact_active`](crate::Controller::set_contact_active) makes it.
    pub fn initially_inactive(mut self) -> Self {
        self.active = false;
        self
    }
}

/// What a task is and what it acts on; the typed [`TaskSpec`] constructors make these.
#[derive(Clone, Debug)]
pub enum TaskKindSpec {
    /// Centre of mass of `entity` towards `target` (world, m).
    Com {
        /// Entity.
        entity: EntityId,
        /// Target (m).
        target: Vec3,
        /// PD gains.
        gains: Gains,
    },
    /// Joint-space posture of `entity` towards `target` (nq).
    Posture {
        /// Entity.
        entity: EntityId,
        /// Target configuration (nq).
        target: Vec<f64>,
        /// Leave out the free-flyer coordinates.
        skip_free_flyer: bool,
        /// PD gains.
        gains: Gains,
    },
    /// Pose of `frame` of `entity` towards `target` (`world_from_frame`).
    FramePose {
        /// Entity.
        entity: EntityId,
        /// Frame name.
        frame: String,
        /// Target placement `world_from_frame`.
        target: Se3,
        /// PD gains.
        gains: Gains,
    },
    /// Position of `frame` of `entity` towards `target` (world, m).
    FramePosition {
        /// Entity.
        entity: EntityId,
        /// Frame name.
        frame: String,
        /// Target position (m).
        target: Vec3,
        /// PD gains.
        gains: Gains,
    },
    /// Orientation of `frame` of `entity` towards `target` (world from frame; the position is free).
    FrameOrientation {
        /// Entity.
        entity: EntityId,
        /// Frame name.
        frame: String,
        /// Target rotation, world from frame.
        target: Mat3,
        /// PD gains.
        gains: Gains,
    },
    /// Pose of frame `a` relative to frame `b` (6 rows over both acceleration blocks), target `b_from_a`.
    RelativePose {
        /// (entity, frame) of side A.
        a: (EntityId, String),
        /// (entity, frame) of side B.
        b: (EntityId, String),
        /// Target placement of A's frame in B's frame.
        target: Se3,
        /// PD gains.
        gains: Gains,
    },
    /// Centroidal momentum `h = A_G v` of `entity` towards `h* = 0` (`A_G q̈ = −Ȧ_G v − K h`, 6 rows;
    /// kg·m/s and kg·m²/s about the CoM).
    Momentum {
        /// Entity.
        entity: EntityId,
        /// Gain `K` (1/s).
        gain: f64,
    },
    /// The mirrored hand of the paper (eqs. 8–12) on the robot hand frame `frame` of `entity`; its inputs
    /// are set every tick through its handle.
    MirroredHand {
        /// The robot entity.
        entity: EntityId,
        /// The robot hand frame.
        frame: String,
        /// Track the position only (`true`) or the full pose.
        position_only: bool,
        /// PD gains.
        gains: Gains,
    },
    /// `w ‖τ_actuated(x)‖²`: the simulated human's joint torques, so the robot takes load off them.
    JointTorque {
        /// Entity (the human).
        entity: EntityId,
    },
    /// `w ‖λ‖²` over every contact's coefficients.
    ForceRegularisation,
    /// `w ‖λ_c − λ_c⁻‖²` over the coefficients of `contacts` (see [`TaskSpec::force_rate`]).
    ForceRate {
        /// The contacts whose force rate is regularised.
        contacts: Vec<ContactId>,
    },
}

/// A task of type `T` to add with [`ControllerBuilder::add_task`](crate::ControllerBuilder::add_task),
/// which returns its typed handle.
#[derive(Clone, Debug)]
pub struct TaskSpec<T> {
    pub(crate) name: String,
    pub(crate) kind: TaskKindSpec,
    pub(crate) weight: f64,
    pub(crate) dim_weights: Option<Vec<f64>>,
    _task: PhantomData<fn() -> T>,
}

impl<T> TaskSpec<T> {
    fn new(name: impl Into<String>, kind: TaskKindSpec, weight: f64) -> Self {
        TaskSpec {
            name: name.into(),
            kind,
            weight,
            dim_weights: None,
            _task: PhantomData,
        }
    }
    /// The same task with per-row weights `W_i` (one per row, `>= 0`; checked at build).
    pub fn dim_weights(mut self, dim_weights: Vec<f64>) -> Self {
        self.dim_weights = Some(dim_weights);
        self
    }
    /// The task's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// What the task is and acts on.
    pub fn kind(&self) -> &TaskKindSpec {
        &self.kind
    }
    /// The task weight `w`.
    pub fn weight(&self) -> f64 {
        self.weight
    }
}

impl TaskSpec<ComTask> {
    /// CoM of `entity` towards `target` (world, m), gains, weight.
    pub fn com(name: impl Into<String>, entity: EntityId, target: Vec3, gains: Gains, weight: f64) -> Self {
        Self::new(
            name,
            TaskKindSpec::Com {
                entity,
                target,
                gains,
            },
            weight,
        )
    }
}

impl TaskSpec<PostureTask> {
    /// Posture of `entity` towards `target` (nq); free-flyer coordinates left out when `skip_free_flyer`.
    pub fn posture(
        name: impl Into<String>,
        entity: EntityId,
        target: Vec<f64>,
        skip_free_flyer: bool,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let kind = TaskKindSpec::Posture {
            entity,
            target,
            skip_free_flyer,
            gains,
        };
        Self::new(name, kind, weight)
    }
}

impl TaskSpec<FramePoseTask> {
    /// Pose of `frame` of `entity` towards `target` (`world_from_frame`).
    pub fn frame_pose(
        name: impl Into<String>,
        entity: EntityId,
        frame: impl Into<String>,
        target: Se3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let frame = frame.into();
        Self::new(
            name,
            TaskKindSpec::FramePose {
                entity,
                frame,
                target,
                gains,
            },
            weight,
        )
    }
}

impl TaskSpec<FramePositionTask> {
    /// Position of `frame` of `entity` towards `target` (world, m).
    pub fn frame_position(
        name: impl Into<String>,
        entity: EntityId,
        frame: impl Into<String>,
        target: Vec3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let frame = frame.into();
        Self::new(
            name,
            TaskKindSpec::FramePosition {
                entity,
                frame,
                target,
                gains,
            },
            weight,
        )
    }
}

impl TaskSpec<FrameOrientationTask> {
    /// Orientation of `frame` of `entity` towards `target` (world from frame; 3 rows).
    pub fn frame_orientation(
        name: impl Into<String>,
        entity: EntityId,
        frame: impl Into<String>,
        target: Mat3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let frame = frame.into();
        Self::new(
            name,
            TaskKindSpec::FrameOrientation {
                entity,
                frame,
                target,
                gains,
            },
            weight,
        )
    }
}

impl TaskSpec<RelativePoseTask> {
    /// Frame `a = (entity, frame)` held at `b_from_a` in frame `b`.
    pub fn relative_pose(
        name: impl Into<String>,
        a: (EntityId, &str),
        b: (EntityId, &str),
        b_from_a: Se3,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let kind = TaskKindSpec::RelativePose {
            a: (a.0, a.1.to_string()),
            b: (b.0, b.1.to_string()),
            target: b_from_a,
            gains,
        };
        Self::new(name, kind, weight)
    }
}

impl TaskSpec<MomentumTask> {
    /// Centroidal momentum of `entity` towards zero, gain `gain` (1/s).
    pub fn momentum(name: impl Into<String>, entity: EntityId, gain: f64, weight: f64) -> Self {
        Self::new(name, TaskKindSpec::Momentum { entity, gain }, weight)
    }
}

impl TaskSpec<MirroredHandTask> {
    /// The mirrored hand (paper, eqs. 8–12) on the robot hand frame `frame` of `entity`, position only or
    /// the full pose.
    pub fn mirrored_hand(
        name: impl Into<String>,
        entity: EntityId,
        frame: impl Into<String>,
        position_only: bool,
        gains: Gains,
        weight: f64,
    ) -> Self {
        let kind = TaskKindSpec::MirroredHand {
            entity,
            frame: frame.into(),
            position_only,
            gains,
        };
        Self::new(name, kind, weight)
    }
}

impl TaskSpec<HumanTorqueTask> {
    /// `w ‖τ_actuated‖²` of `entity` (weight in 1/(N·m)²).
    pub fn joint_torque(name: impl Into<String>, entity: EntityId, weight: f64) -> Self {
        Self::new(name, TaskKindSpec::JointTorque { entity }, weight)
    }
}

impl TaskSpec<ForceRegularisationTask> {
    /// `w ‖λ‖²` over every contact (weight in 1/N²).
    pub fn force_regularisation(name: impl Into<String>, weight: f64) -> Self {
        Self::new(name, TaskKindSpec::ForceRegularisation, weight)
    }

    /// The force-rate regularisation `w ‖λ_c − λ_c⁻‖²` over the coefficients of `contacts` (`λ_c⁻`: their
    /// coefficients at the last successful step; weight `w` in 1/N² like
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
    pub fn force_rate(name: impl Into<String>, contacts: &[ContactId], weight: f64) -> Self {
        let contacts = contacts.to_vec();
        Self::new(name, TaskKindSpec::ForceRate { contacts }, weight)
    }
}

/// The type-erased task the builder keeps (name, kind, weights).
#[derive(Clone, Debug)]
pub(crate) struct AnyTaskSpec {
    pub(crate) name: String,
    pub(crate) kind: TaskKindSpec,
    pub(crate) weight: f64,
    pub(crate) dim_weights: Option<Vec<f64>>,
}

impl<T> From<TaskSpec<T>> for AnyTaskSpec {
    fn from(t: TaskSpec<T>) -> Self {
        AnyTaskSpec {
            name: t.name,
            kind: t.kind,
            weight: t.weight,
            dim_weights: t.dim_weights,
        }
    }
}

/// QP backend of the controller.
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
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactGains {
    /// `K_p` (1/s²).
    pub stiffness: f64,
    /// `K_d` (1/s).
    pub damping: f64,
}

/// A CoM bound damper (see [`ControllerBuilder::add_com_bound_damper`](crate::ControllerBuilder)).
#[derive(Clone, Debug)]
pub(crate) struct ComDamperSpec {
    pub(crate) entity: EntityId,
    pub(crate) support: Vec<ContactId>,
    pub(crate) params: DamperParams,
}

/// A geometry attached to a frame of an entity.
#[derive(Clone, Debug)]
pub(crate) struct GeometrySpec {
    pub(crate) entity: EntityId,
    pub(crate) frame: String,
    pub(crate) name: String,
    pub(crate) geometry: Geometry,
}

/// A pair of geometries kept apart.
#[derive(Clone, Debug)]
pub(crate) struct AvoidanceSpec {
    pub(crate) name: String,
    pub(crate) a: GeometryId,
    pub(crate) b: GeometryId,
    pub(crate) params: DamperParams,
}
