//! The three-entity system of the scenarios: JVRC-1 (from its registry package), the generated human, the
//! pole; their contacts, tasks and the controller of each reconstruction method.

use std::path::Path;
use std::sync::Arc;

use mrqp::{
    ContactGains, ControllerBuilder, DamperParams, EntityContactSpec, EntitySpec, EnvironmentContactSpec,
    Gains, Geometry, TaskSpec,
};
use mrqp_contact::{ContactKind, ContactSurface};
use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_dynamics::{
    Data, FrameSpec, InertialSpec, JointType, Model, ModelSpec, RootJoint, center_of_mass,
    forward_kinematics, frame_placement, neutral, update_frame_placements,
};

use super::ScenarioError;

/// Entity names.
pub const ROBOT: &str = "jvrc1";
/// The human entity.
pub const HUMAN: &str = "human";
/// The pole entity.
pub const POLE: &str = "pole";
/// JVRC-1's ankle frames (left, right).
pub const ROBOT_FEET: [&str; 2] = ["L_ANKLE_P_S", "R_ANKLE_P_S"];
/// JVRC-1's palm frames added to its model (right, left), 9 cm below the wrist.
pub const ROBOT_PALMS: [&str; 2] = ["r_palm", "l_palm"];
/// The human's palm frames (right, left).
pub const HUMAN_PALMS: [&str; 2] = ["RightPalm", "LeftPalm"];
/// The human's sole frames (right, left).
pub const HUMAN_SOLES: [&str; 2] = ["RightSole", "LeftSole"];
/// Friction coefficient of the feet.
pub const MU: f64 = 0.7;
/// JVRC-1 sole rectangle half sizes (m; mc_rtc's 0.2 × 0.08 m) and its depth under the ankle frame.
pub const SOLE_HALF: (f64, f64, f64) = (0.1, 0.04, 0.1);
/// Pole mass (kg), radius and length (m).
pub const POLE_MASS: f64 = 5.0;

/// How the human is reconstructed (paper, section III-B), or the comparison the paper argues for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Single MRQP: the human's tracking tasks weighted far above the robot's.
    Single,
    /// Cascaded QP-MRQP: a kinematic QP tracks the mocap on the human, its accelerations are imposed.
    Cascaded,
    /// The robot unaware of the human's whole-body dynamics: the human is only a moving hand target holding
    /// the pole (robot and pole in the QP).
    HandTarget,
}

impl Method {
    /// `"single"`, `"cascaded"`, `"hand-target"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Single => "single",
            Method::Cascaded => "cascaded",
            Method::HandTarget => "hand-target",
        }
    }
}

/// The models and initial configurations.
pub struct Models {
    /// JVRC-1 with palm frames.
    pub robot: Arc<Model>,
    /// The generated human.
    pub human: Arc<Model>,
    /// The human's description (contact surfaces).
    pub human_model: mrqp_human::HumanModel,
    /// The pole.
    pub pole: Arc<Model>,
    /// JVRC-1 standing (bent knees, arms down), soles on z = 0 around the origin, facing +x.
    pub q_robot: Vec<f64>,
}

fn frame_of(model: &Model, frame: &str) -> Result<usize, ScenarioError> {
    model
        .frame_id(frame)
        .ok_or_else(|| ScenarioError::Setup(format!("model '{}' has no frame '{frame}'", model.name)))
}

/// World placement of `frame` at `q`.
pub fn placement(model: &Model, data: &mut Data, q: &[f64], frame: &str) -> Result<Se3, ScenarioError> {
    let f = frame_of(model, frame)?;
    forward_kinematics(model, data, q)?;
    update_frame_placements(model, data);
    Ok(frame_placement(model, data, f)?)
}

/// Loads JVRC-1 (`urdf`: its URDF from the model cache) and builds the human and the pole.
pub fn load_models(urdf: &Path, human_model: mrqp_human::HumanModel) -> Result<Models, ScenarioError> {
    let mut spec = mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer)
        .map_err(|e| ScenarioError::Setup(format!("robot model: {e}")))?
        .spec;
    for (name, link) in [(ROBOT_PALMS[0], "R_WRIST_Y_S"), (ROBOT_PALMS[1], "L_WRIST_Y_S")] {
        spec.frames.push(FrameSpec {
            name: name.to_string(),
            link: link.to_string(),
            link_from_frame: Se3::from_translation(Vec3::new(0.0, 0.0, -0.09)),
        });
    }
    let robot = Arc::new(Model::compile(&spec)?);
    let human = Arc::new(Model::compile(&human_model.spec)?);
    let pole_spec = ModelSpec::rigid_body(POLE, POLE, InertialSpec::solid_cylinder_y(POLE_MASS, 0.015, 1.0));
    let pole = Arc::new(Model::compile(&pole_spec)?);
    let q_robot = robot_standing(&robot)?;
    Ok(Models {
        robot,
        human,
        human_model,
        pole,
        q_robot,
    })
}

