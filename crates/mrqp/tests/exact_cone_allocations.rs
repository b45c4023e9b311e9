//! `Controller::step` allocates nothing with exact friction cones on the active-set backend (cut rows
//! refined in the step, ADR 0022), in closed loop with the kinematic integrator, on a push that saturates
//! the cones so that the refinement rounds, the slot replacements and the kept answer of a round all run
//! while counting (counting global allocator; a single test in this binary).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::*;
use mrqp::{ContactKind, EntityInput, EntitySpec, Gains, TaskSpec};
use mrqp_sim::Simulator;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

#[test]
fn a_step_with_exact_cones_allocates_nothing() {
    let dt = 1e-3;
    let model = jvrc1();
    let q0 = standing(&model);
    let mut target = com_target(&model, &q0);
    target.x += 0.05;
    target.y += 0.05;
    let kind = ContactKind::unilateral_soc(MU).unwrap();
    let mut st = standing_builder_with_feet(EntitySpec::robot(ROBOT, model.clone()), &q0, target, dt, kind);
    st.builder.add_task(TaskSpec::com(
        "push",
        st.robot,
        target,
        Gains::critically_damped(400.0).unwrap(),
        1e4,
    ));
    let mut c = st.builder.build().unwrap();
    let mut sim = at_rest(&[(ROBOT, &model, &q0)]);
    // The first solve on a thread lets faer's matrix-product kernel allocate its thread-local buffer once
    // (see allocations.rs); counting starts after it.
    {
        let st = &sim.states()[0];
        let out = c.step(&[EntityInput::new(&st.q, &st.v)]).unwrap();
        let acc = out.entities[0].acceleration.clone();
        sim.step(&[&acc], dt).unwrap();
    }
    let (mut ok, mut steps, mut rounds, mut worst) = (true, 0, 0, 0.0f64);
    let mut failed = None;
    mrqp_test_support::alloc::start();
    for _ in 0..30 {
        let st = &sim.states()[0];
        let Ok(out) = c.step(&[EntityInput::new(&st.q, &st.v)]) else {
            ok = false;
            break;
        };
        if out.fallback && failed.is_none() {
            failed = Some((steps, out.status));
        }
        ok &= !out.fallback;
        steps += 1;
        rounds += out.cone_rounds;
        worst = worst.max(out.cone_residual);
        let acc: &[f64] = &out.entities[0].acceleration;
        ok &= sim.step(&[acc], dt).is_ok();
    }
    let allocations = mrqp_test_support::alloc::stop();
    assert!(
        ok,
        "a step failed after {steps} steps (first fallback: {failed:?})"
    );
    println!("{steps} steps: {rounds} refinement rounds, worst cone residual {worst:e} N");
    assert!(rounds > 0, "the refinement did not run");
    assert_eq!(allocations, 0, "allocations in {steps} steps");
}
