//! `mrqp`: the paper's scenarios in closed loop (kinematic or under MuJoCo) and the lean sweep.
//!
//! Usually started by `cargo xtask scenario ...` / `cargo xtask sweep ...`, which fetch the robot models and
//! MuJoCo first and pass `--model-cache`; `--robot NAME` picks a robot of the cache (JVRC-1 by default) and
//! `--robot-urdf FILE` any humanoid URDF: with its built-in profile ([`mrqp_scenario::run::robot::BUILTIN`]) or
//! the scenario file's `[robot.profile]` table ([`ScenarioSpec::robot_profile`]).
//! Exit codes ([`EXIT_CODES`]): 0 done, 1 the run failed or stopped early
//! (what it had is written), 2 a usage error. Every numeric option is bounded ([`mrqp_scenario::report::Range`], the ranges of [`mrqp_scenario::spec`]); an error is
//! printed once, on one line, with its causes ([`error_chain`]).
//!
//! A scenario is a file ([`ScenarioSpec`], TOML): `mrqp scenario scenarios/balance-assist.toml`, or a
//! name, which stands for the shipped file `scenarios/<name>.toml`. The file gives the options' values
//! and the tasks' weights and gains; an option given on the command line takes precedence, and
//! `--set key=value` changes one of the file's values.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use mrqp_scenario::report::error_chain;
use mrqp_scenario::run::robot::RobotProfile;
use mrqp_scenario::run::{
    ComTarget, ControlMode, HumanDrive, Method, MocapInput, RunOptions, TickLimit, Tuning, run_scenario,
};
use mrqp_scenario::spec::{ProfileError, ScenarioSpec};

/// The exit codes, as `--help` states them.
const EXIT_CODES: &str = "Exit status: 0 done; 1 the run failed or stopped early (the outputs it had are \
                          written); 2 a usage error (an unknown option, a value out of its range).";

use mrqp_scenario::spec::{
    DURATION_S, HEIGHT_M, LEAN_SCALE, MASS_KG, PHYSICS_STEP_S, RATE_HZ, parse_unit, parse_up,
};

#[derive(Parser)]
#[command(
    name = "mrqp",
    about = "Multi-robot QP whole-body control: the paper's scenarios",
    version,
    after_help = EXIT_CODES,
    args_override_self = true
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

/// A scenario, given by name (the argument may later also be a scenario file).
#[derive(Clone, Copy, Debug)]
enum Scenario {
    /// The symmetric pole placement (paper, section IV-A).
    PolePlacement,
    /// The balance assistance (paper, section IV-B).
    BalanceAssist,
}

impl Scenario {
    const NAMES: [&str; 2] = ["pole-placement", "balance-assist"];

