//! The three-entity system of the scenarios: a humanoid robot (JVRC-1 by default, or any humanoid URDF with
//! its [`RobotProfile`]), the generated human, the pole; their contacts, tasks and the controller of each
//! reconstruction method.

use std::path::Path;
use std::sync::Arc;

use mrqp::{
    ComTask, ContactGains, ContactId, ContactSpec, ControllerBuilder, DamperParams, EntityId, EntitySpec,
    FramePoseTask, Gains, Geometry, MirroredHandTask, PostureTask, TaskId, TaskSpec,
};
use mrqp_contact::{ContactKind, ContactSurface};
use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_dynamics::{
    Data, FrameSpec, InertialSpec, JointType, Model, ModelSpec, RootJoint, center_of_mass,
    forward_kinematics, frame_placement, neutral, update_frame_placements,
};

use super::ScenarioError;
use super::robot::RobotProfile;

/// JVRC-1's entity name, its URDF's `<robot name>` (the default robot's; another robot's entity is named
/// after its profile, [`Models::profile`]).
pub const ROBOT: &str = "jvrc1";
/// The human entity.
pub const HUMAN: &str = "human";
/// The pole entity.
pub const POLE: &str = "pole";
/// JVRC-1's ankle frames (left, right).
pub const ROBOT_FEET: [&str; 2] = ["L_ANKLE_P_S", "R_ANKLE_P_S"];
/// JVRC-1's palm frames added to its model (right, left), 9 cm below the wrist (the built-in profiles name
/// their palms so; a scenario file's profile may name them otherwise).
pub const ROBOT_PALMS: [&str; 2] = ["r_palm", "l_palm"];
/// The human's palm frames (right, left).
pub const HUMAN_PALMS: [&str; 2] = ["RightPalm", "LeftPalm"];
/// The human's sole frames (right, left).
pub const HUMAN_SOLES: [&str; 2] = ["RightSole", "LeftSole"];
/// Friction coefficient of the feet.
pub const MU: f64 = 0.7;
/// Centre of JVRC-1's sole rectangle in its ankle frame (`L_ANKLE_P_S`, `R_ANKLE_P_S`; m): the sole plane is
/// the ankle frame's x-y plane moved to this point (no rotation). See [`jvrc1_sole`].
pub const JVRC1_SOLE_CENTRE: [f64; 3] = [0.030310330912470818, -0.001216750591993332, -0.10773589462041855];
/// Half sizes of JVRC-1's sole rectangle along the ankle frame's x and y axes (m): 0.2 m × 0.08 m.
/// See [`jvrc1_sole`].
pub const JVRC1_SOLE_HALF: [f64; 2] = [0.1, 0.04];

/// JVRC-1's sole for the ankle frame `ankle_frame` (one of [`ROBOT_FEET`]): the centre of its rectangle in
/// that frame (m) and its half sizes along the frame's x and y axes (m); `None` for another frame.
///
/// The one foot geometry of the scenarios: the controller's foot contact surfaces (the rectangle's four
/// corners), the support polygons of the CoM bound damper and of the metrics, and the standing
/// configuration (sole planes on z = 0) all come from it, and so should any simulator model of the feet.
///
/// **Source.** mc_rtc's JVRC-1 surfaces, mc_rtc_data `jvrc_description/rsdf/jvrc1/R_ANKLE_P_S.rsdf` and
/// `L_ANKLE_P_S.rsdf` (planar surfaces `RightFoot`, `LeftFoot`): origin
/// `(0.030310330912470818, −0.001216750591993332, −0.10773589462041855)` in the ankle link frame, no
/// rotation, corners `(±0.1, ±0.04)`.
///
/// **Left foot: not mirrored.** Both files give the same origin, y = −0.0012 included, and the meshes
/// agree with that: `L_ANKLE_P_S.dae` and `R_ANKLE_P_S.dae` of `jvrc_description` 1.1.1 have the same
/// footprint in the link frame, x ∈ [−0.0614, 0.1374], |y| ≤ 0.0420 (symmetric about y = 0 to 1e-7),
/// bottom face at z = −0.10774. Nothing singles out either sign of the 1.2 mm offset, so the source's value
/// is kept for both feet (the rectangle, y ∈ [−0.0412, 0.0388], is inside the footprint either way). Along
/// x the rectangle, [−0.0697, 0.1303], overhangs the mesh's heel by 8 mm and stops 7 mm short of its toe.
pub fn jvrc1_sole(ankle_frame: &str) -> Option<(Vec3, [f64; 2])> {
    ROBOT_FEET.contains(&ankle_frame).then(|| {
        let [x, y, z] = JVRC1_SOLE_CENTRE;
        (Vec3::new(x, y, z), JVRC1_SOLE_HALF)
    })
}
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
    /// What the scenarios know of the robot (the run's [`super::RunOptions::robot`]).
    pub profile: RobotProfile,
    /// The robot with its palm frames.
    pub robot: Arc<Model>,
    /// The generated human.
    pub human: Arc<Model>,
    /// The human's description (contact surfaces).
    pub human_model: mrqp_human::HumanModel,
    /// The pole.
    pub pole: Arc<Model>,
    /// The robot standing (bent knees, arms down), soles on z = 0 around the origin, facing +x.
    pub q_robot: Vec<f64>,
}

