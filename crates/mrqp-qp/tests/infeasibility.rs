//! The active-set backend on infeasible problems (definite and semi-definite Hessians), its Farkas check, its
//! time limit, and degenerate but feasible semi-definite problems against Clarabel.

// Test helpers outside `#[test]` functions set up backends with known-valid settings.
#![allow(clippy::expect_used)]

use std::time::Duration;

use mrqp_qp::testing::{kkt_violation, random_feasible_qp};
use mrqp_qp::*;

fn active_set(settings: ActiveSetSettings) -> ActiveSetBackend {
    ActiveSetBackend::new(settings).expect("valid settings")
}

fn solve(b: &mut dyn QpBackend, p: &QpProblem) -> (SolveReport, Vec<f64>) {
    b.setup(p.dims()).expect("setup");
    let mut x = vec![0.0; p.dims().n];
    let r = b.solve(p, &mut x);
    (r, x)
}

fn clarabel_status(p: &QpProblem) -> SolveStatus {
    let mut c = ClarabelBackend::new(ClarabelSettings::tight()).expect("valid settings");
    solve(&mut c, p).0.status
}

/// `x0 + x1 ≥ 1` and `x0 + x1 ≤ 0` as two rows, `H = diag(curvature, curvature, 1)`, `g = (1, 1, 1)` (no
/// descent direction along `x0 − x1` either: with no curvature that would also make it dual infeasible).
fn contradictory_rows(curvature: f64) -> QpProblem {
    let mut p = QpProblem::new(QpDims::new(3, 0, 2));
    for (i, h) in [curvature, curvature, 1.0].into_iter().enumerate() {
        p.hessian_mut()[(i, i)] = h;
    }
    p.gradient_mut().copy_from_slice(&[1.0, 1.0, 1.0]);
    for i in 0..2 {
        p.ineq_matrix_mut()[(i, 0)] = 1.0;
        p.ineq_matrix_mut()[(i, 1)] = 1.0;
    }
    p.ineq_lower_mut()[0] = 1.0;
    p.ineq_upper_mut()[1] = 0.0;
    p
}

#[test]
fn contradictory_rows_with_a_semidefinite_hessian_are_infeasible_in_the_first_pass() {
    let p = contradictory_rows(0.0);
    assert_eq!(clarabel_status(&p), SolveStatus::PrimalInfeasible);
    let (r, x) = solve(&mut active_set(ActiveSetSettings::default()), &p);
    assert_eq!(r.status, SolveStatus::PrimalInfeasible);
    // Two working-set changes (one row added, the other found dependent); a proximal pass would count one more.
    assert!(r.iterations <= 2, "{} iterations", r.iterations);
    assert!(x.iter().all(|v| v.is_finite()));
    // With a single proximal pass allowed, a detection that needed more passes would be MaxIterations.
    let one_pass = ActiveSetSettings {
        max_proximal_iterations: 1,
        ..Default::default()
    };
    assert_eq!(
        solve(&mut active_set(one_pass), &p).0.status,
        SolveStatus::PrimalInfeasible
    );
}

#[test]
fn contradictory_rows_with_a_definite_hessian_are_infeasible() {
    let p = contradictory_rows(2.0);
    assert_eq!(clarabel_status(&p), SolveStatus::PrimalInfeasible);
    let (r, _) = solve(&mut active_set(ActiveSetSettings::default()), &p);
    assert_eq!(r.status, SolveStatus::PrimalInfeasible);
    assert!(r.iterations <= 2, "{} iterations", r.iterations);
}

#[test]
fn bounds_against_a_row_with_no_curvature_are_infeasible() {
    // x0 ≥ 1, x1 ≥ 0 (bounds), x0 + x1 ≤ 0.5, H = 0 on x0 and x1.
    let mut p = QpProblem::new(QpDims::new(2, 0, 1));
    p.gradient_mut().copy_from_slice(&[-1.0, 0.5]);
    p.lower_bounds_mut().copy_from_slice(&[1.0, 0.0]);
    p.ineq_matrix_mut()[(0, 0)] = 1.0;
    p.ineq_matrix_mut()[(0, 1)] = 1.0;
    p.ineq_upper_mut()[0] = 0.5;
    assert_eq!(clarabel_status(&p), SolveStatus::PrimalInfeasible);
    let (r, _) = solve(&mut active_set(ActiveSetSettings::default()), &p);
    assert_eq!(r.status, SolveStatus::PrimalInfeasible);
    assert!(r.iterations <= 4, "{} iterations", r.iterations);
}

