//! Short closed-loop runs of both scenarios, checking the conditions of the paper's experiments on the
//! summary, and the errors on bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use mrqp_scenario::run::{Method, RunOptions, ScenarioError, run, run_scenario};

mod paper;

fn fixture(name: &str) -> PathBuf {
    mrqp_test_support::workspace_root()
        .join("fixtures")
        .join("mocap")
        .join(format!("{name}.mvnx"))
}

fn options(scenario: &str, method: Method, rate: f64, seconds: f64) -> RunOptions {
    RunOptions {
        method,
        rate_hz: rate,
        ..paper::options("jvrc1", scenario, seconds)
    }
}

#[test]
fn balance_assist_the_robot_pulls_leans_back_and_stays_balanced() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_scenario(&options("balance-assist", Method::Single, 200.0, 6.5), dir.path()).unwrap();
    let s = &out.summary;
    println!("{}", s.to_json().unwrap());
    assert!(out.runs.iter().all(|r| r.stopped.is_none()));
    paper::assert_balance_assist_holds(s);
    let cascaded = s.cascaded.as_ref().unwrap();
    assert!(cascaded.hands_max < s.human_tracking_error_m.hands_max);
    // The robot unaware of the human's dynamics pulls far less.
    let c = s.comparison.as_ref().unwrap();
    let hand_target = c.metrics["hand_target_robot_pull_force_both_hands_max_n"];
    assert!(
        hand_target < 0.5 * s.robot_pull_force_n.max,
        "{hand_target} vs {}",
        s.robot_pull_force_n.max
    );
    for p in &s.plots {
        assert!(dir.path().join(p).is_file(), "{p}");
    }
    assert!(dir.path().join("log.csv").is_file() && dir.path().join("summary.json").is_file());
}

#[test]
fn pole_placement_the_pole_travels_and_the_robot_mirrors_the_human() {
    let r = run(&options("pole-placement", Method::Single, 200.0, 7.0), None).unwrap();
    assert!(r.stopped.is_none() && r.qp_failures == 0);
    let ys: Vec<f64> = r.ticks.iter().map(|t| t.pole[1]).collect();
    let travel = ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min);
    let mirror = r
        .ticks
        .iter()
        .filter(|t| t.grasp)
        .map(|t| t.mirror_error)
        .fold(0.0, f64::max);
    let margin = r.ticks.iter().map(|t| t.robot_margin).fold(f64::MAX, f64::min);
    let hands = r.ticks.iter().map(|t| t.hand_error).fold(0.0, f64::max);
    println!("travel {travel} m, mirror {mirror} m, robot margin {margin} m, hands {hands} m");
    assert!(travel > 0.3 && mirror < 0.05 && margin > 0.0 && hands < 0.10);
}

#[test]
fn a_1_khz_run_and_a_cascaded_run_hold() {
    let r = run(&options("balance-assist", Method::Cascaded, 1000.0, 0.5), None).unwrap();
    assert!(r.stopped.is_none() && r.qp_failures == 0, "{:?}", r.stopped);
}

#[test]
fn a_file_that_is_not_mvnx_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("not.mvnx");
    std::fs::write(&bad, "this is not xml").unwrap();
    let mut o = options("balance-assist", Method::Single, 200.0, 1.0);
    o.mocap = bad;
    let e = run(&o, None).unwrap_err();
    assert!(matches!(e, ScenarioError::Mocap(_)), "{e}");
    assert!(e.to_string().contains("MVNX"), "{e}");
    let mut o = options("balance-assist", Method::Single, 5.0, 1.0);
    o.rate_hz = 5.0;
    assert!(matches!(run(&o, None).unwrap_err(), ScenarioError::Setup(_)));
}

/// The balance-assist take moved elsewhere in its world (2 m, 1 m away, turned by 90°) and written as a
/// user's MVNX, possibly edited by `edit` frame by frame.
fn user_take(dir: &std::path::Path, edit: impl Fn(usize, &mut mrqp_mocap::Frame)) -> PathBuf {
    use mrqp_dynamics::spatial::{Mat3, Quat, Vec3};
    let mut clip = mrqp_mocap::mvnx::read_clip(fixture("balance-assist")).unwrap();
    let r = Mat3::rot_z(std::f64::consts::FRAC_PI_2);
    let t = Vec3::new(2.0, 1.0, 0.0);
    for (k, f) in clip.frames.iter_mut().enumerate() {
        for p in f.position.iter_mut() {
            *p = r * *p + t;
        }
        for q in f.orientation.iter_mut() {
            *q = Quat::from_rotation(&(r * q.to_rotation()));
        }
        f.center_of_mass = f.center_of_mass.map(|c| r * c + t);
        (f.velocity, f.acceleration) = (None, None);
        (f.angular_velocity, f.angular_acceleration) = (None, None);
        edit(k, f);
    }
    let path = dir.join("user.mvnx");
    mrqp_mocap::mvnx::write_mvnx(&path, &clip, &mrqp_scenario::synth::mvnx_options()).unwrap();
    path
}

