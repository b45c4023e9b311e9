//! The coordinate names of `q` and `v`: one per coordinate, unique, each starting with the name of the joint
//! whose slice it is in.

use mrqp_dynamics::sample::{random_tree, spherical_human};
use mrqp_dynamics::{JointType, Model, RootJoint, configuration_names, velocity_names};

fn check(model: &Model) {
    let (qn, vn) = (configuration_names(model), velocity_names(model));
    assert_eq!(qn.len(), model.nq, "{}", model.name);
    assert_eq!(vn.len(), model.nv, "{}", model.name);
    for j in 1..model.njoints {
        for k in 0..model.nqs[j] {
            assert!(
                qn[model.idx_q[j] + k].starts_with(&model.names[j]),
                "{} q{}",
                model.name,
                model.idx_q[j] + k
            );
        }
        for k in 0..model.nvs[j] {
            assert!(
                vn[model.idx_v[j] + k].starts_with(&model.names[j]),
                "{} v{}",
                model.name,
                model.idx_v[j] + k
            );
        }
    }
    let mut sorted = qn.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), qn.len(), "{}: repeated q names", model.name);
}

#[test]
fn one_name_per_coordinate_on_every_joint_kind() {
    let mut kinds = [0usize; 5];
    for seed in 0..6 {
        let root = if seed % 2 == 0 {
            RootJoint::FreeFlyer
        } else {
            RootJoint::Fixed
        };
        let m = Model::compile(&random_tree(seed, 16, root)).expect("random tree compiles");
        for j in &m.joints[1..] {
            kinds[match j {
                JointType::FreeFlyer => 0,
                JointType::Spherical => 1,
                JointType::Revolute(_) => 2,
                JointType::RevoluteUnbounded(_) => 3,
                JointType::Prismatic(_) => 4,
            }] += 1;
        }
        check(&m);
    }
    assert!(
        kinds.iter().all(|&k| k > 0),
        "every joint kind is covered: {kinds:?}"
    );
    check(&Model::compile(&spherical_human(1)).expect("human compiles"));
}

#[test]
fn free_flyer_and_ball_joint_suffixes() {
    let m = Model::compile(&spherical_human(1)).expect("human compiles");
    let (qn, vn) = (configuration_names(&m), velocity_names(&m));
    let root = &m.names[1];
    assert_eq!(
        qn[..7],
        ["x", "y", "z", "qx", "qy", "qz", "qw"].map(|s| format!("{root}_{s}"))
    );
    assert_eq!(
        vn[..6],
        ["vx", "vy", "vz", "wx", "wy", "wz"].map(|s| format!("{root}_{s}"))
    );
    let j = 2;
    assert_eq!(m.joints[j], JointType::Spherical);
    assert_eq!(qn[m.idx_q[j] + 3], format!("{}_qw", m.names[j]));
    assert_eq!(vn[m.idx_v[j] + 2], format!("{}_wz", m.names[j]));
}
