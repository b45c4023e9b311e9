//! The closed-loop runs of the paper's experiments (section IV): the human reference from an MVNX take,
//! the MRQP controller of a reconstruction method, the kinematic integrator, metrics, logs, plots and the
//! summary.
//!
//! Timeline of a run at rate `f` (`Δt = 1/f`):
//!
//! 1. **Reach** (`REACH_S`): the mocap is held at its first frame; the human holds the pole; the robot's
//!    mirrored-hand tasks (eqs. 8–12, no contact) bring its palms to the pole.
//! 2. **Grasp**: the robot's grips become active (no rebuild, [`mrqp::Controller::set_contact_active`]), the
//!    mirror switches to its contact mode (eq. 11).
//! 3. **Motion**: the mocap plays; every tick sets the references (human posture `q, v, a` and palm poses
//!    from the retargeted take, mirrored-hand inputs, the robot's CoM target), steps the controller and
//!    integrates every entity with the QP's accelerations.
//!
//! **When a run stops.** A run that cannot go on stops with [`ScenarioError::NotFollowed`] and keeps what it
//! logged: failed solves for more than `MAX_FAILED_S` in a row, the reconstructed human's CoM more than
//! `MAX_HUMAN_COM_ERROR_M` from the take's, or the robot's CoM 5 cm outside its support polygon.
//!
//! **Robot CoM target.** The robot's balance comes from its CoM task and the CoM bound damper (eq. 7). Its
//! target moves with the measured hand wrench so that the feet's centre of pressure stays at the support
//! centre `p`: with `n_p` the hands' moment about `p` (world axes),
//! `c*_xy = p_xy + (−n_p,y, n_p,x)/(m g)`, low-passed (0.2 s) and bounded to ±6 cm. Pulled by the pole,
//! the robot leans back (the paper's Fig. 5).

pub mod live;
mod outputs;
mod physics;
mod qp_dump;
pub mod robot;
mod system;

pub use live::{LiveOptions, TickInfo, TickObserver, run_live_scenario};
pub use outputs::{COP_EDGE_M, Outcome, physics_run, run_scenario, write_replay_page};
pub use physics::{
    ControlMode, EngineFactory, HUMAN_ARMATURE, HUMAN_FALL_DROP_M, HUMAN_FALL_TILT_DEG, HUMAN_GRIPS,
    HUMAN_PD, HumanDrive, Physics, PhysicsTick, ROBOT_FALL_DROP_M, ROBOT_FALL_TILT_DEG, ROBOT_GRIPS,
    RobotActuation, RobotPolicy, TORQUE_MODE_PD_SCALE,
};
pub use qp_dump::{QP_DUMP_FILE, QpDumpOptions};

use std::path::{Path, PathBuf};

use std::sync::Arc;
use std::time::{Duration, Instant};

use mrqp::{Controller, EntityInput, SolveStatus};
use mrqp_contact::SupportPolygon;
use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3};
use mrqp_dynamics::{
    Data, Model, ReferenceFrame, center_of_mass, difference, forward_kinematics_acceleration,
    frame_classical_acceleration, frame_placement, frame_velocity, integrate, update_frame_placements,
};
use mrqp_mocap::retarget::{ReferenceSpline, RetargetOptions, Retargeter, Sample};
use mrqp_sim::{EntityCommand, EntityState, KinematicIntegrator, Simulator};
use mrqp_tasks::FrameTarget;

use crate::report::{self, CsvLog, Progress};
use crate::synth::SynthLayout;

pub use system::{
    COLLISION_DAMPER, FORCE_REGULARISATION, Friction, GRASP_CONTACTS, GRASP_FORCE_TIME_CONSTANT_S, HUMAN,
    HUMAN_PALMS, HUMAN_SOLES, JVRC1_SOLE_CENTRE, JVRC1_SOLE_HALF, MU, Method, Models, POLE, POLE_MASS, ROBOT,
    ROBOT_FEET, ROBOT_PALMS, Tuning, controller_builder, jvrc1_sole, load_models,
};
pub use system::{CollisionPart, collision_parts};
pub use system::{HumanTasks, SystemHandles};

/// Under physics, the contacts' velocity damping `K_d` (1/s), their stiffness being 0 (see [`run`]).
pub const PHYSICS_CONTACT_DAMPING: f64 = 20.0;
/// Duration of the reach phase (s).
pub const REACH_S: f64 = 1.5;
/// Consecutive failed ticks after which a run stops (s of simulated time).
pub const MAX_FAILED_S: f64 = 0.25;
/// Distance (m) between the reconstructed human's CoM and the motion capture's beyond which a run stops:
/// the reconstruction no longer follows the take.
pub const MAX_HUMAN_COM_ERROR_M: f64 = 0.25;
/// Entities of a scenario at most (robot, human, pole): the per-tick inputs and commands live on the stack.
const MAX_ENTITIES: usize = 3;

