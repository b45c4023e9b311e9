//! Synthetic human motions on the generated human model, written as MVNX v4.
//!
//! The paper's motion-capture recordings are not public, so the project makes its own: the generated human
//! ([`mrqp_human::build_human`], 1.75 m, 70 kg, male: [`default_human`]) is driven through the two
//! experiments by a whole-body inverse kinematics ([`WholeBodyIk`]) and the segment poses are written as an
//! MVNX v4 file with `mrqp-mocap`'s writer, which the rest of the pipeline reads like any recording.
//!
//! # World
//!
//! [`SynthLayout`]: the robot's reference frame is the world (feet midpoint at the origin, facing `+x`, `z`
//! up); the human's feet midpoint is at `(d, 0, 0)` with yaw `π` (it faces the robot), `d =`
//! [`SynthLayout::human_distance`]; a horizontal pole along world `y`, centre `(d/2, 0, h)`, is gripped with
//! both palms at world `y = ±0.35` (the human's right hand on the `+y` side).
//!
//! # Inverse kinematics
//!
//! Configuration `q` (nq = 73: free-flyer `[p, quat]`, 66 revolutes), velocity coordinates `δ` (nv = 72, the
//! free-flyer's in the pelvis frame). Each iteration linearises every task `i` at `q` with its Jacobian `J_i`
//! (LOCAL_WORLD_ALIGNED frame Jacobians, the CoM Jacobian) and solves the regularised least squares
//!
//! ```text
//! min_δ  Σ_i w_i ‖J_i δ − e_i‖² + Σ_k p_k (δ_k − (q_ref,k − q_k))² + μ ‖δ‖²
//!   ⇔   (Σ_i w_i J_iᵀ J_i + P + μ I) δ = Σ_i w_i J_iᵀ e_i + P (q_ref − q)
//! ```
//!
//! by a Cholesky factorisation, then steps `q ← clamp(q ⊕ δ)` (`⊕` = `mrqp_dynamics::integrate`), with the
//! largest coordinate change bounded by [`IkWeights::max_step`]. The tasks:
//!
//! * **soles and palms**, 6-D, weight `w_c = 100`: `e = [p* − p; R log(Rᵀ R*)]` (position error, and the
//!   orientation error as a world rotation vector). The soles keep their standing placements on the ground;
//!   the palms keep a constant placement in the pole frame ([`SynthLayout::pole_from_palm`]), so they grip a
//!   rigid pole.
//! * **horizontal CoM**, weight 1: `e = c*_xy − c_xy`, `J` the first two rows of `J_com`.
//! * **posture**, `P = diag(p_k)`, `p_k = 10⁻⁴ · f(kind)` ([`posture_factor`]: ankles 0.2, shoulders and elbows
//!   0.5, spine, hips and wrists 1, knees 4, neck and clavicles 5, toes 20; 0 on the free-flyer), towards the
//!   grip posture (standing, arms forward, holding the pole at rest, [`grip_posture`]).
//! * `μ = 10⁻¹⁰` (Levenberg–Marquardt damping).
//!
//! **Joint limits.** Coordinates whose step would cross a limit are fixed on it (their `δ_k` moved to the
//! right-hand side) and the rest re-solved until no step crosses one; the iterate is clamped to the limits.
//!
//! **Convergence and smoothness.** Each frame is warm-started from the previous one and iterated until the
//! largest coordinate change falls below 10⁻¹¹: the trajectory is the (unique, locally) minimiser of a cost
//! that varies smoothly with time, so it inherits the smoothness of the targets. With the weights above the
//! soles and palms are met to a few micrometres and the CoM to a fraction of a millimetre.
//!
//! # Motions
//!
//! Both start in the grip posture, holding the pole from `t = 0`, and every time law is a chain of
//! minimum-jerk blends `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` between keyframes ([`Keyframes`]), C² with zero velocity and
//! acceleration at each keyframe. 60 Hz.
//!
//! * **`pole-placement`** (9 s): still for 1 s; the pole translates along world `y` (constant height and
//!   orientation) to `+0.28` m (1–3 s), holds (3–3.5 s), to `−0.28` m (3.5–6.5 s), holds (6.5–7 s), back to
//!   the centre (7–8.5 s), still to 9 s. The CoM target follows 10 % of the pole's lateral offset. Peak hand
//!   acceleration of the law: `5.77 · 0.28 / 2² ≈ 0.40 m/s²`.
//! * **`balance-assist`** (8 s): still for 1 s; lean back (1–3 s): the CoM target moves backward (world `+x`)
//!   from over the middle of the soles to [`LEAN_BEYOND_HEELS`] = 4.5 cm behind the heels while the pole
//!   follows the hands by [`LEAN_POLE_SHIFT`] = 5 cm; hold (3–5 s); back upright (5–7 s); still to 8 s. The
//!   posture weights make the ankles and hips do most of the work. Kinematically plausible only: statically
//!   the human would fall without a pull on the pole, which is what the robot must provide.
//!
//! # Files
//!
//! [`write_motion_mvnx`] writes MVNX v4 with [`MVNX_DECIMALS`] = 7 digits: segment orientations and
//! positions, the CoM and the (always closed) foot contacts, no joint angles (the readers compute them from
//! the orientations; [`mvnx_options`]). `cargo xtask mocap synth NAME` writes `fixtures/mocap/NAME.mvnx`.

