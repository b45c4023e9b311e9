//! Names of the configuration and velocity coordinates, one per entry of `q` (nq) and `v` (nv): what a log
//! column or a plot label calls `q[i]` and `v[i]`.
//!
//! A one-coordinate joint (revolute, prismatic) is named by its joint. A joint with several coordinates gets
//! the joint name and a suffix in the order of its slice of `q` or `v` (conventions of [`JointType`]):
//!
//! | joint | `q` suffixes | `v` suffixes |
//! |---|---|---|
//! | free-flyer | `x y z qx qy qz qw` | `vx vy vz wx wy wz` (base frame) |
//! | spherical | `qx qy qz qw` | `wx wy wz` (joint frame) |
//! | revolute, unbounded | `cos sin` | (the joint name) |
//!
//! For example JVRC-1's `q` starts `root_joint_x, root_joint_y, root_joint_z, root_joint_qx, ..., root_joint_qw,
//! R_HIP_P, ...` (the free-flyer is named `root_joint`, as in Pinocchio).
//! Joint names are unique in a compiled [`Model`], so the names are too.

use crate::joint::JointType;
use crate::model::Model;

const FREE_FLYER_Q: [&str; 7] = ["x", "y", "z", "qx", "qy", "qz", "qw"];
const FREE_FLYER_V: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];
const SPHERICAL_Q: [&str; 4] = ["qx", "qy", "qz", "qw"];
const SPHERICAL_V: [&str; 3] = ["wx", "wy", "wz"];
const UNBOUNDED_Q: [&str; 2] = ["cos", "sin"];

fn names(model: &Model, suffixes: fn(&JointType) -> &'static [&'static str], n: usize) -> Vec<String> {
    let mut out = Vec::with_capacity(n);
    for (joint, name) in model.joints.iter().zip(&model.names).skip(1) {
        let s = suffixes(joint);
        if s.is_empty() {
            out.push(name.clone());
        } else {
            out.extend(s.iter().map(|s| format!("{name}_{s}")));
        }
    }
    out
}

/// The name of each configuration coordinate, in `q`'s order (nq names; see the module doc).
pub fn configuration_names(model: &Model) -> Vec<String> {
    names(
        model,
        |j| match j {
            JointType::FreeFlyer => &FREE_FLYER_Q,
            JointType::Spherical => &SPHERICAL_Q,
            JointType::RevoluteUnbounded(_) => &UNBOUNDED_Q,
            JointType::Revolute(_) | JointType::Prismatic(_) => &[],
        },
        model.nq,
    )
}

/// The name of each velocity coordinate, in `v`'s order (nv names; see the module doc).
pub fn velocity_names(model: &Model) -> Vec<String> {
    names(
        model,
        |j| match j {
            JointType::FreeFlyer => &FREE_FLYER_V,
            JointType::Spherical => &SPHERICAL_V,
            _ => &[],
        },
        model.nv,
    )
}