/// What went wrong in a scenario run. Every message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// Models, contacts or tasks could not be set up.
    #[error("scenario set-up: {0}")]
    Setup(String),
    /// The motion capture file could not be read or retargeted (the message says where and what to do).
    #[error("motion capture: {0}")]
    Mocap(#[from] mrqp_mocap::MocapError),
    /// The take was read but cannot drive a scenario ([`mrqp_mocap::check::check_take`]: legs untracked,
    /// off the ground, seated, a cut, ...); the report says what to do.
    #[error("motion capture {}: the take cannot drive a scenario: {report}", file.display())]
    TakeCannotDrive {
        /// The take.
        file: PathBuf,
        /// The check's report (every problem, each with what to do).
        report: String,
    },
    /// The controller rejected its inputs.
    #[error("controller: {0}")]
    Controller(#[from] mrqp::ControllerError),
    /// The simulation rejected a step.
    #[error("simulation: {0}")]
    Sim(#[from] mrqp_sim::SimError),
    /// Writing logs, plots or the summary failed.
    #[error(transparent)]
    Report(#[from] report::ReportError),
    /// The controller could not follow the motion (failed solves for too long, or the robot fell).
    #[error("the controller could not follow the motion at t = {time_s:.3} s: {reason}")]
    NotFollowed {
        /// Simulated time (s).
        time_s: f64,
        /// What happened.
        reason: String,
    },
}

macro_rules! setup_from {
    ($($t:ty),*) => {$(
        impl From<$t> for ScenarioError {
            fn from(e: $t) -> Self {
                ScenarioError::Setup(e.to_string())
            }
        }
    )*};
}
setup_from!(
    mrqp_dynamics::DynamicsError,
    mrqp_dynamics::ModelError,
    mrqp_contact::ContactError,
    mrqp_collision::CollisionError,
    mrqp_tasks::TaskError
);

/// One run's settings.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Scenario name (for the summary).
    pub scenario: String,
    /// Reconstruction method.
    pub method: Method,
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// The robot's URDF (JVRC-1 from the model cache).
    pub robot_urdf: PathBuf,
    /// What the scenarios know of that robot (feet, soles, palms, chest, standing recipe): a built-in
    /// profile ([`robot::RobotProfile::builtin`]) or a scenario file's table
    /// ([`crate::spec::ScenarioSpec::robot_profile`]); its name must be the URDF's `<robot name>`.
    pub robot: robot::RobotProfile,
    /// The take: MVNX (v3, v4), MVN's BVH export or a generic BVH humanoid (format from the content).
    pub mocap: PathBuf,
    /// How the take is read and used (skeleton map overrides).
    pub mocap_input: MocapInput,
    /// Human stature (m), mass (kg), sex; `None` stature: the subject's own from the file.
    pub height_m: Option<f64>,
    /// Human mass (kg).
    pub mass_kg: f64,
    /// Human sex (mass distribution).
    pub sex: mrqp_human::Sex,
    /// Stop after this much of the take (s); `None`: the whole take.
    pub max_motion_s: Option<f64>,
    /// Show a progress bar.
    pub progress: bool,
    /// Weights and gains.
    pub tuning: Tuning,
    /// A physics engine to close the loop with; `None`: the kinematic integrator of the QP's accelerations.
    pub physics: Option<Physics>,
    /// Scale of the take's motion about its first frame (1: as recorded): every joint's and the pelvis'
    /// displacement from the first frame, `q = q₀ ⊕ s (q_t ⊖ q₀)`, velocities and accelerations times `s`;
    /// joint angles clamped to the model's limits. Scales the human's lean (its CoM excursion) for sweeps.
    pub lean_scale: f64,
    /// How the robot's CoM target is set.
    pub com_target: ComTarget,
    /// Write the QP of every K-th tick (both stages of a cascade) with the project's answers into
    /// `DIR/qp.dump` (`docs/qp-dump.md`), after each step and outside its timing; `None`: no dump.
    /// [`run_scenario`] dumps its main run only.
    pub dump_qp: Option<QpDumpOptions>,
    /// The bound on each step's solve time ([`mrqp::Controller::set_tick_time_limit`]; a step that reaches
    /// it falls back). Default [`TickLimit::Paced`]: none for a file run, two control periods for a live run.
    pub tick_limit: TickLimit,
}

/// Control periods a step's solves may take where a wall clock paces the loop ([`TickLimit::Paced`] in a
/// live run): 2 ms at 1 kHz, issue 11's bound on the worst tick. Past it the step falls back and the solver
/// keeps its working set (ADR 0020), so the next tick continues instead of the loop losing the period too.
pub const PACED_TICK_LIMIT_PERIODS: f64 = 2.0;

/// The bound on each controller step's solve time (see [`RunOptions::tick_limit`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TickLimit {
    /// Where a wall clock paces the loop (a live run): [`PACED_TICK_LIMIT_PERIODS`] control periods. A file
    /// run has none: its ticks are not paced, and a wall-clock limit would make its results depend on the
    /// machine's load (a tick preempted for a time slice would fall back).
    #[default]
    Paced,
    /// No limit, live or not.
    Off,
    /// This limit on every step, live or not.
    Fixed(Duration),
}

impl TickLimit {
    /// The limit given to the controller for a run at `rate_hz` (Hz) that a wall clock paces (`paced`) or
    /// not; `None`: no limit.
    pub fn resolve(self, paced: bool, rate_hz: f64) -> Option<Duration> {
        match self {
            TickLimit::Paced if paced && rate_hz.is_finite() && rate_hz > 0.0 => {
                Some(Duration::from_secs_f64(PACED_TICK_LIMIT_PERIODS / rate_hz))
            }
            TickLimit::Paced | TickLimit::Off => None,
            TickLimit::Fixed(d) => Some(d),
        }
    }
}

impl RunOptions {
    /// The settings of `scenario` on the take `mocap` with the robot of `robot_urdf` and JVRC-1's profile
    /// ([`robot::RobotProfile::jvrc1`]; set [`RunOptions::robot`] for another robot), as `mrqp scenario` runs
    /// them without options: the single MRQP at 200 Hz with the kinematic integrator, the whole take as
    /// recorded, a 70 kg male subject of the take's own stature, the default [`Tuning`] and CoM target, no
    /// progress bar, no QP dump. Change any field with struct update syntax:
    ///
    /// ```
    /// use mrqp_scenario::run::{Method, RunOptions};
    /// let opts = RunOptions {
    ///     method: Method::Cascaded,
    ///     rate_hz: 1000.0,
    ///     ..RunOptions::new("balance-assist", "jvrc1.urdf", "fixtures/mocap/balance-assist.mvnx")
    /// };
    /// assert_eq!((opts.mass_kg, opts.max_motion_s), (70.0, None));
    /// ```
    pub fn new(
        scenario: impl Into<String>,
        robot_urdf: impl Into<PathBuf>,
        mocap: impl Into<PathBuf>,
    ) -> Self {
        RunOptions {
            scenario: scenario.into(),
            method: Method::Single,
            rate_hz: 200.0,
            robot_urdf: robot_urdf.into(),
            robot: robot::RobotProfile::jvrc1(),
            mocap: mocap.into(),
            mocap_input: MocapInput::default(),
            height_m: None,
            mass_kg: 70.0,
            sex: mrqp_human::Sex::Male,
            max_motion_s: None,
            progress: false,
            tuning: Tuning::default(),
            physics: None,
            lean_scale: 1.0,
            com_target: ComTarget::MomentRule,
            dump_qp: None,
            tick_limit: TickLimit::Paced,
        }
    }
}

/// How a run reads and uses its take ([`RunOptions::mocap_input`]).
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct MocapInput {
    /// Overrides of the BVH skeleton map's detected up axis and length unit ([`mrqp_mocap::skeleton`]).
    pub skeleton: mrqp_mocap::SkeletonOptions,
    /// Hold untracked legs (MVN's `UpperBody` take) standing ([`mrqp_mocap::legs`]); a take whose legs are
    /// tracked is used as recorded.
    pub legs_standing: bool,
}

/// The robot's CoM target during a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComTarget {
    /// Moved with the measured hands' moment so that the feet's centre of pressure stays at the support
    /// centre (see the module docs).
    MomentRule,
    /// Held at the standing CoM (an ablation: does the lean still emerge from the QP?).
    Fixed,
}

impl ComTarget {
    /// `"moment-rule"` or `"fixed"`.
    pub fn name(self) -> &'static str {
        match self {
            ComTarget::MomentRule => "moment-rule",
            ComTarget::Fixed => "fixed",
        }
    }
}

/// Per-tick record of a run (what the plots and metrics need; the CSV has everything).
#[derive(Clone, Debug, Default)]
pub struct Tick {
    /// Time (s).
    pub t: f64,
    /// Robot grasping the pole.
    pub grasp: bool,
    /// Solve failed (fallback).
    pub failed: bool,
    /// Step wall time (µs).
    pub step_us: f64,
    /// Largest palm distance of the simulated human to the reference (m).
    pub hand_error: f64,
    /// CoM distance of the simulated human to the reference (m).
    pub com_error: f64,
    /// Robot CoM (m).
    pub robot_com: [f64; 3],
    /// Human CoM (m).
    pub human_com: [f64; 3],
    /// Robot CoM margin in its support polygon (m, positive inside).
    pub robot_margin: f64,
    /// Human CoM margin in its support polygon (m).
    pub human_margin: f64,
    /// Horizontal force of the robot's hands on the pole along human → robot (N, positive = pull).
    pub pull_force: f64,
    /// Force the robot's right hand receives, world x (N).
    pub right_hand_fx: f64,
    /// Robot palm distance to its mirrored target, worst hand (m).
    pub mirror_error: f64,
    /// Pole centre (m).
    pub pole: [f64; 3],
    /// Smallest distance between the robot's and the human's collision geometries (m; `+∞` without a
    /// human entity).
    pub robot_human_distance: f64,
    /// What the physics engine measured (runs under physics only).
    pub physics: Option<PhysicsTick>,
}

