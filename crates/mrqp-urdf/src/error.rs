//! The error type of the URDF reader and writer.

use std::fmt;
use std::path::{Path, PathBuf};

use mrqp_dynamics::ModelError;

/// Where in a URDF document something is: 1-based line and column (the column counts characters), and the
/// file when the document came from [`crate::load_file`].
///
/// Displayed as `path:line:column` for a file, `line L, column C` for a string.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file, when the document was read from one.
    pub file: Option<PathBuf>,
    /// Line (1-based).
    pub line: u32,
    /// Column (1-based, in characters).
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(p) => write!(f, "{}:{}:{}", p.display(), self.line, self.column),
            None => write!(f, "line {}, column {}", self.line, self.column),
        }
    }
}

/// Everything that can go wrong when reading or writing URDF. Each variant says where (a [`Location`]) and
/// which link or joint is at fault.
///
/// # When each variant occurs
///
/// - [`UrdfError::Io`]: [`crate::load_file`] cannot read the file (missing, unreadable, not UTF-8).
/// - [`UrdfError::Xml`]: the text is not well-formed XML (unclosed or mismatched tags, unquoted attributes,
///   unknown entities, several root elements ...).
/// - [`UrdfError::NotARobot`]: well-formed XML whose root element is not `<robot>`.
/// - [`UrdfError::MissingAttribute`], [`UrdfError::MissingElement`], [`UrdfError::DuplicateElement`],
///   [`UrdfError::InvalidNumber`], [`UrdfError::ConflictingAttributes`]: a URDF element is incomplete or
///   malformed (for example `<mass>` without `value`, a revolute joint without `<limit>`, `xyz="1 2"`, NaN or
///   infinite numbers, both `rpy` and `quat_xyzw`).
/// - [`UrdfError::UnknownJointType`]: a `type` that URDF does not define (urdfdom rejects them too,
///   `spherical` included).
/// - [`UrdfError::UnsupportedJointType`]: `floating` and `planar` joints, valid URDF that this crate does not
///   load (they have no [`mrqp_dynamics::JointKind`]).
/// - [`UrdfError::Model`]: the document is valid URDF but not a valid tree for [`mrqp_dynamics::Model`]:
///   a joint names a link that does not exist, a link has two parents, there are several roots or a cycle,
///   duplicate names, negative mass, an inertia tensor that is not positive semi-definite, a zero axis,
///   `lower > upper`. The wrapped [`ModelError`] names the link or joint; `at` points at its element.
/// - [`UrdfError::TooDeep`]: a chain of more than [`crate::MAX_TREE_DEPTH`] joints.
/// - [`UrdfError::Unrepresentable`]: [`crate::write_urdf`] was given a spec that URDF cannot express
///   (a spherical joint, an unbounded revolute or prismatic joint).
///
/// # How to handle them
///
/// They are all input errors: report them (the `Display` text names the file, line, element and link or
/// joint) and fix the URDF; nothing is worth retrying.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file cannot be read.
    #[error("cannot read URDF file '{}': {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{at}: malformed XML: {message}")]
    Xml {
        /// Where the reader stopped.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// The root element is not `<robot>`.
    #[error("{at}: the root element is <{found}>, expected <robot>")]
    NotARobot {
        /// The root element.
        at: Location,
        /// Its name.
        found: String,
    },
    /// A required attribute is missing.
    #[error("{at}: <{element}> in {owner} has no '{attribute}' attribute")]
    MissingAttribute {
        /// The element.
        at: Location,
        /// Element name (`joint`, `mass`, `limit`, ...).
        element: String,
        /// The link, joint or robot it belongs to, e.g. `joint 'knee'`.
        owner: String,
        /// The missing attribute.
        attribute: String,
    },
    /// A required child element is missing.
    #[error("{at}: {owner} has no <{element}> element{}", detail.as_ref().map_or(String::new(), |d| format!(" ({d})")))]
    MissingElement {
        /// The parent element.
        at: Location,
        /// The missing element's name.
        element: String,
        /// The link, joint or robot that lacks it, e.g. `link 'torso'`.
        owner: String,
        /// Why it is required, when that is not obvious.
        detail: Option<String>,
    },
    /// An element that may appear once appears again.
    #[error("{at}: {owner} has a second <{element}> element")]
    DuplicateElement {
        /// The second occurrence.
        at: Location,
        /// Element name.
        element: String,
        /// The link or joint, e.g. `joint 'knee'`.
        owner: String,
    },
    /// A number is malformed, has the wrong count, or is NaN or infinite.
    #[error("{at}: {element}@{attribute} of {owner}: {reason} (value \"{value}\")")]
    InvalidNumber {
        /// The attribute.
        at: Location,
        /// Element name.
        element: String,
        /// Attribute name.
        attribute: String,
        /// The link or joint, e.g. `link 'torso'`.
        owner: String,
        /// The attribute value as written.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// Two attributes that exclude each other are both given (`rpy` and `quat_xyzw`).
    #[error("{at}: <{element}> of {owner} has both '{first}' and '{second}'; use one")]
    ConflictingAttributes {
        /// The element.
        at: Location,
        /// Element name.
        element: String,
        /// The link or joint.
        owner: String,
        /// First attribute.
        first: String,
        /// Second attribute.
        second: String,
    },
    /// A joint type that URDF does not define.
    #[error(
        "{at}: joint '{joint}' has unknown type '{kind}' (URDF types: revolute, continuous, prismatic, fixed, floating, planar)"
    )]
    UnknownJointType {
        /// The joint element.
        at: Location,
        /// Joint name.
        joint: String,
        /// The type as written.
        kind: String,
    },
    /// A URDF joint type that this crate does not load.
    #[error(
        "{at}: joint '{joint}' has type '{kind}', which is not supported (only revolute, continuous, prismatic and fixed are)"
    )]
    UnsupportedJointType {
        /// The joint element.
        at: Location,
        /// Joint name.
        joint: String,
        /// `floating` or `planar`.
        kind: String,
    },
    /// The document does not describe a valid kinematic tree; the model error names the link or joint.
    #[error("{}{source}", at.as_ref().map_or(String::new(), |a| format!("{a}: ")))]
    Model {
        /// The element at fault, when one can be pointed at.
        at: Option<Location>,
        /// What [`mrqp_dynamics::Model::compile`] found.
        #[source]
        source: ModelError,
    },
    /// A link is more joints away from the root than this crate supports (real robots are a few tens deep).
    #[error("{at}: link '{link}' is more than {limit} joints away from the root: the tree is too deep")]
    TooDeep {
        /// The link element.
        at: Location,
        /// The first link found beyond the limit.
        link: String,
        /// The deepest supported chain, in joints.
        limit: usize,
    },
    /// [`crate::write_urdf`] cannot express this spec in URDF.
    #[error("cannot write {what} as URDF: {reason}")]
    Unrepresentable {
        /// The joint or link, e.g. `joint 'neck'`.
        what: String,
        /// Why.
        reason: String,
    },
}

