//! The multi-robot QP with entity-entity contacts on the scenarios' three-entity system (JVRC-1, the
//! generated human and the 5 kg pole; `tests/common`). Physics is checked independently of the solver
//! (RNEA with the reported wrenches, both sides of every shared contact), then closed loops (the robot
//! carries the pole; the three entities balance; a relative pose task brings the free pole to the robot's
//! palm), run-time contact changes, the cascaded reconstruction and its failure status, and build-time
//! errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::dynamics::{Data, forward_kinematics, rnea_with_external_forces};
use mrqp::spatial::{Force, log3};
use mrqp::{
    ContactId, ContactKind, ContactSpec, Controller, ControllerBuilder, ControllerError, EntityId,
    EntityInput, EntitySpec, Gains, Model, Se3, StepOutput, Task, TaskSpec, Vec3,
};
use mrqp_scenario::run::POLE_MASS;
use mrqp_sim::{EntityState, KinematicIntegrator, Simulator};

/// A contact's sides: (contact, entity A, frame A, optional (entity B, frame B)).
type Sides = (
    ContactId,
    EntityId,
    &'static str,
    Option<(EntityId, &'static str)>,
);

/// For every entity (`models` and `states` in builder order), `|RNEA(q, v, q̈, f_ext) − Sᵀτ|` (max over
/// coordinates), with the wrenches of the output applied to each side's frame: side A receives
/// `wrench_world`, side B `reaction_world`.
fn physics_residual(
    c: &Controller,
    out: &StepOutput,
    models: &[&Model],
    states: &[(Vec<f64>, Vec<f64>)],
    sides: &[Sides],
) -> f64 {
    let mut worst: f64 = 0.0;
    for (e, model) in models.iter().enumerate() {
        let (q, v) = &states[e];
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, q).unwrap();
        let mut fext = vec![Force::ZERO; model.njoints];
        for (contact, ea, fa, b) in sides {
            let co = &out.contacts[contact.index()];
            if ea.index() == e {
                let j = model.frames[model.frame_id(fa).unwrap()].parent_joint;
                fext[j] += data.world_from_joint[j].act_inv_force(&co.wrench_world);
            }
            if let Some((eb, fb)) = b
                && eb.index() == e
            {
                let j = model.frames[model.frame_id(fb).unwrap()].parent_joint;
                fext[j] += data.world_from_joint[j].act_inv_force(&co.reaction_world);
            }
        }
        let o = &out.entities[e];
        rnea_with_external_forces(model, &mut data, q, v, &o.acceleration, &fext).unwrap();
        let layout = &c.layout().entities()[e];
        for k in 0..model.nv {
            let s_tau = if layout.actuated_indices.contains(&k) {
                o.torques[k]
            } else {
                0.0
            };
            worst = worst.max((data.tau[k] - s_tau).abs());
        }
    }
    worst
}

fn sides_three(t: &Three) -> Vec<Sides> {
    let (robot, human, pole) = (t.robot.robot, t.human.human, t.pole);
    vec![
        (t.robot.feet[0], robot, ROBOT_FEET[0], None),
        (t.robot.feet[1], robot, ROBOT_FEET[1], None),
        (t.human.feet[0], human, HUMAN_SOLES[0], None),
        (t.human.feet[1], human, HUMAN_SOLES[1], None),
        (t.robot_hands[0], robot, ROBOT_PALMS[0], Some((pole, POLE))),
        (t.robot_hands[1], robot, ROBOT_PALMS[1], Some((pole, POLE))),
        (t.human_hands[0], human, HUMAN_PALMS[0], Some((pole, POLE))),
        (t.human_hands[1], human, HUMAN_PALMS[1], Some((pole, POLE))),
    ]
}

fn wavy(n: usize, scale: f64, phase: f64) -> Vec<f64> {
    (0..n).map(|k| scale * ((k as f64) * 0.7 + phase).sin()).collect()
}

