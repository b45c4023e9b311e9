//! `QpAssembler` against a dense reference built by hand from the rows' dense Jacobians.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Helpers outside #[test] functions may panic.

use faer::Mat;
use mrqp_qp::{AssemblyError, QpAssembler, QpError};
use mrqp_tasks::{BoundRows, ConstraintRows, TaskRows, VariableBlock, VariableLayout};

/// A small deterministic generator (uniform in [-1, 1)).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Two entities (nv 3 and 2), two contacts (4 and 2 coefficients): n = 11.
fn layout() -> VariableLayout {
    VariableLayout::builder()
        .entity("a", &[false, true, true])
        .entity("b", &[true, true])
        .contact("c0", 4)
        .contact("c1", 2)
        .build()
        .unwrap()
}

fn random_task(l: &VariableLayout, k: usize, blocks: &[VariableBlock], rng: &mut Lcg) -> TaskRows {
    let mut t = TaskRows::new(l, k, blocks).unwrap();
    for i in 0..blocks.len() {
        let mut p = t.jacobian.piece_mut(i);
        for c in 0..p.ncols() {
            for r in 0..k {
                p[(r, c)] = rng.next();
            }
        }
    }
    for i in 0..k {
        t.rhs[i] = rng.next();
        t.weights[i] = 1.5 + rng.next();
    }
    t
}

fn random_constraint(
    l: &VariableLayout,
    k: usize,
    blocks: &[VariableBlock],
    equality: bool,
    rng: &mut Lcg,
) -> ConstraintRows {
    let mut c = ConstraintRows::new(l, k, blocks).unwrap();
    for i in 0..blocks.len() {
        let mut p = c.jacobian.piece_mut(i);
        for col in 0..p.ncols() {
            for r in 0..k {
                p[(r, col)] = rng.next();
            }
        }
    }
    for i in 0..k {
        let a = rng.next();
        if equality {
            c.lower[i] = a;
            c.upper[i] = a;
        } else {
            c.lower[i] = a - 1.0;
            c.upper[i] = if i == 0 { f64::INFINITY } else { a + 1.0 };
        }
    }
    c
}

/// `H += Jᵀ W J`, `g −= Jᵀ W r` with dense matrices.
fn dense_add(h: &mut Mat<f64>, g: &mut [f64], t: &TaskRows) {
    let j = t.jacobian.to_dense();
    let (k, n) = (j.nrows(), j.ncols());
    for a in 0..n {
        for b in 0..n {
            h[(a, b)] += (0..k).map(|r| j[(r, a)] * t.weights[r] * j[(r, b)]).sum::<f64>();
        }
        g[a] -= (0..k).map(|r| j[(r, a)] * t.weights[r] * t.rhs[r]).sum::<f64>();
    }
}

fn max_diff(a: faer::MatRef<'_, f64>, b: faer::MatRef<'_, f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut m: f64 = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    m
}