/// The contact surfaces of these models, the ones the scenarios' controllers use (for controllers of the
/// same system built otherwise, e.g. in tests and benchmarks).
impl Models {
    /// The robot's sole on `ankle_frame` (one of its profile's feet): the four corners of its rectangle.
    pub fn robot_sole(&self, ankle_frame: &str) -> Result<ContactSurface, ScenarioError> {
        robot_sole(&self.profile, ankle_frame)
    }

    /// The human's sole `name` (one of [`HUMAN_SOLES`]): the rectangle of its contact surface.
    pub fn human_sole(&self, name: &str) -> Result<ContactSurface, ScenarioError> {
        human_sole(self, name)
    }

    /// The grasp of every grip on the pole ([`grip_surface`]).
    pub fn grip_surface(&self) -> Result<ContactSurface, ScenarioError> {
        grip_surface()
    }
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

/// Loads the robot (`urdf`: its URDF, e.g. from the model cache) with its `profile` (palm frames added,
/// standing configuration) and builds the human and the pole. Error: the profile is another robot's (its
/// [`RobotProfile::name`] is not the URDF's `<robot name>`), or it names a frame, link or joint the URDF lacks.
pub fn load_models(
    urdf: &Path,
    profile: &RobotProfile,
    human_model: mrqp_human::HumanModel,
) -> Result<Models, ScenarioError> {
    let mut spec = mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer)
        .map_err(|e| ScenarioError::Setup(format!("robot model: {e}")))?
        .spec;
    if profile.name != spec.name {
        return Err(ScenarioError::Setup(format!(
            "robot model {}: its `<robot name>` is `{}` but the run's profile is {}'s (`{}`); give the run \
             that robot's profile (RobotProfile::builtin(\"{}\") for a built-in one: {}; else a scenario \
             file's [robot.profile] table)",
            urdf.display(),
            spec.name,
            profile.title,
            profile.name,
            spec.name,
            RobotProfile::known()
        )));
    }
    profile.check_against(&spec).map_err(|e| {
        ScenarioError::Setup(format!(
            "robot model {}: profile of {}: {e}",
            urdf.display(),
            profile.title
        ))
    })?;
    let profile = profile.clone();
    for palm in &profile.palms {
        let [x, y, z] = palm.offset;
        spec.frames.push(FrameSpec {
            name: palm.name.clone(),
            link: palm.link.clone(),
            link_from_frame: Se3::from_translation(Vec3::new(x, y, z)),
        });
    }
    let robot = Arc::new(Model::compile(&spec)?);
    let human = Arc::new(Model::compile(&human_model.spec)?);
    let pole_spec = ModelSpec::rigid_body(POLE, POLE, InertialSpec::solid_cylinder_y(POLE_MASS, 0.015, 1.0));
    let pole = Arc::new(Model::compile(&pole_spec)?);
    let q_robot = robot_standing(&robot, &profile)?;
    Ok(Models {
        profile,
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

/// The robot standing ([`super::robot::StandingRecipe`]; for JVRC-1: 1-DoF joints at 0 moved 5 % of their
/// range inside their limits, knees bent (knee 0.6 rad, hip pitch −0.3 − δ, ankle pitch −0.3 + δ), elbows bent
/// 0.5 rad); the base is then moved so that the midpoint of the two sole centres is the origin. The leg pitch angles sum to zero, so the
/// soles are parallel to the upright pelvis and both sole planes are z = 0.
///
/// `δ` (rad) puts the CoM's ground projection above that midpoint along x, the support polygon's centre
/// (the sole rectangles are 3 cm ahead of the ankles; `δ = 0` would leave the CoM about 3 cm behind it): the
/// robot's CoM target starts at this CoM and moves with the hands' moment about the support centre (see
/// the run's module docs), which assumes the standing CoM above that centre. Along y the CoM stays on the
/// robot's sagittal plane, 1.2 mm from the soles' midpoint (the sole centres' common y offset).
fn robot_standing(model: &Model, profile: &RobotProfile) -> Result<Vec<f64>, ScenarioError> {
    let recipe = &profile.standing;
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
    for side in 0..2 {
        set_joint(model, &mut q, &recipe.knees[side], recipe.knee_rad)?;
        set_joint(model, &mut q, &recipe.elbows[side], recipe.elbow_rad)?;
    }
    let mut data = Data::new(model);
    // The soles' midpoint (world) with the legs at δ, and the CoM's x offset from it.
    let mut legs = |q: &mut [f64], delta: f64| -> Result<(Vec3, f64), ScenarioError> {
        let half = 0.5 * recipe.knee_rad;
        for side in 0..2 {
            set_joint(model, q, &recipe.hip_pitches[side], -half - delta)?;
            set_joint(model, q, &recipe.ankle_pitches[side], -half + delta)?;
        }
        let mut mid = Vec3::ZERO;
        for f in &profile.feet {
            let (centre, _) = sole_of(profile, f)?;
            mid += placement(model, &mut data, q, f)?.act_point(centre) * 0.5;
        }
        let com = center_of_mass(model, &mut data, q, None, None)?;
        Ok((mid, com.x - mid.x))
    };
    // Secant iterations on δ (the offset is smooth and nearly linear in δ: 3 to 4 iterations).
    let (mut d0, mut d1) = (0.0, 0.02);
    let (mut e0, mut e1) = (legs(&mut q, d0)?.1, legs(&mut q, d1)?.1);
    for _ in 0..30 {
        if e1.abs() < 1e-12 || e1 == e0 {
            break;
        }
        let d2 = d1 - e1 * (d1 - d0) / (e1 - e0);
        (d0, e0) = (d1, e1);
        d1 = d2;
        e1 = legs(&mut q, d1)?.1;
    }
    if !(e1.abs() < 1e-9 && d1.abs() < 0.3) {
        return Err(ScenarioError::Setup(format!(
            "{} standing: no leg pitch puts the CoM above the soles (offset {e1} m at δ = {d1} rad)",
            profile.title
        )));
    }
    let (mid, _) = legs(&mut q, d1)?;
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
pub fn robot_sole_corners(m: &Models, q: &[f64]) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let mut soles = Vec::with_capacity(2);
    for f in &m.profile.feet {
        soles.push((f.as_str(), robot_sole(&m.profile, f)?));
    }
    ground_corners(&m.robot, q, &soles)
}

/// The corners of the human's two soles on the ground at `q` (m).
pub fn human_sole_corners(m: &Models, q: &[f64]) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let mut soles = Vec::with_capacity(2);
    for f in HUMAN_SOLES {
        soles.push((f, human_sole(m, f)?));
    }
    ground_corners(&m.human, q, &soles)
}

fn sole_of(profile: &RobotProfile, ankle_frame: &str) -> Result<(Vec3, [f64; 2]), ScenarioError> {
    profile
        .sole(ankle_frame)
        .ok_or_else(|| ScenarioError::Setup(format!("{} has no sole on {ankle_frame}", profile.title)))
}

/// The contact surface of the sole of `ankle_frame`: the four corners of its rectangle.
fn robot_sole(profile: &RobotProfile, ankle_frame: &str) -> Result<ContactSurface, ScenarioError> {
    let (centre, [hx, hy]) = sole_of(profile, ankle_frame)?;
    Ok(ContactSurface::rectangle(hx, hy, Se3::from_translation(centre))?)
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

/// Task weights and gains of the scenarios (the `[tasks]` and `[contacts]` tables of a scenario file).
/// Gains are critically damped from their stiffness: `K_d = 2 √K_p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tuning {
    /// Human tracking weight (posture and palms), orders of magnitude above the robot's.
    pub human_weight: f64,
    /// Human tracking stiffness `K_p` (1/s²), posture and palms.
    pub human_stiffness: f64,
    /// Robot CoM task weight.
    pub robot_com_weight: f64,
    /// Robot CoM task stiffness `K_p` (1/s²).
    pub robot_com_stiffness: f64,
    /// Robot posture task weight.
    pub robot_posture_weight: f64,
    /// Robot posture task stiffness `K_p` (1/s²).
    pub robot_posture_stiffness: f64,
    /// Robot mirrored-hand weight.
    pub robot_hand_weight: f64,
    /// Robot mirrored-hand stiffness `K_p` (1/s²).
    pub robot_hand_stiffness: f64,
    /// Weight `w_f` of the force regularisation `w_f ‖λ‖²` over every contact's coefficients (1/N²).
    pub force_regularisation: f64,
    /// Time constant `τ` (s) within which the grasp forces (the robot's and the human's grips on the pole, or
    /// the hand target's) move to a new load sharing; 0 for none (each tick's forces chosen afresh). See
    /// `GRASP_CONTACTS` and [`mrqp::TaskSpec::force_rate`].
    pub grasp_force_time_constant_s: f64,
    /// Contact rows' stiffness `K_p` (1/s²) and damping `K_d` (1/s) in the kinematic runs (under physics
    /// `K_p = 0` and `K_d` is `PHYSICS_CONTACT_DAMPING`).
    pub contact_gains: ContactGains,
    /// The feet's (robot's and human's) friction cones: linearised (the paper's) or exact.
    pub friction: Friction,
}

/// How the feet's Coulomb friction `‖f_t‖ ≤ μ f_n` (μ = [`MU`]) enters the QP: scenario files' `[contacts]
/// friction = "linearised" | "exact"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Friction {
    /// The inscribed four-sided pyramid per sole corner (`ContactKind::unilateral(MU, 4)`), as in the paper.
    #[default]
    Linearised,
    /// The exact cone per sole corner (`ContactKind::unilateral_soc(MU)`), solved by the active set through
    /// refined cuts (the controller's `ExactConeSettings`, ADR 0022).
    Exact,
}

impl Friction {
    /// The feet's contact kind.
    pub fn foot_kind(self) -> Result<ContactKind, ScenarioError> {
        Ok(match self {
            Friction::Linearised => ContactKind::unilateral(MU, 4)?,
            Friction::Exact => ContactKind::unilateral_soc(MU)?,
        })
    }
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning {
            human_weight: 1e4,
            human_stiffness: 100.0,
            robot_com_weight: 1e3,
            robot_com_stiffness: 20.0,
            robot_posture_weight: 1.0,
            robot_posture_stiffness: 10.0,
            robot_hand_weight: 1e2,
            robot_hand_stiffness: 50.0,
            force_regularisation: FORCE_REGULARISATION,
            grasp_force_time_constant_s: GRASP_FORCE_TIME_CONSTANT_S,
            friction: Friction::Linearised,
            contact_gains: CONTACT_GAINS,
        }
    }
}

