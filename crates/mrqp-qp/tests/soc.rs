//! Second-order-cone rows: a point mass with an exact friction cone against its analytic solution, cone vs
//! pyramids, balls with offsets, Clarabel's pattern reuse, validation, the active-set backend's refusal and
//! the assembler's cone rows.

// Test helpers outside `#[test]` functions set up backends and layouts with known-valid input.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use mrqp_qp::*;
use mrqp_tasks::{BlockRows, ConstraintRows, TaskRows, VariableBlock, VariableLayout};

const MASS: f64 = 2.0;
const G: f64 = 9.81;
const MU: f64 = 0.5;
const FORCE_REG: f64 = 1e-3;

fn clarabel() -> ClarabelBackend {
    ClarabelBackend::new(ClarabelSettings::tight()).expect("tight settings are valid")
}

fn active_set() -> ActiveSetBackend {
    ActiveSetBackend::new(ActiveSetSettings::default()).expect("default settings are valid")
}

fn solve(b: &mut dyn QpBackend, p: &QpProblem) -> (SolveReport, Vec<f64>) {
    let mut x = vec![0.0; p.dims().n];
    let r = b.solve(p, &mut x);
    (r, x)
}

/// A point mass `x = (a, f)`: acceleration `a ∈ ℝ³` and contact force `f ∈ ℝ³` (contact frame = world,
/// normal `z`).
fn point_mass_layout() -> VariableLayout {
    VariableLayout::builder()
        .entity("mass", &[false; 3])
        .contact("ground", 3)
        .build()
        .unwrap()
}

/// How the friction of the point mass is modelled.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Friction {
    /// The exact cone `(μ f_z, f_x, f_y) ∈ K₃`.
    Cone,
    /// `|f_x| ≤ c f_z`, `|f_y| ≤ c f_z` (four rows).
    Pyramid(f64),
}

/// `m a − f = m g`, `a_z = 0`, task `a_t → a_des` (unit weights), `½ ε ‖f‖²`, and the friction model.
fn point_mass(a_des: [f64; 2], mu: f64, friction: Friction) -> QpAssembler {
    let l = point_mass_layout();
    let mut asm = match friction {
        Friction::Cone => QpAssembler::with_cones(&l, 4, 0, &[3]),
        Friction::Pyramid(_) => QpAssembler::new(&l, 4, 4),
    };
    fill_point_mass(&mut asm, &l, a_des, mu, friction);
    asm
}

fn fill_point_mass(asm: &mut QpAssembler, l: &VariableLayout, a_des: [f64; 2], mu: f64, friction: Friction) {
    use VariableBlock::*;
    asm.clear();
    let mut dynamics = ConstraintRows::new(l, 3, &[Acceleration(0), Force(0)]).unwrap();
    for i in 0..3 {
        dynamics.jacobian.piece_mut(0)[(i, i)] = MASS;
        dynamics.jacobian.piece_mut(1)[(i, i)] = -1.0;
    }
    dynamics.lower.copy_from_slice(&[0.0, 0.0, -MASS * G]);
    dynamics.upper.copy_from_slice(&[0.0, 0.0, -MASS * G]);
    asm.add_equality(&dynamics).unwrap();
    let mut ground = ConstraintRows::new(l, 1, &[Acceleration(0)]).unwrap();
    ground.jacobian.piece_mut(0)[(0, 2)] = 1.0;
    ground.lower[0] = 0.0;
    ground.upper[0] = 0.0;
    asm.add_equality(&ground).unwrap();
    let mut task = TaskRows::new(l, 2, &[Acceleration(0)]).unwrap();
    task.jacobian.piece_mut(0)[(0, 0)] = 1.0;
    task.jacobian.piece_mut(0)[(1, 1)] = 1.0;
    task.rhs.copy_from_slice(&a_des);
    asm.add_task(&task).unwrap();
    asm.add_force_regularisation(FORCE_REG).unwrap();
    match friction {
        Friction::Cone => {
            asm.add_cone(&friction_cone_rows(l, mu), &[0.0; 3]).unwrap();
        }
        Friction::Pyramid(c) => {
            let mut rows = ConstraintRows::new(l, 4, &[Force(0)]).unwrap();
            let mut p = rows.jacobian.piece_mut(0);
            for (r, (t, sign)) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)].into_iter().enumerate() {
                p[(r, t)] = sign;
                p[(r, 2)] = -c;
            }
            rows.upper.fill(0.0);
            asm.add_inequality(&rows).unwrap();
        }
    }
}