#[test]
fn a_user_take_elsewhere_in_its_world_runs_like_the_fixture() {
    let dir = tempfile::tempdir().unwrap();
    let mut o = options("balance-assist", Method::Single, 200.0, 2.0);
    let reference = run(&o, None).unwrap();
    o.mocap = user_take(dir.path(), |_, _| {});
    let user = run(&o, None).unwrap();
    assert!(
        user.stopped.is_none() && user.qp_failures == 0,
        "{:?}",
        user.stopped
    );
    assert_eq!(user.ticks.len(), reference.ticks.len());
    // Placed in front of the robot like the fixture, it gives the same interaction.
    for (a, b) in user.ticks.iter().zip(&reference.ticks) {
        assert!(
            (a.human_margin - b.human_margin).abs() < 1e-3,
            "t {}: {} vs {}",
            a.t,
            a.human_margin,
            b.human_margin
        );
        assert!(
            (a.pull_force - b.pull_force).abs() < 1.0,
            "t {}: {} vs {}",
            a.t,
            a.pull_force,
            b.pull_force
        );
        assert!(a.hand_error < 0.01);
    }
}

#[test]
fn a_motion_the_cascade_cannot_follow_stops_with_a_message_and_a_partial_log() {
    let dir = tempfile::tempdir().unwrap();
    // From frame 30 on the whole body is 0.5 m lower: a fall faster than gravity, with the feet on the ground.
    let take = user_take(dir.path(), |k, f| {
        if k >= 30 {
            for p in f.position.iter_mut() {
                p.z -= 0.5;
            }
        }
    });
    let mut o = options("balance-assist", Method::Cascaded, 200.0, 3.0);
    o.mocap = take;
    let log = dir.path().join("log.csv");
    let r = run(&o, Some(&log)).unwrap();
    let stopped = r.stopped.as_ref().expect("the run should stop");
    assert!(matches!(stopped, ScenarioError::NotFollowed { .. }), "{stopped}");
    assert!(stopped.to_string().contains("could not follow"), "{stopped}");
    assert!(r.qp_failures > 0);
    let rows = std::fs::read_to_string(&log).unwrap().lines().count();
    assert_eq!(rows, r.ticks.len() + 1, "the partial log has every tick run");
    assert!(r.ticks.len() < 300 + 1 + 600);
}

/// The grasp forces of pole-placement at 200 Hz are forces a robot could apply: no tick-to-tick jump.
///
/// Bound: what the motion itself needs from the grasps changes by at most 0.18 N per tick (the pole's
/// 5 kg times the largest change of its acceleration in one tick, measured), and the entities' own fast
/// momentum changes belong on their feet. Two events of this take change them abruptly: the human's
/// reference has kinks (its elbows, at 3.68 s and 7.1 s of the run: the human's momentum rate changes by
/// up to 29 N within a tick) and the robot's shoulders reach their joint-limit dampers (3.3 s, 6.8 s).
/// With the grasp forces' relaxation time constant of 1 s, at most about 8 % of the kink passes through
/// the grasps (2.2 N measured); 3 N leaves room for that, and is 7 times below the 21 N jumps (against a
/// median change of 0.03 N) the load sharing made when each tick chose it afresh.
#[test]
fn pole_placement_grasp_forces_have_no_jumps() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    let r = run(&options("pole-placement", Method::Single, 200.0, 6.0), Some(&log)).unwrap();
    assert!(r.stopped.is_none() && r.qp_failures == 0, "{:?}", r.stopped);
    let grips = [
        "robot_right_grip",
        "robot_left_grip",
        "human_right_grip",
        "human_left_grip",
    ];
    let steps = mrqp_scenario::report::grasp_force_max_steps(&log, &grips).unwrap();
    println!("largest grasp force steps (N): {steps:?}");
    assert_eq!(steps.len(), 4);
    for (grip, step) in &steps {
        assert!(*step < 3.0, "{grip}: its force changed by {step} N in one tick");
    }
}