/// A random feasible QP made infeasible: inequality row 0 becomes equality row 0 with sides
/// `[b_0 + 1, b_0 + 2]`.
fn random_infeasible_qp(seed: u64, psd: bool) -> QpProblem {
    let (mut p, _) = random_feasible_qp(seed, 30, 5, 20, psd);
    let n = p.dims().n;
    for j in 0..n {
        let a = p.eq_matrix()[(0, j)];
        p.ineq_matrix_mut()[(0, j)] = a;
    }
    let b = p.eq_rhs()[0];
    p.ineq_lower_mut()[0] = b + 1.0;
    p.ineq_upper_mut()[0] = b + 2.0;
    p
}

#[test]
fn random_infeasible_qps_are_reported_by_both_backends() {
    for seed in 0..10 {
        for psd in [false, true] {
            let p = random_infeasible_qp(seed, psd);
            assert_eq!(
                clarabel_status(&p),
                SolveStatus::PrimalInfeasible,
                "seed {seed} psd {psd}"
            );
            let (r, _) = solve(&mut active_set(ActiveSetSettings::default()), &p);
            assert_eq!(r.status, SolveStatus::PrimalInfeasible, "seed {seed} psd {psd}");
            // Found within the first pass: far fewer changes than the 500 passes allowed.
            assert!(
                r.iterations < 100,
                "seed {seed} psd {psd}: {} iterations",
                r.iterations
            );
            let one_pass = ActiveSetSettings {
                max_proximal_iterations: 1,
                ..Default::default()
            };
            assert_eq!(
                solve(&mut active_set(one_pass), &p).0.status,
                SolveStatus::PrimalInfeasible,
                "seed {seed} psd {psd}"
            );
        }
    }
}

#[test]
fn the_working_set_of_an_infeasible_solve_is_kept_for_the_next_one() {
    for seed in 0..6 {
        for psd in [false, true] {
            let infeasible = random_infeasible_qp(seed, psd);
            let (feasible, _) = random_feasible_qp(seed, 30, 5, 20, psd);
            let mut a = active_set(ActiveSetSettings::default());
            let (first, _) = solve(&mut a, &infeasible);
            assert_eq!(first.status, SolveStatus::PrimalInfeasible);
            assert!(!a.working_set().is_empty(), "seed {seed} psd {psd}");
            // The same infeasible tick again: fewer changes from the kept working set (its members restart at
            // zero multipliers, so those of the certificate that the dependent step would decrease leave and
            // come back: 10 to 50 % fewer here; 154 to 1 for the whole-body squat QP of `mrqp`'s tests).
            let mut x = vec![0.0; infeasible.dims().n];
            let again = a.solve(&infeasible, &mut x);
            assert_eq!(
                again.status,
                SolveStatus::PrimalInfeasible,
                "seed {seed} psd {psd}"
            );
            assert!(
                again.iterations < first.iterations,
                "seed {seed} psd {psd}: {} then {} iterations",
                first.iterations,
                again.iterations
            );
            // A feasible tick after it, warm-started from that working set, has the cold solution.
            let warm = a.solve(&feasible, &mut x);
            let (cold, _) = solve(&mut active_set(ActiveSetSettings::default()), &feasible);
            assert_eq!(warm.status, SolveStatus::Solved, "seed {seed} psd {psd}");
            let rel = (warm.objective - cold.objective).abs() / cold.objective.abs().max(1.0);
            assert!(
                rel < 1e-8,
                "seed {seed} psd {psd}: {} vs {}",
                warm.objective,
                cold.objective
            );
        }
    }
}

#[test]
fn a_certificate_that_fails_the_check_is_not_reported_as_infeasible() {
    // The certificate of the random problems has a rounding-size residual `Aᵀy`; with a tolerance far below
    // it, the backend must not claim infeasibility.
    let strict = ActiveSetSettings {
        infeasibility_tolerance: 1e-300,
        ..Default::default()
    };
    let mut rejected = 0;
    for seed in 0..10 {
        let p = random_infeasible_qp(seed, false);
        let status = solve(&mut active_set(strict.clone()), &p).0.status;
        assert!(
            matches!(
                status,
                SolveStatus::PrimalInfeasible | SolveStatus::NumericalError
            ),
            "seed {seed}: {status:?}"
        );
        rejected += usize::from(status == SolveStatus::NumericalError);
    }
    assert!(rejected > 0, "no certificate had a residual");
    // An exact certificate (`Aᵀy = 0` in floating point) passes any tolerance.
    assert_eq!(
        solve(&mut active_set(strict), &contradictory_rows(0.0)).0.status,
        SolveStatus::PrimalInfeasible
    );
}