mod ik;
mod layout;
mod linalg;
mod motion;
mod profile;

use std::path::PathBuf;

pub use ik::{IK_FRAMES, IkReport, IkTargets, IkWeights, WholeBodyIk, posture_factor};
pub use layout::{Hand, SynthLayout};
pub use motion::{
    FRAME_RATE, LEAN_BEYOND_HEELS, LEAN_POLE_SHIFT, MVNX_DECIMALS, MotionKind, PLACEMENT_COM_FOLLOW,
    PLACEMENT_EXCURSION, SynthMotion, default_human, generate, grip_posture, mvnx_bytes, mvnx_options,
    write_motion_mvnx,
};
pub use profile::{Keyframes, min_jerk};

/// Why a synthetic motion could not be made or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// A layout field is out of range.
    #[error("invalid layout: {problem}")]
    InvalidLayout {
        /// What is wrong.
        problem: String,
    },
    /// A setting or an argument is invalid (weights, buffer sizes, targets).
    #[error("invalid setting: {problem}")]
    InvalidSetting {
        /// What is wrong.
        problem: String,
    },
    /// The human model is not laid out as a generated one.
    #[error("human model mismatch: {problem}")]
    ModelMismatch {
        /// What is missing or different.
        problem: String,
    },
    /// The IK's normal equations are not positive definite (a zero weight everywhere).
    #[error("the IK's normal equations are singular")]
    Singular,
    /// The IK ran out of iterations.
    #[error(
        "the IK did not converge in {iterations} iterations (contact errors {position_error:.3e} m, {rotation_error:.3e} rad)"
    )]
    IkNotConverged {
        /// The budget.
        iterations: usize,
        /// Largest contact position error at the last iterate (m).
        position_error: f64,
        /// Largest contact orientation error at the last iterate (rad).
        rotation_error: f64,
    },
    /// A motion failed at some time.
    #[error("motion `{motion}` at t = {time_s:.3} s: {source}")]
    MotionFailed {
        /// The motion's name.
        motion: &'static str,
        /// The time of the failing frame (s).
        time_s: f64,
        /// Why.
        #[source]
        source: Box<SynthError>,
    },
    /// The human model could not be generated.
    #[error(transparent)]
    Human(#[from] mrqp_human::HumanError),
    /// The human model does not compile.
    #[error(transparent)]
    Model(#[from] mrqp_dynamics::ModelError),
    /// A dynamics algorithm rejected its input.
    #[error(transparent)]
    Dynamics(#[from] mrqp_dynamics::DynamicsError),
    /// The MVNX writer failed.
    #[error(transparent)]
    Mocap(#[from] mrqp_mocap::MocapError),
    /// Writing a file failed.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}