    fn name(self) -> &'static str {
        match self {
            Scenario::PolePlacement => Self::NAMES[0],
            Scenario::BalanceAssist => Self::NAMES[1],
        }
    }

    fn parse(s: &str) -> Result<Self, String> {
        match s {
            "pole-placement" => Ok(Scenario::PolePlacement),
            "balance-assist" => Ok(Scenario::BalanceAssist),
            _ => Err(format!("unknown scenario; give {}", Self::NAMES.join(" or "))),
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// One MRQP with the human's tracking tasks weighted far above the robot's.
    Single,
    /// A kinematic QP reconstructs the human, then the MRQP.
    Cascaded,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum SimArg {
    /// Integrate the QP's own accelerations.
    Kinematic,
    /// MuJoCo 3.17.0 physics.
    Mujoco,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControlArg {
    /// Joint PD toward the integrated accelerations (the paper's).
    Position,
    /// The QP's torques plus a weaker PD.
    Torque,
}

#[derive(Clone, Copy, ValueEnum)]
enum HumanArg {
    /// Driven by the reconstructed human torques.
    Torque,
    /// The recording imposed.
    Kinematic,
}

#[derive(Clone, Copy, ValueEnum)]
enum ComTargetArg {
    /// Moved with the hands' moment.
    MomentRule,
    /// Held at the standing CoM (ablation).
    Fixed,
}

#[derive(Clone, Copy, ValueEnum)]
enum SexArg {
    /// Male mass distribution (de Leva's male column).
    #[value(alias = "m")]
    Male,
    /// Female mass distribution.
    #[value(alias = "f")]
    Female,
}

#[derive(clap::Args, Clone)]
struct RunArgs {
    /// Which scenario: a scenario file (FILE.toml), or pole-placement or balance-assist (the shipped
    /// files scenarios/<NAME>.toml).
    #[arg(value_name = "NAME|FILE", value_parser = Scenario::parse)]
    scenario: Scenario,
    /// Changes one value of the scenario file (a dotted key and a TOML value, e.g. human.mass_kg=80 or
    /// tasks.robot_com.weight=500); repeatable.
    #[arg(long, value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Human reconstruction method.
    #[arg(long, value_enum, default_value = "single")]
    method: MethodArg,
    /// Control rate (Hz), in [10, 10000].
    #[arg(long, value_name = "HZ", default_value_t = 200.0, allow_negative_numbers = true, value_parser = |s: &str| RATE_HZ.parse(s))]
    rate: f64,
    /// The take: MVNX (v3, v4) or BVH (MVN's export or a humanoid skeleton; the format is read from the
    /// content) (default: the scenario's shipped take).
    #[arg(long, value_name = "FILE")]
    mocap: Option<PathBuf>,
    /// Hold untracked legs standing (an MVN UpperBody take): the legs straight below the recorded pelvis,
    /// the pelvis at the standing legs' height (mrqp_mocap::legs); a take with tracked legs is used as
    /// recorded.
    #[arg(long)]
    legs_standing: bool,
    /// A BVH take's up axis, instead of the one detected from its rest pose.
    #[arg(long, value_name = "AXIS", value_parser = parse_up)]
    mocap_up: Option<mrqp_scenario::spec::UpAxis>,
    /// A BVH take's length unit: m, dm, cm, mm, inch, ft or cmu (1/0.45 inch), instead of the one detected
    /// from the stature.
    #[arg(long, value_name = "UNIT", value_parser = parse_unit)]
    mocap_unit: Option<f64>,
    /// Output folder (default: target/scenarios/<scenario>-<method>-<rate>hz[-mujoco-<control>]).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Human stature (m), in [1, 2.3] (default: the subject's own, 1.75 m for the shipped takes).
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = |s: &str| HEIGHT_M.parse(s))]
    height: Option<f64>,
    /// Human mass (kg), in [20, 250].
    #[arg(long, value_name = "KG", default_value_t = 70.0, allow_negative_numbers = true, value_parser = |s: &str| MASS_KG.parse(s))]
    mass: f64,
    /// Human sex (mass distribution).
    #[arg(long, value_enum, default_value = "male")]
    sex: SexArg,
    /// Stop after this much of the take (s), in (0, 3600].
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = |s: &str| DURATION_S.parse(s))]
    duration: Option<f64>,
    /// The robot, from the model cache (its feet, soles, palms and standing pose are known for these).
    #[arg(long, value_name = "NAME", default_value = "jvrc1", value_parser = robot_name)]
    robot: String,
    /// The robot's URDF instead of the cache's: one of `--robot`'s, or any humanoid's with the scenario
    /// file's `[robot.profile]` table.
    #[arg(long, value_name = "FILE")]
    robot_urdf: Option<PathBuf>,
    /// The model cache (passed by `cargo xtask`; default `$MRQP_MODEL_CACHE`, else ~/.cache/mrqp/models).
    #[arg(long, value_name = "DIR")]
    model_cache: Option<PathBuf>,
    /// The simulator closing the loop.
    #[arg(long, value_enum, default_value = "kinematic")]
    sim: SimArg,
    /// Robot control mode under physics.
    #[arg(long, value_enum, default_value = "position")]
    control: ControlArg,
    /// How the human is simulated under physics.
    #[arg(long, value_enum, default_value = "torque")]
    human: HumanArg,
    /// Physics step (s), in (0, 0.002]; the control period must be a whole multiple of it.
    #[arg(long, value_name = "S", default_value_t = 0.001, allow_negative_numbers = true, value_parser = |s: &str| PHYSICS_STEP_S.parse(s))]
    physics_step: f64,
    /// Scale of the take's motion about its first frame (the human's lean), in [0, 10]; 1: as recorded.
    #[arg(long, value_name = "X", default_value_t = 1.0, allow_negative_numbers = true, value_parser = |s: &str| LEAN_SCALE.parse(s))]
    lean_scale: f64,
    /// How the robot's CoM target is set.
    #[arg(long, value_enum, default_value = "moment-rule")]
    com_target: ComTargetArg,
    /// Drive the human from a live MVN stream received on ADDR (e.g. 0.0.0.0:9763, MVN's default port;
    /// quaternion poses, Z up), paced by the wall clock; --mocap still gives the subject (ADR 0018).
    #[arg(long, value_name = "ADDR")]
    live: Option<std::net::SocketAddr>,
    /// Write the QP of every tick of the main run (both stages of a cascade), with the project's solution,
    /// multipliers, working set and status, into DIR/qp.dump (docs/qp-dump.md; `cargo xtask bench qp --from
    /// DIR` solves it again with every backend).
    #[arg(long, value_name = "DIR")]
    dump_qp: Option<PathBuf>,
    /// With --dump-qp: dump every K-th tick only, K in [1, 1000000].
    #[arg(long, value_name = "K", default_value_t = 1, requires = "dump_qp",
          value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    dump_every: u64,
    /// Bound each step's solve time: MS milliseconds after the step's start (in (0, 1000]), a step at its
    /// limit falling back; `off` for none. Default: two control periods with --live (the wall clock paces
    /// the loop), none for a file run (ADR 0020).
    #[arg(long, value_name = "MS|off", value_parser = parse_tick_limit)]
    tick_limit: Option<TickLimit>,
}