/// `[[0, 0, μ], [1, 0, 0], [0, 1, 0]]` on the force block: the cone variable is `(μ f_z, f_x, f_y)`.
fn friction_cone_rows(l: &VariableLayout, mu: f64) -> BlockRows {
    let mut j = BlockRows::new(l, 3, &[VariableBlock::Force(0)]).unwrap();
    let mut p = j.piece_mut(0);
    p[(0, 2)] = mu;
    p[(1, 0)] = 1.0;
    p[(2, 1)] = 1.0;
    j
}

/// The analytic optimum: `f_z = m g`, `f_t = m a_t`, and `a_t` minimises
/// `½ ‖a_t − a_des‖² + ½ ε m² ‖a_t‖²` on the disk `‖a_t‖ ≤ μ g`: the unconstrained minimum
/// `a_des / (1 + ε m²)`, or its projection onto the disk (the cost is isotropic around it).
fn analytic(a_des: [f64; 2], mu: f64) -> (Vec<f64>, bool) {
    let s = 1.0 + FORCE_REG * MASS * MASS;
    let (mut ax, mut ay) = (a_des[0] / s, a_des[1] / s);
    let norm = ax.hypot(ay);
    let on_boundary = norm > mu * G;
    if on_boundary {
        ax *= mu * G / norm;
        ay *= mu * G / norm;
    }
    (vec![ax, ay, 0.0, MASS * ax, MASS * ay, MASS * G], on_boundary)
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{what}[{i}]: {x} vs {y}");
    }
}

/// `μ f_z − ‖f_t‖` of the point mass's solution (`> 0` strictly inside the cone).
fn cone_margin(x: &[f64], mu: f64) -> f64 {
    mu * x[5] - x[3].hypot(x[4])
}

#[test]
fn friction_cone_solution_is_inside_or_on_the_boundary_as_the_analytic_one() {
    for (a_des, expect_boundary) in [
        ([2.0, 1.0], false),
        ([-3.0, 0.5], false),
        ([6.0, 8.0], true),
        ([-12.0, 4.0], true),
        ([0.0, -20.0], true),
    ] {
        let asm = point_mass(a_des, MU, Friction::Cone);
        let p = asm.finish().unwrap();
        p.validate().unwrap();
        let mut b = clarabel();
        b.setup(p.dims()).unwrap();
        let (r, x) = solve(&mut b, p);
        assert_eq!(r.status, SolveStatus::Solved, "{a_des:?}");
        let (x_ref, on_boundary) = analytic(a_des, MU);
        assert_eq!(on_boundary, expect_boundary, "{a_des:?}");
        assert_close(&x, &x_ref, 1e-7, "x");
        assert!((r.objective - p.objective(&x_ref)).abs() < 1e-7 * (1.0 + r.objective.abs()));
        assert!(r.primal_residual < 1e-8, "{}", r.primal_residual);
        assert!(r.dual_residual < 1e-7, "{}", r.dual_residual);

        let margin = cone_margin(&x, MU);
        let lambda = b.multipliers().soc();
        assert_eq!(lambda.len(), 3);
        // λ ∈ K₃ and λᵀ s = 0 with s = (μ f_z, f_x, f_y).
        let s = [MU * x[5], x[3], x[4]];
        assert!(lambda[0] + 1e-9 >= lambda[1].hypot(lambda[2]), "{lambda:?}");
        let comp: f64 = lambda.iter().zip(&s).map(|(l, s)| l * s).sum();
        assert!(comp.abs() < 1e-6, "complementarity {comp}");
        if expect_boundary {
            assert!(margin.abs() < 1e-7 * MASS * G, "{a_des:?}: margin {margin}");
            // The cone pushes back: a nonzero multiplier on the boundary of K₃, opposite to the demand.
            assert!(lambda[0] > 1e-3, "{lambda:?}");
            assert!((lambda[0] - lambda[1].hypot(lambda[2])).abs() < 1e-6 * lambda[0]);
            assert!(lambda[1] * a_des[0] + lambda[2] * a_des[1] < 0.0, "{lambda:?}");
        } else {
            assert!(margin > 0.1 * MU * MASS * G, "{a_des:?}: margin {margin}");
            assert!(lambda.iter().all(|l| l.abs() < 1e-6), "{lambda:?}");
        }
    }
}