/// The result of a run (complete or stopped early).
#[derive(Debug)]
pub struct RunResult {
    /// The options.
    pub method: Method,
    /// Per-tick records.
    pub ticks: Vec<Tick>,
    /// Failed solves.
    pub qp_failures: usize,
    /// Why the run stopped early, if it did.
    pub stopped: Option<ScenarioError>,
    /// Robot and human support polygons (vertices, m).
    pub robot_polygon: Vec<[f64; 2]>,
    /// Human support polygon.
    pub human_polygon: Vec<[f64; 2]>,
    /// Unit direction from the human to the robot in the ground plane.
    pub human_to_robot: [f64; 2],
    /// The physics settings of the run (`None`: kinematic).
    pub physics: Option<Physics>,
}

struct RefKin {
    data: Data,
    /// The reference (placed in the world, motion scaled): q (nq), v, a (nv).
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// The motion's scale about the first frame ([`RunOptions::lean_scale`]) and that frame (placed).
    scale: f64,
    q_first: Option<Vec<f64>>,
    dq: Vec<f64>,
    q_placed: Vec<f64>,
    palms: [FrameTarget; 2],
    com: Vec3,
}

/// Reads the take (MVNX, MVN's BVH export or a generic BVH skeleton, [`mrqp_mocap::read_take`]) and fits the
/// human: returns the retargeter inputs.
fn read_take(opts: &RunOptions) -> Result<(mrqp_mocap::Clip, mrqp_human::HumanModel), ScenarioError> {
    let take = mrqp_mocap::TakeOptions {
        skeleton: opts.mocap_input.skeleton.clone(),
    };
    let mut clip = mrqp_mocap::read_take(&opts.mocap, &take)?;
    let legs_standing = opts.mocap_input.legs_standing && mrqp_mocap::check::legs_untracked(&clip);
    if legs_standing {
        mrqp_mocap::legs::hold_legs_standing(&mut clip)?;
    }
    // Before any work: can the take drive a scenario (full body, on the ground, not seated, rate, gaps)?
    let check = mrqp_mocap::check::check_take_with(
        &clip,
        opts.height_m,
        &mrqp_mocap::check::CheckOptions::legs_standing(legs_standing),
    );
    if !check.can_drive() {
        return Err(ScenarioError::TakeCannotDrive {
            file: opts.mocap.clone(),
            report: check.to_string(),
        });
    }
    let params =
        mrqp_mocap::retarget::params_for_subject(clip.subject(), opts.height_m, opts.mass_kg, opts.sex)?;
    let human =
        mrqp_human::build_human(&params).map_err(|e| ScenarioError::Setup(format!("human model: {e}")))?;
    Ok((clip, human))
}

/// What a tick's human reference is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceStatus {
    /// Followed: the take's spline, or the latest live pose (extrapolated over its age).
    Live,
    /// A live pose too old to extrapolate, held with zero velocity.
    Held,
    /// The live stream is gone: the safe stop, on the held pose.
    SafeStop,
    /// The safe stop is over: the run ends before this tick.
    Ended,
}

impl ReferenceStatus {
    /// The log's `reference` column: `live`, `held`, `safe-stop`.
    pub fn name(self) -> &'static str {
        match self {
            ReferenceStatus::Live => "live",
            ReferenceStatus::Held => "held",
            ReferenceStatus::SafeStop => "safe-stop",
            ReferenceStatus::Ended => "ended",
        }
    }
}

/// Where a run's human reference comes from: the take's spline ([`FileReference`]) or a live stream
/// ([`live::LiveReference`]). Everything else of the run (controller, physics, metrics, logs) is shared.
pub(crate) trait ReferenceSource {
    /// The first reference (the run places the take with its feet and heading).
    fn first_into(&mut self, out: &mut Sample) -> Result<(), ScenarioError>;
    /// The reference of the tick at run time `t` (s), take time `tm` (s); `hold_first`: the reach, where the
    /// first reference is held.
    fn sample_into(
        &mut self,
        t: f64,
        tm: f64,
        hold_first: bool,
        out: &mut Sample,
    ) -> Result<ReferenceStatus, ScenarioError>;
    /// The tick's commands are out (latency measurement).
    fn commands_out(&mut self) {}
    /// A live source (the log gets the `reference` column).
    fn is_live(&self) -> bool {
        false
    }
    /// A live source's figures for the summary.
    fn live_summary(&self) -> Option<report::LiveSummary> {
        None
    }
}

/// The file run's reference: the take's spline, held at its first frame during the reach and at its last
/// after the end.
struct FileReference<'r> {
    spline: ReferenceSpline<'r>,
}

impl ReferenceSource for FileReference<'_> {
    fn first_into(&mut self, out: &mut Sample) -> Result<(), ScenarioError> {
        let t0 = self.spline.start_time();
        Ok(self.spline.sample_into(t0, out)?)
    }
    fn sample_into(
        &mut self,
        _t: f64,
        tm: f64,
        _hold_first: bool,
        out: &mut Sample,
    ) -> Result<ReferenceStatus, ScenarioError> {
        let t1 = self.spline.end_time();
        self.spline.sample_into(tm.min(t1), out)?;
        Ok(ReferenceStatus::Live)
    }
}

/// Runs one method of a scenario. Returns the records and, when it stopped early, why (the records up to
/// there are kept, and so is the CSV log written to `log_path` every tick).
pub fn run(opts: &RunOptions, log_path: Option<&Path>) -> Result<RunResult, ScenarioError> {
    run_with(opts, log_path, None).map(|(r, _)| r)
}

/// One controller step of a run, as [`run_observed`]'s observer sees it right after the step.
#[derive(Clone, Copy, Debug)]
pub struct StepRecord {
    /// Tick index from 0 (the reach's first tick).
    pub tick: usize,
    /// Simulated time (s).
    pub t: f64,
    /// Wall time of the `Controller::step` call (the runner's timer, [`Tick::step_us`]).
    pub step: std::time::Duration,
    /// The step's own stage timers.
    pub timings: mrqp::StepTimings,
    /// The solve's status and working-set changes.
    pub status: SolveStatus,
    /// Working-set changes (active set) or iterations of the solve.
    pub iterations: u32,
    /// The step fell back (failed solve).
    pub fallback: bool,
    /// The exact friction cones' residual `max(‖f_t‖ − μ f_n, 0)` over the feet's points (N; 0 with the
    /// linearised cones), [`mrqp::StepOutput::cone_residual`].
    pub cone_residual: f64,
    /// Refinement rounds of the exact cones in this step ([`mrqp::StepOutput::cone_rounds`]).
    pub cone_rounds: u32,
    /// How long the runner's thread waited on the kernel's run queue during the step: runnable but
    /// another task on the core (Linux: the second field of `/proc/thread-self/schedstat`, read before and
    /// after the step; `None` where it cannot be read). `step` minus this is the step's time on a core, short
    /// of what the hypervisor takes unseen. Read only for an observer, outside the timed step.
    pub run_queue_wait: Option<std::time::Duration>,
}

/// The calling thread's cumulative run-queue wait from `/proc/thread-self/schedstat` (`<on-cpu ns>
/// <run-queue wait ns> <timeslices>`), the file kept open: a read allocates nothing.
struct RunQueueClock(Option<std::fs::File>);