fn set_joint(model: &Model, q: &mut [f64], name: &str, value: f64) -> Result<(), ScenarioError> {
    let j = model
        .joint_id(name)
        .ok_or_else(|| ScenarioError::Setup(format!("robot has no joint {name}")))?;
    q[model.idx_q[j]] = value;
    Ok(())
}

/// JVRC-1 standing: 1-DoF joints at 0 moved 5 % of their range inside their limits, knees bent (hip −0.3,
/// knee 0.6, ankle −0.3 rad), elbows bent 0.5 rad, soles on z = 0 centred on the origin.
fn robot_standing(model: &Model) -> Result<Vec<f64>, ScenarioError> {
    let mut q = vec![0.0; model.nq];
    neutral(model, &mut q)?;
    for j in 1..model.njoints {
        if let JointType::Revolute(_) | JointType::Prismatic(_) = model.joints[j] {
            let iq = model.idx_q[j];
            let (lo, up) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
            let m = 0.05 * (up - lo);
            q[iq] = 0.0f64.clamp(lo + m, up - m);
        }
    }
    for side in ["L", "R"] {
        set_joint(model, &mut q, &format!("{side}_HIP_P"), -0.3)?;
        set_joint(model, &mut q, &format!("{side}_KNEE"), 0.6)?;
        set_joint(model, &mut q, &format!("{side}_ANKLE_P"), -0.3)?;
        set_joint(model, &mut q, &format!("{side}_ELBOW_P"), -0.5)?;
    }
    let mut data = Data::new(model);
    let mut mid = Vec3::ZERO;
    for f in ROBOT_FEET {
        mid += placement(model, &mut data, &q, f)?.act_point(Vec3::new(0.0, 0.0, -SOLE_HALF.2)) * 0.5;
    }
    q[0] -= mid.x;
    q[1] -= mid.y;
    q[2] -= mid.z;
    Ok(q)
}

/// The ground projections (m) of the points of `soles` (frame name, surface in that frame) at `q`.
fn ground_corners(
    model: &Model,
    q: &[f64],
    soles: &[(&str, ContactSurface)],
) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q)?;
    update_frame_placements(model, &mut data);
    let mut out = Vec::new();
    for (frame, surface) in soles {
        let p = frame_placement(model, &data, frame_of(model, frame)?)?;
        out.extend(surface.points().iter().map(|c| {
            let w = p.act_point(*c);
            [w.x, w.y]
        }));
    }
    Ok(out)
}

/// The corners of the robot's two soles on the ground at `q` (m).
pub fn robot_sole_corners(model: &Model, q: &[f64]) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let sole = robot_sole()?;
    ground_corners(model, q, &ROBOT_FEET.map(|f| (f, sole.clone())))
}

/// The corners of the human's two soles on the ground at `q` (m).
pub fn human_sole_corners(m: &Models, q: &[f64]) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let mut soles = Vec::with_capacity(2);
    for f in HUMAN_SOLES {
        soles.push((f, human_sole(m, f)?));
    }
    ground_corners(&m.human, q, &soles)
}

fn robot_sole() -> Result<ContactSurface, ScenarioError> {
    Ok(ContactSurface::rectangle(
        SOLE_HALF.0,
        SOLE_HALF.1,
        Se3::from_translation(Vec3::new(0.0, 0.0, -SOLE_HALF.2)),
    )?)
}

fn human_sole(m: &Models, name: &str) -> Result<ContactSurface, ScenarioError> {
    let c = m
        .human_model
        .contact(name)
        .ok_or_else(|| ScenarioError::Setup(format!("human has no contact surface {name}")))?;
    Ok(ContactSurface::rectangle(
        c.half_extent_x,
        c.half_extent_y,
        Se3::IDENTITY,
    )?)
}

/// A grasp: three points around the frame origin in its x-y plane (a full wrench, 9 coefficients).
pub fn grip_surface() -> Result<ContactSurface, ScenarioError> {
    Ok(ContactSurface::from_points_in_link(
        Se3::IDENTITY,
        vec![
            Vec3::new(0.03, 0.0, 0.0),
            Vec3::new(-0.015, 0.026, 0.0),
            Vec3::new(-0.015, -0.026, 0.0),
        ],
    )?)
}

