//! Filling the cone rows of a `QpAssembler` allocates nothing per tick (counting global allocator; a single
//! test in this binary). Clarabel's solve allocates and is not counted.

use mrqp_qp::QpAssembler;
use mrqp_tasks::{BlockRows, ConstraintRows, TaskRows, VariableBlock, VariableLayout};

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

#[test]
fn a_tick_with_cone_rows_allocates_nothing() {
    use VariableBlock::*;
    let l = VariableLayout::builder()
        .entity("robot", &[[false; 6].as_slice(), &[true; 10]].concat())
        .contact("left", 3)
        .contact("right", 3)
        .build()
        .unwrap();
    let mut task = TaskRows::new(&l, 6, &[Acceleration(0)]).unwrap();
    task.jacobian.piece_mut(0).fill(0.5);
    task.rhs.fill(1.0);
    let mut eq = ConstraintRows::new(&l, 6, &[Acceleration(0), Force(0), Force(1)]).unwrap();
    eq.jacobian.piece_mut(0).fill(1.0);
    eq.jacobian.piece_mut(1).fill(-1.0);
    eq.lower.fill(2.0);
    eq.upper.fill(2.0);
    let mut cones = Vec::new();
    for c in 0..2 {
        let mut j = BlockRows::new(&l, 3, &[Force(c)]).unwrap();
        let mut p = j.piece_mut(0);
        p[(0, 2)] = 0.6;
        p[(1, 0)] = 1.0;
        p[(2, 1)] = 1.0;
        cones.push(j);
    }
    let offset = [0.0; 3];
    let mut asm = QpAssembler::with_cones(&l, 6, 0, &[3, 3]);

    mrqp_test_support::alloc::start();
    let mut ok = true;
    for _ in 0..3 {
        asm.clear();
        ok &= asm.add_task(&task).is_ok();
        ok &= asm.add_equality(&eq).is_ok();
        for j in &cones {
            ok &= asm.add_cone(j, &offset).is_ok();
        }
        ok &= asm.add_force_regularisation(1e-5).is_ok();
        ok &= asm
            .finish()
            .is_ok_and(|p| p.validate().is_ok() && p.soc_violation(&[0.0; 22]) == 0.0);
        // Error paths allocate nothing either: all cones are written.
        ok &= asm.add_cone(&cones[0], &offset).is_err();
        ok &= asm.add_cone(&cones[0], &offset[..2]).is_err();
    }
    let allocations = mrqp_test_support::alloc::stop();
    assert!(ok);
    assert_eq!(allocations, 0);
}
