//! The frame orientation, relative pose and momentum tasks through the builder, each in a closed loop.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::three::*;
use common::*;
use mrqp::dynamics::{Data, ccrba};
use mrqp::spatial::log3;
use mrqp::{
    ControllerBuilder, ControllerError, EntityInput, EntitySpec, Gains, Mat3, Se3, Task, TaskSpec, Vec3,
};
use mrqp_sim::Simulator;

const DT: f64 = 0.005;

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
fn the_relative_pose_task_brings_the_free_pole_to_the_held_hand() {
    let s = system();
    // The pole's frame 20 cm below the right wrist, axes aligned with it.
    let b_from_a = Se3::from_translation(Vec3::new(0.0, 0.0, -0.2));
    let mut b = ControllerBuilder::new(DT);
    b.kinematic_only();
    let robot = b.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    let pole = b.add_entity(EntitySpec::object(POLE, s.pole.clone()));
    b.add_task(TaskSpec::posture(
        "posture",
        robot,
        s.q_robot.clone(),
        false,
        Gains::critically_damped(10.0).unwrap(),
        1.0,
    ));
    let in_hand = b.add_task(TaskSpec::relative_pose(
        "pole_in_hand",
        (pole, POLE),
        (robot, "r_wrist"),
        b_from_a,
        Gains::critically_damped(50.0).unwrap(),
        100.0,
    ));
    let mut c = b.build().unwrap();
    let error = |qr: &[f64], qp: &[f64]| {
        let want = placement(&s.robot, qr, "r_wrist") * b_from_a;
        let have = placement(&s.pole, qp, POLE);
        (have.translation - want.translation).norm()
            + log3(&(have.rotation * want.rotation.transpose())).norm()
    };
    let e0 = error(&s.q_robot, &s.q_pole);
    let mut sim = at_rest(&[(ROBOT, &s.robot, &s.q_robot), (POLE, &s.pole, &s.q_pole)]);
    let end = closed_loop(&mut c, &mut sim, 2.0);
    let e1 = error(&end[0].0, &end[1].0);
    let hand_moved = (placement(&s.robot, &end[0].0, "r_wrist").translation
        - placement(&s.robot, &s.q_robot, "r_wrist").translation)
        .norm();
    let pole_moved = (Vec3::new(end[1].0[0], end[1].0[1], end[1].0[2])
        - Vec3::new(s.q_pole[0], s.q_pole[1], s.q_pole[2]))
    .norm();
    println!("relative pose error {e0:.3} -> {e1:.2e}; hand moved {hand_moved:.3} m, pole {pole_moved:.3} m");
    assert!(e1 < 1e-3 * e0, "relative pose error {e0} -> {e1}");
    // The rows span both blocks; the free pole (no other task) takes the whole correction and the robot,
    // held by its posture task, keeps its hand.
    assert!(
        pole_moved > 0.05 && hand_moved < 1e-3,
        "pole {pole_moved}, hand {hand_moved}"
    );
    assert_eq!(c.task_mut(in_hand).unwrap().rows().nrows(), 6);

    let mut b = ControllerBuilder::new(DT);
    let robot = b.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    b.add_task(TaskSpec::relative_pose(
        "bad",
        (robot, "r_wrist"),
        (robot, "no_frame"),
        b_from_a,
        Gains::critically_damped(1.0).unwrap(),
        1.0,
    ));
    let e = b.build().err().unwrap();
    assert!(matches!(e, ControllerError::UnknownFrame { .. }), "{e}");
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
