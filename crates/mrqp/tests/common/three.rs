//! The three-entity system of the paper: JVRC-1, the generated human (1.75 m, 70 kg) facing it, and a 5 kg
//! pole held by both (feet on the ground, hands on the pole).
#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(dead_code)]

use std::sync::Arc;

use mrqp::{ContactGains, ControllerBuilder, EntityContactSpec, EntitySpec, EnvironmentContactSpec};
use mrqp_contact::{ContactKind, ContactSurface};
use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_dynamics::{
    Data, InertialSpec, Model, ModelSpec, center_of_mass, frame_placement, update_frame_placements,
};
use mrqp_human::{HumanParams, Sex, build_human, standing_configuration};
use mrqp_tasks::Gains;

use super::{FEET, MU, ROBOT, sole_surface, standing};

pub const HUMAN: &str = "human";
pub const POLE: &str = "pole";
pub const POLE_MASS: f64 = 5.0;
pub const ROBOT_HANDS: [&str; 2] = ["r_wrist", "l_wrist"];
pub const HUMAN_HANDS: [&str; 2] = ["RightPalm", "LeftPalm"];
pub const HUMAN_FEET: [&str; 2] = ["RightSole", "LeftSole"];
/// Where the human stands: facing the robot (yaw π), 1 m in front of it.
pub const HUMAN_X: f64 = 1.0;

pub struct System {
    pub robot: Arc<Model>,
    pub human: Arc<Model>,
    pub pole: Arc<Model>,
    pub human_model: mrqp_human::HumanModel,
    pub q_robot: Vec<f64>,
    pub q_human: Vec<f64>,
    pub q_pole: Vec<f64>,
}

pub fn pole_model() -> Arc<Model> {
    let spec = ModelSpec::rigid_body(POLE, POLE, InertialSpec::solid_cylinder_y(POLE_MASS, 0.02, 1.0));
    Arc::new(Model::compile(&spec).unwrap())
}

pub fn placement(model: &Model, q: &[f64], frame: &str) -> Se3 {
    let mut data = Data::new(model);
    center_of_mass(model, &mut data, q, None, None).unwrap();
    update_frame_placements(model, &mut data);
    frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap()
}

/// The three models and their initial configurations; the pole's centre is the mean of the four hands.
pub fn system() -> System {
    let robot = super::jvrc1();
    let q_robot = standing(&robot);
    let human_model = build_human(&HumanParams::new(1.75, 70.0, Sex::Male)).unwrap();
    let human = Arc::new(Model::compile(&human_model.spec).unwrap());
    let mut q_human = standing_configuration(&human_model);
    q_human[0] = HUMAN_X;
    // Yaw π: quaternion (x, y, z, w) = (0, 0, 1, 0).
    q_human[3..7].copy_from_slice(&[0.0, 0.0, 1.0, 0.0]);
    let pole = pole_model();
    let mut centre = Vec3::ZERO;
    for h in ROBOT_HANDS {
        centre += placement(&robot, &q_robot, h).translation * 0.25;
    }
    for h in HUMAN_HANDS {
        centre += placement(&human, &q_human, h).translation * 0.25;
    }
    let q_pole = vec![centre.x, centre.y, centre.z, 0.0, 0.0, 0.0, 1.0];
    System {
        robot,
        human,
        pole,
        human_model,
        q_robot,
        q_human,
        q_pole,
    }
}

/// A grasp surface: three points around the frame origin (a full wrench with 9 coefficients).
pub fn grip_surface() -> ContactSurface {
    ContactSurface::from_points_in_link(
        Se3::IDENTITY,
        vec![
            Vec3::new(0.03, 0.0, 0.0),
            Vec3::new(-0.015, 0.026, 0.0),
            Vec3::new(-0.015, -0.026, 0.0),
        ],
    )
    .unwrap()
}

pub fn human_sole(h: &mrqp_human::HumanModel, name: &str) -> ContactSurface {
    let c = h.contact(name).unwrap();
    ContactSurface::rectangle(c.half_extent_x, c.half_extent_y, Se3::IDENTITY).unwrap()
}

