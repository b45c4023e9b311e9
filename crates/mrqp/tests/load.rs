//! The set-up loaders of `mrqp`: the model cache, URDF files, the generated human and frame placements, with
//! their errors.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp::dynamics::{RootJoint, neutral};
use mrqp::human::{HumanParams, Sex, standing_configuration};
use mrqp::{LoadError, frame_world_placement, human_model, load_robot, load_urdf};

#[test]
fn a_cached_robot_loads_on_a_free_flyer_and_its_frames_are_placed() {
    let robot = load_robot("jvrc1").unwrap();
    // The same file through the explicit path gives the same model.
    let path = mrqp::models::urdf_path("jvrc1").unwrap();
    let same = load_urdf(&path, RootJoint::FreeFlyer).unwrap();
    assert_eq!((robot.nq, robot.nv), (same.nq, same.nv));
    assert_eq!(robot.nq, robot.nv + 1, "a free-flyer root has a quaternion");
    let mut q = vec![0.0; robot.nq];
    neutral(&robot, &mut q).unwrap();
    let a = frame_world_placement(&robot, &q, "L_ANKLE_P_S").unwrap();
    q[0] += 0.25; // the base moved 25 cm along world x moves the ankle as much
    let b = frame_world_placement(&robot, &q, "L_ANKLE_P_S").unwrap();
    assert!((b.translation.x - a.translation.x - 0.25).abs() < 1e-12);
    assert!(a.translation.y > 0.0, "the left ankle is on the left (+y)");
}

#[test]
fn the_generated_human_compiles_with_its_standing_configuration() {
    let (person, model) = human_model(&HumanParams::new(1.75, 70.0, Sex::Male)).unwrap();
    assert_eq!((model.nq, model.nv), (73, 72));
    let q = standing_configuration(&person);
    let right = frame_world_placement(&model, &q, "RightSole").unwrap();
    assert!(
        right.translation.z.abs() < 0.02,
        "standing: the sole is on the ground, z = {}",
        right.translation.z
    );
}

#[test]
fn each_mistake_is_a_typed_error_naming_what_is_wrong() {
    match load_robot("no_such_robot").unwrap_err() {
        LoadError::Cache(e) => assert!(e.to_string().contains("no_such_robot"), "{e}"),
        e => panic!("{e}"),
    }
    let missing = std::env::temp_dir().join("mrqp-load-test-missing.urdf");
    let e = load_urdf(&missing, RootJoint::FreeFlyer).unwrap_err();
    assert!(
        matches!(e, LoadError::Urdf(_)) && e.to_string().contains("mrqp-load-test-missing.urdf"),
        "{e}"
    );
    assert!(matches!(
        human_model(&HumanParams::new(-1.0, 70.0, Sex::Male)),
        Err(LoadError::Human(_))
    ));

    let robot = load_robot("jvrc1").unwrap();
    let mut q = vec![0.0; robot.nq];
    neutral(&robot, &mut q).unwrap();
    let e = frame_world_placement(&robot, &q, "L_ANKLE").unwrap_err();
    assert_eq!(e.to_string(), "model `jvrc1` has no frame `L_ANKLE`");
    q[3] = 2.0; // not a unit quaternion
    assert!(matches!(
        frame_world_placement(&robot, &q, "L_ANKLE_P_S"),
        Err(LoadError::Dynamics(_))
    ));
    assert!(matches!(
        frame_world_placement(&robot, &q[1..], "L_ANKLE_P_S"),
        Err(LoadError::Dynamics(_))
    ));
}
