//! [`Controller`]: one multi-robot QP per tick, from the entities' states to accelerations, torques and
//! contact wrenches.
//!
//! Its parts, each in its own module: `resolve` (handles and names checked against the builder), `build`
//! (everything allocated), `contacts` (force blocks, wrench maps, kinematic rows), `tasks` (the cost
//! terms, typed access), `collision` (the collision dampers), `step` (one tick).

use std::sync::Arc;

use faer::Mat;
use mrqp_contact::{Contact, Side, SupportPolygon};
use mrqp_dynamics::spatial::Se3;
use mrqp_dynamics::{Data, Model};
use mrqp_qp::{QpAssembler, QpBackend};
use mrqp_tasks::{BoundRows, ComBoundDamper, DynamicsRows, EntityScratch, JointLimitDamper, VariableLayout};

mod build;
pub(crate) mod collision;
mod cones;
mod contacts;
mod resolve;
mod step;
mod tasks;

pub use cones::{CONE_CUTS_PER_POINT, ExactConeSettings, REFINABLE_CUTS, WrongCut};
pub use contacts::MAX_CONTACTS_PER_ENTITY;
pub use tasks::{TaskAccess, TaskKind};

use crate::error::ControllerError;
use crate::handle::{ComDamperId, ContactId, EntityId, Handle, TaskId};
use crate::output::StepOutput;
use contacts::ContactRt;
use resolve::index_of;
use tasks::TaskRt;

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

/// One entity at run time: its model and data, `M`, `b`, its dynamics rows and joint-limit damper.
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

/// A CoM bound damper and its support polygon (recomputed when a support contact is made or broken).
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

/// The thin multi-robot QP controller (ADR 0006, ADR 0013).
///
/// Built by [`ControllerBuilder::build`](crate::ControllerBuilder::build); every buffer is allocated
/// then. Each [`step`](Self::step):
///
/// 0. with a cascade, the first stage's step on its entity; its accelerations become equality bounds;
/// 1. per entity: `crba` (`M`), `nonlinear_effects` (`b`), then `prepare_entity` (kinematics, Jacobians,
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
/// Every row has one writer: a task's rows its own update, a contact's kinematic rows
/// `ContactKinematicRows::update_surface` (anchor error and make/break included).
///
/// Contacts are made and broken at run time ([`set_contact_active`](Self::set_contact_active)) without
/// rebuilding: an inactive contact's force block is bounded to zero and its kinematic rows (kept in the
/// inequality section) get infinite sides, so the QP's sizes and structure never change.
///
/// A failed solve gives a status and the fallback command of [`StepOutput::fallback`]; invalid input gives
/// a typed error. With the active-set backend a step allocates nothing.
pub struct Controller {
    tag: u32,
    layout: VariableLayout,
    entities: Vec<EntityRt>,
    contacts: Vec<ContactRt>,
    tasks: Vec<TaskRt>,
    com_dampers: Vec<ComDamperRt>,
    collisions: collision::Collisions,
    cascade: Option<Cascade>,
    assembler: QpAssembler,
    backend: Box<dyn QpBackend>,
    diagonal_regularisation: f64,
    kinematic_only: bool,
    cost_scratch: Vec<f64>,
    output: StepOutput,
    /// Wall-time budget of a step's solves, from the step's start (`None`: no limit); see
    /// [`Controller::set_tick_time_limit`].
    tick_limit: Option<std::time::Duration>,
    /// The active-set backend's own `time_limit` setting from the builder (kept under a tick limit).
    backend_limit: Option<std::time::Duration>,
    /// Exact friction cones solved by the active set through cut rows (ADR 0022): whether any contact has
    /// them, their settings, and the count of solves that dates the cuts' last activity.
    has_cuts: bool,
    cone_settings: ExactConeSettings,
    cone_clock: u64,
    /// The answer before a refinement round (n), kept if that round's solve fails.
    cone_x: Vec<f64>,
    /// The inequality rows a refinement round rewrote (capacity: every refinable cut slot).
    cone_rows: Vec<usize>,
}

impl Controller {
    fn index<H: Handle>(&self, h: H, n: usize) -> Result<usize, ControllerError> {
        index_of(&h, self.tag, n)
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

    /// The multipliers of the last step's solve, in the sign convention of [`mrqp_qp::Multipliers`] (sizes of
    /// [`problem`](Self::problem)).
    pub fn multipliers(&self) -> &mrqp_qp::Multipliers {
        self.backend.multipliers()
    }

    /// The active-set backend's working set after the last step's solve (inequality rows and bounds, the
    /// indices of [`mrqp_qp::ActiveConstraint`]); `None` with another backend.
    pub fn working_set(&self) -> Option<&[mrqp_qp::ActiveConstraint]> {
        let backend: &dyn std::any::Any = self.backend.as_ref();
        backend
            .downcast_ref::<mrqp_qp::ActiveSetBackend>()
            .map(|b| b.working_set())
    }

    /// Every contact (surface, kind, force map) in the builder's order: the order of
    /// [`StepOutput::contacts`] and of the layout's force blocks.
    pub fn contacts(&self) -> impl ExactSizeIterator<Item = &Contact> + '_ {
        self.contacts.iter().map(|c| &c.contact)
    }

