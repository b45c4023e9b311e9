//! The runner's bound on each step's solve time (`RunOptions::tick_limit`, ADR 0020): two control periods
//! where a wall clock paces the loop (live runs), none for file runs unless asked; a step that reaches its
//! limit falls back and the run goes on.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::time::Duration;

use mrqp::SolveStatus;
use mrqp_scenario::run::{
    MAX_FAILED_S, PACED_TICK_LIMIT_PERIODS, RunOptions, RunResult, ScenarioError, StepRecord, TickLimit,
    run_observed,
};

mod paper;

#[test]
fn the_paced_default_is_two_periods_in_a_live_run_and_none_in_a_file_run() {
    assert_eq!(PACED_TICK_LIMIT_PERIODS, 2.0);
    assert_eq!(TickLimit::default(), TickLimit::Paced);
    assert_eq!(
        TickLimit::Paced.resolve(true, 1000.0),
        Some(Duration::from_millis(2))
    );
    assert_eq!(
        TickLimit::Paced.resolve(true, 200.0),
        Some(Duration::from_millis(10))
    );
    assert_eq!(TickLimit::Paced.resolve(false, 1000.0), None);
    assert_eq!(TickLimit::Off.resolve(true, 1000.0), None);
    let d = Duration::from_micros(300);
    assert_eq!(TickLimit::Fixed(d).resolve(false, 1000.0), Some(d));
    assert_eq!(TickLimit::Fixed(d).resolve(true, 1000.0), Some(d));
    // A rate that is not a rate gives no limit rather than a zero or infinite one.
    assert_eq!(TickLimit::Paced.resolve(true, 0.0), None);
    assert_eq!(TickLimit::Paced.resolve(true, f64::NAN), None);
    assert_eq!(
        RunOptions::new("s", "r.urdf", "m.mvnx").tick_limit,
        TickLimit::Paced
    );
}

/// Every step of a short balance-assist run (200 Hz) with `tick_limit`, in order, and the run's result.
fn steps(tick_limit: TickLimit) -> (Vec<StepRecord>, RunResult) {
    let opts = RunOptions {
        tick_limit,
        ..paper::options("jvrc1", "balance-assist", 0.2)
    };
    let mut steps = Vec::new();
    let r = run_observed(&opts, None, &mut |s: &StepRecord| steps.push(*s)).unwrap();
    assert_eq!(r.ticks.len(), steps.len());
    (steps, r)
}

/// A limit the solves cannot meet (zero: every tick is pathological for it) stops every solve at the limit
/// with `MaxTime` and the fallback, without a working-set change; the run goes on until its own guard
/// (`MAX_FAILED_S` of failed solves in a row) stops it. The same run with the file runs' default (no limit)
/// solves every tick, so the tests that require `qp_failures == 0` do not depend on the machine's load.
#[test]
fn a_step_at_its_limit_falls_back_and_a_file_run_has_no_limit() {
    let (limited, r) = steps(TickLimit::Fixed(Duration::ZERO));
    let guard = (MAX_FAILED_S * 200.0).round() as usize + 1;
    assert_eq!(limited.len(), guard, "{:?}", r.stopped);
    assert!(
        matches!(r.stopped, Some(ScenarioError::NotFollowed { .. })),
        "{:?}",
        r.stopped
    );
    assert_eq!(r.qp_failures, limited.len());
    for s in &limited {
        assert_eq!(s.status, SolveStatus::MaxTime, "tick {}", s.tick);
        assert!(s.fallback, "tick {}", s.tick);
        assert_eq!(
            s.iterations, 0,
            "tick {}: no working-set change past the limit",
            s.tick
        );
    }
    // Control: the default of a file run.
    let (free, r) = steps(TickLimit::Paced);
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    assert!(free.len() > 2 * guard, "{} ticks", free.len());
    assert_eq!(r.qp_failures, 0);
    assert!(
        free.iter()
            .all(|s| s.status == SolveStatus::Solved && !s.fallback)
    );
    assert!(free.iter().any(|s| s.iterations > 0));
}