#[test]
fn assembled_problem_equals_dense_reference() {
    use VariableBlock::*;
    let l = layout();
    let n = l.n();
    assert_eq!(n, 11);
    let mut rng = Lcg(7);
    // Tasks over one block, two blocks (entity + force, given force first), and three blocks.
    let t1 = random_task(&l, 2, &[Acceleration(0)], &mut rng);
    let t2 = random_task(&l, 3, &[Force(0), Acceleration(1)], &mut rng);
    let t3 = random_task(&l, 4, &[Acceleration(1), Force(1), Acceleration(0)], &mut rng);
    let e1 = random_constraint(&l, 2, &[Acceleration(0), Force(0)], true, &mut rng);
    let e2 = random_constraint(&l, 1, &[Force(1)], true, &mut rng);
    let i1 = random_constraint(&l, 3, &[Acceleration(1), Force(1)], false, &mut rng);
    let mut b0 = BoundRows::new(&l, Force(0)).unwrap();
    b0.lower.fill(0.0);
    let mut b1 = BoundRows::new(&l, Acceleration(1)).unwrap();
    b1.lower.copy_from_slice(&[-2.0, -3.0]);
    b1.upper.copy_from_slice(&[2.0, 3.0]);
    let mut b1b = BoundRows::new(&l, Acceleration(1)).unwrap();
    b1b.lower.copy_from_slice(&[-1.0, -4.0]);
    b1b.upper.copy_from_slice(&[5.0, 1.0]);

    // Capacity of 4 inequality rows: one stays inactive.
    let mut asm = QpAssembler::new(&l, 3, 4);
    for round in 0..2 {
        asm.clear();
        for t in [&t1, &t2, &t3] {
            asm.add_task(t).unwrap();
        }
        asm.add_equality(&e1).unwrap();
        asm.add_equality(&e2).unwrap();
        asm.add_inequality(&i1).unwrap();
        asm.add_bounds(&b0).unwrap();
        asm.add_bounds(&b1).unwrap();
        asm.add_bounds(&b1b).unwrap();
        asm.add_force_regularisation(0.25).unwrap();
        asm.add_diagonal_regularisation(1e-3).unwrap();
        let p = asm.finish().unwrap();
        p.validate().unwrap();

        let mut h = Mat::<f64>::zeros(n, n);
        let mut g = vec![0.0; n];
        for t in [&t1, &t2, &t3] {
            dense_add(&mut h, &mut g, t);
        }
        for c in 5..11 {
            h[(c, c)] += 0.25;
        }
        for c in 0..n {
            h[(c, c)] += 1e-3;
        }
        assert!(max_diff(p.hessian(), h.as_ref()) < 1e-13, "round {round}: H");
        let dg = p
            .gradient()
            .iter()
            .zip(&g)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(dg < 1e-13, "round {round}: g");

        let mut a = Mat::<f64>::zeros(3, n);
        let (d1, d2) = (e1.jacobian.to_dense(), e2.jacobian.to_dense());
        for c in 0..n {
            a[(0, c)] = d1[(0, c)];
            a[(1, c)] = d1[(1, c)];
            a[(2, c)] = d2[(0, c)];
        }
        assert_eq!(max_diff(p.eq_matrix(), a.as_ref()), 0.0);
        assert_eq!(p.eq_rhs(), &[e1.lower[0], e1.lower[1], e2.lower[0]]);

        let mut cm = Mat::<f64>::zeros(4, n);
        let di = i1.jacobian.to_dense();
        for r in 0..3 {
            for c in 0..n {
                cm[(r, c)] = di[(r, c)];
            }
        }
        assert_eq!(max_diff(p.ineq_matrix(), cm.as_ref()), 0.0);
        assert_eq!(&p.ineq_lower()[..3], &i1.lower[..]);
        assert_eq!(&p.ineq_upper()[..3], &i1.upper[..]);
        assert_eq!(
            (p.ineq_lower()[3], p.ineq_upper()[3]),
            (f64::NEG_INFINITY, f64::INFINITY)
        );

        let inf = f64::INFINITY;
        let lb = [-inf, -inf, -inf, -1.0, -3.0, 0.0, 0.0, 0.0, 0.0, -inf, -inf];
        let ub = [inf, inf, inf, 2.0, 1.0, inf, inf, inf, inf, inf, inf];
        assert_eq!(p.lower_bounds(), &lb);
        assert_eq!(p.upper_bounds(), &ub);
    }
}

#[test]
fn objective_is_half_the_task_cost_up_to_a_constant() {
    use VariableBlock::*;
    let l = layout();
    let mut rng = Lcg(11);
    let t1 = random_task(&l, 3, &[Acceleration(0), Force(1)], &mut rng);
    let t2 = random_task(&l, 2, &[Acceleration(1)], &mut rng);
    let mut asm = QpAssembler::new(&l, 0, 0);
    asm.add_task(&t1).unwrap();
    asm.add_task(&t2).unwrap();
    let p = asm.finish().unwrap();
    let c0: f64 = [&t1, &t2]
        .iter()
        .map(|t| {
            (0..t.nrows())
                .map(|i| t.weights[i] * t.rhs[i] * t.rhs[i])
                .sum::<f64>()
        })
        .sum();
    for s in 0..5 {
        let x: Vec<f64> = (0..l.n()).map(|i| ((i + s) as f64 * 0.37).sin()).collect();
        let cost = t1.cost(&x).unwrap() + t2.cost(&x).unwrap();
        assert!((p.objective(&x) - 0.5 * (cost - c0)).abs() < 1e-12);
    }
}

