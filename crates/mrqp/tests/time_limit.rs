//! The tick's time limit (`Controller::set_tick_time_limit`): a solve that needs more than the budget stops
//! at it with `MaxTime` and the fallback, its working set kept, and the next tick continues from it; without
//! a limit the same tick solves (the negative control).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use std::time::Duration;

use common::*;
use mrqp::{EntityInput, SolveStatus};

/// The standing controller's first, cold, step (many working-set changes) with the given limit.
fn first_step(limit: Option<Duration>) -> (mrqp::Controller, Vec<f64>, Vec<f64>) {
    let (model, q0, mut c) = standing_controller(0.001);
    c.set_tick_time_limit(limit);
    let v = vec![0.0; model.nv];
    c.step(&[EntityInput::new(&q0, &v)]).unwrap();
    (c, q0, v)
}

#[test]
fn a_solve_over_the_budget_stops_at_it_with_the_fallback_and_the_next_tick_continues() {
    // Negative control: without a limit the cold step solves, after several working-set changes.
    let (free, q0, v) = first_step(None);
    let cold = free.output().clone();
    assert_eq!(cold.status, SolveStatus::Solved);

    // A budget below the step's own time (the dynamics, rows and assembly alone take longer): the solve
    // stops at its first check. (A QP that needs hundreds of working-set changes stopping in the middle is
    // mrqp-qp's `tests/time_limit.rs`.)
    let budget = Duration::from_micros(20);
    let (mut c, _, _) = first_step(Some(budget));
    assert_eq!(c.tick_time_limit(), Some(budget));
    let out = c.output().clone();
    assert_eq!(out.status, SolveStatus::MaxTime);
    assert!(out.fallback);
    assert!(out.iterations <= cold.iterations);
    assert!(
        out.entities
            .iter()
            .all(|e| e.acceleration.iter().all(|&a| a == 0.0))
    );
    // The stop comes at the first check after the budget: one working-set change later at most (a few tens
    // of microseconds; 2 ms leaves room for a loaded machine's preemption).
    assert!(
        out.timings.solve < cold.timings.solve.max(Duration::from_millis(2)),
        "solve {:?} vs cold {:?}",
        out.timings.solve,
        cold.timings.solve
    );

    // No limit any more: the next tick continues from the kept working set and ends where the cold solve
    // did, with no more changes than starting over.
    c.set_tick_time_limit(None);
    let next = c.step(&[EntityInput::new(&q0, &v)]).unwrap().clone();
    assert_eq!(next.status, SolveStatus::Solved);
    assert!(!next.fallback);
    assert!(
        next.iterations <= cold.iterations,
        "{} changes after the stop, {} cold",
        next.iterations,
        cold.iterations
    );
    for (a, b) in next.x.iter().zip(&cold.x) {
        assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "{a} vs {b}");
    }
}

#[test]
fn a_zero_budget_stops_before_any_work_and_a_generous_one_changes_nothing() {
    let (c, _, _) = first_step(Some(Duration::ZERO));
    assert_eq!(c.output().status, SolveStatus::MaxTime);
    assert!(c.output().fallback);
    assert_eq!(c.output().iterations, 0);
    // A budget of a second: the same answer as no limit.
    let (free, _, _) = first_step(None);
    let (generous, _, _) = first_step(Some(Duration::from_secs(1)));
    assert_eq!(generous.output().status, SolveStatus::Solved);
    assert_eq!(generous.output().x, free.output().x);
}
