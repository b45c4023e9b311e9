//! The scenarios under a physics engine: the world they describe (robot, human, pole, soles, grasps), how
//! each entity is driven, and what is measured each tick.
//!
//! The engine itself is injected ([`Physics::engine`], e.g. `mrqp_mujoco::MujocoSim`), so that this crate
//! stays independent of any engine. Every tick the controller reads the state of every entity back from the
//! engine; nothing of the kinematic integrator is in the loop.
//!
//! **Drives.**
//! - Robot, [`ControlMode::Position`] (the paper's): joint PD at the physics rate toward the controller's
//!   integrated accelerations, mc_mujoco's JVRC-1 gains, no feed-forward.
//! - Robot, [`ControlMode::Torque`]: the controller's joint torques plus the same PD at
//!   [`TORQUE_MODE_PD_SCALE`] of the gains (it only absorbs what the controller's model misses: armature,
//!   joint damping, the soft contacts).
//! - Robot, [`RobotPolicy::HoldPosture`] (a negative control): PD toward its initial posture with MuJoCo's
//!   own gravity compensation, whatever the controller says.
//! - Human, [`HumanDrive::Torque`]: the controller's reconstructed human torques (a simulated person who
//!   follows the recording) plus a weak PD toward the integrated reference, [`HUMAN_PD`] on every joint
//!   (a stabiliser: 30 N·m/rad is 5 % of the gravitational stiffness `m g h ≈ 600 N·m/rad` of a 70 kg
//!   person about the ankles, so it cannot hold the person up by itself), and [`HUMAN_ARMATURE`] on every
//!   joint so that the light distal segments stay stable at a 1 ms step.
//! - Human, [`HumanDrive::Kinematic`]: the recording imposed (the hand-target comparison always uses it:
//!   its controller has no human entity).
//! - Pole: passive, held by welds (the human's from the start, the robot's from the grasp event).

use std::sync::Arc;

use mrqp_dynamics::Model;
use mrqp_dynamics::spatial::{Quat, Se3};
use mrqp_sim::{
    Drive, EntityState, Feedforward, Measurements, PdGains, ReferenceSource, SimError, Simulator, SoleSpec,
    Weld, World, WorldEntity,
};

use super::ScenarioError;
use super::system::{HUMAN, HUMAN_PALMS, HUMAN_SOLES, MU, Models, POLE};

/// Builds a physics engine for a world.
pub type EngineFactory = Arc<dyn Fn(&World) -> Result<Box<dyn Simulator>, SimError> + Send + Sync>;

/// Per-joint gains `(k_p, k_d)` by joint name (`None`: unknown joint).
pub type GainsByJoint = Arc<dyn Fn(&str) -> Option<(f64, f64)> + Send + Sync>;
/// A per-joint number by joint name (`None`: unknown joint).
pub type ValueByJoint = Arc<dyn Fn(&str) -> Option<f64> + Send + Sync>;

/// Per-joint data of the robot the engine needs beyond its model: `(k_p, k_d)` of position control and the
/// armature, by joint name; and the joint damping.
#[derive(Clone)]
pub struct RobotActuation {
    /// `(k_p, k_d)` (N·m/rad, N·m·s/rad) of a joint, by name.
    pub gains: GainsByJoint,
    /// Armature (kg·m²) of a joint, by name.
    pub armature: ValueByJoint,
    /// Viscous damping of every joint (N·m·s/rad).
    pub damping: f64,
}

/// How the robot's joints follow the controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlMode {
    /// Joint PD toward the integrated accelerations (the paper's joint position control).
    Position,
    /// The controller's torques plus a weaker PD.
    Torque,
}

impl ControlMode {
    /// `"position"` or `"torque"`.
    pub fn name(self) -> &'static str {
        match self {
            ControlMode::Position => "position",
            ControlMode::Torque => "torque",
        }
    }
}

/// How the simulated human moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HumanDrive {
    /// By the controller's reconstructed human torques (plus a weak PD).
    Torque,
    /// By the recording, imposed.
    Kinematic,
}

impl HumanDrive {
    /// `"torque"` or `"kinematic"`.
    pub fn name(self) -> &'static str {
        match self {
            HumanDrive::Torque => "torque",
            HumanDrive::Kinematic => "kinematic",
        }
    }
}

/// Whether the robot obeys the controller (the experiment) or holds its first posture (a negative control).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotPolicy {
    /// The controller drives the robot.
    Controlled,
    /// PD toward the initial posture with gravity compensation; the controller's robot commands are ignored.
    HoldPosture,
}

