//! The balance-assistance experiment under MuJoCo: the whole-body MRQP keeps the robot and the simulated
//! human standing, where a robot holding its first posture lets the human fall and a robot unaware of the
//! human's dynamics falls itself (the negative controls fail, as they must). And a diverging engine stops a
//! run with its log kept.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::sync::Arc;

use mrqp_scenario::run::{
    ControlMode, HumanDrive, Method, RobotPolicy, RunOptions, RunResult, ScenarioError, run,
};
use mrqp_sim::{EntityCommand, EntityState, Measurements, SimError, Simulator};

fn options(scenario: &str, control: ControlMode, seconds: Option<f64>) -> RunOptions {
    let root = mrqp_test_support::workspace_root();
    let mocap = root
        .join("fixtures")
        .join("mocap")
        .join(format!("{scenario}.mvnx"));
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
    RunOptions {
        height_m: Some(1.75),
        max_motion_s: seconds,
        progress: false,
        physics: Some(mrqp_cli::mujoco_physics(control, HumanDrive::Torque, 0.001)),
        ..RunOptions::new(scenario, urdf, mocap)
    }
}

fn physics(r: &RunResult) -> impl Iterator<Item = &mrqp_scenario::run::PhysicsTick> {
    r.ticks.iter().filter_map(|t| t.physics.as_ref())
}

fn robot_fell(r: &RunResult) -> bool {
    physics(r).any(|p| p.robot_fell())
}

fn human_fell(r: &RunResult) -> bool {
    physics(r).any(|p| p.human_fell())
}

#[test]
fn balance_assist_in_mujoco_only_the_whole_body_mrqp_keeps_both_standing() {
    let dir = tempfile::tempdir().unwrap();
    let opts = options("balance-assist", ControlMode::Torque, None);
    let mrqp = run(&opts, Some(&dir.path().join("log.csv"))).unwrap();
    assert!(mrqp.stopped.is_none(), "the MRQP run stopped: {:?}", mrqp.stopped);
    assert!(!robot_fell(&mrqp) && !human_fell(&mrqp));
    let grasp: Vec<_> = mrqp.ticks.iter().filter(|t| t.grasp).collect();
    let worst_hand = grasp.iter().map(|t| t.hand_error).fold(0.0, f64::max);
    assert!(
        worst_hand < 0.1,
        "the simulated human follows the take within 10 cm: {worst_hand} m"
    );
    let slip = physics(&mrqp).map(|p| p.foot_slip_m).fold(0.0, f64::max);
    assert!(slip < 0.01, "foot slip {slip} m");
    assert!(
        physics(&mrqp).all(|p| p.robot_other_floor_contacts == 0),
        "only the soles touch the floor"
    );
    // The soles stay flat: a centre of pressure within 1 mm of a sole's edge means the foot rolls on it.
    // Measured: 1.9 % of the ticks (the first contact at t = 0 and the end of the take); the same run under
    // position control, where the reach rolls the feet, 11.5 %.
    let ticks = physics(&mrqp).count();
    let edge = physics(&mrqp)
        .filter(|p| p.robot_cop_margin_m.is_finite() && p.robot_cop_margin_m < mrqp_scenario::run::COP_EDGE_M)
        .count();
    assert!(
        edge * 20 < ticks,
        "the feet roll on an edge in {edge} of {ticks} ticks"
    );
    // The robot pulls the leaning human back (a positive force along human → robot), as measured.
    let pull = grasp
        .iter()
        .filter_map(|t| t.physics.as_ref())
        .map(|p| {
            let d = mrqp.human_to_robot;
            (0..2)
                .map(|g| p.robot_grip_force[g][0] * d[0] + p.robot_grip_force[g][1] * d[1])
                .sum::<f64>()
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(pull > 20.0, "measured pull {pull} N");

    // Negative control: the same human with a robot holding its first posture falls.
    let mut hold = opts.clone();
    if let Some(p) = hold.physics.as_mut() {
        p.policy = RobotPolicy::HoldPosture;
    }
    let passive = run(&hold, None).unwrap();
    assert!(
        human_fell(&passive),
        "with a passive robot the leaning human must fall"
    );

    // The comparison: a robot that sees the human as a hand target only falls.
    let mut target = opts.clone();
    target.method = Method::HandTarget;
    let unaware = run(&target, None).unwrap();
    assert!(
        robot_fell(&unaware),
        "the robot unaware of the human's dynamics must fall"
    );
}

/// An engine that reports a divergence at its `fail_at`-th step.
struct Failing {
    inner: Box<dyn Simulator>,
    steps: usize,
    fail_at: usize,
}

impl Simulator for Failing {
    fn entity_names(&self) -> &[String] {
        self.inner.entity_names()
    }
    fn states(&self) -> &[EntityState] {
        self.inner.states()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn step(&mut self, a: &[&[f64]], dt: f64) -> Result<(), SimError> {
        self.inner.step(a, dt)
    }
    fn step_with(&mut self, c: &[EntityCommand<'_>], dt: f64) -> Result<(), SimError> {
        self.steps += 1;
        if self.steps == self.fail_at {
            return Err(SimError::Diverged {
                time_s: self.inner.time(),
                what: "injected".into(),
            });
        }
        self.inner.step_with(c, dt)
    }
    fn set_weld_active(&mut self, name: &str, active: bool) -> Result<(), SimError> {
        self.inner.set_weld_active(name, active)
    }
    fn measurements(&self) -> Option<&Measurements> {
        self.inner.measurements()
    }
}

#[test]
fn a_diverging_engine_stops_the_run_and_the_log_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mut opts = options("pole-placement", ControlMode::Position, Some(0.5));
    if let Some(p) = opts.physics.as_mut() {
        let real = p.engine.clone();
        p.engine = Arc::new(move |w| {
            Ok(Box::new(Failing {
                inner: real(w)?,
                steps: 0,
                fail_at: 40,
            }) as Box<dyn Simulator>)
        });
    }
    let log = dir.path().join("log.csv");
    let r = run(&opts, Some(&log)).unwrap();
    assert!(
        matches!(r.stopped, Some(ScenarioError::Sim(SimError::Diverged { .. }))),
        "{:?}",
        r.stopped
    );
    assert_eq!(r.ticks.len(), 40);
    let rows = std::fs::read_to_string(&log).unwrap().lines().count();
    assert_eq!(rows, 41, "header and every tick up to the divergence");
}

#[test]
fn a_sweep_writes_one_replay_per_scale_with_its_three_runs() {
    let dir = tempfile::tempdir().unwrap();
    let opts = options("balance-assist", ControlMode::Torque, Some(1.0));
    let rows = mrqp_cli::sweep(&opts, &[0.5], dir.path()).unwrap();
    assert_eq!(rows.len(), 1);
    let page = std::fs::read_to_string(dir.path().join("replay_0.5.html")).unwrap();
    for label in [
        "single MRQP",
        "human as a hand target only",
        "robot holding its first posture (control)",
    ] {
        assert!(page.contains(label), "the sweep's replay has no run `{label}`");
    }
    for f in [
        "sweep.json",
        "sweep.md",
        "log_mrqp_0.5.csv",
        "log_hold_posture_0.5.csv",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
}
