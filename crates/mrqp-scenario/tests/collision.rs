//! Collision avoidance on the scenarios' robot and human (`tests/common`): the robot's right palm is driven
//! into the human's torso (and, for self-collision, into its own chest); a collision velocity damper keeps
//! the geometries apart. Distances are recomputed independently of the controller, from the integrated
//! states, with `mrqp_collision::distance`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::{
    ControllerBuilder, ControllerError, DamperParams, EntityId, EntityInput, EntitySpec, Gains, Geometry,
    GeometryId, Se3, TaskSpec, Vec3,
};
use mrqp_collision::distance;
use mrqp_sim::Simulator;

const DT: f64 = 0.005;
/// The human stands close enough for the robot's hand to reach its torso.
const HUMAN_AT: f64 = 0.6;
/// The robot's right palm.
const HAND: &str = ROBOT_PALMS[0];
const TORSO: &str = "T8";
const ROBOT_CHEST: &str = "WAIST_R_S";

fn hand_sphere() -> Geometry {
    Geometry::sphere(0.05, Se3::IDENTITY).unwrap()
}

fn torso_capsule() -> Geometry {
    Geometry::capsule(Vec3::ZERO, Vec3::new(0.0, 0.0, 0.2), 0.12, Se3::IDENTITY).unwrap()
}

fn chest_box() -> Geometry {
    Geometry::cuboid(
        Vec3::new(0.1, 0.14, 0.12),
        Se3::from_translation(Vec3::new(0.0, 0.0, 0.2)),
    )
    .unwrap()
}

fn params() -> DamperParams {
    DamperParams {
        interaction: 0.15,
        security: 0.03,
        // Automatic damping (Tasks' convention): the bound starts at the rate the hand has when the damper
        // switches on, so that it is reachable within the robot's torque limits.
        damping: 0.0,
        damping_offset: 0.02,
    }
}

fn system_close() -> System {
    let mut s = system();
    s.q_human[0] = HUMAN_AT;
    s
}

/// The reaching controller's description and its handles.
struct Reaching {
    builder: ControllerBuilder,
    robot: EntityId,
    human: EntityId,
    /// The robot's hand sphere, its chest box and the human's torso capsule.
    hand: GeometryId,
    chest: GeometryId,
    torso: GeometryId,
}

/// Robot and human on their feet; the robot's right palm is pulled (K_p 100, weight 1e3) to `target`.
///
/// The human keeps its posture with the scenarios' human tracking weight (`Tuning::human_weight`, 1e4), an
/// order of magnitude above the reach. The collision row constrains the two entities' relative motion, not
/// which of them yields: with the human's posture weighted like the reach (1e3), the QP moves the human back
/// from the blocked palm (no contact force between them: the human's own torques do it) until it falls
/// over (its CoM from 1.01 m to 0.07 m high within 2 s), and the palm never comes back to the bound.
fn reaching(s: &System, target: Vec3) -> Reaching {
    let mut b = ControllerBuilder::new(DT);
    let robot = robot_part(&mut b, s).robot;
    let human = human_part(&mut b, s, &s.q_human, Tuning::default().human_weight).human;
    b.add_task(TaskSpec::frame_position(
        "reach",
        robot,
        HAND,
        target,
        Gains::critically_damped(100.0).unwrap(),
        1e3,
    ));
    b.add_task(TaskSpec::force_regularisation("forces", FORCE_REGULARISATION));
    let hand = b.add_collision_geometry(robot, HAND, "hand", hand_sphere());
    let chest = b.add_collision_geometry(robot, ROBOT_CHEST, "chest", chest_box());
    let torso = b.add_collision_geometry(human, TORSO, "torso", torso_capsule());
    Reaching {
        builder: b,
        robot,
        human,
        hand,
        chest,
        torso,
    }
}

