//! [`ControllerBuilder`]: the description of a controller as plain data (entities, contacts, tasks,
//! constraints, settings). Each `add_*` returns the typed handle of what it added; `build` (in
//! `controller::build`) checks every name, size and handle and allocates the controller.

use mrqp_collision::Geometry;
use mrqp_tasks::DamperParams;

use crate::handle::{CollisionPairId, ComDamperId, ContactId, EntityId, GeometryId, TaskId, new_builder_tag};
use crate::spec::{
    AnyTaskSpec, AvoidanceSpec, BackendChoice, ComDamperSpec, ContactGains, ContactSpec, EntitySpec,
    GeometrySpec, TaskSpec,
};

/// Description of a [`Controller`](crate::Controller); [`build`](Self::build) validates it and allocates
/// everything the steps use.
///
/// ```
/// use std::sync::Arc;
/// use mrqp::dynamics::{InertialSpec, JointKind, ModelSpec, RootJoint};
/// use mrqp::{ControllerBuilder, EntityInput, EntitySpec, Gains, Mat3, Model, Se3, Task, TaskSpec, Vec3};
///
/// // A pendulum on a fixed base: one revolute joint about y, 1 kg at 0.5 m.
/// let mut spec = ModelSpec::new("pendulum")
///     .with_link("base", None)
///     .with_link("arm", Some(InertialSpec { mass: 1.0, com: Vec3::new(0.0, 0.0, -0.5), inertia: Mat3::IDENTITY * 0.01 }))
///     .with_joint("hinge", JointKind::Revolute { axis: Vec3::new(0.0, 1.0, 0.0) }, "base", "arm", Se3::IDENTITY);
/// spec.root_joint = RootJoint::Fixed;
/// let model = Arc::new(Model::compile(&spec)?);
///
/// let mut b = ControllerBuilder::new(0.005);
/// let pendulum = b.add_entity(EntitySpec::robot("pendulum", model.clone()));
/// let hold = TaskSpec::posture("hold", pendulum, vec![0.3], false, Gains::new(100.0, 0.0)?, 1.0);
/// let posture = b.add_task(hold);
/// let mut controller = b.build()?;
///
/// let (q, v) = ([0.0], [0.0]);
/// let out = controller.step(&[EntityInput::new(&q, &v)])?;
/// assert!(out.status.is_solved());
/// assert!((out.entities[0].acceleration[0] - 100.0 * 0.3).abs() < 1e-6); // q̈ = K_p (q* − q)
/// controller.task_mut(posture)?.set_weight(2.0)?; // the handle is typed: a &mut PostureTask
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct ControllerBuilder {
    pub(crate) tag: u32,
    pub(crate) dt: f64,
    pub(crate) entities: Vec<EntitySpec>,
    pub(crate) contacts: Vec<ContactSpec>,
    pub(crate) tasks: Vec<AnyTaskSpec>,
    pub(crate) dampers: Vec<EntityId>,
    pub(crate) com_dampers: Vec<ComDamperSpec>,
    pub(crate) geometries: Vec<GeometrySpec>,
    pub(crate) avoidances: Vec<AvoidanceSpec>,
    pub(crate) kinematic_only: bool,
    pub(crate) cascade: Option<(EntityId, Box<ControllerBuilder>)>,
    pub(crate) backend: BackendChoice,
    pub(crate) contact_gains: ContactGains,
    pub(crate) diagonal_regularisation: f64,
    pub(crate) torque_variables: bool,
}

