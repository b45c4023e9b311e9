//! The three-entity system of the scenarios (`mrqp_scenario::run`) for the controller's tests and benchmark:
//! JVRC-1 with its palm frames in its standing configuration (bent knees, CoM above the soles), the
//! generated human (1.75 m, 70 kg) standing in its standing configuration 1 m in front of the robot and
//! facing it, and the 5 kg pole, its centre the mean of the four palms. Models, frames, the robot's standing
//! configuration, the contact surfaces (JVRC-1's soles, the human's soles, the grasp) and the robot's task
//! gains and weights ([`Tuning`]'s defaults) are the scenario's; the tasks are the tests' own (a robot that
//! stands and holds, a human that keeps its posture with the weight the test gives), and so are the grasps'
//! force bound and the pole's placement.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
#![allow(dead_code)]

use std::sync::Arc;

use mrqp::dynamics::{Data, center_of_mass, frame_placement, update_frame_placements};
use mrqp::{
    ComTask, ContactId, ContactKind, ContactSpec, ContactSurface, ControllerBuilder, EntityId, EntitySpec,
    ForceRegularisationTask, FramePoseTask, Gains, Model, PostureTask, Se3, TaskId, TaskSpec, Vec3,
};
use mrqp_human::{HumanParams, Sex, build_human, standing_configuration};
pub use mrqp_scenario::run::{
    FORCE_REGULARISATION, HUMAN, HUMAN_PALMS, HUMAN_SOLES, MU, Models, POLE, ROBOT, ROBOT_FEET, ROBOT_PALMS,
    Tuning,
};

/// Where the human stands: facing the robot (yaw π), 1 m in front of it.
pub const HUMAN_X: f64 = 1.0;

/// The models (the scenario's) and the initial configurations.
pub struct System {
    /// The scenario's models (their contact surfaces).
    pub models: Models,
    pub robot: Arc<Model>,
    pub human: Arc<Model>,
    pub pole: Arc<Model>,
    /// The scenario's standing configuration of JVRC-1.
    pub q_robot: Vec<f64>,
    pub q_human: Vec<f64>,
    pub q_pole: Vec<f64>,
}

/// World placement of `frame` at `q`.
pub fn placement(model: &Model, q: &[f64], frame: &str) -> Se3 {
    let mut data = Data::new(model);
    center_of_mass(model, &mut data, q, None, None).unwrap();
    update_frame_placements(model, &mut data);
    frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap()
}

/// The scenario's models with the robot standing, the human [`HUMAN_X`] in front of it and the pole's
/// centre at the mean of the four palms (world axes).
pub fn system() -> System {
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
    let human_model = build_human(&HumanParams::new(1.75, 70.0, Sex::Male)).unwrap();
    let models = mrqp_scenario::run::load_models(
        &urdf,
        &mrqp_scenario::run::robot::RobotProfile::jvrc1(),
        human_model,
    )
    .unwrap();
    let mut q_human = standing_configuration(&models.human_model);
    q_human[0] = HUMAN_X;
    // Yaw π: quaternion (x, y, z, w) = (0, 0, 1, 0).
    q_human[3..7].copy_from_slice(&[0.0, 0.0, 1.0, 0.0]);
    let mut centre = Vec3::ZERO;
    for h in ROBOT_PALMS {
        centre += placement(&models.robot, &models.q_robot, h).translation * 0.25;
    }
    for h in HUMAN_PALMS {
        centre += placement(&models.human, &q_human, h).translation * 0.25;
    }
    let q_pole = vec![centre.x, centre.y, centre.z, 0.0, 0.0, 0.0, 1.0];
    System {
        robot: models.robot.clone(),
        human: models.human.clone(),
        pole: models.pole.clone(),
        q_robot: models.q_robot.clone(),
        models,
        q_human,
        q_pole,
    }
}

/// The scenario's grasp surface: three points around the palm frame's origin (a full wrench, 9
/// coefficients).
pub fn grip_surface(s: &System) -> ContactSurface {
    s.models.grip_surface().unwrap()
}

/// The robot's part of a builder: the entity, its tasks and its feet.
#[derive(Clone, Copy, Debug)]
pub struct RobotPart {
    pub robot: EntityId,
    pub com: TaskId<ComTask>,
    pub posture: TaskId<PostureTask>,
    /// Left foot, right foot (the frames of [`ROBOT_FEET`], in that order).
    pub feet: [ContactId; 2],
}

/// The human's part of a builder: the entity, its posture task and its feet.
#[derive(Clone, Copy, Debug)]
pub struct HumanPart {
    pub human: EntityId,
    pub posture: TaskId<PostureTask>,
    /// The soles of [`HUMAN_SOLES`], in that order.
    pub feet: [ContactId; 2],
}