/// A physics engine and how the scenario uses it.
#[derive(Clone)]
pub struct Physics {
    /// Engine name (for the summary, e.g. `"mujoco 3.17.0"`).
    pub name: String,
    /// Builds the engine.
    pub engine: EngineFactory,
    /// The robot's actuation data.
    pub robot: RobotActuation,
    /// Robot control mode.
    pub control: ControlMode,
    /// Human drive.
    pub human: HumanDrive,
    /// Robot policy.
    pub policy: RobotPolicy,
    /// Physics step (s); the control period must be a whole multiple.
    pub timestep_s: f64,
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("name", &self.name)
            .field("control", &self.control)
            .field("human", &self.human)
            .field("policy", &self.policy)
            .field("timestep_s", &self.timestep_s)
            .finish()
    }
}

/// The torque-mode PD gains as a fraction of the position-mode gains.
pub const TORQUE_MODE_PD_SCALE: f64 = 0.1;
/// The human's weak tracking PD on every joint: `k_p` (N·m/rad), `k_d` (N·m·s/rad).
pub const HUMAN_PD: PdGains = PdGains { kp: 30.0, kd: 3.0 };
/// Armature on every human joint (kg·m²): numerical, no physiological meaning (a hand segment's own
/// inertia is about 1e-3 kg·m²).
pub const HUMAN_ARMATURE: f64 = 0.01;
/// Robot fall: base tilt beyond this (deg) ...
pub const ROBOT_FALL_TILT_DEG: f64 = 20.0;
/// ... or base drop beyond this (m).
pub const ROBOT_FALL_DROP_M: f64 = 0.25;
/// Human fall: trunk tilt beyond this (deg) ...
pub const HUMAN_FALL_TILT_DEG: f64 = 30.0;
/// ... or pelvis drop beyond this (m).
pub const HUMAN_FALL_DROP_M: f64 = 0.3;

/// The names of the welds: the controller's grip contacts.
pub const ROBOT_GRIPS: [&str; 2] = ["robot_right_grip", "robot_left_grip"];
/// The human's grips.
pub const HUMAN_GRIPS: [&str; 2] = ["human_right_grip", "human_left_grip"];

fn sole_specs_robot(m: &Models) -> Result<Vec<SoleSpec>, ScenarioError> {
    let p = &m.profile;
    p.feet
        .iter()
        .map(|f| {
            let (c, half) = p
                .sole(f)
                .ok_or_else(|| ScenarioError::Setup(format!("no {} sole for frame {f}", p.title)))?;
            Ok(SoleSpec {
                name: format!("{}/{f}", p.name),
                frame: f.to_string(),
                frame_from_sole: Se3::from_translation(c),
                half_x: half[0],
                half_y: half[1],
            })
        })
        .collect()
}

fn sole_specs_human(m: &Models) -> Result<Vec<SoleSpec>, ScenarioError> {
    HUMAN_SOLES
        .iter()
        .map(|f| {
            let c = m
                .human_model
                .contact(f)
                .ok_or_else(|| ScenarioError::Setup(format!("human has no contact surface {f}")))?;
            Ok(SoleSpec {
                name: format!("{HUMAN}/{f}"),
                frame: f.to_string(),
                frame_from_sole: Se3::IDENTITY,
                half_x: c.half_extent_x,
                half_y: c.half_extent_y,
            })
        })
        .collect()
}

fn per_joint<T: Copy>(
    model: &Model,
    zero: T,
    f: impl Fn(&str) -> Option<T>,
) -> Result<Vec<T>, ScenarioError> {
    let mut out = vec![zero; model.nv];
    for j in 1..model.njoints {
        if let mrqp_dynamics::JointType::FreeFlyer = model.joints[j] {
            continue;
        }
        let x = f(&model.names[j]).ok_or_else(|| {
            ScenarioError::Setup(format!(
                "no actuation data for joint {} of {}",
                model.names[j], model.name
            ))
        })?;
        for k in 0..model.joints[j].nv() {
            out[model.idx_v[j] + k] = x;
        }
    }
    Ok(out)
}

