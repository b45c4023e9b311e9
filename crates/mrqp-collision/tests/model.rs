//! Collision models, pairs by index and by name, per-tick evaluation and its errors.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::RngExt;
use mrqp_collision::{
    CollisionData, CollisionError, CollisionModel, CollisionPair, Geometry, GeometryRef, Proximity, distance,
};
use mrqp_spatial::{Se3, Vec3};
use mrqp_test_support::SplitMix64;

/// A two-link "robot arm" (capsules) and a "human" torso (box) with a head (sphere).
fn models() -> (CollisionModel, CollisionModel) {
    let mut robot = CollisionModel::new();
    let forearm = Geometry::capsule(Vec3::ZERO, Vec3::new(0.25, 0.0, 0.0), 0.04, Se3::IDENTITY).unwrap();
    let hand = Geometry::sphere(0.05, Se3::from_translation(Vec3::new(0.05, 0.0, 0.0))).unwrap();
    assert_eq!(robot.add("r_forearm", 3, forearm).unwrap(), 0);
    assert_eq!(robot.add("r_hand", 4, hand).unwrap(), 1);
    let mut human = CollisionModel::new();
    human
        .add(
            "torso",
            0,
            Geometry::cuboid(Vec3::new(0.12, 0.18, 0.3), Se3::IDENTITY).unwrap(),
        )
        .unwrap();
    human
        .add(
            "head",
            2,
            Geometry::sphere(0.1, Se3::from_translation(Vec3::new(0.0, 0.0, 0.1))).unwrap(),
        )
        .unwrap();
    (robot, human)
}

#[test]
fn models_find_names_and_reject_duplicates() {
    let (mut robot, human) = models();
    assert_eq!(robot.len(), 2);
    assert!(!robot.is_empty() && CollisionModel::new().is_empty());
    assert_eq!(robot.find("r_hand"), Some(1));
    assert_eq!(robot.find("l_hand"), None);
    assert_eq!(human.get(1).unwrap().link, 2);
    assert_eq!(robot.geometries()[0].name, "r_forearm");
    let again = Geometry::sphere(0.1, Se3::IDENTITY).unwrap();
    assert_eq!(
        robot.add("r_hand", 5, again).unwrap_err(),
        CollisionError::DuplicateName {
            name: "r_hand".into()
        }
    );
    assert_eq!(robot.len(), 2);
}

#[test]
fn collision_data_evaluates_every_pair_as_distance_does() {
    let (robot, human) = models();
    let models = [&robot, &human];
    let pairs = vec![
        CollisionPair::by_name(&models, (0, "r_forearm"), (1, "torso")).unwrap(),
        CollisionPair::by_name(&models, (0, "r_hand"), (1, "torso")).unwrap(),
        CollisionPair::by_name(&models, (0, "r_hand"), (1, "head")).unwrap(),
        CollisionPair {
            a: GeometryRef {
                entity: 1,
                geometry: 1,
            },
            b: GeometryRef {
                entity: 0,
                geometry: 0,
            },
        },
    ];
    let mut data = CollisionData::new(&models, pairs).unwrap();
    assert_eq!(data.results(), &[Proximity::default(); 4]);
    let mut rng = SplitMix64::new(8);
    for _ in 0..20 {
        let robot_links: Vec<Se3> = (0..5).map(|_| rng.placement(0.8)).collect();
        let human_links: Vec<Se3> = (0..3).map(|_| rng.placement(0.8)).collect();
        data.compute(&models, &[&robot_links, &human_links]).unwrap();
        for (pair, result) in data.pairs().iter().zip(data.results()) {
            let ga = models[pair.a.entity].get(pair.a.geometry).unwrap();
            let gb = models[pair.b.entity].get(pair.b.geometry).unwrap();
            let links = [&robot_links, &human_links];
            let expected = distance(
                &ga.geometry,
                &links[pair.a.entity][ga.link],
                &gb.geometry,
                &links[pair.b.entity][gb.link],
            )
            .unwrap();
            assert_eq!(*result, expected);
        }
    }
}

#[test]
fn unknown_entities_geometries_and_links_are_typed_errors() {
    let (robot, human) = models();
    let models = [&robot, &human];
    assert_eq!(
        CollisionPair::by_name(&models, (2, "torso"), (1, "torso")).unwrap_err(),
        CollisionError::UnknownEntity { entity: 2, len: 2 }
    );
    assert_eq!(
        CollisionPair::by_name(&models, (0, "r_hand"), (1, "pelvis")).unwrap_err(),
        CollisionError::UnknownGeometry {
            entity: 1,
            geometry: "pelvis".into()
        }
    );
    let bad = CollisionPair {
        a: GeometryRef {
            entity: 0,
            geometry: 7,
        },
        b: GeometryRef {
            entity: 1,
            geometry: 0,
        },
    };
    assert!(matches!(
        CollisionData::new(&models, vec![bad]),
        Err(CollisionError::UnknownGeometry { .. })
    ));
    let pair = CollisionPair::by_name(&models, (0, "r_hand"), (1, "head")).unwrap();
    let mut data = CollisionData::new(&models, vec![pair]).unwrap();
    let robot_links = [Se3::IDENTITY; 5];
    // The head is on human link 2, but only 2 human links are given.
    assert_eq!(
        data.compute(&models, &[&robot_links, &[Se3::IDENTITY; 2]])
            .unwrap_err(),
        CollisionError::UnknownLink {
            entity: 1,
            link: 2,
            len: 2
        }
    );
    assert_eq!(
        data.compute(&models, &[&robot_links]).unwrap_err(),
        CollisionError::UnknownEntity { entity: 1, len: 1 }
    );
    assert!(matches!(
        data.compute(&[&robot], &[&robot_links]),
        Err(CollisionError::UnknownEntity { .. })
    ));
    let mut nan = [Se3::IDENTITY; 3];
    nan[2].translation.x = f64::NAN;
    assert!(matches!(
        data.compute(&models, &[&robot_links, &nan]),
        Err(CollisionError::NonFinite { .. })
    ));
}
