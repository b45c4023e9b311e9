//! [`Controller`]: one multi-robot QP per tick, from the entities' states to accelerations, torques and
//! contact wrenches.

use std::sync::Arc;
use std::time::Instant;

use faer::{Mat, MatRef};
use mrqp_contact::{BodyRef, Contact, ContactError, Side, SupportPolygon};
use mrqp_dynamics::spatial::{Force, Motion, Se3, Vec3, log3};
use mrqp_dynamics::{Data, Model, crba, nonlinear_effects};
use mrqp_qp::{ActiveSetBackend, ClarabelBackend, QpAssembler, QpBackend, SolveStatus};
use mrqp_tasks::{
    BlockRows, BoundRows, ComBoundDamper, ComTask, ContactKinematicRows, ContactTerm, DynamicsRows,
    EntityScratch, ForceRegularisationTask, FrameOrientationTask, FramePoseTask, FramePositionTask,
    FrameState, FrameTarget, HumanTorqueTask, JointLimitDamper, MirroredHandTask, MomentumTask, PostureTask,
    RelativePoseTask, SurfaceSide, Task, TaskRows, VariableBlock, VariableLayout, prepare_entity,
};

pub(crate) mod collision;

use crate::builder::{BackendChoice, ContactSpec, ControllerBuilder, TaskSpec, check_entity};
use crate::error::ControllerError;
use crate::output::{ContactOutput, EntityOutput, StepOutput, StepTimings, TaskCost};

/// Largest number of contacts one entity can take part in, as either side (the contact terms of its
/// dynamics rows live in a fixed-size array on the stack, so that a step allocates nothing).
pub const MAX_CONTACTS_PER_ENTITY: usize = 16;

/// Largest number of entities of the first stage of a cascade.
pub const MAX_STAGE_ENTITIES: usize = 8;

/// The state of one entity given to [`Controller::step`]: borrowed configuration `q` (nq) and velocity
/// `v` (nv), Pinocchio conventions.
#[derive(Clone, Copy, Debug)]
pub struct EntityInput<'a> {
    /// Configuration (nq).
    pub q: &'a [f64],
    /// Velocity (nv).
    pub v: &'a [f64],
}

impl<'a> EntityInput<'a> {
    /// `(q, v)`.
    pub fn new(q: &'a [f64], v: &'a [f64]) -> Self {
        EntityInput { q, v }
    }
}

struct EntityRt {
    model: Arc<Model>,
    data: Data,
    scratch: EntityScratch,
    m: Mat<f64>,
    b: Vec<f64>,
    dynamics: DynamicsRows,
    /// The contacts this entity takes part in and its side, in the order of its dynamics rows' force blocks.
    contacts: Vec<(usize, Side)>,
    damper: Option<JointLimitDamper>,
    /// A momentum task needs the centroidal quantities of `prepare_entity`.
    centroidal: bool,
}

/// Side B of an entity-entity contact: the frame of the other entity and the point rigidly attached to it
/// that coincides with side A's frame at the anchor.
struct OtherSide {
    entity: usize,
    frame: FrameState,
    /// LOCAL_WORLD_ALIGNED Jacobian (6 × nv_B) of the attached point `world_from_frame_b · anchor`.
    point_jacobian: Mat<f64>,
    /// The wrench map about the attached point (6 × m), forces as side A receives them.
    wrench_map: Mat<f64>,
    /// `J_Pᵀ W` (nv_B × m), entering B's dynamics with sign −1.
    jt_g: Mat<f64>,
}

struct ContactRt {
    entity: usize,
    contact: Contact,
    frame: FrameState,
    contact_from_frame: Se3,
    wrench_map: Mat<f64>,
    jt_g: Mat<f64>,
    other: Option<OtherSide>,
    rows: ContactKinematicRows,
    /// The coefficient bounds of the contact kind (when active).
    kind_bounds: BoundRows,
    /// The bounds given to the QP (the kind's when active, zero when inactive or kinematic-only).
    bounds: BoundRows,
    active: bool,
    /// Environment contact: `world_from_frame`; entity contact: `frame_b_from_frame_a`.
    anchor: Option<Se3>,
    /// Rows only on accelerations imposed by the first stage of a cascade: left out of the QP.
    imposed_only: bool,
    /// Exact friction cone ([`ContactKind::UnilateralSoc`](mrqp_contact::ContactKind)): per point, the rows
    /// `(μ λ_z, λ_x, λ_y)` of its cone (constant, written at build); empty for the other kinds.
    cones: Vec<BlockRows>,
}

enum TaskKind {
    Com(ComTask),
    Posture(PostureTask),
    FramePose(Box<FramePoseTask>),
    FramePosition(Box<FramePositionTask>),
    FrameOrientation(Box<FrameOrientationTask>),
    Relative {
        task: Box<RelativePoseTask>,
        other: usize,
    },
    Momentum(MomentumTask),
    Mirror(Box<MirroredHandTask>),
    Torque(HumanTorqueTask),
    Force(ForceRegularisationTask),
    ForceRate(Box<ForceRate>),
}

/// The force-rate regularisation ([`ControllerBuilder::force_rate_regularisation`]): identity rows over the
/// chosen contacts' coefficients, whose target is their value at the last successful step.
struct ForceRate {
    task: ForceRegularisationTask,
    /// The chosen contacts, in row order.
    contacts: Vec<usize>,
    /// Their coefficients at the last successful step (the rows' target).
    previous: Vec<f64>,
    /// Whether a step has succeeded yet (before that the term is left out of the QP).
    primed: bool,
}

impl TaskKind {
    fn rows(&self) -> &TaskRows {
        match self {
            TaskKind::Com(t) => t.rows(),
            TaskKind::Posture(t) => t.rows(),
            TaskKind::FramePose(t) => t.rows(),
            TaskKind::FramePosition(t) => t.rows(),
            TaskKind::FrameOrientation(t) => t.rows(),
            TaskKind::Relative { task, .. } => task.rows(),
            TaskKind::Momentum(t) => t.rows(),
            TaskKind::Mirror(t) => t.rows(),
            TaskKind::Torque(t) => t.rows(),
            TaskKind::Force(t) => t.rows(),
            TaskKind::ForceRate(t) => t.task.rows(),
        }
    }
}

struct TaskRt {
    name: String,
    entity: usize,
    kind: TaskKind,
}

struct ComDamperRt {
    entity: usize,
    support: Vec<usize>,
    damper: ComBoundDamper,
    polygon: SupportPolygon,
    points: Vec<[f64; 2]>,
    normals: Vec<[f64; 2]>,
    offsets: Vec<f64>,
    dirty: bool,
}