#[test]
fn cone_optimum_lies_between_the_inner_and_outer_pyramid_optima() {
    // A demand beyond the cone and off the pyramids' axes.
    let a_des = [6.0, 3.0];
    let objective = |friction: Friction, b: &mut dyn QpBackend| {
        let asm = point_mass(a_des, MU, friction);
        let p = asm.finish().unwrap();
        b.setup(p.dims()).unwrap();
        let (r, x) = solve(b, p);
        assert_eq!(r.status, SolveStatus::Solved, "{} {friction:?}", b.name());
        assert!(r.primal_residual < 1e-8);
        (r.objective, x)
    };
    let (cone, x_cone) = objective(Friction::Cone, &mut clarabel());
    let (_, on_boundary) = analytic(a_des, MU);
    assert!(on_boundary);
    // Inner pyramid: the square inscribed in the disk of the cone's section; outer: the square around it.
    let inner_c = MU / std::f64::consts::SQRT_2;
    for b in [&mut clarabel() as &mut dyn QpBackend, &mut active_set()] {
        let (inner, x_inner) = objective(Friction::Pyramid(inner_c), b);
        let (outer, x_outer) = objective(Friction::Pyramid(MU), b);
        assert!(outer < cone - 1e-3, "{}: outer {outer} cone {cone}", b.name());
        assert!(cone < inner - 1e-3, "{}: cone {cone} inner {inner}", b.name());
        // The inner pyramid's force is inside the cone, the outer's is outside it.
        assert!(cone_margin(&x_inner, MU) > -1e-9);
        assert!(cone_margin(&x_outer, MU) < -1e-3);
    }
    assert!(cone_margin(&x_cone, MU).abs() < 1e-6);
}

/// `min ½ ‖x − p‖² + ½ ‖y − q‖²` over the balls `‖x − c‖ ≤ r` (x ∈ ℝ², a cone of size 3) and
/// `‖y − d‖ ≤ ρ` (y ∈ ℝ³, size 4): `D x + e = (r, x − c)` and `(ρ, y − d)`, with nonzero offsets.
/// With `swap`, the cones are declared in the other order (the y-ball first).
fn balls(p_target: [f64; 2], q_target: [f64; 3], swap: bool) -> QpProblem {
    let (c, r) = ([1.0, -1.0], 0.5);
    let (d, rho) = ([0.0, 2.0, 1.0], 1.5);
    let mut p = QpProblem::with_soc(
        QpDims::new(5, 0, 0).with_soc(7),
        if swap { &[4, 3] } else { &[3, 4] },
    );
    for i in 0..5 {
        p.hessian_mut()[(i, i)] = 1.0;
    }
    let g: Vec<f64> = p_target.iter().chain(&q_target).map(|v| -v).collect();
    p.gradient_mut().copy_from_slice(&g);
    let (x0, y0) = if swap { (4, 0) } else { (0, 3) };
    p.soc_offset_mut()[x0] = r;
    p.soc_offset_mut()[y0] = rho;
    for i in 0..2 {
        p.soc_matrix_mut()[(x0 + 1 + i, i)] = 1.0;
        p.soc_offset_mut()[x0 + 1 + i] = -c[i];
    }
    for i in 0..3 {
        p.soc_matrix_mut()[(y0 + 1 + i, 2 + i)] = 1.0;
        p.soc_offset_mut()[y0 + 1 + i] = -d[i];
    }
    p
}

/// The projection of `p` onto the ball `‖v − c‖ ≤ r`.
fn project(p: &[f64], c: &[f64], r: f64) -> Vec<f64> {
    let dist = p
        .iter()
        .zip(c)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let t = if dist > r { r / dist } else { 1.0 };
    p.iter().zip(c).map(|(a, b)| b + t * (a - b)).collect()
}