impl RunQueueClock {
    /// Opens the calling thread's file (`None` inside where it does not exist: not Linux, no schedstats).
    fn open() -> Self {
        RunQueueClock(std::fs::File::open("/proc/thread-self/schedstat").ok())
    }
    /// The wait so far (`None` if the file cannot be read or parsed).
    fn wait(&mut self) -> Option<std::time::Duration> {
        use std::io::{Read, Seek, SeekFrom};
        let f = self.0.as_mut()?;
        f.seek(SeekFrom::Start(0)).ok()?;
        let mut buf = [0u8; 96];
        let n = f.read(&mut buf).ok()?;
        let text = std::str::from_utf8(&buf[..n]).ok()?;
        let mut fields = text.split_ascii_whitespace().skip(1).map(str::parse::<u64>);
        let (wait, slices) = (fields.next()?.ok()?, fields.next()?.ok()?);
        // A kernel without scheduler statistics writes zeros: a thread that is running has had a time slice.
        (slices > 0).then(|| std::time::Duration::from_nanos(wait))
    }
}

#[cfg(all(test, target_os = "linux"))]
mod run_queue_tests {
    use super::RunQueueClock;
    use std::time::{Duration, Instant};

    fn spin(d: Duration) {
        let t = Instant::now();
        while t.elapsed() < d {
            std::hint::spin_loop();
        }
    }

    /// With eight spinning threads per core beside it, a spinning thread is on a core for about 1/17 of its
    /// wall time under a fair scheduler and waits on the run queue the rest: the clock reads more than half
    /// the wall time (the first field, the time on a core, would read less). Three per core (2/7 on a core)
    /// read as little as 38 % waiting once, with the test binary's other tests beside it: the scheduler is
    /// fair only on average, so the margin is wide.
    #[test]
    fn the_run_queue_wait_grows_when_the_cores_are_oversubscribed() {
        let mut clock = RunQueueClock::open();
        let w0 = clock
            .wait()
            .expect("/proc/thread-self/schedstat readable (a kernel with CONFIG_SCHED_INFO)");
        let n = 8 * std::thread::available_parallelism().map_or(2, |n| n.get());
        let others: Vec<_> = (0..n)
            .map(|_| std::thread::spawn(|| spin(Duration::from_millis(400))))
            .collect();
        let t = Instant::now();
        spin(Duration::from_millis(300));
        let wall = t.elapsed();
        let w1 = clock.wait().expect("readable once readable");
        for h in others {
            h.join().expect("spinning thread");
        }
        let waited = w1 - w0;
        assert!(
            waited > wall / 2 && waited < wall,
            "waited {waited:?} of {wall:?} beside {n} spinning threads"
        );
    }
}

/// [`run`] with `observer` called on the run's thread after every controller step, with that step's
/// timings: for benchmarks of the real tick sequence (`benches/scenario_step.rs`). The observer's own time
/// falls between steps, never inside one.
pub fn run_observed(
    opts: &RunOptions,
    log_path: Option<&Path>,
    observer: &mut dyn FnMut(&StepRecord),
) -> Result<RunResult, ScenarioError> {
    run_inner(opts, log_path, None, Some(observer)).map(|(r, _)| r)
}

/// [`run`] with the reference from the file (`live` `None`) or from a live stream; a live run also returns
/// its live figures.
pub(crate) fn run_with(
    opts: &RunOptions,
    log_path: Option<&Path>,
    live: Option<&LiveOptions>,
) -> Result<(RunResult, Option<report::LiveSummary>), ScenarioError> {
    run_inner(opts, log_path, live, None)
}