/// The first stage of the cascaded reconstruction and the bounds it imposes.
struct Cascade {
    entity: usize,
    /// For each entity of the first stage, its index in this controller.
    stage_map: Vec<usize>,
    stage: Box<Controller>,
    /// The imposed accelerations, one block per first-stage entity (in its order).
    imposed: Vec<BoundRows>,
}

/// The thin multi-robot QP controller (ADR 0006).
///
/// Built by [`ControllerBuilder`]; every buffer is allocated by `build`. Each [`step`](Self::step):
///
/// 0. with a cascade, the first stage's step on its entity; its accelerations become equality bounds;
/// 1. per entity: `crba` (`M`), `nonlinear_effects` (`b`), then [`prepare_entity`] (kinematics, Jacobians,
///    drifts, CoM);
/// 2. per contact: the frame's LOCAL_WORLD_ALIGNED Jacobian `J` (6 × nv), the wrench map `W` (6 × m) of its
///    generators about the frame origin, `JᵀG = Jᵀ W` (nv × m), and the 6-row kinematic contact rows
///    `J_A q̈_A − J_B q̈_B = −J̇v_A + J̇v_B − K_d (v_A − v_B) − K_p e` (`e`: pose error to the anchor; side B
///    is the environment or the point of entity B that coincided with A's frame when the contact was
///    made, whose Jacobian is `J_P = [J_lin,B + [ω-column] × r; J_ang,B]`, `r` its offset from B's frame);
///    side B's dynamics gets `−J_Pᵀ W_P λ`;
/// 3. per entity: the dynamics rows (unactuated equalities, torque-limit inequalities), joint-limit and
///    CoM bound dampers; every task's rows;
/// 4. assembly ([`QpAssembler`]), solve, and the output: accelerations, torques recomputed with
///    `DynamicsRows::torques`, contact wrenches on both sides, status, objective and its terms, timings.
///
/// Contacts are made and broken at run time ([`set_contact_active`](Self::set_contact_active)) without
/// rebuilding: an inactive contact's force block is bounded to zero and its kinematic rows (kept in the
/// inequality section) get infinite sides, so the QP's sizes and structure never change.
///
/// A failed solve gives a status and the fallback command of [`StepOutput::fallback`]; invalid input gives
/// a typed error. With the active-set backend a step allocates nothing.
pub struct Controller {
    layout: VariableLayout,
    entities: Vec<EntityRt>,
    contacts: Vec<ContactRt>,
    contact_names: Vec<String>,
    tasks: Vec<TaskRt>,
    com_dampers: Vec<ComDamperRt>,
    collisions: collision::Collisions,
    cascade: Option<Cascade>,
    assembler: QpAssembler,
    backend: Box<dyn QpBackend>,
    contact_stiffness: f64,
    diagonal_regularisation: f64,
    kinematic_only: bool,
    cost_scratch: Vec<f64>,
    output: StepOutput,
}

fn entity_index(b: &ControllerBuilder, name: &str) -> Result<usize, ControllerError> {
    b.entities
        .iter()
        .position(|e| e.name == name)
        .ok_or_else(|| ControllerError::UnknownEntity(name.to_string()))
}

fn frame_state(model: &Model, entity: &str, frame: &str) -> Result<FrameState, ControllerError> {
    if model.frame_id(frame).is_none() {
        return Err(ControllerError::UnknownFrame {
            entity: entity.to_string(),
            frame: frame.to_string(),
        });
    }
    Ok(FrameState::new(model, frame)?)
}

fn duplicates<'a>(what: &'static str, names: impl Iterator<Item = &'a str>) -> Result<(), ControllerError> {
    let names: Vec<&str> = names.collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(ControllerError::DuplicateName {
                what,
                name: n.to_string(),
            });
        }
    }
    Ok(())
}

fn zero_bounds(b: &mut BoundRows) {
    b.lower.fill(0.0);
    b.upper.fill(0.0);
}

