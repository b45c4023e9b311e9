//! The controller's tasks: built from their specs, updated each step, reached through typed handles.

use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_tasks::{
    ComTask, ForceRegularisationTask, FrameOrientationTask, FramePoseTask, FramePositionTask, FrameTarget,
    HumanTorqueTask, MirroredHandTask, MomentumTask, PostureTask, RelativePoseTask, Task, TaskRows,
    VariableLayout, WeightsMut,
};

use super::EntityRt;
use super::contacts::{ContactRt, MAX_CONTACTS_PER_ENTITY, empty_term, fill_terms};
use super::resolve::Resolver;
use crate::error::ControllerError;
use crate::spec::{AnyTaskSpec, TaskKindSpec};

/// A task of the controller, of any type.
pub enum TaskKind {
    /// [`ComTask`].
    Com(ComTask),
    /// [`PostureTask`].
    Posture(PostureTask),
    /// [`FramePoseTask`].
    FramePose(Box<FramePoseTask>),
    /// [`FramePositionTask`].
    FramePosition(Box<FramePositionTask>),
    /// [`FrameOrientationTask`].
    FrameOrientation(Box<FrameOrientationTask>),
    /// [`RelativePoseTask`] and its side B's entity.
    Relative {
        /// The task.
        task: Box<RelativePoseTask>,
        /// Side B's entity index.
        other: usize,
    },
    /// [`MomentumTask`].
    Momentum(MomentumTask),
    /// [`MirroredHandTask`].
    Mirror(Box<MirroredHandTask>),
    /// [`HumanTorqueTask`].
    Torque(HumanTorqueTask),
    /// [`ForceRegularisationTask`] over every contact.
    Force(ForceRegularisationTask),
    /// The force-rate regularisation.
    ForceRate(Box<ForceRate>),
}

/// The force-rate regularisation ([`TaskSpec::force_rate`](crate::TaskSpec::force_rate)): identity rows
/// over the chosen contacts' coefficients, whose target is their value at the last successful step.
pub struct ForceRate {
    pub(super) task: ForceRegularisationTask,
    /// The chosen contacts, in row order.
    pub(super) contacts: Vec<usize>,
    /// Their coefficients at the last successful step (the rows' target).
    pub(super) previous: Vec<f64>,
    /// Whether a step has succeeded yet (before that the term is left out of the QP).
    pub(super) primed: bool,
}

/// `$e` for the task `$t` of every variant.
macro_rules! each_task {
    ($kind:expr, $t:ident => $e:expr) => {
        match $kind {
            TaskKind::Com($t) => $e,
            TaskKind::Posture($t) => $e,
            TaskKind::FramePose($t) => $e,
            TaskKind::FramePosition($t) => $e,
            TaskKind::FrameOrientation($t) => $e,
            TaskKind::Relative { task: $t, .. } => $e,
            TaskKind::Momentum($t) => $e,
            TaskKind::Mirror($t) => $e,
            TaskKind::Torque($t) => $e,
            TaskKind::Force($t) => $e,
            TaskKind::ForceRate($t) => $e,
        }
    };
}

/// The weights are the wrapped regularisation's.
impl Task for ForceRate {
    fn rows(&self) -> &TaskRows {
        self.task.rows()
    }
    fn weights_mut(&mut self) -> WeightsMut<'_> {
        self.task.weights_mut()
    }
}

impl TaskKind {
    /// The task as a [`Task`] (rows, weights, gains).
    pub(super) fn task(&self) -> &dyn Task {
        each_task!(self, t => t)
    }
    /// The task as a mutable [`Task`].
    pub(super) fn task_mut(&mut self) -> &mut dyn Task {
        each_task!(self, t => t)
    }
    /// The task's rows.
    pub(super) fn rows(&self) -> &TaskRows {
        self.task().rows()
    }
    /// Whether the rows go into this step's QP (a force-rate term waits for a first successful step).
    pub(super) fn in_qp(&self) -> bool {
        !matches!(self, TaskKind::ForceRate(r) if !r.primed)
    }
}