/// Task weights and gains of the scenarios.
#[derive(Clone, Copy, Debug)]
pub struct Tuning {
    /// Human tracking weight (posture and palms), orders of magnitude above the robot's.
    pub human_weight: f64,
    /// Robot CoM task weight.
    pub robot_com_weight: f64,
    /// Robot mirrored-hand weight.
    pub robot_hand_weight: f64,
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning {
            human_weight: 1e4,
            robot_com_weight: 1e3,
            robot_hand_weight: 1e2,
        }
    }
}

fn gains(k: f64) -> Result<Gains, ScenarioError> {
    Ok(Gains::critically_damped(k)?)
}

/// The robot's part: entity, feet, CoM (target = its standing CoM), CoM bound damper, posture, mirrored
/// hands, joint-limit dampers.
fn robot_part(b: ControllerBuilder, m: &Models, t: &Tuning) -> Result<ControllerBuilder, ScenarioError> {
    let c0 = center_of_mass(&m.robot, &mut Data::new(&m.robot), &m.q_robot, None, None)?;
    let mut b = b
        .entity(EntitySpec::robot(ROBOT, m.robot.clone()))
        .com_task("robot_com", ROBOT, c0, gains(20.0)?, t.robot_com_weight)
        .posture_task("robot_posture", ROBOT, m.q_robot.clone(), true, gains(10.0)?, 1.0)
        .joint_limit_dampers(ROBOT);
    for (i, f) in ROBOT_FEET.iter().enumerate() {
        b = b.environment_contact(EnvironmentContactSpec::new(
            ["robot_left_foot", "robot_right_foot"][i],
            ROBOT,
            *f,
            robot_sole()?,
            ContactKind::unilateral(MU, 4)?,
        ));
    }
    b = b.com_bound_damper(
        ROBOT,
        &["robot_left_foot", "robot_right_foot"],
        DamperParams {
            interaction: 0.04,
            security: 0.01,
            damping: 0.0,
            damping_offset: 0.05,
        },
    );
    for (i, palm) in ROBOT_PALMS.iter().enumerate() {
        b = b.task(TaskSpec::MirroredHand {
            name: ["robot_right_hand", "robot_left_hand"][i].to_string(),
            entity: ROBOT.into(),
            frame: palm.to_string(),
            position_only: true,
            gains: gains(50.0)?,
            weight: t.robot_hand_weight,
        });
        b = b.entity_contact(
            EntityContactSpec::new(
                ["robot_right_grip", "robot_left_grip"][i],
                ROBOT,
                *palm,
                POLE,
                POLE,
                grip_surface()?,
                ContactKind::bilateral(2000.0)?,
            )
            .initially_inactive(),
        );
    }
    Ok(b)
}

/// The human's tracking part (entity, soles, posture and palm tasks; its grips are added separately).
pub fn human_part(
    b: ControllerBuilder,
    m: &Models,
    q0: &[f64],
    t: &Tuning,
) -> Result<ControllerBuilder, ScenarioError> {
    let mut b = b.entity(EntitySpec::robot(HUMAN, m.human.clone())).posture_task(
        "human_posture",
        HUMAN,
        q0.to_vec(),
        false,
        gains(100.0)?,
        t.human_weight,
    );
    for (i, f) in HUMAN_SOLES.iter().enumerate() {
        b = b.environment_contact(EnvironmentContactSpec::new(
            ["human_right_foot", "human_left_foot"][i],
            HUMAN,
            *f,
            human_sole(m, f)?,
            ContactKind::unilateral(MU, 4)?,
        ));
    }
    for (i, palm) in HUMAN_PALMS.iter().enumerate() {
        b = b.task(TaskSpec::FramePose {
            name: ["human_right_hand", "human_left_hand"][i].to_string(),
            entity: HUMAN.into(),
            frame: palm.to_string(),
            target: Se3::IDENTITY,
            gains: gains(100.0)?,
            weight: t.human_weight,
        });
    }
    Ok(b)
}

/// The pole: an unactuated rigid body, moved by the hands holding it and gravity.
fn pole_part(b: ControllerBuilder, m: &Models) -> ControllerBuilder {
    b.entity(EntitySpec::object(POLE, m.pole.clone()))
}

