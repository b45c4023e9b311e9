//! URDF robot descriptions to and from [`mrqp_dynamics::ModelSpec`], read exactly as Pinocchio reads them.
//!
//! [`parse_str`] (no IO) and [`load_file`] read a document into a [`UrdfModel`]: a valid spec and the list of
//! what was [`Ignored`]. [`write_urdf`] writes a spec back. Errors are [`UrdfError`]s that give the line and
//! column of the element at fault and name the link or joint.
//!
//! ```
//! use mrqp_dynamics::{Model, RootJoint};
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/>
//!   <link name="upper">
//!     <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/></inertial>
//!   </link>
//!   <joint name="shoulder" type="revolute">
//!     <origin xyz="0 0 0.5" rpy="0 0 1.57"/>
//!     <parent link="base"/><child link="upper"/>
//!     <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="3"/>
//!   </joint>
//! </robot>"#;
//! let urdf_model = mrqp_urdf::parse_str(urdf, RootJoint::Fixed)?;
//! let model = Model::compile(&urdf_model.spec)?;
//! assert_eq!((model.nq, model.nv), (1, 1));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Conversions (as urdfdom and Pinocchio's `buildModel`)
//!
//! - **Joint order.** urdfdom keeps joints in a `std::map` keyed by name, so Pinocchio visits the children of
//!   a link in byte-wise lexicographic order of their joint names. The spec's joints are sorted by name
//!   ([`sort_joints_by_name`]), so that [`mrqp_dynamics::Model::compile`]'s depth-first numbering, which
//!   visits children in list order, gives Pinocchio's joint order and `q` layout.
//! - **Root.** The root link is attached to the world by the [`mrqp_dynamics::RootJoint`] argument: a
//!   free-flyer named `root_joint` (`pinocchio.JointModelFreeFlyer()`) or fixed.
//! - **`<origin xyz rpy>`**: `R = Rz(yaw) Ry(pitch) Rx(roll)`; a missing origin is the identity. From URDF
//!   1.1 on, `quat_xyzw="x y z w"` may replace `rpy` (normalised, used as is).
//! - **`<axis xyz>`**: default `(1, 0, 0)`, normalised.
//! - **Joint types**: `revolute` (with limits), `continuous` ([`mrqp_dynamics::JointKind::Continuous`],
//!   `nq` 2 as in Pinocchio), `prismatic`, `fixed` (merged into the parent body by the compiled model).
//!   `floating` and `planar` are valid URDF but not supported: [`UrdfError::UnsupportedJointType`].
//!   Any other type (`spherical` included, which urdfdom also rejects) is [`UrdfError::UnknownJointType`].
//! - **`<inertial>`**: mass, centre of mass = origin `xyz`, tensor rotated into the link frame
//!   `I_link = R I Rᵀ` with `R` from the origin's `rpy`. A link without `<inertial>` has `inertial: None`.
//! - **`<limit>`** (urdfdom's rules): revolute and prismatic joints must have one. Before URDF 1.2, `effort`
//!   and `velocity` are required and a missing `lower`/`upper` is 0. From 1.2 on, revolute and prismatic
//!   joints need `lower` and `upper`, and a missing effort or velocity is unbounded (`inf`). A negative
//!   effort or velocity is an error in every version (urdfdom checks it from 1.2 on; before, it would give
//!   the joint empty bounds). A continuous joint without `<limit>` has unbounded effort and velocity; fixed
//!   joints have no limits.
//! - **Numbers** must be finite: NaN and infinities are errors (urdfdom rejects them too).
//! - **Validation.** The spec is compiled once by [`mrqp_dynamics::Model::compile`]: missing parent or child
//!   links, a link with two parents, several roots, cycles, duplicate names, negative masses, inertia tensors
//!   that are not positive semi-definite, zero axes and inverted limits are errors
//!   ([`UrdfError::Model`]) pointing at the element at fault. Pinocchio accepts some of these (negative
//!   masses, inverted limits before URDF 1.2); this crate does not. Chains of more than [`MAX_TREE_DEPTH`]
//!   joints are rejected ([`UrdfError::TooDeep`]).
//!
//! # What it ignores
//!
//! Each ignored element is listed in [`UrdfModel::ignored`] with its owner and line. Ignored elements are not
//! checked, so they never cause an error: in particular mesh file names (`package://...`) are never
//! resolved.
//!
//! - `<visual>` and `<collision>` of links (geometry, materials, meshes);
//! - top-level `<material>`, `<transmission>` and `<gazebo>` elements;
//! - `<mimic>`: a mimic joint is loaded as an ordinary, independent joint (Pinocchio's default);
//! - `<dynamics>` (damping, friction), `<safety_controller>` and `<calibration>` of joints;
//! - the `acceleration`, `deceleration` and `jerk` attributes of `<limit>` (URDF 1.2);
//! - `quat_xyzw` in documents older than URDF 1.1 (as urdfdom);
//! - any other element (`<sensor>`, `<ros2_control>`, unexpanded xacro macros ...), and text content.
//!
//! # Writing
//!
//! [`write_urdf`] writes what [`parse_str`] reads, so that parse → write → parse is the identity on specs
//! (to rounding of `rpy`); spherical joints cannot be written ([`UrdfError::Unrepresentable`]).
//!
//! The text is parsed once, by quick-xml (ADR 0014); none of its types appear in this API.

#![allow(
    clippy::result_large_err,
    reason = "errors are built once, at load time; their fields (location, owner, value) are the diagnostics"
)]

mod error;
mod read;
mod write;
mod xml;

pub use error::{Location, UrdfError};
pub use read::{Ignored, IgnoredKind, MAX_TREE_DEPTH, UrdfModel, load_file, parse_str};
pub use write::write_urdf;

use mrqp_dynamics::ModelSpec;

/// Sorts the joints of a spec by name, byte-wise, as urdfdom stores them.
///
/// [`mrqp_dynamics::Model::compile`] visits the children of a link in the order of `spec.joints`, and
/// Pinocchio visits them in this order, so after this call the compiled model has the joint order and `q`
/// layout that Pinocchio (or [`parse_str`]) gives for the URDF that [`write_urdf`] writes from the spec.
pub fn sort_joints_by_name(spec: &mut ModelSpec) {
    spec.joints
        .sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
}