fn run_inner(
    opts: &RunOptions,
    log_path: Option<&Path>,
    live: Option<&LiveOptions>,
    mut observer: Option<&mut dyn FnMut(&StepRecord)>,
) -> Result<(RunResult, Option<report::LiveSummary>), ScenarioError> {
    if !(opts.rate_hz.is_finite() && opts.rate_hz >= 10.0 && opts.rate_hz <= 10_000.0) {
        return Err(ScenarioError::Setup(format!(
            "control rate {} Hz is outside [10, 10000] Hz; try --rate 200 or --rate 1000",
            opts.rate_hz
        )));
    }
    let dt = 1.0 / opts.rate_hz;
    let (clip, human_model) = read_take(opts)?;
    let m = load_models(&opts.robot_urdf, &opts.robot, human_model)?;
    let rt = Retargeter::new(&m.human_model, clip.subject(), RetargetOptions::default())?;
    let spline = rt.spline(clip.frames.iter().map(Ok))?;
    let (t0, t1) = (spline.start_time(), spline.end_time());
    // A live run lasts as asked (default: the take's length); a file run at most the take.
    let motion_s = match live {
        None => opts.max_motion_s.map_or(t1 - t0, |d| d.min(t1 - t0)),
        Some(_) => opts.max_motion_s.unwrap_or(t1 - t0),
    };
    let reach_ticks = (REACH_S / dt).round() as usize;
    let total = reach_ticks + (motion_s / dt).floor() as usize + 1;
    let mut file_ref: FileReference;
    let mut live_ref: live::LiveReference;
    let source: &mut dyn ReferenceSource = match live {
        None => {
            file_ref = FileReference { spline };
            &mut file_ref
        }
        Some(l) => {
            live_ref = live::LiveReference::new(&rt, l, dt, total)?;
            &mut live_ref
        }
    };
    let mut sample = Sample::new();
    source.first_into(&mut sample)?;

    // Place the take and the pole (the one definition of the first states, `initial_states`).
    let world_from_href = SynthLayout::default().world_from_human();
    let (first, mut rk) = place_first(&m, &sample, opts.lean_scale)?;
    let InitialStates {
        align,
        q_human: q_human0,
        q_pole: q_pole0,
        grips_in_pole,
        palm_from_pole,
    } = first;

    let (mut builder, h) = controller_builder(&m, opts.method, dt, &q_human0, grips_in_pole, &opts.tuning)?;
    if opts.physics.is_some() {
        // Under physics the contacts' position error is not corrected (damping only): soft floor contact and
        // soft welds settle a millimetre or so away from the anchors, and a correction the physics never lets
        // happen would wind up in the integrated references.
        builder.contact_gains(mrqp::ContactGains {
            stiffness: 0.0,
            damping: PHYSICS_CONTACT_DAMPING,
        });
    }
    let mut c = builder.build()?;
    c.set_tick_time_limit(opts.tick_limit.resolve(live.is_some(), opts.rate_hz));
    let mut qp_dump = match &opts.dump_qp {
        Some(d) => Some(qp_dump::QpDumpSink::create(
            d,
            &opts.scenario,
            opts.method,
            opts.rate_hz,
            total,
            &c,
        )?),
        None => None,
    };
    let with_human = opts.method != Method::HandTarget;
    let mut sim: Box<dyn Simulator> = match &opts.physics {
        None => {
            let mut entities = vec![(m.profile.name.to_string(), m.robot.clone(), m.q_robot.clone())];
            if with_human {
                entities.push((HUMAN.to_string(), m.human.clone(), q_human0.clone()));
            }
            entities.push((POLE.to_string(), m.pole.clone(), q_pole0.clone()));
            Box::new(KinematicIntegrator::new(
                entities
                    .into_iter()
                    .map(|(n, model, q)| {
                        let nv = model.nv;
                        (n, model, EntityState { q, v: vec![0.0; nv] })
                    })
                    .collect(),
            )?)
        }
        Some(p) => {
            // The human is always simulated; the hand-target comparison's controller knows nothing of it, so
            // there it follows the recording.
            let kinematic = !with_human || p.human == HumanDrive::Kinematic;
            let w = physics::world(p, &m, &q_human0, &q_pole0, kinematic)?;
            (p.engine)(&w)?
        }
    };
    // Controller entity e is simulator entity sim_of[e]; ctrl_entities[e] is its name and model.
    let mut sim_of = Vec::new();
    let mut ctrl_entities = Vec::new();
    let human_entity = h.human.map(|t| t.entity);
    for (name, id) in [
        (m.profile.name.as_str(), Some(h.robot)),
        (HUMAN, human_entity),
        (POLE, Some(h.pole)),
    ] {
        if let Some(id) = id {
            let e = id.index();
            if sim_of.len() != e {
                return Err(ScenarioError::Setup(format!(
                    "controller entity order: {name} at {e}"
                )));
            }
            let i = sim
                .entity_names()
                .iter()
                .position(|x| x == name)
                .ok_or_else(|| ScenarioError::Setup(format!("the simulation has no entity {name}")))?;
            sim_of.push(i);
            ctrl_entities.push((name.to_string(), c.model(id)?.clone()));
        }
    }
    let sim_human = sim.entity_names().iter().position(|x| x == HUMAN);
    let mut reader = match &opts.physics {
        Some(_) => Some(physics::PhysicsReader::new(sim.as_ref(), &m.profile.name)?),
        None => None,
    };
    let pole_index = sim_of[sim_of.len() - 1];
    let mut log = match log_path {
        Some(p) => Some(CsvLog::create(
            p,
            &log_header(
                &c,
                &ctrl_entities,
                opts.physics.is_some(),
                m.human.nq,
                source.is_live(),
            ),
        )?),
        None => None,
    };

    // Support polygons (the feet never move).
    let robot_polygon = SupportPolygon::from_points(&system::robot_sole_corners(&m, &m.q_robot)?)?;
    let human_polygon = SupportPolygon::from_points(&system::human_sole_corners(&m, &q_human0)?)?;
    let p_robot = robot_polygon.centroid();
    let href = world_from_href.translation;
    let dir = {
        let d = [p_robot[0] - href.x, p_robot[1] - href.y];
        let n = d[0].hypot(d[1]).max(1e-9);
        [d[0] / n, d[1] / n]
    };
    let robot_mass = m.robot.total_mass();
    let c_robot0 = center_of_mass(&m.robot, &mut Data::new(&m.robot), &m.q_robot, None, None)?;

    let palms = m.profile.palm_frames();
    let palm_ids = [m.robot.frame_id(palms[0]), m.robot.frame_id(palms[1])];
    let hpalm_ids = [m.human.frame_id(HUMAN_PALMS[0]), m.human.frame_id(HUMAN_PALMS[1])];

    let progress = if opts.progress {
        Progress::new(total as u64, &format!("{} {}", opts.scenario, opts.method.name()))
    } else {
        Progress::hidden(total as u64)
    };
    let mut shift = [0.0f64; 2];
    let mut ticks = Vec::with_capacity(total);
    let mut failures = 0usize;
    let mut failed_in_a_row = 0usize;
    let mut stopped = None;
    let n_sim = sim.entity_names().len();
    if n_sim == 0 || n_sim > MAX_ENTITIES || sim_of.len() > MAX_ENTITIES {
        return Err(ScenarioError::Setup(format!(
            "the simulation has {n_sim} entities and the controller {}; a scenario has 1 to {MAX_ENTITIES} \
             (robot, human, pole)",
            sim_of.len()
        )));
    }
    let mut acc: Vec<Vec<f64>> = sim.states().iter().map(|s| vec![0.0; s.v.len()]).collect();
    let mut tau: Vec<Vec<f64>> = acc.clone();
    let mut ctrl_states: Vec<EntityState> = sim_of.iter().map(|&i| sim.states()[i].clone()).collect();
    // The run-queue wait around each step, for an observer only (benchmarks), opened on this thread.
    let mut run_queue = observer.is_some().then(RunQueueClock::open);

    for k in 0..total {
        let t = k as f64 * dt;
        let tm = t0 + (t - REACH_S).max(0.0);
        if k == reach_ticks {
            for g in h.robot_grips {
                c.set_contact_active(g, true)?;
            }
            for hand in h.robot_hands {
                c.task_mut(hand)?.begin_contact()?;
            }
            for g in ROBOT_GRIPS {
                sim.set_weld_active(g, true)?;
            }
        }
        let status = source.sample_into(t, tm, k < reach_ticks, &mut sample)?;
        if status == ReferenceStatus::Ended {
            break;
        }
        reference_kinematics(&m, &align, &sample, &mut rk)?;
        set_references(&mut c, &h, &m, &rk, &world_from_href)?;
        if let Some(target) = h.hand_target {
            c.set_contact_anchor(target, rk.palms[0].placement * palm_from_pole)?;
        }
        let target = Vec3::new(c_robot0.x + shift[0], c_robot0.y + shift[1], c_robot0.z);
        c.task_mut(h.robot_com)?
            .set_target(target, Vec3::ZERO, Vec3::ZERO)?;

        for (cs, &i) in ctrl_states.iter_mut().zip(&sim_of) {
            let st = &sim.states()[i];
            cs.q.copy_from_slice(&st.q);
            cs.v.copy_from_slice(&st.v);
        }
        // On the stack: the loop allocates nothing per tick (`tests/live_allocations.rs`).
        let inputs: [EntityInput; MAX_ENTITIES] = std::array::from_fn(|e| {
            let s = &ctrl_states[e.min(ctrl_states.len() - 1)];
            EntityInput::new(&s.q, &s.v)
        });
        let wait_before = run_queue.as_mut().and_then(RunQueueClock::wait);
        let t_step = Instant::now();
        if let Err(e) = c.step(&inputs[..ctrl_states.len()]) {
            stopped = Some(ScenarioError::Controller(e));
            break;
        }
        let step_time = t_step.elapsed();
        let wait_after = run_queue.as_mut().and_then(RunQueueClock::wait);
        let step_us = step_time.as_secs_f64() * 1e6;
        if let Some(obs) = observer.as_mut() {
            let o = c.output();
            obs(&StepRecord {
                tick: k,
                t,
                step: step_time,
                timings: o.timings,
                status: o.status,
                iterations: o.iterations,
                fallback: o.fallback,
                cone_residual: o.cone_residual,
                cone_rounds: o.cone_rounds,
                run_queue_wait: wait_before.zip(wait_after).map(|(a, b)| b.saturating_sub(a)),
            });
        }
        source.commands_out();
        if let Some(d) = qp_dump.as_mut() {
            d.after_step(k, t, &c)?;
        }
        let failed = c.output().fallback;
        if failed {
            failures += 1;
            failed_in_a_row += 1;
        } else {
            failed_in_a_row = 0;
        }

        // Metrics at this tick's state.
        let mut rec = Tick {
            t,
            grasp: k >= reach_ticks,
            failed,
            step_us,
            robot_human_distance: f64::INFINITY,
            ..Default::default()
        };
        let rc = c.data(h.robot)?.com();
        rec.robot_com = [rc.x, rc.y, rc.z];
        rec.robot_margin = robot_polygon.signed_distance([rc.x, rc.y]);
        let human_com = if let Some(human) = human_entity {
            let hd = c.data(human)?;
            let mut worst: f64 = 0.0;
            for (i, id) in hpalm_ids.iter().enumerate() {
                if let Some(id) = id {
                    let p = frame_placement(&m.human, hd, *id)?.translation;
                    worst = worst.max((p - rk.palms[i].placement.translation).norm());
                }
            }
            rec.hand_error = worst;
            rec.com_error = (hd.com() - rk.com).norm();
            hd.com()
        } else {
            rk.com
        };
        rec.human_com = [human_com.x, human_com.y, human_com.z];
        rec.human_margin = human_polygon.signed_distance([human_com.x, human_com.y]);
        let mut f_pole = Vec3::ZERO;
        let mut n_feet = Vec3::ZERO;
        // The controller's force of each robot grip on the pole (world, N), for the physics readings.
        let mut qp_grips = [[0.0; 3]; 2];
        let p_ground = Vec3::new(p_robot[0], p_robot[1], 0.0);
        for (i, g) in h.robot_grips.iter().enumerate() {
            let co = &c.output().contacts[g.index()];
            let f = co.reaction_world.linear;
            f_pole += f;
            if let Some(q) = qp_grips.get_mut(i) {
                *q = [f.x, f.y, f.z];
            }
            // Moment of the wrench on the robot about the support centre: n_O − p × f.
            n_feet += co.wrench_world.angular - p_ground.cross(co.wrench_world.linear);
            if i == 0 {
                rec.right_hand_fx = co.wrench_world.linear.x;
            }
        }
        rec.pull_force = f_pole.x * dir[0] + f_pole.y * dir[1];
        if rec.grasp {
            let mut worst: f64 = 0.0;
            for (hand, id) in h.robot_hands.iter().zip(palm_ids) {
                if let Some(id) = id {
                    let want = c.task(*hand)?.desired()?.translation;
                    let have = frame_placement(&m.robot, c.data(h.robot)?, id)?.translation;
                    worst = worst.max((want - have).norm());
                }
            }
            rec.mirror_error = worst;
        }
        let out = c.output();
        rec.robot_human_distance = out
            .collisions
            .iter()
            .map(|p| p.distance)
            .fold(f64::INFINITY, f64::min);
        let ps = &sim.states()[pole_index].q;
        rec.pole = [ps[0], ps[1], ps[2]];

        // Robot CoM target from the hands' moment (see the module docs).
        if !failed && opts.com_target == ComTarget::MomentRule {
            let mg = robot_mass * 9.81;
            let want = [-n_feet.y / mg, n_feet.x / mg];
            let alpha = dt / (0.2 + dt);
            for i in 0..2 {
                shift[i] += alpha * (want[i].clamp(-0.06, 0.06) - shift[i]);
            }
        }
        for (e, &i) in sim_of.iter().enumerate() {
            acc[i].copy_from_slice(&out.entities[e].acceleration);
            tau[i].copy_from_slice(&out.entities[e].torques);
        }
        {
            let mut cmds: [EntityCommand; MAX_ENTITIES] = std::array::from_fn(|e| {
                let i = e.min(n_sim - 1);
                EntityCommand {
                    acceleration: &acc[i],
                    torque: &tau[i],
                    reference: None,
                }
            });
            if let Some(h) = sim_human {
                cmds[h].reference = Some((&rk.q, &rk.v));
            }
            let stepped = sim.step_with(&cmds[..n_sim], dt);
            if stepped.is_ok()
                && let Some(r) = reader.as_mut()
            {
                rec.physics = Some(r.read(sim.as_ref(), qp_grips));
            }
            if let Some(log) = log.as_mut() {
                write_row(
                    log,
                    &rec,
                    out.status,
                    out.iterations,
                    &ctrl_states,
                    out,
                    opts.physics.is_some(),
                    &rk.q,
                    source.is_live().then_some(status.name()),
                )?;
            }
            if let Err(e) = stepped {
                // A diverged or rejected step ends the run; what was logged is kept.
                ticks.push(rec);
                stopped = Some(ScenarioError::Sim(e));
                break;
            }
        }
        let fell = rec.physics.as_ref().and_then(|p| {
            if p.robot_fell() {
                Some(format!(
                    "the robot fell in the physics simulation (base tilt {:.1} deg, drop {:.3} m)",
                    p.robot_tilt_deg, p.robot_drop_m
                ))
            } else if p.human_fell() {
                Some(format!(
                    "the human fell in the physics simulation (pelvis tilt {:.1} deg, drop {:.3} m)",
                    p.human_tilt_deg, p.human_drop_m
                ))
            } else {
                None
            }
        });
        ticks.push(rec);
        progress.inc(1);
        if let Some(reason) = fell {
            stopped = Some(ScenarioError::NotFollowed { time_s: t, reason });
            break;
        }

        if failed_in_a_row as f64 * dt > MAX_FAILED_S {
            stopped = Some(ScenarioError::NotFollowed {
                time_s: t,
                reason: format!(
                    "{failed_in_a_row} failed solves in a row (last status {:?}); the reference may not be \
                     dynamically feasible for this method; try --method single",
                    out.status
                ),
            });
            break;
        }
        let com_error = ticks.last().map_or(0.0, |r| r.com_error);
        if com_error > MAX_HUMAN_COM_ERROR_M {
            stopped = Some(ScenarioError::NotFollowed {
                time_s: t,
                reason: format!(
                    "the reconstructed human's CoM is {com_error:.3} m from the motion capture's ({failures} \
                     failed solves so far); check that the take is a person standing on the ground, at the \
                     right --height"
                ),
            });
            break;
        }
        let margin = ticks.last().map_or(0.0, |r| r.robot_margin);
        if opts.physics.is_none() && margin < -0.05 {
            stopped = Some(ScenarioError::NotFollowed {
                time_s: t,
                reason: format!(
                    "the robot's CoM left its support polygon by {:.3} m (it fell)",
                    -margin
                ),
            });
            break;
        }
    }
    progress.finish();
    if let Some(log) = log {
        log.finish()?;
    }
    if let Some(d) = qp_dump {
        d.finish()?;
    }
    let live_summary = source.live_summary();
    let result = RunResult {
        method: opts.method,
        ticks,
        qp_failures: failures,
        stopped,
        physics: opts.physics.clone(),
        robot_polygon: robot_polygon.vertices().to_vec(),
        human_polygon: human_polygon.vertices().to_vec(),
        human_to_robot: dir,
    };
    Ok((result, live_summary))
}