/// `--tick-limit`: `off`, or milliseconds in (0, 1000].
fn parse_tick_limit(s: &str) -> std::result::Result<TickLimit, String> {
    if s == "off" {
        return Ok(TickLimit::Off);
    }
    match s.parse::<f64>() {
        Ok(ms) if ms > 0.0 && ms <= 1000.0 => {
            Ok(TickLimit::Fixed(std::time::Duration::from_secs_f64(ms / 1000.0)))
        }
        _ => Err(format!("`{s}`: expected milliseconds in (0, 1000] or `off`")),
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one scenario: log.csv, plots and summary.json in the output folder.
    #[command(after_help = EXIT_CODES)]
    Scenario(RunArgs),
    /// Sweep the human's lean (under physics): the largest lean each controller survives.
    #[command(after_help = EXIT_CODES)]
    Sweep {
        #[command(flatten)]
        run: RunArgs,
        /// Lean scales to try, comma-separated, each in [0, 10].
        #[arg(long, value_name = "X,...", value_delimiter = ',', default_value = "1,1.5,2,2.5,3",
              allow_hyphen_values = true, value_parser = |s: &str| LEAN_SCALE.parse(s))]
        scales: Vec<f64>,
    },
    /// Print a shell completion script for `mrqp`.
    ///
    /// E.g. `mrqp completions bash > ~/.local/share/bash-completion/completions/mrqp`.
    #[command(after_help = EXIT_CODES)]
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// A mistake in the command line found after parsing (exit code 2).
#[derive(Debug)]
struct Usage(String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

fn usage(text: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(Usage(text.into()))
}

fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .and_then(|p| p.parent())
        .map_or(here.clone(), |p| p.to_path_buf())
}

/// `--robot`'s values: the names of the robot profiles.
fn robot_name(s: &str) -> Result<String, String> {
    match RobotProfile::builtin(s) {
        Some(p) => Ok(p.name),
        None => Err(format!("no robot `{s}`; give one of {}", RobotProfile::known())),
    }
}

/// The URDF of the cache's model `name` ([`mrqp_models::urdf_path_in`]; the cache folder from `--model-cache`,
/// else [`mrqp_models::cache_dir`]).
fn cached_urdf(cache: Option<&Path>, name: &str) -> Result<PathBuf> {
    let cache = cache.map_or_else(mrqp_models::cache_dir, Path::to_path_buf);
    Ok(mrqp_models::urdf_path_in(&cache, name)?)
}

