//! Short closed-loop runs of both scenarios, checking the conditions of the paper's experiments on the
//! summary, and the errors on bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use mrqp_scenario::run::{Method, RunOptions, ScenarioError, Tuning, run, run_scenario};

fn fixture(name: &str) -> PathBuf {
    mrqp_test_support::workspace_root()
        .join("fixtures")
        .join("mocap")
        .join(format!("{name}.mvnx"))
}

fn options(scenario: &str, method: Method, rate: f64, seconds: f64) -> RunOptions {
    RunOptions {
        scenario: scenario.to_string(),
        method,
        rate_hz: rate,
        robot_urdf: mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
        mocap: fixture(scenario),
        height_m: Some(1.75),
        mass_kg: 70.0,
        sex: mrqp_human::Sex::Male,
        max_motion_s: Some(seconds),
        progress: false,
        tuning: Tuning::default(),
    }
}

#[test]
fn balance_assist_the_robot_pulls_leans_back_and_stays_balanced() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_scenario(&options("balance-assist", Method::Single, 200.0, 6.5), dir.path()).unwrap();
    let s = &out.summary;
    println!("{}", s.to_json().unwrap());
    assert!(out.runs.iter().all(|r| r.stopped.is_none()));
    assert_eq!(s.qp_failures, 0);
    assert!(
        s.human_com_margin_m.min < 0.0,
        "the human never leaves its support"
    );
    assert!(
        s.robot_pull_force_n.max > 20.0,
        "pull {} N",
        s.robot_pull_force_n.max
    );
    assert!(
        s.robot_com_backward_shift_m > 0.01,
        "lean back {}",
        s.robot_com_backward_shift_m
    );
    assert!(s.robot_com_margin_m.min > 0.0);
    assert!(s.human_tracking_error_m.hands_max < 0.10);
    let cascaded = s.cascaded.as_ref().unwrap();
    assert!(cascaded.hands_max < s.human_tracking_error_m.hands_max);
    // The robot unaware of the human's dynamics pulls far less.
    let c = s.comparison.as_ref().unwrap();
    let hand_target = c.metrics["hand_target_robot_pull_force_max_n"];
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