/// The robot holding the pole: the description and its handles.
pub struct RobotPole {
    pub builder: ControllerBuilder,
    pub robot: RobotPart,
    pub pole: EntityId,
    pub pole_pose: TaskId<FramePoseTask>,
    pub forces: TaskId<ForceRegularisationTask>,
    /// The grasps of [`ROBOT_PALMS`] on the pole, in that order.
    pub hands: [ContactId; 2],
}

/// The robot, the human and the pole: the description and its handles.
pub struct Three {
    pub builder: ControllerBuilder,
    pub robot: RobotPart,
    pub human: HumanPart,
    pub pole: EntityId,
    pub forces: TaskId<ForceRegularisationTask>,
    /// The grasps of [`ROBOT_PALMS`] on the pole, in that order.
    pub robot_hands: [ContactId; 2],
    /// The grasps of [`HUMAN_PALMS`] on the pole, in that order.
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
    s: &System,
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
            grip_surface(s),
            ContactKind::bilateral(1000.0).unwrap(),
        ))
    })
}

/// Robot and pole only: the robot stands and holds the pole with both palms where it is (a pose task on the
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
    let forces = b.add_task(TaskSpec::force_regularisation("forces", FORCE_REGULARISATION));
    let hands = grasps(&mut b, s, "robot_hand", robot.robot, ROBOT_PALMS, pole);
    RobotPole {
        builder: b,
        robot,
        pole,
        pole_pose: pose,
        forces,
        hands,
    }
}

/// Adds the robot to `b`: standing where it is with the scenario's CoM and posture gains and weights (CoM
/// K_p 20, weight 1000; posture K_p 10, weight 1, joints only), joint-limit dampers, the scenario's contact
/// gains (K_p 100, K_d 20), both soles on the ground (unilateral, μ, 4 generators per corner).
pub fn robot_part(b: &mut ControllerBuilder, s: &System) -> RobotPart {
    let t = Tuning::default();
    let c = center_of_mass(&s.robot, &mut Data::new(&s.robot), &s.q_robot, None, None).unwrap();
    let robot = b.add_entity(EntitySpec::robot(ROBOT, s.robot.clone()));
    let com = b.add_task(TaskSpec::com(
        "robot_com",
        robot,
        c,
        Gains::critically_damped(t.robot_com_stiffness).unwrap(),
        t.robot_com_weight,
    ));
    let posture = b.add_task(TaskSpec::posture(
        "robot_posture",
        robot,
        s.q_robot.clone(),
        true,
        Gains::critically_damped(t.robot_posture_stiffness).unwrap(),
        t.robot_posture_weight,
    ));
    b.add_joint_limit_dampers(robot);
    b.contact_gains(t.contact_gains);
    let feet = [("left_foot", ROBOT_FEET[0]), ("right_foot", ROBOT_FEET[1])].map(|(name, frame)| {
        b.add_contact(ContactSpec::with_environment(
            name,
            robot,
            frame,
            s.models.robot_sole(frame).unwrap(),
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

/// Adds the human to `b`: soles on the ground, posture tracking (K_p 50, weight `w`, free-flyer included).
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
            HUMAN_SOLES[i],
            s.models.human_sole(HUMAN_SOLES[i]).unwrap(),
            ContactKind::unilateral(MU, 4).unwrap(),
        ))
    });
    HumanPart { human, posture, feet }
}

/// The whole system: robot, human (posture tracking weight 1e3, above the robot's tasks), pole held by the
/// four palms.
pub fn three_entity_builder(s: &System, dt: f64) -> Three {
    let mut b = ControllerBuilder::new(dt);
    let robot = robot_part(&mut b, s);
    let human = human_part(&mut b, s, &s.q_human, 1e3);
    let pole = b.add_entity(EntitySpec::object(POLE, s.pole.clone()));
    let forces = b.add_task(TaskSpec::force_regularisation("forces", FORCE_REGULARISATION));
    let robot_hands = grasps(&mut b, s, "robot_hand", robot.robot, ROBOT_PALMS, pole);
    let human_hands = grasps(&mut b, s, "human_hand", human.human, HUMAN_PALMS, pole);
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

/// A kinematic integrator over `(name, model, q)` entities, all at rest.
pub fn at_rest(entities: &[(&str, &Arc<Model>, &[f64])]) -> mrqp_sim::KinematicIntegrator {
    let list = entities
        .iter()
        .map(|(name, model, q)| {
            let state = mrqp_sim::EntityState {
                q: q.to_vec(),
                v: vec![0.0; model.nv],
            };
            (name.to_string(), Arc::clone(model), state)
        })
        .collect();
    mrqp_sim::KinematicIntegrator::new(list).unwrap()
}