/// The world of a scenario run: the robot, the human (when `with_human_in_controller` or not: it is always
/// simulated), the pole, their soles and the grasps.
pub fn world(
    p: &Physics,
    m: &Models,
    q_human0: &[f64],
    q_pole0: &[f64],
    human_kinematic: bool,
) -> Result<World, ScenarioError> {
    let robot = &m.robot;
    let gains = per_joint(robot, PdGains { kp: 0.0, kd: 0.0 }, |n| {
        (p.robot.gains)(n).map(|(kp, kd)| PdGains { kp, kd })
    })?;
    let armature = per_joint(robot, 0.0, |n| (p.robot.armature)(n))?;
    let scale = |g: &[PdGains], s: f64| {
        g.iter()
            .map(|x| PdGains {
                kp: x.kp * s,
                kd: x.kd * s,
            })
            .collect()
    };
    let drive = match (p.policy, p.control) {
        (RobotPolicy::HoldPosture, _) => Drive::Pd {
            gains,
            feedforward: Feedforward::Bias,
            reference: ReferenceSource::Held,
        },
        (RobotPolicy::Controlled, ControlMode::Position) => Drive::Pd {
            gains,
            feedforward: Feedforward::None,
            reference: ReferenceSource::Integrated,
        },
        (RobotPolicy::Controlled, ControlMode::Torque) => Drive::Pd {
            gains: scale(&gains, TORQUE_MODE_PD_SCALE),
            feedforward: Feedforward::Commanded,
            reference: ReferenceSource::Integrated,
        },
    };
    let human = &m.human;
    let human_drive = if human_kinematic {
        Drive::Kinematic
    } else {
        let mut g = vec![HUMAN_PD; human.nv];
        for x in g.iter_mut().take(6) {
            *x = PdGains { kp: 0.0, kd: 0.0 };
        }
        Drive::Pd {
            gains: g,
            feedforward: Feedforward::Commanded,
            reference: ReferenceSource::Integrated,
        }
    };
    let mut human_armature = vec![HUMAN_ARMATURE; human.nv];
    human_armature[..6].iter_mut().for_each(|x| *x = 0.0);
    let entities = vec![
        WorldEntity {
            name: m.profile.name.clone(),
            model: robot.clone(),
            initial: EntityState {
                q: m.q_robot.clone(),
                v: vec![0.0; robot.nv],
            },
            drive,
            soles: sole_specs_robot(m)?,
            body_shapes: true,
            armature,
            damping: {
                let mut d = vec![p.robot.damping; robot.nv];
                d[..6].iter_mut().for_each(|x| *x = 0.0);
                d
            },
        },
        WorldEntity {
            name: HUMAN.into(),
            model: human.clone(),
            initial: EntityState {
                q: q_human0.to_vec(),
                v: vec![0.0; human.nv],
            },
            drive: human_drive,
            soles: sole_specs_human(m)?,
            body_shapes: true,
            armature: human_armature,
            damping: vec![0.0; human.nv],
        },
        WorldEntity {
            name: POLE.into(),
            model: m.pole.clone(),
            initial: EntityState {
                q: q_pole0.to_vec(),
                v: vec![0.0; m.pole.nv],
            },
            drive: Drive::Passive,
            soles: Vec::new(),
            body_shapes: false,
            armature: vec![0.0; m.pole.nv],
            damping: vec![0.0; m.pole.nv],
        },
    ];
    let mut welds = Vec::new();
    for i in 0..2 {
        welds.push(Weld {
            name: HUMAN_GRIPS[i].into(),
            a: (HUMAN.into(), HUMAN_PALMS[i].into()),
            b: (POLE.into(), POLE.into()),
            active: true,
        });
        welds.push(Weld {
            name: ROBOT_GRIPS[i].into(),
            a: (m.profile.name.clone(), m.profile.palms[i].name.clone()),
            b: (POLE.into(), POLE.into()),
            active: false,
        });
    }
    Ok(World {
        entities,
        welds,
        friction: MU,
        timestep_s: p.timestep_s,
    })
}

/// Tilt of a free-flyer base from the vertical (deg): the angle between its z axis and the world's.
pub fn tilt_deg(q: &[f64]) -> f64 {
    let r = Quat::new(q[3], q[4], q[5], q[6]).to_rotation();
    r.m[2][2].clamp(-1.0, 1.0).acos().to_degrees()
}

/// What physics measured at one tick (the scenario's reading of [`Measurements`]).
#[derive(Clone, Debug, Default)]
pub struct PhysicsTick {
    /// Robot base tilt (deg).
    pub robot_tilt_deg: f64,
    /// Robot base drop below its initial height (m).
    pub robot_drop_m: f64,
    /// Human pelvis tilt (deg).
    pub human_tilt_deg: f64,
    /// Human pelvis drop (m).
    pub human_drop_m: f64,
    /// Pole drop below its initial height (m).
    pub pole_drop_m: f64,
    /// Largest horizontal displacement of a robot sole from where it started (m).
    pub foot_slip_m: f64,
    /// Smallest CoP margin inside the robot's loaded soles (m; NaN when none carried load).
    pub robot_cop_margin_m: f64,
    /// Robot geometries other than the soles touching the floor.
    pub robot_other_floor_contacts: usize,
    /// Measured force of each robot grip on the pole (world, N; zero before the grasp).
    pub robot_grip_force: [[f64; 3]; 2],
    /// The controller's force of each robot grip on the pole (world, N).
    pub qp_grip_force: [[f64; 3]; 2],
    /// Physics wall time of the tick (µs).
    pub physics_step_us: f64,
}