struct Run {
    /// Independent distances hand–torso and hand–chest, per tick (m).
    hand_torso: Vec<f64>,
    hand_chest: Vec<f64>,
    /// The controller's reported distance of its first pair, per tick (m).
    reported: Vec<f64>,
    /// Whether the first pair's row was active at some tick.
    activated: bool,
}

fn run(s: &System, b: ControllerBuilder, seconds: f64) -> Run {
    let mut c = b.build().unwrap();
    let mut sim = at_rest(&[(ROBOT, &s.robot, &s.q_robot), (HUMAN, &s.human, &s.q_human)]);
    let mut r = Run {
        hand_torso: Vec::new(),
        hand_chest: Vec::new(),
        reported: Vec::new(),
        activated: false,
    };
    let mut acc = [vec![0.0; s.robot.nv], vec![0.0; s.human.nv]];
    for _ in 0..(seconds / DT).round() as usize {
        let st = sim.states();
        let (qr, qh) = (st[0].q.clone(), st[1].q.clone());
        let inputs = [
            EntityInput::new(&st[0].q, &st[0].v),
            EntityInput::new(&st[1].q, &st[1].v),
        ];
        let out = c.step(&inputs).unwrap();
        assert!(out.status.is_solved() && !out.fallback, "{:?}", out.status);
        if let Some(p) = out.collisions.first() {
            r.reported.push(p.distance);
            r.activated |= p.active;
        }
        for (a, e) in acc.iter_mut().zip(&out.entities) {
            a.copy_from_slice(&e.acceleration);
        }
        let xh = placement(&s.robot, &qr, HAND);
        let xt = placement(&s.human, &qh, TORSO);
        let xc = placement(&s.robot, &qr, ROBOT_CHEST);
        r.hand_torso.push(
            distance(&hand_sphere(), &xh, &torso_capsule(), &xt)
                .unwrap()
                .distance,
        );
        r.hand_chest
            .push(distance(&hand_sphere(), &xh, &chest_box(), &xc).unwrap().distance);
        sim.step(&[acc[0].as_slice(), acc[1].as_slice()], DT).unwrap();
    }
    r
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// A point inside the human's torso capsule (world).
fn torso_centre(s: &System) -> Vec3 {
    placement(&s.human, &s.q_human, TORSO).act_point(Vec3::new(0.0, 0.0, 0.1))
}

#[test]
fn the_damper_keeps_the_robots_hand_out_of_the_humans_torso() {
    let s = system_close();
    let target = torso_centre(&s);
    // Without the damper the hand goes into the torso: the test can fail.
    let free = run(&s, reaching(&s, target).builder, 2.0);
    println!(
        "without damper: min hand-torso distance {:.4} m",
        min(&free.hand_torso)
    );
    assert!(
        min(&free.hand_torso) < 0.0,
        "the reach never touched the torso: {}",
        min(&free.hand_torso)
    );

    let mut r = reaching(&s, target);
    r.builder
        .add_collision_avoidance("hand_torso", r.hand, r.torso, params());
    let kept = run(&s, r.builder, 2.0);
    let d_min = min(&kept.hand_torso);
    let d_end = *kept.hand_torso.last().unwrap();
    println!("with damper: min {d_min:.4} m, final {d_end:.4} m");
    assert!(kept.activated);
    // The damper's one-step look-ahead holds d ≥ d_s up to the integration of one tick.
    assert!(
        d_min > params().security - 1e-3,
        "hand came within {d_min} m of the torso"
    );
    // And the hand still goes as close as allowed: the bound is active, not a frozen arm.
    assert!(
        d_end < params().security + 0.01,
        "the hand stopped {d_end} m away"
    );
    // The controller's distance is the independent one at the same state.
    for (a, b) in kept.reported.iter().zip(&kept.hand_torso) {
        assert!((a - b).abs() < 1e-9, "reported {a} vs recomputed {b}");
    }
}

#[test]
fn self_collision_keeps_the_hand_off_the_robots_own_chest() {
    let s = system_close();
    // Far from the human: its torso plays no part. The target is inside the robot's chest box.
    let target = placement(&s.robot, &s.q_robot, ROBOT_CHEST).act_point(Vec3::new(0.05, -0.05, 0.2));
    let free = run(&s, reaching(&s, target).builder, 2.0);
    println!(
        "without damper: min hand-chest distance {:.4} m",
        min(&free.hand_chest)
    );
    assert!(
        min(&free.hand_chest) < params().security,
        "{}",
        min(&free.hand_chest)
    );

    let mut r = reaching(&s, target);
    r.builder
        .add_collision_avoidance("hand_chest", r.hand, r.chest, params());
    let kept = run(&s, r.builder, 2.0);
    let d_min = min(&kept.hand_chest);
    println!("with damper: min hand-chest distance {d_min:.4} m");
    assert!(kept.activated);
    assert!(
        d_min > params().security - 1e-3,
        "hand came within {d_min} m of the chest"
    );
    for (a, b) in kept.reported.iter().zip(&kept.hand_chest) {
        assert!((a - b).abs() < 1e-9, "reported {a} vs recomputed {b}");
    }
}

#[test]
fn bad_collision_descriptions_are_typed_errors() {
    let s = system_close();
    let t = torso_centre(&s);
    let err = |r: Reaching| r.builder.build().err().expect("built");
    let mut r = reaching(&s, t);
    r.builder
        .add_collision_geometry(r.robot, "no_such_frame", "x", hand_sphere());
    let e = err(r);
    assert!(
        matches!(e, ControllerError::UnknownFrame { ref frame, .. } if frame == "no_such_frame"),
        "{e}"
    );
    let mut r = reaching(&s, t);
    r.builder
        .add_collision_geometry(r.robot, HAND, "hand", hand_sphere());
    let e = err(r);
    assert!(matches!(e, ControllerError::DuplicateName { .. }), "{e}");
    // Handles of another builder: a geometry (index 0, like this builder's hand), and an entity (index 1,
    // like this builder's human) carrying a geometry of this builder.
    let mut elsewhere = ControllerBuilder::new(DT);
    elsewhere.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    let other_human = elsewhere.add_entity(EntitySpec::robot(HUMAN, s.human.clone()));
    let head = elsewhere.add_collision_geometry(other_human, TORSO, "head", torso_capsule());
    let mut r = reaching(&s, t);
    assert_eq!(head.index(), r.hand.index());
    r.builder.add_collision_avoidance("p", r.hand, head, params());
    let e = err(r);
    assert!(
        matches!(
            e,
            ControllerError::ForeignHandle {
                what: "collision geometry",
                index: 0
            }
        ),
        "{e}"
    );
    println!("{e}");
    let mut r = reaching(&s, t);
    assert_eq!(other_human.index(), r.human.index());
    let nobody = r
        .builder
        .add_collision_geometry(other_human, TORSO, "torso2", torso_capsule());
    r.builder.add_collision_avoidance("p", r.hand, nobody, params());
    let e = err(r);
    assert!(
        matches!(e, ControllerError::ForeignHandle { what: "entity", .. }),
        "{e}"
    );
    let mut r = reaching(&s, t);
    r.builder.add_collision_avoidance("p", r.hand, r.hand, params());
    let e = err(r);
    assert!(matches!(e, ControllerError::InvalidSetting { .. }), "{e}");
    let bad = DamperParams {
        security: 0.2,
        ..params()
    };
    let mut r = reaching(&s, t);
    r.builder.add_collision_avoidance("p", r.hand, r.torso, bad);
    let e = err(r);
    assert!(matches!(e, ControllerError::Task(_)), "{e}");
    let mut r = reaching(&s, t);
    r.builder.add_collision_avoidance("p", r.hand, r.torso, params());
    r.builder.add_collision_avoidance("p", r.hand, r.chest, params());
    let e = err(r);
    assert!(matches!(e, ControllerError::DuplicateName { .. }), "{e}");
}