/// The task types a [`TaskId`](crate::TaskId) can point to: every task of `mrqp_tasks` the controller
/// builds. Sealed (implemented here only).
pub trait TaskAccess: Task + Sized {
    #[doc(hidden)]
    fn get(kind: &TaskKind) -> Option<&Self>;
    #[doc(hidden)]
    fn get_mut(kind: &mut TaskKind) -> Option<&mut Self>;
}

macro_rules! access {
    ($t:ty, $pat:pat => $e:expr) => {
        impl TaskAccess for $t {
            fn get(kind: &TaskKind) -> Option<&Self> {
                match kind {
                    $pat => Some($e),
                    _ => None,
                }
            }
            fn get_mut(kind: &mut TaskKind) -> Option<&mut Self> {
                match kind {
                    $pat => Some($e),
                    _ => None,
                }
            }
        }
    };
}

access!(ComTask, TaskKind::Com(t) => t);
access!(PostureTask, TaskKind::Posture(t) => t);
access!(FramePoseTask, TaskKind::FramePose(t) => t);
access!(FramePositionTask, TaskKind::FramePosition(t) => t);
access!(FrameOrientationTask, TaskKind::FrameOrientation(t) => t);
access!(RelativePoseTask, TaskKind::Relative { task, .. } => task);
access!(MomentumTask, TaskKind::Momentum(t) => t);
access!(MirroredHandTask, TaskKind::Mirror(t) => t);
access!(HumanTorqueTask, TaskKind::Torque(t) => t);

/// Both force terms are [`ForceRegularisationTask`]s (the rate's target is rewritten every step).
impl TaskAccess for ForceRegularisationTask {
    fn get(kind: &TaskKind) -> Option<&Self> {
        match kind {
            TaskKind::Force(t) => Some(t),
            TaskKind::ForceRate(r) => Some(&r.task),
            _ => None,
        }
    }
    fn get_mut(kind: &mut TaskKind) -> Option<&mut Self> {
        match kind {
            TaskKind::Force(t) => Some(t),
            TaskKind::ForceRate(r) => Some(&mut r.task),
            _ => None,
        }
    }
}

/// A task and the entity it belongs to (0 for the force terms, which act on every contact).
pub(super) struct TaskRt {
    pub(super) name: String,
    pub(super) entity: usize,
    pub(super) kind: TaskKind,
}

