//! Typed handles: what [`ControllerBuilder`](crate::ControllerBuilder) returns for each entity, contact,
//! task, damper and collision item it is given, and what the [`Controller`](crate::Controller) takes back.
//!
//! A handle is an index in its builder's order plus the builder's identity, so a handle of another builder
//! is refused with [`ControllerError::ForeignHandle`](crate::ControllerError) instead of reaching the wrong
//! item, and a task handle carries the task's type: `controller.task_mut(com)?` is a `&mut ComTask`, with
//! no name lookup and no downcast that can miss.

use std::fmt;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU32, Ordering};

static NEXT_BUILDER: AtomicU32 = AtomicU32::new(1);

/// A new builder identity (never 0).
pub(crate) fn new_builder_tag() -> u32 {
    NEXT_BUILDER.fetch_add(1, Ordering::Relaxed)
}

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident, $what:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub struct $name {
            pub(crate) index: u32,
            pub(crate) builder: u32,
        }

        impl $name {
            pub(crate) fn new(index: usize, builder: u32) -> Self {
                $name {
                    index: index as u32,
                    builder,
                }
            }
            /// The position in the builder's order of this kind of item (the index of its state in
            /// [`Controller::step`](crate::Controller::step)'s input and of its output in
            /// [`StepOutput`](crate::StepOutput)).
            pub fn index(self) -> usize {
                self.index as usize
            }
        }

        impl Handle for $name {
            const WHAT: &'static str = $what;
            fn parts(&self) -> (usize, u32) {
                (self.index as usize, self.builder)
            }
        }
    };
}

/// What every handle has: its index and its builder.
pub(crate) trait Handle {
    /// The kind of item, for error messages.
    const WHAT: &'static str;
    /// `(index, builder)`.
    fn parts(&self) -> (usize, u32);
}

handle!(
    /// An entity (robot, human, object): its acceleration block, state and output.
    EntityId,
    "entity"
);
handle!(
    /// A contact (with the environment or between two entities): its force block, rows and output.
    ContactId,
    "contact"
);
handle!(
    /// A CoM bound damper (eq. 7).
    ComDamperId,
    "CoM bound damper"
);
handle!(
    /// A collision geometry attached to an entity's frame.
    GeometryId,
    "collision geometry"
);
handle!(
    /// A pair of geometries kept apart: its index is that of its output in
    /// [`StepOutput::collisions`](crate::StepOutput).
    CollisionPairId,
    "collision pair"
);

/// A task of type `T` (one of `mrqp_tasks`' tasks, e.g. [`ComTask`](mrqp_tasks::ComTask)).
pub struct TaskId<T> {
    pub(crate) index: u32,
    pub(crate) builder: u32,
    _task: PhantomData<fn() -> T>,
}

impl<T> TaskId<T> {
    pub(crate) fn new(index: usize, builder: u32) -> Self {
        TaskId {
            index: index as u32,
            builder,
            _task: PhantomData,
        }
    }
    /// The task's position in the builder's order (that of its cost in
    /// [`StepOutput::task_costs`](crate::StepOutput)).
    pub fn index(self) -> usize {
        self.index as usize
    }
}

impl<T> Handle for TaskId<T> {
    const WHAT: &'static str = "task";
    fn parts(&self) -> (usize, u32) {
        (self.index as usize, self.builder)
    }
}

impl<T> Clone for TaskId<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for TaskId<T> {}
impl<T> PartialEq for TaskId<T> {
    fn eq(&self, other: &Self) -> bool {
        (self.index, self.builder) == (other.index, other.builder)
    }
}
impl<T> Eq for TaskId<T> {}
impl<T> fmt::Debug for TaskId<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "TaskId<{}>({})", std::any::type_name::<T>(), self.index)
    }
}