impl ControllerBuilder {
    /// A controller ticking every `dt` seconds (used by the dampers' one-step look-ahead).
    pub fn new(dt: f64) -> Self {
        ControllerBuilder {
            tag: new_builder_tag(),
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

    /// The control period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The entities, in order.
    pub fn entities(&self) -> &[EntitySpec] {
        &self.entities
    }

    /// The contacts, in order.
    pub fn contacts(&self) -> &[ContactSpec] {
        &self.contacts
    }

    /// Adds an entity (its acceleration block comes after those of the entities added before).
    pub fn add_entity(&mut self, entity: EntitySpec) -> EntityId {
        self.entities.push(entity);
        EntityId::new(self.entities.len() - 1, self.tag)
    }

    /// Adds a contact (with the environment, or between two entities with one shared force block).
    pub fn add_contact(&mut self, contact: ContactSpec) -> ContactId {
        self.contacts.push(contact);
        ContactId::new(self.contacts.len() - 1, self.tag)
    }

    /// Adds a task; its handle gives typed access to it on the controller
    /// ([`Controller::task_mut`](crate::Controller::task_mut)).
    pub fn add_task<T>(&mut self, task: TaskSpec<T>) -> TaskId<T> {
        self.tasks.push(task.into());
        TaskId::new(self.tasks.len() - 1, self.tag)
    }

    /// Adds joint-limit velocity dampers (bounds on the accelerations) to `entity`.
    pub fn add_joint_limit_dampers(&mut self, entity: EntityId) {
        self.dampers.push(entity);
    }

    /// Adds the CoM bound damper of eq. 7 to `entity`: its CoM's ground projection stays inside the support
    /// polygon of the active contacts among `support` (their surface points projected on the ground,
    /// recomputed whenever one of them is made or broken).
    pub fn add_com_bound_damper(
        &mut self,
        entity: EntityId,
        support: &[ContactId],
        params: DamperParams,
    ) -> ComDamperId {
        self.com_dampers.push(ComDamperSpec {
            entity,
            support: support.to_vec(),
            params,
        });
        ComDamperId::new(self.com_dampers.len() - 1, self.tag)
    }

    /// Attaches the convex `geometry` (placed in the frame) to frame `frame` of `entity` under `name`
    /// (unique within the entity), for [`add_collision_avoidance`](Self::add_collision_avoidance).
    pub fn add_collision_geometry(
        &mut self,
        entity: EntityId,
        frame: impl Into<String>,
        name: impl Into<String>,
        geometry: Geometry,
    ) -> GeometryId {
        self.geometries.push(GeometrySpec {
            entity,
            frame: frame.into(),
            name: name.into(),
            geometry,
        });
        GeometryId::new(self.geometries.len() - 1, self.tag)
    }

    /// Keeps geometry `a` away from geometry `b` with a collision velocity damper (one inequality row,
    /// active while their distance is below `params.interaction`; see [`mrqp_tasks::CollisionDamper`]):
    /// between two entities (robot vs human) or within one (self-collision). The pair's distance, witness
    /// points and normal are in [`StepOutput::collisions`](crate::StepOutput), at the handle's index.
    pub fn add_collision_avoidance(
        &mut self,
        name: impl Into<String>,
        a: GeometryId,
        b: GeometryId,
        params: DamperParams,
    ) -> CollisionPairId {
        self.avoidances.push(AvoidanceSpec {
            name: name.into(),
            a,
            b,
            params,
        });
        CollisionPairId::new(self.avoidances.len() - 1, self.tag)
    }

    /// A kinematic controller: no dynamics rows and no contact forces (the force coefficients are held at
    /// zero); the contacts only constrain the motion. The first stage of the cascaded reconstruction.
    pub fn kinematic_only(&mut self) -> &mut Self {
        self.kinematic_only = true;
        self
    }

    /// The cascaded QP-MRQP of the paper (section III-B, method 2): every step first runs `stage` (a
    /// controller on `entity` alone, e.g. [`kinematic_only`](Self::kinematic_only) mocap tracking), then
    /// imposes its accelerations of `entity` as equalities on this controller's acceleration block of
    /// `entity`. The stage's entities are matched to this controller's by name. When the first stage
    /// fails, or the imposed motion is infeasible for the multi-robot QP, the step reports the status and
    /// the fallback command. Reach the stage's tasks with
    /// [`Controller::first_stage_mut`](crate::Controller::first_stage_mut) and the stage builder's handles.
    pub fn cascade(&mut self, entity: EntityId, stage: ControllerBuilder) -> &mut Self {
        self.cascade = Some((entity, Box::new(stage)));
        self
    }

    /// Sets the gains of the kinematic contact rows (default `K_p = K_d = 0`: zero contact acceleration).
    pub fn contact_gains(&mut self, gains: ContactGains) -> &mut Self {
        self.contact_gains = gains;
        self
    }

    /// Sets the `ε` added to the whole diagonal of `H` (default 0).
    ///
    /// The active-set backend handles a positive semi-definite `H` itself (proximal iterations, no bias), and
    /// measured on JVRC-1 standing, `ε = 1e-8` makes its equality rows 10⁴ times less accurate (residual
    /// 9e-7 instead of 6e-11: the free-flyer rotations, which no task covers, then look definite and are
    /// factorised with a condition number ~1e11). Use it for backends that need a definite `H`.
    pub fn diagonal_regularisation(&mut self, epsilon: f64) -> &mut Self {
        self.diagonal_regularisation = epsilon;
        self
    }

    /// Keeps the actuated torques as QP variables (`x = [q̈ | τ | λ]`, the actuated rows of the dynamics become
    /// equalities `M q̈ + b − Σ JᵀGλ − τ = 0` and the torque limits box bounds on `τ`) instead of eliminating
    /// them (the default: the actuated rows are the inequalities `τ_min ≤ M q̈ + b − Σ JᵀGλ ≤ τ_max`). The
    /// optimum is the same; the QP is larger. Ignored by a [`kinematic_only`](Self::kinematic_only)
    /// controller, which has no dynamics rows.
    pub fn torques_as_variables(&mut self) -> &mut Self {
        self.torque_variables = true;
        self
    }

    /// Chooses the QP backend (default: active set with default settings).
    pub fn backend(&mut self, backend: BackendChoice) -> &mut Self {
        self.backend = backend;
        self
    }
}