fn human_grips(mut b: ControllerBuilder) -> Result<ControllerBuilder, ScenarioError> {
    for (i, palm) in HUMAN_PALMS.iter().enumerate() {
        b = b.entity_contact(EntityContactSpec::new(
            ["human_right_grip", "human_left_grip"][i],
            HUMAN,
            *palm,
            POLE,
            POLE,
            grip_surface()?,
            ContactKind::bilateral(2000.0)?,
        ));
    }
    Ok(b)
}

/// Robot geometries kept away from the human's: palms (spheres, 6 cm) and chest (a box on the waist-roll link,
/// 0.2 × 0.28 × 0.24 m; the URDF has only meshes), each against the human's torso (a capsule on T8, radius
/// 12 cm) and head (a sphere, 10 cm), with collision dampers switching on at 10 cm and holding 3 cm.
pub const COLLISION_DAMPER: DamperParams = DamperParams {
    interaction: 0.10,
    security: 0.03,
    damping: 0.0,
    damping_offset: 0.02,
};

fn collision_part(b: ControllerBuilder) -> Result<ControllerBuilder, ScenarioError> {
    let palm = Geometry::sphere(0.06, Se3::IDENTITY)?;
    let chest = Geometry::cuboid(
        Vec3::new(0.1, 0.14, 0.12),
        Se3::from_translation(Vec3::new(0.0, 0.0, 0.2)),
    )?;
    let torso = Geometry::capsule(
        Vec3::new(0.0, 0.0, -0.1),
        Vec3::new(0.0, 0.0, 0.15),
        0.12,
        Se3::IDENTITY,
    )?;
    let head = Geometry::sphere(0.1, Se3::from_translation(Vec3::new(0.0, 0.0, 0.1)))?;
    let mut b = b
        .collision_geometry(ROBOT, ROBOT_PALMS[0], "right_palm", palm.clone())
        .collision_geometry(ROBOT, ROBOT_PALMS[1], "left_palm", palm)
        .collision_geometry(ROBOT, "WAIST_R_S", "chest", chest)
        .collision_geometry(HUMAN, "T8", "torso", torso)
        .collision_geometry(HUMAN, "Head", "head", head);
    for r in ["right_palm", "left_palm", "chest"] {
        for h in ["torso", "head"] {
            b = b.collision_avoidance(format!("{r}_{h}"), (ROBOT, r), (HUMAN, h), COLLISION_DAMPER);
        }
    }
    Ok(b)
}

fn common(b: ControllerBuilder) -> ControllerBuilder {
    b.force_regularisation("forces", 1e-5)
        .contact_gains(ContactGains {
            stiffness: 100.0,
            damping: 20.0,
        })
}

/// The controller of `method` at time step `dt` (s), with the human starting at `q_human0`.
/// `human_grips_in_pole`: the human's palm positions in the pole frame (m), where the hand-target method
/// holds the pole.
pub fn controller_builder(
    m: &Models,
    method: Method,
    dt: f64,
    q_human0: &[f64],
    human_grips_in_pole: [Vec3; 2],
    t: &Tuning,
) -> Result<ControllerBuilder, ScenarioError> {
    let b = robot_part(ControllerBuilder::new(dt), m, t)?;
    let b = match method {
        Method::HandTarget => {
            // The human is only a hand target: the pole's grips on the human side are one contact of the
            // pole with a moving anchor (the reference palms), whose forces the QP picks freely.
            let b = pole_part(b, m);
            let mut points = Vec::new();
            for p in grip_surface()?.points() {
                for g in human_grips_in_pole {
                    points.push(*p + g);
                }
            }
            b.environment_contact(EnvironmentContactSpec::new(
                "human_hand_target",
                POLE,
                POLE,
                ContactSurface::from_points_in_link(Se3::IDENTITY, points)?,
                ContactKind::bilateral(2000.0)?,
            ))
        }
        Method::Single | Method::Cascaded => {
            let b = human_part(b, m, q_human0, t)?;
            let b = pole_part(b, m);
            let b = collision_part(human_grips(b)?)?;
            if method == Method::Cascaded {
                // The first stage tracks the mocap on the human holding the pole (kinematics only), so
                // that its palm accelerations keep the pole rigid.
                let stage = human_part(ControllerBuilder::new(dt).kinematic_only(), m, q_human0, t)?;
                let stage = human_grips(pole_part(stage, m))?.contact_gains(ContactGains {
                    stiffness: 100.0,
                    damping: 20.0,
                });
                b.cascade(HUMAN, stage)
            } else {
                b
            }
        }
    };
    Ok(common(b))
}
