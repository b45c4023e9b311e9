//! The three-entity step (the scenarios' JVRC-1, human and pole, `tests/common`; feet and hand contacts)
//! allocates nothing after the first step, including contact changes at run time, collision-avoidance rows
//! (robot palm and chest vs the human's torso, always active) and the grasps' force-rate regularisation
//! (mrqp-test-support's counting global allocator; a single test in this binary).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::{EntityInput, Geometry, Se3, TaskSpec, Vec3};
use mrqp_sim::{KinematicIntegrator, Simulator};

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

#[test]
fn three_entity_step_allocates_nothing_after_the_first() {
    let dt = 0.005;
    let s = system();
    let far = mrqp::DamperParams {
        interaction: 3.0,
        security: 0.01,
        damping: 0.0,
        damping_offset: 0.05,
    };
    let sphere = Geometry::sphere(0.05, Se3::IDENTITY).unwrap();
    let capsule = Geometry::capsule(Vec3::ZERO, Vec3::new(0.0, 0.0, 0.2), 0.12, Se3::IDENTITY).unwrap();
    let cuboid = Geometry::cuboid(Vec3::new(0.1, 0.14, 0.12), Se3::IDENTITY).unwrap();
    let mut t = three_entity_builder(&s, dt);
    let (robot, human, grasps) = (t.robot.robot, t.human.human, t.grasps());
    let b = &mut t.builder;
    let hand = b.add_collision_geometry(robot, ROBOT_PALMS[0], "hand", sphere);
    let chest = b.add_collision_geometry(robot, "WAIST_R_S", "chest", cuboid);
    let torso = b.add_collision_geometry(human, "T8", "torso", capsule);
    b.add_collision_avoidance("hand_torso", hand, torso, far);
    b.add_collision_avoidance("chest_torso", chest, torso, far);
    b.add_task(TaskSpec::force_rate("grasp_rate", &grasps, 1e-3));
    let mut c = t.builder.build().unwrap();
    let mut sim = at_rest(&[
        (ROBOT, &s.robot, &s.q_robot),
        (HUMAN, &s.human, &s.q_human),
        (POLE, &s.pole, &s.q_pole),
    ]);
    let mut acc: Vec<Vec<f64>> = vec![vec![0.0; s.robot.nv], vec![0.0; s.human.nv], vec![0.0; 6]];
    let tick = |c: &mut mrqp::Controller, sim: &mut KinematicIntegrator, acc: &mut Vec<Vec<f64>>| {
        let st = sim.states();
        let inputs = [
            EntityInput::new(&st[0].q, &st[0].v),
            EntityInput::new(&st[1].q, &st[1].v),
            EntityInput::new(&st[2].q, &st[2].v),
        ];
        let out = c.step(&inputs).unwrap();
        let ok = !out.fallback && out.collisions.iter().all(|p| p.active && p.distance.is_finite());
        for (a, e) in acc.iter_mut().zip(&out.entities) {
            a.copy_from_slice(&e.acceleration);
        }
        let refs = [acc[0].as_slice(), acc[1].as_slice(), acc[2].as_slice()];
        sim.step(&refs, dt).unwrap();
        ok
    };
    // The first step lets faer's matrix-product kernel allocate its thread-local buffer once.
    assert!(tick(&mut c, &mut sim, &mut acc));
    let hand = t.robot_hands[0];
    mrqp_test_support::alloc::start();
    let mut ok = true;
    for k in 0..100 {
        if k == 40 {
            ok &= c.set_contact_active(hand, false).is_ok();
        }
        if k == 70 {
            ok &= c.set_contact_active(hand, true).is_ok();
        }
        ok &= tick(&mut c, &mut sim, &mut acc);
    }
    let allocations = mrqp_test_support::alloc::stop();
    assert!(ok, "a step failed");
    assert_eq!(allocations, 0, "allocations in 100 three-entity steps");
}