#[test]
fn shared_contacts_obey_newtons_third_law_and_every_entity_its_equation_of_motion() {
    let s = system();
    let t = three_entity_builder(&s, 0.005);
    let mut c = t.builder.build().unwrap();
    assert_eq!(c.layout().entities().len(), 3);
    // The robot moves; the human and the pole are at rest. (Random velocities on the human or the pole break
    // the closure of the loops through the pole in a direction the T-posed human's straight arms cannot
    // correct: that problem is infeasible, which Clarabel confirms.)
    let states = [
        (s.q_robot.clone(), wavy(s.robot.nv, 0.02, 0.0)),
        (s.q_human.clone(), vec![0.0; s.human.nv]),
        (s.q_pole.clone(), vec![0.0; 6]),
    ];
    let inputs: Vec<EntityInput> = states.iter().map(|(q, v)| EntityInput::new(q, v)).collect();
    let out = c.step(&inputs).unwrap().clone();
    assert!(out.status.is_solved(), "{:?}", out.status);
    assert!(!out.fallback);
    let residual = physics_residual(
        &c,
        &out,
        &[&s.robot, &s.human, &s.pole],
        &states,
        &sides_three(&t),
    );
    println!("three entities: |RNEA - S^T tau| = {residual:e}");
    assert!(residual < 1e-8, "equation of motion residual {residual:e}");
    // Newton's third law on every contact, and the force bounds.
    assert_eq!(out.contacts.len(), t.contacts().len());
    for id in t.contacts() {
        let (k, co) = (id.index(), &out.contacts[id.index()]);
        let sum = co.wrench_world + co.reaction_world;
        let worst = sum.linear.norm().max(sum.angular.norm());
        assert!(worst <= 1e-10, "contact {k}: action + reaction = {worst:e}");
        let contact = c.contact(id).unwrap();
        let on_b = contact
            .wrench_on_b(&co.coefficients, &co.frame_placement, Vec3::ZERO)
            .unwrap();
        assert_eq!(on_b, co.reaction_world);
        if contact.kind().is_unilateral() {
            assert!(
                co.coefficients.iter().all(|&l| l >= -1e-9),
                "{:?}",
                co.coefficients
            );
        } else {
            assert!(co.coefficients.iter().all(|&l| l.abs() <= 1000.0 + 1e-9));
        }
    }
    for (e, m) in [
        (t.robot.robot.index(), &s.robot),
        (t.human.human.index(), &s.human),
    ] {
        for k in 6..m.nv {
            let t = out.entities[e].torques[k];
            assert!(t.abs() <= m.effort_limit[k] + 1e-9, "entity {e} joint {k}: {t}");
        }
    }
    // The pole: the hands' forces on it minus its weight is its momentum rate m a_com.
    let pole_force = t.grasps().iter().fold(Vec3::ZERO, |f, k| {
        f + out.contacts[k.index()].reaction_world.linear
    });
    let a = &out.entities[t.pole.index()].acceleration;
    let mut data = Data::new(&s.pole);
    mrqp::dynamics::center_of_mass(&s.pole, &mut data, &states[2].0, Some(&states[2].1), Some(a)).unwrap();
    let expected = data.com_acceleration * POLE_MASS - Vec3::new(0.0, 0.0, -9.81) * POLE_MASS;
    assert!(
        (pole_force - expected).norm() < 1e-8,
        "{pole_force:?} vs {expected:?}"
    );
    // Every task has its term of the objective.
    assert_eq!(out.task_costs.len(), 4);
    let total: f64 = out.task_costs.iter().map(|t| t.value).sum();
    assert!(total.is_finite() && total >= 0.0);
}

fn closed_loop(
    c: &mut Controller,
    models: Vec<(String, std::sync::Arc<Model>, Vec<f64>)>,
    dt: f64,
    steps: usize,
    mut each: impl FnMut(usize, &mut Controller, &StepOutput, &[EntityState]),
) {
    let mut sim = KinematicIntegrator::new(
        models
            .into_iter()
            .map(|(n, m, q)| {
                let nv = m.nv;
                (n, m, EntityState { q, v: vec![0.0; nv] })
            })
            .collect(),
    )
    .unwrap();
    for k in 0..steps {
        let inputs: Vec<EntityInput> = sim
            .states()
            .iter()
            .map(|s| EntityInput::new(&s.q, &s.v))
            .collect();
        let out = c.step(&inputs).unwrap().clone();
        assert!(
            out.status.is_solved() && !out.fallback,
            "step {k}: {:?}",
            out.status
        );
        let acc: Vec<&[f64]> = out.entities.iter().map(|e| e.acceleration.as_slice()).collect();
        sim.step(&acc, dt).unwrap();
        each(k, c, &out, sim.states());
    }
}

