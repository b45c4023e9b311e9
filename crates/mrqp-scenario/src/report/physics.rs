//! The `physics` block of `summary.json`: what a physics engine measured in a closed-loop run, and the same
//! figures for the negative controls run beside it.
//!
//! Units are the key suffixes (m, N, deg, s; µs for step times). Non-finite numbers are written as `null`.
//! Keys about the hands say which, as in the summary: `both_hands` (summed or pooled), `worst_hand` (the
//! larger of the two hands' values).

use serde::{Deserialize, Serialize};

use super::summary::nan_as_null;
use super::{MaxRms, MinMean, StepTime};

/// The figures of one run under physics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicsRun {
    /// What the run was (e.g. `"single MRQP, position control"`, `"robot holding its first posture"`).
    pub description: String,
    /// The robot fell: base tilt above 20° or base drop above 0.25 m.
    pub robot_fell: bool,
    /// When it fell (s; `null` if it did not).
    #[serde(with = "nan_as_null")]
    pub robot_fell_at_s: f64,
    /// Largest tilt of the robot's base from the vertical (deg).
    #[serde(with = "nan_as_null")]
    pub robot_max_tilt_deg: f64,
    /// Largest drop of the robot's base below its initial height (m).
    #[serde(with = "nan_as_null")]
    pub robot_max_base_drop_m: f64,
    /// Largest horizontal displacement of a robot sole (m).
    #[serde(with = "nan_as_null")]
    pub foot_slip_m: f64,
    /// Centre-of-pressure margin inside the robot's loaded soles, from MuJoCo's contact forces (m, positive
    /// inside; min over the run and its mean over ticks).
    pub robot_cop_margin_m: MinMean,
    /// Ticks in which a robot sole's centre of pressure came within 1 mm of its edge (the foot rolling on an
    /// edge or a corner). The margin itself cannot go negative in physics, so this count is the check.
    pub robot_cop_at_edge_ticks: u64,
    /// Ticks in which a robot geometry other than its soles touched the floor.
    pub robot_other_floor_contact_ticks: u64,
    /// The human fell: pelvis tilt above 30° or pelvis drop above 0.3 m.
    pub human_fell: bool,
    /// Largest tilt of the human's pelvis (deg).
    #[serde(with = "nan_as_null")]
    pub human_max_tilt_deg: f64,
    /// Largest drop of the pole below its initial height (m).
    #[serde(with = "nan_as_null")]
    pub pole_drop_m: f64,
    /// Human palm tracking error against the take during the motion, the worse hand at each tick (m; key
    /// `human_hand_error_worst_hand_m`).
    #[serde(rename = "human_hand_error_worst_hand_m", alias = "human_hand_error_m")]
    pub human_hand_error_m: MaxRms,
    /// |measured − QP| of the robot grips' forces on the pole, the samples of both hands over the grasp
    /// (N; key `grasp_force_error_both_hands_n`).
    #[serde(rename = "grasp_force_error_both_hands_n", alias = "grasp_force_error_n")]
    pub grasp_force_error_n: MaxRms,
    /// Largest change between consecutive ticks of a robot grip's force on the pole during the grasp, the
    /// worse hand, as the QP planned it (N; key `grasp_force_max_step_worst_hand_qp_n`).
    #[serde(
        with = "nan_as_null",
        rename = "grasp_force_max_step_worst_hand_qp_n",
        alias = "grasp_force_max_step_qp_n"
    )]
    pub grasp_force_max_step_qp_n: f64,
    /// The same, measured (N; key `grasp_force_max_step_worst_hand_measured_n`).
    #[serde(
        with = "nan_as_null",
        rename = "grasp_force_max_step_worst_hand_measured_n",
        alias = "grasp_force_max_step_measured_n"
    )]
    pub grasp_force_max_step_measured_n: f64,
    /// Robot pull on the human along human → robot, both hands together, measured (N; max over the run;
    /// key `robot_pull_force_both_hands_measured_max_n`).
    #[serde(
        with = "nan_as_null",
        rename = "robot_pull_force_both_hands_measured_max_n",
        alias = "robot_pull_force_measured_max_n"
    )]
    pub robot_pull_force_measured_max_n: f64,
    /// Wall time of the physics per control tick (µs).
    pub physics_step_us: StepTime,
    /// Simulated time over wall time of the whole loop (controller and physics; > 1: faster than real time).
    #[serde(with = "nan_as_null")]
    pub real_time_factor: f64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

/// The `physics` block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicsSummary {
    /// The engine (e.g. `"mujoco 3.17.0"`).
    pub engine: String,
    /// Physics step (s).
    #[serde(with = "nan_as_null")]
    pub physics_step_s: f64,
    /// Robot control mode (`"position"` or `"torque"`).
    pub control: String,
    /// How the human is simulated (`"torque"`: the reconstructed torques; `"kinematic"`: the recording
    /// imposed).
    pub human: String,
    /// The run of the summary's method (its keys are the block's own: `robot_fell`, `foot_slip_m`, ...).
    #[serde(flatten)]
    pub main: PhysicsRun,
    /// The negative controls and the comparison under the same physics, by name: `hold_posture` (the robot
    /// holding its first posture under PD with gravity compensation, same human), `hand_target` (the robot
    /// unaware of the human's dynamics).
    pub controls: std::collections::BTreeMap<String, PhysicsRun>,
}