#[test]
fn balls_with_offsets_project_onto_both_cones() {
    for swap in [false, true] {
        for (pt, qt) in [([3.0, 1.0], [0.5, 2.0, 1.2]), ([1.1, -0.9], [4.0, -1.0, 0.0])] {
            let p = balls(pt, qt, swap);
            p.validate().unwrap();
            let mut b = clarabel();
            b.setup(p.dims()).unwrap();
            let (r, x) = solve(&mut b, &p);
            assert_eq!(r.status, SolveStatus::Solved);
            let mut x_ref = project(&pt, &[1.0, -1.0], 0.5);
            x_ref.extend(project(&qt, &[0.0, 2.0, 1.0], 1.5));
            assert_close(&x, &x_ref, 1e-7, "x");
            assert!(r.primal_residual < 1e-8);
            assert!(r.dual_residual < 1e-7);
            assert_eq!(b.multipliers().soc().len(), 7);
        }
    }
}

#[test]
fn primal_residual_measures_the_cone_violation() {
    let p = balls([0.0; 2], [0.0; 3], false);
    // x on the first ball's centre (inside), y at distance 2.5 from d: violation 2.5 − 1.5 = 1.
    let x = [1.0, -1.0, 0.0, 2.0 + 2.5, 1.0];
    assert!((p.soc_violation(&x) - 1.0).abs() < 1e-12);
    assert!((p.primal_residual(&x) - 1.0).abs() < 1e-12);
    let inside = [1.0, -1.0, 0.0, 2.0, 1.0];
    assert_eq!(p.soc_violation(&inside), 0.0);
    assert_eq!(p.primal_residual(&inside), 0.0);
    // A plain QP has no cone violation.
    assert_eq!(QpProblem::new(QpDims::new(5, 0, 0)).soc_violation(&x), 0.0);
}

#[test]
fn clarabel_reuses_the_pattern_when_only_cone_values_change() {
    let l = point_mass_layout();
    let mut asm = QpAssembler::with_cones(&l, 4, 0, &[3]);
    let mut b = clarabel();
    b.setup(asm.dims()).unwrap();
    for (k, (a_des, mu)) in [
        ([6.0, 8.0], 0.5),
        ([2.0, 1.0], 0.3),
        ([-9.0, 1.0], 0.8),
        ([6.0, 8.0], 0.2),
    ]
    .into_iter()
    .enumerate()
    {
        fill_point_mass(&mut asm, &l, a_des, mu, Friction::Cone);
        let (r, x) = solve(&mut b, asm.finish().unwrap());
        assert_eq!(r.status, SolveStatus::Solved);
        assert_close(&x, &analytic(a_des, mu).0, 1e-7, "x");
        assert_eq!(b.rebuilds(), 1, "solve {k}");
    }

    // Same dimensions, other cone sizes: a rebuild, and the right answer.
    let mut b = clarabel();
    let p = balls([3.0, 1.0], [0.5, 2.0, 1.2], false);
    b.setup(p.dims()).unwrap();
    let (_, x0) = solve(&mut b, &p);
    assert_eq!(b.rebuilds(), 1);
    let p = balls([3.0, 1.0], [0.5, 2.0, 1.2], true);
    let (r, x1) = solve(&mut b, &p);
    assert_eq!(r.status, SolveStatus::Solved);
    assert_eq!(b.rebuilds(), 2);
    assert_close(&x1, &x0, 1e-7, "x");

    // A nonzero of D outside the first pattern: a rebuild, and the new entry is used.
    let mut p = balls([3.0, 1.0], [0.5, 2.0, 1.2], true);
    p.soc_matrix_mut()[(0, 0)] = 0.25; // ρ + x_0 / 4 for the y-ball.
    let (r, x2) = solve(&mut b, &p);
    assert_eq!(r.status, SolveStatus::Solved);
    assert_eq!(b.rebuilds(), 3);
    assert!(r.primal_residual < 1e-8);
    assert!(p.soc_violation(&x2) < 1e-8);
}