fn gains(k: f64) -> Result<Gains, ScenarioError> {
    Ok(Gains::critically_damped(k)?)
}

/// The handles of the human's tracking tasks in one controller (the MRQP, or a cascade's first stage).
#[derive(Clone, Copy, Debug)]
pub struct HumanTasks {
    /// The human entity.
    pub entity: EntityId,
    /// The whole-body posture task (mocap joint angles).
    pub posture: TaskId<PostureTask>,
    /// The palm pose tasks (right, left).
    pub palms: [TaskId<FramePoseTask>; 2],
}

/// The handles the scenario runner drives each tick, from [`controller_builder`].
#[derive(Clone, Copy, Debug)]
pub struct SystemHandles {
    /// The robot.
    pub robot: EntityId,
    /// The pole.
    pub pole: EntityId,
    /// The robot's CoM task (its target moves with the hands' moment).
    pub robot_com: TaskId<ComTask>,
    /// The robot's mirrored hands (right, left).
    pub robot_hands: [TaskId<MirroredHandTask>; 2],
    /// The robot's grips on the pole (right, left), made at the grasp.
    pub robot_grips: [ContactId; 2],
    /// The human's tasks (single and cascaded methods).
    pub human: Option<HumanTasks>,
    /// The human's tasks in the cascade's first stage.
    pub stage_human: Option<HumanTasks>,
    /// The hand-target comparison's contact of the pole with the reference palms.
    pub hand_target: Option<ContactId>,
}

