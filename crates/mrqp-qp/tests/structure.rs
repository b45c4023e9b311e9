//! The active set's structure-based paths: its residuals and objective (over the Hessian's diagonal blocks
//! and the rows' nonzero ranges) against the problem's dense definitions, on whole-body QPs and on dense
//! random ones; the validation's fast paths (mirrored Hessian, finite checks) against their negative controls.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_qp::testing::{WholeBodyForm, WholeBodyModel, random_feasible_qp};
use mrqp_qp::*;
use mrqp_tasks::{TaskRows, VariableBlock, VariableLayout};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Solves `p` and checks the report's objective and residuals against the dense definitions.
fn check_report(p: &QpProblem, backend: &mut ActiveSetBackend, what: &str) {
    let mut x = vec![0.0; p.dims().n];
    let r = backend.solve(p, &mut x);
    assert!(r.status.is_solved(), "{what}: {:?}", r.status);
    let m = backend.multipliers();
    let mut scratch = vec![0.0; p.dims().n];
    let dual = p.dual_residual(&x, m.eq(), m.ineq(), m.bounds(), &mut scratch);
    let primal = p.primal_residual(&x);
    let objective = p.objective(&x);
    assert!(
        close(r.objective, objective, 1e-12),
        "{what}: objective {} vs {objective}",
        r.objective
    );
    // Residuals are sums of many rounded products: equal to the scale of the data times 1e-12.
    let scale = 1.0 + objective.abs().sqrt();
    assert!(
        (r.primal_residual - primal).abs() <= 1e-12 * scale,
        "{what}: primal residual {} vs {primal}",
        r.primal_residual
    );
    assert!(
        (r.dual_residual - dual).abs() <= 1e-9 * scale,
        "{what}: dual residual {} vs {dual}",
        r.dual_residual
    );
}

#[test]
fn the_reported_residuals_are_the_dense_ones_on_whole_body_and_random_qps() {
    for form in [
        WholeBodyForm::TorquesEliminated,
        WholeBodyForm::TorquesAsVariables,
    ] {
        let model = WholeBodyModel::multi_robot(form, 7, false);
        let mut p = QpProblem::new(model.dims());
        let mut b = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
        b.setup(model.dims()).unwrap();
        for tick in 0..4 {
            model.fill(&mut p, tick);
            check_report(&p, &mut b, &format!("{form:?} tick {tick}"));
        }
    }
    // Dense random QPs: one Hessian block, every row touching every variable.
    for seed in 0..4 {
        let (p, _) = random_feasible_qp(seed, 30, 5, 20, false);
        let mut b = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
        b.setup(p.dims()).unwrap();
        check_report(&p, &mut b, &format!("random {seed}"));
    }
}

#[test]
fn a_wrong_residual_would_be_seen() {
    // Negative control of the comparison above: the dense residual of a perturbed x differs.
    let model = WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 7, false);
    let mut p = QpProblem::new(model.dims());
    model.fill(&mut p, 0);
    let mut b = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
    b.setup(model.dims()).unwrap();
    let mut x = vec![0.0; p.dims().n];
    let r = b.solve(&p, &mut x);
    assert!(r.status.is_solved());
    x[0] += 1e-3;
    assert!(p.primal_residual(&x) > r.primal_residual + 1e-6);
    let m = b.multipliers();
    let mut scratch = vec![0.0; p.dims().n];
    assert!(p.dual_residual(&x, m.eq(), m.ineq(), m.bounds(), &mut scratch) > r.dual_residual + 1e-6);
}

/// A 3-variable layout (one entity) and a task whose rows make `H` dense on it.
fn small_assembled() -> QpAssembler {
    let layout = VariableLayout::builder()
        .entity("e", &[false, true, true])
        .build()
        .expect("a valid layout");
    let mut asm = QpAssembler::new(&layout, 0, 0);
    let mut t = TaskRows::new(&layout, 3, &[VariableBlock::Acceleration(0)]).unwrap();
    let mut piece = t.jacobian.piece_mut(0);
    for i in 0..3 {
        for j in 0..3 {
            piece[(i, j)] = 1.0 + (i * 3 + j) as f64;
        }
    }
    for i in 0..3 {
        t.rhs[i] = i as f64;
        t.weights[i] = 1.0;
    }
    asm.clear();
    asm.add_task(&t).unwrap();
    asm
}

#[test]
fn an_assembled_hessian_skips_the_symmetry_check_and_an_edited_one_does_not() {
    let asm = small_assembled();
    let p = asm.finish().unwrap();
    p.validate().unwrap();
    // Through hessian_mut the check is back: an asymmetric entry is named.
    let mut q = p.clone();
    q.hessian_mut()[(2, 0)] += 1.0;
    assert!(matches!(
        q.validate(),
        Err(QpError::AsymmetricHessian { row: 2, col: 0 })
    ));
    // Cleared, it is symmetric again by construction (zeros), and an edit is checked again.
    q.clear();
    q.validate().unwrap();
    q.hessian_mut()[(0, 1)] = 1.0;
    assert!(matches!(
        q.validate(),
        Err(QpError::AsymmetricHessian { row: 1, col: 0 })
    ));
}

#[test]
fn the_fast_finite_checks_name_the_first_bad_entry() {
    let model = WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 3, false);
    let mut p = QpProblem::new(model.dims());
    model.fill(&mut p, 0);
    p.validate().unwrap();
    for (bad, row, col) in [
        (f64::NAN, 17, 5),
        (f64::INFINITY, 3, 40),
        (f64::NEG_INFINITY, 0, 0),
    ] {
        let mut q = p.clone();
        q.ineq_matrix_mut()[(row, col)] = bad;
        match q.validate() {
            Err(QpError::NonFinite { what, row: r, col: c }) => {
                assert_eq!((what, r, c), ("ineq_matrix", row, col));
            }
            other => panic!("{bad} at ({row}, {col}): {other:?}"),
        }
        let mut q = p.clone();
        let n = q.dims().n;
        q.gradient_mut()[n - 1] = bad;
        assert!(matches!(
            q.validate(),
            Err(QpError::NonFinite { what: "gradient", row, .. }) if row == n - 1
        ));
    }
}