fn com(model: &Model, q: &[f64]) -> Vec3 {
    mrqp::dynamics::center_of_mass(model, &mut Data::new(model), q, None, None).unwrap()
}

#[test]
fn the_robot_carries_a_5_kg_pole_with_both_hands() {
    let s = system();
    let dt = 0.005;
    let rp = robot_pole_builder(&s, dt);
    let mut c = rp.builder.build().unwrap();
    let (hands, feet) = (rp.hands.map(|h| h.index()), rp.robot.feet.map(|f| f.index()));
    let c0 = com(&s.robot, &s.q_robot);
    let weight = POLE_MASS * 9.81;
    let (mut worst_carry, mut worst_pole, mut worst_com): (f64, f64, f64) = (0.0, 0.0, 0.0);
    closed_loop(
        &mut c,
        vec![
            (ROBOT.into(), s.robot.clone(), s.q_robot.clone()),
            (POLE.into(), s.pole.clone(), s.q_pole.clone()),
        ],
        dt,
        400,
        |_, _, out, st| {
            let up = out.contacts[hands[0]].reaction_world.linear.z
                + out.contacts[hands[1]].reaction_world.linear.z;
            worst_carry = worst_carry.max((up - weight).abs());
            let drift = Vec3::new(
                st[1].q[0] - s.q_pole[0],
                st[1].q[1] - s.q_pole[1],
                st[1].q[2] - s.q_pole[2],
            );
            worst_pole = worst_pole.max(drift.norm());
            worst_com = worst_com.max((com(&s.robot, &st[0].q) - c0).norm());
            // The feet carry the robot and the pole.
            let feet =
                out.contacts[feet[0]].wrench_world.linear.z + out.contacts[feet[1]].wrench_world.linear.z;
            let total = (s.robot.total_mass() + POLE_MASS) * 9.81;
            assert!((feet - total).abs() < 0.05 * total, "feet {feet} N vs {total} N");
        },
    );
    println!("pole: |hands - weight| {worst_carry:e} N, drift {worst_pole:e} m, robot CoM {worst_com:e} m");
    assert!(
        worst_carry < 0.5,
        "the hands do not carry the pole: {worst_carry} N off"
    );
    assert!(worst_pole < 1e-3, "pole drift {worst_pole}");
    assert!(worst_com < 0.01, "robot CoM moved {worst_com}");
}

#[test]
fn robot_human_and_pole_balance_together() {
    let s = system();
    let dt = 0.005;
    let mut c = three_entity_builder(&s, dt).builder.build().unwrap();
    let c0 = com(&s.robot, &s.q_robot);
    let h0 = com(&s.human, &s.q_human);
    let (mut worst_robot, mut worst_human, mut worst_pole): (f64, f64, f64) = (0.0, 0.0, 0.0);
    closed_loop(
        &mut c,
        vec![
            (ROBOT.into(), s.robot.clone(), s.q_robot.clone()),
            (HUMAN.into(), s.human.clone(), s.q_human.clone()),
            (POLE.into(), s.pole.clone(), s.q_pole.clone()),
        ],
        dt,
        400,
        |_, _, out, st| {
            worst_robot = worst_robot.max((com(&s.robot, &st[0].q) - c0).norm());
            worst_human = worst_human.max((com(&s.human, &st[1].q) - h0).norm());
            let p = Vec3::new(
                st[2].q[0] - s.q_pole[0],
                st[2].q[1] - s.q_pole[1],
                st[2].q[2] - s.q_pole[2],
            );
            worst_pole = worst_pole.max(p.norm());
            // Both sides of every hand contact agree, at every step.
            for co in &out.contacts {
                let sum = co.wrench_world + co.reaction_world;
                assert!(sum.linear.norm() <= 1e-10 && sum.angular.norm() <= 1e-10);
            }
        },
    );
    println!("2 s: robot CoM {worst_robot:e} m, human CoM {worst_human:e} m, pole {worst_pole:e} m");
    assert!(worst_robot < 0.01 && worst_human < 0.01 && worst_pole < 0.01);
}

