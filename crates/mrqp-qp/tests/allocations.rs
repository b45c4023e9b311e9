//! Heap allocations inside `solve`, counted by a global allocator wrapper.
//!
//! The active-set backend must allocate nothing after setup, cold or warm. Clarabel's count is measured
//! and printed (it allocates; see `docs/adr/0003-qp-solvers.md`).

use mrqp_qp::testing::{WholeBodyForm, WholeBodyModel};
use mrqp_qp::*;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

fn problems() -> Vec<(&'static str, WholeBodyModel)> {
    vec![
        ("tsid62", WholeBodyModel::tsid_like(2)),
        (
            "mr196",
            WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 2, false),
        ),
        (
            "mr294",
            WholeBodyModel::multi_robot(WholeBodyForm::TorquesAsVariables, 2, false),
        ),
        (
            "mr196psd",
            WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 2, true),
        ),
    ]
}

// One test function, so that no other test thread allocates while counting is on.
#[test]
fn solve_allocations() {
    for (name, m) in problems() {
        let dims = m.dims();
        let mut p0 = QpProblem::new(dims);
        let mut p1 = QpProblem::new(dims);
        m.fill(&mut p0, 0);
        m.fill(&mut p1, 5);
        let mut x = vec![0.0; dims.n];

        let mut a = ActiveSetBackend::new(ActiveSetSettings::default()).expect("valid");
        a.setup(dims).expect("setup");
        // Warm-up (first use of thread-locals inside the linear algebra).
        let _ = a.solve(&p0, &mut x);
        a.reset_warm_start();
        let (r, n_cold) = mrqp_test_support::alloc::count(|| a.solve(&p0, &mut x));
        assert_eq!(r.status, SolveStatus::Solved, "{name}");
        let (r, n_warm) = mrqp_test_support::alloc::count(|| a.solve(&p1, &mut x));
        assert_eq!(r.status, SolveStatus::Solved, "{name}");
        assert_eq!(
            n_cold, 0,
            "{name}: active-set cold solve allocated {n_cold} times"
        );
        assert_eq!(
            n_warm, 0,
            "{name}: active-set warm solve allocated {n_warm} times"
        );
        // Invalid input must not allocate either.
        let mut bad = p1.clone();
        bad.gradient_mut()[0] = f64::NAN;
        let (r, n_bad) = mrqp_test_support::alloc::count(|| a.solve(&bad, &mut x));
        assert_eq!(r.status, SolveStatus::InvalidInput);
        assert_eq!(n_bad, 0, "{name}: rejecting input allocated");
        // Neither must finding infeasibility (the dependent step and the Farkas check) nor the time limit.
        // (Problems with no inequality row have torque bounds instead: skipped.)
        if dims.n_in > 0 && dims.n_eq > 0 {
            let mut infeasible = p1.clone();
            for j in 0..dims.n {
                let a0 = infeasible.eq_matrix()[(0, j)];
                infeasible.ineq_matrix_mut()[(0, j)] = a0;
            }
            let b0 = infeasible.eq_rhs()[0];
            infeasible.ineq_lower_mut()[0] = b0 + 1.0;
            infeasible.ineq_upper_mut()[0] = b0 + 2.0;
            let (r, n_inf) = mrqp_test_support::alloc::count(|| a.solve(&infeasible, &mut x));
            assert_eq!(r.status, SolveStatus::PrimalInfeasible, "{name}");
            assert_eq!(n_inf, 0, "{name}: an infeasible solve allocated {n_inf} times");
        }
        let limited = ActiveSetSettings {
            time_limit: Some(std::time::Duration::ZERO),
            ..Default::default()
        };
        a.set_settings(limited).expect("valid");
        let (r, n_time) = mrqp_test_support::alloc::count(|| a.solve(&p1, &mut x));
        assert_eq!(r.status, SolveStatus::MaxTime, "{name}");
        assert_eq!(n_time, 0, "{name}: a timed-out solve allocated {n_time} times");

        let mut c = ClarabelBackend::new(ClarabelSettings::default()).expect("valid");
        c.setup(dims).expect("setup");
        let _ = c.solve(&p0, &mut x);
        let (r, n_clarabel) = mrqp_test_support::alloc::count(|| c.solve(&p1, &mut x));
        assert!(r.status.is_solved(), "{name}: {:?}", r.status);
        assert_eq!(
            c.rebuilds(),
            1,
            "{name}: the second Clarabel solve must update data in place"
        );
        println!(
            "{name}: active-set cold {n_cold}, warm {n_warm}; clarabel (in-place update) {n_clarabel} allocations"
        );
    }
}
