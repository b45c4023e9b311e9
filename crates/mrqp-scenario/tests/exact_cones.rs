//! Balance assistance at 1 kHz with the feet's exact friction cones (`[contacts] friction = "exact"`,
//! solved by the active set through refined cuts, ADR 0022): the run holds the balance-assist conditions
//! the linearised run holds, every tick's cone residual is within the controller's tolerance, and the
//! scenario file's key and `--set` choose it (an unknown value is refused naming the accepted ones).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_scenario::run::{Friction, Method, RunOptions, run_observed, run_scenario};
use mrqp_scenario::spec::ScenarioSpec;

mod paper;

fn options(friction: Friction) -> RunOptions {
    let mut o = RunOptions {
        method: Method::Single,
        rate_hz: 1000.0,
        ..paper::options("jvrc1", "balance-assist", 6.5)
    };
    o.tuning.friction = friction;
    o
}

#[test]
fn balance_assist_at_1_khz_with_exact_cones_holds_like_the_linearised_run() {
    let tolerance = mrqp::ExactConeSettings::default().tolerance;
    let (mut worst, mut rounds, mut ticks) = (0.0f64, 0u64, 0usize);
    let mut observer = |r: &mrqp_scenario::run::StepRecord| {
        worst = worst.max(r.cone_residual);
        rounds += u64::from(r.cone_rounds);
        ticks += 1;
    };
    let exact = run_observed(&options(Friction::Exact), None, &mut observer).unwrap();
    assert!(
        exact.stopped.is_none() && exact.qp_failures == 0,
        "{:?}",
        exact.stopped
    );
    println!("exact cones at 1 kHz: {ticks} ticks, worst cone residual {worst:e} N, {rounds} rounds");
    assert!(worst <= tolerance, "cone residual {worst:e} N");

    for friction in [Friction::Linearised, Friction::Exact] {
        let dir = tempfile::tempdir().unwrap();
        let out = run_scenario(&options(friction), dir.path()).unwrap();
        let s = &out.summary;
        println!(
            "{friction:?}: pull {:.1} N, lean back {:.4} m, robot CoM margin {:.4} m, human margin {:.4} m, \
             hands {:.4} m",
            s.robot_pull_force_n.max,
            s.robot_com_backward_shift_m,
            s.robot_com_margin_m.min,
            s.human_com_margin_m.min,
            s.human_tracking_error_m.hands_max
        );
        paper::assert_balance_assist_holds(s);
    }
}

#[test]
fn the_scenario_file_and_set_choose_the_friction_cones() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        "scenario = \"balance-assist\"\n[contacts]\nfriction = \"exact\"\n",
    )
    .unwrap();
    let file = ScenarioSpec::load(&path, &[]).unwrap();
    assert_eq!(file.tuning().friction, Friction::Exact);
    let file = ScenarioSpec::load(&path, &["contacts.friction=\"linearised\"".to_string()]).unwrap();
    assert_eq!(file.tuning().friction, Friction::Linearised);
    let err = ScenarioSpec::load(&path, &["contacts.friction=\"cubic\"".to_string()]).unwrap_err();
    println!("{err}");
    // The value and the accepted ones are named.
    let msg = err.to_string();
    assert!(
        msg.contains("cubic") && msg.contains("exact") && msg.contains("linearised"),
        "{msg}"
    );
    std::fs::write(&path, "scenario = \"balance-assist\"\n").unwrap();
    assert_eq!(
        ScenarioSpec::load(&path, &[]).unwrap().tuning().friction,
        Friction::Linearised
    );
}