impl From<ModelError> for UrdfError {
    fn from(source: ModelError) -> Self {
        UrdfError::Model { at: None, source }
    }
}

impl UrdfError {
    /// The location of the error in the document, if it has one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            UrdfError::Xml { at, .. }
            | UrdfError::NotARobot { at, .. }
            | UrdfError::MissingAttribute { at, .. }
            | UrdfError::MissingElement { at, .. }
            | UrdfError::DuplicateElement { at, .. }
            | UrdfError::InvalidNumber { at, .. }
            | UrdfError::ConflictingAttributes { at, .. }
            | UrdfError::UnknownJointType { at, .. }
            | UrdfError::UnsupportedJointType { at, .. }
            | UrdfError::TooDeep { at, .. } => Some(at),
            UrdfError::Model { at, .. } => at.as_ref(),
            UrdfError::Io { .. } | UrdfError::Unrepresentable { .. } => None,
        }
    }

    /// Sets the file of the error's location.
    pub(crate) fn in_file(mut self, path: &Path) -> Self {
        let at = match &mut self {
            UrdfError::Xml { at, .. }
            | UrdfError::NotARobot { at, .. }
            | UrdfError::MissingAttribute { at, .. }
            | UrdfError::MissingElement { at, .. }
            | UrdfError::DuplicateElement { at, .. }
            | UrdfError::InvalidNumber { at, .. }
            | UrdfError::ConflictingAttributes { at, .. }
            | UrdfError::UnknownJointType { at, .. }
            | UrdfError::UnsupportedJointType { at, .. }
            | UrdfError::TooDeep { at, .. } => Some(at),
            UrdfError::Model { at, .. } => at.as_mut(),
            UrdfError::Io { .. } | UrdfError::Unrepresentable { .. } => None,
        };
        if let Some(at) = at {
            at.file = Some(path.to_path_buf());
        }
        self
    }
}