/// The robot's part: feet, CoM (target = its standing CoM), CoM bound damper, posture, mirrored hands and
/// grips on the pole (inactive until the grasp), joint-limit dampers. Returns (CoM, hands, grips).
#[allow(clippy::type_complexity)]
fn robot_part(
    b: &mut ControllerBuilder,
    robot: EntityId,
    pole: EntityId,
    m: &Models,
    t: &Tuning,
) -> Result<(TaskId<ComTask>, [TaskId<MirroredHandTask>; 2], [ContactId; 2]), ScenarioError> {
    let c0 = center_of_mass(&m.robot, &mut Data::new(&m.robot), &m.q_robot, None, None)?;
    let com = b.add_task(TaskSpec::com(
        "robot_com",
        robot,
        c0,
        gains(t.robot_com_stiffness)?,
        t.robot_com_weight,
    ));
    let q0 = m.q_robot.clone();
    b.add_task(TaskSpec::posture(
        "robot_posture",
        robot,
        q0,
        true,
        gains(t.robot_posture_stiffness)?,
        t.robot_posture_weight,
    ));
    b.add_joint_limit_dampers(robot);
    let mut feet = Vec::with_capacity(2);
    for (f, name) in m.profile.feet.iter().zip(["robot_left_foot", "robot_right_foot"]) {
        let kind = t.friction.foot_kind()?;
        feet.push(b.add_contact(ContactSpec::with_environment(
            name,
            robot,
            f.as_str(),
            robot_sole(&m.profile, f)?,
            kind,
        )));
    }
    let params = DamperParams {
        interaction: 0.04,
        security: 0.01,
        damping: 0.0,
        damping_offset: 0.05,
    };
    b.add_com_bound_damper(robot, &feet, params);
    let (mut hands, mut grips) = (Vec::with_capacity(2), Vec::with_capacity(2));
    let names = [
        ("robot_right_hand", "robot_right_grip"),
        ("robot_left_hand", "robot_left_grip"),
    ];
    for (palm, (hand, grip)) in m.profile.palm_frames().iter().zip(names) {
        let task = TaskSpec::mirrored_hand(
            hand,
            robot,
            *palm,
            true,
            gains(t.robot_hand_stiffness)?,
            t.robot_hand_weight,
        );
        hands.push(b.add_task(task));
        let kind = ContactKind::bilateral(2000.0)?;
        let contact = ContactSpec::between(grip, (robot, palm), (pole, POLE), grip_surface()?, kind);
        grips.push(b.add_contact(contact.initially_inactive()));
    }
    Ok((com, [hands[0], hands[1]], [grips[0], grips[1]]))
}