impl Controller {
    pub(crate) fn from_builder(b: ControllerBuilder) -> Result<Self, ControllerError> {
        if !(b.dt.is_finite() && b.dt > 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "dt",
                reason: "must be finite and > 0",
            });
        }
        let g = b.contact_gains;
        if !(g.stiffness.is_finite() && g.stiffness >= 0.0 && g.damping.is_finite() && g.damping >= 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "contact gains",
                reason: "must be finite and >= 0",
            });
        }
        if !(b.diagonal_regularisation.is_finite() && b.diagonal_regularisation >= 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "diagonal regularisation",
                reason: "must be finite and >= 0",
            });
        }
        if b.entities.is_empty() {
            return Err(ControllerError::InvalidSetting {
                what: "entities",
                reason: "a controller needs at least one entity",
            });
        }
        duplicates("entity", b.entities.iter().map(|e| e.name.as_str()))?;
        duplicates("contact", b.contacts.iter().map(|c| c.name()))?;
        duplicates("task", b.tasks.iter().map(|t| t.name()))?;
        for e in &b.entities {
            check_entity(e)?;
        }

        // Cascade: the first stage, built and checked on its own; it may carry other entities too (the
        // object the human holds), only the cascaded entity's accelerations are imposed.
        let cascade_entity = match &b.cascade {
            Some((name, stage)) => {
                let e = entity_index(&b, name)?;
                let stage = stage.as_ref().clone().build()?;
                let se = stage.entity_index(name).ok_or(ControllerError::InvalidSetting {
                    what: "cascade",
                    reason: "the first stage must contain the cascaded entity",
                })?;
                if !Arc::ptr_eq(&stage.entities[se].model, &b.entities[e].model) {
                    return Err(ControllerError::InvalidSetting {
                        what: "cascade",
                        reason: "the first stage's cascaded entity must share this controller's model",
                    });
                }
                if stage.entities.len() > MAX_STAGE_ENTITIES {
                    return Err(ControllerError::InvalidSetting {
                        what: "cascade",
                        reason: "the first stage has more than MAX_STAGE_ENTITIES entities",
                    });
                }
                let mut map = Vec::with_capacity(stage.entities.len());
                for out in &stage.output.entities {
                    map.push(entity_index(&b, &out.name)?);
                }
                Some((e, map, stage))
            }
            None => None,
        };

        // Contacts: entity and frame names, sizes.
        struct Parsed {
            entity: usize,
            frame: FrameState,
            other: Option<(usize, FrameState)>,
            contact: Contact,
        }
        let mut parsed = Vec::with_capacity(b.contacts.len());
        for c in &b.contacts {
            let e = entity_index(&b, c.entity())?;
            let frame = frame_state(&b.entities[e].model, c.entity(), c.frame())?;
            let a = BodyRef::new(e, frame.frame);
            let (other, contact) = match c {
                ContactSpec::Environment(_) => (
                    None,
                    Contact::with_environment(a, c.surface().clone(), c.kind().clone()),
                ),
                ContactSpec::Entity(ec) => {
                    let eb = entity_index(&b, &ec.other_entity)?;
                    if eb == e {
                        return Err(ControllerError::InvalidSetting {
                            what: "entity contact",
                            reason: "the two sides must be different entities",
                        });
                    }
                    let fb = frame_state(&b.entities[eb].model, &ec.other_entity, &ec.other_frame)?;
                    let contact = Contact::between(
                        a,
                        BodyRef::new(eb, fb.frame),
                        c.surface().clone(),
                        c.kind().clone(),
                    )?;
                    (Some((eb, fb)), contact)
                }
            };
            parsed.push(Parsed {
                entity: e,
                frame,
                other,
                contact,
            });
        }
        for e in 0..b.entities.len() {
            let n = parsed
                .iter()
                .filter(|p| p.entity == e || p.other.as_ref().is_some_and(|o| o.0 == e))
                .count();
            if n > MAX_CONTACTS_PER_ENTITY {
                return Err(ControllerError::InvalidEntity {
                    entity: b.entities[e].name.clone(),
                    reason: "takes part in more contacts than MAX_CONTACTS_PER_ENTITY",
                });
            }
        }

        // Layout.
        let mut lb = VariableLayout::builder();
        for e in &b.entities {
            lb = if b.torque_variables && !b.kinematic_only && e.actuated.iter().any(|&a| a) {
                lb.entity_with_torques(e.name.clone(), &e.actuated)
            } else {
                lb.entity(e.name.clone(), &e.actuated)
            };
        }
        for (c, p) in b.contacts.iter().zip(&parsed) {
            lb = lb.contact(c.name().to_string(), p.contact.n_coefficients());
        }
        let layout = lb.build()?;

        // Contacts' runtime data.
        let mut contacts = Vec::with_capacity(parsed.len());
        for (i, (p, spec)) in parsed.into_iter().zip(&b.contacts).enumerate() {
            let nv = b.entities[p.entity].model.nv;
            let m = p.contact.n_coefficients();
            let mut kind_bounds = BoundRows::new(&layout, VariableBlock::Force(i))?;
            p.contact
                .coefficient_bounds_into(&mut kind_bounds.lower, &mut kind_bounds.upper)?;
            let mut bounds = kind_bounds.clone();
            if b.kinematic_only || !spec.active() {
                zero_bounds(&mut bounds);
            }
            let (rows, other) = match p.other {
                None => (
                    ContactKinematicRows::surface(&layout, p.entity, None, g.stiffness, g.damping)?,
                    None,
                ),
                Some((eb, fb)) => {
                    let nvb = b.entities[eb].model.nv;
                    (
                        ContactKinematicRows::surface(&layout, p.entity, Some(eb), g.stiffness, g.damping)?,
                        Some(OtherSide {
                            entity: eb,
                            frame: fb,
                            point_jacobian: Mat::zeros(6, nvb),
                            wrench_map: Mat::zeros(6, m),
                            jt_g: Mat::zeros(nvb, m),
                        }),
                    )
                }
            };
            let imposed_only = match (&cascade_entity, &other) {
                (Some((_, map, _)), None) => map.contains(&p.entity),
                (Some((_, map, _)), Some(o)) => map.contains(&p.entity) && map.contains(&o.entity),
                (None, _) => false,
            };
            let mut cones = Vec::new();
            if let Some(mu) = p.contact.kind().second_order_cone() {
                for k in 0..p.contact.n_points() {
                    let mut rows = BlockRows::new(&layout, 3, &[VariableBlock::Force(i)])?;
                    let mut d = rows.piece_mut(0);
                    d[(0, 3 * k + 2)] = mu;
                    d[(1, 3 * k)] = 1.0;
                    d[(2, 3 * k + 1)] = 1.0;
                    cones.push(rows);
                }
            }
            contacts.push(ContactRt {
                entity: p.entity,
                contact_from_frame: p.contact.surface().link_from_contact().inverse(),
                contact: p.contact,
                frame: p.frame,
                wrench_map: Mat::zeros(6, m),
                jt_g: Mat::zeros(nv, m),
                other,
                rows,
                kind_bounds,
                bounds,
                active: spec.active(),
                anchor: None,
                imposed_only,
                cones,
            });
        }

        // Entities' runtime data.
        let mut entities = Vec::with_capacity(b.entities.len());
        let (mut n_eq, mut n_in) = (0, 6 * contacts.len());
        for (e, spec) in b.entities.iter().enumerate() {
            let mut own: Vec<(usize, Side)> = Vec::new();
            for (c, rt) in contacts.iter().enumerate() {
                if rt.entity == e {
                    own.push((c, Side::A));
                } else if rt.other.as_ref().is_some_and(|o| o.entity == e) {
                    own.push((c, Side::B));
                }
            }
            let ids: Vec<usize> = own.iter().map(|&(c, _)| c).collect();
            let dynamics = DynamicsRows::new(&layout, e, &ids, spec.torque_limits.clone())?;
            if !b.kinematic_only {
                n_eq += dynamics.unactuated.nrows();
                n_in += dynamics.actuated.nrows();
            }
            let model = spec.model.clone();
            let damper = if b.dampers.contains(&spec.name) {
                Some(JointLimitDamper::new(&layout, e, &model, b.dt)?)
            } else {
                None
            };
            entities.push(EntityRt {
                data: Data::new(&model),
                scratch: EntityScratch::new(&model),
                m: Mat::zeros(model.nv, model.nv),
                b: vec![0.0; model.nv],
                dynamics,
                contacts: own,
                damper,
                centroidal: b
                    .tasks
                    .iter()
                    .any(|t| matches!(t, TaskSpec::Momentum { entity, .. } if *entity == spec.name)),
                model,
            });
        }
        for d in &b.dampers {
            entity_index(&b, d)?;
        }

        // CoM bound dampers.
        let mut com_dampers = Vec::with_capacity(b.com_dampers.len());
        for d in &b.com_dampers {
            let e = entity_index(&b, &d.entity)?;
            let mut support = Vec::with_capacity(d.support.len());
            let mut n_points = 0;
            for name in &d.support {
                let c = b.contacts.iter().position(|c| c.name() == name).ok_or(
                    ControllerError::InvalidSetting {
                        what: "CoM bound damper",
                        reason: "names a contact that was not added",
                    },
                )?;
                n_points += contacts[c].contact.n_points();
                support.push(c);
            }
            if n_points < 3 {
                return Err(ControllerError::InvalidSetting {
                    what: "CoM bound damper",
                    reason: "its support contacts have fewer than 3 points",
                });
            }
            let mut polygon = SupportPolygon::from_points(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])?;
            polygon.reserve(n_points);
            n_in += n_points;
            com_dampers.push(ComDamperRt {
                entity: e,
                support,
                damper: ComBoundDamper::new(&layout, e, n_points, d.params, b.dt)?,
                polygon,
                points: Vec::with_capacity(n_points),
                normals: Vec::with_capacity(n_points),
                offsets: Vec::with_capacity(n_points),
                dirty: true,
            });
        }

        // Collision avoidance.
        let collisions = collision::Collisions::new(&b, &layout, &entities)?;
        n_in += collisions.len();

        // Tasks.
        let mut tasks = Vec::with_capacity(b.tasks.len());
        let mut max_rows = 0;
        for t in &b.tasks {
            let (entity, kind) = match t {
                TaskSpec::Com {
                    entity,
                    target,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    (
                        e,
                        TaskKind::Com(ComTask::new(&layout, e, model, *target, *gains, *weight)?),
                    )
                }
                TaskSpec::Posture {
                    entity,
                    target,
                    skip_free_flyer,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    let task =
                        PostureTask::new(&layout, e, model, target, *skip_free_flyer, *gains, *weight)?;
                    (e, TaskKind::Posture(task))
                }
                TaskSpec::FramePose {
                    entity,
                    frame,
                    target,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    frame_state(model, entity, frame)?;
                    let mut task = FramePoseTask::new(&layout, e, model, frame, *gains, *weight)?;
                    task.set_target(FrameTarget::fixed(*target))?;
                    (e, TaskKind::FramePose(Box::new(task)))
                }
                TaskSpec::FramePosition {
                    entity,
                    frame,
                    target,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    frame_state(model, entity, frame)?;
                    let mut task = FramePositionTask::new(&layout, e, model, frame, *gains, *weight)?;
                    task.set_target(FrameTarget::fixed(Se3::from_translation(*target)))?;
                    (e, TaskKind::FramePosition(Box::new(task)))
                }
                TaskSpec::FrameOrientation {
                    entity,
                    frame,
                    target,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    frame_state(model, entity, frame)?;
                    let mut task = FrameOrientationTask::new(&layout, e, model, frame, *gains, *weight)?;
                    task.set_target(FrameTarget::fixed(Se3::new(*target, Vec3::ZERO)))?;
                    (e, TaskKind::FrameOrientation(Box::new(task)))
                }
                TaskSpec::RelativePose {
                    a,
                    b: side_b,
                    target,
                    gains,
                    weight,
                    ..
                } => {
                    let ea = entity_index(&b, &a.0)?;
                    let eb = entity_index(&b, &side_b.0)?;
                    let (ma, mb) = (&b.entities[ea].model, &b.entities[eb].model);
                    frame_state(ma, &a.0, &a.1)?;
                    frame_state(mb, &side_b.0, &side_b.1)?;
                    let mut task =
                        RelativePoseTask::new(&layout, (ea, ma, &a.1), (eb, mb, &side_b.1), *gains, *weight)?;
                    task.set_target(*target)?;
                    (
                        ea,
                        TaskKind::Relative {
                            task: Box::new(task),
                            other: eb,
                        },
                    )
                }
                TaskSpec::Momentum {
                    entity, gain, weight, ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    (
                        e,
                        TaskKind::Momentum(MomentumTask::new(&layout, e, model, *gain, *weight)?),
                    )
                }
                TaskSpec::MirroredHand {
                    entity,
                    frame,
                    position_only,
                    gains,
                    weight,
                    ..
                } => {
                    let e = entity_index(&b, entity)?;
                    let model = &b.entities[e].model;
                    frame_state(model, entity, frame)?;
                    let mut task = MirroredHandTask::new(&layout, e, model, frame, *gains, *weight)?;
                    if *position_only {
                        task.pose_task_mut()
                            .set_dim_weights(&[1.0, 1.0, 1.0, 0.0, 0.0, 0.0])?;
                    }
                    (e, TaskKind::Mirror(Box::new(task)))
                }
                TaskSpec::JointTorque { entity, weight, .. } => {
                    let e = entity_index(&b, entity)?;
                    let ids: Vec<usize> = entities[e].contacts.iter().map(|&(c, _)| c).collect();
                    (
                        e,
                        TaskKind::Torque(HumanTorqueTask::new(&layout, e, &ids, *weight)?),
                    )
                }
                TaskSpec::ForceRegularisation { weight, .. } => {
                    let all: Vec<usize> = (0..contacts.len()).collect();
                    (
                        0,
                        TaskKind::Force(ForceRegularisationTask::new(&layout, &all, *weight)?),
                    )
                }
                TaskSpec::ForceRate {
                    contacts: names,
                    weight,
                    ..
                } => {
                    let mut ids = Vec::with_capacity(names.len());
                    for n in names {
                        let c = b.contacts.iter().position(|c| c.name() == n).ok_or(
                            ControllerError::InvalidSetting {
                                what: "force-rate regularisation",
                                reason: "names a contact that was not added",
                            },
                        )?;
                        if ids.contains(&c) {
                            return Err(ControllerError::InvalidSetting {
                                what: "force-rate regularisation",
                                reason: "names a contact twice",
                            });
                        }
                        ids.push(c);
                    }
                    let task = ForceRegularisationTask::new(&layout, &ids, *weight)?;
                    let previous = vec![0.0; task.rows().nrows()];
                    (
                        0,
                        TaskKind::ForceRate(Box::new(ForceRate {
                            task,
                            contacts: ids,
                            previous,
                            primed: false,
                        })),
                    )
                }
            };
            max_rows = max_rows.max(kind.rows().nrows());
            tasks.push(TaskRt {
                name: t.name().to_string(),
                entity,
                kind,
            });
        }

        let cascade = match cascade_entity {
            Some((e, map, stage)) => {
                let mut imposed = Vec::with_capacity(map.len());
                for &m in &map {
                    imposed.push(BoundRows::new(&layout, VariableBlock::Acceleration(m))?);
                }
                Some(Cascade {
                    entity: e,
                    stage_map: map,
                    stage: Box::new(stage),
                    imposed,
                })
            }
            None => None,
        };

        let cone_sizes: Vec<usize> = contacts.iter().flat_map(|c| c.cones.iter().map(|_| 3)).collect();
        if !cone_sizes.is_empty() && matches!(b.backend, BackendChoice::ActiveSet(_)) {
            return Err(ControllerError::InvalidSetting {
                what: "exact friction cones (ContactKind::UnilateralSoc)",
                reason: "they need a conic solver: choose BackendChoice::Clarabel, or use ContactKind::unilateral \
                         (linearised cone) with the active-set backend",
            });
        }
        let assembler = QpAssembler::with_cones(&layout, n_eq, n_in, &cone_sizes);
        let mut backend: Box<dyn QpBackend> = match &b.backend {
            BackendChoice::ActiveSet(s) => Box::new(ActiveSetBackend::new(s.clone())?),
            BackendChoice::Clarabel(s) => Box::new(ClarabelBackend::new(s.clone())?),
        };
        backend.setup(assembler.dims())?;

        let output = StepOutput {
            status: SolveStatus::InvalidInput,
            fallback: true,
            objective: f64::NAN,
            iterations: 0,
            primal_residual: 0.0,
            x: vec![0.0; layout.n()],
            entities: b
                .entities
                .iter()
                .map(|e| EntityOutput {
                    name: e.name.clone(),
                    acceleration: vec![0.0; e.model.nv],
                    torques: vec![0.0; e.model.nv],
                })
                .collect(),
            contacts: b
                .contacts
                .iter()
                .zip(&contacts)
                .map(|(s, c)| ContactOutput {
                    name: s.name().to_string(),
                    active: c.active,
                    coefficients: vec![0.0; c.contact.n_coefficients()],
                    points_world: vec![Vec3::ZERO; c.contact.n_points()],
                    point_forces_world: vec![Vec3::ZERO; c.contact.n_points()],
                    wrench_world: Force::ZERO,
                    reaction_world: Force::ZERO,
                    wrench_contact: Force::ZERO,
                    frame_placement: Se3::IDENTITY,
                })
                .collect(),
            collisions: b
                .avoidances
                .iter()
                .map(|p| collision::initial_output(&p.name))
                .collect(),
            task_costs: tasks
                .iter()
                .map(|t| TaskCost {
                    name: t.name.clone(),
                    value: 0.0,
                })
                .collect(),
            timings: StepTimings::default(),
        };

        Ok(Controller {
            layout,
            entities,
            contact_names: b.contacts.iter().map(|c| c.name().to_string()).collect(),
            contacts,
            tasks,
            com_dampers,
            collisions,
            cascade,
            assembler,
            backend,
            contact_stiffness: g.stiffness,
            diagonal_regularisation: b.diagonal_regularisation,
            kinematic_only: b.kinematic_only,
            cost_scratch: vec![0.0; max_rows],
            output,
        })
    }

    /// The variable layout of the QP.
    pub fn layout(&self) -> &VariableLayout {
        &self.layout
    }

    /// The output of the last step.
    pub fn output(&self) -> &StepOutput {
        &self.output
    }

    /// The QP of the last step (after assembly).
    pub fn problem(&self) -> &mrqp_qp::QpProblem {
        self.assembler.problem()
    }

    /// The entity's `Data` as left by the last step (kinematics of the last state).
    pub fn data(&self, entity: usize) -> Option<&Data> {
        self.entities.get(entity).map(|e| &e.data)
    }

    /// The entity's model.
    pub fn model(&self, entity: usize) -> Option<&Arc<Model>> {
        self.entities.get(entity).map(|e| &e.model)
    }

    /// The index of the entity named `name` (builder order).
    pub fn entity_index(&self, name: &str) -> Option<usize> {
        self.output.entities.iter().position(|e| e.name == name)
    }

    /// The contact of index `contact` (builder order).
    pub fn contact(&self, contact: usize) -> Option<&Contact> {
        self.contacts.get(contact).map(|c| &c.contact)
    }

    /// The index of the contact named `name` (builder order).
    pub fn contact_index(&self, name: &str) -> Option<usize> {
        self.contact_names.iter().position(|n| n == name)
    }

    /// Whether contact `contact` is active.
    pub fn contact_active(&self, contact: usize) -> Option<bool> {
        self.contacts.get(contact).map(|c| c.active)
    }

    /// Makes (`true`) or breaks (`false`) contact `contact` (builder order) from the next step on, without
    /// rebuilding anything. A contact that becomes active is anchored where it is at that step. CoM bound
    /// dampers using it recompute their polygon. Allocation-free. Error: unknown index.
    pub fn set_contact_active(&mut self, contact: usize, active: bool) -> Result<(), ControllerError> {
        let c = self
            .contacts
            .get_mut(contact)
            .ok_or(ControllerError::InvalidSetting {
                what: "contact index",
                reason: "no such contact",
            })?;
        if c.active == active {
            return Ok(());
        }
        c.active = active;
        c.anchor = None;
        if active && !self.kinematic_only {
            c.bounds.lower.copy_from_slice(&c.kind_bounds.lower);
            c.bounds.upper.copy_from_slice(&c.kind_bounds.upper);
        } else {
            zero_bounds(&mut c.bounds);
        }
        for d in &mut self.com_dampers {
            if d.support.contains(&contact) {
                d.dirty = true;
            }
        }
        self.backend.reset_warm_start();
        Ok(())
    }

    /// The anchor placement the contact's frame is held at, once set: `world_from_frame` for an
    /// environment contact, `frame_b_from_frame_a` for an entity contact.
    pub fn contact_anchor(&self, contact: usize) -> Option<Se3> {
        self.contacts.get(contact).and_then(|c| c.anchor)
    }

    /// Sets the anchor of contact `contact` (builder order; see [`Self::contact_anchor`]). Error: unknown
    /// index or non-finite placement.
    pub fn set_contact_anchor(&mut self, contact: usize, anchor: Se3) -> Result<(), ControllerError> {
        if !anchor.is_finite() {
            return Err(ControllerError::InvalidSetting {
                what: "contact anchor",
                reason: "must be finite",
            });
        }
        let c = self
            .contacts
            .get_mut(contact)
            .ok_or(ControllerError::InvalidSetting {
                what: "contact index",
                reason: "no such contact",
            })?;
        c.anchor = Some(anchor);
        Ok(())
    }

    /// Forgets every contact anchor: the next step anchors each contact where its frame is.
    pub fn reset_contact_anchors(&mut self) {
        for c in &mut self.contacts {
            c.anchor = None;
        }
    }

    /// Signed distances (m, positive inside) of the CoM's ground projection to the edges of the support
    /// polygon of CoM bound damper `damper` (builder order) at the last step; `+∞` for unused rows.
    pub fn com_bound_distances(&self, damper: usize) -> Option<&[f64]> {
        self.com_dampers.get(damper).map(|d| d.damper.distances())
    }

    /// The first stage of the cascade, to set its references between steps.
    pub fn first_stage_mut(&mut self) -> Option<&mut Controller> {
        self.cascade.as_mut().map(|c| c.stage.as_mut())
    }

    /// The first stage of the cascade.
    pub fn first_stage(&self) -> Option<&Controller> {
        self.cascade.as_ref().map(|c| c.stage.as_ref())
    }

    fn task_mut(&mut self, name: &str) -> Option<&mut TaskKind> {
        self.tasks
            .iter_mut()
            .find(|t| t.name == name)
            .map(|t| &mut t.kind)
    }

    /// The CoM task named `name` (to change its target, gains, weights between steps).
    pub fn com_task_mut(&mut self, name: &str) -> Option<&mut ComTask> {
        match self.task_mut(name) {
            Some(TaskKind::Com(t)) => Some(t),
            _ => None,
        }
    }

    /// The posture task named `name`.
    pub fn posture_task_mut(&mut self, name: &str) -> Option<&mut PostureTask> {
        match self.task_mut(name) {
            Some(TaskKind::Posture(t)) => Some(t),
            _ => None,
        }
    }

    /// The frame pose task named `name`.
    pub fn frame_pose_task_mut(&mut self, name: &str) -> Option<&mut FramePoseTask> {
        match self.task_mut(name) {
            Some(TaskKind::FramePose(t)) => Some(t.as_mut()),
            _ => None,
        }
    }

    /// The frame position task named `name`.
    pub fn frame_position_task_mut(&mut self, name: &str) -> Option<&mut FramePositionTask> {
        match self.task_mut(name) {
            Some(TaskKind::FramePosition(t)) => Some(t.as_mut()),
            _ => None,
        }
    }

    /// The frame orientation task named `name`.
    pub fn frame_orientation_task_mut(&mut self, name: &str) -> Option<&mut FrameOrientationTask> {
        match self.task_mut(name) {
            Some(TaskKind::FrameOrientation(t)) => Some(t.as_mut()),
            _ => None,
        }
    }

    /// The relative pose task named `name`.
    pub fn relative_pose_task_mut(&mut self, name: &str) -> Option<&mut RelativePoseTask> {
        match self.task_mut(name) {
            Some(TaskKind::Relative { task, .. }) => Some(task.as_mut()),
            _ => None,
        }
    }

    /// The momentum task named `name`.
    pub fn momentum_task_mut(&mut self, name: &str) -> Option<&mut MomentumTask> {
        match self.task_mut(name) {
            Some(TaskKind::Momentum(t)) => Some(t),
            _ => None,
        }
    }

    /// The mirrored hand task named `name`.
    pub fn mirrored_hand_task_mut(&mut self, name: &str) -> Option<&mut MirroredHandTask> {
        match self.task_mut(name) {
            Some(TaskKind::Mirror(t)) => Some(t.as_mut()),
            _ => None,
        }
    }

    /// The joint torque task named `name`.
    pub fn joint_torque_task_mut(&mut self, name: &str) -> Option<&mut HumanTorqueTask> {
        match self.task_mut(name) {
            Some(TaskKind::Torque(t)) => Some(t),
            _ => None,
        }
    }

    /// The force regularisation task named `name`.
    pub fn force_regularisation_mut(&mut self, name: &str) -> Option<&mut ForceRegularisationTask> {
        match self.task_mut(name) {
            Some(TaskKind::Force(t)) => Some(t),
            _ => None,
        }
    }

    /// The force-rate regularisation named `name` (its weight and per-row weights; its target is rewritten
    /// every step with the last successful coefficients).
    pub fn force_rate_regularisation_mut(&mut self, name: &str) -> Option<&mut ForceRegularisationTask> {
        match self.task_mut(name) {
            Some(TaskKind::ForceRate(t)) => Some(&mut t.task),
            _ => None,
        }
    }

    /// Forgets the backend's warm start (and the first stage's).
    pub fn reset_warm_start(&mut self) {
        self.backend.reset_warm_start();
        if let Some(c) = &mut self.cascade {
            c.stage.reset_warm_start();
        }
    }

    fn fail(&mut self, status: SolveStatus) {
        let out = &mut self.output;
        out.status = status;
        out.fallback = true;
        out.objective = f64::NAN;
        out.primal_residual = 0.0;
        out.iterations = 0;
        out.x.fill(0.0);
    }

    /// One control tick from the entities' states (builder order). See the [type docs](Self).
    ///
    /// Errors (typed, nothing changed in the output): wrong number of states, wrong lengths, NaN or
    /// infinite values, a state the dynamics reject (non-unit quaternion). A failed solve (of either stage
    /// of a cascade) is not an error: the output then has `fallback = true` and the failing status.
    pub fn step(&mut self, states: &[EntityInput<'_>]) -> Result<&StepOutput, ControllerError> {
        let t0 = Instant::now();
        self.check_states(states)?;

        // 0. First stage of the cascade.
        let mut stage_failed = None;
        if let Some(c) = &mut self.cascade {
            let mut inputs = [states[c.entity]; MAX_STAGE_ENTITIES];
            let n = c.stage_map.len().min(MAX_STAGE_ENTITIES);
            for (k, &e) in c.stage_map.iter().take(n).enumerate() {
                inputs[k] = states[e];
            }
            let out = c.stage.step(&inputs[..n])?;
            if out.fallback {
                stage_failed = Some(out.status);
            } else {
                for (b, o) in c.imposed.iter_mut().zip(&out.entities) {
                    b.lower.copy_from_slice(&o.acceleration);
                    b.upper.copy_from_slice(&o.acceleration);
                }
            }
        }
        let t_stage = Instant::now();

        // 1. Dynamics and kinematics per entity.
        for (i, (e, s)) in self.entities.iter_mut().zip(states).enumerate() {
            let err = |source| ControllerError::Dynamics { entity: i, source };
            crba(&e.model, &mut e.data, s.q).map_err(err)?;
            e.m.copy_from(e.data.mass_matrix());
            nonlinear_effects(&e.model, &mut e.data, s.q, s.v).map_err(err)?;
            e.b.copy_from_slice(&e.data.tau);
            prepare_entity(&e.model, &mut e.data, &e.scratch, s.q, s.v, e.centroidal)?;
        }
        let t1 = Instant::now();

        // 2. Contacts: Jacobians, JᵀG, kinematic rows.
        let kp = self.contact_stiffness;
        for c in &mut self.contacts {
            let e = &self.entities[c.entity];
            c.frame.update(&e.model, &e.data)?;
            let placement = c.frame.placement;
            c.contact.wrench_matrix_into(
                Side::A,
                &placement,
                placement.translation,
                c.wrench_map.as_mut(),
            )?;
            transpose_product(c.frame.jacobian.as_ref(), c.wrench_map.as_ref(), &mut c.jt_g);
            let side_a = SurfaceSide {
                jacobian: c.frame.jacobian.as_ref(),
                drift: c.frame.drift,
                velocity: c.frame.velocity,
                placement,
            };
            match &mut c.other {
                None => {
                    c.rows.update_surface(&side_a, None)?;
                    let anchor = *c.anchor.get_or_insert(placement);
                    let ep = placement.translation - anchor.translation;
                    let er = log3(&(placement.rotation * anchor.rotation.transpose()));
                    let rows = &mut c.rows.rows;
                    for i in 0..3 {
                        rows.lower[i] -= kp * ep[i];
                        rows.upper[i] -= kp * ep[i];
                        rows.lower[3 + i] -= kp * er[i];
                        rows.upper[3 + i] -= kp * er[i];
                    }
                }
                Some(o) => {
                    let eb = &self.entities[o.entity];
                    o.frame.update(&eb.model, &eb.data)?;
                    let world_from_b = o.frame.placement;
                    let anchor = *c.anchor.get_or_insert_with(|| world_from_b.inverse() * placement);
                    let attached = world_from_b * anchor;
                    let r = attached.translation - world_from_b.translation;
                    let (vel, drift) = attached_point(&o.frame, r, o.point_jacobian.as_mut());
                    c.contact.wrench_matrix_into(
                        Side::A,
                        &placement,
                        attached.translation,
                        o.wrench_map.as_mut(),
                    )?;
                    transpose_product(o.point_jacobian.as_ref(), o.wrench_map.as_ref(), &mut o.jt_g);
                    let side_b = SurfaceSide {
                        jacobian: o.point_jacobian.as_ref(),
                        drift,
                        velocity: vel,
                        placement: attached,
                    };
                    c.rows.update_surface(&side_a, Some(&side_b))?;
                }
            }
            if !c.active || c.imposed_only {
                c.rows.rows.lower.fill(f64::NEG_INFINITY);
                c.rows.rows.upper.fill(f64::INFINITY);
            }
        }

        // 3. Dynamics rows, dampers, tasks.
        let empty = empty_term();
        for (e, s) in self.entities.iter_mut().zip(states) {
            let mut terms = [empty; MAX_CONTACTS_PER_ENTITY];
            let k = fill_terms(&e.contacts, &self.contacts, &mut terms);
            e.dynamics.update(e.m.as_ref(), &e.b, &terms[..k])?;
            if let Some(d) = &mut e.damper {
                d.update(s.q, s.v)?;
            }
        }
        for d in &mut self.com_dampers {
            if d.dirty {
                d.points.clear();
                for &c in &d.support {
                    let rt = &self.contacts[c];
                    if !rt.active {
                        continue;
                    }
                    for p in rt.contact.surface().points() {
                        let w = rt.frame.placement.act_point(*p);
                        d.points.push([w.x, w.y]);
                    }
                }
                d.normals.clear();
                d.offsets.clear();
                match d.polygon.update_from_points(&d.points) {
                    Ok(()) => {
                        for h in d.polygon.half_planes() {
                            // SupportPolygon: n · p ≤ o inside; the damper: a · c ≥ b inside.
                            d.normals.push([-h.normal[0], -h.normal[1]]);
                            d.offsets.push(-h.offset);
                        }
                    }
                    Err(ContactError::DegeneratePolygon { .. } | ContactError::EmptyPolygon) => {}
                    Err(err) => return Err(err.into()),
                }
                d.damper.set_polygon(&d.normals, &d.offsets)?;
                d.dirty = false;
            }
            d.damper.update(&self.entities[d.entity].data)?;
        }
        self.collisions.update(&self.entities)?;
        for t in &mut self.tasks {
            let e = &self.entities[t.entity];
            match &mut t.kind {
                TaskKind::Com(task) => task.update(&e.model, &e.data)?,
                TaskKind::Posture(task) => {
                    let s = &states[t.entity];
                    task.update(&e.model, s.q, s.v)?
                }
                TaskKind::FramePose(task) => task.update(&e.model, &e.data)?,
                TaskKind::FramePosition(task) => task.update(&e.model, &e.data)?,
                TaskKind::FrameOrientation(task) => task.update(&e.model, &e.data)?,
                TaskKind::Relative { task, other } => {
                    let o = &self.entities[*other];
                    task.update(&e.model, &e.data, &o.model, &o.data)?
                }
                TaskKind::Momentum(task) => task.update(&e.model, &e.data)?,
                TaskKind::Mirror(task) => task.update(&e.model, &e.data)?,
                TaskKind::Torque(task) => {
                    let mut terms = [empty; MAX_CONTACTS_PER_ENTITY];
                    let k = fill_terms(&e.contacts, &self.contacts, &mut terms);
                    task.update(e.m.as_ref(), &e.b, &terms[..k])?
                }
                TaskKind::Force(_) => {}
                TaskKind::ForceRate(r) => {
                    if r.primed {
                        r.task.set_target(&r.previous)?;
                    }
                }
            }
        }
        let t2 = Instant::now();

        // 4. Assembly.
        let asm = &mut self.assembler;
        asm.clear();
        for t in &self.tasks {
            if let TaskKind::ForceRate(r) = &t.kind
                && !r.primed
            {
                continue;
            }
            asm.add_task(t.kind.rows())?;
        }
        for e in &self.entities {
            if !self.kinematic_only {
                asm.add_equality(&e.dynamics.unactuated)?;
                asm.add_inequality(&e.dynamics.actuated)?;
                if let Some(tb) = &e.dynamics.torque_bounds {
                    asm.add_bounds(tb)?;
                }
            }
            if let Some(d) = &e.damper {
                asm.add_bounds(&d.bounds)?;
            }
        }
        for d in &self.com_dampers {
            asm.add_inequality(&d.damper.rows)?;
        }
        for rows in self.collisions.rows() {
            asm.add_inequality(rows)?;
        }
        for c in &self.contacts {
            asm.add_inequality(&c.rows.rows)?;
            asm.add_bounds(&c.bounds)?;
            for cone in &c.cones {
                asm.add_cone(cone, &[0.0; 3])?;
            }
        }
        if let Some(c) = &self.cascade {
            for b in &c.imposed {
                asm.add_bounds(b)?;
            }
        }
        asm.add_diagonal_regularisation(self.diagonal_regularisation)?;
        let problem = asm.finish()?;
        let t3 = Instant::now();

        // 5. Solve (not when the first stage failed: its status is the step's).
        match stage_failed {
            Some(status) => {
                self.fail(status);
                self.backend.reset_warm_start();
            }
            None => {
                let out = &mut self.output;
                let report = self.backend.solve(problem, &mut out.x);
                if report.status.is_solved() && out.x.iter().all(|v| v.is_finite()) {
                    out.status = report.status;
                    out.iterations = report.iterations;
                    out.fallback = false;
                    out.objective = report.objective;
                    out.primal_residual = report.primal_residual;
                } else {
                    self.fail(report.status);
                    self.output.iterations = report.iterations;
                    // A certified infeasible solve leaves a working set that is still dual feasible and
                    // makes a repeat of the infeasibility cheap (measured on the squat QP: 154 working-set
                    // changes cold, 1 warm); other failures may leave a bad one.
                    if report.status != SolveStatus::PrimalInfeasible {
                        self.backend.reset_warm_start();
                    }
                }
            }
        }
        let t4 = Instant::now();

        // 6. Output; the force-rate regularisations remember this step's forces.
        self.write_outputs()?;
        if !self.output.fallback {
            for t in &mut self.tasks {
                if let TaskKind::ForceRate(r) = &mut t.kind {
                    let mut k = 0;
                    for &c in &r.contacts {
                        let cols = self.layout.block(VariableBlock::Force(c))?;
                        let n = cols.len();
                        r.previous[k..k + n].copy_from_slice(&self.output.x[cols]);
                        k += n;
                    }
                    r.primed = true;
                }
            }
        }
        let t5 = Instant::now();
        self.output.timings = StepTimings {
            first_stage: t_stage - t0,
            dynamics: t1 - t_stage,
            rows: t2 - t1,
            assembly: t3 - t2,
            solve: t4 - t3,
            output: t5 - t4,
            total: t5 - t0,
        };
        Ok(&self.output)
    }

    /// Accelerations, torques, wrenches and task costs from `output.x` (zeros on fallback).
    fn write_outputs(&mut self) -> Result<(), ControllerError> {
        let empty = empty_term();
        let out = &mut self.output;
        for (i, (e, o)) in self.entities.iter().zip(&mut out.entities).enumerate() {
            let acc = self.layout.block(VariableBlock::Acceleration(i))?;
            o.acceleration.copy_from_slice(&out.x[acc]);
            let mut terms = [empty; MAX_CONTACTS_PER_ENTITY];
            let k = fill_terms(&e.contacts, &self.contacts, &mut terms);
            e.dynamics
                .torques(&self.layout, &out.x, &terms[..k], &mut o.torques)?;
        }
        for (i, (c, o)) in self.contacts.iter().zip(&mut out.contacts).enumerate() {
            let lam = &out.x[self.layout.block(VariableBlock::Force(i))?];
            o.active = c.active;
            o.coefficients.copy_from_slice(lam);
            let placement = c.frame.placement;
            o.frame_placement = placement;
            c.contact.points_into(&placement, &mut o.points_world)?;
            c.contact
                .point_forces_into(Side::A, lam, &placement, &mut o.point_forces_world)?;
            o.wrench_world = c.contact.wrench(Side::A, lam, &placement, Vec3::ZERO)?;
            o.reaction_world = c.contact.wrench(Side::B, lam, &placement, Vec3::ZERO)?;
            o.wrench_contact = c
                .contact
                .wrench(Side::A, lam, &c.contact_from_frame, Vec3::ZERO)?;
        }
        self.collisions.write_outputs(&mut out.collisions);
        for (t, o) in self.tasks.iter().zip(&mut out.task_costs) {
            o.value = match &t.kind {
                _ if out.fallback => f64::NAN,
                // Not in the QP before a first successful step.
                TaskKind::ForceRate(r) if !r.primed => 0.0,
                k => 0.5 * k.rows().cost_with(&out.x, &mut self.cost_scratch)?,
            };
        }
        Ok(())
    }

    fn check_states(&self, states: &[EntityInput<'_>]) -> Result<(), ControllerError> {
        if states.len() != self.entities.len() {
            return Err(ControllerError::StateCount {
                expected: self.entities.len(),
                got: states.len(),
            });
        }
        for (i, (e, s)) in self.entities.iter().zip(states).enumerate() {
            for (what, x, n) in [("q", s.q, e.model.nq), ("v", s.v, e.model.nv)] {
                if x.len() != n {
                    return Err(ControllerError::StateLength {
                        entity: i,
                        what,
                        expected: n,
                        got: x.len(),
                    });
                }
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(ControllerError::NonFiniteState { entity: i, what });
                }
            }
        }
        Ok(())
    }
}

