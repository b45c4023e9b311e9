//! [`ControllerError`]: invalid controller descriptions and invalid per-tick inputs.

use mrqp_collision::CollisionError;
use mrqp_contact::ContactError;
use mrqp_dynamics::DynamicsError;
use mrqp_qp::{AssemblyError, QpError};
use mrqp_tasks::TaskError;

/// What went wrong while building a [`Controller`](crate::Controller) or in one of its steps.
///
/// Build-time variants name the offending entity, frame or task; a handle of another builder is a
/// [`ForeignHandle`](Self::ForeignHandle), at build time or later. The variants raised by
/// [`Controller::step`](crate::Controller::step) on bad input ([`StateCount`](Self::StateCount),
/// [`StateLength`](Self::StateLength), [`NonFiniteState`](Self::NonFiniteState)) carry only indices and
/// static strings, so reporting them allocates nothing. A failed *solve* is not an error: it is a
/// [`SolveStatus`](mrqp_qp::SolveStatus) in the output, with a fallback command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// A contact or task names an entity that was not added.
    #[error("unknown entity '{0}'")]
    UnknownEntity(String),
    /// A contact or task names a frame that the entity's model does not have.
    #[error("entity '{entity}' has no frame '{frame}'")]
    UnknownFrame {
        /// The entity.
        entity: String,
        /// The missing frame.
        frame: String,
    },
    /// A handle that this controller's builder did not give out (one of another builder's).
    #[error(
        "the {what} handle {index} was not made by this controller's builder (use the handles its own add_* calls returned)"
    )]
    ForeignHandle {
        /// The kind of handle.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// Two entities, contacts or tasks share a name.
    #[error("duplicate {what} name '{name}'")]
    DuplicateName {
        /// `"entity"`, `"contact"` or `"task"`.
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// An entity description is inconsistent with its model.
    #[error("entity '{entity}': {reason}")]
    InvalidEntity {
        /// The entity.
        entity: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A controller setting is out of range.
    #[error("invalid setting {what}: {reason}")]
    InvalidSetting {
        /// The setting.
        what: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// `step` received another number of states than there are entities.
    #[error("{got} states given for {expected} entities")]
    StateCount {
        /// Number of entities.
        expected: usize,
        /// Number of states given.
        got: usize,
    },
    /// A state vector has the wrong length.
    #[error("state of entity {entity}: {what} has length {got}, expected {expected}")]
    StateLength {
        /// Entity index.
        entity: usize,
        /// `"q"` or `"v"`.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A state vector holds NaN or an infinity.
    #[error("state of entity {entity}: {what} is not finite")]
    NonFiniteState {
        /// Entity index.
        entity: usize,
        /// `"q"` or `"v"`.
        what: &'static str,
    },
    /// A dynamics algorithm rejected an entity's state (e.g. a non-unit quaternion).
    #[error("entity {entity}: {source}")]
    Dynamics {
        /// Entity index.
        entity: usize,
        /// The dynamics error.
        #[source]
        source: DynamicsError,
    },
    /// A task or constraint rejected its parameters or inputs.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// A contact description is invalid.
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// A collision geometry or query is invalid.
    #[error(transparent)]
    Collision(#[from] CollisionError),
    /// The QP backend rejected its settings or dimensions.
    #[error(transparent)]
    Qp(#[from] QpError),
    /// The rows did not fit the assembled QP (an internal inconsistency).
    #[error(transparent)]
    Assembly(#[from] AssemblyError),
}