#[test]
fn a_zero_time_limit_stops_before_any_work() {
    let (p, _) = random_feasible_qp(3, 30, 5, 20, true);
    let settings = ActiveSetSettings {
        time_limit: Some(Duration::ZERO),
        ..Default::default()
    };
    let mut a = active_set(settings);
    let (r, _) = solve(&mut a, &p);
    assert_eq!(r.status, SolveStatus::MaxTime);
    assert_eq!(r.iterations, 0);
    assert!(a.working_set().is_empty());
    // The same backend without a limit solves it.
    a.set_settings(ActiveSetSettings::default()).expect("valid");
    let mut x = vec![0.0; p.dims().n];
    assert_eq!(a.solve(&p, &mut x).status, SolveStatus::Solved);
    // And an infeasible problem under a zero limit is a time-limit status too, not a claim either way.
    a.set_settings(ActiveSetSettings {
        time_limit: Some(Duration::ZERO),
        ..Default::default()
    })
    .expect("valid");
    let q = random_infeasible_qp(3, true);
    assert_eq!(solve(&mut a, &q).0.status, SolveStatus::MaxTime);
}

/// A random semi-definite QP with redundant rows: inequality row 1 is twice row 0 (sides doubled), row 2 is
/// the sum of rows 3 and 4 (sides added), equality row 1 is −3 times equality row 0. Still feasible (the
/// generator's point satisfies every row), with dependent rows that can be active together.
fn degenerate_psd_qp(seed: u64) -> QpProblem {
    let (mut p, _) = random_feasible_qp(seed, 30, 5, 20, true);
    let n = p.dims().n;
    for j in 0..n {
        let (c0, c3, c4) = (
            p.ineq_matrix()[(0, j)],
            p.ineq_matrix()[(3, j)],
            p.ineq_matrix()[(4, j)],
        );
        p.ineq_matrix_mut()[(1, j)] = 2.0 * c0;
        p.ineq_matrix_mut()[(2, j)] = c3 + c4;
        let a0 = p.eq_matrix()[(0, j)];
        p.eq_matrix_mut()[(1, j)] = -3.0 * a0;
    }
    let (l, u) = (p.ineq_lower().to_vec(), p.ineq_upper().to_vec());
    p.ineq_lower_mut()[1] = 2.0 * l[0];
    p.ineq_upper_mut()[1] = 2.0 * u[0];
    p.ineq_lower_mut()[2] = l[3] + l[4];
    p.ineq_upper_mut()[2] = u[3] + u[4];
    let b0 = p.eq_rhs()[0];
    p.eq_rhs_mut()[1] = -3.0 * b0;
    p
}

#[test]
fn degenerate_semidefinite_qps_are_still_solved_like_clarabel() {
    for seed in 0..12 {
        let p = degenerate_psd_qp(seed);
        let mut c = ClarabelBackend::new(ClarabelSettings::tight()).expect("valid settings");
        let (rc, _) = solve(&mut c, &p);
        let mut a = active_set(ActiveSetSettings::default());
        let (ra, xa) = solve(&mut a, &p);
        assert_eq!(rc.status, SolveStatus::Solved, "seed {seed}");
        assert_eq!(ra.status, SolveStatus::Solved, "seed {seed}");
        let rel = (ra.objective - rc.objective).abs() / rc.objective.abs().max(1.0);
        assert!(rel < 1e-6, "seed {seed}: {} vs {}", ra.objective, rc.objective);
        let m = a.multipliers();
        let kkt = kkt_violation(&p, &xa, m.eq(), m.ineq(), m.bounds());
        assert!(kkt.max() < 1e-7, "seed {seed}: {kkt:?}");
    }
}

#[test]
fn the_infeasibility_tolerance_is_validated() {
    for bad in [0.0, 1.0, -1e-6, f64::NAN] {
        let settings = ActiveSetSettings {
            infeasibility_tolerance: bad,
            ..Default::default()
        };
        assert_eq!(
            ActiveSetBackend::new(settings).err(),
            Some(QpError::BadSetting("infeasibility_tolerance"))
        );
    }
}