fn options(a: &RunArgs, file: Option<&ScenarioSpec>) -> Result<(RunOptions, PathBuf)> {
    let name = a.scenario.name();
    let root = workspace_root();
    let robot_urdf = match &a.robot_urdf {
        Some(f) => f.clone(),
        None => cached_urdf(a.model_cache.as_deref(), &a.robot)?,
    };
    let method = match a.method {
        MethodArg::Single => Method::Single,
        MethodArg::Cascaded => Method::Cascaded,
    };
    let sex = match a.sex {
        SexArg::Male => mrqp_human::Sex::Male,
        SexArg::Female => mrqp_human::Sex::Female,
    };
    let mocap = a
        .mocap
        .clone()
        .unwrap_or_else(|| root.join("fixtures").join("mocap").join(format!("{name}.mvnx")));
    let mut height = a.height;
    if height.is_none() && mocap.starts_with(root.join("fixtures")) {
        height = Some(1.75);
    }
    let control = match a.control {
        ControlArg::Position => ControlMode::Position,
        ControlArg::Torque => ControlMode::Torque,
    };
    let human = match a.human {
        HumanArg::Torque => HumanDrive::Torque,
        HumanArg::Kinematic => HumanDrive::Kinematic,
    };
    if a.sim == SimArg::Mujoco {
        let n = (1.0 / a.rate) / a.physics_step;
        if (n - n.round()).abs() > 1e-6 {
            return Err(usage(format!(
                "--physics-step {} s does not divide the control period 1/{} s; try --physics-step 0.001 \
                 with --rate 200 or 1000",
                a.physics_step, a.rate
            )));
        }
    }
    let physics = (a.sim == SimArg::Mujoco).then(|| mrqp_cli::mujoco_physics(control, human, a.physics_step));
    // The file's `[robot.profile]` table, else the URDF's built-in profile: a mistake in the file is a usage
    // error (it says where), an unreadable URDF a run-time one.
    let robot = match file {
        Some(spec) => spec.robot_profile(&robot_urdf),
        None => ScenarioSpec::default().robot_profile(&robot_urdf),
    }
    .map_err(|e| match e {
        ProfileError::Spec(e) if file.is_some() => usage(e.to_string()),
        ProfileError::Spec(e) => usage(e.message),
        e => anyhow::anyhow!("scenario set-up: {e}"),
    })?;
    let mut dir = format!("{name}-{}-{}hz", method.name(), a.rate);
    if robot.name != mrqp_scenario::run::ROBOT {
        dir = format!("{name}-{}-{}-{}hz", robot.name, method.name(), a.rate);
    }
    if a.sim == SimArg::Mujoco {
        dir.push_str(&format!("-mujoco-{}", control.name()));
    }
    if a.lean_scale != 1.0 {
        dir.push_str(&format!("-lean{}", a.lean_scale));
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| root.join("target").join("scenarios").join(dir));
    Ok((
        RunOptions {
            scenario: name.to_string(),
            method,
            rate_hz: a.rate,
            robot_urdf,
            robot,
            mocap,
            mocap_input: {
                let mut m = MocapInput::default();
                m.legs_standing = a.legs_standing;
                m.skeleton.up = a.mocap_up;
                m.skeleton.length_unit_m = a.mocap_unit;
                m
            },
            height_m: height,
            mass_kg: a.mass,
            sex,
            max_motion_s: a.duration,
            progress: true,
            tuning: Tuning::default(),
            physics,
            lean_scale: a.lean_scale,
            com_target: match a.com_target {
                ComTargetArg::MomentRule => ComTarget::MomentRule,
                ComTargetArg::Fixed => ComTarget::Fixed,
            },
            dump_qp: a
                .dump_qp
                .as_ref()
                .map(|d| mrqp_scenario::run::QpDumpOptions::new(d, a.dump_every as usize)),
            tick_limit: a.tick_limit.unwrap_or_default(),
        },
        out,
    ))
}

