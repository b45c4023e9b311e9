//! `ActiveSetSettings::time_limit` on a QP that needs hundreds of working-set changes from a cold start
//! (the 294-variable whole-body QP with the torques as variables): the solve stops at the limit with
//! `MaxTime`, keeps its working set, and the next solve continues from it with fewer changes than a cold
//! start; without a limit the same solve runs to `Solved` (the negative control).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::time::Duration;

use mrqp_qp::testing::{WholeBodyForm, WholeBodyModel};
use mrqp_qp::*;

fn problem() -> QpProblem {
    let model = WholeBodyModel::multi_robot(WholeBodyForm::TorquesAsVariables, 11, false);
    let mut p = QpProblem::new(model.dims());
    model.fill(&mut p, 0);
    p
}

fn backend(p: &QpProblem) -> ActiveSetBackend {
    let mut b = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
    b.setup(p.dims()).unwrap();
    b
}

#[test]
fn a_long_cold_solve_stops_at_its_limit_and_the_next_one_continues() {
    let p = problem();
    let mut x_cold = vec![0.0; p.dims().n];
    // The fastest of three cold solves (a loaded machine may preempt one).
    let cold = (0..3)
        .map(|_| backend(&p).solve(&p, &mut x_cold))
        .min_by_key(|r| r.solve_time)
        .unwrap();
    assert_eq!(cold.status, SolveStatus::Solved);
    assert!(cold.iterations > 50, "cold changes {}", cold.iterations);

    // A limit inside the iterations: the factorisations before them take a fifth or so of the cold time,
    // more on a loaded machine, so the fraction grows until a solve stops after some changes.
    let mut found = None;
    for tenths in 5..10 {
        let limit = cold.solve_time * tenths / 10;
        let mut b = backend(&p);
        b.set_time_limit(Some(limit));
        let mut x = vec![0.0; p.dims().n];
        let r = b.solve(&p, &mut x);
        if r.status == SolveStatus::MaxTime && r.iterations > 0 {
            found = Some((b, x, r, limit));
            break;
        }
    }
    let (mut b, mut x, stopped, limit) = found.expect("a limit below the cold time stops the solve");
    assert!(
        stopped.iterations < cold.iterations,
        "{} of {} changes",
        stopped.iterations,
        cold.iterations
    );
    // It stops at the first check past the limit (a check per working-set change); 2 ms of room for a
    // loaded machine.
    assert!(
        stopped.solve_time < limit + Duration::from_millis(2),
        "{:?} for a limit of {limit:?}",
        stopped.solve_time
    );
    assert!(!b.working_set().is_empty(), "the working set is kept");

    // The next solve, without a limit, continues: the same solution with fewer changes than cold.
    b.set_time_limit(None);
    let next = b.solve(&p, &mut x);
    assert_eq!(next.status, SolveStatus::Solved);
    assert!(
        next.iterations < cold.iterations,
        "{} after the stop vs {} cold",
        next.iterations,
        cold.iterations
    );
    for (a, c) in x.iter().zip(&x_cold) {
        assert!((a - c).abs() <= 1e-6 * (1.0 + c.abs()), "{a} vs {c}");
    }
}