impl PhysicsTick {
    /// The robot has fallen: base tilt above [`ROBOT_FALL_TILT_DEG`] or drop above [`ROBOT_FALL_DROP_M`].
    pub fn robot_fell(&self) -> bool {
        self.robot_tilt_deg > ROBOT_FALL_TILT_DEG || self.robot_drop_m > ROBOT_FALL_DROP_M
    }
    /// The human has fallen: pelvis tilt above [`HUMAN_FALL_TILT_DEG`] or drop above [`HUMAN_FALL_DROP_M`].
    pub fn human_fell(&self) -> bool {
        self.human_tilt_deg > HUMAN_FALL_TILT_DEG || self.human_drop_m > HUMAN_FALL_DROP_M
    }
}

/// Reads one tick's [`PhysicsTick`] from the engine's states and measurements.
pub struct PhysicsReader {
    robot: usize,
    human: usize,
    pole: usize,
    z0: [f64; 3],
    sole0: Vec<[f64; 3]>,
    robot_soles: Vec<usize>,
    robot_welds: [usize; 2],
}

impl PhysicsReader {
    /// A reader for `sim` (entities `robot_name`, `human`, `pole`; welds named as
    /// [`ROBOT_GRIPS`]).
    pub fn new(sim: &dyn Simulator, robot_name: &str) -> Result<Self, ScenarioError> {
        let idx = |n: &str| {
            sim.entity_names()
                .iter()
                .position(|x| x == n)
                .ok_or_else(|| ScenarioError::Setup(format!("the simulation has no entity {n}")))
        };
        let (robot, human, pole) = (idx(robot_name)?, idx(HUMAN)?, idx(POLE)?);
        let meas = sim
            .measurements()
            .ok_or_else(|| ScenarioError::Setup("the physics engine reports no measurements".into()))?;
        let robot_soles: Vec<usize> = meas
            .soles
            .iter()
            .enumerate()
            .filter(|(_, s)| s.name.starts_with(&format!("{robot_name}/")))
            .map(|(i, _)| i)
            .collect();
        let weld = |n: &str| {
            meas.welds
                .iter()
                .position(|w| w.name == n)
                .ok_or_else(|| ScenarioError::Setup(format!("the simulation has no weld {n}")))
        };
        let s = sim.states();
        Ok(PhysicsReader {
            robot,
            human,
            pole,
            z0: [s[robot].q[2], s[human].q[2], s[pole].q[2]],
            sole0: Vec::new(),
            robot_soles,
            robot_welds: [weld(ROBOT_GRIPS[0])?, weld(ROBOT_GRIPS[1])?],
        })
    }

    /// The tick's readings after a step; `qp_grips`: the controller's force of each robot grip on the pole.
    pub fn read(&mut self, sim: &dyn Simulator, qp_grips: [[f64; 3]; 2]) -> PhysicsTick {
        let s = sim.states();
        let empty = Measurements::default();
        let meas = sim.measurements().unwrap_or(&empty);
        if self.sole0.is_empty() {
            self.sole0 = self
                .robot_soles
                .iter()
                .filter_map(|&i| meas.soles.get(i).map(|x| x.position_world))
                .collect();
        }
        let mut slip: f64 = 0.0;
        let mut margin = f64::NAN;
        for (k, &i) in self.robot_soles.iter().enumerate() {
            let Some(sr) = meas.soles.get(i) else { continue };
            if let Some(p0) = self.sole0.get(k) {
                slip = slip.max((sr.position_world[0] - p0[0]).hypot(sr.position_world[1] - p0[1]));
            }
            if sr.cop_margin_m.is_finite() {
                margin = if margin.is_nan() {
                    sr.cop_margin_m
                } else {
                    margin.min(sr.cop_margin_m)
                };
            }
        }
        let mut grip = [[0.0; 3]; 2];
        for (g, &w) in grip.iter_mut().zip(&self.robot_welds) {
            if let Some(r) = meas.welds.get(w) {
                g.copy_from_slice(&r.wrench_on_b_world[..3]);
            }
        }
        PhysicsTick {
            robot_tilt_deg: tilt_deg(&s[self.robot].q),
            robot_drop_m: self.z0[0] - s[self.robot].q[2],
            human_tilt_deg: tilt_deg(&s[self.human].q),
            human_drop_m: self.z0[1] - s[self.human].q[2],
            pole_drop_m: self.z0[2] - s[self.pole].q[2],
            foot_slip_m: slip,
            robot_cop_margin_m: margin,
            robot_other_floor_contacts: meas.other_floor_contacts.get(self.robot).copied().unwrap_or(0),
            robot_grip_force: grip,
            qp_grip_force: qp_grips,
            physics_step_us: meas.physics_step_us,
        }
    }
}