/// The human's tracking part (entity, soles, posture and palm tasks; its grips are added separately).
pub fn human_part(
    b: &mut ControllerBuilder,
    human: EntityId,
    m: &Models,
    q0: &[f64],
    t: &Tuning,
) -> Result<HumanTasks, ScenarioError> {
    let posture = TaskSpec::posture(
        "human_posture",
        human,
        q0.to_vec(),
        false,
        gains(t.human_stiffness)?,
        t.human_weight,
    );
    let posture = b.add_task(posture);
    for (f, name) in HUMAN_SOLES.iter().zip(["human_right_foot", "human_left_foot"]) {
        let kind = t.friction.foot_kind()?;
        b.add_contact(ContactSpec::with_environment(
            name,
            human,
            *f,
            human_sole(m, f)?,
            kind,
        ));
    }
    let mut palms = Vec::with_capacity(2);
    for (palm, name) in HUMAN_PALMS.iter().zip(["human_right_hand", "human_left_hand"]) {
        let task = TaskSpec::frame_pose(
            name,
            human,
            *palm,
            Se3::IDENTITY,
            gains(t.human_stiffness)?,
            t.human_weight,
        );
        palms.push(b.add_task(task));
    }
    Ok(HumanTasks {
        entity: human,
        posture,
        palms: [palms[0], palms[1]],
    })
}