/// Builds one task from its spec. Errors: foreign handles, unknown frames, contacts named twice, invalid
/// weights or gains.
pub(super) fn build_task(
    t: &AnyTaskSpec,
    r: &Resolver<'_>,
    layout: &VariableLayout,
    entities: &[EntityRt],
    n_contacts: usize,
) -> Result<TaskRt, ControllerError> {
    let model = |e: usize| -> &mrqp_dynamics::Model { &r.builder.entities[e].model };
    let (entity, mut kind) = match &t.kind {
        TaskKindSpec::Com {
            entity,
            target,
            gains,
        } => {
            let e = r.entity(*entity)?;
            let task = ComTask::new(layout, e, model(e), *target, *gains, t.weight)?;
            (e, TaskKind::Com(task))
        }
        TaskKindSpec::Posture {
            entity,
            target,
            skip_free_flyer,
            gains,
        } => {
            let e = r.entity(*entity)?;
            let task = PostureTask::new(layout, e, model(e), target, *skip_free_flyer, *gains, t.weight)?;
            (e, TaskKind::Posture(task))
        }
        TaskKindSpec::FramePose {
            entity,
            frame,
            target,
            gains,
        } => {
            let e = r.entity(*entity)?;
            r.frame(e, frame)?;
            let mut task = FramePoseTask::new(layout, e, model(e), frame, *gains, t.weight)?;
            task.set_target(FrameTarget::fixed(*target))?;
            (e, TaskKind::FramePose(Box::new(task)))
        }
        TaskKindSpec::FramePosition {
            entity,
            frame,
            target,
            gains,
        } => {
            let e = r.entity(*entity)?;
            r.frame(e, frame)?;
            let mut task = FramePositionTask::new(layout, e, model(e), frame, *gains, t.weight)?;
            task.set_target(FrameTarget::fixed(Se3::from_translation(*target)))?;
            (e, TaskKind::FramePosition(Box::new(task)))
        }
        TaskKindSpec::FrameOrientation {
            entity,
            frame,
            target,
            gains,
        } => {
            let e = r.entity(*entity)?;
            r.frame(e, frame)?;
            let mut task = FrameOrientationTask::new(layout, e, model(e), frame, *gains, t.weight)?;
            task.set_target(FrameTarget::fixed(Se3::new(*target, Vec3::ZERO)))?;
            (e, TaskKind::FrameOrientation(Box::new(task)))
        }
        TaskKindSpec::RelativePose { a, b, target, gains } => {
            let ea = r.entity(a.0)?;
            let eb = r.entity(b.0)?;
            r.frame(ea, &a.1)?;
            r.frame(eb, &b.1)?;
            let sides = ((ea, model(ea), a.1.as_str()), (eb, model(eb), b.1.as_str()));
            let mut task = RelativePoseTask::new(layout, sides.0, sides.1, *gains, t.weight)?;
            task.set_target(*target)?;
            let task = Box::new(task);
            (ea, TaskKind::Relative { task, other: eb })
        }
        TaskKindSpec::Momentum { entity, gain } => {
            let e = r.entity(*entity)?;
            let task = MomentumTask::new(layout, e, model(e), *gain, t.weight)?;
            (e, TaskKind::Momentum(task))
        }
        TaskKindSpec::MirroredHand {
            entity,
            frame,
            position_only,
            gains,
        } => {
            let e = r.entity(*entity)?;
            r.frame(e, frame)?;
            let mut task = MirroredHandTask::new(layout, e, model(e), frame, *gains, t.weight)?;
            if *position_only {
                task.set_dim_weights(&[1.0, 1.0, 1.0, 0.0, 0.0, 0.0])?;
            }
            (e, TaskKind::Mirror(Box::new(task)))
        }
        TaskKindSpec::JointTorque { entity } => {
            let e = r.entity(*entity)?;
            let ids: Vec<usize> = entities[e].contacts.iter().map(|&(c, _)| c).collect();
            let task = HumanTorqueTask::new(layout, e, &ids, t.weight)?;
            (e, TaskKind::Torque(task))
        }
        TaskKindSpec::ForceRegularisation => {
            let all: Vec<usize> = (0..n_contacts).collect();
            let task = ForceRegularisationTask::new(layout, &all, t.weight)?;
            (0, TaskKind::Force(task))
        }
        TaskKindSpec::ForceRate { contacts } => {
            let mut ids = Vec::with_capacity(contacts.len());
            for &c in contacts {
                let c = r.contact(c)?;
                if ids.contains(&c) {
                    return Err(ControllerError::InvalidSetting {
                        what: "force-rate regularisation",
                        reason: "names a contact twice",
                    });
                }
                ids.push(c);
            }
            let task = ForceRegularisationTask::new(layout, &ids, t.weight)?;
            let previous = vec![0.0; task.rows().nrows()];
            let rate = ForceRate {
                task,
                contacts: ids,
                previous,
                primed: false,
            };
            (0, TaskKind::ForceRate(Box::new(rate)))
        }
    };
    if let Some(w) = &t.dim_weights {
        kind.task_mut().set_dim_weights(w)?;
    }
    Ok(TaskRt {
        name: t.name.clone(),
        entity,
        kind,
    })
}

/// Every task's rows for this step (after the entities' kinematics and the contacts).
pub(super) fn update_tasks(
    tasks: &mut [TaskRt],
    entities: &[EntityRt],
    contacts: &[ContactRt],
    states: &[crate::EntityInput<'_>],
) -> Result<(), ControllerError> {
    for t in tasks {
        let e = &entities[t.entity];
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
                let o = &entities[*other];
                task.update(&e.model, &e.data, &o.model, &o.data)?
            }
            TaskKind::Momentum(task) => task.update(&e.model, &e.data)?,
            TaskKind::Mirror(task) => task.update(&e.model, &e.data)?,
            TaskKind::Torque(task) => {
                let mut terms = [empty_term(); MAX_CONTACTS_PER_ENTITY];
                let k = fill_terms(&e.contacts, contacts, &mut terms);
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
    Ok(())
}