#[test]
fn the_relative_pose_task_brings_the_free_pole_to_the_held_hand() {
    let s = system();
    let dt = 0.005;
    let palm = ROBOT_PALMS[0];
    // The pole's frame 20 cm below the right palm, axes aligned with it.
    let b_from_a = Se3::from_translation(Vec3::new(0.0, 0.0, -0.2));
    let mut b = ControllerBuilder::new(dt);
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
        (robot, palm),
        b_from_a,
        Gains::critically_damped(50.0).unwrap(),
        100.0,
    ));
    let mut c = b.build().unwrap();
    let error = |qr: &[f64], qp: &[f64]| {
        let want = placement(&s.robot, qr, palm) * b_from_a;
        let have = placement(&s.pole, qp, POLE);
        (have.translation - want.translation).norm()
            + log3(&(have.rotation * want.rotation.transpose())).norm()
    };
    let e0 = error(&s.q_robot, &s.q_pole);
    // 2 s from rest.
    let mut end = Vec::new();
    closed_loop(
        &mut c,
        vec![
            (ROBOT.into(), s.robot.clone(), s.q_robot.clone()),
            (POLE.into(), s.pole.clone(), s.q_pole.clone()),
        ],
        dt,
        400,
        |_, _, _, st| end = st.iter().map(|e| e.q.clone()).collect(),
    );
    let e1 = error(&end[0], &end[1]);
    let hand_moved = (placement(&s.robot, &end[0], palm).translation
        - placement(&s.robot, &s.q_robot, palm).translation)
        .norm();
    let pole_moved = (Vec3::new(end[1][0], end[1][1], end[1][2])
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

    let mut b = ControllerBuilder::new(dt);
    let robot = b.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    b.add_task(TaskSpec::relative_pose(
        "bad",
        (robot, palm),
        (robot, "no_frame"),
        b_from_a,
        Gains::critically_damped(1.0).unwrap(),
        1.0,
    ));
    let e = b.build().err().unwrap();
    assert!(matches!(e, ControllerError::UnknownFrame { .. }), "{e}");
}

#[test]
fn a_grasp_is_made_and_a_support_broken_at_run_time_without_rebuilding() {
    let s = system();
    let dt = 0.005;
    // The pole starts on a stand (a bilateral contact with the environment); the hands are inactive.
    let mut rp = robot_pole_builder(&s, dt);
    let stand = rp.builder.add_contact(ContactSpec::with_environment(
        "stand",
        rp.pole,
        POLE,
        grip_surface(&s),
        ContactKind::bilateral(1000.0).unwrap(),
    ));
    let mut c = rp.builder.build().unwrap();
    for h in rp.hands {
        c.set_contact_active(h, false).unwrap();
    }
    let hands = rp.hands;
    let [h0, h1] = hands.map(|h| h.index());
    let weight = POLE_MASS * 9.81;
    closed_loop(
        &mut c,
        vec![
            (ROBOT.into(), s.robot.clone(), s.q_robot.clone()),
            (POLE.into(), s.pole.clone(), s.q_pole.clone()),
        ],
        dt,
        200,
        |k, c, out, _| {
            if k < 100 {
                // Inactive grasps carry exactly nothing; the stand carries the pole.
                for h in [h0, h1] {
                    assert!(!out.contacts[h].active);
                    let worst = out.contacts[h]
                        .coefficients
                        .iter()
                        .fold(0.0f64, |m, l| m.max(l.abs()));
                    assert!(worst <= 1e-9, "inactive grasp carries {worst:e}"); // the backend's primal tolerance
                }
                assert!((out.contacts[stand.index()].reaction_world.linear.z + weight).abs() < 1e-6);
            } else {
                assert!(out.contacts[h0].active && !out.contacts[stand.index()].active);
                let worst = out.contacts[stand.index()]
                    .coefficients
                    .iter()
                    .fold(0.0f64, |m, l| m.max(l.abs()));
                assert!(worst <= 1e-9, "broken stand carries {worst:e}");
                let up = out.contacts[h0].reaction_world.linear.z + out.contacts[h1].reaction_world.linear.z;
                assert!((up - weight).abs() < 1.0, "step {k}: hands carry {up} N");
            }
            if k == 99 {
                c.set_contact_active(hands[0], true).unwrap();
                c.set_contact_active(hands[1], true).unwrap();
                c.set_contact_active(stand, false).unwrap();
            }
        },
    );
}

