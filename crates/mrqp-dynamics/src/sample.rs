//! Deterministic sample models for tests and benchmarks (Pinocchio's `buildModels::humanoidRandom` in
//! spirit), behind the `testing` feature. Not for production use.
//!
//! The random numbers come from the workspace's one seeded generator, [`SplitMix64`] of `mrqp-test-support`;
//! [`SpatialRng`] adds the draws of spatial vectors.

use mrqp_spatial::{Mat3, Se3, Vec3, exp3};
use mrqp_test_support::SplitMix64;

use crate::spec::{InertialSpec, JointKind, JointLimits, ModelSpec, RootJoint};

/// Draws of spatial quantities from a [`SplitMix64`].
pub trait SpatialRng {
    /// A vector with entries uniform in `[-r, r)`, drawn x, y, z.
    fn vec3(&mut self, r: f64) -> Vec3;
}

impl SpatialRng for SplitMix64 {
    fn vec3(&mut self, r: f64) -> Vec3 {
        Vec3::from_array(self.symmetric::<3>(r))
    }
}

/// A random positive-definite inertia of scale `size` (m) and mass in `[0.5, 3]` kg.
pub fn random_inertial(rng: &mut SplitMix64, size: f64) -> InertialSpec {
    let d = Vec3::new(rng.range(0.2, 1.0), rng.range(0.2, 1.0), rng.range(0.2, 1.0)) * (size * size);
    let diag = Vec3::new(d.y + d.z, d.x + d.z, d.x + d.y);
    let r = exp3(rng.vec3(3.0));
    InertialSpec {
        mass: rng.range(0.5, 3.0),
        com: rng.vec3(size),
        inertia: r * Mat3::diag(diag) * r.transpose(),
    }
}

/// A random tree of `n_joints` joints over all joint kinds (revolute with aligned and unaligned axes,
/// continuous, prismatic, spherical, fixed), with the given root joint.
pub fn random_tree(seed: u64, n_joints: usize, root: RootJoint) -> ModelSpec {
    let mut rng = SplitMix64::new(seed);
    let mut spec = ModelSpec::new(format!("random_tree_{seed}"));
    spec.root_joint = root;
    spec.links.push(crate::LinkSpec {
        name: "link0".into(),
        inertial: Some(random_inertial(&mut rng, 0.2)),
    });
    for k in 1..=n_joints {
        let parent = format!("link{}", (rng.next_u64() % k as u64) as usize);
        let axis = match rng.next_u64() % 4 {
            0 => Vec3::X,
            1 => Vec3::Y,
            2 => Vec3::Z,
            _ => rng.vec3(1.0).normalized(),
        };
        let kind = match rng.next_u64() % 8 {
            0 => JointKind::Prismatic { axis },
            1 => JointKind::Continuous { axis },
            2 => JointKind::Spherical,
            3 => JointKind::Fixed,
            _ => JointKind::Revolute { axis },
        };
        let child = format!("link{k}");
        let origin = Se3::new(exp3(rng.vec3(1.0)), rng.vec3(0.3));
        spec.links.push(crate::LinkSpec {
            name: child.clone(),
            inertial: Some(random_inertial(&mut rng, 0.1)),
        });
        spec.joints.push(crate::JointSpec {
            name: format!("joint{k}"),
            kind,
            parent,
            child,
            parent_from_joint: origin,
            limits: JointLimits {
                lower: -1.5,
                upper: 1.5,
                velocity: 5.0,
                effort: 100.0,
            },
        });
    }
    spec
}

/// The Xsens MVN segment tree (23 segments, 22 joints) as `(joint, parent segment, child segment)`.
pub const MVN_TREE: [(&str, &str, &str); 22] = [
    ("jL5S1", "Pelvis", "L5"),
    ("jL4L3", "L5", "L3"),
    ("jL1T12", "L3", "T12"),
    ("jT9T8", "T12", "T8"),
    ("jT1C7", "T8", "Neck"),
    ("jC1Head", "Neck", "Head"),
    ("jRightT4Shoulder", "T8", "RightShoulder"),
    ("jRightShoulder", "RightShoulder", "RightUpperArm"),
    ("jRightElbow", "RightUpperArm", "RightForeArm"),
    ("jRightWrist", "RightForeArm", "RightHand"),
    ("jLeftT4Shoulder", "T8", "LeftShoulder"),
    ("jLeftShoulder", "LeftShoulder", "LeftUpperArm"),
    ("jLeftElbow", "LeftUpperArm", "LeftForeArm"),
    ("jLeftWrist", "LeftForeArm", "LeftHand"),
    ("jRightHip", "Pelvis", "RightUpperLeg"),
    ("jRightKnee", "RightUpperLeg", "RightLowerLeg"),
    ("jRightAnkle", "RightLowerLeg", "RightFoot"),
    ("jRightBallFoot", "RightFoot", "RightToe"),
    ("jLeftHip", "Pelvis", "LeftUpperLeg"),
    ("jLeftKnee", "LeftUpperLeg", "LeftLowerLeg"),
    ("jLeftAnkle", "LeftLowerLeg", "LeftFoot"),
    ("jLeftBallFoot", "LeftFoot", "LeftToe"),
];

/// A human-sized tree with the MVN topology, a free-flyer pelvis and 22 spherical joints (nq 95, nv 72),
/// with random segment offsets and inertias: the benchmark model for the human entity.
pub fn spherical_human(seed: u64) -> ModelSpec {
    let mut rng = SplitMix64::new(seed);
    let mut spec = ModelSpec::new(format!("spherical_human_{seed}"));
    spec.links.push(crate::LinkSpec {
        name: "Pelvis".into(),
        inertial: Some(random_inertial(&mut rng, 0.15)),
    });
    for (joint, parent, child) in MVN_TREE {
        spec.links.push(crate::LinkSpec {
            name: child.into(),
            inertial: Some(random_inertial(&mut rng, 0.1)),
        });
        spec.joints.push(crate::JointSpec {
            name: joint.into(),
            kind: JointKind::Spherical,
            parent: parent.into(),
            child: child.into(),
            parent_from_joint: Se3::new(exp3(rng.vec3(0.2)), rng.vec3(0.25)),
            limits: JointLimits::default(),
        });
    }
    spec
}
