//! The force-rate regularisation (`ControllerBuilder::force_rate_regularisation`) on the three-entity
//! system (JVRC-1 and the human holding a pole): left out of the first step, a grasp made at run time takes
//! its load within the time constant `τ = Δt w / w_f`, the equations of motion of the pole hold exactly at
//! every step, and an abrupt change of the human's momentum goes to its feet rather than through the pole
//! into the robot's hands.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::three::*;
use mrqp::{Controller, EntityInput, StepOutput};
use mrqp_dynamics::spatial::Vec3;

const DT: f64 = 0.005;
/// The force regularisation of `three_entity_builder` (1/N²).
const W_F: f64 = 1e-5;
const GRASPS: [&str; 4] = ["robot_hand_0", "robot_hand_1", "human_hand_0", "human_hand_1"];

fn controllers(s: &System, tau: f64) -> (Controller, Controller) {
    let plain = three_entity_builder(s, DT).build().unwrap();
    let rate = three_entity_builder(s, DT)
        .force_rate_regularisation("grasp_rate", &GRASPS, W_F * tau / DT)
        .build()
        .unwrap();
    (plain, rate)
}

/// One step at the system's (fixed) rest state.
fn step(c: &mut Controller, s: &System) -> StepOutput {
    let (vr, vh, vp) = (vec![0.0; s.robot.nv], vec![0.0; s.human.nv], vec![0.0; 6]);
    let inputs = [
        EntityInput::new(&s.q_robot, &vr),
        EntityInput::new(&s.q_human, &vh),
        EntityInput::new(&s.q_pole, &vp),
    ];
    let out = c.step(&inputs).unwrap().clone();
    assert!(!out.fallback, "{:?}", out.status);
    out
}

fn force(out: &StepOutput, c: &Controller, name: &str) -> Vec3 {
    out.contacts[c.contact_index(name).unwrap()].wrench_world.linear
}

/// Newton's equation of the pole at rest: `m a = Σ f + m g`, `f` the forces of the grasps on the pole.
fn pole_residual(out: &StepOutput) -> f64 {
    let a = &out.entities[2].acceleration;
    let f = out
        .contacts
        .iter()
        .filter(|c| GRASPS.contains(&c.name.as_str()))
        .fold(Vec3::ZERO, |f, c| f + c.reaction_world.linear);
    let r = Vec3::new(a[0], a[1], a[2]) * POLE_MASS - f - Vec3::new(0.0, 0.0, -9.81 * POLE_MASS);
    r.norm()
}

#[test]
fn a_grasp_made_at_run_time_takes_its_load_within_the_time_constant() {
    let s = system();
    let tau = 0.05;
    let (mut plain, mut rate) = controllers(&s, tau);
    // The first step has no previous forces: the term is left out, the same QP, the same solution.
    let (a, b) = (step(&mut plain, &s), step(&mut rate, &s));
    let diff =
        a.x.iter()
            .zip(&b.x)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    assert!(diff < 1e-12, "first step differs by {diff:e}");
    assert_eq!(
        b.task_costs
            .iter()
            .find(|t| t.name == "grasp_rate")
            .unwrap()
            .value,
        0.0
    );

    // The robot lets go with one hand and grasps again: its force starts from zero and relaxes to the
    // plain controller's by the factor ρ = w/(w + w_f) per tick (the part of the force the dynamics leave
    // free), while the pole's equation of motion holds at every step.
    let hand = "robot_hand_0";
    for c in [&mut plain, &mut rate] {
        let i = c.contact_index(hand).unwrap();
        c.set_contact_active(i, false).unwrap();
        step(c, &s);
        c.set_contact_active(i, true).unwrap();
    }
    // The gap decays at least as fast as ρ^k: exactly so for a load only the rate-regularised grasps can
    // carry, faster where the feet, which have no memory, share it.
    let w = W_F * tau / DT;
    let rho = w / (w + W_F);
    let mut gaps = Vec::new();
    for k in 0..60 {
        let (p, r) = (step(&mut plain, &s), step(&mut rate, &s));
        assert!(
            pole_residual(&r) < 1e-6,
            "tick {k}: pole residual {:e}",
            pole_residual(&r)
        );
        gaps.push((force(&r, &rate, hand) - force(&p, &plain, hand)).norm());
        if k == 0 {
            let target = force(&p, &plain, hand).norm();
            println!(
                "re-grasp: plain {target:.3} N, with the rate term {:.3} N",
                force(&r, &rate, hand).norm()
            );
            assert!(gaps[0] > 0.5 * target, "the re-made grasp took its load at once");
        }
    }
    println!(
        "gap (N) at ticks 0, 1, 5, 10, 30: {:?}",
        [0, 1, 5, 10, 30].map(|k| gaps[k])
    );
    for (k, g) in gaps.iter().enumerate() {
        assert!(
            *g <= 1.01 * gaps[0] * rho.powi(k as i32) + 1e-9,
            "tick {k}: {g} N"
        );
        if k > 0 {
            assert!(*g <= gaps[k - 1] + 1e-9, "tick {k}: the gap grew");
        }
    }
    assert!(gaps[1] > 0.5 * gaps[0], "the load arrived in one tick");
    assert!(
        gaps[59] < 0.01 * gaps[0],
        "no convergence: {} N of {} N left",
        gaps[59],
        gaps[0]
    );
}

#[test]
fn an_abrupt_change_of_the_human_s_momentum_goes_to_its_feet() {
    let s = system();
    let (mut plain, mut rate) = controllers(&s, 1.0);
    for _ in 0..3 {
        step(&mut plain, &s);
        step(&mut rate, &s);
    }
    // The human is asked to nod at once: its posture target jumps by 0.3 rad at the head joint (a motion
    // that needs neither the hands nor the feet to move, only their forces to change).
    let j = s.human.joint_id("jC1Head_roty").expect("head joint");
    let mut target = s.q_human.clone();
    target[s.human.idx_q[j]] += 0.3;
    let mut jump = [0.0; 2];
    for (i, c) in [&mut plain, &mut rate].into_iter().enumerate() {
        let before = step(c, &s);
        c.posture_task_mut("human_posture")
            .unwrap()
            .set_target(&s.human, &target)
            .unwrap();
        let after = step(c, &s);
        assert!(pole_residual(&after) < 1e-6);
        for h in ["robot_hand_0", "robot_hand_1"] {
            jump[i] = f64::max(jump[i], (force(&after, c, h) - force(&before, c, h)).norm());
        }
    }
    println!(
        "robot hand force jump: plain {:.3} N, with the rate term {:.3} N",
        jump[0], jump[1]
    );
    assert!(
        jump[0] > 1.0,
        "the disturbance does not reach the hands: {} N",
        jump[0]
    );
    assert!(jump[1] < 0.2 * jump[0], "{} N vs {} N", jump[1], jump[0]);
}