#[test]
fn unwritten_cone_holds_trivially() {
    // A cone allocated but not written this tick (D = 0, e = 0: s = 0 is the apex) does not constrain x.
    let l = point_mass_layout();
    let mut asm = QpAssembler::with_cones(&l, 4, 0, &[3, 3]);
    fill_point_mass(&mut asm, &l, [6.0, 8.0], MU, Friction::Cone);
    assert_eq!(asm.cones_used(), 1);
    let p = asm.finish().unwrap();
    let mut b = clarabel();
    b.setup(p.dims()).unwrap();
    let (r, x) = solve(&mut b, p);
    assert!(r.status.is_solved(), "{:?}", r.status);
    assert_close(&x, &analytic([6.0, 8.0], MU).0, 1e-6, "x");
}

#[test]
fn validation_rejects_bad_cones_and_values() {
    let dims = QpDims::new(3, 0, 0);
    let bad_cone = QpProblem::with_soc(dims.with_soc(3), &[1, 2]);
    assert_eq!(bad_cone.validate(), Err(QpError::BadCone { index: 0, size: 1 }));
    let empty_cone = QpProblem::with_soc(dims.with_soc(3), &[3, 0]);
    assert_eq!(empty_cone.validate(), Err(QpError::BadCone { index: 1, size: 0 }));
    let mismatch = QpProblem::with_soc(dims.with_soc(4), &[3]);
    assert_eq!(
        mismatch.validate(),
        Err(QpError::DimensionMismatch {
            what: "soc cone sizes",
            expected: 4,
            found: 3
        })
    );
    let undeclared = QpProblem::new(dims.with_soc(3));
    assert_eq!(
        undeclared.validate(),
        Err(QpError::DimensionMismatch {
            what: "soc cone sizes",
            expected: 3,
            found: 0
        })
    );
    let without_rows = QpProblem::with_soc(dims, &[3]);
    assert!(matches!(
        without_rows.validate(),
        Err(QpError::DimensionMismatch { .. })
    ));

    let mut nan = QpProblem::with_soc(dims.with_soc(3), &[3]);
    nan.validate().unwrap();
    nan.soc_matrix_mut()[(1, 2)] = f64::NAN;
    assert_eq!(
        nan.validate(),
        Err(QpError::NonFinite {
            what: "soc_matrix",
            row: 1,
            col: 2
        })
    );
    let mut inf = QpProblem::with_soc(dims.with_soc(3), &[3]);
    inf.soc_offset_mut()[2] = f64::INFINITY;
    assert_eq!(
        inf.validate(),
        Err(QpError::NonFinite {
            what: "soc_offset",
            row: 2,
            col: 0
        })
    );

    // Clarabel reports each as invalid input, without touching x.
    for p in [&bad_cone, &empty_cone, &nan, &inf] {
        let mut b = clarabel();
        b.setup(p.dims()).unwrap();
        let mut x = [7.0; 3];
        let r = b.solve(p, &mut x);
        assert_eq!(r.status, SolveStatus::InvalidInput);
        assert_eq!(r.error, p.validate().err());
        assert_eq!(x, [7.0; 3]);
    }
    // A problem with cone rows given to a backend set up without them (and the reverse).
    let mut b = clarabel();
    b.setup(dims).unwrap();
    let r = b.solve(&nan, &mut [0.0; 3]);
    assert_eq!(
        r.error,
        Some(QpError::DimensionMismatch {
            what: "cone rows",
            expected: 0,
            found: 3
        })
    );
    b.setup(dims.with_soc(3)).unwrap();
    let r = b.solve(&QpProblem::new(dims), &mut [0.0; 3]);
    assert_eq!(r.status, SolveStatus::InvalidInput);
}

#[test]
fn active_set_refuses_cones_with_a_typed_error() {
    let unsupported = QpError::Unsupported {
        what: "second-order cone rows",
    };
    let asm = point_mass([6.0, 8.0], MU, Friction::Cone);
    let p = asm.finish().unwrap();
    let mut b = active_set();
    assert_eq!(b.setup(p.dims()), Err(unsupported));
    // Set up for the same sizes without cone rows, then given the cone problem.
    let plain = QpDims::new(p.dims().n, p.dims().n_eq, p.dims().n_in);
    b.setup(plain).unwrap();
    let mut x = vec![1.0; plain.n];
    let r = b.solve(p, &mut x);
    assert_eq!(r.status, SolveStatus::InvalidInput);
    assert_eq!(r.error, Some(unsupported));
    assert!(x.iter().all(|&v| v == 1.0));
    // A problem that declares a cone without rows is refused the same way.
    let r = b.solve(&QpProblem::with_soc(plain, &[3]), &mut x);
    assert_eq!(r.error, Some(unsupported));
    assert!(b.multipliers().soc().is_empty());
    // Not set up at all: that error first.
    let r = active_set().solve(p, &mut x);
    assert_eq!(r.error, Some(QpError::NotSetUp));
}

