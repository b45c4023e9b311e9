//! The active-set backend on a QP whose working set cycles: an exact-cone round of the controller's
//! closed-loop push (crates/mrqp/tests/friction_cones.rs, tick 31), whose refinement cuts at one contact point
//! are about 1e-3 rad apart and nearly dependent three by three (module docs, *Cycling*). Recorded with the
//! project's QP dump (`tests/data/exact-cone-cycle.dump`, one record: 74 variables, 6 equalities, 120
//! inequality rows).

// Test helpers outside `#[test]` functions read a committed file.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::Path;

use mrqp_qp::*;

fn recorded() -> QpProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/exact-cone-cycle.dump");
    let file = std::fs::File::open(&path).expect("the committed dump");
    let mut reader = QpDumpReader::new(&path, std::io::BufReader::new(file)).expect("a dump");
    reader
        .next_record()
        .expect("one record")
        .expect("a record")
        .problem
}

fn solve(settings: ActiveSetSettings, p: &QpProblem) -> SolveReport {
    let mut b = ActiveSetBackend::new(settings).expect("valid settings");
    b.setup(p.dims()).expect("setup");
    let mut x = vec![0.0; p.dims().n];
    b.solve(p, &mut x)
}

#[test]
fn a_cycling_working_set_stops_early_as_a_numerical_error() {
    let p = recorded();
    assert_eq!((p.dims().n, p.dims().n_eq, p.dims().n_in), (74, 6, 120));
    // Clarabel solves it: the problem is well posed, only the working set is degenerate.
    let mut c = ClarabelBackend::new(ClarabelSettings::tight()).expect("valid settings");
    c.setup(p.dims()).expect("setup");
    let mut x = vec![0.0; p.dims().n];
    assert!(c.solve(&p, &mut x).status.is_solved());
    // Without the stop it ran to its 10 000 changes (and to 100 000 when allowed). Negative control: with
    // CYCLE_REVERSALS at u32::MAX this returns MaxIterations after 10 000 iterations.
    let r = solve(ActiveSetSettings::default(), &p);
    assert_eq!(r.status, SolveStatus::NumericalError, "{r:?}");
    assert!(r.iterations < 200, "stopped after {} iterations", r.iterations);
}