/// The first states of a run and what the runner derives from them ([`initial_states`]).
#[derive(Clone, Debug, PartialEq)]
pub struct InitialStates {
    /// `world_from_take`: the take's feet midpoint and heading at its first sample put on the layout's human
    /// frame ([`SynthLayout::world_from_human`]); every sample of the take is placed by it.
    pub align: Se3,
    /// The human's first configuration (its model's nq): the first sample placed by `align` (and scaled by
    /// the lean scale about itself, which leaves it where it is up to rounding).
    pub q_human: Vec<f64>,
    /// The pole's first configuration `[x, y, z, qx, qy, qz, qw]` (m): midway between the human's palms
    /// ([`HUMAN_PALMS`]), world axes.
    pub q_pole: Vec<f64>,
    /// The human's palms (right, left) in the pole's frame (m): the grips of [`controller_builder`].
    pub grips_in_pole: [Vec3; 2],
    /// The pole's first placement in the human's first palm frame (`palm_from_pole`), which the hand-target
    /// comparison's anchor follows.
    pub palm_from_pole: Se3,
}

/// The first states of a run, as [`run`] places them: `sample` is the take's first retargeted sample (the
/// human model's layout, [`Sample`]), `lean_scale` is [`RunOptions::lean_scale`] (in `[0, 10]`). The robot's
/// first configuration is [`Models::q_robot`]; every velocity starts at zero. The runner and the Python
/// package's controller use this one function, so their first states are the same to the bit.
pub fn initial_states(m: &Models, sample: &Sample, lean_scale: f64) -> Result<InitialStates, ScenarioError> {
    place_first(m, sample, lean_scale).map(|(first, _)| first)
}

