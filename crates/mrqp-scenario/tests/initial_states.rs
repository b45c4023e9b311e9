//! `run::initial_states`, the first states of a run (the runner's and the Python package's one definition):
//! on the shipped balance-assist take, the robot's soles are on the ground, the human's soles are on the
//! ground, the pole is midway between the human's palms, and a wrong first sample or lean scale is the typed
//! `ScenarioError::Setup` naming what to fix. Each check has a negative control (a state moved off the ground,
//! a pole moved off the palms, is refused by the same check).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use std::path::PathBuf;

use mrqp::ContactSurface;
use mrqp::dynamics::Model;
use mrqp_mocap::retarget::{RetargetOptions, Retargeter, Sample};
use mrqp_scenario::run::{
    HUMAN_PALMS, HUMAN_SOLES, InitialStates, Models, ROBOT_FEET, ScenarioError, initial_states,
};

/// How far a sole corner of the robot may be from z = 0 (m): the standing configuration is solved to put the
/// sole planes on z = 0 (`robot_standing`: the base moved by the soles' midpoint, the leg pitches summing to
/// zero), so only rounding is left: a few ulps of 1 m.
const ROBOT_GROUND_TOL: f64 = 1e-12;

/// How far a sole corner of the human may be from z = 0 (m). The take is placed by a rotation about z and a
/// horizontal shift only (`InitialStates::align`), so the human's feet are where the take's first frame puts
/// them: the shipped take is whole-body IK on the generated human with its soles flat on z = 0
/// (`fixtures/mocap/README.md`), written as MVNX segment poses (6-digit text) and retargeted back onto the
/// model. Measured: 3.3e-8 m (the test prints it). 1 µm leaves that residual a margin of 30 and is four orders
/// below the take check's "on the ground" window ([−5, +10] cm, `mrqp_mocap::check`) or a lifted foot.
const HUMAN_GROUND_TOL: f64 = 1e-6;

fn take_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/mocap/balance-assist.mvnx")
}

/// The take's first retargeted sample on the models' human, as the runner samples it.
fn first_sample(m: &Models) -> Sample {
    let clip = mrqp_mocap::read_take(take_path(), &mrqp_mocap::TakeOptions::default()).unwrap();
    let rt = Retargeter::new(&m.human_model, clip.subject(), RetargetOptions::default()).unwrap();
    let mut spline = rt.spline(clip.frames.iter().map(Ok)).unwrap();
    let mut sample = Sample::new();
    spline.sample_into(spline.start_time(), &mut sample).unwrap();
    sample
}

/// The largest |z| (m) of the corners of `soles` (frame, surface) at `q`.
fn highest_corner(model: &Model, q: &[f64], soles: &[(&str, ContactSurface)]) -> f64 {
    let mut worst: f64 = 0.0;
    for (frame, surface) in soles {
        let p = common::placement(model, q, frame);
        for c in surface.points() {
            worst = worst.max(p.act_point(*c).z.abs());
        }
    }
    worst
}

fn robot_soles(m: &Models) -> Vec<(&'static str, ContactSurface)> {
    ROBOT_FEET
        .iter()
        .map(|f| (*f, m.robot_sole(f).unwrap()))
        .collect()
}

fn human_soles(m: &Models) -> Vec<(&'static str, ContactSurface)> {
    HUMAN_SOLES
        .iter()
        .map(|f| (*f, m.human_sole(f).unwrap()))
        .collect()
}

fn first_states() -> (common::System, Sample, InitialStates) {
    let s = common::system();
    let sample = first_sample(&s.models);
    let first = initial_states(&s.models, &sample, 1.0).unwrap();
    (s, sample, first)
}

#[test]
fn the_robot_s_and_the_human_s_soles_are_on_the_ground() {
    let (s, _, first) = first_states();
    let m = &s.models;
    let robot = highest_corner(&m.robot, &m.q_robot, &robot_soles(m));
    assert!(robot < ROBOT_GROUND_TOL, "robot sole corner at |z| = {robot:e} m");
    let human = highest_corner(&m.human, &first.q_human, &human_soles(m));
    assert!(human < HUMAN_GROUND_TOL, "human sole corner at |z| = {human:e} m");
    eprintln!("highest sole corners: robot {robot:e} m, human {human:e} m");

    // Negative controls: the same checks refuse each entity lifted by 1 cm.
    let mut lifted = m.q_robot.clone();
    lifted[2] += 0.01;
    assert!(highest_corner(&m.robot, &lifted, &robot_soles(m)) > ROBOT_GROUND_TOL);
    let mut lifted = first.q_human.clone();
    lifted[2] += 0.01;
    assert!(highest_corner(&m.human, &lifted, &human_soles(m)) > HUMAN_GROUND_TOL);
}

#[test]
fn the_pole_is_midway_between_the_human_s_palms_and_the_grips_are_its_palms() {
    let (s, _, first) = first_states();
    let m = &s.models;
    let palms = HUMAN_PALMS.map(|p| common::placement(&m.human, &first.q_human, p).translation);
    let mid = (palms[0] + palms[1]) * 0.5;
    let q = &first.q_pole;
    let centre = mrqp::Vec3::new(q[0], q[1], q[2]);
    assert!(
        (centre - mid).norm() < 1e-12,
        "pole at {centre:?}, palms' midpoint {mid:?}"
    );
    assert_eq!(&q[3..], &[0.0, 0.0, 0.0, 1.0], "the pole in world axes");
    for (g, p) in first.grips_in_pole.iter().zip(palms) {
        assert!(
            (*g + centre - p).norm() < 1e-12,
            "grip {g:?} is not its palm {p:?} in the pole frame"
        );
    }
    // Negative control: a pole 1 cm off the midpoint is caught by the same comparison.
    assert!((centre + mrqp::Vec3::new(0.01, 0.0, 0.0) - mid).norm() > 1e-12);
}

#[test]
fn a_wrong_first_sample_or_lean_scale_is_the_typed_set_up_error() {
    let (s, sample, _) = first_states();
    let mut short = sample.clone();
    short.q.pop();
    match initial_states(&s.models, &short, 1.0) {
        Err(ScenarioError::Setup(msg)) => {
            assert!(msg.contains("first sample has q, v, a of lengths"), "{msg}");
            assert!(msg.contains("retarget the take onto this model"), "{msg}");
        }
        other => panic!("expected ScenarioError::Setup, got {other:?}"),
    }
    let mut long_v = sample.clone();
    long_v.v.push(0.0);
    assert!(matches!(
        initial_states(&s.models, &long_v, 1.0),
        Err(ScenarioError::Setup(_))
    ));
    for scale in [f64::NAN, -0.1, 10.5] {
        match initial_states(&s.models, &sample, scale) {
            Err(ScenarioError::Setup(msg)) => assert!(msg.contains("outside [0, 10]"), "{scale}: {msg}"),
            other => panic!("lean scale {scale}: expected ScenarioError::Setup, got {other:?}"),
        }
    }
    // The right input is accepted (the controls above fail for their input only).
    assert!(initial_states(&s.models, &sample, 1.0).is_ok());
}