    /// The entity's `Data` as left by the last step (kinematics of the last state).
    pub fn data(&self, entity: EntityId) -> Result<&Data, ControllerError> {
        Ok(&self.entities[self.index(entity, self.entities.len())?].data)
    }

    /// The entity's model.
    pub fn model(&self, entity: EntityId) -> Result<&Arc<Model>, ControllerError> {
        Ok(&self.entities[self.index(entity, self.entities.len())?].model)
    }

    /// The contact (its surface, kind and force map).
    pub fn contact(&self, contact: ContactId) -> Result<&Contact, ControllerError> {
        Ok(&self.contacts[self.index(contact, self.contacts.len())?].contact)
    }

    /// Whether the contact is active.
    pub fn contact_active(&self, contact: ContactId) -> Result<bool, ControllerError> {
        Ok(self.contacts[self.index(contact, self.contacts.len())?].active)
    }

    /// Makes (`true`) or breaks (`false`) the contact from the next step on, without rebuilding anything.
    /// A contact that becomes active is anchored where it is at that step. CoM bound dampers using it
    /// recompute their polygon. Allocation-free. Error: another builder's handle.
    pub fn set_contact_active(&mut self, contact: ContactId, active: bool) -> Result<(), ControllerError> {
        let c = self.index(contact, self.contacts.len())?;
        if !self.contacts[c].set_active(active, self.kinematic_only) {
            return Ok(());
        }
        for d in &mut self.com_dampers {
            if d.support.contains(&c) {
                d.dirty = true;
            }
        }
        self.backend.reset_warm_start();
        Ok(())
    }

    /// The anchor placement the contact's frame is held at, once set: `world_from_frame` for an
    /// environment contact, `frame_b_from_frame_a` for an entity contact.
    pub fn contact_anchor(&self, contact: ContactId) -> Result<Option<Se3>, ControllerError> {
        Ok(self.contacts[self.index(contact, self.contacts.len())?].anchor)
    }

    /// Sets the anchor of the contact (see [`Self::contact_anchor`]). Error: another builder's handle, or
    /// a non-finite placement.
    pub fn set_contact_anchor(&mut self, contact: ContactId, anchor: Se3) -> Result<(), ControllerError> {
        if !anchor.is_finite() {
            return Err(ControllerError::InvalidSetting {
                what: "contact anchor",
                reason: "must be finite",
            });
        }
        let c = self.index(contact, self.contacts.len())?;
        self.contacts[c].anchor = Some(anchor);
        Ok(())
    }

    /// Forgets every contact anchor: the next step anchors each contact where its frame is.
    pub fn reset_contact_anchors(&mut self) {
        for c in &mut self.contacts {
            c.anchor = None;
        }
    }

    /// Signed distances (m, positive inside) of the CoM's ground projection to the edges of the damper's
    /// support polygon at the last step; `+∞` for unused rows.
    pub fn com_bound_distances(&self, damper: ComDamperId) -> Result<&[f64], ControllerError> {
        Ok(self.com_dampers[self.index(damper, self.com_dampers.len())?]
            .damper
            .distances())
    }

    /// The first stage of the cascade, to set its references between steps (with the stage builder's
    /// handles).
    pub fn first_stage_mut(&mut self) -> Option<&mut Controller> {
        self.cascade.as_mut().map(|c| c.stage.as_mut())
    }

    /// The first stage of the cascade.
    pub fn first_stage(&self) -> Option<&Controller> {
        self.cascade.as_ref().map(|c| c.stage.as_ref())
    }

    /// The task of handle `task`, typed (a `TaskId<ComTask>` gives a `&ComTask`). Error: another builder's
    /// handle.
    pub fn task<T: TaskAccess>(&self, task: TaskId<T>) -> Result<&T, ControllerError> {
        let i = self.index(task, self.tasks.len())?;
        T::get(&self.tasks[i].kind).ok_or(ControllerError::ForeignHandle {
            what: "task",
            index: i,
        })
    }

    /// The task of handle `task`, typed and mutable: its target, weights and gains between steps (the
    /// weights and gains through [`Task`](mrqp_tasks::Task)). Error: another builder's handle.
    pub fn task_mut<T: TaskAccess>(&mut self, task: TaskId<T>) -> Result<&mut T, ControllerError> {
        let i = self.index(task, self.tasks.len())?;
        T::get_mut(&mut self.tasks[i].kind).ok_or(ControllerError::ForeignHandle {
            what: "task",
            index: i,
        })
    }

    /// Forgets the backend's warm start (and the first stage's).
    pub fn reset_warm_start(&mut self) {
        self.backend.reset_warm_start();
        if let Some(c) = &mut self.cascade {
            c.stage.reset_warm_start();
        }
    }
}