/// Robot and pole only: the robot stands and holds the pole with both hands where it is (a pose task on the
/// pole, K_p 50, weight 100).
pub fn robot_pole_builder(s: &System, dt: f64) -> ControllerBuilder {
    let pole_pose = placement(&s.pole, &s.q_pole, POLE);
    let mut b = robot_part(ControllerBuilder::new(dt), s)
        .entity(EntitySpec::object(POLE, s.pole.clone()))
        .frame_pose_task(
            "pole_pose",
            POLE,
            POLE,
            pole_pose,
            Gains::critically_damped(50.0).unwrap(),
            100.0,
        )
        .force_regularisation("forces", 1e-5);
    for (i, hand) in ROBOT_HANDS.iter().enumerate() {
        b = b.entity_contact(EntityContactSpec::new(
            format!("robot_hand_{i}"),
            ROBOT,
            *hand,
            POLE,
            POLE,
            grip_surface(),
            ContactKind::bilateral(1000.0).unwrap(),
        ));
    }
    b
}

pub fn robot_part(b: ControllerBuilder, s: &System) -> ControllerBuilder {
    let c = center_of_mass(&s.robot, &mut Data::new(&s.robot), &s.q_robot, None, None).unwrap();
    let mut b = b
        .entity(EntitySpec::robot(ROBOT, s.robot.clone()))
        .com_task(
            "robot_com",
            ROBOT,
            c,
            Gains::critically_damped(20.0).unwrap(),
            1000.0,
        )
        .posture_task(
            "robot_posture",
            ROBOT,
            s.q_robot.clone(),
            true,
            Gains::critically_damped(10.0).unwrap(),
            1.0,
        )
        .joint_limit_dampers(ROBOT)
        .contact_gains(ContactGains {
            stiffness: 100.0,
            damping: 20.0,
        });
    for (name, frame) in [("left_foot", FEET[0]), ("right_foot", FEET[1])] {
        b = b.environment_contact(EnvironmentContactSpec::new(
            name,
            ROBOT,
            frame,
            sole_surface(),
            ContactKind::unilateral(MU, 4).unwrap(),
        ));
    }
    b
}

/// The human alone: feet on the ground, posture tracking (weight `w`, free-flyer included).
pub fn human_part(b: ControllerBuilder, s: &System, target: &[f64], w: f64) -> ControllerBuilder {
    let mut b = b.entity(EntitySpec::robot(HUMAN, s.human.clone())).posture_task(
        "human_posture",
        HUMAN,
        target.to_vec(),
        false,
        Gains::critically_damped(50.0).unwrap(),
        w,
    );
    for (i, foot) in HUMAN_FEET.iter().enumerate() {
        b = b.environment_contact(EnvironmentContactSpec::new(
            format!("human_foot_{i}"),
            HUMAN,
            *foot,
            human_sole(&s.human_model, foot),
            ContactKind::unilateral(MU, 4).unwrap(),
        ));
    }
    b
}

/// The whole system: robot, human (posture tracking weight 1e3, above the robot's tasks), pole.
pub fn three_entity_builder(s: &System, dt: f64) -> ControllerBuilder {
    let b = robot_part(ControllerBuilder::new(dt), s);
    let mut b = human_part(b, s, &s.q_human, 1e3)
        .entity(EntitySpec::object(POLE, s.pole.clone()))
        .force_regularisation("forces", 1e-5);
    for (i, hand) in ROBOT_HANDS.iter().enumerate() {
        b = b.entity_contact(EntityContactSpec::new(
            format!("robot_hand_{i}"),
            ROBOT,
            *hand,
            POLE,
            POLE,
            grip_surface(),
            ContactKind::bilateral(1000.0).unwrap(),
        ));
    }
    for (i, hand) in HUMAN_HANDS.iter().enumerate() {
        b = b.entity_contact(EntityContactSpec::new(
            format!("human_hand_{i}"),
            HUMAN,
            *hand,
            POLE,
            POLE,
            grip_surface(),
            ContactKind::bilateral(1000.0).unwrap(),
        ));
    }
    b
}