#[test]
fn invalid_rows_are_typed_errors() {
    use VariableBlock::*;
    let l = layout();
    let mut rng = Lcg(3);
    let mut asm = QpAssembler::new(&l, 2, 1);
    // Not an equality.
    let ineq = random_constraint(&l, 2, &[Acceleration(0)], false, &mut rng);
    assert_eq!(
        asm.add_equality(&ineq),
        Err(AssemblyError::NotAnEquality { row: 0 })
    );
    // Capacity.
    let eq3 = random_constraint(&l, 3, &[Acceleration(0)], true, &mut rng);
    assert!(matches!(
        asm.add_equality(&eq3),
        Err(AssemblyError::CapacityExceeded {
            what: "equality",
            requested: 3,
            capacity: 2
        })
    ));
    assert!(matches!(
        asm.add_inequality(&ineq),
        Err(AssemblyError::CapacityExceeded {
            what: "inequality",
            ..
        })
    ));
    // Missing equalities at finish.
    let eq1 = random_constraint(&l, 1, &[Acceleration(1)], true, &mut rng);
    asm.add_equality(&eq1).unwrap();
    assert_eq!(
        asm.finish().err(),
        Some(AssemblyError::MissingEqualities {
            written: 1,
            capacity: 2
        })
    );
    // Rows over another layout.
    let other = VariableLayout::builder().entity("z", &[true; 4]).build().unwrap();
    let t = random_task(&other, 1, &[Acceleration(0)], &mut rng);
    assert_eq!(
        asm.add_task(&t),
        Err(AssemblyError::LayoutMismatch {
            expected: 11,
            found: 4
        })
    );
    // Mismatched lengths.
    let mut t = random_task(&l, 2, &[Acceleration(0)], &mut rng);
    t.weights.pop();
    assert!(matches!(
        asm.add_task(&t),
        Err(AssemblyError::WrongLength {
            what: "task weights",
            ..
        })
    ));
    assert_eq!(
        asm.add_force_regularisation(-1.0),
        Err(AssemblyError::BadWeight(-1.0))
    );
    assert!(asm.add_diagonal_regularisation(f64::NAN).is_err());
}

/// `clear` zeroes only what was written since the previous clear: a tick with many tasks and rows followed
/// by one with fewer (other blocks, other row counts) gives exactly the problem of a fresh assembler.
#[test]
fn clear_after_a_larger_tick_leaves_the_problem_of_a_fresh_assembler() {
    use VariableBlock::*;
    let l = layout();
    let mut rng = Lcg(11);
    let big = [
        random_task(&l, 3, &[Acceleration(0), Force(0), Force(1)], &mut rng),
        random_task(&l, 2, &[Acceleration(1), Acceleration(0)], &mut rng),
    ];
    let e_big = random_constraint(
        &l,
        2,
        &[Acceleration(0), Acceleration(1), Force(1)],
        true,
        &mut rng,
    );
    let i_big = random_constraint(&l, 4, &[Force(0), Force(1), Acceleration(1)], false, &mut rng);
    let small = random_task(&l, 2, &[Acceleration(1)], &mut rng);
    let e_small = random_constraint(&l, 2, &[Force(0)], true, &mut rng);
    let i_small = random_constraint(&l, 1, &[Acceleration(0)], false, &mut rng);

    let fill_small = |asm: &mut QpAssembler| {
        asm.clear();
        asm.add_task(&small).unwrap();
        asm.add_equality(&e_small).unwrap();
        asm.add_inequality(&i_small).unwrap();
        asm.add_diagonal_regularisation(1e-3).unwrap();
    };
    let mut reused = QpAssembler::new(&l, 2, 4);
    reused.clear();
    for t in &big {
        reused.add_task(t).unwrap();
    }
    reused.add_equality(&e_big).unwrap();
    reused.add_inequality(&i_big).unwrap();
    reused.add_force_regularisation(0.5).unwrap();
    reused.add_diagonal_regularisation(1e-3).unwrap();
    let mut fresh = QpAssembler::new(&l, 2, 4);
    fill_small(&mut fresh);
    let f = fresh.finish().unwrap();
    // Control: before the clear the reused problem differs from the fresh one in every matrix, so a clear
    // that left the larger tick's entries behind would be seen below.
    {
        let p = reused.finish().unwrap();
        assert!(max_diff(p.hessian(), f.hessian()) > 0.1);
        assert!(max_diff(p.eq_matrix(), f.eq_matrix()) > 0.1);
        assert!(max_diff(p.ineq_matrix(), f.ineq_matrix()) > 0.1);
    }
    fill_small(&mut reused);
    let p = reused.finish().unwrap();
    assert_eq!(max_diff(p.hessian(), f.hessian()), 0.0);
    assert_eq!(max_diff(p.eq_matrix(), f.eq_matrix()), 0.0);
    assert_eq!(max_diff(p.ineq_matrix(), f.ineq_matrix()), 0.0);
    assert_eq!(p.gradient(), f.gradient());
    assert_eq!(p.eq_rhs(), f.eq_rhs());
    assert_eq!(p.ineq_lower(), f.ineq_lower());
    assert_eq!(p.ineq_upper(), f.ineq_upper());
    p.validate().unwrap();
}