/// `out = jᵀ w` (j: 6 × nv, w: 6 × m, out: nv × m).
fn transpose_product(j: MatRef<'_, f64>, w: MatRef<'_, f64>, out: &mut Mat<f64>) {
    for col in 0..w.ncols() {
        for r in 0..j.ncols() {
            let mut s = 0.0;
            for i in 0..6 {
                s += j[(i, r)] * w[(i, col)];
            }
            out[(r, col)] = s;
        }
    }
}

/// The point rigidly attached to frame `b` at offset `r` (world axes, m): writes its LOCAL_WORLD_ALIGNED
/// Jacobian (`J_lin + J_ang × r` column-wise, `J_ang`) into `jac` and returns its velocity
/// `[v + ω × r; ω]` and classical drift `[a + α × r + ω × (ω × r); α]`.
fn attached_point(b: &FrameState, r: Vec3, mut jac: faer::MatMut<'_, f64>) -> (Motion, Motion) {
    let jb = b.jacobian.as_ref();
    for c in 0..jb.ncols() {
        let w = Vec3::new(jb[(3, c)], jb[(4, c)], jb[(5, c)]);
        let l = Vec3::new(jb[(0, c)], jb[(1, c)], jb[(2, c)]) + w.cross(r);
        jac[(0, c)] = l.x;
        jac[(1, c)] = l.y;
        jac[(2, c)] = l.z;
        jac[(3, c)] = w.x;
        jac[(4, c)] = w.y;
        jac[(5, c)] = w.z;
    }
    let (v, w) = (b.velocity.linear, b.velocity.angular);
    let (a, al) = (b.drift.linear, b.drift.angular);
    (
        Motion::new(v + w.cross(r), w),
        Motion::new(a + al.cross(r) + w.cross(w.cross(r)), al),
    )
}

fn empty_term() -> ContactTerm<'static> {
    ContactTerm {
        contact: 0,
        sign: 1.0,
        jt_g: MatRef::from_column_major_slice(&[], 0, 0),
    }
}

/// The contact terms of an entity's dynamics rows: `+JᵀG` of each contact it carries (side A), `−J_PᵀW_P` of
/// each contact it is the other side of.
fn fill_terms<'a>(
    ids: &[(usize, Side)],
    contacts: &'a [ContactRt],
    out: &mut [ContactTerm<'a>; MAX_CONTACTS_PER_ENTITY],
) -> usize {
    for (k, &(c, side)) in ids.iter().enumerate() {
        let jt_g = match (side, &contacts[c].other) {
            (Side::B, Some(o)) => o.jt_g.as_ref(),
            _ => contacts[c].jt_g.as_ref(),
        };
        out[k] = ContactTerm {
            contact: c,
            sign: side.sign(),
            jt_g,
        };
    }
    ids.len()
}