/// [`initial_states`] and the reference kinematics of the first sample (the runner goes on from them).
fn place_first(
    m: &Models,
    sample: &Sample,
    lean_scale: f64,
) -> Result<(InitialStates, RefKin), ScenarioError> {
    if sample.q.len() != m.human.nq || sample.v.len() != m.human.nv || sample.a.len() != m.human.nv {
        return Err(ScenarioError::Setup(format!(
            "first sample has q, v, a of lengths {}, {}, {}; the human model needs {}, {}, {} (retarget the take \
             onto this model)",
            sample.q.len(),
            sample.v.len(),
            sample.a.len(),
            m.human.nq,
            m.human.nv,
            m.human.nv
        )));
    }
    if sample.contact_poses.len() < 4 {
        return Err(ScenarioError::Setup(format!(
            "first sample has {} contact poses; the feet need the retargeter's four (palms, then soles)",
            sample.contact_poses.len()
        )));
    }
    // Place the take: feet midpoint and heading of its first frame onto the layout's human frame.
    let world_from_href = SynthLayout::default().world_from_human();
    let align = {
        let (r, l) = (
            sample.contact_poses[2].translation,
            sample.contact_poses[3].translation,
        );
        let mid = (r + l) * 0.5;
        let rot = Quat::new(sample.q[3], sample.q[4], sample.q[5], sample.q[6]).to_rotation();
        let yaw = rot.m[1][0].atan2(rot.m[0][0]);
        world_from_href * Se3::new(Mat3::rot_z(yaw), Vec3::new(mid.x, mid.y, 0.0)).inverse()
    };
    if !(lean_scale.is_finite() && (0.0..=10.0).contains(&lean_scale)) {
        return Err(ScenarioError::Setup(format!(
            "lean scale {lean_scale} is outside [0, 10]; 1 plays the take as recorded"
        )));
    }
    let mut rk = RefKin {
        data: Data::new(&m.human),
        q: sample.q.clone(),
        v: sample.v.clone(),
        a: sample.a.clone(),
        scale: lean_scale,
        q_first: None,
        dq: vec![0.0; m.human.nv],
        q_placed: sample.q.clone(),
        palms: [FrameTarget::fixed(Se3::IDENTITY); 2],
        com: Vec3::ZERO,
    };
    reference_kinematics(m, &align, sample, &mut rk)?;
    // The pole between the palms, world axes.
    let pole0 =
        Se3::from_translation((rk.palms[0].placement.translation + rk.palms[1].placement.translation) * 0.5);
    let p = pole0.translation;
    let first = InitialStates {
        align,
        q_human: rk.q.clone(),
        q_pole: vec![p.x, p.y, p.z, 0.0, 0.0, 0.0, 1.0],
        grips_in_pole: rk.palms.map(|p| pole0.act_inv_point(p.placement.translation)),
        palm_from_pole: rk.palms[0].placement.inverse() * pole0,
    };
    Ok((first, rk))
}

/// The reference human's configuration (placed by `align`), palm targets and CoM at `sample`.
fn reference_kinematics(
    m: &Models,
    align: &Se3,
    sample: &Sample,
    rk: &mut RefKin,
) -> Result<(), ScenarioError> {
    rk.q_placed.copy_from_slice(&sample.q);
    let base = Se3::new(
        Quat::new(sample.q[3], sample.q[4], sample.q[5], sample.q[6]).to_rotation(),
        Vec3::new(sample.q[0], sample.q[1], sample.q[2]),
    );
    let placed = *align * base;
    let quat = Quat::from_rotation(&placed.rotation);
    rk.q_placed[0..3].copy_from_slice(&[placed.translation.x, placed.translation.y, placed.translation.z]);
    rk.q_placed[3..7].copy_from_slice(&[quat.x, quat.y, quat.z, quat.w]);
    if rk.q_first.is_none() {
        rk.q_first = Some(rk.q_placed.clone());
    }
    if rk.scale == 1.0 {
        rk.q.copy_from_slice(&rk.q_placed);
        rk.v.copy_from_slice(&sample.v);
        rk.a.copy_from_slice(&sample.a);
    } else {
        // q = q₀ ⊕ s (q_t ⊖ q₀), joint angles kept inside their limits.
        let q0 = rk.q_first.as_deref().unwrap_or(&rk.q_placed);
        difference(&m.human, q0, &rk.q_placed, &mut rk.dq)?;
        rk.dq.iter_mut().for_each(|x| *x *= rk.scale);
        integrate(&m.human, q0, &rk.dq, &mut rk.q)?;
        for j in 1..m.human.njoints {
            if let mrqp_dynamics::JointType::Revolute(_) = m.human.joints[j] {
                let iq = m.human.idx_q[j];
                let (lo, up) = (m.human.lower_position_limit[iq], m.human.upper_position_limit[iq]);
                if lo < up {
                    rk.q[iq] = rk.q[iq].clamp(lo, up);
                }
            }
        }
        for k in 0..m.human.nv {
            rk.v[k] = sample.v[k] * rk.scale;
            rk.a[k] = sample.a[k] * rk.scale;
        }
    }
    forward_kinematics_acceleration(&m.human, &mut rk.data, &rk.q, &rk.v, &rk.a)?;
    update_frame_placements(&m.human, &mut rk.data);
    let lwa = ReferenceFrame::LocalWorldAligned;
    for (i, palm) in HUMAN_PALMS.iter().enumerate() {
        let id = m
            .human
            .frame_id(palm)
            .ok_or_else(|| ScenarioError::Setup(format!("human has no frame {palm}")))?;
        rk.palms[i] = FrameTarget {
            placement: frame_placement(&m.human, &rk.data, id)?,
            velocity: frame_velocity(&m.human, &rk.data, id, lwa)?,
            acceleration: frame_classical_acceleration(&m.human, &rk.data, id, lwa)?,
        };
    }
    rk.com = center_of_mass(&m.human, &mut rk.data, &rk.q, None, None)?;
    Ok(())
}

/// The human tracking references (posture `q, v, a` and palm targets) of one controller.
fn set_human_references(
    c: &mut Controller,
    tasks: &HumanTasks,
    m: &Models,
    rk: &RefKin,
) -> Result<(), ScenarioError> {
    for (palm, target) in tasks.palms.iter().zip(&rk.palms) {
        c.task_mut(*palm)?.set_target(*target)?;
    }
    let posture = c.task_mut(tasks.posture)?;
    posture.set_target(&m.human, &rk.q)?;
    posture.set_reference(&rk.v, &rk.a)?;
    Ok(())
}

