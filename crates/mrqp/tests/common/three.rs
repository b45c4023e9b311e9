//! The three-entity system of the paper: JVRC-1, the generated human (1.75 m, 70 kg) facing it, and a 5 kg
//! pole held by both (feet on the ground, hands on the pole).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
#![allow(dead_code)]

use std::sync::Arc;

use mrqp::dynamics::{
    Data, InertialSpec, ModelSpec, center_of_mass, frame_placement, update_frame_placements,
};
use mrqp::{
    ComTask, ContactGains, ContactId, ContactKind, ContactSpec, ContactSurface, ControllerBuilder, EntityId,
    EntitySpec, ForceRegularisationTask, FramePoseTask, Gains, Model, PostureTask, Se3, TaskId, TaskSpec,
    Vec3,
};
use mrqp_human::{HumanParams, Sex, build_human, standing_configuration};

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

/// The robot's part of a builder: the entity, its tasks and its feet.
#[derive(Clone, Copy, Debug)]
pub struct RobotPart {
    pub robot: EntityId,
    pub com: TaskId<ComTask>,
    pub posture: TaskId<PostureTask>,
    /// Left foot, right foot (the frames of [`FEET`], in that order).
    pub feet: [ContactId; 2],
}

/// The human's part of a builder: the entity, its posture task and its feet.
#[derive(Clone, Copy, Debug)]
pub struct HumanPart {
    pub human: EntityId,
    pub posture: TaskId<PostureTask>,
    /// The soles of [`HUMAN_FEET`], in that order.
    pub feet: [ContactId; 2],
}

/// The robot holding the pole: the description and its handles.
pub struct RobotPole {
    pub builder: ControllerBuilder,
    pub robot: RobotPart,
    pub pole: EntityId,
    pub pole_pose: TaskId<FramePoseTask>,
    pub forces: TaskId<ForceRegularisationTask>,
    /// The grasps of [`ROBOT_HANDS`] on the pole, in that order.
    pub hands: [ContactId; 2],
}

/// The robot, the human and the pole: the description and its handles.
pub struct Three {
    pub builder: ControllerBuilder,
    pub robot: RobotPart,
    pub human: HumanPart,
    pub pole: EntityId,
    pub forces: TaskId<ForceRegularisationTask>,
    /// The grasps of [`ROBOT_HANDS`] on the pole, in that order.
    pub robot_hands: [ContactId; 2],
    /// The grasps of [`HUMAN_HANDS`] on the pole, in that order.
    pub human_hands: [ContactId; 2],
}

impl Three {
    /// The four grasps on the pole: the robot's hands, then the human's.
    pub fn grasps(&self) -> [ContactId; 4] {
        let (r, h) = (self.robot_hands, self.human_hands);
        [r[0], r[1], h[0], h[1]]
    }
    /// Every contact in builder order: the robot's feet, the human's feet, the grasps.
    pub fn contacts(&self) -> [ContactId; 8] {
        let (r, h, g) = (self.robot.feet, self.human.feet, self.grasps());
        [r[0], r[1], h[0], h[1], g[0], g[1], g[2], g[3]]
    }
}

/// The grasps of `entity`'s `hands` on the pole (bilateral, |λ| ≤ 1000), named `{prefix}_{i}`.
fn grasps(
    b: &mut ControllerBuilder,
    prefix: &str,
    entity: EntityId,
    hands: [&str; 2],
    pole: EntityId,
) -> [ContactId; 2] {
    std::array::from_fn(|i| {
        b.add_contact(ContactSpec::between(
            format!("{prefix}_{i}"),
            (entity, hands[i]),
            (pole, POLE),
            grip_surface(),
            ContactKind::bilateral(1000.0).unwrap(),
        ))
    })
}

/// Robot and pole only: the robot stands and holds the pole with both hands where it is (a pose task on the
/// pole, K_p 50, weight 100).
pub fn robot_pole_builder(s: &System, dt: f64) -> RobotPole {
    let pole_pose = placement(&s.pole, &s.q_pole, POLE);
    let mut b = ControllerBuilder::new(dt);
    let robot = robot_part(&mut b, s);
    let pole = b.add_entity(EntitySpec::object(POLE, s.pole.clone()));
    let pose = b.add_task(TaskSpec::frame_pose(
        "pole_pose",
        pole,
        POLE,
        pole_pose,
        Gains::critically_damped(50.0).unwrap(),
        100.0,
    ));
    let forces = b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    let hands = grasps(&mut b, "robot_hand", robot.robot, ROBOT_HANDS, pole);
    RobotPole {
        builder: b,
        robot,
        pole,
        pole_pose: pose,
        forces,
        hands,
    }
}

/// Adds the robot to `b`: standing where it is (CoM K_p 20, weight 1000; posture K_p 10, weight 1, joints
/// only), joint-limit dampers, contact gains K_p 100, K_d 20, both feet on the ground.
pub fn robot_part(b: &mut ControllerBuilder, s: &System) -> RobotPart {
    let c = center_of_mass(&s.robot, &mut Data::new(&s.robot), &s.q_robot, None, None).unwrap();
    let robot = b.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    let com = b.add_task(TaskSpec::com(
        "robot_com",
        robot,
        c,
        Gains::critically_damped(20.0).unwrap(),
        1000.0,
    ));
    let posture = b.add_task(TaskSpec::posture(
        "robot_posture",
        robot,
        s.q_robot.clone(),
        true,
        Gains::critically_damped(10.0).unwrap(),
        1.0,
    ));
    b.add_joint_limit_dampers(robot);
    b.contact_gains(ContactGains {
        stiffness: 100.0,
        damping: 20.0,
    });
    let feet = [("left_foot", FEET[0]), ("right_foot", FEET[1])].map(|(name, frame)| {
        b.add_contact(ContactSpec::with_environment(
            name,
            robot,
            frame,
            sole_surface(),
            ContactKind::unilateral(MU, 4).unwrap(),
        ))
    });
    RobotPart {
        robot,
        com,
        posture,
        feet,
    }
}

/// Adds the human to `b`: feet on the ground, posture tracking (weight `w`, free-flyer included).
pub fn human_part(b: &mut ControllerBuilder, s: &System, target: &[f64], w: f64) -> HumanPart {
    let human = b.add_entity(EntitySpec::robot(HUMAN, s.human.clone()));
    let posture = b.add_task(TaskSpec::posture(
        "human_posture",
        human,
        target.to_vec(),
        false,
        Gains::critically_damped(50.0).unwrap(),
        w,
    ));
    let feet = std::array::from_fn(|i| {
        b.add_contact(ContactSpec::with_environment(
            format!("human_foot_{i}"),
            human,
            HUMAN_FEET[i],
            human_sole(&s.human_model, HUMAN_FEET[i]),
            ContactKind::unilateral(MU, 4).unwrap(),
        ))
    });
    HumanPart { human, posture, feet }
}

/// The whole system: robot, human (posture tracking weight 1e3, above the robot's tasks), pole.
pub fn three_entity_builder(s: &System, dt: f64) -> Three {
    let mut b = ControllerBuilder::new(dt);
    let robot = robot_part(&mut b, s);
    let human = human_part(&mut b, s, &s.q_human, 1e3);
    let pole = b.add_entity(EntitySpec::object(POLE, s.pole.clone()));
    let forces = b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    let robot_hands = grasps(&mut b, "robot_hand", robot.robot, ROBOT_HANDS, pole);
    let human_hands = grasps(&mut b, "human_hand", human.human, HUMAN_HANDS, pole);
    Three {
        builder: b,
        robot,
        human,
        pole,
        forces,
        robot_hands,
        human_hands,
    }
}
