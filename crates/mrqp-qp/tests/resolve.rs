//! `QpBackend::resolve`: after a solve, a few inequality rows change (coefficients and sides, as the exact
//! friction cones' cuts do between refinement rounds) and the active set continues from its factorisations
//! and working set. Its answer must be a fresh solve's on the changed problem, on whole-body QPs (positive
//! definite, and with the pole's block semi-definite: proximal passes) and on dense random ones.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_qp::testing::{WholeBodyForm, WholeBodyModel, random_feasible_qp};
use mrqp_qp::*;

fn backend() -> ActiveSetBackend {
    ActiveSetBackend::new(ActiveSetSettings::default()).unwrap()
}

/// `max |a − b| / (1 + max |b|)`.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Changes `count` inequality rows of `p`: with `loosen`, first a row active at the solution `x` loses its
/// sides (it must leave the working set); then rows turned a little (coefficients scaled column by column)
/// with a side moved past their value at `x`, so that `x` violates them (cuts; an active one among them
/// leaves the working set and may come back). Returns the changed rows.
fn cut_rows(p: &mut QpProblem, x: &[f64], count: usize, loosen: bool) -> Vec<usize> {
    let n_in = p.dims().n_in;
    let values: Vec<f64> = (0..n_in)
        .map(|k| (0..x.len()).map(|j| p.ineq_matrix()[(k, j)] * x[j]).sum())
        .collect();
    let tight = |v: f64, side: f64| side.is_finite() && (v - side).abs() <= 1e-7 * (1.0 + v.abs());
    let active: Vec<bool> = (0..n_in)
        .map(|k| tight(values[k], p.ineq_upper()[k]) || tight(values[k], p.ineq_lower()[k]))
        .collect();
    let mut changed = Vec::new();
    if loosen {
        let k = (0..n_in)
            .find(|&k| active[k] && p.ineq_lower()[k] != p.ineq_upper()[k])
            .expect("no active row to loosen");
        p.ineq_upper_mut()[k] = f64::INFINITY;
        p.ineq_lower_mut()[k] = f64::NEG_INFINITY;
        changed.push(k);
    }
    for k in 0..n_in {
        if changed.len() == count {
            break;
        }
        let row_norm: f64 = (0..x.len()).map(|j| p.ineq_matrix()[(k, j)].abs()).sum();
        let (lo, hi) = (p.ineq_lower()[k], p.ineq_upper()[k]);
        if row_norm == 0.0 || changed.contains(&k) || lo == hi {
            continue;
        }
        let mut m = p.ineq_matrix_mut();
        for j in 0..x.len() {
            m[(k, j)] *= 1.0 + 0.05 * ((j % 3) as f64 - 1.0);
        }
        let v: f64 = (0..x.len()).map(|j| p.ineq_matrix()[(k, j)] * x[j]).sum();
        if hi.is_finite() || !lo.is_finite() {
            // Pulled below the value at x (a row without sides gets one).
            p.ineq_upper_mut()[k] = v - 0.05 * (1.0 + v.abs());
            p.ineq_lower_mut()[k] = lo.min(p.ineq_upper()[k] - 1.0);
        } else {
            p.ineq_lower_mut()[k] = v + 0.05 * (1.0 + v.abs());
        }
        changed.push(k);
    }
    assert_eq!(changed.len(), count, "not enough rows to change");
    changed
}

