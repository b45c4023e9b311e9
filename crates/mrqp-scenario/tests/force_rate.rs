//! The force-rate regularisation (`TaskSpec::force_rate`) on the scenarios' three-entity system (JVRC-1
//! and the human holding a pole; `tests/common`): left out of the first step, a grasp made at run time takes
//! its load within the time constant `τ = Δt w / w_f`, the equations of motion of the pole hold exactly at
//! every step, and an abrupt change of the human's momentum goes to its feet rather than through the pole
//! into the robot's hands.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::{ContactId, Controller, EntityInput, ForceRegularisationTask, StepOutput, TaskId, TaskSpec, Vec3};
use mrqp_scenario::run::POLE_MASS;

const DT: f64 = 0.005;
/// The force regularisation of `three_entity_builder` (1/N²).
const W_F: f64 = FORCE_REGULARISATION;

/// A controller of the three-entity system and the handles of its builder.
struct Setup {
    c: Controller,
    t: Three,
}

/// The plain controller, the one with the force-rate term on the four grasps (time constant `tau`), and
/// that term's handle (of the second's builder).
fn controllers(s: &System, tau: f64) -> (Setup, Setup, TaskId<ForceRegularisationTask>) {
    let t = three_entity_builder(s, DT);
    let plain = Setup {
        c: t.builder.build().unwrap(),
        t,
    };
    let mut t = three_entity_builder(s, DT);
    let grasps = t.grasps();
    let term = t
        .builder
        .add_task(TaskSpec::force_rate("grasp_rate", &grasps, W_F * tau / DT));
    let rate = Setup {
        c: t.builder.build().unwrap(),
        t,
    };
    (plain, rate, term)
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

/// The force of `contact` (a handle of the builder of the controller that gave `out`) on its side A.
fn force(out: &StepOutput, contact: ContactId) -> Vec3 {
    out.contacts[contact.index()].wrench_world.linear
}

/// Newton's equation of the pole at rest: `m a = Σ f + m g`, `f` the forces of the grasps on the pole.
fn pole_residual(out: &StepOutput, t: &Three) -> f64 {
    let a = &out.entities[t.pole.index()].acceleration;
    let f = t
        .grasps()
        .iter()
        .map(|g| &out.contacts[g.index()])
        .fold(Vec3::ZERO, |f, c| f + c.reaction_world.linear);
    let r = Vec3::new(a[0], a[1], a[2]) * POLE_MASS - f - Vec3::new(0.0, 0.0, -9.81 * POLE_MASS);
    r.norm()
}

#[test]
fn a_grasp_made_at_run_time_takes_its_load_within_the_time_constant() {
    let s = system();
    let tau = 0.05;
    let (mut plain, mut rate, term) = controllers(&s, tau);
    // The first step has no previous forces: the term is left out, the same QP, the same solution.
    let (a, b) = (step(&mut plain.c, &s), step(&mut rate.c, &s));
    let diff =
        a.x.iter()
            .zip(&b.x)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    assert!(diff < 1e-12, "first step differs by {diff:e}");
    let cost = &b.task_costs[term.index()];
    assert_eq!(cost.name, "grasp_rate");
    assert_eq!(cost.value, 0.0);

    // The robot lets go with one hand and grasps again: its force starts from zero and relaxes to the
    // plain controller's by the factor ρ = w/(w + w_f) per tick (the part of the force the dynamics leave
    // free), while the pole's equation of motion holds at every step.
    for setup in [&mut plain, &mut rate] {
        let hand = setup.t.robot_hands[0];
        setup.c.set_contact_active(hand, false).unwrap();
        step(&mut setup.c, &s);
        setup.c.set_contact_active(hand, true).unwrap();
    }
    let (plain_hand, rate_hand) = (plain.t.robot_hands[0], rate.t.robot_hands[0]);
    // The gap decays at least as fast as ρ^k: exactly so for a load only the rate-regularised grasps can
    // carry, faster where the feet, which have no memory, share it.
    let w = W_F * tau / DT;
    let rho = w / (w + W_F);
    let mut gaps = Vec::new();
    for k in 0..60 {
        let (p, r) = (step(&mut plain.c, &s), step(&mut rate.c, &s));
        assert!(
            pole_residual(&r, &rate.t) < 1e-6,
            "tick {k}: pole residual {:e}",
            pole_residual(&r, &rate.t)
        );
        gaps.push((force(&r, rate_hand) - force(&p, plain_hand)).norm());
        if k == 0 {
            let target = force(&p, plain_hand).norm();
            println!(
                "re-grasp: plain {target:.3} N, with the rate term {:.3} N",
                force(&r, rate_hand).norm()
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
    let (mut plain, mut rate, _) = controllers(&s, 1.0);
    for _ in 0..3 {
        step(&mut plain.c, &s);
        step(&mut rate.c, &s);
    }
    // The human is asked to nod at once: its posture target jumps by 0.3 rad at the head joint (a motion
    // that needs neither the hands nor the feet to move, only their forces to change).
    let j = s.human.joint_id("jC1Head_roty").expect("head joint");
    let mut target = s.q_human.clone();
    target[s.human.idx_q[j]] += 0.3;
    let mut jump = [0.0; 2];
    for (i, setup) in [&mut plain, &mut rate].into_iter().enumerate() {
        let before = step(&mut setup.c, &s);
        setup
            .c
            .task_mut(setup.t.human.posture)
            .unwrap()
            .set_target(&s.human, &target)
            .unwrap();
        let after = step(&mut setup.c, &s);
        assert!(pole_residual(&after, &setup.t) < 1e-6);
        for h in setup.t.robot_hands {
            jump[i] = f64::max(jump[i], (force(&after, h) - force(&before, h)).norm());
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