#[test]
fn the_cascade_imposes_the_first_stage_accelerations_and_reports_infeasible_references() {
    let s = system();
    let dt = 0.005;
    // The first stage, on the human alone, and its human's handle.
    let stage = |target: &[f64], stiffness: f64| {
        let mut b = ControllerBuilder::new(dt);
        b.kinematic_only();
        let human = human_part(&mut b, &s, target, 1.0).human;
        b.contact_gains(Tuning::default().contact_gains);
        b.add_task(TaskSpec::posture(
            "human_squat",
            human,
            target.to_vec(),
            true,
            Gains::critically_damped(stiffness).unwrap(),
            10.0,
        ));
        (b, human)
    };
    let states = [
        (s.q_robot.clone(), vec![0.0; s.robot.nv]),
        (s.q_human.clone(), vec![0.0; s.human.nv]),
        (s.q_pole.clone(), vec![0.0; 6]),
    ];
    let inputs: Vec<EntityInput> = states.iter().map(|(q, v)| EntityInput::new(q, v)).collect();

    // Feasible: the first stage holds the standing posture.
    let mut t = three_entity_builder(&s, dt);
    let (first_stage, stage_human) = stage(&s.q_human, 10.0);
    t.builder.cascade(t.human.human, first_stage);
    let mut c = t.builder.build().unwrap();
    let out = c.step(&inputs).unwrap().clone();
    assert!(out.status.is_solved(), "{:?}", out.status);
    let first = c.first_stage().unwrap().output().entities[stage_human.index()]
        .acceleration
        .clone();
    let worst = first
        .iter()
        .zip(&out.entities[t.human.human.index()].acceleration)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-9, "imposed accelerations differ by {worst:e}");
    let residual = physics_residual(
        &c,
        &out,
        &[&s.robot, &s.human, &s.pole],
        &states,
        &sides_three(&t),
    );
    assert!(residual < 1e-8, "{residual:e}");

    // Infeasible: a violent squat (knees and hips driven 1 rad at K_p = 4000) needs the feet to pull.
    let mut squat = s.q_human.clone();
    for name in [
        "jRightKnee_roty",
        "jLeftKnee_roty",
        "jRightHip_roty",
        "jLeftHip_roty",
    ] {
        let j = s.human.joint_id(name).unwrap();
        {
            squat[s.human.idx_q[j]] += if name.contains("Knee") { -1.0 } else { 1.0 };
        }
    }
    let mut t = three_entity_builder(&s, dt);
    t.builder.cascade(t.human.human, stage(&squat, 4000.0).0);
    let mut c = t.builder.build().unwrap();
    let out = c.step(&inputs).unwrap();
    // Reported as infeasible (a checked Farkas certificate), not as a solve that ran out of iterations or time.
    assert_eq!(
        out.status,
        mrqp::SolveStatus::PrimalInfeasible,
        "a dynamically infeasible reference"
    );
    assert!(out.fallback);
    assert!(out.x.iter().all(|x| x.is_finite()));
    assert!(
        out.entities
            .iter()
            .all(|e| e.torques.iter().all(|t| t.is_finite()))
    );
    println!("infeasible cascade: {:?}", out.status);
}

