//! The editable description of a kinematic tree, [`ModelSpec`], compiled into an immutable [`crate::Model`].
//!
//! A spec is a set of links (bodies with optional inertia) connected by joints, URDF-style: each joint names
//! its parent and child link and its placement `parent_link_from_joint`. The child link's frame coincides
//! with the joint frame. Exactly one link has no parent joint: the root. The root is attached to the world by
//! [`RootJoint`] (fixed, or a 6-DoF free-flyer as Pinocchio's `JointModelFreeFlyer`).

use mrqp_spatial::{Mat3, Se3, Vec3};

/// How the root link is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RootJoint {
    /// The root link is the world (fixed base); its inertia is ignored, as in Pinocchio.
    Fixed,
    /// A free-flyer joint named `root_joint`: configuration `[x, y, z, qx, qy, qz, qw]` (position of the root
    /// in the world, orientation as a unit quaternion), velocity `[v; ω]` in the root's local frame.
    #[default]
    FreeFlyer,
}

/// Mass properties of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertialSpec {
    /// Mass (kg), `>= 0`.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, in the link frame's orientation (kg·m²); symmetric, PSD.
    pub inertia: Mat3,
}

impl InertialSpec {
    /// A solid cylinder of `mass` (kg), `radius` and `length` (m) whose axis is the link frame's y axis,
    /// centred on the link origin: `I_yy = m r²/2`, `I_xx = I_zz = m (3 r² + L²)/12` (kg·m²).
    pub fn solid_cylinder_y(mass: f64, radius: f64, length: f64) -> Self {
        let axial = 0.5 * mass * radius * radius;
        let transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
        InertialSpec {
            mass,
            com: Vec3::ZERO,
            inertia: Mat3::diag(Vec3::new(transverse, axial, transverse)),
        }
    }
}

/// A link (rigid body).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Unique link name.
    pub name: String,
    /// Mass properties; `None` for a massless link (e.g. a sensor frame).
    pub inertial: Option<InertialSpec>,
}

/// The kind of a joint between two links; axes are unit vectors in the joint frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// No motion: the child is merged into the parent body, and becomes a frame (Pinocchio does the same).
    Fixed,
    /// Rotation about `axis` with position limits (nq 1, nv 1, q in rad).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vec3,
    },
    /// Unbounded rotation about `axis`; as in Pinocchio, q = `[cos θ, sin θ]` (nq 2, nv 1).
    Continuous {
        /// Unit axis in the joint frame.
        axis: Vec3,
    },
    /// Translation along `axis` (nq 1, nv 1, q in m).
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vec3,
    },
    /// Ball joint: q = unit quaternion `[qx, qy, qz, qw]` (nq 4), velocity ω in the child frame (nv 3).
    Spherical,
}

impl JointKind {
    /// Configuration size.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::Continuous { .. } => 2,
            JointKind::Spherical => 4,
        }
    }
    /// Velocity size.
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } | JointKind::Continuous { .. } => 1,
            JointKind::Spherical => 3,
        }
    }
}

/// Limits of a joint, applied to each of its velocity coordinates (URDF `<limit>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m); ignored for continuous and spherical joints.
    pub lower: f64,
    /// Upper position limit (rad or m); ignored for continuous and spherical joints.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s), `> 0`.
    pub velocity: f64,
    /// Effort limit (N·m or N), `>= 0`.
    pub effort: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// A joint connecting `parent` to `child`.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Joint kind and axis.
    pub kind: JointKind,
    /// Name of the parent link.
    pub parent: String,
    /// Name of the child link (its frame is the joint frame).
    pub child: String,
    /// Placement of the joint frame in the parent link frame, at q = neutral.
    pub parent_from_joint: Se3,
    /// Limits (defaults: unbounded).
    pub limits: JointLimits,
}

/// An extra named frame rigidly attached to a link (an operational frame: a sole, a palm, a tool tip).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameSpec {
    /// Unique frame name.
    pub name: String,
    /// Link the frame is attached to.
    pub link: String,
    /// Placement of the frame in the link frame.
    pub link_from_frame: Se3,
}

/// An editable kinematic tree. Build it by hand, from URDF (`mrqp-urdf`) or from the human generator
/// (`mrqp-human`), then [`crate::Model::compile`] it.
///
/// Joint order: the compiled model numbers joints depth-first from the root, visiting the children of a link
/// in the order their joints appear in [`ModelSpec::joints`] (the URDF loader sorts joints by name, as urdfdom,
/// so that `q` is ordered exactly as in Pinocchio).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// Model name.
    pub name: String,
    /// Links.
    pub links: Vec<LinkSpec>,
    /// Joints.
    pub joints: Vec<JointSpec>,
    /// Extra operational frames.
    pub frames: Vec<FrameSpec>,
    /// How the root link attaches to the world.
    pub root_joint: RootJoint,
    /// Gravity acceleration in the world frame (m/s²), default `(0, 0, -9.81)`.
    pub gravity: Vec3,
}

impl ModelSpec {
    /// An empty spec with a free-flyer root and standard gravity.
    pub fn new(name: impl Into<String>) -> Self {
        ModelSpec {
            name: name.into(),
            links: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            root_joint: RootJoint::FreeFlyer,
            gravity: Vec3::new(0.0, 0.0, -9.81),
        }
    }
    /// A single free-floating rigid body (an object such as a pole): one link `link` on a free-flyer root.
    pub fn rigid_body(name: impl Into<String>, link: impl Into<String>, inertial: InertialSpec) -> Self {
        ModelSpec::new(name).with_link(link, Some(inertial))
    }

    /// Adds a link; returns `self` for chaining.
    pub fn with_link(mut self, name: impl Into<String>, inertial: Option<InertialSpec>) -> Self {
        self.links.push(LinkSpec {
            name: name.into(),
            inertial,
        });
        self
    }
    /// Adds a joint; returns `self` for chaining.
    pub fn with_joint(
        mut self,
        name: impl Into<String>,
        kind: JointKind,
        parent: impl Into<String>,
        child: impl Into<String>,
        parent_from_joint: Se3,
    ) -> Self {
        self.joints.push(JointSpec {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            parent_from_joint,
            limits: JointLimits::default(),
        });
        self
    }
    /// Total mass of all links (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().filter_map(|l| l.inertial.map(|i| i.mass)).sum()
    }
    /// The link with this name.
    pub fn link(&self, name: &str) -> Option<&LinkSpec> {
        self.links.iter().find(|l| l.name == name)
    }
    /// The joint with this name.
    pub fn joint(&self, name: &str) -> Option<&JointSpec> {
        self.joints.iter().find(|j| j.name == name)
    }
}