/// The entities: the robot, the human (with `human`) and the pole, an unactuated rigid body moved by the
/// hands holding it and gravity. The order is the controller's (and the log's).
fn entities(b: &mut ControllerBuilder, m: &Models, human: bool) -> (EntityId, Option<EntityId>, EntityId) {
    let robot = b.add_entity(EntitySpec::robot(&m.profile.name, m.robot.clone()));
    let human = human.then(|| b.add_entity(EntitySpec::robot(HUMAN, m.human.clone())));
    let pole = b.add_entity(EntitySpec::object(POLE, m.pole.clone()));
    (robot, human, pole)
}

/// The human's grips on the pole (right, left), held from the start.
fn human_grips(
    b: &mut ControllerBuilder,
    human: EntityId,
    pole: EntityId,
) -> Result<[ContactId; 2], ScenarioError> {
    let mut ids = Vec::with_capacity(2);
    for (palm, name) in HUMAN_PALMS.iter().zip(["human_right_grip", "human_left_grip"]) {
        let kind = ContactKind::bilateral(2000.0)?;
        ids.push(b.add_contact(ContactSpec::between(
            name,
            (human, *palm),
            (pole, POLE),
            grip_surface()?,
            kind,
        )));
    }
    Ok([ids[0], ids[1]])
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

/// One collision geometry of the scenarios (see [`COLLISION_DAMPER`]): on the robot or on the human, the frame
/// that carries it, its name.
#[derive(Clone, Debug)]
pub struct CollisionPart {
    /// On the robot (`true`) or on the human.
    pub on_robot: bool,
    /// The frame of the entity's model that carries it.
    pub frame: String,
    /// Its name (`right_palm`, ..., `head`).
    pub name: &'static str,
    /// The shape and its placement in `frame`.
    pub geometry: Geometry,
}

/// The robot's collision geometries (palms, chest) and the human's (torso, head), for the profile's robot:
/// the controller keeps every robot part away from every human part; the replay draws them.
pub fn collision_parts(profile: &RobotProfile) -> Result<Vec<CollisionPart>, ScenarioError> {
    let palm = Geometry::sphere(0.06, Se3::IDENTITY)?;
    let ([hx, hy, hz], [cx, cy, cz]) = (profile.chest_half, profile.chest_centre);
    let chest = Geometry::cuboid(
        Vec3::new(hx, hy, hz),
        Se3::from_translation(Vec3::new(cx, cy, cz)),
    )?;
    let palms = profile.palm_frames();
    let torso = Geometry::capsule(
        Vec3::new(0.0, 0.0, -0.1),
        Vec3::new(0.0, 0.0, 0.15),
        0.12,
        Se3::IDENTITY,
    )?;
    let head = Geometry::sphere(0.1, Se3::from_translation(Vec3::new(0.0, 0.0, 0.1)))?;
    let part = |on_robot, frame: &str, name, geometry| CollisionPart {
        on_robot,
        frame: frame.to_string(),
        name,
        geometry,
    };
    Ok(vec![
        part(true, palms[0], "right_palm", palm.clone()),
        part(true, palms[1], "left_palm", palm),
        part(true, &profile.chest_link, "chest", chest),
        part(false, "T8", "torso", torso),
        part(false, "Head", "head", head),
    ])
}

fn collision_part(
    b: &mut ControllerBuilder,
    robot: EntityId,
    human: EntityId,
    profile: &RobotProfile,
) -> Result<(), ScenarioError> {
    let mut robot_parts = Vec::new();
    let mut human_parts = Vec::new();
    for p in collision_parts(profile)? {
        if p.on_robot {
            robot_parts.push((
                p.name,
                b.add_collision_geometry(robot, &p.frame, p.name, p.geometry),
            ));
        } else {
            human_parts.push((
                p.name,
                b.add_collision_geometry(human, &p.frame, p.name, p.geometry),
            ));
        }
    }
    for (r, gr) in &robot_parts {
        for (h, gh) in &human_parts {
            b.add_collision_avoidance(format!("{r}_{h}"), *gr, *gh, COLLISION_DAMPER);
        }
    }
    Ok(())
}

/// Weight `w_f` of the force regularisation `w_f ‖λ‖²` over every contact's coefficients (1/N²).
pub const FORCE_REGULARISATION: f64 = 1e-5;

/// The grasps: every contact through which an entity holds the pole (the hand-target comparison's
/// `human_hand_target` stands for the human's two hands). Their force changes are regularised
/// ([`Tuning::grasp_force_time_constant_s`]).
pub const GRASP_CONTACTS: [&str; 5] = [
    "robot_right_grip",
    "robot_left_grip",
    "human_right_grip",
    "human_left_grip",
    "human_hand_target",
];

/// Default of [`Tuning::grasp_force_time_constant_s`] (s).
///
/// Without it, how the pole's load and each entity's own momentum changes are shared between feet and
/// hands is decided afresh every tick by the nearly flat force regularisation, and the hands, on long
/// lever arms, are a cheap way to pass a moment: in pole-placement at 200 Hz the robot's grip forces jump by
/// up to 21 N in one tick where the human's reference has a kink (the take's elbows at 2.18 s and 5.60 s,
/// tens of rad/s² within a frame) and by 5 N where a shoulder reaches its joint-limit damper, against a
/// median change of 0.03 N. With the force-rate term `w ‖λ − λ⁻‖²`, `w = w_f τ/Δt`, such a change goes to
/// the feet, and the grasp forces move to a new sharing within this time constant, at any control rate. One
/// second is the time scale of the scenarios' motion phases (the take's minimum-jerk blends last 1 to 2.5
/// s): the sharing follows each phase, and what the dynamics impose (the pole's weight and acceleration,
/// the pull that keeps the human up) is never delayed.
pub const GRASP_FORCE_TIME_CONSTANT_S: f64 = 1.0;

/// The force regularisation, the contact gains and the grasps' force-rate regularisation (`grasps`: the
/// contacts of [`GRASP_CONTACTS`] this controller has).
fn common(b: &mut ControllerBuilder, grasps: &[ContactId], dt: f64, t: &Tuning) -> Result<(), ScenarioError> {
    let tau = t.grasp_force_time_constant_s;
    if !(tau.is_finite() && tau >= 0.0) {
        return Err(ScenarioError::Setup(format!(
            "grasp force time constant {tau} s: give a finite value >= 0 (0 for none)"
        )));
    }
    b.add_task(TaskSpec::force_regularisation("forces", t.force_regularisation));
    b.contact_gains(t.contact_gains);
    if tau > 0.0 {
        let w = t.force_regularisation * tau / dt;
        b.add_task(TaskSpec::force_rate("grasp_force_rate", grasps, w));
    }
    Ok(())
}

/// Gains of the contacts' kinematic rows in the kinematic runs (`K_p` 1/s², `K_d` 1/s).
const CONTACT_GAINS: ContactGains = ContactGains {
    stiffness: 100.0,
    damping: 20.0,
};

/// The controller of `method` at time step `dt` (s), with the human starting at `q_human0`, and the
/// handles the runner drives. `human_grips_in_pole`: the human's palm positions in the pole frame (m),
/// where the hand-target method holds the pole.
pub fn controller_builder(
    m: &Models,
    method: Method,
    dt: f64,
    q_human0: &[f64],
    human_grips_in_pole: [Vec3; 2],
    t: &Tuning,
) -> Result<(ControllerBuilder, SystemHandles), ScenarioError> {
    let mut b = ControllerBuilder::new(dt);
    let (robot, human, pole) = entities(&mut b, m, method != Method::HandTarget);
    let (robot_com, robot_hands, robot_grips) = robot_part(&mut b, robot, pole, m, t)?;
    let (human, stage_human, hand_target, grasps) = match human {
        None => {
            // The human is only a hand target: the pole's grips on the human side are one contact of the
            // pole with a moving anchor (the reference palms), whose forces the QP picks freely.
            let mut points = Vec::new();
            for p in grip_surface()?.points() {
                for g in human_grips_in_pole {
                    points.push(*p + g);
                }
            }
            let surface = ContactSurface::from_points_in_link(Se3::IDENTITY, points)?;
            let kind = ContactKind::bilateral(2000.0)?;
            let contact = ContactSpec::with_environment("human_hand_target", pole, POLE, surface, kind);
            let target = b.add_contact(contact);
            (
                None,
                None,
                Some(target),
                vec![robot_grips[0], robot_grips[1], target],
            )
        }
        Some(human) => {
            let tasks = human_part(&mut b, human, m, q_human0, t)?;
            let held = human_grips(&mut b, human, pole)?;
            collision_part(&mut b, robot, human, &m.profile)?;
            let stage_human = if method == Method::Cascaded {
                // The first stage tracks the mocap on the human holding the pole (kinematics only), so
                // that its palm accelerations keep the pole rigid.
                let mut stage = ControllerBuilder::new(dt);
                stage.kinematic_only();
                let stage_human = stage.add_entity(EntitySpec::robot(HUMAN, m.human.clone()));
                let stage_tasks = human_part(&mut stage, stage_human, m, q_human0, t)?;
                let stage_pole = stage.add_entity(EntitySpec::object(POLE, m.pole.clone()));
                human_grips(&mut stage, stage_human, stage_pole)?;
                stage.contact_gains(t.contact_gains);
                b.cascade(human, stage);
                Some(stage_tasks)
            } else {
                None
            };
            let grasps = vec![robot_grips[0], robot_grips[1], held[0], held[1]];
            (Some(tasks), stage_human, None, grasps)
        }
    };
    common(&mut b, &grasps, dt, t)?;
    let handles = SystemHandles {
        robot,
        pole,
        robot_com,
        robot_hands,
        robot_grips,
        human,
        stage_human,
        hand_target,
    };
    Ok((b, handles))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;

    #[test]
    fn jvrc1_sole_is_mc_rtc_s_and_only_on_the_ankles() {
        for f in ROBOT_FEET {
            let (c, half) = jvrc1_sole(f).unwrap();
            assert_eq!([c.x, c.y, c.z], JVRC1_SOLE_CENTRE);
            assert_eq!(half, [0.1, 0.04]);
        }
        assert!(jvrc1_sole("r_palm").is_none());
    }

    /// The standing configuration puts every sole corner on z = 0, centres the soles on the origin and the
    /// CoM above them.
    #[test]
    fn standing_soles_are_on_the_ground_around_the_origin() {
        let urdf = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
        let human = mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 70.0, mrqp_human::Sex::Male))
            .unwrap();
        let m = load_models(&urdf, &RobotProfile::jvrc1(), human).unwrap();
        let mut data = Data::new(&m.robot);
        let mut mid = Vec3::ZERO;
        for f in ROBOT_FEET {
            let p = placement(&m.robot, &mut data, &m.q_robot, f).unwrap();
            for c in robot_sole(&m.profile, f).unwrap().points() {
                let w = p.act_point(*c);
                assert!(w.z.abs() < 1e-12, "{f}: corner at z = {:e}", w.z);
            }
            mid += p.act_point(jvrc1_sole(f).unwrap().0) * 0.5;
        }
        assert!(mid.norm() < 1e-12, "sole centres' midpoint {mid:?}");
        let com = center_of_mass(&m.robot, &mut data, &m.q_robot, None, None).unwrap();
        assert!(com.x.abs() < 1e-9 && com.y.abs() < 2e-3, "standing CoM {com:?}");
        let corners = robot_sole_corners(&m, &m.q_robot).unwrap();
        let xs = corners.iter().map(|c| c[0]);
        let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        assert!(
            (lo + 0.1).abs() < 1e-9 && (hi - 0.1).abs() < 1e-9,
            "support x [{lo}, {hi}]"
        );
    }
}
