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
//! [`SynthLayout::human_distance`] = 0.8 m; a horizontal pole along world `y`, centre `(d/2, 0, h)`,
//! `h` = 1.05 m, is gripped with both palms at world `y = ±0.35` (the human's right hand on the `+y` side).
//! [`SynthLayout::world_from_pole`] and [`SynthLayout::world_from_palm`] place the pole and the grips for a
//! scenario.
//!
//! # Inverse kinematics
//!
//! Configuration `q` (nq = 73: free-flyer `[p, quat]`, 66 revolutes), velocity coordinates `δ` (nv = 72, the
//! free-flyer's in the pelvis frame). Each iteration linearises every task `i` at `q` with its Jacobian `J_i`
//! (LOCAL_WORLD_ALIGNED frame Jacobians, the CoM Jacobian) and solves the regularised least squares
//!
//! ```text
//! min_δ  Σ_i w_i ‖J_i δ − e_i‖² + Σ_k p_k (δ_k − (q_ref,k − q_k))² + Σ_k c p_k (δ_k − (q_0,k − q_k))²
//!        + μ ‖δ‖²
//!   ⇔   (Σ_i w_i J_iᵀ J_i + (1 + c) P + μ I) δ = Σ_i w_i J_iᵀ e_i + P (q_ref − q) + c P (q_0 − q)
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
//! * **continuity**, `c = 10` along the motions ([`IkWeights::continuity`], [`motion_weights`]): `q_0` is the
//!   configuration the solve started from, i.e. the previous frame.
//! * `μ = 10⁻¹⁰` (Levenberg–Marquardt damping).
//!
//! **Joint limits.** Coordinates whose step would cross a limit are fixed on it (their `δ_k` moved to the
//! right-hand side) and the rest re-solved until no step crosses one; the iterate is clamped to the limits.
//!
//! **Convergence and smoothness.** Gauss–Newton drops the second-order terms `Σ_i w_i e_i ∇²e_i` of the
//! Hessian. At the optimum the residuals are not zero (the posture pulls against the tasks), and those terms
//! are of the size of the posture gradient, `p_k |q_ref − q|`: where the posture has moved far from its
//! reference (0.3 rad at the ends of `pole-placement`) they rival the posture curvature `p_k` and the
//! iteration contracts slowly (a ratio of 0.96 per iteration was measured). The continuity term adds `c p_k`
//! of curvature without adding gradient at a fixed point, which brings the ratio down to about `1/(1 + c)`:
//! each frame then converges in at most 8 iterations. Its price is a lag of about `c` frames (0.17 s) of
//! the posture behind the moving optimum in the directions only the posture decides, a first-order filter
//! of a smooth signal. Each frame is warm-started from the previous one and iterated until the largest
//! coordinate change falls below 10⁻¹⁰, so the trajectory is a smooth function of the smooth targets. With
//! these weights the soles and palms are met to 6 µm and 1.4 µrad, the CoM to 0.8 mm.
//!
//! # Motions
//!
//! Both start in the grip posture, holding the pole from `t = 0`, and every time law is a chain of
//! minimum-jerk blends `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` between keyframes ([`Keyframes`]), C² with zero velocity and
//! acceleration at each keyframe. 60 Hz.
//!
//! * **`pole-placement`** (9 s): still for 1 s; the pole translates along world `y` (constant height and
//!   orientation) to `+0.28` m (1–3 s), holds (3–3.5 s), to `−0.28` m (3.5–6.5 s), holds (6.5–7 s), back to
//!   the centre (7–8.5 s), still to 9 s ([`PLACEMENT_EXCURSION`]). The CoM target follows 10 % of the pole's
//!   lateral offset ([`PLACEMENT_COM_FOLLOW`]). Peak acceleration of the law: `5.77 · 0.28 / 2² ≈ 0.40 m/s²`
//!   (0.72 m/s² measured at the palms, which also rise and fall a little as the arms swing). The wrists'
//!   deviation and the forearms' pronation reach their limits at the extremes (the palms keep their
//!   orientation on the translating pole).
//! * **`balance-assist`** (8 s): still for 1 s; lean back (1–3.5 s): the CoM target moves backward (world
//!   `+x`, away from the robot) from over the middle of the soles to [`LEAN_BEYOND_HEELS`] = 4.5 cm behind
//!   the heels while the pole follows the hands by [`LEAN_POLE_SHIFT`] = 5 cm; hold (3.5–4.5 s); back
//!   upright (4.5–7 s); still to 8 s. The posture weights make the ankles (16° of plantar flexion at the
//!   deepest) and the hips (14° of flexion) do most of the work, the spine bending 20° forward to keep the
//!   hands on the pole. The CoM's ground projection is more than 3 cm outside the support polygon for 2.25 s.
//!   Kinematically plausible only: statically the human would fall without a pull on the pole, which is what
//!   the robot must provide.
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
    PLACEMENT_EXCURSION, SynthMotion, default_human, generate, grip_posture, motion_weights, mvnx_bytes,
    mvnx_options, write_motion_mvnx,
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
    /// Writing a file through a temporary name failed (the message names the file).
    #[error(transparent)]
    Write(#[from] crate::report::ReportError),
}