#[test]
fn bad_entity_contacts_are_typed_errors() {
    let s = system();
    let mut bad_frame = robot_pole_builder(&s, 0.005);
    bad_frame.builder.add_contact(ContactSpec::between(
        "bad",
        (bad_frame.robot.robot, ROBOT_PALMS[0]),
        (bad_frame.pole, "no_such_frame"),
        grip_surface(&s),
        ContactKind::bilateral(100.0).unwrap(),
    ));
    assert!(matches!(
        bad_frame.builder.build().err(),
        Some(ControllerError::UnknownFrame { ref frame, .. }) if frame == "no_such_frame"
    ));
    let mut same = robot_pole_builder(&s, 0.005);
    same.builder.add_contact(ContactSpec::between(
        "self",
        (same.robot.robot, ROBOT_PALMS[0]),
        (same.robot.robot, ROBOT_PALMS[1]),
        grip_surface(&s),
        ContactKind::bilateral(100.0).unwrap(),
    ));
    assert!(matches!(
        same.builder.build().err(),
        Some(ControllerError::InvalidSetting { .. })
    ));
    // Side B an entity of another builder (its index, 1, is this builder's pole's): refused.
    let mut elsewhere = ControllerBuilder::new(0.005);
    elsewhere.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    let ghost = elsewhere.add_entity(EntitySpec::object("ghost", s.pole.clone()));
    let mut unknown = robot_pole_builder(&s, 0.005);
    assert_eq!(ghost.index(), unknown.pole.index());
    unknown.builder.add_contact(ContactSpec::between(
        "ghost",
        (unknown.robot.robot, ROBOT_PALMS[0]),
        (ghost, POLE),
        grip_surface(&s),
        ContactKind::bilateral(100.0).unwrap(),
    ));
    assert_eq!(
        unknown.builder.build().err(),
        Some(ControllerError::ForeignHandle {
            what: "entity",
            index: 1
        })
    );
}

#[test]
fn torques_as_variables_give_the_same_motion_and_torques_as_eliminated_ones() {
    let s = system();
    let states = [
        (s.q_robot.clone(), wavy(s.robot.nv, 0.02, 0.0)),
        (s.q_human.clone(), vec![0.0; s.human.nv]),
        (s.q_pole.clone(), vec![0.0; 6]),
    ];
    let inputs: Vec<EntityInput> = states.iter().map(|(q, v)| EntityInput::new(q, v)).collect();
    let mut eliminated = three_entity_builder(&s, 0.005).builder.build().unwrap();
    let a = eliminated.step(&inputs).unwrap().clone();
    let mut t = three_entity_builder(&s, 0.005);
    t.builder.torques_as_variables();
    let mut variables = t.builder.build().unwrap();
    let n_eliminated = eliminated.layout().n();
    let n_variables = variables.layout().n();
    // Torque blocks for the robot and the human (the pole has no actuated coordinate).
    assert_eq!(n_variables, n_eliminated + (s.robot.nv - 6) + (s.human.nv - 6));
    let b = variables.step(&inputs).unwrap().clone();
    assert!(
        a.status.is_solved() && b.status.is_solved(),
        "{:?} {:?}",
        a.status,
        b.status
    );
    let residual = physics_residual(
        &variables,
        &b,
        &[&s.robot, &s.human, &s.pole],
        &states,
        &sides_three(&t),
    );
    assert!(residual < 1e-8, "equation of motion residual {residual:e}");
    // The torque variables are the torques the output reports (recomputed from q̈ and λ).
    for e in [t.robot.robot.index(), t.human.human.index()] {
        let block = variables
            .layout()
            .block(mrqp_tasks::VariableBlock::Torque(e))
            .unwrap();
        let idx = &variables.layout().entities()[e].actuated_indices;
        for (k, &i) in idx.iter().enumerate() {
            let d = (b.x[block.start + k] - b.entities[e].torques[i]).abs();
            assert!(
                d < 1e-7,
                "entity {e} coordinate {i}: variable vs recomputed torque differ by {d:e}"
            );
        }
    }
    // Same optimum: the torques do not enter the objective.
    let mut worst: f64 = 0.0;
    for (ea, eb) in a.entities.iter().zip(&b.entities) {
        for (x, y) in ea.acceleration.iter().zip(&eb.acceleration) {
            worst = worst.max((x - y).abs());
        }
    }
    println!("torques as variables: n {n_eliminated} -> {n_variables}, accelerations differ by {worst:e}");
    assert!(worst < 1e-6, "accelerations differ by {worst:e}");
    assert!((a.objective - b.objective).abs() <= 1e-8 * a.objective.abs().max(1.0));
}