/// Every reference of a tick: the human's (in the controller and in the first stage of a cascade) and the
/// inputs of the robot's mirrored hands.
fn set_references(
    c: &mut Controller,
    h: &SystemHandles,
    m: &Models,
    rk: &RefKin,
    world_from_href: &Se3,
) -> Result<(), ScenarioError> {
    if let Some(tasks) = &h.human {
        set_human_references(c, tasks, m, rk)?;
    }
    if let (Some(stage), Some(tasks)) = (c.first_stage_mut(), &h.stage_human) {
        set_human_references(stage, tasks, m, rk)?;
    }
    let href_from = world_from_href.inverse();
    for (hand, palm) in h.robot_hands.iter().zip(&rk.palms) {
        c.task_mut(*hand)?
            .set_inputs(Se3::IDENTITY, href_from * palm.placement)?;
    }
    Ok(())
}

/// The CSV header of a run's log: the metrics, every entity's `q` and `v`, every contact's wrench on its
/// side A (world axes, moment about the world origin).
/// The physics columns of the log (runs under physics only): see [`PhysicsTick`].
const PHYSICS_COLUMNS: [&str; 21] = [
    "robot_tilt_deg",
    "robot_base_drop_m",
    "human_tilt_deg",
    "human_pelvis_drop_m",
    "pole_drop_m",
    "robot_foot_slip_m",
    "robot_cop_margin_m",
    "robot_other_floor_contacts",
    "measured_robot_right_grip_fx_n",
    "measured_robot_right_grip_fy_n",
    "measured_robot_right_grip_fz_n",
    "measured_robot_left_grip_fx_n",
    "measured_robot_left_grip_fy_n",
    "measured_robot_left_grip_fz_n",
    "qp_robot_right_grip_fx_n",
    "qp_robot_right_grip_fy_n",
    "qp_robot_right_grip_fz_n",
    "qp_robot_left_grip_fx_n",
    "qp_robot_left_grip_fy_n",
    "qp_robot_left_grip_fz_n",
    "physics_step_us",
];

fn log_header(
    c: &Controller,
    entities: &[(String, Arc<Model>)],
    physics: bool,
    reference_nq: usize,
    live: bool,
) -> Vec<String> {
    let mut h: Vec<String> = [
        "time_s",
        "grasp",
        "status",
        "iterations",
        "step_time_us",
        "human_hand_error_m",
        "human_com_error_m",
        "robot_com_x_m",
        "robot_com_y_m",
        "robot_com_z_m",
        "human_com_x_m",
        "human_com_y_m",
        "human_com_z_m",
        "robot_com_margin_m",
        "human_com_margin_m",
        "robot_pull_force_n",
        "robot_right_hand_fx_n",
        "robot_mirror_error_m",
        "pole_x_m",
        "pole_y_m",
        "pole_z_m",
        "robot_human_min_distance_m",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for (name, model) in entities {
        h.extend(crate::report::state_columns(name, model));
    }
    for co in &c.output().contacts {
        for a in ["fx_n", "fy_n", "fz_n", "nx_nm", "ny_nm", "nz_nm"] {
            h.push(format!("{}_{a}", co.name));
        }
    }
    if physics {
        h.extend(PHYSICS_COLUMNS.iter().map(|s| s.to_string()));
    }
    // The motion capture's reference human of the tick (placed, lean-scaled): the replay's ghost.
    // Its columns are named as the human's configuration (`human_ref_q_base_x`, ...), when it is that model's.
    match entities
        .iter()
        .find(|(n, m)| n == system::HUMAN && m.nq == reference_nq)
    {
        Some((_, m)) => h.extend(
            crate::report::state_columns("human_ref", m)
                .into_iter()
                .take(reference_nq),
        ),
        None => h.extend((0..reference_nq).map(|i| format!("human_ref_q{i}"))),
    }
    // Live runs: the reference's status of the tick (`live`, `held`, `safe-stop`).
    if live {
        h.push("reference".to_string());
    }
    h
}

/// The log's `status` cell: the variant's name, as `{:?}` prints it (without formatting a `String` per tick).
fn status_name(status: SolveStatus) -> &'static str {
    match status {
        SolveStatus::Solved => "Solved",
        SolveStatus::AlmostSolved => "AlmostSolved",
        SolveStatus::PrimalInfeasible => "PrimalInfeasible",
        SolveStatus::DualInfeasible => "DualInfeasible",
        SolveStatus::MaxIterations => "MaxIterations",
        SolveStatus::MaxTime => "MaxTime",
        SolveStatus::NumericalError => "NumericalError",
        SolveStatus::InvalidInput => "InvalidInput",
    }
}

fn write_row(
    log: &mut CsvLog,
    r: &Tick,
    status: SolveStatus,
    iterations: u32,
    states: &[EntityState],
    out: &mrqp::StepOutput,
    physics: bool,
    reference_q: &[f64],
    reference_status: Option<&str>,
) -> Result<(), ScenarioError> {
    log.push_f64(r.t)
        .push_u64(u64::from(r.grasp))
        .push_str(status_name(status))
        .push_u64(u64::from(iterations))
        .push_f64(r.step_us)
        .push_f64(r.hand_error)
        .push_f64(r.com_error)
        .push_f64s(&r.robot_com)
        .push_f64s(&r.human_com)
        .push_f64(r.robot_margin)
        .push_f64(r.human_margin)
        .push_f64(r.pull_force)
        .push_f64(r.right_hand_fx)
        .push_f64(r.mirror_error)
        .push_f64s(&r.pole)
        .push_f64(r.robot_human_distance);
    for s in states {
        log.push_f64s(&s.q).push_f64s(&s.v);
    }
    for c in &out.contacts {
        let w = c.wrench_world;
        log.push_f64s(&[
            w.linear.x,
            w.linear.y,
            w.linear.z,
            w.angular.x,
            w.angular.y,
            w.angular.z,
        ]);
    }
    if physics {
        // A tick whose physics step failed has no readings: NaN.
        let nan = f64::NAN;
        let p = r.physics.clone().unwrap_or(PhysicsTick {
            robot_tilt_deg: nan,
            robot_drop_m: nan,
            human_tilt_deg: nan,
            human_drop_m: nan,
            pole_drop_m: nan,
            foot_slip_m: nan,
            robot_cop_margin_m: nan,
            robot_other_floor_contacts: 0,
            robot_grip_force: [[nan; 3]; 2],
            qp_grip_force: [[nan; 3]; 2],
            physics_step_us: nan,
        });
        log.push_f64s(&[
            p.robot_tilt_deg,
            p.robot_drop_m,
            p.human_tilt_deg,
            p.human_drop_m,
            p.pole_drop_m,
            p.foot_slip_m,
            p.robot_cop_margin_m,
        ])
        .push_u64(p.robot_other_floor_contacts as u64)
        .push_f64s(&p.robot_grip_force[0])
        .push_f64s(&p.robot_grip_force[1])
        .push_f64s(&p.qp_grip_force[0])
        .push_f64s(&p.qp_grip_force[1])
        .push_f64(p.physics_step_us);
    }
    log.push_f64s(reference_q);
    if let Some(s) = reference_status {
        log.push_str(s);
    }
    log.end_row()?;
    Ok(())
}
