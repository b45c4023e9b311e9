//! The frame orientation and momentum tasks through the builder on JVRC-1 standing, each in a closed loop
//! (the relative pose task, between the robot and the pole, is in mrqp-scenario's three-entity tests).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::dynamics::{Data, ccrba, forward_kinematics, frame_placement, update_frame_placements};
use mrqp::spatial::log3;
use mrqp::{EntityInput, Gains, Mat3, Model, Se3, Task, TaskSpec};
use mrqp_sim::Simulator;

const DT: f64 = 0.005;

/// World placement of `frame` at `q`.
fn placement(model: &Model, q: &[f64], frame: &str) -> Se3 {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    update_frame_placements(model, &mut data);
    frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap()
}

/// Runs `c` from `entities` at rest for `seconds`, returning the final states' q and v.
fn closed_loop(
    c: &mut mrqp::Controller,
    sim: &mut mrqp_sim::KinematicIntegrator,
    seconds: f64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let n = sim.states().len();
    let mut acc: Vec<Vec<f64>> = sim.states().iter().map(|s| vec![0.0; s.v.len()]).collect();
    for _ in 0..(seconds / DT).round() as usize {
        let st = sim.states();
        let inputs: Vec<EntityInput> = st.iter().map(|s| EntityInput::new(&s.q, &s.v)).collect();
        let out = c.step(&inputs).unwrap();
        assert!(out.status.is_solved(), "{:?}", out.status);
        for (a, e) in acc.iter_mut().zip(&out.entities) {
            a.copy_from_slice(&e.acceleration);
        }
        let refs: Vec<&[f64]> = acc.iter().take(n).map(|a| a.as_slice()).collect();
        sim.step(&refs, DT).unwrap();
    }
    sim.states().iter().map(|s| (s.q.clone(), s.v.clone())).collect()
}

#[test]
fn the_orientation_task_turns_the_wrist() {
    let model = jvrc1();
    let q0 = standing(&model);
    let x0 = placement(&model, &q0, "r_wrist");
    let target = x0.rotation * Mat3::rot_z(0.3);
    let mut st = standing_builder(&model, &q0, com_target(&model, &q0), DT);
    let wrist = st.builder.add_task(TaskSpec::frame_orientation(
        "wrist_yaw",
        st.robot,
        "r_wrist",
        target,
        Gains::critically_damped(50.0).unwrap(),
        100.0,
    ));
    let mut c = st.builder.build().unwrap();
    let mut sim = at_rest(&[(ROBOT, &model, &q0)]);
    let end = closed_loop(&mut c, &mut sim, 2.0);
    let x = placement(&model, &end[0].0, "r_wrist");
    let err = log3(&(x.rotation * target.transpose())).norm();
    println!("orientation error {err:.2e} rad (from 0.3)");
    assert!(err < 3e-3, "orientation error {err}");
    assert_eq!(c.task_mut(wrist).unwrap().rows().nrows(), 3);
}

#[test]
fn the_momentum_task_damps_the_centroidal_momentum() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    // Arms swinging: every actuated joint starts at ±0.3 rad/s.
    let mut v0 = vec![0.0; model.nv];
    for (k, v) in v0.iter_mut().enumerate().skip(6) {
        *v = if k % 2 == 0 { 0.3 } else { -0.3 };
    }
    let momentum_after = |with: bool| {
        let mut st = standing_builder(&model, &q0, target, DT);
        if with {
            st.builder
                .add_task(TaskSpec::momentum("momentum", st.robot, 20.0, 100.0));
        }
        let mut c = st.builder.build().unwrap();
        let state = mrqp_sim::EntityState {
            q: q0.clone(),
            v: v0.clone(),
        };
        let mut sim =
            mrqp_sim::KinematicIntegrator::new(vec![(ROBOT.to_string(), model.clone(), state)]).unwrap();
        let end = closed_loop(&mut c, &mut sim, 0.2);
        let mut data = Data::new(&model);
        ccrba(&model, &mut data, &end[0].0, &end[0].1).unwrap();
        data.centroidal_momentum.angular.norm()
    };
    let (without, with) = (momentum_after(false), momentum_after(true));
    println!("angular momentum after 0.2 s: without task {without:.4}, with {with:.4} kg m^2/s");
    assert!(with < 0.5 * without, "{with} vs {without}");
}