/// Runs the command; `Ok(false)`: it ran but did not complete (a run stopped early).
fn run(command: Cmd, file: Option<ScenarioSpec>) -> Result<bool> {
    let tuning = file.as_ref().map_or_else(Tuning::default, ScenarioSpec::tuning);
    match command {
        Cmd::Scenario(a) => {
            let (mut opts, out) = options(&a, file.as_ref())?;
            opts.tuning = tuning;
            let outcome = match a.live {
                Some(addr) => {
                    if a.sim == SimArg::Mujoco {
                        return Err(usage(
                            "--live runs with the kinematic integrator: drop --sim mujoco",
                        ));
                    }
                    let live = mrqp_scenario::run::LiveOptions::new(addr);
                    mrqp_scenario::run::run_live_scenario(&opts, &live, &out)?
                }
                None => run_scenario(&opts, &out)?,
            };
            mrqp_cli::print_summary(&outcome.summary, &opts.scenario, opts.method, opts.rate_hz, &out);
            if let Some(d) = &opts.dump_qp {
                let bytes = std::fs::metadata(d.path()).map_or(0, |m| m.len());
                println!("QP dump: {} ({:.1} MB)", d.path().display(), bytes as f64 / 1e6);
            }
            Ok(outcome.runs.iter().all(|r| r.stopped.is_none()))
        }
        Cmd::Sweep { run, scales } => {
            if run.sim != SimArg::Mujoco {
                return Err(usage("the sweep needs physics: add --sim mujoco"));
            }
            if run.dump_qp.is_some() {
                return Err(usage(
                    "--dump-qp dumps one run: use it with `scenario`, not `sweep`",
                ));
            }
            let (mut opts, out) = options(&run, file.as_ref())?;
            opts.progress = false;
            opts.tuning = tuning;
            let out = if run.out.is_none() {
                out.with_file_name(format!(
                    "sweep-{}-{}-{}",
                    opts.scenario,
                    opts.method.name(),
                    opts.physics.as_ref().map_or("kinematic", |p| p.control.name())
                ))
            } else {
                out
            };
            let rows = mrqp_cli::sweep(&opts, &scales, &out)?;
            if let Some(physics) = &opts.physics {
                print!("{}", mrqp_cli::sweep_table(&rows, &opts, physics));
            }
            println!("wrote {}/sweep.json and sweep.md", out.display());
            Ok(true)
        }
        Cmd::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "mrqp", &mut std::io::stdout());
            Ok(true)
        }
    }
}

/// Prints a command-line parsing error and returns its exit code: a value out of range on one line, other
/// mistakes with clap's usage and hints; `--help` and `--version` on stdout with 0.
fn parse_error(e: &clap::Error) -> ExitCode {
    if e.kind() == clap::error::ErrorKind::ValueValidation {
        let text = e.render().to_string();
        eprintln!("{}", text.lines().next().unwrap_or("error: invalid value"));
        return ExitCode::from(2);
    }
    let _ = e.print();
    ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
}

/// Expands the scenario file of a `scenario` or `sweep` command line: its NAME|FILE argument (a
/// `.toml` path, or a shipped scenario's name for `scenarios/<NAME>.toml`) becomes the file's scenario
/// name followed by the options the file stands for ([`ScenarioSpec::to_args`]), so that the options given
/// on the command line, which come after, take precedence; `--set` assignments change the file's values
/// first. Returns the arguments and the file (its weights and gains, its robot profile). Error: an
/// unreadable or invalid file (its path, line and key), or `--set` without a file.
fn expand_scenario_file(args: Vec<OsString>) -> Result<(Vec<OsString>, Option<ScenarioSpec>)> {
    let text: Vec<String> = args.iter().map(|a| a.to_string_lossy().into_owned()).collect();
    if !matches!(text.get(1).map(String::as_str), Some("scenario" | "sweep")) {
        return Ok((args, None));
    }
    let mut sets = Vec::new();
    let mut name = None;
    let mut i = 2;
    while i < text.len() {
        let a = &text[i];
        if a == "--set" {
            sets.extend(text.get(i + 1).cloned());
            i += 2;
            continue;
        }
        if let Some(v) = a.strip_prefix("--set=") {
            sets.push(v.to_string());
        } else if name.is_none() && (a.ends_with(".toml") || Scenario::NAMES.contains(&a.as_str())) {
            name = Some(i);
        }
        i += 1;
    }
    let Some(at) = name else {
        if !sets.is_empty() {
            return Err(usage(
                "--set changes a scenario file's values: give the file (or a scenario name)",
            ));
        }
        return Ok((args, None));
    };
    let file = if text[at].ends_with(".toml") {
        PathBuf::from(&text[at])
    } else {
        workspace_root()
            .join("scenarios")
            .join(format!("{}.toml", text[at]))
    };
    let spec = ScenarioSpec::load(&file, &sets).map_err(|e| usage(e.to_string()))?;
    let mut out: Vec<OsString> = args[..at].to_vec();
    out.push(spec.scenario.clone().into());
    out.extend(spec.to_args().into_iter().map(OsString::from));
    out.extend(args[at + 1..].iter().cloned());
    Ok((out, Some(spec)))
}

fn main() -> ExitCode {
    let (args, file) = match expand_scenario_file(std::env::args_os().collect()) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {}", error_chain(e.as_ref()));
            return ExitCode::from(2);
        }
    };
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => return parse_error(&e),
    };
    match run(cli.command, file) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {}", error_chain(e.as_ref()));
            if e.is::<Usage>() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