/// Solves `p`, changes rows, and compares `resolve` with a fresh backend's solve of the changed problem.
/// Returns the difference between the two answers and the difference between `resolve` told no row
/// changed and the fresh solve (the negative control).
fn compare(mut p: QpProblem, count: usize, loosen: bool, what: &str) -> (f64, f64) {
    let n = p.dims().n;
    let mut b = backend();
    b.setup(p.dims()).unwrap();
    let mut x = vec![0.0; n];
    let first = b.solve(&p, &mut x);
    assert!(first.status.is_solved(), "{what}: {:?}", first.status);
    let original = p.clone();
    let changed = cut_rows(&mut p, &x, count, loosen);

    let mut fresh = backend();
    fresh.setup(p.dims()).unwrap();
    let mut x_fresh = vec![0.0; n];
    let r_fresh = fresh.solve(&p, &mut x_fresh);
    assert!(r_fresh.status.is_solved(), "{what}: fresh {:?}", r_fresh.status);

    // The negative control: a second backend through the same first solve, then told that nothing
    // changed: the continuation keeps the old answer, which the comparison must tell apart.
    let mut blind = backend();
    blind.setup(p.dims()).unwrap();
    let mut x_blind = vec![0.0; n];
    assert!(blind.solve(&original, &mut x_blind).status.is_solved());
    let r_blind = blind.resolve(&p, &[], &mut x_blind);

    let r = b.resolve(&p, &changed, &mut x);
    assert!(r.status.is_solved(), "{what}: resolve {:?}", r.status);
    assert!(
        (r.objective - r_fresh.objective).abs() <= 1e-8 * (1.0 + r_fresh.objective.abs()),
        "{what}: objective {} vs fresh {}",
        r.objective,
        r_fresh.objective
    );
    let blind_diff = if r_blind.status.is_solved() {
        rel_diff(&x_blind, &x_fresh)
    } else {
        f64::INFINITY
    };
    (rel_diff(&x, &x_fresh), blind_diff)
}

#[test]
fn resolve_after_changed_rows_gives_a_fresh_solves_answer() {
    let mut exercised = 0;
    for form in [
        WholeBodyForm::TorquesEliminated,
        WholeBodyForm::TorquesAsVariables,
    ] {
        for psd_pole in [false, true] {
            let model = WholeBodyModel::multi_robot(form, 11, psd_pole);
            if model.dims().n_in == 0 {
                // This form has no inequality rows (its friction pyramids are bounds): nothing to change.
                continue;
            }
            exercised += 1;
            for (count, loosen) in [(1, false), (3, false), (3, true)] {
                let mut p = QpProblem::new(model.dims());
                model.fill(&mut p, 2);
                let what = format!("{form:?} psd pole {psd_pole}, {count} rows, loosen {loosen}");
                let (diff, blind) = compare(p, count, loosen, &what);
                println!("{what}: resolve vs fresh {diff:e}, told nothing {blind:e}");
                assert!(diff <= 1e-7, "{what}: {diff:e}");
                assert!(blind > 1e-4, "{what}: the control did not differ: {blind:e}");
            }
        }
    }
    assert!(exercised >= 2, "no whole-body form with inequality rows");
    for seed in 0..6 {
        for psd in [false, true] {
            let (p, _) = random_feasible_qp(seed, 30, 5, 20, psd);
            let what = format!("random seed {seed} psd {psd}");
            let (diff, blind) = compare(p, 2, true, &what);
            println!("{what}: resolve vs fresh {diff:e}, told nothing {blind:e}");
            assert!(diff <= 1e-7, "{what}: {diff:e}");
            assert!(blind > 1e-4, "{what}: the control did not differ: {blind:e}");
        }
    }
}

#[test]
fn resolve_without_a_solved_last_solve_solves_anew() {
    let model = WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 3, false);
    let mut p = QpProblem::new(model.dims());
    model.fill(&mut p, 0);
    let n = p.dims().n;
    // No solve before: the continuation has nothing to continue and solves anew.
    let mut b = backend();
    b.setup(p.dims()).unwrap();
    let mut x = vec![0.0; n];
    let r = b.resolve(&p, &[0, 1], &mut x);
    let mut fresh = backend();
    fresh.setup(p.dims()).unwrap();
    let mut x_fresh = vec![0.0; n];
    let r_fresh = fresh.solve(&p, &mut x_fresh);
    assert_eq!(r.status, r_fresh.status);
    assert_eq!(x, x_fresh, "the same whole solve, bit for bit");
    // A row index past the problem's rows: a whole solve too, not a panic.
    let r = b.resolve(&p, &[p.dims().n_in + 5], &mut x);
    assert!(r.status.is_solved(), "{:?}", r.status);
    assert!(rel_diff(&x, &x_fresh) <= 1e-9);
}
