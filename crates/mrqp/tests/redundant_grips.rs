//! Grasps that over-determine an object: JVRC-1 and the generated human both holding the 5 kg pole, each of
//! the four grasps three points of three rows (36 rows for the pole's 6 coordinates and the hands'). The
//! rows are consistent but dependent, and rounding leaves a dependent row slightly violated (1.3e-8 on a
//! row of norm 100, measured); the active set must find it redundant, not fail the solve (before, the first
//! tick ended in `NumericalError` and fell back). The negative control of the rule, a truly infeasible
//! problem whose certificate fails the check still reported as `NumericalError`, is
//! `a_certificate_that_fails_the_check_is_not_reported_as_infeasible` in mrqp-qp's `tests/infeasibility.rs`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp::dynamics::{InertialSpec, ModelSpec, neutral};
use mrqp::human::{HumanParams, Sex, standing_configuration};
use mrqp::{
    ContactKind, ContactSpec, ContactSurface as Surface, ControllerBuilder, EntityInput, EntitySpec, Gains,
    Model, Se3, SolveStatus, TaskSpec, Vec3, frame_world_placement as at,
};

const DT: f64 = 0.005;

/// Each entity's configuration and velocity.
type States = [(Vec<f64>, Vec<f64>); 3];

/// The three entities of `examples/three_entities.rs`, every grasp made from the start (the robot's hands
/// where they stand, away from the pole: each grasp holds the relative pose it starts with).
fn three_entities() -> (mrqp::Controller, States, [Model; 3]) {
    let robot = mrqp::load_robot("jvrc1").unwrap();
    let (person, human) = mrqp::human_model(&HumanParams::new(1.75, 70.0, Sex::Male)).unwrap();
    let body = InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0);
    let pole = Model::compile(&ModelSpec::rigid_body("pole", "pole", body)).unwrap();
    let models = [(*robot).clone(), (*human).clone(), pole.clone()];
    let (mut q_robot, mut q_human) = (vec![0.0; robot.nq], standing_configuration(&person));
    neutral(&robot, &mut q_robot).unwrap();
    // JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m × 0.08 m, centre in the ankle frame).
    let sole = Se3::from_translation(Vec3::new(0.0303, -0.0012, -0.1077));
    q_robot[2] -= at(&robot, &q_robot, "L_ANKLE_P_S").unwrap().translation.z + sole.translation.z;
    (q_human[0], q_human[5], q_human[6]) = (1.0, 1.0, 0.0);
    let palm = |f| at(&human, &q_human, f).unwrap().translation;
    let m = (palm("RightPalm") + palm("LeftPalm")) * 0.5;
    let q_pole = vec![m.x, m.y, m.z, 0.0, 0.0, 0.0, 1.0];

    let mut b = ControllerBuilder::new(DT);
    let r = b.add_entity(EntitySpec::robot("jvrc1", robot.clone()));
    let h = b.add_entity(EntitySpec::robot("human", human.clone()));
    let p = b.add_entity(EntitySpec::object("pole", pole.into()));
    let (foot, grasp) = (
        ContactKind::unilateral(0.7, 4).unwrap(),
        ContactKind::bilateral(2000.0).unwrap(),
    );
    let hs = person.contact("RightSole").unwrap();
    let human_sole = Surface::rectangle(hs.half_extent_x, hs.half_extent_y, Se3::IDENTITY).unwrap();
    let tri = [[0.03, 0.0], [-0.015, 0.026], [-0.015, -0.026]].map(|[x, y]| Vec3::new(x, y, 0.0));
    let grip = Surface::from_points_in_link(Se3::IDENTITY, tri.to_vec()).unwrap();
    let robot_limbs = [("L_ANKLE_P_S", "R_WRIST_Y_S"), ("R_ANKLE_P_S", "L_WRIST_Y_S")];
    let human_limbs = [("RightSole", "RightPalm"), ("LeftSole", "LeftPalm")];
    let robot_sole = Surface::rectangle(0.1, 0.04, sole).unwrap();
    for (e, sole, limbs) in [(r, robot_sole, robot_limbs), (h, human_sole, human_limbs)] {
        for (f, hand) in limbs {
            b.add_contact(ContactSpec::with_environment(f, e, f, sole.clone(), foot.clone()));
            b.add_contact(ContactSpec::between(
                hand,
                (e, hand),
                (p, "pole"),
                grip.clone(),
                grasp.clone(),
            ));
        }
    }
    let g = Gains::critically_damped(20.0).unwrap();
    let com0 =
        mrqp::dynamics::center_of_mass(&robot, &mut mrqp::Data::new(&robot), &q_robot, None, None).unwrap();
    b.add_task(TaskSpec::com(
        "robot_com",
        r,
        com0 - Vec3::new(0.02, 0.0, 0.0),
        g,
        1e3,
    ));
    b.add_task(TaskSpec::posture(
        "robot_posture",
        r,
        q_robot.clone(),
        true,
        g,
        1.0,
    ));
    b.add_task(TaskSpec::posture(
        "human_posture",
        h,
        q_human.clone(),
        false,
        g,
        1e4,
    ));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    let c = b.build().unwrap();
    let states = [
        (q_robot, vec![0.0; robot.nv]),
        (q_human, vec![0.0; human.nv]),
        (q_pole, vec![0.0; 6]),
    ];
    (c, states, models)
}

#[test]
fn four_grasps_on_one_pole_solve_every_tick() {
    let (mut c, mut states, models) = three_entities();
    for tick in 0..10 {
        let out = c
            .step(&states.each_ref().map(|(q, v)| EntityInput::new(q, v)))
            .unwrap();
        assert_eq!(
            (out.status, out.fallback),
            (SolveStatus::Solved, false),
            "tick {tick}"
        );
        // The rows hold to rounding, the redundant ones included (the residual is over every row).
        assert!(
            out.primal_residual <= 1e-6,
            "tick {tick}: {:e}",
            out.primal_residual
        );
        // The pole carries its weight through the four grasps: the hands' forces on it balance gravity
        // and its acceleration (Newton's third law holds by the shared force blocks).
        let on_pole: f64 = out
            .contacts
            .iter()
            .filter(|f| f.name.contains("WRIST") || f.name.contains("Palm"))
            .map(|f| f.reaction_world.linear.z)
            .sum();
        let a_pole_z = out.entities[2].acceleration[2];
        assert!(
            (on_pole - 5.0 * (9.81 + a_pole_z)).abs() < 1e-3 * 5.0 * 9.81 + 0.5,
            "tick {tick}: {on_pole} N on the pole, acceleration {a_pole_z}"
        );
        let accelerations: Vec<Vec<f64>> = out.entities.iter().map(|e| e.acceleration.clone()).collect();
        for ((model, (q, v)), a) in models.iter().zip(states.iter_mut()).zip(&accelerations) {
            let dq: Vec<f64> = v.iter().zip(a).map(|(v, a)| v * DT + 0.5 * a * DT * DT).collect();
            let mut q_next = vec![0.0; q.len()];
            mrqp::dynamics::integrate(model, q, &dq, &mut q_next).unwrap();
            *q = q_next;
            for (v, a) in v.iter_mut().zip(a) {
                *v += a * DT;
            }
        }
    }
}