#[test]
fn assembler_writes_and_clears_cone_rows() {
    use VariableBlock::*;
    let l = VariableLayout::builder()
        .entity("a", &[false, true])
        .contact("c0", 3)
        .contact("c1", 3)
        .build()
        .unwrap();
    let mut asm = QpAssembler::with_cones(&l, 0, 1, &[3, 4]);
    assert_eq!(asm.dims(), QpDims::new(8, 0, 1).with_soc(7));
    assert_eq!(asm.problem().soc_cones(), &[3, 4]);
    assert_eq!(asm.cones_used(), 0);

    let first = friction_cone_rows(&l, 0.7);
    // Size 4 over the second force block and the acceleration: J = [1 2 | 0 0 3; …].
    let mut second = BlockRows::new(&l, 4, &[Force(1), Acceleration(0)]).unwrap();
    for r in 0..4 {
        for c in 0..3 {
            second.piece_mut(0)[(r, c)] = (1 + r * 3 + c) as f64;
        }
        second.piece_mut(1)[(r, 1)] = -(r as f64);
    }
    // Errors first: wrong size for cone 0, wrong offset length.
    assert_eq!(
        asm.add_cone(&second, &[0.0; 4]),
        Err(AssemblyError::ConeSize {
            cone: 0,
            expected: 3,
            found: 4
        })
    );
    assert!(matches!(
        asm.add_cone(&first, &[0.0; 2]),
        Err(AssemblyError::WrongLength { .. })
    ));
    let other = point_mass_layout();
    assert!(matches!(
        asm.add_cone(&friction_cone_rows(&other, 0.7), &[0.0; 3]),
        Err(AssemblyError::LayoutMismatch { .. })
    ));
    assert_eq!(asm.cones_used(), 0);

    asm.add_cone(&first, &[0.5, 0.0, -0.5]).unwrap();
    asm.add_cone(&second, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(asm.cones_used(), 2);
    assert!(matches!(
        asm.add_cone(&first, &[0.0; 3]),
        Err(AssemblyError::CapacityExceeded { what: "cone", .. })
    ));

    let p = asm.problem();
    let mut d = faer::Mat::<f64>::zeros(7, 8);
    d.as_mut().submatrix_mut(0, 0, 3, 8).copy_from(first.to_dense());
    d.as_mut().submatrix_mut(3, 0, 4, 8).copy_from(second.to_dense());
    assert_eq!(p.soc_matrix(), d.as_ref());
    assert_eq!(p.soc_offset(), &[0.5, 0.0, -0.5, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(p.soc_matrix()[(0, 4)], 0.7); // μ on f_z of contact 0 (columns 2..5).
    asm.finish().unwrap();

    asm.clear();
    assert_eq!(asm.cones_used(), 0);
    let p = asm.problem();
    assert_eq!(p.soc_matrix(), faer::Mat::<f64>::zeros(7, 8).as_ref());
    assert!(p.soc_offset().iter().all(|&v| v == 0.0));
    assert_eq!(p.soc_cones(), &[3, 4]);
    // Writing again after a clear starts at cone 0.
    asm.add_cone(&first, &[0.0; 3]).unwrap();
    assert_eq!(asm.problem().soc_matrix()[(0, 4)], 0.7);
}

#[test]
fn plain_problems_have_no_cone_rows() {
    let asm = QpAssembler::new(&point_mass_layout(), 1, 2);
    assert_eq!(asm.dims().n_soc, 0);
    assert!(!asm.problem().has_soc());
    assert!(asm.problem().soc_cones().is_empty());
    assert_eq!(Multipliers::new(asm.dims()).soc(), &[] as &[f64]);
    assert_eq!(QpDims::new(6, 1, 2).n_constraints(), 9);
    assert_eq!(QpDims::new(6, 1, 2).with_soc(3).n_constraints(), 12);
}