/// `validate` checks only the rows the assembler wrote (the rest is zero by construction): a NaN in a task
/// or an inequality row is still found, at its entry, in the matrix it went to, after any number of clears;
/// the same ticks without the NaN validate.
#[test]
fn validate_finds_a_non_finite_entry_the_assembler_wrote() {
    let l = layout();
    let mut rng = Lcg(7);
    let acc_a = VariableBlock::Acceleration(l.entity_id("a").unwrap());
    let f1 = VariableBlock::Force(l.contact_id("c1").unwrap());
    let task = random_task(&l, 3, &[acc_a, f1], &mut rng);
    let eq = random_constraint(&l, 2, &[acc_a], true, &mut rng);
    let ineq = random_constraint(&l, 4, &[f1], false, &mut rng);
    let mut asm = QpAssembler::new(&l, 2, 4);
    let fill = |asm: &mut QpAssembler, task: &TaskRows, ineq: &ConstraintRows| {
        asm.clear();
        asm.add_task(task).unwrap();
        asm.add_equality(&eq).unwrap();
        asm.add_inequality(ineq).unwrap();
        asm.finish().unwrap().validate()
    };
    assert_eq!(fill(&mut asm, &task, &ineq), Ok(()));

    // A NaN in the task's force piece (row 1, force column 1): H's force block is not finite.
    let mut bad_task = task.clone();
    bad_task.jacobian.piece_mut(1)[(1, 1)] = f64::NAN;
    let f1_cols = l.block(f1).unwrap();
    match fill(&mut asm, &bad_task, &ineq) {
        Err(QpError::NonFinite {
            what: "hessian",
            row,
            col,
        }) => assert!(f1_cols.contains(&row) || f1_cols.contains(&col), "({row}, {col})"),
        other => panic!("expected a non-finite hessian entry, got {other:?}"),
    }
    assert_eq!(fill(&mut asm, &task, &ineq), Ok(()));

    // An infinite entry in inequality row 2 on force column 0 of c1.
    let mut bad_ineq = ineq.clone();
    bad_ineq.jacobian.piece_mut(0)[(2, 0)] = f64::INFINITY;
    assert_eq!(
        fill(&mut asm, &task, &bad_ineq),
        Err(QpError::NonFinite {
            what: "ineq_matrix",
            row: 2,
            col: f1_cols.start,
        })
    );
    assert_eq!(fill(&mut asm, &task, &ineq), Ok(()));
}

#[test]
fn rewritten_inequality_rows_equal_a_whole_assembly_with_them() {
    let l = layout();
    let mut rng = Lcg(11);
    let acc_a = VariableBlock::Acceleration(l.entity_id("a").unwrap());
    let f1 = VariableBlock::Force(l.contact_id("c1").unwrap());
    let task = random_task(&l, 3, &[acc_a, f1], &mut rng);
    let eq = random_constraint(&l, 2, &[acc_a], true, &mut rng);
    let first = random_constraint(&l, 2, &[acc_a], false, &mut rng);
    let cuts = random_constraint(&l, 3, &[f1], false, &mut rng);
    let moved = random_constraint(&l, 3, &[f1], false, &mut rng);
    let assemble = |asm: &mut QpAssembler, cuts: &ConstraintRows| {
        asm.clear();
        asm.add_task(&task).unwrap();
        asm.add_equality(&eq).unwrap();
        asm.add_inequality(&first).unwrap();
        asm.add_inequality(cuts).unwrap();
    };
    // Assembled with the first cuts, then the cuts rewritten in place: the problem of an assembly with the
    // moved cuts, entry for entry (sides included).
    let mut asm = QpAssembler::new(&l, 2, 6);
    assemble(&mut asm, &cuts);
    asm.rewrite_inequality(2, &moved).unwrap();
    let mut whole = QpAssembler::new(&l, 2, 6);
    assemble(&mut whole, &moved);
    let (a, b) = (asm.finish().unwrap(), whole.finish().unwrap());
    assert_eq!(max_diff(a.ineq_matrix(), b.ineq_matrix()), 0.0);
    assert_eq!(a.ineq_lower(), b.ineq_lower());
    assert_eq!(a.ineq_upper(), b.ineq_upper());
    assert_eq!(a.validate(), Ok(()));
    // The control: the same rows rewritten one row too low differ from the whole assembly.
    let mut shifted = QpAssembler::new(&l, 2, 6);
    assemble(&mut shifted, &cuts);
    shifted.rewrite_inequality(1, &moved).unwrap();
    assert!(max_diff(shifted.problem().ineq_matrix(), b.ineq_matrix()) > 0.0);
    // Rows past those written this tick are refused.
    assert!(matches!(
        asm.rewrite_inequality(3, &moved),
        Err(AssemblyError::CapacityExceeded { .. })
    ));
}
